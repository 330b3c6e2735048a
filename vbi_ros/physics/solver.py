"""Coupled vehicle-bridge time integration (modal bridge + physical vehicle DOFs, Newmark-beta).

Unknowns ``z = [q (n_modes), y (all vehicle DOFs)]``.  With wheel j at ``x_j(t)`` moving at the
signed speed ``v_j = direction*speed``, surface elevation ``u_j = phi_j.q + r_j`` (deck
deflection + road roughness; phi_j = modes at x_j, zero off the deck) and the contact force
(compression +, see :mod:`vbi_ros.physics.vehicles`)

    F_j = f_j + m_j (g + phi_j.q'' + 2 v phi'_j.q' + v^2 phi''_j.q + v^2 r''_j)
              + k_j (u_j - L_j.y) + c_j (phi_j.q' + v phi'_j.q + v r'_j - L_j.y')

the equations are

    q'' + 2 zeta omega q' + omega^2 q = -sum_j phi_j F_j              (deck gets -F_j)
    M y'' + C y' + K y = gravity + sum_j L_j [k_j (u_j - L_j.y) + c_j (u_j' - L_j.y')]

linear in (z, z', z'') with time-varying matrices; Newmark-beta (default gamma = 1/2,
beta = 1/4, average acceleration) solves for z''_{n+1} with the matrices at t_{n+1}.
The model is linear: a tyre force < 0 (lift-off) is flagged in the state, not treated.
Derivation and checks: docs/vehicles.md.
"""
from __future__ import annotations

import bisect
import heapq
from collections.abc import Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from vbi_ros.errors import InputError

from . import _kernel, crossing
from ._lapack import dgesv as _dgesv  # scipy's, without importing scipy.linalg
from ._piecewise import BeamModes, Pieces
from .modal_basis import ModalBasis
from .roughness import RoadProfile
from .vehicles import G, VehicleModel

#: backends of :class:`CoupledSolver`: "numpy" (reference), "numba" (compiled kernel,
#: needs the optional ``fast`` extra), "auto" (numba when importable, else numpy)
BACKENDS = ("auto", "numpy", "numba")


@dataclass
class VehicleRun:
    """A vehicle crossing: ``model`` at constant ``speed`` (m/s, > 0) in ``direction`` (+1: from
    x = 0 to L, -1: from L to 0); its front-most wheel reaches the deck entry end at
    ``entry_time`` (s, >= 0).  It starts ``approach`` m (front wheel) before the deck, at rest in
    static equilibrium on the rigid road (or where it is at t = 0 if that is later), and stops
    (becomes inactive, DOFs frozen, contact forces 0) once its rear-most wheel is ``runout`` m
    (default = approach) past the exit end.
    """

    model: VehicleModel
    speed: float
    entry_time: float = 0.0
    direction: int = 1
    approach: float = 10.0
    runout: float | None = None

    def __post_init__(self):
        if not isinstance(self.model, VehicleModel):
            raise InputError(f"VehicleRun.model must be a VehicleModel, got {type(self.model).__name__}")
        if not (np.isfinite(self.speed) and self.speed > 0):
            raise InputError(f"VehicleRun.speed must be finite and > 0 (m/s), got {self.speed}")
        if not (np.isfinite(self.entry_time) and self.entry_time >= 0):
            raise InputError(f"VehicleRun.entry_time must be finite and >= 0 (s), got {self.entry_time}")
        if self.direction not in (1, -1):
            raise InputError(f"VehicleRun.direction must be +1 or -1, got {self.direction}")
        if not (np.isfinite(self.approach) and self.approach >= 0):
            raise InputError(f"VehicleRun.approach must be finite and >= 0 (m), got {self.approach}")
        if self.runout is None:
            self.runout = self.approach
        if not (np.isfinite(self.runout) and self.runout >= 0):
            raise InputError(f"VehicleRun.runout must be finite and >= 0 (m), got {self.runout}")

    # --- kinematics (bridge length needed to place the entry/exit ends) ---
    def x_ref(self, t, length: float):
        """Reference-point position (m) at time(s) ``t`` (s) on a deck of ``length`` m."""
        return crossing.x_ref(t, length, self.speed, self.entry_time, self.direction,
                              self.model.wheel_dx.max())

    def start_x(self, length: float) -> float:
        """Reference-point position (m) where the approach starts."""
        return float(self.x_ref(self.start_time, length))

    @property
    def start_time(self) -> float:
        """Time (s) the vehicle starts (may be < 0: then it starts at t = 0, part-way)."""
        return crossing.start_time(self.entry_time, self.approach, self.speed)

    def exit_time(self, length: float) -> float:
        """Time (s) its rear-most wheel leaves the deck."""
        dx = self.model.wheel_dx
        return crossing.exit_time(self.entry_time, length, self.speed, dx.max(), dx.min())

    def end_time(self, length: float) -> float:
        """Time (s) after which it is inactive."""
        runout = self.approach if self.runout is None else self.runout
        return self.exit_time(length) + runout / self.speed


@dataclass
class VehicleState:
    """One vehicle now: DOFs ``y`` (m, rad), rates, accelerations; ``x`` reference point (m);
    per wheel ``contact_x`` (m), ``contact_force`` (N, compression +; 0 when inactive),
    ``liftoff`` (bool, F < 0 while active); ``on_bridge`` (any wheel on the deck), ``active``."""

    y: np.ndarray
    yd: np.ndarray
    ydd: np.ndarray
    x: float
    contact_x: np.ndarray
    contact_force: np.ndarray
    liftoff: np.ndarray
    on_bridge: bool
    active: bool


@dataclass
class VehicleHistory:
    """Per-step arrays of one vehicle: y/yd/ydd (n, ndof), x (n,), contact_x/contact_force/
    liftoff (n, n_wheels), on_bridge/active (n,)."""

    y: np.ndarray
    yd: np.ndarray
    ydd: np.ndarray
    x: np.ndarray
    contact_x: np.ndarray
    contact_force: np.ndarray
    liftoff: np.ndarray
    on_bridge: np.ndarray
    active: np.ndarray


@dataclass
class ContactRows:
    """The wheels of one live layout over consecutive rows ``row0 .. row0 + k - 1`` of a
    :class:`History`: ``run_ids`` (nv,) the live runs (ascending), ``wslice`` (nv + 1,) their
    wheel columns, ``contact_x`` / ``contact_force`` (k, nw) m / N and ``active`` (k, nv):
    the columns of :attr:`History.vehicles` in the same order, without the per-run split."""

    row0: int
    run_ids: np.ndarray
    wslice: np.ndarray
    contact_x: np.ndarray
    contact_force: np.ndarray
    active: np.ndarray


class _LazyVehicles(Sequence):
    """``History.vehicles`` of a stream solver, built on first use (most consumers of a
    long stream need only :attr:`History.contacts`)."""

    def __init__(self, build):
        self._build, self._items = build, None

    def _list(self) -> list:
        if self._items is None:
            self._items, self._build = self._build(), None
        return self._items

    def __getitem__(self, i):
        return self._list()[i]

    def __len__(self) -> int:
        return len(self._list())

    def __iter__(self):
        return iter(self._list())

    def __eq__(self, other) -> bool:
        return list(self._list()) == list(other) if isinstance(other, Sequence) else NotImplemented

    def __repr__(self) -> str:
        return repr(self._list())


@dataclass
class History:
    """States after each of n steps: ``t`` (n,) s; bridge modal ``q``, ``qd``, ``qdd``
    (n, n_modes); ``vehicles`` (list of :class:`VehicleHistory`, in run order) and
    ``run_ids`` their run ids (every run, or the live ones of a ``stream`` solver)."""

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    vehicles: Sequence[VehicleHistory]
    run_ids: np.ndarray | None = None
    #: the wheels' rows by live layout of the call, for consumers that need only the loads
    #: on the deck (a ``stream`` solver; None otherwise): one :class:`ContactRows` per layout
    contacts: list[ContactRows] | None = None

    def response(self, modes: ModalBasis, x, deriv: int = 0, of: str = "q") -> np.ndarray:
        """Bridge response (n_steps, len(x)) at positions ``x`` (m): ``deriv`` 0/1/2 of the mode
        shapes times ``of`` = "q" (deflection m / slope / curvature 1/m), "qd" (velocity) or
        "qdd" (acceleration m/s^2, gravity excluded)."""
        return modal_response(modes, x, getattr(self, _coord(of)), deriv)


def _same_basis(a: ModalBasis, b: ModalBasis) -> bool:
    """The same modes bit for bit: the same object, or BeamModes with equal omega and
    piecewise data."""
    if a is b:
        return True
    if not (isinstance(a, BeamModes) and isinstance(b, BeamModes)):
        return False
    pa, pb = a.pieces, b.pieces
    return (np.asarray(a.omega).tobytes() == np.asarray(b.omega).tobytes()
            and all(np.asarray(u).shape == np.asarray(v).shape
                    and np.asarray(u).tobytes() == np.asarray(v).tobytes() for u, v in zip(pa, pb)))


def _coord(of: str) -> str:
    if of not in ("q", "qd", "qdd"):
        raise InputError(f"of must be 'q', 'qd' or 'qdd', got {of!r}")
    return of


def modal_response(modes: ModalBasis, x, coords: np.ndarray, deriv: int = 0) -> np.ndarray:
    """``coords @ modes.shape(x, deriv)``: (..., len(x)) from modal coordinates (..., n_modes)."""
    return np.asarray(coords) @ modes.shape(np.atleast_1d(np.asarray(x, float)), deriv)


class KernelTables(NamedTuple):
    """Everything constant the compiled kernel needs (:func:`kernel_tables`): ``newmark``,
    ``modal``, ``vehicles`` (the :mod:`~vbi_ros.physics._kernel` tables), ``nder`` the mode
    derivatives the wheels need (1 values, 2 + slopes, 3 + curvatures), ``point_wheel`` a
    wheel of each contact point, ``pieces`` the modes' piecewise data for the compiled
    evaluator (None: evaluate with ``modes.shape``)."""

    newmark: _kernel.Newmark
    modal: _kernel.ModalTable
    vehicles: _kernel.VehicleTable
    nder: int
    point_wheel: np.ndarray
    pieces: Pieces | None


def kernel_tables(runs: Sequence[VehicleRun], modes: ModalBasis, Lg: np.ndarray,
                  wslice: np.ndarray, wveh: np.ndarray, wdx: np.ndarray, wv: np.ndarray,
                  wk: np.ndarray, wc: np.ndarray, wm: np.ndarray, wf0: np.ndarray,
                  c_b: np.ndarray, k_b: np.ndarray, dt: float, beta: float,
                  gamma: float) -> KernelTables:
    """The compiled kernel's constant tables for vehicle ``runs`` on ``modes``, from the wheel
    tables of :class:`CoupledSolver` (global hub matrix ``Lg`` (N, nw), wheel offsets per
    vehicle, per wheel vehicle, offset m, signed speed m/s, tyre k N/m, c N s/m, rigid mass kg,
    static force N), the modal damping ``c_b`` and stiffness ``k_b`` and the Newmark
    parameters. Uses the inverse of each vehicle's effective block ``A = M + gamma dt C + beta
    dt^2 (K + sum_j k_j L_j L_j^T) + gamma dt sum_j c_j L_j L_j^T`` (the vehicle is active
    whenever its block is used): per-wheel hub rows L_j in their vehicle's own DOFs, ``A^-1
    g``, ``A^-1 C``, ``A^-1 K`` (flat blocks), ``A^-1 L_j``, ``L_j . A^-1 g``, ``L_j^T A^-1
    C``, ``L_j^T A^-1 K`` and ``H = L_j^T A^-1 L_k`` for wheels of one vehicle.

    Raises:
        ValueError: a vehicle's effective block is singular.
    """
    cc, ck = gamma * dt, beta * dt**2
    nw, nveh = len(wveh), len(runs)
    off = np.cumsum([0] + [r.model.ndof for r in runs]).astype(np.int64)
    md = max(1, max((r.model.ndof for r in runs), default=0))
    Lw = np.zeros((nw, md))
    AiL, LC, LK = (np.zeros((nw, md)) for _ in range(3))
    lg = np.zeros(nw)
    ag_all = np.zeros(int(off[-1]))
    H = np.zeros((nw, nw))
    blocks_C, blocks_K, blk = [], [], [0]
    for iv, r in enumerate(runs):
        m = r.model
        o0, o1 = off[iv], off[iv + 1]
        ws = slice(int(wslice[iv]), int(wslice[iv + 1]))
        Av = m.M + cc * m.C + ck * m.K
        for j in range(ws.start, ws.stop):
            Lj = Lg[o0:o1, j]
            Lw[j, :len(Lj)] = Lj
            Av = Av + (cc * wc[j] + ck * wk[j]) * np.outer(Lj, Lj)
        if m.ndof:
            try:
                Ainv = np.linalg.inv(Av)
            except np.linalg.LinAlgError:
                raise InputError(f"vehicle {iv}: effective matrix is singular (check the "
                                 "vehicle parameters)") from None
            AiC, AiK = Ainv @ m.C, Ainv @ m.K
            ag = Ainv @ m.gravity
            Lv = Lw[ws, :m.ndof]                  # (wheels, ndof)
            ag_all[o0:o1] = ag
            AiL[ws, :m.ndof] = Lv @ Ainv.T
            LC[ws, :m.ndof] = Lv @ AiC
            LK[ws, :m.ndof] = Lv @ AiK
            lg[ws] = Lv @ ag
            H[ws, ws] = Lv @ Ainv @ Lv.T
        else:
            AiC = AiK = np.zeros((0, 0))
        blocks_C.append(np.asarray(AiC, float).ravel())
        blocks_K.append(np.asarray(AiK, float).ravel())
        blk.append(blk[-1] + m.ndof**2)

    def cat(b: list[np.ndarray]) -> np.ndarray:
        return np.ascontiguousarray(np.concatenate(b)) if b else np.zeros(0)

    kwveh = np.asarray(wveh).astype(np.int64)
    # contact points: wheels of one vehicle at one offset share the deck's mode values
    keys = [(int(wveh[j]), float(wdx[j])) for j in range(nw)]
    first: dict[tuple[int, float], int] = {}
    for j, key in enumerate(keys):
        first.setdefault(key, j)
    pw = np.array(list(first.values()), dtype=np.int64)   # a wheel of each point
    wpt = np.array([list(first).index(key) for key in keys], dtype=np.int64)
    veh = _kernel.VehicleTable(
        wveh=kwveh, wpt=wpt, pveh=kwveh[pw] if nw else np.zeros(0, np.int64), wv=wv, wk=wk,
        wc=wc, wm=wm, wf0=wf0, Lw=Lw, off=off, wsl=np.asarray(wslice).astype(np.int64),
        blk=np.array(blk[:-1] if nveh else [0], dtype=np.int64), ag=ag_all, AiC=cat(blocks_C),
        AiK=cat(blocks_K), AiL=AiL, lg=lg, LC=LC, LK=LK, H=H)
    # mode derivatives the wheels need: slopes enter through tyre dampers and rigid wheel
    # masses (convective terms), curvatures only through rigid masses
    nder = 3 if np.any(wm > 0) else 2 if np.any(wc > 0) else 1
    pieces = modes.pieces if isinstance(modes, BeamModes) else None
    if pieces is not None and pieces.value.shape[1] < 3:
        pieces = None
    return KernelTables(
        newmark=_kernel.Newmark(dt, dt * dt * (0.5 - beta), dt * (1.0 - gamma), cc, ck),
        modal=_kernel.ModalTable(c_b, k_b, 1.0 / (1.0 + cc * c_b + ck * k_b)),
        vehicles=veh, nder=nder, point_wheel=pw, pieces=pieces)


class CoupledSolver:
    """Steps the coupled bridge + vehicles system with Newmark-beta.

    modes : ModalBasis (mass-normalised, ``omega`` rad/s, ``shape(x, deriv)``)
    vehicles : list of :class:`VehicleRun` (more can be added later: :meth:`add_runs`)
    road : None (smooth) or an object with ``elevation/slope/curvature(x, track)`` (m, -, 1/m),
        defined where vehicles are active: the approach, the deck and the run-out
    damping : modal damping ratio, scalar or (n_modes,), each in [0, 1)
    dt : time step (s); beta, gamma : Newmark parameters (0 <= beta <= 1/2, 1/2 <= gamma <= 1)
    q0, qd0 : initial modal coordinates / rates (default 0)
    kinks : positions (m) where the mode shapes have a slope jump (the cracks): a rigidly
        riding mass (moving mass, rigid unsprung mass) crossing one gets the impulse of the
        path's kink (:meth:`_kink_impulses`, docs/vehicles.md); () ignores them
    backend : "auto" (default: the compiled kernel of :mod:`vbi_ros.physics._kernel` when
        numba is installed, else numpy), "numpy" (the reference: dense LU of the whole
        effective matrix per step) or "numba"; both give the same results to round-off
        (tests/physics/test_solver_kernel.py)
    stream : False (default): histories and :attr:`vehicle_states` list every run ever given
        (in run order, as for a fixed list); True: the runs given here (a fixed list beside
        the stream: always listed, first, as without ``stream``) and of those added later
        only the ones *live* during the call (``History.run_ids``, :attr:`live_ids`), so
        memory does not grow with the runs
    modal_force : None or a callable ``f(k0, k1) -> (k1 - k0, n_modes)`` array: an external
        modal force ``F_i(t_k)`` at step indices ``k0 .. k1-1`` (``t_k = k dt``) on the right
        side of the modal equations (e.g. ``AmbientLoad.modal_forces``); queried once per
        chunk of steps, in time order

    Cost follows the deck: only *live* runs are in the solver's tables and state; a run
    joins when its start comes within the next chunk of steps being prepared (16..4096
    steps) and leaves, once inactive, at the next chunk where runs join (or where the retired
    runs are at least 4 and as many as the others). Which runs are live changes no
    arithmetic on the others: a fixed list gives the same bits as with every run in the
    tables.
    """

    _kt: KernelTables   # the kernel's tables of the live chunk (_build_tables)

    def __init__(self, modes: ModalBasis, vehicles: Sequence[VehicleRun] = (), road=None,
                 damping: float | Sequence[float] | np.ndarray = 0.0, dt: float = 1e-3, beta: float = 0.25,
                 gamma: float = 0.5, q0=None, qd0=None, backend: str = "auto", kinks=(), *,
                 stream: bool = False, modal_force=None):
        if not isinstance(modes, ModalBasis):
            raise InputError(f"modes must be a ModalBasis, got {type(modes).__name__}")
        if backend not in BACKENDS:
            raise InputError(f"backend must be one of {BACKENDS}, got {backend!r}")
        if backend == "numba" and not _kernel.AVAILABLE:
            raise InputError("backend 'numba' needs numba (a dependency of vbi_ros: pip install numba); "
                             "use 'numpy' or 'auto'")
        self.backend = "numba" if backend == "numba" or (backend == "auto" and _kernel.AVAILABLE) \
            else "numpy"
        self._use_kernel = self.backend == "numba"
        if not (np.isfinite(dt) and dt > 0):
            raise InputError(f"dt must be finite and > 0 (s), got {dt}")
        if not (0.0 <= beta <= 0.5 and 0.5 <= gamma <= 1.0):
            raise InputError(f"Newmark parameters need 0 <= beta <= 0.5 and 0.5 <= gamma <= 1, "
                             f"got beta={beta}, gamma={gamma}")
        for nm in ("elevation", "slope", "curvature"):
            if road is not None and not callable(getattr(road, nm, None)):
                raise InputError(f"road must be None or have elevation/slope/curvature(x, track); missing {nm}")
        if modal_force is not None and not callable(modal_force):
            raise InputError(f"modal_force must be None or a callable f(k0, k1), got {modal_force!r}")
        self.stream = bool(stream)
        self.modes, self.road = modes, road
        self.dt, self.beta, self.gamma = float(dt), float(beta), float(gamma)
        self.length = float(modes.length)
        om = np.asarray(modes.omega, float)
        n = len(om)
        zeta = np.broadcast_to(np.asarray(damping, float), om.shape).copy() \
            if np.ndim(damping) == 0 or np.shape(damping) == om.shape else None
        if zeta is None:
            raise InputError(f"damping must be a scalar or have {n} entries (one per mode), got shape {np.shape(damping)}")
        if not np.all((zeta >= 0) & (zeta < 1)):
            raise InputError("damping ratios must be in [0, 1)")
        self.omega, self.zeta, self.n_modes = om, zeta, n
        self.omega_ref = om
        self.stiffness_ratio = 1.0
        self._c_b, self._k_b = 2 * zeta * om, om**2
        self._modal_force = modal_force
        self._diag_q = np.arange(n)
        self._empty = np.zeros(0)

        # ---- runs: all of them (ids = indices), the pending ones and the live ones ----
        self.runs: list[VehicleRun] = []
        self._ts: list[float] = []          # max(start_time, 0) per run, s
        self._te: list[float] = []          # end_time per run, s
        self._pending: list[tuple[float, int]] = []   # heap of (start, id) not yet live
        self._frozen: dict[int, tuple[int, np.ndarray, np.ndarray, np.ndarray]] = {}
        self._live = np.zeros(0, dtype=int)
        self._step_index = 0
        self._b0, self._chunk, self._refill = 0, 0, True
        self.q = np.zeros(n) if q0 is None else np.array(q0, float).reshape(n)
        self.qd = np.zeros(n) if qd0 is None else np.array(qd0, float).reshape(n)
        self.qdd = np.zeros(n)
        self.y, self.yd, self.ydd = np.zeros(0), np.zeros(0), np.zeros(0)
        self.contact_force = np.zeros(0)
        self._active = np.zeros(0, bool)
        self._layout()
        self._kink_setup(kinks)
        self._started = False
        self.add_runs(vehicles)
        self._n_fixed = len(self.runs)   # listed always, even with stream (ids 0..n-1)
        self._started = True

        # ---- state ----
        self._fill(0)
        self._activate(0, force=True)
        self._initial_acceleration()

    # ------------------------------------------------------------------ runs
    def add_runs(self, runs: Sequence[VehicleRun]) -> list[int]:
        """Add vehicle runs; returns their ids (indices into :attr:`runs`, never reused).

        A run joins the solver's tables when its start comes within the next chunk of steps,
        so runs may be added long before they start, in any order.

        Raises:
            ValueError: not a :class:`VehicleRun`, or (after construction) a run that starts
                before the current time (add runs ahead of their start).
        """
        runs = list(runs)
        for r in runs:
            if not isinstance(r, VehicleRun):
                raise InputError(f"vehicles must be VehicleRun objects, got {type(r).__name__}")
        tol = 1e-9 * self.dt
        t_now = self._step_index * self.dt
        if self._started:
            for r in runs:
                if max(r.start_time, 0.0) < t_now - tol:
                    raise InputError(f"add_runs: a run starting at {max(r.start_time, 0.0):.6g} s "
                                     f"is in the past (the solver is at {t_now:.6g} s); add runs "
                                     "before they start")
        ids = []
        t_chunk_end = (self._b0 + self._chunk) * self.dt
        for r in runs:
            i = len(self.runs)
            self.runs.append(r)
            ts = max(r.start_time, 0.0)
            self._ts.append(ts)
            self._te.append(r.end_time(self.length))
            heapq.heappush(self._pending, (ts, i))
            for ev in self._run_kink_events(i, self._step_index):
                bisect.insort(self._ev, ev, lo=self._iev)
            if self._started and ts - tol <= t_chunk_end:
                self._refill = True       # starts within the chunk already prepared
            ids.append(i)
        return ids

    @property
    def live_ids(self) -> np.ndarray:
        """Ids of the runs now in the solver's tables (ascending)."""
        return self._live.copy()

    def _update_live(self, s0: int) -> None:
        """The live set for the chunk from step ``s0``: drop the runs that are inactive and
        past their end, add the pending ones that start within the longest chunk; on a change
        rebuild the tables and carry the state of the runs that stay."""
        dt, tol = self.dt, 1e-9 * self.dt
        t0 = s0 * dt
        horizon = (s0 + self._max_chunk()) * dt
        old = [int(i) for i in self._live]
        keep = [i for p, i in enumerate(old) if self._active[p] or self._te[i] + tol >= t0]
        new = []
        while self._pending and self._pending[0][0] - tol <= horizon:
            new.append(heapq.heappop(self._pending)[1])
        # retired runs leave with the next change of layout, or once they are as many as
        # the others (and >= 4): a retired run costs next to nothing, a new layout splits
        # the history of the call
        n_ret = len(old) - len(keep)
        if not new and (n_ret == 0 or n_ret < max(4, len(keep))):
            return
        pos = {i: p for p, i in enumerate(old)}
        off, wsl = self._off, self._wslice
        y, yd, ydd, F, act = self.y, self.yd, self.ydd, self.contact_force, self._active
        for i in set(old) - set(keep):
            if not self.stream or i < self._n_fixed:
                p = pos[i]
                sl = slice(off[p], off[p + 1])
                self._frozen[i] = (s0, y[sl].copy(), yd[sl].copy(), ydd[sl].copy())
        self._live = np.array(sorted(keep + new), dtype=int)
        self._layout()
        self.y, self.yd, self.ydd = (np.zeros(self.n_vdof) for _ in range(3))
        self.contact_force = np.zeros(self.n_wheels)
        self._active = np.zeros(len(self._live), bool)
        for p, i in enumerate(self._live):
            q = pos.get(int(i))
            if q is None:
                continue
            so, sn = slice(off[q], off[q + 1]), slice(self._off[p], self._off[p + 1])
            self.y[sn], self.yd[sn], self.ydd[sn] = y[so], yd[so], ydd[so]
            self.contact_force[self._wslice[p]:self._wslice[p + 1]] = F[wsl[q]:wsl[q + 1]]
            self._active[p] = act[q]

    def _max_chunk(self) -> int:
        return 4096 if self._use_kernel else 512

    @property
    def max_chunk_steps(self) -> int:
        """The most steps one chunk of precomputed tables covers: a run added while its
        start is more than this many steps ahead of the current step joins the tables at a
        chunk fill of its own (no early refill), so which runs are live at each fill does
        not depend on when :meth:`add_runs` was called."""
        return self._max_chunk()

    def _layout(self) -> None:
        """Vehicle DOF layout, wheel tables and (numba) kernel tables of the live runs."""
        vehicles = [self.runs[int(i)] for i in self._live]
        n = self.n_modes
        self._live_pos = {int(i): p for p, i in enumerate(self._live)}
        self._off = np.cumsum([0] + [r.model.ndof for r in vehicles]).astype(int)
        N = int(self._off[-1])
        self.n_vdof = N
        wl = [(iv, w) for iv, r in enumerate(vehicles) for w in r.model.wheels]
        nw = len(wl)
        self._wveh = np.array([iv for iv, _ in wl], dtype=int)
        self._wslice = np.cumsum([0] + [len(r.model.wheels) for r in vehicles]).astype(int)
        self._wdx = np.array([w.dx for _, w in wl])
        self._wdir = np.array([vehicles[iv].direction for iv, _ in wl], float)
        self._wv = np.array([vehicles[iv].direction * vehicles[iv].speed for iv, _ in wl])
        self._wtrack = [w.track for _, w in wl]
        self._wk = np.array([w.k_tyre if w.has_spring else 0.0 for _, w in wl])
        self._wc = np.array([w.c_tyre for _, w in wl])
        self._wm = np.array([w.mass_rigid for _, w in wl])
        self._wf0 = np.array([w.static_force for _, w in wl])
        self._wf = np.array([w.force for _, w in wl])
        Lg = np.zeros((N, nw))
        for j, (iv, w) in enumerate(wl):
            Lg[self._off[iv]:self._off[iv + 1], j] = w.L
        self._Lg = Lg
        self.n_wheels = nw
        Mv, Cv, Kv = (np.zeros((N, N)) for _ in range(3))
        gv = np.zeros(N)
        for iv, r in enumerate(vehicles):
            s = slice(self._off[iv], self._off[iv + 1])
            Mv[s, s], Cv[s, s], Kv[s, s], gv[s] = r.model.M, r.model.C, r.model.K, r.model.gravity
        self._Mv, self._Cv, self._Kv, self._gv = Mv, Cv, Kv, gv
        self._dof_veh = np.repeat(np.arange(len(vehicles)), np.diff(self._off))
        self._pure_force = not (np.any(self._wm > 0) or np.any(self._wk > 0) or N > 0)
        self._t_start = np.array([self._ts[int(i)] for i in self._live], float)
        self._t_end = np.array([self._te[int(i)] for i in self._live], float)
        self._Ayy_cache: dict = {}
        self._wv2 = self._wv**2
        self._A = np.empty((n + N, n + N), order="F")
        self._rhs = np.empty(n + N)
        self._chunk = int(max(16, min(512, 4_000_000 // max(1, 4 * n * max(nw, 1)))))
        if self._use_kernel:
            self._kernel_tables()
        self._refill = True

    # ------------------------------------------------------------------ bridge inputs
    def set_modal_force(self, modal_force) -> None:
        """Replace the external modal force source (see the class doc; None: none) from the
        next step on."""
        if modal_force is not None and not callable(modal_force):
            raise InputError(f"modal_force must be None or a callable f(k0, k1), got {modal_force!r}")
        self._modal_force = modal_force
        self._refill = True

    def set_stiffness_ratio(self, r: float) -> None:
        """Scale the modal stiffness from the next step on: ``omega^2 = r omega_ref^2`` (the
        basis's own omega), so every frequency becomes ``sqrt(r)`` times the reference (a
        change of Young's modulus: shapes, mass and the modal damping coefficients ``2 zeta
        omega_ref`` stay). The accelerations are recomputed from the equations at the
        current state. ``r = 1`` is the basis as given (the same bits).

        Raises:
            ValueError: r not finite and > 0.
        """
        r = float(r)
        if not (np.isfinite(r) and r > 0):
            raise InputError(f"stiffness ratio must be finite and > 0, got {r!r}")
        if r == self.stiffness_ratio:
            return
        self.stiffness_ratio = r
        self._set_modal()
        self._initial_acceleration()

    def _set_modal(self) -> None:
        """Modal damping/stiffness diagonals from ``omega_ref``, ``zeta`` and the ratio."""
        om, r = self.omega_ref, self.stiffness_ratio
        self._c_b = 2 * self.zeta * om
        self._k_b = om**2 if r == 1.0 else r * om**2
        self.omega = om if r == 1.0 else np.sqrt(self._k_b)
        if self._use_kernel:
            cc, ck = self.gamma * self.dt, self.beta * self.dt**2
            self._kt = self._kt._replace(modal=_kernel.ModalTable(
                self._c_b, self._k_b, 1.0 / (1.0 + cc * self._c_b + ck * self._k_b)))

    def change_basis(self, modes: ModalBasis, q, qd, kinks=None, modal_force=False) -> None:
        """Switch to the modal basis ``modes`` at the current step boundary (the state after
        the last step) with the carried coordinates ``q``, ``qd`` (e.g. from
        :meth:`vbi_ros.physics.damage.DamageTimeline.transfer`); the accelerations (deck
        and vehicles) and contact forces are recomputed from the equations now. The
        stiffness ratio stays applied; ``kinks`` (None: keep) are the new slope-jump
        positions; ``modal_force`` (False: keep) a new external force source for the new
        basis. A no-op -- ``q``, ``qd`` bitwise the current ones, the same basis (the same
        object, or equal omega and piecewise data bit for bit) and the same kinks and force --
        changes nothing: the response stays bit for bit as without the call.

        Raises:
            ValueError: not a ModalBasis, another number of modes or length, bad q/qd shape.
        """
        if not isinstance(modes, ModalBasis):
            raise InputError(f"modes must be a ModalBasis, got {type(modes).__name__}")
        n = self.n_modes
        om = np.asarray(modes.omega, float)
        if om.shape != (n,) or float(modes.length) != self.length:
            raise InputError(f"change_basis: the new basis must have {n} modes on {self.length:g} m, "
                             f"got {om.size} on {float(modes.length):g} m")
        q = np.array(q, float)
        qd = np.array(qd, float)
        if q.shape != (n,) or qd.shape != (n,):
            raise InputError(f"change_basis: q and qd must have shape ({n},), got {q.shape}, {qd.shape}")
        kinks_new = self._kink_x if kinks is None else self._kink_positions(kinks)
        force_same = modal_force is False or modal_force is self._modal_force
        if (_same_basis(modes, self.modes) and np.array_equal(kinks_new, self._kink_x)
                and force_same and q.tobytes() == np.asarray(self.q, float).tobytes()
                and qd.tobytes() == np.asarray(self.qd, float).tobytes()):
            return
        if modal_force is not False:
            self.set_modal_force(modal_force)
        self.modes = modes
        self.omega_ref = om
        if self._use_kernel:
            self._kernel_tables()
        self._set_modal()
        self.q, self.qd = q, qd
        self._kink_setup(self._kink_x if kinks is None else kinks, self._step_index)
        self._fill(self._step_index)
        self._initial_acceleration()

    # ------------------------------------------------------------------ kinks
    def _kink_positions(self, kinks) -> np.ndarray:
        return np.array([float(x) for x in kinks if 0.0 < float(x) < self.length], float)

    def _kink_setup(self, kinks, after: int = 0) -> None:
        """Kink positions ``_kink_x``, the modes' slope jumps ``_kdphi`` (n_kinks, n_modes)
        phi'(x+) - phi'(x-) there, and the crossing events (step, run, wheel, kink) of every
        run's rigid-mass wheels after step ``after`` (step = the solver step nearest the
        crossing time)."""
        xk = self._kink_positions(kinks)
        self._kink_x = self._kx = xk
        if not hasattr(self, "impulses"):
            self.impulses: list[tuple[float, int, float, float]] = []  # (t s, wheel, x m, J N s)
        eps = 1e-9 * self.length
        self._kdphi = (self.modes.shape(xk, 1) - self.modes.shape(xk - eps, 1)).T if len(xk) \
            else np.zeros((0, self.n_modes))
        self._ev: list[tuple[int, int, int, int]] = []
        self._iev = 0
        for i in range(len(self.runs)):
            self._ev.extend(self._run_kink_events(i, after))
        self._ev.sort()

    def _run_kink_events(self, i: int, after: int) -> list[tuple[int, int, int, int]]:
        """Kink crossings (step, run id, wheel of the run, kink) of run ``i`` after step
        ``after``."""
        xk = self._kx
        r = self.runs[i]
        wm = np.array([w.mass_rigid for w in r.model.wheels])
        if not len(xk) or not np.any(wm > 0):
            return []
        x0 = np.stack([r.x_ref(np.zeros(1), self.length)], axis=1)[0][0]
        out = []
        for w in np.flatnonzero(wm > 0):
            wh = r.model.wheels[w]
            X0 = x0 + float(r.direction) * wh.dx
            for c, x in enumerate(xk):
                tc = (x - X0) / (r.direction * r.speed)
                s = int(round(tc / self.dt))
                if s >= 1 and s > after and self._ts[i] <= tc <= self._te[i]:
                    out.append((s, i, int(w), c))
        return out

    def _kink_impulses(self):
        """Apply the impulses of the kink crossings due at the current step (state after it,
        before the next): a mass m_j riding the deck at speed v across a slope jump
        ``ds = dphi'.q`` of its path must change its vertical velocity by ``v ds``; with the
        deck's generalised mass ``B = I + sum_k m_k phi_k phi_k^T`` (the other rigid masses
        on the deck) momentum gives the impulse ``J = m_j v ds / (1 + m_j phi_c.B^-1 phi_c)``
        (up on the mass) and ``qd -= B^-1 phi_c J``; the accelerations are then solved
        again for the new rates. ``impulses`` records (t s, wheel, x m, J N s) with the wheel
        numbered over all runs in run order."""
        applied = False
        while self._iev < len(self._ev) and self._ev[self._iev][0] <= self._step_index:
            s, rid, w, c = self._ev[self._iev]
            self._iev += 1
            if s != self._step_index:
                continue
            k = self._row(s)
            iv = self._live_pos.get(rid)
            if iv is None or not self._active[iv]:
                continue
            j = int(self._wslice[iv]) + w
            xc = self._kx[c]
            phic = self.modes.shape(np.array([xc]), 0)[:, 0]
            X = self._bX[k]
            B = np.eye(self.n_modes)
            for i in np.flatnonzero(self._wm > 0):
                if i != j and self._active[self._wveh[i]] and 0.0 <= X[i] <= self.length:
                    ph = self.modes.shape(X[i:i + 1], 0)[:, 0]
                    B += self._wm[i] * np.outer(ph, ph)
            Bphi = np.linalg.solve(B, phic)
            ds = float(self._kdphi[c] @ self.q)
            m, v = float(self._wm[j]), abs(float(self._wv[j]))
            J = m * v * ds / (1.0 + m * float(phic @ Bphi))
            self.qd = np.array(self.qd, float) - Bphi * J
            jg = sum(len(self.runs[i].model.wheels) for i in range(rid)) + w
            self.impulses.append((s * self.dt, int(jg), float(xc), J))
            applied = True
        if applied:
            self._initial_acceleration()

    def _next_kink(self) -> int | None:
        """Step of the next kink crossing not yet applied (None if none)."""
        return self._ev[self._iev][0] if self._iev < len(self._ev) else None

    def _kernel_tables(self) -> None:
        """The compiled kernel's constant tables (:func:`kernel_tables`) and the chunk length
        of its (B, nd, n_points, n) shape table: about 8 MB (the road is looked up only
        where vehicles are active, so the chunk need not stop at the road's end)."""
        self._kchunk: _kernel.ChunkTable | None = None   # by _fill
        runs = [self.runs[int(i)] for i in self._live]
        self._kt = kt = kernel_tables(runs, self.modes, self._Lg, self._wslice,
                                      self._wveh, self._wdx, self._wv, self._wk, self._wc,
                                      self._wm, self._wf0, self._c_b, self._k_b, self.dt,
                                      self.beta, self.gamma)
        #: modal solve in the kernel: 0 the faster by its time model, 1 Woodbury, 2 n x n
        #: (tests and benchmarks force one to compare them)
        if not hasattr(self, "_solve_path"):
            self._solve_path = 0
        self._knder = kt.nder
        self._chunk = int(max(16, min(4096, 8_000_000 // max(1, 8 * kt.nder * self.n_modes
                                                                * max(len(kt.point_wheel), 1)))))

    def _P(self, k: int) -> np.ndarray:
        """(n_modes, 3 n_wheels) [phi | phi' | phi''] at the wheels for chunk row k."""
        if not self._use_kernel:
            return self._bP[k]
        x = self._bX[k]
        return np.concatenate([self.modes.shape(x, d) for d in range(3)], axis=1)

    # ------------------------------------------------------------------ kinematics
    @property
    def t(self) -> float:
        """Current time (s)."""
        return self._step_index * self.dt

    def _vehicle_x(self, t: np.ndarray) -> np.ndarray:
        """(len(t), live runs) reference-point positions."""
        if not len(self._live):
            return np.zeros((len(t), 0))
        return np.stack([self.runs[int(i)].x_ref(t, self.length) for i in self._live], axis=1)

    def _active_at(self, t: np.ndarray) -> np.ndarray:
        tol = 1e-9 * self.dt
        return (t[:, None] >= self._t_start[None, :] - tol) & (t[:, None] <= self._t_end[None, :] + tol)

    def _fill(self, s0: int):
        """Precompute everything that depends only on time for indices s0 .. s0+chunk-1 (all
        live wheels at once): positions, activity, mode shapes/slopes/curvatures, road, the
        external modal force and the per-wheel coefficients of the effective matrix. First
        updates the live set (:meth:`_update_live`)."""
        first = not hasattr(self, "_bact")
        self._update_live(s0)
        self._refill = False
        B, n, nw = self._chunk, self.n_modes, self.n_wheels
        t = (s0 + np.arange(B)) * self.dt
        self._b0 = s0
        xv = self._vehicle_x(t)
        self._bxv = xv
        X = xv[:, self._wveh] + self._wdir[None, :] * self._wdx[None, :] if nw else np.zeros((B, 0))
        self._bX = X
        act = self._active_at(t)
        self._bact = act
        prev = act[0] if first else self._active
        chg = np.empty(B, bool)
        chg[0] = bool(np.any(act[0] != prev))
        chg[1:] = np.any(act[1:] != act[:-1], axis=1)
        self._bchg = chg.tolist()
        self._bchg_at = np.flatnonzero(chg)
        if self._use_kernel:
            P, on = self._fill_kernel_shapes(X)
        else:
            flat = X.ravel()
            # (B, n, 3 nw): [phi | phi' | phi''] at the wheels
            P = np.empty((B, n, 3 * nw))
            for d in range(3):
                P[:, :, d * nw:(d + 1) * nw] = self.modes.shape(flat, d).reshape(n, B, nw).transpose(1, 0, 2)
            self._bP = P
        R = np.zeros((3, B, nw))
        if self.road is not None and nw:
            self._fill_road(X, act[:, self._wveh], R)
        self._bR = R
        Fx = np.zeros((0, n))
        if self._modal_force is not None:
            Fx = np.ascontiguousarray(self._modal_force(s0, s0 + B), dtype=float)
            if Fx.shape != (B, n):
                raise InputError(f"modal_force({s0}, {s0 + B}) must return shape ({B}, {n}), "
                                 f"got {Fx.shape}")
        self._bF = Fx
        if self._use_kernel:
            self._kchunk = _kernel.ChunkTable(P, R, on, Fx)
        wm = act[:, self._wveh].astype(float) if nw else np.zeros((B, 0))
        self._bwm = wm
        if not self._use_kernel:
            self._bco = self._coeffs(wm, self.gamma * self.dt, self.beta * self.dt**2)

    def _fill_road(self, X: np.ndarray, wact: np.ndarray, R: np.ndarray) -> None:
        """Road elevation, slope, curvature (3, B, nw) at the wheels where their vehicle is
        active (zero elsewhere: a vehicle that has left or not yet started is not on the
        road, so the road need only cover the approach, the deck and the run-out)."""
        road, nw = self.road, self.n_wheels
        if self._use_kernel and isinstance(road, RoadProfile):
            # compiled lookup, the same arithmetic as RoadProfile.evaluate
            xs = X[wact]
            if xs.size == 0 or (xs.min() >= road.x_min and xs.max() <= road.x_max):
                for j in range(nw):
                    if wact[:, j].any():
                        _kernel.road_eval(road.spline_coefficients(self._wtrack[j]), road.x_min, road.dx,
                                          road.n_grid, X[:, j], wact[:, j], R, j)
                return
        for j in range(nw):
            mask = wact[:, j]
            if not mask.any():
                continue
            tr = self._wtrack[j]
            if callable(getattr(road, "evaluate", None)):
                vals = road.evaluate(X[mask, j], tr)
            else:
                vals = [f(X[mask, j], tr) for f in (road.elevation, road.slope, road.curvature)]
            for d, r in enumerate(vals):
                R[d, mask, j] = np.asarray(r, float).reshape(-1)

    def _fill_kernel_shapes(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Kernel layout (B, nd, n_points, n) of the mode values, slopes (and curvatures when
        needed) at the contact points, evaluated only where a point is on the deck (zero
        elsewhere, as ModalBasis.shape)."""
        kt = self._kt
        X = np.ascontiguousarray(X[:, kt.point_wheel])
        B, npt = X.shape
        n, nd = self.n_modes, kt.nder
        on = (X >= 0.0) & (X <= self.length)
        old = self._kchunk.P if self._kchunk is not None else None
        P = old if old is not None and old.shape == (B, nd, npt, n) \
            else np.empty((B, nd, npt, n))   # rows off the deck are never read
        if on.any():
            if kt.pieces is not None:
                _kernel.piecewise_shapes(*kt.pieces, X, P, on, nd)
            else:
                pts = X[on]
                for d in range(nd):
                    P[:, d][on] = self.modes.shape(pts, d).T
        return P, on

    def _coeffs(self, wm, cc: float, ck: float) -> dict:
        """Per-wheel coefficient arrays (shape of ``wm``) for effective-matrix factors
        ``M + cc*C + ck*K``: masked k, c, m, f0 and the products used in assembly."""
        v = self._wv
        kw, cw, mw = self._wk * wm, self._wc * wm, self._wm * wm
        return dict(kw=kw, cw=cw, mw=mw, f0=self._wf0 * wm,
                    coef3=np.concatenate([mw + cc * cw + ck * kw, cc * 2 * mw * v + ck * cw * v,
                                          ck * mw * v * v], axis=-1),
                    sw=cc * cw + ck * kw, tw=ck * cw * v)

    def _row(self, s: int) -> int:
        k = s - self._b0
        if self._refill or not 0 <= k < self._chunk:
            self._fill(s)
            k = 0
        return k

    # ------------------------------------------------------------------ activation
    def _activate(self, s: int, force: bool = False):
        """Update vehicle activity for time index s; newly active vehicles start in static
        equilibrium at their current position, newly inactive ones are frozen."""
        k = self._row(s)
        if not (force or self._bchg[k]):
            return
        act = self._bact[k]
        for iv in np.flatnonzero(act != self._active):
            sl = slice(self._off[iv], self._off[iv + 1])
            if act[iv]:
                r = self.runs[int(self._live[iv])]
                self.y[sl] = r.model.static_state(self.road, float(self._bxv[k, iv]), r.direction)
            self.yd[sl] = 0.0
            self.ydd[sl] = 0.0
        self._active = act.copy()

    # ------------------------------------------------------------------ assembly
    def _Ayy(self, act: np.ndarray, cc: float, ck: float) -> np.ndarray:
        key = (act.tobytes(), cc, ck)
        A = self._Ayy_cache.get(key)
        if A is None:
            sw = (cc * self._wc + ck * self._wk) * act[self._wveh]
            A = self._Mv + cc * self._Cv + ck * self._Kv + (self._Lg * sw) @ self._Lg.T
            inact = ~act[self._dof_veh]
            A[inact, :] = 0.0
            A[:, inact] = 0.0
            A[inact, inact] = 1.0
            self._Ayy_cache[key] = A
        return A

    def _solve_acc(self, k: int, dq, vq, dy, vy, cc: float, ck: float, co: dict):
        """Accelerations at time row k from the predicted displacements/velocities (Newmark) or,
        with cc = ck = 0, from the current ones; returns (qdd, ydd, F) with F the contact forces
        consistent with the returned accelerations. Only the active vehicles enter the
        system (the others have zero accelerations and forces), so the result does not
        depend on which inactive runs are in the tables."""
        n, nw, N = self.n_modes, self.n_wheels, self.n_vdof
        P = self._P(k)
        act = self._bact[k]
        wa, da = act[self._wveh], act[self._dof_veh]
        Rq = -(self._c_b * vq + self._k_b * dq)
        if self._bF.shape[0]:
            Rq = Rq + self._bF[k]
        if wa.all() and da.all():
            return self._solve_active(P, self._Lg, self._wv, self._wv2, self._bR[:, k], co,
                                      self._gv, self._Cv, self._Kv, self._Ayy(act, cc, ck),
                                      Rq, dq, vq, dy, vy, cc, ck)
        wi, di = np.flatnonzero(wa), np.flatnonzero(da)
        Pr = P.reshape(n, 3, nw)[:, :, wi].reshape(n, 3 * len(wi))
        cor = {key: (val.reshape(3, nw)[:, wi].ravel() if key == "coef3" else val[wi])
               for key, val in co.items()}
        aq, ayr, Fr = self._solve_active(
            Pr, self._Lg[np.ix_(di, wi)], self._wv[wi], self._wv2[wi], self._bR[:, k][:, wi], cor,
            self._gv[di], self._Cv[np.ix_(di, di)], self._Kv[np.ix_(di, di)],
            self._Ayy(act, cc, ck)[np.ix_(di, di)], Rq, dq, vq, dy[di], vy[di], cc, ck)
        ay, F = np.zeros(N), np.zeros(nw)
        ay[di], F[wi] = ayr, Fr
        return aq, (ay if N else self._empty), F

    def _solve_active(self, P, Lg, v, v2, r, co, gv, Cv, Kv, Ayy, Rq, dq, vq, dy, vy, cc, ck):
        """The dense solve of :meth:`_solve_acc` for the wheels and DOFs given (all active)."""
        n, nw, N = self.n_modes, len(v), len(gv)
        phi = P[:, :nw]
        if self._pure_force:
            f = co["f0"]
            Rq = Rq - phi @ f
            return Rq / (1.0 + cc * self._c_b + ck * self._k_b), self._empty, f
        G = dq @ P                      # phi.dq | phi'.dq | phi''.dq
        Gv = vq @ P[:, :2 * nw]         # phi.vq | phi'.vq
        Ld, Lv = dy @ Lg, vy @ Lg
        kw, cw, mw = co["kw"], co["cw"], co["mw"]
        u = G[:nw] + r[0]
        ud = Gv[:nw] + v * (G[nw:2 * nw] + r[1])
        uacc = 2 * v * Gv[nw:] + v2 * (G[2 * nw:] + r[2])
        S = kw * (u - Ld) + cw * (ud - Lv)
        Ft = co["f0"] + mw * uacc + S
        Rq = Rq - phi @ Ft
        Ry = gv - Cv @ vy - Kv @ dy + Lg @ S
        sw = co["sw"]
        A = self._A if N == self.n_vdof else np.empty((n + N, n + N), order="F")
        rhs = self._rhs if N == self.n_vdof else np.empty(n + N)
        W = P * co["coef3"]             # phi diag(a) phi^T + phi diag(b) phi'^T + phi diag(e) phi''^T
        np.matmul(phi, (W[:, :nw] + W[:, nw:2 * nw] + W[:, 2 * nw:]).T, out=A[:n, :n])
        A[self._diag_q, self._diag_q] += 1.0 + cc * self._c_b + ck * self._k_b
        if N:
            A[:n, n:] = (phi * -sw) @ Lg.T
            A[n:, :n] = (Lg * -sw) @ phi.T - (Lg * co["tw"]) @ P[:, nw:2 * nw].T
            A[n:, n:] = Ayy
        rhs[:n] = Rq
        rhs[n:] = Ry
        _, _, a, info = _dgesv(A, rhs, overwrite_a=1, overwrite_b=0)
        if info != 0:
            raise InputError(f"coupled effective matrix is singular at t = {self.t:.6g} s (check "
                             "the vehicle parameters)")
        aq, ay = a[:n], a[n:]
        # contact forces at the new state: F is linear in the accelerations
        Ga = aq @ P
        Fa = (mw * (Ga[:nw] + cc * 2 * v * Ga[nw:2 * nw] + ck * v2 * Ga[2 * nw:])
              + kw * ck * (Ga[:nw] - ay @ Lg)
              + cw * (cc * (Ga[:nw] - ay @ Lg) + ck * v * Ga[nw:2 * nw]))
        return aq, ay, Ft + Fa

    def _initial_acceleration(self):
        k = self._row(self._step_index)
        co = self._coeffs(self._bwm[k], 0.0, 0.0)
        self.qdd, ay, self.contact_force = self._solve_acc(k, self.q, self.qd, self.y, self.yd, 0.0, 0.0, co)
        if self.n_vdof:
            self.ydd = ay

    # ------------------------------------------------------------------ stepping
    def step(self):
        """Advance one time step dt."""
        self._run(1, keep=False)

    def _step_numpy(self):
        """One step of the numpy reference path (the chunk row of the next step is ready)."""
        s = self._step_index + 1
        self._activate(s)
        k = self._row(s)
        dt, b, g = self.dt, self.beta, self.gamma
        h1, h2 = dt * dt * (0.5 - b), dt * (1.0 - g)
        cc, ck = g * dt, b * dt * dt
        dq = self.q + dt * self.qd + h1 * self.qdd
        vq = self.qd + h2 * self.qdd
        if self.n_vdof:
            dy = self.y + dt * self.yd + h1 * self.ydd
            vy = self.yd + h2 * self.ydd
        else:
            dy = vy = self.y
        bco = self._bco
        co = {"kw": bco["kw"][k], "cw": bco["cw"][k], "mw": bco["mw"][k], "f0": bco["f0"][k],
              "coef3": bco["coef3"][k], "sw": bco["sw"][k], "tw": bco["tw"][k]}
        aq, ay, F = self._solve_acc(k, dq, vq, dy, vy, cc, ck, co)
        self.q, self.qd, self.qdd = dq + ck * aq, vq + cc * aq, aq
        if self.n_vdof:
            self.y, self.yd, self.ydd = dy + ck * ay, vy + cc * ay, ay
        self.contact_force = F
        self._step_index = s

    def advance(self, n_steps: int) -> History:
        """Take ``n_steps`` steps; return the states after each (times t + dt ... t + n dt)."""
        n_steps = int(n_steps)
        if n_steps < 0:
            raise InputError(f"n_steps must be >= 0, got {n_steps}")
        hist = self._run(n_steps, keep=True)
        assert hist is not None   # keep=True returns the history
        return hist

    def _run(self, n_steps: int, keep: bool) -> History | None:
        """``n_steps`` steps in pieces that stay within one chunk (one live set, one table
        layout); the history of the whole call when ``keep`` (one set of arrays per live
        layout, filled piece by piece)."""
        segs: list = []     # [first step, live ids, DOF offsets, wheel offsets, arrays, rows used]
        bridge = self._history_arrays(n_steps)[:4] if keep else None   # T, Q, QD, QDD
        i = 0
        while i < n_steps or (keep and not segs):
            if self._ev:
                self._kink_impulses()
            s = self._step_index + 1
            k = self._row(s)            # a new chunk (and live set) when s is past this one
            m = min(n_steps - i, self._chunk - k)
            if not segs or not np.array_equal(segs[-1][1], self._live):
                veh = self._history_arrays(n_steps - i if keep else m, vehicles_only=True)
                segs.append([s, self._live.copy(), self._off.copy(), self._wslice.copy(), veh, 0])
            seg = segs[-1]
            u = seg[5]
            bq = tuple(x[i:i + m] for x in bridge) if bridge is not None else \
                self._history_arrays(m)[:4]
            arr = bq + tuple(x[u:u + m] for x in seg[4])
            seg[5] = u + m
            if self._use_kernel:
                self._advance_kernel(m, *arr)
            else:
                T, Q, QD, QDD, Y, YD, YDD, F, XW, XV, ACT = arr
                for r in range(m):
                    if r and self._ev:
                        self._kink_impulses()
                    self._step_numpy()
                    kk = self._step_index - self._b0
                    T[r] = self.t
                    Q[r], QD[r], QDD[r] = self.q, self.qd, self.qdd
                    Y[r], YD[r], YDD[r] = self.y, self.yd, self.ydd
                    F[r] = self.contact_force
                    XW[r] = self._bX[kk]
                    XV[r] = self._bxv[kk]
                    ACT[r] = self._active
            if not keep:
                segs.clear()
            i += m
        if bridge is None:
            return None
        return self._assemble(bridge, [(g[0], g[1], g[2], g[3], tuple(x[:g[5]] for x in g[4]))
                                       for g in segs])

    def _assemble(self, bridge: tuple, segs: list) -> History:
        """One :class:`History` from the bridge rows of a call and its segments (one per
        live layout: first step, live ids, offsets, vehicle arrays)."""
        T, Q, QD, QDD = bridge
        if self.stream:
            # the fixed vehicles (ids 0 .. n_fixed - 1) are listed always, live or not
            ids = sorted(set(range(self._n_fixed)).union(
                *(set(int(i) for i in g[1]) for g in segs)))
            s_first = segs[0][0] if segs else 0
            contacts = [ContactRows(g[0] - s_first, g[1], g[3], g[4][4], g[4][3], g[4][6])
                        for g in segs]
            return History(t=T, q=Q, qd=QD, qdd=QDD,
                           vehicles=_LazyVehicles(lambda: self._vehicle_rows(ids, segs)),
                           run_ids=np.array(ids, dtype=int), contacts=contacts)
        ids = list(range(len(self.runs)))
        return History(t=T, q=Q, qd=QD, qdd=QDD, vehicles=self._vehicle_rows(ids, segs),
                       run_ids=np.array(ids, dtype=int))

    def _vehicle_rows(self, ids: list[int], segs: list) -> list[VehicleHistory]:
        """The :class:`VehicleHistory` of runs ``ids`` over the segments of a call."""
        vh = []
        for rid in ids:
            parts = []
            for s0, live, off, wsl, arr in segs:
                p = int(np.searchsorted(live, rid))
                if p < len(live) and live[p] == rid:
                    parts.append(self._segment_rows(arr, off, wsl, p))
                else:
                    m = len(arr[0])
                    t = (s0 + np.arange(m)) * self.dt
                    parts.append(self._offline_rows(rid, s0, t))
            if len(parts) == 1:
                y, yd, ydd, x, xw, F, act = parts[0]
            else:
                y, yd, ydd, x, xw, F, act = (np.concatenate([pt[a] for pt in parts]) for a in range(7))
            vh.append(VehicleHistory(
                y=y, yd=yd, ydd=ydd, x=x, contact_x=xw, contact_force=F,
                liftoff=(F < 0) & act[:, None],
                on_bridge=act & np.any((xw >= 0) & (xw <= self.length), axis=1), active=act))
        return vh

    @staticmethod
    def _segment_rows(arr, off, wsl, p):
        """Rows of live run ``p`` of a segment's layout: y, yd, ydd, x, contact_x, F, active."""
        Y, YD, YDD, F, XW, XV, ACT = arr
        sd, sw = slice(off[p], off[p + 1]), slice(wsl[p], wsl[p + 1])
        return Y[:, sd], YD[:, sd], YDD[:, sd], XV[:, p], XW[:, sw], F[:, sw], ACT[:, p]

    def _offline_rows(self, rid: int, s0: int, T: np.ndarray):
        """Rows of run ``rid`` while it is not live (from step ``s0``, times ``T``): inactive,
        frozen at its last state once retired, zero before it joins; positions from its
        kinematics."""
        r = self.runs[rid]
        m, nd, nw = len(T), r.model.ndof, len(r.model.wheels)
        fr = self._frozen.get(rid)
        if fr is not None and fr[0] <= s0:
            y, yd, ydd = (np.broadcast_to(a, (m, nd)).copy() for a in fr[1:])
        else:
            y, yd, ydd = (np.zeros((m, nd)) for _ in range(3))
        x = r.x_ref(T, self.length)
        xw = x[:, None] + float(r.direction) * np.array([w.dx for w in r.model.wheels])[None, :]
        return y, yd, ydd, x, xw, np.zeros((m, nw)), np.zeros(m, bool)

    def _history_arrays(self, n_steps: int, vehicles_only: bool = False) -> tuple[np.ndarray, ...]:
        """Empty history arrays for ``n_steps`` steps: T (n,), Q, QD, QDD (n, n_modes), Y, YD,
        YDD (n, n_vdof), F, XW (n, n_wheels), XV, ACT (n, live runs); only the last seven
        with ``vehicles_only``."""
        nm, N, nw, nv = self.n_modes, self.n_vdof, self.n_wheels, len(self._live)
        if vehicles_only:
            Y, YD, YDD = (np.empty((n_steps, N)) for _ in range(3))
            return (Y, YD, YDD, np.empty((n_steps, nw)), np.empty((n_steps, nw)),
                    np.empty((n_steps, nv)), np.empty((n_steps, nv), bool))
        T = np.empty(n_steps)
        Q, QD, QDD = (np.empty((n_steps, nm)) for _ in range(3))
        Y, YD, YDD = (np.empty((n_steps, N)) for _ in range(3))
        F, XW = np.empty((n_steps, nw)), np.empty((n_steps, nw))
        XV, ACT = np.empty((n_steps, nv)), np.empty((n_steps, nv), bool)
        return T, Q, QD, QDD, Y, YD, YDD, F, XW, XV, ACT

    def _advance_kernel(self, n_steps: int, T: np.ndarray, Q: np.ndarray, QD: np.ndarray,
                        QDD: np.ndarray, Y: np.ndarray, YD: np.ndarray, YDD: np.ndarray,
                        F: np.ndarray, XW: np.ndarray, XV: np.ndarray, ACT: np.ndarray) -> None:
        """``n_steps`` steps with the compiled kernel, in runs of constant vehicle activity
        (activation -- static equilibrium on the road -- stays in Python); fills the history
        arrays (see :meth:`_history_arrays`)."""
        nw = self.n_wheels
        dt, kt = self.dt, self._kt
        # the state arrays are updated in place by the kernel: own them
        self.q, self.qd, self.qdd = (np.array(a, float) for a in (self.q, self.qd, self.qdd))
        self.y, self.yd, self.ydd = (np.array(a, float) for a in (self.y, self.yd, self.ydd))
        self.contact_force = np.array(self.contact_force, float)
        rows = _kernel.Rows(Q, QD, QDD, Y, YD, YDD, F)
        i = 0
        while i < n_steps:
            if self._ev:
                self._kink_impulses()
            s = self._step_index + 1
            self._activate(s)
            k0 = self._row(s)
            # run to the chunk end, the requested count, the next activity change or the
            # next kink crossing (its impulse is applied between steps)
            k1 = min(self._chunk, k0 + (n_steps - i))
            nk = self._next_kink()
            if nk is not None and nk >= s:
                k1 = min(k1, k0 + (nk - s) + 1)
            at = self._bchg_at
            nxt = np.searchsorted(at, k0, side="right")
            if nxt < len(at):
                k1 = min(k1, int(at[nxt]))
            act = self._active
            vact = act.astype(float)
            wact = vact[self._wveh] if nw else np.zeros(0)
            # (a kink impulse replaces the rate and acceleration arrays: the state now)
            chunk = self._kchunk
            assert chunk is not None      # filled by _row
            state = _kernel.State(self.q, self.qd, self.qdd, self.y, self.yd, self.ydd,
                                  self.contact_force)
            bad = _kernel.run_steps(
                k0, k1, i, chunk, wact, vact,
                kt.nder, kt.newmark, kt.modal, kt.vehicles, state, rows, self._solve_path)
            if bad >= 0:
                raise InputError(f"coupled effective matrix is singular at t = "
                                 f"{(self._b0 + bad) * dt:.6g} s (check the vehicle parameters)")
            m = k1 - k0
            self._step_index = s + m - 1
            T[i:i + m] = (s + np.arange(m)) * dt
            XW[i:i + m] = self._bX[k0:k1]
            XV[i:i + m] = self._bxv[k0:k1]
            ACT[i:i + m] = act
            i += m

    # ------------------------------------------------------------------ state access
    @property
    def vehicle_states(self) -> list[VehicleState]:
        """The vehicles now (copies): every run in run order, or with ``stream`` the live
        ones (:attr:`live_ids`)."""
        k = self._row(self._step_index)
        ids = sorted(set(range(self._n_fixed)) | {int(i) for i in self._live}) if self.stream \
            else range(len(self.runs))
        out = []
        for rid in ids:
            iv = self._live_pos.get(rid)
            if iv is None:
                y, yd, ydd, x, xw, F, _ = self._offline_rows(rid, self._step_index,
                                                             np.array([self.t]))
                out.append(VehicleState(y=y[0], yd=yd[0], ydd=ydd[0], x=float(x[0]),
                                        contact_x=xw[0], contact_force=F[0],
                                        liftoff=np.zeros(len(F[0]), bool), on_bridge=False,
                                        active=False))
                continue
            sd = slice(self._off[iv], self._off[iv + 1])
            sw = slice(self._wslice[iv], self._wslice[iv + 1])
            act = bool(self._active[iv])
            xw = self._bX[k, sw].copy()
            F = self.contact_force[sw].copy()
            out.append(VehicleState(
                y=self.y[sd].copy(), yd=self.yd[sd].copy(), ydd=self.ydd[sd].copy(),
                x=float(self._bxv[k, iv]), contact_x=xw, contact_force=F,
                liftoff=(F < 0) & act, on_bridge=act and bool(np.any((xw >= 0) & (xw <= self.length))),
                active=act))
        return out

    def contact_loads(self) -> tuple[np.ndarray, np.ndarray]:
        """The wheels of :attr:`vehicle_states` now: positions (m) and the loads on the deck
        (N, = -contact force, so negative pushes down); wheels off the deck or inactive are
        included (0 effect off deck)."""
        vs = self.vehicle_states
        if not vs:
            return np.zeros(0), np.zeros(0)
        return (np.concatenate([v.contact_x for v in vs]),
                -np.concatenate([v.contact_force for v in vs]))

    def deflection(self, x) -> np.ndarray:
        """Deck deflection (m, up +) at ``x`` (m) now."""
        return modal_response(self.modes, x, self.q, 0)

    def velocity(self, x) -> np.ndarray:
        """Deck vertical velocity (m/s) at ``x`` now."""
        return modal_response(self.modes, x, self.qd, 0)

    def acceleration(self, x) -> np.ndarray:
        """Deck vertical acceleration (m/s^2, up +, gravity excluded) at ``x`` now."""
        return modal_response(self.modes, x, self.qdd, 0)

    def curvature(self, x) -> np.ndarray:
        """Deck curvature w'' (1/m) at ``x`` now; w is up positive, so the bottom-fibre strain
        is +c_bottom * w'' (sagging: w'' > 0, bottom fibre in tension)."""
        return modal_response(self.modes, x, self.q, 2)


__all__ = ["ContactRows", "CoupledSolver", "VehicleRun", "VehicleState", "VehicleHistory", "History",
           "modal_response", "G"]
