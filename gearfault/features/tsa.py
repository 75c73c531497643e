"""Time-synchronous averaging and the regular, residual and difference signals.

The time-synchronous average (TSA) resamples the signal at uniform shaft angles
(``samples_per_revolution`` points per revolution, placed between the revolution pulses of a
:class:`~gearfault.features.speed.RevolutionMarks`) and averages the revolutions.  Components
locked to the shaft survive unchanged; anything else is attenuated: a sinusoid at a
non-integer order q over N revolutions by ``|sin(π q N) / (N sin(π q))|``, stationary random
noise in power by 1/N (McFadden 1987; Lebold et al. 2000, "time synchronous averaging").

On the averaged revolution every DFT bin is one shaft order, so the standard derived signals
are exact bin masks (Lebold et al. 2000; Zakrajsek, Townsend & Decker 1993):

- **regular** signal: the shaft orders 1…S and every mesh harmonic h·z;
- **residual** signal: the TSA minus its mean and the regular signal (input of NA4);
- **difference** signal: the residual minus the sidebands h·z ± m·Δ, m = 1…M (first-order by
  default; input of FM4, M6A, M8A, energy ratio).

Resampling: the sample position of each target angle comes from a monotone cubic (PCHIP)
interpolation of the pulse positions against their angles (exact for a constant speed), and
the signal is evaluated there by an interpolating cubic spline.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from gearfault import assumptions as A
from gearfault.features.checks import as_signal, check_mesh_below_nyquist, check_teeth
from gearfault.features.speed import RevolutionMarks
from gearfault.params import check_int, check_range

__all__ = [
    "SynchronousAverage",
    "angular_resample",
    "band_signal",
    "derived_signals",
    "difference_signal",
    "end_tolerance",
    "order_bins",
    "regular_signal",
    "residual_signal",
    "time_synchronous_average",
]

DEFAULT_SHAFT_HARMONICS: int = A.FEATURE_SHAFT_HARMONICS.value

PERIOD_SNAP = 1e-3
"""A mean period this close [samples] below a whole number of samples is that number when the
angular grid of one revolution is chosen: the periods a signal gives are that exact."""


def snap_period(period: float) -> float:
    """An estimated period [samples] within :data:`PERIOD_SNAP` of a whole number, as that number.

    Periods estimated from noise-free simulated signals of exactly 336 samples per revolution
    came out 335.99943 … 336.00004: above the whole number, ``n`` revolutions end ``n`` × 4e-5
    samples past a record of exactly ``n`` revolutions, which then held no window.  A real
    period within 1e-3 samples of a whole number moves by less than 1e-3 / period.
    """
    whole = round(period)
    return float(whole) if abs(period - whole) <= PERIOD_SNAP else float(period)


@dataclass(frozen=True)
class SynchronousAverage:
    """One averaged revolution.

    Attributes
    ----------
    average : ndarray, shape (samples_per_revolution,)
        The TSA [unit of the signal], sample j at shaft angle 2π j / samples_per_revolution
        after the revolution pulse.
    samples_per_revolution : int
        Angular samples per revolution; DFT bin k of ``average`` is shaft order k.
    n_revolutions : int
        Revolutions averaged.
    period : float
        Mean revolution period of the raw signal [samples].
    """

    average: NDArray[np.float64]
    samples_per_revolution: int
    n_revolutions: int
    period: float

    def __post_init__(self) -> None:
        owner = "SynchronousAverage"
        n = check_int(owner, "samples_per_revolution", self.samples_per_revolution, 1)
        average = as_signal(self.average, f"{owner}.average")
        if average.size != n:
            raise ValueError(
                f"{owner}.average holds {average.size} samples; samples_per_revolution = {n}"
            )
        average.setflags(write=False)
        object.__setattr__(self, "average", average)
        object.__setattr__(self, "samples_per_revolution", n)
        object.__setattr__(
            self, "n_revolutions", check_int(owner, "n_revolutions", self.n_revolutions, 1)
        )
        object.__setattr__(
            self, "period", check_range(owner, "period", self.period, 0.0, lo_open=True)
        )


def end_tolerance(n_samples: int) -> float:
    """How far past the last sample a revolution mark may fall [samples].

    Mark positions computed from a rate that was read from a time column carry relative
    errors of ~1e-12; 1e-6 + 1e-9 n samples accepts those and nothing a reader could see.
    """
    return 1e-6 + 1e-9 * float(n_samples)


def angular_resample(
    x: ArrayLike, marks: RevolutionMarks, samples_per_revolution: int | None = None
) -> NDArray[np.float64]:
    """Resample ``x`` at uniform shaft angles: one row per whole revolution.

    Parameters
    ----------
    x : array_like, shape (n,)
        The signal [any unit], uniformly sampled.
    marks : RevolutionMarks
        Sample positions of the revolution (or sub-revolution) pulses.
    samples_per_revolution : int, optional
        Angular samples per revolution; default ``floor`` of the mean period to within
        :data:`PERIOD_SNAP` samples, so the angular sampling rate does not exceed the original
        one (by more than ``PERIOD_SNAP`` / period: 3e-6 at 336 samples).

    Returns
    -------
    ndarray, shape (marks.n_revolutions, samples_per_revolution)
        Row k, column j: the signal [unit of ``x``] at angle (k + j / samples_per_revolution)
        revolutions after the first pulse.
    """
    from scipy.interpolate import PchipInterpolator, make_interp_spline

    sig = as_signal(x, "signal")
    n = sig.size
    ppr = marks.pulses_per_revolution
    n_rev = marks.n_revolutions
    if n_rev < 1:
        raise ValueError("the revolution marks hold no whole revolution")
    ns = (
        # a period estimated from the signal is 336 samples to ~1e-4 (335.99971 was read from
        # a noise-free simulated signal): resampled onto 335 points instead, its FM0 moved 1.1 %
        # and small sidebands 10-25 %
        max(4, math.floor(marks.mean_period + PERIOD_SNAP))
        if samples_per_revolution is None
        else check_int("", "samples_per_revolution", samples_per_revolution, 4, 1 << 24)
    )
    pos = marks.positions[: n_rev * ppr + 1]
    if pos[0] < 0 or pos[-1] > n + end_tolerance(n):
        raise ValueError(
            f"revolution marks span samples {pos[0]:g}…{pos[-1]:g}, outside the signal's "
            f"{n} samples"
        )
    angles = np.arange(pos.size, dtype=np.float64) / ppr
    target = (np.arange(n_rev)[:, None] + np.arange(ns)[None, :] / ns).ravel()
    if pos.size == 2:
        where = pos[0] + (pos[1] - pos[0]) * target
    else:
        where = PchipInterpolator(angles, pos)(target)
    where = np.clip(where, 0.0, n - 1.0)
    lo = max(0, math.floor(where.min()) - 4)
    hi = min(n, math.ceil(where.max()) + 5)
    seg = sig[lo:hi]
    if seg.size < 4:
        raise ValueError(f"too few samples ({seg.size}) under the revolution marks to resample")
    spline = make_interp_spline(np.arange(lo, hi, dtype=np.float64), seg, k=3)
    return np.asarray(spline(where), dtype=np.float64).reshape(n_rev, ns)


def time_synchronous_average(
    x: ArrayLike, marks: RevolutionMarks, samples_per_revolution: int | None = None
) -> SynchronousAverage:
    """The time-synchronous average of ``x`` over every whole revolution in ``marks``.

    See :func:`angular_resample` for the parameters.  Reference: McFadden, P.D. (1987), "A
    revised model for the extraction of periodic waveforms by time domain averaging", MSSP 1;
    preprocessing as in Lebold et al. (2000).
    """
    revs = angular_resample(x, marks, samples_per_revolution)
    return SynchronousAverage(
        average=revs.mean(axis=0),
        samples_per_revolution=revs.shape[1],
        n_revolutions=revs.shape[0],
        period=marks.mean_period,
    )


# --------------------------------------------------------------------------------------------
# order-domain masks
# --------------------------------------------------------------------------------------------
def _tsa_array(tsa: SynchronousAverage | ArrayLike) -> NDArray[np.float64]:
    if isinstance(tsa, SynchronousAverage):
        return tsa.average
    return as_signal(tsa, "tsa")


def order_bins(
    samples_per_revolution: int,
    teeth: int,
    *,
    mesh_harmonics: int | None = None,
    shaft_harmonics: int = DEFAULT_SHAFT_HARMONICS,
    sidebands: int = 0,
    sideband_spacing: int = 1,
) -> NDArray[np.int64]:
    """The shaft orders (rfft bins) of the shaft harmonics, mesh harmonics and sidebands.

    Parameters
    ----------
    samples_per_revolution : int
        Length of the averaged revolution.
    teeth : int
        Teeth on the averaged shaft's gear: the mesh order per revolution.
    mesh_harmonics : int, optional
        Mesh harmonics h = 1…H; default every one below the order Nyquist.
    shaft_harmonics : int
        Shaft orders 1…S included (default :data:`gearfault.assumptions.FEATURE_SHAFT_HARMONICS`).
    sidebands : int
        Sidebands h·z ± m·Δ for m = 1…M included (0: none).
    sideband_spacing : int
        Δ, the sideband spacing [orders]: 1 when the fault is on the averaged shaft.

    Returns
    -------
    ndarray of int
        Sorted distinct orders in ``[1, samples_per_revolution // 2]``.
    """
    ns = check_int("", "samples_per_revolution", samples_per_revolution, 4)
    z = check_teeth(teeth)
    nyq = ns // 2
    check_int("", "shaft_harmonics", shaft_harmonics, 0)
    check_int("", "sidebands", sidebands, 0)
    dsp = check_int("", "sideband_spacing", sideband_spacing, 1)
    h_max = (
        nyq // z if mesh_harmonics is None else check_int("", "mesh_harmonics", mesh_harmonics, 1)
    )
    if h_max < 1:
        check_mesh_below_nyquist(z, ns)
    orders = set(range(1, shaft_harmonics + 1))
    for h in range(1, h_max + 1):
        centre = h * z
        orders.add(centre)
        for m in range(1, sidebands + 1):
            orders.update((centre - m * dsp, centre + m * dsp))
    return np.array(sorted(o for o in orders if 1 <= o <= nyq), dtype=np.int64)


def _keep_orders(avg: NDArray[np.float64], orders: NDArray[np.int64]) -> NDArray[np.float64]:
    spec = np.fft.rfft(avg)
    kept = np.zeros_like(spec)
    kept[orders] = spec[orders]
    return np.fft.irfft(kept, avg.size)


def regular_signal(
    tsa: SynchronousAverage | ArrayLike,
    teeth: int,
    *,
    mesh_harmonics: int | None = None,
    shaft_harmonics: int = DEFAULT_SHAFT_HARMONICS,
) -> NDArray[np.float64]:
    """The regular meshing components of a TSA: shaft orders 1…S and mesh harmonics h·z.

    Definition: Lebold et al. (2000), "regular meshing components" (the signal the energy
    ratio divides by); Stewart (1977) for the mesh-harmonic content.

    Parameters
    ----------
    tsa : SynchronousAverage or array_like, shape (N,)
        The averaged revolution [any unit; the output has the same unit].
    teeth, mesh_harmonics, shaft_harmonics
        As in :func:`order_bins`.
    """
    avg = _tsa_array(tsa)
    orders = order_bins(
        avg.size, teeth, mesh_harmonics=mesh_harmonics, shaft_harmonics=shaft_harmonics
    )
    return _keep_orders(avg, orders)


def residual_signal(
    tsa: SynchronousAverage | ArrayLike,
    teeth: int,
    *,
    mesh_harmonics: int | None = None,
    shaft_harmonics: int = DEFAULT_SHAFT_HARMONICS,
) -> NDArray[np.float64]:
    """The residual signal: TSA minus its mean, shaft orders 1…S and mesh harmonics.

    Definition: Zakrajsek, Townsend & Decker (1993), the input of NA4; Lebold et al. (2000).

    Parameters
    ----------
    tsa : SynchronousAverage or array_like, shape (N,)
        The averaged revolution [any unit; the output has the same unit].
    teeth, mesh_harmonics, shaft_harmonics
        As in :func:`order_bins`.
    """
    avg = _tsa_array(tsa)
    return (
        avg
        - avg.mean()
        - regular_signal(avg, teeth, mesh_harmonics=mesh_harmonics, shaft_harmonics=shaft_harmonics)
    )


def difference_signal(
    tsa: SynchronousAverage | ArrayLike,
    teeth: int,
    *,
    mesh_harmonics: int | None = None,
    shaft_harmonics: int = DEFAULT_SHAFT_HARMONICS,
    sidebands: int = 1,
    sideband_spacing: int = 1,
) -> NDArray[np.float64]:
    """The difference signal: the residual minus the sidebands h·z ± m·Δ, m = 1…``sidebands``.

    Definition: Stewart (1977) for FM4; Lebold et al. (2000) ("the synchronous averaged signal
    with the regular meshing components — shaft and mesh harmonics and their first-order
    sidebands — removed").

    Parameters
    ----------
    tsa : SynchronousAverage or array_like, shape (N,)
        The averaged revolution [any unit; the output has the same unit].
    teeth, mesh_harmonics, shaft_harmonics, sidebands, sideband_spacing
        As in :func:`order_bins`.
    """
    avg = _tsa_array(tsa)
    orders = order_bins(
        avg.size,
        teeth,
        mesh_harmonics=mesh_harmonics,
        shaft_harmonics=shaft_harmonics,
        sidebands=sidebands,
        sideband_spacing=sideband_spacing,
    )
    return avg - avg.mean() - _keep_orders(avg, orders)


def derived_signals(
    tsa: SynchronousAverage | ArrayLike,
    teeth: int,
    *,
    mesh_harmonics: int | None = None,
    shaft_harmonics: int = DEFAULT_SHAFT_HARMONICS,
    sidebands: int = 1,
    sideband_spacing: int = 1,
) -> dict[str, NDArray[np.float64]]:
    """``{"regular", "residual", "difference"}`` of a TSA in one call (see each function).

    Parameters
    ----------
    tsa : SynchronousAverage or array_like, shape (N,)
        The averaged revolution [any unit; the output has the same unit].
    teeth, mesh_harmonics, shaft_harmonics, sidebands, sideband_spacing
        As in :func:`order_bins`.
    """
    avg = _tsa_array(tsa)
    mh, sh = mesh_harmonics, shaft_harmonics
    return {
        "regular": regular_signal(avg, teeth, mesh_harmonics=mh, shaft_harmonics=sh),
        "residual": residual_signal(avg, teeth, mesh_harmonics=mh, shaft_harmonics=sh),
        "difference": difference_signal(
            avg,
            teeth,
            mesh_harmonics=mh,
            shaft_harmonics=sh,
            sidebands=sidebands,
            sideband_spacing=sideband_spacing,
        ),
    }


def band_signal(
    tsa: SynchronousAverage | ArrayLike, centre_order: int, half_width: int
) -> NDArray[np.float64]:
    """The TSA band-passed to orders ``centre_order ± half_width`` (an ideal order-domain filter).

    Used for NB4 (Zakrajsek et al. 1993: band-pass about the primary mesh frequency).

    Parameters
    ----------
    tsa : SynchronousAverage or array_like, shape (N,)
        The averaged revolution [any unit; the output has the same unit].
    centre_order, half_width : int
        Centre and half-width of the pass band [orders].
    """
    avg = _tsa_array(tsa)
    nyq = avg.size // 2
    c = check_int("", "centre_order", centre_order, 1, nyq)
    w = check_int("", "half_width", half_width, 0)
    lo, hi = max(1, c - w), min(nyq, c + w)
    return _keep_orders(avg, np.arange(lo, hi + 1, dtype=np.int64))
