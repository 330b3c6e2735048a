"""Sensors: noise, ADC, the bridge-mounted and the vehicle-mounted sensor models (one per
kind of :mod:`vbi_ros.sim.kinds`: what each measures, its unit and label live there)."""
from __future__ import annotations

import math
import typing
from typing import Annotated, Literal, Union

from pydantic import Field, model_validator

from vbi_ros.sim import kinds
from vbi_ros.sim.scenario.fields import Float, Id, Int, NonNegFloat, _Model


class Noise(_Model):
    """Additive white Gaussian noise, in the sensor's unit: give rms, or a one-sided density
    (unit/sqrt(Hz); rms at the output rate fs = density*sqrt(fs/2))."""

    rms: NonNegFloat | None = Field(default=None, description="RMS, sensor unit.")
    density: NonNegFloat | None = Field(default=None,
                                  description="One-sided noise density, sensor unit/sqrt(Hz).")

    @model_validator(mode="after")
    def _one(self) -> "Noise":
        if (self.rms is None) == (self.density is None):
            raise ValueError("give exactly one of rms or density")
        return self

    def rms_at(self, rate: float) -> float:
        """RMS (sensor unit) of the noise in samples taken at ``rate`` Hz."""
        if self.rms is not None:
            return self.rms
        assert self.density is not None   # exactly one of rms, density (_one)
        return self.density * math.sqrt(rate / 2.0)


class ADC(_Model):
    """Analogue-to-digital converter: clip to [min, max], quantise to 2^bits levels."""

    min: Float = Field(description="Lowest representable value, sensor unit.")
    max: Float = Field(description="Highest representable value, sensor unit.")
    bits: Int = Field(ge=1, le=32, description="Resolution, bits.")

    @model_validator(mode="after")
    def _range(self) -> "ADC":
        if self.max <= self.min:
            raise ValueError(f"max ({self.max:g}) must be > min ({self.min:g})")
        lsb = (self.max - self.min) / 2.0 ** self.bits
        if not (math.isfinite(lsb) and lsb > 0 and self.min + lsb > self.min):
            raise ValueError(f"range [{self.min:g}, {self.max:g}] with {self.bits} bits has no "
                             "usable quantisation step (max - min overflows or the step is "
                             "below the resolution of the values)")
        return self

    @property
    def lsb(self) -> float:
        """Quantisation step, sensor unit."""
        return (self.max - self.min) / 2.0**self.bits


class _SensorBase(_Model):
    id: Id = Field(description="Sensor id (letters, digits, _; unique; used in topic names).")
    rate: Float = Field(gt=0, description="Output sample rate, Hz (must divide 1/dt).")
    noise: Noise | None = Field(default=None, description="White noise; null = none.")
    bias: Float = Field(default=0.0, description="Constant offset, sensor unit.")
    adc: ADC | None = Field(default=None, description="ADC clipping/quantisation; null = none.")
    anti_alias: bool = Field(default=True, description=(
        "Low-pass (anti-alias) filter before decimating to rate."))


class _BridgeSensor(_SensorBase):
    x: Float = Field(description="Position along the bridge, m (0 <= x <= length).")
    y: Float = Field(default=0.0, description="Lateral position, m (plots/markers only).")


class Accelerometer(_BridgeSensor):
    """Vertical deck acceleration at x, m/s^2 (z up, gravity excluded)."""

    type: Literal["accelerometer"] = Field(description="Sensor kind.")


class StrainGauge(_BridgeSensor):
    """Longitudinal bending strain at the bottom fibre at x, m/m (tension +)."""

    type: Literal["strain_gauge"] = Field(description="Sensor kind.")


class DisplacementSensor(_BridgeSensor):
    """Vertical deflection at x, m (up +)."""

    type: Literal["displacement"] = Field(description="Sensor kind.")


class TemperatureSensor(_BridgeSensor):
    """Structure temperature at x, deg C (the simulation's structure temperature)."""

    type: Literal["temperature"] = Field(description="Sensor kind.")


class _VehicleSensor(_SensorBase):
    vehicle: Id = Field(description="Id of the vehicle carrying the sensor.")


class BodyAccelerometer(_VehicleSensor):
    """Vertical acceleration of the vehicle body at a point, m/s^2 (bounce + pitch/roll terms,
    z up, gravity excluded). sdof or truck7dof."""

    type: Literal["body_accelerometer"] = Field(description="Sensor kind.")
    dx: Float = Field(default=0.0, description="Point ahead of the body centre (travel dir.), m.")
    dy: Float = Field(default=0.0, description="Point left of the body centre, m.")


class AxleAccelerometer(_VehicleSensor):
    """Vertical acceleration of an axle's centre, m/s^2 (truck7dof)."""

    type: Literal["axle_accelerometer"] = Field(description="Sensor kind.")
    axle: Int = Field(ge=0, description="Axle index: 0 front, 1 rear.")


class ContactForce(_VehicleSensor):
    """Tyre contact forces of every wheel of the vehicle, N (compression +)."""

    type: Literal["contact_force"] = Field(description="Sensor kind.")


class Odometry(_VehicleSensor):
    """Vehicle position along x, velocity, body bounce/pitch/roll (noise applies per channel in
    that channel's SI unit: m, m/s, rad, rad/s)."""

    type: Literal["odometry"] = Field(description="Sensor kind.")


#: the mounts' base models, to narrow a :data:`Sensor` (a bridge sensor has ``x``, a
#: vehicle sensor ``vehicle``); which kind has which mount: :mod:`vbi_ros.sim.kinds`
BridgeSensor = _BridgeSensor
VehicleSensor = _VehicleSensor

#: every sensor model, discriminated by ``type``; each type is a kind of
#: :mod:`vbi_ros.sim.kinds` (what it measures, its mount, unit, how it samples the run)
Sensor = Annotated[Union[Accelerometer, StrainGauge, DisplacementSensor, TemperatureSensor,
                         BodyAccelerometer, AxleAccelerometer, ContactForce, Odometry],
                   Field(discriminator="type")]


def _model_types() -> list[str]:
    """The ``type`` of every model of :data:`Sensor`, in union order."""
    return [typing.get_args(m.model_fields["type"].annotation)[0]
            for m in typing.get_args(typing.get_args(Sensor)[0])]


if _model_types() != list(kinds.KINDS):   # a scenario model added without its kind, or so
    raise RuntimeError(f"sim/scenario/sensors.py: the Sensor union's types {_model_types()} "
                       f"are not the sensor kinds {list(kinds.KINDS)} of sim/kinds.py, in that "
                       "order (docs/DESIGN.md, 'Adding a sensor kind')")
