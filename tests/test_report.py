"""The HTML report: self-contained, every figure loads in a browser, numbers from the data,
absent parts listed as not computed (never invented), unreadable files named, atomic write."""

from __future__ import annotations

import base64
import json
import math
import re
import struct
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from gearfault.cli import main
from gearfault.report import LAYOUT, build_report, render_report
from gearfault.report.browser import browser_figure_check, find_browser
from gearfault.report.html import CSP, page
from gearfault.report.sections import SECTION_BUILDERS, state_windows
from gearfault.simulator.sweep import BifurcationResult, SweepPoint

DATA_SECTIONS = (
    "stiffness",
    "bifurcation",
    "responses",
    "datasets",
    "models",
    "evaluation",
    "diagnosis",
    "measured",
    "scorecard",
)
BROWSER = find_browser()
needs_browser = pytest.mark.skipif(
    BROWSER is None, reason="Chromium is not installed (Debian: apt-get install -y chromium)"
)


# ---------------------------------------------------------------------------------------------
# a results directory built from small, known inputs
# ---------------------------------------------------------------------------------------------
def _point(
    depth: float, i: int, value: float, state: str, detail: str, ok: bool = True
) -> SweepPoint:
    period = int(detail.split("-")[1]) if detail.startswith("period-") else 0
    y = np.linspace(1e-6, 2e-6, max(period, 1) if state == "periodic" else 50)
    return SweepPoint(
        crack_depth=depth,
        branch="independent",
        value_index=i,
        value=value,
        status="ok" if ok else "failed",
        failure="" if ok else "diverged at t = 0.1 s",
        state=state if ok else "",
        detail=detail if ok else "",
        mesh_period=period,
        revolution_period=1 if period else 0,
        lyapunov=-10.0 if state != "chaotic" else 500.0,
        lyapunov_std=1.0,
        k01=0.0 if state != "chaotic" else 0.99,
        decided_by="period",
        agreement=True,
        mesh_y1=np.tile(y, 3) if ok else np.zeros(0),
        revolution_y1=y[:1] if ok else np.zeros(0),
        mesh_states=np.zeros((0, 10)),
        revolution_states=np.zeros((0, 10)),
        amplitude=1e-6,
    )


SWEEP_VALUES = np.array([0.0, 1e-5, 2e-5, 3e-5, 4e-5, 5e-5])
HEALTHY_BRANCH = [
    ("periodic", "period-1"),
    ("periodic", "period-1"),
    ("chaotic", "chaotic"),
    ("chaotic", "chaotic"),
    ("failed", ""),
    ("periodic", "period-2"),
]


def _sweep() -> BifurcationResult:
    points = [
        _point(0.0, i, v, st, det, ok=st != "failed")
        for i, (v, (st, det)) in enumerate(zip(SWEEP_VALUES, HEALTHY_BRANCH, strict=True))
    ]
    points += [_point(3e-3, i, v, "periodic", "period-21") for i, v in enumerate(SWEEP_VALUES)]
    return BifurcationResult(
        parameter="backlash",
        unit="m",
        values=SWEEP_VALUES,
        crack_depths=(0.0, 3e-3),
        continuation="none",
        points=tuple(points),
        scenario_json="{}",
        settings_json=json.dumps({"pinion_teeth": 21}),
    )


SCORECARD = {
    "format": "gearfault.scorecard",
    "format_version": 1,
    "counts": {"reproduced": 1, "partly": 1, "not reproduced": 0},
    "claims": [
        {
            "id": "C1",
            "figures": "5",
            "title": "stiffness vs crack depth",
            "paper": "TVMS falls with q",
            "model": "mean loss 0.138 % at q = 1 mm",
            "numbers": {"loss": 0.00138},
            "verdict": "reproduced",
            "explanation": "",
            "files": [],
        },
        {
            "id": "C6",
            "figures": "8-9",
            "title": "backlash sweep",
            "paper": "windows",
            "model": "agreement 0.62",
            "numbers": {"agreement": 0.62},
            "verdict": "partly",
            "explanation": "the chaos window starts later",
            "files": [],
        },
    ],
    "defaults": {},
    "settings": {"source": "hand-written test scorecard"},
    "timings": {},
}

EVALUATION = {
    "model": "dbscan",
    "labels": ["periodic", "fault", "chaotic"],
    "point_confusion": [[50, 2, 0], [3, 40, 1], [0, 0, 30]],
    "splits": [{"split": "heldout", "macro_f1": 0.9512, "accuracy": 0.9531}],
}


LABELS = ["periodic"] * 5 + ["fault"] * 3
RECORDING_DIAGNOSIS = {  # what `gearfault diagnose RECORDING --json` writes
    "sections": [{"window": k, "label": lab, "confidence": 0.9} for k, lab in enumerate(LABELS)],
    "points": {"labels": LABELS},
    "recording": {
        "file": "/data/rec.csv",
        "model": "/results/models/recordings_dbscan.json",
        "verdict": "faulty",
        "confidence": 0.93,
        "fault_share": 0.375,
        "windows": 8,
        "fault_windows": 3,
        "window_revolutions": 5,
        "revolution_source": "speed",
        "period_samples": 672.0,
        "sampling_rate_hz": 112000.0,
        "shaft_frequency_hz": 10000.0 / 60.0,
    },
}


@pytest.fixture(scope="module")
def results(tmp_path_factory: pytest.TempPathFactory) -> Path:
    from gearfault.params import IntegrationOptions, Operating, paper_pair
    from gearfault.simulator.dynamics import simulate
    from gearfault.simulator.dynamics.synthetic import synthetic_stiffness
    from gearfault.simulator.mesh.stiffness import mesh_stiffness

    root = tmp_path_factory.mktemp("results")
    mesh_stiffness(paper_pair()).to_csv(root / "stiffness" / "healthy.csv")
    _sweep().save(root / "sweeps" / "backlash" / "sweep.npz")
    table = synthetic_stiffness(21, crack_drop=0.1)
    resp = simulate(
        paper_pair(),
        Operating(),
        table,
        IntegrationOptions(transient_revolutions=5, record_revolutions=2, keep_every=4),
    )
    resp.save(root / "responses" / "cracked.npz")
    (root / "features").mkdir()
    (root / "features" / "rec.csv").write_text(
        "window,start_sample,stop_sample,revolutions,period_samples,shaft_frequency_hz,"
        "a1.fm0,a1.fm4,a1.kurtosis\n"
        "0,0,3360,5,672,166.667,1.7071,3.1872,1.5762\n"
        "1,3360,6720,5,672,166.667,1.7102,3.0031,1.5760\n",
        encoding="utf-8",
    )
    (root / "reproduce").mkdir()
    (root / "reproduce" / "scorecard.json").write_text(json.dumps(SCORECARD), encoding="utf-8")
    (root / "evaluation").mkdir()
    (root / "evaluation" / "dbscan.json").write_text(json.dumps(EVALUATION), encoding="utf-8")
    (root / "diagnosis").mkdir()
    (root / "diagnosis" / "rec_recording.json").write_text(
        json.dumps(RECORDING_DIAGNOSIS), encoding="utf-8"
    )
    build_report(root)
    return root


def _section(text: str, key: str) -> str:
    m = re.search(rf'<section id="{key}" data-status="([^"]+)">(.*?)</section>', text, re.DOTALL)
    assert m is not None, f"section {key} missing"
    return m.group(1) + "|" + m.group(2)


def _png_size(png: bytes) -> tuple[int, int]:
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    width, height = struct.unpack(">II", png[16:24])
    return width, height


# ---------------------------------------------------------------------------------------------
# self-contained
# ---------------------------------------------------------------------------------------------
def test_report_is_self_contained_and_every_image_is_an_embedded_png(results: Path) -> None:
    text = (results / "report.html").read_text(encoding="utf-8")
    assert CSP in text and "default-src 'none'" in text
    assert not re.search(r"<link\b", text)
    assert not re.search(r"<script[^>]*\bsrc=", text)
    assert not re.search(r"""(src|href)=["']?(https?:|//|file:)""", text)
    assert "@import" not in text and "url(" not in text
    sources = re.findall(r'<img src="([^"]+)"', text)
    assert len(sources) == text.count("<img")
    # stiffness overlay, 2 bifurcation strobes, 1 response, 1 confusion matrix, 1 trend
    assert len(sources) == 6
    for src in sources:
        assert src.startswith("data:image/png;base64,")
        w, h = _png_size(base64.b64decode(src.split(",", 1)[1]))
        assert w > 200 and h > 100


@needs_browser
def test_every_figure_loads_in_headless_chromium(results: Path) -> None:
    check = browser_figure_check(results / "report.html")
    n_img = (results / "report.html").read_text(encoding="utf-8").count("<img")
    assert check.total == n_img == 6
    assert check.loaded == check.total
    assert "<h2>Mesh stiffness</h2>" in check.dom


@needs_browser
def test_browser_check_detects_broken_and_external_images(tmp_path: Path) -> None:
    body = (
        '<img src="data:image/png;base64,AAAA" alt="broken">'
        '<img src="https://example.invalid/x.png" alt="external, blocked by the CSP">'
    )
    (tmp_path / "bad.html").write_text(page("bad", "", body, ""), encoding="utf-8")
    check = browser_figure_check(tmp_path / "bad.html")
    assert (check.loaded, check.total) == (0, 2)
    assert not check.all_loaded


# ---------------------------------------------------------------------------------------------
# numbers come from the data
# ---------------------------------------------------------------------------------------------
def test_stiffness_numbers_are_the_tables(results: Path) -> None:
    from gearfault.simulator.mesh.table import StiffnessTable

    t = StiffnessTable.from_csv(results / "stiffness" / "healthy.csv")
    sec = _section((results / "report.html").read_text(encoding="utf-8"), "stiffness")
    assert sec.startswith("computed|")
    # docs/notes/stiffness.md: healthy mean 5.8946e8 N/m, ripple 9.47 % (ISO 6336: +5.4 %)
    assert abs(t.mean - 5.8946e8) / 5.8946e8 < 1e-4
    assert f"{t.mean:.4g}" == "5.895e+08" and "5.895e+08" in sec
    assert f"{100 * t.ripple:.4g}" in sec and abs(100 * t.ripple - 9.47) < 0.01
    assert f"{t.stiffness.min():.4g}" in sec and f"{t.stiffness.max():.4g}" in sec


def test_state_windows_group_consecutive_results() -> None:
    pts = _sweep().branch(0.0)
    windows = state_windows(pts, factor=1e6)
    assert [(w["from"], w["to"], w["detail"], w["runs"]) for w in windows] == [
        (0.0, 10.0, "period-1", 2),
        (20.0, 30.0, "chaotic", 2),
        (40.0, 40.0, "diverged", 1),
        (50.0, 50.0, "period-2", 1),
    ]
    assert windows[2]["state"] == "failed"


def test_bifurcation_section_counts_states_per_depth(results: Path) -> None:
    sec = _section((results / "report.html").read_text(encoding="utf-8"), "bifurcation")
    assert sec.startswith("computed|")
    rows = re.findall(r"<tr><td>([^<]+)</td><td>independent</td>((?:<td[^>]*>\d+</td>){4})", sec)
    counts = {name: [int(v) for v in re.findall(r">(\d+)<", cells)] for name, cells in rows}
    # periodic, quasi-periodic, chaotic, failed
    assert counts["healthy (q = 0)"] == [3, 0, 2, 1]
    assert counts["q = 3 mm"] == [6, 0, 0, 0]
    assert "half backlash b" in sec and "µm" in sec


def test_response_row_converts_units(results: Path) -> None:
    from gearfault.simulator.dynamics.response import Response

    resp = Response.load(results / "responses" / "cracked.npz")
    sec = _section((results / "report.html").read_text(encoding="utf-8"), "responses")
    speed_rpm = resp.parameters["operating"]["speed"] * 60 / (2 * math.pi)
    assert abs(speed_rpm - 10000.0) < 1e-6  # the default 10 000 r/min, stored in rad/s
    assert '<td class="num">1e+04</td>' in sec
    assert f"{100 * resp.contact_loss_fraction():.4g}" in sec
    assert f"{resp.mesh_frequency:.4g}" == "3500" and ">3500<" in sec


def test_features_scorecard_and_evaluation_are_rendered(results: Path) -> None:
    text = (results / "report.html").read_text(encoding="utf-8")
    meas = _section(text, "measured")
    assert meas.startswith("computed|") and "3.187" in meas and "3.003" in meas
    card = _section(text, "scorecard")
    assert card.startswith("computed|")
    assert 'class="verdict-reproduced">reproduced' in card
    assert 'class="verdict-partial">partly' in card
    missing = re.search(r"Not evaluated in this run:</strong> ([^.]+)\.", card)
    assert missing is not None
    assert missing.group(1).split(", ") == [
        "C2", "C3", "C4", "C5", "C7", "C8", "C9", "C10", "C11"
    ]  # fmt: skip
    ev = _section(text, "evaluation")
    assert ev.startswith("computed|") and "0.9512" in ev
    # the confusion matrix is drawn and tabulated with its true-class rows
    assert '<td>fault</td><td class="num">3</td><td class="num">40</td>' in ev


def test_recording_diagnosis_shows_verdict_and_fault_window_share(results: Path) -> None:
    result = render_report(results)
    text = result[0]
    sec = _section(text, "diagnosis")
    assert sec.startswith("computed|")
    assert (
        '<tr><td>rec.csv</td><td class="verdict-faulty">faulty</td><td class="num">0.93</td>'
        '<td class="num">3 / 8</td><td class="num">38 %</td>'
        "<td>known speed 10000 r/min: 672 samples per revolution at 112000 Hz</td>"
        "<td>recordings_dbscan.json</td><td>diagnosis/rec_recording.json</td></tr>"
    ) in sec
    assert "3 of 8 windows of 5 revolutions off the healthy density" in sec
    assert "8 points: periodic 5, fault 3, chaotic 0." in sec
    (diag,) = [s for s in result[1] if s.key == "diagnosis"]
    assert diag.summary == "1 diagnoses (recordings: rec faulty)"


# ---------------------------------------------------------------------------------------------
# absent and unreadable parts
# ---------------------------------------------------------------------------------------------
def test_empty_directory_lists_every_part_as_not_computed(tmp_path: Path) -> None:
    result = build_report(tmp_path)
    text = result.path.read_text(encoding="utf-8")
    assert result.figures == 0 and "<img" not in text
    for key in DATA_SECTIONS:
        sec = _section(text, key)
        assert sec.startswith("not computed|"), key
        assert "Not computed." in sec
    # every layout entry's command is offered where it belongs
    for entry in LAYOUT:
        if entry.command != "any":
            assert entry.pattern in text
    assert set(result.missing) >= set(DATA_SECTIONS)


def test_unreadable_file_is_named_and_other_parts_still_shown(
    results: Path, tmp_path: Path
) -> None:
    import shutil

    from gearfault.report.sections import bifurcation_section, stiffness_section

    root = tmp_path / "r"
    shutil.copytree(results / "sweeps", root / "sweeps")
    shutil.copytree(results / "stiffness", root / "stiffness")
    bad = root / "sweeps" / "broken" / "sweep.npz"
    bad.parent.mkdir(parents=True)
    bad.write_bytes(b"not an npz file")
    (root / "stiffness" / "bad.csv").write_text("x,y\n1,2\n", encoding="utf-8")
    result = build_report(root, builders=(stiffness_section, bifurcation_section))
    by_key = {s.key: s for s in result.sections}
    assert by_key["bifurcation"].status == "computed"  # the good sweep
    assert any("sweeps/broken/sweep.npz" in p for p in by_key["bifurcation"].problems)
    assert any("stiffness/bad.csv" in p for p in by_key["stiffness"].problems)
    text = result.path.read_text(encoding="utf-8")
    assert "Could not read</strong> sweeps/broken/sweep.npz" in text
    (root / "stiffness" / "healthy.csv").unlink()
    only_bad = stiffness_section(root)
    assert only_bad.status == "unreadable" and only_bad.figures == 0


def test_write_is_atomic(results: Path, tmp_path: Path) -> None:
    out = tmp_path / "report.html"
    out.write_text("previous report", encoding="utf-8")

    def broken(_root: Path) -> Any:
        raise RuntimeError("section failed")

    with pytest.raises(RuntimeError):
        build_report(results, out, builders=(*SECTION_BUILDERS[:2], broken))
    assert out.read_text(encoding="utf-8") == "previous report"
    assert [p.name for p in tmp_path.iterdir()] == ["report.html"]


def test_render_refuses_a_missing_directory(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="does not exist"):
        render_report(tmp_path / "nowhere")
    with pytest.raises(ValueError, match=r"must end in \.html"):
        build_report(tmp_path, tmp_path / "report.txt")


# ---------------------------------------------------------------------------------------------
# CLI
# ---------------------------------------------------------------------------------------------
def test_cli_report_last_line_names_the_file(
    results: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    import shutil

    shutil.copytree(results / "features", tmp_path / "r" / "features")
    out = tmp_path / "shared.html"
    assert main(["report", str(tmp_path / "r"), "--out", str(out), "--title", "my gears"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert lines[-1].startswith(f"report: {out} (")
    assert "1 figures" in lines[-1] and "1 of 11 sections computed" in lines[-1]
    assert "<title>my gears</title>" in out.read_text(encoding="utf-8")


def test_cli_report_errors_are_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["report", str(tmp_path / "missing")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "does not exist" in err[0]
    assert main(["report", "--layout"]) == 0
    shown = capsys.readouterr().out
    assert all(entry.pattern in shown for entry in LAYOUT)


def test_an_unreadable_file_is_explained_in_words() -> None:
    """The report said "ValueError: This file contains pickled (object) data … allow_pickle=
    …" and "JSONDecodeError: …" (a helper's audit); it now says what is wrong with the file."""
    import io

    import numpy as np

    from gearfault.report.sections import unreadable_reason

    buf = io.BytesIO()
    np.savez(buf, a=np.array([{"k": 1}], dtype=object))
    buf.seek(0)
    with pytest.raises(ValueError) as pickled, np.load(buf, allow_pickle=False) as data:
        data["a"]
    assert unreadable_reason(pickled.value) == (
        "holds Python objects (pickled data), which gearfault never loads"
    )
    with pytest.raises(json.JSONDecodeError) as broken:
        json.loads('{"a": 1,')
    reason = unreadable_reason(broken.value)
    assert reason.startswith("not valid JSON (") and "at line 1, column" in reason
    assert unreadable_reason(OSError("disk gone")) == "disk gone"
