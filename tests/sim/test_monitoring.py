"""Long-term monitoring scenarios (issue 15): the sections traffic, environment, ambient and
damage through Simulation and a headless bag.

What is proved here (the physics of each building block and of the solver inputs is tested in
tests/physics/test_traffic.py, test_environment.py, test_ambient.py, test_damage.py,
test_solver_stream.py):
- bad input: one line per problem, at the key, for every rule the issue names;
- today's scenarios resolve (and hash) as before; a monitoring run that changes nothing
  physically (k_E = 0, no other section) gives the plain run's bits;
- determinism: the same seed gives the same bits whatever the chunking; another seed differs;
- the timeline: damage changes take effect at ceil(t/dt) steps, the ground truth is
  re-published there with t_effective_s / damage_state, the state stream tells each sample's
  state, and E/E_ref follows the environment's T (an independent evaluation of the model);
- the presets run end to end (shortened) into a bag read back by an independent reader.
"""
from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from vbi_ros.physics import environment as pe
from vbi_ros.sim import monitoring
from vbi_ros.sim import scenario as sc
from vbi_ros.sim.simulation import Simulation

EX3 = "paper-ex3-intact"


def _ex3(**extra) -> dict:
    d = sc.load_scenario(EX3).resolved_dict()
    d.update(extra)
    return d


def _problems(d: dict) -> list[str]:
    with pytest.raises(sc.ScenarioError) as e:
        sc.scenario_from_dict(d)
    return e.value.problems


LANE = {"name": "east", "direction": 1, "rate": 300.0, "fleet": {"car": 0.9, "truck": 0.1}}


def _traffic_scenario(**extra) -> dict:
    d = _ex3(**extra)
    d["vehicles"], d["sensors"] = [], [s for s in d["sensors"] if "vehicle" not in s]
    d["solver"]["duration"] = 600.0
    d.setdefault("traffic", {"lanes": [dict(LANE)]})
    return d


# ---------------------------------------------------------------------------------------------
# the scenario


@pytest.mark.parametrize("text, seconds", [("24h", 86400.0), ("86400", 86400.0),
                                           ("90min", 5400.0), ("2.5d", 216000.0),
                                           ("30s", 30.0), ("1e3", 1000.0)])
def test_duration_forms(text, seconds):
    s = sc.load_scenario(EX3, overrides=[f"solver.duration={text}"])
    assert s.duration_s == seconds and not s.unbounded
    assert s.n_steps == math.ceil(seconds / s.solver.dt - 1e-9)


def test_unbounded_duration():
    s = sc.load_scenario(EX3, overrides=["solver.duration=unbounded"])
    assert s.unbounded and s.duration_s == math.inf and s.n_steps == sc.UNBOUNDED_STEPS
    assert s.derived()["duration"] is None
    json.dumps(s.resolved_dict(), allow_nan=False)      # still valid JSON


def test_todays_scenarios_resolve_without_the_new_keys():
    for name in sc.list_presets():
        d = sc.load_scenario(name).resolved_dict()
        if not name.startswith("monitoring"):
            assert not set(sc.MONITORING_KEYS) & set(d), name
        assert sc.scenario_hash(sc.scenario_from_dict(d)) == \
            sc.scenario_hash(sc.load_scenario(name))


def _lane(**kw) -> dict:
    return dict(LANE, **kw)


@pytest.mark.parametrize("patch, line", [
    (lambda d: d["traffic"]["lanes"][0].update(rate=0.0),
     "traffic.lanes[0].rate: rate (vehicles/hour) must be > 0, got 0.0"),
    (lambda d: d["traffic"]["lanes"][0].update(rate=-5.0),
     "traffic.lanes[0].rate: rate (vehicles/hour) must be > 0, got -5.0"),
    (lambda d: d["traffic"]["lanes"][0].update(fleet={"car": 0.0, "truck": 0.0}),
     "traffic.lanes[0].fleet: the weights sum to zero; give at least one weight > 0"),
    (lambda d: d["traffic"]["lanes"][0].update(fleet={"bus": 1.0}),
     "traffic.lanes[0].fleet: unknown template(s) bus (templates: car, truck)"),
    (lambda d: d["traffic"]["lanes"].append(_lane(name="east")),
     "traffic.lanes[1].name: duplicate lane 'east'"),
    (lambda d: d["traffic"]["lanes"][0].update(rate=None, hourly=[100.0] * 23),
     "traffic.lanes[0].hourly: hourly profile: give 24 values (vehicles/hour), got 23"),
    (lambda d: d["traffic"]["lanes"][0].update(min_headway=20.0),
     "traffic.lanes[0].min_headway: peak rate 300 veh/h reaches the capacity "
     "3600/min_headway = 180 veh/h; lower the rate or min_headway (20 s)"),
    (lambda d: d["traffic"]["lanes"][0].update(hourly=[1.0] * 24),
     "traffic.lanes[0]: give exactly one of rate, hourly, table, csv (got rate, hourly)"),
])
def test_bad_traffic_is_one_line(patch, line):
    d = _traffic_scenario()
    patch(d)
    assert _problems(d) == [line]


def test_traffic_after_last_vehicle():
    # traffic beside a fixed vehicles list: tests/sim/test_traffic_beside_vehicles.py
    d = _traffic_scenario()
    d["solver"]["duration"] = {"after_last_vehicle": 2.0}
    assert _problems(d) == ["solver.duration: after_last_vehicle cannot end a run with traffic "
                            "(its vehicles never stop coming); give seconds (e.g. 24h) or "
                            "unbounded"]


def test_bad_damage_is_one_line_each():
    d = _ex3(damage={"cracks": [
        {"x": 60.0, "times": [10.0, 20.0], "depths": [0.1, 2.5]},     # deeper than 2.0 m
        {"x": 35.0, "times": [5.0], "depths": [0.1]},                 # on a pier
        {"x": 20.0, "times": [5.0, 50.0], "depths": [0.1, 0.2]},      # after the end (~10 s)
        {"x": 90.0, "times": [5.0, 6.0], "depths": [0.3, 0.2]},       # heals
    ]})
    d["solver"]["duration"] = 30.0
    assert _problems(d) == [
        "damage.cracks[0].depths: 2.5 m must be < the section height 2 m at x = 60 m",
        "damage.cracks[1].x: 35 m is on the support at x = 35 m; move the crack off the support",
        "damage.cracks[2].times: time 50 s is after the end of the run (30 s)",
        "damage.cracks[3].depths: must not decrease (a crack does not heal); 0.2 m at "
        "6 s follows 0.3 m"]


def test_temperature_csv_problems(tmp_path):
    gap, back, short = tmp_path / "gap.csv", tmp_path / "back.csv", tmp_path / "short.csv"
    gap.write_text("time_s, temperature_C\n0, 10\n600, 11\n9000, 12\n")
    back.write_text("0, 10\n600, 11\n300, 12\n")
    short.write_text("0, 10\n60, 11\n")
    lines = []
    for p in (gap, back, short):
        d = _ex3(environment={"temperature": {"type": "csv", "path": str(p)}})
        d["solver"]["duration"] = 120.0
        lines += _problems(d)
    assert lines == [
        f"environment.temperature: temperature CSV {gap}: gap of 8400 s between t = 600 and "
        "9000 s exceeds max_gap = 3600 s",
        f"environment.temperature: temperature CSV {back}: time must increase strictly; row 2 "
        "(t = 300 s) is not after row 1 (t = 600 s)",
        "environment.temperature: the CSV covers t = 0 to 60 s; the run needs 0 to 120 s"]


def test_cli_bad_input_is_one_line():
    out = subprocess.run([sys.executable, "-m", "vbi_ros", "simulate", "monitoring-hour",
                          "--duration", "2min", "--bag", "/nonexistent/never"],
                         capture_output=True, text=True)
    assert out.returncode == 2 and out.stdout == ""
    assert out.stderr.strip().splitlines() == [
        "vbi-ros: error: invalid scenario monitoring-hour: damage.cracks[0].times: time 1200 s "
        "is after the end of the run (120 s)"]
    out = subprocess.run([sys.executable, "-m", "vbi_ros", "simulate", EX3, "--duration",
                          "unbounded", "--bag", "/nonexistent/never"],
                         capture_output=True, text=True)
    assert out.returncode == 2
    assert out.stderr.strip().splitlines()[-1] == (
        "vbi-ros: error: solver.duration is unbounded: a headless run needs an end; give one "
        "(e.g. --duration 24h)")


def test_subsystem_seeds_are_independent_and_stable():
    a, b = monitoring.seeds(0), monitoring.seeds(1)
    assert len(set(a.values()) | set(b.values())) == 6
    assert a == monitoring.seeds(0)
    assert all(v.bit_length() > 64 for v in a.values())


# ---------------------------------------------------------------------------------------------
# runs


def _all_sections(duration=12.0, **extra) -> dict:
    d = _traffic_scenario(**extra)
    d["solver"]["duration"] = duration
    d["bridge"]["damping"] = 0.02
    d["traffic"] = {"approach_length": 10.0, "lanes": [
        _lane(rate=1800.0), _lane(name="west", direction=-1, rate=1500.0)]}
    d["environment"] = {"temperature": {"type": "daily", "noise_std": 2.0,
                                        "correlation_time": 1200.0, "knot_interval": 20.0}}
    d["ambient"] = {"spectrum": {"type": "white_noise", "S0": 400.0},
                    "spatial": "independent", "n_segments": 3}
    d["damage"] = {"cracks": [{"x": 60.0, "times": [3.0005, 6.0], "depths": [0.2, 0.4]}],
                   "depth_step": 0.1}
    d["truth_rate"] = 10.0
    d["start_hour"] = 8.0
    d["sensors"].append({"id": "deck_temp", "type": "temperature", "x": 60.0, "rate": 10.0})
    return d


def _run(sim: Simulation, chunk) -> tuple[dict, np.ndarray]:
    out: dict = {}
    truth = []
    sizes = iter(chunk) if not isinstance(chunk, int) else None
    while not sim.done:
        b = sim.advance(next(sizes) if sizes is not None else chunk)
        for k, smp in b.sensors.items():
            out.setdefault(k, []).append(smp.measured)
        if b.truth is not None:
            truth.append(b.truth.measured)
    return {k: np.vstack(v) for k, v in out.items()}, \
        (np.vstack(truth) if truth else np.zeros((0, 3)))


@pytest.fixture(scope="module")
def full():
    return sc.scenario_from_dict(_all_sections())


def test_same_seed_same_bits_whatever_the_chunking(full):
    ref, ref_truth = _run(Simulation(full), 2000)
    rng = np.random.default_rng(1)
    odd, odd_truth = _run(Simulation(full), (int(k) for k in rng.integers(1, 1700, 10_000)))
    assert ref.keys() == odd.keys()
    for k in ref:
        assert ref[k].tobytes() == odd[k].tobytes(), k
    assert ref_truth.tobytes() == odd_truth.tobytes()
    other, other_truth = _run(Simulation(full, seed=7), 2000)
    for k in ref:
        assert not np.array_equal(ref[k], other[k]), k
    assert not np.array_equal(ref_truth[:, 1], other_truth[:, 1])      # temperature noise
    assert np.array_equal(ref_truth[:, 0], other_truth[:, 0])          # same damage timeline


def test_same_bits_whatever_the_chunking_over_e_ratio_updates():
    """Over several E-ratio updates (every 10 s) with dense traffic: the update recomputes
    the accelerations from the solver's tables, so the runs in those tables at each update
    must not depend on how advance() is called (they did once: runs were handed to the
    solver as each batch reached them, and an early refill moved the live set)."""
    # the preset at its morning peak: 110 s, 11 updates (the old hand-out differed from 100 s)
    d = sc.load_scenario("monitoring-day").resolved_dict()
    d["solver"]["duration"], d["start_hour"], d["damage"] = 110.0, 8.0, None
    scn = sc.scenario_from_dict(d)
    ref, ref_truth = _run(Simulation(scn), 2000)
    odd, odd_truth = _run(Simulation(scn), 777)
    for k in ref:
        assert ref[k].tobytes() == odd[k].tobytes(), k
    assert ref_truth.tobytes() == odd_truth.tobytes()


def test_timeline_ground_truth_and_state_stream(full):
    sim = Simulation(full)
    dt = sim.dt
    # states: 0 intact; 0.2 m at 3.0005 s; 0.3 m half-way; 0.4 m at 6 s (depth step 0.1 m)
    assert [s.t_start for s in sim.timeline.states] == [0.0, 3.0005, 4.50025, 6.0]
    assert list(sim._change_steps) == [3001, 4501, 6000]        # ceil(t / dt)
    gt0 = sim.ground_truth()
    assert gt0["damage_state"] == 0 and gt0["t_effective_s"] == 0.0 and not gt0["damaged"]
    assert [d["t_effective_s"] for d in gt0["damage_timeline"]] == [0.0, 3.001, 4.501, 6.0]
    changes, truth, temp = [], [], []
    while not sim.done:
        b = sim.advance(777)
        truth.append((b.truth.t, b.truth.measured))
        temp.append(b.sensors["deck_temp"])
        changes += sim.ground_truth_changes()
    assert [t for t, _ in changes] == [3.001, 4.501, 6.0]
    assert [g["damage_state"] for _, g in changes] == [1, 2, 3]
    assert [g["t_effective_s"] for _, g in changes] == [3.001, 4.501, 6.0]
    depths = [[c["depth"] for c in g["cracks"]] for _, g in changes]
    np.testing.assert_allclose(np.array(depths), [[0.2], [0.3], [0.4]], rtol=1e-14)
    f1 = [g["frequencies_damaged_hz"][0] for _, g in [(0, gt0)] + changes]
    assert all(a > b for a, b in zip(f1, f1[1:]))                  # deeper crack, lower f1
    t = np.concatenate([x for x, _ in truth])
    v = np.vstack([y for _, y in truth])
    np.testing.assert_array_equal(t, np.arange(len(t)) * 100 * dt)   # steps k * dt
    expect = np.searchsorted([3.001, 4.501, 6.0], t + 1e-9, side="right")
    np.testing.assert_array_equal(v[:, 0], expect)
    # T(t) and E/E_ref against the physics model rebuilt independently from the seed
    env = full.environment
    model = pe.TemperatureModel(12.0, 5.0, 15.0, 0.0, 200.0, 2.0, 1200.0, 20.0, 8.0, 0.0,
                                monitoring.subsystem_seed(full.seed, "temperature"))
    np.testing.assert_array_equal(v[:, 1], model.temperature(t))
    # the temperature sensor samples the same T(t) (clean value at its sample instants)
    ts = np.concatenate([x.t for x in temp])
    np.testing.assert_array_equal(np.vstack([x.clean for x in temp])[:, 0], model.temperature(ts))
    k = np.rint(t / dt).astype(int)
    block = np.where(k > 0, (k - 1) // 10_000 * 10_000, 0)
    r = 1.0 + env.k_E_value * (model.temperature(block * dt) - 20.0)
    np.testing.assert_allclose(v[:, 2], r, rtol=0, atol=1e-15)
    assert v[:, 2].min() != 1.0


def test_no_op_monitoring_run_is_bit_identical_to_the_plain_run():
    """k_E = 0: the monitoring path (E-ratio blocks, segments, the solver's stiffness ratio
    1) gives the plain run's bits."""
    d = _ex3()
    d["solver"]["duration"] = 12.0
    plain = Simulation(sc.scenario_from_dict(d))
    d["environment"] = {"k_E": 0.0}
    mon = Simulation(sc.scenario_from_dict(d))
    a, _ = _run(plain, 2000)
    b, truth = _run(mon, 2000)
    for k in a:
        assert a[k].tobytes() == b[k].tobytes(), k
    assert np.all(truth[:, 2] == 1.0) and np.all(truth[:, 0] == 0)


def test_traffic_vehicles_come_and_go(full):
    sim = Simulation(full)
    on = []
    while not sim.done:
        sim.advance(500)
        st = sim.status()
        on.append(st["vehicles_on_bridge"])
    from vbi_ros.physics.traffic import TrafficStream
    lanes = full.traffic.physics_lanes(full.start_hour)
    stream = TrafficStream(lanes, monitoring.subsystem_seed(full.seed, "traffic"))
    ahead = sim._traffic.lookahead
    arrivals = stream.window(0.0, full.duration_s + ahead + sim.dt)
    starts = [a.time - full.traffic.approach_length / a.speed for a in arrivals]
    assert st["vehicles_total"] == sum(1 for s in starts if s < full.duration_s + sim.dt)
    assert max(on) >= 2 and len(sim.solver.live_ids) < st["vehicles_total"]


def test_monitoring_hour_preset_to_a_bag(tmp_path, capsys):
    from mcap.reader import make_reader

    from vbi_ros.bags.headless import write_bag
    from vbi_ros.shm.truth import TruthTimeline
    scn = sc.load_scenario("monitoring-hour", overrides=[
        "solver.duration=45", "damage.cracks.0.times=[15.0, 30.0]"])
    sim = Simulation(scn)
    res = write_bag(sim, tmp_path / "bag", progress=False)
    assert res["messages"]["/vbi/ground_truth"] == len(sim.timeline) == 8
    assert res["messages"]["/vbi/ground_truth/state"] == 46
    assert res["messages"]["/vbi/bridge/accel/span2_accel"] == 4501
    files = sorted((tmp_path / "bag").glob("*.mcap"))
    gts = []
    with open(files[0], "rb") as fh:
        for _, ch, msg in make_reader(fh).iter_messages(topics=["/vbi/ground_truth"]):
            gts.append(msg.log_time)
    expect = [0.0] + [round(math.ceil(s.t_start / 1e-3 - 1e-9) * 1e-3, 6)
                      for s in sim.timeline.states[1:]]
    assert [round(t / 1e9 - 1.0, 6) for t in gts] == expect
    from vbi_ros.bags.reader import load
    bag = load(tmp_path / "bag")
    tl = TruthTimeline.from_bag(bag)
    assert len(tl.states) == 8 and not tl.states[0].damaged and tl.states[1].damaged
    assert tl.onsets()[0].t == pytest.approx(15.0)
    # traffic ground truth: one record per vehicle at its deck entry, the stream's arrivals
    from vbi_ros.physics.traffic import TrafficStream
    recs = [json.loads(m) for m in bag.topics["/vbi/ground_truth/traffic"].messages]
    lanes = scn.traffic.physics_lanes(scn.start_hour)
    arr = TrafficStream(lanes, monitoring.subsystem_seed(scn.seed, "traffic")).window(0.0, 45.0)
    assert [(r["t_entry_s"], r["lane"], r["gross_mass_kg"]) for r in recs] == \
        [(a.time, a.lane, a.gross_mass) for a in arr]
    logs = np.asarray(bag.topics["/vbi/ground_truth/traffic"].log_time)
    np.testing.assert_array_equal(logs, sim.stamp_ns(np.array([a.time for a in arr])))
    # the monitoring figure's data from the bag alone
    from vbi_ros.plots.monitoring import monitoring_series, plot_monitoring
    d = monitoring_series(bag)
    assert d["traffic_count"][0] == pytest.approx(len(arr) * 3600.0 / 45.0)
    assert d["onset_h"] == pytest.approx(12.0 + 15.0 / 3600.0)
    f = np.array([g["frequencies_damaged_hz"][0] for g in
                  (json.loads(m) for m in bag.topics["/vbi/ground_truth"].messages)])
    assert d["f1_hz"][0] == pytest.approx(f[0] * np.sqrt(sim.modulus_ratio_at(0)), rel=1e-15)
    assert d["f1_hz"][-1] == pytest.approx(f[-1] * np.sqrt(sim.modulus_ratio_at(45000)), rel=1e-15)
    plot_monitoring(bag, tmp_path / "monitoring.png")
    assert (tmp_path / "monitoring.png").stat().st_size > 10_000
    # `plot --monitoring` streams the few topics it needs (a day's bag does not fit load()):
    # the same data to the bit
    from vbi_ros.plots.monitoring import stream_monitoring_bag
    ds = monitoring_series(stream_monitoring_bag(tmp_path / "bag"))
    assert ds.keys() == d.keys()
    for key, value in d.items():
        if isinstance(value, np.ndarray):
            np.testing.assert_array_equal(ds[key], value, err_msg=key)
        else:
            assert ds[key] == value, key
    from vbi_ros.cli.main import main
    assert main(["plot", str(tmp_path / "bag"), "--monitoring", "--out",
                 str(tmp_path / "fig")]) == 0
    assert (tmp_path / "fig" / "monitoring.png").stat().st_size > 10_000
    capsys.readouterr()
    assert main(["plot", str(tmp_path / "bag"), "--monitoring", "--accel", "nope", "--out",
                 str(tmp_path / "fig2")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "'nope' not in the bag (span1_accel, span2_accel, span3_accel)" \
        in err[0], err
