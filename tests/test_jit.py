"""vbi_ros._jit: numba functions load from numba's own disk cache without numba's full
target-context refresh, give the results of a fresh compile, and still compile new
signatures (numba's compiler refreshes the context itself); a compile says so on stderr."""
from __future__ import annotations

import subprocess
import sys
import textwrap

import pytest
from fresh_python import run_python

from vbi_ros import _jit

pytestmark = pytest.mark.skipif(not _jit.AVAILABLE, reason="numba not installed")

MODULE = textwrap.dedent('''
    import numpy as np
    from vbi_ros import _jit

    def total(x):
        s = 0.0
        out = np.empty(x.shape[0])
        for i in range(x.shape[0]):
            s += x[i] * 1.1
            out[i] = s
        return out

    total = _jit.njit(total, nogil=True, fastmath=False)
''')

RUN = textwrap.dedent('''
    import sys
    import numpy as np
    sys.path.insert(0, sys.argv[1])
    import toy
    x = np.linspace(0.0, 1.0, 7)
    y = toy.total(x)
    hits = sum(toy.total.stats.cache_hits.values())
    refreshed = "numba.np.npyimpl" in sys.modules
    z = toy.total(np.arange(3, dtype=sys.argv[2]))   # a new signature: compiled after loads
    assert list(z) == [0.0, 1.1, 3.3000000000000003], z
    print(hits, refreshed, type(toy.total._cache).__name__, y.tobytes().hex())
''')


def test_cached_functions_load_without_the_registry_refresh(tmp_path):
    (tmp_path / "toy.py").write_text(MODULE)
    outs, errs = [], []
    # the first compiles into tmp_path/__pycache__, the second loads, then compiles a new one
    for dtype in ("int64", "int32"):
        run = subprocess.run([sys.executable, "-c", RUN, str(tmp_path), dtype],
                             capture_output=True, text=True, timeout=300)
        assert run.returncode == 0, run.stderr
        outs.append(run.stdout.split())
        errs.append(run.stderr)
    (h1, r1, c1, y1), (h2, r2, c2, y2) = outs
    # compiles are announced once per process (two in the first, one in the second)
    assert errs[0].count(_jit.COMPILE_NOTICE) == errs[1].count(_jit.COMPILE_NOTICE) == 1
    assert c1 == c2 == "FastLoadCache"
    assert (h1, r1) == ("0", "True")      # compiled: numba refreshed its registries
    assert (h2, r2) == ("1", "False")     # loaded from the cache: no refresh
    assert y1 == y2                       # the same machine code, the same bits


def test_the_package_kernels_use_it():
    from vbi_ros.bags import _gather
    from vbi_ros.physics import _kernel
    from vbi_ros.sim import _signal
    for f in (_kernel.run_steps, _kernel.piecewise_shapes, _signal._sosfilt_rows,
              _gather.gather):
        assert isinstance(f._cache, _jit.FastLoadCache), f


COVERAGE = ("import sys, vbi_ros._jit\n"
            "print('coverage' in sys.modules)\n"
            "import coverage\n"
            "print(coverage.Coverage.__name__)\n")


@pytest.mark.parametrize("jit_coverage, imported", [(None, "False"), ("1", "True")])
def test_numba_is_imported_without_coverage_unless_its_report_is_on(jit_coverage, imported):
    import importlib.util
    import os
    if importlib.util.find_spec("coverage") is None:
        pytest.skip("coverage not installed (nothing to hide)")
    env = {k: v for k, v in os.environ.items()
           if k not in ("NUMBA_JIT_COVERAGE", "COV_CORE_SOURCE", "COVERAGE_PROCESS_START")}
    if jit_coverage:
        env["NUMBA_JIT_COVERAGE"] = jit_coverage
    out = run_python(COVERAGE, env=env, timeout=120)
    # hidden during numba's import only: importing coverage afterwards works
    assert out.split() == [imported, "Coverage"]
