"""Command lines and environments for starting vbi_ros nodes as separate processes (used by
``vbi-ros demo``, the ROS tests and the live benchmark). Imports no rclpy."""
from __future__ import annotations

import os
import sys


def node_command(node: str, *params: str) -> list[str]:
    """``python -m vbi_ros.ros.<node> [--ros-args -p NAME:=VALUE ...]`` with this interpreter;
    ``params`` are ``"name:=value"`` strings."""
    cmd = [sys.executable, "-m", f"vbi_ros.ros.{node}"]
    if params:
        cmd.append("--ros-args")
        for p in params:
            cmd += ["-p", p]
    return cmd


def node_env(domain: int | None = None) -> dict[str, str]:
    """A copy of the environment for node processes on this machine: DDS discovery kept to
    localhost unless the caller's environment says otherwise. With ``domain`` (an isolated
    run: tests, benchmarks) the ROS domain id is set and discovery forced to localhost."""
    env = dict(os.environ)
    env.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    if domain is not None:
        env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
        env["ROS_DOMAIN_ID"] = str(int(domain))
        env.pop("ROS_LOCALHOST_ONLY", None)   # deprecated in Jazzy; would conflict
    return env


__all__ = ["node_command", "node_env"]
