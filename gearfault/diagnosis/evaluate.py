"""Held-out evaluation: data adapters, splits, metrics, and the comparison with baselines.

**Data.** :func:`load_sections` turns a dataset directory (``gearfault.simulator.dataset``) into
:class:`SectionData`: the points of one section kind ("mesh" by default) of every usable run,
ordered by run and strobe, their physical labels, and the runs table.

**Splits** (:func:`make_splits`); none shares a run — nor an operating point: a healthy twin
always travels with its cracked runs (the dataset's ``group``):

``grouped[:K]``
    K-fold over operating-point groups (default 5); scores of the K test folds pooled.
``region:PARAM[:LOW|HIGH]``
    Unseen operating region: train on the groups whose ``PARAM`` (a runs column, e.g.
    ``backlash``, ``speed``, ``mesh_damping_ratio``) is below its median, test on those above
    (``:HIGH``, the default), or the reverse (``:LOW``).
``depth``
    Unseen crack depths: the distinct depths are sorted and alternately assigned to training
    and test (0.5, 2, 4 mm train / 1, 3 mm test for the reference set); a group goes with its
    deepest cracked run's depth, and its cracked runs at the other side's depths (a recipe
    with several cracks per operating point) are left out of the split.
``noise:SNR,SNR,…``
    Grouped 2-fold, the test half with white measurement noise added to the section points at
    each SNR [dB] (σ per coordinate = that coordinate's RMS about the section's mean at the
    mesh-frequency amplitude, :func:`add_measurement_noise`), on top of the dataset's own.

**Metrics** (:func:`score_predictions`): per-point accuracy, macro F1, per-class F1, confusion
matrix, adjusted Rand index against the physical labels; per-section accuracy, macro F1,
confusion matrix (truth: the dataset's ``run_label``); detection rate by crack depth among
regular-motion cracked runs (predicted faulty / all, the motion not chaotic by the dataset's
Lyapunov rule) and the smallest depth from which every depth is detected ≥ 90 %; the share of
those runs with q ≥ 1 mm detected; false alarms on healthy runs (q = 0, regular): predicted
faulty, and predicted anything but healthy; chaos recognition (chaotic runs predicted chaotic).
The held-out sets hold a dozen or two runs per rate, so every rate also comes with its counts
and a 95 % Wilson score interval (:func:`wilson_interval`): 12 of 13 is 92.3 % but anything
from 67 % to 99 %.

**Methods** share one interface, ``fit(data)`` / ``predict(data) -> Prediction``: the two
diagnosers (:class:`EstimatorMethod`) and the baselines of :mod:`gearfault.diagnosis.baselines`
(k-means, a sideband-indicator threshold, gradient boosting).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from gearfault.diagnosis.inputs import POINT_LABELS, SECTION_LABELS

__all__ = [
    "EstimatorMethod",
    "Prediction",
    "SectionData",
    "Split",
    "add_measurement_noise",
    "evaluate_methods",
    "format_rate",
    "format_report",
    "load_sections",
    "make_splits",
    "score_predictions",
    "wilson_interval",
]

FloatArray = NDArray[np.float64]
DETECTION_TARGET = 0.9
"""Detection rate defining "the smallest depth detected" (issue 7)."""
LARGE_CRACK = 1e-3
"""Depth [m] from which the issue's target counts found cracks (q ≥ 1 mm)."""


@dataclass(frozen=True, eq=False)
class SectionData:
    """Section points of a set of runs, with their labels and the runs table.

    Attributes
    ----------
    X : ndarray, shape (n, 2)
        Section coordinates per point (``x0``, ``x1``: pinion y₁ [m] and v_y1 [m/s] for the
        committed sets), rows of a run consecutive, in strobe order.
    y : ndarray of str, shape (n,)
        Physical point labels.
    groups : ndarray of int, shape (n,)
        Run id per point.
    runs : pandas.DataFrame
        The runs table, indexed by ``run_id``, restricted to the runs present.
    strobes_per_revolution : int
        z₁ for mesh sections, 1 for revolution sections.
    section : str
        "mesh" or "revolution".
    name : str
        Where it came from.
    coordinates : tuple of str
        Names of the two coordinates.
    """

    X: FloatArray
    y: NDArray[np.str_]
    groups: NDArray[np.int64]
    runs: Any
    strobes_per_revolution: int
    section: str = "mesh"
    name: str = ""
    coordinates: tuple[str, ...] = ("y1", "v_y1")
    fingerprint: str = field(default="")

    @property
    def run_ids(self) -> NDArray[np.int64]:
        """Run ids in row order of first appearance."""
        _, idx = np.unique(self.groups, return_index=True)
        out: NDArray[np.int64] = self.groups[np.sort(idx)]
        return out

    def subset(self, run_ids: Sequence[int] | NDArray[np.int64], name: str = "") -> SectionData:
        """The points of the given runs (row order kept)."""
        keep = np.isin(self.groups, np.asarray(run_ids))
        ids = np.unique(self.groups[keep])
        return replace(
            self,
            X=self.X[keep],
            y=self.y[keep],
            groups=self.groups[keep],
            runs=self.runs.loc[ids],
            name=name or self.name,
        )

    def section_digests(self) -> list[str]:
        """The first 16 hex digits of the SHA-256 of each section's points, in run order.

        A run's section is the same bytes in whatever dataset holds it (the simulation and
        its noise depend on the run's own seed only), so two datasets share a run when they
        share a digest — whatever their recipes' names or chunking.  Noise-free runs are
        deterministic: a healthy twin at an operating point two noise-free sets both hold is
        the same section in both (the same run, physically), whatever their seeds.
        """
        import hashlib

        out = []
        for run in self.run_ids:
            rows = np.ascontiguousarray(self.X[self.groups == run], dtype=np.float64)
            out.append(hashlib.sha256(rows.tobytes()).hexdigest()[:16])
        return out

    def shared_sections(self, digests: Sequence[str]) -> int:
        """How many of this data's sections are among ``digests`` (e.g. a model's training
        sections, :meth:`section_digests`)."""
        known = set(digests)
        return sum(d in known for d in self.section_digests())

    def digest(self) -> str:
        """SHA-256 of the points, labels and run ids (the training-data checksum)."""
        import hashlib

        h = hashlib.sha256()
        h.update(np.ascontiguousarray(self.X, dtype=np.float64).tobytes())
        h.update("\n".join(self.y.tolist()).encode())
        h.update(np.ascontiguousarray(self.groups, dtype=np.int64).tobytes())
        return h.hexdigest()


def load_sections(path: str | Path, section: str = "mesh") -> SectionData:
    """The section points of a dataset directory (runs with status "ok").

    Parameters
    ----------
    path : str or Path
        Dataset directory (``manifest.json``; checksums verified on load).
    section : {"mesh", "revolution"}
        Which strobe.
    """
    from gearfault.simulator.dataset import load_dataset

    if section not in ("mesh", "revolution"):
        raise ValueError(f"section = {section!r} is not allowed; choose 'mesh' or 'revolution'")
    ds = load_dataset(path)
    runs = ds.runs.set_index("run_id", drop=False)
    ok = runs.index[runs["status"] == "ok"]
    pts = ds.points[(ds.points["section"] == section) & ds.points["run_id"].isin(ok)]
    pts = pts.sort_values(["run_id", "strobe"], kind="stable")
    if pts.empty:
        raise ValueError(f"dataset {path} has no {section}-section points")
    teeth = int(ds.manifest["recipe"]["pair"]["pinion"]["teeth"])
    coords = tuple(ds.manifest.get("sections", {}).get("coordinates", ("x0", "x1")))
    ids = np.unique(pts["run_id"].to_numpy())
    return SectionData(
        X=pts[["x0", "x1"]].to_numpy(dtype=np.float64),
        y=pts["label"].to_numpy().astype("<U8"),
        groups=pts["run_id"].to_numpy().astype(np.int64),
        runs=runs.loc[ids],
        strobes_per_revolution=teeth if section == "mesh" else 1,
        section=section,
        name=str(Path(path).name),
        coordinates=coords,
        fingerprint=str(ds.manifest.get("recipe_sha256", "")),
    )


def add_measurement_noise(data: SectionData, snr_db: float, seed: int = 0) -> SectionData:
    """Add white Gaussian noise to every section point at ``snr_db`` [dB].

    σ per coordinate and run = the coordinate's vibration RMS / 10^(SNR/20), the RMS being that
    of a sinusoid of the run's phase-plane amplitude A (A/√2 for the position, ω̂A/√2 for the
    velocity, ω̂ = the median over runs of robust spread ratio; see
    :mod:`gearfault.diagnosis.scaling`) — the section alone does not show the trajectory's
    RMS, which the dataset's own noise uses.
    """
    from gearfault.diagnosis.scaling import estimate_rate, phase_plane_scale

    if snr_db == math.inf:  # no noise
        return data
    if not math.isfinite(snr_db):
        raise ValueError(
            f"snr_db = {snr_db!r} is out of range; allowed a finite number of dB or inf"
        )
    rng = np.random.default_rng(seed)
    X = data.X.copy()
    starts = np.flatnonzero(np.r_[True, data.groups[1:] != data.groups[:-1]])
    stops = np.r_[starts[1:], data.groups.size]
    sections = [X[a:b] for a, b in zip(starts, stops, strict=True)]
    rate = estimate_rate(sections)
    for a, b in zip(starts, stops, strict=True):
        _, scale = phase_plane_scale(X[a:b], rate)
        sigma = scale / math.sqrt(2.0) / 10.0 ** (snr_db / 20.0)
        X[a:b] += rng.normal(size=(b - a, 2)) * sigma
    return replace(data, X=X, name=f"{data.name}+noise{snr_db:g}dB")


@dataclass(frozen=True)
class Split:
    """One train/test division: run ids of each side, and test-set noise levels."""

    name: str
    train: tuple[int, ...]
    test: tuple[int, ...]
    test_snr_db: tuple[float, ...] = (math.inf,)


def _groups(data: SectionData) -> Any:
    runs = data.runs
    return runs["group"] if "group" in runs.columns else runs["twin_run_id"]


def make_splits(data: SectionData, spec: str, seed: int = 0) -> list[Split]:
    """The splits named by ``spec`` (module docstring)."""
    kind, _, arg = spec.partition(":")
    runs = data.runs
    group = _groups(data)
    uniq = np.unique(group.to_numpy())

    def side(groups: NDArray[np.generic]) -> tuple[int, ...]:
        return tuple(int(r) for r in runs.index[group.isin(groups)])

    if kind == "grouped":
        try:
            k = int(arg) if arg else 5
        except ValueError as exc:
            raise ValueError(f"grouped:{arg}: K must be a whole number of folds") from exc
        if not 2 <= k <= uniq.size:
            raise ValueError(f"grouped:{k} needs 2 ≤ K ≤ {uniq.size} (operating-point groups)")
        order = np.random.default_rng(seed).permutation(uniq)
        folds = [order[i::k] for i in range(k)]
        return [
            Split(f"grouped fold {i + 1}/{k}", side(np.setdiff1d(uniq, f)), side(f))
            for i, f in enumerate(folds)
        ]
    if kind == "region":
        param, _, which = arg.partition(":")
        if param not in runs.columns:
            from gearfault.simulator.recipe import NOISE_DIMENSION, OPERATING_DIMENSIONS

            design = (*OPERATING_DIMENSIONS, NOISE_DIMENSION, "crack_depth", "crack_angle")
            varying = [c for c in design if c in runs.columns and runs[c].nunique() > 1]
            raise ValueError(
                f"region:{param}: no runs column {param!r}; the design parameters that vary "
                f"here: {', '.join(varying) or 'none'}"
            )
        if runs[param].dtype.kind not in "iuf":
            raise ValueError(
                f"region:{param}: the column is not numeric (dtype {runs[param].dtype}); a region "
                "split cuts an operating parameter at its median"
            )
        which = which.upper() or "HIGH"
        if which not in ("LOW", "HIGH"):
            raise ValueError(f"region:{param}:{which}: choose LOW or HIGH")
        per_group = runs.groupby(group)[param].first()
        med = float(per_group.median())
        low = per_group.index[per_group <= med].to_numpy()
        high = per_group.index[per_group > med].to_numpy()
        if which == "HIGH":
            return [Split(f"region {param} ≤ {med:.3g} → > {med:.3g}", side(low), side(high))]
        return [Split(f"region {param} > {med:.3g} → ≤ {med:.3g}", side(high), side(low))]
    if kind == "depth":
        cracked = runs[runs["crack_depth"] > 0]
        depth_of_group = cracked.groupby(_groups(data).loc[cracked.index])["crack_depth"].max()
        depths = np.sort(np.unique(cracked["crack_depth"].to_numpy()))
        if depths.size < 2:
            raise ValueError("depth split needs at least two crack depths")
        train_d, test_d = depths[0::2], depths[1::2]
        tr = depth_of_group.index[np.isin(depth_of_group.to_numpy(), train_d)].to_numpy()
        te = depth_of_group.index[np.isin(depth_of_group.to_numpy(), test_d)].to_numpy()
        # a group with several cracks goes by its deepest one; its cracked runs at the other
        # side's depths are left out, so that no depth is on both sides
        depth = runs["crack_depth"]
        keep_train = [r for r in side(tr) if not np.isin(depth[r], test_d)]
        keep_test = [r for r in side(te) if not np.isin(depth[r], train_d)]
        dropped = len(side(tr)) + len(side(te)) - len(keep_train) - len(keep_test)
        name = (
            f"depth train {', '.join(f'{d * 1e3:g}' for d in train_d)} mm → test "
            f"{', '.join(f'{d * 1e3:g}' for d in test_d)} mm"
            + (f" ({dropped} runs at the other side's depths left out)" if dropped else "")
        )
        return [Split(name, tuple(keep_train), tuple(keep_test))]
    if kind == "noise":
        try:
            levels = tuple(float(v) for v in arg.split(",")) if arg else (40.0, 30.0, 20.0)
        except ValueError as exc:
            raise ValueError(
                f"noise:{arg}: give comma-separated SNRs [dB], e.g. noise:40,30"
            ) from exc
        if not all(math.isfinite(v) for v in levels):
            raise ValueError(f"noise:{arg}: every SNR must be a finite number of dB")
        order = np.random.default_rng(seed).permutation(uniq)
        half = order[: uniq.size // 2]
        return [
            Split(
                f"noise (test SNR {', '.join(f'{v:g}' for v in levels)} dB)",
                side(np.setdiff1d(uniq, half)),
                side(half),
                levels,
            )
        ]
    raise ValueError(
        f"split {spec!r} is not known; use grouped[:K], region:PARAM[:LOW|HIGH], depth, noise:SNR,…"
    )


@dataclass(frozen=True, eq=False)
class Prediction:
    """Labels a method gave to a :class:`SectionData`."""

    point_labels: NDArray[np.str_]
    section_ids: NDArray[np.int64]
    section_labels: NDArray[np.str_]


class EstimatorMethod:
    """Adapter: a diagnoser (or a factory of one) under the evaluation interface."""

    def __init__(self, make: Callable[[], Any], *, supervised: bool = True) -> None:
        self.make = make
        self.supervised = supervised
        self.estimator: Any = None

    def fit(self, data: SectionData) -> EstimatorMethod:
        """Fit a fresh estimator on ``data`` (labels used when ``supervised``)."""
        self.estimator = self.make()
        self.estimator.fit(data.X, data.y if self.supervised else None, data.groups)
        return self

    def predict(self, data: SectionData) -> Prediction:
        """Per-point and per-section labels."""
        d = self.estimator.diagnose(data.X, data.groups)
        return Prediction(
            d.point_labels, np.asarray(d.section_ids, dtype=np.int64), d.section_labels
        )


def _f1(truth: NDArray[np.str_], pred: NDArray[np.str_], labels: Sequence[str]) -> dict[str, Any]:
    from sklearn.metrics import accuracy_score, confusion_matrix, f1_score

    present = [lab for lab in labels if np.any(truth == lab) or np.any(pred == lab)]
    per = f1_score(truth, pred, labels=list(labels), average=None, zero_division=0.0)
    return {
        "n": int(truth.size),
        "accuracy": float(accuracy_score(truth, pred)),
        "macro_f1": float(
            f1_score(truth, pred, labels=present, average="macro", zero_division=0.0)
        ),
        "f1": {lab: float(v) for lab, v in zip(labels, per, strict=True)},
        "confusion": confusion_matrix(truth, pred, labels=list(labels)).tolist(),
        "labels": list(labels),
    }


def wilson_interval(successes: int, trials: int, confidence: float = 0.95) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion.

    Parameters
    ----------
    successes : int
        Successes k, 0 ≤ k ≤ n.
    trials : int
        Trials n ≥ 1.
    confidence : float
        Two-sided confidence level in (0, 1).

    Returns
    -------
    (low, high) : tuple of float
        Bounds in [0, 1]: (p̂ + z²/2n ∓ z √(p̂(1 − p̂)/n + z²/4n²)) / (1 + z²/n).
    """
    from scipy.stats import norm

    k, n = int(successes), int(trials)
    if n < 1 or not 0 <= k <= n:
        raise ValueError(f"successes = {successes}, trials = {trials}; allowed 0 ≤ k ≤ n, n ≥ 1")
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"confidence = {confidence!r} is out of range; allowed (0, 1)")
    z = float(norm.isf((1.0 - confidence) / 2.0))
    p = k / n
    centre = p + z * z / (2 * n)
    half = z * math.sqrt(p * (1.0 - p) / n + z * z / (4 * n * n))
    scale = 1.0 + z * z / n
    return max(0.0, (centre - half) / scale), min(1.0, (centre + half) / scale)


def _rate(hits: NDArray[np.bool_]) -> dict[str, Any] | None:
    """Count, share and 95 % Wilson interval of the True entries (None when empty)."""
    n = int(hits.size)
    if n == 0:
        return None
    k = int(np.sum(hits))
    low, high = wilson_interval(k, n)
    return {"count": k, "of": n, "rate": k / n, "interval_95": [low, high]}


def _check_prediction(data: SectionData, pred: Prediction) -> None:
    """A prediction of ``data``: one label per point and per section, from the vocabularies."""
    if len(pred.point_labels) != data.y.shape[0]:
        raise ValueError(
            f"the prediction has {len(pred.point_labels)} point labels for {data.y.shape[0]} points"
        )
    ids = np.asarray(pred.section_ids)
    if np.unique(ids).size != ids.size:
        raise ValueError("the prediction names a section more than once")
    unknown = np.setdiff1d(ids, data.runs.index.to_numpy())
    if unknown.size:
        raise ValueError(
            f"the prediction names sections not in {data.name}: {unknown[:5].tolist()}"
        )
    for what, labels, allowed in (
        ("point", pred.point_labels, POINT_LABELS),
        ("section", pred.section_labels, SECTION_LABELS),
    ):
        bad = sorted(set(np.asarray(labels).tolist()) - set(allowed))
        if bad:
            raise ValueError(f"{what} labels {bad[:5]} are not among {tuple(allowed)}")


def score_predictions(data: SectionData, pred: Prediction) -> dict[str, Any]:
    """Every metric of the module docstring for one prediction of ``data``."""
    from sklearn.metrics import adjusted_rand_score

    _check_prediction(data, pred)
    points = _f1(data.y, pred.point_labels, POINT_LABELS)
    points["adjusted_rand_index"] = float(adjusted_rand_score(data.y, pred.point_labels))
    runs = data.runs.loc[pred.section_ids]
    truth = runs["run_label"].to_numpy().astype(str)
    sections = _f1(truth, pred.section_labels, SECTION_LABELS)
    lab = pred.section_labels
    depth = runs["crack_depth"].to_numpy(dtype=np.float64)
    chaotic_truth = (
        runs["chaotic"].to_numpy(dtype=bool) if "chaotic" in runs else truth == "chaotic"
    )
    regular = ~chaotic_truth
    by_depth: dict[str, dict[str, float]] = {}
    for d in np.unique(depth[(depth > 0) & regular]):
        sel = regular & (depth == d)
        by_depth[f"{d * 1e3:g}"] = {
            "runs": int(sel.sum()),
            "detected": float(np.mean(lab[sel] == "faulty")),
        }
    smallest = None
    keys = sorted(by_depth, key=float)
    for i, key in enumerate(keys):
        if all(by_depth[k]["detected"] >= DETECTION_TARGET for k in keys[i:]):
            smallest = float(key)
            break
    big = regular & (depth >= LARGE_CRACK - 1e-12)
    healthy = regular & (depth == 0)
    chaos = truth == "chaotic"
    return {
        "points": points,
        "sections": sections,
        "detection_by_depth_mm": by_depth,
        "smallest_depth_detected_90_mm": smallest,
        "large_crack_detection": float(np.mean(lab[big] == "faulty")) if big.any() else None,
        "large_crack_runs": int(big.sum()),
        "false_alarm_faulty": float(np.mean(lab[healthy] == "faulty")) if healthy.any() else None,
        "false_alarm_any": float(np.mean(lab[healthy] != "healthy")) if healthy.any() else None,
        "healthy_runs": int(healthy.sum()),
        "chaos_recognition": float(np.mean(lab[chaos] == "chaotic")) if chaos.any() else None,
        "chaotic_runs": int(chaos.sum()),
        "rates": {
            "large_crack_detection": _rate(lab[big] == "faulty"),
            "false_alarm_faulty": _rate(lab[healthy] == "faulty"),
            "false_alarm_any": _rate(lab[healthy] != "healthy"),
            "chaos_recognition": _rate(lab[chaos] == "chaotic"),
        },
    }


def evaluate_methods(
    methods: dict[str, Any],
    data: SectionData,
    splits: Sequence[Split],
    *,
    test_data: SectionData | None = None,
    seed: int = 0,
) -> dict[str, Any]:
    """Fit every method on every split's training runs and score it on the test runs.

    Parameters
    ----------
    methods : dict
        ``{name: method}`` with ``fit(SectionData)`` and ``predict(SectionData)``.
    data : SectionData
        All runs (train and test sides of the splits).
    splits : sequence of Split
        From :func:`make_splits`; folds of one split spec are pooled (their predictions are
        concatenated before scoring).  With ``test_data``: train on all of ``data`` and test on
        ``test_data`` (``splits`` ignored).
    test_data : SectionData, optional
        A separate held-out set.

    Returns
    -------
    dict
        ``{split: {snr: {method: metrics}}}`` (``snr`` "clean" for no added noise).
    """
    out: dict[str, Any] = {}
    jobs: list[tuple[str, list[tuple[SectionData, SectionData, tuple[float, ...]]]]]
    if test_data is not None:
        jobs = [("held-out " + test_data.name, [(data, test_data, (math.inf,))])]
    else:
        by_name: dict[str, list[tuple[SectionData, SectionData, tuple[float, ...]]]] = {}
        for sp in splits:
            key = sp.name.split(" fold ")[0]
            by_name.setdefault(key, []).append(
                (data.subset(sp.train), data.subset(sp.test), sp.test_snr_db)
            )
        jobs = list(by_name.items())
    for name, parts in jobs:
        result: dict[str, Any] = {}
        for method_name, method in methods.items():
            pooled: dict[float, list[tuple[SectionData, Prediction]]] = {}
            for train, test, snrs in parts:
                method.fit(train)
                for snr in snrs:
                    noisy = add_measurement_noise(test, snr, seed) if math.isfinite(snr) else test
                    pooled.setdefault(snr, []).append((noisy, method.predict(noisy)))
            for snr, items in pooled.items():
                key = "clean" if not math.isfinite(snr) else f"{snr:g} dB"
                result.setdefault(key, {})[method_name] = score_predictions(
                    _concat([d for d, _ in items]), _concat_pred([p for _, p in items])
                )
        out[name] = result
    return out


def _concat(parts: list[SectionData]) -> SectionData:
    if len(parts) == 1:
        return parts[0]
    import pandas as pd

    return replace(
        parts[0],
        X=np.vstack([p.X for p in parts]),
        y=np.concatenate([p.y for p in parts]),
        groups=np.concatenate([p.groups for p in parts]),
        runs=pd.concat([p.runs for p in parts]),
    )


def _concat_pred(parts: list[Prediction]) -> Prediction:
    if len(parts) == 1:
        return parts[0]
    return Prediction(
        np.concatenate([p.point_labels for p in parts]),
        np.concatenate([p.section_ids for p in parts]),
        np.concatenate([p.section_labels for p in parts]),
    )


def _fmt(v: Any, pct: bool = False) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "–"
    return f"{100 * v:.1f} %" if pct else f"{v:.3f}"


RUN_FEATURE_METHODS = ("sideband threshold", "gradient boosting")
"""Baselines that read the runs' ``f_*`` indicators, which :func:`add_measurement_noise` (the
``noise:`` split) leaves at the dataset's own noise."""


def format_report(results: dict[str, Any]) -> str:
    """Markdown tables of :func:`evaluate_methods` output, per split and noise level: the scores,
    the cracked runs found per crack depth and the point and section confusion matrices."""
    lines = []
    for split, by_snr in results.items():
        for snr, by_method in by_snr.items():
            lines.append(f"\n#### {split} — {snr}\n")
            lines.append(
                "| method | point acc | point macro F1 | F1 periodic / fault / chaotic | ARI | "
                "section acc | section macro F1 | q ≥ 1 mm found | smallest depth ≥ 90 % | "
                "false alarms (faulty / any) | chaos recognised |"
            )
            lines.append("|---|" + "---|" * 10)
            intervals = []
            for name, m in by_method.items():
                f1 = m["points"]["f1"]
                rates = m.get("rates", {})
                intervals.append(
                    f"{name}: "
                    + "; ".join(
                        f"{label} {format_rate(rates.get(key))}"
                        for key, label in (
                            ("large_crack_detection", "q ≥ 1 mm found"),
                            ("false_alarm_faulty", "false alarms"),
                            ("chaos_recognition", "chaos"),
                        )
                    )
                )
                smallest = m["smallest_depth_detected_90_mm"]
                lines.append(
                    f"| {name} | {_fmt(m['points']['accuracy'])} | "
                    f"{_fmt(m['points']['macro_f1'])} | "
                    f"{_fmt(f1['periodic'])} / {_fmt(f1['fault'])} / {_fmt(f1['chaotic'])} | "
                    f"{_fmt(m['points']['adjusted_rand_index'])} | "
                    f"{_fmt(m['sections']['accuracy'])} | {_fmt(m['sections']['macro_f1'])} | "
                    f"{_fmt(m['large_crack_detection'], True)} | "
                    f"{'–' if smallest is None else f'{smallest:g} mm'} | "
                    f"{_fmt(m['false_alarm_faulty'], True)} / {_fmt(m['false_alarm_any'], True)} | "
                    f"{_fmt(m['chaos_recognition'], True)} |"
                )
            lines.append("\nCounts and 95 % Wilson intervals — " + " · ".join(intervals))
            unnoised = [name for name in by_method if name in RUN_FEATURE_METHODS]
            if snr != "clean" and unnoised:
                lines.append(
                    f"\n{' and '.join(unnoised)}: read the runs' condition indicators (`f_*`), "
                    "to which the split adds no noise — these rows are not measured at this SNR "
                    "(compare on a set generated at that SNR)."
                )
            lines.extend(_depth_table(by_method))
            lines.extend(_confusion_table(by_method))
    return "\n".join(lines) + "\n"


def _depth_table(by_method: Mapping[str, Any]) -> list[str]:
    """Markdown: regular cracked runs called faulty per crack depth, ``k/n`` per method."""
    depths = sorted(
        {key for m in by_method.values() for key in m["detection_by_depth_mm"]}, key=float
    )
    if not depths:
        return []
    lines = [
        "\nRegular-motion cracked runs called faulty, by crack depth:\n",
        "| method | " + " | ".join(f"{d} mm" for d in depths) + " |",
        "|---|" + "---|" * len(depths),
    ]
    for name, m in by_method.items():
        cells = []
        for d in depths:
            rec = m["detection_by_depth_mm"].get(d)
            cells.append(
                "–" if rec is None else f"{round(rec['detected'] * rec['runs'])}/{rec['runs']}"
            )
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    return lines


def _confusion_table(by_method: Mapping[str, Any]) -> list[str]:
    """Markdown: the point and section confusion matrices, one row per method.

    Each column is one physical label; its cell ``a / b / c`` counts how the points (or
    sections) of that label were predicted, in the label order of the caption.
    """
    first = next(iter(by_method.values()))
    point_labels, section_labels = first["points"]["labels"], first["sections"]["labels"]
    header = [f"{t} points" for t in point_labels] + [f"{t} sections" for t in section_labels]
    lines = [
        "\nConfusion matrices (column: the physical label; cell: how many were predicted "
        f"{' / '.join(point_labels)} for points, {' / '.join(section_labels)} for sections):\n",
        "| method | " + " | ".join(header) + " |",
        "|---|" + "---|" * len(header),
    ]
    for name, m in by_method.items():
        rows = m["points"]["confusion"] + m["sections"]["confusion"]
        cells = [" / ".join(str(int(v)) for v in row) for row in rows]
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    return lines


def format_rate(rate: Mapping[str, Any] | None) -> str:
    """``k/n (low–high %)`` of one rate record of :func:`score_predictions` (``–`` for None)."""
    if rate is None:
        return "–"
    low, high = rate["interval_95"]
    return f"{int(rate['count'])}/{int(rate['of'])} ({100 * low:.0f}–{100 * high:.0f} %)"
