"""vbi_ros/_malloc.py: the allocator setting vbi_ros's programs run with (never on import)."""
from __future__ import annotations

import os
import sys

import pytest
from fresh_python import run_python

CODE = ("import vbi_ros.sim.simulation, vbi_ros.bags.headless\n"
        "from vbi_ros import _malloc\n"
        "before = _malloc.status()\n"
        "print(before, _malloc.tune(), _malloc.status(), _malloc.tune())\n")


def _run(env_extra: dict) -> list[str]:
    env = {k: v for k, v in os.environ.items() if k != "VBI_ROS_MALLOC"}
    return run_python(CODE, env={**env, **env_extra}, timeout=120).split()


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="glibc only")
def test_tune_sets_glibc_thresholds_once_and_import_alone_does_not():
    import ctypes
    if not hasattr(ctypes.CDLL(None), "mallopt"):
        pytest.skip("no mallopt (not glibc)")
    # importing the library leaves the allocator alone; tune() takes effect, once
    assert _run({}) == ["default", "True", "tuned", "True"]


def test_opt_out_by_environment():
    assert _run({"VBI_ROS_MALLOC": "default"}) == ["default", "False", "default", "False"]


def test_the_command_the_nodes_and_sweep_workers_tune(monkeypatch, tmp_path):
    from vbi_ros import _malloc
    from vbi_ros.cli import main as cli
    from vbi_ros.errors import VbiError
    from vbi_ros.sweep import runner
    calls = []
    monkeypatch.setattr(_malloc, "tune", lambda: calls.append(1) or True)
    assert cli.main(["scenario", "list"]) == 0
    assert len(calls) == 1
    res = runner.execute_run({"hash": "0" * 16, "run_id": "r0", "scenario": {"bad": 1},
                              "bag": str(tmp_path / "bag"), "out": str(tmp_path),
                              "token": "", "compression": "none"})
    assert res["status"] == "failed" and len(calls) == 2   # never raises; tuned first
    process = pytest.importorskip("vbi_ros.ros.process")

    def make_node():
        raise VbiError("no node")
    assert process.run_node("test_node", [], make_node, lambda node, stopped: 0) == 2
    assert len(calls) == 3
