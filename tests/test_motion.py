"""Period detection and motion-state classification on systems with known states."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from gearfault.simulator import reference_systems as rs
from gearfault.simulator.lyapunov import LyapunovEstimate
from gearfault.simulator.motion import classify_flow, classify_map, classify_motion, detect_period

GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0


def _angle(strobes: np.ndarray) -> np.ndarray:
    theta = 2.0 * np.pi * strobes[:, 0]
    return np.column_stack([np.cos(theta), np.sin(theta)])


# --- period detection ------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("r", "period"),
    [
        (2.8, 1),
        (3.2, 2),
        (3.5, 4),
        (3.56, 8),
        (3.566, 16),
        (3.5692, 32),
        (3.5698, 64),
        (3.83, 3),  # the period-3 window
    ],
)
def test_logistic_period_doubling_cascade(r: float, period: int) -> None:
    run = classify_map(
        rs.logistic, [0.3], [r], transient=5000, record=4000, jacobian=rs.logistic_jacobian
    )
    assert run.motion.state == "periodic"
    assert run.motion.period == period
    assert run.motion.detail == f"period-{period}"
    assert run.motion.lyapunov_exponent is not None and run.motion.lyapunov_exponent < 0.0
    assert run.motion.agreement is True


def test_detected_two_cycle_is_the_analytic_one() -> None:
    r = 3.2
    run = classify_map(rs.logistic, [0.3], [r], transient=2000, record=1000)
    cycle = run.motion.period_detection.cycle
    assert cycle is not None
    root = math.sqrt((r - 3.0) * (r + 1.0))
    expected = sorted([(r + 1 - root) / (2 * r), (r + 1 + root) / (2 * r)])
    np.testing.assert_allclose(np.sort(cycle[:, 0]), expected, atol=1e-12)


def test_period_21_survives_tiny_noise_but_not_large_noise() -> None:
    # a gear-like mesh strobe: 21 distinct points (one per tooth) repeated every revolution
    rng = np.random.default_rng(3)
    points = rng.standard_normal((21, 2)) * [1e-6, 1e-2]  # m, m/s
    samples = np.tile(points, (50, 1))
    size = np.ptp(points, axis=0)
    tiny = samples + rng.standard_normal(samples.shape) * size * 1e-8
    assert detect_period(tiny).period == 21
    noisy = samples + rng.standard_normal(samples.shape) * size * 1e-2
    result = detect_period(noisy)
    assert result.period is None
    assert result.best_lag % 21 == 0  # still the best returns, just not within tolerance


def test_chaos_has_no_period() -> None:
    run = classify_map(rs.logistic, [0.3], [4.0], transient=100, record=3000)
    assert run.motion.period_detection.period is None
    assert run.motion.period_detection.residual > 0.1


def test_period_1_flow_needs_the_trajectory_size() -> None:
    # the strobes of a period-1 flow differ only by round-off; measured against the whole
    # trajectory's size this is period-1
    period = 2 * math.pi / 1.2
    run = classify_flow(
        rs.duffing,
        [1.0, 0.0],
        [0.3, -1.0, 1.0, 0.2, 1.2],
        period=period,
        steps_per_period=200,
        transient_periods=500,
        record_periods=300,
    )
    assert run.motion.detail == "period-1"
    assert run.motion.period_detection.residual < 1e-9


def test_exact_fixed_point_and_frozen_coordinate() -> None:
    assert detect_period(np.full((10, 2), 0.25)).period == 1
    # the second coordinate is 0 +- round-off at every strobe: left out, period 2 from the first
    x = np.column_stack([np.tile([1.0, -1.0], 20), 1e-16 * np.sin(np.arange(40.0))])
    result = detect_period(x)
    assert result.period == 2 and np.isinf(result.scale[1])


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        (dict(rel_tol=0.0), "rel_tol = 0 is out of range; allowed (0, inf)"),
        (dict(max_period=0), "max_period = 0 is out of range; allowed [1, inf)"),
        (dict(scale=[1.0, -1.0]), "scale must be finite and >= 0 per coordinate, got [1.0, -1.0]"),
        (dict(min_repeats=1), "min_repeats = 1 is out of range; allowed [2, inf)"),
    ],
)
def test_bad_period_arguments(kwargs: dict[str, object], message: str) -> None:
    with pytest.raises(ValueError, match=re.escape(message)):
        detect_period(np.zeros((20, 2)), **kwargs)  # type: ignore[arg-type]


def test_bad_samples() -> None:
    with pytest.raises(
        ValueError,
        match=re.escape(
            "samples must be an (n_strobes >= 2, n_coordinates >= 1) array, got shape (1, 2)"
        ),
    ):
        detect_period(np.zeros((1, 2)))
    with pytest.raises(
        ValueError,
        match=re.escape(
            "samples must be finite; 1 value(s) are not, the first samples[1, 0] = inf"
        ),
    ):
        detect_period(np.array([0.0, np.inf, 1.0]))
    with pytest.raises(
        ValueError,
        match=re.escape(
            "samples must be finite; 2 value(s) are not, the first samples[2, 1] = nan"
        ),
    ):
        detect_period(np.array([[0.0, 1.0], [1.0, 2.0], [2.0, np.nan], [-np.inf, 0.0]]))


# --- forced Duffing: period doubling and chaos (Holmes' two-well oscillator) ---------------
@pytest.mark.parametrize(
    ("gamma", "detail"),
    [
        (0.20, "period-1"),
        (0.28, "period-2"),  # first period doubling
        (0.29, "period-4"),  # second period doubling
        (0.37, "period-5"),  # a period-n window
        (0.50, "chaotic"),
        (0.65, "period-2"),
    ],
)
def test_duffing_route_to_chaos(gamma: float, detail: str) -> None:
    # x'' + 0.3x' - x + x^3 = gamma cos(1.2 t), strobed at the forcing period
    period = 2 * math.pi / 1.2
    run = classify_flow(
        rs.duffing,
        [1.0, 0.0],
        [0.3, -1.0, 1.0, gamma, 1.2],
        period=period,
        steps_per_period=200,
        transient_periods=500,
        record_periods=1000,
        jacobian=rs.duffing_jacobian,
    )
    motion = run.motion
    assert motion.detail == detail
    assert motion.agreement is True
    assert motion.k_statistic is not None
    if detail == "chaotic":
        assert motion.decided_by == "lyapunov"
        assert motion.lyapunov_exponent is not None and motion.lyapunov_exponent > 0.05
        assert motion.k_statistic > 0.9
    else:
        assert motion.decided_by == "period"
        assert abs(motion.k_statistic) < 0.1


def test_ueda_attractor_is_chaotic_by_both_opinions() -> None:
    run = classify_flow(
        rs.duffing,
        [2.5, 0.0],
        [0.05, 0.0, 1.0, 7.5, 1.0],
        period=2 * math.pi,
        steps_per_period=100,
        transient_periods=100,
        record_periods=1500,
        lyapunov_method="two-trajectory",
    )
    m = run.motion
    assert (m.state, m.decided_by, m.agreement) == ("chaotic", "lyapunov", True)
    assert m.lyapunov_per_strobe == pytest.approx(m.lyapunov_exponent * 2 * math.pi)
    assert m.k_statistic is not None and m.k_statistic > 0.95


def test_lorenz_is_chaotic() -> None:
    run = classify_flow(
        rs.lorenz,
        [1.0, 1.0, 1.0],
        [10.0, 28.0, 8 / 3],
        period=0.5,
        steps_per_period=50,
        transient_periods=100,
        record_periods=1000,
        jacobian=rs.lorenz_jacobian,
    )
    assert run.motion.state == "chaotic"
    assert abs(run.motion.lyapunov_exponent - 0.9056) < 0.05 * 0.9056  # type: ignore[operator]


# --- quasi-periodic --------------------------------------------------------------------------
def test_forced_van_der_pol_off_resonance_is_quasi_periodic() -> None:
    omega = math.sqrt(5.0)
    run = classify_flow(
        rs.forced_van_der_pol,
        [2.0, 0.0],
        [0.2, 0.3, omega],
        period=2 * math.pi / omega,
        steps_per_period=100,
        transient_periods=300,
        record_periods=1500,
        jacobian=rs.forced_van_der_pol_jacobian,
    )
    m = run.motion
    assert (m.state, m.decided_by, m.agreement) == ("quasi-periodic", "lyapunov", True)
    # a torus: the largest exponent vanishes
    assert abs(m.lyapunov_exponent) < 3 * m.lyapunov_error + 1e-3  # type: ignore[arg-type,operator]
    assert m.period_detection.residual > 1e-2


def test_two_tone_oscillator_is_quasi_periodic() -> None:
    run = classify_flow(
        rs.two_tone_oscillator,
        [0.0, 0.0],
        [0.05, 1.3, 1.0, 1.0, 0.7, math.sqrt(2)],
        period=2 * math.pi,
        steps_per_period=100,
        transient_periods=300,
        record_periods=1000,
        coordinates=[0, 1],
    )
    assert run.motion.state == "quasi-periodic"
    assert run.motion.lyapunov_exponent == pytest.approx(-0.065, abs=1e-3)


def test_circle_map_quasi_periodic_and_locked() -> None:
    qp = classify_map(
        rs.circle_map,
        [0.1],
        [GOLDEN, 0.5],
        transient=1000,
        record=3000,
        jacobian=rs.circle_map_jacobian,
        observe=_angle,
    ).motion
    assert qp.state == "quasi-periodic" and abs(qp.lyapunov_exponent) < 1e-3  # type: ignore[arg-type]
    locked = classify_map(
        rs.circle_map,
        [0.1],
        [0.5, 0.9],
        transient=1000,
        record=3000,
        jacobian=rs.circle_map_jacobian,
        observe=_angle,
    ).motion
    assert locked.detail == "period-2"


# --- decision rule ---------------------------------------------------------------------------
def _estimate(value: float, error: float) -> LyapunovEstimate:
    return LyapunovEstimate(value, error, (value,) * 10, "two-trajectory", 100.0, 100, "1/time")


def test_zero_one_decides_without_an_exponent() -> None:
    chaos = classify_map(
        rs.henon, [0.1, 0.1], [1.4, 0.3], transient=100, record=2000, lyapunov=False
    ).motion
    assert (chaos.state, chaos.decided_by, chaos.agreement) == ("chaotic", "zero-one", None)
    assert chaos.lyapunov_exponent is None


def test_exponent_must_be_significant_and_above_threshold() -> None:
    x = np.random.default_rng(0).random((50, 2))  # aperiodic, too short for the 0-1 test
    assert classify_motion(x, lyapunov=_estimate(0.5, 0.01)).state == "chaotic"
    assert classify_motion(x, lyapunov=_estimate(0.5, 0.3)).state == "quasi-periodic"
    # 0.001 per unit time over a strobe of 2 units: 0.002 per strobe, below the 0.01 threshold
    assert classify_motion(x, lyapunov=_estimate(1e-3, 1e-5), strobe_period=2.0).state == (
        "quasi-periodic"
    )
    with pytest.raises(ValueError, match="no other evidence"):
        classify_motion(x)


def test_disagreement_is_reported() -> None:
    # chaotic strobes (K ~ 1) with a (wrong) negative exponent: the exponent decides
    x = classify_map(rs.logistic, [0.3], [4.0], transient=10, record=1000, lyapunov=False)
    m = classify_motion(x.orbit.strobes, lyapunov=_estimate(-0.2, 0.01))
    assert (m.state, m.agreement) == ("quasi-periodic", False)
    assert len(m.evidence) == 3


def test_as_dict_row() -> None:
    m = classify_map(rs.logistic, [0.3], [3.2], transient=500, record=500).motion
    row = m.as_dict()
    assert row["motion_state"] == "periodic" and row["period"] == 2
    assert row["lyapunov_exponent"] == pytest.approx(0.5 * math.log(0.16), abs=1e-6)
    assert row["n_strobes"] == 500


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        (dict(k_threshold=1.0), "k_threshold = 1 is out of range; allowed (0, 1)"),
        (
            dict(lyapunov_threshold=-1.0),
            "lyapunov_threshold = -1 is out of range; allowed [0, inf)",
        ),
        (dict(n_sigma=-1.0), "n_sigma = -1 is out of range; allowed [0, inf)"),
        (dict(strobe_period=0.0), "strobe_period = 0 is out of range; allowed (0, inf)"),
        (dict(observable=5), "observable = 5 is out of range; allowed [0, 1]"),
    ],
)
def test_bad_classification_arguments(kwargs: dict[str, object], message: str) -> None:
    x = np.random.default_rng(0).random((200, 2))
    with pytest.raises(ValueError, match=re.escape(message)):
        classify_motion(x, **kwargs)  # type: ignore[arg-type]


def test_bad_coordinates_for_flow() -> None:
    with pytest.raises(
        ValueError, match=re.escape("coordinates = [3] must be non-empty indices in [0, 2]")
    ):
        classify_flow(
            rs.lorenz,
            [1.0, 1.0, 1.0],
            [10.0, 28.0, 8 / 3],
            period=0.5,
            steps_per_period=50,
            transient_periods=1,
            record_periods=10,
            coordinates=[3],
            lyapunov=False,
        )
