"""Modal identification of one window with pyOMA2 (SSI-cov + its automatic clustering).

pyOMA2 (``pyoma-2`` on PyPI, the ``[shm]`` extra) does the identification: covariance-driven
stochastic subspace identification over model orders 0..ordmax, its hard criteria (damping
< 20 %, modal phase collinearity and deviation) and stability labels, then its automatic
pole clustering (hierarchical on frequency and MAC distances, Magalhaes et al. 2009 style)
to pick one pole per physical mode. Nothing here identifies modes by hand; this module only
sets the library up, silences its progress bars and returns typed results.
"""
from __future__ import annotations

import contextlib
import io
import logging
from dataclasses import dataclass

import numpy as np

from vbi_ros.errors import ConfigError
from vbi_ros.shm.config import MonitorConfig

__all__ = ["EXTRA_HINT", "CLUSTERING_STEPS", "Mode", "require_pyoma2", "band", "real_shape",
           "identify", "mac", "SSI_HC"]

EXTRA_HINT = "pip install 'vbi_ros[shm]'"


def CLUSTERING_STEPS(Step1, Step2, Step3, freqlim):   # noqa: N802 - a table, written once
    """pyOMA2 clustering: hard criteria on the poles; single-linkage hierarchical clustering
    on frequency and MAC distance (cut at 0.02); drop clusters with outlying damping, keep
    one pole per model order, keep clusters at least 40 % the size of the largest; the
    cluster medoid is the mode. (Chosen on synthetic modal responses: with pyOMA2's soft
    criteria on as well, clusters of well-excited modes were lost.)"""
    return (Step1(hc=True, sc=False),
            Step2(distance=["dfn", "dMAC"], algo="hierarc", dc=0.02, linkage="single"),
            Step3(post_proc=["damp_IQR", "1xorder", "min_size_pctg"], min_pctg=0.4,
                  select="medoid", freqlim=freqlim))


#: the SSI stage's own hard criteria: only its damping limit. Its default MPC and MPD limits
#: (0.5, 0.5) are looser than the clustering's step 1 (pyOMA2's Step1 defaults: MPC >= 0.8,
#: MPD <= 0.3), which rejects every pole they would and looks at each pole alone, so
#: applying them first changed no result (checked on monitoring-hour windows) and cost
#: ~15 % of a window's identification.
SSI_HC = {"xi_max": 0.2, "mpc_lim": None, "mpd_lim": None, "CoV_max": None}


@dataclass(frozen=True)
class Mode:
    """One identified mode: frequency (Hz), damping ratio (-), real mode shape at the sensors
    (normalised to unit largest magnitude, largest component positive)."""

    frequency_hz: float
    damping_ratio: float
    shape: tuple[float, ...]


def require_pyoma2():
    """Import pyOMA2, or raise a one-line :class:`ConfigError` naming the extra."""
    try:
        from pyoma2.algorithms import SSI
        from pyoma2.algorithms.data.run_params import Clustering, Step1, Step2, Step3
        from pyoma2.setup import SingleSetup
    except ImportError:
        raise ConfigError("modal identification needs pyOMA2, which is not installed: "
                          f"{EXTRA_HINT}") from None
    logging.getLogger("pyoma2").setLevel(logging.WARNING)   # its INFO lines, once per window
    return SingleSetup, SSI, Clustering, (Step1, Step2, Step3)


def band(config: MonitorConfig, fs: float) -> tuple[float, float]:
    """The frequency band (Hz) modes are kept in, for raw sampling rate ``fs``."""
    nyq = fs / config.decimate / 2
    fmax = config.fmax_hz or 0.8 * nyq
    if fmax > nyq:
        raise ConfigError(f"fmax_hz {fmax:g} is above the Nyquist frequency {nyq:g} Hz after "
                          f"decimating {fs:g} Hz by {config.decimate}")
    return config.fmin_hz, fmax


def real_shape(phi: np.ndarray) -> np.ndarray:
    """A complex mode shape as a real vector: rotated to its best real direction (the
    principal axis of its components in the complex plane), scaled to a largest magnitude of
    1, largest component positive."""
    phi = np.asarray(phi, dtype=complex).ravel()
    pts = np.column_stack([phi.real, phi.imag])
    _, _, vt = np.linalg.svd(pts, full_matrices=False)
    x = pts @ vt[0]
    k = int(np.argmax(np.abs(x)))
    return x / x[k] if x[k] != 0 else x


def identify(data: np.ndarray, fs: float, config: MonitorConfig) -> list[Mode]:
    """Modes of one window ``data`` (n_samples, n_channels) sampled at ``fs`` Hz, ascending
    in frequency, inside :func:`band`. Raises ConfigError if pyOMA2 is missing."""
    SingleSetup, SSI, Clustering, (Step1, Step2, Step3) = require_pyoma2()
    fmin, fmax = band(config, fs)
    data = np.asarray(data, dtype=float)
    data = data - data.mean(axis=0)
    n_dec = data.shape[0] // config.decimate
    if n_dec < 4 * config.br:
        raise ConfigError(f"a window holds {n_dec} samples after decimation, too few for "
                          f"br = {config.br} block rows (need >= {4 * config.br}): use longer "
                          "windows, less decimation or fewer block rows")
    sink = io.StringIO()
    with contextlib.redirect_stderr(sink), contextlib.redirect_stdout(sink):
        setup = SingleSetup(data, fs=fs)
        if config.decimate > 1:
            setup.decimate_data(q=config.decimate)
        alg = SSI(name="ssi", method="cov", br=config.br, ordmax=config.ordmax, hc=SSI_HC)
        setup.add_algorithms(alg)
        setup.run_by_name("ssi")
        steps = CLUSTERING_STEPS(Step1, Step2, Step3, (fmin, fmax))
        alg.add_clustering(Clustering(name="auto", steps=steps))
        try:
            alg.run_clustering("auto")
        except (ValueError, IndexError):   # no stable pole at all (noise only)
            return []
    res = alg.result.clustering_results["auto"]
    fn = np.atleast_1d(np.asarray(res.Fn, dtype=float))
    xi = np.atleast_1d(np.asarray(res.Xi, dtype=float))
    phi = np.asarray(res.Phi).reshape(data.shape[1], -1)
    modes = [Mode(float(f), float(z), tuple(float(v) for v in real_shape(phi[:, i])))
             for i, (f, z) in enumerate(zip(fn, xi))
             if np.isfinite(f) and fmin <= f <= fmax]
    return sorted(modes, key=lambda m: m.frequency_hz)


def mac(a, b) -> float:
    """Modal assurance criterion of two real shapes: (a.b)^2 / (a.a b.b), in [0, 1]."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    den = float(a @ a) * float(b @ b)
    return float((a @ b) ** 2 / den) if den > 0 else 0.0
