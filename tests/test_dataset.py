"""Labelled datasets: generation, labels against the physics, files, checksums, determinism."""

from __future__ import annotations

import json
import math
import platform
import re
import shutil
from importlib.metadata import version
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from gearfault.cli import main
from gearfault.params import Crack, IntegrationOptions, MeshOptions, Operating, paper_pair
from gearfault.simulator import dataset as D
from gearfault.simulator.labels import is_chaotic, run_label
from gearfault.simulator.recipe import load_recipe, recipe_from_dict

TINY = """
name = "test-tiny"
seed = 5
[design]
method = "grid"
chunk_runs = 3
[design.operating]
backlash = [0.0, 3.0e-5]
error_amplitude = 3.0e-5
mesh_damping_ratio = 0.05
[design.crack]
depth = [1.0e-3, 4.0e-3]
[sensor]
quantity = "displacement"
samples_per_mesh_period = 16
[record]
spectrum_revolutions = 4
series_revolutions = 2
spectrum_window = "boxcar"
[mesh]
slices = 20
positions_per_mesh_period = 32
[integration]
steps_per_mesh_period = 64
transient_revolutions = 30
record_revolutions = 12
"""


def tiny_recipe_file(directory: Path, text: str = TINY) -> Path:
    path = directory / "tiny.toml"
    path.write_text(text)
    return path


@pytest.fixture(scope="module")
def tiny(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, D.Dataset]:
    base = tmp_path_factory.mktemp("tiny")
    recipe = tiny_recipe_file(base)
    out = base / "set"
    report = D.generate_dataset(recipe, out, backend="sequential", progress=False)
    assert report.computed_chunks == (0, 1) and report.computed_runs == 6
    return base, D.load_dataset(out)


def file_bytes(root: Path) -> dict[str, bytes]:
    return {
        str(p.relative_to(root)): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()
    }


# ---------------------------------------------------------------------------------------------
# contents and labels
# ---------------------------------------------------------------------------------------------
def test_layout_and_manifest(tiny: tuple[Path, D.Dataset]) -> None:
    _, ds = tiny
    root = ds.path
    names = sorted(str(p.relative_to(root)) for p in root.rglob("*") if p.is_file())
    assert names == [
        "arrays/part-00000.npz",
        "arrays/part-00001.npz",
        "manifest.json",
        "points/part-00000.parquet",
        "points/part-00001.parquet",
        "runs/part-00000.parquet",
        "runs/part-00001.parquet",
    ]
    m = ds.manifest
    assert m["schema_version"] == D.SCHEMA_VERSION and m["format"] == "gearfault.dataset"
    assert m["seed"] == 5 and m["recipe"]["name"] == "test-tiny"
    assert m["thresholds"]["fault_floor"] == 1e-3
    # the platform the bytes came from (versions and CPU), as this process sees it
    assert m["numerics"] == D.numerics_platform()
    assert m["numerics"]["numba"] == version("numba") and m["numerics"]["cpu"]
    assert set(m["files"]) == set(names) - {"manifest.json"}
    assert list(ds.runs.columns) == list(D.RUN_COLUMNS)
    assert list(ds.points.columns) == list(D.POINT_COLUMNS)
    assert m["n_runs"] == 6 and m["n_points"] == len(ds.points)


def test_runs_and_twins(tiny: tuple[Path, D.Dataset]) -> None:
    _, ds = tiny
    runs = ds.runs
    assert runs["run_id"].tolist() == list(range(6))
    assert (runs["status"] == "ok").all()
    twins = runs[~runs["cracked"]]
    assert (twins["twin_run_id"] == twins["run_id"]).all()
    assert (twins["crack_depth"] == 0).all()
    for _, row in runs[runs["cracked"]].iterrows():
        twin = runs.loc[runs["run_id"] == row["twin_run_id"]].iloc[0]
        for name in ("backlash", "error_amplitude", "speed", "mesh_damping_ratio"):
            assert row[name] == twin[name]
    assert sorted(runs["crack_depth"].round(6).unique().tolist()) == [0.0, 0.001, 0.004]


def test_points_per_run_and_teeth(tiny: tuple[Path, D.Dataset]) -> None:
    _, ds = tiny
    z1, revs = 21, 12
    pts = ds.points
    for run_id, group in pts.groupby("run_id"):
        mesh = group[group["section"] == "mesh"]
        rev = group[group["section"] == "revolution"]
        assert len(mesh) == revs * z1 and len(rev) == revs
        assert mesh["strobe"].tolist() == list(range(revs * z1))
        assert (mesh["tooth"] == mesh["strobe"] % z1).all()
        assert (rev["tooth"] == 0).all()
        # a revolution strobe is the mesh strobe z1·k (no noise here: identical values)
        np.testing.assert_array_equal(
            rev[["x0", "x1"]].to_numpy(), mesh[["x0", "x1"]].to_numpy()[::z1]
        )
        assert ds.runs.loc[run_id, "n_points"] == len(group)


def test_labels_follow_the_rule_from_the_stored_evidence(tiny: tuple[Path, D.Dataset]) -> None:
    _, ds = tiny
    thr = load_recipe(ds.path.parent / "tiny.toml").labels
    for _, row in ds.runs.iterrows():
        mesh_period = 1.0 / row["mesh_frequency"]
        chaotic = is_chaotic(
            row["period"] > 0 or row["revolution_period"] > 0,
            row["lyapunov"] * mesh_period,
            row["lyapunov_std"] * mesh_period,
            row["k01"],
            thr,
        )
        assert chaotic == row["chaotic"]
        pts = ds.points[ds.points["run_id"] == row["run_id"]]
        if chaotic:
            assert (pts["label"] == "chaotic").all()
        else:
            expected = np.where(pts["twin_distance"] > row["fault_threshold"], "fault", "periodic")
            assert (pts["label"].to_numpy() == expected).all()
        fraction = float((pts["label"] == "fault").mean())
        assert row["fault_fraction"] == pytest.approx(fraction)
        assert row["run_label"] == run_label(chaotic, fraction, thr)


def test_physical_ground_truth_of_the_tiny_set(tiny: tuple[Path, D.Dataset]) -> None:
    """b = 0: the healthy pair is period-1 (one point), the cracked pair period-21 at the mesh
    strobe and period-1 at the revolution strobe (one cracked tooth), and its section points
    move farther from the healthy point as the crack deepens (MODEL_NOTES C11).  b = 3e-5 m
    with er = 3e-5 m: chaotic with and without crack (C8/C9: chaos masks the crack)."""
    _, ds = tiny
    runs = ds.runs.set_index("run_id")
    regular = runs[runs["backlash"] == 0.0]
    twin = regular[~regular["cracked"]].iloc[0]
    assert twin["state"] == "periodic" and twin["period"] == 1 and twin["run_label"] == "healthy"
    cracked = regular[regular["cracked"]].sort_values("crack_depth")
    assert (cracked["period"] == 21).all() and (cracked["revolution_period"] == 1).all()
    assert (cracked["lyapunov"] < 0).all()
    far = [ds.points[ds.points["run_id"] == rid]["twin_distance"].max() for rid in cracked.index]
    assert far[0] < far[1]
    assert cracked.iloc[-1]["run_label"] == "faulty"
    impacting = runs[runs["backlash"] == 3e-5]
    assert (impacting["run_label"] == "chaotic").all()
    assert (impacting["lyapunov"] > 3 * impacting["lyapunov_std"]).all()


def test_spectrum_and_series_match_an_independent_simulation(
    tiny: tuple[Path, D.Dataset],
) -> None:
    """The stored spectrum and series of a run against ``simulate()`` (the dynamics module's
    own path) and a plain numpy FFT."""
    from gearfault.simulator.dynamics import simulate
    from gearfault.simulator.mesh.stiffness import mesh_stiffness

    _, ds = tiny
    row = ds.runs[(ds.runs["backlash"] == 0.0) & (ds.runs["crack_depth"] > 3e-3)].iloc[0]
    pair = paper_pair()
    crack = Crack(depth=float(row["crack_depth"]))
    table = mesh_stiffness(pair, crack, MeshOptions(slices=20, positions_per_mesh_period=32))
    op = Operating(backlash=0.0, error_amplitude=3e-5, mesh_damping_ratio=0.05)
    resp = simulate(
        pair,
        op,
        table,
        IntegrationOptions(
            steps_per_mesh_period=64, transient_revolutions=30, record_revolutions=12, keep_every=4
        ),
    )
    y = resp.y1
    per_rev = 16 * 21
    assert y.size == 12 * per_rev
    seg = y[-4 * per_rev :]
    amp = 2 * np.abs(np.fft.rfft(seg - seg.mean())) / seg.size
    freq, stored = ds.spectrum(int(row["run_id"]))
    f_m = row["mesh_frequency"]
    assert freq[-1] >= 4 * f_m
    n = stored.size
    np.testing.assert_allclose(stored[1:], amp[1:n], rtol=2e-6, atol=1e-7 * amp.max())
    k = round(f_m / (freq[1] - freq[0]))
    assert freq[k] == pytest.approx(f_m)
    assert stored[k] == pytest.approx(amp[k], rel=1e-6)
    # series: band-limited to the stored rate (numpy: zero the bins above its Nyquist)
    t, series = ds.series(int(row["run_id"]))
    last = y[-2 * per_rev :]
    spec = np.fft.rfft(last)
    n_out = 2 * 8 * 21
    nyquist = 2 * np.abs(spec[n_out // 2]) / last.size  # split differently by scipy
    spec[n_out // 2 :] = 0.0
    expected = np.fft.irfft(spec, last.size)[:: per_rev // (8 * 21)]
    np.testing.assert_allclose(series, expected, rtol=0, atol=1e-6 * np.ptp(last) + nyquist)
    # and close to the raw samples at those instants (the removed band is small here)
    assert np.max(np.abs(series - last[::2])) < 0.05 * np.ptp(last)
    np.testing.assert_allclose(t[:3], resp.time[-2 * per_rev :: 2][:3], rtol=1e-12)


def test_features_are_finite_for_every_ok_run(tiny: tuple[Path, D.Dataset]) -> None:
    _, ds = tiny
    f = ds.runs[[f"f_{n}" for n in D.FEATURE_NAMES]]
    assert np.isfinite(f[["f_rms", "f_kurtosis", "f_line_n1_m+0"]].to_numpy()).all()
    # the cracked regular run has stronger first-harmonic sidebands than its twin (C7)
    runs = ds.runs[ds.runs["backlash"] == 0.0].sort_values("crack_depth")
    side = runs["f_line_n1_m+1"] + runs["f_line_n1_m-1"]
    assert side.iloc[-1] > 10 * side.iloc[0]


# ---------------------------------------------------------------------------------------------
# sensor signal and noise
# ---------------------------------------------------------------------------------------------
def test_acceleration_matches_the_derivative_of_the_velocity() -> None:
    from gearfault.simulator.dynamics import build_model, simulate
    from gearfault.simulator.mesh.stiffness import mesh_stiffness

    pair = paper_pair()
    table = mesh_stiffness(pair, Crack(depth=2e-3), MeshOptions(slices=20))
    op = Operating(backlash=0.0, error_amplitude=1e-5)
    opts = IntegrationOptions(
        steps_per_mesh_period=256, transient_revolutions=5, record_revolutions=2
    )
    resp = simulate(pair, op, table, opts)
    model = build_model(pair, op, table)
    acc = D.sensor_signal("acceleration", "y1", resp.time, resp.state, model)
    numeric = np.gradient(resp.state[:, 5], resp.sample_interval)
    inner = slice(2, -2)
    err = np.max(np.abs(acc[inner] - numeric[inner]))
    assert err < 2e-3 * np.ptp(acc)
    vel = D.sensor_signal("velocity", "x", resp.time, resp.state, model)
    np.testing.assert_array_equal(vel, resp.state[:, 9])
    with pytest.raises(ValueError, match="quantity"):
        D.sensor_signal("jerk", "y1", resp.time, resp.state, model)


NOISY = TINY.replace('quantity = "displacement"', 'quantity = "velocity"\nsnr_db = 20.0')


def test_noise_has_the_stated_snr_and_is_seeded_per_run(tmp_path: Path) -> None:
    recipe = load_recipe(tiny_recipe_file(tmp_path, NOISY))
    spec = recipe.plan()[1]
    one = D.simulate_run(recipe, spec)
    again = D.simulate_run(recipe, spec)
    assert one.ok
    np.testing.assert_array_equal(one.mesh_measured, again.mesh_measured)
    noise = one.mesh_measured - one.mesh_clean
    assert noise.shape == (12 * 21, 2)
    # std = AC RMS of the coordinate's trajectory / 10^(20/20); ~4.5 % sampling error at n = 252
    ratio = np.std(noise, axis=0) / (one.row["sensor_rms"] / 10.0)
    assert ratio[1] == pytest.approx(1.0, abs=0.15)  # x1 = v_y1 = the sensor's own quantity
    assert one.row["noise_std"] == pytest.approx(one.row["sensor_rms"] / 10.0)
    # the same run measured as displacement: the sensor RMS is then y1's own, so x0's noise
    # follows it as x1's followed the velocity (the clean section is the same run's)
    displacement = load_recipe(
        tiny_recipe_file(
            tmp_path, NOISY.replace('quantity = "velocity"', 'quantity = "displacement"')
        )
    )
    shown = D.simulate_run(displacement, displacement.plan()[1])
    np.testing.assert_array_equal(shown.mesh_clean, one.mesh_clean)
    y_ratio = np.std(shown.mesh_measured - shown.mesh_clean, axis=0)[0] / (
        shown.row["sensor_rms"] / 10.0
    )
    assert y_ratio == pytest.approx(1.0, abs=0.15)
    # a revolution point is the mesh point z1·k, measured once
    np.testing.assert_array_equal(one.revolution_measured, one.mesh_measured[::21])
    # another run draws other noise
    other = D.simulate_run(recipe, recipe.plan()[2])
    assert not np.allclose(other.mesh_measured - other.mesh_clean, noise)


# ---------------------------------------------------------------------------------------------
# files: determinism, checksums, resume, loaders
# ---------------------------------------------------------------------------------------------
def test_two_loky_workers_give_byte_identical_files(
    tiny: tuple[Path, D.Dataset], tmp_path: Path
) -> None:
    base, ds = tiny
    out = tmp_path / "two"
    D.generate_dataset(base / "tiny.toml", out, workers=2, backend="loky", progress=False)
    assert file_bytes(out) == file_bytes(ds.path)


def test_dask_backend_gives_byte_identical_files(
    tiny: tuple[Path, D.Dataset], tmp_path: Path
) -> None:
    distributed = pytest.importorskip("distributed")
    base, ds = tiny
    out = tmp_path / "dask"
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        D.generate_dataset(
            base / "tiny.toml", out, backend="dask", scheduler=client, progress=False
        )
    assert file_bytes(out) == file_bytes(ds.path)


@pytest.mark.slow
def test_dask_process_cluster_gives_byte_identical_files(
    tiny: tuple[Path, D.Dataset], tmp_path: Path
) -> None:
    pytest.importorskip("distributed")
    base, ds = tiny
    out = tmp_path / "dask-processes"
    D.generate_dataset(base / "tiny.toml", out, workers=2, backend="dask", progress=False)
    assert file_bytes(out) == file_bytes(ds.path)


def test_resume_keeps_finished_chunks_and_recomputes_partial_ones(
    tiny: tuple[Path, D.Dataset], tmp_path: Path
) -> None:
    base, ds = tiny
    out = tmp_path / "resume"
    first = D.generate_dataset(
        base / "tiny.toml", out, backend="sequential", progress=False, chunks=[0]
    )
    assert first.computed_chunks == (0,)
    assert not (out / "manifest.json").exists()
    with pytest.raises(ValueError, match="unfinished"):
        D.load_dataset(out)
    stamp = (out / "runs/part-00000.parquet").stat().st_mtime_ns
    # a half-finished chunk 1: its parts written, its record not (killed before the record),
    # and a stray temporary file of a killed writer
    shutil.copy(ds.path / "runs/part-00001.parquet", out / "runs/part-00001.parquet")
    (out / "points/part-00001.parquet").write_bytes(b"PAR1 half written")
    (out / "points/.part-00001.parquet.abc.tmp.parquet").write_bytes(b"junk")
    second = D.generate_dataset(base / "tiny.toml", out, backend="sequential", progress=False)
    assert second.computed_chunks == (1,) and second.reused_chunks == (0,)
    assert (out / "runs/part-00000.parquet").stat().st_mtime_ns == stamp
    assert file_bytes(out) == file_bytes(ds.path)
    third = D.generate_dataset(base / "tiny.toml", out, backend="sequential", progress=False)
    assert third.computed_chunks == () and third.reused_chunks == (0, 1)


def test_a_set_killed_before_its_manifest_is_finished_by_the_next_call(
    tiny: tuple[Path, D.Dataset],
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    """Every chunk finished, the manifest not yet written (a kill between the two): the next
    call computes nothing, writes the manifest and says so; it used to print "complete;
    nothing to do" as for a set that was already finished."""
    base, ds = tiny
    out = tmp_path / "nomanifest"

    def killed(*_args: object) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(D, "_write_manifest", killed)
    with pytest.raises(KeyboardInterrupt):
        D.generate_dataset(base / "tiny.toml", out, backend="sequential", progress=False)
    monkeypatch.undo()
    assert not (out / D.MANIFEST).exists()
    args = ["dataset", "generate", "--recipe", str(base / "tiny.toml"), "--out", str(out)]
    assert main([*args, "--backend", "sequential", "--quiet"]) == 0
    text = capsys.readouterr().out
    assert "0 runs in 0 chunks computed" in text and "2 finished chunks kept" in text
    assert file_bytes(out) == file_bytes(ds.path)
    assert main([*args, "--backend", "sequential", "--quiet"]) == 0
    again = capsys.readouterr().out
    assert "complete (" in again and "nothing to do" in again
    report = D.generate_dataset(base / "tiny.toml", out, backend="sequential", progress=False)
    assert not report.manifest_written and report.reused_chunks == (0, 1)


def test_a_set_begun_under_the_old_plan_scheme_is_not_resumed(tmp_path: Path) -> None:
    """Plan scheme 2 draws other runs from the same text of a Sobol' recipe; a set (finished or
    not) made under scheme 1 carries the scheme-1 digest (the recipe's JSON alone) and must be
    refused with that reason, not resumed with this version's runs.  A grid plan did not
    change: its digest is still the recipe's alone."""
    import hashlib

    def json_digest(recipe: D.Recipe) -> str:
        text = json.dumps(recipe.to_dict(), sort_keys=True, allow_nan=True, separators=(",", ":"))
        return hashlib.sha256(text.encode("utf-8")).hexdigest()

    grid = D.load_recipe(tiny_recipe_file(tmp_path))
    assert grid.sha256() == json_digest(grid)
    text = TINY.replace('method = "grid"', 'method = "sobol"\npoints = 2\ncracks_per_point = 1')
    text = text.replace("backlash = [0.0, 3.0e-5]", "backlash = { min = 0.0, max = 3.0e-5 }")
    text = text.replace("depth = [1.0e-3, 4.0e-3]", "depth = { min = 1.0e-3, max = 4.0e-3 }")
    recipe = D.load_recipe(tiny_recipe_file(tmp_path, text))
    scheme_1 = json_digest(recipe)
    assert scheme_1 != recipe.sha256()
    out = tmp_path / "set"
    D.generate_dataset(recipe, out, backend="sequential", progress=False, chunks=[0])
    progress = out / D.PROGRESS / "recipe.json"
    record = json.loads(progress.read_text())
    progress.write_text(json.dumps({**record, "recipe_sha256": scheme_1}))
    refusal = (
        r"unfinished dataset of the same recipe drawn under another plan scheme .*scheme 2\); "
        "choose a new directory or delete it"
    )
    with pytest.raises(ValueError, match=refusal):
        D.generate_dataset(recipe, out, backend="sequential", progress=False)
    progress.write_text(json.dumps(record))
    D.generate_dataset(recipe, out, backend="sequential", progress=False)  # resumed, finished
    manifest = out / D.MANIFEST
    manifest.write_text(manifest.read_text().replace(recipe.sha256(), scheme_1))
    with pytest.raises(ValueError, match="same recipe drawn under another plan scheme"):
        D.generate_dataset(recipe, out, backend="sequential", progress=False)
    other = D.load_recipe(tiny_recipe_file(tmp_path, text.replace("seed = 5", "seed = 6")))
    differs = r"another recipe \('test-tiny', sha256 .*differs in seed"
    with pytest.raises(ValueError, match=differs):
        D.generate_dataset(other, out, backend="sequential", progress=False)
    # a set written before a setting existed (its recorded recipe lacks the key): said so
    doc = json.loads(manifest.read_text())
    del doc["recipe"]["analysis"]["lyapunov_extension"]
    doc["recipe_sha256"] = "0" * 64
    manifest.write_text(json.dumps(doc))
    with pytest.raises(ValueError) as err:
        D.generate_dataset(recipe, out, backend="sequential", progress=False)
    earlier = "the same recipe under the defaults of an earlier gearfault ('test-tiny', "
    assert earlier + "sha256 " in str(err.value)
    assert str(err.value).endswith(
        f"this version's {recipe.sha256()[:12]}…: settings added since: "
        "analysis.lyapunov_extension); choose a new directory"
    )


def test_other_recipe_or_foreign_directory_is_refused(
    tiny: tuple[Path, D.Dataset], tmp_path: Path
) -> None:
    _, ds = tiny
    other = tiny_recipe_file(tmp_path, TINY.replace("seed = 5", "seed = 6"))
    with pytest.raises(ValueError, match="another recipe"):
        D.generate_dataset(other, ds.path, backend="sequential", progress=False)
    foreign = tmp_path / "foreign"
    foreign.mkdir()
    (foreign / "notes.txt").write_text("mine")
    with pytest.raises(ValueError, match="not empty"):
        D.generate_dataset(other, foreign, backend="sequential", progress=False)


@pytest.mark.parametrize(
    ("part", "damage", "message"),
    [
        ("points/part-00001.parquet", "truncate", "points/part-00001.parquet: checksum"),
        ("arrays/part-00000.npz", "flip", "arrays/part-00000.npz: checksum"),
        ("runs/part-00001.parquet", "delete", "runs/part-00001.parquet: missing"),
    ],
)
def test_damaged_parts_are_reported_by_name(
    tiny: tuple[Path, D.Dataset], tmp_path: Path, part: str, damage: str, message: str
) -> None:
    _, ds = tiny
    copy = tmp_path / "copy"
    shutil.copytree(ds.path, copy)
    target = copy / part
    data = target.read_bytes()
    if damage == "truncate":
        target.write_bytes(data[: len(data) // 2])
    elif damage == "flip":
        target.write_bytes(data[:100] + bytes([data[100] ^ 0xFF]) + data[101:])
    else:
        target.unlink()
    with pytest.raises(D.DatasetCorrupted, match=message) as info:
        D.load_dataset(copy)
    assert info.value.problems == [p for p in info.value.problems if part in p]
    if damage == "truncate":
        with pytest.raises(D.DatasetCorrupted, match=f"{part}: unreadable"):
            D.load_dataset(copy, verify=False)


@pytest.mark.parametrize(
    ("field", "value"),
    [("seed", 12345), ("thresholds", {"chaos_lyapunov": 0.5}), ("sensor", {"unit": "g"})],
)
def test_an_edited_manifest_is_refused(
    tiny: tuple[Path, D.Dataset], tmp_path: Path, field: str, value: object
) -> None:
    """The parts' checksums cannot show an edit of the manifest itself (seed, thresholds,
    sensor); its own checksum does, whatever the file's layout."""
    _, ds = tiny
    copy = tmp_path / "copy"
    shutil.copytree(ds.path, copy)
    path = copy / D.MANIFEST
    manifest = json.loads(path.read_text(encoding="utf-8"))
    assert manifest[D.SEAL] == D.manifest_seal(manifest)
    # another layout of the same content is the same manifest
    path.write_text(json.dumps(manifest, indent=4, sort_keys=True), encoding="utf-8")
    assert D.load_dataset(copy).manifest[field] == ds.manifest[field]
    edited = {**manifest, field: value}
    path.write_text(json.dumps(edited, indent=1), encoding="utf-8")
    with pytest.raises(D.DatasetCorrupted, match=r"manifest\.json: edited after it was written"):
        D.load_dataset(copy)
    with pytest.raises(D.DatasetCorrupted, match="edited after it was written"):
        D.load_dataset(copy, verify=False)
    # a set written before manifests carried their own checksum still loads
    del edited[D.SEAL]
    path.write_text(json.dumps(edited, indent=1), encoding="utf-8")
    assert D.load_dataset(copy).manifest[field] == value


def test_readable_by_pandas_pyarrow_dask_and_numpy(tiny: tuple[Path, D.Dataset]) -> None:
    dd = pytest.importorskip("dask.dataframe")
    _, ds = tiny
    runs = pd.read_parquet(ds.path / "runs")
    assert sorted(runs["run_id"].tolist()) == list(range(6))
    lazy = dd.read_parquet(str(ds.path / "points"))
    assert int(lazy["run_id"].count().compute()) == len(ds.points)
    counts = lazy.groupby("label")["run_id"].count().compute().sort_index()
    expected = ds.points.groupby("label")["run_id"].count().sort_index()
    assert counts.to_dict() == expected.to_dict()
    with np.load(ds.path / "arrays/part-00000.npz", allow_pickle=False) as npz:
        assert npz["spectrum"].shape == (
            3,
            D.spectrum_orders(load_recipe(ds.path.parent / "tiny.toml")).size,
        )
        assert npz["run_id"].tolist() == [0, 1, 2]
    manifest = json.loads((ds.path / "manifest.json").read_text())
    assert manifest["counts"]["run_label"] == ds.runs["run_label"].value_counts().to_dict()


def test_failed_run_is_recorded_and_the_set_goes_on(tmp_path: Path) -> None:
    # at 50 rad/s a step of T_m / 64 puts the stiffest mode beyond RK4's stability limit
    text = TINY.replace("backlash = [0.0, 3.0e-5]", "backlash = 0.0\nspeed = [1047.0, 50.0]")
    out = tmp_path / "fail"
    report = D.generate_dataset(
        tiny_recipe_file(tmp_path, text), out, backend="sequential", progress=False
    )
    ds = D.load_dataset(out)
    bad = ds.runs[ds.runs["speed"] < 100.0]
    assert report.failed_runs == len(bad) == 3
    assert (bad["status"] == "failed").all()
    assert bad["failure"].str.startswith("SimulationDiverged: simulation diverged").all()
    assert bad["failure"].str.contains("speed = 477.46").all()  # r/min, named in the reason
    assert np.isnan(ds.arrays["spectrum"][bad.index]).all()
    assert not (ds.points["run_id"].isin(bad["run_id"])).any()
    assert (ds.runs.loc[~ds.runs.index.isin(bad.index), "status"] == "ok").all()
    assert ds.manifest["failed_runs"] == bad["run_id"].tolist()


def test_cli_generate_fails_when_every_run_failed(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # 50 rad/s diverges (previous test): with only that speed no run survives
    text = TINY.replace("backlash = [0.0, 3.0e-5]", "backlash = 0.0\nspeed = 50.0")
    out = tmp_path / "all-failed"
    argv = ["dataset", "generate", "--recipe", str(tiny_recipe_file(tmp_path, text)), "--out",
            str(out), "--backend", "sequential", "--quiet"]  # fmt: skip
    assert main(argv) == 2
    captured = capsys.readouterr()
    assert "3 failed runs; 3 runs in all" in captured.out
    assert captured.err == (
        "gearfault: error: every one of the 3 runs failed, so the dataset holds no section; the "
        f"reasons are in its runs table's failure column (gearfault dataset info {out})\n"
    )
    assert (D.load_dataset(out).runs["status"] == "failed").all()
    assert main(argv) == 2  # asked again: finished, and still nothing in it
    assert "every one of the 3 runs failed" in capsys.readouterr().err


# ---------------------------------------------------------------------------------------------
# command line
# ---------------------------------------------------------------------------------------------
def test_cli_generate_info_and_plan(
    tiny: tuple[Path, D.Dataset], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    base, ds = tiny
    out = tmp_path / "cli"
    assert main(["dataset", "generate", "--recipe", str(base / "tiny.toml"), "--out", str(out),
                 "--workers", "1", "--backend", "sequential", "--quiet"]) == 0  # fmt: skip
    assert "6 runs in 2 chunks computed" in capsys.readouterr().out
    assert file_bytes(out) == file_bytes(ds.path)
    assert main(["dataset", "info", str(out)]) == 0
    text = capsys.readouterr().out
    assert "run labels:   healthy 1  faulty 2  chaotic 3" in text
    assert "checksums: all files match" in text and "failures: 0" in text
    assert "and the manifest its own checksum" in text
    # every coverage line and threshold says its unit
    coverage = text.split("parameter coverage")[1].split("\n\n")[0].splitlines()[1:]
    assert len(coverage) >= 5 and all(re.match(r"  \w+ \[[^?\]]+\] +min ", c) for c in coverage)
    assert "backlash [m]" in text and "speed [rad/s]" in text and "fault_floor = " in text
    assert "lyapunov_threshold = 0.01 [λ·T_m]" in text
    assert f"computed with: python {platform.python_version()}" in text
    assert "backlash" in text and "crack_depth" in text
    assert main(["dataset", "plan", "--recipe", str(base / "tiny.toml")]) == 0
    assert "6 runs (2 healthy twins, 4 cracked) in 2 chunks" in capsys.readouterr().out
    assert main(["dataset", "generate", "--recipe", str(base / "tiny.toml"), "--out", str(out),
                 "--backend", "sequential", "--quiet"]) == 0  # fmt: skip
    assert "nothing to do" in capsys.readouterr().out


def test_cli_errors_are_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    def one_line_error(argv: list[str]) -> str:
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert "Traceback" not in err
        lines = err.splitlines()
        assert len(lines) == 1 and lines[0].startswith("gearfault: error: ")
        return lines[0].removeprefix("gearfault: error: ")

    bad = tmp_path / "bad.toml"
    bad.write_text('seed = 1\n[design]\nmethod = "grid"\n[design.operating]\nbacklash = "x"\n')
    out = tmp_path / "o"
    assert one_line_error(["dataset", "generate", "--recipe", str(bad), "--out", str(out)]) == (
        "bad.toml: recipe [design.operating].backlash = 'x' has the wrong type (str); expected a "
        "number, a list of levels or a table {min, max, scale, count}"
    )
    good = tiny_recipe_file(tmp_path)
    generate = ["dataset", "generate", "--recipe", str(good), "--out", str(out)]
    assert one_line_error([*generate, "--workers", "0"]) == (
        "--workers = 0 is out of range; allowed >= 1"
    )
    assert one_line_error([*generate, "--backend", "sequential", "--scheduler", "tcp://x:1"]) == (
        "--scheduler 'tcp://x:1' needs --backend dask, got --backend sequential"
    )
    assert not out.exists()  # refused before anything was written
    assert one_line_error(["dataset", "info", str(tmp_path)]) == (
        f"{str(tmp_path)!r} is not a dataset: manifest.json is missing"
    )


def test_recipe_of_the_manifest_rebuilds_the_plan(tiny: tuple[Path, D.Dataset]) -> None:
    _, ds = tiny
    again = recipe_from_dict(ds.manifest["recipe"])
    assert again.sha256() == ds.manifest["recipe_sha256"]
    assert len(again.plan()) == len(ds.runs)
    assert math.isinf(ds.runs["noise_snr_db"].iloc[0])
