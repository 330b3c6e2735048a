"""Ambient excitation: a seeded random distributed load as modal forces (issue 15).

Building block, not yet wired into scenarios or the coupled solver. numpy/scipy only.

Load model
----------
A vertical distributed load ``p(x, t)`` (N/m, **up** positive, z up) on the loaded stretch
``span = (x0, x1)`` of the deck, sampled at ``t_k = k dt``:

* ``spatial="coherent"``: the same ``p_k`` everywhere on the span (fully correlated);
* ``spatial="independent"``: the span cut into ``n_segments`` equal segments, each with its own
  ``p_{k,s}``, independent between segments and uniform within each. ``S0`` is per segment, so
  refining the segments at fixed ``S0`` lowers the modal forces (variance ~ 1/n_segments): the
  segment length plays the part of the load's spatial correlation length; choose it as that.

Each segment's load is a stationary Gaussian sequence with the one-sided PSD ``S_p(f)``
((N/m)^2/Hz, ``var = integral_0^{1/(2 dt)} S_p df``):

* :class:`WhiteNoise`: ``S_p = S0`` flat up to the Nyquist frequency ``1/(2 dt)`` (band-limited
  white noise: i.i.d. samples of variance ``S0 / (2 dt)``);
* :class:`Kaimal`: quasi-steady buffeting ``p' = rho U B c u'`` by the longitudinal turbulence
  ``u'`` with the Kaimal-type spectrum of EN 1991-1-4 Annex B,
  ``f S_u / sigma_u^2 = 6.8 f_L / (1 + 10.2 f_L)^(5/3)``, ``f_L = f L_u / U`` (it integrates to
  ``sigma_u^2``); ``c`` is a load coefficient (~2 C_L for lift), no aerodynamic admittance and
  no self-excited forces (conservative at high frequency). It is realised as unit white noise
  through a symmetric FIR filter (Hann-windowed frequency sampling, ``memory`` s long): the
  realised PSD is :meth:`Kaimal.realised_psd` *exactly* (``|H_FIR|^2``), within the design
  error of the target (0.5 % from 0.3 to 40 Hz with the defaults at dt = 5 ms).

Modal forces (exact for the stated spatial model): with mass-normalised modes ``phi_i``,
``F_i(t_k) = sum_s p_{k,s} Gamma_{i,s}``, ``Gamma_{i,s} = integral_{segment s} phi_i dx``, so
``q_i'' + 2 zeta_i omega_i q_i' + omega_i^2 q_i = F_i``. The one-sided cross-spectral matrix of
the modal forces is ``S_F(f) = S_p(f) Gamma Gamma^T`` (:meth:`AmbientLoad.modal_csd`).
``Gamma`` is integrated by Gauss-Legendre quadrature (8 points on panels of at most
``length/400``, panel edges at the segment ends and at the given ``breaks``: put crack and
support positions there so that slope kinks fall on panel edges).

For a single mode under white noise of one-sided PSD ``G_F = S0 Gamma^2`` (per Hz) the
stationary variance is ``var(q) = G_F / (8 zeta omega^3)``: the familiar
``pi S / (4 zeta omega^3)`` with ``S = G_F / (2 pi)`` the one-sided PSD per rad/s, or
``pi S / (2 zeta omega^3)`` with the two-sided ``S = G_F / (4 pi)`` per rad/s.

Streaming and seeds
-------------------
Samples are generated in fixed blocks of :data:`BLOCK` steps; block ``b`` draws from its own
``SeedSequence(seed, spawn_key=(0, b))`` (``(1, -b)`` for the FIR's history before t = 0, so the
load is stationary from the first step). A block's loads and modal forces are computed with
the same array shapes every time, so ``modal_forces(k0, k1)`` gives the same bits for a sample
whatever the windows it is asked in. Memory: one block (plus the FIR history), whatever the
duration.
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from vbi_ros.errors import InputError
from vbi_ros.physics._kernel import AVAILABLE as _COMPILED
from vbi_ros.physics._kernel import columns_sum as _columns_sum
from vbi_ros.physics._numeric import composite_gauss
from vbi_ros.physics._numeric import positive as _pos
from vbi_ros.physics.modal_basis import ModalBasis

__all__ = ["WhiteNoise", "Kaimal", "AmbientLoad", "kaimal_spectrum", "segment_integrals", "BLOCK"]

#: steps per generated block: part of the definition of a realisation (a caller's windows never
#: matter, but changing this constant changes the bits)
BLOCK = 4096


@dataclass(frozen=True)
class WhiteNoise:
    """Band-limited white noise: one-sided PSD ``S0`` ((N/m)^2/Hz) from 0 to the Nyquist
    frequency of the sampling (``1/(2 dt)``)."""

    S0: float

    def __post_init__(self):
        _pos("white-noise PSD S0 ((N/m)^2/Hz)", self.S0)

    def psd(self, f) -> np.ndarray:
        """Target one-sided PSD at ``f`` (Hz)."""
        return np.full(np.shape(f), float(self.S0))


def kaimal_spectrum(f, U: float, sigma_u: float, L_u: float) -> np.ndarray:
    """One-sided PSD of the longitudinal turbulence, (m/s)^2/Hz, EN 1991-1-4 Annex B form:
    ``S_u(f) = sigma_u^2 6.8 (L_u/U) / (1 + 10.2 f L_u / U)^(5/3)``; integrates to
    ``sigma_u^2`` over ``f in [0, inf)``.

    Args:
        f: frequencies, Hz (>= 0).
        U: mean wind speed, m/s; sigma_u: turbulence standard deviation, m/s;
        L_u: integral length scale, m.
    """
    f = np.asarray(f, dtype=float)
    a = L_u / U
    return sigma_u**2 * 6.8 * a / (1.0 + 10.2 * np.abs(f) * a) ** (5.0 / 3.0)


@dataclass(frozen=True)
class Kaimal:
    """Quasi-steady buffeting load ``p' = rho U B c u'`` (N/m) by Kaimal-type turbulence.

    Args:
        U: mean wind speed at deck height, m/s (default 20).
        turbulence_intensity: ``sigma_u / U`` (default 0.15).
        L_u: turbulence integral length scale, m (default 100; EN 1991-1-4 gives
            ``300 (z/200)^alpha`` m, ~100 m near z = 20 m for open terrain).
        width: deck width ``B``, m (default 7.5, the seed's Example 3).
        load_coefficient: ``c`` (default 1.0, an assumption: about 2 C_L for C_L ~ 0.5).
        rho: air density, kg/m^3 (default 1.25, EN 1991-1-4).
        memory: FIR length in s (default 40 s: frequency resolution 1/40 Hz).
    """

    U: float = 20.0
    turbulence_intensity: float = 0.15
    L_u: float = 100.0
    width: float = 7.5
    load_coefficient: float = 1.0
    rho: float = 1.25
    memory: float = 40.0

    def __post_init__(self):
        for nm in ("U", "turbulence_intensity", "L_u", "width", "load_coefficient", "rho",
                   "memory"):
            _pos(f"Kaimal {nm}", getattr(self, nm))

    @property
    def sigma_u(self) -> float:
        return self.turbulence_intensity * self.U

    @property
    def gain(self) -> float:
        """``rho U B c`` (N s/m^2): load per unit turbulence velocity."""
        return self.rho * self.U * self.width * self.load_coefficient

    def psd(self, f) -> np.ndarray:
        """Target one-sided load PSD ``(rho U B c)^2 S_u(f)``, (N/m)^2/Hz."""
        return self.gain**2 * kaimal_spectrum(f, self.U, self.sigma_u, self.L_u)

    def fir(self, dt: float) -> np.ndarray:
        """Symmetric FIR taps (odd length ``n ~ memory/dt``): frequency sampling of
        ``sqrt(psd)`` at ``k / (n dt)``, times a Hann window (suppresses the leakage of the
        strong low-frequency part). For unit one-sided-PSD white noise in, the output has the
        PSD :meth:`realised_psd` exactly; with the defaults and dt = 5 ms it is within 0.5 % of
        :meth:`psd` from 0.3 to 40 Hz and within 4 % from 0.1 Hz (tests)."""
        n = int(round(self.memory / dt)) | 1
        m = (n - 1) // 2
        k = np.arange(m + 1)
        A = np.sqrt(self.psd(k / (n * dt)))
        j = np.arange(n) - m
        # h_j = (A_0 + 2 sum_k A_k cos(2 pi k j / n)) / n, centred on tap m (odd n: irfft)
        h = np.roll(np.fft.irfft(A, n), m)
        return h * (0.5 + 0.5 * np.cos(2 * np.pi * j / (n + 1)))

    def realised_psd(self, f, dt: float) -> np.ndarray:
        """The exact one-sided PSD of the generated load, ``|H_FIR(f)|^2``, (N/m)^2/Hz."""
        h = self.fir(dt)
        n = np.arange(len(h))
        f = np.atleast_1d(np.asarray(f, dtype=float))
        out = np.empty(f.shape)
        for i in range(0, len(f), 256):
            H = np.exp(-2j * np.pi * np.outer(f[i:i + 256] * dt, n)) @ h
            out[i:i + 256] = np.abs(H) ** 2
        return out


class AmbientLoad:
    """A seeded random distributed load projected onto ``modes``.

    Args:
        modes: the bridge's mass-normalised modes.
        dt: sample interval, s (the solver step).
        spectrum: :class:`WhiteNoise` or :class:`Kaimal` (per segment).
        spatial: ``"coherent"`` (one load over the span) or ``"independent"`` (segments).
        n_segments: number of equal independent segments (``"independent"`` only).
        span: ``(x0, x1)`` loaded stretch, m (default the whole deck).
        breaks: positions (m) the quadrature must put a panel edge at (cracks, supports).
        seed: integer >= 0.

    Raises:
        ValueError: a bad value (one line naming it).
    """

    def __init__(self, modes: ModalBasis, dt: float, spectrum, spatial: str = "coherent",
                 n_segments: int = 1, span: tuple[float, float] | None = None,
                 breaks: Sequence[float] = (), seed: int = 0):
        self.modes = modes
        self.dt = _pos("ambient dt (s)", dt)
        if not isinstance(spectrum, (WhiteNoise, Kaimal)):
            raise InputError(f"ambient spectrum must be WhiteNoise or Kaimal, got {spectrum!r}")
        self.spectrum = spectrum
        if spatial not in ("coherent", "independent"):
            raise InputError(f"ambient spatial must be 'coherent' or 'independent', got {spatial!r}")
        if spatial == "coherent" and n_segments != 1:
            raise InputError(f"ambient n_segments is for spatial 'independent'; a coherent load "
                             f"has one, got {n_segments!r}")
        if not isinstance(n_segments, (int, np.integer)) or n_segments < 1:
            raise InputError(f"ambient n_segments must be an integer >= 1, got {n_segments!r}")
        self.spatial = spatial
        L = modes.length
        x0, x1 = (0.0, L) if span is None else (float(span[0]), float(span[1]))
        if not (0.0 <= x0 < x1 <= L):
            raise InputError(f"ambient span must satisfy 0 <= x0 < x1 <= {L:g} m, got {span!r}")
        self.span = (x0, x1)
        if not isinstance(seed, (int, np.integer)) or isinstance(seed, bool) or seed < 0:
            raise InputError(f"ambient seed must be an integer >= 0, got {seed!r}")
        self.seed = int(seed)
        self.edges = np.linspace(x0, x1, int(n_segments) + 1)
        self.gamma = segment_integrals(modes, self.edges, breaks)      # (n_modes, n_seg)
        if isinstance(spectrum, WhiteNoise):
            self._h = None
            self._sigma = math.sqrt(spectrum.S0 / (2.0 * self.dt))
        else:
            self._h = spectrum.fir(self.dt)
            self._sigma = math.sqrt(1.0 / (2.0 * self.dt))          # unit one-sided PSD
        self._cache: dict[int, tuple[np.ndarray, np.ndarray]] = {}

    @property
    def n_sources(self) -> int:
        return self.gamma.shape[1]

    def load_psd(self, f) -> np.ndarray:
        """Exact one-sided PSD of each segment's load sequence at ``f`` (Hz), (N/m)^2/Hz."""
        if isinstance(self.spectrum, WhiteNoise):
            return self.spectrum.psd(f)
        return self.spectrum.realised_psd(f, self.dt)

    def modal_csd(self, f) -> np.ndarray:
        """One-sided cross-spectral matrix of the modal forces, ``(len(f), n_modes, n_modes)``:
        ``S_p(f) Gamma Gamma^T``."""
        G = self.gamma @ self.gamma.T
        return np.asarray(self.load_psd(np.atleast_1d(f)))[:, None, None] * G

    # ---- generation ---------------------------------------------------------------------
    def _white(self, b: int) -> np.ndarray:
        key = (0, b) if b >= 0 else (1, -b)
        g = np.random.Generator(np.random.PCG64(np.random.SeedSequence(self.seed, spawn_key=key)))
        return g.standard_normal((BLOCK, self.n_sources))

    def _block(self, b: int) -> tuple[np.ndarray, np.ndarray]:
        if b in self._cache:
            return self._cache[b]
        if self._h is None:
            p = self._sigma * self._white(b)
        else:
            nh = len(self._h)
            nprev = -(-(nh - 1) // BLOCK)
            w = np.concatenate([self._white(b - j) for j in range(nprev, -1, -1)])
            w = w[len(w) - BLOCK - (nh - 1):]
            from scipy.signal import oaconvolve  # lazy: importing the module stays light
            p = self._sigma * oaconvolve(w, self._h[:, None], mode="valid", axes=0)
        # F = p Gamma^T summed source by source in a fixed order (no BLAS: the same bits on any
        # machine and BLAS build, and no thread start-up cost for these thin products)
        g = self.gamma
        if _COMPILED:   # compiled, the same operations (physics._kernel.columns_sum)
            F = np.empty((p.shape[0], g.shape[0]))
            _columns_sum(np.ascontiguousarray(p), np.ascontiguousarray(g), F)
        else:
            F = p[:, 0:1] * g[:, 0]
            for s in range(1, g.shape[1]):
                F += p[:, s:s + 1] * g[:, s]
        self._cache = {b: (p, F)}
        return p, F

    def _rows(self, k0: int, k1: int, which: int) -> np.ndarray:
        if not (isinstance(k0, (int, np.integer)) and isinstance(k1, (int, np.integer))
                and 0 <= k0 <= k1):
            raise InputError(f"ambient sample window must be integers 0 <= k0 <= k1, got "
                             f"({k0!r}, {k1!r})")
        ncol = self.n_sources if which == 0 else self.gamma.shape[0]
        out = np.empty((k1 - k0, ncol))
        k = k0
        while k < k1:
            b = k // BLOCK
            e = min(k1, (b + 1) * BLOCK)
            out[k - k0:e - k0] = self._block(b)[which][k - b * BLOCK:e - b * BLOCK]
            k = e
        return out

    def loads(self, k0: int, k1: int) -> np.ndarray:
        """Segment loads (N/m, up +) at steps ``k0 .. k1-1``: ``(k1 - k0, n_segments)``."""
        return self._rows(k0, k1, 0)

    def modal_forces(self, k0: int, k1: int) -> np.ndarray:
        """Modal forces ``F_i(t_k)`` at steps ``k0 .. k1-1``: ``(k1 - k0, n_modes)``, the right
        side of ``q'' + 2 zeta omega q' + omega^2 q = F`` (N/m x m / sqrt(kg))."""
        return self._rows(k0, k1, 1)


def segment_integrals(modes: ModalBasis, edges: Sequence[float] | np.ndarray,
                      breaks: Sequence[float] = ()) -> np.ndarray:
    """``Gamma[i, s] = integral_{edges[s]}^{edges[s+1]} phi_i(x) dx`` (m / sqrt(kg)) by
    Gauss-Legendre quadrature (8 points, panels <= length/400, edges at ``breaks``)."""
    e_ = np.asarray(edges, dtype=float)
    if e_.ndim != 1 or len(e_) < 2 or np.any(np.diff(e_) <= 0):
        raise InputError("segment edges must increase strictly (m)")
    L = modes.length
    hmax = L / 400.0
    br = np.asarray([b for b in breaks if 0.0 < b < L], dtype=float)
    out = np.empty((modes.n_modes, len(e_) - 1))
    for s in range(len(e_) - 1):
        a, b = e_[s], e_[s + 1]
        pts = np.unique(np.concatenate([[a, b], br[(br > a) & (br < b)]]))
        x, w = composite_gauss(pts, hmax)
        out[:, s] = modes.shape(x) @ w
    return out
