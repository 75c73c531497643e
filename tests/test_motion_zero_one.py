"""The 0–1 test for chaos: the displacement formula, K on systems of known state."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from gearfault.simulator import reference_systems as rs
from gearfault.simulator.flows import iterate_map, strobe_flow
from gearfault.simulator.zero_one import C_HIGH, C_LOW, mean_square_displacement, zero_one_test


def test_fft_displacement_equals_direct_sum() -> None:
    rng = np.random.default_rng(1)
    z = rng.standard_normal((3, 400)) + 1j * rng.standard_normal((3, 400))
    fast = mean_square_displacement(z, 40)
    direct = np.array(
        [[np.mean(np.abs(row[n:] - row[:-n]) ** 2) for n in range(1, 41)] for row in z]
    )
    np.testing.assert_allclose(fast, direct, rtol=1e-10)


def test_constant_observable_displacement_is_the_oscillatory_term() -> None:
    # phi = a: z(n) = a sum_j e^{ijc}, so M_c(n) = a^2 (1 - cos nc)/(1 - cos c) exactly
    a, c, n_cut = 1.7, 1.1, 50
    j = np.arange(1, 1001)
    z = np.cumsum(a * np.exp(1j * c * j))
    msd = mean_square_displacement(z, n_cut)[0]
    n = np.arange(1, n_cut + 1)
    np.testing.assert_allclose(msd, a**2 * (1 - np.cos(n * c)) / (1 - np.cos(c)), rtol=1e-9)


@pytest.mark.parametrize(
    ("fmap", "params", "x0"),
    [(rs.logistic, [4.0], [0.3]), (rs.logistic, [3.9], [0.3]), (rs.henon, [1.4, 0.3], [0.1, 0.1])],
)
def test_chaotic_maps_give_k_near_one(fmap: object, params: list[float], x0: list[float]) -> None:
    orbit = iterate_map(fmap, x0, params, transient=1000, record=2000)  # type: ignore[arg-type]
    result = zero_one_test(orbit.strobes[:, 0])
    assert result.k > 0.95
    assert not result.oversampled


@pytest.mark.parametrize("r", [3.2, 3.5, 3.56, 3.83])
def test_periodic_logistic_gives_k_near_zero(r: float) -> None:
    orbit = iterate_map(rs.logistic, [0.3], [r], transient=2000, record=2000)
    assert abs(zero_one_test(orbit.strobes[:, 0]).k) < 0.05


def test_quasi_periodic_circle_map_gives_k_near_zero() -> None:
    orbit = iterate_map(
        rs.circle_map, [0.1], [(math.sqrt(5) - 1) / 2, 0.5], transient=500, record=3000
    )
    assert abs(zero_one_test(np.cos(2 * np.pi * orbit.strobes[:, 0])).k) < 0.05


def test_strobed_chaotic_flow_gives_k_near_one() -> None:
    # Ueda's attractor strobed at the forcing period (not oversampled)
    orbit = strobe_flow(
        rs.duffing,
        [2.5, 0.0],
        [0.05, 0.0, 1.0, 7.5, 1.0],
        period=2 * np.pi,
        steps_per_period=100,
        transient_periods=100,
        record_periods=1500,
    )
    assert zero_one_test(orbit.strobes[:, 0]).k > 0.95


def test_constant_series_is_regular_and_flagged() -> None:
    result = zero_one_test(np.full(500, 3.0) + 1e-15 * (np.arange(500) % 2))
    assert result.k == 0.0 and result.constant


def test_oversampled_series_is_flagged() -> None:
    # a chaotic Lorenz x densely sampled (dt = 0.01) looks smooth: oversampled
    orbit = strobe_flow(
        rs.lorenz,
        [1.0, 1.0, 1.0],
        [10.0, 28.0, 8 / 3],
        period=0.01,
        steps_per_period=1,
        transient_periods=1000,
        record_periods=3000,
    )
    assert zero_one_test(orbit.strobes[:, 0]).oversampled


def test_frequencies_are_seeded_and_in_range() -> None:
    x = iterate_map(rs.logistic, [0.3], [4.0], transient=100, record=1000).strobes[:, 0]
    a, b, c = zero_one_test(x, seed=5), zero_one_test(x, seed=5), zero_one_test(x, seed=6)
    assert a == b
    assert a.c_values != c.c_values
    assert all(C_LOW < v < C_HIGH for v in a.c_values) and len(a.c_values) == 100
    assert a.n_cut == 100


@pytest.mark.parametrize(
    ("series", "kwargs", "message"),
    [
        (np.zeros(50), {}, "series has 50 samples; the 0–1 test needs at least 100"),
        (
            np.r_[np.zeros(200), np.nan],
            {},
            "series must be finite; 1 sample(s) are not, the first series[200] = nan",
        ),
        (
            np.r_[np.zeros(150), -np.inf, np.zeros(9), np.inf],
            {},
            "series must be finite; 2 sample(s) are not, the first series[150] = -inf",
        ),
        (np.arange(200.0), {"n_cut": 1}, "n_cut = 1 is out of range; allowed [2, 199]"),
        (np.arange(200.0), {"n_cut": 200}, "n_cut = 200 is out of range; allowed [2, 199]"),
        (np.arange(200.0), {"n_c": 0}, "n_c = 0 is out of range; allowed [1, inf)"),
    ],
)
def test_bad_input_is_refused(series: np.ndarray, kwargs: dict[str, int], message: str) -> None:
    with pytest.raises(ValueError, match=re.escape(message)):
        zero_one_test(series, **kwargs)
