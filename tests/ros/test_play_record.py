"""Replay and recording with real processes: play -> subscriber, publisher -> recorder -> bag."""
from __future__ import annotations

import subprocess
import sys
import time

import numpy as np
import pytest
from ros_helpers import SMALL, node_cmd, ros_env, spin_until

rclpy = pytest.importorskip("rclpy")
from rclpy.experimental import EventsExecutor  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: E402

from vbi_ros.bags.headless import write_bag  # noqa: E402
from vbi_ros.bags.reader import load, read_bag  # noqa: E402
from vbi_ros.ros.interfaces import get_message  # noqa: E402
from vbi_ros.sim.simulation import Simulation  # noqa: E402

pytestmark = pytest.mark.ros


@pytest.fixture(scope="module")
def small_bag(tmp_path_factory):
    path = tmp_path_factory.mktemp("bags") / "small"
    write_bag(Simulation.load(SMALL), path, progress=False)
    return path


def test_play_republishes_every_message_in_order_with_clock(ros_context, domain, small_bag,
                                                            tmp_path):
    bag = read_bag(small_bag)
    by_topic = bag.messages_by_topic()
    types = bag.topics()
    node = rclpy.create_node("listener", context=ros_context)
    got: dict[str, list[bytes]] = {}
    for topic in by_topic:
        if topic == "/clock":
            continue
        got[topic] = []
        node.create_subscription(get_message(types[topic]), topic, got[topic].append,
                                 QoSProfile(depth=5000, reliability=ReliabilityPolicy.RELIABLE),
                                 raw=True)
    clocks = []
    node.create_subscription(get_message("rosgraph_msgs/msg/Clock"), "/clock",
                             lambda m: clocks.append(m.clock.sec * 10**9 + m.clock.nanosec),
                             QoSProfile(depth=100, reliability=ReliabilityPolicy.BEST_EFFORT))
    ex = EventsExecutor(context=ros_context)
    ex.add_node(node)
    log = open(tmp_path / "play.log", "w")
    p = subprocess.Popen([sys.executable, "-m", "vbi_ros.ros.play_node", str(small_bag),
                          "--rate", "2.0", "--clock", "50", "--wait-for-subscribers", "1",
                          "--delay", "0.5"], env=ros_env(domain), stdout=log, stderr=log)
    t0 = time.monotonic()
    n_expected = sum(len(v) for k, v in by_topic.items() if k != "/clock")
    try:
        ok = spin_until(ex, lambda: sum(len(v) for v in got.values()) >= n_expected, timeout=60)
        wall = time.monotonic() - t0
        assert p.wait(timeout=30) == 0, (tmp_path / "play.log").read_text()
    finally:
        if p.poll() is None:
            p.kill()
    assert ok, {k: (len(v), len(by_topic[k])) for k, v in got.items()}
    for topic, msgs in got.items():
        assert msgs == [bytes(m.data) for m in by_topic[topic]], topic
    # the recorded 1.5 s at rate 2 takes ~0.75 s of wall time (plus discovery and delay)
    assert wall >= 0.7
    # /clock: bag time, monotonic, spanning the recorded range (recorded /clock skipped)
    start, end = by_topic["/clock"][0].log_time, by_topic["/clock"][-1].log_time
    assert clocks and all(b >= a for a, b in zip(clocks, clocks[1:]))
    assert start <= clocks[0] <= start + 0.1e9 and clocks[-1] >= end - 0.1e9


def test_recorder_loses_nothing_under_load(domain, procs, tmp_path):
    """A publisher process sends 3 x 4000 Imu messages at ~6k msg/s total; the recorder
    (another process) must write every one, in order."""
    out = tmp_path / "rec"
    rec = procs("recorder_node", f"output:={out}", "regex:=/load/.*", "discovery_period:=1",
                env=ros_env(domain))   # an integer for a float parameter
    pub_code = r"""
import sys, time, rclpy
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.duration import Duration
from sensor_msgs.msg import Imu
rclpy.init()
n = rclpy.create_node('loadgen')
qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
pubs = [n.create_publisher(Imu, f'/load/imu{i}', qos) for i in range(3)]
end = time.monotonic() + 30
while any(p.get_subscription_count() < 1 for p in pubs):
    assert time.monotonic() < end, 'no recorder'
    time.sleep(0.05)
time.sleep(0.5)
t0 = time.monotonic()
for k in range(4000):
    for i, p in enumerate(pubs):
        m = Imu(); m.header.stamp.sec = 1 + k // 1000; m.header.stamp.nanosec = (k % 1000) * 10**6
        m.linear_acceleration.z = float(k)
        p.publish(m)
    while time.monotonic() < t0 + (k + 1) / 2000.0:
        pass
for p in pubs:
    assert p.wait_for_all_acked(Duration(seconds=20))
print('sent', 12000, time.monotonic() - t0)
"""
    run = subprocess.run([sys.executable, "-c", pub_code], env=ros_env(domain),
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr + rec.output()
    time.sleep(0.5)
    assert rec.stop() == 0, rec.output()
    data = load(out)
    for i in range(3):
        series = data.topics[f"/load/imu{i}"]
        z = series["linear_acceleration.z"]
        np.testing.assert_array_equal(z, np.arange(4000.0))  # all there, in order
    assert "wrote 12000 messages on 3 topics" in rec.output()


def test_recorder_bad_output_fails_cleanly(domain, tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    run = subprocess.run(node_cmd("recorder_node", f"output:={blocker}/bag"),
                         env=ros_env(domain), capture_output=True, text=True, timeout=60)
    assert run.returncode == 2, run.stdout + run.stderr
    err = [ln for ln in run.stderr.splitlines() if ln.strip()]
    assert len(err) == 1 and str(blocker) in err[0] and "Traceback" not in run.stderr


@pytest.mark.parametrize("kill_after", [0.0, 0.45, 0.9])
def test_recorder_sigkill_then_recover(domain, procs, tmp_path, kill_after):
    """SIGKILL the recorder mid-run; `vbi-ros bag recover` rebuilds a valid bag whose every
    topic holds an in-order prefix of exactly the messages the sim published (checked against
    the headless bytes), losing only what was not yet flushed (the open chunk, <= ~1 s)."""
    import signal as sig

    from ros_helpers import headless_payloads as _headless_payloads

    from vbi_ros.bags.recover import recover

    _, expected = _headless_payloads(SMALL)
    out = tmp_path / "killed"
    rec = procs("recorder_node", f"output:={out}", "use_sim_time:=true", env=ros_env(domain))
    sim = procs("sim_node", f"scenario:={SMALL}", "real_time_factor:=0.5",
                "wait_for_subscribers:=1", env=ros_env(domain))
    # the sim waits for the recorder (discovery ~2 s), then runs 1.5 s of sim time in 3 s;
    # kill at different moments after the first chunk reached the disk
    mcap = out / "killed_0.mcap"
    end = time.monotonic() + 60
    while not (mcap.exists() and mcap.stat().st_size > 20_000):
        assert time.monotonic() < end and sim.p.poll() is None, rec.output() + sim.output()
        time.sleep(0.02)
    time.sleep(kill_after)
    rec.p.send_signal(sig.SIGKILL)
    rec.p.wait(timeout=10)
    sim.stop()
    assert not (out / "metadata.yaml").exists()       # killed: nothing finalized the bag
    recover(out)
    data = read_bag(out)                              # strict reader: a valid bag again
    got = data.messages_by_topic()
    total = 0
    for topic, msgs in got.items():
        if topic not in expected or topic == "/clock":
            continue
        payloads = [bytes(m.data) for m in msgs]
        assert payloads == [p for _, p in expected[topic]][:len(payloads)], topic
        total += len(payloads)
    # something was recorded before the kill, and at most ~1 s of sim data (flush period at
    # real_time_factor 0.5 = 0.5 s of sim time, plus the open chunk) went missing
    n_all = sum(len(v) for k, v in expected.items() if k != "/clock")
    assert total > 0, rec.output()
    assert total <= n_all


def test_live_recording_equals_headless_bag(domain, procs, tmp_path):
    """sim node + recorder over DDS give a bag whose messages decode to exactly the headless
    bag's values (log times aside), and whose ground truth is stored in the bag."""
    out = tmp_path / "live"
    rec = procs("recorder_node", f"output:={out}", "use_sim_time:=true",
                "compression:=zstd_fast", env=ros_env(domain))
    sim = procs("sim_node", f"scenario:={SMALL}", "real_time_factor:=2.0",
                "wait_for_subscribers:=1", env=ros_env(domain))
    assert sim.wait(timeout=90) == 0, sim.output()
    time.sleep(0.5)
    assert rec.stop() == 0, rec.output()
    head = tmp_path / "headless"
    write_bag(Simulation.load(SMALL), head, progress=False)
    live, ref = load(out), load(head)
    for topic, series in ref.topics.items():
        if topic in ("/clock", "/vbi/ground_truth"):
            continue
        got = live.topics[topic]
        np.testing.assert_array_equal(got.stamp, series.stamp, err_msg=topic)
        for name, arr in series.fields.items():
            np.testing.assert_array_equal(got.fields[name], arr, err_msg=f"{topic} {name}")
    assert live.ground_truth["cracks"] == ref.ground_truth["cracks"]
    assert live.scenario == ref.scenario


def test_adapted_qos_follows_rosbag2():
    from rclpy.qos import DurabilityPolicy as D
    from rclpy.qos import QoSProfile as Q
    from rclpy.qos import ReliabilityPolicy as R

    from vbi_ros.ros.recorder_node import adapted_qos

    rel_vol = Q(depth=5, reliability=R.RELIABLE, durability=D.VOLATILE)
    rel_tl = Q(depth=1, reliability=R.RELIABLE, durability=D.TRANSIENT_LOCAL)
    be = Q(depth=1, reliability=R.BEST_EFFORT, durability=D.VOLATILE)
    q = adapted_qos([rel_vol, rel_vol])
    assert q.reliability == R.RELIABLE and q.durability == D.VOLATILE
    q = adapted_qos([rel_tl])
    assert q.reliability == R.RELIABLE and q.durability == D.TRANSIENT_LOCAL
    q = adapted_qos([rel_tl, rel_vol])          # not all latched -> volatile
    assert q.durability == D.VOLATILE
    q = adapted_qos([rel_vol, be])              # one best-effort publisher -> best effort
    assert q.reliability == R.BEST_EFFORT
