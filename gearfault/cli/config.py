"""``gearfault config``: write the default (or a given) scenario as a TOML/JSON config file."""

from __future__ import annotations

import argparse

from gearfault.cli.common import (
    NO_DEPTH,
    add_config_argument,
    add_crack_arguments,
    add_operating_arguments,
    check_outputs,
    refuse_idle_crack_flags,
    scenario_from_args,
)

NAME = "config"
HELP = "write a complete config file (the paper's defaults, or --config with flags applied)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_config_argument(parser)
    add_operating_arguments(parser)
    add_crack_arguments(parser)
    parser.add_argument("--out", required=True, metavar="FILE", help="output .toml or .json")


def run(args: argparse.Namespace) -> int:
    check_outputs(args, out=(".toml", ".json"))

    from gearfault.config import dump_config

    scenario = scenario_from_args(args)
    cracked = scenario.crack is not None and scenario.crack.depth > 0
    refuse_idle_crack_flags(args, cracked, NO_DEPTH)
    dump_config(scenario, args.out)
    print(f"wrote {args.out}")
    return 0
