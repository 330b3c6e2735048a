"""Solver (Newmark time stepping, duration) and output (rates, epoch) settings."""
from __future__ import annotations

from typing import Annotated, Any, Union

from pydantic import Discriminator, Field, Tag

from vbi_ros.sim.scenario.fields import Float, PosFloat, _Model


class AfterLastVehicle(_Model):
    """Run until the last vehicle's trailing wheel has left the deck, plus this long."""

    after_last_vehicle: Float = Field(ge=0, description="Extra time after the last exit, s.")


def _duration_tag(v: Any) -> str:
    return "after" if isinstance(v, (dict, AfterLastVehicle)) else "seconds"


class Solver(_Model):
    """Coupled Newmark time stepping."""

    dt: Float = Field(default=1e-3, gt=0, description="Time step, s.")
    duration: Annotated[
        Union[Annotated[PosFloat, Tag("seconds")],
              Annotated[AfterLastVehicle, Tag("after")]],
        Discriminator(_duration_tag),
    ] = Field(default=AfterLastVehicle(after_last_vehicle=2.0), description=(
        "Simulated time, s, or {after_last_vehicle: T}: until the last vehicle has left + T s."))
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
