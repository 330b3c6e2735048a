"""The stepping simulation: scenario -> modes, vehicles, road, solver, sensors -> samples.

:class:`Simulation` is the one object both the ROS node and the headless paths drive:
``advance(n_steps)`` runs the coupled solver ``n_steps`` steps and returns every sensor sample
that fell in them (:class:`SensorSamples`: sim times, measured values, clean values), plus the
/clock instants. Results do not depend on how a run is chunked.

Each sensor is sampled as its kind says (:mod:`vbi_ros.sim.kinds`, the registry of what each
scenario sensor type measures, in which unit, and how): the clean measurand at the solver rate
(w positive up, REP 103), then its signal chains. Strain and deflection are the modal sums plus
the static correction (the exact static influence lines minus the modes' static share, times
the wheels' loads on the deck; docs/static_correction.md) unless ``solver.static_correction``
is false. Temperature sensors read :meth:`Simulation.structure_temperature`.
"""
from __future__ import annotations

import json
import threading
from collections import OrderedDict
from collections.abc import Callable
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np

from vbi_ros.errors import ConfigError, InputError
from vbi_ros.physics import _kernel
from vbi_ros.sim import _disk_lru, budget, build, kinds, monitoring
from vbi_ros.sim import scenario as sc
from vbi_ros.sim.kinds import ODOM_CHANNELS
from vbi_ros.sim.scenario.sensors import BridgeSensor
from vbi_ros.sim.sensors import SignalChain, process_chains, sensor_seed


@dataclass
class SensorSamples:
    """Samples of one sensor in one :meth:`Simulation.advance` call."""

    t: np.ndarray          # (k,) sim time of each sample, s (stamp = epoch + t)
    measured: np.ndarray   # (k, dims) what the sensor reports
    clean: np.ndarray      # (k, dims) the true value at the sample instant


@dataclass
class Batch:
    """Everything one :meth:`Simulation.advance` call produced."""

    step0: int                                     # first step index covered (exclusive)
    step1: int                                     # last step index covered (inclusive)
    sensors: dict[str, SensorSamples] = field(default_factory=dict)
    clock_t: np.ndarray = field(default_factory=lambda: np.empty(0))  # /clock instants, s
    # ground-truth state stream (monitoring runs with environment/damage): columns damage
    # state index, structure temperature (deg C), E/E_ref in force; None otherwise
    truth: SensorSamples | None = None
    # traffic ground truth (runs with traffic): one record per vehicle whose front wheel
    # reached the deck in the batch (monitoring.TrafficSource.entered)
    traffic: list = field(default_factory=list)


@dataclass
class SensorInfo:
    """A sensor as the streams/bags layers need it."""

    id: str
    type: str                     # scenario sensor type
    spec: object                  # the scenario's sensor model
    dims: int
    channels: tuple[str, ...]
    decimation: int
    rate: float
    vehicle: str | None = None
    wheel_names: tuple[str, ...] = ()
    noise_variance: np.ndarray | None = None   # (dims,) (unit^2)


@contextmanager
def _located(name: str, where: str):
    """Turn a model's :class:`~vbi_ros.errors.InputError` (bad input to the physics or the
    sensor models) while building ``where`` into a one-line ConfigError naming the scenario
    part. The project's other errors pass through, and so does anything else (a ValueError
    from numpy, say): that is an internal failure, not the user's mistake."""
    try:
        yield
    except InputError as exc:
        msg = " ".join(str(exc).split()) or type(exc).__name__
        raise ConfigError(f"scenario {name}: {where}: {msg}") from None


def _process_while(chains, values: np.ndarray, active: np.ndarray) -> list:
    """``chain.process`` of each chain's columns of ``values`` on the rows where ``active``
    (runs of rows in order), ``chain.skip`` over the others; results as ``process`` gives."""
    edges = np.flatnonzero(np.diff(active.astype(np.int8))) + 1
    bounds = np.concatenate([[0], edges, [active.size]])
    out, col = [], 0
    for chain in chains:
        idx, meas, clean = [np.empty(0, np.intp)], [np.empty((0, chain.dims))], \
            [np.empty((0, chain.dims))]
        for a, b in zip(bounds[:-1], bounds[1:]):
            if active[a]:
                i, m, c = chain.process(values[a:b, col:col + chain.dims])
                idx.append(i + a)
                meas.append(m)
                clean.append(c)
            else:
                chain.skip(b - a)
        out.append((np.concatenate(idx), np.vstack(meas), np.vstack(clean)))
        col += chain.dims
    return out


class _Lru:
    """A bounded, thread-safe map of the most recently used ``maxsize`` entries (a get
    counts as a use; the least recently used is dropped). Values are shared: store
    read-only ones."""

    def __init__(self, maxsize: int):
        self.maxsize = int(maxsize)
        self._d: OrderedDict = OrderedDict()
        self._lock = threading.Lock()

    def get(self, key):
        with self._lock:
            hit = self._d.get(key)
            if hit is not None:
                self._d.move_to_end(key)
            return hit

    def put(self, key, value) -> None:
        with self._lock:
            self._d[key] = value
            self._d.move_to_end(key)
            while len(self._d) > self.maxsize:
                self._d.popitem(last=False)

    def __len__(self) -> int:
        return len(self._d)


#: intact-bridge natural frequencies (rad/s) by bridge definition: the ground truth needs them
#: and they cost a whole modal analysis (docs/performance.md), the same
#: for every run of a bridge (a sweep over vehicles, seeds, roads, crack variants...)
_INTACT_OMEGA = _disk_lru.DiskBacked(_Lru(32), "intact_omega", _disk_lru.encode_array,
                                     _disk_lru.decode_array)   # and on disk

#: the (cracked) bridge's modes by bridge definition and cracks: a sweep over vehicles,
#: speeds, roads or seeds of one bridge needs one modal analysis per process, not one per run
#: (cost: docs/performance.md). Shared read-only (arrays not writeable).
_MODES = _disk_lru.DiskBacked(_Lru(8), "modes", _disk_lru.encode_modes,
                              _disk_lru.decode_modes)   # and on disk


#: static-correction tables (vbi_ros.physics.static.ResidualTable) by damage state (bridge,
#: cracks, modal settings) and bridge-sensor points: like the modes, one per process
_STATIC = _disk_lru.DiskBacked(_Lru(8), "static", _disk_lru.encode_static,
                               _disk_lru.decode_static)   # and on disk



def _modes_key(scn: sc.Scenario) -> str:
    return json.dumps({"bridge": scn.bridge.model_dump(mode="json"),
                       "cracks": [c.model_dump(mode="json") for c in scn.cracks],
                       "crack_variant": scn.crack_variant}, sort_keys=True)


def _beam_modes(scn: sc.Scenario, beam):
    """``beam.modes(...)`` for ``scn``'s modal settings, cached per bridge definition and
    cracks (:data:`_MODES`)."""
    key = _modes_key(scn)
    hit = _MODES.get(key)
    if hit is not None:
        return hit
    br = scn.bridge
    modes = _disk_lru.frozen(beam.modes(br.n_modes, br.modal_method, **build.modal_options(scn)))
    _MODES.put(key, modes)
    return modes


def _static_table(scn: sc.Scenario, beam, modes, points, strain: bool = True, state=None):
    """The residual table of ``points`` ((x m, kind), ...) for ``scn``'s bridge and modes,
    cached per damage state and points (:data:`_STATIC`); with ``strain`` the curvature
    points are scaled by ``c_bottom`` (so they give strain, m/m, per N). ``state``: the
    cracks a damage timeline adds (JSON-able), part of the key."""
    key = json.dumps([_modes_key(scn), points, strain] + ([] if state is None else [state]))
    hit = _STATIC.get(key)
    if hit is not None:
        return hit
    from vbi_ros.physics.static import residual_table  # scipy.sparse: only on a cache miss
    xs = np.array([x for x, _ in points], float)
    kinds = [k for _, k in points]
    tab = residual_table(beam, modes, xs, kinds)
    for i, (x, k) in enumerate(points):
        if k == "curvature" and strain:
            tab.coefs[:, :, i] *= float(np.asarray(beam.c_bottom(x)).reshape(-1)[0])
    _STATIC.put(key, _disk_lru.frozen(tab))
    return tab


def _intact_key(scn: sc.Scenario) -> str:
    """What the intact modes depend on: the bridge definition (pieces, supports, mode count,
    method and its options; damping too, harmlessly) -- everything but the cracks."""
    return json.dumps(scn.bridge.model_dump(mode="json"), sort_keys=True)


def _intact_omega(scn: sc.Scenario) -> np.ndarray:
    """Natural frequencies (rad/s) of ``scn``'s bridge without its cracks (cached per bridge
    definition in :data:`_INTACT_OMEGA`; a copy)."""
    key = _intact_key(scn)
    hit = _INTACT_OMEGA.get(key)
    if hit is not None:
        return hit.copy()
    br = scn.bridge
    intact = build.build_beam(scn, intact=True)
    omega = np.array(intact.modes(br.n_modes, br.modal_method,
                                  **build.modal_options(scn)).omega, float)
    omega.flags.writeable = False
    _INTACT_OMEGA.put(key, omega)
    return omega.copy()


class _Rows:
    """Solver output rows (a History, or the current state as one row)."""

    def __init__(self, t, q, qd, qdd, vehicles, loads=None, contacts=None):
        self.t, self.q, self.qd, self.qdd, self.vehicles = t, q, qd, qdd, vehicles
        # every vehicle loading the deck (the fixed ones, or a traffic stream's live ones)
        self.loads = vehicles if loads is None else loads
        # or the same wheels by live layout (solver.ContactRows; a traffic stream)
        self.contacts = contacts
        # E(T)/E_ref r in force: static influence lines and the modes' static share both
        # scale as 1/r, so does the correction (None: r = 1, the correction untouched)
        self.static_scale: float | None = None
        self._transposed: dict[str, np.ndarray] = {}
        self._corr = None

    def correction(self, table) -> np.ndarray:
        """The static correction (k, n_points) of ``table``'s points for these rows: every
        wheel's load on the deck (minus its contact force) at its contact point; computed
        once for all the sensors reading it."""
        if self._corr is None and self.contacts is not None:
            # block by block: a row's terms are the same wheels in the same order as with
            # every vehicle's columns side by side (the others carry no load), the same bits
            k = len(self.t)
            self._corr = np.zeros((k, len(table.x)))
            for c in self.contacts:
                r = slice(c.row0, c.row0 + len(c.contact_x))
                self._corr[r] = table.correction(c.contact_x, -c.contact_force)
            if self.static_scale is not None:
                self._corr = self._corr * self.static_scale
        if self._corr is None:
            k = len(self.t)
            if self.loads:
                X = np.hstack([np.asarray(v.contact_x, float).reshape(k, -1)
                               for v in self.loads])
                p = -np.hstack([np.asarray(v.contact_force, float).reshape(k, -1)
                                for v in self.loads])
            else:
                X = p = np.zeros((k, 0))
            self._corr = table.correction(X, p)
            if self.static_scale is not None:
                self._corr = self._corr * self.static_scale
        return self._corr

    def dot(self, field: str, v: np.ndarray) -> np.ndarray:
        """``kinds.dot_rows(self.<field>, v)`` (same bits), from a contiguous transposed copy of
        the field made once for all the bridge sensors reading it."""
        aT = self._transposed.get(field)
        if aT is None:
            aT = self._transposed[field] = np.ascontiguousarray(getattr(self, field).T)
        out = np.zeros(aT.shape[1])
        nz = np.flatnonzero(v)
        if _kernel.AVAILABLE and aT.shape[1] > 1:   # compiled, the same operations
            _kernel.rows_dot(aT, nz, np.ascontiguousarray(v[nz], dtype=float), out)
            return out
        for i in nz:
            out += aT[i] * v[i]
        return out


class Simulation:
    """A scenario, built and ready to step.

    Parameters
    ----------
    scenario : a validated :class:`~vbi_ros.sim.scenario.Scenario`
    seed : overrides the scenario's base seed (road roughness and sensor noise both derive
        from it, as independent streams); None keeps the scenario's.
    """

    def __init__(self, scenario: sc.Scenario, seed: int | None = None):
        self.scenario = scenario
        self.name = scenario.name or "scenario"
        with _located(self.name, "bridge"):
            self.beam = build.build_beam(scenario)
        # the cost first: nothing is allocated for a run that cannot fit (budget.Limits)
        self.estimate = budget.check(scenario, beam=self.beam)
        self.dt = float(scenario.solver.dt)
        self.epoch = float(scenario.output.epoch)
        self.duration = float(scenario.duration_s)
        self.n_steps = int(scenario.n_steps)
        br = scenario.bridge
        if self.estimate.modal_seconds >= 5.0 and _MODES.get(_modes_key(scenario)) is None:
            budget.notify(f"modal analysis: {br.n_modes} modes ({br.modal_method} method, "
                          f"{len(br.pieces)} pieces, {len(scenario.cracks)} cracks), about "
                          f"{self.estimate.modal_seconds:.2g} s...")
        with _located(self.name, "bridge (modal analysis of the pieces, supports and cracks)"):
            self.modes = _beam_modes(scenario, self.beam)
        self.base_beam, self.base_modes = self.beam, self.modes
        self.timeline: Any = None   # the DamageTimeline of a damage section
        self._states: dict[int, tuple] = {}
        if scenario.damage is not None:
            with _located(self.name, "damage"):
                self.timeline = timeline = monitoring.build_damage(scenario, self.beam)
            assert timeline is not None   # a damage section builds a timeline
            self._change_steps = monitoring.change_steps(timeline, self.dt)
            n = len(timeline)
            if n > 1:
                budget.notify(f"damage timeline: {n} states, a modal analysis each...")
            with _located(self.name, "damage (modal analysis of a damage state)"):
                for k in range(n):          # every state's modes now, not mid-stream
                    self._state_beam_modes(k)
        self._intact_omega: np.ndarray | None = None
        self.warnings = list(scenario.warnings())
        w = sc.dt_warning(self.dt, float(self.modes.omega[-1]), scenario.solver.beta,
                          scenario.solver.gamma)
        if w:
            self.warnings.append(w)
        self.vehicle_ids = [v.id for v in scenario.vehicles]
        self.reset(seed)
        if self.n_steps >= 2_000_000 and not scenario.unbounded:
            budget.notify(f"{self.n_steps:,} solver steps to run ({self.duration:g} s at "
                          f"dt = {self.dt:g} s)")

    @classmethod
    def load(cls, name_or_path: str | Path | None = None, overrides=(), seed: int | None = None):
        """Build from a preset name or YAML path (``None`` / ``"default"``: the built-in one)."""
        return cls(sc.load_scenario(name_or_path, overrides=overrides), seed=seed)

    # -- set-up ------------------------------------------------------------------------
    def reset(self, seed: int | None = None) -> None:
        """Back to t = 0 (same seed unless one is given)."""
        scn = self.scenario
        if seed is not None:
            if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
                raise ConfigError(f"seed must be an integer >= 0, got {seed!r}")
            self.seed = self._road_seed = int(seed)
        elif not hasattr(self, "seed"):
            self.seed, self._road_seed = int(scn.seed), int(scn.road_seed())
        with _located(self.name, "vehicles"):
            self.runs = build.build_runs(scn)
        if scn.monitoring:
            self._reset_monitoring()
        else:
            self._thermal: monitoring.Thermal | None = None
            self._traffic: monitoring.TrafficSource | None = None
            self._ambient = None
            with _located(self.name, "road"):
                self.road = build.build_road(scn, self.runs, seed=self._road_seed)
            with _located(self.name, "solver (with the vehicles and road)"):
                self.solver = build.build_solver(scn, self.modes, self.runs, self.road)
        self.step_count = 0
        self._liftoff: set[str] = set()
        with _located(self.name, "sensors"):
            self._build_sensors()
        self._clock_dec = max(1, int(round(1.0 / (scn.output.clock_rate * self.dt))))
        self._pending0 = True  # step 0 (initial state) not yet sampled

    # -- long-term monitoring (issue 15) -------------------------------------------------
    def _state_beam_modes(self, k: int) -> tuple:
        """(beam, modes) of damage state ``k`` (the scenario's own when there is no timeline
        or the state adds no crack); each state's modal analysis once."""
        hit = self._states.get(k)
        if hit is not None:
            return hit
        tl = self.timeline
        if tl is None or not tl.states[k].cracks:
            out = (self.base_beam, self.base_modes)
        else:
            beam = tl.beam(k)
            br = self.scenario.bridge
            modes = _disk_lru.frozen(beam.modes(br.n_modes, br.modal_method,
                                       **build.modal_options(self.scenario)))
            out = (beam, modes)
        self._states[k] = out
        return out

    def _reset_monitoring(self) -> None:
        """Build the monitoring run: per-subsystem seeds, temperature, traffic, the road
        around the vehicles' paths, ambient load on damage state 0, and a solver that takes
        runs as they come (traffic), an external modal force (ambient), a stiffness ratio
        (temperature) and basis changes (damage)."""
        scn = self.scenario
        self.seeds = monitoring.seeds(self.seed)
        self.damage_state = 0
        self.beam, self.modes = self._state_beam_modes(0)
        with _located(self.name, "environment"):
            self._thermal = monitoring.build_thermal(scn, self.seeds["temperature"])
        with _located(self.name, "traffic"):
            self._traffic = None if scn.traffic is None else \
                monitoring.TrafficSource(scn, self.seeds["traffic"])
        with _located(self.name, "road"):
            self.road = build.build_road(
                scn, self.runs, seed=self._road_seed,
                extent=monitoring.road_extent(scn, self.runs, self._traffic))
        with _located(self.name, "ambient"):
            self._ambient = monitoring.build_ambient(scn, self.modes, self.beam,
                                                     self.seeds["ambient"])
        self._ratio = 1.0
        self._ratio_block = -1
        options: dict[str, Any] = {"kinks": [c.x for c in self.beam.cracks]}
        if self._traffic is not None:
            options["stream"] = True
        if self._ambient is not None:
            options["modal_force"] = self._ambient.modal_forces
        with _located(self.name, "solver (with the vehicles and road)"):
            self.solver = build.build_solver(scn, self.modes, self.runs, self.road, **options)
        self._truth_dec = scn.decimation(scn.truth_rate)
        self._truth_published = 0   # damage changes whose ground truth went out

    def structure_temperature(self, t) -> np.ndarray:
        """Temperature of the structure (deg C) at sim times ``t`` (s), the shape of ``t``
        (what temperature sensors measure): the environment's T(t), or the reference
        temperature :data:`vbi_ros.physics.environment.T_REF` without an environment."""
        from vbi_ros.physics.environment import T_REF
        t = np.asarray(t, float)
        if self._thermal is None:
            return np.full(t.shape, T_REF)
        return self._thermal.temperature(t)

    def modulus_ratio_at(self, steps) -> np.ndarray:
        """E/E_ref in force at solver steps ``steps``: held over blocks of
        ``update_steps`` steps, the value at the block start (step 0: its own)."""
        steps = np.asarray(steps, np.int64)
        th = self._thermal
        if th is None:
            return np.ones(steps.shape)
        from vbi_ros.physics.environment import modulus_ratio
        M = th.update_steps
        start = np.where(steps > 0, (steps - 1) // M * M, 0)
        return np.asarray(modulus_ratio(th.temperature(start * self.dt), th.k_E, th.T_ref),
                          float).reshape(steps.shape)

    def damage_state_at(self, steps) -> np.ndarray:
        """Index of the damage state of solver steps ``steps`` (a change taking effect at
        step s: steps >= s are in the new state)."""
        steps = np.asarray(steps, np.int64)
        if self.timeline is None:
            return np.zeros(steps.shape, np.int64)
        return np.searchsorted(self._change_steps, steps, side="right").astype(np.int64)

    def _segment(self, n: int) -> int:
        """Before stepping from ``step_count``: apply what takes effect now (a damage change,
        a new E ratio), hand the solver every run starting soon; the number of steps (<= n)
        until the next change."""
        s = self.step_count
        sv = self.solver
        tl = self.timeline
        if tl is not None:
            k = int(self.damage_state_at(s + 1))
            if k != self.damage_state:
                self._change_state(k)
            nxt = self._change_steps[self._change_steps > s + 1]
            if len(nxt):
                n = min(n, int(nxt[0]) - 1 - s)
        th = self._thermal
        if th is not None:
            M = th.update_steps
            block = s // M
            if block != self._ratio_block:
                self._ratio = float(self.modulus_ratio_at(s + 1))
                sv.set_stiffness_ratio(self._ratio)
                self._ratio_block = block
            n = min(n, (block + 1) * M - s)
        if self._traffic is not None:
            # every run starting before the longest chunk the solver may prepare from the
            # end of this segment: its live set at each chunk fill then depends on the fill's
            # step alone, not on how advance() is called (the same bits whatever the
            # chunking), and an arrival never forces an early refill of the tables
            ahead = n + sv.max_chunk_steps + 2
            new = self._traffic.runs_until((s + ahead) * self.dt)
            if new:
                sv.add_runs([r for _, r in new])
        return max(1, n)

    def _change_state(self, k: int) -> None:
        """Switch to damage state ``k`` at the current step boundary: new basis, the modal
        state carried over (damage.transfer_state), the ambient load re-projected (same
        seed), bridge sensors re-bound to the new modes."""
        from vbi_ros.physics.damage import transfer_state
        old_beam, old_modes = self.beam, self.modes
        beam, modes = self._state_beam_modes(k)
        q, qd = transfer_state(old_beam, beam, old_modes, modes, self.solver.q, self.solver.qd)
        options = {"kinks": [c.x for c in beam.cracks]}
        if self._ambient is not None:
            self._ambient = monitoring.build_ambient(self.scenario, modes, beam,
                                                     self.seeds["ambient"])
            options["modal_force"] = self._ambient.modal_forces
        self.solver.change_basis(modes, q, qd, **options)
        self.beam, self.modes, self.damage_state = beam, modes, k
        self._bind_bridge_sensors()

    def _truth_samples(self, first: int, last: int) -> SensorSamples:
        """The ground-truth state stream at steps first..last (multiples of its decimation):
        [damage-state index, structure temperature deg C, E/E_ref in force]."""
        d = self._truth_dec
        k = np.arange(-(-first // d) * d, last + 1, d, dtype=np.int64)
        t = k * self.dt
        vals = np.column_stack([self.damage_state_at(k).astype(float),
                                self.structure_temperature(t), self.modulus_ratio_at(k)]) \
            if len(k) else np.zeros((0, 3))
        return SensorSamples(t, vals, vals)

    def ground_truth_changes(self) -> list[tuple[float, dict]]:
        """Ground truths of damage changes that took effect since the last call:
        ``[(t_effective_s, ground truth), ...]`` (the node and the bag writer re-publish
        the latched /vbi/ground_truth with each)."""
        if self.timeline is None:
            return []
        out = []
        while self._truth_published < len(self._change_steps) and \
                self._change_steps[self._truth_published] <= self.step_count:
            i = self._truth_published + 1
            out.append((float(self._change_steps[i - 1] * self.dt), self.ground_truth(i)))
            self._truth_published += 1
        return out

    def _site(self, s, veh=None):
        col = self._static_col.get(s.id)
        k = kinds.kind(s.type)
        return kinds.Site(self, 1.0 / self.dt, sensor_seed(self.seed, s.id),
                          static=None if col is None else (self._static, col),
                          vehicle=veh[s.vehicle] if k.mount == kinds.VEHICLE else None)

    def _bind_static(self) -> None:
        """The static-correction table of the bridge sensors' points for the current damage
        state's beam and modes."""
        scn = self.scenario
        L = self.beam.length
        self._static = None
        self._static_col: dict[str, int] = {}
        if scn.solver.static_correction:
            points: list = []
            for s in scn.sensors:
                response = kinds.kind(s.type).static_response
                if response is not None and isinstance(s, BridgeSensor) and 0.0 <= s.x <= L:
                    pt = [float(s.x), response]
                    if pt not in points:
                        points.append(pt)
                    self._static_col[s.id] = points.index(pt)
            if points:
                state = None if self.beam is self.base_beam else \
                    [[c.x, c.flexibility] for c in self.beam.cracks]
                self._static = _static_table(scn, self.beam, self.modes, points, state=state)

    def _bind_bridge_sensors(self) -> None:
        """Re-bind the bridge sensors' measurands to the current damage state (its modes and
        static table); their signal chains (filter state, noise streams) carry on."""
        self._bind_static()
        for s in self.scenario.sensors:
            if kinds.kind(s.type).mount == kinds.BRIDGE:
                self._eval[s.id] = kinds.kind(s.type).sample(self._site(s), s).evaluate

    def _build_sensors(self) -> None:
        """Every scenario sensor sampled as its kind says (:mod:`vbi_ros.sim.kinds`)."""
        scn = self.scenario
        L = self.beam.length
        self._bind_static()
        veh = {v.id: (i, r.model, v) for i, (v, r) in enumerate(zip(scn.vehicles, self.runs))}
        self.sensors: list[SensorInfo] = []
        self._chains: dict[str, list[SignalChain]] = {}
        self._eval: dict[str, Callable[[_Rows], np.ndarray]] = {}
        for s in scn.sensors:
            k = kinds.kind(s.type)
            vehicle = getattr(s, "vehicle", None)
            if k.mount == kinds.BRIDGE and isinstance(s, BridgeSensor) and not 0.0 <= s.x <= L:
                raise InputError(f"sensor {s.id}: x = {s.x:g} m outside [0, {L:g}] m")
            sampling = k.sample(self._site(s, veh), s)
            chains = list(sampling.chains)
            self._eval[s.id] = sampling.evaluate
            var = np.concatenate([np.asarray(c.noise_rms, float) ** 2 for c in chains])
            self.sensors.append(SensorInfo(
                id=s.id, type=s.type, spec=s, dims=sum(c.dims for c in chains),
                channels=sampling.channels, decimation=chains[0].decimation,
                rate=float(s.rate), vehicle=vehicle,
                wheel_names=sampling.channels if k.channels is None else (),
                noise_variance=var))
            self._chains[s.id] = chains

    # -- state -----------------------------------------------------------------------
    @property
    def time(self) -> float:
        """Simulated time now, s (stamps are epoch + time)."""
        return self.step_count * self.dt

    @property
    def steps_left(self) -> int:
        return max(0, self.n_steps - self.step_count)

    @property
    def done(self) -> bool:
        return self.step_count >= self.n_steps

    @property
    def fastest_sample_steps(self) -> int:
        """Solver steps per sample of the fastest sensor (1 if there are no sensors)."""
        return min((s.decimation for s in self.sensors), default=1)

    def stamp_ns(self, t) -> np.ndarray:
        """Integer-nanosecond stamps ``epoch + t`` for sim times ``t`` (s)."""
        return np.rint((self.epoch + np.asarray(t, float)) * 1e9).astype(np.int64)

    def _current_rows(self) -> _Rows:
        """The current state as one row, shaped like a solver History."""
        s = self.solver
        vs = [SimpleNamespace(y=st.y[None], yd=st.yd[None], ydd=st.ydd[None],
                              x=np.array([st.x]), contact_x=st.contact_x[None],
                              contact_force=st.contact_force[None],
                              active=np.array([st.active]), liftoff=st.liftoff[None])
              for st in s.vehicle_states]
        rows = _Rows(np.array([self.time]), s.q[None], s.qd[None], s.qdd[None],
                     vs[:len(self.runs)], loads=vs)
        if self._thermal is not None:
            rows.static_scale = 1.0 / float(self.modulus_ratio_at(self.step_count))
        return rows

    def current_history(self):
        """The state now as a one-row solver :class:`~vbi_ros.physics.solver.History`
        (before the first :meth:`advance`: the initial state at t = 0)."""
        from vbi_ros.physics.solver import History, VehicleHistory
        s = self.solver
        vs = [VehicleHistory(y=st.y[None], yd=st.yd[None], ydd=st.ydd[None],
                             x=np.array([st.x]), contact_x=st.contact_x[None],
                             contact_force=st.contact_force[None], liftoff=st.liftoff[None],
                             on_bridge=np.array([st.on_bridge]), active=np.array([st.active]))
              for st in s.vehicle_states[:len(self.runs)]]
        return History(np.array([self.time]), s.q[None].copy(), s.qd[None].copy(),
                       s.qdd[None].copy(), vs)

    def bridge_response(self, history, x) -> dict[str, np.ndarray]:
        """Deck ``deflection`` (m), ``acceleration`` (m/s^2) and ``curvature`` w'' (1/m) at
        positions ``x`` (m) for the rows of a solver History, (k, len(x)) each: what the
        bridge sensors measure (clean), so with ``solver.static_correction`` deflection and
        curvature include the correction (scaled by E_ref/E in force with an environment);
        acceleration is modal. The rows must be in the damage state in force now (their q
        are in its modal basis): advance by :meth:`segment_steps` to get such histories.

        Raises:
            ValueError: rows of another damage state than the one in force.
        """
        x = np.atleast_1d(np.asarray(x, float))
        q, qdd = np.asarray(history.q), np.asarray(history.qdd)
        steps = np.rint(np.asarray(history.t, float) / self.dt).astype(np.int64)
        if self.timeline is not None and len(steps) and np.any(
                self.damage_state_at(steps) != self.damage_state_at(self.step_count)):
            raise ValueError("bridge_response: the history holds rows of another damage state "
                             "(another modal basis) than the one in force")
        out = {"deflection": q @ self.modes.shape(x, 0),
               "acceleration": qdd @ self.modes.shape(x, 0),
               "curvature": q @ self.modes.shape(x, 2)}
        if self.scenario.solver.static_correction and len(x) and len(q):
            pts = [[float(v), "deflection"] for v in x] + [[float(v), "curvature"] for v in x]
            state = None if self.beam is self.base_beam else \
                [[c.x, c.flexibility] for c in self.beam.cracks]
            tab = _static_table(self.scenario, self.beam, self.modes, pts, strain=False,
                                state=state)
            rows = _Rows(history.t, q, history.qd, qdd, history.vehicles)
            corr = rows.correction(tab)
            if self._thermal is not None:
                corr = corr * (1.0 / self.modulus_ratio_at(steps))[:, None]
            out["deflection"] = out["deflection"] + corr[:, :len(x)]
            out["curvature"] = out["curvature"] + corr[:, len(x):]
        return out

    @property
    def n_damage_states(self) -> int:
        """Damage states of the run (1 without a damage timeline)."""
        return 1 if self.timeline is None else len(self.timeline)

    def state_modes(self, k: int):
        """The modal basis (:class:`~vbi_ros.physics.modal_basis.ModalBasis`) of damage state
        ``k`` (0: the scenario's own bridge)."""
        if not 0 <= int(k) < self.n_damage_states:
            raise ValueError(f"damage state {k} out of 0..{self.n_damage_states - 1}")
        return self._state_beam_modes(int(k))[1] if self.timeline is not None else self.modes

    def segment_steps(self, n: int) -> int:
        """Most steps (<= ``n``, >= 1 unless the run is done) from now that stay in one
        damage state and one E-ratio block: an :meth:`advance` by it returns rows of one
        modal basis and one stiffness ratio (what :meth:`bridge_response` needs)."""
        s = self.step_count
        n = min(int(n), self.steps_left)
        if self.timeline is not None:     # as _segment cuts: rows s+1.. share one state
            nxt = self._change_steps[self._change_steps > s + 1]
            if len(nxt):
                n = min(n, int(nxt[0]) - 1 - s)
        if self._thermal is not None:
            M = self._thermal.update_steps
            n = min(n, (s // M + 1) * M - s)
        return max(min(1, self.steps_left), n)

    # -- stepping --------------------------------------------------------------------
    @property
    def streaming(self) -> bool:
        """True if vehicles come and go as a stream (traffic): solver rows then carry the
        fixed vehicles (the scenario's ``vehicles``, always, first, in their order: they
        carry the vehicle sensors) and the traffic vehicles live in that call (no sensors)."""
        return self._traffic is not None

    def _history_rows(self, h) -> _Rows:
        # the fixed vehicles are the first len(self.runs) of every history (solver ids 0..)
        nf = len(self.runs)
        rows = _Rows(h.t, h.q, h.qd, h.qdd, list(h.vehicles[:nf]) if nf else [],
                     loads=h.vehicles, contacts=h.contacts) \
            if self.streaming else _Rows(h.t, h.q, h.qd, h.qdd, h.vehicles)
        if self._thermal is not None:
            rows.static_scale = 1.0 / self._ratio
        return rows

    def advance(self, n_steps: int) -> Batch:
        """Advance up to ``n_steps`` solver steps (never past the scenario's end); return the
        samples of steps ``(step_count, step_count + n]`` (plus step 0 on the first call).
        The solver's own rows of those steps stay in :attr:`solver_history`. With monitoring
        sections the steps are cut where a damage change or a new E ratio takes effect (at
        fixed steps, so the results do not depend on ``n_steps``)."""
        n = int(min(max(int(n_steps), 0), self.steps_left))
        batch = Batch(step0=self.step_count, step1=self.step_count + n)
        out: dict[str, tuple[list, list, list]] = {info.id: ([], [], []) for info in self.sensors}
        first_step = None
        if self._pending0:
            self._sample(0, self._current_rows(), out)
            first_step = 0
            self._pending0 = False
        self.solver_history = None
        monitored = self.scenario.monitoring
        hists = []
        done = 0
        while done < n:
            m = self._segment(n - done) if monitored else n - done
            h = self.solver.advance(m)
            hists.append(h)
            self._note_liftoff(h)
            if first_step is None:
                first_step = self.step_count + 1
            self._sample(self.step_count + 1, self._history_rows(h), out)
            self.step_count += m
            done += m
        if hists:
            self.solver_history = hists[0] if len(hists) == 1 else self._concat(hists)
        if first_step is None:  # nothing to do: empty samples
            for info in self.sensors:
                batch.sensors[info.id] = SensorSamples(np.empty(0), np.empty((0, info.dims)),
                                                       np.empty((0, info.dims)))
            if monitored and self._has_truth_stream:
                batch.truth = SensorSamples(np.empty(0), np.empty((0, 3)), np.empty((0, 3)))
            return batch
        for info in self.sensors:
            ts, meas, clean = out[info.id]
            batch.sensors[info.id] = SensorSamples(np.concatenate(ts), np.vstack(meas),
                                                   np.vstack(clean))
        last = self.step_count
        if monitored and self._has_truth_stream:
            batch.truth = self._truth_samples(first_step, last)
        if self._traffic is not None:
            batch.traffic = self._traffic.entered(last * self.dt)
        k0 = -(-first_step // self._clock_dec)
        batch.clock_t = np.arange(k0 * self._clock_dec, last + 1, self._clock_dec) * self.dt
        return batch

    @property
    def _has_truth_stream(self) -> bool:
        scn = self.scenario
        return scn.environment is not None or scn.damage is not None

    def _note_liftoff(self, h) -> None:
        nf = len(self.runs)
        if self.streaming:
            for c in h.contacts:
                lift = (c.contact_force < 0).any(axis=0)     # per wheel, over the rows
                if not lift.any():
                    continue
                for p, iv in enumerate(c.run_ids):
                    w = slice(c.wslice[p], c.wslice[p + 1])
                    if iv >= nf and ((c.contact_force[:, w] < 0) & c.active[:, p:p + 1]).any():
                        self._liftoff.add(f"traffic vehicle {iv - nf}")
            if not nf:
                return
        for iv, vh in enumerate(h.vehicles[:nf]):
            if vh.liftoff.any():
                names = [w.name for w in self.runs[iv].model.wheels]
                for j in np.flatnonzero(vh.liftoff.any(axis=0)):
                    self._liftoff.add(f"{self.vehicle_ids[iv]}/{names[j]}")

    def _concat(self, hists):
        """One History of consecutive ones (vehicles: the fixed ones; traffic vehicles,
        which come and go between them, are left out)."""
        from vbi_ros.physics.solver import History, VehicleHistory
        cat = np.concatenate
        vs = []
        for iv in range(len(self.runs)):
            parts = [h.vehicles[iv] for h in hists]
            vs.append(VehicleHistory(**{f: cat([getattr(p, f) for p in parts])
                                        for f in VehicleHistory.__dataclass_fields__}))
        return History(cat([h.t for h in hists]), cat([h.q for h in hists]),
                       cat([h.qd for h in hists]), cat([h.qdd for h in hists]), vs)

    def _sample(self, start: int, rows, out: dict) -> None:
        """Every sensor's samples of ``rows`` (solver steps from ``start``) appended to
        ``out``: every chain of every sensor at once (one filter call per anti-alias
        design); a vehicle's sensors only while it is active (no stream before it starts or
        after it retires: a force dropping to 0 would ring through the filter)."""
        chains, chunks, grouped, partial = [], [], [], []
        for info in self.sensors:
            values = self._eval[info.id](rows)
            if not np.all(np.isfinite(values)):
                self._non_finite(info, rows, values)
            active = None if info.vehicle is None else \
                rows.vehicles[self.vehicle_ids.index(info.vehicle)].active
            if active is not None and not active.all():
                partial.append((info, values, np.asarray(active, bool)))
                continue
            grouped.append(info)
            col = 0
            for chain in self._chains[info.id]:
                chains.append(chain)
                chunks.append(values[:, col:col + chain.dims])
                col += chain.dims
        results = iter(process_chains(chains, chunks))
        res_by = {info.id: [next(results) for _ in self._chains[info.id]] for info in grouped}
        for info, values, active in partial:
            res_by[info.id] = _process_while(self._chains[info.id], values, active)
        for info in self.sensors:
            res = res_by[info.id]
            for _, m, _ in res:
                if not np.all(np.isfinite(m)):
                    raise ConfigError(f"scenario {self.name}: sensor {info.id}: its "
                                      "measured values are not finite (check its noise, "
                                      "bias and adc settings)")
            ts, meas, clean = out[info.id]
            ts.append((start + res[-1][0]) * self.dt)
            meas.append(np.hstack([m for _, m, _ in res]))
            clean.append(np.hstack([c for _, _, c in res]))

    def _non_finite(self, info, rows, values) -> None:
        """Raise ConfigError: the solution went non-finite (a numerically unstable run)."""
        bad = np.flatnonzero(~np.all(np.isfinite(values), axis=1))
        t = float(rows.t[bad[0]]) if bad.size else self.time
        active = getattr(rows, "vehicles", None)
        if info.vehicle is not None and active is not None:
            iv = self.vehicle_ids.index(info.vehicle)
            if not np.asarray(active[iv].active)[bad].any():
                return  # a retired vehicle's frozen values are not sampled
        raise ConfigError(
            f"scenario {self.name}: the solution is not finite at t = {t:.6g} s (sensor "
            f"{info.id}): the run is numerically unstable for these values; check solver.dt "
            "(and solver.beta/gamma), the vehicles' stiffnesses, masses and speeds")

    def status(self) -> dict:
        """Health for /diagnostics: vehicles on the bridge, wheels that lifted off since the
        last call (then cleared), clipped ADC samples."""
        states = self.solver.vehicle_states
        lift = sorted(self._liftoff)
        self._liftoff = set()
        clipped = {sid: sum(c.n_clipped for c in ch) for sid, ch in self._chains.items()}
        out = {"vehicles_on_bridge": sum(1 for s in states if s.on_bridge),
               "liftoff_wheels": lift,
               "clipped_samples": {k: v for k, v in clipped.items() if v}}
        if self.scenario.monitoring:
            out["damage_state"] = int(self.damage_state_at(self.step_count))
            out["modulus_ratio"] = float(self.modulus_ratio_at(self.step_count))
            if self._traffic is not None:
                out["vehicles_total"] = self._traffic.started(self.time)
        return out

    # -- ground truth ----------------------------------------------------------------
    def intact_omega(self) -> np.ndarray:
        """Natural frequencies (rad/s) of the bridge without its cracks: the damaged ones when
        there are no cracks, else computed once per bridge definition in a process."""
        if self._intact_omega is None:
            self._intact_omega = (np.array(self.base_modes.omega, float)
                                  if not self.base_beam.cracks
                                  else _intact_omega(self.scenario))
        return self._intact_omega

    def ground_truth(self, state: int | None = None) -> dict:
        """Labels for damage-detection pipelines (JSON-ready). With a damage timeline:
        those of damage ``state`` (default: the one in force now), with ``damage_state``,
        ``t_effective_s`` (when it takes effect, sim s) and the whole ``damage_timeline``.
        Frequencies are at the reference temperature; with an environment, every frequency
        at time t is ``sqrt(E(T(t))/E_ref)`` times them (``frequency_scale``; the state
        stream /vbi/ground_truth/state carries E/E_ref)."""
        scn = self.scenario
        if state is None:
            state = int(self.damage_state_at(self.step_count)) if self.timeline is not None \
                else 0
        beam, modes = self._state_beam_modes(state) if self.timeline is not None else \
            (self.beam, self.modes)
        cracks = []
        for c in beam.cracks:
            assert c.flexibility is not None   # the beam resolves each crack's flexibility
            h = beam.height(c.x)
            cracks.append({"x": float(c.x),
                           "depth": None if c.depth is None else float(c.depth),
                           "flexibility": float(c.flexibility),
                           "section_height": None if h is None else float(np.ravel(h)[0])})
        om_d, om_i = modes.omega, self.intact_omega()
        gt = {
            "scenario_name": self.name,
            "damaged": bool(cracks),
            "cracks": cracks,
            "crack_variant": scn.crack_variant,
            "frequencies_damaged_hz": [float(v) for v in om_d / (2 * np.pi)],
            "frequencies_intact_hz": [float(v) for v in om_i / (2 * np.pi)],
            "omega_damaged_rad_s": [float(v) for v in om_d],
            "omega_intact_rad_s": [float(v) for v in om_i],
            "bridge_length": float(beam.length),
            "supports": [float(s) for s in beam.supports],
            "vehicles": [v.model_dump(mode="json") for v in scn.vehicles],
            # when each vehicle exists (its sensor streams run exactly then), s
            "vehicle_activity": {
                vid: {"from_s": max(0.0, float(r.start_time)),
                      "until_s": float(r.end_time(beam.length))}
                for vid, r in zip(self.vehicle_ids, self.runs)},
            "sensors": [{"id": s.id, "type": s.type, "rate_hz": s.rate,
                         "x": getattr(s.spec, "x", None), "vehicle": s.vehicle,
                         "channels": list(s.channels),
                         "noise_variance": [float(v) for v in s.noise_variance]
                         if s.noise_variance is not None else []}
                        for s in self.sensors],
            "seed": self.seed,
            "road_seed": self._road_seed,
            "sim_epoch": self.epoch,
            "dt": self.dt,
            "duration": None if scn.unbounded else self.duration,
            # the solver kernel: "numba" and "numpy" agree to round-off, not bit for bit
            "solver_backend": self.solver.backend,
            "warnings": list(self.warnings),
            "derived": scn.derived(),
            "scenario": scn.resolved_dict(),
        }
        if scn.monitoring:
            gt.update(self._monitoring_truth(state))
        return gt

    def _monitoring_truth(self, state: int) -> dict:
        scn = self.scenario
        out: dict = {"seeds": {k: str(v) for k, v in self.seeds.items()},
                     "unbounded": scn.unbounded, "start_hour": scn.start_hour}
        if self.timeline is not None:
            t_eff = 0.0 if state == 0 else float(self._change_steps[state - 1] * self.dt)
            out.update(damage_state=state, t_effective_s=t_eff,
                       damage_timeline=[dict(d, t_effective_s=0.0 if d["index"] == 0 else
                                             float(self._change_steps[d["index"] - 1] * self.dt))
                                        for d in self.timeline.describe()])
        if self._thermal is not None:
            th = self._thermal
            out["environment"] = {"k_E_per_K": th.k_E, "T_ref_C": th.T_ref,
                                  "update_s": th.update_steps * self.dt,
                                  "modulus": "E(T) = E_ref (1 + k_E (T - T_ref))"}
            out["frequency_scale"] = "sqrt(E(T)/E_ref)"
        if self._traffic is not None:
            out["traffic"] = {"lanes": [ln.name for ln in self._traffic.lanes],
                              "approach_length": self._traffic.approach}
        return out


__all__ = ["Simulation", "SensorSamples", "SensorInfo", "Batch", "ODOM_CHANNELS"]
