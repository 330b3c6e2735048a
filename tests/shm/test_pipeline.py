"""The reference pipeline (pyOMA2) on streams with known modes: synthetic modal responses
and a vbi_ros simulation's free vibration."""
import numpy as np
import pytest
from synth import SHAPES, accel_bag, modal_response, truth

from vbi_ros.shm.config import MonitorConfig
from vbi_ros.shm.identify import identify, mac
from vbi_ros.shm.pipeline import ALARM, NORMAL, TRAINING, MonitorPipeline

pytest.importorskip("pyoma2")
pytestmark = pytest.mark.slow

F = [2.7, 4.8, 6.4]
Z = [0.01, 0.015, 0.02]
FS = 50.0


def test_identify_recovers_synthetic_modes():
    """One 120 s window, white-noise-driven modes at exactly 2.7, 4.8, 6.4 Hz. Tolerance:
    the standard error of a frequency estimated from T seconds of a mode with damping zeta
    is about f sqrt(zeta / (2 pi f T)) (Gersch 1974): 0.3 % at 2.7 Hz; 1.5 % is ~5 sigma."""
    y = modal_response(FS, 120.0, F, Z, seed=11)
    modes = identify(y, FS, MonitorConfig(window_s=120, step_s=60, decimate=1, br=15,
                                          ordmax=20))
    for f, z, k in zip(F, Z, range(3)):
        m = min(modes, key=lambda m: abs(m.frequency_hz - f))
        assert m.frequency_hz == pytest.approx(f, rel=0.015)
        assert m.damping_ratio == pytest.approx(z, rel=0.6)
        assert mac(m.shape, SHAPES[:, k]) > 0.98


@pytest.fixture(scope="module")
def shifted(tmp_path_factory):
    """11 min at 50 Hz: intact, then from 420 s the first mode 5 % lower (a synthetic
    frequency shift of the size a crack gives), in a bag with the matching ground-truth
    timeline; windows of 60 s every 30 s, 10 to train."""
    n = int(FS * 660)
    t = np.arange(n) / FS
    scale = np.ones((n, 3))
    scale[t >= 420.0, 0] = 0.95
    y = modal_response(FS, 660.0, F, Z, seed=5, scale=scale)
    bag = accel_bag(tmp_path_factory.mktemp("shift") / "in", t, y, truths=[
        (0.0, truth(F)), (420.0, truth([0.95 * F[0], F[1], F[2]], cracks=[30.0]))])
    cfg = MonitorConfig(window_s=60, step_s=30, decimate=1, br=12, ordmax=16,
                        training_windows=10, alarm_after=2, clear_after=2)
    from vbi_ros.shm.bagrun import monitor_bag
    run = monitor_bag(bag, cfg)
    return t, y, cfg, run.results, run


def test_no_alarm_on_intact_data_and_alarm_after_the_shift(shifted):
    _, _, cfg, res, _ = shifted
    assert [r.t_end for r in res] == [60.0 + 30 * k for k in range(21)]
    assert [r.state for r in res[:10]] == [TRAINING] * 10
    intact = [r for r in res[10:] if r.t_end <= 420.0]
    after = [r for r in res if r.t_start >= 420.0]
    assert intact and all(r.state == NORMAL and not r.exceeded for r in intact)
    assert all(r.exceeded for r in after)
    first_alarm = next(r for r in res if r.state == ALARM)
    # fully shifted windows from 480 s; two exceedances in a row raise it
    assert first_alarm.t_end <= 480.0 + cfg.step_s and first_alarm.alarm_since == first_alarm.t_end
    assert all(r.state == ALARM for r in after[1:])
    # the first track follows the shift to 0.95 x 2.7 Hz
    f1 = np.array([r.track_frequencies[0] for r in after])
    assert np.nanmean(f1) == pytest.approx(0.95 * 2.7, rel=0.01)


def test_rescoring_the_published_modes_gives_the_run_s_results(shifted, tmp_path):
    """The /vbi/shm/modes of a run (written and read back as JSON) fed to
    process_identified reproduce every state, indicator and threshold of the run: the stages
    after identification need nothing else (exact: JSON keeps every bit of a float)."""
    import json

    from vbi_ros.bags import load
    from vbi_ros.shm.bagrun import write_outputs
    from vbi_ros.shm.messages import identified_window
    _, _, cfg, res, run = shifted
    write_outputs(run, tmp_path / "out")
    msgs = load(tmp_path / "out" / "monitor").topics["/vbi/shm/modes"].messages
    again = MonitorPipeline(run.sensors, cfg)
    got = [again.process_identified(k, *identified_window(json.loads(m)))
           for k, m in enumerate(msgs)]
    assert all(np.isfinite(r.vibration) for r in res)
    for a, b in zip(res, got, strict=True):
        assert (a.t_end, a.state, a.dof) == (b.t_end, b.state, b.dof)
        np.testing.assert_array_equal([a.indicator, a.threshold, a.vibration],
                                      [b.indicator, b.threshold, b.vibration])


def test_results_do_not_depend_on_the_chunking(shifted):
    t, y, cfg, res, _ = shifted
    sel = t < 240.0 + 1e-9                       # the first 7 windows: enough to compare
    import dataclasses
    cfg = dataclasses.replace(cfg, training_windows=4)
    whole = MonitorPipeline(["A1", "A2", "A3"], cfg)
    a = []
    for k, s in enumerate(whole.sensors):
        a += whole.push(s, t[sel], y[sel, k])
    parts = MonitorPipeline(["A1", "A2", "A3"], cfg)
    b = []
    edges = np.r_[0, np.random.default_rng(4).integers(1, sel.sum(), 25), sel.sum()]
    edges.sort()
    for lo, hi in zip(edges[:-1], edges[1:]):
        for k, s in enumerate(parts.sensors):
            b += parts.push(s, t[lo:hi], y[lo:hi, k])
    assert len(a) == len(b) == 7
    for ra, rb in zip(a, b):
        # repr: exact floats, and NaN (training) compares equal to NaN
        assert repr(dataclasses.replace(ra, wall_s=0.0)) == repr(dataclasses.replace(rb, wall_s=0.0))


def test_score_of_the_shifted_run(shifted, tmp_path):
    """The whole harness: monitor's outputs bag scored against the bag's ground-truth
    timeline: the onset at 420 s is detected once the first fully shifted window (ending
    at 480 s) and the next have exceeded: delay <= 90 s; no false alarm before."""
    from vbi_ros.bags import load
    from vbi_ros.shm.bagrun import write_outputs
    from vbi_ros.shm.messages import read_outputs
    from vbi_ros.shm.score import score
    from vbi_ros.shm.truth import TruthTimeline
    run = shifted[4]
    write_outputs(run, tmp_path / "out")
    bag = load(tmp_path / "out" / "monitor")
    sc = score(read_outputs(bag), TruthTimeline.from_bag(bag))
    (onset,) = sc.onsets
    assert onset.t == 420.0 and onset.status == "detected" and 0 < onset.delay_s <= 90.0
    assert sc.false_alarms == 0 and sc.intact_monitored_s == 420.0 - 360.0   # first monitored window ends at 360 s
    assert [m.mode for m in sc.modes] == [1, 2, 3]
    assert all(m.rms_rel < 0.01 and m.found_rate > 0.9 for m in sc.modes)


@pytest.fixture(scope="module")
def free_vibration_bag(tmp_path_factory):
    """paper-ex3-3cracks, the truck crossing then 20 s of free vibration, 0.5 % modal
    damping (the preset is undamped), accelerometers at 200 Hz."""
    from vbi_ros.bags.headless import write_bag
    from vbi_ros.sim.simulation import Simulation
    sim = Simulation.load("paper-ex3-3cracks", overrides=[
        "solver.duration.after_last_vehicle=20", "bridge.damping=0.005"])
    path = tmp_path_factory.mktemp("sim") / "ex3"
    write_bag(sim, path, markers=False)
    return path, sim.ground_truth(), float(sim.scenario.solver.dt)


def test_monitor_on_a_simulated_free_vibration_recovers_the_damaged_frequencies(
        free_vibration_bag):
    """Independent answer: the ground truth's damaged frequencies (exact member solution).
    The simulation integrates with Newmark's average acceleration, whose discrete frequency
    is atan(pi f dt) / (pi dt) (period elongation (2 pi f dt)^2 / 12: 1e-3 at 16 Hz with
    dt = 1 ms); identified vs that within 1e-4, vs the exact ones within 1.5e-3."""
    from vbi_ros.shm.bagrun import monitor_bag
    path, gt, dt = free_vibration_bag
    cfg = MonitorConfig(window_s=10, step_s=2, decimate=4, br=20, ordmax=20, fmax_hz=20,
                        training_windows=3)
    run = monitor_bag(path, cfg)
    truth = np.array(gt["frequencies_damaged_hz"])
    truth = truth[truth <= 20.0]
    newmark = np.arctan(np.pi * truth * dt) / (np.pi * dt)
    free = [r for r in run.results if r.t_start >= 7.0]    # truck off the 120 m deck by 6.6 s
    assert len(free) >= 4
    for r in free:
        f = np.array([m.mode.frequency_hz for m in r.modes])
        assert len(f) == len(truth), (r.t_start, f)
        np.testing.assert_allclose(f, newmark, rtol=1e-4)
        np.testing.assert_allclose(f, truth, rtol=1.5e-3)
        z = np.array([m.mode.damping_ratio for m in r.modes])
        np.testing.assert_allclose(z, 0.005, rtol=0.05)
    assert len(run.tracks) == len(truth)


def test_temperature_compensation_removes_a_linear_temperature_effect(tmp_path):
    """Frequencies follow f(T) = f0 (1 - 0.004 (T - 10)). Training (400 s) sees T oscillate
    10 +- 3 deg C, monitoring (200 s) sees it fall to about -10 (+8 % on every frequency):
    with the temperature topic the regression extrapolates the law and the intact bridge
    raises no alarm; without it the frequencies leave the training range and alarm.
    Expected without: T^2 ~ (dT / sd_T)^2 ~ (20 / 2.1)^2 ~ 90 against a limit of 18."""
    from vbi_ros.shm.bagrun import monitor_bag
    fs, dur = 50.0, 600.0
    n = int(fs * dur)
    t = np.arange(n) / fs

    def temp_of(tt):
        return 10.0 + 3.0 * np.sin(2 * np.pi * tt / 100.0) - 0.1 * np.maximum(tt - 400.0, 0)

    law = 1.0 - 0.004 * (temp_of(np.floor(t)) - 10.0)          # piecewise constant per 1 s
    y = modal_response(fs, dur, F, Z, seed=21, scale=np.repeat(law[:, None], 3, axis=1))
    tt = np.arange(0.0, dur, 1.0) + 0.5
    bag = accel_bag(tmp_path / "in", t, y, temperature=(tt, temp_of(np.floor(tt))))
    cfg = MonitorConfig(window_s=20, step_s=20, decimate=1, br=10, ordmax=12,
                        training_windows=20, alarm_after=2, clear_after=1)
    comp = monitor_bag(bag, cfg, temperature_topic="/env/temperature").results
    raw = monitor_bag(bag, cfg).results
    mon = [r for r in comp if r.state != TRAINING]
    assert len(mon) == 10 and all(np.isfinite(r.temperature) for r in comp)
    assert sum(bool(r.exceeded) for r in mon) <= 1 and all(r.state == NORMAL for r in mon)
    assert all(not np.isfinite(r.temperature) for r in raw)
    assert any(r.state == ALARM for r in raw)


def test_concatenated_intact_then_cracked_runs_alarm_only_after_the_cracks(tmp_path):
    """vbi_ros's own streams: the default scenario (5 noisy accelerometers, rough road,
    2 % damping, a different seed per run), intact (no cracks) then with its three cracks;
    the last 10 s of free vibration of each run, end to end: 8 intact runs train, 3 intact
    and 3 cracked runs follow (truth: cracked from 110 s). The cracks lower f1 by 1.7 %
    (2.741 -> 2.695 Hz, ground truth): no alarm on the intact runs, the alarm within two
    cracked runs, scored by `score` against the bag's truth timeline. The band is cut at
    4 Hz: the first mode is the one these cracks shift most and the one the free vibration
    excites best (the second scatters by 1-2 % between runs, its T^2 dof would only dilute)."""
    from vbi_ros.bags import load
    from vbi_ros.shm.bagrun import monitor_bag, write_outputs
    from vbi_ros.shm.messages import read_outputs
    from vbi_ros.shm.score import score
    from vbi_ros.shm.truth import TruthTimeline
    from vbi_ros.sim.simulation import Simulation
    n_seg = 2000                                         # 10 s at 200 Hz
    segs, gts = [], {}
    for k, cracked in enumerate([False] * 11 + [True] * 3):
        sim = Simulation.load("default", seed=100 + k, overrides=[
            "solver.duration.after_last_vehicle=12"] + ([] if cracked else ["cracks=[]"]))
        batch = sim.advance(sim.n_steps)
        ids = sorted(s for s in batch.sensors if s.startswith("acc_"))
        y = np.column_stack([batch.sensors[i].measured[:, 0] for i in ids])
        segs.append(y[-n_seg - 100:-100])                # free vibration, the truck is off
        gts[cracked] = sim.ground_truth()
    y = np.vstack(segs)
    bag = accel_bag(tmp_path / "in", np.arange(len(y)) / 200.0, y, sensors=tuple(ids),
                    truths=[(0.0, gts[False]), (110.0, gts[True])])
    cfg = MonitorConfig(window_s=10, step_s=10, decimate=4, br=20, ordmax=20, fmax_hz=4.0,
                        training_windows=8, alarm_after=2, clear_after=2)
    run = monitor_bag(bag, cfg)
    assert [r.t_end for r in run.results] == [10.0 * (k + 1) for k in range(14)]
    assert run.tracks[0].f_ref == pytest.approx(gts[False]["frequencies_damaged_hz"][0],
                                                rel=3e-3)
    assert all(r.state == NORMAL for r in run.results[8:11])
    assert run.results[-1].state == ALARM
    write_outputs(run, tmp_path / "out")
    out = load(tmp_path / "out" / "monitor")
    sc = score(read_outputs(out), TruthTimeline.from_bag(out))
    (onset,) = sc.onsets
    assert onset.status == "detected" and onset.delay_s <= 30.0 and sc.false_alarms == 0
    assert sc.modes[0].rms_rel < 5e-3                    # f1 against the truth, both states
