"""DBSCAN- and HDBSCAN-based diagnosers with the scikit-learn estimator contract.

Both label every point periodic / fault / chaotic and every section healthy / faulty /
chaotic, each with a confidence.  Two ways of defining "the healthy density" (``reference``):

``reference="section"`` (Poincaré sections, the seed paper's use)
    Every section is judged on its own, as the paper clusters every section on its own:

    1. the section is normalised (:mod:`~gearfault.diagnosis.scaling`; ``phase-plane`` for
       (position, velocity) sections divides by the vibration amplitude, so that radii mean
       the same at every operating point);
    2. its descriptors (recurrence, determinism, noise; :mod:`~gearfault.diagnosis.rules`)
       decide chaotic vs regular (the fault-vs-chaos rule): a chaotic section's points are all
       chaotic;
    3. a regular section is **averaged tooth by tooth** over its revolutions (the mesh strobes
       with the same index mod P·z₁ are the same state of a steady motion; averaging divides
       measurement noise by √revolutions — the section's synchronous average), and the
       averaged revolution is clustered: DBSCAN with MinPts = ``min_samples`` (5, as the
       paper) and radius ``max(eps, noise_eps × noise)``, or HDBSCAN with the same state
       tolerance.  The **attractor** is the largest cluster and every cluster at least
       ``attractor_share`` of its size (a healthy period-k motion has k equal clusters) — for
       a quasi-periodic torus, whose points are not averaged, every cluster: each is an arc
       of the same invariant curve; the phases outside it are fault points — in a
       tooth-locked revolution only those of the one contiguous arc holding the farthest
       phase (``crack_arc``: a crack perturbs a revolution once, the teeth after it relax) —
       and every original point takes its phase's label.  In such a revolution the phases are
       measured not from the cluster centre but, where the relaxation resolves it, from the
       healthy orbit's state the teeth after the crack relax towards
       (``relaxation_centre``; :func:`gearfault.diagnosis.rules.relaxation_centre`).  A
       tooth-locked section averaged over P ≥ 2 revolutions whose one-revolution profile
       shows no tooth is a healthy long-period motion: every phase is on the attractor
       (``revolution_profile``; :func:`gearfault.diagnosis.rules.revolution_profile_locked`);
       so is a tooth-locked section whose averaged period maps onto itself under a shift by
       k phases, z₁ ∤ k, within the noise (a healthy period-k motion; the residual F test at
       ``subperiod_significance``, :func:`gearfault.diagnosis.rules.symmetric_subperiod`);
    4. the section is faulty when its share of fault points reaches the fitted threshold.

    ``fit`` learns only hyper-parameters here: ω̂ of the scaling, Eps (see below), the chaos
    rule's two thresholds and the share threshold — all from the training data.  DBSCAN
    cannot predict; a new section is clustered with the fitted radius, as the paper does.

``reference="healthy"`` (feature vectors of measured signals, one point per window)
    The healthy density is the training data: points are scaled by the training medians and
    spreads; DBSCAN is fitted on the healthy training points and a new point is **assigned
    through the fitted core samples** (periodic when within Eps of a core sample — exactly
    DBSCAN's rule for a border point — fault otherwise); HDBSCAN is fitted with
    ``prediction_data=True`` and new points are placed with ``approximate_predict`` and scored
    with ``approximate_predict_scores`` (GLOSH): fault when outside every cluster or more
    outlying than the fitted GLOSH threshold.  No chaos label in this mode.

**Eps selection** (``eps=None``), training data only.  Section mode: (a) ``noise_eps`` — on
the noisy healthy training sections, the k-distances of the averaged points in units of their
noise estimate, a grid of multipliers around their knee, and the smallest multiplier whose
healthy false-alarm share is ≤ ``false_alarm_rate``; (b) ``eps`` — the k-distance knee of the
averaged points of all regular training sections, a grid around it (never below
``min_eps``), and, with labelled fault points, the candidate of best training macro F1 (periodic
vs fault) among those whose healthy false-alarm share is ≤ ``false_alarm_rate``; without fault
labels (healthy-only training, as the paper), the smallest candidate meeting the false-alarm
target.  Reference mode: the knee of the healthy training points' k-distances, a grid around
it, and the smallest radius whose **leave-one-group-out** false-alarm share (fit on the other
recordings, assign the held-out one) is ≤ ``false_alarm_rate``.

**MinPts conventions.**  ``min_samples`` counts the point itself, as scikit-learn's DBSCAN.
The ``hdbscan`` library's ``min_samples`` does not (its core distance is the distance to the
``min_samples``-th *other* point: it queries k = min_samples + 1 neighbours), so the HDBSCAN
diagnoser passes ``min_samples − 1`` to it; the two then have identical core distances (tested).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from sklearn.base import BaseEstimator
from sklearn.utils.validation import check_is_fitted, validate_data

from gearfault.diagnosis import rules as R
from gearfault.diagnosis.eps import (
    EpsSearch,
    eps_candidates,
    k_distances,
    knee,
    select_best,
    select_smallest,
)
from gearfault.diagnosis.inputs import (
    POINT_LABELS,
    Sections,
    check_labels,
    section_labels_from_points,
    split_sections,
)
from gearfault.diagnosis.scaling import (
    SCALINGS,
    GlobalScale,
    estimate_rate,
    global_scale,
    scale_section,
)
from gearfault.params import ParameterError

__all__ = ["DBSCANDiagnoser", "Diagnosis", "HDBSCANDiagnoser", "crack_arc_phases"]

FloatArray = NDArray[np.float64]
REFERENCES = ("section", "healthy")
EXACT_RECURRENCE = R.EXACT_RECURRENCE
"""Recurrence error at or below which a regular section is a periodic motion with a finite
attractor (:data:`gearfault.diagnosis.rules.EXACT_RECURRENCE`)."""
TORUS_GAP_FACTOR = 3.0
"""An extended (torus) attractor's tolerance: this many times its 95 % nearest-neighbour gap
(the physical labels use the same rule for a quasi-periodic twin, MODEL_NOTES §5)."""
NOISE_DETERMINISM = 0.5
"""Determinism of the within-phase residuals above which they are measurement noise (their
one-step prediction error is at least half the typical distance between them)."""
NOISE_FLOOR = 1e-6
"""Averaged-point noise [normalised units] below which a section counts as noise-free (an RK4
strobe repeats to ~1e-13 of the amplitude; the labels' fault floor is ~2e-3)."""
RELAXATION_MIN_KICK = 5.0
"""The relaxation centre is used only when the farthest phase lies at least this many radii from
it: a crack whose deviation is not many radii above the rest leaves a relaxation too short to
extrapolate (3 and 5 scored within 0.0002 point F1 on the reference set, no gate 0.0016
lower)."""
DEFAULT_NOISE_EPS = 2.0
"""Noise multiplier used when no noisy healthy training section exists: two standard errors of
an averaged point (the Euclidean distance between two averaged copies of one state has RMS
√2 × the noise norm)."""


def _sigmoid(z: FloatArray) -> FloatArray:
    out: FloatArray = 0.5 * (1.0 + np.tanh(0.5 * z))
    return out


@dataclass(frozen=True, eq=False)
class Diagnosis:
    """Everything one prediction produced.

    Attributes
    ----------
    point_labels : ndarray of str, shape (n,)
        ``periodic`` / ``fault`` / ``chaotic`` per point.
    point_confidence : ndarray, shape (n,)
        Confidence of every point label, in [0, 1]: a score that orders the labels by how
        sure the rule is, not a calibrated probability (on clean held-out sets the points at
        ≥ 0.99 are right 94–98 % of the time, at 25–35 dB of unseen noise 82–88 %;
        ``benchmarks/bench_diagnosis.py --calibration``).
    point_cluster : ndarray of int, shape (n,)
        Cluster id of the point's phase within its section (−1: outside every cluster; −2:
        chaotic section or reference mode, not clustered).
    section_ids : ndarray, shape (n_sections,)
        Section ids in input order.
    section_labels : ndarray of str, shape (n_sections,)
        ``healthy`` / ``faulty`` / ``chaotic``.  A section is faulty when its fault-point
        share reaches the fitted threshold, or (``torus_map``) when it is a torus whose
        strobe map differs by tooth, whatever its share.
    section_confidence : ndarray, shape (n_sections,)
        In [0, 1]; a score as ``point_confidence`` (sections at ≥ 0.99: right 94–98 % of
        the time on clean held-out sets, 75–82 % at 25–35 dB).
    fault_share : ndarray, shape (n_sections,)
        Share of fault points (``nan`` for chaotic sections).
    chaos_probability : ndarray, shape (n_sections,)
        From the chaos rule (0 in reference mode).
    descriptors : tuple of SectionDescriptors or None
        Per section (section mode only).
    """

    point_labels: NDArray[np.str_]
    point_confidence: FloatArray
    point_cluster: NDArray[np.int64]
    section_ids: NDArray[np.generic]
    section_labels: NDArray[np.str_]
    section_confidence: FloatArray
    fault_share: FloatArray
    chaos_probability: FloatArray
    descriptors: tuple[R.SectionDescriptors, ...] | None

    def sections_frame(self) -> Any:
        """One row per section (pandas DataFrame).

        Columns: ``section``, ``label``, ``confidence``, ``fault_share`` and
        ``chaos_probability``; in section mode also the descriptors the chaos call reads
        (``recurrence``, ``determinism``, ``divergence``: dimensionless ratios), the
        tooth-lock test and its residuals (``tooth_locked``, ``residual_determinism``,
        ``periodic_through_noise``: the veto on the chaos call), ``noise`` and ``spread``
        [phase-plane amplitude units] and ``revolution_period`` [revolutions].
        """
        import pandas as pd

        frame = pd.DataFrame(
            {
                "section": self.section_ids,
                "label": self.section_labels,
                "confidence": self.section_confidence,
                "fault_share": self.fault_share,
                "chaos_probability": self.chaos_probability,
            }
        )
        if self.descriptors is not None:
            for key in (
                "recurrence",
                "determinism",
                "divergence",
                "tooth_locked",
                "residual_determinism",
                "periodic_through_noise",
                "noise",
                "spread",
                "revolution_period",
            ):
                frame[key] = [getattr(d, key) for d in self.descriptors]
        return frame


@dataclass(frozen=True, eq=False)
class _Prepared:
    desc: R.SectionDescriptors
    avg: R.AveragedSection


@dataclass(frozen=True, eq=False)
class _PhaseResult:
    fault: NDArray[np.bool_]
    confidence: FloatArray
    cluster: NDArray[np.int64]
    distance: FloatArray | None = None  # to the attractor [scaled units], when measured
    relaxed: bool = False  # measured from the relaxation centre (_relaxation_result)
    torus: bool = False  # judged as a torus (its points, not phase means): torus_map applies


def _check_choice(name: str, value: Any, choices: tuple[str, ...]) -> str:
    if not isinstance(value, str) or value not in choices:
        raise ParameterError("", name, f" = {value!r} is not allowed; choose one of {choices}")
    return value


def _check_number(
    name: str, value: Any, lo: float, hi: float, *, lo_open: bool = False, none: bool = False
) -> float | None:
    if value is None and none:
        return None
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise ParameterError("", name, f" = {value!r} must be a number")
    v = float(value)
    if not math.isfinite(v) or v < lo or v > hi or (lo_open and v == lo):
        left = "(" if lo_open else "["
        raise ParameterError(
            "", name, f" = {value!r} is out of range; allowed {left}{lo:g}, {hi:g}]"
        )
    return v


def _fitted_number(
    scalars: dict[str, Any], key: str, lo: float, hi: float, *, lo_open: bool = False
) -> float:
    """A fitted scalar read back from a model file, refused outside the range a fit gives."""
    value = float(scalars[key])
    if not math.isfinite(value) or value < lo or value > hi or (lo_open and value == lo):
        allowed = "any finite number" if lo == -math.inf else f"{'(' if lo_open else '['}{lo:g}, "
        if lo != -math.inf:
            allowed += f"{hi:g}]" if math.isfinite(hi) else "inf), finite"
        raise ValueError(f"fitted {key} = {value!r} is out of range; allowed {allowed}")
    return value


def _check_count(name: str, value: Any, lo: int, hi: int, *, none: bool = False) -> int | None:
    if value is None and none:
        return None
    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        raise ParameterError("", name, f" = {value!r} must be a whole number")
    if not lo <= int(value) <= hi:
        raise ParameterError("", name, f" = {value} is out of range; allowed [{lo}, {hi}]")
    return int(value)


def _binary_macro_f1(truth: NDArray[np.bool_], pred: NDArray[np.bool_]) -> float:
    """Macro F1 of the two classes (True, False), 0 for a class absent from both."""
    scores = []
    for t, p in ((truth, pred), (~truth, ~pred)):
        tp = float(np.sum(t & p))
        denom = float(np.sum(t) + np.sum(p))
        scores.append(2.0 * tp / denom if denom > 0 else 0.0)
    return float(np.mean(scores))


def dbscan_precomputed(
    distances: FloatArray, eps: float, min_samples: int
) -> tuple[NDArray[np.int64], NDArray[np.bool_]]:
    """DBSCAN (Ester et al. 1996) on a small precomputed distance matrix.

    Core points have at least ``min_samples`` points (themselves included, scikit-learn's
    convention) within ``eps``; clusters are the connected components of the core points
    linked when within ``eps``; a non-core point within ``eps`` of a core point joins the
    cluster of its nearest such core point, otherwise it is noise (−1).  Equal to
    ``sklearn.cluster.DBSCAN(eps, min_samples=min_samples, metric="precomputed")`` in its core
    samples and in the partition of the core points (tested); a border point within reach of
    two clusters may be given to the other one (DBSCAN itself leaves that to scan order).
    Used in the per-section loop, where scikit-learn's per-call validation (≈ 2 ms) would
    dominate the Eps search on a 21-point averaged revolution.
    """
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import connected_components

    near = distances <= eps
    core = near.sum(axis=1) >= min_samples
    labels = np.full(distances.shape[0], -1, dtype=np.int64)
    idx = np.flatnonzero(core)
    if idx.size == 0:
        return labels, core
    _, comp = connected_components(csr_matrix(near[np.ix_(idx, idx)]), directed=False)
    labels[idx] = comp
    border = np.flatnonzero(~core & near[:, core].any(axis=1))
    if border.size:
        d = np.where(near[np.ix_(border, idx)], distances[np.ix_(border, idx)], np.inf)
        labels[border] = comp[np.argmin(d, axis=1)]
    return labels, core


def _sampling_gap(points: FloatArray) -> float:
    """95 % quantile of the nearest-neighbour distances of a point set [its units]."""
    from scipy.spatial import cKDTree

    if points.shape[0] < 3:
        return 0.0
    dist, _ = cKDTree(points).query(points, k=2)
    return float(np.quantile(np.asarray(dist)[:, 1], 0.95))


def _finite(desc: R.SectionDescriptors) -> bool:
    """A periodic motion, seen exactly or through noise: exact recurrence, or within-phase
    residuals that are unpredictable (measurement noise).

    Otherwise (residuals that drift predictably over the revolutions) the attractor is
    extended: a torus.  This chooses how a regular section's points are judged, so any
    residual determinism above ``NOISE_DETERMINISM`` will do; vetoing a chaos call takes the
    stricter :attr:`~gearfault.diagnosis.rules.SectionDescriptors.periodic_through_noise`
    (tooth-locked, residuals within the 10⁻³ tail of white noise)."""
    return desc.recurrence <= EXACT_RECURRENCE or desc.residual_determinism > NOISE_DETERMINISM


def _attractor_mask(labels: NDArray[np.int64], share: float) -> NDArray[np.bool_]:
    """Members of the attractor: the largest cluster and clusters ≥ share × its size."""
    ids, counts = np.unique(labels[labels >= 0], return_counts=True)
    if ids.size == 0:
        return np.zeros(labels.shape[0], dtype=bool)
    keep = ids[counts >= share * counts.max()]
    return np.isin(labels, keep)


def _nearest(points: FloatArray, reference: FloatArray, metric: str = "euclidean") -> FloatArray:
    from scipy.spatial import cKDTree

    if reference.shape[0] == 0:
        return np.full(points.shape[0], np.inf)
    dist, _ = cKDTree(reference).query(points, k=1, p=np.inf if metric == "chebyshev" else 2)
    out: FloatArray = np.asarray(dist, dtype=np.float64)
    return out


def _distance(a: FloatArray, b: FloatArray, metric: str) -> FloatArray:
    """Distances from every row of ``a`` to the point ``b``."""
    diff = np.abs(a - b)
    out: FloatArray = diff.max(axis=1) if metric == "chebyshev" else np.sqrt((diff**2).sum(1))
    return out


def _period_set_decision(
    points: FloatArray,
    labels: NDArray[np.int64],
    inlier: NDArray[np.bool_],
    radius: float,
    share: float,
    metric: str,
    sharpness: float,
    finite: bool,
) -> _PhaseResult:
    """Which phases of a regular section lie on the attractor.

    For a finite attractor, its clusters are the largest cluster and those at least ``share``
    of its size; for an extended one, every cluster (below).

    ``finite`` (the section recurs exactly: a periodic motion, whose attractor is a finite set
    of states)
        periodic ⇔ within ``radius`` of the centre of an attractor cluster (the coordinate
        median of its ``inlier`` members, for DBSCAN its core samples): the seed paper's
        "distance from the centre of the single-period point set".  Density-connectivity
        would chain the slowly relaxing teeth of a cracked revolution into the cluster.
    otherwise (an extended attractor: a quasi-periodic torus, whose section is a closed curve)
        periodic ⇔ an inlier of a cluster, or within ``radius`` of one (density-connectivity:
        the curve is the attractor).  Every cluster counts, whatever its size: a radius set
        by the sampling gap splits an unevenly sampled curve into arcs, and an arc of the
        curve is on it.  With the largest-cluster rule, 3 healthy tori (1 of the 11 of the
        reference set, 2 of the 4 of ``heldout_depth``) had 21–79 % of their points called
        faults, while no cracked torus had more than 2 fault points.
    """
    member = _attractor_mask(labels, share if finite else 0.0)
    n = points.shape[0]
    best = np.full(n, np.inf)
    owner = np.full(n, -1, dtype=np.int64)
    if finite:
        for c in np.unique(labels[member]):
            sel = (labels == c) & inlier
            if not sel.any():
                sel = labels == c
            d = _distance(points, np.median(points[sel], axis=0), metric)
            closer = d < best
            best[closer] = d[closer]
            owner[closer] = c
    else:
        on = member & inlier
        if not on.any():
            on = member
        if on.any():
            best = _nearest(points, points[on], metric)
            best[on] = 0.0
            owner = np.where(on, labels, -1)
            near = ~on & (best <= radius)
            if near.any():
                from scipy.spatial import cKDTree

                _, idx = cKDTree(points[on]).query(
                    points[near], k=1, p=np.inf if metric == "chebyshev" else 2
                )
                owner[near] = labels[on][np.asarray(idx)]
    fault = ~(best <= radius)
    return _PhaseResult(
        fault, _radius_confidence(best, radius, sharpness), np.where(fault, -1, owner), best
    )


def _radius_confidence(distance: FloatArray, radius: float, sharpness: float) -> FloatArray:
    """Confidence of the call "fault iff distance > radius": logistic in log(distance/radius),
    at least 0.5 on either side."""
    fault = ~(distance <= radius)
    ratio = np.clip(np.where(np.isfinite(distance), distance, 1e300) / radius, 1e-300, 1e300)
    fault_conf = _sigmoid(sharpness * np.log(ratio))
    out: FloatArray = np.where(
        fault, np.maximum(fault_conf, 0.5), 1.0 - np.minimum(fault_conf, 0.5)
    )
    return out


def crack_arc_phases(fault: NDArray[np.bool_], distance: FloatArray) -> NDArray[np.bool_]:
    """The fault phases of one revolution that form the cracked tooth's arc.

    A crack perturbs a steady revolution once, where the cracked tooth meshes; the phases
    after it relax freely back, so the phases off the healthy orbit form one cyclically
    contiguous run that contains the farthest phase.  Only that run is kept; fault phases
    elsewhere in the revolution (the orbit's offset from the healthy one puts some relaxed
    phases just beyond the radius) are cleared.

    Parameters
    ----------
    fault : ndarray of bool, shape (z,)
        Fault flag per phase of the averaged revolution, in strobe order.
    distance : ndarray, shape (z,)
        Distance of each phase from the attractor [scaled units].

    Returns
    -------
    ndarray of bool, shape (z,)
        The flags of the farthest phase's run (ties: the first farthest phase).
    """
    flags = np.asarray(fault, dtype=bool)
    n = flags.size
    if n == 0 or flags.all() or not flags.any():
        return flags.copy()
    far = int(np.argmax(np.where(flags, np.asarray(distance, dtype=np.float64), -np.inf)))
    keep = np.zeros(n, dtype=bool)
    keep[far] = True
    for step in (1, -1):  # walk both ways from the farthest phase while the phases are faults
        i = (far + step) % n
        while flags[i] and not keep[i]:
            keep[i] = True
            i = (i + step) % n
    return keep


class _BaseDiagnoser(BaseEstimator):
    """Shared machinery (see the module docstring); use a concrete subclass."""

    # parameters shared by both estimators; subclasses list theirs in __init__
    def _common_checks(self) -> None:
        _check_count("min_samples", self.min_samples, 2, 10000)
        for name in (
            "use_labels",
            "crack_arc",
            "relaxation_centre",
            "revolution_profile",
            "torus_map",
        ):
            value = getattr(self, name)
            if not isinstance(value, bool | np.bool_):
                raise ValueError(f"{name} = {value!r} must be True or False")
        _check_choice("reference", self.reference, REFERENCES)
        _check_choice("scaling", self.scaling, ("auto", *SCALINGS))
        if self.reference == "section" and self.scaling == "global-robust":
            raise ValueError(
                "scaling = 'global-robust' needs reference='healthy' (per-section scalings: "
                "'phase-plane', 'section-robust', 'none')"
            )
        if self.reference == "healthy" and self.scaling in ("phase-plane", "section-robust"):
            raise ValueError(
                f"scaling = {self.scaling!r} is a per-section scaling; reference='healthy' "
                "needs 'global-robust', 'none' or 'auto'"
            )
        _check_count("strobes_per_revolution", self.strobes_per_revolution, 1, 100000, none=True)
        _check_count("max_revolution_lag", self.max_revolution_lag, 1, 1000)
        _check_count("embedding", self.embedding, 1, 16)
        _check_number("false_alarm_rate", self.false_alarm_rate, 0.0, 0.5)
        _check_number("attractor_share", self.attractor_share, 0.0, 1.0, lo_open=True)
        _check_number(
            "section_fault_share", self.section_fault_share, 0.0, 1.0, lo_open=True, none=True
        )
        _check_number("chaos_recurrence", self.chaos_recurrence, 0.0, 1.5, lo_open=True, none=True)
        _check_number(
            "chaos_determinism", self.chaos_determinism, 0.0, 1.5, lo_open=True, none=True
        )
        _check_number("chaos_divergence", self.chaos_divergence, 0.0, 1.5, lo_open=True, none=True)
        _check_number("eps", self.eps, 0.0, 1e12, lo_open=True, none=True)
        _check_number("noise_eps", self.noise_eps, 0.0, 1e6, lo_open=True, none=True)
        _check_number("min_eps", self.min_eps, 0.0, 1e12, lo_open=True)
        factors = self.eps_factors
        if not (isinstance(factors, tuple | list) and len(factors) == 2):
            raise ValueError(f"eps_factors = {factors!r} must be a pair (low, high)")
        _check_number("eps_factors[0]", factors[0], 0.0, 1.0, lo_open=True)
        _check_number("eps_factors[1]", factors[1], 1.0, 1e6)
        _check_count("n_eps", self.n_eps, 1, 1000)
        _check_number("sharpness", self.sharpness, 0.0, 1e3, lo_open=True)
        _check_choice("metric", self.metric, ("euclidean", "chebyshev"))
        _check_number("subperiod_significance", self.subperiod_significance, 0.0, 0.5, lo_open=True)

    # -- subclass hooks ------------------------------------------------------------------------
    def _specific_checks(self) -> None:  # pragma: no cover - overridden
        raise TypeError("use DBSCANDiagnoser or HDBSCANDiagnoser")

    def _cluster_phases(self, points: FloatArray, radius: float, finite: bool) -> _PhaseResult:
        raise TypeError("use DBSCANDiagnoser or HDBSCANDiagnoser")  # pragma: no cover

    def _fit_reference_density(
        self, z: FloatArray, groups: NDArray[np.generic], fault_z: FloatArray | None
    ) -> dict[str, Any]:
        raise TypeError("use DBSCANDiagnoser or HDBSCANDiagnoser")  # pragma: no cover

    def _after_radius(self, preps: list[_Prepared], healthy: NDArray[np.bool_]) -> None:
        """Hook run once the radii are chosen, before the share threshold (section mode)."""
        return None

    def _reference_predict(self, z: FloatArray) -> tuple[NDArray[np.bool_], FloatArray]:
        raise TypeError("use DBSCANDiagnoser or HDBSCANDiagnoser")  # pragma: no cover

    # -- scikit-learn ----------------------------------------------------------------------------
    def __sklearn_tags__(self) -> Any:
        tags = super().__sklearn_tags__()
        tags.target_tags.required = False
        tags.input_tags.allow_nan = False
        tags.input_tags.sparse = False
        return tags

    def _min_rows(self) -> tuple[int, str]:
        """Smallest section (rows) and why: MinPts, and in section mode with a known tooth
        count two revolutions — with one, a tooth that differs cannot be told from noise
        (no within-phase scatter), and noisy healthy sections would all look faulty."""
        rows = max(int(self.min_samples), 2)
        spr = self.strobes_per_revolution
        if self.reference == "section" and spr is not None and 2 * int(spr) > rows:
            return 2 * int(spr), (
                f" (two revolutions of strobes_per_revolution = {spr}: with fewer, a tooth "
                "that differs cannot be told from measurement noise)"
            )
        return rows, ""

    # -- fitting -----------------------------------------------------------------------------------
    def fit(self, X: ArrayLike, y: ArrayLike | None = None, groups: ArrayLike | None = None) -> Any:
        """Learn the hyper-parameters (section mode) or the healthy density (reference mode).

        Parameters
        ----------
        X : array_like, shape (n_points, n_coords)
            Section points (rows of a section consecutive, in strobe order) or window
            feature vectors [coordinate units].
        y : array_like of str, shape (n_points,), optional
            Physical point labels (``periodic``/``fault``/``chaotic``) used to tune the rule,
            Eps and the share threshold when ``use_labels`` is true (anything else is refused).
            Absent, or ``use_labels=False`` (then ``y`` is ignored, as by scikit-learn's
            DBSCAN): every training point is healthy, as the paper trains on healthy sections.
        groups : array_like, shape (n_points,), optional
            Section (recording) id per row; absent: one section.

        Returns
        -------
        self
        """
        self._common_checks()
        self._specific_checks()
        X_arr = validate_data(self, X, reset=True, dtype=np.float64, ensure_min_samples=2)
        rows, why = self._min_rows()
        sections = split_sections(X_arr.shape[0], groups, min_rows=rows, why=why)
        labels = None if (y is None or not self.use_labels) else check_labels(y, X_arr.shape[0])
        if self.reference == "section":
            self._relaxation_ungated = True  # while the radii are searched (_fit_sections)
            try:
                self._fit_sections(X_arr, labels, sections)
            finally:
                self._relaxation_ungated = False
        else:
            self._fit_reference(X_arr, labels, sections)
        return self

    def _resolved_scaling(self, n_coords: int) -> str:
        if self.scaling != "auto":
            if self.scaling == "phase-plane" and n_coords != 2:
                raise ValueError(
                    f"scaling = 'phase-plane' needs 2 coordinates (position, velocity), X has "
                    f"{n_coords}"
                )
            return str(self.scaling)
        if self.reference == "healthy":
            return "global-robust"
        return "phase-plane" if n_coords == 2 else "section-robust"

    def _prepare(self, points: FloatArray) -> _Prepared:
        u = scale_section(points, self.scaling_, self.rate_)
        desc, avg = R.section_descriptors(
            u,
            self.strobes_per_revolution,
            max_revolution_lag=self.max_revolution_lag,
            embedding=self.embedding,
        )
        if avg.points.shape[0] < self.min_samples or not (desc.fixed_point or _finite(desc)):
            # too few phases to cluster, or an extended attractor (a torus: its phase means do
            # not converge to states): judge the points themselves
            avg = R.average_by_phase(u, None)
        return _Prepared(desc, avg)

    def _radius(self, prep: _Prepared, eps: float, noise_eps: float) -> float:
        return max(eps, noise_eps * prep.avg.noise)

    def _phase_result(self, prep: _Prepared, eps: float, noise_eps: float) -> _PhaseResult:
        """Fault flags of the phases of a regular section (module docstring, step 3).

        A section that repeats exactly after a lag that is no whole number of revolutions
        (``strobe_period``) is a healthy period-k motion: every phase is on the attractor.
        A section whose phases differ significantly (the tooth-lock F test) while the motion
        is periodic (exact recurrence, or noise-dominated) either is a healthy period-k motion
        — its averaged revolution has a sub-period k ≥ 2 that z₁ does not divide, and every
        phase is on the attractor — or carries tooth-locked structure, a crack: the radius is
        then ``eps`` (only how far each tooth is matters).  Otherwise the radius is
        ``max(eps, noise_eps × noise)``, which keeps false alarms on healthy noisy sections
        at the trained rate.  With ``crack_arc`` and a tooth-locked averaged period of one
        revolution, only the fault phases of the cracked tooth's arc are kept
        (:func:`crack_arc_phases`); with ``relaxation_centre`` such a revolution's phases are
        measured from the healthy state its relaxation points to
        (:meth:`_relaxation_result`) where that is resolved.  With ``revolution_profile`` a
        tooth-locked section averaged over P ≥ 2 revolutions is healthy when its
        one-revolution profile is not tooth-locked (:meth:`_no_revolution_profile`).  A torus
        (points judged by their arcs) is marked ``torus``, for the strobe-map test of its
        section label (``torus_map``, :meth:`_torus_map_confidence`).
        """
        pts = prep.avg.points
        n = pts.shape[0]
        if prep.desc.fixed_point or prep.desc.strobe_period:
            # one state, or a motion repeating after a lag that is no whole number of
            # revolutions: healthy (a crack's excitation repeats once per revolution)
            return _PhaseResult(np.zeros(n, bool), np.ones(n), np.zeros(n, dtype=np.int64))
        finite = _finite(prep.desc)
        locked = prep.avg.tooth_locked and finite
        if locked:  # is the phase structure tooth-symmetric (a healthy period-k motion)?
            k = R.symmetric_subperiod(
                prep.avg, self.strobes_per_revolution, eps, float(self.subperiod_significance)
            )
            if k is not None:
                return _PhaseResult(np.zeros(n, bool), np.ones(n), np.arange(n, dtype=np.int64) % k)
            if self.revolution_profile and self._no_revolution_profile(prep, eps):
                return _PhaseResult(np.zeros(n, bool), np.ones(n), np.zeros(n, dtype=np.int64))
        if finite:
            radius = eps if locked else self._radius(prep, eps, noise_eps)
        else:  # a curve sampled with gaps: points within the sampling gap are on it
            radius = max(eps, TORUS_GAP_FACTOR * _sampling_gap(pts))
        res = self._cluster_phases(pts, radius, finite)
        if not finite:
            return replace(res, torus=True)
        one_revolution = locked and n == self.strobes_per_revolution
        if one_revolution and self.relaxation_centre:
            res = self._relaxation_result(prep, radius) or res
        if one_revolution and self.crack_arc and res.distance is not None and res.fault.any():
            keep = crack_arc_phases(res.fault, res.distance)
            cleared = res.fault & ~keep
            if cleared.any():  # beyond the radius but off the arc: periodic, undecided
                cluster = np.where(cleared, 0, res.cluster)
                confidence = np.where(cleared, 0.5, res.confidence)
                return _PhaseResult(keep, confidence, cluster, res.distance, res.relaxed)
        return res

    def _torus_map_confidence(self, points: FloatArray) -> float | None:
        """The confidence that a torus is cracked, or None when its strobe map is the same at
        every tooth.

        ``points`` are the torus section's points in strobe order.  The strobe-map statistic
        (:func:`~gearfault.diagnosis.rules.torus_map_statistic`) above
        ``TORUS_MAP_THRESHOLD`` is a crack, with a confidence logistic in log(statistic /
        threshold), like a point's in log(distance / radius).  The points keep the labels of
        the torus's arcs: the statistic tells that the map changes at a tooth, not which points
        lie off the healthy torus, which the section does not show."""
        z = self.strobes_per_revolution
        if z is None or z < 2:
            return None
        stat = R.torus_map_statistic(points, int(z))
        if not stat > R.TORUS_MAP_THRESHOLD:  # also nan: too short to tell
            return None
        ratio = min(stat / R.TORUS_MAP_THRESHOLD, 1e6)
        return float(_sigmoid(np.asarray(float(self.sharpness) * math.log(ratio))))

    def _no_revolution_profile(self, prep: _Prepared, eps: float) -> bool:
        """True for a section averaged over P ≥ 2 revolutions whose one-revolution profile
        shows no tooth (:func:`~gearfault.diagnosis.rules.revolution_profile_locked`): a healthy
        motion that comes back after P revolutions, whose every phase is on the attractor."""
        z = self.strobes_per_revolution
        n = prep.avg.points.shape[0]
        if z is None or z < 2 or n <= z or n % z:
            return False
        return not R.revolution_profile_locked(prep.avg, z, eps)

    def _relaxation_result(self, prep: _Prepared, radius: float) -> _PhaseResult | None:
        """Phases of a tooth-locked one-revolution section measured from its relaxation centre.

        None (keep the cluster centre) when the centre cannot be estimated
        (:func:`~gearfault.diagnosis.rules.relaxation_centre`), when no phase lies
        ``RELAXATION_MIN_KICK`` radii from it, or when the averaged-point noise exceeds
        ``relaxation_noise_limit_`` radii — the largest noise among the labelled faulty
        training sections it was used on: the extrapolation to the fixed point amplifies the
        noise of the phase means, and beyond that range training says nothing about it.  While
        ``fit`` searches the radii there is no limit yet (every training section it applies
        to is measured from it).  A model with no such labelled faulty training section
        (``relaxation_training_sections_`` = 0, e.g. trained on healthy sections only, as the
        paper) never uses it.
        """
        if not getattr(self, "_relaxation_ungated", False):
            trained_on = getattr(self, "relaxation_training_sections_", 0)
            limit = float(getattr(self, "relaxation_noise_limit_", 0.0)) * radius
            # the floor keeps noise-free sections in: their averages carry rounding noise
            if trained_on == 0 or prep.avg.noise > max(limit, NOISE_FLOOR):
                return None
        centre = R.relaxation_centre(prep.avg.points)
        if centre is None:
            return None
        dist = _distance(prep.avg.points, centre, self.metric)
        if float(dist.max()) < RELAXATION_MIN_KICK * radius:
            return None
        fault = dist > radius
        confidence = _radius_confidence(dist, radius, float(self.sharpness))
        cluster = np.where(fault, -1, 0).astype(np.int64)
        return _PhaseResult(fault, confidence, cluster, dist, relaxed=True)

    def _point_faults(self, prep: _Prepared, eps: float, noise_eps: float) -> NDArray[np.bool_]:
        res = self._phase_result(prep, eps, noise_eps)
        out: NDArray[np.bool_] = res.fault[prep.avg.phase]
        return out

    def _fit_sections(
        self, X: FloatArray, labels: NDArray[np.str_] | None, sections: Sections
    ) -> None:
        slices = sections.slices()
        self.scaling_ = self._resolved_scaling(X.shape[1])
        self.rate_ = (
            estimate_rate([X[s] for s in slices]) if self.scaling_ == "phase-plane" else 1.0
        )
        preps = [self._prepare(X[s]) for s in slices]
        descs = [p.desc for p in preps]
        notes: list[str] = []
        if labels is not None:
            truth = section_labels_from_points(labels, sections)
        else:
            truth = np.full(len(sections), "healthy", dtype="<U8")

        # 1. the chaos rule
        chaotic = truth == "chaotic"
        rule, bacc = R.fit_chaos_rule(descs, chaotic, sharpness=float(self.sharpness))
        if not np.isfinite(bacc):
            notes.append("chaos rule: one class absent in training; default thresholds kept")
        rule = R.ChaosRule(
            recurrence_threshold=float(self.chaos_recurrence or rule.recurrence_threshold),
            determinism_threshold=float(self.chaos_determinism or rule.determinism_threshold),
            divergence_threshold=float(self.chaos_divergence or rule.divergence_threshold),
            sharpness=float(self.sharpness),
        )
        self.chaos_rule_ = rule
        self.chaos_rule_training_balanced_accuracy_ = bacc
        if labels is None:
            regular = np.array([not rule.is_chaotic(d) for d in descs])
        else:
            regular = ~chaotic
        healthy = regular & (truth == "healthy")
        if labels is not None:
            all_periodic = np.array(
                [bool(np.all(labels[s] == "periodic")) for s in slices], dtype=bool
            )
            healthy &= all_periodic
        alpha = float(self.false_alarm_rate)
        ms = int(self.min_samples)

        # 2. noise multiplier on the noisy healthy sections it applies to (periodic, unlocked)
        noisy = [
            p
            for p, h in zip(preps, healthy, strict=True)
            if h
            and not p.desc.fixed_point
            and p.avg.noise > NOISE_FLOOR
            and _finite(p.desc)
            and not p.avg.tooth_locked
        ]
        if self.noise_eps is not None:
            noise_eps = float(self.noise_eps)
            self.noise_eps_search_ = None
        elif noisy:
            kd = np.concatenate(
                [k_distances(p.avg.points, ms, self.metric) / p.avg.noise for p in noisy]
            )
            centre = knee(kd)
            cands = eps_candidates(centre, self.eps_factors, self.n_eps, floor=1e-3)

            def fa_noise(k: float) -> float:
                flags = [self._point_faults(p, float(self.min_eps), k) for p in noisy]
                return float(np.mean(np.concatenate(flags)))

            noise_eps, fas = select_smallest(cands, fa_noise, alpha)
            self.noise_eps_search_ = EpsSearch(
                "noise_eps",
                centre,
                tuple(cands),
                tuple(fas),
                tuple(fas),
                noise_eps,
                "healthy false-alarm share (smallest multiplier meeting false_alarm_rate)",
            )
        else:
            noise_eps = DEFAULT_NOISE_EPS
            self.noise_eps_search_ = None
            notes.append(f"noise_eps: no noisy healthy training section; default {noise_eps}")
        self.noise_eps_ = noise_eps

        # 3. eps around the k-distance knee of the regular sections' averaged points
        reg_preps = [p for p, r in zip(preps, regular, strict=True) if r and not p.desc.fixed_point]
        healthy_preps = [p for p, h in zip(preps, healthy, strict=True) if h]
        if self.eps is not None:
            eps = float(self.eps)
            self.eps_search_ = None
        else:
            kd = (
                np.concatenate([k_distances(p.avg.points, ms, self.metric) for p in reg_preps])
                if reg_preps
                else np.zeros(0)
            )
            centre = knee(kd)
            cands = eps_candidates(centre, self.eps_factors, self.n_eps, floor=self.min_eps)

            def fa_eps(e: float) -> float:
                if not healthy_preps:
                    return 0.0
                flags = [self._point_faults(p, e, noise_eps) for p in healthy_preps]
                return float(np.mean(np.concatenate(flags)))

            has_faults = labels is not None and any(
                bool(np.any(labels[s] == "fault"))
                for s, r in zip(slices, regular, strict=True)
                if r
            )
            if has_faults:
                assert labels is not None
                reg_idx = [k for k in range(len(preps)) if regular[k]]
                truth_pts = np.concatenate([labels[slices[k]] for k in reg_idx])
                ok = truth_pts != "chaotic"
                truth_fault = truth_pts == "fault"

                def score(e: float) -> tuple[float, float]:
                    flags = np.concatenate(
                        [self._point_faults(preps[k], e, noise_eps) for k in reg_idx]
                    )
                    return _binary_macro_f1(truth_fault[ok], flags[ok]), fa_eps(e)

                # the healthy sections' false fault points are part of the F1 already; a hard
                # false-alarm constraint would let a few healthy-labelled sections carrying a
                # sub-threshold crack (tooth-locked all the same) push Eps to where it finds
                # nothing (measured on grouped folds of the reference set)
                eps, crit, fas = select_best(cands, score, 1.0)
                name = "training macro F1 (periodic vs fault, regular sections)"
            else:

                def fa_trimmed(e: float) -> float:
                    """Healthy false-alarm share without the worst 5 % of the sections: a
                    healthy-only training set has no labels to tell an odd section (a torus,
                    a long period) from the rest, and one such section must not set Eps."""
                    if not healthy_preps:
                        return 0.0
                    per = np.array(
                        [float(np.mean(self._point_faults(p, e, noise_eps))) for p in healthy_preps]
                    )
                    keep = np.sort(per)[: max(1, int(np.ceil(0.95 * per.size)))]
                    return float(np.mean(keep))

                eps, fas = select_smallest(cands, fa_trimmed, alpha)
                crit = fas
                name = (
                    "healthy false-alarm share, worst 5 % of sections left out (smallest "
                    "radius meeting false_alarm_rate)"
                )
            self.eps_search_ = EpsSearch(
                "eps", centre, tuple(cands), tuple(crit), tuple(fas), eps, name
            )
        self.eps_ = eps
        # the relaxation centre's noise range; the radii above were searched without it (every
        # training section measured from the relaxation centre where it applies), the share
        # threshold below and every prediction use it
        used = self._relaxation_noises(preps, regular & (truth == "faulty"), eps)
        self.relaxation_training_sections_ = len(used)
        self.relaxation_noise_limit_ = float(max(used, default=0.0))
        self._relaxation_ungated = False
        if self.relaxation_centre and not used:
            notes.append(
                "relaxation centre: no labelled faulty training section it applies to; not used"
            )
        self._after_radius(preps, healthy)

        # 4. the fault-share threshold of a faulty section
        default_share = 0.02 if self.section_fault_share is None else self.section_fault_share
        if self.section_fault_share is not None:
            share = float(self.section_fault_share)
        else:
            reg_k = [k for k in range(len(preps)) if regular[k]]
            shares = np.array(
                [float(np.mean(self._point_faults(preps[k], eps, noise_eps))) for k in reg_k]
            )
            faulty = truth[reg_k] == "faulty"
            share = R.fit_share_threshold(shares, faulty, 1.0, default_share)
        self.section_fault_share_ = share
        self.fit_notes_ = tuple(notes)
        self.n_training_sections_ = len(sections)

    def _relaxation_noises(
        self, preps: list[_Prepared], chosen: NDArray[np.bool_], eps: float
    ) -> list[float]:
        """Averaged-point noise [radii] of the ``chosen`` training sections (the regular ones
        labelled faulty: the kind of section the rule is for, chosen on such sections) whose
        phases the relaxation centre measures at ``eps`` (none without ``relaxation_centre``)."""
        if not self.relaxation_centre:
            return []
        return [
            float(p.avg.noise / eps)
            for p, c in zip(preps, chosen, strict=True)
            if c and self._phase_result(p, eps, self.noise_eps_).relaxed
        ]

    def _fit_reference(
        self, X: FloatArray, labels: NDArray[np.str_] | None, sections: Sections
    ) -> None:
        self.scaling_ = self._resolved_scaling(X.shape[1])
        self.rate_ = 1.0
        self.relaxation_noise_limit_ = 0.0  # a section-mode rule
        self.relaxation_training_sections_ = 0
        if labels is not None:
            truth = section_labels_from_points(labels, sections)
            healthy_rows = (labels == "periodic") & (sections.expand(truth) == "healthy")
            fault_rows = labels == "fault"
        else:
            healthy_rows = np.ones(X.shape[0], dtype=bool)
            fault_rows = np.zeros(X.shape[0], dtype=bool)
        if healthy_rows.sum() < self.min_samples:
            raise ValueError(
                f"reference='healthy' needs at least min_samples = {self.min_samples} healthy "
                f"training points, got {int(healthy_rows.sum())}"
            )
        scaler = global_scale(X[healthy_rows], self.scaling_)
        self.scale_centre_ = scaler.centre
        self.scale_scale_ = scaler.scale
        z = scaler(X[healthy_rows])
        fault_z = scaler(X[fault_rows]) if fault_rows.any() else None
        id_of_row = sections.expand(sections.ids)  # folds by id, not by order of appearance
        info = self._fit_reference_density(z, id_of_row[healthy_rows], fault_z)
        self.reference_cv_false_alarm_ = float(info.get("cv_false_alarm", float("nan")))
        # section share threshold
        if self.section_fault_share is not None:
            share = float(self.section_fault_share)
        elif labels is not None and fault_rows.any():
            faults, _ = self._reference_predict(scaler(X))
            shares = np.array([float(np.mean(faults[s])) for s in sections.slices()])
            truth_s = section_labels_from_points(labels, sections)
            keep = truth_s != "chaotic"
            share = R.fit_share_threshold(
                shares[keep], truth_s[keep] == "faulty", float(self.false_alarm_rate), 0.02
            )
        else:
            fa = self.reference_cv_false_alarm_
            # at most half the windows: a threshold above 1 could never be reached
            share = min(max(0.02, 2.0 * fa), 0.5) if np.isfinite(fa) else 0.02
        self.section_fault_share_ = share
        self.chaos_rule_ = R.ChaosRule(sharpness=float(self.sharpness))
        self.chaos_rule_training_balanced_accuracy_ = float("nan")
        self.eps_search_ = info.get("search")
        self.noise_eps_search_ = None
        self.noise_eps_ = float("nan")
        self.fit_notes_ = ("reference mode: no chaos label",)
        self.n_training_sections_ = len(sections)

    # -- prediction ------------------------------------------------------------------------------
    def diagnose(self, X: ArrayLike, groups: ArrayLike | None = None) -> Diagnosis:
        """Labels and confidences of every point and section of ``X``.

        Parameters
        ----------
        X : array_like, shape (n_points, n_coords)
            As in :meth:`fit`.
        groups : array_like, shape (n_points,), optional
            Section id per row; absent: one section.
        """
        check_is_fitted(self, "section_fault_share_")
        X_arr = validate_data(self, X, reset=False, dtype=np.float64)
        # reference mode judges every point on its own: any section size will do
        rows, why = (1, "") if self.reference == "healthy" else self._min_rows()
        sections = split_sections(X_arr.shape[0], groups, min_rows=rows, why=why)
        if self.reference == "healthy":
            return self._diagnose_reference(X_arr, sections)
        return self._diagnose_sections(X_arr, sections)

    def _diagnose_sections(self, X: FloatArray, sections: Sections) -> Diagnosis:
        n = X.shape[0]
        p_lab = np.empty(n, dtype="<U8")
        p_conf = np.empty(n)
        p_clu = np.full(n, -2, dtype=np.int64)
        m = len(sections)
        s_lab = np.empty(m, dtype="<U8")
        s_conf = np.empty(m)
        s_share = np.full(m, np.nan)
        s_chaos = np.empty(m)
        descs = []
        rule: R.ChaosRule = self.chaos_rule_
        thr = float(self.section_fault_share_)
        s = float(self.sharpness)
        for k, sl in enumerate(sections.slices()):
            prep = self._prepare(X[sl])
            descs.append(prep.desc)
            pc = rule.probability(prep.desc)
            s_chaos[k] = pc
            if rule.is_chaotic(prep.desc):
                p_lab[sl] = "chaotic"
                p_conf[sl] = pc
                s_lab[k] = "chaotic"
                s_conf[k] = pc
                continue
            res = self._phase_result(prep, self.eps_, self.noise_eps_)
            faults = res.fault[prep.avg.phase]
            p_lab[sl] = np.where(faults, "fault", "periodic")
            p_conf[sl] = (1.0 - pc) * res.confidence[prep.avg.phase]
            p_clu[sl] = res.cluster[prep.avg.phase]
            share = float(np.mean(faults))
            s_share[k] = share
            q = float(_sigmoid(np.array(s * (math.log(share + 1e-12) - math.log(thr)))))
            # a torus whose strobe map differs by tooth is faulty whatever its share
            crack = (
                self._torus_map_confidence(prep.avg.points)
                if res.torus and self.torus_map and share < thr
                else None
            )
            if crack is not None:
                s_lab[k], s_conf[k] = "faulty", (1.0 - pc) * max(crack, 0.5)
            elif share >= thr:
                s_lab[k], s_conf[k] = "faulty", (1.0 - pc) * max(q, 0.5)
            else:
                s_lab[k], s_conf[k] = "healthy", (1.0 - pc) * max(1.0 - q, 0.5)
        return Diagnosis(
            p_lab, p_conf, p_clu, sections.ids, s_lab, s_conf, s_share, s_chaos, tuple(descs)
        )

    def _diagnose_reference(self, X: FloatArray, sections: Sections) -> Diagnosis:
        scaler = GlobalScale(self.scale_centre_, self.scale_scale_)
        faults, conf = self._reference_predict(scaler(X))
        p_lab = np.where(faults, "fault", "periodic").astype("<U8")
        m = len(sections)
        s_lab = np.empty(m, dtype="<U8")
        s_conf = np.empty(m)
        s_share = np.empty(m)
        thr = float(self.section_fault_share_)
        s = float(self.sharpness)
        p0 = self._window_false_alarm()
        for k, sl in enumerate(sections.slices()):
            share = float(np.mean(faults[sl]))
            s_share[k] = share
            q = float(_sigmoid(np.array(s * (math.log(share + 1e-12) - math.log(thr)))))
            chance = self.section_fault_share is None and not _beyond_chance(
                int(np.sum(faults[sl])), int(faults[sl].size), p0
            )
            if share >= thr and not chance:
                s_lab[k], s_conf[k] = "faulty", max(q, 0.5)
            else:
                s_lab[k], s_conf[k] = "healthy", max(1.0 - q, 0.5)
        return Diagnosis(
            p_lab,
            conf,
            np.full(X.shape[0], -2, dtype=np.int64),
            sections.ids,
            s_lab,
            s_conf,
            s_share,
            np.zeros(m),
            None,
        )

    def _window_false_alarm(self) -> float:
        """Per-window false-alarm rate a healthy recording is judged against (reference mode).

        The larger of the target and the leave-one-group-out estimate of the fit.
        """
        fa = float(getattr(self, "reference_cv_false_alarm_", float("nan")))
        target = float(self.false_alarm_rate)
        return max(target, fa) if np.isfinite(fa) else target

    def predict(self, X: ArrayLike, groups: ArrayLike | None = None) -> NDArray[np.str_]:
        """Per-point labels ``periodic`` / ``fault`` / ``chaotic``."""
        return self.diagnose(X, groups).point_labels

    def predict_sections(
        self, X: ArrayLike, groups: ArrayLike | None = None
    ) -> tuple[NDArray[np.generic], NDArray[np.str_], FloatArray]:
        """Per-section ``(ids, labels, confidence)``; labels healthy / faulty / chaotic."""
        d = self.diagnose(X, groups)
        return d.section_ids, d.section_labels, d.section_confidence

    def score(self, X: ArrayLike, y: ArrayLike, groups: ArrayLike | None = None) -> float:
        """Macro F1 of the per-point labels against ``y`` (the labels present in either)."""
        from sklearn.metrics import f1_score

        pred = self.predict(X, groups)
        truth = check_labels(y, pred.shape[0])
        present = [lab for lab in POINT_LABELS if np.any(truth == lab) or np.any(pred == lab)]
        return float(f1_score(truth, pred, average="macro", labels=present, zero_division=0.0))

    # -- state for model files -------------------------------------------------------------------
    def fitted_state(self) -> tuple[dict[str, Any], dict[str, FloatArray]]:
        """The fitted attributes as JSON-able scalars and plain arrays (for model files)."""
        check_is_fitted(self, "section_fault_share_")
        rule: R.ChaosRule = self.chaos_rule_
        scalars: dict[str, Any] = {
            "n_features_in_": int(self.n_features_in_),
            "scaling_": self.scaling_,
            "rate_": float(self.rate_),
            "noise_eps_": float(self.noise_eps_),
            "relaxation_noise_limit_": float(self.relaxation_noise_limit_),
            "relaxation_training_sections_": int(self.relaxation_training_sections_),
            "section_fault_share_": float(self.section_fault_share_),
            "chaos_rule_": {
                "recurrence_threshold": rule.recurrence_threshold,
                "determinism_threshold": rule.determinism_threshold,
                "divergence_threshold": rule.divergence_threshold,
                "sharpness": rule.sharpness,
            },
            "chaos_rule_training_balanced_accuracy_": float(
                self.chaos_rule_training_balanced_accuracy_
            ),
            "fit_notes_": list(self.fit_notes_),
            "n_training_sections_": int(self.n_training_sections_),
            "eps_search_": None if self.eps_search_ is None else self.eps_search_.as_dict(),
            "noise_eps_search_": (
                None if self.noise_eps_search_ is None else self.noise_eps_search_.as_dict()
            ),
        }
        arrays: dict[str, FloatArray] = {}
        if self.reference == "healthy":
            arrays["scale_centre_"] = np.asarray(self.scale_centre_)
            arrays["scale_scale_"] = np.asarray(self.scale_scale_)
            scalars["reference_cv_false_alarm_"] = float(self.reference_cv_false_alarm_)
        self._specific_state(scalars, arrays)
        return scalars, arrays

    def _specific_state(self, scalars: dict[str, Any], arrays: dict[str, FloatArray]) -> None:
        raise TypeError("use DBSCANDiagnoser or HDBSCANDiagnoser")  # pragma: no cover

    def _restore_specific(self, scalars: dict[str, Any], arrays: dict[str, FloatArray]) -> None:
        raise TypeError("use DBSCANDiagnoser or HDBSCANDiagnoser")  # pragma: no cover

    def restore_state(self, scalars: dict[str, Any], arrays: dict[str, FloatArray]) -> Any:
        """Set the fitted attributes from :meth:`fitted_state` output; returns self."""
        self._common_checks()
        self._specific_checks()
        self.n_features_in_ = int(scalars["n_features_in_"])
        self.scaling_ = str(scalars["scaling_"])
        self.rate_ = _fitted_number(scalars, "rate_", 0.0, math.inf, lo_open=True)
        self.noise_eps_ = (
            float("nan")  # no noise radius in reference mode
            if self.reference == "healthy"
            else _fitted_number(scalars, "noise_eps_", 0.0, math.inf, lo_open=True)
        )
        self.section_fault_share_ = _fitted_number(scalars, "section_fault_share_", 0.0, 1.0)
        if self.relaxation_centre:
            self.relaxation_noise_limit_ = _fitted_number(
                scalars, "relaxation_noise_limit_", 0.0, math.inf
            )
            self.relaxation_training_sections_ = int(
                _fitted_number(scalars, "relaxation_training_sections_", 0.0, math.inf)
            )
        else:  # also files written before the option
            self.relaxation_noise_limit_ = 0.0
            self.relaxation_training_sections_ = 0
        cr = scalars["chaos_rule_"]
        self.chaos_rule_ = R.ChaosRule(
            _fitted_number(cr, "recurrence_threshold", -math.inf, math.inf),
            _fitted_number(cr, "determinism_threshold", -math.inf, math.inf),
            _fitted_number(cr, "divergence_threshold", -math.inf, math.inf),
            _fitted_number(cr, "sharpness", 0.0, math.inf, lo_open=True),
        )
        self.chaos_rule_training_balanced_accuracy_ = float(
            scalars["chaos_rule_training_balanced_accuracy_"]
        )
        self.fit_notes_ = tuple(scalars["fit_notes_"])
        self.n_training_sections_ = int(scalars["n_training_sections_"])
        self.eps_search_ = _search_from(scalars.get("eps_search_"))
        self.noise_eps_search_ = _search_from(scalars.get("noise_eps_search_"))
        if self.reference == "healthy":
            self.scale_centre_ = np.asarray(arrays["scale_centre_"], dtype=np.float64)
            self.scale_scale_ = np.asarray(arrays["scale_scale_"], dtype=np.float64)
            fa = float(scalars["reference_cv_false_alarm_"])  # nan: one recording, no CV
            self.reference_cv_false_alarm_ = (
                fa if math.isnan(fa) else _fitted_number(scalars, "reference_cv_false_alarm_", 0, 1)
            )
        self._restore_specific(scalars, arrays)
        return self


SECTION_CHANCE_LEVEL = 0.01
"""Reference mode: a recording is faulty only if its count of fault windows has a binomial
tail probability ≤ this under the healthy per-window false-alarm rate."""


def _beyond_chance(n_fault: int, n_windows: int, false_alarm: float) -> bool:
    """Whether ``n_fault`` fault windows of ``n_windows`` are unlikely from false alarms alone.

    ``P(X ≥ n_fault) ≤`` :data:`SECTION_CHANCE_LEVEL` for X ~ Binomial(n_windows, false_alarm):
    with a 1 % per-window false-alarm rate one fault window in ten is chance (P = 0.096), two
    are not (P = 0.0043).
    """
    if n_fault == 0:
        return False
    from scipy.stats import binom

    p = min(max(float(false_alarm), 0.0), 1.0)
    return bool(binom.sf(n_fault - 1, n_windows, p) <= SECTION_CHANCE_LEVEL)


def _search_from(d: dict[str, Any] | None) -> EpsSearch | None:
    if d is None:
        return None
    return EpsSearch(
        str(d["name"]),
        float(d["knee"]),
        tuple(float(v) for v in d["candidates"]),
        tuple(float(v) for v in d["criterion"]),
        tuple(float(v) for v in d["false_alarm"]),
        float(d["chosen"]),
        str(d["criterion_name"]),
        tuple(str(v) for v in d.get("notes", [])),
    )


def _glosh_threshold(scores: FloatArray, alpha: float) -> tuple[float, float]:
    """(threshold, false-alarm share): the smallest GLOSH score threshold (or 1) whose share of
    ``scores`` above it is ≤ ``alpha``, else the one of least share; NaN scores count as 1."""
    sc = np.nan_to_num(scores, nan=1.0)
    candidates = np.unique(np.concatenate((sc, [1.0])))
    fas = np.array([np.mean(sc > g) for g in candidates])
    ok = np.flatnonzero(fas <= alpha)
    k = int(ok[0]) if ok.size else int(np.argmin(fas))
    return float(candidates[k]), float(fas[k])


def _logo_folds(groups: NDArray[np.generic], max_folds: int = 10) -> list[NDArray[np.bool_]]:
    """Held-out masks: one per group (at most ``max_folds``, groups pooled round-robin in the
    sorted order of their ids, so the folds do not depend on the order of the rows)."""
    uniq = sorted(set(groups.tolist()), key=lambda g: (type(g).__name__, g))
    if len(uniq) < 2:
        return []
    n_folds = min(len(uniq), max_folds)
    fold_of = {g: k % n_folds for k, g in enumerate(uniq)}
    f = np.array([fold_of[g] for g in groups.tolist()])
    return [f == k for k in range(n_folds)]


class DBSCANDiagnoser(_BaseDiagnoser):
    """DBSCAN-based diagnoser (the seed paper's method, MinPts = 5, Eps tuned on training data).

    Parameters
    ----------
    min_samples : int
        MinPts, counting the point itself (scikit-learn convention), ≥ 2.
    eps : float, optional
        Neighbourhood radius [normalised units]; None: tuned (module docstring).
    noise_eps : float, optional
        Radius per unit of a section's averaged-point noise (section mode); None: tuned.
    reference : {"section", "healthy"}
        Judge each section on its own, or against the healthy training density.
    scaling : {"auto", "phase-plane", "section-robust", "global-robust", "none"}
        Normalisation (:mod:`gearfault.diagnosis.scaling`); ``auto``: phase-plane for two
        section coordinates, section-robust for more, global-robust in reference mode.
    strobes_per_revolution : int, optional
        z₁, mesh strobes per pinion revolution (21 for the paper's pinion); None for sections
        without tooth structure and for window features.
    max_revolution_lag : int
        Largest recurrence lag M [revolutions].
    embedding : int
        Delay-embedding dimension of the determinism test.
    false_alarm_rate : float
        Largest share of healthy training points allowed to come out as fault, in [0, 0.5].
    attractor_share : float
        Clusters at least this share of the largest one belong to the attractor, in (0, 1]
        (finite attractors; on a torus every cluster is an arc of the attractor).
    section_fault_share : float, optional
        Fault-point share making a regular section faulty; None: tuned (default 0.02, the
        dataset's run rule).
    chaos_recurrence, chaos_determinism, chaos_divergence : float, optional
        Thresholds of the chaos rule (:mod:`gearfault.diagnosis.rules`); None: tuned on
        chaotic training sections (defaults 0.3, 0.6, 0.35 without them).
    min_eps : float
        Smallest radius searched [normalised units] (1e-3: the period tolerance of the motion
        module; in phase-plane units ≈ 0.44 of the labels' fault floor).
    eps_factors : (float, float)
        The Eps grid spans knee × [low, high] geometrically.
    n_eps : int
        Candidates in the grid.
    metric : {"euclidean", "chebyshev"}
        Distance of the clustering and of the radius tests.
    use_labels : bool
        Tune on the labels passed as ``y`` (True) or ignore ``y`` (False: healthy-only
        training).
    sharpness : float
        Slope of the logistic confidences.
    crack_arc : bool
        Section mode: in a tooth-locked section averaged over one revolution, keep only the
        fault phases of the one contiguous arc that holds the farthest phase (a crack
        perturbs a revolution once; :func:`crack_arc_phases`).  False: every phase beyond the
        radius is a fault (model files written before this option behave so).
    relaxation_centre : bool
        Section mode: in a tooth-locked section averaged over one revolution, measure the
        phases from the healthy orbit's state estimated from the relaxation after the crack
        (:func:`gearfault.diagnosis.rules.relaxation_centre`) instead of from the attractor
        cluster's centre, when the farthest phase lies ≥ ``RELAXATION_MIN_KICK`` radii from it
        and the averaged-point noise is within the range of the training sections it was
        used on (``relaxation_noise_limit_``).  False: the cluster centre, as model files
        written before this option.
    revolution_profile : bool
        Section mode: a tooth-locked section averaged over P ≥ 2 revolutions is judged healthy
        (every phase on the attractor) when its one-revolution profile shows no tooth, i.e. is
        not tooth-locked itself (:func:`gearfault.diagnosis.rules.revolution_profile_locked`):
        a crack repeats every revolution, a healthy long-period motion need not.  False: such
        a section's phases are judged as they are, as model files written before this option.
    subperiod_significance : float
        Section mode, in (0, 0.5]: significance of the sub-period test that calls a
        tooth-locked section a healthy period-k motion
        (:func:`gearfault.diagnosis.rules.symmetric_subperiod`); a sub-period is accepted
        when the residual about its residue classes is not significant at this level (or
        every phase lies within ``eps`` of its class mean).
        The test clears a crack, so a larger level finds more cracks hidden in noisy period-k
        motions and refuses more healthy ones: measured over 25 fresh draws of each held-out
        recipe, 0.05 instead of the default 10⁻³ (the tooth-lock test's level, which model
        files written before this option used) finds 51.4 % instead of 49.3 % of the
        q ≥ 1 mm cracks at 25–35 dB and raises the false alarms there from 1.6 % to 2.05 %.
    torus_map : bool
        Section mode: a quasi-periodic torus (a section whose phase means are no states) is
        faulty, whatever its fault-point share, when its strobe-to-strobe map differs by tooth
        (:func:`gearfault.diagnosis.rules.torus_map_statistic` above
        ``rules.TORUS_MAP_THRESHOLD``): a crack changes the map once per revolution, and a
        torus shows no tooth lock.  Its points keep the labels of the torus's arcs (the test
        does not say which points lie off the healthy torus).  Measured on 50 newly drawn
        sets of the training recipe, it finds 23 of the 79 cracked q ≥ 1 mm tori the HDBSCAN
        model otherwise calls healthy and calls 2 of 265 healthy tori faulty.  False:
        tori are judged by their arcs only, as model files written before this option.
    """

    def __init__(
        self,
        *,
        min_samples: int = 5,
        eps: float | None = None,
        noise_eps: float | None = None,
        reference: str = "section",
        scaling: str = "auto",
        strobes_per_revolution: int | None = None,
        max_revolution_lag: int = 8,
        embedding: int = 3,
        false_alarm_rate: float = 0.01,
        attractor_share: float = 0.5,
        section_fault_share: float | None = None,
        chaos_recurrence: float | None = None,
        chaos_determinism: float | None = None,
        chaos_divergence: float | None = None,
        min_eps: float = 1e-3,
        eps_factors: tuple[float, float] = (1 / 32, 8.0),
        n_eps: int = 25,
        metric: str = "euclidean",
        use_labels: bool = True,
        sharpness: float = 6.0,
        crack_arc: bool = True,
        relaxation_centre: bool = True,
        revolution_profile: bool = True,
        subperiod_significance: float = R.SUBPERIOD_SIGNIFICANCE,
        torus_map: bool = True,
    ) -> None:
        self.min_samples = min_samples
        self.eps = eps
        self.noise_eps = noise_eps
        self.reference = reference
        self.scaling = scaling
        self.strobes_per_revolution = strobes_per_revolution
        self.max_revolution_lag = max_revolution_lag
        self.embedding = embedding
        self.false_alarm_rate = false_alarm_rate
        self.attractor_share = attractor_share
        self.section_fault_share = section_fault_share
        self.chaos_recurrence = chaos_recurrence
        self.chaos_determinism = chaos_determinism
        self.chaos_divergence = chaos_divergence
        self.min_eps = min_eps
        self.eps_factors = eps_factors
        self.n_eps = n_eps
        self.metric = metric
        self.use_labels = use_labels
        self.sharpness = sharpness
        self.crack_arc = crack_arc
        self.relaxation_centre = relaxation_centre
        self.revolution_profile = revolution_profile
        self.subperiod_significance = subperiod_significance
        self.torus_map = torus_map

    def _specific_checks(self) -> None:
        return None

    def _cluster_phases(self, points: FloatArray, radius: float, finite: bool) -> _PhaseResult:
        from scipy.spatial.distance import cdist

        dist = cdist(points, points, metric=self.metric)
        labels, core = dbscan_precomputed(dist, radius, int(self.min_samples))
        return _period_set_decision(
            points,
            labels,
            core,
            radius,
            float(self.attractor_share),
            self.metric,
            float(self.sharpness),
            finite,
        )

    def _fit_reference_density(
        self, z: FloatArray, groups: NDArray[np.generic], fault_z: FloatArray | None
    ) -> dict[str, Any]:
        from scipy.spatial import cKDTree
        from sklearn.cluster import DBSCAN

        ms = int(self.min_samples)
        pnorm = np.inf if self.metric == "chebyshev" else 2
        folds = _logo_folds(groups)
        kd = k_distances(z, ms, self.metric)
        centre = knee(kd)
        cands = (
            np.array([float(self.eps)])
            if self.eps is not None
            else eps_candidates(centre, self.eps_factors, self.n_eps, floor=1e-9)
        )
        fold_data = []
        for held in folds:
            train = z[~held]
            k = min(ms, train.shape[0])
            dist, _ = cKDTree(train).query(train, k=k, p=pnorm)
            fold_data.append((train, np.asarray(dist).reshape(train.shape[0], -1)[:, -1], z[held]))

        def cv_false_alarm(eps: float) -> float:
            if not fold_data:  # one group: in-sample DBSCAN noise share (no core within eps)
                cores = z[kd_self <= eps]
                return float(np.mean(_nearest(z, cores, self.metric) > eps))
            flagged, total = 0, 0
            for train, kdist, held in fold_data:
                cores = train[kdist <= eps]
                d = _nearest(held, cores, self.metric)
                flagged += int(np.sum(d > eps))
                total += held.shape[0]
            return flagged / total

        def detection(eps: float) -> float:
            if fault_z is None:
                return 0.0
            cores = z[kd_self <= eps]
            return float(np.mean(_nearest(fault_z, cores, self.metric) > eps))

        k_all = min(ms, z.shape[0])
        dist_all, _ = cKDTree(z).query(z, k=k_all, p=pnorm)
        kd_self = np.asarray(dist_all).reshape(z.shape[0], -1)[:, -1]
        alpha = float(self.false_alarm_rate)
        if self.eps is not None:
            eps = float(self.eps)
            fas = [cv_false_alarm(eps)]
            crit = fas
            name = "given"
        elif fault_z is not None:
            eps, crit, fas = select_best(
                cands,
                lambda e: (0.5 * (1 - cv_false_alarm(e) + detection(e)), cv_false_alarm(e)),
                alpha,
            )
            name = "training balanced accuracy (CV false alarms, fault detection)"
        else:
            eps, fas = select_smallest(cands, cv_false_alarm, alpha)
            crit = fas
            name = "leave-one-group-out false-alarm share (smallest radius meeting target)"
        db = DBSCAN(eps=eps, min_samples=ms, metric=self.metric).fit(z)
        self.eps_ = eps
        self.core_samples_ = z[db.core_sample_indices_]
        if self.core_samples_.shape[0] == 0:
            raise ValueError(
                f"DBSCAN found no core sample among {z.shape[0]} healthy training points at "
                f"eps = {eps:.3g}; give more healthy points or a larger eps"
            )
        fa_chosen = cv_false_alarm(eps)
        search = EpsSearch(
            "eps",
            centre,
            tuple(cands),
            tuple(crit),
            tuple(v if v == v else float("nan") for v in fas),
            eps,
            name,
        )
        return {"cv_false_alarm": fa_chosen, "search": search}

    def _reference_predict(self, z: FloatArray) -> tuple[NDArray[np.bool_], FloatArray]:
        d = _nearest(z, self.core_samples_, self.metric)
        ratio = np.maximum(d, 1e-300) / self.eps_
        fault_conf = _sigmoid(float(self.sharpness) * np.log(ratio))
        faults = d > self.eps_
        conf = np.where(faults, np.maximum(fault_conf, 0.5), 1.0 - np.minimum(fault_conf, 0.5))
        return faults, conf

    def _specific_state(self, scalars: dict[str, Any], arrays: dict[str, FloatArray]) -> None:
        scalars["eps_"] = float(self.eps_)
        if self.reference == "healthy":
            arrays["core_samples_"] = np.asarray(self.core_samples_)

    def _restore_specific(self, scalars: dict[str, Any], arrays: dict[str, FloatArray]) -> None:
        self.eps_ = _fitted_number(scalars, "eps_", 0.0, math.inf, lo_open=True)
        if self.reference == "healthy":
            self.core_samples_ = np.asarray(arrays["core_samples_"], dtype=np.float64)


def _reference_scores(
    clusterer: Any, points: FloatArray
) -> tuple[NDArray[np.int64], FloatArray, FloatArray]:
    """Cluster label, membership strength and GLOSH outlier score of new points.

    The hdbscan library's ``approximate_predict`` / ``approximate_predict_scores`` when the
    condensed tree holds a cluster below the root.  When the root is the only cluster (one
    density, the usual case for a few dozen healthy windows) the library predicts every new
    point as noise with score 1 whatever its position; then the same quantities are computed
    here with the library's own definitions: the nearest neighbour in mutual reachability
    ``d_mr = max(core(x), core(j), d(x, j))`` among the ``2 min_samples`` nearest training
    points (``core(x)`` = distance to the ``min_samples + 1``-th of them, as the library's
    prediction does), ``λ = 1 / d_mr``, score ``(λ_max − λ) / λ_max`` and strength
    ``min(λ / λ_max, 1)`` with ``λ_max`` the largest λ of the root's condensed tree.

    Parameters
    ----------
    clusterer : hdbscan.HDBSCAN
        Fitted with ``prediction_data=True``.
    points : ndarray, shape (n, n_coords)
        New points, in the units of the fit.

    Returns
    -------
    labels : ndarray of int
        Cluster id (0 for the root-only case), −1 for noise.
    strength : ndarray
        Membership strength in [0, 1].
    scores : ndarray
        GLOSH outlier score in [0, 1] (NaN replaced by 1: an unplaceable point is an outlier).
    """
    import hdbscan

    data = clusterer.prediction_data_
    if data.cluster_tree.shape[0] > 0:
        lab, strength = hdbscan.approximate_predict(clusterer, points)
        scores = np.asarray(hdbscan.approximate_predict_scores(clusterer, points), dtype=float)
        return (
            np.asarray(lab, dtype=np.int64),
            np.asarray(strength, dtype=np.float64),
            np.nan_to_num(scores, nan=1.0),
        )
    n_train = int(data.raw_data.shape[0])
    min_samples = int(clusterer.min_samples or clusterer.min_cluster_size)
    k = min(2 * min_samples, n_train)
    dist, idx = data.tree.query(np.asarray(points, dtype=np.float64), k=k)
    dist = np.asarray(dist, dtype=np.float64).reshape(len(points), k)
    idx = np.asarray(idx).reshape(len(points), k)
    own_core = dist[:, min(min_samples, k - 1)][:, None]
    reach = np.maximum(np.maximum(np.asarray(data.core_distances)[idx], own_core), dist)
    best = reach.min(axis=1)
    lam = np.where(best > 0.0, 1.0 / np.where(best > 0.0, best, 1.0), np.inf)
    tree = clusterer.condensed_tree_._raw_tree
    lam_max = float(np.max(tree["lambda_val"])) if tree.shape[0] else 0.0
    if not (lam_max > 0.0 and np.isfinite(lam_max)):
        zeros = np.zeros(len(points))
        return np.zeros(len(points), dtype=np.int64), np.ones(len(points)), zeros
    scores = np.clip((lam_max - lam) / lam_max, 0.0, 1.0)
    strength = np.clip(lam / lam_max, 0.0, 1.0)
    return np.zeros(len(points), dtype=np.int64), strength, scores


class HDBSCANDiagnoser(_BaseDiagnoser):
    """HDBSCAN-based diagnoser (``hdbscan`` library: GLOSH outlier scores, approximate_predict).

    Parameters are those of :class:`DBSCANDiagnoser` (``eps``/``noise_eps`` are the state
    tolerance here: HDBSCAN has no density radius; it is also HDBSCAN's
    ``cluster_selection_epsilon`` in section mode, so that clusters finer than the tolerance
    are merged), plus:

    min_cluster_size : int
        HDBSCAN's smallest cluster (default 5, the paper's MinPts), ≥ 2.
    glosh_quantile : float
        Section mode: a phase whose GLOSH outlier score exceeds this quantile of the scores
        of the healthy training sections is an outlier candidate, in (0, 1].  Reference
        mode: the GLOSH threshold is the smallest one whose leave-one-group-out false-alarm
        share is ≤ ``false_alarm_rate``.

    ``min_samples`` counts the point itself (as DBSCAN's); ``min_samples − 1`` goes to the
    library, whose convention excludes it.
    """

    def __init__(
        self,
        *,
        min_samples: int = 5,
        min_cluster_size: int = 5,
        eps: float | None = None,
        noise_eps: float | None = None,
        reference: str = "section",
        scaling: str = "auto",
        strobes_per_revolution: int | None = None,
        max_revolution_lag: int = 8,
        embedding: int = 3,
        false_alarm_rate: float = 0.01,
        attractor_share: float = 0.5,
        section_fault_share: float | None = None,
        chaos_recurrence: float | None = None,
        chaos_determinism: float | None = None,
        chaos_divergence: float | None = None,
        min_eps: float = 1e-3,
        eps_factors: tuple[float, float] = (1 / 32, 8.0),
        n_eps: int = 25,
        glosh_quantile: float = 0.99,
        metric: str = "euclidean",
        use_labels: bool = True,
        sharpness: float = 6.0,
        crack_arc: bool = True,
        relaxation_centre: bool = True,
        revolution_profile: bool = True,
        subperiod_significance: float = R.SUBPERIOD_SIGNIFICANCE,
        torus_map: bool = True,
    ) -> None:
        self.min_samples = min_samples
        self.min_cluster_size = min_cluster_size
        self.eps = eps
        self.noise_eps = noise_eps
        self.reference = reference
        self.scaling = scaling
        self.strobes_per_revolution = strobes_per_revolution
        self.max_revolution_lag = max_revolution_lag
        self.embedding = embedding
        self.false_alarm_rate = false_alarm_rate
        self.attractor_share = attractor_share
        self.section_fault_share = section_fault_share
        self.chaos_recurrence = chaos_recurrence
        self.chaos_determinism = chaos_determinism
        self.chaos_divergence = chaos_divergence
        self.min_eps = min_eps
        self.eps_factors = eps_factors
        self.n_eps = n_eps
        self.glosh_quantile = glosh_quantile
        self.metric = metric
        self.use_labels = use_labels
        self.sharpness = sharpness
        self.crack_arc = crack_arc
        self.relaxation_centre = relaxation_centre
        self.revolution_profile = revolution_profile
        self.subperiod_significance = subperiod_significance
        self.torus_map = torus_map

    def _specific_checks(self) -> None:
        _check_count("min_cluster_size", self.min_cluster_size, 2, 100000)
        _check_number("glosh_quantile", self.glosh_quantile, 0.0, 1.0, lo_open=True)

    def _library_min_samples(self) -> int:
        """hdbscan's min_samples (excludes the point itself): MinPts − 1."""
        return max(int(self.min_samples) - 1, 1)

    def _hdbscan(self, prediction_data: bool, selection_epsilon: float = 0.0) -> Any:
        import hdbscan

        return hdbscan.HDBSCAN(
            min_cluster_size=int(self.min_cluster_size),
            min_samples=self._library_min_samples(),
            cluster_selection_epsilon=float(selection_epsilon),
            metric=self.metric,
            allow_single_cluster=True,
            prediction_data=prediction_data,
            core_dist_n_jobs=1,
        )

    def _reference_clusterer(self, z: FloatArray) -> Any:
        """HDBSCAN with prediction data on healthy reference points.

        When the hierarchy selects no cluster at all (a few dozen windows can all end up as
        noise), the root is taken as the one cluster (``min_cluster_size`` = all points):
        the healthy reference is, by definition, one density.  The library cannot predict
        with a root-only tree; :func:`_reference_scores` then does it.
        """
        hd = self._hdbscan(True).fit(z)
        if np.all(np.asarray(hd.labels_) < 0):
            import hdbscan

            hd = hdbscan.HDBSCAN(
                min_cluster_size=int(z.shape[0]),
                min_samples=self._library_min_samples(),
                metric=self.metric,
                allow_single_cluster=True,
                prediction_data=True,
                core_dist_n_jobs=1,
            ).fit(z)
        return hd

    def _cluster_phases(self, points: FloatArray, radius: float, finite: bool) -> _PhaseResult:
        n = points.shape[0]
        centre = np.median(points, axis=0)
        if (
            n < max(int(self.min_cluster_size), 2)
            or _distance(points, centre, self.metric).max() <= radius
        ):
            # everything within one tolerance of the median: one state
            return _PhaseResult(np.zeros(n, bool), np.ones(n), np.zeros(n, dtype=np.int64))
        hd = self._hdbscan(False, radius).fit(points)
        labels = hd.labels_.astype(np.int64)
        scores = np.nan_to_num(np.asarray(hd.outlier_scores_, dtype=np.float64), nan=0.0)
        threshold = float(getattr(self, "glosh_threshold_", 1.0))
        return _period_set_decision(
            points,
            labels,
            scores <= threshold,
            radius,
            float(self.attractor_share),
            self.metric,
            float(self.sharpness),
            finite,
        )

    def _fit_sections(
        self, X: FloatArray, labels: NDArray[np.str_] | None, sections: Sections
    ) -> None:
        self.glosh_threshold_ = 1.0  # no GLOSH filter while the radii are searched
        super()._fit_sections(X, labels, sections)

    def _after_radius(self, preps: list[_Prepared], healthy: NDArray[np.bool_]) -> None:
        """GLOSH threshold: the ``glosh_quantile`` of the healthy training sections' scores."""
        scores = []
        for prep, h in zip(preps, healthy, strict=True):
            if not h or prep.desc.fixed_point:
                continue
            pts = prep.avg.points
            radius = self._radius(prep, self.eps_, self.noise_eps_)
            if pts.shape[0] < self.min_cluster_size:
                continue
            spread = float(np.max(np.linalg.norm(pts - np.median(pts, axis=0), axis=1)))
            if spread <= radius:
                continue
            hd = self._hdbscan(False, radius).fit(pts)
            scores.append(np.nan_to_num(np.asarray(hd.outlier_scores_), nan=0.0))
        if scores:
            self.glosh_threshold_ = float(np.quantile(np.concatenate(scores), self.glosh_quantile))

    def _fit_reference_density(
        self, z: FloatArray, groups: NDArray[np.generic], fault_z: FloatArray | None
    ) -> dict[str, Any]:
        if z.shape[0] < self.min_cluster_size:
            raise ValueError(
                f"HDBSCAN needs at least min_cluster_size = {self.min_cluster_size} healthy "
                f"training points, got {z.shape[0]}"
            )
        folds = _logo_folds(groups)
        held_scores = []
        for held in folds:
            train = z[~held]
            if train.shape[0] < self.min_cluster_size:
                continue
            hd = self._reference_clusterer(train)
            _, _, score = _reference_scores(hd, z[held])
            held_scores.append(score)
        self.clusterer_ = self._reference_clusterer(z)
        if held_scores:
            scores = np.concatenate(held_scores)
        else:
            # one group (or too few points to leave one out): the in-sample GLOSH scores, the
            # same rule — a threshold of 1 would be one no score can exceed
            _, _, scores = _reference_scores(self.clusterer_, z)
        threshold, share = _glosh_threshold(scores, float(self.false_alarm_rate))
        cv_fa = share if held_scores else float("nan")
        self.glosh_threshold_ = threshold
        self.reference_points_ = z.copy()
        self.reference_labels_ = np.asarray(self.clusterer_.labels_, dtype=np.int64)
        self.eps_ = float("nan")
        return {"cv_false_alarm": cv_fa, "search": None}

    def _reference_predict(self, z: FloatArray) -> tuple[NDArray[np.bool_], FloatArray]:
        _, strength, scores = _reference_scores(self.clusterer_, z)
        g = self.glosh_threshold_
        faults = scores > g
        over = np.clip((scores - g) / max(1.0 - g, 1e-9), 0.0, 1.0)
        under = np.clip((g - scores) / max(g, 1e-9), 0.0, 1.0)
        conf = np.where(faults, 0.5 + 0.5 * over, 0.5 + 0.5 * np.maximum(under, strength))
        return faults, conf

    def _specific_state(self, scalars: dict[str, Any], arrays: dict[str, FloatArray]) -> None:
        scalars["eps_"] = float(self.eps_)
        scalars["glosh_threshold_"] = float(self.glosh_threshold_)
        if self.reference == "healthy":
            arrays["reference_points_"] = np.asarray(self.reference_points_)
            arrays["reference_labels_"] = np.asarray(self.reference_labels_, dtype=np.float64)

    def _restore_specific(self, scalars: dict[str, Any], arrays: dict[str, FloatArray]) -> None:
        self.eps_ = (
            float("nan")  # the GLOSH threshold decides in reference mode
            if self.reference == "healthy"
            else _fitted_number(scalars, "eps_", 0.0, math.inf, lo_open=True)
        )
        self.glosh_threshold_ = _fitted_number(scalars, "glosh_threshold_", 0.0, 1.0)
        if self.reference == "healthy":
            self.reference_points_ = np.asarray(arrays["reference_points_"], dtype=np.float64)
            self.clusterer_ = self._reference_clusterer(self.reference_points_)
            stored = np.asarray(arrays["reference_labels_"]).astype(np.int64)
            self.reference_labels_ = np.asarray(self.clusterer_.labels_, dtype=np.int64)
            if not np.array_equal(stored, self.reference_labels_):
                raise ValueError(
                    "the HDBSCAN reference density could not be reproduced from the model file "
                    "(cluster labels differ from the stored ones: another hdbscan version?); "
                    "retrain the model"
                )
