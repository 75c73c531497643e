"""``gearfault demo``: the main job end to end, ending with the HTML report.

Stiffness figures, a reduced backlash bifurcation (healthy and cracked), four-panel
responses, a small labelled training and held-out set, both classifiers trained, evaluated
and used on a healthy and a cracked response, the measured-signal path on simulated
recordings, the paper's scorecard (``gearfault reproduce --quick``), and the report — each
stage one or two ``gearfault`` commands, printed as it runs.  The last line printed is the
report's path.
"""

from __future__ import annotations

import argparse

from gearfault.cli.common import checked_output_dir

NAME = "demo"
HELP = "run the main job end to end (about 1.5 minutes on 2 idle cores) and write the HTML report"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Flags of ``gearfault demo``."""
    parser.add_argument(
        "--out",
        default=None,
        metavar="DIR",
        help="results directory (default ./gearfault-demo, with --quick ./gearfault-demo-quick: "
        "a directory holds the results of one setting)",
    )
    parser.add_argument(
        "--quick",
        action="store_true",
        help="reduced sizes and only the scorecard claims the demo decides (under a minute)",
    )
    parser.add_argument(
        "--workers", type=int, default=2, metavar="N", help="worker processes (default 2)"
    )
    parser.add_argument("--no-progress", action="store_true", help="no progress bars")


def run(args: argparse.Namespace) -> int:
    """Run the demo; the last line printed names the report."""
    import sys

    from gearfault.report.demo import DemoError, run_demo

    if args.workers < 1:
        raise ValueError(f"--workers = {args.workers} is out of range; allowed >= 1")
    if args.out is None:
        args.out = "gearfault-demo-quick" if args.quick else "gearfault-demo"
    checked_output_dir(str(args.out))
    try:
        run_demo(args.out, quick=args.quick, workers=args.workers, progress=not args.no_progress)
    except DemoError as exc:
        print(f"gearfault: error: {exc}", file=sys.stderr, flush=True)
        return 1
    return 0
