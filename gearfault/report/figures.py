"""Figures of the report, as PNG bytes in memory.

The library's own plotting functions draw the stiffness curves, bifurcation diagrams and
four-panel responses; this module only turns their matplotlib figures into PNG bytes and
draws the few report-only views (labelled section points, confusion matrices, indicator
trends).  Matplotlib's object API with the Agg canvas: no pyplot, no global backend change.
"""

from __future__ import annotations

import io
import math
import tempfile
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from matplotlib.figure import Figure as MplFigure

    from gearfault.simulator.mesh.table import StiffnessTable

__all__ = [
    "LABEL_COLOURS",
    "REPORT_DPI",
    "confusion_grid_png",
    "confusion_matrix_png",
    "figure_png",
    "indicator_trend_png",
    "labelled_sections_png",
    "stiffness_png",
]

REPORT_DPI = 90
"""Resolution of the embedded figures [dots per inch] (keeps the file a few MB)."""

LABEL_COLOURS: dict[str, str] = {
    "periodic": "tab:blue",
    "fault": "tab:orange",
    "chaotic": "tab:red",
    "healthy": "tab:blue",
    "faulty": "tab:orange",
}
"""Colours of the point labels (periodic / fault / chaotic) and run labels."""


def figure_png(fig: MplFigure, dpi: int = REPORT_DPI) -> bytes:
    """The PNG bytes of a matplotlib figure (drawn on an Agg canvas)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(fig)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    return buf.getvalue()


def stiffness_png(tables: Mapping[str, StiffnessTable], title: str | None = None) -> bytes:
    """Stiffness tables overlaid over one pinion revolution
    (:func:`gearfault.plots.stiffness.plot_stiffness`), as PNG bytes."""
    from gearfault.plots.stiffness import plot_stiffness

    with tempfile.TemporaryDirectory(prefix="gearfault-report-") as tmp:
        target = Path(tmp) / "stiffness.png"
        plot_stiffness(tables, target, title=title, extra_formats=())
        return target.read_bytes()


def labelled_sections_png(
    sections: Sequence[tuple[str, np.ndarray, Sequence[str]]],
    *,
    x_label: str = "pinion y₁ [µm]",
    y_label: str = "pinion ẏ₁ [mm/s]",
    x_factor: float = 1e6,
    y_factor: float = 1e3,
) -> bytes:
    """Poincaré-section points coloured by their label, one panel per section.

    Parameters
    ----------
    sections : sequence of (title, points, labels)
        ``points`` is ``(n, 2)`` in SI (m, m/s by default); ``labels`` one of
        ``periodic``/``fault``/``chaotic`` per point.
    x_label, y_label : str
        Axis labels (with their units).
    x_factor, y_factor : float
        SI value × factor is plotted (default µm and mm/s) [display unit per SI unit].
    """
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D

    n = max(1, len(sections))
    cols = min(3, n)
    rows = math.ceil(n / cols)
    fig = Figure(figsize=(3.6 * cols, 3.2 * rows), layout="constrained")
    axes = fig.subplots(rows, cols, squeeze=False)
    for i, (title, points, labels) in enumerate(sections):
        ax = axes[i // cols][i % cols]
        pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        lab = np.asarray(list(labels), dtype=object)
        for name in ("periodic", "fault", "chaotic"):
            sel = lab == name
            if np.any(sel):
                ax.scatter(
                    pts[sel, 0] * x_factor,
                    pts[sel, 1] * y_factor,
                    s=5,
                    c=LABEL_COLOURS[name],
                    label=f"{name} ({int(sel.sum())})",
                    linewidths=0,
                )
        ax.set_title(title, fontsize=8)
        ax.set_xlabel(x_label, fontsize=8)
        ax.set_ylabel(y_label, fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, loc="best", markerscale=1.5)
    for j in range(len(sections), rows * cols):
        axes[j // cols][j % cols].set_axis_off()
    if not sections:
        axes[0][0].set_axis_off()
    handles = [
        Line2D([], [], linestyle="none", marker="o", color=LABEL_COLOURS[k], label=k)
        for k in ("periodic", "fault", "chaotic")
    ]
    fig.legend(handles=handles, loc="outside lower center", ncols=3, fontsize=8)
    return figure_png(fig)


def confusion_matrix_png(
    matrix: Sequence[Sequence[float]],
    labels: Sequence[str],
    *,
    title: str,
    true_axis: str = "true label",
    predicted_axis: str = "predicted label",
) -> bytes:
    """A confusion matrix as an annotated heat map (counts in every cell; rows = truth)."""
    from matplotlib.figure import Figure

    m = np.asarray(matrix, dtype=np.float64)
    if m.ndim != 2 or m.shape[0] != m.shape[1] or m.shape[0] != len(labels):
        raise ValueError(f"confusion matrix of shape {m.shape} does not match {len(labels)} labels")
    size = 1.2 + 0.75 * len(labels)
    fig = Figure(figsize=(size + 1.2, size), layout="constrained")
    ax = fig.add_subplot(1, 1, 1)
    image = _heat(ax, m, labels, title, fontsize=8)
    ax.set_xlabel(predicted_axis, fontsize=8)
    ax.set_ylabel(true_axis, fontsize=8)
    cbar = fig.colorbar(image, ax=ax, shrink=0.8)
    cbar.set_label("share of the true class [–]", fontsize=7)
    cbar.ax.tick_params(labelsize=7)
    return figure_png(fig)


def _heat(ax: Any, matrix: Any, labels: Sequence[str], title: str, fontsize: float = 7) -> Any:
    """Row-normalised heat map of a confusion matrix with the counts written in the cells."""
    m = np.asarray(matrix, dtype=np.float64)
    totals = m.sum(axis=1, keepdims=True)
    share = np.divide(m, totals, out=np.zeros_like(m), where=totals > 0)
    image = ax.imshow(share, cmap="Blues", vmin=0.0, vmax=1.0)
    for i in range(m.shape[0]):
        for j in range(m.shape[1]):
            ax.text(
                j,
                i,
                f"{int(m[i, j])}" if float(m[i, j]).is_integer() else f"{m[i, j]:.3g}",
                ha="center",
                va="center",
                fontsize=fontsize,
                color="white" if share[i, j] > 0.6 else "black",
            )
    ax.set_xticks(range(len(labels)), labels, fontsize=fontsize, rotation=20)
    ax.set_yticks(range(len(labels)), labels, fontsize=fontsize)
    ax.set_title(title, fontsize=8)
    return image


def confusion_grid_png(
    rows: Sequence[tuple[str, Any, Sequence[str], Any, Sequence[str]]], *, title: str
) -> bytes:
    """Point and section confusion matrices of several methods: one row of two heat maps per
    ``(method, point matrix, point labels, section matrix, section labels)``; rows of a
    matrix are the true labels, colour the share of the true class [–]."""
    from matplotlib.figure import Figure

    if not rows:
        raise ValueError("confusion_grid_png: no matrices to draw")
    fig = Figure(figsize=(6.4, 2.6 * len(rows) + 0.5), layout="constrained")
    axes = fig.subplots(len(rows), 2, squeeze=False)
    images = []
    for i, (name, pm, pl, sm, sl) in enumerate(rows):
        images.append(_heat(axes[i][0], pm, pl, f"{name}: points"))
        _heat(axes[i][1], sm, sl, f"{name}: sections")
        axes[i][0].set_ylabel("true label", fontsize=7)
    for ax in axes[-1]:
        ax.set_xlabel("predicted label", fontsize=7)
    cbar = fig.colorbar(images[0], ax=axes, shrink=0.6)
    cbar.set_label("share of the true class [–]", fontsize=7)
    cbar.ax.tick_params(labelsize=7)
    fig.suptitle(title, fontsize=9)
    return figure_png(fig)


def indicator_trend_png(
    series: Mapping[str, Mapping[str, tuple[Sequence[float], Sequence[float]]]],
    *,
    title: str,
    x_label: str = "window [–]",
) -> bytes:
    """Condition indicators against the window index: one small panel per indicator, one
    line per source (``{indicator: {source: (window, values)}}``; dimensionless)."""
    from matplotlib.figure import Figure

    names = list(series)
    cols = min(4, max(1, len(names)))
    rows = max(1, math.ceil(len(names) / cols))
    fig = Figure(figsize=(2.9 * cols, 2.2 * rows + 0.4), layout="constrained")
    axes = fig.subplots(rows, cols, squeeze=False)
    sources: list[str] = []
    for i, name in enumerate(names):
        ax = axes[i // cols][i % cols]
        for source, (x, y) in series[name].items():
            if source not in sources:
                sources.append(source)
            ax.plot(
                np.asarray(x, dtype=np.float64),
                np.asarray(y, dtype=np.float64),
                marker="o",
                ms=3,
                lw=1,
                color=f"C{sources.index(source) % 10}",
                label=source,
            )
        ax.set_title(name, fontsize=8)
        ax.set_xlabel(x_label, fontsize=7)
        ax.set_ylabel(f"{name} [–]", fontsize=7)
        ax.tick_params(labelsize=7)
        ax.grid(True, alpha=0.3)
    for j in range(len(names), rows * cols):
        axes[j // cols][j % cols].set_axis_off()
    if names:
        handles, labels = axes[0][0].get_legend_handles_labels()
        fig.legend(
            handles, labels, loc="outside lower center", ncols=min(4, len(labels)), fontsize=7
        )
    fig.suptitle(title, fontsize=9)
    return figure_png(fig)
