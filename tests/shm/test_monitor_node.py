"""monitor_node over real DDS: accelerometer messages in (the bytes of a bag), the harness
topics out, equal to `vbi-ros monitor` on that bag."""
import json
import os
import signal
import subprocess
import time

import numpy as np
import pytest
from synth import accel_bag, modal_response

from vbi_ros.bags import load
from vbi_ros.bags.cdr import decode_string
from vbi_ros.bags.reader import read_bag
from vbi_ros.ros.spawn import node_command, node_env
from vbi_ros.shm.bagrun import monitor_bag
from vbi_ros.shm.config import MonitorConfig
from vbi_ros.shm.messages import Encoder

rclpy = pytest.importorskip("rclpy")
pytestmark = pytest.mark.ros

CFG = MonitorConfig(window_s=30.0, step_s=15.0, decimate=1, br=10, ordmax=12,
                    training_windows=3, alarm_after=1, clear_after=1)
SENSORS = ("A1", "A2", "A3")


def _params(cfg):
    """The pipeline's parameters; no `sensors`: the node discovers the accelerometers."""
    out = ["discovery_s:=1.0"]
    for k, v in cfg.as_dict().items():
        out.append(f"{k}:={v!r}")
    return out


@pytest.mark.slow
def test_node_publishes_what_monitor_writes_for_the_same_samples(tmp_path):
    pytest.importorskip("pyoma2")
    fs = 50.0
    y = modal_response(fs, 90.0, [2.7, 4.8, 6.4], [0.01, 0.015, 0.02], seed=3)
    t = np.arange(len(y)) / fs
    bag = accel_bag(tmp_path / "in", t, y, SENSORS)
    expected = monitor_bag(bag, CFG).results
    assert len(expected) == 5                     # windows ending at 30, 45, ..., 90 s
    enc = Encoder(load(bag).sim_epoch)
    raw = read_bag(bag).messages_by_topic()

    domain = 60 + os.getpid() % 100
    env = node_env(domain)
    log = open(tmp_path / "monitor.log", "w")
    proc = subprocess.Popen(node_command("monitor_node", *_params(CFG)), env=env,
                            stdout=log, stderr=subprocess.STDOUT)
    ctx = rclpy.context.Context()
    rclpy.init(context=ctx, domain_id=domain)
    try:
        from diagnostic_msgs.msg import DiagnosticArray
        from geometry_msgs.msg import Vector3Stamped
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.qos import DurabilityPolicy, QoSProfile
        from sensor_msgs.msg import Imu
        from std_msgs.msg import String
        node = rclpy.create_node("test_feeder", context=ctx)
        ex = SingleThreadedExecutor(context=ctx)
        ex.add_node(node)
        got = {"modes": [], "ind": [], "alarm": [], "diag": []}
        node.create_subscription(String, "/vbi/shm/modes", got["modes"].append, 100, raw=True)
        node.create_subscription(Vector3Stamped, "/vbi/shm/damage_indicator",
                                 got["ind"].append, 100, raw=True)
        node.create_subscription(DiagnosticArray, "/vbi/shm/alarm", got["alarm"].append,
                                 QoSProfile(depth=100,
                                            durability=DurabilityPolicy.TRANSIENT_LOCAL),
                                 raw=True)
        node.create_subscription(DiagnosticArray, "/diagnostics", got["diag"].append, 10)
        qos = QoSProfile(depth=5000)
        pubs = {sid: node.create_publisher(Imu, f"/vbi/bridge/accel/{sid}", qos)
                for sid in SENSORS}

        def spin_until(pred, timeout):
            end = time.monotonic() + timeout
            while time.monotonic() < end and not pred():
                ex.spin_once(timeout_sec=0.05)
                assert proc.poll() is None, (tmp_path / "monitor.log").read_text()
            return pred()

        assert spin_until(lambda: all(p.get_subscription_count() >= 1 for p in pubs.values())
                          and node.count_publishers("/vbi/shm/modes") >= 1, 30.0)
        # publish the bag's bytes in time order, 1 s of samples every 20 ms (50x real time)
        per = {sid: [m.data for m in raw[f"/vbi/bridge/accel/{sid}"]] for sid in SENSORS}
        n = len(per["A1"])
        for lo in range(0, n, int(fs)):
            for sid in SENSORS:
                for d in per[sid][lo:lo + int(fs)]:
                    pubs[sid].publish(d)
            ex.spin_once(timeout_sec=0.02)
        assert spin_until(lambda: len(got["alarm"]) >= len(expected), 120.0), \
            (tmp_path / "monitor.log").read_text()
        def windows_in_diag():
            return got["diag"] and {kv.key: kv.value for kv in got["diag"][-1].status[0].values
                                    }["windows"] == str(len(expected))
        assert spin_until(windows_in_diag, 5.0)
    finally:
        proc.send_signal(signal.SIGINT)
        try:
            rc = proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            proc.kill()
            rc = proc.wait()
        log.close()
        rclpy.shutdown(context=ctx)
    text = (tmp_path / "monitor.log").read_text()
    assert rc == 0, text
    assert len(got["modes"]) == len(expected)
    for r, m, i, a in zip(expected, got["modes"], got["ind"], got["alarm"]):
        assert json.loads(decode_string(m)) == json.loads(decode_string(enc.modes(r, SENSORS)))
        assert bytes(i) == enc.indicator(r)
        assert bytes(a)[:len(enc.alarm(r))] == enc.alarm(r)
    states = [r.state for r in expected]
    assert states[:3] == ["training"] * 3 and states[3:] != ["training"] * 2
    diag = got["diag"][-1].status[0]
    assert diag.name == "vbi_monitor: pipeline"
    assert {kv.key: kv.value for kv in diag.values}["windows"] == str(len(expected))


BLOCK = r"""
import importlib.abc, sys
class Block(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] == "pyoma2":
            raise ImportError("blocked")
sys.meta_path.insert(0, Block())
from vbi_ros.ros.monitor_node import main
sys.exit(main(sys.argv[1:]))
"""


def test_node_bad_input_is_one_line_exit_2():
    import sys
    env = node_env(60 + (os.getpid() + 1) % 100)
    run = subprocess.run([sys.executable, "-c", BLOCK], env=env, capture_output=True,
                         text=True, timeout=60)
    assert run.returncode == 2
    assert run.stderr.strip().splitlines() == [
        "monitor_node: error: modal identification needs pyOMA2, which is not installed: "
        "pip install 'vbi_ros[shm]'"]
    pytest.importorskip("pyoma2")
    run = subprocess.run(node_command("monitor_node", "window_s:=-5.0"), env=env,
                         capture_output=True, text=True, timeout=60)
    assert run.returncode == 2
    (line,) = run.stderr.strip().splitlines()
    assert line.startswith("monitor_node: error: window_s -5 must be > 0 s")


def test_diagnostics_are_not_repeated_while_sim_time_stands_still():
    """Before the sim starts (no /clock, sim time 0) the same report with the same stamp
    would be logged twice at one sim time by a recorder: it is sent once, then again only
    when it changes."""
    pytest.importorskip("pyoma2")
    from rclpy.parameter import Parameter

    from vbi_ros.ros.monitor_node import MonitorNode
    ctx = rclpy.context.Context()
    rclpy.init(context=ctx, domain_id=60 + os.getpid() % 100)
    try:
        node = MonitorNode(context=ctx, parameter_overrides=[
            Parameter("use_sim_time", Parameter.Type.BOOL, True)])
        sent = []
        node.diag_pub.publish = sent.append
        for _ in range(3):
            node._diagnostics()
        assert len(sent) == 1
        assert sent[0].status[0].message == "waiting for accelerometer samples"
        node.results = 1                      # the report changes: sent again
        node._diagnostics()
        node._diagnostics()
        assert len(sent) == 2
        node.close()
        node.destroy_node()
    finally:
        rclpy.shutdown(context=ctx)
