"""Removing the environmental (temperature) effect from tracked frequencies.

For each track, a straight line f = a + b T (least squares) is fitted over the training
windows where the track was found and a temperature was measured (T = the mean of the
temperature samples in the window, deg C). The residual of a window is f - (a + b T).
Without temperature (no topic, or a constant temperature over training) b = 0 and a is the
training mean: the residual is the deviation from the training mean.

A prediction at a temperature T is uncertain by the fitted line's own error, more so the
further T is from the training temperatures: the residual's covariance is the training
residual covariance times 1 + 1/N + (T - Tm)^2 / Sxx (the regression's leverage; Tm, Sxx: mean
and sum of squared deviations of the training temperatures). :meth:`inflation` returns that
factor relative to its value without temperature (1 + 1/N), so the control chart's limit
stays right when monitoring extrapolates beyond the training temperatures.
"""
from __future__ import annotations

import numpy as np


class TemperatureModel:
    """Per-track linear model of frequency on temperature, fitted once on training data."""

    def __init__(self) -> None:
        self.a: np.ndarray = np.zeros(0)
        self.b: np.ndarray = np.zeros(0)
        self.uses_temperature = False
        self.n = 0
        self.t_mean = float("nan")
        self.sxx = 0.0

    def fit(self, freqs: np.ndarray, temps: np.ndarray) -> TemperatureModel:
        """``freqs`` (N, p) Hz with NaN where a track was missing; ``temps`` (N,) deg C, NaN
        where unknown."""
        freqs = np.asarray(freqs, dtype=float).reshape(len(temps), -1)
        temps = np.asarray(temps, dtype=float)
        p = freqs.shape[1]
        self.a, self.b = np.full(p, np.nan), np.zeros(p)
        has_t = np.isfinite(temps)
        self.uses_temperature = bool(has_t.sum() >= 3 and np.ptp(temps[has_t]) > 0)
        if self.uses_temperature:
            self.n = int(has_t.sum())
            self.t_mean = float(np.mean(temps[has_t]))
            self.sxx = float(np.sum((temps[has_t] - self.t_mean) ** 2))
        for k in range(p):
            ok = np.isfinite(freqs[:, k])
            if not ok.any():
                continue
            both = ok & has_t
            if self.uses_temperature and both.sum() >= 3 and np.ptp(temps[both]) > 0:
                self.b[k], self.a[k] = np.polyfit(temps[both], freqs[both, k], 1)
            else:
                self.a[k] = float(np.mean(freqs[ok, k]))
        return self

    def predict(self, temperature: float) -> np.ndarray:
        """Expected frequencies (p,) at ``temperature`` (deg C). A model fitted without
        temperature returns the training means whatever the argument; one fitted with it
        returns NaN for an unknown (NaN/None) temperature."""
        if not self.uses_temperature:
            return self.a.copy()
        if temperature is None or not np.isfinite(temperature):
            return np.full_like(self.a, np.nan)
        return self.a + self.b * float(temperature)

    def design(self, temps) -> np.ndarray:
        """(N, k) regressors of windows at ``temps`` (deg C): [1, T] with temperature, [1]
        without (the control chart's limit accounts for the degrees of freedom they take)."""
        temps = np.asarray(temps, dtype=float).reshape(-1)
        if not self.uses_temperature:
            return np.ones((len(temps), 1))
        return np.column_stack([np.ones(len(temps)), np.where(np.isfinite(temps), temps,
                                                               self.t_mean)])

    def inflation(self, temperature: float) -> float:
        """(1 + 1/N + (T - Tm)^2/Sxx) / (1 + 1/N): 1 without temperature."""
        if not self.uses_temperature or temperature is None or not np.isfinite(temperature):
            return 1.0
        base = 1.0 + 1.0 / self.n
        return (base + (float(temperature) - self.t_mean) ** 2 / self.sxx) / base

    def residual(self, freqs: np.ndarray, temperature: float) -> np.ndarray:
        """``freqs`` minus the model's expectation (Hz), NaN where either is unknown."""
        return np.asarray(freqs, dtype=float) - self.predict(temperature)
