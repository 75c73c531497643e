"""``gearfault waterfall``: amplitude spectra of the pinion response against speed (Fig. 7)."""

from __future__ import annotations

import argparse

from gearfault.cli.common import (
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
    refuse_overwriting_inputs,
    scenario_from_args,
    user_to_si,
)
from gearfault.cli.sweep import (
    add_execution_arguments,
    add_integration_arguments,
    add_range_arguments,
    all_failed,
    check_num,
    curve_depths,
    execution_options,
    swept_flag_note,
)

NAME = "waterfall"
HELP = (
    "waterfall over speed: spectra of one coordinate (--dof, default y1) per crack depth, "
    "critical speed and amplitude"
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_range_arguments(
        parser,
        metavar="RPM",
        first="first pinion speed [r/min]",
        last="last pinion speed [r/min]",
        count="number of speeds",
    )
    parser.add_argument(
        "--crack-depths",
        default=None,
        metavar="LIST",
        help="comma-separated crack depths [m] (default 0,4e-3: healthy beside cracked)",
    )
    parser.add_argument(
        "--dof", choices=("y1", "z1", "y2", "z2", "x"), default="y1", help="displacement"
    )
    parser.add_argument(
        "--max-order",
        type=float,
        metavar="K",
        help="highest spectral order kept [multiples of the pinion speed] (default 3 z1)",
    )
    add_config_argument(parser)
    add_operating_arguments(parser)
    add_crack_arguments(parser)
    add_integration_arguments(parser)
    add_execution_arguments(parser)
    parser.add_argument("--out", required=True, metavar="DIR", help="output directory")
    parser.add_argument("--plot", metavar="FILE", help="waterfall figure (.png, plus .svg)")
    parser.add_argument("--style", choices=("3d", "offset"), default="3d", help="plot style")


WATERFALL_SAMPLES_PER_MESH_PERIOD = 16
"""Samples per mesh period of the waterfall's spectra (``waterfall``'s default)."""


def run(args: argparse.Namespace) -> int:
    check_outputs(args, {"plot": (".svg",)}, plot=FIGURE_SUFFIXES)
    refuse_overwriting_inputs(args, ("out", "plot"), [args.config])
    if args.style != "3d" and not args.plot:
        raise ValueError("--style applies to --plot (the figure's style)")

    import math
    import time

    import numpy as np

    from gearfault.fileio import atomic_paths
    from gearfault.simulator.sweep import waterfall

    check_num(args.num)
    check_workers(args)
    note = swept_flag_note(args, "speed")
    if args.crack_depth is not None:
        raise ValueError(
            "--crack-depth is not used by waterfall: give the crack depths with --crack-depths "
            "(e.g. 0,4e-3)"
        )
    scenario = scenario_from_args(args)
    scenario = scenario.with_(integration=integration_from_args(args, scenario.integration))
    steps = scenario.integration.steps_per_mesh_period
    per = WATERFALL_SAMPLES_PER_MESH_PERIOD
    if steps % per:
        near = [m for m in (steps - steps % per, steps - steps % per + per) if m >= per]
        raise ValueError(
            f"--steps-per-mesh-period = {steps}: the waterfall's spectra sample each mesh period "
            f"{per} times, so it must be a multiple of {per} (e.g. "
            f"{' or '.join(str(m) for m in near)})"
        )
    first = user_to_si("speed", args.start, "--from")
    last = user_to_si("speed", args.stop, "--to") if args.num > 1 else first
    speeds = np.linspace(first, last, args.num)
    depths = curve_depths(args, scenario, "waterfall", "0,4e-3", "0,4e-3")
    out = checked_output_dir(args.out)
    for file_name in ("waterfall.npz", "waterfall.csv"):  # both, before the runs
        checked_output_file(str(out / file_name), "--out")
    start = time.perf_counter()
    with parameter_flags({"Crack.depth": "--crack-depths", "Operating.speed": "--from/--to"}):
        result = waterfall(
            speeds,
            samples_per_mesh_period=WATERFALL_SAMPLES_PER_MESH_PERIOD,
            crack_depths=depths,
            scenario=scenario,
            dof=args.dof,
            max_order=args.max_order,
            **execution_options(args),
        )
    elapsed = time.perf_counter() - start
    out.mkdir(parents=True, exist_ok=True)  # only now: a refused waterfall leaves nothing behind
    with atomic_paths(out / "waterfall.npz", out / "waterfall.csv") as (npz_tmp, csv_tmp):
        result.save(npz_tmp)
        result.to_frame().to_csv(csv_tmp, index=False)
    print(
        f"wrote {out / 'waterfall.npz'} and {out / 'waterfall.csv'}: {speeds.size} speeds × "
        f"{len(result.crack_depths)} depths in {elapsed:.1f} s, {len(result.failures)} failed"
    )
    per_rpm = 60.0 / (2.0 * math.pi)
    for di, depth in enumerate(result.crack_depths):
        try:
            w, a = result.critical_speed(di)
        except ValueError as exc:
            print(f"  q = {depth:g} m: {exc}")
            continue
        print(
            f"  q = {depth:g} m: critical speed {w * per_rpm:.1f} r/min "
            f"(f_m = {result.pinion_teeth * w / (2 * math.pi):.1f} Hz), "
            f"amplitude {a * 1e6:.4g} µm"
        )
    modes = ", ".join(
        f"{f:.0f} Hz ↔ {f * 60 / result.pinion_teeth:.0f} r/min" for f in result.natural_frequencies
    )
    print(f"  linear model (healthy mean stiffness): {modes}")
    for line in result.failures[:5]:
        print(f"  failed: {line[:200]}")
    if note:
        print(note)
    if args.plot:
        from gearfault.plots.waterfall import plot_waterfall

        plot_waterfall(result, args.plot, style=args.style)
        print(f"wrote {args.plot}")
    return all_failed(len(result.failures), speeds.size * len(result.crack_depths), out)
