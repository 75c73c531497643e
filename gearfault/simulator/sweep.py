"""Parameter sweeps: bifurcation diagrams over any field of the operating point or the crack,
and the 3-D waterfall over speed.

Bifurcation diagrams (:func:`bifurcation_sweep`)
    For every crack depth of a list and every value of one parameter (any numeric field of
    :class:`~gearfault.params.Operating` — speed, backlash, error_amplitude,
    mesh_damping_ratio, input_torque, … — or of :class:`~gearfault.params.Crack` — depth, angle),
    one run is analysed by :func:`~gearfault.simulator.analysis.analyse_run`: its mesh- and
    revolution-strobe points (pinion y₁, optionally the full states) are stored beside its
    motion state and evidence (periods at both strobes, Lyapunov exponent, 0–1 K).

    *Continuation* (``"forward"``, ``"backward"``, ``"both"``): each value starts from the
    previous value's end state, so a branch is followed until it ceases to exist; running the
    values up and down exposes jumps and hysteresis (:func:`hysteresis`).  A branch is
    sequential by nature, so the parallel unit is a (crack depth, direction) branch; without
    continuation every run is its own task.

Waterfall (:func:`waterfall`)
    Amplitude spectra of one displacement (pinion y₁ by default) against speed, for each crack
    depth (healthy beside cracked, the paper's Fig. 7), with the response amplitude against
    speed and its peak: the critical speed and its amplitude.

Execution goes through :func:`gearfault.parallel.run_tasks` (loky processes by default with a
tqdm bar; ``backend="dask"`` with a scheduler address or a local cluster; ``"sequential"``).
Every run's seed is a child of the root seed keyed by (crack depth index, branch, value index),
never by the task decomposition, so results are identical whatever the backend and worker
count.  A run that blows up is recorded (status ``"failed"`` and the reason) and the sweep goes
on; a continuation branch then restarts from the last good state.  Stiffness tables are built
once per crack depth (per value only when the swept parameter is a crack field).
"""

from __future__ import annotations

import dataclasses
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from gearfault import assumptions as A
from gearfault.fileio import write_npz
from gearfault.params import (
    PARAMETER_UNITS,
    Crack,
    IntegrationOptions,
    Operating,
    Scenario,
    field_names,
)
from gearfault.simulator.analysis import RunAnalysis, analyse_run
from gearfault.simulator.dynamics.simulate import SimulationDiverged, stiffness_for
from gearfault.simulator.mesh.table import StiffnessTable

if TYPE_CHECKING:
    import pandas as pd

__all__ = [
    "BRANCHES",
    "BifurcationResult",
    "Continuation",
    "SweepPoint",
    "WaterfallResult",
    "bifurcation_sweep",
    "hysteresis",
    "parameter_unit",
    "resolve_parameter",
    "waterfall",
]

FloatArray = NDArray[np.float64]
Continuation = Literal["none", "forward", "backward", "both"]
Backend = Literal["loky", "dask", "sequential"]
BRANCHES: tuple[str, ...] = ("independent", "forward", "backward")
CONTINUATIONS: tuple[str, ...] = ("none", "forward", "backward", "both")
FORMAT = "gearfault.sweep"
FORMAT_VERSION = 1

_ALIASES: dict[str, str] = {
    "torque": "input_torque",
    "damping_ratio": "mesh_damping_ratio",
    "depth": "crack_depth",
    "angle": "crack_angle",
    "tooth": "crack_tooth",
}


# ---------------------------------------------------------------------------------------------
# parameters
# ---------------------------------------------------------------------------------------------
def resolve_parameter(name: str) -> tuple[str, str]:
    """``(owner, field)`` of a sweepable parameter name.

    ``owner`` is ``"operating"`` or ``"crack"``.  Operating fields go by their own names
    (``speed``, ``backlash``, ``error_amplitude``, ``mesh_damping_ratio``, ``input_torque``, …);
    crack fields by ``crack_depth``, ``crack_angle``, ``crack_tooth`` (or ``depth``, ``angle``,
    ``tooth``).  Also ``torque`` and ``damping_ratio`` (the CLI's names).
    """
    if not isinstance(name, str):
        raise ValueError(f"parameter must be a string, got {name!r}")
    key = _ALIASES.get(name, name)
    if key in field_names(Operating):
        return "operating", key
    if key.startswith("crack_") and key[6:] in ("depth", "angle", "tooth"):
        return "crack", key[6:]
    allowed = sorted(set(field_names(Operating)) | {"crack_depth", "crack_angle", "crack_tooth"})
    raise ValueError(f"parameter = {name!r} is not sweepable; choose one of {allowed}")


def canonical_parameter(name: str) -> str:
    """The canonical name of a sweepable parameter (``crack_depth`` for ``depth`` …)."""
    owner, key = resolve_parameter(name)
    return key if owner == "operating" else f"crack_{key}"


def parameter_unit(name: str) -> str:
    """SI unit of a sweepable parameter ("" for dimensionless)."""
    return PARAMETER_UNITS.get(canonical_parameter(name), "")


def _base_crack(scenario: Scenario) -> Crack:
    return scenario.crack if scenario.crack is not None else Crack(depth=0.0)


def _crack_for(base: Crack, depth: float, owner: str, key: str, value: float) -> Crack | None:
    """The crack of one run: ``base`` with ``depth`` (unless the depth is swept) and the value."""
    crack = base
    if not (owner == "crack" and key == "depth"):
        crack = dataclasses.replace(base, depth=float(depth))
    if owner == "crack":
        changes: dict[str, Any] = {key: int(value) if key == "tooth" else float(value)}
        crack = dataclasses.replace(crack, **changes)
    return None if crack.depth == 0.0 else crack


def _operating_for(base: Operating, owner: str, key: str, value: float) -> Operating:
    if owner != "operating":
        return base
    return dataclasses.replace(base, **{key: float(value)})


def _bare(table: StiffnessTable) -> StiffnessTable:
    """The table without its component breakdown (smaller to ship to workers)."""
    return StiffnessTable(
        angle=table.angle,
        stiffness=table.stiffness,
        pinion_teeth=table.pinion_teeth,
        base_helix_angle=table.base_helix_angle,
        description=table.description,
    )


def _same_depth(a: float, b: float) -> bool:
    """Depth labels match (nan labels the branches of a crack-depth sweep)."""
    return (math.isnan(a) and math.isnan(b)) or math.isclose(a, b, rel_tol=1e-12, abs_tol=1e-15)


def _point_seed(root: np.random.SeedSequence, *key: int) -> np.random.SeedSequence:
    return np.random.SeedSequence(root.entropy, spawn_key=(*root.spawn_key, *key))


def _root_seed(seed: int | np.random.SeedSequence | None) -> np.random.SeedSequence:
    if isinstance(seed, np.random.SeedSequence):
        return seed
    if seed is None:
        return np.random.SeedSequence(0)
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise ValueError(f"seed = {seed!r} must be a non-negative integer or a SeedSequence")
    return np.random.SeedSequence(int(seed))


def _as_values(values: ArrayLike, name: str) -> FloatArray:
    arr = np.array(values, dtype=np.float64).reshape(-1)
    if arr.size == 0 or not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be a non-empty list of finite numbers, got {values!r}")
    return arr


# ---------------------------------------------------------------------------------------------
# results
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class SweepPoint:
    """One parameter value of one branch of a bifurcation sweep.

    Attributes
    ----------
    crack_depth : float
        Crack depth of the branch [m] (0: healthy).
    branch : {"independent", "forward", "backward"}
        ``independent`` runs start from the static equilibrium; continuation branches start
        each value from the previous value's end state.
    value_index : int
        Position of the value in the sweep's ``values``.
    value : float
        The parameter value [SI unit of the parameter].
    status : {"ok", "failed"}
        Whether the run completed.
    failure : str
        Reason of a failed run ("" when ok).
    state : str
        Motion state ("periodic", "quasi-periodic", "chaotic"; "" when failed).
    detail : str
        "period-k" or the state.
    mesh_period, revolution_period : int
        Periods at the mesh and revolution strobes (0 when not periodic or failed).
    lyapunov, lyapunov_std : float
        Largest Lyapunov exponent and its standard error [1/s] (nan when not computed).
    k01 : float
        0–1 test K [dimensionless] (nan when not computed).
    decided_by : str
        Evidence that fixed the state.
    agreement : bool or None
        Whether the other evidence agrees.
    mesh_y1 : ndarray, shape (n_mesh,)
        Pinion y₁ at the mesh strobes [m].
    revolution_y1 : ndarray, shape (n_rev,)
        Pinion y₁ at the revolution strobes [m].
    mesh_states : ndarray, shape (n_mesh, 10) or (0, 10)
        Full mesh-strobe states [m, m/s] (kept with ``keep_states=True``).
    revolution_states : ndarray, shape (n_rev, 10) or (0, 10)
        Full revolution-strobe states [m, m/s] (kept with ``keep_states=True``).
    amplitude : float
        Half the peak-to-peak of y₁ over the recorded trajectory [m].
    seconds : float
        Wall time of the run in its worker [s]; not saved (a file of the same sweep holds the
        same bytes), so nan in a sweep read back from its file.
    """

    crack_depth: float
    branch: str
    value_index: int
    value: float
    status: str
    failure: str
    state: str
    detail: str
    mesh_period: int
    revolution_period: int
    lyapunov: float
    lyapunov_std: float
    k01: float
    decided_by: str
    agreement: bool | None
    mesh_y1: FloatArray
    revolution_y1: FloatArray
    mesh_states: FloatArray
    revolution_states: FloatArray
    amplitude: float
    seconds: float = 0.0

    def __post_init__(self) -> None:
        for name in ("mesh_y1", "revolution_y1", "mesh_states", "revolution_states"):
            arr = np.array(getattr(self, name), dtype=np.float64)
            arr.flags.writeable = False
            object.__setattr__(self, name, arr)

    @property
    def ok(self) -> bool:
        """True for a completed run."""
        return self.status == "ok"

    def row(self) -> dict[str, Any]:
        """Scalar fields (arrays left out)."""
        return {
            "crack_depth": self.crack_depth,
            "branch": self.branch,
            "value_index": self.value_index,
            "value": self.value,
            "status": self.status,
            "failure": self.failure,
            "state": self.state,
            "detail": self.detail,
            "mesh_period": self.mesh_period,
            "revolution_period": self.revolution_period,
            "lyapunov": self.lyapunov,
            "lyapunov_std": self.lyapunov_std,
            "k01": self.k01,
            "decided_by": self.decided_by,
            "agreement": self.agreement,
            "amplitude": self.amplitude,
            "n_mesh_strobes": int(self.mesh_y1.size),
            "seconds": self.seconds,
        }


def _point_from_analysis(
    depth: float,
    branch: str,
    index: int,
    value: float,
    analysis: RunAnalysis,
    keep_states: bool,
    seconds: float,
) -> SweepPoint:
    empty = np.zeros((0, 10))
    return SweepPoint(
        crack_depth=depth,
        branch=branch,
        value_index=index,
        value=value,
        status="ok",
        failure="",
        state=analysis.state,
        detail=analysis.detail,
        mesh_period=analysis.period,
        revolution_period=analysis.revolution_period or 0,
        lyapunov=analysis.lyapunov,
        lyapunov_std=analysis.lyapunov_std,
        k01=analysis.k01,
        decided_by=analysis.decided_by,
        agreement=analysis.agreement,
        mesh_y1=analysis.mesh_y1,
        revolution_y1=analysis.revolution_y1,
        mesh_states=analysis.mesh_strobe_state if keep_states else empty,
        revolution_states=analysis.revolution_strobe_state if keep_states else empty,
        amplitude=0.5 * float(analysis.scale[0]),
        seconds=seconds,
    )


def _failed_point(depth: float, branch: str, index: int, value: float, reason: str) -> SweepPoint:
    empty = np.zeros((0, 10))
    return SweepPoint(
        crack_depth=depth,
        branch=branch,
        value_index=index,
        value=value,
        status="failed",
        failure=reason,
        state="",
        detail="",
        mesh_period=0,
        revolution_period=0,
        lyapunov=math.nan,
        lyapunov_std=math.nan,
        k01=math.nan,
        decided_by="",
        agreement=None,
        mesh_y1=np.zeros(0),
        revolution_y1=np.zeros(0),
        mesh_states=empty,
        revolution_states=empty,
        amplitude=math.nan,
    )


_ROW_COLUMNS: tuple[str, ...] = (
    "crack_depth",
    "branch",
    "value_index",
    "value",
    "status",
    "failure",
    "state",
    "detail",
    "mesh_period",
    "revolution_period",
    "lyapunov",
    "lyapunov_std",
    "k01",
    "decided_by",
    "agreement",
    "amplitude",
    "seconds",
)


@dataclass(frozen=True, eq=False)
class BifurcationResult:
    """A bifurcation sweep: every (crack depth, branch, value) run with its strobes and state.

    Attributes
    ----------
    parameter : str
        Canonical name of the swept parameter (``backlash``, ``speed``, ``crack_depth`` …).
    unit : str
        Its SI unit.
    values : ndarray
        The parameter values in the order given [SI].
    crack_depths : tuple of float
        Crack depths of the branches [m].
    continuation : str
        ``none``, ``forward``, ``backward`` or ``both``.
    points : tuple of SweepPoint
        Ordered by crack depth, branch, value index.
    scenario_json : str
        The base scenario (pair, operating point, crack, options) as JSON.
    settings_json : str
        The sweep's settings (seed, analysis options, continuation transient) as JSON.
    """

    parameter: str
    unit: str
    values: FloatArray
    crack_depths: tuple[float, ...]
    continuation: str
    points: tuple[SweepPoint, ...]
    scenario_json: str = field(repr=False)
    settings_json: str = field(repr=False)

    def __post_init__(self) -> None:
        arr = np.array(self.values, dtype=np.float64)
        arr.flags.writeable = False
        object.__setattr__(self, "values", arr)

    # -- access --------------------------------------------------------------------------------
    @property
    def branches(self) -> tuple[str, ...]:
        """Branch labels present, in order."""
        return tuple(b for b in BRANCHES if any(p.branch == b for p in self.points))

    def branch(self, crack_depth: float, branch: str | None = None) -> tuple[SweepPoint, ...]:
        """Points of one branch, ordered by value index (default branch: the first present).

        ``crack_depth`` [m] picks the depth.
        """
        label = self.branches[0] if branch is None else branch
        pts = [
            p for p in self.points if p.branch == label and _same_depth(p.crack_depth, crack_depth)
        ]
        if not pts:
            raise ValueError(
                f"no branch {label!r} at crack depth {crack_depth:g} m; depths "
                f"{self.crack_depths}, branches {self.branches}"
            )
        return tuple(sorted(pts, key=lambda p: p.value_index))

    @property
    def failures(self) -> tuple[SweepPoint, ...]:
        """The failed runs."""
        return tuple(p for p in self.points if not p.ok)

    @property
    def settings(self) -> dict[str, Any]:
        """Decoded ``settings_json``."""
        out: dict[str, Any] = json.loads(self.settings_json)
        return out

    # -- tables --------------------------------------------------------------------------------
    def to_frame(self) -> pd.DataFrame:
        """Tidy table, one row per run (``value`` in SI; ``parameter`` and ``unit`` in attrs)."""
        import pandas as pd

        frame = pd.DataFrame([p.row() for p in self.points], columns=list(_ROW_COLUMNS))
        frame.insert(0, "parameter", self.parameter)
        frame.attrs["unit"] = self.unit
        frame.attrs["parameter"] = self.parameter
        return frame

    def strobe_frame(self, section: Literal["mesh", "revolution"] = "mesh") -> pd.DataFrame:
        """Tidy table, one row per strobe point: crack_depth [m], branch, value_index, value
        [SI], strobe, tooth, y1 [m] (and the full state columns when kept)."""
        import pandas as pd

        if section not in ("mesh", "revolution"):
            raise ValueError(f"section = {section!r}; choose 'mesh' or 'revolution'")
        teeth = self.settings.get("pinion_teeth", 1)
        parts = []
        for p in self.points:
            y = p.mesh_y1 if section == "mesh" else p.revolution_y1
            if y.size == 0:
                continue
            n = np.arange(y.size)
            part: dict[str, Any] = {
                "crack_depth": np.full(y.size, p.crack_depth),
                "branch": [p.branch] * y.size,
                "value_index": np.full(y.size, p.value_index),
                "value": np.full(y.size, p.value),
                "state": [p.state] * y.size,
                "strobe": n,
                "tooth": n % teeth if section == "mesh" else np.zeros(y.size, dtype=int),
                "y1": y,
            }
            states = p.mesh_states if section == "mesh" else p.revolution_states
            if states.shape[0] == y.size:
                from gearfault.simulator.dynamics.model import STATE_NAMES

                for j, name in enumerate(STATE_NAMES):
                    if name != "y1":
                        part[name] = states[:, j]
            parts.append(pd.DataFrame(part))
        if not parts:
            return pd.DataFrame(columns=["crack_depth", "branch", "value_index", "value", "y1"])
        return pd.concat(parts, ignore_index=True)

    # -- files -----------------------------------------------------------------------------------
    def save(self, path: str | Path) -> Path:
        """Write one ``.npz`` file (arrays + JSON metadata), atomically; returns the path."""
        dest = Path(path)
        if dest.suffix != ".npz":
            raise ValueError(f"path = {str(path)!r}: a sweep file must end in .npz")
        meta = {
            "format": FORMAT,
            "format_version": FORMAT_VERSION,
            "parameter": self.parameter,
            "unit": self.unit,
            "crack_depths": list(self.crack_depths),
            "continuation": self.continuation,
            "scenario": json.loads(self.scenario_json),
            "settings": json.loads(self.settings_json),
            # no wall time (the same sweep, the same bytes); the key stays for older readers
            "rows": [{**p.row(), "seconds": math.nan} for p in self.points],
        }
        arrays: dict[str, np.ndarray] = {
            "meta": np.array(json.dumps(meta, allow_nan=True)),
            "values": self.values,
        }
        for name in ("mesh_y1", "revolution_y1", "mesh_states", "revolution_states"):
            chunks = [getattr(p, name) for p in self.points]
            arrays[f"{name}_len"] = np.array([c.shape[0] for c in chunks], dtype=np.int64)
            width = () if name.endswith("y1") else (10,)
            arrays[name] = (
                np.concatenate(chunks, axis=0) if chunks else np.zeros((0, *width))
            ).astype(np.float64)
        write_npz(dest, arrays)  # fixed member metadata: the same sweep, the same bytes
        return dest

    @classmethod
    def load(cls, path: str | Path) -> BifurcationResult:
        """Read a file written by :meth:`save`."""
        with np.load(Path(path), allow_pickle=False) as data:
            meta = json.loads(str(data["meta"]))
            if meta.get("format") != FORMAT:
                raise ValueError(f"{path}: not a gearfault sweep file")
            split: dict[str, list[np.ndarray]] = {}
            for name in ("mesh_y1", "revolution_y1", "mesh_states", "revolution_states"):
                lengths = data[f"{name}_len"]
                split[name] = np.split(data[name], np.cumsum(lengths)[:-1])
            values = np.array(data["values"])
        points = []
        for i, row in enumerate(meta["rows"]):
            points.append(
                SweepPoint(
                    crack_depth=float(row["crack_depth"]),
                    branch=str(row["branch"]),
                    value_index=int(row["value_index"]),
                    value=float(row["value"]),
                    status=str(row["status"]),
                    failure=str(row["failure"]),
                    state=str(row["state"]),
                    detail=str(row["detail"]),
                    mesh_period=int(row["mesh_period"]),
                    revolution_period=int(row["revolution_period"]),
                    lyapunov=float(row["lyapunov"]),
                    lyapunov_std=float(row["lyapunov_std"]),
                    k01=float(row["k01"]),
                    decided_by=str(row["decided_by"]),
                    agreement=row["agreement"],
                    mesh_y1=split["mesh_y1"][i],
                    revolution_y1=split["revolution_y1"][i],
                    mesh_states=split["mesh_states"][i].reshape(-1, 10),
                    revolution_states=split["revolution_states"][i].reshape(-1, 10),
                    amplitude=float(row["amplitude"]),
                    seconds=float(row.get("seconds", math.nan)),
                )
            )
        return cls(
            parameter=meta["parameter"],
            unit=meta["unit"],
            values=values,
            crack_depths=tuple(float(d) for d in meta["crack_depths"]),
            continuation=meta["continuation"],
            points=tuple(points),
            scenario_json=json.dumps(meta["scenario"], allow_nan=True),
            settings_json=json.dumps(meta["settings"], allow_nan=True),
        )


# ---------------------------------------------------------------------------------------------
# tasks
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class _BranchTask:
    """One branch (continuation) or one point (independent) — the unit shipped to a worker."""

    scenario: Scenario
    depth_index: int
    crack_depth: float
    table: StiffnessTable | None
    owner: str
    key: str
    values: tuple[float, ...]
    value_indices: tuple[int, ...]
    branch: str
    branch_index: int
    options: IntegrationOptions
    continuation_options: IntegrationOptions
    root_entropy: int | Sequence[int]
    root_spawn_key: tuple[int, ...]
    analysis_kwargs: dict[str, Any]
    keep_states: bool


def _run_branch(task: _BranchTask) -> list[SweepPoint]:
    """Analyse the values of a branch in order (each from the previous end state if chained)."""
    import time

    from gearfault.simulator.dynamics.model import N_STATE

    root = np.random.SeedSequence(task.root_entropy, spawn_key=task.root_spawn_key)
    base_crack = _base_crack(task.scenario)
    chained = task.branch != "independent"
    state: FloatArray | None = None
    out: list[SweepPoint] = []
    for value, index in zip(task.values, task.value_indices, strict=True):
        start = time.perf_counter()
        try:
            operating = _operating_for(task.scenario.operating, task.owner, task.key, value)
            crack = _crack_for(base_crack, task.crack_depth, task.owner, task.key, value)
            table = task.table
            if table is None:
                table = _bare(stiffness_for(task.scenario.pair, crack, task.scenario.mesh))
            options = task.options if state is None else task.continuation_options
            analysis = analyse_run(
                task.scenario.pair,
                operating,
                table,
                options,
                crack=crack,
                initial_state=state,
                seed=_point_seed(root, task.depth_index, task.branch_index, index),
                **task.analysis_kwargs,
            )
        except (SimulationDiverged, ValueError) as exc:
            out.append(
                _failed_point(
                    task.crack_depth,
                    task.branch,
                    index,
                    value,
                    f"{type(exc).__name__}: {' '.join(str(exc).split())}",
                )
            )
            continue
        if chained:
            state = np.array(analysis.final_state, dtype=np.float64).reshape(N_STATE)
        out.append(
            _point_from_analysis(
                task.crack_depth,
                task.branch,
                index,
                value,
                analysis,
                task.keep_states,
                time.perf_counter() - start,
            )
        )
    return out


def _tables_for(
    scenario: Scenario,
    depths: Sequence[float],
    owner: str,
    given: Mapping[float, StiffnessTable] | None,
) -> list[StiffnessTable | None]:
    """One table per depth (built here, once), or None when the table depends on the value."""
    base = _base_crack(scenario)
    tables: list[StiffnessTable | None] = []
    for depth in depths:
        if given is not None:
            match = [t for d, t in given.items() if math.isclose(d, depth, abs_tol=1e-15)]
            if not match:
                raise ValueError(f"stiffness_tables has no table for crack depth {depth:g} m")
            tables.append(_bare(match[0]))
        elif owner == "crack":
            tables.append(None)
        else:
            crack = None if depth == 0.0 else dataclasses.replace(base, depth=float(depth))
            tables.append(_bare(stiffness_for(scenario.pair, crack, scenario.mesh)))
    return tables


def _validate_points(
    scenario: Scenario, depths: Sequence[float], owner: str, key: str, values: FloatArray
) -> None:
    """Build every parameter object once, so a bad value fails before anything runs."""
    base = _base_crack(scenario)
    for value in values:
        op = _operating_for(scenario.operating, owner, key, float(value))
        for depth in depths:
            crack = _crack_for(base, depth, owner, key, float(value))
            Scenario(
                pair=scenario.pair,
                operating=op,
                crack=crack,
                mesh=scenario.mesh,
                integration=scenario.integration,
            )


def _scenario_json(scenario: Scenario) -> str:
    from gearfault.config import scenario_to_dict

    return json.dumps(scenario_to_dict(scenario), allow_nan=True)


def _execute(
    tasks: list[Any],
    func: Any,
    backend: Backend,
    n_workers: int | None,
    scheduler: Any,
    progress: bool,
    description: str,
    local_cluster_kwargs: dict[str, Any] | None,
) -> list[Any]:
    from gearfault.parallel import run_tasks

    return run_tasks(
        func,
        tasks,
        backend=backend,
        n_workers=n_workers,
        scheduler=scheduler,
        progress=progress,
        description=description,
        local_cluster_kwargs=local_cluster_kwargs,
    )


def _check_execution(backend: Any, n_workers: Any, scheduler: Any) -> None:
    """Refuse execution settings as :func:`gearfault.parallel.run_tasks` does, but up front:
    before any stiffness table is built or any run started."""
    from gearfault.parallel import BACKENDS, _check_workers

    if backend not in BACKENDS:
        raise ValueError(f"backend = {backend!r} is not allowed; choose one of {BACKENDS}")
    _check_workers(n_workers)
    if scheduler is not None and backend != "dask":
        raise ValueError(
            f"scheduler = {scheduler!r} is only used with backend='dask', got backend={backend!r}"
        )


def bifurcation_sweep(
    parameter: str,
    values: ArrayLike,
    *,
    crack_depths: Sequence[float] = (0.0,),
    scenario: Scenario | None = None,
    continuation: Continuation = "none",
    continuation_transient_revolutions: int | None = None,
    stiffness_tables: Mapping[float, StiffnessTable] | None = None,
    lyapunov: bool | Literal["auto"] = True,
    zero_one: bool | Literal["auto"] = True,
    keep_states: bool = False,
    seed: int | np.random.SeedSequence | None = 0,
    backend: Backend = "loky",
    n_workers: int | None = None,
    scheduler: Any = None,
    progress: bool = True,
    local_cluster_kwargs: dict[str, Any] | None = None,
) -> BifurcationResult:
    """Bifurcation diagram over one parameter for a list of crack depths.

    Parameters
    ----------
    parameter : str
        Any numeric field of :class:`~gearfault.params.Operating` (``speed`` [rad/s],
        ``backlash`` [m], ``error_amplitude`` [m], ``mesh_damping_ratio``, ``input_torque``
        [N·m], …) or ``crack_depth`` [m], ``crack_angle`` [rad], ``crack_tooth``.
    values : array_like
        Parameter values in SI units, in sweep order (the forward direction).
    crack_depths : sequence of float
        Crack depths [m], one branch set each (0 = healthy); the crack's angle, gear and tooth
        come from ``scenario.crack`` (default :class:`Crack` values).  Ignored for a
        ``crack_depth`` sweep (one branch set with the scenario's crack).
    scenario : Scenario, optional
        Pair, base operating point, crack, mesh and integration options (default
        :class:`Scenario()`); every run uses ``scenario.integration``.
    continuation : {"none", "forward", "backward", "both"}
        ``none``: every value starts from the static equilibrium (independent runs, fully
        parallel).  ``forward``/``backward``: each value starts from the previous value's end
        state, the values taken in the given / reversed order; ``both`` runs the two.
    continuation_transient_revolutions : int, optional
        Transient revolutions of every chained run after the first of a branch (default: the
        scenario's ``transient_revolutions``).
    stiffness_tables : mapping of float to StiffnessTable, optional
        Tables to use per crack depth [m → table] instead of the potential-energy model.
    lyapunov, zero_one : bool or "auto"
        Evidence computed per run (see :func:`~gearfault.simulator.analysis.analyse_run`);
        ``"auto"`` computes it only for runs whose strobes do not repeat (the fast path: a
        periodic run is decided by its period).
    keep_states : bool
        Keep the full 10-component strobe states (else pinion y₁ only).
    seed : int or SeedSequence or None
        Root seed; run (depth i, branch j, value k) uses child (i, j, k).
    backend : {"loky", "dask", "sequential"}
        Where the runs go (:func:`gearfault.parallel.run_tasks`).
    n_workers : int, optional
        Worker processes (default all cores).
    scheduler : str or distributed.Client, optional
        Dask scheduler address (``backend="dask"`` only; None starts a LocalCluster).
    progress : bool
        Show a progress bar.
    local_cluster_kwargs : dict, optional
        Extra ``distributed.LocalCluster`` arguments when dask starts a local cluster.

    Returns
    -------
    BifurcationResult

    Raises
    ------
    ValueError
        On an unknown parameter, bad values (checked before anything runs) or settings.
    """
    scenario = Scenario() if scenario is None else scenario
    if not isinstance(scenario, Scenario):
        raise ValueError(f"scenario must be a Scenario, got {type(scenario).__name__}")
    owner, key = resolve_parameter(parameter)
    name = canonical_parameter(parameter)
    vals = _as_values(values, "values")
    if continuation not in CONTINUATIONS:
        raise ValueError(f"continuation = {continuation!r}; choose one of {CONTINUATIONS}")
    for flag_name, flag in (("lyapunov", lyapunov), ("zero_one", zero_one)):
        if flag not in (True, False, "auto"):
            raise ValueError(f"{flag_name} = {flag!r} is not allowed; choose True, False or 'auto'")
    _check_execution(backend, n_workers, scheduler)
    if name == "crack_depth":
        depths: tuple[float, ...] = (math.nan,)
    else:
        depths = tuple(float(d) for d in _as_values(crack_depths, "crack_depths"))
        if any(d < 0 for d in depths):
            raise ValueError(f"crack_depths must be >= 0 m, got {depths}")
    if name == "crack_depth":
        _validate_points(scenario, (0.0,), owner, key, vals)
    else:
        _validate_points(scenario, depths, owner, key, vals)
    options = scenario.integration
    if continuation_transient_revolutions is None:
        chained_options = options
    else:
        chained_options = dataclasses.replace(
            options, transient_revolutions=continuation_transient_revolutions
        )
    root = _root_seed(seed)
    tables = (
        [None] if name == "crack_depth" else _tables_for(scenario, depths, owner, stiffness_tables)
    )
    analysis_kwargs = {"lyapunov": lyapunov, "zero_one": zero_one}
    branches = {
        "none": ("independent",),
        "forward": ("forward",),
        "backward": ("backward",),
        "both": ("forward", "backward"),
    }[continuation]
    tasks: list[_BranchTask] = []
    for di, depth in enumerate(depths):
        for label in branches:
            bi = BRANCHES.index(label)
            order = list(range(vals.size))
            if label == "backward":
                order.reverse()
            groups = [[i] for i in order] if label == "independent" else [order]
            for group in groups:
                tasks.append(
                    _BranchTask(
                        scenario=scenario,
                        depth_index=di,
                        crack_depth=depth,
                        table=tables[di],
                        owner=owner,
                        key=key,
                        values=tuple(float(vals[i]) for i in group),
                        value_indices=tuple(group),
                        branch=label,
                        branch_index=bi,
                        options=options,
                        continuation_options=chained_options,
                        root_entropy=root.entropy,  # type: ignore[arg-type]
                        root_spawn_key=tuple(root.spawn_key),
                        analysis_kwargs=analysis_kwargs,
                        keep_states=bool(keep_states),
                    )
                )
    results = _execute(
        tasks,
        _run_branch,
        backend,
        n_workers,
        scheduler,
        progress,
        f"sweep {name}",
        local_cluster_kwargs,
    )
    points: list[SweepPoint] = []
    for task, res in zip(tasks, results, strict=True):
        if res.ok:
            points.extend(res.value)
        else:
            for v, i in zip(task.values, task.value_indices, strict=True):
                points.append(_failed_point(task.crack_depth, task.branch, i, v, str(res.error)))
    points.sort(
        key=lambda p: (
            next(i for i, d in enumerate(depths) if _same_depth(d, p.crack_depth)),
            BRANCHES.index(p.branch),
            p.value_index,
        )
    )
    settings = {
        "seed_entropy": root.entropy,
        "seed_spawn_key": list(root.spawn_key),
        "lyapunov": lyapunov,
        "lyapunov_extension": int(A.LYAPUNOV_EXTENSION.value),
        "zero_one": zero_one,
        "keep_states": bool(keep_states),
        "continuation_transient_revolutions": chained_options.transient_revolutions,
        "pinion_teeth": scenario.pair.pinion.teeth,
        "stiffness": "given" if stiffness_tables is not None else "potential-energy model",
    }
    return BifurcationResult(
        parameter=name,
        unit=parameter_unit(name),
        values=vals,
        crack_depths=depths,
        continuation=continuation,
        points=tuple(points),
        scenario_json=_scenario_json(scenario),
        settings_json=json.dumps(settings, allow_nan=True, default=str),
    )


def hysteresis(
    result: BifurcationResult, crack_depth: float, *, rel_tol: float = 0.05
) -> list[tuple[float, float]]:
    """Parameter intervals where the forward and backward branches sit on different attractors.

    Two runs at the same value differ when their y₁ amplitudes (half peak-to-peak of the
    trajectory) differ by more than ``rel_tol`` of the larger, or their states or periods
    differ.  Returns ``[(low, high), …]`` [parameter unit], merged over consecutive values.
    ``crack_depth`` [m] picks the depth; ``rel_tol`` is relative [dimensionless].
    """
    if result.continuation != "both":
        raise ValueError(
            f"hysteresis needs continuation='both', the sweep has {result.continuation!r}"
        )
    fwd = {p.value_index: p for p in result.branch(crack_depth, "forward")}
    bwd = {p.value_index: p for p in result.branch(crack_depth, "backward")}
    differs = []
    for i in range(result.values.size):
        a, b = fwd.get(i), bwd.get(i)
        if a is None or b is None or not (a.ok and b.ok):
            differs.append(False)
            continue
        big = max(abs(a.amplitude), abs(b.amplitude), 1e-300)
        differs.append(
            abs(a.amplitude - b.amplitude) > rel_tol * big
            or a.state != b.state
            or a.mesh_period != b.mesh_period
        )
    intervals: list[tuple[float, float]] = []
    start: int | None = None
    for i, d in enumerate([*differs, False]):
        if d and start is None:
            start = i
        elif not d and start is not None:
            seg = result.values[start:i]
            intervals.append((float(seg.min()), float(seg.max())))
            start = None
    return intervals


# ---------------------------------------------------------------------------------------------
# waterfall
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class WaterfallResult:
    """Amplitude spectra of one displacement against speed, per crack depth.

    Attributes
    ----------
    speeds : ndarray, shape (n_speed,)
        Pinion speeds [rad/s].
    crack_depths : tuple of float
        Crack depths [m].
    dof : str
        The displacement analysed (``y1`` …).
    bin_width_orders : float
        Spectral bin width in orders of the pinion speed (1 / recorded revolutions): bin k of the
        run at speed Ω lies at f = k · bin_width_orders · Ω / 2π [Hz].
    amplitudes : ndarray, shape (n_depth, n_speed, n_bins)
        One-sided amplitude spectrum [m] (nan for a failed run).
    response_amplitude : ndarray, shape (n_depth, n_speed)
        Half the peak-to-peak of the displacement over the record [m].
    mesh_amplitude : ndarray, shape (n_depth, n_speed)
        Spectral amplitude at the mesh frequency f_m [m].
    states : ndarray of str, shape (n_depth, n_speed)
        Motion state of each run ("failed" when it blew up).
    failures : tuple of str
        ``"depth=…, speed=…: reason"`` for every failed run.
    natural_frequencies : ndarray, shape (5,)
        Natural frequencies of the linear model at the mean stiffness of the healthy table [Hz].
    pinion_teeth : int
        z₁ (f_m = z₁ Ω / 2π).
    scenario_json : str
        The base scenario as JSON.
    settings_json : str
        The waterfall's settings (seed) as JSON; ``"{}"`` in files written before it was
        recorded.
    """

    speeds: FloatArray
    crack_depths: tuple[float, ...]
    dof: str
    bin_width_orders: float
    amplitudes: FloatArray
    response_amplitude: FloatArray
    mesh_amplitude: FloatArray
    states: NDArray[np.str_]
    failures: tuple[str, ...]
    natural_frequencies: FloatArray
    pinion_teeth: int
    scenario_json: str = field(repr=False)
    settings_json: str = field(default="{}", repr=False)

    @property
    def settings(self) -> dict[str, Any]:
        """Decoded ``settings_json``."""
        out: dict[str, Any] = json.loads(self.settings_json)
        return out

    def frequencies(self, speed_index: int) -> FloatArray:
        """Frequency of every bin at speed ``speed_index`` [Hz]."""
        f_rev = float(self.speeds[speed_index]) / (2.0 * math.pi)
        bins = np.arange(self.amplitudes.shape[2], dtype=np.float64)
        return np.asarray(bins * (self.bin_width_orders * f_rev), dtype=np.float64)

    def critical_speed(self, depth_index: int = 0, *, refine: bool = True) -> tuple[float, float]:
        """``(speed [rad/s], amplitude [m])`` at the peak of the response amplitude vs speed.

        With ``refine`` the peak is located by a parabola through the grid maximum and its two
        neighbours (the amplitude is the parabola's vertex value); else the grid maximum.

        Raises
        ------
        ValueError
            No completed run at this depth, or no peak inside the grid: the largest amplitude
            is at the first or last completed speed, where the response may still be rising
            (the message gives that speed; widen the grid past it).
        """
        i = self._peak_index(depth_index)
        amp = self.response_amplitude[depth_index]
        w, a = float(self.speeds[i]), float(amp[i])
        if refine and 0 < i < amp.size - 1 and np.all(np.isfinite(amp[i - 1 : i + 2])):
            x = self.speeds[i - 1 : i + 2]
            coef = np.polyfit(x - x[1], amp[i - 1 : i + 2], 2)
            if coef[0] < 0:
                dx = -coef[1] / (2 * coef[0])
                if abs(dx) <= max(abs(x[2] - x[1]), abs(x[1] - x[0])):
                    w = float(x[1] + dx)
                    a = float(np.polyval(coef, dx))
        return w, a

    def _peak_index(self, depth_index: int) -> int:
        """Grid index of the largest amplitude at ``depth_index``; ``ValueError`` when there is
        no completed run or the largest is at an end of the completed speeds."""
        amp = self.response_amplitude[depth_index]
        done = np.flatnonzero(np.isfinite(amp))
        if done.size == 0:
            raise ValueError("no completed run at this crack depth")
        i = int(np.nanargmax(amp))
        if i in (done[0], done[-1]):
            end = "lowest" if i == done[0] else "highest"
            rpm = float(self.speeds[i]) * 60.0 / (2.0 * math.pi)
            raise ValueError(
                f"no peak inside the speed grid: the largest amplitude is at its {end} speed, "
                f"{rpm:.6g} r/min; widen the grid past it"
            )
        return i

    def to_frame(self) -> pd.DataFrame:
        """Tidy table, one row per (crack depth, speed): amplitudes, state, critical flags
        (``is_peak`` marks the critical speed's grid point; none when the largest amplitude is
        at an end of the grid, see :meth:`critical_speed`)."""
        import pandas as pd

        rows = []
        for di, depth in enumerate(self.crack_depths):
            try:
                peak = self._peak_index(di)
            except ValueError:
                peak = -1
            for si, speed in enumerate(self.speeds):
                rows.append(
                    {
                        "crack_depth": depth,
                        "speed": float(speed),
                        "speed_rpm": float(speed) * 60.0 / (2.0 * math.pi),
                        "mesh_frequency": self.pinion_teeth * float(speed) / (2.0 * math.pi),
                        "response_amplitude": float(self.response_amplitude[di, si]),
                        "mesh_amplitude": float(self.mesh_amplitude[di, si]),
                        "state": str(self.states[di, si]),
                        "is_peak": si == peak,
                    }
                )
        return pd.DataFrame(rows)

    def save(self, path: str | Path) -> Path:
        """Write one ``.npz`` file atomically; returns the path."""
        dest = Path(path)
        if dest.suffix != ".npz":
            raise ValueError(f"path = {str(path)!r}: a waterfall file must end in .npz")
        meta = {
            "format": "gearfault.waterfall",
            "format_version": FORMAT_VERSION,
            "crack_depths": list(self.crack_depths),
            "dof": self.dof,
            "bin_width_orders": self.bin_width_orders,
            "failures": list(self.failures),
            "pinion_teeth": self.pinion_teeth,
            "scenario": json.loads(self.scenario_json),
            "settings": json.loads(self.settings_json),
        }
        arrays = {
            "meta": np.array(json.dumps(meta, allow_nan=True)),
            "speeds": self.speeds,
            "amplitudes": self.amplitudes,
            "response_amplitude": self.response_amplitude,
            "mesh_amplitude": self.mesh_amplitude,
            "states": np.asarray(self.states, dtype=str),
            "natural_frequencies": self.natural_frequencies,
        }
        write_npz(dest, arrays)  # fixed member metadata: the same waterfall, the same bytes
        return dest

    @classmethod
    def load(cls, path: str | Path) -> WaterfallResult:
        """Read a file written by :meth:`save`."""
        with np.load(Path(path), allow_pickle=False) as data:
            meta = json.loads(str(data["meta"]))
            if meta.get("format") != "gearfault.waterfall":
                raise ValueError(f"{path}: not a gearfault waterfall file")
            return cls(
                speeds=np.array(data["speeds"]),
                crack_depths=tuple(float(d) for d in meta["crack_depths"]),
                dof=meta["dof"],
                bin_width_orders=float(meta["bin_width_orders"]),
                amplitudes=np.array(data["amplitudes"]),
                response_amplitude=np.array(data["response_amplitude"]),
                mesh_amplitude=np.array(data["mesh_amplitude"]),
                states=np.array(data["states"]),
                failures=tuple(meta["failures"]),
                natural_frequencies=np.array(data["natural_frequencies"]),
                pinion_teeth=int(meta["pinion_teeth"]),
                scenario_json=json.dumps(meta["scenario"], allow_nan=True),
                settings_json=json.dumps(meta.get("settings", {}), allow_nan=True),
            )


@dataclass(frozen=True, eq=False)
class _WaterfallTask:
    scenario: Scenario
    table: StiffnessTable
    crack: Crack | None
    speed: float
    dof_index: int
    max_order: float
    series_every: int
    seed_entropy: int | Sequence[int]
    seed_key: tuple[int, ...]


def _run_waterfall_point(task: _WaterfallTask) -> tuple[str, FloatArray, float, float]:
    """(state, spectrum [m], response amplitude [m], mesh amplitude [m]) of one speed."""
    from gearfault.plots.response import amplitude_spectrum

    op = dataclasses.replace(task.scenario.operating, speed=task.speed)
    analysis = analyse_run(
        task.scenario.pair,
        op,
        task.table,
        task.scenario.integration,
        crack=task.crack,
        lyapunov=False,
        series_every=task.series_every,
        seed=np.random.SeedSequence(task.seed_entropy, spawn_key=task.seed_key),
    )
    signal = analysis.series_state[:, task.dof_index]
    dt = float(analysis.series_time[1] - analysis.series_time[0])
    _, amp = amplitude_spectrum(signal, dt)
    revs = task.scenario.integration.record_revolutions
    z1 = analysis.pinion_teeth
    n_bins = round(task.max_order * revs) + 1
    spectrum = np.full(n_bins, np.nan)
    spectrum[: min(n_bins, amp.size)] = amp[:n_bins]
    mesh_bin = z1 * revs
    mesh_amp = float(amp[mesh_bin]) if mesh_bin < amp.size else math.nan
    response = 0.5 * float(np.ptp(signal))
    return analysis.state, spectrum, response, mesh_amp


def waterfall(
    speeds: ArrayLike,
    *,
    crack_depths: Sequence[float] = (0.0, 4e-3),
    scenario: Scenario | None = None,
    dof: str = "y1",
    max_order: float | None = None,
    samples_per_mesh_period: int = 16,
    stiffness_tables: Mapping[float, StiffnessTable] | None = None,
    seed: int | np.random.SeedSequence | None = 0,
    backend: Backend = "loky",
    n_workers: int | None = None,
    scheduler: Any = None,
    progress: bool = True,
    local_cluster_kwargs: dict[str, Any] | None = None,
) -> WaterfallResult:
    """Amplitude spectra of one displacement against speed (Fig. 7), per crack depth.

    Parameters
    ----------
    speeds : array_like
        Pinion speeds [rad/s].
    crack_depths : sequence of float
        Crack depths [m] (0 = healthy).
    scenario : Scenario, optional
        Pair, base operating point, crack angle/tooth and integration options.
    dof : {"y1", "z1", "y2", "z2", "x"}
        Displacement analysed.
    max_order : float, optional
        Highest spectral order kept [multiples of the pinion speed] (default 3 z₁: three mesh
        harmonics).
    samples_per_mesh_period : int
        Sampling of the series for the spectrum (a divisor of the steps per mesh period;
        Nyquist = samples/2 × f_m).
    stiffness_tables : mapping of float to StiffnessTable, optional
        Tables per crack depth [m → table] instead of the potential-energy model.
    seed : int or SeedSequence or None
        Root seed (0–1 test frequencies).
    backend, n_workers, scheduler, progress, local_cluster_kwargs
        Execution (:func:`gearfault.parallel.run_tasks`).

    Returns
    -------
    WaterfallResult
    """
    from gearfault.simulator.dynamics.model import DOF_NAMES, build_model

    scenario = Scenario() if scenario is None else scenario
    w = _as_values(speeds, "speeds")
    if np.any(w <= 0):
        raise ValueError(f"speeds must be > 0 rad/s, got min {w.min():g}")
    for value in w:
        dataclasses.replace(scenario.operating, speed=float(value))
    depths = tuple(float(d) for d in _as_values(crack_depths, "crack_depths"))
    if dof not in DOF_NAMES:
        raise ValueError(f"dof = {dof!r}; choose one of {DOF_NAMES}")
    _check_execution(backend, n_workers, scheduler)
    n = scenario.integration.steps_per_mesh_period
    if samples_per_mesh_period < 2 or n % samples_per_mesh_period:
        raise ValueError(
            f"samples_per_mesh_period = {samples_per_mesh_period} must be >= 2 and divide the "
            f"steps per mesh period ({n})"
        )
    z1 = scenario.pair.pinion.teeth
    order = 3.0 * z1 if max_order is None else float(max_order)
    nyquist_order = z1 * samples_per_mesh_period / 2.0
    if not 0 < order <= nyquist_order:
        raise ValueError(
            f"max_order = {order:g} is out of range; allowed (0, {nyquist_order:g}] for "
            f"{samples_per_mesh_period} samples per mesh period"
        )
    tables = _tables_for(scenario, depths, "operating", stiffness_tables)
    base = _base_crack(scenario)
    root = _root_seed(seed)
    tasks = []
    for di, depth in enumerate(depths):
        crack = None if depth == 0.0 else dataclasses.replace(base, depth=depth)
        table = tables[di]
        assert table is not None
        for si, speed in enumerate(w):
            tasks.append(
                _WaterfallTask(
                    scenario=scenario,
                    table=table,
                    crack=crack,
                    speed=float(speed),
                    dof_index=DOF_NAMES.index(dof),
                    max_order=order,
                    series_every=n // samples_per_mesh_period,
                    seed_entropy=root.entropy,  # type: ignore[arg-type]
                    seed_key=(*root.spawn_key, di, si),
                )
            )
    results = _execute(
        tasks,
        _run_waterfall_point,
        backend,
        n_workers,
        scheduler,
        progress,
        "waterfall",
        local_cluster_kwargs,
    )
    revs = scenario.integration.record_revolutions
    n_bins = round(order * revs) + 1
    amps = np.full((len(depths), w.size, n_bins), np.nan)
    response = np.full((len(depths), w.size), np.nan)
    mesh = np.full((len(depths), w.size), np.nan)
    states = np.full((len(depths), w.size), "failed", dtype=object)
    failures = []
    for task_index, res in enumerate(results):
        di, si = divmod(task_index, w.size)
        if res.ok:
            state, spectrum, resp, mesh_amp = res.value
            amps[di, si] = spectrum
            response[di, si] = resp
            mesh[di, si] = mesh_amp
            states[di, si] = state
        else:
            failures.append(
                f"crack depth {depths[di]:g} m, speed {w[si] * 60 / (2 * math.pi):.6g} r/min: "
                f"{' '.join(str(res.error).split())}"
            )
    healthy = tables[0] if tables[0] is not None else None
    model = build_model(scenario.pair, scenario.operating, healthy)  # type: ignore[arg-type]
    return WaterfallResult(
        speeds=w,
        crack_depths=depths,
        dof=dof,
        bin_width_orders=1.0 / revs,
        amplitudes=amps,
        response_amplitude=response,
        mesh_amplitude=mesh,
        states=np.asarray(states.astype(str)),
        failures=tuple(failures),
        natural_frequencies=model.natural_frequencies(),
        pinion_teeth=z1,
        scenario_json=_scenario_json(scenario),
        settings_json=json.dumps(
            {"seed_entropy": root.entropy, "seed_spawn_key": list(root.spawn_key)}, default=str
        ),
    )
