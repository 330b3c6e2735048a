"""Accuracy and stability of the Newmark(beta, gamma) step the coupled solver takes, from its
amplification matrix on the undamped oscillator ``u'' + omega^2 u = 0`` (``W = omega*dt``).

    period_error(W, beta, gamma) -> float      # T_numerical / T - 1 (inf: unstable)
    critical_omega_dt(beta, gamma) -> float    # stability limit of W (inf: unconditional)
    unconditionally_stable(beta, gamma) -> bool
"""
from __future__ import annotations

import math

import numpy as np

from vbi_ros.errors import InputError

__all__ = ["amplification_matrix", "period_error", "unconditionally_stable", "critical_omega_dt"]


def amplification_matrix(omega_dt: float, beta: float = 0.25, gamma: float = 0.5) -> np.ndarray:
    """The 2x2 matrix taking the state (u, dt*v) over one undamped Newmark step."""
    # u1 (1 + b W^2) = (1 - (1/2 - b) W^2) u0 + V0;  V1 = V0 - W^2 ((1 - g) u0 + g u1)
    W2 = omega_dt**2
    a11 = (1.0 - (0.5 - beta) * W2) / (1.0 + beta * W2)
    a12 = 1.0 / (1.0 + beta * W2)
    return np.array([[a11, a12],
                     [-W2 * (1.0 - gamma) - gamma * W2 * a11, 1.0 - gamma * W2 * a12]])


def period_error(omega_dt: float, beta: float = 0.25, gamma: float = 0.5) -> float:
    """Relative period error T_numerical/T - 1 of undamped Newmark(beta, gamma) at omega*dt
    (from the amplification matrix; > 0 elongation, < 0 shortening); inf if the step is
    unstable or non-oscillatory."""
    if not (math.isfinite(omega_dt) and omega_dt >= 0):
        raise InputError(f"omega*dt must be finite and >= 0, got {omega_dt}")
    if omega_dt == 0:
        return 0.0
    lam = np.linalg.eigvals(amplification_matrix(omega_dt, beta, gamma))
    if np.max(np.abs(lam)) > 1.0 + 1e-12 or abs(lam[0].imag) < 1e-300:
        return math.inf
    return omega_dt / abs(np.angle(lam[0])) - 1.0


def unconditionally_stable(beta: float, gamma: float) -> bool:
    """True if undamped Newmark(beta, gamma) is stable for every omega*dt."""
    return beta >= (gamma + 0.5) ** 2 / 4.0


def critical_omega_dt(beta: float, gamma: float) -> float:
    """Stability limit of omega*dt for undamped Newmark (inf if unconditionally stable)."""
    d = gamma / 2.0 - beta
    if unconditionally_stable(beta, gamma) or d <= 0:
        return math.inf
    return 1.0 / math.sqrt(d)
