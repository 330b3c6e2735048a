"""The scipy.signal functions the sensor models use, without importing ``scipy.signal`` on a
run's path: that import pulls in scipy.stats and parses hundreds of docstrings (~0.5 s of a
~2 s start here), for a filter design that is the same every time and one filter loop.

- :func:`sosfilt` -- compiled (numba) direct form II transposed over second-order sections:
  the same operations in the same order as scipy's ``_sosfilt`` loop, hence the same bits
  (tested against ``scipy.signal.sosfilt``); without numba, scipy's.
- :func:`ellipord`, :func:`ellip`, :func:`sosfilt_zi` -- scipy.signal's, with their results
  kept in :mod:`vbi_ros._cache` under their arguments and scipy's version (a hit needs no
  scipy.signal; never stale).
- :func:`sosfreqz`, :func:`group_delay` -- scipy.signal's (analysis only).
"""
from __future__ import annotations

import numpy as np

from vbi_ros import _cache, _jit


def _scipy_signal():
    from scipy import signal
    return signal


def _scipy_version() -> str:
    import scipy
    return scipy.__version__


def _cached(kind: str, compute, *key_parts):
    """``compute()`` as an array, kept on disk under ``key_parts`` and the library versions."""
    k = _cache.key(kind, _scipy_version(), np.__version__, key_parts)
    hit = _cache.load(kind, k)
    if hit is not None:
        return hit
    out = np.asarray(compute())
    _cache.store(kind, k, out)
    return out


def ellipord(wp: float, ws: float, gpass: float, gstop: float, fs: float):
    """``scipy.signal.ellipord`` for scalar edges, cached: ``(order, wn)``."""
    args = tuple(float(v) for v in (wp, ws, gpass, gstop, fs))

    def compute():
        order, wn = _scipy_signal().ellipord(*args[:4], fs=args[4])
        return np.array([order, wn], dtype=float)
    out = _cached("ellipord", compute, *args)
    return int(out[0]), np.float64(out[1])


def ellip(order: int, rp: float, rs: float, wn: float, *, btype: str, output: str, fs: float):
    """``scipy.signal.ellip(..., output="sos")`` for a scalar ``wn``, cached; a new
    writeable array each call."""
    if output != "sos" or np.ndim(wn):
        return _scipy_signal().ellip(order, rp, rs, wn, btype=btype, output=output, fs=fs)
    args = (int(order), float(rp), float(rs), float(wn))
    out = _cached("ellip_sos", lambda: _scipy_signal().ellip(*args, btype=btype, output="sos",
                                                            fs=float(fs)),
                  *args, str(btype), float(fs))
    return np.array(out)


def sosfilt_zi(sos: np.ndarray) -> np.ndarray:
    """``scipy.signal.sosfilt_zi(sos)``, cached by the coefficients' bytes."""
    sos = np.asarray(sos, dtype=float)
    return np.array(_cached("sosfilt_zi", lambda: _scipy_signal().sosfilt_zi(sos),
                            sos.tobytes(), sos.shape))


def sosfreqz(*args, **kwargs):
    """``scipy.signal.sosfreqz``."""
    return _scipy_signal().sosfreqz(*args, **kwargs)


def group_delay(*args, **kwargs):
    """``scipy.signal.group_delay``."""
    return _scipy_signal().group_delay(*args, **kwargs)


def _sosfilt_rows(sos, x, zi):
    """scipy's ``_sosfilt`` loop: ``x`` (signals, samples) and ``zi`` (signals, sections, 2)
    C-ordered, both updated in place."""
    n_signals, n_samples = x.shape
    n_sections = sos.shape[0]
    for i in range(n_signals):
        for n in range(n_samples):
            for s in range(n_sections):
                x_n = x[i, n]
                x[i, n] = sos[s, 0] * x_n + zi[i, s, 0]
                zi[i, s, 0] = sos[s, 1] * x_n - sos[s, 4] * x[i, n] + zi[i, s, 1]
                zi[i, s, 1] = sos[s, 2] * x_n - sos[s, 5] * x[i, n]


if _jit.AVAILABLE:
    # strict IEEE (no fastmath: no reassociation or FMA contraction), as scipy's C loop
    _sosfilt_rows = _jit.njit(_sosfilt_rows, nogil=True, fastmath=False)


def sosfilt(sos, x, axis: int = -1, zi=None):
    """``scipy.signal.sosfilt(sos, x, axis, zi)`` for float64 ``x`` of two dimensions with a
    given ``zi`` (what the sensors call); anything else goes to scipy. Returns ``(y, zf)``
    with the same shapes and memory layout as scipy's."""
    x = np.asarray(x)
    sos = np.asarray(sos)
    if (not _jit.AVAILABLE or zi is None or x.ndim != 2 or x.dtype != np.float64
            or sos.dtype != np.float64 or np.asarray(zi).dtype != np.float64
            or sos.ndim != 2 or sos.shape[1] != 6):
        return _scipy_signal().sosfilt(sos, x, axis=axis, zi=zi)
    axis = axis % 2
    n_sections = sos.shape[0]
    zi = np.asarray(zi)
    want = (n_sections, 2, x.shape[1 - axis]) if axis == 0 else (n_sections, x.shape[0], 2)
    if zi.shape != want or not np.all(sos[:, 3] == 1.0):
        return _scipy_signal().sosfilt(sos, x, axis=axis, zi=zi)
    xm = np.moveaxis(x, axis, -1)
    shape = xm.shape
    rows = np.array(xm, dtype=np.float64, order="C")
    zm = np.moveaxis(zi, (0, axis + 1), (-2, -1))
    zshape = zm.shape
    zrows = np.array(zm.reshape(-1, n_sections, 2), dtype=np.float64, order="C")
    _sosfilt_rows(sos, rows, zrows)
    y = np.moveaxis(rows.reshape(shape), -1, axis)
    zf = np.moveaxis(zrows.reshape(zshape), (-2, -1), (0, axis + 1))
    return y, zf
