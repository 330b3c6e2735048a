"""The deck: section pieces, supports, the FE mesh, the bridge and its cracks."""
from __future__ import annotations

import math
from typing import Annotated, Literal, Union

import numpy as np
from pydantic import Discriminator, Field, Tag, model_validator

from vbi_ros.errors import InputError
from vbi_ros.physics import beam as pb
from vbi_ros.sim.scenario.fields import (
    POSITION_TOL,
    Float,
    Int,
    PosFloat,
    Ratio,
    _Model,
    _scalar_or_list,
)


class _Piece(_Model):
    """A piece's section law is physics' (:mod:`vbi_ros.physics.beam`): these ask the physics
    piece built from the fields; ``s`` is m from the piece start."""

    def physics(self) -> pb.Piece:
        """The :mod:`vbi_ros.physics.beam` piece these fields describe."""
        raise NotImplementedError

    def height_at(self, s: float) -> float:
        """Section height, m."""
        return float(self.physics().height(s))

    def EI_at(self, s: float) -> float:
        """Bending stiffness, N m^2."""
        return float(self.physics().EI(s))

    def mass_at(self, s: float) -> float:
        """Mass per unit length, kg/m."""
        return float(self.physics().mass(s))

    def c_bottom_at(self, s: float) -> float:
        """Neutral axis to bottom fibre, m."""
        return float(self.physics().c_bottom(s))

    def total_mass(self) -> float:
        """Mass of the piece, kg."""
        return self.physics().total_mass()


class RectangularPiece(_Piece):
    """Uniform rectangular section: EI = E*b*h^3/12, mass = rho*b*h (kg/m)."""

    type: Literal["rectangular"] = Field(description="Piece kind.")
    length: Float = Field(gt=0, description="Piece length along x, m.")
    E: Float = Field(gt=0, description="Young's modulus, Pa.")
    rho: Float = Field(gt=0, description="Material density, kg/m^3.")
    b: Float = Field(gt=0, description="Section width, m.")
    h: Float = Field(gt=0, description="Section height, m.")

    def physics(self) -> pb.Piece:
        return pb.UniformPiece.rectangular(self.length, self.E, self.rho, self.b, self.h)


class DirectPiece(_Piece):
    """Uniform section given directly by its bending stiffness, mass per length and height."""

    type: Literal["direct"] = Field(description="Piece kind.")
    length: Float = Field(gt=0, description="Piece length along x, m.")
    EI: Float = Field(gt=0, description="Bending stiffness E*I, N m^2.")
    mass: Float = Field(gt=0, description="Mass per unit length, kg/m.")
    height: Float = Field(gt=0, description="Section height, m (crack flexibility and strain).")
    c_bottom: PosFloat | None = Field(
        default=None,
        description="Neutral axis to bottom fibre, m; null = height/2 (symmetric section).")

    @model_validator(mode="after")
    def _c_inside(self) -> "DirectPiece":
        try:                  # the section's rules are physics' (c_bottom within the height)
            self.physics()
        except InputError as exc:
            raise ValueError(str(exc)) from None
        return self

    def physics(self) -> pb.Piece:
        return pb.UniformPiece(self.length, self.EI, self.mass, section_height=self.height,
                               c_bot=self.c_bottom)


class HaunchPiece(_Piece):
    """Parabolic haunch, constant width: h(s) = h_start*(1 + beta*s)^2 with
    beta = (sqrt(h_end/h_start) - 1)/length, so EI = E*b*h^3/12 is proportional to
    (1 + beta*s)^6 and the mass rho*b*h to (1 + beta*s)^2 (s = m from the piece start)."""

    type: Literal["haunch"] = Field(description="Piece kind.")
    length: Float = Field(gt=0, description="Piece length along x, m.")
    E: Float = Field(gt=0, description="Young's modulus, Pa.")
    rho: Float = Field(gt=0, description="Material density, kg/m^3.")
    b: Float = Field(gt=0, description="Section width (constant), m.")
    h_start: Float = Field(gt=0, description="Section height at the piece start, m.")
    h_end: Float = Field(gt=0, description="Section height at the piece end, m.")

    @property
    def beta(self) -> float:
        """Taper parameter beta, 1/m."""
        return self.physics().beta

    def physics(self) -> pb.HaunchPiece:
        return pb.HaunchPiece(self.length, self.E, self.rho, self.b, self.h_start, self.h_end)


class TabulatedPiece(_Piece):
    """Rectangular section with height (and optionally width) tabulated at stations s (m from
    the piece start), linearly interpolated between them: EI = E*b*h^3/12, mass = rho*b*h."""

    type: Literal["tabulated"] = Field(description="Piece kind.")
    length: Float = Field(gt=0, description="Piece length along x, m.")
    E: Float = Field(gt=0, description="Young's modulus, Pa.")
    rho: Float = Field(gt=0, description="Material density, kg/m^3.")
    s: list[Float] = Field(min_length=2, description=(
        "Stations, m from the piece start: strictly increasing, first 0, last = length."))
    h: list[PosFloat] = Field(
        min_length=2, description="Section height at each station, m.")
    b: Annotated[
        Union[Annotated[PosFloat, Tag("scalar")],
              Annotated[list[PosFloat], Tag("list")]],
        Discriminator(_scalar_or_list),
    ] = Field(description="Section width, m: one value, or one per station.")

    def _table_physics(self) -> tuple:
        # the table rules are physics' (beam.tabulated_table), in this model's names; the
        # stations reach 0 and the length to POSITION_TOL (the first becomes exactly 0)
        try:
            return pb.tabulated_table(self.s, self.h, self.b, self.length, POSITION_TOL,
                                      names=("s", "h", "b"))
        except InputError as exc:
            raise ValueError(str(exc)) from None

    @model_validator(mode="after")
    def _table(self) -> "TabulatedPiece":
        self._table_physics()
        return self

    def physics(self) -> pb.Piece:
        xi, h, b = self._table_physics()
        return pb.TabulatedPiece(xi=xi, heights=h, widths=b, E=self.E, rho=self.rho)


Piece = Annotated[Union[RectangularPiece, DirectPiece, HaunchPiece, TabulatedPiece],
                  Field(discriminator="type")]


class Support(_Model):
    """A support at x: pinned (w = 0), fixed (w = 0, w' = 0) or a vertical spring."""

    x: Float = Field(ge=0, description="Support position along the bridge, m.")
    type: pb.SupportKind = Field(
        default="pinned", description="pinned | fixed | spring (vertical spring of stiffness k).")
    k: PosFloat | None = Field(default=None,
                            description="Vertical spring stiffness, N/m (type spring only).")
    k_rot: PosFloat | None = Field(default=None, description=(
        "Rotational spring stiffness, N m/rad (type spring only; null = free rotation)."))

    def physics(self) -> pb.Support:
        """The :class:`vbi_ros.physics.beam.Support` these fields describe (its rules: which
        kinds take which stiffnesses)."""
        return pb.Support(self.x, self.type, k=self.k, k_rot=self.k_rot)

    @model_validator(mode="after")
    def _k(self) -> "Support":
        try:
            self.physics()
        except InputError as exc:
            raise ValueError(str(exc)) from None
        return self


class FEMesh(_Model):
    """Finite-element mesh (modal_method fe): Hermite beam elements no longer than
    max_element_length, at least elements_per_piece per piece, and fine enough for the
    highest mode (the mesh rule is physics': vbi_ros.physics.fe)."""

    elements_per_piece: Int = Field(default=4, ge=1, description="Minimum elements per piece.")
    max_element_length: Float = Field(default=0.5, gt=0, description="Largest element length, m.")


Damping = Annotated[
    Union[Annotated[Ratio, Tag("scalar")],
          Annotated[list[Ratio], Tag("list")]],
    Discriminator(_scalar_or_list),
]


class Bridge(_Model):
    """The deck: pieces laid end to end from x = 0, supports, modal damping and modes."""

    pieces: list[Piece] = Field(min_length=1, description="Pieces from x = 0 along +x.")
    supports: list[Support] = Field(
        min_length=2, description="Supports (at least both ends, x = 0 and x = length).")
    damping: Damping = Field(default=0.0, description=(
        "Modal damping ratio (fraction of critical, 0 <= zeta < 1): one for all modes, or a "
        "list with one per mode (length n_modes)."))
    n_modes: Int = Field(default=10, ge=1, description="Number of modes kept.")
    modal_method: Literal["exact", "fe"] = Field(
        default="exact", description="exact (transfer matrix) | fe (Hermite finite elements).")
    fe: FEMesh = Field(default=FEMesh(), description="Mesh for modal_method fe.")

    @property
    def length(self) -> float:
        """Total length, m."""
        return math.fsum(p.length for p in self.pieces)

    def bounds(self) -> list[float]:
        """Piece boundaries, m: [0, x1, ..., length]."""
        out = [0.0]
        for p in self.pieces:
            out.append(out[-1] + p.length)
        return out

    def _locate(self, x: float, side: Literal["left", "right"] = "right") -> tuple[int, float]:
        b = self.bounds()
        if not -POSITION_TOL <= x <= b[-1] + POSITION_TOL:
            raise ValueError(f"x = {x:g} m is outside the bridge [0, {b[-1]:g}] m")
        i = int(np.searchsorted(b, x, side=side)) - 1
        i = min(max(i, 0), len(self.pieces) - 1)
        return i, x - b[i]

    def height(self, x: float, side: Literal["left", "right"] = "right") -> float:
        """Section height (m) at x; at a piece boundary side='left'|'right' picks the piece."""
        i, s = self._locate(x, side)
        return self.pieces[i].height_at(s)

    def EI(self, x: float) -> float:
        i, s = self._locate(x)
        return self.pieces[i].EI_at(s)

    def mass(self, x: float) -> float:
        i, s = self._locate(x)
        return self.pieces[i].mass_at(s)

    def c_bottom(self, x: float) -> float:
        i, s = self._locate(x)
        return self.pieces[i].c_bottom_at(s)

    def total_mass(self) -> float:
        """Deck mass, kg."""
        return math.fsum(p.total_mass() for p in self.pieces)

    def damping_ratios(self) -> list[float]:
        """Per-mode damping ratios (n_modes,)."""
        if isinstance(self.damping, list):
            return list(self.damping)
        return [float(self.damping)] * self.n_modes


class Crack(_Model):
    """An open crack (massless rotational spring) at x, given by its depth or directly by its
    flexibility lambda (m; rotation jump = lambda * w'' at the crack)."""

    x: Float = Field(description="Crack position, m (strictly inside the bridge).")
    depth: PosFloat | None = Field(default=None, description=(
        "Crack depth from the bottom fibre, m (< section height): lambda = 5.346*h*f(depth/h)."))
    flexibility: PosFloat | None = Field(default=None,
                                      description="Rotational-spring flexibility lambda, m.")

    @model_validator(mode="after")
    def _one(self) -> "Crack":
        if (self.depth is None) == (self.flexibility is None):
            raise ValueError("give exactly one of depth (m) or flexibility (m)")
        return self
