"""The ``traffic`` section (issue 15): lanes of seeded vehicle arrivals over car and truck
templates with parameter distributions (physics: :mod:`vbi_ros.physics.traffic`;
docs/monitoring.md). Each model's ``physics()`` builds (and so checks) its physics object."""
from __future__ import annotations

from typing import Annotated, Literal, Union

from pydantic import Field, model_validator

from vbi_ros.physics._numeric import read_csv_pairs
from vbi_ros.sim.scenario.fields import Float, NonNegFloat, PosFloat, _Model

Name = Annotated[str, Field(pattern=r"^[A-Za-z][A-Za-z0-9_]*$", max_length=64)]


def _physics(build):
    """Run ``build()``; the physics layer's ValueError is re-raised as a pydantic one-liner."""
    try:
        return build()
    except ValueError as exc:
        raise ValueError(" ".join(str(exc).split())) from None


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
            return _pt().Fixed(self.value)
        if self.dist == "normal":
            return _pt().Normal(self.mean, self.std, self.low, self.high)
        if self.dist == "lognormal":
            return _pt().LogNormal(self.mean, self.std, self.low, self.high)
        return _pt().Uniform(self.low, self.high)


def _dist_dict(d) -> dict:
    """A physics distribution as the scenario writes it (for the defaults)."""
    if isinstance(d, _pt().Fixed):
        return {"dist": "fixed", "value": d.value}
    if isinstance(d, _pt().Normal):
        return {"dist": "normal", "mean": d.mu, "std": d.std, "low": d.low, "high": d.high}
    if isinstance(d, _pt().LogNormal):
        return {"dist": "lognormal", "mean": d.mu_x, "std": d.std, "low": d.low, "high": d.high}
    return {"dist": "uniform", "low": d.low, "high": d.high}


def _pt():
    """vbi_ros.physics.traffic, imported when first needed (it builds its default
    distributions with scipy.stats at import: a scenario without traffic never pays that)."""
    from vbi_ros.physics import traffic
    return traffic


def _default(cls: str, name: str):
    """A default of a physics template (``"CarTemplate"``, ``"TruckTemplate"``): the one
    home of the defaults is vbi_ros.physics.traffic."""
    return lambda: getattr(_pt(), cls).__dataclass_fields__[name].default


def _default_dist(cls: str, name: str):
    return lambda: Distribution(**_dist_dict(_default(cls, name)()))


class CarTemplate(_Model):
    """A car: 2-DOF quarter car carrying the whole car (docs/monitoring.md, defaults there)."""

    type: Literal["car"] = Field(description="Template kind.")
    name: Name = Field(description="Template name (the fleet weights refer to it).")
    gross_mass: Distribution = Field(default_factory=_default_dist("CarTemplate", "gross_mass"),
                                     description="Gross mass, kg (default: docs/monitoring.md).")
    speed: Distribution = Field(default_factory=_default_dist("CarTemplate", "speed"),
                                description="Speed, m/s (default: docs/monitoring.md).")
    unsprung_fraction: Float = Field(default_factory=_default("CarTemplate", "unsprung_fraction"), gt=0, lt=1,
                                     description="Share of the mass below the suspension.")
    body_frequency: PosFloat = Field(default_factory=_default("CarTemplate", "body_frequency"),
                                     description="Body bounce frequency, Hz.")
    body_damping_ratio: NonNegFloat = Field(default_factory=_default("CarTemplate", "body_damping_ratio"),
                                            description="Suspension damping ratio.")
    tyre_stiffness_per_kg: PosFloat = Field(default_factory=_default("CarTemplate", "tyre_stiffness_per_kg"),
                                            description="Tyre stiffness per kg of gross mass, N/m/kg.")

    @model_validator(mode="after")
    def _check(self) -> "CarTemplate":
        _physics(self.physics)
        return self

    def physics(self):
        return _pt().CarTemplate(self.name, self.gross_mass.physics(), self.speed.physics(),
                              self.unsprung_fraction, self.body_frequency,
                              self.body_damping_ratio, self.tyre_stiffness_per_kg)


class TruckTemplate(_Model):
    """A two-axle truck: the 7-DOF model of Table 3 scaled to the drawn gross mass."""

    type: Literal["truck"] = Field(description="Template kind.")
    name: Name = Field(description="Template name (the fleet weights refer to it).")
    gross_mass: Distribution = Field(
        default_factory=_default_dist("TruckTemplate", "gross_mass"),
        description="Gross mass, kg (default: docs/monitoring.md).")
    speed: Distribution = Field(default_factory=_default_dist("TruckTemplate", "speed"),
                                description="Speed, m/s (default: docs/monitoring.md).")
    base: dict[str, Float] = Field(default={}, description=(
        "Truck7DOF keywords (unscaled) replacing the Table 3 truck's (physics names)."))

    @model_validator(mode="after")
    def _check(self) -> "TruckTemplate":
        _physics(self.physics)
        return self

    def physics(self):
        return _pt().TruckTemplate(self.name, self.gross_mass.physics(), self.speed.physics(),
                                tuple(sorted(self.base.items())))


Template = Annotated[Union[CarTemplate, TruckTemplate], Field(discriminator="type")]


def _default_templates() -> list:
    return [CarTemplate(type="car", name="car"), TruckTemplate(type="truck", name="truck")]


def read_rate_csv(path: str) -> tuple:
    """``(hour, rate)`` rows of a CSV (``#`` comments, an optional header line).

    Raises:
        ValueError: unreadable file or a row that is not two numbers (one line; an InputError).
    """
    rows = read_csv_pairs(path, "rate CSV", "hour, vehicles_per_hour")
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

    def rate_profile(self, start_hour: float):
        if self.rate is not None:
            return _pt().RateProfile(rate=self.rate, start_hour=start_hour)
        if self.hourly is not None:
            return _pt().RateProfile(hourly=tuple(self.hourly), start_hour=start_hour)
        if self.table is not None:
            rows = tuple(self.table)
        else:
            assert self.csv is not None   # exactly one of rate, hourly, table, csv (validated)
            rows = read_rate_csv(self.csv)
        return _pt().RateProfile(table=rows, start_hour=start_hour)


class Traffic(_Model):
    """An unbounded stream of vehicles (beside the fixed ``vehicles``): lanes of seeded
    arrivals, fleets over templates (docs/monitoring.md)."""

    templates: list[Template] = Field(default_factory=_default_templates, description=(
        "Vehicle templates (default: car and truck with the documented distributions)."))
    lanes: list[Lane] = Field(min_length=1, description="Lanes.")
    approach_length: NonNegFloat = Field(default=10.0, description=(
        "Each vehicle starts this far before the deck (m), in static equilibrium, and is "
        "retired this far past it."))

    def beside_warnings(self, vehicles) -> list[str]:
        """Warnings about fixed ``vehicles`` driving in one of the lanes (same direction and
        lane_offset): the lane's arrivals are drawn without them, so they keep no headway to
        a fixed vehicle and may overlap it (their loads then add up on the deck)."""
        out = []
        for i, v in enumerate(vehicles):
            for ln in self.lanes:
                if ln.direction == v.direction and abs(ln.lane_offset - v.lane_offset) < 0.5:
                    out.append(f"vehicles[{i}]: drives in traffic lane {ln.name!r} (same "
                               "direction, lane_offset within 0.5 m): the lane's arrivals keep "
                               "no headway to it and may overlap it; give it its own "
                               "lane_offset to keep them apart")
        return out

    def template_names(self) -> list[str]:
        return [t.name for t in self.templates]

    def physics_lanes(self, start_hour: float) -> list:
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


def _fleet(ln: Lane, tpl: dict):
    if not ln.fleet:
        raise ValueError("fleet: give at least one template weight")
    names = list(ln.fleet)
    return _pt().Fleet(tuple(tpl[n] for n in names), tuple(ln.fleet[n] for n in names))


def _lane_physics(ln: Lane, tpl: dict, start_hour: float):
    return _pt().Lane(ln.name, ln.direction, ln.rate_profile(start_hour), _fleet(ln, tpl),
                   ln.min_headway, ln.no_overtaking)


__all__ = ["Distribution", "CarTemplate", "TruckTemplate", "Template", "Lane", "Traffic",
           "read_rate_csv"]
