"""Loading: shipped presets, YAML files and parsed mappings to a validated :class:`Scenario`."""
from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Iterable

from pydantic import ValidationError

from vbi_ros import _files, _yaml
from vbi_ros.errors import ConfigError
from vbi_ros.scenarios import list_presets  # its home: no pydantic for `list`
from vbi_ros.scenarios import preset_dir as _preset_dir
from vbi_ros.sim.scenario.messages import ScenarioError, format_errors
from vbi_ros.sim.scenario.model import Scenario
from vbi_ros.sim.scenario.overrides import apply_overrides
from vbi_ros.sim.scenario.yaml_io import _parse_yaml

DEFAULT_PRESET = "default"


def preset_text(name: str) -> str:
    """The YAML text (with comments) of a shipped preset."""
    names = list_presets()
    if name not in names:
        raise ConfigError(f"unknown scenario preset {name!r} (presets: {', '.join(names)})")
    return (_preset_dir() / f"{name}.yaml").read_text(encoding="utf-8")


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
