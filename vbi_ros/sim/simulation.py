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

import numpy as np

from vbi_ros.errors import ConfigError, InputError
from vbi_ros.physics import _kernel
from vbi_ros.sim import _disk_lru, budget, build, kinds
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


def _static_table(scn: sc.Scenario, beam, modes, points, strain: bool = True):
    """The residual table of ``points`` ((x m, kind), ...) for ``scn``'s bridge and modes,
    cached per damage state and points (:data:`_STATIC`); with ``strain`` the curvature
    points are scaled by ``c_bottom`` (so they give strain, m/m, per N)."""
    key = json.dumps([_modes_key(scn), points, strain])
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

    def __init__(self, t, q, qd, qdd, vehicles):
        self.t, self.q, self.qd, self.qdd, self.vehicles = t, q, qd, qdd, vehicles
        self._transposed: dict[str, np.ndarray] = {}
        self._corr = None

    def correction(self, table) -> np.ndarray:
        """The static correction (k, n_points) of ``table``'s points for these rows: every
        wheel's load on the deck (minus its contact force) at its contact point; computed
        once for all the sensors reading it."""
        if self._corr is None:
            k = len(self.t)
            if self.vehicles:
                X = np.hstack([np.asarray(v.contact_x, float).reshape(k, -1)
                               for v in self.vehicles])
                p = -np.hstack([np.asarray(v.contact_force, float).reshape(k, -1)
                                for v in self.vehicles])
            else:
                X = p = np.zeros((k, 0))
            self._corr = table.correction(X, p)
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
        # the cost first: nothing is allocated for a run that cannot fit (budget.Limits)
        self.estimate = budget.check(scenario)
        self.dt = float(scenario.solver.dt)
        self.epoch = float(scenario.output.epoch)
        self.duration = float(scenario.duration_s)
        self.n_steps = int(scenario.n_steps)
        with _located(self.name, "bridge"):
            self.beam = build.build_beam(scenario)
        br = scenario.bridge
        if self.estimate.modal_seconds >= 5.0 and _MODES.get(_modes_key(scenario)) is None:
            budget.notify(f"modal analysis: {br.n_modes} modes ({br.modal_method} method, "
                          f"{len(br.pieces)} pieces, {len(scenario.cracks)} cracks), about "
                          f"{self.estimate.modal_seconds:.2g} s...")
        with _located(self.name, "bridge (modal analysis of the pieces, supports and cracks)"):
            self.modes = _beam_modes(scenario, self.beam)
        self._intact_omega: np.ndarray | None = None
        self.warnings = list(scenario.warnings())
        w = sc.dt_warning(self.dt, float(self.modes.omega[-1]), scenario.solver.beta,
                          scenario.solver.gamma)
        if w:
            self.warnings.append(w)
        self.vehicle_ids = [v.id for v in scenario.vehicles]
        self.reset(seed)
        if self.n_steps >= 2_000_000:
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

    def _build_sensors(self) -> None:
        """Every scenario sensor sampled as its kind says (:mod:`vbi_ros.sim.kinds`)."""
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
                self._static = _static_table(scn, self.beam, self.modes, points)
        veh = {v.id: (i, r.model, v) for i, (v, r) in enumerate(zip(scn.vehicles, self.runs))}
        self.sensors: list[SensorInfo] = []
        self._chains: dict[str, list[SignalChain]] = {}
        self._eval: dict[str, Callable[[_Rows], np.ndarray]] = {}
        rate = 1.0 / self.dt
        for s in scn.sensors:
            k = kinds.kind(s.type)
            vehicle = getattr(s, "vehicle", None)
            if k.mount == kinds.BRIDGE and isinstance(s, BridgeSensor) and not 0.0 <= s.x <= L:
                raise InputError(f"sensor {s.id}: x = {s.x:g} m outside [0, {L:g}] m")
            col = self._static_col.get(s.id)
            site = kinds.Site(self, rate, sensor_seed(self.seed, s.id),
                              static=None if col is None else (self._static, col),
                              vehicle=veh[vehicle] if k.mount == kinds.VEHICLE and
                              vehicle is not None else None)
            sampling = k.sample(site, s)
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
        return _Rows(np.array([self.time]), s.q[None], s.qd[None], s.qdd[None], vs)

    def current_history(self):
        """The state now as a one-row solver :class:`~vbi_ros.physics.solver.History`
        (before the first :meth:`advance`: the initial state at t = 0)."""
        from vbi_ros.physics.solver import History, VehicleHistory
        s = self.solver
        vs = [VehicleHistory(y=st.y[None], yd=st.yd[None], ydd=st.ydd[None],
                             x=np.array([st.x]), contact_x=st.contact_x[None],
                             contact_force=st.contact_force[None], liftoff=st.liftoff[None],
                             on_bridge=np.array([st.on_bridge]), active=np.array([st.active]))
              for st in s.vehicle_states]
        return History(np.array([self.time]), s.q[None].copy(), s.qd[None].copy(),
                       s.qdd[None].copy(), vs)

    def bridge_response(self, history, x) -> dict[str, np.ndarray]:
        """Deck ``deflection`` (m), ``acceleration`` (m/s^2) and ``curvature`` w'' (1/m) at
        positions ``x`` (m) for the rows of a solver History, (k, len(x)) each: what the
        bridge sensors measure (clean), so with ``solver.static_correction`` deflection and
        curvature include the correction; acceleration is modal."""
        x = np.atleast_1d(np.asarray(x, float))
        q, qdd = np.asarray(history.q), np.asarray(history.qdd)
        out = {"deflection": q @ self.modes.shape(x, 0),
               "acceleration": qdd @ self.modes.shape(x, 0),
               "curvature": q @ self.modes.shape(x, 2)}
        if self.scenario.solver.static_correction and len(x) and len(q):
            pts = [[float(v), "deflection"] for v in x] + [[float(v), "curvature"] for v in x]
            tab = _static_table(self.scenario, self.beam, self.modes, pts, strain=False)
            rows = _Rows(history.t, q, history.qd, qdd, history.vehicles)
            corr = rows.correction(tab)
            out["deflection"] = out["deflection"] + corr[:, :len(x)]
            out["curvature"] = out["curvature"] + corr[:, len(x):]
        return out

    # -- stepping --------------------------------------------------------------------
    def advance(self, n_steps: int) -> Batch:
        """Advance up to ``n_steps`` solver steps (never past the scenario's end); return the
        samples of steps ``(step_count, step_count + n]`` (plus step 0 on the first call).
        The solver's own rows of those steps stay in :attr:`solver_history`."""
        n = int(min(max(int(n_steps), 0), self.steps_left))
        batch = Batch(step0=self.step_count, step1=self.step_count + n)
        parts = []
        if self._pending0:
            parts.append((0, self._current_rows()))
            self._pending0 = False
        self.solver_history = None
        if n:
            h = self.solver_history = self.solver.advance(n)
            parts.append((self.step_count + 1, _Rows(h.t, h.q, h.qd, h.qdd, h.vehicles)))
            for iv, vh in enumerate(h.vehicles):
                if vh.liftoff.any():
                    names = [w.name for w in self.runs[iv].model.wheels]
                    for j in np.flatnonzero(vh.liftoff.any(axis=0)):
                        self._liftoff.add(f"{self.vehicle_ids[iv]}/{names[j]}")
        if not parts:  # nothing to do: empty samples
            for info in self.sensors:
                batch.sensors[info.id] = SensorSamples(np.empty(0), np.empty((0, info.dims)),
                                                       np.empty((0, info.dims)))
            return batch
        first_step = parts[0][0]
        out: dict[str, tuple[list, list, list]] = {info.id: ([], [], []) for info in self.sensors}
        for start, rows in parts:
            # every chain of every sensor at once (one filter call per anti-alias design);
            # a vehicle's sensors only while it is active (no stream before it starts or
            # after it retires: a force dropping to 0 would ring through the filter)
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
        for info in self.sensors:
            ts, meas, clean = out[info.id]
            batch.sensors[info.id] = SensorSamples(np.concatenate(ts), np.vstack(meas),
                                                   np.vstack(clean))
        last = self.step_count + n
        k0 = -(-first_step // self._clock_dec)
        batch.clock_t = np.arange(k0 * self._clock_dec, last + 1, self._clock_dec) * self.dt
        self.step_count = last
        return batch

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
        return {"vehicles_on_bridge": sum(1 for s in states if s.on_bridge),
                "liftoff_wheels": lift,
                "clipped_samples": {k: v for k, v in clipped.items() if v}}

    def structure_temperature(self, t) -> np.ndarray:
        """Temperature of the structure (deg C) at sim times ``t`` (s), the shape of ``t``:
        what temperature sensors measure. For now the reference temperature
        :data:`vbi_ros.physics.environment.T_REF` at every time (the scenario has no
        environment model yet; issue 15 makes it the environment's T(t))."""
        # physics.environment imports scipy.signal: only when a run has a temperature sensor
        from vbi_ros.physics.environment import T_REF
        t = np.asarray(t, float)
        return np.full(t.shape, T_REF)

    # -- ground truth ----------------------------------------------------------------
    def intact_omega(self) -> np.ndarray:
        """Natural frequencies (rad/s) of the bridge without its cracks: the damaged ones when
        there are no cracks, else computed once per bridge definition in a process."""
        if self._intact_omega is None:
            self._intact_omega = (np.array(self.modes.omega, float) if not self.beam.cracks
                                  else _intact_omega(self.scenario))
        return self._intact_omega

    def ground_truth(self) -> dict:
        """Labels for damage-detection pipelines (JSON-ready)."""
        scn = self.scenario
        cracks = []
        for c in self.beam.cracks:
            assert c.flexibility is not None   # the beam resolves each crack's flexibility
            h = self.beam.height(c.x)
            cracks.append({"x": float(c.x),
                           "depth": None if c.depth is None else float(c.depth),
                           "flexibility": float(c.flexibility),
                           "section_height": None if h is None else float(np.ravel(h)[0])})
        om_d, om_i = self.modes.omega, self.intact_omega()
        return {
            "scenario_name": self.name,
            "damaged": bool(cracks),
            "cracks": cracks,
            "crack_variant": scn.crack_variant,
            "frequencies_damaged_hz": [float(v) for v in om_d / (2 * np.pi)],
            "frequencies_intact_hz": [float(v) for v in om_i / (2 * np.pi)],
            "omega_damaged_rad_s": [float(v) for v in om_d],
            "omega_intact_rad_s": [float(v) for v in om_i],
            "bridge_length": float(self.beam.length),
            "supports": [float(s) for s in self.beam.supports],
            "vehicles": [v.model_dump(mode="json") for v in scn.vehicles],
            # when each vehicle exists (its sensor streams run exactly then), s
            "vehicle_activity": {
                vid: {"from_s": max(0.0, float(r.start_time)),
                      "until_s": float(r.end_time(self.beam.length))}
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
            "duration": self.duration,
            # the solver kernel: "numba" and "numpy" agree to round-off, not bit for bit
            "solver_backend": self.solver.backend,
            "warnings": list(self.warnings),
            "derived": scn.derived(),
            "scenario": scn.resolved_dict(),
        }


__all__ = ["Simulation", "SensorSamples", "SensorInfo", "Batch", "ODOM_CHANNELS"]
