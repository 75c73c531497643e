"""Time-synchronous averaging, revolution marks and period estimation against ground truth."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from recordings import RECORDINGS as SPECTRAQUEST

from gearfault.features import speed, tsa
from gearfault.features.speed import (
    PulseDetector,
    estimate_period,
    marks_from_period,
    marks_from_speed,
    marks_from_tachometer,
    revolution_period,
)

DATA = SPECTRAQUEST


# --------------------------------------------------------------------------------------------
# attenuation of non-synchronous components
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize(("q", "revs"), [(7.3, 16), (7.5, 9), (3.01, 40), (0.5, 10)])
def test_tsa_of_incommensurate_sinusoid_is_exact(q: float, revs: int) -> None:
    """Σₖ e^{2πiqk}/N = e^{iπq(N−1)} sin(πqN)/(N sin πq): the averaged waveform is known."""
    period = 256
    n = np.arange(period * revs)
    x = np.sin(2 * np.pi * q * n / period)
    avg = tsa.time_synchronous_average(x, marks_from_period(x.size, period)).average
    factor = math.sin(math.pi * q * revs) / (revs * math.sin(math.pi * q))
    j = np.arange(period)
    expected = factor * np.sin(2 * np.pi * q * j / period + math.pi * q * (revs - 1))
    np.testing.assert_allclose(avg, expected, atol=1e-12)


@pytest.mark.parametrize("revs", [4, 16, 64])
def test_tsa_reduces_white_noise_by_sqrt_n(revs: int) -> None:
    rng = np.random.default_rng(revs)
    period = 2048
    x = rng.standard_normal(period * revs)
    res = tsa.time_synchronous_average(x, marks_from_period(x.size, period))
    assert res.n_revolutions == revs
    # each averaged sample is N(0, 1/revs); the std of 2048 of them is within ~1.6 % (1σ)
    assert np.std(res.average) * math.sqrt(revs) == pytest.approx(1.0, rel=0.08)


def test_tsa_keeps_synchronous_part_at_non_integer_period() -> None:
    fs, f_r = 10_000.0, 33.29  # 300.39 samples per revolution
    t = np.arange(int(fs * 1.2)) / fs
    phase = f_r * t  # revolutions
    x = np.cos(2 * np.pi * 21 * phase) + 0.5 * np.cos(2 * np.pi * 3 * phase + 1.0)
    marks = marks_from_speed(x.size, fs, f_r)
    res = tsa.time_synchronous_average(x, marks, samples_per_revolution=256)
    theta = np.arange(256) / 256
    expected = np.cos(2 * np.pi * 21 * theta) + 0.5 * np.cos(2 * np.pi * 3 * theta + 1.0)
    # cubic-spline interpolation at 14.3 samples per mesh cycle: measured 5.5e-5
    assert np.max(np.abs(res.average - expected)) < 3e-4
    assert res.n_revolutions == math.floor(x.size / (fs / f_r))


def test_tachometer_tsa_follows_a_speed_ramp() -> None:
    """Accelerating shaft: the tachometer TSA recovers the mesh tone, a constant speed smears it."""
    fs, n = 20_000.0, 40_000
    t = np.arange(n) / fs
    f0, accel = 40.0, 10.0  # rev/s, rev/s²
    phase = f0 * t + 0.5 * accel * t**2
    x = np.cos(2 * np.pi * 21 * phase)
    tach = np.cos(2 * np.pi * phase)  # crosses 0 upward at phase k − 1/4
    marks = marks_from_tachometer(tach)
    assert marks.positions.size >= 80
    res = tsa.time_synchronous_average(x, marks, samples_per_revolution=512)
    theta = np.arange(512) / 512
    expected = np.cos(2 * np.pi * 21 * (theta - 0.25))
    assert np.max(np.abs(res.average - expected)) < 3e-4  # measured 5.7e-5
    const = marks_from_speed(n, fs, float(np.mean(f0 + accel * t)))
    smeared = tsa.time_synchronous_average(x, const, samples_per_revolution=512).average
    assert np.std(smeared) < 0.5 * np.std(expected)


def test_pulse_detector_streaming_equals_one_shot() -> None:
    rng = np.random.default_rng(0)
    n = 30_000
    phase = np.cumsum(np.full(n, 1 / 517.3))
    tach = (np.mod(phase, 1.0) < 0.2).astype(float) + 0.02 * rng.standard_normal(n)
    whole = PulseDetector.for_range(tach.min(), tach.max()).feed(tach)
    det = PulseDetector.for_range(tach.min(), tach.max())
    cuts = np.sort(rng.choice(np.arange(1, n), size=40, replace=False))
    parts = [det.feed(b) for b in np.split(tach, cuts)]
    np.testing.assert_array_equal(np.concatenate(parts), whole)
    assert whole.size == math.floor(phase[-1])  # one pulse per revolution, no doubles
    np.testing.assert_allclose(np.diff(whole), 517.3, atol=1.0)


def test_tachometer_errors() -> None:
    phase = np.arange(5000) / 500.0
    tach = np.cos(2 * np.pi * phase)
    with pytest.raises(ValueError, match="fewer than the 31 needed"):
        marks_from_tachometer(tach, pulses_per_revolution=10)
    dropped = tach.copy()
    dropped[2400:3300] = -1.0  # the pulse at sample 2875 is missed
    with pytest.raises(ValueError, match="missed or extra pulse"):
        marks_from_tachometer(dropped)
    with pytest.raises(ValueError, match="constant"):
        marks_from_tachometer(np.zeros(1000))


def test_a_synchronous_average_built_by_hand_is_checked() -> None:
    """Built directly, it bypassed the sideband functions' signal checks (a NaN sample gave a
    NaN sideband index), and its fields could contradict each other."""
    from gearfault.features.sidebands import sideband_index

    order_5 = np.cos(2 * np.pi * 5 * np.arange(64) / 64) + 0.1 * np.cos(
        2 * np.pi * 6 * np.arange(64) / 64
    )
    good = tsa.SynchronousAverage(order_5, 64, 10, 640.0)
    assert sideband_index(good, teeth=5) == pytest.approx(0.05, abs=1e-12)  # (0 + 0.1) / 2
    bad_average = good.average.copy()
    bad_average[3] = np.nan
    cases = [
        (dict(average=bad_average), "SynchronousAverage.average has 1 non-finite sample(s) "
                                    "(NaN), first at sample 3"),
        (dict(samples_per_revolution=60), "SynchronousAverage.average holds 64 samples; "
                                          "samples_per_revolution = 60"),
        (dict(n_revolutions=0), "SynchronousAverage.n_revolutions = 0 is out of range"),
        (dict(period=float("nan")), "SynchronousAverage.period must be finite"),
    ]  # fmt: skip
    fields = dict(average=good.average, samples_per_revolution=64, n_revolutions=10, period=640.0)
    for change, message in cases:
        with pytest.raises(ValueError, match=re.escape(message)):
            tsa.SynchronousAverage(**{**fields, **change})  # type: ignore[arg-type]


# --------------------------------------------------------------------------------------------
# derived signals
# --------------------------------------------------------------------------------------------
def test_regular_residual_difference_partition() -> None:
    ns, z = 840, 21
    th = 2 * np.pi * np.arange(ns) / ns
    parts = {
        "shaft": 0.7 * np.cos(th) + 0.2 * np.sin(2 * th),
        "mesh": np.cos(z * th) + 0.4 * np.cos(2 * z * th + 0.3),
        "side": 0.1 * np.cos((z - 1) * th) + 0.05 * np.cos((2 * z + 1) * th),
        "rest": 0.03 * np.cos(5 * th) + 0.02 * np.cos(3 * th),
    }
    x = 4.0 + sum(parts.values())
    np.testing.assert_allclose(tsa.regular_signal(x, z), parts["shaft"] + parts["mesh"], atol=1e-12)
    np.testing.assert_allclose(tsa.residual_signal(x, z), parts["side"] + parts["rest"], atol=1e-12)
    np.testing.assert_allclose(tsa.difference_signal(x, z), parts["rest"], atol=1e-12)
    band = tsa.band_signal(x, z, 1)
    np.testing.assert_allclose(band, np.cos(z * th) + 0.1 * np.cos((z - 1) * th), atol=1e-12)


# --------------------------------------------------------------------------------------------
# period estimation
# --------------------------------------------------------------------------------------------
def _periodic(period: float, n: int, seed: int, noise: float = 0.3) -> np.ndarray:
    rng = np.random.default_rng(seed)
    k = np.arange(n) / period
    x = sum(
        rng.uniform(0.2, 1.0) * np.cos(2 * np.pi * h * k + rng.uniform(0, 2 * np.pi))
        for h in range(1, 30)
    )
    return x + noise * rng.standard_normal(n)


@pytest.mark.parametrize("period", [317.3, 1000.0, 2151.4])
def test_estimate_period_sub_sample(period: float) -> None:
    x = _periodic(period, int(40 * period), seed=int(period))
    est = estimate_period(x)
    assert est.period == pytest.approx(period, abs=0.005)  # measured ≤ 6e-4 samples
    assert est.multiples_used >= 10
    assert est.correlation > 0.8


def test_estimate_period_mesh_dominated_needs_min_period() -> None:
    """A mesh tone (89 % of the power) repeats every tooth: bracket the revolution instead."""
    period, teeth = 600.0, 20
    n = int(30 * period)
    k = np.arange(n) / period
    rng = np.random.default_rng(1)
    x = (1 + 0.5 * np.cos(2 * np.pi * k)) * np.cos(
        2 * np.pi * teeth * k
    ) + 0.05 * rng.standard_normal(n)
    assert estimate_period(x).period == pytest.approx(period / teeth, rel=1e-3)
    assert estimate_period(x, min_period=450).period == pytest.approx(period, abs=0.05)


def _mesh_signal(period: float, teeth: int, revs: int, crack: float, seed: int) -> np.ndarray:
    """Mesh harmonics 1–3 (non-integer samples per mesh period) plus a once-per-revolution
    tooth pulse of relative size ``crack`` and 1 % white noise."""
    n = int(revs * period)
    k = np.arange(n) / period  # revolutions
    mesh = sum(np.cos(2 * np.pi * h * teeth * k + h) / h for h in (1, 2, 3))
    pulse = np.exp(-0.5 * ((k % 1.0 - 0.3) * period / 3.0) ** 2)  # one tooth, ~3 samples wide
    rng = np.random.default_rng(seed)
    return mesh + crack * pulse + 0.01 * rng.standard_normal(n)


@pytest.mark.parametrize("crack", [0.0, 1e-3, 0.02])
def test_revolution_period_is_teeth_mesh_periods_when_the_revolution_is_weak(
    crack: float,
) -> None:
    """Without (or with a faint) revolution-locked part, every whole number of mesh periods
    repeats as well as the revolution: the best lag in a bracket is some multiple, and the
    tooth count gives the revolution."""
    period, teeth = 672.4, 21
    x = _mesh_signal(period, teeth, 25, crack, seed=3)
    best = estimate_period(x, min_period=500, max_period=900)
    multiple = best.period / (period / teeth)
    assert multiple == pytest.approx(round(multiple), abs=0.01)  # a whole number of meshes …
    assert round(multiple) != teeth  # … but not 21 (measured 16: the shortest in the bracket)
    for lo, hi in ((500.0, 900.0), (2.0 * teeth, None)):
        est = revolution_period(x, teeth, min_period=lo, max_period=hi)
        assert est.period == pytest.approx(period, abs=0.01)  # measured error ≤ 2e-3 samples
        assert est.mesh_period == pytest.approx(period / teeth, abs=1e-3)


def test_revolution_period_keeps_a_clear_revolution() -> None:
    """A strong revolution-locked part: the best lag is the revolution, whatever the teeth."""
    period, teeth = 672.4, 21
    x = _mesh_signal(period, teeth, 25, 3.0, seed=4)
    best = estimate_period(x, min_period=2 * teeth)
    assert best.period == pytest.approx(period, abs=0.01)
    est = revolution_period(x, teeth, min_period=2 * teeth)
    assert (est.period, est.correlation) == (best.period, best.correlation)
    assert math.isnan(est.mesh_period)


@pytest.mark.parametrize("wander", [0.15, 0.0])
def test_revolution_period_ignores_a_dominant_line_of_another_order(wander: float) -> None:
    """A line at a non-integer order dominates the power, as order ≈ 220 does on the
    SpectraQuest rig: 160 of its periods may correlate as well as the revolution (measured
    for the coherent line, ``wander = 0``: without the whole-multiple test the result would be
    1566.7 samples), but the revolution is no whole number of its periods, so it stays.
    ``wander`` [rad per sample]: phase random walk of the line (0.15: it decorrelates within
    a few hundred samples, as the rig's line does)."""
    period = 2151.3
    n = int(30 * period)
    k = np.arange(n) / period
    rng = np.random.default_rng(5)
    phase = np.cumsum(wander * rng.standard_normal(n))
    tone = 3.0 * np.cos(2 * np.pi * 219.7 * k + phase)
    locked = sum(np.cos(2 * np.pi * h * k + 0.3 * h) for h in (1, 5))
    x = tone + locked + 0.1 * rng.standard_normal(n)
    best = estimate_period(x, min_period=320)
    assert best.period == pytest.approx(period, abs=0.6)  # measured 0.16 / 0.33 samples off
    est = revolution_period(x, 160, min_period=320)
    assert est.period == best.period and math.isnan(est.mesh_period)


def test_revolution_period_errors() -> None:
    x = _mesh_signal(672.4, 21, 25, 0.0, seed=6)
    with pytest.raises(ValueError, match=re.escape("teeth = 0 is out of range; allowed")):
        revolution_period(x, 0)
    with pytest.raises(ValueError, match=re.escape("max_period = 9000 samples leaves fewer")):
        revolution_period(x, 21, max_period=9000)


def test_estimate_period_errors() -> None:
    rng = np.random.default_rng(2)
    with pytest.raises(
        ValueError,
        match=re.escape(
            "no repetition found: the autocorrelation peaks at 0.0283 (< 0.05) for lags in "
            "[4, 6666.67] samples; give the speed or a tachometer channel"
        ),
    ):
        estimate_period(rng.standard_normal(20_000))
    with pytest.raises(
        ValueError,
        match=re.escape(
            "max_period = 900 samples leaves fewer than 3 periods in 1000 samples; allowed up to "
            "333.333"
        ),
    ):
        estimate_period(rng.standard_normal(1000), max_period=900)
    with pytest.raises(
        ValueError,
        match=re.escape(
            "signal is constant (every sample = 2); a vibration channel must vary (disconnected "
            "sensor?)"
        ),
    ):
        estimate_period(np.full(1000, 2.0))


def test_marks_errors() -> None:
    with pytest.raises(ValueError, match="fewer than 3 revolutions"):
        marks_from_period(1000, 400.0)
    with pytest.raises(ValueError, match="shaft_frequency = 5000 Hz is out of range"):
        marks_from_speed(100_000, 10_000.0, 5000.0)
    with pytest.raises(ValueError, match="fs = -1 Hz is out of range"):
        marks_from_speed(100_000, -1.0, 10.0)
    with pytest.raises(ValueError, match="fs must be finite"):
        marks_from_speed(100_000, float("nan"), 10.0)
    with pytest.raises(ValueError, match="strictly increasing"):
        speed.RevolutionMarks(np.array([0.0, 10.0, 5.0]))


# --------------------------------------------------------------------------------------------
# real recording (read from ../shared/data; skipped when absent)
# --------------------------------------------------------------------------------------------
@pytest.mark.skipif(not (DATA / "h30hz0.csv.gz").exists(), reason="real recordings not present")
def test_real_recording_period_is_2151_samples() -> None:
    from gearfault.features.signals import read_recording

    rec = read_recording(DATA / "h30hz0.csv.gz", ["a1"])
    assert rec.channels == ("a1",)
    est = estimate_period(rec.channel("a1"), min_period=2 * 160)
    assert est.period == pytest.approx(2151.0, abs=3.0)


@pytest.mark.skipif(not (DATA / "h30hz20.csv.gz").exists(), reason="real recordings not present")
@pytest.mark.parametrize("name", ["h30hz20", "b30hz0"])
def test_a_recording_resampled_to_another_rate_keeps_its_revolution(name: str) -> None:
    """Resampled to 4/5 of its rate, the period is 4/5 as long. Read at integer lags, the
    autocorrelation's peak at the period (1721.35 samples) lost to 3 or 2 periods, which fall
    nearer whole samples, and the recording was judged in windows of 3 revolutions."""
    from scipy.signal import resample_poly

    from gearfault.features.signals import read_recording

    x = read_recording(DATA / f"{name}.csv.gz", ["a1"]).channel("a1")
    original = estimate_period(x, min_period=320).period
    resampled = estimate_period(resample_poly(x, 4, 5), min_period=320).period
    assert resampled == pytest.approx(0.8 * original, rel=2e-4)


def test_autocorrelation_peaks_are_read_between_samples() -> None:
    """A period of 10.37 samples: the band-limited autocorrelation is 1 at its multiples; the
    three integer lags around 10 periods read 0.982."""
    period = 10.37
    t = np.arange(20_000)
    x = np.cos(2 * np.pi * t / period) + 0.5 * np.cos(2 * np.pi * 3 * t / period)
    fine = speed._fine_autocorrelation(x, 200)
    np.testing.assert_allclose(speed._fine_heights(fine, [10 * period, 5 * period], 1.0), 1.0,
                               atol=2e-5)  # fmt: skip
    r = speed.autocorrelation(x)
    assert speed._parabolic_peak(r, 104)[1] < 0.99  # what the integer lags give
    np.testing.assert_allclose(fine[:: speed.ACF_UPSAMPLING][:201], r[:201], rtol=0, atol=1e-12)


def test_an_estimated_period_just_under_a_whole_number_keeps_that_grid():
    """335.99971 samples was the period estimated on a noise-free simulated signal of 336:
    floor() put its revolution on 335 points, and FM0 and the crest factor moved 1.1 %."""
    from gearfault.features import marks_from_period, time_synchronous_average

    n = 336 * 40
    wave = np.sin(np.arange(n) * 2 * np.pi / 336) + 0.3 * np.sin(
        np.arange(n) * 2 * np.pi * 21 / 336
    )
    avg = time_synchronous_average(wave, marks_from_period(n, 335.99971))
    assert avg.samples_per_revolution == 336
    np.testing.assert_allclose(avg.average, wave[:336], atol=2e-3)
    assert (
        time_synchronous_average(wave, marks_from_period(n, 335.99)).samples_per_revolution == 335
    )


def test_whole_revolutions_with_float_period_stay_inside_the_signal():
    # 3000 revolutions of a period that is 336 samples up to float rounding: the last mark
    # must not land past the end (it used to, by 3e-7 samples, and TSA refused it)
    from gearfault.features import marks_from_period, time_synchronous_average

    n = 336 * 3000
    x = np.sin(np.arange(n) * 2 * np.pi / 336)
    marks = marks_from_period(n, 336.0000000001)
    assert marks.positions[-1] <= n and marks.n_revolutions == 3000
    avg = time_synchronous_average(x, marks)
    assert (
        np.max(
            np.abs(avg.average - np.sin(np.arange(avg.average.size) * 2 * np.pi / avg.average.size))
        )
        < 1e-6
    )
