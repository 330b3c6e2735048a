"""`vbi-ros demo SCENARIO --monitor`: the monitor configuration chosen for a scenario, the
node's command line, and bad input (one line, exit 2, nothing started or created). The live
run itself (sim + recorder + monitor over DDS, minutes) is not run in CI: docs/shm.md."""
import subprocess
import sys

import pytest
from outputs import outputs_bag
from synth import truth
from test_cli_monitor import BLOCK

from vbi_ros.cli.demo import monitor_command, score_table
from vbi_ros.cli.main import main
from vbi_ros.errors import ConfigError
from vbi_ros.shm.presets import PRESETS, monitor_setup
from vbi_ros.sim.scenario import load_scenario


def _setup(name="monitoring-hour", sets=(), mon=(), preset=True):
    return monitor_setup(load_scenario(name, overrides=list(sets)), name if preset else None,
                         list(mon))


def test_presets_train_before_the_onset_with_the_temperature_sensor():
    for name in ("monitoring-hour", "monitoring-day"):
        s = _setup(name)
        c = s.config
        assert s.source == f"preset {name}"
        assert (c.window_s, c.step_s, c.training_windows) == tuple(
            PRESETS[name][k] for k in ("window_s", "step_s", "training_windows"))
        assert s.training_end_s == c.window_s + (c.training_windows - 1) * c.step_s
        assert s.training_end_s < s.onset_s
        assert s.temperature_topic == "/vbi/bridge/temperature/span2_temp"
        assert s.sensors == ("span1_accel", "span2_accel", "span3_accel")
    assert _setup("monitoring-hour").onset_s == 1200.0
    assert _setup("monitoring-day").onset_s == 43200.0


def test_an_unnamed_scenario_gets_training_in_80_percent_of_the_time_before_onset():
    s = _setup("monitoring-hour", sets=["name=my-hour"], preset=False)
    # 120 s windows every 30 s; 0.8 x 1200 s = 960 s: 1 + floor((960 - 120) / 30) = 29
    assert s.source == "derived" and s.config.training_windows == 29
    assert s.training_end_s == 960.0
    intact = _setup("monitoring-hour", sets=["name=my-hour", "damage=null"], preset=False)
    assert intact.onset_s is None and intact.config.training_windows == 1 + (2880 - 120) // 30


def test_overrides_apply_and_are_checked():
    s = _setup(mon=["training_windows=10", "false_alarm_rate=0.001"])
    assert s.config.training_windows == 10 and s.config.false_alarm_rate == 0.001
    for mon, needle in [(["training_windows=40"], "ends at 1290 s, not before the damage onset"),
                        (["foo=1"], "NAME one of window_s"),
                        (["step_s=x"], "'x' is not a number"),
                        (["training_windows=2.5"], "not an integer"),
                        (["step_s=500"], "step_s 500 must be > 0 and <= window_s")]:
        with pytest.raises(ConfigError, match=needle):
            _setup(mon=mon)
    with pytest.raises(ConfigError, match="damaged from the start"):
        _setup("default")
    with pytest.raises(ConfigError, match="no fixed solver.duration"):
        _setup("paper-ex3-intact")
    with pytest.raises(ConfigError, match="not before the end of the run"):
        _setup(sets=["damage=null", "solver.duration=900"])


def test_monitor_command_carries_every_parameter_and_the_temperature_topic():
    s = _setup()
    cmd = monitor_command(s)
    assert cmd[1:3] == ["-m", "vbi_ros.ros.monitor_node"]
    params = [cmd[i + 1] for i, a in enumerate(cmd) if a == "-p"]
    for k, v in s.config.as_dict().items():
        assert f"{k}:={v!r}" in params
    assert "temperature_topic:=/vbi/bridge/temperature/span2_temp" in params
    assert "sensors:=['span1_accel','span2_accel','span3_accel']" in params
    assert "use_sim_time:=true" in params


def _one_line(capsys, needle):
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("vbi-ros: error: ") and needle in err[0], err


def test_bad_monitor_input_is_one_line_exit_2_before_anything_starts(tmp_path, capsys):
    pytest.importorskip("rclpy")
    out = tmp_path / "bag"
    assert main(["demo", "monitoring-hour", "--out", str(out),
                 "--monitor-set", "window_s=60"]) == 2
    _one_line(capsys, "--monitor-set needs --monitor")
    assert main(["demo", "monitoring-hour", "--out", str(out), "--monitor",
                 "--monitor-set", "training_windows=40"]) == 2
    _one_line(capsys, "not before the damage onset at 1200 s")
    assert main(["demo", "default", "--out", str(out), "--monitor"]) == 2
    _one_line(capsys, "damaged from the start")
    assert not out.exists()


def test_without_the_shm_extra_demo_monitor_says_so(tmp_path):
    pytest.importorskip("rclpy")
    out = tmp_path / "bag"
    run = subprocess.run([sys.executable, "-c", BLOCK, "demo", "monitoring-hour", "--out",
                          str(out), "--monitor"], capture_output=True, text=True, timeout=120)
    assert run.returncode == 2
    assert run.stderr.strip() == ("vbi-ros: error: modal identification needs pyOMA2, which is "
                                  "not installed: pip install 'vbi_ros[shm]'")
    assert not out.exists()


def test_score_table_of_a_recorded_bag(tmp_path):
    bag = outputs_bag(tmp_path / "b", [{"t_start": 0.0, "t_end": 10.0, "freqs": [2.7],
                                        "level": 0, "state": "normal"}],
                      [(0.0, truth([2.7]))])
    text = score_table(bag)
    assert "2.7000" in text and "false alarms: 0" in text
