"""Numerical convergence of the sliced mesh stiffness: slices, quadrature, tabulation, helix.

Ground truths: the N → ∞ limit of the slicing is an integral over the face,
k(θ) = Σ_pairs (1/tan β_b) ∫ κ(u) du over the part of the contact line inside the path, with
κ the tooth-pair stiffness per unit width — evaluated here with the independent adaptive-quad
reference; the mean over a revolution is exactly (B/p_b) ∫₀ᴸ κ(u) du for every helix angle of
a fixed transverse geometry.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad

from gearfault.params import Crack, Gear, GearPair, MeshOptions, paper_pair
from gearfault.simulator.mesh.compliance import crack_section, tooth_profile
from gearfault.simulator.mesh.reference import reference_pair_compliance
from gearfault.simulator.mesh.stiffness import (
    contact_path,
    mesh_stiffness,
    mesh_stiffness_over,
    tooth_pair_stiffness,
)

DEG = math.pi / 180.0


@pytest.fixture(scope="module")
def pair() -> GearPair:
    return paper_pair()


def _kappa_reference(pair: GearPair, u: np.ndarray) -> np.ndarray:
    """Tooth-pair stiffness per unit width [N/m²] at roll u [m], independent reference."""
    path = contact_path(pair)
    p, g = tooth_profile(pair.pinion), tooth_profile(pair.gear)
    out = np.empty(u.size)
    for i, ui in enumerate(u):
        out[i] = 1.0 / reference_pair_compliance(
            p, g, float(path.pinion_roll_angle(ui)), float(path.gear_roll_angle(ui))
        )
    return out


def _face_integral(pair: GearPair, theta: float, nodes: int = 24) -> float:
    """N → ∞ limit of the slice sum at pinion angle θ (healthy), by Gauss–Legendre in u."""
    path = contact_path(pair)
    pb, length = path.geometry.base_pitch, path.length
    lag = math.tan(path.geometry.base_helix_angle)
    s = theta * path.geometry.base_radius_1
    x, w = np.polynomial.legendre.leggauss(nodes)
    total = 0.0
    for m in range(-6, 8):
        lo = max(s - m * pb - pair.face_width * lag, 0.0)
        hi = min(s - m * pb, length)
        if hi > lo:
            u = 0.5 * (hi + lo) + 0.5 * (hi - lo) * x
            total += 0.5 * (hi - lo) * float(np.dot(w, _kappa_reference(pair, u))) / lag
    return total


def test_slices_converge_to_the_face_integral(pair):
    theta = np.array([0.0, 0.07, 0.13, 0.21, 0.29])
    exact = np.array([_face_integral(pair, t) for t in theta])
    fine = mesh_stiffness_over(pair, theta, None, MeshOptions(slices=400)).stiffness
    np.testing.assert_allclose(fine, exact, rtol=1e-5)
    default = mesh_stiffness_over(pair, theta, None, MeshOptions(slices=50)).stiffness
    np.testing.assert_allclose(default, exact, rtol=3e-4)


def test_slice_convergence_is_second_order(pair):
    crack = Crack(depth=3e-3, angle=20 * DEG)
    opts = dict(positions_per_mesh_period=32)
    ref = mesh_stiffness(pair, crack, MeshOptions(slices=800, **opts))
    errors, mean_errors = [], []
    for n in (10, 20, 40, 80):
        t = mesh_stiffness(pair, crack, MeshOptions(slices=n, **opts))
        errors.append(np.max(np.abs(t.stiffness / ref.stiffness - 1.0)))
        mean_errors.append(abs(t.mean / ref.mean - 1.0))
    rates = np.array(errors[:-1]) / np.array(errors[1:])
    assert np.all((rates > 3.3) & (rates < 4.7))  # halving Δb quarters the error
    # the default 50 slices: mean within 0.1 % (gearfault.assumptions.SLICES)
    t50 = mesh_stiffness(pair, crack, MeshOptions(slices=50, **opts))
    assert abs(t50.mean / ref.mean - 1.0) < 1e-3
    assert np.max(np.abs(t50.stiffness / ref.stiffness - 1.0)) < 2e-4


def test_quadrature_converges_spectrally(pair):
    crack = Crack(depth=2e-3, angle=30 * DEG)
    opts = dict(slices=20, positions_per_mesh_period=16)
    ref = mesh_stiffness(pair, crack, MeshOptions(quadrature_points=128, **opts))
    errs = []
    for q in (4, 6, 8, 12, 32):
        t = mesh_stiffness(pair, crack, MeshOptions(quadrature_points=q, **opts))
        errs.append(np.max(np.abs(t.stiffness / ref.stiffness - 1.0)))
    assert errs[0] > errs[1] > errs[2] > errs[3]
    assert errs[0] < 1e-3
    assert errs[-1] < 1e-12  # the default 32 points (assumption: < 1e-6)


def test_tabulated_cracked_spur_mesh_matches_direct_quadrature():
    """The tabulated (interpolated) pair compliance against direct quadrature at every
    position, for a cracked spur pair: the sum over the pairs in contact."""

    def gear(z: int, bore: float) -> Gear:
        return Gear(
            teeth=z,
            normal_module=2e-3,
            normal_pressure_angle=20 * DEG,
            helix_angle=0.0,
            hand="right",
            face_width=20e-3,
            mass=1.0,
            bore_radius=bore,
            bearing_stiffness_y=1e8,
            bearing_stiffness_z=1e8,
        )

    spur = GearPair(gear(23, 12e-3), gear(57, 30e-3))
    crack = Crack(depth=1.5e-3, angle=40 * DEG, tooth=2)
    per = 64
    table = mesh_stiffness(spur, crack, MeshOptions(slices=1, positions_per_mesh_period=per))
    path = contact_path(spur)
    pb = path.geometry.base_pitch
    roll = np.arange(table.size) * pb / per
    expected = np.zeros(table.size)
    for m in range(-3, spur.pinion.teeth + 1):
        u = roll - m * pb
        inside = (u >= 0) & (u < path.length)
        if np.any(inside):
            c = crack if m % spur.pinion.teeth == crack.tooth else None
            expected[inside] += tooth_pair_stiffness(spur, u[inside], crack=c).stiffness
    np.testing.assert_allclose(table.stiffness, expected, rtol=2e-6)


def _fixed_transverse(beta: float) -> GearPair:
    """Paper-like pair with the paper's transverse geometry (m_t, α_t, tooth heights) for
    any helix angle β."""
    m_t = 1.6e-3 / math.cos(23.5 * DEG)
    alpha_t = math.atan(math.tan(19 * DEG) / math.cos(23.5 * DEG))
    ha = 1.0 * 1.6e-3 / (m_t * math.cos(beta))
    hf = 1.25 * 1.6e-3 / (m_t * math.cos(beta))
    common = dict(
        normal_module=m_t * math.cos(beta),
        normal_pressure_angle=math.atan(math.tan(alpha_t) * math.cos(beta)),
        helix_angle=beta,
        face_width=32e-3,
        mass=1.0,
        bearing_stiffness_y=1e8,
        bearing_stiffness_z=1e8,
        addendum_coefficient=ha,
        dedendum_coefficient=hf,
    )
    return GearPair(
        Gear(teeth=21, hand="right", bore_radius=10e-3, **common),
        Gear(teeth=65, hand="left", bore_radius=20e-3, **common),
    )


def test_mean_does_not_depend_on_the_helix_for_a_fixed_transverse_geometry():
    exact = None
    means, ripples = [], []
    for beta_deg in (0.0, 10.0, 23.5, 30.0):
        p = _fixed_transverse(beta_deg * DEG)
        if exact is None:
            path = contact_path(p)
            kappa = quad(
                lambda u, p=p: float(tooth_pair_stiffness(p, [u], width=1.0).stiffness[0]),
                0.0,
                path.length,
                epsrel=1e-10,
            )[0]
            exact = kappa * p.face_width / path.geometry.base_pitch
        if beta_deg == 0.0:
            opts = MeshOptions(slices=1, positions_per_mesh_period=4096)
        else:
            opts = MeshOptions(slices=400, positions_per_mesh_period=64)
        t = mesh_stiffness(p, None, opts)
        means.append(t.mean)
        ripples.append(t.ripple)
    np.testing.assert_allclose(means, exact, rtol=2e-4)
    # the ripple is what the helix changes: the spur ripple is by far the largest
    assert ripples[0] > 3 * max(ripples[1:])


@pytest.mark.parametrize(("depth", "angle_deg"), [(1e-3, 20.0), (3e-3, 20.0), (1e-3, 50.0)])
def test_cracked_mean_loss_is_the_face_integral_of_the_cracked_tooth(pair, depth, angle_deg):
    """A crack through the whole face of one pinion tooth: each tooth passes the path once per
    revolution, so the mean over a revolution loses exactly (1/z₁)(1 − ∫κ_c du / ∫κ du), with
    κ_c the cracked tooth pair's stiffness per unit width (independent reference, ligament h_c1).
    Measured: the sliced table agrees to 5e-5 of the loss (0.13764 / 0.62931 / 0.40380 %)."""
    path = contact_path(pair)
    p, g = tooth_profile(pair.pinion), tooth_profile(pair.gear)
    ligament = crack_section(p, depth, angle_deg * DEG, True).ligament
    x, w = np.polynomial.legendre.leggauss(40)
    u = 0.5 * path.length * (x + 1.0)

    def integral(lig: float | None) -> float:
        kappa = [
            1.0
            / reference_pair_compliance(
                p,
                g,
                float(path.pinion_roll_angle(ui)),
                float(path.gear_roll_angle(ui)),
                pinion_ligament=lig,
            )
            for ui in u
        ]
        return 0.5 * path.length * float(np.dot(w, kappa))

    exact = (1.0 - integral(ligament) / integral(None)) / pair.pinion.teeth
    healthy = mesh_stiffness(pair, None, MeshOptions())
    cracked = mesh_stiffness(pair, Crack(depth=depth, angle=angle_deg * DEG), MeshOptions())
    assert 1.0 - cracked.mean / healthy.mean == pytest.approx(exact, rel=3e-4)


def test_block_summation_is_exact(pair, monkeypatch):
    """Summing positions in memory-bounded blocks gives bit-identical tables."""
    from gearfault.simulator.mesh import stiffness as module

    crack = Crack(depth=2e-3, angle=20 * DEG, tooth=3)
    opts = MeshOptions(slices=30, positions_per_mesh_period=16)
    whole = mesh_stiffness(pair, crack, opts)
    monkeypatch.setattr(module, "_CHUNK_ELEMENTS", 3000)
    blocks = mesh_stiffness(pair, crack, opts)
    np.testing.assert_array_equal(blocks.stiffness, whole.stiffness)
    for name, values in whole.components.items():
        np.testing.assert_array_equal(blocks.components[name], values)
