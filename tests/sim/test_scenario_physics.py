"""The scenario describes, physics owns: each default, table, formula and rule the scenario
uses is read from vbi_ros.physics (docs/DESIGN.md, "Who owns which rule"). These tests show
the scenario's value IS the physics value, and that a change on the physics side is seen by
the scenario without a second edit."""
from __future__ import annotations

import dataclasses
import inspect
import math
import random

import numpy as np
import pytest
from fresh_python import run_python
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
    assert run_python(code).split() == ["1234.5", "750000.0", "1234.5", "750000.0"]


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


# ------------------------------------------------------------------------------ crack positions

# two sections (a height and EI jump at x = 30 m) on three supports
STEPPED = {"pieces": [{"type": "rectangular", "length": 30.0, "E": 3e10, "rho": 2500.0,
                       "b": 5.0, "h": 1.0},
                      {"type": "rectangular", "length": 20.0, "E": 3e10, "rho": 2500.0,
                       "b": 5.0, "h": 1.2}],
           "supports": [{"x": 0.0}, {"x": 25.0}, {"x": 50.0}]}


def stepped_problems(**parts):
    return problems(bridge=STEPPED, **parts)


def physics_refusal(xs):
    """The physics Beam's refusal of cracks at ``xs`` on the STEPPED deck: (field, detail)."""
    br = sc.Bridge(**STEPPED)
    with pytest.raises(pcrack.CrackError) as e:
        pb.Beam([p.physics() for p in br.pieces], [s.physics() for s in br.supports],
                [pcrack.Crack(x, depth=0.1) for x in xs])
    return e.value.field, e.value.detail


@pytest.mark.parametrize("xs", [[0.0], [50.0], [60.0], [-3.0], [25.0], [30.0], [10.0, 10.0]],
                         ids=["left-end", "right-end", "beyond", "negative", "support",
                              "section-change", "duplicate"])
def test_crack_position_rules_are_the_physics_rules(xs):
    field, detail = physics_refusal(xs)
    i = len(xs) - 1
    # the scenario's answer is the physics answer, located at the crack's field
    assert stepped_problems(cracks=[{"x": x, "depth": 0.1} for x in xs]) == [
        f"cracks[{i}].{field}: {detail}"]
    # ... and a damage schedule at the same place gets the same rule and the same line
    if len(xs) == 1:
        assert stepped_problems(damage={"cracks": [{"x": xs[0], "times": [0.5],
                                                    "depths": [0.1]}]}) == [
            f"damage.cracks[0].{field}: {detail}"]


def test_section_change_is_physics_rule_ei_or_height():
    # physics says where the section jumps: a height jump and an EI jump alike
    br = sc.Bridge(**STEPPED)
    assert pb.section_changes([p.physics() for p in br.pieces]) == [
        (30.0, "height 1 / 1.2 m, EI 1.25e+10 / 2.16e+10 N m^2")]
    same_h = [pb.UniformPiece(5.0, 1e8, 100.0, section_height=1.0),
              pb.UniformPiece(5.0, 2e8, 100.0, section_height=1.0)]
    assert pb.section_changes(same_h) == [(5.0, "EI 1e+08 / 2e+08 N m^2")]
    # an EI jump at equal heights (another modulus) is refused by the scenario too, now
    d = {"bridge": {"pieces": [STEPPED["pieces"][0], {**STEPPED["pieces"][0], "E": 4e10}],
                    "supports": [{"x": 0.0}, {"x": 60.0}]},
         "solver": {"duration": 1.0}, "cracks": [{"x": 30.0, "depth": 0.1}]}
    with pytest.raises(sc.ScenarioError) as e:
        sc.scenario_from_dict(d)
    assert e.value.problems == ["cracks[0].x: 30 m is on a section change (EI 1.25e+10 / "
                                "1.66667e+10 N m^2): the crack's depth ratio and spring are "
                                "ambiguous; move it off"]


def test_the_scenario_asks_the_position_rule_with_its_tolerance(monkeypatch):
    # 5e-7 m off the pier: the same place to the scenario (POSITION_TOL = 1e-6 m), not to
    # the physics default (1e-9 L = 5e-8 m): the rule is one, the tolerance the caller's
    x = 25.0 + 5e-7
    assert stepped_problems(cracks=[{"x": x, "depth": 0.1}]) == [
        f"cracks[0].x: {x:g} m is on the support at x = 25 m; move the crack off the support"]
    pcrack.check_position(x, 50.0, [0.0, 25.0, 50.0])              # physics' own tolerance
    with pytest.raises(pcrack.CrackError):
        pcrack.check_position(x, 50.0, [0.0, 25.0, 50.0], tol=sc.POSITION_TOL)
    # a tolerance never narrower than physics' own
    assert pcrack.position_tol(50.0, 1e-12) == pcrack.POSITION_RTOL * 50.0
    # a physics-side change of the rule is what the scenario applies, for cracks and for
    # damage schedules alike
    monkeypatch.setattr(pcrack, "POSITION_RTOL", 1e-3)              # 5 cm on 50 m
    assert stepped_problems(cracks=[{"x": 10.0, "depth": 0.1}, {"x": 10.04, "depth": 0.1}]) \
        == ["cracks[1].x: 10.04 m duplicates the crack at x = 10 m"]
    assert stepped_problems(damage={"cracks": [{"x": 25.03, "times": [0.5],
                                                "depths": [0.1]}]}) == [
        "damage.cracks[0].x: 25.03 m is on the support at x = 25 m; move the crack off the "
        "support"]


# ------------------------------------------------------------------------------ supports


@pytest.mark.parametrize("support", [
    {"x": 0.0, "type": "spring"},
    {"x": 0.0, "type": "pinned", "k": 1e6},
    {"x": 0.0, "type": "fixed", "k_rot": 1e6},
], ids=["spring-without-k", "pinned-with-k", "fixed-with-k_rot"])
def test_support_rules_are_the_physics_rules(support):
    with pytest.raises(ValueError) as e:
        pb.Support(support["x"], support["type"], k=support.get("k"),
                   k_rot=support.get("k_rot"))
    with pytest.raises(sc.ScenarioError) as s:
        scenario(bridge={**BRIDGE, "supports": [support, {"x": 50.0}]})
    assert s.value.problems == [f"bridge.supports[0]: {e.value}"]


@pytest.mark.parametrize("xs", [[0.0, 50.0, 50.5], [0.0, 20.0, 20.0, 50.0],
                                [0.0, 20.0, 20.0 + 5e-7, 50.0]],
                         ids=["beyond", "duplicate", "duplicate-to-POSITION_TOL"])
def test_support_positions_are_the_physics_rule(xs):
    br = sc.Bridge(pieces=BRIDGE["pieces"], supports=[{"x": x} for x in xs])
    i = len(xs) - 1 if xs[-1] > 50.0 else 2
    with pytest.raises(pb.SupportError) as e:   # physics, with the scenario's tolerance
        pb.check_support_position(xs[i], br.length, xs[:i], tol=sc.POSITION_TOL)
    assert problems(bridge={**BRIDGE, "supports": [{"x": x} for x in xs]}) == [
        f"bridge.supports[{i}].x: {e.value.detail}"]
    if xs[i] > 50.0 or abs(xs[i] - xs[i - 1]) <= pcrack.position_tol(br.length):
        # ... and so does the Beam (with its own tolerance), in the same words
        with pytest.raises(pb.SupportError, match=e.value.detail.replace("(", r"\(")
                           .replace(")", r"\)")):
            pb.Beam([p.physics() for p in br.pieces], xs)


def test_support_kinds_are_the_physics_kinds(monkeypatch):
    import typing
    assert sc.Support.model_fields["type"].annotation is pb.SupportKind
    assert typing.get_args(pb.SupportKind) == pb.SUPPORT_KINDS
    schema = sc.json_schema()["$defs"]["Support"]["properties"]["type"]
    assert tuple(schema["enum"]) == pb.SUPPORT_KINDS

    class Stiffer(pb.Support):                      # a physics-side rule change ...
        def __post_init__(self):
            super().__post_init__()
            if self.k is not None and self.k < 1e3:
                raise pb.InputError(f"spring support at x={self.x:g} m: k is implausibly soft")
    monkeypatch.setattr(pb, "Support", Stiffer)
    with pytest.raises(sc.ScenarioError) as e:     # ... is what the scenario applies
        scenario(bridge={**BRIDGE, "supports": [{"x": 0.0, "type": "spring", "k": 10.0},
                                                {"x": 50.0}]})
    assert e.value.problems == ["bridge.supports[0]: spring support at x=0 m: k is "
                                "implausibly soft"]


# ------------------------------------------------------------------------------ tabulated tables

TABLE = {"type": "tabulated", "length": 10.0, "E": 1e10, "rho": 2000.0}


@pytest.mark.parametrize("s, h, b", [
    ([0.0, 5.0, 9.0], [1.0, 1.0, 1.0], 1.0),          # does not reach the length
    ([0.5, 5.0, 10.0], [1.0, 1.0, 1.0], 1.0),         # does not start at 0
    ([0.0, 5.0, 5.0, 10.0], [1.0] * 4, 1.0),          # not increasing
    ([0.0, 10.0], [1.0, 1.0, 1.0], 1.0),              # a height too many
    ([0.0, 5.0, 10.0], [1.0, 1.0, 1.0], [1.0, 2.0]),  # widths neither one nor per station
], ids=["short", "late-start", "not-increasing", "heights", "widths"])
def test_tabulated_table_rules_are_the_physics_rules(s, h, b):
    with pytest.raises(ValueError) as e:
        pb.tabulated_table(s, h, b, TABLE["length"], sc.POSITION_TOL, names=("s", "h", "b"))
    with pytest.raises(sc.ScenarioError) as got:
        scenario(bridge={"pieces": [{**TABLE, "s": s, "h": h, "b": b}],
                         "supports": [{"x": 0.0}, {"x": 10.0}], "modal_method": "fe"})
    assert got.value.problems == [f"bridge.pieces[0]: {e.value}"]
    # the physics piece applies the same rule (its own names, exact 0 start, no length)
    if s[-1] == TABLE["length"] and len(h) == len(s) and not isinstance(b, list):
        with pytest.raises(ValueError, match="^tabulated piece: xi must"):
            pb.TabulatedPiece(s, h, [b] * len(s), TABLE["E"], TABLE["rho"])


def test_a_physics_table_rule_edit_reaches_the_scenario(monkeypatch):
    real = pb.tabulated_table

    def at_most_three(stations, *a, names=("xi", "heights", "widths"), **k):
        if len(stations) > 3:
            raise pb.InputError(f"{names[0]} has more than 3 stations")
        return real(stations, *a, names=names, **k)
    monkeypatch.setattr(pb, "tabulated_table", at_most_three)
    with pytest.raises(sc.ScenarioError) as e:
        scenario(bridge={"pieces": [{**TABLE, "s": [0, 2, 5, 10], "h": [1, 1, 1, 1], "b": 1}],
                         "supports": [{"x": 0.0}, {"x": 10.0}], "modal_method": "fe"})
    assert e.value.problems == ["bridge.pieces[0]: s has more than 3 stations"]


# ------------------------------------------------------------------------------ mesh size


@pytest.mark.parametrize("method", ["exact", "fe"])
def test_budget_mesh_size_is_the_physics_count(method, monkeypatch):
    from vbi_ros.physics import exact, fe, mesh_size
    from vbi_ros.sim import budget
    from vbi_ros.sim.build import build_beam, modal_options
    s = sc.load_scenario("paper-ex3-3cracks", [f"bridge.modal_method={method}"])
    beam = build_beam(s)
    cap = mesh_size.initial_cap(beam, s.bridge.n_modes)
    if method == "exact":
        n = mesh_size.member_count(beam, cap)
        assert n == exact.ExactModel(beam, cap).mesh.n_elem          # the mesh it sizes
    else:
        opts = modal_options(s)
        # the count is the mesh's at any omega (fe_modes takes it from a coarse solve)
        for w in (1.0, 0.1 * cap, cap, 3.0 * cap):
            assert mesh_size.element_count(beam, w, **opts) == fe._mesh_for(
                beam, w, fe.MAX_KH, fe.MIN_PER_SEGMENT, **opts).n_elem
        n = mesh_size.element_count(beam, cap, **opts)
    assert budget._mesh_dofs(s) == 2.0 * (n + 1) + len(s.cracks)
    assert budget._mesh_dofs(s, beam) == budget._mesh_dofs(s)
    # a physics-side change of the mesh rule is what the budget estimates
    before = budget.estimate(s).modal_bytes
    name = "member_count" if method == "exact" else "element_count"
    monkeypatch.setattr(mesh_size, name, lambda *a, **k: 10 * n)
    assert budget._mesh_dofs(s) == 2.0 * (10 * n + 1) + len(s.cracks)
    assert budget.estimate(s).modal_bytes > before


def test_fe_modes_mesh_is_counted_by_the_same_rule():
    # the count at the coarse pass's omega (what fe_modes sizes its mesh with) is the
    # number of elements of the mesh fe_modes built
    from vbi_ros.physics import fe, mesh_size
    from vbi_ros.sim.build import build_beam
    b = build_beam(sc.load_scenario("paper-ex3-3cracks"))
    modes = fe.fe_modes(b, 4, max_element_length=2.0, elements_per_piece=3)
    coarse = fe._solve(b, fe._mesh_for(b, 1.0, 1.0, max(8, 4 + 2)), 4)[0]
    assert modes.info["n_elements"] == mesh_size.element_count(
        b, float(coarse[-1]), max_element_length=2.0, elements_per_piece=3)


def test_the_budget_imports_no_modal_solver():
    # sizing a mesh costs no scipy (a warm run reads its modes from the disk cache)
    code = ("import sys\n"
            "from vbi_ros.sim import budget, scenario as sc\n"
            "budget.estimate(sc.load_scenario('paper-ex3-3cracks'))\n"
            "print(sorted(m for m in ('vbi_ros.physics.exact', 'vbi_ros.physics.fe',\n"
            "                         'scipy.sparse', 'scipy.optimize') if m in sys.modules))\n")
    assert run_python(code).strip() == "[]"


# ------------------------------------------------------------------------------ damage depths


def test_damage_depth_rules_are_the_crack_rules(monkeypatch):
    from vbi_ros.physics import damage as pd
    # a schedule deeper than the section: the same rule and line as a permanent crack
    (perm,) = problems(cracks=[{"x": 20.0, "depth": 1.0}])
    (dmg,) = problems(damage={"cracks": [{"x": 20.0, "times": [0.5], "depths": [1.0]}]})
    assert perm.split(": ", 1)[1] == dmg.split(": ", 1)[1] == (
        "1 m must be < the section height 1 m at x = 20 m")
    assert dmg.startswith("damage.cracks[0].depths: ")
    with pytest.raises(pcrack.CrackError) as e:
        pd.validate_growth(pd.CrackGrowth.step(20.0, 0.5, 1.0), 1.0, 1.0)
    assert (e.value.field, e.value.detail) == ("depth", perm.split(": ", 1)[1])
    # a physics-side change of the crack bounds reaches the schedules (physics and scenario)
    monkeypatch.setattr(pcrack, "DEPTH_MIN_RATIO", 0.5)
    with pytest.raises(pcrack.CrackError, match="0.3 m is too shallow to model: below 0.5"):
        pd.validate_growth(pd.CrackGrowth.linear(20.0, 0.0, 0.5, 0.6, 0.3), 1.0, 1.0)
    (dmg,) = problems(damage={"cracks": [{"x": 20.0, "times": [0.2, 0.5],
                                          "depths": [0.3, 0.6]}]})
    assert dmg.startswith("damage.cracks[0].depths: 0.3 m is too shallow to model: below 0.5")


def test_slenderness_check_reads_the_physics_heights(monkeypatch):
    # the heights of the slenderness rules come from the physics section law, not the fields
    assert problems(bridge={**BRIDGE, "pieces": [PIECES[2]],
                            "supports": [{"x": 0.0}, {"x": 12.5}]}) == [
        "bridge.pieces[0]: section height 4.5 m is more than 0.25 of the bridge length "
        "12.5 m: not a slender (Euler-Bernoulli) beam"]
    monkeypatch.setattr(pb.UniformPiece, "height", lambda self, xi: np.full(np.shape(xi), 20.0))
    assert problems() == ["bridge.pieces[0]: section height 20 m is more than 0.25 of the "
                          "bridge length 50 m: not a slender (Euler-Bernoulli) beam"]


def test_direct_piece_rule_is_the_physics_rule():
    with pytest.raises(ValueError) as e:
        pb.UniformPiece(7.3, 3.1e10, 2450.0, section_height=0.77, c_bot=0.8)
    (line,) = problems(bridge={**BRIDGE, "pieces": [{**PIECES[1], "c_bottom": 0.8}],
                               "supports": [{"x": 0.0}, {"x": 7.3}]})
    assert line == f"bridge.pieces[0]: {e.value}"
    assert str(e.value).startswith("c_bottom 0.8 m must be <= the section height 0.77 m")
