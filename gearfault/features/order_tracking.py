"""Tacholess order tracking: the shaft angle from the phase of a mesh harmonic.

When the speed drifts or fluctuates and there is no tachometer, a constant revolution period
smears the synchronous average: the mesh tone of revolution k lands a little earlier or later
than that of revolution 0, and the average cancels part of it.  The gear's own mesh tone
carries the angle: at shaft angle θ(t) the h-th mesh harmonic is ``cos(h z θ(t) + φ)``, so its
instantaneous phase divided by h z is the shaft angle (Bonnardot, El Badaoui, Randall, Danière
& Guillet 2005, "Use of the acceleration signal of a gearbox in order to perform angular
resampling (with limited speed fluctuation)", Mech. Syst. Signal Process. 19, 766–785).

The harmonic is isolated by an FFT band-pass of ``± half_band`` shaft orders around
``h z / period`` cycles per sample, and its analytic signal gives the phase.  The band sets
what is tracked: speed variations slower than ``half_band`` × the shaft frequency, within a
speed range of ``± half_band / (h z)`` of the nominal speed over the record.  The default
half band of 0.5 orders leaves out the first sidebands (±1 order), which is where a local
tooth fault modulates the mesh tone: tracking them would take the fault's phase modulation for
a speed change and average it away.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from gearfault.features.checks import MIN_REVOLUTIONS, as_signal, check_teeth
from gearfault.features.speed import RevolutionMarks
from gearfault.params import check_int, check_range

__all__ = ["DEFAULT_HALF_BAND", "marks_from_mesh_phase", "mesh_phase_angle"]

DEFAULT_HALF_BAND = 0.5
"""Half width [shaft orders] of the band-pass around the tracked mesh harmonic."""

_RECENTRE_PASSES = 3
_RECENTRE_TOLERANCE = 0.1  # of the band's half width


def mesh_phase_angle(
    x: ArrayLike,
    teeth: int,
    period: float,
    *,
    harmonic: int = 1,
    half_band: float = DEFAULT_HALF_BAND,
) -> NDArray[np.float64]:
    """The shaft angle [rad] at every sample, from the phase of one mesh harmonic.

    Parameters
    ----------
    x : array_like, shape (n,)
        The signal [any unit].
    teeth : int
        Teeth of the gear on the tracked shaft (mesh orders per revolution), ≥ 1.
    period : float
        Nominal revolution period [samples] (a tachometer-free estimate such as
        :func:`gearfault.features.speed.revolution_period`), ≥ 4.
    harmonic : int
        Which mesh harmonic h to track, ≥ 1 (the strongest one tracks best).
    half_band : float
        Half width of the band-pass [shaft orders], in (0, 1].

    Returns
    -------
    ndarray, shape (n,)
        θ(t) − θ(0) [rad], unwrapped.  The first and last revolution carry the filter's
        end effects (:func:`marks_from_mesh_phase` leaves them out).

    Raises
    ------
    ValueError
        Bad parameters, or a band that does not fit between 0 and the Nyquist frequency.
    """
    arr = as_signal(x, "signal")
    z = check_teeth(teeth)
    h = check_int("mesh_phase_angle", "harmonic", harmonic, 1)
    hb = check_range("mesh_phase_angle", "half_band", half_band, 0.0, 1.0, lo_open=True)
    return _angle_from_spectrum(np.fft.rfft(arr - arr.mean()), arr.size, z, h, period, hb)


def _angle_from_spectrum(
    spectrum: NDArray[np.complex128],
    n: int,
    teeth: int,
    harmonic: int,
    period: float,
    half_band: float,
) -> NDArray[np.float64]:
    """:func:`mesh_phase_angle` from the signal's ``rfft`` (``n`` samples), so that tracking
    again around another period does not transform the signal again."""
    p = check_range("mesh_phase_angle", "period", period, 4.0, unit="samples")
    order = harmonic * teeth
    centre = order / p  # cycles per sample
    low, high = (order - half_band) / p, (order + half_band) / p
    if high >= 0.5:
        raise ValueError(
            f"mesh harmonic {harmonic} (order {order}) at a period of {p:g} samples lies at "
            f"{centre:g} cycles/sample; its band up to {high:g} must stay below the Nyquist "
            "frequency 0.5: track a lower harmonic"
        )
    freqs = np.arange(spectrum.size) / n
    band = (freqs >= low) & (freqs <= high)
    if np.count_nonzero(band) < 1:
        raise ValueError(
            f"the record ({n} samples) is too short to resolve a band of ±{half_band:g} orders"
        )
    analytic_spectrum = np.zeros(n, dtype=np.complex128)
    analytic_spectrum[: spectrum.size][band] = 2.0 * spectrum[band]
    analytic = np.fft.ifft(analytic_spectrum)
    phase = np.unwrap(np.angle(analytic))
    return (phase - phase[0]) / order


def marks_from_mesh_phase(
    x: ArrayLike,
    teeth: int,
    period: float,
    *,
    harmonic: int = 1,
    half_band: float = DEFAULT_HALF_BAND,
    min_revolutions: int = MIN_REVOLUTIONS,
) -> RevolutionMarks:
    """Revolution marks where the tracked shaft angle passes whole turns.

    The angle is :func:`mesh_phase_angle`; when its mean speed is off the nominal one by more
    than a tenth of the band's half width, the band is centred on the mean speed and the angle
    tracked again (up to three times).  Marks are placed at θ₀ + 2πk by linear interpolation
    between samples, from one period after the start to one before the end (the band-pass's
    end effects), θ₀ being the angle there.

    Parameters
    ----------
    x, teeth, period, harmonic, half_band
        As in :func:`mesh_phase_angle`.
    min_revolutions : int
        At least this many whole revolutions between the marks.

    Returns
    -------
    RevolutionMarks
        One pulse per revolution, ``source="mesh phase"``.

    Raises
    ------
    ValueError
        As :func:`mesh_phase_angle`; a tracked angle that does not increase (the harmonic is
        too weak against noise, or the speed left the band); fewer than ``min_revolutions``
        revolutions.
    """
    nominal = check_range("marks_from_mesh_phase", "period", period, 4.0, unit="samples")
    theta = mesh_phase_angle(x, teeth, nominal, harmonic=harmonic, half_band=half_band)
    spectrum = None
    for _ in range(_RECENTRE_PASSES):  # centre the band on the record's mean speed
        mean_period = 2.0 * math.pi * (theta.size - 1) / theta[-1] if theta[-1] > 0 else nominal
        if abs(mean_period - nominal) <= _RECENTRE_TOLERANCE * half_band * nominal / (
            harmonic * teeth
        ):
            break
        nominal = mean_period
        if spectrum is None:  # transformed once, only when the band has to move
            arr = as_signal(x, "signal")
            spectrum = np.fft.rfft(arr - arr.mean())
        theta = _angle_from_spectrum(spectrum, theta.size, teeth, harmonic, nominal, half_band)
    n = theta.size
    period = nominal
    edge = min(math.ceil(period), n // 4)
    inner = theta[edge : n - edge]
    steps = np.diff(inner)
    if inner.size < 2 or not np.all(steps > 0):
        bad = int(np.argmax(steps <= 0)) + edge if inner.size >= 2 else 0
        raise ValueError(
            f"the tracked shaft angle does not increase (first at sample {bad}): mesh harmonic "
            f"{harmonic} is too weak against the rest of the signal, or the speed left the "
            f"band of ±{half_band:g} orders; use a tachometer or another harmonic"
        )
    turns = math.floor((inner[-1] - inner[0]) / (2.0 * math.pi))
    mrev = check_int("marks_from_mesh_phase", "min_revolutions", min_revolutions, 1)
    if turns < mrev:
        raise ValueError(
            f"the tracked record holds {turns} whole revolution(s), fewer than the {mrev} needed"
        )
    targets = inner[0] + 2.0 * math.pi * np.arange(turns + 1)
    positions = np.interp(targets, inner, np.arange(edge, n - edge, dtype=np.float64))
    return RevolutionMarks(positions, 1, "mesh phase")
