"""B3: wall time per step against the number of vehicles on the bridge and of modes.

A 200 m simply supported span (closed-form modes), 7-DOF trucks spaced 4 m apart in two
lanes/directions so that all of them are on the deck during the timed steps; 1, 10, 50
vehicles x 10, 40, 100 modes, numba kernel (and the numpy reference at 1 and 10 vehicles).
The kernel eliminates each truck's 7 DOFs with its constant block inverse and solves the modal
system as diagonal + a low-rank term with 2 points per truck (the left and right wheels of an
axle share mode values), by whichever is cheaper in flops: Woodbury in point quantities,
O(n m^2 + m^3) for m points and n modes, or the n x n matrix, O(n^2 m + n^3). The second is
linear in the vehicles, so the cost per step stays under a + b * vehicles; below m ~ n the
Woodbury path is cheaper still (the `solve` column says which path ran; the n x n column
times that path forced, to show its line).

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
    solve (0 the cheaper by flops, 2 the n x n matrix)."""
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
    """Which modal solve the kernel picks (its own flop rule): a truck's left and right wheels
    share mode values, so the rank update has 2 points per truck."""
    return "woodbury" if _kernel.woodbury_cheaper(2 * nv, nm) else "n x n"


def main():
    import argparse
    ap = argparse.ArgumentParser()
    ap.add_argument("--vehicles", type=int, nargs="+", default=[1, 10, 50])
    ap.add_argument("--modes", type=int, nargs="+", default=[10, 40, 100])
    ap.add_argument("--steps", type=int, default=2000, help="timed steps (500 at 50 vehicles)")
    args = ap.parse_args()
    print(f"B3  scaling, SS span {L:g} m, 7-DOF trucks on the deck, dt = 1 ms; {machine()}")
    time_per_step(2, 10, "numba", 10)  # warm-up
    print(f"{'vehicles':>8s} {'modes':>6s} {'wheels':>6s} {'kernel us/step':>15s} "
          f"{'numpy us/step':>14s} {'kernel vs numpy':>16s} {'solve':>9s} {'n x n us/step':>14s}")
    table, dense = {}, {}
    for nv in args.vehicles:
        for nm in args.modes:
            n_steps = args.steps if nv < 50 else max(1, args.steps // 4)
            tk, sk = min((time_per_step(nv, nm, "numba", n_steps) for _ in range(3)),
                         key=lambda r: r[0])
            on = sum(int(np.any((st.contact_x >= 0) & (st.contact_x <= L))) for st in sk.vehicle_states)
            tn = time_per_step(nv, nm, "numpy", 200)[0] if nv <= 10 else np.nan
            # accuracy: both backends from t = 0 over the first 600 steps
            modes = SimplySupportedModes(L, EI, MBAR, nm)
            h = [CoupledSolver(modes, staged(nv), dt=DT, damping=0.02, backend=b).advance(600)
                 for b in ("numpy", "numba")]
            d = np.abs(h[0].q - h[1].q).max() / np.abs(h[0].q).max()
            table[nv, nm] = tk
            dense[nv, nm] = (tk if solve_path(nv, nm) == "n x n" else
                             min(time_per_step(nv, nm, "numba", n_steps, path=2)[0]
                                 for _ in range(3)))
            print(f"{nv:8d} {nm:6d} {4 * nv:6d} {tk * 1e6:15.2f} {tn * 1e6:14.1f} "
                  f"{d:16.1e} {solve_path(nv, nm):>9s} {dense[nv, nm] * 1e6:14.2f}"
                  f"   ({on} on deck)")
    if not {10, 50} <= set(args.vehicles):
        return
    for nm in args.modes:
        r = table[50, nm] / table[10, nm]
        rd = dense[50, nm] / dense[10, nm]
        print(f"{nm:3d} modes: 10 -> 50 vehicles costs {r:4.1f}x (linear: 5x), the n x n path "
              f"alone {rd:4.1f}x; {(table[50, nm] - table[10, nm]) / 40 * 1e6:.2f} us/step per "
              f"extra vehicle")
    print("(below ~1 point per mode the Woodbury path is cheaper than the n x n one, so the "
          "cost stays under the n x n path's a + b * vehicles line)")


if __name__ == "__main__":
    main()
