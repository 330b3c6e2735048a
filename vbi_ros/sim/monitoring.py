"""Long-term monitoring in a simulation (issue 15): the scenario's ``traffic``,
``environment``, ``ambient`` and ``damage`` sections as physics objects, their seeds, and the
schedule of a run (temperature updates, damage changes) that does not depend on chunking.

Seeds: one scenario seed; each subsystem draws from its own integer seed derived from it,
``SeedSequence(seed, spawn_key=(0x4D4F4E, SEED_KEYS[name])).generate_state(4, uint32)`` read as
one 128-bit integer (:func:`subsystem_seed`). The keys are written once, in :data:`SEED_KEYS`;
they differ from the road's (empty spawn key) and the sensors' (``0x5E45``, sensor id words),
so every stream is independent, and adding a section never moves another's draws.
"""
from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass
from typing import Any

import numpy as np

from vbi_ros.physics import ambient as pa
from vbi_ros.physics import damage as pd
from vbi_ros.physics import environment as pe
from vbi_ros.physics.solver import VehicleRun
from vbi_ros.physics.vehicles import SprungMass, Truck7DOF
from vbi_ros.sim import build

#: spawn-key words of each subsystem (the one home of the seed keys)
SEED_KEYS = {"traffic": 1, "temperature": 2, "ambient": 3}
_SEED_ROOT = 0x4D4F4E     # "MON"

#: temperature (E ratio) updates: every this many s of sim time at most, at multiples of it
TEMPERATURE_UPDATE_S = 10.0


def subsystem_seed(base_seed: int, name: str) -> int:
    """The integer seed of subsystem ``name`` (:data:`SEED_KEYS`) for scenario seed
    ``base_seed``: 128 bits of ``SeedSequence(base_seed, spawn_key=(0x4D4F4E, key))``."""
    words = np.random.SeedSequence(int(base_seed), spawn_key=(_SEED_ROOT, SEED_KEYS[name])) \
        .generate_state(4, np.uint32)
    return int.from_bytes(words.astype("<u4").tobytes(), "little")


def seeds(base_seed: int) -> dict[str, int]:
    """Every subsystem's seed (for the ground truth)."""
    return {k: subsystem_seed(base_seed, k) for k in SEED_KEYS}


# ---------------------------------------------------------------------------------------------
# traffic


class TrafficSource:
    """Vehicle runs of the scenario's ``traffic`` section, in start order, window by window.

    ``runs_until(t)`` returns (and forgets) every run that starts before ``t`` (s), as
    :class:`~vbi_ros.physics.solver.VehicleRun` with its :class:`~vbi_ros.physics.traffic.Arrival`
    in ``self.arrivals`` (same order). Arrivals are drawn ahead by the slowest vehicle's
    approach time, so a run is always returned before it starts.
    """

    def __init__(self, scn, seed: int):
        from vbi_ros.physics import traffic as pt  # scipy.stats: only with traffic
        tr = scn.traffic
        self.approach = float(tr.approach_length)
        self.lanes = tr.physics_lanes(scn.start_hour)
        self.lane_offset = {ln.name: float(ln.lane_offset) for ln in tr.lanes}
        self.stream = pt.TrafficStream(self.lanes, seed)
        v_min = min(_slowest(t) for ln in self.lanes for t in ln.fleet.templates)
        self.lookahead = self.approach / v_min + 1.0
        self._drawn_to = 0.0
        self._pending: list[tuple] = []   # (start time, Arrival, VehicleRun)
        self._announce: list = []         # handed out, deck entry not reported yet
        self._ahead: deque = deque()      # start times of runs handed out, not yet started
        self.count = 0                    # runs handed out

    def runs_until(self, t: float) -> list[tuple]:
        """Runs starting before ``t`` (s) not returned before, in start order."""
        horizon = t + self.lookahead
        if horizon > self._drawn_to:
            for a in self.stream.window(self._drawn_to, horizon):
                r = VehicleRun(_model(a), speed=a.speed, entry_time=a.time, direction=a.direction,
                               approach=self.approach)
                self._pending.append((r.start_time, a, r))
            self._drawn_to = horizon
            self._pending.sort(key=lambda p: p[0])
        out = [p for p in self._pending if p[0] < t]
        self._pending = [p for p in self._pending if p[0] >= t]
        self.count += len(out)
        self._announce.extend(a for _, a, _ in out)
        self._ahead.extend(p[0] for p in out)
        return [(a, r) for _, a, r in out]

    def started(self, t: float) -> int:
        """How many of the runs handed out start at or before ``t`` (s): the vehicles on
        their way by then (runs are handed out a few seconds ahead of their start)."""
        ahead = self._ahead
        while ahead and ahead[0] <= t:
            ahead.popleft()
        return self.count - len(ahead)

    def entered(self, t: float) -> list[dict]:
        """The vehicles handed out whose front wheel reached the deck at or before ``t`` (s),
        not reported before, in time order, as JSON-ready records (the traffic ground truth:
        entry time, lane, direction, template, kind, speed, gross mass, index in its lane)."""
        self._announce.sort(key=lambda a: a.time)
        k = 0
        while k < len(self._announce) and self._announce[k].time <= t:
            k += 1
        done, self._announce = self._announce[:k], self._announce[k:]
        return [{"t_entry_s": a.time, "lane": a.lane, "direction": a.direction,
                 "template": a.template, "kind": a.kind, "speed_m_s": a.speed,
                 "gross_mass_kg": a.gross_mass, "index": a.index} for a in done]


    @property
    def vehicle_length(self) -> float:
        """Longest wheelbase of the templates' reference vehicles, m."""
        out = 0.0
        for ln in self.lanes:
            for t in ln.fleet.templates:
                m = t.params(float(t.gross_mass.mean))
                dx = (_model_kind(t.kind, m)).wheel_dx
                out = max(out, float(dx.max() - dx.min()))
        return out


def road_extent(scn, runs, traffic: TrafficSource | None, margin: float = 5.0
                ) -> tuple[float, float]:
    """[x_min, x_max] (m) of the road: the fixed runs' path (:func:`build.path_extent`) and,
    with traffic, the approach, deck and run-out of either direction
    (:func:`build.stream_path_extent`: bounded whatever the duration)."""
    lo, hi = build.path_extent(scn, runs, margin)
    if traffic is not None:
        a, b = build.stream_path_extent(scn.bridge.length, traffic.approach, traffic.approach,
                                        traffic.vehicle_length, margin)
        lo, hi = min(lo, a), max(hi, b)
    return lo, hi


def _slowest(tpl) -> float:
    d = tpl.speed
    lo = getattr(d, "value", None) if d.low is None else d.low
    if lo is None or not lo > 0:
        raise ValueError(f"template {tpl.name!r}: traffic needs a slowest speed; give its "
                         "speed distribution low > 0 (m/s)")
    return float(lo)


def _model_kind(kind: str, params: dict):
    return Truck7DOF(**params) if kind == "truck7dof" else SprungMass(**params)


def _model(a):
    return _model_kind(a.kind, a.params)


# ---------------------------------------------------------------------------------------------
# temperature


@dataclass(frozen=True)
class Thermal:
    """The structure temperature ``T(t)`` and ``E(T)/E_ref`` of the scenario's environment."""

    model: Any               # TemperatureModel | TemperatureTable
    k_E: float
    T_ref: float
    update_steps: int        # the E ratio is held over blocks of this many solver steps

    def temperature(self, t) -> np.ndarray:
        return np.asarray(self.model.temperature(np.asarray(t, float)), float)

    def ratio_at_step(self, k: int, dt: float) -> float:
        """E/E_ref held from step ``k`` (a multiple of ``update_steps``): at the block start."""
        return float(pe.modulus_ratio(float(self.temperature(k * dt)), self.k_E, self.T_ref))


def build_thermal(scn, seed: int) -> Thermal | None:
    env = scn.environment
    if env is None:
        return None
    model = env.temperature.physics(scn.start_hour, seed)
    steps = max(1, int(round(TEMPERATURE_UPDATE_S / scn.solver.dt)))
    return Thermal(model, env.k_E_value, float(env.T_ref), steps)


# ---------------------------------------------------------------------------------------------
# ambient and damage


def build_ambient(scn, modes, beam, seed: int):
    """``AmbientLoad`` of the scenario's ambient section on ``modes`` (None if absent). The
    loads depend on the seed only, not on the basis: one per damage state, same seed."""
    amb = scn.ambient
    if amb is None:
        return None
    breaks = sorted(set(beam.supports) | {c.x for c in beam.cracks})
    return pa.AmbientLoad(modes, scn.solver.dt, amb.spectrum.physics(), amb.spatial,
                          amb.n_segments, None if amb.span is None else tuple(amb.span),
                          breaks, seed)


def build_damage(scn, beam) -> pd.DamageTimeline | None:
    """The damage timeline (its states' beams built and checked; modes on demand)."""
    dmg = scn.damage
    if dmg is None:
        return None
    end = scn.duration_s
    if not math.isfinite(end):
        end = max(max(c.times) for c in dmg.cracks) + 1.0
    br = scn.bridge
    return pd.DamageTimeline(beam, [c.physics() for c in dmg.cracks], end, dmg.rule,
                             dmg.depth_step, dmg.time_step, br.n_modes, br.modal_method)


def change_steps(timeline: pd.DamageTimeline, dt: float) -> np.ndarray:
    """The solver step at which each damage change takes effect: the first step at or after
    its time, ``ceil(t / dt)`` (1e-9 relative guards a time that is a multiple of dt)."""
    t = np.asarray(timeline.change_times, float)
    return np.ceil(t / dt - 1e-9).astype(np.int64)


__all__ = ["SEED_KEYS", "TEMPERATURE_UPDATE_S", "subsystem_seed", "seeds", "TrafficSource",
           "road_extent",
           "Thermal", "build_thermal", "build_ambient", "build_damage", "change_steps"]
