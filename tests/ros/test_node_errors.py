"""The nodes tell a user's mistake from a bug, as ``vbi-ros`` does: a bad parameter is one
line ``sim_node: error: ...``, exit 2 (tests/ros/test_sim_node.py), or a refused parameter
set, the node running on; an internal failure (here a ValueError injected into a lower layer
of a real sim_node process) is one line ``sim_node: internal error: ...``, exit 1, with the
traceback when ``VBI_ROS_DEBUG=1``."""
from __future__ import annotations

import subprocess
import sys

import pytest
from ros_helpers import SMALL, ros_env, spin_until

rclpy = pytest.importorskip("rclpy")
from rclpy.executors import SingleThreadedExecutor  # noqa: E402

pytestmark = pytest.mark.ros

NUMPY_MESSAGE = "operands could not be broadcast together with shapes (3,) (4,)"
#: the sim node with a solver whose numpy fails (as a bug would) at start-up
START_FAILS = f"""
import sys, numpy as _np
class FailingNumpy:
    def __getattr__(self, name):
        real = getattr(_np, name)
        if callable(real) and not isinstance(real, type):
            def fail(*a, **k):
                raise ValueError({NUMPY_MESSAGE!r})
            return fail
        return real
import vbi_ros.physics.solver as solver
solver.np = FailingNumpy()
from vbi_ros.ros.sim_node import main
sys.exit(main(sys.argv[1:]))
"""
#: the sim node whose pacer fails (as a bug would) when the factor is set to 3
SET_FAILS = """
import sys
from vbi_ros.sim.pacing import Pacer
real = Pacer.set_factor
def set_factor(self, factor):
    if factor == 3.0:
        raise ValueError("injected: the pacer broke")
    real(self, factor)
Pacer.set_factor = set_factor
from vbi_ros.ros.sim_node import main
sys.exit(main(sys.argv[1:]))
"""


def _node(code: str, *params: str) -> list[str]:
    args = [a for p in params for a in ("-p", p)]
    return [sys.executable, "-c", code, "--ros-args", *args]


@pytest.mark.parametrize("debug", [False, True])
def test_an_internal_failure_at_start_up_is_reported_as_one(domain, debug):
    env = ros_env(domain)
    if debug:
        env["VBI_ROS_DEBUG"] = "1"
    run = subprocess.run(_node(START_FAILS, f"scenario:={SMALL}"), env=env,
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 1, run.stderr
    lines = [ln for ln in run.stderr.splitlines() if ln.strip()]
    want = (f"sim_node: internal error: ValueError: {NUMPY_MESSAGE} (set VBI_ROS_DEBUG=1 "
            "for the traceback)")
    assert want in lines, run.stderr
    assert ("Traceback (most recent call last)" in run.stderr) == debug, run.stderr
    if not debug:
        # the node's fatal log line and the one line on stderr: nothing else
        assert all("internal error" in ln for ln in lines), run.stderr


def _set_factor(node, ex, value: float):
    from rcl_interfaces.msg import Parameter as ParamMsg
    from rcl_interfaces.msg import ParameterType, ParameterValue
    from rcl_interfaces.srv import SetParameters
    cli = node.create_client(SetParameters, "/vbi_sim/set_parameters")
    assert cli.wait_for_service(timeout_sec=30)
    fut = cli.call_async(SetParameters.Request(parameters=[ParamMsg(
        name="real_time_factor",
        value=ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=value))]))
    spin_until(ex, fut.done, timeout=10)
    return fut


def test_a_bad_parameter_set_is_refused_and_a_failing_one_is_an_internal_error(
        ros_context, domain, tmp_path):
    log = tmp_path / "sim.log"
    with open(log, "w") as fh:
        proc = subprocess.Popen(_node(SET_FAILS, f"scenario:={SMALL}", "loop:=true"),
                                env=ros_env(domain), stdout=fh, stderr=subprocess.STDOUT)
    try:
        node = rclpy.create_node("setter", context=ros_context)
        ex = SingleThreadedExecutor(context=ros_context)
        ex.add_node(node)
        # the user's mistake: refused with the reason, the node runs on
        fut = _set_factor(node, ex, -2.0)
        assert fut.done(), log.read_text()
        res = fut.result().results[0]
        assert not res.successful and "real_time_factor" in res.reason, res.reason
        assert proc.poll() is None, log.read_text()
        # a bug behind a good value: the node stops, saying so
        _set_factor(node, ex, 3.0)
        rc = proc.wait(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    out = log.read_text()
    assert rc == 1, out
    assert "sim_node: internal error: ValueError: injected: the pacer broke" in out, out
    assert "Traceback" not in out, out


@pytest.mark.parametrize("exc,status,line", [
    (__import__("vbi_ros.errors", fromlist=["x"]).ConfigError("parameter 'x' must be > 0"), 2,
     "prog: error: parameter 'x' must be > 0"),
    (OSError(28, "No space left on device", "/bags/run"), 2,
     "prog: error: /bags/run: No space left on device"),
    (ValueError("need at least one array to concatenate"), 1,
     "prog: internal error: ValueError: need at least one array to concatenate (set "
     "VBI_ROS_DEBUG=1 for the traceback)"),
], ids=["user", "disk", "bug"])
def test_report_failure_tells_the_kinds_apart(capsys, monkeypatch, exc, status, line):
    from vbi_ros.ros.process import report_failure
    monkeypatch.delenv("VBI_ROS_DEBUG", raising=False)
    assert report_failure("prog", exc) == status
    assert capsys.readouterr().err == line + "\n"
