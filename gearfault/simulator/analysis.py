"""Motion state of one gear run: strobes, period at both strobes, Lyapunov exponent, 0–1 test.

:func:`analyse_run` integrates the pair with the compiled fixed-step RK4 kernel
(:mod:`gearfault.simulator.dynamics.kernels`), discards the transient, keeps the mesh-strobe
and revolution-strobe states (and optionally a down-sampled series), and classifies the motion
with its evidence:

* **period at the mesh strobe** (one sample per mesh period, k ≤ ``max_period``) **and at the
  revolution strobe** (one sample per pinion revolution).  A steady run with one cracked tooth
  repeats after z₁ mesh periods: it is period-21 at the mesh strobe and period-1 at the
  revolution strobe (z₁ = 21) — both are reported;
* **largest Lyapunov exponent** [1/s] from the tangent (variational) map of the same
  discrete RK4 step: one tangent vector, renormalised every mesh period, whose log growth per
  mesh period goes to :func:`~gearfault.simulator.lyapunov.lyapunov_from_growth` (block
  standard error).  The tangent is advanced by a scalar single-vector kernel of this module
  (``_tangent_growth_kernel``), the same map as the dynamics area's generic
  ``kernels.tangent_kernel`` (equal to round-off, tested) at about a third of its cost;
* **0–1 test K** of the mesh-strobe pinion displacement y₁, as a second opinion.

Decision: periodic if either strobe repeats (the tolerance is ``rel_tol`` of the attractor's
extent per coordinate, measured on the whole trajectory, not on the strobes); otherwise chaotic
when the exponent is clearly positive, quasi-periodic when it is not
(:func:`~gearfault.simulator.motion.classify_motion`).  An exponent above the chaos threshold
but within 3 standard errors over the record is undecided: the same tangent run is continued
to 4 and 16 records (``lyapunov_extension``) and the longer estimate decides.

The strobes are bit-identical to those of :func:`~gearfault.simulator.dynamics.simulate` with
the same options and initial state (same kernel, same step sequence).  A blow-up raises
:class:`~gearfault.simulator.dynamics.SimulationDiverged`.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

from gearfault import assumptions as A
from gearfault.params import Crack, GearPair, IntegrationOptions, MeshOptions, Operating, Scenario
from gearfault.simulator.dynamics import kernels as K
from gearfault.simulator.dynamics.kernels import COMPLETED, DIVERGED, _acc, _param_tuple
from gearfault.simulator.dynamics.model import N_STATE, DynamicModel, build_model
from gearfault.simulator.dynamics.simulate import (
    SimulationDiverged,
    _diverged,
    _parameters,
    _repeat_period,
    kernel_system,
    runaway_limit,
    stiffness_for,
)
from gearfault.simulator.lyapunov import LyapunovEstimate, lyapunov_from_growth
from gearfault.simulator.mesh.table import StiffnessTable
from gearfault.simulator.motion import (
    DEFAULT_LYAPUNOV_THRESHOLD,
    DEFAULT_MAX_PERIOD,
    DEFAULT_N_SIGMA,
    DEFAULT_REL_TOL,
    MotionState,
    PeriodResult,
    classify_motion,
    detect_period,
    exponent_undecided,
)

__all__ = [
    "DEFAULT_ALIGNMENT_REVOLUTIONS",
    "ZERO_ONE_MIN_STROBES",
    "RunAnalysis",
    "analyse_run",
    "analysis_scale",
]

FloatArray = NDArray[np.float64]

DEFAULT_ALIGNMENT_REVOLUTIONS = 4
"""Revolutions the tangent vector runs before its growth is averaged (it must first align with
the most unstable direction; 4 revolutions = 84 mesh periods ≈ 24 ms at 10 000 r/min, many
times the inverse gap between the two largest exponents of the damped pair)."""

EXTENSION_STEP = 4
"""Factor by which an undecided exponent's average is lengthened at each step (it halves the
standard error)."""

EXTENSIONS = A.LYAPUNOV_EXTENSIONS
"""Allowed ``lyapunov_extension`` values [records]: no extension, or one to four steps."""

SCALE_SAMPLES_PER_MESH_PERIOD = 32
"""Samples per mesh period used to measure the attractor's extent (the period tolerance's
scale) when no series is stored."""

N_BLOCKS = 10

ZERO_ONE_MIN_STROBES = 100
"""Mesh strobes the 0–1 test needs before it is used (its n_cut = N/10 lags must be ≥ 10)."""


@dataclass(frozen=True, eq=False)
class RunAnalysis:
    """Motion state of one run and its evidence, plus the strobe states.

    Attributes
    ----------
    state : {"periodic", "quasi-periodic", "chaotic"}
        The motion state.
    detail : str
        ``"period-k"`` (k in mesh periods) when periodic, else the state.
    mesh_period : int or None
        Period in mesh strobes (mesh periods) when periodic; from the mesh strobe when it repeats
        within ``max_period``, else z₁ × the revolution period.
    revolution_period : int or None
        Period in revolution strobes (pinion revolutions) when periodic; detected at the
        revolution strobe, or derived from the mesh period (lcm(k, z₁)/z₁) when the revolution
        record is too short to show it.
    lyapunov : float
        Largest Lyapunov exponent [1/s] (``nan`` when not computed).
    lyapunov_std : float
        Its standard error over 10 blocks [1/s] (``nan`` when not computed).
    lyapunov_per_mesh_period : float
        ``lyapunov`` × mesh period [dimensionless] (growth per mesh period).
    k01 : float
        0–1 test K of the mesh-strobe y₁ [dimensionless] (``nan`` with fewer than 100 strobes).
    decided_by : {"period", "lyapunov", "zero-one"}
        The evidence that fixed the state.
    agreement : bool or None
        Whether the other evidence agrees with the state.
    evidence : tuple of str
        One human-readable line per piece of evidence.
    mesh_residual, revolution_residual : float
        Relative return distance at the detected period (or the smallest over all lags when
        none) at the mesh and at the revolution strobe [dimensionless; tolerance ``rel_tol``].
    mesh_strobe_time : ndarray, shape (n_mesh,)
        Instants of the mesh strobes [s].
    mesh_strobe_state : ndarray, shape (n_mesh, 10)
        States at the mesh strobes [m, m/s] (layout of ``STATE_NAMES``).
    revolution_strobe_time : ndarray, shape (n_rev,)
        Instants of the revolution strobes [s].
    revolution_strobe_state : ndarray, shape (n_rev, 10)
        States at the revolution strobes [m, m/s].
    series_time : ndarray, shape (n_series,)
        Instants of the down-sampled series [s] (empty unless ``series_every`` was given).
    series_state : ndarray, shape (n_series, 10)
        Down-sampled states [m, m/s].
    scale : ndarray, shape (10,)
        Peak-to-peak extent of every state coordinate over the recorded span [m, m/s] (the
        period tolerance's scale).
    final_state : ndarray, shape (10,)
        State at the end of the record [m, m/s] (at a revolution instant: start a continuation
        from here).
    final_time : float
        Time of ``final_state`` [s].
    mesh_frequency : float
        f_m [Hz].
    pinion_teeth : int
        z₁ (mesh strobes per revolution strobe).
    transient_revolutions_run : int
        Revolutions of transient actually integrated (fewer than asked with the early stop).
    steady_state_reached : bool
        True when the early stop ended the transient.
    parameters_json : str
        The run's parameters (pair, operating point, crack, options, stiffness digest) as JSON.
    mesh_motion : MotionState
        The full classification at the mesh strobe (period test, exponent, 0–1 test).
    revolution_detection : PeriodResult
        The full period test at the revolution strobe.
    lyapunov_estimate : LyapunovEstimate or None
        The exponent with its block values.
    """

    state: str
    detail: str
    mesh_period: int | None
    revolution_period: int | None
    lyapunov: float
    lyapunov_std: float
    lyapunov_per_mesh_period: float
    k01: float
    decided_by: str
    agreement: bool | None
    evidence: tuple[str, ...]
    mesh_residual: float
    revolution_residual: float
    mesh_strobe_time: FloatArray
    mesh_strobe_state: FloatArray
    revolution_strobe_time: FloatArray
    revolution_strobe_state: FloatArray
    series_time: FloatArray
    series_state: FloatArray
    scale: FloatArray
    final_state: FloatArray
    final_time: float
    mesh_frequency: float
    pinion_teeth: int
    transient_revolutions_run: int
    steady_state_reached: bool
    parameters_json: str = field(repr=False)
    mesh_motion: MotionState = field(repr=False)
    revolution_detection: PeriodResult = field(repr=False)
    lyapunov_estimate: LyapunovEstimate | None = field(repr=False)

    def __post_init__(self) -> None:
        for name in (
            "mesh_strobe_time",
            "mesh_strobe_state",
            "revolution_strobe_time",
            "revolution_strobe_state",
            "series_time",
            "series_state",
            "scale",
            "final_state",
        ):
            arr = np.array(getattr(self, name), dtype=np.float64)
            arr.flags.writeable = False
            object.__setattr__(self, name, arr)

    # -- convenience -------------------------------------------------------------------------
    @property
    def parameters(self) -> dict[str, Any]:
        """The run's parameters (decoded ``parameters_json``)."""
        result: dict[str, Any] = json.loads(self.parameters_json)
        return result

    @property
    def mesh_y1(self) -> FloatArray:
        """Pinion displacement y₁ at the mesh strobes [m]."""
        return self.mesh_strobe_state[:, 0]

    @property
    def revolution_y1(self) -> FloatArray:
        """Pinion displacement y₁ at the revolution strobes [m]."""
        return self.revolution_strobe_state[:, 0]

    @property
    def is_chaotic(self) -> bool:
        """True for the chaotic state."""
        return self.state == "chaotic"

    @property
    def period(self) -> int:
        """Period in mesh periods, 0 when not periodic (the dataset's ``period`` column)."""
        return 0 if self.mesh_period is None else int(self.mesh_period)

    def to_dict(self) -> dict[str, Any]:
        """Scalar fields for a table row (SI units; arrays left out)."""
        return {
            "state": self.state,
            "detail": self.detail,
            "period": self.period,
            "mesh_period": self.period,
            "revolution_period": 0 if self.revolution_period is None else self.revolution_period,
            "lyapunov": self.lyapunov,
            "lyapunov_std": self.lyapunov_std,
            "lyapunov_per_mesh_period": self.lyapunov_per_mesh_period,
            "k01": self.k01,
            "decided_by": self.decided_by,
            "agreement": self.agreement,
            "mesh_residual": self.mesh_residual,
            "revolution_residual": self.revolution_residual,
            "n_mesh_strobes": int(self.mesh_strobe_state.shape[0]),
            "n_revolution_strobes": int(self.revolution_strobe_state.shape[0]),
            "transient_revolutions_run": self.transient_revolutions_run,
            "steady_state_reached": self.steady_state_reached,
            "mesh_frequency": self.mesh_frequency,
        }


@njit(cache=True, inline="always", fastmath={"contract"})
def _tangent_rate(w0, w1, w2, w3, w4, w5, w6, w7, w8, w9, g, cm, prm):
    """Accelerations of one tangent vector under the Jacobian of ``_acc`` (g = k_n or 0)."""
    c = prm[0]
    s = prm[1]
    df = g * (c * (w0 - w2 + w4) + s * (w1 - w3)) + cm * (c * (w5 - w7 + w9) + s * (w6 - w8))
    return (
        -(prm[3] * w0 + prm[7] * w5 + prm[11] * df),
        -(prm[4] * w1 + prm[8] * w6 + prm[12] * df),
        -(prm[5] * w2 + prm[9] * w7 + prm[13] * df),
        -(prm[6] * w3 + prm[10] * w8 + prm[14] * df),
        -prm[15] * df,
    )


@njit(cache=True, inline="always", fastmath={"contract"})
def _contact_gain(y1, z1, y2, z2, x, kn, e, prm):
    """∂(dead-zone force)/∂δ at a stage: k_n in contact (|δ| > b), 0 in the clearance."""
    d = prm[0] * (y1 - y2 + x) + prm[1] * (z1 - z2) - e
    return kn if (d > prm[2] or d < -prm[2]) else 0.0


@njit(cache=True, fastmath={"contract"})
def _tangent_growth_kernel(u, w, phase, n_periods, P, tab, N, S, limit, growth):
    """Advance state ``u`` and ONE tangent vector ``w`` (both (10,), in place) by ``n_periods``
    mesh periods of the RK4 map, renormalising ``w`` every mesh period and storing the log
    stretch of each period in ``growth`` (if it has room).

    The same discrete tangent map as ``kernels.tangent_kernel`` with m = 1 (Jacobian at every
    stage point, f' = 0 inside |δ| ≤ b), written with scalars only.  Returns (status, phase).
    """
    prm = _param_tuple(P)
    h = prm[17]
    h2 = 0.5 * h
    h6 = h / 6.0
    q0, q1, q2, q3, q4 = u[0], u[1], u[2], u[3], u[4]
    v0, v1, v2, v3, v4 = u[5], u[6], u[7], u[8], u[9]
    a0, a1, a2, a3, a4 = w[0], w[1], w[2], w[3], w[4]
    b0, b1, b2, b3, b4 = w[5], w[6], w[7], w[8], w[9]
    status = COMPLETED
    inf = math.inf
    cap = growth.shape[0]
    for period in range(n_periods):
        if not (
            abs(q0) <= limit and abs(q1) <= limit and abs(q2) <= limit and abs(q3) <= limit
            and abs(q4) <= limit and abs(v0) < inf and abs(v1) < inf and abs(v2) < inf
            and abs(v3) < inf and abs(v4) < inf
        ):  # fmt: skip
            status = DIVERGED
            break
        for _ in range(N):
            j = 2 * phase
            k0, c0, e0, d0 = tab[j, 0], tab[j, 1], tab[j, 2], tab[j, 3]
            k1, c1, e1, d1 = tab[j + 1, 0], tab[j + 1, 1], tab[j + 1, 2], tab[j + 1, 3]
            k2, c2, e2, d2 = tab[j + 2, 0], tab[j + 2, 1], tab[j + 2, 2], tab[j + 2, 3]
            # stage 1
            f0, f1, f2, f3, f4 = _acc(q0, q1, q2, q3, q4, v0, v1, v2, v3, v4, k0, c0, e0, d0, prm)
            g = _contact_gain(q0, q1, q2, q3, q4, k0, e0, prm)
            t0, t1, t2, t3, t4 = _tangent_rate(a0, a1, a2, a3, a4, b0, b1, b2, b3, b4, g, c0, prm)
            # stage 2 point
            sq0, sq1, sq2, sq3, sq4 = (
                q0 + h2 * v0,
                q1 + h2 * v1,
                q2 + h2 * v2,
                q3 + h2 * v3,
                q4 + h2 * v4,
            )
            sv0, sv1, sv2, sv3, sv4 = (
                v0 + h2 * f0,
                v1 + h2 * f1,
                v2 + h2 * f2,
                v3 + h2 * f3,
                v4 + h2 * f4,
            )
            sa0, sa1, sa2, sa3, sa4 = (
                a0 + h2 * b0,
                a1 + h2 * b1,
                a2 + h2 * b2,
                a3 + h2 * b3,
                a4 + h2 * b4,
            )
            sb0, sb1, sb2, sb3, sb4 = (
                b0 + h2 * t0,
                b1 + h2 * t1,
                b2 + h2 * t2,
                b3 + h2 * t3,
                b4 + h2 * t4,
            )
            # accumulators (k1 + 2 k2 + 2 k3 + k4)
            Q0, Q1, Q2, Q3, Q4 = v0, v1, v2, v3, v4
            V0, V1, V2, V3, V4 = f0, f1, f2, f3, f4
            A0, A1, A2, A3, A4 = b0, b1, b2, b3, b4
            B0, B1, B2, B3, B4 = t0, t1, t2, t3, t4
            # stage 2
            f0, f1, f2, f3, f4 = _acc(
                sq0, sq1, sq2, sq3, sq4, sv0, sv1, sv2, sv3, sv4, k1, c1, e1, d1, prm
            )
            g = _contact_gain(sq0, sq1, sq2, sq3, sq4, k1, e1, prm)
            t0, t1, t2, t3, t4 = _tangent_rate(
                sa0, sa1, sa2, sa3, sa4, sb0, sb1, sb2, sb3, sb4, g, c1, prm
            )
            Q0 += 2.0 * sv0
            Q1 += 2.0 * sv1
            Q2 += 2.0 * sv2
            Q3 += 2.0 * sv3
            Q4 += 2.0 * sv4
            V0 += 2.0 * f0
            V1 += 2.0 * f1
            V2 += 2.0 * f2
            V3 += 2.0 * f3
            V4 += 2.0 * f4
            A0 += 2.0 * sb0
            A1 += 2.0 * sb1
            A2 += 2.0 * sb2
            A3 += 2.0 * sb3
            A4 += 2.0 * sb4
            B0 += 2.0 * t0
            B1 += 2.0 * t1
            B2 += 2.0 * t2
            B3 += 2.0 * t3
            B4 += 2.0 * t4
            # stage 3 point
            sq0, sq1, sq2, sq3, sq4 = (
                q0 + h2 * sv0,
                q1 + h2 * sv1,
                q2 + h2 * sv2,
                q3 + h2 * sv3,
                q4 + h2 * sv4,
            )
            sv0, sv1, sv2, sv3, sv4 = (
                v0 + h2 * f0,
                v1 + h2 * f1,
                v2 + h2 * f2,
                v3 + h2 * f3,
                v4 + h2 * f4,
            )
            sa0, sa1, sa2, sa3, sa4 = (
                a0 + h2 * sb0,
                a1 + h2 * sb1,
                a2 + h2 * sb2,
                a3 + h2 * sb3,
                a4 + h2 * sb4,
            )
            sb0, sb1, sb2, sb3, sb4 = (
                b0 + h2 * t0,
                b1 + h2 * t1,
                b2 + h2 * t2,
                b3 + h2 * t3,
                b4 + h2 * t4,
            )
            # stage 3
            f0, f1, f2, f3, f4 = _acc(
                sq0, sq1, sq2, sq3, sq4, sv0, sv1, sv2, sv3, sv4, k1, c1, e1, d1, prm
            )
            g = _contact_gain(sq0, sq1, sq2, sq3, sq4, k1, e1, prm)
            t0, t1, t2, t3, t4 = _tangent_rate(
                sa0, sa1, sa2, sa3, sa4, sb0, sb1, sb2, sb3, sb4, g, c1, prm
            )
            Q0 += 2.0 * sv0
            Q1 += 2.0 * sv1
            Q2 += 2.0 * sv2
            Q3 += 2.0 * sv3
            Q4 += 2.0 * sv4
            V0 += 2.0 * f0
            V1 += 2.0 * f1
            V2 += 2.0 * f2
            V3 += 2.0 * f3
            V4 += 2.0 * f4
            A0 += 2.0 * sb0
            A1 += 2.0 * sb1
            A2 += 2.0 * sb2
            A3 += 2.0 * sb3
            A4 += 2.0 * sb4
            B0 += 2.0 * t0
            B1 += 2.0 * t1
            B2 += 2.0 * t2
            B3 += 2.0 * t3
            B4 += 2.0 * t4
            # stage 4 point
            sq0, sq1, sq2, sq3, sq4 = (
                q0 + h * sv0,
                q1 + h * sv1,
                q2 + h * sv2,
                q3 + h * sv3,
                q4 + h * sv4,
            )
            sv0, sv1, sv2, sv3, sv4 = (
                v0 + h * f0,
                v1 + h * f1,
                v2 + h * f2,
                v3 + h * f3,
                v4 + h * f4,
            )
            sa0, sa1, sa2, sa3, sa4 = (
                a0 + h * sb0,
                a1 + h * sb1,
                a2 + h * sb2,
                a3 + h * sb3,
                a4 + h * sb4,
            )
            sb0, sb1, sb2, sb3, sb4 = (
                b0 + h * t0,
                b1 + h * t1,
                b2 + h * t2,
                b3 + h * t3,
                b4 + h * t4,
            )
            # stage 4
            f0, f1, f2, f3, f4 = _acc(
                sq0, sq1, sq2, sq3, sq4, sv0, sv1, sv2, sv3, sv4, k2, c2, e2, d2, prm
            )
            g = _contact_gain(sq0, sq1, sq2, sq3, sq4, k2, e2, prm)
            t0, t1, t2, t3, t4 = _tangent_rate(
                sa0, sa1, sa2, sa3, sa4, sb0, sb1, sb2, sb3, sb4, g, c2, prm
            )
            q0 += h6 * (Q0 + sv0)
            q1 += h6 * (Q1 + sv1)
            q2 += h6 * (Q2 + sv2)
            q3 += h6 * (Q3 + sv3)
            q4 += h6 * (Q4 + sv4)
            v0 += h6 * (V0 + f0)
            v1 += h6 * (V1 + f1)
            v2 += h6 * (V2 + f2)
            v3 += h6 * (V3 + f3)
            v4 += h6 * (V4 + f4)
            a0 += h6 * (A0 + sb0)
            a1 += h6 * (A1 + sb1)
            a2 += h6 * (A2 + sb2)
            a3 += h6 * (A3 + sb3)
            a4 += h6 * (A4 + sb4)
            b0 += h6 * (B0 + t0)
            b1 += h6 * (B1 + t1)
            b2 += h6 * (B2 + t2)
            b3 += h6 * (B3 + t3)
            b4 += h6 * (B4 + t4)
            phase += 1
            if phase == S:
                phase = 0
        nrm = math.sqrt(
            a0 * a0 + a1 * a1 + a2 * a2 + a3 * a3 + a4 * a4
            + b0 * b0 + b1 * b1 + b2 * b2 + b3 * b3 + b4 * b4
        )  # fmt: skip
        if not (nrm > 0.0 and nrm < inf):
            status = DIVERGED
            break
        if period < cap:
            growth[period] = math.log(nrm)
        inv = 1.0 / nrm
        a0 *= inv
        a1 *= inv
        a2 *= inv
        a3 *= inv
        a4 *= inv
        b0 *= inv
        b1 *= inv
        b2 *= inv
        b3 *= inv
        b4 *= inv
    u[0], u[1], u[2], u[3], u[4] = q0, q1, q2, q3, q4
    u[5], u[6], u[7], u[8], u[9] = v0, v1, v2, v3, v4
    w[0], w[1], w[2], w[3], w[4] = a0, a1, a2, a3, a4
    w[5], w[6], w[7], w[8], w[9] = b0, b1, b2, b3, b4
    return status, phase


# ---------------------------------------------------------------------------------------------
# helpers
# ---------------------------------------------------------------------------------------------
def analysis_scale(series: FloatArray, fallback: FloatArray) -> FloatArray:
    """Per-coordinate extent for the period tolerance [m, m/s].

    The peak-to-peak of ``series``; a coordinate that does not move (extent ≤ 1e-9 of its
    magnitude) gets its magnitude, and an identically zero one gets 1 (so it never blocks a
    period).  ``fallback`` (e.g. the strobes) is used when ``series`` is empty.
    """
    values = series if series.shape[0] else fallback
    size = np.ptp(values, axis=0).astype(np.float64)
    magnitude = np.max(np.abs(values), axis=0)
    out = np.where(size > 1e-9 * magnitude, size, magnitude)
    result: FloatArray = np.where(out > 0.0, out, 1.0)
    return result


def _resolve(
    pair: GearPair | Scenario,
    operating: Operating | None,
    stiffness: StiffnessTable | None,
    options: IntegrationOptions | None,
    crack: Crack | None,
    mesh_options: MeshOptions | None,
) -> tuple[GearPair, Operating, StiffnessTable, IntegrationOptions, Crack | None]:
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
    if stiffness is None:
        stiffness = stiffness_for(
            pair, crack, MeshOptions() if mesh_options is None else mesh_options
        )
    return pair, operating, stiffness, options, crack


def _initial_state(model: DynamicModel, initial_state: ArrayLike | None) -> FloatArray:
    if initial_state is None:
        return model.static_equilibrium()
    u0 = np.array(initial_state, dtype=np.float64).reshape(-1)
    if u0.size != N_STATE or not np.all(np.isfinite(u0)):
        raise ValueError(
            f"initial_state must be {N_STATE} finite numbers [m, m/s], got shape "
            f"{np.shape(initial_state)}"
        )
    return u0


def _check_count(name: str, value: Any, lo: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or int(value) < lo:
        raise ValueError(f"{name} = {value!r} is out of range; allowed whole numbers >= {lo}")
    return int(value)


def _children(root: np.random.SeedSequence) -> tuple[np.random.SeedSequence, ...]:
    """Two child seeds of ``root`` without advancing it (same seed → same children)."""
    return tuple(
        np.random.SeedSequence(root.entropy, spawn_key=(*root.spawn_key, i)) for i in range(2)
    )


def _tangent_growth(
    system: K.KernelSystem,
    state: FloatArray,
    n_align: int,
    n_average: int,
    rng: np.random.Generator,
    model: DynamicModel,
    params: dict[str, Any],
    *,
    reference: bool = False,
) -> FloatArray:
    """Log growth of one tangent vector per mesh period, after ``n_align`` mesh periods.

    ``reference=True`` runs the dynamics area's generic ``kernels.tangent_kernel`` one mesh
    period per call instead of the scalar single-vector kernel of this module (same discrete
    tangent map; used to validate it and as the benchmark's baseline).
    """
    u = state.copy()
    w = rng.standard_normal(N_STATE)
    w /= np.linalg.norm(w)
    n, s = system.steps_per_mesh_period, system.steps_per_revolution
    if reference:
        tangent = w.reshape(1, N_STATE).copy()
        logs = np.zeros(1)
        empty_i = np.zeros(0, dtype=np.int64)
        empty_u = np.zeros((0, N_STATE))
        args = (system.params, system.table, n, s, system.limit)
        status, phase, step, _ = K.tangent_kernel(
            u, 0, 0, n_align, *args, tangent, logs, empty_i, empty_u
        )
        growth = np.empty(n_average)
        for i in range(n_average):
            if status == K.DIVERGED:
                break
            logs[0] = 0.0
            status, phase, step, _ = K.tangent_kernel(
                u, phase, step, 1, *args, tangent, logs, empty_i, empty_u
            )
            growth[i] = logs[0]
    else:
        growth_all = np.zeros(n_align + n_average)
        status, _ = _tangent_growth_kernel(
            u, w, 0, n_align + n_average, system.params, system.table, n, s, system.limit,
            growth_all,
        )  # fmt: skip
        growth = growth_all[n_align:]
        step = (n_align + n_average) * n
    if status == K.DIVERGED:
        raise SimulationDiverged(
            "tangent kernel: " + _diverged(model, u, system.limit), params, step * system.step
        )
    return np.asarray(growth, dtype=np.float64)


def _settle_exponent(
    estimate: LyapunovEstimate,
    growth_over: Callable[[int], FloatArray],
    mesh_period: float,
    record_revolutions: int,
    max_records: int,
    lyapunov_threshold: float,
    n_sigma: float,
) -> tuple[LyapunovEstimate, list[str]]:
    """Settle an undecided exponent on a longer average, towards chaos only.

    ``growth_over(records)`` is the log growth per mesh period of the same tangent run over
    that many records; the average grows by :data:`EXTENSION_STEP` while the exponent stays
    undecided (:func:`~gearfault.simulator.motion.exponent_undecided` with these thresholds)
    and ``max_records`` allows.  Only a longer average that is chaotic by the same rule
    replaces the record's estimate: one that comes out regular describes the motion after the
    record (a chaotic transient that settles), not the recorded sections, so the record's
    estimate stands then, as it does when the tangent run diverges beyond the record.  Returns
    the estimate and one evidence line per step.
    """

    def undecided(e: LyapunovEstimate) -> bool:
        return exponent_undecided(
            e, mesh_period, lyapunov_threshold=lyapunov_threshold, n_sigma=n_sigma
        )

    notes: list[str] = []
    record = longer = estimate
    records = 1
    while records * EXTENSION_STEP <= max_records and undecided(longer):
        records *= EXTENSION_STEP
        try:
            growth = growth_over(records)
        except SimulationDiverged as exc:
            notes.append(
                f"exponent not extended to {records} records: {' '.join(str(exc).split())}"
            )
            return record, notes
        longer = lyapunov_from_growth(
            growth, mesh_period, n_blocks=N_BLOCKS, method="variational", unit="1/s"
        )
        notes.append(
            f"exponent {record.exponent:.4g} ± {record.standard_error:.2g} 1/s over the record "
            f"undecided: {longer.exponent:.4g} ± {longer.standard_error:.2g} 1/s over {records} "
            f"records ({records * record_revolutions} revolutions)"
        )
    per_strobe = longer.exponent * mesh_period
    if longer is not record and per_strobe > lyapunov_threshold and not undecided(longer):
        return longer, notes  # chaotic on the longer average
    if longer is not record:
        notes.append("not chaotic on the longer average: the record's estimate stands")
    return record, notes


# ---------------------------------------------------------------------------------------------
# the analysis
# ---------------------------------------------------------------------------------------------
def analyse_run(
    pair: GearPair | Scenario,
    operating: Operating | None = None,
    stiffness: StiffnessTable | None = None,
    options: IntegrationOptions | None = None,
    *,
    lyapunov: bool | Literal["auto"] = True,
    seed: int | np.random.SeedSequence | None = 0,
    initial_state: ArrayLike | None = None,
    crack: Crack | None = None,
    mesh_options: MeshOptions | None = None,
    series_every: int = 0,
    rel_tol: float = DEFAULT_REL_TOL,
    max_period: int = DEFAULT_MAX_PERIOD,
    zero_one: bool | Literal["auto"] = True,
    alignment_revolutions: int = DEFAULT_ALIGNMENT_REVOLUTIONS,
    lyapunov_extension: int = int(A.LYAPUNOV_EXTENSION.value),
    lyapunov_threshold: float = DEFAULT_LYAPUNOV_THRESHOLD,
    n_sigma: float = DEFAULT_N_SIGMA,
) -> RunAnalysis:
    """Integrate one run with the fast kernel and classify its motion state.

    Parameters
    ----------
    pair : GearPair or Scenario
        The pair; a :class:`~gearfault.params.Scenario` supplies pair, operating point, crack,
        mesh and integration options at once (explicit arguments override it).
    operating : Operating, optional
        Operating point (default :class:`Operating()`).
    stiffness : StiffnessTable, optional
        Transverse mesh stiffness over one pinion revolution [N/m]; default: the
        potential-energy model for ``pair`` and ``crack`` (build it once and pass it when
        analysing many runs with the same crack).
    options : IntegrationOptions, optional
        Steps per mesh period, transient and record revolutions, early-stop tolerance
        (``keep_every`` and ``store_series`` are not used: see ``series_every``).
    lyapunov : bool or "auto"
        Compute the largest Lyapunov exponent with the tangent kernel (about 4× the cost of
        integrating the recorded span; without it the 0–1 test decides between chaos and
        quasi-periodicity).  ``"auto"``: only when neither strobe repeats (a periodic run is
        decided by its period; its exponent is then ``nan``).
    seed : int or numpy.random.SeedSequence or None
        Seed of the initial tangent vector and of the 0–1 test's frequencies.
    initial_state : array_like, shape (10,), optional
        Start state [m, m/s] at t = 0, phase 0 (default: the static equilibrium at the mean
        stiffness); pass a previous run's ``final_state`` for continuation.
    crack : Crack, optional
        The crack (for the default stiffness and the record).
    mesh_options : MeshOptions, optional
        Options of the default stiffness model.
    series_every : int
        Keep every k-th RK4 step of the recorded span in ``series_state`` (0: none) [steps].
    rel_tol : float
        Period tolerance as a fraction of each coordinate's extent (> 0).
    max_period : int
        Longest period tried at the mesh strobe [mesh periods] (≥ 1).
    zero_one : bool or "auto"
        Compute the 0–1 test (needs ≥ 100 mesh strobes); ``"auto"``: only when neither strobe
        repeats (``k01`` is then ``nan`` for periodic runs).
    alignment_revolutions : int
        Revolutions the tangent vector runs from the start of the record before its growth is
        averaged over ``record_revolutions`` revolutions (≥ 0).
    lyapunov_extension : int
        Longest average of an undecided exponent, in records: 1 (never extended), 4, 16, 64 or
        256.  When neither strobe repeats and the exponent over the record is above
        ``lyapunov_threshold`` but within ``n_sigma`` standard errors
        (:func:`~gearfault.simulator.motion.exponent_undecided`), the same tangent run (same
        start, same initial vector) is run again over 4, 16, … records, up to this many, until
        it is decided.  A longer average that is chaotic replaces the record's estimate (the run
        is chaotic); one that is not leaves the record's estimate in place, since it describes
        the motion after the record.  The evidence says which (``assumptions.
        LYAPUNOV_EXTENSION``); the strobes and the series stay those of the record.
    lyapunov_threshold, n_sigma : float
        The chaos criterion of the exponent (per mesh period [dimensionless], and in standard
        errors), as :func:`~gearfault.simulator.motion.classify_motion` applies it.

    Returns
    -------
    RunAnalysis

    Raises
    ------
    SimulationDiverged
        On NaN, overflow or a runaway amplitude (in the trajectory or the tangent run).
    ValueError
        On inconsistent inputs.
    """
    pair, operating, stiffness, options, crack = _resolve(
        pair, operating, stiffness, options, crack, mesh_options
    )
    series_every = _check_count("series_every", series_every, 0)
    alignment_revolutions = _check_count("alignment_revolutions", alignment_revolutions, 0)
    if lyapunov_extension not in EXTENSIONS or isinstance(lyapunov_extension, bool):
        raise ValueError(
            f"lyapunov_extension = {lyapunov_extension!r} is not allowed; choose one of "
            f"{', '.join(map(str, EXTENSIONS))} (records)"
        )
    if not (isinstance(rel_tol, int | float) and 0.0 < float(rel_tol) < 1.0):
        raise ValueError(f"rel_tol = {rel_tol!r} is out of range; allowed (0, 1)")
    max_period = _check_count("max_period", max_period, 1)
    for name, flag in (("lyapunov", lyapunov), ("zero_one", zero_one)):
        if flag not in (True, False, "auto"):
            raise ValueError(f"{name} = {flag!r} is not allowed; choose True, False or 'auto'")

    model = build_model(pair, operating, stiffness)
    u = _initial_state(model, initial_state)
    params = _parameters(pair, operating, stiffness, options, "fast", crack)
    limit = runaway_limit(pair)
    system = kernel_system(model, options.steps_per_mesh_period, limit)
    n, s, h = system.steps_per_mesh_period, system.steps_per_revolution, system.step
    z1 = model.pinion_teeth
    empty_i = np.zeros(0, dtype=np.int64)
    empty_u = np.zeros((0, N_STATE))

    # transient (optionally ended early once the revolution strobe repeats)
    n_trans = options.transient_revolutions
    tol = options.steady_state_tolerance
    rev_i = np.zeros(n_trans + 1 if tol > 0 else 0, dtype=np.int64)
    rev_u = np.zeros((rev_i.size, N_STATE))
    max_steady = int(A.STEADY_STATE_MAX_PERIOD.value)
    status, phase, step, _, _, n_rev = K.integrate_kernel(
        u, 0, 0, n_trans * s, system.params, system.table, n, s, 0, limit,
        empty_i, empty_u, empty_i, empty_u, rev_i, rev_u,
        tol, max_steady, int(A.STEADY_STATE_CONFIRMATIONS.value),
    )  # fmt: skip
    if status == K.DIVERGED:
        raise SimulationDiverged(_diverged(model, u, limit), params, step * h)
    steady = status == K.STEADY and _repeat_period(rev_u[:n_rev], tol, max_steady) > 0
    record_start = u.copy()
    transient_steps = int(step)

    # record: mesh and revolution strobes, and a series (for the extent, optionally kept)
    n_rec = options.record_revolutions * s
    stride = series_every if series_every > 0 else max(1, n // SCALE_SAMPLES_PER_MESH_PERIOD)
    cap = -(-n_rec // stride)
    ser_i = np.zeros(cap, dtype=np.int64)
    ser_u = np.zeros((cap, N_STATE))
    mesh_i = np.zeros(options.record_revolutions * z1, dtype=np.int64)
    mesh_u = np.zeros((mesh_i.size, N_STATE))
    rev_i = np.zeros(options.record_revolutions, dtype=np.int64)
    rev_u = np.zeros((rev_i.size, N_STATE))
    status, phase, step, n_ser, n_mesh, n_rev = K.integrate_kernel(
        u, phase, step, n_rec, system.params, system.table, n, s, stride, limit,
        ser_i, ser_u, mesh_i, mesh_u, rev_i, rev_u, 0.0, 1, 1,
    )  # fmt: skip
    if status == K.DIVERGED:
        raise SimulationDiverged(_diverged(model, u, limit), params, step * h)
    mesh_u, rev_u, ser_u = mesh_u[:n_mesh], rev_u[:n_rev], ser_u[:n_ser]
    end_state, end_step = u.copy(), int(step)
    scale = analysis_scale(ser_u, mesh_u)

    # periods at both strobes first: "auto" evidence is only computed when neither repeats
    if n_rev >= 3:
        revolution = detect_period(
            rev_u, scale=scale, rel_tol=rel_tol, max_period=max(1, n_rev // 3)
        )
    else:
        revolution = PeriodResult(None, math.nan, 0, rel_tol, (), None, scale)
    mesh_repeats = (
        detect_period(mesh_u, scale=scale, rel_tol=rel_tol, max_period=max_period).period
        is not None
    )
    periodic = mesh_repeats or revolution.period is not None
    # a period of several revolutions beyond max_period mesh strobes: look for it at the mesh
    # strobe too, so both strobes report it (z₁ × the revolution period at most)
    mesh_max_period = max_period
    if not mesh_repeats and revolution.period is not None:
        mesh_max_period = max(max_period, z1 * revolution.period)
    want_lyapunov = lyapunov is True or (lyapunov == "auto" and not periodic)
    use_zero_one = (zero_one is True or (zero_one == "auto" and not periodic)) and (
        n_mesh >= ZERO_ONE_MIN_STROBES
    )

    # largest Lyapunov exponent (tangent of the discrete RK4 map, renormalised per mesh period)
    root = seed if isinstance(seed, np.random.SeedSequence) else np.random.SeedSequence(seed)
    tangent_seed, zero_one_seed = _children(root)
    estimate: LyapunovEstimate | None = None
    extension_notes: list[str] = []
    n_average = options.record_revolutions * z1
    if want_lyapunov:
        if n_average < N_BLOCKS:
            raise ValueError(
                f"record_revolutions = {options.record_revolutions} gives {n_average} mesh "
                f"periods; the exponent needs at least {N_BLOCKS}"
            )
        growth = _tangent_growth(
            system,
            record_start,
            alignment_revolutions * z1,
            n_average,
            np.random.default_rng(tangent_seed),
            model,
            params,
        )
        estimate = lyapunov_from_growth(
            growth, model.mesh_period, n_blocks=N_BLOCKS, method="variational", unit="1/s"
        )
        if not periodic:
            estimate, extension_notes = _settle_exponent(
                estimate,
                lambda records: _tangent_growth(
                    system,
                    record_start,
                    alignment_revolutions * z1,
                    records * n_average,
                    np.random.default_rng(tangent_seed),
                    model,
                    params,
                ),
                model.mesh_period,
                options.record_revolutions,
                lyapunov_extension,
                lyapunov_threshold,
                n_sigma,
            )

    # classification
    if not periodic and not use_zero_one and estimate is None:
        why = (
            "it is switched off as well (zero_one=False)"
            if zero_one is False
            else f"it needs at least {ZERO_ONE_MIN_STROBES} mesh strobes (got {n_mesh}; record "
            "more revolutions)"
        )
        raise ValueError(
            "the strobes are not periodic and there is no evidence on chaos: without the "
            f"Lyapunov exponent (lyapunov=False) the 0–1 test decides, and {why}"
        )
    if (
        not use_zero_one
        and estimate is None
        and not mesh_repeats
        and detect_period(mesh_u, scale=scale, rel_tol=rel_tol, max_period=mesh_max_period).period
        is None
    ):
        # revolution-periodic but not within the mesh record: K is the only evidence left
        use_zero_one = n_mesh >= ZERO_ONE_MIN_STROBES
    motion = classify_motion(
        mesh_u,
        scale=scale,
        lyapunov=estimate,
        strobe_period=model.mesh_period,
        rel_tol=rel_tol,
        max_period=mesh_max_period,
        zero_one=use_zero_one,
        observable=0,
        seed=zero_one_seed,
        lyapunov_threshold=lyapunov_threshold,
        n_sigma=n_sigma,
    )

    state, detail, decided_by, agreement = (
        motion.state,
        motion.detail,
        motion.decided_by,
        motion.agreement,
    )
    evidence = list(motion.evidence) + extension_notes
    mesh_period = motion.period
    revolution_period = revolution.period
    if revolution.period is not None:
        evidence.append(
            f"revolution strobe repeats after {revolution.period} (residual "
            f"{revolution.residual:.2e})"
        )
    elif n_rev >= 3:
        evidence.append(
            f"revolution strobe: no period <= {len(revolution.residuals)} (smallest residual "
            f"{revolution.residual:.2e})"
        )
    if mesh_period is None and revolution_period is not None:
        mesh_period = revolution_period * z1
        state, detail, decided_by = "periodic", f"period-{mesh_period}", "period"
        lyap_pos = (
            estimate is not None
            and motion.lyapunov_per_strobe is not None
            and (motion.lyapunov_per_strobe > 0.01)
        )
        k_pos = motion.k_statistic is not None and motion.k_statistic > 0.5
        agreement = not (lyap_pos or k_pos)
    if mesh_period is not None and revolution_period is None:
        revolution_period = math.lcm(mesh_period, z1) // z1

    lyap = estimate.exponent if estimate is not None else math.nan
    lyap_std = estimate.standard_error if estimate is not None else math.nan
    return RunAnalysis(
        state=state,
        detail=detail,
        mesh_period=mesh_period,
        revolution_period=revolution_period,
        lyapunov=float(lyap),
        lyapunov_std=float(lyap_std),
        lyapunov_per_mesh_period=float(lyap * model.mesh_period),
        k01=math.nan if motion.k_statistic is None else float(motion.k_statistic),
        decided_by=decided_by,
        agreement=agreement,
        evidence=tuple(evidence),
        mesh_residual=float(motion.period_detection.residual),
        revolution_residual=float(revolution.residual),
        mesh_strobe_time=mesh_i[:n_mesh].astype(np.float64) * h,
        mesh_strobe_state=mesh_u,
        revolution_strobe_time=rev_i[:n_rev].astype(np.float64) * h,
        revolution_strobe_state=rev_u,
        series_time=(ser_i[:n_ser].astype(np.float64) * h) if series_every else np.zeros(0),
        series_state=ser_u if series_every else np.zeros((0, N_STATE)),
        scale=scale,
        final_state=end_state,
        final_time=end_step * h,
        mesh_frequency=model.mesh_frequency,
        pinion_teeth=z1,
        transient_revolutions_run=transient_steps // s,
        steady_state_reached=bool(steady),
        parameters_json=json.dumps(params, allow_nan=True),
        mesh_motion=motion,
        revolution_detection=revolution,
        lyapunov_estimate=estimate,
    )
