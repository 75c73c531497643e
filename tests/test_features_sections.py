"""Poincaré-section features on point sets whose answers are known by construction."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gearfault.features.sections import section_features


def test_periodic_orbit_of_z_points() -> None:
    """Period-one motion strobed at the mesh: z₁ = 21 points repeated every revolution."""
    z, revs = 21, 30
    angles = 2 * np.pi * np.arange(z) / z
    orbit = np.column_stack([np.cos(angles), 0.5 * np.sin(angles)])
    pts = np.tile(orbit, (revs, 1))
    f = section_features(pts, eps=0.01, strobes_per_revolution=z)
    assert f.n_points == z * revs
    assert f.n_clusters == z
    assert f.noise_fraction == 0.0
    assert f.cluster_spread == pytest.approx(0.0, abs=1e-12)
    assert f.recurrence_rate == 1.0
    assert f.recurrence_error == pytest.approx(0.0, abs=1e-12)
    # spread of the ellipse samples: √(mean(cos²) + 0.25 mean(sin²)) = √(0.5 + 0.125)
    assert f.spread == pytest.approx(math.sqrt(0.625), rel=1e-12)


def test_clusters_with_isolated_noise() -> None:
    rng = np.random.default_rng(4)
    centres = np.array([[0.0, 0.0], [5.0, 0.0], [0.0, 5.0]])
    blobs = np.concatenate([c + 0.02 * rng.standard_normal((100, 2)) for c in centres])
    outliers = np.array([[20.0 + 3 * i, -20.0] for i in range(15)])  # 3 apart, eps = 0.5
    pts = np.concatenate([blobs, outliers])
    f = section_features(pts, eps=0.5, min_samples=5)
    assert f.n_clusters == 3
    assert f.noise_fraction == pytest.approx(15 / 315, rel=1e-12)
    # within-blob RMS radius of a 2-D Gaussian with σ = 0.02 per axis: σ√2
    assert f.cluster_spread == pytest.approx(0.02 * math.sqrt(2), rel=0.1)


def test_gaussian_cloud_spread_and_no_recurrence() -> None:
    rng = np.random.default_rng(9)
    sigma = 0.3
    pts = sigma * rng.standard_normal((4000, 2))
    f = section_features(pts, eps=0.003, strobes_per_revolution=21)
    assert f.spread == pytest.approx(sigma * math.sqrt(2), rel=0.03)
    # independent points one revolution apart: E|p − q|² = 2 spread²  →  error ≈ 1
    assert f.recurrence_error == pytest.approx(1.0, rel=0.05)
    # peak density 4000/(2πσ²) puts ≈ 0.2 neighbours in an eps-disk: (almost) all noise
    assert f.noise_fraction > 0.99
    # P(|p − q| ≤ eps) for q − p ~ N(0, 2σ²I): 1 − exp(−eps² / (4σ²)); at eps = σ that is
    # 0.221, and over the 3 979 pairs one revolution apart the binomial standard error is 0.0066
    wide = section_features(pts, eps=sigma, strobes_per_revolution=21)
    expected = 1 - math.exp(-(sigma**2) / (4 * sigma**2))
    standard_error = math.sqrt(expected * (1 - expected) / (pts.shape[0] - 21))
    assert wide.recurrence_rate == pytest.approx(expected, abs=4 * standard_error)


def test_section_errors() -> None:
    with pytest.raises(ValueError, match="2-D array"):
        section_features(np.zeros(10), eps=0.1)
    with pytest.raises(ValueError, match="NaN or inf, first row 3"):
        section_features(np.array([[0, 0], [1, 1], [2, 2], [np.nan, 0]]), eps=0.1)
    with pytest.raises(ValueError, match="eps = 0 is out of range"):
        section_features(np.zeros((10, 2)), eps=0.0)
    with pytest.raises(ValueError, match="strobes_per_revolution = 10 is out of range"):
        section_features(np.zeros((10, 2)), eps=0.1, strobes_per_revolution=10)
