"""Compile vbi_ros's numba functions once, into numba's on-disk cache, so the first real run
after an install starts in about a second instead of ~13 s of compiling.

``python -m vbi_ros._warmup`` (``scripts/setup`` runs it after installing): a short headless
run of the built-in scenario to a temporary bag, which calls every compiled function of the
default path (solver kernel, sensor rows, the bag writer's gather). Safe to run again: with a
warm cache it takes about a second. The cache lives beside the installed modules
(``__pycache__``; numba uses a user cache directory when that is not writable) and numba
checks it against the sources, so it is never stale.
"""
from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path


def main() -> int:
    t0 = time.perf_counter()
    from vbi_ros import _jit

    if not _jit.AVAILABLE:
        print("vbi_ros._warmup: numba is not installed; nothing to compile", file=sys.stderr)
        return 0
    _jit.COMPILE_NOTICE = None   # this program says what it does itself
    from vbi_ros.bags.headless import write_bag
    from vbi_ros.sim.simulation import Simulation

    sim = Simulation.load("default", overrides=["solver.duration=0.3"])
    with tempfile.TemporaryDirectory() as tmp:
        write_bag(sim, Path(tmp) / "bag", progress=False)
    n = _jit.misses
    what = (f"compiled {n} function{'s' if n != 1 else ''} into numba's cache" if n
            else "every compiled function was already in numba's cache")
    print(f"vbi_ros._warmup: {what}; ready in {time.perf_counter() - t0:.1f} s",
          file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
