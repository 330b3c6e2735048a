"""The .npz of a run with a damage timeline (docs/npz.md): each row's modal coordinates are
in the basis of its ``damage_state``; the physical outputs are computed in it.

Proved here: a displacement sensor's clean samples are reconstructed from the .npz alone
(q, damage_state, mode_shape) across two damage changes to round-off, while reading every
row in one basis is wrong by ~1-2 % after the first change (so the test tells them apart);
the stored deflection equals the sensor's clean value with the static correction and an
environment too (its correction scaled by E_ref/E); the CLI writes the same keys.
"""
from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
import yaml

from vbi_ros.cli.simulate import collect
from vbi_ros.sim import scenario as sc
from vbi_ros.sim.simulation import Simulation


def _scenario(static_correction: bool, environment: bool = False) -> dict:
    """Example 3, its truck at 20 m/s; a crack at mid central span: 0.4 m at 3 s, 0.8 m
    at 5 s (depth step 0.4 m: three states)."""
    d = sc.load_scenario("paper-ex3-intact").resolved_dict()
    d["solver"]["duration"] = 8.0
    d["solver"]["static_correction"] = static_correction
    d["damage"] = {"cracks": [{"x": 60.0, "times": [3.0, 5.0], "depths": [0.4, 0.8]}],
                   "depth_step": 0.4}
    if environment:
        d["environment"] = {"temperature": {"type": "daily", "mean": 12.0,
                                            "daily_amplitude": 8.0}}
    return d


def _sensor(data, sim, sid):
    idx = data[f"sensor/{sid}/index"]
    x = next(s.x for s in sim.scenario.sensors if s.id == sid)
    return idx, int(np.flatnonzero(data["x"] == x)[0]), data[f"sensor/{sid}/clean"][:, 0]


def test_displacement_reconstructed_from_the_npz_across_damage_changes():
    sim = Simulation(sc.scenario_from_dict(_scenario(static_correction=False)))
    data = collect(sim)
    ds = data["damage_state"]
    n = len(data["t"])
    assert ds.shape == (n,) and ds.dtype == np.int64
    # changes take effect at ceil(t/dt): rows 3000 and 5000
    np.testing.assert_array_equal(np.flatnonzero(np.diff(ds)) + 1, [3000, 5000])
    assert data["mode_shape"].shape == (3, 9, len(data["x"]))
    assert data["mode_curvature"].shape == (3, 9, len(data["x"]))
    om = data["omega_states_rad_s"]
    assert om.shape == (3, 9) and om[0, 0] > om[1, 0] > om[2, 0]      # deeper, softer
    np.testing.assert_array_equal(data["omega_rad_s"], om[0])
    for sid in ("span1_disp", "span2_disp"):
        idx, p, clean = _sensor(data, sim, sid)
        assert {0, 1, 2} <= set(ds[idx].tolist())
        scale = np.abs(clean).max()
        w = np.einsum("ki,ki->k", data["q"][idx], data["mode_shape"][ds[idx], :, p])
        # the same products the sensor sums (q @ phi), in another order: round-off
        np.testing.assert_allclose(w, clean, rtol=0, atol=1e-14 * scale)
        np.testing.assert_allclose(data["deflection"][idx, p], clean, rtol=0, atol=1e-14 * scale)
        # one basis for every row (what the .npz left ambiguous) is wrong after the change
        w0 = data["q"][idx] @ data["mode_shape"][0, :, p]
        assert np.abs(w0 - clean).max() > 5e-3 * scale
        assert np.abs(w0 - clean)[ds[idx] == 0].max() <= 1e-14 * scale


def test_physical_outputs_with_static_correction_and_temperature():
    sim = Simulation(sc.scenario_from_dict(_scenario(static_correction=True,
                                                     environment=True)))
    data = collect(sim)
    assert set(data["damage_state"].tolist()) == {0, 1, 2}
    for sid, key in (("span2_disp", "deflection"), ("span1_accel", "acceleration")):
        idx, p, clean = _sensor(data, sim, sid)
        np.testing.assert_allclose(data[key][idx, p], clean, rtol=0,
                                   atol=1e-13 * np.abs(clean).max())


def test_bridge_response_refuses_rows_of_another_basis():
    sim = Simulation(sc.scenario_from_dict(_scenario(static_correction=False)))
    sim.advance(4000)                  # one call across the change at step 3000
    with pytest.raises(ValueError, match="another damage state"):
        sim.bridge_response(sim.solver_history, [60.0])


def test_cli_npz_has_the_state_keys(tmp_path):
    d = _scenario(static_correction=False)
    d["solver"]["duration"] = 4.0
    d["damage"]["cracks"][0].update(times=[2.0], depths=[0.4])
    path = tmp_path / "dmg.yaml"
    path.write_text(yaml.safe_dump(d))
    out = subprocess.run([sys.executable, "-m", "vbi_ros", "simulate", str(path), "--out",
                          str(tmp_path / "run.npz")], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    z = np.load(tmp_path / "run.npz")
    assert {"damage_state", "mode_shape", "mode_curvature", "omega_states_rad_s"} <= set(z)
    assert z["damage_state"][0] == 0 and z["damage_state"][-1] == 1
