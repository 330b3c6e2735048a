"""Mode-shape figures: intact vs cracked shapes of a beam (like the seed's Figs. 4, 8, 12)."""
from __future__ import annotations

import numpy as np

from vbi_ros.plots.style import COLORS, CYCLE, new_figure, save, style

__all__ = ["plot_modes"]


def plot_modes(series, n_shapes: int = 3, path=None, title: str = "", n_points: int = 1201):
    """Plot the first ``n_shapes`` mode shapes of several beams, one subplot per mode.

    ``series``: list of ``(label, beam, modes)`` (modes: a ModalBasis of that beam). Each shape
    is scaled to a peak |phi| of 1 and, for comparison, signed to correlate positively with
    the first series' shape. Supports are marked with triangles, cracks with dashed lines.
    Returns the figure (and writes it when ``path`` is given)."""
    if not series:
        raise ValueError("plot_modes needs at least one (label, beam, modes) series")
    n_shapes = min(n_shapes, min(m.n_modes for _, _, m in series))
    if n_shapes < 1:
        raise ValueError("n_shapes must be >= 1")
    L = series[0][1].length
    x = np.linspace(0.0, L, n_points)
    with style():
        fig, axes = new_figure(n_shapes, 1, sharex=True)
        axes = axes[:, 0]
        ref = None
        for k, (label, beam, modes) in enumerate(series):
            phi = modes.shape(x)[:n_shapes]
            phi = phi / np.abs(phi).max(axis=1, keepdims=True)
            if ref is None:
                ref = phi
            else:
                phi = phi * np.sign(np.sum(phi * ref, axis=1, keepdims=True) + 1e-300)
            color = (COLORS["intact"] if not beam.cracks else COLORS["cracked"]) \
                if len(series) <= 2 else CYCLE[k % len(CYCLE)]
            ls = "--" if (not beam.cracks and len(series) > 1) else "-"
            for i, ax in enumerate(axes):
                ax.plot(x, phi[i], ls, color=color,
                        label=f"{label}: {modes.omega[i]:.2f} rad/s")
        for i, ax in enumerate(axes):
            beam = series[-1][1]
            for s in beam.supports:
                ax.plot([s], [0.0], marker="^", color=COLORS["support"], ms=6, ls="none",
                        clip_on=False)
            for c in beam.cracks:
                ax.axvline(c.x, color=COLORS["crack"], ls=":", lw=1.0)
            ax.set_ylabel(f"mode {i + 1}\nφ / max|φ|")
            ax.set_ylim(-1.15, 1.15)
            ax.legend(loc="upper right", frameon=False)
        axes[-1].set_xlabel("x (m)")
        axes[-1].set_xlim(0.0, L)
        if title:
            axes[0].set_title(title)
    if path is not None:
        save(fig, path)
    return fig
