"""``gearfault demo``: the main job end to end, as the sequence of commands a user would type.

Every stage runs a ``gearfault`` command (through :func:`gearfault.cli.main`, printed as
``$ gearfault …``) that writes into the results directory's layout
(:mod:`gearfault.report.layout`); the demo only adds what no command makes: the dataset
recipes it generates from, and a simulated accelerometer recording (with measurement noise)
written to CSV, which then goes through the measured-signal path exactly as a user's file
would.  The last stage builds the report.  Each stage's wall time goes into ``run.json``.

Stages: scenario → mesh stiffness (Fig. 5) → backlash bifurcation (healthy and cracked) →
four-panel responses → labelled training and held-out sets → the two classifiers trained →
evaluated on the held-out set (with the baselines) → a healthy and a cracked response
diagnosed → two recordings written and taken through the measured-signal path (revolutions,
TSA, indicators per window), with healthy reference recordings at other loads → a model
trained on the references (``gearfault train --recordings``) diagnoses the two recordings
(``gearfault diagnose RECORDING``) → the paper's scorecard (``gearfault reproduce --quick``; with
``--quick`` only the claims the demo's own results decide) → report.
"""

from __future__ import annotations

import dataclasses
import json
import math
import platform
import shlex
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from gearfault.fileio import atomic_path, atomic_write_text

__all__ = [
    "DemoError",
    "DemoResult",
    "DemoSettings",
    "StageResult",
    "recipe_text",
    "run_demo",
    "write_recording",
]

CRACK_DEPTH = 3.0e-3
"""Crack depth of the demo's cracked gear [m] (the paper's detailed figures use 3 mm)."""

RECORDING_CHANNEL = "a1"
"""Channel name of the simulated accelerometer (pinion bearing, y direction) [m/s²]."""

REFERENCE_TORQUES = (80.0, 90.0, 110.0, 120.0)
"""Input torques [N·m] of the healthy reference recordings the recording model is trained on:
around the default 100 N·m of the diagnosed recordings, which is itself left out, so the
healthy recording judged is at a load the model has not seen."""

RECORDING_MIN_WINDOWS = 5
"""Windows a reference recording must give: ``min_samples`` of the DBSCAN diagnoser, which
needs that many healthy training points per recording (one group each)."""


class DemoError(RuntimeError):
    """A stage of the demo failed; the message names the stage and the command."""


@dataclass(frozen=True)
class DemoSettings:
    """Sizes of the demo (``quick`` for tests: a few seconds per stage).

    Attributes
    ----------
    quick : bool
        Reduced sizes.
    workers : int
        Worker processes of the parallel stages.
    sweep_values : int
        Backlash values of the bifurcation sweep.
    sweep_transient_revolutions, sweep_record_revolutions : int
        Run length of every sweep point [pinion revolutions].
    response_revolutions : int
        Recorded revolutions of the four-panel responses.
    train_points, heldout_points : int
        Operating points of the training and held-out sets (Sobol': powers of 2); each has
        a healthy twin and one cracked run.
    dataset_transient_revolutions, dataset_record_revolutions : int
        Run length of every dataset run [pinion revolutions].
    recording_revolutions : int
        Length of the simulated recordings, the diagnosed ones and the healthy references
        [pinion revolutions]; at least :data:`RECORDING_MIN_WINDOWS` windows.
    recording_keep_every : int
        Every k-th integration step is a sample (128 steps per mesh period / k samples).
    recording_snr_db : float
        Measurement noise of the recordings [dB].
    window_revolutions : int
        Revolutions per feature window.
    full_scorecard : bool
        Run ``gearfault reproduce --quick`` (claims C1–C10 on reduced grids, about two
        minutes on 2 cores); otherwise only the claims the demo's own results decide
        (C1–C3 from the stiffness tables, C6 from the backlash sweep).
    seed : int
        Root seed of the sweep, the datasets and the recording noise.
    """

    quick: bool = False
    workers: int = 2
    sweep_values: int = 41
    sweep_transient_revolutions: int = 50
    sweep_record_revolutions: int = 20
    response_revolutions: int = 8
    train_points: int = 32
    heldout_points: int = 16
    dataset_transient_revolutions: int = 50
    dataset_record_revolutions: int = 20
    recording_revolutions: int = 40
    recording_keep_every: int = 4
    recording_snr_db: float = 30.0
    window_revolutions: int = 5
    full_scorecard: bool = True
    seed: int = 20240517

    @classmethod
    def for_mode(cls, quick: bool, workers: int = 2) -> DemoSettings:
        """The default sizes, or the reduced ones with ``quick``."""
        if not quick:
            return cls(workers=workers)
        return cls(
            quick=True,
            workers=workers,
            sweep_values=8,
            sweep_transient_revolutions=20,
            sweep_record_revolutions=10,
            response_revolutions=4,
            train_points=4,
            heldout_points=4,
            dataset_transient_revolutions=20,
            dataset_record_revolutions=10,
            recording_revolutions=5 * RECORDING_MIN_WINDOWS,
            full_scorecard=False,
        )

    def __post_init__(self) -> None:
        for name in (
            "workers", "sweep_values", "sweep_transient_revolutions", "sweep_record_revolutions",
            "response_revolutions", "train_points", "heldout_points",
            "dataset_transient_revolutions", "dataset_record_revolutions",
            "recording_revolutions", "recording_keep_every", "window_revolutions",
        ):  # fmt: skip
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ValueError(f"DemoSettings.{name} = {value!r}; allowed whole numbers >= 1")
        for name in ("train_points", "heldout_points"):
            value = getattr(self, name)
            if value & (value - 1):
                raise ValueError(
                    f"DemoSettings.{name} = {value}; a Sobol' design needs a power of 2"
                )
        if self.recording_revolutions < RECORDING_MIN_WINDOWS * self.window_revolutions:
            raise ValueError(
                f"DemoSettings.recording_revolutions = {self.recording_revolutions}; allowed "
                f">= {RECORDING_MIN_WINDOWS} windows of {self.window_revolutions} revolutions "
                "(a reference recording's windows are training points)"
            )
        if not math.isfinite(self.recording_snr_db):
            raise ValueError(
                f"DemoSettings.recording_snr_db = {self.recording_snr_db}; allowed finite dB"
            )


@dataclass(frozen=True)
class StageResult:
    """One stage of the demo.

    Attributes
    ----------
    name : str
        Stage name.
    seconds : float
        Wall time [s].
    commands : tuple of str
        The ``gearfault`` commands it ran (relative to the results directory).
    result : str
        One line: what it produced.
    """

    name: str
    seconds: float
    commands: tuple[str, ...]
    result: str

    def as_dict(self) -> dict[str, Any]:
        """Plain form (for ``run.json``)."""
        return {
            "name": self.name,
            "seconds": self.seconds,
            "commands": list(self.commands),
            "result": self.result,
        }


@dataclass(frozen=True)
class DemoResult:
    """What :func:`run_demo` made.

    Attributes
    ----------
    out : Path
        The results directory.
    report : Path
        The HTML report.
    stages : tuple of StageResult
        Every stage with its wall time.
    total_seconds : float
        Wall time of the whole demo [s].
    """

    out: Path
    report: Path
    stages: tuple[StageResult, ...]
    total_seconds: float = field(default=0.0)


# ---------------------------------------------------------------------------------------------
# inputs no command makes: recipes and a recording
# ---------------------------------------------------------------------------------------------
def recipe_text(
    name: str,
    *,
    points: int,
    seed: int,
    transient_revolutions: int,
    record_revolutions: int,
    description: str,
) -> str:
    """A dataset recipe (TOML) around the paper's 10 000 r/min operating point.

    Each of ``points`` Sobol' operating points gives a healthy twin and one cracked run with a
    depth among 0.5–4 mm; the box straddles the regular and chaotic regimes; the sensor is the
    pinion-bearing acceleration with 40–60 dB of noise.  Values SI (rad/s, N·m, m).
    """
    chunk = max(2, 2 * points // 4)
    return f"""# Dataset recipe written by `gearfault demo` (see gearfault.simulator.recipe).
name = "{name}"
description = "{description}"
seed = {int(seed)}

[design]
method = "sobol"
points = {int(points)}                 # operating points; each: healthy twin + one crack
cracks_per_point = 1
chunk_runs = {chunk}

[design.operating]
speed = {{ min = 950.0, max = 1100.0 }}              # rad/s (9 072 - 10 504 r/min)
input_torque = {{ min = 40.0, max = 120.0 }}         # N·m
backlash = {{ min = 0.0, max = 5.0e-5 }}             # m (half backlash b)
error_amplitude = {{ min = 5.0e-6, max = 4.0e-5 }}   # m
mesh_damping_ratio = {{ min = 0.03, max = 0.08 }}

[design.crack]
depth = [0.5e-3, 1.0e-3, 2.0e-3, 3.0e-3, 4.0e-3]   # m
angle = {math.radians(20.0)!r}                      # rad (20°)

[sensor]
quantity = "acceleration"
coordinate = "y1"
samples_per_mesh_period = 32
snr_db = {{ min = 40.0, max = 60.0 }}

[sections]
coordinates = ["y1", "v_y1"]

[integration]
steps_per_mesh_period = 128
transient_revolutions = {int(transient_revolutions)}
record_revolutions = {int(record_revolutions)}
"""


def write_recording(
    path: str | Path,
    *,
    crack_depth: float,
    revolutions: int,
    keep_every: int,
    snr_db: float,
    seed: int,
    scenario: Any = None,
) -> dict[str, float]:
    """Simulate the pinion-bearing acceleration and write it as a CSV recording.

    The run is :func:`gearfault.simulator.dynamics.simulate` of ``scenario`` (default: the
    built-in defaults) with the crack; the sensor signal is the exact acceleration of the
    pinion's y coordinate (:func:`gearfault.simulator.dataset.sensor_signal`); white Gaussian
    noise of ``snr_db`` (signal RMS / noise RMS in dB) is added with a seeded generator.  The
    file has a header ``time,a1`` and one row per sample (time [s], acceleration [m/s²]).

    Parameters
    ----------
    path : path
        CSV file to write (atomically).
    crack_depth : float
        Crack depth on pinion tooth 0 [m] (0: healthy).
    revolutions : int
        Recorded pinion revolutions (after the scenario's transient).
    keep_every : int
        Every k-th integration step is a sample.
    snr_db : float
        Signal-to-noise ratio of the added noise [dB].
    seed : int
        Seed of the noise.
    scenario : Scenario, optional
        Base scenario (default :class:`gearfault.params.Scenario()`).

    Returns
    -------
    dict
        ``sampling_rate`` [Hz], ``shaft_frequency`` [Hz], ``samples_per_revolution``,
        ``samples``, ``noise_std`` [m/s²].
    """
    from gearfault.params import Crack, Scenario
    from gearfault.simulator.dataset import sensor_signal
    from gearfault.simulator.dynamics import build_model, simulate
    from gearfault.simulator.dynamics.simulate import stiffness_for

    base = scenario if scenario is not None else Scenario()
    crack = Crack(depth=crack_depth) if crack_depth > 0 else None
    options = dataclasses.replace(
        base.integration, record_revolutions=int(revolutions), keep_every=int(keep_every)
    )
    table = stiffness_for(base.pair, crack, base.mesh)
    response = simulate(base.pair, base.operating, table, options)
    model = build_model(base.pair, base.operating, table)
    signal = sensor_signal("acceleration", "y1", response.time, response.state, model)
    rms = float(np.sqrt(np.mean((signal - signal.mean()) ** 2)))
    noise_std = rms / 10.0 ** (snr_db / 20.0)
    rng = np.random.default_rng(np.random.SeedSequence(seed))
    noisy = signal + rng.normal(0.0, noise_std, signal.size)
    data = np.column_stack((response.time - response.time[0], noisy))
    with atomic_path(path) as tmp:
        np.savetxt(
            tmp,
            data,
            delimiter=",",
            header=f"time,{RECORDING_CHANNEL}",
            comments="",
            fmt=("%.12g", "%.10g"),
        )
    fs = response.sampling_rate
    f_r = response.rotation_frequency
    return {
        "sampling_rate": float(fs),
        "shaft_frequency": float(f_r),
        "samples_per_revolution": float(fs / f_r),
        "samples": float(signal.size),
        "noise_std": noise_std,
    }


# ---------------------------------------------------------------------------------------------
# the stages
# ---------------------------------------------------------------------------------------------
class _Runner:
    def __init__(self, out: Path, settings: DemoSettings, log: Callable[[str], None]) -> None:
        self.out = out
        self.settings = settings
        self.log = log
        self.stages: list[StageResult] = []
        self.index = 0

    def path(self, rel: str) -> str:
        return str(self.out / rel)

    def command(self, argv: Sequence[str], stage: str) -> None:
        from gearfault.cli import main

        shown = " ".join(shlex.quote(a.replace(str(self.out) + "/", "RESULTS/")) for a in argv)
        self.log(f"$ gearfault {shown}")
        code = main(list(argv))
        if code != 0:
            raise DemoError(f"stage {stage!r}: `gearfault {shown}` exited with code {code}")

    def stage(self, name: str, total: int, body: Callable[[list[str]], str]) -> StageResult:
        self.index += 1
        self.log(f"\n[{self.index}/{total}] {name}")
        commands: list[str] = []
        start = time.perf_counter()
        result = body(commands)
        seconds = time.perf_counter() - start
        self.log(f"    {name}: {result} ({seconds:.1f} s)")
        stage = StageResult(name, seconds, tuple(commands), result)
        self.stages.append(stage)
        return stage

    def run(self, argv: Sequence[str], stage: str, commands: list[str]) -> None:
        commands.append(
            "gearfault " + " ".join(a.replace(str(self.out) + "/", "RESULTS/") for a in argv)
        )
        self.command(argv, stage)


def _single_threaded_libraries() -> Any:
    """One BLAS/OpenMP thread in this process while the demo runs.

    The parallel stages use worker processes; in this process, OpenBLAS threads spinning on
    a busy 2-core machine made the held-out evaluation with its baselines take 130-300 s
    instead of 3-4 s (measured at load ≈ 4).  threadpoolctl limits only libraries already
    loaded, so the ones the stages use (numpy's and scipy's OpenBLAS, scikit-learn's OpenMP)
    are loaded first.
    """
    import scipy.linalg
    import sklearn.cluster
    import sklearn.ensemble
    from threadpoolctl import threadpool_limits

    _ = (scipy.linalg, sklearn.cluster, sklearn.ensemble)  # loaded: that is all they are for
    return threadpool_limits(limits=1)


def run_demo(
    out: str | Path = "gearfault-demo",
    *,
    quick: bool = False,
    workers: int = 2,
    progress: bool = True,
    settings: DemoSettings | None = None,
    log: Callable[[str], None] = print,
) -> DemoResult:
    """Run the main job end to end into ``out`` and write the report.

    Parameters
    ----------
    out : path
        Results directory (created; existing results of the same names are replaced, a
        finished dataset of the same recipe is kept).  A directory that is not empty must hold
        an earlier demo of the same settings (its ``run.json``, written first).
    quick : bool
        Reduced sizes (:meth:`DemoSettings.for_mode`), for tests.
    workers : int
        Worker processes of the parallel stages (default 2).
    progress : bool
        Progress bars of the parallel stages.
    settings : DemoSettings, optional
        Overrides ``quick`` and ``workers``.
    log : callable
        Receives every line of progress (default ``print``); the last one names the report.

    Returns
    -------
    DemoResult
    """
    from gearfault import __version__
    from gearfault.report.report import build_report

    s = settings or DemoSettings.for_mode(quick, workers)
    root = Path(out).resolve()
    previous = root / "run.json"
    if previous.is_file():  # never mix the results of two demo settings in one directory
        try:
            before = json.loads(previous.read_text(encoding="utf-8")).get("settings")
        except (OSError, ValueError):
            before = None
        now = {k: v for k, v in dataclasses.asdict(s).items() if k != "workers"}
        changed = sorted(k for k in now if before is not None and before.get(k) != now[k])
        if changed:  # (the worker count does not change any result); an output refusal: exit 2
            raise ValueError(
                f"{root} holds the results of a demo with other settings ({', '.join(changed)}); "
                "choose another --out or remove that directory"
            )
    if root.is_dir() and not previous.is_file() and any(root.iterdir()):
        raise ValueError(
            f"{root} is not empty and holds no earlier demo (no run.json): the demo would mix "
            "its files with others; choose a new or empty --out"
        )
    root.mkdir(parents=True, exist_ok=True)
    if not previous.is_file():  # marks the directory as a demo's from the start (a rerun of an
        # interrupted demo with the same settings carries on in it; run.json is completed last)
        atomic_write_text(
            previous, json.dumps({"settings": dataclasses.asdict(s), "stages": []}, indent=1)
        )
    r = _Runner(root, s, log)
    started = time.perf_counter()
    execution = ["--workers", str(s.workers)] + ([] if progress else ["--no-progress"])
    scenario = r.path("scenario.toml")
    total = 9
    log(
        f"gearfault {__version__} demo ({'quick' if s.quick else 'full'}) into {root} "
        f"with {s.workers} workers"
    )

    def scenario_stage(cmds: list[str]) -> str:
        r.run(["config", "--out", scenario], "scenario", cmds)
        return "scenario.toml (the built-in defaults, SI)"

    def stiffness_stage(cmds: list[str]) -> str:
        r.run(
            ["stiffness", "--config", scenario, "--out", r.path("stiffness/healthy.csv"),
             "--figure5", r.path("stiffness/fig5.png")],
            "stiffness", cmds,
        )  # fmt: skip
        r.run(
            ["stiffness", "--config", scenario, "--crack-depth", repr(CRACK_DEPTH),
             "--crack-angle", "20", "--out", r.path("stiffness/cracked_q3mm.csv")],
            "stiffness", cmds,
        )  # fmt: skip
        return "healthy and 3 mm tables, Fig. 5"

    def sweep_stage(cmds: list[str]) -> str:
        from gearfault import assumptions as A

        low, high = A.SWEEP_BACKLASH_RANGE.value
        r.run(
            ["sweep", "--config", scenario, "--param", "backlash", "--from", repr(low),
             "--to", repr(high), "--num", str(s.sweep_values),
             "--crack-depths", f"0,{CRACK_DEPTH!r}", "--auto-evidence",
             "--transient-revolutions", str(s.sweep_transient_revolutions),
             "--record-revolutions", str(s.sweep_record_revolutions),
             "--seed", str(s.seed), *execution, "--out", r.path("sweeps/backlash")],
            "bifurcation", cmds,
        )  # fmt: skip
        return f"{s.sweep_values} backlash values × (healthy, q = 3 mm)"

    def response_stage(cmds: list[str]) -> str:
        for name, depth in (("healthy", 0.0), ("cracked_q3mm", CRACK_DEPTH)):
            r.run(
                ["simulate", "--config", scenario, "--crack-depth", repr(depth),
                 "--record-revolutions", str(s.response_revolutions),
                 "--out", r.path(f"responses/{name}.npz")],
                "responses", cmds,
            )  # fmt: skip
        return "healthy and cracked responses at the default operating point"

    def dataset_stage(cmds: list[str]) -> str:
        recipes = {
            "train": (s.train_points, s.seed, "demo training set"),
            "heldout": (s.heldout_points, s.seed + 1, "demo held-out set (new points and seed)"),
        }
        for name, (points, seed, text) in recipes.items():
            recipe = r.out / "recipes" / f"{name}.toml"
            atomic_write_text(
                recipe,
                recipe_text(
                    f"demo-{name}",
                    points=points,
                    seed=seed,
                    transient_revolutions=s.dataset_transient_revolutions,
                    record_revolutions=s.dataset_record_revolutions,
                    description=text,
                ),
            )
            argv = ["dataset", "generate", "--recipe", str(recipe),
                    "--out", r.path(f"datasets/{name}"), "--workers", str(s.workers)]  # fmt: skip
            if not progress:
                argv.append("--quiet")
            r.run(argv, "datasets", cmds)
        return f"{2 * s.train_points} training and {2 * s.heldout_points} held-out runs"

    def train_stage(cmds: list[str]) -> str:
        for method in ("dbscan", "hdbscan"):
            r.run(
                ["train", "--data", r.path("datasets/train"), "--method", method,
                 "--heldout", r.path("datasets/heldout"), "--out", r.path(f"models/{method}")],
                "classifiers", cmds,
            )  # fmt: skip
        return "DBSCAN- and HDBSCAN-based diagnosers on the training set's mesh sections"

    def evaluate_stage(cmds: list[str]) -> str:
        for method in ("dbscan", "hdbscan"):
            argv = ["evaluate", "--model", r.path(f"models/{method}.json"),
                    "--data", r.path("datasets/heldout"),
                    "--json", r.path(f"evaluation/{method}.json")]  # fmt: skip
            if method == "dbscan":  # the baselines once, on the same split
                argv += ["--baselines", "--train-data", r.path("datasets/train")]
            r.run(argv, "evaluation", cmds)
        return (
            "both models (and k-means, sideband threshold, gradient boosting) on the held-out set"
        )

    def diagnose_stage(cmds: list[str]) -> str:
        for name in ("healthy", "cracked_q3mm"):
            r.run(
                ["diagnose", r.path(f"responses/{name}.npz"),
                 "--model", r.path("models/dbscan.json"),
                 "--json", r.path(f"diagnosis/{name}_response.json"),
                 "--plot", r.path(f"diagnosis/{name}_response.png")],
                "diagnosis", cmds,
            )  # fmt: skip
        return "the healthy and the cracked response's mesh sections"

    speed: dict[str, str] = {}  # --rpm/--fs of the recordings (written by measured_stage)

    def record(name: str, depth: float, seed: int, torque: float | None = None) -> Path:
        from gearfault.params import Operating, Scenario

        rec = r.out / "recordings" / f"{name}.csv"
        at = Scenario() if torque is None else Scenario(operating=Operating(input_torque=torque))
        info = write_recording(
            rec,
            crack_depth=depth,
            revolutions=s.recording_revolutions,
            keep_every=s.recording_keep_every,
            snr_db=s.recording_snr_db,
            seed=seed,
            scenario=at,
        )
        log(
            f"    wrote {rec.relative_to(r.out)}: {int(info['samples'])} samples at "
            f"{info['sampling_rate']:.6g} Hz, {info['samples_per_revolution']:.6g} samples "
            f"per revolution, input torque {at.operating.input_torque:g} N·m, "
            f"SNR {s.recording_snr_db:g} dB"
        )
        speed.update(
            rpm=f"{info['shaft_frequency'] * 60.0:.10g}", fs=f"{info['sampling_rate']:.10g}"
        )
        return rec

    def measured_stage(cmds: list[str]) -> str:
        for name, depth, seed in (
            ("healthy", 0.0, s.seed + 10),
            ("cracked_q3mm", CRACK_DEPTH, s.seed + 11),
        ):
            rec = record(name, depth, seed)
            # the shaft speed is known (a speed reading or the drive's setpoint): the simulated
            # accelerometer's once-per-revolution content is < 2 % of its power, too weak for
            # --estimate-period, which then stops at a multiple of the mesh period
            r.run(
                ["features", str(rec), "--rpm", speed["rpm"], "--fs", speed["fs"],
                 "--teeth", "21", "--channels", RECORDING_CHANNEL,
                 "--window-revs", str(s.window_revolutions),
                 "--out", r.path(f"features/{name}.csv")],
                "measured", cmds,
            )  # fmt: skip
        for k, torque in enumerate(REFERENCE_TORQUES):
            record(f"reference_healthy_{torque:.0f}Nm", 0.0, s.seed + 20 + k, torque)
        return (
            "recordings healthy and cracked_q3mm → revolutions, TSA, indicators per window; "
            f"{len(REFERENCE_TORQUES)} healthy reference recordings "
            f"({', '.join(f'{t:g}' for t in REFERENCE_TORQUES)} N·m)"
        )

    def recording_diagnosis_stage(cmds: list[str]) -> str:
        references = [
            r.path(f"recordings/reference_healthy_{t:.0f}Nm.csv") for t in REFERENCE_TORQUES
        ]
        model = r.path("models/recordings_dbscan")
        r.run(
            ["train", "--recordings", *references, "--method", "dbscan",
             "--teeth", "21", "--sideband-spacing", "1", "--channels", RECORDING_CHANNEL,
             "--window-revs", str(s.window_revolutions),
             "--rpm", speed["rpm"], "--fs", speed["fs"], "--out", model],
            "recording diagnosis", cmds,
        )  # fmt: skip
        verdicts = []
        for name in ("healthy", "cracked_q3mm"):
            out = r.path(f"diagnosis/{name}_recording.json")
            r.run(
                ["diagnose", r.path(f"recordings/{name}.csv"), "--model", model + ".json",
                 "--json", out],
                "recording diagnosis", cmds,
            )  # fmt: skip
            block = json.loads(Path(out).read_text(encoding="utf-8"))["recording"]
            verdicts.append(
                f"{name} → {block['verdict']} "
                f"({block['fault_windows']}/{block['windows']} fault windows)"
            )
        return "; ".join(verdicts)

    def scorecard_stage(cmds: list[str]) -> str:
        if not s.full_scorecard:  # the claims the demo's own results decide, in seconds
            from gearfault.report.scorecard import demo_scorecard

            card = demo_scorecard(r.out)
            counts = ", ".join(f"{v} {k}" for k, v in card.counts.items())
            return (
                f"claims {', '.join(c.id for c in card.claims)} from the demo's results: {counts}"
            )
        r.run(["reproduce", "--quick", *execution, "--out", r.path("reproduce")], "scorecard", cmds)
        data = json.loads((r.out / "reproduce" / "scorecard.json").read_text(encoding="utf-8"))
        counts = ", ".join(f"{v} {k}" for k, v in data.get("counts", {}).items())
        return f"claims C1-C10 on the reduced grids: {counts}"

    plan: list[tuple[str, Callable[[list[str]], str]]] = [
        ("scenario", scenario_stage),
        ("mesh stiffness", stiffness_stage),
        ("backlash bifurcation (healthy and cracked)", sweep_stage),
        ("four-panel responses", response_stage),
        ("labelled datasets (training, held-out)", dataset_stage),
        ("classifiers (DBSCAN, HDBSCAN)", train_stage),
        ("held-out evaluation", evaluate_stage),
        ("diagnosis of a healthy and a cracked simulated signal", diagnose_stage),
        ("measured-signal path (simulated recordings)", measured_stage),
        ("diagnosis of the recordings (model of healthy references)", recording_diagnosis_stage),
        ("the paper's scorecard", scorecard_stage),
    ]
    total = len(plan) + 1
    with _single_threaded_libraries():
        for name, body in plan:
            r.stage(name, total, body)

    run_info = {
        "command": "gearfault demo" + (" --quick" if s.quick else ""),
        "gearfault_version": __version__,
        "python": sys.version.split()[0],
        "platform": platform.platform(),
        "created": time.strftime("%Y-%m-%d %H:%M:%S %Z"),
        "workers": s.workers,
        "settings": dataclasses.asdict(s),
        "stages": [st.as_dict() for st in r.stages],
        "total_seconds": time.perf_counter() - started,
    }
    try:
        from gearfault.config import load_config, scenario_to_dict

        run_info["scenario"] = scenario_to_dict(load_config(scenario))
    except (OSError, ValueError):
        pass
    atomic_write_text(r.out / "run.json", json.dumps(run_info, indent=1, allow_nan=True))

    def report_stage(cmds: list[str]) -> str:
        result = build_report(r.out)
        cmds.append("gearfault report RESULTS")
        return f"{result.figures} figures, {len(result.computed)}/{len(result.sections)} sections"

    r.stage("report", total, report_stage)
    elapsed = time.perf_counter() - started
    run_info["stages"] = [st.as_dict() for st in r.stages]
    run_info["total_seconds"] = elapsed
    atomic_write_text(r.out / "run.json", json.dumps(run_info, indent=1, allow_nan=True))
    report = r.out / "report.html"
    log(f"\ndemo finished in {elapsed:.1f} s")
    log(f"report: {report}")
    return DemoResult(root, report, tuple(r.stages), elapsed)
