"""``gearfault stiffness`` and the stiffness figures."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from gearfault.cli import main
from gearfault.params import Crack, MeshOptions, paper_pair
from gearfault.plots.stiffness import figure5, figure5_tables, plot_stiffness
from gearfault.simulator.mesh.stiffness import mesh_stiffness
from gearfault.simulator.mesh.table import StiffnessTable

SMALL = ["--slices", "10", "--positions-per-mesh-period", "16"]


def test_cli_writes_a_table_that_round_trips(tmp_path, capsys):
    out = tmp_path / "k.csv"
    rc = main(
        ["stiffness", "--crack-depth", "2e-3", "--crack-angle", "30", "--out", str(out), *SMALL]
    )
    assert rc == 0
    assert "mean" in capsys.readouterr().out
    table = StiffnessTable.from_csv(out)
    expected = mesh_stiffness(
        paper_pair(),
        Crack(depth=2e-3, angle=math.radians(30)),
        MeshOptions(slices=10, positions_per_mesh_period=16),
    )
    assert table.pinion_teeth == 21
    assert table.base_helix_angle == expected.base_helix_angle
    np.testing.assert_array_equal(table.stiffness, expected.stiffness)
    np.testing.assert_array_equal(table.angle, expected.angle)
    assert set(table.components) == set(expected.components)
    for name, values in expected.components.items():
        np.testing.assert_array_equal(table.components[name], values)
    assert not list(tmp_path.glob(".*tmp*"))  # written atomically, no temporary left


def test_cli_refuses_a_too_deep_crack_in_one_line(tmp_path, capsys):
    out = tmp_path / "k.csv"
    rc = main(["stiffness", "--crack-depth", "5e-3", "--crack-angle", "20", "--out", str(out)])
    err = capsys.readouterr().err
    assert rc == 2
    assert err.count("\n") == 1
    assert "out of range" in err and "0.00456" in err
    assert not out.exists()


def test_cli_refuses_a_wheel_crack_in_one_line(tmp_path, capsys):
    rc = main(
        [
            "stiffness",
            "--crack-depth",
            "1e-3",
            "--crack-gear",
            "gear",
            "--out",
            str(tmp_path / "k.csv"),
            *SMALL,
        ]
    )
    err = capsys.readouterr().err
    assert rc == 2 and err.count("\n") == 1 and "mesh_stiffness_over" in err


@pytest.mark.parametrize(
    ("flags", "message"),
    [
        (
            ["--slices", "0"],
            "--slices = 0 is out of range; allowed [1, 2000]",
        ),
        (
            ["--positions-per-mesh-period", "4"],
            "--positions-per-mesh-period = 4 is out of range; allowed [8, 4096]",
        ),
        (
            ["--quadrature-points", "300"],
            "--quadrature-points = 300 is out of range; allowed [4, 256]",
        ),
    ],
)
def test_cli_bad_option_value_exits_2(tmp_path, capsys, flags, message):
    out = tmp_path / "k.csv"
    rc = main(["stiffness", *flags, "--out", str(out)])
    assert rc == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err
    assert err.splitlines() == [f"gearfault: error: {message}"]
    assert not out.exists()


@pytest.mark.parametrize(
    ("flags", "message"),
    [
        # a negative exponent-form value, with or without "=" (argparse alone, before Python
        # 3.14, takes "-1e-3" for an unknown option), gets the range error
        (
            ["--crack-depth=-1e-3"],
            "--crack-depth = -0.001 m is out of range; allowed [0, 0.05] m",
        ),
        (
            ["--crack-depth", "-1e-3"],
            "--crack-depth = -0.001 m is out of range; allowed [0, 0.05] m",
        ),
        (
            ["--crack-depth", "-0.001"],
            "--crack-depth = -0.001 m is out of range; allowed [0, 0.05] m",
        ),
        # degrees are refused in degrees, naming the flag (not Crack.angle in rad)
        (
            ["--crack-depth", "1e-3", "--crack-angle", "95"],
            "--crack-angle = 95 deg is out of range; allowed (0, 90) deg",
        ),
        (["--crack-angle=-5"], "--crack-angle = -5 deg is out of range; allowed (0, 90) deg"),
        (["--crack-angle", "90"], "--crack-angle = 90 deg is out of range; allowed (0, 90) deg"),
    ],
)
def test_cli_bad_crack_is_one_line_in_the_flags_unit(tmp_path, capsys, flags, message):
    out = tmp_path / "k.csv"
    rc = main(["stiffness", *flags, "--out", str(out)])
    assert rc == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err
    assert err.splitlines() == [f"gearfault: error: {message}"]
    assert list(tmp_path.iterdir()) == []


def test_cli_healthy_root_segment_flag_changes_the_crack_only(tmp_path):
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    base = ["stiffness", "--crack-depth", "2e-3", *SMALL]
    assert main([*base, "--out", str(a)]) == 0
    assert main([*base, "--healthy-root-segment", "--out", str(b)]) == 0
    ka, kb = StiffnessTable.from_csv(a).stiffness, StiffnessTable.from_csv(b).stiffness
    assert np.all(ka <= kb) and np.any(ka < kb)


def test_cli_plot_writes_png_and_svg(tmp_path):
    png = tmp_path / "k.png"
    rc = main(
        [
            "stiffness",
            "--crack-depth",
            "1e-3",
            "--out",
            str(tmp_path / "k.csv"),
            "--plot",
            str(png),
            *SMALL,
        ]
    )
    assert rc == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert b"<svg" in png.with_suffix(".svg").read_bytes()[:2000]


def test_figure5_files(tmp_path):
    opts = MeshOptions(slices=10, positions_per_mesh_period=16)
    tables = figure5_tables(paper_pair(), opts)
    assert list(tables["depth"]) == [
        "healthy",
        "q = 1 mm, ν = 20°",
        "q = 2 mm, ν = 20°",
        "q = 3 mm, ν = 20°",
    ]
    assert list(tables["angle"]) == [
        "healthy",
        "q = 1 mm, ν = 15°",
        "q = 1 mm, ν = 30°",
        "q = 1 mm, ν = 50°",
    ]
    # the healthy table is shared, and every cracked one lies below it
    assert tables["depth"]["healthy"] is tables["angle"]["healthy"]
    healthy = tables["depth"]["healthy"].stiffness
    for group in tables.values():
        for label, t in group.items():
            if label != "healthy":
                assert np.all(t.stiffness <= healthy) and t.mean < tables["depth"]["healthy"].mean
    written = figure5(tmp_path / "fig5.png", tables=tables)
    assert [p.suffix for p in written] == [".png", ".svg", ".pdf"]
    assert written[0].read_bytes()[:4] == b"\x89PNG"
    assert written[2].read_bytes()[:4] == b"%PDF"


def test_plot_stiffness_rejects_bad_input(tmp_path):
    table = mesh_stiffness(paper_pair(), None, MeshOptions(slices=5, positions_per_mesh_period=8))
    with pytest.raises(
        ValueError, match=re.escape("x_axis = 'radians'; choose 'degrees' or 'mesh_periods'")
    ):
        plot_stiffness({"a": table}, tmp_path / "a.png", x_axis="radians")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match=re.escape("plot_stiffness: no tables to plot")):
        plot_stiffness({}, tmp_path / "a.png")
    noext = tmp_path / "noext"
    with pytest.raises(
        ValueError,
        match=re.escape(f"figure path {str(noext)!r} needs an extension such as .png"),
    ):
        plot_stiffness({"a": table}, noext)
    assert list(tmp_path.iterdir()) == []  # nothing written for any of them
    written = plot_stiffness(
        {"a": table}, tmp_path / "m.png", x_axis="mesh_periods", extra_formats=()
    )
    assert written == [tmp_path / "m.png"]


def test_a_long_title_is_wrapped_inside_the_figure(tmp_path, monkeypatch):
    """The CLI titles the plot with the table's description (≈ 200 characters): it must stay
    within the figure, not run off both sides."""
    import gearfault.plots.stiffness as plots

    table = mesh_stiffness(
        paper_pair(),
        Crack(2e-3, math.radians(20)),
        MeshOptions(slices=5, positions_per_mesh_period=8),
    )
    assert len(table.description) > 1.5 * plots.TITLE_WIDTH  # two lines at least (176 chars)
    drawn = []
    save = plots.save_figure
    monkeypatch.setattr(plots, "save_figure", lambda fig, *a: drawn.append(fig) or save(fig, *a))
    plot_stiffness({"a": table}, tmp_path / "t.png", title=table.description, extra_formats=())
    (fig,) = drawn
    title = fig.axes[0].title
    lines = title.get_text().splitlines()
    assert len(lines) >= 2 and max(map(len, lines)) <= plots.TITLE_WIDTH
    assert " ".join(lines) == " ".join(table.description.split())  # nothing lost
    renderer = fig.canvas.get_renderer()
    box, frame = title.get_window_extent(renderer), fig.bbox
    assert frame.x0 <= box.x0 and box.x1 <= frame.x1 and box.y1 <= frame.y1
