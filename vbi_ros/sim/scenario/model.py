"""The scenario: the top-level model (one simulation run), its derived values, its resolved
form (YAML, canonical JSON hash)."""
from __future__ import annotations

import hashlib
import json
import math
from typing import Any, Literal

import yaml
from pydantic import Field, model_validator

from vbi_ros.sim.scenario import checks
from vbi_ros.sim.scenario.ambient import Ambient
from vbi_ros.sim.scenario.bridge import Bridge, Crack
from vbi_ros.sim.scenario.checks import _divides
from vbi_ros.sim.scenario.damage import Damage
from vbi_ros.sim.scenario.environment import Environment
from vbi_ros.sim.scenario.fields import Float, Int, PosFloat, _Model
from vbi_ros.sim.scenario.road import Road, RoughRoad, SmoothRoad
from vbi_ros.sim.scenario.run import UNBOUNDED, AfterLastVehicle, Output, Solver
from vbi_ros.sim.scenario.sensors import Sensor
from vbi_ros.sim.scenario.traffic import Traffic
from vbi_ros.sim.scenario.vehicles import Vehicle
from vbi_ros.sim.scenario.yaml_io import _FlowListDumper

#: the long-term monitoring sections, and every key they bring
MONITORING_SECTIONS = ("traffic", "environment", "ambient", "damage")
MONITORING_KEYS = MONITORING_SECTIONS + ("start_hour", "truth_rate")
#: step count standing for an unbounded run (2^62 steps: 146 000 years at dt = 1 ms)
UNBOUNDED_STEPS = 2 ** 62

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
    # long-term monitoring (issue 15): all optional
    start_hour: Float = Field(default=0.0, ge=0, lt=24, description=(
        "Clock hour at t = 0 (the traffic profiles and the daily temperature cycle follow it)."))
    traffic: Traffic | None = Field(default=None, description=(
        "Random traffic: lanes of seeded arrivals over vehicle templates; null = none."))
    environment: Environment | None = Field(default=None, description=(
        "Structure temperature and E(T); null = constant at the stated E."))
    ambient: Ambient | None = Field(default=None, description=(
        "Ambient random load on the deck; null = none."))
    damage: Damage | None = Field(default=None, description=(
        "Cracks appearing or growing during the run; null = none."))
    truth_rate: PosFloat = Field(default=1.0, description=(
        "Rate of the ground-truth state stream (damage state, temperature, E ratio), Hz; "
        "published only with an environment or damage section (must divide 1/dt)."))

    @model_validator(mode="after")
    def _cross_checks(self) -> "Scenario":
        checks.check(self)
        return self

    # -- derived values ---------------------------------------------------------------------

    @property
    def solver_rate(self) -> float:
        """1/dt, Hz."""
        return 1.0 / self.solver.dt

    @property
    def unbounded(self) -> bool:
        """True if the run goes on until stopped (``solver.duration: unbounded``)."""
        return self.solver.duration == UNBOUNDED

    @property
    def monitoring(self) -> bool:
        """True if any long-term monitoring section (traffic, environment, ambient, damage)
        is given."""
        return any(getattr(self, k) is not None for k in MONITORING_SECTIONS)

    @property
    def duration_s(self) -> float:
        """Simulated time, s (after_last_vehicle resolved; inf if unbounded)."""
        d = self.solver.duration
        if d == UNBOUNDED:
            return math.inf
        if isinstance(d, AfterLastVehicle):
            L = self.bridge.length
            return max(v.exit_time(L) for v in self.vehicles) + d.after_last_vehicle
        return float(d)

    @property
    def n_steps(self) -> int:
        """Number of solver steps covering duration_s (:data:`UNBOUNDED_STEPS` if unbounded)."""
        if self.unbounded:
            return UNBOUNDED_STEPS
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
            "duration": None if self.unbounded else self.duration_s,
            "n_steps": None if self.unbounded else self.n_steps,
            "road_seed": self.road_seed(),
            "vehicles": {v.id: {"start_x": v.start_x(L), "deck_entry_time": v.deck_entry_time(),
                                "exit_time": v.exit_time(L)} for v in self.vehicles},
            "sensors": {s.id: {"decimation": self.decimation(s)} for s in self.sensors},
        }

    def resolved_dict(self) -> dict:
        """The full scenario with every default filled in (JSON types; loads back unchanged).
        Without monitoring sections their keys are left out while at their defaults (a
        scenario of before issue 15 resolves, and hashes, as it did)."""
        d = self.model_dump(mode="json", by_alias=True)
        if not self.monitoring:
            for k in MONITORING_KEYS:
                if d.get(k) == Scenario.model_fields[k].default:
                    d.pop(k, None)
        return _type_first(d)

    def to_yaml(self) -> str:
        """The resolved scenario as YAML (comments dropped)."""
        head = f"# resolved scenario {self.name!r} (all defaults filled in)\n"
        return head + yaml.dump(self.resolved_dict(), Dumper=_FlowListDumper, sort_keys=False,
                                allow_unicode=True)

    def warnings(self) -> list[str]:
        """Suspicious but legal values, one line each (see also :func:`dt_warning`)."""
        return checks.warnings(self)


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

