"""Measured recordings in: CSV (any delimiter, with or without header, gzip), WAV, NPY, NPZ and
MATLAB ``.mat`` (:mod:`gearfault.features.matfile`).

Every reader returns channels as float64 columns of one array (rows are samples), with their
names and the sampling rate when the file carries one (WAV always; NPZ and MAT with an ``fs``
entry; CSV with a ``time`` column, MAT with a ``time`` vector).  Files are read in chunks
(:func:`iter_recording_chunks`), so a long recording can be processed window by window without
holding it in memory (NPZ and MAT files are loaded whole, then handed out in chunks);
:func:`read_recording` concatenates the chunks for the common case of a file that fits.

Channel names: a CSV header's column names; otherwise ``"0"``, ``"1"``, … (column indices).  A
channel is chosen by name or by index (an ``int`` or a string of digits that is not a name).

Units: samples keep the unit of the file (WAV integer PCM is scaled to full scale ±1); the
sampling rate is in Hz.
"""

from __future__ import annotations

import csv
import functools
import gzip
import math
import os
import warnings
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from gearfault.features.checks import as_signal, check_sampling_rate, rate_from_times
from gearfault.features.matfile import MatChannels, read_mat_channels
from gearfault.fileio import reading
from gearfault.params import ParameterError

__all__ = [
    "DEFAULT_CHUNK_SAMPLES",
    "Recording",
    "RecordingInfo",
    "iter_recording_chunks",
    "probe_recording",
    "read_recording",
    "recording_from_array",
    "resolve_channels",
]

DEFAULT_CHUNK_SAMPLES = 1 << 18
"""Rows read per chunk (262 144): a few MB per channel, small against any machine's memory."""

ChannelKey = int | str

_CSV_SUFFIXES = {".csv", ".txt", ".dat", ".tsv", ".asc"}
_TIME_NAMES = {"t", "time", "time_s", "time [s]", "seconds", "timestamp"}
_FS_KEYS = ("fs", "sampling_rate", "sample_rate")
_DELIMITERS = (",", ";", "\t", "|")


@dataclass(frozen=True)
class RecordingInfo:
    """What a recording holds, learned without reading all of it.

    Attributes
    ----------
    path : str
        The file.
    format : str
        ``"csv"``, ``"wav"``, ``"npy"``, ``"npz"`` or ``"mat"``.
    channels : tuple of str
        Channel names, in file order (a CSV time column is not a channel).
    sampling_rate : float or None
        Sampling rate [Hz] if the file states it, else ``None``.
    n_samples : int or None
        Number of samples if known without reading the data (not for CSV).
    """

    path: str
    format: str
    channels: tuple[str, ...]
    sampling_rate: float | None
    n_samples: int | None


@dataclass(frozen=True)
class Recording:
    """A multichannel recording in memory.

    Attributes
    ----------
    data : ndarray, shape (n_samples, n_channels)
        Samples [unit of the file], float64, every one finite.
    channels : tuple of str
        Names of the columns of ``data``.
    sampling_rate : float or None
        Sampling rate [Hz], ``None`` when neither the file nor the caller gave one (work in the
        order domain then).
    source : str
        Where the data came from (a path, or ``"array"``).
    """

    data: NDArray[np.float64]
    channels: tuple[str, ...]
    sampling_rate: float | None
    source: str

    @property
    def n_samples(self) -> int:
        """Samples per channel."""
        return int(self.data.shape[0])

    def channel(self, key: ChannelKey) -> NDArray[np.float64]:
        """One channel's samples, chosen by name or index."""
        (idx,) = resolve_channels(self.channels, [key], source=self.source)
        return self.data[:, idx]


def resolve_channels(
    available: Sequence[str], requested: Sequence[ChannelKey] | None, *, source: str = "recording"
) -> list[int]:
    """Column indices of the ``requested`` channels (names or indices); all when ``None``.

    Raises
    ------
    ValueError
        A name not present, an index out of range, or a channel asked for twice; the message
        lists the available channels.
    """
    names = list(available)
    if requested is None:
        return list(range(len(names)))
    if len(requested) == 0:
        raise ValueError(f"no channel requested from {source}; available: {', '.join(names)}")
    out: list[int] = []
    for key in requested:
        if isinstance(key, bool):
            raise ValueError(f"channel {key!r} must be a name or an index")
        if isinstance(key, int | np.integer):
            idx = int(key)
            if not -len(names) <= idx < len(names):
                raise ValueError(
                    f"channel index {idx} is out of range for {source}, which has "
                    f"{len(names)} channel(s): {', '.join(names)}"
                )
            idx %= len(names)
        elif isinstance(key, str):
            if key in names:
                idx = names.index(key)
            elif key.strip().lstrip("-").isdigit():
                idx = resolve_channels(names, [int(key.strip())], source=source)[0]
            else:
                raise ValueError(
                    f"channel {key!r} not found in {source}; available: {', '.join(names)}"
                )
        else:
            raise ValueError(f"channel {key!r} must be a name (str) or an index (int)")
        if idx in out:
            raise ValueError(f"channel {names[idx]!r} requested twice from {source}")
        out.append(idx)
    return out


# --------------------------------------------------------------------------------------------
# format detection
# --------------------------------------------------------------------------------------------
def _is_gzip(path: Path) -> bool:
    with open(path, "rb") as fh:
        return fh.read(2) == b"\x1f\x8b"


def _format_of(path: Path) -> str:
    suffixes = [s.lower() for s in path.suffixes]
    if suffixes and suffixes[-1] == ".gz":
        suffixes = suffixes[:-1]
    last = suffixes[-1] if suffixes else ""
    if last in {".wav", ".npy", ".npz", ".mat"}:
        return last[1:]
    if last in _CSV_SUFFIXES or _is_gzip(path):
        return "csv"
    raise ValueError(
        f"{path}: unknown recording format {last or '(no suffix)'!r}; expected .csv/.txt/.tsv "
        "(optionally .gz), .wav, .npy, .npz or .mat"
    )


def recording_format(path: str | os.PathLike[str]) -> str:
    """``"csv"``, ``"wav"``, ``"npy"``, ``"npz"`` or ``"mat"``: how a recording is read (by its
    suffix; a gzip file is a CSV); ``ValueError`` for another suffix."""
    return _format_of(_check_path(path))


def _check_path(path: str | os.PathLike[str]) -> Path:
    p = Path(path)
    if not p.exists():
        raise FileNotFoundError(f"recording {p} does not exist")
    if not p.is_file():
        raise OSError(f"recording {p} is not a file")
    return p


# --------------------------------------------------------------------------------------------
# CSV
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class _CsvLayout:
    sep: str
    has_header: bool
    columns: tuple[str, ...]
    time_column: int | None
    sampling_rate: float | None
    compression: str | None


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _split(line: str, sep: str) -> list[str]:
    if sep == r"\s+":
        return line.split()
    return [f.strip() for f in next(csv.reader([line], delimiter=sep))]


def _sniff_csv(path: Path, delimiter: str | None, header: bool | None) -> _CsvLayout:
    compression = "gzip" if _is_gzip(path) else None
    opener: Any = gzip.open if compression else open
    with opener(path, "rt", encoding="utf-8", errors="replace", newline="") as fh:
        lines = []
        for raw in fh:
            line = raw.strip()
            if line and not line.startswith("#"):
                lines.append(line)
            if len(lines) >= 64:
                break
    if not lines:
        raise ValueError(f"{path}: the file holds no data rows")
    if delimiter is not None:
        if delimiter not in {" ", "whitespace"} and len(delimiter) != 1:
            raise ParameterError(
                "",
                "delimiter",
                f" = {delimiter!r} is not allowed; a CSV field delimiter is one character, or "
                "' ' / 'whitespace' for any run of whitespace",
            )
        sep = r"\s+" if delimiter in {" ", "whitespace"} else delimiter
    else:
        sep = _guess_delimiter(lines)
    first = _split(lines[0], sep)
    has_header = (not all(_is_number(f) for f in first)) if header is None else header
    body = lines[1:] if has_header else lines
    if not body:
        raise ValueError(f"{path}: the file has a header but no data rows")
    width = len(_split(body[0], sep))
    if has_header and len(first) != width:
        raise ValueError(
            f"{path}: the header has {len(first)} column(s) but the first data row has {width}; "
            "give the delimiter explicitly"
        )
    names = tuple(first) if has_header else tuple(str(i) for i in range(width))
    if len(set(names)) != len(names):
        raise ValueError(f"{path}: duplicate column names in the header: {names}")
    time_col = None
    fs = None
    if has_header:
        for i, nm in enumerate(names):
            if nm.strip().lower() in _TIME_NAMES:
                time_col = i
                break
    if time_col is not None:
        fs = _fs_from_times(path, names[time_col], [_split(r, sep)[time_col] for r in body])
    return _CsvLayout(sep, has_header, names, time_col, fs, compression)


def _guess_delimiter(lines: list[str]) -> str:
    best = None
    for d in _DELIMITERS:
        counts = {ln.count(d) for ln in lines}
        if len(counts) == 1 and next(iter(counts)) >= 1:
            best = d
            break
    if best is not None:
        return best
    widths = {len(ln.split()) for ln in lines}
    if len(widths) == 1:
        return r"\s+"
    raise ValueError(
        "cannot tell the CSV delimiter (rows have differing numbers of fields); give it explicitly"
    )


def _fs_from_times(path: Path, name: str, values: list[str]) -> float:
    try:
        t = np.array([float(v) for v in values])
    except ValueError as exc:
        raise ValueError(f"{path}: time column {name!r} is not numeric ({exc})") from None
    return rate_from_times(t, f"{path}: time column {name!r}")


class _TimeCheck:
    """Every step of a CSV time column, chunk by chunk, against the rate its head gave.

    The rate comes from the first rows (:func:`_sniff_csv`); a later gap, jump or reversal
    would cut the synchronous average across the wrong samples, so each step must stay within
    1e-3 of ``1 / fs``, as :func:`~gearfault.features.checks.rate_from_times` asks of the head.
    """

    def __init__(self, path: Path, column: int, name: str, fs: float) -> None:
        self.path, self.column, self.name = path, column, name
        self.step = 1.0 / fs
        self.last: float | None = None

    @classmethod
    def of(cls, path: Path, layout: _CsvLayout) -> _TimeCheck | None:
        if layout.time_column is None or layout.sampling_rate is None:
            return None
        name = layout.columns[layout.time_column]
        return cls(path, layout.time_column, name, layout.sampling_rate)

    def feed(self, column: Any) -> None:
        import pandas as pd

        values = pd.to_numeric(column, errors="coerce").to_numpy(dtype=np.float64)
        rows = np.asarray(column.index)
        bad_value = np.flatnonzero(~np.isfinite(values))
        if bad_value.size:
            row = int(rows[bad_value[0]])
            raise ValueError(
                f"{self.path}: time column {self.name!r} has a missing, non-numeric or "
                f"non-finite value at data row {row}"
            )
        joined = values if self.last is None else np.concatenate(([self.last], values))
        steps = np.diff(joined)
        off = np.flatnonzero(np.abs(steps - self.step) > 1e-3 * self.step)
        if off.size:
            i = int(off[0])  # the step into row i + 1, or into row i after the last chunk's
            row = int(rows[i + 1]) if self.last is None else int(rows[i])
            raise ValueError(
                f"{self.path}: time column {self.name!r} is not uniformly increasing at data "
                f"row {row} (step {steps[off[0]]:g} s, the first rows' {self.step:g} s): a gap "
                "or jump in the recording, or times written with too few digits; resample it "
                "onto a uniform grid, or drop the time column and give fs"
            )
        if values.size:
            self.last = float(values[-1])


def _csv_chunks(
    path: Path, layout: _CsvLayout, cols: list[int], chunk: int
) -> Iterator[NDArray[np.float64]]:
    import pandas as pd

    data_cols = [i for i in range(len(layout.columns)) if i != layout.time_column]
    file_cols = [data_cols[i] for i in cols]
    times = _TimeCheck.of(path, layout)
    reader = pd.read_csv(
        path,
        sep=layout.sep,
        header=0 if layout.has_header else None,
        usecols=file_cols if times is None else [*file_cols, times.column],
        chunksize=chunk,
        compression=layout.compression,
        comment="#",
        skipinitialspace=True,
        engine="c" if layout.sep != r"\s+" else "python",
    )
    names_order = [layout.columns[i] for i in file_cols]
    try:
        for frame in reader:
            if not layout.has_header:
                frame.columns = [str(c) for c in frame.columns]
                frame = frame[[str(i) for i in file_cols]]
            else:
                if times is not None:
                    times.feed(frame[layout.columns[times.column]])
                frame = frame[names_order]
            bad = [c for c, dt in frame.dtypes.items() if dt.kind not in "biuf"]
            if bad:
                col = bad[0]
                vals = pd.to_numeric(frame[col], errors="coerce")
                row = int(np.flatnonzero(vals.isna() & frame[col].notna())[0])
                raise ValueError(
                    f"{path}: column {col!r} holds a non-numeric value "
                    f"{frame[col].iloc[row]!r} (data row {int(frame.index[row])})"
                )
            yield frame.to_numpy(dtype=np.float64)
    except pd.errors.ParserError as exc:
        raise ValueError(f"{path}: malformed CSV ({' '.join(str(exc).split())})") from None


# --------------------------------------------------------------------------------------------
# WAV, NPY, NPZ
# --------------------------------------------------------------------------------------------
def _wav_read(path: Path) -> tuple[float, NDArray[Any]]:
    from scipy.io import wavfile

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", wavfile.WavFileWarning)
        try:
            rate, data = wavfile.read(path, mmap=True)
        except ValueError:
            try:
                rate, data = wavfile.read(path)
            except ValueError as exc:
                reason = " ".join(str(exc).split())
                raise ValueError(f"{path}: not readable as a WAV file ({reason})") from exc
    for w in caught:
        if "prematurely" in str(w.message):  # scipy returns what it read: a torso
            raise ValueError(f"{path}: the WAV file is truncated ({w.message})")
        warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    return float(rate), data


def _wav_scale(block: NDArray[Any]) -> NDArray[np.float64]:
    kind, size = block.dtype.kind, block.dtype.itemsize
    if kind == "f":
        return np.asarray(block, dtype=np.float64)
    if kind == "u":  # 8-bit PCM is unsigned, centred on 128
        return (np.asarray(block, dtype=np.float64) - 128.0) / 128.0
    return np.asarray(block, dtype=np.float64) / float(2 ** (8 * size - 1))


def _npz_layout(path: Path) -> tuple[list[str], list[str], float | None, bool]:
    """(array keys, channel names, fs, single 2-D array?) of an NPZ file."""
    with np.load(path, allow_pickle=False) as z:
        keys = list(z.files)
        fs = None
        for k in _FS_KEYS:
            if k in keys and z[k].ndim == 0:
                fs = float(z[k])
                if not (math.isfinite(fs) and fs > 0):
                    raise ValueError(
                        f"{path}: {k} = {fs:g} is not a sampling rate; expected > 0 Hz"
                    )
        names_key = "channels" if "channels" in keys and z["channels"].dtype.kind == "U" else None
        arrays = [k for k in keys if k not in _FS_KEYS and k != names_key]
        if not arrays:
            raise ValueError(f"{path}: the NPZ file holds no signal array")
        two_d = [k for k in arrays if z[k].ndim == 2]
        if len(arrays) == 1 and two_d:
            width = z[arrays[0]].shape[1]
            names = (
                [str(s) for s in z[names_key]]
                if names_key and z[names_key].size == width
                else [str(i) for i in range(width)]
            )
            return arrays, names, fs, True
        if two_d:
            raise ValueError(
                f"{path}: give either one 2-D array (samples × channels) or 1-D arrays, "
                f"one per channel; found 2-D {two_d} among {arrays}"
            )
        lengths = {k: z[k].shape[0] for k in arrays}
        if len(set(lengths.values())) != 1:
            raise ValueError(f"{path}: the channel arrays differ in length: {lengths}")
        return arrays, list(arrays), fs, False


def _mat_cached(p: Path) -> MatChannels:
    """:func:`read_mat_channels` of ``p``, read once for a probe and the read that follows."""
    st = p.stat()
    return _mat_read(str(p.resolve()), st.st_mtime_ns, st.st_size)


@functools.lru_cache(maxsize=1)
def _mat_read(path: str, mtime_ns: int, size: int) -> MatChannels:
    names, data, fs = read_mat_channels(path)
    data.setflags(write=False)  # shared by the cache: callers get copies or read-only views
    return names, data, fs


# --------------------------------------------------------------------------------------------
# public readers
# --------------------------------------------------------------------------------------------
def probe_recording(
    path: str | os.PathLike[str], *, delimiter: str | None = None, header: bool | None = None
) -> RecordingInfo:
    """Learn a recording's format, channels and sampling rate (if stated) without reading it.

    Parameters
    ----------
    path : path-like
        The file (``.csv``/``.txt``/``.tsv``, optionally ``.gz``; ``.wav``; ``.npy``; ``.npz``;
        ``.mat``, MATLAB v4–v7, and v7.3 with h5py installed).
    delimiter : str, optional
        CSV field delimiter; guessed from the first rows when ``None`` (``,`` ``;`` tab ``|``
        or whitespace).  ``" "`` means any run of whitespace.
    header : bool, optional
        Whether the CSV's first row is a header; guessed when ``None`` (a header has a field
        that is not a number).
    """
    p = _check_path(path)
    with reading(p, "a recording"):
        return _probe(p, delimiter, header)


def _probe(p: Path, delimiter: str | None, header: bool | None) -> RecordingInfo:
    fmt = _format_of(p)
    if fmt == "csv":
        lay = _sniff_csv(p, delimiter, header)
        chans = tuple(c for i, c in enumerate(lay.columns) if i != lay.time_column)
        if not chans:
            raise ValueError(f"{p}: no data column besides the time column")
        return RecordingInfo(str(p), fmt, chans, lay.sampling_rate, None)
    if fmt == "wav":
        rate, data = _wav_read(p)
        width = 1 if data.ndim == 1 else data.shape[1]
        return RecordingInfo(
            str(p), fmt, tuple(str(i) for i in range(width)), rate, int(data.shape[0])
        )
    if fmt == "npy":
        arr = np.load(p, mmap_mode="r", allow_pickle=False)
        if arr.ndim not in (1, 2):
            raise ValueError(
                f"{p}: expected a 1-D or 2-D (samples × channels) array, got {arr.shape}"
            )
        width = 1 if arr.ndim == 1 else arr.shape[1]
        return RecordingInfo(str(p), fmt, tuple(str(i) for i in range(width)), None, arr.shape[0])
    if fmt == "mat":
        mat_names, mat_data, mat_fs = _mat_cached(p)
        return RecordingInfo(str(p), fmt, mat_names, mat_fs, int(mat_data.shape[0]))
    arrays, names, fs, _ = _npz_layout(p)
    with np.load(p, allow_pickle=False) as z:
        n = int(z[arrays[0]].shape[0])
    return RecordingInfo(str(p), fmt, tuple(names), fs, n)


def iter_recording_chunks(
    path: str | os.PathLike[str],
    channels: Sequence[ChannelKey] | None = None,
    *,
    chunk_samples: int = DEFAULT_CHUNK_SAMPLES,
    delimiter: str | None = None,
    header: bool | None = None,
) -> Iterator[NDArray[np.float64]]:
    """Yield a recording's chosen channels as blocks of at most ``chunk_samples`` rows.

    Every block is checked for NaN or infinite samples (the error names the channel and the
    sample index in the whole file).  Parameters are those of :func:`probe_recording`, plus
    ``channels`` (names or indices; all when ``None``) and ``chunk_samples`` (rows per block).
    """
    if isinstance(chunk_samples, bool) or not isinstance(chunk_samples, int) or chunk_samples < 1:
        raise ParameterError(
            "", "chunk_samples", f" must be a positive whole number, got {chunk_samples!r}"
        )
    info = probe_recording(path, delimiter=delimiter, header=header)
    p = Path(info.path)
    cols = resolve_channels(info.channels, channels, source=str(p))
    names = [info.channels[i] for i in cols]
    offset = 0
    with reading(p, "a recording"):
        for block in _raw_chunks(p, info, cols, chunk_samples, delimiter, header):
            _check_block_finite(block, names, offset, p)
            offset += block.shape[0]
            yield block
    if offset == 0:
        raise ValueError(f"{p}: the recording holds no samples")


def _raw_chunks(
    p: Path,
    info: RecordingInfo,
    cols: list[int],
    chunk: int,
    delimiter: str | None,
    header: bool | None,
) -> Iterator[NDArray[np.float64]]:
    if info.format == "csv":
        yield from _csv_chunks(p, _sniff_csv(p, delimiter, header), cols, chunk)
    elif info.format == "wav":
        _, data = _wav_read(p)
        data2 = data.reshape(data.shape[0], -1)
        for s in range(0, data2.shape[0], chunk):
            yield _wav_scale(data2[s : s + chunk, cols])
    elif info.format == "npy":
        arr = np.load(p, mmap_mode="r", allow_pickle=False)
        if arr.dtype.kind not in "biuf":
            raise ValueError(f"{p}: the array holds {arr.dtype}, not real numbers")
        arr2 = arr.reshape(arr.shape[0], -1)
        for s in range(0, arr2.shape[0], chunk):
            yield np.asarray(arr2[s : s + chunk, cols], dtype=np.float64)
    elif info.format == "mat":
        data = _mat_cached(p)[1]
        for s in range(0, data.shape[0], chunk):
            yield data[s : s + chunk, cols]
    else:
        arrays, _, _, single = _npz_layout(p)
        with np.load(p, allow_pickle=False) as z:
            if single:
                arr2 = z[arrays[0]]
                if arr2.dtype.kind not in "biuf":
                    raise ValueError(f"{p}: array {arrays[0]!r} holds {arr2.dtype}, not numbers")
                full = np.asarray(arr2[:, cols], dtype=np.float64)
            else:
                for i in cols:
                    if z[arrays[i]].dtype.kind not in "biuf":
                        raise ValueError(f"{p}: array {arrays[i]!r} holds {z[arrays[i]].dtype}")
                full = np.column_stack([np.asarray(z[arrays[i]], dtype=np.float64) for i in cols])
        for s in range(0, full.shape[0], chunk):
            yield full[s : s + chunk]


def _check_block_finite(
    block: NDArray[np.float64], names: list[str], offset: int, path: Path
) -> None:
    finite = np.isfinite(block)
    if finite.all():
        return
    for j, nm in enumerate(names):
        bad = np.flatnonzero(~finite[:, j])
        if bad.size:
            kinds = "NaN" if np.isnan(block[bad, j]).any() else "inf"
            raise ValueError(
                f"{path}: channel {nm!r} has a non-finite sample ({kinds}, empty cell?) at sample "
                f"{offset + int(bad[0])}"
            )


def read_recording(
    path: str | os.PathLike[str],
    channels: Sequence[ChannelKey] | None = None,
    *,
    fs: float | None = None,
    delimiter: str | None = None,
    header: bool | None = None,
    chunk_samples: int = DEFAULT_CHUNK_SAMPLES,
) -> Recording:
    """Read a whole recording (chosen channels) into memory, validated.

    Parameters
    ----------
    path : path-like
        The file; see :func:`probe_recording` for formats.
    channels : sequence of str or int, optional
        Channel names or indices; all channels when ``None``.
    fs : float, optional
        Sampling rate [Hz].  Overrides none: if the file states a rate and ``fs`` differs by
        more than 1e-6 relative, that is an error (one of them is wrong).
    delimiter, header, chunk_samples
        As in :func:`iter_recording_chunks`.

    Raises
    ------
    ValueError
        Unknown format, a missing channel, non-numeric or non-finite samples, a constant
        channel, an impossible ``fs``.
    FileNotFoundError
        The file does not exist.
    """
    info = probe_recording(path, delimiter=delimiter, header=header)
    cols = resolve_channels(info.channels, channels, source=info.path)
    names = tuple(info.channels[i] for i in cols)
    blocks = list(
        iter_recording_chunks(
            path, cols, chunk_samples=chunk_samples, delimiter=delimiter, header=header
        )
    )
    data = np.concatenate(blocks, axis=0) if len(blocks) > 1 else blocks[0]
    for j, nm in enumerate(names):
        as_signal(data[:, j], f"{info.path}: channel {nm!r}")
    rate = info.sampling_rate
    if fs is not None:
        fs = check_sampling_rate(fs)
        if rate is not None and not math.isclose(fs, rate, rel_tol=1e-6):
            raise ValueError(
                f"fs = {fs:g} Hz contradicts the sampling rate {rate:g} Hz stated by {info.path}"
            )
        rate = fs
    return Recording(np.ascontiguousarray(data), names, rate, info.path)


def recording_from_array(
    data: Any, fs: float | None = None, channels: Sequence[str] | None = None
) -> Recording:
    """Wrap an in-memory array (samples × channels, or 1-D) as a validated :class:`Recording`.

    ``data`` [any unit]; ``fs`` is the sampling rate [Hz], if known.
    """
    arr = as_signal(data, "data", allow_2d=True)
    arr2 = arr.reshape(arr.shape[0], -1)
    names = tuple(channels) if channels is not None else tuple(str(i) for i in range(arr2.shape[1]))
    if len(names) != arr2.shape[1]:
        raise ValueError(f"{len(names)} channel names given for {arr2.shape[1]} column(s)")
    rate = None if fs is None else check_sampling_rate(fs)
    return Recording(np.ascontiguousarray(arr2), names, rate, "array")
