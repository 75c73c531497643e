"""The four-panel response figure of the seed paper's Figs. 10–11 (and 14–15, 18–20).

(a) time series of one displacement, (b) its amplitude spectrum with the mesh harmonics
n f_m and the sidebands n f_m ± m f_r marked, (c) the phase portrait and (d) the Poincaré
section (mesh strobe, with the revolution strobe highlighted).  Matplotlib's object API with
the Agg canvas (no pyplot, no global backend change); files are written atomically.
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from gearfault.fileio import atomic_path
from gearfault.simulator.dynamics.model import DOF_NAMES, N_DOF
from gearfault.simulator.dynamics.response import Response

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["DOF_SYMBOLS", "amplitude_spectrum", "plot_response"]

DOF_SYMBOLS: dict[str, str] = {"y1": "y₁", "z1": "z₁", "y2": "y₂", "z2": "z₂", "x": "x"}
"""Axis-label symbols of the five reduced coordinates (all in m)."""

_DOF_LABELS = {
    "y1": "pinion y₁",
    "z1": "pinion z₁",
    "y2": "gear y₂",
    "z2": "gear z₂",
    "x": "transmission error x",
}


def amplitude_spectrum(signal: np.ndarray, sample_interval: float) -> tuple[np.ndarray, np.ndarray]:
    """One-sided amplitude spectrum (same unit as ``signal``) of a mean-removed signal.

    Parameters
    ----------
    signal : ndarray, shape (n,)
        Uniformly sampled signal [any unit].
    sample_interval : float
        Sampling interval [s].

    Returns
    -------
    frequency [Hz], amplitude [unit of ``signal``]
        A sinusoid of amplitude A whose frequency falls on a bin reads A.
    """
    y = np.asarray(signal, dtype=np.float64)
    if y.ndim != 1 or y.size < 2:
        raise ValueError(f"amplitude_spectrum: need a 1-D signal of ≥ 2 samples, got {y.shape}")
    if not (math.isfinite(sample_interval) and sample_interval > 0):
        raise ValueError(f"amplitude_spectrum: sample_interval = {sample_interval!r} s must be > 0")
    amp = 2.0 * np.abs(np.fft.rfft(y - y.mean())) / y.size
    return np.fft.rfftfreq(y.size, sample_interval), amp


def _no_data(ax: Any, text: str) -> None:
    ax.text(
        0.5,
        0.5,
        text,
        ha="center",
        va="center",
        transform=ax.transAxes,
        fontsize=8,
        color="0.4",
    )


def plot_response(
    response: Response,
    path: str | os.PathLike[str] | None = None,
    *,
    dof: str = "y1",
    revolutions_shown: float = 2.0,
    max_frequency: float | None = None,
    harmonics: int = 3,
    sidebands: int = 3,
    title: str | None = None,
) -> Figure:
    """Draw the four-panel figure of ``response`` and optionally save it to ``path``.

    Parameters
    ----------
    response : Response
        A simulated run (its time series, or only its strobes: panels a–c are then empty).
    path : path-like, optional
        Output file; the extension chooses the format (``.png``, ``.svg``, ``.pdf``).
    dof : str
        Displacement to show: one of ``y1 z1 y2 z2 x``.
    revolutions_shown : float
        Length of the time-series window (the end of the record) [pinion revolutions].
    max_frequency : float, optional
        Upper limit of the spectrum [Hz]; default (harmonics + 0.5) f_m.
    harmonics : int
        Mesh harmonics n = 1 … ``harmonics`` marked.
    sidebands : int
        Sidebands m = 1 … ``sidebands`` marked on each side of each harmonic.
    title : str, optional
        Figure title (default: speed, backlash, error amplitude, ζ_m, crack).

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    column = Response.dof_index(dof)
    if revolutions_shown <= 0:
        raise ValueError(f"revolutions_shown = {revolutions_shown!r} must be > 0")
    f_m = response.mesh_frequency
    f_r = response.rotation_frequency
    label = _DOF_LABELS[DOF_NAMES[column]]
    fig = Figure(figsize=(10.0, 7.0), layout="constrained")
    FigureCanvasAgg(fig)
    ax_t, ax_f, ax_p, ax_s = (fig.add_subplot(2, 2, i) for i in range(1, 5))

    t = response.time
    q = response.state[:, column] * 1e6
    v = response.state[:, N_DOF + column]
    if t.size >= 2:
        window = revolutions_shown / f_r
        keep = t >= t[-1] - window
        ax_t.plot(t[keep], q[keep], lw=0.7, color="tab:blue")
        rev = response.revolution_strobe_time
        for tr in rev[rev >= t[keep][0]]:
            ax_t.axvline(tr, color="0.6", lw=0.5, ls=":")
        freq, amp = amplitude_spectrum(q, response.sample_interval)
        top = (harmonics + 0.5) * f_m if max_frequency is None else float(max_frequency)
        sel = freq <= top
        ax_f.plot(freq[sel] / 1e3, amp[sel], lw=0.7, color="tab:blue")
        ax_f.set_yscale("log")
        positive = amp[sel][amp[sel] > 0]
        if positive.size:
            ax_f.set_ylim(max(positive.max() * 1e-7, positive.min()), positive.max() * 3)
        for n in range(1, harmonics + 1):
            ax_f.axvline(
                n * f_m / 1e3, color="tab:red", lw=0.6, ls="--", label="n f_m" if n == 1 else None
            )
            for m in range(1, sidebands + 1):
                for sign in (-1, 1):
                    ax_f.axvline(
                        (n * f_m + sign * m * f_r) / 1e3,
                        color="tab:green",
                        lw=0.4,
                        ls=":",
                        label="n f_m ± m f_r" if (n, m, sign) == (1, 1, -1) else None,
                    )
        ax_f.set_xlim(0, top / 1e3)
        ax_f.legend(fontsize=7, loc="upper right")
        ax_p.plot(q, v, lw=0.3, color="tab:blue")
    else:
        for ax in (ax_t, ax_f, ax_p):
            _no_data(ax, "time series not stored\n(strobes only)")
    ax_t.set_xlabel("time [s]")
    ax_t.set_ylabel(f"{label} [µm]")
    ax_t.set_title("(a) time series", fontsize=9, loc="left")
    ax_f.set_xlabel("frequency [kHz]")
    ax_f.set_ylabel(f"amplitude of {label} [µm]")
    ax_f.set_title(f"(b) spectrum (f_m = {f_m:.6g} Hz, f_r = {f_r:.6g} Hz)", fontsize=9, loc="left")
    ax_p.set_xlabel(f"{label} [µm]")
    ax_p.set_ylabel(f"velocity of {label} [m/s]")
    ax_p.set_title("(c) phase portrait", fontsize=9, loc="left")

    ms = response.mesh_strobe_state
    rs = response.revolution_strobe_state
    if ms.shape[0]:
        ax_s.plot(
            ms[:, column] * 1e6,
            ms[:, N_DOF + column],
            ".",
            ms=2.5,
            color="tab:blue",
            label="mesh strobe",
        )
    if rs.shape[0]:
        ax_s.plot(
            rs[:, column] * 1e6,
            rs[:, N_DOF + column],
            "o",
            ms=4.5,
            mfc="none",
            color="tab:red",
            label="revolution strobe",
        )
    if ms.shape[0] or rs.shape[0]:
        ax_s.legend(fontsize=7, loc="best")
    ax_s.set_xlabel(f"{label} [µm]")
    ax_s.set_ylabel(f"velocity of {label} [m/s]")
    ax_s.set_title("(d) Poincaré section", fontsize=9, loc="left")
    for ax in (ax_t, ax_f, ax_p, ax_s):
        ax.grid(True, lw=0.3, alpha=0.6)
        ax.tick_params(labelsize=8)
    fig.suptitle(title if title is not None else _default_title(response), fontsize=10)
    if path is not None:
        dest = Path(path)
        if not dest.suffix:
            raise ValueError(f"figure path {str(dest)!r} needs an extension such as .png")
        with atomic_path(dest) as tmp:
            fig.savefig(tmp, dpi=150, format=dest.suffix.lstrip("."))
    return fig


def _default_title(response: Response) -> str:
    p = response.parameters
    op = p.get("operating", {})
    crack = p.get("crack")
    speed = op.get("speed", math.nan) * 30 / math.pi
    text = (
        f"{speed:.6g} r/min, b = {op.get('backlash', math.nan):.3g} m, "
        f"er = {op.get('error_amplitude', math.nan):.3g} m, "
        f"ζ_m = {op.get('mesh_damping_ratio', math.nan):.3g}"
    )
    if crack:
        text += (
            f", crack q = {crack['depth'] * 1e3:.3g} mm, ν = {math.degrees(crack['angle']):.3g}°"
        )
    else:
        text += f", stiffness: {p.get('stiffness', {}).get('description', '?')[:60]}"
    return text
