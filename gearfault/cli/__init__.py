"""The ``gearfault`` command line: thin subcommands that parse, call the library and print.

Each subcommand is a module of this package defining ``NAME``, ``HELP``,
``add_arguments(parser)`` and ``run(args) -> int``; modules are found automatically, so a new
command is one new file.  Heavy imports belong inside ``run``.

Errors are one line on stderr with exit code 2, never a traceback: argument errors, bad
parameter values (``ValueError``), missing or unreadable files (``OSError``).
"""

from __future__ import annotations

import argparse
import importlib
import os
import pkgutil
import re
import signal
import sys
import threading
from collections.abc import Sequence
from types import ModuleType
from typing import Any, NoReturn

from gearfault.parallel import WorkerLostError

__all__ = ["join_negative_values", "main"]


class CliError(Exception):
    """An error to report to the user as one line, exit code 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:  # one line, exit 2
        raise CliError(f"{self.prog}: {message}")


# a negative number in exponent form ("-1e-3"), which argparse before Python 3.14 takes for an
# unknown option; its own negative-number pattern only knows "-1" and "-0.001"
_NEGATIVE_EXPONENT_NUMBER = re.compile(r"^-(?:\d+\.?\d*|\.\d+)[eE][-+]?\d+$")


def join_negative_values(argv: Sequence[str]) -> list[str]:
    """``["--flag", "-1e-3"]`` as ``["--flag=-1e-3"]``, so that argparse reads a negative
    exponent-form value as the value of the long option before it."""
    out: list[str] = []
    for token in argv:
        prev = out[-1] if out else ""
        if (
            _NEGATIVE_EXPONENT_NUMBER.match(token)
            and prev.startswith("--")
            and "=" not in prev
            and "--" not in out  # nor after the end of the options
        ):
            out[-1] = f"{prev}={token}"
        else:
            out.append(token)
    return out


def _command_modules() -> list[ModuleType]:
    mods = []
    for info in sorted(pkgutil.iter_modules(__path__), key=lambda m: m.name):
        if info.name.startswith("_") or info.name == "common":
            continue
        mod = importlib.import_module(f"{__name__}.{info.name}")
        if hasattr(mod, "NAME") and hasattr(mod, "run"):
            mods.append(mod)
    return mods


def build_parser() -> argparse.ArgumentParser:
    """The top-level parser with every subcommand."""
    from gearfault import __version__

    parser = _Parser(
        prog="gearfault",
        description="Dynamics and fault diagnosis of cracked helical gears.",
    )
    parser.add_argument("--version", action="version", version=f"gearfault {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for mod in _command_modules():
        p = sub.add_parser(mod.NAME, help=mod.HELP, description=mod.HELP)
        mod.add_arguments(p)
        p.set_defaults(_run=mod.run)
    return parser


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised in the main thread like Ctrl-C, so that every temporary file of an
    atomic write is removed on the way out (exit code 143 = 128 + SIGTERM)."""


def _raise_terminated(signum: int, frame: Any) -> None:
    raise Terminated


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``gearfault`` console script; returns the exit code."""
    if threading.current_thread() is not threading.main_thread():
        return _main(argv)  # signal handlers can be set in the main thread only
    previous = signal.signal(signal.SIGTERM, _raise_terminated)
    try:
        return _main(argv)
    except Terminated:  # during the command or after its own handlers
        print("gearfault: terminated", file=sys.stderr)
        return 143
    finally:
        # None: the previous handler was not set from Python; the default is the closest
        signal.signal(signal.SIGTERM, signal.SIG_DFL if previous is None else previous)


def _main(argv: Sequence[str] | None) -> int:
    try:
        parser = build_parser()
        args = parser.parse_args(join_negative_values(sys.argv[1:] if argv is None else argv))
        if not getattr(args, "_run", None):
            parser.print_help(sys.stderr)
            return 2
        code = int(args._run(args) or 0)
        sys.stdout.flush()  # a reader that went away shows here, inside the handlers
        return code
    except CliError as exc:
        print(str(exc).splitlines()[0] if str(exc) else "gearfault: error", file=sys.stderr)
        return 2
    except BrokenPipeError:
        # the reader of stdout went away (e.g. ``| head``): no error message, and no second
        # failure when Python flushes stdout at exit; 141 = 128 + SIGPIPE, as a shell reports
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 141
    except (ValueError, OSError, KeyError, WorkerLostError) as exc:
        msg = " ".join(str(exc).split()) or type(exc).__name__
        print(f"gearfault: error: {msg}", file=sys.stderr)
        return 2
    except Terminated:
        raise  # main() reports it, also when it arrives after these handlers
    except KeyboardInterrupt:
        print("gearfault: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
