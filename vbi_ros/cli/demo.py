"""``vbi-ros demo``: the main job. Starts the recorder node and the sim node as two ROS 2
processes talking over DDS, runs the built-in default scenario (or the one given), records a
rosbag2/MCAP bag under ``bags/`` and prints what it holds (``vbi-ros bag info``)."""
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
    t0 = time.monotonic()
    rec = subprocess.Popen(rec_cmd, env=env)
    sim = None
    try:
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
    return 0
