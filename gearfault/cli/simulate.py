"""``gearfault simulate``: one dynamic run of the pair, saved as ``.npz`` (optional figure)."""

from __future__ import annotations

import argparse

from gearfault.cli.common import (
    FIGURE_SUFFIXES,
    NO_DEPTH,
    add_config_argument,
    add_crack_arguments,
    add_operating_arguments,
    check_outputs,
    integration_from_args,
    refuse_cracked_wheel,
    refuse_idle_crack_flags,
    refuse_overwriting_inputs,
    scenario_from_args,
)

NAME = "simulate"
HELP = "simulate the pair's dynamic response (fast RK4 or solve_ivp reference) to a .npz file"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_config_argument(parser)
    add_operating_arguments(parser)
    add_crack_arguments(parser)
    g = parser.add_argument_group("integration (override the config file)")
    g.add_argument(
        "--steps-per-mesh-period", type=int, metavar="N", help="RK4 steps per mesh period"
    )
    g.add_argument(
        "--transient-revolutions",
        type=int,
        metavar="N",
        help="pinion revolutions discarded as transient",
    )
    g.add_argument(
        "--record-revolutions", type=int, metavar="N", help="pinion revolutions recorded"
    )
    g.add_argument("--keep-every", type=int, metavar="K", help="store every K-th step")
    g.add_argument(
        "--strobes-only",
        action="store_true",
        help="store only the mesh and revolution strobes (no time series)",
    )
    g.add_argument(
        "--steady-tolerance",
        type=float,
        metavar="TOL",
        help="end the transient once the revolution strobe repeats to TOL (relative)",
    )
    parser.add_argument(
        "--method",
        choices=("fast", "reference"),
        default="fast",
        help="fast compiled RK4 (default) or the solve_ivp reference path",
    )
    parser.add_argument(
        "--stiffness-csv",
        metavar="FILE",
        help="use this stiffness table (CSV, see `gearfault stiffness`) instead of "
        "the potential-energy model",
    )
    parser.add_argument("--out", required=True, metavar="FILE", help="output response (.npz)")
    parser.add_argument("--plot", metavar="FILE", help="also draw the four-panel figure (.png)")
    parser.add_argument(
        "--dof",
        choices=("y1", "z1", "y2", "z2", "x"),
        default="y1",
        help="displacement shown in the figure (default y1)",
    )


def run(args: argparse.Namespace) -> int:
    check_outputs(args, out=(".npz",), plot=FIGURE_SUFFIXES)
    refuse_overwriting_inputs(args, ("out", "plot"), [args.config, args.stiffness_csv])
    if args.dof != "y1" and not args.plot:
        raise ValueError("--dof applies to --plot (the displacement shown in the figure)")

    import dataclasses

    from gearfault.simulator.dynamics.simulate import simulate, stiffness_for
    from gearfault.simulator.mesh.table import StiffnessTable

    scenario = scenario_from_args(args)
    cracked = scenario.crack is not None and scenario.crack.depth > 0
    refuse_idle_crack_flags(args, cracked, NO_DEPTH)
    refuse_cracked_wheel(scenario, cracked)
    if args.strobes_only and args.keep_every is not None:
        raise ValueError(
            "--keep-every thins the stored series, and --strobes-only stores none: drop one"
        )
    options = integration_from_args(args, scenario.integration)
    if args.strobes_only:
        options = dataclasses.replace(options, store_series=False)
    if args.stiffness_csv:
        if scenario.crack is not None and scenario.crack.depth > 0:
            raise ValueError(
                f"--stiffness-csv {args.stiffness_csv!r} gives the whole stiffness table, cracked "
                f"or not; a crack (depth {scenario.crack.depth:g} m, from --crack-* or --config) "
                "cannot be applied to it and would be recorded for a run it did not shape: drop "
                "one of them"
            )
        try:
            table = StiffnessTable.from_csv(
                args.stiffness_csv, pinion_teeth=scenario.pair.pinion.teeth
            )
        except ValueError as exc:  # (the table's own checks name the stiffness table)
            raise ValueError(f"--stiffness-csv {args.stiffness_csv}: {exc}") from exc
    else:
        table = stiffness_for(scenario.pair, scenario.crack, scenario.mesh)
    response = simulate(
        scenario.pair,
        scenario.operating,
        table,
        options,
        method=args.method,
        crack=scenario.crack,
    )
    response.save(args.out)
    run_info = response.parameters["run"]
    steady = (
        f", steady after {run_info['transient_revolutions_run']} rev (period "
        f"{run_info['steady_period_revolutions']} rev)"
        if run_info["steady_state_reached"]
        else ""
    )
    force = (
        f", mesh force {response.mesh_force.min():.4g} … {response.mesh_force.max():.4g} N, "
        f"contact loss {100 * response.contact_loss_fraction():.3g} %, back-side "
        f"{100 * response.back_impact_fraction():.3g} %"
        if response.time.size
        else ""
    )
    print(
        f"wrote {args.out}: {response.time.size} samples, {response.mesh_strobe_time.size} mesh "
        f"strobes, {response.revolution_strobe_time.size} revolution strobes{force}{steady}"
    )
    if args.plot:
        from gearfault.plots.response import plot_response

        plot_response(response, args.plot, dof=args.dof)
        print(f"wrote {args.plot}")
    return 0
