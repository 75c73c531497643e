"""``gearfault features``: rows per window equal to the library's; one-line errors, exit 2."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
import pytest

from gearfault.cli import main
from gearfault.features.pipeline import RevolutionSource, window_features

FS, F_R, Z = 8_000.0, 25.0, 21  # 320 samples per revolution
REVS = 45
N = int(REVS * FS / F_R)
PHASE = F_R * np.arange(N) / FS
RNG = np.random.default_rng(21)
ACC = (1 + 0.2 * np.cos(2 * np.pi * PHASE)) * np.cos(
    2 * np.pi * Z * PHASE
) + 0.05 * RNG.standard_normal(N)
TACH = (np.mod(PHASE + 0.5, 1.0) < 0.1).astype(float)


@pytest.fixture
def recording(tmp_path: Path) -> Path:
    path = tmp_path / "rec.csv"
    data = np.column_stack([ACC, TACH])
    np.savetxt(path, data, delimiter=";", header="acc;tach", comments="", fmt="%.17g")
    return path


def _read(path: Path) -> list[dict[str, str]]:
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def test_rpm_rows_match_library(
    recording: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "f.csv"
    rc = main(
        [
            "features",
            str(recording),
            "--fs",
            str(FS),
            "--rpm",
            str(F_R * 60),
            "--teeth",
            str(Z),
            "--channels",
            "acc",
            "--window-revs",
            "9",
            "--out",
            str(out),
            "--chunk-samples",
            "5000",
        ]
    )
    assert rc == 0
    assert "wrote 5 window(s)" in capsys.readouterr().out
    rows = _read(out)
    assert len(rows) == REVS // 9 == 5
    ref = window_features(
        ACC,
        RevolutionSource("speed", shaft_frequency=F_R),
        teeth=Z,
        fs=FS,
        window_revolutions=9,
        channels=["acc"],
    )
    for got, want in zip(rows, ref, strict=True):
        assert set(got) == set(want)
        for key, val in want.items():
            assert float(got[key]) == pytest.approx(val, rel=1e-9, abs=1e-12), key
    assert float(rows[0]["acc.sideband_index"]) == pytest.approx(0.1, rel=0.03)


def test_tach_and_estimate(recording: Path, tmp_path: Path) -> None:
    out = tmp_path / "t.csv"
    assert (
        main(
            [
                "features",
                str(recording),
                "--fs",
                str(FS),
                "--tach",
                "tach",
                "--teeth",
                "21",
                "--out",
                str(out),
            ]
        )
        == 0
    )
    rows = _read(out)
    assert list(rows[0])[:6] == [
        "window",
        "start_sample",
        "stop_sample",
        "revolutions",
        "period_samples",
        "shaft_frequency_hz",
    ]
    assert not any(k.startswith("tach.") for k in rows[0])  # the tachometer is not analysed
    assert float(rows[0]["shaft_frequency_hz"]) == pytest.approx(F_R, rel=1e-3)
    npy = tmp_path / "acc.npy"
    np.save(npy, ACC)
    out2 = tmp_path / "e.csv"
    assert (
        main(
            [
                "features",
                str(npy),
                "--estimate-period",
                "--min-period",
                "250",
                "--teeth",
                "21",
                "--out",
                str(out2),
            ]
        )
        == 0
    )
    rows2 = _read(out2)
    assert float(rows2[0]["period_samples"]) == pytest.approx(FS / F_R, abs=0.05)
    assert math.isnan(float(rows2[0]["shaft_frequency_hz"]))  # no sampling rate given
    assert len(rows2) == 4


def _error(argv: list[str], capsys: pytest.CaptureFixture[str]) -> str:
    rc = main(argv)
    err = capsys.readouterr().err
    assert rc == 2
    assert err.count("\n") == 1, err
    return err


def test_one_line_errors(
    recording: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "never.csv"
    base = ["--teeth", "21", "--out", str(out)]
    rec = str(recording)
    cases = {
        "does not exist": ["features", str(tmp_path / "nope.csv"), "--estimate-period", *base],
        "--rpm needs the sampling rate": ["features", rec, "--rpm", "1500", *base],
        "--rpm = -3 is out of range": ["features", rec, "--fs", "8000", "--rpm", "-3", *base],
        "channel 'a9' not found": ["features", rec, "--period", "320", "--channels", "a9", *base],
        "fewer than one window of 100 revolutions": [
            "features",
            rec,
            "--period",
            "320",
            "--window-revs",
            "100",
            *base,
        ],
        "not allowed with argument": ["features", rec, "--rpm", "1", "--estimate-period", *base],
        "one of the arguments --rpm --tach --period --estimate-period is required": [
            "features",
            rec,
            *base,
        ],
        "fs = 0 Hz is out of range": ["features", rec, "--fs", "0", "--period", "320", *base],
    }
    for message, argv in cases.items():
        assert message in _error(argv, capsys), message
    bad = ACC.copy()
    bad[777] = np.nan
    np.save(tmp_path / "nan.npy", bad)
    assert "at sample 777" in _error(
        ["features", str(tmp_path / "nan.npy"), "--period", "320", *base], capsys
    )
    np.save(tmp_path / "flat.npy", np.full(N, 0.5))
    assert "is constant" in _error(
        ["features", str(tmp_path / "flat.npy"), "--period", "320", *base], capsys
    )
    assert not out.exists()  # nothing half-written


def test_rpm_takes_the_rate_from_a_time_column(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "timed.csv"
    t = np.arange(N) / FS
    np.savetxt(path, np.column_stack([t, ACC]), delimiter=",", header="time,acc", comments="",
               fmt=("%.12g", "%.17g"))  # fmt: skip
    out = tmp_path / "f.csv"
    argv = ["features", str(path), "--rpm", str(F_R * 60), "--teeth", str(Z),
            "--window-revs", "9", "--out", str(out)]  # fmt: skip
    assert main(argv) == 0
    rows = _read(out)
    assert len(rows) == REVS // 9
    for row in rows:  # fs = 1 / the time step, period = fs·60/rpm = 320 samples
        assert float(row["period_samples"]) == pytest.approx(FS / F_R, rel=1e-9)
        assert float(row["shaft_frequency_hz"]) == pytest.approx(F_R, rel=1e-9)
    # the same rows as the library's at the rate the file states (1 / its time step)
    from gearfault.features.signals import probe_recording

    stated = probe_recording(path).sampling_rate
    assert stated == pytest.approx(FS, rel=1e-12)
    ref = window_features(
        ACC,
        RevolutionSource("speed", shaft_frequency=F_R),
        teeth=Z,
        fs=stated,
        window_revolutions=9,
        channels=["acc"],
    )
    for got, want in zip(rows, ref, strict=True):
        for key in ("acc.sideband_level_factor", "acc.fm4", "acc.rms"):
            assert float(got[key]) == pytest.approx(want[key], rel=1e-9), key
    # a contradicting --fs is refused; without a time column the rate is truly unknown
    assert main([*argv, "--fs", "9000"]) == 2
    assert "fs = 9000 Hz contradicts the sampling rate 8000 Hz" in capsys.readouterr().err
    np.save(tmp_path / "acc.npy", ACC)
    assert main(["features", str(tmp_path / "acc.npy"), "--rpm", "1500", "--teeth", "21",
                 "--out", str(out)]) == 2  # fmt: skip
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "acc.npy states none" in err and "give --fs HZ" in err
