"""``simulate(...) -> Response``: the fast compiled path and the ``solve_ivp`` reference path.

Both integrate the same equations (:mod:`gearfault.simulator.dynamics.model`) over the same
span: a transient of ``IntegrationOptions.transient_revolutions`` pinion revolutions
(optionally ended early once a periodic steady state is reached), then
``record_revolutions`` revolutions recorded with every ``keep_every``-th step and the exact
mesh-period and revolution strobes.  The fast path is fixed-step RK4 with N =
``steps_per_mesh_period`` steps per mesh period (:mod:`~gearfault.simulator.dynamics.kernels`);
the reference path is :func:`scipy.integrate.solve_ivp` (DOP853 by default) with a Python
right-hand side, sampled at the same instants, for verification.

A run that blows up raises :class:`SimulationDiverged` (a ``ValueError``) naming the
parameters; :func:`simulate_many` records such a failure with its reason and goes on.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from gearfault import __version__
from gearfault import assumptions as A
from gearfault.params import Crack, GearPair, IntegrationOptions, MeshOptions, Operating, Scenario
from gearfault.simulator.dynamics import kernels as K
from gearfault.simulator.dynamics.model import N_DOF, N_STATE, DynamicModel, build_model, dead_zone
from gearfault.simulator.dynamics.response import Response
from gearfault.simulator.mesh.table import StiffnessTable

__all__ = [
    "Method",
    "SimulationDiverged",
    "SimulationFailure",
    "SimulationJob",
    "kernel_system",
    "runaway_limit",
    "simulate",
    "simulate_many",
    "stiffness_for",
]

FloatArray = NDArray[np.float64]
Method = Literal["fast", "reference"]


class SimulationDiverged(ValueError):
    """A run blew up (NaN, overflow or a runaway amplitude).

    Attributes
    ----------
    reason : str
        What happened and when.
    parameters : dict
        The parameters of the run (as in :attr:`Response.parameters`).
    time : float
        Simulated time [s] at which the blow-up was detected.
    """

    def __init__(self, reason: str, parameters: dict[str, Any], time: float) -> None:
        self.reason = reason
        self.parameters = parameters
        self.time = time
        op = parameters.get("operating", {})
        opts = parameters.get("integration", {})
        summary = (
            f"speed = {op.get('speed', math.nan) * 60 / (2 * math.pi):.6g} r/min, "
            f"backlash b = {op.get('backlash', math.nan):.4g} m, "
            f"error amplitude = {op.get('error_amplitude', math.nan):.4g} m, "
            f"mesh damping ratio = {op.get('mesh_damping_ratio', math.nan):.4g}, "
            f"torque = {op.get('input_torque', math.nan):.4g} N·m, "
            f"steps per mesh period = {opts.get('steps_per_mesh_period', '?')}, "
            f"stiffness = {parameters.get('stiffness', {}).get('description', '?')!r}, "
            f"method = {parameters.get('method', '?')}"
        )
        super().__init__(f"simulation diverged at t = {time:.6g} s: {reason} ({summary})")


def runaway_limit(pair: GearPair) -> float:
    """Displacement bound [m] beyond which a run counts as diverged.

    :data:`gearfault.assumptions.RUNAWAY_TOOTH_DEPTHS` whole tooth depths of the pinion.
    """
    p = pair.pinion
    depth = (p.addendum_coefficient + p.dedendum_coefficient) * p.normal_module
    return float(A.RUNAWAY_TOOTH_DEPTHS.value) * depth


def kernel_system(model: DynamicModel, steps_per_mesh_period: int, limit: float) -> K.KernelSystem:
    """The arrays of the compiled kernels for ``model`` with N = ``steps_per_mesh_period``.

    Parameters
    ----------
    model : DynamicModel
        The reduced model.
    steps_per_mesh_period : int
        RK4 steps per mesh period (≥ 1).
    limit : float
        Runaway displacement bound [m] (:func:`runaway_limit`).
    """
    n = int(steps_per_mesh_period)
    if n < 1:
        raise ValueError(f"steps_per_mesh_period = {steps_per_mesh_period} must be ≥ 1")
    params = model.kernel_parameters(n)
    table = np.ascontiguousarray(model.stage_table(n))
    return K.KernelSystem(
        params=params,
        table=table,
        steps_per_mesh_period=n,
        steps_per_revolution=model.pinion_teeth * n,
        step=float(params[K.P_H]),
        limit=float(limit),
    )


def stiffness_for(pair: GearPair, crack: Crack | None, mesh: MeshOptions) -> StiffnessTable:
    """The mesh-stiffness table of ``pair`` (with ``crack``) from the potential-energy model."""
    try:
        from gearfault.simulator.mesh.stiffness import mesh_stiffness
    except ImportError as exc:
        raise ValueError(
            "the mesh-stiffness model (gearfault.simulator.mesh.stiffness.mesh_stiffness) is not "
            "available; pass stiffness=StiffnessTable(...) explicitly"
        ) from exc
    table: StiffnessTable = mesh_stiffness(pair, crack, mesh)
    return table


# ---------------------------------------------------------------------------------------------
# parameters record
# ---------------------------------------------------------------------------------------------
def _plain(obj: Any) -> Any:
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {f.name: _plain(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    return obj


def _stiffness_record(table: StiffnessTable) -> dict[str, Any]:
    digest = hashlib.sha256(np.ascontiguousarray(table.stiffness).tobytes()).hexdigest()
    return {
        "description": table.description,
        "positions": table.size,
        "mean": table.mean,
        "ripple": table.ripple,
        "base_helix_angle": table.base_helix_angle,
        "sha256": digest,
    }


def _parameters(
    pair: GearPair,
    operating: Operating,
    table: StiffnessTable,
    options: IntegrationOptions,
    method: str,
    crack: Crack | None,
) -> dict[str, Any]:
    return {
        "format": "gearfault.response",
        "gearfault_version": __version__,
        "method": method,
        "pair": {"pinion": _plain(pair.pinion), "gear": _plain(pair.gear)},
        "operating": _plain(operating),
        "crack": None if crack is None else _plain(crack),
        "integration": _plain(options),
        "stiffness": _stiffness_record(table),
    }


# ---------------------------------------------------------------------------------------------
# steady-state test shared by both paths (the kernel has the same rule compiled)
# ---------------------------------------------------------------------------------------------
def _repeat_period(strobes: FloatArray, tolerance: float, max_period: int) -> int:
    """Smallest p ≤ max_period with the last strobe matching the one p earlier, else 0."""
    cur = strobes.shape[0] - 1
    q, v = strobes[cur, :N_DOF], strobes[cur, N_DOF:]
    qn, vn = float(np.max(np.abs(q))), float(np.max(np.abs(v)))
    for per in range(1, min(max_period, cur) + 1):
        d = strobes[cur] - strobes[cur - per]
        if (
            np.max(np.abs(d[:N_DOF])) <= tolerance * qn + 1e-300
            and np.max(np.abs(d[N_DOF:])) <= tolerance * vn + 1e-300
        ):
            return per
    return 0


# ---------------------------------------------------------------------------------------------
# the two paths
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class _Run:
    series_step: NDArray[np.int64]
    series_state: FloatArray
    mesh_step: NDArray[np.int64]
    mesh_state: FloatArray
    rev_step: NDArray[np.int64]
    rev_state: FloatArray
    transient_revolutions: int
    steady_period: int


RK4_STABILITY_LIMIT = 2.0 * math.sqrt(2.0)
"""|ω h| on the imaginary axis beyond which classical RK4 amplifies an undamped mode."""


def _diverged(model: DynamicModel, u: FloatArray, limit: float, steps: int | None = None) -> str:
    omega_h = model.largest_angular_frequency() * model.mesh_period
    if not np.all(np.isfinite(u)):
        what = "the state is no longer finite (NaN or overflow)"
    else:
        worst = int(np.argmax(np.abs(u[:N_DOF])))
        what = (
            f"runaway amplitude: |{('y1', 'z1', 'y2', 'z2', 'x')[worst]}| = "
            f"{abs(u[worst]):.4g} m exceeds {limit:.4g} m "
            f"(largest natural angular frequency × mesh period = {omega_h:.4g} rad)"
        )
    if steps is not None and omega_h / steps > RK4_STABILITY_LIMIT:
        need = math.ceil(omega_h / 2.0)  # ω h ≤ 2, inside the stability limit with a margin
        what += (
            f"; the fixed RK4 step is unstable here (ω_max h = {omega_h / steps:.3g} > "
            f"{RK4_STABILITY_LIMIT:.3g}, as at low speed): use steps_per_mesh_period ≥ {need} "
            "(--steps-per-mesh-period)"
        )
    return what


def _run_fast(
    model: DynamicModel,
    options: IntegrationOptions,
    u0: FloatArray,
    limit: float,
    params: dict[str, Any],
) -> _Run:
    system = kernel_system(model, options.steps_per_mesh_period, limit)
    n, s = system.steps_per_mesh_period, system.steps_per_revolution
    h = system.step
    u = u0.copy()
    e_i = np.zeros(0, dtype=np.int64)
    e_u = np.zeros((0, N_STATE))
    # transient
    n_trans = options.transient_revolutions
    tol = options.steady_state_tolerance
    rev_i = np.zeros(n_trans + 1 if tol > 0 else 0, dtype=np.int64)
    rev_u = np.zeros((rev_i.size, N_STATE))
    status, phase, step, _, _, n_rev = K.integrate_kernel(
        u,
        0,
        0,
        n_trans * s,
        system.params,
        system.table,
        n,
        s,
        0,
        limit,
        e_i,
        e_u,
        e_i,
        e_u,
        rev_i,
        rev_u,
        tol,
        int(A.STEADY_STATE_MAX_PERIOD.value),
        int(A.STEADY_STATE_CONFIRMATIONS.value),
    )
    if status == K.DIVERGED:
        raise SimulationDiverged(_diverged(model, u, limit, n), params, step * h)
    steady_period = 0
    if status == K.STEADY:
        steady_period = _repeat_period(rev_u[:n_rev], tol, int(A.STEADY_STATE_MAX_PERIOD.value))
    trans_revs = step // s
    # record
    n_rec = options.record_revolutions * s
    keep = options.keep_every if options.store_series else 0
    cap = -(-n_rec // options.keep_every) if options.store_series else 0
    ser_i = np.zeros(cap, dtype=np.int64)
    ser_u = np.zeros((cap, N_STATE))
    mesh_i = np.zeros(options.record_revolutions * model.pinion_teeth, dtype=np.int64)
    mesh_u = np.zeros((mesh_i.size, N_STATE))
    rev_i = np.zeros(options.record_revolutions, dtype=np.int64)
    rev_u = np.zeros((rev_i.size, N_STATE))
    status, phase, step, n_ser, n_mesh, n_rev = K.integrate_kernel(
        u,
        phase,
        step,
        n_rec,
        system.params,
        system.table,
        n,
        s,
        keep,
        limit,
        ser_i,
        ser_u,
        mesh_i,
        mesh_u,
        rev_i,
        rev_u,
        0.0,
        1,
        1,
    )
    if status == K.DIVERGED:
        raise SimulationDiverged(_diverged(model, u, limit, n), params, step * h)
    return _Run(
        ser_i[:n_ser],
        ser_u[:n_ser],
        mesh_i[:n_mesh],
        mesh_u[:n_mesh],
        rev_i[:n_rev],
        rev_u[:n_rev],
        int(trans_revs),
        steady_period,
    )


def _run_reference(
    model: DynamicModel,
    options: IntegrationOptions,
    u0: FloatArray,
    limit: float,
    params: dict[str, Any],
    rtol: float,
    solver: str,
) -> _Run:
    from scipy.integrate import solve_ivp

    n = options.steps_per_mesh_period
    s = model.pinion_teeth * n
    h = model.mesh_period / n
    scale_q = model.characteristic_length()
    scale_v = scale_q * model.largest_angular_frequency()
    atol = np.concatenate([np.full(N_DOF, rtol * scale_q), np.full(N_DOF, rtol * scale_v)])

    def solve(u: FloatArray, step0: int, step1: int, eval_steps: NDArray[np.int64] | None) -> Any:
        sol = solve_ivp(
            model.rhs,
            (step0 * h, step1 * h),
            u,
            method=solver,
            rtol=rtol,
            atol=atol,
            t_eval=None if eval_steps is None else eval_steps * h,
        )
        end = sol.y[:, -1] if sol.y.shape[1] else u
        if (
            sol.status < 0
            or not np.all(np.isfinite(sol.y))
            or np.any(np.abs(sol.y[:N_DOF]) > limit)
        ):
            bad = end if np.all(np.isfinite(end)) else np.full(N_STATE, np.nan)
            reason = _diverged(model, bad, limit) if sol.status >= 0 else sol.message
            raise SimulationDiverged(f"solve_ivp: {reason}", params, float(sol.t[-1]))
        return sol

    u = u0.copy()
    step = 0
    tol = options.steady_state_tolerance
    steady_period = 0
    if tol > 0:
        revs = [u.copy()]
        streak, streak_period = 0, 0
        for _ in range(options.transient_revolutions):
            per = _repeat_period(np.array(revs), tol, int(A.STEADY_STATE_MAX_PERIOD.value))
            if per:
                streak = streak + 1 if per == streak_period else 1
                streak_period = per
                if streak >= int(A.STEADY_STATE_CONFIRMATIONS.value):
                    steady_period = per
                    break
            else:
                streak, streak_period = 0, 0
            sol = solve(u, step, step + s, None)
            u = sol.y[:, -1].copy()
            step += s
            revs.append(u.copy())
    elif options.transient_revolutions > 0:
        sol = solve(u, 0, options.transient_revolutions * s, None)
        u = sol.y[:, -1].copy()
        step = options.transient_revolutions * s
    trans_revs = step // s
    n_rec = options.record_revolutions * s
    series = (
        np.arange(step, step + n_rec, options.keep_every, dtype=np.int64)
        if options.store_series
        else np.zeros(0, dtype=np.int64)
    )
    mesh = np.arange(step, step + n_rec, n, dtype=np.int64)
    rev = np.arange(step, step + n_rec, s, dtype=np.int64)
    wanted = np.unique(np.concatenate([series, mesh, rev, [step + n_rec]]))
    sol = solve(u, step, step + n_rec, wanted)
    states = sol.y.T
    index = {int(k): i for i, k in enumerate(wanted)}

    def pick(steps: NDArray[np.int64]) -> FloatArray:
        return states[[index[int(k)] for k in steps]] if steps.size else np.zeros((0, N_STATE))

    return _Run(
        series, pick(series), mesh, pick(mesh), rev, pick(rev), int(trans_revs), steady_period
    )


def _mesh_quantities(
    model: DynamicModel, run: _Run, h: float, n: int, method: str
) -> tuple[FloatArray, FloatArray]:
    """δ [m] and F [N] at the series samples (from the kernel's own stage table when fast)."""
    u = run.series_state
    if u.shape[0] == 0:
        return np.zeros(0), np.zeros(0)
    p = model.projection()
    if method == "fast":
        table = model.stage_table(n)
        rows = 2 * (run.series_step % (model.pinion_teeth * n))
        k, cm, e, ed = (table[rows, i] for i in range(4))
    else:
        t = run.series_step * h
        k = model.normal_stiffness(t)
        cm = model.mesh_damping(k)
        e = model.transmission_error(t)
        ed = model.transmission_error_rate(t)
    delta = u[:, :N_DOF] @ p - e
    rate = u[:, N_DOF:] @ p - ed
    force = k * dead_zone(delta, model.half_backlash) + cm * rate
    return delta, force


def simulate(
    pair: GearPair | Scenario,
    operating: Operating | None = None,
    stiffness: StiffnessTable | None = None,
    options: IntegrationOptions | None = None,
    *,
    method: Method = "fast",
    initial_state: ArrayLike | None = None,
    crack: Crack | None = None,
    mesh_options: MeshOptions | None = None,
    reference_rtol: float = 1e-10,
    reference_solver: str = "DOP853",
) -> Response:
    """Simulate the pair and return a :class:`Response`.

    Parameters
    ----------
    pair : GearPair or Scenario
        The pair; a :class:`~gearfault.params.Scenario` supplies the pair, operating point,
        crack, mesh and integration options at once (explicit arguments override it).
    operating : Operating, optional
        Operating point (default :class:`Operating()`).
    stiffness : StiffnessTable, optional
        Transverse mesh stiffness over one pinion revolution [N/m]; default: the
        potential-energy model for the pair and ``crack``.
    options : IntegrationOptions, optional
        Step, transient, record length, storage (default :class:`IntegrationOptions()`).
    method : {"fast", "reference"}
        Compiled fixed-step RK4, or ``scipy.integrate.solve_ivp`` with a Python right-hand side.
    initial_state : array_like, shape (10,), optional
        Start state [m, m/s] at t = 0 (default: the static equilibrium at the mean stiffness).
    crack : Crack, optional
        The crack (for the default stiffness and the record).
    mesh_options : MeshOptions, optional
        Options of the default stiffness model.
    reference_rtol : float
        Relative tolerance of the reference path (the absolute one follows from the model's
        displacement scale).
    reference_solver : str
        ``solve_ivp`` method of the reference path ("DOP853", "RK45", "Radau", …).

    Raises
    ------
    SimulationDiverged
        On NaN, overflow or a runaway amplitude.
    ValueError
        On inconsistent inputs.
    """
    if isinstance(pair, Scenario):
        scenario = pair
        pair = scenario.pair
        operating = scenario.operating if operating is None else operating
        options = scenario.integration if options is None else options
        crack = scenario.crack if crack is None else crack
        mesh_options = scenario.mesh if mesh_options is None else mesh_options
    if not isinstance(pair, GearPair):
        raise ValueError(f"pair must be a GearPair or a Scenario, got {type(pair).__name__}")
    operating = Operating() if operating is None else operating
    options = IntegrationOptions() if options is None else options
    if method not in ("fast", "reference"):
        raise ValueError(f"method = {method!r} is not allowed; choose 'fast' or 'reference'")
    if not (0.0 < reference_rtol < 1e-2):
        raise ValueError(f"reference_rtol = {reference_rtol!r} is out of range; allowed (0, 0.01)")
    if stiffness is None:
        stiffness = stiffness_for(
            pair, crack, MeshOptions() if mesh_options is None else mesh_options
        )
    model = build_model(pair, operating, stiffness)
    if initial_state is None:
        u0 = model.static_equilibrium()
    else:
        u0 = np.array(initial_state, dtype=np.float64).reshape(-1)
        if u0.size != N_STATE or not np.all(np.isfinite(u0)):
            raise ValueError(
                f"initial_state must be {N_STATE} finite numbers [m, m/s], got shape {u0.shape}"
            )
    params = _parameters(pair, operating, stiffness, options, method, crack)
    limit = runaway_limit(pair)
    n = options.steps_per_mesh_period
    h = model.mesh_period / n
    if method == "fast":
        run = _run_fast(model, options, u0, limit, params)
    else:
        run = _run_reference(model, options, u0, limit, params, reference_rtol, reference_solver)
    delta, force = _mesh_quantities(model, run, h, n, method)
    b = model.half_backlash
    params["run"] = {
        "step": h,
        "mesh_period": model.mesh_period,
        "revolution_period": model.revolution_period,
        "transient_revolutions_run": run.transient_revolutions,
        "steady_state_reached": run.steady_period > 0,
        "steady_period_revolutions": run.steady_period,
        "start_time": run.transient_revolutions * model.revolution_period,
        "initial_state": [float(v) for v in u0],
        "natural_frequencies_hz": [float(f) for f in model.natural_frequencies()],
        "runaway_limit": limit,
        "reference_rtol": reference_rtol if method == "reference" else None,
        "reference_solver": reference_solver if method == "reference" else None,
    }
    return Response(
        time=run.series_step.astype(np.float64) * h,
        state=run.series_state,
        mesh_deflection=delta,
        mesh_force=force,
        contact_loss=np.abs(delta) <= b,
        back_impact=delta < -b,
        mesh_strobe_time=run.mesh_step.astype(np.float64) * h,
        mesh_strobe_state=run.mesh_state,
        revolution_strobe_time=run.rev_step.astype(np.float64) * h,
        revolution_strobe_state=run.rev_state,
        parameters_json=json.dumps(params, allow_nan=True),
    )


# ---------------------------------------------------------------------------------------------
# many runs
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class SimulationJob:
    """One run for :func:`simulate_many` (the arguments of :func:`simulate`)."""

    pair: GearPair | Scenario
    operating: Operating | None = None
    stiffness: StiffnessTable | None = None
    options: IntegrationOptions | None = None
    method: Method = "fast"
    initial_state: tuple[float, ...] | None = None
    crack: Crack | None = None
    label: str = ""


@dataclass(frozen=True)
class SimulationFailure:
    """A run of :func:`simulate_many` that failed.

    Attributes
    ----------
    index : int
        Position of the job in the list.
    label : str
        The job's label.
    error_type : str
        Exception class name (``SimulationDiverged``, ``ValueError``, …).
    reason : str
        The error message.
    parameters_json : str
        The run's parameters when known (JSON, ``"{}"`` otherwise).
    """

    index: int
    label: str
    error_type: str
    reason: str
    parameters_json: str = "{}"


def _job_kwargs(job: SimulationJob | Scenario | Mapping[str, Any]) -> tuple[dict[str, Any], str]:
    if isinstance(job, Scenario):
        return {"pair": job}, ""
    if isinstance(job, SimulationJob):
        kw = {f.name: getattr(job, f.name) for f in dataclasses.fields(job) if f.name != "label"}
        return kw, job.label
    if isinstance(job, Mapping):
        kw = dict(job)
        label = str(kw.pop("label", ""))
        return kw, label
    raise ValueError(
        f"a job must be a SimulationJob, a Scenario or a mapping of simulate() arguments, got "
        f"{type(job).__name__}"
    )


def simulate_many(
    jobs: Sequence[SimulationJob | Scenario | Mapping[str, Any]],
) -> list[Response | SimulationFailure]:
    """Run ``jobs`` one after another; a failed run becomes a :class:`SimulationFailure`.

    Only :class:`SimulationDiverged` and ``ValueError`` (bad parameters) are caught; the list
    keeps the order of ``jobs``.
    """
    out: list[Response | SimulationFailure] = []
    for i, job in enumerate(jobs):
        label = ""
        try:
            kwargs, label = _job_kwargs(job)
            out.append(simulate(**kwargs))
        except SimulationDiverged as exc:
            out.append(
                SimulationFailure(
                    i,
                    label,
                    type(exc).__name__,
                    str(exc),
                    json.dumps(exc.parameters, allow_nan=True),
                )
            )
        except ValueError as exc:
            out.append(SimulationFailure(i, label, type(exc).__name__, str(exc)))
    return out
