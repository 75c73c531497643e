"""Gear condition indicators (condition indicators, CIs) from a synchronous average.

Definitions follow the review of Lebold, McClintic, Campbell, Byington & Maynard (2000),
"Review of vibration analysis methods for gearbox diagnostics and prognostics", Proc. 54th
Meeting of the Society for Machinery Failure Prevention Technology, pp. 623–634, which fixes the
preprocessing of each; the originals are cited per function.  With ``N`` samples per averaged
revolution and ``x̄`` the mean:

=================  ===========================================================================
RMS                ``√(1/N Σ xᵢ²)``
kurtosis           ``N Σ (xᵢ − x̄)⁴ / (Σ (xᵢ − x̄)²)²`` (3 for Gaussian noise, 1.5 for a sine)
crest factor       ``max|xᵢ| / RMS``
FM0                ``(max x − min x) / Σ_h A_h`` (A_h: mesh-harmonic amplitudes)
FM4                kurtosis of the difference signal
NA4                ``m₄(r) / ((1/M) Σ_j m₂(r_j))²`` on the residual signal r (run ensemble of M)
NB4                NA4 of the envelope of the TSA band-passed about the mesh order
M6A                ``N² Σ (dᵢ − d̄)⁶ / (Σ (dᵢ − d̄)²)³`` on the difference signal d
M8A                ``N³ Σ (dᵢ − d̄)⁸ / (Σ (dᵢ − d̄)²)⁴``
energy ratio       ``RMS(d) / RMS(regular)``
=================  ===========================================================================

Indicators that divide by the spread of a derived signal return ``nan`` when that signal is
zero to rounding (e.g. FM4 of a TSA that holds only mesh harmonics and first sidebands): the
quantity is undefined there, not infinite.

Sideband indicators (SLF, SI, SER) are in :mod:`gearfault.features.sidebands`;
:func:`condition_indicators` computes every indicator of a TSA in one call.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from gearfault import assumptions as A
from gearfault.features.checks import as_signal, check_mesh_below_nyquist, check_teeth
from gearfault.features.sidebands import (
    order_amplitudes,
    sideband_amplitudes,
    sideband_energy_ratio,
    sideband_index,
    sideband_level_factor,
)
from gearfault.features.tsa import (
    DEFAULT_SHAFT_HARMONICS,
    SynchronousAverage,
    band_signal,
    derived_signals,
)
from gearfault.params import check_int

__all__ = [
    "INDICATOR_NAMES",
    "condition_indicators",
    "crest_factor",
    "energy_ratio",
    "envelope",
    "fm0",
    "fm4",
    "kurtosis",
    "m6a",
    "m8a",
    "na4",
    "nb4",
    "normalized_moment",
    "peak_to_peak",
    "rms",
]

INDICATOR_NAMES: tuple[str, ...] = (
    "rms",
    "kurtosis",
    "crest_factor",
    "peak_to_peak",
    "fm0",
    "fm4",
    "na4",
    "nb4",
    "m6a",
    "m8a",
    "energy_ratio",
    "sideband_level_factor",
    "sideband_index",
    "sideband_energy_ratio",
)
"""Scalar indicators returned by :func:`condition_indicators`, in column order."""

_ZERO = 1e-24  # relative energy below which a derived signal counts as zero


def _avg(tsa: SynchronousAverage | ArrayLike) -> NDArray[np.float64]:
    return tsa.average if isinstance(tsa, SynchronousAverage) else as_signal(tsa, "tsa")


def _raw(x: ArrayLike, name: str) -> NDArray[np.float64]:
    """A derived signal: finite and 1-D, but allowed to be (near) zero."""
    arr = np.asarray(x, dtype=np.float64)
    if arr.ndim != 1 or arr.size < 2:
        raise ValueError(f"{name} must be 1-D with ≥ 2 samples, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} has non-finite samples")
    return arr


def rms(x: ArrayLike) -> float:
    """Root mean square ``√(1/N Σ xᵢ²)`` [unit of x] (Lebold et al. 2000)."""
    sig = as_signal(x, "signal")
    return float(np.sqrt(np.mean(sig * sig)))


def peak_to_peak(x: ArrayLike) -> float:
    """``max x − min x`` [unit of x]."""
    sig = as_signal(x, "signal")
    return float(sig.max() - sig.min())


def crest_factor(x: ArrayLike) -> float:
    """Crest factor ``max|xᵢ| / RMS`` [dimensionless] (√2 for a sine; Lebold et al. 2000)."""
    sig = as_signal(x, "signal")
    return float(np.max(np.abs(sig)) / np.sqrt(np.mean(sig * sig)))


def normalized_moment(x: ArrayLike, order: int, *, reference_scale: float | None = None) -> float:
    """``N^{k/2−1} Σ (xᵢ − x̄)^k / (Σ (xᵢ − x̄)²)^{k/2}`` = ``m_k / m₂^{k/2}`` [dimensionless].

    ``order`` k = 4 is the kurtosis, 6 and 8 give M6A and M8A on a difference signal.  Returns
    ``nan`` when the variance is below 1e-24 of ``reference_scale²`` (``reference_scale`` [unit
    of x]; default: the signal's own mean square; pass a parent signal's scale for derived
    signals).
    """
    k = check_int("", "order", order, 2)
    d = _raw(x, "signal")
    c = d - d.mean()
    m2 = float(np.mean(c * c))
    scale2 = float(np.mean(d * d)) if reference_scale is None else reference_scale**2
    if m2 <= _ZERO * max(scale2, 1e-300) or m2 == 0.0:
        return float("nan")
    return float(np.mean(c**k) / m2 ** (k / 2))


def kurtosis(x: ArrayLike) -> float:
    """Kurtosis ``N Σ (xᵢ − x̄)⁴ / (Σ (xᵢ − x̄)²)²`` (not excess: Gaussian 3, sine 1.5).

    Reference: Lebold et al. (2000); the fourth normalized moment [dimensionless].
    """
    return normalized_moment(as_signal(x, "signal"), 4)


def fm0(
    tsa: SynchronousAverage | ArrayLike, teeth: int, *, mesh_harmonics: int | None = None
) -> float:
    """Zero-order figure of merit ``FM0 = PP / Σ_{h=1}^{H} A_h`` [dimensionless].

    Peak-to-peak of the synchronous average over the sum of the amplitudes of the mesh
    harmonics h·z (all below the order Nyquist by default).  A pure mesh tone gives 2.
    Reference: Stewart, R.M. (1977), "Some useful data analysis techniques for gearbox
    diagnostics", Report MHM/R/10/77, ISVR, University of Southampton; Lebold et al. (2000).
    """
    avg = _avg(tsa)
    z = check_teeth(teeth)
    check_mesh_below_nyquist(z, avg.size)
    amp = order_amplitudes(avg)
    h_max = (
        (amp.size - 1) // z
        if mesh_harmonics is None
        else check_int("", "mesh_harmonics", mesh_harmonics, 1, (amp.size - 1) // z)
    )
    total = float(amp[z * np.arange(1, h_max + 1)].sum())
    if total <= 0.0:
        return float("nan")
    return float(avg.max() - avg.min()) / total


def fm4(difference: ArrayLike, *, reference_scale: float | None = None) -> float:
    """Figure of merit 4: kurtosis of the difference signal [dimensionless].

    ``FM4 = N Σ (dᵢ − d̄)⁴ / (Σ (dᵢ − d̄)²)²``; ≈ 3 for a healthy gear (Gaussian residue),
    larger when one or a few teeth stand out.  Reference: Stewart (1977); Lebold et al. (2000).
    ``reference_scale``: RMS of the parent TSA [unit of the signal], for the zero test (see
    :func:`normalized_moment`).
    """
    return normalized_moment(difference, 4, reference_scale=reference_scale)


def m6a(difference: ArrayLike, *, reference_scale: float | None = None) -> float:
    """M6A: sixth normalized moment of the difference signal, ``N² Σ d̃⁶ / (Σ d̃²)³``.

    15 for Gaussian noise, 2.5 for a sine [dimensionless].  Reference: Martin, H.R. (1989),
    "Statistical moment analysis as a means of surface damage detection", Proc. 7th
    International Modal Analysis Conference; Lebold et al. (2000).  ``reference_scale`` [unit of
    the signal]: as in :func:`fm4`.
    """
    return normalized_moment(difference, 6, reference_scale=reference_scale)


def m8a(difference: ArrayLike, *, reference_scale: float | None = None) -> float:
    """M8A: eighth normalized moment of the difference signal, ``N³ Σ d̃⁸ / (Σ d̃²)⁴``.

    105 for Gaussian noise, 35/8 for a sine [dimensionless].  Reference: Martin (1989); Lebold
    et al. (2000).  ``reference_scale`` [unit of the signal]: as in :func:`fm4`.
    """
    return normalized_moment(difference, 8, reference_scale=reference_scale)


def _ensemble_kurtosis(
    signal: NDArray[np.float64], previous_variances: Sequence[float], scale: float | None
) -> float:
    c = signal - signal.mean()
    m2 = float(np.mean(c * c))
    ref2 = float(np.mean(signal * signal)) if scale is None else scale**2
    if m2 <= _ZERO * max(ref2, 1e-300) or m2 == 0.0:
        return float("nan")
    prev = [float(v) for v in previous_variances]
    if any(not np.isfinite(v) or v < 0 for v in prev):
        raise ValueError(f"previous_variances must be finite and ≥ 0, got {prev}")
    mean_var = (sum(prev) + m2) / (len(prev) + 1)
    return float(np.mean(c**4) / mean_var**2)


def na4(
    residual: ArrayLike,
    *,
    previous_variances: Sequence[float] = (),
    reference_scale: float | None = None,
) -> float:
    """NA4: kurtosis of the residual signal normalized by the run ensemble's mean variance.

    ``NA4 = N Σ (rᵢ − r̄)⁴ / [(1/M) Σ_{j=1}^{M} Σ_i (r_ij − r̄_j)²]²``, where the M records are
    the current one and the earlier records of the same run (``previous_variances``: their
    residual variances ``(1/N) Σ (r − r̄)²`` [unit of the signal, squared]).  With no earlier
    records NA4 is the kurtosis of the residual [dimensionless].  Reference: Zakrajsek,
    Townsend & Decker (1993), "An analysis of gear fault detection methods as applied to
    pitting fatigue failure data", NASA TM-105950; Lebold et al. (2000).  ``reference_scale``
    [unit of the signal]: as in :func:`fm4`.
    """
    r = _raw(residual, "residual")
    return _ensemble_kurtosis(r, previous_variances, reference_scale)


def envelope(x: ArrayLike) -> NDArray[np.float64]:
    """Magnitude of the analytic signal (Hilbert transform) of one averaged revolution [unit of
    x].

    The revolution is periodic, so the FFT-based Hilbert transform is exact here.
    """
    from scipy.signal import hilbert

    arr = _raw(x, "signal")
    return np.abs(np.asarray(hilbert(arr)))


def nb4(
    tsa: SynchronousAverage | ArrayLike,
    teeth: int,
    *,
    half_band: int | None = A.FEATURE_NB4_HALF_BAND.value,
    previous_variances: Sequence[float] = (),
) -> float:
    """NB4: NA4 applied to the envelope of the TSA band-passed about the primary mesh order.

    The band is orders ``z ± half_band`` (default ±⌊(z−1)/2⌋, every sideband nearer this mesh
    harmonic than the next; :data:`gearfault.assumptions.FEATURE_NB4_HALF_BAND`); the envelope
    is the magnitude of its analytic signal.  An amplitude-modulated mesh tone
    ``(1 + μ cos θ) cos zθ`` gives 1.5 for any μ (its envelope is a sine plus a constant)
    [dimensionless].  ``previous_variances`` [unit of the signal, squared]: as in :func:`na4`,
    for the earlier envelopes.  Reference: Zakrajsek, Townsend & Decker (1993); Lebold et al.
    (2000).
    """
    avg = _avg(tsa)
    z = check_teeth(teeth)
    check_mesh_below_nyquist(z, avg.size)
    hb = (z - 1) // 2 if half_band is None else check_int("", "half_band", half_band, 0, z - 1)
    env = envelope(band_signal(avg, z, hb))
    return _ensemble_kurtosis(env, previous_variances, float(np.sqrt(np.mean(avg * avg))))


def energy_ratio(difference: ArrayLike, regular: ArrayLike) -> float:
    """Energy ratio ``ER = RMS(d) / RMS(regular)`` [dimensionless].

    Reference: Swansson, N.S. (1980), "Application of vibration signal analysis techniques to
    signal monitoring", Conference on Friction and Wear in Engineering, Institution of
    Engineers, Australia; Lebold et al. (2000).  ``nan`` when the regular signal is zero.
    """
    d = _raw(difference, "difference")
    r = _raw(regular, "regular")
    den = float(np.sqrt(np.mean(r * r)))
    if den == 0.0:
        return float("nan")
    return float(np.sqrt(np.mean(d * d))) / den


def condition_indicators(
    tsa: SynchronousAverage | ArrayLike,
    teeth: int,
    *,
    mesh_harmonics: int | None = None,
    shaft_harmonics: int = DEFAULT_SHAFT_HARMONICS,
    sidebands: int = 1,
    sideband_spacing: int = 1,
    ser_sidebands: int = 3,
    line_harmonics: Sequence[int] = (1, 2, 3),
    line_sidebands: int = 3,
    nb4_half_band: int | None = A.FEATURE_NB4_HALF_BAND.value,
) -> dict[str, float]:
    """Every indicator of one synchronous average, as ``{name: value}``.

    Keys: :data:`INDICATOR_NAMES` (RMS, kurtosis, crest factor and peak-to-peak of the
    mean-removed TSA; the others as their functions), then ``line_n{n}_m{m:+d}`` for the
    amplitudes of ``n·f_m + m·f_r`` (``n`` in ``line_harmonics``, ``|m| ≤ line_sidebands``).
    Line harmonics beyond the order Nyquist are skipped.

    Parameters
    ----------
    tsa : SynchronousAverage or array_like
        The averaged revolution [any unit].
    teeth : int
        Mesh order per revolution z.
    mesh_harmonics, shaft_harmonics, sidebands, sideband_spacing
        As in :func:`gearfault.features.tsa.difference_signal`.
    ser_sidebands : int
        Sidebands per side in the sideband energy ratio.
    line_harmonics, line_sidebands
        Which ``n·f_m ± m·f_r`` amplitudes to report.
    nb4_half_band : int, optional
        Half-width [orders] of the NB4 band.
    """
    avg = _avg(tsa)
    z = check_teeth(teeth)
    check_mesh_below_nyquist(z, avg.size)
    ac = avg - avg.mean()
    scale = float(np.sqrt(np.mean(ac * ac)))
    sig = derived_signals(
        avg,
        z,
        mesh_harmonics=mesh_harmonics,
        shaft_harmonics=shaft_harmonics,
        sidebands=sidebands,
        sideband_spacing=sideband_spacing,
    )
    out: dict[str, float] = {
        "rms": rms(ac),
        "kurtosis": kurtosis(ac),
        "crest_factor": crest_factor(ac),
        "peak_to_peak": peak_to_peak(ac),
        "fm0": fm0(avg, z, mesh_harmonics=mesh_harmonics),
        "fm4": fm4(sig["difference"], reference_scale=scale),
        "na4": na4(sig["residual"], reference_scale=scale),
        "nb4": nb4(avg, z, half_band=nb4_half_band),
        "m6a": m6a(sig["difference"], reference_scale=scale),
        "m8a": m8a(sig["difference"], reference_scale=scale),
        "energy_ratio": energy_ratio(sig["difference"], sig["regular"]),
        "sideband_level_factor": sideband_level_factor(avg, z, sideband_spacing=sideband_spacing),
        "sideband_index": sideband_index(avg, z, sideband_spacing=sideband_spacing),
        "sideband_energy_ratio": sideband_energy_ratio(
            avg, z, sidebands=ser_sidebands, sideband_spacing=sideband_spacing
        ),
    }
    nyq = avg.size // 2
    harmonics = [n for n in line_harmonics if n * z + line_sidebands * sideband_spacing <= nyq]
    if harmonics:
        lines = sideband_amplitudes(
            avg, z, harmonics=harmonics, sidebands=line_sidebands, sideband_spacing=sideband_spacing
        )
        for (n, m), v in lines.items():
            out[f"line_n{n}_m{m:+d}"] = v
    return out
