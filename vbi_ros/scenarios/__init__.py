"""The shipped scenario presets: the YAML files in this folder (read by
:mod:`vbi_ros.sim.scenario`). Imports nothing heavy, so ``vbi-ros scenario list`` is quick."""
from __future__ import annotations

from importlib import resources

__all__ = ["preset_dir", "list_presets"]


def preset_dir():
    """This folder (a :mod:`importlib.resources` traversable)."""
    return resources.files(__name__)


def list_presets() -> list[str]:
    """Names of the shipped scenario presets."""
    return sorted(p.name[:-5] for p in preset_dir().iterdir() if p.name.endswith(".yaml"))
