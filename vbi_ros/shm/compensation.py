"""Removing the environmental and operational effects from tracked frequencies.

Two measured covariates per window explain most of the day-to-day change of an intact
bridge's identified frequencies:

- the temperature T (deg C: the mean of the temperature samples in the window), through the
  modulus of elasticity;
- the vibration level V = log10 of the RMS acceleration (m/s^2, the mean square over the
  window's accelerometers): traffic. Vehicles on the deck add mass and excite the bridge
  harder, and both move the identified frequencies (on the monitoring-day bridge mode 1 by
  about +0.6 % from night to rush hour, benchmarks/bench_shm_bias.py). Traffic and
  temperature rise together every morning, so a model of temperature alone, trained from
  midnight, takes part of the traffic effect for temperature (mode 1: -0.035 %/K instead of
  the true -0.15 %/K) and then drifts all afternoon.

For each track, a plane f = b0 + b1 T + b2 V (least squares) is fitted over the training
windows where the track was found and the covariates are known. A covariate that is missing
(no temperature topic) or constant over training is left out; with neither, the model is the
training mean. The residual of a window is f minus the model's prediction.

A prediction is uncertain by the fitted plane's own error, the more so the further the
window's covariates are from the training ones: the residual's covariance is the training
residual covariance times 1 + x0' (X'X)^-1 x0 (the regression's leverage; X the training
design [1, T, V], x0 the window's row). :meth:`inflation` returns that factor relative to
its value at the training centroid (1 + 1/N), so the control chart's limit stays right when
monitoring extrapolates beyond the training conditions.
"""
from __future__ import annotations

import numpy as np

__all__ = ["COVARIATES", "EnvironmentModel", "vibration_level"]

#: the covariates, in the column order of :meth:`EnvironmentModel.fit`
COVARIATES = ("temperature_c", "vibration_log10")


def vibration_level(data) -> float:
    """log10 of the RMS acceleration (m/s^2) of a window ``data`` (n, sensors): the mean
    square over all samples and sensors, the mean removed per sensor; NaN for no data."""
    x = np.asarray(data, dtype=float)
    if x.size == 0:
        return float("nan")
    x = x.reshape(len(x), -1)
    ms = float(np.mean((x - x.mean(axis=0)) ** 2))
    return float(np.log10(np.sqrt(ms))) if ms > 0 else float("nan")


class EnvironmentModel:
    """Per-track linear model of frequency on the covariates, fitted once on training data."""

    def __init__(self) -> None:
        self.coef: np.ndarray = np.zeros((0, 1))   # (p, 1 + used) per track
        self.used: tuple[int, ...] = ()            # covariate columns in the model
        self.n = 0
        self._xtx_inv: np.ndarray = np.zeros((1, 1))

    @property
    def uses_temperature(self) -> bool:
        return 0 in self.used

    def fit(self, freqs: np.ndarray, covariates: np.ndarray) -> EnvironmentModel:
        """``freqs`` (N, p) Hz with NaN where a track was missing; ``covariates`` (N, 2):
        :data:`COVARIATES` per window, NaN where unknown."""
        cov = np.asarray(covariates, dtype=float).reshape(-1, len(COVARIATES))
        freqs = np.asarray(freqs, dtype=float).reshape(len(cov), -1)
        p = freqs.shape[1]
        self.used = tuple(j for j in range(cov.shape[1])
                          if np.isfinite(cov[:, j]).sum() >= 3
                          and np.ptp(cov[np.isfinite(cov[:, j]), j]) > 0)
        known = np.all(np.isfinite(cov[:, list(self.used)]), axis=1)
        X = self._rows(cov)
        self.n = int(known.sum())
        self._xtx_inv = np.linalg.pinv(X[known].T @ X[known]) if self.n else \
            np.zeros((X.shape[1], X.shape[1]))
        self.coef = np.full((p, X.shape[1]), np.nan)
        for k in range(p):
            ok = np.isfinite(freqs[:, k])
            rows = ok & known
            if rows.sum() > X.shape[1]:
                self.coef[k] = np.linalg.lstsq(X[rows], freqs[rows, k], rcond=None)[0]
            elif ok.any():   # too few windows with the covariates: the mean
                self.coef[k] = 0.0
                self.coef[k, 0] = float(np.mean(freqs[ok, k]))
        return self

    def _rows(self, covariates) -> np.ndarray:
        cov = np.asarray(covariates, dtype=float).reshape(-1, len(COVARIATES))
        return np.column_stack([np.ones(len(cov))] + [cov[:, j] for j in self.used])

    def predict(self, x) -> np.ndarray:
        """Expected frequencies (p,) for one window's covariates ``x`` (2,); NaN when a
        covariate the model uses is unknown."""
        row = self._rows(x)[0]
        if not np.all(np.isfinite(row)):
            return np.full(len(self.coef), np.nan)
        return self.coef @ row

    def design(self, covariates) -> np.ndarray:
        """(N, k) regressors of windows with ``covariates`` (N, 2): [1, used covariates]
        (the control chart's limit accounts for the degrees of freedom they take); an
        unknown value is replaced by the mean of its column."""
        X = self._rows(covariates)
        return np.where(np.isfinite(X), X, np.nanmean(X, axis=0))

    def inflation(self, x) -> float:
        """(1 + x0' (X'X)^-1 x0) / (1 + 1/N): 1 at the training centroid and without
        covariates (or with one unknown)."""
        row = self._rows(x)[0]
        if not self.used or not self.n or not np.all(np.isfinite(row)):
            return 1.0
        base = 1.0 + 1.0 / self.n
        return float((1.0 + row @ self._xtx_inv @ row) / base)

    def residual(self, freqs: np.ndarray, x) -> np.ndarray:
        """``freqs`` minus the model's expectation (Hz), NaN where either is unknown."""
        return np.asarray(freqs, dtype=float) - self.predict(x)
