"""The topic contract: ``msg_schemas/contract.yaml`` loaded into small typed objects.

>>> c = load_contract()
>>> c.topics["bridge_accel"].name_for(sensor_id="A1")
'/vbi/bridge/accel/A1'
>>> c.topics["bridge_accel"].qos(rate_hz=200.0)["depth"]
1000

``python -m vbi_ros.bags.contract --markdown`` prints ``docs/contract.md``.
"""
from __future__ import annotations

import functools
import math
import re
import string
import sys
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from vbi_ros import _yaml
from vbi_ros.bags.schemas import CONTRACT_TYPES, SCHEMA_DIR, type_hash
from vbi_ros.errors import ConfigError

__all__ = ["CONTRACT_PATH", "INFINITE", "make_qos", "FieldSpec", "TopicSpec", "Contract",
           "parse_contract", "load_contract", "render_markdown"]

CONTRACT_PATH = SCHEMA_DIR / "contract.yaml"

#: rmw "infinite" duration as rosbag2 (Jazzy, Fast DDS) records it for unset deadlines etc.
INFINITE = {"sec": 9223372036, "nsec": 854775807}

_RELIABILITY = ("reliable", "best_effort", "system_default")
_DURABILITY = ("volatile", "transient_local", "system_default")
_HISTORY = ("keep_last", "keep_all", "system_default")


def make_qos(reliability: str = "reliable", durability: str = "volatile",
             history: str = "keep_last", depth: int = 10) -> dict:
    """One QoS profile as rosbag2 v9 stores it in ``offered_qos_profiles`` (string enums)."""
    for name, value, allowed in (("reliability", reliability, _RELIABILITY),
                                 ("durability", durability, _DURABILITY),
                                 ("history", history, _HISTORY)):
        if value not in allowed:
            raise ConfigError(f"QoS {name} {value!r} is not one of {', '.join(allowed)}")
    if not isinstance(depth, int) or isinstance(depth, bool) or depth < 0:
        raise ConfigError(f"QoS depth {depth!r} must be an integer >= 0")
    return {
        "history": history,
        "depth": depth,
        "reliability": reliability,
        "durability": durability,
        "deadline": dict(INFINITE),
        "lifespan": dict(INFINITE),
        "liveliness": "automatic",
        "liveliness_lease_duration": dict(INFINITE),
        "avoid_ros_namespace_conventions": False,
    }


@dataclass(frozen=True)
class FieldSpec:
    """One message field the contract gives a meaning to (``path`` as in the .msg)."""

    path: str
    meaning: str
    unit: str = ""
    primary: bool = False
    const: float | None = None


@dataclass(frozen=True)
class TopicSpec:
    """One topic family of the contract (name may hold ``{sensor_id}`` etc.)."""

    key: str
    name: str
    type: str
    qos_name: str
    qos_profile: dict
    rate_hz: float
    what: str
    frame_id: str | None = None
    child_frame_id: str | None = None
    fields: tuple[FieldSpec, ...] = ()
    placeholders: tuple[str, ...] = field(default=())

    @property
    def type_hash(self) -> str:
        """RIHS01 hash of the message type."""
        return type_hash(self.type)

    @property
    def primary(self) -> FieldSpec | None:
        """The field holding the topic's main value (e.g. ``linear_acceleration.z``)."""
        return next((f for f in self.fields if f.primary), None)

    def _fill(self, template: str, params: dict) -> str:
        missing = [p for p in self.placeholders if p not in params]
        if missing:
            raise ConfigError(f"topic {self.name}: missing {', '.join(missing)}")
        out = template
        for key, value in params.items():
            if key not in self.placeholders:
                raise ConfigError(f"topic {self.name} has no placeholder {{{key}}}; "
                                  f"it takes {', '.join(self.placeholders) or 'none'}")
            value = str(value)
            if not re.fullmatch(r"[A-Za-z0-9_]+", value):
                raise ConfigError(f"{key} {value!r} is not allowed in a ROS name "
                                  "(letters, digits, _)")
            out = out.replace("{" + key + "}", value)
        for token in out.strip("/").split("/"):
            if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", token):
                raise ConfigError(f"topic {out!r}: token {token!r} must start with a letter or _")
        return out

    def name_for(self, **params) -> str:
        """Concrete topic name, e.g. ``name_for(sensor_id="A1")``."""
        return self._fill(self.name, params)

    def frame_for(self, **params) -> str | None:
        """Concrete ``header.frame_id`` (None if the type has no header)."""
        return None if self.frame_id is None else _fill_loose(self.frame_id, params)

    def child_frame_for(self, **params) -> str | None:
        """Concrete ``child_frame_id`` (odometry only, else None)."""
        return None if self.child_frame_id is None else _fill_loose(self.child_frame_id, params)

    def qos(self, rate_hz: float | None = None) -> dict:
        """QoS profile (rosbag2 v9 dict) for a publisher at ``rate_hz`` (default: contract rate)."""
        p = self.qos_profile
        depth = p.get("depth")
        if depth is None:
            rate = self.rate_hz if rate_hz is None else float(rate_hz)
            if not (rate > 0 and math.isfinite(rate)):
                raise ConfigError(f"topic {self.name}: rate_hz {rate_hz!r} must be > 0")
            depth = max(int(p["min_depth"]), math.ceil(float(p["depth_seconds"]) * rate))
        return make_qos(p["reliability"], p["durability"], p["history"], int(depth))

    def match(self, topic: str) -> dict | None:
        """Placeholders of a concrete ``topic`` name if it belongs to this family, else None."""
        pattern = "^" + re.escape(self.name) + "$"
        for ph in self.placeholders:
            pattern = pattern.replace(re.escape("{" + ph + "}"), f"(?P<{ph}>[A-Za-z0-9_]+)")
        m = re.match(pattern, topic)
        return m.groupdict() if m else None


def _fill_loose(template: str, params: dict) -> str:
    out = template
    for key, value in params.items():
        out = out.replace("{" + key + "}", str(value))
    if "{" in out:
        raise ConfigError(f"{template!r}: missing a value for {out[out.index('{'):]}")
    return out


@dataclass(frozen=True)
class Contract:
    """The whole contract: topics by key, QoS profiles, frames, custom data keys."""

    version: int
    ros_distro: str
    sim_epoch_default: float
    frames: dict
    qos_profiles: dict
    topics: dict
    custom_data_keys: dict

    def topic_regex(self) -> re.Pattern:
        """One compiled pattern that fully matches every concrete contract topic name."""
        parts = []
        for spec in self.topics.values():
            pat = re.escape(spec.name)
            for ph in spec.placeholders:
                pat = pat.replace(re.escape("{" + ph + "}"), "[A-Za-z0-9_]+")
            parts.append(pat)
        return re.compile("(?:" + "|".join(parts) + ")")

    def find(self, topic: str) -> tuple[TopicSpec, dict] | None:
        """(spec, placeholders) of the contract topic family a concrete name belongs to."""
        for spec in self.topics.values():
            params = spec.match(topic)
            if params is not None:
                return spec, params
        return None


def _placeholders(*templates: str | None) -> tuple[str, ...]:
    names: list[str] = []
    for t in templates:
        if t:
            for _, name, _, _ in string.Formatter().parse(t):
                if name and name not in names:
                    names.append(name)
    return tuple(names)


def parse_contract(data: dict, source: str = "contract") -> Contract:
    """Validate a contract mapping (as read from YAML) into a :class:`Contract`."""
    try:
        profiles = data["qos_profiles"]
        topics = {}
        for key, t in data["topics"].items():
            if t["type"] not in CONTRACT_TYPES:
                raise ConfigError(f"{source}: topic {key} type {t['type']} is not one of "
                                  f"{', '.join(CONTRACT_TYPES)}")
            if t["qos"] not in profiles:
                raise ConfigError(f"{source}: topic {key} qos {t['qos']!r} is not one of "
                                  f"{', '.join(profiles)}")
            fields = tuple(FieldSpec(path=f["path"], meaning=str(f.get("meaning", "")),
                                     unit=str(f.get("unit", "")), primary=bool(f.get("primary")),
                                     const=f.get("const")) for f in t.get("fields", ()))
            topics[key] = TopicSpec(
                key=key, name=t["name"], type=t["type"], qos_name=t["qos"],
                qos_profile=profiles[t["qos"]], rate_hz=float(t["rate_hz"]),
                what=str(t.get("what", "")), frame_id=t.get("frame_id"),
                child_frame_id=t.get("child_frame_id"), fields=fields,
                placeholders=_placeholders(t["name"]))
        return Contract(version=int(data["contract_version"]), ros_distro=str(data["ros_distro"]),
                        sim_epoch_default=float(data["sim_epoch_default"]),
                        frames=dict(data.get("frames", {})), qos_profiles=dict(profiles),
                        topics=topics, custom_data_keys=dict(data.get("custom_data_keys", {})))
    except (KeyError, TypeError) as exc:
        raise ConfigError(f"{source}: malformed contract (missing or bad {exc})") from None


@functools.lru_cache(maxsize=None)
def load_contract(path: str | None = None) -> Contract:
    """Load (and cache) the contract from ``msg_schemas/contract.yaml`` or ``path``."""
    p = Path(path) if path else CONTRACT_PATH
    try:
        data = _yaml.safe_load(p.read_text())
    except OSError as exc:
        raise ConfigError(f"{p}: cannot read the topic contract ({exc.strerror})") from None
    except yaml.YAMLError as exc:
        raise ConfigError(f"{p}: not valid YAML ({exc})".replace("\n", " ")) from None
    return parse_contract(data, str(p))


def _md(text: str) -> str:
    return " ".join(str(text).split()).replace("|", "\\|")


def render_markdown(contract: Contract | None = None) -> str:
    """``docs/contract.md``: the human-readable contract."""
    c = contract or load_contract()
    out = [
        "# vbi_ros topic contract",
        "",
        f"Contract version {c.version}, ROS 2 {c.ros_distro}. Generated from "
        "`msg_schemas/contract.yaml` by `python -m vbi_ros.bags.contract --markdown` "
        "(do not edit by hand; a test checks they agree).",
        "",
        "Units SI; axes REP 103 (z up). Only standard interfaces. Every header stamp is "
        f"`epoch + t_sim` with epoch {c.sim_epoch_default} s by default (0 would read as "
        "\"no clock yet\" in ROS); the epoch is stored in the bag (`vbi_ros.sim_epoch`). "
        "Accelerations exclude gravity (a sensor at rest reads 0).",
        "",
        "## Topics",
        "",
        "| topic | type | QoS | default rate | frame_id | what |",
        "|---|---|---|---|---|---|",
    ]
    for t in c.topics.values():
        p = t.qos_profile
        depth = p.get("depth")
        depth_txt = str(depth) if depth is not None else \
            f"max({p['min_depth']}, ceil({p['depth_seconds']} s x rate)) = {t.qos()['depth']}"
        qos = f"{p['reliability']}, {p['durability']}, {p['history']} {depth_txt}"
        rate = f"{t.rate_hz:g} Hz" if t.rate_hz > 0 else "once (latched)"
        frame = f"`{t.frame_id}`" if t.frame_id else "-"
        if t.child_frame_id:
            frame += f", child `{t.child_frame_id}`"
        out.append(f"| `{t.name}` | `{t.type}` | {qos} | {rate} | {frame} | {_md(t.what)} |")
    out += ["", "Rates are configurable per sensor in the scenario; sensor-topic depth follows "
            "the rate. Type hashes (RIHS01, as rclpy reports them):", ""]
    for typ in CONTRACT_TYPES:
        out.append(f"- `{typ}`: `{type_hash(typ)}`")
    out += ["", "## Fields", ""]
    for t in c.topics.values():
        out += [f"### `{t.name}` ({t.type})", "", "| field | unit | meaning |", "|---|---|---|"]
        for f in t.fields:
            meaning = _md(f.meaning)
            if f.const is not None:
                meaning = f"always {f.const:g}: {meaning}"
            if f.primary:
                meaning = f"**main value**: {meaning}"
            out.append(f"| `{f.path}` | {_md(f.unit)} | {meaning} |")
        out.append("")
    out += ["## QoS profiles", "", "| profile | reliability | durability | history | depth |",
            "|---|---|---|---|---|"]
    for name, p in c.qos_profiles.items():
        depth = p.get("depth", f"max({p.get('min_depth')}, ceil({p.get('depth_seconds')} s x rate))")
        out.append(f"| {name} | {p['reliability']} | {p['durability']} | {p['history']} | {depth} |")
    out += ["", "Sensor topics keep several seconds of samples so a subscriber that stalls "
            "(GC pause, disk flush, start-up) loses nothing: RELIABLE only redelivers what is "
            "still in the publisher's history. `/clock` uses what simulators publish and "
            "rclpy's TimeSource subscribes with (best effort, depth 1). Unset durations "
            "(deadline, lifespan, lease) are infinite.", "", "## Frames", "",
            "| frame | definition |", "|---|---|"]
    for name, text in c.frames.items():
        out.append(f"| `{name}` | {_md(text)} |")
    out += ["", "## What the bag stores about itself", "",
            "`metadata.yaml` `custom_data` and an MCAP metadata record named `vbi_ros` in every "
            "file hold these strings (readable with any MCAP or YAML reader):", "",
            "| key | value |", "|---|---|"]
    for key, text in c.custom_data_keys.items():
        out.append(f"| `{key}` | {_md(text)} |")
    out.append("")
    return "\n".join(out)


if __name__ == "__main__":  # pragma: no cover - maintenance tool
    if sys.argv[1:] != ["--markdown"]:
        sys.exit("usage: python -m vbi_ros.bags.contract --markdown")
    sys.stdout.write(render_markdown())
