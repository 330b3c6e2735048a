"""Figures for vbi_ros (matplotlib, Agg backend, no pyplot state). :mod:`.style` holds the
shared look; one module per kind of figure (e.g. :mod:`.modes`)."""

# the public submodules (imported on use, not here)
__all__ = ["data", "modes", "runs", "style"]
