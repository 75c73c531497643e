"""The committed datasets (datasets/reference, datasets/heldout_*): intact, balanced, current.

One test regenerates the last chunk of each committed set with the current code (≈ 10 s for
the four, so it runs by default: the diagnosis tests and the CI gate read these sets) and compares
it with the committed part: it fails when the simulator, the analysis or the labelling changed
since the sets were generated (then regenerate them, see docs/notes/dataset.md).  On the
platform the manifest names (``numerics``: library versions and CPU) the comparison is byte for
byte; elsewhere chaotic runs may take other bits and a borderline run another state, so it asks
what a code change would break: the same runs and operating points, the sections of the runs
periodic on both sides equal to 1e-6 of their extent, and most runs in the same state.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from gearfault.simulator import dataset as D
from gearfault.simulator.recipe import load_recipe

ROOT = Path(__file__).resolve().parents[1] / "datasets"
SETS = ("reference", "heldout_operating", "heldout_depth", "heldout_noise")


def _load(name: str) -> D.Dataset:
    return D.load_dataset(ROOT / name, verify=True)


@pytest.mark.parametrize("name", SETS)
def test_committed_set_matches_its_recipe_and_checksums(name: str) -> None:
    ds = _load(name)
    recipe = load_recipe(ROOT / f"{name}.toml")
    assert ds.manifest["recipe_sha256"] == recipe.sha256()
    assert len(ds.runs) == len(recipe.plan())
    assert (ds.runs["status"] == "ok").all()
    size = sum(p.stat().st_size for p in (ROOT / name).rglob("*") if p.is_file())
    assert size < 20e6


def test_reference_set_is_balanced() -> None:
    ds = _load("reference")
    runs = ds.runs
    counts = runs["run_label"].value_counts()
    for label in ("healthy", "faulty", "chaotic"):
        assert counts[label] >= 0.2 * len(runs), counts.to_dict()
    faulty = runs[runs["run_label"] == "faulty"]
    assert sorted(faulty["crack_depth"].round(6).unique()) == [0.0005, 0.001, 0.002, 0.003, 0.004]
    assert (~runs.loc[runs["run_label"] == "faulty", "cracked"]).sum() == 0
    point_counts = ds.points["label"].value_counts()
    assert min(point_counts[k] for k in ("periodic", "fault", "chaotic")) > 0.1 * len(ds.points)
    # a twin is never faulty (it is its own reference); the twins of faulty runs are healthy,
    # except where the crack tamed a chaotic pair (then the run lies off the chaotic cloud)
    twins = runs.set_index("run_id").loc[faulty["twin_run_id"]]
    assert (twins["run_label"] != "faulty").all()
    assert (twins["run_label"] == "healthy").mean() > 0.95
    assert (runs.loc[~runs["cracked"], "run_label"] != "faulty").all()


def test_heldout_sets_differ_from_the_reference_as_documented() -> None:
    ref = _load("reference").runs
    op = _load("heldout_operating").runs
    depth = _load("heldout_depth").runs
    noise = _load("heldout_noise").runs
    assert op["input_torque"].min() > ref["input_torque"].max()
    ref_depths = set(ref["crack_depth"].round(6))
    assert not (set(depth.loc[depth["cracked"], "crack_depth"].round(6)) & ref_depths)
    assert noise["noise_snr_db"].max() < ref["noise_snr_db"].min()
    for runs in (op, depth, noise):
        assert set(runs["run_label"]) == {"healthy", "faulty", "chaotic"}
    assert all(math.isfinite(v) for v in noise["noise_snr_db"])


@pytest.mark.parametrize("name", SETS)
def test_regenerating_a_chunk_reproduces_the_committed_set(name: str, tmp_path: Path) -> None:
    ds = _load(name)
    last = int(ds.manifest["n_chunks"]) - 1
    out = tmp_path / name
    D.generate_dataset(
        ROOT / f"{name}.toml", out, backend="sequential", progress=False, chunks=[last]
    )
    if ds.manifest.get("numerics") == D.numerics_platform():
        for kind in D.PARTS:
            rel = D.part_name(kind, last)
            assert (out / rel).read_bytes() == (ROOT / name / rel).read_bytes(), rel
    else:
        _agrees_to_round_off(ds, out, last)
    spectra = ds.arrays["spectrum"]
    assert np.isfinite(spectra).all()


def _agrees_to_round_off(ds: D.Dataset, out: Path, chunk: int) -> None:
    """The regenerated chunk ``out`` against the committed one, on another platform."""
    import pyarrow.parquet as pq

    new_runs = pq.read_table(out / D.part_name("runs", chunk)).to_pandas()
    new_points = pq.read_table(out / D.part_name("points", chunk)).to_pandas()
    old_runs = ds.runs[ds.runs["chunk"] == chunk].reset_index(drop=True)
    operating = ["run_id", "speed", "input_torque", "backlash", "error_amplitude", "crack_depth"]
    assert new_runs[operating].equals(old_runs[operating])
    same_state = (new_runs["state"] == old_runs["state"]) & (
        new_runs["run_label"] == old_runs["run_label"]
    )
    assert same_state.mean() >= 0.8, old_runs.loc[~same_state, ["run_id", "state"]]
    periodic = same_state & (old_runs["state"] == "periodic")
    assert periodic.sum() >= 0.3 * len(old_runs)
    agree = []
    for run_id in old_runs.loc[periodic, "run_id"]:
        a = ds.points[ds.points["run_id"] == run_id][["x0", "x1"]].to_numpy()
        b = new_points[new_points["run_id"] == run_id][["x0", "x1"]].to_numpy()
        extent = np.ptp(a, axis=0) + 1e-300
        agree.append(a.shape == b.shape and bool(np.all(np.abs(a - b) <= 1e-6 * extent)))
    assert np.mean(agree) >= 0.9, agree
