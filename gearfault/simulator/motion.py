"""Motion state of a run: periodic (period k), quasi-periodic or chaotic, with its evidence.

General, not gear-only: everything works on strobe samples (any ``(n_strobes, n_coordinates)``
array: a Poincaré map of a forced oscillator, the mesh or revolution strobe of the gear, the
iterates of a map) plus, where the equations are at hand, the largest Lyapunov exponent
(:mod:`gearfault.simulator.lyapunov`).

Decision rule of :func:`classify_motion`:

1. **periodic (period k)** when the strobes repeat with the smallest lag k ≤ ``max_period``
   to within ``rel_tol`` of the attractor's size in every coordinate (:func:`detect_period`);
2. otherwise **chaotic** when the largest Lyapunov exponent is given and clearly positive —
   above ``lyapunov_threshold`` per strobe period and ``n_sigma`` standard errors above zero —
   and **quasi-periodic** when it is not;
3. without an exponent, the 0–1 test decides (K > ``k_threshold`` → chaotic).

The 0–1 statistic K is computed whenever there are enough strobes, as a second opinion; the
result says whether it agrees with the deciding evidence.

A note for gears: at the mesh strobe, a steady run of a pinion with one cracked tooth repeats
after z₁ mesh periods (one revolution), so it is "period-21" here for z₁ = 21, and period-1 at
the revolution strobe; the paper calls this pattern "quasi-periodic".
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from gearfault.simulator.flows import (
    StrobedOrbit,
    iterate_map,
    positive_float,
    positive_int,
    strobe_flow,
)
from gearfault.simulator.lyapunov import LyapunovEstimate, lyapunov_flow, lyapunov_map
from gearfault.simulator.zero_one import ZeroOneResult, zero_one_test

__all__ = [
    "MotionRun",
    "MotionState",
    "PeriodResult",
    "classify_flow",
    "classify_map",
    "classify_motion",
    "detect_period",
]

State = Literal["periodic", "quasi-periodic", "chaotic"]

DEFAULT_REL_TOL = 1e-3
"""Period tolerance as a fraction of the attractor's size per coordinate."""
DEFAULT_MAX_PERIOD = 64
DEFAULT_K_THRESHOLD = 0.5
DEFAULT_LYAPUNOV_THRESHOLD = 0.01
"""Smallest exponent per strobe period counted as chaos (growth of 1 % per period)."""
DEFAULT_N_SIGMA = 3.0
MIN_ZERO_ONE_SAMPLES = 100


def exponent_undecided(
    lyapunov: LyapunovEstimate,
    strobe_period: float,
    *,
    lyapunov_threshold: float = DEFAULT_LYAPUNOV_THRESHOLD,
    n_sigma: float = DEFAULT_N_SIGMA,
) -> bool:
    """Whether an exponent is above the chaos threshold but not yet significant.

    The chaos criterion of :func:`classify_motion` asks for ``λ·T > lyapunov_threshold`` and
    ``λ > n_sigma`` standard errors.  An exponent that passes the first test and fails the second
    is *undecided*: a longer average (the standard error falls as 1/√T) can settle it, which
    :func:`gearfault.simulator.analysis.analyse_run` does (``lyapunov_extension``).

    Parameters
    ----------
    lyapunov : LyapunovEstimate
        The estimate [1/s for the gear].
    strobe_period : float
        Strobe period in the exponent's time unit [s for the gear; 1 for maps].
    lyapunov_threshold : float
        Smallest exponent per strobe period counted as chaos [dimensionless].
    n_sigma : float
        Standard errors the exponent must exceed.
    """
    per_strobe = lyapunov.exponent * strobe_period
    error = lyapunov.standard_error * strobe_period
    if not (math.isfinite(per_strobe) and math.isfinite(error)):
        return False
    return bool(per_strobe > lyapunov_threshold and not per_strobe > n_sigma * error)


# ---------------------------------------------------------------------------------------------
# period detection
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class PeriodResult:
    """Outcome of :func:`detect_period`.

    Attributes
    ----------
    period : int or None
        Smallest lag k (in strobes) after which every sample repeats within tolerance, or None.
    residual : float
        Relative return distance at ``period`` (or the smallest over all lags tried when
        ``period`` is None): max over samples and coordinates of |x_{i+k} − x_i| / size
        [dimensionless].
    best_lag : int
        Lag with the smallest residual.
    tolerance : float
        The relative tolerance used [dimensionless].
    residuals : tuple of float
        Residual for every lag 1 … ``len(residuals)`` [dimensionless].
    cycle : numpy.ndarray or None
        ``(period, n_coordinates)`` the distinct points of the cycle (mean over the repeats)
        [coordinate units]; None when not periodic.
    scale : numpy.ndarray
        The attractor size per coordinate used to normalise [coordinate units]; ``inf`` for a
        coordinate left out because it does not move.
    """

    period: int | None
    residual: float
    best_lag: int
    tolerance: float
    residuals: tuple[float, ...]
    cycle: np.ndarray | None
    scale: np.ndarray


def _as_samples(samples: Any) -> np.ndarray:
    arr = np.asarray(samples, dtype=np.float64)
    if arr.ndim == 1:
        arr = arr[:, None]
    if arr.ndim != 2 or arr.shape[0] < 2 or arr.shape[1] < 1:
        raise ValueError(
            f"samples must be an (n_strobes >= 2, n_coordinates >= 1) array, got shape "
            f"{np.shape(samples)}"
        )
    if not np.all(np.isfinite(arr)):
        bad = np.argwhere(~np.isfinite(arr))
        i, j = (int(k) for k in bad[0])
        raise ValueError(
            f"samples must be finite; {len(bad)} value(s) are not, the first samples[{i}, {j}] = "
            f"{float(arr[i, j])!r}"
        )
    return arr


def _coordinate_scale(samples: np.ndarray, scale: Any) -> np.ndarray:
    """Attractor size per coordinate; ``inf`` marks a coordinate left out because it is frozen.

    Without ``scale``: the samples' peak-to-peak, and a coordinate is frozen when its samples
    move by no more than 1e-9 of their magnitude or 1e-10 of the largest peak-to-peak of all
    coordinates (round-off around a constant, e.g. a coordinate that is 0 at every strobe).
    With ``scale``: a coordinate of size 0 is frozen.
    """
    d = samples.shape[1]
    if scale is None:
        size = np.ptp(samples, axis=0).astype(np.float64)
        magnitude = np.max(np.abs(samples), axis=0)
        frozen = (size <= 1e-9 * magnitude) | (size <= 1e-10 * float(size.max()))
    else:
        size = np.broadcast_to(np.asarray(scale, dtype=np.float64), (d,)).copy()
        if not np.all(np.isfinite(size)) or np.any(size < 0.0):
            raise ValueError(f"scale must be finite and >= 0 per coordinate, got {size.tolist()}")
        frozen = size <= 0.0
    size[frozen] = np.inf
    return size


def detect_period(
    samples: Any,
    *,
    scale: Any = None,
    rel_tol: float = DEFAULT_REL_TOL,
    max_period: int = DEFAULT_MAX_PERIOD,
    min_repeats: int = 3,
) -> PeriodResult:
    """Smallest period (in strobes) of a strobe-sampled series.

    Every sample must come back within ``rel_tol × size`` of itself after k strobes, in every
    coordinate (a max-norm over all samples: chaos or a quasi-periodic drift cannot pass, while
    round-off and integration noise far below the tolerance do not matter).

    Parameters
    ----------
    samples : array_like
        ``(n_strobes, n_coordinates)`` (or 1-D) strobe samples after the transient
        [coordinate units].
    scale : float or array_like, optional
        Attractor size per coordinate [coordinate units], e.g. the peak-to-peak of the whole
        (unstrobed) trajectory; a coordinate of size 0 is left out.  Default: the peak-to-peak
        of the samples, leaving out coordinates that do not move beyond round-off (so an exact
        fixed point is period-1).  Pass it for flows: at period-1 the strobes alone have no
        size, and integration noise would otherwise be measured against itself.
    rel_tol : float
        Tolerance as a fraction of the size (> 0).
    max_period : int
        Largest period tried (>= 1); limited to n_strobes / min_repeats.
    min_repeats : int
        A period must repeat at least this many times in the samples (>= 2).

    Returns
    -------
    PeriodResult
    """
    x = _as_samples(samples)
    rel_tol = positive_float("rel_tol", rel_tol)
    max_period = positive_int("max_period", max_period)
    min_repeats = positive_int("min_repeats", min_repeats, lo=2)
    size = _coordinate_scale(x, scale)
    z = x / size
    n = z.shape[0]
    longest = min(max_period, n // min_repeats)
    if longest < 1:
        raise ValueError(
            f"samples hold {n} strobes; at least min_repeats = {min_repeats} are needed"
        )
    residuals = np.array([float(np.max(np.abs(z[k:] - z[:-k]))) for k in range(1, longest + 1)])
    passing = np.nonzero(residuals <= rel_tol)[0]
    best = int(np.argmin(residuals)) + 1
    if passing.size == 0:
        return PeriodResult(
            None, float(residuals.min()), best, rel_tol, tuple(residuals.tolist()), None, size
        )
    k = int(passing[0]) + 1
    repeats = n // k
    cycle = x[n - repeats * k :].reshape(repeats, k, x.shape[1]).mean(axis=0)
    return PeriodResult(
        k, float(residuals[k - 1]), best, rel_tol, tuple(residuals.tolist()), cycle, size
    )


# ---------------------------------------------------------------------------------------------
# classification
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class MotionState:
    """Motion state of a run and the evidence behind it.

    Attributes
    ----------
    state : {"periodic", "quasi-periodic", "chaotic"}
        The motion state.
    detail : str
        ``"period-k"`` for periodic motion, else the state.
    period : int or None
        Period in strobes when periodic.
    lyapunov_exponent : float or None
        Largest Lyapunov exponent [1/time unit of the system (1/s for the gear); per iteration
        for maps], when given.
    lyapunov_error : float or None
        Its standard error [same unit].
    lyapunov_per_strobe : float or None
        Exponent times the strobe period [dimensionless].
    k_statistic : float or None
        0–1 test K (median of K_c) when computed [dimensionless].
    decided_by : {"period", "lyapunov", "zero-one"}
        The evidence that fixed the state.
    agreement : bool or None
        Whether the other evidence agrees (exponent sign and K vs the state); None when there was
        no second opinion.
    evidence : tuple of str
        One human-readable line per piece of evidence.
    period_detection : PeriodResult
        The full period test.
    lyapunov : LyapunovEstimate or None
        The exponent estimate used.
    zero_one : ZeroOneResult or None
        The full 0–1 test.
    n_strobes : int
        Number of strobe samples analysed.
    """

    state: State
    detail: str
    period: int | None
    lyapunov_exponent: float | None
    lyapunov_error: float | None
    lyapunov_per_strobe: float | None
    k_statistic: float | None
    decided_by: str
    agreement: bool | None
    evidence: tuple[str, ...]
    period_detection: PeriodResult = field(repr=False)
    lyapunov: LyapunovEstimate | None = field(repr=False)
    zero_one: ZeroOneResult | None = field(repr=False)
    n_strobes: int = 0

    @property
    def is_chaotic(self) -> bool:
        """True for the chaotic state."""
        return self.state == "chaotic"

    def as_dict(self) -> dict[str, Any]:
        """Scalar fields for a dataset row (``runs`` table)."""
        return {
            "motion_state": self.state,
            "motion_detail": self.detail,
            "period": self.period,
            "lyapunov_exponent": self.lyapunov_exponent,
            "lyapunov_error": self.lyapunov_error,
            "lyapunov_per_strobe": self.lyapunov_per_strobe,
            "k_statistic": self.k_statistic,
            "decided_by": self.decided_by,
            "agreement": self.agreement,
            "period_residual": self.period_detection.residual,
            "n_strobes": self.n_strobes,
        }


def _observable_series(x: np.ndarray, observable: int | Callable[[np.ndarray], Any]) -> np.ndarray:
    if callable(observable):
        return np.asarray(observable(x), dtype=np.float64).reshape(-1)
    if isinstance(observable, bool) or not isinstance(observable, int | np.integer):
        raise ValueError(f"observable must be a coordinate index or a callable, got {observable!r}")
    if not -x.shape[1] <= observable < x.shape[1]:
        raise ValueError(
            f"observable = {observable} is out of range; allowed [0, {x.shape[1] - 1}]"
        )
    return np.asarray(x[:, observable])


def classify_motion(
    strobes: Any,
    *,
    scale: Any = None,
    lyapunov: LyapunovEstimate | None = None,
    strobe_period: float = 1.0,
    rel_tol: float = DEFAULT_REL_TOL,
    max_period: int = DEFAULT_MAX_PERIOD,
    zero_one: bool = True,
    observable: int | Callable[[np.ndarray], Any] = 0,
    k_threshold: float = DEFAULT_K_THRESHOLD,
    lyapunov_threshold: float = DEFAULT_LYAPUNOV_THRESHOLD,
    n_sigma: float = DEFAULT_N_SIGMA,
    seed: int | np.random.SeedSequence | None = 0,
) -> MotionState:
    """Classify a run from its strobe samples and, optionally, its largest Lyapunov exponent.

    Parameters
    ----------
    strobes : array_like
        ``(n_strobes, n_coordinates)`` strobe samples after the transient [coordinate units].
    scale : float or array_like, optional
        Attractor size per coordinate for the period tolerance [coordinate units] (see
        :func:`detect_period`).
    lyapunov : LyapunovEstimate, optional
        Largest exponent of the same run (decides quasi-periodic vs chaotic when given).
    strobe_period : float
        Strobe period in the exponent's time unit [s for the gear; 1 for maps], to express the
        exponent per strobe.
    rel_tol, max_period
        Period detection settings (see :func:`detect_period`).
    zero_one : bool
        Compute the 0–1 test (needs >= 100 strobes).
    observable : int or callable
        Coordinate index (or a function of the ``(n, d)`` strobes giving a scalar series) for
        the 0–1 test.
    k_threshold : float
        K above this is chaos for the 0–1 test (0 < k_threshold < 1).
    lyapunov_threshold : float
        Smallest exponent per strobe period counted as chaos (>= 0) [dimensionless].
    n_sigma : float
        The exponent must also exceed ``n_sigma`` standard errors (>= 0).
    seed : int or numpy.random.SeedSequence or None
        Seed of the 0–1 test's frequencies.

    Returns
    -------
    MotionState
    """
    x = _as_samples(strobes)
    strobe_period = positive_float("strobe_period", strobe_period)
    if not 0.0 < k_threshold < 1.0:
        raise ValueError(f"k_threshold = {k_threshold:g} is out of range; allowed (0, 1)")
    if not math.isfinite(lyapunov_threshold) or lyapunov_threshold < 0.0:
        raise ValueError(
            f"lyapunov_threshold = {lyapunov_threshold:g} is out of range; allowed [0, inf)"
        )
    if not math.isfinite(n_sigma) or n_sigma < 0.0:
        raise ValueError(f"n_sigma = {n_sigma:g} is out of range; allowed [0, inf)")

    period_result = detect_period(x, scale=scale, rel_tol=rel_tol, max_period=max_period)
    evidence: list[str] = []
    if period_result.period is not None:
        evidence.append(
            f"strobes repeat after {period_result.period} (residual "
            f"{period_result.residual:.2e} <= tolerance {rel_tol:.1e})"
        )
    else:
        evidence.append(
            f"no period <= {len(period_result.residuals)} strobes (smallest residual "
            f"{period_result.residual:.2e} at lag {period_result.best_lag} > tolerance "
            f"{rel_tol:.1e})"
        )

    lyap_chaotic: bool | None = None
    exponent = error = per_strobe = None
    if lyapunov is not None:
        exponent = lyapunov.exponent
        error = lyapunov.standard_error
        per_strobe = exponent * strobe_period
        err_strobe = error * strobe_period if math.isfinite(error) else 0.0
        lyap_chaotic = bool(per_strobe > lyapunov_threshold and per_strobe > n_sigma * err_strobe)
        evidence.append(
            f"largest Lyapunov exponent {exponent:.4g} ± {error:.2g} {lyapunov.unit} "
            f"({lyapunov.method}), {per_strobe:.3g} per strobe: "
            + ("positive" if lyap_chaotic else "not positive")
        )

    zo: ZeroOneResult | None = None
    k_chaotic: bool | None = None
    if zero_one and x.shape[0] >= MIN_ZERO_ONE_SAMPLES:
        zo = zero_one_test(_observable_series(x, observable), seed=seed)
        k_chaotic = zo.k > k_threshold
        note = " (series looks oversampled)" if zo.oversampled else ""
        evidence.append(f"0–1 test K = {zo.k:.3f} on {zo.n_samples} strobes{note}")

    state: State
    if period_result.period is not None:
        state, decided_by = "periodic", "period"
        others = [v for v in (lyap_chaotic, k_chaotic) if v is not None]
        agreement = None if not others else not any(others)
    elif lyap_chaotic is not None:
        state = "chaotic" if lyap_chaotic else "quasi-periodic"
        decided_by = "lyapunov"
        agreement = None if k_chaotic is None else k_chaotic == lyap_chaotic
    elif k_chaotic is not None:
        state = "chaotic" if k_chaotic else "quasi-periodic"
        decided_by, agreement = "zero-one", None
    else:
        raise ValueError(
            f"the strobes are not periodic and there is no other evidence: give a Lyapunov "
            f"estimate or at least {MIN_ZERO_ONE_SAMPLES} strobes for the 0–1 test "
            f"(got {x.shape[0]})"
        )
    detail = f"period-{period_result.period}" if state == "periodic" else state
    return MotionState(
        state=state,
        detail=detail,
        period=period_result.period,
        lyapunov_exponent=exponent,
        lyapunov_error=error,
        lyapunov_per_strobe=per_strobe,
        k_statistic=None if zo is None else zo.k,
        decided_by=decided_by,
        agreement=agreement,
        evidence=tuple(evidence),
        period_detection=period_result,
        lyapunov=lyapunov,
        zero_one=zo,
        n_strobes=int(x.shape[0]),
    )


# ---------------------------------------------------------------------------------------------
# one-call analysis of a flow or a map
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class MotionRun:
    """A run's strobes and its motion state (from :func:`classify_flow` / :func:`classify_map`).

    Attributes
    ----------
    motion : MotionState
        The classification.
    orbit : StrobedOrbit
        The strobe samples of every state coordinate and the trajectory's extent.
    """

    motion: MotionState
    orbit: StrobedOrbit


def _size_floor(size: np.ndarray, values: np.ndarray) -> np.ndarray:
    """Positive per-coordinate scale: the extent, or the magnitude of a coordinate that is fixed."""
    magnitude = np.max(np.abs(values), axis=0)
    out = np.where(size > 1e-9 * magnitude, size, magnitude)
    return np.where(out > 0.0, out, 1.0)


def classify_flow(
    rhs: Callable[..., np.ndarray],
    x0: Sequence[float] | np.ndarray,
    params: Sequence[float] | np.ndarray | None = None,
    *,
    period: float,
    steps_per_period: int,
    transient_periods: int,
    record_periods: int,
    t0: float = 0.0,
    jacobian: Callable[..., np.ndarray] | None = None,
    lyapunov: bool = True,
    lyapunov_method: Literal["auto", "variational", "two-trajectory"] = "auto",
    renormalisation_steps: int | None = None,
    coordinates: Sequence[int] | None = None,
    observable: int | Callable[[np.ndarray], Any] = 0,
    rel_tol: float = DEFAULT_REL_TOL,
    max_period: int = DEFAULT_MAX_PERIOD,
    lyapunov_threshold: float = DEFAULT_LYAPUNOV_THRESHOLD,
    k_threshold: float = DEFAULT_K_THRESHOLD,
    seed: int | np.random.SeedSequence | None = 0,
) -> MotionRun:
    """Integrate a flow, strobe it once per ``period`` and classify its motion.

    Parameters
    ----------
    rhs, x0, params
        The flow ``dx/dt = rhs(t, x, p)``, its initial state at ``t0`` [state units] and
        parameters.
    period : float
        Strobe period [time unit of ``rhs``; s for the gear] (the forcing period).
    steps_per_period : int
        RK4 steps per period.
    transient_periods, record_periods : int
        Periods discarded, then recorded (one strobe each).
    t0 : float
        Initial time [time unit].
    jacobian : callable, optional
        ``jac(t, x, p)``; the exponent then comes from the variational equations.
    lyapunov : bool
        Estimate the largest Lyapunov exponent over the recorded span (the perturbation evolves
        during the transient too).
    lyapunov_method : {"auto", "variational", "two-trajectory"}
        See :func:`gearfault.simulator.lyapunov.lyapunov_flow`.
    renormalisation_steps : int, optional
        RK4 steps between renormalisations; default one strobe period.
    coordinates : sequence of int, optional
        State coordinates analysed for the period and the 0–1 test (e.g. a displacement and its
        velocity); default all.  Their tolerance scale is their extent over the whole recorded
        trajectory, not only at the strobes.
    observable : int or callable
        Index into ``coordinates`` (or a function of the selected strobes) for the 0–1 test.
    rel_tol, max_period, lyapunov_threshold, k_threshold, seed
        See :func:`classify_motion`.

    Returns
    -------
    MotionRun
    """
    orbit = strobe_flow(
        rhs,
        x0,
        params,
        period=period,
        steps_per_period=steps_per_period,
        transient_periods=transient_periods,
        record_periods=record_periods,
        t0=t0,
    )
    size = _size_floor(orbit.size, orbit.strobes)
    estimate = None
    if lyapunov:
        renorm = steps_per_period if renormalisation_steps is None else renormalisation_steps
        estimate = lyapunov_flow(
            rhs,
            x0,
            params,
            dt=period / steps_per_period,
            duration=record_periods * period,
            transient=transient_periods * period,
            jacobian=jacobian,
            method=lyapunov_method,
            renormalisation_steps=renorm,
            t0=t0,
            scale=size,
            seed=seed,
        )
    if coordinates is None:
        observed, scale = orbit.strobes, size
    else:
        chosen = [int(c) for c in coordinates]
        n_state = orbit.strobes.shape[1]
        if not chosen or any(not -n_state <= c < n_state for c in chosen):
            raise ValueError(
                f"coordinates = {list(coordinates)} must be non-empty indices in [0, {n_state - 1}]"
            )
        observed, scale = orbit.strobes[:, chosen], size[chosen]
    motion = classify_motion(
        observed,
        scale=scale,
        lyapunov=estimate,
        strobe_period=period,
        rel_tol=rel_tol,
        max_period=max_period,
        observable=observable,
        k_threshold=k_threshold,
        lyapunov_threshold=lyapunov_threshold,
        seed=seed,
    )
    return MotionRun(motion=motion, orbit=orbit)


def classify_map(
    fmap: Callable[..., np.ndarray],
    x0: Sequence[float] | np.ndarray | float,
    params: Sequence[float] | np.ndarray | float | None = None,
    *,
    transient: int,
    record: int,
    jacobian: Callable[..., np.ndarray] | None = None,
    lyapunov: bool = True,
    lyapunov_method: Literal["auto", "variational", "two-trajectory"] = "auto",
    observe: Callable[[np.ndarray], Any] | None = None,
    observable: int | Callable[[np.ndarray], Any] = 0,
    rel_tol: float = DEFAULT_REL_TOL,
    max_period: int = DEFAULT_MAX_PERIOD,
    lyapunov_threshold: float = DEFAULT_LYAPUNOV_THRESHOLD,
    k_threshold: float = DEFAULT_K_THRESHOLD,
    seed: int | np.random.SeedSequence | None = 0,
) -> MotionRun:
    """Iterate a map and classify its motion (every iterate is a strobe).

    Parameters
    ----------
    fmap, x0, params
        The map ``x -> fmap(x, p)``, its initial state [state units] and parameters.
    transient, record : int
        Iterations discarded, then recorded.
    jacobian : callable, optional
        ``jac(x, p)``; the exponent then comes from the variational equation.
    lyapunov, lyapunov_method
        As in :func:`classify_flow` (the exponent is per iteration).
    observe : callable, optional
        Maps the ``(n, d)`` iterates to the coordinates analysed, e.g. an angle θ to
        ``(cos 2πθ, sin 2πθ)``; default the state itself.
    observable, rel_tol, max_period, lyapunov_threshold, k_threshold, seed
        See :func:`classify_motion`.

    Returns
    -------
    MotionRun
    """
    orbit = iterate_map(fmap, x0, params, transient=transient, record=record)
    estimate = None
    if lyapunov:
        estimate = lyapunov_map(
            fmap,
            x0,
            params,
            iterations=record,
            transient=transient,
            jacobian=jacobian,
            method=lyapunov_method,
            scale=_size_floor(orbit.size, orbit.strobes),
            seed=seed,
        )
    observed = orbit.strobes if observe is None else np.asarray(observe(orbit.strobes), float)
    motion = classify_motion(
        observed,
        lyapunov=estimate,
        strobe_period=1.0,
        rel_tol=rel_tol,
        max_period=max_period,
        observable=observable,
        k_threshold=k_threshold,
        lyapunov_threshold=lyapunov_threshold,
        seed=seed,
    )
    return MotionRun(motion=motion, orbit=orbit)
