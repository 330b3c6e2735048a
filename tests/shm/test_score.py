"""`vbi-ros score` on synthetic outputs bags whose errors are known by construction, with a
ground-truth timeline (intact -> cracked -> crack grown) as issue 15 will publish it."""
import json

import numpy as np
import pytest
from outputs import outputs_bag
from synth import truth

from vbi_ros.bags import load
from vbi_ros.cli.main import main
from vbi_ros.shm.messages import read_outputs
from vbi_ros.shm.score import match_truth, score
from vbi_ros.shm.truth import TruthTimeline

F0 = [2.0, 5.0, 9.0, 14.0]           # intact
F1 = [1.9, 4.9, 9.0, 14.0]           # crack at x = 30 m (from t = 1000 s)
F2 = [1.8, 4.8, 8.9, 14.0]           # the crack deeper (from t = 2000 s)
BIAS = np.array([0.01, -0.02, 0.03])             # per mode, Hz
SWING = np.array([0.004, 0.006, 0.0])            # +/- alternately per window, Hz
T_ON, T_GROW, WIN, STEP = 1000.0, 2000.0, 200.0, 100.0
OK, ERROR, STALE = 0, 2, 3


def _timeline():
    return [(0.0, truth(F0)),
            (T_ON, truth(F1, cracks=[30.0], damage_state=1)),
            (T_GROW, truth(F2, cracks=[30.0], damage_state=2))]


def _windows(alarm_at=(600.0, 700.0), detect_at=1300.0, location=33.0):
    """Windows ending every 100 s from 200 to 3000 s; identified = truth + BIAS +- SWING for
    modes 1-3 (mode 3 missing in every 4th window), a spurious 20 Hz mode, no mode 4;
    training until 400 s; a false alarm at 600-700 s; the onset detected at ``detect_at``
    with a location estimate; the alarm then stays on."""
    wins = []
    for k, t_end in enumerate(np.arange(WIN, 3000.0 + 1, STEP)):
        t_start = t_end - WIN
        ft = np.array(F0 if t_start < T_ON else F1 if t_start < T_GROW else F2)[:3]
        f = ft + BIAS + SWING * (-1) ** k
        freqs = [f[0], f[1], 20.0] + ([f[2]] if k % 4 else [])
        if t_end <= 400:
            level, state = STALE, "training"
        elif t_end in alarm_at or (detect_at is not None and t_end >= detect_at):
            level, state = ERROR, "alarm"
        else:
            level, state = OK, "normal"
        w = {"t_start": float(t_start), "t_end": float(t_end), "freqs": freqs,
             "level": level, "state": state}
        if detect_at is not None and t_end >= detect_at and location is not None:
            w["location"] = location
        wins.append(w)
    return wins


def _expected_frequency_errors(wins):
    """The errors as constructed, over windows not straddling a change."""
    per_mode = {0: [], 1: [], 2: []}
    for k, w in enumerate(wins):
        if w["t_start"] < T_ON < w["t_end"] or w["t_start"] < T_GROW < w["t_end"]:
            continue
        for i in range(3):
            if i == 2 and k % 4 == 0:
                continue
            per_mode[i].append(BIAS[i] + SWING[i] * (-1) ** k)
    return {i: np.array(e) for i, e in per_mode.items()}


@pytest.fixture(scope="module")
def scored(tmp_path_factory):
    path = outputs_bag(tmp_path_factory.mktemp("o") / "out", _windows(), _timeline())
    bag = load(path)
    return score(read_outputs(bag), TruthTimeline.from_bag(bag)), _windows()


def test_outputs_read_back_as_written(tmp_path):
    wins = _windows()
    for k, w in enumerate(wins):
        w["indicator"], w["threshold"] = 0.5 * k, 7.0
    bag = load(outputs_bag(tmp_path / "out", wins, _timeline()))
    out = read_outputs(bag)
    np.testing.assert_array_equal(out.indicator, 0.5 * np.arange(len(wins)))
    np.testing.assert_array_equal(out.threshold, 7.0)
    np.testing.assert_array_equal(out.indicator_t, [w["t_end"] for w in wins])
    assert [a.level for a in out.alarms] == [w["level"] for w in wins]
    assert out.modes[5].t_start == wins[5]["t_start"]
    np.testing.assert_array_equal(out.modes[5].frequencies, sorted(wins[5]["freqs"]))


def test_frequency_errors_are_the_constructed_ones(scored):
    sc, wins = scored
    exp = _expected_frequency_errors(wins)
    assert [m.mode for m in sc.modes] == [1, 2, 3]      # mode 4 never identified: not listed
    n_scored = sum(1 for w in wins if not (w["t_start"] < T_ON < w["t_end"]
                                           or w["t_start"] < T_GROW < w["t_end"]))
    assert n_scored == len(wins) - 2
    for i, m in enumerate(sc.modes):
        e = exp[i]
        assert m.windows == n_scored and m.found == len(e)
        assert m.bias_hz == pytest.approx(e.mean(), abs=1e-12)
        assert m.rms_hz == pytest.approx(np.sqrt(np.mean(e ** 2)), abs=1e-12)
        assert m.max_abs_hz == pytest.approx(np.max(np.abs(e)), abs=1e-12)
    assert sc.modes[2].found_rate == pytest.approx(len(exp[2]) / n_scored)


def test_detection_delay_false_alarms_and_location_are_the_constructed_ones(scored):
    sc, _ = scored
    first, grow = sc.onsets
    assert (first.t, first.status, first.delay_s, first.alarm_t) == \
        (T_ON, "detected", 300.0, 1300.0)
    assert first.location_error_m == pytest.approx(3.0)
    assert grow.t == T_GROW and grow.status == "already_in_alarm" and grow.delay_s is None
    # one false alarm (raised at 600 s) in the intact monitored time 500 .. 1000 s
    assert sc.false_alarms == 1 and sc.intact_monitored_s == 500.0
    assert sc.false_alarms_per_day == pytest.approx(86400.0 / 500.0)
    assert sc.missed_detections == 0 and sc.location_error_m == pytest.approx(3.0)


def test_a_missed_onset_and_a_clean_intact_period(tmp_path):
    path = outputs_bag(tmp_path / "out", _windows(alarm_at=(), detect_at=None), _timeline())
    bag = load(path)
    sc = score(read_outputs(bag), TruthTimeline.from_bag(bag))
    assert [o.status for o in sc.onsets] == ["missed", "missed"]
    assert sc.missed_detections == 2 and sc.false_alarms == 0
    assert sc.false_alarms_per_day == 0.0 and sc.location_error_m is None


def test_growth_detected_separately_after_the_alarm_cleared(tmp_path):
    wins = _windows(detect_at=None)
    for w in wins:
        if 1300 <= w["t_end"] <= 1500 or w["t_end"] >= 2400:
            w["level"], w["state"] = ERROR, "alarm"
    path = outputs_bag(tmp_path / "out", wins, _timeline())
    bag = load(path)
    sc = score(read_outputs(bag), TruthTimeline.from_bag(bag))
    assert [(o.status, o.delay_s) for o in sc.onsets] == [("detected", 300.0),
                                                         ("detected", 400.0)]


def _e_ratio(t):
    """A known stiffness-ratio stream: E/E_ref held over 10 s blocks, +-2 % over 1500 s."""
    return 1.0 + 0.02 * np.sin(2 * np.pi * (np.floor(t / 10.0) * 10.0) / 1500.0)


def test_truth_frequencies_follow_temperature_through_the_e_ratio(tmp_path):
    """Identified = (state frequency x mean sqrt(E/E_ref) over the window) + BIAS: the score
    must return exactly BIAS, i.e. a truth that follows temperature as well as damage."""
    t_state = np.arange(0.0, 3000.0, 1.0)                    # truth_rate 1 Hz
    idx = np.where(t_state < T_ON, 0, np.where(t_state < T_GROW, 1, 2))
    r = _e_ratio(t_state)
    wins = _windows(alarm_at=(), detect_at=None)
    exp, e_flat = {0: [], 1: [], 2: []}, []
    for k, w in enumerate(wins):
        inside = (t_state >= w["t_start"]) & (t_state < w["t_end"])
        scale = np.mean(np.sqrt(r[inside]))                  # by construction, independently
        ft = np.array(F0 if w["t_start"] < T_ON else F1 if w["t_start"] < T_GROW else F2)[:3]
        f = ft * scale + BIAS
        w["freqs"] = list(f)
        if not (w["t_start"] < T_ON < w["t_end"] or w["t_start"] < T_GROW < w["t_end"]):
            for i in range(3):
                exp[i].append(BIAS[i])
            e_flat.append(ft[0] * (scale - 1.0) + BIAS[0])   # against the T_ref truth
    path = outputs_bag(tmp_path / "out", wins, _timeline(),
                       state=(t_state, idx, 20.0 - 500.0 * (r - 1.0), r))
    bag = load(path)
    tl = TruthTimeline.from_bag(bag)
    assert len(tl.ratio) == len(t_state)
    sc = score(read_outputs(bag), tl)
    assert [m.mode for m in sc.modes] == [1, 2, 3]
    for i, m in enumerate(sc.modes):
        assert m.found == len(exp[i])
        assert m.bias_hz == pytest.approx(BIAS[i], abs=1e-12)
        assert m.rms_hz == pytest.approx(abs(BIAS[i]), abs=1e-12)
        assert m.max_abs_hz == pytest.approx(abs(BIAS[i]), abs=1e-12)
    # without the state stream the same outputs carry the temperature effect as error
    sc0 = score(read_outputs(bag), TruthTimeline(tl.states))
    assert sc0.modes[0].rms_hz == pytest.approx(np.sqrt(np.mean(np.square(e_flat))), abs=1e-12)
    assert sc0.modes[0].rms_hz > 1.5 * abs(BIAS[0])


def test_window_scale_is_the_mean_sqrt_ratio_or_the_nearest_sample():
    tl = TruthTimeline.from_dicts([(0.0, truth(F0))],
                                  e_ratio=(np.array([0.0, 10.0, 20.0]),
                                           np.array([1.0, 1.21, 0.81])))
    assert tl.scale_over(0.0, 20.0) == pytest.approx((1.0 + 1.1) / 2)
    assert tl.scale_over(12.0, 14.0) == pytest.approx(1.1)      # no sample: nearest the middle
    np.testing.assert_allclose(tl.frequencies_over(15.0, 100.0), np.array(F0) * 0.9)
    assert TruthTimeline.from_dicts([(0.0, truth(F0))]).scale_over(0.0, 1.0) == 1.0


def test_effective_time_key_overrides_the_log_time():
    tl = TruthTimeline.from_dicts([(0.0, truth(F0)),
                                   (5.0, truth(F1, cracks=[30.0], t_effective_s=1000.0))])
    assert [o.t for o in tl.onsets()] == [1000.0]
    assert tl.at(999.0).damaged is False and tl.at(1000.0).damaged is True


def test_todays_single_state_damaged_run(tmp_path):
    """One latched ground truth, damaged from the start: the onset is the start of the
    record, noted as such."""
    wins = _windows(alarm_at=(), detect_at=None)
    path = outputs_bag(tmp_path / "out", wins, [(0.0, truth(F1, cracks=[30.0]))])
    bag = load(path)
    sc = score(read_outputs(bag), TruthTimeline.from_bag(bag))
    assert len(sc.onsets) == 1 and sc.onsets[0].t is None
    assert sc.onsets[0].status == "before_training" and sc.missed_detections == 0
    assert sc.intact_monitored_s == 0.0
    assert sc.false_alarms_per_day is None and any("start of the record" in n for n in sc.notes)


def test_match_truth_takes_the_nearest_within_the_gate_and_nearer_than_neighbours():
    truth_f = np.array([2.0, 2.1, 5.0])
    got = match_truth(np.array([2.04, 2.09, 5.3, 9.0]), truth_f, 0.05)
    # 2.04 is nearer 2.0 than 2.1; 2.09 -> 2.1; 5.3 is outside 5 % of 5.0
    assert got[0] == 2.04 and got[1] == 2.09 and np.isnan(got[2])


def test_cli_prints_the_table_and_writes_json_and_figure(tmp_path, capsys):
    sim = outputs_bag(tmp_path / "sim", [], _timeline())
    out = outputs_bag(tmp_path / "out", _windows())            # outputs without truth
    assert main(["score", str(out), "--truth", str(sim), "--out", str(tmp_path / "s")]) == 0
    text = capsys.readouterr().out
    assert "delay 300.0 s" in text and "location error 3.00 m" in text
    data = json.loads((tmp_path / "s" / "score.json").read_text())
    assert data["false_alarms"] == 1 and data["onsets"][0]["delay_s"] == 300.0
    assert (tmp_path / "s" / "score.png").stat().st_size > 10_000


def test_bag_without_harness_topics_is_one_line_exit_2(tmp_path, capsys):
    sim = outputs_bag(tmp_path / "sim", [], _timeline())
    # an outputs_bag with no windows still registers the topics: use a bag with only truth
    from synth import accel_bag
    bare = accel_bag(tmp_path / "bare", np.arange(10) / 10.0, np.zeros((10, 3)),
                     truths=[(0.0, truth(F0))])
    assert main(["score", str(bare)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "no SHM harness topics" in err[0] and err[0].startswith("vbi-ros: error:")
    out = outputs_bag(tmp_path / "o2", _windows())
    assert main(["score", str(out)]) == 2                      # no truth anywhere
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "no ground truth" in err[0]
    del sim
