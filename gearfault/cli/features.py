"""``gearfault features``: condition indicators of a recording, one CSV row per window."""

from __future__ import annotations

import argparse

from gearfault.cli.common import (
    RECORDING_FLAGS,
    check_outputs,
    parameter_flags,
    refuse_overwriting_inputs,
)

NAME = "features"
HELP = "condition indicators (TSA, FM4, NA4, sidebands, …) of a recording, per window"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Flags of ``gearfault features``."""
    parser.add_argument(
        "signal", metavar="SIGNAL", help="recording: .csv[.gz], .wav, .npy, .npz, .mat"
    )
    parser.add_argument(
        "--fs",
        type=float,
        metavar="HZ",
        help="sampling rate [Hz] (default: the file's own: CSV time column, WAV, NPZ fs)",
    )
    speed = parser.add_mutually_exclusive_group(required=True)
    speed.add_argument(
        "--rpm",
        type=float,
        metavar="RPM",
        help="shaft speed [r/min] (with --fs or the file's rate)",
    )
    speed.add_argument("--tach", metavar="COL", help="tachometer channel (name or index)")
    speed.add_argument(
        "--period", type=float, metavar="SAMPLES", help="known revolution period [samples]"
    )
    speed.add_argument(
        "--estimate-period",
        action="store_true",
        help="estimate the revolution period from the signal (order domain)",
    )
    parser.add_argument(
        "--track-mesh-phase",
        action="store_true",
        help="follow the shaft angle through the phase of a mesh harmonic (tacholess order "
        "tracking, for a drifting speed), around --rpm, --period or the estimated period",
    )
    parser.add_argument(
        "--teeth", type=int, required=True, metavar="Z", help="mesh order per revolution"
    )
    parser.add_argument(
        "--channels", nargs="+", metavar="CH", help="channels to analyse (names or indices)"
    )
    parser.add_argument(
        "--window-revs", type=int, default=10, metavar="N", help="revolutions per window"
    )
    parser.add_argument(
        "--out", required=True, metavar="FILE", help="output CSV (written atomically)"
    )
    g = parser.add_argument_group("details")
    g.add_argument("--pulses-per-rev", type=int, default=1, metavar="K", help="tachometer pulses")
    g.add_argument("--min-period", type=float, metavar="SAMPLES", help="period search minimum")
    g.add_argument("--max-period", type=float, metavar="SAMPLES", help="period search maximum")
    g.add_argument(
        "--sideband-spacing", type=int, default=1, metavar="ORDERS", help="sideband spacing"
    )
    g.add_argument("--samples-per-rev", type=int, metavar="N", help="TSA samples per revolution")
    g.add_argument(
        "--mesh-harmonic", type=int, default=1, metavar="H", help="mesh harmonic tracked"
    )
    g.add_argument(
        "--half-band",
        type=float,
        default=0.5,
        metavar="ORDERS",
        help="half width of the tracked band [shaft orders], in (0, 1]",
    )
    g.add_argument("--delimiter", metavar="C", help="CSV delimiter (default: guessed)")
    g.add_argument(
        "--no-header", action="store_true", help="the CSV's first row is data, not names"
    )
    g.add_argument(
        "--chunk-samples", type=int, default=1 << 18, metavar="N", help="rows read per chunk"
    )


def run(args: argparse.Namespace) -> int:
    """Compute the windows' indicators and write them to ``--out``."""
    with parameter_flags(RECORDING_FLAGS):
        return _run(args)


def _run(args: argparse.Namespace) -> int:
    check_outputs(args, out=(".csv",))
    refuse_overwriting_inputs(args, ("out",), [args.signal])
    csv_only = [
        f for f, v in (("--delimiter", args.delimiter), ("--no-header", args.no_header)) if v
    ]
    if csv_only:
        from gearfault.features.signals import recording_format

        kind = recording_format(args.signal)
        if kind != "csv":
            verb = "applies" if len(csv_only) == 1 else "apply"
            raise ValueError(
                f"{'/'.join(csv_only)} {verb} to CSV recordings; {args.signal} is read as .{kind}"
            )

    import csv

    from gearfault.cli._speed import (
        checked_fs,
        checked_period_bracket,
        rpm_to_shaft_frequency,
        stated_sampling_rate,
    )
    from gearfault.features.pipeline import RevolutionSource, file_window_features
    from gearfault.fileio import atomic_path

    checked_fs(args.fs)
    track = {"harmonic": args.mesh_harmonic, "half_band": args.half_band}
    if args.track_mesh_phase and args.tach is not None:
        raise ValueError("--track-mesh-phase replaces a tachometer; give --tach or it, not both")
    if not args.track_mesh_phase and (args.mesh_harmonic != 1 or args.half_band != 0.5):
        raise ValueError("--mesh-harmonic and --half-band apply to --track-mesh-phase")
    if args.tach is None and args.pulses_per_rev != 1:
        raise ValueError("--pulses-per-rev applies to --tach (the tachometer's pulses)")
    if not args.estimate_period:
        for flag, value in (("--min-period", args.min_period), ("--max-period", args.max_period)):
            if value is not None:
                raise ValueError(f"{flag} brackets --estimate-period; it does nothing here")
    if args.rpm is not None:
        header = False if args.no_header else None
        rate = (
            args.fs
            if args.fs is not None
            else stated_sampling_rate(args.signal, delimiter=args.delimiter, header=header)
        )
        if rate is None:
            raise ValueError(
                f"--rpm needs the sampling rate: {args.signal} states none (no time column, "
                "WAV header or fs entry); give --fs HZ (or use --estimate-period)"
            )
        shaft_frequency = rpm_to_shaft_frequency(args.rpm, fs=rate)
        kind = "mesh-phase" if args.track_mesh_phase else "speed"
        source = RevolutionSource(kind, shaft_frequency=shaft_frequency, **track)
    elif args.tach is not None:
        source = RevolutionSource(
            "tachometer", tach_channel=args.tach, pulses_per_revolution=args.pulses_per_rev
        )
    elif args.period is not None:
        kind = "mesh-phase" if args.track_mesh_phase else "period"
        source = RevolutionSource(kind, period=args.period, **track)
    else:
        low, high = checked_period_bracket(args.min_period, args.max_period)
        kind = "mesh-phase" if args.track_mesh_phase else "estimate"
        source = RevolutionSource(kind, min_period=low, max_period=high, **track)
    rows = list(
        file_window_features(
            args.signal,
            source,
            teeth=args.teeth,
            window_revolutions=args.window_revs,
            channels=args.channels,
            fs=args.fs,
            samples_per_revolution=args.samples_per_rev,
            chunk_samples=args.chunk_samples,
            delimiter=args.delimiter,
            header=False if args.no_header else None,
            sideband_spacing=args.sideband_spacing,
        )
    )
    columns = list(rows[0])
    with atomic_path(args.out) as tmp, open(tmp, "w", newline="", encoding="utf-8") as fh:
        writer = csv.writer(fh)
        writer.writerow(columns)
        for row in rows:
            writer.writerow([_fmt(row.get(c, float("nan"))) for c in columns])
    period = rows[0]["period_samples"]
    print(
        f"wrote {len(rows)} window(s) × {len(columns)} columns to {args.out} "
        f"(revolution period {period:.6g} samples, {source.kind})"
    )
    return 0


def _fmt(value: float) -> str:
    v = float(value)
    if v.is_integer() and abs(v) < 1e15:
        return str(int(v))
    return repr(v)  # round-trips exactly; nan and inf as "nan" / "inf"
