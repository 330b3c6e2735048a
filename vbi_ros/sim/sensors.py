"""Sensor signal chain: anti-alias filter, decimation, noise, bias, ADC (streaming, seeded).

The simulation produces clean measurands at the solver rate; a :class:`SignalChain` turns
them into what a data logger records, chunk by chunk, with the result independent of how the
stream is chunked (bit for bit). Order of operations (docs/sensors.md):

    clean (solver rate) -> causal elliptic low-pass (SOS, state carried) -> keep every D-th
    step (global steps 0, D, 2D, ...) -> + bias -> + white Gaussian noise -> ADC clip/quantise

Units are those of the measurand (m/s^2, m/m, m, N ...); rates in Hz, times in s.
"""
from __future__ import annotations

import functools
import hashlib

import numpy as np

from vbi_ros.errors import InputError
from vbi_ros.sim import _signal as signal  # scipy.signal without its import on a run's path

__all__ = ["AA_PASSBAND", "AA_STOPBAND", "AA_RIPPLE_DB", "AA_ATTEN_DB", "sensor_seed",
           "design_antialias", "SignalChain", "process_chains"]

#: anti-alias design, as fractions of the output rate fs and in dB (docs/sensors.md)
AA_PASSBAND = 0.4  # pass-band edge, x fs (80 % of the output Nyquist)
AA_STOPBAND = 0.5  # stop-band edge, x fs (the output Nyquist)
AA_RIPPLE_DB = 0.01  # peak-to-peak pass-band ripple (gain within 1 .. 1.00115, DC gain 1)
AA_ATTEN_DB = 80.0  # minimum stop-band attenuation (amplitude <= 1e-4)


def sensor_seed(base_seed: int, sensor_id: str) -> np.random.SeedSequence:
    """Noise seed of one sensor, from the scenario's base seed and the sensor's id string.

    ``SeedSequence(base_seed, spawn_key=(0x5E45, *sha256(sensor_id) words))``: stable across
    runs and machines (no Python ``hash``), distinct per id, and independent of the road's
    stream (which draws from ``SeedSequence(base_seed)`` with an empty spawn key).
    """
    if isinstance(base_seed, bool) or not isinstance(base_seed, (int, np.integer)) or base_seed < 0:
        raise InputError(f"base_seed must be an int >= 0, got {base_seed!r}")
    if not isinstance(sensor_id, str) or not sensor_id:
        raise InputError(f"sensor_id must be a non-empty string, got {sensor_id!r}")
    digest = hashlib.sha256(sensor_id.encode("utf-8")).digest()
    words = tuple(int.from_bytes(digest[i:i + 4], "little") for i in range(0, 32, 4))
    return np.random.SeedSequence(int(base_seed), spawn_key=(0x5E45,) + words)


def _decimation(solver_rate_hz: float, sample_rate_hz: float) -> int:
    for name, v in (("solver_rate_hz", solver_rate_hz), ("sample_rate_hz", sample_rate_hz)):
        if not (np.isfinite(v) and v > 0):
            raise InputError(f"{name} must be a finite rate > 0 Hz, got {v}")
    ratio = solver_rate_hz / sample_rate_hz
    d = int(round(ratio))
    if d < 1 or abs(ratio - d) > 1e-9 * ratio:
        hint = ""
        if float(solver_rate_hz).is_integer():
            fs = int(solver_rate_hz)
            divs = [fs // k for k in range(1, min(fs, 200) + 1) if fs % k == 0][:8]
            hint = f" (allowed e.g. {', '.join(str(v) for v in divs)} Hz)"
        raise InputError(f"sample_rate_hz = {sample_rate_hz:g} Hz must divide solver_rate_hz = "
                         f"{solver_rate_hz:g} Hz by an integer{hint}")
    return d


def design_antialias(solver_rate_hz: float, sample_rate_hz: float) -> np.ndarray | None:
    """Elliptic low-pass SOS at the solver rate for decimation to ``sample_rate_hz``.

    Pass-band to 0.4 fs with 0.01 dB ripple, >= 80 dB attenuation from 0.5 fs (fs = output
    rate), DC gain exactly 1; order from ``scipy.signal.ellipord`` (9-10 for factors 2..1000).
    Returns None when no decimation takes place (factor 1). The design is cached per rate
    pair (a dozen sensors per run; cost: docs/performance.md); each call gets its own copy.
    """
    sos = _design_antialias(float(solver_rate_hz), float(sample_rate_hz))
    return None if sos is None else sos.copy()   # scipy's sosfilt wants it writeable


@functools.lru_cache(maxsize=64)
def _design_antialias(solver_rate_hz: float, sample_rate_hz: float) -> np.ndarray | None:
    d = _decimation(solver_rate_hz, sample_rate_hz)
    if d == 1:
        return None
    fs_out = solver_rate_hz / d
    order, wn = signal.ellipord(AA_PASSBAND * fs_out, AA_STOPBAND * fs_out, AA_RIPPLE_DB,
                                AA_ATTEN_DB, fs=solver_rate_hz)
    sos = signal.ellip(order, AA_RIPPLE_DB, AA_ATTEN_DB, wn, btype="low", output="sos",
                       fs=solver_rate_hz)
    # An even-order elliptic filter has |H(0)| = 10**(-ripple/20); rescale to a DC gain of
    # exactly 1 so static measurands (dead-load strain, deflection) pass unchanged. The
    # pass-band gain then lies in [1, 10**(ripple/20)] instead.
    dc = np.prod(sos[:, :3].sum(axis=1) / sos[:, 3:].sum(axis=1))
    sos[0, :3] /= dc
    sos.flags.writeable = False
    return sos


def _to_seed_sequence(seed) -> np.random.SeedSequence:
    if seed is None:
        return np.random.SeedSequence()
    if isinstance(seed, np.random.SeedSequence):
        return seed
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise InputError(f"seed must be an int >= 0 or a numpy SeedSequence, got {seed!r}")
    return np.random.SeedSequence(int(seed))


def _per_dim(name: str, value, dims: int, nonneg: bool) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.ndim > 1 or (arr.ndim == 1 and arr.size != dims):
        raise InputError(f"{name} must be a number or a sequence of {dims} numbers, got {value!r}")
    arr = np.broadcast_to(arr, (dims,)).copy()
    if not np.all(np.isfinite(arr)) or (nonneg and np.any(arr < 0)):
        raise InputError(f"{name} must be finite{' and >= 0' if nonneg else ''}, got {value!r}")
    return arr


class SignalChain:
    """Streaming measurement chain of one sensor with ``dims`` channels.

    Parameters
    ----------
    solver_rate_hz : rate of the clean input rows (Hz).
    sample_rate_hz : output rate (Hz); must divide ``solver_rate_hz`` by an integer ``D``.
    dims : channels per row (e.g. 1 for a strain gauge, 3 for a triaxial accelerometer).
    noise_rms : standard deviation of the white Gaussian output noise (unit of the measurand),
        a number or one per channel.
    noise_density : alternatively a one-sided noise density (unit/sqrt(Hz)) over the output
        band [0, fs/2]: ``noise_rms = noise_density * sqrt(sample_rate_hz / 2)``.
    bias : constant offset added to every sample (unit), a number or one per channel.
    adc_range : ``(lo, hi)`` input range; outputs are clipped to it.
    adc_bits : ADC resolution; ``2**bits`` levels ``lo + k q``, ``q = (hi - lo) / 2**bits``,
        input rounded to the nearest level (needs ``adc_range``).
    antialias : apply the elliptic anti-alias filter before decimation (when ``D > 1``);
        False decimates plainly (content above fs/2 then aliases).
    seed : int >= 0 or ``numpy.random.SeedSequence`` (see :func:`sensor_seed`); None draws
        fresh OS entropy (kept in :attr:`seed_sequence`, so the run can be reproduced).
    """

    def __init__(self, solver_rate_hz: float, sample_rate_hz: float, dims: int = 1,
                 noise_rms=0.0, noise_density=None, bias=0.0, adc_range=None,
                 adc_bits: int | None = None, antialias: bool = True, seed=None):
        self.decimation = _decimation(solver_rate_hz, sample_rate_hz)
        self.solver_rate_hz = float(solver_rate_hz)
        self.sample_rate_hz = float(sample_rate_hz)
        if isinstance(dims, bool) or not isinstance(dims, (int, np.integer)) or dims < 1:
            raise InputError(f"dims must be an int >= 1, got {dims!r}")
        self.dims = int(dims)
        if noise_density is not None:
            if np.any(np.asarray(noise_rms, dtype=float) != 0.0):
                raise InputError("give noise_rms or noise_density, not both")
            density = _per_dim("noise_density", noise_density, self.dims, nonneg=True)
            self.noise_rms = density * np.sqrt(self.sample_rate_hz / 2.0)
        else:
            self.noise_rms = _per_dim("noise_rms", noise_rms, self.dims, nonneg=True)
        self.noise_density = self.noise_rms / np.sqrt(self.sample_rate_hz / 2.0)
        self.bias = _per_dim("bias", bias, self.dims, nonneg=False)

        self.adc_range: tuple[float, float] | None = None
        self.adc_bits: int | None = None
        if adc_range is not None:
            try:
                lo, hi = (float(v) for v in adc_range)
            except (TypeError, ValueError):
                raise InputError(f"adc_range must be a pair (lo, hi), got {adc_range!r}") from None
            if not (np.isfinite(lo) and np.isfinite(hi) and hi > lo and np.isfinite(hi - lo)):
                raise InputError(f"adc_range must be finite with hi > lo (and hi - lo finite), "
                                 f"got {adc_range!r}")
            self.adc_range = (lo, hi)
        if adc_bits is not None:
            if self.adc_range is None:
                raise InputError("adc_bits needs adc_range = (lo, hi)")
            if isinstance(adc_bits, bool) or not isinstance(adc_bits, (int, np.integer)) \
                    or not 1 <= adc_bits <= 32:
                raise InputError(f"adc_bits must be an int in 1..32, got {adc_bits!r}")
            self.adc_bits = int(adc_bits)

        self.antialias = bool(antialias)
        self.sos = design_antialias(solver_rate_hz, sample_rate_hz) if self.antialias else None

        self.seed_sequence = _to_seed_sequence(seed)
        self.reset()

    # ------------------------------------------------------------------ properties
    @property
    def quantum(self) -> float | None:
        """ADC step ``q = (hi - lo) / 2**bits`` (unit), or None without quantisation."""
        if self.adc_bits is None or self.adc_range is None:   # bits need a range
            return None
        lo, hi = self.adc_range
        return (hi - lo) / 2.0 ** self.adc_bits

    def frequency_response(self, f_hz) -> np.ndarray:
        """Complex gain of the anti-alias filter at ``f_hz`` (1 when there is no filter)."""
        f = np.atleast_1d(np.asarray(f_hz, dtype=float))
        if self.sos is None:
            h = np.ones(f.shape, dtype=complex)
        else:
            _, h = signal.sosfreqz(self.sos, worN=f, fs=self.solver_rate_hz)
        return h if np.ndim(f_hz) else h[0]

    def group_delay(self, f_hz) -> np.ndarray | float:
        """Group delay (s) of the anti-alias filter at ``f_hz`` (0 without a filter)."""
        f = np.atleast_1d(np.asarray(f_hz, dtype=float))
        if self.sos is None:
            gd = np.zeros(f.shape)
        else:
            gd = np.zeros(f.shape)
            w = 2 * np.pi * f / self.solver_rate_hz
            for sec in self.sos:  # sum of the sections' delays, in solver samples
                gd += signal.group_delay((sec[:3], sec[3:]), w=w)[1]
            gd /= self.solver_rate_hz
        return gd if np.ndim(f_hz) else float(gd[0])

    # ------------------------------------------------------------------ streaming
    def reset(self, seed=None) -> None:
        """Back to step 0: empty filter state, noise stream restarted (or reseeded)."""
        if seed is not None:
            self.seed_sequence = _to_seed_sequence(seed)
        self._rng = np.random.default_rng(self.seed_sequence)
        self._zi = None
        self.steps = 0  # solver rows consumed since the reset
        self.n_clipped = 0  # output values the ADC clipped (saturated)

    def process(self, clean_chunk):
        """Consume ``clean_chunk`` (k, dims) rows at the solver rate, in time order.

        Returns ``(indices (k',), measured (k', dims), clean (k', dims))``: the rows of the chunk
        that are sample instants (global steps that are multiples of the decimation factor,
        step 0 included), the measured values there and the clean (unfiltered) truth there.
        """
        return process_chains([self], [clean_chunk])[0]

    def skip(self, k: int) -> None:
        """Pass over ``k`` solver rows without output (the measurand does not exist there,
        e.g. a vehicle not yet on its way or retired): the sample grid keeps its global
        step phase, and the filter forgets its state, so the next :meth:`process` starts in
        steady state at its first value instead of ringing from a jump."""
        if k:
            self.steps += int(k)
            self._zi = None

    def _check(self, clean_chunk) -> np.ndarray:
        x = np.asarray(clean_chunk, dtype=float)
        if x.ndim == 1 and self.dims == 1:
            x = x[:, None]
        if x.ndim != 2 or x.shape[1] != self.dims:
            raise ValueError(f"clean_chunk must have shape (k, {self.dims}), got {np.shape(clean_chunk)}")
        if not np.all(np.isfinite(x)):
            raise ValueError("clean_chunk contains NaN or inf")
        if x.shape[0] and self.sos is not None and self._zi is None:
            # start in steady state at the first value (no start-up ramp)
            self._zi = _sosfilt_zi(self.sos)[:, :, None] * x[0][None, None, :]
        return x

    def _finish(self, x: np.ndarray, y: np.ndarray | None):
        """The rest of :meth:`process` given ``y``, the anti-alias filter's output for ``x``
        (None without a filter); the filter state is already advanced."""
        k = x.shape[0]
        first = (-self.steps) % self.decimation
        idx = np.arange(first, k, self.decimation, dtype=np.intp)
        if k == 0:
            return idx, np.empty((0, self.dims)), np.empty((0, self.dims))
        filtered = y[idx] if y is not None else x[idx]   # y is None without a filter
        self.steps += k

        measured = filtered + self.bias
        if np.any(self.noise_rms > 0):
            measured = measured + self._rng.standard_normal(measured.shape) * self.noise_rms
        if self.adc_range is not None:
            lo, hi = self.adc_range
            if self.adc_bits is None:
                clip = (measured < lo) | (measured > hi)
                measured = np.clip(measured, lo, hi)
            else:
                q = self.quantum
                code = np.rint((measured - lo) / q)
                top = 2.0 ** self.adc_bits - 1
                clip = (code < 0) | (code > top)
                measured = lo + q * np.clip(code, 0.0, top)
            self.n_clipped += int(np.count_nonzero(clip))
        return idx, measured, x[idx].copy()

    def __repr__(self):
        return (f"SignalChain({self.solver_rate_hz:g} Hz -> {self.sample_rate_hz:g} Hz, "
                f"D={self.decimation}, dims={self.dims}, antialias="
                f"{'elliptic, %d SOS sections' % len(self.sos) if self.sos is not None else 'off'}, "
                f"noise_rms={self.noise_rms.tolist()}, bias={self.bias.tolist()}, "
                f"adc={self.adc_range}, bits={self.adc_bits})")


#: sosfilt_zi by filter design (a run has one or two designs; cost: docs/performance.md)
_ZI: dict[bytes, np.ndarray] = {}


def _sosfilt_zi(sos: np.ndarray) -> np.ndarray:
    """``scipy.signal.sosfilt_zi(sos)``, cached per design (read-only; bounded)."""
    key = repr(sos.shape).encode() + sos.tobytes()
    zi = _ZI.get(key)
    if zi is None:
        zi = signal.sosfilt_zi(sos)
        zi.flags.writeable = False
        if len(_ZI) >= 64:
            _ZI.clear()
        _ZI[key] = zi
    return zi


def process_chains(chains, chunks) -> list:
    """``[chain.process(chunk) ...]`` for pairs of distinct chains and their chunks, with the
    anti-alias filters of chains of one design (and chunk length) run as one ``sosfilt``
    over all their columns: the same values bit for bit (sosfilt filters each column on its
    own), one call instead of one per chain. Every chunk is checked before any state moves."""
    xs = [c._check(x) for c, x in zip(chains, chunks)]
    ys: list = [None] * len(chains)
    groups: dict[tuple, list[int]] = {}
    for i, (c, x) in enumerate(zip(chains, xs)):
        if c.sos is not None and x.shape[0]:
            groups.setdefault((c.sos.shape, c.sos.tobytes(), x.shape[0]), []).append(i)
    for idx in groups.values():
        sos = chains[idx[0]].sos
        if len(idx) == 1:
            c = chains[idx[0]]
            ys[idx[0]], c._zi = signal.sosfilt(sos, xs[idx[0]], axis=0, zi=c._zi)
            continue
        y, zf = signal.sosfilt(sos, np.concatenate([xs[i] for i in idx], axis=1), axis=0,
                               zi=np.concatenate([chains[i]._zi for i in idx], axis=2))
        col = 0
        for i in idx:
            d = xs[i].shape[1]
            ys[i], chains[i]._zi = y[:, col:col + d], zf[:, :, col:col + d]
            col += d
    return [c._finish(x, y) for c, x, y in zip(chains, xs, ys)]
