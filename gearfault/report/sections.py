"""The sections of the report, each built from one part of the results directory.

Every builder takes the results directory and returns a :class:`Section`: its HTML, whether
anything was found (``status``), how many figures it embeds and a one-line summary for the
overview.  A part that is absent gives a "not computed" note naming the command that makes
it; a file that cannot be read is reported with the reason; nothing is made up.
"""

from __future__ import annotations

import html
import json
import math
import platform
import sys
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from gearfault.fileio import reading
from gearfault.report.figures import (
    confusion_matrix_png,
    figure_png,
    indicator_trend_png,
    labelled_sections_png,
    stiffness_png,
)
from gearfault.report.html import Figure, format_value, table
from gearfault.report.layout import LAYOUT, LayoutEntry

__all__ = [
    "SECTION_BUILDERS",
    "Section",
    "bifurcation_section",
    "dataset_section",
    "diagnosis_section",
    "evaluation_section",
    "extra_figures_section",
    "measured_section",
    "models_section",
    "provenance_section",
    "response_section",
    "scorecard_section",
    "state_windows",
    "stiffness_section",
]

Status = str  # "computed", "not computed", "unreadable"


def unreadable_reason(exc: BaseException) -> str:
    """Why a results file could not be read, in words rather than a library's exception text
    (numpy's advice to load pickles, a JSON decoder's class name)."""
    import json

    text = " ".join(str(exc).split())
    if isinstance(exc, ValueError) and "allow_pickle" in text:
        return "holds Python objects (pickled data), which gearfault never loads"
    if isinstance(exc, json.JSONDecodeError):
        return f"not valid JSON ({exc.msg} at line {exc.lineno}, column {exc.colno})"
    if type(exc).__name__ == "ParserError":  # pandas: not a table of the expected shape
        return f"not a CSV table of the expected layout ({text})"
    return text or type(exc).__name__


@dataclass(frozen=True)
class Section:
    """One section of the report.

    Attributes
    ----------
    key : str
        Its HTML id (``stiffness``, ``bifurcation`` …).
    title : str
        Heading.
    status : {"computed", "not computed", "unreadable"}
        ``computed`` when at least one result was shown; ``unreadable`` when files were
        found but none could be read.
    body : str
        The section's HTML (without the heading).
    figures : int
        Embedded figures.
    summary : str
        One line for the overview table.
    sources : tuple of str
        Files read, relative to the results directory.
    problems : tuple of str
        Files that could not be read, with the reason.
    """

    key: str
    title: str
    status: Status
    body: str
    figures: int
    summary: str
    sources: tuple[str, ...] = ()
    problems: tuple[str, ...] = field(default_factory=tuple)

    def to_html(self) -> str:
        """``<section>`` with heading and body."""
        return (
            f'<section id="{self.key}" data-status="{html.escape(self.status)}">'
            f"<h2>{html.escape(self.title)}</h2>{self.body}</section>"
        )


class _Builder:
    """Accumulates the parts of a section."""

    def __init__(self, root: Path, key: str, title: str) -> None:
        self.root = root
        self.key = key
        self.title = title
        self.parts: list[str] = []
        self.figures = 0
        self.sources: list[str] = []
        self.problems: list[str] = []
        self.shown = 0

    def rel(self, path: Path) -> str:
        try:
            return str(path.relative_to(self.root))
        except ValueError:
            return str(path)

    def add(self, text: str) -> None:
        self.parts.append(text)

    def heading(self, text: str) -> None:
        self.parts.append(f"<h3>{html.escape(text)}</h3>")

    def paragraph(self, text: str, css: str = "") -> None:
        cls = f' class="{css}"' if css else ""
        self.parts.append(f"<p{cls}>{html.escape(text)}</p>")

    def figure(self, png: bytes, caption: str) -> None:
        self.parts.append(Figure(png, caption).to_html())
        self.figures += 1

    def table(self, rows: Iterable[Any], columns: Sequence[str] | None = None, **kw: Any) -> None:
        self.parts.append(table(rows, columns, **kw))

    def missing(self, entries: Sequence[LayoutEntry] | LayoutEntry, extra: str = "") -> None:
        items = [entries] if isinstance(entries, LayoutEntry) else list(entries)
        lines = "".join(
            f"<li><code>{html.escape(e.pattern)}</code> ({html.escape(e.what)}): "
            f"<code>{html.escape(e.command)}</code></li>"
            for e in items
        )
        note = f"<p>{html.escape(extra)}</p>" if extra else ""
        self.parts.append(
            f'<div class="missing"><strong>Not computed.</strong> Nothing found at{note}'
            f"<ul>{lines}</ul></div>"
        )

    def problem(self, path: Path, exc: BaseException) -> None:
        text = f"{self.rel(path)}: {unreadable_reason(exc)}"
        self.problems.append(text)
        self.parts.append(
            f'<div class="missing"><strong>Could not read</strong> {html.escape(text)}</div>'
        )

    def source(self, path: Path) -> None:
        self.sources.append(self.rel(path))
        self.shown += 1

    def build(self, summary: str) -> Section:
        if self.shown:
            status = "computed"
        elif self.problems:
            status = "unreadable"
        else:
            status = "not computed"
        return Section(
            self.key,
            self.title,
            status,
            "".join(self.parts),
            self.figures,
            summary,
            tuple(self.sources),
            tuple(self.problems),
        )


def _entry(pattern: str) -> LayoutEntry:
    for e in LAYOUT:
        if e.pattern == pattern:
            return e
    raise KeyError(pattern)


def _files(root: Path, pattern: str) -> list[Path]:
    return sorted(p for p in root.glob(pattern) if p.is_file() and not p.name.startswith("."))


def _read_json(path: Path) -> Any:
    return json.loads(path.read_text(encoding="utf-8"))


def _readable_json(b: _Builder, root: Path, pattern: str) -> Iterator[tuple[Path, Any]]:
    """``(path, data)`` of every JSON file matching ``pattern`` that can be read.

    A file that cannot be read is reported on ``b`` and skipped; a read one is recorded as a
    source of the section.
    """
    for path in _files(root, pattern):
        try:
            data = _read_json(path)
        except (OSError, ValueError) as exc:
            b.problem(path, exc)
            continue
        b.source(path)
        yield path, data


def _flatten(data: Mapping[str, Any], prefix: str = "") -> list[tuple[str, Any]]:
    rows: list[tuple[str, Any]] = []
    for key, value in data.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            rows.extend(_flatten(value, name + "."))
        elif (
            isinstance(value, list)
            and len(value) <= 12
            and all(isinstance(v, int | float | str | bool) or v is None for v in value)
        ):
            rows.append((name, ", ".join(format_value(v) for v in value)))
        elif isinstance(value, list):
            rows.append((name, f"[{len(value)} items]"))
        else:
            rows.append((name, value))
    return rows


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float | np.integer | np.floating) and not isinstance(value, bool)


def _finite(value: Any) -> bool:
    return _is_number(value) and math.isfinite(float(value))


# ---------------------------------------------------------------------------------------------
# provenance
# ---------------------------------------------------------------------------------------------
def _scenario_rows(root: Path, b: _Builder) -> list[tuple[str, Any]] | None:
    run = root / "run.json"
    if run.is_file():
        try:
            data = _read_json(run)
            if isinstance(data.get("scenario"), Mapping):
                return _flatten(data["scenario"])
        except (OSError, ValueError):
            pass
    scenario = root / "scenario.toml"
    if scenario.is_file():
        try:
            from gearfault.config import load_config, scenario_to_dict

            rows = _flatten(scenario_to_dict(load_config(scenario)))
            b.source(scenario)
            return rows
        except (OSError, ValueError) as exc:
            b.problem(scenario, exc)
    return None


def _recorded_versions(root: Path) -> list[tuple[str, str]]:
    """(file, gearfault version) of every data file that records the version it was made with."""
    out: list[tuple[str, str]] = []
    for path in _files(root, "datasets/*/manifest.json"):
        try:
            out.append((str(path.relative_to(root)), str(_read_json(path)["package_version"])))
        except (OSError, ValueError, KeyError, TypeError):
            continue
    for path in _files(root, "models/*.json"):
        try:
            out.append((str(path.relative_to(root)), str(_read_json(path)["package_version"])))
        except (OSError, ValueError, KeyError, TypeError):
            continue
    for path in _files(root, "responses/*.npz"):
        try:
            with reading(path, "a response file"), np.load(path, allow_pickle=False) as data:
                meta = json.loads(str(data["parameters_json"]))
            out.append((str(path.relative_to(root)), str(meta["gearfault_version"])))
        except (OSError, ValueError, KeyError, TypeError):
            continue
    return out


def provenance_section(root: Path) -> Section:
    """Package version, platform, the demo's settings and stage times, the scenario, and
    every assumed default (:mod:`gearfault.assumptions`)."""
    from gearfault import __version__
    from gearfault.assumptions import as_table

    b = _Builder(root, "provenance", "Parameters and provenance")
    b.table(
        [
            ("gearfault version (report builder)", __version__),
            ("Python", sys.version.split()[0]),
            ("platform", platform.platform()),
            ("results directory", str(root)),
        ],
        header=("item", "value"),
    )
    run = root / "run.json"
    summary = f"gearfault {__version__}"
    if run.is_file():
        try:
            data = _read_json(run)
            b.source(run)
            b.heading("Run (run.json)")
            top = [
                (k, v)
                for k, v in data.items()
                if k not in ("scenario", "stages", "settings") and not isinstance(v, dict | list)
            ]
            if top:
                b.table(top, header=("item", "value"))
            if isinstance(data.get("settings"), Mapping):
                b.heading("Settings")
                b.table(_flatten(data["settings"]), header=("setting", "value"))
            stages = data.get("stages")
            if isinstance(stages, list) and stages:
                b.heading("Stages and wall times")
                b.table(
                    [
                        (s.get("name", ""), s.get("seconds", float("nan")), s.get("result", ""))
                        for s in stages
                        if isinstance(s, Mapping)
                    ],
                    header=("stage", "wall time [s]", "result"),
                )
                total = data.get("total_seconds")
                if _finite(total):
                    # run.json is written before the report stage, which it cannot time
                    summary += f"; demo wall time {float(total):.1f} s before this report"
                commands = [
                    c for s in stages if isinstance(s, Mapping) for c in s.get("commands", [])
                ]
                if commands:
                    b.paragraph(
                        "The commands the demo ran (RESULTS = this directory); typing them "
                        "gives the same results directory:"
                    )
                    b.add("<pre>" + html.escape("\n".join(commands)) + "</pre>")
        except (OSError, ValueError) as exc:
            b.problem(run, exc)
    rows = _scenario_rows(root, b)
    b.heading("Scenario (SI units)")
    if rows:
        b.table(rows, header=("parameter", "value"))
    else:
        b.missing(
            [_entry("scenario.toml"), _entry("run.json")],
            "Each data file below also records the parameters that made it.",
        )
    versions = _recorded_versions(root)
    if versions:
        b.heading("Package versions recorded in the data files")
        b.table(
            [
                (f, v, "" if v == __version__ else "differs from this gearfault")
                for f, v in versions
            ],
            header=("file", "gearfault version", "note"),
        )
    b.heading("Assumed defaults (values the paper does not give)")
    b.table(
        [(a["name"], a["value"], a["unit"], a["reasoning"]) for a in as_table()],
        header=("name", "value", "unit", "reasoning"),
    )
    return b.build(summary)


# ---------------------------------------------------------------------------------------------
# stiffness
# ---------------------------------------------------------------------------------------------
def _csv_description(path: Path) -> str:
    with open(path, encoding="utf-8") as fh:
        for _ in range(4):
            line = fh.readline()
            if line.startswith("#") and "pinion_teeth=" not in line:
                return line[1:].strip()
    return ""


def stiffness_section(root: Path) -> Section:
    """Stiffness tables (``stiffness/*.csv``): their statistics and curves; stiffness figures
    (``stiffness/*.png``) as they are."""
    from gearfault.simulator.mesh.table import StiffnessTable

    b = _Builder(root, "stiffness", "Mesh stiffness")
    tables: dict[str, StiffnessTable] = {}
    rows = []
    for path in _files(root, "stiffness/*.csv"):
        try:
            t = StiffnessTable.from_csv(path)
        except (OSError, ValueError) as exc:
            b.problem(path, exc)
            continue
        b.source(path)
        tables[path.stem] = t
        k = t.stiffness
        rows.append(
            {
                "file": b.rel(path),
                "description": _csv_description(path),
                "positions": t.size,
                "mean [N/m]": t.mean,
                "min [N/m]": float(k.min()),
                "max [N/m]": float(k.max()),
                "ripple (max−min)/mean [%]": 100.0 * t.ripple,
            }
        )
    if rows:
        b.paragraph(
            "Mesh stiffness along the transverse line of action over one pinion revolution "
            "(a cracked tooth shows once per revolution)."
        )
        b.table(rows)
        b.figure(
            stiffness_png(tables, title="stiffness tables of this results directory"),
            "Stiffness tables over one pinion revolution: " + ", ".join(tables),
        )
    for path in _files(root, "stiffness/*.png"):
        try:
            png = path.read_bytes()
            b.figure(png, f"{b.rel(path)}")
            b.source(path)
        except (OSError, ValueError) as exc:
            b.problem(path, exc)
    if not rows and not b.figures:
        b.missing([_entry("stiffness/*.csv"), _entry("stiffness/*.png")])
    summary = f"{len(rows)} tables, {b.figures} figures"
    if rows:
        healthy = [r for r in rows if "healthy" in str(r["file"]) + str(r["description"])]
        if healthy:
            summary += f"; healthy mean {healthy[0]['mean [N/m]']:.4g} N/m"
    return b.build(summary)


# ---------------------------------------------------------------------------------------------
# bifurcation sweeps
# ---------------------------------------------------------------------------------------------
def state_windows(points: Sequence[Any], factor: float = 1.0) -> list[dict[str, Any]]:
    """Contiguous runs of one motion detail along a branch.

    Parameters
    ----------
    points : sequence of SweepPoint
        One branch, ordered by value.
    factor : float
        Display factor of the values (SI × factor) [display unit per SI unit].

    Returns
    -------
    list of dict
        ``from``, ``to`` (display unit), ``state``, ``detail``, ``runs``.
    """
    out: list[dict[str, Any]] = []
    for p in points:
        state = p.state if p.ok else "failed"
        detail = p.detail if p.ok else "diverged"
        if out and out[-1]["state"] == state and out[-1]["detail"] == detail:
            out[-1]["to"] = p.value * factor
            out[-1]["runs"] += 1
        else:
            out.append(
                {
                    "from": p.value * factor,
                    "to": p.value * factor,
                    "state": state,
                    "detail": detail,
                    "runs": 1,
                }
            )
    return out


def _depth_label(depth: float) -> str:
    if math.isnan(depth):
        return "crack depth swept"
    return "healthy (q = 0)" if depth == 0.0 else f"q = {depth * 1e3:g} mm"


def bifurcation_section(root: Path) -> Section:
    """Every ``sweeps/*/sweep.npz``: diagrams at the mesh and revolution strobes coloured by
    motion state, and the windows of each state per crack depth."""
    from gearfault.plots.bifurcation import display_units, plot_bifurcation
    from gearfault.simulator.sweep import BifurcationResult

    b = _Builder(root, "bifurcation", "Bifurcation diagrams")
    n_runs = 0
    names = []
    for path in _files(root, "sweeps/*/sweep.npz"):
        try:
            result = BifurcationResult.load(path)
        except (OSError, ValueError, KeyError) as exc:
            b.problem(path, exc)
            continue
        b.source(path)
        names.append(path.parent.name)
        factor, unit, label = display_units(result.parameter)
        b.heading(f"{path.parent.name}: {label} [{unit}] ({b.rel(path)})")
        n_runs += len(result.points)
        counts = []
        for depth in result.crack_depths:
            for branch in result.branches:
                try:
                    pts = result.branch(depth, branch)
                except ValueError:
                    continue
                c: dict[str, Any] = {"crack": _depth_label(depth), "branch": branch}
                for state in ("periodic", "quasi-periodic", "chaotic"):
                    c[state] = sum(1 for p in pts if p.ok and p.state == state)
                c["failed"] = sum(1 for p in pts if not p.ok)
                counts.append(c)
        b.paragraph(
            f"{len(result.points)} runs: {result.values.size} values of {label} from "
            f"{format_value(result.values.min() * factor)} to "
            f"{format_value(result.values.max() * factor)} {unit}, crack depths "
            + ", ".join(_depth_label(d) for d in result.crack_depths)
            + f", continuation {result.continuation}."
        )
        b.table(counts)
        for section in ("mesh", "revolution"):
            fig = plot_bifurcation(result, None, section=section, layout="panels", marker_size=4.0)
            b.figure(
                figure_png(fig),
                f"Bifurcation diagram over {label} [{unit}], pinion y₁ at the {section} strobe; "
                "colour = motion state (periodic / quasi-periodic / chaotic).",
            )
        windows = []
        for depth in result.crack_depths:
            for branch in result.branches:
                try:
                    pts = result.branch(depth, branch)
                except ValueError:
                    continue
                for w in state_windows(pts, factor):
                    windows.append({"crack": _depth_label(depth), "branch": branch, **w})
        b.add("<p>Windows of each motion state (consecutive values with the same result):</p>")
        b.table(
            windows,
            ["crack", "branch", "from", "to", "state", "detail", "runs"],
            header=["crack", "branch", f"from [{unit}]", f"to [{unit}]", "state", "detail", "runs"],
        )
    if not names:
        b.missing(_entry("sweeps/*/sweep.npz"))
    return b.build(f"{len(names)} sweeps, {n_runs} runs")


# ---------------------------------------------------------------------------------------------
# responses
# ---------------------------------------------------------------------------------------------
def response_section(root: Path) -> Section:
    """Every ``responses/*.npz``: the four-panel figure (time, spectrum, phase portrait,
    Poincaré section) and its operating point."""
    from gearfault.plots.response import plot_response
    from gearfault.simulator.dynamics.response import Response

    b = _Builder(root, "responses", "Responses (four panels)")
    rows = []
    figures: list[tuple[bytes, str]] = []
    for path in _files(root, "responses/*.npz"):
        try:
            resp = Response.load(path)
        except (OSError, ValueError, KeyError) as exc:
            b.problem(path, exc)
            continue
        b.source(path)
        params = resp.parameters
        op = params.get("operating", {})
        crack = params.get("crack") or {}
        depth = float(crack.get("depth", 0.0)) if crack else 0.0
        y1 = resp.y1
        rows.append(
            {
                "file": b.rel(path),
                "speed [r/min]": float(op.get("speed", float("nan"))) * 60.0 / (2.0 * math.pi),
                "b [µm]": float(op.get("backlash", float("nan"))) * 1e6,
                "er₁ [µm]": float(op.get("error_amplitude", float("nan"))) * 1e6,
                "ζ_m": float(op.get("mesh_damping_ratio", float("nan"))),
                "crack q [mm]": depth * 1e3,
                "y₁ AC rms [µm]": float(np.sqrt(np.mean((y1 - y1.mean()) ** 2))) * 1e6
                if y1.size
                else float("nan"),
                "contact loss [%]": 100.0 * resp.contact_loss_fraction(),
                "back impacts [%]": 100.0 * resp.back_impact_fraction(),
                "f_m [Hz]": resp.mesh_frequency,
            }
        )
        if y1.size:
            fig = plot_response(resp, None, title=path.stem)
            figures.append(
                (
                    figure_png(fig),
                    f"{path.stem}: (a) pinion y₁ against time, (b) amplitude spectrum with "
                    "n·f_m ± m·f_r marked, (c) phase portrait, (d) Poincaré section.",
                )
            )
    if rows:
        b.table(rows)
        for png, caption in figures:
            b.figure(png, caption)
    else:
        b.missing(_entry("responses/*.npz"))
    return b.build(f"{len(rows)} responses")


# ---------------------------------------------------------------------------------------------
# datasets
# ---------------------------------------------------------------------------------------------
def _count_table(frame: Any, column: str) -> dict[str, int]:
    if column not in frame:
        return {}
    return {str(k): int(v) for k, v in frame[column].value_counts().sort_index().items()}


def _section_axes(manifest: Mapping[str, Any]) -> tuple[str, str, float, float]:
    coords = ("y1", "v_y1")
    recipe = manifest.get("recipe", {})
    if isinstance(recipe, Mapping):
        sec = recipe.get("sections", {})
        if isinstance(sec, Mapping) and isinstance(sec.get("coordinates"), list | tuple):
            coords = tuple(sec["coordinates"])[:2]

    def axis(name: str) -> tuple[str, float]:
        if name.startswith("v_"):
            return f"{name} [mm/s]", 1e3
        return f"{name} [µm]", 1e6

    (xl, xf), (yl, yf) = axis(coords[0]), axis(coords[1])
    return xl, yl, xf, yf


def _example_runs(runs: Any) -> list[tuple[str, int]]:
    """(title, run id) of the deepest-cracked regular faulty run, its healthy twin, and a
    chaotic run (as available)."""
    if not {"run_id", "run_label", "status"} <= set(runs.columns):
        return []
    ok = runs[runs["status"] == "ok"]

    def title(row: Any) -> str:
        return (
            f"run {int(row['run_id'])}: {row['run_label']}, {row.get('state', '')}, "
            f"q = {float(row.get('crack_depth', float('nan'))) * 1e3:.3g} mm, "
            f"b = {float(row.get('backlash', float('nan'))) * 1e6:.3g} µm"
        )

    chosen: list[Any] = []
    faulty = ok[ok["run_label"] == "faulty"]
    if len(faulty):
        row = faulty.sort_values(["crack_depth", "run_id"], ascending=[False, True]).iloc[0]
        twin = ok[ok["run_id"] == row.get("twin_run_id", -1)]
        if len(twin):
            chosen.append(twin.iloc[0])
        chosen.append(row)
    else:
        healthy = ok[ok["run_label"] == "healthy"]
        if len(healthy):
            chosen.append(healthy.iloc[0])
    chaotic = ok[ok["run_label"] == "chaotic"]
    if len(chaotic):
        chosen.append(chaotic.iloc[0])
    return [(title(row), int(row["run_id"])) for row in chosen]


def dataset_section(root: Path) -> Section:
    """Every ``datasets/*/``: checksums verified, counts by run label and motion state, and
    the labelled Poincaré sections (periodic / fault / chaotic) of one run per label."""
    from gearfault.simulator.dataset import load_dataset

    b = _Builder(root, "datasets", "Labelled datasets and section clusters")
    n_runs = 0
    names = []
    for manifest_path in _files(root, "datasets/*/manifest.json"):
        directory = manifest_path.parent
        try:
            ds = load_dataset(directory, verify=True)
        except (OSError, ValueError, KeyError) as exc:
            b.problem(directory, exc)
            continue
        b.source(manifest_path)
        names.append(directory.name)
        runs, points, manifest = ds.runs, ds.points, ds.manifest
        n_runs += len(runs)
        recipe = manifest.get("recipe", {}) if isinstance(manifest, Mapping) else {}
        b.heading(f"{directory.name} ({b.rel(directory)})")
        b.table(
            [
                ("recipe", recipe.get("name", "") if isinstance(recipe, Mapping) else ""),
                ("seed", manifest.get("seed", "")),
                ("package version", manifest.get("package_version", "")),
                ("runs", len(runs)),
                ("section points", len(points)),
                ("failed runs", int((runs["status"] != "ok").sum()) if "status" in runs else 0),
            ],
            header=("item", "value"),
        )
        by_label = _count_table(runs, "run_label")
        by_state = _count_table(runs, "state")
        by_point = _count_table(points, "label")
        b.table(
            [
                ("runs by label", ", ".join(f"{k} {v}" for k, v in by_label.items())),
                ("runs by motion state", ", ".join(f"{k} {v}" for k, v in by_state.items())),
                ("points by label", ", ".join(f"{k} {v}" for k, v in by_point.items())),
            ],
            header=("counts", "value"),
        )
        panels = []
        for title, run_id in _example_runs(runs):
            sel = points[(points["run_id"] == run_id) & (points["section"] == "mesh")]
            if len(sel):
                panels.append((title, sel[["x0", "x1"]].to_numpy(), sel["label"].tolist()))
        if panels:
            xl, yl, xf, yf = _section_axes(manifest)
            b.figure(
                labelled_sections_png(panels, x_label=xl, y_label=yl, x_factor=xf, y_factor=yf),
                "Mesh-strobe Poincaré sections: the deepest-cracked faulty run, its healthy twin "
                "(same operating point, q = 0) and a chaotic run; every point coloured by its "
                "physical label (periodic / fault / chaotic).",
            )
    if not names:
        b.missing(_entry("datasets/*/manifest.json"))
    return b.build(f"{len(names)} datasets, {n_runs} runs")


# ---------------------------------------------------------------------------------------------
# generic JSON rendering (models, evaluation, diagnosis, scorecard)
# ---------------------------------------------------------------------------------------------
def _matrix(value: Any) -> bool:
    return (
        isinstance(value, list)
        and len(value) > 0
        and all(isinstance(r, list) and len(r) == len(value) for r in value)
        and all(_is_number(v) for r in value for v in r)
    )


def _json_block(b: _Builder, data: Any, title: str, depth: int = 0) -> None:
    """Render JSON: scalars as a key/value table, lists of records as tables, square
    numeric matrices with labels as confusion-matrix heat maps, nested mappings below."""
    if isinstance(data, Mapping):
        scalars = [
            (k, v)
            for k, v in data.items()
            if not isinstance(v, Mapping | list) or (isinstance(v, list) and _short_list(v))
        ]
        if scalars:
            b.table(
                [
                    (k, ", ".join(format_value(x) for x in v) if isinstance(v, list) else v)
                    for k, v in scalars
                ],
                header=("field", "value"),
            )
        labels = data.get("labels")
        for key, value in data.items():
            if isinstance(value, list) and _short_list(value):
                continue
            if _matrix(value) and isinstance(labels, list) and len(labels) == len(value):
                b.figure(
                    confusion_matrix_png(value, [str(x) for x in labels], title=f"{title}: {key}"),
                    f"{title}: {key} (rows: true label, columns: predicted label)",
                )
                b.table(
                    [[str(labels[i]), *row] for i, row in enumerate(value)],
                    header=["true \\ predicted", *[str(x) for x in labels]],
                )
            elif isinstance(value, list) and value and all(isinstance(r, Mapping) for r in value):
                b.add(f"<p><strong>{html.escape(str(key))}</strong></p>")
                columns: list[str] = []
                for r in value:
                    for c in r:
                        if c not in columns and not isinstance(r[c], Mapping | list):
                            columns.append(c)
                b.table(value, columns)
                for i, r in enumerate(value):
                    nested = {k: v for k, v in r.items() if isinstance(v, Mapping | list)}
                    if nested and depth < 3:
                        name = r.get("name", r.get("split", r.get("id", i)))
                        b.add(f"<p><em>{html.escape(f'{key} {name}')}</em></p>")
                        _json_block(b, nested, f"{title}: {key} {name}", depth + 1)
            elif isinstance(value, Mapping) and depth < 4:
                b.add(f"<p><strong>{html.escape(str(key))}</strong></p>")
                _json_block(b, value, f"{title}: {key}", depth + 1)
            elif isinstance(value, list):
                b.add(
                    f"<p><strong>{html.escape(str(key))}</strong>: "
                    f"{html.escape(_list_text(value))}</p>"
                )
    else:
        b.add(f"<pre>{html.escape(json.dumps(data, indent=1)[:4000])}</pre>")


def _short_list(value: list[Any]) -> bool:
    return len(value) <= 12 and all(
        isinstance(v, int | float | str | bool) or v is None for v in value
    )


def _list_text(value: list[Any]) -> str:
    text = json.dumps(value)
    return text if len(text) <= 300 else text[:300] + f" … ({len(value)} items)"


def _json_files_section(root: Path, key: str, title: str, pattern: str, intro: str) -> Section:
    b = _Builder(root, key, title)
    found = 0
    for path, data in _readable_json(b, root, pattern):
        found += 1
        b.heading(b.rel(path))
        _json_block(b, data, path.stem)
        for png in sorted(path.parent.glob(path.stem + "*.png")):
            b.figure(png.read_bytes(), b.rel(png))
    if found:
        b.parts.insert(0, f"<p>{html.escape(intro)}</p>")
    else:
        b.missing(_entry(pattern))
    return b.build(f"{found} files")


def models_section(root: Path) -> Section:
    """Model files (``models/*.json`` + ``.npz``), verified as ``gearfault diagnose`` would
    load them (format, version, content and array hashes), with their model cards."""
    from gearfault.diagnosis.modelfile import load_model, read_document

    b = _Builder(root, "models", "Diagnosis models and model cards")
    rows = []
    details: list[tuple[str, dict[str, Any]]] = []
    for path in _files(root, "models/*.json"):
        try:
            load_model(path)  # refuses tampered, damaged or incompatible files
            document, _ = read_document(path)
        except (OSError, ValueError, KeyError) as exc:
            b.problem(path, exc)
            continue
        b.source(path)
        card = document.get("card", {}) if isinstance(document.get("card"), Mapping) else {}
        params = document.get("params", {}) if isinstance(document.get("params"), Mapping) else {}
        rows.append(
            {
                "model": b.rel(path),
                "estimator": document.get("estimator", ""),
                "input": (document.get("input") or {}).get("kind", "")
                if isinstance(document.get("input"), Mapping)
                else "",
                "gearfault version": document.get("package_version", ""),
                "content sha256": str(document.get("content_sha256", ""))[:16] + "…",
                "verified": "yes",
            }
        )
        details.append((b.rel(path), {"hyper-parameters": params, "card": card,
                                      "input": document.get("input", {})}))  # fmt: skip
    if rows:
        b.paragraph(
            "Every model was loaded and verified as `gearfault diagnose` loads it (format "
            "and package version, content and array checksums)."
        )
        b.table(rows)
        for name, data in details:
            b.heading(f"Model card: {name}")
            card = dict(data.get("card") or {})
            if "hyper_parameters" not in card:
                card["hyper_parameters"] = data.get("hyper-parameters") or {}
            card["input"] = data.get("input") or {}
            b.table(_flatten(card), header=("field", "value"))
    elif not b.problems:
        b.missing(_entry("models/*.json"))
    return b.build(f"{len(rows)} models")


def _is_evaluation(data: Any) -> bool:
    """``{split: {snr: {method: {"points": {...}, "sections": {...}}}}}`` (gearfault evaluate)."""
    try:
        return isinstance(data, Mapping) and all(
            "points" in m and "sections" in m
            for by_snr in data.values()
            for by_method in by_snr.values()
            for m in by_method.values()
        )
    except (AttributeError, TypeError):
        return False


def _percent(value: Any) -> Any:
    return 100.0 * float(value) if _finite(value) else "–"


def _counted(rate: Any) -> str:
    """``k/n (low–high %)`` of a rate record of ``gearfault evaluate`` (older files: "–")."""
    from gearfault.diagnosis.evaluate import format_rate

    try:
        return format_rate(rate)
    except (KeyError, TypeError, ValueError):
        return "–"


def _evaluation_rows(by_method: Mapping[str, Any]) -> list[dict[str, Any]]:
    rows = []
    for name, m in by_method.items():
        pts, secs = m["points"], m["sections"]
        f1 = pts.get("f1", {})
        smallest = m.get("smallest_depth_detected_90_mm")
        rates = m.get("rates") or {}
        rows.append(
            {
                "method": name,
                "points": pts.get("n"),
                "point accuracy": pts.get("accuracy"),
                "point macro F1": pts.get("macro_f1"),
                "F1 periodic": f1.get("periodic"),
                "F1 fault": f1.get("fault"),
                "F1 chaotic": f1.get("chaotic"),
                "ARI": pts.get("adjusted_rand_index"),
                "sections": secs.get("n"),
                "section accuracy": secs.get("accuracy"),
                "section macro F1": secs.get("macro_f1"),
                "q ≥ 1 mm found [%]": _percent(m.get("large_crack_detection")),
                "q ≥ 1 mm found (k/n, 95 % CI)": _counted(rates.get("large_crack_detection")),
                "smallest depth found ≥ 90 % [mm]": "–" if smallest is None else smallest,
                "false alarms [%]": _percent(m.get("false_alarm_faulty")),
                "false alarms (k/n, 95 % CI)": _counted(rates.get("false_alarm_faulty")),
                "chaos recognised [%]": _percent(m.get("chaos_recognition")),
                "chaos (k/n, 95 % CI)": _counted(rates.get("chaos_recognition")),
            }
        )
    return rows


def evaluation_section(root: Path) -> Section:
    """Held-out evaluation (``evaluation/*.json`` of ``gearfault evaluate --json``): a metric
    table per split (every method, baselines included) and the confusion matrices."""
    from gearfault.report.figures import confusion_grid_png

    b = _Builder(root, "evaluation", "Held-out evaluation")
    found = 0
    for path, data in _readable_json(b, root, "evaluation/*.json"):
        found += 1
        if not _is_evaluation(data):
            b.heading(b.rel(path))
            _json_block(b, data, path.stem)
            continue
        for split, by_snr in data.items():
            for snr, by_method in by_snr.items():
                b.heading(f"{path.stem}: {split} ({snr})")
                b.table(_evaluation_rows(by_method))
                grid = []
                for name, m in by_method.items():
                    pts, secs = m["points"], m["sections"]
                    if _matrix(pts.get("confusion")) and _matrix(secs.get("confusion")):
                        grid.append(
                            (
                                name,
                                pts["confusion"],
                                pts["labels"],
                                secs["confusion"],
                                secs["labels"],
                            )
                        )
                if grid:
                    b.figure(
                        confusion_grid_png(grid, title=f"{split} ({snr})"),
                        f"Confusion matrices, {split} ({snr}): points (left) and sections "
                        "(right) for every method; rows are the physical labels, columns the "
                        "predictions, colour the share of the true class.",
                    )
    if found:
        b.parts.insert(
            0,
            "<p>Scores on data the classifiers did not see in training (no shared run), "
            "except where a heading says in-sample or partly in-sample (sets holding training "
            "runs). "
            "Points: periodic / fault / chaotic; sections: healthy / faulty / chaotic; "
            "ARI: adjusted Rand index against the physical labels; false alarms: healthy "
            "regular runs called faulty; baselines (k-means, a sideband threshold, gradient "
            "boosting) on the same data.</p>",
        )
    else:
        b.missing(_entry("evaluation/*.json"))
    return b.build(f"{found} evaluations")


def _recording_verdict(data: Any) -> Mapping[str, Any] | None:
    """The ``recording`` block of a ``gearfault diagnose RECORDING --json`` file, if any."""
    block = data.get("recording") if isinstance(data, Mapping) else None
    if not isinstance(block, Mapping) or "verdict" not in block:
        return None
    return block


def _revolutions_text(block: Mapping[str, Any]) -> str:
    """How the revolutions of a diagnosed recording were found, in words."""
    period: Any = block.get("period_samples")
    per = f"{float(period):.8g}" if _finite(period) else "?"
    rate: Any = block.get("sampling_rate_hz")
    at = f" at {float(rate):.8g} Hz" if _finite(rate) else ""
    if block.get("revolution_source") == "speed" and _finite(block.get("shaft_frequency_hz")):
        rpm = 60.0 * float(block["shaft_frequency_hz"])
        return f"known speed {rpm:.8g} r/min: {per} samples per revolution{at}"
    return f"estimated period {per} samples{at}"


def _fixed(value: Any, digits: int) -> str:
    return f"{float(value):.{digits}f}" if _finite(value) else "–"


def _verdict_cell(verdict: str) -> str:
    css = f"verdict-{verdict}" if verdict in ("healthy", "faulty", "chaotic") else ""
    return f'<td class="{css}">{html.escape(verdict)}</td>'


def diagnosis_section(root: Path) -> Section:
    """Diagnoses (``diagnosis/*.json`` of ``gearfault diagnose --json``): the verdict of every
    section or window with its confidence, the point-label counts, and the cluster plots
    (``diagnosis/NAME*.png``); recordings first, in one table: verdict, confidence, share of
    fault windows and how their revolutions were found."""
    b = _Builder(root, "diagnosis", "Diagnoses")
    found = 0
    recordings: list[tuple[Path, Mapping[str, Any]]] = []
    for path, data in _readable_json(b, root, "diagnosis/*.json"):
        found += 1
        b.heading(b.rel(path))
        block = _recording_verdict(data)
        if block is not None:
            recordings.append((path, block))
            b.paragraph(
                f"Recording {Path(str(block.get('file', ''))).name}: "
                f"{block['verdict']} (confidence {_fixed(block.get('confidence'), 2)}); "
                f"{block.get('fault_windows')} of {block.get('windows')} windows of "
                f"{block.get('window_revolutions')} revolutions off the healthy density "
                f"(fault-window share {_fixed(_percent(block.get('fault_share')), 0)} %); "
                f"revolutions: {_revolutions_text(block)}; model "
                f"{Path(str(block.get('model', ''))).name}."
            )
        records = data.get("sections") if isinstance(data, Mapping) else None
        if isinstance(records, list) and all(isinstance(r, Mapping) for r in records):
            points = data.get("points", {})
            labels = points.get("labels", []) if isinstance(points, Mapping) else []
            if labels:
                counts = {k: labels.count(k) for k in ("periodic", "fault", "chaotic")}
                b.paragraph(
                    f"{len(labels)} points: "
                    + ", ".join(f"{k} {v}" for k, v in counts.items())
                    + "."
                )
            b.table(records[:60])
            if len(records) > 60:
                b.paragraph(f"… {len(records) - 60} more rows in {b.rel(path)}.", "note")
        else:
            _json_block(b, data, path.stem)
        for png in sorted(path.parent.glob(path.stem + "*.png")):
            b.figure(png.read_bytes(), f"{b.rel(png)}: diagnosed points (cluster plot)")
    intro = [
        "<p>Per-point labels (periodic / fault / chaotic) and the verdict of every "
        "section (healthy / faulty / chaotic) or recording window, with its confidence.</p>"
    ]
    if recordings:
        rows = []
        for path, block in recordings:
            share = block.get("fault_share")
            rows.append(
                "<tr>"
                f"<td>{html.escape(Path(str(block.get('file', ''))).name)}</td>"
                + _verdict_cell(str(block["verdict"]))
                + f'<td class="num">{_fixed(block.get("confidence"), 2)}</td>'
                f'<td class="num">{html.escape(str(block.get("fault_windows")))} / '
                f"{html.escape(str(block.get('windows')))}</td>"
                f'<td class="num">{_fixed(_percent(share), 0)} %</td>'
                f"<td>{html.escape(_revolutions_text(block))}</td>"
                f"<td>{html.escape(Path(str(block.get('model', ''))).name)}</td>"
                f"<td>{html.escape(b.rel(path))}</td>"
                "</tr>"
            )
        intro.append(
            "<h3>Recordings diagnosed</h3>"
            "<p>One point per window of whole revolutions (the model's window features); a "
            "window off the healthy reference density is a fault window, and a recording is "
            "faulty when its fault windows are more than the model's threshold and more than "
            "chance false alarms would give.</p>"
            "<table><tr><th>recording</th><th>verdict</th><th>confidence</th>"
            "<th>fault windows</th><th>fault-window share</th><th>revolutions</th>"
            "<th>model</th><th>file</th></tr>" + "".join(rows) + "</table>"
        )
    if found:
        b.parts[:0] = intro
    else:
        b.missing(_entry("diagnosis/*.json"))
    summary = f"{found} diagnoses"
    if recordings:
        named = (f"{Path(str(r.get('file', ''))).stem} {r['verdict']}" for _, r in recordings)
        summary += f" (recordings: {', '.join(named)})"
    return b.build(summary)


def scorecard_section(root: Path) -> Section:
    """The paper's scorecard (``reproduce/scorecard.json``): every claim with the model's
    numbers and verdict, its figures, and the claims the file does not evaluate."""
    from gearfault.reproduce.claims import CLAIMS

    b = _Builder(root, "scorecard", "The paper's scorecard")
    path = root / "reproduce" / "scorecard.json"
    if not path.is_file():
        b.missing(_entry("reproduce/scorecard.json"))
        return b.build("not computed")
    try:
        data = _read_json(path)
        if not isinstance(data, Mapping) or data.get("format") != "gearfault.scorecard":
            raise ValueError("not a gearfault scorecard (format != 'gearfault.scorecard')")
        claims = [c for c in data.get("claims", []) if isinstance(c, Mapping)]
    except (OSError, ValueError) as exc:
        b.problem(path, exc)
        return b.build("unreadable")
    b.source(path)
    settings = data.get("settings", {})
    source = settings.get("source") if isinstance(settings, Mapping) else None
    counts = data.get("counts", {})
    b.paragraph(
        f"{b.rel(path)}"
        + (f" ({source})" if source else "")
        + ": "
        + ", ".join(f"{v} {k}" for k, v in counts.items())
        + f" of {len(claims)} claims evaluated."
    )
    rows = []
    for c in claims:
        verdict = str(c.get("verdict", ""))
        css = "verdict-" + verdict.replace(" ", "-").replace("partly", "partial")
        rows.append(
            "<tr>"
            f"<td>{html.escape(str(c.get('id', '')))}</td>"
            f"<td>{html.escape(str(c.get('title', '')))}</td>"
            f"<td>{html.escape(str(c.get('figures', '')))}</td>"
            f'<td class="{css}">{html.escape(verdict)}</td>'
            f"<td>{html.escape(str(c.get('paper', '')))}</td>"
            f"<td>{html.escape(str(c.get('model', '')))}</td>"
            f"<td>{html.escape(str(c.get('explanation', '')))}</td>"
            "</tr>"
        )
    b.add(
        "<table><tr><th>claim</th><th>what</th><th>paper figure</th><th>verdict</th>"
        "<th>paper says</th><th>model gives</th><th>why (when not reproduced)</th></tr>"
        + "".join(rows)
        + "</table>"
    )
    present = {str(c.get("id")) for c in claims}
    absent = [cid for cid in CLAIMS if cid not in present]
    if absent:
        b.add(
            '<div class="missing"><strong>Not evaluated in this run:</strong> '
            + html.escape(", ".join(absent))
            + ". Run <code>gearfault reproduce --out RESULTS_DIR/reproduce --quick</code> "
            "(reduced grids) or without <code>--quick</code> for every claim, then "
            "<code>gearfault report RESULTS_DIR</code>.</div>"
        )
    shown: set[Path] = set()
    for c in claims:
        for rel in c.get("files", []) or []:
            fig = (path.parent / str(rel)).resolve()
            if fig.suffix.lower() != ".png" or fig in shown or not fig.is_file():
                continue
            shown.add(fig)
            b.figure(fig.read_bytes(), f"{c.get('id')}: {b.rel(fig)}")
    return b.build(", ".join(f"{v} {k}" for k, v in counts.items()))


# ---------------------------------------------------------------------------------------------
# measured-signal path
# ---------------------------------------------------------------------------------------------
_TREND = ("fm0", "fm4", "na4", "nb4", "m6a", "m8a", "sideband_energy_ratio", "kurtosis")


def measured_section(root: Path) -> Section:
    """Recordings (``recordings/*``) with their layout, and the condition indicators of
    ``gearfault features`` outputs (``features/*.csv``) per window."""
    import pandas as pd

    from gearfault.features.signals import iter_recording_chunks, probe_recording

    b = _Builder(root, "measured", "Measured-signal path: recording → period → TSA → indicators")
    rec_rows = []
    for path in _files(root, "recordings/*"):
        try:
            info = probe_recording(path)
        except (OSError, ValueError) as exc:
            b.problem(path, exc)
            continue
        n_samples = info.n_samples
        if n_samples is None:  # a CSV does not say: count its rows, streaming
            try:
                n_samples = sum(c.shape[0] for c in iter_recording_chunks(path))
            except (OSError, ValueError) as exc:
                b.problem(path, exc)
                continue
        b.source(path)
        rec_rows.append(
            {
                "file": b.rel(path),
                "format": info.format,
                "channels": ", ".join(info.channels),
                "sampling rate [Hz]": info.sampling_rate,
                "samples": n_samples,
                "size [kB]": path.stat().st_size / 1024.0,
            }
        )
    if rec_rows:
        b.heading("Recordings")
        b.table(rec_rows)
    n_windows = 0
    trends: dict[str, dict[str, tuple[Any, Any]]] = {}
    for path in _files(root, "features/*.csv"):
        try:
            frame = pd.read_csv(path)
        except (OSError, ValueError) as exc:
            b.problem(path, exc)
            continue
        b.source(path)
        n_windows += len(frame)
        b.heading(f"Condition indicators: {b.rel(path)}")
        lead = [
            c
            for c in (
                "window", "revolutions", "period_samples", "shaft_frequency_hz",
            )
            if c in frame
        ]  # fmt: skip
        channels = sorted({c.split(".", 1)[0] for c in frame.columns if "." in c})
        if lead:
            first = frame.iloc[0]
            period = format_value(first.get("period_samples"))
            b.paragraph(
                f"{len(frame)} windows; revolution period {period} "
                f"samples, shaft frequency {format_value(first.get('shaft_frequency_hz'))} Hz, "
                f"channels {', '.join(channels)}."
            )
        for ch in channels:
            cols = [f"{ch}.{n}" for n in _TREND if f"{ch}.{n}" in frame]
            if not cols:
                continue
            b.table(
                frame[lead + cols].to_dict("records"),
                lead + cols,
                header=[*lead, *[c.split(".", 1)[1] for c in cols]],
            )
            if "window" in frame:
                for c in cols:
                    trends.setdefault(c.split(".", 1)[1], {})[f"{path.stem} ({ch})"] = (
                        frame["window"].to_numpy(),
                        frame[c].to_numpy(),
                    )
    if trends:
        b.figure(
            indicator_trend_png(trends, title="condition indicators per window"),
            "Condition indicators against the window index, one line per recording and channel "
            "(FM0, FM4, NA4, NB4, M6A, M8A, sideband energy ratio, kurtosis of the TSA).",
        )
    if not rec_rows and not n_windows:
        b.missing([_entry("recordings/*"), _entry("features/*.csv")])
    return b.build(f"{len(rec_rows)} recordings, {n_windows} feature windows")


def extra_figures_section(root: Path) -> Section:
    """Further figures (``figures/*.png``), embedded as they are."""
    b = _Builder(root, "figures", "Further figures")
    for path in _files(root, "figures/*.png"):
        try:
            b.figure(path.read_bytes(), b.rel(path))
            b.source(path)
        except (OSError, ValueError) as exc:
            b.problem(path, exc)
    if not b.figures:
        b.paragraph("None (figures/*.png).", "note")
    return b.build(f"{b.figures} figures")


SECTION_BUILDERS: tuple[Callable[[Path], Section], ...] = (
    stiffness_section,
    bifurcation_section,
    response_section,
    dataset_section,
    models_section,
    evaluation_section,
    diagnosis_section,
    measured_section,
    scorecard_section,
    extra_figures_section,
    provenance_section,
)
"""Section builders in report order."""
