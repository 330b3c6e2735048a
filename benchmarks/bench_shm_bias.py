"""Where mode 1's identification bias on monitoring-hour comes from: traffic.

Run: ``.venv/bin/python benchmarks/bench_shm_bias.py [--duration 600] [--keep DIR]``.
Simulates the first ``duration`` s of monitoring-hour intact (``damage=null``) twice -- with
its traffic and without (``traffic=null``; same bridge, temperature, ambient excitation and
sensor noise) -- cuts non-overlapping 120 s windows, identifies them as the pipeline does
(:func:`vbi_ros.shm.identify.identify`, the hour preset's settings) and prints each mode's
mean relative error against the truth of the window (the ground truth's frequencies times
the window's mean sqrt(E/E_ref), as ``vbi-ros score``) with its standard error. The truth
is the bridge alone; vehicles on the deck are sprung masses whose suspension frequencies
lie below mode 1, and a sprung mass driven above its own frequency acts as a negative mass,
so the coupled bridge-vehicle mode sits above the bridge's own.
"""
from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from vbi_ros.bags import load
from vbi_ros.shm.config import MonitorConfig
from vbi_ros.shm.identify import identify
from vbi_ros.shm.presets import PRESETS

CLI = [sys.executable, "-m", "vbi_ros.cli.main"]


def errors(bag_dir: Path, config: MonitorConfig, n_modes: int = 6) -> np.ndarray:
    b = load(bag_dir)
    acc = b.sensors("bridge_accel")
    names = sorted(acc)
    y = np.column_stack([acc[k].value for k in names])
    t = acc[names[0]].t
    fs = 1.0 / float(np.median(np.diff(t[:11])))
    st = b.topics["/vbi/ground_truth/state"]
    ratio = st.fields["vector"][:, 2]
    f_ref = np.asarray(b.ground_truth["frequencies_damaged_hz"][:n_modes], dtype=float)
    w = config.window_s
    out = []
    for k in range(int((t[-1] + 1 / fs) // w)):
        sel = (t >= k * w) & (t < (k + 1) * w)
        found = np.array([m.frequency_hz for m in identify(y[sel], fs, config)])
        truth = f_ref * np.sqrt(ratio[(st.t >= k * w) & (st.t < (k + 1) * w)].mean())
        row = []
        for f in truth:
            near = found[np.abs(found - f) < 0.05 * f] if len(found) else found
            row.append(near[np.argmin(np.abs(near - f))] / f - 1 if len(near) else np.nan)
        out.append(row)
    return np.array(out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=600.0)
    ap.add_argument("--keep", type=Path, default=None, help="keep the bags here (new dir)")
    args = ap.parse_args(argv)
    out = args.keep or Path(tempfile.mkdtemp(prefix="vbi_shm_bias_"))
    config = MonitorConfig(**PRESETS["monitoring-hour"])
    for label, sets in (("with traffic", []), ("without traffic", ["traffic=null"])):
        bag = out / label.replace(" ", "_")
        subprocess.run(CLI + ["simulate", "monitoring-hour", "--set", "damage=null",
                              *sum((["--set", s] for s in sets), []), "--duration",
                              repr(args.duration), "--bag", str(bag), "--quiet"], check=True)
        e = errors(bag, config)
        n = np.sum(np.isfinite(e), axis=0)
        mean = np.nanmean(e, axis=0)
        se = np.nanstd(e, axis=0, ddof=1) / np.sqrt(n)
        print(f"{label}: {len(e)} windows of {config.window_s:g} s; identified / truth - 1:")
        print("  " + "  ".join(f"mode {i + 1} {100 * m:+.2f} ± {100 * s:.2f} % ({k})"
                               for i, (m, s, k) in enumerate(zip(mean, se, n))))
    print(f"bags in {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
