"""Options shared by several subcommands, and their conversion to SI parameter objects.

The CLI speaks the units people type (r/min, degrees, metres for small lengths); the library
speaks SI only.  Every conversion happens here, and a value out of range is refused here in the
unit it was typed in, naming the flag (``--speed = -5 r/min is out of range; allowed (0,
954930] r/min``), not in the SI unit the library would report.
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import math
import os
import tempfile
from collections.abc import Callable, Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

from gearfault.params import (
    Crack,
    IntegrationOptions,
    ParameterError,
    Scenario,
    rad_per_s_to_rpm,
    rpm_to_rad_per_s,
)

__all__ = [
    "add_config_argument",
    "add_crack_arguments",
    "add_operating_arguments",
    "checked_output_dir",
    "scenario_from_args",
    "user_to_si",
]


@dataclasses.dataclass(frozen=True)
class _UserUnit:
    """A parameter typed in a unit other than SI, with the range the library allows (in SI)."""

    unit: str
    to_si: Callable[[float], float]
    from_si: Callable[[float], float]
    low: float
    high: float
    low_open: bool = False
    high_open: bool = False


_USER_UNITS: dict[str, _UserUnit] = {
    # the ranges are those gearfault.params checks (Operating.speed, Operating.error_phase,
    # Crack.angle); tests/test_sweep_cli.py pins them against the library
    "speed": _UserUnit("r/min", rpm_to_rad_per_s, rad_per_s_to_rpm, 0.0, 1e5, low_open=True),
    "error_phase": _UserUnit("deg", math.radians, math.degrees, -2.0 * math.pi, 2.0 * math.pi),
    "crack_angle": _UserUnit(
        "deg", math.radians, math.degrees, 0.0, math.pi / 2, low_open=True, high_open=True
    ),
}


def user_to_si(parameter: str, value: float, flag: str) -> float:
    """Convert ``value`` of ``parameter`` given as ``flag`` (r/min, degrees, else SI) to SI.

    A parameter typed in r/min or degrees is checked against the library's range here, so the
    error names ``flag`` and gives the value and the range in the flag's unit; an SI value
    passes unchanged (the library's own message is already in the unit typed).
    """
    u = _USER_UNITS.get(parameter)
    if u is None:
        return float(value)
    si = u.to_si(value)
    bad = not math.isfinite(si) or (
        si < u.low or (u.low_open and si == u.low) or si > u.high or (u.high_open and si == u.high)
    )
    if bad:
        left = "(" if u.low_open else "["
        right = ")" if u.high_open else "]"
        raise ValueError(
            f"{flag} = {value:.10g} {u.unit} is out of range; allowed "
            f"{left}{u.from_si(u.low):.10g}, {u.from_si(u.high):.10g}{right} {u.unit}"
        )
    return si


def checked_output_dir(path: str, flag: str = "--out") -> Path:
    """The output directory ``path`` given as ``flag``: checked now, created only when written.

    Refused up front (before any work) when it is a file or cannot be created or written to;
    it is not created here, so a command refused later leaves nothing behind.
    """
    if not str(path):
        raise ValueError(f"{flag} '': give a directory name")
    out = Path(path)
    if out.exists() and not out.is_dir():
        raise ValueError(f"{flag} {path!r}: exists and is not a directory")
    existing = next(p for p in (out.absolute(), *out.absolute().parents) if p.exists())
    if not existing.is_dir() or not os.access(existing, os.W_OK | os.X_OK):
        raise ValueError(f"{flag} {path!r}: cannot write under {str(existing)!r}")
    return out


STREAM_SUFFIXES = (".csv", ".json")
"""Formats written as plain text whatever the file is called: such an output may be a device
(``--csv /dev/null``, ``--json /dev/stdout``). Figures, ``.npz`` files and configs take their
format from the suffix, so they need a file name that has it."""

FIGURE_SUFFIXES = (".png", ".svg", ".pdf")
"""File types every ``--plot`` accepts (matplotlib's Agg, SVG and PDF writers)."""


def checked_output_file(
    path: str | None, flag: str, suffixes: tuple[str, ...] | None = None
) -> Path | None:
    """The output file ``path`` given as ``flag``: checked before any work, not created.

    Refused when it is a directory, when its suffix is not one of ``suffixes`` (if given), or
    when its directory cannot be created or written to; ``None`` (flag not given) passes.
    Checking every output first means a command refused on its last output leaves none of
    the others behind.
    """
    if path is None:
        return None
    out = Path(path)
    if not str(path):
        raise ValueError(f"{flag} '': give a file name")
    if out.is_dir():
        raise ValueError(f"{flag} {str(path)!r}: is a directory, not a file name")
    device = out.exists() and not out.is_file()  # /dev/null, a pipe: written into, not replaced
    streamed = device and suffixes is not None and set(suffixes) <= set(STREAM_SUFFIXES)
    if suffixes is not None and not streamed and out.suffix.lower() not in suffixes:
        raise ValueError(f"{flag} {str(path)!r}: must end in {', '.join(suffixes)}")
    if device:
        if not os.access(out, os.W_OK):
            raise ValueError(f"{flag} {str(path)!r}: cannot be written to")
        return out
    checked_output_dir(str(out.parent), flag)
    existing = next(q for q in (out.absolute().parent, *out.absolute().parents) if q.exists())
    try:  # permission bits do not tell (root, read-only mounts, /proc): try it
        with tempfile.TemporaryFile(dir=existing):
            pass
    except OSError as exc:
        raise ValueError(
            f"{flag} {str(path)!r}: cannot write under {str(existing)!r} ({exc.strerror or exc})"
        ) from exc
    return out


def check_outputs(
    args: argparse.Namespace,
    siblings: dict[str, tuple[str, ...]] | None = None,
    **suffixes: tuple[str, ...] | None,
) -> None:
    """:func:`checked_output_file` for every output option of a command, before any work.

    Keyword names are the options' ``args`` attributes (``plot=FIGURE_SUFFIXES`` checks
    ``--plot``); the value is the allowed suffixes, or ``None`` for any. ``siblings`` names the
    other formats an option also writes beside its file (``{"plot": (".svg",)}``: a figure's
    SVG copy); those files are checked too, and two options may not write the same file.
    """
    seen: dict[Path, str] = {}
    for name, allowed in suffixes.items():
        value = getattr(args, name, None)
        checked_output_file(None if value is None else str(value), f"--{name}", allowed)
        if value is None:
            continue
        given = Path(value)
        if given.exists() and not given.is_file():
            continue  # a device (/dev/null) or pipe: any number of writers may share it
        files = [given] + [
            given.with_suffix(s) for s in (siblings or {}).get(name, ()) if s != given.suffix
        ]
        for path in files:
            if path != given:  # a side file: the same checks as the file named
                checked_output_file(str(path), f"--{name} (also writes {path.suffix})")
            key = path.resolve()
            if key in seen and seen[key] != name:  # the later writer would replace it silently
                what = "name the same file" if path == given else "both write"
                raise ValueError(
                    f"--{seen[key]} and --{name} {what} {str(path)!r}; give each its own"
                )
            seen[key] = name


def refuse_overwriting_inputs(
    args: argparse.Namespace, flags: tuple[str, ...], inputs: Sequence[str | Path | None]
) -> None:
    """Refuse an output option (``args`` attribute names ``flags``) that is one of the
    ``inputs`` or lies inside an input directory: writing it would destroy what was read.
    ``None`` inputs (options not given) are skipped."""
    for flag in flags:
        value = getattr(args, flag, None)
        if value is not None:
            refuse_overwriting(f"--{flag}", value, inputs)


def refuse_overwriting(
    flag: str, output: str | Path, inputs: Sequence[str | Path | None], shown: str | None = None
) -> None:
    """Refuse the output file ``output`` of option ``flag`` when it is one of the ``inputs`` or
    lies inside an input directory. ``shown`` is the value as the user gave it (default
    ``output``)."""
    value = str(output) if shown is None else shown
    out = Path(output).resolve()
    for given in inputs:
        if given is None:
            continue
        inp = Path(given).resolve()
        if out == inp:
            raise ValueError(f"{flag} {value!r} would overwrite the input itself")
        if inp.is_dir() and inp in out.parents:
            raise ValueError(
                f"{flag} {value!r} lies inside the input directory {str(given)!r}; "
                "write results elsewhere (the input's files and checksums stay as read)"
            )


def add_config_argument(parser: argparse.ArgumentParser) -> None:
    """``--config FILE``: a TOML or JSON scenario (see :mod:`gearfault.config`)."""
    parser.add_argument(
        "--config", metavar="FILE", help="TOML or JSON config file (SI units); flags override it"
    )


def add_crack_arguments(parser: argparse.ArgumentParser) -> None:
    """``--crack-depth M``, ``--crack-angle DEG``, ``--crack-gear``, ``--crack-tooth``."""
    g = parser.add_argument_group("crack")
    g.add_argument("--crack-depth", type=float, metavar="M", help="crack depth q [m], e.g. 3e-3")
    g.add_argument("--crack-angle", type=float, metavar="DEG", help="crack angle ν [degrees]")
    g.add_argument("--crack-gear", choices=("pinion", "gear"), help="cracked gear (default pinion)")
    g.add_argument("--crack-tooth", type=int, metavar="N", help="cracked tooth index (default 0)")


def check_workers(args: argparse.Namespace) -> None:
    """Refuse execution options that cannot work or would do nothing, with the flag's name:
    ``--workers`` below 1, above 1 with ``--backend sequential`` (one process), or with a
    ``--scheduler`` (whose workers are set where it was started); ``--scheduler`` without
    ``--backend dask``."""
    workers = getattr(args, "workers", None)
    backend = getattr(args, "backend", None)
    scheduler = getattr(args, "scheduler", None)
    if workers is not None and workers < 1:
        raise ValueError(f"--workers = {workers} is out of range; allowed >= 1")
    if scheduler and backend != "dask":
        raise ValueError(f"--scheduler {scheduler!r} needs --backend dask, got --backend {backend}")
    if workers is not None and workers > 1 and backend == "sequential":
        raise ValueError(
            f"--workers {workers} does nothing with --backend sequential (every run in this "
            "one process): drop it, or choose --backend loky or dask"
        )
    if workers is not None and scheduler:
        raise ValueError(
            f"--workers {workers} does nothing with --scheduler: the cluster's workers are set "
            "where it was started"
        )


NO_DEPTH = "the crack depth is 0, so no run is cracked: give --crack-depth > 0"
"""Why a single run is uncracked (for :func:`refuse_idle_crack_flags`)."""


def refuse_idle_crack_flags(args: argparse.Namespace, cracked: bool, why: str) -> None:
    """Refuse ``--crack-angle``/``--crack-gear``/``--crack-tooth`` when no run is cracked:
    they describe a crack and did nothing without one. ``why`` says why no run is cracked and
    how to give a depth."""
    given = [
        "--" + name.replace("_", "-")
        for name in ("crack_angle", "crack_gear", "crack_tooth")
        if getattr(args, name, None) is not None
    ]
    if given and not cracked:
        verb = "describes" if len(given) == 1 else "describe"
        raise ValueError(f"{'/'.join(given)} {verb} the crack, but {why}")


def refuse_cracked_wheel(scenario: Scenario, cracked: bool) -> None:
    """Refuse a crack on the wheel (``--crack-gear gear``) for a cracked run: its tooth meshes
    once per wheel revolution, so the stiffness does not repeat over the one pinion revolution
    a stiffness table spans (the library says so too, naming a Python function)."""
    crack = scenario.crack
    if cracked and crack is not None and crack.gear == "gear":
        raise ValueError(
            "--crack-gear gear (or [crack].gear = 'gear' in --config): a cracked wheel tooth "
            "meshes once per wheel revolution, so its mesh stiffness does not repeat over the "
            "one pinion revolution the command line's stiffness tables and runs use; crack the "
            "pinion (the Python API computes the wheel's case over the common period: "
            "gearfault.simulator.mesh.stiffness.mesh_stiffness_over)"
        )


def refuse_unused_config_crack(args: argparse.Namespace, scenario: Scenario, command: str) -> None:
    """Refuse a ``--config`` crack depth that ``command`` (sweep, waterfall: depths from
    ``--crack-depths``) would silently drop."""
    crack = scenario.crack
    if crack is not None and crack.depth > 0 and getattr(args, "crack_depths", None) is None:
        raise ValueError(
            f"--config {args.config}: its crack depth {crack.depth:g} m is not used by {command}, "
            f"whose curves take their depths from --crack-depths: give them there (e.g. "
            f"--crack-depths 0,{crack.depth:g})"
        )


def flagged(exc: ValueError, flag: str) -> ValueError:
    """``exc`` as the user should read it: a :class:`~gearfault.params.ParameterError` with
    ``flag`` in place of the library's field name, anything else after ``flag: ``."""
    if isinstance(exc, ParameterError):
        return ValueError(exc.for_flag(flag))
    return ValueError(f"{flag}: {exc}")


def replaced(obj: Any, changes: dict[str, Any], flag_of: dict[str, str]) -> Any:
    """``dataclasses.replace(obj, **changes)``, a refusal naming the flag (``flag_of[field]``)
    whose value is wrong rather than the library's field."""
    try:
        return dataclasses.replace(obj, **changes)
    except ValueError as exc:
        for name, value in changes.items():
            try:
                dataclasses.replace(obj, **{name: value})
            except ValueError as single:
                raise flagged(single, flag_of[name]) from exc
        raise


@contextlib.contextmanager
def parameter_flags(flags: Mapping[str, str]) -> Iterator[None]:
    """Report a :class:`~gearfault.params.ParameterError` of one of ``flags``' parameters
    (``owner.name``, or ``name`` for a plain argument, → flag) after the flag that set it."""
    try:
        yield
    except ParameterError as exc:
        flag = flags.get(exc.key)
        if flag is None:
            raise
        raise flagged(exc, flag) from exc


RECORDING_FLAGS = {
    "teeth": "--teeth",
    "window_revolutions": "--window-revs",
    "samples_per_revolution": "--samples-per-rev",
    "sideband_spacing": "--sideband-spacing",
    "chunk_samples": "--chunk-samples",
    "delimiter": "--delimiter",
    "RevolutionSource.period": "--period",
    "RevolutionSource.pulses_per_revolution": "--pulses-per-rev",
    "RevolutionSource.half_band": "--half-band",
    "RevolutionSource.harmonic": "--mesh-harmonic",
}
"""Parameters of reading a recording into windows and the flags of ``features`` and
``train --recordings`` that set them."""


INTEGRATION_FLAGS = {
    "steps_per_mesh_period": "--steps-per-mesh-period",
    "transient_revolutions": "--transient-revolutions",
    "record_revolutions": "--record-revolutions",
    "keep_every": "--keep-every",
    "steady_state_tolerance": "--steady-tolerance",
}
"""Integration fields and the flags that set them (``args`` attribute: the flag's name)."""


def integration_from_args(
    args: argparse.Namespace, options: IntegrationOptions
) -> IntegrationOptions:
    """``options`` with the integration flags given on the command line applied."""
    changes: dict[str, Any] = {}
    for name, flag in INTEGRATION_FLAGS.items():
        value = getattr(args, flag[2:].replace("-", "_"), None)
        if value is not None:
            changes[name] = value
    return replaced(options, changes, INTEGRATION_FLAGS) if changes else options


def add_operating_arguments(parser: argparse.ArgumentParser) -> None:
    """Operating-point flags in user units."""
    g = parser.add_argument_group("operating point")
    g.add_argument("--speed", type=float, metavar="RPM", help="pinion speed [r/min]")
    g.add_argument("--torque", type=float, metavar="NM", help="input torque [N·m]")
    g.add_argument("--backlash", type=float, metavar="M", help="half backlash b [m]")
    g.add_argument("--error-amplitude", type=float, metavar="M", help="error amplitude er₁ [m]")
    g.add_argument("--mean-error", type=float, metavar="M", help="mean error e₀ [m]")
    g.add_argument("--damping-ratio", type=float, metavar="Z", help="mesh damping ratio ζ_m")
    g.add_argument("--bearing-damping-ratio", type=float, metavar="Z", help="bearing damping ζ_b")


def scenario_from_args(args: argparse.Namespace) -> Scenario:
    """The scenario of ``--config`` (or the paper's defaults) with the flags applied, in SI."""
    from gearfault.config import load_config

    scenario = load_config(args.config) if getattr(args, "config", None) else Scenario()
    op_changes: dict[str, float] = {}
    mapping: dict[str, tuple[str, Callable[[float], float]]] = {
        "speed": ("speed", lambda rpm: user_to_si("speed", rpm, "--speed")),
        "torque": ("input_torque", float),
        "backlash": ("backlash", float),
        "error_amplitude": ("error_amplitude", float),
        "mean_error": ("mean_error", float),
        "damping_ratio": ("mesh_damping_ratio", float),
        "bearing_damping_ratio": ("bearing_damping_ratio", float),
    }
    flag_of: dict[str, str] = {}
    for flag, (name, convert) in mapping.items():
        value = getattr(args, flag, None)
        if value is not None:
            op_changes[name] = convert(value)
            flag_of[name] = "--" + flag.replace("_", "-")
    if op_changes:  # say which flag: the library names its own field
        scenario = scenario.with_(operating=replaced(scenario.operating, op_changes, flag_of))
    depth = getattr(args, "crack_depth", None)
    angle = getattr(args, "crack_angle", None)
    gear = getattr(args, "crack_gear", None)
    tooth = getattr(args, "crack_tooth", None)
    if any(v is not None for v in (depth, angle, gear, tooth)):
        base = scenario.crack or Crack(depth=0.0)
        changes: dict[str, Any] = {}
        if depth is not None:
            changes["depth"] = depth
        if angle is not None:
            changes["angle"] = user_to_si("crack_angle", angle, "--crack-angle")
        if gear is not None:
            changes["gear"] = gear
        if tooth is not None:
            changes["tooth"] = tooth
        crack_flags = {key: f"--crack-{key}" for key in changes}
        crack = replaced(base, changes, crack_flags)
        try:  # the crack against the pair: its tooth count, the depth against the tooth
            scenario = scenario.with_(crack=crack)
        except ParameterError as exc:
            if exc.owner == "Crack" and exc.name in changes:
                raise flagged(exc, crack_flags[exc.name]) from exc
            if exc.owner != "Crack" or not getattr(args, "config", None):
                raise
            # the value came from --config and a flag made it invalid (another gear, angle)
            by = "/".join(crack_flags.values())
            raise ValueError(
                f"config file {args.config!r} [crack].{exc.name}{exc.detail} (with {by})"
            ) from exc
    return scenario
