"""Message classes by type name (``pkg/msg/Type``), as rosidl_runtime_py's get_message does."""
from __future__ import annotations

import importlib

from vbi_ros.errors import ConfigError

__all__ = ["get_message", "string_list_parameter", "as_number", "declare_number"]


def get_message(msgtype: str):
    """The Python message class of ``pkg/msg/Type`` (e.g. ``sensor_msgs/msg/Imu``)."""
    try:
        pkg, kind, name = msgtype.split("/")
        return getattr(importlib.import_module(f"{pkg}.{kind}"), name)
    except (ValueError, ImportError, AttributeError):
        raise ConfigError(f"message type {msgtype!r} is not installed (need pkg/msg/Type "
                          "from a ROS 2 Jazzy interface package)") from None


def string_list_parameter(node, name: str) -> list[str]:
    """A STRING_ARRAY parameter declared without a default: [] when unset."""
    from rclpy.exceptions import ParameterUninitializedException
    try:
        return [str(v) for v in (node.get_parameter(name).value or [])]
    except ParameterUninitializedException:
        return []


def as_number(name: str, value) -> float:
    """``value`` of parameter ``name`` as a float: an integer or a double (``-p x:=5`` gives
    an INTEGER, ``-p x:=5.0`` a DOUBLE; both mean 5), anything else is a ConfigError."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(f"parameter '{name}' must be a number (integer or double), "
                         f"got {value!r}")
    return float(value)


def declare_number(node, name: str, default: float, description: str = "") -> float:
    """Declare a float parameter that also takes integers, and return its value.

    rclpy types a parameter by its default, so ``-p real_time_factor:=5`` (an INTEGER) would
    be refused for a DOUBLE default; here it is declared with dynamic typing and checked to
    be a number (on set, check with :func:`as_number`)."""
    from rcl_interfaces.msg import ParameterDescriptor
    node.declare_parameter(name, float(default),
                           ParameterDescriptor(description=description, dynamic_typing=True))
    return as_number(name, node.get_parameter(name).value)
