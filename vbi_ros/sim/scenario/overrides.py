"""Command-line overrides: ``--set dotted.path=value`` applied to a parsed scenario."""
from __future__ import annotations

import copy
from typing import Any, Iterable

import yaml

from vbi_ros import _yaml
from vbi_ros.errors import ConfigError
from vbi_ros.sim.scenario.yaml_io import _UniqueKeyLoader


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
