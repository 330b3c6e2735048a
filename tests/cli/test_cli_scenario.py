"""``vbi-ros scenario``: list / show / validate / schema, exit codes and output lines."""
import json
import subprocess
import sys
from pathlib import Path

import yaml

from vbi_ros.cli.main import main
from vbi_ros.sim.scenario import (
    json_schema,
    list_presets,
    load_scenario,
    preset_text,
    scenario_from_dict,
    scenario_hash,
)

ROOT = Path(__file__).resolve().parents[2]


def run(capsys, *argv):
    rc = main(list(argv))
    out, err = capsys.readouterr()
    return rc, out, err


def test_list(capsys):
    rc, out, _ = run(capsys, "scenario", "list")
    assert rc == 0 and out.split() == list_presets()


def test_show_prints_the_preset_file(capsys):
    rc, out, _ = run(capsys, "scenario", "show", "paper-ex3-1crack")
    assert rc == 0 and out == preset_text("paper-ex3-1crack")
    assert "# spans 35/50/35 m" in out and "docs/presets.md" in out


def test_show_resolved_with_overrides(capsys):
    rc, out, _ = run(capsys, "scenario", "show", "default", "--resolved",
                     "--set", "vehicles.0.speed=20")
    assert rc == 0
    s = scenario_from_dict(yaml.safe_load(out))
    assert s.vehicles[0].speed == 20.0
    assert scenario_hash(s) == scenario_hash(load_scenario("default", ["vehicles.0.speed=20"]))


def test_validate_ok(capsys, tmp_path):
    f = tmp_path / "s.yaml"
    f.write_text(preset_text("paper-ex2-3cracks"))
    rc, out, err = run(capsys, "scenario", "validate", str(f))
    assert (rc, out, err) == (0, "ok\n", "")


def test_validate_bad_file_one_line_per_problem(capsys, tmp_path):
    f = tmp_path / "bad.yaml"
    text = preset_text("default").replace("speed: 15.0", "speed: -3")
    text = text.replace("approach_length: 15.0", "approach_lenght: 15.0")
    f.write_text(text)
    rc, out, err = run(capsys, "scenario", "validate", str(f))
    assert rc == 2 and out == ""
    lines = err.splitlines()
    assert lines[0] == "vehicles[0].speed: must be > 0, got -3"
    assert lines[1].startswith("vehicles[0].approach_lenght: unknown key (did you mean "
                               "'approach_length'?)")
    assert len(lines) == 2 and "Traceback" not in err


def test_validate_semantic_problem_and_overrides(capsys):
    rc, _, err = run(capsys, "scenario", "validate", "default", "--set", "cracks.1.x=35",
                     "--set", "sensors.0.rate=300")
    assert rc == 2
    assert err.splitlines() == [
        "cracks[1].x: 35 m is on the support at x = 35 m; move the crack off the support",
        "sensors[0].rate: 300 Hz must divide the solver rate 1/dt = 1000 Hz (an integer decimation)",
    ]


def test_validate_prints_warnings_and_ok(capsys):
    # crack 1.0 m deep where the section is 2.0 m (x = 60 m, mid central span): 50 % -> fine;
    # 1.3 m -> 65 %: warned, still valid
    rc, out, err = run(capsys, "scenario", "validate", "default", "--set", "cracks.1.depth=1.3")
    assert rc == 0 and out == "ok\n"
    assert err.startswith("warning: cracks[1].depth: 1.3 m is 65 % of the section height 2 m")


def test_bad_override_and_missing_file_are_one_line_errors(capsys, tmp_path):
    rc, _, err = run(capsys, "scenario", "validate", "default", "--set", "vehicles.4.speed=1")
    assert rc == 2
    assert err == ("vbi-ros: error: --set 'vehicles.4.speed=1': vehicles has 1 item(s), "
                   "no index 4\n")
    rc, _, err = run(capsys, "scenario", "validate", str(tmp_path / "nope.yaml"))
    assert rc == 2 and err.startswith("vbi-ros: error: scenario file not found:")
    f = tmp_path / "syntax.yaml"
    f.write_text("bridge:\n  pieces: [1, 2\n")
    rc, _, err = run(capsys, "scenario", "validate", str(f))
    assert rc == 2 and "YAML syntax error" in err and len(err.splitlines()) == 1


def test_schema(capsys, tmp_path):
    rc, out, _ = run(capsys, "scenario", "schema")
    assert rc == 0 and json.loads(out) == json_schema()
    rc, _, _ = run(capsys, "scenario", "schema", "--output", str(tmp_path / "x.json"))
    assert rc == 0 and json.loads((tmp_path / "x.json").read_text()) == json_schema()


def test_no_action_prints_help(capsys):
    rc, out, _ = run(capsys, "scenario")
    assert rc == 2 and "validate" in out


def test_real_process_exit_code_and_no_traceback(tmp_path):
    f = tmp_path / "bad.yaml"
    f.write_text(preset_text("paper-ex1-intact").replace("speed: 10.0", "speed: -3"))
    p = subprocess.run([sys.executable, "-m", "vbi_ros", "scenario", "validate", str(f)],
                       capture_output=True, text=True, cwd=ROOT, timeout=60)
    assert p.returncode == 2
    assert p.stderr == "vehicles[0].speed: must be > 0, got -3\n"
