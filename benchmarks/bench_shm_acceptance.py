"""Acceptance of the reference SHM pipeline on a monitoring preset: detection and false alarms.

Run: ``.venv/bin/python benchmarks/bench_shm_acceptance.py [monitoring-hour] [--out DIR]``
(needs the [shm] extra; monitoring-hour: ~1 min to simulate each bag, ~5 min to monitor each
on a loaded 2-core machine). Simulates the preset twice, as published (a crack appearing and
growing) and intact (``--set damage=null``: same traffic, temperature, ambient excitation and
noise seeds), runs ``vbi-ros monitor`` with the preset's settings
(:mod:`vbi_ros.shm.presets`, the ones ``vbi-ros demo --monitor`` uses) and the scenario's
temperature sensor, scores both (``vbi-ros score``) and prints the detection delay per
onset, the false alarms before the onset and on the intact run, and the wall times.
Numbers of the last run: docs/shm.md, "Acceptance runs".
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from vbi_ros.shm.presets import monitor_setup
from vbi_ros.sim.scenario import load_scenario

CLI = [sys.executable, "-m", "vbi_ros.cli.main"]


def _run(args: list[str]) -> float:
    t0 = time.monotonic()
    subprocess.run(CLI + args, check=True, stdout=subprocess.DEVNULL)
    return time.monotonic() - t0


def accept(scenario: str, out: Path, sets: list[str], label: str, mon_sets=()) -> dict:
    setup = monitor_setup(load_scenario(scenario, overrides=sets), scenario, list(mon_sets))
    c = setup.config
    bag, mon = out / f"{label}_bag", out / f"{label}_monitor"
    t_sim = _run(["simulate", scenario, *sum((["--set", s] for s in sets), []),
                  "--bag", str(bag), "--quiet"])
    opts = ["--window", repr(c.window_s), "--step", repr(c.step_s),
            "--training-windows", str(c.training_windows)]
    if setup.temperature_topic:
        opts += ["--temperature-topic", setup.temperature_topic]
    t_mon = _run(["monitor", str(bag), "--out", str(mon), *opts])
    _run(["score", str(mon / "monitor"), "--out", str(mon / "score")])
    sc = json.loads((mon / "score" / "score.json").read_text())
    return {"label": label, "sim_s": t_sim, "monitor_s": t_mon, "score": sc,
            "training_end_s": setup.training_end_s, "figure": str(mon / "score" / "score.png")}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenario", nargs="?", default="monitoring-hour")
    ap.add_argument("--out", type=Path, default=None, help="keep the bags here (new dir)")
    ap.add_argument("--intact-set", action="append", default=None, metavar="PATH=VALUE",
                    help="overrides making the intact variant (default: damage=null)")
    ap.add_argument("--set", action="append", default=[], metavar="PATH=VALUE",
                    help="scenario override for both runs (e.g. a shorter try)")
    ap.add_argument("--monitor-set", action="append", default=[], metavar="NAME=VALUE",
                    help="monitor parameter over the preset's (as vbi-ros demo --monitor)")
    args = ap.parse_args(argv)
    out = args.out or Path(tempfile.mkdtemp(prefix="vbi_shm_accept_"))
    out.mkdir(parents=True, exist_ok=True)
    runs = [accept(args.scenario, out, args.set, "damaged", args.monitor_set),
            accept(args.scenario, out, args.set + (args.intact_set or ["damage=null"]),
                   "intact", args.monitor_set)]
    for r in runs:
        sc = r["score"]
        print(f"{args.scenario} {r['label']}: simulate {r['sim_s']:.0f} s, monitor "
              f"{r['monitor_s']:.0f} s wall; training until {r['training_end_s']:g} s")
        for o in sc["onsets"]:
            d = "" if o["delay_s"] is None else f", delay {o['delay_s']:.0f} s"
            print(f"  onset t = {o['t']}: {o['status']}{d}")
        print(f"  false alarms: {sc['false_alarms']} in {sc['intact_monitored_s']:.0f} s of "
              f"intact monitoring; missed detections: {sc['missed_detections']}")
        for m in sc["modes"]:
            print(f"  mode {m['mode']}: truth {m['truth_hz']:.4f} Hz, bias "
                  f"{m['bias_hz']:+.5f} Hz, RMS {100 * m['rms_rel']:.2f} %")
        print(f"  figure: {r['figure']}")
    print(f"bags and outputs in {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
