"""Error reporting: :class:`ScenarioError` and pydantic's validation errors as one line per
problem, located by the path a user writes (``vehicles[0].speed: must be > 0, got -3``)."""
from __future__ import annotations

import difflib
import json
import typing
from typing import Annotated, Any, Iterable, Mapping, Union

from pydantic import BaseModel, Tag, ValidationError

from vbi_ros.errors import ConfigError
from vbi_ros.sim.scenario.model import Scenario


class ScenarioError(ConfigError):
    """An invalid scenario; ``problems`` holds one line per problem."""

    def __init__(self, source: str, problems: list[str]):
        self.source = source
        self.problems = list(problems)
        super().__init__(f"invalid scenario {source}: " + "; ".join(self.problems))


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


def _message(e: Mapping[str, Any], loc: tuple) -> str:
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
