"""The paper's figures from the model: bifurcation diagrams, the waterfall, response panels.

Every figure is drawn with matplotlib's object API on the Agg canvas (no pyplot, no global
backend change) and saved as PNG plus the vector formats asked for (SVG by default), each
file atomically (:func:`gearfault.plots.stiffness.save_figure`).  Axes carry units; crack
depths are told apart by colour, with a legend.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from gearfault.plots.stiffness import save_figure

__all__ = [
    "DEPTH_COLOURS",
    "depth_colour",
    "plot_bifurcation",
    "plot_bifurcation_single",
    "plot_response_pair",
    "plot_waterfall",
]

DEPTH_COLOURS: tuple[str, ...] = (
    "black",
    "tab:blue",
    "tab:orange",
    "tab:red",
    "tab:green",
    "tab:purple",
    "tab:brown",
)
"""Colour of the i-th crack depth of a figure (healthy first)."""

_PARAMETER_AXIS: dict[str, tuple[str, float, str]] = {
    "speed": ("input speed", 60.0 / (2.0 * math.pi), "r/min"),
    "backlash": ("half backlash b", 1e6, "µm"),
    "error_amplitude": ("error amplitude er₁", 1e6, "µm"),
    "mesh_damping_ratio": ("mesh damping ratio ζ_m", 1.0, "–"),
}


def depth_colour(index: int) -> str:
    """Colour of the ``index``-th crack depth."""
    return DEPTH_COLOURS[index % len(DEPTH_COLOURS)]


def _depth_label(depth: float) -> str:
    return "healthy (q = 0)" if depth == 0.0 else f"q = {depth * 1e3:g} mm"


def _axis(parameter: str) -> tuple[str, float]:
    if parameter in _PARAMETER_AXIS:
        name, factor, unit = _PARAMETER_AXIS[parameter]
        return f"{name} [{unit}]", factor
    from gearfault.simulator.sweep import parameter_unit

    try:  # any other sweepable parameter is drawn in SI: name its SI unit
        unit = parameter_unit(parameter) or "–"
    except ValueError:
        unit = "SI"
    return f"{parameter} [{unit}]", 1.0


def _scatter_branch(ax: Any, sweep: Any, depth: float, colour: str, factor: float) -> int:
    pts = sweep.branch(depth)
    xs, ys = [], []
    for p in pts:
        if p.ok and p.mesh_y1.size:
            xs.append(np.full(p.mesh_y1.size, p.value * factor))
            ys.append(p.mesh_y1 * 1e6)
    if xs:
        ax.plot(
            np.concatenate(xs),
            np.concatenate(ys),
            ",",
            color=colour,
            alpha=0.9,
            rasterized=True,
        )
        ax.plot([], [], "o", ms=4, color=colour, label=_depth_label(depth))
    return len(pts)


def plot_bifurcation(
    sweep: Any,
    path: str | os.PathLike[str],
    *,
    title: str | None = None,
    marks: Sequence[float] = (),
    extra_formats: Sequence[str] = ("svg",),
) -> list[Path]:
    """Bifurcation diagram of a :class:`~gearfault.simulator.sweep.BifurcationResult`:
    pinion y₁ at the mesh strobe against the swept parameter, one panel per crack depth
    (stacked, shared axes), each depth in its colour.

    Parameters
    ----------
    sweep : BifurcationResult
    path : path-like
        Output (``.png``); ``extra_formats`` are written beside it.
    title : str, optional
    marks : sequence of float
        Parameter values [SI] marked by vertical lines (the paper's key values).
    extra_formats : sequence of str
        Vector formats written as well (default SVG).
    """
    from matplotlib.figure import Figure

    depths = list(sweep.crack_depths)
    xlabel, factor = _axis(sweep.parameter)
    fig = Figure(figsize=(8.0, 1.7 + 1.55 * len(depths)), layout="constrained")
    axes = fig.subplots(len(depths), 1, sharex=True, squeeze=False)[:, 0]
    for i, depth in enumerate(depths):
        ax = axes[i]
        _scatter_branch(ax, sweep, depth, depth_colour(i), factor)
        for m in marks:
            ax.axvline(m * factor, color="0.5", lw=0.6, ls="--")
        ax.set_ylabel("y₁ [µm]")
        ax.grid(True, lw=0.3, alpha=0.5)
        ax.legend(fontsize=7, loc="upper left", markerscale=1.0)
        ax.tick_params(labelsize=8)
    axes[-1].set_xlabel(xlabel)
    fig.suptitle(
        title or f"Bifurcation diagram: pinion y₁ at the mesh strobe vs {sweep.parameter}",
        fontsize=10,
    )
    return save_figure(fig, path, extra_formats)


def plot_bifurcation_single(
    sweep: Any,
    depth: float,
    path: str | os.PathLike[str],
    *,
    title: str | None = None,
    marks: Sequence[float] = (),
    extra_formats: Sequence[str] = ("svg",),
) -> list[Path]:
    """One crack depth's bifurcation diagram (Figs. 9, 13, 17), with the motion state of
    every value as a coloured strip below (periodic / quasi-periodic / chaotic).

    Parameters
    ----------
    sweep : BifurcationResult
    depth : float
        Crack depth of the branch [m].
    path : path-like
    title : str, optional
    marks : sequence of float
        Key values [SI] marked by vertical lines.
    extra_formats : sequence of str
    """
    from matplotlib.figure import Figure

    xlabel, factor = _axis(sweep.parameter)
    index = [i for i, d in enumerate(sweep.crack_depths) if math.isclose(d, depth, abs_tol=1e-12)]
    colour = depth_colour(index[0] if index else 3)
    fig = Figure(figsize=(8.0, 4.6), layout="constrained")
    ax, strip = fig.subplots(2, 1, sharex=True, height_ratios=(5, 1))
    _scatter_branch(ax, sweep, depth, colour, factor)
    for m in marks:
        ax.axvline(m * factor, color="0.5", lw=0.6, ls="--")
    ax.set_ylabel("y₁ at the mesh strobe [µm]")
    ax.grid(True, lw=0.3, alpha=0.5)
    ax.legend(fontsize=7, loc="upper left")
    codes = {"periodic": 0, "quasi-periodic": 1, "chaotic": 2}
    names = ("periodic", "quasi-periodic", "chaotic")
    state_colours = ("tab:green", "tab:orange", "tab:red")
    pts = sweep.branch(depth)
    for k, name in enumerate(names):
        xs = [p.value * factor for p in pts if p.ok and codes.get(p.state) == k]
        strip.plot(xs, np.zeros(len(xs)), "s", ms=4, color=state_colours[k], label=name)
    strip.set_yticks([])
    strip.set_xlabel(xlabel)
    strip.legend(fontsize=7, ncol=3, loc="center", frameon=False, bbox_to_anchor=(0.5, -0.9))
    fig.suptitle(title or f"Bifurcation diagram, {_depth_label(depth)}", fontsize=10)
    return save_figure(fig, path, extra_formats)


def plot_waterfall(
    result: Any,
    path: str | os.PathLike[str],
    *,
    title: str | None = None,
    extra_formats: Sequence[str] = ("svg",),
    max_frequency: float | None = None,
) -> list[Path]:
    """Fig. 7: amplitude spectra of the result's coordinate (y₁ in the paper) against speed (a
    3-D waterfall per crack depth, healthy beside cracked) and the response amplitude against
    speed with each critical speed.

    Parameters
    ----------
    result : WaterfallResult
    path : path-like
    title : str, optional
    extra_formats : sequence of str
    max_frequency : float, optional
        Upper frequency shown [Hz] (default: the highest bin of the fastest run).
    """
    from matplotlib.figure import Figure

    from gearfault.plots.response import DOF_SYMBOLS

    depths = list(result.crack_depths)
    symbol = DOF_SYMBOLS.get(result.dof, result.dof)
    rpm = result.speeds * 60.0 / (2.0 * math.pi)
    fig = Figure(figsize=(5.0 * len(depths) + 1.0, 8.5), layout="constrained")
    grid = fig.add_gridspec(2, len(depths), height_ratios=(3, 2))
    top = float("inf") if max_frequency is None else float(max_frequency)
    zmax = (
        float(np.nanmax(result.amplitudes)) * 1e6 if np.any(np.isfinite(result.amplitudes)) else 1
    )
    for i, depth in enumerate(depths):
        ax = fig.add_subplot(grid[0, i], projection="3d")
        for j in range(result.speeds.size):
            f = result.frequencies(j)
            a = result.amplitudes[i, j] * 1e6
            keep = f <= top
            ax.plot(
                f[keep] / 1e3,
                np.full(int(keep.sum()), rpm[j]),
                a[keep],
                lw=0.5,
                color=depth_colour(i),
            )
        ax.set_xlabel("frequency [kHz]", fontsize=8)
        ax.set_ylabel("speed [r/min]", fontsize=8)
        ax.set_zlabel(f"amplitude of {symbol} [µm]", fontsize=8)
        ax.set_zlim(0, zmax)
        ax.set_title(_depth_label(depth), fontsize=9, color=depth_colour(i))
        ax.tick_params(labelsize=7)
    ax2 = fig.add_subplot(grid[1, :])
    for i, depth in enumerate(depths):
        amp = result.response_amplitude[i] * 1e6
        ax2.plot(rpm, amp, "-", lw=1.0, color=depth_colour(i), label=_depth_label(depth))
        try:
            w, a = result.critical_speed(i)
        except ValueError:
            continue
        ax2.plot(
            [w * 60.0 / (2.0 * math.pi)],
            [a * 1e6],
            "v",
            ms=7,
            color=depth_colour(i),
            label=f"critical speed {w * 60.0 / (2.0 * math.pi):.5g} r/min, {a * 1e6:.3g} µm",
        )
    ax2.set_xlabel("input speed [r/min]")
    ax2.set_ylabel(f"half peak-to-peak of {symbol} [µm]")
    ax2.grid(True, lw=0.3, alpha=0.5)
    ax2.legend(fontsize=7)
    fig.suptitle(title or f"Waterfall of the {symbol} response (Fig. 7)", fontsize=10)
    return save_figure(fig, path, extra_formats)


def plot_response_pair(
    responses: Sequence[Any],
    path: str | os.PathLike[str],
    *,
    titles: Sequence[str] | None = None,
    extra_formats: Sequence[str] = ("svg",),
) -> list[Path]:
    """The four-panel response figure (Figs. 10–11, 14–15, 18–20) of each response, saved
    as ``<stem>_<i>.png`` (+ vector formats) via :func:`gearfault.plots.response.plot_response`.

    Parameters
    ----------
    responses : sequence of Response
    path : path-like
        Base path; response i goes to ``<stem>_<tag>.png`` with tag ``healthy``/``cracked``
        for two responses, else the index.
    titles : sequence of str, optional
    extra_formats : sequence of str
    """
    from gearfault.plots.response import plot_response

    base = Path(path)
    tags = (
        ["healthy", "cracked"] if len(responses) == 2 else [str(i) for i in range(len(responses))]
    )
    written: list[Path] = []
    for i, resp in enumerate(responses):
        fig = plot_response(resp, None, title=None if titles is None else titles[i])
        target = base.with_name(f"{base.stem}_{tags[i]}{base.suffix}")
        written += save_figure(fig, target, extra_formats)
    return written
