"""``vbi-ros bag info DIR``: what ``ros2 bag info`` prints, plus the scenario summary.

Every file is read completely (chunk CRCs checked) and the per-topic counts are compared with
metadata.yaml, so a damaged bag is reported (one line naming the file), never half-printed.
"""
from __future__ import annotations

import json
import time
from pathlib import Path

from vbi_ros.bags.files import open_bag_file
from vbi_ros.bags.integrity import completeness_lines
from vbi_ros.bags.reader import check_counts, read_bag
from vbi_ros.errors import BagError

__all__ = ["bag_info", "scenario_summary", "format_info"]


def bag_info(bag_dir) -> dict:
    """Summary of a bag: times (ns), counts, topics, files, compression, ground truth."""
    raw = read_bag(bag_dir)
    meta = raw.metadata
    by_topic = raw.messages_by_topic()
    types = raw.topics()
    check_counts(raw, by_topic)
    topics = []
    for entry in meta.get("topics_with_message_count", []):
        tm = entry["topic_metadata"]
        n_file = len(by_topic.get(tm["name"], []))
        if types.get(tm["name"], tm["type"]) != tm["type"]:
            raise BagError(f"{raw.path / 'metadata.yaml'}: type of {tm['name']} is {tm['type']}, "
                           f"the files say {types[tm['name']]}")
        topics.append({"name": tm["name"], "type": tm["type"], "count": n_file,
                       "serialization_format": tm.get("serialization_format", "cdr")})
    compressions = set()
    for s in raw.scans:
        compressions |= _chunk_compressions(s.path)
    files = [{"path": s.path.name, "size": s.size} for s in raw.scans]
    start = int((meta.get("starting_time") or {}).get("nanoseconds_since_epoch", 0))
    duration = int((meta.get("duration") or {}).get("nanoseconds", 0))
    custom = raw.custom_data
    gt = {}
    if custom.get("vbi_ros.ground_truth"):
        try:
            gt = json.loads(custom["vbi_ros.ground_truth"])
        except ValueError:
            gt = {}
    return {
        "path": str(raw.path), "storage_identifier": meta["storage_identifier"],
        "ros_distro": meta.get("ros_distro", ""), "version": meta["version"],
        "start_ns": start, "duration_ns": duration, "end_ns": start + duration,
        "message_count": int(meta.get("message_count", sum(t["count"] for t in topics))),
        "topics": topics, "files": files,
        "bag_size": sum(f["size"] for f in files),
        "compression": "/".join(sorted(compressions)) or "none",
        "compression_format": meta.get("compression_format", ""),
        "compression_mode": meta.get("compression_mode", ""),
        "custom_data": custom, "ground_truth": gt if isinstance(gt, dict) else {},
    }


def _chunk_compressions(path: Path) -> set[str]:
    from mcap.reader import make_reader
    with open_bag_file(path) as fh:
        try:
            summary = make_reader(fh).get_summary()
        except Exception as exc:  # noqa: BLE001 - mcap raises many types on a corrupt summary
            raise BagError(f"{path}: unreadable summary section ({type(exc).__name__}: "
                           f"{exc})") from None
    if summary is None:
        return set()
    return {ci.compression or "none" for ci in summary.chunk_indexes}


def _size(n: int) -> str:
    x = float(n)
    for unit in ("B", "KiB", "MiB", "GiB"):
        if x < 1024 or unit == "GiB":
            return f"{n} B" if unit == "B" else f"{x:.1f} {unit}"
        x /= 1024.0
    return f"{x:.1f} GiB"


def _when(ns: int) -> str:
    sec, nsec = divmod(ns, 1_000_000_000)
    try:
        date = time.strftime('%b %e %Y %H:%M:%S', time.localtime(sec))
    except (OverflowError, OSError, ValueError):  # beyond the platform's calendar
        return f"({sec}.{nsec:09d})"
    return f"{date}.{nsec:09d} ({sec}.{nsec:09d})"


def _fmt_list(values, fmt="{:.3f}", limit=6) -> str:
    vals = list(values)[:limit]
    more = " ..." if len(list(values)) > limit else ""
    return ", ".join(fmt.format(v) for v in vals) + more


def scenario_summary(gt: dict, custom: dict) -> list[str]:
    """Lines describing the scenario held in the ground truth (empty if none)."""
    if not gt and not custom.get("vbi_ros.scenario"):
        return []
    lines = []
    scen: dict = gt["scenario"] if isinstance(gt.get("scenario"), dict) else {}
    if not scen and custom.get("vbi_ros.scenario"):
        try:
            scen = json.loads(custom["vbi_ros.scenario"])
        except ValueError:
            scen = {}
    name = scen.get("name") or gt.get("name") or "(unnamed)"
    lines.append(f"Scenario:          {name}")
    if "vbi_ros.sim_epoch" in custom:
        lines.append(f"Sim epoch:         {custom['vbi_ros.sim_epoch']} s (t = stamp - epoch)")
    cracks = gt.get("cracks")
    if isinstance(cracks, list):
        if not cracks:
            lines.append("Cracks:            none (intact bridge)")
        for i, c in enumerate(cracks):
            parts = []
            for key, label, unit in (("x", "x", "m"), ("depth", "depth", "m"),
                                     ("flexibility", "flexibility", "m")):
                if isinstance(c, dict) and isinstance(c.get(key), (int, float)):
                    parts.append(f"{label} = {c[key]:.4g} {unit}")
            head = "Cracks:            " if i == 0 else "                   "
            lines.append(head + (", ".join(parts) or json.dumps(c)))
    for key, label in (("frequencies_intact_hz", "Freqs intact:      "),
                       ("frequencies_damaged_hz", "Freqs damaged:     ")):
        if isinstance(gt.get(key), list) and gt[key]:
            lines.append(f"{label}{_fmt_list(gt[key])} Hz")
    vehicles = gt.get("vehicles")
    if isinstance(vehicles, list):
        for i, v in enumerate(vehicles):
            head = "Vehicles:          " if i == 0 else "                   "
            if isinstance(v, dict):
                desc = ", ".join(f"{k} = {v[k]}" for k in ("id", "model", "speed", "direction")
                                 if k in v) or json.dumps(v)[:100]
            else:
                desc = str(v)
            lines.append(head + desc)
    return lines


def format_info(bag_dir) -> str:
    """The text ``vbi-ros bag info`` prints."""
    i = bag_info(bag_dir)
    out = [""]
    files = [f["path"] for f in i["files"]]
    out.append("Files:             " + ("\n                   ".join(files) or "(none)"))
    out.append(f"Bag size:          {_size(i['bag_size'])}")
    out.append(f"Storage id:        {i['storage_identifier']}")
    out.append(f"Compression:       {i['compression']} (chunk)")
    out.append(f"ROS Distro:        {i['ros_distro']}")
    out.append(f"Duration:          {i['duration_ns'] / 1e9:.9f}s")
    out.append(f"Start:             {_when(i['start_ns'])}")
    out.append(f"End:               {_when(i['end_ns'])}")
    out.append(f"Messages:          {i['message_count']}")
    out += completeness_lines(i["custom_data"])
    width_t = max((len(t["name"]) for t in i["topics"]), default=0)
    width_y = max((len(t["type"]) for t in i["topics"]), default=0)
    for k, t in enumerate(i["topics"]):
        head = "Topic information: " if k == 0 else "                   "
        out.append(f"{head}Topic: {t['name']:<{width_t}} | Type: {t['type']:<{width_y}} | "
                   f"Count: {t['count']} | Serialization Format: {t['serialization_format']}")
    if not i["topics"]:
        out.append("Topic information: ")
    out.append("Services:          0")
    out.append("Service information: ")
    summary = scenario_summary(i["ground_truth"], i["custom_data"])
    if summary:
        out.append("")
        out += summary
    return "\n".join(out) + "\n"
