"""The temperature sensor kind, end to end: scenario type ``temperature`` on the bridge at x,
sampled from ``Simulation.structure_temperature`` (T_ref of physics.environment for now),
noise seeded like every sensor, published as sensor_msgs/msg/Temperature on
/vbi/bridge/temperature/<id> with ``variance`` = the noise variance; read back with
independent readers (the mcap library and rosbags' Jazzy typestore)."""
import numpy as np
import pytest

from vbi_ros.physics.environment import T_REF
from vbi_ros.sim.simulation import Simulation

RMS = 0.05   # deg C


def _sim(seed=None, noise=True, rate=10, duration=2.0):
    noise_txt = f", noise: {{rms: {RMS}}}" if noise else ""
    sensors = (f"sensors=[{{type: temperature, id: T1, x: 12.5, rate: {rate}{noise_txt}}}, "
               "{type: accelerometer, id: A1, x: 12.5, rate: 100}]")
    return Simulation.load(None, overrides=[f"solver.duration={duration}", sensors], seed=seed)


def _run(sim):
    b = sim.advance(sim.n_steps)
    return b.sensors["T1"]


def test_structure_temperature_is_the_reference_temperature_for_every_time():
    sim = _sim()
    t = np.array([[0.0, 1.5], [1e3, 86400.0]])
    out = sim.structure_temperature(t)
    assert out.shape == t.shape and np.all(out == T_REF)


def test_samples_are_the_reference_temperature_plus_seeded_noise():
    smp = _run(_sim(seed=3))
    n = 2.0 * 10 + 1                      # rate 10 Hz over 2 s, step 0 included
    assert smp.t.shape == (n,) and smp.measured.shape == (n, 1)
    np.testing.assert_allclose(np.diff(smp.t), 0.1, rtol=0, atol=1e-12)
    assert np.all(smp.clean[:, 0] == T_REF)         # the true value at each sample
    noise = smp.measured[:, 0] - T_REF
    # 21 draws of N(0, RMS^2): |mean| < 4.5 sigma/sqrt(n), std within a chi^2 99.99 % band
    assert abs(noise.mean()) < 4.5 * RMS / np.sqrt(n)
    assert 0.3 * RMS < noise.std(ddof=1) < 1.7 * RMS
    again = _run(_sim(seed=3))
    np.testing.assert_array_equal(again.measured, smp.measured)       # seeded
    other = _run(_sim(seed=4))
    assert not np.array_equal(other.measured, smp.measured)


def test_noise_free_samples_equal_the_reference_temperature():
    smp = _run(_sim(noise=False))
    # the anti-alias filter passes a constant (DC gain 1, started in steady state at the
    # first value) up to the round-off of its 10th-order elliptic IIR at a decimation of
    # 100 (poles close to z = 1): measured <= 5e-13 relative; 1e-11 leaves a margin of 20
    np.testing.assert_allclose(smp.measured[:, 0], T_REF, rtol=1e-11, atol=0)
    assert np.all(smp.clean[:, 0] == T_REF)


def test_ground_truth_names_the_sensor_with_its_variance():
    sim = _sim()
    (entry,) = [s for s in sim.ground_truth()["sensors"] if s["id"] == "T1"]
    assert entry["type"] == "temperature" and entry["x"] == 12.5
    assert entry["noise_variance"] == [pytest.approx(RMS**2, rel=1e-15)]


def test_bag_stream_decodes_with_mcap_and_rosbags(tmp_path):
    from mcap.reader import make_reader
    from rosbags.typesys import Stores, get_typestore

    from vbi_ros.bags.headless import write_bag
    sim = _sim(seed=11)
    write_bag(sim, tmp_path / "bag", markers=False)
    sim.reset()
    ref = _run(sim)
    store = get_typestore(Stores.ROS2_JAZZY)
    (path,) = sorted((tmp_path / "bag").glob("*.mcap"))
    got = []
    with open(path, "rb") as f:
        for schema, channel, message in make_reader(f).iter_messages(
                topics=["/vbi/bridge/temperature/T1"]):
            assert schema.name == "sensor_msgs/msg/Temperature"
            assert schema.encoding == "ros2msg" and channel.message_encoding == "cdr"
            msg = store.deserialize_cdr(message.data, schema.name)
            got.append((msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9,
                        msg.header.frame_id, msg.temperature, msg.variance))
    assert len(got) == len(ref.t)
    stamps, frames, temps, variances = zip(*got)
    np.testing.assert_allclose(np.array(stamps) - sim.epoch, ref.t, rtol=0, atol=1e-9)
    assert set(frames) == {"T1"}
    np.testing.assert_array_equal(np.array(temps), ref.measured[:, 0])
    assert set(variances) == {RMS**2}
    # and vbi_ros's own reader: the contract's primary field
    from vbi_ros.bags.reader import load
    ser = load(tmp_path / "bag").sensors("bridge_temperature")["T1"]
    np.testing.assert_array_equal(ser.value, ref.measured[:, 0])
    np.testing.assert_array_equal(ser["variance"], RMS**2)


def test_plots_read_the_temperature_trace_from_a_bag(tmp_path):
    from vbi_ros.bags.headless import write_bag
    from vbi_ros.plots.data import load_run
    sim = _sim(seed=5, duration=1.0)
    write_bag(sim, tmp_path / "bag", markers=False)
    run = load_run(tmp_path / "bag")
    tr = run.traces["T1"]
    assert tr.type == "temperature" and tr.unit == "degC" and tr.x == 12.5
    sim.reset()
    np.testing.assert_array_equal(tr.values[:, 0], _run(sim).measured[:, 0])


def test_a_temperature_sensor_outside_the_bridge_is_one_located_error():
    from vbi_ros.sim import scenario as sc
    with pytest.raises(sc.ScenarioError, match=r"sensors\[0\]\.x: 1000 m is outside the bridge"):
        sc.load_scenario(None, overrides=[
            "sensors=[{type: temperature, id: T1, x: 1000, rate: 1}]"])


def test_the_3d_view_draws_it_as_a_bridge_sensor_in_its_kinds_colour():
    from vbi_ros.bags.markers import _rgba, marker_specs
    from vbi_ros.sim import kinds
    from vbi_ros.sim.scene import SceneBuilder
    scene = SceneBuilder(_sim(), scale=100.0).current()
    assert scene.sensor_ids == ("T1", "A1")
    (spheres,) = [m for m in marker_specs(scene) if m["ns"] == "sensors"]
    np.testing.assert_array_equal(spheres["colors"][0],
                                  np.float32(_rgba(kinds.kind("temperature").color)))
    np.testing.assert_array_equal(spheres["colors"][1],
                                  np.float32(_rgba(kinds.kind("accelerometer").color)))
    np.testing.assert_allclose(spheres["points"][0][:2], [12.5, 0.0])
