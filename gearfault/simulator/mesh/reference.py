"""Slow, independent reference of the tooth energy model: adaptive quadrature, one contact
at a time, in Cartesian coordinates parameterised by the radius.

It evaluates the same physical model as :mod:`gearfault.simulator.mesh.compliance` but shares
none of its algebra: the flank is the polar involute x = r sin ψ(r), y = r cos ψ(r) with
ψ(r) = α₂ − inv(arccos(r_b/r)); the load angle comes from the base-circle tangency point; the
bending moment is (y_P − y) cos α₁ − x_P sin α₁ about each section; the integrals are
``scipy.integrate.quad`` over the radius (involute part) and over the height (straight root
segment), split where the cracked section changes form.  It serves as the validation
reference of the tests and as the per-position baseline of ``benchmarks/bench_stiffness.py``.
"""

from __future__ import annotations

import math

from scipy.integrate import quad
from scipy.optimize import brentq

from gearfault.simulator.mesh.compliance import FILLET_COEFFICIENTS, ToothProfile

__all__ = ["reference_pair_compliance", "reference_tooth_compliance"]


def _psi(profile: ToothProfile, r: float) -> float:
    a = math.acos(min(1.0, profile.base_radius / r))
    return profile.base_half_angle - (math.tan(a) - a)


def _flank(profile: ToothProfile, r: float) -> tuple[float, float, float]:
    """x, y and dy/dr of the involute flank at radius r."""
    psi = _psi(profile, r)
    a = math.acos(min(1.0, profile.base_radius / r))
    return r * math.sin(psi), r * math.cos(psi), math.cos(psi) + math.sin(psi) * math.tan(a)


def reference_tooth_compliance(
    profile: ToothProfile,
    roll_angle: float,
    ligament: float | None = None,
    weakens_root_segment: bool = True,
) -> dict[str, float]:
    """Specific compliances [m²/N] of one tooth at involute roll angle ``roll_angle`` [rad].

    Parameters
    ----------
    profile : ToothProfile
    roll_angle : float
        φ of the contact [rad].
    ligament : float or None
        h_c1 [m] of a crack (``None`` healthy); sections keep
        2x − (min(x, h_r) − h_c1)⁺ of thickness.
    weakens_root_segment : bool
        Whether the straight root segment (r_b > r_f) is cracked too.

    Returns
    -------
    dict
        ``bending``, ``shear``, ``axial``, ``fillet`` [m²/N] and ``load_angle`` [rad].
    """
    rb, rf = profile.base_radius, profile.root_radius
    h_r = profile.root_half_thickness
    e, g = profile.youngs_modulus, profile.shear_modulus
    r_p = rb * math.sqrt(1.0 + roll_angle**2)
    x_p, y_p, _ = _flank(profile, r_p)
    alpha_p = math.atan(roll_angle)
    psi_p = _psi(profile, r_p)
    theta_t = psi_p - alpha_p  # polar angle of the base-circle tangency point
    load = -theta_t  # the load line is perpendicular to the radius of the tangency point
    cl, sl = math.cos(load), math.sin(load)
    h_c1 = h_r if ligament is None else ligament

    def thickness(x: float) -> float:
        return 2.0 * x - max(0.0, min(x, h_r) - h_c1)

    def moment(y: float) -> float:
        return (y_p - y) * cl - x_p * sl

    def f_bend(r: float) -> float:
        x, y, dy = _flank(profile, r)
        return 12.0 * moment(y) ** 2 / (e * thickness(x) ** 3) * dy

    def f_shear(r: float) -> float:
        x, _, dy = _flank(profile, r)
        return 1.2 * cl**2 / (g * thickness(x)) * dy

    def f_axial(r: float) -> float:
        x, _, dy = _flank(profile, r)
        return sl**2 / (e * 2.0 * x) * dy

    r_lo = max(rb, rf)
    # x(r) rises up to the radius of involute parameter α = 0 and falls beyond it
    r_peak = min(max(rb * math.sqrt(1.0 + profile.base_half_angle**2), r_lo), r_p)
    breaks = []
    for level in (h_c1, h_r):
        for a, b in ((r_lo, r_peak), (r_peak, r_p)):
            if b > a and (_flank(profile, a)[0] - level) * (_flank(profile, b)[0] - level) < 0:
                breaks.append(brentq(lambda r, lv=level: _flank(profile, r)[0] - lv, a, b))
    opts = {"epsabs": 0.0, "epsrel": 1e-11, "limit": 200, "points": breaks or None}
    bending = quad(f_bend, r_lo, r_p, **opts)[0]
    shear = quad(f_shear, r_lo, r_p, **opts)[0]
    axial = quad(f_axial, r_lo, r_p, **{k: v for k, v in opts.items() if k != "points"})[0]
    if rb > rf:
        y_f = math.sqrt(rf * rf - h_r * h_r)
        y_b = rb * math.cos(profile.base_half_angle)
        t_seg = 2.0 * h_r
        if weakens_root_segment and ligament is not None:
            t_seg = h_r + ligament
        bending += quad(lambda y: 12.0 * moment(y) ** 2 / (e * t_seg**3), y_f, y_b)[0]
        shear += 1.2 * cl**2 * (y_b - y_f) / (g * t_seg)
        axial += sl**2 * (y_b - y_f) / (e * 2.0 * h_r)
    # fillet foundation (Sainsot 2004): u_f from the root circle to the load line's crossing
    theta_f = math.asin(h_r / rf)
    h_f = rf / profile.bore_radius
    u_f = y_p - x_p * math.tan(load) - rf
    s_f = 2.0 * rf * theta_f
    coef = {
        k: a / theta_f**2 + b_ * h_f**2 + c * h_f / theta_f + d / theta_f + e_ * h_f + f
        for k, (a, b_, c, d, e_, f) in FILLET_COEFFICIENTS.items()
    }
    ratio = u_f / s_f
    fillet = (cl**2 / e) * (
        coef["L"] * ratio**2
        + coef["M"] * ratio
        + coef["P"] * (1.0 + coef["Q"] * math.tan(load) ** 2)
    )
    return {
        "bending": bending,
        "shear": shear,
        "axial": axial,
        "fillet": fillet,
        "load_angle": load,
    }


def reference_pair_compliance(
    pinion: ToothProfile,
    gear: ToothProfile,
    pinion_roll_angle: float,
    gear_roll_angle: float,
    pinion_ligament: float | None = None,
    gear_ligament: float | None = None,
    weakens_root_segment: bool = True,
) -> float:
    """Specific compliance [m²/N] of a tooth pair (Hertz + both teeth), per unit width.

    The roll angles [rad] and ligaments h_c1 [m] (``None`` healthy) of each tooth are as in
    :func:`reference_tooth_compliance`.
    """
    p = reference_tooth_compliance(pinion, pinion_roll_angle, pinion_ligament, weakens_root_segment)
    g = reference_tooth_compliance(gear, gear_roll_angle, gear_ligament, weakens_root_segment)
    hertz = (2.0 / math.pi) * (
        (1.0 - pinion.poisson_ratio**2) / pinion.youngs_modulus
        + (1.0 - gear.poisson_ratio**2) / gear.youngs_modulus
    )
    keys = ("bending", "shear", "axial", "fillet")
    return hertz + sum(p[k] for k in keys) + sum(g[k] for k in keys)
