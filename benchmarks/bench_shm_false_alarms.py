"""False alarms of the reference pipeline's control chart + alarm on intact data, by
Monte Carlo under the chart's own model (the settings of a preset, Gaussian residuals).

Run: ``.venv/bin/python benchmarks/bench_shm_false_alarms.py [monitoring-hour|monitoring-day]
[--runs N] [--alpha A ...]``. Each run: white cells of one step, windows = scaled sums of
``window/step`` cells (so correlated exactly as overlapping windows are, R(d) = 1 - d/w),
p = 6 variables; the first ``training_windows`` train the chart (mean, covariance, the
Phase II limit of :func:`vbi_ros.shm.indicator.phase2_limits`), the rest up to the preset's
duration are monitored through :class:`vbi_ros.shm.alarm.AlarmState`. Prints per alpha the
limit, the exceedance rate per monitored window (must be ~alpha) and the alarms per run
(what a user sees as false alarms). Used to choose the presets' ``false_alarm_rate``
(docs/shm.md).
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from vbi_ros.shm.alarm import AlarmState
from vbi_ros.shm.config import MonitorConfig
from vbi_ros.shm.indicator import phase2_limits
from vbi_ros.shm.presets import PRESETS

DURATION = {"monitoring-hour": 3600.0, "monitoring-day": 86400.0}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("preset", nargs="?", default="monitoring-hour", choices=sorted(DURATION))
    ap.add_argument("--runs", type=int, default=200)
    ap.add_argument("--alpha", type=float, nargs="+", default=[1e-2, 1e-3, 1e-4])
    ap.add_argument("--p", type=int, default=6, help="variables (tracked modes)")
    args = ap.parse_args(argv)
    c = MonitorConfig(**{k: v for k, v in PRESETS[args.preset].items()
                         if k != "false_alarm_rate"})
    m = int(round(c.window_s / c.step_s))
    n_all = int((DURATION[args.preset] - c.window_s) // c.step_s) + 1
    ntr, nmon, p = c.training_windows, n_all - c.training_windows, args.p
    times = c.window_s + c.step_s * np.arange(ntr)
    print(f"{args.preset}: {c.window_s:g} s windows every {c.step_s:g} s, {ntr} training, "
          f"{nmon} monitored windows per run, p = {p}, alarm after {c.alarm_after}, "
          f"{args.runs} runs")
    rng = np.random.default_rng(5)
    for alpha in args.alpha:
        t0 = time.perf_counter()
        lim = phase2_limits(times, c.window_s, p, alpha)[p - 1]
        t_lim = time.perf_counter() - t0
        alarms = exceed = 0
        for _ in range(args.runs):
            e = rng.standard_normal((n_all + m - 1, p))
            cs = np.vstack([np.zeros((1, p)), np.cumsum(e, axis=0)])
            x = (cs[m:] - cs[:-m]) / np.sqrt(m)
            tr, mo = x[:ntr], x[ntr:]
            d = mo - tr.mean(axis=0)
            t2 = np.einsum("ij,ij->i", d, np.linalg.solve(np.cov(tr, rowvar=False), d.T).T)
            state, prev = AlarmState(c.alarm_after, c.clear_after), "normal"
            for k, v in enumerate(t2):
                now = state.update(bool(v > lim), float(k))
                alarms += now == "alarm" and prev != "alarm"
                prev = now
            exceed += int(np.sum(t2 > lim))
        print(f"  alpha {alpha:g}: limit {lim:.1f} (computed in {t_lim:.1f} s), exceedance "
              f"rate {exceed / args.runs / nmon:.2e} per window, false alarms "
              f"{alarms / args.runs:.3f} per run")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
