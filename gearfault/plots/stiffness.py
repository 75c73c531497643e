"""Mesh-stiffness figures: any set of tables, and the seed paper's Fig. 5.

Matplotlib is used through its object API with the Agg canvas (no pyplot, no global backend
change); every file is written through :func:`gearfault.fileio.atomic_path`.
"""

from __future__ import annotations

import math
import os
import textwrap
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Literal

import numpy as np

from gearfault.fileio import atomic_path
from gearfault.params import Crack, GearPair, MeshOptions, paper_pair
from gearfault.simulator.mesh.table import StiffnessTable

TITLE_WIDTH = 110
"""Characters per title line of :func:`plot_stiffness` (its 8-inch figure at 9 pt)."""

__all__ = [
    "FIGURE5_ANGLE_CASES",
    "FIGURE5_DEPTH_CASES",
    "figure5",
    "figure5_tables",
    "plot_stiffness",
    "save_figure",
]

XAxis = Literal["degrees", "mesh_periods"]

FIGURE5_DEPTH_CASES: tuple[tuple[float, float], ...] = (
    (0.0, 20.0),
    (1e-3, 20.0),
    (2e-3, 20.0),
    (3e-3, 20.0),
)
"""Table 2 of the paper: (q [m], ν [deg]); q = 0 is the healthy pair."""

FIGURE5_ANGLE_CASES: tuple[tuple[float, float], ...] = (
    (0.0, 20.0),
    (1e-3, 15.0),
    (1e-3, 30.0),
    (1e-3, 50.0),
)
"""Table 3 of the paper: (q [m], ν [deg])."""

_COLOURS = ("black", "tab:blue", "tab:orange", "tab:red", "tab:green", "tab:purple")


def _label(depth: float, angle_deg: float) -> str:
    if depth == 0.0:
        return "healthy"
    return f"q = {depth * 1e3:g} mm, ν = {angle_deg:g}°"


def figure5_tables(
    pair: GearPair | None = None, options: MeshOptions | None = None
) -> dict[str, dict[str, StiffnessTable]]:
    """The stiffness tables of Fig. 5: ``{"depth": {label: table}, "angle": {...}}``.

    The crack is on pinion tooth 0; the healthy table is computed once and shared.
    """
    from gearfault.simulator.mesh.stiffness import mesh_stiffness

    pair = pair or paper_pair()
    options = options or MeshOptions()
    cache: dict[tuple[float, float], StiffnessTable] = {}

    def table(depth: float, angle_deg: float) -> StiffnessTable:
        key = (0.0, 0.0) if depth == 0.0 else (depth, angle_deg)
        if key not in cache:
            crack = None if depth == 0.0 else Crack(depth=depth, angle=math.radians(angle_deg))
            cache[key] = mesh_stiffness(pair, crack, options)
        return cache[key]

    return {
        "depth": {_label(q, a): table(q, a) for q, a in FIGURE5_DEPTH_CASES},
        "angle": {_label(q, a): table(q, a) for q, a in FIGURE5_ANGLE_CASES},
    }


def _x_values(table: StiffnessTable, x_axis: XAxis) -> tuple[np.ndarray, str]:
    if x_axis == "degrees":
        return np.degrees(table.angle), "pinion angle [deg]"
    if x_axis == "mesh_periods":
        return table.angle * table.pinion_teeth / (2.0 * math.pi), "pinion angle [mesh periods]"
    raise ValueError(f"x_axis = {x_axis!r}; choose 'degrees' or 'mesh_periods'")


def _draw(
    ax: object,
    tables: Mapping[str, StiffnessTable],
    x_axis: XAxis,
    window: tuple[float, float] | None,
) -> None:
    """Draw each table; with a ``window`` the curves are extended periodically over one
    revolution on either side so that a window across angle 0 is continuous."""
    xlabel = ""
    for i, (label, table) in enumerate(tables.items()):
        x, xlabel = _x_values(table, x_axis)
        y = table.stiffness / 1e8
        if window is not None:
            period = x[1] * x.size
            x = np.concatenate((x - period, x, x + period))
            y = np.concatenate((y, y, y))
        ax.plot(  # type: ignore[attr-defined]
            x, y, color=_COLOURS[i % len(_COLOURS)], lw=1.1, label=label
        )
    ax.set_xlabel(xlabel)  # type: ignore[attr-defined]
    ax.set_ylabel("mesh stiffness [10⁸ N/m]")  # type: ignore[attr-defined]
    if window is not None:
        ax.set_xlim(*window)  # type: ignore[attr-defined]
    ax.grid(True, lw=0.3, alpha=0.6)  # type: ignore[attr-defined]
    ax.legend(fontsize=7, loc="lower right")  # type: ignore[attr-defined]


def save_figure(
    fig: object, path: str | os.PathLike[str], extra_formats: Sequence[str] = ()
) -> list[Path]:
    """Save a matplotlib figure to ``path`` and to the same stem with ``extra_formats``
    (e.g. ``("svg", "pdf")``), each atomically; returns the paths written."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(fig)  # type: ignore[arg-type]
    dest = Path(path)
    if not dest.suffix:
        raise ValueError(f"figure path {str(dest)!r} needs an extension such as .png")
    written = []
    for target in [dest] + [dest.with_suffix("." + f.lstrip(".")) for f in extra_formats]:
        with atomic_path(target) as tmp:
            fig.savefig(tmp, dpi=150, format=target.suffix.lstrip("."))  # type: ignore[attr-defined]
        written.append(target)
    return written


def plot_stiffness(
    tables: Mapping[str, StiffnessTable],
    path: str | os.PathLike[str],
    *,
    title: str | None = None,
    x_axis: XAxis = "degrees",
    window: tuple[float, float] | None = None,
    extra_formats: Sequence[str] = ("svg",),
) -> list[Path]:
    """Plot stiffness tables (one curve each, by colour with a legend) and save the figure.

    Parameters
    ----------
    tables : mapping of label to StiffnessTable
    path : path-like
        Output file (its extension chooses the format, e.g. ``.png``).
    title : str or None
        Title above the axes, wrapped at :data:`TITLE_WIDTH` characters.
    x_axis : {"degrees", "mesh_periods"}
        Pinion angle unit of the x axis.
    window : (float, float) or None
        x-axis limits in the chosen unit [deg or mesh periods, as ``x_axis``].
    extra_formats : sequence of str
        Further formats saved next to ``path`` (default SVG).

    Returns
    -------
    list of Path
        The files written.
    """
    from matplotlib.figure import Figure

    if not tables:
        raise ValueError("plot_stiffness: no tables to plot")
    fig = Figure(figsize=(8.0, 3.6), layout="constrained")
    ax = fig.add_subplot(1, 1, 1)
    _draw(ax, tables, x_axis, window)
    if title:  # wrapped to the figure's width (≈ 110 characters at 9 pt on 8 inches)
        ax.set_title(textwrap.fill(title, TITLE_WIDTH), fontsize=9)
    return save_figure(fig, path, extra_formats)


def _fault_window(table: StiffnessTable) -> tuple[float, float]:
    """Pinion-angle window [deg] around the engagement of the marked (cracked) tooth, with one
    mesh period of margin on each side."""
    step = 360.0 / table.pinion_teeth
    marked = table.components.get("marked_pair")
    if marked is None or not np.any(marked > 0):
        return (-step, 5.0 * step)
    x = np.degrees(table.angle)
    active = x[marked > 0]
    active = np.where(active > 180.0, active - 360.0, active)  # tooth 0 engages near 0°
    return (float(active.min()) - step, float(active.max()) + step)


def figure5(
    path: str | os.PathLike[str],
    pair: GearPair | None = None,
    options: MeshOptions | None = None,
    extra_formats: Sequence[str] = ("svg", "pdf"),
    tables: Mapping[str, Mapping[str, StiffnessTable]] | None = None,
) -> list[Path]:
    """The seed paper's Fig. 5: TVMS of the healthy and cracked pair.

    Top row: healthy and q = 1, 2, 3 mm at ν = 20° (Table 2); bottom row: q = 1 mm at
    ν = 15°, 30°, 50° (Table 3).  Left: one pinion revolution; right: zoom on the cracked
    tooth's engagement.  Cases by colour with a legend; x in degrees of pinion rotation,
    y in 10⁸ N/m (transverse line of action).  Saved to ``path`` plus ``extra_formats``
    (default SVG and PDF).  ``tables`` may pass precomputed :func:`figure5_tables`.
    """
    from matplotlib.figure import Figure

    data = tables if tables is not None else figure5_tables(pair, options)
    fig = Figure(figsize=(11.0, 6.5), layout="constrained")
    axes = fig.subplots(2, 2, width_ratios=(2.2, 1.0))
    rows = (("depth", "crack depth (ν = 20°)"), ("angle", "crack angle (q = 1 mm)"))
    for r, (key, what) in enumerate(rows):
        group = data[key]
        cracked = [t for t in group.values() if "crack q=" in t.description]
        window = _fault_window(cracked[0] if cracked else next(iter(group.values())))
        _draw(axes[r][0], group, "degrees", None)
        axes[r][0].set_xlim(0.0, 360.0)
        axes[r][0].set_title(f"({'ab'[r]}) one pinion revolution: {what}", fontsize=9)
        _draw(axes[r][1], group, "degrees", window)
        axes[r][1].set_title("zoom: the cracked tooth in mesh", fontsize=9)
    fig.suptitle(
        "Time-varying mesh stiffness of the healthy and cracked helical pair (Fig. 5)",
        fontsize=10,
    )
    return save_figure(fig, path, extra_formats)
