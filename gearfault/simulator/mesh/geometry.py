"""Involute geometry of a helical pair (transverse plane plus the helix).

Small pure functions over the parameter objects of :mod:`gearfault.params`; all lengths in m,
angles in rad, frequencies in Hz.  Conventions (ISO 21771):

* transverse module m_t = m_n / cos β, transverse pressure angle tan α_t = tan α_n / cos β;
* base helix angle tan β_b = tan β cos α_t (the paper prints α_n; see
  :data:`gearfault.assumptions.BASE_HELIX_ANGLE_RELATION`);
* profile-shifted pairs run at the working pressure angle α_wt of
  inv α_wt = inv α_t + 2 tan α_n (x₁ + x₂)/(z₁ + z₂), centre distance a_w.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from gearfault.params import Crack, Gear, GearPair, ParameterError

__all__ = [
    "PairGeometry",
    "addendum_radius",
    "base_half_tooth_angle",
    "base_helix_angle",
    "base_pitch",
    "base_radius",
    "check_crack",
    "crack_start_half_thickness",
    "half_tooth_angle_at",
    "inverse_involute",
    "involute",
    "max_crack_depth",
    "mesh_frequency",
    "pair_geometry",
    "pitch_radius",
    "root_radius",
    "transverse_module",
    "transverse_pressure_angle",
]


def involute(alpha: float) -> float:
    """inv α = tan α − α [rad]."""
    return math.tan(alpha) - alpha


def inverse_involute(value: float) -> float:
    """The angle α [rad] in [0, π/2) with inv α = ``value`` [rad] (Newton iteration, to 1e-15)."""
    if value < 0:
        raise ValueError(f"inverse_involute: value = {value:g} must be ≥ 0")
    if value == 0:
        return 0.0
    alpha = (3.0 * value) ** (1.0 / 3.0)  # series start: inv α ≈ α³/3
    alpha = min(alpha, 1.5)
    for _ in range(60):
        f = math.tan(alpha) - alpha - value
        d = math.tan(alpha) ** 2
        step = f / d
        alpha -= step
        if abs(step) < 1e-16:
            break
    return alpha


def transverse_module(gear: Gear) -> float:
    """Transverse module m_t = m_n / cos β [m]."""
    return gear.normal_module / math.cos(gear.helix_angle)


def transverse_pressure_angle(gear: Gear) -> float:
    """Transverse pressure angle α_t = atan(tan α_n / cos β) [rad]."""
    return math.atan(math.tan(gear.normal_pressure_angle) / math.cos(gear.helix_angle))


def pitch_radius(gear: Gear) -> float:
    """Reference (pitch) radius r = z m_t / 2 [m]."""
    return gear.teeth * transverse_module(gear) / 2.0


def base_radius(gear: Gear) -> float:
    """Base radius r_b = r cos α_t [m]."""
    return pitch_radius(gear) * math.cos(transverse_pressure_angle(gear))


def addendum_radius(gear: Gear) -> float:
    """Tip radius r_a = r + (h_a* + x) m_n [m]."""
    return (
        pitch_radius(gear) + (gear.addendum_coefficient + gear.profile_shift) * gear.normal_module
    )


def root_radius(gear: Gear) -> float:
    """Root radius r_f = r − (h_f* − x) m_n [m]."""
    return (
        pitch_radius(gear) - (gear.dedendum_coefficient - gear.profile_shift) * gear.normal_module
    )


def base_helix_angle(gear: Gear) -> float:
    """Base helix angle β_b = atan(tan β cos α_t) [rad] (ISO 21771)."""
    return math.atan(math.tan(gear.helix_angle) * math.cos(transverse_pressure_angle(gear)))


def base_pitch(gear: Gear) -> float:
    """Transverse base pitch p_bt = 2π r_b / z [m]."""
    return 2.0 * math.pi * base_radius(gear) / gear.teeth


def base_half_tooth_angle(gear: Gear) -> float:
    """Half tooth angle on the base circle α₂ = (π/2 + 2x tan α_n)/z + inv α_t [rad].

    The angle, seen from the gear centre, between the tooth centre line and the point where
    the involute flank leaves the base circle (Yang & Lin 1987; Tian 2004).
    """
    z = gear.teeth
    return (math.pi / 2.0 + 2.0 * gear.profile_shift * math.tan(gear.normal_pressure_angle)) / z + (
        involute(transverse_pressure_angle(gear))
    )


def half_tooth_angle_at(gear: Gear, radius: float) -> float:
    """Half tooth angle [rad] of the involute flank at ``radius`` [m] (r ≥ r_b)."""
    rb = base_radius(gear)
    if radius < rb * (1.0 - 1e-12):
        raise ValueError(
            f"half_tooth_angle_at: radius = {radius:g} m is below the base radius {rb:g} m"
        )
    alpha = math.acos(min(1.0, rb / radius))
    return base_half_tooth_angle(gear) - involute(alpha)


def crack_start_half_thickness(gear: Gear) -> float:
    """Half tooth thickness h_r [m] where a root crack starts: on the root circle.

    With r_b > r_f the flank between the root and base circles is the straight segment
    parallel to the tooth centre line through the base point (Ma et al. 2015; the seed paper's
    h_c1 = r_b sin α₂ − q sin ν), so h_r = r_b sin α₂ and the tooth never widens upward from
    the crack start (the q → 0 limit of the Chen & Shao crack model is then the healthy
    tooth); with r_b ≤ r_f it is the involute's r_f sin ψ(r_f).
    """
    rb, rf = base_radius(gear), root_radius(gear)
    if rb > rf:
        return rb * math.sin(base_half_tooth_angle(gear))
    return rf * math.sin(half_tooth_angle_at(gear, rf))


def max_crack_depth(gear: Gear, angle: float) -> float:
    """Largest crack depth q [m] at crack angle ``angle`` [rad] whose tip stays short of the
    tooth centre line: q sin ν < h_r (h_r from :func:`crack_start_half_thickness`)."""
    if not 0.0 < angle < math.pi / 2:
        raise ValueError(f"max_crack_depth: angle = {angle:g} rad; allowed (0, {math.pi / 2:g})")
    return crack_start_half_thickness(gear) / math.sin(angle)


def check_crack(pair: GearPair, crack: Crack) -> None:
    """Raise ``ValueError`` if the crack's tip would pass the tooth centre line."""
    gear = pair.member(crack.gear)
    q_max = max_crack_depth(gear, crack.angle)
    if crack.depth >= q_max:
        raise ParameterError(
            "Crack",
            "depth",
            f" = {crack.depth:g} m is out of range for the {crack.gear} at crack angle "
            f"{math.degrees(crack.angle):.4g}°: the crack tip would pass the tooth centre line; "
            f"allowed [0, {q_max:.6g}) m at that angle",
        )


def mesh_frequency(pair: GearPair, speed: float) -> float:
    """Mesh frequency f_m = z₁ Ω₁ / (2π) [Hz] at pinion speed ``speed`` [rad/s]."""
    return pair.pinion.teeth * speed / (2.0 * math.pi)


@dataclass(frozen=True)
class PairGeometry:
    """The geometry of a pair, computed once (all SI: m, rad).

    Attributes hold, per gear where relevant (``_1`` pinion, ``_2`` gear): transverse module
    and pressure angle, pitch/base/tip/root radii, base helix angle, working pressure angle and
    centre distance, transverse base pitch, length of the path of contact along the transverse
    line of action, transverse and overlap contact ratios, the start-of-active-profile radii,
    and the length of the contact lines' projection along the line of action over the face
    width (B tan β_b).
    """

    transverse_module: float
    transverse_pressure_angle: float
    working_pressure_angle: float
    centre_distance: float
    base_helix_angle: float
    pitch_radius_1: float
    pitch_radius_2: float
    base_radius_1: float
    base_radius_2: float
    tip_radius_1: float
    tip_radius_2: float
    root_radius_1: float
    root_radius_2: float
    base_pitch: float
    path_of_contact: float
    transverse_contact_ratio: float
    overlap_ratio: float
    sap_radius_1: float
    sap_radius_2: float
    face_advance: float

    @property
    def total_contact_ratio(self) -> float:
        """ε_γ = ε_α + ε_β."""
        return self.transverse_contact_ratio + self.overlap_ratio

    @property
    def line_of_action_start_1(self) -> float:
        """Roll distance [m] along the line of action, from the pinion's base-circle tangency
        point, where contact starts (pinion start of active profile)."""
        return math.sqrt(max(self.sap_radius_1**2 - self.base_radius_1**2, 0.0))


def pair_geometry(pair: GearPair) -> PairGeometry:
    """Compute :class:`PairGeometry` for ``pair``."""
    p, g = pair.pinion, pair.gear
    alpha_t = transverse_pressure_angle(p)
    inv_w = involute(alpha_t) + 2.0 * math.tan(p.normal_pressure_angle) * (
        p.profile_shift + g.profile_shift
    ) / (p.teeth + g.teeth)
    alpha_w = inverse_involute(inv_w)
    r1, r2 = pitch_radius(p), pitch_radius(g)
    a_w = (r1 + r2) * math.cos(alpha_t) / math.cos(alpha_w)
    rb1, rb2 = base_radius(p), base_radius(g)
    ra1, ra2 = addendum_radius(p), addendum_radius(g)
    rf1, rf2 = root_radius(p), root_radius(g)
    line = a_w * math.sin(alpha_w)  # distance between the two base-circle tangency points
    seg1 = math.sqrt(ra1**2 - rb1**2)
    seg2 = math.sqrt(ra2**2 - rb2**2)
    path = seg1 + seg2 - line
    if path <= 0:
        raise ValueError(
            f"GearPair: the tip circles do not overlap the line of action (path of contact "
            f"{path:g} m ≤ 0); check module, teeth and addenda"
        )
    pb = base_pitch(p)
    eps_alpha = path / pb
    eps_beta = pair.face_width * math.sin(p.helix_angle) / (math.pi * p.normal_module)
    sap1 = math.sqrt(rb1**2 + (line - seg2) ** 2)
    sap2 = math.sqrt(rb2**2 + (line - seg1) ** 2)
    beta_b = base_helix_angle(p)
    return PairGeometry(
        transverse_module=transverse_module(p),
        transverse_pressure_angle=alpha_t,
        working_pressure_angle=alpha_w,
        centre_distance=a_w,
        base_helix_angle=beta_b,
        pitch_radius_1=r1,
        pitch_radius_2=r2,
        base_radius_1=rb1,
        base_radius_2=rb2,
        tip_radius_1=ra1,
        tip_radius_2=ra2,
        root_radius_1=rf1,
        root_radius_2=rf2,
        base_pitch=pb,
        path_of_contact=path,
        transverse_contact_ratio=eps_alpha,
        overlap_ratio=eps_beta,
        sap_radius_1=sap1,
        sap_radius_2=sap2,
        face_advance=pair.face_width * math.tan(beta_b),
    )
