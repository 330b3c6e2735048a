"""The ``environment`` section (issue 15): the structure temperature over time and
``E(T) = E_ref (1 + k_E (T - T_ref))`` (physics: :mod:`vbi_ros.physics.environment`;
defaults and their sources: docs/monitoring.md)."""
from __future__ import annotations

from typing import Annotated, Literal, Union

from pydantic import Field

from vbi_ros.physics import environment as pe
from vbi_ros.sim.scenario.fields import Float, NonNegFloat, PosFloat, _Model


class DailyTemperature(_Model):
    """Daily (+ optional yearly) sinusoid plus seeded Ornstein-Uhlenbeck noise (deg C)."""

    type: Literal["daily"] = Field(description="Temperature model kind.")
    mean: Float = Field(default=12.0, description="Mean temperature, deg C.")
    daily_amplitude: NonNegFloat = Field(default=5.0, description="Half the daily swing, K.")
    daily_peak_hour: Float = Field(default=15.0, ge=0, lt=24,
                                   description="Clock hour of the daily maximum.")
    yearly_amplitude: NonNegFloat = Field(default=0.0, description="Half the yearly swing, K.")
    yearly_peak_day: Float = Field(default=200.0, ge=0, lt=365.25,
                                   description="Day of the year of the yearly maximum.")
    start_day: Float = Field(default=0.0, ge=0, lt=365.25, description="Day of the year at t = 0.")
    noise_std: NonNegFloat = Field(default=1.0, description="Noise standard deviation, K.")
    correlation_time: PosFloat = Field(default=10800.0, description="Noise correlation time, s.")
    knot_interval: PosFloat = Field(default=60.0, description=(
        "Noise knots every this many s (<= correlation_time/10), linear in between."))

    def physics(self, start_hour: float, seed: int) -> pe.TemperatureModel:
        return pe.TemperatureModel(self.mean, self.daily_amplitude, self.daily_peak_hour,
                                   self.yearly_amplitude, self.yearly_peak_day, self.noise_std,
                                   self.correlation_time, self.knot_interval, start_hour,
                                   self.start_day, seed)


class CsvTemperature(_Model):
    """Measured temperatures: a CSV of ``time_s, temperature_C`` rows (linear in between)."""

    type: Literal["csv"] = Field(description="Temperature model kind.")
    path: str = Field(description="CSV file (path as given or relative to the working directory).")
    max_gap: PosFloat = Field(default=3600.0, description="Largest gap allowed between rows, s.")

    def physics(self, start_hour: float, seed: int) -> pe.TemperatureTable:
        return pe.load_temperature_csv(self.path, self.max_gap)


class Environment(_Model):
    """Structure temperature over time and its effect on Young's modulus,
    ``E(T) = E_ref (1 + k_E (T - T_ref))`` (docs/monitoring.md: defaults and sources)."""

    temperature: Annotated[Union[DailyTemperature, CsvTemperature],
                           Field(discriminator="type")] = Field(
        default=DailyTemperature(type="daily"), description="Temperature model.")
    material: Literal["concrete", "steel"] = Field(default="concrete", description=(
        "Selects the default k_E (concrete -3e-3 /K, steel -3e-4 /K; docs/monitoring.md)."))
    k_E: Float | None = Field(default=None, description=(
        "Temperature coefficient of E, 1/K; null = the material's default."))
    T_ref: Float = Field(default=pe.T_REF, description=(
        "Temperature at which the bridge's stated E holds, deg C."))

    @property
    def k_E_value(self) -> float:
        return pe.K_E[self.material] if self.k_E is None else float(self.k_E)


__all__ = ["DailyTemperature", "CsvTemperature", "Environment"]
