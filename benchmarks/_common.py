"""Shared helpers of the benchmarks (timing, machine line, the B2 scenario)."""
from __future__ import annotations

import os
import platform
import time

import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# the benchmarks run as vbi_ros's programs (the vbi-ros command, the nodes, sweep workers) do:
# freed memory kept for reuse (vbi_ros/_malloc.py; VBI_ROS_MALLOC=default measures without)
from vbi_ros import _malloc  # noqa: E402

_malloc.tune()


def best(fn, repeat: int = 5) -> tuple[float, object]:
    """(best wall time s over ``repeat`` runs, result of the last run)."""
    out, res = [], None
    for _ in range(repeat):
        t = time.perf_counter()
        res = fn()
        out.append(time.perf_counter() - t)
    return min(out), res


def machine() -> str:
    """One line: CPU model, cores, Python, numpy, numba (if any), and a warning when the
    vbi_ros being measured is not this checkout's (a non-editable install shadows it)."""
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    try:
        import numba
        nb = f"numba {numba.__version__}"
    except ImportError:
        nb = "no numba"
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    import vbi_ros
    here = os.path.dirname(os.path.abspath(vbi_ros.__file__ or "?"))
    src = ("" if here == os.path.join(REPO, "vbi_ros") else
           f"; WARNING: measuring vbi_ros in {here}, not this checkout (pip install -e .)")
    return (f"{cpu}, {os.cpu_count()} cores, Python {platform.python_version()}, "
            f"numpy {np.__version__}, {nb}, malloc {_malloc.status()}; load average "
            f"{load:.2f}{src}")


def b2_scenario(n_modes: int = 20, duration: float = 10.0, road: str | None = None):
    """The B2 case: paper-ex3-3cracks, 7-DOF truck, ``n_modes`` modes, dt = 1 ms,
    ``duration`` s; 12 bridge sensors at 200 Hz (displacement, accelerometer and strain at
    four stations) and the vehicle topics at 100 Hz (body IMU, 4 contact forces, odometry,
    two axle IMUs). ``road``: None keeps the preset's smooth road, else an ISO class letter."""
    import yaml

    from vbi_ros.sim import scenario as sc

    data = yaml.safe_load(sc.preset_text("paper-ex3-3cracks"))
    data["bridge"]["n_modes"] = n_modes
    data["solver"]["duration"] = duration
    if road is not None:
        data["road"] = {"type": "rough", "class": road}
    data["sensors"] = [s for s in data["sensors"]
                       if s["type"] in ("body_accelerometer", "contact_force")]
    for i, x in enumerate((17.5, 30.0, 60.0, 90.0)):
        for t in ("displacement", "accelerometer", "strain_gauge"):
            data["sensors"].append({"id": f"{t}_{i}", "type": t, "x": x, "rate": 200.0})
    data["sensors"] += [
        {"id": "truck1_odom", "type": "odometry", "vehicle": "truck1", "rate": 100.0},
        {"id": "truck1_axle1", "type": "axle_accelerometer", "vehicle": "truck1", "axle": 0,
         "rate": 100.0},
        {"id": "truck1_axle2", "type": "axle_accelerometer", "vehicle": "truck1", "axle": 1,
         "rate": 100.0}]
    return sc.scenario_from_dict(data, source="B2")
