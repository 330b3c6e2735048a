"""``traffic`` beside a fixed ``vehicles`` list (issue 15): instrumented probe vehicles among
random traffic.

What is proved here:
- a traffic stream with (practically) no arrivals leaves every stream of the fixed run
  bit for bit (bridge and vehicle-mounted sensors, the fixed vehicle's solver rows): the
  fixed vehicles keep their solver ids (0..), rows and sensors; the stream only adds runs;
- with real traffic both coexist on the deck (same solver rows), the traffic ground truth
  counts only the stream's vehicles (its records are the seeded arrivals), the fixed
  vehicle's sensors stream exactly while it is active, and its response feels the traffic;
- a headless bag carries both: the probe's sensor topics and /vbi/ground_truth/traffic;
- bad input is one line each.
"""
from __future__ import annotations

import copy
import json

import numpy as np
import pytest

from vbi_ros.sim import monitoring
from vbi_ros.sim import scenario as sc
from vbi_ros.sim.simulation import Simulation

EX3 = "paper-ex3-intact"      # Example 3 bridge, one instrumented 7-DOF truck, smooth road


def _fixed(duration=10.0) -> dict:
    """EX3's truck entering at 1 s, noisy sensors on the bridge and on the truck."""
    d = sc.load_scenario(EX3).resolved_dict()
    d["solver"]["duration"] = duration
    d["vehicles"][0]["entry_time"] = 1.0
    for s in d["sensors"]:
        if s["id"] in ("truck1_imu", "span2_accel"):
            s["noise"] = {"density": 2.5e-4}
    return d


def _lane(name, direction, rate, offset):
    return {"name": name, "direction": direction, "rate": rate, "lane_offset": offset,
            "fleet": {"car": 0.8, "truck": 0.2}}


def _with_traffic(d: dict, rate: float) -> dict:
    d = copy.deepcopy(d)
    d["traffic"] = {"approach_length": 10.0, "lanes": [_lane("east", 1, rate, -1.875),
                                                       _lane("west", -1, rate, 1.875)]}
    return d


def _run(d: dict, chunk: int = 700):
    """Every sensor's (t, measured, clean), the fixed truck's solver rows, the traffic records
    and per call the rows where the truck and a traffic vehicle are on the deck together."""
    sim = Simulation(sc.scenario_from_dict(d))
    out: dict = {}
    truck, traffic, together = [], [], 0
    while not sim.done:
        b = sim.advance(chunk)
        for k, smp in b.sensors.items():
            out.setdefault(k, []).append((smp.t, smp.measured, smp.clean))
        traffic += b.traffic
        h = sim.solver_history
        vh = h.vehicles[0]
        truck.append(np.hstack([vh.y, vh.contact_force, vh.contact_x, vh.active[:, None]]))
        if h.run_ids is not None:
            assert h.run_ids[0] == 0            # the fixed truck: solver id 0, listed first
            others = np.zeros(len(h.t), bool)
            for vo in h.vehicles[1:]:
                others |= vo.on_bridge
            together += int((vh.on_bridge & others).sum())
    streams = {k: tuple(np.concatenate([p[i] for p in v]) if i == 0 else
                        np.vstack([p[i] for p in v]) for i in range(3)) for k, v in out.items()}
    return sim, streams, np.vstack(truck), traffic, together


@pytest.fixture(scope="module")
def fixed_run():
    return _run(_fixed())


def test_no_arrivals_leave_the_fixed_run_bit_for_bit(fixed_run):
    """1e-6 vehicles/hour per lane: no vehicle in 10 s (probability ~6e-9), so the run
    differs from the fixed one only in its machinery (a monitoring run, a streaming
    solver, the road extent of the traffic lanes -- the road is smooth here: a rough
    road's random field is drawn over the whole extent, see docs/monitoring.md)."""
    _, ref, ref_truck, _, _ = fixed_run
    sim, got, truck, traffic, _ = _run(_with_traffic(_fixed(), 1e-6))
    assert sim.streaming and traffic == [] and sim.status()["vehicles_total"] == 0
    assert ref.keys() == got.keys() and {"truck1_imu", "truck1_contact"} <= set(got)
    for k in ref:
        for a, b in zip(ref[k], got[k]):
            assert a.tobytes() == b.tobytes(), k
    assert ref_truck.tobytes() == truck.tobytes()
    # the chunking does not matter either
    _, odd, _, _, _ = _run(_with_traffic(_fixed(), 1e-6), chunk=333)
    for k in ref:
        assert ref[k][1].tobytes() == odd[k][1].tobytes(), k


def test_traffic_and_the_fixed_vehicle_coexist(fixed_run):
    _, ref, ref_truck, _, _ = fixed_run
    d = _with_traffic(_fixed(), 1800.0)
    sim, got, truck, traffic, together = _run(d)
    scn = sim.scenario
    # the traffic ground truth: every seeded arrival that reached the deck, no fixed vehicle
    from vbi_ros.physics.traffic import TrafficStream
    lanes = scn.traffic.physics_lanes(scn.start_hour)
    arr = TrafficStream(lanes, monitoring.subsystem_seed(scn.seed, "traffic")).window(0.0, 10.0)
    assert len(arr) >= 5
    assert [(r["t_entry_s"], r["lane"]) for r in traffic] == [(a.time, a.lane) for a in arr]
    assert sim.status()["vehicles_total"] >= len(arr)
    assert together > 1000                      # > 1 s on the deck with traffic vehicles
    # the fixed truck keeps its id and sensors: they stream exactly while it is active
    gt = sim.ground_truth()
    assert [v["id"] for v in gt["vehicles"]] == ["truck1"] and gt["traffic"]["lanes"] == \
        ["east", "west"]
    act = gt["vehicle_activity"]["truck1"]
    for sid in ("truck1_imu", "truck1_contact"):
        t = got[sid][0]
        assert len(t) == len(ref[sid][0])
        np.testing.assert_array_equal(t, ref[sid][0])
        assert act["from_s"] <= t[0] and t[-1] <= act["until_s"]
    # same path (kinematics), another response: it shares the deck with the traffic
    np.testing.assert_array_equal(truck[:, -1], ref_truck[:, -1])        # active
    assert not np.array_equal(got["truck1_contact"][2], ref["truck1_contact"][2])
    assert not np.array_equal(got["span2_disp"][2], ref["span2_disp"][2])


def test_a_bag_carries_the_probe_and_the_traffic(tmp_path):
    from vbi_ros.bags.headless import write_bag
    from vbi_ros.bags.reader import load
    sim = Simulation(sc.scenario_from_dict(_with_traffic(_fixed(6.0), 1800.0)))
    res = write_bag(sim, tmp_path / "bag", progress=False)
    bag = load(tmp_path / "bag")
    recs = [json.loads(m) for m in bag.topics["/vbi/ground_truth/traffic"].messages]
    assert len(recs) == res["messages"]["/vbi/ground_truth/traffic"] >= 2
    assert {r["template"] for r in recs} <= {"car", "truck"}
    probe = ["/vbi/vehicle/truck1/imu", "/vbi/vehicle/truck1/contact/front_left"]
    assert all(res["messages"][t] == len(bag.topics[t]) > 100 for t in probe)
    gt = json.loads(bag.topics["/vbi/ground_truth"].messages[0])
    assert [v["id"] for v in gt["vehicles"]] == ["truck1"]


def _problems(d: dict) -> list[str]:
    with pytest.raises(sc.ScenarioError) as e:
        sc.scenario_from_dict(d)
    return e.value.problems


def test_bad_input_beside_a_fixed_list_is_one_line_each():
    d = _with_traffic(_fixed(), 300.0)
    e = copy.deepcopy(d)
    e["solver"]["duration"] = {"after_last_vehicle": 2.0}
    assert _problems(e) == ["solver.duration: after_last_vehicle cannot end a run with traffic "
                            "(its vehicles never stop coming); give seconds (e.g. 24h) or "
                            "unbounded"]
    e = copy.deepcopy(d)       # a traffic template is not a vehicle that can carry a sensor
    e["sensors"][-1]["vehicle"] = "car"
    assert _problems(e) == [f"sensors[{len(e['sensors']) - 1}].vehicle: no vehicle with id "
                            "'car' (vehicles: truck1); traffic vehicles carry no sensors: "
                            "instrument a vehicle of the fixed list"]
    e = copy.deepcopy(d)
    e["traffic"]["lanes"][0]["rate"] = 0.0
    assert _problems(e) == ["traffic.lanes[0].rate: rate (vehicles/hour) must be > 0, got 0.0"]
    # legal but suspicious: the fixed truck in a traffic lane (they may overlap)
    e = copy.deepcopy(d)
    e["vehicles"][0]["lane_offset"] = -1.875
    w = [x for x in sc.scenario_from_dict(e).warnings() if x.startswith("vehicles[0]")]
    assert w == ["vehicles[0]: drives in traffic lane 'east' (same direction, lane_offset "
                 "within 0.5 m): the lane's arrivals keep no headway to it and may overlap it; "
                 "give it its own lane_offset to keep them apart"]
    assert not [x for x in sc.scenario_from_dict(d).warnings() if "traffic lane" in x]
