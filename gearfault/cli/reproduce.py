"""``gearfault reproduce``: the seed paper's Figs. 5–20 and its scorecard, or the calibration."""

from __future__ import annotations

import argparse

from gearfault.cli.common import check_workers, checked_output_dir

NAME = "reproduce"
HELP = (
    "regenerate the paper's Figs. 5-20 and write the claims scorecard (Markdown + JSON); "
    "--calibrate reruns the search over the defaults the paper omits"
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", required=True, metavar="DIR", help="output directory")
    parser.add_argument(
        "--quick",
        action="store_true",
        help="reduced grids (two crack depths, about a dozen values per sweep; 1-2 minutes)",
    )
    parser.add_argument(
        "--calibrate",
        action="store_true",
        help="run the calibration search instead (writes calibration.md / calibration.json)",
    )
    parser.add_argument("--workers", type=int, metavar="N", help="worker processes (default all)")
    parser.add_argument(
        "--backend",
        choices=("loky", "dask", "sequential"),
        default="loky",
        help="where the runs go (default loky: local processes)",
    )
    parser.add_argument("--seed", type=int, default=None, metavar="S", help="root seed")
    parser.add_argument("--no-progress", action="store_true", help="no progress bars")
    parser.add_argument(
        "--reuse",
        action="store_true",
        help=(
            "load sweeps already in DIR (same grids, scenario, seed and analysis settings) "
            "instead of recomputing them"
        ),
    )


def run(args: argparse.Namespace) -> int:
    check_workers(args)
    if args.reuse and args.calibrate:
        raise ValueError(
            "--reuse loads the figures' saved sweeps; --calibrate computes its candidates "
            "afresh and saves no sweep to reuse: drop one"
        )
    checked_output_dir(str(args.out))
    if args.calibrate:
        from gearfault.reproduce.calibration import DefaultSet, calibrate, write_calibration

        previous = DefaultSet.build(50.0, 0.02, {})
        result = calibrate(
            quick=args.quick,
            seed=20240517 if args.seed is None else args.seed,
            n_workers=args.workers,
            backend=args.backend,
            progress=not args.no_progress,
            baselines=[("previous defaults (T1 = 50 N·m, ζ_b = 0.02, key values)", previous)],
        )
        paths = write_calibration(result, args.out)
        ch = result.chosen
        print(
            f"calibration: objective {ch.total:.3f} with T1 = {ch.defaults.input_torque:g} N·m, "
            f"ζ_b = {ch.defaults.bearing_damping_ratio:g} ({result.seconds['total']:.0f} s); "
            f"wrote {', '.join(str(p) for p in paths)}"
        )
        return 0

    from gearfault.reproduce.pipeline import reproduce

    card = reproduce(
        args.out,
        quick=args.quick,
        seed=0 if args.seed is None else args.seed,
        n_workers=args.workers,
        backend=args.backend,
        progress=not args.no_progress,
        log=print,
        reuse=args.reuse,
    )
    for c in card.claims:
        print(f"{c.id:>4} {c.verdict:<15} {c.title}")
    print(f"wrote {args.out}/scorecard.md and {args.out}/scorecard.json")
    return 0
