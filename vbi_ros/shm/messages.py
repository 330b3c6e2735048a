"""The SHM harness topics (contract keys ``shm_modes``, ``shm_indicator``, ``shm_alarm``) as
serialized CDR, from :class:`~vbi_ros.shm.pipeline.WindowResult`; the node publishes these
bytes and ``vbi-ros monitor`` writes them, so both carry the same messages.

Also the inverse for scoring: :func:`read_outputs` turns a loaded bag's harness topics
(from our pipeline or anyone's that follows docs/shm.md) into plain records.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass

import numpy as np

from vbi_ros.bags.cdr import FixedEncoder, encode_string, to_stamp_ns
from vbi_ros.bags.contract import TopicSpec, load_contract
from vbi_ros.errors import BagError

__all__ = ["KEYS", "ALARM_NAME", "LEVELS", "topics", "modes_payload", "Encoder", "ModesRecord",
           "AlarmRecord", "Outputs", "read_outputs"]

KEYS = ("shm_modes", "shm_indicator", "shm_alarm")
ALARM_NAME = "vbi_monitor: damage alarm"
#: diagnostic_msgs/DiagnosticStatus levels used by the alarm topic
LEVELS = {"normal": 0, "alarm": 2, "training": 3}


def topics() -> dict[str, TopicSpec]:
    """contract key -> TopicSpec of the harness topics."""
    c = load_contract()
    return {k: c.topics[k] for k in KEYS}


def _num(x) -> float | None:
    return None if x is None or not math.isfinite(x) else float(x)


def modes_payload(result, sensors, epoch: float) -> dict:
    """The ``/vbi/shm/modes`` JSON object of one window result."""
    return {
        "t_start": result.t_start, "t_end": result.t_end,
        "stamp": int(to_stamp_ns(result.t_end, epoch)) / 1e9,
        "sensors": list(sensors),
        "modes": [{"frequency_hz": tm.mode.frequency_hz,
                   "damping_ratio": tm.mode.damping_ratio,
                   "shape": list(tm.mode.shape),
                   "track": tm.track, "mac": tm.mac} for tm in result.modes],
        "temperature_c": _num(result.temperature),
        "vibration_log10": _num(result.vibration),
        "state": result.state,
    }


def identified_window(payload: dict) -> tuple:
    """The inverse of :func:`modes_payload` for what re-scoring needs: ``(t_start, t_end,
    modes, (temperature, vibration))`` with :class:`~vbi_ros.shm.identify.Mode` objects and
    NaN for an unknown covariate; the input of
    :meth:`~vbi_ros.shm.pipeline.MonitorPipeline.process_identified`.

    Raises:
        KeyError, TypeError, ValueError: not the documented JSON.
    """
    from vbi_ros.shm.identify import Mode

    def num(x) -> float:
        return math.nan if x is None else float(x)

    modes = [Mode(float(m["frequency_hz"]), float(m["damping_ratio"]),
                  tuple(float(v) for v in m["shape"])) for m in payload["modes"]]
    return (float(payload["t_start"]), float(payload["t_end"]), modes,
            (num(payload.get("temperature_c")), num(payload.get("vibration_log10"))))


class Encoder:
    """CDR bytes of the three harness messages of a window (frame ``bridge``)."""

    def __init__(self, epoch: float):
        self.epoch = float(epoch)
        spec = load_contract().topics["shm_indicator"]
        self._vec = FixedEncoder(spec.type, strings={"header.frame_id": spec.frame_id})
        from rosbags.typesys import Stores, get_typestore
        self._store = get_typestore(Stores.ROS2_JAZZY)

    def stamp_ns(self, result) -> int:
        return int(to_stamp_ns(result.t_end, self.epoch))

    def modes(self, result, sensors) -> bytes:
        return encode_string(json.dumps(modes_payload(result, sensors, self.epoch)))

    def indicator(self, result) -> bytes:
        return self._vec.encode_one(self.stamp_ns(result),
                                    vector=(result.indicator, result.threshold,
                                            float(result.dof)))

    def alarm(self, result) -> bytes:
        T = self._store.types
        ns = self.stamp_ns(result)
        since = "" if result.alarm_since is None else repr(float(result.alarm_since))
        values = [("state", result.state), ("t_end", repr(float(result.t_end))),
                  ("indicator", repr(float(result.indicator))),
                  ("threshold", repr(float(result.threshold))), ("alarm_since", since)]
        status = T["diagnostic_msgs/msg/DiagnosticStatus"](
            level=LEVELS[result.state], name=ALARM_NAME, message=result.state,
            hardware_id="bridge",
            values=[T["diagnostic_msgs/msg/KeyValue"](key=k, value=v) for k, v in values])
        header = T["std_msgs/msg/Header"](
            stamp=T["builtin_interfaces/msg/Time"](sec=ns // 1_000_000_000,
                                                    nanosec=ns % 1_000_000_000),
            frame_id="bridge")
        msg = T["diagnostic_msgs/msg/DiagnosticArray"](header=header, status=[status])
        data = bytes(self._store.serialize_cdr(msg, "diagnostic_msgs/msg/DiagnosticArray"))
        return data + bytes(-len(data) % 4)


# -- reading (scoring) ---------------------------------------------------------------------
@dataclass(frozen=True)
class ModesRecord:
    t_start: float
    t_end: float
    frequencies: np.ndarray      # Hz, ascending as published


@dataclass(frozen=True)
class AlarmRecord:
    t: float                     # sim s (header stamp - epoch)
    level: int
    state: str
    location_x: float | None


@dataclass(frozen=True)
class Outputs:
    """A pipeline's harness topics, decoded."""

    modes: list
    indicator_t: np.ndarray
    indicator: np.ndarray
    threshold: np.ndarray
    alarms: list
    topics: tuple


def read_outputs(bag) -> Outputs:
    """Harness records of a loaded bag (:func:`vbi_ros.bags.load`); BagError if none of the
    harness topics is in it, or if a message does not follow docs/shm.md."""
    spec = topics()
    names = {k: s.name for k, s in spec.items()}
    present = tuple(n for n in names.values() if n in bag.topics)
    if not present:
        raise BagError(f"{bag.path}: no SHM harness topics ({', '.join(names.values())}); "
                       "record a pipeline's outputs (e.g. `vbi-ros monitor BAG --out DIR`, "
                       "or monitor_node beside the recorder)")
    modes = []
    s = bag.topics.get(names["shm_modes"])
    for i, text in enumerate(s.messages if s is not None else []):
        try:
            obj = json.loads(text)
            f = np.array(sorted(float(m["frequency_hz"]) for m in obj.get("modes", [])))
            modes.append(ModesRecord(float(obj["t_start"]), float(obj["t_end"]), f))
        except (ValueError, KeyError, TypeError) as exc:
            raise BagError(f"{bag.path}: {names['shm_modes']} message {i} is not the "
                           f"documented JSON (t_start, t_end, modes[].frequency_hz): "
                           f"{type(exc).__name__}: {exc}") from None
    s = bag.topics.get(names["shm_indicator"])
    if s is not None and len(s):
        vec = s["vector"] if s.fields else np.zeros((0, 3))
        ind_t, ind, thr = s.t, vec[:, 0], vec[:, 1]
    else:
        ind_t = ind = thr = np.zeros(0)
    alarms = []
    s = bag.topics.get(names["shm_alarm"])
    for i, (msg, t) in enumerate(zip(s.messages if s is not None else [],
                                     s.t if s is not None else [])):
        if not msg.status:
            raise BagError(f"{bag.path}: {names['shm_alarm']} message {i} has no status")
        st = msg.status[0]
        vals = {kv.key: kv.value for kv in st.values}
        loc = None
        if vals.get("location_x"):
            try:
                loc = float(vals["location_x"])
            except ValueError:
                raise BagError(f"{bag.path}: {names['shm_alarm']} message {i}: location_x "
                               f"{vals['location_x']!r} is not a number (m)") from None
        alarms.append(AlarmRecord(float(t), int(st.level), vals.get("state", st.message), loc))
    return Outputs(modes, np.asarray(ind_t, float), np.asarray(ind, float),
                   np.asarray(thr, float), alarms, present)
