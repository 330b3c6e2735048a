"""The road surface: smooth, or random roughness by class or PSD value."""
from __future__ import annotations

from typing import Annotated, Literal, Union

from pydantic import Field, model_validator

from vbi_ros.physics import roughness as pr
from vbi_ros.physics.roughness import PAPER_NAME_TO_ISO
from vbi_ros.sim.scenario.fields import Float, NonNegInt, PosFloat, _Model

#: the class names of each convention, from the physics tables (their one home)
CLASS_NAMES = {"iso8608": list(pr.ISO8608_CLASSES) + list(PAPER_NAME_TO_ISO),
               "paper": list(pr.PAPER_TABLE1_CLASSES)}


class SmoothRoad(_Model):
    """A perfectly smooth deck and approach."""

    type: Literal["smooth"] = Field(description="Road kind.")


class RoughRoad(_Model):
    """Random roughness, PSD phi(n) = phi(n0)*(n/n0)^-2 for n1 <= n <= n2 (cycle/m)."""

    type: Literal["rough"] = Field(description="Road kind.")
    class_: str | None = Field(default=None, alias="class", description=(
        "Roughness class: A..H (convention iso8608; the paper's names very_good..very_poor "
        "are accepted there as B..F) or very_good, good, average, poor, very_poor (convention "
        "paper, Table 1 literally). Exactly one of class / phi_n0."))
    phi_n0: PosFloat | None = Field(default=None, description=(
        "Explicit PSD value phi(n0), m^3/cycle, at the convention's n0."))
    convention: Literal["iso8608", "paper"] = Field(default="iso8608", description=(
        "iso8608: n0 = 0.1 cycle/m, classes A-H | paper: n0 = 1/(2 pi) cycle/m, Table 1 names."))
    class_value: Literal["geometric_mean", "lower", "upper"] = Field(
        default="geometric_mean", description="Which phi(n0) of the class range (with class).")
    n1: Float = Field(default=pr.DEFAULT_N1, gt=0, description="Lower cut-off spatial frequency, cycle/m.")
    n2: Float = Field(default=pr.DEFAULT_N2, gt=0, description="Upper cut-off spatial frequency, cycle/m.")
    seed: NonNegInt | None = Field(default=None, description=(
        "Roughness seed; null = the scenario seed (sensor noise uses streams spawned from it "
        "per sensor id, independent of the road's)."))
    correlation: Float = Field(default=0.0, ge=0, le=1, description=(
        "Left/right track correlation coefficient: 0 independent tracks, 1 identical."))

    @model_validator(mode="after")
    def _check(self) -> "RoughRoad":
        if (self.class_ is None) == (self.phi_n0 is None):
            raise ValueError("give exactly one of class or phi_n0 (m^3/cycle)")
        if self.n2 <= self.n1:
            raise ValueError(f"n2 ({self.n2:g} cycle/m) must be > n1 ({self.n1:g} cycle/m)")
        if self.class_ is not None:
            allowed = CLASS_NAMES[self.convention]
            if self.class_ not in allowed:
                raise ValueError(f"class {self.class_!r} is not a class of convention {self.convention} "
                                 f"(allowed: {', '.join(allowed)})")
            letter = self.iso_letter
            if letter is not None and pr.ISO8608_CLASSES[letter][
                    pr.LEVELS.index(self.class_value)] is None:
                other = "upper" if self.class_value == "lower" else "lower"
                raise ValueError(f"ISO 8608 class {letter} has no {self.class_value} bound (use "
                                 f"geometric_mean or {other})")
        elif self.class_value != "geometric_mean":
            raise ValueError("class_value applies only with class, not with phi_n0")
        return self

    @property
    def iso_letter(self) -> str | None:
        """The ISO 8608 class letter of ``class`` (convention iso8608), else None."""
        if self.convention != "iso8608" or self.class_ is None:
            return None
        return PAPER_NAME_TO_ISO.get(self.class_, self.class_)

    def phi_and_n0(self) -> tuple[float, float]:
        """(phi(n0) in m^3/cycle, n0 in cycle/m) in this road's convention
        (:func:`vbi_ros.physics.roughness.class_gd` for a class)."""
        n0 = pr.CONVENTIONS[self.convention]
        if self.phi_n0 is not None:
            return self.phi_n0, n0
        assert self.class_ is not None   # exactly one of class, phi_n0 (checked on load)
        return pr.class_gd(self.class_, self.convention, self.class_value), n0


Road = Annotated[Union[SmoothRoad, RoughRoad], Field(discriminator="type")]
