"""Synthetic mesh-stiffness tables: a smooth healthy ripple plus an optional crack dip.

For tests, demonstrations and linear studies where the potential-energy model
(:mod:`gearfault.simulator.mesh.stiffness`) is not wanted: the table is smooth (no numerical
noise), periodic over one pinion revolution, and its fault signature is known exactly — a
stiffness loss over a few mesh periods once per revolution, as a cracked pinion tooth gives
(MODEL_NOTES §1: about four mesh periods for the paper's pair).
"""

from __future__ import annotations

import math

import numpy as np

from gearfault.simulator.mesh.table import StiffnessTable

__all__ = ["crack_window", "synthetic_stiffness"]


def crack_window(
    angle: np.ndarray, pinion_teeth: int, centre_angle: float, width_mesh_periods: float
) -> np.ndarray:
    """Smooth bump in [0, 1] (cos⁴ window, C³) centred at ``centre_angle`` [rad].

    Parameters
    ----------
    angle : ndarray
        Pinion angles [rad].
    pinion_teeth : int
        z₁ (one mesh period is 2π/z₁ of pinion rotation).
    centre_angle : float
        Pinion angle of the window's centre [rad].
    width_mesh_periods : float
        Full width of the window [mesh periods] (> 0, < z₁).
    """
    if not 0.0 < width_mesh_periods < pinion_teeth:
        raise ValueError(
            f"width_mesh_periods = {width_mesh_periods:g} is out of range; allowed (0, "
            f"{pinion_teeth})"
        )
    half = 0.5 * width_mesh_periods * 2.0 * math.pi / pinion_teeth
    u = (
        np.mod(np.asarray(angle, dtype=np.float64) - centre_angle + math.pi, 2.0 * math.pi)
        - math.pi
    )
    inside = np.abs(u) < half
    return np.where(inside, np.cos(0.5 * math.pi * u / half) ** 4, 0.0)


def synthetic_stiffness(
    pinion_teeth: int,
    mean: float = 4.0e8,
    ripple: float = 0.05,
    crack_drop: float = 0.0,
    crack_width_mesh_periods: float = 4.0,
    crack_centre_angle: float | None = None,
    positions_per_mesh_period: int = 64,
    base_helix_angle: float = 0.0,
) -> StiffnessTable:
    """A smooth stiffness table k(θ) = k̄ (1 + r cos z₁θ) (1 − d w(θ)) over one revolution.

    Parameters
    ----------
    pinion_teeth : int
        z₁.
    mean : float
        k̄ along the transverse line of action [N/m], > 0.
    ripple : float
        Relative amplitude r of the mesh-frequency ripple [dimensionless], in [0, 1).
    crack_drop : float
        Relative stiffness loss d at the centre of the crack window [dimensionless], in [0, 1).
    crack_width_mesh_periods : float
        Width of the crack window [mesh periods].
    crack_centre_angle : float, optional
        Pinion angle of the window's centre [rad]; default the middle of the window starting
        at angle 0, i.e. half the width.
    positions_per_mesh_period : int
        Table resolution.
    base_helix_angle : float
        β_b recorded in the table [rad].
    """
    if not (math.isfinite(mean) and mean > 0):
        raise ValueError(f"mean = {mean!r} N/m must be > 0")
    if not 0.0 <= ripple < 1.0:
        raise ValueError(f"ripple = {ripple!r} is out of range; allowed [0, 1)")
    if not 0.0 <= crack_drop < 1.0:
        raise ValueError(f"crack_drop = {crack_drop!r} is out of range; allowed [0, 1)")
    z = int(pinion_teeth)
    n = z * int(positions_per_mesh_period)
    theta = np.arange(n) * (2.0 * math.pi / n)
    k = mean * (1.0 + ripple * np.cos(z * theta))
    if crack_drop > 0.0:
        centre = (
            0.5 * crack_width_mesh_periods * 2.0 * math.pi / z
            if crack_centre_angle is None
            else float(crack_centre_angle)
        )
        k = k * (1.0 - crack_drop * crack_window(theta, z, centre, crack_width_mesh_periods))
    desc = f"synthetic: mean {mean:g} N/m, ripple {ripple:g}"
    if crack_drop > 0.0:
        desc += f", crack dip {crack_drop:g} over {crack_width_mesh_periods:g} mesh periods"
    return StiffnessTable.from_samples(k, z, base_helix_angle=base_helix_angle, description=desc)
