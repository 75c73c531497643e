"""The labelling rules (gearfault.simulator.labels) on constructed point sets with known answers."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from gearfault.simulator.labels import (
    LabelThresholds,
    attractor_spread,
    fault_threshold,
    is_chaotic,
    label_points,
    nearest_distances,
    normalise,
    run_label,
)

T = LabelThresholds()


# ---------------------------------------------------------------------------------------------
# thresholds
# ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("field", "value", "allowed"),
    [
        ("chaos_evidence", "maybe", "is not allowed; choose one of ('lyapunov', 'zero-one', "
         "'either', 'both')"),
        ("lyapunov_threshold", -0.1, "is out of range; allowed [0, 10]"),
        ("k01_threshold", 0.0, "is out of range; allowed (0, 1]"),
        ("k01_threshold", 1.5, "is out of range; allowed (0, 1]"),
        ("fault_floor", 0.0, "is out of range; allowed (0, 1]"),
        ("spread_factor", 0.5, "is out of range; allowed [1, 1000]"),
        ("spread_quantile", 0.0, "is out of range; allowed (0, 1]"),
        ("run_fault_fraction", 1.2, "is out of range; allowed (0, 1]"),
        ("fault_floor", math.nan, "is out of range; allowed (0, 1]"),
    ],
)  # fmt: skip
def test_thresholds_refuse_bad_values_naming_them(field: str, value: object, allowed: str) -> None:
    with pytest.raises(ValueError, match=re.escape(f"{field} = {value!r} {allowed}")):
        LabelThresholds(**{field: value})  # type: ignore[arg-type]


# ---------------------------------------------------------------------------------------------
# chaos
# ---------------------------------------------------------------------------------------------
def test_periodic_run_is_never_chaotic_whatever_the_other_evidence() -> None:
    assert not is_chaotic(True, 0.5, 0.001, 0.99, T)


def test_clearly_positive_exponent_is_chaotic() -> None:
    # 0.05 per mesh period, 50 standard errors above zero
    assert is_chaotic(False, 0.05, 0.001, math.nan, LabelThresholds(chaos_evidence="lyapunov"))
    assert is_chaotic(False, 0.05, 0.001, 0.0, T)


def test_exponent_within_its_error_or_below_threshold_is_not_chaotic() -> None:
    lyap = LabelThresholds(chaos_evidence="lyapunov")
    assert not is_chaotic(False, 0.05, 0.02, 0.0, lyap)  # only 2.5 sigma
    assert not is_chaotic(False, 0.005, 1e-5, 0.0, lyap)  # below 0.01 per mesh period
    assert not is_chaotic(False, -0.2, 0.001, 0.0, lyap)


@pytest.mark.parametrize(
    ("rule", "expected"),
    [("lyapunov", False), ("zero-one", True), ("either", True), ("both", False)],
)
def test_evidence_rules_when_exponent_and_k_disagree(rule: str, expected: bool) -> None:
    thr = LabelThresholds(chaos_evidence=rule)
    # exponent negative, K says chaos
    assert is_chaotic(False, -0.05, 0.001, 0.95, thr) is expected


def test_missing_evidence_falls_back_to_the_other() -> None:
    for rule in ("lyapunov", "zero-one", "either", "both"):
        thr = LabelThresholds(chaos_evidence=rule)
        assert is_chaotic(False, math.nan, math.nan, 0.97, thr)
        assert not is_chaotic(False, math.nan, math.nan, 0.02, thr)
        assert is_chaotic(False, 0.1, 0.001, math.nan, thr)


# ---------------------------------------------------------------------------------------------
# distances and spread
# ---------------------------------------------------------------------------------------------
def test_nearest_distances_equal_brute_force_max_norm() -> None:
    rng = np.random.default_rng(3)
    ref = rng.normal(size=(300, 2))
    pts = rng.normal(size=(150, 2)) * 1.5
    brute = np.min(np.max(np.abs(pts[:, None, :] - ref[None, :, :]), axis=2), axis=1)
    np.testing.assert_allclose(nearest_distances(pts, ref), brute, rtol=0, atol=1e-15)


def test_nearest_distance_of_known_offsets() -> None:
    ref = np.array([[0.0, 0.0], [10.0, 10.0]])
    pts = np.array([[0.3, -0.1], [10.0, 9.2], [5.0, 6.0]])
    np.testing.assert_allclose(nearest_distances(pts, ref), [0.3, 0.8, 5.0])


def test_spread_of_a_periodic_orbit_is_zero() -> None:
    orbit = np.tile(np.array([[1.0, 2.0], [1.5, -2.0], [0.2, 0.3]]), (40, 1))
    assert attractor_spread(orbit, 0.95) == 0.0
    assert attractor_spread(orbit[:1], 0.95) == 0.0


def test_spread_of_an_evenly_sampled_circle() -> None:
    # N equally spaced points on the unit circle: nearest neighbour = adjacent point; the
    # max-norm chord between θ and θ+Δ is 2 sin(Δ/2) max(|sin φ|, |cos φ|), φ = θ + Δ/2
    n = 360
    theta = 2 * np.pi * np.arange(n) / n
    circle = np.column_stack([np.cos(theta), np.sin(theta)])
    delta = 2 * np.pi / n
    phi = theta + delta / 2
    chord = 2 * np.sin(delta / 2) * np.maximum(np.abs(np.sin(phi)), np.abs(np.cos(phi)))
    # each point's NN distance is the smaller of its two adjacent chords
    nn = np.minimum(chord, np.roll(chord, 1))
    assert attractor_spread(circle, 1.0) == pytest.approx(nn.max(), rel=1e-12)
    assert attractor_spread(circle, 0.5) == pytest.approx(np.quantile(nn, 0.5), rel=1e-12)


def test_normalise_refuses_bad_scale_and_shapes() -> None:
    with pytest.raises(
        ValueError, match=re.escape("scale = [1.0, 0.0] must be positive and finite per coordinate")
    ):
        normalise(np.zeros((3, 2)), [1.0, 0.0])
    with pytest.raises(ValueError, match=re.escape("scale = [1.0, nan] must be positive")):
        normalise(np.zeros((3, 2)), [1.0, math.nan])
    with pytest.raises(
        ValueError, match=re.escape("points must have shape (n, 2) to match scale, got (3, 3)")
    ):
        normalise(np.zeros((3, 3)), [1.0, 1.0])


def test_fault_threshold_is_floor_or_spread_multiple() -> None:
    thr = LabelThresholds(fault_floor=1e-3, spread_factor=3.0)
    assert fault_threshold(0.0, thr) == 1e-3
    assert fault_threshold(0.01, thr) == pytest.approx(0.03)


# ---------------------------------------------------------------------------------------------
# point and run labels
# ---------------------------------------------------------------------------------------------
def test_points_against_a_period_one_twin() -> None:
    # twin: one state repeated (period-1); scale 2e-5 m and 0.5 m/s; floor 1e-3 of the scale
    scale = np.array([2e-5, 0.5])
    twin = np.tile([[1e-5, 0.1]], (50, 1))
    offsets = np.array([0.0, 0.5e-3, 0.9e-3, 1.1e-3, 5e-3, 0.2])  # in extents, along y
    pts = twin[:6] + np.column_stack([offsets * scale[0], np.zeros(6)])
    res = label_points(pts, twin, scale, False, T)
    assert res.spread == 0.0
    assert res.threshold == pytest.approx(1e-3)
    assert res.labels.tolist() == ["periodic"] * 3 + ["fault"] * 3
    np.testing.assert_allclose(res.distances, offsets, rtol=1e-9, atol=1e-15)
    assert res.fault_fraction == pytest.approx(0.5)


def test_points_against_a_quasi_periodic_twin_curve() -> None:
    # twin on the unit circle (400 samples, extent 2): points between its samples lie on it,
    # points on a circle of radius 1.1 (0.05 extents away) lie off it
    n = 400
    theta = 2 * np.pi * np.arange(n) / n
    twin = np.column_stack([np.cos(theta), np.sin(theta)])
    scale = np.array([2.0, 2.0])
    mid = theta[:50] + np.pi / n
    on = np.column_stack([np.cos(mid), np.sin(mid)]) * 1.002
    off = np.column_stack([np.cos(mid), np.sin(mid)]) * 1.1
    res = label_points(np.vstack([on, off]), twin, scale, False, T)
    spread = res.spread
    assert 0.5 * np.pi / n < spread < np.pi / n  # half a chord (normalised by 2) at most
    assert res.threshold == pytest.approx(3 * spread)
    assert (res.labels[:50] == "periodic").all()
    assert (res.labels[50:] == "fault").all()


def test_chaotic_run_labels_every_point_chaotic() -> None:
    twin = np.zeros((10, 2))
    pts = np.ones((7, 2))
    res = label_points(pts, twin, [1.0, 1.0], True, T)
    assert res.labels.tolist() == ["chaotic"] * 7
    assert np.isnan(res.distances).all()
    assert res.fault_fraction == 0.0


def test_twin_labels_itself_periodic() -> None:
    rng = np.random.default_rng(0)
    twin = rng.normal(size=(200, 2))
    res = label_points(twin, twin, [5.0, 5.0], False, T)
    assert (res.labels == "periodic").all()
    assert (res.distances == 0).all()


def test_run_labels() -> None:
    thr = LabelThresholds(run_fault_fraction=0.05)
    assert run_label(True, 0.9, thr) == "chaotic"
    assert run_label(False, 0.05, thr) == "faulty"
    assert run_label(False, 0.049, thr) == "healthy"
    assert run_label(False, 0.0, thr) == "healthy"
