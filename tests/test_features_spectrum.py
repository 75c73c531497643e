"""Amplitude spectrum, Welch PSD and order spectra against known line amplitudes and Parseval."""

from __future__ import annotations

import re

import numpy as np
import pytest

from gearfault.features.spectrum import (
    amplitude_spectrum,
    line_amplitude,
    order_spectrum,
    tsa_order_spectrum,
    welch_psd,
)
from gearfault.features.speed import marks_from_speed, marks_from_tachometer

FS = 8192.0


@pytest.mark.parametrize("window", ["boxcar", "hann", "hamming", "blackmanharris", "flattop"])
def test_amplitude_at_bin_centre_is_exact(window: str) -> None:
    n = 8192
    t = np.arange(n) / FS
    x = 0.3 + 2.0 * np.cos(2 * np.pi * 500 * t + 0.4) + 0.5 * np.sin(2 * np.pi * 1234 * t)
    spec = amplitude_spectrum(x, FS, window=window)
    assert spec.resolution == pytest.approx(1.0)
    assert line_amplitude(spec, 500.0, 0.0) == pytest.approx(2.0, rel=1e-9)
    assert line_amplitude(spec, 1234.0, 0.0) == pytest.approx(0.5, rel=1e-9)


def test_flattop_between_bins() -> None:
    n = 8192
    t = np.arange(n) / FS
    for f in (500.5, 777.25, 1001.7):
        x = 1.5 * np.cos(2 * np.pi * f * t)
        spec = amplitude_spectrum(x, FS, window="flattop")
        assert line_amplitude(spec, f) == pytest.approx(1.5, rel=1.5e-3)  # ≤ 0.01 dB
        hann = amplitude_spectrum(x, FS, window="hann")
        if f == 500.5:  # Hann's scalloping loss at half a bin: 1.42 dB → factor 0.849
            assert line_amplitude(hann, f, 0.5) == pytest.approx(1.5 * 0.8488, rel=2e-3)


def test_welch_psd_integrates_to_variance() -> None:
    rng = np.random.default_rng(5)
    n = 1 << 17
    t = np.arange(n) / FS
    x = 0.8 * rng.standard_normal(n) + 1.2 * np.cos(2 * np.pi * 300.0 * t)
    psd = welch_psd(x, FS, segment_length=2048)
    variance = 0.8**2 + 1.2**2 / 2
    assert np.sum(psd.values) * psd.resolution == pytest.approx(variance, rel=0.02)
    # white-noise floor: one-sided density σ² / (fs/2)
    floor = np.median(psd.values[(psd.frequencies > 1000) & (psd.frequencies < 3000)])
    assert floor == pytest.approx(0.8**2 / (FS / 2), rel=0.05)


def test_order_spectrum_with_varying_speed_keeps_lines_sharp() -> None:
    n = 60_000
    t = np.arange(n) / FS
    phase = 30.0 * t + 4.0 * t**2  # revolutions; speed 30 → 88.6 rev/s
    x = np.cos(2 * np.pi * 21 * phase) + 0.25 * np.cos(2 * np.pi * 20 * phase)
    marks = marks_from_tachometer(np.sin(2 * np.pi * phase))
    spec = order_spectrum(x, marks, samples_per_revolution=128)
    assert spec.resolution == pytest.approx(1.0 / marks.n_revolutions)
    assert line_amplitude(spec, 21.0, 0.0) == pytest.approx(1.0, rel=0.01)
    assert line_amplitude(spec, 20.0, 0.0) == pytest.approx(0.25, rel=0.02)
    # the plain spectrum smears the mesh line over the speed range
    plain = amplitude_spectrum(x, FS)
    assert plain.values.max() < 0.3


def test_tsa_order_spectrum_bins_are_orders() -> None:
    ns = 512
    th = 2 * np.pi * np.arange(ns) / ns
    spec = tsa_order_spectrum(0.7 * np.cos(21 * th) + 0.1 * np.cos(3 * th + 1))
    assert spec.frequencies[21] == 21.0
    assert spec.values[21] == pytest.approx(0.7, rel=1e-12)
    assert spec.values[3] == pytest.approx(0.1, rel=1e-12)


def test_spectrum_errors() -> None:
    with pytest.raises(
        ValueError,
        match=re.escape(
            "window = 'kaiser' is not allowed; choose one of ('boxcar', 'hann', 'hamming', "
            "'blackmanharris', 'flattop')"
        ),
    ):
        amplitude_spectrum(np.arange(10.0), 100.0, window="kaiser")
    with pytest.raises(
        ValueError, match=re.escape("fs = 0 Hz is out of range; allowed (0, 1e+09] Hz")
    ):
        welch_psd(np.arange(10.0), 0.0)
    with pytest.raises(
        ValueError, match=re.escape("segment_length = 100 is out of range; allowed [8, 10]")
    ):
        welch_psd(np.arange(10.0), 10.0, segment_length=100)
    with pytest.raises(
        ValueError,
        match=re.escape(
            "signal has 100 samples, fewer than 3 revolutions of 40 samples from sample 0 "
            "(120 needed)"
        ),
    ):
        marks_from_speed(100, 1000.0, 25.0)
