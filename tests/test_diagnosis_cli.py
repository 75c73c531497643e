"""``gearfault train / diagnose / evaluate`` end to end on the committed datasets."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from recordings import RECORDINGS as SPECTRAQUEST

from gearfault.cli import main

ROOT = Path(__file__).resolve().parents[1]
REFERENCE = ROOT / "datasets" / "reference"
HELDOUT = ROOT / "datasets" / "heldout_operating"
RECORDINGS = SPECTRAQUEST

pytestmark = pytest.mark.skipif(
    not (REFERENCE / "manifest.json").exists() or not (HELDOUT / "manifest.json").exists(),
    reason="committed datasets absent",
)


@pytest.fixture(scope="module")
def model(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("models") / "ref-hdbscan"
    rc = main(
        [
            "train",
            "--data",
            str(REFERENCE),
            "--method",
            "hdbscan",
            "--out",
            str(out),
            "--heldout",
            str(HELDOUT),
        ]
    )
    assert rc == 0
    return out


def test_train_writes_model_and_card(model: Path, capsys: pytest.CaptureFixture[str]) -> None:
    doc = json.loads(model.with_suffix(".json").read_text())
    card = doc["card"]
    assert card["training_data"]["n_sections"] == 256
    assert len(card["training_data"]["points_sha256"]) == 64
    assert card["training_data"]["dataset_recipe_sha256"]
    scores = card["heldout_scores"]["heldout_operating"]
    assert 0.0 <= scores["point_macro_f1"] <= 1.0
    found = scores["rates_with_counts"]["large_crack_detection"]
    assert found["count"] / found["of"] == pytest.approx(scores["large_crack_detection"])
    low, high = found["interval_95"]
    assert low <= scores["large_crack_detection"] <= high
    assert card["hyper_parameters"]["min_samples"] == 5
    assert doc["input"] == {
        "kind": "section",
        "section": "mesh",
        "coordinates": ["y1", "v_y1"],
        "strobes_per_revolution": 21,
    }


def test_evaluate_passes_and_fails_the_bar(
    model: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    report = tmp_path / "scores.json"
    rc = main(["evaluate", "--model", str(model), "--data", str(HELDOUT), "--json", str(report)])
    assert rc == 0
    out = capsys.readouterr().out
    assert "| HDBSCAN |" in out
    f1 = json.loads(report.read_text())["held-out heldout_operating"]["clean"]["HDBSCAN"]
    value = f1["points"]["macro_f1"]
    assert (
        main(
            [
                "evaluate",
                "--model",
                str(model),
                "--data",
                str(HELDOUT),
                "--min-macro-f1",
                f"{value - 0.01:.4f}",
            ]
        )
        == 0
    )
    assert (
        main(
            [
                "evaluate",
                "--model",
                str(model),
                "--data",
                str(HELDOUT),
                "--min-macro-f1",
                f"{min(value + 0.01, 1.0):.4f}",
            ]
        )
        == 1
    )
    assert "below the bar" in capsys.readouterr().err


def test_diagnose_dataset_writes_table_json_and_plot(
    model: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    csv, js, png = tmp_path / "t.csv", tmp_path / "t.json", tmp_path / "f.png"
    rc = main(
        [
            "diagnose",
            "--model",
            str(model),
            str(HELDOUT),
            "--csv",
            str(csv),
            "--json",
            str(js),
            "--plot",
            str(png),
            "--max-plots",
            "3",
        ]
    )
    assert rc == 0
    lines = csv.read_text().splitlines()
    assert lines[0].startswith("section,label,dataset_label,confidence")
    assert len(lines) == 1 + 256
    doc = json.loads(js.read_text())
    assert len(doc["points"]["labels"]) == 256 * 420
    assert png.stat().st_size > 10_000 and png.read_bytes()[:4] == b"\x89PNG"


def test_diagnose_a_response_file(
    model: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from gearfault.params import Crack, IntegrationOptions, Operating, paper_pair
    from gearfault.simulator.dynamics import simulate

    resp = simulate(
        paper_pair(),
        Operating(mesh_damping_ratio=0.08),
        options=IntegrationOptions(transient_revolutions=40, record_revolutions=20),
        crack=Crack(depth=3e-3),
    )
    path = resp.save(tmp_path / "run.npz")
    assert main(["diagnose", "--model", str(model), str(path)]) == 0
    out = capsys.readouterr().out
    assert "faulty" in out.splitlines()[1]  # a regular 3 mm crack at ζ_m = 0.08


def test_tampered_model_is_a_one_line_error(
    model: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bad = tmp_path / "bad"
    text = model.with_suffix(".json").read_text().replace('"min_samples": 5', '"min_samples": 6')
    bad.with_suffix(".json").write_text(text)
    bad.with_suffix(".npz").write_bytes(model.with_suffix(".npz").read_bytes())
    assert main(["evaluate", "--model", str(bad), "--data", str(HELDOUT)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "content hash mismatch" in err[0]


@pytest.mark.skipif(not (RECORDINGS / "h30hz0.csv.gz").exists(), reason="recordings absent")
def test_train_on_healthy_recordings_and_diagnose_a_broken_one(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "real"
    rc = main(
        [
            "train",
            "--recordings",
            str(RECORDINGS / "h30hz20.csv.gz"),
            str(RECORDINGS / "h30hz40.csv.gz"),
            "--method",
            "dbscan",
            "--out",
            str(out),
            "--false-alarm-rate",
            "0.05",
            "--features",
            "a1.sideband_level_factor,a1.sideband_index,a1.raw_rms",
        ]
    )
    assert rc == 0
    assert main(["diagnose", "--model", str(out), str(RECORDINGS / "b30hz20.csv.gz")]) == 0
    first = capsys.readouterr().out.splitlines()
    assert any("recording b30hz20.csv.gz: faulty" in line for line in first)


def test_section_model_refuses_recording_flags(
    model: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    for flag, value in (("--rpm", "10000"), ("--fs", "112000")):
        assert main(["diagnose", "--model", str(model), str(HELDOUT), flag, value]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1
        assert f"{flag} applies to recordings; this model (ref-hdbscan.json) judges" in err
    rc = main(["train", "--data", str(HELDOUT), "--method", "dbscan", "--out", "x", "--rpm", "1"])
    assert rc == 2
    assert "--rpm applies to --recordings" in capsys.readouterr().err
