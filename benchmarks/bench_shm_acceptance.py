"""Acceptance of the reference SHM pipeline on a monitoring preset: detection and false alarms.

Run: ``.venv/bin/python benchmarks/bench_shm_acceptance.py [monitoring-hour|monitoring-day]
[--out DIR] [--bags DAMAGED INTACT] [--jobs N]`` (needs the [shm] extra). Simulates the preset twice,
as published (a crack appearing and growing) and intact (``--set damage=null``: same traffic,
temperature, ambient excitation and noise seeds) -- or takes two bags made so (``--bags``)
-- runs ``vbi-ros monitor`` with the preset's settings (:mod:`vbi_ros.shm.presets`, the ones
``vbi-ros demo --monitor`` uses) and the scenario's temperature sensor, scores both
(``vbi-ros score``) and prints the detection delay per onset, the false alarms before the
onset and on the intact run, the wall times, and what the physics allows: per damage state,
the truth's frequency change of each tracked mode against the intact run's window-to-window
scatter of its compensated frequency (temperature and vibration level) (z = change / scatter), combined over the
modes as a Mahalanobis distance D per window, and D * sqrt(state duration / window) (the
state's independent windows). Costs here (2 cores shared): monitoring-hour ~1 min to simulate
and ~3-5 min to monitor each bag; monitoring-day ~46 min to simulate each bag (issue 15) and
roughly 24x the hour's windows-per-second to monitor. Numbers of the last run: docs/shm.md,
"Acceptance runs".
"""
from __future__ import annotations

import argparse
import csv
import dataclasses
import json
import math
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from vbi_ros.shm.compensation import COVARIATES, EnvironmentModel
from vbi_ros.shm.config import MonitorConfig
from vbi_ros.shm.presets import monitor_setup
from vbi_ros.sim.scenario import load_scenario

CLI = [sys.executable, "-m", "vbi_ros.cli.main"]


def _run(args: list[str]) -> float:
    t0 = time.monotonic()
    subprocess.run(CLI + args, check=True, stdout=subprocess.DEVNULL)
    return time.monotonic() - t0


def monitor_options(config: MonitorConfig) -> list[str]:
    """``vbi-ros monitor`` options for every field that differs from the defaults."""
    from vbi_ros.cli.monitor import _option
    default = MonitorConfig()
    out = []
    for f in dataclasses.fields(MonitorConfig):
        v = getattr(config, f.name)
        if v != getattr(default, f.name):
            out += [_option(f.name), repr(v)]
    return out


def accept(scenario: str, out: Path, sets: list[str], label: str, mon_sets=(),
           bag: Path | None = None, jobs: int = 1) -> dict:
    setup = monitor_setup(load_scenario(scenario, overrides=sets), scenario, list(mon_sets))
    mon = out / f"{label}_monitor"
    t_sim = None
    if bag is None:
        bag = out / f"{label}_bag"
        t_sim = _run(["simulate", scenario, *sum((["--set", s] for s in sets), []),
                      "--bag", str(bag), "--quiet"])
    opts = monitor_options(setup.config) + ["--jobs", str(jobs)]
    if setup.temperature_topic:
        opts += ["--temperature-topic", setup.temperature_topic]
    t_mon = _run(["monitor", str(bag), "--out", str(mon), *opts])
    _run(["score", str(mon / "monitor"), "--out", str(mon / "score")])
    sc = json.loads((mon / "score" / "score.json").read_text())
    return {"label": label, "sim_s": t_sim, "monitor_s": t_mon, "score": sc, "bag": str(bag),
            "csv": str(mon / "monitor.csv"), "training_end_s": setup.training_end_s,
            "config": setup.config, "figure": str(mon / "score" / "score.png")}


def detectability(intact_csv: str, damaged_bag: str, config: MonitorConfig) -> list[dict]:
    """Per damage state: truth change per tracked mode / intact scatter, and D (above)."""
    from vbi_ros.bags.bagstream import index_bag, read_strings_topic
    rows = list(csv.DictReader(open(intact_csv)))
    n_tr = sum(1 for k in rows[0] if k.startswith("f") and k.endswith("_hz"))
    mon = [r for r in rows if r["state"] != "training"]
    f = np.array([[float(r[f"f{k}_hz"]) for k in range(n_tr)] for r in mon])
    covs = np.array([[float(r[c]) for c in COVARIATES] for r in mon])
    ok = np.all(np.isfinite(f), axis=1) & np.all(np.isfinite(covs), axis=1)
    # the pipeline's own compensation, fitted on the intact monitored windows
    model = EnvironmentModel().fit(f[ok], covs[ok])
    resid = np.array([model.residual(fi, ci) for fi, ci in zip(f[ok], covs[ok])])
    cov = np.cov(resid, rowvar=False)
    fm = f[ok].mean(axis=0)
    states = [json.loads(t) for _, t in read_strings_topic(index_bag(damaged_bag),
                                                           "/vbi/ground_truth")]
    base = np.asarray(states[0]["frequencies_damaged_hz"], dtype=float)
    mode_of = [int(np.argmin(np.abs(base - fk))) for fk in fm]
    out = []
    for i, st in enumerate(states):
        if not st.get("damaged"):
            continue
        rel = np.asarray(st["frequencies_damaged_hz"], dtype=float)[mode_of] / base[mode_of] - 1
        delta = rel * fm
        # a covariance from too few intact windows is near singular: no D then
        d = (math.sqrt(float(delta @ np.linalg.solve(cov, delta))) if ok.sum() >= 3 * n_tr
             else math.nan)
        t0 = float(st.get("t_effective_s", 0.0))
        t1 = float(states[i + 1].get("t_effective_s")) if i + 1 < len(states) else \
            float(st.get("duration") or t0 + config.window_s)
        depth = [c.get("depth") for c in st.get("cracks", []) if isinstance(c, dict)]
        out.append({"t": t0, "depth_m": depth, "z": (delta / np.sqrt(np.diag(cov))).tolist(),
                    "rel_change": rel.tolist(), "D_window": d,
                    "D_state": d * math.sqrt(max(t1 - t0, 0.0) / config.window_s)})
    return [{"scatter_rel": (np.sqrt(np.diag(cov)) / fm).tolist(), "tracks_hz": fm.tolist(),
             "truth_modes": [m + 1 for m in mode_of]}] + out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenario", nargs="?", default="monitoring-hour")
    ap.add_argument("--out", type=Path, default=None, help="outputs (and bags) here (new dir)")
    ap.add_argument("--bags", nargs=2, type=Path, default=None, metavar=("DAMAGED", "INTACT"),
                    help="use these simulated bags instead of simulating")
    ap.add_argument("--intact-set", action="append", default=None, metavar="PATH=VALUE",
                    help="overrides making the intact variant (default: damage=null)")
    ap.add_argument("--set", action="append", default=[], metavar="PATH=VALUE",
                    help="scenario override for both runs (e.g. a shorter try)")
    ap.add_argument("--monitor-set", action="append", default=[], metavar="NAME=VALUE",
                    help="monitor parameter over the preset's (as vbi-ros demo --monitor)")
    ap.add_argument("--jobs", type=int, default=1, help="vbi-ros monitor --jobs (same results)")
    args = ap.parse_args(argv)
    out = args.out or Path(tempfile.mkdtemp(prefix="vbi_shm_accept_"))
    out.mkdir(parents=True, exist_ok=True)
    bags = args.bags or (None, None)
    runs = [accept(args.scenario, out, args.set, "damaged", args.monitor_set, bags[0],
                   args.jobs),
            accept(args.scenario, out, args.set + (args.intact_set or ["damage=null"]),
                   "intact", args.monitor_set, bags[1], args.jobs)]
    for r in runs:
        sc = r["score"]
        sim = "" if r["sim_s"] is None else f"simulate {r['sim_s']:.0f} s, "
        print(f"{args.scenario} {r['label']} ({r['bag']}): {sim}monitor {r['monitor_s']:.0f} s "
              f"wall; training until {r['training_end_s']:g} s")
        for o in sc["onsets"]:
            d = "" if o["delay_s"] is None else f", delay {o['delay_s']:.0f} s"
            print(f"  onset t = {o['t']}: {o['status']}{d}")
        print(f"  false alarms: {sc['false_alarms']} in {sc['intact_monitored_s']:.0f} s of "
              f"intact monitoring; missed detections: {sc['missed_detections']}")
        for m in sc["modes"]:
            print(f"  mode {m['mode']}: truth {m['truth_hz']:.4f} Hz, bias "
                  f"{m['bias_hz']:+.5f} Hz, RMS {100 * m['rms_rel']:.2f} %")
        print(f"  figure: {r['figure']}")
    det = detectability(runs[1]["csv"], runs[0]["bag"], runs[0]["config"])
    head, states = det[0], det[1:]
    print("what the physics allows (intact scatter of the compensated frequencies per window: "
          + ", ".join(f"{f:.2f} Hz {100 * s:.2f} %" for f, s in
                      zip(head["tracks_hz"], head["scatter_rel"])) + ")")
    for s in states:
        print(f"  state from {s['t']:g} s (crack {s['depth_m']} m): change "
              + " ".join(f"{100 * c:+.2f}%" for c in s["rel_change"]) + "; z "
              + " ".join(f"{z:+.1f}" for z in s["z"])
              + f"; D per window {s['D_window']:.1f}, over the state {s['D_state']:.1f}")
    (out / "acceptance.json").write_text(json.dumps(
        {"runs": [{k: v for k, v in r.items() if k != "config"} for r in runs],
         "detectability": det}, indent=1, default=str))
    print(f"outputs in {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
