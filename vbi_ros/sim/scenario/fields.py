"""Field types and the base model every scenario model derives from (SI units; a bool is
never accepted as a number)."""
from __future__ import annotations

from typing import Annotated, Any

from annotated_types import Ge, Gt, Lt
from pydantic import BaseModel, BeforeValidator, ConfigDict, StringConstraints
from pydantic_core import PydanticCustomError

#: positions closer than this (m) are "the same place" (crack on a support, duplicate cracks);
#: far below any physical crack width (the paper's cracks are 0.2 mm wide). The scenario's
#: tolerance, passed to the physics position rules (crack.check_position,
#: beam.check_support_position), which never take less than their own 1e-9 L
POSITION_TOL = 1e-6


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
                              use_attribute_docstrings=False, defer_build=True)
