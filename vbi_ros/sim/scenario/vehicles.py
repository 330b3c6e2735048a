"""Vehicles: moving force, moving mass, sprung mass (quarter car) and the 7-DOF truck."""
from __future__ import annotations

import typing
from typing import Annotated, Literal, Union

from pydantic import Field, model_validator

from vbi_ros.sim.scenario.fields import Float, Id, PosFloat, _Model


class _VehicleBase(_Model):
    id: Id = Field(description="Vehicle id (letters, digits, _; used in topic names).")
    speed: Float = Field(gt=0, description="Constant speed, m/s.")
    entry_time: Float = Field(default=0.0, ge=0, description=(
        "Time the vehicle appears at the approach start (leading wheel approach_length before "
        "the deck end it enters from), s."))
    direction: Literal[1, -1] = Field(default=1, description=(
        "+1: enters at x = 0 travelling +x; -1: enters at x = length travelling -x."))
    lane_offset: Float = Field(default=0.0, description=(
        "Lateral position y of the vehicle centreline, m (+ = +y, left of +x)."))
    approach_length: Float = Field(default=0.0, ge=0, description=(
        "Rigid road run before the deck, m (leading wheel to the deck end at entry_time)."))

    #: (dx ahead of the reference point, m) of the leading and trailing wheels
    def wheel_extent(self) -> tuple[float, float]:
        return 0.0, 0.0

    n_axles: typing.ClassVar[int] = 0
    has_body: typing.ClassVar[bool] = False

    def start_x(self, bridge_length: float) -> float:
        """Reference-point x (m) at entry_time."""
        lead, _ = self.wheel_extent()
        if self.direction == 1:
            return 0.0 - self.approach_length - lead + 0.0
        return bridge_length + self.approach_length + lead

    def deck_entry_time(self) -> float:
        """Time the leading wheel reaches the deck, s."""
        return self.entry_time + self.approach_length / self.speed

    def exit_time(self, bridge_length: float) -> float:
        """Time the trailing wheel leaves the deck, s."""
        lead, trail = self.wheel_extent()
        return self.entry_time + (self.approach_length + bridge_length + lead - trail) / self.speed


class MovingForce(_VehicleBase):
    """A constant vertical force moving along the deck (no inertia)."""

    type: Literal["moving_force"] = Field(description="Vehicle kind.")
    force: Float = Field(default=100e3, gt=0, description="Downward load magnitude, N.")


class MovingMass(_VehicleBase):
    """A point mass riding the deck surface (rigid contact; its inertia is coupled)."""

    type: Literal["moving_mass"] = Field(description="Vehicle kind.")
    mass: Float = Field(default=10e3, gt=0, description="Mass, kg.")


class SDOFVehicle(_VehicleBase):
    """A sprung mass: body on a spring-damper whose foot follows the deck surface (optionally
    through an unsprung axle mass, rigid or on a tyre spring: a 2-DOF quarter car).
    Defaults: Yang & Yau's (1997) sprung-mass benchmark (5750 kg, 1595 kN/m, undamped)."""

    type: Literal["sdof"] = Field(description="Vehicle kind.")
    mass: Float = Field(default=5750.0, gt=0, description="Body (sprung) mass, kg.")
    k: Float = Field(default=1.595e6, gt=0, description="Suspension stiffness, N/m.")
    c: Float = Field(default=0.0, ge=0, description="Suspension damping, N s/m.")
    axle_mass: Float = Field(default=0.0, ge=0, description=(
        "Unsprung mass, kg (0 = none); rides the surface rigidly unless k_tyre is given."))
    k_tyre: PosFloat | None = Field(default=None, description=(
        "Tyre stiffness, N/m (needs axle_mass > 0: then a 2-DOF quarter car); null = none."))
    c_tyre: Float = Field(default=0.0, ge=0, description="Tyre damping, N s/m (needs k_tyre).")
    has_body: typing.ClassVar[bool] = True

    @model_validator(mode="after")
    def _tyre(self) -> "SDOFVehicle":
        if self.k_tyre is not None and self.axle_mass == 0:
            raise ValueError("k_tyre needs axle_mass > 0 (kg)")
        if self.c_tyre and self.k_tyre is None:
            raise ValueError("c_tyre needs k_tyre (N/m)")
        return self


#: axle roll inertia / (m_axle s^2) when not given: 60 % of the mass at the wheel stations
#: (+-s/2) and 40 % as a uniform bar of length s (as vbi_ros.physics.vehicles.Truck7DOF)
AXLE_ROLL_FACTOR = 0.6 / 4.0 + 0.4 / 12.0


class Truck7DOF(_VehicleBase):
    """Two-axle truck, 7 DOFs (body bounce/pitch/roll, axle bounce/roll x 2), per the paper's
    Table 3. Spring and tyre values are per wheel (one each side of each axle)."""

    type: Literal["truck7dof"] = Field(description="Vehicle kind.")
    body_mass: Float = Field(default=24808.0, gt=0, description="Body mass m_t, kg.")
    pitch_inertia: Float = Field(default=172160.0, gt=0, description="Body pitch inertia, kg m^2.")
    roll_inertia: Float = Field(default=31496.0, gt=0, description="Body roll inertia, kg m^2.")
    front_axle_mass: Float = Field(default=724.0, gt=0, description="Front axle mass m_a1, kg.")
    rear_axle_mass: Float = Field(default=800.0, gt=0, description="Rear axle mass m_a2, kg.")
    front_axle_roll_inertia: PosFloat | None = Field(default=None, description=(
        "Front axle roll inertia, kg m^2 (not in Table 3); null = m_a*s^2*(0.6/4 + 0.4/12): "
        "60 % of the axle mass at the wheels, 40 % a uniform bar."))
    rear_axle_roll_inertia: PosFloat | None = Field(default=None, description=(
        "Rear axle roll inertia, kg m^2; null = rear_axle_mass*track_rear^2*(0.6/4 + 0.4/12)."))
    k_susp_front: Float = Field(default=242604.0, gt=0,
                                description="Front suspension stiffness per spring, N/m.")
    c_susp_front: Float = Field(default=2190.0, ge=0,
                                description="Front suspension damping per damper, N s/m.")
    k_susp_rear: Float = Field(default=1903172.0, gt=0,
                               description="Rear suspension stiffness per spring, N/m.")
    c_susp_rear: Float = Field(default=7982.0, ge=0,
                               description="Rear suspension damping per damper, N s/m.")
    k_tyre_front: Float = Field(default=1972900.0, gt=0, description=(
        "Front tyre stiffness, N/m, per axle or per tyre (see tyre_stiffness_per)."))
    c_tyre_front: Float = Field(default=0.0, ge=0,
                                description="Front tyre damping per tyre, N s/m (not in Table 3).")
    k_tyre_rear: Float = Field(default=4735000.0, gt=0, description=(
        "Rear tyre stiffness, N/m, per axle or per tyre (see tyre_stiffness_per)."))
    c_tyre_rear: Float = Field(default=0.0, ge=0,
                               description="Rear tyre damping per tyre, N s/m (not in Table 3).")
    tyre_stiffness_per: Literal["axle", "wheel"] = Field(default="axle", description=(
        "How Table 3's tyre stiffness is read: axle (each of the axle's two tyres gets half) | "
        "wheel (each tyre gets the full value)."))
    l_front: Float = Field(default=3.73, gt=0,
                           description="Front axle ahead of the body centre, m.")
    l_rear: Float = Field(default=1.12, gt=0,
                          description="Rear axle behind the body centre, m.")
    track_front: Float = Field(default=2.40, gt=0,
                               description="Front axle track s1 (left to right wheel), m.")
    track_rear: PosFloat | None = Field(default=None, description=(
        "Rear axle track s2, m; null = track_front (s2 is not in Table 3)."))
    n_axles: typing.ClassVar[int] = 2
    has_body: typing.ClassVar[bool] = True

    @model_validator(mode="after")
    def _fill(self) -> "Truck7DOF":
        if self.track_rear is None:
            self.track_rear = self.track_front
        if self.front_axle_roll_inertia is None:
            self.front_axle_roll_inertia = self.front_axle_mass * self.track_front**2 * AXLE_ROLL_FACTOR
        if self.rear_axle_roll_inertia is None:
            self.rear_axle_roll_inertia = self.rear_axle_mass * self.track_rear**2 * AXLE_ROLL_FACTOR
        return self

    def wheel_extent(self) -> tuple[float, float]:
        return self.l_front, -self.l_rear


Vehicle = Annotated[Union[MovingForce, MovingMass, SDOFVehicle, Truck7DOF],
                    Field(discriminator="type")]
