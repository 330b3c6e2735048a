"""The process frame every vbi_ros node shares (ros2/examples style: the node is thin, this
is the boilerplate around it, written once)."""
from __future__ import annotations

import signal
import sys

import rclpy
from rclpy.exceptions import ParameterException

from vbi_ros import _malloc
from vbi_ros.errors import VbiError


def run_node(prog: str, argv: list[str], make_node, body) -> int:
    """Run ``body(node, stopped)`` for ``node = make_node()`` and return its exit status.

    rclpy is initialised without its own signal handlers: SIGINT/SIGTERM make ``stopped()``
    true, so the body can finish its output (flush a bag, drain publishers) and return 0.
    A bad parameter or scenario while making the node is one line ``prog: error: ...``, exit
    2; a failure while running is logged as one line, exit 1; the node and rclpy are always
    shut down.
    """
    _malloc.tune()   # keep freed chunks' memory for the next ones (see vbi_ros/_malloc.py)
    rclpy.init(args=list(argv), signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
    flag: list[int] = []
    signal.signal(signal.SIGINT, lambda *_: flag.append(1))
    signal.signal(signal.SIGTERM, lambda *_: flag.append(1))
    node = None
    try:
        try:
            node = make_node()
        except (VbiError, ValueError, ParameterException) as exc:   # a bad -p NAME:=VALUE
            print(f"{prog}: error: {exc}", file=sys.stderr)
            return 2
        return int(body(node, lambda: bool(flag)) or 0)
    except Exception as exc:  # noqa: BLE001 - one line, non-zero exit
        msg = f"{prog}: failed: {type(exc).__name__}: {exc}"
        if node is not None:
            node.get_logger().fatal(msg)
        print(msg, file=sys.stderr)
        return 1
    finally:
        if node is not None:
            node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
