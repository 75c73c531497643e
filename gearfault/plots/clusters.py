"""Cluster plots of diagnosed Poincaré sections, like the seed paper's Figs. 22–23.

One panel per section: the points coloured by their diagnosed label — the period set
(periodic, one colour per attractor cluster), fault noise, chaotic noise — with axis labels in
the section's units.  Matplotlib's object API with the Agg canvas (no pyplot); files written
atomically.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from gearfault.fileio import atomic_path

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["COORDINATE_LABELS", "plot_diagnosed_section", "plot_diagnosed_sections"]

COORDINATE_LABELS: dict[str, str] = {
    "y1": "pinion displacement y₁ [m]",
    "v_y1": "pinion velocity ẏ₁ [m/s]",
    "z1": "pinion displacement z₁ [m]",
    "v_z1": "pinion velocity ż₁ [m/s]",
    "y2": "gear displacement y₂ [m]",
    "v_y2": "gear velocity ẏ₂ [m/s]",
    "z2": "gear displacement z₂ [m]",
    "v_z2": "gear velocity ż₂ [m/s]",
    "x": "transmission error x [m]",
    "v_x": "transmission error rate ẋ [m/s]",
}
_COLOURS = {"fault": "#d62728", "chaotic": "#7f7f7f"}
_PERIOD_COLOURS = ("#1f77b4", "#2ca02c", "#9467bd", "#17becf", "#bcbd22", "#8c564b")


def _label(name: str) -> str:
    return COORDINATE_LABELS.get(name, f"{name} [unit not stated by the data]")


def plot_diagnosed_section(
    ax: Axes,
    points: ArrayLike,
    labels: ArrayLike,
    clusters: ArrayLike | None = None,
    *,
    coordinates: Sequence[str] = ("y1", "v_y1"),
    title: str = "",
) -> Axes:
    """Draw one diagnosed section on ``ax``.

    Parameters
    ----------
    ax : matplotlib Axes
    points : array_like, shape (n, 2)
        Section points [coordinate units].
    labels : array_like of str, shape (n,)
        ``periodic`` / ``fault`` / ``chaotic``.
    clusters : array_like of int, shape (n,), optional
        Attractor cluster of each periodic point (colours the period clusters apart).
    coordinates : (str, str)
        Names of the two coordinates (axis labels with units).
    title : str
        Panel title.
    """
    p = np.asarray(points, dtype=np.float64)
    lab = np.asarray(labels).astype(str)
    if p.ndim != 2 or p.shape[1] != 2 or lab.shape[0] != p.shape[0]:
        raise ValueError(
            f"points must have shape (n, 2) with one label each, got {p.shape} and {lab.shape}"
        )
    clu = np.zeros(p.shape[0], dtype=int) if clusters is None else np.asarray(clusters)
    per = lab == "periodic"
    for k, c in enumerate(np.unique(clu[per])):
        sel = per & (clu == c)
        name = "period cluster" if k == 0 else None
        ax.scatter(
            p[sel, 0],
            p[sel, 1],
            s=12,
            color=_PERIOD_COLOURS[k % len(_PERIOD_COLOURS)],
            label=name,
            zorder=2,
        )
    for kind, text in (("fault", "fault noise"), ("chaotic", "chaotic noise")):
        sel = lab == kind
        if sel.any():
            ax.scatter(
                p[sel, 0], p[sel, 1], s=14, color=_COLOURS[kind], marker="x", label=text, zorder=3
            )
    ax.set_xlabel(_label(coordinates[0]))
    ax.set_ylabel(_label(coordinates[1]))
    ax.ticklabel_format(axis="both", style="sci", scilimits=(-3, 3))
    if title:
        ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7, loc="best")
    return ax


def plot_diagnosed_sections(
    sections: Sequence[dict[str, Any]],
    path: str | os.PathLike[str] | None = None,
    *,
    coordinates: Sequence[str] = ("y1", "v_y1"),
    columns: int = 3,
    suptitle: str = "",
) -> Figure:
    """A grid of diagnosed sections; written to ``path`` (png/pdf/svg) when given.

    Parameters
    ----------
    sections : sequence of dict
        Each with ``points`` (n, 2), ``labels`` (n,), optionally ``clusters`` and ``title``.
    path : path-like, optional
        Output file (atomic write); the format follows the suffix.
    coordinates : (str, str)
        Coordinate names (axis labels).
    columns : int
        Panels per row.
    suptitle : str
        Figure title.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    if not sections:
        raise ValueError("sections is empty: nothing to plot")
    cols = max(1, min(int(columns), len(sections)))
    rows = math.ceil(len(sections) / cols)
    fig = Figure(figsize=(4.0 * cols, 3.4 * rows), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(rows, cols, squeeze=False)
    for k, sec in enumerate(sections):
        plot_diagnosed_section(
            axes[k // cols][k % cols],
            sec["points"],
            sec["labels"],
            sec.get("clusters"),
            coordinates=coordinates,
            title=str(sec.get("title", "")),
        )
    for k in range(len(sections), rows * cols):
        axes[k // cols][k % cols].set_visible(False)
    if suptitle:
        fig.suptitle(suptitle)
    if path is not None:
        dest = Path(path)
        fmt = dest.suffix.lstrip(".").lower()
        if fmt not in ("png", "pdf", "svg"):
            raise ValueError(f"plot file {dest} must end in .png, .pdf or .svg")
        with atomic_path(dest) as tmp:
            fig.savefig(tmp, dpi=130, format=fmt)
    return fig
