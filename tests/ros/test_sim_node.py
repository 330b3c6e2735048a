"""The sim node as a real process, observed over DDS from this (separate) test process."""
from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
from ros_helpers import SMALL, node_cmd, ros_env, spin_until
from ros_helpers import headless_payloads as _headless_payloads

rclpy = pytest.importorskip("rclpy")
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.experimental import EventsExecutor  # noqa: E402
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy  # noqa: E402
from rclpy.serialization import deserialize_message  # noqa: E402
from std_srvs.srv import Trigger  # noqa: E402

from vbi_ros.ros.interfaces import get_message  # noqa: E402

pytestmark = pytest.mark.ros




class Probe:
    """Raw subscriptions to a set of topics (EventsExecutor, as fast as the recorder)."""

    def __init__(self, ctx, streams, gt_topic, gt_qos):
        self.node = rclpy.create_node("probe", context=ctx)
        self.got: dict[str, list[bytes]] = {}
        self.types = {}
        for s in streams:
            self.got[s.topic] = []
            self.types[s.topic] = s.msgtype
            qos = QoSProfile(depth=5000, reliability=ReliabilityPolicy.RELIABLE
                             if s.qos["reliability"] == "reliable" else ReliabilityPolicy.BEST_EFFORT)
            self.node.create_subscription(get_message(s.msgtype), s.topic,
                                          self.got[s.topic].append, qos, raw=True)
        self.ground_truth = []
        self.node.create_subscription(
            get_message("std_msgs/msg/String"), gt_topic, self.ground_truth.append,
            QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                       durability=DurabilityPolicy.TRANSIENT_LOCAL))
        self.executor = EventsExecutor(context=ctx)
        self.executor.add_node(self.node)


@pytest.fixture
def headless():
    return _headless_payloads(SMALL)


def test_streams_types_frames_stamps_and_equality_with_headless(ros_context, domain, procs,
                                                                  headless):
    enc, expected = headless
    sensor_streams = [s for s in enc.streams if s.key != "clock"]
    probe = Probe(ros_context, sensor_streams, enc.ground_truth_topic, enc.ground_truth_qos)
    # an integer for a float parameter, as a user types it (rclpy alone would refuse it)
    sim = procs("sim_node", f"scenario:={SMALL}", "real_time_factor:=1",
                "wait_for_subscribers:=1", env=ros_env(domain))
    n_expected = sum(len(expected[s.topic]) for s in sensor_streams)
    done = spin_until(probe.executor,
                      lambda: sum(len(v) for v in probe.got.values()) >= n_expected
                      and probe.ground_truth, timeout=60)
    rc = sim.wait(timeout=30)
    assert rc == 0, sim.output()
    assert done, {t: (len(v), len(expected[t])) for t, v in probe.got.items()}
    for s in sensor_streams:
        got = probe.got[s.topic]
        # every message arrives, in order, byte for byte what the headless path produces
        assert got == [p for _, p in expected[s.topic]], s.topic
        msgs = [deserialize_message(b, get_message(s.msgtype)) for b in got]
        stamps = np.array([m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for m in msgs])
        assert np.all(np.diff(stamps) > 0), s.topic
        assert stamps[0] >= 10**9  # sim epoch 1 s: 0 would read as "no clock"
        frame = msgs[0].header.frame_id
        assert frame == s.encoder.strings["header.frame_id"] and frame
    truth = json.loads(probe.ground_truth[0].data)
    assert truth["cracks"][0]["x"] == 10.0 and truth["damaged"] is True
    assert truth["frequencies_damaged_hz"][0] < truth["frequencies_intact_hz"][0]


def test_clock_drives_sim_time_of_a_subscriber(ros_context, domain, procs):
    node = rclpy.create_node("timeuser", context=ros_context,
                             parameter_overrides=[rclpy.parameter.Parameter("use_sim_time",
                                                                            value=True)])
    clocks = []
    node.create_subscription(get_message("rosgraph_msgs/msg/Clock"), "/clock",
                             lambda m: clocks.append(m.clock.sec + 1e-9 * m.clock.nanosec),
                             QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT))
    ticks = []
    node.create_timer(0.1, lambda: ticks.append(node.get_clock().now().nanoseconds * 1e-9))
    ex = SingleThreadedExecutor(context=ros_context)
    ex.add_node(node)
    sim = procs("sim_node", f"scenario:={SMALL}", "real_time_factor:=1.0", "loop:=true",
                env=ros_env(domain))
    assert spin_until(ex, lambda: len(ticks) >= 5, timeout=40), sim.output()
    now = node.get_clock().now().nanoseconds * 1e-9
    assert clocks and all(b > a for a, b in zip(clocks, clocks[1:]))
    assert 1.0 <= clocks[0] and abs(now - clocks[-1]) <= 0.05  # now() follows /clock
    # a 0.1 s timer in sim time fires every 0.1 s of sim time (the first interval starts
    # when sim time first jumps from 0 to the epoch, so it is skipped); /clock comes at 100 Hz
    steps = np.diff(ticks)[1:]
    assert np.allclose(steps, 0.1, atol=0.0101), ticks


def test_pause_step_resume_reset(ros_context, domain, procs):
    node = rclpy.create_node("operator", context=ros_context)
    ex = SingleThreadedExecutor(context=ros_context)
    ex.add_node(node)
    stamps = []
    node.create_subscription(get_message("geometry_msgs/msg/PointStamped"),
                             "/vbi/bridge/displacement/dsp_mid",
                             lambda m: stamps.append(m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec),
                             QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE))
    sim = procs("sim_node", f"scenario:={SMALL}", "real_time_factor:=0.25",
                "exit_when_done:=false", env=ros_env(domain))

    def call(name):
        cli = node.create_client(Trigger, f"/vbi_sim/{name}")
        assert cli.wait_for_service(timeout_sec=30), sim.output()
        fut = cli.call_async(Trigger.Request())
        assert spin_until(ex, fut.done, timeout=10)
        return fut.result()

    assert spin_until(ex, lambda: len(stamps) >= 3, timeout=40), sim.output()
    assert call("pause").success
    spin_until(ex, lambda: False, timeout=0.5)  # drain what was in flight
    n_paused = len(stamps)
    spin_until(ex, lambda: False, timeout=1.0)
    assert len(stamps) == n_paused          # paused: nothing new
    res = call("step")                      # one sample period of the fastest sensor (5 ms)
    assert res.success, res.message
    res = call("step")
    assert res.success
    spin_until(ex, lambda: False, timeout=0.5)
    # dsp_mid samples at 100 Hz: two 5 ms steps advance exactly one of its periods
    assert len(stamps) == n_paused + 1, (n_paused, stamps[-3:])
    assert call("resume").success
    assert spin_until(ex, lambda: len(stamps) >= n_paused + 4, timeout=20)
    last = stamps[-1]
    assert call("reset").success
    assert spin_until(ex, lambda: stamps[-1] < last, timeout=20)
    assert stamps[-1] < last and stamps[-1] >= 1.0   # back to the start of the run


def test_late_joiner_gets_latched_ground_truth(ros_context, domain, procs):
    sim = procs("sim_node", f"scenario:={SMALL}", "real_time_factor:=1.0", "loop:=true",
                env=ros_env(domain))
    node = rclpy.create_node("late", context=ros_context)
    ex = SingleThreadedExecutor(context=ros_context)
    ex.add_node(node)
    spin_until(ex, lambda: False, timeout=3.0)  # the node has been publishing a while
    gt = []
    node.create_subscription(get_message("std_msgs/msg/String"), "/vbi/ground_truth", gt.append,
                             QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                                        durability=DurabilityPolicy.TRANSIENT_LOCAL))
    assert spin_until(ex, lambda: gt, timeout=20), sim.output()
    assert json.loads(gt[0].data)["scenario_name"] == "small"


@pytest.mark.parametrize("params,needle", [
    (["scenario:=no_such_scenario"], "no_such_scenario"),
    (["real_time_factor:=-2.0"], "real_time_factor"),
    (["real_time_factor:=fast"], "real_time_factor"),
    (["seed:=1.5"], "seed"),
    ([f"scenario:={SMALL}", "set:=['vehicles.0.speed=-3']"], "vehicles[0].speed"),
])
def test_bad_parameters_fail_cleanly(domain, params, needle):
    run = subprocess.run(node_cmd("sim_node", *params), env=ros_env(domain),
                         capture_output=True, text=True, timeout=60)
    assert run.returncode == 2, run.stdout + run.stderr
    err = [line for line in run.stderr.splitlines() if line.strip()]
    assert len(err) == 1 and needle in err[0], run.stderr
    assert "Traceback" not in run.stderr


def test_help_exits_zero():
    run = subprocess.run([sys.executable, "-m", "vbi_ros.ros.sim_node", "--help"],
                         capture_output=True, text=True, timeout=60)
    assert run.returncode == 0 and "real_time_factor" in run.stdout


def test_diagnostics_and_real_time_factor_changed_at_run_time(ros_context, domain, procs):
    """/diagnostics reports sim time, steps, vehicles on the bridge and the achieved factor;
    setting real_time_factor while running changes how fast sim time advances."""
    from diagnostic_msgs.msg import DiagnosticArray
    from rcl_interfaces.msg import Parameter as ParamMsg
    from rcl_interfaces.msg import ParameterType, ParameterValue
    from rcl_interfaces.srv import SetParameters

    node = rclpy.create_node("diag", context=ros_context)
    ex = SingleThreadedExecutor(context=ros_context)
    ex.add_node(node)
    diags = []
    node.create_subscription(DiagnosticArray, "/diagnostics", diags.append, 10)
    procs("sim_node", f"scenario:={SMALL}", "real_time_factor:=0.5", "loop:=true",
          env=ros_env(domain))
    assert spin_until(ex, lambda: len(diags) >= 3, timeout=40)
    values = {kv.key: kv.value for kv in diags[-1].status[0].values}
    assert {"sim_time_s", "steps", "real_time_factor_achieved", "vehicles_on_bridge",
            "liftoff_wheels"} <= set(values)
    assert float(values["real_time_factor_achieved"]) == pytest.approx(0.5, abs=0.15)
    cli = node.create_client(SetParameters, "/vbi_sim/set_parameters")
    assert cli.wait_for_service(timeout_sec=20)
    # not a number: refused with a reason, the factor stays
    req = SetParameters.Request(parameters=[ParamMsg(
        name="real_time_factor",
        value=ParameterValue(type=ParameterType.PARAMETER_STRING, string_value="fast"))])
    fut = cli.call_async(req)
    assert spin_until(ex, fut.done, timeout=10)
    res = fut.result().results[0]
    assert not res.successful and "number" in res.reason, res.reason
    # an integer, as `ros2 param set /vbi_sim real_time_factor 2` sends it
    req = SetParameters.Request(parameters=[ParamMsg(
        name="real_time_factor",
        value=ParameterValue(type=ParameterType.PARAMETER_INTEGER, integer_value=2))])
    fut = cli.call_async(req)
    assert spin_until(ex, fut.done, timeout=10) and fut.result().results[0].successful
    n = len(diags)
    assert spin_until(ex, lambda: len(diags) >= n + 3, timeout=20)
    rates = [float({kv.key: kv.value for kv in d.status[0].values}["real_time_factor_achieved"])
             for d in diags[n + 1:n + 3]]
    assert all(r == pytest.approx(2.0, abs=0.5) for r in rates), rates
    # a read-at-start parameter is refused with a reason
    req = SetParameters.Request(parameters=[ParamMsg(
        name="seed", value=ParameterValue(type=ParameterType.PARAMETER_INTEGER, integer_value=3))])
    fut = cli.call_async(req)
    assert spin_until(ex, fut.done, timeout=10)
    assert not fut.result().results[0].successful and "start" in fut.result().results[0].reason


@pytest.mark.parametrize("signame", ["SIGINT", "SIGTERM"])
def test_clean_shutdown_on_signal(ros_context, domain, procs, signame):
    import signal
    import time
    node = rclpy.create_node("watch", context=ros_context)
    ex = SingleThreadedExecutor(context=ros_context)
    ex.add_node(node)
    got = []
    node.create_subscription(get_message("geometry_msgs/msg/PointStamped"),
                             "/vbi/bridge/displacement/dsp_mid", got.append, 100)
    sim = procs("sim_node", f"scenario:={SMALL}", "loop:=true", env=ros_env(domain))
    assert spin_until(ex, lambda: got, timeout=40), sim.output()
    t0 = time.monotonic()
    sim.p.send_signal(getattr(signal, signame))
    assert sim.p.wait(timeout=10) == 0, sim.output()
    assert time.monotonic() - t0 < 5
    assert "Traceback" not in sim.output()


def test_out_of_range_run_time_parameters_are_refused_and_the_node_lives(ros_context, domain,
                                                                         procs):
    """`ros2 param set /vbi_sim real_time_factor 1e308` (and other out-of-range values) is
    refused at set time with a reason; the node keeps running and takes a good value."""
    from diagnostic_msgs.msg import DiagnosticArray
    from rcl_interfaces.msg import Parameter as ParamMsg
    from rcl_interfaces.msg import ParameterType, ParameterValue
    from rcl_interfaces.srv import SetParameters

    node = rclpy.create_node("setter", context=ros_context)
    ex = SingleThreadedExecutor(context=ros_context)
    ex.add_node(node)
    diags = []
    node.create_subscription(DiagnosticArray, "/diagnostics", diags.append, 10)
    sim = procs("sim_node", f"scenario:={SMALL}", "real_time_factor:=0.5", "loop:=true",
                env=ros_env(domain))
    cli = node.create_client(SetParameters, "/vbi_sim/set_parameters")
    assert cli.wait_for_service(timeout_sec=30), sim.output()

    def set_double(name, value):
        req = SetParameters.Request(parameters=[ParamMsg(
            name=name, value=ParameterValue(type=ParameterType.PARAMETER_DOUBLE,
                                            double_value=value))])
        fut = cli.call_async(req)
        assert spin_until(ex, fut.done, timeout=10), sim.output()
        return fut.result().results[0]

    for name, bad in (("real_time_factor", 1e308), ("real_time_factor", float("inf")),
                      ("real_time_factor", float("nan")), ("real_time_factor", -1.0),
                      ("real_time_factor", 1e5), ("marker_scale", 1e308),
                      ("marker_scale", -2.0)):
        res = set_double(name, bad)
        assert not res.successful and name in res.reason, (name, bad, res.reason)
    assert spin_until(ex, lambda: len(diags) >= 2, timeout=20), sim.output()
    assert sim.p.poll() is None, sim.output()          # still alive
    assert set_double("real_time_factor", 3.0).successful
    n = len(diags)
    assert spin_until(ex, lambda: len(diags) >= n + 2, timeout=20), sim.output()
    assert sim.p.poll() is None and "failed" not in sim.output()


def test_a_burst_of_400_service_requests_is_answered(ros_context, domain, procs):
    """400 outstanding ~/pause + ~/resume requests from one client are all answered (the
    default service queue of 10 dropped 360 of them)."""
    node = rclpy.create_node("burst", context=ros_context)
    ex = SingleThreadedExecutor(context=ros_context)
    ex.add_node(node)
    sim = procs("sim_node", f"scenario:={SMALL}", "real_time_factor:=0.5", "loop:=true",
                env=ros_env(domain))
    from rclpy.qos import QoSProfile as Q
    clis = [node.create_client(Trigger, f"/vbi_sim/{n}", qos_profile=Q(depth=1000))
            for n in ("pause", "resume")]
    for c in clis:
        assert c.wait_for_service(timeout_sec=30), sim.output()
    futs = [clis[i % 2].call_async(Trigger.Request()) for i in range(400)]
    assert spin_until(ex, lambda: all(f.done() for f in futs), timeout=60), \
        (sum(f.done() for f in futs), sim.output())
    assert all(f.result().success for f in futs)
    assert sim.p.poll() is None


def test_unbounded_monitoring_run_republishes_the_ground_truth(ros_context, domain, procs):
    """An unbounded monitoring scenario (traffic, temperature, ambient, a growing crack) runs
    past its damage changes; the latched ground truth is re-published at each with
    damage_state / t_effective_s, and the state stream follows; SIGINT stops it cleanly.

    The ground truth is latched with depth 1: a subscriber that matches after the first
    change gets only the latest state (as any late joiner). So the run starts slowly
    (the first change 2 s of sim time = 100 s of wall time away), and once state 0 is
    here it is sped up to 20x at run time: the test waits on conditions, not on DDS
    discovery being faster than a sim-time interval (it failed so once under load)."""
    import signal

    from rcl_interfaces.msg import Parameter as ParamMsg
    from rcl_interfaces.msg import ParameterType, ParameterValue
    from rcl_interfaces.srv import SetParameters
    node = rclpy.create_node("watch_truth", context=ros_context)
    ex = SingleThreadedExecutor(context=ros_context)
    ex.add_node(node)
    gts, states = [], []
    node.create_subscription(get_message("std_msgs/msg/String"), "/vbi/ground_truth",
                             lambda m: gts.append(json.loads(m.data)),
                             QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE,
                                        durability=DurabilityPolicy.TRANSIENT_LOCAL))
    node.create_subscription(get_message("geometry_msgs/msg/Vector3Stamped"),
                             "/vbi/ground_truth/state", states.append,
                             QoSProfile(depth=500, reliability=ReliabilityPolicy.RELIABLE))
    sim = procs("sim_node", "scenario:=monitoring-hour", "real_time_factor:=0.02",
                "set:=['solver.duration=unbounded', 'damage.cracks.0.times=[2.0, 4.0]']",
                "publish_markers:=false", env=ros_env(domain))
    assert spin_until(ex, lambda: gts, timeout=120), sim.output()
    assert gts[0]["damage_state"] == 0 and gts[0]["unbounded"], (gts[0].get("damage_state"),
                                                                 sim.output())
    cli = node.create_client(SetParameters, "/vbi_sim/set_parameters")
    assert cli.wait_for_service(timeout_sec=60), sim.output()
    fut = cli.call_async(SetParameters.Request(parameters=[ParamMsg(
        name="real_time_factor",
        value=ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=20.0))]))
    assert spin_until(ex, fut.done, timeout=60) and fut.result().results[0].successful
    assert spin_until(ex, lambda: gts[-1].get("damage_state", 0) >= 3
                      and states and states[-1].vector.x >= 3, timeout=120), sim.output()
    eff = [g["t_effective_s"] for g in gts]
    assert eff == sorted(eff) and eff[1] == pytest.approx(2.0)
    # every change arrives (the node waits for the previous one's acknowledgement)
    assert [g["damage_state"] for g in gts] == list(range(len(gts)))
    sim.p.send_signal(signal.SIGINT)
    assert sim.p.wait(timeout=20) == 0, sim.output()
    assert "Traceback" not in sim.output()


def test_start_instant_clock_goes_out_before_the_first_chunk_and_only_once(ros_context):
    """publish_clock_now sends /clock at sim time 0 before the first chunk is computed (that
    chunk also loads the compiled kernels); the chunk does not send that instant again, so a
    subscriber sees exactly the headless /clock messages."""
    from rclpy.parameter import Parameter

    from vbi_ros.ros.sim_node import SimNode

    enc, expected = _headless_payloads(SMALL)
    clock = expected[enc.clock_topic]
    node = SimNode(context=ros_context, parameter_overrides=[Parameter("scenario", value=SMALL)])
    probe = rclpy.create_node("clock_probe", context=ros_context)
    try:
        got: list[bytes] = []
        probe.create_subscription(get_message("rosgraph_msgs/msg/Clock"), "/clock", got.append,
                                  QoSProfile(depth=100,
                                             reliability=ReliabilityPolicy.BEST_EFFORT),
                                  raw=True)   # /clock is best effort (the contract)
        ex = SingleThreadedExecutor(context=ros_context)
        ex.add_node(probe)
        ex.add_node(node)
        assert spin_until(ex, lambda: node.pubs["clock"].get_subscription_count() > 0, 20)
        node.publish_clock_now()
        assert spin_until(ex, lambda: got, 10)
        assert got == [clock[0][1]]          # sim time 0, before any step
        steps = int(round(0.05 / node.sim.dt))   # 0.05 s: several /clock periods
        node.advance(steps)
        t_end = node.sim.stamp_ns([node.sim.time])[0]
        want = [p for t, p in clock if t <= t_end]
        assert len(want) >= 3
        assert spin_until(ex, lambda: len(got) >= len(want), 10)
        assert got == want                   # the chunk's own t = 0 message was not re-sent
    finally:
        probe.destroy_node()
        node.destroy_node()
