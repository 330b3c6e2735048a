"""The scenario describes, physics owns: each default, table, formula and rule the scenario
uses is read from vbi_ros.physics (docs/DESIGN.md, "Who owns which rule"). These tests show
the scenario's value IS the physics value, and that a change on the physics side is seen by
the scenario without a second edit."""
from __future__ import annotations

import dataclasses
import inspect
import math
import random
import subprocess
import sys

import numpy as np
import pytest
from scipy.integrate import quad

from vbi_ros.physics import beam as pb
from vbi_ros.physics import crack as pcrack
from vbi_ros.physics import crossing, newmark
from vbi_ros.physics import roughness as pr
from vbi_ros.physics import vehicles as pv
from vbi_ros.sim import scenario as sc
from vbi_ros.sim.build import build_runs, build_vehicle_model

BRIDGE = {"pieces": [{"type": "rectangular", "length": 50.0, "E": 3e10, "rho": 2500.0,
                      "b": 5.0, "h": 1.0}],
          "supports": [{"x": 0.0}, {"x": 50.0}]}


def scenario(**parts):
    return sc.scenario_from_dict({"bridge": BRIDGE, "solver": {"duration": 1.0}, **parts})


def problems(**parts):
    with pytest.raises(sc.ScenarioError) as e:
        scenario(**parts)
    return e.value.problems


# ------------------------------------------------------------------------------ vehicles

VEHICLES = [(sc.SDOFVehicle, pv.SprungMass, pv.SprungMassParams, pv.SPRUNG_MASS_DEFAULTS),
            (sc.Truck7DOF, pv.Truck7DOF, pv.Truck7DOFParams, pv.TRUCK7DOF_DEFAULTS)]


@pytest.mark.parametrize("model, physics, params, defaults", VEHICLES,
                         ids=["sdof", "truck7dof"])
def test_vehicle_defaults_are_the_physics_defaults(model, physics, params, defaults):
    sig = inspect.signature(physics).parameters
    names = set(model.PHYSICS_NAMES.values())
    # the mapping covers every constructor parameter, and the parameter dataclass mirrors them
    assert names == set(sig) == {f.name for f in dataclasses.fields(params)}
    for field, ph in model.PHYSICS_NAMES.items():
        want = getattr(defaults, ph)
        assert model.model_fields[field].default is want, field     # the same object
        assert sig[ph].default is want, ph


@pytest.mark.parametrize("kind", ["sdof", "truck7dof"])
def test_default_vehicle_builds_the_physics_default_model(kind):
    v = scenario(vehicles=[{"type": kind, "id": "v", "speed": 10.0}]).vehicles[0]
    got = build_vehicle_model(v)
    ref = pv.SprungMass() if kind == "sdof" else pv.Truck7DOF()
    for a in ("M", "C", "K", "gravity"):
        assert np.array_equal(getattr(got, a), getattr(ref, a)), a
    assert [(w.dx, w.dy, w.k_tyre, w.c_tyre) for w in got.wheels] == \
        [(w.dx, w.dy, w.k_tyre, w.c_tyre) for w in ref.wheels]


def test_a_physics_default_edit_reaches_the_scenario_and_its_schema():
    # one edit on the physics side (the parameter dataclass) and the scenario, its JSON
    # Schema and the physics constructor all follow; run fresh so the edit precedes import
    code = (
        "import dataclasses\n"
        "from vbi_ros.physics import vehicles as pv\n"
        "pv.TRUCK7DOF_DEFAULTS = dataclasses.replace(pv.TRUCK7DOF_DEFAULTS, m_body=1234.5)\n"
        "pv.SPRUNG_MASS_DEFAULTS = dataclasses.replace(pv.SPRUNG_MASS_DEFAULTS, k_s=7.5e5)\n"
        "from vbi_ros.sim import scenario as sc\n"
        "t = sc.Truck7DOF(type='truck7dof', id='t', speed=10.0)\n"
        "s = sc.SDOFVehicle(type='sdof', id='s', speed=10.0)\n"
        "d = sc.json_schema()['$defs']\n"
        "print(t.body_mass, s.k, d['Truck7DOF']['properties']['body_mass']['default'],\n"
        "      d['SDOFVehicle']['properties']['k']['default'])\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.split()
    assert out == ["1234.5", "750000.0", "1234.5", "750000.0"]


def test_axle_roll_factor_is_the_physics_rule(monkeypatch):
    def truck():
        return sc.Truck7DOF(type="truck7dof", id="t", speed=10.0, track_rear=2.0)
    t = truck()
    assert t.front_axle_roll_inertia == pv.axle_roll_inertia(t.front_axle_mass, t.track_front)
    assert sc.AXLE_ROLL_FACTOR is pv.AXLE_ROLL_FACTOR
    monkeypatch.setattr(pv, "AXLE_ROLL_FACTOR", 0.25)   # a physics-side change ...
    t = truck()                                          # ... seen by the scenario
    assert t.rear_axle_roll_inertia == t.rear_axle_mass * 2.0**2 * 0.25
    assert t.rear_axle_roll_inertia == pv.Truck7DOF(s_rear=2.0).params["I_roll_axle_rear"]


# ------------------------------------------------------------------------------ road


def test_road_classes_are_the_physics_tables():
    assert sc.CLASS_NAMES["iso8608"] == [*pr.ISO8608_CLASSES, *pr.PAPER_NAME_TO_ISO]
    assert sc.CLASS_NAMES["paper"] == list(pr.PAPER_TABLE1_CLASSES)
    assert sc.RoughRoad.model_fields["n1"].default is pr.DEFAULT_N1
    assert sc.RoughRoad.model_fields["n2"].default is pr.DEFAULT_N2
    for conv, names in sc.CLASS_NAMES.items():
        for name in names:
            for level in pr.LEVELS:
                try:
                    want = (pr.class_gd(name, conv, level), pr.CONVENTIONS[conv])
                except ValueError:   # an open end of the ISO scale: the scenario refuses it
                    with pytest.raises(ValueError, match="has no .* bound"):
                        sc.RoughRoad(**{"type": "rough", "class": name, "convention": conv,
                                        "class_value": level})
                    continue
                road = sc.RoughRoad(**{"type": "rough", "class": name, "convention": conv,
                                       "class_value": level})
                assert road.phi_and_n0() == want


def test_a_physics_roughness_table_edit_reaches_the_scenario(monkeypatch):
    monkeypatch.setitem(pr.ISO8608_CLASSES, "B", (1e-6, 2e-6, None))
    road = scenario(road={"type": "rough", "class": "B"}).road
    assert road.phi_and_n0() == (2e-6, 0.1)
    # the open upper end is now refused for B, as the physics table says
    assert problems(road={"type": "rough", "class": "B", "class_value": "upper"}) == [
        "road: ISO 8608 class B has no upper bound (use geometric_mean or lower)"]


# ------------------------------------------------------------------------------ sections

PIECES = [
    {"type": "rectangular", "length": 7.3, "E": 3.1e10, "rho": 2450.0, "b": 3.3, "h": 0.77},
    {"type": "direct", "length": 7.3, "EI": 3.1e10, "mass": 2450.0, "height": 0.77,
     "c_bottom": 0.3},
    {"type": "haunch", "length": 12.5, "E": 3e10, "rho": 2400.0, "b": 7.5, "h_start": 2.0,
     "h_end": 4.5},
    {"type": "tabulated", "length": 10.0, "E": 3e10, "rho": 2400.0, "s": [0.0, 4.0, 10.0],
     "h": [1.0, 1.5, 0.8], "b": [2.0, 3.0, 2.5]},
]


@pytest.mark.parametrize("data", PIECES, ids=lambda d: d["type"])
def test_piece_mechanics_are_the_physics_piece(data, monkeypatch):
    bridge = sc.Bridge(pieces=[data], supports=[{"x": 0.0}, {"x": data["length"]}])
    p = bridge.pieces[0]
    phys = p.physics()
    xs = np.linspace(0.0, p.length, 9)
    for mine, theirs in (("EI_at", "EI"), ("mass_at", "mass"), ("height_at", "height"),
                         ("c_bottom_at", "c_bottom")):
        assert [getattr(p, mine)(x) for x in xs] == [float(getattr(phys, theirs)(x))
                                                     for x in xs], mine
    # the mass integral against an independent quadrature of the physics mass law
    knots = [4.0] if data["type"] == "tabulated" else None
    ref = quad(lambda x: float(phys.mass(x)), 0.0, p.length, points=knots, epsabs=0,
               epsrel=1e-13)[0]
    assert p.total_mass() == pytest.approx(ref, rel=1e-12)
    assert bridge.total_mass() == phys.total_mass()
    # a change of the physics section law is what the scenario reports
    monkeypatch.setattr(type(phys), "EI", lambda self, xi: np.full(np.shape(xi), 42.0))
    assert p.EI_at(0.5) == 42.0 and bridge.EI(0.5) == 42.0


# ------------------------------------------------------------------------------ crossings


def test_crossing_times_are_the_solvers():
    rng = random.Random(7)
    for _ in range(200):
        v = {"type": rng.choice(["truck7dof", "sdof", "moving_force", "moving_mass"]),
             "id": "v", "speed": rng.uniform(1.0, 40.0), "entry_time": rng.uniform(0.0, 5.0),
             "approach_length": rng.choice([0.0, 10.0, rng.uniform(0.0, 30.0)]),
             "direction": rng.choice([1, -1])}
        s = scenario(vehicles=[v])
        veh, run, L = s.vehicles[0], build_runs(s)[0], s.bridge.length
        # bit for bit what the solver (VehicleRun) computes
        assert veh.exit_time(L) == run.exit_time(L)
        assert veh.start_x(L) == run.start_x(L)
        assert veh.deck_entry_time() == run.entry_time
        assert veh.wheel_extent() == (run.model.wheel_dx.max(), run.model.wheel_dx.min())


def test_a_crossing_rule_edit_reaches_scenario_and_solver(monkeypatch):
    s = scenario(vehicles=[{"type": "truck7dof", "id": "t", "speed": 10.0}],
                 solver={"duration": {"after_last_vehicle": 1.0}})
    before = s.duration_s
    monkeypatch.setattr(crossing, "exit_time", lambda *a: 100.0)
    assert s.vehicles[0].exit_time(50.0) == 100.0 == build_runs(s)[0].exit_time(50.0)
    assert s.duration_s == 101.0 != before


# ------------------------------------------------------------------------------ cracks


def test_crack_rules_are_physics_rules(monkeypatch):
    assert (sc.CRACK_DEPTH_MIN_RATIO, sc.CRACK_FLEX_MIN_RATIO, sc.CRACK_DEPTH_WARN_RATIO) == (
        pcrack.DEPTH_MIN_RATIO, pcrack.FLEX_MIN_RATIO, pcrack.FIT_MAX_DEPTH_RATIO)
    with pytest.raises(pcrack.CrackError) as e:
        pcrack.check_section(20.0, 1.0, depth=1.0)
    assert (e.value.field, str(e.value)) == (
        "depth", "crack at x=20 m: depth 1 m must be < the section height 1 m at x = 20 m")
    # the scenario locates the physics error at the crack's field, one line
    assert problems(cracks=[{"x": 20.0, "depth": 1.0}]) == [
        "cracks[0].depth: 1 m must be < the section height 1 m at x = 20 m"]
    # a physics-side change of a bound is what the scenario applies
    monkeypatch.setattr(pcrack, "DEPTH_MIN_RATIO", 0.5)
    (line,) = problems(cracks=[{"x": 20.0, "depth": 0.3}])
    assert line.startswith("cracks[0].depth: 0.3 m is too shallow to model: below 0.5 of")
    monkeypatch.setattr(pcrack, "FIT_MAX_DEPTH_RATIO", 0.2)
    monkeypatch.setattr(pcrack, "DEPTH_MIN_RATIO", 1e-4)
    (w,) = scenario(cracks=[{"x": 20.0, "depth": 0.3}]).warnings()
    assert w.startswith("cracks[0].depth: 0.3 m is 30 % of the section height 1 m")


# ------------------------------------------------------------------------------ Newmark


def test_newmark_numerics_are_physics(monkeypatch):
    assert sc.newmark_period_error is newmark.period_error
    assert sc._newmark_critical is newmark.critical_omega_dt
    # the scenario's stability warning asks physics which (beta, gamma) are unconditional
    assert scenario(solver={"duration": 1.0, "beta": 0.25}).warnings() == []
    monkeypatch.setattr(newmark, "unconditionally_stable", lambda beta, gamma: False)
    monkeypatch.setattr(newmark, "critical_omega_dt", lambda beta, gamma: math.inf)
    (w,) = scenario(solver={"duration": 1.0, "beta": 0.25}).warnings()
    assert w == ("solver.beta: Newmark beta=0.25, gamma=0.5 is only conditionally stable "
                 "(needs omega_max*dt < inf)")


def test_physics_total_mass_closed_forms():
    # independent answers: a haunch's closed form and Simpson on a tabulated piece against
    # quadrature of their mass laws (physics' own section laws, no scenario involved)
    for p in (pb.HaunchPiece(12.5, 3e10, 2400.0, 7.5, 2.0, 4.5),
              pb.TabulatedPiece((0.0, 4.0, 10.0), (1.0, 1.5, 0.8), (2.0, 3.0, 2.5), 3e10, 2400.0),
              pb.UniformPiece.rectangular(7.3, 3.1e10, 2450.0, 3.3, 0.77)):
        ref = quad(lambda x: float(p.mass(x)), 0.0, p.length, points=list(p.knots()) or None,
                   epsabs=0, epsrel=1e-13)[0]
        assert p.total_mass() == pytest.approx(ref, rel=1e-12)


def test_a_physics_refusal_of_a_piece_is_a_located_problem(monkeypatch):
    def refuse(self):
        raise ValueError("haunch: refused by physics")
    monkeypatch.setattr(pb.HaunchPiece, "__post_init__", refuse)
    bridge = {"pieces": [PIECES[0], PIECES[2]], "supports": [{"x": 0.0}, {"x": 19.8}]}
    with pytest.raises(sc.ScenarioError) as e:
        sc.scenario_from_dict({"bridge": bridge, "solver": {"duration": 1.0},
                               "cracks": [{"x": 3.0, "depth": 0.1}]})
    assert e.value.problems == ["bridge.pieces[1]: haunch: refused by physics"]


def test_tabulated_first_station_within_tolerance_builds():
    # the scenario accepts s[0] within POSITION_TOL of 0; physics gets exactly 0
    s = scenario(bridge={"pieces": [{**PIECES[3], "s": [1e-7, 4.0, 10.0]}],
                         "supports": [{"x": 0.0}, {"x": 10.0}], "modal_method": "fe"},
                 cracks=[{"x": 3.0, "depth": 0.1}])
    assert s.bridge.pieces[0].physics().xi[0] == 0.0
    assert s.bridge.total_mass() == scenario(bridge={
        "pieces": [PIECES[3]], "supports": [{"x": 0.0}, {"x": 10.0}],
        "modal_method": "fe"}).bridge.total_mass()
