"""FlowGate logic (no DDS): a publisher is held before it would overwrite unacknowledged
history, and released once its subscribers acknowledged; the Fast DDS profile choice."""
import pytest

pytest.importorskip("rclpy")

from vbi_ros.ros.flow import FlowGate, all_acked, per_chunk, use_fast_heartbeats  # noqa: E402


class FakePub:
    def __init__(self):
        self.acked = False
        self.waits = []

    def wait_for_all_acked(self, timeout):
        self.waits.append(timeout.nanoseconds)
        return self.acked


class DeadSubscriberPub(FakePub):
    """A publisher whose subscriber died: every wait runs its whole timeout."""

    def wait_for_all_acked(self, timeout):
        import time
        time.sleep(timeout.nanoseconds / 1e9)
        return super().wait_for_all_acked(timeout)


def test_all_acked_waits_at_most_its_timeout_in_all_not_per_publisher():
    pubs = [DeadSubscriberPub() for _ in range(5)]
    assert all_acked(pubs, 0.2) is False
    waits = [w for p in pubs for w in p.waits]
    assert len(waits) == 5                       # every publisher is still asked
    assert sum(waits) <= 0.2e9 and waits[0] > 0.15e9   # one budget, spent by the first
    live = [FakePub() for _ in range(3)]
    for p in live:
        p.acked = True
    assert all_acked(live, 1.0) is True


def test_gate_holds_before_history_overflows_and_releases_on_ack():
    pub = FakePub()
    gate = FlowGate()
    gate.add("acc", pub, depth=100)
    gate.sent("acc", 60)
    assert gate.wait({"acc": 40}, 0.05)          # 60 + 40 fits a history of 100
    assert not pub.waits
    assert gate.blocked({"acc": 41}) == ["acc"]
    assert not gate.wait({"acc": 41}, 0.05)      # would overwrite: held
    assert pub.waits and gate.pending()["acc"] == 60
    pub.acked = True
    assert gate.wait({"acc": 41}, 0.05)          # acknowledged: room again
    assert gate.pending()["acc"] == 0
    gate.sent("acc", 100)
    assert gate.full("acc")
    pub.acked = False
    assert not gate.wait_key("acc", 0.01)
    pub.acked = True
    assert gate.wait_key("acc", 0.01) and not gate.full("acc")


def test_per_chunk_bound():
    assert per_chunk(200.0, 0.25) == 51
    assert per_chunk(25.0, 0.25) == 8


def test_fast_dds_profile_only_when_the_user_has_none():
    env = {}
    path = use_fast_heartbeats(env)
    assert path and env["FASTRTPS_DEFAULT_PROFILES_FILE"] == path
    assert "<heartbeatPeriod>" in open(path).read()
    assert use_fast_heartbeats({"FASTRTPS_DEFAULT_PROFILES_FILE": "/mine.xml"}) is None
    assert use_fast_heartbeats({"RMW_IMPLEMENTATION": "rmw_cyclonedds_cpp"}) is None
