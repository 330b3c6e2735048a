"""Random road (deck surface) roughness: ISO 8608 and paper Table 1 conventions, two wheel
tracks and their centre line, each with the full PSD.

The elevation of one wheel track is the harmonic sum (paper Eq. 32, DESIGN.md)

    r(x) = sum_k sqrt(2 Gd(n_k) dn) cos(2 pi n_k (x - x_min) + theta_k),

with ``n_k = k / P`` (cycle/m), ``dn = 1 / P``, ``P`` the period of the generated profile, the
one-sided displacement PSD ``Gd(n) = Gd(n0) (n / n0)**-2`` for ``n1 <= n <= n2`` (waviness 2,
zero outside) in m^3/cycle, and random phases ``theta_k``.

Conventions (see docs/roughness.md):

* ``"iso8608"`` (default): ``n0 = 0.1`` cycle/m, classes ``A``..``H`` with the ISO 8608 ranges of
  ``Gd(n0)``; the default value in a class is its geometric mean (class B: 64e-6 m^3).
  The paper's names ``very_good``..``very_poor`` are accepted and mean ISO classes ``B``..``F``:
  the paper's Table 1 numbers are exactly ISO 8608's ``Gd(Omega0)`` (``Omega0`` = 1 rad/m,
  m^3/rad) for those classes.
* ``"paper"``: the paper's Table 1 read literally, ``phi(n0)`` in m^3/cycle at
  ``n0 = 1/(2 pi)`` cycle/m (as much of the bridge-vehicle literature uses it). This is 2 pi
  times smoother in PSD than the ISO reading: "good" here is ISO class B, not C.

Elevation ``r`` is positive **up** (z up, REP 103), in m; slope in m/m, curvature in 1/m.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from vbi_ros import _cache
from vbi_ros.errors import InputError

__all__ = ["ISO_N0", "PAPER_N0", "ISO8608_CLASSES", "PAPER_TABLE1_CLASSES", "PAPER_NAME_TO_ISO",
           "CONVENTIONS", "LEVELS", "TRACKS", "DEFAULT_N1", "DEFAULT_N2", "DEFAULT_DX", "class_gd",
           "convert_gd", "iso_class_of", "rms_closed_form", "SmoothRoad", "RoadProfile"]

ISO_N0 = 0.1  # cycle/m, ISO 8608 reference spatial frequency
PAPER_N0 = 1.0 / (2.0 * np.pi)  # cycle/m, the paper's "discontinuity frequency"

# Gd(n0) ranges, m^3/cycle: (lower, geometric mean, upper); None = open end of the scale.
_E6 = 1e-6
ISO8608_CLASSES: dict[str, tuple[float | None, float, float | None]] = {
    "A": (None, 16 * _E6, 32 * _E6),
    "B": (32 * _E6, 64 * _E6, 128 * _E6),
    "C": (128 * _E6, 256 * _E6, 512 * _E6),
    "D": (512 * _E6, 1024 * _E6, 2048 * _E6),
    "E": (2048 * _E6, 4096 * _E6, 8192 * _E6),
    "F": (8192 * _E6, 16384 * _E6, 32768 * _E6),
    "G": (32768 * _E6, 65536 * _E6, 131072 * _E6),
    "H": (131072 * _E6, 262144 * _E6, None),
}
# Paper Table 1 as printed: phi(n0) ranges at n0 = 1/(2 pi); geometric means 4, 16, ... e-6.
PAPER_TABLE1_CLASSES: dict[str, tuple[float | None, float, float | None]] = {
    "very_good": (2 * _E6, 4 * _E6, 8 * _E6),
    "good": (8 * _E6, 16 * _E6, 32 * _E6),
    "average": (32 * _E6, 64 * _E6, 128 * _E6),
    "poor": (128 * _E6, 256 * _E6, 512 * _E6),
    "very_poor": (512 * _E6, 1024 * _E6, 2048 * _E6),
}
# Under "iso8608" the paper's names are the ISO classes they equal (Table 1 = Gd(Omega0)).
PAPER_NAME_TO_ISO = {"very_good": "B", "good": "C", "average": "D", "poor": "E", "very_poor": "F"}

CONVENTIONS = {"iso8608": ISO_N0, "paper": PAPER_N0}
LEVELS = ("lower", "geometric_mean", "upper")
TRACKS = ("left", "right", "center")

#: default cut-offs, cycle/m: 0.01 = ISO 8608:2016 lower limit for on-road vehicles (100 m
#: wavelength, 0.2-0.3 Hz at highway speed, below any body mode); 3.0 = wavelength 0.33 m,
#: about the length of a truck tyre's contact patch, which envelopes shorter waves (ISO 8608
#: note 3); a point-contact tyre model fed shorter waves would over-excite the axles.
DEFAULT_N1 = 0.01
DEFAULT_N2 = 3.0
#: default grid spacing, m (spline curvature error <= 1.2 % of the n2 component, docs)
DEFAULT_DX = 0.02


def _normalise_name(name: str) -> str:
    return str(name).strip().replace(" ", "_").replace("-", "_")


def class_gd(road_class: str, convention: str = "iso8608", level: str = "geometric_mean") -> float:
    """``phi(n0)`` (m^3/cycle) of a named class at the convention's ``n0`` (see module doc)."""
    if convention not in CONVENTIONS:
        raise InputError(f"convention must be one of {sorted(CONVENTIONS)}, got {convention!r}")
    if level not in LEVELS:
        raise InputError(f"level must be one of {list(LEVELS)}, got {level!r}")
    name = _normalise_name(road_class)
    if convention == "iso8608":
        key = PAPER_NAME_TO_ISO.get(name.lower(), name.upper())
        table = ISO8608_CLASSES
        allowed = list(ISO8608_CLASSES) + list(PAPER_NAME_TO_ISO)
    else:
        key = name.lower()
        table = PAPER_TABLE1_CLASSES
        allowed = list(PAPER_TABLE1_CLASSES)
    if key not in table:
        raise InputError(
            f"road class {road_class!r} is not defined in convention {convention!r} "
            f"(allowed: {', '.join(allowed)})")
    value = table[key][LEVELS.index(level)]
    if value is None:
        raise InputError(f"class {road_class!r} has no {level} bound in {convention!r}; "
                         f"use level='geometric_mean'")
    return float(value)


def convert_gd(gd: float, n0_from: float, n0_to: float) -> float:
    """Re-reference a waviness-2 PSD value: ``Gd(n0_to) = Gd(n0_from) (n0_from / n0_to)**2``."""
    if n0_from <= 0 or n0_to <= 0:
        raise InputError("reference spatial frequencies n0 must be > 0 cycle/m")
    return float(gd) * (n0_from / n0_to) ** 2


def iso_class_of(gd_at_0p1: float) -> str:
    """ISO 8608 class letter whose ``Gd(0.1)`` range holds ``gd_at_0p1`` (m^3/cycle)."""
    if not gd_at_0p1 > 0:
        raise InputError(f"Gd(n0) must be > 0 m^3/cycle, got {gd_at_0p1}")
    for letter, (_, _, upper) in ISO8608_CLASSES.items():
        if upper is None or gd_at_0p1 < upper:
            return letter
    return "H"  # pragma: no cover (the loop always returns)


def rms_closed_form(gd_n0: float, n0: float, n1: float, n2: float) -> float:
    """RMS elevation (m) of the band-limited waviness-2 PSD: ``sqrt(Gd n0^2 (1/n1 - 1/n2))``."""
    return float(np.sqrt(gd_n0 * n0 ** 2 * (1.0 / n1 - 1.0 / n2)))


def _seed_to_rng(seed) -> np.random.Generator:
    if isinstance(seed, np.random.Generator):
        return seed
    if isinstance(seed, (np.random.SeedSequence, int, np.integer)) and not isinstance(seed, bool):
        if isinstance(seed, (int, np.integer)) and seed < 0:
            raise InputError(f"seed must be a non-negative int, got {seed}")
        return np.random.default_rng(seed)
    raise InputError(f"seed must be an int >= 0, a numpy SeedSequence or Generator, got {seed!r}")


def _half_width_for_coherence(rho: np.ndarray) -> np.ndarray:
    """Solve ``sin(a)/a = rho`` for ``a`` in [0, pi] (vectorised, to ~1e-15)."""
    rho = np.asarray(rho, dtype=float)
    grid = np.linspace(0.0, np.pi, 4097)
    sinc = np.sinc(grid / np.pi)  # sin(a)/a, decreasing from 1 to 0
    a = np.interp(rho, sinc[::-1], grid[::-1])
    for _ in range(4):  # Newton polish; derivative d/da sin(a)/a = (a cos a - sin a)/a^2
        inner = (a > 1e-6) & (a < np.pi - 1e-12)
        ai = a[inner]
        g = np.sin(ai) / ai - rho[inner]
        dg = (ai * np.cos(ai) - np.sin(ai)) / ai ** 2
        a[inner] = np.clip(ai - g / dg, 0.0, np.pi)
    return a


@dataclass(frozen=True)
class _Spline:
    """Piecewise cubic on a uniform grid: coefficients ``c`` (N, 4), highest power first."""

    c: np.ndarray


class SmoothRoad:
    """A perfectly smooth road: elevation, slope and curvature are zero everywhere."""

    rms = 0.0

    def __init__(self, x_min: float = -np.inf, x_max: float = np.inf):
        self.x_min, self.x_max = float(x_min), float(x_max)

    @staticmethod
    def _zeros(x, track):
        if track not in TRACKS:
            raise InputError(f"track must be one of {list(TRACKS)}, got {track!r}")
        x = np.asarray(x, dtype=float)
        return 0.0 if x.ndim == 0 else np.zeros(x.shape)

    def elevation(self, x, track: str = "center"):
        """Elevation (m, up +): zero."""
        return self._zeros(x, track)

    def slope(self, x, track: str = "center"):
        """Slope dr/dx (m/m): zero."""
        return self._zeros(x, track)

    def curvature(self, x, track: str = "center"):
        """Curvature d2r/dx2 (1/m): zero."""
        return self._zeros(x, track)

    def evaluate(self, x, track: str = "center"):
        """(elevation, slope, curvature) at ``x``: zeros."""
        z = self._zeros(x, track)
        return z, z, z

    def psd(self, n):
        """One-sided PSD (m^3/cycle) at spatial frequency ``n`` (cycle/m): zero."""
        return np.zeros(np.shape(n)) if np.ndim(n) else 0.0


def _even_fast_len(n: int) -> int:
    """The smallest even ``scipy.fft.next_fast_len(m, real=True)`` with m >= n (even: no
    component sits on the Nyquist bin); kept in :mod:`vbi_ros._cache`."""
    def compute():
        from scipy import fft
        m = fft.next_fast_len(n, real=True)
        while m % 2:
            m = fft.next_fast_len(m + 1, real=True)
        return np.array(m)
    k = _cache.key("even_fast_len", _scipy_version(), int(n))
    hit = _cache.load("road", k)
    if hit is None:
        hit = compute()
        _cache.store("road", k, hit)
    return int(hit)


def _track_profile(spec: np.ndarray, n_grid: int, x_grid: np.ndarray):
    """One track: elevations on the closed grid (``irfft`` of ``spec``, first value repeated
    at the end) and the periodic cubic spline's coefficients (4, n_grid) through them.

    The result is a pure function of the inputs and scipy's version, so it is kept in
    :mod:`vbi_ros._cache` under exactly those (a warm run imports neither scipy.fft nor
    scipy.interpolate: ~0.3 s of a start)."""
    k = _cache.key("track_profile", _scipy_version(), np.__version__, int(n_grid),
                   spec.tobytes(), x_grid.tobytes())
    hit = _cache.load_many("road", k)
    if hit is not None and set(hit) == {"z", "coef"}:
        return hit["z"], hit["coef"]
    from scipy import fft
    from scipy.interpolate import CubicSpline
    z = fft.irfft(spec, n=n_grid)
    z = np.append(z, z[0])
    coef = CubicSpline(x_grid, z, bc_type="periodic").c  # (4, N)
    _cache.store_many("road", k, {"z": z, "coef": coef})
    return z, coef


def _scipy_version() -> str:
    import scipy
    return scipy.__version__


class RoadProfile:
    """Seeded random roughness of the left and right wheel tracks and the centre line between
    them over ``[x_min, x_max]`` (m); each has the full target PSD.

    Parameters
    ----------
    road_class : ``"A"``..``"H"`` (ISO 8608) or ``"very_good"``, ``"good"``, ``"average"``,
        ``"poor"``, ``"very_poor"`` (paper Table 1); give this or ``phi0``.
    x_min, x_max : the profile covers this x range (m), approach slabs included.
    convention : ``"iso8608"`` (n0 = 0.1 cycle/m, default) or ``"paper"``
        (n0 = 1/(2 pi) cycle/m, Table 1 values literally, m^3/cycle).
    level : value within the class range: ``"geometric_mean"`` (default), ``"lower"``, ``"upper"``.
    phi0 : explicit ``Gd(n0)`` in m^3/cycle (instead of a class), at ``n0``.
    n0 : reference spatial frequency (cycle/m) of ``phi0``; default: the convention's.
    n1, n2 : cut-off spatial frequencies (cycle/m), default 0.01 and 3.0.
    dx : precompute grid spacing (m), default 0.02; must resolve ``n2`` (``n2 < 1/(2 dx)``).
    seed : int >= 0, numpy ``SeedSequence`` or ``Generator``; an int reproduces bit for bit.
    correlation : left/right track coherence ``rho`` in [0, 1], a number or a callable
        ``rho(n)`` of spatial frequency (cycle/m). 0 (default): independent tracks; 1: equal.
        Model: per component the right phase is the left phase plus ``delta_k`` drawn
        uniformly from ``[-a, a]`` with ``sin(a)/a = rho``, so both tracks have exactly the
        target amplitudes and the expected normalised co-spectrum is ``rho(n)``.
        The ``center`` track (single-track vehicles: moving force/mass, quarter car) has the
        same amplitudes with phases ``theta_k + delta_k / 2``: the full PSD of one track, and
        equal to both tracks when ``rho = 1``.

    The profile is periodic with period ``P >= max(x_max - x_min, 1/n1)`` (so that ``n1`` is
    represented); the exact harmonic sum is computed on the grid by an inverse FFT and
    interpolated by a periodic C2 cubic spline (errors: docs/roughness.md).
    """

    def __init__(self, road_class: str | None = None, *, x_min: float = 0.0,
                 x_max: float = 200.0, convention: str = "iso8608",
                 level: str = "geometric_mean", phi0: float | None = None,
                 n0: float | None = None, n1: float = DEFAULT_N1, n2: float = DEFAULT_N2,
                 dx: float = DEFAULT_DX, seed=0,
                 correlation: float | Callable[[np.ndarray], np.ndarray] = 0.0):
        if convention not in CONVENTIONS:
            raise InputError(f"convention must be one of {sorted(CONVENTIONS)}, got {convention!r}")
        if (road_class is None) == (phi0 is None):
            raise InputError("give exactly one of road_class (e.g. 'B') or phi0 (m^3/cycle)")
        if road_class is not None:
            if n0 is not None:
                raise InputError("n0 is fixed by the convention when road_class is given; "
                                 "pass phi0 with n0 for an explicit PSD level")
            n0 = CONVENTIONS[convention]
            phi0 = class_gd(road_class, convention, level)
        else:
            n0 = CONVENTIONS[convention] if n0 is None else float(n0)
            assert phi0 is not None   # exactly one of road_class, phi0: checked above
            phi0 = float(phi0)
            if not (np.isfinite(phi0) and phi0 >= 0):
                raise InputError(f"phi0 must be a finite PSD value >= 0 m^3/cycle, got {phi0}")
            if not (np.isfinite(n0) and n0 > 0):
                raise InputError(f"n0 must be > 0 cycle/m, got {n0}")
        for name, v in (("x_min", x_min), ("x_max", x_max), ("n1", n1), ("n2", n2), ("dx", dx)):
            if not np.isfinite(v):
                raise InputError(f"{name} must be finite, got {v}")
        if not x_max > x_min:
            raise InputError(f"x_max must be > x_min (m), got x_min={x_min}, x_max={x_max}")
        if not 0 < n1 < n2:
            raise InputError(f"cut-offs must satisfy 0 < n1 < n2 (cycle/m), got n1={n1}, n2={n2}")
        if not dx > 0:
            raise InputError(f"dx must be > 0 m, got {dx}")
        if not n2 < 0.5 / dx:
            raise InputError(f"n2 = {n2} cycle/m is not below the grid Nyquist 1/(2 dx) = "
                             f"{0.5 / dx:g} cycle/m; reduce dx")

        self.convention = convention
        self.road_class = road_class
        self.level = level if road_class is not None else None
        self.phi0, self.n0 = float(phi0), float(n0)
        self.n1, self.n2 = float(n1), float(n2)
        self.x_min, self.x_max = float(x_min), float(x_max)
        self.dx = float(dx)

        span = max(self.x_max - self.x_min, 1.0 / self.n1)
        n_grid = _even_fast_len(max(int(np.ceil(span / self.dx - 1e-9)), 4))
        self.n_grid = n_grid
        self.period = n_grid * self.dx
        dn = 1.0 / self.period
        k = np.arange(int(np.ceil(self.n1 * self.period - 1e-9)),
                      int(np.floor(self.n2 * self.period + 1e-9)) + 1)
        k = k[(k >= 1) & (k < n_grid // 2)]
        self._k = k
        self.wavenumbers = k * dn  # n_k, cycle/m
        self.amplitudes = np.sqrt(2.0 * self.psd(self.wavenumbers) * dn)  # m

        rng = _seed_to_rng(seed)
        theta_left = rng.uniform(0.0, 2.0 * np.pi, k.size)
        u = rng.uniform(-1.0, 1.0, k.size)
        if callable(correlation):
            rho = np.asarray(correlation(self.wavenumbers), dtype=float)
            rho = np.broadcast_to(rho, k.shape).copy()
        else:
            rho = np.full(k.shape, float(correlation))
        if not np.all(np.isfinite(rho) & (rho >= 0.0) & (rho <= 1.0)):
            raise InputError("correlation (left/right coherence) must lie in [0, 1]")
        self.correlation = correlation
        self._coherence = rho
        delta = _half_width_for_coherence(rho) * u
        # "center": the line midway between the wheel tracks, itself one track with the full
        # PSD (phases midway between the tracks'); single-track vehicles ride it. (The mean
        # (left + right) / 2 would have the PSD (1 + E cos delta) / 2 of one track: half of
        # it for independent tracks, RMS x 0.707.)
        self._phases = {"left": theta_left, "right": theta_left + delta,
                        "center": theta_left + 0.5 * delta}

        self.x_grid = self.x_min + self.dx * np.arange(n_grid + 1)  # closed period
        self._grid: dict[str, np.ndarray] = {}
        self._splines: dict[str, _Spline] = {}
        for track in TRACKS:
            spec = np.zeros(n_grid // 2 + 1, dtype=complex)
            spec[k] = 0.5 * n_grid * self.amplitudes * np.exp(1j * self._phases[track])
            z, coef = _track_profile(spec, n_grid, self.x_grid)
            self._grid[track] = z
            self._splines[track] = _Spline(np.ascontiguousarray(coef.T))

    # ------------------------------------------------------------------ spectrum
    @property
    def gd_iso(self) -> float:
        """The level expressed as ISO 8608 ``Gd(n0 = 0.1 cycle/m)``, m^3/cycle."""
        return convert_gd(self.phi0, self.n0, ISO_N0)

    @property
    def iso_class(self) -> str:
        """ISO 8608 class (A..H) of this level."""
        return iso_class_of(self.gd_iso)

    def psd(self, n):
        """Target one-sided PSD ``Gd(n)`` (m^3/cycle) of one track at ``n`` (cycle/m)."""
        n = np.asarray(n, dtype=float)
        inside = (n >= self.n1) & (n <= self.n2)
        with np.errstate(divide="ignore"):
            out = np.where(inside, self.phi0 * (np.where(inside, n, 1.0) / self.n0) ** -2, 0.0)
        return float(out) if out.ndim == 0 else out

    @property
    def rms(self) -> float:
        """RMS elevation (m) of the target PSD: ``sqrt(integral Gd dn)`` over [n1, n2]."""
        return rms_closed_form(self.phi0, self.n0, self.n1, self.n2)

    @property
    def rms_discrete(self) -> float:
        """RMS (m) of the generated profile over one period: ``sqrt(sum Gd(n_k) dn)`` exactly."""
        return float(np.sqrt(0.5 * np.sum(self.amplitudes ** 2)))

    def components(self, track: str):
        """``(n_k (cycle/m), A_k (m), theta_k (rad))`` with r = sum A cos(2 pi n (x-x_min) + theta)."""
        self._check_track(track)
        return self.wavenumbers.copy(), self.amplitudes.copy(), self._phases[track].copy()

    def grid(self, track: str = "center"):
        """``(x, r)`` on the precompute grid (exact values of the harmonic sum), m."""
        self._check_track(track)
        return self.x_grid.copy(), self._grid[track].copy()

    def spline_coefficients(self, track: str = "center") -> np.ndarray:
        """The cubic spline of ``track`` on the grid ``x_min + i dx``: coefficients (n_grid, 4)
        per interval in its local coordinate (m), highest power first (read-only view, for
        compiled evaluators repeating :meth:`evaluate`'s arithmetic)."""
        self._check_track(track)
        c = self._splines[track].c.view()
        c.flags.writeable = False
        return c

    # ------------------------------------------------------------------ evaluation
    @staticmethod
    def _check_track(track):
        if track not in TRACKS:
            raise InputError(f"track must be one of {list(TRACKS)}, got {track!r}")

    def _locate(self, x, track):
        if track not in TRACKS:
            raise InputError(f"track must be one of {list(TRACKS)}, got {track!r}")
        x = np.asarray(x, dtype=float)
        if x.size and not (x.min() >= self.x_min and x.max() <= self.x_max):
            bad = x[~((x >= self.x_min) & (x <= self.x_max))].ravel()[0]
            raise InputError(f"x = {bad} m is outside the road profile range "
                             f"[{self.x_min}, {self.x_max}] m")
        s = (x - self.x_min) / self.dx
        i = np.minimum(s.astype(np.intp), self.n_grid - 1)
        t = (s - i) * self.dx
        c = self._splines[track].c[i]  # (..., 4)
        return x.ndim == 0, t, c[..., 0], c[..., 1], c[..., 2], c[..., 3]

    def elevation(self, x, track: str = "center"):
        """Elevation ``r(x)`` (m, up +) of ``track`` ('left', 'right', 'center': the line midway
        between them, with the full PSD)."""
        scalar, t, c0, c1, c2, c3 = self._locate(x, track)
        out = ((c0 * t + c1) * t + c2) * t + c3
        return float(out) if scalar else out

    def slope(self, x, track: str = "center"):
        """Slope ``dr/dx`` (m/m) of ``track``."""
        scalar, t, c0, c1, c2, _ = self._locate(x, track)
        out = (3.0 * c0 * t + 2.0 * c1) * t + c2
        return float(out) if scalar else out

    def curvature(self, x, track: str = "center"):
        """Curvature ``d2r/dx2`` (1/m) of ``track``."""
        scalar, t, c0, c1, _, _ = self._locate(x, track)
        out = 6.0 * c0 * t + 2.0 * c1
        return float(out) if scalar else out

    def evaluate(self, x, track: str = "center"):
        """``(elevation m, slope m/m, curvature 1/m)`` of ``track`` in one call."""
        scalar, t, c0, c1, c2, c3 = self._locate(x, track)
        z = ((c0 * t + c1) * t + c2) * t + c3
        dz = (3.0 * c0 * t + 2.0 * c1) * t + c2
        d2z = 6.0 * c0 * t + 2.0 * c1
        if scalar:
            return float(z), float(dz), float(d2z)
        return z, dz, d2z

    def __repr__(self):
        what = (f"class {self.road_class!r} ({self.level})" if self.road_class is not None
                else f"phi0={self.phi0:g} m^3 at n0={self.n0:g}")
        return (f"RoadProfile({what}, convention={self.convention!r}, Gd(0.1)={self.gd_iso:.3g} "
                f"m^3 = ISO {self.iso_class}, n1={self.n1:g}, n2={self.n2:g} cycle/m, "
                f"rms={self.rms * 1e3:.2f} mm, x=[{self.x_min:g}, {self.x_max:g}] m)")
