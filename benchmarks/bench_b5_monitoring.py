"""B5: long-term monitoring -- ``monitoring-day`` (or a part of it) to a bag, and without one.

Each case runs in a fresh subprocess (its peak RSS is its own): (a) the simulation alone
(solver + sensors, ``Simulation.advance``), (b) the same run written to an uncompressed bag
(``write_bag``). Prints wall time, real-time factor, peak RSS, messages/s, MB/s and, from a
profile of the stepping of (a), the share of each stage (solver, sensor chains, monitoring:
traffic draws, temperature, damage changes). The baseline of the ratios is the same run's own
simulated time (real-time factor) and its first hour's rate (to show memory and speed do not
degrade with duration).

Targets (issue 15): the 24 h day to a bag in <= 10 min with peak RSS <= 1 GiB on the 2-core
machine, and without a bag in <= 3 min.
Run: ``.venv/bin/python benchmarks/bench_b5_monitoring.py [--hours 24] [--start-hour 0]``
(a shorter ``--hours`` is extrapolated linearly, and says so).
"""
from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from _common import machine

CHILD = r"""
import json, resource, sys, time, cProfile, pstats, io
from vbi_ros.sim import scenario as sc
from vbi_ros.sim.simulation import Simulation
hours, start, mode, path = float(sys.argv[1]), float(sys.argv[2]), sys.argv[3], sys.argv[4]
d = sc.load_scenario("monitoring-day").resolved_dict()
d["solver"]["duration"] = hours * 3600.0
d["start_hour"] = start
t0, t1 = d["damage"]["cracks"][0]["times"]
# keep the crack inside the run: scaled to the part simulated (the full day: 12:00 -> 18:00)
span = hours * 3600.0
d["damage"]["cracks"][0]["times"] = [min(t0, 0.5 * span), min(t1, 0.75 * span)]
scn = sc.scenario_from_dict(d)
w0 = time.monotonic()
sim = Simulation(scn)
setup = time.monotonic() - w0
out = {"setup_s": setup, "states": len(sim.timeline)}
if mode == "bag":
    from vbi_ros.bags.headless import write_bag
    res = write_bag(sim, path, progress=False)
    out.update(loop_s=res["wall_s"], messages=sum(res["messages"].values()))
    out["bytes"] = sum(p.stat().st_size for p in __import__("pathlib").Path(path).glob("*"))
else:
    prof = cProfile.Profile() if mode == "profile" else None
    n = 0
    w1 = time.monotonic()
    if prof: prof.enable()
    while not sim.done:
        b = sim.advance(2000)
        n += sum(len(s.t) for s in b.sensors.values()) + len(b.clock_t)
    if prof: prof.disable()
    out.update(loop_s=time.monotonic() - w1, messages=n, vehicles=sim.status()["vehicles_total"])
    if prof:
        st = pstats.Stats(prof)
        tot = max(st.total_tt, 1e-9)
        def cum(name):
            return sum(v[3] for k, v in st.stats.items() if k[2] == name)
        out["share"] = {"solver (CoupledSolver.advance)": cum("advance") and
                        sum(v[3] for k, v in st.stats.items()
                            if k[2] == "advance" and k[0].endswith("solver.py")) / tot,
                        "sensors (_sample)": cum("_sample") / tot,
                        "monitoring (_segment: traffic, E ratio, damage)": cum("_segment") / tot,
                        "truth stream": cum("_truth_samples") / tot}
out["sim_s"] = sim.time
out["peak_rss_mib"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
print("RESULT " + json.dumps(out))
"""


def _run(hours, start, mode, path) -> dict:
    p = subprocess.run([sys.executable, "-c", CHILD, str(hours), str(start), mode, str(path)],
                       capture_output=True, text=True)
    line = [ln for ln in p.stdout.splitlines() if ln.startswith("RESULT ")]
    if p.returncode or not line:
        raise SystemExit(f"B5 {mode}: failed\n{p.stderr[-2000:]}")
    return json.loads(line[0][7:])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--hours", type=float, default=24.0, help="simulated hours (24: target)")
    ap.add_argument("--start-hour", type=float, default=0.0)
    args = ap.parse_args()
    scale = 24.0 / args.hours
    print(f"B5  monitoring-day, {args.hours:g} h from {args.start_hour:g}:00; {machine()}")
    tmp = Path(tempfile.mkdtemp(prefix="b5_"))
    try:
        for mode, target in (("sim", 180.0), ("bag", 600.0)):
            r = _run(args.hours, args.start_hour, mode, tmp / "bag")
            day = r["setup_s"] + r["loop_s"] * scale
            line = (f"{mode:4s}: set-up {r['setup_s']:.1f} s ({r['states']} damage states), "
                    f"loop {r['loop_s']:.1f} s for {r['sim_s']:.0f} s simulated "
                    f"({r['sim_s'] / r['loop_s']:.0f}x real time), {r['messages']:,} messages "
                    f"({r['messages'] / r['loop_s']:,.0f}/s), peak RSS {r['peak_rss_mib']:.0f} MiB")
            if "bytes" in r:
                line += f", {r['bytes'] / 1e6:.1f} MB ({r['bytes'] / 1e6 / r['loop_s']:.1f} MB/s)"
            print(line)
            print(f"      a 24 h day: about {day:.0f} s wall ({'extrapolated' if scale != 1 else 'measured'}); "
                  f"target <= {target:.0f} s: {'met' if day <= target else f'missed by {day / target:.1f}x'}")
            shutil.rmtree(tmp / "bag", ignore_errors=True)
        r = _run(min(args.hours, 1.0), args.start_hour, "profile", tmp / "bag")
        print("share of the stepping (profile of the simulation alone, "
              f"{r['sim_s']:.0f} s; profiler overhead included):")
        for k, v in r["share"].items():
            print(f"  {k:50s} {100 * v:5.1f} %")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
