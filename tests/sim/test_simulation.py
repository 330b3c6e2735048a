"""The stepping simulation: measurands against closed forms, determinism, ground truth."""
from pathlib import Path

import numpy as np
import pytest

from vbi_ros.sim.scenario import scenario_from_dict
from vbi_ros.sim.simulation import Simulation

SMALL = str(Path(__file__).resolve().parents[1] / "data" / "small.yaml")

L, EI, M, H = 10.0, 4.0e9, 2000.0, 1.0   # a stiff short span: f1 = 22.0 Hz


def _crawl(n_modes: int, P: float = 50e3, v: float = 0.5, damping: float = 0.05,
           dt: float = 0.002, static_correction: bool = True):
    """A moving force crawling over a simply supported span, bridge sensors at mid-span."""
    return scenario_from_dict({
        "name": "crawl", "seed": 1,
        "bridge": {"pieces": [{"type": "direct", "length": L, "EI": EI, "mass": M, "height": H}],
                   "supports": [{"x": 0.0, "type": "pinned"}, {"x": L, "type": "pinned"}],
                   "damping": damping, "n_modes": n_modes},
        "vehicles": [{"id": "p", "type": "moving_force", "force": P, "speed": v}],
        "solver": {"dt": dt, "duration": L / v, "static_correction": static_correction},
        "sensors": [{"id": "st", "type": "strain_gauge", "x": L / 2, "rate": 50.0,
                     "anti_alias": False},
                    {"id": "dp", "type": "displacement", "x": L / 2, "rate": 50.0,
                     "anti_alias": False},
                    {"id": "ac", "type": "accelerometer", "x": L / 2, "rate": 500.0,
                     "anti_alias": False},
                    {"id": "od", "type": "odometry", "vehicle": "p", "rate": 50.0}]})


def _run(sim, chunk=1000):
    out = {s.id: [] for s in sim.sensors}
    while not sim.done:
        for k, v in sim.advance(chunk).sensors.items():
            out[k].append(v)
    return {k: (np.concatenate([p.t for p in v]), np.vstack([p.measured for p in v]),
                np.vstack([p.clean for p in v])) for k, v in out.items()}


@pytest.fixture(scope="module")
def crawl():
    sim = Simulation(_crawl(n_modes=15))
    return sim, _run(sim)


def test_strain_and_deflection_under_a_static_load_at_midspan(crawl):
    """At crawl speed the mid-span gauge reads the static M c / EI when the load is at mid-span
    (tension +: a sagging moment stretches the bottom fibre), and the deflection PL^3/48EI
    (negative: w is up positive): exactly with the static correction (the default), to the
    modal truncation's series without it."""
    sim, data = crawl
    P = 50e3
    t, strain, _ = data["st"]
    i = np.argmin(np.abs(t * 0.5 - L / 2))          # the load at mid-span (x = v t)
    c = H / 2
    eps_static = (P * L / 4) * c / EI
    _, w, _ = data["dp"]
    w_static = -P * L**3 / (48 * EI)
    # the crawl (0.5 m/s, f1 = 22 Hz) adds < 1e-3 dynamics (docs/static_correction.md)
    assert strain[i, 0] > 0
    assert strain[i, 0] == pytest.approx(eps_static, rel=1e-3)
    assert w[i, 0] == pytest.approx(w_static, rel=1e-3)
    # modal truncation without the correction: the 15-mode series of the mid-span moment
    # misses the odd terms i >= 17 of (8/pi^2) sum 1/i^2 -> tail < 3.2 %; the 15-mode
    # static sum itself is the sharper reference
    sim0 = Simulation(_crawl(n_modes=15, static_correction=False))
    _, s0, _ = _run(sim0)["st"]
    odd = np.arange(1, 16, 2)
    eps_modal = eps_static * (8 / np.pi**2) * np.sum(1.0 / odd**2)
    assert s0[i, 0] == pytest.approx(eps_modal, rel=2e-3)
    assert s0[i, 0] == pytest.approx(eps_static, rel=0.035)


def test_accelerometer_is_the_second_derivative_of_deflection():
    """The deck acceleration sensor equals d2w/dt2 of the same modal solution: central
    differences of the deflection at the solver rate agree to O((omega dt)^2) (2 modes,
    omega_2 dt = 0.28: a few per cent of the peak at most)."""
    sim = Simulation(_crawl(n_modes=2, v=20.0, damping=0.02, dt=0.0005))
    phi = sim.modes.shape(np.array([L / 2]), 0)[:, 0]
    w, ts, acc = [], [], []
    while not sim.done:
        b = sim.advance(100)
        w.append(sim.solver_history.q @ phi)       # row r is solver step r + 1
        ts.append(b.sensors["ac"].t)
        acc.append(b.sensors["ac"].clean[:, 0])
    w, t, a = np.concatenate(w), np.concatenate(ts), np.concatenate(acc)
    fd = (w[2:] - 2 * w[1:-1] + w[:-2]) / sim.dt**2   # fd[k] is at solver step k + 2
    steps = np.rint(t / sim.dt).astype(int)
    sel = (steps >= 2) & (steps <= len(w) - 1)
    got, ref = a[sel], fd[steps[sel] - 2]
    scale = np.max(np.abs(ref))
    assert scale > 0
    assert np.max(np.abs(got - ref)) < 0.03 * scale


def test_odometry_follows_the_vehicle(crawl):
    _, data = crawl
    t, od, _ = data["od"]
    # the moving force enters at t = 0 with its (only) wheel at x = 0, at 0.5 m/s
    np.testing.assert_allclose(od[:, 0], 0.5 * t, atol=1e-9)
    np.testing.assert_allclose(od[:, 6][t < L / 0.5 - 0.1], 0.5)


def test_chunking_and_seeds():
    """Samples do not depend on how a run is chunked (bit for bit); the same seed repeats a
    run exactly; another seed changes the road and the noise."""
    a = _run(Simulation.load(SMALL), chunk=1500)
    rng = np.random.default_rng(5)
    sim = Simulation.load(SMALL)
    parts = {s.id: [] for s in sim.sensors}
    while not sim.done:
        for k, v in sim.advance(int(rng.integers(0, 40))).sensors.items():
            parts[k].append(v.measured)
    for k in a:
        np.testing.assert_array_equal(np.vstack(parts[k]), a[k][1])
    b = _run(Simulation.load(SMALL), chunk=77)
    for k in a:
        np.testing.assert_array_equal(a[k][1], b[k][1])
    c = _run(Simulation.load(SMALL, seed=99))
    assert not np.array_equal(a["acc_mid"][1], c["acc_mid"][1])
    assert not np.array_equal(a["truck1_contact"][2], c["truck1_contact"][2])  # new road


def test_reset_repeats_the_run():
    sim = Simulation.load(SMALL)
    a = _run(sim)
    sim.reset()
    b = _run(sim)
    for k in a:
        np.testing.assert_array_equal(a[k][1], b[k][1])


def test_ground_truth_labels():
    sim = Simulation.load(SMALL)
    gt = sim.ground_truth()
    assert gt["damaged"] and gt["cracks"][0]["x"] == 10.0 and gt["cracks"][0]["depth"] == 0.3
    # the crack at mid-span softens the symmetric modes and leaves mode 2 (node there) alone
    fi, fd = np.array(gt["frequencies_intact_hz"]), np.array(gt["frequencies_damaged_hz"])
    assert fd[0] < fi[0] and fd[2] < fi[2]
    assert fd[1] == pytest.approx(fi[1], rel=1e-9)
    assert gt["scenario"]["name"] == "small" and gt["sim_epoch"] == 1.0
    assert {s["id"] for s in gt["sensors"]} == {s.id for s in sim.sensors}


def test_intact_frequencies_cached_per_bridge(monkeypatch):
    """The intact modal analysis runs once per bridge definition: equal to a fresh one, a
    changed bridge (or mode count) is recomputed, the cache stays bounded, and no caller can
    alter a cached value."""
    from vbi_ros.physics.beam import Beam
    from vbi_ros.sim import build
    from vbi_ros.sim import simulation as simmod
    from vbi_ros.sim.scenario import load_scenario

    monkeypatch.setattr(simmod, "_INTACT_OMEGA", simmod._Lru(32))
    calls = []
    real = Beam.modes

    def counting(self, *a, **k):
        calls.append(len(self.cracks))
        return real(self, *a, **k)

    monkeypatch.setattr(Beam, "modes", counting)
    base = load_scenario(SMALL).resolved_dict()

    def fresh(scn):
        br = scn.bridge
        return real(build.build_beam(scn, intact=True), br.n_modes, br.modal_method,
                    **build.modal_options(scn)).omega

    a = Simulation(scenario_from_dict(base)).intact_omega()
    a[:] = 0.0                      # a caller's copy: the cache is not touched
    b = Simulation(scenario_from_dict({**base, "seed": 7})).intact_omega()
    assert calls.count(0) == 1      # one intact analysis for both
    np.testing.assert_array_equal(b, fresh(scenario_from_dict(base)))
    other = {**base, "bridge": {**base["bridge"], "n_modes": base["bridge"]["n_modes"] + 1}}
    c = Simulation(scenario_from_dict(other)).intact_omega()
    assert calls.count(0) == 2 and len(c) == len(b) + 1
    np.testing.assert_array_equal(c, fresh(scenario_from_dict(other)))
    # intact bridge: its own modes are the intact ones, no second analysis
    intact = scenario_from_dict({**base, "cracks": []})
    sim = Simulation(intact)
    n = calls.count(0)
    np.testing.assert_array_equal(sim.intact_omega(), sim.modes.omega)
    assert calls.count(0) == n
    monkeypatch.setattr(simmod._INTACT_OMEGA, "maxsize", 2)
    third = {**base, "bridge": {**base["bridge"], "n_modes": base["bridge"]["n_modes"] + 2}}
    Simulation(scenario_from_dict(third)).intact_omega()
    assert len(simmod._INTACT_OMEGA) == 2   # the least recently used (n_modes) dropped
    Simulation(scenario_from_dict(other)).intact_omega()
    Simulation(scenario_from_dict(base)).intact_omega()
    assert calls.count(0) == n + 2   # third, then base again


def test_contact_forces_sum_to_the_weight_at_rest():
    """Before the truck reaches the deck (t = 0, static equilibrium on the approach) its four
    tyre forces carry its weight (smooth road, so exactly)."""
    from vbi_ros.sim.scenario import load_scenario
    scn = scenario_from_dict({**load_scenario(SMALL).resolved_dict(), "road": {"type": "smooth"}})
    sim = Simulation(scn)
    b = sim.advance(1)
    f0 = b.sensors["truck1_contact"].clean[0]
    m = sim.runs[0].model
    assert f0.sum() == pytest.approx(m.weight, rel=1e-12)
    assert sim.status()["liftoff_wheels"] == []


def test_rows_dot_equals_dot_rows_bit_for_bit():
    from vbi_ros.sim.kinds import dot_rows as _dot_rows
    from vbi_ros.sim.simulation import _Rows
    rng = np.random.default_rng(5)
    # the compiled sum (with numba) and the numpy loop: the same bits, signed zeros too
    q = rng.standard_normal((777, 20))
    q[:5] = -0.0
    rows = _Rows(np.arange(777.0), q, q, q, [])
    for v in (rng.standard_normal(20), np.where(np.arange(20) % 3, 0.0, 1.5), np.zeros(20)):
        assert rows.dot("q", v).tobytes() == _dot_rows(q, v).tobytes()
        assert rows.dot("q", v).tobytes() == _dot_rows(q[:1], v).tobytes() + \
            _dot_rows(q[1:], v).tobytes()


def test_damaged_modes_cached_per_bridge_and_cracks(monkeypatch):
    """A sweep over vehicles, speeds or seeds of one (cracked) bridge runs one modal analysis:
    the same read-only modes object is shared; other cracks or another bridge get their own,
    equal to a fresh analysis; a run on cached modes equals one on fresh modes bit for bit;
    the cache stays bounded."""
    from vbi_ros.physics.beam import Beam
    from vbi_ros.sim import build
    from vbi_ros.sim import simulation as simmod
    from vbi_ros.sim.scenario import load_scenario

    monkeypatch.setattr(simmod, "_MODES", simmod._Lru(8))
    calls = []
    real = Beam.modes

    def counting(self, *a, **k):
        calls.append(tuple(c.x for c in self.cracks))
        return real(self, *a, **k)

    def fresh_modes(scn):
        br = scn.bridge
        return real(build.build_beam(scn), br.n_modes, br.modal_method,
                    **build.modal_options(scn))

    monkeypatch.setattr(Beam, "modes", counting)
    base = load_scenario(SMALL).resolved_dict()
    assert base["cracks"], "the test scenario must be cracked"
    a = Simulation(scenario_from_dict(base))
    b = Simulation(scenario_from_dict({**base, "seed": 7}))
    assert b.modes is a.modes and len(calls) == 1
    with pytest.raises(ValueError):
        a.modes.omega[0] = 0.0              # shared: no run can alter it
    with pytest.raises(ValueError):
        a.modes.pieces.curvature[0, 0] = 0.0
    moved = [{**base["cracks"][0], "x": base["cracks"][0]["x"] * 0.9}] + base["cracks"][1:]
    scn_c = scenario_from_dict({**base, "cracks": moved})
    c = Simulation(scn_c)
    assert c.modes is not a.modes and len(calls) == 2
    ref = fresh_modes(scn_c)
    np.testing.assert_array_equal(c.modes.omega, ref.omega)
    x = np.linspace(0.0, c.beam.length, 57)
    np.testing.assert_array_equal(c.modes.shape(x, 2), ref.shape(x, 2))

    cached = _run(Simulation(scenario_from_dict(base)))
    assert len(calls) == 2
    monkeypatch.setattr(simmod, "_beam_modes", lambda scn, beam: fresh_modes(scn))
    fresh = _run(Simulation(scenario_from_dict(base)))
    for k in fresh:
        np.testing.assert_array_equal(cached[k][1], fresh[k][1])
        np.testing.assert_array_equal(cached[k][2], fresh[k][2])
    monkeypatch.undo()

    monkeypatch.setattr(simmod, "_MODES", simmod._Lru(2))
    monkeypatch.setattr(Beam, "modes", counting)
    calls.clear()
    more = {**base, "bridge": {**base["bridge"], "n_modes": base["bridge"]["n_modes"] + 1}}
    for d in (base, more, scn_c.resolved_dict(), more):
        Simulation(scenario_from_dict(d))
    assert len(simmod._MODES) == 2 and len(calls) == 3   # `more` was reused
    Simulation(scenario_from_dict(base))                  # dropped as least recently used
    assert len(calls) == 4
