"""``gearfault stiffness``: the time-varying mesh stiffness table over one pinion revolution."""

from __future__ import annotations

import argparse

from gearfault.cli.common import (
    FIGURE_SUFFIXES,
    NO_DEPTH,
    add_config_argument,
    add_crack_arguments,
    check_outputs,
    refuse_cracked_wheel,
    refuse_idle_crack_flags,
    refuse_overwriting_inputs,
    replaced,
    scenario_from_args,
)

NAME = "stiffness"
HELP = "compute the time-varying mesh stiffness over one pinion revolution (CSV, optional plot)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_config_argument(parser)
    add_crack_arguments(parser)
    g = parser.add_argument_group("mesh options (override the config file)")
    g.add_argument("--slices", type=int, metavar="N", help="slices along the face width")
    g.add_argument(
        "--positions-per-mesh-period", type=int, metavar="N", help="table positions per mesh period"
    )
    g.add_argument("--quadrature-points", type=int, metavar="N", help="Gauss–Legendre points")
    g.add_argument(
        "--healthy-root-segment",
        action="store_true",
        help="with r_b > r_f, leave the segment between root and base circles uncracked "
        "(the paper's printed Eq. 10)",
    )
    parser.add_argument("--out", required=True, metavar="FILE", help="output table (.csv)")
    parser.add_argument(
        "--plot", metavar="FILE", help="also plot the table (with the healthy one) to FILE (.png)"
    )
    parser.add_argument(
        "--figure5",
        metavar="FILE",
        help="also draw the paper's Fig. 5 (Tables 2 and 3 cases) to FILE (+ .svg, .pdf)",
    )


def run(args: argparse.Namespace) -> int:
    check_outputs(
        args,
        {"plot": (".svg",), "figure5": (".svg", ".pdf")},
        out=(".csv",),
        plot=FIGURE_SUFFIXES,
        figure5=FIGURE_SUFFIXES,
    )
    refuse_overwriting_inputs(args, ("out", "plot", "figure5"), [args.config])

    import dataclasses
    import math

    from gearfault.simulator.mesh.stiffness import mesh_stiffness

    scenario = scenario_from_args(args)
    cracked = scenario.crack is not None and scenario.crack.depth > 0
    refuse_idle_crack_flags(args, cracked, NO_DEPTH)
    refuse_cracked_wheel(scenario, cracked)
    options = scenario.mesh
    for name in ("slices", "positions_per_mesh_period", "quadrature_points"):
        value = getattr(args, name, None)
        if value is not None:
            options = replaced(options, {name: value}, {name: "--" + name.replace("_", "-")})
    if args.healthy_root_segment and not cracked:
        raise ValueError(f"--healthy-root-segment describes the crack, but {NO_DEPTH}")
    if args.healthy_root_segment:
        options = dataclasses.replace(options, crack_weakens_root_segment=False)
    table = mesh_stiffness(scenario.pair, scenario.crack, options)
    table.to_csv(args.out)
    k = table.stiffness
    print(
        f"wrote {args.out}: {table.size} positions, mean {table.mean:.6g} N/m, "
        f"min {k.min():.6g} N/m, max {k.max():.6g} N/m, ripple {100 * table.ripple:.3g} %"
    )
    if args.plot or args.figure5:
        from gearfault.plots.stiffness import figure5, plot_stiffness

        if args.plot:
            tables = {"this table": table}
            crack = scenario.crack
            if crack is not None and crack.depth > 0:
                tables = {
                    "healthy": mesh_stiffness(scenario.pair, None, options),
                    f"q = {crack.depth * 1e3:g} mm, ν = {math.degrees(crack.angle):.4g}°": table,
                }
            for path in plot_stiffness(tables, args.plot, title=table.description):
                print(f"wrote {path}")
        if args.figure5:
            for path in figure5(args.figure5, scenario.pair, options):
                print(f"wrote {path}")
    return 0
