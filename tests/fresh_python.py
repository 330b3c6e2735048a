"""Python code run in a fresh interpreter: for tests whose answer depends on what a new
process imports or does at start and exit (importable from every test folder: tests/ is on
sys.path through its conftest.py)."""
from __future__ import annotations

import subprocess
import sys


def run_python(code: str, *args, env=None, cwd=None, timeout=None) -> str:
    """The stdout of ``python -c code args...`` (this interpreter); the test fails with the
    end of stderr when the process exits non-zero."""
    run = subprocess.run([sys.executable, "-c", code, *map(str, args)], env=env, cwd=cwd,
                         capture_output=True, text=True, timeout=timeout)
    assert run.returncode == 0, run.stderr[-3000:]
    return run.stdout
