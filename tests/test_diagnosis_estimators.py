"""The DBSCAN/HDBSCAN diagnosers against constructed sections with known ground truth.

Synthetic sections in the units of the committed datasets (pinion y₁ [m], v_y1 [m/s]): a
steady motion strobed z₁ = 21 times per revolution for 20 revolutions, a tooth-locked crack as
per-tooth offsets decaying geometrically after the cracked tooth, chaos as Hénon-map scatter,
measurement noise as i.i.d. Gaussian.  Expected labels follow from the construction (which
teeth are farther than Eps from the period set), not from running the code.
"""

from __future__ import annotations

import copy
import math
import pickle
import re

import numpy as np
import pytest
from scipy.spatial.distance import cdist
from sklearn.base import clone
from sklearn.cluster import DBSCAN

from gearfault.diagnosis import rules as R
from gearfault.diagnosis.eps import eps_candidates, k_distances, knee
from gearfault.diagnosis.estimators import (
    DBSCANDiagnoser,
    HDBSCANDiagnoser,
    crack_arc_phases,
    dbscan_precomputed,
)
from gearfault.diagnosis.inputs import split_sections
from gearfault.diagnosis.scaling import estimate_rate, phase_plane_scale

Z = 21
REVS = 20
OMEGA = 2.2e4  # rad/s: velocity / displacement ratio of the mesh-frequency vibration
CENTRE = np.array([1.0e-5, -0.3])
AMPLITUDE = math.hypot(CENTRE[0], CENTRE[1] / OMEGA)  # phase-plane amplitude A [m]
DIRECTION = np.array([1.0, 1.0]) / math.sqrt(2.0)


def section(
    offsets_a: np.ndarray | None = None,
    noise_a: float = 0.0,
    seed: int = 0,
    revs: int = REVS,
    period: int = Z,
) -> np.ndarray:
    """A steady section: per-phase offsets in units of A (along DIRECTION), plus noise."""
    rng = np.random.default_rng(seed)
    n = revs * Z
    off = np.zeros(period) if offsets_a is None else np.asarray(offsets_a, dtype=float)
    phase = np.arange(n) % off.size
    u = off[phase, None] * DIRECTION[None, :] + noise_a * rng.normal(size=(n, 2))
    scale = np.array([AMPLITUDE, OMEGA * AMPLITUDE])
    return CENTRE + u * scale


def crack_offsets(first: float, ratio: float) -> np.ndarray:
    return first * ratio ** np.arange(Z)


def henon(n: int, seed: int = 0) -> np.ndarray:
    """Hénon map (a = 1.4, b = 0.3) scattered into the section at 0.05 A."""
    rng = np.random.default_rng(seed)
    x, y = 0.1 * rng.random(), 0.0
    out = np.empty((n, 2))
    for _ in range(200):
        x, y = 1.0 - 1.4 * x * x + y, 0.3 * x
    for i in range(n):
        x, y = 1.0 - 1.4 * x * x + y, 0.3 * x
        out[i] = (x, y)
    scale = np.array([AMPLITUDE, OMEGA * AMPLITUDE]) * 0.05
    return CENTRE + out * scale


def stack(sections: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    X = np.vstack(sections)
    g = np.concatenate([np.full(s.shape[0], k) for k, s in enumerate(sections)])
    return X, g


def healthy_training(n: int = 6, noise_a: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    secs = [section(noise_a=noise_a, seed=k) for k in range(n)]
    # a cracked section gives the velocity/position ratio to the rate estimate
    secs.append(section(crack_offsets(0.02, 0.6)))
    return stack(secs)


ESTIMATORS = [DBSCANDiagnoser, HDBSCANDiagnoser]


# ---------------------------------------------------------------------------------------------
# building blocks
# ---------------------------------------------------------------------------------------------
def test_dbscan_precomputed_equals_scikit_learn_on_random_sets():
    rng = np.random.default_rng(3)
    for _ in range(100):
        X = np.vstack(
            [
                rng.normal(size=(rng.integers(3, 30), 2)),
                rng.normal(size=(rng.integers(3, 30), 2)) * 0.3 + 3.0,
            ]
        )
        D = cdist(X, X)
        eps, ms = float(rng.uniform(0.1, 1.0)), int(rng.integers(2, 8))
        labels, core = dbscan_precomputed(D, eps, ms)
        ref = DBSCAN(eps=eps, min_samples=ms, metric="precomputed").fit(D)
        ref_core = np.zeros(X.shape[0], dtype=bool)
        ref_core[ref.core_sample_indices_] = True
        assert np.array_equal(core, ref_core)
        assert np.array_equal(labels < 0, ref.labels_ < 0)
        for k in np.unique(labels[core]):  # same partition of the core points
            assert np.unique(ref.labels_[core & (labels == k)]).size == 1


def test_k_distances_match_brute_force_and_define_dbscan_core_points():
    rng = np.random.default_rng(5)
    X = rng.normal(size=(60, 2))
    kd = k_distances(X, 5)
    D = cdist(X, X)
    brute = np.sort(np.sort(D, axis=1)[:, 4])  # 5 points including the point itself
    np.testing.assert_allclose(kd, brute, rtol=1e-12)
    eps = float(np.median(brute))
    core = np.zeros(60, dtype=bool)
    core[DBSCAN(eps=eps, min_samples=5).fit(X).core_sample_indices_] = True
    assert core.sum() == int(np.sum(np.sort(D, axis=1)[:, 4] <= eps))


def test_knee_of_a_two_slope_curve_is_the_corner():
    v = np.concatenate([np.linspace(0.0, 1.0, 80), np.linspace(1.0, 10.0, 20)[1:]])
    v = np.concatenate([v, [10.0]])
    assert knee(v) == pytest.approx(1.0)
    grid = eps_candidates(1.0, (0.25, 4.0), 5)
    np.testing.assert_allclose(grid, [0.25, 0.5, 1.0, 2.0, 4.0])
    with pytest.raises(ValueError, match="knee is 0"):
        eps_candidates(0.0, (0.25, 4.0), 5)


def test_hdbscan_min_samples_convention_differs_by_one():
    """hdbscan's min_samples = m excludes the point itself: MinPts = m + 1 in DBSCAN's terms.

    Checked on the clustering's own quantity: the minimum spanning tree of the mutual
    reachability distances max(core_i, core_j, d_ij) built with the core distance = distance
    to the 5th nearest point counting the point itself (scikit-learn's MinPts = 5) has the same
    total weight as hdbscan's tree with min_samples = 4.  (hdbscan's prediction data uses the
    m-th point instead — scikit-learn-contrib/hdbscan issue #560 — so approximate_predict sees
    core distances one neighbour shorter; the fitted GLOSH threshold absorbs that.)
    """
    import hdbscan
    from scipy.sparse.csgraph import minimum_spanning_tree

    rng = np.random.default_rng(7)
    X = rng.normal(size=(80, 2))
    D = cdist(X, X)
    core5 = np.sort(D, axis=1)[:, 4]  # 5 points including itself
    mreach = np.maximum(np.maximum(core5[:, None], core5[None, :]), D)
    np.fill_diagonal(mreach, 0.0)
    ref_weight = float(minimum_spanning_tree(mreach).sum())
    h = hdbscan.HDBSCAN(
        min_samples=4, min_cluster_size=5, gen_min_span_tree=True, prediction_data=True
    ).fit(X)
    weight = float(h.minimum_spanning_tree_.to_numpy()[:, 2].sum())
    assert weight == pytest.approx(ref_weight, rel=1e-9)
    np.testing.assert_allclose(h.prediction_data_.core_distances, np.sort(D, axis=1)[:, 3])
    assert HDBSCANDiagnoser(min_samples=5)._library_min_samples() == 4
    # DBSCAN(MinPts = 5) core points: exactly those with that core distance ≤ eps
    eps = float(np.median(core5))
    ref = np.zeros(80, dtype=bool)
    ref[DBSCAN(eps=eps, min_samples=5).fit(X).core_sample_indices_] = True
    assert np.array_equal(ref, core5 <= eps)


def test_rate_estimate_and_phase_plane_amplitude():
    s = section(crack_offsets(0.05, 0.7))
    assert estimate_rate([s]) == pytest.approx(OMEGA, rel=1e-9)
    centre, scale = phase_plane_scale(section(), OMEGA)
    assert scale[0] == pytest.approx(AMPLITUDE, rel=1e-12)
    assert scale[1] == pytest.approx(OMEGA * AMPLITUDE, rel=1e-12)
    np.testing.assert_allclose(centre, CENTRE)


def test_descriptors_separate_recurrence_chaos_and_noise():
    from gearfault.diagnosis.scaling import scale_section

    periodic, _ = R.section_descriptors(
        scale_section(section(crack_offsets(0.02, 0.6)), "phase-plane", OMEGA), Z
    )
    chaos, _ = R.section_descriptors(scale_section(henon(420), "phase-plane", OMEGA), Z)
    noise, _ = R.section_descriptors(scale_section(section(noise_a=0.01), "phase-plane", OMEGA), Z)
    assert periodic.recurrence < 1e-9 and periodic.tooth_locked
    assert chaos.recurrence > 0.8 and chaos.determinism < 0.2 and chaos.divergence > 0.5
    assert noise.recurrence > 0.8 and noise.determinism > 0.8 and not noise.tooth_locked
    rule = R.ChaosRule()
    assert [rule.is_chaotic(d) for d in (periodic, chaos, noise)] == [False, True, False]


def test_tooth_lock_f_test_false_lock_rate_on_pure_noise():
    """Under pure white noise F follows Fisher's F: locks ≈ 1e-3 of the time (here 0 of 200)."""
    from gearfault.diagnosis.scaling import scale_section

    locks = 0
    for k in range(200):
        u = scale_section(section(noise_a=0.01, seed=100 + k), "phase-plane", OMEGA)
        _, avg = R.section_descriptors(u, Z)
        locks += avg.tooth_locked
    assert locks <= 2  # binomial(200, 1e-3): P(≥ 3) ≈ 1e-3


def test_fit_chaos_rule_puts_thresholds_in_the_gaps():
    def d(rec: float, det: float, div: float) -> R.SectionDescriptors:
        return R.SectionDescriptors(400, 0.1, rec, 1, det, div, 0.0, 1.0, False, False)

    # each non-chaotic section fails exactly one test, so every threshold is needed
    descs = [
        d(0.9, 0.2, 0.8),
        d(0.8, 0.3, 0.9),
        d(0.95, 0.25, 0.7),  # chaos
        d(0.0, 0.05, 0.9),
        d(0.9, 1.0, 0.9),
        d(0.9, 0.05, 0.05),
    ]  # periodic, noise, torus
    y = np.array([True, True, True, False, False, False])
    rule, bacc = R.fit_chaos_rule(descs, y)
    assert bacc == 1.0
    assert [rule.is_chaotic(x) for x in descs] == y.tolist()
    assert 0.0 < rule.recurrence_threshold < 0.8
    assert 0.3 < rule.determinism_threshold < 1.0
    assert 0.05 < rule.divergence_threshold < 0.7
    # widest margin: each threshold at the centre of its gap
    assert rule.determinism_threshold == pytest.approx(0.65, abs=0.03)
    assert rule.divergence_threshold == pytest.approx(0.375, abs=0.03)


def test_fit_chaos_rule_weighs_every_section_alike():
    """Two chaotic sections, one of them barely recurrent (like a weakly chaotic run), and two
    regular ones that recur more than it: recognising it costs both regular sections.  The
    balanced accuracy (the criterion until session 12) took that trade (0.83 against 0.75) and
    called 840 regular points chaotic to gain 420; the accuracy over sections does not."""

    def d(rec: float, det: float, div: float) -> R.SectionDescriptors:
        return R.SectionDescriptors(420, 0.1, rec, 1, det, div, 0.0, 1.0, False, False)

    chaotic = [d(0.9, 0.2, 0.8), d(0.2, 0.2, 0.8)]
    regular = [d(0.25, 0.2, 0.8), d(0.25, 0.2, 0.8)]  # recur, but less exactly than periodic
    regular += [d(0.0, 0.05, 0.9), d(0.9, 1.0, 0.9), d(0.9, 0.05, 0.05), d(0.8, 0.9, 0.6)]
    y = np.array([True, True] + [False] * 6)
    rule, bacc = R.fit_chaos_rule(chaotic + regular, y)
    assert [rule.is_chaotic(x) for x in chaotic + regular] == [True] + [False] * 7
    assert 0.25 < rule.recurrence_threshold < 0.9
    # the centre of the optimal midpoints 0.525 and 0.85 (between 0.25 / 0.8 and 0.8 / 0.9)
    assert rule.recurrence_threshold == pytest.approx(0.6875)
    assert bacc == pytest.approx(0.75)  # reported: the fitted rule's balanced accuracy


def test_noise_residual_floor_is_the_null_quantile_of_the_residual_determinism():
    """A period-21 crack seen through white noise: its within-phase residuals are i.i.d., so
    their determinism falls under ``1 − 3/√n`` in ≈ 5e-4 of sections (Monte Carlo 10⁻³
    quantile 0.867 at n = 420, floor 0.854) and under the 5 % quantile 0.923 in ≈ 5 %."""
    rng = np.random.default_rng(np.random.SeedSequence(20261221))
    for revs in (5, 20):
        n = revs * Z
        phase = np.arange(n) % Z
        pattern = crack_offsets(0.04, 0.7)[phase][:, None] * DIRECTION[None, :]
        floor = R.noise_residual_floor(n)
        values = []
        for _ in range(600):
            u = pattern + 0.01 * rng.normal(size=(n, 2))
            avg = R.average_by_phase(u, Z)
            values.append(R.determinism(u - avg.points[avg.phase]))
        v = np.array(values)
        assert np.mean(v < floor) <= 0.005  # binomial(600, 1e-3): P(> 3) ≈ 2e-3
        assert np.mean(v < floor + 1.0 / math.sqrt(n)) >= 0.005  # and not far below the tail
    assert R.noise_residual_floor(420) == pytest.approx(1.0 - 3.0 / math.sqrt(420))


def test_a_periodic_section_seen_through_noise_is_never_chaotic():
    """Recurrence, determinism and divergence are scale-free, so noise at a fifth of a
    section's spread can pass thresholds as loose as these (the reference models' did for
    period-21 cracks of ``heldout_operating``); the tooth lock plus residuals that i.i.d.
    noise explains veto the call.  Chaos forced once per revolution is tooth-locked too, but
    its residuals stay deterministic, so it is still chaotic."""
    from gearfault.diagnosis.scaling import scale_section

    loose = R.ChaosRule(0.1, 0.99, 0.1)
    noisy_crack = section(crack_offsets(0.04, 0.7), noise_a=0.01, seed=3)
    forced_chaos = henon(REVS * Z) + (section(crack_offsets(0.05, 0.7)) - CENTRE)
    descs = [
        R.section_descriptors(scale_section(X, "phase-plane", OMEGA), Z)[0]
        for X in (noisy_crack, forced_chaos)
    ]
    for d in descs:  # both pass every threshold and are tooth-locked
        assert d.recurrence > 0.1 and d.determinism < 0.99 and d.divergence > 0.1
        assert d.tooth_locked
    assert [loose.is_chaotic(d) for d in descs] == [False, True]
    assert loose.probability(descs[0]) < 0.01 and loose.probability(descs[1]) > 0.5
    crack, chaos = descs
    assert crack.residual_determinism > R.noise_residual_floor(crack.n_points)
    assert chaos.residual_determinism < 0.3
    assert [d.periodic_through_noise for d in descs] == [True, False]


@pytest.mark.parametrize("model", ["reference-dbscan", "reference-hdbscan"])
def test_committed_period_21_cracks_seen_through_noise_are_faulty(model):
    """Runs 87 (3 mm) and 113 (2 mm) of ``heldout_operating``: period-21 motions, tooth-lock
    F ≈ 290 / 380, whose recurrence, determinism and divergence pass the fitted thresholds;
    until session 13 both models called them chaotic (840 points)."""
    from pathlib import Path

    from gearfault.diagnosis.evaluate import load_sections
    from gearfault.diagnosis.modelfile import load_model

    root = Path(__file__).resolve().parents[1]
    data = load_sections(root / "datasets" / "heldout_operating")
    est = load_model(root / "models" / model).estimator
    rule = est.chaos_rule_
    keep = np.isin(data.groups, [87, 113])
    d = est.diagnose(data.X[keep], groups=data.groups[keep])
    assert sorted(int(i) for i in d.section_ids) == [87, 113]
    for desc in d.descriptors:
        assert desc.recurrence > rule.recurrence_threshold
        assert desc.determinism < rule.determinism_threshold
        assert desc.divergence > rule.divergence_threshold
        assert desc.lock_statistic > 100 and desc.residual_determinism > 0.9
    assert list(d.section_labels) == ["faulty", "faulty"]
    assert "chaotic" not in set(d.point_labels)
    assert all(desc.periodic_through_noise for desc in d.descriptors)
    # residuals 1.7 and 3.2 standard deviations above the floor: a confident veto
    assert (d.chaos_probability < 0.05).all() and (d.section_confidence > 0.9).all()
    frame = d.sections_frame()  # what `gearfault diagnose` prints and writes
    assert frame["periodic_through_noise"].tolist() == [True, True]
    assert (frame["divergence"] > rule.divergence_threshold).all()


# ---------------------------------------------------------------------------------------------
# the estimators on constructed sections
# ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize("cls", ESTIMATORS)
def test_cracked_section_fault_teeth_are_those_beyond_eps(cls):
    X, g = healthy_training()
    est = cls(strobes_per_revolution=Z, eps=2e-3, noise_eps=3.0, section_fault_share=0.02)
    est.fit(X, None, g)
    offsets = crack_offsets(0.02, 0.6)  # teeth 0–4 above 2e-3 A, 5–20 below
    sec = section(offsets)
    d = est.diagnose(sec)
    tooth_fault = d.point_labels[:Z] == "fault"
    assert tooth_fault.tolist() == (offsets > 2e-3 + 1e-4).tolist()
    assert np.array_equal(d.point_labels, np.tile(d.point_labels[:Z], REVS))  # tooth-locked
    assert d.section_labels[0] == "faulty"
    assert d.fault_share[0] == pytest.approx(5 / 21)
    assert 0.5 <= d.section_confidence[0] <= 1.0


def test_crack_arc_phases_keeps_the_run_of_the_farthest_phase():
    f = np.array([True, True, False, False, True, True])
    # the farthest phase (index 5) is in the run 4, 5, 0, 1 (cyclic)
    d = np.array([0.5, 0.2, 0.0, 0.0, 0.3, 0.9])
    assert crack_arc_phases(f, d).tolist() == [True, True, False, False, True, True]
    f = np.array([True, False, True, True, False, True, False])
    d = np.array([0.4, 0.0, 0.6, 0.8, 0.0, 0.9, 0.0])
    assert crack_arc_phases(f, d).tolist() == [False, False, False, False, False, True, False]
    d[5] = 0.1  # now the run 2, 3 holds the farthest phase
    assert crack_arc_phases(f, d).tolist() == [False, False, True, True, False, False, False]
    for flags in (np.zeros(5, bool), np.ones(5, bool)):
        assert crack_arc_phases(flags, np.arange(5.0)).tolist() == flags.tolist()


@pytest.mark.parametrize("cls", ESTIMATORS)
def test_a_fault_phase_off_the_crack_arc_is_periodic(cls):
    """Teeth 0–4 relax after the crack (beyond Eps = 2e-3 A); tooth 12 alone sits 6e-3 A off.

    With ``crack_arc`` (the default) only the arc 0–4 holds faults; without, tooth 12 too.
    """
    X, g = healthy_training()
    offsets = crack_offsets(0.02, 0.6)
    offsets[12] = 6e-3
    arc = np.arange(Z) < 5
    for crack_arc, expected in ((True, arc), (False, arc | (np.arange(Z) == 12))):
        est = cls(
            strobes_per_revolution=Z,
            eps=2e-3,
            noise_eps=3.0,
            section_fault_share=0.02,
            crack_arc=crack_arc,
        ).fit(X, None, g)
        d = est.diagnose(section(offsets))
        assert (d.point_labels[:Z] == "fault").tolist() == expected.tolist(), crack_arc
        assert d.section_labels[0] == "faulty"
    with pytest.raises(ValueError, match="crack_arc = 'yes' must be True or False"):
        cls(strobes_per_revolution=Z, crack_arc="yes").fit(X, None, g)


@pytest.mark.parametrize("cls", ESTIMATORS)
def test_fault_noise_moves_out_with_depth_as_in_fig22(cls):
    """Deeper cracks (larger first offset) make more teeth fault points (MODEL_NOTES C11)."""
    X, g = healthy_training()
    est = cls(strobes_per_revolution=Z, eps=2e-3, noise_eps=3.0, section_fault_share=0.02)
    est.fit(X, None, g)
    shares = [
        est.diagnose(section(crack_offsets(a, 0.6))).fault_share[0]
        for a in (0.001, 0.005, 0.02, 0.08)
    ]
    assert shares[0] == 0.0
    assert shares == sorted(shares) and shares[-1] > shares[1]


@pytest.mark.parametrize("cls", ESTIMATORS)
def test_healthy_period_k_motions_are_not_faults(cls):
    """A period-3 (3 | z₁) or period-2 (P = 2 revolutions) healthy orbit: all periodic."""
    X, g = healthy_training()
    est = cls(strobes_per_revolution=Z, eps=2e-3, noise_eps=3.0, section_fault_share=0.02)
    est.fit(X, None, g)
    for period, offs in ((3, [0.0, 0.05, -0.04]), (2, [0.0, 0.06])):
        sec = section(np.array(offs), period=period, revs=REVS)
        d = est.diagnose(sec)
        assert set(d.point_labels) == {"periodic"}, period
        assert d.section_labels[0] == "healthy"


@pytest.mark.parametrize("cls", ESTIMATORS)
def test_chaotic_scatter_is_chaotic_and_fixed_point_healthy(cls):
    X, g = healthy_training()
    est = cls(strobes_per_revolution=Z).fit(X, None, g)
    X2, g2 = stack([henon(420, seed=1), section()])
    d = est.diagnose(X2, g2)
    assert d.section_labels.tolist() == ["chaotic", "healthy"]
    assert set(d.point_labels[g2 == 0]) == {"chaotic"}
    assert set(d.point_labels[g2 == 1]) == {"periodic"}
    assert d.section_confidence[1] == pytest.approx(1.0)


@pytest.mark.parametrize("cls", ESTIMATORS)
def test_noisy_healthy_sections_keep_false_alarms_low_and_locked_cracks_are_found(cls):
    X, g = healthy_training(n=8, noise_a=0.01)
    est = cls(strobes_per_revolution=Z).fit(X, None, g)
    healthy = [section(noise_a=0.01, seed=50 + k) for k in range(10)]
    cracked = [section(crack_offsets(0.04, 0.7) + 0.0, noise_a=0.01, seed=80 + k) for k in range(5)]
    Xt, gt = stack(healthy + cracked)
    d = est.diagnose(Xt, gt)
    healthy_fault_points = np.mean(d.point_labels[gt < 10] == "fault")
    assert healthy_fault_points <= 0.03
    assert (d.section_labels[:10] == "healthy").sum() >= 9
    assert (d.section_labels[10:] == "faulty").all()
    assert not np.any(d.section_labels == "chaotic")


@pytest.mark.parametrize("cls", ESTIMATORS)
def test_quasi_periodic_torus_is_regular(cls):
    """Points on an ellipse with golden-mean rotation: predictable, not recurrent, not chaos."""
    X, g = healthy_training()
    est = cls(strobes_per_revolution=Z).fit(X, None, g)
    n = REVS * Z
    theta = 2 * math.pi * ((math.sqrt(5) - 1) / 2) * np.arange(n)
    u = 0.05 * np.c_[np.cos(theta), 0.5 * np.sin(theta)]
    sec = CENTRE + u * np.array([AMPLITUDE, OMEGA * AMPLITUDE])
    d = est.diagnose(sec)
    assert d.section_labels[0] != "chaotic"
    assert d.descriptors[0].divergence < 0.1


def kicked_torus(
    kick_a: float, noise_a: float, rng: np.random.Generator, rho: float = (math.sqrt(5) - 1) / 2
) -> np.ndarray:
    """Offsets [A] of a torus section: the strobe map turns the state by 2πρ and halves its
    distance from a circle of 0.05 A; with ``kick_a`` [A] the map from tooth 0 of every
    revolution adds that much along DIRECTION as well (a crack), after which the orbit relaxes
    back to the circle.  Seen through ``noise_a`` [A] of noise per point."""
    n = REVS * Z
    state = np.array([0.05, 0.0])
    out = np.empty((n, 2))
    for i in range(-10 * Z, n):
        if i >= 0:
            out[i] = state
        radius = 0.05 + 0.5 * (math.hypot(*state) - 0.05)
        angle = math.atan2(state[1], state[0]) + 2 * math.pi * rho
        state = radius * np.array([math.cos(angle), math.sin(angle)])
        if i % Z == 0:
            state = state + kick_a * DIRECTION
    return out + noise_a * rng.normal(size=(n, 2))


def test_strobe_map_statistic_tells_a_kicked_torus_from_a_healthy_one():
    """100 tori at random rotation numbers ρ, 1e-3 A of noise, ρ z₁ at least 0.1 from a whole
    number: with the same map at every tooth the statistic stays below 2.5 (measured: median
    1.05, largest 1.98), so none reaches the threshold 4; with a 5e-3 A kick at one tooth every
    one exceeds it (measured: 5.0–10.8, median 8.3).  Nearer a 1 : z₁ resonance the phases sit on
    separate arcs and a healthy torus reaches 3.49 (ρ z₁ = 4.995), the tail measured on the
    simulated tori (``TORUS_MAP_THRESHOLD``)."""
    rng = np.random.default_rng(0)
    healthy, kicked = [], []
    while len(healthy) < 100:
        rho = float(rng.uniform(0.05, 0.45))
        if not 0.1 <= (rho * Z) % 1.0 <= 0.9:
            continue
        healthy.append(R.torus_map_statistic(kicked_torus(0.0, 1e-3, rng, rho), Z))
        kicked.append(R.torus_map_statistic(kicked_torus(5e-3, 1e-3, rng, rho), Z))
    assert max(healthy) < 2.5 < R.TORUS_MAP_THRESHOLD
    assert 0.7 < float(np.median(healthy)) < 1.4
    assert min(kicked) > R.TORUS_MAP_THRESHOLD
    assert float(np.median(kicked)) > 2 * R.TORUS_MAP_THRESHOLD


def test_strobe_map_statistic_refuses_bad_input_and_short_sections():
    u = kicked_torus(5e-3, 1e-3, np.random.default_rng(1))
    with pytest.raises(ValueError, match="strobes_per_revolution = 1 must be ≥ 2"):
        R.torus_map_statistic(u, 1)
    with pytest.raises(ValueError, match="neighbours = 1 must be ≥ 2"):
        R.torus_map_statistic(u, Z, neighbours=1)
    with pytest.raises(ValueError, match="bias_neighbours = 0 must be ≥ 1"):
        R.torus_map_statistic(u, Z, bias_neighbours=0)
    with pytest.raises(ValueError, match=r"u must have shape \(n, d\), got \(420,\)"):
        R.torus_map_statistic(u[:, 0], Z)
    assert math.isnan(R.torus_map_statistic(u[: 3 * Z], Z))  # 62 steps < 3 z₁
    assert math.isfinite(R.torus_map_statistic(u[: 3 * Z + 1], Z))  # 63 steps


@pytest.mark.parametrize("cls", ESTIMATORS)
def test_a_torus_whose_map_changes_at_one_tooth_is_faulty(cls):
    """A kicked torus (5e-3 A at one tooth, 1e-3 A of noise) stays on its arcs point by point,
    so the arcs alone call it healthy; with ``torus_map`` the section is faulty, its points
    unchanged.  The same torus without the kick stays healthy."""
    X, g = healthy_training()
    est = cls(strobes_per_revolution=Z).fit(X, None, g)
    assert est.torus_map is True
    scale = np.array([AMPLITUDE, OMEGA * AMPLITUDE])
    kicked = CENTRE + kicked_torus(5e-3, 1e-3, np.random.default_rng(4)) * scale
    plain = CENTRE + kicked_torus(0.0, 1e-3, np.random.default_rng(4)) * scale
    Xt, gt = stack([kicked, plain])
    on = est.diagnose(Xt, gt)
    off = clone(est).set_params(torus_map=False).fit(X, None, g).diagnose(Xt, gt)
    assert off.section_labels.tolist() == ["healthy", "healthy"]
    assert on.section_labels.tolist() == ["faulty", "healthy"]
    assert on.section_confidence[0] > 0.9
    assert np.array_equal(on.point_labels, off.point_labels)
    assert on.fault_share[0] == off.fault_share[0] < est.section_fault_share_
    assert not np.any(on.point_labels == "chaotic")


def period3_section(kick_a: float, rng: np.random.Generator) -> np.ndarray:
    """Offsets [A] of a healthy period-3 orbit at three random levels, with ``kick_a`` [A] on
    tooth 0 of every revolution (a small crack), seen through 5e-3 A of noise per point."""
    n = REVS * Z
    levels = rng.uniform(-0.05, 0.05, 3)
    orbit = levels[np.arange(n) % 3][:, None] * DIRECTION[None, :]
    orbit[np.arange(n) % Z == 0] += kick_a * DIRECTION
    return orbit + 5e-3 * rng.normal(size=(n, 2))


def test_subperiod_test_size_and_the_noisy_cracks_it_clears():
    """The sub-period test's F null holds: over 400 noisy healthy period-3 orbits a sub-period
    is refused in about ``significance`` of them (at 0.05: 20 expected, sd 4.4, 19 measured;
    at 10⁻³: 1).  A crack of 0.006 A on one tooth of such an orbit (1.2 × the noise of one
    point, 5.4 × that of its phase mean) is cleared as a healthy period-3 motion in 297 of 400
    at 10⁻³ and in 97 at 0.05."""
    rng = np.random.default_rng(21)
    refused = {1e-3: 0, 0.05: 0}
    cleared = {1e-3: 0, 0.05: 0}
    for _ in range(400):
        healthy = R.average_by_phase(period3_section(0.0, rng), Z)
        cracked = R.average_by_phase(period3_section(0.006, rng), Z)
        for level in refused:
            refused[level] += R.symmetric_subperiod(healthy, Z, 1e-9, level) != 3
            cleared[level] += R.symmetric_subperiod(cracked, Z, 1e-9, level) == 3
    assert 5 <= refused[0.05] <= 40
    assert refused[1e-3] <= 3
    assert cleared[1e-3] >= 200
    assert cleared[0.05] <= 150
    assert R.SUBPERIOD_SIGNIFICANCE == 1e-3
    with pytest.raises(ValueError, match=r"significance = 0.0 must lie in \(0, 1\)"):
        R.symmetric_subperiod(healthy, Z, 1e-9, 0.0)


@pytest.mark.parametrize("cls", [DBSCANDiagnoser, HDBSCANDiagnoser])
def test_subperiod_significance_trades_a_noisy_crack_for_healthy_period_k_motions(cls):
    """A 0.006 A crack on a noisy healthy period-3 orbit whose asymmetry p-value lies between
    10⁻³ and 0.05: cleared as a healthy period-3 motion at the default
    ``subperiod_significance`` (10⁻³), faulty at 0.05; the healthy orbit itself is healthy at
    both."""
    X, g = healthy_training()
    params = {"strobes_per_revolution": Z, "eps": 2e-3, "noise_eps": 3.0}
    est = cls(**params, section_fault_share=0.02).fit(X, None, g)
    assert est.subperiod_significance == R.SUBPERIOD_SIGNIFICANCE == 1e-3
    wider = clone(est).set_params(subperiod_significance=0.05).fit(X, None, g)
    scale = np.array([AMPLITUDE, OMEGA * AMPLITUDE])
    healthy = CENTRE + period3_section(0.0, np.random.default_rng(2)) * scale
    cracked = CENTRE + period3_section(0.006, np.random.default_rng(2)) * scale  # same noise
    avg = est._prepare(cracked).avg
    assert avg.tooth_locked and avg.points.shape[0] == Z
    assert R.symmetric_subperiod(avg, Z, 1e-9, 1e-3) == 3
    assert R.symmetric_subperiod(avg, Z, 1e-9, 0.05) is None
    assert est.diagnose(cracked).section_labels[0] == "healthy"
    assert wider.diagnose(cracked).section_labels[0] == "faulty"
    for model in (est, wider):
        assert model.diagnose(healthy).section_labels[0] == "healthy"
    for bad in (0.0, 0.6, "0.05", True):
        with pytest.raises(ValueError, match="subperiod_significance"):
            cls(**params, subperiod_significance=bad).fit(X, None, g)


def test_strobe_period_is_the_first_exact_lag_that_is_no_whole_revolution():
    rng = np.random.default_rng(3)
    states = rng.normal(size=(10, 2))
    u = states[np.arange(REVS * Z) % 10]  # period 10 strobes, z₁ = 21 ∤ 10
    assert R.strobe_period(u, Z) == 10
    u7 = rng.normal(size=(7, 2))[np.arange(REVS * Z) % 7]
    assert R.strobe_period(u7, Z) == 7  # 7 | 21, but 7 strobes are no whole revolution
    cracked = crack_offsets(0.02, 0.6)[np.arange(REVS * Z) % Z][:, None] * DIRECTION[None, :]
    assert R.strobe_period(cracked, Z) == 0  # repeats only after whole revolutions
    noisy = u + 0.05 * rng.normal(size=u.shape)  # not exact any more
    assert R.strobe_period(noisy, Z) == 0


def test_symmetric_subperiod_tells_a_healthy_period_k_orbit_from_a_crack():
    """The sub-period test on averaged revolutions of 21 phases (20 revolutions).

    A noisy healthy period-3 orbit is tooth-locked (its phase means differ) but symmetric
    under a shift by 3 strobes: k = 3.  A noisy crack (one tooth perturbs the revolution, the
    next ones relax) is locked too and maps onto itself under no shift but z₁: None.  Without
    within-phase noise the tolerance decides, once each way.
    """
    rng = np.random.default_rng(11)
    n = REVS * Z
    phase = np.arange(n) % Z
    period3 = np.array([0.0, 0.05, -0.04])[np.arange(n) % 3][:, None] * DIRECTION[None, :]
    avg3 = R.average_by_phase(period3 + 0.005 * rng.normal(size=(n, 2)), Z)
    assert avg3.tooth_locked
    assert R.symmetric_subperiod(avg3, Z, 1e-3) == 3
    crack = crack_offsets(0.04, 0.7)[phase][:, None] * DIRECTION[None, :]
    avg_crack = R.average_by_phase(crack + 0.005 * rng.normal(size=(n, 2)), Z)
    assert avg_crack.tooth_locked
    assert R.symmetric_subperiod(avg_crack, Z, 1e-3) is None
    # noise-free: every phase within the tolerance of its class mean (phase mod 3 or 7)
    exact = R.average_by_phase(period3, Z)
    assert exact.within_variance < 1e-30  # rounding only
    assert R.symmetric_subperiod(exact, Z, 1e-9) == 3
    exact_crack = R.average_by_phase(crack, Z)
    assert R.symmetric_subperiod(exact_crack, Z, 1e-3) is None  # tooth 0: 0.031 A off its mean
    assert R.symmetric_subperiod(exact_crack, Z, 0.05) == 3  # a tolerance above the crack
    assert R.symmetric_subperiod(avg3, None, 1e-3) is None  # no tooth count: no test


def circle_offsets(
    radius_a: float = 0.03,
    kick_a: float = 0.0,
    start: float = 0.0,
    revolutions: int = 4,
    turns: int = 5,
) -> np.ndarray:
    """The 20 revolutions of a healthy orbit that repeats after ``revolutions`` revolutions: a
    circle of ``radius_a`` [A] turned ``turns`` / (``revolutions`` · z₁) of a turn per strobe
    (``turns`` coprime with ``revolutions`` · z₁: no shorter period; each tooth sees states
    evenly spread around the circle), plus ``kick_a`` [A] on tooth 5 of every revolution (a
    crack)."""
    i = np.arange(REVS * Z)
    angle = start + 2.0 * np.pi * turns * i / (revolutions * Z)
    off = radius_a * np.column_stack([np.cos(angle), np.sin(angle)])
    off[i % Z == 5] += kick_a * DIRECTION
    return off


def circle_section(offsets: np.ndarray, noise_a: float = 0.0, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    u = offsets + noise_a * rng.normal(size=offsets.shape)
    return CENTRE + u * np.array([AMPLITUDE, OMEGA * AMPLITUDE])


@pytest.mark.parametrize("revolutions", [4, 6, 7])
def test_revolution_profile_test_on_long_period_orbits(revolutions):
    """The one-revolution profile of a healthy orbit that repeats after 4, 6 or 7 revolutions
    is flat (each tooth sees states evenly spread around the orbit), that of a crack is not.
    400 noisy healthy orbits of random radius and start (noise 5e-3 A per point): the
    section's own tooth-lock test locks all 400, the F test of the profile at its significance
    of 0.05 between 5 and 40 (expected 20, sd 4.4; 19, 19 and 15 locked) — also when 20
    revolutions are no whole number of periods and the phases average 3 or 4 (2 or 3)
    points.  The same orbits with a 0.015 A kick on one tooth (3× the noise of one point): all
    locked, also at the tooth-lock test's 10⁻³.  Noise-free, the tolerance decides."""
    rng = np.random.default_rng(revolutions)
    period = revolutions * Z
    healthy_locked = own_locked = cracked_locked = 0
    for _ in range(400):
        radius, start = rng.uniform(0.01, 0.05), rng.uniform(0, 2 * np.pi)
        noise = 5e-3 * rng.normal(size=(REVS * Z, 2))
        avg = R.average_by_phase(circle_offsets(radius, 0.0, start, revolutions) + noise, period)
        own_locked += avg.tooth_locked
        healthy_locked += R.revolution_profile_locked(avg, Z, 1e-9)  # the F test alone
        cracked = circle_offsets(radius, 0.015, start, revolutions) + noise
        cracked_avg = R.average_by_phase(cracked, period)
        cracked_locked += R.revolution_profile_locked(cracked_avg, Z, 1e-3, significance=1e-3)
    assert own_locked == 400
    assert 5 <= healthy_locked <= 40
    assert cracked_locked == 400
    exact = R.average_by_phase(circle_offsets(revolutions=revolutions), period)
    assert not R.revolution_profile_locked(exact, Z, 1e-9)  # flat to rounding
    kicked = R.average_by_phase(circle_offsets(kick_a=0.01, revolutions=revolutions), period)
    assert R.revolution_profile_locked(kicked, Z, 1e-3)  # tooth 5: ≈ 0.0095 A off the centre
    assert not R.revolution_profile_locked(kicked, Z, 0.01)  # a tolerance above the crack
    with pytest.raises(ValueError, match="teeth = 20 must be ≥ 2 and divide the number of phases"):
        R.revolution_profile_locked(exact, 20, 1e-3)
    with pytest.raises(ValueError, match=r"significance = 1.0 must lie in \(0, 1\)"):
        R.revolution_profile_locked(exact, Z, 1e-3, significance=1.0)


@pytest.mark.parametrize("cls", ESTIMATORS)
def test_a_healthy_long_period_orbit_is_healthy_and_its_crack_is_found(cls):
    """A noisy healthy orbit that repeats after 4 revolutions is tooth-locked at 84 phases,
    which lie on a circle 0.03 A from its centre: without the profile test every phase is a
    fault.  Its
    one-revolution profile is flat, so it is healthy; with a 0.01 A kick on tooth 5 of every
    revolution it is not, and the section is faulty."""
    X, g = healthy_training()
    params = {"strobes_per_revolution": Z, "eps": 2e-3, "noise_eps": 3.0}
    est = cls(**params, section_fault_share=0.02).fit(X, None, g)
    off = clone(est).set_params(revolution_profile=False).fit(X, None, g)
    healthy = circle_section(circle_offsets(), 1e-3, seed=2)
    prep = est._prepare(healthy)
    assert prep.avg.points.shape[0] == 4 * Z and prep.avg.tooth_locked
    d = est.diagnose(healthy)
    assert d.section_labels[0] == "healthy" and set(d.point_labels) == {"periodic"}
    assert off.diagnose(healthy).section_labels[0] == "faulty"
    cracked = circle_section(circle_offsets(kick_a=0.01), 1e-3, seed=2)
    assert est.diagnose(cracked).section_labels[0] == "faulty"
    with pytest.raises(ValueError, match="revolution_profile = 1 must be True or False"):
        cls(**params, revolution_profile=1).fit(X, None, g)


@pytest.mark.parametrize("model", ["reference-dbscan", "reference-hdbscan"])
def test_committed_healthy_long_period_runs_are_healthy(model):
    """A false alarm of the reference models of session 16 on ``heldout_depth`` (run 10, period
    54 mesh periods, averaged over 4 revolutions): tooth-locked, its phases far more than Eps
    apart, but the teeth of its one-revolution profile within about 1 Eps of its centre, now
    healthy with every point periodic; without the profile test faulty, 350 of 420 points
    faults.  The two others of session 16 left the committed sets at the regeneration of
    session 20: ``reference`` run 6 (a torus averaged over 4 revolutions) is labelled chaotic
    (its exponent, 57 ± 34 /s over the record on the new machine, is 83 ± 16 /s averaged over
    4 records) and
    ``heldout_depth`` run 234 (a torus averaged over 6) is no longer tooth-locked on the new
    machine."""
    from pathlib import Path

    from gearfault.diagnosis.evaluate import load_sections
    from gearfault.diagnosis.modelfile import load_model

    root = Path(__file__).resolve().parents[1]
    est = load_model(root / "models" / model).estimator
    old = clone(est).set_params(revolution_profile=False)
    old.__dict__.update({k: v for k, v in est.__dict__.items() if k.endswith("_")})
    for name, runs in (("heldout_depth", (10,)),):
        data = load_sections(root / "datasets" / name)
        for rid in runs:
            rows = data.groups == rid
            assert data.runs.loc[rid, "run_label"] == "healthy"
            prep = est._prepare(data.X[rows])
            assert prep.avg.tooth_locked and prep.avg.points.shape[0] == 4 * Z
            d = est.diagnose(data.X[rows])
            assert d.section_labels[0] == "healthy", (name, rid)
            assert set(d.point_labels) == {"periodic"}
            before = old.diagnose(data.X[rows])
            assert before.section_labels[0] == "faulty"
            assert np.sum(before.point_labels == "fault") >= 250


@pytest.mark.parametrize("model", ["reference-dbscan", "reference-hdbscan"])
def test_committed_healthy_period_10_run_is_healthy(model):
    """A healthy run of period 10 mesh strobes, revolution lag 2 (run 218 of the first
    ``heldout_operating`` set, plan scheme 1; simulated here from its recorded parameters,
    noise seed included, since the committed set was redrawn).

    Its 42-phase averaged period mixes states (10 ∤ 42), so the phase means differ by more
    than Eps and the tooth-lock test fires; before the lag test the reference models called
    81 % of its points faults.  It repeats within 2 % of its spread after 2 strobes.

    The period-10 orbit follows a chaotic transient: on the machines of sessions 2–19 it was
    reached within the recipe's 50 transient revolutions, on session 20's (other CPU, same
    code) the run is still chaotic after 50 and 60 revolutions and period 10 after 100, 200
    and 400, so the run is simulated with 100.
    """
    import dataclasses
    from pathlib import Path

    from gearfault.diagnosis.modelfile import load_model
    from gearfault.params import Operating
    from gearfault.simulator.dataset import simulate_run
    from gearfault.simulator.recipe import RunSpec, load_recipe

    root = Path(__file__).resolve().parents[1]
    recipe = load_recipe(root / "datasets" / "heldout_operating.toml")
    operating = Operating(
        speed=928.4368615597486,
        input_torque=87.40816812496632,
        backlash=4.8125980664044616e-05,
        mean_error=0.0,
        error_amplitude=3.970627021044493e-05,
        error_phase=0.0,
        mesh_damping_ratio=0.057989522204734384,
        bearing_damping_ratio=0.03,
    )
    spec = RunSpec(218, 109, 13, 218, operating, None, 55.14539960771799)
    longer = dataclasses.replace(recipe.integration, transient_revolutions=100)
    run = simulate_run(dataclasses.replace(recipe, integration=longer), spec)
    assert run.ok and run.row["period"] == 10
    est = load_model(root / "models" / model).estimator
    d = est.diagnose(run.mesh_measured)
    assert d.descriptors[0].strobe_period == 2
    assert d.section_labels[0] == "healthy"
    assert set(d.point_labels) == {"periodic"}


@pytest.mark.parametrize("cls", ESTIMATORS)
def test_every_arc_of_a_torus_is_on_the_attractor(cls):
    """A torus curve seen in three arcs of 60 / 25 / 15 % of the points, gaps 0.5 rad wide.

    With Eps = 2e-3 A (above 3× the sampling gap of 5.7e-4 A, so the radius) the arcs are
    6–12× the radius apart, so they are three clusters; all three lie on the invariant curve,
    so no point is a fault (the largest-cluster rule of finite attractors would call the two
    smaller arcs, 40 % of the points, faults).  Points moved radially off the curve by
    0.025–0.05 A (12–25× the radius; HDBSCAN's GLOSH threshold, fitted on noise-free
    training sections at 0.9997, lets points 2.5–5× the radius off pass) are faults.
    """
    X, g = healthy_training()
    est = cls(strobes_per_revolution=Z, eps=2e-3).fit(X, None, g)
    n = REVS * Z
    s = ((math.sqrt(5) - 1) / 2 * np.arange(n)) % 1.0  # golden-mean rotation on [0, 1)
    # monotone map of [0, 1) onto the arcs [0, 3), [3.5, 4.5), [5, 5.6) rad
    theta = np.select(
        [s < 0.6, s < 0.85],
        [3.0 * s / 0.6, 3.5 + (s - 0.6) / 0.25],
        5.0 + 0.6 * (s - 0.85) / 0.15,
    )
    u = 0.05 * np.c_[np.cos(theta), 0.5 * np.sin(theta)]
    scale = np.array([AMPLITUDE, OMEGA * AMPLITUDE])
    d = est.diagnose(CENTRE + u * scale)
    assert d.section_labels[0] == "healthy"
    assert set(np.unique(d.point_cluster).tolist()) == {0, 1, 2}
    assert not np.any(d.point_labels == "fault")
    off = u.copy()
    moved = np.arange(7, n, 60)  # 7 points, on all three arcs
    off[moved] *= 2.0  # 0.025–0.05 A radially outwards
    d2 = est.diagnose(CENTRE + off * scale)
    assert np.flatnonzero(d2.point_labels == "fault").tolist() == moved.tolist()


def test_supervised_fit_tunes_eps_near_the_label_floor():
    """Labels from the construction (fault ⇔ offset > 3e-3 A): Eps lands between the teeth."""
    secs, labels = [], []
    for k in range(6):
        offs = crack_offsets(0.01 + 0.01 * k, 0.65)
        secs.append(section(offs))
        labels.append(np.tile(np.where(offs > 3e-3, "fault", "periodic"), REVS))
        secs.append(section(seed=k))
        labels.append(np.full(REVS * Z, "periodic"))
    X, g = stack(secs)
    y = np.concatenate(labels)
    est = DBSCANDiagnoser(strobes_per_revolution=Z).fit(X, y, g)
    assert est.score(X, y, g) > 0.97
    assert 1e-3 < est.eps_ < 6e-3
    assert est.eps_search_ is not None and len(est.eps_search_.candidates) >= 5


# ---------------------------------------------------------------------------------------------
# reference mode (window features): DBSCAN assigns through core samples, HDBSCAN approximately
# ---------------------------------------------------------------------------------------------
def reference_data() -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(11)
    parts = [rng.normal(loc=(0.1 * k, 0.0), scale=0.2, size=(30, 2)) for k in range(4)]
    return np.vstack(parts), np.repeat(np.arange(4), 30)


def test_reference_dbscan_assigns_through_core_samples_exactly():
    X, g = reference_data()
    est = DBSCANDiagnoser(reference="healthy", false_alarm_rate=0.05).fit(X, None, g)
    rng = np.random.default_rng(12)
    Q = rng.normal(scale=0.8, size=(300, 2))
    pred = est.predict(Q, np.arange(300))
    z = (Q - est.scale_centre_) / est.scale_scale_
    inside = cdist(z, est.core_samples_).min(axis=1) <= est.eps_
    assert np.array_equal(pred == "periodic", inside)
    far = est.predict(np.array([[8.0, 8.0]]))
    assert far[0] == "fault"


def test_reference_hdbscan_flags_far_points_and_keeps_training_ones():
    X, g = reference_data()
    est = HDBSCANDiagnoser(reference="healthy", false_alarm_rate=0.05).fit(X, None, g)
    assert np.mean(est.predict(X, g) == "periodic") >= 0.9
    assert est.predict(np.array([[6.0, -6.0], [7.0, 5.0]]), [0, 1]).tolist() == ["fault"] * 2


def test_reference_hdbscan_on_one_density_flags_far_points():
    # one Gaussian blob of 20 windows: the hierarchy selects only the root, where the hdbscan
    # library predicts every new point as noise with score 1 wherever it lies
    rng = np.random.default_rng(3)
    X = rng.normal(size=(20, 2))
    g = np.repeat(np.arange(2), 10)
    est = HDBSCANDiagnoser(reference="healthy").fit(X, None, g)
    assert est.clusterer_.prediction_data_.cluster_tree.shape[0] == 0
    far = est.diagnose(rng.normal(size=(10, 2)) + 6.0)
    assert far.point_labels.tolist() == ["fault"] * 10
    assert far.section_labels.tolist() == ["faulty"]
    near = est.diagnose(rng.normal(size=(10, 2)))
    assert near.section_labels.tolist() == ["healthy"]


def test_root_only_glosh_scores_match_brute_force():
    import hdbscan

    from gearfault.diagnosis.estimators import _reference_scores

    rng = np.random.default_rng(5)
    X = rng.normal(size=(25, 2))
    hd = hdbscan.HDBSCAN(
        min_cluster_size=25, min_samples=4, allow_single_cluster=True, prediction_data=True
    ).fit(X)
    Q = rng.normal(scale=2.0, size=(40, 2))
    lab, strength, scores = _reference_scores(hd, Q)
    # brute force: library core distances of the training points, the new point's core distance
    # = its 5th nearest training point (the library's prediction convention), nearest mutual
    # reachability neighbour among its 8 nearest, λ_max of the root's condensed tree
    d = cdist(Q, X)
    order = np.sort(d, axis=1)
    nearest = np.argsort(d, axis=1)[:, :8]
    core_train = hd.prediction_data_.core_distances
    direct = np.take_along_axis(d, nearest, 1)
    mr = np.maximum(np.maximum(core_train[nearest], order[:, 4:5]), direct)
    lam = 1.0 / mr.min(axis=1)
    lam_max = hd.condensed_tree_.to_numpy()["lambda_val"].max()
    assert np.allclose(scores, np.clip(1.0 - lam / lam_max, 0, 1), rtol=0, atol=1e-12)
    assert np.allclose(strength, np.clip(lam / lam_max, 0, 1), rtol=0, atol=1e-12)
    assert np.all(lab == 0)
    # farther out, more of an outlier
    radial = np.linalg.norm(Q, axis=1)
    assert scores[radial > 4].min() > scores[radial < 0.5].max()


def test_reference_section_label_needs_more_fault_windows_than_chance():
    from gearfault.diagnosis.estimators import _beyond_chance

    # Binomial(10, 0.01): P(X ≥ 1) = 0.0956, P(X ≥ 2) = 0.00427; Binomial(10, 0.05): P(X ≥ 3)
    # = 0.0115, P(X ≥ 4) = 0.00103
    assert not _beyond_chance(1, 10, 0.01) and _beyond_chance(2, 10, 0.01)
    assert not _beyond_chance(3, 10, 0.05) and _beyond_chance(4, 10, 0.05)
    assert not _beyond_chance(0, 10, 0.0)


# ---------------------------------------------------------------------------------------------
# validation and the scikit-learn contract
# ---------------------------------------------------------------------------------------------
def test_bad_input_is_refused_with_clear_messages():
    X, g = healthy_training()
    with pytest.raises(
        ValueError,
        match=re.escape(
            "the rows of section 0 are not consecutive in X (it appears in 2 separate blocks); "
            "sort the rows by section"
        ),
    ):
        DBSCANDiagnoser().fit(X, None, np.r_[g[1:], g[:1]])
    mixed = np.asarray(g, dtype=object)
    mixed[mixed == mixed[0]] = "run-a"  # NumPy's own "'<' not supported" TypeError before
    with pytest.raises(
        ValueError,
        match=re.escape(
            "groups mixes section ids of types int, str; give ids of one type (all int or all str)"
        ),
    ):
        DBSCANDiagnoser().fit(X, None, mixed)
    with pytest.raises(
        ValueError,
        match=re.escape(
            f"y holds {X.shape[0]} value(s) that are not labels, e.g. ['broken']; allowed "
            "('periodic', 'fault', 'chaotic')"
        ),
    ):
        DBSCANDiagnoser().fit(X, np.full(X.shape[0], "broken"), g)
    with pytest.raises(
        ValueError,
        match=re.escape(
            "section 0 has 3 samples (n_samples = 3); at least 5 points per section are needed"
        ),
    ):
        DBSCANDiagnoser().fit(X[:3])
    with pytest.raises(ValueError, match=r"^Input X contains NaN"):  # scikit-learn's check
        DBSCANDiagnoser().fit(np.where(np.arange(X.size).reshape(X.shape) == 5, np.nan, X))
    for value in (1, 20000):
        with pytest.raises(
            ValueError,
            match=re.escape(f"min_samples = {value} is out of range; allowed [2, 10000]"),
        ):
            DBSCANDiagnoser(min_samples=value).fit(X, None, g)
    with pytest.raises(ValueError, match=re.escape("min_samples = 2.5 must be a whole number")):
        DBSCANDiagnoser(min_samples=2.5).fit(X, None, g)  # type: ignore[arg-type]
    with pytest.raises(
        ValueError, match=re.escape("eps = -1.0 is out of range; allowed (0, 1e+12]")
    ):
        DBSCANDiagnoser(eps=-1.0).fit(X, None, g)
    with pytest.raises(
        ValueError,
        match=re.escape(
            "scaling = 'zz' is not allowed; choose one of ('auto', 'phase-plane', "
            "'section-robust', 'global-robust', 'none')"
        ),
    ):
        DBSCANDiagnoser(scaling="zz").fit(X, None, g)  # type: ignore[arg-type]
    with pytest.raises(
        ValueError,
        match=re.escape(
            "scaling = 'phase-plane' needs 2 coordinates (position, velocity), X has 4"
        ),
    ):
        DBSCANDiagnoser(scaling="phase-plane").fit(np.hstack([X, X]), None, g)
    est = DBSCANDiagnoser(strobes_per_revolution=Z).fit(X, None, g)
    with pytest.raises(
        ValueError,
        match=re.escape("X has 4 features, but DBSCANDiagnoser is expecting 2 features as input"),
    ):
        est.predict(np.hstack([X, X]))


def test_clone_params_pickle_and_idempotent_fit():
    X, g = healthy_training()
    X2, g2 = stack([section(crack_offsets(0.03, 0.6)), henon(420), section()])
    for est in (
        DBSCANDiagnoser(strobes_per_revolution=Z),
        HDBSCANDiagnoser(strobes_per_revolution=Z),
    ):
        c = clone(est).set_params(eps=3e-3)
        assert c.get_params()["eps"] == 3e-3 and est.get_params()["eps"] is None
        est.fit(X, None, g)
        p1 = est.predict(X2, g2)
        p2 = pickle.loads(pickle.dumps(est)).predict(X2, g2)
        p3 = clone(est).fit(X, None, g).predict(X2, g2)
        assert np.array_equal(p1, p2) and np.array_equal(p1, p3)
        assert p1.dtype.kind == "U"


def test_predict_sections_and_split_sections():
    X, g = healthy_training()
    est = DBSCANDiagnoser(strobes_per_revolution=Z).fit(X, None, g)
    ids, labels, conf = est.predict_sections(X, g)
    assert ids.tolist() == list(range(7)) and labels[:6].tolist() == ["healthy"] * 6
    assert np.all((conf >= 0) & (conf <= 1))
    secs = split_sections(10, ["a"] * 4 + ["b"] * 6)
    assert secs.ids.tolist() == ["a", "b"] and secs.sizes.tolist() == [4, 6]


# ---------------------------------------------------------------- reference mode: edge cases
def test_a_reference_model_from_one_recording_still_flags_what_is_far_away():
    """One group leaves nothing to leave out: the GLOSH threshold then comes from the in-sample
    scores (it was 1.0, which no score exceeds: a detector that could never fire)."""
    X = np.random.default_rng(0).normal(size=(200, 3))
    m = HDBSCANDiagnoser(reference="healthy", false_alarm_rate=0.05).fit(X)
    assert m.glosh_threshold_ < 1.0
    assert list(m.predict([[1e3, 1e3, 1e3], [0.0, 0.0, 0.0]])) == ["fault", "periodic"]
    # the in-sample false-alarm share is the target it was chosen for
    assert np.mean(m.predict(X) == "fault") <= 0.05


@pytest.mark.parametrize("cls", [DBSCANDiagnoser, HDBSCANDiagnoser])
def test_a_reference_fit_does_not_depend_on_the_order_of_the_recordings(cls):
    """25 recordings pool into 10 folds: by sorted id, not by which recording comes first."""
    rng = np.random.default_rng(5)
    offsets = rng.normal(size=(25, 3)) * 0.7
    X = np.concatenate([rng.normal(size=(12, 3)) + offsets[k] for k in range(25)])
    g = np.repeat(np.arange(25), 12)
    Xt, gt = rng.normal(size=(400, 3)) * 1.6, np.repeat(np.arange(20), 20)
    for seed in range(4):
        order = np.random.default_rng(seed).permutation(25)
        rows = np.concatenate([np.flatnonzero(g == k) for k in order])
        a = cls(reference="healthy").fit(X, None, g)
        b = cls(reference="healthy").fit(X[rows], None, g[rows])
        np.testing.assert_array_equal(a.predict(Xt, gt), b.predict(Xt, gt))
        assert a.section_fault_share_ == b.section_fault_share_


def test_a_section_shorter_than_two_revolutions_is_refused():
    """With one revolution there is no within-phase scatter: 86-91 % of healthy noisy sections
    came out faulty at 21-41 strobes (measured on heldout_operating), 2.9 % at 42."""
    X, g = healthy_training()
    est = DBSCANDiagnoser(strobes_per_revolution=Z).fit(X, None, g)
    one = X[g == g[0]]
    assert est.predict(one[: 2 * Z]).shape == (2 * Z,)
    with pytest.raises(ValueError, match=rf"has {2 * Z - 1} samples .* at least {2 * Z} points"):
        est.predict(one[: 2 * Z - 1])


# ---------------------------------------------------------------------------------------------
# the relaxation centre: the healthy state a cracked revolution relaxes towards
# ---------------------------------------------------------------------------------------------
def two_mode_relaxation(
    state: np.ndarray, decays: tuple[float, float], turns: tuple[float, float], n: int = Z
) -> np.ndarray:
    """Phase means of a linear 4-state relaxation seen in two coordinates, about ``state``.

    Two damped rotating modes (decay per strobe, turn [rad] per strobe), observed through a
    fixed 2 × 4 matrix: the exact form of a perturbation of a periodic orbit under its
    one-period map, which :func:`relaxation_centre`'s order-2 recurrence represents.
    """
    blocks = [
        r * np.array([[np.cos(t), -np.sin(t)], [np.sin(t), np.cos(t)]])
        for r, t in zip(decays, turns, strict=True)
    ]
    step = np.zeros((4, 4))
    step[:2, :2], step[2:, 2:] = blocks
    observe = np.array([[1.0, 0.3, -0.7, 0.2], [0.1, 1.0, 0.4, 0.9]])
    x = np.array([1.0, 0.0, 0.0, 1.0])
    out = []
    for _ in range(n):
        out.append(state + observe @ x)
        x = step @ x
    return np.array(out)


def test_relaxation_centre_is_the_fixed_point_of_the_relaxation():
    """The fixed point of the fitted recurrence is the state the phases relax towards, to
    rounding, whatever the phases where the cracked tooth meshes hold; the section's median
    and its most relaxed phase are far from it."""
    state = np.array([0.12, -0.35])
    means = two_mode_relaxation(state, (0.85, 0.6), (0.35, 1.9))
    # the cracked tooth meshes in the last three phases before the farthest (phase 0)
    rng = np.random.default_rng(5)
    means[-3:] = state + rng.normal(scale=0.4, size=(3, 2))
    centre = R.relaxation_centre(means)
    assert centre is not None
    np.testing.assert_allclose(centre, state, atol=1e-9)
    assert np.abs(np.median(means, axis=0) - state).max() > 0.01
    assert np.abs(means[-4] - state).max() > 0.01  # the most relaxed phase
    # the phases in strobe order may start anywhere in the revolution
    np.testing.assert_allclose(R.relaxation_centre(np.roll(means, 7, axis=0)), state, atol=1e-9)


def test_relaxation_centre_says_when_it_cannot_tell():
    state = np.array([0.1, 0.2])
    growing = two_mode_relaxation(state, (1.15, 1.25), (0.3, 1.2))
    assert R.relaxation_centre(growing) is None
    line = state + np.outer(0.8 ** np.arange(Z), [1.0, 1.0])  # relaxing along one line
    assert R.relaxation_centre(line) is None
    # 6 phases, 4 forced: 2 free, too few for any order (order 1 needs 4 for its 3 unknowns)
    short = two_mode_relaxation(state, (0.8, 0.5), (0.3, 1.2), n=6)
    assert R.relaxation_centre(short) is None
    assert R.relaxation_centre(short, forced_phases=1, order=1) is not None
    with pytest.raises(ValueError, match=r"phase_means must be 2-D \(got shape \(21,\)\)"):
        R.relaxation_centre(np.zeros(Z))
    with pytest.raises(ValueError, match=r"forced_phases \(0\) and order \(2\) ≥ 1"):
        R.relaxation_centre(line, forced_phases=0)


# the averaged revolution of fresh draw 2's depth-recipe run 107 (2.5 mm crack; phase-plane
# units, strobe order; the farthest phase is 4): the phases relax towards about (−4e-3, 1.5e-3)
SPURIOUS_FIT = np.array(
    [
        [-4.197356e-03, 1.665713e-03], [-1.977517e-03, 3.766682e-03],
        [9.925506e-03, 1.037128e-02], [1.777256e-02, 6.887147e-03],
        [1.919265e-02, 1.330910e-04], [1.218948e-02, -4.731492e-03],
        [1.182947e-02, -8.453425e-04], [7.175311e-03, -2.827006e-03],
        [6.496979e-03, -1.427547e-03], [3.735233e-03, -1.941599e-03],
        [2.979130e-03, -1.088211e-03], [7.319168e-04, -4.970352e-04],
        [1.752705e-04, -9.525006e-04], [-9.234677e-04, -8.905248e-05],
        [-1.988581e-03, -3.144175e-04], [-2.682668e-03, 3.940572e-05],
        [-3.204393e-03, 4.424016e-04], [-3.317009e-03, 3.443642e-04],
        [-3.596808e-03, 9.445674e-04], [-3.990335e-03, 6.794642e-04],
        [-4.183773e-03, 1.500040e-03],
    ]
)  # fmt: skip


def test_relaxation_centre_refuses_a_fixed_point_the_phases_do_not_approach():
    """A stable order-2 fit whose fixed point lies where the relaxation is not heading: the
    last fitted phase is 1.85 times as far from it as the farthest phase.  Fitted here with
    plain least squares (independently of the module), then refused by the module."""
    p, far, n = SPURIOUS_FIT, 4, Z
    assert int(np.argmax(np.hypot(*(p - np.median(p, axis=0)).T))) == far
    free = p[(far + 1 + np.arange(n - 4)) % n]
    design = np.column_stack([free[1:-1], free[:-2], np.ones(free.shape[0] - 2)])
    coef = np.linalg.lstsq(design, free[2:], rcond=None)[0]
    first, second, offset = coef[:2].T, coef[2:4].T, coef[4]
    companion = np.block([[first, second], [np.eye(2), np.zeros((2, 2))]])
    assert np.abs(np.linalg.eigvals(companion)).max() < 0.97  # stable
    fixed = np.linalg.solve(np.eye(2) - first - second, offset)
    reach = np.hypot(*(p[[(far + n - 4) % n, far]] - fixed).T)
    assert reach[0] / reach[1] == pytest.approx(1.853, abs=0.01)
    assert R.relaxation_centre(p) is None


def spiral_offsets(first: float, ratio: float, turn: float = 0.4) -> np.ndarray:
    """Per-tooth deviations [A] of a crack at tooth 0 that relaxes turning in the phase plane."""
    j = np.arange(Z)
    return (first * ratio**j)[:, None] * np.column_stack([np.cos(turn * j), np.sin(turn * j)])


def spiral_section(offsets: np.ndarray, noise_a: float = 0.0, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    u = np.tile(offsets, (REVS, 1)) + noise_a * rng.normal(size=(REVS * Z, 2))
    return CENTRE + u * np.array([AMPLITUDE, OMEGA * AMPLITUDE])


def labelled_training(crack_noise_a: float = 0.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Healthy sections plus one labelled crack (fault where its tooth is > 2e-3 A off)."""
    X, g = healthy_training()
    offsets = spiral_offsets(0.04, 0.75)
    crack = spiral_section(offsets, crack_noise_a, seed=11)
    fault = np.hypot(*offsets.T) > 2e-3
    y = np.concatenate(
        [np.full(X.shape[0], "periodic"), np.tile(np.where(fault, "fault", "periodic"), REVS)]
    )
    return np.vstack([X, crack]), np.concatenate([g, np.full(crack.shape[0], g.max() + 1)]), y


@pytest.mark.parametrize("cls", ESTIMATORS)
def test_a_crack_that_moves_the_whole_revolution_is_fault_on_every_tooth(cls):
    """Teeth that relax turning slowly (0.15 rad per mesh period) after a crack at tooth 0.

    Relaxing by 0.86 per mesh period, the last tooth still lies 2.4e-3 A (> Eps = 2e-3 A)
    off the healthy state, so every tooth is a fault; relaxing by 0.8, teeth 0–14 are
    (tooth 14: 2.2e-3 A, tooth 15: 1.8e-3 A).  The relaxation centre finds both boundaries;
    the cluster of the relaxed teeth, whose centre sits among them, calls teeth 12–14
    periodic in the second case (and DBSCAN teeth 15–20 in the first).
    """
    X, g, y = labelled_training()
    params = {"strobes_per_revolution": Z, "eps": 2e-3, "noise_eps": 3.0}
    est = cls(**params, section_fault_share=0.02).fit(X, y, g)
    assert est.relaxation_training_sections_ == 1 and est.relaxation_noise_limit_ < 1e-12
    off = clone(est).set_params(relaxation_centre=False).fit(X, y, g)
    deep = spiral_section(spiral_offsets(0.05, 0.86, turn=0.15))
    assert (est.diagnose(deep).point_labels == "fault").all()
    if cls is DBSCANDiagnoser:  # HDBSCAN's cluster centre calls every tooth here as well
        deep_off = off.diagnose(deep).point_labels[:Z] == "fault"
        assert deep_off.tolist() == (np.arange(Z) <= 14).tolist()
    faster = spiral_section(spiral_offsets(0.05, 0.8, turn=0.15))
    truth = np.arange(Z) <= 14
    assert (est.diagnose(faster).point_labels[:Z] == "fault").tolist() == truth.tolist()
    assert (off.diagnose(faster).point_labels[:Z] == "fault").tolist() == (
        np.arange(Z) <= 11
    ).tolist()
    with pytest.raises(ValueError, match="relaxation_centre = 'yes' must be True or False"):
        cls(**params, relaxation_centre="yes").fit(X, y, g)


@pytest.mark.parametrize("cls", ESTIMATORS)
def test_the_relaxation_centre_is_used_only_within_its_training_range(cls):
    """Only on tooth-locked revolutions no noisier than the labelled faulty training sections
    it was used on; never by a model trained on healthy sections only (the paper's way)."""
    params = {"strobes_per_revolution": Z, "eps": 2e-3, "noise_eps": 3.0}
    X, g, y = labelled_training(crack_noise_a=2e-3)
    est = cls(**params).fit(X, y, g)
    trained_noise = est._prepare(X[g == g.max()]).avg.noise / 2e-3
    assert est.relaxation_training_sections_ == 1
    assert est.relaxation_noise_limit_ == pytest.approx(trained_noise, rel=1e-12)
    assert 0.05 < trained_noise < 0.5  # 2e-3 A per point, averaged over 20 revolutions
    deep = spiral_offsets(0.05, 0.86)
    lifted = copy.deepcopy(est)
    lifted.relaxation_noise_limit_ = 1e9  # the same model without the noise limit
    for noise_a, used in ((1e-3, True), (2e-2, False)):
        prep = est._prepare(spiral_section(deep, noise_a, seed=3))
        assert prep.avg.tooth_locked
        assert est._phase_result(prep, 2e-3, 3.0).relaxed is used, noise_a
        assert lifted._phase_result(prep, 2e-3, 3.0).relaxed  # the limit decides, not the fit
    X_h, g_h = healthy_training()
    paper = cls(**params).fit(X_h, None, g_h)
    assert paper.relaxation_training_sections_ == 0
    assert not paper._phase_result(paper._prepare(spiral_section(deep)), 2e-3, 3.0).relaxed


@pytest.mark.parametrize("name", ["reference", "heldout_operating"])
def test_committed_relaxation_centres_lie_nearer_the_healthy_twin(name):
    """Ground truth from the simulator: on the committed sets' tooth-locked one-revolution
    cracked sections whose healthy twin is period-1 (its section is one state, simulated
    without the crack) and which the model measures from the relaxation centre, it lies
    nearer the twin's state than the section's median in 88 % / 89 % of the 40 / 55 sections,
    at a median distance 0.53 / 0.25 Eps against the median's 1.63 / 0.64 Eps, and within 1
    Eps in 72 % / 85 % (`bench_diagnosis.py --relaxation`); asserted as lower bounds with
    room for a retrained model."""
    from pathlib import Path

    from gearfault.diagnosis.evaluate import load_sections
    from gearfault.diagnosis.modelfile import load_model

    root = Path(__file__).resolve().parents[1]
    data = load_sections(root / "datasets" / name)
    est = load_model(root / "models" / "reference-hdbscan").estimator
    eps = float(est.eps_)
    relaxed, median = [], []
    for rid, run in data.runs.iterrows():
        twin = int(run["twin_run_id"])
        if run["run_label"] == "chaotic" or not bool(run["cracked"]) or twin not in data.runs.index:
            continue
        if int(data.runs.loc[twin, "period"]) != 1:
            continue
        rows = data.groups == rid
        prep = est._prepare(data.X[rows])
        if not est._phase_result(prep, eps, est.noise_eps_).relaxed:
            continue  # the model measures this section from the cluster centre
        centre = R.relaxation_centre(prep.avg.points)
        shift, scale = phase_plane_scale(data.X[rows], float(est.rate_))
        state = ((data.X[data.groups == twin] - shift) / scale).mean(axis=0)
        relaxed.append(math.hypot(*(centre - state)) / eps)
        median.append(math.hypot(*(np.median(prep.avg.points, axis=0) - state)) / eps)
    relaxed_a, median_a = np.array(relaxed), np.array(median)
    assert relaxed_a.size >= 35
    assert np.mean(relaxed_a < median_a) >= 0.8
    assert np.median(relaxed_a) <= 0.45 * np.median(median_a)
    assert np.mean(relaxed_a < 1.0) >= 0.65  # within the radius for most sections
