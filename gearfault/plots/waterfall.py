"""The waterfall over speed (the paper's Fig. 7): amplitude spectra of the pinion's y response
against speed, one 3-D panel per crack depth (healthy beside cracked), and the response
amplitude against speed with the critical speed and the speeds at which the mesh frequency
meets a natural frequency (f_m = f_n).

Matplotlib's object API with the Agg canvas; PNG plus vector formats, written atomically.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Literal

import numpy as np

from gearfault.plots.response import DOF_SYMBOLS
from gearfault.simulator.sweep import WaterfallResult

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["plot_waterfall"]

_COLOURS = ("tab:blue", "tab:red", "tab:green", "tab:orange", "tab:purple")
_RPM = 60.0 / (2.0 * math.pi)


def _label(depth: float) -> str:
    return "healthy" if depth == 0.0 else f"cracked, q = {depth * 1e3:g} mm"


def plot_waterfall(
    result: WaterfallResult,
    path: str | os.PathLike[str] | None = None,
    *,
    style: Literal["3d", "offset"] = "3d",
    max_frequency: float | None = None,
    title: str | None = None,
    extra_formats: Sequence[str] = ("svg",),
) -> Figure:
    """Draw the waterfall; save it to ``path`` (plus ``extra_formats``) when given.

    Parameters
    ----------
    result : WaterfallResult
        Spectra per crack depth and speed.
    path : path-like, optional
        Output file (``.png`` …).
    style : {"3d", "offset"}
        3-D lines (frequency, speed, amplitude) or 2-D spectra offset by speed.
    max_frequency : float, optional
        Upper frequency shown [Hz] (default: everything stored).
    title : str, optional
        Figure title.
    extra_formats : sequence of str
        Vector formats written beside ``path``.

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.figure import Figure

    if style not in ("3d", "offset"):
        raise ValueError(f"style = {style!r}; choose '3d' or 'offset'")
    n_depth = len(result.crack_depths)
    symbol = DOF_SYMBOLS.get(result.dof, result.dof)  # the coordinate the spectra are of
    fig = Figure(figsize=(5.2 * n_depth, 8.0), layout="constrained")
    grid = fig.add_gridspec(2, n_depth, height_ratios=(2.2, 1.0))
    speeds_rpm = result.speeds * _RPM
    top = np.nanmax(result.amplitudes) * 1e6 if np.any(np.isfinite(result.amplitudes)) else 1.0
    offset = 1.1 * top
    for di, depth in enumerate(result.crack_depths):
        if style == "3d":
            ax = fig.add_subplot(grid[0, di], projection="3d")
        else:
            ax = fig.add_subplot(grid[0, di])
        for si, rpm in enumerate(speeds_rpm):
            freq = result.frequencies(si)
            amp = result.amplitudes[di, si] * 1e6
            keep = np.isfinite(amp)
            if max_frequency is not None:
                keep &= freq <= max_frequency
            if not np.any(keep):
                continue
            if style == "3d":
                ax.plot(
                    freq[keep] / 1e3,
                    np.full(int(keep.sum()), rpm),
                    amp[keep],
                    color=_COLOURS[di % len(_COLOURS)],
                    linewidth=0.6,
                )
            else:
                ax.plot(
                    freq[keep] / 1e3,
                    amp[keep] + si * offset,
                    color=_COLOURS[di % len(_COLOURS)],
                    linewidth=0.6,
                )
        ax.set_xlabel("frequency [kHz]")
        if style == "3d":
            ax.set_ylabel("speed [r/min]", labelpad=8)
            ax.set_zlabel(f"amplitude of {symbol} [µm]", labelpad=6)
            ax.set_box_aspect(None, zoom=0.82)
        else:
            ax.set_ylabel(f"amplitude of {symbol} [µm], offset {offset:.3g} µm per speed")
        ax.set_title(_label(depth), fontsize=10)
    ax2 = fig.add_subplot(grid[1, :])
    for di, depth in enumerate(result.crack_depths):
        amp = result.response_amplitude[di] * 1e6
        colour = _COLOURS[di % len(_COLOURS)]
        ax2.plot(speeds_rpm, amp, color=colour, label=_label(depth))
        try:
            w, a = result.critical_speed(di)
        except ValueError:  # no completed run, or no peak inside the grid
            pass
        else:
            ax2.plot(
                [w * _RPM],
                [a * 1e6],
                marker="o",
                color=colour,
                linestyle="none",
                label=f"critical speed {w * _RPM:.0f} r/min, {a * 1e6:.3g} µm",
            )
    lo, hi = float(speeds_rpm.min()), float(speeds_rpm.max())
    shown = False
    for f_n in result.natural_frequencies:
        rpm_n = f_n * 60.0 / result.pinion_teeth
        if lo <= rpm_n <= hi:
            ax2.axvline(
                rpm_n,
                color="0.5",
                linestyle="--",
                linewidth=0.8,
                label="f_m = f_n (linear model)" if not shown else None,
            )
            shown = True
    ax2.set_xlabel("pinion speed [r/min]")
    ax2.set_ylabel(f"response amplitude of {symbol} [µm]")
    ax2.grid(True, alpha=0.3)
    ax2.legend(fontsize=8)
    if title:
        fig.suptitle(title)
    if path is not None:
        from gearfault.plots.stiffness import save_figure

        save_figure(fig, Path(path), extra_formats)
    return fig
