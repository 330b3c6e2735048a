"""The benchmark scripts run (small sizes) and their accuracy lines hold.

No timing is asserted here (performance targets live in benchmarks/ and docs/performance.md);
this keeps the scripts runnable and checks the accuracy each one prints beside its speed:
B1 against Frýba's series, B2 and B3 kernel against the numpy reference, B4 live recording
against the headless bag.
"""
from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from vbi_ros.physics import _kernel

ROOT = Path(__file__).resolve().parents[1]
needs_numba = pytest.mark.skipif(not _kernel.AVAILABLE, reason="numba not installed")


def _bench(name: str, *args: str, timeout: float = 300, env=None) -> str:
    run = subprocess.run([sys.executable, str(ROOT / "benchmarks" / name), *args],
                         cwd=ROOT, capture_output=True, text=True, timeout=timeout,
                         env=env)
    assert run.returncode == 0, run.stdout + run.stderr
    assert "WARNING: measuring vbi_ros" not in run.stdout, run.stdout
    return run.stdout


def test_b1_every_method_within_a_tenth_of_a_percent_of_fryba():
    out = _bench("bench_b1_peer.py")
    assert "Fryba series peak mid-span deflection: 6.8695 mm" in out
    rows = re.findall(r"^(ours \(numba kernel\)|ours \(numpy reference\)|plain modal Newmark loop"
                      r"|OpenSeesPy 50 elements)\s+\S+\s+(\S+)\s+(\S+)", out, re.M)
    names = {r[0] for r in rows}
    assert {"ours (numpy reference)", "plain modal Newmark loop"} <= names, out
    assert _kernel.AVAILABLE == ("ours (numba kernel)" in names)
    for name, peak, err in rows:
        assert abs(float(err)) <= 0.1, (name, err)   # issue 7: <= 0.1 % peak error
    if "OpenSeesPy 50 elements" not in names:
        assert "OpenSeesPy not available" in out


@needs_numba
def test_b2_kernel_matches_reference_and_marker_bytes_identical():
    out = _bench("bench_b2_hardest.py", "--duration", "2")
    m = re.search(r"max relative difference bridge (\S+), truck (\S+);", out)
    assert m, out
    # the kernel tests' tolerance for accelerations (tests/physics/test_solver_kernel.py:
    # 2e-11 of the peak; both maxima include accelerations); the truck's, recovered from
    # displacements that carry the static sag, measured 2.1-2.3e-11 here: 1e-10 is 5x
    # that and still 4 orders below what a missing or wrong term gives (>= 1e-6)
    assert float(m[1]) <= 2e-11 and float(m[2]) <= 1e-10, out
    assert re.search(r"headless simulate-to-bag: \d+ messages in 23 topics", out), out
    assert "bytes identical: True" in out


@needs_numba
def test_b3_kernel_matches_reference_on_both_modal_solves():
    out = _bench("bench_b3_scaling.py", "--vehicles", "1", "3", "--modes", "6",
                 "--steps", "200")
    # vehicles, modes, points, chosen, woodbury, n x n (us/step), rule, faster, numpy, accuracy
    rows = re.findall(r"^\s+(\d+)\s+(\d+)\s+(\d+)\s+\S+\s+\S+\s+\S+\s+(woodbury|n x n)\s+"
                      r"(?:woodbury|n x n)\s+\S+\s+(\S+)\s*$", out, re.M)
    assert len(rows) == 2, out
    assert {r[3] for r in rows} == {"woodbury", "n x n"}   # 3 trucks, 6 modes: n x n
    for r in rows:
        assert float(r[4]) <= 1e-12, r
    assert "rule picked the slower path" in out and "cost follows the deck" in out


def test_b4_live_run_at_real_time_loses_nothing():
    pytest.importorskip("rclpy")
    env = {**os.environ, "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
    out = _bench("bench_b4_live.py", "--factors", "1", "--duration", "1", env=env,
                 timeout=600)
    assert "highest real_time_factor with zero messages lost: 1 " in out, out


def test_bag_write_bench_runs_and_its_fallback_writes_the_same_bytes():
    out = _bench("bench_bag_write.py", "--messages", "3e4", "--repeat", "1", "--rss", "one")
    assert "fallback bytes identical to the bulk path's: True" in out, out
    assert len(re.findall(r"growth [-+]\d+\.\d+ B/msg", out)) == 1, out
