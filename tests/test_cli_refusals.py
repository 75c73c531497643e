"""What a bad invocation gets: one line on stderr, exit code 2, nothing left behind.

Each case here was found by running the CLI against damaged files, impossible outputs and
conflicting options (session 9): they used to end in a traceback, a hang, a silently ignored
option, or output written before the error.
"""

from __future__ import annotations

import gzip
import json
import math
from pathlib import Path

import numpy as np
import pytest
from test_dataset import TINY

import gearfault.parallel as parallel
from gearfault.cli import main
from gearfault.diagnosis.modelfile import load_model
from gearfault.fileio import atomic_write_text
from gearfault.simulator import dataset as D

ROOT = Path(__file__).resolve().parents[1]
MODEL = ROOT / "models" / "reference-dbscan.json"


def _one_line_error(capsys: pytest.CaptureFixture[str], code: int) -> str:
    err = capsys.readouterr().err
    assert code == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("gearfault: error: "), err
    return lines[0]


def _recording(path: Path, n: int = 4000) -> Path:
    t = np.arange(n) / 8000.0
    x = np.sin(2 * math.pi * 400 * t) + 0.1 * np.sin(2 * math.pi * 20 * t)
    path.write_text("t,a1\n" + "".join(f"{a:.6f},{b:.6f}\n" for a, b in zip(t, x, strict=True)))
    return path


# ------------------------------------------------------------------------------ damaged inputs
def test_a_truncated_gzip_recording_names_the_file(tmp_path, capsys):
    whole = gzip.compress(_recording(tmp_path / "r.csv").read_bytes())
    bad = tmp_path / "cut.csv.gz"
    bad.write_bytes(whole[: len(whole) // 2])
    code = main(["features", str(bad), "--rpm", "1200", "--teeth", "20", "--out", "f.csv"])
    line = _one_line_error(capsys, code)
    assert f"{bad}: not readable as a recording (truncated or damaged" in line


@pytest.mark.parametrize("content", [b"", b"not a zip at all", b"PK\x03\x04 truncated"])
def test_a_damaged_npz_is_refused_as_a_recording_and_as_a_response(tmp_path, capsys, content):
    bad = tmp_path / "bad.npz"
    bad.write_bytes(content)
    code = main(["features", str(bad), "--rpm", "1200", "--teeth", "20", "--out", "f.csv"])
    assert f"{bad}: not readable as a recording" in _one_line_error(capsys, code)
    code = main(["diagnose", str(bad), "--model", str(MODEL)])
    line = _one_line_error(capsys, code)
    assert f"{bad}: not readable as a response file" in line and "Poincaré sections" in line


def test_a_csv_delimiter_is_one_character(tmp_path, capsys):
    rec = _recording(tmp_path / "r.csv")
    code = main(
        ["features", str(rec), "--rpm", "1200", "--teeth", "20", "--delimiter", ",,",
         "--out", str(rec.with_name("f.csv"))]
    )  # fmt: skip
    assert "delimiter = ',,' is not allowed" in _one_line_error(capsys, code)


def test_report_lists_an_empty_response_file_instead_of_failing(tmp_path, capsys):
    (tmp_path / "responses").mkdir()
    (tmp_path / "responses" / "empty.npz").write_bytes(b"")
    assert main(["report", str(tmp_path)]) == 0
    assert (tmp_path / "report.html").stat().st_size > 0


# ------------------------------------------------------------------------- outputs, up front
def test_a_bad_plot_name_leaves_no_table_behind(tmp_path, capsys):
    out = tmp_path / "k.csv"
    code = main(["stiffness", "--out", str(out), "--plot", str(tmp_path / "k.xyz")])
    line = _one_line_error(capsys, code)
    assert "--plot" in line and "must end in .png, .svg, .pdf" in line
    assert not out.exists()


def test_diagnose_checks_every_output_before_writing_any(tmp_path, capsys):
    csv, js = tmp_path / "d.csv", tmp_path / "d.json"
    code = main(
        ["diagnose", str(ROOT / "datasets" / "heldout_depth"), "--model", str(MODEL),
         "--csv", str(csv), "--json", str(js), "--plot", str(tmp_path / "p.xyz")]
    )  # fmt: skip
    assert "--plot" in _one_line_error(capsys, code)
    assert not csv.exists() and not js.exists()


def test_train_refuses_an_unwritable_model_before_the_fit(tmp_path, capsys):
    (tmp_path / "m.json").mkdir()  # the JSON half cannot be written
    code = main(
        ["train", "--data", str(ROOT / "datasets" / "reference"), "--method", "dbscan",
         "--out", str(tmp_path / "m")]
    )  # fmt: skip
    assert "is a directory" in _one_line_error(capsys, code)
    assert not (tmp_path / "m.npz").exists()


def test_train_on_recordings_refuses_the_section_options(tmp_path, capsys):
    rec = _recording(tmp_path / "r.csv")
    code = main(
        ["train", "--recordings", str(rec), "--method", "dbscan", "--heldout",
         str(ROOT / "datasets" / "heldout_depth"), "--out", str(tmp_path / "m")]
    )  # fmt: skip
    assert "--heldout applies to --data" in _one_line_error(capsys, code)


def test_an_unwritable_destination_is_named_not_its_temporary_file(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    with pytest.raises(OSError, match=f"cannot write '{blocker}/out.txt'") as info:
        atomic_write_text(blocker / "out.txt", "y")  # its 'directory' is a file
    assert ".tmp" not in str(info.value)


# ------------------------------------------------------------------------ conflicting options
def test_simulate_refuses_a_crack_on_a_given_stiffness_table(tmp_path, capsys):
    table = tmp_path / "k.csv"
    assert main(["stiffness", "--out", str(table)]) == 0
    capsys.readouterr()
    code = main(
        ["simulate", "--stiffness-csv", str(table), "--crack-depth", "3e-3",
         "--out", str(tmp_path / "r.npz")]
    )  # fmt: skip
    assert "cannot be applied to it" in _one_line_error(capsys, code)
    assert not (tmp_path / "r.npz").exists()


@pytest.mark.parametrize(
    ("flags", "message"),
    [
        (["--param", "backlash", "--crack-depth", "3e-3"], "--crack-depth is not used by sweep"),
        (["--param", "crack_tooth"], "every curve is uncracked"),
        (["--param", "crack_depth", "--crack-depths", "0,1e-3"], "drop --crack-depths"),
    ],
)
def test_sweep_refuses_crack_options_it_would_ignore(tmp_path, capsys, flags, message):
    code = main(
        ["sweep", *flags, "--from", "0", "--to", "1", "--num", "2", "--out", str(tmp_path / "s")]
    )
    assert message in _one_line_error(capsys, code)
    assert not (tmp_path / "s").exists()


@pytest.mark.parametrize(
    ("split", "message"),
    [("noise:nan", "every SNR must be a finite number"), ("grouped:abc", "whole number")],
)
def test_evaluate_refuses_a_malformed_split(capsys, split, message):
    code = main(
        ["evaluate", "--model", str(MODEL), "--data", str(ROOT / "datasets" / "reference"),
         "--split", split]
    )  # fmt: skip
    assert message in _one_line_error(capsys, code)


# ------------------------------------------------------------------------------ runs and steps
def test_no_more_workers_than_tasks_are_started(monkeypatch):
    seen = []
    real = parallel._joblib_stream

    def spy(func, calls, n_jobs, *rest):  # type: ignore[no-untyped-def]
        seen.append(n_jobs)
        return real(func, calls, n_jobs, *rest)

    monkeypatch.setattr(parallel, "_joblib_stream", spy)
    out = parallel.run_tasks(abs, [-1, -2], n_workers=1000, progress=False)
    assert [r.value for r in out] == [1, 2] and seen == [2]


def test_an_unstable_step_says_how_many_steps_it_needs(tmp_path, capsys):
    # 300 r/min: a mesh period of 9.5 ms and the 9 059 Hz mode give ω h = 4.3 > 2√2 at 128
    # steps; ω_max T_m = 556 rad, so ω h ≤ 2 needs 279 steps (which then runs, test below)
    out = tmp_path / "r.npz"
    base = ["simulate", "--speed", "300", "--transient-revolutions", "1",
            "--record-revolutions", "1", "--strobes-only", "--out", str(out)]  # fmt: skip
    line = _one_line_error(capsys, main(base))
    assert "the fixed RK4 step is unstable here" in line
    assert "use steps_per_mesh_period ≥ 279 (--steps-per-mesh-period)" in line
    assert main([*base, "--steps-per-mesh-period", "279"]) == 0
    assert out.exists()


# ----------------------------------------------------------- files that are not what they say
def test_binary_config_recipe_and_model_files_are_named(tmp_path, capsys):
    for name in ("s.toml", "m.json"):
        (tmp_path / name).write_bytes(b"\xff\xfe\x00 not text")
    code = main(["config", "--config", str(tmp_path / "s.toml"), "--out", str(tmp_path / "c.toml")])
    assert f"config file '{tmp_path / 's.toml'}' is not valid TOML" in _one_line_error(capsys, code)
    code = main(["dataset", "generate", "--recipe", str(tmp_path / "s.toml"), "--out", "x"])
    assert f"recipe file '{tmp_path / 's.toml'}' is not valid TOML" in _one_line_error(capsys, code)
    code = main(["diagnose", str(tmp_path / "s.toml"), "--model", str(tmp_path / "m.json")])
    assert "is not UTF-8 text" in _one_line_error(capsys, code)
    code = main(["config", "--config", str(tmp_path), "--out", str(tmp_path / "c.toml")])
    assert "is a directory" in _one_line_error(capsys, code)


def test_a_text_file_named_wav_and_a_truncated_wav(tmp_path, capsys):
    from scipy.io import wavfile

    fake = tmp_path / "fake.wav"
    fake.write_text("this is text")
    code = main(["features", str(fake), "--rpm", "600", "--teeth", "20", "--out", "f.csv"])
    assert f"{fake}: not readable as a WAV file" in _one_line_error(capsys, code)
    whole = tmp_path / "whole.wav"
    wavfile.write(whole, 8000, np.sin(np.arange(20000) * 0.3).astype(np.float32))
    cut = tmp_path / "cut.wav"
    cut.write_bytes(whole.read_bytes()[:30000])
    code = main(["features", str(cut), "--rpm", "600", "--teeth", "20", "--out", "f.csv"])
    assert f"{cut}: the WAV file is truncated" in _one_line_error(capsys, code)


@pytest.mark.parametrize(
    ("rows", "message"),
    [("0,a\n", "data row 2 is not numeric"), ("0,1,2\n", "data row 2 has 3 fields, the header 2")],
)
def test_a_malformed_stiffness_csv_names_its_row(tmp_path, capsys, rows, message):
    table = tmp_path / "k.csv"
    table.write_text("angle_rad,stiffness_N_per_m\n" + rows)
    code = main(["simulate", "--stiffness-csv", str(table), "--out", str(tmp_path / "r.npz")])
    assert message in _one_line_error(capsys, code)


def test_sweep_bounds_must_be_finite(tmp_path, capsys):
    code = main(
        ["sweep", "--param", "backlash", "--from", "nan", "--to", "1e-5", "--num", "2",
         "--out", str(tmp_path / "s")]
    )  # fmt: skip
    assert "--from = nan is out of range; give a finite value of backlash" in _one_line_error(
        capsys, code
    )


def test_a_speed_too_fast_for_the_sampling_rate_is_said_in_rpm(tmp_path, capsys):
    rec = _recording(tmp_path / "r.csv")  # 8 kHz: a revolution of ≥ 4 samples is ≤ 120 000 r/min
    code = main(["features", str(rec), "--rpm", "2e5", "--teeth", "20", "--out", "f.csv"])
    line = _one_line_error(capsys, code)
    assert "--rpm = 200000 is out of range for a sampling rate of 8000 Hz" in line
    assert "allowed (0, 120000] r/min" in line


def test_options_that_would_do_nothing_are_refused(tmp_path, capsys):
    rec = _recording(tmp_path / "r.csv")
    code = main(
        ["features", str(rec), "--period", "20", "--min-period", "10", "--teeth", "20",
         "--out", str(tmp_path / "f.csv")]
    )  # fmt: skip
    assert "--min-period brackets --estimate-period" in _one_line_error(capsys, code)
    code = main(
        ["evaluate", "--model", str(MODEL), "--data", str(ROOT / "datasets" / "heldout_depth"),
         "--train-data", str(ROOT / "datasets" / "reference")]
    )  # fmt: skip
    assert "give --baselines" in _one_line_error(capsys, code)
    code = main(["config", "--out", ""])
    assert "--out '': give a file name" in _one_line_error(capsys, code)
    # session 20's audit: an option that modifies another, given without it
    code = main(["features", str(rec), "--period", "20", "--pulses-per-rev", "2", "--teeth",
                 "20", "--out", str(tmp_path / "f.csv")])  # fmt: skip
    assert _one_line_error(capsys, code).endswith(
        "--pulses-per-rev applies to --tach (the tachometer's pulses)"
    )
    code = main(["diagnose", str(ROOT / "datasets" / "heldout_depth"), "--model", str(MODEL),
                 "--max-plots", "5"])  # fmt: skip
    assert _one_line_error(capsys, code).endswith(
        "--max-plots applies to --plot (the sections in the cluster figure)"
    )
    code = main(["sweep", "--param", "backlash", "--from", "0", "--to", "1e-5", "--num", "2",
                 "--continuation-transient", "5", "--out", str(tmp_path / "sw")])  # fmt: skip
    assert _one_line_error(capsys, code).endswith(
        "--continuation-transient applies to chained runs; give --continuation forward, "
        "backward or both"
    )
    assert not (tmp_path / "f.csv").exists() and not (tmp_path / "sw").exists()


# ------------------------------------------------------------------------ replay, second round
def test_an_output_never_overwrites_an_input(tmp_path, capsys):
    table = tmp_path / "k.csv"
    assert main(["stiffness", "--out", str(table)]) == 0
    response = tmp_path / "r.npz"
    short = ["--transient-revolutions", "1", "--record-revolutions", "2", "--strobes-only"]
    assert main(["simulate", "--stiffness-csv", str(table), *short, "--out", str(response)]) == 0
    capsys.readouterr()
    before = response.read_bytes()
    code = main(["diagnose", str(response), "--model", str(MODEL), "--csv", str(response)])
    assert "--csv" in (line := _one_line_error(capsys, code)) and line.endswith("must end in .csv")
    assert response.read_bytes() == before
    # a recording's features written over the recording (exit 0 before session 21)
    rec = _recording(tmp_path / "rec.csv")
    before = rec.read_bytes()
    code = main(["features", str(rec), "--rpm", "1200", "--teeth", "20", "--out", str(rec)])
    assert "would overwrite the input itself" in _one_line_error(capsys, code)
    assert rec.read_bytes() == before
    # a model named after a training recording: MODEL.npz would replace rec.npz
    npz = tmp_path / "rec.npz"
    np.savez(npz, a1=np.loadtxt(rec, delimiter=",", skiprows=1)[:, 1], fs=8000.0)
    before = npz.read_bytes()
    code = main(["train", "--recordings", str(npz), str(rec), "--method", "dbscan", "--rpm",
                 "1200", "--teeth", "20", "--out", str(tmp_path / "rec")])  # fmt: skip
    assert _one_line_error(capsys, code).endswith(
        f"--out '{tmp_path / 'rec'} (writes {npz})' would overwrite the input itself"
    )
    assert npz.read_bytes() == before and not (tmp_path / "rec.json").exists()
    data = ROOT / "datasets" / "heldout_depth"
    code = main(["evaluate", "--model", str(MODEL), "--data", str(data),
                 "--json", str(data / "scores.json")])  # fmt: skip
    assert "lies inside the input directory" in _one_line_error(capsys, code)
    assert not (data / "scores.json").exists()


def test_a_revolution_model_reads_the_revolution_strobes_of_a_response(tmp_path, capsys):
    from gearfault.cli.diagnose import _response_section
    from gearfault.simulator.dynamics import Response

    table, response = tmp_path / "k.csv", tmp_path / "r.npz"
    assert main(["stiffness", "--out", str(table)]) == 0
    short = ["--transient-revolutions", "1", "--record-revolutions", "3", "--strobes-only"]
    assert main(["simulate", "--stiffness-csv", str(table), *short, "--out", str(response)]) == 0
    resp = Response.load(response)
    model = load_model(MODEL)
    mesh = _response_section(response, model)
    model.input = {**model.input, "section": "revolution", "strobes_per_revolution": 1}
    rev = _response_section(response, model)
    assert rev.shape == (resp.revolution_strobe_state.shape[0], 2) and mesh.shape[0] == 3 * 21
    np.testing.assert_array_equal(rev, resp.revolution_strobe_state[:, [0, 5]])


def test_every_output_of_a_sweep_is_checked_before_the_runs(tmp_path, capsys):
    out = tmp_path / "s"
    (out / "runs.csv").mkdir(parents=True)
    code = main(["sweep", "--param", "backlash", "--from", "0", "--to", "1e-5", "--num", "2",
                 "--out", str(out)])  # fmt: skip
    assert "is a directory" in _one_line_error(capsys, code)
    assert not (out / "sweep.npz").exists()


def test_names_that_cannot_be_what_they_are_for(tmp_path, capsys):
    code = main(["train", "--data", str(ROOT / "datasets" / "reference"), "--method", "dbscan",
                 "--out", str(tmp_path) + "/"])  # fmt: skip
    assert "give a model name" in _one_line_error(capsys, code)
    code = main(["report", str(tmp_path), "--out", str(tmp_path / "r.pdf")])
    assert "--out" in _one_line_error(capsys, code)
    depth = str(ROOT / "datasets" / "heldout_depth")
    code = main(["evaluate", "--model", str(MODEL), "--data", depth, "--split", "region:run_label"])
    assert "the column is not numeric" in _one_line_error(capsys, code)


def test_a_manifest_with_a_field_of_the_wrong_type_is_refused(tmp_path, capsys):
    import shutil

    copy = tmp_path / "set"
    shutil.copytree(ROOT / "datasets" / "heldout_depth", copy)
    manifest = json.loads((copy / "manifest.json").read_text())
    manifest["n_chunks"] = 2.5  # loaded 2 of 16 chunks before, silently
    (copy / "manifest.json").write_text(json.dumps(manifest))
    code = main(["evaluate", "--model", str(MODEL), "--data", str(copy)])
    assert "field 'n_chunks' is missing or not of JSON type int" in _one_line_error(capsys, code)


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (
            "[pair.pinion]\nteeth = 23\n",
            "23 strobes per pinion revolution (its pinion's tooth count for mesh sections); "
            "model reference-dbscan.json was trained on 21",
        ),
        (
            '[sections]\ncoordinates = ["z1", "v_z1"]\n',
            "sections of coordinates (z1, v_z1); model reference-dbscan.json was trained on "
            "(y1, v_y1)",
        ),
    ],
)
def test_sections_of_another_pinion_or_coordinates_are_refused(tmp_path, capsys, extra, message):
    """A 21-tooth y₁ model judged a 23-tooth or a z₁ dataset as if it were its own (exit 0)."""
    from gearfault.simulator.dataset import generate_dataset

    recipe = tmp_path / "other.toml"
    recipe.write_text(TINY + extra)  # the dataset tests' tiny recipe, with one table more
    data = tmp_path / "set"
    generate_dataset(recipe, data, backend="sequential", progress=False)
    for argv in (["evaluate", "--model", str(MODEL), "--data", str(data)],
                 ["diagnose", "--model", str(MODEL), str(data)]):  # fmt: skip
        assert _one_line_error(capsys, main(argv)) == f"gearfault: error: dataset {data}: {message}"
    out = tmp_path / "m"
    code = main(["train", "--data", str(ROOT / "datasets" / "heldout_depth"), "--method", "dbscan",
                 "--out", str(out), "--heldout", str(data)])  # fmt: skip
    trained = f"--data {ROOT / 'datasets' / 'heldout_depth'} has"
    assert _one_line_error(capsys, code) == (
        f"gearfault: error: --heldout {data}: "
        + message.replace("model reference-dbscan.json was trained on", trained)
    )
    assert not list(tmp_path.glob("m.*"))


def test_a_response_of_another_pinion_is_refused(tmp_path, capsys):
    config, response = tmp_path / "c.toml", tmp_path / "r23.npz"
    config.write_text("[pair.pinion]\nteeth = 23\n")
    short = ["--transient-revolutions", "1", "--record-revolutions", "3", "--strobes-only"]
    assert main(["simulate", "--config", str(config), *short, "--out", str(response)]) == 0
    capsys.readouterr()
    code = main(["diagnose", "--model", str(MODEL), str(response)])
    assert _one_line_error(capsys, code) == (
        f"gearfault: error: response {response}: 23 strobes per pinion revolution (its "
        "pinion's tooth count for mesh sections); model reference-dbscan.json was trained on 21"
    )


def test_the_training_data_is_not_scored_as_held_out(tmp_path, capsys):
    """Scored on its own training set, a model's F1 0.918 was printed (and stored in its
    card by ``train --heldout``) as a held-out score."""
    reference = str(ROOT / "datasets" / "reference")
    code = main(["train", "--data", reference, "--method", "dbscan", "--out",
                 str(tmp_path / "m"), "--heldout", reference])  # fmt: skip
    message = _one_line_error(capsys, code)
    manifest = json.loads((ROOT / "datasets" / "reference" / "manifest.json").read_text())
    assert message.endswith(
        f"--heldout {reference}: made by the recipe of --data {reference} (recipe SHA-256 "
        f"{manifest['recipe_sha256'][:12]}…), so it holds the training runs; a held-out set "
        "shares no run with training"
    )
    assert not list(tmp_path.iterdir())
    assert main(["evaluate", "--model", str(MODEL), "--data", reference]) == 0
    printed = capsys.readouterr().out
    assert "these are in-sample scores, not held-out ones" in printed
    assert "#### in-sample reference (training runs) — clean" in printed
    assert "held-out reference" not in printed


def test_training_on_revolution_sections_is_refused_with_the_reason(tmp_path, capsys):
    """Trained on revolution sections, a model scored point macro F1 0.324 on
    heldout_operating (chaos 13/54, 25/102 false alarms) and exited 0."""
    code = main(["train", "--data", str(ROOT / "datasets" / "reference"), "--method", "dbscan",
                 "--section", "revolution", "--out", str(tmp_path / "m")])  # fmt: skip
    message = _one_line_error(capsys, code)
    assert "--section revolution: a revolution section cannot show a crack" in message
    assert "training balanced accuracy 0.545" in message and message.endswith("mesh sections")


def test_the_training_runs_under_another_recipe_name_are_still_in_sample(tmp_path, capsys):
    """The in-sample check compared recipe digests only: the reference set regenerated under
    another name and chunking (same runs, same points) was scored as held-out, F1 0.9176, and
    accepted by ``train --heldout`` (a helper's audit). Sections are compared now."""
    import shutil

    from gearfault.diagnosis.evaluate import load_sections
    from gearfault.diagnosis.modelfile import load_model

    renamed = tmp_path / "renamed"
    shutil.copytree(ROOT / "datasets" / "reference", renamed)
    manifest = json.loads((renamed / "manifest.json").read_text())
    manifest["name"], manifest["recipe_sha256"] = "renamed", "0" * 64
    manifest[D.SEAL] = D.manifest_seal(manifest)  # passed off as another set, resealed
    (renamed / "manifest.json").write_text(json.dumps(manifest))
    code = main(["train", "--data", str(ROOT / "datasets" / "reference"), "--method", "dbscan",
                 "--out", str(tmp_path / "m"), "--heldout", str(renamed)])  # fmt: skip
    assert _one_line_error(capsys, code).endswith(
        f"--heldout {renamed}: all 256 of its sections are sections of --data "
        f"{ROOT / 'datasets' / 'reference'} (the training runs); a held-out set shares no run "
        "with training"
    )
    assert main(["evaluate", "--model", str(MODEL), "--data", str(renamed)]) == 0
    printed = capsys.readouterr().out
    assert "#### in-sample renamed (training runs) — clean" in printed
    # part of the training runs: counted, and said
    card = load_model(MODEL).card["training_data"]["section_sha256_16"]
    reference = load_sections(ROOT / "datasets" / "reference")
    part = reference.subset(reference.run_ids[:100])
    assert part.shared_sections(card) == 100
    assert load_sections(ROOT / "datasets" / "heldout_operating").shared_sections(card) == 0


def test_noise_free_twins_shared_by_two_sets_are_noted_not_refused(tmp_path, capsys):
    """Noise-free runs are deterministic: two grid sets at one operating point with other seeds
    and other cracks hold the same healthy twin. ``train --heldout`` refused that set ("the
    same runs"); it is partly in-sample, and said so (a helper's review)."""
    from gearfault.simulator.dataset import generate_dataset
    from gearfault.simulator.recipe import recipe_from_dict

    for seed, depth, name in ((1, 2e-3, "train"), (2, 1e-3, "held")):
        recipe = recipe_from_dict({
            "name": name, "seed": seed,
            "design": {"method": "grid", "operating": {"speed": 1000.0},
                       "crack": {"depth": [depth]}},
            "record": {"spectrum_revolutions": 2, "series_revolutions": 1},
            "integration": {"transient_revolutions": 5, "record_revolutions": 6},
        })  # fmt: skip
        generate_dataset(recipe, tmp_path / name, backend="sequential", progress=False)
    code = main(["train", "--data", str(tmp_path / "train"), "--method", "dbscan",
                 "--heldout", str(tmp_path / "held"), "--out", str(tmp_path / "m")])  # fmt: skip
    out = capsys.readouterr().out
    assert code == 0
    assert "1 of its 2 sections are identical to sections of --data" in out
    assert "its scores are partly in-sample" in out


def test_two_outputs_naming_one_file_are_refused_before_any_work(tmp_path, capsys):
    same = tmp_path / "same.png"
    alias = tmp_path / "." / "same.png"
    code = main(["stiffness", "--out", str(tmp_path / "k.csv"), "--plot", str(same),
                 "--figure5", str(alias)])  # fmt: skip
    line = _one_line_error(capsys, code)
    assert line == (
        f"gearfault: error: --plot and --figure5 name the same file "
        f"{str(tmp_path / '.' / 'same.png')!r}; give each its own"
    )
    assert not same.exists() and not (tmp_path / "k.csv").exists()


def test_a_recording_given_twice_to_train_is_refused(tmp_path, capsys):
    rec = _recording(tmp_path / "r.csv")
    alias = tmp_path / "." / "r.csv"
    code = main(["train", "--recordings", str(rec), str(alias), "--method", "dbscan", "--rpm",
                 "1200", "--teeth", "20", "--out", str(tmp_path / "m")])  # fmt: skip
    line = _one_line_error(capsys, code)
    assert line == (
        f"gearfault: error: --recordings: {str(tmp_path / '.' / 'r.csv')!r} is given twice "
        f"(as {str(rec)!r} too); each recording may be given once"
    )
    assert not (tmp_path / "m.json").exists()


@pytest.mark.parametrize("command", [["demo", "--quick"], ["reproduce", "--quick"]])
def test_an_output_directory_that_is_a_file_is_refused_before_any_work(tmp_path, capsys, command):
    taken = tmp_path / "sim.npz"
    taken.write_bytes(b"mine")
    line = _one_line_error(capsys, main([*command, "--out", str(taken)]))
    assert line == f"gearfault: error: --out {str(taken)!r}: exists and is not a directory"
    assert taken.read_bytes() == b"mine"


def test_two_outputs_may_share_a_device(tmp_path, capsys):
    """``--csv /dev/null --json /dev/null`` discards both (no file is replaced)."""
    data = ROOT / "datasets" / "heldout_operating"
    code = main(["diagnose", str(data), "--model", str(MODEL), "--csv", "/dev/null", "--json",
                 "/dev/null"])  # fmt: skip
    assert code == 0, capsys.readouterr().err
    assert "faulty" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("argv", "flag", "allowed"),
    [
        (["stiffness", "--out", "k.json"], "--out", ".csv"),
        (["features", "REC", "--rpm", "1200", "--teeth", "20", "--out", "f.json"], "--out", ".csv"),
        (["diagnose", "REC", "--model", "MODEL", "--csv", "d.json"], "--csv", ".csv"),
        (["diagnose", "REC", "--model", "MODEL", "--json", "d.csv"], "--json", ".json"),
        (["evaluate", "--model", "MODEL", "--data", "REC", "--json", "e.csv"], "--json", ".json"),
    ],
)
def test_an_output_whose_suffix_misnames_its_format_is_refused(
    tmp_path, capsys, argv, flag, allowed
):
    """Each of these wrote its one format under any name (a CSV called k.json) before."""
    rec = _recording(tmp_path / "r.csv")
    argv = [str(rec) if a == "REC" else str(MODEL) if a == "MODEL" else a for a in argv]
    argv = [str(tmp_path / a) if a.endswith((".json", ".csv")) and "/" not in a else a
            for a in argv]  # fmt: skip
    code = main(argv)
    out = tmp_path / argv[argv.index(flag) + 1]
    assert _one_line_error(capsys, code) == (
        f"gearfault: error: {flag} {str(out)!r}: must end in {allowed}"
    )
    assert not out.exists()


def test_a_model_name_with_an_upper_case_suffix_names_the_model(tmp_path, capsys):
    """``--out m.JSON`` wrote m.JSON.json + m.JSON.npz; the suffix is now matched without
    regard to case, as the format checks do."""
    from gearfault.diagnosis.modelfile import model_paths

    assert model_paths(tmp_path / "m.JSON") == (tmp_path / "m.json", tmp_path / "m.npz")
    assert model_paths(tmp_path / "m.Npz") == (tmp_path / "m.json", tmp_path / "m.npz")
    assert model_paths(tmp_path / "m.v2") == (tmp_path / "m.v2.json", tmp_path / "m.v2.npz")


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["stiffness", "--out", "k.csv", "--crack-angle", "30", "--crack-tooth", "4"],
         "--crack-angle/--crack-tooth describe the crack, but the crack depth is 0"),
        (["stiffness", "--out", "k.csv", "--healthy-root-segment"],
         "--healthy-root-segment describes the crack, but the crack depth is 0"),
        (["simulate", "--out", "r.npz", "--crack-gear", "gear"],
         "--crack-gear describes the crack, but the crack depth is 0"),
        (["sweep", "--param", "backlash", "--from", "0", "--to", "1e-5", "--num", "2", "--out",
          "s", "--crack-angle", "30"],
         "--crack-angle describes the crack, but every curve is uncracked (--crack-depths 0)"),
        (["waterfall", "--from", "9000", "--to", "10000", "--num", "2", "--out", "w",
          "--crack-depths", "0", "--crack-tooth", "5"],
         "--crack-tooth describes the crack, but every curve is uncracked (--crack-depths 0)"),
        (["sweep", "--param", "backlash", "--from", "0", "--to", "1e-5", "--num", "2", "--out",
          "s", "--backend", "sequential", "--workers", "4"],
         "--workers 4 does nothing with --backend sequential"),
        (["waterfall", "--from", "9000", "--to", "10000", "--num", "2", "--out", "w",
          "--backend", "dask", "--scheduler", "tcp://127.0.0.1:1", "--workers", "3"],
         "--workers 3 does nothing with --scheduler"),
        (["reproduce", "--out", "rp", "--calibrate", "--reuse"],
         "--reuse loads the figures' saved sweeps; --calibrate computes"),
    ],
)  # fmt: skip
def test_an_option_that_would_do_nothing_is_refused(tmp_path, capsys, monkeypatch, argv, message):
    """Each of these was accepted with exit 0 and changed nothing (a helper's audit)."""
    monkeypatch.chdir(tmp_path)
    assert message in _one_line_error(capsys, main(argv))
    assert list(tmp_path.iterdir()) == []  # refused before anything was written


def test_a_config_crack_that_a_sweep_would_drop_is_refused(tmp_path, capsys, monkeypatch):
    """sweep and waterfall take their curves' depths from --crack-depths; a crack depth in
    --config was silently dropped (the sweep ran healthy only and said so)."""
    monkeypatch.chdir(tmp_path)
    assert main(["config", "--out", "cr.toml", "--crack-depth", "3e-3"]) == 0
    capsys.readouterr()
    sweep = ["sweep", "--param", "backlash", "--from", "0", "--to", "1e-5", "--num", "2",
             "--config", "cr.toml", "--out", "s"]  # fmt: skip
    for argv in (sweep, ["waterfall", "--from", "9000", "--to", "10000", "--num", "2",
                         "--config", "cr.toml", "--out", "w"]):  # fmt: skip
        assert _one_line_error(capsys, main(argv)) == (
            f"gearfault: error: --config cr.toml: its crack depth 0.003 m is not used by "
            f"{argv[0]}, whose curves take their depths from --crack-depths: give them there "
            "(e.g. --crack-depths 0,0.003)"
        )
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cr.toml"]


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["simulate", "--out", "r.npz", "--dof", "z1"], "--dof applies to --plot"),
        (["simulate", "--out", "r.npz", "--strobes-only", "--keep-every", "5"],
         "--keep-every thins the stored series, and --strobes-only stores none"),
        (["sweep", "--param", "backlash", "--from", "0", "--to", "1e-5", "--num", "2", "--out",
          "s", "--layout", "overlay"], "--layout applies to --plot"),
        (["sweep", "--param", "backlash", "--from", "0", "--to", "1e-5", "--num", "2", "--out",
          "s", "--auto-evidence", "--no-lyapunov", "--no-zero-one"],
         "with --no-lyapunov and --no-zero-one neither is"),
        (["waterfall", "--from", "9000", "--to", "10000", "--num", "2", "--out", "w", "--style",
          "offset"], "--style applies to --plot"),
    ],
)  # fmt: skip
def test_a_modifier_without_what_it_modifies_is_refused(
    tmp_path, capsys, monkeypatch, argv, message
):
    monkeypatch.chdir(tmp_path)
    assert message in _one_line_error(capsys, main(argv))
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["simulate", "--out", "r.npz", "--keep-every", "0"],
         "--keep-every = 0 is out of range; allowed [1, 1000000]"),
        (["sweep", "--param", "backlash", "--from", "0", "--to", "1e-5", "--num", "2", "--out",
          "s", "--continuation", "forward", "--continuation-transient", "-3"],
         "--continuation-transient = -3 is out of range; allowed [0, 100000]"),
        (["sweep", "--param", "mesh_damping_ratio", "--from", "0.5", "--to", "1.5", "--num", "2",
          "--out", "s"], "--from/--to of --param mesh_damping_ratio = 1.5 is out of range"),
        (["sweep", "--param", "backlash", "--from", "0", "--to", "1e-5", "--num", "2", "--out",
          "s", "--crack-depths", "0,1"], "--crack-depths = 1 m is out of range; allowed [0, 0.05]"),
        (["sweep", "--param", "crack_tooth", "--from", "20", "--to", "21", "--num", "2", "--out",
          "s", "--crack-depths", "3e-3"],
         "--from/--to of --param crack_tooth = 21 is out of range; allowed [0, 20] for the pinion"),
        (["config", "--out", "a.toml", "--crack-tooth", "99", "--crack-depth", "1e-3"],
         "--crack-tooth = 99 is out of range; allowed [0, 20] for the pinion with 21 teeth"),
        (["config", "--out", "a.toml", "--crack-tooth", "-1", "--crack-depth", "1e-3"],
         "error: --crack-tooth = -1 is out of range"),
        (["features", "REC", "--rpm", "1200", "--teeth", "20", "--out", "f.csv",
          "--window-revs", "0"], "--window-revs = 0 is out of range; allowed [1, inf]"),
        (["features", "REC", "--period", "1", "--teeth", "20", "--out", "f.csv"],
         "--period = 1 samples is out of range"),
        (["features", "REC", "--rpm", "1200", "--teeth", "20", "--out", "f.csv",
          "--chunk-samples", "0"], "--chunk-samples must be a positive whole number, got 0"),
        (["train", "--data", "DATA", "--method", "dbscan", "--out", "m", "--eps", "-1"],
         "--eps = -1.0 is out of range; allowed (0, 1e+12]"),
    ],
)  # fmt: skip
def test_a_bad_value_is_reported_after_the_flag_that_gave_it(
    tmp_path, capsys, monkeypatch, argv, message
):
    """The library names its own field (``IntegrationOptions.keep_every``, ``Crack.tooth``,
    ``window_revolutions``); the command line names the flag the user typed."""
    monkeypatch.chdir(tmp_path)
    rec = _recording(tmp_path / "r.csv")
    data = ROOT / "datasets" / "heldout_depth"
    argv = [str(rec) if a == "REC" else str(data) if a == "DATA" else a for a in argv]
    line = _one_line_error(capsys, main(argv))
    assert message in line
    assert "Options." not in line and "Operating." not in line and "Crack." not in line
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.csv"]


def test_a_figure_s_side_files_are_checked_with_it(tmp_path, capsys, monkeypatch):
    """A figure also writes its .svg (Fig. 5 its .svg and .pdf): a side file that is a
    directory failed after the sweep had run, and --plot f.png --figure5 f.pdf silently
    replaced one f.svg by the other."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "d.svg").mkdir()
    code = main(["sweep", "--param", "backlash", "--from", "0", "--to", "1e-5", "--num", "2",
                 "--out", "s", "--plot", "d.png"])  # fmt: skip
    assert _one_line_error(capsys, code).endswith(
        "--plot (also writes .svg) 'd.svg': is a directory, not a file name"
    )
    code = main(["stiffness", "--out", "k.csv", "--plot", "f.png", "--figure5", "f.pdf",
                 "--crack-depth", "2e-3"])  # fmt: skip
    assert _one_line_error(capsys, code).endswith(
        "--plot and --figure5 both write 'f.svg'; give each its own"
    )
    assert sorted(p.name for p in tmp_path.iterdir()) == ["d.svg"]


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["features", "REC.npz", "--period", "672", "--teeth", "21", "--out", "f.csv",
          "--delimiter", ";"], "--delimiter applies to CSV recordings; REC.npz is read as .npz"),
        (["report", "--layout", "--title", "T"], "--layout only prints the layout; drop --title"),
        (["diagnose", "RESP", "--model", "MODEL", "--plot", "p.png", "--max-plots", "3"],
         "--max-plots chooses how many of a dataset's sections are drawn"),
        (["evaluate", "--model", "MODEL", "--data", "DATA", "--split", "bogus"],
         "--split bogus: split 'bogus' is not known"),
        (["evaluate", "--model", "MODEL", "--data", "DATA", "--split", "region:foo"],
         "the design parameters that vary here: speed, input_torque, backlash"),
        (["simulate", "--out", "r.npz", "--stiffness-csv", "SHORT"],
         "--stiffness-csv SHORT: StiffnessTable: needs at least 8 positions, got 2"),
        (["dataset", "generate", "--recipe", "RECIPE", "--out", "SHORT"],
         "--out SHORT: exists and is not a directory"),
        (["config", "--out", "a.weird"], "--out 'a.weird': must end in .toml, .json"),
    ],
)  # fmt: skip
def test_more_refusals_name_the_option(tmp_path, capsys, monkeypatch, argv, message):
    monkeypatch.chdir(tmp_path)
    rec = _recording(tmp_path / "r.csv")
    np.savez(tmp_path / "REC.npz", a1=np.loadtxt(rec, delimiter=",", skiprows=1)[:, 1], fs=8e3)
    (tmp_path / "SHORT").write_text("angle_rad,stiffness_N_per_m\n0,1\n1,2\n")
    short = ["--transient-revolutions", "1", "--record-revolutions", "2", "--strobes-only"]
    if "RESP" in argv:
        assert main(["simulate", *short, "--out", "RESP.npz"]) == 0
        capsys.readouterr()
    names = {
        "RESP": "RESP.npz",
        "MODEL": str(MODEL),
        "DATA": str(ROOT / "datasets" / "heldout_depth"),
        "RECIPE": str(ROOT / "datasets" / "heldout_depth.toml"),
    }
    before = sorted(p.name for p in tmp_path.iterdir())
    line = _one_line_error(capsys, main([names.get(a, a) for a in argv]))
    assert message in line
    assert sorted(p.name for p in tmp_path.iterdir()) == before


def test_a_response_too_short_or_given_to_a_recordings_model_is_explained(
    tmp_path, capsys, monkeypatch
):
    """A one-revolution response was refused with "n_samples = 21 … strobes_per_revolution",
    and a response given to a recordings model with a lecture on array layouts."""
    monkeypatch.chdir(tmp_path)
    base = ["simulate", "--transient-revolutions", "1", "--strobes-only"]
    assert main([*base, "--record-revolutions", "1", "--out", "r1.npz"]) == 0
    assert main([*base, "--record-revolutions", "3", "--out", "r3.npz"]) == 0
    capsys.readouterr()
    assert _one_line_error(capsys, main(["diagnose", "r1.npz", "--model", str(MODEL)])) == (
        "gearfault: error: r1.npz records 1 revolution(s) (21 mesh strobes); a section needs at "
        "least 2, so that a tooth that differs can be told from noise: simulate with "
        "--record-revolutions 2 or more"
    )
    for k in (1, 2, 3):
        _recording(tmp_path / f"h{k}.csv", n=16000)
    assert main(["train", "--recordings", "h1.csv", "h2.csv", "h3.csv", "--method", "dbscan",
                 "--rpm", "1200", "--teeth", "20", "--out", "rec"]) == 0  # fmt: skip
    capsys.readouterr()
    line = _one_line_error(capsys, main(["diagnose", "r3.npz", "--model", "rec.json"]))
    assert "r3.npz is a simulated response (its Poincaré sections); this model (rec.json) " in line


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["simulate", "--out", "r.npz", "--crack-depth", "0.02"],
         "error: --crack-depth = 0.02 m is out of range for the pinion at crack angle"),
        (["sweep", "--param", "speed", "--from", "9000", "--to", "10000", "--num", "2", "--out",
          "s", "--crack-depths", "0.02"], "error: --crack-depths = 0.02 m is out of range for"),
        (["waterfall", "--from", "9000", "--to", "10000", "--num", "2", "--out", "w",
          "--crack-depths", "0,1"], "error: --crack-depths = 1 m is out of range"),
        (["sweep", "--param", "torque", "--from", "-5", "--to", "10", "--num", "2", "--out", "s"],
         "error: --from/--to of --param torque = -5 N·m is out of range"),
        (["stiffness", "--out", "k.csv", "--crack-gear", "gear", "--crack-depth", "1e-3"],
         "error: --crack-gear gear (or [crack].gear = 'gear' in --config): a cracked wheel"),
        (["sweep", "--param", "backlash", "--from", "0", "--to", "1e-5", "--num", "2", "--out",
          "s", "--plot", "/dev/null"], "error: --plot '/dev/null': must end in .png, .svg, .pdf"),
        (["simulate", "--out", "/dev/null"], "error: --out '/dev/null': must end in .npz"),
        (["config", "--out", "/dev/null"], "error: --out '/dev/null': must end in .toml, .json"),
    ],
)  # fmt: skip
def test_review_findings_are_refused_before_any_work(tmp_path, capsys, monkeypatch, argv, message):
    """A reviewer's findings on this session's change: depths too deep for the tooth named the
    library's Crack.depth; waterfall's depths and a typed --param name; a cracked wheel, which
    no stiffness table of one pinion revolution can hold; devices for figures, responses and
    configs (whose format is the suffix) passed the check and failed after the work."""
    if not Path("/dev/null").exists():
        pytest.skip("no /dev/null")
    monkeypatch.chdir(tmp_path)
    assert message in _one_line_error(capsys, main(argv))
    assert list(tmp_path.iterdir()) == []


def test_a_config_crack_made_invalid_by_a_flag_names_the_file_and_key(
    tmp_path, capsys, monkeypatch
):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "c.toml").write_text('[crack]\ndepth = 1e-3\ngear = "gear"\ntooth = 30\n')
    code = main(["stiffness", "--config", "c.toml", "--crack-gear", "pinion", "--out", "k.csv"])
    assert _one_line_error(capsys, code) == (
        "gearfault: error: config file 'c.toml' [crack].tooth = 30 is out of range; allowed "
        "[0, 20] for the pinion with 21 teeth (with --crack-gear)"
    )
    # config keeps crack flags without a depth: a template whose tooth a later depth cracks
    assert main(["config", "--out", "t.toml", "--crack-tooth", "3"]) == 0
    from gearfault.config import load_config

    crack = load_config(tmp_path / "t.toml").crack
    assert crack is not None and (crack.depth, crack.tooth) == (0.0, 3)


def test_diagnose_never_writes_over_its_input(tmp_path, capsys):
    rec = _recording(tmp_path / "rec.csv")
    before = rec.read_bytes()
    code = main(["diagnose", str(rec), "--model", str(MODEL), "--csv", str(rec)])
    assert "would overwrite the input itself" in _one_line_error(capsys, code)
    assert rec.read_bytes() == before


def test_a_model_written_under_an_upper_case_suffix_before_is_still_found(tmp_path):
    from gearfault.diagnosis.modelfile import model_paths

    (tmp_path / "m.JSON.json").write_text("{}")
    assert model_paths(tmp_path / "m.JSON") == (tmp_path / "m.JSON.json", tmp_path / "m.JSON.npz")
