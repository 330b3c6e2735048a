"""The JSON Schema of a scenario file, generated from the models
(committed as msg_schemas/scenario.schema.json; a test checks it is current)."""
from __future__ import annotations

import json
from pathlib import Path

from vbi_ros.sim.scenario.model import Scenario

SCHEMA_ID = "https://github.com/vbi-ros/vbi_ros/msg_schemas/scenario.schema.json"


def json_schema() -> dict:
    """The JSON Schema (draft 2020-12) of a scenario file."""
    schema = Scenario.model_json_schema(by_alias=True, mode="validation")
    return {"$schema": "https://json-schema.org/draft/2020-12/schema", "$id": SCHEMA_ID, **schema}


def json_schema_text() -> str:
    """:func:`json_schema` as the text committed to msg_schemas/scenario.schema.json."""
    return json.dumps(json_schema(), indent=2, ensure_ascii=False) + "\n"


def default_schema_path() -> Path:
    """msg_schemas/scenario.schema.json of the source tree."""
    return Path(__file__).resolve().parents[3] / "msg_schemas" / "scenario.schema.json"


def write_json_schema(path: str | Path | None = None) -> Path:
    """Write the JSON Schema (default: msg_schemas/scenario.schema.json); returns the path."""
    p = Path(path) if path is not None else default_schema_path()
    p.write_text(json_schema_text(), encoding="utf-8")
    return p
