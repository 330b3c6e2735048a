"""A temperature sensor over DDS (ROS_DOMAIN_ID from the fixtures): the sim node publishes sensor_msgs/msg/Temperature on
/vbi/bridge/temperature/<id>, byte for byte what the headless path writes; rclpy's own
message class reads the reference temperature plus noise and the noise variance."""
from __future__ import annotations

import numpy as np
import pytest
import yaml
from ros_helpers import SMALL, ros_env, spin_until
from ros_helpers import headless_payloads as _headless_payloads

rclpy = pytest.importorskip("rclpy")
from rclpy.experimental import EventsExecutor  # noqa: E402
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy  # noqa: E402
from rclpy.serialization import deserialize_message  # noqa: E402

from vbi_ros.physics.environment import T_REF  # noqa: E402
from vbi_ros.ros.interfaces import get_message  # noqa: E402

pytestmark = pytest.mark.ros

TOPIC = "/vbi/bridge/temperature/T1"
RMS = 0.05


def test_the_sim_node_publishes_the_temperature_stream(ros_context, domain, procs, tmp_path):
    scn = yaml.safe_load(open(SMALL))
    scn["sensors"].append({"id": "T1", "type": "temperature", "x": 10.0, "rate": 10.0,
                           "noise": {"rms": RMS}})
    path = tmp_path / "small_temperature.yaml"
    path.write_text(yaml.safe_dump(scn))
    enc, expected = _headless_payloads(str(path))
    (stream,) = [s for s in enc.streams if s.topic == TOPIC]
    assert stream.msgtype == "sensor_msgs/msg/Temperature"
    node = rclpy.create_node("probe", context=ros_context)
    received: dict[str, list[bytes]] = {}
    for s in enc.streams:   # every sensor topic: the node waits for a subscriber on each
        if s.key != "clock":
            received[s.topic] = []
            node.create_subscription(get_message(s.msgtype), s.topic, received[s.topic].append,
                                     QoSProfile(depth=5000,
                                                reliability=ReliabilityPolicy.RELIABLE),
                                     raw=True)
    node.create_subscription(get_message(enc.ground_truth_type), enc.ground_truth_topic,
                             lambda msg: None,
                             QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                                        durability=DurabilityPolicy.TRANSIENT_LOCAL))
    got = received[TOPIC]
    ex = EventsExecutor(context=ros_context)
    ex.add_node(node)
    sim = procs("sim_node", f"scenario:={path}", "real_time_factor:=4",
                "wait_for_subscribers:=1", env=ros_env(domain))
    done = spin_until(ex, lambda: len(got) >= len(expected[TOPIC]), timeout=60)
    rc = sim.wait(timeout=30)
    assert rc == 0, sim.output()
    assert done, (len(got), len(expected[TOPIC]))
    assert got == [p for _, p in expected[TOPIC]]
    msgs = [deserialize_message(b, get_message(stream.msgtype)) for b in got]
    temps = np.array([m.temperature for m in msgs])
    assert {m.header.frame_id for m in msgs} == {"T1"}
    assert {m.variance for m in msgs} == {RMS**2}
    # 10 Hz noise of RMS around T_ref: every sample within 6 sigma, and not all equal
    assert np.all(np.abs(temps - T_REF) < 6 * RMS) and np.ptp(temps) > 0
