"""Determinism check: one monitoring run stepped in two chunkings, sample for sample.

Issue 15 asks that a seed reproduce a run bit for bit "whatever the chunking or the real-time
factor". The sim node advances in pacer chunks of 1-250 steps, ``write_bag`` in 2000-step
chunks: this steps two :class:`Simulation` of ``monitoring-hour`` (scaled to ``--duration``,
as ``bench_b4_live.py --monitoring``) side by side, one by ``--chunk`` steps and one by
seeded random chunks of 1-250 steps, and prints the first sensor sample where they differ
(or that none does). ``--drop SECTION`` removes a monitoring section (e.g. environment) to
localize a difference.

Found with it (2026-12-17, before traffic runs were handed to the solver a chunk ahead): over
1800 s the bridge sensors differed at round-off (max 5e-15 relative) from 670.05 s on (7 steps
after a 10 s temperature block boundary, 4 after a traffic vehicle's start); with ``--drop
environment`` none did. Since that fix: bit for bit over 700 s and 1800 s.
Run: ``.venv/bin/python benchmarks/check_chunking.py [--duration 1800] [--drop environment]``
"""
from __future__ import annotations

import argparse
import sys

import numpy as np
from bench_b4_live import monitoring_scenario

from vbi_ros.sim import scenario as sc
from vbi_ros.sim.simulation import Simulation


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--duration", type=float, default=1800.0, help="sim seconds")
    ap.add_argument("--chunk", type=int, default=5000, help="steps per call of the first run")
    ap.add_argument("--drop", nargs="*", default=[], help="monitoring sections to remove")
    ap.add_argument("--seed", type=int, default=5, help="seed of the random chunk sizes")
    args = ap.parse_args()
    d = monitoring_scenario(args.duration).resolved_dict()
    for key in args.drop:
        d[key] = None
    scn = sc.scenario_from_dict(d)
    a, b = Simulation(scn), Simulation(scn)
    rng = np.random.default_rng(args.seed)
    got_a: dict[str, list] = {}
    got_b: dict[str, list] = {}

    def add(buf, batch):
        for k, s in batch.sensors.items():
            buf.setdefault(k, []).append(s.measured)

    while not a.done:
        add(got_a, a.advance(args.chunk))
        while b.step_count < a.step_count:
            add(got_b, b.advance(min(int(rng.integers(1, 251)), a.step_count - b.step_count)))
        for k in got_a:
            x, y = np.vstack(got_a[k]), np.vstack(got_b[k])
            got_a[k], got_b[k] = [x], [y]
            if x.tobytes() != y.tobytes():
                i = int(np.flatnonzero(np.any(x != y, axis=1))[0])
                rate = next(s.rate for s in a.sensors if s.id == k)
                print(f"DIFFER: {k} from sample {i} (t = {i / rate:.3f} s), max relative "
                      f"{float(np.abs(x - y).max() / np.abs(x).max()):.2g}")
                return 1
    print(f"bit for bit over {args.duration:g} s (chunks of {args.chunk} vs random 1-250 steps)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
