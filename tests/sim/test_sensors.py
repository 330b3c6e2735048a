"""Sensor signal chain: decimation instants, anti-alias filter, noise, ADC, seeding, streaming."""
import numpy as np
import pytest
from scipy import signal

from vbi_ros.sim.sensors import (
    AA_ATTEN_DB,
    AA_RIPPLE_DB,
    SignalChain,
    design_antialias,
    process_chains,
    sensor_seed,
)

FS = 1000.0  # solver rate, Hz


def run(chain, x, chunks=None):
    """Feed x through chain in the given chunk sizes; return concatenated outputs + global rows."""
    chunks = chunks or [len(x)]
    out_i, out_m, out_c, start = [], [], [], 0
    for size in chunks:
        i, m, c = chain.process(x[start:start + size])
        out_i.append(i + start)
        out_m.append(m)
        out_c.append(c)
        start += size
    assert start == len(x)
    return np.concatenate(out_i), np.vstack(out_m), np.vstack(out_c)


def fit_sine(t, y, f):
    """Least-squares amplitude and phase of a sinusoid of known frequency f (Hz) in y(t)."""
    a = np.column_stack([np.cos(2 * np.pi * f * t), np.sin(2 * np.pi * f * t), np.ones_like(t)])
    (c, s, _), *_ = np.linalg.lstsq(a, y, rcond=None)
    return np.hypot(c, s), np.arctan2(-s, c)  # y ~ A cos(2 pi f t + phase)


def random_chunks(rng, total):
    sizes = []
    while sum(sizes) < total:
        sizes.append(int(rng.choice([0, 1, 2, 3, 7, 10, 33, 250])))
    sizes[-1] -= sum(sizes) - total
    return sizes


# ----------------------------------------------------------------------------- rates, instants
@pytest.mark.parametrize("rate", [300.0, 1500.0, 0.0, -10.0, float("nan")])
def test_sample_rate_must_divide_solver_rate(rate):
    with pytest.raises(ValueError, match="sample_rate_hz"):
        SignalChain(FS, rate)


def test_error_message_lists_allowed_rates():
    with pytest.raises(ValueError, match=r"allowed e\.g\. 1000, 500, 250, 200, 125, 100"):
        SignalChain(FS, 300.0)


@pytest.mark.parametrize("decim", [1, 3, 10])
def test_sample_instants_are_global_multiples_whatever_the_chunking(decim):
    x = np.arange(1001.0)[:, None]
    chain = SignalChain(FS, FS / decim, antialias=False)
    rows, _, clean = run(chain, x, random_chunks(np.random.default_rng(decim), 1001))
    assert np.array_equal(rows, np.arange(0, 1001, decim))  # step 0 included
    assert np.array_equal(clean[:, 0], rows.astype(float))  # clean = the true value there
    assert chain.steps == 1001


# ----------------------------------------------------------------------------- anti-alias filter
@pytest.mark.parametrize("decim", [2, 5, 10])
def test_passband_amplitude_and_phase(decim):
    fs_out = FS / decim
    chain = SignalChain(FS, fs_out)
    t = np.arange(int(60 * FS)) / FS
    for frac in (0.02, 0.1, 0.25, 0.38):
        f = frac * fs_out
        chain.reset()
        rows, meas, _ = chain.process(np.cos(2 * np.pi * f * t)[:, None])
        keep = t[rows] > 20.0  # the slowest pole decays by > 1e-12 within 20 s (checked below)
        amp, phase = fit_sine(t[rows][keep], meas[keep, 0], f)
        h = chain.frequency_response(f)
        # time-domain measurement vs the design's frequency response: round-off level
        assert amp == pytest.approx(abs(h), rel=1e-9)
        assert np.angle(np.exp(1j * (phase - np.angle(h)))) == pytest.approx(0.0, abs=1e-8)
        # pass-band spec: 0.01 dB ripple, DC gain 1 (gain in [10^(-r/20), 10^(r/20)])
        assert 10 ** (-AA_RIPPLE_DB / 20) - 1e-12 <= amp <= 10 ** (AA_RIPPLE_DB / 20) + 1e-12
    poles = np.concatenate([np.roots(sec[3:]) for sec in chain.sos])
    assert np.max(np.abs(poles)) ** (20.0 * FS) < 1e-12


@pytest.mark.parametrize("decim", [2, 5, 10])
def test_content_above_output_nyquist_is_removed(decim):
    fs_out = FS / decim
    t = np.arange(int(30 * FS)) / FS
    for frac in (0.5, 0.6, 0.9, 1.3, 2.4):
        f = frac * fs_out
        if f >= FS / 2:
            continue
        x = np.cos(2 * np.pi * f * t + 0.3)[:, None]
        rows, meas, _ = SignalChain(FS, fs_out).process(x)
        _, raw, _ = SignalChain(FS, fs_out, antialias=False).process(x)
        late = t[rows] > 10.0
        # 80 dB design (the DC rescale costs 0.01 dB): amplitude <= 1.0012e-4
        assert np.max(np.abs(meas[late])) < 10 ** (-(AA_ATTEN_DB - AA_RIPPLE_DB) / 20) * 1.001
        # without the filter the same tone aliases at full amplitude
        assert np.max(np.abs(raw[late])) > 0.9


def test_dc_passes_unchanged_from_step_zero():
    # The filter starts in steady state at the first value and has DC gain 1: a static
    # measurand (dead-load strain) is reproduced to round-off from the first sample on.
    x = np.full((5000, 2), [1.5e-4, -3.0])
    _, meas, _ = SignalChain(FS, 100.0, dims=2).process(x)
    assert np.allclose(meas, x[:500], rtol=1e-12, atol=0)


def test_group_delay_matches_phase_slope():
    chain = SignalChain(FS, 100.0)
    f = np.array([0.5, 5.0, 20.0, 35.0, 39.0])
    df = 1e-4
    ph = lambda ff: np.unwrap(np.angle(chain.frequency_response(np.array([ff - df, ff + df]))))
    numeric = np.array([-(np.diff(ph(ff))[0]) / (2 * np.pi * 2 * df) for ff in f])
    # central difference of the phase: O(df^2 gd''') truncation, << 1e-6 s here
    assert np.allclose(chain.group_delay(f), numeric, rtol=1e-6)
    # and a time-domain measurement: the envelope delay of two close tones
    t = np.arange(int(80 * FS)) / FS
    f0, f1 = 10.0, 10.2
    phases = []
    for ff in (f0, f1):
        chain.reset()
        rows, meas, _ = chain.process(np.cos(2 * np.pi * ff * t)[:, None])
        keep = t[rows] > 20.0
        phases.append(fit_sine(t[rows][keep], meas[keep, 0], ff)[1])
    measured = -np.angle(np.exp(1j * (phases[1] - phases[0]))) / (2 * np.pi * (f1 - f0))
    # finite difference over 0.2 Hz: the delay varies by < 0.2 % across it at 10 Hz
    assert measured == pytest.approx(chain.group_delay(10.1), rel=2e-3)
    assert chain.group_delay(0.0) * 100.0 == pytest.approx(2.165, abs=0.01)  # docs/sensors.md


def test_no_filter_when_not_decimating():
    chain = SignalChain(FS, FS)
    assert chain.sos is None and design_antialias(FS, FS) is None
    x = np.random.default_rng(1).standard_normal((100, 1))
    _, meas, clean = chain.process(x)
    assert np.array_equal(meas, x) and np.array_equal(clean, x)
    assert chain.group_delay(10.0) == 0.0 and chain.frequency_response(10.0) == 1.0


# ----------------------------------------------------------------------------- noise and bias
def test_noise_mean_rms_and_whiteness():
    n = 200_000
    sigma, bias = 0.02, np.array([0.5, -1.0])
    chain = SignalChain(FS, 100.0, dims=2, noise_rms=sigma, bias=bias, seed=3)
    _, meas, _ = chain.process(np.zeros((n * 10, 2)))
    e = meas - bias
    m = e.shape[0]
    # sampling tolerances for m i.i.d. normals, 4 standard errors each:
    assert np.all(np.abs(e.mean(axis=0)) < 4 * sigma / np.sqrt(m))  # mean: sigma / sqrt(m)
    assert np.all(np.abs(e.std(axis=0) / sigma - 1) < 4 / np.sqrt(2 * m))  # std: 1/sqrt(2m)
    for d in range(2):
        z = e[:, d] - e[:, d].mean()
        acf = np.array([np.dot(z[:-k], z[k:]) for k in range(1, 21)]) / np.dot(z, z)
        assert np.all(np.abs(acf) < 4.5 / np.sqrt(m))  # lag-k autocorrelation: 1/sqrt(m)
    cross = np.corrcoef(e[:, 0], e[:, 1])[0, 1]
    assert abs(cross) < 4 / np.sqrt(m)  # channels independent


def test_noise_density_conversion_and_flat_psd():
    density, fs_out = 3e-4, 200.0  # e.g. m/s^2/sqrt(Hz)
    chain = SignalChain(FS, fs_out, noise_density=density, seed=8)
    assert chain.noise_rms[0] == pytest.approx(density * np.sqrt(fs_out / 2), rel=1e-15)
    _, meas, _ = chain.process(np.zeros((2_000_000, 1)))
    f, p = signal.welch(meas[:, 0], fs=fs_out, nperseg=256)
    k_seg = 2 * meas.shape[0] // 256 - 1
    inner = (f > 5.0) & (f < 95.0)  # one-sided: end bins hold half the density
    # each bin: ~chi^2 with ~2 k_seg dof -> relative standard error 1/sqrt(k_seg); 5 errors
    assert np.all(np.abs(p[inner] / density ** 2 - 1) < 5 / np.sqrt(k_seg))
    with pytest.raises(ValueError, match="not both"):
        SignalChain(FS, fs_out, noise_rms=0.1, noise_density=density)


def test_same_seed_same_samples_bit_for_bit():
    x = np.random.default_rng(0).standard_normal((3000, 3))
    kw = dict(dims=3, noise_rms=[0.1, 0.2, 0.3], bias=0.01)
    a = run(SignalChain(FS, 250.0, seed=sensor_seed(12, "accel/a1"), **kw), x)[1]
    b = run(SignalChain(FS, 250.0, seed=sensor_seed(12, "accel/a1"), **kw), x)[1]
    c = run(SignalChain(FS, 250.0, seed=sensor_seed(12, "accel/a2"), **kw), x)[1]
    d = run(SignalChain(FS, 250.0, seed=sensor_seed(13, "accel/a1"), **kw), x)[1]
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c) and not np.array_equal(a, d)
    chain = SignalChain(FS, 250.0, seed=5, **kw)
    first = run(chain, x)[1]
    chain.reset()
    assert np.array_equal(run(chain, x)[1], first)  # reset() replays the same noise
    chain.reset(seed=6)
    assert not np.array_equal(run(chain, x)[1], first)


def test_sensor_seed_is_stable_and_separate_from_the_road_stream():
    s1, s2 = sensor_seed(7, "strain/s3"), sensor_seed(7, "strain/s3")
    assert np.array_equal(s1.generate_state(4), s2.generate_state(4))
    road_stream = np.random.default_rng(7).standard_normal(1000)
    sensor_stream = np.random.default_rng(sensor_seed(7, "strain/s3")).standard_normal(1000)
    # different streams: correlation of 1000 pairs within 4 standard errors of 0
    assert abs(np.corrcoef(road_stream, sensor_stream)[0, 1]) < 4 / np.sqrt(1000)
    for bad in (-1, 1.5, "7"):
        with pytest.raises(ValueError, match="base_seed"):
            sensor_seed(bad, "x")
    with pytest.raises(ValueError, match="sensor_id"):
        sensor_seed(1, "")


# ----------------------------------------------------------------------------- streaming
def test_output_identical_whatever_the_chunking():
    rng = np.random.default_rng(21)
    t = np.arange(7919) / FS
    x = np.column_stack([np.sin(2 * np.pi * 3 * t) + 0.2 * rng.standard_normal(t.size),
                         0.5 * np.cos(2 * np.pi * 170 * t)])
    kw = dict(dims=2, noise_rms=0.05, bias=[0.1, -0.1], adc_range=(-1.0, 1.0), adc_bits=12,
              seed=sensor_seed(1, "s"))
    whole = run(SignalChain(FS, 100.0, **kw), x)
    for trial in range(3):
        chain = SignalChain(FS, 100.0, **kw)
        parts = run(chain, x, random_chunks(np.random.default_rng(trial), len(x)))
        for u, v in zip(whole, parts):
            assert np.array_equal(u, v)


# ----------------------------------------------------------------------------- ADC
def test_adc_quantisation_and_clipping():
    lo, hi, bits = -2.0, 2.0, 8
    q = (hi - lo) / 2 ** bits
    chain = SignalChain(FS, FS, adc_range=(lo, hi), adc_bits=bits, bias=0.1)
    assert chain.quantum == q
    x = np.linspace(-3.0, 3.0, 60001)[:, None]
    _, meas, clean = chain.process(x)
    v = clean[:, 0] + 0.1
    code = (meas[:, 0] - lo) / q
    assert np.allclose(code, np.rint(code), atol=1e-9) and code.min() == 0 and code.max() == 255
    inside = (v >= lo - q / 2) & (v < hi - q / 2)  # rounds to a level within the 2^bits codes
    assert np.all(np.abs(meas[inside, 0] - v[inside]) <= q / 2 + 1e-12)
    assert np.all(meas[v < lo - q / 2, 0] == lo) and np.all(meas[v > hi - q / 2, 0] == hi - q)
    assert chain.n_clipped == np.count_nonzero(~inside & ((v < lo - q / 2) | (v > hi - q / 2)))


def test_quantisation_error_rms_is_q_over_sqrt12():
    lo, hi, bits = -1.0, 1.0, 10
    q = (hi - lo) / 2 ** bits
    x = np.random.default_rng(4).uniform(-0.9, 0.9, (50_000, 1))
    _, meas, clean = SignalChain(FS, FS, adc_range=(lo, hi), adc_bits=bits).process(x)
    err = meas[:, 0] - clean[:, 0]
    # e uniform on [-q/2, q/2]: E e^2 = q^2/12, var(e^2)/(E e^2)^2 = 0.8 -> relative standard
    # error of the RMS = sqrt(0.8 / N) / 2 = 0.2 %; 4 standard errors.
    assert np.sqrt(np.mean(err ** 2)) == pytest.approx(q / np.sqrt(12), rel=4 * np.sqrt(0.8 / err.size) / 2)
    assert abs(err.mean()) < 4 * q / np.sqrt(12 * err.size)


def test_range_clipping_without_quantisation():
    chain = SignalChain(FS, FS, adc_range=(-1.0, 0.5))
    x = np.array([[-2.0], [-1.0], [0.2], [0.5], [0.7]])
    _, meas, _ = chain.process(x)
    assert np.array_equal(meas[:, 0], [-1.0, -1.0, 0.2, 0.5, 0.5])
    assert chain.n_clipped == 2


# ----------------------------------------------------------------------------- bad input
@pytest.mark.parametrize("kwargs, match", [
    (dict(dims=0), "dims"),
    (dict(noise_rms=-1.0), "noise_rms"),
    (dict(dims=2, noise_rms=[0.1, 0.2, 0.3]), "noise_rms"),
    (dict(bias=float("nan")), "bias"),
    (dict(adc_range=(1.0, -1.0)), "adc_range"),
    (dict(adc_range=5.0), "adc_range"),
    (dict(adc_bits=12), "adc_bits needs adc_range"),
    (dict(adc_range=(-1, 1), adc_bits=0), "adc_bits must be"),
    (dict(seed=-4), "seed must be"),
    (dict(seed=np.random.default_rng(1)), "seed must be"),
])
def test_bad_parameters(kwargs, match):
    with pytest.raises(ValueError, match=match):
        SignalChain(FS, 100.0, **kwargs)


def test_bad_chunks():
    chain = SignalChain(FS, 100.0, dims=2)
    with pytest.raises(ValueError, match=r"shape \(k, 2\)"):
        chain.process(np.zeros((5, 3)))
    with pytest.raises(ValueError, match="NaN or inf"):
        chain.process(np.array([[0.0, np.nan]]))
    i, m, c = chain.process(np.zeros((0, 2)))
    assert i.size == 0 and m.shape == (0, 2) and c.shape == (0, 2)
    # 1-D chunks are accepted for a single channel
    i, m, _ = SignalChain(FS, 100.0).process(np.zeros(25))
    assert np.array_equal(i, [0, 10, 20]) and m.shape == (3, 1)


def test_process_chains_equals_each_chain_alone():
    """Chains of one anti-alias design filtered as one sosfilt call, mixed with other designs,
    unfiltered chains and several dims, chunked: bit for bit what each chain gives alone."""
    rng = np.random.default_rng(3)

    def make():
        return [SignalChain(FS, 200.0, 1, noise_rms=0.1, seed=1),
                SignalChain(FS, 200.0, 3, bias=0.5, seed=2),
                SignalChain(FS, 100.0, 2, adc_range=(-2, 2), adc_bits=12, seed=3),
                SignalChain(FS, 200.0, 1, antialias=False, seed=4),
                SignalChain(FS, 100.0, 1, seed=5)]

    x = rng.standard_normal((3000, 8))
    cols = [(0, 1), (1, 4), (4, 6), (6, 7), (7, 8)]
    alone, joint = make(), make()
    for a, b in ((0, 1), (1, 777), (777, 2000), (2000, 2000), (2000, 3000)):
        res = process_chains(joint, [x[a:b, i:j] for i, j in cols])
        for chain, (i, j), (ri, rm, rc) in zip(alone, cols, res):
            ei, em, ec = chain.process(x[a:b, i:j])
            np.testing.assert_array_equal(ri, ei)
            assert rm.tobytes() == em.tobytes() and rc.tobytes() == ec.tobytes()
    assert [c.n_clipped for c in alone] == [c.n_clipped for c in joint]
    with pytest.raises(ValueError, match="NaN"):
        process_chains(joint[:2], [x[:5, :1], np.full((5, 3), np.nan)])


def test_sosfilt_zi_cached_per_design_read_only():
    from vbi_ros.sim import sensors
    sos = design_antialias(FS, 200.0)
    zi = sensors._sosfilt_zi(sos)
    np.testing.assert_array_equal(zi, signal.sosfilt_zi(sos))
    assert sensors._sosfilt_zi(sos.copy()) is zi and not zi.flags.writeable
    assert sensors._sosfilt_zi(design_antialias(FS, 100.0)) is not zi


def test_antialias_design_cached_per_rate_pair_and_equal_to_a_fresh_design():
    """The design is cached per rate pair (a run builds a dozen chains with one or two
    designs): equal bit for bit to designing it anew, and no caller can alter the cache."""
    from vbi_ros.sim import sensors
    sensors._design_antialias.cache_clear()
    sos = design_antialias(FS, 200.0)
    again = design_antialias(int(FS), 200)
    assert sensors._design_antialias.cache_info().hits == 1
    np.testing.assert_array_equal(again, sos)
    sos[0, 0] = 1.0                       # the caller's copy
    np.testing.assert_array_equal(design_antialias(FS, 200.0), again)
    assert not sensors._design_antialias(float(FS), 200.0).flags.writeable
    sensors._design_antialias.cache_clear()
    np.testing.assert_array_equal(design_antialias(FS, 200.0), again)
    assert design_antialias(FS, 100.0).shape[1] == 6
    assert not np.array_equal(design_antialias(FS, 100.0), again)
