"""Measured signals: window features of recordings and the leave-one-load-out study.

The same estimators work on features of measured signals, one point per window, trained on
healthy reference windows as the seed paper trains on healthy sections; a window outside the
healthy density is a fault window (``reference="healthy"``).

The SpectraQuest recordings (``/work/shared/data/spectraquest-gfd``: healthy ``h30hzL`` and
broken-tooth ``b30hzL`` files at loads L = 0, 20, 40, 60, 80 %) have no sampling rate and no
tachometer, so everything is in the order domain: the revolution period is estimated from
channel a1 (``RevolutionSource("estimate", min_period=320)``), each record is cut into windows of
``window_revolutions`` periods, and each window gets the 44 indicators of
:func:`gearfault.features.pipeline.window_features` with 160 mesh orders per period and
sidebands 5 orders apart (the line families found in ``docs/notes/features.md``).

Leave-one-load-out: for every load, train on the healthy windows of the *other* loads (one
group per recording, so the estimator's Eps search is a leave-one-recording-out criterion) and
judge the healthy and broken windows of the held-out load; the score is the balanced accuracy
over those windows (mean of the recall of healthy windows and of broken ones).
"""

from __future__ import annotations

import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

__all__ = [
    "DEFAULT_FEATURES",
    "RECORDING_OPTIONS",
    "LoadResult",
    "find_recordings",
    "leave_one_load_out",
    "recording_windows",
]

RECORDING_OPTIONS: dict[str, Any] = {
    "teeth": 160,
    "sideband_spacing": 5,
    "window_revolutions": 4,
    "channels": ["a1"],
    "min_period": 320.0,
    "max_period": None,
    "revolution_source": None,
    "shaft_frequency": None,
    "fs": None,
}
"""Window-feature options for the SpectraQuest recordings (docs/notes/features.md).

``teeth`` mesh order per revolution; ``sideband_spacing`` [orders]; ``window_revolutions``
revolutions per window; ``channels`` channel names; ``revolution_source`` ``"estimate"``
(the period is estimated from the first channel in ``[min_period, max_period]`` [samples]),
``"speed"`` (a known constant ``shaft_frequency`` [Hz] and the sampling rate: ``fs`` [Hz],
or the rate the file states, e.g. a CSV time column) or ``"mesh-phase"`` (the shaft angle
tracked through the phase of the mesh tone around the estimated period, or around the known
speed when ``shaft_frequency`` is given); ``None`` means ``"speed"`` when
``shaft_frequency`` is given, ``"estimate"`` otherwise.  Model files of ``gearfault train
--recordings`` store these options; older ones hold only the first five."""

DEFAULT_FEATURES: tuple[str, ...] = ("a1.sideband_level_factor", "a1.sideband_index")
"""The two indicators that separate healthy from broken windows at every load on channel a1
(AUC 1.00 and ≥ 0.93 in docs/notes/features.md); levels such as RMS also separate but cannot be
told from a gain or mounting change between recordings."""

_NAME = re.compile(r"^(?P<kind>[hb])30hz(?P<load>\d+)\.csv(\.gz)?$")


def find_recordings(directory: str | Path) -> dict[int, dict[str, Path]]:
    """``{load %: {"healthy": path, "broken": path}}`` of the recordings in ``directory``."""
    root = Path(directory)
    if not root.is_dir():
        raise OSError(f"recordings directory {root} does not exist")
    found: dict[int, dict[str, Path]] = {}
    for path in sorted(root.iterdir()):
        m = _NAME.match(path.name)
        if m:
            kind = "healthy" if m["kind"] == "h" else "broken"
            found.setdefault(int(m["load"]), {})[kind] = path
    loads = {k: v for k, v in found.items() if len(v) == 2}
    if not loads:
        raise OSError(f"no pairs of h30hzL / b30hzL recordings in {root}")
    return dict(sorted(loads.items()))


def recording_windows(path: str | Path, options: dict[str, Any] | None = None) -> Any:
    """Window features of one recording as a pandas DataFrame (one row per window).

    Parameters
    ----------
    path : str or Path
        A recording file (CSV, gzip CSV, WAV, NPZ; :mod:`gearfault.features.signals`).
    options : dict, optional
        Any of the keys of :data:`RECORDING_OPTIONS` (the defaults for those not given):
        ``teeth``, ``sideband_spacing`` [orders], ``window_revolutions``, ``channels``, and how
        revolutions are found — ``min_period``/``max_period`` [samples] for the period
        estimate, or ``shaft_frequency`` [Hz] with ``fs`` [Hz] (``fs`` may be left out when
        the file states its sampling rate) for a known speed.

    Raises
    ------
    ValueError
        An unknown option key, a value out of range, a period bracket other than the default
        given with a known speed, or a known speed for a file without a sampling rate and no
        ``fs``.
    """
    import pandas as pd

    from gearfault.features.checks import check_sampling_rate
    from gearfault.features.pipeline import RevolutionSource, file_window_features
    from gearfault.features.signals import probe_recording
    from gearfault.params import check_choice, check_range

    given = dict(options or {})
    unknown = sorted(set(given) - set(RECORDING_OPTIONS))
    if unknown:
        raise ValueError(
            f"recording option {unknown[0]!r} is unknown; allowed: {', '.join(RECORDING_OPTIONS)}"
        )
    opts = {**RECORDING_OPTIONS, **given}
    owner = "recording_options"
    kind = opts["revolution_source"]
    if kind is None:
        kind = "estimate" if opts["shaft_frequency"] is None else "speed"
    kind = check_choice(owner, "revolution_source", kind, ("estimate", "speed", "mesh-phase"))
    fs = None if opts["fs"] is None else check_sampling_rate(opts["fs"], f"{owner}.fs")
    known_speed = kind == "speed" or (kind == "mesh-phase" and opts["shaft_frequency"] is not None)
    if known_speed:
        if opts["shaft_frequency"] is None:
            raise ValueError(
                f"{owner}.revolution_source = 'speed' needs shaft_frequency [Hz]; allowed (0, inf)"
            )
        shaft_frequency = check_range(
            owner, "shaft_frequency", opts["shaft_frequency"], 0.0, lo_open=True, unit="Hz"
        )
        bracket = [  # a copy of the defaults is not a bracket
            k
            for k in ("min_period", "max_period")
            if given.get(k, RECORDING_OPTIONS[k]) != RECORDING_OPTIONS[k]
        ]
        if bracket:
            raise ValueError(
                f"{owner}.{bracket[0]} = {given[bracket[0]]!r} brackets the period estimate; "
                "with a known shaft_frequency the period is fs / shaft_frequency (leave it out)"
            )
        if fs is None and probe_recording(path).sampling_rate is None:
            raise ValueError(
                f"{path} states no sampling rate (no time column, no fs entry); a known shaft "
                f"speed needs {owner}.fs [Hz]"
            )
        source = RevolutionSource(kind, shaft_frequency=shaft_frequency)
    else:
        if opts["shaft_frequency"] is not None:
            raise ValueError(
                f"{owner}.shaft_frequency = {opts['shaft_frequency']!r} needs "
                "revolution_source = 'speed' (or None); it is 'estimate'"
            )
        min_period = check_range(owner, "min_period", opts["min_period"], 2.0, unit="samples")
        max_period = opts["max_period"]
        if max_period is not None:
            max_period = check_range(
                owner, "max_period", max_period, min_period, lo_open=True, unit="samples"
            )
        source = RevolutionSource(kind, min_period=min_period, max_period=max_period)
    channels = opts["channels"]
    rows = list(
        file_window_features(
            path,
            source,
            teeth=opts["teeth"],
            window_revolutions=opts["window_revolutions"],
            channels=[channels] if isinstance(channels, str) else list(channels),
            fs=fs,
            sideband_spacing=opts["sideband_spacing"],
        )
    )
    return pd.DataFrame(rows)


@dataclass(frozen=True)
class LoadResult:
    """Scores of one held-out load.

    Attributes
    ----------
    load : int
        Held-out load [%].
    healthy_windows, broken_windows : int
        Windows judged.
    healthy_recall : float
        Share of healthy windows called periodic (1 − false-alarm rate).
    broken_recall : float
        Share of broken-tooth windows called fault.
    balanced_accuracy : float
        Mean of the two recalls.
    healthy_section, broken_section : str
        Recording-level labels (healthy / faulty).
    """

    load: int
    healthy_windows: int
    broken_windows: int
    healthy_recall: float
    broken_recall: float
    balanced_accuracy: float
    healthy_section: str
    broken_section: str

    def as_dict(self) -> dict[str, Any]:
        """Plain dict."""
        return dict(self.__dict__)


def leave_one_load_out(
    windows: dict[int, dict[str, Any]],
    make_estimator: Callable[[], Any],
    features: Sequence[str] = DEFAULT_FEATURES,
    *,
    log_features: bool = True,
) -> list[LoadResult]:
    """Train on the healthy windows of all loads but one, judge the held-out load's windows.

    Parameters
    ----------
    windows : dict
        ``{load: {"healthy": DataFrame, "broken": DataFrame}}`` from :func:`recording_windows`.
    make_estimator : callable
        Returns an unfitted estimator (``reference="healthy"``).
    features : sequence of str
        Feature columns used as coordinates.
    log_features : bool
        Use the natural logarithm of the (positive) features: ratios of amplitudes spread
        multiplicatively.

    Returns
    -------
    list of LoadResult
    """

    def matrix(frame: Any) -> np.ndarray:
        missing = [c for c in features if c not in frame.columns]
        if missing:
            raise ValueError(f"feature columns {missing} are not in the window features")
        x = frame[list(features)].to_numpy(dtype=np.float64)
        if log_features:
            if np.any(x <= 0):
                raise ValueError("log_features needs positive features")
            x = np.log(x)
        return x

    results = []
    loads = sorted(windows)
    for held in loads:
        parts = [matrix(windows[k]["healthy"]) for k in loads if k != held]
        groups = np.concatenate(
            [
                np.full(p.shape[0], k)
                for p, k in zip(parts, [k for k in loads if k != held], strict=True)
            ]
        )
        est = make_estimator().fit(np.vstack(parts), None, groups)
        h = matrix(windows[held]["healthy"])
        b = matrix(windows[held]["broken"])
        x = np.vstack([h, b])
        g = np.concatenate([np.zeros(h.shape[0], dtype=int), np.ones(b.shape[0], dtype=int)])
        d = est.diagnose(x, g)
        pred = d.point_labels
        h_rec = float(np.mean(pred[: h.shape[0]] == "periodic"))
        b_rec = float(np.mean(pred[h.shape[0] :] == "fault"))
        results.append(
            LoadResult(
                held,
                h.shape[0],
                b.shape[0],
                h_rec,
                b_rec,
                0.5 * (h_rec + b_rec),
                str(d.section_labels[0]),
                str(d.section_labels[1]),
            )
        )
    return results
