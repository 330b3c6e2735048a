"""The interface between a bridge's modal analysis and everything that uses its modes.

A :class:`ModalBasis` holds the first ``n`` natural circular frequencies of a bridge and its
mass-normalised mode shapes, evaluable (with slope and curvature) at any position ``x``.
The coupled solver, the sensors and the plots use only this interface.
"""
from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from vbi_ros.errors import InputError

__all__ = ["ModalBasis", "SimplySupportedModes"]


class ModalBasis(ABC):
    """Mass-normalised modes of a beam of length :attr:`length` (m).

    ``shape(x, deriv)`` returns an array of shape ``(n_modes, len(x))``: the mode shapes
    (deriv 0, dimensionless per sqrt(kg)), slopes (1, 1/m), or curvatures (2, 1/m^2) at ``x``.
    Normalisation: ``integral(m(x) phi_i phi_j dx) = delta_ij`` (kg^-1 units folded into phi),
    so that ``Phi^T M Phi = I`` and ``Phi^T K Phi = diag(omega**2)``.
    """

    #: natural circular frequencies, rad/s, ascending, shape (n_modes,)
    omega: np.ndarray
    #: overall length of the bridge, m (x runs from 0 to length)
    length: float

    @abstractmethod
    def shape(self, x: np.ndarray | float, deriv: int = 0) -> np.ndarray:
        """Mode shapes (deriv=0), slopes (1) or curvatures (2) at ``x`` (m): ``(n_modes, len(x))``.

        Positions outside ``[0, length]`` give 0 (the deck ends; the road is rigid there).
        """

    @property
    def n_modes(self) -> int:
        return int(len(self.omega))

    @property
    def frequencies_hz(self) -> np.ndarray:
        return self.omega / (2.0 * np.pi)

    def truncate(self, n: int) -> "ModalBasis":
        """The first ``n`` modes as a new basis."""
        return _Truncated(self, n)


class _Truncated(ModalBasis):
    def __init__(self, base: ModalBasis, n: int):
        if not 1 <= n <= base.n_modes:
            raise InputError(f"n must be between 1 and {base.n_modes}, got {n}")
        self._base, self._n = base, n
        self.omega = base.omega[:n].copy()
        self.length = base.length

    def shape(self, x, deriv=0):
        return self._base.shape(x, deriv)[: self._n]


class SimplySupportedModes(ModalBasis):
    """Closed-form modes of a uniform, intact, simply supported beam.

    ``phi_i(x) = sqrt(2 / (m L)) sin(i pi x / L)``, ``omega_i = (i pi / L)^2 sqrt(EI / m)``.

    Parameters
    ----------
    length : span L, m
    EI : flexural rigidity, N m^2
    mass_per_length : m, kg/m
    n_modes : number of modes kept
    """

    def __init__(self, length: float, EI: float, mass_per_length: float, n_modes: int = 10):
        if length <= 0 or EI <= 0 or mass_per_length <= 0:
            raise InputError("length, EI and mass_per_length must be > 0")
        if n_modes < 1:
            raise InputError(f"n_modes must be >= 1, got {n_modes}")
        self.length = float(length)
        self.EI = float(EI)
        self.mass_per_length = float(mass_per_length)
        i = np.arange(1, n_modes + 1)
        self._k = i * np.pi / self.length
        self.omega = self._k**2 * np.sqrt(self.EI / self.mass_per_length)
        self._a = np.sqrt(2.0 / (self.mass_per_length * self.length))

    def shape(self, x, deriv=0):
        x = np.atleast_1d(np.asarray(x, dtype=float))
        kx = np.outer(self._k, x)
        if deriv == 0:
            out = np.sin(kx)
        elif deriv == 1:
            out = self._k[:, None] * np.cos(kx)
        elif deriv == 2:
            out = -(self._k[:, None] ** 2) * np.sin(kx)
        else:
            raise InputError(f"deriv must be 0, 1 or 2, got {deriv}")
        out *= self._a
        out[:, (x < 0) | (x > self.length)] = 0.0
        return out
