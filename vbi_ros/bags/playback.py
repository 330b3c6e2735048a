"""Playback plan of a bag (no ROS): messages in log-time order, their recorded QoS, and when
to send each at a rate, as ``ros2 bag play`` does. The play node only executes the plan."""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from vbi_ros.errors import ConfigError

__all__ = ["CLOCK_TOPIC", "DEPTH_SECONDS", "MIN_DEPTH", "PlaybackTopic", "Playback",
           "default_depth", "plan", "add_play_arguments"]

CLOCK_TOPIC = "/clock"
#: a player's history when the bag does not say (offered QoS from discovery: history
#: unknown, depth 0): this many seconds of the topic's recorded rate, at least MIN_DEPTH
DEPTH_SECONDS = 5.0
MIN_DEPTH = 10


@dataclass
class PlaybackTopic:
    name: str
    type: str
    qos: dict          # the profile to publish with (rosbag2 YAML spelling)


@dataclass
class Playback:
    """What to publish: ``messages`` as (log_time ns, topic, CDR bytes) in log-time order."""

    topics: dict[str, PlaybackTopic]
    messages: list[tuple[int, str, bytes]]
    start_ns: int
    end_ns: int

    def wall_offset(self, log_time_ns: int, rate: float) -> float:
        """Wall seconds after the start at which a message of ``log_time_ns`` is due."""
        return (log_time_ns - self.start_ns) / 1e9 / rate

    def bag_time(self, wall_offset_s: float, rate: float) -> int:
        """Bag time (ns) reached ``wall_offset_s`` after the start: the value /clock carries."""
        return self.start_ns + int(round(wall_offset_s * rate * 1e9))


def _depth(value) -> int:
    try:
        return max(0, int(value or 0))
    except (TypeError, ValueError):
        return 0


def _publish_qos(offered: list[dict], default_depth: int = MIN_DEPTH) -> dict:
    """rosbag2 player's choice: the recorded profile when all publishers offered the same
    reliability/durability; else reliable + volatile (depth from the largest). A history
    that is ``unknown`` / ``system_default`` (as discovery reports it, and rosbag2 stores it)
    becomes keep-last, a depth of 0 ``default_depth``; an ``unknown`` reliability reliable,
    an ``unknown`` durability volatile."""
    offered = [o for o in offered if isinstance(o, dict)]
    if not offered:
        return {"reliability": "reliable", "durability": "volatile", "history": "keep_last",
                "depth": default_depth}
    first = offered[0]
    if all(o.get("reliability") == first.get("reliability")
           and o.get("durability") == first.get("durability") for o in offered):
        out = dict(first)
    else:
        out = {"reliability": "reliable", "durability": "volatile", "history": "keep_last",
               "depth": max(_depth(o.get("depth")) for o in offered)}
    if str(out.get("history", "keep_last")).lower() not in ("keep_last", "keep_all"):
        out["history"] = "keep_last"
    if str(out.get("reliability", "reliable")).lower() not in ("reliable", "best_effort"):
        out["reliability"] = "reliable"
    if str(out.get("durability", "volatile")).lower() not in ("volatile", "transient_local"):
        out["durability"] = "volatile"
    out["depth"] = _depth(out.get("depth")) or default_depth
    return out


def default_depth(count: int, span_ns: int) -> int:
    """History for a topic of ``count`` messages over ``span_ns``: DEPTH_SECONDS of it."""
    if count < 2 or span_ns <= 0:
        return MIN_DEPTH
    rate = (count - 1) / (span_ns * 1e-9)
    return max(MIN_DEPTH, math.ceil(DEPTH_SECONDS * rate))


def plan(bag_dir, *, skip_clock: bool = False, topics: list[str] | None = None) -> Playback:
    """Read a bag completely into a :class:`Playback` (BagError names a bad file)."""
    from vbi_ros.bags.reader import check_counts, read_bag  # numpy, mcap: not for `--help`
    bag = read_bag(bag_dir)
    types = bag.topics()
    offered = {}
    for t in bag.metadata.get("topics_with_message_count", []):
        md = t.get("topic_metadata", {})
        offered[md.get("name")] = md.get("offered_qos_profiles") or []
    wanted = set(types) if topics is None else set(topics)
    unknown = wanted - set(types)
    if unknown:
        raise ConfigError(f"topics not in the bag: {', '.join(sorted(unknown))} "
                          f"(the bag has {', '.join(sorted(types))})")
    if skip_clock:
        wanted.discard(CLOCK_TOPIC)
    by_topic = bag.messages_by_topic()
    check_counts(bag, by_topic)
    ptopics = {}
    for name in sorted(wanted):
        items = by_topic.get(name, [])
        span = int(items[-1].log_time) - int(items[0].log_time) if items else 0
        ptopics[name] = PlaybackTopic(name, types[name], _publish_qos(
            offered.get(name, []), default_depth(len(items), span)))
    msgs = []
    for topic, items in by_topic.items():
        if topic in ptopics:
            msgs += [(int(m.log_time), topic, bytes(m.data)) for m in items]
    msgs.sort(key=lambda m: m[0])
    start = msgs[0][0] if msgs else 0
    end = msgs[-1][0] if msgs else 0
    return Playback(ptopics, msgs, start, end)


def add_play_arguments(p) -> None:
    """The player's command-line arguments (shared by ``vbi-ros play`` and the play node)."""
    p.add_argument("bag", type=Path, help="bag directory (rosbag2, MCAP)")
    p.add_argument("--rate", "-r", type=float, default=1.0, help="playback rate (default 1)")
    p.add_argument("--loop", "-l", action="store_true", help="play again and again")
    p.add_argument("--clock", type=float, nargs="?", const=40.0, default=None, metavar="HZ",
                   help="publish /clock at HZ (default 40 Hz, as ros2 bag play) and skip a "
                        "recorded /clock")
    p.add_argument("--topics", nargs="+", default=None, help="only these topics")
    p.add_argument("--delay", type=float, default=None, metavar="S",
                   help="wall seconds to wait before playing instead of the default: wait "
                        "until every subscriber of the bag's topics is matched and "
                        "discovery has been quiet for 1.5 s, at least 3 s and at most 10 s "
                        "after the start")
    p.add_argument("--wait-for-subscribers", type=int, default=0, metavar="N",
                   help="before playing, wait until every topic has N subscribers (30 s max)")
