"""Motion state of one gear run (gearfault.simulator.analysis) against independent ground truth.

* a healthy regular run is period-1 with λ < 0, and its exponent equals the largest Floquet
  exponent ln|μ_max| / T_rev of the revolution map (Jacobian by central finite differences of
  the trajectory kernel — an independent method);
* a cracked regular run is period-21 at the mesh strobe and period-1 at the revolution strobe;
* a chaotic case (q = 3 mm, b = 2e-5 m, ζ_m = 0.03: chaotic after 50, 200 and 400 transient
  revolutions, λ ≈ 1100 /s) is chaotic with λ > 0, a 0–1 test K near 1, and the tangent
  exponent agrees with a two-trajectory (Benettin) estimate built on the plain trajectory
  kernel.  (The dynamics notes' case b = 4.5e-5 m, ζ_m = 0.05 is *transient* chaos: chaotic
  after 50 revolutions, period-21 from 200 on — see docs/notes/sweep.md);
* the strobes are bit-identical to ``simulate``; a blow-up raises ``SimulationDiverged``;
* an exponent the record leaves undecided (above the chaos threshold, within 3 standard errors)
  is averaged longer: the extended estimate is the one of a record as long, and a decided run
  is not touched.
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from pinned import pinned_operating

from gearfault.params import Crack, IntegrationOptions, Scenario, paper_pair
from gearfault.simulator.analysis import RunAnalysis, analyse_run
from gearfault.simulator.dynamics import (
    SimulationDiverged,
    advance,
    build_model,
    kernel_system,
    runaway_limit,
    simulate,
)
from gearfault.simulator.lyapunov import LyapunovEstimate
from gearfault.simulator.mesh.stiffness import mesh_stiffness
from gearfault.simulator.motion import exponent_undecided

op = pinned_operating


PAIR = paper_pair()
CRACK = Crack(depth=3e-3)
REGULAR = op(mesh_damping_ratio=0.08)
CHAOTIC = op(backlash=2e-5, mesh_damping_ratio=0.03)
OPTS = IntegrationOptions(transient_revolutions=50, record_revolutions=50)


@pytest.fixture(scope="module")
def healthy():
    return mesh_stiffness(PAIR, None)


@pytest.fixture(scope="module")
def cracked():
    return mesh_stiffness(PAIR, CRACK)


@pytest.fixture(scope="module")
def chaotic_run(cracked) -> RunAnalysis:
    return analyse_run(PAIR, CHAOTIC, cracked, OPTS, crack=CRACK)


def test_healthy_regular_run_is_period_one_with_negative_exponent(healthy):
    r = analyse_run(PAIR, REGULAR, healthy, OPTS)
    assert r.state == "periodic"
    assert (r.mesh_period, r.revolution_period) == (1, 1)
    assert r.detail == "period-1"
    assert r.lyapunov < 0.0
    assert r.lyapunov + 3 * r.lyapunov_std < 0.0
    assert abs(r.k01) < 0.2
    assert r.agreement is True
    # every mesh strobe is the same point
    assert np.ptp(r.mesh_y1) < 1e-6 * r.scale[0]
    assert r.mesh_strobe_state.shape == (50 * 21, 10)
    assert r.revolution_strobe_state.shape == (50, 10)


def test_cracked_regular_run_is_period_21_at_mesh_and_period_1_at_revolution(cracked):
    r = analyse_run(PAIR, REGULAR, cracked, OPTS, crack=CRACK)
    assert r.state == "periodic"
    assert r.mesh_period == 21
    assert r.revolution_period == 1
    assert r.detail == "period-21"
    assert r.lyapunov < 0.0
    # the 21 mesh-strobe points of one revolution are distinct (not period-1 at the mesh strobe)
    assert min(r.mesh_motion.period_detection.residuals[:20]) > 5e-3
    d = r.to_dict()
    assert d["period"] == 21 and d["revolution_period"] == 1 and d["state"] == "periodic"


def _floquet_exponent(pair, operating, table, n_rev_transient=60):
    """ln|μ_max| / T_rev of the revolution map, Jacobian by central differences of ``advance``."""
    model = build_model(pair, operating, table)
    system = kernel_system(model, 128, runaway_limit(pair))
    z1 = model.pinion_teeth
    u = advance(system, model.static_equilibrium(), 0, n_rev_transient * z1, store_strobes=False)
    x0 = u.state
    scale = np.where(np.arange(10) < 5, 1e-9, 1e-9 * 2 * math.pi * 3500.0)
    jac = np.empty((10, 10))
    for j in range(10):
        dx = np.zeros(10)
        dx[j] = scale[j]
        plus = advance(system, x0 + dx, 0, z1, store_strobes=False).state
        minus = advance(system, x0 - dx, 0, z1, store_strobes=False).state
        jac[:, j] = (plus - minus) / (2 * scale[j])
    mu = np.linalg.eigvals(jac)
    return math.log(float(np.max(np.abs(mu)))) / model.revolution_period


def test_tangent_exponent_equals_largest_floquet_exponent_of_periodic_orbit(healthy):
    # small error amplitude: no contact loss, the revolution map is smooth
    oper = op(mesh_damping_ratio=0.08, error_amplitude=3e-6)
    r = analyse_run(PAIR, oper, healthy, OPTS)
    assert r.state == "periodic" and r.mesh_period == 1
    floquet = _floquet_exponent(PAIR, oper, healthy)
    assert floquet < 0
    # finite averaging span (50 revolutions): a complex multiplier pair makes the norm
    # oscillate, bounded, so the estimate converges like 1/T
    assert r.lyapunov == pytest.approx(floquet, rel=0.03, abs=2.0)


def test_known_chaotic_case_is_chaotic_with_positive_exponent_and_k_near_one(chaotic_run):
    r = chaotic_run
    assert r.state == "chaotic"
    assert r.mesh_period is None and r.revolution_period is None
    assert r.decided_by == "lyapunov"
    assert r.lyapunov > 3 * r.lyapunov_std
    # measured 1072, 1134, 1170 /s after 50, 200, 400 transient revolutions
    assert 800.0 < r.lyapunov < 1400.0
    assert r.k01 > 0.8
    assert r.agreement is True
    assert r.lyapunov_per_mesh_period == pytest.approx(r.lyapunov / (21 * 10000 / 60), rel=1e-9)


def _two_trajectory_exponent(pair, operating, table, start, n_mesh, d0=1e-9, seed=3):
    """Benettin's two-trajectory estimate with the plain kernel, renormalised every mesh period."""
    model = build_model(pair, operating, table)
    system = kernel_system(model, 128, runaway_limit(pair))
    rng = np.random.default_rng(seed)
    v = rng.standard_normal(10)
    base = np.array(start, dtype=float)
    comp = base + d0 * v / np.linalg.norm(v)
    logs = np.empty(n_mesh)
    phase = 0
    for i in range(n_mesh):
        a = advance(system, base, phase, 1, store_strobes=False)
        b = advance(system, comp, phase, 1, store_strobes=False)
        d = b.state - a.state
        dist = float(np.linalg.norm(d))
        logs[i] = math.log(dist / d0)
        base, phase = a.state, a.phase
        comp = base + d * (d0 / dist)
    return logs, model.mesh_period


def test_tangent_exponent_agrees_with_two_trajectory_estimate(cracked, chaotic_run):
    logs, tm = _two_trajectory_exponent(PAIR, CHAOTIC, cracked, chaotic_run.final_state, 2100)
    logs = logs[84:]  # alignment
    lam = logs.sum() / (logs.size * tm)
    blocks = logs[: logs.size // 10 * 10].reshape(10, -1).sum(axis=1) / (logs.size // 10 * tm)
    err = blocks.std(ddof=1) / math.sqrt(10)
    r = chaotic_run
    tolerance = 3.0 * math.hypot(err, r.lyapunov_std)
    assert abs(lam - r.lyapunov) < tolerance
    assert lam > 0


def test_strobes_are_bit_identical_to_simulate(cracked):
    r = analyse_run(PAIR, REGULAR, cracked, OPTS, crack=CRACK)
    s = simulate(PAIR, REGULAR, cracked, IntegrationOptions(store_series=False), crack=CRACK)
    assert np.array_equal(r.mesh_strobe_state, s.mesh_strobe_state)
    assert np.array_equal(r.revolution_strobe_state, s.revolution_strobe_state)
    assert np.array_equal(r.mesh_strobe_time, s.mesh_strobe_time)
    # a scenario gives the same run
    sc = Scenario(operating=REGULAR, crack=CRACK, integration=OPTS)
    r2 = analyse_run(sc, stiffness=cracked)
    assert np.array_equal(r2.mesh_strobe_state, r.mesh_strobe_state)
    assert r2.lyapunov == r.lyapunov  # same seed, same tangent vector


def test_continuation_from_final_state_starts_on_the_attractor(cracked):
    r = analyse_run(PAIR, REGULAR, cracked, OPTS, crack=CRACK, lyapunov=False)
    nxt = analyse_run(
        PAIR,
        REGULAR,
        cracked,
        IntegrationOptions(transient_revolutions=0, record_revolutions=5),
        initial_state=r.final_state,
        lyapunov=False,
        zero_one=False,
    )
    # the orbit is period-1 at the revolution strobe: the continuation's first strobe is it
    ref = r.revolution_strobe_state[-1]
    err = np.abs(nxt.revolution_strobe_state - ref) / r.scale
    assert float(err.max()) < 1e-6
    assert nxt.state == "periodic" and nxt.mesh_period == 21


def test_series_every_keeps_a_downsampled_series(healthy):
    r = analyse_run(
        PAIR, REGULAR, healthy, IntegrationOptions(record_revolutions=5), series_every=16
    )
    assert r.series_state.shape == (5 * 21 * 128 // 16, 10)
    # the series at the mesh instants equals the mesh strobes
    idx = np.arange(0, r.series_state.shape[0], 128 // 16)
    assert np.array_equal(r.series_state[idx], r.mesh_strobe_state)
    assert np.allclose(np.diff(r.series_time), r.series_time[1] - r.series_time[0])


def test_seed_controls_the_tangent_vector_only(chaotic_run, cracked):
    other = analyse_run(PAIR, CHAOTIC, cracked, OPTS, crack=CRACK, seed=11)
    assert np.array_equal(other.mesh_strobe_state, chaotic_run.mesh_strobe_state)
    assert other.lyapunov != chaotic_run.lyapunov
    # same attractor: the two estimates agree within their uncertainty
    assert abs(other.lyapunov - chaotic_run.lyapunov) < 4 * math.hypot(
        other.lyapunov_std, chaotic_run.lyapunov_std
    )
    again = analyse_run(PAIR, CHAOTIC, cracked, OPTS, crack=CRACK, seed=11)
    assert again.lyapunov == other.lyapunov and again.k01 == other.k01


def test_blow_up_raises_simulation_diverged(healthy):
    # 1000 r/min with 8 steps per mesh period: ω_max h ≈ 20 > 2.8, RK4 is unstable
    oper = op(speed=1000 * 2 * math.pi / 60)
    with pytest.raises(SimulationDiverged) as info:
        analyse_run(PAIR, oper, healthy, IntegrationOptions(steps_per_mesh_period=8))
    message = str(info.value)
    assert message.startswith("simulation diverged at t = ")
    assert "runaway amplitude: |x| = " in message
    assert re.search(r"exceeds [\d.]+ m \(largest natural angular frequency × mesh period", message)
    assert "speed = 1000 r/min" in message and "steps per mesh period = 8," in message


def test_bad_arguments_name_the_parameter(healthy):
    with pytest.raises(
        ValueError, match=re.escape("series_every = -1 is out of range; allowed whole numbers >= 0")
    ):
        analyse_run(PAIR, REGULAR, healthy, series_every=-1)
    with pytest.raises(
        ValueError, match=re.escape("rel_tol = 0.0 is out of range; allowed (0, 1)")
    ):
        analyse_run(PAIR, REGULAR, healthy, rel_tol=0.0)
    with pytest.raises(
        ValueError,
        match=re.escape("initial_state must be 10 finite numbers [m, m/s], got shape (2,)"),
    ):
        analyse_run(PAIR, REGULAR, healthy, initial_state=[0.0, 1.0])
    with pytest.raises(ValueError, match=r"^pair must be a GearPair or a Scenario, got str$"):
        analyse_run("not a pair", REGULAR, healthy)  # type: ignore[arg-type]


def test_result_is_frozen_and_arrays_read_only(healthy):
    r = analyse_run(PAIR, REGULAR, healthy, IntegrationOptions(record_revolutions=5))
    with pytest.raises(AttributeError):
        r.state = "chaotic"  # type: ignore[misc]
    with pytest.raises(ValueError):
        r.mesh_strobe_state[0, 0] = 1.0
    assert r.parameters["operating"]["mesh_damping_ratio"] == 0.08


def test_auto_evidence_skips_the_exponent_for_periodic_runs_only(healthy, cracked, chaotic_run):
    regular = analyse_run(PAIR, REGULAR, healthy, OPTS, lyapunov="auto", zero_one="auto")
    assert regular.state == "periodic" and regular.mesh_period == 1
    assert math.isnan(regular.lyapunov) and math.isnan(regular.k01)
    chaotic = analyse_run(PAIR, CHAOTIC, cracked, OPTS, crack=CRACK, lyapunov="auto")
    # same run, same seed: the same exponent and K as with lyapunov=True
    assert chaotic.lyapunov == chaotic_run.lyapunov and chaotic.k01 == chaotic_run.k01
    assert chaotic.state == "chaotic"
    with pytest.raises(ValueError, match="lyapunov"):
        analyse_run(PAIR, REGULAR, healthy, lyapunov="sometimes")  # type: ignore[arg-type]


def test_a_multi_revolution_period_is_found_at_both_strobes():
    # q = 4 mm, b = 1.875e-5 m, T₁ = 100 N·m, er₁ = 3e-5 m, ζ_m = 0.065 (found in the Fig. 8
    # sweep at the calibrated defaults):
    # period 4 at the revolution strobe, i.e. 84 > max_period = 64 mesh periods; the mesh
    # strobe must show it too, with or without the exponent
    crack = Crack(depth=4e-3)
    table = mesh_stiffness(PAIR, crack)
    opts = IntegrationOptions(transient_revolutions=50, record_revolutions=48)
    oper = op(backlash=1.875e-5, input_torque=100.0, error_amplitude=3e-5, mesh_damping_ratio=0.065)
    for kwargs in ({"lyapunov": "auto", "zero_one": "auto"}, {}):
        r = analyse_run(PAIR, oper, table, opts, crack=crack, **kwargs)
        assert (r.mesh_period, r.revolution_period) == (84, 4)
        assert r.state == "periodic" and r.decided_by == "period"
    assert r.lyapunov < 0


def test_scalar_tangent_kernel_is_the_dynamics_tangent_map(cracked):
    """The single-vector kernel of analysis.py against kernels.tangent_kernel (m = 1)."""
    from gearfault.simulator import analysis as an

    for oper, periods in ((REGULAR, 1050), (CHAOTIC, 40)):
        r = analyse_run(PAIR, oper, cracked, OPTS, crack=CRACK, lyapunov=False)
        model = build_model(PAIR, oper, cracked)
        system = kernel_system(model, 128, runaway_limit(PAIR))
        fast = an._tangent_growth(
            system, r.final_state, 0, periods, np.random.default_rng(1), model, {}
        )
        ref = an._tangent_growth(
            system, r.final_state, 0, periods, np.random.default_rng(1), model, {},
            reference=True,
        )  # fmt: skip
        # same discrete map: equal to round-off (chaos amplifies it, hence 40 periods there)
        np.testing.assert_allclose(fast, ref, rtol=0, atol=1e-12)


def _estimate(exponent: float, error: float) -> LyapunovEstimate:
    return LyapunovEstimate(exponent, error, (), "variational", 1.0, 10, "1/s")


def test_an_exponent_is_undecided_between_the_threshold_and_three_standard_errors():
    period = 1e-3  # s: the exponents below are per strobe × 1000
    assert exponent_undecided(_estimate(20.0, 10.0), period)  # 0.02 per strobe, 2 σ
    assert not exponent_undecided(_estimate(50.0, 10.0), period)  # 5 σ: chaotic
    assert not exponent_undecided(_estimate(5.0, 0.5), period)  # under λ·T = 0.01
    assert not exponent_undecided(_estimate(-200.0, 150.0), period)  # negative
    assert not exponent_undecided(_estimate(-math.inf, math.nan), period)  # collapsed
    assert exponent_undecided(_estimate(50.0, 10.0), period, n_sigma=6.0)
    assert not exponent_undecided(_estimate(20.0, 10.0), period, lyapunov_threshold=0.03)


#: A 1 mm crack at b = 42 µm, er = 14.4 µm, ζ_m = 0.052 near 9 330 r/min (a run of a
#: training-recipe draw): over its 20-revolution record the exponent is 38 ± 22 /s here,
#: 0.0117 per mesh period (above 0.01) and 1.7 standard errors (undecided).
BORDERLINE = op(
    speed=977.2345,
    input_torque=63.24,
    backlash=4.1995e-5,
    error_amplitude=1.4425e-5,
    mesh_damping_ratio=0.05228,
)
BORDERLINE_CRACK = Crack(depth=1e-3, angle=math.radians(20.0))
RECORD = IntegrationOptions(transient_revolutions=50, record_revolutions=20)


def test_an_undecided_exponent_is_averaged_longer_from_the_same_start():
    table = mesh_stiffness(PAIR, BORDERLINE_CRACK)
    kw = {"crack": BORDERLINE_CRACK, "seed": 3}
    short = analyse_run(PAIR, BORDERLINE, table, RECORD, lyapunov_extension=1, **kw)
    full = analyse_run(PAIR, BORDERLINE, table, RECORD, **kw)
    assert short.lyapunov_estimate is not None and full.lyapunov_estimate is not None
    # the strobes, the series and the period tests are the record's either way
    np.testing.assert_array_equal(full.mesh_strobe_state, short.mesh_strobe_state)
    assert full.mesh_residual == short.mesh_residual
    period = 1.0 / short.mesh_frequency
    if not exponent_undecided(short.lyapunov_estimate, period):  # decided: nothing extended
        assert full.lyapunov == short.lyapunov and full.evidence == short.evidence
        return
    # as seen here (1.7 σ): averaged longer
    assert any("over the record undecided" in e for e in full.evidence)
    if full.state != "chaotic":  # not confirmed: the record's estimate stands
        assert full.lyapunov == short.lyapunov and full.state == short.state
        assert full.evidence[-2].endswith("the record's estimate stands")
        return
    ratio = full.lyapunov_estimate.averaging_time / short.lyapunov_estimate.averaging_time
    records = round(ratio)
    assert records in (4, 16) and full.lyapunov_std < short.lyapunov_std
    assert any(f"over {records} records" in e for e in full.evidence)
    # the extension is the same tangent run as a record that long would give
    long = analyse_run(
        PAIR,
        BORDERLINE,
        table,
        IntegrationOptions(transient_revolutions=50, record_revolutions=20 * records),
        lyapunov_extension=1,
        **kw,
    )
    assert full.lyapunov == pytest.approx(long.lyapunov, rel=1e-12)
    assert full.lyapunov_std == pytest.approx(long.lyapunov_std, rel=1e-12)
    assert long.state == "chaotic"


def _growth(rate_per_period: float, spread: float, n: int) -> np.ndarray:
    """Log growth per mesh period: a mean rate and alternating block-to-block scatter."""
    blocks = np.repeat(np.tile([spread, -spread], 5), n // 10)
    return rate_per_period + blocks


def test_a_longer_average_only_ever_confirms_chaos():
    """The extension's rule on its own (no simulation): a record estimate that is undecided is
    replaced by a longer average only when that is chaotic; a regular longer average (the motion
    after the record settled) or a diverging tangent run leaves the record's estimate."""
    from gearfault.simulator.analysis import _settle_exponent
    from gearfault.simulator.lyapunov import lyapunov_from_growth

    period, n = 1e-4, 420  # s, mesh periods of one record
    record = lyapunov_from_growth(_growth(0.02, 0.05, n), period, n_blocks=10)  # 0.02 ± 0.016
    assert exponent_undecided(record, period)

    def run(growth_over):
        return _settle_exponent(record, growth_over, period, 20, 16, 0.01, 3.0)

    # the longer average is less scattered: chaotic (4.8 σ) after one step
    chaotic, notes = run(lambda records: _growth(0.02, 0.05 / records, records * n))
    assert chaotic.averaging_time == pytest.approx(4 * record.averaging_time)
    assert chaotic.exponent * period == pytest.approx(0.02) and len(notes) == 1
    settled, notes = run(lambda records: _growth(-0.01, 0.05, records * n))
    assert settled is record and notes[-1].endswith("the record's estimate stands")
    still, notes = run(lambda records: _growth(0.02, 0.05 * records, records * n))
    assert still is record and len(notes) == 3  # 4 and 16 records, both undecided

    def diverges(records):
        raise SimulationDiverged("tangent kernel: runaway", {}, 1.0)

    kept, notes = run(diverges)
    assert kept is record and len(notes) == 1
    assert notes[0].startswith("exponent not extended to 4 records: simulation diverged")


def test_a_decided_exponent_is_not_extended(healthy, chaotic_run, cracked):
    regular = analyse_run(PAIR, REGULAR, healthy, OPTS)
    for table, operating, crack, run in (
        (healthy, REGULAR, None, regular),
        (cracked, CHAOTIC, CRACK, chaotic_run),
    ):
        once = analyse_run(PAIR, operating, table, OPTS, lyapunov_extension=1, crack=crack)
        assert run.lyapunov == once.lyapunov and run.evidence == once.evidence
        assert not any("averaged over" in e for e in run.evidence)
    assert regular.state == "periodic" and chaotic_run.state == "chaotic"
    for bad in (0, 5, 1024, True):
        with pytest.raises(
            ValueError,
            match=re.escape(
                f"lyapunov_extension = {bad!r} is not allowed; choose one of 1, 4, 16, 64, 256"
            ),
        ):
            analyse_run(PAIR, REGULAR, healthy, lyapunov_extension=bad)
