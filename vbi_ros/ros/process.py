"""The process frame every vbi_ros node shares (ros2/examples style: the node is thin, this
is the boilerplate around it, written once)."""
from __future__ import annotations

import os
import signal
import sys
import traceback

import rclpy
from rclpy.exceptions import ParameterException

from vbi_ros import _gc, _malloc
from vbi_ros.errors import VbiError

__all__ = ["DEBUG_ENV", "report_failure", "run_node"]

#: set (to anything but "" or "0") to print the traceback of an internal failure
DEBUG_ENV = "VBI_ROS_DEBUG"


def report_failure(prog: str, exc: BaseException, node=None) -> int:
    """Report ``exc`` in one line and return the exit status, as the ``vbi-ros`` command does.

    A user's mistake (the project's :class:`~vbi_ros.errors.VbiError`, a bad ROS parameter,
    ``OSError`` on the user's files and disk) prints ``prog: error: ...`` and gives 2;
    anything else is an internal failure (a bug): ``prog: internal error: Type: message``,
    logged by the node too, exit 1; with ``VBI_ROS_DEBUG=1`` the traceback follows.
    """
    if isinstance(exc, (VbiError, ParameterException)):
        msg, status = f"{prog}: error: {exc}", 2
    elif isinstance(exc, OSError):
        where = f"{exc.filename}: " if exc.filename else ""
        msg, status = f"{prog}: error: {where}{exc.strerror or exc}", 2
    else:
        msg, status = (f"{prog}: internal error: {type(exc).__name__}: {exc} (set "
                       f"{DEBUG_ENV}=1 for the traceback)"), 1
    if node is not None:
        node.get_logger().fatal(msg)
    print(msg, file=sys.stderr)
    if status == 1 and os.environ.get(DEBUG_ENV, "") not in ("", "0"):
        traceback.print_exception(exc, file=sys.stderr)
    return status


def run_node(prog: str, argv: list[str], make_node, body) -> int:
    """Run ``body(node, stopped)`` for ``node = make_node()`` and return its exit status.

    rclpy is initialised without its own signal handlers: SIGINT/SIGTERM make ``stopped()``
    true, so the body can finish its output (flush a bag, drain publishers) and return 0.
    A bad parameter or scenario (while making the node or later) is one line
    ``prog: error: ...``, exit 2; an internal failure is one line ``prog: internal error:
    ...``, exit 1 (:func:`report_failure`); the node and rclpy are always shut down.
    """
    _malloc.tune()   # keep freed chunks' memory for the next ones (see vbi_ros/_malloc.py)
    _gc.quick_exit()   # no final collections over what lives to the end (vbi_ros/_gc.py)
    rclpy.init(args=list(argv), signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
    flag: list[int] = []
    signal.signal(signal.SIGINT, lambda *_: flag.append(1))
    signal.signal(signal.SIGTERM, lambda *_: flag.append(1))
    node = None
    try:
        with _gc.setup():   # building: no garbage to look for (vbi_ros/_gc.py)
            node = make_node()
        return int(body(node, lambda: bool(flag)) or 0)
    except Exception as exc:  # noqa: BLE001 - one line, a status that tells which kind
        return report_failure(prog, exc, node)
    finally:
        if node is not None:
            node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
