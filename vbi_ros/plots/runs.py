"""Figures of a run (bag or .npz): bridge time histories, spectra with the intact and damaged
modal frequencies marked, vehicle response, contact forces, and an intact-vs-damaged
comparison. Every function takes a :class:`~vbi_ros.plots.data.Run`, writes ``path`` when
given and returns the figure (one subplot row per panel, ``style.ROW_HEIGHT`` inches each, so
a PNG is ``round(WIDTH*DPI)`` x ``round(rows*ROW_HEIGHT*DPI)`` pixels).
"""
from __future__ import annotations

import numpy as np
from scipy import signal

from vbi_ros.errors import ConfigError
from vbi_ros.plots.data import BRIDGE_TYPES, UNITS, Run
from vbi_ros.plots.style import COLORS, CYCLE, new_figure, save, style
from vbi_ros.sim import kinds

#: most subplot rows of one figure (the first sensors are shown)
MAX_ROWS = 6
#: unit scaling for display: a kind's unit -> (factor, unit label)
UNIT_DISPLAY = {"m/s^2": (1.0, "m/s²"), "m/m": (1e6, "µε"), "m": (1e3, "mm"),
                "N": (1e-3, "kN"), "degC": (1.0, "°C")}
#: unit scaling for display: sensor type -> (factor, unit label)
DISPLAY = {t: UNIT_DISPLAY[u] for t, (u, _) in UNITS.items() if u in UNIT_DISPLAY}


def psd(t, x, nperseg: int | None = None):
    """One-sided Welch power spectral density of samples ``x`` (unit) taken at times ``t``
    (s, uniform): ``(f (Hz), P (unit^2/Hz))``. Hann window, mean removed, 50 % overlap;
    ``nperseg`` defaults to the largest power of two <= half the record (>= 8 samples), so
    at least three segments are averaged. ``sum(P) * df`` is the mean square of ``x - mean``
    (Parseval, for the windowed segments)."""
    t = np.asarray(t, float)
    x = np.asarray(x, float)
    if t.ndim != 1 or x.shape != t.shape:
        raise ConfigError(f"psd needs t and x of the same 1-D shape, got {t.shape} and {x.shape}")
    if len(t) < 8:
        raise ConfigError(f"psd needs at least 8 samples, got {len(t)}")
    dt = np.diff(t)
    fs = 1.0 / float(np.median(dt))
    if np.max(np.abs(dt * fs - 1.0)) > 1e-6:
        raise ConfigError("psd needs uniformly spaced samples")
    if nperseg is None:
        nperseg = max(8, 2 ** int(np.floor(np.log2(len(t) / 2))))
    return signal.welch(x, fs=fs, window="hann", nperseg=min(int(nperseg), len(t)),
                        detrend="constant", scaling="density")


def _frequencies(run: Run) -> tuple[np.ndarray, np.ndarray]:
    gt = run.ground_truth
    return (np.asarray(gt.get("frequencies_intact_hz") or [], float),
            np.asarray(gt.get("frequencies_damaged_hz") or [], float))


def _mark_frequencies(ax, run: Run, fmax: float, label: bool = True, color_d=None, ls_d="-"):
    """Vertical lines at the intact (dashed) and damaged (solid) modal frequencies < fmax."""
    fi, fd = _frequencies(run)
    damaged = run.damaged
    for k, f in enumerate(fi[fi < fmax]):
        ax.axvline(f, color=COLORS["intact"], ls="--", lw=0.9, gid="f_intact",
                   label="intact modes" if (label and k == 0) else None)
    if damaged:
        for k, f in enumerate(fd[fd < fmax]):
            ax.axvline(f, color=color_d or COLORS["cracked"], ls=ls_d, lw=0.9, gid="f_damaged",
                       label="damaged modes" if (label and k == 0) else None)


def _on_bridge_spans(run: Run) -> list[tuple[float, float]]:
    """(t0, t1) intervals in which each vehicle's leading wheel is on the deck, from the
    ground truth: it is ``approach_length`` m before the deck at ``entry_time`` and moves at
    ``speed`` (a scenario vehicle's definition)."""
    L = run.ground_truth.get("bridge_length")
    spans: list[tuple[float, float]] = []
    if L is None:
        return spans
    for v in run.ground_truth.get("vehicles") or []:
        try:
            speed = float(v["speed"])
            t0 = float(v.get("entry_time", 0.0)) + float(v.get("approach_length", 0.0)) / speed
        except (KeyError, TypeError, ValueError, ZeroDivisionError):
            continue
        spans.append((t0, t0 + float(L) / speed))
    return spans


def _axle_label(run: Run, tr) -> str:
    """An axle accelerometer as its topic numbers it (``axle1`` front, ``axle2`` rear:
    /vbi/vehicle/<vid>/axle<k>/imu), whatever the sensor's id says."""
    scn = run.ground_truth.get("scenario") if isinstance(run.ground_truth, dict) else None
    for s in (scn or {}).get("sensors") or [] if isinstance(scn, dict) else []:
        if isinstance(s, dict) and s.get("id") == tr.id and isinstance(s.get("axle"), int):
            return f"{tr.vehicle or tr.id} axle{s['axle'] + 1}"
    return tr.id


def _shown(run: Run, traces) -> str:
    """'' or '; 6 of 12 bridge sensors shown' when the figure leaves some out."""
    total = len(run.of_type(*BRIDGE_TYPES))
    return f"; {len(traces)} of {total} bridge sensors shown" if total > len(traces) else ""


def common_bridge_ids(a: Run, b: Run) -> list[str]:
    """Ids of the bridge response sensors both runs have (what :func:`plot_compare` can
    compare)."""
    return [tr.id for tr in _bridge_traces(a, response=True) if tr.id in b.traces]


def _bridge_traces(run: Run, response: bool = False) -> list:
    """The first :data:`MAX_ROWS` bridge sensors by kind (registry order), x and id; with
    ``response`` only the structural response kinds (no spectrum of a temperature)."""
    types = [t for t in BRIDGE_TYPES if not response or kinds.kind(t).response]
    order = {k: i for i, k in enumerate(types)}
    return sorted(run.of_type(*types), key=lambda tr: (order[tr.type], tr.x or 0.0,
                                                       tr.id))[:MAX_ROWS]


def _empty(ax, text: str) -> None:
    ax.text(0.5, 0.5, text, ha="center", va="center", transform=ax.transAxes)
    ax.set_axis_off()


def plot_time_histories(run: Run, path=None):
    """Bridge sensors over time (one row each; measured, and clean when the run has it),
    with the intervals a vehicle is on the deck shaded."""
    traces = _bridge_traces(run)
    with style():
        fig, axes = new_figure(max(1, len(traces)), 1, sharex=True)
        axes = axes[:, 0]
        if not traces:
            _empty(axes[0], "no bridge sensors in this run")
        spans = _on_bridge_spans(run)
        for ax, tr in zip(axes, traces):
            k, unit = DISPLAY[tr.type]
            ax.plot(tr.t, k * tr.values[:, 0], lw=0.8 if tr.clean is not None else 1.0,
                    color="#999999" if tr.clean is not None else
                    COLORS["cracked" if run.damaged else "intact"], label="measured")
            if tr.clean is not None:
                ax.plot(tr.t, k * tr.clean[:, 0], color=COLORS["cracked" if run.damaged
                                                               else "intact"],
                        lw=1.0, label="clean")
            for t0, t1 in spans:
                ax.axvspan(t0, t1, color=COLORS["vehicle"], alpha=0.12, lw=0)
            ax.set_ylabel(f"{tr.id}\n({unit})")
            where = f" at x = {tr.x:g} m" if tr.x is not None else ""
            ax.set_title(f"{UNITS[tr.type][1]}{where}", loc="left")
        axes[0].legend(loc="upper right", frameon=False)
        axes[-1].set_xlabel("t (s)")
        fig.suptitle(f"{run.label}: bridge response (shaded: leading wheel on the deck)"
                     f"{_shown(run, traces)}")
    if path is not None:
        save(fig, path)
    return fig


def plot_spectra(run: Run, path=None):
    """Welch PSD of every bridge sensor (log scale) with the ground truth's intact (dashed)
    and damaged (solid) natural frequencies marked up to the Nyquist frequency."""
    traces = _bridge_traces(run, response=True)
    with style():
        fig, axes = new_figure(max(1, len(traces)), 1)
        axes = axes[:, 0]
        if not traces:
            _empty(axes[0], "no bridge sensors in this run")
        for ax, tr in zip(axes, traces):
            k, unit = DISPLAY[tr.type]
            f, p = psd(tr.t, k * tr.values[:, 0])
            ax.semilogy(f[1:], p[1:], color=COLORS["cracked" if run.damaged else "intact"],
                        lw=1.0, label=tr.id)
            fmax = f[-1]
            _mark_frequencies(ax, run, fmax, color_d=COLORS["crack"])
            ax.set_xlim(0, fmax)
            ax.set_ylabel(f"PSD\n({unit})²/Hz")
            ax.set_title(f"{tr.id}: {UNITS[tr.type][1]}", loc="left")
            ax.legend(loc="upper right", frameon=False)
        axes[-1].set_xlabel("f (Hz)")
        fig.suptitle(f"{run.label}: spectra (Welch){_shown(run, traces)}")
    if path is not None:
        save(fig, path)
    return fig


def plot_vehicle(run: Run, path=None):
    """Vehicle response: body acceleration, axle accelerations, body bounce and pitch
    (odometry), one row each (rows without data are left out)."""
    rows = []
    body = run.of_type("body_accelerometer")
    axle = run.of_type("axle_accelerometer")
    odom = run.of_type("odometry")
    if body:
        rows.append(("body acceleration (m/s²)", [(f"{tr.id}", tr.t, tr.channel("a_z"))
                                                  for tr in body]))
    if axle:
        rows.append(("axle acceleration (m/s²)", [(_axle_label(run, tr), tr.t, tr.values[:, 0])
                                                  for tr in axle]))
    if odom:
        rows.append(("body bounce (mm)", [(tr.id, tr.t, 1e3 * tr.channel("z")) for tr in odom]))
        rows.append(("body pitch (mrad)", [(tr.id, tr.t, 1e3 * tr.channel("pitch"))
                                           for tr in odom]))
    with style():
        fig, axes = new_figure(max(1, len(rows)), 1, sharex=True)
        axes = axes[:, 0]
        if not rows:
            _empty(axes[0], "no vehicle sensors in this run")
        spans = _on_bridge_spans(run)
        for ax, (ylabel, series) in zip(axes, rows):
            for i, (label, t, y) in enumerate(series):
                ax.plot(t, y, color=CYCLE[i % len(CYCLE)], lw=1.0, label=label)
            for t0, t1 in spans:
                ax.axvspan(t0, t1, color=COLORS["vehicle"], alpha=0.12, lw=0)
            ax.set_ylabel(ylabel)
            ax.legend(loc="upper right", frameon=False)
        axes[-1].set_xlabel("t (s)")
        fig.suptitle(f"{run.label}: vehicle response (shaded: leading wheel on the deck)")
    if path is not None:
        save(fig, path)
    return fig


def plot_contact(run: Run, path=None):
    """Tyre contact forces (kN, compression +) of every wheel, one row per vehicle; the zero
    line marks lift-off."""
    traces = run.of_type("contact_force")[:MAX_ROWS]
    with style():
        fig, axes = new_figure(max(1, len(traces)), 1, sharex=True)
        axes = axes[:, 0]
        if not traces:
            _empty(axes[0], "no contact-force sensors in this run")
        spans = _on_bridge_spans(run)
        for ax, tr in zip(axes, traces):
            for j, name in enumerate(tr.channels):
                ax.plot(tr.t, 1e-3 * tr.values[:, j], color=CYCLE[j % len(CYCLE)], lw=1.0,
                        label=name)
            ax.axhline(0.0, color=COLORS["reference"], lw=0.6)
            for t0, t1 in spans:
                ax.axvspan(t0, t1, color=COLORS["vehicle"], alpha=0.12, lw=0)
            ax.set_ylabel(f"{tr.vehicle or tr.id}\nforce (kN)")
            ax.legend(loc="upper right", frameon=False, ncol=2)
        axes[-1].set_xlabel("t (s)")
        fig.suptitle(f"{run.label}: tyre contact forces (< 0: lift-off)")
    if path is not None:
        save(fig, path)
    return fig


def plot_compare(a: Run, b: Run, path=None, n_sensors: int = 3):
    """Intact vs damaged: PSDs of up to ``n_sensors`` bridge sensors both runs have (same
    id), each run's modal frequencies marked, and a last row with the ground-truth frequency
    change of every mode, ``100 (f_b / f_a - 1)`` % (b = the damaged run when one is)."""
    if b.damaged and not a.damaged:
        pass
    elif a.damaged and not b.damaged:
        a, b = b, a
    common = [tr for tr in _bridge_traces(a, response=True) if tr.id in b.traces][:n_sensors]
    n = len(common) + 1 if common else 2
    with style():
        fig, axes = new_figure(n, 1)
        axes = axes[:, 0]
        if not common:
            ids_a = ", ".join(tr.id for tr in _bridge_traces(a, response=True)) or "none"
            ids_b = ", ".join(tr.id for tr in _bridge_traces(b, response=True)) or "none"
            _empty(axes[0], f"spectra skipped: no bridge sensor id in common\n"
                            f"{a.label}: {ids_a}\n{b.label}: {ids_b}")
        for ax, tra in zip(axes, common):
            trb = b.traces[tra.id]
            k, unit = DISPLAY[tra.type]
            fa, pa = psd(tra.t, k * tra.values[:, 0])
            fb, pb = psd(trb.t, k * trb.values[:, 0])
            ax.semilogy(fa[1:], pa[1:], color=COLORS["intact"], lw=1.0, label=a.label)
            ax.semilogy(fb[1:], pb[1:], color=COLORS["cracked"], lw=1.0, label=b.label)
            fmax = min(fa[-1], fb[-1])
            for f in _frequencies(a)[1 if a.damaged else 0]:
                if f < fmax:
                    ax.axvline(f, color=COLORS["intact"], ls="--", lw=0.9, gid="f_a")
            for f in _frequencies(b)[1 if b.damaged else 0]:
                if f < fmax:
                    ax.axvline(f, color=COLORS["cracked"], ls="-", lw=0.9, gid="f_b")
            ax.set_xlim(0, fmax)
            ax.set_ylabel(f"PSD\n({unit})²/Hz")
            ax.set_title(f"{tra.id}: {UNITS[tra.type][1]}", loc="left")
            ax.legend(loc="upper right", frameon=False)
        if common:
            axes[len(common) - 1].set_xlabel("f (Hz)")
        ax = axes[-1]
        fa = _frequencies(a)[1 if a.damaged else 0]
        fb = _frequencies(b)[1 if b.damaged else 0]
        m = min(len(fa), len(fb))
        if m:
            change = 100.0 * (fb[:m] / fa[:m] - 1.0)
            ax.bar(np.arange(1, m + 1), change, color=COLORS["cracked"], gid="shift")
            ax.axhline(0.0, color=COLORS["reference"], lw=0.6)
            ax.set_xticks(np.arange(1, m + 1))
            ax.set_xlabel("mode")
            ax.set_ylabel("frequency\nchange (%)")
            ax.set_title(f"natural frequencies of {b.name} vs {a.name} (ground truth)",
                         loc="left")
        else:
            _empty(ax, "no modal frequencies in the ground truth")
        fig.suptitle(f"{a.label} vs {b.label}")
    if path is not None:
        save(fig, path)
    return fig


__all__ = ["psd", "common_bridge_ids", "plot_time_histories", "plot_spectra", "plot_vehicle", "plot_contact",
           "plot_compare", "MAX_ROWS"]
