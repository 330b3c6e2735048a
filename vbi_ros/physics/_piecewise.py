"""Fast evaluation of mode shapes stored as piecewise polynomials (one per interval).

The exact method fills a fine table of quintic Hermite pieces from exact value, slope and
curvature at the interval ends (interpolation error ~1e-10 of the peak for the default
density); the FE method stores its cubic Hermite elements as they are. Either way
``shape(x, deriv)`` is a search plus a Horner evaluation: cheap for a handful of points.
"""
from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np

from vbi_ros.errors import InputError
from vbi_ros.physics.modal_basis import ModalBasis

__all__ = ["quintic_hermite", "upward_flips", "Pieces", "BeamModes"]


def _derivative_coefs(c: np.ndarray) -> np.ndarray:
    """Coefficients (n_int, deg, nm) of d/dt of the polynomials c (n_int, deg+1, nm)."""
    p = np.arange(1, c.shape[1])[None, :, None]
    return c[:, 1:, :] * p


def upward_flips(w: np.ndarray) -> np.ndarray:
    """The modes' sign convention (both methods): a mode's first excursion from the left end
    (its first deflection sample above 1e-3 of its largest) is upward. ``w``: deflections
    (n_points, n_modes) from the left end; returns which modes to negate (n_modes,) bool."""
    out = np.zeros(w.shape[1], dtype=bool)
    for i in range(w.shape[1]):
        col = w[:, i]
        j = np.argmax(np.abs(col) > 1e-3 * np.abs(col).max())
        out[i] = col[j] < 0
    return out


def quintic_hermite(h, f0, f1):
    """Coefficients (n_int, 6, nm) in t in [0, h] matching value, slope, curvature
    ``f0`` = (n_int, 3, nm) at t = 0 and ``f1`` at t = h."""
    h = np.asarray(h, dtype=float)[:, None]
    a0, a1, a2 = f0[:, 0], f0[:, 1], 0.5 * f0[:, 2]
    d0 = f1[:, 0] - (a0 + h * (a1 + h * a2))
    d1 = (f1[:, 1] - (a1 + 2.0 * h * a2)) * h
    d2 = (f1[:, 2] - 2.0 * a2) * h * h
    a3 = (10.0 * d0 - 4.0 * d1 + 0.5 * d2) / h**3
    a4 = (-15.0 * d0 + 7.0 * d1 - d2) / h**4
    a5 = (6.0 * d0 - 3.0 * d1 + 0.5 * d2) / h**5
    return np.stack([a0, a1, a2, a3, a4, a5], axis=1)


class Pieces(NamedTuple):
    """A basis's piecewise-polynomial mode data: ``breaks`` (n_int + 1,) m, ascending from 0
    to the length; ``value``, ``slope``, ``curvature`` (n_int, deg + 1 - d, n_modes): the
    coefficients of the mode values and of their first and second derivatives on each
    interval, in the local coordinate t = x - breaks[i] (m), lowest power first."""

    breaks: np.ndarray
    value: np.ndarray
    slope: np.ndarray
    curvature: np.ndarray

    def coefs(self, deriv: int) -> np.ndarray:
        """The coefficients of derivative ``deriv`` (0, 1 or 2)."""
        return self[1 + deriv]


class BeamModes(ModalBasis):
    """Mass-normalised modes of a :class:`~vbi_ros.physics.beam.Beam`.

    ``omega`` rad/s (ascending), ``length`` m, ``method`` ("exact" or "fe"), ``info`` (dict of
    solver details). ``shape(x, deriv)`` gives (n_modes, len(x)) values (deriv 0), slopes (1,
    1/m) or curvatures (2, 1/m^2); 0 outside [0, length]. At a crack the value from the right
    of the crack is returned for the slope. ``pieces`` (:class:`Pieces`) is the piecewise
    data itself (for compiled evaluators); ``solution`` the method's own solution, kept for
    checks (exact: ``(member model, omega, member coefficients)``, fe: ``(mesh, K, M,
    eigenvectors)``; None after :meth:`truncate`).
    """

    def __init__(self, omega, length, breaks, coefs, method: str, info: dict | None = None,
                 solution: Any = None):
        self.omega = np.asarray(omega, dtype=float)
        self.length = float(length)
        self.method = method
        self.info = dict(info or {})
        self.solution = solution
        breaks = np.ascontiguousarray(breaks, dtype=float)
        c0 = np.ascontiguousarray(coefs, dtype=float)
        c1 = _derivative_coefs(c0)
        c2 = _derivative_coefs(c1)
        self._pieces = Pieces(breaks, c0, np.ascontiguousarray(c1), np.ascontiguousarray(c2))
        self._inner = breaks[1:-1]
        self._powers = np.arange(c0.shape[1])

    @property
    def pieces(self) -> Pieces:
        """The piecewise-polynomial data (breaks m, coefficients per derivative)."""
        return self._pieces

    @property
    def breaks(self) -> np.ndarray:
        """Interval ends (n_int + 1,) m of the piecewise data."""
        return self._pieces.breaks

    def shape(self, x, deriv=0):
        if deriv not in (0, 1, 2):
            raise InputError(f"deriv must be 0, 1 or 2, got {deriv}")
        x = np.atleast_1d(np.asarray(x, dtype=float))
        c = self._pieces.coefs(deriv)
        idx = np.searchsorted(self._inner, x, side="right")
        t = x - self._pieces.breaks[idx]
        out = np.einsum("pk,pkm->mp", t[:, None] ** self._powers[: c.shape[1]], c[idx])
        if x.size and (x.min() < 0.0 or x.max() > self.length):
            out[:, (x < 0.0) | (x > self.length)] = 0.0
        return out

    def combine(self, x, coords) -> np.ndarray:
        """``sum_m coords[f, m] phi_m(x[f, p])``: (F, P) deflections (m, for modal
        coordinates ``coords`` (F, n_modes)) at points ``x`` (F, P) m; 0 off the beam.
        Element by element in a fixed order (no BLAS or einsum), so a frame gets the same
        bits whether it is evaluated alone or with others."""
        x = np.asarray(x, dtype=float)
        q = np.asarray(coords, dtype=float)
        c = self._pieces.value
        idx = np.searchsorted(self._inner, x, side="right")
        t = x - self._pieces.breaks[idx]
        cs = c[idx]                                   # (F, P, deg+1, n_modes)
        d = cs[..., 0] * q[:, None, None, 0]
        for m in range(1, c.shape[2]):
            d = d + cs[..., m] * q[:, None, None, m]  # (F, P, deg+1)
        w = d[..., -1]
        for k in range(c.shape[1] - 2, -1, -1):
            w = w * t + d[..., k]
        return np.where((x < 0.0) | (x > self.length), 0.0, w)

    def truncate(self, n):
        if not 1 <= n <= self.n_modes:
            raise InputError(f"n must be between 1 and {self.n_modes}, got {n}")
        return BeamModes(self.omega[:n], self.length, self._pieces.breaks,
                         self._pieces.value[:, :, :n], self.method, self.info)
