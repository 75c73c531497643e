"""Nested leave-one-load-out: the configuration is chosen without the held-out load.

The plain study of :mod:`gearfault.diagnosis.realdata` scores a *given* configuration
(feature set, method, false-alarm target) on every held-out load.  Choosing that configuration
by looking at those scores makes them optimistic.  Here the choice is part of the procedure
and sees only the training loads:

for every **outer** held-out load L (the others are the training loads T, |T| = 4 here)

1. **inner leave-one-load-out** over T, for every candidate configuration c: for every
   inner load k ∈ T, train on the healthy windows of T \\ {k} (one group per recording, so the
   estimator's own Eps / GLOSH search is leave-one-recording-out) and judge the healthy *and
   broken* windows of k (:func:`gearfault.diagnosis.realdata.leave_one_load_out` on the
   windows of T only);
2. **selection**: the candidate with the largest *worst* inner balanced accuracy, then the
   largest *mean* inner balanced accuracy (both rounded to 1e-9, so that float noise cannot
   decide); remaining ties go to the candidate that comes **first in the candidate list**
   (:func:`default_candidates` orders simpler feature sets first, then DBSCAN before HDBSCAN,
   then ascending false-alarm targets);
3. **refit and judge**: the chosen candidate is fitted on the healthy windows of all of T and
   judges the healthy and broken windows of L (the outer score).

The broken-tooth windows of the training loads are used in step 2 as labels: this is
**selection on training loads only** — supervised model selection with the training loads'
fault labels, never the held-out load's.  The estimators themselves are still trained on
healthy windows only.  Step 1 and step 2 receive a windows mapping without L at all, so the
held-out load cannot influence the choice (tested by perturbing its windows).

Candidates (:data:`FEATURE_SETS`; fixed before any nested or outer score was computed, but after
the plain leave-one-load-out table of docs/notes/diagnosis.md had been seen — that table is
why SLF, SLF + SI, SLF + RMS and SLF + SI + RMS are in the list):

* **level-free** feature sets — every coordinate is invariant to a gain on the channel
  (a ratio of amplitudes, a normalised moment, or the revolution period): SLF; SLF + period
  (the estimated revolution period in samples rises with load through motor slip, so it
  locates the load along the healthy manifold without being a vibration level; one value per
  recording); SLF + FM4; SLF + NA4; SLF + kurtosis (of the synchronous average);
* **level** feature sets — at least one coordinate is an amplitude of the signal (its unit),
  so a gain or mounting difference between recordings moves it: SLF + SI (SI is the mean
  first-order sideband amplitude); SLF + RMS (raw window RMS); SLF + SI + RMS.

Each feature set runs with DBSCAN and HDBSCAN (``reference="healthy"``) at the false-alarm
targets 0.01, 0.05 and 0.1: 8 × 2 × 3 = 48 candidates.  Features are used as their
logarithm (as in :mod:`~gearfault.diagnosis.realdata`).
"""

from __future__ import annotations

import math
import re
import warnings
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from gearfault.diagnosis.realdata import LoadResult, leave_one_load_out

__all__ = [
    "FALSE_ALARM_TARGETS",
    "FEATURE_SETS",
    "METHODS",
    "Cache",
    "Candidate",
    "CandidateScore",
    "FeatureSet",
    "NestedResult",
    "OuterResult",
    "candidate_table",
    "default_candidates",
    "inner_scores",
    "is_level_feature",
    "nested_leave_one_load_out",
    "select_candidate",
]

METHODS: tuple[str, ...] = ("dbscan", "hdbscan")
"""Diagnosers searched, in tie-break order."""

FALSE_ALARM_TARGETS: tuple[float, ...] = (0.01, 0.05, 0.1)
"""False-alarm targets searched, in tie-break order (the estimators' ``false_alarm_rate``)."""

_LEVEL_SUFFIX = re.compile(
    r"\.(rms|raw_rms|peak_to_peak|sideband_index|line_n\d+_m[+-]\d+)$",
)
"""Window-feature columns whose value carries the signal's unit (scale with a channel gain)."""

INNER_CRITERION = "worst inner balanced accuracy, then mean inner balanced accuracy"
_ROUND = 9


def is_level_feature(column: str) -> bool:
    """True when a window-feature column is an amplitude of the signal (gain-dependent).

    Parameters
    ----------
    column : str
        A column of :func:`gearfault.features.pipeline.window_features` (``ch.<indicator>``).

    Returns
    -------
    bool
        RMS, raw RMS, peak-to-peak, sideband index and line amplitudes are levels (their
        unit is the signal's); ratios (SLF, SER, energy ratio, synchronous fraction),
        normalised moments (kurtosis, FM0, FM4, NA4, NB4, M6A, M8A, crest factors) and the
        revolution period are not.
    """
    return bool(_LEVEL_SUFFIX.search(column))


@dataclass(frozen=True)
class FeatureSet:
    """A named tuple of window-feature columns.

    Attributes
    ----------
    name : str
        Short label (e.g. ``"SLF + RMS"``).
    columns : tuple of str
        Window-feature columns, used as coordinates (their logarithm).
    """

    name: str
    columns: tuple[str, ...]

    def __post_init__(self) -> None:
        if not self.name:
            raise ValueError("FeatureSet name must be a non-empty string")
        if not self.columns or len(set(self.columns)) != len(self.columns):
            raise ValueError(
                f"FeatureSet columns = {self.columns!r} must be a non-empty tuple of distinct "
                "column names"
            )

    @property
    def level(self) -> bool:
        """True when any column is a level (:func:`is_level_feature`)."""
        return any(is_level_feature(c) for c in self.columns)


_SLF = "a1.sideband_level_factor"
FEATURE_SETS: tuple[FeatureSet, ...] = (
    FeatureSet("SLF", (_SLF,)),
    FeatureSet("SLF + period", (_SLF, "period_samples")),
    FeatureSet("SLF + FM4", (_SLF, "a1.fm4")),
    FeatureSet("SLF + NA4", (_SLF, "a1.na4")),
    FeatureSet("SLF + kurtosis", (_SLF, "a1.kurtosis")),
    FeatureSet("SLF + SI", (_SLF, "a1.sideband_index")),
    FeatureSet("SLF + RMS", (_SLF, "a1.raw_rms")),
    FeatureSet("SLF + SI + RMS", (_SLF, "a1.sideband_index", "a1.raw_rms")),
)
"""The candidate feature sets (module docstring), level-free ones first."""


@dataclass(frozen=True)
class Candidate:
    """One configuration: feature set, diagnoser and false-alarm target.

    Attributes
    ----------
    features : FeatureSet
        Coordinates.
    method : {"dbscan", "hdbscan"}
        :class:`~gearfault.diagnosis.estimators.DBSCANDiagnoser` or
        :class:`~gearfault.diagnosis.estimators.HDBSCANDiagnoser`, ``reference="healthy"``,
        other parameters at their defaults.
    false_alarm_rate : float
        The estimator's false-alarm target, in (0, 0.5].
    """

    features: FeatureSet
    method: str
    false_alarm_rate: float

    def __post_init__(self) -> None:
        if self.method not in METHODS:
            raise ValueError(f"method = {self.method!r} must be one of {METHODS}")
        a = self.false_alarm_rate
        if not (isinstance(a, int | float) and math.isfinite(a) and 0.0 < a <= 0.5):
            raise ValueError(f"false_alarm_rate = {a!r} must be in (0, 0.5]")

    @property
    def name(self) -> str:
        """``"<feature set> / <METHOD> / <target>"``."""
        return f"{self.features.name} / {self.method.upper()} / {self.false_alarm_rate:g}"

    def make_estimator(self) -> Any:
        """A new, unfitted diagnoser with ``reference="healthy"``."""
        from gearfault.diagnosis.estimators import DBSCANDiagnoser, HDBSCANDiagnoser

        cls = DBSCANDiagnoser if self.method == "dbscan" else HDBSCANDiagnoser
        return cls(reference="healthy", false_alarm_rate=float(self.false_alarm_rate))


def default_candidates(
    feature_sets: Iterable[FeatureSet] = FEATURE_SETS,
    *,
    level: bool | None = None,
    methods: Sequence[str] = METHODS,
    false_alarm_targets: Sequence[float] = FALSE_ALARM_TARGETS,
) -> tuple[Candidate, ...]:
    """The candidate list, in tie-break order (feature set, then method, then target).

    Parameters
    ----------
    feature_sets : iterable of FeatureSet
        Default :data:`FEATURE_SETS`.
    level : bool, optional
        Keep only level feature sets (True), only level-free ones (False), or all (None).
    methods : sequence of str
        Subset of :data:`METHODS`.
    false_alarm_targets : sequence of float
        False-alarm targets, each in (0, 0.5].

    Returns
    -------
    tuple of Candidate
    """
    if level is not None and not isinstance(level, bool):
        raise ValueError(f"level = {level!r} must be True, False or None")
    out = tuple(
        Candidate(fs, m, float(a))
        for fs in feature_sets
        if level is None or fs.level == level
        for m in methods
        for a in false_alarm_targets
    )
    if not out:
        raise ValueError("the candidate list is empty (check level / methods / targets)")
    return out


@dataclass(frozen=True)
class CandidateScore:
    """Inner leave-one-load-out of one candidate over the training loads.

    Attributes
    ----------
    candidate : Candidate
    results : tuple of LoadResult
        One per inner held-out load (empty when fitting failed).
    worst, mean : float
        Minimum and mean inner balanced accuracy (``-inf`` when fitting failed).
    error : str
        The estimator's ValueError message when fitting failed, else ``""``.
    no_cluster_warnings : int
        hdbscan "Clusterer does not have any defined clusters" warnings raised while
        fitting and judging (0 for DBSCAN): an HDBSCAN reference without a condensed-tree
        cluster, whose ``approximate_predict`` calls every point noise.
    """

    candidate: Candidate
    results: tuple[LoadResult, ...]
    worst: float
    mean: float
    error: str = ""
    no_cluster_warnings: int = 0

    @property
    def key(self) -> tuple[float, float]:
        """Selection key (larger is better): rounded (worst, mean)."""
        return (round(self.worst, _ROUND), round(self.mean, _ROUND))


@dataclass(frozen=True)
class OuterResult:
    """One outer held-out load of the nested procedure.

    Attributes
    ----------
    load : int
        Held-out load [%].
    training_loads : tuple of int
        Loads used for selection and refit [%].
    chosen : CandidateScore
        The chosen candidate and its inner scores.
    ranking : tuple of CandidateScore
        Every candidate's inner score, best first (selection order).
    outer : LoadResult
        The chosen candidate refitted on the healthy windows of all training loads, judging
        the held-out load.
    outer_no_cluster_warnings : int
        hdbscan no-cluster warnings during the refit and judgement.
    """

    load: int
    training_loads: tuple[int, ...]
    chosen: CandidateScore
    ranking: tuple[CandidateScore, ...]
    outer: LoadResult
    outer_no_cluster_warnings: int = 0

    @property
    def candidate(self) -> Candidate:
        """The chosen configuration."""
        return self.chosen.candidate

    @property
    def balanced_accuracy(self) -> float:
        """Outer balanced accuracy."""
        return self.outer.balanced_accuracy

    @property
    def inner_worst(self) -> float:
        """Worst inner balanced accuracy of the chosen candidate."""
        return self.chosen.worst

    @property
    def inner_mean(self) -> float:
        """Mean inner balanced accuracy of the chosen candidate."""
        return self.chosen.mean

    @property
    def tied(self) -> int:
        """Candidates sharing the chosen one's selection key (1 = no tie)."""
        return sum(1 for s in self.ranking if s.key == self.chosen.key)


@dataclass(frozen=True)
class NestedResult:
    """The nested study over every outer load.

    Attributes
    ----------
    candidates : tuple of Candidate
        The candidate list, in tie-break order.
    outer : tuple of OuterResult
        One per outer held-out load, in the order run (ascending load by default).
    criterion : str
        The inner selection criterion.
    """

    candidates: tuple[Candidate, ...]
    outer: tuple[OuterResult, ...]
    criterion: str = INNER_CRITERION

    @property
    def balanced_accuracies(self) -> tuple[float, ...]:
        """Outer balanced accuracy per held-out load."""
        return tuple(r.balanced_accuracy for r in self.outer)

    @property
    def min_balanced_accuracy(self) -> float:
        """Worst outer balanced accuracy."""
        return min(self.balanced_accuracies)

    @property
    def mean_balanced_accuracy(self) -> float:
        """Mean outer balanced accuracy."""
        return float(np.mean(self.balanced_accuracies))

    def by_load(self) -> dict[int, OuterResult]:
        """``{load: OuterResult}``."""
        return {r.load: r for r in self.outer}


Windows = Mapping[int, Mapping[str, Any]]
"""``{load: {"healthy": DataFrame, "broken": DataFrame}}``."""
Cache = dict[tuple[Candidate, tuple[int, ...]], tuple[tuple[LoadResult, ...], str, int]]
"""Memo of leave-one-load-out runs: (candidate, loads) → (results, error, no-cluster warnings)."""


def _check_windows(windows: Windows, min_loads: int) -> tuple[int, ...]:
    loads = tuple(sorted(windows))
    if len(loads) < min_loads:
        raise ValueError(
            f"windows hold {len(loads)} load(s) {list(loads)}; at least {min_loads} are needed"
        )
    for load in loads:
        kinds = set(windows[load])
        if not {"healthy", "broken"} <= kinds:
            raise ValueError(
                f"windows[{load}] has keys {sorted(kinds)}; 'healthy' and 'broken' are needed"
            )
    return loads


def _is_no_cluster(w: warnings.WarningMessage) -> bool:
    return "does not have any defined clusters" in str(w.message)


def _run(
    windows: Windows, candidate: Candidate, cache: Cache | None
) -> tuple[tuple[LoadResult, ...], str, int]:
    """leave_one_load_out of ``candidate`` on ``windows``: (results, error, warnings)."""
    key = (candidate, tuple(sorted(windows)))
    if cache is not None and key in cache:
        return cache[key]
    make: Callable[[], Any] = candidate.make_estimator
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            plain = {k: dict(v) for k, v in windows.items()}
            res = tuple(leave_one_load_out(plain, make, candidate.features.columns))
            err = ""
        except ValueError as exc:  # e.g. no DBSCAN core sample at the chosen radius
            res, err = (), str(exc)
    n_warn = sum(1 for w in caught if _is_no_cluster(w))
    for w in caught:  # re-issue everything that is not the counted hdbscan warning
        if not _is_no_cluster(w):
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    out = (res, err, n_warn)
    if cache is not None:
        cache[key] = out
    return out


def inner_scores(
    training_windows: Windows,
    candidates: Sequence[Candidate],
    *,
    cache: Cache | None = None,
) -> tuple[CandidateScore, ...]:
    """Inner leave-one-load-out of every candidate over the given (training) loads.

    Parameters
    ----------
    training_windows : mapping
        ``{load: {"healthy": DataFrame, "broken": DataFrame}}`` of the training loads only
        (:func:`~gearfault.diagnosis.realdata.recording_windows`), at least 2 loads.
    candidates : sequence of Candidate
        In tie-break order.
    cache : dict, optional
        Memo of leave-one-load-out runs keyed by (candidate, loads); valid only for one and
        the same windows mapping (a subset of its loads is fine).

    Returns
    -------
    tuple of CandidateScore
        In candidate order.
    """
    _check_windows(training_windows, 2)
    if not candidates:
        raise ValueError("candidates is empty")
    out = []
    for c in candidates:
        res, err, n_warn = _run(training_windows, c, cache)
        if err:
            out.append(CandidateScore(c, (), -math.inf, -math.inf, err, n_warn))
            continue
        b = [r.balanced_accuracy for r in res]
        out.append(CandidateScore(c, res, float(min(b)), float(np.mean(b)), "", n_warn))
    return tuple(out)


def select_candidate(scores: Sequence[CandidateScore]) -> tuple[CandidateScore, ...]:
    """Rank candidates: largest (worst, mean) inner balanced accuracy first, ties by order.

    Parameters
    ----------
    scores : sequence of CandidateScore
        In candidate (tie-break) order.

    Returns
    -------
    tuple of CandidateScore
        Ranked; element 0 is the chosen candidate.  Python's sort is stable, so equal keys
        keep the candidate order.
    """
    if not scores:
        raise ValueError("scores is empty")
    if all(s.error for s in scores):
        raise ValueError("every candidate failed to fit on the training loads: " + scores[0].error)
    return tuple(sorted(scores, key=lambda s: s.key, reverse=True))


def nested_leave_one_load_out(
    windows: Windows,
    candidates: Sequence[Candidate] | None = None,
    *,
    outer_loads: Sequence[int] | None = None,
    cache: Cache | None = None,
) -> NestedResult:
    """Nested leave-one-load-out: choose on the training loads, judge the held-out load.

    Parameters
    ----------
    windows : mapping
        ``{load: {"healthy": DataFrame, "broken": DataFrame}}`` of every load (≥ 3 loads,
        so that each inner study has ≥ 2 loads).
    candidates : sequence of Candidate, optional
        Default :func:`default_candidates` (48).
    outer_loads : sequence of int, optional
        Outer held-out loads to run [%] (default: every load of ``windows``); the training
        loads of each are all the other loads of ``windows``.
    cache : dict, optional
        Memo shared between calls on the *same* windows (e.g. several candidate subsets);
        never share it between different windows.

    Returns
    -------
    NestedResult
    """
    loads = _check_windows(windows, 3)
    cands = tuple(default_candidates() if candidates is None else candidates)
    if not cands:
        raise ValueError("candidates is empty")
    if len(set(cands)) != len(cands):
        raise ValueError("candidates contains duplicates")
    held_loads = loads if outer_loads is None else tuple(outer_loads)
    for held in held_loads:
        if held not in loads:
            raise ValueError(f"outer load {held!r} is not in windows (loads {list(loads)})")
    if len(set(held_loads)) != len(held_loads) or not held_loads:
        raise ValueError(f"outer_loads = {held_loads!r} must be distinct loads, at least one")
    outer = []
    for held in held_loads:
        training = {k: windows[k] for k in loads if k != held}
        ranking = select_candidate(inner_scores(training, cands, cache=cache))
        chosen = ranking[0]
        res, err, n_warn = _run(windows, chosen.candidate, cache)
        if err:
            raise ValueError(
                f"the chosen candidate {chosen.candidate.name} failed on the refit: {err}"
            )
        by_load = {r.load: r for r in res}
        outer.append(OuterResult(held, tuple(training), chosen, ranking, by_load[held], n_warn))
    return NestedResult(cands, tuple(outer))


def candidate_table(
    windows: Windows,
    candidates: Sequence[Candidate] | None = None,
    *,
    cache: Cache | None = None,
) -> tuple[CandidateScore, ...]:
    """Plain (not nested) leave-one-load-out of every candidate over all loads.

    This is the *outer* score of each fixed configuration, for reporting only: choosing a
    row of it by its scores is selection on the test loads.

    Parameters
    ----------
    windows : mapping
        ``{load: {"healthy": DataFrame, "broken": DataFrame}}`` of every load.
    candidates : sequence of Candidate, optional
        Default :func:`default_candidates`.
    cache : dict, optional
        As in :func:`nested_leave_one_load_out`.

    Returns
    -------
    tuple of CandidateScore
        In candidate order; ``results`` holds one LoadResult per held-out load.
    """
    cands = tuple(default_candidates() if candidates is None else candidates)
    return inner_scores(windows, cands, cache=cache)
