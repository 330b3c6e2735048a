"""Euler-Bernoulli bridge beams: pieces (uniform, parabolic haunch, tabulated), supports, cracks.

A :class:`Beam` is a chain of pieces laid end to end from ``x = 0`` (left end) to
``x = length``. Each piece gives the flexural rigidity ``EI(x)`` (N m^2), the mass per length
``m(x)`` (kg/m), the section height ``h(x)`` (m) and the distance from the neutral axis to the
bottom fibre ``c_bottom(x)`` (m). Deflection ``w`` is positive up (REP 103, z up).

``Beam.modes(n, method="exact"|"fe")`` returns a :class:`~vbi_ros.physics.modal_basis.ModalBasis`.
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import Literal, get_args

import numpy as np

from vbi_ros.errors import InputError
from vbi_ros.physics._numeric import positive as _pos
from vbi_ros.physics.crack import Crack, check_position, position_tol
from vbi_ros.physics.crack import check_depth as check_crack_depth
from vbi_ros.physics.crack import flexibility as crack_flexibility

__all__ = ["Piece", "UniformPiece", "HaunchPiece", "TabulatedPiece", "tabulated_table",
           "SupportKind", "SUPPORT_KINDS", "Support", "SupportError", "check_support_position",
           "section_changes", "Beam"]


# --------------------------------------------------------------------------------------
# pieces: local coordinate xi in [0, length] from the piece's left end
# --------------------------------------------------------------------------------------
class Piece:
    """A stretch of beam with its own section law; ``xi`` is local (m from the piece start)."""

    kind: str = ""
    length: float

    def EI(self, xi):  # N m^2
        raise NotImplementedError

    def dEI(self, xi):  # N m
        raise NotImplementedError

    def mass(self, xi):  # kg/m
        raise NotImplementedError

    def height(self, xi):  # m, or None when unknown
        raise NotImplementedError

    def c_bottom(self, xi):  # m
        h = self.height(xi)
        return None if h is None else 0.5 * np.asarray(h, dtype=float)

    def bounds(self, xa: float, xb: float) -> tuple[float, float, float, float]:
        """(EI_min, EI_max, m_min, m_max) over local ``[xa, xb]``."""
        xs = np.linspace(xa, xb, 33)
        ei, m = self.EI(xs), self.mass(xs)
        return float(ei.min()), float(ei.max()), float(m.min()), float(m.max())

    def knots(self) -> np.ndarray:
        """Local positions the meshes must put a node at (besides the ends)."""
        return np.empty(0)

    def total_mass(self) -> float:
        """Mass of the piece (kg): the integral of ``mass`` over its length."""
        raise NotImplementedError


@dataclass(frozen=True)
class UniformPiece(Piece):
    """Constant section: ``EI`` (N m^2), ``mass`` (kg/m); optional ``section_height`` (m, needed
    to turn crack depths into flexibilities and for strain) and ``c_bot`` (m, default h/2)."""

    length: float
    EI_value: float
    mass_value: float
    section_height: float | None = None
    c_bot: float | None = None
    kind: str = field(default="uniform", init=False)

    def __post_init__(self):
        object.__setattr__(self, "length", _pos("piece length (m)", self.length))
        object.__setattr__(self, "EI_value", _pos("EI (N m^2)", self.EI_value))
        object.__setattr__(self, "mass_value", _pos("mass per length (kg/m)", self.mass_value))
        if self.section_height is not None:
            object.__setattr__(self, "section_height", _pos("section height (m)",
                                                            self.section_height))
        if self.c_bot is not None:
            object.__setattr__(self, "c_bot", _pos("c_bottom (m)", self.c_bot))
            if self.section_height is not None and self.c_bot > self.section_height:
                raise InputError(f"c_bottom {self.c_bot:g} m must be <= the section height "
                                 f"{self.section_height:g} m (the neutral axis lies in the "
                                 "section)")

    @classmethod
    def rectangular(cls, length, E, rho, width, height):
        """Solid rectangle ``width`` x ``height`` (m) of modulus ``E`` (Pa), density ``rho``."""
        E, rho = _pos("E (Pa)", E), _pos("density (kg/m^3)", rho)
        b, h = _pos("width (m)", width), _pos("height (m)", height)
        return cls(length, E * b * h**3 / 12.0, rho * b * h, section_height=h)

    def EI(self, xi):
        return np.full(np.shape(xi), self.EI_value)

    def dEI(self, xi):
        return np.zeros(np.shape(xi))

    def mass(self, xi):
        return np.full(np.shape(xi), self.mass_value)

    def height(self, xi):
        if self.section_height is None:
            return None
        return np.full(np.shape(xi), self.section_height)

    def c_bottom(self, xi):
        if self.c_bot is not None:
            return np.full(np.shape(xi), self.c_bot)
        return super().c_bottom(xi)

    def bounds(self, xa, xb):
        return self.EI_value, self.EI_value, self.mass_value, self.mass_value

    def total_mass(self) -> float:
        return self.mass_value * self.length


@dataclass(frozen=True)
class HaunchPiece(Piece):
    """Solid rectangle of constant ``width`` whose height is the parabola
    ``h(xi) = h_start (1 + beta xi)^2`` running from ``h_start`` to ``h_end`` (m).

    Hence ``EI = alpha (1 + beta xi)^6`` and ``m = gamma (1 + beta xi)^2`` with
    ``alpha = E b h_start^3 / 12``, ``gamma = rho b h_start``,
    ``beta = (sqrt(h_end / h_start) - 1) / length`` (the form with an exact solution)."""

    length: float
    E: float
    rho: float
    width: float
    h_start: float
    h_end: float
    kind: str = field(default="haunch", init=False)

    def __post_init__(self):
        for name, label in (("length", "piece length (m)"), ("E", "E (Pa)"),
                            ("rho", "density (kg/m^3)"), ("width", "width (m)"),
                            ("h_start", "h_start (m)"), ("h_end", "h_end (m)")):
            object.__setattr__(self, name, _pos(label, getattr(self, name)))

    @property
    def alpha(self) -> float:
        return self.E * self.width * self.h_start**3 / 12.0

    @property
    def gamma(self) -> float:
        return self.rho * self.width * self.h_start

    @property
    def beta(self) -> float:
        return (math.sqrt(self.h_end / self.h_start) - 1.0) / self.length

    def _u(self, xi):
        return 1.0 + self.beta * np.asarray(xi, dtype=float)

    def EI(self, xi):
        return self.alpha * self._u(xi) ** 6

    def dEI(self, xi):
        return 6.0 * self.alpha * self.beta * self._u(xi) ** 5

    def mass(self, xi):
        return self.gamma * self._u(xi) ** 2

    def height(self, xi):
        return self.h_start * self._u(xi) ** 2

    def bounds(self, xa, xb):
        ea, eb = float(self.EI(xa)), float(self.EI(xb))
        ma, mb = float(self.mass(xa)), float(self.mass(xb))
        return min(ea, eb), max(ea, eb), min(ma, mb), max(ma, mb)

    def total_mass(self) -> float:
        # integral of gamma (1 + beta xi)^2 over [0, length], closed form
        L, be = self.length, self.beta
        return self.gamma * (L + be * L**2 + be**2 * L**3 / 3.0)


def tabulated_table(stations, heights, widths, length: float | None = None, tol: float = 0.0,
                    names: tuple[str, str, str] = ("xi", "heights", "widths")
                    ) -> tuple[tuple[float, ...], tuple[float, ...], tuple[float, ...]]:
    """The table of a tabulated piece, checked: ``(stations, heights, widths)`` as tuples of
    floats, the first station exactly 0 and ``widths`` one per station.

    Args:
        stations: local positions (m from the piece start), from 0 (to ``tol``) strictly
            increasing (to ``length`` within ``tol``, if given).
        heights: section height at each station, m (finite, > 0).
        widths: section width at each station, or one for all, m (finite, > 0).
        length: the piece length the stations must reach (m); None: whatever the last is.
        tol: how far (m) the first station may be from 0 and the last from ``length``.
        names: what the messages call the three (the caller's vocabulary).

    Raises:
        InputError: one line naming the column at fault and what is allowed.
    """
    ns, nh, nb = names
    try:
        xi = np.asarray(stations, dtype=float)
        h = np.asarray(heights, dtype=float)
        b = np.asarray(widths, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{ns}, {nh} and {nb} must be numbers") from None
    if xi.ndim != 1 or len(xi) < 2:
        raise InputError(f"{ns} must be a list of at least 2 stations")
    if h.shape != xi.shape:
        raise InputError(f"{nh} has {h.size} values, {ns} has {len(xi)}: need one per station")
    if b.ndim == 0:
        b = np.full(xi.shape, float(b))
    elif b.shape != xi.shape:
        raise InputError(f"{nb} has {b.size} values, {ns} has {len(xi)}: need 1 or one per "
                         "station")
    if not np.all(np.isfinite(xi)):
        raise InputError(f"{ns} must be finite")
    if length is not None and (abs(xi[0]) > tol or abs(xi[-1] - length) > tol):
        raise InputError(f"{ns} must run from 0 to length {length:g} m, got "
                         f"{xi[0]:g}..{xi[-1]:g}")
    if abs(xi[0]) > tol:
        raise InputError(f"{ns} must start at 0 m, got {xi[0]:g}")
    if np.any(np.diff(xi) <= 0):
        raise InputError(f"{ns} must be strictly increasing")
    if np.any(~np.isfinite(h)) or np.any(h <= 0) or np.any(~np.isfinite(b)) or np.any(b <= 0):
        raise InputError(f"{nh} and {nb} must be finite and > 0 m")
    return (0.0, *(float(v) for v in xi[1:])), tuple(float(v) for v in h), \
        tuple(float(v) for v in b)


@dataclass(frozen=True)
class TabulatedPiece(Piece):
    """Solid rectangle with height and width tabulated at local stations ``xi`` (m) and
    interpolated linearly between them (FE method only). ``E`` Pa, ``rho`` kg/m^3."""

    xi: Sequence[float]        # stored as tuples
    heights: Sequence[float]
    widths: Sequence[float]
    E: float
    rho: float
    kind: str = field(default="tabulated", init=False)

    def __post_init__(self):
        try:
            xi, h, b = tabulated_table(self.xi, self.heights, self.widths)
        except InputError as exc:
            raise InputError(f"tabulated piece: {exc}") from None
        object.__setattr__(self, "xi", xi)
        object.__setattr__(self, "heights", h)
        object.__setattr__(self, "widths", b)
        object.__setattr__(self, "E", _pos("E (Pa)", self.E))
        object.__setattr__(self, "rho", _pos("density (kg/m^3)", self.rho))

    @property
    def length(self) -> float:  # type: ignore[override]
        return float(self.xi[-1])

    def _hb(self, xi):
        x = np.asarray(xi, dtype=float)
        return np.interp(x, self.xi, self.heights), np.interp(x, self.xi, self.widths)

    def _slopes(self, xi):
        x = np.asarray(xi, dtype=float)
        k = np.clip(np.searchsorted(self.xi, x, side="right") - 1, 0, len(self.xi) - 2)
        X, H, B = (np.asarray(a) for a in (self.xi, self.heights, self.widths))
        dx = X[k + 1] - X[k]
        return (H[k + 1] - H[k]) / dx, (B[k + 1] - B[k]) / dx

    def EI(self, xi):
        h, b = self._hb(xi)
        return self.E * b * h**3 / 12.0

    def dEI(self, xi):
        h, b = self._hb(xi)
        dh, db = self._slopes(xi)
        return self.E * (db * h**3 + 3.0 * b * h**2 * dh) / 12.0

    def mass(self, xi):
        h, b = self._hb(xi)
        return self.rho * b * h

    def height(self, xi):
        return self._hb(xi)[0]

    def knots(self):
        return np.asarray(self.xi[1:-1])

    def total_mass(self) -> float:
        # b*h is quadratic on each segment (product of two linear functions): Simpson is exact
        s = np.asarray(self.xi)
        mid = 0.5 * (s[1:] + s[:-1])
        f = np.array([float(self.mass(v)) for v in s])
        fm = np.array([float(self.mass(v)) for v in mid])
        return float(np.sum(np.diff(s) / 6.0 * (f[:-1] + 4.0 * fm + f[1:])))

    def bounds(self, xa, xb):
        xs = np.concatenate([[xa, xb], [k for k in self.xi if xa < k < xb]])
        xs = np.concatenate([xs, np.linspace(xa, xb, 17)])
        ei, m = self.EI(xs), self.mass(xs)
        return float(ei.min()), float(ei.max()), float(m.min()), float(m.max())


# --------------------------------------------------------------------------------------
# supports
# --------------------------------------------------------------------------------------
#: pinned: w = 0; fixed: w = 0 and w' = 0; spring: a vertical (and optional rotational) spring
SupportKind = Literal["pinned", "fixed", "spring"]
SUPPORT_KINDS: tuple[str, ...] = get_args(SupportKind)


@dataclass(frozen=True)
class Support:
    """A support at ``x`` (m): ``"pinned"`` (w = 0), ``"fixed"`` (w = 0 and w' = 0) or
    ``"spring"`` (vertical spring ``k`` N/m, optional rotational spring ``k_rot`` N m/rad)."""

    x: float
    kind: str = "pinned"
    k: float | None = None
    k_rot: float | None = None

    def __post_init__(self):
        if not math.isfinite(float(self.x)):
            raise InputError(f"support position must be finite, got {self.x!r}")
        object.__setattr__(self, "x", float(self.x))
        if self.kind not in SUPPORT_KINDS:
            raise InputError(f"support at x={self.x:g} m: kind must be one of {SUPPORT_KINDS}, "
                             f"got {self.kind!r}")
        if self.kind == "spring":
            if self.k is None:
                raise InputError(f"spring support at x={self.x:g} m needs k (vertical "
                                 "stiffness, N/m, > 0)")
            object.__setattr__(self, "k", _pos(f"spring support at x={self.x:g} m: k (N/m)",
                                               self.k))
            if self.k_rot is not None:
                object.__setattr__(self, "k_rot", _pos(
                    f"spring support at x={self.x:g} m: k_rot (N m/rad)", self.k_rot))
        elif self.k is not None or self.k_rot is not None:
            raise InputError(f"support at x={self.x:g} m: k and k_rot are only for a 'spring' "
                             f"support, not {self.kind!r}")


class SupportError(InputError):
    """A support position the beam cannot take: ``detail`` says what is wrong and what is
    allowed (it starts with the value), ``x`` (m) is where the support is."""

    def __init__(self, x: float, detail: str):
        self.x, self.detail = x, detail
        super().__init__(f"support at x={x:g} m: position {detail}")


def check_support_position(x: float, length: float, others: Sequence[float] = (),
                           tol: float | None = None) -> None:
    """Raise :class:`SupportError` unless a support can sit at ``x`` (m) on a beam ``length``
    (m) long that has supports at ``others`` (m): on the beam, and not where another is,
    each to within :func:`vbi_ros.physics.crack.position_tol` ``(length, tol)`` (the rule
    :class:`Beam` and the scenario both ask)."""
    t = position_tol(length, tol)
    if not (math.isfinite(x) and -t <= x <= length + t):
        raise SupportError(x, f"{x:g} m is outside the bridge (0 <= x <= {length:g} m)")
    for o in others:
        if abs(o - x) <= t:
            raise SupportError(x, f"{x:g} m duplicates the support at x = {o:g} m")


def _overflow_inf(f, x: float) -> float:
    try:
        return float(f(x))
    except OverflowError:     # an absurd section (h^3 beyond a float): say inf
        return math.inf


def section_changes(pieces: Sequence[Piece], rtol: float = 1e-9) -> list[tuple[float, str]]:
    """The piece boundaries (m from the beam's left end) where the section jumps: ``EI`` or
    the section height (where both sides know it) differ by more than ``rtol`` relative;
    each with what changes there (for messages), e.g. ``"height 1 / 1.2 m"``. A crack cannot
    sit on one (:func:`vbi_ros.physics.crack.check_position`)."""
    out = []
    x0 = np.cumsum([p.length for p in pieces])
    for i in range(1, len(pieces)):
        a, b = pieces[i - 1], pieces[i]
        ea, eb = _overflow_inf(a.EI, a.length), _overflow_inf(b.EI, 0.0)
        ha, hb = a.height(a.length), b.height(0.0)
        what = []
        if ha is not None and hb is not None and abs(float(ha) - float(hb)) > rtol * max(
                float(ha), float(hb)):
            what.append(f"height {float(ha):g} / {float(hb):g} m")
        if abs(ea - eb) > rtol * max(ea, eb):
            what.append(f"EI {ea:g} / {eb:g} N m^2")
        if what:
            out.append((float(x0[i - 1]), ", ".join(what)))
    return out


# --------------------------------------------------------------------------------------
# the beam
# --------------------------------------------------------------------------------------
class Beam:
    """A straight Euler-Bernoulli beam: ``pieces`` end to end from x = 0, ``supports`` (x
    positions for pinned supports, or :class:`Support`), ``cracks`` (:class:`Crack`).

    ``crack_variant`` selects the Dimarogonas polynomial ("paper" or "common") used to turn
    crack depths into flexibilities.
    """

    def __init__(self, pieces, supports, cracks=(), crack_variant: str = "paper",
                 name: str = ""):
        pieces = list(pieces)
        if not pieces or not all(isinstance(p, Piece) for p in pieces):
            raise InputError("a beam needs at least one piece (UniformPiece, HaunchPiece, "
                             "TabulatedPiece)")
        self.pieces = tuple(pieces)
        self.name = name
        self.crack_variant = crack_variant
        self._x0 = np.concatenate([[0.0], np.cumsum([p.length for p in pieces])])
        self.length = float(self._x0[-1])

        specs: list[Support] = []
        for s in supports:
            s = s if isinstance(s, Support) else Support(float(s))
            check_support_position(s.x, self.length, [o.x for o in specs])
            specs.append(replace(s, x=min(max(s.x, 0.0), self.length)))
        specs.sort(key=lambda s: s.x)
        if not specs:
            raise InputError("a beam needs at least one support")
        self.support_specs = tuple(specs)
        #: the piece boundaries where the section jumps, with what jumps (no crack there)
        self.section_changes = tuple(section_changes(self.pieces))

        resolved: list[Crack] = []
        for c in cracks:
            if not isinstance(c, Crack):
                raise InputError(f"cracks must be Crack objects, got {c!r}")
            resolved.append(self._resolve_crack(c, [r.x for r in resolved]))
        resolved.sort(key=lambda c: c.x)
        self.cracks = tuple(resolved)
        self._cache: dict = {}

    # ---- construction helpers -------------------------------------------------------
    @classmethod
    def simply_supported(cls, length, EI, mass, height=None, cracks=(), **kw) -> "Beam":
        """Uniform single span on pins at both ends."""
        piece = UniformPiece(length, EI, mass, section_height=height)
        return cls([piece], [0.0, piece.length], cracks, **kw)

    def with_cracks(self, cracks) -> "Beam":
        """The same beam with other cracks."""
        return Beam(self.pieces, self.support_specs, cracks, self.crack_variant, self.name)

    def intact(self) -> "Beam":
        """The same beam without cracks."""
        return self.with_cracks(())

    # ---- validation -----------------------------------------------------------------
    def _resolve_crack(self, c: Crack, others: Sequence[float] = ()) -> Crack:
        check_position(c.x, self.length, self.supports, others, self.section_changes)
        i = self._piece_index(np.array([c.x]))[0]
        x0 = self._x0[i]
        lam = c.flexibility
        if c.depth is not None:
            h = self.pieces[i].height(c.x - x0)
            if h is None:
                raise InputError(f"crack at x={c.x:g} m is given by depth but the section height "
                                 f"there is unknown: give the piece a height or the crack a "
                                 f"flexibility")
            h = float(h)
            check_crack_depth(c.x, c.depth, h)
            lam_d = crack_flexibility(c.depth, h, self.crack_variant)
            if lam is not None and abs(lam - lam_d) > 1e-9 * lam_d:
                raise InputError(f"crack at x={c.x:g} m: flexibility {lam:g} m disagrees with "
                                 f"depth {c.depth:g} m (gives {lam_d:g} m); give one of them")
            lam = lam_d
        assert lam is not None   # a Crack has a depth or a flexibility
        return Crack(float(c.x), c.depth, float(lam))

    # ---- section properties -----------------------------------------------------------
    @property
    def supports(self) -> tuple:
        """Support positions x (m), ascending."""
        return tuple(s.x for s in self.support_specs)

    @property
    def piece_starts(self) -> np.ndarray:
        """x (m) where each piece starts, plus the beam length at the end."""
        return self._x0.copy()

    def _piece_index(self, x):
        return np.clip(np.searchsorted(self._x0, x, side="right") - 1, 0, len(self.pieces) - 1)

    def _eval(self, x, what: str):
        x = np.asarray(x, dtype=float)
        scalar = x.ndim == 0
        xa = np.atleast_1d(x)
        tol = 1e-9 * self.length
        if np.any(~np.isfinite(xa)) or np.any(xa < -tol) or np.any(xa > self.length + tol):
            raise InputError(f"x must lie on the beam [0, {self.length:g}] m")
        xa = np.clip(xa, 0.0, self.length)
        idx = self._piece_index(xa)
        out = np.empty_like(xa)
        for i in np.unique(idx):
            sel = idx == i
            val = getattr(self.pieces[i], what)(xa[sel] - self._x0[i])
            if val is None:
                raise InputError(f"the section height of piece {i} (x from {self._x0[i]:g} m) "
                                 f"is unknown; give it a height")
            out[sel] = val
        return float(out[0]) if scalar else out

    def EI(self, x):
        """Flexural rigidity at ``x`` (N m^2)."""
        return self._eval(x, "EI")

    def mass(self, x):
        """Mass per length at ``x`` (kg/m)."""
        return self._eval(x, "mass")

    def height(self, x):
        """Section height at ``x`` (m)."""
        return self._eval(x, "height")

    def c_bottom(self, x):
        """Neutral axis to bottom fibre at ``x`` (m); strain = -c_bottom * w'' (tension +)."""
        return self._eval(x, "c_bottom")

    # ---- modes -------------------------------------------------------------------------
    def modes(self, n_modes: int, method: str = "exact", **options):
        """First ``n_modes`` mass-normalised modes: ``method="exact"`` (exact dynamic
        stiffness / initial-parameter solutions, Wittrick-Williams root counting) or
        ``"fe"`` (Hermite finite elements). Returns a ModalBasis; results are cached."""
        if not isinstance(n_modes, (int, np.integer)) or isinstance(n_modes, bool) or n_modes < 1:
            raise InputError(f"n_modes must be an integer >= 1, got {n_modes!r}")
        key = (int(n_modes), method, tuple(sorted(options.items())))
        if key not in self._cache:
            if method == "exact":
                from vbi_ros.physics.exact import exact_modes
                self._cache[key] = exact_modes(self, int(n_modes), **options)
            elif method == "fe":
                from vbi_ros.physics.fe import fe_modes
                self._cache[key] = fe_modes(self, int(n_modes), **options)
            else:
                raise InputError(f"method must be 'exact' or 'fe', got {method!r}")
        return self._cache[key]

    def describe(self) -> dict:
        """A JSON-ready summary (geometry, supports, cracks)."""
        pieces = []
        for x0, p in zip(self._x0, self.pieces):
            d = {"kind": p.kind, "x_start": float(x0), "length": float(p.length)}
            if isinstance(p, UniformPiece):
                d.update(EI=p.EI_value, mass=p.mass_value, height=p.section_height)
            elif isinstance(p, HaunchPiece):
                d.update(E=p.E, rho=p.rho, width=p.width, h_start=p.h_start, h_end=p.h_end)
            pieces.append(d)
        return {
            "length": self.length,
            "pieces": pieces,
            "supports": [{"x": s.x, "kind": s.kind, **({"k": s.k} if s.k else {}),
                          **({"k_rot": s.k_rot} if s.k_rot else {})} for s in self.support_specs],
            "cracks": [{"x": c.x, "depth": c.depth, "flexibility": c.flexibility}
                       for c in self.cracks],
        }

    def __repr__(self):
        return (f"Beam(name={self.name!r}, length={self.length:g} m, pieces={len(self.pieces)}, "
                f"supports={list(self.supports)}, cracks={[round(c.x, 6) for c in self.cracks]})")
