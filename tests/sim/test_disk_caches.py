"""The on-disk start-up caches (vbi_ros._cache): modal bases, intact frequencies and road
profiles read back equal, bit for bit, to a fresh computation; a warm run imports none of the
scipy modules that compute them; keys change with the inputs and the code; damaged, foreign
or missing entries are recomputed; ``VBI_ROS_CACHE_DIR=off`` turns it off."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from fresh_python import run_python

from vbi_ros import _cache
from vbi_ros.physics.roughness import RoadProfile
from vbi_ros.sim import _disk_lru
from vbi_ros.sim import simulation as simmod

SMALL = str(Path(__file__).resolve().parents[1] / "data" / "small.yaml")


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("VBI_ROS_CACHE_DIR", str(tmp_path / "cache"))
    # fresh in-memory caches in front of the disk, as in a new process
    monkeypatch.setattr(simmod, "_MODES", _disk_lru.DiskBacked(
        simmod._Lru(8), "modes", _disk_lru.encode_modes, _disk_lru.decode_modes))
    monkeypatch.setattr(simmod, "_INTACT_OMEGA", _disk_lru.DiskBacked(
        simmod._Lru(8), "intact_omega", _disk_lru.encode_array, _disk_lru.decode_array))
    monkeypatch.setattr(simmod, "_STATIC", _disk_lru.DiskBacked(
        simmod._Lru(8), "static", _disk_lru.encode_static, _disk_lru.decode_static))
    return tmp_path / "cache"


def _fresh_memory(monkeypatch):
    monkeypatch.setattr(simmod._MODES, "lru", simmod._Lru(8))
    monkeypatch.setattr(simmod._INTACT_OMEGA, "lru", simmod._Lru(8))
    monkeypatch.setattr(simmod._STATIC, "lru", simmod._Lru(8))


def test_modes_from_disk_equal_a_fresh_analysis(cache, monkeypatch):
    from vbi_ros.physics.beam import Beam
    a = simmod.Simulation.load("default")   # paper-ex3-3cracks bridge, rough road
    a.ground_truth()
    assert {p.parent.name for p in cache.rglob("*.npz")} >= {"modes", "intact_omega", "road",
                                                             "static"}
    _fresh_memory(monkeypatch)
    calls = []
    orig = Beam.modes
    monkeypatch.setattr(Beam, "modes", lambda self, *a, **k: calls.append(1) or orig(
        self, *a, **k))
    b = simmod.Simulation.load("default")
    gt = b.ground_truth()
    assert calls == []                      # both analyses came from disk
    assert b.modes is not a.modes
    np.testing.assert_array_equal(b.modes.omega, a.modes.omega)
    for ca, cb in zip(a.modes.pieces, b.modes.pieces):
        np.testing.assert_array_equal(cb, ca)
    np.testing.assert_array_equal(b.modes.breaks, a.modes.breaks)
    assert b.modes.info == a.modes.info and b.modes.method == a.modes.method
    assert not b.modes.omega.flags.writeable
    assert gt == a.ground_truth()
    ra, rb = a.advance(3000), b.advance(3000)
    for sid in ra.sensors:
        np.testing.assert_array_equal(rb.sensors[sid].measured, ra.sensors[sid].measured)


def test_road_profile_from_disk_equals_a_fresh_one(cache, monkeypatch):
    kw = dict(road_class="C", x_min=-20.0, x_max=140.0, seed=5)
    monkeypatch.setenv("VBI_ROS_CACHE_DIR", "off")
    fresh = RoadProfile(**kw)
    monkeypatch.setenv("VBI_ROS_CACHE_DIR", str(cache))
    RoadProfile(**kw)                        # fills the cache
    warm = RoadProfile(**kw)
    assert len(list((cache / "road").glob("*.npz"))) == 3   # three tracks (center its own)
    x = np.linspace(-20.0, 140.0, 1001)
    for track in ("left", "right", "center"):
        np.testing.assert_array_equal(warm.elevation(x, track), fresh.elevation(x, track))
        np.testing.assert_array_equal(warm.curvature(x, track), fresh.curvature(x, track))
    other = RoadProfile(**dict(kw, seed=6))  # other inputs, other entries
    assert not np.array_equal(other.elevation(x), warm.elevation(x))
    assert len(list((cache / "road").glob("*.npz"))) == 6   # three more


def test_damaged_entries_are_recomputed(cache, monkeypatch):
    a = simmod.Simulation.load(SMALL)
    for f in cache.rglob("*.npz"):
        f.write_bytes(b"\x93NUMPY garbage")
    _fresh_memory(monkeypatch)
    b = simmod.Simulation.load(SMALL)
    np.testing.assert_array_equal(b.modes.omega, a.modes.omega)


def test_key_depends_on_the_code(monkeypatch):
    base = _cache.source_fingerprint("vbi_ros.physics.exact")
    assert base == _cache.source_fingerprint("vbi_ros.physics.exact")
    assert base != _cache.source_fingerprint("vbi_ros.physics.fe")
    assert _cache.source_fingerprint("no_such_module_xyz") != _cache.source_fingerprint(
        "no_such_module_xyz")   # unknown code never matches


def test_off_writes_nothing(tmp_path, monkeypatch):
    monkeypatch.setenv("VBI_ROS_CACHE_DIR", "off")
    assert _cache.cache_dir() is None
    _cache.store_many("x", "k", {"a": np.zeros(2)})
    assert _cache.load_many("x", "k") is None


def test_a_warm_run_imports_no_modal_or_road_solvers(tmp_path):
    """... nor scipy.linalg (the solver's one LAPACK call loads scipy's wrapper module alone:
    vbi_ros.physics._lapack) nor numba's compile-time registries (numba.np.npyimpl: a
    cached kernel is loaded without them, vbi_ros._jit)."""
    code = ("import sys\n"
            "from vbi_ros.sim.simulation import Simulation\n"
            "sim = Simulation.load('default', overrides=['solver.duration=0.2'])\n"
            "sim.ground_truth()\n"
            "while not sim.done: sim.advance(100)\n"
            "print(' '.join(m for m in ('scipy.optimize', 'scipy.sparse', 'scipy.interpolate',"
            " 'scipy.fft', 'scipy.signal', 'scipy.stats', 'scipy.linalg', 'numba.np.npyimpl')"
            " if m in sys.modules) or 'none')\n")
    env = {"VBI_ROS_CACHE_DIR": str(tmp_path / "cache"), "PATH": "/usr/bin:/bin"}
    outs = []
    for _ in range(2):   # the first run fills the cache
        outs.append(run_python(code, env=env).strip())
    assert outs[0] != "none" and outs[1] == "none", outs
