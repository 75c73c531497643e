"""The 0–1 test for chaos (Gottwald & Melbourne 2004, 2009), correlation method.

For a scalar series φ_j (j = 1 … N) and a frequency c ∈ (π/5, 4π/5):

* translation variables p_c(n) = Σ_{j≤n} φ_j cos(jc), q_c(n) = Σ_{j≤n} φ_j sin(jc);
* mean square displacement
  M_c(n) = 1/(N−n) Σ_{j=1}^{N−n} [p_c(j+n) − p_c(j)]² + [q_c(j+n) − q_c(j)]²
  for n = 1 … n_cut (n_cut = N/10);
* modified displacement D_c(n) = M_c(n) − V_osc(c, n), with the oscillatory term
  V_osc(c, n) = (Eφ)² (1 − cos nc)/(1 − cos c) removed (Gottwald & Melbourne 2009, Eq. 2.6);
* K_c = corr(n, D_c(n)), the correlation coefficient of D_c(n) with n;
* K = median over the c values (the median discards c resonant with the dynamics).

K ≈ 1 for chaotic dynamics (diffusive, linearly growing D_c) and K ≈ 0 for regular (periodic or
quasi-periodic; bounded D_c).  The series must not be oversampled: strobe samples of a flow (one
per forcing or mesh period) are the right input, not a densely sampled time history.

References
----------
G. A. Gottwald, I. Melbourne (2004), A new test for chaos in deterministic systems, Proc. R. Soc.
Lond. A 460, 603–611.  G. A. Gottwald, I. Melbourne (2009), On the implementation of the 0–1 test
for chaos, SIAM J. Appl. Dyn. Syst. 8, 129–145 (arXiv:0906.1418).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from gearfault.simulator.flows import positive_int

__all__ = ["ZeroOneResult", "mean_square_displacement", "zero_one_test"]

C_LOW = math.pi / 5.0
C_HIGH = 4.0 * math.pi / 5.0
_C_BATCH = 16


@dataclass(frozen=True)
class ZeroOneResult:
    """Outcome of the 0–1 test.

    Attributes
    ----------
    k : float
        Median of the per-frequency correlations K_c [dimensionless, ≈ 0 regular, ≈ 1 chaotic].
    k_values : tuple of float
        K_c for every frequency [dimensionless].
    c_values : tuple of float
        The random frequencies c [rad per sample].
    n_samples : int
        Length N of the series.
    n_cut : int
        Largest displacement lag n used.
    oversampled : bool
        True when the series looks oversampled (Matthews' two checks: the range exceeds ten times
        the mean absolute increment, or the median K_c of the lower half of the c values exceeds
        that of the upper half by more than 0.5); K is then unreliable.
    constant : bool
        True when the observable does not vary (to round-off); K is then 0 by definition.
    """

    k: float
    k_values: tuple[float, ...]
    c_values: tuple[float, ...]
    n_samples: int
    n_cut: int
    oversampled: bool
    constant: bool


def _translation_variables(phi: np.ndarray, c: np.ndarray) -> np.ndarray:
    """z_c(n) = p_c(n) + i q_c(n) for each c (rows) and n = 1 … N (columns)."""
    j = np.arange(1, phi.size + 1, dtype=np.float64)
    return np.cumsum(phi[None, :] * np.exp(1j * np.outer(c, j)), axis=1)


def mean_square_displacement(z: np.ndarray, n_cut: int) -> np.ndarray:
    """M(n) = mean over j of |z(j+n) − z(j)|² for n = 1 … n_cut (rows of ``z`` independent).

    Uses the FFT autocorrelation: Σ_j |z_{j+n} − z_j|² = Σ_{j≥n}|z_j|² + Σ_{j<N−n}|z_j|²
    − 2 Re Σ_j z_{j+n} conj(z_j), in O(N log N) per row instead of O(N n_cut).

    Parameters
    ----------
    z : numpy.ndarray
        ``(rows, N)`` complex or real series [any unit].
    n_cut : int
        Largest lag (< N).

    Returns
    -------
    numpy.ndarray
        ``(rows, n_cut)`` mean square displacements for lags 1 … n_cut [unit of ``z``, squared].
    """
    z = np.atleast_2d(z)
    n = z.shape[1]
    if not 1 <= n_cut < n:
        raise ValueError(f"n_cut = {n_cut} is out of range; allowed [1, {n - 1}]")
    size = 1 << math.ceil(math.log2(2 * n))
    spectrum = np.fft.fft(z, size, axis=1)
    autocorrelation = np.fft.ifft(spectrum * np.conj(spectrum), axis=1).real[:, 1 : n_cut + 1]
    power = np.abs(z) ** 2
    cumulative = np.cumsum(power, axis=1)
    total = cumulative[:, -1:]
    lags = np.arange(1, n_cut + 1)
    tail = total - cumulative[:, lags - 1]  # Σ_{j ≥ n} |z_j|² (0-based j)
    head = cumulative[:, n - 1 - lags]  # Σ_{j < N − n} |z_j|²
    sums = tail + head - 2.0 * autocorrelation
    return np.asarray(sums / (n - lags)[None, :])


def zero_one_test(
    series: np.ndarray,
    *,
    n_c: int = 100,
    n_cut: int | None = None,
    seed: int | np.random.SeedSequence | None = 0,
) -> ZeroOneResult:
    """Gottwald–Melbourne 0–1 test for chaos on a scalar series, correlation method.

    Parameters
    ----------
    series : array_like
        Scalar observable φ_j, ideally strobe samples (at least 100; 1000+ recommended) [any unit;
        the test is scale-invariant].
    n_c : int
        Number of random frequencies c drawn uniformly from (π/5, 4π/5) (>= 1).
    n_cut : int, optional
        Largest lag of the mean square displacement; default N/10 (Gottwald & Melbourne 2009).
    seed : int or numpy.random.SeedSequence or None
        Seed of the frequencies.

    Returns
    -------
    ZeroOneResult
    """
    phi = np.asarray(series, dtype=np.float64).reshape(-1)
    if phi.size < 100:
        raise ValueError(f"series has {phi.size} samples; the 0–1 test needs at least 100")
    if not np.all(np.isfinite(phi)):
        bad = np.flatnonzero(~np.isfinite(phi))
        raise ValueError(
            f"series must be finite; {bad.size} sample(s) are not, the first series[{bad[0]}] = "
            f"{float(phi[bad[0]])!r}"
        )
    n_c = positive_int("n_c", n_c)
    n = phi.size
    cut = n // 10 if n_cut is None else positive_int("n_cut", n_cut)
    if not 2 <= cut < n:
        raise ValueError(f"n_cut = {cut} is out of range; allowed [2, {n - 1}]")
    rng = np.random.default_rng(seed)
    c = np.sort(rng.uniform(C_LOW, C_HIGH, n_c))
    spread = float(np.ptp(phi))
    magnitude = float(np.max(np.abs(phi)))
    if spread <= 1e-12 * magnitude or spread == 0.0:
        return ZeroOneResult(0.0, tuple(0.0 for _ in c), tuple(c.tolist()), n, cut, False, True)
    phi = phi / spread
    mean = float(phi.mean())
    lags = np.arange(1, cut + 1, dtype=np.float64)
    k_values = np.empty(n_c)
    for start in range(0, n_c, _C_BATCH):
        cs = c[start : start + _C_BATCH]
        msd = mean_square_displacement(_translation_variables(phi, cs), cut)
        oscillation = mean**2 * (1.0 - np.cos(np.outer(cs, lags))) / (1.0 - np.cos(cs))[:, None]
        d = msd - oscillation
        for row, d_c in enumerate(d):
            k_values[start + row] = _correlation(lags, d_c)
    k = float(np.median(k_values))
    lower = float(np.median(k_values[c < c.mean()])) if np.any(c < c.mean()) else k
    upper = float(np.median(k_values[c >= c.mean()]))
    increments = float(np.mean(np.abs(np.diff(phi))))
    oversampled = bool(
        (increments == 0.0 or np.ptp(phi) / increments > 10.0) or (lower - upper > 0.5)
    )
    return ZeroOneResult(
        k=k,
        k_values=tuple(float(v) for v in k_values),
        c_values=tuple(float(v) for v in c),
        n_samples=n,
        n_cut=cut,
        oversampled=oversampled,
        constant=False,
    )


def _correlation(x: np.ndarray, y: np.ndarray) -> float:
    """Pearson correlation; 0 when ``y`` does not vary beyond round-off (bounded, regular)."""
    yc = y - y.mean()
    sy = float(np.sqrt(np.mean(yc * yc)))
    if sy <= 1e-12 * max(float(np.max(np.abs(y))), 1e-300):
        return 0.0
    xc = x - x.mean()
    return float(np.mean(xc * yc) / (np.sqrt(np.mean(xc * xc)) * sy))
