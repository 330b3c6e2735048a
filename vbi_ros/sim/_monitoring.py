"""Scenario sections of long-term monitoring (issue 15): ``traffic``, ``environment``,
``ambient``, ``damage``, and the run ``duration`` forms (``unbounded``, ``24h``, ``86400``).

Description and validation only (pydantic models, one line per problem); :mod:`vbi_ros.sim.monitoring`
turns them into the physics objects of :mod:`vbi_ros.physics.traffic`, ``environment``,
``ambient`` and ``damage``. Every section is optional: a scenario without them is what it was
(no draws, the same bits). Units SI (rates in vehicles/hour, temperatures in deg C, clock
hours in h); x along the deck, z up.

Each model's ``physics()`` builds (and so checks) its physics object: the physics layer's
``ValueError`` becomes the scenario's one-line problem at that key.
"""
from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Annotated, Any, Literal, Union

from annotated_types import Ge, Gt
from pydantic import BaseModel, BeforeValidator, ConfigDict, Field, model_validator
from pydantic_core import PydanticCustomError

from vbi_ros.physics import ambient as pa
from vbi_ros.physics import damage as pd
from vbi_ros.physics import environment as pe
from vbi_ros.physics import traffic as pt

# --- field types (as the scenario's; the scenario package's common base after the split) ---


def _no_bool(v: Any) -> Any:
    if isinstance(v, bool):
        raise PydanticCustomError("number_type", "must be a number, got {got}", {"got": v})
    return v


Float = Annotated[float, BeforeValidator(_no_bool)]
PosFloat = Annotated[float, Gt(0), BeforeValidator(_no_bool)]
NonNegFloat = Annotated[float, Ge(0), BeforeValidator(_no_bool)]
Name = Annotated[str, Field(pattern=r"^[A-Za-z][A-Za-z0-9_]*$", max_length=64)]


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, populate_by_name=True)


def _physics(build):
    """Run ``build()``; the physics layer's ValueError is re-raised as a pydantic one-liner."""
    try:
        return build()
    except ValueError as exc:
        raise ValueError(" ".join(str(exc).split())) from None


# ---------------------------------------------------------------------------------------------
# run duration: seconds, "24h"-style text, or "unbounded"

UNBOUNDED = "unbounded"
_UNITS = {"": 1.0, "s": 1.0, "sec": 1.0, "min": 60.0, "m": 60.0, "h": 3600.0, "hr": 3600.0,
          "d": 86400.0, "day": 86400.0, "days": 86400.0}
_DURATION_RE = re.compile(r"\s*([0-9]*\.?[0-9]+(?:[eE][-+]?[0-9]+)?)\s*([a-z]*)\s*")


def parse_duration(value: Any) -> Any:
    """``"24h"``, ``"90min"``, ``"86400"``, ``"2.5d"``, ``"30s"`` -> seconds (float);
    ``"unbounded"`` stays; numbers and mappings pass through (the model checks them).

    Raises:
        ValueError: text that is none of these (one line, naming the forms allowed).
    """
    if not isinstance(value, str):
        return value
    text = value.strip().lower()
    if text == UNBOUNDED:
        return UNBOUNDED
    m = _DURATION_RE.fullmatch(text)
    if m is None or m.group(2) not in _UNITS:
        raise ValueError(f"duration {value!r} is not a time: give seconds (86400), a number "
                         "with a unit s, min, h or d (24h, 90min), or 'unbounded'")
    return float(m.group(1)) * _UNITS[m.group(2)]


# ---------------------------------------------------------------------------------------------
# traffic


class Distribution(_Model):
    """A scalar distribution (inverse-CDF sampled; docs/monitoring.md): ``fixed`` (value),
    ``normal``/``lognormal`` (mean, std of the variable itself; optional truncation low/high),
    ``uniform`` (low, high)."""

    dist: Literal["fixed", "normal", "lognormal", "uniform"] = Field(description="Kind.")
    value: Float | None = Field(default=None, description="fixed: the value.")
    mean: Float | None = Field(default=None, description="normal/lognormal: mean.")
    std: Float | None = Field(default=None, description="normal/lognormal: standard deviation.")
    low: Float | None = Field(default=None, description="Lower truncation bound (uniform: low).")
    high: Float | None = Field(default=None, description="Upper truncation bound (uniform: high).")

    @model_validator(mode="after")
    def _check(self) -> "Distribution":
        need = {"fixed": ("value",), "normal": ("mean", "std"), "lognormal": ("mean", "std"),
                "uniform": ("low", "high")}[self.dist]
        missing = [k for k in need if getattr(self, k) is None]
        if missing:
            raise ValueError(f"{self.dist} needs {' and '.join(missing)}")
        extra = [k for k in ("value", "mean", "std") if k not in need and getattr(self, k)
                 is not None]
        if extra:
            raise ValueError(f"{self.dist} takes no {', '.join(extra)}")
        if self.dist == "fixed" and (self.low is not None or self.high is not None):
            raise ValueError("fixed takes no low/high")
        _physics(self.physics)
        return self

    def physics(self):
        if self.dist == "fixed":
            return pt.Fixed(self.value)
        if self.dist == "normal":
            return pt.Normal(self.mean, self.std, self.low, self.high)
        if self.dist == "lognormal":
            return pt.LogNormal(self.mean, self.std, self.low, self.high)
        return pt.Uniform(self.low, self.high)


def _dist_dict(d) -> dict:
    """A physics distribution as the scenario writes it (for the defaults)."""
    if isinstance(d, pt.Fixed):
        return {"dist": "fixed", "value": d.value}
    if isinstance(d, pt.Normal):
        return {"dist": "normal", "mean": d.mu, "std": d.std, "low": d.low, "high": d.high}
    if isinstance(d, pt.LogNormal):
        return {"dist": "lognormal", "mean": d.mu_x, "std": d.std, "low": d.low, "high": d.high}
    return {"dist": "uniform", "low": d.low, "high": d.high}


_CAR, _TRUCK = pt.CarTemplate(), pt.TruckTemplate()


class CarTemplate(_Model):
    """A car: 2-DOF quarter car carrying the whole car (docs/monitoring.md, defaults there)."""

    type: Literal["car"] = Field(description="Template kind.")
    name: Name = Field(description="Template name (the fleet weights refer to it).")
    gross_mass: Distribution = Field(default=Distribution(**_dist_dict(_CAR.gross_mass)),
                                     description="Gross mass, kg.")
    speed: Distribution = Field(default=Distribution(**_dist_dict(_CAR.speed)),
                                description="Speed, m/s.")
    unsprung_fraction: Float = Field(default=_CAR.unsprung_fraction, gt=0, lt=1,
                                     description="Share of the mass below the suspension.")
    body_frequency: PosFloat = Field(default=_CAR.body_frequency,
                                     description="Body bounce frequency, Hz.")
    body_damping_ratio: NonNegFloat = Field(default=_CAR.body_damping_ratio,
                                            description="Suspension damping ratio.")
    tyre_stiffness_per_kg: PosFloat = Field(default=_CAR.tyre_stiffness_per_kg,
                                            description="Tyre stiffness per kg of gross mass, N/m/kg.")

    @model_validator(mode="after")
    def _check(self) -> "CarTemplate":
        _physics(self.physics)
        return self

    def physics(self) -> pt.CarTemplate:
        return pt.CarTemplate(self.name, self.gross_mass.physics(), self.speed.physics(),
                              self.unsprung_fraction, self.body_frequency,
                              self.body_damping_ratio, self.tyre_stiffness_per_kg)


class TruckTemplate(_Model):
    """A two-axle truck: the 7-DOF model of Table 3 scaled to the drawn gross mass."""

    type: Literal["truck"] = Field(description="Template kind.")
    name: Name = Field(description="Template name (the fleet weights refer to it).")
    gross_mass: Distribution = Field(default=Distribution(**_dist_dict(_TRUCK.gross_mass)),
                                     description="Gross mass, kg.")
    speed: Distribution = Field(default=Distribution(**_dist_dict(_TRUCK.speed)),
                                description="Speed, m/s.")
    base: dict[str, Float] = Field(default={}, description=(
        "Truck7DOF keywords (unscaled) replacing the Table 3 truck's (physics names)."))

    @model_validator(mode="after")
    def _check(self) -> "TruckTemplate":
        _physics(self.physics)
        return self

    def physics(self) -> pt.TruckTemplate:
        return pt.TruckTemplate(self.name, self.gross_mass.physics(), self.speed.physics(),
                                tuple(sorted(self.base.items())))


Template = Annotated[Union[CarTemplate, TruckTemplate], Field(discriminator="type")]


def _default_templates() -> list:
    return [CarTemplate(type="car", name="car"), TruckTemplate(type="truck", name="truck")]


def read_rate_csv(path: str) -> tuple:
    """``(hour, rate)`` rows of a CSV (``#`` comments, an optional header line).

    Raises:
        ValueError: unreadable file or a row that is not two numbers (one line).
    """
    try:
        lines = [ln.split("#", 1)[0].strip() for ln in
                 Path(path).read_text(encoding="utf-8").splitlines()]
    except OSError as e:
        raise ValueError(f"rate CSV {path}: cannot read it ({e.strerror})") from None
    rows = []
    for n, ln in enumerate(lines, 1):
        if not ln:
            continue
        parts = [p.strip() for p in ln.split(",")]
        try:
            if len(parts) != 2:
                raise ValueError
            rows.append((float(parts[0]), float(parts[1])))
        except ValueError:
            if not rows and all(not x for x in lines[:n - 1]):
                continue                       # header line
            raise ValueError(f"rate CSV {path}: line {n} is not 'hour, vehicles_per_hour': "
                             f"{ln!r}") from None
    if not rows:
        raise ValueError(f"rate CSV {path}: no rows of hour, vehicles_per_hour")
    return tuple(rows)


class Lane(_Model):
    """One lane: direction, arrival rate (exactly one of rate, hourly, table, csv), fleet mix."""

    name: Name = Field(description="Lane name (unique).")
    direction: Literal[1, -1] = Field(description="+1: travels toward +x; -1: toward -x.")
    lane_offset: Float = Field(default=0.0, description="Lateral position y, m (markers).")
    rate: Float | None = Field(default=None, description="Constant rate, vehicles/hour (> 0).")
    hourly: list[Float] | None = Field(default=None, description=(
        "24 rates, vehicles/hour: hour h (h:00 to h+1:00 clock time) has hourly[h]."))
    table: list[tuple[Float, Float]] | None = Field(default=None, description=(
        "(hour, vehicles/hour) points, interpolated linearly and periodically over 24 h."))
    csv: str | None = Field(default=None, description=(
        "CSV file of 'hour, vehicles_per_hour' rows (a table; path as given or relative to "
        "the working directory)."))
    fleet: dict[str, NonNegFloat] = Field(description=(
        "Template name -> relative weight (>= 0, not all 0)."))
    min_headway: NonNegFloat = Field(default=0.0, description=(
        "Minimum time between entries, s (0: Poisson arrivals)."))
    no_overtaking: PosFloat | None = Field(default=None, description=(
        "Cap speeds so no vehicle catches the one ahead within this many m; null = off."))

    @model_validator(mode="after")
    def _one_rate(self) -> "Lane":
        given = [k for k in ("rate", "hourly", "table", "csv") if getattr(self, k) is not None]
        if len(given) != 1:
            raise ValueError("give exactly one of rate, hourly, table, csv"
                             + (f" (got {', '.join(given)})" if given else ""))
        return self

    def rate_profile(self, start_hour: float) -> pt.RateProfile:
        if self.rate is not None:
            return pt.RateProfile(rate=self.rate, start_hour=start_hour)
        if self.hourly is not None:
            return pt.RateProfile(hourly=tuple(self.hourly), start_hour=start_hour)
        rows = tuple(self.table) if self.table is not None else read_rate_csv(self.csv)
        return pt.RateProfile(table=rows, start_hour=start_hour)


class Traffic(_Model):
    """An unbounded stream of vehicles (beside the fixed ``vehicles``): lanes of seeded
    arrivals, fleets over templates (docs/monitoring.md)."""

    templates: list[Template] = Field(default_factory=_default_templates, description=(
        "Vehicle templates (default: car and truck with the documented distributions)."))
    lanes: list[Lane] = Field(min_length=1, description="Lanes.")
    approach_length: NonNegFloat = Field(default=10.0, description=(
        "Each vehicle starts this far before the deck (m), in static equilibrium, and is "
        "retired this far past it."))

    def physics_lanes(self, start_hour: float) -> list[pt.Lane]:
        """The lanes as physics objects (checks them)."""
        tpl = {t.name: t.physics() for t in self.templates}
        return [_lane_physics(ln, tpl, start_hour) for ln in self.lanes]

    def check(self, start_hour: float) -> list[tuple[tuple, str]]:
        """Problems as ``(location, message)``: duplicate names, unknown fleet names, lanes
        the physics refuses (a rate <= 0, a zero-weight fleet, a headway above capacity,
        a bad CSV...)."""
        errs: list[tuple[tuple, str]] = []
        names = [t.name for t in self.templates]
        for i, n in enumerate(names):
            if n in names[:i]:
                errs.append((("traffic", "templates", i, "name"), f"duplicate template {n!r}"))
        tpl = {t.name: t.physics() for t in self.templates}
        lanes = [ln.name for ln in self.lanes]
        for i, ln in enumerate(self.lanes):
            loc = ("traffic", "lanes", i)
            if ln.name in lanes[:i]:
                errs.append((loc + ("name",), f"duplicate lane {ln.name!r}"))
            rate_key = next(k for k in ("rate", "hourly", "table", "csv")
                            if getattr(ln, k) is not None)
            bad = False
            try:
                ln.rate_profile(start_hour)
            except ValueError as exc:
                errs.append((loc + (rate_key,), _one_line(exc)))
                bad = True
            unknown = [k for k in ln.fleet if k not in tpl]
            if unknown:
                errs.append((loc + ("fleet",), f"unknown template(s) {', '.join(unknown)} "
                             f"(templates: {', '.join(names)})"))
                bad = True
            else:
                try:
                    _fleet(ln, tpl)
                except ValueError as exc:
                    errs.append((loc + ("fleet",), _one_line(exc).removeprefix("fleet: ")))
                    bad = True
            if not bad:
                try:
                    _lane_physics(ln, tpl, start_hour)
                except ValueError as exc:
                    errs.append((loc + ("min_headway",), _one_line(exc).removeprefix(
                        f"lane {ln.name!r}: ")))
        return errs


def _one_line(exc: Exception) -> str:
    return " ".join(str(exc).split())


def _fleet(ln: Lane, tpl: dict) -> pt.Fleet:
    if not ln.fleet:
        raise ValueError("fleet: give at least one template weight")
    names = list(ln.fleet)
    return pt.Fleet(tuple(tpl[n] for n in names), tuple(ln.fleet[n] for n in names))


def _lane_physics(ln: Lane, tpl: dict, start_hour: float) -> pt.Lane:
    return pt.Lane(ln.name, ln.direction, ln.rate_profile(start_hour), _fleet(ln, tpl),
                   ln.min_headway, ln.no_overtaking)


# ---------------------------------------------------------------------------------------------
# environment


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


# ---------------------------------------------------------------------------------------------
# ambient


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


# ---------------------------------------------------------------------------------------------
# damage


class CrackSchedule(_Model):
    """One crack's depth over time: knots (time s, depth m), no crack before the first,
    linear between, constant after the last."""

    x: Float = Field(description="Crack position, m.")
    times: list[NonNegFloat] = Field(min_length=1, description="Knot times, s (increasing).")
    depths: list[NonNegFloat] = Field(min_length=1, description="Depths at the knots, m.")

    def physics(self) -> pd.CrackGrowth:
        return pd.CrackGrowth(self.x, tuple(self.times), tuple(self.depths))


class Damage(_Model):
    """Cracks appearing or growing during the run; the modal basis is piecewise constant
    (a change point per ``depth_step`` of growth, or per ``time_step``; docs/monitoring.md)."""

    cracks: list[CrackSchedule] = Field(min_length=1, description="Crack schedules.")
    rule: Literal["depth", "time"] = Field(default="depth", description=(
        "depth: a new state per depth_step of growth; time: per time_step."))
    depth_step: PosFloat | None = Field(default=None, description=(
        "m; null = 2 % of the section height at each crack."))
    time_step: PosFloat | None = Field(default=None, description="s (rule: time).")

    @model_validator(mode="after")
    def _check(self) -> "Damage":
        if self.rule == "time" and self.time_step is None:
            raise ValueError("rule time needs time_step (s)")
        return self


# ---------------------------------------------------------------------------------------------
# cross-checks against the rest of the scenario


def check(scn) -> list[tuple[tuple, str]]:
    """Problems of the monitoring sections that need the whole scenario, as
    ``(location, message)``: a crack schedule deeper than the section, after the end of the
    run, off the deck or on a support/crack; a fleet the physics refuses; a temperature CSV
    that does not cover the run; a modulus ratio <= 0."""
    errs: list[tuple[tuple, str]] = []
    br = scn.bridge
    L = br.length
    unbounded = scn.unbounded
    end = math.inf if unbounded else scn.duration_s
    if scn.traffic is not None:
        errs += scn.traffic.check(scn.start_hour)
    if scn.damage is not None:
        xs = [c.x for c in scn.cracks]
        for i, g in enumerate(scn.damage.cracks):
            loc = ("damage", "cracks", i)
            if not 1e-6 < g.x < L - 1e-6:
                errs.append((loc + ("x",), f"{g.x:g} m is not inside the bridge (0 < x < {L:g} m)"))
                continue
            if any(abs(s.x - g.x) <= 1e-6 for s in br.supports):
                errs.append((loc + ("x",), f"{g.x:g} m is on a support"))
                continue
            if any(abs(x - g.x) <= 1e-6 for x in xs) or any(
                    abs(o.x - g.x) <= 1e-6 for o in scn.damage.cracks[:i]):
                errs.append((loc + ("x",), f"{g.x:g} m already has a crack"))
                continue
            h = br.height(g.x)
            if len(g.depths) == len(g.times) and max(g.depths) >= h:
                errs.append((loc + ("depths",), f"{max(g.depths):g} m is not below the section "
                             f"height {h:g} m at x = {g.x:g} m"))
                continue
            try:
                pd.validate_growth(g.physics(), h, end)
            except ValueError as exc:
                msg = str(exc).split(": ", 1)[-1]
                key = "times" if "time" in msg and "depth" not in msg else "depths"
                errs.append((loc + (key,), msg))
    env = scn.environment
    if env is not None:
        try:
            temp = env.temperature.physics(scn.start_hour, 0)
        except ValueError as exc:
            errs.append((("environment", "temperature"), " ".join(str(exc).split())))
            temp = None
        if isinstance(temp, pe.TemperatureTable):
            if unbounded:
                errs.append((("environment", "temperature"), "a temperature CSV ends; it "
                             "cannot drive an unbounded run (give solver.duration)"))
            elif temp.times[0] > 0 or temp.times[-1] < end:
                errs.append((("environment", "temperature"), f"the CSV covers t = "
                             f"{temp.times[0]:g} to {temp.times[-1]:g} s; the run needs 0 to "
                             f"{end:g} s"))
        if isinstance(env.temperature, DailyTemperature):
            d = env.temperature
            lo = d.mean - d.daily_amplitude - d.yearly_amplitude - 6 * d.noise_std
            hi = d.mean + d.daily_amplitude + d.yearly_amplitude + 6 * d.noise_std
            for T in (lo, hi):
                if 1.0 + env.k_E_value * (T - env.T_ref) <= 0:
                    errs.append((("environment", "k_E"), f"E(T)/E_ref = 1 + k_E (T - T_ref) "
                                 f"reaches <= 0 at T = {T:g} deg C (k_E = {env.k_E_value:g} /K)"))
                    break
    if scn.ambient is not None and scn.ambient.span is not None:
        x0, x1 = scn.ambient.span
        if not 0.0 <= x0 < x1 <= L:
            errs.append((("ambient", "span"), f"must satisfy 0 <= x0 < x1 <= {L:g} m, got "
                         f"[{x0:g}, {x1:g}]"))
    return errs


__all__ = ["UNBOUNDED", "parse_duration", "Distribution", "CarTemplate", "TruckTemplate",
           "Lane", "Traffic", "DailyTemperature", "CsvTemperature", "Environment",
           "WhiteNoiseSpectrum", "KaimalSpectrum", "Ambient", "CrackSchedule", "Damage", "check"]
