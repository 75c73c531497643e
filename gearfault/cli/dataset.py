"""``gearfault dataset``: generate a labelled synthetic dataset from a recipe, or describe one.

* ``gearfault dataset generate --recipe R.toml --out DIR [--workers N]
  [--backend loky|dask|sequential] [--scheduler ADDR]`` — resumable: run it again after an
  interruption and it finishes the set without recomputing finished chunks;
* ``gearfault dataset info DIR`` — checksums, counts by label and motion state, parameter
  coverage and failures;
* ``gearfault dataset plan --recipe R.toml`` — the number of runs, groups and chunks a recipe
  gives, without simulating.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from gearfault.cli.common import check_workers

NAME = "dataset"
HELP = "generate a labelled synthetic dataset from a recipe (resumable), or describe one"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    sub = parser.add_subparsers(dest="dataset_command", metavar="ACTION")
    sub.required = True
    gen = sub.add_parser(
        "generate",
        help="simulate, label and write the dataset of a recipe (resumes an unfinished one)",
        description="Simulate, label and write the dataset of a recipe. Running it again on "
        "the same directory resumes an interrupted generation.",
    )
    gen.add_argument("--recipe", required=True, metavar="FILE", help="recipe (.toml)")
    gen.add_argument("--out", required=True, metavar="DIR", help="dataset directory")
    gen.add_argument(
        "--workers", type=int, metavar="N", help="worker processes (default: all cores)"
    )
    gen.add_argument(
        "--backend",
        choices=("loky", "dask", "sequential"),
        default="loky",
        help="local processes (loky, default), a Dask cluster, or in this process",
    )
    gen.add_argument(
        "--scheduler",
        metavar="ADDR",
        help="Dask scheduler address (tcp://host:8786); the workers must see --out "
        "(shared file system). Without it --backend dask starts a local cluster",
    )
    gen.add_argument("--quiet", action="store_true", help="no progress bar")
    info = sub.add_parser(
        "info",
        help="checksums, counts by label and state, parameter coverage and failures",
        description="Verify a dataset's checksums and print counts by label and motion "
        "state, parameter coverage and failures.",
    )
    info.add_argument("directory", metavar="DIR", help="dataset directory")
    plan = sub.add_parser(
        "plan",
        help="runs, groups and chunks of a recipe (no simulation)",
        description="Print how many runs, groups and chunks a recipe gives.",
    )
    plan.add_argument("--recipe", required=True, metavar="FILE", help="recipe (.toml)")


def run(args: argparse.Namespace) -> int:
    from gearfault.simulator import dataset as D
    from gearfault.simulator.recipe import load_recipe

    if args.dataset_command == "plan":
        recipe = load_recipe(args.recipe)
        plan = recipe.plan()
        chunks = max(s.chunk for s in plan) + 1
        groups = max(s.group for s in plan) + 1
        cracked = sum(1 for s in plan if s.cracked)
        print(
            f"recipe {recipe.name!r}: {len(plan)} runs ({groups} healthy twins, {cracked} "
            f"cracked) in {chunks} chunks; sha256 {recipe.sha256()[:16]}"
        )
        return 0
    if args.dataset_command == "info":
        ds = D.load_dataset(args.directory, verify=True)
        print(D.dataset_summary(ds))
        return 0
    check_workers(args)
    recipe = load_recipe(args.recipe)
    if Path(args.out).exists() and not Path(args.out).is_dir():
        raise ValueError(f"--out {args.out}: exists and is not a directory (a dataset is one)")
    try:
        report = D.generate_dataset(
            recipe,
            args.out,
            workers=args.workers,
            backend=args.backend,
            scheduler=args.scheduler,
            progress=not args.quiet,
        )
    except D.DatasetGenerationError as exc:
        print(f"gearfault: error: {' '.join(str(exc).split())}", file=sys.stderr)
        return 1
    if not report.computed_chunks and not report.manifest_written:
        print(
            f"{report.path}: complete ({report.n_runs} runs, {report.n_chunks} chunks); "
            "nothing to do"
        )
    else:
        rate = report.runs_per_second
        print(
            f"{report.path}: {report.computed_runs} runs in {len(report.computed_chunks)} chunks "
            f"computed in {report.seconds:.1f} s ({rate:.2f} runs/s); "
            f"{len(report.reused_chunks)} finished chunks kept; {report.failed_runs} failed runs; "
            f"{report.n_runs} runs in all"
        )
    if report.n_runs and report.failed_runs == report.n_runs:
        print(
            f"gearfault: error: every one of the {report.n_runs} runs failed, so the dataset "
            f"holds no section; the reasons are in its runs table's failure column (gearfault "
            f"dataset info {report.path})",
            file=sys.stderr,
        )
        return 2
    return 0
