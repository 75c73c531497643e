"""Checks shared by the recording commands (``features``, ``train --recordings``, ``diagnose``).

How revolutions are found is given on the command line as a shaft speed ``--rpm`` [r/min]
with the sampling rate ``--fs`` [Hz] — or the rate the file states (a CSV ``time`` column, a
WAV header, an NPZ ``fs`` entry) — or as a bracket ``--min-period``/``--max-period``
[samples] of the period estimate.  Every error names the flag, the value and the allowed
range, in one line (the CLI turns the ``ValueError`` into ``gearfault: error: …``, exit 2).
"""

from __future__ import annotations

import math
from pathlib import Path

__all__ = [
    "checked_fs",
    "checked_period_bracket",
    "rpm_to_shaft_frequency",
    "stated_sampling_rate",
]

_MAX_FS = 1e9
"""Highest sampling rate accepted [Hz] (the bound of gearfault.features.checks)."""


def rpm_to_shaft_frequency(rpm: float, flag: str = "--rpm", fs: float | None = None) -> float:
    """Shaft frequency [Hz] of a speed ``rpm`` [r/min] given as ``flag``; finite and > 0, and
    when the sampling rate ``fs`` [Hz] is known, at most fs/4 (a revolution spans ≥ 4 samples),
    said in r/min."""
    if not (math.isfinite(rpm) and rpm > 0):
        raise ValueError(f"{flag} = {rpm:g} is out of range; allowed (0, inf) r/min")
    if fs is not None and math.isfinite(fs) and fs > 0 and rpm / 60.0 > fs / 4.0:
        raise ValueError(
            f"{flag} = {rpm:g} is out of range for a sampling rate of {fs:g} Hz (a revolution "
            f"must span at least 4 samples); allowed (0, {fs * 15.0:g}] r/min"
        )
    return rpm / 60.0


def checked_fs(fs: float | None, flag: str = "--fs") -> float | None:
    """A sampling rate [Hz] given as ``flag`` (``None`` passes): finite, in (0, 1e9] Hz."""
    if fs is None:
        return None
    if not (math.isfinite(fs) and 0.0 < fs <= _MAX_FS):
        raise ValueError(f"{flag} = {fs:g} Hz is out of range; allowed (0, {_MAX_FS:g}] Hz")
    return float(fs)


def checked_period_bracket(
    min_period: float | None, max_period: float | None
) -> tuple[float | None, float | None]:
    """``--min-period``/``--max-period`` [samples]: min ≥ 2 samples, max > min (and > 2)."""
    if min_period is not None and not (math.isfinite(min_period) and min_period >= 2.0):
        raise ValueError(
            f"--min-period = {min_period:g} samples is out of range; allowed [2, inf) samples"
        )
    if max_period is not None:
        low = 2.0 if min_period is None else min_period
        if not (math.isfinite(max_period) and max_period > low):
            raise ValueError(
                f"--max-period = {max_period:g} samples is out of range; allowed "
                f"({low:g}, inf) samples (above --min-period)"
            )
    return min_period, max_period


def stated_sampling_rate(
    path: str | Path, *, delimiter: str | None = None, header: bool | None = None
) -> float | None:
    """The sampling rate [Hz] a recording states itself (CSV time column, WAV, NPZ ``fs``).

    ``delimiter`` and ``header`` as in :func:`gearfault.features.signals.probe_recording`.
    """
    from gearfault.features.signals import probe_recording

    return probe_recording(path, delimiter=delimiter, header=header).sampling_rate
