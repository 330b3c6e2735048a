"""Scenario -> physics: the shipped scenarios build the same bridges as the physics presets."""
import numpy as np
import pytest

from vbi_ros.physics.presets import get_beam
from vbi_ros.sim.build import build_beam, build_runs, path_extent
from vbi_ros.sim.scenario import load_scenario

PAPER = [f"paper-ex{i}-{v}" for i in (1, 2, 3) for v in ("intact", "1crack", "3cracks")]


@pytest.mark.parametrize("name", PAPER)
def test_paper_scenarios_match_physics_presets(name):
    """The YAML presets (user-editable) and physics/presets.py (used by `modes` and the
    docs' tables) describe one bridge: same geometry, cracks and so the same frequencies."""
    a, b = build_beam(load_scenario(name)), get_beam(name)
    assert a.length == b.length and tuple(a.supports) == tuple(b.supports)
    np.testing.assert_allclose([(c.x, c.flexibility) for c in a.cracks],
                               [(c.x, c.flexibility) for c in b.cracks], rtol=1e-14)
    np.testing.assert_allclose(a.modes(8).omega, b.modes(8).omega, rtol=1e-12)


def test_default_is_ex3_3cracks_with_truck_and_class_b():
    s = load_scenario("default")
    np.testing.assert_allclose(build_beam(s).modes(5).omega,
                               get_beam("paper-ex3-3cracks").modes(5).omega, rtol=1e-12)
    assert [v.type for v in s.vehicles] == ["truck7dof"]
    assert s.road.type == "rough" and s.road.iso_letter == "B"
    assert 9.0 <= s.duration_s <= 11.0
    assert len([x for x in s.sensors if hasattr(x, "x")]) == 12


def test_entry_time_semantics_and_road_extent():
    """Scenario entry_time: the vehicle appears approach_length before the deck; the solver's
    entry time is when the leading wheel reaches the deck; the road covers every wheel."""
    s = load_scenario("default")
    (run,) = build_runs(s)
    v = s.vehicles[0]
    assert run.entry_time == pytest.approx(v.entry_time + v.approach_length / v.speed)
    assert run.start_time == pytest.approx(v.entry_time)
    lo, hi = path_extent(s, [run])
    dx = run.model.wheel_dx
    assert lo <= run.start_x(s.bridge.length) + dx.min()
    assert hi >= float(run.x_ref(s.duration_s + 1.0, s.bridge.length)) + dx.max()


def test_coarse_dt_on_a_rough_road_stays_inside_the_profile():
    """The road covers the solver's look-ahead too (it precomputes up to 4096 steps), so a
    coarse dt does not run off the profile at the end of a run."""
    from vbi_ros.sim.simulation import Simulation
    sim = Simulation.load("default", overrides=["solver.dt=0.005", "bridge.n_modes=3",
                                                "sensors=[]"])
    while not sim.done:
        sim.advance(1000)
    assert sim.time == pytest.approx(sim.duration, abs=0.005)


def test_long_run_road_does_not_grow_with_the_duration():
    """Issue 15: the road of a fixed list covers the historical extent (bits of existing
    scenarios) only while that is <= LEGACY_ROAD_SPAN_MAX; beyond, the physical extent
    (approach, deck, run-out), the same for 600 s and 3600 s, and every active wheel stays on
    it. Memory measured with tracemalloc: the same profile size whatever the duration."""
    import tracemalloc

    from vbi_ros.sim import build
    from vbi_ros.sim.build import LEGACY_ROAD_SPAN_MAX, physical_extent

    short = load_scenario("default")
    lo10, hi10 = path_extent(short, build_runs(short))
    assert hi10 - lo10 <= LEGACY_ROAD_SPAN_MAX + 10        # 10 s: today's extent, today's bits
    assert hi10 >= float(build_runs(short)[0].x_ref(short.duration_s + 1.0, short.bridge.length))
    sizes, extents = [], []
    for dur in (600, 3600):
        s = load_scenario("default", [f"solver.duration={dur}"])
        runs = build_runs(s)
        extents.append(path_extent(s, runs))
        tracemalloc.start()
        road = build.build_road(s, runs)
        sizes.append(tracemalloc.get_traced_memory()[1])
        tracemalloc.stop()
        assert road.x_max - road.x_min < 400.0
        for r in runs:     # every wheel while active is on the profile
            t = np.linspace(max(r.start_time, 0.0), r.end_time(s.bridge.length), 200)
            xw = r.x_ref(t, s.bridge.length)[:, None] + r.direction * r.model.wheel_dx[None, :]
            assert road.x_min <= xw.min() and xw.max() <= road.x_max
    assert extents[0] == extents[1]
    assert sizes[1] <= 1.05 * sizes[0] + 1e6      # no growth with the duration
    lo, hi = physical_extent(short.bridge.length, build_runs(short))
    assert lo >= lo10 and hi <= hi10


def test_stream_path_extent_holds_every_wheel_of_any_run():
    from vbi_ros.physics.solver import VehicleRun
    from vbi_ros.physics.vehicles import SprungMass, Truck7DOF
    from vbi_ros.sim.build import stream_path_extent

    L, A, R = 30.0, 40.0, 25.0
    truck = Truck7DOF()
    vlen = float(truck.wheel_dx.max() - truck.wheel_dx.min())
    lo, hi = stream_path_extent(L, A, R, vlen, margin=0.0)
    for model in (truck, SprungMass(1450.0, 6e4)):
        for d in (1, -1):
            r = VehicleRun(model, 22.0, entry_time=3.0, direction=d, approach=A, runout=R)
            t = np.linspace(r.start_time, r.end_time(L), 500)
            xw = r.x_ref(t, L)[:, None] + d * model.wheel_dx[None, :]
            assert lo - 1e-9 <= xw.min() and xw.max() <= hi + 1e-9
    with pytest.raises(ValueError, match="approach"):
        stream_path_extent(L, -1.0, R, vlen)
