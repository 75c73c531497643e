"""Spectra: amplitude spectrum, Welch PSD, order spectra, and reading line amplitudes off them.

Conventions
-----------
- :func:`amplitude_spectrum` is one-sided and reads **peak amplitudes**: a sinusoid
  ``A cos(2π f t)`` at a bin centre shows ``A`` at ``f`` whatever the window (the window's
  coherent gain is divided out).  Use ``window="flattop"`` when a line may fall between bins
  (scalloping loss at most 0.01 dB, 0.12 %), ``"boxcar"`` when the record holds a whole number of
  periods of every line (exact, no leakage), ``"hann"`` otherwise.
- :func:`welch_psd` is ``scipy.signal.welch`` with density scaling [unit²/Hz]; its integral
  over frequency is the signal's variance.
- Order spectra have orders (cycles per shaft revolution) on the frequency axis.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from gearfault.features.checks import as_signal, check_sampling_rate
from gearfault.features.speed import RevolutionMarks
from gearfault.params import check_choice, check_int, check_range

__all__ = [
    "Spectrum",
    "amplitude_spectrum",
    "line_amplitude",
    "order_spectrum",
    "tsa_order_spectrum",
    "welch_psd",
]

_WINDOWS = ("boxcar", "hann", "hamming", "blackmanharris", "flattop")


@dataclass(frozen=True)
class Spectrum:
    """A one-sided spectrum.

    Attributes
    ----------
    frequencies : ndarray
        Bin centres [Hz], or [orders] for an order spectrum.
    values : ndarray
        Peak amplitudes [unit of the signal] (amplitude spectra) or power spectral density
        [unit²/Hz] (PSD), per :attr:`kind`.
    kind : str
        ``"amplitude"``, ``"psd"`` or ``"order amplitude"``.
    resolution : float
        Bin spacing [Hz] or [orders].
    """

    frequencies: NDArray[np.float64]
    values: NDArray[np.float64]
    kind: str
    resolution: float


def _window(name: str, n: int) -> NDArray[np.float64]:
    from scipy.signal import get_window

    check_choice("", "window", name, _WINDOWS)
    return np.asarray(get_window(name, n, fftbins=True), dtype=np.float64)


def amplitude_spectrum(
    x: ArrayLike, fs: float, *, window: str = "hann", remove_mean: bool = True
) -> Spectrum:
    """One-sided peak-amplitude spectrum of ``x`` sampled at ``fs`` [Hz].

    ``A_k = 2 |Σ wₙ xₙ e^{−2πi k n/N}| / Σ wₙ`` (not doubled at DC and at the Nyquist bin).

    Parameters
    ----------
    x : array_like, shape (n,)
        Samples [any unit].
    fs : float
        Sampling rate [Hz] (for an order spectrum: samples per revolution).
    window : str
        ``"boxcar"``, ``"hann"``, ``"hamming"``, ``"blackmanharris"`` or ``"flattop"``.
    remove_mean : bool
        Subtract the mean first (keeps the DC bin from leaking through the window).
    """
    sig = as_signal(x, "signal")
    rate = check_sampling_rate(fs)
    n = sig.size
    w = _window(window, n)
    data = sig - sig.mean() if remove_mean else sig
    spec = np.abs(np.fft.rfft(data * w)) * (2.0 / w.sum())
    spec[0] *= 0.5
    if n % 2 == 0:
        spec[-1] *= 0.5
    freqs = np.asarray(np.fft.rfftfreq(n, 1.0 / rate), dtype=np.float64)
    return Spectrum(freqs, spec, "amplitude", rate / n)


def welch_psd(
    x: ArrayLike,
    fs: float,
    *,
    segment_length: int | None = None,
    overlap: float = 0.5,
    window: str = "hann",
) -> Spectrum:
    """Welch power spectral density [unit²/Hz] (``scipy.signal.welch``, one-sided, density).

    Parameters
    ----------
    x : array_like, shape (n,)
        Samples [any unit].
    fs : float
        Sampling rate [Hz].
    segment_length : int, optional
        Samples per segment; default ``min(n, 4096)``.
    overlap : float
        Fraction of a segment shared with the next, in [0, 1).
    window : str
        Window name (see :func:`amplitude_spectrum`).
    """
    from scipy.signal import welch

    sig = as_signal(x, "signal")
    rate = check_sampling_rate(fs)
    nper = (
        min(sig.size, 4096)
        if segment_length is None
        else check_int("", "segment_length", segment_length, 8, sig.size)
    )
    ov = check_range("", "overlap", overlap, 0.0, 1.0, hi_open=True)
    check_choice("", "window", window, _WINDOWS)
    f, p = welch(
        sig,
        fs=rate,
        window=window,
        nperseg=nper,
        noverlap=round(ov * nper),
        detrend="constant",
        scaling="density",
    )
    return Spectrum(np.asarray(f), np.asarray(p), "psd", rate / nper)


def order_spectrum(
    x: ArrayLike,
    marks: RevolutionMarks,
    *,
    samples_per_revolution: int | None = None,
    window: str = "hann",
) -> Spectrum:
    """Amplitude spectrum [unit of ``x``] against shaft order [orders] of the angularly
    resampled signal ``x`` [any unit].

    The signal is resampled at uniform shaft angles over every whole revolution of ``marks``
    (:func:`gearfault.features.tsa.angular_resample`), so the order resolution is
    1/``marks.n_revolutions`` and speed variations do not smear the lines.
    """
    from gearfault.features.tsa import angular_resample

    revs = angular_resample(x, marks, samples_per_revolution)
    spec = amplitude_spectrum(revs.ravel(), float(revs.shape[1]), window=window)
    return Spectrum(spec.frequencies, spec.values, "order amplitude", spec.resolution)


def tsa_order_spectrum(average: ArrayLike) -> Spectrum:
    """Amplitude spectrum [unit of ``average``] of one averaged revolution [any unit]: bin k is
    shaft order k, exactly.

    No window is needed: every component of a synchronous average completes a whole number of
    cycles per revolution.
    """
    avg = as_signal(average, "tsa")
    spec = amplitude_spectrum(avg, float(avg.size), window="boxcar")
    return Spectrum(
        np.arange(spec.values.size, dtype=np.float64), spec.values, "order amplitude", 1.0
    )


def line_amplitude(spectrum: Spectrum, frequency: float, search: float | None = None) -> float:
    """Largest value of ``spectrum`` within ``frequency ± search``.

    Parameters
    ----------
    spectrum : Spectrum
        An amplitude (or order) spectrum.
    frequency : float
        Where the line is expected [Hz or orders, as the spectrum].
    search : float, optional
        Half-width of the search [same unit]; default one bin.
    """
    f = spectrum.frequencies
    top = float(f[-1])
    freq = check_range("", "frequency", frequency, 0.0, top, unit="Hz or orders")
    half = spectrum.resolution if search is None else check_range("", "search", search, 0.0)
    sel = np.flatnonzero(np.abs(f - freq) <= half + 1e-12 * max(1.0, top))
    if sel.size == 0:
        sel = np.array([int(np.argmin(np.abs(f - freq)))])
    return float(spectrum.values[sel].max())
