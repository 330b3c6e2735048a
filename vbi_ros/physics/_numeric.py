"""Small numerical helpers shared by the physics modules (one home each)."""
from __future__ import annotations

import math

import numpy as np

from vbi_ros.errors import InputError

__all__ = ["GAUSS_W", "GAUSS_X", "composite_gauss", "finite", "positive", "read_csv_pairs"]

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


def positive(name: str, value, allow_zero: bool = False) -> float:
    """``value`` as a finite float > 0 (>= 0 with ``allow_zero``).

    Raises:
        ValueError: one line naming ``name`` and what is allowed.
    """
    v = finite(name, value)
    if v < 0 or (v == 0 and not allow_zero):
        raise InputError(f"{name} must be finite and {'>= 0' if allow_zero else '> 0'}, "
                         f"got {value!r}")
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


def read_csv_pairs(path, what: str, columns: str) -> list[tuple[float, float]]:
    """The ``(a, b)`` number rows of a two-column CSV (``#`` starts a comment, blank lines are
    skipped, the first non-blank line may be a header).

    Args:
        what: the file's name in messages, e.g. ``"rate CSV"``.
        columns: the expected row, e.g. ``"hour, vehicles_per_hour"``.

    Raises:
        InputError: one line naming the file: unreadable, or a row that is not two numbers.
    """
    try:
        with open(path, encoding="utf-8") as fh:
            lines = [ln.split("#", 1)[0].strip() for ln in fh]
    except OSError as e:
        raise InputError(f"{what} {path}: cannot read it ({e.strerror})") from None
    rows: list[tuple[float, float]] = []
    for n, ln in enumerate(lines, 1):
        if not ln:
            continue
        parts = [p.strip() for p in ln.split(",")]
        try:
            if len(parts) != 2:
                raise ValueError
            rows.append((float(parts[0]), float(parts[1])))
        except ValueError:
            if not rows and all(not x for x in lines[:n - 1]):
                continue                       # header line
            raise InputError(f"{what} {path}: line {n} is not '{columns}': {ln!r}") from None
    return rows
