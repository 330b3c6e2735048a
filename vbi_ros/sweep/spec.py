"""Sweep files: a base scenario and the parameters to vary, validated like scenarios.

A sweep file (YAML, SI units as in the scenario it varies)::

    version: 1
    name: crack-study
    base: ../tests/data/small.yaml   # preset name, or a scenario file (relative to this file)
    set: [solver.duration=2.0]        # fixed --set overrides applied to every run
    seed: 42                          # sweep seed: every run's seeds derive from it
    seed_paths: [seed]                # scenario paths that get a per-run derived seed
    grid:                             # Cartesian product of axes
      cracks.0.x: [5.0, 10.0, 15.0]               # explicit values (any YAML, even mappings)
      vehicles.0.speed: {start: 15, stop: 25, num: 3}   # linspace, both ends included
      cracks.0.depth: {start: 0.1, stop: 0.3, step: 0.1}  # start + k*step up to stop
    zip:                              # one more axis: these lists vary together
      road.class: [A, B]
      road.seed: [1, 2]
    random:                           # per grid point, `samples` independent draws
      samples: 4
      params:
        sensors.0.noise.density: {uniform: [1.0e-4, 5.0e-4]}
        cracks.0.depth: {loguniform: [0.05, 0.4]}
        vehicles.0.entry_time: {normal: [0.5, 0.1]}   # mean, standard deviation
        road.seed: {integers: [0, 1000]}             # both ends included
        road.class: {choice: [A, B, C]}

Paths are the ``--set`` dotted paths of the scenario schema (``vehicles.0.speed``). A path may
appear in only one of grid / zip / random / seed_paths / set.

Public API::

    load_sweep(path) -> SweepSpec           # ConfigError naming each problem
    sweep_from_dict(data, source, base_dir) -> SweepSpec
    SweepSpec.base_data() -> dict           # the base scenario (set overrides applied), validated
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Literal, Union

import yaml
from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    PrivateAttr,
    ValidationError,
    field_validator,
    model_validator,
)

from vbi_ros.errors import ConfigError
from vbi_ros.sim import scenario as sc

#: relative tolerance for a range's last point to count as reaching `stop` (float round-off of
#: start + k*step; far below any meaningful parameter resolution)
RANGE_TOL = 1e-9


class _M(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)


class Range(_M):
    """Evenly spaced values: ``num`` points from start to stop (both included), or
    ``start + k*step`` for k = 0, 1, ... while <= stop (stop included if reached)."""

    start: float
    stop: float
    num: int | None = Field(default=None, ge=1)
    step: float | None = Field(default=None, gt=0)

    @model_validator(mode="after")
    def _one(self) -> "Range":
        if (self.num is None) == (self.step is None):
            raise ValueError("a range needs exactly one of num (count) or step (> 0)")
        if self.stop < self.start:
            raise ValueError(f"range stop {self.stop:g} must be >= start {self.start:g}")
        if self.num == 1 and self.stop != self.start:
            raise ValueError("num 1 needs start == stop")
        return self

    def values(self) -> list[float]:
        """The range's values, in order."""
        if self.num is not None:
            if self.num == 1:
                return [self.start]
            d = (self.stop - self.start) / (self.num - 1)
            return [self.stop if k == self.num - 1 else self.start + k * d for k in range(self.num)]
        step = self.step
        assert step is not None   # exactly one of num, step (_one)
        n = math.floor((self.stop - self.start) / step * (1 + RANGE_TOL) + RANGE_TOL) + 1
        return [self.start + k * step for k in range(n)]


GridAxis = Union[Range, list[Any]]


class Draw(_M):
    """One random distribution (exactly one key): uniform [lo, hi), loguniform [lo, hi) (lo > 0),
    normal [mean, std], integers [lo, hi] (both included), choice [v1, v2, ...]."""

    uniform: list[float] | None = None
    loguniform: list[float] | None = None
    normal: list[float] | None = None
    integers: list[int] | None = None
    choice: list[Any] | None = None

    @model_validator(mode="after")
    def _check(self) -> "Draw":
        given = [k for k in ("uniform", "loguniform", "normal", "integers", "choice")
                 if getattr(self, k) is not None]
        if len(given) != 1:
            raise ValueError("give exactly one of uniform, loguniform, normal, integers, choice; "
                             f"got {', '.join(given) or 'none'}")
        k = given[0]
        v = getattr(self, k)
        if k == "choice":
            if not v:
                raise ValueError("choice needs at least one value")
            return self
        if len(v) != 2:
            raise ValueError(f"{k} needs two numbers [{'mean, std' if k == 'normal' else 'lo, hi'}], "
                             f"got {len(v)}")
        a, b = v
        if k == "normal":
            if not b > 0:
                raise ValueError(f"normal standard deviation must be > 0, got {b:g}")
        elif k == "integers":
            if b < a:
                raise ValueError(f"integers [lo, hi] needs hi >= lo, got [{a}, {b}]")
        else:
            if not b > a:
                raise ValueError(f"{k} [lo, hi] needs hi > lo, got [{a:g}, {b:g}]")
            if k == "loguniform" and not a > 0:
                raise ValueError(f"loguniform needs lo > 0, got {a:g}")
        return self

    @property
    def kind(self) -> str:
        return next(k for k in ("uniform", "loguniform", "normal", "integers", "choice")
                    if getattr(self, k) is not None)


class RandomSpec(_M):
    """``samples`` independent draws of every parameter (per grid point)."""

    samples: int = Field(ge=1)
    params: dict[str, Draw] = Field(min_length=1)


class SweepSpec(_M):
    """A validated sweep file (see the module docstring)."""

    version: Literal[1] = 1
    name: str = ""
    description: str = ""
    base: str = Field(min_length=1)
    set: list[str] = []
    seed: int = Field(default=0, ge=0)
    seed_paths: list[str] = ["seed"]
    grid: dict[str, GridAxis] = {}
    zip: dict[str, list[Any]] = {}
    random: RandomSpec | None = None
    compression: Literal["none", "zstd_fast", "zstd_small"] = "none"
    #: directory that relative `base` paths are taken from (the sweep file's folder)
    _base_dir: str = PrivateAttr(".")
    #: where the sweep came from (file path), for messages
    _source: str = PrivateAttr("<dict>")

    @field_validator("seed", mode="before")
    @classmethod
    def _no_bool_seed(cls, v):
        if isinstance(v, bool):
            raise ValueError("seed must be an integer >= 0, got a boolean")
        return v

    @field_validator("grid")
    @classmethod
    def _grid_values(cls, v: dict) -> dict:
        for path, axis in v.items():
            vals = axis.values() if isinstance(axis, Range) else axis
            if not vals:
                raise ValueError(f"grid {path}: needs at least one value")
            # Python equality: 5 and 5.0 are the same value for a scenario
            dup = next((_canon(x) for i, x in enumerate(vals) if x in vals[:i]), None)
            if dup is not None:
                raise ValueError(f"grid {path}: value {dup} appears twice (runs would repeat)")
        return v

    @model_validator(mode="after")
    def _paths(self) -> "SweepSpec":
        if self.zip:
            lens = {p: len(v) for p, v in self.zip.items()}
            if len(set(lens.values())) != 1 or 0 in lens.values():
                raise ValueError("zip lists must all have the same non-zero length, got "
                                 + ", ".join(f"{p}: {n}" for p, n in lens.items()))
            rows = [[v[i] for v in self.zip.values()] for i in range(next(iter(lens.values())))]
            dup = next((_canon(r) for i, r in enumerate(rows) if r in rows[:i]), None)
            if dup is not None:
                raise ValueError(f"zip row {dup} appears twice (runs would repeat)")
        groups = {"grid": list(self.grid), "zip": list(self.zip),
                  "random": list(self.random.params) if self.random else [],
                  "seed_paths": list(self.seed_paths),
                  "set": [s.partition("=")[0].strip() for s in self.set]}
        owner: dict[str, str] = {}
        for g, paths in groups.items():
            for p in paths:
                if g != "set":
                    _check_path_syntax(p, g)
                norm = _norm(p)
                if norm in owner:
                    raise ValueError(f"path {p!r} is in both {owner[norm]} and {g} (allowed in one)")
                owner[norm] = g
        return self

    # -- derived ---------------------------------------------------------------------------
    @property
    def source(self) -> str:
        """Where the sweep came from (its file path), for messages."""
        return self._source

    @property
    def base_dir(self) -> str:
        """The folder relative ``base`` paths are taken from."""
        return self._base_dir

    def param_paths(self) -> list[str]:
        """Varied paths, in manifest-column order: grid, zip, random."""
        return list(self.grid) + list(self.zip) + (list(self.random.params) if self.random else [])

    def n_runs(self) -> int:
        """Number of runs the sweep plans."""
        n = 1
        for axis in self.grid.values():
            n *= len(axis.values() if isinstance(axis, Range) else axis)
        if self.zip:
            n *= len(next(iter(self.zip.values())))
        return n * (self.random.samples if self.random else 1)

    def base_data(self) -> dict:
        """The base scenario, with ``set`` applied, as a resolved dict (every default filled in).
        ConfigError if the base or a ``set`` override is invalid."""
        path = Path(self.base)
        if not path.is_absolute() and (Path(self._base_dir) / path).is_file():
            path = Path(self._base_dir) / path
        name = str(path) if path.is_file() else self.base
        try:
            scn = sc.load_scenario(name, overrides=self.set)
        except ConfigError as exc:
            raise ConfigError(f"{self._source}: base: {exc}") from None
        return scn.resolved_dict()

    def check_paths(self, base: dict) -> None:
        """ConfigError unless every varied / seed path exists in the resolved base scenario."""
        for p in self.param_paths() + list(self.seed_paths):
            problem = _path_problem(base, p)
            if problem:
                raise ConfigError(f"{self._source}: path {p!r}: {problem}")


def _canon(v: Any) -> str:
    import json

    return json.dumps(v, sort_keys=True, default=str)


def _norm(path: str) -> str:
    return ".".join(p.strip() for p in path.strip().split("."))


def _check_path_syntax(path: str, where: str) -> None:
    if not path or any(not part.strip() for part in path.split(".")):
        raise ValueError(f"{where}: {path!r} is not a dotted path like vehicles.0.speed")
    sc.parse_override(f"{path}=0")


def _path_problem(data: Any, path: str) -> str | None:
    """Why ``path`` does not name a value in ``data`` (None if it does)."""
    import difflib

    node = data
    parts = [int(p) if p.isdigit() else p for p in path.split(".")]
    for depth, part in enumerate(parts):
        here = ".".join(map(str, parts[:depth])) or "(top level)"
        if isinstance(node, list):
            if not isinstance(part, int):
                return f"{here} is a list; index it with a number"
            if part >= len(node):
                return f"{here} has {len(node)} item(s), no index {part}"
            node = node[part]
        elif isinstance(node, dict):
            if part not in node:
                keys = [str(k) for k in node]
                close = difflib.get_close_matches(str(part), keys, n=1)
                hint = f" (did you mean {close[0]!r}?)" if close else ""
                return f"{here} has no key {part!r}{hint}; keys: {', '.join(keys)}"
            node = node[part]
        else:
            return f"{here} is {node!r}, not a mapping or list"
    return None


def _format(exc: ValidationError) -> list[str]:
    out = []
    for e in exc.errors(include_url=False):
        loc = ".".join(str(c) for c in e["loc"] if c not in ("list[any]",)) or "(top level)"
        loc = loc.replace("function-after[_one(), Range]", "range")
        msg = e["msg"].removeprefix("Value error, ")
        if e["type"] == "extra_forbidden":
            msg = "unknown key"
        line = f"{loc}: {msg}"
        if line not in out:
            out.append(line)
    return out


def sweep_from_dict(data: Any, source: str = "<dict>", base_dir: str | Path = ".") -> SweepSpec:
    """Validate a parsed sweep file; ConfigError lists every problem on one line."""
    if not isinstance(data, dict):
        raise ConfigError(f"{source}: a sweep file must be a YAML mapping, got {type(data).__name__}")
    try:
        spec = SweepSpec.model_validate(data)
    except ValidationError as exc:
        raise ConfigError(f"invalid sweep {source}: " + "; ".join(_format(exc))) from None
    spec._base_dir, spec._source = str(base_dir), source
    return spec


def load_sweep(path: str | Path) -> SweepSpec:
    """Load and validate a sweep YAML file (relative ``base`` paths: from the file's folder)."""
    p = Path(path)
    if not p.is_file():
        raise ConfigError(f"sweep file not found: {path}")
    try:
        data = yaml.load(p.read_text(encoding="utf-8"), Loader=sc._UniqueKeyLoader)  # noqa: S506
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f":{mark.line + 1}:{mark.column + 1}" if mark is not None else ""
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise ConfigError(f"{path}{where}: YAML syntax error: {problem}") from None
    return sweep_from_dict(data, str(path), p.resolve().parent)


__all__ = ["SweepSpec", "Range", "Draw", "RandomSpec", "load_sweep", "sweep_from_dict"]
