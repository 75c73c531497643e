"""Involute geometry against MODEL_NOTES §1 and a textbook spur pair computed by hand."""

from __future__ import annotations

import dataclasses
import math
from typing import Literal

import pytest

from gearfault.params import Gear, GearPair, paper_pair
from gearfault.simulator.mesh import geometry as G


def test_paper_pair_check_values_model_notes_1():
    pair = paper_pair()
    geo = G.pair_geometry(pair)
    assert math.degrees(geo.transverse_pressure_angle) == pytest.approx(20.58, abs=0.005)
    assert math.degrees(geo.base_helix_angle) == pytest.approx(22.15, abs=0.005)
    assert geo.base_radius_1 * 1e3 == pytest.approx(17.15, abs=0.005)
    assert geo.base_radius_2 * 1e3 == pytest.approx(53.08, abs=0.005)
    assert geo.root_radius_1 * 1e3 == pytest.approx(16.32, abs=0.005)
    assert geo.root_radius_2 * 1e3 == pytest.approx(54.70, abs=0.005)
    # the two branches of the stiffness model
    assert geo.base_radius_1 > geo.root_radius_1
    assert geo.base_radius_2 < geo.root_radius_2
    assert geo.transverse_contact_ratio == pytest.approx(1.53, abs=0.006)
    assert geo.overlap_ratio == pytest.approx(2.54, abs=0.006)
    assert G.mesh_frequency(pair, 10000 * 2 * math.pi / 60) == pytest.approx(3500.0)


def test_paper_base_helix_uses_textbook_relation_not_printed_one():
    pair = paper_pair()
    printed = math.degrees(math.atan(math.tan(math.radians(23.5)) * math.cos(math.radians(19))))
    assert printed == pytest.approx(22.35, abs=0.005)
    assert math.degrees(G.base_helix_angle(pair.pinion)) != pytest.approx(printed, abs=0.1)


def _spur(z: int, hand: Literal["right", "left"] = "right") -> Gear:
    return Gear(
        teeth=z,
        normal_module=2e-3,
        normal_pressure_angle=math.radians(20),
        helix_angle=0.0,
        hand=hand,
        face_width=20e-3,
        mass=1.0,
        bore_radius=5e-3,
        bearing_stiffness_y=1e8,
        bearing_stiffness_z=1e8,
    )


def test_textbook_spur_pair_by_hand():
    # z = 20/40, m = 2 mm, α = 20°, standard addendum 1 m, dedendum 1.25 m, no shift.
    # Hand values: r = 20 / 40 mm, r_b = r cos 20° = 18.7939 / 37.5877 mm, r_a = 22 / 42 mm,
    # r_f = 17.5 / 37.5 mm, a = 60 mm, path of contact
    # g = √(22² − 18.7939²) + √(42² − 37.5877²) − 60 sin 20°
    #   = 11.4363 + 18.7394 − 20.5212 = 9.6545 mm,
    # p_b = π m cos α = 5.9043 mm, ε_α = 1.6352.
    pair = GearPair(pinion=_spur(20), gear=_spur(40))
    geo = G.pair_geometry(pair)
    assert geo.pitch_radius_1 * 1e3 == pytest.approx(20.0)
    assert geo.base_radius_2 * 1e3 == pytest.approx(37.5877, abs=1e-4)
    assert geo.tip_radius_1 * 1e3 == pytest.approx(22.0)
    assert geo.root_radius_2 * 1e3 == pytest.approx(37.5)
    assert geo.centre_distance * 1e3 == pytest.approx(60.0)
    assert geo.path_of_contact * 1e3 == pytest.approx(9.6545, abs=2e-4)
    assert geo.base_pitch * 1e3 == pytest.approx(5.9043, abs=1e-4)
    assert geo.transverse_contact_ratio == pytest.approx(1.6352, abs=2e-4)
    # start of active profile: r_SAP1 = √(r_b1² + (a sin α − √(r_a2² − r_b2²))²)
    #   = √(18.7939² + (20.5212 − 18.7394)²) = 18.8781 mm;
    # r_SAP2 = √(37.5877² + (20.5212 − 11.4363)²) = 38.6700 mm
    assert geo.sap_radius_1 * 1e3 == pytest.approx(18.8781, abs=1e-4)
    assert geo.sap_radius_2 * 1e3 == pytest.approx(38.6700, abs=1e-4)
    assert geo.overlap_ratio == 0.0
    assert geo.base_helix_angle == 0.0
    # tooth half-angle on the base circle: π/(2z) + inv 20° = 0.0785398 + 0.0149044
    assert G.base_half_tooth_angle(pair.pinion) == pytest.approx(0.0934442, abs=1e-6)


def test_involute_and_its_inverse():
    for deg in (5.0, 20.0, 35.0, 60.0):
        a = math.radians(deg)
        assert G.inverse_involute(G.involute(a)) == pytest.approx(a, abs=1e-13)
    assert G.involute(math.radians(20)) == pytest.approx(0.0149044, abs=1e-7)


def test_profile_shift_raises_working_pressure_angle_and_centre_distance():
    p = dataclasses.replace(_spur(20), profile_shift=0.3)
    g = dataclasses.replace(_spur(40), profile_shift=0.2)
    geo = G.pair_geometry(GearPair(pinion=p, gear=g))
    # inv α_w = inv 20° + 2 tan 20° (0.5)/60
    inv_w = G.involute(math.radians(20)) + 2 * math.tan(math.radians(20)) * 0.5 / 60
    assert G.involute(geo.working_pressure_angle) == pytest.approx(inv_w, rel=1e-12)
    # solved by hand (Newton on tan α − α): α_w = 22.3167°, a_w = a cos α / cos α_w = 60.9465 mm
    assert math.degrees(geo.working_pressure_angle) == pytest.approx(22.3167, abs=1e-4)
    assert geo.centre_distance * 1e3 == pytest.approx(60.9465, abs=1e-4)
    # shifted tip and root radii
    assert geo.tip_radius_1 * 1e3 == pytest.approx(22.6)
    assert geo.root_radius_1 * 1e3 == pytest.approx(18.1)


def test_start_of_active_profile_lies_between_base_and_tip():
    geo = G.pair_geometry(paper_pair())
    assert geo.base_radius_1 < geo.sap_radius_1 < geo.tip_radius_1
    assert geo.base_radius_2 < geo.sap_radius_2 < geo.tip_radius_2
    # roll distance from SAP to tip equals the path of contact
    tip_roll = math.sqrt(geo.tip_radius_1**2 - geo.base_radius_1**2)
    assert tip_roll - geo.line_of_action_start_1 == pytest.approx(geo.path_of_contact, rel=1e-12)
