"""``gearfault reproduce``: the quick scorecard in the default suite, the full one and the
calibration search as slow tests."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from gearfault.cli import main
from gearfault.reproduce.claims import CLAIMS
from gearfault.reproduce.scorecard import VERDICTS, Scorecard, window_agreement
from gearfault.simulator.sweep import BifurcationResult

FIGURES = [f"fig{i:02d}" for i in range(5, 21)]


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("reproduce_quick")
    code = main(["reproduce", "--out", str(out), "--quick", "--no-progress", "--workers", "2"])
    assert code == 0
    return out


def test_quick_scorecard_lists_every_claim_with_a_verdict_and_numbers(quick_run: Path) -> None:
    data = Scorecard.load(quick_run / "scorecard.json")
    ids = [c["id"] for c in data["claims"]]
    assert ids == [f"C{i}" for i in range(1, 11)]
    for c in data["claims"]:
        assert c["verdict"] in VERDICTS
        assert c["paper"] == CLAIMS[c["id"]].statement
        assert c["numbers"] and any(ch.isdigit() for ch in c["model"])
        if c["verdict"] != "reproduced":
            assert len(c["explanation"]) > 80, c["id"]
        assert c["files"], c["id"]
    verdicts = {c["id"]: c["verdict"] for c in data["claims"]}
    # the stiffness claims come from the potential-energy model alone: C1 and C3 hold, C2
    # holds in order but not in its "ever more slowly" (docs/notes/stiffness.md)
    assert verdicts["C1"] == "reproduced"
    assert verdicts["C3"] == "reproduced"
    assert verdicts["C2"] == "partly"
    md = (quick_run / "scorecard.md").read_text(encoding="utf-8")
    for cid in ids:
        assert f"### {cid} " in md


def test_quick_run_writes_every_figure_as_png_and_svg(quick_run: Path) -> None:
    index = json.loads((quick_run / "runs.json").read_text(encoding="utf-8"))
    assert sorted(index["figures"]) == FIGURES
    for key, files in index["figures"].items():
        suffixes = {Path(f).suffix for f in files}
        assert {".png", ".svg"} <= suffixes, key
        for f in files:
            assert (quick_run / f).stat().st_size > 1000, f
    assert any(f.endswith(".pdf") for f in index["figures"]["fig05"])


def test_scorecard_agreement_recomputes_from_the_saved_sweeps(quick_run: Path) -> None:
    data = Scorecard.load(quick_run / "scorecard.json")
    by_id = {c["id"]: c for c in data["claims"]}
    for cid, stem in (
        ("C6", "fig08_backlash_bifurcation"),
        ("C9", "fig12_error_bifurcation"),
        ("C10", "fig16_damping_bifurcation"),
    ):
        sweep = BifurcationResult.load(quick_run / f"{stem}.npz")
        again = window_agreement(sweep, CLAIMS[cid])["agreement"]
        assert again == pytest.approx(by_id[cid]["numbers"]["agreement"], abs=1e-12)


def test_physical_facts_in_the_quick_scorecard(quick_run: Path) -> None:
    by_id = {c["id"]: c for c in Scorecard.load(quick_run / "scorecard.json")["claims"]}
    # a crack only removes stiffness: no linear natural frequency can rise (Courant–Fischer)
    shifts = by_id["C5"]["numbers"]["mode_shifts"]
    assert len(shifts) == 5 and all(s <= 1e-12 for s in shifts)
    assert min(shifts) < -1e-4
    # C7: the cracked run at b = 1e-5 m repeats once per pinion revolution, 60/n = 6 ms
    imp = by_id["C7"]["numbers"]["impacts"]
    assert imp["revolution_period_s"] == pytest.approx(0.006, rel=1e-12)
    if by_id["C7"]["numbers"]["checks"]["cracked regular (periodic at the revolution strobe)"]:
        assert imp["mean_spacing_s"] == pytest.approx(0.006, rel=1e-6)


@pytest.mark.parametrize("workers", ["0", "-3"])
def test_bad_worker_count_is_a_one_line_error(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, workers: str
) -> None:
    out = tmp_path / "out"
    assert main(["reproduce", "--out", str(out), "--workers", workers]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err
    assert err.splitlines() == [f"gearfault: error: --workers = {workers} must be >= 1"]
    assert not out.exists()  # refused before anything was written


@pytest.mark.slow
def test_full_scorecard(tmp_path: Path) -> None:
    code = main(["reproduce", "--out", str(tmp_path), "--no-progress", "--workers", "2"])
    assert code == 0
    data = Scorecard.load(tmp_path / "scorecard.json")
    verdicts = {c["id"]: c["verdict"] for c in data["claims"]}
    assert set(verdicts) == {f"C{i}" for i in range(1, 11)}
    assert verdicts["C1"] == verdicts["C3"] == "reproduced"
    assert data["settings"]["crack_depths"] == [0.0, 0.001, 0.002, 0.003, 0.004]
    c6 = next(c for c in data["claims"] if c["id"] == "C6")
    assert 0.0 <= c6["numbers"]["agreement"] <= 1.0


@pytest.mark.slow
def test_quick_calibration_picks_its_best_verified_candidate(tmp_path: Path) -> None:
    code = main(
        [
            "reproduce",
            "--calibrate",
            "--quick",
            "--out",
            str(tmp_path),
            "--no-progress",
            "--workers",
            "2",
        ]
    )
    assert code == 0
    data = json.loads((tmp_path / "calibration.json").read_text(encoding="utf-8"))
    searched = [c for c in data["verified"] if c["stage"] == "verify"]
    best = max(c["scores"]["total"] for c in searched)
    assert data["chosen"]["scores"]["total"] == best
    for c in data["verified"]:
        assert 0.0 <= c["scores"]["total"] <= 1.0
        assert not math.isnan(c["scores"]["total"])
    assert "| candidate |" in (tmp_path / "calibration.md").read_text(encoding="utf-8")
