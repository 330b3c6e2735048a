"""Parameters of the reference SHM pipeline, validated once (one line per problem)."""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields

from vbi_ros.errors import ConfigError

__all__ = ["MonitorConfig"]


@dataclass(frozen=True)
class MonitorConfig:
    """Everything the pipeline's result depends on (the same values in a node and on a bag).

    Windows (sim time): ``window_s`` long, one ending at every multiple of ``step_s``
    (overlap = window_s - step_s). Identification: SSI-cov (pyOMA2) on the window decimated
    by ``decimate``, ``br`` block rows, model orders up to ``ordmax``, modes kept in
    [``fmin_hz``, ``fmax_hz``] (``fmax_hz`` 0: 0.8 x the decimated Nyquist frequency).
    Tracking: a mode follows its track if its frequency is within ``freq_tol`` (relative) of
    the track's last frequency and its MAC with the track's reference shape is >= ``mac_min``.
    Training: the first ``training_windows`` processed windows build the reference modes
    (those found in >= ``min_presence`` of them), the temperature model and the
    Hotelling T^2 baseline. Threshold: the Phase II upper control limit for a per-window
    false-alarm probability ``false_alarm_rate``. Alarm: raised after ``alarm_after``
    consecutive windows above the threshold, cleared after ``clear_after`` below.
    """

    window_s: float = 600.0
    step_s: float = 60.0
    decimate: int = 2
    br: int = 20
    ordmax: int = 20
    fmin_hz: float = 0.5
    fmax_hz: float = 0.0
    freq_tol: float = 0.05
    mac_min: float = 0.8
    training_windows: int = 60
    min_presence: float = 0.5
    false_alarm_rate: float = 0.01
    alarm_after: int = 3
    clear_after: int = 3

    def __post_init__(self):
        problems = []

        def need(ok: bool, text: str):
            if not ok:
                problems.append(text)

        for f in fields(self):
            v = getattr(self, f.name)
            if f.type in ("int",):
                need(isinstance(v, int) and not isinstance(v, bool),
                     f"{f.name} {v!r} must be an integer")
            else:
                need(isinstance(v, (int, float)) and not isinstance(v, bool)
                     and math.isfinite(v), f"{f.name} {v!r} must be a finite number")
        if problems:
            raise ConfigError("; ".join(problems))
        need(self.window_s > 0, f"window_s {self.window_s:g} must be > 0 s")
        need(0 < self.step_s <= self.window_s,
             f"step_s {self.step_s:g} must be > 0 and <= window_s ({self.window_s:g} s)")
        need(self.decimate >= 1, f"decimate {self.decimate} must be >= 1")
        need(self.br >= 2, f"br {self.br} must be >= 2 (block rows of the Hankel matrix)")
        need(self.ordmax >= 2, f"ordmax {self.ordmax} must be >= 2 (model order)")
        need(self.fmin_hz >= 0, f"fmin_hz {self.fmin_hz:g} must be >= 0")
        need(self.fmax_hz == 0 or self.fmax_hz > self.fmin_hz,
             f"fmax_hz {self.fmax_hz:g} must be 0 (automatic) or > fmin_hz")
        need(0 < self.freq_tol < 1, f"freq_tol {self.freq_tol:g} must be in (0, 1)")
        need(0 <= self.mac_min <= 1, f"mac_min {self.mac_min:g} must be in [0, 1]")
        need(self.training_windows >= 3, f"training_windows {self.training_windows} must be >= 3")
        need(0 < self.min_presence <= 1, f"min_presence {self.min_presence:g} must be in (0, 1]")
        need(0 < self.false_alarm_rate < 1,
             f"false_alarm_rate {self.false_alarm_rate:g} must be in (0, 1) (per window)")
        need(self.alarm_after >= 1, f"alarm_after {self.alarm_after} must be >= 1")
        need(self.clear_after >= 1, f"clear_after {self.clear_after} must be >= 1")
        if problems:
            raise ConfigError("; ".join(problems))

    def as_dict(self) -> dict:
        """Plain mapping (stored with the outputs)."""
        return asdict(self)

    @classmethod
    def names(cls) -> tuple[str, ...]:
        """Parameter names, in declaration order."""
        return tuple(f.name for f in fields(cls))
