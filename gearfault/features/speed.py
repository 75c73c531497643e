"""Where each revolution starts: from a known speed, a tachometer channel, or the signal itself.

Everything synchronous (the time-synchronous average, order spectra) needs the sample position
of each revolution.  :class:`RevolutionMarks` holds them as fractional sample indices of
successive once-per-pulse events (``pulses_per_revolution`` per revolution), built by

- :func:`marks_from_speed`: a known constant shaft frequency [Hz] and sampling rate [Hz];
- :func:`marks_from_period`: a known (or estimated) period [samples] — the order domain, for
  recordings without a sampling rate;
- :func:`marks_from_tachometer`: threshold crossings of a tachometer channel (Schmitt trigger,
  sub-sample crossing times by linear interpolation);
- :func:`estimate_period`: the shaft period [samples] from the signal's autocorrelation, when
  neither speed nor tachometer is known; :func:`revolution_period` adds the tooth count, for
  signals whose revolution-locked part is too weak to show in the autocorrelation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from gearfault.features.checks import (
    MIN_REVOLUTIONS,
    as_signal,
    check_enough_revolutions,
    check_sampling_rate,
    check_shaft_frequency,
    check_teeth,
)
from gearfault.params import check_int, check_range

__all__ = [
    "MESH_MULTIPLE_TOLERANCE",
    "PeriodEstimate",
    "PulseDetector",
    "RevolutionMarks",
    "autocorrelation",
    "estimate_period",
    "marks_from_period",
    "marks_from_speed",
    "marks_from_tachometer",
    "revolution_period",
]


@dataclass(frozen=True)
class RevolutionMarks:
    """Sample positions of revolution pulses.

    Attributes
    ----------
    positions : ndarray, shape (n_pulses,)
        Fractional sample indices (0 = first sample) of successive pulses, strictly increasing
        [samples].
    pulses_per_revolution : int
        Pulses per shaft revolution (1 for a once-per-revolution key phasor).
    source : str
        ``"speed"``, ``"period"`` or ``"tachometer"``.
    """

    positions: NDArray[np.float64]
    pulses_per_revolution: int = 1
    source: str = "speed"

    def __post_init__(self) -> None:
        pos = np.asarray(self.positions, dtype=np.float64)
        if pos.ndim != 1 or pos.size < 2:
            raise ValueError(f"RevolutionMarks.positions needs ≥ 2 pulses, got shape {pos.shape}")
        if not np.all(np.isfinite(pos)) or np.any(np.diff(pos) <= 0):
            raise ValueError("RevolutionMarks.positions must be finite and strictly increasing")
        check_int("RevolutionMarks", "pulses_per_revolution", self.pulses_per_revolution, 1, 10000)
        object.__setattr__(self, "positions", pos)

    @property
    def n_revolutions(self) -> int:
        """Whole revolutions between the first and the last pulse."""
        return (self.positions.size - 1) // self.pulses_per_revolution

    @property
    def revolution_starts(self) -> NDArray[np.float64]:
        """Sample positions where whole revolutions start (and where the last one ends)."""
        return self.positions[:: self.pulses_per_revolution][: self.n_revolutions + 1]

    @property
    def mean_period(self) -> float:
        """Mean revolution period [samples]."""
        starts = self.revolution_starts
        return float((starts[-1] - starts[0]) / (starts.size - 1))


def marks_from_period(
    n_samples: int,
    period_samples: float,
    *,
    start: float = 0.0,
    min_revolutions: int = MIN_REVOLUTIONS,
) -> RevolutionMarks:
    """Revolutions of a constant period [samples], starting at sample ``start``.

    Only whole revolutions are marked: the last mark (the end of the last revolution) is at
    most ``n_samples``, so every sample *inside* a revolution exists.

    Raises
    ------
    ValueError
        A period below 4 samples or non-finite, or fewer than ``min_revolutions`` revolutions.
    """
    n = check_int("", "n_samples", n_samples, 1)
    period = check_range("", "period_samples", period_samples, 4.0, float(n), unit="samples")
    s0 = check_range("", "start", start, 0.0, float(n - 1), unit="samples")
    revs = math.floor((n - s0) / period + 1e-9)
    if revs < min_revolutions:
        raise ValueError(
            f"signal has {n} samples, fewer than {min_revolutions} revolutions of {period:.6g} "
            f"samples from sample {s0:g} ({math.ceil(s0 + min_revolutions * period)} needed)"
        )
    positions = s0 + period * np.arange(revs + 1, dtype=np.float64)
    # ``revs`` allows 1e-9 revolutions of rounding; keep the last mark inside the signal too
    positions[-1] = min(positions[-1], float(n))
    return RevolutionMarks(positions, 1, "period")


def marks_from_speed(
    n_samples: int,
    fs: float,
    shaft_frequency: float,
    *,
    start: float = 0.0,
    min_revolutions: int = MIN_REVOLUTIONS,
) -> RevolutionMarks:
    """Revolutions of a constant shaft frequency ``shaft_frequency`` [Hz] sampled at ``fs`` [Hz].

    ``start`` is the sample position of the first revolution start (a phase reference)
    [samples].
    """
    fs = check_sampling_rate(fs)
    f_r = check_shaft_frequency(shaft_frequency, fs)
    marks = marks_from_period(n_samples, fs / f_r, start=start, min_revolutions=min_revolutions)
    return RevolutionMarks(marks.positions, 1, "speed")


class PulseDetector:
    """Streaming Schmitt-trigger pulse detector for a tachometer channel.

    Feed consecutive blocks of the channel with :meth:`feed`; it returns the fractional sample
    positions (counted from the first sample ever fed) of the pulses completed in that block.
    A pulse is the last upward crossing of ``threshold`` before the signal exceeds
    ``threshold + band`` having been below ``threshold − band``; its position is interpolated
    linearly between the two samples straddling ``threshold``.  Blocks may split a pulse
    anywhere: the state carries over.

    Parameters
    ----------
    threshold : float
        Trigger level [unit of the channel].
    band : float
        Hysteresis half-width [unit of the channel], ≥ 0.
    """

    def __init__(self, threshold: float, band: float) -> None:
        self.threshold = check_range("PulseDetector", "threshold", threshold)
        self.band = check_range("PulseDetector", "band", band, 0.0)
        self._state = 0
        self._offset = 0
        self._last_sample: float | None = None
        self._last_cross = float("nan")

    @classmethod
    def for_range(
        cls, lo: float, hi: float, *, threshold: float | None = None, hysteresis: float = 0.1
    ) -> PulseDetector:
        """A detector for a channel spanning ``[lo, hi]`` [unit of the channel]: default
        threshold [unit of the channel] mid-range, band ``hysteresis · (hi − lo)``
        (``hysteresis`` a fraction of the span [dimensionless])."""
        hys = check_range("", "hysteresis", hysteresis, 0.0, 0.5, hi_open=True)
        thr = (
            0.5 * (lo + hi)
            if threshold is None
            else check_range("", "threshold", threshold, lo, hi)
        )
        return cls(thr, hys * (hi - lo))

    def feed(self, block: ArrayLike) -> NDArray[np.float64]:
        """Pulse positions [samples, from the first sample fed] completed in ``block``."""
        x = np.asarray(block, dtype=np.float64).ravel()
        if x.size == 0:
            return np.empty(0)
        thr, band = self.threshold, self.band
        if self._last_sample is None:
            ext, base = x, self._offset
        else:
            ext, base = np.concatenate(([self._last_sample], x)), self._offset - 1
        # upward crossings of the threshold, with fractional positions
        j = np.flatnonzero((ext[:-1] <= thr) & (ext[1:] > thr))
        cross = base + j + (thr - ext[j]) / (ext[j + 1] - ext[j])
        cross_idx = j + 1  # index in ext of the first sample above the threshold
        # Schmitt states, forward-filled from the carried state
        raw = np.where(ext > thr + band, 1, np.where(ext < thr - band, -1, 0))
        idx = np.arange(ext.size)
        filled = np.maximum.accumulate(np.where(raw != 0, idx, -1))
        st = np.where(filled >= 0, raw[np.maximum(filled, 0)], self._state)
        prev = np.concatenate(([self._state], st[:-1]))
        edges = np.flatnonzero((st == 1) & (prev == -1))
        if self._last_sample is not None:
            edges = edges[edges >= 1]  # the carried sample's edge was handled last time
        k = np.searchsorted(cross_idx, edges, side="right") - 1
        if cross.size:
            pos = np.where(k >= 0, cross[np.maximum(k, 0)], self._last_cross)
        else:
            pos = np.full(edges.size, self._last_cross)
        if cross.size:
            self._last_cross = float(cross[-1])
        self._state = int(st[-1])
        self._last_sample = float(x[-1])
        self._offset += x.size
        return pos[np.isfinite(pos)]


def marks_from_tachometer(
    tach: ArrayLike,
    *,
    pulses_per_revolution: int = 1,
    threshold: float | None = None,
    hysteresis: float = 0.1,
    min_revolutions: int = MIN_REVOLUTIONS,
) -> RevolutionMarks:
    """Revolution pulses from a tachometer (key phasor) channel.

    A pulse is a rising crossing of ``threshold`` (a Schmitt trigger: the signal must first
    fall below ``threshold − hysteresis·range`` and then rise above ``threshold +
    hysteresis·range``), timed to a fraction of a sample by linear interpolation between the
    two samples that straddle ``threshold``.

    Parameters
    ----------
    tach : array_like, shape (n,)
        Tachometer samples [any unit].
    pulses_per_revolution : int
        Pulses per shaft revolution.
    threshold : float, optional
        Trigger level [unit of ``tach``]; default the mid-range ``(min + max)/2``.
    hysteresis : float
        Half-width of the trigger band as a fraction of ``max − min``, in [0, 0.5).
    min_revolutions : int
        Fewest whole revolutions accepted.

    Raises
    ------
    ValueError
        Constant or non-finite channel, fewer than ``min_revolutions`` revolutions of pulses,
        or pulse intervals that jump by more than 50 % from one to the next (missed or extra
        pulses).
    """
    x = as_signal(tach, "tachometer")
    ppr = check_int("", "pulses_per_revolution", pulses_per_revolution, 1, 10000)
    lo, hi = float(x.min()), float(x.max())
    detector = PulseDetector.for_range(lo, hi, threshold=threshold, hysteresis=hysteresis)
    positions = detector.feed(x)
    thr = detector.threshold
    needed = min_revolutions * ppr + 1
    if positions.size < needed:
        raise ValueError(
            f"tachometer has {positions.size} pulse(s), fewer than the {needed} needed for "
            f"{min_revolutions} revolutions at {ppr} pulse(s) per revolution (threshold {thr:g})"
        )
    gaps = np.diff(positions)
    jumps = np.abs(gaps[1:] / gaps[:-1] - 1.0)
    if jumps.size and float(jumps.max()) > 0.5:
        k = int(np.argmax(jumps))
        raise ValueError(
            f"tachometer pulse interval jumps from {gaps[k]:.4g} to {gaps[k + 1]:.4g} samples "
            f"near sample {positions[k + 1]:.0f}: a missed or extra pulse (check threshold "
            f"{thr:g} and pulses_per_revolution)"
        )
    return RevolutionMarks(positions, ppr, "tachometer")


# --------------------------------------------------------------------------------------------
# period estimation (order domain)
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class PeriodEstimate:
    """A shaft period estimated from the signal.

    Attributes
    ----------
    period : float
        Period [samples].
    correlation : float
        Normalized autocorrelation at the period lag (1 = exact repetition).
    multiples_used : int
        Number of autocorrelation peaks (at 1, 2, … periods) fitted for sub-sample precision.
    coarse_lag : int
        The integer lag first selected.
    mesh_period : float
        ``nan``, or the mesh period [samples] the revolution was built from (``teeth`` mesh
        periods, :func:`revolution_period`) when the signal repeats as well one mesh period
        off its best revolution lag.
    """

    period: float
    correlation: float
    multiples_used: int
    coarse_lag: int
    mesh_period: float = float("nan")


def autocorrelation(x: ArrayLike, max_lag: int | None = None) -> NDArray[np.float64]:
    """Unbiased, normalized autocorrelation ``r[τ]`` for ``τ = 0 … max_lag`` (``r[0] = 1``).

    ``r[τ] = (1/(n−τ)) Σ x̃ₙ x̃ₙ₊τ / ((1/n) Σ x̃ₙ²)`` with ``x̃`` the mean-removed signal,
    computed by FFT (zero-padded, so not circular).  A 2-D input (samples × channels) gives the
    mean of the channels' normalized autocorrelations.

    Parameters
    ----------
    x : array_like, shape (n,) or (n, channels)
        The signal [any unit].
    max_lag : int, optional
        Largest lag [samples]; default n − 1.

    Returns
    -------
    ndarray, shape (max_lag + 1,)
        ``r[τ]`` [dimensionless].
    """
    arr = as_signal(x, "signal", allow_2d=True)
    arr2 = arr.reshape(arr.shape[0], -1)
    n = arr2.shape[0]
    lag_max = n - 1 if max_lag is None else check_int("", "max_lag", max_lag, 0, n - 1)
    nfft = 1 << math.ceil(math.log2(2 * n))
    xc = arr2 - arr2.mean(axis=0)
    spec = np.fft.rfft(xc, nfft, axis=0)
    acf = np.fft.irfft(np.abs(spec) ** 2, nfft, axis=0)[: lag_max + 1]
    acf = acf / (n - np.arange(lag_max + 1))[:, None]
    acf = acf / acf[0]
    return np.asarray(acf.mean(axis=1), dtype=np.float64)


def _parabolic_peak(r: NDArray[np.float64], i: int) -> tuple[float, float]:
    if i <= 0 or i >= r.size - 1:
        return float(i), float(r[i])
    a, b, c = r[i - 1], r[i], r[i + 1]
    den = a - 2 * b + c
    if den >= 0:
        return float(i), float(b)
    d = 0.5 * (a - c) / den
    return i + d, float(b - 0.25 * (a - c) * d)


ACF_UPSAMPLING = 8
"""Lags per sample at which peak heights of the autocorrelation are read (band-limited
interpolation by a zero-padded inverse FFT of the power spectrum)."""


def _fine_autocorrelation(arr: NDArray[np.float64], max_lag: int) -> NDArray[np.float64]:
    """:func:`autocorrelation` at lags ``j / ACF_UPSAMPLING`` for ``j = 0 … U·max_lag + U``.

    A peak of the autocorrelation is as sharp as the signal's fastest components: with a
    mesh line of ~10 samples per period, the three integer lags around a revolution lag that
    is no whole number of samples can miss its top by 20 % (measured on a SpectraQuest
    recording resampled to 0.8 of its rate: 0.391 read from the integer lags for 0.474), and a
    multiple that happens to fall on a whole sample then wins.  The autocorrelation of a
    sampled band-limited signal is itself band-limited, so zero-padding its spectrum reads it
    exactly between samples.
    """
    u = ACF_UPSAMPLING
    arr2 = arr.reshape(arr.shape[0], -1)
    n = arr2.shape[0]
    nfft = 1 << math.ceil(math.log2(2 * n))
    keep = min(u * (max_lag + 1) + 1, u * n)
    lags = np.arange(keep) / u
    total = np.zeros(keep)
    for channel in arr2.T:  # one channel at a time: the upsampled transform is u × nfft long
        centred = channel - channel.mean()
        power = np.abs(np.fft.rfft(centred, nfft)) ** 2
        power[-1] *= 0.5  # the Nyquist bin is shared by ± nfft/2 once it is an inner bin
        acf = np.fft.irfft(power, u * nfft)[:keep] / (n - lags)
        total += acf / acf[0]
    return np.asarray(total / arr2.shape[1], dtype=np.float64)


def _fine_heights(fine: NDArray[np.float64], lags: ArrayLike, half: float) -> NDArray[np.float64]:
    """Highest band-limited autocorrelation within ``half`` samples of each of ``lags``
    (parabolic between the fine lags; the window's edge value when it holds no peak)."""
    u = ACF_UPSAMPLING
    centre = np.rint(np.asarray(lags, dtype=np.float64) * u).astype(np.int64)
    width = max(1, math.ceil(half * u))
    idx = np.clip(centre[:, None] + np.arange(-width, width + 1), 1, fine.size - 2)
    best = idx[np.arange(idx.shape[0]), np.argmax(fine[idx], axis=1)]
    a, b, c = fine[best - 1], fine[best], fine[best + 1]
    den = a - 2 * b + c
    top = (den < 0) & (b >= a) & (b >= c)
    safe = np.where(top, den, -1.0)
    heights: NDArray[np.float64] = np.where(top, b - 0.125 * (a - c) ** 2 / safe, b)
    return heights


class _Correlations:
    """The autocorrelations of one signal, each transform done once: at whole lags, and
    band-limited between them (:func:`revolution_period` estimates two periods and compares
    two peaks on the same signal)."""

    def __init__(self, arr: NDArray[np.float64]) -> None:
        self.arr = arr
        self._whole: NDArray[np.float64] | None = None
        self._fine: NDArray[np.float64] | None = None
        self._fine_lag = -1

    @property
    def whole(self) -> NDArray[np.float64]:
        """:func:`autocorrelation` at every lag."""
        if self._whole is None:
            self._whole = autocorrelation(self.arr)
        return self._whole

    def fine(self, max_lag: int) -> NDArray[np.float64]:
        """:func:`_fine_autocorrelation` up to ``max_lag`` (a slice of the longest one asked)."""
        if max_lag > self._fine_lag:
            self._fine, self._fine_lag = _fine_autocorrelation(self.arr, max_lag), max_lag
        assert self._fine is not None
        keep = min(ACF_UPSAMPLING * (max_lag + 1) + 1, ACF_UPSAMPLING * self.arr.shape[0])
        return self._fine[:keep]


def estimate_period(
    x: ArrayLike,
    *,
    min_period: float | None = None,
    max_period: float | None = None,
    tolerance: float = 0.02,
    min_revolutions: int = MIN_REVOLUTIONS,
) -> PeriodEstimate:
    """Estimate the repetition period [samples] of a (cyclostationary) machine signal.

    Method: the unbiased autocorrelation :func:`autocorrelation` is searched for local peaks
    at lags in ``[min_period, max_period]``.  The *fundamental* is the shortest-lag peak whose
    biased correlation ``r(τ)(1 − τ/n)`` is within ``tolerance`` (relative) of the highest —
    a periodic signal correlates as well at 2P, 3P, … as at P, and the bias factor keeps the
    noisier long lags from winning — then the highest unbiased peak within a factor 1.5 of
    that lag (tolerance and bias would otherwise admit a neighbour a few mesh periods short).
    The period is then refined to a fraction of a sample by fitting a line through the origin
    to the parabolically interpolated peaks at 1·P, 2·P, … (up to half the record), which
    divides the error of one peak by about the number of peaks.

    Parameters
    ----------
    x : array_like, shape (n,) or (n, channels)
        The signal [any unit]; several channels are combined by averaging their correlations.
    min_period, max_period : float, optional
        Search range [samples]; default 4 samples to ``n / min_revolutions``.  A signal whose
        revolution-locked part (other than the mesh harmonics) carries less than
        ``tolerance`` of its power correlates almost as well at a few mesh periods as at a
        revolution: then bracket the expected period, e.g. ``min_period = 0.75 P_guess``.
    tolerance : float
        Relative drop from the highest peak still counted as "as high", in (0, 1).
    min_revolutions : int
        The record must hold this many periods.

    Raises
    ------
    ValueError
        Bad ranges, a record too short, or no lag with correlation above 0.05 (nothing repeats).
    """
    arr = as_signal(x, "signal", allow_2d=True)
    return _estimate_period(
        _Correlations(arr),
        min_period=min_period,
        max_period=max_period,
        tolerance=tolerance,
        min_revolutions=min_revolutions,
    )


def _estimate_period(
    correlations: _Correlations,
    *,
    min_period: float | None,
    max_period: float | None,
    tolerance: float,
    min_revolutions: int,
) -> PeriodEstimate:
    """:func:`estimate_period` on the autocorrelations of a checked signal."""
    n = correlations.arr.shape[0]
    tol = check_range("", "tolerance", tolerance, 0.0, 1.0, lo_open=True, hi_open=True)
    mrev = check_int("", "min_revolutions", min_revolutions, 1)
    lo = (
        4.0
        if min_period is None
        else check_range("", "min_period", min_period, 2.0, unit="samples")
    )
    hi_default = n / mrev
    hi = (
        hi_default
        if max_period is None
        else check_range("", "max_period", max_period, lo, unit="samples", lo_open=True)
    )
    if hi > hi_default:
        raise ValueError(
            f"max_period = {hi:g} samples leaves fewer than {mrev} periods in {n} samples; "
            f"allowed up to {hi_default:g}"
        )
    if hi < lo + 2:
        raise ValueError(
            f"signal of {n} samples is too short to search periods in [{lo:g}, {hi:g}] samples "
            f"with {mrev} revolutions"
        )
    r = correlations.whole
    ilo, ihi = math.ceil(lo), math.floor(hi)
    seg = r[ilo - 1 : ihi + 2]
    is_peak = (seg[1:-1] > seg[:-2]) & (seg[1:-1] >= seg[2:])
    lags = np.flatnonzero(is_peak) + ilo
    if lags.size == 0 or float(r[lags].max()) < 0.05:
        best = float(r[lags].max()) if lags.size else float("nan")
        raise ValueError(
            f"no repetition found: the autocorrelation peaks at {best:.3g} (< 0.05) for lags in "
            f"[{lo:g}, {hi:g}] samples; give the speed or a tachometer channel"
        )
    # peak heights between integer lags, read from the band-limited autocorrelation: a period
    # that is not a whole number of samples would otherwise lose to a multiple that happens to
    # be (see _fine_autocorrelation)
    height = _fine_heights(correlations.fine(ihi + 1), lags, 1.0)
    # select on the biased correlation r·(1 − τ/n): a multiple k·P is no better than P
    # there, while the noise of the unbiased estimate at long lags cannot promote it
    biased = height * (1.0 - lags / n)
    top = float(biased.max())
    first = int(np.flatnonzero(biased >= (1.0 - tol) * top)[0])
    # the bias and the tolerance also admit a shorter neighbour of the true peak (a few mesh
    # periods short of it when the mesh dominates): take the best unbiased peak within a
    # factor 1.5 of the choice (which excludes its multiples and submultiples)
    sel = np.flatnonzero((lags >= lags[first] / 1.5) & (lags <= 1.5 * lags[first]))
    coarse = int(lags[sel[np.argmax(height[sel])]])
    period, sampled = _parabolic_peak(r, coarse)  # (the multiples below fade against it)
    corr = float(height[sel].max())
    # least squares of l_k = k·P through the origin: P = Σ k l_k / Σ k², kept as running sums
    # (a short period fits thousands of multiples)
    sum_kl, sum_kk = period, 1.0
    used = 1
    k = 2
    while k * period <= n / 2:
        guess = k * period
        half = max(2, math.ceil(0.02 * period))
        a, b = round(guess) - half, round(guess) + half
        if a < 1 or b >= r.size - 1:
            break
        i = a + int(np.argmax(r[a : b + 1]))
        if r[i] < 0.5 * sampled or i in (a, b):  # faded, or no peak near k·P (the window's edge)
            break
        pos, _ = _parabolic_peak(r, i)
        sum_kl += k * pos
        sum_kk += float(k * k)
        used += 1
        period = sum_kl / sum_kk
        k += 1
    check_enough_revolutions(n, period, mrev)
    return PeriodEstimate(float(period), float(corr), used, coarse)


MESH_MULTIPLE_TOLERANCE = 0.1
"""How close [mesh periods] the best lag must be to a whole number of mesh periods for
:func:`revolution_period` to take it for one of the mesh-periodic lags rather than a
revolution."""


def revolution_period(
    x: ArrayLike,
    teeth: int,
    *,
    min_period: float | None = None,
    max_period: float | None = None,
    tolerance: float = 0.02,
    min_revolutions: int = MIN_REVOLUTIONS,
) -> PeriodEstimate:
    """Estimate the revolution period [samples] of a gear signal, knowing the tooth count.

    :func:`estimate_period` finds the best repetition lag P in ``[min_period, max_period]``.
    A revolution of a shaft whose gear has ``teeth`` teeth holds ``teeth`` mesh periods, but
    when the revolution-locked part of the signal is weak (a simulated gear without run-out,
    a small crack under a strong mesh tone: the demo's 3 mm crack changes the autocorrelation
    at 672 against 640 samples by 1e-5) every whole number of mesh periods correlates about
    as well, and P is one of them.  So the mesh period P_m is estimated too
    (:func:`estimate_period` over ``[min_period, max_period] / teeth``), and the revolution
    is ``teeth · P_m`` when P is itself a whole number of mesh periods (within
    :data:`MESH_MULTIPLE_TOLERANCE`), ``teeth · P_m`` lies in the search range and it
    correlates within ``tolerance`` as well as P; otherwise P.  A revolution that is no whole
    number of the signal's shortest period stays P: the SpectraQuest recordings, whose
    shortest period is a line of order ≈ 210–220 (P/P_m = 219.7 on b30hz80), not their
    160-order mesh.

    Parameters
    ----------
    x : array_like, shape (n,) or (n, channels)
        The signal [any unit].
    teeth : int
        Teeth of the gear on the shaft whose revolution is wanted (mesh periods per
        revolution), in [1, 10000].
    min_period, max_period : float, optional
        Search range of the revolution [samples], as for :func:`estimate_period`.
    tolerance : float
        Relative drop from the highest correlation still counted as "as high", in (0, 1).
    min_revolutions : int
        The record must hold this many revolutions.

    Returns
    -------
    PeriodEstimate
        With ``mesh_period`` set when the revolution is ``teeth`` mesh periods.

    Raises
    ------
    ValueError
        As :func:`estimate_period`.
    """
    z = check_teeth(teeth)
    correlations = _Correlations(as_signal(x, "signal", allow_2d=True))
    est = _estimate_period(
        correlations,
        min_period=min_period,
        max_period=max_period,
        tolerance=tolerance,
        min_revolutions=min_revolutions,
    )
    if z < 2:
        return est
    n = correlations.arr.shape[0]
    lo = 4.0 if min_period is None else float(min_period)
    hi = n / min_revolutions if max_period is None else float(max_period)
    try:
        mesh = _estimate_period(
            correlations,
            min_period=max(2.0, lo / z),
            max_period=hi / z,
            tolerance=tolerance,
            min_revolutions=min_revolutions * z,
        )
    except ValueError:  # no mesh-period repetition in range: nothing to compare
        return est
    period = z * mesh.period
    multiple = est.period / mesh.period
    if (
        not lo <= period <= hi
        or abs(period - est.period) <= 0.5
        or abs(multiple - round(multiple)) > MESH_MULTIPLE_TOLERANCE
    ):  # out of range, already the revolution, or a best lag that is no whole mesh multiple
        return est
    fine = correlations.fine(math.ceil(max(period, est.period)) + 2)
    half = max(1, math.ceil(0.25 * mesh.period))
    corr, best = _fine_heights(fine, [period, est.period], half)
    if not corr >= (1.0 - tolerance) * best:
        return est
    return PeriodEstimate(
        float(period), float(corr), mesh.multiples_used, round(period), mesh.period
    )
