"""Windowed indicators: in memory and streamed from files agree; known modulation is recovered."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from gearfault.features.pipeline import RevolutionSource, file_window_features, window_features

FS, F_R, Z = 10_000.0, 37.1, 21  # 269.5 samples per revolution
N = int(62 * FS / F_R)
T = np.arange(N) / FS
PHASE = F_R * T  # revolutions


def mesh_signal(
    depth: float, impulse: float = 0.0, noise: float = 0.02, seed: int = 0
) -> np.ndarray:
    """AM mesh tone (sidebands depth/2), optionally a decaying impact once per revolution."""
    rng = np.random.default_rng(seed)
    x = (1 + depth * np.cos(2 * np.pi * PHASE)) * np.cos(2 * np.pi * Z * PHASE)
    if impulse:
        frac = np.mod(PHASE - 0.3, 1.0)
        t_since = frac / F_R  # seconds since the impact
        x += impulse * np.exp(-2000.0 * t_since) * np.sin(2 * np.pi * 3000.0 * t_since)
    return x + noise * rng.standard_normal(N)


def _write_csv(path: Path, columns: dict[str, np.ndarray]) -> None:
    names = list(columns)
    data = np.column_stack([columns[k] for k in names])
    np.savetxt(path, data, delimiter=",", header=",".join(names), comments="", fmt="%.17g")


def test_known_speed_recovers_modulation() -> None:
    x = mesh_signal(0.2)
    rows = window_features(
        x,
        RevolutionSource("speed", shaft_frequency=F_R),
        teeth=Z,
        fs=FS,
        window_revolutions=10,
        channels=["acc"],
    )
    assert len(rows) == math.floor(N / (FS / F_R)) // 10 == 6
    for row in rows:
        assert row["period_samples"] == pytest.approx(FS / F_R, rel=1e-12)
        assert row["shaft_frequency_hz"] == pytest.approx(F_R, rel=1e-12)
        assert row["acc.sideband_index"] == pytest.approx(0.1, rel=0.02)
        assert row["acc.sideband_energy_ratio"] == pytest.approx(0.2, rel=0.05)
        assert row["acc.line_n1_m+0"] == pytest.approx(1.0, rel=0.01)
        # the noise (σ = 0.02) averages down by √10 in the TSA: synchronous share ≈ 1
        assert row["acc.synchronous_fraction"] == pytest.approx(1.0, abs=0.01)


def test_impact_once_per_revolution_separates_by_fm4() -> None:
    src = RevolutionSource("speed", shaft_frequency=F_R)
    healthy = window_features(mesh_signal(0.05), src, teeth=Z, fs=FS, window_revolutions=10)
    cracked = window_features(
        mesh_signal(0.05, impulse=0.5, seed=1), src, teeth=Z, fs=FS, window_revolutions=10
    )
    fm4_h = [r["0.fm4"] for r in healthy]
    fm4_c = [r["0.fm4"] for r in cracked]
    assert max(fm4_h) < 4.0 < 10.0 < min(fm4_c)
    assert min(r["0.na4"] for r in cracked) > max(r["0.na4"] for r in healthy)


def test_file_streaming_matches_memory_for_every_source(tmp_path: Path) -> None:
    x = mesh_signal(0.3, impulse=0.2)
    y = mesh_signal(0.1, seed=5)
    tach = np.cos(2 * np.pi * PHASE)
    path = tmp_path / "rec.csv"
    _write_csv(path, {"time": T, "x": x, "y": y, "tach": tach})
    both = np.column_stack([x, y])
    sources = {
        "speed": RevolutionSource("speed", shaft_frequency=F_R),
        "tachometer": RevolutionSource("tachometer", tach_channel="tach"),
        # the mesh tone carries 96 % of the power: bracket the revolution (see estimate_period)
        "estimate": RevolutionSource("estimate", min_period=200),
    }
    for kind, src in sources.items():
        streamed = list(
            file_window_features(
                path, src, teeth=Z, window_revolutions=10, channels=["x", "y"], chunk_samples=997
            )
        )
        memory = window_features(
            both, src, teeth=Z, fs=FS, window_revolutions=10, channels=["x", "y"], tachometer=tach
        )
        assert len(streamed) == len(memory) >= 5, kind
        for a, b in zip(streamed, memory, strict=True):
            assert a.keys() == b.keys()
            for key in a:
                assert a[key] == pytest.approx(b[key], rel=1e-9, abs=1e-12), (kind, key)
        if kind == "estimate":
            assert streamed[0]["period_samples"] == pytest.approx(FS / F_R, abs=0.05)
        if kind == "tachometer":
            assert streamed[0]["period_samples"] == pytest.approx(FS / F_R, abs=0.01)
            assert streamed[0]["x.fm4"] == pytest.approx(memory[0]["x.fm4"], rel=1e-9)


def test_pipeline_errors(tmp_path: Path) -> None:
    x = mesh_signal(0.1)
    src = RevolutionSource("speed", shaft_frequency=F_R)
    with pytest.raises(ValueError, match="fewer than one window of 100 revolutions"):
        window_features(x, src, teeth=Z, fs=FS, window_revolutions=100)
    with pytest.raises(ValueError, match="needs the sampling rate"):
        window_features(x, src, teeth=Z)
    with pytest.raises(ValueError, match="needs shaft_frequency"):
        RevolutionSource("speed")
    with pytest.raises(ValueError, match="kind = 'magic' is not allowed"):
        RevolutionSource("magic")
    bad = x.copy()
    bad[4000] = np.nan
    with pytest.raises(ValueError, match=r"non-finite sample.*first at sample 4000"):
        window_features(bad, src, teeth=Z, fs=FS)
    with pytest.raises(ValueError, match="mesh order 210"):
        window_features(x, src, teeth=210, fs=FS)
    path = tmp_path / "c.npy"
    np.save(path, np.column_stack([x, np.ones(N)]))
    with pytest.raises(ValueError, match="channel '1' is constant"):
        list(file_window_features(path, RevolutionSource("period", period=FS / F_R), teeth=Z))


@pytest.mark.parametrize("rate_error", [-3e-12, 3e-12])
def test_rate_read_from_a_time_column_does_not_change_the_windows(rate_error: float) -> None:
    # 672 samples per revolution exactly; a rate derived from a time column is off by ~1e-12,
    # which must neither shorten the synchronous average to 671 samples nor lose the last window
    fs = 112_000.0
    f_r = fs / 672
    n = 672 * 40
    ph = f_r * np.arange(n) / fs
    rng = np.random.default_rng(0)
    x = (1 + 0.2 * np.cos(2 * np.pi * ph)) * np.cos(2 * np.pi * 21 * ph)
    x += 0.01 * rng.standard_normal(n)
    src = RevolutionSource("speed", shaft_frequency=f_r)
    exact = window_features(x, src, teeth=21, fs=fs, window_revolutions=5, channels=["a"])
    off = window_features(
        x, src, teeth=21, fs=fs * (1 + rate_error), window_revolutions=5, channels=["a"]
    )
    assert len(exact) == len(off) == 8
    for a, b in zip(exact, off, strict=True):
        assert b["a.fm4"] == pytest.approx(a["a.fm4"], rel=1e-6)  # 671 samples: 1e-3
        assert b["a.sideband_index"] == pytest.approx(a["a.sideband_index"], rel=1e-6)


# ------------------------------------------------------------------ inputs that were let through
def _tone(n: int = 40000, fs: float = 1e4) -> np.ndarray:
    t = np.arange(n) / fs
    return np.cos(2 * math.pi * 420 * t) * (1 + 0.2 * np.cos(2 * math.pi * 20 * t))


def test_numpy_scalars_are_numbers_and_give_the_same_windows():
    sig = _tone()
    plain = window_features(
        sig, RevolutionSource("speed", shaft_frequency=20.0), teeth=21, fs=1e4, window_revolutions=5
    )
    typed = window_features(
        sig,
        RevolutionSource("speed", shaft_frequency=np.float32(20.0)),
        teeth=np.int64(21),
        fs=np.float32(1e4),
        window_revolutions=np.int64(5),
    )
    assert len(plain) == len(typed) == 16
    np.testing.assert_equal(plain, typed)  # NaN-aware: FM4, M6A are NaN for a pure AM tone


def test_a_tachometer_must_match_the_data():
    sig = _tone()
    tach = (np.arange(sig.size) % 500 < 5).astype(float)  # one pulse per revolution (20 Hz)
    src = RevolutionSource("tachometer", tach_channel=0)
    whole = window_features(sig, src, teeth=21, fs=1e4, window_revolutions=5, tachometer=tach)
    assert len(whole) == 15
    with pytest.raises(ValueError, match="tachometer has 5000 samples and data 40000"):
        window_features(sig, src, teeth=21, fs=1e4, window_revolutions=5, tachometer=tach[:5000])


@pytest.mark.parametrize("fs", [0.0, -1000.0, float("nan"), float("inf")])
def test_an_npz_sampling_rate_that_is_none_is_refused(tmp_path, fs):
    from gearfault.features.signals import read_recording

    path = tmp_path / "r.npz"
    np.savez(path, a=_tone(4000), fs=np.array(fs))
    with pytest.raises(ValueError, match=r"r\.npz: fs = .* is not a sampling rate"):
        read_recording(path)


def test_a_period_estimated_just_above_a_whole_number_fits_its_record(tmp_path: Path) -> None:
    """A noise-free record of exactly 12 revolutions of 336 samples holds one 12-rev window.

    The simulated healthy pair at 4000 r/min, 64 steps per mesh period kept every 4th: 336
    samples per revolution exactly.  Its period is estimated 336.00004 samples; 12 of those end
    5e-4 samples past the record, which was refused as "fewer than one window".
    """
    from gearfault.features.speed import revolution_period
    from gearfault.params import IntegrationOptions, Operating, paper_pair, rpm_to_rad_per_s
    from gearfault.simulator.dynamics.simulate import simulate
    from gearfault.simulator.mesh.stiffness import mesh_stiffness

    pair = paper_pair()
    op = Operating(speed=rpm_to_rad_per_s(4000), backlash=1e-5, mesh_damping_ratio=0.05)
    opts = IntegrationOptions(
        steps_per_mesh_period=64, transient_revolutions=60, record_revolutions=12, keep_every=4
    )
    y1 = simulate(pair, op, mesh_stiffness(pair, None), opts).state[:, 0]
    assert y1.size == 12 * 336
    estimated = revolution_period(y1, 21).period
    assert 336.0 < estimated < 336.0 + 1e-3  # the case this test is about
    path = tmp_path / "twin.npy"
    np.save(path, y1)
    src = RevolutionSource("estimate")
    for rows in (
        window_features(y1[:, None], src, teeth=21, window_revolutions=12),
        list(file_window_features(path, src, teeth=21, window_revolutions=12)),
    ):
        assert len(rows) == 1
        assert rows[0]["period_samples"] == 336.0
        assert rows[0]["stop_sample"] == 4032.0
