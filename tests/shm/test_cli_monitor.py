"""`vbi-ros monitor BAG --out DIR` end to end, and its bad inputs (one line, exit 2)."""
import csv
import json
import subprocess
import sys

import numpy as np
import pytest
from fresh_python import run_python
from outputs import outputs_bag
from synth import accel_bag, modal_response, truth

from vbi_ros.bags import load
from vbi_ros.cli.main import main

OPTS = ["--window", "30", "--step", "15", "--decimate", "1", "--br", "10", "--ordmax", "12",
        "--training-windows", "3"]


@pytest.fixture(scope="module")
def small_bag(tmp_path_factory):
    fs = 50.0
    y = modal_response(fs, 75.0, [2.7, 4.8, 6.4], [0.01, 0.015, 0.02], seed=8)
    t = np.arange(len(y)) / fs
    ts = np.arange(0.0, 75.0, 1.0)
    return accel_bag(tmp_path_factory.mktemp("b") / "in", t, y,
                     truths=[(0.0, truth([2.7, 4.8, 6.4]))],
                     state=(ts, np.zeros(len(ts)), 15.0 + 0.01 * ts, 1.0 + 1e-4 * ts))


def _one_line_error(capsys, *needles):
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert err[0].startswith("vbi-ros: error: "), err[0]
    for n in needles:
        assert n in err[0], err[0]


@pytest.mark.slow
def test_monitor_writes_a_harness_bag_and_a_csv_that_score_reads(small_bag, tmp_path, capsys):
    pytest.importorskip("pyoma2")
    out = tmp_path / "out"
    assert main(["monitor", str(small_bag), "--out", str(out), *OPTS]) == 0
    text = capsys.readouterr().out
    assert "4 windows" in text and "3 training" in text
    bag = load(out / "monitor")
    assert {"/vbi/shm/modes", "/vbi/shm/damage_indicator", "/vbi/shm/alarm",
            "/vbi/ground_truth"} <= set(bag.topics)
    assert len(bag.topics["/vbi/shm/modes"]) == 4
    # the truth's state stream (T, E/E_ref) is carried over, so the bag alone scores
    st_in, st_out = load(small_bag).topics["/vbi/ground_truth/state"], \
        bag.topics["/vbi/ground_truth/state"]
    np.testing.assert_array_equal(st_out.fields["vector"], st_in.fields["vector"])
    np.testing.assert_array_equal(st_out.log_time, st_in.log_time)
    np.testing.assert_allclose(st_out.t, st_in.t, atol=1e-6)
    cfg = json.loads(bag.custom_data["vbi_ros.monitor"])
    assert cfg["config"]["window_s"] == 30.0 and cfg["sensors"] == ["A1", "A2", "A3"]
    rows = list(csv.DictReader(open(out / "monitor.csv")))
    assert [r["state"] for r in rows] == ["training"] * 3 + ["normal"]
    assert float(rows[3]["f0_hz"]) == pytest.approx(2.7, rel=0.02)
    # the indicator topic holds what the CSV says
    ind = bag.topics["/vbi/shm/damage_indicator"]
    assert ind["vector.x"][3] == float(rows[3]["indicator"])
    assert main(["score", str(out / "monitor")]) == 0
    table = capsys.readouterr().out
    assert "(none: the truth is intact throughout)" in table
    assert (out / "monitor_score" / "score.json").is_file()
    # an existing output is refused, not overwritten
    assert main(["monitor", str(small_bag), "--out", str(out), *OPTS]) == 2
    _one_line_error(capsys, "already exists")


@pytest.mark.slow
def test_identifying_in_worker_processes_gives_the_same_results(small_bag, tmp_path, capsys):
    pytest.importorskip("pyoma2")
    outs = []
    for jobs in ("1", "2"):
        out = tmp_path / f"j{jobs}"
        assert main(["monitor", str(small_bag), "--out", str(out), "--jobs", jobs, *OPTS]) == 0
        outs.append((out / "monitor.csv").read_text())
    assert outs[0] == outs[1]
    assert main(["monitor", str(small_bag), "--out", str(tmp_path / "j0"), "--jobs", "0",
                 *OPTS]) == 2
    _one_line_error(capsys, "--jobs 0 must be >= 1")


def test_bag_without_accelerometers(tmp_path, capsys):
    pytest.importorskip("pyoma2")
    bag = outputs_bag(tmp_path / "o", [], [(0.0, truth([1.0]))])
    assert main(["monitor", str(bag), "--out", str(tmp_path / "x")]) == 2
    _one_line_error(capsys, "no bridge accelerometer topics")
    assert not (tmp_path / "x").exists()


def test_window_longer_than_the_data(small_bag, tmp_path, capsys):
    pytest.importorskip("pyoma2")
    assert main(["monitor", str(small_bag), "--out", str(tmp_path / "x"), "--window", "600"]) == 2
    _one_line_error(capsys, "window_s 600 s is longer than the data (75 s of A1)")
    assert main(["monitor", str(small_bag), "--out", str(tmp_path / "x"), *OPTS[:-1], "5"]) == 2
    _one_line_error(capsys, "training needs 5")
    assert main(["monitor", str(small_bag), "--out", str(tmp_path / "x"), "--sensors", "B7",
                 *OPTS]) == 2
    _one_line_error(capsys, "sensor 'B7' is not a bridge accelerometer", "A1, A2, A3")
    assert main(["monitor", str(small_bag), "--out", str(tmp_path / "x"), "--step", "0"]) == 2
    _one_line_error(capsys, "step_s 0 must be > 0")
    assert not (tmp_path / "x").exists()


BLOCK = r"""
import importlib.abc, sys
class Block(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] == "pyoma2":
            raise ImportError("blocked: the [shm] extra is not installed here")
sys.meta_path.insert(0, Block())
from vbi_ros.cli.main import main
sys.exit(main(sys.argv[1:]))
"""


def test_without_the_shm_extra_monitor_says_so_and_score_still_works(small_bag, tmp_path):
    run = subprocess.run([sys.executable, "-c", BLOCK, "monitor", str(small_bag), "--out",
                          str(tmp_path / "x"), *OPTS], capture_output=True, text=True)
    assert run.returncode == 2
    assert run.stderr.strip() == ("vbi-ros: error: modal identification needs pyOMA2, which is "
                                  "not installed: pip install 'vbi_ros[shm]'")
    assert not (tmp_path / "x").exists()
    out = outputs_bag(tmp_path / "o", [{"t_start": 0.0, "t_end": 10.0, "freqs": [2.7],
                                        "level": 0, "state": "normal"}],
                      [(0.0, truth([2.7]))])
    assert "2.7000" in run_python(BLOCK, "score", out)
