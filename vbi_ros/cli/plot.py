"""``vbi-ros plot BAG_OR_RUN [--out DIR] [--compare OTHER]``: figures of a run.

BAG_OR_RUN is a bag directory (``vbi-ros simulate --bag``, a recording) or a ``.npz`` from
``vbi-ros simulate --out``. Writes PNGs to DIR (default ``<BAG_OR_RUN>_plots``):
``time_histories.png`` (bridge sensors), ``spectra.png`` (Welch PSD with the intact and
damaged natural frequencies of the ground truth marked), ``vehicle.png`` (body and axle
accelerations, bounce, pitch), ``contact.png`` (tyre contact forces) and, with ``--compare``,
``compare.png`` (intact vs damaged spectra and frequency changes). ``--monitoring`` (a bag of
a monitoring run: docs/monitoring.md) writes ``monitoring.png`` alone: structure temperature,
f1 from the ground truth, traffic count per hour and an accelerometer's RMS per 10 min against
clock time, damage onset marked.
"""
from __future__ import annotations

import sys
from pathlib import Path

from vbi_ros.errors import ConfigError


def add_parser(sub) -> None:
    p = sub.add_parser("plot", help="figures of a bag or .npz run (PNG)", description=__doc__)
    p.add_argument("run", type=Path, metavar="BAG_OR_RUN",
                   help="bag directory or .npz from `vbi-ros simulate --out`")
    p.add_argument("--out", type=Path, metavar="DIR",
                   help="directory for the PNGs (default: BAG_OR_RUN + '_plots')")
    p.add_argument("--compare", type=Path, metavar="OTHER",
                   help="a second bag or .npz (e.g. the intact bridge) to compare with")
    p.add_argument("--monitoring", action="store_true",
                   help="the long-term monitoring figure of a bag (monitoring.png) instead")
    p.add_argument("--accel", metavar="ID", default=None,
                   help="with --monitoring: the accelerometer of the RMS panel (default: "
                   "the middle one by id)")
    p.set_defaults(func=run)


def default_out(path: Path) -> Path:
    """``runs/x`` -> ``runs/x_plots``; ``runs/x.npz`` -> ``runs/x_plots``."""
    path = Path(path)
    stem = path.name[:-4] if path.suffix == ".npz" else path.name.rstrip("/")
    return path.with_name(stem + "_plots")


def make_plots(run_path, out_dir, compare=None) -> list[Path]:
    """Write every figure of the run at ``run_path`` to ``out_dir`` (created); returns the
    PNG paths in writing order."""
    from vbi_ros.plots import runs as figs
    from vbi_ros.plots.data import load_run

    run = load_run(run_path)
    other = load_run(compare) if compare is not None else None
    out_dir = Path(out_dir)
    if out_dir.exists() and not out_dir.is_dir():
        raise ConfigError(f"--out {out_dir}: exists and is not a directory")
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for name, fn in (("time_histories", figs.plot_time_histories),
                     ("spectra", figs.plot_spectra),
                     ("vehicle", figs.plot_vehicle),
                     ("contact", figs.plot_contact)):
        path = out_dir / f"{name}.png"
        fn(run, path)
        written.append(path)
    if other is not None:
        if not figs.common_bridge_ids(run, other):
            print(f"vbi-ros: warning: {run_path} and {compare} have no bridge sensor id in "
                  "common: compare.png shows only the frequency changes (spectra skipped)",
                  file=sys.stderr)
        path = out_dir / "compare.png"
        figs.plot_compare(run, other, path)
        written.append(path)
    return written


def make_monitoring_plot(bag_path, out_dir, accel_id=None) -> Path:
    """``monitoring.png`` of the monitoring bag at ``bag_path`` in ``out_dir`` (created)."""
    from vbi_ros.plots.monitoring import plot_monitoring, stream_monitoring_bag

    if not Path(bag_path).is_dir():
        raise ConfigError(f"{bag_path}: --monitoring needs a bag directory")
    bag = stream_monitoring_bag(bag_path, accel_id)   # a whole day's bag does not fit memory
    out_dir = Path(out_dir)
    if out_dir.exists() and not out_dir.is_dir():
        raise ConfigError(f"--out {out_dir}: exists and is not a directory")
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / "monitoring.png"
    plot_monitoring(bag, path, accel_id)
    return path


def run(args) -> int:
    out = args.out if args.out is not None else default_out(args.run)
    if args.monitoring:
        print(make_monitoring_plot(args.run, out, args.accel))
        return 0
    for p in make_plots(args.run, out, args.compare):
        print(p)
    return 0
