"""Crossing kinematics of a vehicle at constant speed: where its reference point is and when
it starts, leaves the deck and stops. Their one home: :class:`vbi_ros.physics.solver.VehicleRun`
and the scenario (durations, ground truth) both ask these.

Times in s, positions in m along the deck (x = 0 at its left end). ``entry_time`` is when the
front-most wheel reaches the entry end (x = 0 for ``direction`` +1, x = ``length`` for -1);
``lead`` and ``trail`` (m) are the largest and smallest wheel offsets ahead of the reference
point (``wheel_dx.max()``, ``wheel_dx.min()``). Light: numpy only (no solver, no numba).
"""
from __future__ import annotations

import numpy as np

__all__ = ["x_ref", "start_time", "exit_time"]


def x_ref(t, length: float, speed: float, entry_time: float, direction: int, lead: float):
    """Reference-point position (m) at time(s) ``t`` (s) on a deck of ``length`` m."""
    x_entry = 0.0 if direction == 1 else float(length)
    return x_entry + direction * (speed * (np.asarray(t, float) - entry_time) - lead)


def start_time(entry_time: float, approach: float, speed: float) -> float:
    """Time (s) the vehicle starts, ``approach`` m (front wheel) before the deck."""
    return entry_time - approach / speed


def exit_time(entry_time: float, length: float, speed: float, lead: float, trail: float):
    """Time (s) the rear-most wheel leaves the deck."""
    return entry_time + (length + lead - trail) / speed
