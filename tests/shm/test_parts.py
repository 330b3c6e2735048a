"""The pipeline's parts against independent answers (no pyOMA2 needed here)."""
import numpy as np
import pytest
from scipy import stats

from vbi_ros.errors import ConfigError
from vbi_ros.shm.alarm import ALARM, NORMAL, AlarmState
from vbi_ros.shm.compensation import EnvironmentModel, vibration_level
from vbi_ros.shm.config import MonitorConfig
from vbi_ros.shm.identify import Mode, mac, real_shape
from vbi_ros.shm.indicator import Hotelling, overlap_correlation, phase2_limits
from vbi_ros.shm.tracking import build_tracks, match, track_frequencies
from vbi_ros.shm.windows import WindowBuffer


def _feed(buf, t, data, chunks):
    out = []
    edges = np.concatenate([[0], np.sort(chunks), [len(t)]]).astype(int)
    for a, b in zip(edges[:-1], edges[1:]):
        for k, ch in enumerate(buf.channels):
            out += buf.push(ch, t[a:b], data[a:b, k])
    return out


def test_windows_end_on_multiples_of_the_step_whatever_the_chunking():
    fs, n = 20.0, 20 * 47
    t = 0.35 + np.arange(n) / fs                # starts off the grid
    data = np.random.default_rng(0).standard_normal((n, 2))
    whole = _feed(WindowBuffer(["a", "b"], 10.0, 5.0), t, data, [])
    rng = np.random.default_rng(1)
    pieces = _feed(WindowBuffer(["a", "b"], 10.0, 5.0), t, data,
                   rng.choice(np.arange(1, n), 40, replace=False))
    # first window starts at the first multiple of 5 s at/after 0.35 s: [5, 15) ... [35, 45)
    assert [w.t_end for w in whole] == [15.0, 20.0, 25.0, 30.0, 35.0, 40.0, 45.0]
    assert len(pieces) == len(whole)
    for a, b in zip(whole, pieces):
        assert (a.index, a.t_start, a.fs) == (b.index, b.t_start, b.fs) == (a.index, a.t_start, 20.0)
        np.testing.assert_array_equal(a.data, b.data)
        # the samples are exactly those with start - dt/2 <= t < end - dt/2
        sel = (t >= a.t_start - 0.025) & (t < a.t_end - 0.025)
        np.testing.assert_array_equal(a.data, data[sel])
        assert a.data.shape == (200, 2)


def test_a_gap_skips_the_windows_it_touches_and_never_pads():
    fs = 10.0
    t = np.arange(300) / fs
    keep = (t < 12.0) | (t >= 12.5)
    buf = WindowBuffer(["a"], 5.0, 5.0)
    got = buf.push("a", t[keep], np.ones(keep.sum()))
    assert [w.t_end for w in got] == [5.0, 10.0, 20.0, 25.0, 30.0]   # last sample 29.9 s
    assert [k for k, _ in buf.skipped] == [3] and "45 of 50" in buf.skipped[0][1]


def test_window_errors_are_one_line():
    buf = WindowBuffer(["a"], 5.0, 5.0)
    buf.push("a", np.arange(20) / 10.0, np.zeros(20))
    with pytest.raises(ConfigError, match="must increase"):
        buf.push("a", [1.0], [0.0])
    with pytest.raises(ConfigError, match="unknown channel"):
        buf.push("b", [1.0], [0.0])
    with pytest.raises(ConfigError, match="step_s"):
        MonitorConfig(window_s=10, step_s=20)
    with pytest.raises(ConfigError, match="training_windows 1 must be >= 3"):
        MonitorConfig(training_windows=1)


def test_real_shape_and_mac():
    phi = np.array([0.5, -1.0, 0.25]) * np.exp(1j * 0.7)     # a rotated real mode
    np.testing.assert_allclose(real_shape(phi), [-0.5, 1.0, -0.25], atol=1e-12)
    assert mac([1, 2, 3], [-2, -4, -6]) == pytest.approx(1.0)
    assert mac([1, 0], [0, 1]) == 0.0


def test_hotelling_phase_ii_limit_gives_the_false_alarm_rate():
    """Independent answer: for Gaussian data the Phase II UCL (estimated mean and covariance
    from N windows) is exceeded by a new window with probability alpha, unconditionally;
    Monte Carlo over 4000 training sets, each scored on one new window."""
    rng = np.random.default_rng(7)
    alpha, n, p, trials = 0.05, 20, 3, 4000
    cov = np.array([[1.0, 0.3, 0.0], [0.3, 2.0, 0.5], [0.0, 0.5, 0.5]])
    chol = np.linalg.cholesky(cov)
    hits = 0
    for _ in range(trials):
        x = rng.standard_normal((n + 1, p)) @ chol.T + [2.7, 4.8, 6.4]
        chart = Hotelling(alpha).fit(x[:n])
        t2, ucl, dof = chart.score(x[n])
        hits += t2 > ucl
        assert dof == 3
    sigma = np.sqrt(alpha * (1 - alpha) / trials)
    assert abs(hits / trials - alpha) < 4 * sigma


def _overlapping_window_features(rng, sets, n_windows, m, p):
    """Features known by construction: each window's value is the mean of m white cells
    (one cell per step), consecutive windows sharing m - 1 cells (overlap (m-1)/m)."""
    cells = rng.standard_normal((sets, n_windows + m - 1, p))
    c = np.concatenate([np.zeros((sets, 1, p)), np.cumsum(cells, axis=1)], axis=1)
    return (c[:, m:] - c[:, :-m]) / np.sqrt(m)


@pytest.mark.parametrize("n, m, p, alpha", [(30, 4, 6, 0.01), (30, 4, 1, 0.01),
                                             (60, 10, 3, 0.01), (30, 4, 3, 0.002)])
def test_phase2_limit_of_overlapping_windows_gives_the_false_alarm_rate(n, m, p, alpha):
    """Independent answer: training windows overlapping by (m-1)/m (window m steps long,
    one step apart), features = window means of white noise, so correlated exactly as the
    overlap; a new, independent window exceeds the limit with probability alpha (binomial
    bound over 40000 training sets, each scored on one new window; generated here by a
    different construction and seed than the limit's Monte Carlo). The classical limit for
    independent windows is exceeded far more often (the intact monitoring-hour's alarm)."""
    step, window = 30.0, 30.0 * m
    times = window + step * np.arange(n)
    limits = phase2_limits(times, window, p, alpha)
    chart = Hotelling(alpha, window_s=window).fit(
        np.random.default_rng(0).standard_normal((n, p)), times)
    np.testing.assert_array_equal(chart.limits, limits)
    rng = np.random.default_rng(101)
    trials, hits, classic = 40000, 0, 0
    ucl_classic = p * (n + 1) * (n - 1) / (n * (n - p)) * stats.f.ppf(1 - alpha, p, n - p)
    for k in range(0, trials, 4000):
        x = _overlapping_window_features(rng, 4000, n, m, p) * [1.0, 2.0, 0.5, 3.0, 1.0, 1.5][:p]
        new = rng.standard_normal((4000, p)) * [1.0, 2.0, 0.5, 3.0, 1.0, 1.5][:p]
        d = new - x.mean(axis=1)
        xc = x - x.mean(axis=1, keepdims=True)
        cov = np.einsum("sij,sik->sjk", xc, xc) / (n - 1)
        t2 = np.einsum("sj,sj->s", d, np.linalg.solve(cov, d[..., None])[..., 0])
        hits += int(np.sum(t2 > limits[p - 1]))
        classic += int(np.sum(t2 > ucl_classic))
    sigma = np.sqrt(alpha * (1 - alpha) / trials)
    # 4 sigma of the test's binomial count plus the limit's own Monte Carlo error (its
    # quantile uses >= 400 draws beyond it: ~5 % of alpha)
    assert abs(hits / trials - alpha) < 4 * sigma + 0.1 * alpha, hits / trials
    if p > 1:
        assert classic / trials > 3 * alpha


def test_phase2_limit_without_overlap_is_the_classical_closed_form():
    from scipy import stats as st
    times = 60.0 * np.arange(1, 21)
    lim = phase2_limits(times, 60.0, 3, 0.01)
    for p in (1, 2, 3):
        n = 20
        assert lim[p - 1] == pytest.approx(p * (n + 1) * (n - 1) / (n * (n - p))
                                           * st.f.ppf(0.99, p, n - p), rel=1e-12)
    assert overlap_correlation([0.0, 30.0, 90.0, 200.0], 120.0)[0].tolist() == \
        [1.0, 0.75, 0.25, 0.0]


def test_hotelling_scores_a_subset_and_drops_rarely_found_tracks():
    rng = np.random.default_rng(3)
    r = rng.standard_normal((12, 3))
    r[::2, 2] = np.nan                       # track 2 in 6 of 12 windows
    r[1:, 1] = np.nan                        # track 1 in 1 window: dropped
    chart = Hotelling(0.01).fit(r)
    assert list(chart.keep) == [0, 2] and chart.n == 6
    t2, ucl, dof = chart.score([0.5, 9.0, np.nan])
    assert dof == 1
    assert t2 == pytest.approx((0.5 - chart.mean[0]) ** 2 / chart.cov[0, 0])
    from scipy import stats
    assert ucl == pytest.approx(7 * 5 / (6 * 5) * stats.f.ppf(0.99, 1, 5))


def test_environment_model_recovers_a_linear_law_and_falls_back_to_the_mean():
    rng = np.random.default_rng(2)
    temps = rng.uniform(-5, 30, 50)
    vib = rng.uniform(-3.5, -2.0, 50)              # log10 RMS acceleration
    cov = np.column_stack([temps, vib])
    f = np.column_stack([2.7 * (1 - 0.002 * (temps - 10)) + 0.004 * vib, np.full(50, 4.8)])
    m = EnvironmentModel().fit(f, cov)
    assert m.uses_temperature and m.used == (0, 1)
    np.testing.assert_allclose(m.coef[0], [2.7 * 1.02, -0.0054, 0.004], atol=1e-12)
    np.testing.assert_allclose(m.residual(f[0], cov[0]), 0.0, atol=1e-12)
    # with temperature alone the leverage is the textbook line's: 1 + 1/N + (T - Tm)^2 / Sxx
    mt = EnvironmentModel().fit(f, np.column_stack([temps, np.full(50, np.nan)]))
    assert mt.used == (0,)
    tm, sxx = temps.mean(), np.sum((temps - temps.mean()) ** 2)
    assert mt.inflation([tm, np.nan]) == pytest.approx(1.0)
    assert mt.inflation([tm + 20, -2.0]) == pytest.approx((1 + 1 / 50 + 400 / sxx) / (1 + 1 / 50))
    # with both: 1 + 1/N + d' S^-1 d (d: deviation from the centroid, S: the centred
    # cross-product matrix), an independent form of x0'(X'X)^-1 x0
    d = np.array([25.0, -1.0]) - cov.mean(axis=0)
    S = (cov - cov.mean(axis=0)).T @ (cov - cov.mean(axis=0))
    assert m.inflation(cov.mean(axis=0)) == pytest.approx(1.0)
    assert m.inflation([25.0, -1.0]) == pytest.approx(
        (1 + 1 / 50 + d @ np.linalg.solve(S, d)) / (1 + 1 / 50))
    assert m.design(cov).shape == (50, 3)
    # an unknown covariate the model uses: no prediction; without any: the training mean
    assert np.all(np.isnan(m.predict([np.nan, -2.0])))
    m0 = EnvironmentModel().fit(f, np.full((50, 2), np.nan))
    assert m0.used == () and not m0.uses_temperature
    assert m0.inflation([35.0, -1.0]) == 1.0
    np.testing.assert_allclose(m0.predict([np.nan, np.nan]), f.mean(axis=0))


def test_vibration_level_is_log10_of_the_rms_about_the_mean():
    rng = np.random.default_rng(3)
    x = np.column_stack([0.01 * rng.standard_normal(4000) + 0.3,
                         0.03 * rng.standard_normal(4000) - 9.81])
    ms = np.mean(np.var(x, axis=0))
    assert vibration_level(x) == pytest.approx(0.5 * np.log10(ms), rel=1e-12)
    assert np.isnan(vibration_level(np.zeros((0, 2)))) and np.isnan(vibration_level(np.ones((5, 2))))


def test_alarm_debounces_and_clears():
    a = AlarmState(alarm_after=2, clear_after=2)
    seq = [True, False, True, True, None, True, False, False, True]
    states = [a.update(x, float(k)) for k, x in enumerate(seq)]
    assert states == [NORMAL, NORMAL, NORMAL, ALARM, ALARM, ALARM, ALARM, NORMAL, NORMAL]


def test_tracking_by_frequency_and_mac():
    cfg = MonitorConfig(training_windows=3)
    s1, s2 = (0.7, 1.0, 0.7), (1.0, 0.0, -1.0)
    train = [[Mode(2.70, 0.01, s1), Mode(4.80, 0.01, s2)],
             [Mode(2.71, 0.01, s1), Mode(4.79, 0.01, s2), Mode(9.0, 0.2, s1)],
             [Mode(2.69, 0.01, s1)]]
    tracks = build_tracks(train, cfg)
    assert [round(t.f_ref, 3) for t in tracks] == [2.70, 4.795]      # 9 Hz: 1 of 3 windows
    # a window listing the modes out of order, one spurious, a shape that fails the MAC
    modes = [Mode(4.70, 0.01, s2), Mode(2.66, 0.01, s1), Mode(2.9, 0.01, s2)]
    got = match(modes, tracks, cfg)
    assert [k for k, _ in got] == [1, 0, None]
    np.testing.assert_array_equal(track_frequencies(modes, got, 2), [2.66, 4.70])
    assert tracks[0].f_last == 2.66                  # the track follows the drift
    far = match([Mode(2.66 * 1.06, 0.01, s1)], tracks, cfg)
    assert far == [(None, None)]                     # beyond freq_tol of the last value


def test_phase2_limit_counts_the_degrees_of_freedom_of_the_temperature_regression():
    """Independent answer: residuals of a straight-line fit on a covariate over overlapping
    windows (features built as window means of white noise); a new window at the
    covariate's mean exceeds the limit with probability alpha; the limit without the
    regression's degree of freedom is exceeded more often."""
    n, m, p, alpha = 30, 4, 3, 0.01
    times = 120.0 + 30.0 * np.arange(n)
    temp = np.sin(np.arange(n) / 5.0)
    design = np.column_stack([np.ones(n), temp])
    lim = phase2_limits(times, 120.0, p, alpha, design)
    lim_mean = phase2_limits(times, 120.0, p, alpha)
    assert lim[p - 1] > lim_mean[p - 1]
    q, _ = np.linalg.qr(design)
    rng = np.random.default_rng(202)
    hits = hits_mean = 0
    trials = 40000
    for _ in range(trials // 4000):
        x = _overlapping_window_features(rng, 4000, n, m, p)
        e = x - np.einsum("ik,skj->sij", q, np.einsum("ik,sij->skj", q, x))
        cov = np.einsum("sij,sik->sjk", e, e) / (n - 1)
        d = rng.standard_normal((4000, p)) - x.mean(axis=1)
        t2 = np.einsum("sj,sj->s", d, np.linalg.solve(cov, d[..., None])[..., 0])
        hits += int(np.sum(t2 > lim[p - 1]))
        hits_mean += int(np.sum(t2 > lim_mean[p - 1]))
    sigma = np.sqrt(alpha * (1 - alpha) / trials)
    assert abs(hits / trials - alpha) < 4 * sigma + 0.1 * alpha, hits / trials
    assert hits_mean / trials > alpha + 4 * sigma
