"""``gearfault sweep``: a bifurcation diagram over one parameter for a list of crack depths.

User units at the command line: r/min for ``speed``, degrees for angles (``error_phase``,
``crack_angle``), SI for everything else (m, N·m, dimensionless ratios).
"""

from __future__ import annotations

import argparse
import math
import sys
from typing import Any, Literal

from gearfault.cli.common import (
    _USER_UNITS,
    FIGURE_SUFFIXES,
    add_config_argument,
    add_crack_arguments,
    add_operating_arguments,
    check_outputs,
    check_workers,
    checked_output_dir,
    checked_output_file,
    integration_from_args,
    parameter_flags,
    refuse_cracked_wheel,
    refuse_idle_crack_flags,
    refuse_overwriting_inputs,
    refuse_unused_config_crack,
    replaced,
    scenario_from_args,
    user_to_si,
)

NAME = "sweep"
HELP = "bifurcation diagram: strobe points and motion state over one parameter (parallel)"


# the flag that would set each sweepable parameter: (args attribute, flag)
_OWN_FLAG: dict[str, tuple[str, str]] = {
    "speed": ("speed", "--speed"),
    "input_torque": ("torque", "--torque"),
    "backlash": ("backlash", "--backlash"),
    "error_amplitude": ("error_amplitude", "--error-amplitude"),
    "mean_error": ("mean_error", "--mean-error"),
    "mesh_damping_ratio": ("damping_ratio", "--damping-ratio"),
    "bearing_damping_ratio": ("bearing_damping_ratio", "--bearing-damping-ratio"),
    "crack_depth": ("crack_depth", "--crack-depth"),
    "crack_angle": ("crack_angle", "--crack-angle"),
    "crack_tooth": ("crack_tooth", "--crack-tooth"),
}


def swept_flag_note(args: argparse.Namespace, name: str) -> str:
    """A line for the summary when a flag set the very parameter a sweep varies: the swept
    values replace it (a shared list of operating flags may well hold it; dropping it
    silently would mislead).  Empty when there is none."""
    attr, flag = _OWN_FLAG.get(name, ("", ""))
    value = getattr(args, attr, None) if attr else None
    if value is None:
        return ""
    return f"  note: {flag} {value:g} was replaced by the swept values (--from/--to)"


def all_failed(failed: int, total: int, out: Any) -> int:
    """Exit code of a sweep: 2 with one line on stderr when every run failed, else 0."""
    if total and failed == total:
        print(
            f"gearfault: error: every one of the {total} runs failed; their reasons are in "
            f"{out} (first ones printed above)",
            file=sys.stderr,
        )
        return 2
    return 0


def parse_depths(text: str) -> tuple[float, ...]:
    """``"0,1e-3,2e-3"`` → crack depths [m]."""
    try:
        depths = tuple(float(v) for v in text.split(",") if v.strip())
    except ValueError as exc:
        raise ValueError(f"--crack-depths {text!r}: give comma-separated depths in m") from exc
    if not depths:
        raise ValueError(f"--crack-depths {text!r}: give at least one depth [m]")
    if any(not math.isfinite(d) or d < 0 for d in depths):
        raise ValueError(f"--crack-depths {text!r}: every depth must be a finite number >= 0 m")
    return depths


def execution_options(args: argparse.Namespace) -> dict[str, Any]:
    """The execution keywords of a sweep or waterfall from :func:`add_execution_arguments`'
    flags (seed, backend, worker count, scheduler, progress)."""
    return {
        "seed": args.seed,
        "backend": args.backend,
        "n_workers": args.workers,
        "scheduler": args.scheduler,
        "progress": not args.no_progress,
    }


def curve_depths(
    args: argparse.Namespace,
    scenario: Any,
    command: str,
    default: str,
    example: str,
    *,
    depth_swept: bool = False,
) -> tuple[float, ...]:
    """The crack depths [m] of a sweep's or waterfall's curves (``--crack-depths``, else
    ``default``), after refusing what would drop or ignore a crack: a ``--config`` depth, crack
    flags when every curve is healthy, a cracked wheel (``example`` is a depth list to
    suggest)."""
    if not depth_swept:
        refuse_unused_config_crack(args, scenario, command)
    given = args.crack_depths
    depths = parse_depths(default if given is None else given)
    cracked = depth_swept or any(d > 0 for d in depths)
    refuse_idle_crack_flags(
        args,
        cracked,
        f"every curve is uncracked (--crack-depths {given or default}): give a depth > 0, e.g. "
        f"--crack-depths {example}",
    )
    refuse_cracked_wheel(scenario, cracked)
    return depths


def add_execution_arguments(parser: argparse.ArgumentParser) -> None:
    """``--workers``, ``--backend``, ``--scheduler``, ``--no-progress``, ``--seed``."""
    g = parser.add_argument_group("execution")
    g.add_argument("--workers", type=int, metavar="N", help="worker processes (default all cores)")
    g.add_argument(
        "--backend",
        choices=("loky", "dask", "sequential"),
        default="loky",
        help="local processes (default), a dask cluster, or in this process",
    )
    g.add_argument(
        "--scheduler",
        metavar="ADDR",
        help="dask scheduler address (tcp://host:8786); without it a LocalCluster is started",
    )
    g.add_argument("--seed", type=int, default=0, help="root seed (default 0)")
    g.add_argument("--no-progress", action="store_true", help="no progress bar")


def add_integration_arguments(parser: argparse.ArgumentParser) -> None:
    """Integration overrides of every run."""
    g = parser.add_argument_group("integration (override the config file)")
    g.add_argument("--steps-per-mesh-period", type=int, metavar="N")
    g.add_argument("--transient-revolutions", type=int, metavar="N")
    g.add_argument("--record-revolutions", type=int, metavar="N")
    g.add_argument(
        "--steady-tolerance",
        type=float,
        metavar="TOL",
        help="end each transient once the revolution strobe repeats to TOL (relative)",
    )


MAX_VALUES = 100_000
"""Most values a sweep or waterfall runs over (``--num``): a run takes 0.05–0.5 s, so this is
hours on two cores already; more is a typo, and its arrays would fill the memory first."""


def check_num(num: int) -> None:
    """Refuse a ``--num`` outside [1, :data:`MAX_VALUES`], naming the flag."""
    if not 1 <= num <= MAX_VALUES:
        raise ValueError(f"--num = {num} is out of range; allowed [1, {MAX_VALUES}]")


def add_range_arguments(
    parser: argparse.ArgumentParser, *, metavar: str, first: str, last: str, count: str
) -> None:
    """``--from``, ``--to`` and ``--num``: the evenly spaced values a sweep runs over."""
    parser.add_argument(
        "--from", dest="start", type=float, required=True, metavar=metavar, help=first
    )
    parser.add_argument("--to", dest="stop", type=float, required=True, metavar=metavar, help=last)
    parser.add_argument("--num", type=int, required=True, metavar="N", help=count)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--param",
        required=True,
        metavar="NAME",
        help="parameter swept: speed, backlash, error_amplitude, mesh_damping_ratio, "
        "input_torque, bearing_damping_ratio, mean_error, error_phase, crack_depth, crack_angle, "
        "crack_tooth (whole tooth numbers)",
    )
    add_range_arguments(
        parser,
        metavar="V",
        first="first value (r/min for speed, degrees for angles, else SI)",
        last="last value (same unit as --from)",
        count="number of values",
    )
    parser.add_argument(
        "--crack-depths",
        metavar="LIST",
        help="comma-separated crack depths [m] of the curves, e.g. 0,1e-3,2e-3 (default 0)",
    )
    parser.add_argument(
        "--continuation",
        choices=("none", "forward", "backward", "both"),
        default="none",
        help="start each value from the previous end state (default none)",
    )
    parser.add_argument(
        "--continuation-transient",
        type=int,
        metavar="N",
        help="transient revolutions of chained runs (default: --transient-revolutions)",
    )
    parser.add_argument("--no-lyapunov", action="store_true", help="skip the Lyapunov exponent")
    parser.add_argument(
        "--auto-evidence",
        action="store_true",
        help="compute the exponent and the 0–1 test only for runs whose strobes do not repeat",
    )
    parser.add_argument("--no-zero-one", action="store_true", help="skip the 0–1 test")
    parser.add_argument(
        "--keep-states", action="store_true", help="store the full strobe states, not only y₁"
    )
    add_config_argument(parser)
    add_operating_arguments(parser)
    add_crack_arguments(parser)
    add_integration_arguments(parser)
    add_execution_arguments(parser)
    parser.add_argument("--out", required=True, metavar="DIR", help="output directory")
    parser.add_argument("--plot", metavar="FILE", help="bifurcation diagram (.png, plus .svg)")
    parser.add_argument(
        "--layout", choices=("panels", "overlay"), default="panels", help="plot layout"
    )


def run(args: argparse.Namespace) -> int:
    check_outputs(args, {"plot": (".svg",)}, plot=FIGURE_SUFFIXES)
    refuse_overwriting_inputs(args, ("out", "plot"), [args.config])
    if args.layout != "panels" and not args.plot:
        raise ValueError("--layout applies to --plot (the figure's layout)")
    if args.auto_evidence and args.no_lyapunov and args.no_zero_one:
        raise ValueError(
            "--auto-evidence decides for which runs the exponent and the 0-1 test are computed; "
            "with --no-lyapunov and --no-zero-one neither is: drop one of them"
        )

    import time

    import numpy as np

    from gearfault.fileio import atomic_paths
    from gearfault.simulator.sweep import (
        bifurcation_sweep,
        canonical_parameter,
        parameter_unit,
        resolve_parameter,
    )

    try:
        name = canonical_parameter(args.param)
    except ValueError as exc:
        raise ValueError(f"--param: {exc}") from exc
    check_num(args.num)
    check_workers(args)
    if args.continuation_transient is not None and args.continuation == "none":
        raise ValueError(
            "--continuation-transient applies to chained runs; give --continuation forward, "
            "backward or both"
        )
    scenario = scenario_from_args(args)
    scenario = scenario.with_(integration=integration_from_args(args, scenario.integration))
    for flag, typed in (("--from", args.start), ("--to", args.stop if args.num > 1 else 0.0)):
        if not math.isfinite(typed):
            raise ValueError(f"{flag} = {typed:g} is out of range; give a finite value of {name}")
    try:
        first = user_to_si(name, args.start, "--from")
        last = user_to_si(name, args.stop, "--to") if args.num > 1 else first
    except ValueError as exc:
        raise ValueError(f"--param {name}: {exc}") from exc
    values = np.linspace(first, last, args.num)
    if name == "crack_tooth" and not np.all(values == np.round(values)):
        listed = ", ".join(f"{v:g}" for v in values[:6]) + (", …" if values.size > 6 else "")
        raise ValueError(
            f"--param crack_tooth: the values {listed} are not all whole tooth numbers; choose "
            "--from, --to and --num so that they are (e.g. --from 0 --to 3 --num 4)"
        )
    note = swept_flag_note(args, name)
    if args.crack_depth is not None and name != "crack_depth":
        raise ValueError(
            "--crack-depth is not used by sweep: give the crack depths of the curves with "
            "--crack-depths (e.g. 0,3e-3)"
        )
    if name == "crack_depth" and args.crack_depths is not None:
        raise ValueError(
            "--crack-depths gives one curve per depth; with --param crack_depth the depth is "
            "what --from/--to sweep: drop --crack-depths"
        )
    depths = curve_depths(args, scenario, "sweep", "0", "0,3e-3", depth_swept=name == "crack_depth")
    if name in ("crack_angle", "crack_tooth") and not any(d > 0 for d in depths):
        raise ValueError(
            f"--param {name} varies the crack, but every curve is uncracked (--crack-depths "
            f"{args.crack_depths or '0'}): give a depth > 0, e.g. --crack-depths 0,3e-3"
        )
    out = checked_output_dir(args.out)
    for file_name in ("sweep.npz", "runs.csv"):  # both before the runs: never one without the other
        checked_output_file(str(out / file_name), "--out")
    if args.continuation_transient is not None:
        replaced(
            scenario.integration,
            {"transient_revolutions": args.continuation_transient},
            {"transient_revolutions": "--continuation-transient"},
        )
    auto: Literal["auto"] = "auto"
    lyapunov = auto if args.auto_evidence and not args.no_lyapunov else not args.no_lyapunov
    zero_one = auto if args.auto_evidence and not args.no_zero_one else not args.no_zero_one
    owner, key = resolve_parameter(name)
    span = "--from/--to" if args.num > 1 else "--from"
    swept = f"{owner.capitalize()}.{key}"  # (after the depths: a crack_depth sweep's own)
    flags = {"Crack.depth": "--crack-depths", swept: f"{span} of --param {args.param}"}
    start = time.perf_counter()
    with parameter_flags(flags):  # a swept value or a depth, checked before any run
        result = bifurcation_sweep(
            name,
            values,
            crack_depths=depths,
            scenario=scenario,
            continuation=args.continuation,
            continuation_transient_revolutions=args.continuation_transient,
            lyapunov=lyapunov,
            zero_one=zero_one,
            keep_states=args.keep_states,
            **execution_options(args),
        )
    elapsed = time.perf_counter() - start
    out.mkdir(parents=True, exist_ok=True)  # only now: a refused sweep leaves nothing behind
    frame = result.to_frame()
    with atomic_paths(out / "sweep.npz", out / "runs.csv") as (npz_tmp, csv_tmp):
        result.save(npz_tmp)
        frame.drop(columns="seconds").to_csv(csv_tmp, index=False)  # same sweep, same bytes
    typed = _USER_UNITS.get(name)  # the summary speaks the unit the values were typed in
    unit = typed.unit if typed else (parameter_unit(name) or "-")
    shown = typed.from_si if typed else (lambda v: v)
    si_unit = parameter_unit(name) or "-"
    grid = np.asarray(result.values, dtype=np.float64)
    print(
        f"wrote {out / 'sweep.npz'} and {out / 'runs.csv'} (SI, {name} in {si_unit}): "
        f"{len(frame)} runs of {name} {shown(float(grid.min())):g}…{shown(float(grid.max())):g} "
        f"{unit} in {elapsed:.1f} s, {len(result.failures)} failed"
    )
    for depth in result.crack_depths:
        sub = (
            frame[frame.crack_depth.isna()]
            if math.isnan(depth)
            else frame[frame.crack_depth == depth]
        )
        counts = sub[sub.status == "ok"].state.value_counts().to_dict()
        text = ", ".join(f"{k} {v}" for k, v in sorted(counts.items()))
        label = "swept depth" if math.isnan(depth) else f"q = {depth:g} m"
        print(f"  {label}: {text}")
    for p in result.failures[:5]:
        print(f"  failed at {shown(p.value):g} {unit}: {p.failure[:200]}")
    if note:
        print(note)
    if args.plot:
        from gearfault.plots.bifurcation import plot_bifurcation

        plot_bifurcation(result, args.plot, layout=args.layout)
        print(f"wrote {args.plot}")
    return all_failed(len(result.failures), len(frame), out)
