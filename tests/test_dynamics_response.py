"""Response records, files, storage options, blow-up handling and batch runs."""

from __future__ import annotations

import dataclasses
import json
import math
import re

import numpy as np
import pytest

from gearfault.params import IntegrationOptions, MeshOptions, Operating, Scenario, paper_pair
from gearfault.simulator.dynamics import (
    Response,
    SimulationDiverged,
    SimulationFailure,
    SimulationJob,
    build_model,
    simulate,
    simulate_many,
)
from gearfault.simulator.dynamics.model import dead_zone
from gearfault.simulator.dynamics.synthetic import synthetic_stiffness
from gearfault.simulator.mesh.stiffness import mesh_stiffness
from gearfault.simulator.mesh.table import StiffnessTable

PAIR = paper_pair()
TABLE = synthetic_stiffness(21, 4.0e8, 0.05, crack_drop=0.2)
SHORT = IntegrationOptions(transient_revolutions=2, record_revolutions=2, keep_every=8)
STROBE_FIELDS = (
    "mesh_strobe_time",
    "mesh_strobe_state",
    "revolution_strobe_time",
    "revolution_strobe_state",
)
# no transmission-error excitation: only the stiffness ripple drives the mesh, the teeth stay
# in contact and the run settles on a 1-revolution periodic orbit (after ~23 revolutions)
STEADY_OPERATING = Operating(error_amplitude=0.0)
STEADY = IntegrationOptions(
    transient_revolutions=200, record_revolutions=2, keep_every=8, steady_state_tolerance=1e-9
)


def static_mesh_force_from_geometry(operating: Operating) -> float:
    """T₁ / (r_b1 cos β_b) [N] from the pinion's raw data (ISO 21771), not from the model."""
    g = PAIR.pinion
    alpha_t = math.atan(math.tan(g.normal_pressure_angle) / math.cos(g.helix_angle))
    r_b1 = g.teeth * g.normal_module * math.cos(alpha_t) / (2.0 * math.cos(g.helix_angle))
    beta_b = math.atan(math.tan(g.helix_angle) * math.cos(alpha_t))
    return operating.input_torque / (r_b1 * math.cos(beta_b))


def assert_same_response(a: Response, b: Response) -> None:
    """Every field of ``a`` equals ``b`` exactly (arrays bit for bit, the parameters JSON)."""
    for name in a.field_names():
        x, y = getattr(a, name), getattr(b, name)
        if isinstance(x, np.ndarray):
            np.testing.assert_array_equal(x, y, err_msg=name)
        else:
            assert x == y, name


@pytest.fixture(scope="module")
def response() -> Response:
    return simulate(PAIR, Operating(), TABLE, SHORT)


def test_sampling_and_strobe_instants_are_exact(response):
    h = (2 * math.pi / (21 * Operating().speed)) / 128
    np.testing.assert_allclose(np.diff(response.time), 8 * h, rtol=1e-9)
    assert response.time.size == 2 * 21 * 128 // 8
    # strobes at every mesh period and revolution of the recorded span [t0, t0 + 2 rev)
    t0 = 2 * 0.006
    np.testing.assert_allclose(
        response.mesh_strobe_time, t0 + np.arange(42) * 0.006 / 21, rtol=1e-12
    )
    np.testing.assert_allclose(response.revolution_strobe_time, [t0, t0 + 0.006], rtol=1e-12)
    # the strobe states are the series states at the same instants
    np.testing.assert_array_equal(response.mesh_strobe_state, response.state[::16])
    assert response.sampling_rate == pytest.approx(3500.0 * 16, rel=1e-9)


def test_mesh_quantities_are_consistent_with_the_model(response):
    model = build_model(PAIR, Operating(), TABLE)
    delta = model.mesh_deflection(response.state, response.time)
    np.testing.assert_allclose(response.mesh_deflection, delta, rtol=1e-9, atol=1e-18)
    force = model.mesh_force(response.state, response.time)
    np.testing.assert_allclose(response.mesh_force, force, rtol=1e-7, atol=1e-6)
    b = Operating().backlash
    np.testing.assert_array_equal(response.contact_loss, np.abs(delta) <= b)
    np.testing.assert_array_equal(response.back_impact, delta < -b)
    assert 0.0 < response.contact_loss_fraction() < 1.0
    np.testing.assert_array_equal(response.transmission_error, response.state[:, 4])
    np.testing.assert_array_equal(response.velocity("y2"), response.state[:, 7])
    # the force is k f(δ) + c δ̇ ; where the teeth are apart only the damper acts
    apart = response.contact_loss
    k = model.normal_stiffness(response.time)
    assert np.all(dead_zone(delta[apart], b) == 0.0)
    np.testing.assert_allclose(
        response.mesh_force[~apart]
        - (model.mesh_damping(k) * model.mesh_deflection_rate(response.state, response.time))[
            ~apart
        ],
        k[~apart] * dead_zone(delta[~apart], b),
        rtol=1e-7,
    )
    # momentum balance of the line-of-action coordinate: m_e ẍ = T₁/r_b1 − cos β_b F.  x has
    # no bearing spring or damper and the model has no gravity, so over a whole period of a
    # periodic steady state ∫ẍ dt = 0 and the mean of F is exactly T₁ / (r_b1 cos β_b).
    # (an independent physical check on a second, steady run)
    r = simulate(PAIR, STEADY_OPERATING, TABLE, STEADY)
    run = r.parameters["run"]
    assert run["steady_state_reached"] and run["steady_period_revolutions"] == 1
    assert run["transient_revolutions_run"] < 200
    assert r.contact_loss_fraction() == 0.0  # no impacts: a smooth force, well sampled
    f0 = static_mesh_force_from_geometry(STEADY_OPERATING)
    assert f0 == pytest.approx(6295.36, rel=1e-5)  # 100 N·m / (17.150 mm × cos 22.16°)
    assert build_model(PAIR, STEADY_OPERATING, TABLE).static_mesh_force == pytest.approx(
        f0, rel=1e-12
    )
    assert np.ptp(r.mesh_force) > 0.1 * f0  # the force really varies (measured 15 % of F₀)
    # mean over each recorded revolution (16 samples per mesh period, 336 per revolution):
    # measured |mean/F₀ − 1| ≈ 3e-10, the residual drift left by the 1e-9 steady tolerance
    per_revolution = r.mesh_force.reshape(2, -1).mean(axis=1)
    np.testing.assert_allclose(per_revolution, f0, rtol=1e-8)


def test_parameters_record_the_run(response):
    p = response.parameters
    assert p["method"] == "fast"
    assert p["operating"]["backlash"] == Operating().backlash
    assert p["pair"]["pinion"]["teeth"] == 21
    assert p["integration"]["keep_every"] == 8
    assert p["stiffness"]["description"] == TABLE.description
    assert len(p["stiffness"]["sha256"]) == 64
    assert p["run"]["transient_revolutions_run"] == 2
    assert response.mesh_frequency == pytest.approx(3500.0, rel=1e-12)


def test_save_load_round_trip_is_exact_and_pickle_free(response, tmp_path):
    path = response.save(tmp_path / "run.npz")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.npz"]  # no temp file left
    with np.load(path, allow_pickle=False) as data:
        assert json.loads(str(data["parameters_json"][()]))["method"] == "fast"
    back = Response.load(path)
    for name in response.field_names():
        a, b = getattr(response, name), getattr(back, name)
        if isinstance(a, np.ndarray):
            np.testing.assert_array_equal(a, b)
            assert a.dtype == b.dtype
        else:
            assert a == b
    with pytest.raises(ValueError, match=r"must end in \.npz"):
        response.save(tmp_path / "run.bin")
    with pytest.raises(ValueError, match="does not exist"):
        Response.load(tmp_path / "missing.npz")
    np.savez(tmp_path / "other.npz", a=np.zeros(3))
    with pytest.raises(ValueError, match="not a gearfault response"):
        Response.load(tmp_path / "other.npz")


def test_response_arrays_are_read_only(response):
    with pytest.raises(ValueError):
        response.state[0, 0] = 1.0


def test_strobes_only_bounds_memory():
    strobes_only = IntegrationOptions(
        transient_revolutions=1, record_revolutions=30, store_series=False
    )
    r = simulate(PAIR, Operating(), TABLE, strobes_only)
    assert r.time.size == 0 and r.state.shape == (0, 10) and r.mesh_force.size == 0
    assert r.mesh_strobe_state.shape == (630, 10)
    assert r.revolution_strobe_state.shape == (30, 10)
    # storing the series changes nothing else: the strobes are those of the full run, bit for bit
    full = simulate(PAIR, Operating(), TABLE, dataclasses.replace(strobes_only, store_series=True))
    assert full.time.size == 30 * 21 * 128
    for name in STROBE_FIELDS:
        np.testing.assert_array_equal(getattr(r, name), getattr(full, name), err_msg=name)
    np.testing.assert_array_equal(r.mesh_strobe_state, full.state[::128])


def test_reference_and_fast_responses_share_instants():
    opts = IntegrationOptions(
        transient_revolutions=0, record_revolutions=1, keep_every=16, steps_per_mesh_period=64
    )
    op = Operating(error_amplitude=1e-6)
    fast = simulate(PAIR, op, TABLE, opts)
    ref = simulate(PAIR, op, TABLE, opts, method="reference")
    np.testing.assert_array_equal(fast.time, ref.time)
    assert ref.parameters["method"] == "reference"
    assert ref.parameters["run"]["reference_solver"] == "DOP853"
    scale = np.abs(ref.state).max(axis=0)
    assert np.max(np.abs(fast.state - ref.state) / scale) < 1e-4  # N = 64: RK4 error ~5e-5


def test_blow_up_raises_a_value_error_naming_the_parameters():
    stiff = StiffnessTable.constant(4.0e11, 21)  # ω_max h ≫ 2.8: RK4 is unstable
    opts = IntegrationOptions(
        transient_revolutions=5, record_revolutions=1, steps_per_mesh_period=8
    )
    with pytest.raises(SimulationDiverged) as info:
        simulate(PAIR, Operating(), stiff, opts)
    err = info.value
    assert isinstance(err, ValueError)
    msg = str(err)
    assert "speed = 10000 r/min" in msg and "backlash b = 1e-05 m" in msg
    assert "steps per mesh period = 8" in msg
    assert err.time > 0 and err.parameters["operating"]["speed"] == Operating().speed
    assert "natural angular frequency × mesh period" in err.reason or "finite" in err.reason


def test_simulate_many_records_failures_and_goes_on(response):
    good = SimulationJob(PAIR, Operating(), TABLE, SHORT, label="good")
    bad = SimulationJob(
        PAIR,
        Operating(),
        StiffnessTable.constant(4.0e11, 21),
        IntegrationOptions(transient_revolutions=5, record_revolutions=1, steps_per_mesh_period=8),
        label="unstable",
    )
    wrong = {"pair": PAIR, "stiffness": StiffnessTable.constant(4e8, 20), "label": "mismatch"}
    out = simulate_many([good, bad, wrong, good])
    assert isinstance(out[0], Response) and isinstance(out[3], Response)
    assert isinstance(out[1], SimulationFailure) and out[1].error_type == "SimulationDiverged"
    assert out[1].label == "unstable" and "diverged" in out[1].reason
    assert json.loads(out[1].parameters_json)["integration"]["steps_per_mesh_period"] == 8
    assert isinstance(out[2], SimulationFailure) and "pinion_teeth = 20" in out[2].reason
    np.testing.assert_array_equal(out[0].state, out[3].state)  # deterministic
    # the good runs are the single simulate(PAIR, Operating(), TABLE, SHORT) run, field by field
    assert_same_response(out[0], response)
    assert_same_response(out[3], response)


def test_scenario_input_builds_the_table():
    scenario = Scenario(
        integration=IntegrationOptions(transient_revolutions=1, record_revolutions=1, keep_every=16)
    )
    r = simulate(scenario)
    assert r.parameters["stiffness"]["description"].startswith("potential-energy")
    assert r.parameters["crack"] is None
    assert r.time.size == 21 * 128 // 16
    # the scenario run is the explicit run with the healthy potential-energy table
    healthy = mesh_stiffness(PAIR, None, MeshOptions())
    lib = simulate(PAIR, Operating(), healthy, scenario.integration)
    assert r.parameters["stiffness"] == lib.parameters["stiffness"]
    assert_same_response(r, lib)
    assert np.abs(r.state[:, 4]).max() > 1e-6  # a loaded mesh, not an all-zero state


def whole(message: str) -> str:
    """A pattern matching exactly ``message`` (``pytest.raises`` searches)."""
    return f"^{re.escape(message)}$"


def test_bad_inputs_are_rejected_with_the_range():
    with pytest.raises(ValueError, match="method = 'euler' is not allowed"):
        simulate(PAIR, Operating(), TABLE, SHORT, method="euler")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="initial_state must be 10 finite numbers"):
        simulate(PAIR, Operating(), TABLE, SHORT, initial_state=np.zeros(6))
    with pytest.raises(ValueError, match=r"reference_rtol = 0.1 is out of range"):
        simulate(PAIR, Operating(), TABLE, SHORT, reference_rtol=0.1)
    with pytest.raises(ValueError, match="steady_state_tolerance"):
        IntegrationOptions(steady_state_tolerance=-1.0)
    # the whole messages: NAME = VALUE is out of range; allowed RANGE (open ends as parentheses)
    # and, for a choice, the allowed choices
    opts = "IntegrationOptions."
    cases = [
        (
            lambda: simulate(PAIR, Operating(), TABLE, SHORT, method="euler"),  # type: ignore[arg-type]
            "method = 'euler' is not allowed; choose 'fast' or 'reference'",
        ),
        (
            lambda: simulate(PAIR, Operating(), TABLE, SHORT, initial_state=np.zeros(6)),
            "initial_state must be 10 finite numbers [m, m/s], got shape (6,)",
        ),
        (
            lambda: simulate(PAIR, Operating(), TABLE, SHORT, initial_state=np.full(10, np.nan)),
            "initial_state must be 10 finite numbers [m, m/s], got shape (10,)",
        ),
        (
            lambda: simulate(PAIR, Operating(), TABLE, SHORT, reference_rtol=0.1),
            "reference_rtol = 0.1 is out of range; allowed (0, 0.01)",
        ),
        (
            lambda: simulate(PAIR, Operating(), TABLE, SHORT, reference_rtol=0.0),
            "reference_rtol = 0.0 is out of range; allowed (0, 0.01)",
        ),
        (
            lambda: IntegrationOptions(steady_state_tolerance=-1.0),
            opts + "steady_state_tolerance = -1 is out of range; allowed [0, 1)",
        ),
        (
            lambda: IntegrationOptions(steady_state_tolerance=1.0),
            opts + "steady_state_tolerance = 1 is out of range; allowed [0, 1)",
        ),
        (
            lambda: IntegrationOptions(steps_per_mesh_period=4),
            opts + "steps_per_mesh_period = 4 is out of range; allowed [8, 100000]",
        ),
        (
            lambda: IntegrationOptions(keep_every=0),
            opts + "keep_every = 0 is out of range; allowed [1, 1000000]",
        ),
    ]
    for call, message in cases:
        with pytest.raises(ValueError, match=whole(message)):
            call()
