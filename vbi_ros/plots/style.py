"""One look for every vbi_ros figure: Agg canvas (no display, no pyplot global state), sizes,
fonts and colours. Use ``new_figure(...)`` to make a figure and ``save(fig, path)`` to write it;
draw inside ``with style():`` so the rc settings apply.

    from vbi_ros.plots.style import new_figure, save, style, COLORS
    with style():
        fig, axes = new_figure(2, 1)
        axes[0].plot(x, y, color=COLORS["cracked"])
    save(fig, "out.png")
"""
from __future__ import annotations

import contextlib
from pathlib import Path

import matplotlib
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.rcsetup import cycler

from vbi_ros.errors import ConfigError

__all__ = ["WIDTH", "ROW_HEIGHT", "DPI", "COLORS", "CYCLE", "RC", "style", "new_figure", "save"]

#: figure width for one column of a report, inches; height per subplot row, inches
WIDTH = 6.5
ROW_HEIGHT = 2.2
DPI = 150

#: named colours (colour-blind-safe Okabe-Ito palette)
COLORS = {
    "intact": "#0072B2",     # blue
    "cracked": "#D55E00",    # vermillion
    "fe": "#009E73",         # green
    "reference": "#000000",  # black
    "crack": "#CC79A7",      # purple: crack markers
    "support": "#555555",    # grey: support markers
    "vehicle": "#E69F00",    # orange
    "sensor": "#56B4E9",     # sky blue
}
#: cycle for several series of the same kind
CYCLE = ["#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#F0E442", "#000000"]

RC = {
    "font.size": 9,
    "axes.titlesize": 9,
    "axes.labelsize": 9,
    "legend.fontsize": 8,
    "xtick.labelsize": 8,
    "ytick.labelsize": 8,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "grid.linewidth": 0.5,
    "lines.linewidth": 1.3,
    "axes.prop_cycle": cycler(color=CYCLE),
    "savefig.dpi": DPI,
    "savefig.bbox": "tight",
    "figure.dpi": DPI,
}


@contextlib.contextmanager
def style():
    """Context in which figures get the shared rc settings."""
    with matplotlib.rc_context(RC):
        yield


def new_figure(nrows: int = 1, ncols: int = 1, width: float = WIDTH,
               height: float | None = None, sharex: bool = False, squeeze: bool = False):
    """(figure, axes array (nrows, ncols) unless squeeze) on an Agg canvas."""
    fig = Figure(figsize=(width, height if height is not None else ROW_HEIGHT * nrows),
                 layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(nrows, ncols, sharex=sharex, squeeze=squeeze)
    return fig, axes


def save(fig: Figure, path) -> Path:
    """Write ``fig`` to ``path`` (format from the suffix, e.g. .png, .pdf, .svg)."""
    path = Path(path)
    if path.parent and not path.parent.exists():
        raise ConfigError(f"cannot write {path}: directory {path.parent} does not exist")
    fig.savefig(path)
    return path
