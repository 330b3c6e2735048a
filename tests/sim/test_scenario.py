"""Scenario files: models, presets, semantic checks, error lines, overrides, hash, schema."""
import copy
import json
import math

import numpy as np
import pytest
import yaml
from pydantic import BaseModel, ValidationError
from scipy.integrate import quad
from scipy.optimize import brentq

from vbi_ros.errors import ConfigError
from vbi_ros.sim import kinds
from vbi_ros.sim import scenario as sc
from vbi_ros.sim.scenario import (
    Scenario,
    ScenarioError,
    apply_overrides,
    dt_warning,
    format_errors,
    json_schema,
    json_schema_text,
    list_presets,
    load_scenario,
    newmark_period_error,
    parse_override,
    preset_text,
    scenario_from_dict,
    scenario_hash,
)

PRESETS = ["default", "paper-ex3-1crack-shallow", "monitoring-day", "monitoring-hour"] + [
    f"paper-ex{i}-{v}" for i in (1, 2, 3) for v in ("intact", "1crack", "3cracks")]


def minimal(**extra):
    """A small valid scenario: 50 m simply supported steel beam, one moving mass."""
    d = {"bridge": {"pieces": [{"type": "rectangular", "length": 50, "E": 2.1e11, "rho": 7860,
                                "b": 0.5, "h": 1.0}],
                    "supports": [{"x": 0}, {"x": 50}]},
         "vehicles": [{"id": "m", "type": "moving_mass", "mass": 39300, "speed": 10}]}
    d.update(extra)
    return d


def problems(data, overrides=()):
    with pytest.raises(ScenarioError) as ei:
        scenario_from_dict(data, overrides)
    return ei.value.problems


# ------------------------------------------------------------------ presets


def test_all_presets_shipped_and_valid_without_warnings():
    assert sorted(list_presets()) == sorted(PRESETS)
    for name in PRESETS:
        s = load_scenario(name)
        assert s.name == name
        assert s.warnings() == [], name


def test_default_is_used_when_nothing_given():
    assert scenario_hash(load_scenario()) == scenario_hash(load_scenario("default"))


def test_ex1_mass_is_20_percent_of_beam_mass():
    for v in ("intact", "1crack", "3cracks"):
        s = load_scenario(f"paper-ex1-{v}")
        beam_mass = 7860 * 0.5 * 1.0 * 50  # rho b h L, kg
        # exact arithmetic on representable numbers: only rounding error allowed
        assert s.bridge.total_mass() == pytest.approx(beam_mass, rel=1e-14)
        assert s.vehicles[0].mass == pytest.approx(0.2 * beam_mass, rel=1e-14)
        assert s.bridge.EI(10.0) == pytest.approx(2.1e11 * 0.5 / 12, rel=1e-14)
    xs = [c.x for c in load_scenario("paper-ex1-3cracks").cracks]
    assert xs == [12.5, 25.0, 37.5]
    assert [c.x for c in load_scenario("paper-ex1-1crack").cracks] == [25.0]


def test_ex2_stepped_beam():
    s = load_scenario("paper-ex2-3cracks")
    br = s.bridge
    assert [sp.x for sp in br.supports] == [0, 20, 40, 60]
    assert br.EI(10) == 1.96e9 and br.EI(30) == 2 * 1.96e9 and br.EI(50) == 1.96e9
    assert br.mass(5) == br.mass(35) == 1000.0
    assert [c.x for c in s.cracks] == [15.0, 30.0, 45.0]
    assert s.vehicles[0].type == "sdof"


def test_ex3_haunch_heights_and_parabola():
    s = load_scenario("paper-ex3-intact")
    br = s.bridge
    assert br.length == 120.0
    for x in (0.0, 60.0, 120.0):  # abutments and mid-span
        assert br.height(x) == pytest.approx(2.0, rel=1e-14)
    for x in (35.0, 85.0):  # piers
        assert br.height(x, "left") == pytest.approx(4.5, rel=1e-14)
        assert br.height(x, "right") == pytest.approx(4.5, rel=1e-14)
    # a haunch is a quadratic parabola: a degree-2 fit through 3 points predicts a 4th exactly
    p = br.pieces[1]                      # pier (4.5 m) -> mid-span (2.0 m), 25 m
    s3 = np.array([0.0, 5.0, 25.0])
    coef = np.polyfit(s3, [p.height_at(v) for v in s3], 2)
    assert np.polyval(coef, 11.0) == pytest.approx(p.height_at(11.0), rel=1e-12)
    # mid-piece height from the closed form h0 ((1 + sqrt(r)) / 2)^2, r = h_end / h_start
    q = br.pieces[2]                      # mid-span (2.0 m) -> pier (4.5 m), 25 m
    assert q.height_at(12.5) == pytest.approx(2.0 * ((1 + 1.5) / 2) ** 2, rel=1e-14)
    # EI ~ (1 + beta s)^6 and m ~ (1 + beta s)^2, beta = (sqrt(4.5/2) - 1) / 25 = 1/50
    for v in (0.0, 3.3, 9.0, 25.0):
        u = 1 + v / 50.0
        assert q.EI_at(v) == pytest.approx(3e10 * 7.5 * 2.0**3 / 12 * u**6, rel=1e-13)
        assert q.mass_at(v) == pytest.approx(2400 * 7.5 * 2.0 * u**2, rel=1e-13)


def test_piece_masses_against_quadrature():
    # closed form (haunch) and Simpson (tabulated) vs adaptive quadrature of mass_at
    haunch = sc.HaunchPiece(type="haunch", length=20, E=3e10, rho=2400, b=7.5, h_start=4.5,
                            h_end=2.0)
    tab = sc.TabulatedPiece(type="tabulated", length=10, E=3e10, rho=2400, s=[0, 4, 10],
                            h=[2.0, 3.0, 2.5], b=[7.0, 7.5, 8.0])
    for p in (haunch, tab):
        ref = quad(p.mass_at, 0, p.length, points=[4.0] if p is tab else None,
                   epsabs=0, epsrel=1e-13)[0]
        assert p.total_mass() == pytest.approx(ref, rel=1e-12)  # quad is good to ~1e-13


def test_default_layout():
    s = load_scenario("default")
    bridge = [x for x in s.sensors if kinds.is_bridge(x.type)]
    vehicle = [x for x in s.sensors if not kinds.is_bridge(x.type)]
    assert len(bridge) == 12 and {x.rate for x in bridge} == {200.0}
    assert {x.type for x in bridge} == {"accelerometer", "strain_gauge", "displacement"}
    assert {x.rate for x in vehicle} == {100.0}
    assert {x.type for x in vehicle} == {"body_accelerometer", "axle_accelerometer",
                                         "contact_force", "odometry"}
    assert s.solver.dt == 1e-3 and s.road.type == "rough" and s.road.class_ == "B"
    assert s.vehicles[0].type == "truck7dof" and len(s.cracks) == 3
    # last exit = (approach + L + l_front + l_rear) / v, plus 1 s, ~ 10 s
    expected = (15 + 120 + 3.73 + 1.12) / 15 + 1.0
    assert s.duration_s == pytest.approx(expected, rel=1e-12)
    assert 9.5 < s.duration_s < 10.5
    assert all(s.decimation(x) == (5 if x.rate == 200 else 10) for x in s.sensors)


def test_truck_defaults_are_table_3():
    t = sc.Truck7DOF(type="truck7dof", id="t", speed=10)
    table3 = dict(body_mass=24808, pitch_inertia=172160, roll_inertia=31496, front_axle_mass=724,
                  rear_axle_mass=800, k_susp_front=242604, c_susp_front=2190,
                  k_susp_rear=1903172, c_susp_rear=7982, k_tyre_front=1972900,
                  k_tyre_rear=4735000, l_front=3.73, l_rear=1.12, track_front=2.40)
    for k, v in table3.items():
        assert getattr(t, k) == v, k
    assert t.track_rear == 2.40
    # 60 % of the mass at +-s/2 (m s^2/4) and 40 % a uniform bar (m s^2/12)
    assert t.front_axle_roll_inertia == pytest.approx(0.6 * 724 * 1.2**2 * 2 / 2
                                                      + 0.4 * 724 * 2.4**2 / 12, rel=1e-14)
    # the shipped presets write these same numbers out explicitly
    truck = load_scenario("default").vehicles[0]
    for k in table3:
        assert getattr(truck, k) == getattr(t, k), k
    assert truck.front_axle_roll_inertia == pytest.approx(t.front_axle_roll_inertia, rel=1e-12)
    assert truck.rear_axle_roll_inertia == pytest.approx(t.rear_axle_roll_inertia, rel=1e-12)


# ------------------------------------------------------------------ vehicles timing


@pytest.mark.parametrize("direction", [1, -1])
def test_vehicle_timeline(direction):
    v = sc.Truck7DOF(type="truck7dof", id="t", speed=12.5, entry_time=1.0, approach_length=10,
                     direction=direction)
    L = 80.0
    assert v.deck_entry_time() == pytest.approx(1.0 + 10 / 12.5, rel=1e-15)
    assert v.exit_time(L) == pytest.approx(1.0 + (10 + 80 + 3.73 + 1.12) / 12.5, rel=1e-15)
    # at entry_time the front axle (l_front ahead of the body centre) is 10 m before the deck end
    front_axle_x = v.start_x(L) + direction * v.l_front
    assert front_axle_x == pytest.approx(-10 if direction == 1 else L + 10, abs=1e-12)


# ------------------------------------------------------------------ error lines


def test_error_line_format_exact():
    assert problems(minimal(), ["vehicles.0.speed=-3"]) == ["vehicles[0].speed: must be > 0, got -3"]


def test_several_problems_one_line_each():
    d = minimal()
    d["vehicles"][0]["speed"] = -3
    d["vehicles"][0]["sped"] = 3
    d["bridge"]["pieces"][0]["h"] = "tall"
    d["solver"] = {"dt": 0}
    lines = problems(d)
    assert len(lines) == 4
    assert "vehicles[0].speed: must be > 0, got -3" in lines
    assert "bridge.pieces[0].h: must be a number, got 'tall'" in lines
    assert "solver.dt: must be > 0, got 0" in lines
    [typo] = [ln for ln in lines if ln.startswith("vehicles[0].sped:")]
    assert "unknown key" in typo and "did you mean 'speed'" in typo


@pytest.mark.parametrize("override, expected", [
    ("vehicles.0.type=car", "vehicles[0].type: must be one of 'moving_force', 'moving_mass', "
                            "'sdof', 'truck7dof'; got 'car'"),
    ("vehicles.0.direction=2", "vehicles[0].direction: must be one of 1, -1; got 2"),
    ("vehicles.0.id=1bad", "vehicles[0].id: must start with a letter"),
    ("vehicles.0.speed=true", "vehicles[0].speed: must be a number, got true"),
    ("vehicles.0.speed=.inf", "vehicles[0].speed: must be a finite number, got inf"),
    ("seed=1.5", "seed: must be an integer, got 1.5"),
    ("solver.duration=abc", "solver.duration: 'abc' is not a time: give seconds (86400), a number with a unit s, min, h or d (24h, 90min), or 'unbounded'"),
    ("solver.gamma=0.4", "solver.gamma: must be >= 0.5, got 0.4"),
    ("solver.beta=0.6", "solver.beta: must be <= 0.5, got 0.6"),
    ("bridge.damping=[0.02, 1.5]", "bridge.damping[1]: must be < 1, got 1.5"),
    ("bridge.pieces.0.type=haunch", "bridge.pieces[0].h_start: required, missing"),
    ("bridge.supports=[{x: 0}]", "bridge.supports: needs at least 2 item(s), got 1"),
    ("bridge.supports.0.type=spring", "bridge.supports[0]: spring support at x=0 m needs k"),
    ("road={type: rough, class: Z}", "road: class 'Z' is not a class of convention iso8608"),
    ("road={type: rough}", "road: give exactly one of class or phi_n0"),
    ("road={class: B}", "road.type: required, missing"),
    ("road={type: rough, class: A, class_value: lower}", "road: ISO 8608 class A has no lower"),
    ("road={type: rough, class: H, class_value: upper}", "road: ISO 8608 class H has no upper"),
    ("road={type: rough, class: good, convention: paper, n1: 2, n2: 1}", "road: n2 (1 cycle/m) must be > n1"),
    ("cracks=[{x: 10}]", "cracks[0]: give exactly one of depth (m) or flexibility (m)"),
    ("output.epoch=0", "output.epoch: must be >= 1, got 0"),
    ("sensors=[{type: accelerometer, id: a, x: 1, rate: 100, noise: {}}]",
     "sensors[0].noise: give exactly one of rms or density"),
    ("sensors=[{type: accelerometer, id: a, x: 1, rate: 100, adc: {min: 1, max: -1, bits: 8}}]",
     "sensors[0].adc: max (-1) must be > min (1)"),
])
def test_field_errors(override, expected):
    lines = problems(minimal(), [override])
    assert any(ln.startswith(expected) for ln in lines), lines


@pytest.mark.parametrize("extra, expected", [
    ({"cracks": [{"x": 0, "depth": 0.1}]}, "cracks[0].x: 0 m is not inside the bridge (0 < x < 50 m)"),
    ({"cracks": [{"x": 60, "depth": 0.1}]}, "cracks[0].x: 60 m is not inside the bridge"),
    ({"cracks": [{"x": 20, "depth": 1.0}]}, "cracks[0].depth: 1 m must be < the section height 1 m"),
    ({"cracks": [{"x": 20, "depth": 0.1}, {"x": 20, "flexibility": 0.01}]},
     "cracks[1].x: 20 m duplicates the crack at x = 20 m"),
    ({"sensors": [{"type": "displacement", "id": "d", "x": 50.5, "rate": 100}]},
     "sensors[0].x: 50.5 m is outside the bridge (0 <= x <= 50 m)"),
    ({"sensors": [{"type": "displacement", "id": "d", "x": 5, "rate": 300}]},
     "sensors[0].rate: 300 Hz must divide the solver rate 1/dt = 1000 Hz"),
    ({"sensors": [{"type": "displacement", "id": "d", "x": 5, "rate": 2000}]},
     "sensors[0].rate: 2000 Hz must divide the solver rate"),
    ({"sensors": [{"type": "displacement", "id": "d", "x": 5, "rate": 100},
                  {"type": "strain_gauge", "id": "d", "x": 6, "rate": 100}]},
     "sensors[1].id: duplicate sensor id 'd'"),
    ({"sensors": [{"type": "odometry", "id": "o", "vehicle": "nope", "rate": 100}]},
     "sensors[0].vehicle: no vehicle with id 'nope' (vehicles: m)"),
    ({"sensors": [{"type": "body_accelerometer", "id": "b", "vehicle": "m", "rate": 100}]},
     "sensors[0].vehicle: vehicle 'm' (moving_mass) has no body"),
    ({"sensors": [{"type": "axle_accelerometer", "id": "b", "vehicle": "m", "rate": 100, "axle": 0}]},
     "sensors[0].axle: vehicle 'm' (moving_mass) has 0 axle(s)"),
    ({"output": {"clock_rate": 300}}, "output.clock_rate: 300 Hz must divide the solver rate"),
    ({"vehicles": [{"id": "a", "type": "moving_force", "speed": 1},
                   {"id": "a", "type": "moving_force", "speed": 2}]},
     "vehicles[1].id: duplicate vehicle id 'a'"),
    ({"vehicles": []}, "solver.duration: after_last_vehicle needs at least one vehicle"),
])
def test_semantic_errors(extra, expected):
    lines = problems(minimal(**extra))
    assert any(ln.startswith(expected) for ln in lines), lines


def test_support_checks():
    d = minimal()
    d["bridge"]["supports"] = [{"x": 0}, {"x": 25}, {"x": 25}]
    lines = problems(d)
    assert "bridge.supports[2].x: 25 m duplicates the support at x = 25 m" in lines
    assert "bridge.supports: no support at the end x = 50 m (both ends need one)" in lines
    d["bridge"]["supports"] = [{"x": 0}, {"x": 50}, {"x": 50.5}]
    assert problems(d) == ["bridge.supports[2].x: 50.5 m is outside the bridge (0 <= x <= 50 m)"]
    d["bridge"]["supports"] = [{"x": 0}, {"x": 25, "type": "spring", "k": 1e7, "k_rot": 1e8},
                               {"x": 50, "type": "fixed"}]
    d["cracks"] = [{"x": 25, "depth": 0.2}]
    assert problems(d) == ["cracks[0].x: 25 m is on the support at x = 25 m; move the crack off the "
                           "support"]


def test_crack_on_section_change_is_ambiguous_only_if_heights_differ():
    d = minimal()
    p = {"type": "rectangular", "length": 25, "E": 2.1e11, "rho": 7860, "b": 0.5}
    d["bridge"]["pieces"] = [dict(p, h=1.0), dict(p, h=1.2)]
    d["cracks"] = [{"x": 25, "depth": 0.3}]
    [line] = problems(d)
    assert line.startswith("cracks[0].x: 25 m is on a section change (height 1 / 1.2 m, EI ")
    d["bridge"]["pieces"] = [dict(p, h=1.0), dict(p, h=1.0)]
    assert scenario_from_dict(d).cracks[0].x == 25  # continuous height: fine


def test_damping_list_must_match_n_modes_and_tabulated_needs_fe():
    d = minimal()
    d["bridge"].update(damping=[0.01, 0.02], n_modes=3)
    assert problems(d) == ["bridge.damping: has 2 values, need n_modes = 3 (or one scalar)"]
    d["bridge"].update(damping=[0.01, 0.02, 0.03])
    assert scenario_from_dict(d).bridge.damping_ratios() == [0.01, 0.02, 0.03]
    d["bridge"]["pieces"] = [{"type": "tabulated", "length": 50, "E": 2.1e11, "rho": 7860,
                              "s": [0, 25, 50], "h": [1.0, 1.2, 1.0], "b": 0.5}]
    assert problems(d) == ["bridge.modal_method: exact cannot handle the tabulated pieces[0]; use fe"]
    d["bridge"]["modal_method"] = "fe"
    br = scenario_from_dict(d).bridge
    assert br.height(12.5) == pytest.approx(1.1, rel=1e-14)  # linear interpolation


def test_tabulated_table_checks():
    base = {"type": "tabulated", "length": 10, "E": 1e10, "rho": 2000, "b": 1.0}
    for tab, msg in [({"s": [0, 5, 9], "h": [1, 1, 1]}, "s must run from 0 to length 10 m"),
                     ({"s": [0, 5, 5, 10], "h": [1, 1, 1, 1]}, "s must be strictly increasing"),
                     ({"s": [0, 10], "h": [1, 1, 1]}, "h has 3 values, s has 2")]:
        with pytest.raises(ValidationError) as ei:
            sc.TabulatedPiece(**base, **tab)
        assert msg in format_errors(ei.value)[0]


def test_unknown_keys_rejected_everywhere():
    # every model forbids extra keys (typos must not be ignored)
    seen, stack = set(), [Scenario]
    while stack:
        m = stack.pop()
        if m in seen:
            continue
        seen.add(m)
        assert m.model_config.get("extra") == "forbid", m.__name__
        for f in m.model_fields.values():
            stack.extend(t for t in _models_in(f.annotation))
    assert len(seen) >= 25
    assert problems(minimal(), ["bridge.fe.elements_per_peice=3"])[0].startswith(
        "bridge.fe.elements_per_peice: unknown key (did you mean 'elements_per_piece'?)")
    assert problems(minimal(), ["output.rate=3"])[0].startswith("output.rate: unknown key")


def _models_in(t):
    import typing
    if isinstance(t, type) and issubclass(t, BaseModel):
        yield t
    for a in typing.get_args(t):
        yield from _models_in(a)


def test_format_errors_handles_plain_validation_error():
    with pytest.raises(ValidationError) as ei:
        Scenario.model_validate({"bridge": {"pieces": [], "supports": []}, "vehicles": [{}]})
    lines = format_errors(ei.value)
    assert "bridge.pieces: needs at least 1 item(s), got 0" in lines
    assert "vehicles[0].type: required, missing" in lines


# ------------------------------------------------------------------ warnings


def test_warnings():
    d = minimal(cracks=[{"x": 20, "depth": 0.61}, {"x": 30, "depth": 0.6}])
    d["solver"] = {"dt": 1e-3, "duration": 3.0, "beta": 0.0}
    d["sensors"] = [{"type": "accelerometer", "id": "a", "x": 0, "rate": 100, "anti_alias": False},
                    {"type": "accelerometer", "id": "b", "x": 20, "rate": 1000, "anti_alias": False}]
    w = scenario_from_dict(d).warnings()
    assert w[0].startswith("cracks[0].depth: 0.61 m is 61 % of the section height 1 m (> 60 %")
    assert not any(x.startswith("cracks[1]") for x in w)  # 60 % exactly is within the fit
    assert any(x.startswith("solver.beta: Newmark beta=0, gamma=0.5 is only conditionally "
                            "stable (needs omega_max*dt < 2)") for x in w)
    assert "sensors[0].anti_alias: off while decimating 10:1 (content above rate/2 aliases)" in w
    assert "sensors[0].x: 0 m is on a rigid support (reads zero)" in w
    assert not any(x.startswith("sensors[1]") for x in w)  # no decimation, not on a support
    assert any(x.startswith("vehicles[0]: still on the deck when the run ends (3 s; it leaves at 5 s)")
               for x in w)


# ------------------------------------------------------------------ Newmark / dt_warning


def test_period_error_trapezoidal_matches_closed_form():
    # average acceleration: tan(W_num / 2) = W / 2 (Hughes, The Finite Element Method, 9.3)
    for W in (1e-3, 0.1, 0.3478, 1.0, 3.0):
        exact = W / (2 * math.atan(W / 2)) - 1
        assert newmark_period_error(W) == pytest.approx(exact, rel=1e-10, abs=1e-15)
    # leading term W^2/12 for small W
    assert newmark_period_error(1e-2) == pytest.approx(1e-4 / 12, rel=1e-4)


def test_period_error_central_difference_and_stability_limit():
    # beta = 0: cos(W_num) = 1 - W^2/2, stable only for W < 2
    for W in (0.1, 1.0, 1.9):
        exact = W / math.acos(1 - W**2 / 2) - 1
        assert newmark_period_error(W, beta=0.0) == pytest.approx(exact, rel=1e-10)
    assert math.isinf(newmark_period_error(2.01, beta=0.0))
    assert sc._newmark_critical(0.0, 0.5) == pytest.approx(2.0, rel=1e-15)
    # linear acceleration (beta = 1/6): limit sqrt(12)
    assert sc._newmark_critical(1 / 6, 0.5) == pytest.approx(math.sqrt(12), rel=1e-14)
    assert math.isfinite(newmark_period_error(0.999 * math.sqrt(12), 1 / 6))
    assert math.isinf(newmark_period_error(1.001 * math.sqrt(12), 1 / 6))


@pytest.mark.parametrize("beta", [0.25, 1 / 6])
def test_period_error_against_direct_newmark_integration(beta):
    # second method: step u'' + w^2 u = 0 with Newmark and time the zero crossings
    W, n = 0.6, 20000
    dt, w = 1.0, 0.6
    u, v, a = 1.0, 0.0, -w**2
    us = [u]
    for _ in range(n):
        u_new = (u + dt * v + dt**2 * (0.5 - beta) * a) / (1 + beta * dt**2 * w**2)
        a_new = -w**2 * u_new
        v = v + dt * (0.5 * a + 0.5 * a_new)
        u, a = u_new, a_new
        us.append(u)
    us = np.array(us)
    i = np.nonzero((us[:-1] > 0) & (us[1:] <= 0))[0]
    t = i + us[i] / (us[i] - us[i + 1])  # linear interpolation of the down-crossings
    period = (t[-1] - t[0]) / (len(t) - 1)
    measured = period / (2 * math.pi / w) - 1
    # crossings interpolated linearly: error O(dt^2 u'') per crossing, averaged over ~1900
    # periods it is far below 1e-5 of the period
    assert measured == pytest.approx(newmark_period_error(W, beta), abs=1e-5)


def test_dt_warning_threshold():
    # the 1 % bound of average acceleration solved independently from the closed form
    W1 = brentq(lambda W: W / (2 * math.atan(W / 2)) - 1.01, 0.01, 1.0, xtol=1e-14)
    assert W1 == pytest.approx(0.3478, abs=5e-5)  # the value quoted in the docstring
    omega = 300.0
    assert dt_warning(0.999 * W1 / omega, omega) is None
    msg = dt_warning(1.001 * W1 / omega, omega)
    assert msg.startswith("solver.dt: ") and "period error 1 % > 1 %" in msg
    suggested = float(msg.split("use dt <= ")[1].split(" s")[0])
    assert suggested == pytest.approx(W1 / omega, rel=2e-3)  # printed with 3 digits
    assert dt_warning(1e-3, 0.0) is None
    unstable = dt_warning(2.5 / omega, omega, beta=0.0)
    assert "unstable" in unstable
    with pytest.raises(ValueError, match="dt must be"):
        dt_warning(0.0, 10.0)
    with pytest.raises(ValueError, match="omega_max must be"):
        dt_warning(1e-3, float("nan"))


def test_preset_dt_is_fine_for_the_modes_they_keep():
    # ex1: simply supported closed form omega_n = (n pi / L)^2 sqrt(EI/m)
    s = load_scenario("paper-ex1-intact")
    EI, m, L = 2.1e11 * 0.5 / 12, 7860 * 0.5, 50.0
    wmax = (s.bridge.n_modes * math.pi / L) ** 2 * math.sqrt(EI / m)
    assert dt_warning(s.solver.dt, wmax) is None


# ------------------------------------------------------------------ road


def test_road_class_values_against_reference_tables():
    def road(**kw):
        return sc.RoughRoad(type="rough", **kw)
    # ISO 8608 class B: 32 / 64 / 128 e-6 m^3 at n0 = 0.1 cycle/m
    for level, val in (("lower", 32e-6), ("geometric_mean", 64e-6), ("upper", 128e-6)):
        phi, n0 = road(**{"class": "B", "class_value": level}).phi_and_n0()
        assert (phi, n0) == (pytest.approx(val, rel=1e-15), 0.1)
    assert road(**{"class": "H"}).phi_and_n0()[0] == pytest.approx(262144e-6, rel=1e-15)
    # paper convention: Table 1 literally at n0 = 1/(2 pi); "good" 8..32e-6, mean 16e-6
    phi, n0 = road(**{"class": "good", "convention": "paper"}).phi_and_n0()
    assert phi == pytest.approx(16e-6, rel=1e-15) and n0 == pytest.approx(1 / (2 * math.pi))
    # Table 1 = ISO B..F written as Gd(Omega0): Gd(Omega0) = Gd(0.1) (0.1 * 2 pi)^2 / (2 pi)
    for name, letter in sc.PAPER_NAME_TO_ISO.items():
        iso = road(**{"class": letter}).phi_and_n0()[0]
        lit = road(**{"class": name, "convention": "paper"}).phi_and_n0()[0]
        assert iso * (0.1 * 2 * math.pi) ** 2 / (2 * math.pi) == pytest.approx(lit, rel=6e-3)
        # (ISO steps are 4x with 16e-6 at A; the paper's 4e-6 at B: 64/15.915 vs 64/16)
        assert road(**{"class": name}).phi_and_n0() == road(**{"class": letter}).phi_and_n0()
    phi, n0 = road(phi_n0=5e-6, convention="paper").phi_and_n0()
    assert (phi, n0) == (5e-6, pytest.approx(1 / (2 * math.pi)))


# ------------------------------------------------------------------ noise


def test_noise_density_to_rms_matches_welch():
    # one-sided density d of white noise sampled at fs: rms = d sqrt(fs / 2)
    from scipy.signal import welch
    noise, fs = sc.Noise(density=2.5e-4), 200.0
    rms = noise.rms_at(fs)
    x = np.random.default_rng(1).normal(0, rms, 2**17)
    f, p = welch(x, fs=fs, nperseg=1024)
    # ~255 averaged segments x 511 bins: relative std of the mean PSD < 0.2 %; allow 2 %
    assert np.sqrt(np.mean(p[1:-1])) == pytest.approx(2.5e-4, rel=0.02)
    assert sc.Noise(rms=0.1).rms_at(fs) == 0.1
    assert sc.ADC(min=-2, max=2, bits=4).lsb == 0.25


# ------------------------------------------------------------------ seeds


def test_seeds_independent_and_stable():
    s = load_scenario("default")
    a = s.sensor_seed("acc_s1_mid").generate_state(2)
    assert np.array_equal(a, load_scenario("default").sensor_seed("acc_s1_mid").generate_state(2))
    assert not np.array_equal(a, s.sensor_seed("acc_s2_mid").generate_state(2))
    # the road seed changes neither the sensor streams nor the base
    s2 = load_scenario("default", ["road.seed=12345"])
    assert s2.road_seed() == 12345 and s.road_seed() == s.seed == 0
    assert np.array_equal(a, s2.sensor_seed("acc_s1_mid").generate_state(2))
    # the base seed changes the sensor streams and (unset road.seed) the road
    s3 = load_scenario("default", ["seed=7"])
    assert s3.road_seed() == 7
    assert not np.array_equal(a, s3.sensor_seed("acc_s1_mid").generate_state(2))


# ------------------------------------------------------------------ resolve / hash / YAML


def test_resolved_round_trip_and_hash():
    for name in PRESETS:
        s = load_scenario(name)
        back = scenario_from_dict(yaml.safe_load(s.to_yaml()))
        assert back.resolved_dict() == s.resolved_dict()
        assert scenario_hash(back) == scenario_hash(s)
        json.dumps(s.resolved_dict(), allow_nan=False)  # JSON-serialisable
        json.dumps(s.derived(), allow_nan=False)


def test_hash_ignores_form_but_not_content():
    d = minimal()
    h = scenario_hash(scenario_from_dict(d))
    # written defaults, ints vs floats and key order do not matter
    d2 = copy.deepcopy(d)
    d2["vehicles"][0].update(entry_time=0, direction=1)
    d2["bridge"]["pieces"][0]["length"] = 50.0
    d2 = dict(reversed(list(d2.items())))
    assert scenario_hash(scenario_from_dict(d2)) == h
    assert scenario_hash(scenario_from_dict(d, ["vehicles.0.speed=10.000001"])) != h
    assert len(h) == 64 and int(h, 16) >= 0


def test_resolved_dict_has_defaults():
    r = scenario_from_dict(minimal()).resolved_dict()
    assert r["solver"] == {"dt": 0.001, "duration": {"after_last_vehicle": 2.0}, "beta": 0.25,
                           "gamma": 0.5, "static_correction": True}
    assert r["output"] == {"epoch": 1.0, "clock_rate": 100.0, "marker_rate": 25.0}
    assert r["road"] == {"type": "smooth"} and r["crack_variant"] == "paper"
    assert list(r["vehicles"][0])[0] == "type"


def test_yaml_duplicate_keys_and_syntax_errors(tmp_path):
    f = tmp_path / "dup.yaml"
    f.write_text(preset_text("paper-ex1-intact") + "seed: 3\n")
    with pytest.raises(ConfigError, match=r"dup.yaml:\d+:\d+: YAML syntax error: duplicate key 'seed'"):
        load_scenario(f)
    f.write_text("bridge: [1, 2\n")
    with pytest.raises(ConfigError, match=r"YAML syntax error"):
        load_scenario(f)
    f.write_text("- 1\n- 2\n")
    with pytest.raises(ConfigError, match="a scenario must be a YAML mapping, got list"):
        load_scenario(f)


def test_load_sources(tmp_path):
    f = tmp_path / "mine.yaml"
    f.write_text(preset_text("paper-ex2-1crack"))
    assert scenario_hash(load_scenario(f)) == scenario_hash(load_scenario("paper-ex2-1crack"))
    assert scenario_hash(load_scenario(str(f))) == scenario_hash(load_scenario("paper-ex2-1crack"))
    with pytest.raises(ConfigError, match="unknown scenario 'nope': not a file and not a preset"):
        load_scenario("nope")
    with pytest.raises(ConfigError, match="scenario file not found"):
        load_scenario(tmp_path / "missing.yaml")
    with pytest.raises(ConfigError, match="unknown scenario preset"):
        preset_text("nope")
    f.write_text(preset_text("default").replace("speed: 15.0", "speed: -3"))
    with pytest.raises(ScenarioError) as ei:
        load_scenario(f)
    assert ei.value.problems == ["vehicles[0].speed: must be > 0, got -3"]
    assert str(ei.value) == f"invalid scenario {f}: vehicles[0].speed: must be > 0, got -3"


# ------------------------------------------------------------------ overrides


def test_parse_override_values():
    assert parse_override("vehicles.0.speed=20") == (["vehicles", 0, "speed"], 20)
    assert parse_override("solver.dt=1.0e-4") == (["solver", "dt"], 1e-4)
    assert parse_override("road.class=B") == (["road", "class"], "B")
    assert parse_override("bridge.damping=[0.01, 0.02]") == (["bridge", "damping"], [0.01, 0.02])
    assert parse_override("sensors.0.anti_alias=false") == (["sensors", 0, "anti_alias"], False)
    assert parse_override("name=a=b") == (["name"], "a=b")
    assert parse_override("road.seed=") == (["road", "seed"], None)
    for bad in ("noequals", "=3", "a..b=1"):
        with pytest.raises(ConfigError, match="--set"):
            parse_override(bad)


def test_overrides_apply_and_validate():
    d = minimal()
    s = scenario_from_dict(d, ["vehicles.0.speed=20", "road.type=rough", "road.class=C",
                               "solver.duration=3"])
    assert s.vehicles[0].speed == 20.0 and s.road.class_ == "C" and s.duration_s == 3.0
    assert d["vehicles"][0]["speed"] == 10  # the input is not modified
    assert apply_overrides({}, ["a.b.c=1"]) == {"a": {"b": {"c": 1}}}
    with pytest.raises(ConfigError, match=r"--set 'vehicles.3.speed=1': vehicles has 1 item\(s\), no index 3"):
        scenario_from_dict(d, ["vehicles.3.speed=1"])
    with pytest.raises(ConfigError, match="vehicles is a list; index it with a number"):
        scenario_from_dict(d, ["vehicles.speed=1"])
    with pytest.raises(ConfigError, match="vehicles.0.speed is 10, not a mapping or list"):
        scenario_from_dict(d, ["vehicles.0.speed.x=1"])
    assert problems(d, ["vehicles.0.sped=20"])[0].startswith("vehicles[0].sped: unknown key")


# ------------------------------------------------------------------ JSON Schema


def test_committed_json_schema_is_up_to_date():
    path = sc.default_schema_path()
    assert path.read_text(encoding="utf-8") == json_schema_text(), \
        "regenerate: python -c 'from vbi_ros.sim.scenario import write_json_schema; write_json_schema()'"


def test_json_schema_states_units_and_validates_presets():
    jsonschema = pytest.importorskip("jsonschema")
    schema = json_schema()
    jsonschema.Draft202012Validator.check_schema(schema)
    v = jsonschema.Draft202012Validator(schema)
    for name in PRESETS:
        assert list(v.iter_errors(yaml.safe_load(preset_text(name)))) == [], name
        assert list(v.iter_errors(load_scenario(name).resolved_dict())) == [], name
    bad = yaml.safe_load(preset_text("default"))
    bad["vehicles"][0]["sped"] = 1
    assert list(v.iter_errors(bad))
    bad = yaml.safe_load(preset_text("default"))
    bad["solver"]["dt"] = -1
    assert list(v.iter_errors(bad))
    text = json.dumps(schema)
    for unit in ("m/s", "N/m", "kg m^2", "Pa", "kg/m^3", "Hz", "cycle/m", "m^3/cycle", "N s/m"):
        assert unit in text, unit
    # every leaf field of every model has a description
    for name, d in schema["$defs"].items():
        for key, prop in d.get("properties", {}).items():
            assert prop.get("description"), f"{name}.{key}"


def test_write_json_schema(tmp_path):
    p = sc.write_json_schema(tmp_path / "s.json")
    assert json.loads(p.read_text()) == json_schema()


def test_docs_example_validates_and_every_key_is_documented():
    doc = (sc.default_schema_path().parents[1] / "docs" / "scenario.md").read_text()
    example = doc.split("## Annotated example")[1].split("```yaml")[1].split("```")[0]
    s = scenario_from_dict(yaml.safe_load(example))
    assert s.warnings() == [] and len(s.vehicles) == 2
    for name, d in json_schema()["$defs"].items():
        for key, prop in d.get("properties", {}).items():
            if key == "type" and "const" in prop:  # a union tag: each kind has a heading
                tag = prop["const"]
                assert f"type {tag}" in doc or f"{tag}," in doc or f"{tag})" in doc, tag
            else:
                assert f"| `{key}` |" in doc, f"{name}.{key} missing from docs/scenario.md"
