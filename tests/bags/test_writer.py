"""BagWriter: bags read completely by independent readers (mcap + mcap-ros2-support, rosbags),
metadata.yaml as rosbag2 Jazzy writes it, splitting, compression, custom data, failures."""
import errno
import json

import numpy as np
import pytest
import yaml
from mcap.reader import make_reader
from mcap.writer import CompressionType
from mcap.writer import Writer as PlainMcapWriter
from mcap_ros2.decoder import DecoderFactory
from rosbags.rosbag2 import Reader as RosbagsReader
from rosbags.typesys import Stores, get_typestore
from vbi_bag_helpers import GROUND_TRUTH, make_bag

from vbi_ros.bags import writer as writer_mod
from vbi_ros.bags.cdr import encoder_for, to_stamp_ns
from vbi_ros.bags.contract import load_contract
from vbi_ros.bags.reader import load, read_bag
from vbi_ros.bags.writer import BagWriter
from vbi_ros.errors import BagError, ConfigError

STORE = get_typestore(Stores.ROS2_JAZZY)


def read_with_mcap(bag_dir, files):
    """Decode every message with mcap-ros2-support; returns per-topic (log times, objects)."""
    out, starts, ends = {}, [], []
    for f in files:
        with open(bag_dir / f, "rb") as fh:
            reader = make_reader(fh, decoder_factories=[DecoderFactory()])
            assert reader.get_header().profile == "ros2"
            stats = reader.get_summary().statistics
            starts.append(stats.message_start_time)
            ends.append(stats.message_end_time)
            for schema, channel, message, decoded in reader.iter_decoded_messages():
                assert schema.encoding == "ros2msg" and channel.message_encoding == "cdr"
                assert "offered_qos_profiles" in channel.metadata
                assert channel.metadata["topic_type_hash"].startswith("RIHS01_")
                out.setdefault(channel.topic, []).append((message.log_time, decoded))
    return out, min(starts), max(ends)


def read_with_rosbags(bag_dir):
    with RosbagsReader(bag_dir) as r:
        msgs = {}
        for conn, ts, raw in r.messages():
            msgs.setdefault(conn.topic, []).append((ts, STORE.deserialize_cdr(raw, conn.msgtype)))
        return msgs, r.message_count, r.start_time, r.duration


@pytest.mark.parametrize("compression,kw", [
    ("none", {}), ("zstd_fast", {}), ("zstd_small", {}),
    ("none", {"max_bag_size": 100_000}), ("zstd_fast", {"max_bag_duration": 0.5}),
])
def test_three_readers_agree_on_every_message(tmp_path, compression, kw):
    path = tmp_path / "bag"
    counts, values = make_bag(path, n=600, compression=compression, chunk_size=16_384, **kw)
    meta = yaml.safe_load((path / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    files = meta["relative_file_paths"]
    if kw:
        assert len(files) > 1, "the split options must have produced several files"
    mc, mc_start, mc_end = read_with_mcap(path, files)
    rb, rb_count, rb_start, rb_duration = read_with_rosbags(path)
    data = load(path)
    total = sum(counts.values())
    assert meta["message_count"] == total == rb_count == sum(len(v) for v in mc.values())
    for topic, n in counts.items():
        assert len(mc[topic]) == len(rb[topic]) == len(data.topics[topic]) == n
    assert meta["starting_time"]["nanoseconds_since_epoch"] == mc_start == rb_start
    assert meta["duration"]["nanoseconds"] == mc_end - mc_start
    assert rb_duration == meta["duration"]["nanoseconds"] + 1  # rosbags counts the last ns
    for topic, (t, v) in values.items():
        field = "vector" if "strain" in topic else ("pose" if "odom" in topic else
                                                    "linear_acceleration")
        for (_, m1), (_, m2) in zip(mc[topic], rb[topic]):
            if field == "pose":
                assert m1.pose.pose.position.x == m2.pose.pose.position.x
            else:
                assert getattr(m1, field).x == getattr(m2, field).x
        got = np.array([m.pose.pose.position.x if field == "pose" else getattr(m, field).z
                        if field != "vector" else m.vector.x for _, m in mc[topic]])
        assert np.array_equal(got, v)  # float64 round trip is exact
        assert np.array_equal(data.topics[topic].value, v)
        # t = stamp - epoch: stamps are integer ns, so t agrees to 1 ns (+ float rounding)
        assert np.allclose(data.topics[topic].t, t, atol=2e-9, rtol=0)
    gt = json.loads(mc["/vbi/ground_truth"][0][1].data)
    assert gt == GROUND_TRUTH == data.ground_truth


def test_metadata_yaml_has_rosbag2_jazzy_fields(sample_bag):
    path, counts, _ = sample_bag
    info = yaml.safe_load((path / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert list(info) == ["version", "storage_identifier", "duration", "starting_time",
                          "message_count", "topics_with_message_count", "compression_format",
                          "compression_mode", "relative_file_paths", "files", "custom_data",
                          "ros_distro"]
    assert info["version"] == 9 and info["storage_identifier"] == "mcap"
    assert info["ros_distro"] == "jazzy"
    assert info["relative_file_paths"] == [f"{path.name}_0.mcap"]
    assert set(info["files"][0]) == {"path", "starting_time", "duration", "message_count"}
    for entry in info["topics_with_message_count"]:
        tm = entry["topic_metadata"]
        assert set(tm) == {"name", "type", "serialization_format", "offered_qos_profiles",
                           "type_description_hash"}
        assert tm["serialization_format"] == "cdr"
        assert isinstance(tm["offered_qos_profiles"], list)  # v9: a YAML list, string enums
        q = tm["offered_qos_profiles"][0]
        assert q["reliability"] in ("reliable", "best_effort") and q["history"] == "keep_last"
        assert entry["message_count"] == counts[tm["name"]]
    gt = load_contract().topics["ground_truth"]
    q = next(e for e in info["topics_with_message_count"]
             if e["topic_metadata"]["name"] == gt.name)["topic_metadata"]["offered_qos_profiles"]
    assert q[0]["durability"] == "transient_local"


def test_self_description_is_readable_without_vbi_ros(sample_bag):
    path, _, _ = sample_bag
    custom = yaml.safe_load((path / "metadata.yaml").read_text())[
        "rosbag2_bagfile_information"]["custom_data"]
    assert json.loads(custom["vbi_ros.ground_truth"]) == GROUND_TRUTH
    assert json.loads(custom["vbi_ros.scenario"]) == GROUND_TRUTH["scenario"]
    assert float(custom["vbi_ros.sim_epoch"]) == 1.0
    with open(path / f"{path.name}_0.mcap", "rb") as fh:
        records = {m.name: m.metadata for m in make_reader(fh).iter_metadata()}
    assert json.loads(records["vbi_ros"]["vbi_ros.ground_truth"]) == GROUND_TRUTH
    inner = yaml.safe_load(records["rosbag2"]["serialized_metadata"])
    assert inner["version"] == 9 and inner["message_count"] > 0


def test_metadata_yaml_is_the_rosbag2_record_nested_and_parses_the_same(tmp_path):
    # metadata.yaml reuses the record's YAML text indented under its top key: it must parse
    # to exactly the document a fresh dump gives, also with awkward custom strings
    tricky = {"multi": "line one\n\n  indented: x\n- dash\n", "quotes": "'single' \"double\" #",
              "long": "a few words " * 40, "colon": "key: value", "empty": "", "yes": "yes"}
    with BagWriter(tmp_path / "b", custom_data=tricky) as w:
        c = w.add_topic("/x", "std_msgs/msg/String")
        w.write(c, b"\x00\x01\x00\x00\x01\x00\x00\x00\x00\x00\x00\x00", 1_000_000_000)
    text = (tmp_path / "b" / "metadata.yaml").read_text()
    doc = yaml.safe_load(text)["rosbag2_bagfile_information"]
    with open(tmp_path / "b" / "b_0.mcap", "rb") as fh:
        rec = {m.name: m.metadata for m in make_reader(fh).iter_metadata()}["rosbag2"]
    assert yaml.safe_load(rec["serialized_metadata"]) == doc
    assert all(doc["custom_data"][k] == v for k, v in tricky.items())
    fresh = yaml.safe_dump({"rosbag2_bagfile_information": doc}, sort_keys=False)
    assert yaml.safe_load(fresh) == yaml.safe_load(text)


def test_metadata_yaml_cached_topics_part_is_the_same_text_as_one_dump():
    # the rosbag2 metadata YAML with its topics entry's text cached and spliced in between the
    # entries before and after it: the same text as one dump, with awkward strings anywhere
    from vbi_ros import _yaml
    tricky = {"multi": "line one\n\n  indented: x\n- dash\n", "quotes": "'s' \"d\" #",
              "long": "a few words " * 40, "colon": "key: value", "empty": "", "yes": "yes",
              "unicode": "Frýba ζ=0.3", "none": None}
    topics = [{"topic_metadata": {"name": f"/t{i}", "type": "std_msgs/msg/String",
                                  "offered_qos_profiles": [{"history": "keep_last", "depth": 10,
                                                            "note": tricky["multi"]}],
                                  "type_description_hash": "RIHS01_" + "ab" * 32},
               "message_count": i} for i in range(3)]
    metas = [{"version": 9, "duration": {"nanoseconds": 5}, "topics_with_message_count": topics,
              "custom_data": tricky, "ros_distro": "jazzy"},
             {"topics_with_message_count": topics, "custom_data": None},
             {"version": 9, "topics_with_message_count": []},
             {"version": 9, "files": []}]
    for meta in metas:
        one = _yaml.safe_dump(meta, sort_keys=False, default_flow_style=False)
        assert writer_mod.metadata_yaml(meta) == one
        assert writer_mod.metadata_yaml(meta) == one          # from the cache
    assert len(writer_mod._TOPICS_TEXT) >= 2


@pytest.fixture(params=["gather", "join"])
def record_join(request, monkeypatch):
    """write_merged's two ways of putting the merged records together: the compiled gather
    (with numba) and the reference slices-and-join path."""
    from vbi_ros.bags import _gather
    if request.param == "gather" and not _gather.AVAILABLE:
        pytest.skip("numba not installed")
    if request.param == "join":
        monkeypatch.setattr(_gather, "AVAILABLE", False)
    return request.param


def test_gather_bytes_is_the_join_of_the_records():
    from vbi_ros.bags import _gather
    rng = np.random.default_rng(4)
    sizes = rng.integers(0, 300, 500)
    sizes[::50] = 30_000                      # a few large records among many small ones
    src = rng.integers(0, 256, int(sizes.sum()) + 17, dtype=np.uint8)
    starts = np.concatenate([[0], np.cumsum(sizes)[:-1]])
    order = rng.permutation(len(sizes))
    out = _gather.gather_bytes(src, starts[order], sizes[order])
    assert out.tobytes() == b"".join(src[a:a + n].tobytes()
                                     for a, n in zip(starts[order], sizes[order]))
    with pytest.raises(ValueError, match="out of the source"):
        _gather.gather_bytes(src, np.array([src.size - 3]), np.array([4]))
    with pytest.raises(ValueError, match="out of the source"):
        _gather.gather_bytes(src, np.array([-1]), np.array([1]))


def test_bulk_path_is_byte_identical_to_per_message_mcap(tmp_path, record_join):
    """Same messages through mcap's own Writer.add_message vs our numpy records."""
    spec = load_contract().topics["bridge_accel"]
    n = 3000
    stamps = to_stamp_ns(np.arange(n) / 100.0)
    encs = [encoder_for(spec, sensor_id=s) for s in ("A1", "Long_Sensor_9")]
    payloads = [e.encode(stamps, linear_acceleration__z=np.cos(np.arange(n) + k))
                for k, e in enumerate(encs)]
    path = tmp_path / "bulk"
    w = BagWriter(path, compression="zstd_fast", chunk_size=20_000)
    conns = [w.add_topic(spec.name_for(sensor_id=s), spec.type) for s in ("A1", "Long_Sensor_9")]
    w.write_merged([(c, p, stamps) for c, p in zip(conns, payloads)])
    w.close()
    # reference: plain mcap Writer, same records in the same (stable) time order
    ref = tmp_path / "ref.mcap"
    with open(ref, "wb") as fh:
        m = PlainMcapWriter(fh, chunk_size=20_000, compression=CompressionType.ZSTD)
        m.start(profile="ros2", library=f"vbi_ros {writer_mod.__version__} (mcap-python)")
        m.add_metadata("vbi_ros", dict(w.custom_data))
        from vbi_ros.bags.schemas import message_definition, type_hash
        sid = m.register_schema(spec.type, "ros2msg", message_definition(spec.type).encode())
        qos = yaml.safe_dump([spec.qos()], sort_keys=False, default_flow_style=False).strip()
        chans = [m.register_channel(spec.name_for(sensor_id=s), "cdr", sid,
                                    {"offered_qos_profiles": qos,
                                     "topic_type_hash": type_hash(spec.type)})
                 for s in ("A1", "Long_Sensor_9")]
        for i in range(n):
            for ch, p in zip(chans, payloads):
                m.add_message(ch, int(stamps[i]), p[i].tobytes(), int(stamps[i]), i + 1)
        ours = (path / "bulk_0.mcap").read_bytes()
        # everything before our closing metadata records must be identical
        m.add_metadata("vbi_ros", dict(w.custom_data))
        head_len = ours.index(b"rosbag2") - 9 - 4  # rosbag2 Metadata record start
        m.finish()
    ref_bytes = ref.read_bytes()
    assert ours[:head_len] == ref_bytes[:head_len]


def test_mixed_single_and_bulk_writes_equal_single_writes(tmp_path, record_join):
    """write() and write_merged() interleaved on the same topics (same chunks, so a
    channel's message index mixes per-message and bulk entries, and chunks fill mid-batch):
    the file equals writing every message with write()."""
    spec = load_contract().topics["bridge_accel"]
    n = 900
    stamps = to_stamp_ns(np.arange(n) / 100.0)
    ids = ("A1", "B22")
    payloads = [encoder_for(spec, sensor_id=s).encode(stamps, linear_acceleration__z=np.sin(
        np.arange(n) * (k + 1))) for k, s in enumerate(ids)]
    cuts = [0, 7, 8, 300, 301, 650, n]

    def bag(root, bulk):
        w = BagWriter(root / "bag", chunk_size=9_000)
        conns = [w.add_topic(spec.name_for(sensor_id=s), spec.type) for s in ids]
        for j, (a, b) in enumerate(zip(cuts[:-1], cuts[1:])):
            if bulk and j % 2:
                w.write_merged([(c, p[a:b], stamps[a:b]) for c, p in zip(conns, payloads)])
            else:
                for i in range(a, b):
                    for c, p in zip(conns, payloads):
                        w.write(c, p[i].tobytes(), int(stamps[i]))
        w.close()
        return (root / "bag" / "bag_0.mcap").read_bytes()

    single = bag(tmp_path / "single", False)
    assert bag(tmp_path / "mixed", True) == single


def test_live_path_writes_message_by_message_in_order(tmp_path):
    spec = load_contract().topics["contact"]
    enc = encoder_for(spec, vehicle_id="t", wheel="front")
    w = BagWriter(tmp_path / "live", chunk_size=4096)
    conn = w.add_topic(spec.name_for(vehicle_id="t", wheel="front"), spec.type)
    forces = np.linspace(-100.0, 5e4, 2500)
    for i, f in enumerate(forces):
        w.write(conn, enc.encode_one(10**9 + i * 10**6, wrench__force__z=f),
                10**9 + i * 10**6 + 17, 10**9 + i * 10**6)
    assert w.close() == {spec.name_for(vehicle_id="t", wheel="front"): 2500}
    s = load(tmp_path / "live").sensors("contact")["t/front"]
    assert np.array_equal(s.value, forces)
    assert np.array_equal(s.log_time - (10**9 + np.arange(2500) * 10**6), np.full(2500, 17))


def test_split_by_size_keeps_files_near_the_limit(tmp_path):
    path = tmp_path / "split"
    make_bag(path, n=3000, max_bag_size=150_000, chunk_size=8192)
    info = read_bag(path)
    sizes = [s.size for s in info.scans]
    assert len(sizes) >= 3
    # the writer splits before a message would take the projected closed size (data + open
    # chunk + its index + summary and metadata records, estimated with a margin) past the
    # limit: every file stays under it, and the estimate's margin wastes < 25 % of it
    assert max(sizes) <= 150_000
    assert min(sizes[:-1]) > 0.75 * 150_000
    total = sum(len(s.messages) for s in info.scans)
    assert total == info.metadata["message_count"]


def test_split_by_duration(tmp_path):
    path = tmp_path / "dur"
    make_bag(path, n=1000, max_bag_duration=1.0)  # 5 s of data
    info = read_bag(path).metadata
    assert len(info["files"]) == 5
    for f in info["files"]:
        assert f["duration"]["nanoseconds"] <= 1_000_000_000


def test_unknown_type_via_rosbags_typestore_and_errors(tmp_path):
    w = BagWriter(tmp_path / "b")
    w.add_topic("/rosout", "rcl_interfaces/msg/Log")
    with pytest.raises(BagError, match="unknown message type"):
        w.add_topic("/x", "nope_msgs/msg/Nope")
    with pytest.raises(ConfigError, match="absolute"):
        w.add_topic("relative", "std_msgs/msg/String")
    with pytest.raises(ValueError, match="equal"):
        w.write_batch(0, np.zeros((2, 8), np.uint8), [1, 2, 3])
    w.close()
    with pytest.raises(BagError, match="closed"):
        w.write(0, b"x", 1)
    with pytest.raises(BagError, match="already exists"):
        BagWriter(tmp_path / "b")
    with pytest.raises(BagError, match="too small"):
        make_bag(tmp_path / "tiny", max_bag_size=10_000)
    for bad in ({"compression": "gzip"}, {"max_bag_size": -1}, {"max_bag_duration": -2.0}):
        with pytest.raises(ConfigError):
            BagWriter(tmp_path / "c", **bad)


def test_unwritable_path_is_a_clear_error(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    with pytest.raises(BagError, match="cannot create"):
        BagWriter(blocker / "bag")


def test_full_disk_keeps_earlier_split_files_valid(tmp_path, monkeypatch):
    real_write = writer_mod.os.write
    budget = {"left": 400_000}

    def write(fd, data):
        if budget["left"] <= 0:
            raise OSError(errno.ENOSPC, "No space left on device")
        budget["left"] -= len(data)
        return real_write(fd, data)

    monkeypatch.setattr(writer_mod.os, "write", write)
    path = tmp_path / "full"
    with pytest.raises(BagError, match="disk full") as err:
        make_bag(path, n=5000, max_bag_size=120_000, chunk_size=8192)
    assert "recover" in str(err.value) and "\n" not in str(err.value)
    monkeypatch.setattr(writer_mod.os, "write", real_write)
    info = read_bag(path)  # metadata.yaml lists only the complete files; all read strictly
    assert len(info.scans) >= 2
    assert all(s.complete for s in info.scans)
    assert info.metadata["message_count"] == sum(len(s.messages) for s in info.scans)


@pytest.mark.parametrize("bulk", [True, False])
def test_split_by_size_keeps_files_under_the_limit_with_large_messages(tmp_path, bulk):
    """Messages of ~1/8 of the limit (marker frames are tens of kB): the writer splits
    before the message that would cross the limit, through write_merged and write()."""
    spec = load_contract().topics["bridge_accel"]
    w = BagWriter(tmp_path / "big", max_bag_size=200_000, chunk_size=1 << 20)
    big = w.add_topic("/big", "std_msgs/msg/String")
    small = w.add_topic(spec.name_for(sensor_id="A1"), spec.type)
    n = 60
    stamps = to_stamp_ns(np.arange(n) / 10.0)
    from vbi_ros.bags.cdr import encode_string
    frames = np.frombuffer(b"".join(encode_string(chr(65 + i % 26) * 24_000) for i in range(n)),
                           np.uint8).reshape(n, -1)
    imu = encoder_for(spec, sensor_id="A1").encode(stamps, linear_acceleration__z=np.ones(n))
    if bulk:
        w.write_merged([(big, frames, stamps), (small, imu, stamps)])
    else:
        for i in range(n):
            w.write(big, frames[i].tobytes(), int(stamps[i]))
            w.write(small, imu[i].tobytes(), int(stamps[i]))
    w.close()
    info = read_bag(tmp_path / "big")
    sizes = [s.size for s in info.scans]
    assert len(sizes) >= 6 and max(sizes) <= 200_000
    assert min(sizes[:-1]) > 200_000 - 2 * 24_100     # no more than one frame's room wasted
    assert sum(len(s.messages) for s in info.scans) == 2 * n
