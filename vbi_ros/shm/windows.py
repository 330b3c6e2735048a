"""Sliding windows over several sensor streams, in sim time, fed in any chunking.

Window k covers ``[k*step - window, k*step)`` (s, sim time): windows end on multiples of
``step_s``, so a node that joins late and a run over a bag cut the same windows. A sample at
time t belongs to the window if ``start - dt/2 <= t < end - dt/2`` (dt = the channel's sample
period). A window is complete once every channel has a sample at or after ``end - 1.5 dt``
(its last sample); it is emitted only if every channel holds exactly ``round(window/dt)``
samples (a gap or a late start makes it ``skipped``, never padded). Memory: only the
samples of the windows still open are kept.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from vbi_ros.errors import ConfigError

#: samples whose spacing gives a channel's sample period (median of the first 10 spacings)
_N_RATE = 11


@dataclass(frozen=True)
class Window:
    """One window: ``data`` (n_samples, n_channels) in channel order, ``fs`` (Hz)."""

    index: int
    t_start: float
    t_end: float
    fs: float
    data: np.ndarray


class _Channel:
    def __init__(self) -> None:
        self.t: list[np.ndarray] = []
        self.v: list[np.ndarray] = []
        self.dt: float | None = None
        self.last = -math.inf
        self.first = math.inf

    def push(self, t: np.ndarray, v: np.ndarray) -> None:
        if len(t) == 0:
            return
        if t[0] <= self.last or np.any(np.diff(t) <= 0):
            raise ConfigError(f"sample times must increase (got {t[0]:.9g} s after "
                              f"{self.last:.9g} s)")
        self.t.append(t)
        self.v.append(v)
        self.first = min(self.first, float(t[0]))
        self.last = float(t[-1])
        if self.dt is None:
            allt = np.concatenate(self.t)
            if len(allt) >= _N_RATE:   # the first samples only: independent of the chunking
                self.dt = float(np.median(np.diff(allt[:_N_RATE])))

    @property
    def period(self) -> float:
        """The sample period (s), once known (``dt`` is None before the first samples)."""
        assert self.dt is not None, "sample period asked for before it is known"
        return self.dt

    def arrays(self) -> tuple[np.ndarray, np.ndarray]:
        if len(self.t) > 1:
            self.t, self.v = [np.concatenate(self.t)], [np.concatenate(self.v)]
        return (self.t[0], self.v[0]) if self.t else (np.zeros(0), np.zeros(0))

    def drop_before(self, t_min: float) -> None:
        t, v = self.arrays()
        keep = t >= t_min
        if len(t) and not keep.all():
            self.t, self.v = [t[keep]], [v[keep]]


class WindowBuffer:
    """Cuts sliding windows from channels pushed piecewise (``push(channel, t, values)``).

    Args:
        channels: channel names, in the column order of :attr:`Window.data`.
        window_s: window length (s).
        step_s: time between window ends (s).
    """

    def __init__(self, channels, window_s: float, step_s: float):
        self.channels = list(channels)
        if not self.channels:
            raise ConfigError("no channels to monitor")
        if len(set(self.channels)) != len(self.channels):
            raise ConfigError(f"channels listed twice: {self.channels}")
        self.window_s, self.step_s = float(window_s), float(step_s)
        self._ch = {c: _Channel() for c in self.channels}
        self._next: int | None = None      # index of the next window to cut
        self.skipped: list[tuple[int, str]] = []

    def push(self, channel: str, t, values) -> list[Window]:
        """Add samples (``t`` s, increasing; ``values`` same length) of one channel; returns
        the windows this completes (in order)."""
        if channel not in self._ch:
            raise ConfigError(f"unknown channel {channel!r}; monitoring {self.channels}")
        t = np.asarray(t, dtype=float).ravel()
        v = np.asarray(values, dtype=float).ravel()
        if t.shape != v.shape:
            raise ConfigError(f"{channel}: {len(t)} times but {len(v)} values")
        self._ch[channel].push(t, v)
        return self._ready()

    def _first_index(self) -> int:
        start = max(c.first for c in self._ch.values())
        dt = max(c.period for c in self._ch.values())
        # first window whose start is at or after the latest channel start (half-sample slack)
        return math.ceil((start - dt / 2 + self.window_s) / self.step_s - 1e-9)

    def _ready(self) -> list[Window]:
        chans = list(self._ch.values())
        if any(c.dt is None for c in chans):
            return []
        if self._next is None:
            self._next = self._first_index()
        out = []
        while True:
            k = self._next
            end = k * self.step_s
            start = end - self.window_s
            if not all(c.last >= end - 1.5 * c.period for c in chans):
                break
            cols, why = [], ""
            fs = round(1.0 / chans[0].period, 6)   # 200.0 Hz, not 199.99999999999997
            for name, c in self._ch.items():
                t, v = c.arrays()
                sel = (t >= start - c.period / 2) & (t < end - c.period / 2)
                n_expected = round(self.window_s / c.period)
                if sel.sum() != n_expected:
                    why = f"{name} has {int(sel.sum())} of {n_expected} samples"
                    break
                if abs(c.period - chans[0].period) > 1e-9 * c.period:
                    raise ConfigError(f"channels sample at different rates ({name}: "
                                      f"{1 / c.period:g} Hz, {self.channels[0]}: {fs:g} Hz)")
                cols.append(v[sel])
            if why:
                self.skipped.append((k, why))
            else:
                out.append(Window(k, start, end, fs, np.column_stack(cols)))
            self._next = k + 1
            for c in chans:
                c.drop_before(self._next * self.step_s - self.window_s - c.period)
        return out
