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
from typing import Any

import numpy as np

from vbi_ros.errors import BagError, ConfigError
from vbi_ros.sim import kinds

#: the bridge sensor types (:mod:`vbi_ros.sim.kinds`), in registry order
BRIDGE_TYPES = tuple(k.type for k in kinds.of_mount(kinds.BRIDGE))
#: sensor type -> (unit, label of the first channel), from the registry
UNITS = {k.type: (k.unit, k.label) for k in kinds.KINDS.values()}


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


def _from_bag(p: Path) -> Run:
    from vbi_ros.bags.bindings import read_values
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
        found = read_values(data, s, scn_sensors.get(s["id"]))
        if found is None:   # not in the bag (or a kind this version does not know)
            continue
        t, vals, chans = found
        run.traces[s["id"]] = Trace(s["id"], s["type"], t, vals, None, chans, s.get("x"),
                                    s.get("vehicle"))
    return run


__all__ = ["Run", "Trace", "load_run", "BRIDGE_TYPES", "UNITS"]
