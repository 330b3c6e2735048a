"""The cyclic garbage collector around start-up and exit: the setting vbi_ros's programs run with.

A start imports ~600 modules and builds a scenario, a solver and its tables: a few hundred
thousand objects that live to the end of the process and no cyclic garbage, which CPython's
collector nevertheless traverses every few hundred allocations (0.07-0.1 s of CPU of a
``vbi-ros simulate default``, measured with ``gc.callbacks``), and once more in the
interpreter's final collections at exit (0.31 s, from the last line of a run to the process's
end; 0.05 s with everything frozen). Neither finds anything to free.

- :func:`setup` (a context manager) holds the collector off while its block imports and
  builds, then moves everything made so far to the permanent generation (``gc.freeze``:
  never traversed again) and collects as usual from there, so a long run's memory stays
  bounded as before. The collector is back on however the block ends.
- :func:`quick_exit` makes the interpreter's final collections skip the same objects
  (``gc.freeze`` from an ``atexit`` hook, which runs before them). Objects are still freed by
  reference counting; only cyclic garbage left at exit is not finalised, which CPython never
  promises anyway: vbi_ros closes its files and nodes itself, before returning.

Called by the ``vbi-ros`` command and the ROS nodes, never on import: a program that imports
vbi_ros as a library keeps its own collector settings. ``VBI_ROS_GC=default`` turns both off.
"""
from __future__ import annotations

import atexit
import contextlib
import gc
import os
from collections.abc import Iterator

_state: dict[str, bool] = {}


def _on() -> bool:
    return os.environ.get("VBI_ROS_GC", "").strip().lower() not in ("default", "off", "0")


@contextlib.contextmanager
def setup() -> Iterator[None]:
    """No cyclic collection inside the block (start-up: imports, building); afterwards the
    objects made so far are frozen and collection resumes. Nested or repeated uses are
    harmless; a block entered with the collector already off leaves it off."""
    if not _on() or not gc.isenabled():
        yield
        return
    gc.disable()
    try:
        yield
    finally:
        gc.freeze()
        gc.enable()


def quick_exit() -> None:
    """Let the interpreter's final collections skip every object alive at exit (once per
    process)."""
    if _on() and not _state.get("exit"):
        _state["exit"] = True
        atexit.register(gc.freeze)


__all__ = ["setup", "quick_exit"]
