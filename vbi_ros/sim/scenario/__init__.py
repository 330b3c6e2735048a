"""Scenario files: one YAML file describes a whole run (bridge, cracks, vehicles, road, solver,
sensors, output). This package only *describes and validates*; the simulation builder
(:mod:`vbi_ros.sim.build`) turns a validated :class:`Scenario` into physics objects.

Units are SI everywhere (m, s, kg, N, Pa, rad, Hz); axes REP 103: x along the bridge from its
left end, y to the left of +x, z up. Every field's unit is in its description (and so in the
JSON Schema, ``msg_schemas/scenario.schema.json``).

Modules, one job each (this package re-exports their public names)::

    fields     field types (no bools as numbers, SI constraints) and the base model
    bridge     section pieces, supports, FE mesh, the bridge, cracks
    vehicles   moving force / mass, sprung mass (quarter car), 7-DOF truck
    road       smooth road, random roughness (class or PSD value)
    run        solver (Newmark, duration) and output (rates, epoch) settings
    sensors    noise, ADC, bridge- and vehicle-mounted sensor kinds
    numerics   Newmark period error, stability limit, the dt warning
    checks     cross-field rules: located problems and warnings
    model      Scenario (the top-level model), derived values, hash
    messages   ScenarioError; validation errors as one line per problem
    yaml_io    YAML reading (duplicate keys refused) and writing
    overrides  --set dotted.path=value
    loading    presets, files and mappings to a validated Scenario
    schema     the JSON Schema generated from the models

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

from vbi_ros.physics.vehicles import AXLE_ROLL_FACTOR
from vbi_ros.sim.scenario.ambient import Ambient, KaimalSpectrum, WhiteNoiseSpectrum
from vbi_ros.sim.scenario.bridge import (
    Bridge,
    Crack,
    Damping,
    DirectPiece,
    FEMesh,
    HaunchPiece,
    Piece,
    RectangularPiece,
    Support,
    TabulatedPiece,
)
from vbi_ros.sim.scenario.checks import (
    CRACK_DEPTH_MIN_RATIO,
    CRACK_DEPTH_WARN_RATIO,
    CRACK_FLEX_MIN_RATIO,
    MAX_DECIMATION,
    MAX_DEPTH_RATIO,
    MAX_HEIGHT_VARIATION,
    MAX_SOLVER_RATE,
    _divides,
    _semantic,
)
from vbi_ros.sim.scenario.damage import CrackSchedule, Damage
from vbi_ros.sim.scenario.environment import CsvTemperature, DailyTemperature, Environment
from vbi_ros.sim.scenario.fields import (
    POSITION_TOL,
    Float,
    Id,
    Int,
    NonNegFloat,
    NonNegInt,
    PosFloat,
    Ratio,
    _Model,
)
from vbi_ros.sim.scenario.loading import (
    DEFAULT_PRESET,
    list_presets,
    load_scenario,
    preset_text,
    scenario_from_dict,
)
from vbi_ros.sim.scenario.messages import ScenarioError, format_errors
from vbi_ros.sim.scenario.model import (
    MONITORING_KEYS,
    MONITORING_SECTIONS,
    UNBOUNDED_STEPS,
    Scenario,
    _type_first,
    scenario_hash,
)
from vbi_ros.sim.scenario.numerics import (
    PERIOD_ERROR_WARN,
    _newmark_critical,
    dt_warning,
    newmark_period_error,
)
from vbi_ros.sim.scenario.overrides import apply_overrides, parse_override
from vbi_ros.sim.scenario.road import (
    CLASS_NAMES,
    PAPER_NAME_TO_ISO,
    Road,
    RoughRoad,
    SmoothRoad,
)
from vbi_ros.sim.scenario.run import UNBOUNDED, AfterLastVehicle, Output, Solver, parse_duration
from vbi_ros.sim.scenario.schema import (
    SCHEMA_ID,
    default_schema_path,
    json_schema,
    json_schema_text,
    write_json_schema,
)
from vbi_ros.sim.scenario.sensors import (
    ADC,
    Accelerometer,
    AxleAccelerometer,
    BodyAccelerometer,
    ContactForce,
    DisplacementSensor,
    Noise,
    Odometry,
    Sensor,
    StrainGauge,
    TemperatureSensor,
)
from vbi_ros.sim.scenario.traffic import CarTemplate, Distribution, Lane, Traffic, TruckTemplate
from vbi_ros.sim.scenario.vehicles import (
    MovingForce,
    MovingMass,
    SDOFVehicle,
    Truck7DOF,
    Vehicle,
)
from vbi_ros.sim.scenario.yaml_io import _parse_yaml, _UniqueKeyLoader

__all__ = [
    "ADC", "AXLE_ROLL_FACTOR", "CRACK_DEPTH_MIN_RATIO", "CRACK_DEPTH_WARN_RATIO",
    "CRACK_FLEX_MIN_RATIO", "DEFAULT_PRESET", "CLASS_NAMES", "MAX_DECIMATION", "MAX_DEPTH_RATIO",
    "MAX_HEIGHT_VARIATION", "MAX_SOLVER_RATE", "PAPER_NAME_TO_ISO",
    "PERIOD_ERROR_WARN", "POSITION_TOL", "SCHEMA_ID",
    "Accelerometer", "AfterLastVehicle", "AxleAccelerometer", "BodyAccelerometer", "Bridge",
    "ContactForce", "Crack", "Damping", "DirectPiece", "DisplacementSensor", "FEMesh", "Float",
    "HaunchPiece", "Id", "Int", "MovingForce", "MovingMass", "Noise", "NonNegFloat", "NonNegInt",
    "Odometry", "Output", "Piece", "PosFloat", "Ratio", "RectangularPiece", "Road", "RoughRoad",
    "SDOFVehicle", "Scenario", "ScenarioError", "Sensor", "SmoothRoad", "Solver", "StrainGauge",
    "Support", "TabulatedPiece", "TemperatureSensor", "Truck7DOF", "Vehicle",
    "apply_overrides", "default_schema_path", "dt_warning", "format_errors", "json_schema",
    "json_schema_text", "list_presets", "load_scenario", "newmark_period_error", "parse_override",
    "preset_text", "scenario_from_dict", "scenario_hash", "write_json_schema",
    # long-term monitoring (issue 15)
    "MONITORING_KEYS", "MONITORING_SECTIONS", "UNBOUNDED", "UNBOUNDED_STEPS", "Ambient",
    "CarTemplate", "CrackSchedule", "CsvTemperature", "DailyTemperature", "Damage",
    "Distribution", "Environment", "KaimalSpectrum", "Lane", "Traffic", "TruckTemplate",
    "WhiteNoiseSpectrum", "parse_duration",
]
# private names other modules and tests use (kept importable from the package)
_PRIVATE = (_Model, _divides, _semantic, _type_first, _newmark_critical, _parse_yaml,
            _UniqueKeyLoader)
