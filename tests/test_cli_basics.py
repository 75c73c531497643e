"""CLI framework: one-line errors with exit code 2, config writing, assumptions listing."""

from __future__ import annotations

import ast
import subprocess
import sys
import threading

import pytest

from gearfault.cli import join_negative_values, main
from gearfault.config import load_config


def test_unknown_command_is_one_line_exit_2(capsys):
    assert main(["frobnicate"]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "invalid choice" in err


def test_bad_value_is_one_line_exit_2(capsys, tmp_path):
    code = main(["config", "--out", str(tmp_path / "c.toml"), "--crack-depth", "0.006"])
    err = capsys.readouterr().err
    assert code == 2
    assert len(err.strip().splitlines()) == 1
    assert "--crack-depth = 0.006 m" in err and "allowed [0, 0.00456" in err
    assert not (tmp_path / "c.toml").exists()


def test_config_command_applies_flags_in_user_units(tmp_path):
    out = tmp_path / "c.toml"
    assert (
        main(
            [
                "config",
                "--out",
                str(out),
                "--speed",
                "6000",
                "--crack-depth",
                "2e-3",
                "--crack-angle",
                "30",
            ]
        )
        == 0
    )
    s = load_config(out)
    assert s.operating.speed_rpm == 6000.0
    assert s.crack is not None and abs(s.crack.angle - 0.5235987755982988) < 1e-12


def test_console_script_traceback_free(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[operating]\nbacklash = -1.0\n")
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "gearfault",
            "config",
            "--config",
            str(bad),
            "--out",
            str(tmp_path / "o.toml"),
        ],
        capture_output=True,
        text=True,
        check=False,
    )
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    assert proc.stderr.strip() == (  # the file and its key, not the Python field
        f"gearfault: error: config file {str(bad)!r} [operating].backlash = -1 m is out of range; "
        "allowed [0, 0.01] m"
    )


def test_a_reader_that_goes_away_is_no_error():
    """``gearfault … | head``: the closed pipe ends the command quietly, exit 141 (as SIGPIPE)."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "gearfault", "assumptions"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    assert proc.stdout is not None and proc.stderr is not None
    proc.stdout.close()  # the reader leaves before the first line is written
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=60) == 141
    assert err == ""


def test_assumptions_lists_every_default(capsys):
    from gearfault.assumptions import ALL

    assert main(["assumptions"]) == 0
    out = capsys.readouterr().out
    for a in ALL:
        assert a.name in out
    lines = out.splitlines()
    heads = [i for i, line in enumerate(lines) if not line.startswith("    ")]
    assert len(heads) == len(ALL)  # one "NAME = value unit" line per assumption, in order
    for i, a in zip(heads, ALL, strict=True):
        name, _, shown = lines[i].partition(" = ")
        assert name == a.name
        if a.unit:
            assert shown.endswith(f" {a.unit}"), lines[i]
            shown = shown[: -len(a.unit) - 1]
        # the printed value reads back as the assumption's value, in full precision
        assert ast.literal_eval(shown) == a.value, lines[i]
        assert lines[i + 1] == f"    {a.reasoning}"
    # a few as a reader sees them (SI; the speed range is 1000-16000 r/min in rad/s)
    for line in (
        "INPUT_TORQUE = 100.0 N·m",
        "BACKLASH = 1e-05 m",
        "ERROR_AMPLITUDE = 3e-05 m",
        "MESH_DAMPING_RATIO = 0.065",
        "YOUNGS_MODULUS = 206000000000.0 Pa",
        "CRACK_ANGLE = 0.3490658503988659 rad",
        "SWEEP_SPEED_RANGE = (104.71975511965977, 1675.5160819145563) rad/s",
        "SLICES = 50",
        "FEATURE_NB4_HALF_BAND = None orders",
        "INERTIA_MODEL = 'solid disc of pitch radius'",
    ):
        assert line in lines


def test_negative_exponent_value_reads_as_the_flags_value(tmp_path):
    assert join_negative_values(["sim", "--mean-error", "-1e-5", "--backlash", "2e-5"]) == [
        "sim",
        "--mean-error=-1e-5",
        "--backlash",
        "2e-5",
    ]
    # not after "=", a short option or the end of the options, and not a plain word
    for argv in (
        ["--mean-error=-1e-5", "-2E+3"],
        ["-o", "-1e-3"],
        ["--", "-1e-3"],
        ["--out", "-x"],
        ["--out", "-1e"],
    ):
        assert join_negative_values(argv) == argv
    # through the command: the value lands in the written configuration, in metres
    out = tmp_path / "c.toml"
    assert main(["config", "--out", str(out), "--mean-error", "-2.5e-6"]) == 0
    assert load_config(out).operating.mean_error == -2.5e-6


@pytest.mark.skipif(
    threading.current_thread() is not threading.main_thread(),
    reason="the CLI sets its SIGTERM handler in the main thread only",
)
def test_sigterm_mid_write_leaves_nothing_behind(tmp_path, monkeypatch, capsys):
    """SIGTERM arriving while a file is being written (here: as the temporary file is
    flushed) ends the command like Ctrl-C does: one line, exit 143, the temporary file
    removed and the destination never created."""
    import os
    import signal

    from gearfault import fileio

    finish = fileio._finish

    def terminated_while_finishing(pending):
        os.kill(os.getpid(), signal.SIGTERM)
        finish(pending)

    monkeypatch.setattr(fileio, "_finish", terminated_while_finishing)
    before = signal.getsignal(signal.SIGTERM)
    out = tmp_path / "scenario.toml"
    assert main(["config", "--out", str(out)]) == 143
    assert capsys.readouterr().err == "gearfault: terminated\n"
    assert list(tmp_path.iterdir()) == []
    assert signal.getsignal(signal.SIGTERM) is before  # main restores the handler
