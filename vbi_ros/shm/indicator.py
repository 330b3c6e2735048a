"""Damage indicator: Hotelling T^2 (squared Mahalanobis distance) of a window's frequency
residuals from the training baseline, and its threshold.

Training: mean m and covariance S of the residual vectors of the N training windows where
every retained track was found (tracks are dropped, least often found first, until
N >= p + 2 such windows exist). A window with p' of the tracks found scores
T^2 = (r - m)' S^-1 (r - m) on those p' (the sub-vector and sub-matrix).

Threshold: the upper control limit UCL(p') that an intact window's T^2 exceeds with
probability alpha (``false_alarm_rate``, per window), unconditionally over the training
set. For independent training windows this is the Phase II limit for a new observation
(Tracy, Young & Mason 1992; Montgomery, *Introduction to Statistical Quality Control*,
sec. 11.3): UCL = p'(N+1)(N-1) / (N(N-p')) * F^-1(1 - alpha; p', N - p').

Overlapping windows are not independent: two windows of length w whose ends are d apart
share (w - d) of their samples, and a frequency identified from a window is, to first order,
an average of the window's local contributions (the covariances SSI-cov starts from are
sample averages), so the residuals of windows d apart correlate as R(d) = max(0, 1 - d/w)
(Bartlett's triangle; the intact monitoring-hour's residuals show 0.49-0.77, 0.05-0.59,
-0.2-0.43 at 30, 60, 90 s against 0.75, 0.5, 0.25 for w = 120 s). With 75 % overlap, 30
training windows then carry about as much information on the mean as 8 independent ones, the
covariance S is noisier still, and the classical limit is exceeded by an intact window far
more often than alpha (14 % instead of 1 % for p' = 6: tested). With overlap the limit is
the (1 - alpha) quantile of T^2 under that model -- Gaussian residuals, any mean and
covariance, training rows correlated as R(t_i - t_j), the new window independent of
them -- computed by Monte Carlo once at training (T^2 is affine invariant, so the quantile
depends only on the training windows' times, w, p' and alpha; a fixed seed makes it
reproducible). This is the Phase II limit of Tracy, Young & Mason with the training set's
effective information (for independent windows, step >= window, it is the classical
closed form; tested against an independent simulation of overlapping-window averages).
Overlap between a monitored window and the last training windows only lowers its T^2
(conservative). References on the approach in SHM: Sohn et al. (2000), Worden et al. (2000),
outlier analysis of damage-sensitive features with thresholds from the training data.
"""
from __future__ import annotations

import math

import numpy as np
from scipy import stats

from vbi_ros.errors import ConfigError

__all__ = ["Hotelling", "overlap_correlation", "phase2_limits"]

#: the Monte Carlo's seed (the limits are then a function of their inputs alone)
SEED = 16
#: at least this many T^2 draws beyond the quantile (relative error of alpha ~ 1/sqrt(.))
_TAIL_DRAWS = 400
#: training sets simulated per batch (memory: batch x N x p floats)
_BATCH = 1000


def overlap_correlation(times, window_s: float) -> np.ndarray:
    """(N, N) correlation of the residuals of windows ending at ``times`` (s), ``window_s``
    long: max(0, 1 - |t_i - t_j| / window_s)."""
    t = np.asarray(times, dtype=float)
    return np.maximum(0.0, 1.0 - np.abs(t[:, None] - t[None, :]) / float(window_s))


def _classical(n: int, p: int, alpha: float) -> float:
    return float(p * (n + 1) * (n - 1) / (n * (n - p)) * stats.f.ppf(1.0 - alpha, p, n - p))


def _sampler(times: np.ndarray, window_s: float):
    """A function (rng, sets, p) -> (sets, N, p) standard Gaussian rows correlated as
    :func:`overlap_correlation`: each row the scaled sum of white cells over its window
    (cells of the greatest common step of the window ends and the window length; else a
    Cholesky factor)."""
    t = np.asarray(times, dtype=float)
    grid = [round(x * 1000) for x in np.diff(t)] + [round(window_s * 1000)]
    g = math.gcd(*[int(v) for v in grid]) / 1000.0
    lo = t.min() - window_s
    n_cells = int(round((t.max() - lo) / g))
    ok = (g > 0 and n_cells <= 20000
          and np.allclose((t - lo) / g, np.round((t - lo) / g), atol=1e-6)
          and abs(window_s / g - round(window_s / g)) < 1e-6)
    if ok:
        end = np.round((t - lo) / g).astype(int)
        m = int(round(window_s / g))

        def draw(rng, sets, p):
            e = rng.standard_normal((sets, n_cells + 1, p))
            e[:, 0] = 0.0
            c = np.cumsum(e, axis=1)
            return (c[:, end] - c[:, end - m]) / math.sqrt(m)
        return draw
    chol = np.linalg.cholesky(overlap_correlation(t, window_s) + 1e-12 * np.eye(len(t)))

    def draw_chol(rng, sets, p):
        return np.einsum("ij,sjk->sik", chol, rng.standard_normal((sets, len(t), p)))
    return draw_chol


def phase2_limits(times, window_s: float, p: int, alpha: float, design=None,
                  seed: int = SEED) -> np.ndarray:
    """UCL(p') for p' = 1..p (array index p' - 1) of training windows ending at ``times``
    (s, increasing), ``window_s`` long, for a per-window false-alarm probability ``alpha``.

    ``design`` (N, k): the covariates the residuals were regressed on over the training
    windows, a constant column first (e.g. [1, T]); None: the constant alone (residual =
    deviation from the mean). The training residuals are then the rows' projections off
    the design, so S has N - k degrees of freedom; the new window is taken at the
    covariates' mean (away from it, :meth:`Hotelling.score`'s leverage inflation applies).
    Windows that do not overlap (every spacing >= window_s) with the constant alone give
    the classical closed form; otherwise the Monte Carlo quantile of the module docstring."""
    t = np.asarray(times, dtype=float)
    n = len(t)
    if n <= p:
        raise ValueError(f"{n} training windows cannot give a limit for {p} variables")
    if n > 1 and np.any(np.diff(t) <= 0):
        raise ValueError("training window times must increase")
    x = np.ones((n, 1)) if design is None else np.asarray(design, dtype=float).reshape(n, -1)
    q, _ = np.linalg.qr(x)
    if q.shape[1] == 1 and (n < 2 or np.min(np.diff(t)) >= window_s):
        return np.array([_classical(n, k, alpha) for k in range(1, p + 1)])
    draw = _sampler(t, window_s)
    rng = np.random.default_rng(seed)
    total = max(int(math.ceil(_TAIL_DRAWS / alpha)), 20000)
    sets = min(total, 20000)
    per_set = int(math.ceil(total / sets))
    out = []
    done = 0
    while done < sets:
        b = min(_BATCH, sets - done)
        z = draw(rng, b, p)                                  # (b, n, p) training rows
        mean = z.mean(axis=1)
        d = z - np.einsum("ik,bkj->bij", q, np.einsum("ik,bij->bkj", q, z))   # (I - H) z
        cov = np.einsum("bij,bik->bjk", d, d) / (n - 1)
        chol = np.linalg.cholesky(cov)                       # (b, p, p)
        new = rng.standard_normal((b, per_set, p)) - mean[:, None, :]
        # forward substitution: the first p' components of L^-1 d give T^2 on p' variables
        y = np.empty_like(new)
        for k in range(p):
            acc = new[:, :, k] - np.einsum("bj,bsj->bs", chol[:, k, :k], y[:, :, :k])
            y[:, :, k] = acc / chol[:, k, k][:, None]
        out.append(np.cumsum(y * y, axis=2).reshape(-1, p))
        done += b
    t2 = np.concatenate(out)
    return np.quantile(t2, 1.0 - alpha, axis=0)


class Hotelling:
    """T^2 control chart on residual vectors (training baseline + Phase II limit).

    Args:
        alpha: false-alarm probability per intact window.
        window_s: window length (s); with it and the training windows' end times given to
            :meth:`fit`, the limit accounts for the windows' overlap.
    """

    def __init__(self, alpha: float, window_s: float | None = None):
        self.alpha = float(alpha)
        self.window_s = window_s
        self.keep: np.ndarray = np.zeros(0, dtype=int)   # track indices used
        self.mean = np.zeros(0)
        self.cov = np.zeros((0, 0))
        self.n = 0
        self.limits = np.zeros(0)                        # UCL(p') at index p' - 1

    def fit(self, residuals: np.ndarray, times=None, design=None) -> Hotelling:
        """``residuals`` (N, p) with NaN where a track was missing; ``times`` (N,) the
        training windows' end times (s), or None (independent windows); ``design`` (N, k)
        the covariates the residuals were regressed on, constant first (None: the mean
        alone; see :func:`phase2_limits`)."""
        r = np.asarray(residuals, dtype=float)
        keep = [k for k in range(r.shape[1]) if np.isfinite(r[:, k]).any()]
        while keep:
            rows = np.all(np.isfinite(r[:, keep]), axis=1)
            if rows.sum() >= len(keep) + 2:
                break
            found = np.isfinite(r[:, keep]).sum(axis=0)
            keep.pop(int(np.argmin(found)))
        if not keep:
            raise ConfigError("training found no mode often enough for a T^2 baseline "
                              "(need >= 3 training windows where a tracked mode was found)")
        rows = np.all(np.isfinite(r[:, keep]), axis=1)
        x = r[rows][:, keep]
        self.keep = np.asarray(keep, dtype=int)
        self.n = int(len(x))
        self.mean = x.mean(axis=0)
        self.cov = np.atleast_2d(np.cov(x, rowvar=False))
        if times is None or self.window_s is None:
            self.limits = np.array([_classical(self.n, k, self.alpha)
                                    for k in range(1, len(keep) + 1)])
        else:
            t = np.asarray(times, dtype=float)[rows]
            xd = None if design is None else np.asarray(design, dtype=float)[rows]
            self.limits = phase2_limits(t, float(self.window_s), len(keep), self.alpha, xd)
        return self

    def threshold(self, p: int) -> float:
        """UCL for p variables (NaN for p = 0)."""
        if p < 1 or p > len(self.limits):
            return float("nan")
        return float(self.limits[p - 1])

    def score(self, residual: np.ndarray, inflation: float = 1.0) -> tuple[float, float, int]:
        """(T^2, threshold, p') of one residual vector (all tracks; NaN = missing);
        ``inflation`` scales the covariance (the temperature model's leverage)."""
        r = np.asarray(residual, dtype=float)[self.keep]
        ok = np.isfinite(r)
        p = int(ok.sum())
        if p == 0:
            return float("nan"), float("nan"), 0
        d = r[ok] - self.mean[ok]
        sub = self.cov[np.ix_(ok, ok)] * float(inflation)
        t2 = float(d @ np.linalg.solve(sub, d)) if np.all(np.diag(sub) > 0) else float("inf")
        return t2, self.threshold(p), p
