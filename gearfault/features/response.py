"""A simulated :class:`~gearfault.simulator.dynamics.response.Response` as a plain signal.

The feature functions take arrays, a sampling rate and a shaft frequency; this adapter pulls
them out of a response so simulated and measured signals go through the same code:

>>> x, fs, f_r, start = response_signal(resp, "x")            # doctest: +SKIP
>>> rows = response_window_features(resp, quantity="y1", derivative=2)  # doctest: +SKIP

``start`` is the sample position of the first whole pinion revolution (pinion angle a
multiple of 2π), so angle 0 of the synchronous average is the angle at which tooth 0 enters
mesh.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from gearfault.features.pipeline import RevolutionSource, window_features
from gearfault.params import check_choice, check_int

if TYPE_CHECKING:  # the simulator is only needed for the type
    from gearfault.simulator.dynamics.response import Response

__all__ = ["response_signal", "response_window_features"]

_QUANTITIES = ("y1", "z1", "y2", "z2", "x")


def response_signal(
    response: Response, quantity: str = "x", derivative: int = 0
) -> tuple[NDArray[np.float64], float, float, float]:
    """One coordinate of a response as ``(samples, fs, shaft_frequency, start)``.

    Parameters
    ----------
    response : Response
        A simulated run with its time series stored.
    quantity : str
        ``"y1"``, ``"z1"``, ``"y2"``, ``"z2"`` (bearing displacements [m]) or ``"x"`` (dynamic
        transmission error r_b1 θ₁ − r_b2 θ₂ [m]).
    derivative : int
        0 displacement [m], 1 velocity [m/s] (from the state), 2 acceleration [m/s²] (second-
        order central differences of the velocity) — what an accelerometer would see.

    Returns
    -------
    samples : ndarray
        The signal [m, m/s or m/s², as ``derivative``].
    fs : float
        Sampling rate [Hz].
    shaft_frequency : float
        Pinion rotation frequency [Hz].
    start : float
        Sample position of the first whole pinion revolution [samples].
    """
    check_choice("", "quantity", quantity, _QUANTITIES)
    order = check_int("", "derivative", derivative, 0, 2)
    if response.time.size < 4:
        raise ValueError(
            "the response holds no time series (run with IntegrationOptions(store_series=True))"
        )
    fs = float(response.sampling_rate)
    f_r = float(response.rotation_frequency)
    if order == 0:
        sig = np.asarray(response.displacement(quantity), dtype=np.float64)
    else:
        sig = np.asarray(response.velocity(quantity), dtype=np.float64)
        if order == 2:
            sig = np.gradient(sig, 1.0 / fs)
    revs_at_start = float(response.time[0]) * f_r
    whole = round(revs_at_start)
    if abs(revs_at_start - whole) < 1e-6:  # the record starts on a revolution (the usual case)
        start = 0.0
    else:
        start = (math.ceil(revs_at_start) - revs_at_start) * fs / f_r
    return sig, fs, f_r, start


def response_window_features(
    response: Response,
    *,
    quantity: str = "x",
    derivative: int = 0,
    window_revolutions: int = 5,
    **indicator_kw: Any,
) -> list[dict[str, float]]:
    """Condition indicators of a simulated response, one row per window of pinion revolutions.

    The teeth are the pinion's (the cracked gear); the revolutions come from the pinion speed.
    Columns as in :func:`gearfault.features.pipeline.window_features`, channel name
    ``quantity`` (with ``"_v"`` or ``"_a"`` appended for derivatives).
    """
    sig, fs, f_r, start = response_signal(response, quantity, derivative)
    name = quantity + ("", "_v", "_a")[derivative]
    return window_features(
        sig,
        RevolutionSource("speed", shaft_frequency=f_r, start=start),
        teeth=int(response.pinion_teeth),
        fs=fs,
        window_revolutions=window_revolutions,
        channels=[name],
        **indicator_kw,
    )
