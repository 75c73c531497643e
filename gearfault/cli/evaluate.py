"""``gearfault evaluate``: score a model on a dataset; exit 1 under ``--min-macro-f1`` or
``--min-section-macro-f1``.

``--split heldout`` (default) scores the model as it is on ``--data`` (a set it was not trained
on).  The other splits refit the model's hyper-parameters on part of ``--data`` and score the
rest (``grouped[:K]``, ``region:PARAM[:LOW|HIGH]``, ``depth``, ``noise:SNR,…``; see
:mod:`gearfault.diagnosis.evaluate`); ``--baselines`` adds k-means, the sideband threshold and
gradient boosting on the same splits.  The bar applies to the model's per-point macro F1 (the
lowest over split parts and noise levels).
"""

from __future__ import annotations

import argparse

from gearfault.cli.common import check_outputs, refuse_overwriting_inputs

NAME = "evaluate"
HELP = (
    "score a model on a dataset (held out, or refit on splits); fail under --min-macro-f1 or "
    "--min-section-macro-f1"
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Flags of ``gearfault evaluate``."""
    parser.add_argument("--model", required=True, metavar="MODEL", help="model file (MODEL.json)")
    parser.add_argument("--data", required=True, metavar="DIR", help="dataset directory")
    parser.add_argument(
        "--split",
        default="heldout",
        metavar="SPEC",
        help="heldout (default), grouped[:K], region:PARAM[:LOW|HIGH], depth, "
        "noise:SNR,… (SNR in dB)",
    )
    parser.add_argument("--baselines", action="store_true", help="also run the three baselines")
    parser.add_argument(
        "--train-data", metavar="DIR", help="training set for the baselines with --split heldout"
    )
    parser.add_argument(
        "--min-macro-f1", type=float, metavar="X", help="exit 1 when the point macro F1 is below X"
    )
    parser.add_argument(
        "--min-section-macro-f1",
        type=float,
        metavar="X",
        help="exit 1 when the section (healthy / faulty / chaotic) macro F1 is below X",
    )
    parser.add_argument("--json", metavar="FILE", help="write every metric as JSON")


def run(args: argparse.Namespace) -> int:
    """Evaluate and print the Markdown report."""
    check_outputs(args, json=(".json",))

    import json
    import sys

    from sklearn.base import clone

    from gearfault.diagnosis.baselines import (
        GradientBoostingBaseline,
        KMeansBaseline,
        SidebandThreshold,
    )
    from gearfault.diagnosis.evaluate import (
        EstimatorMethod,
        evaluate_methods,
        format_report,
        load_sections,
        make_splits,
        score_predictions,
    )
    from gearfault.diagnosis.modelfile import load_model, model_paths
    from gearfault.fileio import atomic_write_text

    for flag, bar in (
        ("--min-macro-f1", args.min_macro_f1),
        ("--min-section-macro-f1", args.min_section_macro_f1),
    ):
        if bar is not None and not 0.0 <= bar <= 1.0:
            raise ValueError(f"{flag} = {bar:g} is out of range; allowed [0, 1]")
    inputs = [*model_paths(args.model), args.data, *([args.train_data] if args.train_data else [])]
    refuse_overwriting_inputs(args, ("json",), inputs)
    model = load_model(args.model)
    if model.input.get("kind") != "section":
        raise ValueError(
            f"model {model.path} was trained on window features of recordings; evaluate needs "
            "a section model (use gearfault diagnose on recordings)"
        )
    data = load_sections(args.data, str(model.input.get("section", "mesh")))
    model.check_sections(data.coordinates, data.strobes_per_revolution, f"dataset {args.data}")
    name = type(model.estimator).__name__.replace("Diagnoser", "")
    baselines = {
        "k-means": KMeansBaseline(),
        "sideband threshold": SidebandThreshold(),
        "gradient boosting": GradientBoostingBaseline(),
    }
    if args.train_data and not (args.baselines and args.split == "heldout"):
        raise ValueError(
            "--train-data is the baselines' training set with --split heldout; give --baselines "
            "(other splits train the baselines on their own training part)"
        )
    if args.split == "heldout":
        fitted = EstimatorMethod(lambda: model.estimator)
        fitted.estimator = model.estimator
        trained_on = model.card.get("training_data") or {}
        own = bool(data.fingerprint) and data.fingerprint == trained_on.get("dataset_recipe_sha256")
        trained_sections = trained_on.get("section_sha256_16")
        shared = data.shared_sections(trained_sections) if isinstance(trained_sections, list) else 0
        total = len(data.run_ids)
        if own or shared == total or data.digest() == trained_on.get("points_sha256"):
            # the same runs: this is no held-out score, whatever the recipe is called
            print(
                f"note: {args.data} holds the runs the model was trained on (recipe SHA-256 "
                f"{data.fingerprint[:12]}…): these are in-sample scores, not held-out ones"
            )
            title = f"in-sample {data.name} (training runs)"
        elif shared:
            print(
                f"note: {shared} of the {total} sections of {args.data} are sections the model "
                "was trained on: these scores are partly in-sample"
            )
            title = f"partly in-sample {data.name} ({shared} of {total} sections trained on)"
        else:
            title = f"held-out {data.name}"
        results = {title: {"clean": {name: score_predictions(data, fitted.predict(data))}}}
        if args.baselines:
            if not args.train_data:
                raise ValueError("--baselines with --split heldout needs --train-data DIR")
            train = load_sections(args.train_data, data.section)
            model.check_sections(
                train.coordinates, train.strobes_per_revolution, f"--train-data {args.train_data}"
            )
            extra = evaluate_methods(baselines, train, [], test_data=data)
            for key, by_snr in extra.items():
                results[title]["clean"].update(by_snr["clean"])
                del key
    else:
        methods: dict[str, object] = {
            name: EstimatorMethod(lambda: clone(model.estimator)),
        }
        if args.baselines:
            methods.update(baselines)
        try:
            splits = make_splits(data, args.split)
        except ValueError as exc:
            raise ValueError(f"--split {args.split}: {exc}") from exc
        results = evaluate_methods(methods, data, splits)
    print(format_report(results), end="")
    if args.json:
        atomic_write_text(args.json, json.dumps(results, indent=2, default=float) + "\n")
    below = False
    for level, what, bar in (
        ("points", "point", args.min_macro_f1),
        ("sections", "section", args.min_section_macro_f1),
    ):
        worst = min(
            by_method[name][level]["macro_f1"]
            for by_snr in results.values()
            for by_method in by_snr.values()
        )
        print(f"{name} {what} macro F1 (lowest over parts): {worst:.4f}")
        if bar is not None and worst < bar:
            print(
                f"gearfault: {name} {what} macro F1 {worst:.4f} is below the bar {bar:.4f}",
                file=sys.stderr,
            )
            below = True
    return 1 if below else 0
