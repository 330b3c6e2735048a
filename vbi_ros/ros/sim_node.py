"""``vbi_sim``: the simulation node (``ros2 run vbi_ros sim_node``).

Thin by design: it drives :class:`vbi_ros.sim.simulation.Simulation` (the same stepping object
the headless path uses) at a real-time factor and publishes what it produces, already
serialized, so the published bytes equal the headless bag's bytes for the same scenario/seed.

Parameters: ``scenario`` (preset name or YAML path; default the built-in scenario),
``real_time_factor`` (1.0; 0 = as fast as possible; changeable at run time), ``loop`` (repeat
crossings, each with a new seed), ``seed`` (-1 = the scenario's), ``publish_clock`` (true),
``step_size`` (solver steps per ``~/step`` call; 0 = one sample period of the fastest sensor),
``set`` (list of ``dotted.path=value`` scenario overrides), ``exit_when_done`` (true: exit 0
once a non-looping run has finished and every subscriber has acknowledged its data),
``wait_for_subscribers`` (0; N > 0 holds sim time at 0 until every sensor topic and the
ground truth have N subscribers, e.g. a recorder, at most ``wait_timeout`` s; /vbi/markers
is waited for at most 2 s more), ``marker_scale`` (deflection exaggeration of /vbi/markers;
0 = auto; changeable at run time), ``publish_markers`` (true), ``flow_control`` (true: before a reliable publisher would
overwrite a sample a subscriber has not acknowledged, the sim waits -- it slows down
rather than drops; see :mod:`vbi_ros.ros.flow`).

Every message of a topic is counted; ``/diagnostics`` carries the counts (status
``vbi_sim: published``, one value per topic) so a recorder can prove it got every one.

Services (std_srvs/srv/Trigger): ``~/pause``, ``~/resume``, ``~/step``, ``~/reset``.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from typing import Any

import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from rclpy.parameter import Parameter
from std_msgs.msg import String
from std_srvs.srv import Trigger

from vbi_ros.errors import ConfigError
from vbi_ros.ros.flow import FlowGate, all_acked, per_chunk, use_fast_heartbeats
from vbi_ros.ros.interfaces import as_number, declare_number, get_message, string_list_parameter
from vbi_ros.ros.process import run_node
from vbi_ros.ros.qos import qos_from_dict
from vbi_ros.sim.pacing import Pacer

NODE_NAME = "vbi_sim"
#: name of the /diagnostics status whose values are messages published per topic (the
#: recorder's loss check reads it: vbi_ros.ros.recorder_node.PUBLISHED_STATUS)
PUBLISHED_STATUS = f"{NODE_NAME}: published"
#: most simulated seconds advanced (and published) per loop turn at a real-time factor <= 1
#: (the pacer allows up to 5x that above real time, so per-chunk costs -- filters, encoders --
#: do not cap a high factor; measured: docs/performance.md, "Costs behind code choices")
MAX_CHUNK_S = 0.05
#: with wait_for_subscribers, how long (s) to wait in addition for /vbi/markers subscribers
MARKER_GRACE_S = 2.0
#: largest real_time_factor accepted (0 = flat out is the way to ask for "as fast as it goes")
MAX_REAL_TIME_FACTOR = 1e4
#: largest marker_scale accepted (deflections of mm times this stay far from overflow)
MAX_MARKER_SCALE = 1e6
#: pending service requests kept per service (rclpy's default of 10 dropped the rest of a
#: burst); beyond this many outstanding requests of one client, the oldest are dropped
SERVICE_QUEUE_DEPTH = 1000
#: how long one flow-control wait may block the loop (services, signals stay responsive)
FLOW_WAIT_S = 0.05
#: at the end of a run, how long (s) to wait for subscribers to acknowledge everything
DRAIN_TIMEOUT_S = 60.0
#: how often (s) to log that the sim is held by subscribers that do not acknowledge
FLOW_WARN_S = 5.0
#: with flow_control, how long (s) a ground-truth re-publication waits for the previous one
#: to be acknowledged by every subscriber (DDS acknowledges within a heartbeat, ~20 ms)
GROUND_TRUTH_WAIT_S = 5.0


def check_factor(value) -> float:
    """``real_time_factor`` as a float in [0, MAX_REAL_TIME_FACTOR] (ConfigError otherwise)."""
    f = as_number("real_time_factor", value)
    if not (0.0 <= f <= MAX_REAL_TIME_FACTOR):
        raise ConfigError(f"parameter 'real_time_factor' must be between 0 (as fast as possible) "
                         f"and {MAX_REAL_TIME_FACTOR:g}, got {value!r}")
    return f


def check_marker_scale(value) -> float:
    """``marker_scale`` as a float in [0, MAX_MARKER_SCALE] (0 = automatic)."""
    f = as_number("marker_scale", value)
    if not (0.0 <= f <= MAX_MARKER_SCALE):
        raise ConfigError(f"parameter 'marker_scale' must be between 0 (automatic) and "
                         f"{MAX_MARKER_SCALE:g}, got {value!r}")
    return f


class SimNode(Node):
    """Publishes a :class:`Simulation`'s streams in simulated time."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(NODE_NAME, **kwargs)
        self.declare_parameter("scenario", "default")
        rtf = check_factor(declare_number(
            self, "real_time_factor", 1.0,
            f"sim seconds per wall second (0 = as fast as possible; at most "
            f"{MAX_REAL_TIME_FACTOR:g})"))
        self.declare_parameter("loop", False)
        self.declare_parameter("seed", -1)
        self.declare_parameter("publish_clock", True)
        self.declare_parameter("step_size", 0)
        self.declare_parameter("set", Parameter.Type.STRING_ARRAY)
        self.declare_parameter("exit_when_done", True)
        self.declare_parameter("wait_for_subscribers", 0)
        self.wait_timeout = declare_number(self, "wait_timeout", 30.0,
                                           "s to wait for wait_for_subscribers")
        marker_scale = check_marker_scale(declare_number(
            self, "marker_scale", 0.0, "deflection exaggeration of /vbi/markers (0 = automatic)"))
        self.declare_parameter("publish_markers", True)
        self.declare_parameter("flow_control", True)
        if not self.wait_timeout > 0 or self.wait_timeout > 1e6:
            raise ConfigError(f"parameter 'wait_timeout' must be > 0 and <= 1e6 s, got "
                             f"{self.wait_timeout:g}")

        # the numerical stack and the scenario models (~0.8 s of imports) come after the Node:
        # its DDS participant is then up in time for the first announcements of a subscriber
        # started just before this process (missed, Fast DDS waits ~3 s for the next ones;
        # benchmarks/bench_startup.py)
        from vbi_ros.bags.markers import MarkerStream
        from vbi_ros.bags.streams import StreamEncoder
        from vbi_ros.sim.simulation import Simulation

        p = self.get_parameter
        seed = int(p("seed").value)
        overrides = string_list_parameter(self, "set")
        self.sim = Simulation.load(str(p("scenario").value), overrides=overrides,
                                   seed=None if seed < 0 else seed)
        self.loop = bool(p("loop").value)
        self.exit_when_done = bool(p("exit_when_done").value)
        self.wait_for_subscribers = int(p("wait_for_subscribers").value)
        if self.wait_for_subscribers < 0:
            raise ConfigError(f"parameter 'wait_for_subscribers' must be >= 0, got "
                             f"{self.wait_for_subscribers}")
        self.flow_control = bool(p("flow_control").value)
        self.publish_clock = bool(p("publish_clock").value)
        self.pacer = Pacer(self.sim.dt, rtf,
                           max_chunk=max(1, int(round(MAX_CHUNK_S / self.sim.dt))))
        step_size = int(p("step_size").value)
        if step_size < 0 or step_size > self.pacer.max_chunk:
            raise ConfigError(f"parameter 'step_size' must be between 0 (one sample period of "
                             f"the fastest sensor) and {self.pacer.max_chunk} solver steps, got "
                             f"{step_size}")
        self.step_size = step_size if step_size > 0 else self.sim.fastest_sample_steps
        self.finished = False
        self.stopped = False     # stopped by a signal: no more messages will come
        self.run_index = 0

        self.encoder = StreamEncoder(self.sim)
        self.pubs = {}
        self.gate = FlowGate()
        self.published: dict[str, int] = {}     # topic -> messages published so far
        self._rates: dict[str, float] = {}      # key -> messages per sim second
        for st in self.encoder.streams:
            if st.key == "clock" and not self.publish_clock:
                continue
            self.pubs[st.key] = self.create_publisher(get_message(st.msgtype), st.topic,
                                                      qos_from_dict(st.qos))
            self._rates[st.key] = st.rate_hz
            if st.qos.get("reliability") == "reliable":   # /clock is best effort: not counted
                self.published[st.topic] = 0
                self.gate.add(st.key, self.pubs[st.key], st.qos.get("depth", 10))
        self._topic_of = {st.key: st.topic for st in self.encoder.streams}
        enc = self.encoder
        self.gt_pub = self.create_publisher(String, enc.ground_truth_topic,
                                            qos_from_dict(enc.ground_truth_qos))
        # latched, keep-last depth 1: a re-publication (damage change) would replace the
        # previous one before a subscriber acknowledged it (flow control: _publish_ground_truth)
        self.gate.add("ground_truth", self.gt_pub, enc.ground_truth_qos.get("depth", 1))
        self.diag_pub = self.create_publisher(DiagnosticArray, enc.diagnostics_topic,
                                              qos_from_dict(enc.diagnostics_qos))
        self.markers = None
        if bool(p("publish_markers").value):
            self.markers = MarkerStream(self.sim, marker_scale)
            self.marker_pub = self.create_publisher(get_message(self.markers.msgtype),
                                                    self.markers.topic,
                                                    qos_from_dict(self.markers.qos))
            self._rates["markers"] = self.markers.rate_hz
            if self.markers.qos.get("reliability") == "reliable":
                self.published[self.markers.topic] = 0
                self.gate.add("markers", self.marker_pub, self.markers.qos.get("depth", 10))
        self._held_since: float | None = None   # since when flow control holds the sim
        self._publish_ground_truth()

        from rclpy.qos import QoSProfile
        srv_qos = QoSProfile(depth=SERVICE_QUEUE_DEPTH)
        self.create_service(Trigger, "~/pause", self._srv_pause, qos_profile=srv_qos)
        self.create_service(Trigger, "~/resume", self._srv_resume, qos_profile=srv_qos)
        self.create_service(Trigger, "~/step", self._srv_step, qos_profile=srv_qos)
        self.create_service(Trigger, "~/reset", self._srv_reset, qos_profile=srv_qos)
        self.add_on_set_parameters_callback(self._on_params)
        self.create_timer(1.0, self._publish_diagnostics)
        self._wall0, self._advanced = time.monotonic(), 0.0  # sim seconds since last report
        self._start_logged = False
        self._clock_early: bytes | None = None   # /clock bytes sent by publish_clock_now

    def publish_clock_now(self) -> None:
        """Publish /clock at the current sim time before the next chunk is computed (at the
        start: the first chunk also loads the compiled kernels, 0.2-0.3 s). That chunk's own
        /clock at the same instant is then not published again."""
        pub = self.pubs.get("clock")
        if pub is None:
            return
        clk = self.encoder.by_key["clock"]
        data = clk.encoder.encode(self.sim.stamp_ns([self.sim.time]))[0].tobytes()
        pub.publish(data)
        self._clock_early = data

    def log_start(self) -> None:
        """Log the scenario's warnings and what runs, once, before the first messages:
        rclpy's first log call in a process costs ~0.1-0.3 s (it maps every loaded module to
        its file to name the caller); made after the first /clock it stalled sim time that
        long and the pacer then caught up in a burst (a subscriber's sim-time timer skipped
        periods)."""
        if self._start_logged:
            return
        self._start_logged = True
        for w in self.sim.warnings:
            self.get_logger().warn(w)
        self.get_logger().info(
            f"scenario '{self.sim.name}': {len(self.encoder.streams)} topics, dt={self.sim.dt:g} s, "
            f"duration={self.sim.duration:g} s, real_time_factor={self.pacer.real_time_factor:g}")

    # -- publishing ----------------------------------------------------------------------
    def _publish_ground_truth(self, gt: dict | None = None) -> None:
        """The latched ground truth (``gt``, default: the state in force now). With
        flow_control, a re-publication first waits (at most :data:`GROUND_TRUTH_WAIT_S`)
        until every subscriber acknowledged the previous one: the latched history keeps
        one message, so two damage changes in quick succession (a growing crack at a high
        real-time factor) would otherwise replace one a subscriber had not received yet."""
        if self.flow_control and self.gate.full("ground_truth") and \
                not self.gate.wait_key("ground_truth", GROUND_TRUTH_WAIT_S):
            self.get_logger().warn(
                f"a subscriber of {self.encoder.ground_truth_topic} has not acknowledged the "
                f"previous ground truth within {GROUND_TRUTH_WAIT_S:g} s; publishing the next")
        self.gt_pub.publish(String(data=json.dumps(self.sim.ground_truth() if gt is None
                                                   else gt)))
        self.gate.sent("ground_truth")
        self.published[self.encoder.ground_truth_topic] = \
            self.published.get(self.encoder.ground_truth_topic, 0) + 1

    def upcoming(self, n_steps: int) -> dict[str, int]:
        """Most messages per publisher key that advancing ``n_steps`` can publish."""
        span = n_steps * self.sim.dt
        return {k: per_chunk(r, span) for k, r in self._rates.items()}

    def flow_ready(self, n_steps: int, timeout_s: float = FLOW_WAIT_S) -> bool:
        """True when every reliable publisher's history has room for ``n_steps`` more steps'
        messages without overwriting unacknowledged ones (waits up to ``timeout_s``)."""
        if not self.flow_control:
            return True
        ok = self.gate.wait(self.upcoming(n_steps), timeout_s)
        now = time.monotonic()
        if ok:
            self._held_since = None
        elif self._held_since is None:
            self._held_since = self._warned = now
        elif now - self._warned >= FLOW_WARN_S:
            self._warned = now
            held = ", ".join(self._topic_of.get(k, "/vbi/markers")
                             for k in self.gate.blocked(self.upcoming(n_steps)))
            self.get_logger().warn(
                f"holding sim time at {self.sim.time:.3f} s for {now - self._held_since:.0f} s: "
                f"subscribers of {held} have not acknowledged (flow_control)")
        return ok

    def advance(self, n_steps: int) -> None:
        """Advance the simulation and publish every message it produced, in stamp order."""
        if n_steps <= 0 or self.finished:
            return
        n_steps = min(n_steps, self.sim.steps_left)
        if self.markers is not None:
            self.markers.prepare()
        batch = self.sim.advance(n_steps)
        self._advanced += n_steps * self.sim.dt
        sent: dict[str, int] = {}
        for key, data in self.encoder.encode_merged(batch):
            if key == "clock" and data == self._clock_early:
                self._clock_early = None   # published by publish_clock_now already
                continue
            pub = self.pubs.get(key)
            if pub is not None:
                pub.publish(data)
                sent[key] = sent.get(key, 0) + 1
        if self.markers is not None:
            frames = self.markers.encode(batch)[1]
            for data in frames:
                self.marker_pub.publish(data)
            if frames:
                sent["markers"] = len(frames)
        for key, n in sent.items():
            self.gate.sent(key, n)
            topic = self._topic_of.get(key, self.markers.topic if self.markers else key)
            if topic in self.published:
                self.published[topic] += n
        for _, gt in self.sim.ground_truth_changes():   # a damage change took effect
            self._publish_ground_truth(gt)
        if self.sim.done:
            self._on_run_done()

    def _on_run_done(self) -> None:
        if self.loop:
            self.run_index += 1
            self.sim.reset(seed=self.sim.seed + 1)
            self._publish_ground_truth()
            self.get_logger().info(f"crossing {self.run_index} done; new seed {self.sim.seed}")
        else:
            self.finished = True
            self.get_logger().info(f"run finished at sim time {self.sim.time:.3f} s")
            self._publish_diagnostics()   # final counts, for a recorder's loss check

    def _publish_diagnostics(self) -> None:
        wall = time.monotonic() - self._wall0
        achieved = self._advanced / wall if wall > 0 else 0.0
        self._wall0, self._advanced = time.monotonic(), 0.0
        status = self.sim.status()
        st = DiagnosticStatus(name=f"{NODE_NAME}: simulation", hardware_id=self.sim.name)
        lift = status.get("liftoff_wheels", [])
        if lift:
            st.level, st.message = DiagnosticStatus.WARN, "wheel lift-off: " + ", ".join(lift)
        elif self.finished:
            st.level, st.message = DiagnosticStatus.OK, "finished"
        elif self.pacer.paused:
            st.level, st.message = DiagnosticStatus.OK, "paused"
        else:
            st.level, st.message = DiagnosticStatus.OK, "running"
        values = {
            "sim_time_s": f"{self.sim.time:.6f}",
            "steps": str(self.sim.step_count),
            "real_time_factor_target": f"{self.pacer.real_time_factor:g}",
            "real_time_factor_achieved": f"{achieved:.3f}",
            "vehicles_on_bridge": str(status.get("vehicles_on_bridge", 0)),
            "liftoff_wheels": ",".join(lift),
            "run_index": str(self.run_index),
            "seed": str(self.sim.seed),
        }
        for key in ("damage_state", "modulus_ratio", "vehicles_total"):   # monitoring runs
            if key in status:
                values[key] = str(status[key])
        st.values = [KeyValue(key=k, value=v) for k, v in values.items()]
        # message "final" once a non-looping run has published everything: a recorder that
        # got it can prove it has every message
        counts = DiagnosticStatus(name=PUBLISHED_STATUS, hardware_id=self.sim.name,
                                  message="final" if self.finished or self.stopped
                                  else "running")
        counts.values = [KeyValue(key=t, value=str(n)) for t, n in self.published.items()]
        msg = DiagnosticArray(status=[st, counts])
        ns = int(self.sim.stamp_ns(self.sim.time))
        msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(ns, 1_000_000_000)
        self.diag_pub.publish(msg)

    # -- services and parameters ---------------------------------------------------------
    def _srv_pause(self, _req, res):
        self.pacer.pause()
        res.success, res.message = True, f"paused at sim time {self.sim.time:.6f} s"
        return res

    def _srv_resume(self, _req, res):
        self.pacer.resume()
        res.success, res.message = True, f"resumed at sim time {self.sim.time:.6f} s"
        return res

    def _srv_step(self, _req, res):
        if not self.pacer.paused:
            res.success, res.message = False, "pause first (~/pause), then step"
            return res
        if self.finished:
            res.success, res.message = False, "the run has finished (~/reset starts again)"
            return res
        if not self.flow_ready(self.step_size, timeout_s=1.0):
            res.success, res.message = False, ("subscribers have not acknowledged the samples "
                                               "sent so far (flow_control); try again")
            return res
        self.advance(self.step_size)
        res.success = True
        res.message = f"advanced {self.step_size} steps to sim time {self.sim.time:.6f} s"
        return res

    def _srv_reset(self, _req, res):
        self.sim.reset()
        self.finished = False
        if not self.pacer.paused:
            self.pacer.resume()  # restart the schedule at the new t = 0
        self._publish_ground_truth()
        res.success, res.message = True, f"reset to sim time {self.sim.time:.6f} s"
        return res

    def _on_params(self, params):
        for prm in params:
            if prm.name == "real_time_factor":
                try:
                    self.pacer.set_factor(check_factor(prm.value))
                except ConfigError as exc:   # anything else is a bug, not a refusal
                    return SetParametersResult(successful=False, reason=str(exc))
            elif prm.name == "marker_scale":
                if self.markers is None:
                    return SetParametersResult(successful=False,
                                               reason="publish_markers is false")
                try:
                    self.markers.set_scale(check_marker_scale(prm.value))
                except ConfigError as exc:   # anything else is a bug, not a refusal
                    return SetParametersResult(successful=False, reason=str(exc))
            elif prm.name in ("scenario", "seed", "set", "publish_clock", "publish_markers",
                              "wait_timeout", "step_size", "loop", "exit_when_done",
                              "wait_for_subscribers", "flow_control"):
                return SetParametersResult(
                    successful=False, reason=f"{prm.name} is read at start only")
        return SetParametersResult(successful=True)

    def subscribers_ready(self) -> bool:
        """True once every sensor topic and the ground truth have ``wait_for_subscribers``
        matched subscribers (/clock and /diagnostics are not waited for)."""
        n = self.wait_for_subscribers
        pubs = [p for k, p in self.pubs.items() if k != "clock"] + [self.gt_pub]
        return all(pub.get_subscription_count() >= n for pub in pubs)

    def drained(self, timeout_s: float = 5.0) -> bool:
        """Wait until every reliable subscriber acknowledged what was published (at most
        ``timeout_s`` in all)."""
        extra = [self.marker_pub] if self.markers is not None else []
        return all_acked([*self.pubs.values(), self.gt_pub, self.diag_pub, *extra], timeout_s)


def _parse_cli(argv):
    parser = argparse.ArgumentParser(
        prog="sim_node",
        description="vbi_ros simulation node: a cracked bridge under moving vehicles, published "
                    "in simulated time. ROS parameters: --ros-args -p scenario:=NAME|FILE "
                    "-p real_time_factor:=1.0 -p loop:=false -p seed:=-1 -p publish_clock:=true "
                    "-p step_size:=0 -p exit_when_done:=true -p marker_scale:=0.0 "
                    "-p \"set:=['a.b=1']\"")
    return parser.parse_known_args(argv)


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    _parse_cli(rclpy.utilities.remove_ros_args(args=argv))
    use_fast_heartbeats()
    return run_node("sim_node", argv, SimNode, _run)


def _run(node: SimNode, stopped) -> int:
    from rclpy.executors import SingleThreadedExecutor
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    if node.wait_for_subscribers == 0:
        # sim time 0 is out as soon as the node is built (a subscriber's first /clock 0.2-0.3 s
        # sooner); a node that waits for its recorder sends it with the first chunk, once
        # the recorder is there to keep it
        node.publish_clock_now()
    node.log_start()
    if node.wait_for_subscribers > 0:
        deadline = time.monotonic() + node.wait_timeout
        while not stopped() and not node.subscribers_ready():
            if time.monotonic() > deadline:
                print(f"sim_node: error: fewer than {node.wait_for_subscribers} subscribers "
                      f"on some topics after {node.wait_timeout:g} s", file=sys.stderr)
                return 3
            executor.spin_once(timeout_sec=0.05)
        # /vbi/markers is a view, not data: give a recorder that is subscribing to
        # everything a moment to match it too, but never hold the run for it
        grace = time.monotonic() + MARKER_GRACE_S
        while (not stopped() and node.markers is not None and time.monotonic() < grace
               and node.marker_pub.get_subscription_count() < node.wait_for_subscribers):
            executor.spin_once(timeout_sec=0.05)
    # sim time 0 is now: the set-up since the pacer was made (node, start log: 0.1-0.5 s)
    # is not caught up in a burst of chunks (a subscriber matching in the meantime would
    # find sim time seconds ahead at a high real_time_factor)
    if not node.pacer.paused:
        node.pacer.resume()
    while not stopped() and rclpy.ok():
        executor.spin_once(timeout_sec=min(0.01, node.pacer.seconds_until_due()))
        # flow control: advance only when every reliable publisher has room for a whole
        # chunk; otherwise the pacer's schedule runs on and the sim falls behind it
        if node.finished or node.pacer.paused or node.flow_ready(node.pacer.chunk):
            node.advance(node.pacer.due())
        if node.finished and node.exit_when_done:
            if not node.drained(DRAIN_TIMEOUT_S):
                node.get_logger().error(
                    f"some subscribers did not acknowledge every message within "
                    f"{DRAIN_TIMEOUT_S:g} s of the end; they may have missed the last ones")
                return 4
            break
    if not node.finished:   # stopped mid-run: the counts so far are the final ones
        node.stopped = True
        node._publish_diagnostics()
        node.drained(2.0)
    return 0


if __name__ == "__main__":
    sys.exit(main())
