"""B5: long-term monitoring -- ``monitoring-day`` (or a part of it) to a bag, and without one.

Each case runs in a fresh subprocess (its peak RSS is its own): (a) the simulation alone
(solver + sensors, ``Simulation.advance`` in the batches ``write_bag`` uses: 10 s), (b) the
same run written to an uncompressed bag (``write_bag``). Prints wall and CPU time, real-time
factor, peak RSS, messages/s, MB/s, the load average, and the share of each stage of (a),
timed by thin wrappers around the stage functions (thread CPU time; no profiler): the
compiled Newmark kernel, the solver's table fills (mode shapes, road, ambient load, live
layouts), the sensor chains and static correction, the monitoring bookkeeping (traffic
draws, E-ratio updates, damage changes) and the ground-truth stream. The baseline of the
ratios is the same run's own simulated time (real-time factor).

Targets (issue 15): the 24 h day to a bag in <= 10 min with peak RSS <= 1 GiB on the 2-core
machine, and without a bag in <= 3 min.

``--dt`` / ``--modes`` override the preset's ``solver.dt`` (1 ms) and ``bridge.n_modes`` (9)
to show what those levers buy; the run then also prints their accuracy price: the Newmark
period error of every mode kept (:func:`vbi_ros.physics.newmark.period_error`) and the
decimation of the slowest sensor (the anti-alias filter allows at most
``MAX_DECIMATION``). The preset files are not changed.

Run: ``.venv/bin/python benchmarks/bench_b5_monitoring.py [--hours 24] [--start-hour 0]
[--dt 0.002] [--modes 6] [--no-bag]`` (a shorter ``--hours`` is extrapolated linearly to a
day, and says so; traffic follows the daily profile, so an hour from 08:00 is the peak).

Measured 2026-12-17, the full day, no extrapolation (docs/performance.md, B5). On the quiet
2-core AMD EPYC (load average 0.7-1.0, all branches merged): without a bag 159-169 s wall (=
CPU; 512-543x real time), 35.4 M samples, peak RSS 298 MiB -- target met; to a bag 209 s,
35.5 M messages (170 k/s), 10.8 GB (51.5 MB/s), peak RSS 308 MiB -- targets met. The same
host shared with four other sessions (load 3.7-7.3): 370 s wall / 196 s CPU without a bag,
371 s / 265 s CPU to a bag. Stage shares of the simulation's CPU time: compiled kernel 31 %,
the solver's table fills 31 %, sensors 21 %, monitoring bookkeeping 7 %, truth stream 1 %.
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from _common import machine

CHILD = r"""
import collections, functools, json, resource, sys, time
from vbi_ros.sim import scenario as sc
from vbi_ros.sim.simulation import Simulation
hours, start, mode, path = float(sys.argv[1]), float(sys.argv[2]), sys.argv[3], sys.argv[4]
over = json.loads(sys.argv[5])
d = sc.load_scenario("monitoring-day").resolved_dict()
d["solver"]["duration"] = hours * 3600.0
d["start_hour"] = start
if over.get("dt"):
    d["solver"]["dt"] = over["dt"]
if over.get("modes"):
    d["bridge"]["n_modes"] = over["modes"]
t0, t1 = d["damage"]["cracks"][0]["times"]
# keep the crack inside the run: scaled to the part simulated (the full day: 12:00 -> 18:00)
span = hours * 3600.0
d["damage"]["cracks"][0]["times"] = [min(t0, 0.5 * span), min(t1, 0.75 * span)]
scn = sc.scenario_from_dict(d)
w0 = time.monotonic()
sim = Simulation(scn)
setup = time.monotonic() - w0
out = {"setup_s": setup, "states": len(sim.timeline), "dt": sim.dt,
       "omega": [float(w) for w in sim.modes.omega],
       "decimations": {s.id: s.decimation for s in sim.sensors}}
T = collections.Counter()
def wrap(obj, name, label):
    f = getattr(obj, name)
    @functools.wraps(f)
    def w(*a, **k):
        c = time.thread_time()
        try:
            return f(*a, **k)
        finally:
            T[label] += time.thread_time() - c
    setattr(obj, name, w)
if mode == "sim":
    from vbi_ros.physics import solver as S, ambient as A
    from vbi_ros.sim import simulation as SM
    wrap(S._kernel, "run_steps", "solver: compiled Newmark kernel")
    wrap(S.CoupledSolver, "_fill", "solver: table fills (shapes, road, ambient, layouts)")
    wrap(S.CoupledSolver, "advance", "solver: all (CoupledSolver.advance)")
    wrap(SM.Simulation, "_sample", "sensors: measurands + signal chains (_sample)")
    wrap(SM.Simulation, "_segment", "monitoring: traffic, E ratio, damage (_segment)")
    wrap(SM.Simulation, "_truth_samples", "ground-truth state stream")
c0, w1 = time.process_time(), time.monotonic()
if mode == "bag":
    from vbi_ros.bags.headless import write_bag
    res = write_bag(sim, path, progress=False)
    out.update(messages=sum(res["messages"].values()))
    out["bytes"] = sum(p.stat().st_size for p in __import__("pathlib").Path(path).glob("*"))
else:
    try:
        from vbi_ros.bags.headless import batch_steps
        chunk = batch_steps(sim)
    except ImportError:          # a version before batch_steps (A/B runs): its 2000
        chunk = 2000
    n = 0
    while not sim.done:
        b = sim.advance(chunk)
        n += sum(len(s.t) for s in b.sensors.values()) + len(b.clock_t)
    out.update(messages=n, vehicles=sim.status()["vehicles_total"])
out.update(loop_s=time.monotonic() - w1, cpu_s=time.process_time() - c0)
tot = max(out["cpu_s"], 1e-9)
out["share"] = {k: v / tot for k, v in T.items()}
out["sim_s"] = sim.time
out["peak_rss_mib"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
print("RESULT " + json.dumps(out))
"""


def _run(hours, start, mode, path, over) -> dict:
    p = subprocess.run([sys.executable, "-c", CHILD, str(hours), str(start), mode, str(path),
                        json.dumps(over)], capture_output=True, text=True)
    line = [ln for ln in p.stdout.splitlines() if ln.startswith("RESULT ")]
    if p.returncode or not line:
        raise SystemExit(f"B5 {mode}: failed\n{p.stderr[-2000:]}")
    return json.loads(line[0][7:])


def _accuracy(r: dict) -> None:
    """The price of the dt / modes levers: period errors and the slowest decimation."""
    from vbi_ros.physics.newmark import period_error
    from vbi_ros.sim.scenario.checks import MAX_DECIMATION
    dt = r["dt"]
    errs = ", ".join(f"{i + 1}: {w / 6.283185307179586:.2f} Hz {100 * period_error(w * dt):.2f} %"
                     for i, w in enumerate(r["omega"]))
    print(f"      dt = {dt:g} s, {len(r['omega'])} modes; Newmark period error per mode: {errs}")
    dec = r["decimations"]
    slow = max(dec, key=dec.get)
    print(f"      decimation: {', '.join(f'{k} {v}' for k, v in dec.items())} (slowest {slow}: "
          f"{dec[slow]} of at most {MAX_DECIMATION:,} the anti-alias filter allows)")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--hours", type=float, default=24.0, help="simulated hours (24: target)")
    ap.add_argument("--start-hour", type=float, default=0.0)
    ap.add_argument("--dt", type=float, default=None, help="override solver.dt (s)")
    ap.add_argument("--modes", type=int, default=None, help="override bridge.n_modes")
    ap.add_argument("--no-bag", action="store_true", help="only the run without a bag")
    args = ap.parse_args()
    over = {"dt": args.dt, "modes": args.modes}
    scale = 24.0 / args.hours
    lever = "".join(f", {k} = {v:g}" for k, v in over.items() if v)
    print(f"B5  monitoring-day, {args.hours:g} h from {args.start_hour:g}:00{lever}; {machine()}")
    tmp = Path(tempfile.mkdtemp(prefix="b5_"))
    try:
        cases = (("sim", 180.0),) if args.no_bag else (("sim", 180.0), ("bag", 600.0))
        for mode, target in cases:
            load0 = os.getloadavg()[0]
            r = _run(args.hours, args.start_hour, mode, tmp / "bag", over)
            load1 = os.getloadavg()[0]
            day = r["setup_s"] + r["loop_s"] * scale
            line = (f"{mode:4s}: set-up {r['setup_s']:.1f} s ({r['states']} damage states), "
                    f"loop {r['loop_s']:.1f} s wall / {r['cpu_s']:.1f} s CPU for "
                    f"{r['sim_s']:.0f} s simulated ({r['sim_s'] / r['loop_s']:.0f}x real time, "
                    f"{r['sim_s'] / r['cpu_s']:.0f}x per CPU s), {r['messages']:,} messages "
                    f"({r['messages'] / r['loop_s']:,.0f}/s), peak RSS {r['peak_rss_mib']:.0f} MiB")
            if "bytes" in r:
                line += f", {r['bytes'] / 1e6:.1f} MB ({r['bytes'] / 1e6 / r['loop_s']:.1f} MB/s)"
            print(line + f"; load average {load0:.1f} -> {load1:.1f}")
            cpu_day = r["setup_s"] + r["cpu_s"] * scale
            print(f"      a 24 h day: about {day:.0f} s wall, {cpu_day:.0f} s at one free core "
                  f"({'extrapolated' if scale != 1 else 'measured'}); target <= {target:.0f} s: "
                  f"{'met' if day <= target else f'missed by {day / target:.2f}x'} "
                  f"(one free core: {'met' if cpu_day <= target else f'missed by {cpu_day / target:.2f}x'})")
            if r["share"]:
                print("      share of the CPU time by stage (nested: the kernel and the fills are "
                      "parts of the solver):")
                for k, v in sorted(r["share"].items(), key=lambda kv: -kv[1]):
                    print(f"        {k:55s} {100 * v:5.1f} %")
            if mode == "sim" and (args.dt or args.modes):
                _accuracy(r)
            shutil.rmtree(tmp / "bag", ignore_errors=True)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
