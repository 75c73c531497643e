"""``gearfault report RESULTS_DIR``: one self-contained HTML report of a results directory.

The layout the report reads (``stiffness/*.csv``, ``sweeps/*/sweep.npz``, ``responses/*.npz``,
``datasets/*/``, ``models/*.json``, ``evaluation/*.json``, ``diagnosis/*.json``,
``features/*.csv``, ``reproduce/scorecard.json`` …) is documented in
:mod:`gearfault.report.layout` and by ``gearfault report --layout``.
"""

from __future__ import annotations

import argparse

from gearfault.cli.common import check_outputs

NAME = "report"
HELP = "build one self-contained HTML report from the outputs in a results directory"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Flags of ``gearfault report``."""
    parser.add_argument(
        "results_dir", metavar="RESULTS_DIR", nargs="?", help="results directory to report on"
    )
    parser.add_argument(
        "--out", metavar="FILE", help="HTML file to write (default RESULTS_DIR/report.html)"
    )
    parser.add_argument("--title", metavar="TEXT", help="page title")
    parser.add_argument(
        "--layout", action="store_true", help="print the results-directory layout and exit"
    )


def run(args: argparse.Namespace) -> int:
    """Build the report and print where it is."""
    from gearfault.report import LAYOUT, build_report

    if args.layout:
        given = [f for f, v in (("RESULTS_DIR", args.results_dir), ("--out", args.out),
                                ("--title", args.title)) if v]  # fmt: skip
        if given:
            raise ValueError(f"--layout only prints the layout; drop {', '.join(given)}")
        for entry in LAYOUT:
            print(f"{entry.pattern:28s} {entry.what}\n{'':28s}   {entry.command}")
        return 0
    if not args.results_dir:
        raise ValueError("give RESULTS_DIR (or --layout)")
    check_outputs(args, out=(".html",))  # before the (long) rendering
    result = build_report(args.results_dir, args.out, title=args.title)
    for s in result.sections:
        print(f"  {s.title:62s} {s.status:13s} {s.summary}")
        for problem in s.problems:
            print(f"    could not read {problem}")
    print(
        f"report: {result.path} ({result.size / 1e6:.2f} MB, {result.figures} figures, "
        f"{len(result.computed)} of {len(result.sections)} sections computed)"
    )
    return 0
