"""Small numerical helpers shared by the physics modules (one home each)."""
from __future__ import annotations

import math

import numpy as np

from vbi_ros.errors import InputError

#: 8-point Gauss-Legendre nodes and weights on [-1, 1]
GAUSS_X, GAUSS_W = np.polynomial.legendre.leggauss(8)


def finite(name: str, value) -> float:
    """``value`` as a finite float.

    Raises:
        ValueError: one line naming ``name`` when it is not a number or not finite.
    """
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(v):
        raise InputError(f"{name} must be finite, got {value!r}")
    return v


def composite_gauss(pts, hmax: float) -> tuple[np.ndarray, np.ndarray]:
    """Quadrature points ``x`` and weights ``w`` (m) of 8-point Gauss rules on every interval
    of the ascending breakpoints ``pts``, each cut into pieces no longer than ``hmax`` m."""
    xs, ws = [], []
    for lo, hi in zip(pts[:-1], pts[1:]):
        n = max(1, math.ceil((hi - lo) / hmax))
        e = np.linspace(lo, hi, n + 1)
        h = 0.5 * np.diff(e)
        c = 0.5 * (e[:-1] + e[1:])
        xs.append((c[:, None] + h[:, None] * GAUSS_X[None, :]).ravel())
        ws.append((h[:, None] * GAUSS_W[None, :]).ravel())
    return np.concatenate(xs), np.concatenate(ws)
