"""B3: wall time per step against the number of vehicles on the bridge and of modes.

A 200 m simply supported span (closed-form modes), 7-DOF trucks spaced 4 m apart in two
lanes/directions so that all of them are on the deck during the timed steps; 1, 10, 50
vehicles x 10, 40, 100 modes, numba kernel (and the numpy reference at 1 and 10 vehicles).
The kernel eliminates each truck's 7 DOFs with its constant block inverse and solves the modal
system as diagonal + a low-rank term with 2 points per truck (the left and right wheels of an
axle share mode values), by the path its time model (``_kernel.woodbury_cheaper``) expects to
be faster: Woodbury in point quantities, O(n m^2 + m^3) for m points and n modes, or the
n x n matrix, O(n^2 m + n^3). Both paths are also timed forced, so the table shows whether
the rule picked the faster one. The n x n path is affine in the vehicles (a + b m), so the
chosen cost stays under that line; below m ~ n Woodbury is cheaper still (its m^2 n term
makes it superlinear there: an exact solve of a rank-m update cannot be O(m) per step).

Then "cost follows the deck": 1 and 75 vehicles *declared*, 4 s apart, so one is on the deck
at a time (10 modes): the solver's tables hold only the live runs (``stream=True`` also keeps
the history to them), so us/step must not grow with the declared count.

Accuracy: each configuration's kernel run is checked against the numpy reference on the
first 600 steps from t = 0 (max relative difference of the modal coordinates printed).
Run: ``.venv/bin/python benchmarks/bench_b3_scaling.py [--vehicles 1 10 50] [--modes 10 40 100]``
"""
from __future__ import annotations

import time

import numpy as np
from _common import machine

from vbi_ros.physics import _kernel
from vbi_ros.physics.modal_basis import SimplySupportedModes
from vbi_ros.physics.solver import CoupledSolver, VehicleRun
from vbi_ros.physics.vehicles import Truck7DOF

L, EI, MBAR, V, DT = 200.0, 5.0e11, 3.0e4, 20.0, 1e-3


def staged(nv: int):
    """Runs whose front axles enter 0.2 s apart (per direction): all on the deck later."""
    return [VehicleRun(Truck7DOF(), V, entry_time=0.2 * (i // 2), direction=1 if i % 2 == 0 else -1,
                       approach=0.0) for i in range(nv)]


def time_per_step(nv: int, nm: int, backend: str, n_steps: int,
                  path: int = 0) -> tuple[float, CoupledSolver]:
    """Seconds per step with every vehicle on the deck; ``path`` forces the kernel's modal
    solve (0 the rule's choice, 1 Woodbury, 2 the n x n matrix)."""
    modes = SimplySupportedModes(L, EI, MBAR, nm)
    s = CoupledSolver(modes, staged(nv), dt=DT, damping=0.02, backend=backend)
    s._solve_path = path
    # advance until every vehicle is on the deck, then time
    t_all_on = 0.2 * ((nv - 1) // 2) + 0.3
    s.advance(int(t_all_on / DT))
    t0 = time.perf_counter()
    s.advance(n_steps)
    return (time.perf_counter() - t0) / n_steps, s


def solve_path(nv: int, nm: int) -> str:
    """Which modal solve the kernel picks (its time model): a truck's left and right wheels
    share mode values, so the rank update has 2 points per truck; values only (nder = 1)."""
    return "woodbury" if _kernel.woodbury_cheaper(2 * nv, nm, 1) else "n x n"


def declared(n_declared: int, stream: bool, n_steps: int = 3000) -> float:
    """Seconds per step with ``n_declared`` trucks declared 4 s apart (one on the deck)."""
    modes = SimplySupportedModes(30.0, 5e9, 1e4, 10)
    runs = [VehicleRun(Truck7DOF(), 20.0, entry_time=0.5 + 4.0 * i, approach=5.0)
            for i in range(n_declared)]
    s = CoupledSolver(modes, runs, dt=DT, damping=0.02, stream=stream)
    s.advance(100)
    t0 = time.perf_counter()
    s.advance(n_steps)
    return (time.perf_counter() - t0) / n_steps


def main():
    import argparse
    ap = argparse.ArgumentParser()
    ap.add_argument("--vehicles", type=int, nargs="+", default=[1, 10, 50])
    ap.add_argument("--modes", type=int, nargs="+", default=[10, 40, 100])
    ap.add_argument("--steps", type=int, default=2000, help="timed steps (500 at 50 vehicles)")
    args = ap.parse_args()
    print(f"B3  scaling, SS span {L:g} m, 7-DOF trucks on the deck, dt = 1 ms; {machine()}")
    time_per_step(2, 10, "numba", 10)  # warm-up
    print(f"{'vehicles':>8s} {'modes':>6s} {'points':>6s} {'chosen us/step':>15s} "
          f"{'woodbury':>9s} {'n x n':>9s} {'rule':>9s} {'faster':>9s} {'numpy us/step':>14s} "
          f"{'kernel vs numpy':>16s}")
    table, dense, wrong = {}, {}, 0
    for nv in args.vehicles:
        for nm in args.modes:
            n_steps = args.steps if nv < 50 else max(1, args.steps // 4)
            best = lambda path: min(time_per_step(nv, nm, "numba", n_steps, path)[0]
                                    for _ in range(3))
            tk, tw, td = best(0), best(1), best(2)
            tn = time_per_step(nv, nm, "numpy", 200)[0] if nv <= 10 else np.nan
            # accuracy: both backends from t = 0 over the first 600 steps
            modes = SimplySupportedModes(L, EI, MBAR, nm)
            h = [CoupledSolver(modes, staged(nv), dt=DT, damping=0.02, backend=b).advance(600)
                 for b in ("numpy", "numba")]
            d = np.abs(h[0].q - h[1].q).max() / np.abs(h[0].q).max()
            table[nv, nm], dense[nv, nm] = tk, td
            faster = "woodbury" if tw < td else "n x n"
            wrong += faster != solve_path(nv, nm) and abs(tw - td) > 0.1 * min(tw, td)
            print(f"{nv:8d} {nm:6d} {2 * nv:6d} {tk * 1e6:15.2f} {tw * 1e6:9.2f} {td * 1e6:9.2f} "
                  f"{solve_path(nv, nm):>9s} {faster:>9s} {tn * 1e6:14.1f} {d:16.1e}")
    print(f"rule picked the slower path by more than 10 % in {wrong} configuration(s)")
    if {10, 50} <= set(args.vehicles):
        for nm in args.modes:
            r = table[50, nm] / table[10, nm]
            rd = dense[50, nm] / dense[10, nm]
            print(f"{nm:3d} modes: 10 -> 50 vehicles costs {r:4.1f}x (proportional: 5x), the "
                  f"n x n path alone {rd:4.1f}x (affine a + b m); chosen cost at 50 = "
                  f"{table[50, nm] / dense[50, nm]:.2f} x the n x n line")
    d1, d75 = declared(1, False), declared(75, False)
    s1, s75 = declared(1, True), declared(75, True)
    print(f"cost follows the deck (10 modes, one truck on the deck): 1 -> 75 declared "
          f"{d1 * 1e6:.1f} -> {d75 * 1e6:.1f} us/step with every run's history "
          f"({d75 / d1:.1f}x), {s1 * 1e6:.1f} -> {s75 * 1e6:.1f} us/step with stream=True "
          f"({s75 / s1:.2f}x)")


if __name__ == "__main__":
    main()
