"""A small on-disk cache of computed arrays, for start-up: results that are a pure function of
their inputs (a filter design, ...) are stored under a key made of everything they depend on,
including the versions of the libraries that compute them, so an entry is never stale.

Location: ``$VBI_ROS_CACHE_DIR``, else ``$XDG_CACHE_HOME/vbi_ros``, else ``~/.cache/vbi_ros``;
``VBI_ROS_CACHE_DIR=off`` turns it off. Safe to delete at any time. Files are ``.npy`` written
atomically (a partial file is never read) and read without pickle; a cache that cannot be
written (read-only home) is skipped silently.
"""
from __future__ import annotations

import hashlib
import os
from pathlib import Path


def cache_dir() -> Path | None:
    """The cache folder (not created), or None when the cache is off."""
    env = os.environ.get("VBI_ROS_CACHE_DIR", "")
    if env.lower() == "off":
        return None
    if env:
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "vbi_ros"


def key(*parts) -> str:
    """A file-name key for ``parts`` (their ``repr``s: use exact types, e.g. float not
    numpy scalars, and include library versions)."""
    return hashlib.sha256(repr(parts).encode()).hexdigest()[:32]


def load(kind: str, k: str):
    """The array stored under ``kind/k``, or None."""
    d = cache_dir()
    if d is None:
        return None
    try:
        import numpy as np
        return np.load(d / kind / f"{k}.npy", allow_pickle=False)
    except (OSError, ValueError):
        return None


def _write(kind: str, name: str, write) -> None:
    """``write(fh)`` into ``kind/name`` of the cache, atomically (a temporary file renamed into
    place); best effort: nothing when the cache is off or on an OSError."""
    d = cache_dir()
    if d is None:
        return
    try:
        folder = d / kind
        folder.mkdir(parents=True, exist_ok=True)
        tmp = folder / f".{name}.{os.getpid()}.tmp"
        with open(tmp, "wb") as fh:
            write(fh)
        os.replace(tmp, folder / name)
    except OSError:
        pass


def store(kind: str, k: str, array) -> None:
    """Store ``array`` under ``kind/k`` (best effort, atomic)."""
    import numpy as np
    _write(kind, f"{k}.npy", lambda fh: np.save(fh, np.asarray(array), allow_pickle=False))


def load_many(kind: str, k: str) -> dict | None:
    """The arrays stored by :func:`store_many` under ``kind/k``, or None."""
    d = cache_dir()
    if d is None:
        return None
    try:
        import numpy as np
        with np.load(d / kind / f"{k}.npz", allow_pickle=False) as z:
            return {name: z[name] for name in z.files}
    except (OSError, ValueError, KeyError):
        return None


def store_many(kind: str, k: str, arrays: dict) -> None:
    """Store named arrays under ``kind/k`` (best effort, atomic)."""
    import numpy as np
    _write(kind, f"{k}.npz",
           # numpy's stub types **kwds as if a name could be allow_pickle (ours are not)
           lambda fh: np.savez(fh, **{n: np.asarray(a)  # type: ignore[arg-type]
                                      for n, a in arrays.items()}))


def source_fingerprint(*module_names: str) -> str:
    """A hash of the source files of the named modules (found, not imported): part of a key
    for results computed by that code, so an edited or updated vbi_ros never reads an old
    entry."""
    import importlib.util
    h = hashlib.sha256()
    for name in module_names:
        spec = importlib.util.find_spec(name)
        try:
            if spec is None or spec.origin is None:
                raise FileNotFoundError(name)
            with open(spec.origin, "rb") as fh:
                h.update(fh.read())
        except OSError:
            h.update(os.urandom(16))   # unknown source: a key that will not match later
    return h.hexdigest()[:16]
