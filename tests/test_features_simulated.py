"""Simulated responses through the feature path: a cracked pinion lifts the crack indicators.

Ground truth: a crack on one pinion tooth lowers the mesh stiffness once per pinion revolution,
so in a regular (period-one) regime the response gains lines at n·z ± m shaft orders that a
healthy pair cannot have (its stiffness repeats every tooth).  The energy ratio and the
sideband index must therefore sit at the numerical floor for q = 0 and grow with the depth.
"""

from __future__ import annotations

import numpy as np
import pytest

from gearfault.features.response import response_signal, response_window_features
from gearfault.features.speed import estimate_period, revolution_period
from gearfault.params import (
    Crack,
    IntegrationOptions,
    Operating,
    paper_pair,
    rpm_to_rad_per_s,
)
from gearfault.simulator.dynamics.simulate import simulate
from gearfault.simulator.mesh.stiffness import mesh_stiffness


@pytest.fixture(scope="module")
def responses() -> dict[float, object]:
    pair = paper_pair()
    op = Operating(speed=rpm_to_rad_per_s(6000), backlash=1e-5, mesh_damping_ratio=0.05)
    opts = IntegrationOptions(
        steps_per_mesh_period=64, transient_revolutions=60, record_revolutions=12, keep_every=2
    )
    out = {}
    for q in (0.0, 1e-3, 3e-3):
        crack = Crack(depth=q) if q > 0 else None
        out[q] = simulate(pair, op, mesh_stiffness(pair, crack), opts, crack=crack)
    return out


def test_adapter_gives_rate_speed_and_phase(responses: dict[float, object]) -> None:
    resp = responses[0.0]
    sig, fs, f_r, start = response_signal(resp, "x")  # type: ignore[arg-type]
    assert f_r == pytest.approx(100.0, rel=1e-12)  # 6000 r/min
    assert fs / f_r == pytest.approx(21 * 32, rel=1e-9)  # 64 steps per mesh, every 2nd kept
    assert start == 0.0  # the record starts after whole revolutions of transient
    assert sig.size == 12 * 21 * 32
    # period-one regime: mesh strobes repeat
    strobes = resp.mesh_strobe_state[:, 4]  # type: ignore[attr-defined]
    assert np.ptp(strobes) < 1e-9 * np.std(sig)


@pytest.mark.parametrize("q", [0.0, 1e-3, 3e-3])
def test_revolution_period_of_a_simulated_signal_is_21_mesh_periods(
    responses: dict[float, object], q: float
) -> None:
    """The simulated pair has no run-out: only the crack is revolution-locked, far too weakly
    for the autocorrelation, whose best lag is a few mesh periods; the tooth count gives the
    revolution from the mesh period."""
    sig, fs, f_r, _ = response_signal(responses[q], "y1")  # type: ignore[arg-type]
    truth = fs / f_r  # 672 samples
    best = estimate_period(sig, min_period=42)
    assert best.period / (truth / 21) == pytest.approx(round(best.period / (truth / 21)), abs=1e-3)
    assert abs(best.period - truth) > 300  # measured 96 (healthy) and 64 samples: 3 and 2 meshes
    est = revolution_period(sig, 21, min_period=42)
    assert est.period == pytest.approx(truth, abs=0.01)  # measured error 1.1e-3 samples
    assert est.mesh_period == pytest.approx(truth / 21, abs=1e-3)


@pytest.mark.parametrize(("quantity", "derivative"), [("x", 0), ("y1", 2)])
def test_crack_indicators_grow_with_depth(
    responses: dict[float, object], quantity: str, derivative: int
) -> None:
    def mean(q: float, name: str) -> float:
        rows = response_window_features(
            responses[q],  # type: ignore[arg-type]
            quantity=quantity,
            derivative=derivative,
            window_revolutions=4,
        )
        assert len(rows) == 3
        key = next(k for k in rows[0] if k.endswith("." + name))
        return float(np.mean([r[key] for r in rows]))

    for name in ("energy_ratio", "sideband_index", "sideband_energy_ratio"):
        healthy, mild, deep = mean(0.0, name), mean(1e-3, name), mean(3e-3, name)
        assert healthy < mild < deep, name
        assert deep > 10 * healthy, name
