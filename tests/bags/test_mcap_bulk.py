"""The mcap bulk path (private mcap state, checked versions only) and its public-API fallback
write the same bag bytes; the version guard picks the fallback for any other mcap."""
import logging
from pathlib import Path

import numpy as np
import pytest
import tomllib
import yaml
from mcap.reader import make_reader
from vbi_bag_helpers import make_bag

from vbi_ros.bags import _mcap_bulk
from vbi_ros.bags.cdr import encoder_for, to_stamp_ns
from vbi_ros.bags.contract import load_contract
from vbi_ros.bags.writer import BagWriter


def _bag_bytes(path):
    """Every file of a bag directory (MCAP files and metadata.yaml) by name."""
    return {p.name: p.read_bytes() for p in sorted(path.iterdir())}


def _mixed_bag(path, compression="none", **kw):
    """write_merged batches of two sizes, per-message writes in between, a flush: the
    bulk path's every branch (chunks filling mid-batch, indexes mixing both kinds)."""
    spec = load_contract().topics["bridge_accel"]
    n = 1500
    stamps = to_stamp_ns(np.arange(n) / 100.0)
    ids = ("A1", "Long_Sensor_22")
    payloads = [encoder_for(spec, sensor_id=s).encode(stamps, linear_acceleration__z=np.sin(
        np.arange(n) * (k + 1))) for k, s in enumerate(ids)]
    w = BagWriter(path, compression=compression, **kw)
    conns = [w.add_topic(spec.name_for(sensor_id=s), spec.type) for s in ids]
    cuts = [0, 5, 6, 400, 401, 900, 950, n]
    for j, (a, b) in enumerate(zip(cuts[:-1], cuts[1:])):
        if j % 2:
            w.write_merged([(c, p[a:b], stamps[a:b]) for c, p in zip(conns, payloads)])
        else:
            for i in range(a, b):
                for c, p in zip(conns, payloads):
                    w.write(c, p[i].tobytes(), int(stamps[i]))
        if j == 3:
            w.flush()
    kind = type(w._mcap)
    w.close()
    return kind


CASES = {
    "plain": ("none", {"chunk_size": 9_000}),
    "split_size": ("none", {"chunk_size": 8_192, "max_bag_size": 200_000}),
    "split_duration_zstd": ("zstd_fast", {"chunk_size": 12_000, "max_bag_duration": 3.0}),
    "compressed": ("zstd_small", {"chunk_size": 300_000}),
}


@pytest.mark.parametrize("case", list(CASES))
@pytest.mark.parametrize("writer", ["make_bag", "mixed"])
def test_fallback_writes_the_bulk_paths_bytes(tmp_path, monkeypatch, case, writer):
    compression, kw = CASES[case]
    make = {"make_bag": lambda p: make_bag(p, n=2500, compression=compression, **kw),
            "mixed": lambda p: _mixed_bag(p, compression, **kw)}[writer]
    assert _mcap_bulk.file_class() is _mcap_bulk.BulkFile   # the pinned mcap: bulk path
    make(tmp_path / "bulk" / "bag")
    monkeypatch.setenv(_mcap_bulk.ENV_SWITCH, "0")
    assert _mcap_bulk.file_class() is _mcap_bulk.PublicFile
    make(tmp_path / "public" / "bag")
    bulk, public = _bag_bytes(tmp_path / "bulk" / "bag"), _bag_bytes(tmp_path / "public" / "bag")
    assert list(bulk) == list(public)
    for name in bulk:
        assert bulk[name] == public[name], name
    files = yaml.safe_load(bulk["metadata.yaml"])["rosbag2_bagfile_information"]["files"]
    if case.startswith("split"):
        assert len(files) > 1
    with open(tmp_path / "bulk" / "bag" / files[0]["path"], "rb") as fh:
        summary = make_reader(fh).get_summary()
    assert len(summary.chunk_indexes) > 1          # several chunks: the boundaries agree
    want = "" if compression == "none" else "zstd"
    assert {ci.compression for ci in summary.chunk_indexes} == {want}
    n = 0
    for f in files:                                 # every message reads back (mcap)
        with open(tmp_path / "public" / "bag" / f["path"], "rb") as fh:
            n += sum(1 for _ in make_reader(fh).iter_messages())
    assert n == sum(f["message_count"] for f in files) > 2000


def test_mixed_bag_used_each_path(tmp_path, monkeypatch):
    assert _mixed_bag(tmp_path / "a") is _mcap_bulk.BulkFile
    monkeypatch.setenv(_mcap_bulk.ENV_SWITCH, "0")
    assert _mixed_bag(tmp_path / "b") is _mcap_bulk.PublicFile


def test_guard_takes_the_fallback_for_an_unknown_mcap(caplog):
    with caplog.at_level(logging.DEBUG, logger="vbi_ros.bags"):
        _mcap_bulk._choose.cache_clear()
        assert _mcap_bulk.file_class("9.9.9") is _mcap_bulk.PublicFile
        assert _mcap_bulk.file_class("1.5.0") is _mcap_bulk.PublicFile
        for v in _mcap_bulk.CHECKED_VERSIONS:
            assert _mcap_bulk.file_class(v) is _mcap_bulk.BulkFile
    said = [r for r in caplog.records if r.name == "vbi_ros.bags"]
    assert [r.levelno for r in said] == [logging.DEBUG, logging.DEBUG]   # a note, no warning
    assert "mcap 9.9.9 is not one the bulk path was checked against" in said[0].getMessage()
    # the pinned version (pyproject) is a checked one, and the one installed here
    deps = tomllib.loads((Path(__file__).parents[2] / "pyproject.toml").read_text())
    pins = [d for d in deps["project"]["dependencies"] if d.startswith("mcap==")]
    assert pins == [f"mcap=={_mcap_bulk.installed_version()}"]
    assert _mcap_bulk.installed_version() in _mcap_bulk.CHECKED_VERSIONS


def test_public_file_counts_the_open_chunk_as_mcap_does(tmp_path):
    """PublicFile's pending bytes/messages/chunks equal the bulk path's (mcap's own state)
    after every call, across chunk boundaries, registrations and a flush."""
    from mcap.writer import CompressionType

    from vbi_ros.bags.writer import _DirectFile
    files = [cls(_DirectFile(tmp_path / f"{cls.__name__}.mcap"), chunk_size=700,
                 compression=CompressionType.NONE)
             for cls in (_mcap_bulk.BulkFile, _mcap_bulk.PublicFile)]

    def state():
        return [(f.pending_bytes(), f.pending_messages(), f.chunk_count()) for f in files]

    for f in files:
        f.start(profile="ros2", library="test")
        sid = f.register_schema("std_msgs/msg/String", "ros2msg", b"string data")
        f.register_channel("/a", "cdr", sid, {"k": "v\u00e9"})
    assert state()[0] == state()[1] and state()[0][0] > 0
    seen = set()
    for i in range(200):
        for f in files:
            f.add_message(1, 1000 + i, bytes(i % 37), 1000 + i, i)
        if i == 120:
            for f in files:
                f.register_channel("/b", "cdr", 1)
                f.flush()
        assert state()[0] == state()[1], i
        seen.add(state()[0][2])
    assert len(seen) > 5
    for f in files:
        f.finish()
    assert (tmp_path / "BulkFile.mcap").read_bytes() == (tmp_path / "PublicFile.mcap").read_bytes()


def test_simulated_bag_is_the_same_through_the_fallback(tmp_path, monkeypatch):
    """A real run (every sensor stream, markers of varying sizes, clock, ground truth),
    split and compressed: the same files through either path."""
    from vbi_ros.bags.headless import write_bag
    from vbi_ros.sim.simulation import Simulation
    small = str(Path(__file__).resolve().parents[1] / "data" / "small.yaml")
    opts = {"compression": "zstd_fast", "max_bag_size": 150_000, "chunk_size": 40_000,
            "progress": False}
    longer = ["solver.duration=4.0"]
    write_bag(Simulation.load(small, overrides=longer), tmp_path / "bulk" / "bag", **opts)
    monkeypatch.setenv(_mcap_bulk.ENV_SWITCH, "0")
    write_bag(Simulation.load(small, overrides=longer), tmp_path / "public" / "bag", **opts)
    bulk, public = _bag_bytes(tmp_path / "bulk" / "bag"), _bag_bytes(tmp_path / "public" / "bag")
    assert len(bulk) > 3 and list(bulk) == list(public)     # split: several MCAP files
    for name in bulk:
        assert bulk[name] == public[name], name
