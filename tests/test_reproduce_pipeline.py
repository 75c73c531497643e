"""``gearfault reproduce``: the quick scorecard in the default suite, the full one and the
calibration search as slow tests."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np
import pytest

from gearfault.cli import main
from gearfault.reproduce.claims import CLAIMS
from gearfault.reproduce.scorecard import VERDICTS, Scorecard, window_agreement
from gearfault.simulator.sweep import BifurcationResult

FIGURES = [f"fig{i:02d}" for i in range(5, 21)]


def _matches(status: str, state: str, mesh_period: int, expected: str) -> bool:
    """The expected-state vocabulary of MODEL_NOTES §6, written out here (not taken from
    ``gearfault.reproduce.calibration.state_matches``): a failed run matches nothing."""
    if status != "ok":
        return False
    periodic = state == "periodic"
    return {
        "periodic": periodic and mesh_period >= 1,
        "period-1": periodic and mesh_period == 1,
        "doubled": periodic and mesh_period >= 2 and mesh_period & (mesh_period - 1) == 0,
        "regular": periodic,
        "chaotic": state == "chaotic",
        "irregular": not periodic,
    }[expected]


def _recount(path: Path, claim_id: str) -> tuple[float, dict[tuple[int, str], tuple[int, int]]]:
    """Agreement of a window claim counted from the sweep's table: per stated window and crack
    depth, (matching points, points in the window); the agreement is the mean fraction."""
    frame = BifurcationResult.load(path).to_frame()
    counts: dict[tuple[int, str], tuple[int, int]] = {}
    for i, w in enumerate(CLAIMS[claim_id].windows):
        for depth, rows in frame.groupby("crack_depth"):
            expected = w.healthy if depth == 0.0 else w.cracked
            inside = rows[(rows.value >= w.low) & (rows.value <= w.high)]
            if expected is None or inside.empty:
                continue
            hits = sum(
                _matches(r.status, r.state, int(r.mesh_period), expected)
                for r in inside.itertuples()
            )
            counts[(i, f"{depth:g}")] = (hits, len(inside))
    return float(np.mean([m / n for m, n in counts.values()])), counts


WINDOW_SWEEPS = (
    ("C6", "fig08_backlash_bifurcation"),
    ("C9", "fig12_error_bifurcation"),
    ("C10", "fig16_damping_bifurcation"),
)


def _png_size(path: Path) -> tuple[int, int]:
    """(width, height) from the PNG signature and IHDR chunk."""
    head = path.read_bytes()[:24]
    assert head[:8] == b"\x89PNG\r\n\x1a\n" and head[12:16] == b"IHDR", path
    return int.from_bytes(head[16:20], "big"), int.from_bytes(head[20:24], "big")


def _svg_curves(svg: str, axes: str) -> tuple[dict[str, list[np.ndarray]], dict[str, str]]:
    """The data curves of one axes of a matplotlib SVG, in data units of y: ``({stroke colour:
    [(n, 2) array of x [px], y]}, {legend label: stroke colour})``.  y is mapped through the
    y-tick marks and their labels."""
    start = svg.index(f'<g id="{axes}">')
    nxt = re.compile(r'<g id="axes_\d+">').search(svg, start + 10)
    part = svg[start : nxt.start() if nxt else len(svg)]
    ticks = []  # (label value, y [px]) of each y tick: its mark, then its label
    for chunk in part.split('<g id="ytick_')[1:]:
        mark = re.search(r'<use xlink:href="#m[0-9a-f]+" x="[-\d.]+" y="([-\d.]+)"', chunk)
        label = re.search(r"<!-- (-?[\d.]+) -->", chunk)
        assert mark is not None and label is not None
        ticks.append((float(label.group(1)), float(mark.group(1))))
    assert len(ticks) >= 2, "no y ticks"
    (v0, y0), (v1, y1) = ticks[0], ticks[-1]
    curves: dict[str, list[np.ndarray]] = {}
    for m in re.finditer(r'<path d="([^"]+)" clip-path="[^"]+" style="([^"]+)"', part):
        stroke = re.search(r"stroke: (#[0-9a-f]{6})", m.group(2))
        xy = np.array(re.findall(r"[ML] ([-\d.]+) ([-\d.]+)", m.group(1)), dtype=float)
        if stroke is None or len(xy) < 20:  # grid lines have 2 vertices
            continue
        xy[:, 1] = v0 + (xy[:, 1] - y0) * (v1 - v0) / (y1 - y0)
        curves.setdefault(stroke.group(1), []).append(xy)
    legend = {
        m.group(2): m.group(1)
        for m in re.finditer(
            r'style="fill: none; stroke: (#[0-9a-f]{6});[^"]*"/>\s*</g>\s*<g id="text_\d+">'
            r"\s*<!-- ([^>]+?) -->",
            part[part.index('<g id="legend_') :],
        )
    }
    return curves, legend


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
            if f.endswith(".png"):
                width, height = _png_size(quick_run / f)
                assert width > 200 and height > 100, (f, width, height)
            if f.endswith(".svg"):
                text = (quick_run / f).read_text(encoding="utf-8")
                assert text.lstrip().startswith("<?xml") and text.rstrip().endswith("</svg>"), f
    assert any(f.endswith(".pdf") for f in index["figures"]["fig05"])
    # Fig. 5: 11 x 6.5 in at 150 dpi
    assert _png_size(quick_run / "fig05_stiffness.png") == (1650, 975)
    # the drawn Fig. 5(a) against its source: the healthy curve (as the SVG draws it, in
    # 1e8 N/m through the tick labels) has the mean of docs/notes/stiffness.md, 5.8946e8 N/m,
    # and the minimum the scorecard's C1 reports; the q = 3 mm curve the C1 losses
    svg = (quick_run / "fig05_stiffness.svg").read_text(encoding="utf-8")
    curves, legend = _svg_curves(svg, "axes_1")
    assert list(legend) == [
        "healthy",
        "q = 1 mm, ν = 20°",
        "q = 2 mm, ν = 20°",
        "q = 3 mm, ν = 20°",
    ]
    (healthy,) = curves[legend["healthy"]]
    (cracked,) = curves[legend["q = 3 mm, ν = 20°"]]

    def mean(xy: np.ndarray) -> float:  # over the pinion angle (uniform in x)
        return 1e8 * float(np.trapezoid(xy[:, 1], xy[:, 0]) / (xy[-1, 0] - xy[0, 0]))

    c1 = next(c for c in Scorecard.load(quick_run / "scorecard.json")["claims"] if c["id"] == "C1")
    n = c1["numbers"]
    assert mean(healthy) == pytest.approx(5.8946e8, rel=1e-4)
    assert n["healthy_mean_N_per_m"] == pytest.approx(5.8946e8, rel=1e-4)
    assert 1e8 * healthy[:, 1].min() == pytest.approx(n["healthy_min_N_per_m"], rel=1e-4)
    assert 1 - mean(cracked) / mean(healthy) == pytest.approx(0.00629, abs=2e-5)
    assert 1 - cracked[:, 1].min() / healthy[:, 1].min() == pytest.approx(
        n["minimum_loss"][-1], rel=1e-3
    )
    assert n["minimum_loss"][-1] == pytest.approx(0.0545, abs=5e-5)  # reproduce.md, C1 row
    # the x axis spans one pinion revolution: 0-360 deg
    ticks_x = re.findall(r"<!-- (\d+) -->", svg[: svg.index('<g id="axes_2">')])
    assert ticks_x[:8] == ["0", "50", "100", "150", "200", "250", "300", "350"]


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
    # counted independently, from each sweep's table and the stated windows
    recount = {cid: _recount(quick_run / f"{stem}.npz", cid) for cid, stem in WINDOW_SWEEPS}
    for cid, (agreement, counts) in recount.items():
        assert agreement == pytest.approx(by_id[cid]["numbers"]["agreement"], abs=1e-12), cid
        saved = {
            (i, depth): (v["matched"], v["n"])
            for i, w in enumerate(by_id[cid]["numbers"]["windows"])
            for depth, v in w["per_depth"].items()
        }
        assert counts == saved, cid
    # the quick run's values (16 backlash, 11 error, 13 damping values; q = 0 and 3 mm)
    assert recount["C6"][1] == {
        (0, "0"): (4, 4), (0, "0.003"): (4, 4),  # [0, 1.2e-5]: period-1 / revolution-periodic
        (1, "0"): (2, 3), (1, "0.003"): (3, 3),  # [1.75, 2.8]e-5: healthy P26 at 2e-5
        (2, "0"): (1, 2), (2, "0.003"): (0, 2),  # [2.9, 3.6]e-5: only the healthy P6 island
        (3, "0"): (3, 3), (3, "0.003"): (3, 3),  # > 4.25e-5: chaos
    }  # fmt: skip
    assert recount["C6"][0] == pytest.approx(37 / 48, abs=1e-12)
    assert recount["C9"][0] == pytest.approx(23 / 24, abs=1e-12)
    assert recount["C10"][0] == pytest.approx(17 / 20, abs=1e-12)
    verdicts = {c["id"]: c["verdict"] for c in data["claims"]}
    assert [verdicts[c] for c in ("C6", "C9", "C10")] == ["partly", "reproduced", "reproduced"]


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
    assert err.splitlines() == [
        f"gearfault: error: --workers = {workers} is out of range; allowed >= 1"
    ]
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
    # docs/notes/reproduce.md and README: 7 reproduced, C2 and C6 partly, C5 not
    assert verdicts == {
        "C1": "reproduced",
        "C2": "partly",
        "C3": "reproduced",
        "C4": "reproduced",
        "C5": "not reproduced",
        "C6": "partly",
        "C7": "reproduced",
        "C8": "reproduced",
        "C9": "reproduced",
        "C10": "reproduced",
    }
    assert data["counts"] == {"reproduced": 7, "partly": 2, "not reproduced": 1}
    by_id = {c["id"]: c for c in data["claims"]}
    # measured agreements (0.7291, 0.9511, 0.8350), each also counted independently
    for cid, stem, measured in (
        ("C6", "fig08_backlash_bifurcation", 0.7291),
        ("C9", "fig12_error_bifurcation", 0.9511),
        ("C10", "fig16_damping_bifurcation", 0.8350),
    ):
        agreement = by_id[cid]["numbers"]["agreement"]
        assert agreement == pytest.approx(measured, abs=0.01), cid
        assert _recount(tmp_path / f"{stem}.npz", cid)[0] == pytest.approx(agreement, abs=1e-12)
    # C6 per window at 5 depths: [0, 1.2e-5] 25/25 everywhere, > 4.25e-5 15/15 everywhere
    counts = _recount(tmp_path / "fig08_backlash_bifurcation.npz", "C6")[1]
    for depth in ("0", "0.001", "0.002", "0.003", "0.004"):
        assert counts[(0, depth)] == (25, 25) and counts[(3, depth)] == (15, 15), depth
    # C1 from the stiffness tables: losses of docs/notes/reproduce.md (C1 row)
    c1 = by_id["C1"]["numbers"]
    assert c1["mean_loss"] == pytest.approx([0.00138, 0.00343, 0.00629], abs=1e-5)
    assert c1["minimum_loss"] == pytest.approx([0.0119, 0.0297, 0.0545], abs=1e-4)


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
    # every candidate's scores recounted from its saved probe outcomes: per claim the fraction
    # of probe runs (healthy and cracked) in the stated state, the total their mean
    for c in data["verified"]:
        hits: dict[str, list[bool]] = {}
        for o in c["outcomes"]:
            for side in ("healthy", "cracked"):
                expected = o[f"expected_{side}"]
                if expected is None:
                    continue
                run = o[side]
                ok = "ok" if run.get("state", "failed") != "failed" else "failed"
                hits.setdefault(o["claim"], []).append(
                    _matches(ok, run.get("state"), int(run.get("mesh_period") or 0), expected)
                )
        scores = {k: sum(v) / len(v) for k, v in hits.items()}
        assert set(scores) == {"C6", "C7", "C8", "C9", "C10"}
        for k, v in scores.items():
            assert c["scores"][k] == pytest.approx(v, abs=1e-12), (c["label"], k)
        assert c["scores"]["total"] == pytest.approx(np.mean(list(scores.values())), abs=1e-12)
    # the quick search picks the defaults of gearfault.assumptions (docs/notes/reproduce.md;
    # tests/test_params.py checks those against the assumptions one by one)
    from gearfault.reproduce.pipeline import defaults_from_assumptions

    chosen = data["chosen"]
    assert chosen["defaults"] == defaults_from_assumptions().as_dict()
    # measured quick scores: chosen 0.89, the two key-value baselines 0.52 and 0.225
    assert chosen["label"] == "search rank 1"
    assert chosen["scores"] == pytest.approx(
        {"C6": 0.75, "C7": 1.0, "C8": 1.0, "C9": 1.0, "C10": 0.7, "total": 0.89}, abs=1e-12
    )
    # The baselines' probe runs include runs near a chaos boundary, whose state can follow the
    # last bits of the machine's arithmetic: 0.225 / 0.52 on the machines of sessions 2-19,
    # 0.225 / 0.4825 on session 20's (one probe run of a baseline in another state); the chosen
    # candidate's scores above did not move.  What the calibration claims is the ranking.
    baselines = sorted(c["scores"]["total"] for c in data["verified"] if c["stage"] == "baseline")
    assert baselines[0] == pytest.approx(0.225, abs=0.05)
    assert baselines[1] == pytest.approx(0.5, abs=0.06)
    assert max(baselines) < chosen["scores"]["total"] - 0.3
    assert "| candidate |" in (tmp_path / "calibration.md").read_text(encoding="utf-8")


def test_reuse_takes_a_saved_sweep_only_with_its_seed_and_analysis_settings(
    quick_run: Path, tmp_path: Path
) -> None:
    """``reproduce --reuse`` loads a saved sweep only when it was made as it would be made
    now: same grids and scenario, same root seed, and (sweeps) the same averaging extension
    of the Lyapunov exponent; a file written before these were recorded is recomputed."""
    import dataclasses

    from gearfault.assumptions import LYAPUNOV_EXTENSION
    from gearfault.reproduce.pipeline import (
        ReproduceSettings,
        _reusable_sweep,
        _reusable_waterfall,
        _scenario,
        defaults_from_assumptions,
    )
    from gearfault.simulator.sweep import WaterfallResult

    settings = ReproduceSettings.reduced()
    defaults = defaults_from_assumptions()
    depths = tuple(sorted(set(settings.crack_depths) | {0.0, settings.detail_depth}))
    scen = _scenario(defaults, "backlash", settings.sweep_options)
    values = settings.backlash_values
    saved = quick_run / "fig08_backlash_bifurcation.npz"
    assert _reusable_sweep(saved, values, depths, scen, 0) is not None
    assert _reusable_sweep(saved, values, depths, scen, 1) is None
    assert _reusable_sweep(saved, values[:-1], depths, scen, 0) is None

    sweep = BifurcationResult.load(saved)
    for change in ({"lyapunov_extension": int(LYAPUNOV_EXTENSION.value) * 4}, {"lyapunov": False}):
        other = dataclasses.replace(sweep, settings_json=json.dumps({**sweep.settings, **change}))
        path = other.save(tmp_path / "other.npz")
        assert _reusable_sweep(path, values, depths, scen, 0) is None, change
    before = {k: v for k, v in sweep.settings.items() if k != "lyapunov_extension"}
    path = dataclasses.replace(sweep, settings_json=json.dumps(before)).save(tmp_path / "old.npz")
    assert _reusable_sweep(path, values, depths, scen, 0) is None

    wf_saved = quick_run / "fig07_waterfall.npz"
    wf_scen = _scenario(defaults, "speed", settings.sweep_options)
    wf_depths = (0.0, settings.detail_depth)
    speeds = settings.waterfall_speeds
    assert _reusable_waterfall(wf_saved, speeds, wf_depths, wf_scen, 0) is not None
    assert _reusable_waterfall(wf_saved, speeds, wf_depths, wf_scen, 1) is None
    old_wf = dataclasses.replace(WaterfallResult.load(wf_saved), settings_json="{}")
    path = old_wf.save(tmp_path / "old_waterfall.npz")
    assert WaterfallResult.load(path).settings == {}
    assert _reusable_waterfall(path, speeds, wf_depths, wf_scen, 0) is None


def test_the_c8_explanation_follows_its_failed_checks(quick_run: Path) -> None:
    """C8's explanation said "the motion at this backlash is not chaotic" whatever failed; on
    the quick grids both runs are chaotic and only the sideband check fails."""
    data = Scorecard.load(quick_run / "scorecard.json")
    c8 = next(c for c in data["claims"] if c["id"] == "C8")
    checks = c8["numbers"]["checks"]
    chaotic = checks["healthy chaotic"] and checks["cracked chaotic"]
    assert ("not chaotic in the model" in c8["explanation"]) == (not chaotic)
    if chaotic and not checks["sideband level within a factor 2"]:
        ratio = c8["numbers"]["sideband_level_ratio"]
        assert f"stand {ratio:.2g}× the healthy ones" in c8["explanation"]
    assert (c8["verdict"] == "reproduced") == all(checks.values())
