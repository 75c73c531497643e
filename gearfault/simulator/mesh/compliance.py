"""Compliances of one involute tooth (potential-energy method), healthy or root-cracked.

The tooth is a cantilever on the gear body, loaded at one contact point on its flank by a
unit force along the transverse line of action.  Following Yang & Lin (1987) and Tian (2004)
the strain energy of bending, shear and axial compression is integrated over the tooth
height; Sainsot et al. (2004) give the fillet-foundation (gear body) term; Chen & Shao (2011)
the cracked section; Ma et al. (2015) the straight segment between root and base circles
when r_b > r_f.  Everything here is per **unit face width**: a "specific compliance"
c [m²/N]; a slice of width Δb has compliance c / Δb.

Coordinates (transverse plane of one tooth): the tooth centre line is the y axis through the
gear centre, the loaded flank is on the +x side.  A point of the involute is parameterised by
the angle α of its base-circle tangency point measured from the centre line,

    x(α) = r_b [sin α + (α₂ − α) cos α]      (half thickness h)
    y(α) = r_b [cos α − (α₂ − α) sin α]      (height above the gear centre)
    |dy/dα| = r_b (α₂ − α) cos α,

α₂ being the half tooth angle on the base circle: α = α₂ is the base circle, α decreases
towards the tip.  A contact at involute roll angle φ (= tan of the local pressure angle) has
α = −α₁ with the load angle α₁ = φ − α₂: the load makes the angle α₁ with the normal to the
centre line, and its moment about the section at height y is F (r_b − y cos α₁) (exact for
the involute: y_P cos α₁ − x_P sin α₁ = r_b).

Crack (Chen & Shao 2011, the seed paper's situations 1–4).  The crack starts at the root on
the loaded flank, where the half thickness is h_r, and its tip lies h_c1 = h_r − q sin ν from
the centre line.  Every section whose half thickness exceeds h_c1, from the crack start up to
the height g_c where the flank comes within h_c1 of the centre line, keeps only h_c1 on the
cracked side: its effective thickness is h + min(h, h_r) − (min(h, h_r) − h_c1)⁺ … written
below as 2h − cut with cut = (min(h, h_r) − h_c1)⁺ (the min with h_r only matters on the
≈ 2 µm bulge of the involute just above the base circle, and makes q → 0 exactly the healthy
tooth).  Sections above g_c are healthy.  Situation 1/3: the contact is above g_c (the beam
has a healthy and a cracked part); situation 2/4: at or below g_c (all cracked).  The crack
changes the bending and shear terms only; the axial term uses the healthy section (the paper
and Chen & Shao), the Hertzian and fillet terms do not see it.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import brentq

from gearfault.params import Gear
from gearfault.simulator.mesh.geometry import (
    addendum_radius,
    base_half_tooth_angle,
    base_radius,
    crack_start_half_thickness,
    root_radius,
)

__all__ = [
    "FILLET_COEFFICIENTS",
    "FILLET_FIT_RANGE",
    "CrackSection",
    "FilletFit",
    "ToothCompliance",
    "ToothProfile",
    "crack_section",
    "fillet_fit",
    "fillet_specific_compliance",
    "hertz_specific_compliance",
    "involute_point",
    "tooth_profile",
    "tooth_specific_compliance",
]

FloatArray = NDArray[np.float64]

FILLET_COEFFICIENTS: dict[str, tuple[float, float, float, float, float, float]] = {
    #       A            B            C            D           E        F
    "L": (-5.574e-5, -1.9986e-3, -2.3015e-4, 4.7702e-3, 0.0271, 6.8045),
    "M": (60.111e-5, 28.100e-3, -83.431e-4, -9.9256e-3, 0.1624, 0.9086),
    "P": (-50.952e-5, 185.50e-3, 0.0538e-4, 53.300e-3, 0.2895, 0.9236),
    "Q": (-6.2042e-5, 9.0889e-3, -4.0964e-4, 7.8297e-3, -0.1472, 0.6904),
}
"""Sainsot et al. (2004) polynomial coefficients of L*, M*, P*, Q* (MODEL_NOTES §4):
X* = A/θ_f² + B h_f² + C h_f/θ_f + D/θ_f + E h_f + F."""

FILLET_FIT_RANGE: dict[str, tuple[float, float]] = {"h_f": (1.4, 7.0), "theta_f": (0.01, 0.12)}
"""Parameter range of the Sainsot fit: 1.4 ≤ h_f = r_f/r_int ≤ 7, 0.01 ≤ θ_f ≤ 0.12 rad."""


# ---------------------------------------------------------------------------------------------
# geometry of one tooth
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class ToothProfile:
    """Transverse geometry of one tooth, as the compliance integrals need it (SI: m, rad, Pa).

    Attributes
    ----------
    base_radius, root_radius, tip_radius, bore_radius : float
        r_b, r_f, r_a and the bore/hub radius r_int [m].
    base_half_angle : float
        α₂ [rad], half tooth angle on the base circle.
    root_half_thickness : float
        h_r [m], half thickness where the tooth meets the root circle (the crack start).
    root_height : float
        y_f [m], height of the root section above the gear centre along the centre line.
    involute_end : float
        Involute parameter α [rad] where the integrated involute part ends on the root side:
        α₂ (base circle) when r_b > r_f, else the α of the root circle.
    tip_parameter : float
        Involute parameter α [rad] of the tip circle.
    bulge_end : float
        Involute parameter α [rad] above which (towards α₂) the involute is wider than h_r
        (the bulge just above the base circle); equals ``involute_end`` when r_b ≤ r_f.
    fillet_angle : float
        θ_f [rad], half angle of the tooth at the root circle (Sainsot's S_f = 2 r_f θ_f).
    youngs_modulus, poisson_ratio : float
        E [Pa] and ν.
    """

    base_radius: float
    root_radius: float
    tip_radius: float
    bore_radius: float
    base_half_angle: float
    root_half_thickness: float
    root_height: float
    involute_end: float
    tip_parameter: float
    bulge_end: float
    fillet_angle: float
    youngs_modulus: float
    poisson_ratio: float

    @property
    def has_root_segment(self) -> bool:
        """True when r_b > r_f: a straight segment joins the root circle to the base circle."""
        return self.base_radius > self.root_radius

    @property
    def base_height(self) -> float:
        """Height [m] of the base-circle point of the flank above the gear centre."""
        return self.base_radius * math.cos(self.base_half_angle)

    @property
    def shear_modulus(self) -> float:
        """G = E / (2 (1 + ν)) [Pa]."""
        return self.youngs_modulus / (2.0 * (1.0 + self.poisson_ratio))


def involute_point(
    profile: ToothProfile, alpha: FloatArray | float
) -> tuple[FloatArray, FloatArray]:
    """Half thickness x and height y [m] of the involute flank at parameter ``alpha`` [rad]."""
    a = np.asarray(alpha, dtype=np.float64)
    rb, a2 = profile.base_radius, profile.base_half_angle
    s, c = np.sin(a), np.cos(a)
    return rb * (s + (a2 - a) * c), rb * (c - (a2 - a) * s)


def _half_thickness(rb: float, a2: float, alpha: float) -> float:
    return rb * (math.sin(alpha) + (a2 - alpha) * math.cos(alpha))


@functools.lru_cache(maxsize=256)
def tooth_profile(gear: Gear) -> ToothProfile:
    """The :class:`ToothProfile` of ``gear`` (cached; gears are immutable).

    Raises
    ------
    ValueError
        If the tip circle does not lie above the base circle, or the tooth is pointed.
    """
    rb, rf, ra = base_radius(gear), root_radius(gear), addendum_radius(gear)
    a2 = base_half_tooth_angle(gear)
    if ra <= max(rb, rf):
        raise ValueError(
            f"Gear: tip radius {ra:g} m must exceed the base radius {rb:g} m and the root "
            f"radius {rf:g} m for an involute tooth"
        )
    tip_parameter = a2 - math.sqrt((ra / rb) ** 2 - 1.0)
    if _half_thickness(rb, a2, tip_parameter) <= 0.0:
        raise ValueError(
            f"Gear: the tooth is pointed below its tip circle (teeth = {gear.teeth}, profile "
            f"shift = {gear.profile_shift:g}); reduce the addendum or the profile shift"
        )
    h_r = crack_start_half_thickness(gear)
    if rb > rf:
        involute_end = a2
        root_height = math.sqrt(rf * rf - h_r * h_r)
        # the involute bulges (by ≈ r_b α₂³/6) above h_r = r_b sin α₂ for α in (α_x, α₂)
        bulge_end = brentq(lambda a: _half_thickness(rb, a2, a) - h_r, -a2, 0.0, xtol=1e-15)
    else:
        involute_end = a2 - math.sqrt((rf / rb) ** 2 - 1.0)
        root_height = rb * (math.cos(involute_end) - (a2 - involute_end) * math.sin(involute_end))
        bulge_end = involute_end
    return ToothProfile(
        base_radius=rb,
        root_radius=rf,
        tip_radius=ra,
        bore_radius=gear.bore_radius,
        base_half_angle=a2,
        root_half_thickness=h_r,
        root_height=root_height,
        involute_end=involute_end,
        tip_parameter=tip_parameter,
        bulge_end=bulge_end,
        fillet_angle=math.asin(h_r / rf),
        youngs_modulus=gear.youngs_modulus,
        poisson_ratio=gear.poisson_ratio,
    )


# ---------------------------------------------------------------------------------------------
# crack
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class CrackSection:
    """The cracked section of one tooth (Chen & Shao 2011).

    Attributes
    ----------
    depth, angle : float
        q [m] and ν [rad]; q sin ν is the crack's penetration across the tooth.
    ligament : float
        h_c1 = h_r − q sin ν [m], distance of the crack tip from the centre line.
    crack_height_parameter : float
        Involute parameter α_g [rad] of g_c, where the flank is h_c1 from the centre line;
        the tip parameter when the whole flank is wider than h_c1 (every section cracked).
    weakens_root_segment : bool
        Whether the straight root segment (r_b > r_f only) is cracked too.
    """

    depth: float
    angle: float
    ligament: float
    crack_height_parameter: float
    weakens_root_segment: bool

    @property
    def is_healthy(self) -> bool:
        """True for q = 0."""
        return self.depth == 0.0


def crack_section(
    profile: ToothProfile, depth: float, angle: float, weakens_root_segment: bool = True
) -> CrackSection:
    """The :class:`CrackSection` of a crack of depth ``depth`` [m] at angle ``angle`` [rad].

    ``depth = 0`` is the healthy tooth.  Raises ``ValueError`` when the crack tip would reach
    or pass the tooth centre line (h_c1 ≤ 0), naming the largest depth allowed.
    """
    if not (math.isfinite(depth) and depth >= 0.0):
        raise ValueError(f"crack depth = {depth!r} m must be finite and ≥ 0")
    if not 0.0 < angle < math.pi / 2:
        raise ValueError(f"crack angle = {angle!r} rad is out of range; allowed (0, π/2)")
    h_r = profile.root_half_thickness
    ligament = h_r - depth * math.sin(angle)
    if ligament <= 0.0:
        raise ValueError(
            f"crack depth = {depth:g} m is out of range at crack angle {math.degrees(angle):.4g}°:"
            f" the crack tip would pass the tooth centre line; allowed [0, "
            f"{h_r / math.sin(angle):.6g}) m"
        )
    rb, a2 = profile.base_radius, profile.base_half_angle
    top = profile.tip_parameter
    bottom = min(0.0, profile.involute_end)  # h decreases monotonically upward above α = 0
    if _half_thickness(rb, a2, top) >= ligament:
        alpha_g = top
    elif _half_thickness(rb, a2, bottom) <= ligament:
        alpha_g = bottom
    else:
        alpha_g = brentq(lambda a: _half_thickness(rb, a2, a) - ligament, top, bottom, xtol=1e-15)
    return CrackSection(
        depth=float(depth),
        angle=float(angle),
        ligament=ligament,
        crack_height_parameter=float(alpha_g),
        weakens_root_segment=bool(weakens_root_segment),
    )


# ---------------------------------------------------------------------------------------------
# compliance terms
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class ToothCompliance:
    """Specific compliances [m²/N] (compliance × face width) of one tooth at its contacts.

    Attributes
    ----------
    load_angle : ndarray
        α₁ [rad] at each contact.
    bending, shear, axial, fillet : ndarray
        The four terms [m²/N]; a slice of width Δb has compliance term / Δb.
    situation : ndarray of int
        0 healthy; 1/2 cracked with r_b > r_f and the contact above / at-or-below g_c;
        3/4 the same with r_b ≤ r_f (the seed paper's situations).
    """

    load_angle: FloatArray
    bending: FloatArray
    shear: FloatArray
    axial: FloatArray
    fillet: FloatArray
    situation: NDArray[np.int64]

    @property
    def total(self) -> FloatArray:
        """Sum of the four terms [m²/N]."""
        return self.bending + self.shear + self.axial + self.fillet


@functools.lru_cache(maxsize=32)
def _gauss_legendre(points: int) -> tuple[FloatArray, FloatArray]:
    nodes, weights = np.polynomial.legendre.leggauss(points)
    nodes.setflags(write=False)
    weights.setflags(write=False)
    return nodes, weights


def hertz_specific_compliance(
    youngs_modulus_1: float, poisson_1: float, youngs_modulus_2: float, poisson_2: float
) -> float:
    """Hertzian specific compliance [m²/N] of a line contact, 1/k_h per unit width.

    k_h = π E L / (4 (1 − ν²)) for equal materials (Yang & Sun 1985, constant with load and
    position); in general k_h = (π L / 2) E* with 1/E* = (1 − ν₁²)/E₁ + (1 − ν₂²)/E₂.

    Parameters
    ----------
    youngs_modulus_1, youngs_modulus_2 : float
        Young's moduli E₁, E₂ [Pa].
    poisson_1, poisson_2 : float
        Poisson's ratios ν₁, ν₂ [dimensionless].
    """
    return (2.0 / math.pi) * (
        (1.0 - poisson_1**2) / youngs_modulus_1 + (1.0 - poisson_2**2) / youngs_modulus_2
    )


def _fillet_factor(name: str, h_f: float, theta_f: float) -> float:
    a, b, c, d, e, f = FILLET_COEFFICIENTS[name]
    return a / theta_f**2 + b * h_f**2 + c * h_f / theta_f + d / theta_f + e * h_f + f


def fillet_specific_compliance(profile: ToothProfile, load_angle: FloatArray) -> FloatArray:
    """Fillet-foundation specific compliance [m²/N] (Sainsot et al. 2004).

    δ_f/F = cos²α₁/(E b) [L* (u_f/S_f)² + M* (u_f/S_f) + P* (1 + Q* tan²α₁)] with
    S_f = 2 r_f θ_f, h_f = r_f / r_int and u_f = r_b / cos α₁ − r_f, the distance from the root
    circle, along the centre line, to where the load line crosses it.  ``load_angle`` is
    α₁ [rad].
    """
    la = np.asarray(load_angle, dtype=np.float64)
    theta_f = profile.fillet_angle
    h_f = profile.root_radius / profile.bore_radius
    big_l, big_m, big_p, big_q = (_fillet_factor(n, h_f, theta_f) for n in ("L", "M", "P", "Q"))
    s_f = 2.0 * profile.root_radius * theta_f
    cos_a = np.cos(la)
    ratio = (profile.base_radius / cos_a - profile.root_radius) / s_f
    return (cos_a**2 / profile.youngs_modulus) * (
        big_l * ratio**2 + big_m * ratio + big_p * (1.0 + big_q * np.tan(la) ** 2)
    )


@dataclass(frozen=True)
class FilletFit:
    """Whether a gear lies inside the Sainsot fit range (1.4 ≤ h_f ≤ 7, 0.01 ≤ θ_f ≤ 0.12)."""

    h_f: float
    theta_f: float
    inside: bool
    message: str


def fillet_fit(gear: Gear, name: str = "gear") -> FilletFit:
    """Report h_f = r_f / r_int and θ_f of ``gear`` against the Sainsot fit range."""
    profile = tooth_profile(gear)
    h_f = profile.root_radius / profile.bore_radius
    theta_f = profile.fillet_angle
    (h_lo, h_hi), (t_lo, t_hi) = FILLET_FIT_RANGE["h_f"], FILLET_FIT_RANGE["theta_f"]
    problems = []
    if not h_lo <= h_f <= h_hi:
        problems.append(f"h_f = r_f/r_int = {h_f:.4g} outside [{h_lo:g}, {h_hi:g}]")
    if not t_lo <= theta_f <= t_hi:
        problems.append(f"θ_f = {theta_f:.4g} rad outside [{t_lo:g}, {t_hi:g}]")
    if problems:
        message = (
            f"{name}: fillet-foundation fit of Sainsot et al. (2004) extrapolated: "
            + "; ".join(problems)
        )
    else:
        message = f"{name}: h_f = {h_f:.4g}, θ_f = {theta_f:.4g} rad, inside the Sainsot fit range"
    return FilletFit(h_f=h_f, theta_f=theta_f, inside=not problems, message=message)


def _beam_integrals(
    profile: ToothProfile,
    crack: CrackSection,
    load_angle: FloatArray,
    lower: FloatArray,
    upper: FloatArray,
    nodes: FloatArray,
    weights: FloatArray,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Bending, shear and axial specific compliances of the involute between α = lower and
    α = upper (arrays of shape (n,)), Gauss–Legendre with the given nodes."""
    half_len = 0.5 * (upper - lower)
    alpha = (0.5 * (upper + lower))[:, None] + half_len[:, None] * nodes[None, :]
    rb, a2 = profile.base_radius, profile.base_half_angle
    s, c = np.sin(alpha), np.cos(alpha)
    lever = a2 - alpha
    half = rb * (s + lever * c)
    height = rb * (c - lever * s)
    dy = rb * lever * c
    cut = np.maximum(np.minimum(half, profile.root_half_thickness) - crack.ligament, 0.0)
    thick = 2.0 * half - cut
    cos_l = np.cos(load_angle)[:, None]
    sin_l = np.sin(load_angle)[:, None]
    moment = rb - height * cos_l
    e, g = profile.youngs_modulus, profile.shear_modulus
    w = weights[None, :] * half_len[:, None]
    bending = np.sum(w * 12.0 * moment**2 * dy / (e * thick**3), axis=1)
    shear = np.sum(w * 1.2 * cos_l**2 * dy / (g * thick), axis=1)
    axial = np.sum(w * sin_l**2 * dy / (e * 2.0 * half), axis=1)
    return bending, shear, axial


def _root_segment(
    profile: ToothProfile, crack: CrackSection, load_angle: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Closed-form bending, shear, axial specific compliances of the straight root segment."""
    y_f, y_b = profile.root_height, profile.base_height
    length = y_b - y_f
    h_r = profile.root_half_thickness
    thick = 2.0 * h_r
    if crack.weakens_root_segment and not crack.is_healthy:
        thick = h_r + crack.ligament
    c = np.cos(load_angle)
    rb = profile.base_radius
    e, g = profile.youngs_modulus, profile.shear_modulus
    moment_cubes = ((rb - y_f * c) ** 3 - (rb - y_b * c) ** 3) / (3.0 * c)
    bending = 12.0 * moment_cubes / (e * thick**3)
    shear = 1.2 * c**2 * length / (g * thick)
    axial = np.sin(load_angle) ** 2 * length / (e * 2.0 * h_r)
    return bending, shear, axial


def tooth_specific_compliance(
    profile: ToothProfile,
    roll_angle: FloatArray,
    crack: CrackSection | None = None,
    quadrature_points: int = 32,
) -> ToothCompliance:
    """Specific compliances of one tooth loaded at involute roll angles ``roll_angle`` [rad].

    Parameters
    ----------
    profile : ToothProfile
        The tooth (:func:`tooth_profile`).
    roll_angle : array_like
        φ = (distance of the contact from the base-circle tangency point along the line of
        action) / r_b [rad], between the involute end (root side) and the tip.
    crack : CrackSection or None
        The tooth's crack; ``None`` is healthy.
    quadrature_points : int
        Gauss–Legendre points per sub-interval (the integral is split at g_c and at the end of
        the involute bulge, so each piece is smooth).

    Returns
    -------
    ToothCompliance
    """
    phi = np.atleast_1d(np.asarray(roll_angle, dtype=np.float64))
    if crack is None:
        crack = crack_section(profile, 0.0, math.pi / 4)
    load_angle = phi - profile.base_half_angle
    contact = -load_angle  # involute parameter of the contact point
    end = profile.involute_end
    tol = 1e-9
    if np.any(contact > end + tol) or np.any(contact < profile.tip_parameter - tol):
        raise ValueError(
            "tooth_specific_compliance: roll_angle outside the active flank "
            f"[{profile.base_half_angle - end:.6g}, "
            f"{profile.base_half_angle - profile.tip_parameter:.6g}] rad"
        )
    contact = np.clip(contact, profile.tip_parameter, end)
    nodes, weights = _gauss_legendre(int(quadrature_points))
    b1 = np.clip(crack.crack_height_parameter, contact, end)
    b2 = np.clip(profile.bulge_end, b1, end)
    bending = np.zeros_like(phi)
    shear = np.zeros_like(phi)
    axial = np.zeros_like(phi)
    for lo, hi in ((contact, b1), (b1, b2), (b2, np.full_like(phi, end))):
        b, s, a = _beam_integrals(profile, crack, load_angle, lo, hi, nodes, weights)
        bending += b
        shear += s
        axial += a
    if profile.has_root_segment:
        b, s, a = _root_segment(profile, crack, load_angle)
        bending += b
        shear += s
        axial += a
    fillet = fillet_specific_compliance(profile, load_angle)
    if crack.is_healthy:
        situation = np.zeros(phi.shape, dtype=np.int64)
    else:
        above = contact < crack.crack_height_parameter
        base = 1 if profile.has_root_segment else 3
        situation = np.where(above, base, base + 1).astype(np.int64)
    return ToothCompliance(
        load_angle=load_angle,
        bending=bending,
        shear=shear,
        axial=axial,
        fillet=fillet,
        situation=situation,
    )
