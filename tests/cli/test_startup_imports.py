"""What `vbi-ros --help` and `vbi-ros scenario list` import (issue 17: <= 0.3 s each).

numpy costs ~0.13 s and numba ~0.5 s of a cold start on the test machine: neither is needed to
print help or the preset names, and a module-level import in the wrong place (the sensor-kind
registry pulling in the signal chains and numba through the budget) once made `--help` take
0.9 s. Each command runs in a fresh interpreter and reports the heavy modules it loaded.
"""
from __future__ import annotations

import json

import pytest
from fresh_python import run_python

HEAVY = ("numpy", "numba", "scipy", "pydantic", "rclpy", "yaml", "matplotlib")

PROBE = """
import contextlib, io, json, sys
from vbi_ros.cli.main import main
with contextlib.redirect_stdout(io.StringIO()):
    try:
        main({argv!r})
    except SystemExit:
        pass
print(json.dumps(sorted({{m.split('.')[0] for m in sys.modules}} & set({heavy!r}))))
"""


@pytest.mark.parametrize("argv", [["--help"], ["scenario", "list"]], ids=" ".join)
def test_light_commands_import_no_numerical_stack(argv):
    out = run_python(PROBE.format(argv=argv, heavy=HEAVY))
    assert json.loads(out.strip().splitlines()[-1]) == []
