"""Reading recordings: every format round-trips exactly; every defect gives its own error."""

from __future__ import annotations

import gzip
from pathlib import Path

import numpy as np
import pytest
from recordings import RECORDINGS as SPECTRAQUEST
from scipy.io import wavfile

from gearfault.features.checks import (
    as_signal,
    check_enough_revolutions,
    check_mesh_below_nyquist,
    check_shaft_frequency,
)
from gearfault.features.signals import (
    iter_recording_chunks,
    probe_recording,
    read_recording,
    recording_from_array,
    resolve_channels,
)

DATA = SPECTRAQUEST
RNG = np.random.default_rng(11)
X = RNG.standard_normal((500, 3))


def _write_csv(path: Path, sep: str, header: list[str] | None, data: np.ndarray = X) -> None:
    lines = [] if header is None else [sep.join(header)]
    lines += [sep.join(repr(float(v)) for v in row) for row in data]
    text = "\n".join(lines) + "\n"
    if path.suffix == ".gz":
        with gzip.open(path, "wt") as fh:
            fh.write(text)
    else:
        path.write_text(text)


@pytest.mark.parametrize(
    ("name", "sep", "header"),
    [
        ("comma.csv", ",", ["a", "b", "c"]),
        ("semicolon.csv", ";", None),
        ("tab.tsv", "\t", ["x1", "x2", "x3"]),
        ("pipe.txt", "|", None),
        ("spaces.dat", "   ", None),
        ("zipped.csv.gz", ",", ["a", "b", "c"]),
    ],
)
def test_csv_variants_round_trip(
    tmp_path: Path, name: str, sep: str, header: list[str] | None
) -> None:
    path = tmp_path / name
    _write_csv(path, sep, header)
    rec = read_recording(path)
    np.testing.assert_array_equal(rec.data, X)
    assert rec.channels == (tuple(header) if header else ("0", "1", "2"))
    assert rec.sampling_rate is None
    one = read_recording(path, [rec.channels[2], 0])
    np.testing.assert_array_equal(one.data, X[:, [2, 0]])


def test_gzip_detected_by_content_and_chunks_equal_whole(tmp_path: Path) -> None:
    path = tmp_path / "data.csv"
    with gzip.open(path, "wt") as fh:  # gzip bytes without a .gz suffix
        fh.write("a,b,c\n" + "\n".join(",".join(repr(float(v)) for v in r) for r in X) + "\n")
    chunks = list(iter_recording_chunks(path, ["b"], chunk_samples=7))
    assert [c.shape for c in chunks[:2]] == [(7, 1), (7, 1)]
    np.testing.assert_array_equal(np.concatenate(chunks)[:, 0], X[:, 1])


def test_csv_time_column_gives_fs(tmp_path: Path) -> None:
    t = np.arange(X.shape[0]) / 2500.0
    path = tmp_path / "timed.csv"
    _write_csv(path, ",", ["time", "a", "b", "c"], np.column_stack([t, X]))
    rec = read_recording(path)
    assert rec.channels == ("a", "b", "c")
    assert rec.sampling_rate == pytest.approx(2500.0, rel=1e-9)
    with pytest.raises(ValueError, match="contradicts the sampling rate 2500 Hz"):
        read_recording(path, fs=2000.0)


@pytest.mark.parametrize(
    ("defect", "row"),
    [
        ("step", 1000),  # +0.5 ms from row 1000 on
        ("stretch", 101),  # steps ×3 from row 100 on
        ("reversal", 500),  # times run backwards from row 500 on
        ("dropout", 1000),  # 100 samples missing after row 999
        ("text", 1500),  # a time that is no number
    ],
)
@pytest.mark.parametrize("chunk", [65536, 97])
def test_a_late_defect_of_the_time_column_is_refused(
    tmp_path: Path, defect: str, row: int, chunk: int
) -> None:
    """The rate comes from the first 63 rows; a time column must stay uniform after them too.

    Every defect here lies past those rows and was accepted (fs = 1000 Hz, the revolutions of
    the synchronous average cut across the gap).
    """
    n = 2000
    t = np.arange(n + 100) / 1000.0
    times = [repr(float(v)) for v in t[:n]]
    if defect == "step":
        times = [repr(float(v)) for v in np.where(np.arange(n) >= 1000, t[:n] + 5e-4, t[:n])]
    elif defect == "stretch":
        times = [
            repr(float(v)) for v in np.where(np.arange(n) >= 100, 0.1 + 3 * (t[:n] - 0.1), t[:n])
        ]
    elif defect == "reversal":
        times = times[:500] + times[500:][::-1]
    elif defect == "dropout":
        times = [repr(float(v)) for v in np.concatenate([t[:1000], t[1100:]])]
    elif defect == "text":
        times[1500] = "n/a"
    x = np.sin(2 * np.pi * 37 * t[:n])
    path = tmp_path / "late.csv"
    path.write_text(
        "time,a1\n" + "".join(f"{a},{b!r}\n" for a, b in zip(times, x.tolist(), strict=True))
    )
    with pytest.raises(ValueError, match=rf"time column 'time' .*data row {row}\b"):
        read_recording(path, chunk_samples=chunk)
    path.write_text(
        "time,a1\n"
        + "".join(f"{a!r},{b!r}\n" for a, b in zip(t[:n].tolist(), x.tolist(), strict=True))
    )
    assert read_recording(path, chunk_samples=chunk).n_samples == n


def test_wav_int16_and_float(tmp_path: Path) -> None:
    pcm = (RNG.uniform(-1, 1, (400, 2)) * 32767).astype(np.int16)
    wavfile.write(tmp_path / "s.wav", 12_000, pcm)
    rec = read_recording(tmp_path / "s.wav")
    assert rec.sampling_rate == 12_000.0
    assert rec.channels == ("0", "1")
    np.testing.assert_array_equal(rec.data, pcm / 32768.0)
    mono = RNG.standard_normal(300).astype(np.float32)
    wavfile.write(tmp_path / "m.wav", 44_100, mono)
    rec2 = read_recording(tmp_path / "m.wav", [0])
    np.testing.assert_array_equal(rec2.data[:, 0], mono.astype(np.float64))


def test_npy_and_npz(tmp_path: Path) -> None:
    np.save(tmp_path / "two.npy", X)
    np.testing.assert_array_equal(read_recording(tmp_path / "two.npy", ["1"]).data[:, 0], X[:, 1])
    np.save(tmp_path / "one.npy", X[:, 0])
    assert read_recording(tmp_path / "one.npy").channels == ("0",)
    np.savez(tmp_path / "ch.npz", fs=5000.0, acc=X[:, 0], tach=X[:, 1])
    rec = read_recording(tmp_path / "ch.npz", ["tach"])
    assert rec.sampling_rate == 5000.0 and rec.channels == ("tach",)
    np.testing.assert_array_equal(rec.data[:, 0], X[:, 1])
    np.savez(tmp_path / "mat.npz", data=X, channels=np.array(["u", "v", "w"]))
    rec = read_recording(tmp_path / "mat.npz")
    assert rec.channels == ("u", "v", "w")
    np.testing.assert_array_equal(rec.data, X)
    info = probe_recording(tmp_path / "mat.npz")
    assert info.n_samples == 500 and info.format == "npz"


def test_defects_each_have_a_specific_error(tmp_path: Path) -> None:
    bad = X.copy()
    bad[123, 1] = np.nan
    np.save(tmp_path / "nan.npy", bad)
    with pytest.raises(
        ValueError, match=r"channel '1' has a non-finite sample \(NaN.*at sample 123"
    ):
        read_recording(tmp_path / "nan.npy")
    bad[123, 1] = np.inf
    np.save(tmp_path / "inf.npy", bad)
    with pytest.raises(ValueError, match=r"\(inf.* at sample 123"):
        read_recording(tmp_path / "inf.npy")
    const = X.copy()
    const[:, 2] = 4.0
    np.save(tmp_path / "const.npy", const)
    with pytest.raises(ValueError, match=r"channel '2'.* is constant \(every sample = 4\)"):
        read_recording(tmp_path / "const.npy")
    (tmp_path / "empty_cell.csv").write_text("a,b\n1.0,2.0\n3.0,\n5.0,6.0\n")
    with pytest.raises(ValueError, match=r"channel 'b' has a non-finite sample .* at sample 1"):
        read_recording(tmp_path / "empty_cell.csv")
    (tmp_path / "text.csv").write_text("a,b\n1.0,2.0\n3.0,oops\n5.0,6.0\n")
    with pytest.raises(ValueError, match="column 'b' holds a non-numeric value 'oops'"):
        read_recording(tmp_path / "text.csv")
    with pytest.raises(ValueError, match=r"channel 'z' not found .*available: a, b"):
        read_recording(tmp_path / "text.csv", ["z"])
    with pytest.raises(ValueError, match="channel index 5 is out of range"):
        read_recording(tmp_path / "text.csv", [5])
    with pytest.raises(FileNotFoundError, match="does not exist"):
        read_recording(tmp_path / "missing.csv")
    (tmp_path / "x.hdf").write_text("")
    with pytest.raises(ValueError, match=r"unknown recording format '\.hdf'; .*\.npz or \.mat"):
        read_recording(tmp_path / "x.hdf")
    with pytest.raises(ValueError, match="fs = -5 Hz is out of range"):
        recording_from_array(X, fs=-5.0)


def test_resolve_channels() -> None:
    names = ["a1", "a2", "7"]
    assert resolve_channels(names, ["a2", 0, "7"]) == [1, 0, 2]
    assert resolve_channels(names, [-1]) == [2]
    assert resolve_channels(names, ["1"]) == [1]  # a digit string that is not a name
    with pytest.raises(ValueError, match="requested twice"):
        resolve_channels(names, ["a1", 0])


def test_checks() -> None:
    with pytest.raises(ValueError, match="must be 1-D"):
        as_signal(np.zeros((3, 3)))
    with pytest.raises(ValueError, match="has no samples"):
        as_signal(np.array([]))
    with pytest.raises(ValueError, match="fewer than 3 revolutions of 400 samples"):
        check_enough_revolutions(1000, 400.0)
    assert check_enough_revolutions(1200, 400.0) == 3
    with pytest.raises(ValueError, match="allowed \\(0, 250\\] Hz"):
        check_shaft_frequency(300.0, 1000.0)
    with pytest.raises(ValueError, match="needs more than 40 samples per revolution"):
        check_mesh_below_nyquist(21, 40)


@pytest.mark.skipif(not (DATA / "b30hz0.csv.gz").exists(), reason="real recordings not present")
def test_real_recording_reads() -> None:
    info = probe_recording(DATA / "b30hz0.csv.gz")
    assert info.channels == ("a1", "a2", "a3", "a4") and info.sampling_rate is None
    rec = read_recording(DATA / "b30hz0.csv.gz", ["a4", "a1"])
    assert rec.n_samples == 88_320  # SOURCE.md: 88 000 – 115 000 rows
    assert rec.data[0, 1] == pytest.approx(2.35039)
