"""Random traffic streams: arrivals per lane, fleet mix, vehicle parameters (issue 15).

Building block, not yet wired into scenarios or :class:`~vbi_ros.sim.simulation.Simulation`.
numpy/scipy only. Times in s from the start of the run, rates in vehicles/hour at the API
(vehicles/s inside), masses kg, speeds m/s, weights N.

Arrival process of a lane (:class:`Lane`)
----------------------------------------
Headway model: *shifted (displaced) exponential*. After a vehicle enters at ``t_k`` the next
one cannot enter before ``t_k + h_min``; from there the next entry is the first event of a
Poisson process of rate ``lambda'(t) = lambda(t) / (1 - lambda(t) h_min)``. For a constant
rate ``lambda`` the headways are i.i.d. ``h_min + Exp(lambda')`` with mean
``h_min + (1 - lambda h_min)/lambda = 1/lambda``: the flow is exactly ``lambda`` (a renewal
process, no longer Poisson: the counts are under-dispersed, index ``(1 - lambda h_min)^2``
for long windows). With ``h_min = 0`` it is exactly a (non-homogeneous) Poisson process. With a
time-varying ``lambda(t)`` and ``h_min > 0`` the flow equals ``lambda(t)`` to first order in
``h_min * (dlambda/dt) / lambda`` (the rate changes little over a headway). ``h_min`` is a
lane capacity: ``lambda_max * h_min < 1`` is required (h_min = 2 s -> 1800 veh/h).

Non-homogeneous rates are simulated exactly by thinning (Lewis & Shedler 1979): candidate
events of a homogeneous process of rate ``lambda'_max``, each kept with probability
``lambda'(t)/lambda'_max``. Every candidate consumes exactly two uniforms of the lane's own
arrival stream (gap and acceptance), drawn in fixed blocks, so the arrival sequence depends only
on the seed: asking for arrivals in windows of any size gives the same vehicles bit for bit.
Vehicle properties come from a second, separate stream: vehicle ``j`` of a lane uses row ``j``
of its own block of uniforms (:data:`DRAWS_PER_VEHICLE` of them: template choice, speed, gross
mass, ...), so changing the fleet does not change the arrival times.

Vehicle templates
-----------------
:class:`CarTemplate` gives :class:`~vbi_ros.physics.vehicles.SprungMass` constructor keywords
(a whole car on one contact: body on suspension, unsprung mass on a tyre spring),
:class:`TruckTemplate` :class:`~vbi_ros.physics.vehicles.Truck7DOF` keywords: the seed's truck
with every mass, inertia, spring and damper scaled by ``s = gross_mass / gross_ref``. Scaling
M, C and K by the same ``s`` leaves every natural frequency, damping ratio and static
deflection of the truck unchanged (the eigenproblem ``(K - w^2 M) v = 0`` and ``K y = g_v``
are homogeneous in ``s``) while the axle loads scale by ``s``.
"""
from __future__ import annotations

import bisect
import inspect
import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
from scipy import special, stats

from vbi_ros.errors import InputError
from vbi_ros.physics._numeric import finite as _finite
from vbi_ros.physics.vehicles import G, Truck7DOF

__all__ = ["Fixed", "Normal", "LogNormal", "Uniform", "CarTemplate", "TruckTemplate", "Fleet",
           "RateProfile", "Lane", "Arrival", "TrafficStream", "DRAWS_PER_VEHICLE",
           "TRUCK_REFERENCE_GROSS_MASS"]

#: uniforms reserved per vehicle in the property stream (template choice + parameters)
DRAWS_PER_VEHICLE = 8
#: uniforms per block of the arrival stream (internal; fixed so streams do not depend on it)
_BLOCK = 1024
_SECONDS_PER_HOUR = 3600.0
_DAY = 86400.0




def _positive(name: str, value, allow_zero: bool = False) -> float:
    v = _finite(name, value)
    if v < 0 or (v == 0 and not allow_zero):
        raise InputError(f"{name} must be {'>= 0' if allow_zero else '> 0'}, got {value!r}")
    return v


# --------------------------------------------------------------------------------------
# parameter distributions: all sampled by inverse CDF from one uniform each
# --------------------------------------------------------------------------------------
class _Dist:
    """A scalar distribution, optionally truncated to ``[low, high]``, sampled from uniforms by
    the inverse CDF (one uniform per value, so draws stay aligned whatever the distribution).

    Subclasses raise InputError (one line) for non-finite or out-of-range parameters,
    ``low >= high``, or a truncation interval holding no probability.
    """

    low: float | None
    high: float | None

    def _frozen(self):
        raise NotImplementedError

    def _check_bounds(self, label: str):
        lo = -math.inf if self.low is None else _finite(f"{label} low", self.low)
        hi = math.inf if self.high is None else _finite(f"{label} high", self.high)
        if not lo < hi:
            raise InputError(f"{label}: low must be < high, got low={self.low!r}, high={self.high!r}")
        fr = self._frozen()
        if not fr.cdf(hi) - fr.cdf(lo) > 1e-12:
            raise InputError(f"{label}: the truncation [{lo:g}, {hi:g}] holds no probability")
        return lo, hi

    @cached_property
    def _cdf_bounds(self) -> tuple[float, float, float, float]:
        fr = self._frozen()
        lo = -math.inf if self.low is None else self.low
        hi = math.inf if self.high is None else self.high
        return lo, hi, float(fr.cdf(lo)), float(fr.cdf(hi))

    def _ppf(self, p):
        return self._frozen().ppf(p)

    def from_uniform(self, u) -> np.ndarray:
        """Values for uniforms ``u`` in (0, 1): ``F^-1(F(low) + u (F(high) - F(low)))``."""
        lo, hi, a, b = self._cdf_bounds
        x = self._ppf(a + np.asarray(u, dtype=float) * (b - a))
        return np.clip(x, lo, hi)

    def sample(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """``n`` values drawn with ``rng``."""
        return self.from_uniform(rng.random(n))

    @property
    def mean(self) -> float:
        """Mean of the (truncated) distribution, exact."""
        raise NotImplementedError

    @property
    def second_moment(self) -> float:
        """E[X^2] of the (truncated) distribution (numerical quadrature)."""
        fr = self._frozen()
        lo = -np.inf if self.low is None else self.low
        hi = np.inf if self.high is None else self.high
        return float(fr.expect(lambda x: x * x, lb=lo, ub=hi, conditional=True))


@dataclass(frozen=True)
class Fixed(_Dist):
    """A constant ``value``."""

    value: float
    low: float | None = field(default=None, init=False)
    high: float | None = field(default=None, init=False)

    def __post_init__(self):
        object.__setattr__(self, "value", _finite("fixed value", self.value))

    def from_uniform(self, u):
        return np.full(np.shape(u), self.value)

    @property
    def mean(self):
        return self.value

    @property
    def second_moment(self):
        return self.value**2


@dataclass(frozen=True)
class Normal(_Dist):
    """Normal(``mu``, ``std``) truncated to ``[low, high]`` (either may be None)."""

    mu: float
    std: float
    low: float | None = None
    high: float | None = None

    def __post_init__(self):
        object.__setattr__(self, "mu", _finite("normal mean", self.mu))
        object.__setattr__(self, "std", _positive("normal std", self.std))
        self._check_bounds("normal distribution")

    def _frozen(self):
        return stats.norm(self.mu, self.std)

    def _ppf(self, p):
        return self.mu + self.std * special.ndtri(p)

    @property
    def mean(self):
        lo = -np.inf if self.low is None else (self.low - self.mu) / self.std
        hi = np.inf if self.high is None else (self.high - self.mu) / self.std
        return float(stats.truncnorm.mean(lo, hi, loc=self.mu, scale=self.std))


@dataclass(frozen=True)
class LogNormal(_Dist):
    """Log-normal with the given ``mean`` and ``std`` of the *untruncated* variable (its own
    units), truncated to ``[low, high]``: ``ln X ~ N(mu, s^2)``, ``s^2 = ln(1 + (std/mean)^2)``,
    ``mu = ln(mean) - s^2/2``."""

    mu_x: float
    std: float
    low: float | None = None
    high: float | None = None

    def __post_init__(self):
        object.__setattr__(self, "mu_x", _positive("lognormal mean", self.mu_x))
        object.__setattr__(self, "std", _positive("lognormal std", self.std))
        if self.low is not None and self.low < 0:
            raise InputError(f"lognormal distribution: low must be >= 0, got {self.low!r}")
        self._check_bounds("lognormal distribution")

    @property
    def sigma_ln(self) -> float:
        return math.sqrt(math.log1p((self.std / self.mu_x) ** 2))

    @property
    def mu_ln(self) -> float:
        return math.log(self.mu_x) - 0.5 * self.sigma_ln**2

    def _frozen(self):
        return stats.lognorm(self.sigma_ln, scale=math.exp(self.mu_ln))

    def _ppf(self, p):
        return np.exp(self.mu_ln + self.sigma_ln * special.ndtri(p))

    @property
    def mean(self):
        # E[X | a < X < b] = e^{mu + s^2/2} [Phi(B - s) - Phi(A - s)] / [Phi(B) - Phi(A)]
        s, m = self.sigma_ln, self.mu_ln
        A = -np.inf if not self.low else (math.log(self.low) - m) / s
        B = np.inf if self.high is None else (math.log(self.high) - m) / s
        num = special.ndtr(B - s) - special.ndtr(A - s)
        den = special.ndtr(B) - special.ndtr(A)
        return float(math.exp(m + 0.5 * s * s) * num / den)


@dataclass(frozen=True)
class Uniform(_Dist):
    """Uniform on ``[low, high]``."""

    low: float
    high: float

    def __post_init__(self):
        object.__setattr__(self, "low", _finite("uniform low", self.low))
        object.__setattr__(self, "high", _finite("uniform high", self.high))
        if not self.low < self.high:
            raise InputError(f"uniform distribution: low must be < high, got {self.low!r}, "
                             f"{self.high!r}")

    def _frozen(self):
        return stats.uniform(self.low, self.high - self.low)

    def from_uniform(self, u):
        return self.low + np.asarray(u, dtype=float) * (self.high - self.low)

    @property
    def mean(self):
        return 0.5 * (self.low + self.high)

    @property
    def second_moment(self):
        return (self.low**2 + self.low * self.high + self.high**2) / 3.0


# --------------------------------------------------------------------------------------
# vehicle templates
# --------------------------------------------------------------------------------------
def _truck_reference_gross() -> float:
    t = Truck7DOF()
    return float(t.params["m_body"] + t.params["m_axle_front"] + t.params["m_axle_rear"])


#: gross mass of the default (seed Table 3) truck, kg: body + both axles = 26 332 kg
TRUCK_REFERENCE_GROSS_MASS = _truck_reference_gross()

#: Truck7DOF keywords scaled with the gross mass (masses, inertias, springs, dampers)
_TRUCK_SCALED = ("m_body", "I_pitch", "I_roll", "m_axle_front", "m_axle_rear",
                 "I_roll_axle_front", "I_roll_axle_rear", "k_susp_front", "c_susp_front",
                 "k_susp_rear", "c_susp_rear", "k_tyre_front", "k_tyre_rear", "c_tyre_front",
                 "c_tyre_rear")


@dataclass(frozen=True)
class CarTemplate:
    """A car as a 2-DOF quarter car carrying the whole car on one contact
    (:class:`~vbi_ros.physics.vehicles.SprungMass` with ``m_unsprung`` and ``k_tyre``).

    Args:
        gross_mass: distribution of the total mass (kg).
        speed: distribution of the speed (m/s).
        unsprung_fraction: share of the mass below the suspension (wheels, axles).
        body_frequency: body bounce frequency on a rigid tyre (Hz); ``k_s = m_b (2 pi f)^2``.
        body_damping_ratio: suspension damping ratio; ``c_s = 2 zeta sqrt(k_s m_b)``.
        tyre_stiffness_per_kg: tyre stiffness per kg of gross mass (N/m/kg); with the default
            550 N/m/kg a 1 450 kg car has 0.8 MN/m (four ~0.2 MN/m tyres) and a wheel-hop
            frequency near 11 Hz.

    Defaults (assumptions, typical passenger cars: Cebon 1999, *Handbook of Vehicle-Road
    Interaction*; Gillespie 1992): 1 450 kg mean, body 1.2 Hz, damping ratio 0.3, 12 % unsprung.
    """

    name: str = "car"
    gross_mass: _Dist = LogNormal(1450.0, 300.0, low=800.0, high=3500.0)
    speed: _Dist = Normal(25.0, 3.0, low=15.0, high=36.0)
    unsprung_fraction: float = 0.12
    body_frequency: float = 1.2
    body_damping_ratio: float = 0.3
    tyre_stiffness_per_kg: float = 550.0
    kind: str = field(default="sprung_mass", init=False)

    def __post_init__(self):
        if not 0 < self.unsprung_fraction < 1:
            raise InputError(f"car template {self.name!r}: unsprung_fraction must be in (0, 1), "
                             f"got {self.unsprung_fraction!r}")
        _positive(f"car template {self.name!r}: body_frequency (Hz)", self.body_frequency)
        _positive(f"car template {self.name!r}: body_damping_ratio", self.body_damping_ratio,
                  allow_zero=True)
        _positive(f"car template {self.name!r}: tyre_stiffness_per_kg (N/m/kg)",
                  self.tyre_stiffness_per_kg)
        _check_mass_speed(self)

    def params(self, gross_mass: float) -> dict:
        """:class:`SprungMass` keywords for a car of ``gross_mass`` kg."""
        m_u = self.unsprung_fraction * gross_mass
        m_b = gross_mass - m_u
        k_s = m_b * (2.0 * math.pi * self.body_frequency) ** 2
        return {"m_body": m_b, "k_s": k_s, "c_s": 2.0 * self.body_damping_ratio * math.sqrt(k_s * m_b),
                "m_unsprung": m_u, "k_tyre": self.tyre_stiffness_per_kg * gross_mass, "c_tyre": 0.0}

    def sample(self, u: np.ndarray) -> tuple[float, float, dict]:
        """(speed m/s, gross mass kg, SprungMass keywords) from uniforms ``u[0:2]``."""
        v = float(self.speed.from_uniform(u[0]))
        m = float(self.gross_mass.from_uniform(u[1]))
        return v, m, self.params(m)


@dataclass(frozen=True)
class TruckTemplate:
    """A two-axle truck (:class:`~vbi_ros.physics.vehicles.Truck7DOF`): the seed's Table 3 truck
    (``base`` keywords override its defaults) with masses, inertias, springs and dampers scaled by
    ``gross_mass / gross_ref`` (frequencies, damping ratios and static deflections unchanged).

    Args:
        gross_mass: distribution of the total mass (kg). Default: normal, mean = the seed's truck
            (26 332 kg), std 4 000 kg, truncated to [12 000, 32 000] kg (assumption: a loaded
            2-axle rigid truck; the upper bound is far above EU 2-axle limits of 18 t on purpose:
            it keeps the seed's truck as the mean).
        speed: distribution of the speed (m/s). Default normal 22 m/s, std 2.5, in [12, 30].
        base: Truck7DOF keywords (unscaled values) replacing its defaults.
    """

    name: str = "truck"
    gross_mass: _Dist = Normal(26332.0, 4000.0, low=12000.0, high=32000.0)
    speed: _Dist = Normal(22.0, 2.5, low=12.0, high=30.0)
    base: tuple = ()
    kind: str = field(default="truck7dof", init=False)

    def __post_init__(self):
        object.__setattr__(self, "base", tuple(sorted(dict(self.base).items())))
        unknown = set(dict(self.base)) - set(inspect.signature(Truck7DOF).parameters)
        if unknown:
            raise InputError(f"truck template {self.name!r}: unknown Truck7DOF keywords "
                             f"{sorted(unknown)}")
        _check_mass_speed(self)

    @cached_property
    def _reference(self) -> tuple[dict, float]:
        p = dict(Truck7DOF(**dict(self.base)).params)
        return p, float(p["m_body"] + p["m_axle_front"] + p["m_axle_rear"])

    def params(self, gross_mass: float) -> dict:
        """:class:`Truck7DOF` keywords for a truck of ``gross_mass`` kg."""
        p, ref = self._reference
        s = gross_mass / ref
        return {k: (p[k] * s if k in _TRUCK_SCALED else p[k]) for k in p}

    def sample(self, u: np.ndarray) -> tuple[float, float, dict]:
        """(speed m/s, gross mass kg, Truck7DOF keywords) from uniforms ``u[0:2]``."""
        v = float(self.speed.from_uniform(u[0]))
        m = float(self.gross_mass.from_uniform(u[1]))
        return v, m, self.params(m)


def _check_mass_speed(t):
    lo_m = t.gross_mass.low if t.gross_mass.low is not None else (
        t.gross_mass.value if isinstance(t.gross_mass, Fixed) else None)
    if isinstance(t.gross_mass, Normal) and (lo_m is None or lo_m <= 0):
        raise InputError(f"template {t.name!r}: a normal gross mass needs low > 0 (kg)")
    if lo_m is not None and lo_m <= 0:
        raise InputError(f"template {t.name!r}: gross mass must be > 0 kg, got low={lo_m!r}")
    lo_v = t.speed.low if t.speed.low is not None else (
        t.speed.value if isinstance(t.speed, Fixed) else None)
    if isinstance(t.speed, LogNormal) and lo_v is None:
        return                                     # positive by construction
    if lo_v is None or lo_v <= 0:
        raise InputError(f"template {t.name!r}: speeds must be > 0 m/s: give the speed "
                         f"distribution low > 0 (got {lo_v!r})")


@dataclass(frozen=True)
class Fleet:
    """A mix of templates with ``weights`` (relative frequencies, >= 0, sum > 0).

    Raises:
        ValueError: no templates, a weight count that differs, a negative or non-finite
            weight, weights summing to zero, duplicate template names.
    """

    templates: tuple
    weights: tuple

    def __post_init__(self):
        t, w = tuple(self.templates), tuple(float(x) for x in self.weights)
        if not t or len(t) != len(w):
            raise InputError(f"fleet: give one weight per template ({len(t)} templates, "
                             f"{len(w)} weights)")
        if any(not math.isfinite(x) or x < 0 for x in w):
            raise InputError(f"fleet: weights must be finite and >= 0, got {list(w)}")
        if sum(w) <= 0:
            raise InputError("fleet: the weights sum to zero; give at least one weight > 0")
        names = [x.name for x in t]
        if len(set(names)) != len(names):
            raise InputError(f"fleet: template names must be unique, got {names}")
        object.__setattr__(self, "templates", t)
        object.__setattr__(self, "weights", w)

    @property
    def probabilities(self) -> np.ndarray:
        w = np.asarray(self.weights)
        return w / w.sum()

    def mean_gross_mass(self) -> float:
        """E[gross mass] over the mix (kg), exact from the distributions."""
        return float(sum(p * t.gross_mass.mean for p, t in zip(self.probabilities, self.templates)))

    def mean_weight(self) -> float:
        """E[static weight] = g E[gross mass] (N)."""
        return G * self.mean_gross_mass()

    def second_moment_weight(self) -> float:
        """E[W^2] (N^2) over the mix."""
        return float(G**2 * sum(p * t.gross_mass.second_moment
                                for p, t in zip(self.probabilities, self.templates)))

    @cached_property
    def _cumulative(self) -> list[float]:
        return [float(c) for c in np.cumsum(self.probabilities)]

    def choose(self, u: float) -> int:
        """Template index for a uniform ``u``: the first with cumulative probability > u."""
        c = self._cumulative
        return min(bisect.bisect_right(c, u), len(c) - 1)


# --------------------------------------------------------------------------------------
# rates
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class RateProfile:
    """Arrival rate over the day (vehicles/hour), repeating every 24 h.

    Exactly one of:
        rate: a constant rate;
        hourly: 24 values, hour ``h`` (h:00 to h+1:00) has ``hourly[h]`` (a step function);
        table: ``(hour, rate)`` pairs, hours in [0, 24) strictly increasing, interpolated
            linearly and periodically (the last point joins the first at +24 h).
    ``start_hour``: clock time (h, [0, 24)) at t = 0.

    Raises:
        ValueError: not exactly one of the three, a rate <= 0, a profile that is not 24 finite
            values >= 0 (not all 0), table hours outside [0, 24) or not increasing.
    """

    rate: float | None = None
    hourly: tuple | None = None
    table: tuple | None = None
    start_hour: float = 0.0

    def __post_init__(self):
        given = [x is not None for x in (self.rate, self.hourly, self.table)]
        if sum(given) != 1:
            raise InputError("rate profile: give exactly one of rate, hourly (24 values), table "
                             "((hour, rate) pairs)")
        sh = _finite("start_hour", self.start_hour)
        if not 0 <= sh < 24:
            raise InputError(f"start_hour must be in [0, 24), got {self.start_hour!r}")
        if self.rate is not None:
            _positive("rate (vehicles/hour)", self.rate)
        if self.hourly is not None:
            h = np.asarray(self.hourly, dtype=float)
            if h.shape != (24,):
                raise InputError(f"hourly profile: give 24 values (vehicles/hour), got {h.size}")
            if np.any(~np.isfinite(h)) or np.any(h < 0) or h.sum() <= 0:
                raise InputError("hourly profile: rates must be finite, >= 0 and not all 0 "
                                 "(vehicles/hour)")
            object.__setattr__(self, "hourly", tuple(h))
        if self.table is not None:
            tb = np.asarray(self.table, dtype=float)
            if tb.ndim != 2 or tb.shape[1] != 2 or len(tb) < 1:
                raise InputError("rate table: give (hour, rate) pairs")
            hrs, r = tb[:, 0], tb[:, 1]
            if np.any(~np.isfinite(tb)) or np.any(hrs < 0) or np.any(hrs >= 24):
                raise InputError("rate table: hours must be finite and in [0, 24)")
            if np.any(np.diff(hrs) <= 0):
                raise InputError("rate table: hours must increase strictly")
            if np.any(r < 0) or r.sum() <= 0:
                raise InputError("rate table: rates must be >= 0 and not all 0 (vehicles/hour)")
            object.__setattr__(self, "table", tuple(map(tuple, tb)))

    def per_hour(self, t) -> np.ndarray:
        """Rate (vehicles/hour) at times ``t`` (s)."""
        t = np.asarray(t, dtype=float)
        hod = np.mod(self.start_hour + t / _SECONDS_PER_HOUR, 24.0)
        if self.rate is not None:
            return np.full(t.shape, float(self.rate))
        if self.hourly is not None:
            return np.asarray(self.hourly)[np.minimum(hod.astype(int), 23)]
        tb = np.asarray(self.table)
        hx = np.concatenate([tb[:, 0], [tb[0, 0] + 24.0]])
        rx = np.concatenate([tb[:, 1], [tb[0, 1]]])
        hq = np.where(hod < hx[0], hod + 24.0, hod)
        return np.interp(hq, hx, rx)

    def at(self, t: float) -> float:
        """Rate (vehicles/hour) at one time ``t`` (s); the same values as :meth:`per_hour`."""
        if self.rate is not None:
            return float(self.rate)
        hod = (self.start_hour + t / _SECONDS_PER_HOUR) % 24.0
        if self.hourly is not None:
            return self.hourly[min(int(hod), 23)]
        hx, rx = self._periodic_table
        if hod < hx[0]:
            hod += 24.0
        i = min(bisect.bisect_right(hx, hod) - 1, len(hx) - 2)
        return rx[i] + (rx[i + 1] - rx[i]) * (hod - hx[i]) / (hx[i + 1] - hx[i])

    @cached_property
    def _periodic_table(self) -> tuple[list, list]:
        tb = self.table or ()
        hx = [h for h, _ in tb] + [tb[0][0] + 24.0]
        rx = [r for _, r in tb] + [tb[0][1]]
        return hx, rx

    @property
    def max_per_hour(self) -> float:
        if self.rate is not None:
            return float(self.rate)
        if self.hourly is not None:
            return float(max(self.hourly))
        return float(max(r for _, r in self.table or ()))

    def expected_count(self, t0: float, t1: float) -> float:
        """Expected number of Poisson arrivals in [t0, t1] (s): the integral of the rate
        (piecewise-exact quadrature over hour boundaries / table knots)."""
        if t1 <= t0:
            return 0.0
        # break points of the rate (every hour boundary and table knot, in run time)
        knots_h = np.arange(24.0) if self.table is None else np.asarray(self.table)[:, 0]
        d0 = math.floor((self.start_hour + t0 / 3600.0) / 24.0) - 1
        d1 = math.ceil((self.start_hour + t1 / 3600.0) / 24.0) + 1
        ks = ((np.arange(d0, d1 + 1)[:, None] * 24.0 + knots_h[None, :]).ravel()
              - self.start_hour) * 3600.0
        edges = np.unique(np.concatenate([[t0, t1], ks[(ks > t0) & (ks < t1)]]))
        a, b = edges[:-1], edges[1:]
        if self.table is None:   # constant per piece: midpoint value
            r = self.per_hour(0.5 * (a + b))
        else:                    # linear per piece: trapezoid is exact
            r = 0.5 * (self.per_hour(a) + self.per_hour(b))
        return float(np.sum(r * (b - a)) / _SECONDS_PER_HOUR)


# --------------------------------------------------------------------------------------
# lanes and the stream
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Lane:
    """One lane: its travel ``direction`` (+1: x increasing, -1), ``rate`` profile, ``fleet``
    and minimum headway ``min_headway`` (s, >= 0; see the module docstring for its effect).

    ``no_overtaking`` (m, optional): vehicles of the lane do not interact in the model, so a fast
    one could drive through a slow one ahead. With a distance ``D`` (deck + approach + run-out),
    a vehicle's drawn speed is capped so that its time gap to the one ahead is still at least
    ``min_headway`` after ``D`` m: ``v <= D / (t_ahead + D / v_ahead + min_headway - t)``
    (gaps vary linearly along the road, so the gap then holds everywhere in between). Since the
    entry gap is already >= ``min_headway``, the cap is never below the speed of the vehicle
    ahead, so speeds stay inside the distribution's bounds; but the distribution changes
    (slower followers, platoons). ``None`` (default) leaves the drawn speeds alone.

    Raises:
        ValueError: an empty name, a direction other than +-1, a negative headway, a peak
            rate at or above the capacity ``3600 / min_headway`` veh/h, ``no_overtaking <= 0``.
    """

    name: str
    direction: int
    rate: RateProfile
    fleet: Fleet
    min_headway: float = 0.0
    no_overtaking: float | None = None

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name:
            raise InputError(f"lane name must be a non-empty string, got {self.name!r}")
        if self.direction not in (1, -1):
            raise InputError(f"lane {self.name!r}: direction must be +1 or -1, got {self.direction!r}")
        h = _positive(f"lane {self.name!r}: min_headway (s)", self.min_headway, allow_zero=True)
        if self.no_overtaking is not None:
            _positive(f"lane {self.name!r}: no_overtaking distance (m)", self.no_overtaking)
        if self.rate.max_per_hour / _SECONDS_PER_HOUR * h >= 1.0:
            raise InputError(f"lane {self.name!r}: peak rate {self.rate.max_per_hour:g} veh/h "
                             f"reaches the capacity 3600/min_headway = {3600 / h:g} veh/h; lower "
                             f"the rate or min_headway ({h:g} s)")

    def effective_rate(self, t) -> np.ndarray:
        """Rate (vehicles/s) of the exponential part of the headway, ``lambda/(1 - lambda h)``."""
        lam = self.rate.per_hour(t) / _SECONDS_PER_HOUR
        return lam / (1.0 - lam * self.min_headway)


@dataclass(frozen=True)
class Arrival:
    """One vehicle of the stream. ``time``: s, when its front-most wheel reaches the entry end of
    the deck (the ``entry_time`` of :class:`~vbi_ros.physics.solver.VehicleRun`); ``kind``:
    ``"sprung_mass"`` or ``"truck7dof"``; ``params``: the model's constructor keywords."""

    time: float
    lane: str
    direction: int
    index: int
    template: str
    kind: str
    speed: float
    gross_mass: float
    params: dict

    @property
    def weight(self) -> float:
        """Static weight (N)."""
        return G * self.gross_mass


class _LaneStream:
    """Sequential arrival generator of one lane (thinning; two uniforms per candidate)."""

    def __init__(self, lane: Lane, seed_seq: np.random.SeedSequence):
        self.lane = lane
        ss_arr, ss_prop = seed_seq.spawn(2)
        self._arr = np.random.Generator(np.random.PCG64(ss_arr))
        self._prop = np.random.Generator(np.random.PCG64(ss_prop))
        self._u = np.empty((0, 2))
        self._i = 0
        lam = lane.rate.max_per_hour / _SECONDS_PER_HOUR
        self._lam_max = lam / (1.0 - lam * lane.min_headway)
        self._t = 0.0          # time the exponential clock runs from
        self._n = 0            # vehicles emitted
        self._pu = np.empty((0, DRAWS_PER_VEHICLE))
        self._pn0 = 0          # vehicle index of self._pu[0]
        self._ahead: tuple[float, float] | None = None   # (entry time, speed) of the last one
        self.pending: Arrival = self.next()              # the next vehicle, not yet emitted

    def _uniforms(self):
        if self._i >= len(self._u):
            self._u = self._arr.random((_BLOCK, 2))
            self._i = 0
        u = self._u[self._i]
        self._i += 1
        return u

    def _vehicle_uniforms(self, j: int) -> np.ndarray:
        k = j - self._pn0
        if k >= len(self._pu):
            self._pn0 += len(self._pu)
            self._pu = self._prop.random((_BLOCK // 8, DRAWS_PER_VEHICLE))
            k = j - self._pn0
        return self._pu[k]

    def next(self) -> Arrival:
        lane = self.lane
        while True:
            u_gap, u_acc = self._uniforms()
            self._t += -math.log1p(-u_gap) / self._lam_max   # Exp(lambda'_max), u in [0, 1)
            lam = lane.rate.at(self._t) / _SECONDS_PER_HOUR
            if u_acc * self._lam_max < lam / (1.0 - lam * lane.min_headway):
                break
        t = self._t
        j = self._n
        self._n += 1
        self._t = t + lane.min_headway
        u = self._vehicle_uniforms(j)
        k = lane.fleet.choose(u[0])
        tpl = lane.fleet.templates[k]
        v, m, params = tpl.sample(u[1:])
        D = lane.no_overtaking
        if D is not None and self._ahead is not None:
            t_a, v_a = self._ahead
            slack = t_a + D / v_a + lane.min_headway - t
            if slack > 0:
                v = min(v, D / slack)
        self._ahead = (t, v)
        return Arrival(t, lane.name, lane.direction, j, tpl.name, tpl.kind, v, m, params)


class TrafficStream:
    """Arrivals of all ``lanes`` in time order, generated window by window.

    Args:
        lanes: the lanes (names unique).
        seed: integer seed. Lane ``k`` uses ``SeedSequence(seed, spawn_key=(k,))``, split into an
            arrival stream and a property stream, so the same seed gives the same vehicles bit
            for bit whatever the windows, and adding a lane at the end leaves the others alone.

    ``window(t0, t1)`` returns the arrivals with ``t0 <= time < t1``; windows must follow each
    other (``t0`` = the previous ``t1``, starting at 0). Memory holds one pending arrival and one
    block of uniforms per lane, whatever the duration. Ties between lanes go to the lower lane
    index.

    Raises:
        ValueError: duplicate lane names, a bad seed, a window that does not follow on.
    """

    def __init__(self, lanes: Sequence[Lane], seed: int = 0):
        lanes = tuple(lanes)
        if not lanes:
            raise InputError("traffic: give at least one lane")
        names = [ln.name for ln in lanes]
        if len(set(names)) != len(names):
            raise InputError(f"traffic: lane names must be unique, got {names}")
        if not isinstance(seed, (int, np.integer)) or isinstance(seed, bool) or seed < 0:
            raise InputError(f"traffic seed must be an integer >= 0, got {seed!r}")
        self.lanes = lanes
        self.seed = int(seed)
        self._streams = [_LaneStream(ln, np.random.SeedSequence(self.seed, spawn_key=(k,)))
                         for k, ln in enumerate(lanes)]
        self._t = 0.0

    def window(self, t0: float, t1: float) -> list[Arrival]:
        """Arrivals with ``t0 <= time < t1`` (s), in time order."""
        if t0 != self._t:
            raise InputError(f"traffic window must start where the last one ended "
                             f"(t0 = {self._t:g} s), got t0 = {t0!r}")
        if not t1 >= t0:
            raise InputError(f"traffic window end must be >= its start, got [{t0!r}, {t1!r}]")
        out: list[Arrival] = []
        while True:
            k = min(range(len(self._streams)), key=lambda i: (self._streams[i].pending.time, i))
            s = self._streams[k]
            if s.pending.time >= t1:
                break
            out.append(s.pending)
            s.pending = s.next()
        self._t = t1
        return out

    def windows(self, duration: float, step: float) -> Iterator[list[Arrival]]:
        """Consecutive windows of ``step`` s from where the stream stands up to ``duration`` s
        (run time; the last window may be shorter)."""
        _positive("traffic window step (s)", step)
        while self._t < duration:
            yield self.window(self._t, min(self._t + step, duration))
