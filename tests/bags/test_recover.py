"""Recovery of bags whose writer died: SIGKILLed writer processes, files cut at any byte."""
import json
import mmap
import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.rosbag2 import Reader as RosbagsReader
from vbi_bag_helpers import GROUND_TRUTH, make_bag

from vbi_ros.bags.reader import load, read_bag
from vbi_ros.bags.recover import recover
from vbi_ros.errors import BagError

CHILD = r"""
import json, mmap, sys
import numpy as np
from vbi_ros.bags.cdr import encode_string, encoder_for
from vbi_ros.bags.contract import load_contract
from vbi_ros.bags.writer import BagWriter
out, counter, compression, max_size = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4])
gt = json.loads(sys.argv[5])
fh = open(counter, "r+b")
cnt = mmap.mmap(fh.fileno(), 8)
spec = load_contract().topics["bridge_accel"]
encs = [encoder_for(spec, sensor_id=s) for s in ("A1", "A2")]
w = BagWriter(out, compression=compression, chunk_size=8192, max_bag_size=max_size)
conns = [w.add_topic(spec.name_for(sensor_id=s), spec.type) for s in ("A1", "A2")]
g = w.add_topic("/vbi/ground_truth", "std_msgs/msg/String")
w.write(g, encode_string(json.dumps(gt)), 10**9)
i = 0
while True:  # until killed: message i on topic i % 2 carries value i
    t = 10**9 + i * 1_000_000
    w.write(conns[i % 2], encs[i % 2].encode_one(t, linear_acceleration__z=float(i)), t)
    i += 1
    cnt[:8] = i.to_bytes(8, "little")  # messages write() returned for (page cache survives)
"""


def _run_and_kill(tmp_path, rng, compression, max_size):
    bag = tmp_path / f"killed_{compression}_{max_size}"
    counter = tmp_path / f"count_{compression}_{max_size}"
    counter.write_bytes(bytes(8))
    env = dict(os.environ, PYTHONPATH=str(Path(__file__).resolve().parents[2]))
    proc = subprocess.Popen([sys.executable, "-c", CHILD, str(bag), str(counter), compression,
                             str(max_size), json.dumps(GROUND_TRUTH)], env=env)
    with open(counter, "r+b") as fh:
        cnt = mmap.mmap(fh.fileno(), 8)
        t0 = time.monotonic()
        while int.from_bytes(cnt[:8], "little") == 0:
            assert proc.poll() is None, "writer child died before writing"
            assert time.monotonic() - t0 < 30, "writer child did not start"
            time.sleep(0.01)
        time.sleep(rng.uniform(0.05, 0.6))  # a random moment during writing
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        written = int.from_bytes(cnt[:8], "little")
    return bag, written


@pytest.mark.parametrize("seed,compression,max_size", [
    (1, "none", 0), (2, "zstd_fast", 0), (3, "none", 120_000), (4, "zstd_fast", 120_000),
    (5, "none", 0),
])
def test_sigkilled_writer_is_recovered_losing_at_most_one_chunk(tmp_path, seed, compression,
                                                                max_size):
    bag, written = _run_and_kill(tmp_path, random.Random(seed), compression, max_size)
    assert not (bag / "metadata.yaml").exists()
    with pytest.raises(BagError, match="metadata.yaml: missing.*recover"):
        load(bag)
    names = sorted(p.name for p in bag.glob("*.mcap"))
    report = recover(bag)
    # every file is accounted for: finished split files intact; the one open at the kill
    # rebuilt from its complete chunks, or dropped when none was complete yet (a fresh split
    # file keeps its schemas and channels in its first chunk)
    assert sorted(report.intact + report.rebuilt + report.dropped) == names
    assert len(report.rebuilt + report.dropped) <= 1
    data = load(bag)  # strict read of every file
    a1 = data.sensors("bridge_accel")["A1"].value
    a2 = data.sensors("bridge_accel")["A2"].value
    got = np.sort(np.concatenate([a1, a2]))
    k = got.size
    # message data intact: exactly the first k messages, values 0..k-1, each topic in order
    assert np.array_equal(got, np.arange(k, dtype=float))
    assert np.array_equal(a1, np.arange(0, k, 2, dtype=float)[:a1.size])
    # loss bound: the chunk being filled (8192 B of 347 B records -> at most 24 messages)
    # plus the one message whose write() had not yet returned when the counter was read
    per_chunk = 8192 // 347 + 1
    assert written - per_chunk - 1 <= k <= written + 1
    assert data.ground_truth == GROUND_TRUTH
    # the recovered bag is read by the independent readers too
    with RosbagsReader(bag) as r:
        assert r.message_count == k + 1  # + the ground truth message
    decoded = 0
    for f in data.metadata["relative_file_paths"]:
        with open(bag / f, "rb") as fh:
            reader = make_reader(fh, decoder_factories=[DecoderFactory()])
            assert reader.get_summary() is not None
            decoded += sum(1 for _ in reader.iter_decoded_messages())
    assert decoded == k + 1


def _chunk_ends_and_counts(path):
    """(end offset, messages) of each chunk from the intact file's own summary."""
    with open(path, "rb") as fh:
        summary = make_reader(fh).get_summary()
    out = []
    for ci in summary.chunk_indexes:
        out.append((ci.chunk_start_offset + ci.chunk_length, len(_messages_in_chunk(path, ci))))
    return out


def _messages_in_chunk(path, ci):
    from mcap.data_stream import ReadDataStream
    from mcap.records import Chunk, Message
    from mcap.stream_reader import breakup_chunk
    with open(path, "rb") as fh:
        fh.seek(ci.chunk_start_offset + 9)
        chunk = Chunk.read(ReadDataStream(fh))
    return [r for r in breakup_chunk(chunk) if isinstance(r, Message)]


def test_file_cut_at_any_byte_keeps_exactly_the_complete_chunks(tmp_path):
    src = tmp_path / "src"
    make_bag(src, n=800, chunk_size=6000)
    mcap_file = src / "src_0.mcap"
    full = mcap_file.read_bytes()
    chunks = _chunk_ends_and_counts(mcap_file)
    assert len(chunks) > 5
    rng = random.Random(11)
    cuts = [rng.randrange(200, len(full)) for _ in range(6)] + [chunks[2][0], chunks[2][0] - 1]
    for j, cut in enumerate(cuts):
        bag = tmp_path / f"cut{j}"
        bag.mkdir()
        (bag / f"cut{j}_0.mcap").write_bytes(full[:cut])
        expected = sum(n for end, n in chunks if end <= cut)
        if expected == 0:
            continue
        report = recover(bag, keep_damaged=False)
        assert report.messages == expected, (cut, report.summary())
        assert not list(bag.glob("*.damaged"))
        raw = read_bag(bag)
        assert sum(len(s.messages) for s in raw.scans) == expected


def test_recover_leaves_a_complete_bag_unchanged(sample_bag):
    path, counts, _ = sample_bag
    before = {p.name: p.read_bytes() for p in path.glob("*.mcap")}
    report = recover(path)
    assert report.rebuilt == [] and report.messages == sum(counts.values())
    assert {p.name: p.read_bytes() for p in path.glob("*.mcap")} == before
    assert load(path).ground_truth == GROUND_TRUTH


def test_recover_errors(tmp_path):
    with pytest.raises(BagError, match="not a bag directory"):
        recover(tmp_path / "nope")
    (tmp_path / "empty").mkdir()
    with pytest.raises(BagError, match="no .mcap files"):
        recover(tmp_path / "empty")
    (tmp_path / "junk").mkdir()
    (tmp_path / "junk" / "junk_0.mcap").write_bytes(b"not an mcap file at all")
    with pytest.raises(BagError, match="no recoverable data"):
        recover(tmp_path / "junk")


# -- issue 13 item 5: every CRC-valid chunk, only checked data, never destroy -----------------
def _chunk_oracle(original: Path, damaged: bytes):
    """(messages, chunks) of ``damaged`` that pass their CRC, read with the mcap library at
    the chunk positions of the intact ``original`` (an independent count), and the number of
    chunks the original has."""
    from io import BytesIO

    from mcap.data_stream import ReadDataStream
    from mcap.records import Chunk, Message
    from mcap.stream_reader import breakup_chunk
    with open(original, "rb") as fh:
        summary = make_reader(fh).get_summary()
    ok_msgs, ok_chunks = 0, 0
    for ci in summary.chunk_indexes:
        body = damaged[ci.chunk_start_offset + 9:ci.chunk_start_offset + ci.chunk_length]
        try:
            chunk = Chunk.read(ReadDataStream(BytesIO(body)))
            if chunk.uncompressed_crc == 0:
                continue
            recs = breakup_chunk(chunk, validate_crc=True)
        except Exception:  # noqa: BLE001 - a damaged chunk
            continue
        ok_chunks += 1
        ok_msgs += sum(isinstance(r, Message) for r in recs)
    return ok_msgs, ok_chunks, len(summary.chunk_indexes)


@pytest.mark.parametrize("seed", range(8))
def test_random_bit_flips_keep_every_crc_valid_chunk(tmp_path, seed):
    """Bits flipped at random (seeded) positions of a multi-chunk file: recovery keeps
    exactly the messages of the chunks that still pass their CRC (counted independently
    with the mcap library), whatever else the flips hit (headers, indexes, summary)."""
    rng = random.Random(100 + seed)
    src = tmp_path / "src"
    make_bag(src, n=1500, chunk_size=6000, compression="zstd_fast" if seed % 2 else "none")
    original = src / "src_0.mcap"
    data = bytearray(original.read_bytes())
    n_flips = rng.choice([1, 2, 3, 5])
    # the first chunk holds the channel definitions; flips there and in the summary are
    # allowed too except that both at once would (rightly) orphan every message
    with open(original, "rb") as fh:
        summary = make_reader(fh).get_summary()
    first = summary.chunk_indexes[0]
    summary_start = summary.chunk_indexes[-1].chunk_start_offset + summary.chunk_indexes[-1].chunk_length
    positions = [rng.randrange(8, len(data) - 8) for _ in range(n_flips)]
    if any(first.chunk_start_offset <= p < first.chunk_start_offset + first.chunk_length
           for p in positions):
        positions = [p for p in positions if p < summary_start]
    for p in positions:
        data[p] ^= 1 << rng.randrange(8)
    truncate = seed % 4 == 3      # also cut off the end (a killed writer): no summary
    if truncate:
        data = data[:summary_start - rng.randrange(0, 3000)]
    bag = tmp_path / "bag"
    bag.mkdir()
    (bag / "bag_0.mcap").write_bytes(bytes(data))
    expected, ok_chunks, n_chunks = _chunk_oracle(original, bytes(data))
    assert n_chunks > 10
    if expected == 0:
        with pytest.raises(BagError, match="no recoverable data"):
            recover(bag)
        return
    report = recover(bag)
    f = report.files[0]
    assert report.messages == expected, report.summary()
    assert f.kept_chunks == ok_chunks
    raw = read_bag(bag)           # strict: a valid bag
    assert sum(len(s.messages) for s in raw.scans) == expected
    # the kept messages are byte-identical to the original's in those chunks
    orig = {(m.channel_id, m.sequence): bytes(m.data) for m in scan_all(original)}
    ids = _orig_channels(original)
    for m in raw.scans[0].messages:
        topic = raw.scans[0].channels[m.channel_id].topic
        assert orig[(ids[topic], m.sequence)] == bytes(m.data)
    # the damaged original is kept, never overwritten
    assert (bag / "bag_0.mcap.damaged").read_bytes() == bytes(data)


def scan_all(path):
    with open(path, "rb") as fh:
        return [m for _, _, m in make_reader(fh).iter_messages()]


def _orig_channels(path):
    with open(path, "rb") as fh:
        chans = make_reader(fh).get_summary().channels
    return {c.topic: c.id for c in chans.values()}


def test_one_flipped_bit_in_the_first_chunk_costs_that_chunk_only(tmp_path):
    """The issue's case: one bit in chunk 1 of a complete file; the summary still holds the
    schemas and channels, so every other chunk is recovered."""
    src = tmp_path / "src"
    make_bag(src, n=1500, chunk_size=6000)
    original = src / "src_0.mcap"
    data = bytearray(original.read_bytes())
    with open(original, "rb") as fh:
        first = make_reader(fh).get_summary().chunk_indexes[0]
    data[first.chunk_start_offset + first.chunk_length // 2] ^= 0x10
    bag = tmp_path / "bag"
    bag.mkdir()
    (bag / "bag_0.mcap").write_bytes(bytes(data))
    expected, ok, n = _chunk_oracle(original, bytes(data))
    assert ok == n - 1 and expected > 0
    report = recover(bag)
    assert report.messages == expected
    text = report.summary()
    assert "rebuilt bag_0.mcap" in text and "1 chunk(s) failing their CRC" in text
    assert "lost" in text and f"of {expected + (sum(1 for _ in scan_all(original)) - expected)}" in text


def test_good_metadata_yaml_is_kept_over_a_corrupt_metadata_record(tmp_path):
    """A bag with a valid metadata.yaml and a file whose (unchecked) vbi_ros metadata record
    was altered: the ground truth stays the metadata.yaml's, and the old one is backed up."""
    src = tmp_path / "b"
    make_bag(src, n=800, chunk_size=6000)
    f = src / "b_0.mcap"
    data = bytearray(f.read_bytes())
    key = b'"depth": 0.2'
    pos = data.find(key)            # inside the vbi_ros metadata record (outside chunks)
    assert pos > 0
    data[pos + 10] = ord("9")       # depth 0.2 -> 0.9 in the record's copy only
    with open(f, "rb") as fh:
        first = make_reader(fh).get_summary().chunk_indexes[1]
    data[first.chunk_start_offset + 200] ^= 1   # and damage a chunk so recovery runs
    f.write_bytes(bytes(data))
    before = (src / "metadata.yaml").read_text()
    report = recover(src)
    assert report.rebuilt == ["b_0.mcap"]
    assert load(src).ground_truth == GROUND_TRUTH
    assert (src / "metadata.yaml.orig").read_text() == before
    assert "existing metadata.yaml" in report.summary()


def test_ground_truth_comes_from_the_checked_message_not_the_unchecked_record(tmp_path):
    """No metadata.yaml (killed writer) and a corrupted metadata record: the ground truth is
    the CRC-checked /vbi/ground_truth message's."""
    src = tmp_path / "b"
    make_bag(src, n=800, chunk_size=6000)
    (src / "metadata.yaml").unlink()
    f = src / "b_0.mcap"
    data = bytearray(f.read_bytes())
    pos = data.find(b'"depth": 0.2')
    data[pos + 10] = ord("9")
    f.write_bytes(bytes(data[:len(data) - 2000]))   # cut: no summary
    recover(src)
    assert load(src).ground_truth == GROUND_TRUTH


def test_stray_mcap_files_are_not_merged(tmp_path):
    src = tmp_path / "b"
    make_bag(src, n=400)
    (src / "metadata.yaml").unlink()
    other = tmp_path / "other"
    gt2 = dict(GROUND_TRUTH, cracks=[])
    from vbi_bag_helpers import make_bag as mk
    mk(other, n=100)
    stray = src / "downloaded.mcap"
    stray.write_bytes((other / "other_0.mcap").read_bytes())
    report = recover(src)
    assert report.ignored == ["downloaded.mcap"] and "left as is" in report.summary()
    assert stray.exists()
    raw = read_bag(src)
    assert raw.metadata["relative_file_paths"] == ["b_0.mcap"]
    assert sum(len(s.messages) for s in raw.scans) == raw.metadata["message_count"]
    assert load(src).ground_truth == GROUND_TRUTH != gt2


def test_bag_being_written_is_refused_and_a_stale_lock_is_taken_over(tmp_path):
    """A live writer (another process) holds the bag's lock: recover refuses and changes
    nothing; after the writer is SIGKILLed the stale lock is detected and recovery runs."""
    counter = tmp_path / "count"
    counter.write_bytes(bytes(8))
    out = tmp_path / "live"
    env = dict(os.environ, PYTHONPATH=str(Path(__file__).resolve().parents[2]))
    proc = subprocess.Popen([sys.executable, "-c", CHILD, str(out), str(counter), "none", "0",
                             json.dumps(GROUND_TRUTH)], env=env)
    try:
        with open(counter, "r+b") as fh:
            cnt = mmap.mmap(fh.fileno(), 8)
            t0 = time.monotonic()
            while int.from_bytes(cnt[:8], "little") < 500:
                assert proc.poll() is None and time.monotonic() - t0 < 30
                time.sleep(0.01)
        listing = sorted(p.name for p in out.iterdir())
        with pytest.raises(BagError, match=rf"being written \(pid {proc.pid}\)"):
            recover(out)
        assert sorted(p.name for p in out.iterdir()) == listing   # nothing renamed
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    report = recover(out)
    assert report.messages > 0 and report.rebuilt == ["live_0.mcap"]
    assert not (out / ".vbi_ros_writer.lock").exists()
    read_bag(out)


def test_second_recover_never_overwrites_the_first_damaged_original(tmp_path):
    src = tmp_path / "b"
    make_bag(src, n=800, chunk_size=6000)
    (src / "metadata.yaml").unlink()
    f = src / "b_0.mcap"
    cut1 = f.read_bytes()[:-3000]
    f.write_bytes(cut1)
    recover(src)
    assert (src / "b_0.mcap.damaged").read_bytes() == cut1
    # damage the recovered file again and recover once more
    cut2 = f.read_bytes()[:-1500]
    f.write_bytes(cut2)
    recover(src)
    assert (src / "b_0.mcap.damaged").read_bytes() == cut1
    assert (src / "b_0.mcap.damaged.1").read_bytes() == cut2
    assert (src / "metadata.yaml.orig").is_file()
    read_bag(src)


def test_unreadable_file_is_left_alone_and_corrupt_header_is_not_intact(tmp_path):
    src = tmp_path / "b"
    make_bag(src, n=800, chunk_size=6000, max_bag_size=60_000)
    names = sorted(p.name for p in src.glob("*.mcap"))
    assert len(names) >= 3
    # file 0: header magic damaged (the rest intact) -> rebuilt, not "intact"
    f0 = src / names[0]
    d0 = bytearray(f0.read_bytes())
    d0[1] ^= 0xFF
    f0.write_bytes(bytes(d0))
    # file 1: not a regular file (cannot be read as a file) -> reported, left as is
    f1 = src / names[1]
    keep = f1.read_bytes()
    f1.unlink()
    f1.mkdir()
    report = recover(src)
    by = {r.name: r for r in report.files}
    assert by[names[0]].status == "rebuilt" and "header" in by[names[0]].why
    assert by[names[1]].status == "unreadable" and f1.is_dir()
    assert by[names[2]].status == "intact"
    assert "unreadable" in report.summary()
    raw = read_bag(src)
    assert names[1] not in raw.metadata["relative_file_paths"]
    assert keep  # (the original bytes were a valid file; it is simply not readable now)


def test_bag_info_reports_the_recovery(tmp_path):
    from vbi_ros.bags.info import format_info
    src = tmp_path / "b"
    make_bag(src, n=800, chunk_size=6000)
    f = src / "b_0.mcap"
    data = bytearray(f.read_bytes())
    with open(f, "rb") as fh:
        ci = make_reader(fh).get_summary().chunk_indexes[2]
    data[ci.chunk_start_offset + 100] ^= 4
    f.write_bytes(bytes(data))
    recover(src)
    text = format_info(src)
    assert "Recovered:         b_0.mcap: rebuilt" in text and "1 bad chunk(s)" in text


def test_fifo_and_symlink_files_are_refused_without_blocking(tmp_path):
    """bag recover reads its files through bags/files.py: a FIFO named like a bag file is
    refused at once (a plain open would block forever), a symlink is not followed."""
    src = tmp_path / "b"
    make_bag(src, n=800, chunk_size=6000, max_bag_size=60_000)
    names = sorted(p.name for p in src.glob("*.mcap"))
    assert len(names) >= 3
    elsewhere = tmp_path / "elsewhere.mcap"
    (src / names[1]).rename(elsewhere)
    os.mkfifo(src / names[1])
    (src / names[2]).unlink()
    (src / names[2]).symlink_to(elsewhere)
    (src / "metadata.yaml").unlink()
    report = recover(src)
    by = {r.name: r for r in report.files}
    assert by[names[1]].status == "unreadable" and "FIFO" in by[names[1]].why
    assert by[names[2]].status == "unreadable" and "symbolic link" in by[names[2]].why
    assert by[names[0]].status == "intact"
    assert elsewhere.read_bytes()[:8] == b"\x89MCAP0\r\n"   # the link's target untouched
