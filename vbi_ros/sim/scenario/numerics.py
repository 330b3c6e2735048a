"""Newmark time-step numerics: period error, stability limit and the dt warning."""
from __future__ import annotations

import math

import numpy as np

#: relative period elongation of the highest mode kept above which dt_warning warns (1 %)
PERIOD_ERROR_WARN = 0.01


def _amplification(omega_dt: float, beta: float, gamma: float) -> np.ndarray:
    # undamped Newmark on u'' + w^2 u = 0, state (u, dt*v), W = w*dt:
    # u1 (1 + b W^2) = (1 - (1/2 - b) W^2) u0 + V0;  V1 = V0 - W^2 ((1 - g) u0 + g u1)
    W2 = omega_dt**2
    a11 = (1.0 - (0.5 - beta) * W2) / (1.0 + beta * W2)
    a12 = 1.0 / (1.0 + beta * W2)
    return np.array([[a11, a12],
                     [-W2 * (1.0 - gamma) - gamma * W2 * a11, 1.0 - gamma * W2 * a12]])


def newmark_period_error(omega_dt: float, beta: float = 0.25, gamma: float = 0.5) -> float:
    """Relative period error T_numerical/T - 1 of undamped Newmark(beta, gamma) at omega*dt
    (from the amplification matrix; > 0 elongation, < 0 shortening); inf if the step is
    unstable or non-oscillatory."""
    if not (math.isfinite(omega_dt) and omega_dt >= 0):
        raise ValueError(f"omega*dt must be finite and >= 0, got {omega_dt}")
    if omega_dt == 0:
        return 0.0
    lam = np.linalg.eigvals(_amplification(omega_dt, beta, gamma))
    if np.max(np.abs(lam)) > 1.0 + 1e-12 or abs(lam[0].imag) < 1e-300:
        return math.inf
    return omega_dt / abs(np.angle(lam[0])) - 1.0


def _newmark_critical(beta: float, gamma: float) -> float:
    """Stability limit of omega*dt for undamped Newmark (inf if unconditionally stable)."""
    d = gamma / 2.0 - beta
    if beta >= (gamma + 0.5) ** 2 / 4.0 or d <= 0:
        return math.inf
    return 1.0 / math.sqrt(d)


def dt_warning(dt: float, omega_max: float, beta: float = 0.25, gamma: float = 0.5,
               max_period_error: float = PERIOD_ERROR_WARN) -> str | None:
    """A warning if dt (s) is too coarse for the highest mode kept (omega_max, rad/s): the
    Newmark step is unstable, or the mode's period error exceeds max_period_error (1 %:
    omega*dt > 0.3478, fewer than ~18 steps per period, for average acceleration). None if fine."""
    if not (math.isfinite(dt) and dt > 0):
        raise ValueError(f"dt must be finite and > 0 s, got {dt}")
    if not (math.isfinite(omega_max) and omega_max >= 0):
        raise ValueError(f"omega_max must be finite and >= 0 rad/s, got {omega_max}")
    W = omega_max * dt
    err = newmark_period_error(W, beta, gamma)
    if abs(err) <= max_period_error:
        return None
    from scipy.optimize import brentq

    hi = min(W, 0.999 * _newmark_critical(beta, gamma))
    w_ok = brentq(lambda w: abs(newmark_period_error(w, beta, gamma)) - max_period_error, 1e-3, hi,
                  xtol=1e-12)
    dt_ok = w_ok / omega_max
    if not math.isfinite(err):
        return (f"solver.dt: {dt:g} s is unstable for the highest mode kept (omega = "
                f"{omega_max:.4g} rad/s, omega*dt = {W:.3g}); use dt <= {dt_ok:.3g} s or fewer modes")
    return (f"solver.dt: {dt:g} s is coarse for the highest mode kept (omega = {omega_max:.4g} "
            f"rad/s, {omega_max / (2 * math.pi):.4g} Hz): Newmark period error "
            f"{100 * abs(err):.2g} % > {100 * max_period_error:g} %; use dt <= {dt_ok:.3g} s "
            "or fewer modes")
