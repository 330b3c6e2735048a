"""The ``ambient`` section (issue 15): a seeded random distributed load on the deck, white
noise or Kaimal-type wind buffeting (physics: :mod:`vbi_ros.physics.ambient`)."""
from __future__ import annotations

from typing import Annotated, Literal, Union

from annotated_types import Ge
from pydantic import Field, model_validator

from vbi_ros.physics import ambient as pa
from vbi_ros.sim.scenario.fields import Float, PosFloat, _Model


class WhiteNoiseSpectrum(_Model):
    """Band-limited white noise: one-sided PSD S0 from 0 to the solver's Nyquist frequency."""

    type: Literal["white_noise"] = Field(description="Spectrum kind.")
    S0: PosFloat = Field(description="One-sided load PSD per segment, (N/m)^2/Hz.")

    def physics(self) -> pa.WhiteNoise:
        return pa.WhiteNoise(self.S0)


_K = pa.Kaimal()


class KaimalSpectrum(_Model):
    """Quasi-steady buffeting by Kaimal-type turbulence (EN 1991-1-4 Annex B)."""

    type: Literal["kaimal"] = Field(description="Spectrum kind.")
    U: PosFloat = Field(default=_K.U, description="Mean wind speed at deck height, m/s.")
    turbulence_intensity: PosFloat = Field(default=_K.turbulence_intensity,
                                           description="sigma_u / U.")
    L_u: PosFloat = Field(default=_K.L_u, description="Turbulence integral length, m.")
    width: PosFloat = Field(default=_K.width, description="Deck width B, m.")
    load_coefficient: PosFloat = Field(default=_K.load_coefficient, description="Load coefficient c.")
    rho: PosFloat = Field(default=_K.rho, description="Air density, kg/m^3.")
    memory: PosFloat = Field(default=_K.memory, description="FIR length, s.")

    def physics(self) -> pa.Kaimal:
        return pa.Kaimal(self.U, self.turbulence_intensity, self.L_u, self.width,
                         self.load_coefficient, self.rho, self.memory)


class Ambient(_Model):
    """Broadband ambient excitation: a seeded random distributed load (docs/monitoring.md)."""

    spectrum: Annotated[Union[WhiteNoiseSpectrum, KaimalSpectrum],
                        Field(discriminator="type")] = Field(description="Load spectrum.")
    spatial: Literal["coherent", "independent"] = Field(default="coherent", description=(
        "coherent: one load over the span; independent: n_segments independent segments."))
    n_segments: Annotated[int, Ge(1)] = Field(default=1, description=(
        "Independent segments (spatial: independent)."))
    span: tuple[Float, Float] | None = Field(default=None, description=(
        "Loaded stretch [x0, x1], m; null = the whole deck."))

    @model_validator(mode="after")
    def _check(self) -> "Ambient":
        if self.spatial == "coherent" and self.n_segments != 1:
            raise ValueError("n_segments is for spatial: independent (a coherent load has one)")
        return self


__all__ = ["WhiteNoiseSpectrum", "KaimalSpectrum", "Ambient"]
