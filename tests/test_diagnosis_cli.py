"""``gearfault train / diagnose / evaluate`` end to end on the committed datasets."""

from __future__ import annotations

import json
import re
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pytest
from recordings import RECORDINGS as SPECTRAQUEST

from gearfault.cli import main
from gearfault.diagnosis.evaluate import SectionData, load_sections
from gearfault.diagnosis.inputs import POINT_LABELS, SECTION_LABELS
from gearfault.diagnosis.modelfile import load_model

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


@pytest.fixture(scope="module")
def heldout_diagnosis(model: Path) -> tuple[SectionData, Any]:
    """The held-out set and the written model's diagnosis of it, made with the library."""
    data = load_sections(HELDOUT)
    return data, load_model(model).estimator.diagnose(data.X, data.groups)


def _listed(params: dict[str, Any]) -> dict[str, Any]:
    """``get_params`` as the JSON card stores it (tuples become lists)."""
    return {k: list(v) if isinstance(v, tuple) else v for k, v in params.items()}


def test_train_writes_model_and_card(
    model: Path,
    heldout_diagnosis: tuple[SectionData, Any],
    capsys: pytest.CaptureFixture[str],
) -> None:
    from sklearn.metrics import accuracy_score, adjusted_rand_score, f1_score

    from gearfault.diagnosis.estimators import HDBSCANDiagnoser

    doc = json.loads(model.with_suffix(".json").read_text())
    card = doc["card"]
    assert card["training_data"]["n_sections"] == 256
    # the checksum is that of the very points the library reads from the training directory
    trained = load_sections(REFERENCE)
    assert card["training_data"]["points_sha256"] == trained.digest()
    assert card["training_data"]["n_points"] == trained.X.shape[0] == 256 * 420
    manifest = json.loads((REFERENCE / "manifest.json").read_text())
    assert card["training_data"]["dataset_recipe_sha256"] == manifest["recipe_sha256"]
    # held-out scores: the written model, loaded and scored here, gives the card's numbers
    test, d = heldout_diagnosis
    scores = card["heldout_scores"]["heldout_operating"]
    point_f1 = f1_score(
        test.y, d.point_labels, average=None, labels=["periodic", "fault", "chaotic"]
    )
    assert scores["point_macro_f1"] == pytest.approx(
        f1_score(test.y, d.point_labels, average="macro"), abs=1e-12
    )
    assert scores["point_f1"] == pytest.approx(
        dict(zip(["periodic", "fault", "chaotic"], point_f1, strict=True)), abs=1e-12
    )
    assert scores["point_accuracy"] == pytest.approx(
        accuracy_score(test.y, d.point_labels), abs=1e-12
    )
    assert scores["adjusted_rand_index"] == pytest.approx(
        adjusted_rand_score(test.y, d.point_labels), abs=1e-12
    )
    runs = test.runs.loc[d.section_ids]
    truth = runs["run_label"].to_numpy().astype(str)
    assert scores["section_macro_f1"] == pytest.approx(
        f1_score(truth, d.section_labels, average="macro"), abs=1e-12
    )
    assert scores["section_accuracy"] == pytest.approx(
        accuracy_score(truth, d.section_labels), abs=1e-12
    )
    regular = ~runs["chaotic"].to_numpy(dtype=bool)
    depth = runs["crack_depth"].to_numpy(dtype=np.float64)
    big = regular & (depth >= 1e-3)
    found = scores["rates_with_counts"]["large_crack_detection"]
    assert (found["count"], found["of"]) == (
        int(np.sum(d.section_labels[big] == "faulty")),
        int(big.sum()),
    )
    assert found["count"] / found["of"] == pytest.approx(scores["large_crack_detection"])
    low, high = found["interval_95"]
    assert low <= scores["large_crack_detection"] <= high
    alarms = scores["rates_with_counts"]["false_alarm_faulty"]
    healthy = regular & (depth == 0)
    assert (alarms["count"], alarms["of"]) == (
        int(np.sum(d.section_labels[healthy] == "faulty")),
        int(healthy.sum()),
    )
    chaos = scores["rates_with_counts"]["chaos_recognition"]
    assert (chaos["count"], chaos["of"]) == (
        int(np.sum(d.section_labels[truth == "chaotic"] == "chaotic")),
        int(np.sum(truth == "chaotic")),
    )
    # hyper-parameters: the loaded estimator's, the file's, and the defaults (no flag given)
    assert card["hyper_parameters"] == _listed(load_model(model).estimator.get_params())
    assert card["hyper_parameters"] == doc["params"]
    assert card["hyper_parameters"] == _listed(
        HDBSCANDiagnoser(strobes_per_revolution=21).get_params()
    )
    assert card["hyper_parameters"]["min_samples"] == 5
    assert doc["input"] == {
        "kind": "section",
        "section": "mesh",
        "coordinates": ["y1", "v_y1"],
        "strobes_per_revolution": 21,
    }


def test_evaluate_passes_and_fails_the_bar(
    model: Path,
    heldout_diagnosis: tuple[SectionData, Any],
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
) -> None:
    report = tmp_path / "scores.json"
    rc = main(["evaluate", "--model", str(model), "--data", str(HELDOUT), "--json", str(report)])
    assert rc == 0
    out = capsys.readouterr().out
    assert "| HDBSCAN |" in out
    # the printed confusion matrices and detections per depth, counted from the library's own
    # diagnosis of the same set
    data, diag = heldout_diagnosis
    pred = np.asarray(diag.point_labels)
    cells = [
        " / ".join(str(int(np.sum((data.y == t) & (pred == p)))) for p in POINT_LABELS)
        for t in POINT_LABELS
    ]
    runs = data.runs.loc[np.asarray(diag.section_ids)]
    truth, called = runs["run_label"].to_numpy(), np.asarray(diag.section_labels)
    cells += [
        " / ".join(str(int(np.sum((truth == t) & (called == p)))) for p in SECTION_LABELS)
        for t in SECTION_LABELS
    ]
    assert f"| HDBSCAN | {' | '.join(cells)} |" in out.splitlines()
    regular = ~runs["chaotic"].to_numpy(dtype=bool)
    depths = sorted(set(runs["crack_depth"][regular]) - {0.0})
    found = [
        f"{int(np.sum(sel & (called == 'faulty')))}/{int(np.sum(sel))}"
        for sel in (regular & (runs["crack_depth"].to_numpy() == d) for d in depths)
    ]
    assert f"| HDBSCAN | {' | '.join(found)} |" in out.splitlines()
    # measured (notes): the 0.5 mm cracks mostly missed; one 4 mm crack on a torus called
    # chaotic (run 51: every descriptor past the thresholds); the period-21 cracks of 2 and
    # 3 mm that were called chaotic until session 13 are vetoed as periodic through noise
    # (since session 20's regeneration run 155, chaotic before, is a period-21 2 mm crack: found)
    assert found == ["7/20", "16/17", "20/20", "19/19", "18/19"]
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
    model: Path,
    heldout_diagnosis: tuple[SectionData, Any],
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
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
    # the files hold exactly the library's diagnosis of the same points
    test, d = heldout_diagnosis
    assert doc["points"]["labels"] == d.point_labels.tolist()
    assert doc["points"]["section"] == test.groups.tolist()
    table = pd.read_csv(csv)
    assert table["section"].tolist() == d.section_ids.tolist()
    assert table["label"].tolist() == d.section_labels.tolist()
    assert [row["label"] for row in doc["sections"]] == d.section_labels.tolist()
    np.testing.assert_allclose(table["confidence"], d.section_confidence, rtol=1e-12)
    assert table["dataset_label"].tolist() == test.runs.loc[d.section_ids, "run_label"].tolist()
    # measured (session 20's sets): 241 of 256 sections (94.1 %) get their physical run label;
    # the misses are 11 faulty runs called healthy (10 of q = 0.5 mm, one of 1 mm), 1 faulty
    # run called chaotic (run 51, a torus; 3 until the periodic-through-noise veto of session
    # 13), 2 healthy runs called faulty (cracks of 0.5 and 1 mm within the twin's tolerance,
    # periods 7 and 21) and 1 chaotic run called healthy (run 168: λ = 100 ± 22 /s,
    # quasi-periodic on the machines before)
    hit = table["label"] == table["dataset_label"]
    assert int(hit.sum()) == 241
    missed = Counter(zip(table["dataset_label"][~hit], table["label"][~hit], strict=True))
    assert missed == {
        ("faulty", "healthy"): 11,
        ("faulty", "chaotic"): 1,
        ("healthy", "faulty"): 2,
        ("chaotic", "healthy"): 1,
    }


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
    recorded = json.loads(text)["content_sha256"][:12]
    assert len(err) == 1
    assert re.fullmatch(
        rf"gearfault: error: model \S*bad\.json: content hash mismatch \(recorded {recorded}…, "
        r"actual [0-9a-f]{12}…\): the file was edited or damaged; refusing to use it",
        err[0],
    )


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
        assert err == (
            f"gearfault: error: {flag} applies to recordings; this model (ref-hdbscan.json) "
            "judges Poincaré sections\n"
        )
    for flags in (["--rpm", "1"], ["--teeth", "160"], ["--window-revs", "4"], ["--no-log"]):
        rc = main(["train", "--data", str(HELDOUT), "--method", "dbscan", "--out", "x", *flags])
        assert rc == 2
        assert capsys.readouterr().err == (
            f"gearfault: error: {flags[0]} applies to --recordings (window features); a "
            "dataset's sections need no windows or revolutions\n"
        )


def _gate_bars() -> dict[tuple[str, str], tuple[float, float]]:
    """The accuracy gate of .ci/run: (method, set) → (point bar, section bar)."""
    text = (ROOT / ".ci" / "run").read_text()
    block = text.split("<<'GATE'\n")[1].split("\nGATE")[0]
    bars = {}
    for line in block.splitlines():
        method, data, point, section = line.split()
        bars[(method, data)] = (float(point), float(section))
    return bars


def test_the_gate_also_bars_the_section_calls(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A model whose section-fault share was raised to 0.5 keeps every point label, so the point
    bar passed it (0.9484) while it found 48 instead of 76 of the 78 deep cracks (the sets of
    plan scheme 1; on the redrawn ones, since session 13, 0.9495, and 55 instead of 77 of the
    89 faulty runs; since the relaxation centre, session 16, 0.9539 with section F1 0.8760;
    since the regeneration of session 20, 0.9504 with 0.8732, 57 of 75).  The bars are read
    from .ci/run."""
    from gearfault.diagnosis.modelfile import save_model

    point_bar, section_bar = _gate_bars()[("hdbscan", HELDOUT.name)]
    good = ["evaluate", "--model", str(ROOT / "models" / "reference-hdbscan"), "--data",
            str(HELDOUT)]  # fmt: skip
    assert main([*good, "--min-macro-f1", str(point_bar),
                 "--min-section-macro-f1", str(section_bar)]) == 0  # fmt: skip
    out = capsys.readouterr().out
    point = out.split("HDBSCAN point macro F1 (lowest over parts): ")[1].split()[0]
    committed = load_model(ROOT / "models" / "reference-hdbscan")
    est = committed.estimator
    est.section_fault_share_ = 0.5
    broken = tmp_path / "broken"
    save_model(broken, est, input_spec=committed.input, card=committed.card)
    argv = ["evaluate", "--model", str(broken), "--data", str(HELDOUT), "--min-macro-f1",
            str(point_bar)]  # fmt: skip
    assert main(argv) == 0  # the point bar of .ci/run alone lets it through
    out = capsys.readouterr().out
    assert f"HDBSCAN point macro F1 (lowest over parts): {point}" in out  # every point kept
    section = float(out.split("HDBSCAN section macro F1 (lowest over parts): ")[1].split()[0])
    assert section < section_bar - 0.05
    assert main([*argv, "--min-section-macro-f1", str(section_bar)]) == 1
    err = capsys.readouterr().err
    assert f"HDBSCAN section macro F1 {section:.4f} is below the bar {section_bar:.4f}" in err


def test_the_gate_bars_lie_just_under_the_committed_models_scores() -> None:
    """Each bar of .ci/run is the committed model's score on its set minus 0.01, rounded down
    to 0.001 (docs/notes/diagnosis.md, "CI gate"): a retrained model or a regenerated set
    whose bars were not re-measured fails here when its score moved by more than 0.001,
    whichever way."""
    from sklearn.metrics import f1_score

    bars = _gate_bars()
    assert len(bars) == 6
    for (method, data), (point_bar, section_bar) in bars.items():
        est = load_model(ROOT / "models" / f"reference-{method}").estimator
        sections = load_sections(ROOT / "datasets" / data)
        diag = est.diagnose(sections.X, sections.groups)
        point = f1_score(sections.y, diag.point_labels, labels=list(POINT_LABELS), average="macro")
        runs = sections.runs.loc[np.asarray(diag.section_ids)]
        section = f1_score(
            runs["run_label"].to_numpy(),
            diag.section_labels,
            labels=list(SECTION_LABELS),
            average="macro",
        )
        # measured − 0.01 rounded down to 0.001; 1e-4 of slack for the last bits of another
        # machine's arithmetic on the same committed files
        for bar, score in ((point_bar, point), (section_bar, section)):
            assert score - 0.011 < bar <= score - 0.01 + 1e-4, (method, data, bar, score)
