"""MATLAB recordings: v4, v5 and v7.3 files read back exactly as their channels; the layout rules
(vectors, one matrix, fs scalar, time vector) and each defect's own error; the CLI's features of
a .mat file equal those of the same samples in CSV."""

from __future__ import annotations

import csv
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest
from scipy.io import savemat

from gearfault.cli import main
from gearfault.features.matfile import read_mat_channels
from gearfault.features.signals import iter_recording_chunks, probe_recording, read_recording

RNG = np.random.default_rng(5)
X = RNG.standard_normal((500, 3))


def _save_v73(path: Path, variables: dict[str, np.ndarray]) -> None:
    """A MATLAB v7.3 file as MATLAB writes it: HDF5 behind a 512-byte header whose bytes
    124-127 say version 0x0200 and the endian mark "IM"; arrays stored transposed (column
    major), each with its MATLAB_class."""
    with h5py.File(path, "w", userblock_size=512) as fh:
        for name, value in variables.items():
            arr = np.atleast_2d(np.asarray(value))
            ds = fh.create_dataset(name, data=arr.T)
            ds.attrs["MATLAB_class"] = np.bytes_("double")
        fh.create_dataset("label", data=np.frombuffer(b"gear", dtype=np.uint16)).attrs[
            "MATLAB_class"
        ] = np.bytes_("char")
    header = b"MATLAB 7.3 MAT-file, Platform: GLNXA64, Created on: test HDF5 schema 1.00 ."
    with open(path, "r+b") as fh:
        fh.write(header.ljust(116, b" ") + b"\0" * 8 + b"\x00\x02IM")


def test_v5_vectors_are_channels_in_file_order(tmp_path: Path) -> None:
    path = tmp_path / "rec.mat"
    savemat(  # a column, a row and a plain vector; fs and a CWRU-style RPM scalar
        path,
        {"a1": X[:, :1], "a2": X[:, 1][None, :], "tach": X[:, 2], "fs": 5000.0, "RPM": 1797},
    )
    info = probe_recording(path)
    assert (info.format, info.channels, info.sampling_rate, info.n_samples) == (
        "mat",
        ("a1", "a2", "tach"),
        5000.0,
        500,
    )
    rec = read_recording(path)
    np.testing.assert_array_equal(rec.data, X)  # bit for bit
    assert rec.sampling_rate == 5000.0
    chunks = list(iter_recording_chunks(path, ["tach", "a1"], chunk_samples=77))
    assert [c.shape[0] for c in chunks] == [77] * 6 + [38]
    np.testing.assert_array_equal(np.concatenate(chunks), X[:, [2, 0]])
    with pytest.raises(ValueError, match=r"fs = 4000 Hz contradicts the sampling rate 5000 Hz"):
        read_recording(path, fs=4000.0)


def test_v4_file_and_integer_samples(tmp_path: Path) -> None:
    counts = RNG.integers(-2000, 2000, size=(300, 2)).astype(np.int16)
    savemat(tmp_path / "v5int.mat", {"acc": counts[:, 0], "mic": counts[:, 1]})
    rec = read_recording(tmp_path / "v5int.mat")
    np.testing.assert_array_equal(rec.data, counts.astype(np.float64))  # counts, unscaled
    savemat(tmp_path / "v4.mat", {"x": X[:, 0], "y": X[:, 1]}, format="4")
    np.testing.assert_array_equal(read_recording(tmp_path / "v4.mat").data, X[:, :2])


def test_one_matrix_samples_along_its_longer_dimension(tmp_path: Path) -> None:
    savemat(tmp_path / "rows.mat", {"data": X, "Fs": 12_000})
    savemat(tmp_path / "cols.mat", {"data": X.T, "Fs": 12_000})
    for name in ("rows.mat", "cols.mat"):
        rec = read_recording(tmp_path / name)
        assert rec.channels == ("0", "1", "2") and rec.sampling_rate == 12_000.0
        np.testing.assert_array_equal(rec.data, X)


def test_time_vector_gives_the_rate_and_is_no_channel(tmp_path: Path) -> None:
    t = np.arange(500) / 2560.0
    savemat(tmp_path / "t.mat", {"Time": t, "acc": X[:, 0]})
    names, data, fs = read_mat_channels(tmp_path / "t.mat")
    assert names == ("acc",) and fs == pytest.approx(2560.0, rel=1e-12)
    np.testing.assert_array_equal(data[:, 0], X[:, 0])
    # an fs scalar wins over the time vector; a jittered time vector is refused
    savemat(tmp_path / "both.mat", {"t": t, "acc": X[:, 0], "fs": 2560.0})
    assert read_mat_channels(tmp_path / "both.mat")[2] == 2560.0
    jitter = t.copy()
    jitter[100] += 0.3 / 2560.0
    savemat(tmp_path / "jitter.mat", {"t": jitter, "acc": X[:, 0]})
    with pytest.raises(ValueError, match="time vector 't' is not uniformly increasing"):
        read_recording(tmp_path / "jitter.mat")


def test_v73_hdf5_file(tmp_path: Path) -> None:
    path = tmp_path / "v73.mat"
    _save_v73(path, {"a1": X[:, 0], "a2": X[:, 1], "fs": np.array(20_000.0)})
    rec = read_recording(path)
    assert rec.channels == ("a1", "a2") and rec.sampling_rate == 20_000.0
    np.testing.assert_array_equal(rec.data, X[:, :2])
    # a matrix, stored transposed as MATLAB does: samples along the longer dimension still
    _save_v73(tmp_path / "m73.mat", {"data": X})
    np.testing.assert_array_equal(read_recording(tmp_path / "m73.mat").data, X)


def test_v73_without_h5py_says_what_to_install(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    path = tmp_path / "v73.mat"
    _save_v73(path, {"a1": X[:, 0]})
    monkeypatch.setitem(sys.modules, "h5py", None)  # import h5py -> ImportError
    with pytest.raises(ValueError, match=r"v7\.3 \(HDF5\) file needs h5py \(pip install h5py\)"):
        read_mat_channels(path)


def test_each_layout_defect_has_its_own_error(tmp_path: Path) -> None:
    cases = {
        "mixed.mat": (
            {"data": X, "tach": X[:, 0]},
            r"either one matrix .* found matrices \['data'\] among vectors \['tach'\]",
        ),
        "two.mat": ({"A": X, "B": X}, r"more than one matrix \(\['A', 'B'\]\)"),
        "lengths.mat": (
            {"a": X[:, 0], "b": X[:200, 1]},
            r"the channel vectors differ in length: \{'a': 500, 'b': 200\}",
        ),
        "text.mat": ({"note": "healthy gear"}, "no numeric vector or matrix"),
        "rate.mat": ({"a": X[:, 0], "fs": -1.0}, r"fs = -1 is not a sampling rate; expected > 0"),
    }
    for name, (variables, message) in cases.items():
        savemat(tmp_path / name, variables)
        with pytest.raises(ValueError, match=message):
            read_recording(tmp_path / name)
    (tmp_path / "fake.mat").write_text("a,b\n1,2\n")
    with pytest.raises(ValueError, match=r"fake\.mat: not a readable MATLAB file"):
        probe_recording(tmp_path / "fake.mat")
    bad = X.copy()
    bad[321, 1] = np.nan
    savemat(tmp_path / "nan.mat", {"a": bad[:, 0], "b": bad[:, 1]})
    with pytest.raises(ValueError, match=r"channel 'b' has a non-finite sample \(NaN.*321"):
        read_recording(tmp_path / "nan.mat")


def test_cli_features_of_a_mat_file_equal_those_of_the_csv(tmp_path: Path) -> None:
    fs, f_r, z, revs = 8_000.0, 25.0, 21, 30
    n = int(revs * fs / f_r)
    phase = f_r * np.arange(n) / fs
    acc = (1 + 0.2 * np.cos(2 * np.pi * phase)) * np.cos(2 * np.pi * z * phase)
    acc += 0.05 * RNG.standard_normal(n)
    savemat(tmp_path / "rec.mat", {"acc": acc, "fs": fs})
    np.savetxt(tmp_path / "rec.csv", acc[:, None], header="acc", comments="", fmt="%.17g")
    rows = {}
    for name in ("rec.mat", "rec.csv"):
        out = tmp_path / f"{name}.features.csv"
        flags = [] if name.endswith(".mat") else ["--fs", str(fs)]
        argv = ["features", str(tmp_path / name), *flags, "--rpm", "1500", "--teeth", str(z)]
        assert main([*argv, "--channels", "acc", "--window-revs", "6", "--out", str(out)]) == 0
        with open(out, newline="") as fh:
            rows[name] = list(csv.DictReader(fh))
    assert len(rows["rec.mat"]) == 5
    assert rows["rec.mat"] == rows["rec.csv"]  # same text, field by field
    assert float(rows["rec.mat"][0]["acc.sideband_index"]) == pytest.approx(0.1, rel=0.05)
