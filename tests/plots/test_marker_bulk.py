"""Bulk numpy MarkerArray encoding (vbi_ros.bags.markers.BulkEncoder) against the
per-message rosbags serializer (encode_specs): the bytes must be identical, so the exact
comparison (==) is the only tolerance."""
from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pytest

from vbi_ros.bags.markers import (
    RGBA,
    BulkEncoder,
    MarkerStream,
    encode_scene,
    encode_specs,
    marker_specs,
)
from vbi_ros.sim.simulation import Simulation

SMALL = str(Path(__file__).resolve().parents[1] / "data" / "small.yaml")


@pytest.mark.parametrize("name, chunk", [(SMALL, 777), ("paper-ex1-3cracks", 2500),
                                         ("default", 4000)])
def test_stream_bulk_bytes_equal_per_message_rosbags(name, chunk):
    """Every frame of a whole run (moving mass, 7-DOF truck; vehicles before, on and after the
    deck; chunks not aligned with the marker decimation) equals rosbags' bytes."""
    sim = Simulation.load(name)
    bulk, ref = MarkerStream(sim), MarkerStream(sim)   # same sim, independent frame state
    n = 0
    while not sim.done:
        bulk.prepare()
        ref.prepare()
        batch = sim.advance(chunk)
        stamps, payloads = bulk.encode(batch)
        frames = ref.scenes(batch)
        assert len(payloads) == len(frames) == len(stamps)
        for (_, sc), st, data in zip(frames, stamps, payloads):
            assert data == encode_scene(sc, int(st))
        n += len(payloads)
    # frames at marker_rate over the whole run, step 0 included
    assert n == sim.n_steps // bulk.decimation + 1
    assert len(bulk._bulk._layouts) == 1       # one structure per run
    assert bulk._fast not in (None, False)      # frames computed in bulk (SceneBatch)
    # the self-check (verify=True) against rosbags passes: no per-message fallback
    assert BulkEncoder(verify=True).layout(marker_specs(ref.builder.current())) is not None


def test_bulk_frames_several_vehicles_both_directions_liftoff():
    """The bulk frame path (SceneBuilder.batch + _batch_floats) on three vehicle kinds (truck,
    SDOF car driving -x, moving force), lane offsets, wheels lifting off on a class-H road,
    a set scale and a scale change mid-run: every frame equals rosbags' bytes of the
    per-frame Scene path."""
    import yaml

    from vbi_ros.sim import scenario as sc
    d = yaml.safe_load(sc.preset_text("default"))
    d["vehicles"][0]["speed"] = 30.0
    d["vehicles"] += [{"id": "car2", "type": "sdof", "speed": 25.0, "entry_time": 1.0,
                       "direction": -1, "lane_offset": -1.5, "approach_length": 5.0},
                      {"id": "f3", "type": "moving_force", "speed": 30.0, "entry_time": 2.0,
                       "lane_offset": 1.0}]
    d["road"]["class"] = "H"
    d["solver"]["duration"] = 4.0
    d["output"] = {"marker_rate": 50.0}
    sim = Simulation(sc.scenario_from_dict(d))
    bulk, ref = MarkerStream(sim, 20.0), MarkerStream(sim, 20.0)
    lifted = tuple(float(v) for v in np.float32(RGBA["liftoff"]))
    n = n_lift = 0
    while not sim.done:
        if sim.step_count >= 2000 and bulk.scale == 20.0:
            bulk.set_scale(0)
            ref.set_scale(0)
        bulk.prepare()
        ref.prepare()
        batch = sim.advance(333)
        stamps, payloads = bulk.encode(batch)
        frames = ref.scenes(batch)
        assert len(payloads) == len(frames) == len(stamps)
        for (_, scene), st, data in zip(frames, stamps, payloads):
            assert data == encode_scene(scene, int(st))
            n_lift += any(s["color"] == lifted for s in marker_specs(scene))
        n += len(payloads)
    assert n == sim.n_steps // bulk.decimation + 1 and n_lift > 0
    assert bulk._fast not in (None, False)


def test_frames_with_other_structures_and_liftoff_colours():
    """Frames whose structure differs (another label, fewer points) get their own layout;
    a lift-off colour change is a float32 field of the same layout. Stamps exercise every
    sec/nanosec byte and a negative second (before the epoch)."""
    sim = Simulation.load(SMALL)
    sim.advance(500)
    base = marker_specs(MarkerStream(sim).builder.current())
    lifted = copy.deepcopy(base)
    wheel = next(s for s in lifted if s["ns"] == "wheels")
    wheel["color"] = tuple(float(v) for v in np.float32(RGBA["liftoff"]))
    relabel = copy.deepcopy(base)
    next(s for s in relabel if s["ns"] == "vehicle_labels")["text"] = "truck \u00e9 2"
    fewer = copy.deepcopy(base)
    fewer[0]["points"] = fewer[0]["points"][:5]
    frames = [base, lifted, relabel, fewer, base]
    stamps = np.array([0, 1_234_567_891_234_567_891, 999_999_999, -1_500_000_000, 2**31 * 10**9
                       - 1], np.int64)
    enc = BulkEncoder(verify=True)
    out = enc.encode(frames, stamps)
    for specs, st, data in zip(frames, stamps, out):
        assert data == encode_specs(specs, int(st))
    assert out[1] != out[0] and len(out[1]) == len(out[0])   # colour differs, size does not
    assert len(enc._layouts) == 3 and all(v is not None for v in enc._layouts.values())


def test_bad_input():
    sim = Simulation.load(SMALL)
    specs = marker_specs(MarkerStream(sim).builder.current())
    enc = BulkEncoder()
    assert enc.encode([], []) == []
    with pytest.raises(ValueError, match="2 marker frames but 1 stamps"):
        enc.encode([specs, specs], [0])
    with pytest.raises(ValueError, match="int32 seconds"):
        enc.encode([specs], [2**31 * 10**9])
    bad = copy.deepcopy(specs)
    bad[-1]["text"] = "a\x00b"
    with pytest.raises(ValueError, match="NUL"):
        enc.encode([bad], [0])


def test_failed_verification_falls_back_to_per_message(monkeypatch):
    """A layout that does not reproduce encode_specs is not used (simulated by a reference
    that differs): every frame then comes from the per-message path."""
    import vbi_ros.bags.markers as mk
    sim = Simulation.load(SMALL)
    specs = marker_specs(MarkerStream(sim).builder.current())
    monkeypatch.setattr(mk, "encode_specs", lambda s, st, frame_id=mk.FRAME:
                        b"ref" + int(st).to_bytes(8, "little"))
    enc = BulkEncoder(verify=True)
    assert enc.encode([specs, specs], [5, 7]) == [b"ref" + (5).to_bytes(8, "little"),
                                                  b"ref" + (7).to_bytes(8, "little")]
    assert enc.layout(specs) is None
