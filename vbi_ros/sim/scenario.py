"""Scenario files: one YAML file describes a whole run (bridge, cracks, vehicles, road, solver,
sensors, output). This module only *describes and validates*; the simulation builder turns a
validated :class:`Scenario` into physics objects.

Units are SI everywhere (m, s, kg, N, Pa, rad, Hz); axes REP 103: x along the bridge from its
left end, y to the left of +x, z up. Every field's unit is in its description (and so in the
JSON Schema, ``msg_schemas/scenario.schema.json``).

Public API::

    load_scenario(name_or_path=None, overrides=()) -> Scenario   # preset name or YAML path
    scenario_from_dict(data, overrides=(), source="<dict>") -> Scenario
    list_presets() -> list[str];  preset_text(name) -> str
    Scenario.to_yaml() / .resolved_dict() / .derived() / .warnings()
    scenario_hash(scenario) -> str          # sha256 of the canonical resolved content
    format_errors(ValidationError) -> list[str]   # "vehicles[0].speed: must be > 0, got -3"
    parse_override("a.b.0=v") / apply_overrides(data, overrides)
    dt_warning(dt, omega_max, beta=0.25, gamma=0.5) -> str | None
    newmark_period_error(omega_dt, beta=0.25, gamma=0.5) -> float
    json_schema() -> dict;  json_schema_text() -> str;  write_json_schema(path=None) -> Path

Bad input raises :class:`ScenarioError` (a :class:`~vbi_ros.errors.ConfigError`) whose
``problems`` hold one line per problem.
"""
from __future__ import annotations

import copy
import difflib
import hashlib
import json
import math
import os
import typing
from pathlib import Path
from typing import Annotated, Any, Iterable, Literal, Union

import numpy as np
import yaml
from annotated_types import Ge, Gt, Lt
from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Discriminator,
    Field,
    StringConstraints,
    Tag,
    ValidationError,
    model_validator,
)
from pydantic_core import InitErrorDetails, PydanticCustomError

from vbi_ros import _files, _yaml
from vbi_ros.errors import ConfigError

#: positions closer than this (m) are "the same place" (crack on a support, duplicate cracks);
#: far below any physical crack width (the paper's cracks are 0.2 mm wide)
POSITION_TOL = 1e-6
#: the Dimarogonas polynomial fit of the crack compliance is valid for depth/height <= 0.6
CRACK_DEPTH_WARN_RATIO = 0.6
#: shallower cracks (depth / section height) are refused: below it a crack changes the
#: frequencies by < ~1e-8 (nothing a monitoring system could see) while its rotational
#: spring, EI / lambda, is so stiff that the exact method's dynamic stiffness loses its
#: conditioning (depth/h = 5e-7 fails, 5e-6 already costs 2e-6 of the first frequency)
CRACK_DEPTH_MIN_RATIO = 1e-4
#: the same bound as a flexibility: lambda = 5.346 h f(1e-4) (f(z) ~ 1.862 z^2) ~ 1e-7 h
CRACK_FLEX_MIN_RATIO = 1e-7
#: deepest section accepted, as a fraction of the bridge length (Euler-Bernoulli theory
#: needs a slender beam; the paper's decks have 1/27 to 1/12)
MAX_DEPTH_RATIO = 0.25
#: largest ratio of the deepest to the shallowest section of a bridge (the paper's: 2.25)
MAX_HEIGHT_VARIATION = 100.0
#: largest decimation (solver rate / sensor rate): the elliptic anti-alias filter keeps its
#: unit DC gain to 1e-12 up to 1e4 and loses it (3e-7) by 1e5
MAX_DECIMATION = 10_000
#: solver rate 1/dt above which a time step is refused (1 ns; the stamps are integer ns)
MAX_SOLVER_RATE = 1e9
#: relative period elongation of the highest mode kept above which dt_warning warns (1 %)
PERIOD_ERROR_WARN = 0.01
DEFAULT_PRESET = "default"
SCHEMA_ID = "https://github.com/vbi-ros/vbi_ros/msg_schemas/scenario.schema.json"


class ScenarioError(ConfigError):
    """An invalid scenario; ``problems`` holds one line per problem."""

    def __init__(self, source: str, problems: list[str]):
        self.source = source
        self.problems = list(problems)
        super().__init__(f"invalid scenario {source}: " + "; ".join(self.problems))


# ---------------------------------------------------------------------------------------------
# field types


def _no_bool(v: Any) -> Any:
    if isinstance(v, bool):
        raise PydanticCustomError("number_type", "must be a number, got {got}", {"got": v})
    return v


Float = Annotated[float, BeforeValidator(_no_bool)]
Int = Annotated[int, BeforeValidator(_no_bool)]
# constraints must come before the BeforeValidator for the JSON Schema to use them
PosFloat = Annotated[float, Gt(0), BeforeValidator(_no_bool)]
NonNegFloat = Annotated[float, Ge(0), BeforeValidator(_no_bool)]
NonNegInt = Annotated[int, Ge(0), BeforeValidator(_no_bool)]
Ratio = Annotated[float, Ge(0), Lt(1), BeforeValidator(_no_bool)]
Id = Annotated[str, StringConstraints(pattern=r"^[A-Za-z][A-Za-z0-9_]*$", max_length=64)]


def _scalar_or_list(v: Any) -> str:
    return "list" if isinstance(v, (list, tuple)) else "scalar"


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, populate_by_name=True,
                              use_attribute_docstrings=False)


# ---------------------------------------------------------------------------------------------
# bridge


class RectangularPiece(_Model):
    """Uniform rectangular section: EI = E*b*h^3/12, mass = rho*b*h (kg/m)."""

    type: Literal["rectangular"] = Field(description="Piece kind.")
    length: Float = Field(gt=0, description="Piece length along x, m.")
    E: Float = Field(gt=0, description="Young's modulus, Pa.")
    rho: Float = Field(gt=0, description="Material density, kg/m^3.")
    b: Float = Field(gt=0, description="Section width, m.")
    h: Float = Field(gt=0, description="Section height, m.")

    def height_at(self, s: float) -> float:
        """Section height (m) at s (m from the piece start)."""
        return self.h

    def width_at(self, s: float) -> float:
        return self.b

    def EI_at(self, s: float) -> float:
        """Bending stiffness, N m^2."""
        return self.E * self.b * self.h**3 / 12.0

    def mass_at(self, s: float) -> float:
        """Mass per unit length, kg/m."""
        return self.rho * self.b * self.h

    def c_bottom_at(self, s: float) -> float:
        """Neutral axis to bottom fibre, m."""
        return self.h / 2.0

    def total_mass(self) -> float:
        """Mass of the piece, kg."""
        return self.mass_at(0.0) * self.length


class DirectPiece(_Model):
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
        if self.c_bottom is not None and self.c_bottom > self.height:
            raise ValueError(f"c_bottom {self.c_bottom:g} m must be <= height {self.height:g} m")
        return self

    def height_at(self, s: float) -> float:
        return self.height

    def width_at(self, s: float) -> float | None:
        return None

    def EI_at(self, s: float) -> float:
        return self.EI

    def mass_at(self, s: float) -> float:
        return self.mass

    def c_bottom_at(self, s: float) -> float:
        return self.height / 2.0 if self.c_bottom is None else self.c_bottom

    def total_mass(self) -> float:
        return self.mass * self.length


class HaunchPiece(_Model):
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
        return (math.sqrt(self.h_end / self.h_start) - 1.0) / self.length

    def height_at(self, s: float) -> float:
        return self.h_start * (1.0 + self.beta * s) ** 2

    def width_at(self, s: float) -> float:
        return self.b

    def EI_at(self, s: float) -> float:
        return self.E * self.b * self.height_at(s) ** 3 / 12.0

    def mass_at(self, s: float) -> float:
        return self.rho * self.b * self.height_at(s)

    def c_bottom_at(self, s: float) -> float:
        return self.height_at(s) / 2.0

    def total_mass(self) -> float:
        # integral of h_start (1 + beta s)^2 over [0, length], closed form
        L, be = self.length, self.beta
        return self.rho * self.b * self.h_start * (L + be * L**2 + be**2 * L**3 / 3.0)


class TabulatedPiece(_Model):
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

    @model_validator(mode="after")
    def _table(self) -> "TabulatedPiece":
        s = self.s
        if len(self.h) != len(s):
            raise ValueError(f"h has {len(self.h)} values, s has {len(s)}: need one per station")
        if isinstance(self.b, list) and len(self.b) != len(s):
            raise ValueError(f"b has {len(self.b)} values, s has {len(s)}: need 1 or one per station")
        if abs(s[0]) > POSITION_TOL or abs(s[-1] - self.length) > POSITION_TOL:
            raise ValueError(f"s must run from 0 to length {self.length:g} m, got {s[0]:g}..{s[-1]:g}")
        if any(b <= a for a, b in zip(s, s[1:])):
            raise ValueError("s must be strictly increasing")
        return self

    def height_at(self, s: float) -> float:
        return float(np.interp(s, self.s, self.h))

    def width_at(self, s: float) -> float:
        return float(self.b) if not isinstance(self.b, list) else float(np.interp(s, self.s, self.b))

    def EI_at(self, s: float) -> float:
        return self.E * self.width_at(s) * self.height_at(s) ** 3 / 12.0

    def mass_at(self, s: float) -> float:
        return self.rho * self.width_at(s) * self.height_at(s)

    def c_bottom_at(self, s: float) -> float:
        return self.height_at(s) / 2.0

    def total_mass(self) -> float:
        # b*h is quadratic on each segment (product of two linear functions): Simpson is exact
        s = np.asarray(self.s)
        mid = 0.5 * (s[1:] + s[:-1])
        f = np.array([self.mass_at(v) for v in s])
        fm = np.array([self.mass_at(v) for v in mid])
        return float(np.sum(np.diff(s) / 6.0 * (f[:-1] + 4.0 * fm + f[1:])))


Piece = Annotated[Union[RectangularPiece, DirectPiece, HaunchPiece, TabulatedPiece],
                  Field(discriminator="type")]


class Support(_Model):
    """A support at x: pinned (w = 0), fixed (w = 0, w' = 0) or a vertical spring."""

    x: Float = Field(ge=0, description="Support position along the bridge, m.")
    type: Literal["pinned", "fixed", "spring"] = Field(
        default="pinned", description="pinned | fixed | spring (vertical spring of stiffness k).")
    k: PosFloat | None = Field(default=None,
                            description="Vertical spring stiffness, N/m (type spring only).")
    k_rot: PosFloat | None = Field(default=None, description=(
        "Rotational spring stiffness, N m/rad (type spring only; null = free rotation)."))

    @model_validator(mode="after")
    def _k(self) -> "Support":
        if self.type == "spring" and self.k is None:
            raise ValueError("a spring support needs k (vertical stiffness, N/m, > 0)")
        if self.type != "spring" and (self.k is not None or self.k_rot is not None):
            raise ValueError(f"k and k_rot apply only to type spring, not {self.type}")
        return self


class FEMesh(_Model):
    """Finite-element mesh (modal_method fe): each piece gets
    max(elements_per_piece, ceil(length/max_element_length)) Hermite beam elements."""

    elements_per_piece: Int = Field(default=4, ge=1, description="Minimum elements per piece.")
    max_element_length: Float = Field(default=0.5, gt=0, description="Largest element length, m.")

    def elements(self, length: float) -> int:
        """Number of elements for a piece of this length (m)."""
        return max(self.elements_per_piece, math.ceil(length / self.max_element_length - 1e-9))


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

    def _locate(self, x: float, side: str = "right") -> tuple[int, float]:
        b = self.bounds()
        if not -POSITION_TOL <= x <= b[-1] + POSITION_TOL:
            raise ValueError(f"x = {x:g} m is outside the bridge [0, {b[-1]:g}] m")
        i = int(np.searchsorted(b, x, side=side)) - 1
        i = min(max(i, 0), len(self.pieces) - 1)
        return i, x - b[i]

    def height(self, x: float, side: str = "right") -> float:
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


# ---------------------------------------------------------------------------------------------
# vehicles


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


# ---------------------------------------------------------------------------------------------
# road

#: ISO 8608 (n0 = 0.1 cycle/m, waviness 2): geometric-mean Gd(n0), m^3/cycle; bounds are /2, x2
ISO8608_MEAN = {c: 16e-6 * 4.0**i for i, c in enumerate("ABCDEFGH")}
#: the paper's Table 1 (n0 = 1/(2 pi) cycle/m): (lower, upper) phi(n0), m^3/cycle
PAPER_TABLE1 = {"very_good": (2e-6, 8e-6), "good": (8e-6, 32e-6), "average": (32e-6, 128e-6),
                "poor": (128e-6, 512e-6), "very_poor": (512e-6, 2048e-6)}
#: under iso8608 the paper's names are the ISO classes they equal (Table 1 = Gd(Omega0))
PAPER_NAME_TO_ISO = {"very_good": "B", "good": "C", "average": "D", "poor": "E", "very_poor": "F"}
N0 = {"iso8608": 0.1, "paper": 1.0 / (2.0 * math.pi)}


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
    n1: Float = Field(default=0.01, gt=0, description="Lower cut-off spatial frequency, cycle/m.")
    n2: Float = Field(default=3.0, gt=0, description="Upper cut-off spatial frequency, cycle/m.")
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
            allowed = list(ISO8608_MEAN) + list(PAPER_NAME_TO_ISO) \
                if self.convention == "iso8608" else list(PAPER_TABLE1)
            if self.class_ not in allowed:
                raise ValueError(f"class {self.class_!r} is not a class of convention {self.convention} "
                                 f"(allowed: {', '.join(allowed)})")
            if self.convention == "iso8608":
                if self.iso_letter == "A" and self.class_value == "lower":
                    raise ValueError("ISO 8608 class A has no lower bound (use geometric_mean or upper)")
                if self.iso_letter == "H" and self.class_value == "upper":
                    raise ValueError("ISO 8608 class H has no upper bound (use geometric_mean or lower)")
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
        """(phi(n0) in m^3/cycle, n0 in cycle/m) in this road's convention."""
        n0 = N0[self.convention]
        if self.phi_n0 is not None:
            return self.phi_n0, n0
        if self.convention == "iso8608":
            mean = ISO8608_MEAN[self.iso_letter]
            lo, hi = mean / 2.0, mean * 2.0
        else:
            lo, hi = PAPER_TABLE1[self.class_]
            mean = math.sqrt(lo * hi)
        return {"geometric_mean": mean, "lower": lo, "upper": hi}[self.class_value], n0


Road = Annotated[Union[SmoothRoad, RoughRoad], Field(discriminator="type")]


# ---------------------------------------------------------------------------------------------
# solver and output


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


# ---------------------------------------------------------------------------------------------
# sensors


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
        return self.rms if self.rms is not None else self.density * math.sqrt(rate / 2.0)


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
    unit: typing.ClassVar[str] = ""


class _BridgeSensor(_SensorBase):
    x: Float = Field(description="Position along the bridge, m (0 <= x <= length).")
    y: Float = Field(default=0.0, description="Lateral position, m (plots/markers only).")


class Accelerometer(_BridgeSensor):
    """Vertical deck acceleration at x, m/s^2 (z up, gravity excluded)."""

    type: Literal["accelerometer"] = Field(description="Sensor kind.")
    unit: typing.ClassVar[str] = "m/s^2"


class StrainGauge(_BridgeSensor):
    """Longitudinal bending strain at the bottom fibre at x, m/m (tension +)."""

    type: Literal["strain_gauge"] = Field(description="Sensor kind.")
    unit: typing.ClassVar[str] = "m/m"


class DisplacementSensor(_BridgeSensor):
    """Vertical deflection at x, m (up +)."""

    type: Literal["displacement"] = Field(description="Sensor kind.")
    unit: typing.ClassVar[str] = "m"


class _VehicleSensor(_SensorBase):
    vehicle: Id = Field(description="Id of the vehicle carrying the sensor.")


class BodyAccelerometer(_VehicleSensor):
    """Vertical acceleration of the vehicle body at a point, m/s^2 (bounce + pitch/roll terms,
    z up, gravity excluded). sdof or truck7dof."""

    type: Literal["body_accelerometer"] = Field(description="Sensor kind.")
    dx: Float = Field(default=0.0, description="Point ahead of the body centre (travel dir.), m.")
    dy: Float = Field(default=0.0, description="Point left of the body centre, m.")
    unit: typing.ClassVar[str] = "m/s^2"


class AxleAccelerometer(_VehicleSensor):
    """Vertical acceleration of an axle's centre, m/s^2 (truck7dof)."""

    type: Literal["axle_accelerometer"] = Field(description="Sensor kind.")
    axle: Int = Field(ge=0, description="Axle index: 0 front, 1 rear.")
    unit: typing.ClassVar[str] = "m/s^2"


class ContactForce(_VehicleSensor):
    """Tyre contact forces of every wheel of the vehicle, N (compression +)."""

    type: Literal["contact_force"] = Field(description="Sensor kind.")
    unit: typing.ClassVar[str] = "N"


class Odometry(_VehicleSensor):
    """Vehicle position along x, velocity, body bounce/pitch/roll (noise applies per channel in
    that channel's SI unit: m, m/s, rad, rad/s)."""

    type: Literal["odometry"] = Field(description="Sensor kind.")
    unit: typing.ClassVar[str] = "m, m/s, rad"


Sensor = Annotated[Union[Accelerometer, StrainGauge, DisplacementSensor, BodyAccelerometer,
                         AxleAccelerometer, ContactForce, Odometry],
                   Field(discriminator="type")]
BRIDGE_SENSORS = (Accelerometer, StrainGauge, DisplacementSensor)


# ---------------------------------------------------------------------------------------------
# the scenario


def _semantic(loc: tuple, msg: str, value: Any = None) -> InitErrorDetails:
    return InitErrorDetails(type=PydanticCustomError("semantic", "{msg}", {"msg": msg}),
                            loc=loc, input=value)


def _divides(rate: float, solver_rate: float) -> int | None:
    """Decimation factor if rate divides solver_rate (to 1e-9 relative), else None."""
    q = solver_rate / rate if rate > 0 else math.inf
    if not math.isfinite(q):  # a rate of 5e-324 Hz, or a solver rate that overflowed
        return None
    k = round(q)
    return k if k >= 1 and abs(q - k) <= 1e-9 * q else None


class Scenario(_Model):
    """One simulation run. SI units; x along the bridge from its left end, z up."""

    version: Literal[1] = Field(default=1, description="Scenario format version.")
    name: str = Field(default="", description="Short name.")
    description: str = Field(default="", description="Free text.")
    seed: Int = Field(default=0, ge=0, description=(
        "Base seed: sensor-noise and (unless road.seed is set) roughness seeds derive from it."))
    bridge: Bridge = Field(description="The deck.")
    cracks: list[Crack] = Field(default=[], description="Cracks (none = intact).")
    crack_variant: Literal["paper", "common"] = Field(default="paper", description=(
        "Dimarogonas polynomial f for crack depths: paper (1.862 ... -126, as the paper prints "
        "it) | common (1.8624 ... -126.9, the form most often reproduced)."))
    vehicles: list[Vehicle] = Field(default=[], description="Vehicles.")
    road: Road = Field(default=SmoothRoad(type="smooth"),
                       description="Road surface (deck and approaches).")
    solver: Solver = Field(default=Solver(), description="Time stepping.")
    sensors: list[Sensor] = Field(default=[], description="Sensors.")
    output: Output = Field(default=Output(), description="Rates and epoch.")

    @model_validator(mode="after")
    def _cross_checks(self) -> "Scenario":
        errs: list[InitErrorDetails] = []
        br = self.bridge
        L = br.length
        tol = POSITION_TOL
        bounds = br.bounds()
        # slenderness: an Euler-Bernoulli deck is long compared with its depth, and its
        # depth varies within bounds (a 1e-11 m section would need a mesh of 1e11 elements)
        heights = []
        for i, p in enumerate(br.pieces):
            hs = [p.h] if isinstance(p, RectangularPiece) else [p.h_start, p.h_end] \
                if isinstance(p, HaunchPiece) else list(p.h) if isinstance(p, TabulatedPiece) \
                else [p.height] if getattr(p, "height", None) is not None else []
            heights += [(h, i) for h in hs]
            if hs and max(hs) > MAX_DEPTH_RATIO * L:
                errs.append(_semantic(("bridge", "pieces", i), f"section height {max(hs):g} m "
                                      f"is more than {MAX_DEPTH_RATIO:g} of the bridge length "
                                      f"{L:g} m: not a slender (Euler-Bernoulli) beam"))
        if heights:
            (hmin, imin), (hmax, _) = min(heights), max(heights)
            if hmin * MAX_HEIGHT_VARIATION < hmax:
                errs.append(_semantic(("bridge", "pieces", imin), f"section height {hmin:g} m "
                                      f"is less than 1/{MAX_HEIGHT_VARIATION:g} of the deepest "
                                      f"section ({hmax:g} m)"))
        # supports
        xs = [s.x for s in br.supports]
        for i, s in enumerate(br.supports):
            if s.x > L + tol:
                errs.append(_semantic(("bridge", "supports", i, "x"),
                                      f"{s.x:g} m is beyond the bridge end (length {L:g} m)", s.x))
            for j in range(i):
                if abs(xs[j] - s.x) <= tol:
                    errs.append(_semantic(("bridge", "supports", i, "x"),
                                          f"{s.x:g} m duplicates supports[{j}]", s.x))
        for end in (0.0, L):
            if not any(abs(x - end) <= tol for x in xs):
                errs.append(_semantic(("bridge", "supports"),
                                      f"no support at the end x = {end:g} m (both ends need one)"))
        if br.modal_method == "exact":
            for i, p in enumerate(br.pieces):
                if isinstance(p, TabulatedPiece):
                    errs.append(_semantic(("bridge", "modal_method"), f"exact cannot handle the "
                                          f"tabulated pieces[{i}]; use fe", "exact"))
                    break
        if isinstance(br.damping, list) and len(br.damping) != br.n_modes:
            errs.append(_semantic(("bridge", "damping"),
                                  f"has {len(br.damping)} values, need n_modes = {br.n_modes} "
                                  "(or one scalar)"))
        # cracks
        for i, c in enumerate(self.cracks):
            loc = ("cracks", i)
            if not tol < c.x < L - tol:
                errs.append(_semantic(loc + ("x",), f"{c.x:g} m is not inside the bridge "
                                      f"(0 < x < {L:g} m)", c.x))
                continue
            for j, s in enumerate(br.supports):
                if abs(s.x - c.x) <= tol:
                    errs.append(_semantic(loc + ("x",), f"{c.x:g} m is on supports[{j}]; move "
                                          "the crack off the support", c.x))
            for j in range(i):
                if abs(self.cracks[j].x - c.x) <= tol:
                    errs.append(_semantic(loc + ("x",), f"{c.x:g} m duplicates cracks[{j}]", c.x))
            hl, hr = br.height(c.x, "left"), br.height(c.x, "right")
            if any(abs(b - c.x) <= tol for b in bounds) and abs(hl - hr) > 1e-9 * max(hl, hr):
                errs.append(_semantic(loc + ("x",), f"{c.x:g} m is on a section change "
                                      f"(height {hl:g} / {hr:g} m): crack depth ratio ambiguous",
                                      c.x))
            elif c.depth is not None and c.depth >= hl:
                errs.append(_semantic(loc + ("depth",), f"{c.depth:g} m must be < the section "
                                      f"height {hl:g} m at x = {c.x:g} m", c.depth))
            elif c.depth is not None and c.depth < CRACK_DEPTH_MIN_RATIO * hl:
                errs.append(_semantic(loc + ("depth",), f"{c.depth:g} m is too shallow to "
                                      f"model: below {CRACK_DEPTH_MIN_RATIO:g} of the section "
                                      f"height {hl:g} m the crack changes no frequency "
                                      "measurably and its spring is numerically rigid; remove "
                                      f"it or give depth >= {CRACK_DEPTH_MIN_RATIO * hl:.3g} m",
                                      c.depth))
            elif c.flexibility is not None and c.flexibility < CRACK_FLEX_MIN_RATIO * hl:
                errs.append(_semantic(loc + ("flexibility",), f"{c.flexibility:g} m is too "
                                      f"small to model (below {CRACK_FLEX_MIN_RATIO:g} of the "
                                      f"section height {hl:g} m: numerically rigid); remove "
                                      f"the crack or give >= {CRACK_FLEX_MIN_RATIO * hl:.3g} m",
                                      c.flexibility))
        # vehicles
        ids = [v.id for v in self.vehicles]
        for i, v in enumerate(self.vehicles):
            if v.id in ids[:i]:
                errs.append(_semantic(("vehicles", i, "id"), f"duplicate vehicle id {v.id!r}", v.id))
        vmap = {v.id: v for v in self.vehicles}
        # solver / output rates
        rate = 1.0 / self.solver.dt
        if not math.isfinite(rate) or rate > MAX_SOLVER_RATE:
            errs.append(_semantic(("solver", "dt"), f"{self.solver.dt:g} s is too small (the "
                                  f"solver rate 1/dt must be <= {MAX_SOLVER_RATE:g} Hz)",
                                  self.solver.dt))
            raise ValidationError.from_exception_data("Scenario", errs)
        if isinstance(self.solver.duration, AfterLastVehicle) and not self.vehicles:
            errs.append(_semantic(("solver", "duration"),
                                  "after_last_vehicle needs at least one vehicle; give seconds"))
        for key in ("clock_rate", "marker_rate"):
            r = getattr(self.output, key)
            if _divides(r, rate) is None:
                errs.append(_semantic(("output", key), f"{r:g} Hz must divide the solver rate "
                                      f"1/dt = {rate:g} Hz", r))
        # sensors
        sids = [s.id for s in self.sensors]
        for i, s in enumerate(self.sensors):
            loc = ("sensors", i)
            if s.id in sids[:i]:
                errs.append(_semantic(loc + ("id",), f"duplicate sensor id {s.id!r}", s.id))
            k = _divides(s.rate, rate)
            if k is None:
                errs.append(_semantic(loc + ("rate",), f"{s.rate:g} Hz must divide the solver "
                                      f"rate 1/dt = {rate:g} Hz (an integer decimation)", s.rate))
            elif k > MAX_DECIMATION:
                errs.append(_semantic(loc + ("rate",), f"{s.rate:g} Hz is below 1/"
                                      f"{MAX_DECIMATION:g} of the solver rate {rate:g} Hz (the "
                                      "anti-alias filter cannot be built that narrow); allowed "
                                      f">= {rate / MAX_DECIMATION:g} Hz", s.rate))
            if isinstance(s, BRIDGE_SENSORS):
                if not -tol <= s.x <= L + tol:
                    errs.append(_semantic(loc + ("x",), f"{s.x:g} m is outside the bridge "
                                          f"(0 <= x <= {L:g} m)", s.x))
            else:
                v = vmap.get(s.vehicle)
                if v is None:
                    errs.append(_semantic(loc + ("vehicle",), f"no vehicle with id {s.vehicle!r} "
                                          f"(vehicles: {', '.join(ids) or 'none'})", s.vehicle))
                elif isinstance(s, BodyAccelerometer) and not v.has_body:
                    errs.append(_semantic(loc + ("vehicle",), f"vehicle {v.id!r} ({v.type}) has "
                                          "no body; body_accelerometer needs sdof or truck7dof",
                                          s.vehicle))
                elif isinstance(s, AxleAccelerometer) and s.axle >= v.n_axles:
                    errs.append(_semantic(loc + ("axle",), f"vehicle {v.id!r} ({v.type}) has "
                                          f"{v.n_axles} axle(s); axle must be < {v.n_axles}",
                                          s.axle))
        if errs:
            raise ValidationError.from_exception_data("Scenario", errs)
        return self

    # -- derived values ---------------------------------------------------------------------

    @property
    def solver_rate(self) -> float:
        """1/dt, Hz."""
        return 1.0 / self.solver.dt

    @property
    def duration_s(self) -> float:
        """Simulated time, s (after_last_vehicle resolved)."""
        d = self.solver.duration
        if isinstance(d, AfterLastVehicle):
            L = self.bridge.length
            return max(v.exit_time(L) for v in self.vehicles) + d.after_last_vehicle
        return float(d)

    @property
    def n_steps(self) -> int:
        """Number of solver steps covering duration_s."""
        return math.ceil(self.duration_s / self.solver.dt - 1e-9)

    def decimation(self, sensor_or_rate) -> int:
        """Solver steps per output sample of a sensor (or a rate, Hz)."""
        r = sensor_or_rate if isinstance(sensor_or_rate, (int, float)) else sensor_or_rate.rate
        k = _divides(float(r), self.solver_rate)
        if k is None:
            raise ValueError(f"rate {r:g} Hz does not divide the solver rate {self.solver_rate:g} Hz")
        return k

    def road_seed(self) -> int:
        """Roughness seed: road.seed, or the base seed (the road draws from
        ``SeedSequence(seed)``; sensor noise from per-id spawned streams, so they are independent)."""
        if isinstance(self.road, RoughRoad) and self.road.seed is not None:
            return self.road.seed
        return self.seed

    def sensor_seed(self, sensor_id: str):
        """Noise seed (``numpy.random.SeedSequence``) of a sensor: base seed + sensor id only
        (:func:`vbi_ros.sim.sensors.sensor_seed`)."""
        from vbi_ros.sim.sensors import sensor_seed

        return sensor_seed(self.seed, sensor_id)

    def derived(self) -> dict:
        """Values derived from the scenario (for the ground truth): JSON-serialisable."""
        L = self.bridge.length
        return {
            "bridge_length": L,
            "bridge_mass": self.bridge.total_mass(),
            "solver_rate": self.solver_rate,
            "duration": self.duration_s,
            "n_steps": self.n_steps,
            "road_seed": self.road_seed(),
            "vehicles": {v.id: {"start_x": v.start_x(L), "deck_entry_time": v.deck_entry_time(),
                                "exit_time": v.exit_time(L)} for v in self.vehicles},
            "sensors": {s.id: {"decimation": self.decimation(s)} for s in self.sensors},
        }

    def resolved_dict(self) -> dict:
        """The full scenario with every default filled in (JSON types; loads back unchanged)."""
        return _type_first(self.model_dump(mode="json", by_alias=True))

    def to_yaml(self) -> str:
        """The resolved scenario as YAML (comments dropped)."""
        head = f"# resolved scenario {self.name!r} (all defaults filled in)\n"
        return head + yaml.dump(self.resolved_dict(), Dumper=_FlowListDumper, sort_keys=False,
                                allow_unicode=True)

    def warnings(self) -> list[str]:
        """Suspicious but legal values, one line each (see also :func:`dt_warning`)."""
        out: list[str] = []
        br = self.bridge
        for i, c in enumerate(self.cracks):
            if c.depth is not None:
                h = br.height(c.x)
                if c.depth > CRACK_DEPTH_WARN_RATIO * h:
                    out.append(f"cracks[{i}].depth: {c.depth:g} m is {100 * c.depth / h:.0f} % of "
                               f"the section height {h:g} m (> 60 %: beyond the range the "
                               "Dimarogonas compliance fit was made for)")
        s = self.solver
        if s.beta < (s.gamma + 0.5) ** 2 / 4.0:
            crit = _newmark_critical(s.beta, s.gamma)
            out.append(f"solver.beta: Newmark beta={s.beta:g}, gamma={s.gamma:g} is only "
                       f"conditionally stable (needs omega_max*dt < {crit:.4g})")
        rigid = [sp.x for sp in br.supports if sp.type != "spring"]
        for i, sn in enumerate(self.sensors):
            if not sn.anti_alias and self.decimation(sn) > 1:
                out.append(f"sensors[{i}].anti_alias: off while decimating {self.decimation(sn)}:1 "
                           "(content above rate/2 aliases)")
            if isinstance(sn, (Accelerometer, DisplacementSensor)) and any(
                    abs(sn.x - x) <= POSITION_TOL for x in rigid):
                out.append(f"sensors[{i}].x: {sn.x:g} m is on a rigid support (reads zero)")
        if self.vehicles and not isinstance(s.duration, AfterLastVehicle):
            L = br.length
            for i, v in enumerate(self.vehicles):
                if v.deck_entry_time() >= self.duration_s:
                    out.append(f"vehicles[{i}]: reaches the deck at {v.deck_entry_time():g} s, "
                               f"after the run ends ({self.duration_s:g} s)")
                elif v.exit_time(L) > self.duration_s:
                    out.append(f"vehicles[{i}]: still on the deck when the run ends "
                               f"({self.duration_s:g} s; it leaves at {v.exit_time(L):.4g} s)")
        return out


# ---------------------------------------------------------------------------------------------
# seeds, hash, numerics


def _type_first(d: Any) -> Any:
    """Recursively put a mapping's 'type' key first (readability only)."""
    if isinstance(d, list):
        return [_type_first(v) for v in d]
    if isinstance(d, dict):
        out = {"type": d["type"]} if "type" in d else {}
        out.update((k, _type_first(v)) for k, v in d.items() if k != "type")
        return out
    return d


def scenario_hash(scenario: Scenario) -> str:
    """sha256 (hex) of the canonical JSON of the resolved scenario: independent of key order,
    comments, and whether defaults were written out."""
    text = json.dumps(scenario.resolved_dict(), sort_keys=True, separators=(",", ":"),
                      allow_nan=False)
    return hashlib.sha256(text.encode()).hexdigest()


def _amplification(omega_dt: float, beta: float, gamma: float) -> np.ndarray:
    # undamped Newmark on u'' + w^2 u = 0, state (u, dt*v), W = w*dt:
    # u1 (1 + b W^2) = (1 - (1/2 - b) W^2) u0 + V0;  V1 = V0 - W^2 ((1 - g) u0 + g u1)
    W2 = omega_dt**2
    a11 = (1.0 - (0.5 - beta) * W2) / (1.0 + beta * W2)
    a12 = 1.0 / (1.0 + beta * W2)
    return np.array([[a11, a12],
                     [-W2 * (1.0 - gamma) - gamma * W2 * a11, 1.0 - gamma * W2 * a12]])


def newmark_period_error(omega_dt: float, beta: float = 0.25, gamma: float = 0.5) -> float:
    """Relative period error T_numerical/T - 1 of undamped Newmark(beta, gamma) at omega*dt
    (from the amplification matrix; > 0 elongation, < 0 shortening); inf if the step is
    unstable or non-oscillatory."""
    if not (math.isfinite(omega_dt) and omega_dt >= 0):
        raise ValueError(f"omega*dt must be finite and >= 0, got {omega_dt}")
    if omega_dt == 0:
        return 0.0
    lam = np.linalg.eigvals(_amplification(omega_dt, beta, gamma))
    if np.max(np.abs(lam)) > 1.0 + 1e-12 or abs(lam[0].imag) < 1e-300:
        return math.inf
    return omega_dt / abs(np.angle(lam[0])) - 1.0


def _newmark_critical(beta: float, gamma: float) -> float:
    """Stability limit of omega*dt for undamped Newmark (inf if unconditionally stable)."""
    d = gamma / 2.0 - beta
    if beta >= (gamma + 0.5) ** 2 / 4.0 or d <= 0:
        return math.inf
    return 1.0 / math.sqrt(d)


def dt_warning(dt: float, omega_max: float, beta: float = 0.25, gamma: float = 0.5,
               max_period_error: float = PERIOD_ERROR_WARN) -> str | None:
    """A warning if dt (s) is too coarse for the highest mode kept (omega_max, rad/s): the
    Newmark step is unstable, or the mode's period error exceeds max_period_error (1 %:
    omega*dt > 0.3478, fewer than ~18 steps per period, for average acceleration). None if fine."""
    if not (math.isfinite(dt) and dt > 0):
        raise ValueError(f"dt must be finite and > 0 s, got {dt}")
    if not (math.isfinite(omega_max) and omega_max >= 0):
        raise ValueError(f"omega_max must be finite and >= 0 rad/s, got {omega_max}")
    W = omega_max * dt
    err = newmark_period_error(W, beta, gamma)
    if abs(err) <= max_period_error:
        return None
    from scipy.optimize import brentq

    hi = min(W, 0.999 * _newmark_critical(beta, gamma))
    w_ok = brentq(lambda w: abs(newmark_period_error(w, beta, gamma)) - max_period_error, 1e-3, hi,
                  xtol=1e-12)
    dt_ok = w_ok / omega_max
    if not math.isfinite(err):
        return (f"solver.dt: {dt:g} s is unstable for the highest mode kept (omega = "
                f"{omega_max:.4g} rad/s, omega*dt = {W:.3g}); use dt <= {dt_ok:.3g} s or fewer modes")
    return (f"solver.dt: {dt:g} s is coarse for the highest mode kept (omega = {omega_max:.4g} "
            f"rad/s, {omega_max / (2 * math.pi):.4g} Hz): Newmark period error "
            f"{100 * abs(err):.2g} % > {100 * max_period_error:g} %; use dt <= {dt_ok:.3g} s "
            "or fewer modes")


# ---------------------------------------------------------------------------------------------
# YAML


class _FlowListDumper(yaml.SafeDumper):
    pass


def _repr_list(dumper: yaml.SafeDumper, data: list):
    flow = all(not isinstance(v, (dict, list)) for v in data) and len(data) > 0
    return dumper.represent_sequence("tag:yaml.org,2002:seq", data, flow_style=flow)


_FlowListDumper.add_representer(list, _repr_list)


class _UniqueKeyLoader(_yaml.SafeLoader):
    """PyYAML's safe loader (libyaml's C parser when PyYAML has it: ~0.08 s less per scenario
    than the pure-Python one) that rejects duplicate keys (PyYAML silently keeps the last)."""


def _construct_mapping(loader: yaml.SafeLoader, node: yaml.MappingNode, deep: bool = False):
    seen = set()
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=deep)
        if not isinstance(key, (str, int, float, bool, type(None))):
            mark = key_node.start_mark
            raise yaml.constructor.ConstructorError(
                None, None, f"a mapping key must be a plain value, not a "
                f"{type(key).__name__} (line {mark.line + 1})", mark)
        if key in seen:
            mark = key_node.start_mark
            raise yaml.constructor.ConstructorError(
                None, None, f"duplicate key {key!r} (line {mark.line + 1})", mark)
        seen.add(key)
    return loader.construct_mapping(node, deep=deep)


_UniqueKeyLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)


def _parse_yaml(text: str, source: str) -> Any:
    try:
        return _yaml.load_bounded(text, source, ConfigError, loader=_UniqueKeyLoader)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f":{mark.line + 1}:{mark.column + 1}" if mark is not None else ""
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise ConfigError(f"{source}{where}: YAML syntax error: {problem}") from None


# ---------------------------------------------------------------------------------------------
# presets, loading, overrides


from vbi_ros.scenarios import list_presets  # noqa: E402 (its home: no pydantic for `list`)
from vbi_ros.scenarios import preset_dir as _preset_dir  # noqa: E402


def preset_text(name: str) -> str:
    """The YAML text (with comments) of a shipped preset."""
    names = list_presets()
    if name not in names:
        raise ConfigError(f"unknown scenario preset {name!r} (presets: {', '.join(names)})")
    return (_preset_dir() / f"{name}.yaml").read_text(encoding="utf-8")


def parse_override(text: str) -> tuple[list[str | int], Any]:
    """``"vehicles.0.speed=20"`` -> (["vehicles", 0, "speed"], 20); value parsed as YAML."""
    key, sep, raw = text.partition("=")
    if not sep or not key.strip():
        raise ConfigError(f"--set {text!r}: expected dotted.path=value")
    parts: list[str | int] = []
    for p in key.strip().split("."):
        if not p:
            raise ConfigError(f"--set {text!r}: empty component in path {key!r}")
        parts.append(int(p) if p.isdigit() else p)
    try:
        value = _yaml.load_bounded(raw, f"--set {key.strip()}", ConfigError,
                                   loader=_UniqueKeyLoader, max_bytes=65536,
                                   max_nodes=10_000) if raw.strip() else None
    except yaml.YAMLError:
        value = raw
    return parts, value


def apply_overrides(data: dict, overrides: Iterable[str]) -> dict:
    """A copy of ``data`` with each ``dotted.path=value`` applied in order."""
    data = copy.deepcopy(data)
    for text in overrides:
        path, value = parse_override(text)
        node: Any = data
        for depth, part in enumerate(path):
            last = depth == len(path) - 1
            here = ".".join(map(str, path[:depth])) or "(top level)"
            if isinstance(node, list):
                if not isinstance(part, int):
                    raise ConfigError(f"--set {text!r}: {here} is a list; index it with a number")
                if part >= len(node):
                    raise ConfigError(f"--set {text!r}: {here} has {len(node)} item(s), no index {part}")
                if last:
                    node[part] = value
                else:
                    node = node[part]
            elif isinstance(node, dict):
                if last:
                    node[part] = value
                else:
                    if node.get(part) is None:
                        node[part] = {}
                    node = node[part]
            else:
                raise ConfigError(f"--set {text!r}: {here} is {node!r}, not a mapping or list")
    return data


def scenario_from_dict(data: Any, overrides: Iterable[str] = (), source: str = "<dict>") -> Scenario:
    """Validate a parsed scenario (after applying overrides); ScenarioError lists the problems."""
    if not isinstance(data, dict):
        raise ConfigError(f"{source}: a scenario must be a YAML mapping, got {type(data).__name__}")
    data = apply_overrides(data, overrides)
    try:
        return Scenario.model_validate(data)
    except ValidationError as exc:
        raise ScenarioError(source, format_errors(exc)) from None


def load_scenario(name_or_path: str | Path | None = None, overrides: Iterable[str] = ()) -> Scenario:
    """Load a preset (by name) or a YAML file (by path); None = the built-in default."""
    src = DEFAULT_PRESET if name_or_path is None else str(name_or_path)
    path = Path(src)
    looks_like_file = path.suffix in (".yaml", ".yml") or "/" in src or "\\" in src
    if os.path.lexists(path) and (looks_like_file or src not in list_presets()):
        try:  # a regular file of bounded size only (not a FIFO, /dev/zero, a directory)
            text = _files.read_text(path, ConfigError, _yaml.MAX_BYTES, what="scenario file")
        except FileNotFoundError:  # a dangling symlink
            raise ConfigError(f"scenario file not found: {src}") from None
    elif src in list_presets():
        text = preset_text(src)
    elif path.suffix in (".yaml", ".yml") or "/" in src or "\\" in src:
        raise ConfigError(f"scenario file not found: {src}")
    else:
        raise ConfigError(f"unknown scenario {src!r}: not a file and not a preset "
                          f"(presets: {', '.join(list_presets())})")
    return scenario_from_dict(_parse_yaml(text, src), overrides, src)


# ---------------------------------------------------------------------------------------------
# error formatting


def _unwrap(t: Any) -> Any:
    while typing.get_origin(t) is Annotated:
        t = typing.get_args(t)[0]
    return t


def _tags(t: Any) -> dict[str, Any]:
    """tag -> member type of a tagged union type (empty if t is not one)."""
    out: dict[str, Any] = {}
    t = _unwrap(t)
    if typing.get_origin(t) is Union:
        for m in typing.get_args(t):
            meta = typing.get_args(m)[1:] if typing.get_origin(m) is Annotated else ()
            tag = next((x.tag for x in meta if isinstance(x, Tag)), None)
            base = _unwrap(m)
            if tag is None and isinstance(base, type) and issubclass(base, BaseModel) \
                    and "type" in base.model_fields:
                tag = typing.get_args(base.model_fields["type"].annotation)[0]
            if tag is not None:
                out[tag] = base
    return out


def _step(t: Any, c: Any) -> Any:
    """The type reached from type t by one error-location component c (None if unknown)."""
    t = _unwrap(t)
    if typing.get_origin(t) is Union:
        tg = _tags(t)
        if c in tg:
            return tg[c]
        members = [m for m in typing.get_args(t) if m is not type(None)]
        return _step(members[0], c) if len(members) == 1 else None
    if typing.get_origin(t) is list and isinstance(c, int):
        return typing.get_args(t)[0]
    if isinstance(t, type) and issubclass(t, BaseModel):
        f = next((f for n, f in t.model_fields.items() if (f.alias or n) == c), None)
        return None if f is None else f.annotation
    return None


def _model_at(loc: tuple) -> type[BaseModel] | None:
    """The model class reached by following a raw error location (tags included) from Scenario."""
    t: Any = Scenario
    for c in loc:
        t = _step(t, c)
        if t is None:
            return None
    t = _unwrap(t)
    if typing.get_origin(t) is Union:
        members = [m for m in typing.get_args(t) if m is not type(None)]
        t = _unwrap(members[0]) if len(members) == 1 else None
    return t if isinstance(t, type) and issubclass(t, BaseModel) else None


def _display_loc(raw: tuple) -> tuple:
    """The error location without the union-tag components pydantic inserts."""
    t: Any = Scenario
    out = []
    for c in raw:
        u = _unwrap(t) if t is not None else None
        if not (u is not None and typing.get_origin(u) is Union and c in _tags(u)):
            out.append(c)
        t = _step(t, c) if t is not None else None
    return tuple(out)


def _show(v: Any) -> str:
    if isinstance(v, str):
        s = repr(v)
    elif isinstance(v, bool):
        s = str(v).lower()
    elif isinstance(v, float):
        s = f"{v:g}"
    elif isinstance(v, (dict, list)):
        s = json.dumps(v, default=str)
    else:
        s = str(v)
    return s if len(s) <= 60 else s[:57] + "..."


def _loc_text(loc: Iterable) -> str:
    out = ""
    for c in loc:
        out += f"[{c}]" if isinstance(c, int) else (f".{c}" if out else str(c))
    return out or "(top level)"


def _message(e: dict, loc: tuple) -> str:
    t, ctx, got = e["type"], e.get("ctx") or {}, e.get("input")
    ops = {"greater_than": ("gt", ">"), "greater_than_equal": ("ge", ">="),
           "less_than": ("lt", "<"), "less_than_equal": ("le", "<=")}
    if t in ops:
        k, op = ops[t]
        return f"must be {op} {_show(ctx[k])}, got {_show(got)}"
    if t == "missing":
        return "required, missing"
    if t == "extra_forbidden":
        model = _model_at(loc[:-1])
        if model is not None:
            allowed = [f.alias or n for n, f in model.model_fields.items()]
            close = difflib.get_close_matches(str(loc[-1]), allowed, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            return f"unknown key{hint}; allowed: {', '.join(allowed)}"
        return "unknown key"
    if t == "literal_error":
        return f"must be one of {str(ctx.get('expected')).replace(' or ', ', ')}; got {_show(got)}"
    if t in ("float_parsing", "float_type", "number_type"):
        return f"must be a number, got {_show(got)}"
    if t in ("int_parsing", "int_type", "int_from_float"):
        return f"must be an integer, got {_show(got)}"
    if t in ("bool_parsing", "bool_type"):
        return f"must be true or false, got {_show(got)}"
    if t in ("string_type",):
        return f"must be a string, got {_show(got)}"
    if t == "finite_number":
        return f"must be a finite number, got {_show(got)}"
    if t == "string_pattern_mismatch":
        return f"must start with a letter and use only letters, digits, _; got {_show(got)}"
    if t in ("list_type",):
        return f"must be a list, got {_show(got)}"
    if t in ("model_type", "model_attributes_type", "dict_type"):
        return f"must be a mapping, got {_show(got)}"
    if t == "too_short":
        return f"needs at least {ctx.get('min_length')} item(s), got {ctx.get('actual_length')}"
    if t == "too_long":
        return f"allows at most {ctx.get('max_length')} item(s), got {ctx.get('actual_length')}"
    if t == "union_tag_invalid":
        return f"must be one of {ctx.get('expected_tags')}; got {_show(ctx.get('tag'))}"
    if t == "union_tag_not_found":
        return "required, missing"
    if t == "value_error":
        return e["msg"].removeprefix("Value error, ")
    if t == "semantic":
        return e["msg"]
    return f"{e['msg']}, got {_show(got)}"


def format_errors(err: ValidationError) -> list[str]:
    """One line per problem: ``<path>: <what is wrong>, got <value>``."""
    lines = []
    for e in err.errors(include_url=False):
        raw = tuple(e["loc"])
        shown = _display_loc(raw)
        if e["type"] in ("union_tag_invalid", "union_tag_not_found"):
            shown += (str(e.get("ctx", {}).get("discriminator", "type")).strip("'"),)
        line = f"{_loc_text(shown)}: {_message(e, raw)}"
        if line not in lines:
            lines.append(line)
    return lines


# ---------------------------------------------------------------------------------------------
# JSON Schema


def json_schema() -> dict:
    """The JSON Schema (draft 2020-12) of a scenario file."""
    schema = Scenario.model_json_schema(by_alias=True, mode="validation")
    return {"$schema": "https://json-schema.org/draft/2020-12/schema", "$id": SCHEMA_ID, **schema}


def json_schema_text() -> str:
    """:func:`json_schema` as the text committed to msg_schemas/scenario.schema.json."""
    return json.dumps(json_schema(), indent=2, ensure_ascii=False) + "\n"


def default_schema_path() -> Path:
    """msg_schemas/scenario.schema.json of the source tree."""
    return Path(__file__).resolve().parents[2] / "msg_schemas" / "scenario.schema.json"


def write_json_schema(path: str | Path | None = None) -> Path:
    """Write the JSON Schema (default: msg_schemas/scenario.schema.json); returns the path."""
    p = Path(path) if path is not None else default_schema_path()
    p.write_text(json_schema_text(), encoding="utf-8")
    return p
