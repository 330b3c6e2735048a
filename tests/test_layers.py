"""The layers of the package (docs/DESIGN.md): physics -> sim -> bags -> application tier
(plots, reproduce, sweep, shm) -> ros -> cli.

A module may import vbi_ros modules of its own layer or below, never above; nothing below
``vbi_ros.ros`` imports ROS (rclpy, rosidl, message packages). Checked two ways: statically
(every import statement, function-level ones included) and by running the physics, a
simulation and a headless bag in a fresh interpreter where importing ROS fails. Each part's
third-party libraries are listed (``THIRD_PARTY``); optional ones (numba, dask, ...) only in
the modules listed in ``OPTIONAL`` and only lazily.
"""
from __future__ import annotations

import ast
import sys
from pathlib import Path

import pytest
from fresh_python import run_python

PKG = Path(__file__).resolve().parents[1] / "vbi_ros"
# rank of each part; shared helpers (errors, _yaml, _malloc, _gc, _files, _cache, _jit, the preset files'
# package scenarios) sit at the bottom; _warmup is a program (runs a headless bag)
RANK = {"errors": 0, "_yaml": 0, "_malloc": 0, "_gc": 0, "_files": 0, "_cache": 0, "_jit": 0,
        "scenarios": 0,
        "_warmup": 5, "physics": 1, "sim": 2, "bags": 3, "plots": 3, "reproduce": 3,
        "sweep": 3, "shm": 3, "ros": 4, "cli": 5, "__main__": 5, "__init__": 0,
        "__version__": 0}
ROS_PACKAGES = {"rclpy", "rosidl_runtime_py", "rosidl_parser", "rosbag2_py", "std_msgs",
                "sensor_msgs", "geometry_msgs", "nav_msgs", "diagnostic_msgs", "rosgraph_msgs",
                "std_srvs", "visualization_msgs", "builtin_interfaces", "ament_index_python",
                "rcl_interfaces"}
ROS_OK = RANK["ros"]   # ros and above may import ROS (cli only lazily, to report it missing)


def _part(path: Path) -> str:
    rel = path.relative_to(PKG)
    return rel.parts[0] if len(rel.parts) > 1 else rel.stem


def _imports(path: Path):
    tree = ast.parse(path.read_text(), filename=str(path))
    pkg = ["vbi_ros", *path.relative_to(PKG).parts[:-1]]
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                yield node.lineno, a.name
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = ".".join(pkg[:len(pkg) - node.level + 1])
                mod = f"{base}.{node.module}" if node.module else base
            else:
                mod = node.module or ""
            yield node.lineno, mod
            if mod == "vbi_ros":     # from vbi_ros import errors, _yaml
                for a in node.names:
                    yield node.lineno, f"vbi_ros.{a.name}"


SOURCES = sorted(p for p in PKG.rglob("*.py") if "__pycache__" not in p.parts)


def test_every_part_has_a_rank():
    assert {_part(p) for p in SOURCES} <= set(RANK)


@pytest.mark.parametrize("path", SOURCES, ids=lambda p: str(p.relative_to(PKG)))
def test_imports_go_down_the_layers(path):
    here = RANK[_part(path)]
    for line, mod in _imports(path):
        top = mod.split(".")[0]
        if top == "vbi_ros" and "." in mod:
            there = RANK[mod.split(".")[1]]
            assert there <= here, f"{path.name}:{line} imports {mod} (a layer above)"
        if top in ROS_PACKAGES:
            assert here >= ROS_OK, f"{path.name}:{line} imports {mod} below vbi_ros.ros"


# the application tier (rank 3) sits side by side: none of its packages imports another,
# except reproduce drawing with plots (docs/DESIGN.md)
APPLICATION_TIER = {"plots", "reproduce", "sweep", "shm"}
APPLICATION_USES = {"reproduce": {"plots"}, "shm": {"plots"}}


@pytest.mark.parametrize("path", [p for p in SOURCES if _part(p) in APPLICATION_TIER],
                         ids=lambda p: str(p.relative_to(PKG)))
def test_application_tier_packages_sit_side_by_side(path):
    here = _part(path)
    for line, mod in _imports(path):
        parts = mod.split(".")
        if parts[0] == "vbi_ros" and len(parts) > 1 and parts[1] in APPLICATION_TIER:
            assert parts[1] == here or parts[1] in APPLICATION_USES.get(here, set()), \
                f"{path.name}:{line} imports {mod} (another application-tier package)"


BLOCK_ROS = r"""
import importlib.abc, sys
ROS = set(sys.argv[1].split(","))
class Block(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in ROS:
            raise ImportError(f"{name} is blocked: ROS is not installed here")
sys.meta_path.insert(0, Block())
import pkgutil, tempfile, pathlib
import vbi_ros
for layer in ("physics", "sim", "bags", "plots", "sweep"):
    mod = __import__(f"vbi_ros.{layer}", fromlist=["x"])
    for info in pkgutil.walk_packages(mod.__path__, f"vbi_ros.{layer}."):
        __import__(info.name)
from vbi_ros.sim.simulation import Simulation
from vbi_ros.sim.scenario import load_scenario
from vbi_ros.bags.headless import write_bag
from vbi_ros.bags.reader import load
scn = load_scenario(sys.argv[2], overrides=["solver.duration=0.3"])
out = pathlib.Path(tempfile.mkdtemp()) / "bag"
info = write_bag(Simulation(scn), out, progress=False)
bag = load(out)
assert sum(info["messages"].values()) > 0 and bag.topics
assert not any(m.split(".")[0] in ROS for m in sys.modules), sorted(m for m in sys.modules if m.split(".")[0] in ROS)
print("ok", sum(info["messages"].values()))
"""


def test_physics_sim_and_bags_run_without_ros():
    small = Path(__file__).resolve().parent / "data" / "small.yaml"
    out = run_python(BLOCK_ROS, ",".join(sorted(ROS_PACKAGES)), small, timeout=300)
    assert out.startswith("ok ")


# ----------------------------------------------------------------------------- third party
# The third-party libraries each part may import (docs/DESIGN.md, "Layers"), derived from the
# code and the dependencies in pyproject.toml; a layer inherits the libraries of the layers it
# imports. ``OPTIONAL`` libraries (extras, or a dependency's own dependency) may be imported
# only where listed, and only lazily: inside a function, or at module level inside a ``try``
# whose handler catches ImportError (so the module imports without them).
PHYSICS_THIRD_PARTY = {"numpy", "scipy"}
SIM_THIRD_PARTY = PHYSICS_THIRD_PARTY | {"pydantic", "pydantic_core", "annotated_types", "yaml"}
BAGS_THIRD_PARTY = SIM_THIRD_PARTY | {"rosbags", "mcap"}
ROS_THIRD_PARTY = BAGS_THIRD_PARTY | ROS_PACKAGES
PLOTS_THIRD_PARTY = BAGS_THIRD_PARTY | {"matplotlib"}
THIRD_PARTY = {
    "errors": set(), "_malloc": set(), "_gc": set(), "_files": set(), "__init__": set(), "__version__": set(),
    "_cache": {"numpy"}, "_jit": set(), "scenarios": set(),
    "_warmup": PHYSICS_THIRD_PARTY,   # a program: runs a small headless bag
    "_yaml": {"yaml"},
    "physics": PHYSICS_THIRD_PARTY,
    "sim": SIM_THIRD_PARTY,
    "bags": BAGS_THIRD_PARTY,
    "plots": PLOTS_THIRD_PARTY,
    "reproduce": PLOTS_THIRD_PARTY,
    "sweep": BAGS_THIRD_PARTY,
    # the ROS-free SHM harness: matplotlib for the score figure; its OMA library is optional
    "shm": PLOTS_THIRD_PARTY,
    "ros": ROS_THIRD_PARTY,
    "cli": PLOTS_THIRD_PARTY,
    "__main__": set(),
}
#: optional libraries: {library: modules (paths below vbi_ros/) allowed to import it lazily}
OPTIONAL = {
    "numba": {"_jit.py", "bags/_gather.py"},   # the compiled paths (numba's njit: _jit)
    "dask": {"sweep/runner.py"},                          # extra "sweep"
    "PIL": {"reproduce/figures.py"},                      # matplotlib's own dependency
    "pyoma2": {"shm/identify.py"},                        # extra "shm": modal identification
    # the cli reports a missing ROS in one line (vbi-ros demo / play), so only lazily
    **{ros: {"cli/demo.py", "cli/play.py"} for ros in ROS_PACKAGES},
}
MONITORING_BLOCKS = ("traffic.py", "environment.py", "ambient.py", "damage.py")


def _catches_import_error(node: ast.Try) -> bool:
    names = {"ImportError", "ModuleNotFoundError", "Exception", "BaseException"}
    for h in node.handlers:
        kinds = h.type.elts if isinstance(h.type, ast.Tuple) else [h.type]
        if h.type is None or any(isinstance(k, ast.Name) and k.id in names for k in kinds):
            return True
    return False


def _third_party_imports(path: Path):
    """(line, top-level module, lazy) of every non-stdlib, non-vbi_ros import in ``path``;
    ``lazy``: inside a function, in the body of a try that catches ImportError, or inside an
    ``if`` after such a guarded import of the same library (``if AVAILABLE: from numba...``)."""
    out = []
    guarded = set()

    def visit(node, lazy, in_if=False):
        for child in ast.iter_child_nodes(node):
            here = lazy or isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda))
            if isinstance(child, ast.Try) and _catches_import_error(child):
                for stmt in child.body:
                    visit(ast.Module(body=[stmt], type_ignores=[]), True, in_if)
                for part in (child.handlers, child.orelse, child.finalbody):
                    for stmt in part:
                        visit(ast.Module(body=[stmt], type_ignores=[]), lazy, in_if)
                continue
            names = []
            if isinstance(child, ast.Import):
                names = [a.name for a in child.names]
            elif isinstance(child, ast.ImportFrom) and not child.level:
                names = [child.module or ""]
            for mod in names:
                top = mod.split(".")[0]
                if top not in ("", "vbi_ros", "__future__") and top not in sys.stdlib_module_names:
                    if here and not in_if:
                        guarded.add(top)
                    out.append((child.lineno, top, here or (in_if and top in guarded)))
            visit(child, here, in_if or isinstance(child, ast.If))

    visit(ast.parse(path.read_text(), filename=str(path)), False)
    return out


def test_every_part_has_its_third_party_list():
    assert set(RANK) <= set(THIRD_PARTY) and {_part(p) for p in SOURCES} <= set(THIRD_PARTY)


@pytest.mark.parametrize("path", SOURCES, ids=lambda p: str(p.relative_to(PKG)))
def test_third_party_imports_per_layer(path):
    rel = path.relative_to(PKG).as_posix()
    allowed = THIRD_PARTY[_part(path)]
    for line, top, lazy in _third_party_imports(path):
        if top in OPTIONAL and rel in OPTIONAL[top]:
            assert lazy, f"{rel}:{line} imports {top} at import time; it is optional: import " \
                         "it inside a function or a try/except ImportError"
            continue
        assert top in allowed, (f"{rel}:{line} imports {top}; {_part(path)} may import "
                                f"{sorted(allowed)} (and {sorted(k for k, v in OPTIONAL.items() if rel in v)} lazily)")


def test_the_checker_sees_lazy_and_guarded_imports(tmp_path):
    """The walker itself: a function-level import and a guarded one are lazy, others not."""
    src = tmp_path / "m.py"
    src.write_text("import numpy\ntry:\n    import numba\nexcept ImportError:\n    numba = None\n"
                   "try:\n    import dask\nexcept KeyError:\n    pass\n"
                   "def f():\n    from rclpy.node import Node\n    import os\n"
                   "class C:\n    def g(self):\n        import matplotlib.pyplot\n"
                   "if numba:\n    from numba.core import types\nif dask:\n    import dask.array\n")
    assert _third_party_imports(src) == [(1, "numpy", False), (3, "numba", True),
                                         (7, "dask", False), (11, "rclpy", True),
                                         (15, "matplotlib", True), (17, "numba", True),
                                         (19, "dask", False)]


@pytest.mark.parametrize("name", MONITORING_BLOCKS)
def test_monitoring_building_blocks_use_numpy_scipy_and_physics_only(name):
    """... and the project's errors (vbi_ros/errors.py: no imports at all), which every
    physics module raises for bad input."""
    path = PKG / "physics" / name
    for line, mod in _imports(path):
        top = mod.split(".")[0]
        if top == "vbi_ros":
            assert mod.startswith("vbi_ros.physics.") or mod == "vbi_ros.errors", \
                f"{name}:{line} imports {mod}"
        elif top and top not in sys.stdlib_module_names:
            assert top in PHYSICS_THIRD_PARTY, f"{name}:{line} imports {mod}"
