"""``gearfault train``: fit a DBSCAN or HDBSCAN diagnoser and write a model file with its card.

Two kinds of training data:

* ``--data DIR`` — a labelled dataset (``gearfault dataset generate``): the points of one
  section kind, judged section by section (``reference="section"``); the physical labels tune
  Eps, the chaos rule and the share threshold, unless ``--healthy-only``: then only the
  healthy twins (q = 0, regular motion) are used and their labels are not (the seed paper's
  training on healthy sections);
* ``--recordings FILE …`` — healthy measured recordings: window features (one point per
  window), the healthy density of the training windows (``reference="healthy"``).

``--heldout DIR`` (repeatable) scores the fitted model on held-out datasets and writes the
scores into the model card.
"""

from __future__ import annotations

import argparse

NAME = "train"
HELP = "fit a DBSCAN/HDBSCAN diagnoser on a dataset or healthy recordings; write a model file"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Flags of ``gearfault train``."""
    src = parser.add_mutually_exclusive_group(required=True)
    src.add_argument("--data", metavar="DIR", help="labelled dataset directory")
    src.add_argument(
        "--recordings", nargs="+", metavar="FILE", help="healthy recordings (window features)"
    )
    parser.add_argument("--method", choices=("dbscan", "hdbscan"), required=True)
    parser.add_argument(
        "--out", required=True, metavar="MODEL", help="model name: writes MODEL.json + MODEL.npz"
    )
    parser.add_argument(
        "--section",
        choices=("mesh", "revolution"),
        default="mesh",
        help="section kind (--data); only mesh sections can be diagnosed (revolution is refused, "
        "with the reason)",
    )
    parser.add_argument(
        "--healthy-only",
        action="store_true",
        help="train on the healthy twins only, without labels (the paper's training)",
    )
    parser.add_argument(
        "--heldout", action="append", default=[], metavar="DIR", help="held-out dataset to score"
    )
    parser.add_argument(
        "--false-alarm-rate", type=float, metavar="A", help="false-alarm target (default 0.01)"
    )
    parser.add_argument(
        "--eps",
        type=float,
        metavar="E",
        help="fix Eps instead of searching it [dimensionless: in the diagnoser's scaled "
        "coordinates]",
    )
    g = parser.add_argument_group("recordings (window features)")
    g.add_argument(
        "--features",
        metavar="COLS",
        help="comma-separated feature columns (default a1.sideband_level_factor,a1.sideband_index)",
    )
    g.add_argument("--teeth", type=int, metavar="Z", help="mesh order per period (default 160)")
    g.add_argument(
        "--sideband-spacing", type=int, metavar="ORDERS", help="sideband spacing (default 5)"
    )
    g.add_argument(
        "--window-revs", type=int, metavar="N", help="revolutions per window (default 4)"
    )
    g.add_argument("--channels", nargs="+", metavar="CH", help="channel names (default a1)")
    g.add_argument(
        "--rpm",
        type=float,
        metavar="RPM",
        help="known shaft speed of every recording [r/min]: revolutions from the speed "
        "(default: the period is estimated from the signal)",
    )
    g.add_argument(
        "--fs",
        type=float,
        metavar="HZ",
        help="sampling rate [Hz] for --rpm (default: the rate each file states, e.g. a CSV "
        "time column)",
    )
    g.add_argument(
        "--min-period",
        type=float,
        metavar="SAMPLES",
        help="period estimate: shortest period searched (default 320)",
    )
    g.add_argument(
        "--max-period",
        type=float,
        metavar="SAMPLES",
        help="period estimate: longest period searched (default: a third of the record)",
    )
    g.add_argument(
        "--track-mesh-phase",
        action="store_true",
        help="follow the shaft angle through the phase of the mesh tone (tacholess order "
        "tracking, for a drifting speed), around --rpm or the estimated period",
    )
    g.add_argument("--no-log", action="store_true", help="use the features without logarithm")


def _estimator(args: argparse.Namespace, **kw: object) -> object:
    from gearfault.diagnosis.estimators import DBSCANDiagnoser, HDBSCANDiagnoser

    if args.false_alarm_rate is not None:
        kw["false_alarm_rate"] = args.false_alarm_rate
    if args.eps is not None:
        kw["eps"] = args.eps
    cls = DBSCANDiagnoser if args.method == "dbscan" else HDBSCANDiagnoser
    return cls(**kw)  # type: ignore[arg-type]


def run(args: argparse.Namespace) -> int:
    """Fit, score the held-out sets, write the model."""
    from gearfault.cli.common import RECORDING_FLAGS, parameter_flags

    own = ("teeth", "window_revolutions", "sideband_spacing")  # the recording flags train has
    flags = {k: RECORDING_FLAGS[k] for k in own}
    flags.update({"eps": "--eps", "false_alarm_rate": "--false-alarm-rate"})
    with parameter_flags(flags):
        return _run(args)


def _run(args: argparse.Namespace) -> int:
    from pathlib import Path

    import numpy as np

    from gearfault import __version__
    from gearfault.cli.common import checked_output_file, refuse_overwriting
    from gearfault.diagnosis.modelfile import check_section_input, model_paths, save_model

    if not str(args.out) or str(args.out).endswith(("/", "\\")) or Path(args.out).is_dir():
        raise ValueError(
            f"--out {str(args.out)!r}: give a model name (MODEL writes MODEL.json + MODEL.npz), "
            "not a directory"
        )
    inputs = [*(args.recordings or ()), args.data, *args.heldout]
    for path in model_paths(args.out):  # both files, before the fit: never one without the other
        checked_output_file(str(path), "--out")
        refuse_overwriting("--out", path, inputs, shown=f"{args.out} (writes {path})")
    if args.recordings is not None:
        for flag, given in (
            ("--section", args.section != "mesh"),
            ("--healthy-only", args.healthy_only),
            ("--heldout", bool(args.heldout)),
        ):
            if given:
                raise ValueError(
                    f"{flag} applies to --data (Poincaré sections); a recordings model is "
                    "trained on healthy windows; judge recordings with `gearfault diagnose`"
                )
        seen: dict[Path, str] = {}
        for given_path in args.recordings:
            key = Path(given_path).resolve()
            if key in seen:  # its windows would count twice in the healthy reference
                raise ValueError(
                    f"--recordings: {str(given_path)!r} is given twice (as {seen[key]!r} too); "
                    "each recording may be given once"
                )
            seen[key] = str(given_path)
    if args.data is not None and args.section == "revolution":
        raise ValueError(
            "--section revolution: a revolution section cannot show a crack (a steady cracked "
            "run is one fixed point there), and one strobe per revolution (20 per run in the "
            "committed sets) is too few for the chaos rule (training balanced accuracy 0.545 on "
            "datasets/reference; 25 of 102 healthy heldout_operating runs called faulty); train "
            "on mesh sections"
        )
    for held in args.heldout:
        if not Path(held).is_dir():
            raise ValueError(f"--heldout {held!r}: no such dataset directory")

    card: dict[str, object] = {"created_with": f"gearfault {__version__}", "method": args.method}
    if args.data is not None:
        given = [f for f, v in (("--rpm", args.rpm), ("--fs", args.fs),
                                ("--min-period", args.min_period),
                                ("--max-period", args.max_period),
                                ("--track-mesh-phase", args.track_mesh_phase or None),
                                ("--features", args.features), ("--teeth", args.teeth),
                                ("--sideband-spacing", args.sideband_spacing),
                                ("--window-revs", args.window_revs),
                                ("--channels", args.channels), ("--no-log", args.no_log or None))
                 if v is not None]  # fmt: skip
        if given:
            raise ValueError(
                f"{given[0]} applies to --recordings (window features); a dataset's sections "
                "need no windows or revolutions"
            )
        from gearfault.diagnosis.evaluate import (
            EstimatorMethod,
            load_sections,
            score_predictions,
        )

        data = load_sections(args.data, args.section)
        if args.healthy_only:
            runs = data.runs
            twins = runs.index[(runs["crack_depth"] == 0) & ~runs["chaotic"].astype(bool)]
            if twins.empty:
                raise ValueError(f"{args.data} has no regular healthy twin to train on")
            data = data.subset(twins.to_numpy())
        input_spec = {
            "kind": "section",
            "section": args.section,
            "coordinates": list(data.coordinates),
            "strobes_per_revolution": data.strobes_per_revolution,
        }
        trained_sections = data.section_digests()
        heldout_sets = []  # read and checked before the fit: a damaged one costs no fitting time
        for held in args.heldout:
            test = load_sections(held, args.section)
            check_section_input(
                input_spec,
                test.coordinates,
                test.strobes_per_revolution,
                f"--heldout {held}",
                trained=f"--data {args.data} has",
            )
            if test.fingerprint and test.fingerprint == data.fingerprint:
                raise ValueError(
                    f"--heldout {held}: made by the recipe of --data {args.data} (recipe SHA-256 "
                    f"{data.fingerprint[:12]}…), so it holds the training runs; a held-out set "
                    "shares no run with training"
                )
            shared = test.shared_sections(trained_sections)
            total = len(test.run_ids)
            if shared == total:
                raise ValueError(
                    f"--heldout {held}: all {total} of its sections are sections of --data "
                    f"{args.data} (the training runs); a held-out set shares no run with training"
                )
            if shared:  # e.g. noise-free healthy twins at an operating point both sets hold
                print(
                    f"note: --heldout {held}: {shared} of its {total} sections are identical "
                    f"to sections of --data {args.data} (the same deterministic runs); its "
                    "scores are partly in-sample"
                )
            heldout_sets.append(test)
        est = _estimator(args, strobes_per_revolution=data.strobes_per_revolution)
        labels = None if args.healthy_only else data.y
        est.fit(data.X, labels, data.groups)  # type: ignore[attr-defined]
        card["training_data"] = {
            "path": str(args.data),
            "dataset_recipe_sha256": data.fingerprint,
            "points_sha256": data.digest(),
            "section_sha256_16": sorted(trained_sections),  # which runs were trained on
            "n_points": int(data.X.shape[0]),
            "n_sections": int(np.unique(data.groups).size),
            "labels_used": not args.healthy_only,
            "healthy_twins_only": bool(args.healthy_only),
        }
        scores: dict[str, object] = {}
        method = EstimatorMethod(lambda: est)
        method.estimator = est
        for test in heldout_sets:
            m = score_predictions(test, method.predict(test))
            scores[test.name] = _summary(m)
        card["heldout_scores"] = scores
    else:
        from gearfault.diagnosis.realdata import DEFAULT_FEATURES, recording_windows

        features = tuple(args.features.split(",")) if args.features else DEFAULT_FEATURES
        options = recording_options(args)
        est = _estimator(args, reference="healthy")
        need = int(est.get_params()["min_samples"])  # type: ignore[attr-defined]
        parts, groups, periods = [], [], []
        for k, path in enumerate(args.recordings):
            frame = recording_windows(path, options)
            if len(frame) < need:
                raise ValueError(
                    f"{path} gives {len(frame)} window(s) of {options['window_revolutions']} "
                    f"revolutions; training needs at least min_samples = {need} per recording "
                    "(lower --window-revs or give longer recordings)"
                )
            periods.append(float(frame["period_samples"].mean()))
            print(f"  {path}: {len(frame)} windows, revolution period {periods[-1]:.6g} samples")
            missing = [c for c in features if c not in frame.columns]
            if missing:
                raise ValueError(
                    f"{path}: feature columns {missing} not computed; have "
                    f"{sorted(frame.columns)[:6]} …"
                )
            x = frame[list(features)].to_numpy(dtype=np.float64)
            if not args.no_log:
                if np.any(x <= 0):
                    raise ValueError(f"{path}: non-positive feature values; use --no-log")
                x = np.log(x)
            parts.append(x)
            groups.append(np.full(x.shape[0], k))
        X = np.vstack(parts)
        est.fit(X, None, np.concatenate(groups))  # type: ignore[attr-defined]
        input_spec = {
            "kind": "features",
            "feature_columns": list(features),
            "log_features": not args.no_log,
            "recording_options": options,
        }
        import hashlib

        card["training_data"] = {
            "recordings": [str(p) for p in args.recordings],
            "points_sha256": hashlib.sha256(np.ascontiguousarray(X).tobytes()).hexdigest(),
            "n_points": int(X.shape[0]),
            "n_sections": len(args.recordings),
            "windows_per_recording": [int(g.size) for g in groups],
            "period_samples": periods,
            "labels_used": False,
        }
        card["heldout_scores"] = {}
    card["hyper_parameters"] = est.get_params()  # type: ignore[attr-defined]
    scalars, _ = est.fitted_state()  # type: ignore[attr-defined]
    card["fitted"] = {
        k: scalars[k]
        for k in (
            "eps_",
            "noise_eps_",
            "section_fault_share_",
            "chaos_rule_",
            "relaxation_noise_limit_",
            "relaxation_training_sections_",
            "fit_notes_",
        )
        if k in scalars
    }
    json_path, npz_path = save_model(args.out, est, input_spec=input_spec, card=card)
    print(f"model written: {json_path} + {npz_path.name}")
    heldout = card.get("heldout_scores", {})
    assert isinstance(heldout, dict)
    for name, s in heldout.items():
        print(
            f"  held-out {name}: point macro F1 {s['point_macro_f1']:.3f}, section macro F1 "
            f"{s['section_macro_f1']:.3f}"
        )
    return 0


def recording_options(args: argparse.Namespace) -> dict[str, object]:
    """The window-feature options of ``--recordings`` (stored in the model file).

    A known speed (``--rpm``, with ``--fs`` or the sampling rate every file states) gives
    ``revolution_source = "speed"``; otherwise the period is estimated in
    ``[--min-period, --max-period]`` samples.  ``--track-mesh-phase`` gives
    ``revolution_source = "mesh-phase"`` around either.  Keys of
    :data:`gearfault.diagnosis.realdata.RECORDING_OPTIONS`.
    """
    from gearfault.cli._speed import (
        checked_fs,
        checked_period_bracket,
        rpm_to_shaft_frequency,
        stated_sampling_rate,
    )
    from gearfault.diagnosis.realdata import RECORDING_OPTIONS

    options: dict[str, object] = {
        key: RECORDING_OPTIONS[key] if value is None else value
        for key, value in (
            ("teeth", args.teeth),
            ("sideband_spacing", args.sideband_spacing),
            ("window_revolutions", args.window_revs),
            ("channels", list(args.channels or RECORDING_OPTIONS["channels"])),
        )
    }
    fs = checked_fs(args.fs)
    if args.rpm is None:  # (a sampling rate then only converts the period to a frequency)
        low, high = checked_period_bracket(
            320.0 if args.min_period is None else args.min_period, args.max_period
        )
        kind = "mesh-phase" if args.track_mesh_phase else "estimate"
        options.update(revolution_source=kind, min_period=low, max_period=high, fs=fs)
        return options
    shaft_frequency = rpm_to_shaft_frequency(args.rpm)
    for flag, value in (("--min-period", args.min_period), ("--max-period", args.max_period)):
        if value is not None:
            raise ValueError(
                f"{flag} brackets the period estimate; with --rpm the period is "
                "fs·60/rpm samples (leave it out)"
            )
    for path in args.recordings:  # every recording has a rate, and the speed fits it
        rate = fs if fs is not None else stated_sampling_rate(path)
        if rate is None:
            raise ValueError(
                f"--rpm needs the sampling rate: {path} states none (no time column, WAV "
                "header or fs entry); give --fs HZ"
            )
        rpm_to_shaft_frequency(args.rpm, fs=rate)
    kind = "mesh-phase" if args.track_mesh_phase else "speed"
    options.update(revolution_source=kind, shaft_frequency=shaft_frequency, fs=fs)
    return options


def _summary(m: dict[str, object]) -> dict[str, object]:
    pts = m["points"]
    secs = m["sections"]
    assert isinstance(pts, dict) and isinstance(secs, dict)
    return {
        "point_accuracy": pts["accuracy"],
        "point_macro_f1": pts["macro_f1"],
        "point_f1": pts["f1"],
        "adjusted_rand_index": pts["adjusted_rand_index"],
        "section_accuracy": secs["accuracy"],
        "section_macro_f1": secs["macro_f1"],
        "large_crack_detection": m["large_crack_detection"],
        "smallest_depth_detected_90_mm": m["smallest_depth_detected_90_mm"],
        "false_alarm_faulty": m["false_alarm_faulty"],
        "chaos_recognition": m["chaos_recognition"],
        "rates_with_counts": m["rates"],
    }
