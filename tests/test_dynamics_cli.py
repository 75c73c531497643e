"""``gearfault simulate`` and the four-panel response figure."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gearfault.cli import main
from gearfault.params import Crack, IntegrationOptions, MeshOptions, Operating, paper_pair
from gearfault.plots.response import amplitude_spectrum, plot_response
from gearfault.simulator.dynamics import Response, simulate
from gearfault.simulator.dynamics.synthetic import synthetic_stiffness
from gearfault.simulator.mesh.stiffness import mesh_stiffness

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
STROBE_FIELDS = (
    "mesh_strobe_time",
    "mesh_strobe_state",
    "revolution_strobe_time",
    "revolution_strobe_state",
)


@pytest.fixture()
def table_csv(tmp_path):
    path = tmp_path / "k.csv"
    synthetic_stiffness(21, 4.0e8, 0.05, crack_drop=0.3).to_csv(path)
    return path


def test_simulate_command_writes_the_response_in_si(tmp_path, table_csv, capsys):
    out = tmp_path / "run.npz"
    png = tmp_path / "run.png"
    code = main(
        [
            "simulate",
            "--stiffness-csv",
            str(table_csv),
            "--speed",
            "6000",
            "--backlash",
            "2e-5",
            "--error-amplitude",
            "5e-6",
            "--damping-ratio",
            "0.07",
            "--transient-revolutions",
            "3",
            "--record-revolutions",
            "2",
            "--keep-every",
            "4",
            "--out",
            str(out),
            "--plot",
            str(png),
        ]
    )
    assert code == 0
    printed = capsys.readouterr().out
    assert f"wrote {out}" in printed and f"wrote {png}" in printed
    r = Response.load(out)
    op = r.parameters["operating"]
    assert op["speed"] == pytest.approx(6000 * math.pi / 30, rel=1e-12)
    assert op["backlash"] == 2e-5 and op["error_amplitude"] == 5e-6
    assert op["mesh_damping_ratio"] == 0.07
    assert r.mesh_frequency == pytest.approx(21 * 100.0, rel=1e-12)
    assert r.time.size == 2 * 21 * 128 // 4
    # the CLI run is the library run with the same inputs
    lib = simulate(
        paper_pair(),
        Operating(
            speed=6000 * math.pi / 30, backlash=2e-5, error_amplitude=5e-6, mesh_damping_ratio=0.07
        ),
        synthetic_stiffness(21, 4.0e8, 0.05, crack_drop=0.3),
        IntegrationOptions(transient_revolutions=3, record_revolutions=2, keep_every=4),
    )
    np.testing.assert_allclose(r.state, lib.state, rtol=1e-12, atol=1e-20)
    assert png.read_bytes()[:8] == PNG_MAGIC


def test_simulate_command_with_the_crack_model_and_strobes_only(tmp_path):
    out = tmp_path / "c.npz"
    code = main(
        [
            "simulate",
            "--crack-depth",
            "3e-3",
            "--crack-angle",
            "20",
            "--transient-revolutions",
            "1",
            "--record-revolutions",
            "3",
            "--strobes-only",
            "--out",
            str(out),
        ]
    )
    assert code == 0
    r = Response.load(out)
    assert r.time.size == 0 and r.mesh_strobe_state.shape == (63, 10)
    assert r.parameters["crack"]["depth"] == 3e-3
    assert r.parameters["crack"]["angle"] == pytest.approx(math.radians(20.0), rel=1e-12)
    # the CLI strobes are the library's for the same pair, operating point, crack and options
    crack = Crack(depth=3e-3, angle=math.radians(20.0))
    opts = IntegrationOptions(transient_revolutions=1, record_revolutions=3, store_series=False)
    cracked = mesh_stiffness(paper_pair(), crack, MeshOptions())
    lib = simulate(paper_pair(), Operating(), cracked, opts, crack=crack)
    assert r.parameters_json == lib.parameters_json
    for name in STROBE_FIELDS:
        np.testing.assert_array_equal(getattr(r, name), getattr(lib, name), err_msg=name)
    # and the crack shows in them: every state component of the healthy run's strobes differs
    # by > 0.1 % of its largest value (measured ≥ 0.88 %, 15 % for x), far above round-off
    healthy = simulate(
        paper_pair(), Operating(), mesh_stiffness(paper_pair(), None, MeshOptions()), opts
    )
    np.testing.assert_array_equal(r.mesh_strobe_time, healthy.mesh_strobe_time)
    scale = np.abs(healthy.mesh_strobe_state).max(axis=0)
    change = np.abs(r.mesh_strobe_state - healthy.mesh_strobe_state).max(axis=0) / scale
    assert np.all(change > 1e-3), change
    assert change[4] > 0.05  # the transmission error x: measured 0.148


def test_simulate_command_errors_are_one_line(tmp_path, table_csv, capsys):
    code = main(
        [
            "simulate",
            "--stiffness-csv",
            str(table_csv),
            "--damping-ratio",
            "1.5",
            "--out",
            str(tmp_path / "r.npz"),
        ]
    )
    err = capsys.readouterr().err
    assert code == 2 and len(err.strip().splitlines()) == 1
    assert "--damping-ratio = 1.5 is out of range" in err and "allowed [0, 1)" in err
    code = main(["simulate", "--stiffness-csv", str(table_csv), "--out", str(tmp_path / "r.txt")])
    err = capsys.readouterr().err
    assert code == 2 and "must end in .npz" in err
    assert not (tmp_path / "r.npz").exists()


SPEED_RANGE = "(0, 954929.6586] r/min"  # 1e5 rad/s, printed exactly


@pytest.mark.parametrize(
    ("flags", "message"),
    [
        (["--speed", "0"], f"--speed = 0 r/min is out of range; allowed {SPEED_RANGE}"),
        (["--speed", "-100"], f"--speed = -100 r/min is out of range; allowed {SPEED_RANGE}"),
        (["--speed", "1e6"], f"--speed = 1000000 r/min is out of range; allowed {SPEED_RANGE}"),
        (["--speed", "nan"], f"--speed = nan r/min is out of range; allowed {SPEED_RANGE}"),
        (
            ["--crack-depth", "1e-3", "--crack-angle", "95"],
            "--crack-angle = 95 deg is out of range; allowed (0, 90) deg",
        ),
        # already in the unit typed (m): the library's message, unchanged
        (
            ["--backlash=-1e-5"],
            "--backlash = -1e-05 m is out of range; allowed [0, 0.01] m",
        ),
    ],
)
@pytest.mark.parametrize("command", ["simulate", "config"])
def test_user_unit_flags_are_refused_in_their_unit(tmp_path, capsys, command, flags, message):
    out = tmp_path / ("r.npz" if command == "simulate" else "c.toml")
    code = main([command, *flags, "--out", str(out)])
    assert code == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err
    assert err.splitlines() == [f"gearfault: error: {message}"]
    assert list(tmp_path.iterdir()) == []


def test_figure_has_four_panels_with_units(tmp_path):
    r = simulate(
        paper_pair(),
        Operating(),
        synthetic_stiffness(21, 4.0e8, 0.05, crack_drop=0.3),
        IntegrationOptions(transient_revolutions=2, record_revolutions=4, keep_every=4),
    )
    fig = plot_response(r, tmp_path / "f.svg", dof="x")
    axes = fig.axes
    assert len(axes) == 4
    for ax in axes:
        assert "[" in ax.get_xlabel() and "]" in ax.get_ylabel()
    # the spectrum panel marks f_m = 3.5 kHz and its sidebands 166.67 Hz apart
    xs = sorted({round(float(line.get_xdata()[0]), 6) for line in axes[1].lines[1:]})
    assert 3.5 in xs and round(3.5 - 1 / 6, 6) in xs and round(3.5 + 1 / 6, 6) in xs
    assert (tmp_path / "f.svg").read_text().lstrip().startswith("<?xml")
    # strobes-only responses still draw the section
    s = simulate(
        paper_pair(),
        Operating(),
        synthetic_stiffness(21, 4.0e8, 0.05),
        IntegrationOptions(transient_revolutions=1, record_revolutions=2, store_series=False),
    )
    fig2 = plot_response(s, tmp_path / "s.png")
    assert len(fig2.axes[3].lines) == 2
    assert (tmp_path / "s.png").read_bytes()[:8] == PNG_MAGIC


def test_amplitude_spectrum_reads_a_sinusoid_amplitude():
    dt = 1e-4
    t = np.arange(1000) * dt
    f, a = amplitude_spectrum(3.0 + 2.5 * np.sin(2 * np.pi * 200.0 * t), dt)
    k = int(np.argmax(a))
    assert f[k] == pytest.approx(200.0) and a[k] == pytest.approx(2.5, rel=1e-12)
    with pytest.raises(ValueError, match="sample_interval"):
        amplitude_spectrum(t, 0.0)
