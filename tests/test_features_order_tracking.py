"""Tacholess order tracking: the shaft angle recovered from the mesh tone's phase, against a
known fluctuating speed; the synchronous average it gives against the true tone amplitudes;
errors; the pipeline, CLI and model options that use it; a measured recording at 80 % load."""

from __future__ import annotations

import argparse
import csv
import math
from pathlib import Path

import numpy as np
import pytest
from recordings import RECORDINGS

from gearfault.cli import main
from gearfault.cli.train import recording_options
from gearfault.features.order_tracking import marks_from_mesh_phase, mesh_phase_angle
from gearfault.features.pipeline import RevolutionSource, window_features
from gearfault.features.sidebands import order_amplitudes
from gearfault.features.speed import marks_from_period
from gearfault.features.tsa import time_synchronous_average

P0, Z, REVS = 640.0, 21, 60  # nominal samples per revolution, teeth, revolutions
N = int(P0 * REVS)
T = np.arange(N, dtype=np.float64)
SPEED_DEVIATION, FLUCTUATION = 0.01, 0.1 / P0  # ±1 % speed at 0.1 shaft orders


def _angle(deviation: float = SPEED_DEVIATION) -> np.ndarray:
    """θ(n) [rad] with dθ/dn = (2π/P0)(1 + deviation·cos(2π f n))."""
    w = 2 * np.pi * FLUCTUATION
    return 2 * np.pi * T / P0 + (2 * np.pi / P0) * deviation * np.sin(w * T) / w


def _gear_signal(theta: np.ndarray, noise: float = 0.1, seed: int = 0) -> np.ndarray:
    """Mesh tone 1 with ±1-order sidebands 0.1 each, second harmonic 0.3, white noise."""
    rng = np.random.default_rng(seed)
    x = (1 + 0.2 * np.cos(theta)) * np.cos(Z * theta) + 0.3 * np.cos(2 * Z * theta + 1.0)
    return x + noise * rng.standard_normal(theta.size)


THETA = _angle()
X = _gear_signal(THETA)
# the true TSA's standard deviation: 0.5 (1 + 2 · 0.1²) + 0.3² / 2 = 0.555
SLF_TRUE = 0.2 / math.sqrt(0.555)


def test_marks_follow_a_fluctuating_speed() -> None:
    marks = marks_from_mesh_phase(X, Z, P0)
    # the true passages of the same angle, from the first mark on
    theta0 = np.interp(marks.positions[0], T, THETA)
    true = np.interp(theta0 + 2 * np.pi * np.arange(marks.positions.size), THETA, T)
    err = marks.positions - true
    assert marks.positions.size == 58  # 60 revolutions less one period at each end
    assert np.max(np.abs(err)) < 0.15  # samples (measured 0.086, RMS 0.036)
    # the revolution lengths vary by ±1 % (±6.4 samples); the tracked ones follow
    lengths, true_lengths = np.diff(marks.positions), np.diff(true)
    assert np.ptp(true_lengths) > 11.5
    assert np.max(np.abs(lengths - true_lengths)) < 0.2


def test_tracked_average_keeps_the_tones_a_constant_period_smears() -> None:
    tracked = order_amplitudes(time_synchronous_average(X, marks_from_mesh_phase(X, Z, P0), 640))
    constant = order_amplitudes(time_synchronous_average(X, marks_from_period(N, P0), 640))
    assert tracked[Z] == pytest.approx(1.0, rel=0.01)  # measured 0.9987
    assert tracked[2 * Z] == pytest.approx(0.3, rel=0.02)
    assert tracked[Z - 1] == pytest.approx(0.1, rel=0.03)
    assert tracked[Z + 1] == pytest.approx(0.1, rel=0.03)
    assert constant[Z] < 0.3  # measured 0.165: the drift cancels most of the tone


def test_constant_speed_gives_the_constant_period() -> None:
    x = _gear_signal(2 * np.pi * T / P0, noise=0.05, seed=1)
    marks = marks_from_mesh_phase(x, Z, P0)
    assert marks.mean_period == pytest.approx(P0, abs=1e-3)
    assert np.max(np.abs(np.diff(marks.positions) - P0)) < 0.1  # measured 0.065
    # a nominal period 1 % off (inside the band) is re-centred on the record's mean speed
    again = marks_from_mesh_phase(x, Z, 1.01 * P0)
    assert again.mean_period == pytest.approx(P0, abs=1e-3)
    # the angle itself: 2π per P0 samples, from 0
    theta = mesh_phase_angle(x, Z, P0)
    assert theta[0] == 0.0
    inner = slice(int(P0), N - int(P0))
    slope = np.polyfit(T[inner], theta[inner], 1)[0]
    assert slope == pytest.approx(2 * np.pi / P0, rel=1e-6)


def test_another_harmonic_tracks_within_its_band() -> None:
    # harmonic h sees the speed deviation h times wider in orders: at ±1 % the second
    # harmonic's frequency modulation (index 4.2, Carson band ±0.52 orders) overflows the
    # ±0.5-order band and the marks err by up to 0.63 samples; at ±0.5 % it fits
    theta = _angle(0.005)
    x = _gear_signal(theta)
    marks = marks_from_mesh_phase(x, Z, P0, harmonic=2)
    theta0 = np.interp(marks.positions[0], T, theta)
    true = np.interp(theta0 + 2 * np.pi * np.arange(marks.positions.size), theta, T)
    assert np.max(np.abs(marks.positions - true)) < 0.25  # measured 0.151 (tone 0.3, noise 0.1)
    wide = marks_from_mesh_phase(X, Z, P0, harmonic=2)
    theta0 = np.interp(wide.positions[0], T, THETA)
    true = np.interp(theta0 + 2 * np.pi * np.arange(wide.positions.size), THETA, T)
    assert np.max(np.abs(wide.positions - true)) > 0.3


def test_errors_name_the_problem() -> None:
    with pytest.raises(ValueError, match=r"mesh harmonic 8 \(order 168\) .* below the Nyquist"):
        mesh_phase_angle(X, Z, 320.0, harmonic=8)
    with pytest.raises(ValueError, match=r"half_band = 1.5 is out of range; allowed \(0, 1\]"):
        mesh_phase_angle(X, Z, P0, half_band=1.5)
    with pytest.raises(ValueError, match=r"period = 2 samples is out of range"):
        marks_from_mesh_phase(X, Z, 2.0)
    noise = np.random.default_rng(3).standard_normal(N)
    with pytest.raises(ValueError, match="the tracked shaft angle does not increase"):
        marks_from_mesh_phase(noise, Z, P0)
    with pytest.raises(ValueError, match=r"holds 2 whole revolution\(s\), fewer than the 3"):
        marks_from_mesh_phase(X[: int(4.5 * P0)], Z, P0)


def test_pipeline_windows_with_the_tracked_angle() -> None:
    kw = {"teeth": Z, "window_revolutions": 8, "samples_per_revolution": 640}
    tracked = window_features(X, RevolutionSource("mesh-phase", period=P0), **kw)
    constant = window_features(X, RevolutionSource("period", period=P0), **kw)
    assert len(tracked) == 7 and len(constant) == 7
    for row in tracked:
        assert row["0.sideband_level_factor"] == pytest.approx(SLF_TRUE, rel=0.05)
        assert row["0.synchronous_fraction"] > 0.9
    assert max(r["0.synchronous_fraction"] for r in constant) < 0.5
    # around a nominal period estimated from the signal (at constant speed: under a ±1 %
    # drift the autocorrelation estimate itself fails, so give the period or the speed then)
    steady = _gear_signal(2 * np.pi * T / P0, noise=0.05, seed=2)
    estimated = window_features(steady, RevolutionSource("mesh-phase", min_period=400), **kw)
    assert [r["period_samples"] for r in estimated] == pytest.approx([P0] * 7, abs=0.01)
    with pytest.raises(ValueError, match=r"RevolutionSource.harmonic = 0 is out of range"):
        RevolutionSource("mesh-phase", harmonic=0)


def test_cli_features_track_mesh_phase(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    rec = tmp_path / "drift.npy"
    np.save(rec, X)
    out = tmp_path / "f.csv"
    argv = ["features", str(rec), "--period", str(P0), "--teeth", str(Z), "--window-revs", "8"]
    assert main([*argv, "--track-mesh-phase", "--samples-per-rev", "640", "--out", str(out)]) == 0
    assert "mesh-phase" in capsys.readouterr().out
    with open(out, newline="") as fh:
        rows = list(csv.DictReader(fh))
    ref = window_features(
        X, RevolutionSource("mesh-phase", period=P0), teeth=Z, window_revolutions=8,
        samples_per_revolution=640,
    )  # fmt: skip
    assert len(rows) == len(ref) == 7
    for got, want in zip(rows, ref, strict=True):
        for key in ("start_sample", "period_samples", "0.sideband_level_factor"):
            assert float(got[key]) == pytest.approx(want[key], rel=1e-12), key
    tach = ["features", str(rec), "--tach", "0", "--teeth", str(Z), "--track-mesh-phase"]
    assert main([*tach, "--out", str(tmp_path / "g.csv")]) == 2
    assert "--track-mesh-phase replaces a tachometer" in capsys.readouterr().err
    for extra, message in (
        (["--mesh-harmonic", "2"], "--mesh-harmonic and --half-band apply to --track-mesh-phase"),
        (["--track-mesh-phase", "--half-band", "0"], "--half-band = 0 is out of range"),
    ):
        assert main([*argv, *extra, "--out", str(tmp_path / "g.csv")]) == 2
        assert message in capsys.readouterr().err
    assert not (tmp_path / "g.csv").exists()


def test_train_options_store_the_tracking() -> None:
    args = argparse.Namespace(
        teeth=160, sideband_spacing=5, window_revs=4, channels=["a1"], fs=None, rpm=None,
        min_period=None, max_period=None, track_mesh_phase=True, recordings=[],
    )  # fmt: skip
    options = recording_options(args)
    assert options["revolution_source"] == "mesh-phase"
    assert (options["min_period"], options["max_period"]) == (320.0, None)


@pytest.mark.skipif(not (RECORDINGS / "h30hz80.csv.gz").exists(), reason="no recordings")
def test_measured_recording_at_80_percent_load() -> None:
    """h30hz80 and b30hz80 (80 % load): the speed drifts within the record (the tracked
    4-revolution windows' periods spread by 0.51 / 0.66 samples), so a constant period
    averages part of the signal away: median synchronous fraction 0.480 / 0.516 with the
    estimated period, 0.610 / 0.684 tracked (measured)."""
    from gearfault.diagnosis.realdata import recording_windows

    for name in ("h30hz80", "b30hz80"):
        fractions, spread = {}, {}
        for source in ("estimate", "mesh-phase"):
            frame = recording_windows(RECORDINGS / f"{name}.csv.gz", {"revolution_source": source})
            fractions[source] = float(frame["a1.synchronous_fraction"].median())
            spread[source] = float(frame["period_samples"].std())
        assert spread["estimate"] < 1e-9 and spread["mesh-phase"] > 0.3, name
        assert fractions["mesh-phase"] > fractions["estimate"] + 0.1, (name, fractions)


def test_diagnose_keeps_tracking_at_another_speed() -> None:
    from gearfault.cli.diagnose import recording_options_for

    stored = {"teeth": 160, "revolution_source": "mesh-phase", "min_period": 320.0}
    args = argparse.Namespace(rpm=1800.0, fs=50_000.0)
    options = recording_options_for(Path("unread.csv"), stored, args)
    assert options == {
        "teeth": 160,
        "revolution_source": "mesh-phase",  # tracked around the given speed, not replaced
        "shaft_frequency": 30.0,
        "fs": 50_000.0,
    }
    plain = recording_options_for(Path("unread.csv"), {"revolution_source": "estimate"}, args)
    assert plain["revolution_source"] == "speed"


@pytest.mark.skipif(not (RECORDINGS / "h30hz80.csv.gz").exists(), reason="no recordings")
def test_cli_tracked_model_of_healthy_loads_judges_the_drifting_load(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Trained on the healthy recordings at 0-60 % load with --track-mesh-phase, DBSCAN calls
    every window of the 80 % healthy recording healthy and every one of the broken recording
    faulty (measured: 0/11 and 12/12; with a constant period 0/11 and 10/12)."""
    import json

    model = tmp_path / "tracked"
    refs = [str(RECORDINGS / f"h30hz{load}.csv.gz") for load in (0, 20, 40, 60)]
    argv = ["train", "--recordings", *refs, "--method", "dbscan", "--track-mesh-phase"]
    assert main([*argv, "--out", str(model)]) == 0
    stored = json.loads(model.with_suffix(".json").read_text(encoding="utf-8"))
    assert stored["input"]["recording_options"]["revolution_source"] == "mesh-phase"
    capsys.readouterr()
    lines = []
    for name in ("h30hz80", "b30hz80"):
        assert main(["diagnose", "--model", str(model), str(RECORDINGS / f"{name}.csv.gz")]) == 0
        lines += [ln for ln in capsys.readouterr().out.splitlines() if ln.startswith("recording")]
    tracked = "revolutions: tracked through the mesh phase"
    assert lines[0].startswith(
        f"recording h30hz80.csv.gz: healthy (confidence 1.00, fault windows 0/11 = 0%; {tracked}"
    )
    assert lines[1].startswith(
        f"recording b30hz80.csv.gz: faulty (confidence 1.00, fault windows 12/12 = 100%; {tracked}"
    )
