"""``gearfault demo --quick``: every stage runs, the last line names the report, and the report
holds the named sections with the numbers of the files the commands wrote."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from gearfault.report.browser import browser_figure_check, find_browser
from gearfault.report.demo import DemoSettings, write_recording

COMPUTED = (
    "stiffness",
    "bifurcation",
    "responses",
    "datasets",
    "diagnosis",
    "measured",
    "scorecard",
    "provenance",
)
STAGES = (  # gearfault demo's stages, in order (docs/notes/report.md)
    "scenario",
    "mesh stiffness",
    "backlash bifurcation (healthy and cracked)",
    "four-panel responses",
    "labelled datasets (training, held-out)",
    "classifiers (DBSCAN, HDBSCAN)",
    "held-out evaluation",
    "diagnosis of a healthy and a cracked simulated signal",
    "measured-signal path (simulated recordings)",
    "diagnosis of the recordings (model of healthy references)",
    "the paper's scorecard",
    "report",
)


@pytest.fixture(scope="module")
def demo(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, list[str]]:
    out = tmp_path_factory.mktemp("demo") / "results"
    proc = subprocess.run(
        [sys.executable, "-m", "gearfault", "demo", "--quick", "--out", str(out), "--no-progress"],
        capture_output=True,
        text=True,
        timeout=900,
        check=False,
    )
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    return out, proc.stdout.splitlines()


def _section(text: str, key: str) -> tuple[str, str]:
    m = re.search(rf'<section id="{key}" data-status="([^"]+)">(.*?)</section>', text, re.DOTALL)
    assert m is not None, f"section {key} missing"
    return m.group(1), m.group(2)


def test_last_line_names_the_report(demo: tuple[Path, list[str]]) -> None:
    out, lines = demo
    assert lines[-1] == f"report: {out / 'report.html'}"
    assert (out / "report.html").is_file()
    stages = [line for line in lines if re.match(r"^\[\d+/\d+\] ", line)]
    assert len(stages) == 12  # progress: one header per stage
    assert stages == [f"[{i}/12] {name}" for i, name in enumerate(STAGES, start=1)]
    assert stages[-1] == "[12/12] report"
    # run.json lists the same stages, and each stage's closing line shows its result and its
    # wall time as recorded there, between its own header and the next
    run = json.loads((out / "run.json").read_text(encoding="utf-8"))
    assert [s["name"] for s in run["stages"]] == list(STAGES)
    heads = [lines.index(h) for h in stages] + [len(lines)]
    for k, s in enumerate(run["stages"]):
        summary = f"    {s['name']}: {s['result']} ({s['seconds']:.1f} s)"
        assert summary in lines[heads[k] : heads[k + 1]], summary
    assert lines[-2] == f"demo finished in {run['total_seconds']:.1f} s"
    # the report stage's counts are the report's: its figures and computed sections (all but
    # the optional "Further figures" of RESULTS/figures/, which the demo does not make)
    html = (out / "report.html").read_text(encoding="utf-8")
    status = dict(re.findall(r'<section id="([^"]+)" data-status="([^"]+)">', html))
    assert [k for k, v in status.items() if v != "computed"] == ["figures"]
    computed = sum(v == "computed" for v in status.values())
    assert computed >= len(COMPUTED) + 2  # with models and evaluation
    assert run["stages"][-1]["result"] == (
        f"{html.count('<img')} figures, {computed}/{len(status)} sections"
    )


def test_named_sections_hold_results(demo: tuple[Path, list[str]]) -> None:
    out, _ = demo
    text = (out / "report.html").read_text(encoding="utf-8")
    for key in COMPUTED:
        status, _ = _section(text, key)
        assert status == "computed", key
    # healthy mesh stiffness of the paper's pair (docs/notes/stiffness.md): 5.8946e8 N/m
    assert "5.895e+08" in _section(text, "stiffness")[1]


def test_sweep_counts_match_the_sweep_files(demo: tuple[Path, list[str]]) -> None:
    import pandas as pd

    out, _ = demo
    runs = pd.read_csv(out / "sweeps" / "backlash" / "runs.csv")
    _, sec = _section((out / "report.html").read_text(encoding="utf-8"), "bifurcation")
    settings = DemoSettings.for_mode(True)
    assert len(runs) == 2 * settings.sweep_values
    for depth, name in ((0.0, "healthy (q = 0)"), (3e-3, "q = 3 mm")):
        sub = runs[(runs.crack_depth == depth) & (runs.status == "ok")]
        m = re.search(
            rf"<tr><td>{re.escape(name)}</td><td>independent</td>"
            r'<td class="num">(\d+)</td><td class="num">(\d+)</td><td class="num">(\d+)</td>',
            sec,
        )
        assert m is not None, name
        expected = [int((sub.state == s).sum()) for s in ("periodic", "quasi-periodic", "chaotic")]
        assert [int(v) for v in m.groups()] == expected


def test_dataset_counts_match_the_loaded_sets(demo: tuple[Path, list[str]]) -> None:
    from gearfault.simulator.dataset import load_dataset

    out, _ = demo
    _, sec = _section((out / "report.html").read_text(encoding="utf-8"), "datasets")
    settings = DemoSettings.for_mode(True)
    for name, points in (("train", settings.train_points), ("heldout", settings.heldout_points)):
        ds = load_dataset(out / "datasets" / name)
        assert len(ds.runs) == 2 * points  # healthy twin + one crack per point
        counts = ds.runs.run_label.value_counts().sort_index()
        line = ", ".join(f"{k} {v}" for k, v in counts.items())
        assert f"<td>runs by label</td><td>{line}</td>" in sec
    assert sec.count("<img") == 2  # labelled sections of both sets


def test_models_evaluation_and_diagnoses(demo: tuple[Path, list[str]]) -> None:
    from gearfault.diagnosis.modelfile import load_model

    out, _ = demo
    text = (out / "report.html").read_text(encoding="utf-8")
    for method in ("dbscan", "hdbscan"):
        model = load_model(out / "models" / f"{method}.json")
        assert model.input["kind"] == "section"
        ev = json.loads((out / "evaluation" / f"{method}.json").read_text(encoding="utf-8"))
        (split,) = ev
        scores = ev[split]["clean"]
        assert method.upper() in scores
        if method == "dbscan":  # the baselines, on the same held-out split
            assert set(scores) == {"DBSCAN", "k-means", "sideband threshold", "gradient boosting"}
        _, sec = _section(text, "evaluation")
        for m in scores.values():
            assert f"{m['points']['macro_f1']:.4g}" in sec
            assert sum(map(sum, m["points"]["confusion"])) == m["points"]["n"]
            # counts match the rates and are shown with their interval
            found = m["rates"]["large_crack_detection"]
            assert found["count"] / found["of"] == pytest.approx(m["large_crack_detection"])
            assert found["of"] == m["large_crack_runs"] > 0
            assert f"{found['count']}/{found['of']} (" in sec
    _, models = _section(text, "models")
    assert models.count("<td>yes</td>") == 3  # all verified as diagnose loads them
    # the physical truth of the two responses: healthy period-1, cracked revolution-periodic
    verdicts = {}
    for name in ("healthy", "cracked_q3mm"):
        doc = json.loads((out / "diagnosis" / f"{name}_response.json").read_text(encoding="utf-8"))
        verdicts[name] = doc["sections"][0]["label"]
        assert (out / "diagnosis" / f"{name}_response.png").is_file()
    assert verdicts == {"healthy": "healthy", "cracked_q3mm": "faulty"}
    _, diag = _section(text, "diagnosis")
    assert diag.count("<img") == 2


def test_measured_path_recovers_the_known_revolution(demo: tuple[Path, list[str]]) -> None:
    import pandas as pd

    from gearfault.features.signals import read_recording

    out, _ = demo
    rec = read_recording(out / "recordings" / "cracked_q3mm.csv")
    assert rec.channels == ("a1",)
    # 128 steps per mesh period kept every 4th: fs = 32 f_m = 32 * 21 * f_r
    f_r = 10000.0 / 60.0
    assert rec.sampling_rate == pytest.approx(32 * 21 * f_r, rel=1e-8)
    feats = pd.read_csv(out / "features" / "cracked_q3mm.csv")
    assert np.allclose(feats.period_samples, 672.0, rtol=1e-9)
    assert len(feats) == DemoSettings.for_mode(True).recording_revolutions // 5
    _, sec = _section((out / "report.html").read_text(encoding="utf-8"), "measured")
    assert "revolution period 672 samples" in sec
    assert f"{feats['a1.fm4'].iloc[0]:.4g}" in sec


def test_recordings_are_diagnosed_as_a_users_file(demo: tuple[Path, list[str]]) -> None:
    """Trained on healthy references at other loads, the model calls the healthy recording
    healthy and the 3 mm crack faulty, with revolutions from the known speed (672 samples)."""
    from gearfault.diagnosis.modelfile import load_model
    from gearfault.report.demo import REFERENCE_TORQUES

    out, lines = demo
    model = load_model(out / "models" / "recordings_dbscan.json")
    assert model.input["kind"] == "features"
    assert model.input["feature_columns"] == ["a1.sideband_level_factor", "a1.sideband_index"]
    options = model.input["recording_options"]
    assert options["revolution_source"] == "speed"
    assert options["shaft_frequency"] == pytest.approx(10000.0 / 60.0, rel=1e-12)
    assert options["fs"] == pytest.approx(112000.0, rel=1e-12)
    windows = DemoSettings.for_mode(True).recording_revolutions // 5
    training = model.card["training_data"]
    assert training["windows_per_recording"] == [windows] * len(REFERENCE_TORQUES)
    assert [Path(p).name for p in training["recordings"]] == [
        f"reference_healthy_{t:.0f}Nm.csv" for t in REFERENCE_TORQUES
    ]
    blocks = {}
    for name in ("healthy", "cracked_q3mm"):
        doc = json.loads((out / "diagnosis" / f"{name}_recording.json").read_text("utf-8"))
        blocks[name] = doc["recording"]
        assert blocks[name]["windows"] == windows == len(doc["points"]["labels"])
        # the stored --fs 112000 (the time column's rate is 3e-12 lower): cut as in training
        assert blocks[name]["period_samples"] == pytest.approx(672.0, rel=1e-14)
    assert blocks["healthy"]["verdict"] == "healthy"
    assert blocks["cracked_q3mm"]["verdict"] == "faulty"
    assert blocks["cracked_q3mm"]["fault_share"] == 1.0
    assert blocks["healthy"]["fault_share"] <= 1.0 / windows
    assert any(line.startswith("recording cracked_q3mm.csv: faulty") for line in lines)
    _, diag = _section((out / "report.html").read_text(encoding="utf-8"), "diagnosis")
    assert "<h3>Recordings diagnosed</h3>" in diag
    for name, block in blocks.items():
        share = f"{100 * block['fault_share']:.0f} %"
        row = re.search(rf"<tr><td>{name}\.csv</td><td class=\"verdict-(\w+)\">(\w+)</td>"
                        rf'<td class="num">[\d.]+</td><td class="num">(\d+) / (\d+)</td>'
                        rf'<td class="num">([^<]+)</td>', diag)  # fmt: skip
        assert row is not None, name
        assert row.group(1) == row.group(2) == block["verdict"]
        assert (int(row.group(3)), int(row.group(4))) == (block["fault_windows"], windows)
        assert row.group(5) == share
    assert "known speed 10000 r/min: 672 samples per revolution at 112000 Hz" in diag


def test_scorecard_and_provenance(demo: tuple[Path, list[str]]) -> None:
    out, _ = demo
    card = json.loads((out / "reproduce" / "scorecard.json").read_text(encoding="utf-8"))
    verdicts = {c["id"]: c["verdict"] for c in card["claims"]}
    # docs/notes/stiffness.md: C1 and C3 reproduced; C2's order holds, "ever more slowly" not
    assert (verdicts["C1"], verdicts["C2"], verdicts["C3"]) == (
        "reproduced",
        "partly",
        "reproduced",
    )
    assert "C6" in verdicts
    run = json.loads((out / "run.json").read_text(encoding="utf-8"))
    assert run["settings"]["quick"] is True
    stages = run["stages"]
    assert [s["name"] for s in stages][-1] == "report"
    assert all(s["seconds"] > 0 for s in stages)
    assert sum(s["seconds"] for s in stages) <= run["total_seconds"] + 1e-6
    commands = [c for s in stages for c in s["commands"]]
    assert all(c.startswith("gearfault ") for c in commands)
    assert str(out) not in " ".join(commands)  # shown relative to RESULTS
    text = (out / "report.html").read_text(encoding="utf-8")
    _, prov = _section(text, "provenance")
    assert "gearfault demo --quick" in prov and "operating.speed" in prov


@pytest.mark.skipif(
    find_browser() is None, reason="Chromium is not installed (apt-get install -y chromium)"
)
def test_demo_report_renders_with_every_figure(demo: tuple[Path, list[str]]) -> None:
    out, _ = demo
    check = browser_figure_check(out / "report.html")
    assert check.total >= 8
    assert check.loaded == check.total


def test_recording_noise_has_the_stated_snr(tmp_path: Path) -> None:
    from gearfault.params import IntegrationOptions, Scenario

    sc = Scenario(integration=IntegrationOptions(transient_revolutions=5))
    clean = write_recording(
        tmp_path / "clean.csv", crack_depth=0.0, revolutions=3, keep_every=4, snr_db=300.0,
        seed=1, scenario=sc,
    )  # fmt: skip
    noisy = write_recording(
        tmp_path / "noisy.csv", crack_depth=0.0, revolutions=3, keep_every=4, snr_db=10.0,
        seed=1, scenario=sc,
    )  # fmt: skip
    a = np.loadtxt(tmp_path / "clean.csv", delimiter=",", skiprows=1)
    b = np.loadtxt(tmp_path / "noisy.csv", delimiter=",", skiprows=1)
    assert clean["samples"] == a.shape[0] == b.shape[0] == 3 * 672
    noise = b[:, 1] - a[:, 1]
    signal_rms = np.std(a[:, 1])
    # white noise of std rms/10^(10/20): measured SNR within ±0.3 dB (2016 samples)
    snr = 20 * np.log10(signal_rms / np.std(noise))
    assert abs(snr - 10.0) < 0.3
    assert noisy["noise_std"] == pytest.approx(signal_rms / 10**0.5, rel=1e-3)
    assert np.allclose(np.diff(a[:, 0]), 1 / clean["sampling_rate"], rtol=1e-6)


def test_settings_refuse_bad_sizes() -> None:
    with pytest.raises(ValueError, match="train_points = 6; a Sobol' design needs a power of 2"):
        DemoSettings(train_points=6)
    with pytest.raises(
        ValueError, match=re.escape("DemoSettings.workers = 0; allowed whole numbers >= 1")
    ):
        DemoSettings(workers=0)
    with pytest.raises(
        ValueError, match=re.escape("DemoSettings.workers = -2; allowed whole numbers >= 1")
    ):
        DemoSettings(workers=-2)
    with pytest.raises(ValueError, match="recording_revolutions = 20; allowed >= 5 windows of 5"):
        DemoSettings(recording_revolutions=20)  # the references' windows are training points


def test_demo_refuses_a_directory_of_other_settings(tmp_path: Path) -> None:
    import dataclasses

    from gearfault.report.demo import run_demo

    quick = DemoSettings.for_mode(True)
    (tmp_path / "run.json").write_text(
        json.dumps({"settings": dataclasses.asdict(quick)}), encoding="utf-8"
    )
    with pytest.raises(ValueError, match=r"other settings .*quick.*choose another --out"):
        run_demo(tmp_path, settings=DemoSettings.for_mode(False), log=lambda _line: None)
    assert [p.name for p in tmp_path.iterdir()] == ["run.json"]  # nothing written


def test_demo_refuses_a_folder_of_other_files(tmp_path: Path) -> None:
    """``--out`` at a folder of the user's own files wrote 20-odd results among them."""
    from gearfault.cli import main
    from gearfault.report.demo import run_demo

    (tmp_path / "notes.txt").write_text("mine", encoding="utf-8")
    assert main(["demo", "--quick", "--out", str(tmp_path), "--no-progress"]) == 2  # an output
    with pytest.raises(ValueError, match=r"is not empty and holds no earlier demo \(no run.json\)"):
        run_demo(tmp_path, settings=DemoSettings.for_mode(True), log=lambda _line: None)
    assert [p.name for p in tmp_path.iterdir()] == ["notes.txt"]  # nothing written


def test_quick_and_full_demos_default_to_their_own_directories(tmp_path, monkeypatch):
    """README's order (``demo --quick`` then ``demo``) met "holds the results of a demo with
    other settings": both defaulted to ./gearfault-demo."""
    import gearfault.report.demo as demo_module
    from gearfault.cli import main

    seen: list[tuple[str, bool]] = []
    monkeypatch.setattr(demo_module, "run_demo", lambda out, quick, **_: seen.append((out, quick)))
    monkeypatch.chdir(tmp_path)
    assert main(["demo", "--quick"]) == 0 and main(["demo"]) == 0
    assert seen == [("gearfault-demo-quick", True), ("gearfault-demo", False)]
