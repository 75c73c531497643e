"""Generic fixed-step integration of any flow and iteration of any map, with strobe sampling.

These are the system-independent building blocks of :mod:`gearfault.simulator.motion`: they take
a right-hand side ``rhs(t, x, p) -> dx/dt`` (a flow) or a map ``f(x, p) -> x_next`` and return
strobe samples (one state per strobe period) plus the extent of the whole trajectory, which sets
the tolerance scale of period detection.

Calling conventions (the signatures numba compiles against, see :data:`RHS_SIGNATURE`):

* flow right-hand side ``rhs(t: float, x: float64[::1], p: float64[::1]) -> float64[::1]``,
* flow Jacobian ``jac(t, x, p) -> float64[:, ::1]`` (``J[i, j] = d rhs_i / d x_j``),
* map ``f(x: float64[::1], p: float64[::1]) -> float64[::1]``,
* map Jacobian ``jac(x, p) -> float64[:, ::1]``.

A numba-jitted function (``@numba.njit``, with or without ``cache=True``) or a ``numba.cfunc``
of that signature runs in compiled kernels that are themselves cached on disk (the function is
passed as a first-class function value, so one compiled kernel serves every system).  A plain
Python callable also works: the same kernel code then runs as Python (slower, same numbers).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numba import njit, types
from numba.core.ccallback import CFunc
from numba.core.registry import CPUDispatcher

__all__ = [
    "JACOBIAN_SIGNATURE",
    "MAP_JACOBIAN_SIGNATURE",
    "MAP_SIGNATURE",
    "RHS_SIGNATURE",
    "StrobedOrbit",
    "as_parameter_array",
    "as_state_array",
    "is_compiled",
    "iterate_map",
    "strobe_flow",
]

_F64 = types.float64
_I64 = types.int64
_VEC = types.float64[::1]
_MAT = types.float64[:, ::1]

RHS_SIGNATURE = _VEC(_F64, _VEC, _VEC)
"""numba signature of a flow right-hand side ``rhs(t, x, p) -> dx/dt``."""
JACOBIAN_SIGNATURE = _MAT(_F64, _VEC, _VEC)
"""numba signature of a flow Jacobian ``jac(t, x, p) -> J``."""
MAP_SIGNATURE = _VEC(_VEC, _VEC)
"""numba signature of a map ``f(x, p) -> x_next``."""
MAP_JACOBIAN_SIGNATURE = _MAT(_VEC, _VEC)
"""numba signature of a map Jacobian ``jac(x, p) -> J``."""

RHS_TYPE = types.FunctionType(RHS_SIGNATURE)
JACOBIAN_TYPE = types.FunctionType(JACOBIAN_SIGNATURE)
MAP_TYPE = types.FunctionType(MAP_SIGNATURE)
MAP_JACOBIAN_TYPE = types.FunctionType(MAP_JACOBIAN_SIGNATURE)


def is_compiled(func: Any) -> bool:
    """Whether ``func`` is a numba-compiled function (``njit`` dispatcher or ``cfunc``)."""
    return isinstance(func, CPUDispatcher | CFunc)


def kernel_for(kernel: Any, *funcs: Any) -> tuple[Callable[..., Any], tuple[Any, ...]]:
    """Pick the compiled ``kernel`` or its Python body for the given system functions.

    Returns the kernel to call and the functions to pass it.  When every function is compiled,
    the compiled kernel runs them; otherwise (numba cannot call Python from compiled code) the
    kernel's Python body runs, with each function's result converted to a float64 array.
    """
    for f in funcs:
        if not callable(f):
            raise ValueError(f"expected a callable right-hand side, map or Jacobian, got {f!r}")
    if all(is_compiled(f) for f in funcs):
        return kernel, funcs
    return _quiet(kernel.py_func), tuple(_as_array_function(f) for f in funcs)


def _quiet(body: Callable[..., Any]) -> Callable[..., Any]:
    """Run a kernel body with floating-point warnings off: divergence is checked explicitly."""

    def run(*args: Any) -> Any:
        with np.errstate(over="ignore", invalid="ignore"):
            return body(*args)

    return run


def _as_array_function(func: Callable[..., Any]) -> Callable[..., np.ndarray]:
    def wrapped(*args: Any) -> np.ndarray:
        return np.asarray(func(*args), dtype=np.float64)

    return wrapped


def as_state_array(name: str, value: Any) -> np.ndarray:
    """A finite, C-contiguous float64 vector copy of a state; ValueError otherwise."""
    arr = np.array(value, dtype=np.float64, copy=True).reshape(-1)
    if arr.size == 0:
        raise ValueError(f"{name} must have at least one component, got an empty array")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite, got {arr!r}")
    return np.ascontiguousarray(arr)


def as_parameter_array(value: Sequence[float] | np.ndarray | float | None) -> np.ndarray:
    """System parameters as a C-contiguous float64 vector (``None`` gives an empty vector)."""
    if value is None:
        return np.zeros(0, dtype=np.float64)
    arr = np.ascontiguousarray(np.array(value, dtype=np.float64).reshape(-1))
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"params must be finite, got {arr!r}")
    return arr


def positive_int(name: str, value: Any, lo: int = 1) -> int:
    """Validate a whole number ``>= lo`` (bools refused)."""
    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        raise ValueError(f"{name} must be a whole number, got {value!r}")
    if value < lo:
        raise ValueError(f"{name} = {value} is out of range; allowed [{lo}, inf)")
    return int(value)


def positive_float(name: str, value: Any, unit: str = "") -> float:
    """Validate a finite real ``> 0``."""
    if isinstance(value, bool) or not isinstance(value, int | float | np.floating | np.integer):
        raise ValueError(f"{name} must be a real number, got {value!r}")
    v = float(value)
    if not math.isfinite(v) or v <= 0.0:
        u = f" {unit}" if unit else ""
        raise ValueError(f"{name} = {v:g}{u} is out of range; allowed (0, inf){u}")
    return v


# ---------------------------------------------------------------------------------------------
# kernels (written once; run compiled, or as Python for plain-Python callables)
# ---------------------------------------------------------------------------------------------
def _flow_strobes(rhs, x0, p, t0, dt, steps_per_strobe, n_strobes):
    """Fixed-step RK4 from ``x0`` at ``t0``; the state after every ``steps_per_strobe`` steps.

    Returns (strobes, lowest, highest, final state, completed strobes); a non-finite state
    stops the run early (completed < n_strobes).
    """
    n = x0.size
    strobes = np.empty((n_strobes, n))
    lowest = x0.copy()
    highest = x0.copy()
    x = x0.copy()
    half = 0.5 * dt
    sixth = dt / 6.0
    step = 0
    for k in range(n_strobes):
        for _ in range(steps_per_strobe):
            t = t0 + step * dt
            k1 = rhs(t, x, p)
            k2 = rhs(t + half, x + half * k1, p)
            k3 = rhs(t + half, x + half * k2, p)
            k4 = rhs(t + dt, x + dt * k3, p)
            x = x + sixth * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
            step += 1
            for i in range(n):
                if x[i] < lowest[i]:
                    lowest[i] = x[i]
                if x[i] > highest[i]:
                    highest[i] = x[i]
        for i in range(n):
            if not math.isfinite(x[i]):
                return strobes, lowest, highest, x, k
        strobes[k, :] = x
    return strobes, lowest, highest, x, n_strobes


_flow_strobes_nb = njit(
    types.Tuple((_MAT, _VEC, _VEC, _VEC, _I64))(RHS_TYPE, _VEC, _VEC, _F64, _F64, _I64, _I64),
    cache=True,
)(_flow_strobes)


def _map_orbit(fmap, x0, p, n_iterations):
    """``n_iterations`` iterates of ``fmap`` from ``x0`` (x0 itself excluded)."""
    n = x0.size
    orbit = np.empty((n_iterations, n))
    x = x0.copy()
    for k in range(n_iterations):
        x = fmap(x, p)
        for i in range(n):
            if not math.isfinite(x[i]):
                return orbit, k
        orbit[k, :] = x
    return orbit, n_iterations


_map_orbit_nb = njit(types.Tuple((_MAT, _I64))(MAP_TYPE, _VEC, _VEC, _I64), cache=True)(_map_orbit)


# ---------------------------------------------------------------------------------------------
# public wrappers
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class StrobedOrbit:
    """Strobe samples of a run after its transient.

    Attributes
    ----------
    strobes : numpy.ndarray
        ``(n_strobes, n_state)`` states at the strobe instants ``t_start + (k+1) * period``
        [state units].
    lowest, highest : numpy.ndarray
        Per-coordinate extremes over every integration step (flows) or iterate (maps) of the
        recorded span [state units]; ``highest - lowest`` is the attractor's size.
    final_state : numpy.ndarray
        The state at the last strobe (to continue the run) [state units].
    final_time : float
        Its time [time unit of the right-hand side, s for the gear]; the iteration count for a map.
    period : float
        Strobe period [time unit]; 1 for a map.
    """

    strobes: np.ndarray
    lowest: np.ndarray
    highest: np.ndarray
    final_state: np.ndarray
    final_time: float
    period: float

    @property
    def size(self) -> np.ndarray:
        """Peak-to-peak extent of every coordinate over the recorded span [state units]."""
        return self.highest - self.lowest


def _steps_per_period(period: float, dt: float) -> int:
    steps = round(period / dt)
    if steps < 1 or abs(steps * dt - period) > 1e-9 * period:
        raise ValueError(
            f"period = {period:g} must be a whole number of steps dt = {dt:g} "
            f"(period/dt = {period / dt:.9g}); choose dt = period / n"
        )
    return int(steps)


def strobe_flow(
    rhs: Callable[..., np.ndarray],
    x0: Sequence[float] | np.ndarray,
    params: Sequence[float] | np.ndarray | None = None,
    *,
    period: float,
    steps_per_period: int,
    transient_periods: int,
    record_periods: int,
    t0: float = 0.0,
) -> StrobedOrbit:
    """Integrate a flow with fixed-step RK4 and sample it once per ``period`` (a strobe).

    Parameters
    ----------
    rhs : callable
        ``rhs(t, x, p) -> dx/dt`` (see the module docstring); numba-jitted for speed.
    x0 : array_like
        Initial state at ``t0`` [state units].
    params : array_like, optional
        Parameter vector ``p`` passed to ``rhs``.
    period : float
        Strobe period [time unit of ``rhs``; s for the gear]: the forcing period of a forced
        oscillator, the mesh period or the pinion revolution of the gear.
    steps_per_period : int
        RK4 steps per strobe period (``dt = period / steps_per_period``).
    transient_periods : int
        Periods integrated and discarded first (>= 0).
    record_periods : int
        Periods recorded (>= 1): one strobe each.
    t0 : float
        Initial time [time unit]; the strobe phase is ``t0`` modulo ``period``.

    Returns
    -------
    StrobedOrbit
    """
    period = positive_float("period", period)
    steps = positive_int("steps_per_period", steps_per_period)
    transient = positive_int("transient_periods", transient_periods, lo=0)
    record = positive_int("record_periods", record_periods)
    x = as_state_array("x0", x0)
    p = as_parameter_array(params)
    dt = period / steps
    kernel, (rhs,) = kernel_for(_flow_strobes_nb, rhs)
    t_start = float(t0)
    if transient:
        _, _, _, x, done = kernel(rhs, x, p, t_start, dt, steps, transient)
        if done < transient:
            raise ValueError(f"the trajectory diverged during the transient (period {done + 1})")
        t_start += transient * steps * dt
    strobes, lowest, highest, x_end, done = kernel(rhs, x, p, t_start, dt, steps, record)
    if done < record:
        raise ValueError(f"the trajectory diverged after {done} recorded periods")
    return StrobedOrbit(
        strobes=np.asarray(strobes),
        lowest=np.asarray(lowest),
        highest=np.asarray(highest),
        final_state=np.asarray(x_end),
        final_time=t_start + record * steps * dt,
        period=period,
    )


def iterate_map(
    fmap: Callable[..., np.ndarray],
    x0: Sequence[float] | np.ndarray | float,
    params: Sequence[float] | np.ndarray | float | None = None,
    *,
    transient: int,
    record: int,
) -> StrobedOrbit:
    """Iterate a map; every iterate is a strobe sample.

    Parameters
    ----------
    fmap : callable
        ``f(x, p) -> x_next`` (see the module docstring).
    x0 : array_like
        Initial state [state units].
    params : array_like, optional
        Parameter vector ``p``.
    transient : int
        Iterations discarded first (>= 0).
    record : int
        Iterations recorded (>= 1).

    Returns
    -------
    StrobedOrbit
        With ``period = 1`` and times counted in iterations.
    """
    transient = positive_int("transient", transient, lo=0)
    record = positive_int("record", record)
    x = as_state_array("x0", x0)
    p = as_parameter_array(params)
    kernel, (fmap,) = kernel_for(_map_orbit_nb, fmap)
    if transient:
        orbit, done = kernel(fmap, x, p, transient)
        if done < transient:
            raise ValueError(f"the orbit diverged during the transient (iteration {done + 1})")
        x = np.ascontiguousarray(orbit[-1])
    orbit, done = kernel(fmap, x, p, record)
    if done < record:
        raise ValueError(f"the orbit diverged after {done} recorded iterations")
    orbit = np.asarray(orbit)
    return StrobedOrbit(
        strobes=orbit,
        lowest=orbit.min(axis=0),
        highest=orbit.max(axis=0),
        final_state=orbit[-1].copy(),
        final_time=float(transient + record),
        period=1.0,
    )
