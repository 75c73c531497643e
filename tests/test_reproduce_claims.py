"""Claims, calibration objective and scorecard evaluation (fast; no long sweeps)."""

from __future__ import annotations

import json
import math
import re

import numpy as np
import pytest

from gearfault.params import Crack, IntegrationOptions, MeshOptions, Operating, paper_pair
from gearfault.reproduce.calibration import (
    KEY_VALUES,
    DefaultSet,
    analyse_point,
    probe_points,
    state_matches,
)
from gearfault.reproduce.claims import CLAIMS, Window, claim
from gearfault.reproduce.scorecard import (
    ClaimResult,
    Scorecard,
    impact_spacing,
    line_levels,
    model_intervals,
    stiffness_claims,
    verdict_from_agreement,
    verdict_from_checks,
    window_agreement,
)
from gearfault.simulator.sweep import BifurcationResult, SweepPoint


# --------------------------------------------------------------------------------- claims
def test_every_claim_c1_to_c11_is_defined_with_the_papers_windows() -> None:
    assert list(CLAIMS) == [f"C{i}" for i in range(1, 12)]
    c6 = claim("C6").windows
    assert [(w.low, w.high) for w in c6] == [
        (0.0, 1.2e-5),
        (1.75e-5, 2.8e-5),
        (2.9e-5, 3.6e-5),
        (4.25e-5, math.inf),
    ]
    assert claim("C9").windows[0].high == pytest.approx(2.7e-5)
    assert [w.healthy for w in claim("C10").windows] == ["irregular", "doubled", "period-1"]


def test_unknown_claim_and_bad_window_are_refused() -> None:
    with pytest.raises(ValueError, match="C99"):
        claim("C99")
    with pytest.raises(ValueError, match="low"):
        Window(2.0, 1.0, "periodic", None, "")
    with pytest.raises(ValueError, match="chaos"):
        Window(0.0, 1.0, "chaos", None, "")


# --------------------------------------------------------------------------------- matching
@pytest.mark.parametrize(
    ("summary", "expected", "truth"),
    [
        ({"state": "periodic", "mesh_period": 1}, "period-1", True),
        ({"state": "periodic", "mesh_period": 2}, "period-1", False),
        ({"state": "periodic", "mesh_period": 2}, "doubled", True),
        ({"state": "periodic", "mesh_period": 4}, "doubled", True),
        ({"state": "periodic", "mesh_period": 6}, "doubled", False),
        ({"state": "periodic", "mesh_period": 21}, "regular", True),
        ({"state": "chaotic", "mesh_period": None}, "regular", False),
        ({"state": "chaotic", "mesh_period": None}, "chaotic", True),
        ({"state": "quasi-periodic", "mesh_period": None}, "chaotic", False),
        ({"state": "quasi-periodic", "mesh_period": None}, "irregular", True),
        ({"state": "periodic", "mesh_period": 5}, "irregular", False),
        ({"state": "failed"}, "irregular", False),
    ],
)
def test_state_matches_follows_the_stated_vocabulary(summary, expected, truth) -> None:
    assert state_matches(summary, expected) is truth


def test_probe_points_lie_strictly_inside_their_windows_and_the_sweep_range() -> None:
    pts = probe_points(per_window=3)
    assert {p.claim for p in pts} == {"C6", "C7", "C8", "C9", "C10"}
    for p in pts:
        c = CLAIMS[p.claim]
        inside = [w for w in c.windows if w.contains(p.value)]
        assert inside, p
        w = inside[0]
        if w.low != w.high:
            assert w.low < p.value < min(w.high, 5e-5 if p.sweep != "mesh_damping_ratio" else 0.08)
    assert sum(p.claim == "C6" for p in pts) == 12
    with pytest.raises(ValueError, match="C1"):
        probe_points(("C1",))


def test_default_set_builds_each_sweeps_operating_point() -> None:
    d = DefaultSet.build(
        80.0, 0.03, {"error_amplitude": {"backlash": 3e-5, "mesh_damping_ratio": 0.08}}
    )
    op = d.operating("error_amplitude", 2e-5)
    assert (op.input_torque, op.bearing_damping_ratio) == (80.0, 0.03)
    assert (op.backlash, op.error_amplitude, op.mesh_damping_ratio) == (3e-5, 2e-5, 0.08)
    # unspecified sweeps hold the paper's key values
    op_b = d.operating("backlash", 4e-5)
    assert op_b.error_amplitude == KEY_VALUES["error_amplitude"]
    assert op_b.mesh_damping_ratio == KEY_VALUES["mesh_damping_ratio"]
    assert d.deviations() == 2
    with pytest.raises(ValueError, match="holds"):
        DefaultSet.build(50.0, 0.02, {"backlash": {"backlash": 1e-5}})


def test_scaling_torque_backlash_and_error_together_scales_the_response() -> None:
    """The piecewise-linear model is homogeneous of degree 1 in (T₁, b, er₁, e₀): the basis of
    reading the calibration (the torque sets the absolute scale of the windows)."""
    from gearfault.simulator.analysis import analyse_run
    from gearfault.simulator.mesh.stiffness import mesh_stiffness

    pair = paper_pair()
    table = mesh_stiffness(pair, Crack(depth=3e-3), MeshOptions())
    opts = IntegrationOptions(transient_revolutions=30, record_revolutions=6)
    base = Operating(
        input_torque=100.0, backlash=1e-5, error_amplitude=3e-5, mesh_damping_ratio=0.065
    )
    twice = Operating(
        input_torque=200.0, backlash=2e-5, error_amplitude=6e-5, mesh_damping_ratio=0.065
    )
    a = analyse_run(pair, base, table, opts, lyapunov=False)
    b = analyse_run(pair, twice, table, opts, lyapunov=False)
    assert a.state == b.state == "periodic"
    assert a.mesh_period == b.mesh_period == 21
    scale = np.abs(a.mesh_strobe_state).max(axis=0)
    assert np.max(np.abs(b.mesh_strobe_state - 2.0 * a.mesh_strobe_state) / scale) < 1e-9


def test_analyse_point_reports_period_1_without_the_exponent_and_chaos_with_it() -> None:
    opts = IntegrationOptions(transient_revolutions=40, record_revolutions=10)
    regular = analyse_point(
        Operating(
            input_torque=100.0, backlash=1e-5, error_amplitude=3e-5, mesh_damping_ratio=0.065
        ),
        0.0,
        opts,
    )
    assert regular["state"] == "periodic" and regular["mesh_period"] == 1
    assert math.isnan(regular["lyapunov"])  # periodic: no exponent needed
    chaotic = analyse_point(
        Operating(
            input_torque=100.0, backlash=4.5e-5, error_amplitude=3e-5, mesh_damping_ratio=0.065
        ),
        0.0,
        opts,
    )
    assert chaotic["state"] == "chaotic"
    assert chaotic["lyapunov"] > 3 * chaotic["lyapunov_std"] > 0


# --------------------------------------------------------------------------------- verdicts
def test_verdict_rules() -> None:
    assert verdict_from_agreement(0.8) == "reproduced"
    assert verdict_from_agreement(0.79) == "partly"
    assert verdict_from_agreement(0.5) == "partly"
    assert verdict_from_agreement(0.49) == "not reproduced"
    assert verdict_from_agreement(math.nan) == "not reproduced"
    assert verdict_from_checks({"a": True, "b": True}) == "reproduced"
    assert verdict_from_checks({"a": True, "b": False}) == "partly"
    assert verdict_from_checks({"a": True, "b": False, "c": False}) == "not reproduced"
    with pytest.raises(ValueError, match=re.escape("checks must not be empty")):
        verdict_from_checks({})
    with pytest.raises(
        ValueError,
        match=re.escape(
            "verdict = 'maybe' is not one of ('reproduced', 'partly', 'not reproduced')"
        ),
    ):
        ClaimResult("C1", "5", "t", "p", "m", {}, "maybe")


# --------------------------------------------------------------------------------- C1–C3
def test_stiffness_claims_against_the_stiffness_models_documented_numbers() -> None:
    """C1 and C3 hold; C2 holds in order but not "ever more slowly" (docs/notes/stiffness.md:
    mean loss 0.138 / 0.343 / 0.629 % at q = 1 / 2 / 3 mm, minimum loss 0.85 / 1.94 / 3.50 %
    at ν = 15 / 30 / 50°; the model's numbers, not the paper's: the mean losses equal the
    face integral of the cracked tooth, test_stiffness_convergence)."""
    from gearfault.simulator.mesh.stiffness import mesh_stiffness

    pair, mesh = paper_pair(), MeshOptions()
    healthy = mesh_stiffness(pair, None, mesh)
    by_depth = {q: mesh_stiffness(pair, Crack(depth=q), mesh) for q in (1e-3, 2e-3, 3e-3)}
    by_angle = {
        a: mesh_stiffness(pair, Crack(depth=1e-3, angle=math.radians(a)), mesh)
        for a in (15.0, 30.0, 50.0)
    }
    c1, c2, c3 = stiffness_claims(healthy, by_depth, by_angle)
    assert c1.verdict == "reproduced" and c3.verdict == "reproduced"
    assert np.allclose(c1.numbers["mean_loss"], [0.00138, 0.00343, 0.00629], atol=6e-6)
    assert np.allclose(c2.numbers["minimum_loss"], [0.0085, 0.0194, 0.0350], atol=6e-5)
    assert c2.numbers["checks"]["falls with angle (mean and minimum)"] is True
    assert c2.numbers["checks"]["ever more slowly (loss per degree shrinks)"] is False
    assert c2.verdict == "partly" and "convex" in c2.explanation
    assert c3.numbers["depth_effect_minimum"] > c3.numbers["angle_effect_minimum"]


# --------------------------------------------------------------------------------- spectra
class _Signal:
    """Duck-typed response: an amplitude-modulated mesh tone over whole revolutions."""

    def __init__(self, mu: float, revolutions: int = 8, teeth: int = 21, f_r: float = 166.0):
        self.rotation_frequency = f_r
        self.mesh_frequency = teeth * f_r
        n = revolutions * teeth * 32
        self.time = np.arange(n) / (teeth * 32 * f_r)
        self.sample_interval = self.time[1]
        w = 2 * np.pi * f_r * self.time
        self._x = 1e-6 * (1 + mu * np.cos(w)) * np.cos(teeth * w)
        self.mesh_force = np.cos(w - 0.3) + 0.01 * np.cos(teeth * w)
        self.contact_loss = np.zeros(n, dtype=bool)

    def displacement(self, dof: str) -> np.ndarray:
        assert dof == "y1"
        return self._x


def test_line_levels_read_the_am_sidebands_exactly() -> None:
    lv = line_levels(_Signal(mu=0.2))
    assert lv["carrier_m"] == pytest.approx(1e-6, rel=1e-9)
    assert lv["max_sideband_ratio"] == pytest.approx(0.1, rel=1e-9)  # μ/2
    assert lv["mean_sideband_ratio"] == pytest.approx(0.1 / 3, rel=1e-9)  # only m = ±1
    assert line_levels(_Signal(mu=0.0))["max_sideband_ratio"] < 1e-12


def test_impact_spacing_is_one_revolution_for_a_once_per_revolution_peak() -> None:
    sig = _Signal(mu=0.1)
    imp = impact_spacing(sig)
    assert imp["mean_spacing_s"] == pytest.approx(1 / 166.0, rel=1e-3)
    assert imp["spacing_std_s"] < 1e-3 / 166.0


# --------------------------------------------------------------------------------- windows
def _point(depth: float, i: int, value: float, state: str, period: int) -> SweepPoint:
    return SweepPoint(
        crack_depth=depth,
        branch="independent",
        value_index=i,
        value=value,
        status="ok",
        failure="",
        state=state,
        detail=state,
        mesh_period=period,
        revolution_period=max(1, period // 21) if period else 0,
        lyapunov=math.nan,
        lyapunov_std=math.nan,
        k01=math.nan,
        decided_by="period",
        agreement=True,
        mesh_y1=np.zeros(3),
        revolution_y1=np.zeros(1),
        mesh_states=np.zeros((0, 10)),
        revolution_states=np.zeros((0, 10)),
        amplitude=1e-6,
    )


def _sweep() -> BifurcationResult:
    values = np.array([0.5e-5, 1.0e-5, 2.0e-5, 2.5e-5, 3.2e-5, 4.6e-5])
    healthy = ["periodic", "periodic", "chaotic", "periodic", "chaotic", "chaotic"]
    cracked = ["periodic", "chaotic", "chaotic", "chaotic", "periodic", "chaotic"]
    pts = [
        _point(0.0, i, v, s, 1 if s == "periodic" else 0)
        for i, (v, s) in enumerate(zip(values, healthy, strict=True))
    ]
    pts += [
        _point(3e-3, i, v, s, 21 if s == "periodic" else 0)
        for i, (v, s) in enumerate(zip(values, cracked, strict=True))
    ]
    return BifurcationResult(
        "backlash",
        "m",
        values,
        (0.0, 3e-3),
        "none",
        tuple(pts),
        json.dumps({}),
        json.dumps({"pinion_teeth": 21}),
    )


def test_window_agreement_counts_matching_points_per_window_and_depth() -> None:
    agree = window_agreement(_sweep(), CLAIMS["C6"])
    w = agree["windows"]
    assert w[0]["per_depth"]["0"] == {"expected": "periodic", "n": 2, "matched": 2, "fraction": 1.0}
    assert w[0]["per_depth"]["0.003"]["matched"] == 1
    assert w[1]["per_depth"]["0"]["fraction"] == 0.5
    assert w[1]["per_depth"]["0.003"]["fraction"] == 1.0
    assert w[2]["per_depth"]["0"]["fraction"] == 0.0 and w[2]["per_depth"]["0.003"]["fraction"] == 1
    assert w[3]["per_depth"]["0"]["fraction"] == 1.0
    assert agree["agreement"] == pytest.approx((1 + 0.5 + 0.5 + 1 + 0 + 1 + 1 + 1) / 8)


def test_model_intervals_merge_equal_neighbours() -> None:
    iv = model_intervals(_sweep().branch(0.0))
    assert [(i["label"], i["n"]) for i in iv] == [
        ("period-1", 2),
        ("chaotic", 1),
        ("period-1", 1),
        ("chaotic", 2),
    ]
    assert iv[-1]["low"] == 3.2e-5 and iv[-1]["high"] == 4.6e-5


def test_scorecard_writes_markdown_and_json(tmp_path) -> None:
    c = ClaimResult(
        "C1",
        "5",
        "t",
        "paper says",
        "model gives 1 %",
        {"x": np.float64(1.0), "y": math.nan},
        "partly",
        "because",
        ("fig05.png",),
    )
    card = Scorecard((c,), {"input_torque": 100.0}, {"quick": True}, {"total": 1.0})
    js, md = card.write(tmp_path)
    data = Scorecard.load(js)
    assert data["claims"][0]["numbers"] == {"x": 1.0, "y": None}
    assert data["counts"] == {"reproduced": 0, "partly": 1, "not reproduced": 0}
    text = md.read_text(encoding="utf-8")
    assert "**partly**" in text and "because" in text and "fig05.png" in text


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"crack_depths": (-1e-3,)}, "ReproduceSettings.crack_depths: Crack.depth = -0.001 m"),
        ({"crack_depths": (0.0, 9e-3)}, "the crack tip would pass the tooth centre line"),
        ({"backlash_values": (-1e-6,)}, "ReproduceSettings.backlash_values: Operating.backlash"),
        ({"speed_values": ()}, "ReproduceSettings.speed_values = (): give a non-empty"),
        ({"damping_values": (2.0,)}, "Operating.mesh_damping_ratio = 2 is out of range"),
        ({"response_revolutions": -2}, "ReproduceSettings.response_revolutions = -2"),
        ({"response_samples_per_mesh_period": 7}, "= 7 must divide the steps per mesh period"),
        ({"detail_depth": 0.0}, "ReproduceSettings.detail_depth = 0 is out of range"),
    ],
)
def test_reproduce_settings_are_validated_at_construction(change, message):
    """A helper's audit built settings with negative depths and backlash, no revolutions and a
    sample count that divides nothing: all accepted until a run failed or drew nonsense."""
    import dataclasses

    from gearfault.reproduce.pipeline import ReproduceSettings

    with pytest.raises(ValueError, match=re.escape(message)):
        dataclasses.replace(ReproduceSettings.reduced(), **change)
    full = ReproduceSettings.full()
    assert dataclasses.replace(full, crack_depths=[0, 1e-3]).crack_depths == (0.0, 1e-3)


def test_calibration_candidates_are_validated_at_construction():
    """DefaultSet(-5 N·m, …) and a SearchSpace with a negative torque were accepted."""
    from gearfault.reproduce.calibration import DefaultSet, SearchSpace

    good = DefaultSet.build(50.0, 0.02, {})
    with pytest.raises(ValueError, match=r"DefaultSet: Operating.input_torque = -5 N·m"):
        DefaultSet(-5.0, 0.02, good.held)
    bad_value = tuple(
        (sweep, (("error_amplitude", -1.0), values[1])) if sweep == "backlash" else (sweep, values)
        for sweep, values in good.held
    )
    with pytest.raises(ValueError, match=r"DefaultSet: Operating.error_amplitude = -1 m"):
        DefaultSet(50.0, 0.02, bad_value)
    # incomplete or repeated: each sweep once, each with exactly its two fields (a review)
    with pytest.raises(ValueError, match=r"held names the sweeps \[\]; give each of"):
        DefaultSet(50.0, 0.02, ())
    with pytest.raises(ValueError, match=r"held names the sweeps \['backlash', 'backlash'"):
        DefaultSet(50.0, 0.02, (good.held[0], good.held[0], good.held[2]))
    one_field = ((good.held[0][0], good.held[0][1][:1]), *good.held[1:])
    with pytest.raises(ValueError, match=r"held\['backlash'\] gives \['error_amplitude'\]"):
        DefaultSet(50.0, 0.02, one_field)
    with pytest.raises(ValueError, match=r"SearchSpace: Operating.input_torque = -1 N·m"):
        SearchSpace((-1.0,), (0.02,), ())
    with pytest.raises(ValueError, match=r"SearchSpace: held\['backlash'\] must give two"):
        SearchSpace((50.0,), (0.02,), (("backlash", ((1e-5,), ())),))
    assert DefaultSet.build(50.0, 0.02, {}).deviations() == 0
    assert len(SearchSpace.default(quick=True).held_grid("backlash")) == 2
