"""`vbi-ros simulate`: the headless run to .npz and to a bag."""
import json
from pathlib import Path

import numpy as np
import pytest

from vbi_ros.bags.reader import load
from vbi_ros.cli.main import main

SMALL = str(Path(__file__).resolve().parents[1] / "data" / "small.yaml")


def test_npz_and_bag_hold_the_same_samples(tmp_path, capsys):
    npz, bag = tmp_path / "run.npz", tmp_path / "bag"
    assert main(["simulate", SMALL, "--out", str(npz), "--bag", str(bag), "--quiet"]) == 0
    d = np.load(npz)
    gt = json.loads(str(d["ground_truth_json"]))
    assert gt["cracks"][0]["x"] == 10.0
    # bridge response at the sensor positions and the vehicle DOFs over the whole run
    assert d["x"].tolist() == [10.0]
    n = len(d["t"])
    assert d["deflection"].shape == (n, 1) and d["vehicle/truck1/dofs"].shape == (n, 7)
    assert d["vehicle/truck1/contact_force"].shape == (n, 4)
    # one time base from t = 0 (the initial state) to the end, every solver array on it
    np.testing.assert_allclose(d["t"][:3], [0.0, 0.001, 0.002], atol=1e-15)
    assert n == 1501 and d["t"][-1] == pytest.approx(1.5)
    for key in ("dofs", "dofs_velocity", "dofs_acceleration"):
        assert d[f"vehicle/truck1/{key}"].shape == (n, 7)
    assert d["q"].shape == (n, 3) and d["vehicle/truck1/contact_x"].shape == (n, 4)
    assert list(d["vehicle/truck1/dof_names"])[:2] == ["body_bounce", "body_pitch"]
    # the rates and accelerations are the solver's: Newmark's average-acceleration update
    # y1 = y0 + dt yd0 + dt^2/4 (ydd0 + ydd1), yd1 = yd0 + dt/2 (ydd0 + ydd1) holds row by
    # row while the truck is active (it starts at rest in static equilibrium at t = 0)
    y, yd, ydd = (d[f"vehicle/truck1/{k}"] for k in ("dofs", "dofs_velocity",
                                                      "dofs_acceleration"))
    act = d["vehicle/truck1/active"]
    k = np.flatnonzero(act[:-1] & act[1:])
    dt = float(d["dt"])
    np.testing.assert_allclose(y[k + 1], y[k] + dt * yd[k] + dt**2 / 4 * (ydd[k] + ydd[k + 1]),
                               rtol=0, atol=1e-12 * np.abs(y).max())
    np.testing.assert_allclose(yd[k + 1], yd[k] + dt / 2 * (ydd[k] + ydd[k + 1]),
                               rtol=0, atol=1e-10 * np.abs(yd).max())
    # sensor samples sit on the time base; clean deflection/strain = the solver arrays there
    for sid in ("dsp_mid", "str_mid", "acc_mid"):
        idx = d[f"sensor/{sid}/index"]
        np.testing.assert_allclose(d["t"][idx], d[f"sensor/{sid}/t"], rtol=0, atol=1e-12)
        assert idx[0] == 0
    # (the sensors sum the modes in a fixed order, the npz by matmul: round-off apart)
    np.testing.assert_allclose(d["sensor/dsp_mid/clean"][:, 0],
                               d["deflection"][d["sensor/dsp_mid/index"], 0], rtol=0,
                               atol=1e-12 * np.abs(d["deflection"]).max())
    np.testing.assert_allclose(d["sensor/acc_mid/clean"][:, 0],
                               d["acceleration"][d["sensor/acc_mid/index"], 0],
                               rtol=0, atol=1e-12 * np.abs(d["acceleration"]).max())
    c = 0.6   # bottom fibre of the 1.2 m section
    np.testing.assert_allclose(d["sensor/str_mid/clean"][:, 0],
                               c * d["curvature"][d["sensor/str_mid/index"], 0], rtol=1e-12,
                               atol=1e-12 * np.abs(d["sensor/str_mid/clean"]).max())
    assert bool(d["static_correction"])
    # the bag's strain gauge equals the npz's measured samples (same seed, same chain)
    data = load(bag)
    s = data.sensors("bridge_strain")["str_mid"]
    np.testing.assert_array_equal(s.value, d["sensor/str_mid/measured"][:, 0])
    np.testing.assert_allclose(s.t, d["sensor/str_mid/t"], atol=1e-9)


def test_errors_are_one_line_and_leave_no_output(tmp_path, capsys):
    out = tmp_path / "x.npz"
    assert main(["simulate", SMALL, "--set", "vehicles.0.speed=-3", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"vbi-ros: error: invalid scenario {SMALL}: vehicles[0].speed: must be > 0, "
                   "got -3"]
    assert not out.exists()
    assert main(["simulate", SMALL]) == 2
    assert "nothing to write" in capsys.readouterr().err
    assert main(["simulate", SMALL, "--out", str(tmp_path / "x.txt")]) == 2
    assert ".npz" in capsys.readouterr().err


def test_failed_bag_is_removed(tmp_path, capsys, monkeypatch):
    """A run that fails midway leaves no bag directory that could pass for complete."""
    import vbi_ros.bags.headless as headless
    real = headless.StreamEncoder.encode
    calls = {"n": 0}

    def boom(self, batch):
        calls["n"] += 1
        if calls["n"] == 1:  # the first batch (1.5 s fits in one chunk)
            raise RuntimeError("disk on fire")
        return real(self, batch)

    monkeypatch.setattr(headless.StreamEncoder, "encode", boom)
    bag = tmp_path / "bag"
    assert main(["simulate", SMALL, "--bag", str(bag), "--quiet"]) == 1
    assert "disk on fire" in capsys.readouterr().err
    assert not bag.exists()


@pytest.mark.parametrize("name", ["paper-ex2-3cracks"])
def test_presets_run(tmp_path, name):
    assert main(["simulate", name, "--out", str(tmp_path / "r.npz"), "--quiet",
                 "--set", "solver.duration=0.5"]) == 0


def test_output_into_a_closed_pipe_is_not_an_error():
    import subprocess
    import sys
    p = subprocess.run(f"{sys.executable} -m vbi_ros modes paper-ex3-3cracks --n 20 | head -1",
                       shell=True, capture_output=True, text=True, timeout=60)
    assert p.stdout.strip() and "error" not in p.stderr


def _messages(bag: Path) -> dict[str, list[tuple[int, bytes]]]:
    """Every message of a bag's MCAP files (in file order) per topic: (log time, CDR bytes),
    read by mcap's own reader."""
    import yaml
    from mcap.reader import make_reader
    meta = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    out: dict[str, list] = {}
    for name in meta["relative_file_paths"]:
        with open(bag / name, "rb") as fh:
            for _, channel, message in make_reader(fh).iter_messages(log_time_order=False):
                out.setdefault(channel.topic, []).append((message.log_time, message.data))
    return out


def _chunk_compressions(bag: Path) -> set[str]:
    from mcap.reader import make_reader
    seen = set()
    for f in bag.glob("*.mcap"):
        with open(f, "rb") as fh:
            seen |= {c.compression for c in make_reader(fh).get_summary().chunk_indexes}
    return seen


def test_bag_split_by_size_and_duration_and_compressed_holds_the_same_messages(tmp_path):
    """--max-bag-size / --max-bag-duration / --compression: the same messages as one plain
    file, in files within the limits, zstd chunks."""
    plain, by_size, by_time = tmp_path / "plain", tmp_path / "size", tmp_path / "time"
    assert main(["simulate", SMALL, "--bag", str(plain), "--quiet"]) == 0
    assert main(["simulate", SMALL, "--bag", str(by_size), "--quiet",
                 "--max-bag-size", "150KiB"]) == 0
    assert main(["simulate", SMALL, "--bag", str(by_time), "--quiet", "--compression",
                 "zstd_fast", "--max-bag-duration", "0.4"]) == 0
    ref = _messages(plain)
    assert len(list(plain.glob("*.mcap"))) == 1 and _chunk_compressions(plain) == {""}
    sizes = [f.stat().st_size for f in by_size.glob("*.mcap")]
    assert len(sizes) >= 4 and max(sizes) <= 150 * 1024
    assert _chunk_compressions(by_time) == {"zstd"}
    import yaml
    files = yaml.safe_load((by_time / "metadata.yaml").read_text())[
        "rosbag2_bagfile_information"]["files"]
    assert len(files) == 4                      # 1.5 s of messages in 0.4 s files
    assert all(f["duration"]["nanoseconds"] <= 400_000_000 for f in files)
    for bag in (by_size, by_time):
        got = _messages(bag)
        assert got.keys() == ref.keys()
        for topic in ref:
            assert got[topic] == ref[topic], topic
    assert load(by_time).topics.keys() == load(plain).topics.keys()


@pytest.mark.parametrize("argv,needle", [
    (["--max-bag-size", "lots"], "--max-bag-size 'lots': not a size"),
    (["--max-bag-size", "-5"], "--max-bag-size '-5': not a size"),
    (["--max-bag-size", "3"], "max_bag_size 3 B is too small for this bag"),
    (["--max-bag-duration", "-1"], "--max-bag-duration '-1': not a number of seconds >= 0"),
    (["--max-bag-duration", "nan"], "--max-bag-duration 'nan'"),
    (["--max-bag-duration", "inf"], "--max-bag-duration 'inf'"),
    (["--max-bag-duration", "2s"], "--max-bag-duration '2s'"),
    (["--compression", "gzip"], "--compression 'gzip': not one of none, zstd_fast, zstd_small"),
])
def test_bad_bag_options_are_one_line_and_leave_nothing(tmp_path, capsys, argv, needle):
    bag = tmp_path / "bag"
    assert main(["simulate", SMALL, "--bag", str(bag), "--quiet", *argv]) == 2
    err = capsys.readouterr().err
    assert err.startswith("vbi-ros: error: ") and err.count("\n") == 1 and needle in err, err
    assert not bag.exists()


def test_bag_options_without_a_bag_are_refused(tmp_path, capsys):
    assert main(["simulate", SMALL, "--out", str(tmp_path / "r.npz"),
                 "--max-bag-duration", "5"]) == 2
    err = capsys.readouterr().err
    assert err == "vbi-ros: error: --max-bag-duration applies to a bag: give --bag DIR too\n"
    assert not (tmp_path / "r.npz").exists()


def test_a_killed_split_compressed_run_is_recoverable_up_to_its_last_chunk(tmp_path):
    """SIGKILL a `vbi-ros simulate --bag` run with splitting and zstd mid-way; `vbi-ros bag
    recover` makes a bag whose every topic holds exactly the first messages of the complete
    run's, including all of the finished files'."""
    import os
    import signal
    import subprocess
    import sys
    import time
    args = [SMALL, "--set", "solver.duration=16", "--compression", "zstd_fast",
            "--max-bag-duration", "1.5", "--quiet"]
    killed, ref = tmp_path / "killed", tmp_path / "ref"
    proc = subprocess.Popen([sys.executable, "-m", "vbi_ros", "simulate", *args,
                             "--bag", str(killed)], cwd=tmp_path)
    try:
        t0 = time.monotonic()
        while len(list(killed.glob("*.mcap"))) < 4:    # three files finished, a fourth open
            assert proc.poll() is None, "the run ended before it was killed"
            assert time.monotonic() - t0 < 120
            time.sleep(0.02)
        proc.send_signal(signal.SIGKILL)
        proc.wait(30)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == -signal.SIGKILL
    assert not (killed / "metadata.yaml").exists()          # not passed off as complete
    finished = sorted(killed.glob("*.mcap"), key=lambda p: int(p.stem.rsplit("_", 1)[1]))
    assert main(["bag", "recover", str(killed)]) == 0
    assert main(["simulate", *args, "--bag", str(ref)]) == 0
    got, want = _messages(killed), _messages(ref)
    n_got = sum(len(v) for v in got.values())
    n_want = sum(len(v) for v in want.values())
    assert 0 < n_got < n_want
    for topic, msgs in got.items():
        assert msgs == want[topic][:len(msgs)], topic       # a prefix, bit for bit
    # the finished files' messages are all back: everything up to the last file's start
    import yaml
    meta = yaml.safe_load((killed / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert [f["path"] for f in meta["files"][:3]] == [p.name for p in finished[:3]]
    last_start = max(f["starting_time"]["nanoseconds_since_epoch"] for f in meta["files"])
    for topic, msgs in want.items():
        before = [m for m in msgs if m[0] < last_start]
        assert got.get(topic, [])[:len(before)] == before, topic
    assert os.path.isdir(killed) and load(killed).topics
