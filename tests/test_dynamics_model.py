"""The equations of motion: projection, matrices, reduction, static and damping limits.

Ground truth: the unreduced 6-DOF model (its non-rigid eigenvalues must equal the reduced
ones), textbook statics (axial thrust F_t tan β at the pitch circle), decoupling limits
(spur pair, rigid bearings) and the damping-ratio definition of Eq. (5).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.linalg import eigh, eigvals

from gearfault.params import Operating, paper_pair
from gearfault.simulator.dynamics.model import (
    DOF_NAMES,
    axial_sign,
    build_model,
    dead_zone,
    dead_zone_potential,
    equivalent_mass,
)
from gearfault.simulator.dynamics.synthetic import crack_window, synthetic_stiffness
from gearfault.simulator.mesh.geometry import base_helix_angle, base_radius, pitch_radius
from gearfault.simulator.mesh.table import StiffnessTable

K_T = 4.0e8  # transverse mesh stiffness used throughout [N/m]


def _pair(**pinion_changes: object):
    pair = paper_pair()
    if pinion_changes:
        gear_changes = {k: v for k, v in pinion_changes.items() if k != "hand"}
        if "hand" in pinion_changes:
            gear_changes["hand"] = "left" if pinion_changes["hand"] == "right" else "right"
        pair = dataclasses.replace(
            pair,
            pinion=dataclasses.replace(pair.pinion, **pinion_changes),
            gear=dataclasses.replace(pair.gear, **gear_changes),
        )
    return pair


def _model(pair=None, operating=None, k=K_T):
    pair = paper_pair() if pair is None else pair
    return build_model(
        pair,
        Operating() if operating is None else operating,
        StiffnessTable.constant(k, pair.pinion.teeth),
    )


def test_projection_signs_and_symmetric_stiffness():
    m = _model()
    beta_b = base_helix_angle(paper_pair().pinion)
    c, s = math.cos(beta_b), math.sin(beta_b)
    # right-hand pinion: δ = c (y1 − y2 + x) − s (z1 − z2)
    np.testing.assert_allclose(m.projection(), [c, -s, -c, s, c], rtol=0, atol=1e-15)
    k = m.stiffness_matrix()
    np.testing.assert_array_equal(k, k.T)
    assert np.all(np.linalg.eigvalsh(k) > 0)  # bearings hold every translation; x via the mesh
    assert axial_sign(paper_pair()) == -1.0
    assert axial_sign(_pair(hand="left")) == 1.0


def test_reduced_eigenvalues_equal_the_unreduced_six_dof_model():
    m = _model()
    w_full = eigh(m.full_stiffness_matrix(), m.full_mass_matrix(), eigvals_only=True)
    w_red = eigh(m.stiffness_matrix(), m.mass_matrix(), eigvals_only=True)
    # the 6-DOF model has exactly one rigid-body mode (zero eigenvalue) ...
    assert abs(w_full[0]) < 1e-6 * w_full[-1]
    # ... and its five elastic modes are those of the reduced model
    np.testing.assert_allclose(w_full[1:], w_red, rtol=1e-10)


def test_torsional_stiffness_seen_is_the_table_value():
    # rigid bearings freeze y and z: the only mode left is x with ω² = k_table / m_e
    stiff = 1e16
    pair = _pair(bearing_stiffness_y=stiff, bearing_stiffness_z=stiff)
    m = _model(pair)
    f = m.natural_frequencies()
    p, g = pair.pinion, pair.gear
    me = equivalent_mass(p.inertia, g.inertia, base_radius(p), base_radius(g))
    np.testing.assert_allclose(f[0], math.sqrt(K_T / me) / (2 * math.pi), rtol=1e-6)
    # m_e is the paper's Eq. (5) mass with the printed index typo corrected
    r1, r2 = base_radius(p), base_radius(g)
    assert me == pytest.approx(p.inertia * g.inertia / (p.inertia * r2**2 + g.inertia * r1**2))


def test_spur_pair_axial_modes_decouple():
    pair = _pair(helix_angle=0.0)
    m = _model(pair)
    f = m.natural_frequencies()
    for k, mass in (
        (pair.pinion.bearing_stiffness_z, pair.pinion.mass),
        (pair.gear.bearing_stiffness_z, pair.gear.mass),
    ):
        target = math.sqrt(k / mass) / (2 * math.pi)
        assert np.min(np.abs(f - target)) < 1e-9 * target


def test_static_equilibrium_matches_textbook_forces():
    op = Operating(input_torque=50.0, backlash=1e-5, mean_error=2e-6)
    pair = paper_pair()
    m = _model(pair, op)
    u = m.static_equilibrium()
    q = u[:5]
    f_ext = m.external_force()
    # equilibrium: K_b q + p F = f_ext with F = k_n f(δ)
    delta = q @ m.projection() - op.mean_error
    force = m.mean_normal_stiffness * float(dead_zone(delta, op.backlash))
    np.testing.assert_allclose(
        m.bearing_stiffness_matrix() @ q + m.projection() * force, f_ext, rtol=1e-12, atol=1e-9
    )
    # the transverse tangential force is T1/r_b1; the axial thrust on the bearings is
    # F_t tan β with F_t at the pitch circle (textbook helical-gear statics)
    r_p = pitch_radius(pair.pinion)
    thrust = abs(q[1]) * pair.pinion.bearing_stiffness_z
    assert thrust == pytest.approx(
        op.input_torque / r_p * math.tan(pair.pinion.helix_angle), rel=1e-12
    )
    assert abs(q[0]) * pair.pinion.bearing_stiffness_y == pytest.approx(
        op.input_torque / base_radius(pair.pinion), rel=1e-12
    )
    # δ − b is load / stiffness along the normal
    assert delta - op.backlash == pytest.approx(
        op.input_torque
        / (base_radius(pair.pinion) * math.cos(m.base_helix_angle))
        / (K_T / math.cos(m.base_helix_angle) ** 2),
        rel=1e-12,
    )


def test_hand_flip_mirrors_the_axial_coordinates_only():
    op = Operating(input_torque=50.0)
    a = _model(paper_pair(), op).static_equilibrium()
    b = _model(_pair(hand="left"), op).static_equilibrium()
    np.testing.assert_allclose(b[[0, 2, 4]], a[[0, 2, 4]], rtol=1e-14)
    np.testing.assert_allclose(b[[1, 3]], -a[[1, 3]], rtol=1e-14)


def test_mesh_damping_ratio_is_the_torsional_damping_ratio():
    # rigid bearings: the linear x oscillator m_e ẍ + c² c_m ẋ + k_t x = 0 must have ratio ζ_m
    stiff = 1e16
    pair = _pair(bearing_stiffness_y=stiff, bearing_stiffness_z=stiff)
    zeta = 0.07
    m = _model(pair, Operating(mesh_damping_ratio=zeta, bearing_damping_ratio=0.0))
    mm, kk, cc = m.mass_matrix(), m.stiffness_matrix(), m.damping_matrix()
    n = mm.shape[0]
    a = np.block(
        [[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(mm, kk), -np.linalg.solve(mm, cc)]]
    )
    lam = eigvals(a)
    lam = lam[np.argsort(np.abs(lam))][:2]  # the slow pair is the torsional mode
    ratio = -lam.real / np.abs(lam)
    np.testing.assert_allclose(ratio, zeta, rtol=1e-6)


def test_dead_zone_and_its_potential():
    b = 2e-6
    d = np.array([-5e-6, -2e-6, -1e-6, 0.0, 1e-6, 2e-6, 5e-6])
    np.testing.assert_allclose(dead_zone(d, b), [-3e-6, 0, 0, 0, 0, 0, 3e-6], atol=1e-21)
    # potential derivative is f
    eps = 1e-12
    num = (dead_zone_potential(d + eps, b) - dead_zone_potential(d - eps, b)) / (2 * eps)
    np.testing.assert_allclose(num, dead_zone(d, b), atol=1e-12)


def test_stage_table_hits_the_table_and_is_exact_for_constants():
    tab = synthetic_stiffness(21, 4e8, 0.08, crack_drop=0.2, positions_per_mesh_period=32)
    m = build_model(paper_pair(), Operating(), tab)
    st = m.stage_table(16)  # 32 half steps per mesh period: every row is a table point
    np.testing.assert_allclose(
        st[:-1, 0], tab.stiffness / math.cos(m.base_helix_angle) ** 2, rtol=1e-13
    )
    np.testing.assert_array_equal(st[-1], st[0])
    # between the grid points the spline is smooth and close to the analytic synthetic law
    fine = m.stage_table(64)[:-1:2, 0] * math.cos(m.base_helix_angle) ** 2  # 64 per mesh period
    theta = np.arange(fine.size) * 2 * math.pi / fine.size
    exact = (
        4e8
        * (1 + 0.08 * np.cos(21 * theta))
        * (1 - 0.2 * crack_window(theta, 21, 2 * 2 * math.pi / 21, 4.0))
    )
    assert np.max(np.abs(fine / exact - 1)) < 2e-4
    # a constant table stays exactly constant: no interpolation noise
    mc = _model()
    stc = mc.stage_table(128)
    assert np.ptp(stc[:, 0]) == 0.0 and np.ptp(stc[:, 1]) == 0.0


def test_transmission_error_columns_follow_eq_7():
    op = Operating(mean_error=1e-6, error_amplitude=3e-6, error_phase=0.4)
    m = _model(operating=op)
    n = 32
    st = m.stage_table(n)
    # Eq. (7) typed from the operating point: e(t) = e0 + er cos(z1 Ω t + φ), mesh frequency
    # z1 Ω with Ω the pinion speed [rad/s]; ė by differentiating it by hand
    mesh_w = paper_pair().pinion.teeth * op.speed
    assert m.mesh_angular_frequency == pytest.approx(mesh_w, rel=1e-15)
    t = np.arange(st.shape[0]) * (2 * math.pi / mesh_w) / (2 * n)
    e = op.mean_error + op.error_amplitude * np.cos(mesh_w * t + op.error_phase)
    e_rate = -op.error_amplitude * mesh_w * np.sin(mesh_w * t + op.error_phase)
    np.testing.assert_allclose(st[:, 2], e, rtol=0, atol=1e-17)
    np.testing.assert_allclose(st[:, 3], e_rate, rtol=0, atol=1e-12 * op.error_amplitude * mesh_w)
    # and ė is the time derivative of e: central difference of the table over one stage
    h = t[1] - t[0]
    central = (st[2:, 2] - st[:-2, 2]) / (2 * h)
    step_error = (mesh_w * h) ** 2 / 6  # relative truncation error of a central difference
    np.testing.assert_allclose(
        central, st[1:-1, 3], rtol=0, atol=1.1 * step_error * op.error_amplitude * mesh_w
    )


def test_build_model_rejects_mismatched_tables():
    with pytest.raises(ValueError, match="pinion_teeth = 20 does not match"):
        build_model(paper_pair(), Operating(), StiffnessTable.constant(4e8, 20))
    with pytest.raises(ValueError, match=r"base_helix_angle = 0\.1 rad does not match"):
        build_model(
            paper_pair(), Operating(), StiffnessTable.constant(4e8, 21, base_helix_angle=0.1)
        )
    with pytest.raises(ValueError, match="must be a StiffnessTable"):
        build_model(paper_pair(), Operating(), 4e8)  # type: ignore[arg-type]


def test_dof_names_order():
    assert DOF_NAMES == ("y1", "z1", "y2", "z2", "x")


def test_periodic_spline_is_scipys_periodic_cubic_spline():
    from scipy.interpolate import CubicSpline

    from gearfault.simulator.dynamics.model import PeriodicSpline

    y = np.random.default_rng(0).normal(size=50)
    grid = np.arange(51) * 2 * math.pi / 50
    scipy_spline = CubicSpline(grid, np.append(y, y[0]), bc_type="periodic")
    angle = np.linspace(-7.0, 20.0, 10001)
    ours = PeriodicSpline(y)(angle)
    np.testing.assert_allclose(ours, scipy_spline(np.mod(angle, 2 * math.pi)), rtol=0, atol=1e-12)
    np.testing.assert_allclose(PeriodicSpline(y)(grid[:-1]), y, rtol=0, atol=1e-12)
    # it reproduces sin 3θ within the cubic-spline bound (5/384) Δ⁴ max|f⁗|
    n = 64
    g = np.arange(n) * 2 * math.pi / n
    fine = np.linspace(0, 2 * math.pi, 777)
    err = np.max(np.abs(PeriodicSpline(np.sin(3 * g))(fine) - np.sin(3 * fine)))
    assert err < 5 / 384 * (2 * math.pi / n) ** 4 * 3**4
