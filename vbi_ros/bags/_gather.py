"""Compiled gather of byte records (numba; the reference path without it).

``gather(src, offsets, sizes, out)`` copies ``src[offsets[r]:offsets[r] + sizes[r]]`` for
r = 0, 1, ... one after the other into ``out``: the merged-in-time-order stream of a bag's
message records in one pass (memcpy per record), instead of a bytes slice per record and a
join. Without numba :data:`AVAILABLE` is False and the writer keeps its
slices-and-join path (the reference; the two give the same bytes, tests/bags/test_writer.py).
"""
from __future__ import annotations

from typing import Any

import numpy as np

from vbi_ros import _jit

_nb: Any   # numba, or None without it
try:  # a dependency (imported by _jit already, without coverage: vbi_ros/_jit.py)
    import numba as _nb
    AVAILABLE = True
except ImportError:  # pragma: no cover - exercised on machines without numba
    _nb = None
    AVAILABLE = False


def _gather(src, offsets, sizes, out):
    pos = 0
    for r in range(offsets.shape[0]):
        s = offsets[r]
        n = sizes[r]
        out[pos:pos + n] = src[s:s + n]
        pos += n
    return pos


if AVAILABLE:
    from numba.core import cgutils, types
    from numba.extending import intrinsic

    @intrinsic
    def _copy(typingctx, dst, dst_off, src, src_off, n):
        """memcpy(dst.data + dst_off, src.data + src_off, n) for uint8 arrays (numba's slice
        assignment is an element loop, docs/performance.md; this is the C library's memcpy)."""
        sig = types.void(dst, types.intp, src, types.intp, types.intp)

        def codegen(context, builder, signature, args):
            d, do, s, so, nn = args
            da = context.make_array(signature.args[0])(context, builder, d)
            sa = context.make_array(signature.args[2])(context, builder, s)
            cgutils.raw_memcpy(builder, builder.gep(da.data, [do]), builder.gep(sa.data, [so]),
                               nn, 1)
            return context.get_dummy_value()
        return sig, codegen

    def gather(src, offsets, sizes, out):
        pos = 0
        for r in range(offsets.shape[0]):
            n = sizes[r]
            _copy(out, pos, src, offsets[r], n)
            pos += n
        return pos

    gather = _jit.njit(gather, nogil=True)
else:  # pragma: no cover
    gather = _gather


def gather_bytes(src: np.ndarray, offsets: np.ndarray, sizes: np.ndarray) -> np.ndarray:
    """The records ``src[offsets[r]:offsets[r] + sizes[r]]`` concatenated (uint8 array)."""
    offsets = offsets.astype(np.int64, copy=False)
    sizes = sizes.astype(np.int64, copy=False)
    if src.dtype != np.uint8 or src.ndim != 1 or not src.flags.c_contiguous:
        raise ValueError("src must be a contiguous 1-D uint8 array")
    if offsets.shape != sizes.shape or (sizes.size and (
            offsets.min() < 0 or sizes.min() < 0 or (offsets + sizes).max() > src.size)):
        raise ValueError("records out of the source buffer")   # the copy is unchecked
    out = np.empty(int(sizes.sum()), dtype=np.uint8)
    gather(src, offsets, sizes, out)
    return out


__all__ = ["AVAILABLE", "gather", "gather_bytes"]
