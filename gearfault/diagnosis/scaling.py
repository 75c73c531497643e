"""Scale-normalisation of section points and feature vectors.

Sections of different operating points differ in size by more than an order of magnitude (the
mesh-frequency vibration amplitude of the pinion varies 16× over the reference design), so
densities and tolerances are measured in normalised units:

``phase-plane`` (Poincaré sections with coordinates (position, velocity))
    The strobe point of a vibration ``x(t) = c + A cos(ωt + φ)`` lies on the circle of radius
    ``A`` about ``(c, 0)`` in the plane ``(x, ẋ/ω)``, whatever the strobe phase φ.  A section
    is therefore divided by its **phase-plane amplitude** ``A = hypot(m₀, m₁/ω̂)`` (``m`` = the
    coordinate medians, the centre ``c`` taken as the origin of the displacement) and the
    velocity additionally by ``ω̂``: ``u = ((x₀ − m₀)/A, (x₁ − m₁)/(ω̂A))``.  ``ω̂`` [rad/s] is
    learned from the training sections as the median ratio of the robust spreads of velocity
    and position (the dominant response is near the mesh frequency, where that ratio is ω).
    On the reference design ``2A`` predicts the peak-to-peak extent of the pinion displacement
    over the whole trajectory within ±19 % (log-standard deviation 0.19), which is what the
    physical labels use as their unit.
``section-robust``
    Every coordinate of a section divided by its own robust spread (1.4826 × median absolute
    deviation), floored at 1e-9 of the coordinate's magnitude so that a fixed point stays a
    fixed point.  Scale-free: no absolute fault size survives it.
``global-robust`` (feature vectors of measured signals)
    One median and one spread (interquartile range / 1.349) per coordinate, learned from the
    healthy training points and applied to every point.
``none``
    The coordinates as given.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "FIXED_POINT_TOLERANCE",
    "SCALINGS",
    "GlobalScale",
    "estimate_rate",
    "global_scale",
    "phase_plane_scale",
    "robust_spread",
    "scale_section",
]

FloatArray = NDArray[np.float64]

SCALINGS: tuple[str, ...] = ("phase-plane", "section-robust", "global-robust", "none")

FIXED_POINT_TOLERANCE = 1e-9
"""Relative size below which coordinate differences are round-off (a fixed point): 1e-9 of the
coordinate's magnitude, far above double-precision noise of an RK4 strobe (1e-15) and far below
the smallest fault the labels count (1e-3 of the extent)."""

MAD_TO_SIGMA = 1.4826
"""Factor turning a median absolute deviation into a Gaussian standard deviation."""


def robust_spread(x: FloatArray, axis: int = 0) -> FloatArray:
    """1.4826 × median absolute deviation along ``axis`` [unit of ``x``]."""
    med = np.median(x, axis=axis, keepdims=True)
    out: FloatArray = MAD_TO_SIGMA * np.median(np.abs(x - med), axis=axis)
    return out


def estimate_rate(sections: list[FloatArray]) -> float:
    """ω̂ [rad/s]: the median over sections of robust spread(velocity) / spread(position).

    Sections whose position spread is round-off (≤ 1e-9 of its magnitude) carry no ratio;
    when no section has one, the ratio of the median magnitudes of the two coordinates is
    used (a cruder estimate of the same angular frequency).

    Parameters
    ----------
    sections : list of ndarray, shape (n_i, 2)
        Training sections, columns (position [m], velocity [m/s]).
    """
    ratios = []
    magnitudes = []
    for p in sections:
        spread = robust_spread(p)
        med = np.median(p, axis=0)
        magnitudes.append(np.abs(med))
        if spread[0] > FIXED_POINT_TOLERANCE * max(abs(med[0]), 1e-300) and spread[1] > 0:
            ratios.append(spread[1] / spread[0])
    if ratios:
        return float(np.median(ratios))
    mags = np.median(np.array(magnitudes), axis=0) if magnitudes else np.ones(2)
    if mags[0] > 0 and mags[1] > 0:
        return float(mags[1] / mags[0])
    return 1.0


def phase_plane_scale(points: FloatArray, rate: float) -> tuple[FloatArray, FloatArray]:
    """Centre and per-coordinate scale of a (position, velocity) section.

    Parameters
    ----------
    points : ndarray, shape (n, 2)
        Section points [m, m/s].
    rate : float
        ω̂ [rad/s].

    Returns
    -------
    centre : ndarray, shape (2,)
        Coordinate medians [m, m/s].
    scale : ndarray, shape (2,)
        ``(A, ω̂A)`` with ``A = hypot(m₀, m₁/ω̂)`` [m, m/s]; when ``A`` is zero (a section at
        the origin) the robust spread is used instead, and 1 when that is zero too.
    """
    if points.shape[1] != 2:
        raise ValueError(
            f"phase-plane scaling needs 2 coordinates (position, velocity), got "
            f"{points.shape[1]}; use scaling='section-robust'"
        )
    centre = np.median(points, axis=0)
    amplitude = math.hypot(float(centre[0]), float(centre[1]) / rate)
    if not amplitude > 0:
        spread = robust_spread(points)
        amplitude = math.hypot(float(spread[0]), float(spread[1]) / rate) or 1.0
    return centre, np.array([amplitude, rate * amplitude])


def section_robust_scale(points: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Centre (medians) and robust spread per coordinate [coordinate units], floored (see
    module docstring)."""
    centre = np.median(points, axis=0)
    spread = robust_spread(points)
    floor = FIXED_POINT_TOLERANCE * np.abs(centre)
    scale = np.maximum(spread, floor)
    scale[scale <= 0] = 1.0
    return centre, scale


def scale_section(points: FloatArray, scaling: str, rate: float = 1.0) -> FloatArray:
    """A section in normalised units (centred on its medians).

    Parameters
    ----------
    points : ndarray, shape (n, d)
        Section points [coordinate units].
    scaling : {"phase-plane", "section-robust", "none"}
        See the module docstring.
    rate : float
        ω̂ [rad/s] for ``phase-plane``.
    """
    if scaling == "phase-plane":
        centre, scale = phase_plane_scale(points, rate)
    elif scaling == "section-robust":
        centre, scale = section_robust_scale(points)
    elif scaling == "none":
        return np.array(points, dtype=np.float64)
    else:
        raise ValueError(
            f"scaling = {scaling!r} is not a per-section scaling; choose 'phase-plane', "
            "'section-robust' or 'none'"
        )
    out: FloatArray = (points - centre) / scale
    return out


class GlobalScale:
    """A per-coordinate affine map learned from training points: ``(x − centre) / scale``.

    Parameters
    ----------
    centre, scale : ndarray, shape (d,)
        Median and robust spread of the training points [coordinate units].
    """

    def __init__(self, centre: FloatArray, scale: FloatArray) -> None:
        self.centre = np.asarray(centre, dtype=np.float64)
        self.scale = np.asarray(scale, dtype=np.float64)

    def __call__(self, points: FloatArray) -> FloatArray:
        out: FloatArray = (points - self.centre) / self.scale
        return out


def global_scale(points: FloatArray, scaling: str) -> GlobalScale:
    """Learn the training map: ``global-robust`` (median, IQR/1.349 floored) or ``none``.

    ``points`` (n, d) are the training points [coordinate units].
    """
    d = points.shape[1]
    if scaling == "none":
        return GlobalScale(np.zeros(d), np.ones(d))
    if scaling != "global-robust":
        raise ValueError(
            f"scaling = {scaling!r} is not a global scaling; choose 'global-robust' or 'none'"
        )
    centre = np.median(points, axis=0)
    q75, q25 = np.percentile(points, [75, 25], axis=0)
    scale = (q75 - q25) / 1.349
    fallback = np.std(points, axis=0)
    scale = np.where(scale > FIXED_POINT_TOLERANCE * np.abs(centre), scale, fallback)
    scale = np.where(scale > 0, scale, 1.0)
    return GlobalScale(centre, scale)
