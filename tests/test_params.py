"""Parameter objects: validation messages name the field, the value and the allowed range."""

from __future__ import annotations

import dataclasses
import math
import re
from typing import Any

import pytest

from gearfault import assumptions as A
from gearfault.params import (
    Crack,
    Gear,
    GearPair,
    IntegrationOptions,
    MeshOptions,
    Operating,
    Scenario,
    paper_gear,
    paper_pair,
    rad_per_s_to_rpm,
    rpm_to_rad_per_s,
)
from gearfault.simulator.labels import LabelThresholds


def _pinion(**changes):
    return dataclasses.replace(paper_gear("pinion"), **changes)


def test_paper_pair_is_table_1():
    pair = paper_pair()
    assert (pair.pinion.teeth, pair.gear.teeth) == (21, 65)
    assert pair.pinion.normal_module == pytest.approx(1.6e-3)
    assert math.degrees(pair.pinion.helix_angle) == pytest.approx(23.5)
    assert math.degrees(pair.gear.normal_pressure_angle) == pytest.approx(19.0)
    assert (pair.pinion.mass, pair.gear.mass) == (0.92, 1.45)
    assert pair.pinion.bearing_stiffness_y == 6.0e8 and pair.gear.bearing_stiffness_z == 1.5e8
    assert (pair.pinion.hand, pair.gear.hand) == ("right", "left")
    assert pair.face_width == pytest.approx(32e-3)


def test_objects_are_frozen():
    g = paper_gear()
    with pytest.raises(dataclasses.FrozenInstanceError):
        g.teeth = 30  # type: ignore[misc]


@pytest.mark.parametrize(
    ("changes", "pattern"),
    [
        ({"teeth": 21.5}, r"Gear\.teeth must be a whole number, got 21\.5"),
        ({"teeth": 3}, r"Gear\.teeth = 3 is out of range; allowed \[6, 1000\]"),
        ({"teeth": True}, r"Gear\.teeth must be a whole number"),
        ({"face_width": -0.01}, r"Gear\.face_width = -0\.01 m is out of range; allowed \(0, 2\] m"),
        (
            {"helix_angle": math.pi / 2},
            r"Gear\.helix_angle = 1\.5708 rad is out of range; allowed \[0, 1\.5708\) rad",
        ),
        ({"helix_angle": 2.0}, r"Gear\.helix_angle = 2 rad is out of range"),
        (
            {"poisson_ratio": 0.5},
            r"Gear\.poisson_ratio = 0\.5 is out of range; allowed \(0, 0\.5\)",
        ),
        ({"hand": "up"}, r"Gear\.hand = 'up' is not allowed; choose one of \('right', 'left'\)"),
        ({"mass": float("nan")}, r"Gear\.mass must be finite"),
        ({"normal_module": "1.6"}, r"Gear\.normal_module must be a real number, got '1\.6'"),
        (
            {"bore_radius": 0.02},
            r"Gear\.bore_radius = 0\.02 m is out of range; "
            r"it must be below the root radius 0\.0163",
        ),
    ],
)
def test_gear_rejects_bad_values_with_clear_messages(changes, pattern):
    with pytest.raises(ValueError, match=pattern):
        _pinion(**changes)


def test_integral_float_teeth_accepted_as_int():
    g = _pinion(teeth=21.0)
    assert g.teeth == 21 and isinstance(g.teeth, int)


def test_pair_requires_matching_module_and_opposite_hands():
    p, g = paper_gear("pinion"), paper_gear("gear")
    with pytest.raises(
        ValueError, match=r"pinion\.normal_module = 0\.0016 and gear\.normal_module = 0\.002"
    ):
        GearPair(pinion=p, gear=dataclasses.replace(g, normal_module=2e-3, bore_radius=0.02))
    with pytest.raises(ValueError, match="opposite hands"):
        GearPair(pinion=p, gear=dataclasses.replace(g, hand="right"))
    spur_p = dataclasses.replace(p, helix_angle=0.0)
    spur_g = dataclasses.replace(g, helix_angle=0.0, hand="right")
    assert GearPair(pinion=spur_p, gear=spur_g).ratio == pytest.approx(65 / 21)


def test_crack_validation():
    with pytest.raises(ValueError, match=r"Crack\.depth = -0\.001 m is out of range"):
        Crack(depth=-1e-3)
    with pytest.raises(
        ValueError, match=r"Crack\.angle = 0 rad is out of range; allowed \(0, 1\.5708\) rad"
    ):
        Crack(depth=1e-3, angle=0.0)
    with pytest.raises(ValueError, match=r"Crack\.gear = 'wheel' is not allowed"):
        Crack(depth=1e-3, gear="wheel")  # type: ignore[arg-type]
    assert Crack(depth=1e-3).angle == pytest.approx(math.radians(20))


def test_scenario_refuses_crack_past_centre_line_and_names_max_depth():
    from gearfault.simulator.mesh.geometry import max_crack_depth

    q_max = max_crack_depth(paper_gear("pinion"), math.radians(20))
    # the paper studies q up to 4 mm at 20°: that must be allowed
    assert q_max > 4e-3
    Scenario(crack=Crack(depth=4e-3))
    with pytest.raises(
        ValueError, match=r"crack tip would pass the tooth centre line; allowed \[0, 0\.004\d+\) m"
    ):
        Scenario(crack=Crack(depth=4.6e-3))
    # a steeper crack allows a deeper one: q_max ∝ 1/sin ν
    assert max_crack_depth(paper_gear("pinion"), math.radians(10)) == pytest.approx(
        q_max * math.sin(math.radians(20)) / math.sin(math.radians(10))
    )
    with pytest.raises(ValueError, match=r"Crack\.tooth = 30 is out of range; allowed \[0, 20\]"):
        Scenario(crack=Crack(depth=1e-3, tooth=30))


def test_operating_validation_and_units():
    op = Operating()
    assert op.speed_rpm == pytest.approx(10000.0)
    assert rad_per_s_to_rpm(rpm_to_rad_per_s(1234.5)) == pytest.approx(1234.5)
    with pytest.raises(
        ValueError, match=r"Operating\.mesh_damping_ratio = 1 is out of range; allowed \[0, 1\)"
    ):
        Operating(mesh_damping_ratio=1.0)
    with pytest.raises(ValueError, match=r"Operating\.backlash = -1e-06 m is out of range"):
        Operating(backlash=-1e-6)
    with pytest.raises(
        ValueError, match=r"Operating\.speed = 0 rad/s is out of range; allowed \(0, 100000\]"
    ):
        Operating(speed=0.0)


def test_option_objects_validate():
    with pytest.raises(
        ValueError, match=r"MeshOptions\.slices = 0 is out of range; allowed \[1, 2000\]"
    ):
        MeshOptions(slices=0)
    with pytest.raises(
        ValueError, match=r"IntegrationOptions\.steps_per_mesh_period must be a whole number"
    ):
        IntegrationOptions(steps_per_mesh_period=12.5)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="crack_weakens_root_segment must be true or false"):
        MeshOptions(crack_weakens_root_segment=1)  # type: ignore[arg-type]


# Where each assumption is the default: (dataclass, field).  The class's declared default
# and the value a default-built object carries must both be the assumption's value.
_FIELD_OF: dict[str, tuple[type[Any], str]] = {
    "ADDENDUM_COEFFICIENT": (Gear, "addendum_coefficient"),
    "DEDENDUM_COEFFICIENT": (Gear, "dedendum_coefficient"),
    "PROFILE_SHIFT": (Gear, "profile_shift"),
    "YOUNGS_MODULUS": (Gear, "youngs_modulus"),
    "POISSON_RATIO": (Gear, "poisson_ratio"),
    "CRACK_ANGLE": (Crack, "angle"),
    "CRACK_WEAKENS_ROOT_SEGMENT": (MeshOptions, "crack_weakens_root_segment"),
    "SPEED": (Operating, "speed"),
    "INPUT_TORQUE": (Operating, "input_torque"),
    "BACKLASH": (Operating, "backlash"),
    "MEAN_ERROR": (Operating, "mean_error"),
    "ERROR_AMPLITUDE": (Operating, "error_amplitude"),
    "ERROR_PHASE": (Operating, "error_phase"),
    "MESH_DAMPING_RATIO": (Operating, "mesh_damping_ratio"),
    "BEARING_DAMPING_RATIO": (Operating, "bearing_damping_ratio"),
    "SLICES": (MeshOptions, "slices"),
    "POSITIONS_PER_MESH_PERIOD": (MeshOptions, "positions_per_mesh_period"),
    "QUADRATURE_POINTS": (MeshOptions, "quadrature_points"),
    "STEPS_PER_MESH_PERIOD": (IntegrationOptions, "steps_per_mesh_period"),
    "TRANSIENT_REVOLUTIONS": (IntegrationOptions, "transient_revolutions"),
    "RECORD_REVOLUTIONS": (IntegrationOptions, "record_revolutions"),
    "LABEL_CHAOS_EVIDENCE": (LabelThresholds, "chaos_evidence"),
    "LABEL_FAULT_FLOOR": (LabelThresholds, "fault_floor"),
    "LABEL_SPREAD_FACTOR": (LabelThresholds, "spread_factor"),
    "LABEL_SPREAD_QUANTILE": (LabelThresholds, "spread_quantile"),
    "LABEL_RUN_FAULT_FRACTION": (LabelThresholds, "run_fault_fraction"),
}


def _default_instances(cls):
    if cls is Gear:
        return [paper_gear("pinion"), paper_gear("gear")]
    if cls is Crack:
        return [Crack(depth=1e-3)]
    return [cls()]


def _used_elsewhere():
    """(actual, expected) pairs for the assumptions that are not a dataclass field default:
    function defaults, module constants, sweep settings and the model formulas."""
    import importlib
    import inspect

    from gearfault.features import checks, indicators, speed, tsa
    from gearfault.reproduce.calibration import SWEEP_LIMITS
    from gearfault.reproduce.pipeline import ReproduceSettings, defaults_from_assumptions
    from gearfault.simulator.analysis import analyse_run
    from gearfault.simulator.mesh.compliance import (
        crack_section,
        hertz_specific_compliance,
        tooth_profile,
    )
    from gearfault.simulator.mesh.geometry import pair_geometry
    from gearfault.simulator.recipe import AnalysisSettings

    def default_arg(fn, name):
        return inspect.signature(fn).parameters[name].default

    pinion, pair = paper_gear("pinion"), paper_pair()
    held = defaults_from_assumptions()
    full, quick = ReproduceSettings.full(), ReproduceSettings.reduced()
    profile = tooth_profile(pinion)
    nu, q, e_mod = math.radians(20.0), 3e-3, 206e9
    alpha_t = math.atan(math.tan(math.radians(19.0)) / math.cos(math.radians(23.5)))
    beta_b = math.atan(math.tan(math.radians(23.5)) * math.cos(alpha_t))
    # the module (the package re-exports a function of the same name)
    sim = importlib.import_module("gearfault.simulator.dynamics.simulate")
    sim_source = inspect.getsource(sim)

    def ends(values):
        return (values[0], values[-1])

    return {
        "PINION_BORE_RADIUS": [(pinion.bore_radius, A.PINION_BORE_RADIUS.value)],
        "GEAR_BORE_RADIUS": [(paper_gear("gear").bore_radius, A.GEAR_BORE_RADIUS.value)],
        # I = m r_p^2 / 2 with r_p = z m_n / (2 cos beta)
        "INERTIA_MODEL": [
            (g.inertia, 0.5 * g.mass * (g.teeth * 1.6e-3 / math.cos(math.radians(23.5)) / 2) ** 2)
            for g in (pinion, paper_gear("gear"))
        ],
        # beta_b = 22.15 deg with alpha_t (22.35 deg with the printed alpha_n)
        "BASE_HELIX_ANGLE_RELATION": [
            (pair_geometry(pair).base_helix_angle, beta_b),
            (round(math.degrees(beta_b), 2), 22.15),
        ],
        "ROOT_SEGMENT_PROFILE": [
            (profile.root_half_thickness, profile.base_radius * math.sin(profile.base_half_angle))
        ],
        "CRACK_PENETRATION": [
            (crack_section(profile, q, nu).ligament, profile.root_half_thickness - q * math.sin(nu))
        ],
        # k_h per unit width = pi E / (4 (1 - nu^2)) for equal materials
        "HERTZ_CONTACT_MODEL": [
            (1.0 / hertz_specific_compliance(e_mod, 0.3, e_mod, 0.3), math.pi * e_mod / 3.64)
        ],
        # formulas whose effect is tested against ground truth elsewhere: the stiffness tests
        # (fillet term, slice weighting) and test_dynamics_model (mesh damping ratio)
        "FILLET_LOAD_DISTANCE": [(type(A.FILLET_LOAD_DISTANCE.value), str)],
        "SLICE_END_WEIGHTING": [(type(A.SLICE_END_WEIGHTING.value), str)],
        "MESH_DAMPING_DEFINITION": [(type(A.MESH_DAMPING_DEFINITION.value), str)],
        "SWEEP_ERROR_BACKLASH": [(held.held_for("error_amplitude")["backlash"], 3e-5)],
        "SWEEP_ERROR_MESH_DAMPING_RATIO": [
            (held.held_for("error_amplitude")["mesh_damping_ratio"], 0.08)
        ],
        "SWEEP_DAMPING_BACKLASH": [(held.held_for("mesh_damping_ratio")["backlash"], 1e-5)],
        "SWEEP_DAMPING_ERROR_AMPLITUDE": [
            (held.held_for("mesh_damping_ratio")["error_amplitude"], 4.5e-5)
        ],
        "SWEEP_SPEED_RANGE": [
            (ends(full.speed_values), A.SWEEP_SPEED_RANGE.value),
            (ends(quick.speed_values), A.SWEEP_SPEED_RANGE.value),
            (ends(full.waterfall_speeds), A.SWEEP_SPEED_RANGE.value),
            (tuple(round(rad_per_s_to_rpm(v), 9) for v in A.SWEEP_SPEED_RANGE.value), (1e3, 1.6e4)),
        ],
        "SWEEP_BACKLASH_RANGE": [
            (ends(full.backlash_values), A.SWEEP_BACKLASH_RANGE.value),
            (SWEEP_LIMITS["backlash"], A.SWEEP_BACKLASH_RANGE.value),
        ],
        "SWEEP_ERROR_AMPLITUDE_RANGE": [
            (ends(full.error_values), A.SWEEP_ERROR_AMPLITUDE_RANGE.value),
            (SWEEP_LIMITS["error_amplitude"], A.SWEEP_ERROR_AMPLITUDE_RANGE.value),
        ],
        "SWEEP_DAMPING_RANGE": [
            (ends(full.damping_values), A.SWEEP_DAMPING_RANGE.value),
            (SWEEP_LIMITS["mesh_damping_ratio"], A.SWEEP_DAMPING_RANGE.value),
        ],
        # module constants of the integrator (no parameter to read them from)
        "STEADY_STATE_MAX_PERIOD": [("int(A.STEADY_STATE_MAX_PERIOD.value)" in sim_source, True)],
        "STEADY_STATE_CONFIRMATIONS": [
            ("int(A.STEADY_STATE_CONFIRMATIONS.value)" in sim_source, True)
        ],
        # 10 whole tooth depths (1 + 1.25) * 1.6 mm = 36 mm
        "RUNAWAY_TOOTH_DEPTHS": [(round(sim.runaway_limit(pair), 12), 0.036)],
        "FEATURE_SHAFT_HARMONICS": [
            (tsa.DEFAULT_SHAFT_HARMONICS, A.FEATURE_SHAFT_HARMONICS.value),
            (default_arg(tsa.residual_signal, "shaft_harmonics"), 2),
            (default_arg(indicators.condition_indicators, "shaft_harmonics"), 2),
        ],
        "FEATURE_NB4_HALF_BAND": [
            (default_arg(indicators.nb4, "half_band"), None),
            (default_arg(indicators.condition_indicators, "nb4_half_band"), None),
        ],
        "LYAPUNOV_EXTENSION": [
            (default_arg(analyse_run, "lyapunov_extension"), 16),
            (AnalysisSettings().lyapunov_extension, A.LYAPUNOV_EXTENSION.value),
        ],
        "FEATURE_MIN_REVOLUTIONS": [
            (checks.MIN_REVOLUTIONS, A.FEATURE_MIN_REVOLUTIONS.value),
            (default_arg(speed.marks_from_period, "min_revolutions"), 3),
            (default_arg(speed.marks_from_speed, "min_revolutions"), 3),
            (default_arg(speed.marks_from_tachometer, "min_revolutions"), 3),
        ],
    }


def test_every_assumption_has_reasoning_and_is_used_as_default():
    names = [a.name for a in A.ALL]
    assert len(names) == len(set(names)) >= 15
    for a in A.ALL:
        assert len(a.reasoning) > 20, a.name
    assert Operating().input_torque == A.INPUT_TORQUE.value
    assert MeshOptions().slices == A.SLICES.value
    assert paper_gear("pinion").bore_radius == A.PINION_BORE_RADIUS.value
    # every assumption is checked where it is used, once: a new one must be added here
    elsewhere = _used_elsewhere()
    assert sorted([*_FIELD_OF, *elsewhere]) == sorted(names)
    for a in A.ALL:
        assert getattr(A, a.name) is a  # the name is the module constant's
        if a.name in _FIELD_OF:
            cls, name = _FIELD_OF[a.name]
            field = {f.name: f for f in dataclasses.fields(cls)}[name]
            assert field.default == a.value, (a.name, field.default)
            for obj in _default_instances(cls):
                assert getattr(obj, name) == a.value, (a.name, obj)
        else:
            for actual, expected in elsewhere[a.name]:
                if isinstance(expected, float):
                    assert actual == pytest.approx(expected, rel=1e-12), a.name
                else:
                    assert actual == expected, a.name


def test_inertia_solid_disc_of_pitch_radius():
    g = paper_gear("pinion")
    r = 21 * 1.6e-3 / math.cos(math.radians(23.5)) / 2
    assert g.inertia == pytest.approx(0.5 * 0.92 * r**2)
    assert _pinion(moment_of_inertia=2e-4).inertia == 2e-4


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"pair": None}, "Scenario.pair must be GearPair, got NoneType None"),
        ({"operating": {}}, "Scenario.operating must be Operating, got dict {}"),
        ({"crack": 3e-3}, "Scenario.crack must be Crack or None, got float"),
        ({"integration": 128}, "Scenario.integration must be IntegrationOptions, got int 128"),
    ],
)
def test_scenario_members_must_be_the_parameter_objects(change, message):
    """Scenario(pair=None) was accepted and failed later, deep inside a run."""
    with pytest.raises(ValueError, match=re.escape(message)):
        Scenario(**change)


def test_a_bad_value_names_its_owner_field_and_range_so_a_caller_can_rename_it():
    """ParameterError keeps the field apart from what is wrong, so the command line (and a
    config file) can put its own name for the parameter in front of the same detail."""
    from gearfault.params import IntegrationOptions, Operating, ParameterError

    with pytest.raises(ParameterError) as info:
        Operating(backlash=-1e-5)
    exc = info.value
    assert isinstance(exc, ValueError)
    assert (exc.owner, exc.name, exc.key) == ("Operating", "backlash", "Operating.backlash")
    assert str(exc) == "Operating.backlash = -1e-05 m is out of range; allowed [0, 0.01] m"
    assert (
        exc.for_flag("--backlash") == "--backlash = -1e-05 m is out of range; allowed [0, 0.01] m"
    )
    with pytest.raises(ParameterError) as info:
        IntegrationOptions(keep_every=0)
    assert info.value.key == "IntegrationOptions.keep_every"
    assert info.value.detail == " = 0 is out of range; allowed [1, 1000000]"
    import pickle  # (a worker's error may travel between processes)

    back = pickle.loads(pickle.dumps(info.value))
    assert (back.key, back.detail, str(back)) == (
        info.value.key,
        info.value.detail,
        str(info.value),
    )
