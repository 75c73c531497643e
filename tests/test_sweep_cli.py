"""``gearfault sweep`` / ``gearfault waterfall`` and the two figures."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pinned import pinned_operating

from gearfault.cli import main
from gearfault.cli.common import user_to_si
from gearfault.params import Crack, IntegrationOptions, Operating, Scenario
from gearfault.plots.bifurcation import display_units, plot_bifurcation
from gearfault.plots.waterfall import plot_waterfall
from gearfault.simulator.mesh.table import StiffnessTable
from gearfault.simulator.sweep import BifurcationResult, WaterfallResult, bifurcation_sweep

op = pinned_operating


PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
# the operating point these tests were validated at, pinned (package defaults may move);
# later flags override it
PINNED = [*"--speed 10000 --torque 50 --backlash 1e-5 --error-amplitude 1e-5".split(),
          *"--damping-ratio 0.05 --bearing-damping-ratio 0.02".split()]  # fmt: skip
FAST = [*PINNED, "--transient-revolutions", "10", "--record-revolutions", "6", "--no-progress"]


def test_sweep_command_converts_rpm_and_writes_files(tmp_path, capsys):
    out = tmp_path / "sweep"
    png = tmp_path / "b.png"
    code = main(
        ["sweep", "--param", "speed", "--from", "9000", "--to", "10000", "--num", "3",
         "--crack-depths", "0,3e-3", "--backend", "sequential", "--out", str(out),
         "--plot", str(png), *FAST, "--damping-ratio", "0.08"]
    )  # fmt: skip
    assert code == 0
    res = BifurcationResult.load(out / "sweep.npz")
    np.testing.assert_allclose(res.values, np.array([9000, 9500, 10000]) * 2 * math.pi / 60)
    assert res.crack_depths == (0.0, 3e-3)
    assert len(res.points) == 6 and not res.failures
    text = (out / "runs.csv").read_text()
    assert text.splitlines()[0].startswith("parameter,crack_depth,branch")
    assert png.read_bytes()[:8] == PNG_MAGIC and png.with_suffix(".svg").exists()
    printed = capsys.readouterr().out
    assert "(SI, speed in rad/s): 6 runs of speed 9000…10000 r/min" in printed  # as typed
    assert "q = 0.003 m" in printed


def test_sweep_command_takes_degrees_for_angles(tmp_path):
    out = tmp_path / "s"
    code = main(
        ["sweep", "--param", "crack_angle", "--from", "20", "--to", "30", "--num", "2",
         "--crack-depths", "2e-3", "--backend", "sequential", "--out", str(out),
         "--no-lyapunov", *FAST, "--damping-ratio", "0.08"]
    )  # fmt: skip
    assert code == 0
    res = BifurcationResult.load(out / "sweep.npz")
    np.testing.assert_allclose(res.values, np.radians([20.0, 30.0]))
    assert all(p.detail == "period-21" for p in res.points)


@pytest.mark.parametrize(
    "argv, message",
    [
        (
            ["--param", "colour", "--from", "0", "--to", "1", "--num", "2"],
            "--param: parameter = 'colour' is not sweepable; choose one of ['backlash', "
            "'bearing_damping_ratio', 'crack_angle', 'crack_depth', 'crack_tooth', "
            "'error_amplitude', 'error_phase', 'input_torque', 'mean_error', "
            "'mesh_damping_ratio', 'speed']",
        ),
        (
            # names the flags that give the swept values
            ["--param", "backlash", "--from", "0", "--to=-1e-5", "--num", "2"],
            "--from/--to of --param backlash = -1e-05 m is out of range; allowed [0, 0.01] m",
        ),
        (
            ["--param", "backlash", "--from", "0", "--to", "1e-5", "--num", "0"],
            "--num = 0 is out of range; allowed [1, 100000]",
        ),
        (
            ["--param", "backlash", "--from", "0", "--to", "1e-5", "--num", "100000000"],
            "--num = 100000000 is out of range; allowed [1, 100000]",
        ),
        (
            # a tooth is a whole number: the grid must land on teeth
            ["--param", "crack_tooth", "--from", "0", "--to", "3", "--num", "3"],
            "--param crack_tooth: the values 0, 1.5, 3 are not all whole tooth numbers; choose "
            "--from, --to and --num so that they are (e.g. --from 0 --to 3 --num 4)",
        ),
        (
            ["--param", "backlash", "--from", "0", "--to", "1e-5", "--num", "2", "--workers", "0"],
            "--workers = 0 is out of range; allowed >= 1",
        ),
        (
            [*"--param backlash --from 0 --to 1e-5 --num 2 --scheduler tcp://x:1".split()],
            "--scheduler 'tcp://x:1' needs --backend dask, got --backend sequential",
        ),
        (
            [*"--param backlash --from 0 --to 1e-5 --num 2 --crack-depths 0,x".split()],
            "--crack-depths '0,x': give comma-separated depths in m",
        ),
        # values typed in r/min or degrees are refused in that unit, naming the flag
        (
            [*"--param speed --from 1000 --to -100 --num 2".split()],
            "--param speed: --to = -100 r/min is out of range; allowed (0, 954929.6586] r/min",
        ),
        (
            [*"--param speed --from 0 --to 1000 --num 2".split()],
            "--param speed: --from = 0 r/min is out of range; allowed (0, 954929.6586] r/min",
        ),
        (
            [*"--param crack_angle --from 20 --to 95 --num 2 --crack-depths 1e-3".split()],
            "--param crack_angle: --to = 95 deg is out of range; allowed (0, 90) deg",
        ),
        (
            [*"--param error_phase --from -400 --to 0 --num 2".split()],
            "--param error_phase: --from = -400 deg is out of range; allowed [-360, 360] deg",
        ),
        (
            [*"--param backlash --from 0 --to 1e-5 --num 2 --crack-angle 95".split()],
            "--crack-angle = 95 deg is out of range; allowed (0, 90) deg",
        ),
        (
            [*"--param backlash --from 0 --to 1e-5 --num 2 --speed -5".split()],
            "--speed = -5 r/min is out of range; allowed (0, 954929.6586] r/min",
        ),
        (
            [*"--param backlash --from 0 --to 1e-5 --num 2 --speed 2e6".split()],
            "--speed = 2000000 r/min is out of range; allowed (0, 954929.6586] r/min",
        ),
    ],
)
def test_sweep_command_bad_input_is_one_line_exit_2(tmp_path, capsys, argv, message):
    code = main(["sweep", *argv, "--out", str(tmp_path / "o"), "--backend", "sequential"])
    assert code == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err
    assert err.splitlines() == [f"gearfault: error: {message}"]
    assert list(tmp_path.iterdir()) == []  # not even an empty --out directory


def test_sweep_command_with_one_value_ignores_to(tmp_path):
    # --num 1 runs --from only, so --to is not checked (as for an SI parameter)
    out = tmp_path / "s"
    code = main(
        ["sweep", "--param", "speed", "--from", "10000", "--to=-1", "--num", "1",
         "--backend", "sequential", "--out", str(out), "--no-lyapunov", *FAST]
    )  # fmt: skip
    assert code == 0
    res = BifurcationResult.load(out / "sweep.npz")
    np.testing.assert_allclose(res.values, [10000 * 2 * math.pi / 60], rtol=1e-15)
    assert not res.failures  # classified (by the 0–1 test on its 126 mesh strobes)


def test_a_sweep_whose_every_run_failed_exits_2_and_keeps_the_record(tmp_path, capsys):
    # no Lyapunov exponent and no 0–1 test: the one run (not periodic) cannot be classified
    out = tmp_path / "s"
    code = main(
        ["sweep", "--param", "speed", "--from", "10000", "--to", "10000", "--num", "1",
         "--backend", "sequential", "--out", str(out), "--no-lyapunov", "--no-zero-one", *FAST]
    )  # fmt: skip
    captured = capsys.readouterr()
    assert code == 2
    assert captured.err.splitlines() == [
        f"gearfault: error: every one of the 1 runs failed; their reasons are in {out} "
        "(first ones printed above)"
    ]
    assert "it is switched off as well (zero_one=False)" in captured.out
    assert "note: --speed 10000 was replaced by the swept values" in captured.out
    res = BifurcationResult.load(out / "sweep.npz")  # the failure is recorded, not lost
    assert len(res.failures) == 1 and "zero_one=False" in res.failures[0].failure


@pytest.mark.parametrize(
    "argv, message",
    [
        (
            [*"--from 1000 --to -100 --num 2".split()],
            "--to = -100 r/min is out of range; allowed (0, 954929.6586] r/min",
        ),
        (
            [*"--from 1e6 --to 2000 --num 2".split()],
            "--from = 1000000 r/min is out of range; allowed (0, 954929.6586] r/min",
        ),
        (
            [*"--from 1000 --to 2000 --num 2 --crack-angle 0".split()],
            "--crack-angle = 0 deg is out of range; allowed (0, 90) deg",
        ),
        (
            [*"--from 1000 --to 2000 --num 2 --dof y1 --max-order 1e9".split()],
            "max_order = 1e+09 is out of range; allowed (0, 168] for 16 samples per mesh period",
        ),
        (
            [*"--from 1000 --to 2000 --num 2 --crack-depths x".split()],
            "--crack-depths 'x': give comma-separated depths in m",
        ),
        (  # named samples_per_mesh_period, a setting the command line does not have
            [*"--from 8000 --to 9000 --num 2 --steps-per-mesh-period 8".split()],
            "--steps-per-mesh-period = 8: the waterfall's spectra sample each mesh period 16 "
            "times, so it must be a multiple of 16 (e.g. 16)",
        ),
        (
            [*"--from 8000 --to 9000 --num 2 --steps-per-mesh-period 200".split()],
            "--steps-per-mesh-period = 200: the waterfall's spectra sample each mesh period 16 "
            "times, so it must be a multiple of 16 (e.g. 192 or 208)",
        ),
    ],
)
def test_waterfall_command_bad_input_is_one_line_exit_2(tmp_path, capsys, argv, message):
    code = main(["waterfall", *argv, "--out", str(tmp_path / "o"), "--backend", "sequential"])
    assert code == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err
    assert err.splitlines() == [f"gearfault: error: {message}"]
    assert list(tmp_path.iterdir()) == []  # not even an empty --out directory


@pytest.mark.parametrize("command", ["sweep", "waterfall"])
def test_an_out_that_cannot_be_a_directory_is_refused_before_any_run(tmp_path, capsys, command):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    args = ["--param", "backlash"] if command == "sweep" else []
    for out, message in (
        (blocker, f"--out {str(blocker)!r}: exists and is not a directory"),
        (blocker / "sub", f"--out {str(blocker / 'sub')!r}: cannot write under {str(blocker)!r}"),
    ):
        code = main(
            [command, *args, "--from", "9000", "--to", "10000", "--num", "2",
             "--backend", "sequential", "--out", str(out), *FAST]
        )  # fmt: skip
        assert code == 2
        assert capsys.readouterr().err.splitlines() == [f"gearfault: error: {message}"]
    assert list(tmp_path.iterdir()) == [blocker] and blocker.read_text() == "x"


@pytest.mark.parametrize(
    "parameter, build",
    [
        ("speed", lambda v: Operating(speed=v)),
        ("error_phase", lambda v: Operating(error_phase=v)),
        ("crack_angle", lambda v: Crack(depth=0.0, angle=v)),
    ],
)
def test_the_cli_ranges_in_user_units_are_the_library_ranges(parameter, build):
    # the CLI refuses r/min and degree values itself (to report them in those units): it must
    # refuse exactly what the library refuses, at and around both ends of the range
    from gearfault.cli.common import _USER_UNITS

    unit = _USER_UNITS[parameter]
    ends = [unit.from_si(unit.low), unit.from_si(unit.high)]
    typed = [v * (1 + s) + s for v in ends for s in (-1e-9, 0.0, 1e-9)]
    typed += [0.0, 1.0, -1.0, 45.0, 1e4, 1e7, math.inf, -math.inf, math.nan]
    for value in typed:
        si = unit.to_si(value)
        try:
            build(si)
        except ValueError:
            library_ok = False
        else:
            library_ok = True
        try:
            assert user_to_si(parameter, value, "--flag") == si
        except ValueError as exc:
            assert str(exc).startswith(f"--flag = {value:.10g} {unit.unit} is out of range; ")
            cli_ok = False
        else:
            cli_ok = True
        assert cli_ok == library_ok, (parameter, value)


def test_waterfall_command_reports_the_critical_speed(tmp_path, capsys):
    out = tmp_path / "w"
    png = tmp_path / "w.png"
    code = main(
        ["waterfall", "--from", "9000", "--to", "10500", "--num", "4", "--crack-depths", "0",
         "--backend", "sequential", "--out", str(out), "--plot", str(png), *FAST,
         "--error-amplitude", "1e-6"]
    )  # fmt: skip
    assert code == 0
    res = WaterfallResult.load(out / "waterfall.npz")
    w, _ = res.critical_speed(0, refine=False)
    printed = capsys.readouterr().out
    assert "critical speed" in printed and "9888 r/min" in printed  # f_n,3 = 3461 Hz ↔ 9888
    assert w == pytest.approx(10000 * 2 * math.pi / 60)  # the grid speed nearest 9888 r/min
    assert png.read_bytes()[:8] == PNG_MAGIC


def test_plots_carry_units_and_colour_states(tmp_path):
    sc = Scenario(
        operating=op(mesh_damping_ratio=0.05),
        integration=IntegrationOptions(transient_revolutions=10, record_revolutions=6),
    )
    res = bifurcation_sweep(
        "backlash",
        [0.0, 2e-5],
        crack_depths=(0.0, 3e-3),
        scenario=sc,
        stiffness_tables={0.0: StiffnessTable.constant(5.9e8, 21),
                          3e-3: StiffnessTable.constant(5.9e8, 21)},
        continuation="both",
        backend="sequential",
        progress=False,
    )  # fmt: skip
    fig = plot_bifurcation(res, tmp_path / "b.png", extra_formats=("svg", "pdf"))
    axes = fig.get_axes()
    assert len(axes) == 2
    assert axes[-1].get_xlabel() == "half backlash b [µm]"
    assert "[µm]" in axes[0].get_ylabel()
    assert (tmp_path / "b.pdf").exists() and (tmp_path / "b.svg").exists()
    fig2 = plot_bifurcation(res, None, layout="overlay", section="revolution")
    labels = [t.get_text() for t in fig2.get_axes()[0].get_legend().get_texts()]
    assert labels[:2] == ["healthy", "q = 3 mm"] and "backward" in labels
    assert display_units("speed")[1] == "r/min"
    with pytest.raises(ValueError, match="layout"):
        plot_bifurcation(res, None, layout="grid")  # type: ignore[arg-type]


def _short_waterfall(crack_depths: tuple[float, ...], dof: str = "y1") -> WaterfallResult:
    """Two speeds, 9000 and 10 000 r/min, on a constant stiffness (one table per depth)."""
    from gearfault.simulator.sweep import waterfall

    sc = Scenario(
        operating=op(),
        integration=IntegrationOptions(transient_revolutions=5, record_revolutions=6),
    )
    table = StiffnessTable.constant(5.9e8, 21)
    return waterfall(
        np.array([9000.0, 10000.0]) * 2 * math.pi / 60,
        crack_depths=crack_depths,
        scenario=sc,
        stiffness_tables=dict.fromkeys(crack_depths, table),
        dof=dof,
        backend="sequential",
        progress=False,
    )


@pytest.mark.parametrize(("dof", "symbol"), [("y1", "y₁"), ("z1", "z₁"), ("x", "x")])
def test_waterfall_figures_name_the_coordinate_of_the_spectra(tmp_path, dof, symbol):
    """Both waterfall figures said "y₁" whatever ``dof`` the spectra were computed of."""
    from gearfault.reproduce.figures import plot_waterfall as plot_figure7

    res = _short_waterfall((0.0,), dof=dof)
    for style in ("offset", "3d"):
        fig = plot_waterfall(res, tmp_path / f"w_{style}.png", style=style, max_frequency=8000.0)
        labels = [ax.get_ylabel() for ax in fig.get_axes()]
        labels += [ax.get_zlabel() for ax in fig.get_axes() if hasattr(ax, "get_zlabel")]
        amplitude = [t for t in labels if "amplitude" in t]
        assert amplitude and all(f"amplitude of {symbol} [µm]" in t for t in amplitude), labels
    plot_figure7(res, tmp_path / "fig7.png", extra_formats=())
    assert (tmp_path / "fig7.png").exists()


def test_waterfall_plot_offset_style(tmp_path):
    res = _short_waterfall((0.0, 3e-3))
    fig = plot_waterfall(res, tmp_path / "w.png", style="offset", max_frequency=8000.0)
    axes = fig.get_axes()
    assert axes[0].get_xlabel() == "frequency [kHz]"
    assert axes[-1].get_xlabel() == "pinion speed [r/min]"
    assert "[µm]" in axes[-1].get_ylabel()
    assert (tmp_path / "w.svg").exists()


@pytest.mark.parametrize(
    ("command", "files", "extra"),
    [
        (
            "sweep",
            ("sweep.npz", "runs.csv"),
            ["--param", "backlash", "--from", "0", "--to", "5e-5"],
        ),
        ("waterfall", ("waterfall.npz", "waterfall.csv"), ["--from", "9000", "--to", "10000"]),
    ],
)
def test_a_failed_write_leaves_the_earlier_pair_of_files_together(
    tmp_path, capsys, monkeypatch, command, files, extra
):
    """The table's .npz and .csv are one result: a failure writing the second keeps both old.

    The .npz used to be renamed into place before the CSV was written, so a crash (here a
    full disk) left a new ``sweep.npz`` beside the earlier sweep's ``runs.csv``.
    """
    import pandas as pd

    out = tmp_path / "out"
    argv = [command, *extra, "--backend", "sequential", "--crack-depths", "0", "--out", str(out),
            *FAST]  # fmt: skip
    assert main([*argv, "--num", "2"]) == 0
    before = {name: (out / name).read_bytes() for name in files}

    def disk_full(self, *args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(pd.DataFrame, "to_csv", disk_full)
    capsys.readouterr()
    assert main([*argv, "--num", "3"]) == 2
    assert "No space left on device" in capsys.readouterr().err
    assert {name: (out / name).read_bytes() for name in files} == before
    assert sorted(p.name for p in out.iterdir()) == sorted(files)  # no temporary left


def test_the_same_sweep_writes_the_same_bytes(tmp_path, capsys):
    """Same seed, same bytes: the sweep, waterfall and response files used to carry each run's
    wall time and numpy.savez's time stamps, so two runs of one command differed."""
    short = ["--transient-revolutions", "5", "--record-revolutions", "5", "--no-progress",
             "--backend", "sequential"]  # fmt: skip
    for out in ("a", "b"):
        sweep = ["sweep", "--param", "backlash", "--from", "0", "--to", "1e-5", "--num", "2",
                 "--crack-depths", "0,3e-3", *short]  # fmt: skip
        assert main([*sweep, "--out", str(tmp_path / out)]) == 0
        assert main(["waterfall", "--from", "9000", "--to", "10000", "--num", "2", *short,
                     "--out", str(tmp_path / f"w{out}")]) == 0  # fmt: skip
        assert main(["simulate", "--transient-revolutions", "2", "--record-revolutions", "2",
                     "--out", str(tmp_path / f"r{out}.npz")]) == 0  # fmt: skip
    capsys.readouterr()
    for first, second in (
        ("a/sweep.npz", "b/sweep.npz"),
        ("a/runs.csv", "b/runs.csv"),
        ("wa/waterfall.npz", "wb/waterfall.npz"),
        ("wa/waterfall.csv", "wb/waterfall.csv"),
        ("ra.npz", "rb.npz"),
    ):
        assert (tmp_path / first).read_bytes() == (tmp_path / second).read_bytes(), first
    import zipfile  # numpy.savez stamps in 2 s steps: two quick runs could agree by chance

    for name in ("a/sweep.npz", "wa/waterfall.npz", "ra.npz"):
        with zipfile.ZipFile(tmp_path / name) as archive:
            stamps = {info.date_time for info in archive.infolist()}
        assert stamps == {(1980, 1, 1, 0, 0, 0)}, name
    assert "seconds" not in (tmp_path / "a" / "runs.csv").read_text().splitlines()[0]
