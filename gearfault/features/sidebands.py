"""Mesh-harmonic and sideband amplitudes, and the sideband condition indicators.

A fault on one tooth of the averaged shaft's gear modulates the mesh vibration once per
revolution, which puts lines at ``n·f_m ± m·f_r`` (mesh harmonic n, sideband m).  On a
synchronous average these are exact shaft orders ``n·z ± m·Δ`` (``Δ`` = 1 when the fault is on
the averaged shaft), read without leakage from the DFT of the averaged revolution.  For a raw
signal in Hz, :func:`spectral_line_amplitudes` reads the same lines off an amplitude spectrum.

Closed forms the tests hold these to (carrier amplitude A, modulation at order Δ):

- amplitude modulation ``A (1 + μ cos Δθ) cos zθ``: carrier A, sidebands ``±1`` each A·μ/2;
- frequency (phase) modulation ``A cos(zθ + β sin Δθ)``: line ``±m`` has amplitude
  ``A |J_m(β)|`` (Bessel function of the first kind).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from gearfault.features.checks import (
    as_signal,
    check_mesh_below_nyquist,
    check_sampling_rate,
    check_shaft_frequency,
    check_teeth,
)
from gearfault.features.spectrum import amplitude_spectrum, line_amplitude
from gearfault.features.tsa import SynchronousAverage
from gearfault.params import check_int

__all__ = [
    "order_amplitudes",
    "sideband_amplitudes",
    "sideband_energy_ratio",
    "sideband_index",
    "sideband_level_factor",
    "spectral_line_amplitudes",
]


def _avg(tsa: SynchronousAverage | ArrayLike) -> NDArray[np.float64]:
    return tsa.average if isinstance(tsa, SynchronousAverage) else as_signal(tsa, "tsa")


def order_amplitudes(tsa: SynchronousAverage | ArrayLike) -> NDArray[np.float64]:
    """Peak amplitude [unit of the signal] of every shaft order 0 … N/2 of an averaged
    revolution [any unit].

    ``a_k = 2 |X_k| / N`` (``|X_0|/N`` at DC and at the Nyquist order), so a component
    ``A cos(kθ + φ)`` reads ``A`` at order k exactly.
    """
    avg = _avg(tsa)
    n = avg.size
    amp = np.abs(np.fft.rfft(avg)) * (2.0 / n)
    amp[0] *= 0.5
    if n % 2 == 0:
        amp[-1] *= 0.5
    return amp


def sideband_amplitudes(
    tsa: SynchronousAverage | ArrayLike,
    teeth: int,
    *,
    harmonics: Sequence[int] = (1, 2, 3),
    sidebands: int = 3,
    sideband_spacing: int = 1,
) -> dict[tuple[int, int], float]:
    """Amplitudes of the lines ``n·f_m + m·f_r`` for each harmonic n and ``m = −M … M``.

    Parameters
    ----------
    tsa : SynchronousAverage or array_like
        An averaged revolution [any unit].
    teeth : int
        Mesh order per revolution z.
    harmonics : sequence of int
        Mesh harmonics n (≥ 1).
    sidebands : int
        M: sidebands on each side (m = 0 is the mesh harmonic itself).
    sideband_spacing : int
        Δ [orders] between sidebands.

    Returns
    -------
    dict
        ``{(n, m): amplitude [unit of the signal]}``.

    Raises
    ------
    ValueError
        A line above the order Nyquist (too few samples per revolution) or below order 1.
    """
    amp = order_amplitudes(tsa)
    z = check_teeth(teeth)
    big_m = check_int("", "sidebands", sidebands, 0)
    dsp = check_int("", "sideband_spacing", sideband_spacing, 1)
    out: dict[tuple[int, int], float] = {}
    nyq = amp.size - 1
    for n in harmonics:
        h = check_int("", "harmonic", n, 1)
        for m in range(-big_m, big_m + 1):
            order = h * z + m * dsp
            if order < 1 or order > nyq:
                raise ValueError(
                    f"line n·z + m·Δ = {h}·{z} + ({m})·{dsp} = order {order} is outside the "
                    f"resolved orders 1…{nyq}; lower harmonics or sidebands"
                )
            out[(h, m)] = float(amp[order])
    return out


def sideband_level_factor(
    tsa: SynchronousAverage | ArrayLike, teeth: int, *, sideband_spacing: int = 1
) -> float:
    """Sideband level factor: ``SLF = (SB₋₁ + SB₊₁) / σ_TSA`` [dimensionless].

    The sum of the two first-order sideband amplitudes about the fundamental mesh order,
    divided by the standard deviation of the synchronous average.  Reference: Lebold,
    McClintic, Campbell, Byington & Maynard (2000), "Review of vibration analysis methods for
    gearbox diagnostics and prognostics", Proc. 54th MFPT, pp. 623–634.
    """
    avg = _avg(tsa)
    check_mesh_below_nyquist(check_teeth(teeth), avg.size)
    sb = sideband_amplitudes(
        avg, teeth, harmonics=(1,), sidebands=1, sideband_spacing=sideband_spacing
    )
    return (sb[(1, -1)] + sb[(1, 1)]) / float(np.std(avg))


def sideband_index(
    tsa: SynchronousAverage | ArrayLike, teeth: int, *, sideband_spacing: int = 1
) -> float:
    """Sideband index: ``SI = (SB₋₁ + SB₊₁) / 2`` [unit of the signal].

    The mean amplitude of the first-order sidebands about the fundamental mesh order.
    Reference: Lebold et al. (2000).
    """
    sb = sideband_amplitudes(
        tsa, teeth, harmonics=(1,), sidebands=1, sideband_spacing=sideband_spacing
    )
    return 0.5 * (sb[(1, -1)] + sb[(1, 1)])


def sideband_energy_ratio(
    tsa: SynchronousAverage | ArrayLike,
    teeth: int,
    *,
    harmonic: int = 1,
    sidebands: int = 3,
    sideband_spacing: int = 1,
) -> float:
    """Sideband energy ratio: ``SER = Σ_{m=±1…±M} SB_m / A_mesh`` [dimensionless].

    The summed amplitudes of the M sidebands on each side of a mesh harmonic (M = 3: six
    sidebands) divided by the amplitude of that harmonic.  Reference: Hanna, Hatch, Kalb, Weiss
    & Luo (2011), "Detection of wind turbine gear tooth defects using Sideband Energy Ratio",
    China Wind Power 2011 (GE Bently Nevada).  Returns ``nan`` when the mesh line is zero.
    """
    sb = sideband_amplitudes(
        tsa, teeth, harmonics=(harmonic,), sidebands=sidebands, sideband_spacing=sideband_spacing
    )
    carrier = sb[(harmonic, 0)]
    side = sum(v for (_, m), v in sb.items() if m != 0)
    if carrier <= 0.0:
        return float("nan")
    return side / carrier


_RESOLVING_REVOLUTIONS = {"boxcar": 2, "hann": 3, "hamming": 3, "blackmanharris": 5, "flattop": 6}
"""Revolutions a record needs so that lines one shaft order apart do not share a main lobe:
the window's main-lobe half-width in bins, plus one (flat-top: ±5 bins; measured, a 20 %
AM read 0.2528 for 0.1 at 4 revolutions, 0.1000 from 5, and the next sideband clean from 6)."""


def spectral_line_amplitudes(
    x: ArrayLike,
    fs: float,
    shaft_frequency: float,
    teeth: int,
    *,
    harmonics: Sequence[int] = (1, 2, 3),
    sidebands: int = 3,
    window: str = "flattop",
    search_bins: int = 1,
) -> dict[tuple[int, int], float]:
    """Amplitudes of ``n·f_m + m·f_r`` read off the amplitude spectrum of a raw signal.

    For a signal without a synchronous average (e.g. a simulated response at a known speed).
    The flat-top window keeps the peak reading within 0.12 % (0.01 dB) of the true amplitude
    wherever the line falls between bins; each line is the largest bin within ``search_bins``
    of it.

    Parameters
    ----------
    x : array_like, shape (n,)
        Samples [any unit].
    fs : float
        Sampling rate [Hz].
    shaft_frequency : float
        f_r [Hz] of the shaft carrying the gear with ``teeth`` teeth; f_m = teeth · f_r.
    teeth : int
        Tooth count z.
    harmonics, sidebands
        As in :func:`sideband_amplitudes`.
    window : str
        Spectral window (see :func:`gearfault.features.spectrum.amplitude_spectrum`).
    search_bins : int
        Half-width of the peak search [bins].

    Returns
    -------
    dict
        ``{(n, m): amplitude [unit of the signal]}``.
    """
    rate = check_sampling_rate(fs)
    f_r = check_shaft_frequency(shaft_frequency, rate)
    z = check_teeth(teeth)
    big_m = check_int("", "sidebands", sidebands, 0)
    nb = check_int("", "search_bins", search_bins, 0)
    n_samples = np.asarray(x).shape[0] if np.ndim(x) else 0
    need = _RESOLVING_REVOLUTIONS.get(window, 6)
    if big_m > 0 and n_samples * f_r / rate < need:
        raise ValueError(
            f"the record spans {n_samples * f_r / rate:.3g} revolutions; lines f_r apart need "
            f"at least {need} with the {window!r} window (its main lobe is wider than their "
            f"spacing below that): give ≥ {math.ceil(need * rate / f_r)} samples"
        )
    spec = amplitude_spectrum(x, rate, window=window)
    out: dict[tuple[int, int], float] = {}
    for n in harmonics:
        h = check_int("", "harmonic", n, 1)
        for m in range(-big_m, big_m + 1):
            f = h * z * f_r + m * f_r
            if f <= 0 or f >= rate / 2:
                raise ValueError(
                    f"line {h}·f_m {m:+d}·f_r = {f:g} Hz is outside (0, fs/2 = {rate / 2:g}) Hz"
                )
            out[(h, m)] = line_amplitude(spec, f, nb * spec.resolution)
    return out
