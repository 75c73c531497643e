"""``gearfault config``: write the default (or a given) scenario as a TOML/JSON config file."""

from __future__ import annotations

import argparse

from gearfault.cli.common import (
    add_config_argument,
    add_crack_arguments,
    add_operating_arguments,
    check_outputs,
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

    # (crack flags without a depth are kept: the file's [crack] then names the tooth, angle and
    # gear that a later --crack-depth cracks)
    scenario = scenario_from_args(args)
    dump_config(scenario, args.out)
    print(f"wrote {args.out}")
    return 0
