"""Compiled kernels of the reduced model: fixed-step RK4 with exact strobes, and its tangent.

Everything that does not depend on the state is precomputed by
:meth:`~gearfault.simulator.dynamics.model.DynamicModel.stage_table`: with the fixed step
h = T_m / N and a stiffness periodic over one pinion revolution (S = z₁ N steps), the normal
stiffness, the mesh damping coefficient and e(t), ė(t) at every RK4 stage time repeat every
revolution, so the kernel reads row 2·phase + {0, 1, 2} of a (2S + 1, 4) table.  The inner loop
makes no calls and no allocations; the state lives in scalars.

State layout (10): y₁, z₁, y₂, z₂, x, then the five velocities (SI: m, m/s).
The *phase* is the step index within the revolution, 0 … S − 1 (phase 0: pinion angle 0).

Return codes (``status``): :data:`COMPLETED`, :data:`STEADY` (transient stopped early: the
revolution strobe repeats with some period ≤ ``steady_max_period`` revolutions), and
:data:`DIVERGED` (a displacement left ±``limit`` or a value stopped being finite; checked at
every mesh strobe and at the end).

Public wrappers: :func:`advance` (a state and phase by N mesh periods, returning the end
state and the mesh strobes) and :func:`advance_tangent` (the same with tangent vectors of the
discrete RK4 map, Gram–Schmidt renormalised every mesh period, for Lyapunov exponents).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit
from numpy.typing import NDArray

__all__ = [
    "COMPLETED",
    "DIVERGED",
    "N_PARAMS",
    "STEADY",
    "AdvanceResult",
    "KernelSystem",
    "TangentResult",
    "advance",
    "advance_tangent",
    "integrate_kernel",
    "tangent_kernel",
]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

# layout of the parameter vector built by DynamicModel.kernel_parameters
P_COS = 0  # cos β_b
P_SIN = 1  # s sin β_b
P_BACKLASH = 2  # b [m]
P_W = 3  # k/m for y1, z1, y2, z2 [1/s²] (4 entries)
P_G = 7  # c/m for y1, z1, y2, z2 [1/s] (4 entries)
P_PM = 11  # p_i / m_i for the five coordinates [1/kg] (5 entries)
P_A0 = 16  # T1 / (r_b1 m_e) [m/s²]
P_H = 17  # step h [s]
N_PARAMS = 18

COMPLETED = 0
STEADY = 1
DIVERGED = -1


@njit(cache=True, inline="always", fastmath={"contract"})
def _acc(y1, z1, y2, z2, x, vy1, vz1, vy2, vz2, vx, kn, cm, e, ed, prm):
    """Accelerations of the five coordinates at one stage (prm: parameter tuple)."""
    c = prm[0]
    s = prm[1]
    b = prm[2]
    d = c * (y1 - y2 + x) + s * (z1 - z2) - e
    dd = c * (vy1 - vy2 + vx) + s * (vz1 - vz2) - ed
    if d > b:
        fd = d - b
    elif d < -b:
        fd = d + b
    else:
        fd = 0.0
    f = kn * fd + cm * dd
    a1 = -(prm[3] * y1 + prm[7] * vy1 + prm[11] * f)
    a2 = -(prm[4] * z1 + prm[8] * vz1 + prm[12] * f)
    a3 = -(prm[5] * y2 + prm[9] * vy2 + prm[13] * f)
    a4 = -(prm[6] * z2 + prm[10] * vz2 + prm[14] * f)
    a5 = prm[16] - prm[15] * f
    return a1, a2, a3, a4, a5


@njit(cache=True)
def _param_tuple(P):
    return (
        P[0],
        P[1],
        P[2],
        P[3],
        P[4],
        P[5],
        P[6],
        P[7],
        P[8],
        P[9],
        P[10],
        P[11],
        P[12],
        P[13],
        P[14],
        P[15],
        P[16],
        P[17],
    )


@njit(cache=True, fastmath={"contract"})
def integrate_kernel(
    u,
    phase,
    step,
    n_steps,
    P,
    tab,
    N,
    S,
    keep_every,
    limit,
    series_step,
    series_u,
    mesh_step,
    mesh_u,
    rev_step,
    rev_u,
    steady_tol,
    steady_max_period,
    steady_confirm,
):
    """Advance ``u`` (10,) in place by ``n_steps`` RK4 steps from ``phase``/``step``.

    Records (before each step, so the record covers [t₀, t_end)): every ``keep_every``-th
    state into ``series_*`` (0 disables), every mesh-period instant into ``mesh_*`` and every
    revolution instant into ``rev_*`` (absolute step indices and states).  With
    ``steady_tol > 0`` the run stops at a revolution instant once the revolution strobe has
    matched the one p ≤ ``steady_max_period`` revolutions earlier (max-norm, relative to the
    displacement and velocity norms) ``steady_confirm`` times in a row.

    Parameters
    ----------
    u : ndarray, shape (10,)
        State [m, m/s]; overwritten with the end state.
    phase, step : int
        Start step index within the revolution and absolute step index.
    n_steps : int
        RK4 steps to take.
    P, tab : ndarray
        :attr:`KernelSystem.params` [SI, per entry] and :attr:`KernelSystem.table`.
    N, S : int
        RK4 steps per mesh period and per revolution.
    keep_every : int
        Series stride [steps] (0 disables).
    limit : float
        Runaway displacement bound [m].
    series_step, series_u, mesh_step, mesh_u, rev_step, rev_u : ndarray
        Record buffers: absolute step indices and states [m, m/s].
    steady_tol : float
        Relative tolerance of the early stop [dimensionless] (0 disables).
    steady_max_period, steady_confirm : int
        Longest revolution period compared [revolutions] and matches needed in a row.

    Returns (status, phase, step, n_series, n_mesh, n_rev).
    """
    prm = _param_tuple(P)
    h = prm[17]
    h2 = 0.5 * h
    h6 = h / 6.0
    y1 = u[0]
    z1 = u[1]
    y2 = u[2]
    z2 = u[3]
    x = u[4]
    vy1 = u[5]
    vz1 = u[6]
    vy2 = u[7]
    vz2 = u[8]
    vx = u[9]
    n_series = 0
    n_mesh = 0
    n_rev = 0
    mc = phase % N
    kc = 0
    streak = 0
    streak_period = 0
    status = COMPLETED
    cap_series = series_u.shape[0]
    cap_mesh = mesh_u.shape[0]
    cap_rev = rev_u.shape[0]
    inf = math.inf
    for _ in range(n_steps):
        if mc == 0:
            if not (
                abs(y1) <= limit
                and abs(z1) <= limit
                and abs(y2) <= limit
                and abs(z2) <= limit
                and abs(x) <= limit
                and abs(vy1) < inf
                and abs(vz1) < inf
                and abs(vy2) < inf
                and abs(vz2) < inf
                and abs(vx) < inf
            ):
                status = DIVERGED
                break
            if n_mesh < cap_mesh:
                mesh_step[n_mesh] = step
                mesh_u[n_mesh, 0] = y1
                mesh_u[n_mesh, 1] = z1
                mesh_u[n_mesh, 2] = y2
                mesh_u[n_mesh, 3] = z2
                mesh_u[n_mesh, 4] = x
                mesh_u[n_mesh, 5] = vy1
                mesh_u[n_mesh, 6] = vz1
                mesh_u[n_mesh, 7] = vy2
                mesh_u[n_mesh, 8] = vz2
                mesh_u[n_mesh, 9] = vx
                n_mesh += 1
            if phase == 0 and n_rev < cap_rev:
                rev_step[n_rev] = step
                rev_u[n_rev, 0] = y1
                rev_u[n_rev, 1] = z1
                rev_u[n_rev, 2] = y2
                rev_u[n_rev, 3] = z2
                rev_u[n_rev, 4] = x
                rev_u[n_rev, 5] = vy1
                rev_u[n_rev, 6] = vz1
                rev_u[n_rev, 7] = vy2
                rev_u[n_rev, 8] = vz2
                rev_u[n_rev, 9] = vx
                n_rev += 1
                if steady_tol > 0.0 and n_rev > 1:
                    cur = n_rev - 1
                    qn = max(abs(y1), abs(z1), abs(y2), abs(z2), abs(x))
                    vn = max(abs(vy1), abs(vz1), abs(vy2), abs(vz2), abs(vx))
                    found = 0
                    top = min(steady_max_period, cur)
                    for per in range(1, top + 1):
                        old = cur - per
                        dq = 0.0
                        dv = 0.0
                        for i in range(5):
                            dq = max(dq, abs(rev_u[cur, i] - rev_u[old, i]))
                            dv = max(dv, abs(rev_u[cur, 5 + i] - rev_u[old, 5 + i]))
                        if dq <= steady_tol * qn + 1e-300 and dv <= steady_tol * vn + 1e-300:
                            found = per
                            break
                    if found > 0:
                        if found == streak_period:
                            streak += 1
                        else:
                            streak_period = found
                            streak = 1
                        if streak >= steady_confirm:
                            status = STEADY
                            break
                    else:
                        streak = 0
                        streak_period = 0
        if keep_every > 0:
            if kc == 0 and n_series < cap_series:
                series_step[n_series] = step
                series_u[n_series, 0] = y1
                series_u[n_series, 1] = z1
                series_u[n_series, 2] = y2
                series_u[n_series, 3] = z2
                series_u[n_series, 4] = x
                series_u[n_series, 5] = vy1
                series_u[n_series, 6] = vz1
                series_u[n_series, 7] = vy2
                series_u[n_series, 8] = vz2
                series_u[n_series, 9] = vx
                n_series += 1
            kc += 1
            if kc == keep_every:
                kc = 0
        j = 2 * phase
        k0 = tab[j, 0]
        c0 = tab[j, 1]
        e0 = tab[j, 2]
        d0 = tab[j, 3]
        k1 = tab[j + 1, 0]
        c1 = tab[j + 1, 1]
        e1 = tab[j + 1, 2]
        d1 = tab[j + 1, 3]
        k2 = tab[j + 2, 0]
        c2 = tab[j + 2, 1]
        e2 = tab[j + 2, 2]
        d2 = tab[j + 2, 3]
        # stage 1
        a1, a2, a3, a4, a5 = _acc(y1, z1, y2, z2, x, vy1, vz1, vy2, vz2, vx, k0, c0, e0, d0, prm)
        # stage 2
        qy1 = y1 + h2 * vy1
        qz1 = z1 + h2 * vz1
        qy2 = y2 + h2 * vy2
        qz2 = z2 + h2 * vz2
        qx = x + h2 * vx
        wy1 = vy1 + h2 * a1
        wz1 = vz1 + h2 * a2
        wy2 = vy2 + h2 * a3
        wz2 = vz2 + h2 * a4
        wx = vx + h2 * a5
        b1, b2, b3, b4, b5 = _acc(
            qy1, qz1, qy2, qz2, qx, wy1, wz1, wy2, wz2, wx, k1, c1, e1, d1, prm
        )
        sy1 = vy1 + 2.0 * wy1
        sz1 = vz1 + 2.0 * wz1
        sy2 = vy2 + 2.0 * wy2
        sz2 = vz2 + 2.0 * wz2
        sx = vx + 2.0 * wx
        ty1 = a1 + 2.0 * b1
        tz1 = a2 + 2.0 * b2
        ty2 = a3 + 2.0 * b3
        tz2 = a4 + 2.0 * b4
        tx = a5 + 2.0 * b5
        # stage 3
        qy1 = y1 + h2 * wy1
        qz1 = z1 + h2 * wz1
        qy2 = y2 + h2 * wy2
        qz2 = z2 + h2 * wz2
        qx = x + h2 * wx
        wy1 = vy1 + h2 * b1
        wz1 = vz1 + h2 * b2
        wy2 = vy2 + h2 * b3
        wz2 = vz2 + h2 * b4
        wx = vx + h2 * b5
        b1, b2, b3, b4, b5 = _acc(
            qy1, qz1, qy2, qz2, qx, wy1, wz1, wy2, wz2, wx, k1, c1, e1, d1, prm
        )
        sy1 += 2.0 * wy1
        sz1 += 2.0 * wz1
        sy2 += 2.0 * wy2
        sz2 += 2.0 * wz2
        sx += 2.0 * wx
        ty1 += 2.0 * b1
        tz1 += 2.0 * b2
        ty2 += 2.0 * b3
        tz2 += 2.0 * b4
        tx += 2.0 * b5
        # stage 4
        qy1 = y1 + h * wy1
        qz1 = z1 + h * wz1
        qy2 = y2 + h * wy2
        qz2 = z2 + h * wz2
        qx = x + h * wx
        wy1 = vy1 + h * b1
        wz1 = vz1 + h * b2
        wy2 = vy2 + h * b3
        wz2 = vz2 + h * b4
        wx = vx + h * b5
        b1, b2, b3, b4, b5 = _acc(
            qy1, qz1, qy2, qz2, qx, wy1, wz1, wy2, wz2, wx, k2, c2, e2, d2, prm
        )
        y1 += h6 * (sy1 + wy1)
        z1 += h6 * (sz1 + wz1)
        y2 += h6 * (sy2 + wy2)
        z2 += h6 * (sz2 + wz2)
        x += h6 * (sx + wx)
        vy1 += h6 * (ty1 + b1)
        vz1 += h6 * (tz1 + b2)
        vy2 += h6 * (ty2 + b3)
        vz2 += h6 * (tz2 + b4)
        vx += h6 * (tx + b5)
        phase += 1
        step += 1
        if phase == S:
            phase = 0
        mc += 1
        if mc == N:
            mc = 0
    if status == COMPLETED and not (
        abs(y1) <= limit
        and abs(z1) <= limit
        and abs(y2) <= limit
        and abs(z2) <= limit
        and abs(x) <= limit
        and abs(vy1) < inf
        and abs(vz1) < inf
        and abs(vy2) < inf
        and abs(vz2) < inf
        and abs(vx) < inf
    ):
        status = DIVERGED
    u[0] = y1
    u[1] = z1
    u[2] = y2
    u[3] = z2
    u[4] = x
    u[5] = vy1
    u[6] = vz1
    u[7] = vy2
    u[8] = vz2
    u[9] = vx
    return status, phase, step, n_series, n_mesh, n_rev


# ---------------------------------------------------------------------------------------------
# tangent-linear (variational) kernel
# ---------------------------------------------------------------------------------------------
@njit(cache=True)
def _stage_eval(y, kn, cm, e, ed, prm, W, A):
    """Accelerations at state ``y`` (10,) into y's derivative, and the tangent derivatives.

    ``W`` (m, 10) holds tangent vectors at this stage; ``A`` (m, 10) receives their time
    derivatives under the Jacobian at ``y``.  Returns the 10-component derivative of ``y``.
    """
    a1, a2, a3, a4, a5 = _acc(
        y[0], y[1], y[2], y[3], y[4], y[5], y[6], y[7], y[8], y[9], kn, cm, e, ed, prm
    )
    c = prm[0]
    s = prm[1]
    b = prm[2]
    d = c * (y[0] - y[2] + y[4]) + s * (y[1] - y[3]) - e
    g = kn if (d > b or d < -b) else 0.0
    for r in range(W.shape[0]):
        dd = c * (W[r, 0] - W[r, 2] + W[r, 4]) + s * (W[r, 1] - W[r, 3])
        dv = c * (W[r, 5] - W[r, 7] + W[r, 9]) + s * (W[r, 6] - W[r, 8])
        df = g * dd + cm * dv
        for i in range(5):
            A[r, i] = W[r, 5 + i]
        A[r, 5] = -(prm[3] * W[r, 0] + prm[7] * W[r, 5] + prm[11] * df)
        A[r, 6] = -(prm[4] * W[r, 1] + prm[8] * W[r, 6] + prm[12] * df)
        A[r, 7] = -(prm[5] * W[r, 2] + prm[9] * W[r, 7] + prm[13] * df)
        A[r, 8] = -(prm[6] * W[r, 3] + prm[10] * W[r, 8] + prm[14] * df)
        A[r, 9] = -prm[15] * df
    return a1, a2, a3, a4, a5


@njit(cache=True)
def tangent_kernel(
    u,
    phase,
    step,
    n_mesh_periods,
    P,
    tab,
    N,
    S,
    limit,
    T,
    log_growth,
    mesh_step,
    mesh_u,
):
    """Advance ``u`` and the tangent vectors ``T`` (m, 10) of the discrete RK4 map.

    The tangent stages use the Jacobian at each stage point of the base trajectory (exact
    derivative of the RK4 map away from the dead-zone kink, where f' is taken as 0 inside
    |δ| ≤ b).  After every mesh period the tangent vectors are orthonormalised (modified
    Gram–Schmidt) and the logarithms of the stretch factors are added to ``log_growth`` (m,).
    Mesh strobes are recorded (at the start of each mesh period) when ``mesh_u`` has room.

    Parameters
    ----------
    u : ndarray, shape (10,)
        State [m, m/s]; overwritten with the end state.
    phase, step : int
        Start step index within the revolution and absolute step index.
    n_mesh_periods : int
        Mesh periods to advance.
    P, tab, N, S, limit
        As in :func:`integrate_kernel` (``limit`` [m]).
    T : ndarray, shape (m, 10)
        Tangent vectors (orthonormal); overwritten.
    log_growth : ndarray, shape (m,)
        Accumulated log stretch factors [dimensionless]; added to in place.
    mesh_step, mesh_u : ndarray
        Record buffers: absolute step indices and states [m, m/s].

    Returns (status, phase, step, n_mesh).
    """
    prm = _param_tuple(P)
    h = prm[17]
    m = T.shape[0]
    y = u.copy()
    ys = np.empty(10)
    K1 = np.empty((m, 10))
    K2 = np.empty((m, 10))
    K3 = np.empty((m, 10))
    K4 = np.empty((m, 10))
    Ts = np.empty((m, 10))
    status = COMPLETED
    n_mesh = 0
    cap = mesh_u.shape[0]
    mc = phase % N
    n_steps = n_mesh_periods * N
    inf = math.inf
    for _ in range(n_steps):
        if mc == 0:
            ok = True
            for i in range(5):
                if not (abs(y[i]) <= limit and abs(y[5 + i]) < inf):
                    ok = False
            if not ok:
                status = DIVERGED
                break
            if n_mesh < cap:
                mesh_step[n_mesh] = step
                for i in range(10):
                    mesh_u[n_mesh, i] = y[i]
                n_mesh += 1
        j = 2 * phase
        # stage 1
        a = _stage_eval(y, tab[j, 0], tab[j, 1], tab[j, 2], tab[j, 3], prm, T, K1)
        f1 = (y[5], y[6], y[7], y[8], y[9], a[0], a[1], a[2], a[3], a[4])
        for i in range(10):
            ys[i] = y[i] + 0.5 * h * f1[i]
        for r in range(m):
            for i in range(10):
                Ts[r, i] = T[r, i] + 0.5 * h * K1[r, i]
        a = _stage_eval(ys, tab[j + 1, 0], tab[j + 1, 1], tab[j + 1, 2], tab[j + 1, 3], prm, Ts, K2)
        f2 = (ys[5], ys[6], ys[7], ys[8], ys[9], a[0], a[1], a[2], a[3], a[4])
        for i in range(10):
            ys[i] = y[i] + 0.5 * h * f2[i]
        for r in range(m):
            for i in range(10):
                Ts[r, i] = T[r, i] + 0.5 * h * K2[r, i]
        a = _stage_eval(ys, tab[j + 1, 0], tab[j + 1, 1], tab[j + 1, 2], tab[j + 1, 3], prm, Ts, K3)
        f3 = (ys[5], ys[6], ys[7], ys[8], ys[9], a[0], a[1], a[2], a[3], a[4])
        for i in range(10):
            ys[i] = y[i] + h * f3[i]
        for r in range(m):
            for i in range(10):
                Ts[r, i] = T[r, i] + h * K3[r, i]
        a = _stage_eval(ys, tab[j + 2, 0], tab[j + 2, 1], tab[j + 2, 2], tab[j + 2, 3], prm, Ts, K4)
        f4 = (ys[5], ys[6], ys[7], ys[8], ys[9], a[0], a[1], a[2], a[3], a[4])
        for i in range(10):
            y[i] += h / 6.0 * (f1[i] + 2.0 * f2[i] + 2.0 * f3[i] + f4[i])
        for r in range(m):
            for i in range(10):
                T[r, i] += h / 6.0 * (K1[r, i] + 2.0 * K2[r, i] + 2.0 * K3[r, i] + K4[r, i])
        phase += 1
        step += 1
        if phase == S:
            phase = 0
        mc += 1
        if mc == N:
            mc = 0
            # modified Gram–Schmidt, accumulating log stretch factors
            for r in range(m):
                for q in range(r):
                    dot = 0.0
                    for i in range(10):
                        dot += T[r, i] * T[q, i]
                    for i in range(10):
                        T[r, i] -= dot * T[q, i]
                nrm = 0.0
                for i in range(10):
                    nrm += T[r, i] * T[r, i]
                nrm = math.sqrt(nrm)
                if not (nrm > 0.0 and nrm < inf):
                    status = DIVERGED
                    break
                log_growth[r] += math.log(nrm)
                for i in range(10):
                    T[r, i] /= nrm
            if status == DIVERGED:
                break
    for i in range(10):
        u[i] = y[i]
    return status, phase, step, n_mesh


# ---------------------------------------------------------------------------------------------
# Python-level wrappers
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class KernelSystem:
    """Everything the compiled kernels need for one model and one step size.

    Build with :func:`gearfault.simulator.dynamics.simulate.kernel_system`.

    Attributes
    ----------
    params : ndarray, shape (N_PARAMS,)
        Constant coefficients (layout ``P_*`` of this module) [SI, per entry].
    table : ndarray, shape (2 S + 1, 4)
        k_n [N/m], c_m [N·s/m], e [m], ė [m/s] on the half-step grid over one revolution.
    steps_per_mesh_period : int
        N.
    steps_per_revolution : int
        S = z₁ N.
    step : float
        h = T_m / N [s].
    limit : float
        Runaway displacement bound [m].
    """

    params: FloatArray
    table: FloatArray
    steps_per_mesh_period: int
    steps_per_revolution: int
    step: float
    limit: float


@dataclass(frozen=True, eq=False)
class AdvanceResult:
    """Result of :func:`advance`.

    Attributes
    ----------
    state : ndarray, shape (10,)
        End state [m, m/s].
    phase : int
        End phase (step index within the revolution).
    step : int
        End absolute step index (time = step · h).
    strobe_steps : ndarray of int64, shape (n,)
        Absolute step index of each mesh strobe (the start of each mesh period).
    strobes : ndarray, shape (n, 10)
        States at the mesh strobes [m, m/s].
    status : int
        :data:`COMPLETED` or :data:`DIVERGED`.
    """

    state: FloatArray
    phase: int
    step: int
    strobe_steps: IntArray
    strobes: FloatArray
    status: int


@dataclass(frozen=True, eq=False)
class TangentResult:
    """Result of :func:`advance_tangent`.

    Attributes
    ----------
    state : ndarray, shape (10,)
        End state [m, m/s].
    phase, step : int
        End phase and absolute step index.
    tangents : ndarray, shape (m, 10)
        Orthonormal tangent vectors at the end.
    log_growth : ndarray, shape (m,)
        Sum of log stretch factors over the run (divide by the elapsed time for exponents
        [1/s]).
    strobes : ndarray, shape (n, 10)
        Mesh-strobe states of the base trajectory [m, m/s].
    status : int
        :data:`COMPLETED` or :data:`DIVERGED`.
    """

    state: FloatArray
    phase: int
    step: int
    tangents: FloatArray
    log_growth: FloatArray
    strobes: FloatArray
    status: int


def _check_state(state: FloatArray) -> FloatArray:
    u = np.array(state, dtype=np.float64).reshape(-1)
    if u.size != 10 or not np.all(np.isfinite(u)):
        raise ValueError(f"state must be 10 finite numbers [m, m/s], got {np.asarray(state)!r}")
    return u


def _check_phase(system: KernelSystem, phase: int) -> int:
    if isinstance(phase, bool) or not isinstance(phase, int | np.integer):
        raise ValueError(f"phase must be a whole number of steps, got {phase!r}")
    if not 0 <= int(phase) < system.steps_per_revolution:
        raise ValueError(
            f"phase = {phase} is out of range; allowed [0, {system.steps_per_revolution - 1}]"
        )
    return int(phase)


def advance(
    system: KernelSystem,
    state: FloatArray,
    phase: int = 0,
    n_mesh_periods: int = 1,
    step: int = 0,
    store_strobes: bool = True,
) -> AdvanceResult:
    """Advance ``state`` from ``phase`` by ``n_mesh_periods`` mesh periods (fast RK4).

    Parameters
    ----------
    system : KernelSystem
        The compiled model's arrays.
    state : ndarray, shape (10,)
        Start state [m, m/s].
    phase : int
        Start step index within the revolution, 0 … S − 1.
    n_mesh_periods : int
        Mesh periods to advance (≥ 0).
    step : int
        Absolute step index of the start (only labels the strobe times).
    store_strobes : bool
        Record the state at the start of every mesh period.
    """
    u = _check_state(state)
    ph = _check_phase(system, phase)
    if n_mesh_periods < 0:
        raise ValueError(f"n_mesh_periods = {n_mesh_periods} must be ≥ 0")
    n = int(n_mesh_periods)
    n_strobe = n if store_strobes else 0
    mesh_step = np.zeros(n_strobe, dtype=np.int64)
    mesh_u = np.zeros((n_strobe, 10))
    empty_i = np.zeros(0, dtype=np.int64)
    empty_u = np.zeros((0, 10))
    status, ph_end, st_end, _, n_m, _ = integrate_kernel(
        u,
        ph,
        int(step),
        n * system.steps_per_mesh_period,
        system.params,
        system.table,
        system.steps_per_mesh_period,
        system.steps_per_revolution,
        0,
        system.limit,
        empty_i,
        empty_u,
        mesh_step,
        mesh_u,
        empty_i,
        empty_u,
        0.0,
        1,
        1,
    )
    return AdvanceResult(u, int(ph_end), int(st_end), mesh_step[:n_m], mesh_u[:n_m], int(status))


def advance_tangent(
    system: KernelSystem,
    state: FloatArray,
    tangents: FloatArray,
    phase: int = 0,
    n_mesh_periods: int = 1,
    step: int = 0,
    store_strobes: bool = False,
) -> TangentResult:
    """Advance ``state`` and tangent vectors ``tangents`` (m, 10) by ``n_mesh_periods``.

    The tangent vectors are orthonormalised every mesh period; ``log_growth / elapsed time``
    estimates the m largest Lyapunov exponents [1/s] (Benettin's method).

    Parameters
    ----------
    system : KernelSystem
        The compiled model's arrays.
    state : ndarray, shape (10,)
        Start state [m, m/s].
    tangents : ndarray, shape (m, 10) or (10,)
        Linearly independent initial tangent vectors (orthonormalised first).
    phase, n_mesh_periods, step, store_strobes
        As in :func:`advance`.
    """
    u = _check_state(state)
    ph = _check_phase(system, phase)
    w = np.array(tangents, dtype=np.float64)
    if w.ndim == 1:
        w = w.reshape(1, -1)
    if w.ndim != 2 or w.shape[1] != 10 or not np.all(np.isfinite(w)):
        raise ValueError(f"tangents must be finite with shape (m, 10), got shape {w.shape}")
    if n_mesh_periods < 0:
        raise ValueError(f"n_mesh_periods = {n_mesh_periods} must be ≥ 0")
    if w.shape[0] > 10:
        raise ValueError(f"tangents: at most 10 vectors in a 10-D state, got {w.shape[0]}")
    q, r = np.linalg.qr(w.T)
    if np.any(np.abs(np.diag(r)) <= 1e-300):
        raise ValueError("tangents must be linearly independent")
    w = np.ascontiguousarray((q * np.sign(np.diag(r))).T)
    logs = np.zeros(w.shape[0])
    n = int(n_mesh_periods)
    n_strobe = n if store_strobes else 0
    mesh_step = np.zeros(n_strobe, dtype=np.int64)
    mesh_u = np.zeros((n_strobe, 10))
    status, ph_end, st_end, n_m = tangent_kernel(
        u,
        ph,
        int(step),
        n,
        system.params,
        system.table,
        system.steps_per_mesh_period,
        system.steps_per_revolution,
        system.limit,
        w,
        logs,
        mesh_step,
        mesh_u,
    )
    return TangentResult(u, int(ph_end), int(st_end), w, logs, mesh_u[:n_m], int(status))
