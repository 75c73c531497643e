"""Mesh stiffness: ground-truth checks of the potential-energy model.

References used here:
* an independent implementation of the same energy model (Cartesian flank by radius,
  adaptive quadrature; :mod:`gearfault.simulator.mesh.reference`);
* analytic limits (Hertz constant, spur limit = sum of single pairs, q → 0 = healthy);
* ISO 6336-1 method B single and mesh stiffness (published standard) for a classic spur
  pair (Wu, Zuo & Parey 2008 / Tian 2004 geometry: z = 19/48, m = 3.2 mm, α = 20°,
  B = 16 mm, E = 206.8 GPa) and for the paper's helical pair;
* the paper's claims C1–C3 (Tables 2 and 3, Fig. 5).
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from gearfault.params import Crack, Gear, GearPair, MeshOptions, paper_pair
from gearfault.simulator.mesh.compliance import (
    crack_section,
    fillet_fit,
    fillet_specific_compliance,
    involute_point,
    tooth_profile,
    tooth_specific_compliance,
)
from gearfault.simulator.mesh.geometry import pair_geometry
from gearfault.simulator.mesh.iso6336 import iso_mesh_stiffness
from gearfault.simulator.mesh.reference import reference_tooth_compliance
from gearfault.simulator.mesh.stiffness import (
    FilletFitWarning,
    contact_path,
    mesh_stiffness,
    mesh_stiffness_over,
    tooth_pair_stiffness,
)

DEG = math.pi / 180.0
FAST = MeshOptions(slices=50, positions_per_mesh_period=32)


def spur_gear(teeth: int, bore: float, width: float = 16e-3) -> Gear:
    """A gear of the Wu, Zuo & Parey (2008) / Tian (2004) spur example."""
    return Gear(
        teeth=teeth,
        normal_module=3.2e-3,
        normal_pressure_angle=20 * DEG,
        helix_angle=0.0,
        hand="right",
        face_width=width,
        mass=1.0,
        bore_radius=bore,
        bearing_stiffness_y=1e8,
        bearing_stiffness_z=1e8,
        youngs_modulus=2.068e11,
        poisson_ratio=0.3,
    )


@pytest.fixture(scope="module")
def spur_pair() -> GearPair:
    return GearPair(spur_gear(19, 10e-3), spur_gear(48, 30e-3))


@pytest.fixture(scope="module")
def pair() -> GearPair:
    return paper_pair()


@pytest.fixture(scope="module")
def healthy(pair: GearPair):
    return mesh_stiffness(pair, None, FAST)


# ------------------------------------------------------------------------------- tooth level
@pytest.mark.parametrize("which", ["pinion", "gear"])
@pytest.mark.parametrize("depth", [0.0, 1e-3, 3e-3])
@pytest.mark.parametrize("weaken", [True, False])
def test_tooth_compliance_matches_independent_cartesian_reference(pair, which, depth, weaken):
    """Gauss–Legendre in the involute parameter vs adaptive quad over the radius."""
    profile = tooth_profile(pair.member(which))
    section = crack_section(profile, depth, 20 * DEG, weaken)
    lo = profile.base_half_angle - profile.involute_end + 1e-4
    hi = profile.base_half_angle - profile.tip_parameter - 1e-4
    phis = np.linspace(lo, hi, 9)
    fast = tooth_specific_compliance(profile, phis, section, 32)
    for i, phi in enumerate(phis):
        ref = reference_tooth_compliance(
            profile, float(phi), None if depth == 0 else section.ligament, weaken
        )
        for key in ("bending", "shear", "axial", "fillet"):
            assert getattr(fast, key)[i] == pytest.approx(ref[key], rel=1e-9)
        assert fast.load_angle[i] == pytest.approx(ref["load_angle"], abs=1e-12)


# Sainsot, Velex & Duverger (2004), J. Mech. Des. 126, 748–752: X* = A/θ_f² + B h_f² + C h_f/θ_f
# + D/θ_f + E h_f + F, typed here from the paper (also as printed in Chaari et al. 2009, Table 1),
# not imported, so a transcription error in the package's table fails this test
SAINSOT_TABLE = {
    "L": (-5.574e-5, -1.9986e-3, -2.3015e-4, 4.7702e-3, 0.0271, 6.8045),
    "M": (60.111e-5, 28.100e-3, -83.431e-4, -9.9256e-3, 0.1624, 0.9086),
    "P": (-50.952e-5, 185.50e-3, 0.0538e-4, 53.300e-3, 0.2895, 0.9236),
    "Q": (-6.2042e-5, 9.0889e-3, -4.0964e-4, 7.8297e-3, -0.1472, 0.6904),
}


@pytest.mark.parametrize("which", ["pinion", "gear"])
def test_fillet_term_is_sainsots_formula_with_the_published_table(pair, which):
    """δ_f/F = cos²α₁/(E b)·[L*(u_f/S_f)² + M*(u_f/S_f) + P*(1 + Q* tan²α₁)] per unit width."""
    profile = tooth_profile(pair.member(which))
    theta_f, h_f = profile.fillet_angle, profile.root_radius / profile.bore_radius
    big_l, big_m, big_p, big_q = (
        a / theta_f**2 + b * h_f**2 + c * h_f / theta_f + d / theta_f + e * h_f + f
        for a, b, c, d, e, f in (SAINSOT_TABLE[n] for n in "LMPQ")
    )
    s_f = 2 * profile.root_radius * theta_f
    load_angle = np.linspace(0.05, 0.45, 7)
    u_f = profile.base_radius / np.cos(load_angle) - profile.root_radius
    expected = (np.cos(load_angle) ** 2 / profile.youngs_modulus) * (
        big_l * (u_f / s_f) ** 2
        + big_m * (u_f / s_f)
        + big_p * (1 + big_q * np.tan(load_angle) ** 2)
    )
    np.testing.assert_allclose(
        fillet_specific_compliance(profile, load_angle), expected, rtol=1e-13
    )


def test_profile_branches_of_the_paper_pair(pair):
    """MODEL_NOTES §1: pinion r_b > r_f (straight root segment), gear r_b < r_f."""
    p, g = tooth_profile(pair.pinion), tooth_profile(pair.gear)
    assert p.has_root_segment and not g.has_root_segment
    # the straight segment keeps the base-circle half thickness r_b sin α₂ down to the root
    assert p.root_half_thickness == pytest.approx(p.base_radius * math.sin(p.base_half_angle))
    # the gear's crack starts on the involute at the root circle
    x, y = involute_point(g, g.involute_end)
    assert math.hypot(float(x), float(y)) == pytest.approx(g.root_radius, rel=1e-12)
    assert float(x) == pytest.approx(g.root_half_thickness, rel=1e-12)


def test_hertz_term_is_the_line_contact_formula(spur_pair):
    e, nu, b = 2.068e11, 0.3, 16e-3
    tp = tooth_pair_stiffness(spur_pair)
    expected = math.pi * e * b / (4.0 * (1.0 - nu**2))
    np.testing.assert_allclose(1.0 / tp.compliance["hertz"], expected, rtol=1e-14)


def test_situations_follow_the_crack_tip_height(pair):
    """Situation 1/3 exactly when the contact lies above g_c, i.e. the flank there is
    narrower than the ligament h_c1 (checked on the flank geometry)."""
    for which, above, below in (("pinion", 1, 2), ("gear", 3, 4)):
        crack = Crack(depth=1e-3, angle=20 * DEG, gear=which)
        tp = tooth_pair_stiffness(pair, crack=crack)
        sit = tp.pinion_situation if which == "pinion" else tp.gear_situation
        other = tp.gear_situation if which == "pinion" else tp.pinion_situation
        assert set(np.unique(sit)) == {above, below}
        assert np.all(other == 0)
        profile = tooth_profile(pair.member(which))
        h_c1 = crack_section(profile, 1e-3, 20 * DEG).ligament
        load = tp.pinion_load_angle if which == "pinion" else tp.gear_load_angle
        x_contact, _ = involute_point(profile, -load)
        np.testing.assert_array_equal(sit == above, x_contact < h_c1)


# ------------------------------------------------------------------- spur limit and ISO 6336
def test_spur_limit_is_the_sum_of_single_pairs(spur_pair):
    """β = 0, one slice: the mesh stiffness is the parallel sum of the pairs in contact."""
    per = 128
    table = mesh_stiffness(spur_pair, None, MeshOptions(slices=1, positions_per_mesh_period=per))
    path = contact_path(spur_pair)
    pb = path.geometry.base_pitch
    roll = np.arange(table.size) * pb / per
    expected = np.zeros(table.size)
    for m in range(-3, spur_pair.pinion.teeth + 1):
        u = roll - m * pb
        inside = (u >= 0) & (u < path.length)
        if np.any(inside):
            expected[inside] += tooth_pair_stiffness(spur_pair, u[inside]).stiffness
    np.testing.assert_allclose(table.stiffness, expected, rtol=2e-6)
    # the spur waveform alternates between one and two pairs (ε_α = 1.65)
    pairs = table.components["pairs_in_contact"]
    assert set(np.unique(pairs)) == {1.0, 2.0}
    assert np.mean(pairs) == pytest.approx(path.geometry.transverse_contact_ratio, rel=1e-2)


def test_spur_example_against_iso6336(spur_pair):
    """Published reference: ISO 6336-1 method B, c' and c_γα of the Wu/Tian spur pair.

    The potential-energy model (with Sainsot's fillet foundation) gives 11.6 N/(mm·µm) single
    pair (ISO c' 12.8) and 16.8 N/(mm·µm) mean (ISO c_γα 19.0): 10 % and 12 % below ISO.
    Tolerance ±20 %: the two are different models (beam + fitted foundation vs ISO's
    empirically corrected Weber/Schmidt values)."""
    iso = iso_mesh_stiffness(spur_pair)
    assert iso.in_n_per_mm_um(iso.single) == pytest.approx(12.83, abs=0.01)
    assert iso.in_n_per_mm_um(iso.mesh_alpha) == pytest.approx(19.04, abs=0.02)
    tp = tooth_pair_stiffness(spur_pair)
    table = mesh_stiffness(spur_pair, None, MeshOptions(slices=1, positions_per_mesh_period=256))
    b = spur_pair.face_width
    single = tp.stiffness.max() / b
    mean = table.mean / b
    assert single / iso.single == pytest.approx(1.0, abs=0.20)
    assert mean / iso.mesh_alpha == pytest.approx(1.0, abs=0.20)
    # the model's own numbers, pinned so that a change is seen (values in N/(mm·µm))
    assert single / 1e9 == pytest.approx(11.55, rel=5e-3)
    assert mean / 1e9 == pytest.approx(16.78, rel=5e-3)


def test_paper_pair_mean_against_iso6336(pair, healthy):
    """ISO c_γα of the paper's pair is 17.5 N/(mm·µm) (5.59e8 N/m for 32 mm); the sliced model
    gives 18.4 (5.89e8 N/m): +5 %.  Same order required (±25 %)."""
    iso = iso_mesh_stiffness(pair)
    assert iso.in_n_per_mm_um(iso.mesh_alpha) == pytest.approx(17.48, abs=0.02)
    ratio = healthy.mean / iso.mean_mesh_stiffness
    assert 0.75 < ratio < 1.25
    assert ratio == pytest.approx(1.054, abs=0.01)
    # single-pair maximum against c' (12.5 N/(mm·µm))
    tp = tooth_pair_stiffness(pair)
    assert tp.stiffness.max() / iso.single_pair_stiffness == pytest.approx(1.08, abs=0.02)


def test_paper_pair_healthy_statistics(healthy):
    """Pinned summary of the healthy TVMS (docs/notes/stiffness.md); ripple of order 10 %."""
    k = healthy.stiffness
    assert healthy.mean == pytest.approx(5.8946e8, rel=2e-3)
    assert k.min() == pytest.approx(5.630e8, rel=3e-3)
    assert k.max() == pytest.approx(6.189e8, rel=3e-3)
    assert 0.05 < healthy.ripple < 0.15
    # healthy table has one mesh period as its period
    per = FAST.positions_per_mesh_period
    np.testing.assert_allclose(k, np.roll(k, per), rtol=1e-12)
    assert np.mean(healthy.components["pairs_in_contact"]) == pytest.approx(1.5337, rel=1e-3)


# ---------------------------------------------------------------------------------- cracks
def test_crack_changes_only_bending_and_shear(pair, healthy):
    cracked = mesh_stiffness(pair, Crack(depth=2e-3, angle=20 * DEG), FAST)
    for name in ("hertz", "axial", "fillet", "pairs_in_contact"):
        np.testing.assert_allclose(cracked.components[name], healthy.components[name], rtol=1e-13)
    in_mesh = healthy.components["marked_pair"] > 0
    for name in ("bending", "shear"):
        assert np.all(cracked.components[name][in_mesh] < healthy.components[name][in_mesh])
        np.testing.assert_allclose(
            cracked.components[name][~in_mesh], healthy.components[name][~in_mesh], rtol=1e-13
        )
    np.testing.assert_allclose(cracked.stiffness[~in_mesh], healthy.stiffness[~in_mesh], rtol=1e-13)


def test_vanishing_crack_is_the_healthy_tooth(pair, healthy):
    diffs = []
    for q in (1e-6, 1e-7, 1e-8):
        t = mesh_stiffness(pair, Crack(depth=q, angle=20 * DEG), FAST)
        diffs.append(np.max(np.abs(t.stiffness / healthy.stiffness - 1.0)))
    assert diffs[-1] < 1e-7  # relative change ≈ 7.6 q/m
    # first order in q: the loss scales like q (the straight root segment loses q sin ν)
    assert diffs[0] / diffs[1] == pytest.approx(10.0, rel=0.05)
    assert diffs[1] / diffs[2] == pytest.approx(10.0, rel=0.05)
    # and the healthy root segment limit likewise
    t = mesh_stiffness(
        pair,
        Crack(depth=1e-8, angle=50 * DEG),
        MeshOptions(slices=50, positions_per_mesh_period=32, crack_weakens_root_segment=False),
    )
    assert np.max(np.abs(t.stiffness / healthy.stiffness - 1.0)) < 1e-7


def _reductions(pair, cases):
    base = mesh_stiffness(pair, None, FAST)
    out = []
    for q, nu in cases:
        t = mesh_stiffness(pair, Crack(depth=q, angle=nu * DEG), FAST)
        out.append((1.0 - t.mean / base.mean, 1.0 - t.stiffness.min() / base.stiffness.min()))
    return out


def test_claim_c1_depth_table2(pair):
    """Table 2 (ν = 20°): the TVMS falls monotonically with q, faster beyond 2 mm."""
    red = _reductions(pair, [(1e-3, 20), (2e-3, 20), (3e-3, 20)])
    mean = [0.0] + [r[0] for r in red]
    low = [0.0] + [r[1] for r in red]
    assert np.all(np.diff(mean) > 0) and np.all(np.diff(low) > 0)
    # accelerating: each millimetre costs more than the previous one
    steps = np.diff(mean)
    assert steps[2] > steps[1] > steps[0]
    assert np.diff(low)[2] > np.diff(low)[1]
    # values of docs/notes/stiffness.md (mean and minimum reductions, %); the mean losses are
    # also the exact face integral of the cracked tooth (test_stiffness_convergence)
    np.testing.assert_allclose(100 * np.array(mean[1:]), [0.138, 0.343, 0.629], atol=0.005)
    np.testing.assert_allclose(100 * np.array(low[1:]), [1.19, 2.97, 5.45], atol=0.03)


def test_claim_c2_angle_table3(pair):
    """Table 3 (q = 1 mm): the TVMS falls monotonically with ν = 15°, 30°, 50°."""
    red = _reductions(pair, [(1e-3, 15), (1e-3, 30), (1e-3, 50)])
    mean = [r[0] for r in red]
    low = [r[1] for r in red]
    assert 0 < mean[0] < mean[1] < mean[2]
    assert 0 < low[0] < low[1] < low[2]
    np.testing.assert_allclose(100 * np.array(mean), [0.098, 0.224, 0.404], atol=0.005)


def test_claim_c3_depth_matters_more_than_angle(pair):
    """Over the paper's ranges, q: 0 → 3 mm costs more stiffness than ν: 15° → 50°."""
    (d3,), (a15, a50) = (
        [r[0] for r in _reductions(pair, [(3e-3, 20)])],
        [r[0] for r in _reductions(pair, [(1e-3, 15), (1e-3, 50)])],
    )
    assert d3 > 1.5 * (a50 - a15)


def test_root_segment_choice(pair, healthy):
    """Cracking the straight root segment too (default) costs more stiffness than the printed
    Eq. (10), which leaves it healthy; the choice does nothing for a gear with r_b < r_f."""
    crack = Crack(depth=2e-3, angle=20 * DEG)
    weak = mesh_stiffness(pair, crack, FAST)
    printed = mesh_stiffness(
        pair,
        crack,
        MeshOptions(slices=50, positions_per_mesh_period=32, crack_weakens_root_segment=False),
    )
    loss_weak = healthy.mean - weak.mean
    loss_printed = healthy.mean - printed.mean
    assert loss_weak > loss_printed > 0
    gear_crack = Crack(depth=2e-3, angle=20 * DEG, gear="gear")
    a = tooth_pair_stiffness(pair, crack=gear_crack)
    b = tooth_pair_stiffness(
        pair, crack=gear_crack, options=MeshOptions(crack_weakens_root_segment=False)
    )
    np.testing.assert_array_equal(a.stiffness, b.stiffness)


def test_cracked_tooth_index_shifts_the_fault(pair):
    per = FAST.positions_per_mesh_period
    t0 = mesh_stiffness(pair, Crack(depth=2e-3, angle=20 * DEG, tooth=0), FAST)
    t5 = mesh_stiffness(pair, Crack(depth=2e-3, angle=20 * DEG, tooth=5), FAST)
    np.testing.assert_allclose(t5.stiffness, np.roll(t0.stiffness, 5 * per), rtol=1e-12)


def test_tooth_zero_enters_mesh_at_angle_zero(healthy):
    marked = healthy.components["marked_pair"]
    assert marked[0] == 0.0 and marked[1] > 0.0
    assert np.all(marked[-healthy.size // 2 :] == 0.0)
    # it stays in mesh for ε_α + ε_β mesh periods
    geo = pair_geometry(paper_pair())
    periods = np.count_nonzero(marked) / FAST.positions_per_mesh_period
    assert periods == pytest.approx(geo.total_contact_ratio, abs=2.0 / 32)


def test_wheel_crack_is_refused_for_one_revolution_and_handled_over_the_hunting_period(pair):
    crack = Crack(depth=2e-3, angle=20 * DEG, gear="gear")
    with pytest.raises(ValueError, match="not periodic over one pinion revolution"):
        mesh_stiffness(pair, crack, FAST)
    z1, z2 = pair.pinion.teeth, pair.gear.teeth
    step = 2 * math.pi / z1 / 16
    theta = np.arange(0, 2 * math.pi * 4, step)  # four pinion revolutions = 84 mesh periods
    opts = MeshOptions(slices=20)
    h = mesh_stiffness_over(pair, theta, None, opts).stiffness
    c = mesh_stiffness_over(pair, theta, crack, opts).stiffness
    reduced = c < h * (1 - 1e-9)
    mesh_period = theta * z1 / (2 * math.pi)
    # the cracked wheel tooth 0 is in mesh after 0 and after z2 = 65 mesh periods only
    where = mesh_period[reduced]
    assert np.all((where < 5) | ((where > z2) & (where < z2 + 5)))
    assert np.any(mesh_period[reduced] < 5) and np.any(mesh_period[reduced] > z2)
    # periodic over z2 pinion revolutions (gcd(21, 65) = 1)
    far = mesh_stiffness_over(pair, theta[:200] + 2 * math.pi * z2, crack, opts).stiffness
    np.testing.assert_allclose(far, c[:200], rtol=1e-9)


def test_bad_cracks_are_refused_with_the_allowed_range(pair):
    with pytest.raises(ValueError, match=r"allowed \[0, 0.00456"):
        mesh_stiffness(pair, Crack(depth=4.6e-3, angle=20 * DEG), FAST)
    with pytest.raises(ValueError, match=r"Crack.tooth = 21 is out of range"):
        mesh_stiffness(pair, Crack(depth=1e-3, angle=20 * DEG, tooth=21), FAST)
    with pytest.raises(ValueError, match="roll must lie in"):
        tooth_pair_stiffness(pair, roll=[-1e-3])


# ------------------------------------------------------------------------ fillet-fit range
def test_fillet_fit_range_of_the_paper_pair(pair):
    p, g = fillet_fit(pair.pinion), fillet_fit(pair.gear)
    assert p.inside and g.inside
    assert p.h_f == pytest.approx(1.632, abs=1e-3) and p.theta_f == pytest.approx(0.0957, abs=1e-4)
    assert g.h_f == pytest.approx(2.735, abs=1e-3) and g.theta_f == pytest.approx(0.0355, abs=1e-4)
    with warnings.catch_warnings():
        warnings.simplefilter("error", FilletFitWarning)
        mesh_stiffness(pair, None, FAST)


def test_outside_the_fillet_fit_is_reported():
    small_bore = GearPair(spur_gear(19, 3e-3), spur_gear(48, 30e-3))  # h_f = 8.8 > 7
    assert not fillet_fit(small_bore.pinion).inside
    with pytest.warns(FilletFitWarning, match=r"h_f = r_f/r_int = 8.8"):
        table = mesh_stiffness(small_bore, None, MeshOptions(slices=1))
    assert "extrapolated" in table.description
