"""Property tests of the mesh stiffness over random valid pairs and cracks (hypothesis)."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from gearfault.params import Crack, Gear, GearPair, MeshOptions
from gearfault.simulator.mesh.geometry import max_crack_depth, pair_geometry, root_radius
from gearfault.simulator.mesh.stiffness import (
    FilletFitWarning,
    contact_path,
    mesh_stiffness,
    mesh_stiffness_over,
)

DEG = math.pi / 180.0


@st.composite
def pairs_and_cracks(draw: st.DrawFn) -> tuple[GearPair, Crack]:
    z1 = draw(st.integers(17, 40))
    z2 = draw(st.integers(z1, 110))
    m_n = draw(st.floats(1.0e-3, 5.0e-3))
    alpha_n = draw(st.floats(17.0, 25.0)) * DEG
    beta = draw(st.sampled_from([0.0, 8.0, 15.0, 23.5, 30.0])) * DEG
    width = draw(st.floats(4.0, 25.0)) * m_n
    bore_fraction = draw(st.floats(0.3, 0.65))

    def gear(z: int, hand: str) -> Gear:
        probe = Gear(
            teeth=z,
            normal_module=m_n,
            normal_pressure_angle=alpha_n,
            helix_angle=beta,
            hand=hand,
            face_width=width,
            mass=1.0,
            bore_radius=1e-6,
            bearing_stiffness_y=1e8,
            bearing_stiffness_z=1e8,
        )
        return Gear(
            teeth=z,
            normal_module=m_n,
            normal_pressure_angle=alpha_n,
            helix_angle=beta,
            hand=hand,
            face_width=width,
            mass=1.0,
            bore_radius=bore_fraction * root_radius(probe),
            bearing_stiffness_y=1e8,
            bearing_stiffness_z=1e8,
        )

    pair = GearPair(gear(z1, "right"), gear(z2, "left"))
    try:
        contact_path(pair)
    except ValueError:
        assume(False)
    angle = draw(st.floats(10.0, 60.0)) * DEG
    depth = draw(st.floats(0.0, 0.9)) * max_crack_depth(pair.pinion, angle)
    tooth = draw(st.integers(0, z1 - 1))
    return pair, Crack(depth=depth, angle=angle, tooth=tooth)


SETTINGS = settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
OPTS = MeshOptions(slices=12, positions_per_mesh_period=16, quadrature_points=12)


@SETTINGS
@given(pairs_and_cracks())
def test_positive_finite_and_no_stiffer_than_healthy(case):
    pair, crack = case
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FilletFitWarning)
        healthy = mesh_stiffness(pair, None, OPTS)
        cracked = mesh_stiffness(pair, crack, OPTS)
    for t in (healthy, cracked):
        assert np.all(np.isfinite(t.stiffness)) and np.all(t.stiffness > 0)
        assert t.size == pair.pinion.teeth * OPTS.positions_per_mesh_period
    assert np.all(cracked.stiffness <= healthy.stiffness * (1 + 1e-12))
    # mean number of pairs in contact = transverse contact ratio (contact-line length / B)
    geo = pair_geometry(pair)
    assert np.mean(healthy.components["pairs_in_contact"]) == pytest.approx(
        geo.transverse_contact_ratio, rel=0.05
    )


@SETTINGS
@given(pairs_and_cracks())
def test_periodic_over_one_pinion_revolution(case):
    pair, crack = case
    theta = np.linspace(0.0, 2 * math.pi, 37)[:-1] + 0.01
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FilletFitWarning)
        a = mesh_stiffness_over(pair, theta, crack, OPTS).stiffness
        b = mesh_stiffness_over(pair, theta + 2 * math.pi, crack, OPTS).stiffness
        c = mesh_stiffness_over(pair, theta - 6 * math.pi, crack, OPTS).stiffness
        table = mesh_stiffness(pair, crack, OPTS)
        on_grid = mesh_stiffness_over(pair, table.angle[::7], crack, OPTS).stiffness
    np.testing.assert_allclose(b, a, rtol=1e-9)
    np.testing.assert_allclose(c, a, rtol=1e-9)
    np.testing.assert_allclose(on_grid, table.stiffness[::7], rtol=1e-9)


@SETTINGS
@given(pairs_and_cracks())
def test_invariant_to_the_slice_count(case):
    pair, crack = case
    assume(pair.pinion.helix_angle > 0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FilletFitWarning)
        coarse = mesh_stiffness(pair, crack, MeshOptions(slices=30, positions_per_mesh_period=16))
        fine = mesh_stiffness(pair, crack, MeshOptions(slices=120, positions_per_mesh_period=16))
    # second order in the slice count: over 99 random helical pairs the 30-slice table was within
    # 9.5e-4 of the 120-slice one, mean and pointwise; an O(1/N) slice-end error would be ≈ 1 %
    assert coarse.mean == pytest.approx(fine.mean, rel=3e-3)
    np.testing.assert_allclose(coarse.stiffness, fine.stiffness, rtol=5e-3)
