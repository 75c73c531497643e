"""Largest Lyapunov exponents against published and analytic values, by two independent methods."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from numba import njit

from gearfault.simulator import reference_systems as rs
from gearfault.simulator.lyapunov import lyapunov_flow, lyapunov_from_growth, lyapunov_map

LORENZ = [10.0, 28.0, 8.0 / 3.0]
LORENZ_LAMBDA = 0.9056  # Sprott, "Common chaotic systems" (base e)
HENON_LAMBDA = 0.41922  # Sprott, ibid.
UEDA_LAMBDA = 0.1034  # Sprott, ibid. (x'' + 0.05x' + x^3 = 7.5 cos t)

METHODS = ["variational", "two-trajectory"]


@pytest.mark.parametrize("method", METHODS)
def test_lorenz_largest_exponent_matches_published_value(method: str) -> None:
    est = lyapunov_flow(
        rs.lorenz,
        [1.0, 1.0, 1.0],
        LORENZ,
        dt=0.01,
        duration=1000.0,
        transient=50.0,
        jacobian=rs.lorenz_jacobian,
        method=method,
    )
    assert est.method == method
    assert abs(est.exponent - LORENZ_LAMBDA) / LORENZ_LAMBDA < 0.05
    # the block spread is an honest uncertainty: the published value is within 3 sigma + 1 %
    assert abs(est.exponent - LORENZ_LAMBDA) < 3.0 * est.standard_error + 0.01 * LORENZ_LAMBDA
    assert 0.0 < est.standard_error < 0.03
    assert len(est.block_exponents) == 10
    assert est.averaging_time == pytest.approx(1000.0)


def test_variational_and_two_trajectory_agree_on_lorenz() -> None:
    kw = dict(dt=0.01, duration=300.0, transient=20.0, jacobian=rs.lorenz_jacobian)
    a = lyapunov_flow(rs.lorenz, [1.0, 2.0, 3.0], LORENZ, method="variational", **kw)
    b = lyapunov_flow(rs.lorenz, [1.0, 2.0, 3.0], LORENZ, method="two-trajectory", **kw)
    assert a.exponent == pytest.approx(b.exponent, rel=1e-3)


@pytest.mark.parametrize("method", METHODS)
def test_henon_largest_exponent(method: str) -> None:
    est = lyapunov_map(
        rs.henon,
        [0.1, 0.1],
        [1.4, 0.3],
        iterations=100_000,
        transient=1000,
        jacobian=rs.henon_jacobian,
        method=method,
    )
    assert abs(est.exponent - HENON_LAMBDA) < 0.01
    assert est.unit == "1/iteration"


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize(
    ("r", "expected"),
    [
        (4.0, math.log(2.0)),  # fully chaotic: ln 2 exactly
        (2.8, math.log(0.8)),  # fixed point 1 - 1/r, multiplier 2 - r
        (3.2, 0.5 * math.log(0.16)),  # 2-cycle multiplier -r^2 + 2r + 4
    ],
)
def test_logistic_exponent_is_analytic(method: str, r: float, expected: float) -> None:
    est = lyapunov_map(
        rs.logistic,
        [0.3],
        [r],
        iterations=100_000,
        transient=2000,
        jacobian=rs.logistic_jacobian,
        method=method,
    )
    tol = 5e-3 if r == 4.0 else 1e-6
    assert est.exponent == pytest.approx(expected, abs=tol)


def test_duffing_periodic_exponent_is_minus_half_damping() -> None:
    # a 2-D flow with divergence -delta; at a period-1 orbit with complex Floquet multipliers
    # both exponents equal -delta/2
    delta = 0.3
    period = 2.0 * math.pi / 1.2
    est = lyapunov_flow(
        rs.duffing,
        [1.0, 0.0],
        [delta, -1.0, 1.0, 0.2, 1.2],
        dt=period / 200,
        duration=300 * period,
        transient=300 * period,
        jacobian=rs.duffing_jacobian,
        renormalisation_steps=200,
    )
    assert est.exponent == pytest.approx(-delta / 2.0, abs=5e-3)


def test_ueda_chaotic_exponent_matches_published_value() -> None:
    period = 2.0 * math.pi
    est = lyapunov_flow(
        rs.duffing,
        [2.5, 0.0],
        [0.05, 0.0, 1.0, 7.5, 1.0],
        dt=period / 100,
        duration=3000 * period,
        transient=200 * period,
        jacobian=rs.duffing_jacobian,
        renormalisation_steps=100,
    )
    # published 0.1034 (Sprott) and 0.0999 (Gram-Schmidt RK4, dt = 0.001): within 10 %
    assert abs(est.exponent - UEDA_LAMBDA) < 0.1 * UEDA_LAMBDA
    assert est.standard_error < 0.01


def test_linear_two_tone_oscillator_exponent_is_minus_zeta_omega() -> None:
    zeta, omega0 = 0.05, 1.3
    period = 2.0 * math.pi
    est = lyapunov_flow(
        rs.two_tone_oscillator,
        [0.0, 0.0],
        [zeta, omega0, 1.0, 1.0, 0.7, math.sqrt(2.0)],
        dt=period / 100,
        duration=500 * period,
        transient=50 * period,
        method="two-trajectory",
    )
    # exact up to the bounded oscillation of the norm over the averaging time (~0.3 / 3142)
    assert est.exponent == pytest.approx(-zeta * omega0, abs=2e-4)


def test_quasi_periodic_circle_map_has_zero_exponent() -> None:
    est = lyapunov_map(
        rs.circle_map,
        [0.1],
        [(math.sqrt(5.0) - 1.0) / 2.0, 0.5],
        iterations=50_000,
        transient=1000,
        jacobian=rs.circle_map_jacobian,
    )
    assert abs(est.exponent) < 1e-3


def test_plain_python_rhs_gives_the_compiled_numbers() -> None:
    def lorenz_py(t: float, x: np.ndarray, p: np.ndarray) -> list[float]:
        return [p[0] * (x[1] - x[0]), x[0] * (p[1] - x[2]) - x[1], x[0] * x[1] - p[2] * x[2]]

    kw = dict(dt=0.01, duration=20.0, transient=1.0, method="two-trajectory")
    compiled = lyapunov_flow(rs.lorenz, [1.0, 1.0, 1.0], LORENZ, **kw)
    python = lyapunov_flow(lorenz_py, [1.0, 1.0, 1.0], LORENZ, **kw)
    assert python.exponent == pytest.approx(compiled.exponent, rel=1e-9)


def test_seeded_direction_is_reproducible() -> None:
    kw = dict(dt=0.01, duration=20.0, transient=0.0, seed=7)
    a = lyapunov_flow(rs.lorenz, [1.0, 1.0, 1.0], LORENZ, **kw)
    b = lyapunov_flow(rs.lorenz, [1.0, 1.0, 1.0], LORENZ, **kw)
    assert a == b


def test_superstable_cycle_gives_minus_infinity() -> None:
    # r = 2: the fixed point 1/2 has multiplier 0, the tangent vector vanishes exactly
    est = lyapunov_map(rs.logistic, [0.5], [2.0], iterations=100, jacobian=rs.logistic_jacobian)
    assert est.exponent == -math.inf
    assert math.isnan(est.standard_error)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        (dict(dt=0.0, duration=1.0), "dt = 0 is out of range; allowed (0, inf)"),
        (
            dict(dt=0.01, duration=0.05),
            "duration = 0.05 holds 0 renormalisation intervals of 0.1; at least n_blocks = 10 are "
            "needed",
        ),
        (
            dict(dt=0.01, duration=1.0, method="newton"),
            "method = 'newton' is not allowed; choose one of ('auto', 'variational', "
            "'two-trajectory')",
        ),
        (
            dict(dt=0.01, duration=1.0, method="variational"),
            "method = 'variational' needs a jacobian",
        ),
        (
            dict(dt=0.01, duration=1.0, scale=[1.0, -1.0, 1.0]),
            "scale must hold 3 finite positive values (one per state coordinate), got "
            "[1.0, -1.0, 1.0]",
        ),
        (
            dict(dt=0.01, duration=1.0, scale=[1.0, 1.0]),
            "scale must hold 3 finite positive values (one per state coordinate), got [1.0, 1.0]",
        ),
        (
            dict(dt=0.01, duration=1.0, transient=-1.0),
            "transient = -1 is out of range; allowed [0, inf)",
        ),
    ],
)
def test_bad_arguments_are_refused(kwargs: dict[str, object], message: str) -> None:
    with pytest.raises(ValueError, match=re.escape(message)):
        lyapunov_flow(rs.lorenz, [1.0, 1.0, 1.0], LORENZ, **kwargs)  # type: ignore[arg-type]


@njit(cache=True)
def _blow_up(t: float, x: np.ndarray, p: np.ndarray) -> np.ndarray:
    return x * x


@pytest.mark.parametrize("compiled", [True, False])
def test_divergence_is_reported(compiled: bool) -> None:
    # x' = x^2 blows up in finite time from x = 1 (at t = 1)
    rhs = _blow_up if compiled else _blow_up.py_func
    with pytest.raises(ValueError, match="diverged"):
        with np.errstate(over="ignore"):
            lyapunov_flow(rhs, [1.0], None, dt=0.01, duration=5.0, method="two-trajectory")


def test_estimate_from_external_growth_record() -> None:
    # growth e^{0.5} per interval of 0.1 s: 5 1/s exactly, no spread
    est = lyapunov_from_growth(np.full(100, 0.5), 0.1, unit="1/s")
    assert est.exponent == pytest.approx(5.0) and est.standard_error == pytest.approx(0.0)
    assert est.per_period(0.2) == pytest.approx((1.0, 0.0))
    # alternating blocks: the block spread is the standard error of the mean
    logs = np.repeat([0.4, 0.6], 50)
    est = lyapunov_from_growth(logs, 1.0, n_blocks=2)
    assert est.block_exponents == pytest.approx((0.4, 0.6))
    assert est.standard_error == pytest.approx(np.std([0.4, 0.6], ddof=1) / np.sqrt(2))
    assert lyapunov_from_growth(np.r_[np.zeros(20), -np.inf], 1.0).exponent == -math.inf
    with pytest.raises(ValueError, match="n_blocks"):
        lyapunov_from_growth(np.zeros(5), 1.0)
    with pytest.raises(ValueError, match="finite"):
        lyapunov_from_growth(np.r_[np.zeros(20), np.nan], 1.0)
