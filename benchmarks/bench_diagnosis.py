"""Diagnosis: accuracy study on every split and held-out set, real data, and timings.

``python benchmarks/bench_diagnosis.py --study``
    Both diagnosers and the three baselines (k-means, sideband threshold, gradient boosting)
    on the committed reference set's splits (grouped 5-fold, unseen operating region by
    backlash / speed / mesh damping, unseen crack depths, added noise at 40 / 30 / 20 dB) and
    trained on the reference set, tested on the three committed held-out sets; Markdown
    tables (copied into docs/notes/diagnosis.md).
``python benchmarks/bench_diagnosis.py --real``
    Leave-one-load-out on the SpectraQuest recordings, several feature sets and false-alarm
    targets, both diagnosers.
``python benchmarks/bench_diagnosis.py --detectability``
    Whether a crack is visible in a regular mesh section at all: the tooth-lock F test
    (one-way ANOVA of the phase-plane points by phase, over the averaging period the
    diagnosers choose: one or a few revolutions) per held-out set and crack depth; the
    p-values say what no section classifier can find, whatever its rule.  Beside it the
    same question asked of the run's stored sensor spectrum (8 revolutions, boxcar): is the
    power on the revolution orders that are no mesh harmonics above the power between them
    (F test, :func:`spectrum_lock_p`)?
``python benchmarks/bench_diagnosis.py --spectral-chaos``
    Whether the stored sensor spectrum tells chaos from measurement noise where the section's
    predictability test cannot: the spectral flatness of the bins between revolution orders
    (:func:`between_order_flatness`; white noise gives e^-γ ≈ 0.561 whatever its level) per
    set and motion state, and the chaos rule with "determinism < τ_d or flatness < τ_f" in
    place of its determinism test, against the committed rule.
``python benchmarks/bench_diagnosis.py --ceiling``
    What the per-point labels of a cracked section would gain from what no section shows:
    the committed reference models' point macro F1 on each held-out set against two oracles
    given the healthy twin's true state as the centre of the periodic set (within the
    sections the model calls faulty, then with every section label right as well), with the
    model's own arc rule and the best radius for that set; the error of centre
    estimates (median, the most relaxed phases) in units of the section's spread; and the
    chaos rule's thresholds fitted on each held-out set itself (the best any thresholds of
    the three descriptors can do there) against the committed ones.
``python benchmarks/bench_diagnosis.py --boundary``
    Where the per-point boundary inside a cracked section is lost: on the tooth-locked
    one-revolution sections of cracked regular runs with a period-1 healthy twin, the phases
    judged wrong (truth: most of the phase's points labelled fault) by the committed HDBSCAN
    rule, and by "farther than the labels' threshold from a centre" with the centre the
    rule's (the median of the phases it calls periodic) or the twin's state, and the unit the
    labels' (the twin's extent per coordinate, from re-simulating the twins) or the one a
    section gives (2 × its phase-plane amplitude per coordinate, of the twin's section: a
    healthy baseline section at the same operating point); the twin's state is the mean of
    its stored (measured) mesh-section points, and every way keeps the model's crack-arc rule.
``python benchmarks/bench_diagnosis.py --relaxation [--fresh-dir DIR]``
    What the relaxation centre (session 16) does: on the tooth-locked one-revolution cracked
    sections with a period-1 healthy twin where it applies, its distance and the section
    median's from the twin's state [Eps]; and per set (the committed ones, and the fresh draws
    found in DIR) both committed models' point and section macro F1 with
    ``relaxation_centre`` off (the cluster centre: the models before session 16, whose other
    fitted values are the same) and on.
``python benchmarks/bench_diagnosis.py --revolution-profile [--fresh-dir DIR]``
    What the one-revolution profile test (session 17) does: the sections it clears (tooth-
    locked, averaged over P ≥ 2 revolutions, a profile without tooth structure) per set and
    physical label, and per set both committed models' point and section macro F1 with
    ``revolution_profile`` off (the models before session 17, whose other fitted values are
    the same) and on.
``python benchmarks/bench_diagnosis.py --torus-map [--fresh-dir DIR]``
    What the strobe-map test for tori (session 19) does: the sections it calls faulty that
    were healthy, per set and physical label, and per set both committed models' point and
    section macro F1 with ``torus_map`` off (the models before session 19, whose fitted
    values are the same) and on.
``python benchmarks/bench_diagnosis.py --calibration [--fresh-dir DIR]``
    What the confidences mean: per held-out set (the committed ones, and the fresh draws
    found in DIR) and model, the right labels over all labels in bins of the point and
    section confidence, the expected calibration error (ECE, those bins) and the Brier score of
    "the label is right", as they are and through one isotonic map per kind (points,
    sections) fitted on the reference set's own diagnosis (what calibrating on training data
    would give).
``python benchmarks/bench_diagnosis.py --noise-training``
    Training with noisy copies of the reference set (20–40 dB added): the whole HDBSCAN
    diagnoser, or only its chaos rule, fitted on the augmented set; scored on the three
    held-out sets (what noise robustness costs on clean data).
``python benchmarks/bench_diagnosis.py --fresh K [--first-draw J] [--fresh-dir DIR]``
    K further draws of each held-out recipe, draws J … J + K − 1 (J = 1 by default; draw k
    of recipe i = operating, depth, noise has seed 720 240 518 + 3 (k − 1) + i: draws 1–3
    are those of sessions 12 and 13, 4–10 those of session 14, 11–13 of session 15, 14–19 of
    session 17), generated
    into DIR (kept and
    reused when given; a temporary directory otherwise) and scored with both committed
    reference models: how far the committed held-out scores carry.
``python benchmarks/bench_diagnosis.py --timing``
    Fit/predict timings on the reference set, and the per-section DBSCAN against
    scikit-learn's on the same averaged revolutions (same-run ratio).
"""

from __future__ import annotations

import argparse
import itertools
import os
import time
import warnings
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
DATASETS = ROOT / "datasets"
RECORDINGS = Path(
    os.environ.get("GEARFAULT_RECORDINGS", ROOT.parent / "shared" / "data" / "spectraquest-gfd")
)


def study(splits: list[str]) -> None:
    from gearfault.diagnosis.baselines import standard_methods
    from gearfault.diagnosis.evaluate import (
        evaluate_methods,
        format_report,
        load_sections,
        make_splits,
    )

    data = load_sections(DATASETS / "reference")
    for spec in splits:
        t0 = time.perf_counter()
        if spec.startswith("heldout_"):
            test = load_sections(DATASETS / spec)
            res = evaluate_methods(standard_methods(21), data, [], test_data=test)
        else:
            res = evaluate_methods(standard_methods(21), data, make_splits(data, spec))
        print(format_report(res), end="")
        print(f"\n({spec}: {time.perf_counter() - t0:.1f} s)\n", flush=True)


def real() -> None:
    from gearfault.diagnosis.estimators import DBSCANDiagnoser, HDBSCANDiagnoser
    from gearfault.diagnosis.realdata import find_recordings, leave_one_load_out, recording_windows

    if not (RECORDINGS / "h30hz0.csv.gz").exists():
        print(f"recordings not found under {RECORDINGS}; skipped")
        return
    t0 = time.perf_counter()
    windows = {
        load: {kind: recording_windows(p) for kind, p in pair.items()}
        for load, pair in find_recordings(RECORDINGS).items()
    }
    print(f"window features of 10 recordings: {time.perf_counter() - t0:.1f} s")
    sets = [
        ("SLF", ("a1.sideband_level_factor",)),
        ("SLF + SI", ("a1.sideband_level_factor", "a1.sideband_index")),
        ("SLF + RMS", ("a1.sideband_level_factor", "a1.raw_rms")),
        ("SLF + SI + RMS", ("a1.sideband_level_factor", "a1.sideband_index", "a1.raw_rms")),
    ]
    print(
        "\n| features | method | false-alarm target | balanced accuracy per held-out load "
        "0 / 20 / 40 / 60 / 80 % | min | mean |"
    )
    print("|---|---|---|---|---|---|")
    for name, feats in sets:
        for cls in (DBSCANDiagnoser, HDBSCANDiagnoser):
            for alpha in (0.01, 0.05, 0.1):
                res = leave_one_load_out(
                    windows,
                    lambda c=cls, a=alpha: c(reference="healthy", false_alarm_rate=a),
                    feats,
                )
                b = [r.balanced_accuracy for r in res]
                print(
                    f"| {name} | {cls.__name__.replace('Diagnoser', '')} | {alpha:g} | "
                    + " / ".join(f"{v:.3f}" for v in b)
                    + f" | {min(b):.3f} | "
                    f"{np.mean(b):.3f} |"
                )


def _order_bins(orders: Any, amplitude: Any) -> tuple[Any, Any, Any, Any]:
    """Power per bin and the split of a stored spectrum's bins above order 0.5.

    Returns the orders [-], the power [sensor unit²], the bins on a revolution order and the
    bins between revolution orders (boolean masks).
    """
    o = np.asarray(orders, dtype=np.float64)
    power = np.asarray(amplitude, dtype=np.float64) ** 2
    on_grid = np.abs(o - np.round(o)) < 1e-6
    return o, power, on_grid & (o > 0.5), ~on_grid & (o > 0.5)


def spectrum_lock_p(orders: Any, amplitude: Any, teeth: int) -> float:
    """p-value of "no revolution-periodic power" in one stored amplitude spectrum.

    A steady cracked pinion repeats once per revolution, so its signal has lines at every
    revolution order; a healthy period-1 mesh motion only at the mesh harmonics (multiples of
    z₁).  Over a whole number of revolutions with a boxcar window, white noise puts χ²₂-
    distributed power in every bin alike, so the mean power on the revolution orders that are
    no mesh harmonics over the mean power of the bins between revolution orders is F
    distributed with (2 n_lines, 2 n_between) degrees of freedom under "no lock".

    Parameters
    ----------
    orders : array_like, shape (n_bins,)
        Bin frequencies in orders of the rotation frequency [-].
    amplitude : array_like, shape (n_bins,)
        Amplitude spectrum [sensor unit].
    teeth : int
        z₁.
    """
    from scipy.stats import f as fisher

    o, power, on_order, between = _order_bins(orders, amplitude)
    lines = on_order & (np.round(o) % teeth != 0)
    stat = float(power[lines].mean() / power[between].mean())
    return float(fisher.sf(stat, 2 * int(lines.sum()), 2 * int(between.sum())))


def detectability() -> None:
    from scipy.stats import f as fisher

    from gearfault.diagnosis.evaluate import load_sections
    from gearfault.diagnosis.inputs import split_sections
    from gearfault.diagnosis.rules import section_descriptors
    from gearfault.diagnosis.scaling import estimate_rate, scale_section
    from gearfault.simulator.dataset import load_dataset

    reference = load_sections(DATASETS / "reference")
    ref_secs = split_sections(reference.X.shape[0], reference.groups, min_rows=5)
    rate = estimate_rate([reference.X[sl] for sl in ref_secs.slices()])
    print(
        "| set | crack depth [mm] | regular sections | median p | max p | p < 1e-3 | "
        "spectrum: median p | spectrum: p < 1e-3 |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for name in ("reference", "heldout_operating", "heldout_depth", "heldout_noise"):
        data = load_sections(DATASETS / name)
        secs = split_sections(data.X.shape[0], data.groups, min_rows=5)
        z = int(data.strobes_per_revolution)
        arrays = load_dataset(DATASETS / name).arrays
        row_of = {int(r): i for i, r in enumerate(arrays["run_id"])}
        by_depth: dict[float, list[float]] = {}
        spectral: dict[float, list[float]] = {}
        for sid, sl in zip(secs.ids, secs.slices(), strict=True):
            run = data.runs.loc[sid]
            if bool(run["chaotic"]):
                continue
            u = scale_section(data.X[sl], "phase-plane", rate)
            _, avg = section_descriptors(u, z)  # averaging period as the diagnosers choose it
            n, d = u.shape
            period = avg.points.shape[0]
            stat = avg.lock_statistic
            p = (
                float(fisher.sf(stat, d * (period - 1), d * (n - period)))
                if np.isfinite(stat)
                else 0.0
            )
            depth_mm = round(float(run["crack_depth"]) * 1e3, 3)
            by_depth.setdefault(depth_mm, []).append(p)
            spectrum = arrays["spectrum"][row_of[int(sid)]]
            spectral.setdefault(depth_mm, []).append(
                spectrum_lock_p(arrays["spectrum_order"], spectrum, z)
            )
        for depth, ps in sorted(by_depth.items()):
            a, b = np.array(ps), np.array(spectral[depth])
            print(
                f"| {name} | {depth:g} | {a.size} | {np.median(a):.2g} | {a.max():.2g} | "
                f"{np.mean(a < 1e-3):.0%} | {np.median(b):.2g} | {np.mean(b < 1e-3):.0%} |"
            )


def between_order_flatness(orders: Any, amplitude: Any) -> float:
    """Spectral flatness of the bins between revolution orders of one amplitude spectrum.

    Geometric over arithmetic mean of the power in the bins that are no revolution order.  Over
    a whole number of revolutions with a boxcar window a motion that repeats once per
    revolution puts no power there, so only measurement noise is left: white noise gives
    χ²₂-distributed bin powers and a flatness of e^-γ ≈ 0.561 at any level.  A continuous
    spectrum (chaos) or lines off the revolution orders (a torus, a motion repeating after
    several revolutions) lower it.

    Parameters
    ----------
    orders : array_like, shape (n_bins,)
        Bin frequencies in orders of the rotation frequency [-].
    amplitude : array_like, shape (n_bins,)
        Amplitude spectrum [sensor unit].

    Returns
    -------
    float
        The flatness [-], in (0, 1].
    """
    _, power, _, between = _order_bins(orders, amplitude)
    p = np.maximum(power[between], np.finfo(np.float64).tiny)
    return float(np.exp(np.mean(np.log(p))) / np.mean(p))


def spectral_chaos(flatness_threshold: float = 0.3) -> None:
    from gearfault.diagnosis.evaluate import load_sections
    from gearfault.diagnosis.inputs import split_sections
    from gearfault.diagnosis.modelfile import load_model
    from gearfault.diagnosis.rules import section_descriptors
    from gearfault.diagnosis.scaling import scale_section
    from gearfault.simulator.dataset import load_dataset

    est = load_model(ROOT / "models" / "reference-hdbscan").estimator
    rule = est.chaos_rule_
    # calibration: white noise over the stored bins (whole revolutions, boxcar)
    ref = load_dataset(DATASETS / "reference")
    orders = np.asarray(ref.arrays["spectrum_order"], dtype=np.float64)
    revolutions = round(float(1.0 / (orders[1] - orders[0])))
    per_mesh = int(ref.manifest["recipe"]["sensor"]["samples_per_mesh_period"])
    samples = revolutions * est.strobes_per_revolution * per_mesh
    rng = np.random.default_rng(np.random.SeedSequence(20261221))
    bins = np.round(orders * revolutions).astype(np.int64)
    white = np.array(
        [
            between_order_flatness(orders, np.abs(np.fft.rfft(rng.standard_normal(samples)))[bins])
            for _ in range(5000)
        ]
    )
    print(
        f"white noise, {white.size} spectra of {revolutions} revolutions: flatness "
        f"{white.mean():.4f} ± {white.std():.4f} (min {white.min():.4f}, max {white.max():.4f})\n"
    )
    rows = []
    for name in ("reference", "heldout_operating", "heldout_depth", "heldout_noise"):
        data = load_sections(DATASETS / name)
        secs = split_sections(data.X.shape[0], data.groups, min_rows=5)
        arrays = load_dataset(DATASETS / name).arrays
        row_of = {int(r): i for i, r in enumerate(arrays["run_id"])}
        for sid, sl in zip(secs.ids, secs.slices(), strict=True):
            run = data.runs.loc[sid]
            u = scale_section(data.X[sl], est.scaling_, est.rate_)
            desc, _ = section_descriptors(
                u,
                est.strobes_per_revolution,
                max_revolution_lag=est.max_revolution_lag,
                embedding=est.embedding,
            )
            flat = between_order_flatness(
                arrays["spectrum_order"], arrays["spectrum"][row_of[int(sid)]]
            )
            base = rule.is_chaotic(desc)
            variant = (
                not desc.fixed_point
                and desc.recurrence > rule.recurrence_threshold
                and desc.divergence > rule.divergence_threshold
                and (desc.determinism < rule.determinism_threshold or flat < flatness_threshold)
            )
            rows.append((name, str(run["state"]), bool(run["chaotic"]), flat, base, variant))
    print("| set | state (labels) | runs | flatness: 5 % | median | max |")
    print("|---|---|---|---|---|---|")
    for name in dict.fromkeys(r[0] for r in rows):
        for state in ("periodic", "quasi-periodic", "chaotic"):
            f = np.array([r[3] for r in rows if r[0] == name and r[1] == state])
            if f.size:
                q5, med = np.quantile(f, 0.05), np.median(f)
                print(f"| {name} | {state} | {f.size} | {q5:.3f} | {med:.3f} | {f.max():.3f} |")
    print(
        f"\n| set | chaos recognised: committed rule | with flatness < {flatness_threshold:g} "
        "| regular called chaotic: committed | with flatness |"
    )
    print("|---|---|---|---|---|")
    for name in dict.fromkeys(r[0] for r in rows):
        sel = [r for r in rows if r[0] == name]
        ch = [r for r in sel if r[2]]
        reg = [r for r in sel if not r[2]]
        print(
            f"| {name} | {sum(r[4] for r in ch)}/{len(ch)} | {sum(r[5] for r in ch)}/{len(ch)} "
            f"| {sum(r[4] for r in reg)}/{len(reg)} | {sum(r[5] for r in reg)}/{len(reg)} |"
        )


def _twin_states(data: Any, rate: float) -> dict[int, tuple[Any, Any, Any]]:
    """Per faulty cracked run with a period-1 healthy twin: (phase means, twin state, phase).

    In the run's phase-plane units (:mod:`gearfault.diagnosis.scaling`); the phase is the
    strobe index modulo z₁.
    """
    from gearfault.diagnosis.scaling import phase_plane_scale

    z = int(data.strobes_per_revolution)
    out = {}
    for rid, run in data.runs.iterrows():
        if run["run_label"] != "faulty" or not bool(run["cracked"]):
            continue
        twin = int(run["twin_run_id"])
        if twin not in data.runs.index or int(data.runs.loc[twin, "period"]) != 1:
            continue
        rows = data.groups == rid
        centre, scale = phase_plane_scale(data.X[rows], rate)
        u = (data.X[rows] - centre) / scale
        state = ((data.X[data.groups == twin] - centre) / scale).mean(axis=0)
        phase = np.arange(u.shape[0]) % z
        means = np.array([u[phase == j].mean(axis=0) for j in range(z)])
        out[int(rid)] = (means, state, phase)
    return out


def ceiling() -> None:
    from sklearn.metrics import f1_score

    from gearfault.diagnosis.estimators import crack_arc_phases
    from gearfault.diagnosis.evaluate import load_sections
    from gearfault.diagnosis.modelfile import load_model

    radii = np.geomspace(5e-4, 1e-2, 31)
    print(
        "| set | model | point macro F1 | twin oracle in predicted-faulty sections | "
        "+ every section label right | cracked runs with a period-1 twin |"
    )
    print("|---|---|---|---|---|---|")
    errors: dict[str, dict[str, list[float]]] = {}
    for name in ("heldout_operating", "heldout_depth", "heldout_noise"):
        data = load_sections(DATASETS / name)
        for model in ("reference-dbscan", "reference-hdbscan"):
            est = load_model(ROOT / "models" / model).estimator
            diag = est.diagnose(data.X, data.groups)
            pred = np.asarray(diag.point_labels)
            called = dict(zip(diag.section_ids, diag.section_labels, strict=True))
            twins = _twin_states(data, float(est.rate_))
            right = pred.copy()
            for rid, run in data.runs.iterrows():
                if run["run_label"] in ("healthy", "chaotic"):
                    right[data.groups == rid] = (
                        "periodic" if run["run_label"] == "healthy" else "chaotic"
                    )
            best = [0.0, 0.0]
            for radius in radii:
                inside, every = pred.copy(), right.copy()
                for rid, (means, state, phase) in twins.items():
                    rows = data.groups == rid
                    dist = np.abs(means - state).max(axis=1)
                    flags = dist > radius
                    if est.crack_arc:  # the diagnoser's own arc rule, about the true centre
                        flags = crack_arc_phases(flags, dist)
                    lab = np.where(flags, "fault", "periodic")
                    every[rows] = lab[phase]
                    if called[rid] == "faulty":
                        inside[rows] = lab[phase]
                for i, labels in enumerate((inside, every)):
                    best[i] = max(best[i], float(f1_score(data.y, labels, average="macro")))
            as_is = float(f1_score(data.y, pred, average="macro"))
            print(
                f"| {name} | {model} | {as_is:.3f} | {best[0]:.3f} | {best[1]:.3f} | {len(twins)} |"
            )
        for means, state, _ in twins.values():
            spread = float(np.sqrt(np.mean(np.sum((means - means.mean(axis=0)) ** 2, axis=1))))
            median = np.median(means, axis=0)
            worst = int(np.argmax(np.hypot(*(means - median).T)))
            z = means.shape[0]
            relaxed = means[[(worst - k) % z for k in (3, 4, 5)]].mean(axis=0)
            e = errors.setdefault(name, {"median": [], "most relaxed phases": []})
            e["median"].append(float(np.hypot(*(state - median))) / spread)
            e["most relaxed phases"].append(float(np.hypot(*(state - relaxed))) / spread)
    print("\n| set | centre estimate | median error / section spread |")
    print("|---|---|---|")
    for name, by in errors.items():
        for how, vals in by.items():
            print(f"| {name} | {how} | {np.median(vals):.2f} |")


RATIO_EDGES = (0.25, 0.5, 0.8, 1.0, 1.25, 2.0, 4.0)
"""Bins of a phase's twin distance over its run's fault threshold (:func:`boundary`)."""


def boundary() -> None:
    import json

    from joblib import Parallel, delayed
    from sklearn.metrics import f1_score

    from gearfault.diagnosis.estimators import crack_arc_phases
    from gearfault.diagnosis.evaluate import load_sections
    from gearfault.diagnosis.modelfile import load_model
    from gearfault.diagnosis.scaling import phase_plane_scale
    from gearfault.simulator.dataset import load_dataset, simulate_run
    from gearfault.simulator.recipe import recipe_from_dict

    est = load_model(ROOT / "models" / "reference-hdbscan").estimator
    eps, z = float(est.eps_), int(est.strobes_per_revolution)
    ways = (
        ("committed rule", None, None),
        ("rule's centre, twin's extent", "rule", "extent"),
        ("twin's state, rule's metric and Eps", "twin", "eps"),
        ("twin's state, twin's extent", "twin", "extent"),
        ("twin's state, 2 × its section's amplitude", "twin", "section"),
    )
    print("phases judged wrong (20 points each) / the set's point macro F1 with those phases so\n")
    shares: list[list[str]] = []
    names: list[str] = []
    units: list[str] = []
    print("| set | sections | phases | " + " | ".join(w[0] for w in ways) + " |")
    print("|---|---|---|" + "---|" * len(ways))
    for name in ("reference", "heldout_operating", "heldout_depth"):
        data = load_sections(DATASETS / name)
        manifest = json.loads((DATASETS / name / "manifest.json").read_text())
        recipe = recipe_from_dict(manifest["recipe"])
        twins = {s.run_id: s for s in recipe.plan() if s.twin_run_id == s.run_id}
        done = Parallel(n_jobs=2)(delayed(simulate_run)(recipe, s) for s in twins.values())
        extent = {r.spec.run_id: np.asarray(r.scale) for r in done if r.ok}
        errors = np.zeros(len(ways), dtype=np.int64)
        sections = 0
        points = load_dataset(DATASETS / name).points
        points = points[
            (points["section"] == data.section) & points["run_id"].isin(data.runs.index)
        ].sort_values(["run_id", "strobe"], kind="stable")  # the rows of load_sections
        twin_distance = points["twin_distance"].to_numpy(dtype=np.float64)
        ratio_calls: list[tuple[float, bool]] = []
        unit_ratio: list[Any] = []
        diag = est.diagnose(data.X, data.groups)
        called = dict(zip(diag.section_ids, diag.section_labels, strict=True))
        relabelled = [np.asarray(diag.point_labels).copy() for _ in ways]
        for rid, run in data.runs.iterrows():
            twin = int(run["twin_run_id"])
            if run["run_label"] == "chaotic" or not bool(run["cracked"]) or twin not in extent:
                continue
            if int(data.runs.loc[twin, "period"]) != 1:
                continue
            rows = data.groups == rid
            prep = est._prepare(data.X[rows])
            if prep.avg.points.shape[0] != z or not prep.avg.tooth_locked:
                continue
            res = est._phase_result(prep, eps, est.noise_eps_)
            if res.distance is None:
                continue
            sections += 1
            centre, scale = phase_plane_scale(data.X[rows], float(est.rate_))
            means = prep.avg.points * scale + centre  # phase means [section units]
            twin_points = data.X[data.groups == twin]
            state = twin_points.mean(axis=0)
            periodic = ~res.fault
            rule_centre = np.median(means[periodic] if periodic.any() else means, axis=0)
            labels = data.y[rows]
            truth = np.array(
                [np.mean(labels[prep.avg.phase == k] == "fault") > 0.5 for k in range(z)]
            )
            threshold = float(run["fault_threshold"])
            for k in range(z):
                ratio = np.median(twin_distance[rows][prep.avg.phase == k]) / threshold
                ratio_calls.append((float(ratio), bool(res.fault[k])))
            _, twin_scale = phase_plane_scale(twin_points, float(est.rate_))
            unit_ratio.append(extent[twin] / (2.0 * twin_scale))
            for i, (_, where, unit) in enumerate(ways):
                if where is None:
                    flags = res.fault
                else:
                    c = rule_centre if where == "rule" else state
                    if unit == "eps":
                        dist = np.hypot(*((means - c) / scale).T)
                        flags = dist > eps
                    else:
                        e = extent[twin] if unit == "extent" else 2.0 * twin_scale
                        dist = (np.abs(means - c) / e).max(axis=1)
                        flags = dist > threshold
                    if est.crack_arc:  # the model's own arc rule, as in its column
                        flags = crack_arc_phases(flags, dist)
                errors[i] += int(np.count_nonzero(flags != truth))
                if called[rid] != "chaotic":
                    relabelled[i][rows] = np.where(flags, "fault", "periodic")[prep.avg.phase]
        f1 = [float(f1_score(data.y, lab, average="macro")) for lab in relabelled]
        cells = " | ".join(f"{int(e)} / {f:.4f}" for e, f in zip(errors, f1, strict=True))
        print(f"| {name} | {sections} | {sections * z} | {cells} |")
        if not ratio_calls:
            continue
        ratios, calls = (np.array(v) for v in zip(*ratio_calls, strict=True))
        bins = np.digitize(ratios, RATIO_EDGES, right=True)  # the labels: fault iff above
        shares.append(
            [
                f"{calls[bins == b].mean():.1%} of {int((bins == b).sum())}"
                if (bins == b).any()
                else "–"
                for b in range(len(RATIO_EDGES) + 1)
            ]
        )
        names.append(name)
        log_ratio = np.log(np.array(unit_ratio))
        units.append(
            " | ".join(
                f"{np.exp(np.median(log_ratio[:, j])):.3f} / {log_ratio[:, j].std():.3f}"
                for j in range(log_ratio.shape[1])
            )
        )
    edges = [f"{a:g}" for a in RATIO_EDGES]
    heads = [f"≤ {edges[0]}", *(f"{a}–{b}" for a, b in itertools.pairwise(edges)), f"> {edges[-1]}"]
    print(
        "\nphases the committed rule calls fault, by median twin distance / its run's threshold\n"
    )
    print("| set | " + " | ".join(heads) + " |")
    print("|---|" + "---|" * (len(RATIO_EDGES) + 1))
    for name, row in zip(names, shares, strict=True):
        print(f"| {name} | " + " | ".join(row) + " |")
    print("\nthe twin's extent over 2 × its section's phase-plane amplitude: median / log-sd\n")
    print("| set | position | velocity |")
    print("|---|---|---|")
    for name, cells in zip(names, units, strict=True):
        print(f"| {name} | {cells} |")


CONFIDENCE_EDGES = (0.5, 0.6, 0.7, 0.8, 0.9, 0.95, 0.99)
"""Bins of a confidence (:func:`calibration`); below the first, above the last."""


def _reliability(confidence: Any, right: Any) -> tuple[float, float, list[str]]:
    """ECE over :data:`CONFIDENCE_EDGES` bins, Brier score, and "right / n" per bin."""
    bins = np.digitize(confidence, CONFIDENCE_EDGES)
    ece, cells = 0.0, []
    for b in range(len(CONFIDENCE_EDGES) + 1):
        sel = bins == b
        if not sel.any():
            cells.append("–")
            continue
        ece += float(sel.mean()) * abs(float(confidence[sel].mean()) - float(right[sel].mean()))
        cells.append(f"{int(right[sel].sum())}/{int(sel.sum())}")
    brier = float(np.mean((confidence - right) ** 2))
    return ece, brier, cells


def _judged(est: Any, data: Any) -> dict[str, tuple[Any, Any]]:
    """(confidence, label right) of every point and every section of ``est``'s diagnosis."""
    d = est.diagnose(data.X, data.groups)
    truth = data.runs.loc[np.asarray(d.section_ids), "run_label"].to_numpy()
    return {
        "points": (np.asarray(d.point_confidence), np.asarray(d.point_labels) == data.y),
        "sections": (np.asarray(d.section_confidence), np.asarray(d.section_labels) == truth),
    }


def calibration(directory: str | None) -> None:
    from sklearn.isotonic import IsotonicRegression

    from gearfault.diagnosis.evaluate import load_sections
    from gearfault.diagnosis.modelfile import load_model

    paths = [DATASETS / n for n in ("heldout_operating", "heldout_depth", "heldout_noise")]
    if directory:
        paths += sorted(Path(directory).glob("fresh*_heldout_*"))
    edges = [f"{e:g}" for e in CONFIDENCE_EDGES]
    heads = [f"< {edges[0]}", *(f"{a}–{b}" for a, b in itertools.pairwise(edges)), f"≥ {edges[-1]}"]
    reliability, summary = [], []
    for model in ("hdbscan", "dbscan"):
        est = load_model(ROOT / "models" / f"reference-{model}").estimator
        maps = {
            kind: IsotonicRegression(y_min=0.0, y_max=1.0, out_of_bounds="clip").fit(
                conf, right.astype(np.float64)
            )
            for kind, (conf, right) in _judged(est, load_sections(DATASETS / "reference")).items()
        }
        for path in paths:
            for kind, (conf, right) in _judged(est, load_sections(path)).items():
                ece, brier, cells = _reliability(conf, right)
                ece_c, brier_c, _ = _reliability(maps[kind].predict(conf), right)
                reliability.append(
                    f"| {path.name} | {model} | {kind} | " + " | ".join(cells) + " |"
                )
                summary.append(
                    f"| {path.name} | {model} | {kind} | {ece:.4f} → {ece_c:.4f} | "
                    f"{brier:.4f} → {brier_c:.4f} |"
                )
    print("right labels / labels, by confidence\n")
    print("| set | model | kind | " + " | ".join(heads) + " |")
    print("|---|---|---|" + "---|" * len(heads))
    print("\n".join(reliability))
    print("\nas they are → through the isotonic map fitted on the reference set\n")
    print("| set | model | kind | ECE | Brier |")
    print("|---|---|---|---|---|")
    print("\n".join(summary))


def _reference_models() -> dict[str, Any]:
    """The committed reference estimators, HDBSCAN first."""
    from gearfault.diagnosis.modelfile import load_model

    return {
        m: load_model(ROOT / "models" / f"reference-{m}").estimator for m in ("hdbscan", "dbscan")
    }


def _relaxation_distances(est: Any, data: Any) -> tuple[Any, Any]:
    """Distances [Eps] of the relaxation centre and of the section median from the healthy
    twin's state, over the sections where the model measures from the relaxation centre and
    whose twin is period-1 (its mesh section is one state: the mean of its stored points)."""
    from gearfault.diagnosis.rules import relaxation_centre
    from gearfault.diagnosis.scaling import phase_plane_scale

    eps, relaxed, median = float(est.eps_), [], []
    for rid, run in data.runs.iterrows():
        twin = int(run["twin_run_id"])
        if run["run_label"] == "chaotic" or not bool(run["cracked"]):
            continue
        if twin not in data.runs.index or int(data.runs.loc[twin, "period"]) != 1:
            continue
        rows = data.groups == rid
        prep = est._prepare(data.X[rows])
        if not est._phase_result(prep, eps, est.noise_eps_).relaxed:
            continue
        centre = relaxation_centre(prep.avg.points)
        shift, scale = phase_plane_scale(data.X[rows], float(est.rate_))
        state = ((data.X[data.groups == twin] - shift) / scale).mean(axis=0)
        relaxed.append(float(np.hypot(*(centre - state))) / eps)
        median.append(float(np.hypot(*(np.median(prep.avg.points, axis=0) - state))) / eps)
    return np.array(relaxed), np.array(median)


def relaxation(directory: str | None) -> None:
    from gearfault.diagnosis.evaluate import load_sections

    models = _reference_models()
    print("distance from the healthy twin's state [Eps], HDBSCAN model's sections\n")
    print(
        "| set | sections | relaxation centre: median / 90 % | section median: median / 90 % "
        "| relaxation centre nearer | within 1 Eps: relaxation centre / median |"
    )
    print("|---|---|---|---|---|---|")
    for name in ("reference", "heldout_operating", "heldout_depth"):
        r, m = _relaxation_distances(models["hdbscan"], load_sections(DATASETS / name))
        print(
            f"| {name} | {r.size} | {np.median(r):.2f} / {np.quantile(r, 0.9):.1f} | "
            f"{np.median(m):.2f} / {np.quantile(m, 0.9):.1f} | {np.mean(r < m):.0%} | "
            f"{np.mean(r < 1):.0%} / {np.mean(m < 1):.0%} |"
        )
    _off_on("relaxation_centre", models, _study_paths(directory))


def _study_paths(directory: str | None) -> list[Path]:
    """The committed sets, then the fresh draws found in ``directory``."""
    paths = [
        DATASETS / n for n in ("reference", "heldout_operating", "heldout_depth", "heldout_noise")
    ]
    if directory:
        paths += sorted(Path(directory).glob("fresh*_heldout_*"))
    return paths


def _off_on(option: str, models: dict[str, Any], paths: list[Path]) -> None:
    """Point / section macro F1 of each model with the boolean ``option`` off and on (every
    fitted value kept), per set."""
    import copy

    from gearfault.diagnosis.evaluate import load_sections

    print(f"\npoint / section macro F1, {option} off → on\n")
    print("| set | " + " | ".join(m.upper() for m in models) + " |")
    print("|---|" + "---|" * len(models))
    for path in paths:
        data = load_sections(path)
        cells = []
        for est in models.values():
            off = copy.deepcopy(est).set_params(**{option: False})  # fitted values kept
            a, b = _score(off, data), _score(est, data)
            cells.append(
                f"{a['points']['macro_f1']:.4f} → {b['points']['macro_f1']:.4f} / "
                f"{a['sections']['macro_f1']:.4f} → {b['sections']['macro_f1']:.4f}"
            )
        print(f"| {path.name} | " + " | ".join(cells) + " |", flush=True)


def _moved_sections(option: str, before: str, after: str, directory: str | None) -> None:
    """Per set, the sections the HDBSCAN model calls ``before`` with the boolean ``option``
    off and ``after`` with it on, by physical label (q ≥ 1 mm and shallower cracks apart),
    and the other changes of the section call; then :func:`_off_on`."""
    import copy
    from collections import Counter

    from gearfault.diagnosis.evaluate import load_sections

    models = _reference_models()
    est = models["hdbscan"]
    off = copy.deepcopy(est).set_params(**{option: False})  # fitted values kept
    paths = _study_paths(directory)
    print(f"sections called {before} with {option} off and {after} with it on (HDBSCAN), by")
    print("physical label; other changes of the section call\n")
    print("| set | healthy | faulty, q ≥ 1 mm | faulty, q < 1 mm | chaotic | other changes |")
    print("|---|---|---|---|---|---|")
    for path in paths:
        data = load_sections(path)
        was = off.diagnose(data.X, data.groups)
        now = est.diagnose(data.X, data.groups)
        runs = data.runs.loc[np.asarray(now.section_ids)]
        truth = runs["run_label"].to_numpy().astype(str)
        deep = runs["crack_depth"].to_numpy(dtype=np.float64) >= 1e-3 - 1e-12
        moved = was.section_labels != now.section_labels
        named = moved & (was.section_labels == before) & (now.section_labels == after)
        count = Counter(
            f"{t} deep" if t == "faulty" and d else str(t)
            for t, d in zip(truth[named], deep[named], strict=True)
        )
        print(
            f"| {path.name} | {count['healthy']} | {count['faulty deep']} | {count['faulty']} | "
            f"{count['chaotic']} | {int(np.sum(moved & ~named))} |",
            flush=True,
        )
    _off_on(option, models, paths)


def chaos_ceiling() -> None:
    """The committed chaos rule against the same rule fitted on each held-out set itself."""
    from gearfault.diagnosis.evaluate import load_sections
    from gearfault.diagnosis.inputs import split_sections
    from gearfault.diagnosis.modelfile import load_model
    from gearfault.diagnosis.rules import fit_chaos_rule, section_descriptors
    from gearfault.diagnosis.scaling import scale_section

    est = load_model(ROOT / "models" / "reference-hdbscan").estimator
    print(
        "\n| set | chaos rule | τ_r / τ_d / τ_h | chaotic sections recognised | "
        "regular sections called chaotic |"
    )
    print("|---|---|---|---|---|")
    for name in ("reference", "heldout_operating", "heldout_depth", "heldout_noise"):
        data = load_sections(DATASETS / name)
        secs = split_sections(data.X.shape[0], data.groups, min_rows=5)
        descs = [
            section_descriptors(
                scale_section(data.X[sl], est.scaling_, est.rate_),
                int(data.strobes_per_revolution),
                max_revolution_lag=est.max_revolution_lag,
                embedding=est.embedding,
            )[0]
            for sl in secs.slices()
        ]
        chaotic = np.array([bool(data.runs.loc[sid, "chaotic"]) for sid in secs.ids])
        oracle, _ = fit_chaos_rule(descs, chaotic)
        for how, rule in (("committed", est.chaos_rule_), ("fitted on this set", oracle)):
            called = np.array([rule.is_chaotic(d) for d in descs])
            print(
                f"| {name} | {how} | {rule.recurrence_threshold:.3f} / "
                f"{rule.determinism_threshold:.3f} / {rule.divergence_threshold:.3f} | "
                f"{int((called & chaotic).sum())}/{int(chaotic.sum())} | "
                f"{int((called & ~chaotic).sum())}/{int((~chaotic).sum())} |"
            )


def _score(est: Any, data: Any) -> dict[str, Any]:
    """Every metric of ``est``'s diagnosis of ``data`` (:func:`score_predictions`)."""
    from gearfault.diagnosis.evaluate import Prediction, score_predictions

    d = est.diagnose(data.X, data.groups)
    return score_predictions(
        data, Prediction(d.point_labels, np.asarray(d.section_ids, np.int64), d.section_labels)
    )


def _target_rates(scores: dict[str, Any]) -> str:
    """q ≥ 1 mm found, false alarms and chaos recognised, as table cells."""
    from gearfault.diagnosis.evaluate import format_rate

    r = scores["rates"]
    return " | ".join(
        format_rate(r[key])
        for key in ("large_crack_detection", "false_alarm_faulty", "chaos_recognition")
    )


def _scores(est: Any, data: Any) -> str:
    s = _score(est, data)
    return f"{s['points']['macro_f1']:.3f} | {_target_rates(s)}"


def noise_training() -> None:
    import copy
    from dataclasses import replace

    from gearfault.diagnosis import rules
    from gearfault.diagnosis.estimators import HDBSCANDiagnoser
    from gearfault.diagnosis.evaluate import add_measurement_noise, load_sections
    from gearfault.diagnosis.scaling import scale_section

    reference = load_sections(DATASETS / "reference")
    tests = [
        load_sections(DATASETS / n) for n in ("heldout_operating", "heldout_depth", "heldout_noise")
    ]
    print("| training | set | point macro F1 | q ≥ 1 mm found | false alarms | chaos recognised |")
    print("|---|---|---|---|---|---|")
    clean = HDBSCANDiagnoser(strobes_per_revolution=21).fit(
        reference.X, reference.y, reference.groups
    )
    for t in tests:
        print(f"| reference as is | {t.name} | {_scores(clean, t)} |")
    for snrs in ((40.0, 30.0), (30.0, 20.0)):
        parts = [reference]
        for i, snr in enumerate(snrs):
            noisy = add_measurement_noise(reference, snr, seed=100 + i)
            shift = (i + 1) * 100_000  # distinct section ids for the noisy copies
            parts.append(replace(noisy, groups=noisy.groups + shift))
        X = np.vstack([p.X for p in parts])
        y = np.concatenate([p.y for p in parts])
        g = np.concatenate([p.groups for p in parts])
        whole = HDBSCANDiagnoser(strobes_per_revolution=21).fit(X, y, g)
        descs, chaotic = [], []
        for gid in np.unique(g):
            rows = g == gid
            u = scale_section(X[rows], clean.scaling_, clean.rate_)
            descs.append(rules.section_descriptors(u, 21)[0])
            chaotic.append(bool(np.any(y[rows] == "chaotic")))
        rule_only = copy.deepcopy(clean)  # the clean model with the augmented chaos rule
        rule_only.chaos_rule_ = rules.fit_chaos_rule(descs, np.array(chaotic))[0]
        tag = " + ".join(f"{s:g} dB" for s in snrs)
        for label, est in ((f"+ {tag}, whole model", whole), (f"+ {tag}, chaos rule", rule_only)):
            for t in tests:
                print(f"| {label} | {t.name} | {_scores(est, t)} |")


FRESH_SEED = 720_240_518
"""Seed of the first fresh draw of ``heldout_operating`` (:func:`fresh`)."""


def fresh(draws: int, directory: str | None, first: int = 1) -> None:
    import dataclasses
    import shutil
    import tempfile

    from gearfault.diagnosis.evaluate import load_sections
    from gearfault.simulator.dataset import generate_dataset
    from gearfault.simulator.recipe import load_recipe

    root = Path(directory) if directory else Path(tempfile.mkdtemp(prefix="gearfault-fresh-"))
    models = _reference_models()
    names = ("heldout_operating", "heldout_depth", "heldout_noise")
    print(
        "| draw | set | seed | model | point macro F1 | section macro F1 | q ≥ 1 mm found | "
        "false alarms | chaos recognised |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    f1: dict[tuple[str, str], list[float]] = {}
    try:
        for k in range(first, first + draws):
            for i, name in enumerate(names):
                seed = FRESH_SEED + 3 * (k - 1) + i
                recipe = load_recipe(DATASETS / f"{name}.toml")
                recipe = dataclasses.replace(recipe, seed=seed, name=f"fresh{k}_{name}")
                out = root / f"fresh{k}_{name}"
                generate_dataset(recipe, out, progress=False)
                data = load_sections(out)
                for model, est in models.items():
                    sc = _score(est, data)
                    f1.setdefault((name, model), []).append(sc["points"]["macro_f1"])
                    print(
                        f"| {k} | {name} | {seed} | {model} | {sc['points']['macro_f1']:.4f} | "
                        f"{sc['sections']['macro_f1']:.4f} | {_target_rates(sc)} |",
                        flush=True,
                    )
    finally:
        if directory is None:
            shutil.rmtree(root, ignore_errors=True)
    print("\n| set | model | draws | mean point macro F1 | sd | lowest | highest |")
    print("|---|---|---|---|---|---|---|")
    for (name, model), values in f1.items():
        v = np.array(values)
        sd = float(v.std(ddof=1)) if v.size > 1 else float("nan")
        print(
            f"| {name} | {model} | {v.size} | {v.mean():.4f} | {sd:.4f} | {v.min():.4f} | "
            f"{v.max():.4f} |"
        )


def timing() -> None:
    from scipy.spatial.distance import cdist
    from sklearn.cluster import DBSCAN

    from gearfault.diagnosis.estimators import (
        DBSCANDiagnoser,
        HDBSCANDiagnoser,
        dbscan_precomputed,
    )
    from gearfault.diagnosis.evaluate import load_sections

    data = load_sections(DATASETS / "reference")
    test = load_sections(DATASETS / "heldout_operating")
    for cls in (DBSCANDiagnoser, HDBSCANDiagnoser):
        best_fit, best_pred = np.inf, np.inf
        for _ in range(2):
            t0 = time.perf_counter()
            est = cls(strobes_per_revolution=21).fit(data.X, data.y, data.groups)
            best_fit = min(best_fit, time.perf_counter() - t0)
            t0 = time.perf_counter()
            est.diagnose(test.X, test.groups)
            best_pred = min(best_pred, time.perf_counter() - t0)
        n_sec = np.unique(test.groups).size
        n_fit = np.unique(data.groups).size
        print(
            f"{cls.__name__}: fit on {n_fit} sections {best_fit:.2f} s; diagnose {n_sec} "
            f"sections {best_pred:.2f} s = {1e3 * best_pred / n_sec:.1f} ms per section"
        )
    # per-section DBSCAN on averaged revolutions: own precomputed vs scikit-learn
    est = DBSCANDiagnoser(strobes_per_revolution=21).fit(data.X, data.y, data.groups)
    revs = []
    for sid in np.unique(data.groups)[:128]:
        prep = est._prepare(data.X[data.groups == sid])
        revs.append(prep.avg.points)
    for label, fn in (
        ("dbscan_precomputed", lambda p: dbscan_precomputed(cdist(p, p), 2e-3, 5)),
        (
            "sklearn DBSCAN (precomputed)",
            lambda p: DBSCAN(eps=2e-3, min_samples=5, metric="precomputed").fit(cdist(p, p)),
        ),
        (
            "sklearn DBSCAN (brute)",
            lambda p: DBSCAN(eps=2e-3, min_samples=5, algorithm="brute").fit(p),
        ),
    ):
        best = np.inf
        for _ in range(3):
            t0 = time.perf_counter()
            for p in revs:
                fn(p)
            best = min(best, time.perf_counter() - t0)
        print(f"{label}: {1e6 * best / len(revs):.0f} µs per averaged revolution")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--study", action="store_true")
    parser.add_argument(
        "--splits",
        nargs="+",
        default=[
            "grouped:5",
            "region:backlash",
            "region:speed",
            "region:mesh_damping_ratio",
            "depth",
            "noise:40,30,20",
            "heldout_operating",
            "heldout_depth",
            "heldout_noise",
        ],
    )
    parser.add_argument("--real", action="store_true")
    parser.add_argument("--detectability", action="store_true")
    parser.add_argument("--spectral-chaos", action="store_true")
    parser.add_argument("--ceiling", action="store_true")
    parser.add_argument("--boundary", action="store_true")
    parser.add_argument("--calibration", action="store_true")
    parser.add_argument("--relaxation", action="store_true")
    parser.add_argument("--revolution-profile", action="store_true")
    parser.add_argument("--torus-map", action="store_true")
    parser.add_argument("--noise-training", action="store_true")
    parser.add_argument("--fresh", type=int, default=0, metavar="K")
    parser.add_argument("--first-draw", type=int, default=1, metavar="J")
    parser.add_argument("--fresh-dir", metavar="DIR")
    parser.add_argument("--timing", action="store_true")
    args = parser.parse_args()
    warnings.filterwarnings("ignore", category=RuntimeWarning)
    if args.study:
        study(args.splits)
    if args.real:
        real()
    if args.detectability:
        detectability()
    if args.spectral_chaos:
        spectral_chaos()
    if args.ceiling:
        ceiling()
        chaos_ceiling()
    if args.boundary:
        boundary()
    if args.noise_training:
        noise_training()
    if args.fresh < 0:
        parser.error(f"--fresh must be ≥ 0 draws, got {args.fresh}")
    if args.fresh:
        if args.first_draw < 1:
            parser.error(f"--first-draw must be ≥ 1, got {args.first_draw}")
        fresh(args.fresh, args.fresh_dir, args.first_draw)
    # after --fresh, so that they see the draws just made
    studies = (args.calibration, args.relaxation, args.revolution_profile, args.torus_map)
    if any(studies) and args.fresh_dir:
        if not any(Path(args.fresh_dir).glob("fresh*_heldout_*")):
            parser.error(f"--fresh-dir {args.fresh_dir} holds no fresh*_heldout_* sets")
    if args.calibration:
        calibration(args.fresh_dir)
    if args.relaxation:
        relaxation(args.fresh_dir)
    if args.revolution_profile:
        _moved_sections("revolution_profile", "faulty", "healthy", args.fresh_dir)
    if args.torus_map:
        _moved_sections("torus_map", "healthy", "faulty", args.fresh_dir)
    if args.timing:
        timing()


if __name__ == "__main__":
    main()
