"""Open cracks as massless rotational springs (Dimarogonas).

A crack at ``x`` with flexibility ``lambda`` (m) makes the slope jump by
``lambda * w''(x)``: ``w'(x+) - w'(x-) = lambda * w''(x)``, i.e. a rotational spring of
stiffness ``EI(x) / lambda`` (N m/rad). Deflection, bending moment and shear stay continuous.

From a crack depth ``a`` in a section of height ``h``: ``lambda = 5.346 h f(a/h)``.
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from vbi_ros.errors import InputError

__all__ = ["DIMAROGONAS_COEFFS", "dimarogonas_f", "flexibility", "Crack", "f", "CrackError",
           "check_depth", "check_section", "check_position", "position_tol", "beyond_fit",
           "POSITION_RTOL", "DEPTH_MIN_RATIO", "FLEX_MIN_RATIO", "FIT_MAX_DEPTH_RATIO"]

#: coefficients of zeta^2 ... zeta^10 in Dimarogonas' f(zeta)
DIMAROGONAS_COEFFS = {
    # as printed in the seed paper (default)
    "paper": (1.862, -3.95, 16.375, -37.226, 76.81, -126.0, 172.0, -143.97, 66.56),
    # the form most often reproduced elsewhere
    "common": (1.8624, -3.95, 16.375, -37.226, 76.81, -126.9, 172.0, -143.97, 66.56),
}


def dimarogonas_f(zeta, variant: str = "paper"):
    """Dimarogonas' dimensionless compliance ``f(zeta)``, ``zeta = depth / height`` in [0, 1).

    ``variant`` = ``"paper"`` (1.862 and -126, as the seed prints it; default) or
    ``"common"`` (1.8624 and -126.9). Returns a float for a scalar input, else an array.
    """
    if variant not in DIMAROGONAS_COEFFS:
        raise InputError(f"variant must be one of {sorted(DIMAROGONAS_COEFFS)}, got {variant!r}")
    z = np.asarray(zeta, dtype=float)
    if np.any(~np.isfinite(z)) or np.any(z < 0) or np.any(z >= 1):
        raise InputError(f"zeta = depth/height must be in [0, 1), got {zeta!r}")
    c = DIMAROGONAS_COEFFS[variant]
    out = np.zeros_like(z)
    for ci in reversed(c):  # Horner: sum_i c_i zeta^(i+1), then one more zeta
        out = (out + ci) * z
    out = out * z
    return float(out) if out.ndim == 0 else out


def flexibility(depth: float, height: float, variant: str = "paper") -> float:
    """Crack flexibility ``lambda = 5.346 h f(depth/h)`` (m) for a crack ``depth`` (m) deep
    in a section ``height`` (m) high. Requires ``0 < depth < height``."""
    if not (math.isfinite(height) and height > 0):
        raise InputError(f"section height must be a finite number > 0 m, got {height!r}")
    if not (math.isfinite(depth) and 0 < depth < height):
        raise InputError(
            f"crack depth must be > 0 and < the section height {height:g} m, got {depth!r}")
    return 5.346 * height * dimarogonas_f(depth / height, variant)


#: the Dimarogonas polynomial fit of the compliance is valid for depth/height <= 0.6
FIT_MAX_DEPTH_RATIO = 0.6
#: shallower cracks (depth / section height) cannot be modelled: below it a crack changes the
#: frequencies by < ~1e-8 (nothing a monitoring system could see) while its rotational
#: spring, EI / lambda, is so stiff that the exact method's dynamic stiffness loses its
#: conditioning (depth/h = 5e-7 fails, 5e-6 already costs 2e-6 of the first frequency)
DEPTH_MIN_RATIO = 1e-4
#: the same bound as a flexibility: lambda = 5.346 h f(1e-4) (f(z) ~ 1.862 z^2) ~ 1e-7 h
FLEX_MIN_RATIO = 1e-7


class CrackError(InputError):
    """A crack the model cannot take: ``field`` names its value at fault ("x", "depth",
    "flexibility"; "times" or "depths" of a damage schedule), ``detail`` says what is wrong
    and what is allowed (it starts with the value, or with the rule for a schedule), ``x``
    (m) is where the crack is."""

    def __init__(self, x: float, field: str, detail: str):
        self.x, self.field, self.detail = x, field, detail
        super().__init__(f"crack at x={x:g} m: {'position' if field == 'x' else field} "
                         f"{detail}")


def check_depth(x: float, depth: float, height: float) -> None:
    """Raise :class:`CrackError` unless a crack ``depth`` (m) at ``x`` (m) is less than the
    section ``height`` (m) there (the rule every crack obeys; :meth:`Beam` applies it)."""
    if depth >= height:
        raise CrackError(x, "depth", f"{depth:g} m must be < the section height {height:g} m "
                                     f"at x = {x:g} m")


def check_section(x: float, height: float, depth: float | None = None,
                  flexibility: float | None = None) -> None:
    """Raise :class:`CrackError` if a crack at ``x`` (m) of this ``depth`` or ``flexibility``
    (m) cannot be modelled in a section ``height`` (m) high: as deep as the section, or so
    shallow (``DEPTH_MIN_RATIO``, ``FLEX_MIN_RATIO``) that it is numerically rigid."""
    if depth is not None:
        check_depth(x, depth, height)
    if depth is not None and depth < DEPTH_MIN_RATIO * height:
        raise CrackError(x, "depth", f"{depth:g} m is too shallow to model: below "
                                     f"{DEPTH_MIN_RATIO:g} of the section height {height:g} m "
                                     "the crack changes no frequency measurably and its spring "
                                     "is numerically rigid; remove it or give depth >= "
                                     f"{DEPTH_MIN_RATIO * height:.3g} m")
    if flexibility is not None and flexibility < FLEX_MIN_RATIO * height:
        raise CrackError(x, "flexibility", f"{flexibility:g} m is too small to model (below "
                                           f"{FLEX_MIN_RATIO:g} of the section height "
                                           f"{height:g} m: numerically rigid); remove the "
                                           f"crack or give >= {FLEX_MIN_RATIO * height:.3g} m")


#: positions closer than this fraction of the beam length are the same place (the beam's own
#: tolerance; a caller may ask for a wider one, never a narrower one: :func:`position_tol`)
POSITION_RTOL = 1e-9


def position_tol(length: float, tol: float | None = None) -> float:
    """The distance (m) within which two positions on a beam ``length`` (m) long are the same
    place: ``tol`` (m) if given, but never less than ``POSITION_RTOL * length``."""
    own = POSITION_RTOL * length
    return own if tol is None else max(float(tol), own)


def check_position(x: float, length: float, supports: Sequence[float] = (),
                   cracks: Sequence[float] = (),
                   changes: Sequence[tuple[float, str]] = (), tol: float | None = None) -> None:
    """Raise :class:`CrackError` (field ``"x"``) unless a crack can sit at ``x`` (m).

    The rules every crack position obeys (:class:`~vbi_ros.physics.beam.Beam`, damage
    schedules and the scenario all ask this one): strictly inside the beam ``(0, length)``,
    off every support (positions ``supports``, m), not at another crack (``cracks``, m) and
    not on a section change (``changes``: ``(x, what changes there)``, as
    :func:`vbi_ros.physics.beam.section_changes` gives them), each to within
    :func:`position_tol` ``(length, tol)``.
    """
    t = position_tol(length, tol)
    if not (math.isfinite(x) and t < x < length - t):
        raise CrackError(x, "x", f"{x:g} m is not inside the bridge (0 < x < {length:g} m)")
    for s in supports:
        if abs(s - x) <= t:
            raise CrackError(x, "x", f"{x:g} m is on the support at x = {s:g} m; move the "
                                     "crack off the support")
    for o in cracks:
        if abs(o - x) <= t:
            raise CrackError(x, "x", f"{x:g} m duplicates the crack at x = {o:g} m")
    for b, what in changes:
        if abs(b - x) <= t:
            raise CrackError(x, "x", f"{x:g} m is on a section change ({what}): the crack's "
                                     "depth ratio and spring are ambiguous; move it off")


def beyond_fit(depth: float, height: float) -> bool:
    """True if ``depth / height`` exceeds the range the Dimarogonas fit was made for."""
    return depth > FIT_MAX_DEPTH_RATIO * height


@dataclass(frozen=True)
class Crack:
    """An open crack at ``x`` (m from the left end), given by ``depth`` (m) or directly by
    ``flexibility`` (m). A :class:`~vbi_ros.physics.beam.Beam` resolves a depth into a
    flexibility with the section height at ``x``; both are then set."""

    x: float
    depth: float | None = None
    flexibility: float | None = None

    def __post_init__(self):
        if not math.isfinite(self.x):
            raise InputError(f"crack position x must be finite, got {self.x!r}")
        if self.depth is None and self.flexibility is None:
            raise InputError(f"crack at x={self.x:g} m: give a depth (m) or a flexibility (m)")
        if self.depth is not None and not (math.isfinite(self.depth) and self.depth > 0):
            raise InputError(f"crack at x={self.x:g} m: depth must be > 0 m, got {self.depth!r}")
        if self.flexibility is not None and not (
                math.isfinite(self.flexibility) and self.flexibility > 0):
            raise InputError(
                f"crack at x={self.x:g} m: flexibility must be > 0 m, got {self.flexibility!r}")
#: the name DESIGN.md uses
f = dimarogonas_f
