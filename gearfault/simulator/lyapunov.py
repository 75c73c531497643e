"""Largest Lyapunov exponent of any flow or map, with an uncertainty from block averages.

Two independent estimators (Benettin et al. 1980; Wolf et al. 1985; Parker & Chua 1989 §6):

* **variational** — the tangent vector ``v`` obeys ``dv/dt = J(t, x) v`` (flows) or
  ``v' = J(x) v`` (maps); it is integrated with the state by the same fixed-step RK4 and
  renormalised periodically;
* **two-trajectory** — a companion trajectory at distance ``separation`` is integrated beside the
  reference one and pulled back to that distance periodically (needs no Jacobian, so it works for
  any right-hand side, including non-smooth ones such as backlash).

Both average ``log(growth)`` over the renormalisation intervals after a transient (during which
the vector aligns with the most expanding direction).  The recorded span is cut into ``n_blocks``
consecutive blocks; the standard error of the mean over the blocks is the uncertainty.  It
measures the fluctuation from block to block, not the finite-time bias, which falls as 1/T:
on a linear decaying gear run (exact −155.27 1/s) ``analyse_run`` gives −149.90 ± 1.11 1/s
over 40 revolutions, −154.1 ± 1.0 over 160 and −154.9 ± 1.3 over 640.

Units: exponents are per unit of the right-hand side's time (1/s for the gear) for flows and per
iteration for maps.  Multiply by a strobe period to get the exponent per strobe.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numba import njit, types

from gearfault.simulator.flows import (
    JACOBIAN_TYPE,
    MAP_JACOBIAN_TYPE,
    MAP_TYPE,
    RHS_TYPE,
    as_parameter_array,
    as_state_array,
    kernel_for,
    positive_float,
    positive_int,
)

__all__ = ["LyapunovEstimate", "lyapunov_flow", "lyapunov_from_growth", "lyapunov_map"]

_F64 = types.float64
_I64 = types.int64
_VEC = types.float64[::1]

Method = Literal["auto", "variational", "two-trajectory"]


# ---------------------------------------------------------------------------------------------
# numeric helpers (no user callables inside, so they can be compiled on their own)
# ---------------------------------------------------------------------------------------------
@njit(_F64(_VEC, _VEC), cache=True)
def _weighted_norm(v: np.ndarray, scale: np.ndarray) -> float:
    s = 0.0
    for i in range(v.size):
        r = v[i] / scale[i]
        s += r * r
    return math.sqrt(s)


@njit(_VEC(types.float64[:, ::1], _VEC), cache=True)
def _matvec(a: np.ndarray, v: np.ndarray) -> np.ndarray:
    n = v.size
    out = np.zeros(n)
    for i in range(n):
        s = 0.0
        for j in range(n):
            s += a[i, j] * v[j]
        out[i] = s
    return out


# ---------------------------------------------------------------------------------------------
# kernels (the user's functions are called inline; see flows.kernel_for)
# ---------------------------------------------------------------------------------------------
def _flow_two_trajectory(rhs, x0, y0, p, t0, dt, steps_per_renorm, n_renorms, separation, scale):
    """Reference ``x`` and companion ``y`` (at ``separation`` from x); log growth per interval."""
    logs = np.empty(n_renorms)
    x = x0.copy()
    y = y0.copy()
    half = 0.5 * dt
    sixth = dt / 6.0
    for r in range(n_renorms):
        step0 = r * steps_per_renorm
        for which in range(2):
            z = x.copy() if which == 0 else y.copy()
            for s in range(steps_per_renorm):
                t = t0 + (step0 + s) * dt
                k1 = rhs(t, z, p)
                k2 = rhs(t + half, z + half * k1, p)
                k3 = rhs(t + half, z + half * k2, p)
                k4 = rhs(t + dt, z + dt * k3, p)
                z = z + sixth * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
            if which == 0:
                x = z
            else:
                y = z
        delta = y - x
        d = _weighted_norm(delta, scale)
        if not math.isfinite(d):
            return logs, x, y, r
        if d == 0.0:
            # the companion merged with the reference to round-off: contraction beyond eps
            logs[r] = -np.inf
            return logs, x, y, r + 1
        logs[r] = math.log(d / separation)
        y = x + delta * (separation / d)
    return logs, x, y, n_renorms


_flow_two_trajectory_nb = njit(
    types.Tuple((_VEC, _VEC, _VEC, _I64))(
        RHS_TYPE, _VEC, _VEC, _VEC, _F64, _F64, _I64, _I64, _F64, _VEC
    ),
    cache=True,
)(_flow_two_trajectory)


def _flow_variational(rhs, jac, x0, v0, p, t0, dt, steps_per_renorm, n_renorms, scale):
    """State and tangent vector by RK4 on (dx/dt = f, dv/dt = J v); log growth per interval."""
    logs = np.empty(n_renorms)
    x = x0.copy()
    v = v0 / _weighted_norm(v0, scale)
    half = 0.5 * dt
    sixth = dt / 6.0
    for r in range(n_renorms):
        for s in range(steps_per_renorm):
            t = t0 + (r * steps_per_renorm + s) * dt
            k1x = rhs(t, x, p)
            k1v = _matvec(jac(t, x, p), v)
            x2 = x + half * k1x
            v2 = v + half * k1v
            k2x = rhs(t + half, x2, p)
            k2v = _matvec(jac(t + half, x2, p), v2)
            x3 = x + half * k2x
            v3 = v + half * k2v
            k3x = rhs(t + half, x3, p)
            k3v = _matvec(jac(t + half, x3, p), v3)
            x4 = x + dt * k3x
            v4 = v + dt * k3v
            k4x = rhs(t + dt, x4, p)
            k4v = _matvec(jac(t + dt, x4, p), v4)
            x = x + sixth * (k1x + 2.0 * k2x + 2.0 * k3x + k4x)
            v = v + sixth * (k1v + 2.0 * k2v + 2.0 * k3v + k4v)
        d = _weighted_norm(v, scale)
        if not math.isfinite(d) or not math.isfinite(_weighted_norm(x, scale)):
            return logs, x, v, r
        if d == 0.0:
            logs[r] = -np.inf
            return logs, x, v, r + 1
        logs[r] = math.log(d)
        v = v / d
    return logs, x, v, n_renorms


_flow_variational_nb = njit(
    types.Tuple((_VEC, _VEC, _VEC, _I64))(
        RHS_TYPE, JACOBIAN_TYPE, _VEC, _VEC, _VEC, _F64, _F64, _I64, _I64, _VEC
    ),
    cache=True,
)(_flow_variational)


def _map_two_trajectory(fmap, x0, y0, p, n_iter, separation, scale):
    logs = np.empty(n_iter)
    x = x0.copy()
    y = y0.copy()
    for r in range(n_iter):
        x = fmap(x, p)
        y = fmap(y, p)
        delta = y - x
        d = _weighted_norm(delta, scale)
        if not math.isfinite(d):
            return logs, x, y, r
        if d == 0.0:
            logs[r] = -np.inf
            return logs, x, y, r + 1
        logs[r] = math.log(d / separation)
        y = x + delta * (separation / d)
    return logs, x, y, n_iter


_map_two_trajectory_nb = njit(
    types.Tuple((_VEC, _VEC, _VEC, _I64))(MAP_TYPE, _VEC, _VEC, _VEC, _I64, _F64, _VEC),
    cache=True,
)(_map_two_trajectory)


def _map_variational(fmap, jac, x0, v0, p, n_iter, scale):
    logs = np.empty(n_iter)
    x = x0.copy()
    v = v0 / _weighted_norm(v0, scale)
    for r in range(n_iter):
        v = _matvec(jac(x, p), v)
        x = fmap(x, p)
        d = _weighted_norm(v, scale)
        if not math.isfinite(d) or not math.isfinite(_weighted_norm(x, scale)):
            return logs, x, v, r
        if d == 0.0:
            logs[r] = -np.inf
            return logs, x, v, r + 1
        logs[r] = math.log(d)
        v = v / d
    return logs, x, v, n_iter


_map_variational_nb = njit(
    types.Tuple((_VEC, _VEC, _VEC, _I64))(
        MAP_TYPE, MAP_JACOBIAN_TYPE, _VEC, _VEC, _VEC, _I64, _VEC
    ),
    cache=True,
)(_map_variational)


# ---------------------------------------------------------------------------------------------
# result
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class LyapunovEstimate:
    """The largest Lyapunov exponent of a run and its uncertainty.

    Attributes
    ----------
    exponent : float
        Largest Lyapunov exponent [1/time unit of the right-hand side (1/s for the gear); 1 per
        iteration for a map].  ``-inf`` when the perturbation contracted below round-off (a
        superstable orbit, or a renormalisation interval too long for the contraction rate).
    standard_error : float
        Standard error of the mean over ``n_blocks`` consecutive blocks [same unit]; ``nan``
        when ``exponent`` is not finite.  It leaves out the O(1/T) finite-time bias (module
        docstring).
    block_exponents : tuple of float
        The exponent of each block [same unit].
    method : str
        ``"variational"`` or ``"two-trajectory"``.
    averaging_time : float
        Span the exponent is averaged over [time unit; iterations for a map].
    renormalisations : int
        Renormalisation intervals averaged.
    unit : str
        ``"1/s"`` style label of the exponent's unit (``"1/time"`` for flows, whose time unit is
        the caller's; ``"1/iteration"`` for maps).
    """

    exponent: float
    standard_error: float
    block_exponents: tuple[float, ...]
    method: str
    averaging_time: float
    renormalisations: int
    unit: str

    def per_period(self, period: float) -> tuple[float, float]:
        """``(exponent, standard_error)`` per strobe ``period`` [dimensionless].

        ``period`` is in the time unit of the exponent (s for the gear).
        """
        return self.exponent * period, self.standard_error * period

    def as_dict(self) -> dict[str, float | int | str]:
        """Scalar fields for a table row (block values left out)."""
        return {
            "lyapunov_exponent": self.exponent,
            "lyapunov_standard_error": self.standard_error,
            "lyapunov_method": self.method,
            "lyapunov_averaging_time": self.averaging_time,
            "lyapunov_unit": self.unit,
        }


def lyapunov_from_growth(
    log_growth: np.ndarray,
    interval: float,
    *,
    n_blocks: int = 10,
    method: str = "two-trajectory",
    unit: str = "1/time",
) -> LyapunovEstimate:
    """Build an estimate from the log growth of each renormalisation interval.

    For simulators with their own tangent or companion-trajectory kernels (e.g. the gear
    dynamics): pass ``log(|v(t_k+1)| / |v(t_k)|)`` for consecutive intervals after the transient.

    Parameters
    ----------
    log_growth : array_like
        Log growth per interval [dimensionless]; ``-inf`` marks a collapse to round-off.
    interval : float
        Length of one interval [time unit; 1 for maps] (> 0).
    n_blocks : int
        Blocks for the standard error (2 … len(log_growth)).
    method : str
        Label of the estimator.
    unit : str
        Label of the exponent's unit (e.g. ``"1/s"``).

    Returns
    -------
    LyapunovEstimate
    """
    logs = np.asarray(log_growth, dtype=np.float64).reshape(-1)
    interval = positive_float("interval", interval)
    n_blocks = positive_int("n_blocks", n_blocks, lo=2)
    n = logs.size
    if n < n_blocks:
        raise ValueError(f"log_growth has {n} intervals; at least n_blocks = {n_blocks} needed")
    if np.any(np.isnan(logs)) or np.any(np.isposinf(logs)):
        raise ValueError("log_growth must be finite or -inf")
    total = n * interval
    if not np.all(np.isfinite(logs)):
        return LyapunovEstimate(-math.inf, math.nan, (), method, total, n, unit)
    per_block = n // n_blocks
    used = logs[: per_block * n_blocks].reshape(n_blocks, per_block)
    blocks = used.sum(axis=1) / (per_block * interval)
    exponent = float(logs.sum() / total)
    error = float(np.std(blocks, ddof=1) / math.sqrt(n_blocks))
    return LyapunovEstimate(
        exponent=exponent,
        standard_error=error,
        block_exponents=tuple(float(b) for b in blocks),
        method=method,
        averaging_time=total,
        renormalisations=n,
        unit=unit,
    )


def _scale_vector(scale: Sequence[float] | np.ndarray | None, n: int) -> np.ndarray:
    if scale is None:
        return np.ones(n)
    arr = np.ascontiguousarray(np.array(scale, dtype=np.float64).reshape(-1))
    if arr.size != n or not np.all(np.isfinite(arr)) or np.any(arr <= 0.0):
        raise ValueError(
            f"scale must hold {n} finite positive values (one per state coordinate), got "
            f"{arr.tolist()}"
        )
    return arr


def _unit_direction(rng: np.random.Generator, scale: np.ndarray) -> np.ndarray:
    u = rng.standard_normal(scale.size) * scale
    return np.ascontiguousarray(u / float(_weighted_norm(u, scale)))


def _choose_method(method: str, jacobian: object) -> str:
    if method not in ("auto", "variational", "two-trajectory"):
        raise ValueError(
            f"method = {method!r} is not allowed; choose one of "
            "('auto', 'variational', 'two-trajectory')"
        )
    if method == "auto":
        return "variational" if jacobian is not None else "two-trajectory"
    if method == "variational" and jacobian is None:
        raise ValueError("method = 'variational' needs a jacobian")
    return method


# ---------------------------------------------------------------------------------------------
# public API
# ---------------------------------------------------------------------------------------------
def lyapunov_flow(
    rhs: Callable[..., np.ndarray],
    x0: Sequence[float] | np.ndarray,
    params: Sequence[float] | np.ndarray | None = None,
    *,
    dt: float,
    duration: float,
    transient: float = 0.0,
    jacobian: Callable[..., np.ndarray] | None = None,
    method: Method = "auto",
    renormalisation_steps: int = 10,
    t0: float = 0.0,
    separation: float = 1e-8,
    scale: Sequence[float] | np.ndarray | None = None,
    n_blocks: int = 10,
    seed: int | np.random.SeedSequence | None = 0,
) -> LyapunovEstimate:
    """Largest Lyapunov exponent of the flow ``dx/dt = rhs(t, x, p)`` by fixed-step RK4.

    Parameters
    ----------
    rhs : callable
        ``rhs(t, x, p) -> dx/dt`` (:mod:`gearfault.simulator.flows` conventions); numba-jitted
        for speed.
    x0 : array_like
        Initial state at ``t0`` [state units].
    params : array_like, optional
        Parameter vector ``p``.
    dt : float
        RK4 step [time unit of ``rhs``].
    duration : float
        Span averaged after the transient [time unit]; rounded to whole renormalisation
        intervals, at least ``n_blocks`` of them.
    transient : float
        Span integrated first, with the perturbation already evolving (so it aligns with the
        most expanding direction) but not averaged [time unit].
    jacobian : callable, optional
        ``jac(t, x, p) -> J``; enables the variational method.
    method : {"auto", "variational", "two-trajectory"}
        ``"auto"``: variational when a Jacobian is given, else two trajectories.
    renormalisation_steps : int
        RK4 steps between renormalisations (>= 1).  Keep the growth per interval moderate
        (``|exponent| * renormalisation_steps * dt`` below about 10) for the two-trajectory method.
    t0 : float
        Initial time [time unit].
    separation : float
        Two-trajectory distance, in the norm weighted by ``scale`` (> 0) [state units ÷
        ``scale``].
    scale : array_like, optional
        Per-coordinate scale of the norm ``||d|| = sqrt(sum((d_i/scale_i)^2))`` [state units];
        use the attractor's size per coordinate for states of mixed units.  Default: ones.
    n_blocks : int
        Blocks for the uncertainty (>= 2).
    seed : int or numpy.random.SeedSequence or None
        Seed of the initial perturbation direction.

    Returns
    -------
    LyapunovEstimate
        Exponent in 1/(time unit of ``rhs``).
    """
    chosen = _choose_method(method, jacobian)
    dt = positive_float("dt", dt)
    duration = positive_float("duration", duration)
    if not math.isfinite(transient) or transient < 0.0:
        raise ValueError(f"transient = {transient:g} is out of range; allowed [0, inf)")
    steps = positive_int("renormalisation_steps", renormalisation_steps)
    n_blocks = positive_int("n_blocks", n_blocks, lo=2)
    separation = positive_float("separation", separation)
    x = as_state_array("x0", x0)
    p = as_parameter_array(params)
    w = _scale_vector(scale, x.size)
    interval = steps * dt
    n_transient = math.ceil(transient / interval - 1e-9)
    n_record = round(duration / interval)
    if n_record < n_blocks:
        raise ValueError(
            f"duration = {duration:g} holds {n_record} renormalisation intervals of "
            f"{interval:g}; at least n_blocks = {n_blocks} are needed"
        )
    direction = _unit_direction(np.random.default_rng(seed), w)
    t_start = float(t0)
    logs_parts: list[np.ndarray] = []
    if chosen == "variational":
        kernel, (f, jac) = kernel_for(_flow_variational_nb, rhs, jacobian)
        v = direction
        for count, keep in ((n_transient, False), (n_record, True)):
            if count == 0:
                continue
            logs, x, v, done = kernel(f, jac, x, v, p, t_start, dt, steps, count, w)
            _check_done(done, count, logs)
            t_start += count * interval
            x, v = np.ascontiguousarray(x), np.ascontiguousarray(v)
            if keep:
                logs_parts.append(np.asarray(logs))
    else:
        kernel, (f,) = kernel_for(_flow_two_trajectory_nb, rhs)
        y = np.ascontiguousarray(x + separation * direction)
        for count, keep in ((n_transient, False), (n_record, True)):
            if count == 0:
                continue
            logs, x, y, done = kernel(f, x, y, p, t_start, dt, steps, count, separation, w)
            _check_done(done, count, logs)
            t_start += count * interval
            x, y = np.ascontiguousarray(x), np.ascontiguousarray(y)
            if keep:
                logs_parts.append(np.asarray(logs))
    return lyapunov_from_growth(
        logs_parts[0], interval, n_blocks=n_blocks, method=chosen, unit="1/time"
    )


def lyapunov_map(
    fmap: Callable[..., np.ndarray],
    x0: Sequence[float] | np.ndarray | float,
    params: Sequence[float] | np.ndarray | float | None = None,
    *,
    iterations: int,
    transient: int = 0,
    jacobian: Callable[..., np.ndarray] | None = None,
    method: Method = "auto",
    separation: float = 1e-8,
    scale: Sequence[float] | np.ndarray | None = None,
    n_blocks: int = 10,
    seed: int | np.random.SeedSequence | None = 0,
) -> LyapunovEstimate:
    """Largest Lyapunov exponent of the map ``x -> fmap(x, p)`` [per iteration].

    Parameters
    ----------
    fmap : callable
        ``f(x, p) -> x_next``.
    x0 : array_like
        Initial state [state units].
    params : array_like, optional
        Parameter vector ``p``.
    iterations : int
        Iterations averaged after the transient (>= n_blocks).
    transient : int
        Iterations first evolved (tangent vector included) but not averaged.
    jacobian : callable, optional
        ``jac(x, p) -> J``; enables the variational method.
    method : {"auto", "variational", "two-trajectory"}
        As in :func:`lyapunov_flow`; the renormalisation is done every iteration.
    separation, scale, n_blocks, seed
        As in :func:`lyapunov_flow`.

    Returns
    -------
    LyapunovEstimate
        Exponent per iteration.
    """
    chosen = _choose_method(method, jacobian)
    n_blocks = positive_int("n_blocks", n_blocks, lo=2)
    n_record = positive_int("iterations", iterations, lo=n_blocks)
    n_transient = positive_int("transient", transient, lo=0)
    separation = positive_float("separation", separation)
    x = as_state_array("x0", x0)
    p = as_parameter_array(params)
    w = _scale_vector(scale, x.size)
    direction = _unit_direction(np.random.default_rng(seed), w)
    logs_parts: list[np.ndarray] = []
    if chosen == "variational":
        kernel, (f, jac) = kernel_for(_map_variational_nb, fmap, jacobian)
        v = direction
        for count, keep in ((n_transient, False), (n_record, True)):
            if count == 0:
                continue
            logs, x, v, done = kernel(f, jac, x, v, p, count, w)
            _check_done(done, count, logs)
            x, v = np.ascontiguousarray(x), np.ascontiguousarray(v)
            if keep:
                logs_parts.append(np.asarray(logs))
    else:
        kernel, (f,) = kernel_for(_map_two_trajectory_nb, fmap)
        y = np.ascontiguousarray(x + separation * direction)
        for count, keep in ((n_transient, False), (n_record, True)):
            if count == 0:
                continue
            logs, x, y, done = kernel(f, x, y, p, count, separation, w)
            _check_done(done, count, logs)
            x, y = np.ascontiguousarray(x), np.ascontiguousarray(y)
            if keep:
                logs_parts.append(np.asarray(logs))
    return lyapunov_from_growth(
        logs_parts[0], 1.0, n_blocks=n_blocks, method=chosen, unit="1/iteration"
    )


def _check_done(done: int, count: int, logs: np.ndarray) -> None:
    """Raise on divergence; a contraction to round-off (-inf) is a valid (superstable) result."""
    if done < count:
        if done > 0 and np.isneginf(logs[done - 1]):
            logs[done:] = -np.inf
            return
        raise ValueError(f"the trajectory diverged after {done} of {count} renormalisations")
