"""Nested leave-one-load-out on the SpectraQuest recordings (gearfault.diagnosis.nested).

Ground truth is the file: ``h30hzL`` healthy, ``b30hzL`` broken tooth.  The data-dependent
tests read ``../shared/data/spectraquest-gfd`` next to the checkout and skip without it (the
recordings are never copied into the repository).  The window features of the 10 recordings
(~2–3 s) and the full 48-candidate nested study (~20 s) are computed once per module.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from recordings import RECORDINGS as SPECTRAQUEST

from gearfault.diagnosis import nested as N
from gearfault.diagnosis.realdata import LoadResult, find_recordings, recording_windows

DATA = SPECTRAQUEST
needs_data = pytest.mark.skipif(
    not (DATA / "h30hz0.csv.gz").exists(), reason=f"SpectraQuest recordings absent ({DATA})"
)
LOADS = [0, 20, 40, 60, 80]
TOL = 1e-9  # balanced accuracies are ratios of window counts; the pipeline is deterministic


# -- no data needed ---------------------------------------------------------------------------
def test_level_features_are_the_amplitudes() -> None:
    for col in ("a1.rms", "a1.raw_rms", "a1.sideband_index", "a1.peak_to_peak", "a2.line_n1_m-1"):
        assert N.is_level_feature(col), col
    for col in (
        "a1.sideband_level_factor",
        "a1.kurtosis",
        "a1.raw_kurtosis",
        "a1.fm4",
        "a1.na4",
        "a1.crest_factor",
        "a1.sideband_energy_ratio",
        "period_samples",
    ):
        assert not N.is_level_feature(col), col
    levels = {fs.name: fs.level for fs in N.FEATURE_SETS}
    assert levels == {
        "SLF": False,
        "SLF + period": False,
        "SLF + FM4": False,
        "SLF + NA4": False,
        "SLF + kurtosis": False,
        "SLF + SI": True,
        "SLF + RMS": True,
        "SLF + SI + RMS": True,
    }


def test_candidate_list_order_and_subsets() -> None:
    c = N.default_candidates()
    assert len(c) == 8 * 2 * 3 == len(set(c))
    assert c[0] == N.Candidate(N.FEATURE_SETS[0], "dbscan", 0.01)
    assert c[1].false_alarm_rate == 0.05 and c[3].method == "hdbscan"
    assert c[-1].name == "SLF + SI + RMS / HDBSCAN / 0.1"
    assert len(N.default_candidates(level=False)) == 30
    assert len(N.default_candidates(level=True, methods=("dbscan",))) == 9
    assert all(not x.features.level for x in N.default_candidates(level=False))


def _score(c: N.Candidate, bas: list[float]) -> N.CandidateScore:
    res = tuple(LoadResult(k, 10, 10, b, b, b, "healthy", "faulty") for k, b in enumerate(bas))
    return N.CandidateScore(c, res, min(bas), float(np.mean(bas)))


def test_selection_worst_then_mean_then_list_order() -> None:
    c = N.default_candidates()[:4]
    scores = [
        _score(c[0], [0.9, 1.0, 1.0]),  # worst 0.9
        _score(c[1], [0.95, 0.95, 0.95]),  # worst 0.95, mean 0.95
        _score(c[2], [0.95, 1.0, 1.0]),  # worst 0.95, mean 0.9833 -> best
        _score(c[3], [1.0, 0.95, 1.0]),  # same key as c[2]: later in the list -> second
    ]
    ranking = N.select_candidate(scores)
    assert [s.candidate for s in ranking] == [c[2], c[3], c[1], c[0]]
    # float noise below 1e-9 does not decide: c[3]'s mean is larger by 1e-12 only
    noisy = N.CandidateScore(c[3], scores[3].results, 0.95, scores[2].mean + 1e-12)
    assert N.select_candidate([scores[2], noisy])[0].candidate == c[2]
    failed = N.CandidateScore(c[0], (), -math.inf, -math.inf, "no core sample")
    assert N.select_candidate([failed, scores[0]])[0].candidate == c[0]
    assert N.select_candidate([failed, scores[0]])[0].error == ""
    with pytest.raises(ValueError, match="every candidate failed"):
        N.select_candidate([failed])


def test_bad_input_is_refused_with_the_value() -> None:
    fs = N.FEATURE_SETS[0]
    with pytest.raises(ValueError, match="method = 'kmeans'"):
        N.Candidate(fs, "kmeans", 0.05)
    with pytest.raises(ValueError, match=r"false_alarm_rate = 0.7 must be in \(0, 0.5\]"):
        N.Candidate(fs, "dbscan", 0.7)
    with pytest.raises(ValueError, match="distinct"):
        N.FeatureSet("dup", ("a", "a"))
    with pytest.raises(ValueError, match="at least 3 are needed"):
        N.nested_leave_one_load_out({0: {"healthy": None, "broken": None}})
    with pytest.raises(ValueError, match="'healthy' and 'broken' are needed"):
        N.nested_leave_one_load_out({0: {"healthy": 1}, 1: {}, 2: {}})
    with pytest.raises(ValueError, match="candidate list is empty"):
        N.default_candidates(methods=())


# -- the recordings ---------------------------------------------------------------------------
@pytest.fixture(scope="module")
def windows() -> dict[int, dict[str, Any]]:
    return {
        load: {kind: recording_windows(path) for kind, path in pair.items()}
        for load, pair in find_recordings(DATA).items()
    }


@pytest.fixture(scope="module")
def study(windows: dict[int, dict[str, Any]]) -> tuple[N.NestedResult, N.Cache]:
    cache: N.Cache = {}
    return N.nested_leave_one_load_out(windows, cache=cache), cache


# Measured (docs/notes/realdata.md): outer balanced accuracy per held-out load 0…80 %, and the
# chosen candidate per outer load, for the candidate subsets.
PINNED = {
    (None, N.METHODS): (
        [1.000, 1.000, 10 / 11, 1.000, 1.000],
        [
            "SLF + RMS / DBSCAN / 0.01",
            "SLF / HDBSCAN / 0.1",
            "SLF + RMS / DBSCAN / 0.1",
            "SLF + RMS / DBSCAN / 0.05",
            "SLF + SI + RMS / DBSCAN / 0.01",
        ],
    ),
    (False, N.METHODS): (
        [0.950, 1.000, 0.950, 1.000, 21 / 22],
        [
            "SLF / HDBSCAN / 0.1",
            "SLF / HDBSCAN / 0.1",
            "SLF / DBSCAN / 0.1",
            "SLF + period / HDBSCAN / 0.1",
            "SLF / HDBSCAN / 0.1",
        ],
    ),
    (True, N.METHODS): ([1.000, 0.5 + 0.5 * 7 / 13, 10 / 11, 1.000, 1.000], None),
    (None, ("dbscan",)): ([1.000, 1.000, 10 / 11, 1.000, 1.000], None),
    (None, ("hdbscan",)): ([0.950, 1.000, 1.000, 0.5 + 0.5 / 11, 21 / 22], None),
    (False, ("dbscan",)): ([1.000, 11 / 13, 0.950, 9 / 11, 1.000], None),
    (False, ("hdbscan",)): ([0.950, 1.000, 1.000, 1.000, 21 / 22], None),
}


@needs_data
def test_recordings_give_the_expected_windows(windows: dict[int, dict[str, Any]]) -> None:
    assert sorted(windows) == LOADS
    counts = [(len(windows[k]["healthy"]), len(windows[k]["broken"])) for k in LOADS]
    assert counts == [(10, 10), (12, 13), (11, 10), (11, 11), (11, 12)]


@needs_data
@pytest.mark.parametrize(("level", "methods"), list(PINNED))
def test_nested_scores_are_pinned(
    windows: dict[int, dict[str, Any]],
    study: tuple[N.NestedResult, N.Cache],
    level: bool | None,
    methods: tuple[str, ...],
) -> None:
    _, cache = study
    res = N.nested_leave_one_load_out(
        windows, N.default_candidates(level=level, methods=methods), cache=cache
    )
    expected, chosen = PINNED[(level, methods)]
    assert [r.load for r in res.outer] == LOADS
    np.testing.assert_allclose(res.balanced_accuracies, expected, atol=TOL)
    if chosen is not None:
        assert [r.candidate.name for r in res.outer] == chosen
    for r in res.outer:
        assert r.training_loads == tuple(k for k in LOADS if k != r.load)
        # the outer score is the mean of the two recalls over the held-out load's windows
        o = r.outer
        assert o.balanced_accuracy == pytest.approx(0.5 * (o.healthy_recall + o.broken_recall))
        assert (o.healthy_windows, o.broken_windows) == (
            len(windows[r.load]["healthy"]),
            len(windows[r.load]["broken"]),
        )
        assert r.ranking[0] is r.chosen and len(r.ranking) == len(res.candidates)
        assert all(r.chosen.key >= s.key for s in r.ranking)


@needs_data
def test_headline_reaches_the_target_and_labels_every_recording(
    study: tuple[N.NestedResult, N.Cache],
) -> None:
    res, _ = study
    assert res.min_balanced_accuracy == pytest.approx(10 / 11, abs=TOL)
    assert res.mean_balanced_accuracy == pytest.approx(0.981818181818, abs=1e-9)
    assert all(r.outer.broken_section == "faulty" for r in res.outer)
    assert all(r.outer.healthy_section == "healthy" for r in res.outer)
    by = res.by_load()
    # the inner evidence behind each choice (worst, mean inner balanced accuracy)
    inner = {k: (round(by[k].inner_worst, 3), round(by[k].inner_mean, 3)) for k in LOADS}
    assert inner == {
        0: (0.625, 0.827),
        20: (0.773, 0.894),
        40: (1.0, 1.0),
        60: (0.727, 0.932),
        80: (0.864, 0.966),
    }
    assert [by[k].tied for k in LOADS] == [1, 1, 1, 4, 2]


def _swapped(windows: dict[int, dict[str, Any]], load: int) -> dict[int, dict[str, Any]]:
    """The held-out load's healthy and broken windows exchanged."""
    out = dict(windows)
    out[load] = {"healthy": windows[load]["broken"], "broken": windows[load]["healthy"]}
    return out


def _scaled(windows: dict[int, dict[str, Any]], load: int) -> dict[int, dict[str, Any]]:
    """Every feature of the held-out load's windows multiplied by 7 (a gain change)."""
    out = dict(windows)
    pair = {}
    for kind, frame in windows[load].items():
        f = frame.copy()
        num = [c for c in f.columns if c != "window"]
        f[num] = f[num] * 7.0
        pair[kind] = f
    out[load] = pair
    return out


@needs_data
def test_choice_never_looks_at_the_outer_load_swap(
    windows: dict[int, dict[str, Any]], study: tuple[N.NestedResult, N.Cache]
) -> None:
    """Exchange the held-out load's healthy and broken windows: the inner scores and the
    chosen configuration must not move, and the outer recalls must become the complements
    (healthy recall' = 1 − broken recall, broken recall' = 1 − healthy recall), which shows
    the perturbation reached the judged windows.  Run without cache (recomputed)."""
    res, _ = study
    ref = res.by_load()[60]
    pert = N.nested_leave_one_load_out(_swapped(windows, 60), outer_loads=[60]).outer[0]
    assert pert.candidate == ref.candidate
    assert pert.ranking == ref.ranking  # every inner score of every candidate identical
    assert pert.outer.healthy_recall == pytest.approx(1.0 - ref.outer.broken_recall, abs=TOL)
    assert pert.outer.broken_recall == pytest.approx(1.0 - ref.outer.healthy_recall, abs=TOL)
    assert pert.balanced_accuracy == pytest.approx(1.0 - ref.balanced_accuracy, abs=TOL)


@needs_data
def test_choice_never_looks_at_the_outer_load_gain(
    windows: dict[int, dict[str, Any]], study: tuple[N.NestedResult, N.Cache]
) -> None:
    """Scale the held-out load's features by 7: same choice and inner scores, while every
    held-out window (log features shifted by ln 7 ≈ 1.95) now falls outside the healthy
    density — healthy recall 0, broken recall 1."""
    res, _ = study
    ref = res.by_load()[0]
    pert = N.nested_leave_one_load_out(_scaled(windows, 0), outer_loads=[0]).outer[0]
    assert pert.candidate == ref.candidate
    assert pert.ranking == ref.ranking
    assert (pert.outer.healthy_recall, pert.outer.broken_recall) == (0.0, 1.0)


@needs_data
def test_deterministic_without_cache(
    windows: dict[int, dict[str, Any]], study: tuple[N.NestedResult, N.Cache]
) -> None:
    """A fresh run (16 candidates: target 0.1) equals the run on the study's cache exactly."""
    _, cache = study
    cands = N.default_candidates(false_alarm_targets=(0.1,))
    cached = N.nested_leave_one_load_out(windows, cands, outer_loads=[40, 80], cache=cache)
    fresh = N.nested_leave_one_load_out(windows, cands, outer_loads=[40, 80])
    assert fresh == cached
    assert [r.candidate.name for r in fresh.outer] == [
        "SLF + RMS / DBSCAN / 0.1",
        "SLF + SI + RMS / DBSCAN / 0.1",
    ]
