"""``vbi-ros monitor BAG --out DIR``: the reference SHM pipeline headless on a bag."""
from __future__ import annotations

import argparse
import dataclasses
import sys


def _option(name: str) -> str:
    return "--" + name.replace("_", "-").replace("-s", "", 1) if name in ("window_s", "step_s") \
        else "--" + name.replace("_", "-")


HELP = {
    "window_s": "window length, sim s", "step_s": "time between windows, sim s "
    "(overlap = window - step)", "decimate": "decimation factor before identification",
    "br": "SSI block rows", "ordmax": "highest SSI model order", "fmin_hz": "lowest mode kept, Hz",
    "fmax_hz": "highest mode kept, Hz (0: 0.8 x Nyquist after decimation)",
    "freq_tol": "relative frequency gate of mode tracking", "mac_min": "lowest MAC of tracking",
    "training_windows": "windows of the training period", "min_presence":
    "share of training windows a mode needs to be tracked", "false_alarm_rate":
    "false-alarm probability per window (sets the threshold)", "alarm_after":
    "consecutive exceedances that raise the alarm", "clear_after":
    "consecutive windows below that clear it",
}


def add_config_arguments(p: argparse.ArgumentParser) -> None:
    """One option per :class:`~vbi_ros.shm.config.MonitorConfig` field, its default shown."""
    from vbi_ros.shm.config import MonitorConfig
    for f in dataclasses.fields(MonitorConfig):
        kind = int if f.type == "int" else float
        p.add_argument(_option(f.name), dest=f.name, type=kind, default=f.default,
                       metavar="N" if kind is int else "X",
                       help=f"{HELP.get(f.name, f.name)} (default {f.default:g})")


def config_from(args):
    from vbi_ros.shm.config import MonitorConfig
    return MonitorConfig(**{n: getattr(args, n) for n in MonitorConfig.names()})


def add_parser(subparsers) -> argparse.ArgumentParser:
    p = subparsers.add_parser(
        "monitor", help="run the reference SHM pipeline on a bag",
        description="Run the reference monitoring pipeline (sliding windows, pyOMA2 SSI-cov, "
                    "mode tracking, temperature compensation, Hotelling T^2, alarm) on a bag's "
                    "bridge accelerometers; write DIR/monitor/ (a bag with the harness topics "
                    "/vbi/shm/modes, /vbi/shm/damage_indicator, /vbi/shm/alarm and the input's "
                    "ground truth) and DIR/monitor.csv. Needs the [shm] extra (pyOMA2). "
                    "See docs/shm.md.")
    p.add_argument("bag", metavar="BAG", help="bag directory with /vbi/bridge/accel/<id> topics")
    p.add_argument("--out", required=True, metavar="DIR", help="output directory")
    p.add_argument("--sensors", metavar="ID,ID", default="",
                   help="accelerometer ids or topics to use (default: all in the bag)")
    p.add_argument("--temperature-topic", metavar="TOPIC", default="",
                   help="a sensor_msgs/msg/Temperature topic for the temperature compensation")
    p.add_argument("--jobs", type=int, default=1, metavar="N",
                   help="identify N windows at once in worker processes (same results; "
                        "default 1)")
    add_config_arguments(p)
    p.set_defaults(func=run)
    return p


def run(args) -> int:
    from vbi_ros.shm.bagrun import monitor_bag, write_outputs
    config = config_from(args)
    if args.jobs < 1:
        from vbi_ros.errors import ConfigError
        raise ConfigError(f"--jobs {args.jobs} must be >= 1")
    sensors = [s for s in args.sensors.split(",") if s]
    run_ = monitor_bag(args.bag, config, sensors=sensors or None,
                       temperature_topic=args.temperature_topic or None, jobs=args.jobs)
    written = write_outputs(run_, args.out)
    states: dict[str, int] = {}
    for r in run_.results:
        states[r.state] = states.get(r.state, 0) + 1
    wall = sum(r.wall_s for r in run_.results)
    print(f"monitor: {len(run_.results)} windows of {config.window_s:g} s every "
          f"{config.step_s:g} s on {', '.join(run_.sensors)} "
          f"({', '.join(f'{v} {k}' for k, v in states.items())}); "
          f"{len(run_.tracks)} tracked modes: "
          f"{', '.join(f'{t.f_ref:.3f}' for t in run_.tracks)} Hz; "
          f"identification {wall:.1f} s")
    if run_.skipped:
        print(f"monitor: skipped {len(run_.skipped)} incomplete windows "
              f"(first: {run_.skipped[0][1]})", file=sys.stderr)
    print(f"wrote {written['bag']} and {written['csv']}")
    return 0
