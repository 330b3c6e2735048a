"""Damage timelines: cracks that appear or grow during a run, and the modal state across a
change of the modal basis (issue 15).

Building block, not yet wired into scenarios or the simulation. numpy/scipy only. Times in s
from the start of the run, depths and positions in m.

Schedules
---------
A :class:`CrackGrowth` at ``x`` gives its depth as a piecewise-linear function of time through
the knots ``(times[i], depths[i])``: no crack before ``times[0]``; at ``times[0]`` the depth
jumps to ``depths[0]`` (a crack that *appears*, when > 0); linear between knots; constant after
the last. Depths never decrease (a crack does not heal).

Discretisation into damage states (:class:`DamageTimeline`): the bridge's modal basis is
piecewise constant in time. Rule ``"depth"`` (default): on every growing segment a change
point each time the depth reaches the next multiple of ``depth_step`` above the segment's start
depth (default 2 % of the section height at the crack), plus one at the segment's end knot;
rule ``"time"``: a change point every ``time_step`` s on a growing segment, plus the end knot.
A state's crack depth is the true scheduled depth *at its change time*, so the model's depth
lags the schedule by less than one increment and equals it at every knot. State 0 starts at
t = 0 (the base beam, possibly with its own permanent cracks); the change times of all cracks
are merged (equal times give one change).

State transfer (:func:`modal_transfer`, :meth:`DamageTimeline.transfer`)
------------------------------------------------------------------------
At a change the deck's displacement and velocity fields ``w = Phi_old q``, ``w_t = Phi_old q'``
are projected onto the new basis in the mass inner product:
``q_new = T q_old``, ``T = Phi_new^T M Phi_old``, ``T_ij = integral m(x) phi_new,i phi_old,j dx``
(Gauss-Legendre, 8 points on panels <= length/400 with edges at supports, piece ends and old
and new cracks; the cracks are massless, so ``m`` is the same before and after).

* Exact: when the crack set does not change, the transfer is the identity *bit for bit* (no
  arithmetic is done). When the old field lies in the span of the new (truncated) basis it is
  reproduced exactly (up to quadrature round-off, ~1e-12); ``q_new`` is always the best
  approximation of the old field in the mass norm.
* Approximated: truncation. The part of the old field outside the first ``n`` new modes is
  dropped, so the kinetic energy ``|q'|^2 / 2`` can only fall (Bessel's inequality; the
  singular values of ``T`` are <= 1). The strain energy changes physically (the same shape is
  softer with the crack). Displacement and velocity are continuous at the change in the
  projected sense only: the new basis has a slope kink at a new crack that the old field has
  not, so the pointwise field differs at the change by the truncation error.
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from vbi_ros.errors import InputError
from vbi_ros.physics._numeric import composite_gauss
from vbi_ros.physics.beam import Beam
from vbi_ros.physics.crack import Crack, CrackError, check_position, check_section
from vbi_ros.physics.modal_basis import ModalBasis

__all__ = ["CrackGrowth", "DamageState", "DamageTimeline", "modal_transfer", "transfer_state",
           "validate_growth", "DEFAULT_DEPTH_STEP_FRACTION"]

#: default depth increment of the "depth" rule, as a fraction of the section height at the crack
DEFAULT_DEPTH_STEP_FRACTION = 0.02


@dataclass(frozen=True)
class CrackGrowth:
    """The depth schedule of one crack at ``x`` (m): knots ``times`` (s) and ``depths`` (m)."""

    x: float
    times: tuple
    depths: tuple

    def __post_init__(self):
        try:
            object.__setattr__(self, "x", float(self.x))
            object.__setattr__(self, "times", tuple(float(t) for t in np.atleast_1d(self.times)))
            object.__setattr__(self, "depths",
                               tuple(float(d) for d in np.atleast_1d(self.depths)))
        except (TypeError, ValueError):
            raise InputError(f"crack schedule: x, times and depths must be numbers, got "
                             f"x={self.x!r}, times={self.times!r}, depths={self.depths!r}") from None

    @classmethod
    def step(cls, x: float, time: float, depth: float) -> "CrackGrowth":
        """A crack of ``depth`` m appearing at ``time`` s."""
        return cls(x, (time,), (depth,))

    @classmethod
    def linear(cls, x: float, t_start: float, t_end: float, depth_end: float,
               depth_start: float = 0.0) -> "CrackGrowth":
        """A crack growing linearly from ``depth_start`` (0: it starts as nothing) at
        ``t_start`` to ``depth_end`` at ``t_end``."""
        return cls(x, (t_start, t_end), (depth_start, depth_end))

    def depth(self, t) -> np.ndarray:
        """The scheduled depth (m) at times ``t`` (s); 0 before the first knot."""
        t = np.asarray(t, dtype=float)
        d = np.interp(t, self.times, self.depths)
        return np.where(t < self.times[0], 0.0, d)


def validate_growth(g: CrackGrowth, height: float, end_time: float) -> None:
    """Check one schedule; one line naming the problem.

    Args:
        g: the schedule.
        height: section height at ``g.x`` (m).
        end_time: end of the run (s).

    Raises:
        CrackError: (an InputError) naming the field at fault, ``"times"`` or ``"depths"``
            (``"depth"`` for the section rules of :func:`vbi_ros.physics.crack.check_section`,
            which every knot depth > 0 obeys: below the section height, not too shallow to
            model): times not finite, negative, not strictly increasing or after the end;
            depths not finite, negative or decreasing; a schedule that never gives the crack
            a depth > 0.
    """
    x = g.x
    t, d = np.asarray(g.times), np.asarray(g.depths)
    if len(t) == 0 or len(t) != len(d):
        raise CrackError(x, "depths", f"give one depth per time ({len(t)} times, {len(d)} "
                                      "depths)")
    if not (np.all(np.isfinite(t)) and math.isfinite(x)):
        raise CrackError(x, "times", "must be finite")
    if not np.all(np.isfinite(d)):
        raise CrackError(x, "depths", "must be finite")
    if t[0] < 0:
        raise CrackError(x, "times", f"must be >= 0 s, got {t[0]:g} s")
    bad = np.flatnonzero(np.diff(t) <= 0)
    if bad.size:
        raise CrackError(x, "times", f"must increase strictly; {t[bad[0] + 1]:g} s follows "
                                     f"{t[bad[0]]:g} s")
    if t[-1] > end_time:
        raise CrackError(x, "times", f"time {t[t > end_time][0]:g} s is after the end of the run "
                                     f"({end_time:g} s)")
    if np.any(d < 0):
        raise CrackError(x, "depths", f"must be >= 0 m, got {d.min():g} m")
    dec = np.flatnonzero(np.diff(d) < 0)
    if dec.size:
        raise CrackError(x, "depths", f"must not decrease (a crack does not heal); "
                                      f"{d[dec[0] + 1]:g} m at {t[dec[0] + 1]:g} s follows "
                                      f"{d[dec[0]]:g} m")
    if d[-1] <= 0:
        raise CrackError(x, "depths", "are all 0 m: the schedule never gives the crack a depth > 0")
    # the section rules of a crack (physics.crack), for the deepest and shallowest knot
    check_section(x, height, depth=float(d[-1]))
    check_section(x, height, depth=float(d[d > 0].min()))


def _change_points(g: CrackGrowth, rule: str, step: float) -> list[tuple[float, float]]:
    """(time, depth) where the crack's modelled depth changes (strictly increasing depth)."""
    out: list[tuple[float, float]] = []
    t, d = g.times, g.depths
    if d[0] > 0:
        out.append((t[0], d[0]))
    for ta, tb, da, db in zip(t[:-1], t[1:], d[:-1], d[1:]):
        if db <= da:
            continue
        if rule == "depth":
            # interior levels strictly below db (a relative 1e-12 guards round-off at db)
            n = math.ceil((db - da) / step * (1 - 1e-12)) - 1
            ks = np.arange(1, n + 1)
            tt = ta + (tb - ta) * (ks * step) / (db - da)
        else:
            n = math.ceil((tb - ta) / step * (1 - 1e-12)) - 1
            tt = ta + np.arange(1, n + 1) * step
        for tc in tt:
            out.append((float(tc), float(g.depth(tc))))
        out.append((tb, db))
    return out


@dataclass(frozen=True)
class DamageState:
    """State ``index``: valid for ``t_start <= t < t_end`` (s); ``cracks`` beyond the base beam's
    own (``Crack`` with depth), sorted by x."""

    index: int
    t_start: float
    t_end: float
    cracks: tuple = field(default=())


class DamageTimeline:
    """Piecewise-constant damage states of ``beam`` under crack ``growths`` until ``end_time``.

    Args:
        beam: the bridge at t = 0 (its own cracks stay throughout).
        growths: :class:`CrackGrowth` schedules (at distinct positions, off the base cracks).
        end_time: end of the run, s.
        rule: ``"depth"`` (a state per ``depth_step``) or ``"time"`` (per ``time_step``).
        depth_step: m; default ``DEFAULT_DEPTH_STEP_FRACTION`` x the section height at each crack.
        time_step: s (rule ``"time"``).
        n_modes, method: the modal analysis of each state (``Beam.modes``).

    Raises:
        ValueError: a schedule that fails :func:`validate_growth`, a bad rule or step, a crack
            position :func:`vbi_ros.physics.crack.check_position` refuses (outside, on a
            support, on another crack or a section change).
    """

    def __init__(self, beam: Beam, growths: Sequence[CrackGrowth], end_time: float,
                 rule: str = "depth", depth_step: float | None = None,
                 time_step: float | None = None, n_modes: int = 10, method: str = "exact"):
        self.base = beam
        self.growths = tuple(growths)
        self.end_time = float(end_time)
        if not (math.isfinite(self.end_time) and self.end_time > 0):
            raise InputError(f"damage end_time must be finite and > 0 s, got {end_time!r}")
        if rule not in ("depth", "time"):
            raise InputError(f"damage rule must be 'depth' or 'time', got {rule!r}")
        if rule == "time" and not (time_step and math.isfinite(time_step) and time_step > 0):
            raise InputError(f"damage rule 'time' needs time_step > 0 s, got {time_step!r}")
        if depth_step is not None and not (math.isfinite(depth_step) and depth_step > 0):
            raise InputError(f"damage depth_step must be > 0 m, got {depth_step!r}")
        self.rule, self.n_modes, self.method = rule, n_modes, method
        events: dict[float, dict[int, float]] = {}
        taken = [c.x for c in beam.cracks]
        for i, g in enumerate(self.growths):
            check_position(g.x, beam.length, beam.supports, taken, beam.section_changes)
            taken.append(g.x)
            h = float(beam.height(g.x))
            validate_growth(g, h, self.end_time)
            if rule == "time":
                step = float(time_step)  # type: ignore[arg-type]  # checked above
            else:
                step = depth_step if depth_step is not None else DEFAULT_DEPTH_STEP_FRACTION * h
            for tc, dc in _change_points(g, rule, step):
                events.setdefault(tc, {})[i] = dc
        times = sorted(t for t in events if t > 0.0)
        depth = {i: 0.0 for i in range(len(self.growths))}
        depth.update(events.get(0.0, {}))
        starts, crack_sets = [0.0], [self._cracks(depth)]
        for t in times:
            depth.update(events[t])
            starts.append(t)
            crack_sets.append(self._cracks(depth))
        ends = starts[1:] + [self.end_time]
        self.states = tuple(DamageState(k, s, e, c) for k, (s, e, c)
                            in enumerate(zip(starts, ends, crack_sets)))
        self.change_times = np.asarray(starts[1:])
        self._beams: dict[int, Beam] = {}
        for k in range(len(self.states)):   # build (and so check) every state's beam now
            self.beam(k)

    def _cracks(self, depth: dict[int, float]) -> tuple:
        return tuple(sorted((Crack(self.growths[i].x, depth=d) for i, d in depth.items() if d > 0),
                            key=lambda c: c.x))

    def __len__(self) -> int:
        return len(self.states)

    def state_index(self, t) -> np.ndarray | int:
        """Index of the damage state active at time(s) ``t`` (s, in [0, end_time])."""
        ta = np.asarray(t, dtype=float)
        if np.any(~np.isfinite(ta)) or np.any(ta < 0) or np.any(ta > self.end_time):
            raise InputError(f"damage state asked for t outside [0, {self.end_time:g}] s")
        k = np.searchsorted(self.change_times, ta, side="right")
        return int(k) if k.ndim == 0 else k

    def beam(self, k: int) -> Beam:
        """The bridge in state ``k`` (base cracks + the state's cracks)."""
        if k not in self._beams:
            self._beams[k] = self.base.with_cracks(tuple(self.base.cracks) + self.states[k].cracks)
        return self._beams[k]

    def modes(self, k: int) -> ModalBasis:
        """Modes of state ``k`` (``n_modes``, ``method``), cached by the beam."""
        return self.beam(k).modes(self.n_modes, method=self.method)

    def transfer(self, k_old: int, k_new: int, q: np.ndarray, qd: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray]:
        """Modal displacement and velocity carried from state ``k_old`` to ``k_new``.

        The identity (copies of ``q``, ``qd``, bit for bit) when both states have the same
        cracks; otherwise ``T q``, ``T qd`` with ``T`` = :func:`modal_transfer`."""
        bo, bn = self.beam(k_old), self.beam(k_new)
        if _same_cracks(bo, bn):     # do not even compute the modes
            return transfer_state(bo, bn, None, None, q, qd)
        return transfer_state(bo, bn, self.modes(k_old), self.modes(k_new), q, qd)

    def describe(self) -> list[dict]:
        """JSON-ready list of states: index, t_start, t_end (s), cracks (x, depth, flexibility)."""
        out = []
        for s in self.states:
            b = self.beam(s.index)
            out.append({"index": s.index, "t_start": s.t_start, "t_end": s.t_end,
                        "cracks": [{"x": c.x, "depth": c.depth, "flexibility": c.flexibility}
                                   for c in b.cracks]})
        return out


def transfer_state(beam_old: Beam, beam_new: Beam, modes_old: ModalBasis | None,
                   modes_new: ModalBasis | None, q, qd) -> tuple[np.ndarray, np.ndarray]:
    """Carry the modal displacement ``q`` and velocity ``qd`` from ``modes_old`` (of
    ``beam_old``) to ``modes_new`` (of ``beam_new``).

    If the two beams have the same cracks (positions and flexibilities; the same pieces and
    supports are assumed), copies of ``q`` and ``qd`` come back unchanged, bit for bit, and the
    modes are not used (may be None); otherwise ``T q``, ``T qd`` with ``T`` =
    :func:`modal_transfer`.

    Raises:
        ValueError: modes missing for a real change, or bases of different lengths.
    """
    if _same_cracks(beam_old, beam_new):
        return np.array(q, dtype=float, copy=True), np.array(qd, dtype=float, copy=True)
    if modes_old is None or modes_new is None:
        raise InputError("transfer_state: the cracks change, so both modal bases are needed")
    T = modal_transfer(modes_old, modes_new, beam_old, breaks=_breaks(beam_old, beam_new))
    return T @ np.asarray(q, dtype=float), T @ np.asarray(qd, dtype=float)


def _same_cracks(a: Beam, b: Beam) -> bool:
    return [(c.x, c.flexibility) for c in a.cracks] == [(c.x, c.flexibility) for c in b.cracks]


def _breaks(*beams: Beam) -> list[float]:
    out: set[float] = set()
    for b in beams:
        out.update(b.supports)
        out.update(float(x) for x in b.piece_starts)
        out.update(c.x for c in b.cracks)
    return sorted(out)


def modal_transfer(old: ModalBasis, new: ModalBasis, beam: Beam,
                   breaks: Sequence[float] = ()) -> np.ndarray:
    """``T = Phi_new^T M Phi_old`` (n_new, n_old): ``T_ij = integral m(x) phi_new,i phi_old,j dx``
    with the mass per length of ``beam`` (kg/m), by Gauss-Legendre quadrature (8 points on panels
    <= length/400, edges at ``breaks``, the supports and the piece ends).

    Raises:
        ValueError: bases of different lengths, or a beam of another length.
    """
    L = old.length
    if abs(new.length - L) > 1e-9 * L or abs(beam.length - L) > 1e-9 * L:
        raise InputError(f"modal_transfer: lengths differ (old {L:g} m, new {new.length:g} m, "
                         f"beam {beam.length:g} m)")
    pts = np.unique(np.concatenate([[0.0, L], [b for b in breaks if 0.0 < b < L],
                                    [b for b in _breaks(beam) if 0.0 < b < L]]))
    hmax = L / 400.0
    x, w = composite_gauss(pts, hmax)
    wm = w * beam.mass(x)
    return (new.shape(x) * wm) @ old.shape(x).T
