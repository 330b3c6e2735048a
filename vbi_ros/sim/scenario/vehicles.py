"""Vehicles: moving force, moving mass, sprung mass (quarter car) and the 7-DOF truck."""
from __future__ import annotations

import typing
from typing import Annotated, Literal, Union

from pydantic import Field, model_validator

from vbi_ros.physics import crossing
from vbi_ros.physics import vehicles as pv
from vbi_ros.physics.vehicles import axle_roll_inertia
from vbi_ros.sim.scenario.fields import Float, Id, PosFloat, _Model

#: the physics defaults the sdof and truck7dof fields take (their one home)
_S = pv.SPRUNG_MASS_DEFAULTS
_T = pv.TRUCK7DOF_DEFAULTS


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

    n_axles: typing.ClassVar[int] = 0
    has_body: typing.ClassVar[bool] = False
    #: field -> keyword of the physics model's constructor (sdof, truck7dof)
    PHYSICS_NAMES: typing.ClassVar[dict[str, str]] = {}

    def physics_kwargs(self) -> dict:
        """The physics model's keyword arguments from this vehicle's fields."""
        return {ph: getattr(self, f) for f, ph in self.PHYSICS_NAMES.items()}

    def physics_model(self) -> pv.VehicleModel:
        """The :mod:`vbi_ros.physics.vehicles` model these fields describe."""
        raise NotImplementedError

    def wheel_extent(self) -> tuple[float, float]:
        """dx (m, ahead of the reference point) of the leading and the trailing wheel, from
        the physics model's wheels."""
        dx = self.physics_model().wheel_dx
        return float(dx.max()), float(dx.min())

    def deck_entry_time(self) -> float:
        """Time the leading wheel reaches the deck, s (the solver's ``entry_time``)."""
        return self.entry_time + self.approach_length / self.speed

    def start_x(self, bridge_length: float) -> float:
        """Reference-point x (m) where the approach starts (at entry_time):
        :mod:`vbi_ros.physics.crossing`, as the solver places it."""
        lead, _ = self.wheel_extent()
        t_entry = self.deck_entry_time()
        t0 = crossing.start_time(t_entry, self.approach_length, self.speed)
        return float(crossing.x_ref(t0, bridge_length, self.speed, t_entry, self.direction, lead))

    def exit_time(self, bridge_length: float) -> float:
        """Time the trailing wheel leaves the deck, s (:mod:`vbi_ros.physics.crossing`)."""
        lead, trail = self.wheel_extent()
        return float(crossing.exit_time(self.deck_entry_time(), bridge_length, self.speed,
                                        lead, trail))


class MovingForce(_VehicleBase):
    """A constant vertical force moving along the deck (no inertia)."""

    type: Literal["moving_force"] = Field(description="Vehicle kind.")
    force: Float = Field(default=100e3, gt=0, description="Downward load magnitude, N.")

    def physics_model(self) -> pv.VehicleModel:
        return pv.MovingForce(self.force)


class MovingMass(_VehicleBase):
    """A point mass riding the deck surface (rigid contact; its inertia is coupled)."""

    type: Literal["moving_mass"] = Field(description="Vehicle kind.")
    mass: Float = Field(default=10e3, gt=0, description="Mass, kg.")

    def physics_model(self) -> pv.VehicleModel:
        return pv.MovingMass(self.mass)


class SDOFVehicle(_VehicleBase):
    """A sprung mass: body on a spring-damper whose foot follows the deck surface (optionally
    through an unsprung axle mass, rigid or on a tyre spring: a 2-DOF quarter car).
    Defaults: Yang & Yau's (1997) sprung-mass benchmark (5750 kg, 1595 kN/m, undamped)."""

    type: Literal["sdof"] = Field(description="Vehicle kind.")
    mass: Float = Field(default=_S.m_body, gt=0, description="Body (sprung) mass, kg.")
    k: Float = Field(default=_S.k_s, gt=0, description="Suspension stiffness, N/m.")
    c: Float = Field(default=_S.c_s, ge=0, description="Suspension damping, N s/m.")
    axle_mass: Float = Field(default=_S.m_unsprung, ge=0, description=(
        "Unsprung mass, kg (0 = none); rides the surface rigidly unless k_tyre is given."))
    k_tyre: PosFloat | None = Field(default=_S.k_tyre, description=(
        "Tyre stiffness, N/m (needs axle_mass > 0: then a 2-DOF quarter car); null = none."))
    c_tyre: Float = Field(default=_S.c_tyre, ge=0, description="Tyre damping, N s/m (needs k_tyre).")
    has_body: typing.ClassVar[bool] = True

    #: field -> keyword of :class:`vbi_ros.physics.vehicles.SprungMass` (and SprungMassParams)
    PHYSICS_NAMES: typing.ClassVar[dict[str, str]] = {
        "mass": "m_body", "k": "k_s", "c": "c_s", "axle_mass": "m_unsprung",
        "k_tyre": "k_tyre", "c_tyre": "c_tyre"}

    @model_validator(mode="after")
    def _tyre(self) -> "SDOFVehicle":
        if self.k_tyre is not None and self.axle_mass == 0:
            raise ValueError("k_tyre needs axle_mass > 0 (kg)")
        if self.c_tyre and self.k_tyre is None:
            raise ValueError("c_tyre needs k_tyre (N/m)")
        return self

    def physics_model(self) -> pv.VehicleModel:
        return pv.SprungMass(**self.physics_kwargs())


class Truck7DOF(_VehicleBase):
    """Two-axle truck, 7 DOFs (body bounce/pitch/roll, axle bounce/roll x 2), per the paper's
    Table 3. Spring and tyre values are per wheel (one each side of each axle)."""

    type: Literal["truck7dof"] = Field(description="Vehicle kind.")
    body_mass: Float = Field(default=_T.m_body, gt=0, description="Body mass m_t, kg.")
    pitch_inertia: Float = Field(default=_T.I_pitch, gt=0, description="Body pitch inertia, kg m^2.")
    roll_inertia: Float = Field(default=_T.I_roll, gt=0, description="Body roll inertia, kg m^2.")
    front_axle_mass: Float = Field(default=_T.m_axle_front, gt=0, description="Front axle mass m_a1, kg.")
    rear_axle_mass: Float = Field(default=_T.m_axle_rear, gt=0, description="Rear axle mass m_a2, kg.")
    front_axle_roll_inertia: PosFloat | None = Field(default=_T.I_roll_axle_front, description=(
        "Front axle roll inertia, kg m^2 (not in Table 3); null = m_a*s^2*(0.6/4 + 0.4/12): "
        "60 % of the axle mass at the wheels, 40 % a uniform bar."))
    rear_axle_roll_inertia: PosFloat | None = Field(default=_T.I_roll_axle_rear, description=(
        "Rear axle roll inertia, kg m^2; null = rear_axle_mass*track_rear^2*(0.6/4 + 0.4/12)."))
    k_susp_front: Float = Field(default=_T.k_susp_front, gt=0,
                                description="Front suspension stiffness per spring, N/m.")
    c_susp_front: Float = Field(default=_T.c_susp_front, ge=0,
                                description="Front suspension damping per damper, N s/m.")
    k_susp_rear: Float = Field(default=_T.k_susp_rear, gt=0,
                               description="Rear suspension stiffness per spring, N/m.")
    c_susp_rear: Float = Field(default=_T.c_susp_rear, ge=0,
                               description="Rear suspension damping per damper, N s/m.")
    k_tyre_front: Float = Field(default=_T.k_tyre_front, gt=0, description=(
        "Front tyre stiffness, N/m, per axle or per tyre (see tyre_stiffness_per)."))
    c_tyre_front: Float = Field(default=_T.c_tyre_front, ge=0,
                                description="Front tyre damping per tyre, N s/m (not in Table 3).")
    k_tyre_rear: Float = Field(default=_T.k_tyre_rear, gt=0, description=(
        "Rear tyre stiffness, N/m, per axle or per tyre (see tyre_stiffness_per)."))
    c_tyre_rear: Float = Field(default=_T.c_tyre_rear, ge=0,
                               description="Rear tyre damping per tyre, N s/m (not in Table 3).")
    tyre_stiffness_per: Literal["axle", "wheel"] = Field(default=_T.tyre_stiffness_per, description=(
        "How Table 3's tyre stiffness is read: axle (each of the axle's two tyres gets half) | "
        "wheel (each tyre gets the full value)."))
    l_front: Float = Field(default=_T.l_front, gt=0,
                           description="Front axle ahead of the body centre, m.")
    l_rear: Float = Field(default=_T.l_rear, gt=0,
                          description="Rear axle behind the body centre, m.")
    track_front: Float = Field(default=_T.s_front, gt=0,
                               description="Front axle track s1 (left to right wheel), m.")
    track_rear: PosFloat | None = Field(default=_T.s_rear, description=(
        "Rear axle track s2, m; null = track_front (s2 is not in Table 3)."))
    n_axles: typing.ClassVar[int] = 2
    has_body: typing.ClassVar[bool] = True

    #: field -> keyword of :class:`vbi_ros.physics.vehicles.Truck7DOF` (and Truck7DOFParams)
    PHYSICS_NAMES: typing.ClassVar[dict[str, str]] = {
        "body_mass": "m_body", "pitch_inertia": "I_pitch", "roll_inertia": "I_roll",
        "front_axle_mass": "m_axle_front", "rear_axle_mass": "m_axle_rear",
        "front_axle_roll_inertia": "I_roll_axle_front",
        "rear_axle_roll_inertia": "I_roll_axle_rear",
        "k_susp_front": "k_susp_front", "c_susp_front": "c_susp_front",
        "k_susp_rear": "k_susp_rear", "c_susp_rear": "c_susp_rear",
        "k_tyre_front": "k_tyre_front", "c_tyre_front": "c_tyre_front",
        "k_tyre_rear": "k_tyre_rear", "c_tyre_rear": "c_tyre_rear",
        "tyre_stiffness_per": "tyre_stiffness_per", "l_front": "l_front", "l_rear": "l_rear",
        "track_front": "s_front", "track_rear": "s_rear"}

    @model_validator(mode="after")
    def _fill(self) -> "Truck7DOF":
        if self.track_rear is None:
            self.track_rear = self.track_front
        if self.front_axle_roll_inertia is None:
            self.front_axle_roll_inertia = axle_roll_inertia(self.front_axle_mass, self.track_front)
        if self.rear_axle_roll_inertia is None:
            self.rear_axle_roll_inertia = axle_roll_inertia(self.rear_axle_mass, self.track_rear)
        return self

    def physics_model(self) -> pv.VehicleModel:
        return pv.Truck7DOF(**self.physics_kwargs())


Vehicle = Annotated[Union[MovingForce, MovingMass, SDOFVehicle, Truck7DOF],
                    Field(discriminator="type")]
