"""The simulation's in-memory modal caches, backed by :mod:`vbi_ros._cache` on disk: the
first run of a bridge in a new process then reads its modes (~0.15 s per modal analysis of
paper-ex3 here) instead of recomputing them, and a warm run never imports the modal solvers
(scipy.optimize, scipy.sparse). Keys are the simulation's own (the bridge definition as JSON)
plus a hash of the code that computes the modes and the library versions, so an entry is
never stale; values decode to the same arrays, bit for bit, as a fresh analysis.
"""
from __future__ import annotations

import json

import numpy as np

from vbi_ros import _cache

#: the modules whose code decides the modes (read, not imported: a warm run never imports the
#: modal solvers)
_SOURCES = ("vbi_ros.physics._members", "vbi_ros.physics._mesh", "vbi_ros.physics._piecewise",
            "vbi_ros.physics.beam", "vbi_ros.physics.crack", "vbi_ros.physics.exact",
            "vbi_ros.physics.fe", "vbi_ros.physics.mesh_size", "vbi_ros.physics.modal_basis",
            "vbi_ros.physics.static",
            "vbi_ros.physics._residual", "vbi_ros.sim.build",
            "vbi_ros.sim.simulation")


def _fingerprint() -> str:
    import scipy
    return f"{_cache.source_fingerprint(*_SOURCES)} scipy {scipy.__version__} " \
           f"numpy {np.__version__}"


_FINGERPRINT: list[str] = []


def _key(kind: str, key: str) -> str:
    if not _FINGERPRINT:
        _FINGERPRINT.append(_fingerprint())
    return _cache.key(kind, _FINGERPRINT[0], key)


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.array(a)
    a.flags.writeable = False
    return a


def frozen(obj):
    """``obj`` with every array among its attributes (or in tuples there) made read-only,
    because cached objects are shared between runs."""
    for a in vars(obj).values():
        for arr in (a if isinstance(a, tuple) else (a,)):
            if isinstance(arr, np.ndarray):
                arr.flags.writeable = False
    return obj


def encode_modes(modes) -> dict:
    """A BeamModes as arrays (omega, breaks, value coefficients; length, method, info)."""
    return {"omega": modes.omega, "breaks": modes.breaks, "coefs": modes.pieces.value,
            "length": np.array(modes.length),
            "meta": np.array(json.dumps({"method": modes.method, "info": modes.info},
                                        default=lambda o: o.item()))}


def decode_modes(d: dict):
    from vbi_ros.physics._piecewise import BeamModes
    meta = json.loads(str(d["meta"]))
    return frozen(BeamModes(d["omega"], float(d["length"]), d["breaks"], d["coefs"],
                            meta["method"], meta["info"]))


def encode_static(tab) -> dict:
    """A static-correction ResidualTable as arrays (its kinds as JSON)."""
    return {"length": np.array(tab.length), "breaks": tab.breaks, "inv_h": tab.inv_h,
            "coefs": tab.coefs, "x": tab.x, "kinds": np.array(json.dumps(list(tab.kinds)))}


def decode_static(d: dict):
    from vbi_ros.physics._residual import ResidualTable
    return ResidualTable(float(d["length"]), _readonly(d["breaks"]), _readonly(d["inv_h"]),
                         _readonly(d["coefs"]), _readonly(d["x"]),
                         tuple(json.loads(str(d["kinds"]))))


def encode_array(a) -> dict:
    return {"a": np.asarray(a)}


def decode_array(d: dict) -> np.ndarray:
    return _readonly(d["a"])


class DiskBacked:
    """``lru`` (get/put/len) in front of the disk cache ``kind``."""

    def __init__(self, lru, kind: str, encode, decode):
        self.lru, self.kind, self.encode, self.decode = lru, kind, encode, decode

    @property
    def maxsize(self) -> int:
        return self.lru.maxsize

    @maxsize.setter
    def maxsize(self, n: int) -> None:
        self.lru.maxsize = n

    def get(self, key):
        hit = self.lru.get(key)
        if hit is not None:
            return hit
        d = _cache.load_many(self.kind, _key(self.kind, key))
        if d is None:
            return None
        try:
            value = self.decode(d)
        except (KeyError, ValueError, TypeError):
            return None   # an entry of another layout: recompute
        self.lru.put(key, value)
        return value

    def put(self, key, value) -> None:
        self.lru.put(key, value)
        _cache.store_many(self.kind, _key(self.kind, key), self.encode(value))

    def __len__(self) -> int:
        return len(self.lru)
