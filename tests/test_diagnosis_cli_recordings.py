"""``gearfault train --recordings`` / ``gearfault diagnose RECORDING`` with a known speed.

Ground truth: the simulated recordings' revolution is exactly 672 samples (32 samples per mesh
period × 21 teeth: the simulator samples at 32·f_m), so a known speed must give
``period_samples = fs·60/rpm`` to 1e-9; a recording at 9800 r/min states its own rate
(time column) of 672·9800/60 Hz.  Healthy references at 80-120 N·m, a healthy and a 3 mm
cracked recording at 100 N·m (30 dB noise): healthy → healthy, cracked → faulty (the crack's
sideband level factor is 4-10× the healthy one's, docs/notes/report.md).  The old model
format (``recording_options`` with ``min_period`` only) is checked on a signal whose period
estimate is known to work: an amplitude-modulated mesh tone, 320 samples per revolution.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from gearfault.cli import main
from gearfault.diagnosis.realdata import RECORDING_OPTIONS, recording_windows

RPM, FS = 10000.0, 112000.0
PERIOD = FS * 60.0 / RPM  # 672 samples
REVS = 25  # 5 windows of 5 revolutions
TORQUES = (80.0, 90.0, 110.0, 120.0)
WINDOW = ["--teeth", "21", "--sideband-spacing", "1", "--channels", "a1", "--window-revs", "5"]


@pytest.fixture(scope="module")
def recordings(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    from gearfault.params import IntegrationOptions, Operating, Scenario, rpm_to_rad_per_s
    from gearfault.report.demo import write_recording

    root = tmp_path_factory.mktemp("recordings")
    integ = IntegrationOptions(transient_revolutions=30)

    def write(name: str, depth: float, seed: int, **operating: float) -> Path:
        path = root / f"{name}.csv"
        scenario = Scenario(operating=Operating(**operating), integration=integ)
        write_recording(
            path, crack_depth=depth, revolutions=REVS, keep_every=4, snr_db=30.0, seed=seed,
            scenario=scenario,
        )  # fmt: skip
        return path

    out = {f"ref{t:.0f}": write(f"ref{t:.0f}", 0.0, 20 + k, input_torque=t) for k, t in
           enumerate(TORQUES)}  # fmt: skip
    out["healthy"] = write("healthy", 0.0, 1)
    out["cracked"] = write("cracked", 3e-3, 2)
    out["slow"] = write("slow", 0.0, 3, speed=rpm_to_rad_per_s(9800.0))
    bare = root / "bare.csv"  # the same samples without the time column: no sampling rate
    data = np.loadtxt(out["healthy"], delimiter=",", skiprows=1)
    np.savetxt(bare, data[:, 1:], delimiter=",", header="a1", comments="", fmt="%.10g")
    out["bare"] = bare
    return out


def _refs(rec: dict[str, Path]) -> list[str]:
    return [str(rec[f"ref{t:.0f}"]) for t in TORQUES]


@pytest.fixture(scope="module")
def speed_model(recordings: dict[str, Path], tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("model") / "rec"
    argv = ["train", "--recordings", *_refs(recordings), "--method", "dbscan", *WINDOW,
            "--rpm", "10000", "--fs", "112000", "--out", str(out)]  # fmt: skip
    assert main(argv) == 0
    return out.with_suffix(".json")


def _diagnose(argv: list[str], tmp_path: Path) -> dict[str, Any]:
    js = tmp_path / "d.json"
    assert main(["diagnose", *argv, "--json", str(js)]) == 0
    doc = json.loads(js.read_text())
    assert isinstance(doc["recording"], dict)
    return doc["recording"]


def test_known_speed_is_stored_and_gives_the_exact_period(speed_model: Path) -> None:
    doc = json.loads(speed_model.read_text())
    assert doc["input"]["recording_options"] == {
        "teeth": 21,
        "sideband_spacing": 1,
        "window_revolutions": 5,
        "channels": ["a1"],
        "revolution_source": "speed",
        "shaft_frequency": RPM / 60.0,
        "fs": FS,
    }
    training = doc["card"]["training_data"]
    assert training["windows_per_recording"] == [REVS // 5] * len(TORQUES)
    for period in training["period_samples"]:
        assert period == pytest.approx(PERIOD, rel=1e-9)


def test_healthy_and_cracked_recordings(
    speed_model: Path, recordings: dict[str, Path], tmp_path: Path
) -> None:
    healthy = _diagnose([str(recordings["healthy"]), "--model", str(speed_model)], tmp_path)
    cracked = _diagnose([str(recordings["cracked"]), "--model", str(speed_model)], tmp_path)
    assert healthy["verdict"] == "healthy"
    assert cracked["verdict"] == "faulty"
    assert cracked["fault_windows"] == cracked["windows"] == REVS // 5
    assert cracked["fault_share"] == 1.0
    assert healthy["fault_share"] <= 0.2  # at most one window of five
    for block in (healthy, cracked):
        assert block["revolution_source"] == "speed"
        # the model's stored 112 000 Hz, not the file's time-column rate (111 999.9999996 Hz,
        # rounded times): the revolutions are cut exactly as in training
        assert block["sampling_rate_hz"] == pytest.approx(FS, rel=1e-14)
        assert block["period_samples"] == pytest.approx(PERIOD, rel=1e-14)
        assert block["shaft_frequency_hz"] == pytest.approx(RPM / 60.0, rel=1e-12)


def test_rpm_overrides_the_stored_speed_and_the_file_gives_the_rate(
    speed_model: Path, recordings: dict[str, Path], tmp_path: Path
) -> None:
    slow = str(recordings["slow"])
    fs_slow = 672.0 * 9800.0 / 60.0  # the simulator's 32 samples per mesh period
    # at the model's 10 000 r/min the revolutions come out 9800/10000 short
    wrong = _diagnose([slow, "--model", str(speed_model)], tmp_path)
    assert wrong["sampling_rate_hz"] == pytest.approx(fs_slow, rel=1e-9)
    assert wrong["period_samples"] == pytest.approx(fs_slow * 60.0 / RPM, rel=1e-9)
    right = _diagnose([slow, "--model", str(speed_model), "--rpm", "9800"], tmp_path)
    assert right["period_samples"] == pytest.approx(672.0, rel=1e-9)
    assert right["shaft_frequency_hz"] == pytest.approx(9800.0 / 60.0, rel=1e-12)
    assert right["verdict"] == "healthy"
    assert wrong["verdict"] == "faulty"  # the wrong speed smears the sidebands: all off
    # a file without a time column: the model's stored rate, or --fs
    bare = _diagnose([str(recordings["bare"]), "--model", str(speed_model)], tmp_path)
    assert bare["period_samples"] == pytest.approx(PERIOD, rel=1e-9)
    assert bare["verdict"] == "healthy"
    again = _diagnose(
        [str(recordings["bare"]), "--model", str(speed_model), "--fs", "112000", "--rpm", "1e4"],
        tmp_path,
    )
    assert again["period_samples"] == pytest.approx(PERIOD, rel=1e-9)


def test_train_without_fs_uses_the_time_column(
    recordings: dict[str, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "nofs"
    argv = ["train", "--recordings", *_refs(recordings), "--method", "dbscan", *WINDOW,
            "--rpm", "10000", "--out", str(out)]  # fmt: skip
    assert main(argv) == 0
    doc = json.loads(out.with_suffix(".json").read_text())
    assert doc["input"]["recording_options"]["fs"] is None
    for period in doc["card"]["training_data"]["period_samples"]:
        # the rate from the time column (printed to 12 digits) agrees with fs·60/rpm
        assert period == pytest.approx(PERIOD, rel=1e-9)
    # this model stores no rate: a file without one needs --fs
    err = _error(["diagnose", str(recordings["bare"]), "--model", str(out) + ".json"], capsys)
    assert "the model's known speed needs the sampling rate" in err and "give --fs HZ" in err
    block = _diagnose(
        [str(recordings["bare"]), "--model", str(out) + ".json", "--fs", "112000"], tmp_path
    )
    assert block["period_samples"] == pytest.approx(PERIOD, rel=1e-12)


def _error(argv: list[str], capsys: pytest.CaptureFixture[str]) -> str:
    capsys.readouterr()
    rc = main(argv)
    err = capsys.readouterr().err
    assert rc == 2, err
    assert err.count("\n") == 1, err
    return err


def test_one_line_errors(
    recordings: dict[str, Path],
    speed_model: Path,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
) -> None:
    refs = _refs(recordings)
    out = str(tmp_path / "never")
    train = ["train", "--method", "dbscan", *WINDOW, "--out", out]
    bare = str(recordings["bare"])
    cases = {
        f"--rpm needs the sampling rate: {bare} states none": [
            *train, "--recordings", bare, *refs, "--rpm", "10000",
        ],
        "--rpm = -5 is out of range; allowed (0, inf) r/min": [
            *train, "--recordings", *refs, "--rpm", "-5",
        ],
        "--rpm = nan is out of range": [*train, "--recordings", *refs, "--rpm", "nan"],
        "--fs = 0 Hz is out of range; allowed (0, 1e+09] Hz": [
            *train, "--recordings", *refs, "--rpm", "10000", "--fs", "0",
        ],
        "--min-period brackets the period estimate; with --rpm": [
            *train, "--recordings", *refs, "--rpm", "10000", "--min-period", "600",
        ],
        "--max-period = 300 samples is out of range; allowed (600, inf) samples": [
            *train, "--recordings", *refs, "--min-period", "600", "--max-period", "300",
        ],
        "--min-period = 1 samples is out of range; allowed [2, inf) samples": [
            *train, "--recordings", *refs, "--min-period", "1",
        ],
        "gives 2 window(s) of 10 revolutions; training needs at least min_samples = 5": [
            *train, "--recordings", *refs, "--rpm", "10000", "--window-revs", "10",
        ],
        "--rpm = 0 is out of range; allowed (0, inf) r/min": [
            "diagnose", str(recordings["healthy"]), "--model", str(speed_model), "--rpm", "0",
        ],
        "--fs = -1 Hz is out of range": [
            "diagnose", bare, "--model", str(speed_model), "--fs", "-1",
        ],
        "fs = 50000 Hz contradicts the sampling rate 112000 Hz stated by": [
            "diagnose", str(recordings["healthy"]), "--model", str(speed_model), "--fs", "5e4",
        ],
    }  # fmt: skip
    # the argument order above puts --window-revs 10 after WINDOW's 5: argparse keeps the last
    for message, argv in cases.items():
        assert message in _error(argv, capsys), message
    assert not Path(out + ".json").exists()


def test_recording_windows_validates_option_keys_and_values(recordings: dict[str, Path]) -> None:
    path = recordings["healthy"]
    with pytest.raises(ValueError, match="recording option 'rpm' is unknown; allowed: teeth"):
        recording_windows(path, {"rpm": 10000.0})
    with pytest.raises(ValueError, match=r"shaft_frequency = -1 Hz is out of range; allowed \(0"):
        recording_windows(path, {"shaft_frequency": -1.0})
    with pytest.raises(ValueError, match="revolution_source = 'speed' needs shaft_frequency"):
        recording_windows(path, {"revolution_source": "speed"})
    with pytest.raises(ValueError, match="revolution_source = 'tach' is not allowed"):
        recording_windows(path, {"revolution_source": "tach"})
    with pytest.raises(ValueError, match=r"shaft_frequency = 100\.0 needs revolution_source"):
        recording_windows(path, {"revolution_source": "estimate", "shaft_frequency": 100.0})
    with pytest.raises(ValueError, match="max_period = 600 brackets the period estimate"):
        recording_windows(path, {"shaft_frequency": 100.0, "max_period": 600})
    with pytest.raises(ValueError, match="states no sampling rate"):
        recording_windows(recordings["bare"], {"shaft_frequency": RPM / 60.0})
    with pytest.raises(ValueError, match=r"recording_options.fs = 0 Hz is out of range"):
        recording_windows(path, {"shaft_frequency": RPM / 60.0, "fs": 0})
    # a copy of the defaults with a speed is fine (its min_period is the default, no bracket)
    opts = {**RECORDING_OPTIONS, "teeth": 21, "sideband_spacing": 1, "window_revolutions": 5,
            "shaft_frequency": RPM / 60.0}  # fmt: skip
    frame = recording_windows(path, opts)
    assert len(frame) == REVS // 5
    assert np.allclose(frame["period_samples"], PERIOD, rtol=1e-9)
    assert np.allclose(frame["shaft_frequency_hz"], RPM / 60.0, rtol=1e-9)  # fs from the file


# ---------------------------------------------------------------------------------------------
# old model files: recording_options with min_period only (period estimate)
# ---------------------------------------------------------------------------------------------
AM_FS, AM_FR, AM_Z, AM_REVS = 8000.0, 25.0, 21, 45  # 320 samples per revolution


def _am_recording(path: Path, seed: int, depth: float) -> Path:
    n = int(AM_REVS * AM_FS / AM_FR)
    phase = AM_FR * np.arange(n) / AM_FS
    rng = np.random.default_rng(seed)
    x = (1 + depth * np.cos(2 * np.pi * phase)) * np.cos(2 * np.pi * AM_Z * phase)
    x = x + 0.05 * rng.standard_normal(n)
    np.savetxt(path, x[:, None], delimiter=",", header="a1", comments="", fmt="%.12g")
    return path


def test_old_model_files_with_min_period_only_still_work(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from gearfault.diagnosis.estimators import DBSCANDiagnoser
    from gearfault.diagnosis.modelfile import save_model

    old = {
        "teeth": AM_Z,
        "sideband_spacing": 1,
        "window_revolutions": 5,
        "channels": ["a1"],
        "min_period": 250.0,
    }  # fmt: skip  (the keys of models written before --rpm)
    cols = ["a1.sideband_level_factor", "a1.sideband_index"]
    refs = [_am_recording(tmp_path / f"ref{k}.csv", 10 + k, 0.05) for k in range(3)]
    frames = [recording_windows(p, old) for p in refs]
    for frame in frames:
        assert len(frame) == AM_REVS // 5
        assert np.allclose(frame["period_samples"], AM_FS / AM_FR, atol=0.05)
        assert frame["shaft_frequency_hz"].isna().all()  # no sampling rate anywhere
    same = recording_windows(refs[0], {**old, "revolution_source": "estimate", "max_period": None})
    assert same.equals(frames[0])
    X = np.log(np.vstack([f[cols].to_numpy() for f in frames]))
    groups = np.repeat(np.arange(3), AM_REVS // 5)
    est = DBSCANDiagnoser(reference="healthy", false_alarm_rate=0.05).fit(X, None, groups)
    spec = {"kind": "features", "feature_columns": cols, "log_features": True,
            "recording_options": old}  # fmt: skip
    json_path, _ = save_model(tmp_path / "old", est, input_spec=spec, card={})
    broken = _am_recording(tmp_path / "broken.csv", 99, 0.4)  # 8× the sidebands
    block = _diagnose([str(broken), "--model", str(json_path)], tmp_path)
    assert block["revolution_source"] == "estimate"
    assert block["period_samples"] == pytest.approx(320.0, abs=0.05)
    assert block["verdict"] == "faulty"
    assert block["sampling_rate_hz"] is None
    # an old model with a known speed for this recording: the exact period
    exact = _diagnose(
        [str(broken), "--model", str(json_path), "--rpm", "1500", "--fs", "8000"], tmp_path
    )
    assert exact["revolution_source"] == "speed"
    assert exact["period_samples"] == pytest.approx(320.0, rel=1e-12)
    assert exact["verdict"] == "faulty"
    err = _error(["diagnose", str(broken), "--model", str(json_path), "--rpm", "1500"], capsys)
    assert "--rpm needs the sampling rate" in err and "give --fs HZ" in err
    assert math.isfinite(float(block["confidence"]))
