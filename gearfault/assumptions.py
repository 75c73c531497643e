"""Every value the seed paper does not give, in one place, each with its reasoning.

The paper (``shared/seed``) gives Table 1 and the sweep ranges only.  Each default below is an
assumption; :data:`ALL` lists them for documentation (``gearfault assumptions`` prints them)
and every one can be overridden through the parameter objects or a config file.

Values are SI (m, kg, s, N, rad, Pa).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class Assumption:
    """A default value the paper leaves out.

    Attributes
    ----------
    name : str
        Identifier (the constant's name in this module).
    value : Any
        The value, in SI units.
    unit : str
        Its unit ("" for dimensionless).
    reasoning : str
        Why this value: a source, a standard, or the physical argument.
    """

    name: str
    value: Any
    unit: str
    reasoning: str


def _a(name: str, value: Any, unit: str, reasoning: str) -> Assumption:
    return Assumption(name, value, unit, reasoning)


# --- tooth geometry -------------------------------------------------------------------------
ADDENDUM_COEFFICIENT = _a(
    "ADDENDUM_COEFFICIENT",
    1.0,
    "",
    "Standard basic rack (ISO 53 profile A): h_a* = 1.0; the paper gives no tooth proportions.",
)
DEDENDUM_COEFFICIENT = _a(
    "DEDENDUM_COEFFICIENT",
    1.25,
    "",
    "Standard basic rack (ISO 53 profile A): h_f* = 1.25; gives the root radii of MODEL_NOTES §1.",
)
PROFILE_SHIFT = _a(
    "PROFILE_SHIFT",
    0.0,
    "",
    "No profile shift is mentioned in the paper; x = 0 for both gears.",
)
YOUNGS_MODULUS = _a("YOUNGS_MODULUS", 206e9, "Pa", "Table 1 of the paper (steel).")
POISSON_RATIO = _a("POISSON_RATIO", 0.3, "", "Table 1 of the paper (steel).")
PINION_BORE_RADIUS = _a(
    "PINION_BORE_RADIUS",
    10.0e-3,
    "m",
    "Hub/bore radius for the fillet-foundation term (Sainsot 2004 needs r_int).  An EV "
    "high-speed pinion is usually cut on its shaft; a 20 mm shaft diameter gives "
    "h_f = r_f/r_int = 1.63, inside the fit range 1.4 ≤ h_f ≤ 7.",
)
GEAR_BORE_RADIUS = _a(
    "GEAR_BORE_RADIUS",
    20.0e-3,
    "m",
    "Hub/bore radius of the wheel: a 40 mm intermediate shaft, h_f = 2.74 (inside the Sainsot "
    "fit range).",
)
INERTIA_MODEL = _a(
    "INERTIA_MODEL",
    "solid disc of pitch radius",
    "",
    "Gear-body inertias are not given; I = m r_p² / 2 (solid disc of the pitch radius, the usual "
    "lumped-model assumption; MODEL_NOTES §2).",
)
BASE_HELIX_ANGLE_RELATION = _a(
    "BASE_HELIX_ANGLE_RELATION",
    "tan(beta_b) = tan(beta) cos(alpha_t)",
    "",
    "Textbook relation (ISO 21771) with the transverse pressure angle; the paper prints α_n, "
    "which gives 22.35° instead of 22.15° (MODEL_NOTES §1).",
)

# --- crack ----------------------------------------------------------------------------------
CRACK_ANGLE = _a(
    "CRACK_ANGLE",
    math.radians(20.0),
    "rad",
    "Crack angle of the dynamic study: Table 2 of the paper uses ν = 20° for every depth.",
)
CRACK_WEAKENS_ROOT_SEGMENT = _a(
    "CRACK_WEAKENS_ROOT_SEGMENT",
    True,
    "",
    "The crack starts at the root circle, so with r_b > r_f it also weakens the straight tooth "
    "segment between the root and base circles (the printed Eq. 10 treats it as healthy; "
    "MODEL_NOTES §4 choice 2).  Set False to follow the printed equation.",
)

# --- mesh-stiffness model (gearfault.simulator.mesh.stiffness / compliance) ----------------
ROOT_SEGMENT_PROFILE = _a(
    "ROOT_SEGMENT_PROFILE",
    "straight, parallel to the centre line, half thickness r_b sin(alpha_2)",
    "",
    "With r_b > r_f the flank between root and base circles is a straight segment (Ma et al. "
    "2015) parallel to the tooth centre line, so the crack starts at half thickness "
    "h_r = r_b sin α₂, exactly the paper's h_c1 = r_b sin α₂ − q sin ν; the tooth then never "
    "widens upward from the crack start and q → 0 is the healthy tooth.",
)
CRACK_PENETRATION = _a(
    "CRACK_PENETRATION",
    "h_c1 = h_r - q sin(nu)",
    "",
    "The crack tip lies h_c1 = h_r − q sin ν from the tooth centre line (paper below Eq. 9; Chen "
    "& Shao 2011): q sin ν is the penetration across the tooth, i.e. ν is read as the angle "
    "between the crack path and the centre line.  Sections wider than h_c1 from the crack start "
    "up to g_c keep only h_c1 on the cracked side; bending and shear only change.",
)
HERTZ_CONTACT_MODEL = _a(
    "HERTZ_CONTACT_MODEL",
    "k_h = pi E db / (4 (1 - nu^2)) per slice",
    "",
    "Load-independent Hertzian line-contact stiffness (Yang & Sun 1985, as the paper), with the "
    "axial slice width Δb as contact length so that every term is a transverse-plane stiffness "
    "of the slice (the table's direction convention).",
)
FILLET_LOAD_DISTANCE = _a(
    "FILLET_LOAD_DISTANCE",
    "u_f = r_b / cos(alpha_1) - r_f",
    "",
    "Sainsot's u_f from the root circle, along the centre line, to where the load line crosses "
    "it (includes the −x tan α₁ part; MODEL_NOTES §4); S_f = 2 r_f θ_f with θ_f the tooth's half "
    "angle at the root circle; E (not the plane-strain modulus) as printed.",
)
SLICE_END_WEIGHTING = _a(
    "SLICE_END_WEIGHTING",
    "fraction of the slice's contact interval inside the path",
    "",
    "A slice spans Δb tan β_b along the line of action; where that span straddles an end of the "
    "path of contact the slice counts with the fraction inside, evaluated at the middle of that "
    "part.  Same N → ∞ limit as plain midpoint slicing, without its Δb-sized staircase.",
)

# --- operating point ------------------------------------------------------------------------
SPEED = _a(
    "SPEED",
    10000.0 * 2.0 * math.pi / 60.0,
    "rad/s",
    "10 000 r/min: the speed of every sweep in §4.2–4.4 of the paper.",
)
INPUT_TORQUE = _a(
    "INPUT_TORQUE",
    100.0,
    "N·m",
    "Not given.  Calibrated (gearfault.reproduce.calibration, docs/notes/reproduce.md): the "
    "model is piecewise linear, so T₁, b and er₁ scaled together leave every motion state "
    "unchanged and the torque sets the absolute scale of the paper's backlash and error "
    "windows; over T₁ ∈ {50, 75, 100, 150} N·m, 100 N·m (normal mesh force 6.3 kN, static "
    "normal deflection 9.2 µm, a plausible EV motor torque) matched most stated windows "
    "(C6–C10).  The previous 50 N·m gave healthy period-5 motion "
    "at the paper's key point b = er₁ = 1e-5 m.",
)
BACKLASH = _a(
    "BACKLASH",
    1.0e-5,
    "m",
    "Half backlash b of Eq. (4); 1e-5 m is the paper's key regular value (Figs. 10, 22); also "
    "the backlash held in the speed sweep (Figs. 6–7).",
)
MEAN_ERROR = _a("MEAN_ERROR", 0.0, "m", "e₀ is not given; a constant offset only shifts δ.")
ERROR_AMPLITUDE = _a(
    "ERROR_AMPLITUDE",
    3.0e-5,
    "m",
    "er₁ of Eq. (7) held in the backlash and speed sweeps (Figs. 6–11), which the paper does "
    "not give.  Calibrated among {1, 2, 2.5, 3, 3.5, 4}e-5 m: at T₁ = 100 N·m, er₁ = 3e-5 m "
    "gives period-1 motion for b ≤ 1.85e-5 m and chaos from 1.9e-5 m on, apart from short "
    "periodic islands near 3e-5 m (C6, C8); 1e-5 m (the error sweep's key value) gives "
    "period-1 then quasi-periodic motion and no chaos in the backlash sweep.  Caveat: at "
    "10 000 r/min the mesh frequency sits at the model's 3461 Hz mode, and this forcing gives "
    "y₁ of 150–330 µm peak-to-peak — the paper's motion states, not realistic levels.",
)
ERROR_PHASE = _a("ERROR_PHASE", 0.0, "rad", "φ₁ is not given; it only shifts the time origin.")
MESH_DAMPING_RATIO = _a(
    "MESH_DAMPING_RATIO",
    0.065,
    "",
    "ζ_m of Eq. (5) held in the backlash and speed sweeps; not given.  Calibrated among "
    "{0.05, 0.065, 0.08} (best C6 windows at T₁ = 100 N·m, er₁ = 3e-5 m); inside the usual "
    "0.03–0.17 range for steel gears.  The damping sweep's own key value 0.05 (Fig. 20) is a "
    "point of that sweep, not a default of the others.",
)
BEARING_DAMPING_RATIO = _a(
    "BEARING_DAMPING_RATIO",
    0.02,
    "",
    "Bearing damping is not given; ζ_b = 0.02 (c = 2 ζ_b √(k m)) is typical of rolling bearings "
    "in lumped gear models, and among ζ_b ∈ {0.02, 0.04, 0.07, 0.10} it matched most stated "
    "windows in the calibration (it damps the pinion-bearing mode at 3461 Hz, next to the mesh "
    "frequency 3500 Hz at 10 000 r/min).",
)

# --- per-sweep held values and sweep ranges (gearfault.reproduce) ---------------------------
SWEEP_ERROR_BACKLASH = _a(
    "SWEEP_ERROR_BACKLASH",
    3.0e-5,
    "m",
    "Half backlash held in the error-amplitude sweep (Figs. 12–15); not given.  Calibrated "
    "among {1, 2, 3, 4, 5}e-5 m: with 3e-5 m the healthy pair is period-1 up to er₁ ≈ "
    "2.5e-5 m, period-2 to 2.8e-5 m and chaotic from 2.85e-5 m, where the free flight first "
    "reaches the back flank (C9).  At b = 1e-5 m the large-er₁ motion is a double-sided impact "
    "orbit locked to period-1 instead of chaos.",
)
SWEEP_ERROR_MESH_DAMPING_RATIO = _a(
    "SWEEP_ERROR_MESH_DAMPING_RATIO",
    0.08,
    "",
    "ζ_m held in the error-amplitude sweep; not given.  Calibrated among {0.05, 0.065, 0.08, "
    "0.1}: 0.08 moves the onset of chaos to er₁ ≈ 2.75–2.85e-5 m (paper: 2.7e-5 m; C9).",
)
SWEEP_DAMPING_BACKLASH = _a(
    "SWEEP_DAMPING_BACKLASH",
    1.0e-5,
    "m",
    "Half backlash held in the mesh-damping sweep (Figs. 16–20); the paper's key value 1e-5 m "
    "was also the calibration's best among {0.5, 1, 1.5, 2, 3}e-5 m (C10).",
)
SWEEP_DAMPING_ERROR_AMPLITUDE = _a(
    "SWEEP_DAMPING_ERROR_AMPLITUDE",
    4.5e-5,
    "m",
    "er₁ held in the mesh-damping sweep; not given.  Calibrated among {1, 2, 3, 4, 4.5, 5}e-5 "
    "m: with 4.5e-5 m the healthy pair goes period-1 → period-2 → chaos as ζ_m falls through "
    "≈ 0.033 and ≈ 0.022, the cascade the paper reports at 0.036 and 0.029 (C10).",
)
SWEEP_SPEED_RANGE = _a(
    "SWEEP_SPEED_RANGE",
    (1000.0 * 2.0 * math.pi / 60.0, 16000.0 * 2.0 * math.pi / 60.0),
    "rad/s",
    "Speed range of Figs. 6–7, not given: 1 000–16 000 r/min, the input speeds of an EV "
    "reducer's high-speed stage, around the paper's 10 000 r/min and covering the model's "
    "critical speed (≈ 9 800–9 990 r/min, the 3461 Hz mode) and the 1427 Hz mode's "
    "(≈ 4 080 r/min).",
)
SWEEP_BACKLASH_RANGE = _a(
    "SWEEP_BACKLASH_RANGE",
    (0.0, 5.0e-5),
    "m",
    "Backlash range of Figs. 8–9: 0 to 5e-5 m, beyond the paper's last window (b > 4.25e-5 m) "
    "and its key value 4.5e-5 m.",
)
SWEEP_ERROR_AMPLITUDE_RANGE = _a(
    "SWEEP_ERROR_AMPLITUDE_RANGE",
    (0.0, 5.0e-5),
    "m",
    "Error-amplitude range of Figs. 12–13: 0 to 5e-5 m, around the paper's 2.7e-5 m transition "
    "and its key values 1e-5 and 4e-5 m.",
)
SWEEP_DAMPING_RANGE = _a(
    "SWEEP_DAMPING_RANGE",
    (0.005, 0.08),
    "",
    "Mesh-damping range of Figs. 16–17: 0.005 (the paper's smallest key value) to 0.08.",
)

# --- numerics -------------------------------------------------------------------------------
SLICES = _a(
    "SLICES",
    50,
    "",
    "Slices along the face width; the mean stiffness converges to < 0.1 % by 50 slices for the "
    "paper's pair (see tests/test_stiffness_convergence.py).",
)
POSITIONS_PER_MESH_PERIOD = _a(
    "POSITIONS_PER_MESH_PERIOD",
    64,
    "",
    "Angular resolution of the stiffness table: 64 positions per mesh period.",
)
QUADRATURE_POINTS = _a(
    "QUADRATURE_POINTS",
    32,
    "",
    "Gauss–Legendre points per compliance integral; converged to < 1e-6 relative.",
)
STEPS_PER_MESH_PERIOD = _a(
    "STEPS_PER_MESH_PERIOD",
    128,
    "",
    "Fixed RK4 steps per mesh period: resolves the highest model mode (≈ 4× f_m at 10 000 r/min) "
    "with ≥ 30 steps per period.",
)
TRANSIENT_REVOLUTIONS = _a(
    "TRANSIENT_REVOLUTIONS",
    50,
    "",
    "Pinion revolutions discarded as transient (≈ 1000 mesh periods, many damping time constants).",
)
RECORD_REVOLUTIONS = _a(
    "RECORD_REVOLUTIONS",
    50,
    "",
    "Pinion revolutions recorded after the transient (1050 mesh strobes).",
)

# --- dynamics (gearfault.simulator.dynamics) -------------------------------------------------
MESH_DAMPING_DEFINITION = _a(
    "MESH_DAMPING_DEFINITION",
    "c_m = 2 zeta_m sqrt(k_n m_e) / cos(beta_b)",
    "",
    "Eq. (5) does not say along which direction k and m_e are taken.  The damper acts along the "
    "tooth normal (δ̇), so Eq. (5) is written there: normal stiffness k_n = k_table/cos²β_b and "
    "the equivalent mass seen along the normal, m_e/cos²β_b.  Then the torsional mesh "
    "oscillator on rigid supports has the damping ratio ζ_m exactly (with k_table and m_e "
    "along the normal it would be ζ_m cos²β_b = 0.86 ζ_m for the paper's pair).  The current "
    "(time-varying) stiffness is used, and the damper acts in and out of contact (Eq. 3).",
)
STEADY_STATE_MAX_PERIOD = _a(
    "STEADY_STATE_MAX_PERIOD",
    8,
    "revolutions",
    "Early end of the transient (IntegrationOptions.steady_state_tolerance > 0): the revolution "
    "strobe must repeat with a period of at most 8 pinion revolutions (168 mesh periods), "
    "enough for the period-1…8 windows of the paper's diagrams.",
)
STEADY_STATE_CONFIRMATIONS = _a(
    "STEADY_STATE_CONFIRMATIONS",
    3,
    "",
    "The repeat must be seen at 3 consecutive revolution strobes with the same period before "
    "the transient is declared over (one match can be a slow transient crossing itself).",
)
RUNAWAY_TOOTH_DEPTHS = _a(
    "RUNAWAY_TOOTH_DEPTHS",
    10.0,
    "whole tooth depths",
    "A run is declared diverged when a displacement exceeds 10 whole tooth depths "
    "(h_a* + h_f*) m_n (36 mm for the paper's pair): far beyond anything a meshing pair can do, "
    "so only numerical blow-up or an unstable parameter set gets there.",
)

# --- condition indicators (gearfault.features) ------------------------------------------------
FEATURE_SHAFT_HARMONICS = _a(
    "FEATURE_SHAFT_HARMONICS",
    2,
    "",
    "Shaft orders 1…2 are removed with the mesh harmonics to form the residual and difference "
    "signals.  Lebold et al. (2000) remove 'the shaft frequency and its harmonics' without "
    "saying how many; in a synchronous average every line is a shaft harmonic, so a count is "
    "needed: 1× and 2× carry unbalance and misalignment, the classical shaft faults.",
)
FEATURE_NB4_HALF_BAND = _a(
    "FEATURE_NB4_HALF_BAND",
    None,
    "orders",
    "NB4 band-passes about the primary mesh order (Zakrajsek et al. 1993) without a fixed width; "
    "None means ±⌊(z−1)/2⌋ orders: every sideband nearer this mesh harmonic than the next.",
)
FEATURE_MIN_REVOLUTIONS = _a(
    "FEATURE_MIN_REVOLUTIONS",
    3,
    "",
    "Fewest whole revolutions a signal must hold for synchronous features; below that a "
    "synchronous average does not average anything out.",
)

# --- ground-truth labels of synthetic datasets (gearfault.simulator.labels) ------------------
LABEL_CHAOS_EVIDENCE = _a(
    "LABEL_CHAOS_EVIDENCE",
    "lyapunov",
    "",
    "MODEL_NOTES §5: a run is chaotic when its largest Lyapunov exponent is clearly positive "
    "(λ·T_m > 0.01 and > 3 standard errors), 'or the 0–1 test says so'.  The exponent decides "
    "and K only when the exponent is missing: with 420 mesh strobes per run (the reference "
    "set), K of runs with a clearly positive exponent ranged 0.08–1.0 and K of periodic runs "
    "reached 0.83, so K > 0.5 is no reliable evidence at these record lengths ('either' and "
    "'both' remain recipe options).  A run with a detected period is never chaotic.",
)
LYAPUNOV_EXTENSION = _a(
    "LYAPUNOV_EXTENSION",
    16,
    "",
    "An exponent above the chaos threshold but within 3 standard errors of it is undecided, not "
    "evidence of a torus: analyse_run then averages the tangent growth over 4, then 16 times the "
    "record (the standard error falls as 1/sqrt(T)) and decides on the longer estimate.  On 30 "
    "newly drawn sets of the reference recipe (7 680 runs) 59 of the 368 runs then called "
    "quasi-periodic were undecided (0.5-3.0 standard errors); averaged 4 times longer, 43 of them "
    "were chaotic by the same 3-sigma rule.  Only a chaotic longer average replaces the record's "
    "estimate (a regular one describes the motion after the record, e.g. a chaotic transient "
    "that settles).  Decided runs are unchanged; the cost, for undecided runs only, is a tangent "
    "run over 4 and then 16 records, each from the record's start.",
)
LYAPUNOV_EXTENSIONS: tuple[int, ...] = (1, 4, 16, 64, 256)
"""The values ``lyapunov_extension`` may take [records]: no extension, or one to four steps of
4× (analyse_run and the recipe's ``[analysis]`` check against this one tuple)."""
LABEL_FAULT_FLOOR = _a(
    "LABEL_FAULT_FLOOR",
    1.0e-3,
    "",
    "Smallest distance (max-norm, in units of the healthy twin's extent per coordinate) at which "
    "a section point counts as off the twin's attractor: the period tolerance of "
    "gearfault.simulator.motion, i.e. the distance at which two strobes are different states at "
    "all.  RK4 strobe errors (~5e-6 of the extent) lie far below it.",
)
LABEL_SPREAD_FACTOR = _a(
    "LABEL_SPREAD_FACTOR",
    3.0,
    "",
    "A fault point lies more than 3 healthy spreads from the twin (the spread: the 95 % quantile "
    "of the twin's own nearest-neighbour distances), so the sampling gaps of a quasi-periodic "
    "or chaotic twin are not mistaken for faults.",
)
LABEL_SPREAD_QUANTILE = _a(
    "LABEL_SPREAD_QUANTILE",
    0.95,
    "",
    "Quantile of the twin's leave-one-out nearest-neighbour distances that defines its spread; "
    "robust to a few isolated twin points.",
)
LABEL_RUN_FAULT_FRACTION = _a(
    "LABEL_RUN_FAULT_FRACTION",
    0.02,
    "",
    "A regular run is faulty when ≥ 2 % of its section points are fault points (under one point "
    "per revolution of the 21 mesh strobes, 4.8 %, so one off-tooth per revolution suffices).",
)

ALL: tuple[Assumption, ...] = tuple(
    v for v in list(globals().values()) if isinstance(v, Assumption)
)
"""Every assumption of this module, in definition order."""


def as_table() -> list[dict[str, str]]:
    """The assumptions as rows ``{name, value, unit, reasoning}`` (strings) for docs and CLI."""
    return [
        {"name": a.name, "value": repr(a.value), "unit": a.unit, "reasoning": a.reasoning}
        for a in ALL
    ]
