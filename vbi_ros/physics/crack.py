"""Open cracks as massless rotational springs (Dimarogonas).

A crack at ``x`` with flexibility ``lambda`` (m) makes the slope jump by
``lambda * w''(x)``: ``w'(x+) - w'(x-) = lambda * w''(x)``, i.e. a rotational spring of
stiffness ``EI(x) / lambda`` (N m/rad). Deflection, bending moment and shear stay continuous.

From a crack depth ``a`` in a section of height ``h``: ``lambda = 5.346 h f(a/h)``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from vbi_ros.errors import InputError

__all__ = ["DIMAROGONAS_COEFFS", "dimarogonas_f", "flexibility", "Crack", "f"]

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
