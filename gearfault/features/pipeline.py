"""Condition indicators window by window: N revolutions per window, one row per window.

The same engine serves an in-memory array (:func:`window_features`) and a file read in chunks
(:func:`file_window_features`): samples stream through a buffer that never holds much more
than one window, so a recording longer than memory is processed in constant space.

Revolutions come from one of (:class:`RevolutionSource`):

- a known constant shaft frequency [Hz] with the sampling rate [Hz];
- a known constant period [samples] (order domain);
- a tachometer channel (pulses found in a streaming pass over that channel only);
- a period estimated from the signal (:func:`gearfault.features.speed.revolution_period` on
  the first ``estimate_samples`` samples of the first chosen channel, searched from
  ``2·teeth`` samples up; ``teeth`` mesh periods when the signal repeats as well one mesh
  period off), assumed constant after;
- the shaft angle tracked through the phase of a mesh harmonic of the first chosen channel
  (``"mesh-phase"``, :mod:`gearfault.features.order_tracking`: tacholess order tracking, for
  a drifting or fluctuating speed), around a nominal period that is known (``period``, or
  ``shaft_frequency`` with the sampling rate) or estimated as for ``"estimate"``.  The whole
  channel is read for it.

Each row holds ``window``, ``start_sample``, ``stop_sample`` (fractional sample positions of
the first and last revolution mark), ``revolutions``, ``period_samples``, ``shaft_frequency_hz``
(``nan`` without a sampling rate) and, per channel ``ch``, the columns ``ch.<indicator>`` of
:func:`gearfault.features.indicators.condition_indicators` plus ``ch.raw_rms``,
``ch.raw_kurtosis``, ``ch.raw_crest_factor`` (of the raw window, mean removed) and
``ch.synchronous_fraction`` (variance of the TSA over variance of the raw window: the share
of the signal locked to the shaft; not a literature indicator).
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from gearfault.features.checks import (
    MIN_REVOLUTIONS,
    as_signal,
    check_sampling_rate,
    check_shaft_frequency,
    check_teeth,
)
from gearfault.features.indicators import condition_indicators, crest_factor, kurtosis, rms
from gearfault.features.order_tracking import DEFAULT_HALF_BAND, marks_from_mesh_phase
from gearfault.features.signals import (
    DEFAULT_CHUNK_SAMPLES,
    ChannelKey,
    iter_recording_chunks,
    probe_recording,
    resolve_channels,
)
from gearfault.features.speed import (
    PulseDetector,
    RevolutionMarks,
    revolution_period,
)
from gearfault.features.tsa import end_tolerance, snap_period, time_synchronous_average
from gearfault.params import check_choice, check_int, check_range

__all__ = [
    "RevolutionSource",
    "file_window_features",
    "window_features",
]

_MARGIN = 16  # samples kept beyond each window edge for the interpolating spline
_KINDS = ("speed", "period", "tachometer", "estimate", "mesh-phase")


@dataclass(frozen=True)
class RevolutionSource:
    """How the revolutions of a recording are found.

    Attributes
    ----------
    kind : str
        ``"speed"`` (needs ``shaft_frequency`` and a sampling rate), ``"period"`` (needs
        ``period``), ``"tachometer"`` (needs ``tach_channel``), ``"estimate"`` or
        ``"mesh-phase"`` (the nominal period from ``period``, or ``shaft_frequency`` with the
        sampling rate, else estimated).
    shaft_frequency : float, optional
        Shaft frequency [Hz].
    period : float, optional
        Revolution period [samples].
    tach_channel : str or int, optional
        Tachometer channel (name or index in the file).
    pulses_per_revolution : int
        Tachometer pulses per revolution.
    threshold : float, optional
        Tachometer trigger level [unit of the tachometer channel]; default mid-range of the
        channel.
    min_period, max_period : float, optional
        Search range [samples] for ``"estimate"``; ``min_period`` defaults to ``2 · teeth``
        (a revolution holds ``teeth`` mesh periods of at least 2 samples each), which keeps
        the estimator off the tooth-mesh period.
    estimate_samples : int
        Samples used for ``"estimate"`` (from the start of the record, first chosen channel).
    harmonic : int
        Mesh harmonic tracked by ``"mesh-phase"``, ≥ 1.
    half_band : float
        Half width of the ``"mesh-phase"`` band-pass [shaft orders], in (0, 1].
    start : float
        Sample position of the first revolution start for ``"speed"``/``"period"``
        [samples].
    """

    kind: str
    shaft_frequency: float | None = None
    period: float | None = None
    tach_channel: ChannelKey | None = None
    pulses_per_revolution: int = 1
    threshold: float | None = None
    min_period: float | None = None
    max_period: float | None = None
    estimate_samples: int = 1 << 20
    harmonic: int = 1
    half_band: float = DEFAULT_HALF_BAND
    start: float = 0.0

    def __post_init__(self) -> None:
        check_choice("RevolutionSource", "kind", self.kind, _KINDS)
        if self.kind == "speed" and self.shaft_frequency is None:
            raise ValueError("RevolutionSource(kind='speed') needs shaft_frequency [Hz]")
        if self.kind == "period":
            if self.period is None:
                raise ValueError("RevolutionSource(kind='period') needs period [samples]")
            check_range("RevolutionSource", "period", self.period, 4.0, unit="samples")
        if self.kind == "tachometer" and self.tach_channel is None:
            raise ValueError("RevolutionSource(kind='tachometer') needs tach_channel")
        check_int("RevolutionSource", "pulses_per_revolution", self.pulses_per_revolution, 1)
        check_int("RevolutionSource", "estimate_samples", self.estimate_samples, 64)
        check_int("RevolutionSource", "harmonic", self.harmonic, 1)
        check_range("RevolutionSource", "half_band", self.half_band, 0.0, 1.0, lo_open=True)
        if self.kind == "mesh-phase" and self.period is not None:
            check_range("RevolutionSource", "period", self.period, 4.0, unit="samples")
        check_range("RevolutionSource", "start", self.start, 0.0, unit="samples")


@dataclass(frozen=True)
class _Options:
    teeth: int
    window_revolutions: int
    samples_per_revolution: int | None
    indicator_kw: dict[str, Any]


def _window_row(
    block: NDArray[np.float64],
    names: Sequence[str],
    marks: RevolutionMarks,
    opts: _Options,
) -> dict[str, float]:
    row: dict[str, float] = {}
    first = math.floor(marks.positions[0])
    last = math.ceil(marks.positions[-1])
    for j, name in enumerate(names):
        x = as_signal(block[:, j], f"channel {name!r}")
        tsa = time_synchronous_average(x, marks, opts.samples_per_revolution)
        ind = condition_indicators(tsa, opts.teeth, **opts.indicator_kw)
        raw = x[first : min(last, x.size)]
        raw = raw - raw.mean()
        for key, val in ind.items():
            row[f"{name}.{key}"] = val
        row[f"{name}.raw_rms"] = rms(raw)
        row[f"{name}.raw_kurtosis"] = kurtosis(raw)
        row[f"{name}.raw_crest_factor"] = crest_factor(raw)
        row[f"{name}.synchronous_fraction"] = float(np.var(tsa.average) / np.var(raw))
    return row


def _stream_windows(
    chunks: Iterable[NDArray[np.float64]],
    mark_at: Callable[[int], float | None],
    ppr: int,
    names: Sequence[str],
    opts: _Options,
    fs: float | None,
    source: str,
) -> Iterator[dict[str, float]]:
    """Cut the chunk stream into windows of whole revolutions and compute each row."""
    per_window = opts.window_revolutions * ppr
    width = len(names)
    buf = np.empty((0, width))
    buf_start = 0
    w = 0
    it = iter(chunks)
    eof = False
    while True:
        k0, k1 = w * per_window, (w + 1) * per_window
        p0, p1 = mark_at(k0), mark_at(k1)
        if p0 is None or p1 is None:
            return
        need_end = math.ceil(p1) + _MARGIN
        while buf_start + buf.shape[0] < need_end and not eof:
            try:
                chunk = next(it)
            except StopIteration:
                eof = True
                break
            buf = np.concatenate((buf, chunk.reshape(chunk.shape[0], -1)), axis=0)
        buf_end = buf_start + buf.shape[0]
        if p1 > buf_end + end_tolerance(buf_end):
            return  # the file ended inside this window
        lo = max(buf_start, math.floor(p0) - _MARGIN)
        hi = min(buf_end, need_end)
        block = buf[lo - buf_start : hi - buf_start]
        pos: list[float] = []
        for k in range(k0, k1 + 1):
            pk = mark_at(k)
            if pk is None:
                return
            pos.append(pk - lo)
        marks = RevolutionMarks(np.array(pos), ppr, source)
        row: dict[str, float] = {
            "window": float(w),
            "start_sample": p0,
            "stop_sample": p1,
            "revolutions": float(opts.window_revolutions),
            "period_samples": marks.mean_period,
            "shaft_frequency_hz": fs / marks.mean_period if fs else float("nan"),
        }
        row.update(_window_row(block, names, marks, opts))
        yield row
        w += 1
        keep_from = max(buf_start, math.floor(p1) - _MARGIN)
        buf = buf[keep_from - buf_start :]
        buf_start = keep_from


def _options(
    teeth: int, window_revolutions: int, samples_per_revolution: int | None, kw: dict[str, Any]
) -> _Options:
    return _Options(
        teeth=check_teeth(teeth),
        window_revolutions=check_int("", "window_revolutions", window_revolutions, 1),
        samples_per_revolution=None
        if samples_per_revolution is None
        else check_int("", "samples_per_revolution", samples_per_revolution, 4),
        indicator_kw=dict(kw),
    )


def _constant_marks(start: float, period: float) -> Callable[[int], float | None]:
    return lambda k: start + k * period


def _list_marks(positions: NDArray[np.float64]) -> Callable[[int], float | None]:
    def at(k: int) -> float | None:
        return float(positions[k]) if k < positions.size else None

    return at


def window_features(
    data: ArrayLike,
    source: RevolutionSource,
    *,
    teeth: int,
    window_revolutions: int = 10,
    fs: float | None = None,
    channels: Sequence[str] | None = None,
    tachometer: ArrayLike | None = None,
    samples_per_revolution: int | None = None,
    **indicator_kw: Any,
) -> list[dict[str, float]]:
    """Indicators of an in-memory signal, one row (dict) per window of whole revolutions.

    Parameters
    ----------
    data : array_like, shape (n,) or (n, channels)
        Samples [any unit].
    source : RevolutionSource
        How revolutions are found; for ``"tachometer"`` pass the channel as ``tachometer``.
    teeth : int
        Mesh order per revolution z.
    window_revolutions : int
        Revolutions per window (non-overlapping; a partial last window is dropped).
    fs : float, optional
        Sampling rate [Hz]; needed for ``"speed"``.
    channels : sequence of str, optional
        Column names (default ``"0"``, ``"1"``, …).
    tachometer : array_like, optional
        The tachometer samples [any unit], same length as ``data``.
    samples_per_revolution : int, optional
        TSA length (default: floor of the period).
    **indicator_kw
        Passed to :func:`gearfault.features.indicators.condition_indicators`.
    """
    arr = as_signal(data, "data", allow_2d=True)
    arr2 = arr.reshape(arr.shape[0], -1)
    names = list(channels) if channels is not None else [str(i) for i in range(arr2.shape[1])]
    if len(names) != arr2.shape[1]:
        raise ValueError(f"{len(names)} channel names given for {arr2.shape[1]} column(s)")
    opts = _options(teeth, window_revolutions, samples_per_revolution, indicator_kw)
    tach = None if tachometer is None else as_signal(tachometer, "tachometer")
    if tach is not None and source.kind == "tachometer" and tach.size != arr2.shape[0]:
        raise ValueError(
            f"tachometer has {tach.size} samples and data {arr2.shape[0]}: they must be the "
            "same length (one tachometer sample per data sample)"
        )
    mark_at, ppr, rate = _marks_for(
        source,
        fs,
        teeth=opts.teeth,
        n_samples=arr2.shape[0],
        head=arr2,
        tach_blocks=None if tach is None else [tach],
    )
    _require_one_window(mark_at, ppr, opts, arr2.shape[0])
    return list(_stream_windows([arr2], mark_at, ppr, names, opts, rate, source.kind))


def _marks_for(
    source: RevolutionSource,
    fs: float | None,
    *,
    teeth: int,
    n_samples: int | None,
    head: NDArray[np.float64] | None,
    tach_blocks: Iterable[NDArray[np.float64]] | None,
    tach_range: tuple[float, float] | None = None,
) -> tuple[Callable[[int], float | None], int, float | None]:
    rate = None if fs is None else check_sampling_rate(fs)
    if source.kind == "speed":
        if rate is None:
            raise ValueError("a shaft speed needs the sampling rate: give fs")
        f_r = check_shaft_frequency(source.shaft_frequency, rate)  # type: ignore[arg-type]
        return _constant_marks(source.start, rate / f_r), 1, rate
    if source.kind == "period":
        return _constant_marks(source.start, float(source.period)), 1, rate  # type: ignore[arg-type]
    if source.kind == "estimate":
        if head is None:
            raise ValueError("period estimation needs the first samples of the signal")
        return _constant_marks(0.0, _estimated_period(source, head, teeth)), 1, rate
    if source.kind == "mesh-phase":
        if head is None:
            raise ValueError("mesh-phase tracking needs the first chosen channel's samples")
        if source.period is not None:
            nominal = float(source.period)
        elif source.shaft_frequency is not None:
            if rate is None:
                raise ValueError("a shaft speed needs the sampling rate: give fs")
            nominal = rate / check_shaft_frequency(source.shaft_frequency, rate)
        else:
            nominal = _estimated_period(source, head, teeth)
        marks = marks_from_mesh_phase(
            head[:, 0], teeth, nominal, harmonic=source.harmonic, half_band=source.half_band
        )
        return _list_marks(marks.positions), 1, rate
    if tach_blocks is None:
        raise ValueError("kind='tachometer' needs the tachometer channel's samples")
    blocks = list(tach_blocks) if tach_range is None else tach_blocks
    if tach_range is None:
        lo = min(float(np.min(b)) for b in blocks)
        hi = max(float(np.max(b)) for b in blocks)
    else:
        lo, hi = tach_range
    if not hi > lo:
        raise ValueError(f"tachometer channel is constant (every sample = {lo:g})")
    det = PulseDetector.for_range(lo, hi, threshold=source.threshold)
    found = [det.feed(b) for b in blocks]
    positions = np.concatenate(found) if found else np.empty(0)
    ppr = source.pulses_per_revolution
    if positions.size < MIN_REVOLUTIONS * ppr + 1:
        raise ValueError(
            f"tachometer has {positions.size} pulse(s), fewer than the "
            f"{MIN_REVOLUTIONS * ppr + 1} needed for {MIN_REVOLUTIONS} revolutions at {ppr} "
            f"pulse(s) per revolution (threshold {det.threshold:g})"
        )
    RevolutionMarks(positions, ppr, "tachometer")  # validates monotonic positions
    return _list_marks(positions), ppr, rate


def _estimated_period(source: RevolutionSource, head: NDArray[np.float64], teeth: int) -> float:
    return snap_period(
        revolution_period(
            head[: source.estimate_samples, 0],
            teeth,
            min_period=2.0 * teeth if source.min_period is None else source.min_period,
            max_period=source.max_period,
        ).period
    )


def _require_one_window(
    mark_at: Callable[[int], float | None], ppr: int, opts: _Options, n_samples: int | None
) -> None:
    end = mark_at(opts.window_revolutions * ppr)
    first = mark_at(0)
    if (
        end is None
        or first is None
        or (n_samples is not None and end > n_samples + end_tolerance(n_samples))
    ):
        period = None
        if first is not None and mark_at(ppr) is not None:
            period = float(mark_at(ppr)) - first  # type: ignore[arg-type]
        per = f" of {period:.6g} samples" if period else ""
        have = f"{n_samples} samples" if n_samples is not None else "the recording"
        raise ValueError(
            f"{have} hold fewer than one window of {opts.window_revolutions} revolutions{per}; "
            "use shorter windows (fewer revolutions each) or a longer recording"
        )


def file_window_features(
    path: str | os.PathLike[str],
    source: RevolutionSource,
    *,
    teeth: int,
    window_revolutions: int = 10,
    channels: Sequence[ChannelKey] | None = None,
    fs: float | None = None,
    samples_per_revolution: int | None = None,
    chunk_samples: int = DEFAULT_CHUNK_SAMPLES,
    delimiter: str | None = None,
    header: bool | None = None,
    **indicator_kw: Any,
) -> Iterator[dict[str, float]]:
    """Indicators of a recording file, one row per window, reading the file in chunks.

    Parameters are those of :func:`window_features`, plus the reader's (``channels`` by name
    or index — default every channel except the tachometer —, ``chunk_samples``,
    ``delimiter``, ``header``; see :func:`gearfault.features.signals.read_recording`).  ``fs``
    overrides nothing: it must agree with a rate the file states.
    """
    info = probe_recording(path, delimiter=delimiter, header=header)
    rate = info.sampling_rate
    if fs is not None:
        fs = check_sampling_rate(fs)
        if rate is not None and not math.isclose(fs, rate, rel_tol=1e-6):
            raise ValueError(
                f"fs = {fs:g} Hz contradicts the sampling rate {rate:g} Hz stated by {info.path}"
            )
        rate = fs
    opts = _options(teeth, window_revolutions, samples_per_revolution, indicator_kw)
    tach_idx = None
    if source.kind == "tachometer":
        (tach_idx,) = resolve_channels(info.channels, [source.tach_channel], source=info.path)  # type: ignore[list-item]
    if channels is None:
        cols = [i for i in range(len(info.channels)) if i != tach_idx]
        if not cols:
            raise ValueError(f"{info.path} has no channel besides the tachometer")
    else:
        cols = resolve_channels(info.channels, channels, source=info.path)
    names = [info.channels[i] for i in cols]
    reader_kw: dict[str, Any] = {
        "chunk_samples": chunk_samples,
        "delimiter": delimiter,
        "header": header,
    }

    def data_chunks() -> Iterator[NDArray[np.float64]]:
        return iter_recording_chunks(path, cols, **reader_kw)

    head = None
    if source.kind == "mesh-phase":  # the whole first chosen channel
        head = np.concatenate([b[:, :1] for b in data_chunks()], axis=0)
    elif source.kind == "estimate":
        parts, got = [], 0
        for block in data_chunks():
            parts.append(block)
            got += block.shape[0]
            if got >= source.estimate_samples:
                break
        head = np.concatenate(parts, axis=0)
    tach_blocks = None
    tach_range = None
    if tach_idx is not None:
        lo, hi = math.inf, -math.inf
        for block in iter_recording_chunks(path, [tach_idx], **reader_kw):
            lo, hi = min(lo, float(block.min())), max(hi, float(block.max()))
        tach_range = (lo, hi)
        tach_blocks = (b[:, 0] for b in iter_recording_chunks(path, [tach_idx], **reader_kw))
    mark_at, ppr, rate = _marks_for(
        source,
        rate,
        teeth=opts.teeth,
        n_samples=info.n_samples,
        head=head,
        tach_blocks=tach_blocks,
        tach_range=tach_range,
    )
    _require_one_window(mark_at, ppr, opts, info.n_samples)
    produced = 0
    for row in _stream_windows(data_chunks(), mark_at, ppr, names, opts, rate, source.kind):
        produced += 1
        yield row
    if produced == 0:
        raise ValueError(
            f"{info.path} holds fewer than one window of {opts.window_revolutions} revolutions; "
            "use shorter windows (fewer revolutions each) or a longer recording"
        )
