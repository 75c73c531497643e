"""Section descriptors, the tooth-lock test and the rule telling fault noise from chaotic noise.

Both kinds of "noise" of the seed paper's DBSCAN picture are points off the period cluster; what
tells them apart is **recurrence** and **predictability**.  A steady cracked pinion is a
periodic motion: strobed once per mesh period with z₁ strobes per pinion revolution, the same
tooth comes back to the same off-attractor position once per revolution (or every P revolutions
when the healthy motion is itself period-k, P = lcm(k, z₁)/z₁) — the section is *tooth-locked*.
Chaotic scatter never comes back; it is deterministic over a step (the successor of a point is
predictable from its nearest neighbour in a delay embedding, which i.i.d. measurement noise is
not) but unpredictable over many steps (nearby states separate exponentially), whereas a
quasi-periodic torus stays predictable.  Per section (normalised units,
:mod:`gearfault.diagnosis.scaling`):

``recurrence``
    ``min over m = 1 … M`` of ``RMS_i |u_{i+m z₁} − u_i| / (√2 · RMS spread)``: 0 for a motion
    that repeats every m revolutions, ≈ 1 for unrelated points, 0.6–1 for the chaotic sections
    of the gear pair.  Without z₁ the lags are 1 … M strobes.
``determinism``
    Prediction error ratio at horizon 1 (:func:`predictability`): 0 for exact recurrence,
    0.1–0.4 for the pair's chaos and tori, ≈ 1 for measurement noise.
``divergence``
    How much of the one-step predictability is lost by horizon H = 2 z₁ strobes (2
    revolutions; 42 strobes without z₁, at most an eighth of the record):
    ``(r_H − r_1) / (1 − r_1)`` with ``r_h`` the prediction error ratio at horizon h — ≈ 0 for a
    torus (still predictable) and for noise-dominated sections (never predictable), → 1 for
    chaos (nearby states have separated).
``revolution_period``
    The smallest m whose recurrence error is within 1.5× (+1e-6) of the best: the averaging
    period P.
``strobe_period``
    The smallest lag L ≤ M z₁ strobes that z₁ does not divide at which the section recurs
    exactly (recurrence error ≤ :data:`EXACT_RECURRENCE`), 0 if none.  A crack makes the
    excitation repeat once per revolution, so a cracked pinion's steady motion can only
    repeat after whole revolutions; exact recurrence at another lag is a healthy period-L
    motion (its period need not divide the averaging period, e.g. 10 mesh periods against
    P z₁ = 42).
``noise``
    From the within-phase scatter (phase = strobe index mod P·z₁): the RMS norm of the standard
    error of a phase-averaged point — the measurement noise after synchronous averaging (0 when
    there are fewer than two revolutions).

**Tooth-lock test** (:class:`AveragedSection`): one-way analysis of variance of the points by
phase, ``F = (SS_between / d(P·z₁ − 1)) / (SS_within / d(n − P·z₁))``; under "no tooth-locked
structure + white measurement noise" F follows Fisher's F distribution with those degrees of
freedom, and the section is tooth-locked when F exceeds its 1 − 10⁻³ quantile.  A section
averaged over P ≥ 2 revolutions is tested once more on its **one-revolution profile** (the
phase means averaged over the P revolutions, tooth by tooth; :func:`revolution_profile_locked`):
a crack repeats every revolution, a healthy orbit that comes back only after P revolutions
need not.

**Chaos rule** (:class:`ChaosRule`): chaotic ⇔ ``recurrence > τ_r`` and ``determinism < τ_d``
and ``divergence > τ_h``.  Exact recurrence (a regular section, faulty or not) fails the first
test; measurement noise on a regular section has no recurrence either but fails the second; a
torus fails the third.  The thresholds are fitted on training sections by maximising the
accuracy of the chaotic-vs-regular call over the sections (every section weighs alike, as its
points do in the per-point scores) over a grid of midpoints between the training values,
taking the centre of the optimal set; without chaotic (or without regular) training sections
the defaults (0.3, 0.6, 0.35) stand.  (Until session 12 the criterion was the balanced
accuracy, which in a set of 86 chaotic and 170 regular sections weighed a chaotic section
twice a regular one: it traded two regular sections called chaotic for one chaotic section
recognised, and the per-point macro F1 of grouped cross-validation was 0.913 against 0.927.)
The chaos probability is the product of three logistic functions of the margins (in logit
units for the recurrence, log units for the ratios).

**Periodic through noise** (:attr:`SectionDescriptors.periodic_through_noise`, since session
13): the three descriptors are scale-free, so measurement noise at a fifth of a section's
spread (a deep crack's period-21 section, whose teeth lie close together) can give a
recurrence, a determinism and a divergence that pass the thresholds.  Such a section is
tooth-locked and what its phase means leave is i.i.d. noise (residual determinism at or above
:func:`noise_residual_floor`, the ratio's 10⁻³ quantile for i.i.d. noise); it is never called
chaotic.  Chaos forced once per revolution is tooth-locked too, but its residuals remain
deterministic.  The thresholds are still fitted on the descriptors of every training section:
fitting them with these sections left out let the margins widen into the room they vacate
(grouped cross-validation 0.927 → 0.924 point macro F1).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np
from numpy.typing import NDArray

from gearfault.diagnosis.scaling import FIXED_POINT_TOLERANCE

__all__ = [
    "DEFAULT_DETERMINISM_THRESHOLD",
    "DEFAULT_DIVERGENCE_THRESHOLD",
    "DEFAULT_RECURRENCE_THRESHOLD",
    "EXACT_RECURRENCE",
    "LOCK_SIGNIFICANCE",
    "NOISE_RESIDUAL_SIGMAS",
    "SUBPERIOD_SIGNIFICANCE",
    "TORUS_MAP_BIAS_NEIGHBOURS",
    "TORUS_MAP_NEIGHBOURS",
    "TORUS_MAP_THRESHOLD",
    "AveragedSection",
    "ChaosRule",
    "SectionDescriptors",
    "average_by_phase",
    "determinism",
    "fit_chaos_rule",
    "fit_share_threshold",
    "noise_residual_floor",
    "predictability",
    "recurrence_errors",
    "relaxation_centre",
    "section_descriptors",
    "strobe_period",
    "symmetric_subperiod",
    "torus_map_statistic",
]

FloatArray = NDArray[np.float64]

DEFAULT_RECURRENCE_THRESHOLD = 0.3
DEFAULT_DETERMINISM_THRESHOLD = 0.6
DEFAULT_DIVERGENCE_THRESHOLD = 0.35
LOCK_SIGNIFICANCE = 1e-3
"""False-lock probability of the tooth-lock F test on a section without tooth structure."""
SUBPERIOD_SIGNIFICANCE = 1e-3
"""Default significance of the sub-period test (:func:`symmetric_subperiod`), the tooth-lock
test's level.  The test clears a crack (a tooth-locked section whose residue classes agree is a
healthy period-k motion), so a larger level clears fewer noisy cracks and refuses more healthy
period-k motions seen through noise.  0.05 was measured in session 18 and not made the
default: on the reference set's noisy copies it found 1, 1 and 2 more of the 35 faulty
sections at 40, 30 and 20 dB with no healthy one called faulty, but over 25 fresh draws of
each held-out recipe it found 34 more of 1 628 noisy q ≥ 1 mm cracks (49.3 → 51.4 %) at 9
more of 2 050 noisy false alarms (1.6 → 2.05 %), and 3 and 1 more false alarms on the clean
depth and operating draws."""
PROFILE_SIGNIFICANCE = 0.05
"""Significance of the one-revolution profile test (:func:`revolution_profile_locked`).  The
test vetoes a crack, so the error to keep rare is a crack's profile found flat: a section is
cleared only when its profile is not even weakly significant.  On the reference set's noisy
copies (40 and 30 dB, two noise seeds each) the labelled faulty sections it applies to reach
p = 0.013 (run 161, 2 mm, 30 dB), which rules out the tooth-lock test's 10⁻³ and 10⁻²."""
TORUS_MAP_NEIGHBOURS = 10
"""Neighbours of each point's local fit in the strobe-map test (:func:`torus_map_statistic`)."""
TORUS_MAP_BIAS_NEIGHBOURS = 6
"""Neighbours of other phases whose mean residual is each residual's bias in the strobe-map
test (with 10 the healthy tori's tail was longer: 5 of the 265 above the threshold)."""
TORUS_MAP_THRESHOLD = 4.0
"""The strobe-map statistic above which a quasi-periodic torus is cracked.  The statistic has no
known null (neighbouring residuals share a point, and the local fit's error is not white), so
the threshold is measured, on newly drawn sets of the training recipe only (50 × 256 runs,
seeds 830 000 001–830 000 050; "Session 19" of docs/notes/diagnosis.md): of the 265 healthy
tori the diagnosers judge as tori and the HDBSCAN model calls healthy, 2 lie above it (both
near a 1 : z₁ resonance, the largest at 30), 6 above 3.5 and 8 above 3; of the 79 such
cracked tori (q ≥ 1 mm, labelled faulty) 23 lie above it."""
EXACT_RECURRENCE = 0.02
"""Recurrence error at or below which a section repeats exactly (RK4 strobes of a periodic
motion: ~1e-13; the pair's quasi-periodic tori: 0.06–0.3; noise-dominated sections: ≈ 1)."""
NOISE_RESIDUAL_SIGMAS = 3.0
"""How far below 1, in standard deviations 1/√n, the residual determinism of i.i.d. noise
reaches (:func:`noise_residual_floor`)."""
RELAXATION_FORCED_PHASES = 4
"""Phases of a cracked revolution left out of the relaxation fit (:func:`relaxation_centre`):
the farthest phase and the three before it, while the cracked tooth is in mesh (the pair's
total contact ratio is ≈ 3; the deviation grows over them and decays after)."""
RELAXATION_ORDER = 2
"""Order of the vector recurrence fitted to the relaxing phases: two modes of the 12-state
model seen in two coordinates (order 1 fits one mode and was worse on the reference set)."""
_CLIP = 1e-6


def noise_residual_floor(n_points: int) -> float:
    """Lowest residual determinism still read as i.i.d. measurement noise: ``1 − 3/√n``.

    For n i.i.d. Gaussian points in the plane, phase-averaged over 21 phases, the one-step
    prediction error ratio of the residuals has median 1.00 and standard deviation 1.00/√n
    (Monte Carlo, 3 000–20 000 sections at n = 210 … 1680); its 10⁻³ quantile is 0.803 /
    0.867 / 0.903 / 0.932 at n = 210 / 420 / 840 / 1680, where this floor is 0.793 / 0.854 /
    0.896 / 0.927 (so fewer than 10⁻³ of periodic-plus-noise sections fall below it).

    Parameters
    ----------
    n_points : int
        Points in the section.
    """
    return 1.0 - NOISE_RESIDUAL_SIGMAS / math.sqrt(max(int(n_points), 1))


@dataclass(frozen=True)
class SectionDescriptors:
    """Scale-free descriptors of one section (module docstring).

    Attributes
    ----------
    n_points : int
        Points in the section.
    spread : float
        RMS distance of the points from their centroid [normalised units].
    recurrence : float
        Best revolution-lag recurrence error [dimensionless, ≥ 0].
    revolution_period : int
        Averaging period P [revolutions] (or strobes without z₁).
    determinism : float
        Prediction error ratio at horizon 1 [dimensionless, ≥ 0].
    divergence : float
        Predictability lost between horizon 1 and H [dimensionless, ≥ 0].
    noise : float
        Standard error of a phase-averaged point [normalised units].
    lock_statistic : float
        The tooth-lock F statistic (``inf`` for noise-free structure, ``nan`` without
        averaging).
    tooth_locked : bool
        F above its 1 − 10⁻³ quantile.
    fixed_point : bool
        All points coincide to round-off (spread ≤ 1e-9): a period-1 motion seen at its own
        period.
    residual_determinism : float
        Determinism of the within-phase residuals (points minus their phase mean, in strobe
        order): ≈ 1 when they are measurement noise (a periodic motion seen through noise),
        small when they drift deterministically (a torus whose phase means are no states).
    strobe_period : int
        Smallest exact-recurrence lag that is not a whole number of revolutions [strobes];
        0: none (module docstring).
    """

    n_points: int
    spread: float
    recurrence: float
    revolution_period: int
    determinism: float
    divergence: float
    noise: float
    lock_statistic: float
    tooth_locked: bool
    fixed_point: bool
    residual_determinism: float = 1.0
    strobe_period: int = 0

    @property
    def noise_residual_margin(self) -> float:
        """How far the residual determinism lies above :func:`noise_residual_floor`, in
        standard deviations 1/√n of the ratio for i.i.d. noise (negative below it)."""
        n = max(int(self.n_points), 1)
        return (self.residual_determinism - noise_residual_floor(n)) * math.sqrt(n)

    @property
    def periodic_through_noise(self) -> bool:
        """Tooth-locked, and what the phase means leave is i.i.d. noise (residual
        determinism ≥ :func:`noise_residual_floor`): a motion that repeats every P
        revolutions, seen through measurement noise — never chaotic (:class:`ChaosRule`)."""
        return self.tooth_locked and self.noise_residual_margin >= 0.0

    def as_dict(self) -> dict[str, float]:
        """The descriptors as ``{name: value}``."""
        return {k: float(v) for k, v in asdict(self).items()}


def recurrence_errors(u: FloatArray, lags: list[int]) -> FloatArray:
    """``RMS |u_{i+L} − u_i| / (√2 · RMS spread)`` for every lag L (``nan`` if L ≥ n)."""
    n = u.shape[0]
    spread2 = float(np.mean(np.sum((u - u.mean(axis=0)) ** 2, axis=1)))
    out = np.full(len(lags), np.nan)
    for k, lag in enumerate(lags):
        if 0 < lag < n:
            d2 = np.mean(np.sum((u[lag:] - u[:-lag]) ** 2, axis=1))
            out[k] = math.sqrt(d2 / (2.0 * spread2)) if spread2 > 0 else 0.0
    return out


def predictability(
    u: FloatArray, embedding: int = 3, horizons: tuple[int, ...] = (1,)
) -> FloatArray:
    """Nearest-neighbour prediction error ratio at each horizon h (module docstring).

    For every point of a delay embedding of ``embedding`` consecutive points, its nearest
    neighbour in the embedding; the error at horizon h is the distance between the two points
    h strobes later.  Returned per horizon: median error / median distance between points h
    strobes after embedding vectors half a record apart.  1.0 (no evidence) for every horizon
    when the section is too short (fewer than ``embedding + max(h) + 3`` points).
    """
    from scipy.spatial import cKDTree

    n = u.shape[0]
    h_max = max(horizons)
    m = n - (embedding - 1) - h_max
    if m < 4:
        return np.ones(len(horizons))
    emb = np.hstack([u[embedding - 1 - k : embedding - 1 - k + m] for k in range(embedding)])
    _, idx = cKDTree(emb).query(emb, k=2)
    nn = np.where(idx[:, 0] == np.arange(m), idx[:, 1], idx[:, 0])
    out = np.empty(len(horizons))
    base = embedding - 1 + np.arange(m)
    for j, h in enumerate(horizons):
        a = u[base + h]
        b = u[embedding - 1 + nn + h]
        err = np.sqrt(np.sum((a - b) ** 2, axis=1))
        far = np.sqrt(np.sum((a - np.roll(a, m // 2, axis=0)) ** 2, axis=1))
        ref = float(np.median(far))
        out[j] = float(np.median(err) / ref) if ref > 0 else 0.0
    return out


def determinism(u: FloatArray, embedding: int = 3) -> float:
    """One-step prediction error ratio (:func:`predictability` at horizon 1)."""
    return float(predictability(u, embedding, (1,))[0])


@dataclass(frozen=True, eq=False)
class AveragedSection:
    """A section averaged over its revolutions, phase by phase.

    Attributes
    ----------
    points : ndarray, shape (n_phases, d)
        Mean position of every phase [normalised units].
    phase : ndarray of int, shape (n,)
        Phase index of every original point (its row in ``points``).
    counts : ndarray of int, shape (n_phases,)
        Points averaged into every phase.
    noise : float
        Standard error of an averaged point (RMS norm over coordinates) [normalised units].
    lock_statistic : float
        One-way ANOVA F of the points by phase (``nan`` without averaging).
    tooth_locked : bool
        F above its 1 − ``LOCK_SIGNIFICANCE`` quantile.
    within_variance : float
        Pooled within-phase variance per coordinate (the noise variance of one point)
        [normalised units²].
    within_dof : int
        Its degrees of freedom, d (n − n_phases).
    """

    points: FloatArray
    phase: NDArray[np.int64]
    counts: NDArray[np.int64]
    noise: float
    lock_statistic: float = float("nan")
    tooth_locked: bool = False
    within_variance: float = 0.0
    within_dof: int = 0

    @property
    def averaged(self) -> bool:
        """True when at least one phase averages several points."""
        return bool(np.any(self.counts > 1))


def average_by_phase(u: FloatArray, period: int | None) -> AveragedSection:
    """Average the points with the same phase ``i mod period`` (synchronous averaging).

    With ``period`` None, or fewer than two full periods, nothing is averaged and the noise is
    unknown (0).  Also computes the tooth-lock F statistic (module docstring).
    """
    from scipy.stats import f as fisher

    n, d = u.shape
    if period is None or period < 1 or n < 2 * period:
        return AveragedSection(
            u.copy(), np.arange(n, dtype=np.int64), np.ones(n, dtype=np.int64), 0.0
        )
    phase = np.arange(n, dtype=np.int64) % period
    counts = np.bincount(phase, minlength=period).astype(np.int64)
    sums = np.zeros((period, d))
    np.add.at(sums, phase, u)
    means = sums / counts[:, None]
    resid = u - means[phase]
    dof = max(n - period, 1)
    ss_w_coord = np.sum(resid**2, axis=0)
    sigma = np.sqrt(ss_w_coord / dof)
    noise = float(np.sqrt(np.sum(sigma**2)) / math.sqrt(n / period))
    ss_w = float(np.sum(ss_w_coord))
    df_w = d * dof
    if period < 2:
        return AveragedSection(
            means, phase, counts, noise, within_variance=ss_w / df_w, within_dof=df_w
        )
    grand = u.mean(axis=0)
    ss_b = float(np.sum(counts[:, None] * (means - grand) ** 2))
    df_b = d * (period - 1)
    scale = float(np.mean(np.sum((u - grand) ** 2, axis=1)))
    if ss_w <= (FIXED_POINT_TOLERANCE**2) * max(scale, 1e-300) * n:
        stat = math.inf if ss_b > (FIXED_POINT_TOLERANCE**2) * max(scale, 1e-300) * n else 0.0
    else:
        stat = (ss_b / df_b) / (ss_w / df_w)
    locked = bool(stat > float(fisher.isf(LOCK_SIGNIFICANCE, df_b, df_w)))
    return AveragedSection(means, phase, counts, noise, float(stat), locked, ss_w / df_w, df_w)


def symmetric_subperiod(
    avg: AveragedSection,
    teeth: int | None,
    tolerance: float,
    significance: float = SUBPERIOD_SIGNIFICANCE,
) -> int | None:
    """The smallest cyclic sub-period k ≥ 2 of an averaged revolution that z₁ does not divide.

    A crack breaks the symmetry between the teeth, so the averaged revolution of a cracked
    pinion maps onto itself only under shifts by multiples of z₁, while a healthy period-k
    motion (z₁ ∤ k) maps onto itself under a shift by k.  Sub-period k is accepted when the
    phase means of one residue class (phase mod k) agree: their spread about the class means
    is not significant against the within-phase noise (F test at ``significance``), or every
    phase lies within ``tolerance`` of its class mean (noise-free data).

    Parameters
    ----------
    avg : AveragedSection
        The section averaged over its phases, in strobe order.
    teeth : int or None
        Strobes per pinion revolution, z₁ (None: no test).
    tolerance : float
        Radius within which the phases of one residue class count as one state [the units of
        ``avg.points``].
    significance : float
        Probability, in (0, 1), that a healthy period-k section seen through white noise is
        not accepted as one (default :data:`SUBPERIOD_SIGNIFICANCE`, 10⁻³).

    Returns
    -------
    int or None
        The sub-period, or None when no k is accepted.
    """
    _check_significance(significance)
    pts, counts = avg.points, avg.counts
    n, d = pts.shape
    if teeth is None or n < 4:
        return None
    for k in range(2, n):
        if n % k or k % teeth == 0:
            continue
        cls = np.arange(n) % k
        w = counts.astype(np.float64)
        sums = np.zeros((k, d))
        np.add.at(sums, cls, pts * w[:, None])
        weight = np.bincount(cls, weights=w, minlength=k)
        centre = sums / weight[:, None]
        dev2 = np.sum((pts - centre[cls]) ** 2, axis=1)
        if float(np.sqrt(dev2.max())) <= tolerance:
            return k
        if avg.within_variance > 0 and avg.within_dof > 0:
            if not _beyond_noise(avg, float(np.sum(w * dev2)), d * (n - k), significance):
                return k
    return None


def _check_significance(significance: float) -> None:
    if not 0.0 < significance < 1.0:
        raise ValueError(f"significance = {significance} must lie in (0, 1)")


def _beyond_noise(avg: AveragedSection, weighted_ss: float, df: int, significance: float) -> bool:
    """Whether a structure's noise-weighted sum of squares ``weighted_ss`` (``df`` degrees of
    freedom, in units where one point's noise variance is ``avg.within_variance``) exceeds what
    the within-phase noise explains: ``F = (weighted_ss / df) / s_w²`` above the 1 −
    ``significance`` quantile of F(df, ``avg.within_dof``)."""
    from scipy.stats import f as fisher

    stat = weighted_ss / df / avg.within_variance
    return stat > float(fisher.isf(significance, df, avg.within_dof))


def revolution_profile_locked(
    avg: AveragedSection,
    teeth: int,
    tolerance: float,
    significance: float = PROFILE_SIGNIFICANCE,
) -> bool:
    """Whether the one-revolution profile of a section averaged over P ≥ 2 revolutions is
    tooth-locked.

    A crack excites the pair once per pinion revolution, at the same tooth, so a cracked
    pinion's section carries structure that repeats every revolution, whatever else the
    motion does: its *profile* — the mean over the P revolutions of the averaged period of
    each tooth's phase means — shows the cracked tooth.  A healthy motion that comes back only
    after P ≥ 2 revolutions (a long-period orbit or a torus that the tooth-lock test finds
    locked at P·z₁ phases) need not: when its P states at one tooth spread evenly around the
    orbit, as on a rotation-like torus, their mean is nearly the same at every tooth (a
    generic long orbit's profile need not be flat; it is then not cleared).  With ``m_pj``
    the mean of the ``c_pj`` points of phase p·z₁ + j, the profile is
    ``t_j = (1/P) Σ_p m_pj``, whose measurement-noise variance is ``σ² v_j`` with
    ``v_j = (1/P²) Σ_p 1/c_pj``; the test statistic is
    ``F = (Σ_j |t_j − t̄|² / v_j / d(z₁ − 1)) / s_w²``, ``t̄`` the ``1/v_j``-weighted mean of the
    profile and ``s_w²`` the pooled within-phase variance of the P·z₁ phases.  For a section
    that repeats exactly after P revolutions, seen through white noise, and has no structure
    that repeats every revolution, F follows Fisher's F distribution with (d(z₁ − 1),
    ``avg.within_dof``) degrees of freedom (approximately when the coordinates' noise levels
    differ); locked when above its 1 − ``significance`` quantile.  A section that does not
    repeat exactly after P revolutions (a torus, an orbit whose period P·z₁ does not divide)
    has its orbit's mismatch in ``s_w²`` as well, which makes the test less sensitive.

    Parameters
    ----------
    avg : AveragedSection
        The section averaged over its P·z₁ phases, in strobe order (P ≥ 1).
    teeth : int
        Strobes per pinion revolution, z₁ (≥ 2; the number of phases must be a multiple).
    tolerance : float
        Radius within which the profile counts as one state [the units of ``avg.points``]:
        when no tooth's profile point is further than this from ``t̄``, the profile is not
        locked whatever F says (and without within-phase noise this alone decides).
    significance : float
        Probability, in (0, 1), that a profile without tooth structure is found locked
        (default :data:`PROFILE_SIGNIFICANCE`).

    Returns
    -------
    bool
        True when the one-revolution profile shows tooth structure beyond the noise.

    Examples
    --------
    A healthy orbit that repeats after 4 revolutions of z₁ = 21 strobes, turning 5/84 of a
    turn per strobe on a circle, has a flat profile: each tooth sees four states a quarter
    turn apart.  A kick on one tooth every revolution shows.

    >>> import numpy as np
    >>> rng = np.random.default_rng(0)
    >>> angle = 2 * np.pi * 5 * np.arange(420) / 84
    >>> orbit = 0.03 * np.column_stack([np.cos(angle), np.sin(angle)])
    >>> avg = average_by_phase(orbit + 1e-3 * rng.standard_normal((420, 2)), 84)
    >>> avg.tooth_locked, revolution_profile_locked(avg, 21, 1e-3)
    (True, False)
    >>> orbit[np.arange(420) % 21 == 5] += 0.01
    >>> avg = average_by_phase(orbit + 1e-3 * rng.standard_normal((420, 2)), 84)
    >>> revolution_profile_locked(avg, 21, 1e-3)
    True
    """
    pts = np.asarray(avg.points, dtype=np.float64)
    n, d = pts.shape
    if teeth < 2 or n % teeth:
        raise ValueError(f"teeth = {teeth} must be ≥ 2 and divide the number of phases ({n})")
    _check_significance(significance)
    revolutions = n // teeth
    means = pts.reshape(revolutions, teeth, d)  # phase p·z₁ + j → [p, j]
    counts = avg.counts.astype(np.float64).reshape(revolutions, teeth)
    profile = means.mean(axis=0)
    weight = revolutions**2 / np.sum(1.0 / counts, axis=0)  # 1 / v_j
    centre = np.sum(profile * weight[:, None], axis=0) / weight.sum()
    dev2 = np.sum((profile - centre) ** 2, axis=1)
    if float(np.sqrt(dev2.max())) <= tolerance:
        return False
    if avg.within_variance <= 0 or avg.within_dof <= 0:
        return True  # noise-free (or unaveraged) and a tooth beyond the tolerance
    return _beyond_noise(avg, float(np.sum(weight * dev2)), d * (teeth - 1), significance)


def relaxation_centre(
    phase_means: FloatArray,
    forced_phases: int = RELAXATION_FORCED_PHASES,
    order: int = RELAXATION_ORDER,
) -> FloatArray | None:
    """The healthy orbit's state, estimated from how a cracked revolution relaxes towards it.

    Once the cracked tooth has left the mesh, the pair runs on healthy teeth, and a
    perturbation of the healthy mesh-periodic orbit evolves from one mesh strobe to the next
    by that orbit's linearised one-period map (its monodromy matrix), the same at every
    tooth.  The averaged revolution's phases after the crack therefore obey an affine
    recurrence ``p_{j+order} = A_1 p_{j+order-1} + … + A_order p_j + c`` whose fixed point
    ``(I − ΣA)⁻¹ c`` is the healthy orbit's strobe state — which the section never shows: the
    phases relax towards it but a deep crack keeps every phase off it (on the committed sets
    the section's median lies a median 0.64–1.9 Eps from the simulated healthy twin's state,
    this estimate 0.25–0.53 Eps; ``docs/notes/diagnosis.md``, session 16).  The recurrence is
    fitted by least squares over the phases from the one after the farthest phase (from the
    median) on, leaving out the farthest and the ``forced_phases − 1`` before it, while the
    cracked tooth meshes.

    Parameters
    ----------
    phase_means : ndarray, shape (z, d)
        The averaged revolution in strobe order (one row per tooth phase) [normalised units].
    forced_phases : int
        Phases left out, the farthest and those just before it (≥ 1).
    order : int
        Order of the vector recurrence (≥ 1).

    Returns
    -------
    ndarray, shape (d,), or None
        The estimated state [the units of ``phase_means``]; None when the relaxing phases
        determine no recurrence of order ≤ ``order`` (fewer equations than unknowns, or rank-
        deficient least squares at every order, e.g. phases on one straight line), or when the
        highest order they determine is not stable (a spectral radius ≥ 1 of its companion
        matrix: nothing to relax to; no lower order is tried then), or when the phases do not
        approach the fitted fixed point (the last phase of the fit no nearer to it than the
        farthest phase: a spurious fit, not a relaxation).  A relaxation of a single
        mode determines no order-2 recurrence (the order-2 system is rank-deficient); order 1
        then fits it exactly.

    Examples
    --------
    A perturbation decaying by 0.8 and turning by 30° per strobe about (0.1, −0.2):

    >>> import numpy as np
    >>> turn = 0.8 * np.array([[np.cos(0.52), -np.sin(0.52)], [np.sin(0.52), np.cos(0.52)]])
    >>> dev = [np.array([1.0, 0.0])]
    >>> for _ in range(20):
    ...     dev.append(turn @ dev[-1])
    >>> means = np.array([0.1, -0.2]) + np.array(dev)
    >>> np.round(relaxation_centre(means), 9)
    array([ 0.1, -0.2])
    """
    p = np.asarray(phase_means, dtype=np.float64)
    if p.ndim != 2 or forced_phases < 1 or order < 1:
        raise ValueError(
            f"phase_means must be 2-D (got shape {p.shape}), forced_phases ({forced_phases}) "
            f"and order ({order}) ≥ 1"
        )
    n, d = p.shape
    free_count = n - forced_phases
    if free_count < 1:
        return None
    farthest = int(np.argmax(np.sum((p - np.median(p, axis=0)) ** 2, axis=1)))
    free = p[(farthest + 1 + np.arange(free_count)) % n]  # in time order, after the crack
    for k in range(order, 0, -1):  # a lower order when the phases determine no higher one
        equations = free_count - k
        if equations < k * d + 1:
            continue
        lagged = [free[k - 1 - q : k - 1 - q + equations] for q in range(k)]
        design = np.column_stack([*lagged, np.ones(equations)])
        coef, _, rank, _ = np.linalg.lstsq(design, free[k:], rcond=None)
        if rank < design.shape[1]:
            continue
        centre = _stable_fixed_point([coef[q * d : (q + 1) * d].T for q in range(k)], coef[k * d])
        if centre is None:
            return None
        # a relaxation approaches its fixed point: the last free phase must lie nearer to it
        # than the farthest phase (on the committed sets at most 0.94 of the farthest's distance)
        reach = np.sum((p[[farthest, (farthest + free_count) % n]] - centre) ** 2, axis=1)
        return centre if reach[1] < reach[0] else None
    return None  # e.g. phases on one straight line: no recurrence is determined


def _stable_fixed_point(maps: list[FloatArray], offset: FloatArray) -> FloatArray | None:
    """Fixed point of ``p_{j+k} = Σ_q maps[q] p_{j+k-1-q} + offset``, None unless stable."""
    d, k = offset.size, len(maps)
    companion = np.zeros((k * d, k * d))
    companion[:d] = np.hstack(maps)
    companion[d:, :-d] = np.eye((k - 1) * d)
    if float(np.max(np.abs(np.linalg.eigvals(companion)))) >= 1.0:
        return None  # also covers a singular I − ΣA: det(I − ΣA) = 0 ⇔ eigenvalue 1
    return np.asarray(np.linalg.solve(np.eye(d) - sum(maps), offset), dtype=np.float64)


def strobe_period(u: FloatArray, strobes_per_revolution: int, max_revolution_lag: int = 8) -> int:
    """The smallest lag that is not a multiple of z₁ at which ``u`` recurs exactly.

    Parameters
    ----------
    u : ndarray, shape (n, d)
        Normalised section points in strobe order.
    strobes_per_revolution : int
        z₁.
    max_revolution_lag : int
        Lags up to this many revolutions (and at most 2n/3 strobes) are tried.

    Returns
    -------
    int
        The lag [strobes] whose recurrence error (:func:`recurrence_errors`) is at most
        :data:`EXACT_RECURRENCE`, or 0 when there is none.
    """
    z = int(strobes_per_revolution)
    n = u.shape[0]
    lags = [k for k in range(1, max_revolution_lag * z + 1) if k % z and k <= (2 * n) // 3]
    if not lags:
        return 0
    hits = np.flatnonzero(recurrence_errors(u, lags) <= EXACT_RECURRENCE)
    return int(lags[int(hits[0])]) if hits.size else 0


def torus_map_statistic(
    u: FloatArray,
    strobes_per_revolution: int,
    neighbours: int = TORUS_MAP_NEIGHBOURS,
    bias_neighbours: int = TORUS_MAP_BIAS_NEIGHBOURS,
) -> float:
    """Whether the strobe-to-strobe map of a section differs by tooth: the strobe-map test.

    A healthy gear maps its state from one mesh strobe to the next by the same map at every
    tooth; a crack changes the map while the cracked tooth meshes, once per revolution.  On a
    quasi-periodic torus, whose phase means are no states (so the tooth-lock test does not
    apply), this is what a crack leaves.  Each point's successor is predicted by a local linear
    fit over its ``neighbours`` nearest points (any phase; the fit is along their principal
    direction, the torus being a curve in the section); each one-step residual is then reduced
    by the mean residual of its ``bias_neighbours`` nearest points of other phases (among its
    4 × ``bias_neighbours`` + 1 nearest points), which removes the fit's own position-dependent
    error; the statistic is the one-way analysis-of-variance F of these residuals by phase
    (strobe index mod z₁).

    Parameters
    ----------
    u : ndarray, shape (n, d)
        Normalised section points in strobe order [normalised units].
    strobes_per_revolution : int
        z₁ (≥ 2).
    neighbours : int
        Points per local fit (≥ 2).
    bias_neighbours : int
        Points per bias estimate (≥ 1).

    Returns
    -------
    float
        F [dimensionless]: about 1 or below when the map is the same at every tooth (its null
        distribution is not Fisher's; see :data:`TORUS_MAP_THRESHOLD`); ``nan`` when the section
        has fewer steps (a point and its successor) than 3 z₁, ``neighbours`` + 2 or
        4 × ``bias_neighbours`` + 2; ``inf`` when the residuals vanish within every phase (to
        round-off) but not between phases.
    """
    from scipy.spatial import cKDTree

    z, k, kb = int(strobes_per_revolution), int(neighbours), int(bias_neighbours)
    if z < 2:
        raise ValueError(f"strobes_per_revolution = {strobes_per_revolution!r} must be ≥ 2")
    if k < 2:
        raise ValueError(f"neighbours = {neighbours!r} must be ≥ 2")
    if kb < 1:
        raise ValueError(f"bias_neighbours = {bias_neighbours!r} must be ≥ 1")
    points = np.asarray(u, dtype=np.float64)
    if points.ndim != 2:
        raise ValueError(f"u must have shape (n, d), got {points.shape}")
    x, y = points[:-1], points[1:]
    m = x.shape[0]
    if m < max(3 * z, k + 2, 4 * kb + 2):
        return float("nan")
    tree = cKDTree(x)
    _, idx = tree.query(x, k=k + 1)
    # the k nearest other points: the point itself (or, among duplicates, the farthest) dropped
    own = idx == np.arange(m)[:, None]
    order = np.argsort(own, axis=1, kind="stable")
    nb = np.take_along_axis(idx, order, axis=1)[:, :k]
    offsets = x[nb] - x[:, None, :]
    centred = offsets - offsets.mean(axis=1, keepdims=True)
    _, vectors = np.linalg.eigh(np.einsum("mki,mkj->mij", centred, centred))
    s = np.einsum("mki,mi->mk", offsets, vectors[:, :, -1])
    targets = y[nb]
    s_mean = s.mean(axis=1, keepdims=True)
    y_mean = targets.mean(axis=1)
    ds = s - s_mean
    var = np.sum(ds**2, axis=1)
    cov = np.einsum("mk,mki->mi", ds, targets - y_mean[:, None, :])
    slope = np.divide(cov, var[:, None], out=np.zeros_like(cov), where=var[:, None] > 0)
    resid = y - (y_mean - slope * s_mean)
    phase = np.arange(m) % z
    _, wide = tree.query(x, k=4 * kb + 1)
    other = (wide != np.arange(m)[:, None]) & (phase[wide] != phase[:, None])
    take = other & (np.cumsum(other, axis=1) <= kb)
    count = take.sum(axis=1)
    bias = np.einsum("mq,mqi->mi", take.astype(np.float64), resid[wide])
    bias = np.divide(bias, count[:, None], out=np.zeros_like(bias), where=count[:, None] > 0)
    # the tooth-lock test's analysis of variance, applied to the residuals
    return average_by_phase(resid - bias, z).lock_statistic


def _horizon(n: int, strobes_per_revolution: int | None) -> int:
    h = 2 * strobes_per_revolution if strobes_per_revolution else 42
    return max(1, min(h, n // 8))


def section_descriptors(
    u: FloatArray,
    strobes_per_revolution: int | None,
    *,
    max_revolution_lag: int = 8,
    embedding: int = 3,
) -> tuple[SectionDescriptors, AveragedSection]:
    """Descriptors of one normalised section and its phase-averaged revolution.

    Parameters
    ----------
    u : ndarray, shape (n, d)
        Normalised section points in strobe order.
    strobes_per_revolution : int or None
        z₁ (mesh strobes per pinion revolution); None: no tooth structure (lags in strobes,
        no averaging).
    max_revolution_lag : int
        Largest lag M tried [revolutions, or strobes without z₁].
    embedding : int
        Delay-embedding dimension of the predictability tests.
    """
    n = u.shape[0]
    spread = float(np.sqrt(np.mean(np.sum((u - u.mean(axis=0)) ** 2, axis=1))))
    z = strobes_per_revolution
    if spread <= FIXED_POINT_TOLERANCE:
        avg = average_by_phase(u, z if z is not None else 1)
        desc = SectionDescriptors(n, spread, 0.0, 1, 0.0, 0.0, 0.0, float("nan"), False, True)
        return desc, avg
    step = z or 1
    lags = [m * step for m in range(1, max_revolution_lag + 1) if m * step <= (2 * n) // 3]
    if lags:
        errors = recurrence_errors(u, lags)
        best = float(np.nanmin(errors))
        m_best = int(np.flatnonzero(errors <= 1.5 * best + 1e-6)[0]) + 1
    else:
        best, m_best = 1.0, 1
    det, far = predictability(u, embedding, (1, _horizon(n, z)))
    div = max(0.0, float(far) - float(det)) / (1.0 - float(det)) if det < 1.0 else 0.0
    avg = average_by_phase(u, m_best * z if z else None)
    resid = u - avg.points[avg.phase]
    res_spread = float(np.sqrt(np.mean(np.sum(resid**2, axis=1))))
    res_det = determinism(resid, embedding) if res_spread > FIXED_POINT_TOLERANCE else 1.0
    period = strobe_period(u, z, max_revolution_lag) if z and z > 1 else 0
    desc = SectionDescriptors(
        n,
        spread,
        best,
        m_best,
        float(det),
        float(div),
        avg.noise,
        avg.lock_statistic,
        avg.tooth_locked,
        False,
        float(res_det),
        period,
    )
    return desc, avg


def _logistic(z: float) -> float:
    if z >= 0:
        return 1.0 / (1.0 + math.exp(-z))
    e = math.exp(z)
    return e / (1.0 + e)


def _logit(p: float) -> float:
    p = min(max(p, _CLIP), 1.0 - _CLIP)
    return math.log(p / (1.0 - p))


@dataclass(frozen=True)
class ChaosRule:
    """Chaotic ⇔ recurrence > τ_r and determinism < τ_d and divergence > τ_h, unless the
    section is a fixed point or periodic through noise (module docstring).

    Parameters
    ----------
    recurrence_threshold : float
        τ_r, in (0, 1.5).
    determinism_threshold : float
        τ_d, in (0, 1.5).
    divergence_threshold : float
        τ_h, in (0, 1.5).
    sharpness : float
        Slope s of the logistic confidence (> 0).
    """

    recurrence_threshold: float = DEFAULT_RECURRENCE_THRESHOLD
    determinism_threshold: float = DEFAULT_DETERMINISM_THRESHOLD
    divergence_threshold: float = DEFAULT_DIVERGENCE_THRESHOLD
    sharpness: float = 6.0

    def is_chaotic(self, desc: SectionDescriptors) -> bool:
        """The rule's decision for one section (never for a fixed point, nor for a section
        that is periodic through noise)."""
        if desc.fixed_point or desc.periodic_through_noise:
            return False
        return (
            desc.recurrence > self.recurrence_threshold
            and desc.determinism < self.determinism_threshold
            and desc.divergence > self.divergence_threshold
        )

    def probability(self, desc: SectionDescriptors) -> float:
        """Smooth chaos probability, consistent with :meth:`is_chaotic` at 0.5.

        For a section that is periodic through noise, at most 0.5 and falling as its
        residual determinism rises above the floor (at most 1.8 % at 2 standard deviations)."""
        if desc.fixed_point:
            return 0.0
        s = self.sharpness
        a = _logistic(s * (_logit(min(desc.recurrence, 1.0)) - _logit(self.recurrence_threshold)))
        b = _logistic(
            s * (math.log(self.determinism_threshold) - math.log(max(desc.determinism, _CLIP)))
        )
        c = _logistic(
            s * (math.log(max(desc.divergence, _CLIP)) - math.log(self.divergence_threshold))
        )
        p = a * b * c
        if desc.periodic_through_noise:
            # the veto's certainty: logistic in its margin, 2 per standard deviation (0.5 at
            # the floor)
            return min(p, 0.5) * 2.0 * (1.0 - _logistic(2.0 * desc.noise_residual_margin))
        return max(p, 0.5) if self.is_chaotic(desc) else min(p, 0.5)


def _midpoints(values: FloatArray, limit: int = 32) -> FloatArray:
    v = np.unique(values[np.isfinite(values)])
    if v.size == 0:
        return np.zeros(0)
    mids = np.concatenate(([v[0] * 0.5], 0.5 * (v[1:] + v[:-1]), [v[-1] * 1.5 + 1e-9]))
    if mids.size > limit:
        mids = np.quantile(mids, np.linspace(0, 1, limit))
    return mids


def _set(values: list[float], j: int, v: float) -> list[float]:
    out = list(values)
    out[j] = float(v)
    return out


def _calls(
    values: tuple[FloatArray, FloatArray, FloatArray],
    fixed: NDArray[np.bool_],
    t: list[float],
) -> NDArray[np.bool_]:
    rec, det, div = values
    return (rec > t[0]) & (det < t[1]) & (div > t[2]) & ~fixed


def _balanced(
    values: tuple[FloatArray, FloatArray, FloatArray],
    fixed: NDArray[np.bool_],
    y: NDArray[np.bool_],
    t: list[float],
) -> float:
    pred = _calls(values, fixed, t)
    return 0.5 * (float(np.mean(pred[y])) + float(np.mean(~pred[~y])))


def fit_chaos_rule(
    descriptors: list[SectionDescriptors], chaotic: NDArray[np.bool_], sharpness: float = 6.0
) -> tuple[ChaosRule, float]:
    """Fit τ_r, τ_d and τ_h on training sections (module docstring).

    The thresholds maximise the training accuracy of the chaos call (every section weighs
    alike); among the optimal ones each threshold goes to the centre of its optimal interval.

    Returns
    -------
    rule : ChaosRule
    balanced_accuracy : float
        Of the fitted rule on the training sections, its periodic-through-noise veto
        included (mean of the chaotic and the regular recall; nan when one class is absent
        and the defaults were kept).  The thresholds themselves are fitted on every section,
        vetoed or not (module docstring).
    """
    y = np.asarray(chaotic, dtype=bool)
    if y.all() or not y.any():
        return ChaosRule(sharpness=sharpness), float("nan")
    rec = np.array([d.recurrence for d in descriptors])
    det = np.array([d.determinism for d in descriptors])
    div = np.array([d.divergence for d in descriptors])
    fixed = np.array([d.fixed_point for d in descriptors])
    tr, td, th = _midpoints(rec), _midpoints(det), _midpoints(div)
    a = rec[None, :] > tr[:, None]  # (n_tr, n)
    b = det[None, :] < td[:, None]  # (n_td, n)
    c = (div[None, :] > th[:, None]) & ~fixed[None, :]  # (n_th, n)
    pred = a[:, None, None, :] & b[None, :, None, :] & c[None, None, :, :]
    accuracy = (pred == y).mean(axis=-1)
    best = float(accuracy.max())
    i_r, i_d, i_h = (int(v) for v in np.argwhere(accuracy >= best - 1e-12)[0])
    chosen = [float(tr[i_r]), float(td[i_d]), float(th[i_h])]
    # widest margin: move each threshold, the others fixed, to the centre of the interval of
    # values that keep the best training accuracy; two passes
    values = (rec, det, div)
    for _ in range(2):
        for j in range(3):
            grid = _midpoints(values[j], limit=4096)
            accs = np.array([np.mean(_calls(values, fixed, _set(chosen, j, t)) == y) for t in grid])
            ok = grid[accs >= best - 1e-12]
            if ok.size:
                chosen[j] = 0.5 * (float(ok.min()) + float(ok.max()))
    rule = ChaosRule(
        recurrence_threshold=float(min(max(chosen[0], 1e-3), 1.4)),
        determinism_threshold=float(min(max(chosen[1], 1e-3), 1.4)),
        divergence_threshold=float(min(max(chosen[2], 1e-3), 1.4)),
        sharpness=sharpness,
    )
    final = [rule.recurrence_threshold, rule.determinism_threshold, rule.divergence_threshold]
    vetoed = np.array([d.periodic_through_noise for d in descriptors])
    return rule, _balanced(values, fixed | vetoed, y, final)


def fit_share_threshold(
    shares: FloatArray, faulty: NDArray[np.bool_], false_alarm_rate: float, default: float
) -> float:
    """Fault-point share above which a regular section is faulty.

    Maximises the balanced accuracy (faulty vs healthy training sections) over midpoints of
    the observed shares, among thresholds whose training false-alarm rate is at most
    ``false_alarm_rate``; ties go to the smallest threshold.  With one class absent,
    ``max(default, 1.5 × the 95 % quantile of the healthy shares)`` (healthy only: robust to
    a few odd healthy sections) or ``default``.
    """
    s = np.asarray(shares, dtype=np.float64)
    y = np.asarray(faulty, dtype=bool)
    if not (y.any() and (~y).any()):
        if (~y).any():
            return float(max(default, 1.5 * float(np.quantile(s[~y], 0.95))))
        return float(default)
    candidates = np.unique(np.concatenate((_midpoints(s, limit=256), [default])))
    candidates = candidates[candidates > 0]
    best_t, best_b = float(default), -1.0
    for t in candidates:
        pred = s >= t
        fa = float(np.mean(pred[~y]))
        if fa > false_alarm_rate:
            continue
        b = 0.5 * (float(np.mean(pred[y])) + (1.0 - fa))
        if b > best_b + 1e-12:
            best_t, best_b = float(t), b
    if best_b < 0:  # nothing meets the false-alarm target: the least false alarms
        fas = np.array([np.mean((s >= t)[~y]) for t in candidates])
        best_t = float(candidates[int(np.argmin(fas))])
    return best_t
