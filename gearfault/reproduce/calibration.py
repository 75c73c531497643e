"""Calibration of the operating-point defaults the paper omits (MODEL_NOTES §2).

The paper gives the swept ranges and a few key values of its nonlinear study (§4) but not the
input torque, the bearing damping, nor the values at which the other parameters of each sweep
were held ("assigned specific values").  This module searches them so that as many of the
stated motion-state windows (claims C6–C10, :mod:`gearfault.reproduce.claims`) as possible hold.

Objective
    For every window of a claim, a few *probe points* inside it (away from its edges); at each,
    one run of the healthy pair (and, in the verification stage, of the cracked pair) is
    classified by :func:`~gearfault.simulator.analysis.analyse_run` and compared with the
    state the paper reports (:func:`state_matches`).  A claim's score is the fraction of its
    probe runs that match; the objective is the mean over the claims C6, C9, C10 (search) and
    C6–C10 (verification).

Search (two stages, every run seeded, every result tabulated)
    1. *Healthy runs on the probe points.*  The global values — input torque T₁ and bearing
       damping ratio ζ_b — form a grid; for each, every sweep's two held values form their own
       grid (the backlash sweep holds er₁ and ζ_m, the error sweep b and ζ_m, the damping sweep
       b and er₁).  Given (T₁, ζ_b) the three sweeps are independent, so each picks its best
       held pair; the (T₁, ζ_b) total is the mean of the three best scores.
    2. *Verification with the crack* (q = 3 mm, the paper's detailed case) of the best few
       (T₁, ζ_b) with their best held pairs, on all probe points of C6–C10, healthy and cracked.
    Ties are broken towards the paper's key values (b = 1e-5 m, er₁ = 1e-5 m, ζ_m = 0.05) and
    then towards the order of the grids.

Scale invariance (used to read the results, stated in the notes): the model is piecewise
linear in the displacements, so scaling T₁, b, er₁ and e₀ by the same factor s scales the
whole response by s and leaves every motion state unchanged.  Only b/δ_s and er₁/δ_s matter
(δ_s ∝ T₁ the static mesh deflection); the torque sets the absolute scale of the windows.
"""

from __future__ import annotations

import dataclasses
import functools
import itertools
import json
import math
import time
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from gearfault import assumptions as A
from gearfault.fileio import atomic_write_text
from gearfault.params import Crack, IntegrationOptions, MeshOptions, Operating, paper_pair
from gearfault.reproduce.claims import CLAIMS, Window
from gearfault.simulator.mesh.table import StiffnessTable

__all__ = [
    "KEY_VALUES",
    "SWEEP_HELD",
    "SWEEP_LIMITS",
    "CalibrationResult",
    "CandidateScore",
    "DefaultSet",
    "ProbeOutcome",
    "ProbePoint",
    "SearchSpace",
    "analyse_point",
    "calibrate",
    "calibration_markdown",
    "calibration_options",
    "classify_summary",
    "evaluate_defaults",
    "probe_points",
    "short_label",
    "state_matches",
    "write_calibration",
]

KEY_VALUES: dict[str, float] = {
    "backlash": 1.0e-5,
    "error_amplitude": 1.0e-5,
    "mesh_damping_ratio": 0.05,
}
"""The paper's key regular values (Figs. 10, 14, 20): preferred when scores tie."""

SWEEP_HELD: dict[str, tuple[str, str]] = {
    "backlash": ("error_amplitude", "mesh_damping_ratio"),
    "error_amplitude": ("backlash", "mesh_damping_ratio"),
    "mesh_damping_ratio": ("backlash", "error_amplitude"),
}
"""For each swept parameter, the two operating-point fields held at a sweep default."""

SWEEP_LIMITS: dict[str, tuple[float, float]] = {
    "backlash": tuple(A.SWEEP_BACKLASH_RANGE.value),
    "error_amplitude": tuple(A.SWEEP_ERROR_AMPLITUDE_RANGE.value),
    "mesh_damping_ratio": tuple(A.SWEEP_DAMPING_RANGE.value),
}
"""Range of each sweep [SI] (:mod:`gearfault.assumptions` ``SWEEP_*_RANGE``), used to close
open windows (``high = inf``)."""

CLAIM_OF_SWEEP: dict[str, str] = {
    "backlash": "C6",
    "error_amplitude": "C9",
    "mesh_damping_ratio": "C10",
}

CALIBRATION_TRANSIENT_REVOLUTIONS = 60
CALIBRATION_RECORD_REVOLUTIONS = 20
CALIBRATION_CRACK_DEPTH = 3.0e-3


def calibration_options() -> IntegrationOptions:
    """Integration options of the calibration runs: 60 transient + 20 recorded revolutions
    (1260 + 420 mesh periods at 128 steps), enough for periods up to 64 mesh periods with
    3 repeats and for the exponent's 10 blocks."""
    return IntegrationOptions(
        transient_revolutions=CALIBRATION_TRANSIENT_REVOLUTIONS,
        record_revolutions=CALIBRATION_RECORD_REVOLUTIONS,
    )


# ---------------------------------------------------------------------------------------------
# candidates
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class DefaultSet:
    """One candidate set of the defaults the paper omits.

    Attributes
    ----------
    input_torque : float
        T₁ [N·m], every sweep.
    bearing_damping_ratio : float
        ζ_b [dimensionless], every sweep.
    held : mapping of str to tuple of (str, float)
        For each swept parameter ("backlash", "error_amplitude", "mesh_damping_ratio"), the
        values of the two fields held during that sweep [SI], e.g.
        ``{"backlash": (("error_amplitude", 1e-5), ("mesh_damping_ratio", 0.05)), …}``.
    """

    input_torque: float
    bearing_damping_ratio: float
    held: tuple[tuple[str, tuple[tuple[str, float], ...]], ...]

    def __post_init__(self) -> None:
        try:  # the ranges are the operating point's own
            dataclasses.replace(
                Operating(),
                input_torque=self.input_torque,
                bearing_damping_ratio=self.bearing_damping_ratio,
            )
            sweeps = [sweep for sweep, _ in self.held]
            if sorted(sweeps) != sorted(SWEEP_HELD):
                raise ValueError(
                    f"held names the sweeps {sweeps}; give each of {tuple(SWEEP_HELD)} once "
                    "(DefaultSet.build fills the missing ones with the key values)"
                )
            for sweep, values in self.held:
                fields = [f for f, _ in values]
                if sorted(fields) != sorted(SWEEP_HELD[sweep]):
                    raise ValueError(
                        f"held[{sweep!r}] gives {fields}; the {sweep} sweep holds exactly "
                        f"{SWEEP_HELD[sweep]}, each once"
                    )
                dataclasses.replace(Operating(), **dict(values))
        except ValueError as exc:
            raise ValueError(f"DefaultSet: {exc}") from None

    @classmethod
    def build(
        cls,
        input_torque: float,
        bearing_damping_ratio: float,
        held: Mapping[str, Mapping[str, float]],
    ) -> DefaultSet:
        """From plain mappings ``{sweep: {field: value}}`` (missing sweeps: key values).

        ``input_torque`` is T₁ [N·m], ``bearing_damping_ratio`` ζ_b [dimensionless] and the
        held values are [SI].
        """
        rows = []
        for sweep, fields in SWEEP_HELD.items():
            given = dict(held.get(sweep, {}))
            unknown = set(given) - set(fields)
            if unknown:
                raise ValueError(
                    f"held[{sweep!r}] has {sorted(unknown)}; the {sweep} sweep holds {fields}"
                )
            rows.append((sweep, tuple((f, float(given.get(f, KEY_VALUES[f]))) for f in fields)))
        return cls(float(input_torque), float(bearing_damping_ratio), tuple(rows))

    def held_for(self, sweep: str) -> dict[str, float]:
        """The held fields of ``sweep`` and their values [SI]."""
        for name, values in self.held:
            if name == sweep:
                return dict(values)
        raise ValueError(f"sweep = {sweep!r} is unknown; allowed {tuple(SWEEP_HELD)}")

    def operating(self, sweep: str, value: float, base: Operating | None = None) -> Operating:
        """The operating point of ``sweep`` at ``value`` [SI] (other fields from ``base``)."""
        base = Operating() if base is None else base
        changes: dict[str, float] = {
            "input_torque": self.input_torque,
            "bearing_damping_ratio": self.bearing_damping_ratio,
            **self.held_for(sweep),
            sweep: float(value),
        }
        return dataclasses.replace(base, **changes)

    def deviations(self) -> int:
        """How many held values differ from the paper's key values (:data:`KEY_VALUES`)."""
        return sum(
            1
            for _, values in self.held
            for name, v in values
            if not math.isclose(v, KEY_VALUES[name], rel_tol=1e-9)
        )

    def as_dict(self) -> dict[str, Any]:
        """Plain JSON-able form."""
        return {
            "input_torque": self.input_torque,
            "bearing_damping_ratio": self.bearing_damping_ratio,
            "held": {sweep: dict(values) for sweep, values in self.held},
        }


@dataclass(frozen=True)
class SearchSpace:
    """Grids of the search [SI].

    Attributes
    ----------
    input_torque, bearing_damping_ratio : tuple of float
        Global grid (every combination): T₁ [N·m] and ζ_b [dimensionless].
    held : mapping sweep → (grid of the first held field, grid of the second)
        See :data:`SWEEP_HELD` for the field order [SI].
    """

    input_torque: tuple[float, ...]
    bearing_damping_ratio: tuple[float, ...]
    held: tuple[tuple[str, tuple[tuple[float, ...], tuple[float, ...]]], ...]

    def __post_init__(self) -> None:
        try:
            if not self.input_torque or not self.bearing_damping_ratio:
                raise ValueError("the torque and bearing-damping grids need a value each")
            for torque, zeta_b in itertools.product(self.input_torque, self.bearing_damping_ratio):
                dataclasses.replace(Operating(), input_torque=torque, bearing_damping_ratio=zeta_b)
            for sweep, grids in self.held:
                if sweep not in SWEEP_HELD or len(grids) != 2 or not all(grids):
                    raise ValueError(
                        f"held[{sweep!r}] must give two non-empty grids, for "
                        f"{SWEEP_HELD.get(sweep, '(an unknown sweep)')}"
                    )
                for field_name, grid in zip(SWEEP_HELD[sweep], grids, strict=True):
                    for value in grid:
                        dataclasses.replace(Operating(), **{field_name: value})
        except ValueError as exc:
            raise ValueError(f"SearchSpace: {exc}") from None

    @classmethod
    def default(cls, quick: bool = False) -> SearchSpace:
        """The documented search space (``quick``: 2 torques, 1 bearing damping, 2 held pairs)."""
        if quick:
            return cls(
                (50.0, 100.0),
                (0.02,),
                (
                    ("backlash", ((1e-5, 3e-5), (0.065,))),
                    ("error_amplitude", ((1e-5, 3e-5), (0.08,))),
                    ("mesh_damping_ratio", ((1e-5,), (1e-5, 4.5e-5))),
                ),
            )
        return cls(
            (50.0, 75.0, 100.0, 150.0),
            (0.02, 0.04, 0.07, 0.10),
            (
                (
                    "backlash",
                    ((1e-5, 2e-5, 2.5e-5, 3e-5, 3.5e-5, 4e-5), (0.05, 0.065, 0.08)),
                ),
                ("error_amplitude", ((1e-5, 2e-5, 3e-5, 4e-5, 5e-5), (0.05, 0.065, 0.08, 0.1))),
                (
                    "mesh_damping_ratio",
                    ((0.5e-5, 1e-5, 1.5e-5, 2e-5, 3e-5), (1e-5, 2e-5, 3e-5, 4e-5, 4.5e-5, 5e-5)),
                ),
            ),
        )

    def held_grid(self, sweep: str) -> list[dict[str, float]]:
        """Every held pair of ``sweep`` as ``{field: value}``."""
        for name, (first, second) in self.held:
            if name == sweep:
                f1, f2 = SWEEP_HELD[sweep]
                return [{f1: a, f2: b} for a, b in itertools.product(first, second)]
        raise ValueError(f"sweep = {sweep!r} is not in the search space")

    def as_dict(self) -> dict[str, Any]:
        """Plain JSON-able form."""
        return {
            "input_torque": list(self.input_torque),
            "bearing_damping_ratio": list(self.bearing_damping_ratio),
            "held": {
                name: {SWEEP_HELD[name][0]: list(a), SWEEP_HELD[name][1]: list(b)}
                for name, (a, b) in self.held
            },
        }


# ---------------------------------------------------------------------------------------------
# probe points and matching
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class ProbePoint:
    """One value of a sweep with the states the paper reports there.

    Attributes
    ----------
    claim : str
        Claim id.
    sweep : str
        Swept field of :class:`~gearfault.params.Operating`.
    value : float
        Its value [SI].
    healthy, cracked : str or None
        Expected states (:data:`~gearfault.reproduce.claims.EXPECTED_STATES`).
    """

    claim: str
    sweep: str
    value: float
    healthy: str | None
    cracked: str | None


def _window_values(window: Window, sweep: str, per_window: int) -> list[float]:
    lo_lim, hi_lim = SWEEP_LIMITS[sweep]
    lo = max(window.low, lo_lim)
    hi = min(window.high, hi_lim)
    if window.low == window.high:
        return [window.low]
    span = hi - lo
    # interior points, a quarter step away from the edges (the paper's edges are read off a
    # figure; a probe on an edge would test the reading, not the model)
    return [lo + span * (i + 0.5) / per_window for i in range(per_window)]


def probe_points(
    claims: Iterable[str] = ("C6", "C7", "C8", "C9", "C10"), per_window: int = 3
) -> tuple[ProbePoint, ...]:
    """Probe points of the stated windows of ``claims`` (``per_window`` interior points each).

    Parameters
    ----------
    claims : iterable of str
        Claim ids with windows (C6–C10).
    per_window : int
        Points per window of non-zero width (>= 1).
    """
    if per_window < 1:
        raise ValueError(f"per_window = {per_window} must be >= 1")
    out: list[ProbePoint] = []
    for cid in claims:
        c = CLAIMS.get(cid)
        if c is None or c.parameter not in SWEEP_LIMITS or not c.windows:
            raise ValueError(f"claim {cid!r} has no backlash / error / damping windows; use C6–C10")
        for w in c.windows:
            for v in _window_values(w, c.parameter, per_window):
                out.append(ProbePoint(cid, c.parameter, float(v), w.healthy, w.cracked))
    return tuple(out)


def classify_summary(analysis: Any) -> dict[str, Any]:
    """The fields of a run's analysis the objective needs (state, periods, exponent)."""
    return {
        "state": str(analysis.state),
        "mesh_period": analysis.mesh_period,
        "revolution_period": analysis.revolution_period,
        "lyapunov": float(analysis.lyapunov),
        "lyapunov_std": float(analysis.lyapunov_std),
        "k01": float(analysis.k01),
    }


def _is_power_of_two_above_one(k: int | None) -> bool:
    return k is not None and k >= 2 and (k & (k - 1)) == 0


def state_matches(summary: Mapping[str, Any], expected: str) -> bool:
    """Whether a run's state (``classify_summary``) is the expected one.

    ``"periodic"``: periodic at the mesh strobe; ``"period-1"``: mesh period 1;
    ``"doubled"``: mesh period 2, 4, 8 …; ``"regular"``: periodic at either strobe;
    ``"chaotic"``: chaotic; ``"irregular"``: not periodic.  A failed run matches nothing.
    """
    state = summary.get("state", "failed")
    mesh = summary.get("mesh_period")
    if state == "failed":
        return False
    if expected == "periodic":
        return state == "periodic" and mesh is not None
    if expected == "period-1":
        return state == "periodic" and mesh == 1
    if expected == "doubled":
        return state == "periodic" and _is_power_of_two_above_one(mesh)
    if expected == "regular":
        return state == "periodic"
    if expected == "chaotic":
        return state == "chaotic"
    if expected == "irregular":
        return state != "periodic"
    raise ValueError(f"expected = {expected!r} is not an expected state")


def short_label(summary: Mapping[str, Any]) -> str:
    """Compact label: ``P1``, ``P21``, ``QP``, ``CH``, ``FAIL``."""
    state = summary.get("state", "failed")
    if state == "periodic":
        return f"P{summary.get('mesh_period')}"
    return {"chaotic": "CH", "quasi-periodic": "QP"}.get(state, "FAIL")


# ---------------------------------------------------------------------------------------------
# worker
# ---------------------------------------------------------------------------------------------
@functools.lru_cache(maxsize=8)
def _table(depth: float, mesh: MeshOptions) -> StiffnessTable:
    from gearfault.simulator.mesh.stiffness import mesh_stiffness

    crack = None if depth == 0.0 else Crack(depth=depth)
    return mesh_stiffness(paper_pair(), crack, mesh)


@dataclass(frozen=True)
class _ProbeTask:
    operatings: tuple[Operating, ...]
    depth: float
    options: IntegrationOptions
    mesh: MeshOptions


def analyse_point(
    operating: Operating,
    depth: float,
    options: IntegrationOptions,
    mesh: MeshOptions | None = None,
    seed: int | np.random.SeedSequence | None = 0,
) -> dict[str, Any]:
    """Classify one run of the paper's pair (crack depth ``depth`` [m] on pinion tooth 0).

    The exponent is only computed when neither strobe repeats (a periodic run needs none),
    which halves the cost of the mostly periodic probe sets.  A blow-up gives
    ``{"state": "failed", "reason": …}``.
    """
    from gearfault.simulator.analysis import analyse_run
    from gearfault.simulator.dynamics import SimulationDiverged

    mesh = MeshOptions() if mesh is None else mesh
    table = _table(float(depth), mesh)
    pair = paper_pair()
    try:
        first = analyse_run(pair, operating, table, options, lyapunov=False, seed=seed)
        if first.state == "periodic":
            return classify_summary(first)
        full = analyse_run(pair, operating, table, options, lyapunov=True, seed=seed)
        return classify_summary(full)
    except SimulationDiverged as exc:
        return {"state": "failed", "reason": str(exc).splitlines()[0]}


def _run_probe_task(task: _ProbeTask, seed: np.random.SeedSequence) -> list[dict[str, Any]]:
    children = seed.spawn(len(task.operatings))
    return [
        analyse_point(op, task.depth, task.options, task.mesh, s)
        for op, s in zip(task.operatings, children, strict=True)
    ]


def _map(
    tasks: Sequence[_ProbeTask],
    *,
    seed: int,
    n_workers: int | None,
    backend: str,
    progress: bool,
    description: str,
) -> list[list[dict[str, Any]]]:
    from gearfault.parallel import run_tasks

    results = run_tasks(
        _run_probe_task,
        list(tasks),
        seed=seed,
        backend=backend,  # type: ignore[arg-type]
        n_workers=n_workers,
        progress=progress,
        description=description,
    )
    out = []
    for task, res in zip(tasks, results, strict=True):
        if res.ok:
            out.append(res.value)
        else:
            out.append([{"state": "failed", "reason": res.error}] * len(task.operatings))
    return out


# ---------------------------------------------------------------------------------------------
# results
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class ProbeOutcome:
    """One probe point of one candidate: expected and obtained states."""

    point: ProbePoint
    healthy: dict[str, Any]
    cracked: dict[str, Any] | None

    @property
    def matches(self) -> list[bool]:
        """Match of the healthy run (if expected) and of the cracked run (if run and expected)."""
        out = []
        if self.point.healthy is not None:
            out.append(state_matches(self.healthy, self.point.healthy))
        if self.cracked is not None and self.point.cracked is not None:
            out.append(state_matches(self.cracked, self.point.cracked))
        return out

    def as_dict(self) -> dict[str, Any]:
        """Plain JSON-able form."""
        return {
            "claim": self.point.claim,
            "sweep": self.point.sweep,
            "value": self.point.value,
            "expected_healthy": self.point.healthy,
            "expected_cracked": self.point.cracked,
            "healthy": self.healthy,
            "cracked": self.cracked,
            "matches": self.matches,
        }


@dataclass(frozen=True)
class CandidateScore:
    """Scores of one candidate default set.

    Attributes
    ----------
    defaults : DefaultSet
    stage : str
        ``"search"`` (healthy only), ``"verify"`` (healthy + cracked) or ``"baseline"``.
    scores : dict of str to float
        Per-claim fraction of matching probe runs, and ``"total"`` (mean over the claims).
    outcomes : tuple of ProbeOutcome
    label : str
        Free text (e.g. "previous defaults").
    """

    defaults: DefaultSet
    stage: str
    scores: dict[str, float]
    outcomes: tuple[ProbeOutcome, ...] = field(repr=False)
    label: str = ""

    @property
    def total(self) -> float:
        """The objective (mean of the claim scores)."""
        return self.scores["total"]

    def as_dict(self) -> dict[str, Any]:
        """Plain JSON-able form."""
        return {
            "label": self.label,
            "stage": self.stage,
            "defaults": self.defaults.as_dict(),
            "scores": self.scores,
            "outcomes": [o.as_dict() for o in self.outcomes],
        }


def _scores(outcomes: Sequence[ProbeOutcome]) -> dict[str, float]:
    per: dict[str, list[bool]] = {}
    for o in outcomes:
        per.setdefault(o.point.claim, []).extend(o.matches)
    scores = {k: float(np.mean(v)) for k, v in per.items() if v}
    scores["total"] = float(np.mean(list(scores.values()))) if scores else 0.0
    return scores


@dataclass(frozen=True)
class CalibrationResult:
    """Everything the search did, in order, and the chosen default set.

    Attributes
    ----------
    space : SearchSpace
    search : tuple of dict
        Stage-1 rows: T₁, ζ_b, sweep, held values, score, labels per probe point.
    verified : tuple of CandidateScore
        Stage-2 candidates (best first), plus the baseline(s).
    chosen : CandidateScore
        The best verified candidate.
    seconds : dict of str to float
        Wall time per stage [s].
    settings : dict
        Probe points per window, crack depth, integration options, seed, workers.
    """

    space: SearchSpace
    search: tuple[dict[str, Any], ...]
    verified: tuple[CandidateScore, ...]
    chosen: CandidateScore
    seconds: dict[str, float]
    settings: dict[str, Any]

    def as_dict(self) -> dict[str, Any]:
        """Plain JSON-able form."""
        return {
            "space": self.space.as_dict(),
            "search": list(self.search),
            "verified": [c.as_dict() for c in self.verified],
            "chosen": self.chosen.as_dict(),
            "seconds": self.seconds,
            "settings": self.settings,
        }


# ---------------------------------------------------------------------------------------------
# the search
# ---------------------------------------------------------------------------------------------
def evaluate_defaults(
    defaults: DefaultSet,
    points: Sequence[ProbePoint],
    *,
    crack_depth: float | None = CALIBRATION_CRACK_DEPTH,
    options: IntegrationOptions | None = None,
    mesh: MeshOptions | None = None,
    seed: int = 0,
    n_workers: int | None = None,
    backend: str = "loky",
    progress: bool = False,
    stage: str = "verify",
    label: str = "",
) -> CandidateScore:
    """Score one default set on ``points`` (healthy runs, and cracked ones unless
    ``crack_depth`` is None).

    Parameters
    ----------
    defaults : DefaultSet
    points : sequence of ProbePoint
    crack_depth : float or None
        Crack depth of the cracked runs [m] (pinion tooth 0, ν = 20°).
    options : IntegrationOptions, optional
        Default :func:`calibration_options`.
    mesh : MeshOptions, optional
    seed : int
        Root seed (task i gets child i).
    n_workers, backend, progress
        Execution (:func:`gearfault.parallel.run_tasks`).
    stage, label : str
        Recorded in the result.
    """
    options = calibration_options() if options is None else options
    mesh = MeshOptions() if mesh is None else mesh
    ops = tuple(defaults.operating(p.sweep, p.value) for p in points)
    tasks = [_ProbeTask(ops, 0.0, options, mesh)]
    if crack_depth is not None:
        tasks.append(_ProbeTask(ops, float(crack_depth), options, mesh))
    # split the probe list so that both workers get work
    chunks: list[_ProbeTask] = []
    for t in tasks:
        half = max(1, len(t.operatings) // 2)
        chunks.append(dataclasses.replace(t, operatings=t.operatings[:half]))
        if len(t.operatings) > half:
            chunks.append(dataclasses.replace(t, operatings=t.operatings[half:]))
    res = _map(
        chunks,
        seed=seed,
        n_workers=n_workers,
        backend=backend,
        progress=progress,
        description=label or "calibration",
    )
    flat_healthy: list[dict[str, Any]] = []
    flat_cracked: list[dict[str, Any]] = []
    for task, out in zip(chunks, res, strict=True):
        (flat_healthy if task.depth == 0.0 else flat_cracked).extend(out)
    outcomes = tuple(
        ProbeOutcome(p, h, flat_cracked[i] if flat_cracked else None)
        for i, (p, h) in enumerate(zip(points, flat_healthy, strict=True))
    )
    return CandidateScore(defaults, stage, _scores(outcomes), outcomes, label)


def _tie_key(row: Mapping[str, Any]) -> tuple[float, int, int]:
    dev = sum(
        1
        for name, v in row["held"].items()
        if not math.isclose(float(v), KEY_VALUES[name], rel_tol=1e-9)
    )
    return (-round(float(row["score"]), 9), dev, int(row["order"]))


def calibrate(
    space: SearchSpace | None = None,
    *,
    quick: bool = False,
    per_window: int = 3,
    verify_top: int = 3,
    crack_depth: float = CALIBRATION_CRACK_DEPTH,
    options: IntegrationOptions | None = None,
    seed: int = 20240517,
    n_workers: int | None = None,
    backend: str = "loky",
    progress: bool = True,
    baselines: Sequence[tuple[str, DefaultSet]] = (),
) -> CalibrationResult:
    """Run the two-stage search (module docstring) and return every score.

    Parameters
    ----------
    space : SearchSpace, optional
        Grids (default :meth:`SearchSpace.default` with ``quick``).
    quick : bool
        The reduced space and 2 probe points per window (for tests and ``--quick``).
    per_window : int
        Probe points per window (ignored with ``quick``: 2).
    verify_top : int
        (T₁, ζ_b) candidates carried to the verification stage (>= 1).
    crack_depth : float
        Crack depth of the verification's cracked runs [m].
    options : IntegrationOptions, optional
        Run length (default :func:`calibration_options`).
    seed : int
        Root seed of every run (tangent vectors, 0–1 test).
    n_workers, backend, progress
        Execution (:func:`gearfault.parallel.run_tasks`).
    baselines : sequence of (label, DefaultSet)
        Extra sets verified for comparison (e.g. the previous defaults).
    """
    if verify_top < 1:
        raise ValueError(f"verify_top = {verify_top} must be >= 1")
    space = SearchSpace.default(quick) if space is None else space
    per_window = 2 if quick else per_window
    options = calibration_options() if options is None else options
    mesh = MeshOptions()
    sweeps = tuple(SWEEP_HELD)
    search_points = {s: probe_points((CLAIM_OF_SWEEP[s],), per_window) for s in sweeps}

    # stage 1: healthy runs, every (T, ζ_b, sweep, held pair)
    t0 = time.perf_counter()
    rows: list[dict[str, Any]] = []
    tasks: list[_ProbeTask] = []
    order = 0
    for torque, zeta_b in itertools.product(space.input_torque, space.bearing_damping_ratio):
        for sweep in sweeps:
            for held in space.held_grid(sweep):
                cand = DefaultSet.build(torque, zeta_b, {sweep: held})
                pts = search_points[sweep]
                ops = tuple(cand.operating(p.sweep, p.value) for p in pts)
                tasks.append(_ProbeTask(ops, 0.0, options, mesh))
                rows.append(
                    {
                        "order": order,
                        "input_torque": torque,
                        "bearing_damping_ratio": zeta_b,
                        "sweep": sweep,
                        "held": held,
                    }
                )
                order += 1
    results = _map(
        tasks,
        seed=seed,
        n_workers=n_workers,
        backend=backend,
        progress=progress,
        description="calibration search",
    )
    for row, res in zip(rows, results, strict=True):
        pts = search_points[row["sweep"]]
        oc = [ProbeOutcome(p, h, None) for p, h in zip(pts, res, strict=True)]
        row["score"] = _scores(oc)[CLAIM_OF_SWEEP[row["sweep"]]]
        row["labels"] = [short_label(h) for h in res]
        row["values"] = [p.value for p in pts]
    t_search = time.perf_counter() - t0

    # best held pair per (T, ζ_b, sweep); (T, ζ_b) total = mean over the sweeps
    best: dict[tuple[float, float], dict[str, dict[str, Any]]] = {}
    for row in rows:
        key = (row["input_torque"], row["bearing_damping_ratio"])
        cur = best.setdefault(key, {}).get(row["sweep"])
        if cur is None or _tie_key(row) < _tie_key(cur):
            best[key][row["sweep"]] = row
    globals_ranked = sorted(
        best.items(),
        key=lambda kv: (
            -round(float(np.mean([r["score"] for r in kv[1].values()])), 9),
            sum(_tie_key(r)[1] for r in kv[1].values()),
            min(r["order"] for r in kv[1].values()),
        ),
    )

    # stage 2: verification with the crack on every probe point of C6–C10
    t1 = time.perf_counter()
    verify_points = probe_points(("C6", "C7", "C8", "C9", "C10"), per_window)

    def verify(cand: DefaultSet, seed_offset: int, stage: str, label: str) -> CandidateScore:
        return evaluate_defaults(
            cand,
            verify_points,
            crack_depth=crack_depth,
            options=options,
            mesh=mesh,
            seed=seed + seed_offset,
            n_workers=n_workers,
            backend=backend,
            stage=stage,
            label=label,
        )

    verified: list[CandidateScore] = []
    for i, ((torque, zeta_b), per_sweep) in enumerate(globals_ranked[:verify_top]):
        cand = DefaultSet.build(torque, zeta_b, {s: per_sweep[s]["held"] for s in sweeps})
        verified.append(verify(cand, 1 + i, "verify", f"search rank {i + 1}"))
        if i == 0:
            common = DefaultSet.build(torque, zeta_b, {})
            label = "rank-1 T and ζ_b with the paper's key values held in every sweep"
            verified.append(verify(common, 1 + i, "baseline", label))
    for j, (label, cand) in enumerate(baselines):
        verified.append(verify(cand, 101 + j, "baseline", label))
    t_verify = time.perf_counter() - t1
    searched = [c for c in verified if c.stage == "verify"]
    chosen = min(
        searched, key=lambda c: (-round(c.total, 9), c.defaults.deviations(), searched.index(c))
    )
    ranked = sorted(verified, key=lambda c: -c.total)
    return CalibrationResult(
        space=space,
        search=tuple(rows),
        verified=tuple(ranked),
        chosen=chosen,
        seconds={"search": t_search, "verify": t_verify, "total": t_search + t_verify},
        settings={
            "per_window": per_window,
            "verify_top": verify_top,
            "crack_depth": crack_depth,
            "transient_revolutions": options.transient_revolutions,
            "record_revolutions": options.record_revolutions,
            "steps_per_mesh_period": options.steps_per_mesh_period,
            "seed": seed,
            "n_workers": n_workers,
            "backend": backend,
            "search_runs": sum(len(t.operatings) for t in tasks),
            "verify_runs": 2 * len(verify_points) * len(verified),
        },
    )


# ---------------------------------------------------------------------------------------------
# files
# ---------------------------------------------------------------------------------------------
def _fmt_held(held: Mapping[str, float]) -> str:
    parts = []
    for name, v in held.items():
        parts.append(
            f"ζ_m = {v:g}" if name == "mesh_damping_ratio" else f"{_SYMBOL[name]} = {v:.3g} m"
        )
    return ", ".join(parts)


_SYMBOL = {"backlash": "b", "error_amplitude": "er₁", "mesh_damping_ratio": "ζ_m"}


def calibration_markdown(result: CalibrationResult) -> str:
    """The calibration tables as Markdown (search best per global point, verification)."""
    lines = ["# Calibration of the omitted defaults", ""]
    lines.append(
        f"Search {result.seconds['search']:.1f} s ({result.settings['search_runs']} healthy "
        f"runs), verification {result.seconds['verify']:.1f} s "
        f"({result.settings['verify_runs']} runs, crack depth "
        f"{result.settings['crack_depth'] * 1e3:g} mm); {result.settings['transient_revolutions']}"
        f" + {result.settings['record_revolutions']} revolutions per run, seed "
        f"{result.settings['seed']}."
    )
    lines += ["", "## Stage 1: best held values per (T₁, ζ_b), healthy probe runs", ""]
    lines.append("| T₁ [N·m] | ζ_b | C6 (backlash) | C9 (error) | C10 (damping) | mean |")
    lines.append("|---|---|---|---|---|---|")
    best: dict[tuple[float, float], dict[str, dict[str, Any]]] = {}
    for row in result.search:
        key = (row["input_torque"], row["bearing_damping_ratio"])
        cur = best.setdefault(key, {}).get(row["sweep"])
        if cur is None or _tie_key(row) < _tie_key(cur):
            best[key][row["sweep"]] = row
    for (torque, zb), per in sorted(
        best.items(), key=lambda kv: -np.mean([r["score"] for r in kv[1].values()])
    ):
        cells = []
        for s in SWEEP_HELD:
            r = per[s]
            cells.append(f"{r['score']:.2f} ({_fmt_held(r['held'])})")
        mean = np.mean([per[s]["score"] for s in SWEEP_HELD])
        lines.append(f"| {torque:g} | {zb:g} | " + " | ".join(cells) + f" | {mean:.3f} |")
    lines += ["", "## Stage 2: verification (healthy and cracked runs, C6–C10)", ""]
    lines.append("| candidate | T₁ [N·m] | ζ_b | C6 | C7 | C8 | C9 | C10 | total |")
    lines.append("|---|---|---|---|---|---|---|---|---|")
    for c in result.verified:
        sc = c.scores
        lines.append(
            f"| {c.label} | {c.defaults.input_torque:g} | {c.defaults.bearing_damping_ratio:g} | "
            + " | ".join(f"{sc.get(k, math.nan):.2f}" for k in ("C6", "C7", "C8", "C9", "C10"))
            + f" | {c.total:.3f} |"
        )
    ch = result.chosen
    lines += ["", "## Chosen", ""]
    lines.append(
        f"T₁ = {ch.defaults.input_torque:g} N·m, ζ_b = {ch.defaults.bearing_damping_ratio:g}; "
        + "; ".join(f"{s} sweep: {_fmt_held(ch.defaults.held_for(s))}" for s in SWEEP_HELD)
        + f" — objective {ch.total:.3f}."
    )
    lines += ["", "### Probe runs of the chosen set", ""]
    lines.append("| claim | swept value | expected healthy | got | expected cracked | got |")
    lines.append("|---|---|---|---|---|---|")
    for o in ch.outcomes:
        lines.append(
            f"| {o.point.claim} | {o.point.sweep} = {o.point.value:.4g} | {o.point.healthy} | "
            f"{short_label(o.healthy)} | {o.point.cracked} | "
            f"{short_label(o.cracked) if o.cracked else '-'} |"
        )
    return "\n".join(lines) + "\n"


def write_calibration(result: CalibrationResult, out_dir: str | Path) -> list[Path]:
    """Write ``calibration.json`` and ``calibration.md`` into ``out_dir`` (atomically)."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    js = out / "calibration.json"
    md = out / "calibration.md"
    atomic_write_text(js, json.dumps(result.as_dict(), indent=1, allow_nan=True, default=_json))
    atomic_write_text(md, calibration_markdown(result))
    return [js, md]


def _json(obj: Any) -> Any:
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.floating):
        return float(obj)
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")
