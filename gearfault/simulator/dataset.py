"""Labelled synthetic datasets on disk: generate (in parallel, resumable), verify, load.

A recipe (:mod:`gearfault.simulator.recipe`) gives the plan: operating points, each with its
healthy twin and its cracked runs.  Every run is integrated and classified by
:func:`gearfault.simulator.analysis.analyse_run`; its sections are labelled against its twin
(:mod:`gearfault.simulator.labels`); it keeps its parameters, motion state and evidence, both
Poincaré sections, the amplitude spectrum of the sensor signal up to ≥ 4 f_m, a down-sampled
series and condition-indicator features.

Layout (``docs/contracts.md``)::

    DIR/manifest.json              schema, versions, recipe, seed, thresholds, sha256 per file
    DIR/runs/part-00000.parquet    one row per run
    DIR/points/part-00000.parquet  one row per section point
    DIR/arrays/part-00000.npz      spectra and series of the chunk's runs

**Chunks.**  A chunk holds whole groups (a twin and its cracked runs), so it can be computed
alone; it is one task of :func:`gearfault.parallel.run_tasks`.  The worker writes the chunk's
three parts, each atomically (temporary file, fsync, rename), then a small record
``DIR/.progress/chunk-00000.json`` with their checksums: a chunk is finished exactly when its
record exists and its parts match it.  A generator killed at any moment and started again
keeps the finished chunks and computes the others; the manifest is written last and the
``.progress`` directory removed.  With the dask backend the workers write the parts, so the
output directory must be on a file system the workers share.

**Determinism.**  Everything in a chunk depends on the recipe only: run ``i`` seeds its
analysis with ``SeedSequence(seed, spawn_key=(i, 0))`` and its noise with
``SeedSequence(seed, spawn_key=(i, 1))``; the parts are written with fixed metadata (the npz
members carry a fixed timestamp), so the same recipe gives byte-identical files whatever the
backend and the number of workers.
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import json
import math
import os
import shutil
import time
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
from numpy.typing import NDArray

from gearfault import __version__
from gearfault.features.indicators import INDICATOR_NAMES
from gearfault.fileio import atomic_path, atomic_write_text, sha256_file, write_npz
from gearfault.params import PARAMETER_UNITS, Crack, GearPair, MeshOptions
from gearfault.simulator.labels import PointLabels, is_chaotic, label_points, run_label
from gearfault.simulator.recipe import (
    NOISE_DIMENSION,
    OPERATING_DIMENSIONS,
    PLAN_SCHEME,
    Recipe,
    RunSpec,
    load_recipe,
    recipe_from_dict,
)

if TYPE_CHECKING:  # pandas is imported lazily
    import pandas as pd

__all__ = [
    "FEATURE_NAMES",
    "FORMAT",
    "POINT_COLUMNS",
    "RUN_COLUMNS",
    "SCHEMA_VERSION",
    "ChunkTask",
    "Dataset",
    "DatasetCorrupted",
    "DatasetGenerationError",
    "GenerationReport",
    "RunProducts",
    "compute_chunk",
    "dataset_summary",
    "generate_dataset",
    "load_dataset",
    "numerics_platform",
    "sensor_signal",
    "simulate_run",
    "verify_dataset",
]

FORMAT = "gearfault.dataset"
SCHEMA_VERSION = 1
MANIFEST = "manifest.json"
PROGRESS = ".progress"
PARTS = ("runs", "points", "arrays")

FloatArray = NDArray[np.float64]

_LINE_NAMES = tuple(f"line_n{n}_m{m:+d}" for n in (1, 2, 3) for m in range(-3, 4))
FEATURE_NAMES: tuple[str, ...] = (
    *INDICATOR_NAMES,
    *_LINE_NAMES,
    "raw_rms",
    "raw_kurtosis",
    "raw_crest_factor",
    "synchronous_fraction",
)
"""Condition indicators of the sensor signal (``gearfault.features.window_features`` over the
whole record), stored as ``f_<name>`` columns."""

_RUN_FIELDS: tuple[tuple[str, str], ...] = (
    ("run_id", "int64"),
    ("chunk", "int32"),
    ("group", "int32"),
    ("twin_run_id", "int64"),
    ("cracked", "bool"),
    ("crack_depth", "float64"),
    ("crack_angle", "float64"),
    ("crack_tooth", "int32"),
    *((name, "float64") for name in OPERATING_DIMENSIONS),
    (NOISE_DIMENSION, "float64"),
    ("rotation_frequency", "float64"),
    ("mesh_frequency", "float64"),
    ("status", "string"),
    ("failure", "string"),
    ("state", "string"),
    ("detail", "string"),
    ("period", "int32"),
    ("revolution_period", "int32"),
    ("lyapunov", "float64"),
    ("lyapunov_std", "float64"),
    ("lyapunov_per_mesh_period", "float64"),
    ("k01", "float64"),
    ("decided_by", "string"),
    ("agreement", "bool"),
    ("mesh_residual", "float64"),
    ("revolution_residual", "float64"),
    ("evidence", "string"),
    ("transient_revolutions_run", "int32"),
    ("steady_state_reached", "bool"),
    ("record_start_time", "float64"),
    ("chaotic", "bool"),
    ("twin_spread", "float64"),
    ("fault_threshold", "float64"),
    ("n_points", "int32"),
    ("n_fault_points", "int32"),
    ("fault_fraction", "float64"),
    ("run_label", "string"),
    ("sensor_rms", "float64"),
    ("noise_std", "float64"),
    *((f"f_{name}", "float64") for name in FEATURE_NAMES),
)
RUN_COLUMNS: tuple[str, ...] = tuple(name for name, _ in _RUN_FIELDS)
"""Columns of the ``runs`` table, in order (types in docs/contracts.md)."""

_POINT_FIELDS: tuple[tuple[str, str], ...] = (
    ("run_id", "int64"),
    ("section", "string"),
    ("strobe", "int32"),
    ("tooth", "int16"),
    ("x0", "float64"),
    ("x1", "float64"),
    ("label", "string"),
    ("twin_distance", "float32"),
)
POINT_COLUMNS: tuple[str, ...] = tuple(name for name, _ in _POINT_FIELDS)
"""Columns of the ``points`` table, in order."""


class DatasetCorrupted(ValueError):
    """A dataset file is missing, truncated or does not match its checksum.

    Attributes
    ----------
    problems : list of str
        One line per bad file, naming it.
    """

    def __init__(self, path: Path, problems: Sequence[str]) -> None:
        self.path = path
        self.problems = list(problems)
        shown = "; ".join(self.problems[:5])
        more = f" (and {len(self.problems) - 5} more)" if len(self.problems) > 5 else ""
        super().__init__(f"dataset {str(path)!r} is damaged: {shown}{more}")


class DatasetGenerationError(RuntimeError):
    """Some chunks could not be computed (the finished ones are kept; run again to resume)."""


# ---------------------------------------------------------------------------------------------
# one run
# ---------------------------------------------------------------------------------------------
@functools.lru_cache(maxsize=64)
def _stiffness(pair: GearPair, crack: Crack | None, mesh: MeshOptions) -> Any:
    """The potential-energy stiffness table, cached per worker (the twin's is shared)."""
    from gearfault.simulator.mesh.stiffness import mesh_stiffness

    return mesh_stiffness(pair, crack, mesh)


def run_seed(seed: int, run_id: int, stream: int) -> np.random.SeedSequence:
    """Seed of run ``run_id``'s stream (0: analysis, 1: noise), independent of scheduling."""
    return np.random.SeedSequence(seed, spawn_key=(int(run_id), int(stream)))


def sensor_signal(
    quantity: str,
    coordinate: str,
    series_time: FloatArray,
    series_state: FloatArray,
    model: Any,
) -> FloatArray:
    """The sensor's signal from a run's stored states.

    Parameters
    ----------
    quantity : {"displacement", "velocity", "acceleration"}
        What is measured.
    coordinate : str
        The DOF (``"y1"``, ``"z1"``, ``"y2"``, ``"z2"``, ``"x"``).
    series_time : ndarray, shape (n,)
        Sample instants [s].
    series_state : ndarray, shape (n, 10)
        States [m, m/s].
    model : DynamicModel
        The run's model: the acceleration is M⁻¹(f_ext − K_b q − C_b q̇ − p F) with the mesh
        force F of the state (exact, no differentiation).

    Returns
    -------
    ndarray, shape (n,)
        [m], [m/s] or [m/s²].
    """
    from gearfault.simulator.dynamics.model import DOF_NAMES, N_DOF

    dof = DOF_NAMES.index(coordinate)
    if quantity == "displacement":
        return np.array(series_state[:, dof], dtype=np.float64)
    if quantity == "velocity":
        return np.array(series_state[:, N_DOF + dof], dtype=np.float64)
    if quantity != "acceleration":
        raise ValueError(
            f"quantity = {quantity!r} is not allowed; choose displacement, velocity or acceleration"
        )
    q, v = series_state[:, :N_DOF], series_state[:, N_DOF:]
    force = np.asarray(model.mesh_force(series_state, series_time), dtype=np.float64)
    rhs = (
        model.external_force()[None, :]
        - q @ model.bearing_stiffness_matrix().T
        - v @ model.bearing_damping_matrix().T
        - force[:, None] * model.projection()[None, :]
    )
    mass = model.mass_matrix()
    if np.count_nonzero(mass - np.diag(np.diag(mass))):
        acc = np.linalg.solve(mass, rhs.T).T
    else:  # the reduced model's mass matrix is diagonal
        acc = rhs / np.diag(mass)[None, :]
    return np.array(acc[:, dof], dtype=np.float64)


def _ac_rms(x: FloatArray) -> float:
    return float(np.sqrt(np.mean((x - x.mean()) ** 2))) if x.size else 0.0


def _noise_std(signal: FloatArray, snr_db: float) -> float:
    """Noise standard deviation for an SNR [dB] relative to the signal's AC RMS."""
    if math.isinf(snr_db):
        return 0.0
    return _ac_rms(signal) / 10.0 ** (snr_db / 20.0)


def _fourier_resample(x: FloatArray, n_out: int) -> FloatArray:
    """Band-limited resampling of a periodic segment to ``n_out`` samples (ideal low-pass)."""
    from scipy.signal import resample

    return np.asarray(resample(x, n_out), dtype=np.float64)


@dataclass(frozen=True, eq=False)
class RunProducts:
    """What one run yields before labelling (in a worker).

    Attributes
    ----------
    spec : RunSpec
        The run.
    row : dict
        Its scalar columns so far (parameters, motion state, evidence, features).
    ok : bool
        False when the run failed (``row["failure"]`` says why).
    mesh_clean, revolution_clean : ndarray, shape (n, 2)
        Noise-free section points [section units].
    mesh_measured, revolution_measured : ndarray, shape (n, 2)
        The stored section points [section units] (with the measurement noise when the recipe
        asks for it).
    mesh_strobe, revolution_strobe : ndarray of int
        Strobe indices in time order.
    scale : ndarray, shape (2,)
        Extent of the run's trajectory in the section coordinates [section units].
    spectrum : ndarray, shape (n_bins,)
        Amplitude spectrum of the sensor signal [sensor unit].
    series : ndarray, shape (n_series,)
        Down-sampled sensor signal [sensor unit].
    """

    spec: RunSpec
    row: dict[str, Any]
    ok: bool
    mesh_clean: FloatArray = field(default_factory=lambda: np.zeros((0, 2)))
    revolution_clean: FloatArray = field(default_factory=lambda: np.zeros((0, 2)))
    mesh_measured: FloatArray = field(default_factory=lambda: np.zeros((0, 2)))
    revolution_measured: FloatArray = field(default_factory=lambda: np.zeros((0, 2)))
    mesh_strobe: NDArray[np.int64] = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    revolution_strobe: NDArray[np.int64] = field(
        default_factory=lambda: np.zeros(0, dtype=np.int64)
    )
    scale: FloatArray = field(default_factory=lambda: np.ones(2))
    spectrum: FloatArray = field(default_factory=lambda: np.zeros(0))
    series: FloatArray = field(default_factory=lambda: np.zeros(0))


def spectrum_orders(recipe: Recipe) -> FloatArray:
    """Order axis of the stored spectra (multiples of the pinion rotation frequency)."""
    n_rev = recipe.record.spectrum_revolutions
    z1 = recipe.pair.pinion.teeth
    top = recipe.record.spectrum_max_mesh_harmonic * z1
    n_bins = math.floor(top * n_rev + 1e-9) + 1
    return np.arange(n_bins, dtype=np.float64) / n_rev


def series_revolutions_axis(recipe: Recipe) -> FloatArray:
    """Revolutions since the start of the record of the stored series' samples [revolutions]."""
    per_rev = recipe.record.series_samples_per_mesh_period * recipe.pair.pinion.teeth
    n = recipe.record.series_revolutions * per_rev
    start = recipe.integration.record_revolutions - recipe.record.series_revolutions
    return start + np.arange(n, dtype=np.float64) / per_rev


def _base_row(spec: RunSpec) -> dict[str, Any]:
    op = spec.operating
    row: dict[str, Any] = {name: None for name in RUN_COLUMNS}
    row.update(
        run_id=spec.run_id,
        chunk=spec.chunk,
        group=spec.group,
        twin_run_id=spec.twin_run_id,
        cracked=spec.cracked,
        crack_depth=0.0 if spec.crack is None else spec.crack.depth,
        crack_angle=math.nan if spec.crack is None else spec.crack.angle,
        crack_tooth=-1 if spec.crack is None else spec.crack.tooth,
        noise_snr_db=spec.noise_snr_db,
        rotation_frequency=op.speed / (2.0 * math.pi),
        status="ok",
        failure="",
    )
    for name in OPERATING_DIMENSIONS:
        row[name] = getattr(op, name)
    return row


def _features(signal: FloatArray, fs: float, f_r: float, teeth: int, revs: int) -> dict[str, float]:
    from gearfault.features import RevolutionSource, window_features

    rows = window_features(
        signal,
        RevolutionSource("speed", shaft_frequency=f_r, start=0.0),
        teeth=teeth,
        fs=fs,
        window_revolutions=revs,
        channels=["s"],
    )
    if len(rows) != 1:
        raise ValueError(
            f"feature window: expected one window of {revs} revolutions, got {len(rows)}"
        )
    out = {f"f_{name}": float(rows[0][f"s.{name}"]) for name in FEATURE_NAMES}
    extra = sorted(k for k in rows[0] if k.startswith("s.") and k[2:] not in FEATURE_NAMES)
    if extra:
        raise ValueError(f"gearfault.features returned indicators {extra} not in FEATURE_NAMES")
    return out


def simulate_run(recipe: Recipe, spec: RunSpec) -> RunProducts:
    """Integrate, classify and measure one run (no labels yet: they need the twin).

    A run that fails (divergence or any error inside) comes back with ``ok=False`` and the
    reason in ``row["failure"]``; it never raises.
    """
    row = _base_row(spec)
    try:
        return _simulate_run(recipe, spec, row)
    except Exception as exc:  # a failed run is recorded, the set goes on
        row.update(status="failed", failure=f"{type(exc).__name__}: {' '.join(str(exc).split())}")
        return RunProducts(spec, row, False)


def _simulate_run(recipe: Recipe, spec: RunSpec, row: dict[str, Any]) -> RunProducts:
    from gearfault.simulator.analysis import analyse_run
    from gearfault.simulator.dynamics.model import STATE_NAMES, build_model

    pair, options = recipe.pair, recipe.integration
    table = _stiffness(pair, spec.crack, recipe.mesh)
    stride = options.steps_per_mesh_period // recipe.sensor.samples_per_mesh_period
    a = analyse_run(
        pair,
        spec.operating,
        table,
        options,
        lyapunov=recipe.analysis.lyapunov,  # type: ignore[arg-type]
        zero_one=recipe.analysis.zero_one,  # type: ignore[arg-type]
        seed=run_seed(recipe.seed, spec.run_id, 0),
        crack=spec.crack,
        series_every=stride,
        rel_tol=recipe.analysis.rel_tol,
        max_period=recipe.analysis.max_period,
        lyapunov_extension=recipe.analysis.lyapunov_extension,
        # the exponent is judged (and extended) by the labels' chaos criterion
        lyapunov_threshold=recipe.labels.lyapunov_threshold,
        n_sigma=recipe.labels.lyapunov_sigma,
    )
    z1 = pair.pinion.teeth
    f_r = spec.operating.speed / (2.0 * math.pi)
    per_rev = recipe.sensor.samples_per_mesh_period * z1
    n_expected = options.record_revolutions * per_rev
    if a.series_state.shape[0] != n_expected:
        raise ValueError(
            f"analysis returned {a.series_state.shape[0]} series samples, expected {n_expected}"
        )
    record_start = float(a.revolution_strobe_time[0]) if a.revolution_strobe_time.size else 0.0
    model = build_model(pair, spec.operating, table)
    signal = sensor_signal(
        recipe.sensor.quantity, recipe.sensor.coordinate, a.series_time, a.series_state, model
    )
    coords = [STATE_NAMES.index(name) for name in recipe.sections]

    # measurement noise: one generator per run, drawn in a fixed order
    rng = np.random.default_rng(run_seed(recipe.seed, spec.run_id, 1))
    snr = spec.noise_snr_db
    noise_std = _noise_std(signal, snr)
    measured = signal + noise_std * rng.standard_normal(signal.size) if noise_std else signal
    mesh_clean = np.ascontiguousarray(a.mesh_strobe_state[:, coords])
    rev_clean = np.ascontiguousarray(a.revolution_strobe_state[:, coords])
    mesh_measured, rev_measured = mesh_clean, rev_clean
    n_mesh = mesh_clean.shape[0]
    mesh_strobe = np.arange(n_mesh, dtype=np.int64)
    rev_strobe = np.arange(rev_clean.shape[0], dtype=np.int64)
    if recipe.sensor.noisy_sections and not math.isinf(snr):
        stds = np.array([_noise_std(a.series_state[:, c], snr) for c in coords])
        mesh_noise = rng.standard_normal((n_mesh, 2)) * stds
        # a revolution strobe is the mesh strobe z1·k: one measurement, one noise value
        at = z1 * rev_strobe
        if at.size and (
            at[-1] >= n_mesh
            or not np.allclose(a.mesh_strobe_time[at], a.revolution_strobe_time, rtol=0, atol=1e-12)
        ):
            raise ValueError("revolution strobes are not every z1-th mesh strobe")
        mesh_measured = mesh_clean + mesh_noise
        rev_measured = rev_clean + mesh_noise[at]

    # spectrum (orders) over the last revolutions, and a down-sampled series
    n_spec = recipe.record.spectrum_revolutions * per_rev
    from gearfault.features import amplitude_spectrum

    spec_full = amplitude_spectrum(
        measured[-n_spec:], float(per_rev), window=recipe.record.spectrum_window
    )
    orders = spectrum_orders(recipe)
    spectrum = np.asarray(spec_full.values[: orders.size], dtype=np.float64)
    n_series_in = recipe.record.series_revolutions * per_rev
    n_series_out = recipe.record.series_revolutions * (
        recipe.record.series_samples_per_mesh_period * z1
    )
    series = _fourier_resample(measured[-n_series_in:], n_series_out)

    row.update(
        state=a.state,
        detail=a.detail,
        period=0 if a.mesh_period is None else int(a.mesh_period),
        revolution_period=0 if a.revolution_period is None else int(a.revolution_period),
        lyapunov=a.lyapunov,
        lyapunov_std=a.lyapunov_std,
        lyapunov_per_mesh_period=a.lyapunov_per_mesh_period,
        k01=a.k01,
        decided_by=a.decided_by,
        agreement=a.agreement,
        mesh_residual=a.mesh_residual,
        revolution_residual=a.revolution_residual,
        transient_revolutions_run=a.transient_revolutions_run,
        steady_state_reached=a.steady_state_reached,
        evidence=" | ".join(a.evidence),
        record_start_time=record_start,
        mesh_frequency=a.mesh_frequency,
        sensor_rms=_ac_rms(signal),
        noise_std=noise_std,
    )
    if recipe.record.features:
        fs = per_rev * f_r
        row.update(_features(measured, fs, f_r, z1, options.record_revolutions))
    scale = np.asarray(a.scale, dtype=np.float64)[coords]
    return RunProducts(
        spec,
        {k: row[k] for k in RUN_COLUMNS},
        True,
        mesh_clean,
        rev_clean,
        mesh_measured,
        rev_measured,
        mesh_strobe,
        rev_strobe,
        scale,
        spectrum,
        series,
    )


# ---------------------------------------------------------------------------------------------
# one group: the twin labels its cracked runs
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class LabelledRun:
    """A run with its labels: the runs row and its points columns."""

    row: dict[str, Any]
    points: dict[str, np.ndarray]
    spectrum: FloatArray
    series: FloatArray


def _label_run(recipe: Recipe, run: RunProducts, twin: RunProducts) -> LabelledRun:
    row = dict(run.row)
    thr = recipe.labels
    if run.ok and not twin.ok:
        row.update(
            status="failed",
            failure=f"healthy twin {twin.spec.run_id} failed: {twin.row['failure']}",
        )
    if row["status"] != "ok":
        row.update(chaotic=None, run_label="", n_points=0, n_fault_points=0)
        return LabelledRun(row, _empty_points(), np.array([]), np.array([]))
    mesh_period = 1.0 / float(row["mesh_frequency"])
    chaotic = is_chaotic(
        row["period"] > 0 or row["revolution_period"] > 0,
        float(row["lyapunov"]) * mesh_period,
        float(row["lyapunov_std"]) * mesh_period,
        float(row["k01"]),
        thr,
    )
    twin_points = twin.mesh_clean
    mesh_labels = label_points(run.mesh_clean, twin_points, twin.scale, chaotic, thr)
    rev_labels = label_points(run.revolution_clean, twin_points, twin.scale, chaotic, thr)
    labels = np.concatenate([mesh_labels.labels, rev_labels.labels])
    n_fault = int(np.count_nonzero(labels == "fault"))
    fraction = n_fault / labels.size if labels.size else 0.0
    row.update(
        chaotic=chaotic,
        twin_spread=mesh_labels.spread,
        fault_threshold=mesh_labels.threshold,
        n_points=int(labels.size),
        n_fault_points=n_fault,
        fault_fraction=fraction,
        run_label=run_label(chaotic, fraction, thr),
    )
    z1 = recipe.pair.pinion.teeth
    points = _points_columns(run, mesh_labels, rev_labels, z1)
    return LabelledRun(row, points, run.spectrum, run.series)


def _empty_points() -> dict[str, np.ndarray]:
    return {
        "run_id": np.zeros(0, np.int64),
        "section": np.zeros(0, "<U10"),
        "strobe": np.zeros(0, np.int32),
        "tooth": np.zeros(0, np.int16),
        "x0": np.zeros(0),
        "x1": np.zeros(0),
        "label": np.zeros(0, "<U8"),
        "twin_distance": np.zeros(0, np.float32),
    }


def _points_columns(
    run: RunProducts, mesh: PointLabels, rev: PointLabels, z1: int
) -> dict[str, np.ndarray]:
    n_m, n_r = run.mesh_measured.shape[0], run.revolution_measured.shape[0]
    return {
        "run_id": np.full(n_m + n_r, run.spec.run_id, dtype=np.int64),
        "section": np.array(["mesh"] * n_m + ["revolution"] * n_r, dtype="<U10"),
        "strobe": np.concatenate([run.mesh_strobe, run.revolution_strobe]).astype(np.int32),
        "tooth": np.concatenate([run.mesh_strobe % z1, np.zeros(n_r, np.int64)]).astype(np.int16),
        "x0": np.concatenate([run.mesh_measured[:, 0], run.revolution_measured[:, 0]]),
        "x1": np.concatenate([run.mesh_measured[:, 1], run.revolution_measured[:, 1]]),
        "label": np.concatenate([mesh.labels, rev.labels]),
        "twin_distance": np.concatenate([mesh.distances, rev.distances]).astype(np.float32),
    }


def run_group(recipe: Recipe, specs: Sequence[RunSpec]) -> list[LabelledRun]:
    """Simulate one group (its healthy twin first) and label every run against the twin."""
    if not specs or specs[0].crack is not None or specs[0].twin_run_id != specs[0].run_id:
        raise ValueError("a group starts with its healthy twin")
    products = [simulate_run(recipe, s) for s in specs]
    twin = products[0]
    return [_label_run(recipe, p, twin) for p in products]


# ---------------------------------------------------------------------------------------------
# writing a chunk
# ---------------------------------------------------------------------------------------------
def _arrow_type(kind: str) -> Any:
    import pyarrow as pa

    return {
        "int64": pa.int64(),
        "int32": pa.int32(),
        "int16": pa.int16(),
        "float64": pa.float64(),
        "float32": pa.float32(),
        "bool": pa.bool_(),
        "string": pa.string(),
    }[kind]


def _schema(fields: Sequence[tuple[str, str]]) -> Any:
    import pyarrow as pa

    return pa.schema([pa.field(name, _arrow_type(kind)) for name, kind in fields])


def _runs_table(rows: Sequence[dict[str, Any]]) -> Any:
    import pyarrow as pa

    columns = []
    for name, kind in _RUN_FIELDS:
        values = [r[name] for r in rows]
        if kind.startswith("float"):
            values = [math.nan if v is None else float(v) for v in values]
        elif kind.startswith("int"):
            values = [0 if v is None else int(v) for v in values]
        elif kind == "string":
            values = ["" if v is None else str(v) for v in values]
        columns.append(pa.array(values, type=_arrow_type(kind)))
    return pa.Table.from_arrays(columns, schema=_schema(_RUN_FIELDS))


def _points_table(parts: Sequence[dict[str, np.ndarray]]) -> Any:
    import pyarrow as pa

    columns = []
    for name, kind in _POINT_FIELDS:
        data = np.concatenate([p[name] for p in parts]) if parts else _empty_points()[name]
        if kind == "string":
            columns.append(pa.array(data.tolist(), type=pa.string()))
        else:
            columns.append(pa.array(data, type=_arrow_type(kind)))
    return pa.Table.from_arrays(columns, schema=_schema(_POINT_FIELDS))


def _write_parquet(table: Any, destination: Path) -> None:
    import pyarrow.parquet as pq

    with atomic_path(destination) as tmp:
        pq.write_table(table, tmp, compression="zstd", compression_level=9, use_dictionary=True)


def part_name(kind: str, chunk: int) -> str:
    """Relative path of a chunk's part: ``runs/part-00000.parquet`` etc."""
    suffix = "npz" if kind == "arrays" else "parquet"
    return f"{kind}/part-{chunk:05d}.{suffix}"


def _record_path(root: Path, chunk: int) -> Path:
    return root / PROGRESS / f"chunk-{chunk:05d}.json"


@dataclass(frozen=True)
class ChunkTask:
    """One chunk to compute and write (a picklable task for :func:`run_tasks`).

    Attributes
    ----------
    root : str
        The dataset directory (absolute; shared with the workers).
    recipe : dict
        The normalised recipe (:meth:`Recipe.to_dict`).
    chunk : int
        The chunk index.
    """

    root: str
    recipe: dict[str, Any]
    chunk: int


@functools.lru_cache(maxsize=4)
def _recipe_from_json(text: str) -> Recipe:
    return recipe_from_dict(json.loads(text))


def compute_chunk(task: ChunkTask) -> dict[str, Any]:
    """Compute one chunk, write its three parts and then its record; return the record."""
    recipe = _recipe_from_json(json.dumps(task.recipe, sort_keys=True))
    specs = [s for s in _plan(recipe) if s.chunk == task.chunk]
    if not specs:
        raise ValueError(f"chunk {task.chunk} holds no runs")
    groups: dict[int, list[RunSpec]] = {}
    for s in specs:
        groups.setdefault(s.group, []).append(s)
    labelled: list[LabelledRun] = []
    for g in sorted(groups):
        labelled.extend(run_group(recipe, groups[g]))
    return write_chunk(Path(task.root), recipe, task.chunk, labelled)


_PLANS: dict[str, tuple[RunSpec, ...]] = {}


def _plan(recipe: Recipe) -> tuple[RunSpec, ...]:
    """The recipe's plan, computed once per process."""
    sha = recipe.sha256()
    if sha not in _PLANS:
        if len(_PLANS) > 8:
            _PLANS.clear()
        _PLANS[sha] = tuple(recipe.plan())
    return _PLANS[sha]


def write_chunk(
    root: Path, recipe: Recipe, chunk: int, labelled: Sequence[LabelledRun]
) -> dict[str, Any]:
    """Write a chunk's runs, points and arrays parts, then its record (all atomic)."""
    rows = [r.row for r in labelled]
    orders = spectrum_orders(recipe)
    axis = series_revolutions_axis(recipe)
    spectra = np.full((len(labelled), orders.size), np.nan, dtype=np.float32)
    series = np.full((len(labelled), axis.size), np.nan, dtype=np.float32)
    for i, r in enumerate(labelled):
        if r.row["status"] == "ok":
            spectra[i] = r.spectrum
            series[i] = r.series
    _write_parquet(_runs_table(rows), root / part_name("runs", chunk))
    _write_parquet(_points_table([r.points for r in labelled]), root / part_name("points", chunk))
    write_npz(
        root / part_name("arrays", chunk),
        {
            "run_id": np.array([r["run_id"] for r in rows], dtype=np.int64),
            "spectrum": spectra,
            "spectrum_order": orders,
            "series": series,
            "series_revolution": axis,
        },
    )
    record = {
        "chunk": chunk,
        "run_ids": [int(r["run_id"]) for r in rows],
        "n_points": int(sum(r.points["run_id"].size for r in labelled)),
        "failed": [int(r["run_id"]) for r in rows if r["status"] != "ok"],
        "files": {
            part_name(kind, chunk): sha256_file(root / part_name(kind, chunk)) for kind in PARTS
        },
        "recipe_sha256": recipe.sha256(),
    }
    atomic_write_text(_record_path(root, chunk), json.dumps(record, indent=1, sort_keys=True))
    return record


def _chunk_done(root: Path, chunk: int, recipe_sha: str) -> dict[str, Any] | None:
    """The chunk's record when the chunk is finished and intact, else None."""
    path = _record_path(root, chunk)
    try:
        record: dict[str, Any] = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if record.get("recipe_sha256") != recipe_sha or record.get("chunk") != chunk:
        return None
    for rel, digest in record.get("files", {}).items():
        f = root / rel
        if not f.is_file() or sha256_file(f) != digest:
            return None
    return record


def _remove_stale_temporaries(root: Path) -> int:
    """Delete temporary files a killed writer left (``.<name>.*.tmp*``)."""
    removed = 0
    for sub in (*PARTS, PROGRESS, "."):
        d = root / sub
        if not d.is_dir():
            continue
        for f in d.iterdir():
            if f.is_file() and f.name.startswith(".") and ".tmp" in f.name:
                with contextlib.suppress(FileNotFoundError):
                    f.unlink()
                    removed += 1
    return removed


# ---------------------------------------------------------------------------------------------
# generation
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class GenerationReport:
    """What :func:`generate_dataset` did.

    Attributes
    ----------
    path : Path
        The dataset directory.
    n_runs, n_chunks : int
        Size of the set.
    computed_chunks : tuple of int
        Chunks computed by this call.
    reused_chunks : tuple of int
        Chunks found finished on disk and kept.
    failed_runs : int
        Runs with status "failed" (in the whole set).
    seconds : float
        Wall-clock time of the call [s].
    computed_runs : int
        Runs in the chunks computed by this call.
    manifest_written : bool
        Whether this call wrote the manifest (finished the set); False when the set was
        already finished or is still unfinished.
    """

    path: Path
    n_runs: int
    n_chunks: int
    computed_chunks: tuple[int, ...]
    reused_chunks: tuple[int, ...]
    failed_runs: int
    seconds: float
    computed_runs: int = 0
    manifest_written: bool = False

    @property
    def runs_per_second(self) -> float:
        """Runs computed per second of wall-clock time by this call (0 if none)."""
        if not self.computed_runs or self.seconds <= 0:
            return 0.0
        return self.computed_runs / self.seconds


def _other_recipe(data: dict[str, Any], recipe: Recipe, opening: str) -> str:
    """What a directory's recorded recipe is, against ``recipe`` (for a refusal message)."""
    recorded = json.dumps(data.get("recipe"), sort_keys=True, allow_nan=True)
    if recorded == json.dumps(recipe.to_dict(), sort_keys=True, allow_nan=True):
        # the same recipe text, drawn under another plan scheme: other runs than this plan's
        return (
            "the same recipe drawn under another plan scheme (its runs are not this "
            f"version's plan, scheme {PLAN_SCHEME})"
        )
    old = data.get("recipe")
    theirs = f"{opening}sha256 {str(data.get('recipe_sha256'))[:12]}…"
    if not isinstance(old, dict) or not old:
        return f"an unreadable recipe {theirs})"
    ours = f"{recipe.sha256()[:12]}…"
    added, changed = _recipe_differences(old, recipe.to_dict())
    if added and not changed:
        return (
            f"the same recipe under the defaults of an earlier gearfault {theirs}, this "
            f"version's {ours}: settings added since: {', '.join(added)})"
        )
    listed = ", ".join(changed[:5]) + (", …" if len(changed) > 5 else "")
    what = f"; it differs in {listed}" if changed else ""
    return f"another recipe {theirs}, this one's {ours}{what})"


def _recipe_differences(
    old: dict[str, Any], new: dict[str, Any], prefix: str = ""
) -> tuple[list[str], list[str]]:
    """Keys of ``new`` missing from ``old``, and keys whose values differ (dotted paths)."""
    added: list[str] = []
    changed: list[str] = []
    for key, value in new.items():
        name = f"{prefix}{key}"
        if key not in old:
            added.append(name)
        elif isinstance(value, dict) and isinstance(old[key], dict):
            a, c = _recipe_differences(old[key], value, name + ".")
            added += a
            changed += c
        elif json.dumps(old[key], sort_keys=True) != json.dumps(value, sort_keys=True):
            changed.append(name)
    changed += [f"{prefix}{key}" for key in old if key not in new]
    return added, changed


def _check_directory(root: Path, recipe: Recipe) -> None:
    """Refuse a directory holding something else than (part of) this recipe's dataset."""
    if not root.exists():
        return
    if not root.is_dir():
        raise ValueError(f"output {str(root)!r} exists and is not a directory")
    sha = recipe.sha256()
    manifest = root / MANIFEST
    if manifest.is_file():
        data = json.loads(manifest.read_text(encoding="utf-8"))
        if data.get("recipe_sha256") != sha:
            raise ValueError(
                f"{str(root)!r} holds a dataset of "
                + _other_recipe(data, recipe, f"({data.get('recipe', {}).get('name')!r}, ")
                + "; choose a new directory"
            )
        return
    plan_file = root / PROGRESS / "recipe.json"
    if plan_file.is_file():
        data = json.loads(plan_file.read_text(encoding="utf-8"))
        if data.get("recipe_sha256") != sha:
            raise ValueError(
                f"{str(root)!r} holds an unfinished dataset of "
                + _other_recipe(data, recipe, "(")
                + "; choose a new directory or delete it"
            )
        return
    allowed = {*PARTS, PROGRESS}
    foreign = sorted(p.name for p in root.iterdir() if p.name not in allowed)
    if foreign:
        raise ValueError(
            f"output directory {str(root)!r} is not empty and holds no dataset (found "
            f"{foreign[:5]}); choose a new directory"
        )


def generate_dataset(
    recipe: Recipe | str | os.PathLike[str],
    out: str | os.PathLike[str],
    *,
    workers: int | None = None,
    backend: Literal["loky", "dask", "sequential"] = "loky",
    scheduler: Any = None,
    progress: bool = True,
    chunks: Sequence[int] | None = None,
) -> GenerationReport:
    """Generate (or finish) the dataset of ``recipe`` in ``out``.

    Parameters
    ----------
    recipe : Recipe or path
        The recipe, or its TOML file.
    out : path
        Dataset directory; created if needed.  An unfinished set of the same recipe is
        resumed (finished chunks are kept, not recomputed); a finished one is verified and
        left alone.
    workers : int, optional
        Worker processes (loky) or local Dask workers (default: all cores).
    backend : {"loky", "dask", "sequential"}
        Where the chunks run (:func:`gearfault.parallel.run_tasks`).
    scheduler : str or distributed.Client, optional
        Dask scheduler address; the workers must see ``out`` (shared file system).
    progress : bool
        Show a progress bar (one step per chunk).
    chunks : sequence of int, optional
        Compute only these chunks (the manifest is written once every chunk is finished).

    Returns
    -------
    GenerationReport

    Raises
    ------
    DatasetGenerationError
        If some chunk could not be computed (the others are kept; run again to resume).
    """
    from gearfault.parallel import WorkerLostError, run_tasks

    start = time.perf_counter()
    if not isinstance(recipe, Recipe):
        recipe = load_recipe(recipe)
    root = Path(out).resolve()
    _check_directory(root, recipe)
    plan = _plan(recipe)
    n_chunks = max(s.chunk for s in plan) + 1
    sha = recipe.sha256()
    if (root / MANIFEST).is_file():
        failed_before = len(verify_dataset(root).get("failed_runs", []))
        return GenerationReport(
            root, len(plan), n_chunks, (), tuple(range(n_chunks)), failed_before, 0.0
        )
    root.mkdir(parents=True, exist_ok=True)
    for sub in (*PARTS, PROGRESS):
        (root / sub).mkdir(exist_ok=True)
    recipe_dict = recipe.to_dict()
    plan_file = root / PROGRESS / "recipe.json"
    if not plan_file.is_file():
        atomic_write_text(
            plan_file,
            json.dumps({"recipe_sha256": sha, "recipe": recipe_dict}, indent=1, allow_nan=True),
        )
    _remove_stale_temporaries(root)
    wanted = range(n_chunks) if chunks is None else sorted(set(int(c) for c in chunks))
    for c in wanted:
        if not 0 <= c < n_chunks:
            raise ValueError(f"chunk {c} is out of range; allowed [0, {n_chunks - 1}]")
    done = {c for c in wanted if _chunk_done(root, c, sha) is not None}
    pending = [c for c in wanted if c not in done]
    tasks = [ChunkTask(str(root), recipe_dict, c) for c in pending]
    try:
        results = run_tasks(
            compute_chunk,
            tasks,
            backend=backend,
            n_workers=workers,
            scheduler=scheduler,
            progress=progress,
            description=f"{recipe.name}: chunks",
            batch_size=1,
        )
    except WorkerLostError as exc:
        raise WorkerLostError(
            f"{exc} (chunks of {len(tasks)}; finished chunks are kept: run again to resume)"
        ) from exc
    bad = [r for r in results if not r.ok]
    if bad:
        lines = [f"chunk {pending[r.index]}: {r.error}" for r in bad]
        raise DatasetGenerationError(
            f"{len(bad)} of {len(tasks)} chunks failed (finished chunks are kept; run again to "
            "resume): " + "; ".join(lines[:5])
        )
    records = [_chunk_done(root, c, sha) for c in range(n_chunks)]
    computed_runs = sum(len(r["run_ids"]) for r in (records[c] for c in pending) if r is not None)
    failed = sum(len(r["failed"]) for r in records if r is not None)
    finished = all(r is not None for r in records)
    if finished:
        _write_manifest(root, recipe, [r for r in records if r is not None])
        shutil.rmtree(root / PROGRESS, ignore_errors=True)
    return GenerationReport(
        root,
        len(plan),
        n_chunks,
        tuple(pending),
        tuple(sorted(done)),
        failed,
        time.perf_counter() - start,
        computed_runs,
        finished,
    )


def numerics_platform() -> dict[str, str]:
    """What the bytes of a dataset depend on besides the recipe and the code.

    A chaotic run amplifies a last-bit difference of any floating-point operation, and where
    two attractors coexist such a difference can pick the other one; the compiled kernels
    (numba/LLVM, compiled for the host CPU), NumPy/SciPy and the machine decide those bits.  On
    the same platform a recipe gives the same bytes; on another one, regular runs agree to
    round-off and a few borderline runs may change state (docs/notes/dataset.md).  Returned:
    the versions of Python, NumPy, SciPy, numba, llvmlite and pyarrow, the machine
    architecture, LLVM's host CPU name and numba's ``NUMBA_CPU_NAME`` / ``NUMBA_CPU_FEATURES``
    overrides when set.  It is the platform of the process that calls it (the manifest's
    writer); chunks computed elsewhere (a resumed set, remote dask workers) are not told apart.
    """
    import platform
    from importlib.metadata import version

    import llvmlite.binding as llvm

    out = {"python": platform.python_version(), "machine": platform.machine()}
    for name in ("numpy", "scipy", "numba", "llvmlite", "pyarrow"):
        out[name] = version(name)
    out["cpu"] = str(llvm.get_host_cpu_name())
    for key in ("NUMBA_CPU_NAME", "NUMBA_CPU_FEATURES"):
        if os.environ.get(key):
            out[key] = os.environ[key]
    return out


def _write_manifest(root: Path, recipe: Recipe, records: Sequence[dict[str, Any]]) -> None:
    import pyarrow.parquet as pq

    files: dict[str, str] = {}
    for r in records:
        files.update(r["files"])
    run_labels: dict[str, int] = {}
    point_labels: dict[str, int] = {}
    for r in records:
        table = pq.read_table(root / part_name("runs", r["chunk"]), columns=["run_label"])
        for v in table.column("run_label").to_pylist():
            run_labels[v or "failed"] = run_labels.get(v or "failed", 0) + 1
        pts = pq.read_table(root / part_name("points", r["chunk"]), columns=["label"])
        for v in pts.column("label").to_pylist():
            point_labels[v] = point_labels.get(v, 0) + 1
    manifest = {
        "format": FORMAT,
        "schema_version": SCHEMA_VERSION,
        "package_version": __version__,
        "numerics": numerics_platform(),
        "name": recipe.name,
        "seed": recipe.seed,
        "recipe_sha256": recipe.sha256(),
        "recipe": recipe.to_dict(),
        "thresholds": recipe.thresholds,
        "sensor": {
            "quantity": recipe.sensor.quantity,
            "coordinate": recipe.sensor.coordinate,
            "unit": recipe.sensor.unit,
        },
        "sections": {"coordinates": list(recipe.sections)},
        "n_runs": sum(len(r["run_ids"]) for r in records),
        "n_points": sum(int(r["n_points"]) for r in records),
        "n_chunks": len(records),
        "failed_runs": sorted(i for r in records for i in r["failed"]),
        "counts": {
            "run_label": dict(sorted(run_labels.items())),
            "point_label": dict(sorted(point_labels.items())),
        },
        "run_columns": list(RUN_COLUMNS),
        "point_columns": list(POINT_COLUMNS),
        "arrays": {
            "run_id": "(n_runs,) int64",
            "spectrum": "(n_runs, n_bins) float32, amplitude [sensor unit]",
            "spectrum_order": "(n_bins,) orders of the pinion rotation frequency",
            "series": "(n_runs, n_samples) float32 [sensor unit]",
            "series_revolution": "(n_samples,) revolutions since the start of the record",
        },
        "files": dict(sorted(files.items())),
    }
    manifest[SEAL] = manifest_seal(manifest)
    atomic_write_text(
        root / MANIFEST, json.dumps(manifest, indent=1, allow_nan=True, sort_keys=False) + "\n"
    )


SEAL = "manifest_sha256"
"""Manifest field holding the manifest's own checksum (:func:`manifest_seal`)."""


def manifest_seal(manifest: dict[str, Any]) -> str:
    """sha256 of a manifest's content without its own ``manifest_sha256`` field.

    Computed over the canonical JSON (sorted keys, no whitespace), so it does not depend on the
    file's layout. It catches a manifest edited after it was written (a changed seed,
    threshold or sensor that the parts' checksums cannot show); it is a checksum, not a
    signature: whoever edits the file can also reseal it.
    """
    body = {k: v for k, v in manifest.items() if k != SEAL}
    text = json.dumps(body, sort_keys=True, separators=(",", ":"), allow_nan=True)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


# ---------------------------------------------------------------------------------------------
# verification and loading
# ---------------------------------------------------------------------------------------------
def _read_manifest(root: Path) -> dict[str, Any]:
    path = root / MANIFEST
    if not path.is_file():
        if (root / PROGRESS).is_dir():
            raise ValueError(
                f"dataset {str(root)!r} is unfinished (no manifest.json yet); run "
                "'gearfault dataset generate' again with the same recipe to finish it"
            )
        raise ValueError(f"{str(root)!r} is not a dataset: {MANIFEST} is missing")
    try:
        manifest: dict[str, Any] = json.loads(path.read_text(encoding="utf-8"))
    except ValueError as exc:
        raise DatasetCorrupted(root, [f"{MANIFEST}: not valid JSON ({exc})"]) from exc
    if not isinstance(manifest, dict) or manifest.get("format") != FORMAT:
        raise ValueError(f"{str(path)!r} is not a gearfault dataset manifest")
    if manifest.get("schema_version") != SCHEMA_VERSION:
        raise ValueError(
            f"dataset {str(root)!r} has schema version {manifest.get('schema_version')!r}; this "
            f"gearfault reads version {SCHEMA_VERSION}"
        )
    for key, kind in _MANIFEST_FIELDS.items():
        value = manifest.get(key)
        if not isinstance(value, kind) or isinstance(value, bool):
            raise DatasetCorrupted(
                root, [f"{MANIFEST}: field {key!r} is missing or not of JSON type {kind.__name__}"]
            )
    if manifest["n_chunks"] < 1 or manifest["n_runs"] < 0:
        raise DatasetCorrupted(
            root,
            [f"{MANIFEST}: n_chunks = {manifest['n_chunks']}, n_runs = {manifest['n_runs']}"],
        )
    if SEAL in manifest and manifest[SEAL] != manifest_seal(manifest):
        raise DatasetCorrupted(
            root,
            [
                f"{MANIFEST}: edited after it was written (its {SEAL} does not match its "
                "content); restore the file or generate the set again"
            ],
        )
    return manifest


_MANIFEST_FIELDS: dict[str, type] = {
    "recipe": dict,
    "thresholds": dict,
    "sensor": dict,
    "sections": dict,
    "n_runs": int,
    "n_points": int,
    "n_chunks": int,
    "files": dict,
}
"""Fields every manifest holds, with their JSON types (a hand-edited or resealed manifest is
refused naming the field, not met by an AttributeError deep in a loader)."""


def verify_dataset(path: str | os.PathLike[str]) -> dict[str, Any]:
    """Check every file of a dataset against its manifest checksum; return the manifest.

    Raises
    ------
    DatasetCorrupted
        Naming every missing, truncated or altered file.
    """
    root = Path(path)
    manifest = _read_manifest(root)
    problems = []
    for rel, digest in manifest.get("files", {}).items():
        f = root / rel
        if not f.is_file():
            problems.append(f"{rel}: missing")
        elif sha256_file(f) != digest:
            problems.append(
                f"{rel}: checksum mismatch (corrupted or truncated, {f.stat().st_size} bytes)"
            )
    if problems:
        raise DatasetCorrupted(root, problems)
    return manifest


@dataclass(frozen=True, eq=False)
class Dataset:
    """A loaded dataset.

    Attributes
    ----------
    path : Path
        Its directory.
    manifest : dict
        The manifest (recipe, seed, thresholds, checksums, counts).
    runs : pandas.DataFrame
        One row per run (``RUN_COLUMNS``), indexed 0…n−1 in run-id order.
    points : pandas.DataFrame
        One row per section point (``POINT_COLUMNS``).
    arrays : dict of str to ndarray
        ``run_id``, ``spectrum``, ``spectrum_order``, ``series``, ``series_revolution`` of all
        runs, rows in run-id order.
    """

    path: Path
    manifest: dict[str, Any]
    runs: pd.DataFrame
    points: pd.DataFrame
    arrays: dict[str, np.ndarray]

    def _row(self, run_id: int) -> int:
        ids = self.arrays["run_id"]
        i = int(np.searchsorted(ids, run_id))
        if i >= ids.size or ids[i] != run_id:
            raise ValueError(f"run_id = {run_id} is not in the dataset (0 … {ids.size - 1})")
        return i

    def spectrum(self, run_id: int) -> tuple[FloatArray, FloatArray]:
        """``(frequency [Hz], amplitude [sensor unit])`` of one run's stored spectrum."""
        i = self._row(run_id)
        f_r = float(self.runs["rotation_frequency"].iloc[i])
        return self.arrays["spectrum_order"] * f_r, self.arrays["spectrum"][i].astype(np.float64)

    def series(self, run_id: int) -> tuple[FloatArray, FloatArray]:
        """``(time [s], signal [sensor unit])`` of one run's down-sampled series."""
        i = self._row(run_id)
        row = self.runs.iloc[i]
        t = float(row["record_start_time"]) + self.arrays["series_revolution"] / float(
            row["rotation_frequency"]
        )
        return t, self.arrays["series"][i].astype(np.float64)

    def section(self, run_id: int, section: str = "mesh") -> FloatArray:
        """One run's section points ``(n, 2)`` [section units] in strobe order."""
        pts = self.points
        sel = pts[(pts["run_id"] == run_id) & (pts["section"] == section)]
        return sel[["x0", "x1"]].to_numpy(dtype=np.float64)


def load_dataset(path: str | os.PathLike[str], *, verify: bool = True) -> Dataset:
    """Load a dataset directory into pandas DataFrames and arrays.

    Parameters
    ----------
    path : path
        The dataset directory.
    verify : bool
        Check every file's sha256 against the manifest first (a damaged part is reported by
        name as :class:`DatasetCorrupted`).
    """
    import pandas as pd
    import pyarrow.parquet as pq

    root = Path(path)
    manifest = verify_dataset(root) if verify else _read_manifest(root)
    runs: list[pd.DataFrame] = []
    points: list[pd.DataFrame] = []
    arrays: list[dict[str, np.ndarray]] = []
    for chunk in range(int(manifest["n_chunks"])):
        for kind, target in (("runs", runs), ("points", points)):
            rel = part_name(kind, chunk)
            try:
                target.append(pq.read_table(root / rel).to_pandas())
            except Exception as exc:
                raise DatasetCorrupted(
                    root, [f"{rel}: unreadable ({type(exc).__name__}: {exc})"]
                ) from exc
        rel = part_name("arrays", chunk)
        try:
            with np.load(root / rel, allow_pickle=False) as npz:
                arrays.append({k: npz[k] for k in npz.files})
        except Exception as exc:
            raise DatasetCorrupted(
                root, [f"{rel}: unreadable ({type(exc).__name__}: {exc})"]
            ) from exc
    runs_df = pd.concat(runs, ignore_index=True) if runs else pd.DataFrame(columns=RUN_COLUMNS)
    points_df = (
        pd.concat(points, ignore_index=True) if points else pd.DataFrame(columns=POINT_COLUMNS)
    )
    merged = {
        "run_id": np.concatenate([a["run_id"] for a in arrays]),
        "spectrum": np.concatenate([a["spectrum"] for a in arrays]),
        "series": np.concatenate([a["series"] for a in arrays]),
        "spectrum_order": arrays[0]["spectrum_order"],
        "series_revolution": arrays[0]["series_revolution"],
    }
    if not np.array_equal(merged["run_id"], runs_df["run_id"].to_numpy()):
        raise DatasetCorrupted(root, ["arrays parts and runs parts list different runs"])
    return Dataset(root, manifest, runs_df, points_df, merged)


# ---------------------------------------------------------------------------------------------
# summary (gearfault dataset info)
# ---------------------------------------------------------------------------------------------
def _counts_line(series: Any, order: Sequence[str]) -> str:
    counts = series.value_counts()
    keys = [k for k in order if k in counts.index] + sorted(
        str(k) for k in counts.index if k not in order
    )
    return "  ".join(f"{k} {int(counts[k])}" for k in keys) or "none"


THRESHOLD_UNITS = {
    "lyapunov_threshold": "λ·T_m",
    "lyapunov_sigma": "standard errors",
    "k01_threshold": "K",
    "fault_floor": "× twin extent",
    "spread_factor": "× twin spread",
    "spread_quantile": "quantile",
    "run_fault_fraction": "of a run's points",
}
"""What each label threshold is measured in (all are dimensionless)."""


def _iter_coverage(ds: Dataset) -> Iterator[str]:
    runs = ds.runs
    design = ds.manifest["recipe"]["design"]
    dims: list[tuple[str, str, float]] = [(d, d, 1.0) for d in OPERATING_DIMENSIONS] + [
        (NOISE_DIMENSION, NOISE_DIMENSION, 1.0)
    ]
    dims += [("crack_depth", "depth", 1.0), ("crack_angle", "angle", 1.0)]
    for column, key, _ in dims:
        values = runs[column].to_numpy(dtype=np.float64)
        if column.startswith("crack_"):
            values = values[runs["cracked"].to_numpy(dtype=bool)]
        values = values[np.isfinite(values)] if column != NOISE_DIMENSION else values
        if values.size == 0:
            continue
        spec = (
            design["crack" if column.startswith("crack_") else "operating"].get(
                key, design["operating"].get(key)
            )
            if column != NOISE_DIMENSION
            else ds.manifest["recipe"]["sensor"]["snr_db"]
        )
        distinct = np.unique(values).size
        unit = "dB" if column == NOISE_DIMENSION else PARAMETER_UNITS.get(column, "?") or "-"
        name = f"{column} [{unit}]"
        yield (
            f"  {name:<30} min {np.min(values):<12.5g} max {np.max(values):<12.5g} "
            f"distinct {distinct:<6d} design {json.dumps(spec, allow_nan=True)}"
        )


def dataset_summary(ds: Dataset) -> str:
    """Counts by label and state, parameter coverage and failures, as text."""
    runs, pts, m = ds.runs, ds.points, ds.manifest
    ok = runs[runs["status"] == "ok"]
    lines = [
        f"dataset {ds.path}  (recipe {m['name']!r}, seed {m['seed']}, schema "
        f"{m['schema_version']}, gearfault {m['package_version']})",
        f"runs {len(runs)}  (ok {len(ok)}, failed {len(runs) - len(ok)})  in {m['n_chunks']} "
        f"chunks; points {len(pts)}; sensor {m['sensor']['quantity']} of "
        f"{m['sensor']['coordinate']} [{m['sensor']['unit']}]",
        "checksums: all files match the manifest"
        + (
            ", and the manifest its own checksum"
            if SEAL in m
            else " (the manifest has no checksum of its own: written by an earlier gearfault)"
        ),
    ]
    if "numerics" in m:  # sets written before it was recorded lack it
        lines.append("computed with: " + ", ".join(f"{k} {v}" for k, v in m["numerics"].items()))
    lines += [
        "",
        "run labels:   " + _counts_line(ok["run_label"], ("healthy", "faulty", "chaotic")),
        "motion state: " + _counts_line(ok["state"], ("periodic", "quasi-periodic", "chaotic")),
    ]
    if len(ok):
        import pandas as pd

        table = pd.crosstab(ok["run_label"], ok["state"])
        lines += [
            "",
            "run label × motion state:",
            *("  " + t for t in table.to_string().splitlines()),
        ]
        cracked = ok[ok["cracked"]]
        if len(cracked):
            depth_mm = (cracked["crack_depth"] * 1e3).round(3).rename("crack depth [mm]")
            if depth_mm.nunique() > 12:
                depth_mm = pd.cut(depth_mm, 8).rename("crack depth [mm]")
            by_depth = pd.crosstab(depth_mm, cracked["run_label"])
            lines += [
                "",
                "cracked runs by depth:",
                *("  " + t for t in by_depth.to_string().splitlines()),
            ]
        lines += [
            "healthy twins by label: "
            + _counts_line(ok[~ok["cracked"]]["run_label"], ("healthy", "faulty", "chaotic"))
        ]
    if len(pts):
        import pandas as pd

        pt = pd.crosstab(pts["section"], pts["label"])
        lines += [
            "",
            "points by section and label:",
            *("  " + t for t in pt.to_string().splitlines()),
        ]
    lines += [
        "",
        "parameter coverage (all runs; crack values of cracked runs):",
        *_iter_coverage(ds),
    ]
    thresholds = m.get("thresholds", {})
    lines += [
        "",
        "label thresholds: "
        + ", ".join(
            f"{k} = {v}" + (f" [{THRESHOLD_UNITS[k]}]" if k in THRESHOLD_UNITS else "")
            for k, v in thresholds.items()
        ),
    ]
    failed = runs[runs["status"] != "ok"]
    lines += ["", f"failures: {len(failed)}"]
    for _, row in failed.head(20).iterrows():
        lines.append(f"  run {int(row['run_id'])}: {row['failure']}")
    if len(failed) > 20:
        lines.append(f"  … and {len(failed) - 20} more")
    return "\n".join(lines)
