"""Mode tracking over windows: reference modes from the training windows, then a one-to-one
match of each window's modes to the tracks by frequency and MAC.

References: the training windows' modes pooled and sorted by frequency, split wherever two
neighbours differ by more than ``freq_tol / 2`` (relative); a group found in at least
``min_presence`` of the training windows is a track, with the median frequency and the
shape of the member nearest that median. Matching: a mode may join a track if its
frequency is within ``freq_tol`` of the track's last matched frequency (so tracks follow
slow drifts: temperature, damage) and its MAC with the track's reference shape is at least
``mac_min``; among the allowed pairs the assignment minimising
sum(|df|/f/freq_tol + 1 - MAC) is taken (scipy's linear_sum_assignment).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import linear_sum_assignment

from vbi_ros.shm.config import MonitorConfig
from vbi_ros.shm.identify import Mode, mac

_BIG = 1e9


@dataclass
class Track:
    """A tracked mode: ``index``, reference frequency (Hz) and shape, last matched frequency."""

    index: int
    f_ref: float
    shape: tuple[float, ...]
    f_last: float


def build_tracks(windows: list[list[Mode]], config: MonitorConfig) -> list[Track]:
    """Tracks from the modes of the training windows (one list of modes per window)."""
    pooled = sorted(((m.frequency_hz, w, m) for w, modes in enumerate(windows) for m in modes),
                    key=lambda x: x[0])
    groups: list[list] = []
    for item in pooled:
        if groups and item[0] - groups[-1][-1][0] <= config.freq_tol / 2 * item[0]:
            groups[-1].append(item)
        else:
            groups.append([item])
    tracks: list[Track] = []
    need = config.min_presence * len(windows)
    for g in groups:
        if len({w for _, w, _ in g}) < need:
            continue
        freqs = np.array([f for f, _, _ in g])
        med = float(np.median(freqs))
        nearest = g[int(np.argmin(np.abs(freqs - med)))][2]
        tracks.append(Track(len(tracks), med, nearest.shape, med))
    return tracks


def match(modes: list[Mode], tracks: list[Track], config: MonitorConfig,
          update: bool = True) -> list[tuple[int | None, float | None]]:
    """(track index or None, MAC with the track's reference or None) for each mode; with
    ``update`` the matched tracks' last frequencies move to the matched modes'."""
    out: list[tuple[int | None, float | None]] = [(None, None)] * len(modes)
    if not modes or not tracks:
        return out
    cost = np.full((len(tracks), len(modes)), _BIG)
    macs = np.zeros_like(cost)
    for i, tr in enumerate(tracks):
        for j, m in enumerate(modes):
            df = abs(m.frequency_hz - tr.f_last) / tr.f_last
            macs[i, j] = mac(m.shape, tr.shape) if len(m.shape) == len(tr.shape) else 0.0
            if df <= config.freq_tol and macs[i, j] >= config.mac_min:
                cost[i, j] = df / config.freq_tol + 1.0 - macs[i, j]
    rows, cols = linear_sum_assignment(cost)
    for i, j in zip(rows, cols):
        if cost[i, j] < _BIG:
            out[j] = (int(i), float(macs[i, j]))
            if update:
                tracks[i].f_last = modes[j].frequency_hz
    return out


def track_frequencies(modes: list[Mode], assigned, n_tracks: int) -> np.ndarray:
    """(n_tracks,) frequency of each track in this window, NaN where not found."""
    f = np.full(n_tracks, np.nan)
    for m, (k, _) in zip(modes, assigned):
        if k is not None:
            f[k] = m.frequency_hz
    return f
