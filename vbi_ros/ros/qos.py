"""QoS profiles from the topic contract's plain dicts (rosbag2's YAML spelling).

Offered QoS as DDS discovery reports it -- and as ``ros2 bag record`` and our recorder store
it in bags -- has ``history: unknown`` and ``depth: 0`` (a publisher's history is not sent in
discovery), and may say ``unknown`` for other policies: those map to keep-last with a depth
the caller chooses (a player: enough for a few seconds of the topic) and to the RMW default.
"""
from __future__ import annotations

from rclpy.duration import Duration
from rclpy.qos import (
    DurabilityPolicy,
    HistoryPolicy,
    LivelinessPolicy,
    QoSProfile,
    ReliabilityPolicy,
)

from vbi_ros.errors import ConfigError

__all__ = ["qos_from_dict", "qos_to_dict"]

_REL = {"reliable": ReliabilityPolicy.RELIABLE, "best_effort": ReliabilityPolicy.BEST_EFFORT,
        "system_default": ReliabilityPolicy.SYSTEM_DEFAULT,
        "best_available": ReliabilityPolicy.SYSTEM_DEFAULT,
        "unknown": ReliabilityPolicy.SYSTEM_DEFAULT}
_DUR = {"volatile": DurabilityPolicy.VOLATILE, "transient_local": DurabilityPolicy.TRANSIENT_LOCAL,
        "system_default": DurabilityPolicy.SYSTEM_DEFAULT,
        "best_available": DurabilityPolicy.SYSTEM_DEFAULT,
        "unknown": DurabilityPolicy.SYSTEM_DEFAULT}
#: "unknown" (discovery) is keep-last: the depth is then the caller's default
_HIS = {"keep_last": HistoryPolicy.KEEP_LAST, "keep_all": HistoryPolicy.KEEP_ALL,
        "system_default": HistoryPolicy.KEEP_LAST, "unknown": HistoryPolicy.KEEP_LAST}
_LIV = {"automatic": LivelinessPolicy.AUTOMATIC, "manual_by_topic": LivelinessPolicy.MANUAL_BY_TOPIC,
        "system_default": LivelinessPolicy.SYSTEM_DEFAULT,
        "best_available": LivelinessPolicy.SYSTEM_DEFAULT,
        "unknown": LivelinessPolicy.SYSTEM_DEFAULT}

#: rosbag2 writes an "infinite" duration as this many seconds/nanoseconds
_INFINITE_S = 9223372036
_INFINITE_NS = 854775807


def _duration(value) -> Duration | None:
    if not value or not isinstance(value, dict):
        return None
    sec, nsec = int(value.get("sec", 0)), int(value.get("nsec", 0))
    if (sec, nsec) in ((0, 0), (_INFINITE_S, _INFINITE_NS)) or sec >= 2**31:
        return None
    return Duration(seconds=sec, nanoseconds=nsec)


def _policy(table: dict, d: dict, key: str, default: str):
    value = str(d.get(key, default)).lower()
    try:
        return table[value]
    except KeyError:
        raise ConfigError(f"QoS {key} {value!r} is not one of {', '.join(table)}") from None


def qos_from_dict(d: dict, default_depth: int = 10) -> QoSProfile:
    """A QoSProfile from ``{history, depth, reliability, durability, ...}`` (lower-case names,
    rosbag2's spelling). A depth of 0 or a missing/unknown one (discovery's offered QoS) is
    ``default_depth``; an unknown value raises ConfigError (a ValueError) naming the policy."""
    history = _policy(_HIS, d, "history", "keep_last")
    try:
        depth = int(d.get("depth") or 0)
    except (TypeError, ValueError):
        raise ConfigError(f"QoS depth {d.get('depth')!r} is not an integer") from None
    if depth <= 0:
        depth = int(default_depth)
    profile = QoSProfile(
        history=history, depth=max(1, depth),
        reliability=_policy(_REL, d, "reliability", "reliable"),
        durability=_policy(_DUR, d, "durability", "volatile"),
        liveliness=_policy(_LIV, d, "liveliness", "automatic"),
    )
    for key in ("deadline", "lifespan", "liveliness_lease_duration"):
        dur = _duration(d.get(key))
        if dur is not None:
            setattr(profile, key, dur)
    return profile


def qos_to_dict(profile: QoSProfile) -> dict:
    """The rosbag2 ``offered_qos_profiles`` entry (string enums) for a QoSProfile."""
    def dur(x):
        ns = x.nanoseconds
        if ns == 0 or ns >= 2**63 - 1:
            return {"sec": _INFINITE_S, "nsec": _INFINITE_NS}
        return {"sec": ns // 10**9, "nsec": ns % 10**9}

    return {
        "history": profile.history.name.lower(),
        "depth": int(profile.depth),
        "reliability": profile.reliability.name.lower(),
        "durability": profile.durability.name.lower(),
        "deadline": dur(profile.deadline),
        "lifespan": dur(profile.lifespan),
        "liveliness": profile.liveliness.name.lower(),
        "liveliness_lease_duration": dur(profile.liveliness_lease_duration),
        "avoid_ros_namespace_conventions": bool(profile.avoid_ros_namespace_conventions),
    }
