"""The ``damage`` section (issue 15): cracks that appear or grow during the run (physics:
:mod:`vbi_ros.physics.damage`)."""
from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from vbi_ros.physics import damage as pd
from vbi_ros.sim.scenario.fields import Float, NonNegFloat, PosFloat, _Model


class CrackSchedule(_Model):
    """One crack's depth over time: knots (time s, depth m), no crack before the first,
    linear between, constant after the last."""

    x: Float = Field(description="Crack position, m.")
    times: list[NonNegFloat] = Field(min_length=1, description="Knot times, s (increasing).")
    depths: list[NonNegFloat] = Field(min_length=1, description="Depths at the knots, m.")

    def physics(self) -> pd.CrackGrowth:
        return pd.CrackGrowth(self.x, tuple(self.times), tuple(self.depths))


class Damage(_Model):
    """Cracks appearing or growing during the run; the modal basis is piecewise constant
    (a change point per ``depth_step`` of growth, or per ``time_step``; docs/monitoring.md)."""

    cracks: list[CrackSchedule] = Field(min_length=1, description="Crack schedules.")
    rule: Literal["depth", "time"] = Field(default="depth", description=(
        "depth: a new state per depth_step of growth; time: per time_step."))
    depth_step: PosFloat | None = Field(default=None, description=(
        "m; null = 2 % of the section height at each crack."))
    time_step: PosFloat | None = Field(default=None, description="s (rule: time).")

    @model_validator(mode="after")
    def _check(self) -> "Damage":
        if self.rule == "time" and self.time_step is None:
            raise ValueError("rule time needs time_step (s)")
        return self


__all__ = ["CrackSchedule", "Damage"]
