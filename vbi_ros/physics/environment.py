"""Temperature and its effect on the bridge's stiffness and frequencies (issue 15).

Building block, not yet wired into scenarios or the simulation. numpy/scipy only. Time ``t`` in s
from the start of the run; temperatures in deg C; moduli in Pa.

Temperature models
------------------
:class:`TemperatureModel`: ``T(t) = T_mean + A_d cos(2 pi (h(t) - h_peak)/24)
+ A_y cos(2 pi (d(t) - d_peak)/365.25) + X(t)`` with ``h`` the hour of the day, ``d`` the day of
the year, and ``X`` a stationary Ornstein-Uhlenbeck process of standard deviation ``noise_std``
and correlation time ``tau`` (autocorrelation ``exp(-|dt|/tau)``). ``X`` is sampled *exactly*
(``X_{k+1} = a X_k + noise_std sqrt(1 - a^2) e_k``, ``a = exp(-dt_knot/tau)``, no
discretisation error) on a fixed grid of knots every ``knot_interval`` s, and interpolated
linearly between knots. The knots are generated block by block, block ``b`` from its own
``SeedSequence(seed, spawn_key=(1, b))`` (the stationary start from ``(0,)``), so the series
at a time depends only on the seed and the time, never on how it is queried (window sizes,
sampling rate): a query gives the same bits alone or in any batch. The linear interpolation is the only approximation: below the knot
interval the series is smooth (a structure's temperature has no sub-minute roughness).

:class:`TemperatureTable`: measured ``(time, temperature)`` points, validated (finite, strictly
increasing time, no gap above ``max_gap``), interpolated linearly; queries outside the table are
errors.

Modulus and frequencies
-----------------------
``E(T) = E_ref (1 + k_E (T - T_ref))`` (:func:`modulus_ratio`). Every natural frequency of the
beam then scales as ``sqrt(E(T)/E_ref)`` exactly, cracked or not (:func:`scale_modes`):

*Proof.* A mode solves ``(EI w'')'' = omega^2 m w`` on each member with continuity of ``w``,
``EI w''`` and ``(EI w'')'`` at joints, pinned/fixed support conditions (``w = 0``, and
``w' = 0`` or ``EI w'' = 0``), and at a crack the slope jump ``w'(x+) - w'(x-) = lambda w''(x)``
(the rotational spring ``EI(x_c)/lambda`` carries the moment ``EI w''``). Replacing ``EI`` by
``r EI`` (every piece; ``r = E(T)/E_ref``) and ``omega^2`` by ``r omega^2`` multiplies both sides
of the field equation by ``r``; the support and continuity conditions are homogeneous in ``EI``;
the crack condition does not contain ``EI`` at all because ``lambda = 5.346 h f(a/h)`` is a
length fixed by the geometry (depth ``a``, height ``h``). So the same ``w`` (same mass
normalisation, ``m`` unchanged) is a mode with ``omega' = sqrt(r) omega``, and the root count is
unchanged, so the k-th mode maps to the k-th. Not exact with *spring supports* whose stiffness
does not follow ``E`` (bearings): :func:`scale_beam` keeps them unless ``scale_springs=True``.

Default coefficients (:data:`K_E`, 1/K; assumptions drawn from the literature, check them against
your structure):

* concrete ``-3.0e-3`` 1/K. Xia, Hao, Zanardo & Deeks (2006, *Eng. Struct.* 28(3), 441-452)
  measured the frequencies of an RC slab falling by about 0.13-0.23 % per K; with ``f ~ sqrt(E)``
  that is ``k_E ~ -0.26 ... -0.46 %/K`` if all of it is the modulus; -0.3 %/K is taken here.
  Peeters & De Roeck (2001, *Earthq. Eng. Struct. Dyn.* 30(2), 149-171, the Z24 bridge) found
  the frequencies linear in temperature above 0 deg C and rising steeply below it (frozen
  asphalt and supports): that freezing branch is *not* modelled.
* steel ``-3.0e-4`` 1/K: the slope of tabulated E(T) for carbon steel between about 20 and
  100 deg C (ASME Boiler and Pressure Vessel Code, Section II Part D, Table TM-1, as recalled:
  about -2.4 % from 21 to 93 deg C); rounded.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from vbi_ros.errors import InputError
from vbi_ros.physics._numeric import finite as _finite
from vbi_ros.physics._numeric import positive as _positive
from vbi_ros.physics._numeric import read_csv_pairs
from vbi_ros.physics.beam import Beam, HaunchPiece, Piece, Support, TabulatedPiece, UniformPiece
from vbi_ros.physics.modal_basis import ModalBasis

__all__ = ["K_E", "T_REF", "modulus_ratio", "frequency_ratio", "scale_modes", "scale_beam",
           "TemperatureModel", "TemperatureTable", "load_temperature_csv"]

#: default temperature coefficients of Young's modulus, 1/K (see the module docstring)
K_E = {"concrete": -3.0e-3, "steel": -3.0e-4}
#: default reference temperature (deg C) at which the bridge's stated E holds
T_REF = 20.0

_DAY = 86400.0
_YEAR_DAYS = 365.25




def modulus_ratio(T, k_E: float = K_E["concrete"], T_ref: float = T_REF) -> np.ndarray | float:
    """``E(T)/E_ref = 1 + k_E (T - T_ref)``.

    Args:
        T: temperature(s), deg C.
        k_E: temperature coefficient of E, 1/K (:data:`K_E`).
        T_ref: reference temperature, deg C.

    Raises:
        ValueError: a non-finite input, or a ratio <= 0 (the linear law outside its range).
    """
    k, tr = _finite("k_E (1/K)", k_E), _finite("T_ref (deg C)", T_ref)
    T = np.asarray(T, dtype=float)
    if np.any(~np.isfinite(T)):
        raise InputError("temperatures must be finite (deg C)")
    r = 1.0 + k * (T - tr)
    if np.any(r <= 0):
        raise InputError(f"E(T)/E_ref = 1 + k_E (T - T_ref) must stay > 0; k_E = {k:g} 1/K "
                         f"gives {float(np.min(r)):g} at T = {float(T.flat[np.argmin(r)]):g} deg C")
    return float(r) if r.ndim == 0 else r


def frequency_ratio(T, k_E: float = K_E["concrete"], T_ref: float = T_REF):
    """``omega(T)/omega_ref = sqrt(E(T)/E_ref)`` (see :func:`modulus_ratio`)."""
    return np.sqrt(modulus_ratio(T, k_E, T_ref))


class _ScaledModes(ModalBasis):
    def __init__(self, base: ModalBasis, ratio: float):
        self.base = base
        self.ratio = ratio
        self.omega = base.omega * math.sqrt(ratio)
        self.length = base.length

    def shape(self, x, deriv=0):
        return self.base.shape(x, deriv)


def scale_modes(modes: ModalBasis, ratio: float) -> ModalBasis:
    """The modes of the same beam with every ``EI`` multiplied by ``ratio`` = E(T)/E_ref:
    ``omega * sqrt(ratio)``, the same mass-normalised shapes (exact, module docstring; not for
    spring supports that keep their stiffness).

    Raises:
        ValueError: ``ratio`` not finite and > 0.
    """
    r = _positive("modulus ratio", ratio)
    if isinstance(modes, _ScaledModes):
        return _ScaledModes(modes.base, modes.ratio * r)
    return _ScaledModes(modes, r)


def scale_beam(beam: Beam, ratio: float, scale_springs: bool = False) -> Beam:
    """``beam`` with Young's modulus (every piece's ``EI``) multiplied by ``ratio``; cracks keep
    their flexibility (m, geometric), masses are unchanged. Spring supports keep their
    stiffness unless ``scale_springs`` (then :func:`scale_modes` of the original is exact).

    Raises:
        ValueError: ``ratio`` not finite and > 0.
    """
    r = _positive("modulus ratio", ratio)
    pieces: list[Piece] = []
    for p in beam.pieces:
        if isinstance(p, UniformPiece):
            pieces.append(replace(p, EI_value=p.EI_value * r))
        elif isinstance(p, (HaunchPiece, TabulatedPiece)):
            pieces.append(replace(p, E=p.E * r))
        else:  # pragma: no cover - a new piece kind must say how its EI scales
            raise ValueError(f"scale_beam: unknown piece kind {type(p).__name__}")
    supports = []
    for s in beam.support_specs:
        if s.kind == "spring" and scale_springs and s.k is not None:
            s = Support(s.x, "spring", s.k * r, None if s.k_rot is None else s.k_rot * r)
        supports.append(s)
    return Beam(pieces, supports, beam.cracks, beam.crack_variant, beam.name)


# --------------------------------------------------------------------------------------
# temperature series
# --------------------------------------------------------------------------------------
_KNOTS_PER_BLOCK = 1024


@dataclass(frozen=True)
class TemperatureModel:
    """Daily (+ optional yearly) sinusoid plus Ornstein-Uhlenbeck noise (module docstring).

    Args:
        mean: mean temperature, deg C.
        daily_amplitude: half the daily swing, K (>= 0).
        daily_peak_hour: clock hour of the daily maximum, [0, 24) (default 15:00).
        yearly_amplitude: half the yearly swing, K (>= 0; 0 = no yearly term).
        yearly_peak_day: day of the year of the yearly maximum, [0, 365.25) (default 200, July).
        noise_std: stationary standard deviation of the noise, K (>= 0; 0 = none).
        correlation_time: OU correlation time ``tau``, s (> 0; default 3 h).
        knot_interval: spacing of the noise knots, s (> 0, <= tau / 10; default 60 s).
        start_hour: clock hour at t = 0; start_day: day of the year at t = 0.
        seed: integer >= 0.

    Raises:
        ValueError: a value out of range (one line naming it).
    """

    mean: float = 12.0
    daily_amplitude: float = 5.0
    daily_peak_hour: float = 15.0
    yearly_amplitude: float = 0.0
    yearly_peak_day: float = 200.0
    noise_std: float = 1.0
    correlation_time: float = 3 * 3600.0
    knot_interval: float = 60.0
    start_hour: float = 0.0
    start_day: float = 0.0
    seed: int = 0
    _cache: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def __post_init__(self):
        for nm in ("mean", "daily_amplitude", "daily_peak_hour", "yearly_amplitude",
                   "yearly_peak_day", "noise_std", "correlation_time", "knot_interval",
                   "start_hour", "start_day"):
            object.__setattr__(self, nm, _finite(f"temperature {nm}", getattr(self, nm)))
        for nm in ("daily_amplitude", "yearly_amplitude", "noise_std"):
            if getattr(self, nm) < 0:
                raise InputError(f"temperature {nm} must be >= 0, got {getattr(self, nm)!r}")
        for nm, hi in (("daily_peak_hour", 24.0), ("start_hour", 24.0),
                       ("yearly_peak_day", _YEAR_DAYS), ("start_day", _YEAR_DAYS)):
            if not 0 <= getattr(self, nm) < hi:
                raise InputError(f"temperature {nm} must be in [0, {hi:g}), got "
                                 f"{getattr(self, nm)!r}")
        if self.correlation_time <= 0:
            raise InputError(f"temperature correlation_time must be > 0 s, got "
                             f"{self.correlation_time!r}")
        if not 0 < self.knot_interval <= self.correlation_time / 10:
            raise InputError(f"temperature knot_interval must be > 0 and <= correlation_time/10 "
                             f"= {self.correlation_time / 10:g} s, got {self.knot_interval!r}")
        if not isinstance(self.seed, (int, np.integer)) or isinstance(self.seed, bool) \
                or self.seed < 0:
            raise InputError(f"temperature seed must be an integer >= 0, got {self.seed!r}")

    def deterministic(self, t) -> np.ndarray:
        """The sinusoids alone at times ``t`` (s), deg C."""
        t = np.asarray(t, dtype=float)
        hours = self.start_hour + t / 3600.0
        T = self.mean + self.daily_amplitude * np.cos(2 * np.pi * (hours - self.daily_peak_hour)
                                                      / 24.0)
        if self.yearly_amplitude:
            days = self.start_day + t / _DAY
            T = T + self.yearly_amplitude * np.cos(2 * np.pi * (days - self.yearly_peak_day)
                                                   / _YEAR_DAYS)
        return T

    # ---- OU knots, block by block ------------------------------------------------------
    def _block(self, b: int) -> np.ndarray:
        """Knot values of block ``b`` (``_KNOTS_PER_BLOCK + 1`` values: its first knot and the
        first knot of the next block), generated forward from block 0 and cached (the last few
        blocks only)."""
        cache = self._cache
        if b in cache:
            return cache[b]
        a = math.exp(-self.knot_interval / self.correlation_time)
        s = self.noise_std * math.sqrt(-math.expm1(-2 * self.knot_interval / self.correlation_time))
        start = max((k for k in cache if k < b), default=None)
        if start is None:
            cache.clear()                                  # going back: regenerate from 0
            g0 = np.random.Generator(np.random.PCG64(np.random.SeedSequence(
                self.seed, spawn_key=(0,))))
            x0 = self.noise_std * g0.standard_normal()    # stationary start
            first = 0
        else:
            x0 = cache[start][-1]
            first = start + 1
        for k in range(first, b + 1):
            e = np.random.Generator(np.random.PCG64(np.random.SeedSequence(
                self.seed, spawn_key=(1, k)))).standard_normal(_KNOTS_PER_BLOCK)
            x = np.empty(_KNOTS_PER_BLOCK + 1)
            x[0] = x0
            # exact OU transition per knot interval: x[i+1] = a x[i] + s e[i]
            from scipy.signal import lfilter  # lazy: importing the module stays light
            x[1:] = lfilter([s], [1.0, -a], e, zi=[a * x0])[0]
            cache[k] = x
            x0 = x[-1]
            while len(cache) > 4:
                del cache[min(cache)]
        return cache[b]

    def noise(self, t) -> np.ndarray:
        """The OU noise at times ``t`` (s, >= 0), K: knots interpolated linearly."""
        t = np.asarray(t, dtype=float)
        if np.any(~np.isfinite(t)) or np.any(t < 0):
            raise InputError("temperature times must be finite and >= 0 s")
        if self.noise_std == 0:
            return np.zeros(t.shape)
        u = t / self.knot_interval
        i = np.floor(u).astype(np.int64)
        frac = u - i
        blk, j = np.divmod(i, _KNOTS_PER_BLOCK)
        if blk.size and blk.min() == blk.max():   # one block (a chunk of a run): no sort
            x = self._block(int(blk.flat[0]))
            return np.asarray(x[j] + frac * (x[j + 1] - x[j]), float).reshape(t.shape)
        out = np.empty(t.shape)
        for b in np.unique(blk):
            sel = blk == b
            x = self._block(int(b))
            jj = j[sel]
            out[sel] = x[jj] + frac[sel] * (x[jj + 1] - x[jj])
        return out

    def knots(self, n: int) -> np.ndarray:
        """The first ``n`` noise knots (K), at ``k * knot_interval``."""
        nb = -(-n // _KNOTS_PER_BLOCK)
        return np.concatenate([self._block(b)[:-1] for b in range(nb)])[:n]

    def temperature(self, t) -> np.ndarray:
        """Temperature at times ``t`` (s, >= 0), deg C."""
        return self.deterministic(t) + self.noise(t)


@dataclass(frozen=True)
class TemperatureTable:
    """Measured temperatures: ``times`` (s, strictly increasing, finite), ``values`` (deg C,
    finite), with no gap between points longer than ``max_gap`` (s, default 3600); linear
    interpolation; a query outside ``[times[0], times[-1]]`` is an error.

    Raises:
        ValueError: fewer than 2 points, non-finite values, non-increasing time, a gap.
    """

    times: tuple
    values: tuple
    max_gap: float = 3600.0

    def __post_init__(self):
        t = np.asarray(self.times, dtype=float)
        v = np.asarray(self.values, dtype=float)
        if t.ndim != 1 or t.shape != v.shape or len(t) < 2:
            raise InputError("temperature table: times and values must be 1-D, the same length "
                             f">= 2 (got {t.shape} and {v.shape})")
        bad = np.flatnonzero(~np.isfinite(t) | ~np.isfinite(v))
        if bad.size:
            raise InputError(f"temperature table: row {bad[0]} is not finite "
                             f"(time {t[bad[0]]!r}, value {v[bad[0]]!r})")
        d = np.diff(t)
        nz = np.flatnonzero(d <= 0)
        if nz.size:
            raise InputError(f"temperature table: time must increase strictly; row {nz[0] + 1} "
                             f"(t = {t[nz[0] + 1]:g} s) is not after row {nz[0]} "
                             f"(t = {t[nz[0]]:g} s)")
        gap = _finite("temperature table max_gap (s)", self.max_gap)
        if gap <= 0:
            raise InputError(f"temperature table max_gap must be > 0 s, got {self.max_gap!r}")
        g = np.flatnonzero(d > gap)
        if g.size:
            raise InputError(f"temperature table: gap of {d[g[0]]:g} s between t = {t[g[0]]:g} "
                             f"and {t[g[0] + 1]:g} s exceeds max_gap = {gap:g} s")
        object.__setattr__(self, "times", tuple(t))
        object.__setattr__(self, "values", tuple(v))

    def temperature(self, t) -> np.ndarray:
        """Temperature at times ``t`` (s), deg C (linear interpolation)."""
        t = np.asarray(t, dtype=float)
        lo, hi = self.times[0], self.times[-1]
        if np.any(~np.isfinite(t)) or np.any(t < lo) or np.any(t > hi):
            raise InputError(f"temperature table covers t = {lo:g} to {hi:g} s; asked for "
                             f"{float(np.nanmin(t)):g} to {float(np.nanmax(t)):g} s")
        return np.interp(t, self.times, self.values)


def load_temperature_csv(path, max_gap: float = 3600.0) -> TemperatureTable:
    """A :class:`TemperatureTable` from a CSV of ``time_s, temperature_C`` rows (a header line
    is allowed; ``#`` starts a comment).

    Raises:
        ValueError: unreadable file or rows (naming the file), or a table that fails validation.
    """
    rows = read_csv_pairs(path, "temperature CSV", "time_s, temperature_C")
    if len(rows) < 2:
        raise InputError(f"temperature CSV {path}: needs at least 2 rows of time_s, temperature_C")
    try:
        return TemperatureTable(tuple(r[0] for r in rows), tuple(r[1] for r in rows), max_gap)
    except InputError as e:
        raise InputError(f"temperature CSV {path}: {str(e).removeprefix('temperature table: ')}") \
            from None
