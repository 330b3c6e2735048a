"""Real-time pacing: how many solver steps are due, given wall time and a real-time factor.

Plain logic, no ROS: the sim node asks a :class:`Pacer` each tick how far to advance.
"""
from __future__ import annotations

import math
import time

from vbi_ros.errors import InputError

__all__ = ["CHUNK_GROWTH", "Pacer"]

#: how much larger than ``max_chunk`` a call may grant above real time (see :class:`Pacer`)
CHUNK_GROWTH = 5.0


class Pacer:
    """Keeps simulated time at ``real_time_factor`` x wall time.

    ``real_time_factor == 0`` means as fast as possible (every call allows ``max_chunk`` steps).
    The factor may change at run time (:meth:`set_factor`); pausing freezes the schedule, so
    resuming does not try to catch up on the paused wall time.

    Parameters
    ----------
    dt : solver time step, s
    real_time_factor : simulated seconds per wall second (>= 0)
    max_chunk : most steps granted per call at a factor <= 1 (bounds the latency of services
        and publishing); above real time it grows with the factor, up to 5x (and is 5x when
        running flat out), so per-chunk costs do not cap a high factor
    clock : wall clock (seconds), injectable for tests
    """

    def __init__(self, dt: float, real_time_factor: float = 1.0, max_chunk: int = 1000,
                 clock=time.monotonic):
        if dt <= 0:
            raise InputError(f"dt must be > 0 s, got {dt}")
        if max_chunk < 1:
            raise InputError(f"max_chunk must be >= 1, got {max_chunk}")
        self.dt = float(dt)
        self.max_chunk = int(max_chunk)
        self._clock = clock
        self._factor = 0.0
        self.paused = False
        self.set_factor(real_time_factor)

    @property
    def real_time_factor(self) -> float:
        return self._factor

    def set_factor(self, factor: float) -> None:
        """Change the real-time factor from now on (>= 0; 0 = as fast as possible)."""
        if not (factor >= 0 and math.isfinite(factor)):
            raise InputError(f"real_time_factor must be a finite number >= 0, got {factor}")
        self._factor = float(factor)
        self._restart()

    def _restart(self) -> None:
        self._wall0 = self._clock()
        self._granted = 0

    def pause(self) -> None:
        self.paused = True

    def resume(self) -> None:
        self.paused = False
        self._restart()

    @property
    def chunk(self) -> int:
        """Most steps one call grants at the current factor."""
        f = self._factor
        scale = CHUNK_GROWTH if f == 0.0 else min(max(f, 1.0), CHUNK_GROWTH)
        return max(1, int(self.max_chunk * scale))

    def due(self) -> int:
        """Steps to advance now (0 while paused or ahead of schedule)."""
        if self.paused:
            return 0
        chunk = self.chunk
        if self._factor == 0.0:
            return chunk
        target = int((self._clock() - self._wall0) * self._factor / self.dt + 1e-9)
        n = max(0, min(target - self._granted, chunk))
        self._granted += n
        if target - self._granted > 10 * chunk:
            # far behind (the machine cannot keep up): drop the backlog, stay responsive
            self._restart()
        return n

    def seconds_until_due(self) -> float:
        """Wall seconds until the next step is due (0 when one is due now)."""
        if self.paused:
            return math.inf
        if self._factor == 0.0:
            return 0.0
        next_wall = self._wall0 + (self._granted + 1) * self.dt / self._factor
        return max(0.0, next_wall - self._clock())
