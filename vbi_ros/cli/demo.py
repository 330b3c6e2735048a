"""``vbi-ros demo``: the main job. Starts the recorder node and the sim node as two ROS 2
processes talking over DDS, runs the built-in default scenario (or the one given), records a
rosbag2/MCAP bag under ``bags/`` and prints what it holds (``vbi-ros bag info``). With
``--monitor`` it also starts the reference SHM monitor node (windows and training suited to
the scenario, :mod:`vbi_ros.shm.presets`; the scenario's temperature sensor), records its
harness topics in the same bag and prints the score (``vbi-ros score``) at the end; needs
the ``[shm]`` extra."""
from __future__ import annotations

import signal
import subprocess
import time
from datetime import datetime, timezone
from pathlib import Path

from vbi_ros.errors import VbiError
from vbi_ros.ros.spawn import node_command, node_env


def add_parser(sub) -> None:
    p = sub.add_parser("demo", help="run sim node + recorder on a scenario; record and summarise a bag",
                       description=__doc__)
    p.add_argument("scenario", nargs="?", default="default",
                   help="preset name or scenario YAML (default: the built-in scenario)")
    p.add_argument("--out", type=Path, default=None,
                   help="bag directory to create (default: bags/demo-<UTC time>)")
    p.add_argument("--rate", type=float, default=2.0,
                   help="real-time factor of the sim node (default 2; 0 = as fast as possible)")
    p.add_argument("--set", action="append", default=[], metavar="PATH=VALUE",
                   help="scenario override, repeatable")
    p.add_argument("--timeout", type=float, default=600.0, help="give up after this many s")
    p.add_argument("--monitor", action="store_true",
                   help="also run the reference SHM monitor node; print the score at the end "
                        "(needs the [shm] extra)")
    p.add_argument("--monitor-set", action="append", default=[], metavar="NAME=VALUE",
                   help="monitor pipeline parameter (window_s, step_s, training_windows, ...), "
                        "repeatable; with --monitor")
    p.set_defaults(func=run)


def run(args) -> int:
    try:
        import rclpy  # noqa: F401
    except ImportError as exc:
        raise VbiError("the demo needs rclpy (ROS 2 Jazzy): pip install '.[ros]' or source "
                       "/opt/ros/jazzy/setup.bash") from exc
    from vbi_ros.bags.info import format_info
    from vbi_ros.sim.scenario import load_scenario

    scenario = load_scenario(args.scenario, overrides=args.set)  # fail early, one line
    if args.monitor_set and not args.monitor:
        raise VbiError("--monitor-set needs --monitor")
    mon_cmd = None
    if args.monitor:
        setup = monitor_plan(scenario, args.scenario, args.monitor_set)
        mon_cmd = monitor_command(setup)
    out = args.out or Path("bags") / f"demo-{datetime.now(timezone.utc):%Y%m%d-%H%M%S}"
    if out.exists():
        raise VbiError(f"{out}: already exists; choose another --out")
    out.parent.mkdir(parents=True, exist_ok=True)
    env = node_env()

    ros_set = "[" + ",".join(repr(s) for s in args.set) + "]" if args.set else None
    rec_cmd = node_command("recorder_node", f"output:={out}", "use_sim_time:=true")
    sim_cmd = node_command("sim_node", f"scenario:={args.scenario}",
                           f"real_time_factor:={args.rate}", "wait_for_subscribers:=1",
                           *([f"set:={ros_set}"] if ros_set else []))
    print(f"recording scenario '{scenario.name}' to {out} (real-time factor {args.rate:g})",
          flush=True)
    if mon_cmd is not None:
        c = setup.config
        print(f"monitor ({setup.source}): {c.window_s:g} s windows every {c.step_s:g} s, "
              f"training until {setup.training_end_s:g} s"
              + (f", damage onset at {setup.onset_s:g} s" if setup.onset_s is not None else "")
              + (f", temperature {setup.temperature_topic}" if setup.temperature_topic else ""),
              flush=True)
    t0 = time.monotonic()
    rec = subprocess.Popen(rec_cmd, env=env)
    sim = mon = None
    try:
        if mon_cmd is not None:
            mon = subprocess.Popen(mon_cmd, env=env)
        sim = subprocess.Popen(sim_cmd, env=env)
        try:
            sim_rc = sim.wait(timeout=args.timeout)
        except subprocess.TimeoutExpired:
            raise VbiError(f"the sim node did not finish within {args.timeout:g} s") from None
        if sim_rc != 0:
            raise VbiError(f"the sim node exited with status {sim_rc}")
    finally:
        if sim is not None and sim.poll() is None:
            sim.send_signal(signal.SIGINT)
            sim.wait(timeout=10)
        mon_rc = _stop_monitor(mon, args.timeout) if mon is not None else 0
        rec.send_signal(signal.SIGINT)
        try:
            rec_rc = rec.wait(timeout=60)
        except subprocess.TimeoutExpired:
            rec.kill()
            rec_rc = -9
    if rec_rc != 0:
        raise VbiError(f"the recorder exited with status {rec_rc}; the bag in {out} may be "
                       f"incomplete (try `vbi-ros bag recover {out}`)")
    print(f"done in {time.monotonic() - t0:.1f} s wall time\n", flush=True)
    print(format_info(out))
    if mon is not None:
        if mon_rc != 0:
            raise VbiError(f"the monitor node exited with status {mon_rc}; the bag in {out} "
                           "holds what it published")
        print(f"\nscore (vbi-ros score {out}):")
        print(score_table(out))
    return 0


def monitor_plan(scenario, name: str, overrides):
    """The monitor's setup for the demo, with the [shm] extra checked first (one line)."""
    from vbi_ros.shm.identify import require_pyoma2
    from vbi_ros.shm.presets import monitor_setup

    require_pyoma2()
    return monitor_setup(scenario, name, overrides)


def monitor_command(setup) -> list[str]:
    """The monitor node's command line for ``setup`` (:class:`MonitorSetup`)."""
    params = [f"{k}:={v!r}" for k, v in setup.config.as_dict().items()]
    params.append("sensors:=[" + ",".join(repr(s) for s in setup.sensors) + "]")
    if setup.temperature_topic:
        params.append(f"temperature_topic:={setup.temperature_topic}")
    return node_command("monitor_node", *params, "use_sim_time:=true")


def _stop_monitor(mon, timeout: float) -> int:
    """Let the monitor take the last samples (a tick), then stop it: it finishes the windows
    it was given and publishes them before exiting."""
    if mon.poll() is None:
        time.sleep(2.0)
        mon.send_signal(signal.SIGINT)
    try:
        return mon.wait(timeout=timeout)
    except subprocess.TimeoutExpired:
        mon.kill()
        return -9


def score_table(bag_dir) -> str:
    """``vbi-ros score``'s table of a recorded bag (outputs and truth in one bag)."""
    from vbi_ros.bags import load
    from vbi_ros.shm.messages import read_outputs
    from vbi_ros.shm.score import score, table
    from vbi_ros.shm.truth import TruthTimeline

    bag = load(bag_dir)
    return table(score(read_outputs(bag), TruthTimeline.from_bag(bag)))
