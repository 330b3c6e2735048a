"""The package installs like a ROS 2 package: a plain (non-editable) ``pip install .`` puts the
ament index marker, package.xml and the executables where ``ros2 run`` looks for them.

ros2cli resolves ``ros2 run vbi_ros <exe>`` as ``get_package_prefix('vbi_ros')`` (searching
``AMENT_PREFIX_PATH``) -> the one executable file named ``<exe>`` under ``<prefix>/lib/vbi_ros``.
This test does exactly that in a fresh virtual environment.
"""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
import sysconfig
import venv
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
EXECUTABLES = ("sim_node", "recorder_node", "play", "monitor_node")

pytest.importorskip("ament_index_python")


@pytest.fixture(scope="module")
def fresh_prefix(tmp_path_factory) -> Path:
    """A new venv with vbi_ros installed from a wheel built from this checkout.

    Dependencies are not downloaded again: a .pth file lets the new venv see the running
    environment's site-packages (numpy, rclpy, ...); vbi_ros itself comes only from the wheel.
    """
    tmp = tmp_path_factory.mktemp("install")
    src = tmp / "src"  # build from a copy: building writes build/ and *.egg-info
    skip = shutil.ignore_patterns(".git", ".venv", "build", "*.egg-info", "__pycache__",
                                  ".pytest_cache", ".mypy_cache")
    shutil.copytree(REPO, src, ignore=lambda d, names: skip(d, names) | (
        {"bags"} if Path(d) == REPO else set()))  # the sample bags, not vbi_ros/bags
    wheels = tmp / "wheels"
    build = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q",
         "-w", str(wheels), str(src)],
        capture_output=True, text=True, cwd=tmp)
    assert build.returncode == 0, build.stderr
    (wheel,) = wheels.glob("vbi_ros-*.whl")
    prefix = tmp / "venv"
    venv.EnvBuilder(with_pip=False).create(prefix)
    site = Path(sysconfig.get_path("purelib", vars={"base": str(prefix), "platbase": str(prefix)}))
    site.mkdir(parents=True, exist_ok=True)
    (site / "_deps.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    inst = subprocess.run(
        [sys.executable, "-m", "pip", "install", "--no-deps", "--ignore-installed", "-q",
         "--prefix", str(prefix),
         str(wheel)], capture_output=True, text=True, cwd=tmp)
    assert inst.returncode == 0, inst.stderr
    return prefix


def _resolve(prefix: Path, exe: str) -> Path:
    """ros2cli's lookup (ros2run.api.get_executable_path), with AMENT_PREFIX_PATH=prefix."""
    code = (
        "import os, sys\n"
        "from ament_index_python.packages import get_package_prefix\n"
        "p = get_package_prefix('vbi_ros')\n"
        f"d = os.path.join(p, 'lib', 'vbi_ros')\n"
        f"hits = [os.path.join(d, f) for f in os.listdir(d) if f == {exe!r}"
        " and os.access(os.path.join(d, f), os.X_OK)]\n"
        "assert len(hits) == 1, hits\n"
        "print(hits[0])\n")
    env = dict(os.environ, AMENT_PREFIX_PATH=str(prefix))
    out = subprocess.run([str(prefix / "bin" / "python"), "-c", code], env=env,
                         capture_output=True, text=True, cwd="/")
    assert out.returncode == 0, out.stderr
    return Path(out.stdout.strip())


def test_ament_marker_and_package_xml_installed(fresh_prefix):
    assert (fresh_prefix / "share/ament_index/resource_index/packages/vbi_ros").is_file()
    xml = (fresh_prefix / "share/vbi_ros/package.xml").read_text()
    assert "<name>vbi_ros</name>" in xml and "ament_python" in xml
    # where `ros2 launch vbi_ros demo.launch.py` and `$(find-pkg-share vbi_ros)/config` look
    assert (fresh_prefix / "share/vbi_ros/launch/demo.launch.py").is_file()
    assert (fresh_prefix / "share/vbi_ros/launch/demo.launch.xml").is_file()
    assert (fresh_prefix / "share/vbi_ros/config/vbi_ros.yaml").is_file()


@pytest.mark.parametrize("exe", EXECUTABLES)
def test_ros2_run_resolves_and_runs(fresh_prefix, exe):
    path = _resolve(fresh_prefix, exe)
    assert path == fresh_prefix / "lib" / "vbi_ros" / exe
    # Run it as ros2 run would (directly, not through a shell), from a neutral directory so
    # the checkout is not importable: the code must come from the installed wheel.
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["AMENT_PREFIX_PATH"] = str(fresh_prefix)
    run = subprocess.run([str(path), "--help"], env=env, capture_output=True, text=True,
                         cwd="/", timeout=60)
    assert run.returncode == 0, run.stderr
    assert "usage" in run.stdout.lower()
    loc = subprocess.run([str(fresh_prefix / "bin" / "python"), "-c",
                          "import vbi_ros; print(vbi_ros.__file__)"],
                         env=env, capture_output=True, text=True, cwd="/")
    assert str(fresh_prefix) in loc.stdout, loc.stdout + loc.stderr


def test_installed_package_finds_its_contract_and_presets(fresh_prefix):
    """Outside the checkout the contract comes from share/vbi_ros/msg_schemas and the
    presets from the installed package data."""
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VBI_ROS_MSG_SCHEMAS")}
    code = ("from vbi_ros.bags.schemas import SCHEMA_DIR; print(SCHEMA_DIR)\n"
            "from vbi_ros.bags.contract import load_contract; print(len(load_contract().topics))\n"
            "from vbi_ros.sim.scenario import load_scenario; print(load_scenario('default').name)")
    out = subprocess.run([str(fresh_prefix / "bin" / "python"), "-c", code], env=env,
                         capture_output=True, text=True, cwd="/")
    assert out.returncode == 0, out.stderr
    schema_dir, n_topics, name = out.stdout.split()
    assert schema_dir == str(fresh_prefix / "share" / "vbi_ros" / "msg_schemas")
    assert int(n_topics) >= 10 and name == "default"


def test_installed_package_has_the_reproduce_report_template(fresh_prefix):
    """vbi-ros reproduce's report prose (vbi_ros/reproduce/template.md) is package data."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    code = ("import vbi_ros.reproduce.report as r; t = r.load_template()\n"
            "print(r.__file__); print(len(t.snippets), 'Reproducing' in t.body)")
    out = subprocess.run([str(fresh_prefix / "bin" / "python"), "-c", code], env=env,
                         capture_output=True, text=True, cwd="/")
    assert out.returncode == 0, out.stderr
    path, n, found = out.stdout.split()
    assert path.startswith(str(fresh_prefix)) and int(n) >= 10 and found == "True"


def test_installed_package_is_marked_typed(fresh_prefix):
    """PEP 561: the installed package carries py.typed, so type checkers read its annotations."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    code = "import pathlib, vbi_ros; print(pathlib.Path(vbi_ros.__file__).with_name('py.typed'))"
    out = subprocess.run([str(fresh_prefix / "bin" / "python"), "-c", code], env=env,
                         capture_output=True, text=True, cwd="/")
    assert out.returncode == 0, out.stderr
    marker = Path(out.stdout.strip())
    assert marker.is_relative_to(fresh_prefix) and marker.is_file(), marker
