"""3-D view geometry (vbi_ros.sim.scene) and its MarkerArray CDR (vbi_ros.bags.markers)."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from vbi_ros.bags.headless import write_bag
from vbi_ros.bags.markers import MarkerStream, decode, marker_specs
from vbi_ros.bags.reader import load, read_bag
from vbi_ros.bags.schemas import message_definition
from vbi_ros.sim.scene import SceneBuilder, rotate, static_reference_deflection
from vbi_ros.sim.simulation import Simulation

SMALL = str(Path(__file__).resolve().parents[1] / "data" / "small.yaml")
# small.yaml: truck7dof at 20 m/s, leading (front) wheel 4 m before the deck at t = 0;
# default Truck7DOF axles l_front = 3.73 m ahead of, l_rear = 1.12 m behind the body centre
V, X_FRONT0, L_FRONT, L_REAR = 20.0, -4.0, 3.73, 1.12


def _run_to(sim, steps):
    sim.advance(steps)
    return sim


def test_deck_supports_sensors_follow_the_solver_deflection_scaled():
    sim = _run_to(Simulation.load(SMALL), 700)          # truck near mid-span
    b = SceneBuilder(sim, scale=250.0)
    sc = b.current()
    x = sc.deck[:, 0]
    # second path: the solver's own deflection evaluation; round-off only
    np.testing.assert_allclose(sc.deck[:, 2], 250.0 * sim.solver.deflection(x),
                               rtol=1e-12, atol=1e-15)
    assert sc.deck[:, 2].min() < -0.1                   # a loaded span deflects down (w up +)
    assert np.all(np.diff(x) > 0) and x[0] == 0 and x[-1] == 20.0 and 10.0 in x
    # pinned supports do not move (mode shapes vanish there to round-off)
    np.testing.assert_allclose(sc.supports[:, 2], 0.0, atol=1e-12)
    np.testing.assert_array_equal(sc.supports[:, 0], [0.0, 20.0])
    # crack on the deflected deck; its section (h = 1.2 m, depth 0.3 m) in the scene
    np.testing.assert_allclose(sc.cracks[0], [10.0, 0.0, 250.0 * sim.solver.deflection(
        np.array([10.0]))[0]], rtol=1e-12)
    assert sc.crack_depth[0] == 0.3 and sc.section_height[0] == 1.2
    np.testing.assert_allclose(sc.deck_bottom[:, 2], sc.deck[:, 2] - 1.2, atol=1e-12)
    assert sc.sensor_ids == ("acc_mid", "str_mid", "dsp_mid")
    np.testing.assert_allclose(sc.sensors[:, 2], sc.cracks[0, 2], rtol=1e-12)


def test_vehicle_moves_with_its_kinematics_and_rides_the_deck():
    sim = Simulation.load(SMALL)
    b = SceneBuilder(sim, scale=300.0)
    sim.advance(900)
    h = sim.solver_history
    for row in (99, 449, 899):
        sc = b.from_history(h, [row])[0]
        t = h.t[row]
        v = sc.vehicles[0]
        front = X_FRONT0 + V * t                         # closed-form kinematics
        np.testing.assert_allclose(v.wheels[:, 0], [front, front, front - L_FRONT - L_REAR,
                                                    front - L_FRONT - L_REAR], atol=1e-9)
        np.testing.assert_allclose(v.wheels[:, 1], [1.2, -1.2, 1.2, -1.2], atol=1e-12)
        # body centre midway between the axles
        assert v.center[0] == pytest.approx(front - (L_FRONT + L_REAR) / 2, abs=1e-9)
        # wheels sit on the exaggerated deck (radius above it)
        w = sim.solver.modes.shape(v.wheels[:, 0]).T @ h.q[row]
        np.testing.assert_allclose(v.wheels[:, 2] - v.wheel_radius, 300.0 * w, atol=1e-12)
        # the body's forward axis has the slope of the line through the axles (left = right:
        # the least-squares plane passes through all four hubs exactly)
        fwd = rotate(v.orientation, np.array([1.0, 0.0, 0.0]))
        slope = (v.wheels[0, 2] - v.wheels[2, 2]) / (v.wheels[0, 0] - v.wheels[2, 0])
        assert fwd[2] / fwd[0] == pytest.approx(slope, rel=1e-9, abs=1e-12)
        assert abs(rotate(v.orientation, np.array([0.0, 1.0, 0.0]))[2]) < 1e-12   # no roll


def test_reverse_direction_faces_minus_x_and_mirrors_left():
    sim = Simulation.load(SMALL, overrides=["vehicles.0.direction=-1"])
    v = SceneBuilder(sim).current().vehicles[0]
    fwd = rotate(v.orientation, np.array([1.0, 0.0, 0.0]))
    np.testing.assert_allclose(fwd, [-1.0, 0.0, 0.0], atol=1e-12)
    # front wheels are ahead in -x; the vehicle's left (+dy) is the bridge's -y
    assert v.wheels[0, 0] < v.wheels[2, 0] and v.wheels[0, 1] == -1.2


def test_auto_scale_reference_is_the_beam_formula():
    """Static deflection under P anywhere on an intact simply supported span from the modal
    sum vs P L^3 / 48 EI at mid-span. With 3 modes the odd-mode series sum_{i odd} 1/i^4 is
    truncated after i = 3: 1 + 3^-4 = 1.0123 vs pi^4/96 = 1.0147, so 0.24 % low."""
    sim = Simulation.load(SMALL, overrides=["cracks=[]"])
    E, b, hgt, L = 3.0e10, 5.0, 1.2, 20.0
    P = sim.runs[0].model.weight
    exact = P * L**3 / (48 * E * b * hgt**3 / 12)
    got = static_reference_deflection(sim.modes, P)
    assert got == pytest.approx(exact * (1 + 3**-4) / (np.pi**4 / 96), rel=2e-3)
    assert got == pytest.approx(exact, rel=3e-3)
    sb = SceneBuilder(sim)
    # the auto scale draws that deflection at 1-2.5 % of the length (2 %, rounded to 1/2/5)
    assert 0.008 * L <= sb.scale * got <= 0.02 * L
    with pytest.raises(ValueError, match="marker_scale"):
        SceneBuilder(sim, scale=-1.0)


def test_bag_markers_decode_independently_and_move_with_the_vehicle(tmp_path):
    path = tmp_path / "bag"
    sim = Simulation.load(SMALL)
    write_bag(sim, path, progress=False)
    raw = read_bag(path)
    msgs = raw.messages_by_topic()["/vbi/markers"]
    # 1.5 s at output.marker_rate (10 Hz in small.yaml), step 0 included: 16 frames
    stamps = np.array([m.log_time for m in msgs])
    np.testing.assert_array_equal(stamps, 1_000_000_000 + np.arange(16) * 100_000_000)
    # an independent decoder (mcap-ros2-support, from the schema text in msg_schemas)
    from mcap_ros2._dynamic import generate_dynamic
    dec = generate_dynamic("visualization_msgs/msg/MarkerArray",
                           message_definition("visualization_msgs/msg/MarkerArray"))
    decode_mcap = dec["visualization_msgs/msg/MarkerArray"]
    data = load(path)
    odom = data.sensors("vehicle_odom")["truck1"]
    xs = []
    for m in msgs:
        arr = decode_mcap(m.data)
        by = {(k.ns, k.id): k for k in arr.markers}
        box = by[("vehicles", 0)]
        assert box.header.frame_id == "bridge"
        assert box.header.stamp.sec * 10**9 + box.header.stamp.nanosec == m.log_time
        t = (m.log_time - 1_000_000_000) / 1e9
        # odometry (noise-free here) at the same instant: reference point x
        k = np.flatnonzero(np.abs(odom.t - t) < 1e-9)
        assert len(k) == 1
        x_ref = odom["pose.pose.position.x"][k[0]]
        assert box.pose.position.x == pytest.approx(x_ref + (L_FRONT - L_REAR) / 2, abs=1e-9)
        xs.append(box.pose.position.x)
        # rosbags decodes the same bytes to the same deck
        rb = decode(m.data)
        deck = next(k for k in rb.markers if k.ns == "deck" and k.id == 0)
        assert [p.z for p in deck.points] == [p.z for p in by[("deck", 0)].points]
    np.testing.assert_allclose(np.diff(xs), V * 0.1, atol=1e-9)   # 20 m/s, 0.1 s apart


def test_frames_do_not_depend_on_chunking():
    """The live node advances in small chunks, a headless bag in big ones: same bytes."""
    def frames(chunk):
        sim = Simulation.load(SMALL)
        ms = MarkerStream(sim)
        out = []
        while not sim.done:
            ms.prepare()
            st, data = ms.encode(sim.advance(chunk))
            out += list(zip(st.tolist(), data))
        return out
    a, b = frames(1500), frames(37)
    assert len(a) == 16 and a == b
    assert all(len(d) % 4 == 0 for _, d in a)   # DDS-padded payloads


def test_specs_have_constant_ids_and_liftoff_colour():
    sim = _run_to(Simulation.load(SMALL), 500)
    sc = SceneBuilder(sim).current()
    ids = [(s["ns"], s["id"]) for s in marker_specs(sc)]
    assert len(ids) == len(set(ids))
    sc.vehicles[0].liftoff[:] = [True, False, False, False]
    wheels = {s["id"]: s["color"] for s in marker_specs(sc) if s["ns"] == "wheels"}
    assert wheels[0][:3] == (1.0, 0.0, 0.0) and wheels[1][:3] != (1.0, 0.0, 0.0)


def test_foxglove_layout_shows_contract_topics():
    import json
    import re

    from vbi_ros.bags.contract import load_contract
    layout = json.loads((Path(__file__).resolve().parents[2] / "foxglove" /
                         "vbi_ros_layout.json").read_text())
    panels = layout["configById"]
    pattern = load_contract().topic_regex()
    paths = [p["value"] for k, c in panels.items() if k.startswith("Plot!") for p in c["paths"]]
    assert paths
    for value in paths:
        topic = re.match(r"(/[A-Za-z0-9_/]+)\.", value).group(1)
        assert pattern.fullmatch(topic), value
    (three_d,) = [c for k, c in panels.items() if k.startswith("3D!")]
    assert three_d["topics"]["/vbi/markers"]["visible"] and three_d["followTf"] == "bridge"
    assert any(c.get("topicToRender") == "/diagnostics" for c in panels.values())
    # every panel placed in the layout tree exists
    def leaves(node):
        return [node] if isinstance(node, str) else leaves(node["first"]) + leaves(node["second"])
    assert sorted(leaves(layout["layout"])) == sorted(panels)


def test_vehicle_poses_in_bulk_have_the_bits_of_single_frames():
    # the headless bag computes a batch of frames at once, the live node one frame at a time:
    # both must give the same bytes (element-wise arithmetic in a fixed order)
    sim = Simulation.load(SMALL)
    b = SceneBuilder(sim, scale=300.0)
    sim.advance(900)
    h = sim.solver_history
    g, vh = b.vehicles[0], h.vehicles[0]
    rows = np.arange(0, 900, 7)
    hub, orient, center = b._poses(g, h.q[rows], vh.x[rows], vh.contact_x[rows])
    for i, r in enumerate(rows):
        one = b._pose(g, h.q[r], vh.x[r], vh.contact_x[r])
        for got, ref in zip(one, (hub[i], orient[i], center[i])):
            assert got.tobytes() == ref.tobytes()
    # the deck deflection under the wheels: BeamModes.combine = q . phi(x) to round-off
    w = sim.modes.combine(vh.contact_x[rows], h.q[rows])
    ref = np.array([sim.modes.shape(vh.contact_x[r]).T @ h.q[r] for r in rows])
    assert np.abs(w - ref).max() <= 1e-12 * np.abs(ref).max()
    assert np.abs(ref).max() > 1e-4                       # the truck is on the deck
