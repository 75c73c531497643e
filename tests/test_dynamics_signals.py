"""Signals of the simulated pair at 10 000 r/min (claim C7 of MODEL_NOTES).

Ground truth: f_m = z₁ n / 60 = 3500 Hz, f_r = n / 60 = 166.67 Hz, one pinion revolution
= 0.006 s.  A healthy table is periodic over one mesh period, so a period-1 response carries
mesh harmonics only; a crack on one pinion tooth adds lines at multiples of f_r (sidebands)
and one impact per revolution while the cracked tooth is in mesh.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from pinned import pinned_operating

from gearfault.params import Crack, IntegrationOptions, MeshOptions, paper_pair
from gearfault.simulator.dynamics import simulate
from gearfault.simulator.dynamics.synthetic import synthetic_stiffness
from gearfault.simulator.mesh.stiffness import mesh_stiffness
from gearfault.simulator.mesh.table import StiffnessTable

PAIR = paper_pair()
F_M = 3500.0
F_R = 10000.0 / 60.0
OPTS = IntegrationOptions(transient_revolutions=50, record_revolutions=20, keep_every=4)
CRACK_WIDTH = 4.0  # mesh periods


def _table(source: str, cracked: bool) -> StiffnessTable:
    if source == "synthetic":
        return synthetic_stiffness(
            21,
            4.0e8,
            0.05,
            crack_drop=0.3 if cracked else 0.0,
            crack_width_mesh_periods=CRACK_WIDTH,
        )
    crack = Crack(depth=3e-3, angle=math.radians(20.0)) if cracked else None
    return mesh_stiffness(PAIR, crack, MeshOptions())


def _spectrum(resp):
    y = resp.y1 - resp.y1.mean()
    amp = 2 * np.abs(np.fft.rfft(y)) / y.size
    return np.fft.rfftfreq(y.size, resp.sample_interval), amp


def _amp_at(freq, amp, f):
    return amp[int(np.argmin(np.abs(freq - f)))]


def _is_period_one_in_revolutions(resp, rtol=1e-8):
    s = resp.revolution_strobe_state[:, :5]
    return np.max(np.ptp(s, axis=0)) <= rtol * np.max(np.abs(resp.state[:, :5]))


# a regular regime with contact loss at 10 000 r/min, b = er = 1e-5 m: with the synthetic table
# at the default ζ_m = 0.05; with the potential-energy table the default point is period-5 (in
# mesh periods; largest Lyapunov exponent −84 /s) when healthy and chaotic (+371 /s) with the
# q = 3 mm crack, while ζ_m = 0.08 makes both period-1 (contact loss 37 %)
REGULAR = {"synthetic": pinned_operating(), "model": pinned_operating(mesh_damping_ratio=0.08)}


@pytest.fixture(scope="module", params=["synthetic", "model"])
def runs(request):
    op = REGULAR[request.param]
    healthy = simulate(PAIR, op, _table(request.param, False), OPTS)
    cracked = simulate(PAIR, op, _table(request.param, True), OPTS)
    return request.param, healthy, cracked


def test_healthy_period_one_peak_at_mesh_frequency(runs):
    _, healthy, _ = runs
    # period-1: every mesh strobe is the same point
    s = healthy.mesh_strobe_state[:, :5]
    assert np.max(np.ptp(s, axis=0)) < 1e-8 * np.max(np.abs(healthy.state[:, :5]))
    freq, amp = _spectrum(healthy)
    assert healthy.mesh_frequency == pytest.approx(F_M, rel=1e-12)
    df = freq[1] - freq[0]
    assert abs(freq[np.argmax(amp)] - F_M) < 0.5 * df
    # no line off the mesh harmonics (shaft-order lines absent to rounding)
    off = [_amp_at(freq, amp, F_M + k * F_R) for k in (-2, -1, 1, 2)]
    assert max(off) < 1e-9 * amp.max()


def test_cracked_run_has_sidebands_at_the_rotation_frequency(runs):
    _, _, cracked = runs
    assert _is_period_one_in_revolutions(cracked)
    freq, amp = _spectrum(cracked)
    carrier = _amp_at(freq, amp, F_M)
    df = freq[1] - freq[0]
    assert abs(freq[np.argmax(amp)] - F_M) < 0.5 * df
    for k in (-3, -2, -1, 1, 2, 3):
        for harmonic in (1, 2):
            f = harmonic * F_M + k * F_R
            # the bin sits exactly on the sideband (record = whole revolutions)
            assert abs(freq[int(np.argmin(np.abs(freq - f)))] - f) < 1e-6 * df
            # measured: synthetic 30 % dip ≥ 1.8e-2, potential-energy q = 3 mm table (5.5 %
            # local loss) ≥ 3.8e-4 of the carrier; the healthy runs have < 1e-9
            assert _amp_at(freq, amp, f) > 1e-4 * carrier, (harmonic, k)


def test_cracked_run_impacts_once_per_revolution(runs):
    source, healthy, cracked = runs
    per_rev = cracked.revolution_strobe_time[1] - cracked.revolution_strobe_time[0]
    assert per_rev == pytest.approx(0.006, rel=1e-12)
    samples = round(per_rev / cracked.sample_interval)
    force = cracked.mesh_force[: samples * 20].reshape(20, samples)
    peaks = np.argmax(force, axis=1)
    # the largest mesh force falls at the same instant of every revolution: one impact per
    # revolution, 0.006 s apart
    times = cracked.time[: samples * 20].reshape(20, samples)[np.arange(20), peaks]
    np.testing.assert_allclose(np.diff(times), 0.006, rtol=0, atol=1e-12)
    if source == "synthetic":
        # ... and inside the cracked tooth's window (first CRACK_WIDTH mesh periods of each rev)
        phase = (times - cracked.revolution_strobe_time[0]) % per_rev
        assert np.all(phase < CRACK_WIDTH * per_rev / 21)
    # where the crack acts: the force departs from the healthy one most while the cracked tooth
    # is in contact (the mesh periods where the cracked table lies below the healthy one; the
    # record starts at pinion angle 0 = table angle 0) and relaxes over the following teeth
    healthy_force = healthy.mesh_force[: samples * 20].reshape(20, samples)
    per_tooth = np.abs(force - healthy_force).max(axis=0).reshape(21, -1).max(axis=1)
    loss = _table(source, False).stiffness - _table(source, True).stiffness
    in_window = np.flatnonzero(loss > 0.01 * loss.max()) * 21 // loss.size
    assert in_window.min() <= np.argmax(per_tooth) <= in_window.max()
    # measured: the last 5 mesh periods keep 6 % (synthetic, 30 % dip) / 0.5 % (q = 3 mm) of it
    assert per_tooth[-5:].mean() < 0.1 * per_tooth.max()
    # the healthy response repeats every mesh period: its per-revolution force maxima spread
    # over the revolution (21 equal peaks), and its peak-to-peak force is lower
    assert np.ptp(cracked.mesh_force) > np.ptp(healthy.mesh_force)


def test_early_stop_at_periodic_steady_state_keeps_the_answer():
    table = synthetic_stiffness(21, 4.0e8, 0.05, crack_drop=0.3)
    op = pinned_operating()
    full = simulate(
        PAIR,
        op,
        table,
        IntegrationOptions(transient_revolutions=60, record_revolutions=2, store_series=False),
    )
    early = simulate(
        PAIR,
        op,
        table,
        IntegrationOptions(
            transient_revolutions=60,
            record_revolutions=2,
            store_series=False,
            steady_state_tolerance=1e-9,
        ),
    )
    run = early.parameters["run"]
    assert run["steady_state_reached"] is True
    assert run["steady_period_revolutions"] == 1
    assert run["transient_revolutions_run"] < 60
    assert early.time.size == 0
    # the strobes are the same orbit (the time origin differs by whole revolutions)
    a, b = early.mesh_strobe_state, full.mesh_strobe_state
    assert np.max(np.abs(a - b) / np.abs(b).max(axis=0)) < 1e-7
    assert early.revolution_strobe_time[0] == pytest.approx(
        run["transient_revolutions_run"] * 0.006, rel=1e-12
    )
