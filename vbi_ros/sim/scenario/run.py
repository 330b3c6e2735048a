"""Solver (Newmark time stepping, duration) and output (rates, epoch) settings."""
from __future__ import annotations

import re
from typing import Annotated, Any, Literal, Union

from pydantic import BeforeValidator, Discriminator, Field, StringConstraints, Tag

from vbi_ros.sim.scenario.fields import Float, PosFloat, _Model

#: the run duration forms: seconds, "24h"-style text, or "unbounded" (issue 15)
UNBOUNDED = "unbounded"
_UNITS = {"": 1.0, "s": 1.0, "sec": 1.0, "min": 60.0, "m": 60.0, "h": 3600.0, "hr": 3600.0,
          "d": 86400.0, "day": 86400.0, "days": 86400.0}
_DURATION_RE = re.compile(r"\s*([0-9]*\.?[0-9]+(?:[eE][-+]?[0-9]+)?)\s*([a-z]*)\s*")
#: the text form as a JSON Schema pattern (units as :data:`_UNITS`)
DURATION_PATTERN = (r"^\s*[0-9]*\.?[0-9]+([eE][-+]?[0-9]+)?\s*"
                    r"(s|sec|min|m|h|hr|d|day|days)?\s*$")


def parse_duration(value: Any) -> Any:
    """``"24h"``, ``"90min"``, ``"86400"``, ``"2.5d"``, ``"30s"`` -> seconds (float);
    ``"unbounded"`` stays; numbers and mappings pass through (the model checks them).

    Raises:
        ValueError: text that is none of these (one line, naming the forms allowed).
    """
    if not isinstance(value, str):
        return value
    text = value.strip().lower()
    if text == UNBOUNDED:
        return UNBOUNDED
    m = _DURATION_RE.fullmatch(text)
    if m is None or m.group(2) not in _UNITS:
        raise ValueError(f"{value!r} is not a time: give seconds (86400), a number "
                         "with a unit s, min, h or d (24h, 90min), or 'unbounded'")
    return float(m.group(1)) * _UNITS[m.group(2)]



class AfterLastVehicle(_Model):
    """Run until the last vehicle's trailing wheel has left the deck, plus this long."""

    after_last_vehicle: Float = Field(ge=0, description="Extra time after the last exit, s.")


def _duration_tag(v: Any) -> str:
    if v == UNBOUNDED:
        return "unbounded"
    return "after" if isinstance(v, (dict, AfterLastVehicle)) else "seconds"


class Solver(_Model):
    """Coupled Newmark time stepping."""

    dt: Float = Field(default=1e-3, gt=0, description="Time step, s.")
    duration: Annotated[
        Union[Annotated[PosFloat, Tag("seconds")],
              Annotated[AfterLastVehicle, Tag("after")],
              Annotated[Literal["unbounded"], Tag("unbounded")],
              # text with a unit ("24h"): converted to seconds before validation (the member
              # is never chosen; it states the form in the JSON Schema)
              Annotated[str, StringConstraints(pattern=DURATION_PATTERN), Tag("text")]],
        Discriminator(_duration_tag), BeforeValidator(parse_duration),
    ] = Field(default=AfterLastVehicle(after_last_vehicle=2.0), description=(
        "Simulated time: seconds (86400) or with a unit (24h, 90min, 2d); "
        "{after_last_vehicle: T}: until the last vehicle has left + T s; unbounded: until "
        "stopped (the sim node only)."))
    beta: Float = Field(default=0.25, ge=0, le=0.5, description=(
        "Newmark beta, 0 to 1/2 (1/4: average acceleration)."))
    gamma: Float = Field(default=0.5, ge=0.5, le=1.0, description=(
        "Newmark gamma, 1/2 to 1 (1/2: no numerical damping; < 1/2 is unstable)."))
    static_correction: bool = Field(default=True, description=(
        "Bridge strain and deflection sensors add the static correction (exact static "
        "influence lines minus the modes' static share, times the contact forces; "
        "docs/static_correction.md); false: plain modal superposition."))


class Output(_Model):
    """Streaming / recording rates and the sim-time epoch."""

    epoch: Float = Field(default=1.0, ge=1.0, description=(
        "Sim time of t = 0, s (stamps are epoch + t; >= 1 because ROS reads 0 as no clock)."))
    clock_rate: Float = Field(default=100.0, gt=0, description=(
        "/clock publish rate, Hz (must divide the solver rate 1/dt)."))
    marker_rate: Float = Field(default=25.0, gt=0, description=(
        "3-D marker publish rate, Hz (must divide the solver rate 1/dt)."))
