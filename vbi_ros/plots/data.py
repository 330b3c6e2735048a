"""One view of a run for plotting, from a bag directory or a ``vbi-ros simulate --out`` .npz.

    run = load_run("runs/small")          # or "runs/small.npz"
    run.traces["acc_mid"].t, run.traces["acc_mid"].values      # s, (k, dims) in SI units
    run.ground_truth["frequencies_damaged_hz"]

A bag holds the measured values only (``clean`` is None); a .npz holds both.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from vbi_ros.errors import BagError, ConfigError

if TYPE_CHECKING:
    from vbi_ros.bags.reader import Series

BRIDGE_TYPES = ("accelerometer", "strain_gauge", "displacement")
#: sensor type -> (unit, label of the first channel)
UNITS = {
    "accelerometer": ("m/s^2", "deck acceleration"),
    "strain_gauge": ("m/m", "bottom-fibre strain"),
    "displacement": ("m", "deflection"),
    "body_accelerometer": ("m/s^2", "body acceleration"),
    "axle_accelerometer": ("m/s^2", "axle acceleration"),
    "contact_force": ("N", "contact force"),
    "odometry": ("m", "odometry"),
}
ODOM_CHANNELS = ("x", "y", "z", "roll", "pitch", "yaw", "speed", "z_rate", "roll_rate",
                 "pitch_rate")


@dataclass
class Trace:
    """Samples of one sensor: ``t`` (k,) sim time s; ``values`` (k, dims) measured;
    ``clean`` (k, dims) true values or None; channels named as the simulation names them."""

    id: str
    type: str
    t: np.ndarray
    values: np.ndarray
    clean: np.ndarray | None
    channels: tuple
    x: float | None = None
    vehicle: str | None = None

    @property
    def unit(self) -> str:
        return UNITS.get(self.type, ("", ""))[0]

    @property
    def rate(self) -> float:
        """Sample rate (Hz) from the median sample spacing (nan with < 2 samples)."""
        return 1.0 / float(np.median(np.diff(self.t))) if len(self.t) > 1 else math.nan

    def channel(self, name: str) -> np.ndarray:
        return self.values[:, self.channels.index(name)]


@dataclass
class Run:
    """A run: its name, where it came from, ground truth, and the sensors' traces."""

    name: str
    path: Path
    ground_truth: dict
    traces: dict = field(default_factory=dict)

    @property
    def damaged(self) -> bool:
        return bool(self.ground_truth.get("damaged", bool(self.ground_truth.get("cracks"))))

    @property
    def label(self) -> str:
        n = len(self.ground_truth.get("cracks") or [])
        return f"{self.name} ({n} crack{'s' if n != 1 else ''})" if n else f"{self.name} (intact)"

    def of_type(self, *types: str) -> list[Trace]:
        return [tr for tr in self.traces.values() if tr.type in types]

    @property
    def vehicle_ids(self) -> list[str]:
        return [v["id"] for v in self.ground_truth.get("vehicles", [])]


def load_run(path) -> Run:
    """A :class:`Run` from a bag directory or a ``.npz`` written by ``vbi-ros simulate``."""
    p = Path(path)
    if p.is_dir():
        return _from_bag(p)
    if p.suffix == ".npz" and p.is_file():
        return _from_npz(p)
    raise ConfigError(f"{path}: not found or not a run; give a bag directory or a .npz from "
                      "`vbi-ros simulate --out`")


def _gt_sensors(gt: dict, source=None) -> list[dict]:
    """The ground truth's sensor entries, each checked (id, type strings; channels a list
    of strings): a malformed ground truth is the file's fault, named in one line."""
    sensors = gt.get("sensors") if isinstance(gt, dict) else None
    if sensors is None:
        return []
    if not isinstance(sensors, list):
        raise BagError(f"{source}: ground truth 'sensors' must be a list")
    for i, s in enumerate(sensors):
        ok = isinstance(s, dict) and isinstance(s.get("id"), str) \
            and isinstance(s.get("type"), str) \
            and isinstance(s.get("channels") or [], list) \
            and all(isinstance(c, str) for c in s.get("channels") or []) \
            and (s.get("vehicle") is None or isinstance(s.get("vehicle"), str)) \
            and (s.get("x") is None or isinstance(s.get("x"), (int, float)))
        if not ok:
            raise BagError(f"{source}: ground truth sensors[{i}] is malformed (needs string "
                           "id and type, a list of channel names, numeric x)")
    return list(sensors)


def _from_npz(p: Path) -> Run:
    try:
        d = np.load(p, allow_pickle=False)
        gt = json.loads(str(d["ground_truth_json"]))
    except KeyError:
        raise ConfigError(f"{p}: no ground_truth_json; not a `vbi-ros simulate --out` file") \
            from None
    except (OSError, ValueError) as exc:
        raise ConfigError(f"{p}: cannot read ({exc})") from None
    run = Run(gt.get("scenario_name") or p.stem, p, gt)
    for s in _gt_sensors(gt, p):
        sid = s["id"]
        if f"sensor/{sid}/t" not in d:
            raise ConfigError(f"{p}: sensor {sid} of the ground truth has no sensor/{sid}/t")
        run.traces[sid] = Trace(sid, s["type"], np.asarray(d[f"sensor/{sid}/t"], float),
                                np.asarray(d[f"sensor/{sid}/measured"], float),
                                np.asarray(d[f"sensor/{sid}/clean"], float),
                                tuple(s.get("channels") or ()), s.get("x"), s.get("vehicle"))
    return run


def _rpy(q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """roll, pitch, yaw (rad) of quaternions (N, 4) x y z w for q = Rz(yaw) Ry(pitch) Rx(roll)."""
    x, y, z, w = q.T
    roll = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2 * (w * y - z * x), -1.0, 1.0))
    yaw = np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return roll, pitch, yaw


def _main(ser: Series) -> np.ndarray:
    """The main value (N,) of a series whose topic has one (the contract's ``primary``)."""
    assert ser.value is not None, ser.topic
    return ser.value


def _from_bag(p: Path) -> Run:
    from vbi_ros.bags.reader import load

    data = load(p)
    gt = data.ground_truth or {}
    if not _gt_sensors(gt, p):
        raise ConfigError(f"{p}: the bag holds no vbi_ros ground truth (sensors); "
                          "plot needs a bag written by vbi_ros")
    run = Run(gt.get("scenario_name") or p.name, p, gt)
    scn = data.scenario if isinstance(data.scenario, dict) else {}
    scn_sensors: dict[Any, dict] = {s.get("id"): s for s in (scn.get("sensors") or [])
                   if isinstance(s, dict)} if isinstance(scn.get("sensors"), list) else {}
    for s in _gt_sensors(gt, p):
        sid, kind, veh = s["id"], s["type"], s.get("vehicle")
        vkey = veh if isinstance(veh, str) else ""   # no topic of a vehicle sensor has ""
        chans = tuple(s.get("channels") or ())
        if kind in BRIDGE_TYPES:
            key = {"accelerometer": "bridge_accel", "strain_gauge": "bridge_strain",
                   "displacement": "bridge_displacement"}[kind]
            ser = data.sensors(key).get(sid)
            if ser is None:
                continue
            vals = _main(ser)[:, None]
        elif kind == "body_accelerometer":
            ser = data.sensors("vehicle_imu").get(vkey)
            if ser is None:
                continue
            vals = np.column_stack([ser["linear_acceleration.z"], ser["angular_velocity.x"],
                                    ser["angular_velocity.y"]])
        elif kind == "axle_accelerometer":
            axle = scn_sensors.get(sid, {}).get("axle", 0)
            axle = axle if isinstance(axle, int) and not isinstance(axle, bool) else 0
            ser = data.sensors("axle_imu").get(f"{veh}/{axle + 1}")
            if ser is None:
                continue
            vals = _main(ser)[:, None]
        elif kind == "contact_force":
            fam = data.sensors("contact")
            got = [fam.get(f"{veh}/{w}") for w in chans]
            parts = [x for x in got if x is not None]
            if len(parts) < len(got) or not parts:
                continue
            ser = parts[0]
            vals = np.column_stack([_main(x) for x in parts])
        elif kind == "odometry":
            ser = data.sensors("vehicle_odom").get(vkey)
            if ser is None:
                continue
            roll, pitch, yaw = _rpy(ser["pose.pose.orientation"])
            vals = np.column_stack([ser["pose.pose.position.x"], ser["pose.pose.position.y"],
                                    ser["pose.pose.position.z"], roll, pitch, yaw,
                                    ser["twist.twist.linear.x"], ser["twist.twist.linear.z"],
                                    ser["twist.twist.angular.x"], ser["twist.twist.angular.y"]])
            chans = ODOM_CHANNELS
        else:  # pragma: no cover - the contract has no other sensor kind
            continue
        run.traces[sid] = Trace(sid, kind, np.asarray(ser.t, float), np.asarray(vals, float),
                                None, chans, s.get("x"), veh)
    return run


__all__ = ["Run", "Trace", "load_run", "BRIDGE_TYPES", "UNITS"]
