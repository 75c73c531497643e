"""Evaluation: metrics against hand-counted values, splits that share no run or operating
point, added noise at the stated SNR, baselines on the same interface."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from test_diagnosis_estimators import AMPLITUDE, OMEGA, Z, crack_offsets, henon, section

from gearfault.diagnosis.baselines import (
    GradientBoostingBaseline,
    KMeansBaseline,
    SidebandThreshold,
)
from gearfault.diagnosis.evaluate import (
    EstimatorMethod,
    Prediction,
    SectionData,
    add_measurement_noise,
    evaluate_methods,
    format_report,
    load_sections,
    make_splits,
    score_predictions,
)
from gearfault.diagnosis.inputs import SECTION_LABELS

REFERENCE = Path(__file__).resolve().parents[1] / "datasets" / "reference"


def synthetic_data(n_groups: int = 8) -> SectionData:
    """Groups of (healthy twin, cracked run); every fourth group chaotic; labels by construction."""
    X, y, g, rows = [], [], [], []
    rid = 0
    for k in range(n_groups):
        chaotic = k % 4 == 3
        depth = [1e-3, 2e-3, 3e-3][k % 3]
        for cracked in (False, True):
            if chaotic:
                pts = henon(420, seed=rid)
                lab = np.full(420, "chaotic")
                run_label = "chaotic"
            elif cracked:
                offs = crack_offsets(0.004 * (1 + k % 3), 0.6)
                pts = section(offs, seed=rid)
                lab = np.tile(np.where(offs > 2e-3, "fault", "periodic"), 20)
                run_label = "faulty"
            else:
                pts = section(seed=rid)
                lab = np.full(420, "periodic")
                run_label = "healthy"
            X.append(pts)
            y.append(lab)
            g.append(np.full(420, rid))
            rows.append(
                {
                    "run_id": rid,
                    "group": k,
                    "crack_depth": depth if cracked else 0.0,
                    "chaotic": chaotic,
                    "run_label": run_label,
                    "backlash": 1e-6 * k,
                    "f_sideband_level_factor": (2.0 if run_label == "faulty" else 1.0) + 0.01 * k,
                    "f_energy_ratio": 0.1 * k,
                }
            )
            rid += 1
    runs = pd.DataFrame(rows).set_index("run_id", drop=False)
    return SectionData(
        np.vstack(X),
        np.concatenate(y).astype("<U8"),
        np.concatenate(g).astype(np.int64),
        runs,
        Z,
        name="synthetic",
    )


def test_point_and_section_metrics_match_hand_counts():
    data = synthetic_data(4)  # runs 0–5 regular (3 healthy, 3 faulty), 6–7 chaotic
    point = data.y.copy()
    point[(data.groups == 0)[:]] = "fault"  # 420 false fault points
    sec = data.runs["run_label"].to_numpy().astype("<U8").copy()
    sec[0] = "faulty"  # a false alarm on a healthy run
    sec[6] = "healthy"  # one chaotic run missed
    m = score_predictions(data, Prediction(point, data.run_ids, sec))
    n = data.y.size
    assert m["points"]["accuracy"] == pytest.approx((n - 420) / n)
    cm = np.array(m["points"]["confusion"])
    assert cm[0, 1] == 420 and cm.trace() == n - 420
    assert m["sections"]["accuracy"] == pytest.approx(6 / 8)
    assert m["false_alarm_faulty"] == pytest.approx(1 / 3)
    assert m["chaos_recognition"] == pytest.approx(1 / 2)
    assert (m["rates"]["false_alarm_faulty"]["count"], m["rates"]["false_alarm_faulty"]["of"]) == (
        1,
        3,
    )
    assert (m["rates"]["chaos_recognition"]["count"], m["rates"]["chaos_recognition"]["of"]) == (
        1,
        2,
    )
    assert m["large_crack_detection"] == 1.0
    assert m["detection_by_depth_mm"] == {
        "1": {"runs": 1, "detected": 1.0},
        "2": {"runs": 1, "detected": 1.0},
        "3": {"runs": 1, "detected": 1.0},
    }
    assert m["smallest_depth_detected_90_mm"] == 1.0
    perfect = score_predictions(
        data, Prediction(data.y, data.run_ids, data.runs["run_label"].to_numpy())
    )
    assert perfect["points"]["macro_f1"] == 1.0
    assert perfect["points"]["adjusted_rand_index"] == 1.0


def test_report_gives_the_confusion_matrices_and_detection_by_depth_as_counted():
    data = synthetic_data(8)  # runs 2k (twin), 2k + 1 (cracked); groups 3 and 7 chaotic
    point = data.y.copy()
    point[data.groups == 0] = "fault"  # a healthy run's 420 points called faults
    point[np.flatnonzero(data.groups == 2)[:40]] = "chaotic"  # 40 periodic points as chaos
    sec = data.runs["run_label"].to_numpy().astype("<U8").copy()
    sec[0] = "faulty"  # a false alarm
    sec[3] = "healthy"  # the 2 mm crack of group 1 missed
    sec[6] = "faulty"  # a chaotic run called faulty
    table = format_report(
        {"split": {"clean": {"M": score_predictions(data, Prediction(point, data.run_ids, sec))}}}
    )
    labels = ("periodic", "fault", "chaotic")
    points = [
        " / ".join(str(int(np.sum((data.y == t) & (point == p)))) for p in labels) for t in labels
    ]
    truth = data.runs["run_label"].to_numpy()
    runs = [
        " / ".join(str(int(np.sum((truth == t) & (sec == p)))) for p in SECTION_LABELS)
        for t in SECTION_LABELS
    ]
    assert f"| M | {' | '.join(points + runs)} |" in table.splitlines()
    assert points[0].endswith(" / 420 / 40")  # the hand count behind the assertion above
    assert runs == ["5 / 1 / 0", "1 / 5 / 0", "0 / 1 / 3"]
    # regular cracked runs by depth: groups 0, 6 (1 mm), 1, 4 (2 mm; group 1's missed), 2, 5 (3 mm)
    assert "| M | 2/2 | 1/2 | 2/2 |" in table.splitlines()
    assert "| method | 1 mm | 2 mm | 3 mm |" in table.splitlines()


def test_smallest_depth_needs_every_deeper_depth_detected():
    data = synthetic_data(6)
    sec = data.runs["run_label"].to_numpy().astype("<U8").copy()
    # miss the 2 mm cracked run of group 1 (run 3): 1 mm is then not "from here on"
    sec[3] = "healthy"
    m = score_predictions(data, Prediction(data.y, data.run_ids, sec))
    assert m["detection_by_depth_mm"]["2"]["detected"] == 0.5
    assert m["smallest_depth_detected_90_mm"] == 3.0


def test_added_noise_has_the_stated_snr():
    data = synthetic_data(4).subset([0, 1])  # run 1 (cracked) fixes the rate ω̂
    noisy = add_measurement_noise(data, 30.0, seed=3)
    diff = (noisy.X - data.X)[data.groups == 0]  # run 0: a fixed point, A known
    sigma = AMPLITUDE / math.sqrt(2) / 10**1.5
    assert diff[:, 0].std() == pytest.approx(sigma, rel=0.1)
    assert diff[:, 1].std() == pytest.approx(OMEGA * sigma, rel=0.1)
    assert add_measurement_noise(data, math.inf) is data
    for bad in (math.nan, -math.inf):  # once returned the clean data as if no noise was asked
        with pytest.raises(ValueError, match=r"snr_db = .* is out of range"):
            add_measurement_noise(data, bad)


def test_splits_share_no_run_and_no_operating_point():
    data = synthetic_data(8)
    for spec in ("grouped:4", "region:backlash", "region:backlash:LOW", "depth", "noise:30,20"):
        splits = make_splits(data, spec)
        tested = []
        for sp in splits:
            assert not set(sp.train) & set(sp.test)
            gtr = set(data.runs.loc[list(sp.train), "group"])
            gte = set(data.runs.loc[list(sp.test), "group"])
            assert not gtr & gte, spec
            tested += sp.test
        if spec.startswith("grouped"):
            assert sorted(tested) == sorted(data.run_ids.tolist())
    (depth,) = make_splits(data, "depth")
    train_d = set(data.runs.loc[list(depth.train), "crack_depth"]) - {0.0}
    test_d = set(data.runs.loc[list(depth.test), "crack_depth"]) - {0.0}
    assert train_d == {1e-3, 3e-3} and test_d == {2e-3}
    with pytest.raises(
        ValueError,
        match=r"^split 'random' is not known; use grouped\[:K\], region:PARAM\[:LOW\|HIGH\], "
        r"depth, noise:SNR,…$",
    ):
        make_splits(data, "random")


def test_depth_split_with_several_cracks_per_operating_point_keeps_depths_apart():
    """A group went to the side of its deepest crack with all its runs: with two cracks per
    operating point (datasets/training.toml) training depths were tested as "unseen"."""
    data = synthetic_data(8)
    runs = data.runs.copy()
    runs["group"] = runs["group"] // 2  # groups of two operating points: two cracks each
    data = SectionData(data.X, data.y, data.groups, runs, Z, name="two cracks")
    (depth,) = make_splits(data, "depth")
    train_d = set(runs.loc[list(depth.train), "crack_depth"]) - {0.0}
    test_d = set(runs.loc[list(depth.test), "crack_depth"]) - {0.0}
    assert train_d == {1e-3, 3e-3} and test_d == {2e-3}
    # groups 0-3 hold depths (1, 2), (3, 1), (2, 3), (1, 2) mm: groups 0 and 3 go to test
    # without their 1 mm runs, group 2 to training without its 2 mm run
    assert (
        depth.name == "depth train 1, 3 mm → test 2 mm (3 runs at the other side's depths left out)"
    )
    assert sorted(set(runs.loc[list(depth.test), "group"])) == [0, 3]
    assert not set(runs.loc[list(depth.train), "group"]) & {0, 3}


def test_methods_run_on_the_same_splits_and_the_report_lists_them():
    from gearfault.diagnosis.estimators import DBSCANDiagnoser

    data = synthetic_data(8)
    methods = {
        "DBSCAN": EstimatorMethod(lambda: DBSCANDiagnoser(strobes_per_revolution=Z)),
        "k-means": KMeansBaseline(),
        "sideband threshold": SidebandThreshold(),
        "gradient boosting": GradientBoostingBaseline(),
    }
    res = evaluate_methods(methods, data, make_splits(data, "grouped:2"))
    (by_snr,) = res.values()
    scores = by_snr["clean"]
    assert set(scores) == set(methods)
    # constructed data: the physical answer is clear-cut
    assert scores["DBSCAN"]["points"]["macro_f1"] > 0.95
    assert scores["DBSCAN"]["chaos_recognition"] == 1.0
    assert scores["sideband threshold"]["chaos_recognition"] == 0.0  # it cannot say chaos
    assert scores["sideband threshold"]["sections"]["f1"]["faulty"] == 1.0
    table = format_report(res)
    for name in methods:
        assert f"| {name} |" in table
    assert "not measured at this SNR" not in table  # clean: nothing to say
    noisy = format_report({"split": {"20 dB": scores}})
    note = [line for line in noisy.splitlines() if "not measured at this SNR" in line]
    assert note == [
        "sideband threshold and gradient boosting: read the runs' condition indicators "
        "(`f_*`), to which the split adds no noise — these rows are not measured at this SNR "
        "(compare on a set generated at that SNR)."
    ]


def raw_points(root: Path) -> pd.DataFrame:
    """The points table of a dataset directory, read from its parquet parts directly."""
    import json

    manifest = json.loads((root / "manifest.json").read_text())
    parts = sorted(f for f in manifest["files"] if f.startswith("points/"))
    assert len(parts) == manifest["n_chunks"]
    return pd.concat([pd.read_parquet(root / f) for f in parts], ignore_index=True)


@pytest.mark.skipif(not (REFERENCE / "manifest.json").exists(), reason="no reference dataset")
def test_load_sections_of_the_committed_reference_set():
    import hashlib

    data = load_sections(REFERENCE)
    assert data.strobes_per_revolution == 21 and data.coordinates == ("y1", "v_y1")
    assert data.X.shape == (data.y.size, 2)
    sizes = np.bincount(np.unique(data.groups, return_inverse=True)[1])
    assert set(sizes.tolist()) == {420}  # 20 revolutions × 21 mesh strobes per run
    assert set(np.unique(data.y)) <= {"periodic", "fault", "chaotic"}
    raw = raw_points(REFERENCE)
    mesh = raw[raw["section"] == "mesh"].sort_values(["run_id", "strobe"], kind="stable")
    # run 1 (chaotic, chunk 0) and run 199 (faulty, q = 4 mm, chunk 6): the coordinates on disk
    for r in (1, 199):
        want = mesh[mesh["run_id"] == r]
        assert want["strobe"].tolist() == list(range(420))
        np.testing.assert_array_equal(data.X[data.groups == r], want[["x0", "x1"]].to_numpy())
        assert data.y[data.groups == r].tolist() == want["label"].tolist()
    # per-label counts of the raw mesh points (periodic 49254, fault 19206, chaotic 39060)
    labels, counts = np.unique(data.y, return_counts=True)
    assert dict(zip(labels.tolist(), counts.tolist(), strict=True)) == (
        mesh["label"].value_counts().to_dict()
    )
    # the training-data checksum: SHA-256 of points, labels and run ids in (run, strobe) order
    h = hashlib.sha256()
    h.update(np.ascontiguousarray(mesh[["x0", "x1"]].to_numpy(), dtype=np.float64).tobytes())
    h.update("\n".join(mesh["label"].tolist()).encode())
    h.update(mesh["run_id"].to_numpy().astype(np.int64).tobytes())
    assert data.digest() == h.hexdigest()
    rev = load_sections(REFERENCE, "revolution")
    assert rev.strobes_per_revolution == 1
    want = raw[(raw["section"] == "revolution") & (raw["run_id"] == 199)].sort_values("strobe")
    assert want["strobe"].tolist() == list(range(20))
    np.testing.assert_array_equal(rev.X[rev.groups == 199], want[["x0", "x1"]].to_numpy())
    with pytest.raises(
        ValueError, match=r"^section = 'poincare' is not allowed; choose 'mesh' or 'revolution'$"
    ):
        load_sections(REFERENCE, "poincare")


def test_wilson_interval_matches_scipy_and_reports_counts():
    from scipy.stats import binomtest

    from gearfault.diagnosis.evaluate import wilson_interval

    for k, n in ((12, 13), (0, 23), (19, 19), (3, 7), (50, 100)):
        want = binomtest(k, n).proportion_ci(confidence_level=0.95, method="wilson")
        low, high = wilson_interval(k, n)
        assert low == pytest.approx(want.low, abs=1e-12)
        assert high == pytest.approx(want.high, abs=1e-12)
    # 12 of 13: 92.3 % but the interval reaches down to 66.7 %
    assert wilson_interval(12, 13)[0] == pytest.approx(0.6669, abs=1e-4)
    with pytest.raises(ValueError, match=r"^successes = 5, trials = 3; allowed 0 ≤ k ≤ n, n ≥ 1$"):
        wilson_interval(5, 3)
    with pytest.raises(ValueError, match=r"^confidence = 1\.0 is out of range; allowed \(0, 1\)$"):
        wilson_interval(1, 3, confidence=1.0)


def test_a_prediction_that_is_not_of_this_data_is_refused():
    data = synthetic_data(4)
    ids = np.unique(data.groups)
    good = Prediction(np.full(data.y.shape[0], "periodic"), ids, np.full(ids.size, "healthy"))
    assert score_predictions(data, good)["sections"]["n"] == ids.size
    cases = [
        (Prediction(good.point_labels, ids + 1000, good.section_labels), "sections not in"),
        (
            Prediction(
                good.point_labels, np.r_[ids, ids], np.r_[good.section_labels, good.section_labels]
            ),
            "more than once",
        ),
        (Prediction(good.point_labels[:-1], ids, good.section_labels), "point labels for"),
        (
            Prediction(np.full(data.y.shape[0], "bogus"), ids, good.section_labels),
            "point labels ['bogus']",
        ),
    ]
    for pred, message in cases:
        with pytest.raises(ValueError, match=re.escape(message)):
            score_predictions(data, pred)
