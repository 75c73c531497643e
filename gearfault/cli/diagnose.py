"""``gearfault diagnose``: label a signal file, a response file or a dataset with a model.

INPUT may be

* a dataset directory (``manifest.json``): every run's section (the model's section kind),
  printed with the dataset's own run label beside the diagnosis;
* a response file (``.npz`` written by ``gearfault simulate``): its mesh-strobe section in the
  model's coordinates;
* a recording (``.csv``, ``.csv.gz``, ``.wav``, ``.npy``, ``.npz`` or ``.mat`` of channels):
  window features as the model was trained on (models trained with ``--recordings``); one
  point per window.

Prints one row per section (and per window for recordings); ``--csv``/``--json`` write the
table, ``--plot`` the cluster figure (sections) like the paper's Figs. 22–23.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from gearfault.cli.common import FIGURE_SUFFIXES, check_outputs, refuse_overwriting_inputs

NAME = "diagnose"

MAX_PLOTS = 6
"""Sections drawn in the cluster figure unless --max-plots says otherwise."""

HELP = "label the points and sections of a recording, a response file or a dataset"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Flags of ``gearfault diagnose``."""
    parser.add_argument("input", metavar="INPUT", help="dataset dir, response .npz or recording")
    parser.add_argument("--model", required=True, metavar="MODEL", help="model file (MODEL.json)")
    parser.add_argument("--csv", metavar="FILE", help="write the table as CSV")
    parser.add_argument("--json", metavar="FILE", help="write the table (and point labels) as JSON")
    parser.add_argument("--plot", metavar="FILE", help="cluster figure (.png/.pdf/.svg)")
    parser.add_argument(
        "--max-plots",
        type=int,
        default=MAX_PLOTS,
        metavar="N",
        help=f"sections in the --plot figure (datasets; default {MAX_PLOTS})",
    )
    g = parser.add_argument_group(
        "recordings",
        "Revolutions are found as the model's training recordings' were (stored in the "
        "model); give --rpm (and --fs) for a recording at another speed (or rate).",
    )
    g.add_argument(
        "--rpm",
        type=float,
        metavar="RPM",
        help="shaft speed of this recording [r/min] (overrides the model's speed or estimate)",
    )
    g.add_argument(
        "--fs",
        type=float,
        metavar="HZ",
        help="sampling rate of this recording [Hz] (default: the model's stored rate, or the "
        "rate the file states when it differs)",
    )


def _response_section(path: Path, model: Any) -> Any:
    """The model's section ("mesh" or "revolution" strobes) of a Response file, in the
    model's coordinates; ``ValueError`` saying why when it is none or when the run's pinion
    has another tooth count than the model was trained on."""
    import numpy as np

    from gearfault.simulator.dynamics import STATE_NAMES, Response

    section = str(model.input.get("section", "mesh"))
    coordinates = [str(c) for c in model.input.get("coordinates", ["y1", "v_y1"])]
    try:
        resp = Response.load(path)
    except (ValueError, KeyError, OSError) as exc:
        reason = " ".join(str(exc).split())
        raise ValueError(
            f"{reason}; this model ({model.path.name}) judges Poincaré sections: give a "
            "response .npz or a dataset directory"
        ) from exc
    idx = []
    for c in coordinates:
        if c not in STATE_NAMES:
            raise ValueError(f"model coordinate {c!r} is not a state of a response {STATE_NAMES}")
        idx.append(STATE_NAMES.index(c))
    teeth = resp.parameters.get("pair", {}).get("pinion", {}).get("teeth")
    if section == "mesh" and teeth is not None:
        model.check_sections(coordinates, int(teeth), f"response {path}")
    states = resp.revolution_strobe_state if section == "revolution" else resp.mesh_strobe_state
    per_revolution = int(model.input.get("strobes_per_revolution", 1) or 1)
    revolutions = len(states) / per_revolution
    if section == "mesh" and revolutions < 2:
        raise ValueError(
            f"{path} records {revolutions:g} revolution(s) ({len(states)} mesh strobes); a "
            "section needs at least 2, so that a tooth that differs can be told from noise: "
            "simulate with --record-revolutions 2 or more"
        )
    return np.asarray(states)[:, idx]


def recording_options_for(
    path: Path, stored: dict[str, Any], args: argparse.Namespace
) -> dict[str, Any]:
    """The model's window-feature options for ``path``, with ``--rpm``/``--fs`` applied.

    ``--rpm`` replaces the stored speed (or the period estimate: a known speed is the more
    exact way to the same revolutions); a model that tracks the mesh phase keeps tracking it,
    around that speed.  The sampling rate is ``--fs``; else the model's
    stored ``fs`` when the file states none or agrees with it to 1e-6 (a rate read from a
    time column is rounded: the stored one keeps the revolutions as in training); else the
    rate the file states (a recording at another rate than the training recordings').
    """
    import math

    from gearfault.cli._speed import checked_fs, rpm_to_shaft_frequency, stated_sampling_rate
    from gearfault.diagnosis.realdata import RECORDING_OPTIONS

    options = dict(stored)
    fs = checked_fs(args.fs)
    if args.rpm is not None:
        rate = fs if fs is not None else stated_sampling_rate(path)
        shaft_frequency = rpm_to_shaft_frequency(
            args.rpm, fs=rate if rate is not None else stored.get("fs")
        )
        for key in ("min_period", "max_period"):
            options.pop(key, None)
        tracked = options.get("revolution_source") == "mesh-phase"  # stays tracked, around it
        options.update(
            revolution_source="mesh-phase" if tracked else "speed", shaft_frequency=shaft_frequency
        )
    kind = options.get("revolution_source", RECORDING_OPTIONS["revolution_source"])
    speed = options.get("shaft_frequency") is not None and kind in (None, "speed", "mesh-phase")
    if fs is not None:
        options["fs"] = fs
        return options
    stated = stated_sampling_rate(path)
    stored_fs = options.get("fs")
    if stated is not None and (
        stored_fs is None or not math.isclose(float(stored_fs), stated, rel_tol=1e-6)
    ):
        options["fs"] = None  # the file's own rate (a recording at another rate)
    elif stated is None and stored_fs is None and speed:
        what = "--rpm" if args.rpm is not None else "the model's known speed"
        raise ValueError(
            f"{what} needs the sampling rate: {path} states none (no time column, WAV "
            "header or fs entry) and the model stores none; give --fs HZ"
        )
    return options


def run(args: argparse.Namespace) -> int:
    """Diagnose and report."""
    check_outputs(args, csv=(".csv",), json=(".json",), plot=FIGURE_SUFFIXES)
    if args.max_plots < 1:
        raise ValueError(f"--max-plots = {args.max_plots} is out of range; allowed >= 1")
    if args.max_plots != MAX_PLOTS and not args.plot:
        raise ValueError("--max-plots applies to --plot (the sections in the cluster figure)")
    if args.max_plots != MAX_PLOTS and not Path(args.input).is_dir():
        raise ValueError(
            f"--max-plots chooses how many of a dataset's sections are drawn; {args.input} "
            "gives one figure"
        )

    import json

    import numpy as np
    import pandas as pd

    from gearfault.diagnosis.modelfile import load_model, model_paths
    from gearfault.fileio import atomic_path, atomic_write_text

    model = load_model(args.model)
    est = model.estimator
    spec = model.input
    if args.plot and spec.get("kind") != "section":
        raise ValueError(
            f"--plot draws Poincaré sections; this model ({model.path.name}) judges windows of "
            "recordings, which have none"
        )
    refuse_overwriting_inputs(args, ("csv", "json", "plot"), [args.input, *model_paths(args.model)])
    path = Path(args.input)
    truth = None
    recording: dict[str, Any] | None = None
    plot_sections: list[dict[str, Any]] = []
    if spec.get("kind") == "section":
        for flag in ("--rpm", "--fs"):
            if getattr(args, flag[2:]) is not None:
                raise ValueError(
                    f"{flag} applies to recordings; this model ({model.path.name}) judges "
                    "Poincaré sections"
                )
        if path.is_dir():
            from gearfault.diagnosis.evaluate import load_sections

            data = load_sections(path, str(spec.get("section", "mesh")))
            model.check_sections(data.coordinates, data.strobes_per_revolution, f"dataset {path}")
            X, groups = data.X, data.groups
            truth = data.runs["run_label"]
        elif path.suffix == ".npz":
            X = _response_section(path, model)
            groups = np.zeros(X.shape[0], dtype=np.int64)
        else:
            raise ValueError(
                f"{path}: a section model needs a dataset directory or a response .npz"
            )
        d = est.diagnose(X, groups)
        table = d.sections_frame()
        if truth is not None:
            table.insert(2, "dataset_label", truth.loc[table["section"]].to_numpy())
        for k, sid in enumerate(d.section_ids[: max(args.max_plots, 0)]):
            sel = groups == sid
            plot_sections.append(
                {
                    "points": X[sel],
                    "labels": d.point_labels[sel],
                    "clusters": d.point_cluster[sel],
                    "title": (
                        f"section {sid}: {d.section_labels[k]} ({d.section_confidence[k]:.2f})"
                    ),
                }
            )
        points = {"labels": d.point_labels.tolist(), "section": groups.tolist()}
    else:
        from gearfault.diagnosis.realdata import recording_windows
        from gearfault.simulator.dynamics.response import is_response_file

        if is_response_file(path):
            raise ValueError(
                f"{path} is a simulated response (its Poincaré sections); this model "
                f"({model.path.name}) judges windows of recordings: give it a recording, or "
                "diagnose the response with a section model (e.g. models/reference-dbscan.json)"
            )
        options = recording_options_for(path, spec.get("recording_options") or {}, args)
        frame = recording_windows(path, options)
        cols = [str(c) for c in spec["feature_columns"]]
        missing = [c for c in cols if c not in frame.columns]
        if missing:
            raise ValueError(f"{path}: feature columns {missing} could not be computed")
        X = frame[cols].to_numpy(dtype=np.float64)
        if spec.get("log_features", True):
            if np.any(X <= 0):
                raise ValueError(f"{path}: non-positive feature values (the model uses logs)")
            X = np.log(X)
        d = est.diagnose(X, np.zeros(X.shape[0], dtype=np.int64))
        table = pd.DataFrame(
            {
                "window": (
                    frame["window"].to_numpy().astype(np.int64)
                    if "window" in frame
                    else np.arange(len(X))
                ),
                "label": d.point_labels,
                "confidence": d.point_confidence,
            }
        )
        n_fault = int(np.sum(d.point_labels == "fault"))
        period = float(frame["period_samples"].mean())
        first = frame.iloc[0]  # its shaft frequency is fs / its period
        rate = float(first["shaft_frequency_hz"]) * float(first["period_samples"])
        kind = str(
            options.get("revolution_source")
            or ("estimate" if options.get("shaft_frequency") is None else "speed")
        )
        how = {
            "speed": f"speed {float(options.get('shaft_frequency') or 0.0) * 60.0:.6g} r/min",
            "mesh-phase": "tracked through the mesh phase",
        }.get(kind, "estimated period")
        print(
            f"recording {path.name}: {d.section_labels[0]} "
            f"(confidence {d.section_confidence[0]:.2f}, fault windows "
            f"{n_fault}/{len(X)} = {d.fault_share[0]:.0%}; revolutions: {how}, "
            f"{period:.6g} samples" + (f" at {rate:.6g} Hz)" if np.isfinite(rate) else ")")
        )
        points = {"labels": d.point_labels.tolist()}
        recording = {
            "file": str(path),
            "model": str(model.path),
            "verdict": str(d.section_labels[0]),
            "confidence": float(d.section_confidence[0]),
            "fault_share": float(d.fault_share[0]),
            "windows": len(X),
            "fault_windows": n_fault,
            "window_revolutions": int(first["revolutions"]),
            "revolution_source": kind,
            "period_samples": period,
            "sampling_rate_hz": rate if np.isfinite(rate) else None,
            "shaft_frequency_hz": float(options["shaft_frequency"]) if kind == "speed" else None,
        }
    with pd.option_context("display.width", 160, "display.max_rows", 500):
        print(table.to_string(index=False, float_format=lambda v: f"{v:.3g}"))
    if args.csv:
        with atomic_path(args.csv) as tmp:
            table.to_csv(tmp, index=False)
    if args.json:
        doc: dict[str, Any] = {
            "sections": json.loads(table.to_json(orient="records")),
            "points": points,
        }
        if recording is not None:
            doc["recording"] = recording
        atomic_write_text(args.json, json.dumps(doc, indent=2) + "\n")
    if args.plot:
        if not plot_sections:
            raise ValueError("--plot draws Poincaré sections; this input has none")
        from gearfault.plots.clusters import plot_diagnosed_sections

        plot_diagnosed_sections(
            plot_sections,
            args.plot,
            coordinates=spec.get("coordinates", ("y1", "v_y1")),
            suptitle=f"{model.path.stem}: {path.name}",
        )
        print(f"figure written: {args.plot}")
    return 0
