"""A user's mistake and a bug do not look the same (docs/DESIGN.md, "Errors for users").

The physics and the sensor models raise :class:`vbi_ros.errors.InputError` (a ConfigError,
and still a ValueError) for bad input; the simulation names the scenario part it came from;
the command line prints it as ``vbi-ros: error: ...``, exit 2. Anything else, a ValueError
from numpy inside the solver included, is an internal failure: ``vbi-ros: internal error:
...``, exit 1, and ``--debug`` shows its traceback."""
from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

from vbi_ros.cli.main import main
from vbi_ros.errors import ConfigError, InputError, VbiError

ROOT = Path(__file__).resolve().parents[2]
SMALL = str(ROOT / "tests" / "data" / "small.yaml")
NUMPY_MESSAGE = "operands could not be broadcast together with shapes (3,) (4,)"

#: numpy, every function of which raises the ValueError numpy raises for mismatched shapes:
#: installed as ``vbi_ros.physics.solver.np``, the solver fails inside, as a bug would
FAILING_NUMPY = f"""
import numpy as _np
class FailingNumpy:
    def __getattr__(self, name):
        real = getattr(_np, name)
        if callable(real) and not isinstance(real, type):
            def fail(*args, **kwargs):
                raise ValueError({NUMPY_MESSAGE!r})
            return fail
        return real
"""


def _failing_numpy():
    ns: dict = {}
    exec(FAILING_NUMPY, ns)
    return ns["FailingNumpy"]()


def test_input_error_is_a_config_error_and_a_value_error():
    assert issubclass(InputError, ConfigError) and issubclass(InputError, VbiError)
    assert issubclass(InputError, ValueError)   # what the models raised before


@pytest.mark.parametrize("make", [
    lambda: __import__("vbi_ros.physics.crack", fromlist=["x"]).Crack(x=1.0, depth=-0.1),
    lambda: __import__("vbi_ros.physics.roughness", fromlist=["x"]).class_gd("Z"),
    lambda: __import__("vbi_ros.physics.modal_basis", fromlist=["x"])
    .SimplySupportedModes(-1.0, 1e9, 1e3, 3),
    lambda: __import__("vbi_ros.physics.solver", fromlist=["x"]).CoupledSolver(
        __import__("vbi_ros.physics.modal_basis", fromlist=["x"])
        .SimplySupportedModes(20.0, 1e9, 1e3, 3), dt=-1.0),
    lambda: __import__("vbi_ros.physics.traffic", fromlist=["x"]).Lane(name="", direction=1, rate=None, fleet=None),
    lambda: __import__("vbi_ros.sim.sensors", fromlist=["x"]).SignalChain(1000.0, 300.0, 1),
], ids=["crack", "roughness", "modes", "solver", "traffic", "sensor"])
def test_the_models_raise_input_error_for_bad_input(make):
    with pytest.raises(InputError):
        make()


#: the raises of a ValueError that stay one: internal invariants and local control flow
INTERNAL_VALUE_ERRORS = {("environment.py", "scale_beam: unknown piece kind"),
                         ("_numeric.py", None)}   # bare `raise ValueError`, caught there (read_csv_pairs)


def test_physics_raises_the_projects_error_for_bad_input():
    """No module of vbi_ros.physics raises a bare ValueError for bad input: a ValueError that
    escapes is a bug, and reported as one."""
    found = set()
    for path in sorted((ROOT / "vbi_ros" / "physics").glob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Raise) and node.exc is not None:
                exc = node.exc
                name = exc.func if isinstance(exc, ast.Call) else exc
                if isinstance(name, ast.Name) and name.id == "ValueError":
                    arg = exc.args[0] if isinstance(exc, ast.Call) and exc.args else None
                    text = ast.unparse(arg) if arg is not None else None
                    key = next((k for k in INTERNAL_VALUE_ERRORS if k[0] == path.name and (
                        k[1] is None and text is None or k[1] and text and k[1] in text)), None)
                    assert key, f"{path.name}:{node.lineno}: raise InputError for bad input"
                    found.add(key)
    assert found == INTERNAL_VALUE_ERRORS   # the list holds no stale entries


def test_physics_error_classes_are_input_errors():
    """An error class of the physics (CrackError, ...) is an InputError: the simulation
    locates it, the command line reports it as the user's."""
    import importlib
    import inspect
    for path in sorted((ROOT / "vbi_ros" / "physics").glob("*.py")):
        mod = importlib.import_module(f"vbi_ros.physics.{path.stem}")
        for name, obj in vars(mod).items():
            if inspect.isclass(obj) and issubclass(obj, Exception) and \
                    obj.__module__ == mod.__name__:
                assert issubclass(obj, InputError), f"{path.name}: {name}"


def _cli(capsys, argv):
    capsys.readouterr()
    rc = main(argv)
    return rc, capsys.readouterr().err


def test_a_numpy_failure_inside_the_solver_is_an_internal_error(capsys, monkeypatch, tmp_path):
    import vbi_ros.physics.solver as solver
    monkeypatch.setattr(solver, "np", _failing_numpy())
    out = tmp_path / "run.npz"
    rc, err = _cli(capsys, ["simulate", SMALL, "--quiet", "--out", str(out)])
    assert rc == 1, err
    assert err == f"vbi-ros: internal error: ValueError: {NUMPY_MESSAGE} (rerun with --debug)\n"
    assert not out.exists()


def test_debug_shows_the_traceback_of_an_internal_error(tmp_path):
    code = FAILING_NUMPY + (
        "import sys\nimport vbi_ros.physics.solver as solver\nsolver.np = FailingNumpy()\n"
        "from vbi_ros.cli.main import main\nsys.exit(main(sys.argv[1:]))\n")
    argv = ["simulate", SMALL, "--quiet", "--out", str(tmp_path / "run.npz")]
    run = subprocess.run([sys.executable, "-c", code, "--debug", *argv], capture_output=True,
                         text=True, timeout=300, cwd=ROOT)
    assert run.returncode == 1, run.stderr
    assert "Traceback (most recent call last)" in run.stderr
    assert f"ValueError: {NUMPY_MESSAGE}" in run.stderr and "solver.py" in run.stderr
    assert "vbi-ros: " not in run.stderr      # the traceback itself, not the one line


def test_bad_input_to_the_physics_is_one_located_user_error(capsys, monkeypatch, tmp_path):
    """The solver's own check of dt (here handed a bad one by the simulation) is the user's
    mistake: one line naming the scenario part, exit 2."""
    import vbi_ros.sim.build as build
    real = build.CoupledSolver

    def with_bad_dt(*args, **kwargs):
        return real(*args, **{**kwargs, "dt": -1.0})
    monkeypatch.setattr(build, "CoupledSolver", with_bad_dt)
    rc, err = _cli(capsys, ["simulate", SMALL, "--quiet", "--out", str(tmp_path / "r.npz")])
    assert rc == 2, err
    assert err == ("vbi-ros: error: scenario small: solver (with the vehicles and road): dt "
                   "must be finite and > 0 (s), got -1.0\n")
