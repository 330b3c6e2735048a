"""numba's ``njit(cache=True)`` for vbi_ros's compiled paths, with a quicker first cache load.

Before loading any cached function numba refreshes its whole target context: it imports and
registers every built-in implementation it could ever need to *compile* (numpy, typed
containers, random, ...; 0.3-0.5 s of every start on the test machine, more than the rest of
a cached load). A function loaded from the cache is machine code already lowered and linked
against numba's runtime (NRT) only, so :class:`FastLoadCache` initialises just the NRT before
the load and leaves the full refresh to numba's compiler, which does it itself whenever it
compiles (a cache miss, a new signature). The cache files, their keys and staleness checks
are numba's own; only the refresh before a load differs.

If numba's internals are not what this expects (another numba version), :func:`njit` keeps
numba's own cache: the load is then slower, never different. ``AVAILABLE`` is False without
numba; :func:`njit` then returns the Python function unchanged (the reference paths).
A cache miss (the first run after an install or an update) is announced on stderr once per
process (:data:`COMPILE_NOTICE`): compiling the kernels takes tens of seconds. Imports numba
only when it is installed.
"""
from __future__ import annotations

import os
import sys
from typing import Any, Callable, TypeVar

_F = TypeVar("_F", bound=Callable[..., Any])
_nb: Any



def _import_numba():
    """``import numba``, without numba's import of ``coverage`` when nothing could use it.

    numba imports ``coverage`` whenever it is installed, for its report of jitted lines to a
    running coverage measurement (``NUMBA_JIT_COVERAGE=1``, off by default). colcon-core
    requires pytest-cov, so a ROS machine has coverage installed, and that import is 70-80 ms
    of every start (benchmarks/bench_startup.py). When coverage is not already imported (no
    measurement runs in this process) and the report is off, ``coverage`` is hidden during
    the import (a ``None`` entry in ``sys.modules``, which makes ``import coverage`` fail),
    and unhidden right after: later imports of coverage work as usual.
    """
    hide = ("coverage" not in sys.modules
            and os.environ.get("NUMBA_JIT_COVERAGE", "0").strip() in ("", "0"))
    if hide:
        sys.modules["coverage"] = None
    try:
        import numba
    finally:
        if hide and sys.modules.get("coverage", 0) is None:
            del sys.modules["coverage"]
    return numba


try:  # a dependency of vbi_ros; the code runs (slowly) without it
    _nb = _import_numba()
    AVAILABLE = True
except ImportError:  # pragma: no cover - exercised on machines without numba
    _nb = None
    AVAILABLE = False

FastLoadCache: Any = None
if AVAILABLE:
    try:
        from numba.core.caching import FunctionCache as _FunctionCache
        from numba.core.runtime import nrt as _nrt

        class FastLoadCache(_FunctionCache):  # type: ignore[no-redef]
            """numba's function cache; a load initialises the NRT instead of refreshing
            the whole target context (numba.core.caching.Cache.load_overload otherwise)."""

            def load_overload(self, sig, target_context):
                _nrt.rtsys.initialize(target_context)
                cres = None
                with self._guard_against_spurious_io_errors():
                    cres = self._load_overload(sig, target_context)
                if cres is None:   # a miss: numba compiles next
                    _compiling()
                return cres

        if not (callable(getattr(_FunctionCache, "_load_overload", None))
                and callable(getattr(_FunctionCache, "_guard_against_spurious_io_errors",
                                     None))
                and callable(getattr(_nrt.rtsys, "initialize", None))):
            FastLoadCache = None   # pragma: no cover - another numba: its own cache
    except ImportError:  # pragma: no cover - another numba layout: its own cache
        FastLoadCache = None


#: the one line said before the first compile in a process (a cache miss: the first run after
#: an install or an update of vbi_ros or numba); None: silent
COMPILE_NOTICE: str | None = (
    "vbi_ros: compiling the solver kernels with numba (the first run after an install or "
    "update; tens of seconds; kept in numba's cache for later runs; `python -m "
    "vbi_ros._warmup` does this ahead of time) ...")
#: cache misses (compiles) of :func:`njit` functions in this process
misses = 0


def _compiling() -> None:
    global misses
    misses += 1
    if COMPILE_NOTICE and misses == 1:
        print(COMPILE_NOTICE, file=sys.stderr, flush=True)


def njit(f: _F, **options) -> _F:
    """``numba.njit(cache=True, **options)(f)`` with :class:`FastLoadCache`; ``f`` itself
    without numba."""
    if _nb is None:
        return f
    disp = _nb.njit(cache=True, **options)(f)
    if FastLoadCache is not None and getattr(disp, "_cache", None) is not None:
        disp._cache = FastLoadCache(disp.py_func)
    return disp
