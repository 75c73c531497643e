"""Condition indicators and sideband measures against closed-form values.

Every signal here is one synthetic averaged revolution sampled at N points, θ = 2π j / N, so
each component sits exactly on a shaft order and the expected values follow from algebra
(AM sidebands A·μ/2, FM sidebands A·|J_m(β)|, moments of a sine, the kurtosis of an impulse
after the regular components are removed).
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from scipy.special import jv

from gearfault.features import indicators as ci
from gearfault.features import sidebands as sb
from gearfault.features.tsa import difference_signal, order_bins, residual_signal

Z = 21  # teeth of the paper's pinion
N = 2 * Z * 64  # samples per revolution: a multiple of 2z, so mesh peaks and troughs are sampled
THETA = 2 * np.pi * np.arange(N) / N


def am_signal(amplitude: float, depth: float) -> np.ndarray:
    """A (1 + μ cos θ) cos zθ: carrier A, first sidebands A μ / 2."""
    return amplitude * (1.0 + depth * np.cos(THETA)) * np.cos(Z * THETA)


def fm_signal(amplitude: float, beta: float) -> np.ndarray:
    """A cos(zθ + β sin θ): line z + m has amplitude A |J_m(β)|."""
    return amplitude * np.cos(Z * THETA + beta * np.sin(THETA))


# --------------------------------------------------------------------------------------------
# statistics of simple waveforms
# --------------------------------------------------------------------------------------------
def test_sine_moments_rms_crest() -> None:
    x = 2.5 * np.sin(7 * THETA + 0.3)
    assert ci.kurtosis(x) == pytest.approx(1.5, abs=1e-12)
    assert ci.rms(x) == pytest.approx(2.5 / math.sqrt(2), rel=1e-12)
    # crest factor √2 when the peak is sampled: sin 7θ peaks at j = N/28, a whole sample
    assert ci.crest_factor(2.5 * np.sin(7 * THETA)) == pytest.approx(math.sqrt(2), rel=1e-12)
    # E sin⁶ / (E sin²)³ = (5/16)/(1/8) = 2.5 ; E sin⁸ / (E sin²)⁴ = (35/128)/(1/16) = 35/8
    assert ci.normalized_moment(x, 6) == pytest.approx(2.5, abs=1e-12)
    assert ci.normalized_moment(x, 8) == pytest.approx(35 / 8, abs=1e-12)


def test_gaussian_moments() -> None:
    rng = np.random.default_rng(7)
    x = rng.standard_normal(1 << 18)
    # standard errors: kurtosis √(96/n) ≈ 0.019, m6 ≈ 100/√n ≈ 0.2, m8 ≈ 1420/√n ≈ 2.8
    assert ci.kurtosis(x) == pytest.approx(3.0, abs=0.1)
    assert ci.m6a(x) == pytest.approx(15.0, abs=1.0)
    assert ci.m8a(x) == pytest.approx(105.0, abs=14.0)


# --------------------------------------------------------------------------------------------
# sidebands: AM and FM closed forms
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize(("amp", "depth"), [(1.0, 0.2), (3.0, 0.5), (0.7, 1.0)])
def test_am_sidebands_and_indicators(amp: float, depth: float) -> None:
    x = am_signal(amp, depth)
    lines = sb.sideband_amplitudes(x, Z, harmonics=(1,), sidebands=3)
    assert lines[(1, 0)] == pytest.approx(amp, rel=1e-12)
    assert lines[(1, -1)] == pytest.approx(amp * depth / 2, rel=1e-12)
    assert lines[(1, 1)] == pytest.approx(amp * depth / 2, rel=1e-12)
    assert lines[(1, 2)] == pytest.approx(0.0, abs=1e-12 * amp)
    std = amp * math.sqrt(0.5 + depth**2 / 4)  # carrier A²/2 plus two sidebands (Aμ/2)²/2
    assert sb.sideband_index(x, Z) == pytest.approx(amp * depth / 2, rel=1e-12)
    assert sb.sideband_level_factor(x, Z) == pytest.approx(amp * depth / std, rel=1e-12)
    assert sb.sideband_energy_ratio(x, Z) == pytest.approx(depth, rel=1e-12)
    # the envelope of the band about the mesh is A(1 + μ cos θ): a sine plus a constant
    assert ci.nb4(x, Z) == pytest.approx(1.5, abs=1e-9)
    # everything is a regular component or a first sideband: the difference signal is zero
    assert math.isnan(ci.fm4(difference_signal(x, Z), reference_scale=ci.rms(x)))


@pytest.mark.parametrize("beta", [0.3, 1.0, 2.4])
def test_fm_sidebands_are_bessel(beta: float) -> None:
    amp = 1.7
    x = fm_signal(amp, beta)
    lines = sb.sideband_amplitudes(x, Z, harmonics=(1,), sidebands=4)
    for m in range(-4, 5):
        assert lines[(1, m)] == pytest.approx(amp * abs(jv(m, beta)), abs=1e-12)
    # constant envelope: σ = A/√2, so SLF = 2A|J₁| / (A/√2)
    assert sb.sideband_level_factor(x, Z) == pytest.approx(
        2 * math.sqrt(2) * abs(jv(1, beta)), rel=1e-10
    )
    ser = sum(2 * abs(jv(m, beta)) for m in (1, 2, 3)) / abs(jv(0, beta))
    assert sb.sideband_energy_ratio(x, Z) == pytest.approx(ser, rel=1e-10)


def test_sideband_spacing_and_higher_harmonics() -> None:
    # modulation at order 3 about the 2nd mesh harmonic: lines at 2z ± 3 with A μ / 2
    x = (1 + 0.4 * np.cos(3 * THETA)) * 0.8 * np.cos(2 * Z * THETA)
    lines = sb.sideband_amplitudes(x, Z, harmonics=(2,), sidebands=1, sideband_spacing=3)
    assert lines[(2, -1)] == pytest.approx(0.16, rel=1e-12)
    assert lines[(2, 1)] == pytest.approx(0.16, rel=1e-12)
    assert lines[(2, 0)] == pytest.approx(0.8, rel=1e-12)


def test_spectral_line_amplitudes_off_bin() -> None:
    """Raw-signal reading in Hz with a flat-top window: non-integer samples per revolution."""
    fs, f_r, amp, depth = 20_000.0, 47.3, 1.0, 0.3
    t = np.arange(int(fs * 2.0)) / fs
    x = amp * (1 + depth * np.cos(2 * np.pi * f_r * t)) * np.cos(2 * np.pi * Z * f_r * t)
    lines = sb.spectral_line_amplitudes(x, fs, f_r, Z, harmonics=(1,), sidebands=1)
    assert lines[(1, 0)] == pytest.approx(amp, rel=2e-3)
    assert lines[(1, -1)] == pytest.approx(amp * depth / 2, rel=2e-3)
    assert lines[(1, 1)] == pytest.approx(amp * depth / 2, rel=2e-3)


# --------------------------------------------------------------------------------------------
# FM0, energy ratio, M6A/M8A
# --------------------------------------------------------------------------------------------
def test_fm0_closed_forms() -> None:
    assert ci.fm0(np.cos(Z * THETA), Z) == pytest.approx(2.0, rel=1e-12)
    # cos u + 0.2 cos 2u: max 1.2 at u = 0; min −0.8 at u = π (A/4B = 1.25 > 1); PP = 2.0
    x = np.cos(Z * THETA) + 0.2 * np.cos(2 * Z * THETA)
    assert ci.fm0(x, Z) == pytest.approx(2.0 / 1.2, rel=1e-12)


def test_energy_ratio_and_high_moments_of_difference() -> None:
    a, b = 2.0, 0.3
    x = a * np.cos(Z * THETA) + b * np.sin(5 * THETA)  # order 5 is neither regular nor sideband
    d = difference_signal(x, Z)
    np.testing.assert_allclose(d, b * np.sin(5 * THETA), atol=1e-12)
    out = ci.condition_indicators(x, Z)
    assert out["energy_ratio"] == pytest.approx(b / a, rel=1e-12)
    assert out["fm4"] == pytest.approx(1.5, abs=1e-9)
    assert out["m6a"] == pytest.approx(2.5, abs=1e-9)
    assert out["m8a"] == pytest.approx(35 / 8, abs=1e-9)


def test_na4_run_ensemble_normalization() -> None:
    a = 0.5
    r = a * np.sin(9 * THETA)
    m4, m2 = 3 / 8 * a**4, a**2 / 2
    assert ci.na4(r) == pytest.approx(1.5, abs=1e-12)
    prev = [0.01, 0.04]
    expected = m4 / ((sum(prev) + m2) / 3) ** 2
    assert ci.na4(r, previous_variances=prev) == pytest.approx(expected, rel=1e-12)


# --------------------------------------------------------------------------------------------
# impulse once per revolution: FM4 and NA4 from theory
# --------------------------------------------------------------------------------------------
def _expected_impulse_kurtosis(height: float, removed_orders: np.ndarray) -> float:
    """Kurtosis of h·(δ − c) where c is the projection of δ on DC and the removed orders.

    The removed part of a unit impulse at n₀ is c_k = (1/N)[1 + Σ_o w_o cos(2π o k/N)],
    k = n − n₀, w_o = 2 (w = 1 at the Nyquist order); computed here by a direct cosine sum,
    independent of the FFT masks under test.
    """
    k = np.arange(N)
    c = np.ones(N)
    for o in removed_orders:
        w = 1.0 if 2 * o == N else 2.0
        c += w * np.cos(2 * np.pi * o * k / N)
    c /= N
    d = height * ((k == 0).astype(float) - c)
    return float(N * np.sum(d**4) / np.sum(d**2) ** 2)


def test_impulse_raises_fm4_and_na4_as_predicted() -> None:
    height, n0 = 5.0, 100
    healthy = np.cos(Z * THETA) + 0.3 * np.cos(2 * Z * THETA)
    x = healthy.copy()
    x[n0] += height
    removed_fm4 = order_bins(N, Z, sidebands=1)
    removed_na4 = order_bins(N, Z)
    fm4 = ci.fm4(difference_signal(x, Z))
    na4 = ci.na4(residual_signal(x, Z))
    assert fm4 == pytest.approx(_expected_impulse_kurtosis(height, removed_fm4), rel=1e-9)
    assert na4 == pytest.approx(_expected_impulse_kurtosis(height, removed_na4), rel=1e-9)
    # leading order: K = 1 + 2·(removed orders) real dimensions gone, FM4 ≈ N (1 − K/N)²
    k_dims = 1 + 2 * removed_fm4.size - (1 if N // 2 in removed_fm4 else 0)
    assert fm4 == pytest.approx(N * (1 - k_dims / N) ** 2, rel=0.01)
    # healthy: the same TSA without the impulse has a zero difference signal (FM4 undefined)
    assert math.isnan(ci.fm4(difference_signal(healthy, Z), reference_scale=1.0))
    # a Gaussian residue (healthy gear with noise) reads ≈ 3; the impulse lifts it ~N-fold
    rng = np.random.default_rng(3)
    noisy = healthy + 0.05 * rng.standard_normal(N)
    assert ci.fm4(difference_signal(noisy, Z)) == pytest.approx(3.0, abs=0.4)
    noisy[n0] += height
    assert ci.fm4(difference_signal(noisy, Z)) > 100 * 3.0


def test_condition_indicators_keys_and_line_names() -> None:
    x = am_signal(1.0, 0.3) + 0.01 * np.sin(5 * THETA)
    out = ci.condition_indicators(x, Z, line_harmonics=(1, 2), line_sidebands=2)
    for name in ci.INDICATOR_NAMES:
        assert name in out
    assert out["line_n1_m-1"] == pytest.approx(0.15, rel=1e-9)
    assert out["line_n2_m+0"] == pytest.approx(0.0, abs=1e-12)
    assert "line_n3_m+0" not in out


def test_indicator_errors() -> None:
    with pytest.raises(
        ValueError,
        match=re.escape(
            "mesh order 21 (harmonic 1 × 21 teeth) plus its first sideband needs more than 40 "
            "samples per revolution (order Nyquist 20)"
        ),
    ):
        ci.fm0(np.sin(np.arange(40.0)), Z)  # 40 samples: order Nyquist 20 < 21
    with pytest.raises(
        ValueError,
        match=re.escape(
            "line n·z + m·Δ = 64·21 + (1)·1 = order 1345 is outside the resolved orders 1…1344; "
            "lower harmonics or sidebands"
        ),
    ):
        sb.sideband_amplitudes(am_signal(1, 0.2), Z, harmonics=(64,), sidebands=1)
    with pytest.raises(
        ValueError,
        match=re.escape("signal is constant (every sample = 1); a vibration channel must vary"),
    ):
        ci.kurtosis(np.ones(100))
    with pytest.raises(
        ValueError,
        match=re.escape("signal has 1 non-finite sample(s) (NaN), first at sample 1; remove"),
    ):
        ci.rms(np.array([1.0, np.nan, 2.0]))
    with pytest.raises(
        ValueError, match=re.escape("previous_variances must be finite and ≥ 0, got [-1.0]")
    ):
        ci.na4(np.sin(THETA), previous_variances=[-1.0])


def test_line_amplitudes_refuse_a_record_too_short_to_resolve_the_sidebands():
    """Flat-top main lobe ±5 bins: lines one shaft order apart need ≥ 6 revolutions. At 4 the
    20 % AM sideband read 0.2528 for 0.1 (the carrier's lobe); from 6 it reads 0.1000."""
    fs, f_r = 1e4, 20.0
    t = np.arange(int(6 * fs / f_r)) / fs
    x = np.cos(2 * np.pi * Z * f_r * t) * (1 + 0.2 * np.cos(2 * np.pi * f_r * t))
    lines = sb.spectral_line_amplitudes(x, fs, f_r, Z, harmonics=(1,), sidebands=1)
    assert lines[(1, 1)] == pytest.approx(0.1, rel=2e-3)
    with pytest.raises(ValueError, match=r"spans 4 revolutions.*at least 6.*give ≥ 3000 samples"):
        sb.spectral_line_amplitudes(x[:2000], fs, f_r, Z, harmonics=(1,), sidebands=1)
