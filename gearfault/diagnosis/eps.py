"""Choosing DBSCAN's neighbourhood radius Eps: the k-distance knee and a search around it.

Ester, Kriegel, Sander & Xu (1996) read Eps off the sorted *k-distance* plot (the distance of
every point to its k-th nearest neighbour, k = MinPts − 1 other points): noise points have large
k-distances, cluster points small ones, and the "knee" between the two regimes is the radius.
Here the knee is the point of the ascending k-distance curve farthest below the chord joining
its ends (both axes scaled to [0, 1]; the Kneedle construction of Satopää et al. 2011), and it is
only the centre of a geometric grid of candidates: the estimator then picks the candidate by a
criterion computed on training data only (see :mod:`gearfault.diagnosis.estimators`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from gearfault.params import check_int, check_range

__all__ = ["EpsSearch", "eps_candidates", "k_distances", "knee", "select_best", "select_smallest"]

FloatArray = NDArray[np.float64]


def k_distances(points: FloatArray, min_samples: int, metric: str = "euclidean") -> FloatArray:
    """Ascending distances [unit of ``points``] of every point to its (min_samples − 1)-th
    nearest other point.

    ``min_samples`` counts the point itself (scikit-learn's DBSCAN convention): a point is a
    core point at radius Eps exactly when its value here is ≤ Eps.  With fewer than
    ``min_samples`` points the farthest neighbour is used.  ``metric``: "euclidean" or
    "chebyshev" (max-norm).
    """
    from scipy.spatial import cKDTree

    p = np.asarray(points, dtype=np.float64)
    n = p.shape[0]
    mins = check_int("", "min_samples", min_samples, 1)
    if n < 2:
        return np.zeros(n)
    k = min(mins, n)
    dist, _ = cKDTree(p).query(p, k=k, p=np.inf if metric == "chebyshev" else 2)
    dist = np.asarray(dist).reshape(n, -1)
    out: FloatArray = np.sort(dist[:, -1])
    return out


def knee(values: FloatArray) -> float:
    """The knee of an ascending curve: its point farthest below the chord (Kneedle).

    Returns the curve's value there; 0 for an empty or flat curve of zeros, the value itself
    for a constant curve.
    """
    v = np.sort(np.asarray(values, dtype=np.float64).ravel())
    if v.size == 0:
        return 0.0
    lo, hi = float(v[0]), float(v[-1])
    if v.size < 3 or hi <= lo:
        return hi
    x = np.linspace(0.0, 1.0, v.size)
    y = (v - lo) / (hi - lo)
    return float(v[int(np.argmax(x - y))])


def eps_candidates(
    centre: float, factors: Sequence[float] = (0.125, 8.0), n: int = 17, floor: float = 0.0
) -> FloatArray:
    """Geometric grid ``centre × [factors[0] … factors[1]]`` (n values), each at least ``floor``.

    Parameters
    ----------
    centre : float
        The knee [distance units], ≥ 0; replaced by ``floor`` when smaller.
    factors : (float, float)
        Lowest and highest multiple of the centre, 0 < lo ≤ 1 ≤ hi.
    n : int
        Number of candidates (≥ 1).
    floor : float
        Smallest allowed radius [distance units], ≥ 0.
    """
    lo = check_range("", "eps_factors[0]", factors[0], 0.0, 1.0, lo_open=True)
    hi = check_range("", "eps_factors[1]", factors[1], 1.0, 1e6)
    count = check_int("", "n_eps", n, 1, 10000)
    base = max(float(centre), float(floor))
    if base <= 0:
        raise ValueError(
            "the k-distance knee is 0 and no positive floor was given: the training points "
            "coincide; pass eps explicitly"
        )
    grid = base * np.geomspace(lo, hi, count) if count > 1 else np.array([base])
    out: FloatArray = np.unique(np.maximum(grid, floor))
    return out


@dataclass(frozen=True)
class EpsSearch:
    """Record of a radius search (kept on the fitted estimator and in the model card).

    Attributes
    ----------
    name : str
        Which radius ("eps", "noise_eps", …).
    knee : float
        Centre of the grid [distance units].
    candidates : tuple of float
        The radii tried [distance units].
    criterion : tuple of float
        The criterion per candidate (its meaning in ``criterion_name``).
    false_alarm : tuple of float
        Training false-alarm share per candidate.
    chosen : float
        The selected radius [distance units].
    criterion_name : str
        What was optimised.
    """

    name: str
    knee: float
    candidates: tuple[float, ...]
    criterion: tuple[float, ...]
    false_alarm: tuple[float, ...]
    chosen: float
    criterion_name: str
    notes: tuple[str, ...] = field(default=())

    def as_dict(self) -> dict[str, object]:
        """Plain JSON-able dict."""
        return {
            "name": self.name,
            "knee": self.knee,
            "candidates": list(self.candidates),
            "criterion": list(self.criterion),
            "false_alarm": list(self.false_alarm),
            "chosen": self.chosen,
            "criterion_name": self.criterion_name,
            "notes": list(self.notes),
        }


def select_smallest(
    candidates: FloatArray, false_alarm: Callable[[float], float], target: float
) -> tuple[float, list[float]]:
    """The smallest candidate whose training false-alarm share is ≤ ``target`` + the floor.

    The floor is the smallest false-alarm share any candidate reaches (training sections
    labelled healthy that no radius clears — e.g. a crack too small for the labels' fault
    threshold but tooth-locked all the same); the criterion is then "at most ``target`` more
    false alarms than unavoidable", which does not jump to a huge radius when the labels
    themselves carry a few such sections.  Returns the choice and the false-alarm share of
    every candidate.
    """
    fas = [float(false_alarm(float(eps))) for eps in candidates]
    arr = np.array(fas)
    ok = np.flatnonzero(arr <= float(arr.min()) + target + 1e-12)
    return float(candidates[int(ok[0])]), fas


def select_best(
    candidates: FloatArray,
    score: Callable[[float], tuple[float, float]],
    target: float,
) -> tuple[float, list[float], list[float]]:
    """The candidate with the best training score among those with false alarms ≤ target +
    floor (the smallest false-alarm share of any candidate; see :func:`select_smallest`).

    ``score(eps)`` returns ``(criterion, false_alarm_share)``; ties go to the smaller radius.
    """
    crit, fas = [], []
    for eps in candidates:
        c, f = score(float(eps))
        crit.append(float(c))
        fas.append(float(f))
    c_arr, f_arr = np.array(crit), np.array(fas)
    pool = np.flatnonzero(f_arr <= float(f_arr.min()) + target + 1e-12)
    k = int(pool[np.argmax(c_arr[pool])])
    return float(candidates[k]), crit, fas
