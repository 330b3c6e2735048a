"""The dt warning: the scenario's time step against the Newmark accuracy and stability rules
of :mod:`vbi_ros.physics.newmark` (their home; re-exported here under the names this API
has always had)."""
from __future__ import annotations

import math

from vbi_ros.physics.newmark import critical_omega_dt as _newmark_critical
from vbi_ros.physics.newmark import period_error as newmark_period_error

#: relative period elongation of the highest mode kept above which dt_warning warns (1 %)
PERIOD_ERROR_WARN = 0.01

__all__ = ["PERIOD_ERROR_WARN", "_newmark_critical", "dt_warning", "newmark_period_error"]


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
