"""Scoring a pipeline's harness outputs against the ground truth (metrics: docs/shm.md).

All times are sim seconds. Inputs: :class:`~vbi_ros.shm.messages.Outputs` (anyone's
pipeline) and a :class:`~vbi_ros.shm.truth.TruthTimeline`.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np

from vbi_ros.shm.messages import Outputs
from vbi_ros.shm.truth import TruthTimeline

__all__ = ["ALARM_LEVEL", "STALE_LEVEL", "DAY_S", "ModeScore", "OnsetScore", "Score",
           "match_truth", "score_frequencies", "score", "table"]

ALARM_LEVEL = 2     # diagnostic_msgs/DiagnosticStatus.ERROR
STALE_LEVEL = 3     # not monitoring (training)
DAY_S = 86400.0


@dataclass
class ModeScore:
    """Frequency-tracking error of truth mode ``mode`` (1-based) over the scored windows."""

    mode: int
    truth_hz: float              # mean truth frequency over the scored windows
    windows: int                 # scored windows (not straddling a truth change)
    found: int                   # windows where a mode was matched to it
    found_rate: float
    bias_hz: float | None        # mean of (identified - truth)
    rms_hz: float | None
    max_abs_hz: float | None
    rms_rel: float | None        # RMS of (identified - truth) / truth


@dataclass
class OnsetScore:
    """Detection of one damage onset."""

    t: float | None              # onset (sim s); None: damaged from the start of the record
    status: str                  # detected | missed | already_in_alarm | not_monitored |
    #                              before_training (damaged from the start, no alarm)
    delay_s: float | None = None
    alarm_t: float | None = None
    location_error_m: float | None = None


@dataclass
class Score:
    modes: list = field(default_factory=list)
    onsets: list = field(default_factory=list)
    false_alarms: int = 0
    intact_monitored_s: float = 0.0
    false_alarms_per_day: float | None = None
    missed_detections: int = 0
    location_error_m: float | None = None
    gate: float = 0.05
    notes: list = field(default_factory=list)

    def as_dict(self) -> dict:
        return _clean(asdict(self))


def _clean(x):
    if isinstance(x, dict):
        return {k: _clean(v) for k, v in x.items()}
    if isinstance(x, list):
        return [_clean(v) for v in x]
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, np.floating):
        return _clean(float(x))
    return x


def match_truth(found: np.ndarray, truth: np.ndarray, gate: float) -> np.ndarray:
    """For each truth frequency, the identified frequency nearest it (NaN if none): within
    ``gate`` (relative) and nearer to it than to any other truth frequency."""
    out = np.full(len(truth), np.nan)
    if len(found) == 0:
        return out
    for i, ft in enumerate(truth):
        cand = found[np.abs(found - ft) <= gate * ft]
        if len(cand) == 0:
            continue
        # nearer to this truth mode than to any other
        others = np.delete(truth, i)
        if len(others):
            d_other = np.min(np.abs(cand[:, None] - others[None, :]), axis=1)
            cand = cand[np.abs(cand - ft) < d_other]
        if len(cand):
            out[i] = cand[np.argmin(np.abs(cand - ft))]
    return out


def score_frequencies(outputs: Outputs, truth: TruthTimeline, gate: float) -> list[ModeScore]:
    """Per truth mode, the tracking error over windows not straddling a truth change; the
    truth of a window follows temperature (:meth:`TruthTimeline.frequencies_over`)."""
    rows = []            # (truth (n,), matched (n,))
    for rec in outputs.modes:
        if truth.change_in(rec.t_start, rec.t_end):
            continue
        ft = truth.frequencies_over(rec.t_start, rec.t_end)
        rows.append((ft, match_truth(rec.frequencies, ft, gate)))
    if not rows:
        return []
    n = min(len(ft) for ft, _ in rows)
    ft = np.array([r[0][:n] for r in rows])
    fm = np.array([r[1][:n] for r in rows])
    ever = np.where(np.isfinite(fm).any(axis=0))[0]
    if len(ever) == 0:
        return []
    out = []
    for i in range(int(ever.max()) + 1):
        ok = np.isfinite(fm[:, i])
        e = fm[ok, i] - ft[ok, i]
        k = int(ok.sum())
        out.append(ModeScore(
            i + 1, float(ft[:, i].mean()), len(rows), k, k / len(rows),
            float(e.mean()) if k else None,
            float(np.sqrt(np.mean(e ** 2))) if k else None,
            float(np.max(np.abs(e))) if k else None,
            float(np.sqrt(np.mean((e / ft[ok, i]) ** 2))) if k else None))
    return out


def _edges(alarms) -> list[int]:
    """Indices of alarm records that raise an alarm (level ERROR after not ERROR)."""
    out = []
    prev = False
    for k, a in enumerate(alarms):
        on = a.level == ALARM_LEVEL
        if on and not prev:
            out.append(k)
        prev = on
    return out


def score(outputs: Outputs, truth: TruthTimeline, gate: float = 0.05) -> Score:
    """All metrics (definitions: docs/shm.md, "Metrics")."""
    sc = Score(gate=gate)
    sc.modes = score_frequencies(outputs, truth, gate)
    if not outputs.modes:
        sc.notes.append("no /vbi/shm/modes messages: no frequency-tracking error")
    alarms = sorted(outputs.alarms, key=lambda a: a.t)
    if not alarms:
        sc.notes.append("no /vbi/shm/alarm messages: no detection metrics")
        return sc
    edges = _edges(alarms)
    times = np.array([a.t for a in alarms])
    monitoring = [a for a in alarms if a.level != STALE_LEVEL]
    t_mon0 = monitoring[0].t if monitoring else math.inf
    t_last = alarms[-1].t
    # false alarms: raised while the truth is intact
    for k in edges:
        if not truth.at(alarms[k].t).damaged:
            sc.false_alarms += 1
    sc.intact_monitored_s = _intact_seconds(truth, t_mon0, t_last)
    if sc.intact_monitored_s > 0:
        sc.false_alarms_per_day = sc.false_alarms / (sc.intact_monitored_s / DAY_S)
    # detections
    onsets = truth.onsets()
    loc_errors = []
    for j, on in enumerate(onsets):
        t_on = alarms[0].t if on.from_start else on.t
        t_next = onsets[j + 1].t if j + 1 < len(onsets) else math.inf
        o = OnsetScore(None if on.from_start else on.t, "missed")
        if t_last < t_on or t_mon0 > min(t_next, t_last):
            o.status = "not_monitored"
        else:
            before = np.searchsorted(times, t_on, side="left") - 1
            if before >= 0 and alarms[before].level == ALARM_LEVEL and not on.from_start:
                o.status = "already_in_alarm"
            else:
                hit = [k for k in edges if t_on <= alarms[k].t < t_next]
                if hit:
                    k = hit[0]
                    o.status, o.alarm_t = "detected", alarms[k].t
                    o.delay_s = alarms[k].t - t_on
                    loc = next((a for a in alarms[k:] if a.t < t_next
                                and a.location_x is not None), None)
                    cracks = truth.states[on.state].cracks
                    if loc is not None and cracks:
                        o.location_error_m = float(min(abs(loc.location_x - x) for x in cracks))
                        loc_errors.append(o.location_error_m)
                elif on.from_start:
                    o.status = "before_training"     # trained on damaged data: not a miss
                else:
                    sc.missed_detections += 1
        sc.onsets.append(o)
    if loc_errors:
        sc.location_error_m = float(np.mean(loc_errors))
    if any(on.from_start for on in onsets):
        sc.notes.append("damaged from the start of the record: the pipeline trained on damaged "
                        "data, so no detection can be expected (today's runs have one state)")
    return sc


def _intact_seconds(truth: TruthTimeline, t0: float, t1: float) -> float:
    if not t1 > t0:
        return 0.0
    total = 0.0
    st = truth.states
    for i, s in enumerate(st):
        a = max(t0, s.t_from)
        b = min(t1, st[i + 1].t_from if i + 1 < len(st) else math.inf)
        if b > a and not s.damaged:
            total += b - a
    return total


def table(sc: Score) -> str:
    """The printed summary."""
    lines = ["frequency tracking (identified - truth, over windows not straddling a change):",
             f"  {'mode':>4} {'truth Hz':>9} {'found':>11} {'bias Hz':>10} {'RMS Hz':>9} "
             f"{'max|e| Hz':>9} {'RMS rel':>8}"]

    def f(x, fmt):
        return "-" if x is None else format(x, fmt)

    for m in sc.modes:
        lines.append(f"  {m.mode:>4} {m.truth_hz:9.4f} {m.found:>5}/{m.windows:<5} "
                     f"{f(m.bias_hz, '+10.5f'):>10} {f(m.rms_hz, '9.5f'):>9} "
                     f"{f(m.max_abs_hz, '9.5f'):>9} {f(m.rms_rel, '8.2%'):>8}")
    if not sc.modes:
        lines.append("  (no identified mode matched a truth mode)")
    lines.append("damage onsets:")
    for o in sc.onsets:
        when = "start of record" if o.t is None else f"t = {o.t:.1f} s"
        extra = f", delay {o.delay_s:.1f} s" if o.delay_s is not None else ""
        if o.location_error_m is not None:
            extra += f", location error {o.location_error_m:.2f} m"
        lines.append(f"  {when}: {o.status}{extra}")
    if not sc.onsets:
        lines.append("  (none: the truth is intact throughout)")
    per_day = "-" if sc.false_alarms_per_day is None else f"{sc.false_alarms_per_day:.2f}"
    lines.append(f"false alarms: {sc.false_alarms} in {sc.intact_monitored_s:.1f} s of intact "
                 f"monitoring ({per_day} per day); missed detections: {sc.missed_detections}")
    for n in sc.notes:
        lines.append(f"note: {n}")
    return "\n".join(lines)
