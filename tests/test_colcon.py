"""The package builds in a colcon workspace with colcon from PyPI (the ``test`` extra:
colcon-core, colcon-ros, colcon-python-setup-py, colcon-bash, ... with ament_package), and
``ros2 run vbi_ros sim_node`` then resolves and runs from the workspace's ``install/``.

ros2cli's ``ros2 run PKG EXE`` is ``get_package_prefix(PKG)`` (the first prefix on
``AMENT_PREFIX_PATH`` holding the ament index marker) -> the one executable named EXE under
``<prefix>/lib/PKG``; it runs it with the environment the user sourced. This test sources
``install/setup.bash`` as a user does, resolves the executable that way and runs it (a short
scenario, flat out) from a neutral directory, so the code must come from the workspace.

``--symlink-install`` with setuptools >= 80 (what a fresh venv gets) falls back to a full
install (setuptools' ``develop`` lost ``--editable``; colcon says so in its log); with older
setuptools (Ubuntu 24.04's 68.1) colcon's ``setup.py develop`` path runs, which setup.py
supports (checked by hand; see the README).
"""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from fresh_python import run_python

pytest.importorskip("colcon_core")
pytest.importorskip("colcon_ros")
pytest.importorskip("ament_index_python")

REPO = Path(__file__).resolve().parents[1]
SMALL = REPO / "tests" / "data" / "small.yaml"
BIN = Path(sys.executable).parent
INSTALLED = ("share/ament_index/resource_index/packages/vbi_ros", "share/vbi_ros/package.xml",
             "share/vbi_ros/launch/demo.launch.py", "share/vbi_ros/config/vbi_ros.yaml",
             "share/vbi_ros/msg_schemas/contract.yaml", "lib/vbi_ros/sim_node",
             "lib/vbi_ros/recorder_node", "lib/vbi_ros/play")


def _copy_checkout(dst: Path) -> None:
    skip = shutil.ignore_patterns(".git", ".venv", "build", "install", "log", "*.egg-info",
                                  "__pycache__", ".pytest_cache", ".ruff_cache")
    shutil.copytree(REPO, dst, ignore=lambda d, names: skip(d, names) | (
        {"bags", "out", "tmp"} if Path(d) == REPO else set()))


def _sourced_env(ws: Path) -> dict[str, str]:
    """The environment after ``source install/setup.bash`` (with this venv on PATH, as an
    activated venv has it: the lib/vbi_ros shims run ``python3`` from PATH)."""
    base = {k: v for k, v in os.environ.items()
            if k not in ("PYTHONPATH", "AMENT_PREFIX_PATH", "COLCON_PREFIX_PATH")}
    base["PATH"] = f"{BIN}{os.pathsep}{base.get('PATH', '')}"
    out = subprocess.run(["bash", "-c", f"source {ws / 'install' / 'setup.bash'} && env -0"],
                         env=base, capture_output=True, check=True, cwd=ws)
    return dict(item.split("=", 1) for item in out.stdout.decode().split("\0") if "=" in item)


@pytest.fixture(scope="module", params=["", "--symlink-install"], ids=["install", "symlink"])
def workspace(request, tmp_path_factory) -> Path:
    ws = tmp_path_factory.mktemp("ws")
    _copy_checkout(ws / "src" / "vbi_ros")
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "AMENT_PREFIX_PATH")}
    env["PATH"] = f"{BIN}{os.pathsep}{env.get('PATH', '')}"
    cmd = [str(BIN / "colcon"), "build", "--event-handlers", "console_direct-"]
    if request.param:
        cmd.append(request.param)
    build = subprocess.run(cmd, cwd=ws, env=env, capture_output=True, text=True, timeout=300)
    assert build.returncode == 0, build.stdout + build.stderr
    assert "Summary: 1 package finished" in build.stdout, build.stdout
    return ws


def test_colcon_installs_the_ros_layout(workspace):
    prefix = workspace / "install" / "vbi_ros"
    for rel in INSTALLED:
        assert (prefix / rel).exists(), rel
    assert os.access(prefix / "lib/vbi_ros/sim_node", os.X_OK)
    assert "<build_type>ament_python</build_type>" in (prefix / "share/vbi_ros/package.xml"
                                                       ).read_text()


def test_ros2_run_sim_node_from_the_workspace(workspace, tmp_path):
    env = _sourced_env(workspace)
    prefix = workspace / "install" / "vbi_ros"
    assert str(prefix) in env["AMENT_PREFIX_PATH"].split(os.pathsep)
    resolve = (
        "import os\n"
        "from ament_index_python.packages import get_package_prefix\n"
        "d = os.path.join(get_package_prefix('vbi_ros'), 'lib', 'vbi_ros')\n"
        "hits = [os.path.join(d, f) for f in os.listdir(d)\n"
        "        if f == 'sim_node' and os.access(os.path.join(d, f), os.X_OK)]\n"
        "assert len(hits) == 1, hits\n"
        "print(hits[0])\n")
    exe = Path(run_python(resolve, env=env, cwd="/").strip())
    assert exe == prefix / "lib" / "vbi_ros" / "sim_node"
    where = subprocess.run(["python3", "-c", "import vbi_ros; print(vbi_ros.__file__)"],
                           env=env, capture_output=True, text=True, cwd="/")
    assert str(workspace) in where.stdout, where.stdout + where.stderr  # not the checkout
    env["ROS_DOMAIN_ID"] = str(150 + os.getpid() % 50)
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    # the workspace's copy of the sources has no numba cache yet (it is keyed by file path):
    # interpret the compiled functions and keep the run short, instead of compiling them all
    env["NUMBA_DISABLE_JIT"] = "1"
    run = subprocess.run([str(exe), "--ros-args", "-p", f"scenario:={SMALL}",
                          "-p", "real_time_factor:=0", "-p", "publish_markers:=false",
                          "-p", "set:=['solver.duration=0.2']"],
                         env=env, capture_output=True, text=True, cwd=tmp_path, timeout=180)
    log = run.stdout + run.stderr
    assert run.returncode == 0, log
    assert "scenario 'small'" in log and "run finished at sim time 0.200 s" in log, log
