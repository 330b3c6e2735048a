"""Flow control for reliable publishers: never overwrite a sample a subscriber has not
acknowledged.

A reliable keep-last publisher keeps ``depth`` samples for retransmission; when it publishes
sample ``depth + 1`` before the oldest was acknowledged, that sample is gone for a subscriber
that missed it (DDS reports it to the subscriber as "message lost"). :class:`FlowGate` counts
what each publisher sent since every subscriber last acknowledged everything, and before a
publisher would exceed its history it waits (``wait_for_all_acked``) until its subscribers
caught up: the sender slows down instead of dropping. Waits are bounded per call so the
caller stays responsive (services, Ctrl-C) and calls again.

:func:`use_fast_heartbeats` makes acknowledgements prompt with Fast DDS: its reliable writers
send heartbeats every 3 s by default, so a subscriber acknowledges (and a writer learns that
it may reuse its history) up to 3 s late; 20 ms keeps a sender that waits for acks fast.
"""
from __future__ import annotations

import hashlib
import math
import os
import stat
import tempfile
from pathlib import Path

#: Fast DDS (2.x, ROS 2 Jazzy) default writer profile: heartbeats every 20 ms while samples
#: are unacknowledged (default 3 s); everything else stays rmw_fastrtps's defaults.
FASTDDS_PROFILE = """<?xml version="1.0" encoding="UTF-8" ?>
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <data_writer profile_name="vbi_ros_writer" is_default_profile="true">
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>20000000</nanosec></heartbeatPeriod>
      </times>
    </data_writer>
  </profiles>
</dds>
"""
HEARTBEAT_S = 0.02
_PROFILE_ENV = ("FASTRTPS_DEFAULT_PROFILES_FILE", "FASTDDS_DEFAULT_PROFILES_FILE")


def use_fast_heartbeats(env=None) -> str | None:
    """Point Fast DDS at :data:`FASTDDS_PROFILE` unless the user chose a profiles file or
    another RMW; call before ``rclpy.init``. Returns the profile path used (None: left alone).
    """
    env = os.environ if env is None else env
    rmw = env.get("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp")
    if rmw not in ("", "rmw_fastrtps_cpp", "rmw_fastrtps_dynamic_cpp") or any(
            env.get(k) for k in _PROFILE_ENV):
        return None
    tag = hashlib.sha256(FASTDDS_PROFILE.encode()).hexdigest()[:12]
    path = Path(tempfile.gettempdir()) / f"vbi_ros_fastdds_{os.getuid()}_{tag}.xml"
    if not _is_our_profile(path):
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name + ".")
        with os.fdopen(fd, "w") as fh:
            fh.write(FASTDDS_PROFILE)
        os.replace(tmp, path)
    env["FASTRTPS_DEFAULT_PROFILES_FILE"] = str(path)
    return str(path)


def _is_our_profile(path: Path) -> bool:
    try:
        st = os.lstat(path)
        if not (stat.S_ISREG(st.st_mode) and st.st_uid == os.getuid()):
            return False
        return path.read_text() == FASTDDS_PROFILE
    except OSError:
        return False


def all_acked(publishers, timeout_s: float) -> bool:
    """Wait until every subscriber of every publisher acknowledged everything it was sent,
    at most ``timeout_s`` in all (not per publisher: a subscriber that died unannounced keeps
    its writers unacknowledged until DDS notices, ~20 s, and a node stopping with ten such
    publishers would otherwise wait ten timeouts). True when all were acknowledged."""
    import time

    from rclpy.duration import Duration
    deadline = time.monotonic() + max(timeout_s, 0.0)
    ok = True
    for pub in publishers:
        left = max(deadline - time.monotonic(), 0.0)
        ok = pub.wait_for_all_acked(Duration(nanoseconds=int(left * 1e9))) and ok
    return ok


def per_chunk(rate_hz: float, chunk_s: float) -> int:
    """Most messages of a ``rate_hz`` stream in ``chunk_s`` seconds of sim time."""
    return int(math.ceil(rate_hz * chunk_s)) + 1


class FlowGate:
    """Per reliable publisher: messages sent since all its subscribers acknowledged."""

    def __init__(self) -> None:
        self._entries: dict[str, list] = {}   # key -> [publisher, depth, pending]

    def add(self, key: str, publisher, depth: int) -> None:
        self._entries[key] = [publisher, max(1, int(depth)), 0]

    def sent(self, key: str, n: int = 1) -> None:
        e = self._entries.get(key)
        if e is not None:
            e[2] += n

    def full(self, key: str) -> bool:
        """True when ``key``'s history cannot take one more message now."""
        e = self._entries.get(key)
        return e is not None and e[2] >= e[1]

    def wait_key(self, key: str, timeout_s: float) -> bool:
        """Wait up to ``timeout_s`` until ``key``'s subscribers acknowledged everything."""
        from rclpy.duration import Duration
        e = self._entries.get(key)
        if e is None or e[2] == 0:
            return True
        if e[0].wait_for_all_acked(Duration(seconds=timeout_s)):
            e[2] = 0
            return True
        return False

    def pending(self) -> dict[str, int]:
        return {k: e[2] for k, e in self._entries.items()}

    def blocked(self, upcoming: dict[str, int]) -> list[str]:
        """Keys whose history cannot take ``upcoming[key]`` more messages now."""
        return [k for k, (_, depth, pend) in self._entries.items()
                if pend and pend + upcoming.get(k, 0) > depth]

    def wait(self, upcoming: dict[str, int], timeout_s: float) -> bool:
        """Wait (at most ~``timeout_s`` in all) until every publisher has room for
        ``upcoming`` messages; True when it has."""
        from rclpy.duration import Duration
        keys = self.blocked(upcoming)
        if not keys:
            return True
        per = Duration(seconds=max(timeout_s, 0.0) / len(keys))
        for k in keys:
            e = self._entries[k]
            if e[0].wait_for_all_acked(per):
                e[2] = 0
        # those not blocked but more than half full: a free look (no wait) keeps them from
        # blocking the next chunk
        for k, e in self._entries.items():
            if e[2] * 2 > e[1] and e[0].wait_for_all_acked(Duration(nanoseconds=1_000_000)):
                e[2] = 0
        return not self.blocked(upcoming)
