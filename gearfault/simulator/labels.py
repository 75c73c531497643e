"""Ground-truth labels of simulated runs and section points (MODEL_NOTES §5), as pure functions.

Every section point gets one of three labels, every run one of three:

* **chaotic** (point and run): the run is not periodic and its largest Lyapunov exponent is
  clearly positive — above ``lyapunov_threshold`` per mesh period and ``lyapunov_sigma``
  standard errors above zero — or the 0–1 test's K exceeds ``k01_threshold``
  (``chaos_evidence`` chooses which evidence counts, see :func:`is_chaotic`; by default the
  exponent, and K only when the exponent is missing);
* **fault** (point): the run is regular and the point lies off the attractor of its *healthy
  twin* (the same operating point with no crack) by more than the twin's own spread;
* **periodic** (point): the point lies on the healthy twin's attractor.

A run is **faulty** when at least ``run_fault_fraction`` of its points are fault points,
**healthy** otherwise (a cracked run whose sections cannot be told from its twin's is healthy
by this evidence; its ``crack_depth`` still says it is cracked).

Distances are measured in coordinates divided by the twin's extent per coordinate (the
peak-to-peak of the twin's whole recorded trajectory, never zero for a forced run), with the
max-norm: a point is ``d`` away from the twin when its nearest twin point differs by ``d``
extents in the worst coordinate.  The twin's **spread** is the ``spread_quantile`` quantile of
the leave-one-out nearest-neighbour distances among the twin's own points (0 for a periodic
twin whose points repeat; the sampling gap along the curve of a quasi-periodic twin; the
typical gap of a chaotic cloud).  A point is a fault point when its distance exceeds
``max(spread_factor × spread, fault_floor)``; the floor (default 1e-3) equals the period
tolerance of :mod:`gearfault.simulator.motion`, the distance at which two strobes count as
different states at all.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from gearfault import assumptions as A

__all__ = [
    "CHAOS_EVIDENCE",
    "POINT_LABELS",
    "RUN_LABELS",
    "LabelThresholds",
    "PointLabels",
    "attractor_spread",
    "fault_threshold",
    "is_chaotic",
    "label_points",
    "nearest_distances",
    "normalise",
    "run_label",
]

POINT_LABELS: tuple[str, ...] = ("periodic", "fault", "chaotic")
RUN_LABELS: tuple[str, ...] = ("healthy", "faulty", "chaotic")
CHAOS_EVIDENCE: tuple[str, ...] = ("lyapunov", "zero-one", "either", "both")

FloatArray = NDArray[np.float64]


def _in_range(name: str, value: float, lo: float, hi: float, *, lo_open: bool = False) -> float:
    v = float(value)
    bad = not math.isfinite(v) or v > hi or v < lo or (lo_open and v == lo)
    if bad:
        left = "(" if lo_open else "["
        raise ValueError(f"{name} = {value!r} is out of range; allowed {left}{lo:g}, {hi:g}]")
    return v


@dataclass(frozen=True)
class LabelThresholds:
    """Thresholds of the labelling rule (recipe section ``[labels]``, written to the manifest).

    Defaults: :data:`gearfault.assumptions.LABEL_CHAOS_EVIDENCE` … ``LABEL_RUN_FAULT_FRACTION``
    (with their reasoning); the exponent and K thresholds are those of
    :func:`gearfault.simulator.motion.classify_motion`.

    Parameters
    ----------
    chaos_evidence : {"lyapunov", "zero-one", "either", "both"}
        Which evidence makes a non-periodic run chaotic: the exponent, the 0–1 test, either of
        them, or both.
    lyapunov_threshold : float
        Smallest exponent per mesh period λ·T_m that counts as positive [dimensionless].
    lyapunov_sigma : float
        The exponent must also exceed this many standard errors.
    k01_threshold : float
        0–1 test K above which the test says chaotic, in (0, 1).
    fault_floor : float
        Smallest fault distance, as a fraction of the twin's extent per coordinate, in (0, 1).
    spread_factor : float
        A fault point lies farther than this many twin spreads from the twin (≥ 1).
    spread_quantile : float
        Quantile of the twin's nearest-neighbour distances that defines its spread, in (0, 1].
    run_fault_fraction : float
        Fraction of fault points that makes a regular run faulty, in (0, 1].
    """

    chaos_evidence: str = A.LABEL_CHAOS_EVIDENCE.value
    lyapunov_threshold: float = 0.01
    lyapunov_sigma: float = 3.0
    k01_threshold: float = 0.5
    fault_floor: float = A.LABEL_FAULT_FLOOR.value
    spread_factor: float = A.LABEL_SPREAD_FACTOR.value
    spread_quantile: float = A.LABEL_SPREAD_QUANTILE.value
    run_fault_fraction: float = A.LABEL_RUN_FAULT_FRACTION.value

    def __post_init__(self) -> None:
        if self.chaos_evidence not in CHAOS_EVIDENCE:
            raise ValueError(
                f"chaos_evidence = {self.chaos_evidence!r} is not allowed; choose one of "
                f"{CHAOS_EVIDENCE}"
            )
        _in_range("lyapunov_threshold", self.lyapunov_threshold, 0.0, 10.0)
        _in_range("lyapunov_sigma", self.lyapunov_sigma, 0.0, 100.0)
        _in_range("k01_threshold", self.k01_threshold, 0.0, 1.0, lo_open=True)
        _in_range("fault_floor", self.fault_floor, 0.0, 1.0, lo_open=True)
        _in_range("spread_factor", self.spread_factor, 1.0, 1000.0)
        _in_range("spread_quantile", self.spread_quantile, 0.0, 1.0, lo_open=True)
        _in_range("run_fault_fraction", self.run_fault_fraction, 0.0, 1.0, lo_open=True)


def is_chaotic(
    periodic: bool,
    lyapunov_per_mesh_period: float,
    lyapunov_std_per_mesh_period: float,
    k01: float,
    thresholds: LabelThresholds,
) -> bool:
    """Whether a run is chaotic by the recipe's rule.

    Parameters
    ----------
    periodic : bool
        A period was detected at either strobe (a periodic run is never chaotic).
    lyapunov_per_mesh_period : float
        Largest Lyapunov exponent × mesh period [dimensionless]; ``nan`` when not computed.
    lyapunov_std_per_mesh_period : float
        Its standard error × mesh period [dimensionless].
    k01 : float
        0–1 test K [dimensionless]; ``nan`` when not computed.
    thresholds : LabelThresholds
        The rule.

    Returns
    -------
    bool
        With missing evidence (``nan``) that evidence says "not chaotic"; ``"both"`` then
        falls back to the evidence that is present.
    """
    if periodic:
        return False
    lam, err = float(lyapunov_per_mesh_period), float(lyapunov_std_per_mesh_period)
    has_lam = math.isfinite(lam)
    has_k = math.isfinite(float(k01))
    by_lyapunov = (
        has_lam
        and lam > thresholds.lyapunov_threshold
        and lam > thresholds.lyapunov_sigma * (err if math.isfinite(err) else math.inf)
    )
    by_k = has_k and float(k01) > thresholds.k01_threshold
    rule = thresholds.chaos_evidence
    if rule == "lyapunov":
        return bool(by_lyapunov if has_lam else by_k)
    if rule == "zero-one":
        return bool(by_k if has_k else by_lyapunov)
    if rule == "either":
        return bool(by_lyapunov or by_k)
    if has_lam and has_k:
        return bool(by_lyapunov and by_k)
    return bool(by_lyapunov or by_k)


def normalise(points: ArrayLike, scale: ArrayLike) -> FloatArray:
    """``points / scale`` per coordinate, checking shapes and a positive finite scale.

    Parameters
    ----------
    points : array_like, shape (n, d)
        Section points [coordinate units].
    scale : array_like, shape (d,)
        Extent per coordinate [coordinate units], > 0.
    """
    p = np.asarray(points, dtype=np.float64)
    s = np.asarray(scale, dtype=np.float64).reshape(-1)
    if p.ndim != 2 or p.shape[1] != s.size:
        raise ValueError(f"points must have shape (n, {s.size}) to match scale, got {p.shape}")
    if not np.all(np.isfinite(s)) or np.any(s <= 0):
        raise ValueError(f"scale = {s.tolist()} must be positive and finite per coordinate")
    out: FloatArray = p / s
    return out


def nearest_distances(points: ArrayLike, reference: ArrayLike) -> FloatArray:
    """Max-norm distance from every point to its nearest reference point.

    Parameters
    ----------
    points : array_like, shape (n, d)
        Query points (normalised coordinates) [dimensionless].
    reference : array_like, shape (m, d), m ≥ 1
        The reference set (normalised coordinates) [dimensionless].

    Returns
    -------
    ndarray, shape (n,)
        The distances [dimensionless].
    """
    from scipy.spatial import cKDTree

    p = np.asarray(points, dtype=np.float64)
    r = np.asarray(reference, dtype=np.float64)
    if r.ndim != 2 or r.shape[0] < 1:
        raise ValueError(f"reference must have shape (m >= 1, d), got {r.shape}")
    if p.ndim != 2 or p.shape[1] != r.shape[1]:
        raise ValueError(f"points must have shape (n, {r.shape[1]}), got {p.shape}")
    if p.shape[0] == 0:
        return np.zeros(0)
    dist, _ = cKDTree(r).query(p, k=1, p=np.inf)
    result: FloatArray = np.asarray(dist, dtype=np.float64)
    return result


def attractor_spread(reference: ArrayLike, quantile: float = 0.95) -> float:
    """The spread of a point set: a quantile of its leave-one-out nearest-neighbour distances.

    Parameters
    ----------
    reference : array_like, shape (m, d)
        The twin's points (normalised coordinates) [dimensionless].
    quantile : float
        In (0, 1].

    Returns
    -------
    float
        The spread [dimensionless]; 0 for fewer than two points or for points that all repeat
        (a periodic orbit).
    """
    from scipy.spatial import cKDTree

    r = np.asarray(reference, dtype=np.float64)
    q = _in_range("quantile", quantile, 0.0, 1.0, lo_open=True)
    if r.ndim != 2:
        raise ValueError(f"reference must have shape (m, d), got {r.shape}")
    if r.shape[0] < 2:
        return 0.0
    dist, _ = cKDTree(r).query(r, k=2, p=np.inf)
    return float(np.quantile(dist[:, 1], q))


def fault_threshold(spread: float, thresholds: LabelThresholds) -> float:
    """Distance beyond which a point is off the twin: ``max(factor × spread, floor)``
    [dimensionless; ``spread`` normalised likewise]."""
    return max(thresholds.spread_factor * float(spread), thresholds.fault_floor)


@dataclass(frozen=True)
class PointLabels:
    """Labels of one run's section points.

    Attributes
    ----------
    labels : ndarray of str, shape (n,)
        ``"periodic"``, ``"fault"`` or ``"chaotic"`` per point.
    distances : ndarray, shape (n,)
        Normalised max-norm distance of each point to the twin's attractor [dimensionless]
        (``nan`` for a chaotic run, where it is not used).
    spread : float
        The twin's spread (normalised) [dimensionless].
    threshold : float
        The fault distance threshold used (normalised) [dimensionless].
    """

    labels: NDArray[np.str_]
    distances: FloatArray
    spread: float
    threshold: float

    @property
    def fault_fraction(self) -> float:
        """Fraction of fault points (0 for no points)."""
        n = self.labels.size
        return float(np.count_nonzero(self.labels == "fault")) / n if n else 0.0


def label_points(
    points: ArrayLike,
    twin_points: ArrayLike,
    scale: ArrayLike,
    chaotic: bool,
    thresholds: LabelThresholds,
) -> PointLabels:
    """Label a run's section points against its healthy twin's attractor.

    Parameters
    ----------
    points : array_like, shape (n, d)
        The run's section points [coordinate units] (noise-free).
    twin_points : array_like, shape (m, d), m ≥ 1
        The healthy twin's attractor: its section points [coordinate units].
    scale : array_like, shape (d,)
        The twin's extent per coordinate [coordinate units] (> 0).
    chaotic : bool
        The run is chaotic (:func:`is_chaotic`): every point is chaotic.
    thresholds : LabelThresholds
        The rule.
    """
    p = normalise(points, scale)
    t = normalise(twin_points, scale)
    spread = attractor_spread(t, thresholds.spread_quantile)
    threshold = fault_threshold(spread, thresholds)
    if chaotic:
        labels = np.full(p.shape[0], "chaotic", dtype="<U8")
        return PointLabels(labels, np.full(p.shape[0], np.nan), spread, threshold)
    dist = nearest_distances(p, t)
    labels = np.where(dist > threshold, "fault", "periodic").astype("<U8")
    return PointLabels(labels, dist, spread, threshold)


def run_label(
    chaotic: bool, fault_fraction: float, thresholds: LabelThresholds
) -> Literal["healthy", "faulty", "chaotic"]:
    """``"chaotic"``; else ``"faulty"`` when ≥ ``run_fault_fraction`` of the points are fault
    points; else ``"healthy"``."""
    if chaotic:
        return "chaotic"
    if float(fault_fraction) >= thresholds.run_fault_fraction:
        return "faulty"
    return "healthy"
