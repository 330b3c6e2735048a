"""B2: the seed's hardest case -- solver core and headless simulate-to-bag.

paper-ex3-3cracks (three-span haunched bridge, three cracks), the 7-DOF truck at 20 m/s,
20 exact modes, dt = 1 ms, 10 s simulated; 12 bridge sensors at 200 Hz plus the vehicle
topics at 100 Hz (body IMU, 4 contact forces, odometry, 2 axle IMUs) and /clock at 100 Hz.

Prints (best of N, same run):
* solver core: ``CoupledSolver.advance(10000)`` wall time and real-time factor for the
  numba kernel and the numpy reference path, and their largest difference (relative to each
  quantity's peak) -- the kernel's accuracy against the reference;
* headless bag: ``write_bag`` total wall time (set-up + stepping + encoding + writing +
  closing), the loop and close alone, messages per wall second, real-time factor (a warm
  process: one bag of the bridge written first, as in a sweep);
* ``/vbi/markers``: the bulk numpy encoder against rosbags' per-message serializer on the
  same frames (times, and whether the bytes are identical).
Targets (issue 7): solver core >= 1000x real time; simulate-to-bag >= 100x real time.
Run: ``.venv/bin/python benchmarks/bench_b2_hardest.py [--road B] [--modes 20] [--duration 10]``
"""
from __future__ import annotations

import argparse
import shutil
import tempfile
import time
from pathlib import Path

import numpy as np
from _common import b2_scenario, best, machine

from vbi_ros.bags.headless import write_bag
from vbi_ros.bags.markers import BulkEncoder, MarkerStream, encode_specs, marker_specs
from vbi_ros.physics.solver import CoupledSolver
from vbi_ros.sim.simulation import Simulation


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--road", default=None, help="ISO 8608 class letter (default: smooth)")
    ap.add_argument("--modes", type=int, default=20)
    ap.add_argument("--duration", type=float, default=10.0,
                    help="simulated s (10 for the target; less for a smoke test)")
    args = ap.parse_args()
    scn = b2_scenario(args.modes, args.duration, args.road)
    sim = Simulation(scn)
    n = sim.n_steps
    print(f"B2  paper-ex3-3cracks, 7-DOF truck, {args.modes} modes, dt = 1 ms, {n} steps, "
          f"road {args.road or 'smooth'}; {machine()}")

    def solver(backend):
        return CoupledSolver(sim.modes, sim.runs, sim.road, damping=scn.bridge.damping_ratios(),
                             dt=scn.solver.dt, backend=backend)

    solver("numba").advance(50)  # warm-up: numba compiles or loads its cache
    # construction (incl. the initial static solve) and advance timed in the same iteration,
    # best of N of each and of their sum; the previous history is released before timing
    res, t_adv = {}, {}
    for be, rep in (("numba", 15), ("numpy", 2)):
        tot, adv, h = [], [], None
        for _ in range(rep):
            h = None
            t0 = time.perf_counter()
            s = solver(be)
            t1 = time.perf_counter()
            h = s.advance(n)
            t2 = time.perf_counter()
            tot.append(t2 - t0)
            adv.append(t2 - t1)
        res[be] = (min(tot), h)
        t_adv[be] = min(adv)
    ha, hb = res["numpy"][1], res["numba"][1]
    diff = max(np.abs(getattr(ha, f) - getattr(hb, f)).max() / np.abs(getattr(ha, f)).max()
               for f in ("q", "qd", "qdd"))
    va, vb = ha.vehicles[0], hb.vehicles[0]
    diff_v = max(np.abs(getattr(va, f) - getattr(vb, f)).max() / np.abs(getattr(va, f)).max()
                 for f in ("y", "yd", "ydd", "contact_force"))
    T = n * scn.solver.dt
    print(f"solver core ({T:g} s simulated):")
    for be in ("numba", "numpy"):
        print(f"  {be:6s} construct+advance {res[be][0] * 1e3:8.2f} ms   advance only "
              f"{t_adv[be] * 1e3:8.2f} ms = {t_adv[be] / n * 1e6:6.2f} us/step = "
              f"{T / t_adv[be]:7.0f}x real time")
    print(f"  kernel vs reference: max relative difference bridge {diff:.1e}, truck {diff_v:.1e}; "
          f"speed-up {t_adv['numpy'] / t_adv['numba']:.0f}x")

    tmp = Path(tempfile.mkdtemp(prefix="vbi_b2_"))
    try:
        def bag(i=[0]):
            i[0] += 1
            t_c = time.perf_counter()
            sim_b = Simulation(scn)
            t0 = time.perf_counter()
            info = write_bag(sim_b, tmp / f"bag{i[0]}", progress=False)
            return time.perf_counter() - t0, info, t0 - t_c

        bag()
        runs = [bag() for _ in range(5)]
        total, info, _ = min(runs, key=lambda r: r[0])
        stream = min(r[1]["wall_s"] for r in runs)
        ctor = min(r[2] for r in runs)
        msgs = sum(info["messages"].values())
        print(f"headless simulate-to-bag: {msgs} messages in {len(info['messages'])} topics")
        print(f"  Simulation(scenario) {ctor * 1e3:5.1f} ms (modes cached in the process; "
              f"with it, scenario to bag {(ctor + total) * 1e3:.1f} ms = "
              f"{T / (ctor + total):.1f}x real time)")
        print(f"  total write_bag {total * 1e3:8.1f} ms = {T / total:6.1f}x real time "
              f"({msgs / total:9.0f} msg/s)")
        print(f"  loop + close    {stream * 1e3:8.1f} ms = {T / stream:6.1f}x real time "
              f"({msgs / stream:9.0f} msg/s); set-up before the loop {(total - stream) * 1e3:.0f} ms")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)

    # /vbi/markers: bulk numpy encoding vs rosbags per message, same frames, bytes compared
    sim_m = Simulation(scn)
    mk = MarkerStream(sim_m)
    mk.prepare()
    frames = mk.scenes(sim_m.advance(n))
    specs = [marker_specs(sc) for _, sc in frames]
    stamps = sim_m.stamp_ns(np.array([k for k, _ in frames], float) * scn.solver.dt)
    t_bulk, out = best(lambda: BulkEncoder().encode(specs, stamps), 3)
    t_ref, ref = best(lambda: [encode_specs(sp, int(st)) for sp, st in zip(specs, stamps)], 2)
    t_specs, _ = best(lambda: [marker_specs(sc) for _, sc in frames], 3)
    print(f"markers: {len(frames)} frames of {len(out[0])} B; marker_specs {t_specs * 1e3:.1f} ms, "
          f"bulk encode {t_bulk * 1e3:.1f} ms, rosbags per message {t_ref * 1e3:.1f} ms "
          f"({t_ref / t_bulk:.0f}x); bytes identical: {out == ref}")


if __name__ == "__main__":
    main()
