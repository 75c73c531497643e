"""Dataset recipes: a TOML file naming the design, the sensor, the records and the label rule.

A recipe is read strictly: an unknown key or a value of the wrong type is an error naming the
key.  All values are SI (m, rad, rad/s, N·m).  Layout (every section but ``[design]`` optional)::

    name = "reference"
    description = "..."
    seed = 20240517                      # root seed of the design and of every run's noise

    [design]
    method = "sobol"                     # "grid", "sobol" or "lhs"
    points = 64                          # operating points (sobol: a power of 2; not for grid)
    cracks_per_point = 3                 # random cracked runs per operating point (sobol / lhs)
    # crack_grid = true                  # … or every point gets the grid of [design.crack]
    scramble = true                      # scrambled Sobol' / randomised LHS (seeded)
    chunk_runs = 32                      # runs per chunk on disk (groups are never split)

    [design.operating]                   # a number (fixed), a list (levels) or a range table
    speed = { min = 900.0, max = 1150.0 }            # rad/s
    backlash = { min = 0.0, max = 4.5e-5, count = 4 }  # count: grid points of a range
    error_amplitude = [1.0e-5, 3.0e-5]
    mesh_damping_ratio = { min = 0.03, max = 0.1, scale = "log" }

    [design.crack]                       # the cracked runs; the healthy twin (q = 0) is added
    depth = { min = 5.0e-4, max = 4.0e-3 }            # m, > 0
    angle = 0.3490658503988659                        # rad

    [sensor]
    quantity = "acceleration"            # "displacement", "velocity" or "acceleration"
    coordinate = "y1"                    # the DOF the sensor sees (pinion y by default)
    samples_per_mesh_period = 32         # sensor sampling (divides steps_per_mesh_period)
    snr_db = inf                         # measurement noise; also a level list or a range
    noisy_sections = true                # the section points carry the same noise

    [sections]
    coordinates = ["y1", "v_y1"]         # the two state coordinates of both sections

    [record]
    spectrum_revolutions = 8             # last revolutions used for the amplitude spectrum
    spectrum_max_mesh_harmonic = 4.5     # spectrum kept up to this multiple of f_m (>= 4)
    spectrum_window = "boxcar"
    series_revolutions = 2               # last revolutions kept as a down-sampled series
    series_samples_per_mesh_period = 8
    features = true                      # f_ condition-indicator columns

    [analysis]
    lyapunov = true                      # or false, or "auto" (only for non-periodic runs)
    zero_one = true                      # the 0–1 test (same choices)
    max_period = 64
    rel_tol = 1.0e-3
    lyapunov_extension = 16              # undecided exponents averaged up to 16 records

    [labels]                             # the ground-truth rule (gearfault.simulator.labels)
    ...

    [pair.pinion] / [pair.gear] / [mesh] / [integration]   # as in a scenario config file

The design has two groups of dimensions: the **operating** dimensions (shared by an operating
point's healthy twin and its cracked runs; ``noise_snr_db`` of ``[sensor]`` belongs here) and
the **crack** dimensions (depth, angle).  A grid design takes the Cartesian product of every
dimension's values (a range needs ``count``); a random design draws ``points`` operating points
from one scrambled Sobol' or Latin-hypercube sequence over the non-fixed operating dimensions,
and ``cracks_per_point`` cracks per point, the j-th crack of every point from further dimensions
of that same sequence (so the cracks are spread as evenly against the operating point as the
operating dimensions against each other).  Each operating point is a **group**: run 0 of the
group is the healthy twin, the others are cracked.
"""

from __future__ import annotations

import dataclasses
import hashlib
import itertools
import json
import math
import os
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np

from gearfault import assumptions as A
from gearfault.params import Crack, GearPair, IntegrationOptions, MeshOptions, Operating
from gearfault.simulator.labels import LabelThresholds

__all__ = [
    "CRACK_DIMENSIONS",
    "OPERATING_DIMENSIONS",
    "AnalysisSettings",
    "Design",
    "ParameterSpec",
    "Recipe",
    "RecordSettings",
    "RunSpec",
    "SensorSettings",
    "load_recipe",
    "recipe_from_dict",
    "recipe_to_dict",
]

OPERATING_DIMENSIONS: tuple[str, ...] = (
    "speed",
    "input_torque",
    "backlash",
    "mean_error",
    "error_amplitude",
    "error_phase",
    "mesh_damping_ratio",
    "bearing_damping_ratio",
)
"""Fields of :class:`~gearfault.params.Operating` a design may vary (SI)."""

CRACK_DIMENSIONS: tuple[str, ...] = ("depth", "angle")
"""Fields of :class:`~gearfault.params.Crack` a design may vary (m, rad)."""

NOISE_DIMENSION = "noise_snr_db"
"""Name of the noise level as a design dimension (from ``[sensor] snr_db``) [dB]."""

DESIGN_SEED_TAG = 0x6DE5
"""Second entropy word of the design's seed sequence (keeps it apart from the run seeds)."""

PLAN_SCHEME = 2
"""Version of the way a random design is drawn (part of a random design's :meth:`Recipe.sha256`).

1: each crack from its own scrambled sequence, paired index by index with the operating
points (their draws were dependent: crack depth rank-correlated with speed); 2: one joint
sequence over the operating and crack dimensions."""

Method = Literal["grid", "sobol", "lhs"]
SensorQuantity = Literal["displacement", "velocity", "acceleration"]

_DOF_NAMES = ("y1", "z1", "y2", "z2", "x")
_STATE_NAMES = (*_DOF_NAMES, *(f"v_{n}" for n in _DOF_NAMES))
_WINDOWS = ("boxcar", "hann", "hamming", "blackmanharris", "flattop")
_SENSOR_UNITS = {"displacement": "m", "velocity": "m/s", "acceleration": "m/s²"}


# ---------------------------------------------------------------------------------------------
# strict value checks
# ---------------------------------------------------------------------------------------------
def _is_real(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def _real(where: str, value: Any, *, allow_inf: bool = False) -> float:
    if not _is_real(value):
        raise ValueError(
            f"recipe {where} = {value!r} has the wrong type ({type(value).__name__}); "
            "expected a number"
        )
    v = float(value)
    if math.isnan(v) or (math.isinf(v) and not allow_inf):
        raise ValueError(f"recipe {where} = {value!r} must be a finite number")
    return v


def _integer(where: str, value: Any, lo: int, hi: int | None = None) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise ValueError(
            f"recipe {where} = {value!r} has the wrong type ({type(value).__name__}); "
            "expected a whole number"
        )
    if value < lo or (hi is not None and value > hi):
        top = "inf" if hi is None else str(hi)
        raise ValueError(f"recipe {where} = {value} is out of range; allowed [{lo}, {top}]")
    return int(value)


def _boolean(where: str, value: Any) -> bool:
    if not isinstance(value, bool):
        raise ValueError(
            f"recipe {where} = {value!r} has the wrong type ({type(value).__name__}); "
            "expected true or false"
        )
    return value


def _text(where: str, value: Any, choices: Sequence[str] | None = None) -> str:
    if not isinstance(value, str):
        raise ValueError(
            f"recipe {where} = {value!r} has the wrong type ({type(value).__name__}); "
            "expected a string"
        )
    if choices is not None and value not in choices:
        raise ValueError(
            f"recipe {where} = {value!r} is not allowed; choose one of {tuple(choices)}"
        )
    return value


def _table(where: str, value: Any) -> dict[str, Any]:
    if not isinstance(value, dict):
        raise ValueError(
            f"recipe [{where}] must be a table of keys, got {type(value).__name__} {value!r}"
        )
    return value


def _only(where: str, data: Mapping[str, Any], allowed: Sequence[str]) -> None:
    unknown = sorted(set(data) - set(allowed))
    if unknown:
        raise ValueError(
            f"recipe [{where}]: unknown key(s) {unknown}; allowed keys are {sorted(allowed)}"
        )


# ---------------------------------------------------------------------------------------------
# one design dimension
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class ParameterSpec:
    """The values one design dimension takes.

    Parameters
    ----------
    name : str
        The dimension (a field of Operating or Crack, or ``noise_snr_db``).
    kind : {"fixed", "levels", "range"}
        One value, a list of discrete levels, or a continuous range.
    values : tuple of float
        The value (fixed) or the levels, in the dimension's SI unit.
    low, high : float
        The range's bounds (``kind == "range"``), ``low <= high``, in the dimension's SI unit.
    scale : {"linear", "log"}
        How a range is filled (log needs ``low > 0``).
    count : int
        Grid points of a range in a grid design (0 = not given).
    """

    name: str
    kind: Literal["fixed", "levels", "range"]
    values: tuple[float, ...] = ()
    low: float = math.nan
    high: float = math.nan
    scale: Literal["linear", "log"] = "linear"
    count: int = 0

    def __post_init__(self) -> None:
        where = f"[design] {self.name}"
        _text(f"{where} kind", self.kind, ("fixed", "levels", "range"))
        _text(f"{where}.scale", self.scale, ("linear", "log"))
        _integer(f"{where}.count", self.count, 0, 100000)
        noise = self.name == NOISE_DIMENSION  # only an SNR may be inf (no noise)
        values = tuple(_real(f"{where}", v, allow_inf=noise) for v in self.values)
        object.__setattr__(self, "values", values)
        if self.kind == "fixed" and len(values) != 1:
            raise ValueError(f"recipe {where}: a fixed value needs exactly one, got {values!r}")
        if self.kind == "levels" and (not values or len(set(values)) != len(values)):
            raise ValueError(f"recipe {where} = {list(values)!r}: give distinct levels")
        if self.kind == "range":
            low, high = _real(f"{where}.min", self.low), _real(f"{where}.max", self.high)
            if not low <= high:
                raise ValueError(f"recipe {where}: min = {low:g} must not exceed max = {high:g}")
            if self.scale == "log" and low <= 0:
                raise ValueError(f"recipe {where}: scale = 'log' needs min > 0, got {low:g}")

    @property
    def varies(self) -> bool:
        """True unless the dimension is fixed (or a single level)."""
        return not (self.kind == "fixed" or (self.kind == "levels" and len(self.values) == 1))

    def grid_values(self) -> tuple[float, ...]:
        """The values of a grid design (a range needs ``count``)."""
        if self.kind in ("fixed", "levels"):
            return self.values
        if self.count < 1:
            raise ValueError(
                f"recipe [design] {self.name}: a range in a grid design needs count = N "
                "(number of grid points)"
            )
        if self.count == 1:
            return (self.low,)
        if self.scale == "log":
            grid = np.geomspace(self.low, self.high, self.count)
        else:
            grid = np.linspace(self.low, self.high, self.count)
        return tuple(float(v) for v in grid)

    def from_unit(self, u: np.ndarray) -> np.ndarray:
        """Map samples ``u`` in [0, 1) [dimensionless] to values [the dimension's SI unit]
        (levels: equal-probability bins)."""
        u = np.asarray(u, dtype=np.float64)
        if self.kind == "fixed":
            return np.full(u.shape, self.values[0])
        if self.kind == "levels":
            index = np.minimum((u * len(self.values)).astype(np.int64), len(self.values) - 1)
            return np.asarray(self.values, dtype=np.float64)[index]
        if self.scale == "log":
            return np.asarray(
                np.exp(math.log(self.low) + u * (math.log(self.high) - math.log(self.low)))
            )
        return self.low + u * (self.high - self.low)

    def to_toml_value(self) -> Any:
        """The TOML form (number, list or table) of this spec."""
        if self.kind == "fixed":
            return self.values[0]
        if self.kind == "levels":
            return list(self.values)
        out: dict[str, Any] = {"min": self.low, "max": self.high, "scale": self.scale}
        if self.count:
            out["count"] = self.count
        return out


def parse_spec(name: str, where: str, value: Any, *, allow_inf: bool = False) -> ParameterSpec:
    """A :class:`ParameterSpec` from its TOML form: a number, a list or ``{min, max, …}``."""
    if _is_real(value):
        return ParameterSpec(name, "fixed", (_real(where, value, allow_inf=allow_inf),))
    if isinstance(value, list):
        if not value:
            raise ValueError(f"recipe {where} = [] must list at least one level")
        levels = tuple(_real(f"{where}[{i}]", v, allow_inf=allow_inf) for i, v in enumerate(value))
        if len(set(levels)) != len(levels):
            raise ValueError(f"recipe {where} = {value!r} repeats a level")
        return ParameterSpec(name, "levels", levels)
    if isinstance(value, dict):
        _only(where, value, ("min", "max", "scale", "count"))
        for key in ("min", "max"):
            if key not in value:
                raise ValueError(f"recipe {where}: a range needs both min and max (missing {key})")
        low = _real(f"{where}.min", value["min"])
        high = _real(f"{where}.max", value["max"])
        if not low <= high:
            raise ValueError(f"recipe {where}: min = {low:g} must not exceed max = {high:g}")
        scale = _text(f"{where}.scale", value.get("scale", "linear"), ("linear", "log"))
        if scale == "log" and low <= 0:
            raise ValueError(f"recipe {where}: scale = 'log' needs min > 0, got {low:g}")
        count = _integer(f"{where}.count", value.get("count", 0), 0, 100000)
        return ParameterSpec(name, "range", (), low, high, scale, count)  # type: ignore[arg-type]
    raise ValueError(
        f"recipe {where} = {value!r} has the wrong type ({type(value).__name__}); expected a "
        "number, a list of levels or a table {min, max, scale, count}"
    )


# ---------------------------------------------------------------------------------------------
# sections of the recipe
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Design:
    """How the runs are chosen.

    Parameters
    ----------
    method : {"grid", "sobol", "lhs"}
        Full grid, scrambled Sobol' sequence or Latin hypercube (``scipy.stats.qmc``).
    points : int
        Operating points of a random design (Sobol': a power of 2); 0 for a grid.
    cracks_per_point : int
        Cracked runs per operating point (0: healthy runs only); for a crack grid the number
        of combinations of the crack dimensions' grid values.
    crack_grid : bool
        Every operating point gets every combination of the crack dimensions' grid values
        (always for a grid design; ``crack_grid = true`` in a random design pairs every
        random operating point with the same crack grid).
    scramble : bool
        Scramble the Sobol' sequence / randomise the LHS (seeded by the recipe's seed).
    chunk_runs : int
        Target number of runs per chunk (a chunk holds whole groups).
    operating : dict of str to ParameterSpec
        Every operating dimension plus ``noise_snr_db``.
    crack : dict of str to ParameterSpec
        The crack dimensions ``depth`` [m] and ``angle`` [rad].
    crack_tooth : int
        Index of the cracked pinion tooth.
    """

    method: Method
    points: int
    cracks_per_point: int
    scramble: bool
    chunk_runs: int
    operating: dict[str, ParameterSpec]
    crack: dict[str, ParameterSpec]
    crack_tooth: int = 0
    crack_grid: bool = False

    def __post_init__(self) -> None:
        _text("[design].method", self.method, ("grid", "sobol", "lhs"))
        _integer("[design].points", self.points, 0, 10_000_000)
        # a crack grid's count is the product of its grids (the 1000 cap is the parser's, on
        # a cracks_per_point the user gives)
        grid = self.cracks_on_grid
        _integer("[design].cracks_per_point", self.cracks_per_point, 0, None if grid else 1000)
        _integer("[design].chunk_runs", self.chunk_runs, 1, 100000)
        _integer("[design.crack].tooth", self.crack_tooth, 0)
        _boolean("[design].scramble", self.scramble)
        _boolean("[design].crack_grid", self.crack_grid)
        for table, specs in (("operating", self.operating), ("crack", self.crack)):
            for name, spec in specs.items():
                if not isinstance(spec, ParameterSpec) or spec.name != name:
                    raise ValueError(
                        f"recipe [design.{table}].{name} must be the ParameterSpec of {name!r}, "
                        f"got {spec!r}"
                    )

    @property
    def cracks_on_grid(self) -> bool:
        """Every operating point gets the crack grid (a grid design, or ``crack_grid``)."""
        return self.crack_grid or self.method == "grid"


@dataclass(frozen=True)
class SensorSettings:
    """The measured signal: which quantity of which DOF, how often, how noisy.

    Parameters
    ----------
    quantity : {"displacement", "velocity", "acceleration"}
        What the sensor measures (m, m/s, m/s²).
    coordinate : str
        The DOF (``"y1"`` = pinion bearing displacement along the line of action).
    samples_per_mesh_period : int
        Sensor samples per mesh period; must divide the RK4 steps per mesh period.
    noisy_sections : bool
        Add the same measurement noise (at the same SNR, per coordinate) to the section points.
    """

    quantity: SensorQuantity = "acceleration"
    coordinate: str = "y1"
    samples_per_mesh_period: int = 32
    noisy_sections: bool = True

    def __post_init__(self) -> None:
        _text("[sensor].quantity", self.quantity, tuple(_SENSOR_UNITS))
        _text("[sensor].coordinate", self.coordinate, _DOF_NAMES)
        _integer("[sensor].samples_per_mesh_period", self.samples_per_mesh_period, 2)
        _boolean("[sensor].noisy_sections", self.noisy_sections)

    @property
    def unit(self) -> str:
        """SI unit of the sensor signal."""
        return _SENSOR_UNITS[self.quantity]


@dataclass(frozen=True)
class RecordSettings:
    """What each run keeps besides its sections.

    Parameters
    ----------
    spectrum_revolutions : int
        The last this many recorded revolutions give the amplitude spectrum (resolution
        f_r / spectrum_revolutions).
    spectrum_max_mesh_harmonic : float
        The spectrum is kept up to this multiple of the mesh frequency (≥ 4).
    spectrum_window : str
        Window of the spectrum (``"boxcar"`` is exact for revolution-periodic signals).
    series_revolutions : int
        The last this many revolutions are kept as a down-sampled series.
    series_samples_per_mesh_period : int
        Samples per mesh period of that series (band-limited Fourier resampling).
    features : bool
        Add ``f_`` condition-indicator columns (:mod:`gearfault.features`) of the sensor signal.
    """

    spectrum_revolutions: int = 8
    spectrum_max_mesh_harmonic: float = 4.5
    spectrum_window: str = "boxcar"
    series_revolutions: int = 2
    series_samples_per_mesh_period: int = 8
    features: bool = True

    def __post_init__(self) -> None:
        # the bounds that need the sensor and the record length: Recipe.__post_init__
        for key in ("spectrum_revolutions", "series_revolutions"):
            _integer(f"[record].{key}", getattr(self, key), 1)
        _integer("[record].series_samples_per_mesh_period", self.series_samples_per_mesh_period, 2)
        _real("[record].spectrum_max_mesh_harmonic", self.spectrum_max_mesh_harmonic)
        _text("[record].spectrum_window", self.spectrum_window, _WINDOWS)
        _boolean("[record].features", self.features)


@dataclass(frozen=True)
class AnalysisSettings:
    """Options of :func:`gearfault.simulator.analysis.analyse_run` for every run.

    Parameters
    ----------
    lyapunov : bool or "auto"
        Compute the largest Lyapunov exponent (tangent kernel); ``"auto"``: only for runs whose
        strobes do not repeat (a periodic run is decided by its period; its exponent is nan).
    zero_one : bool or "auto"
        Compute the 0–1 test K (same choices).
    max_period : int
        Longest period tried at the mesh strobe [mesh periods].
    rel_tol : float
        Period tolerance relative to each coordinate's extent.
    lyapunov_extension : int
        Longest average of an exponent that the record leaves undecided, in records: 1 (never
        extended), 4, 16, 64 or 256 (``analyse_run``'s ``lyapunov_extension``).
    """

    lyapunov: bool | str = True
    zero_one: bool | str = True
    max_period: int = 64
    rel_tol: float = 1e-3
    lyapunov_extension: int = int(A.LYAPUNOV_EXTENSION.value)

    def __post_init__(self) -> None:
        for key in ("lyapunov", "zero_one"):
            value = getattr(self, key)
            if value != "auto" and not isinstance(value, bool):
                raise ValueError(
                    f"recipe [analysis].{key} = {value!r} is not allowed; choose true, false or "
                    "'auto'"
                )
        _integer("[analysis].max_period", self.max_period, 1)
        allowed = A.LYAPUNOV_EXTENSIONS
        if self.lyapunov_extension not in allowed or isinstance(self.lyapunov_extension, bool):
            raise ValueError(
                f"recipe [analysis].lyapunov_extension = {self.lyapunov_extension!r} is not "
                f"allowed; choose {', '.join(map(str, allowed[:-1]))} or {allowed[-1]} (records)"
            )
        rel_tol = _real("[analysis].rel_tol", self.rel_tol)
        if not 0.0 < rel_tol < 1.0:
            raise ValueError(
                f"recipe [analysis].rel_tol = {rel_tol:g} is out of range; allowed (0, 1)"
            )


@dataclass(frozen=True)
class RunSpec:
    """One run of the plan.

    Attributes
    ----------
    run_id : int
        Unique id, 0 … n − 1 in plan order.
    group : int
        Operating-point index; all runs of a group share the operating point.
    chunk : int
        Chunk (on-disk part) holding the run.
    twin_run_id : int
        The group's healthy run (itself for a healthy run).
    operating : Operating
        The operating point.
    crack : Crack or None
        The crack (None: healthy).
    noise_snr_db : float
        Measurement SNR [dB] (inf = no noise).
    """

    run_id: int
    group: int
    chunk: int
    twin_run_id: int
    operating: Operating
    crack: Crack | None
    noise_snr_db: float

    @property
    def cracked(self) -> bool:
        """True for a run with a crack of positive depth."""
        return self.crack is not None and self.crack.depth > 0


@dataclass(frozen=True)
class Recipe:
    """A validated dataset recipe (see the module docstring for the TOML layout)."""

    name: str
    description: str
    seed: int
    design: Design
    sensor: SensorSettings
    sections: tuple[str, str]
    record: RecordSettings
    analysis: AnalysisSettings
    labels: LabelThresholds
    pair: GearPair
    mesh: MeshOptions
    integration: IntegrationOptions
    source: dict[str, Any] = field(repr=False, compare=False, default_factory=dict)

    def __post_init__(self) -> None:
        # the value and cross-field checks, here so that a recipe built in Python is held to
        # them too
        _check_design_values(self.design)
        _check_consistency(self)
        _check_crack_fits(self)

    # -- the plan ----------------------------------------------------------------------------
    def operating_points(self) -> list[dict[str, float]]:
        """The operating points (values of every operating dimension), in plan order."""
        dims = (*OPERATING_DIMENSIONS, NOISE_DIMENSION)
        specs = [self.design.operating[d] for d in dims]
        if self.design.method == "grid":
            combos = itertools.product(*(s.grid_values() for s in specs))
            return [dict(zip(dims, (float(v) for v in c), strict=True)) for c in combos]
        varying = [i for i, s in enumerate(specs) if s.varies]
        unit = self._design_unit()[:, : len(varying)]
        columns: list[np.ndarray] = []
        for i, spec in enumerate(specs):
            if i in varying:
                columns.append(spec.from_unit(unit[:, varying.index(i)]))
            else:
                columns.append(spec.from_unit(np.zeros(self.design.points)))
        return [
            {d: float(columns[k][p]) for k, d in enumerate(dims)} for p in range(self.design.points)
        ]

    def crack_values(self, n_points: int) -> list[list[dict[str, float]]]:
        """For each operating point, the (depth [m], angle [rad]) of its cracked runs.

        Parameters
        ----------
        n_points : int
            Number of operating points; a random crack design needs the design's ``points``.
        """
        specs = [self.design.crack[d] for d in CRACK_DIMENSIONS]
        if self.design.cracks_on_grid:
            combos = [
                dict(zip(CRACK_DIMENSIONS, (float(v) for v in c), strict=True))
                for c in itertools.product(*(s.grid_values() for s in specs))
            ]
            if self.design.cracks_per_point == 0:
                combos = []
            return [list(combos) for _ in range(n_points)]
        if n_points != self.design.points:
            raise ValueError(
                f"n_points = {n_points}: random cracks are drawn with the design's "
                f"{self.design.points} operating points"
            )
        per_point: list[list[dict[str, float]]] = [[] for _ in range(n_points)]
        varying = [i for i, s in enumerate(specs) if s.varies]
        unit = self._design_unit()
        first = self._operating_dims()
        for j in range(self.design.cracks_per_point):
            block = unit[:, first + j * len(varying) : first + (j + 1) * len(varying)]
            for p in range(n_points):
                values = {}
                for i, spec in enumerate(specs):
                    u = block[p, varying.index(i)] if i in varying else 0.0
                    values[CRACK_DIMENSIONS[i]] = float(spec.from_unit(np.array([u]))[0])
                per_point[p].append(values)
        return per_point

    def _operating_dims(self) -> int:
        """Number of varying operating dimensions (noise level included)."""
        dims = (*OPERATING_DIMENSIONS, NOISE_DIMENSION)
        return sum(self.design.operating[d].varies for d in dims)

    def _design_unit(self) -> np.ndarray:
        """The random design's points in [0, 1)^d: one sequence over every drawn dimension.

        Columns: the varying operating dimensions (in ``OPERATING_DIMENSIONS`` order, then the
        noise level), then for each of the ``cracks_per_point`` cracks its varying crack
        dimensions.  One joint sequence keeps the cracks as evenly spread against the operating
        point as the operating dimensions are against each other; drawing them from separate
        scrambled Sobol' sequences paired index by index tied crack depth to speed (Spearman
        +0.79 in the reference set before plan scheme 2).
        """
        dims = self._operating_dims()
        if not self.design.cracks_on_grid:
            crack_dims = sum(self.design.crack[d].varies for d in CRACK_DIMENSIONS)
            dims += self.design.cracks_per_point * crack_dims
        return self._unit_samples(dims, self.design.points)

    def _unit_samples(self, dims: int, n: int) -> np.ndarray:
        """``n`` points in [0, 1)^dims of the design's seeded Sobol' or Latin-hypercube sequence."""
        if dims == 0:
            return np.zeros((n, 0))
        from scipy.stats import qmc

        seq = np.random.SeedSequence([self.seed, DESIGN_SEED_TAG, PLAN_SCHEME])
        rng = np.random.default_rng(seq)
        engine: qmc.QMCEngine
        if self.design.method == "sobol":
            engine = qmc.Sobol(d=dims, scramble=self.design.scramble, rng=rng)
            sample = engine.random_base2(round(math.log2(n)))
        else:
            engine = qmc.LatinHypercube(d=dims, scramble=self.design.scramble, rng=rng)
            sample = engine.random(n)
        return np.asarray(sample, dtype=np.float64)

    def plan(self) -> list[RunSpec]:
        """Every run: per operating point its healthy twin, then its cracked runs, chunked."""
        points = self.operating_points()
        cracks = self.crack_values(len(points))
        runs: list[RunSpec] = []
        chunk, in_chunk = 0, 0
        for group, (values, group_cracks) in enumerate(zip(points, cracks, strict=True)):
            size = 1 + len(group_cracks)
            if in_chunk and in_chunk + size > self.design.chunk_runs:
                chunk, in_chunk = chunk + 1, 0
            op_values = {d: values[d] for d in OPERATING_DIMENSIONS}
            try:
                operating = Operating(**op_values)
            except ValueError as exc:
                raise ValueError(
                    f"recipe [design.operating], operating point {group}: {exc}"
                ) from exc
            twin = len(runs)
            snr = values[NOISE_DIMENSION]
            runs.append(RunSpec(twin, group, chunk, twin, operating, None, snr))
            for crack_values in group_cracks:
                try:
                    crack = Crack(
                        depth=crack_values["depth"],
                        angle=crack_values["angle"],
                        gear="pinion",
                        tooth=self.design.crack_tooth,
                    )
                    from gearfault.simulator.mesh.geometry import check_crack

                    check_crack(self.pair, crack)
                except ValueError as exc:
                    raise ValueError(
                        f"recipe [design.crack], operating point {group}: {exc}"
                    ) from exc
                runs.append(RunSpec(len(runs), group, chunk, twin, operating, crack, snr))
            in_chunk += size
        return runs

    @property
    def thresholds(self) -> dict[str, Any]:
        """The label rule's thresholds (written into the manifest)."""
        return dataclasses.asdict(self.labels)

    def to_dict(self) -> dict[str, Any]:
        """The normalised recipe (every default filled in) as a plain dict."""
        return recipe_to_dict(self)

    def sha256(self) -> str:
        """Digest of the normalised recipe (canonical JSON), with the plan scheme for a random
        design.

        The plan scheme of a Sobol' or Latin-hypercube design is part of it so that a dataset
        begun under another way of drawing the plan is not resumed with this one's runs; a grid
        plan has not changed, and its digest is the recipe's alone.
        """
        content = self.to_dict()
        if self.design.method != "grid":
            content = {"plan_scheme": PLAN_SCHEME, **content}
        text = json.dumps(content, sort_keys=True, allow_nan=True, separators=(",", ":"))
        return hashlib.sha256(text.encode("utf-8")).hexdigest()


# ---------------------------------------------------------------------------------------------
# parsing
# ---------------------------------------------------------------------------------------------
_TOP_KEYS = (
    "name",
    "description",
    "seed",
    "design",
    "sensor",
    "sections",
    "record",
    "analysis",
    "labels",
    "pair",
    "mesh",
    "integration",
)


def _settings(cls: type, where: str, data: Any) -> Any:
    """A settings dataclass from a table, strictly (unknown keys, wrong types refused)."""
    table = _table(where, data)
    names = [f.name for f in dataclasses.fields(cls)]
    _only(where, table, names)
    defaults = cls()
    kwargs: dict[str, Any] = {}
    for key, value in table.items():
        default = getattr(defaults, key)
        label = f"[{where}].{key}"
        if cls is AnalysisSettings and key in ("lyapunov", "zero_one"):
            kwargs[key] = value  # bool or "auto": AnalysisSettings checks it
        elif isinstance(default, bool):
            kwargs[key] = _boolean(label, value)
        elif isinstance(default, int):
            kwargs[key] = _integer(label, value, 0)
        elif isinstance(default, float):
            kwargs[key] = _real(label, value)
        else:
            kwargs[key] = _text(label, value)
    return cls(**kwargs)


def _parse_design(data: Any) -> Design:
    table = _table("design", data)
    _only(
        "design",
        table,
        (
            "method",
            "points",
            "cracks_per_point",
            "crack_grid",
            "scramble",
            "chunk_runs",
            "operating",
            "crack",
        ),
    )
    if "method" not in table:
        raise ValueError("recipe [design] needs method = 'grid', 'sobol' or 'lhs'")
    method = _text("[design].method", table["method"], ("grid", "sobol", "lhs"))
    crack_table = _table("design.crack", table.get("crack", {}))
    crack_grid = method == "grid"
    if method == "grid":
        for key in ("points", "cracks_per_point", "crack_grid"):
            if key in table:
                raise ValueError(
                    f"recipe [design].{key} is for random designs; a grid design runs every "
                    "combination of the dimensions' values (the cracked runs of a point are "
                    "the combinations of [design.crack]; leave out depth for healthy runs only)"
                )
        points = 0
        cracks_per_point = 1 if "depth" in crack_table else 0
    else:
        if "points" not in table:
            raise ValueError(f"recipe [design] with method = {method!r} needs points = N")
        points = _integer("[design].points", table["points"], 1, 10_000_000)
        if method == "sobol" and points & (points - 1):
            raise ValueError(
                f"recipe [design].points = {points} must be a power of 2 for method = 'sobol' "
                "(its balance properties need it); use method = 'lhs' for other counts"
            )
        crack_grid = _boolean("[design].crack_grid", table.get("crack_grid", False))
        if crack_grid and "cracks_per_point" in table:
            raise ValueError(
                "recipe [design]: give either crack_grid = true (every point gets the crack "
                "grid) or cracks_per_point = N (N random cracks per point), not both"
            )
        cracks_per_point = _integer(
            "[design].cracks_per_point", table.get("cracks_per_point", 1), 0, 1000
        )
        if crack_grid:
            cracks_per_point = 1 if "depth" in crack_table else 0
    scramble = _boolean("[design].scramble", table.get("scramble", True))
    chunk_runs = _integer("[design].chunk_runs", table.get("chunk_runs", 32), 1, 100000)

    op_table = _table("design.operating", table.get("operating", {}))
    _only("design.operating", op_table, OPERATING_DIMENSIONS)
    defaults = Operating()
    operating: dict[str, ParameterSpec] = {}
    for dim in OPERATING_DIMENSIONS:
        where = f"[design.operating].{dim}"
        value = op_table.get(dim, getattr(defaults, dim))
        operating[dim] = parse_spec(dim, where, value)
        _check_operating_values(operating[dim], where)

    _only("design.crack", crack_table, (*CRACK_DIMENSIONS, "tooth"))
    crack_tooth = _integer("[design.crack].tooth", crack_table.get("tooth", 0), 0, 999)
    crack: dict[str, ParameterSpec] = {}
    angle_default = Crack(depth=0.0).angle
    for dim, default in (("depth", None), ("angle", angle_default)):
        where = f"[design.crack].{dim}"
        if dim not in crack_table and default is None:
            if cracks_per_point > 0:
                raise ValueError(
                    "recipe [design.crack] needs depth (m) for the cracked runs; set "
                    "cracks_per_point = 0 for a healthy-only design"
                )
            crack[dim] = ParameterSpec(dim, "fixed", (0.0,))
            continue
        crack[dim] = parse_spec(dim, where, crack_table.get(dim, default))
        _check_crack_values(crack[dim], where, needs_positive=cracks_per_point > 0)
    if crack_grid and cracks_per_point:
        cracks_per_point = math.prod(len(crack[d].grid_values()) for d in CRACK_DIMENSIONS)
    return Design(
        method,  # type: ignore[arg-type]
        points,
        cracks_per_point,
        scramble,
        chunk_runs,
        operating,
        crack,
        crack_tooth,
        crack_grid,
    )


def _spec_extremes(spec: ParameterSpec) -> tuple[float, ...]:
    return spec.values if spec.kind != "range" else (spec.low, spec.high)


def _check_design_values(design: Design) -> None:
    """Every operating, noise and crack value of the design in its allowed range."""
    missing = sorted({*OPERATING_DIMENSIONS, NOISE_DIMENSION} - set(design.operating))
    if missing:
        raise ValueError(f"recipe [design.operating] lacks {missing}")
    for dim, spec in design.operating.items():
        if dim == NOISE_DIMENSION:
            for v in _spec_extremes(spec):
                if not v > -50.0:
                    raise ValueError(
                        f"recipe [sensor].snr_db = {v:g} dB is out of range; allowed (-50, inf]"
                    )
        else:
            _check_operating_values(spec, f"[design.operating].{dim}")
    for dim, spec in design.crack.items():
        _check_crack_values(
            spec, f"[design.crack].{dim}", needs_positive=design.cracks_per_point > 0
        )


def _check_operating_values(spec: ParameterSpec, where: str) -> None:
    for v in _spec_extremes(spec):
        try:
            Operating(**{spec.name: v})
        except ValueError as exc:
            raise ValueError(f"recipe {where}: {exc}") from exc


def _check_crack_values(spec: ParameterSpec, where: str, *, needs_positive: bool) -> None:
    for v in _spec_extremes(spec):
        if spec.name == "depth" and needs_positive and not v > 0:
            raise ValueError(
                f"recipe {where} = {v:g} m is out of range; cracked runs need depth > 0 (the "
                "healthy twin with depth 0 is added to every operating point automatically)"
            )
        try:
            Crack(depth=0.0, angle=v) if spec.name == "angle" else Crack(depth=v)
        except ValueError as exc:
            raise ValueError(f"recipe {where}: {exc}") from exc


def _parse_sensor(data: Any) -> tuple[SensorSettings, ParameterSpec]:
    table = _table("sensor", data)
    names = [f.name for f in dataclasses.fields(SensorSettings)]
    _only("sensor", table, (*names, "snr_db"))
    snr = parse_spec(
        NOISE_DIMENSION, "[sensor].snr_db", table.get("snr_db", math.inf), allow_inf=True
    )
    if snr.kind == "range" and snr.scale == "log":
        raise ValueError("recipe [sensor].snr_db is already logarithmic (dB); use scale = 'linear'")
    rest = {k: v for k, v in table.items() if k != "snr_db"}
    sensor = _settings(SensorSettings, "sensor", rest)  # its fields checked on construction
    return sensor, snr


def _parse_sections(data: Any) -> tuple[str, str]:
    table = _table("sections", data)
    _only("sections", table, ("coordinates",))
    coords = table.get("coordinates", ["y1", "v_y1"])
    if not isinstance(coords, list) or len(coords) != 2:
        raise ValueError(
            f"recipe [sections].coordinates = {coords!r} must list exactly two state names"
        )
    a = _text("[sections].coordinates[0]", coords[0], _STATE_NAMES)
    b = _text("[sections].coordinates[1]", coords[1], _STATE_NAMES)
    if a == b:
        raise ValueError(f"recipe [sections].coordinates = {coords!r} names one coordinate twice")
    return a, b


def _parse_labels(data: Any) -> LabelThresholds:
    table = _table("labels", data)
    names = [f.name for f in dataclasses.fields(LabelThresholds)]
    _only("labels", table, names)
    kwargs: dict[str, Any] = {}
    defaults = LabelThresholds()
    for key, value in table.items():
        default = getattr(defaults, key)
        where = f"[labels].{key}"
        kwargs[key] = _text(where, value) if isinstance(default, str) else _real(where, value)
    try:
        return LabelThresholds(**kwargs)
    except ValueError as exc:
        raise ValueError(f"recipe [labels]: {exc}") from exc


def recipe_from_dict(data: Mapping[str, Any], *, source: str = "recipe") -> Recipe:
    """Build a validated :class:`Recipe` from a nested dict (as read from TOML).

    Raises
    ------
    ValueError
        Naming the key for an unknown key, a wrong type or a value out of range.
    """
    from gearfault.config import scenario_from_dict

    if not isinstance(data, Mapping):
        raise ValueError(f"{source}: the recipe must be a table at top level")
    data = dict(data)
    _only("top level", data, _TOP_KEYS)
    for key in ("seed", "design"):
        if key not in data:
            raise ValueError(f"{source}: the recipe needs {key}")
    seed = _integer("seed", data["seed"], 0, 2**63 - 1)
    name = _text("name", data.get("name", "dataset"))
    description = _text("description", data.get("description", ""))
    design = _parse_design(data["design"])
    sensor, snr = _parse_sensor(data.get("sensor", {}))
    design.operating[NOISE_DIMENSION] = snr  # its range is checked by Recipe.__post_init__
    sections = _parse_sections(data.get("sections", {}))
    record = _settings(RecordSettings, "record", data.get("record", {}))
    analysis = _settings(AnalysisSettings, "analysis", data.get("analysis", {}))
    labels = _parse_labels(data.get("labels", {}))
    scenario_data: dict[str, Any] = {
        k: data[k] for k in ("pair", "mesh", "integration") if k in data
    }
    scenario = scenario_from_dict(scenario_data)
    recipe = Recipe(
        name=name,
        description=description,
        seed=seed,
        design=design,
        sensor=sensor,
        sections=sections,
        record=record,
        analysis=analysis,
        labels=labels,
        pair=scenario.pair,
        mesh=scenario.mesh,
        integration=scenario.integration,
        source=dict(data),
    )
    return recipe  # Recipe.__post_init__ ran the cross-field checks


def _check_crack_fits(recipe: Recipe) -> None:
    """The deepest crack of the design must stay short of the tooth centre line."""
    from gearfault.simulator.mesh.geometry import check_crack

    d = recipe.design
    if d.cracks_per_point == 0:
        return
    depth, angle = d.crack["depth"], d.crack["angle"]
    deepest = max(_spec_extremes(depth))
    if angle.kind == "range":
        angles = tuple(np.linspace(angle.low, angle.high, 17))
    else:
        angles = angle.values
    for a in angles:
        try:
            check_crack(recipe.pair, Crack(depth=deepest, angle=float(a), tooth=d.crack_tooth))
        except ValueError as exc:
            raise ValueError(f"recipe [design.crack].depth: {exc}") from exc
    if d.crack_tooth >= recipe.pair.pinion.teeth:
        raise ValueError(
            f"recipe [design.crack].tooth = {d.crack_tooth} is out of range; allowed [0, "
            f"{recipe.pair.pinion.teeth - 1}]"
        )


def _check_consistency(recipe: Recipe) -> None:
    """Cross-field checks: sampling divides the step, records fit, spectrum reaches 4 f_m."""
    n_steps = recipe.integration.steps_per_mesh_period
    for where, per_mesh in (
        ("[sensor].samples_per_mesh_period", recipe.sensor.samples_per_mesh_period),
    ):
        if per_mesh < 2 or n_steps % per_mesh:
            raise ValueError(
                f"recipe {where} = {per_mesh} must be ≥ 2 and divide "
                f"[integration].steps_per_mesh_period = {n_steps}"
            )
    rec = recipe.record
    revs = recipe.integration.record_revolutions
    for key in ("spectrum_revolutions", "series_revolutions"):
        value = getattr(rec, key)
        if not 1 <= value <= revs:
            raise ValueError(
                f"recipe [record].{key} = {value} is out of range; allowed [1, "
                f"{revs}] ([integration].record_revolutions)"
            )
    if rec.spectrum_max_mesh_harmonic < 4.0:
        raise ValueError(
            f"recipe [record].spectrum_max_mesh_harmonic = {rec.spectrum_max_mesh_harmonic:g} is "
            "out of range; allowed [4, Nyquist] (the spectrum must reach 4 f_m)"
        )
    nyquist_harmonic = recipe.sensor.samples_per_mesh_period / 2.0
    if rec.spectrum_max_mesh_harmonic > nyquist_harmonic:
        raise ValueError(
            f"recipe [record].spectrum_max_mesh_harmonic = {rec.spectrum_max_mesh_harmonic:g} lies "
            f"above the sensor's Nyquist frequency ({nyquist_harmonic:g} f_m); raise "
            "[sensor].samples_per_mesh_period"
        )
    s = rec.series_samples_per_mesh_period
    if not 2 <= s <= recipe.sensor.samples_per_mesh_period:
        raise ValueError(
            f"recipe [record].series_samples_per_mesh_period = {s} is out of range; allowed "
            f"[2, {recipe.sensor.samples_per_mesh_period}] ([sensor].samples_per_mesh_period)"
        )
    a = recipe.analysis  # its own ranges: AnalysisSettings.__post_init__
    z1 = recipe.pair.pinion.teeth
    if a.lyapunov is not False and revs * z1 < 10:
        raise ValueError("recipe [integration].record_revolutions is too short for the exponent")
    if a.lyapunov is False and (a.zero_one is False or revs * z1 < 100):
        raise ValueError(
            "recipe [analysis].lyapunov = false leaves the 0–1 test to decide chaos; it needs "
            f"zero_one = true or 'auto' and ≥ 100 mesh strobes ([integration].record_revolutions "
            f"= {revs} gives {revs * z1})"
        )


def load_recipe(path: str | os.PathLike[str]) -> Recipe:
    """Read a recipe TOML file (strictly; see the module docstring)."""
    p = Path(path)
    if not p.is_file():
        what = "is a directory" if p.is_dir() else "does not exist"
        raise ValueError(f"recipe file {str(p)!r} {what}")
    try:
        data = tomllib.loads(p.read_text(encoding="utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise ValueError(f"recipe file {str(p)!r} is not valid TOML: {exc}") from exc
    try:
        return recipe_from_dict(data, source=f"recipe file {str(p)!r}")
    except ValueError as exc:
        raise ValueError(f"{p.name}: {exc}") from exc


def _plain(obj: Any) -> Any:
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {f.name: _plain(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, tuple):
        return [_plain(v) for v in obj]
    return obj


def recipe_to_dict(recipe: Recipe) -> dict[str, Any]:
    """The normalised recipe as a plain dict (TOML layout; every default filled in).

    ``recipe_from_dict(recipe_to_dict(r))`` gives the same plan as ``r``.
    """
    d = recipe.design
    design: dict[str, Any] = {
        "method": d.method,
        "scramble": d.scramble,
        "chunk_runs": d.chunk_runs,
        "operating": {k: d.operating[k].to_toml_value() for k in OPERATING_DIMENSIONS},
        "crack": {
            **{k: d.crack[k].to_toml_value() for k in CRACK_DIMENSIONS},
            "tooth": d.crack_tooth,
        },
    }
    if d.method != "grid":
        design["points"] = d.points
        if d.crack_grid:
            design["crack_grid"] = True
        else:
            design["cracks_per_point"] = d.cracks_per_point
    if d.cracks_per_point == 0 and d.crack["depth"].kind == "fixed":
        design["crack"].pop("depth")
    sensor = _plain(recipe.sensor)
    sensor["snr_db"] = d.operating[NOISE_DIMENSION].to_toml_value()
    return {
        "name": recipe.name,
        "description": recipe.description,
        "seed": recipe.seed,
        "design": design,
        "sensor": sensor,
        "sections": {"coordinates": list(recipe.sections)},
        "record": _plain(recipe.record),
        "analysis": _plain(recipe.analysis),
        "labels": _plain(recipe.labels),
        "pair": {"pinion": _plain(recipe.pair.pinion), "gear": _plain(recipe.pair.gear)},
        "mesh": _plain(recipe.mesh),
        "integration": _plain(recipe.integration),
    }
