"""Input validation shared by every feature function: one clear, specific error per defect.

Each check raises ``ValueError`` naming the parameter (or channel), the offending value and
what is allowed, so a user reading one line knows what to fix.  The checks are cheap (one pass
over the data) and run on every public entry point of :mod:`gearfault.features`.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from gearfault.params import check_int, check_range

__all__ = [
    "MIN_REVOLUTIONS",
    "as_signal",
    "check_enough_revolutions",
    "check_mesh_below_nyquist",
    "check_sampling_rate",
    "check_shaft_frequency",
    "check_teeth",
    "rate_from_times",
]

MIN_REVOLUTIONS = 3
"""Fewest whole revolutions a recording must hold for synchronous features (default)."""


def as_signal(x: ArrayLike, name: str = "signal", *, allow_2d: bool = False) -> NDArray[np.float64]:
    """Return ``x`` as a float64 array after checking it is usable as a vibration signal.

    Parameters
    ----------
    x : array_like
        Samples [any unit], shape ``(n,)`` or, if ``allow_2d``, ``(n, channels)``.
    name : str
        Name used in error messages (a parameter or channel name).
    allow_2d : bool
        Accept a 2-D array of channels in columns.

    Raises
    ------
    ValueError
        Wrong shape, no samples, a NaN or infinite sample (the count and the first index are
        given), or a constant channel.
    """
    arr = np.asarray(x)
    if arr.dtype.kind not in "biuf":
        raise ValueError(f"{name} must hold real numbers, got dtype {arr.dtype}")
    arr = arr.astype(np.float64, copy=False)
    if arr.ndim == 0 or arr.ndim > (2 if allow_2d else 1):
        want = "1-D (samples) or 2-D (samples × channels)" if allow_2d else "1-D (samples)"
        raise ValueError(f"{name} must be {want}, got shape {arr.shape}")
    if arr.shape[0] == 0:
        raise ValueError(f"{name} has no samples")
    columns = arr.reshape(arr.shape[0], -1)
    for c in range(columns.shape[1]):
        label = name if columns.shape[1] == 1 else f"{name}[:, {c}]"
        _check_column(columns[:, c], label)
    return arr


def _check_column(col: NDArray[np.float64], label: str) -> None:
    finite = np.isfinite(col)
    if not finite.all():
        bad = np.flatnonzero(~finite)
        kinds = []
        if np.isnan(col[bad]).any():
            kinds.append("NaN")
        if np.isinf(col[bad]).any():
            kinds.append("inf")
        raise ValueError(
            f"{label} has {bad.size} non-finite sample(s) ({'/'.join(kinds)}), first at sample "
            f"{int(bad[0])}; remove or interpolate them before computing features"
        )
    lo, hi = float(col.min()), float(col.max())
    if hi - lo <= 1e-12 * max(abs(lo), abs(hi), 1e-300):
        raise ValueError(
            f"{label} is constant (every sample = {lo:g}); a vibration channel must vary "
            "(disconnected sensor?)"
        )


def rate_from_times(times: ArrayLike, what: str) -> float:
    """The sampling rate [Hz] of uniformly increasing sample times ``times`` [s].

    ``what`` names them in the errors (e.g. ``"rec.csv: time column 't'"``): fewer than 3
    times, or steps that differ from their median by more than 1e-3 of it.
    """
    t = np.asarray(times, dtype=np.float64).reshape(-1)
    if t.size < 3:
        raise ValueError(f"{what} needs at least 3 samples to give fs")
    dt = np.diff(t)
    step = float(np.median(dt))
    if not step > 0 or np.max(np.abs(dt - step)) > 1e-3 * step:
        raise ValueError(
            f"{what} is not uniformly increasing (median step {step:g} s); "
            "resample the recording or give fs explicitly"
        )
    return 1.0 / step


def check_sampling_rate(fs: float, name: str = "fs") -> float:
    """Validate a sampling rate [Hz]: finite and in (0, 1e9] Hz."""
    return check_range("", name, fs, 0.0, 1e9, lo_open=True, unit="Hz")


def check_shaft_frequency(
    shaft_frequency: float, fs: float, name: str = "shaft_frequency"
) -> float:
    """Validate a shaft rotation frequency [Hz] against the sampling rate ``fs`` [Hz].

    A revolution must span at least 4 samples, so the allowed range is ``(0, fs/4]``.
    """
    fs = check_sampling_rate(fs)
    return check_range("", name, shaft_frequency, 0.0, fs / 4.0, lo_open=True, unit="Hz")


def check_teeth(teeth: int, name: str = "teeth") -> int:
    """Validate a tooth count (mesh order per revolution): a whole number in [1, 10000]."""
    return check_int("", name, teeth, 1, 10000)


def check_mesh_below_nyquist(teeth: int, samples_per_revolution: int, harmonic: int = 1) -> None:
    """Require mesh harmonic ``harmonic`` (order ``harmonic·teeth``) below the order Nyquist.

    Parameters
    ----------
    teeth : int
        Teeth of the gear on the averaged shaft (mesh order per revolution).
    samples_per_revolution : int
        Samples per revolution of the synchronous average; orders up to half of it are resolved.
    harmonic : int
        Highest mesh harmonic needed.
    """
    order = harmonic * teeth
    nyquist = samples_per_revolution // 2
    if order + 1 > nyquist:
        raise ValueError(
            f"mesh order {order} (harmonic {harmonic} × {teeth} teeth) plus its first sideband "
            f"needs more than {samples_per_revolution} samples per revolution (order Nyquist "
            f"{nyquist}); raise the sampling rate or samples_per_revolution, or lower teeth"
        )


def check_enough_revolutions(
    n_samples: int,
    period_samples: float,
    min_revolutions: int = MIN_REVOLUTIONS,
    name: str = "signal",
) -> int:
    """Require at least ``min_revolutions`` whole revolutions; return how many there are.

    Parameters
    ----------
    n_samples : int
        Samples in the signal.
    period_samples : float
        Samples per revolution (fs / shaft frequency) [samples].
    min_revolutions : int
        Fewest whole revolutions accepted.
    name : str
        Name used in the error message.
    """
    revs = math.floor(n_samples / period_samples + 1e-9)
    if revs < min_revolutions:
        need = math.ceil(min_revolutions * period_samples)
        raise ValueError(
            f"{name} has {n_samples} samples, fewer than {min_revolutions} revolutions of "
            f"{period_samples:.6g} samples ({need} samples needed)"
        )
    return revs
