"""The streaming bag reader (vbi_ros.bags.bagstream: the monitor, `plot --monitoring`) against
the full reader."""
import numpy as np
import pytest
from synth import accel_bag, modal_response, truth

from vbi_ros.bags import load
from vbi_ros.bags.bagstream import index_bag, iter_chunks, read_strings_topic
from vbi_ros.bags.cdr import LAYOUTS
from vbi_ros.errors import BagError

SAMPLES = "bags/samples"


def _streamed(index, topics):
    got: dict = {}
    for part in iter_chunks(index, topics):
        for name, (dec, f) in part.items():
            got.setdefault(name, []).append(f)
    return {k: {f: np.concatenate([p[f] for p in v]) for f in v[0]} for k, v in got.items()}


@pytest.mark.parametrize("sample", ["ex1_3cracks", "ex3_intact"])
def test_every_fixed_layout_topic_streams_as_the_full_reader_decodes_it(sample):
    from pathlib import Path
    bag_dir = Path(__file__).parents[2] / SAMPLES / sample
    full = load(bag_dir)
    index = index_bag(bag_dir)
    fixed = [n for n, s in full.topics.items() if s.type in LAYOUTS and s.messages is None
             and len(s)]
    assert len(fixed) >= 3, fixed
    got = _streamed(index, fixed)
    assert index.sim_epoch == full.sim_epoch
    assert index.ground_truth == full.ground_truth
    for name in fixed:
        s, g = full.topics[name], got[name]
        assert index.topics[name].count == len(s)
        assert index.topics[name].first_ns == int(s.log_time.min())
        assert index.topics[name].last_ns == int(s.log_time.max())
        np.testing.assert_array_equal(g["log_time"], s.log_time)
        np.testing.assert_array_equal(g["stamp_ns"] / 1e9 - index.sim_epoch, s.t)
        for field, arr in s.fields.items():
            np.testing.assert_array_equal(g[field], arr)


@pytest.mark.parametrize("compression", ["none", "zstd_fast"])
def test_pieces_keep_each_topic_in_time_order_whatever_the_chunks(tmp_path, compression):
    # the synthetic writer puts the ground truth first and the state last: chunks whose time
    # spans overlap across topics
    fs = 50.0
    y = modal_response(fs, 40.0, [2.7, 4.8], [0.01, 0.01], seed=3)
    t = np.arange(len(y)) / fs
    ts = np.arange(0.0, 40.0, 1.0)
    bag = accel_bag(tmp_path / "b", t, y[:, :1].repeat(3, axis=1),
                    truths=[(0.0, truth([2.7])), (20.0, truth([2.6]))],
                    state=(ts, np.zeros(len(ts)), 15.0 + 0 * ts, 1.0 + 0 * ts),
                    compression=compression)
    index = index_bag(bag)
    full = load(bag)
    names = [n for n in full.topics if n.startswith("/vbi/bridge/accel/")] + \
        ["/vbi/ground_truth/state"]
    got = _streamed(index, names)
    for name in names:
        np.testing.assert_array_equal(got[name]["stamp_ns"] / 1e9 - index.sim_epoch,
                                      full.topics[name].t)
        for field, arr in full.topics[name].fields.items():
            np.testing.assert_array_equal(got[name][field], arr)
    texts = read_strings_topic(index, "/vbi/ground_truth")
    assert [x[1] for x in texts] == list(full.topics["/vbi/ground_truth"].messages)
    # a std_msgs/String topic streams in the same pass, as texts in log-time order
    pieces = [p["/vbi/ground_truth"] for p in iter_chunks(index, names + ["/vbi/ground_truth"])
              if "/vbi/ground_truth" in p]
    assert all(dec is None for dec, _ in pieces)
    assert sum((f["text"] for _, f in pieces), []) == [x[1] for x in texts]
    np.testing.assert_array_equal(np.concatenate([f["log_time"] for _, f in pieces]),
                                  full.topics["/vbi/ground_truth"].log_time)


def test_a_variable_layout_topic_or_a_missing_one_is_one_clear_error():
    from pathlib import Path
    bag_dir = Path(__file__).parents[2] / SAMPLES / "ex1_3cracks"
    index = index_bag(bag_dir)
    other = [n for n, t in index.topics.items()
             if t.type not in LAYOUTS and t.type != "std_msgs/msg/String"]
    assert other, index.topics
    with pytest.raises(BagError, match="not a fixed-layout type"):
        list(iter_chunks(index, other[:1]))
    with pytest.raises(BagError, match="no topic /nope"):
        list(iter_chunks(index, ["/nope"]))


def test_a_truncated_bag_is_one_line_naming_the_file(tmp_path, capsys):
    pytest.importorskip("pyoma2")
    from vbi_ros.cli.main import main
    fs = 50.0
    y = modal_response(fs, 10.0, [2.7], [0.01], seed=3)
    bag = accel_bag(tmp_path / "b", np.arange(len(y)) / fs, y.repeat(3, axis=1))
    mcap = next(bag.glob("*.mcap"))
    data = mcap.read_bytes()
    mcap.write_bytes(data[: len(data) // 2])
    assert main(["monitor", str(bag), "--out", str(tmp_path / "o"), "--window", "4",
                 "--step", "2", "--training-windows", "3"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("vbi-ros: error: ") and mcap.name in err[0], err
