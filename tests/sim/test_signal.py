"""vbi_ros.sim._signal: the sensors' scipy.signal functions without importing scipy.signal on
a run's path. The compiled sosfilt must give scipy's bits; the cached designs must be scipy's
designs, from a cold and from a warm cache."""
from __future__ import annotations

import numpy as np
import pytest
from fresh_python import run_python
from scipy import signal as scipy_signal

from vbi_ros.sim import _signal
from vbi_ros.sim.sensors import design_antialias


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("VBI_ROS_CACHE_DIR", str(tmp_path / "cache"))
    return tmp_path / "cache"


@pytest.mark.parametrize("factor", [2, 5, 10, 40])
def test_sosfilt_gives_scipys_bits_in_chunks(factor):
    sos = design_antialias(1000.0, 1000.0 / factor)
    rng = np.random.default_rng(factor)
    x = rng.standard_normal((3001, 4)) * np.array([1.0, 1e-6, 1e3, 7.0])
    zi0 = scipy_signal.sosfilt_zi(sos)[:, :, None] * x[0][None, None, :]
    zr, zo = zi0.copy(), zi0.copy()
    for a, b in [(0, 1), (1, 700), (700, 701), (701, 3001)]:   # streaming, odd chunk sizes
        yr, zr = scipy_signal.sosfilt(sos, x[a:b], axis=0, zi=zr)
        yo, zo = _signal.sosfilt(sos, x[a:b], axis=0, zi=zo)
        assert yo.shape == yr.shape and yo.strides == yr.strides
        assert zo.shape == zr.shape
        np.testing.assert_array_equal(yo, yr)   # bit for bit
        np.testing.assert_array_equal(zo, zr)
    assert np.any(yo != x[701:3001])   # it filtered


def test_sosfilt_other_calls_go_to_scipy():
    sos = design_antialias(1000.0, 100.0)
    x = np.linspace(0.0, 1.0, 50)
    np.testing.assert_array_equal(_signal.sosfilt(sos, x), scipy_signal.sosfilt(sos, x))


def test_designs_are_scipys_cold_and_warm(cache):
    args = (80.0, 100.0, 0.01, 80.0)
    want_order, want_wn = scipy_signal.ellipord(*args, fs=1000.0)
    want_sos = scipy_signal.ellip(want_order, 0.01, 80.0, want_wn, btype="low", output="sos",
                                  fs=1000.0)
    for _ in ("cold", "warm"):
        order, wn = _signal.ellipord(*args, fs=1000.0)
        assert order == want_order and wn == want_wn and isinstance(order, int)
        sos = _signal.ellip(order, 0.01, 80.0, wn, btype="low", output="sos", fs=1000.0)
        np.testing.assert_array_equal(sos, want_sos)
        assert sos.flags.writeable
        np.testing.assert_array_equal(_signal.sosfilt_zi(sos), scipy_signal.sosfilt_zi(sos))
    assert len(list(cache.rglob("*.npy"))) == 3


def test_cache_off_and_corrupt_entries(cache, monkeypatch):
    want = scipy_signal.ellipord(80.0, 100.0, 0.01, 80.0, fs=1000.0)
    _signal.ellipord(80.0, 100.0, 0.01, 80.0, fs=1000.0)
    for f in cache.rglob("*.npy"):
        f.write_bytes(b"not an npy file")          # a damaged entry is recomputed
    assert _signal.ellipord(80.0, 100.0, 0.01, 80.0, fs=1000.0) == want
    monkeypatch.setenv("VBI_ROS_CACHE_DIR", "off")
    assert _signal.ellipord(80.0, 100.0, 0.01, 80.0, fs=1000.0) == want


def test_a_run_with_a_warm_cache_does_not_import_scipy_signal(cache):
    code = ("import sys\n"
            "from vbi_ros.sim.simulation import Simulation\n"
            "sim = Simulation.load('default', overrides=['solver.duration=0.2'])\n"
            "while not sim.done: sim.advance(100)\n"
            "print('scipy.signal' in sys.modules, 'scipy.stats' in sys.modules)\n")
    env = {"VBI_ROS_CACHE_DIR": str(cache), "PATH": "/usr/bin:/bin"}
    for _ in range(2):   # the first run fills the cache
        out = run_python(code, env=env)
    assert out.split() == ["False", "False"]
