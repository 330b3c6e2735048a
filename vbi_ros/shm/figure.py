"""The score figure: damage indicator with threshold, onsets and alarms; identified
frequencies against the ground truth."""
from __future__ import annotations

import math

import numpy as np

from vbi_ros.plots.style import COLORS, new_figure, save, style
from vbi_ros.shm.messages import Outputs
from vbi_ros.shm.score import ALARM_LEVEL, STALE_LEVEL
from vbi_ros.shm.truth import TruthTimeline

__all__ = ["score_figure"]


def score_figure(outputs: Outputs, truth: TruthTimeline, path, title: str = "") -> None:
    """Write a PNG: top, the indicator (log scale) and its threshold over sim time, damage
    onsets (vertical lines) and alarm periods (shaded); bottom, the identified frequencies
    per window (dots) and the ground-truth frequencies (lines, following temperature)."""
    with style():
        save(_draw(outputs, truth, title), path)


def _draw(outputs: Outputs, truth: TruthTimeline, title: str):
    times = [r.t_end for r in outputs.modes] + list(outputs.indicator_t) + \
        [a.t for a in outputs.alarms]
    t_max = max(times) if times else 1.0
    unit, div = ("h", 3600.0) if t_max > 3 * 3600 else (("min", 60.0) if t_max > 600 else
                                                       ("s", 1.0))
    fig, axes = new_figure(2, 1, height=5.5, sharex=True)
    ax1, ax2 = axes[:, 0]
    ok = np.isfinite(outputs.indicator) & (outputs.indicator > 0)
    if ok.any():
        ax1.semilogy(outputs.indicator_t[ok] / div, outputs.indicator[ok], ".-", lw=0.8,
                     color=COLORS["intact"], label="indicator")
    okt = np.isfinite(outputs.threshold)
    if okt.any():
        ax1.semilogy(outputs.indicator_t[okt] / div, outputs.threshold[okt], "--", color=COLORS["cracked"],
                     lw=1.0, label="threshold")
    alarms = sorted(outputs.alarms, key=lambda a: a.t)
    for a, b in zip(alarms, alarms[1:] + [None]):
        if a.level in (ALARM_LEVEL, STALE_LEVEL):
            ax1.axvspan(a.t / div, (b.t if b else a.t) / div, lw=0, alpha=0.15,
                        color=COLORS["cracked"] if a.level == ALARM_LEVEL else "0.5")
    for on in truth.onsets():
        if not on.from_start:
            for ax in (ax1, ax2):
                ax.axvline(on.t / div, color=COLORS["reference"], lw=1.0, ls=":")
    ax1.set_ylabel("damage indicator (-)")
    ax1.legend(loc="upper left")
    ax1.set_title(title or "SHM pipeline score: indicator, threshold, damage onsets (dotted), "
                  "alarms (red), training (grey)")
    f_all = []
    for r in outputs.modes:
        if len(r.frequencies):
            ax2.plot(np.full(len(r.frequencies), r.t_end / div), r.frequencies, ".",
                     color=COLORS["intact"], ms=3)
            f_all.extend(r.frequencies)
    top = (max(f_all) * 1.1) if f_all else 10.0
    st = truth.states
    t0 = min(times) if times else 0.0
    for i, s in enumerate(st):
        a = t0 if not math.isfinite(s.t_from) else max(t0, s.t_from)
        b = st[i + 1].t_from if i + 1 < len(st) else t_max
        # the truth follows temperature: f_state * sqrt(E/E_ref) at the state samples
        tt = truth.ratio_t[(truth.ratio_t >= a) & (truth.ratio_t < b)]
        tt = np.array([a, b]) if len(tt) < 2 else tt
        scale = np.array([truth.scale_over(t, t) for t in tt])
        for f in s.frequencies_hz[s.frequencies_hz <= top]:
            ax2.plot(tt / div, f * scale, color=COLORS["cracked"], lw=1.0)
    ax2.set_ylim(0, top)
    ax2.set_ylabel("frequency (Hz)")
    ax2.set_xlabel(f"sim time ({unit})")
    ax2.plot([], [], ".", color=COLORS["intact"], label="identified")
    ax2.plot([], [], color=COLORS["cracked"], label="ground truth")
    ax2.legend(loc="upper left")
    return fig
