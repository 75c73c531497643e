"""The Python in the documentation runs: every ```python block of README.md and of the two
tutorials, in order, in one namespace per document, in a fresh temporary directory.  What a
block prints is checked: against the ``Output: `…``` line the document puts right after the
block, and against lines pinned here for the tutorials; README's numbers also against the
physics they show."""

from __future__ import annotations

import contextlib
import io
import math
import re
import traceback
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCUMENTS = (
    "README.md",
    "docs/tutorial_gear_to_diagnosis.md",
    "docs/tutorial_measured_signals.md",
)
_BLOCK = re.compile(r"^```python[ \t]*\n(.*?)^```[ \t]*$", re.DOTALL | re.MULTILINE)
_OUTPUT = re.compile(r"\nOutput: `([^`\n]*)`[ \t]*(?:\n|\Z)")

# Lines the tutorials print (they are not edited to carry an "Output:" line).  Physical checks:
# f_m = 21 x 10000/60 = 3500 Hz; 672 = fs / f_r = 112000 / (10000/60) samples per revolution;
# the stiffness numbers are those of docs/notes/stiffness.md and the C1 row of
# docs/notes/reproduce.md (mean 5.8946e8 N/m; q = 3 mm: mean -0.629 %, minimum -5.45 %).
PINNED_LINES = {
    "docs/tutorial_gear_to_diagnosis.md": (
        "transverse contact ratio 1.534, overlap ratio 2.539",
        "pinion: base radius 17.15 mm, root radius 16.32 mm",
        "refused: Crack.depth = 0.006 m is out of range for the pinion at crack angle 20°: the "
        "crack tip would pass the tooth centre line; allowed [0, 0.00456118) m at that angle",
        "healthy: mean 5.895e+08 N/m, ripple 9.47 %",
        "q = 3 mm: revolution mean -0.629 %, minimum -5.45 %",
        "speed 10000 r/min, mesh frequency 3500 Hz",
        "210 mesh strobes, 10 revolution strobes, contact lost 14.5 % of the time",
        "healthy  : period-1     mesh period 1, revolution period 1, λ = -153 1/s",
        "q = 3 mm : period-21    mesh period 21, revolution period 1, λ = -153 1/s",
        "{'chaotic': 6, 'healthy': 6, 'faulty': 4}",
        "8 training sections, 8 held-out sections",
        "held-out: 100% of sections and 99% of points right",
    ),
    "docs/tutorial_measured_signals.md": (
        "csv ('a1',) 112000 Hz",
        "26880 samples, 240 ms",
        "41 revolutions of 672.0 samples",
        "estimated period 64.000 samples (2.00 mesh periods)",
        "with the tooth count: 672.000 samples per revolution",
        "steady speed   : mesh line 5.713e+04 m/s²",
        "constant period: mesh line 2.333e+04 m/s², 40 revolutions",
        "        tracked: mesh line 5.693e+04 m/s², 37 revolutions",
        "40 revolutions × 672 samples; spread about the average 1275 m/s², average's RMS "
        "4.079e+04 m/s²",
        "8 windows; first: period 672.0 samples, FM4 3.042, SLF 0.0090",
        "healthy.csv : healthy (confidence 1.00), 0% of windows off the healthy density",
        "unknown.csv : faulty (confidence 1.00), 100% of windows off the healthy density",
        "healthy.csv: healthy, 0/8 fault windows, 672.0000 samples per revolution",
        "unknown.csv: faulty, 7/8 fault windows, 672.0000 samples per revolution",
        "healthy_9800rpm.csv: healthy, 0/8 fault windows, 672.0000 samples per revolution",
    ),
}


def python_blocks(text: str) -> list[tuple[int, str]]:
    """``(line number, code)`` of every fenced ```python block, in order."""
    return [(line, code) for line, code, _ in python_blocks_with_output(text)]


def python_blocks_with_output(text: str) -> list[tuple[int, str, str | None]]:
    """``(line number, code, expected output)`` of every fenced ```python block, in order; the
    expected output is the ``Output: `…``` line right after the closing fence, else None."""
    out = []
    for m in _BLOCK.finditer(text):
        line = text.count("\n", 0, m.start()) + 2
        after = _OUTPUT.match(text, m.end())
        out.append((line, m.group(1), after.group(1) if after else None))
    return out


def test_block_extraction_finds_fenced_python_only() -> None:
    text = (
        "intro\n```python\na = 1\n```\n```bash\nls\n```\n"
        "```python\nb = a + 1\n```\n```pycon\n>>> 1\n```\n"
    )
    assert python_blocks(text) == [(3, "a = 1\n"), (9, "b = a + 1\n")]


def test_output_line_belongs_to_the_block_it_follows() -> None:
    text = (
        "```python\nprint(1)\n```\nOutput: `1`\n\n```python\nx = 2\n```\n\nOutput: `no`\n"
        "```python\nprint(3)\n```\nOutput: `3`"
    )
    assert python_blocks_with_output(text) == [
        (2, "print(1)\n", "1"),
        (7, "x = 2\n", None),  # separated by a blank line: not this block's output
        (12, "print(3)\n", "3"),
    ]


def _readme_physics(ns: dict[str, object]) -> None:
    """README's numbers against what they should be, independently of the printed text."""
    table, ind = ns["table"], ns["indicators"]
    # q = 3 mm on one tooth of 21: the revolution mean falls 0.629 % from 5.8946e8 N/m
    assert table.mean == pytest.approx(5.8946e8 * (1 - 0.00629), rel=2e-4)  # type: ignore[attr-defined]
    assert ns["period"] == pytest.approx(2000.0, abs=0.01)
    # (1 + 0.2 cos) sin(21 θ): sidebands 0.1 at orders 20 and 22, σ = sqrt((1 + 2 * 0.1²) / 2)
    slf = ind["sideband_level_factor"]  # type: ignore[index]
    assert slf == pytest.approx(0.2 / math.sqrt(0.51), rel=5e-3)
    # peak-to-peak 2 * 1.2 over the mesh amplitude 1 (plus a little noise in the harmonics)
    assert ind["fm0"] == pytest.approx(2.4, rel=2e-2)  # type: ignore[index]


@pytest.mark.parametrize("document", DOCUMENTS)
def test_document_code_runs(document: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    path = ROOT / document
    blocks = python_blocks_with_output(path.read_text(encoding="utf-8"))
    assert blocks, f"{document} has no ```python blocks"
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    namespace: dict[str, object] = {"__name__": "__docs__"}
    printed: list[str] = []
    for line, code, expected in blocks:
        buffer = io.StringIO()
        try:
            with contextlib.redirect_stdout(buffer):
                exec(compile(code, f"{document}:{line}", "exec"), namespace)
        except Exception:  # the failing block and its traceback, by document line
            pytest.fail(
                f"{document}, block at line {line} failed:\n{traceback.format_exc(limit=-3)}",
                pytrace=False,
            )
        out = buffer.getvalue()
        if expected is not None:
            assert out.strip() == expected, f"{document}, block at line {line} printed {out!r}"
        printed.extend(out.splitlines())
    if document == "README.md":
        # both printing blocks carry their output
        assert [e for _, _, e in blocks] == [
            "mean 5.858e+08 N/m, ripple 14.8 %",
            "period 2000.0 samples, FM0 2.38, SLF 0.281",
        ]
        _readme_physics(namespace)
    missing = [text for text in PINNED_LINES.get(document, ()) if text not in printed]
    assert not missing, f"{document} no longer prints {missing}"


_BASH = re.compile(r"^```(?:bash|sh|console)[ \t]*\n(.*?)^```[ \t]*$", re.DOTALL | re.MULTILINE)


def gearfault_commands(text: str) -> list[str]:
    """Every ``gearfault …`` command of the fenced shell blocks, continuation lines joined and
    trailing comments dropped."""
    import shlex

    out = []
    for block in _BASH.findall(text):
        for line in block.replace("\\\n", " ").splitlines():
            if not line.strip().startswith("gearfault"):
                continue
            out.append(" ".join(shlex.split(line, comments=True)))
    return out


def test_command_extraction() -> None:
    text = (
        "```bash\n# a comment\ngearfault a --x 1 \\\n    --y 2  # why\nls\n```\n"
        "```python\ngearfault b\n```\n"
    )
    assert gearfault_commands(text) == ["gearfault a --x 1 --y 2"]


@pytest.mark.parametrize("document", [*DOCUMENTS, "docs/notes/report.md"])
def test_documented_commands_parse(document: str) -> None:
    """Each documented command is accepted by the CLI's parser as written (flags, choices,
    required arguments), so a renamed or removed flag cannot linger in the documentation."""
    import shlex

    from gearfault.cli import CliError, build_parser, join_negative_values

    commands = gearfault_commands((ROOT / document).read_text(encoding="utf-8"))
    assert commands, f"{document} documents no gearfault command"
    if document == "README.md":
        assert len(commands) >= 25
    parser = build_parser()
    bad = []
    for command in commands:
        argv = join_negative_values(shlex.split(command)[1:])
        try:
            args = parser.parse_args(argv)
        except SystemExit as exc:  # --help / --version
            if exc.code != 0:
                bad.append(f"{command}: exit {exc.code}")
            continue
        except CliError as exc:
            bad.append(f"{command}: {exc}")
            continue
        if getattr(args, "_run", None) is None:
            bad.append(f"{command}: no subcommand")
    assert not bad, "\n".join(bad)
