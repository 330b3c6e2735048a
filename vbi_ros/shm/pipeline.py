"""The reference monitoring pipeline, ROS-free: streams in, one result per window out.

>>> p = MonitorPipeline(["A1", "A2"], MonitorConfig(window_s=60, step_s=30))  # doctest: +SKIP
>>> for r in p.push("A1", t, a1) + p.push("A2", t, a2): print(r.state, r.indicator)  # doctest: +SKIP

Windows (:mod:`~vbi_ros.shm.windows`) -> modes (:mod:`~vbi_ros.shm.identify`, pyOMA2) ->
tracks (:mod:`~vbi_ros.shm.tracking`) -> residuals compensated for temperature and traffic
(:mod:`~vbi_ros.shm.compensation`) -> Hotelling T^2 and its threshold
(:mod:`~vbi_ros.shm.indicator`) -> alarm (:mod:`~vbi_ros.shm.alarm`). The result depends
only on the samples and the config, not on how they are chunked: the node and
``vbi-ros monitor`` on a bag give the same results.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from vbi_ros.shm.alarm import ALARM, NORMAL, TRAINING, AlarmState
from vbi_ros.shm.compensation import EnvironmentModel, vibration_level
from vbi_ros.shm.config import MonitorConfig
from vbi_ros.shm.identify import Mode, band, identify
from vbi_ros.shm.indicator import Hotelling
from vbi_ros.shm.tracking import Track, build_tracks, match, track_frequencies
from vbi_ros.shm.windows import Window, WindowBuffer

__all__ = ["MonitorPipeline", "WindowResult", "TrackedMode", "TRAINING", "NORMAL", "ALARM"]


def identify_timed(data, fs: float, config: MonitorConfig) -> tuple[list[Mode], float]:
    """:func:`~vbi_ros.shm.identify.identify` and its wall time (s); a module-level function
    so a process pool can run it."""
    t0 = time.perf_counter()
    modes = identify(data, fs, config)
    return modes, time.perf_counter() - t0


@dataclass(frozen=True)
class TrackedMode:
    """An identified mode with its track (None: unmatched, or during training) and MAC."""

    mode: Mode
    track: int | None = None
    mac: float | None = None


@dataclass(frozen=True)
class WindowResult:
    """What the pipeline says about one window (times in sim s)."""

    index: int
    t_start: float
    t_end: float
    modes: tuple[TrackedMode, ...]
    temperature: float          # deg C, NaN if not measured
    state: str                  # training | normal | alarm
    indicator: float            # T^2, NaN in training or without tracked modes
    threshold: float            # UCL for `dof` modes, NaN likewise
    dof: int                    # tracked modes in the indicator
    alarm_since: float | None   # sim time the current alarm was raised
    track_frequencies: tuple[float, ...] = ()   # Hz per track, NaN where missing
    vibration: float = float("nan")   # log10 RMS acceleration (m/s^2) of the window
    wall_s: float = 0.0         # identification time (not part of the result's identity)

    @property
    def exceeded(self) -> bool | None:
        """Indicator above threshold (None without an indicator)."""
        if not (math.isfinite(self.indicator) and math.isfinite(self.threshold)):
            return None
        return self.indicator > self.threshold


@dataclass
class _Training:
    windows: list = field(default_factory=list)   # (modes, covariates, t_end): no samples


class MonitorPipeline:
    """Streams of several accelerometers (and optionally a temperature) -> window results.

    Args:
        sensors: channel names (sensor ids), the column order of mode shapes.
        config: :class:`MonitorConfig`.
        temperature: whether a temperature stream will be pushed (windows then wait for a
            temperature sample at or after their end, or for :meth:`finish`).
        executor: a :class:`concurrent.futures.Executor` to identify windows on (several
            at once); None: identify in the calling thread. Tracking, compensation and the
            chart stay in window order, so the results are the same (tested); with an
            executor a result comes back once its identification is done (at the latest
            when ``max_ahead`` windows wait, or at :meth:`finish`).
        max_ahead: windows identified ahead at most (their samples are held meanwhile).
    """

    def __init__(self, sensors, config: MonitorConfig, temperature: bool = False,
                 executor=None, max_ahead: int = 4):
        self.sensors = list(sensors)
        self.config = config
        self.buffer = WindowBuffer(self.sensors, config.window_s, config.step_s)
        self.with_temperature = bool(temperature)
        self._temp_t: list[np.ndarray] = []
        self._temp_v: list[np.ndarray] = []
        self._temp_last = -math.inf
        self._pending: list[tuple[Window, Any]] = []   # (window, Future or None)
        self.executor = executor
        self.max_ahead = max(1, int(max_ahead))
        self._training = _Training()
        self.tracks: list[Track] = []
        self.model = EnvironmentModel()
        self.chart = Hotelling(config.false_alarm_rate, window_s=config.window_s)
        self.alarm = AlarmState(config.alarm_after, config.clear_after)
        self.trained = False
        self.processed = 0
        self.problem: str | None = None

    # -- input ---------------------------------------------------------------------------
    def push(self, sensor: str, t, values) -> list[WindowResult]:
        """Samples of one accelerometer (``t`` sim s, increasing; m/s^2); returns the results
        of the windows they complete."""
        new = self.buffer.push(sensor, t, values)
        if new:
            band(self.config, new[0].fs)   # fmax above Nyquist: one clear error, early
        for w in new:
            fut = (None if self.executor is None
                   else self.executor.submit(identify_timed, w.data, w.fs, self.config))
            self._pending.append((w, fut))
        return self._process(final=False)

    def push_temperature(self, t, values) -> list[WindowResult]:
        """Temperature samples (sim s, deg C)."""
        t = np.asarray(t, dtype=float).ravel()
        if len(t):
            self._temp_t.append(t)
            self._temp_v.append(np.asarray(values, dtype=float).ravel())
            self._temp_last = max(self._temp_last, float(t[-1]))
        return self._process(final=False)

    def finish(self) -> list[WindowResult]:
        """End of data: process windows still waiting for temperature."""
        return self._process(final=True)

    # -- processing ------------------------------------------------------------------------
    def _temperature(self, w: Window) -> float:
        """Mean temperature over the window (NaN without samples); drops older samples."""
        if not self._temp_t:
            return float("nan")
        t, v = np.concatenate(self._temp_t), np.concatenate(self._temp_v)
        sel = (t >= w.t_start) & (t < w.t_end)
        keep = t >= w.t_start + self.config.step_s     # the next window's start
        self._temp_t, self._temp_v = [t[keep]], [v[keep]]
        return float(np.mean(v[sel])) if sel.any() else float("nan")

    def _process(self, final: bool) -> list[WindowResult]:
        out = []
        while self._pending:
            w, fut = self._pending[0]
            if self.with_temperature and not final and self._temp_last < w.t_end:
                break
            if (fut is not None and not final and not fut.done()
                    and len(self._pending) <= self.max_ahead):
                break
            self._pending.pop(0)
            out.append(self._one(w, None if fut is None else fut.result()))
        return out

    def _one(self, w: Window, identified=None) -> WindowResult:
        modes, wall = (identify_timed(w.data, w.fs, self.config) if identified is None
                       else identified)
        cov = (self._temperature(w), vibration_level(w.data))
        return self.process_identified(w.index, w.t_start, w.t_end, modes, cov, wall)

    def process_identified(self, index: int, t_start: float, t_end: float, modes,
                           covariates, wall_s: float = 0.0) -> WindowResult:
        """The stages after identification, for one window: tracking, compensation, the
        chart and the alarm. :meth:`push` ends here; called directly it re-scores modes
        identified elsewhere (the ``/vbi/shm/modes`` of a recorded run, with other chart
        settings) without the samples. Windows must come in time order.

        Args:
            index, t_start, t_end: the window (sim s).
            modes: its identified :class:`~vbi_ros.shm.identify.Mode` list.
            covariates: (temperature deg C, vibration level log10 m/s^2), NaN if unknown
                (:data:`~vbi_ros.shm.compensation.COVARIATES`).
            wall_s: the identification's wall time (reported, not part of the result).
        """
        cov = np.asarray(covariates, dtype=float).reshape(2)
        self.processed += 1
        if not self.trained:
            self._training.windows.append((modes, cov, t_end))
            if len(self._training.windows) >= self.config.training_windows:
                self._train()
            return WindowResult(index, t_start, t_end, tuple(TrackedMode(m) for m in modes),
                                float(cov[0]), TRAINING, float("nan"), float("nan"), 0, None,
                                (), float(cov[1]), wall_s)
        assigned = match(modes, self.tracks, self.config)
        freqs = track_frequencies(modes, assigned, len(self.tracks))
        tm = tuple(TrackedMode(m, k, a) for m, (k, a) in zip(modes, assigned))
        if self.problem:
            t2, ucl, dof = float("nan"), float("nan"), 0
        else:
            t2, ucl, dof = self.chart.score(self.model.residual(freqs, cov),
                                            self.model.inflation(cov))
        exceeded = None if not (math.isfinite(t2) and math.isfinite(ucl)) else t2 > ucl
        state = self.alarm.update(exceeded, t_end)
        return WindowResult(index, t_start, t_end, tm, float(cov[0]), state, t2, ucl, dof,
                            self.alarm.since, tuple(float(f) for f in freqs), float(cov[1]),
                            wall_s)

    def _train(self) -> None:
        wins = self._training.windows
        self.tracks = build_tracks([m for m, _, _ in wins], self.config)
        self.trained = True
        if not self.tracks:
            self.problem = (f"no mode was found in >= {self.config.min_presence:.0%} of the "
                            f"{len(wins)} training windows")
            return
        rows, covs, ends = [], [], []
        for modes, cov, t_end in wins:   # replay training in order: tracks follow as live
            assigned = match(modes, self.tracks, self.config)
            rows.append(track_frequencies(modes, assigned, len(self.tracks)))
            covs.append(cov)
            ends.append(t_end)
        freqs, x = np.array(rows), np.array(covs)
        self.model.fit(freqs, x)
        resid = np.array([self.model.residual(f, c) for f, c in zip(freqs, x)])
        try:
            self.chart.fit(resid, np.array(ends), self.model.design(x))
        except ValueError as exc:
            self.problem = str(exc)
        self._training.windows = []   # keep no raw data
