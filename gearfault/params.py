"""Frozen, validated parameter objects: gears, the pair, a root crack, an operating point.

Everything is in SI units (m, kg, s, N, rad, Pa).  Degrees and r/min appear only at the CLI
and in plots.  Every object validates itself once, at construction, and a bad value raises
:class:`ValueError` naming the field, the value and the allowed range.

The paper's pair (Table 1 of the seed paper) is :func:`paper_pair`; every value the paper
does not give is taken from :mod:`gearfault.assumptions`, where each carries its reasoning.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace
from typing import Any, Literal

import numpy as np

from gearfault import assumptions as A

Hand = Literal["right", "left"]
GearName = Literal["pinion", "gear"]

__all__ = [
    "Crack",
    "Gear",
    "GearPair",
    "IntegrationOptions",
    "MeshOptions",
    "Operating",
    "Scenario",
    "paper_gear",
    "paper_operating",
    "paper_pair",
    "paper_scenario",
    "rad_per_s_to_rpm",
    "rpm_to_rad_per_s",
]


PARAMETER_UNITS: dict[str, str] = {
    "speed": "rad/s",
    "input_torque": "N·m",
    "backlash": "m",
    "mean_error": "m",
    "error_amplitude": "m",
    "error_phase": "rad",
    "mesh_damping_ratio": "",
    "bearing_damping_ratio": "",
    "crack_depth": "m",
    "crack_angle": "rad",
    "crack_tooth": "",
}
"""SI unit of every operating field and crack parameter (``""``: dimensionless)."""


def rpm_to_rad_per_s(rpm: float) -> float:
    """Convert a speed in r/min to rad/s."""
    return float(rpm) * 2.0 * math.pi / 60.0


def rad_per_s_to_rpm(omega: float) -> float:
    """Convert a speed in rad/s to r/min."""
    return float(omega) * 60.0 / (2.0 * math.pi)


# --------------------------------------------------------------------------------------------
# validation helpers
# --------------------------------------------------------------------------------------------
def _where(owner: str, name: str) -> str:
    return f"{owner}.{name}" if owner else name


class ParameterError(ValueError):
    """A parameter value of the wrong type or out of its allowed range.

    The message is ``owner.name`` followed by ``detail`` (e.g. ``" = 5 m is out of range;
    allowed [0, 0.01] m"``); a command line reports the same detail after the flag the user
    typed (:meth:`for_flag`).

    Attributes
    ----------
    owner : str
        The object holding the parameter (``"Operating"``, ``""`` for a plain argument).
    name : str
        The parameter.
    detail : str
        What is wrong, after the parameter's name.
    """

    def __init__(self, owner: str, name: str, detail: str) -> None:
        self.owner = owner
        self.name = name
        self.detail = detail
        super().__init__(f"{_where(owner, name)}{detail}")

    def __reduce__(self) -> tuple[type[ParameterError], tuple[str, str, str]]:
        return (type(self), (self.owner, self.name, self.detail))

    @property
    def key(self) -> str:
        """``owner.name`` (or ``name`` without an owner)."""
        return _where(self.owner, self.name)

    def for_flag(self, flag: str) -> str:
        """The message with ``flag`` in place of ``owner.name``."""
        return f"{flag}{self.detail}"


def _check_real(owner: str, name: str, value: Any) -> float:
    if isinstance(value, np.integer | np.floating):  # NumPy scalars are numbers too
        value = value.item()
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ParameterError(
            owner, name, f" must be a real number, got {value!r} ({type(value).__name__})"
        )
    v = float(value)
    if not math.isfinite(v):
        raise ParameterError(owner, name, f" must be finite, got {value!r}")
    return v


def check_range(
    owner: str,
    name: str,
    value: Any,
    lo: float | None = None,
    hi: float | None = None,
    *,
    lo_open: bool = False,
    hi_open: bool = False,
    unit: str = "",
) -> float:
    """Validate that a real ``value`` lies in a range and return it as float.

    Raises ``ValueError`` naming ``owner.name``, the value and the allowed range.
    """
    v = _check_real(owner, name, value)
    bad = (lo is not None and (v < lo or (lo_open and v == lo))) or (
        hi is not None and (v > hi or (hi_open and v == hi))
    )
    if bad:
        left = "(" if lo_open else "["
        right = ")" if hi_open else "]"
        lo_s = "-inf" if lo is None else f"{lo:g}"
        hi_s = "inf" if hi is None else f"{hi:g}"
        u = f" {unit}" if unit else ""
        raise ParameterError(
            owner, name, f" = {v:g}{u} is out of range; allowed {left}{lo_s}, {hi_s}{right}{u}"
        )
    return v


def check_int(owner: str, name: str, value: Any, lo: int, hi: int | None = None) -> int:
    """Validate an integer (``bool`` and non-integral floats refused) in ``[lo, hi]``."""
    if isinstance(value, np.integer | np.floating):  # NumPy scalars are numbers too
        value = value.item()
    if isinstance(value, bool) or not isinstance(value, int):
        if isinstance(value, float) and value.is_integer():
            value = int(value)
        else:
            raise ParameterError(
                owner, name, f" must be a whole number, got {value!r} ({type(value).__name__})"
            )
    if value < lo or (hi is not None and value > hi):
        hi_s = "inf" if hi is None else str(hi)
        raise ParameterError(owner, name, f" = {value} is out of range; allowed [{lo}, {hi_s}]")
    return int(value)


def check_choice(owner: str, name: str, value: Any, choices: tuple[str, ...]) -> str:
    """Validate that ``value`` is one of ``choices``."""
    if value not in choices:
        raise ParameterError(owner, name, f" = {value!r} is not allowed; choose one of {choices}")
    return str(value)


def _set(obj: object, name: str, value: Any) -> None:
    object.__setattr__(obj, name, value)


# --------------------------------------------------------------------------------------------
# gear and pair
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Gear:
    """One helical gear.

    Parameters
    ----------
    teeth : int
        Number of teeth z (6 … 1000).
    normal_module : float
        Normal module m_n [m].
    normal_pressure_angle : float
        Normal pressure angle α_n [rad], in (0, π/4].
    helix_angle : float
        Reference helix angle β [rad], in [0, π/2).  β = 0 is a spur gear.
    hand : {"right", "left"}
        Helix hand.  The two gears of an external pair must have opposite hands (spur: any).
    face_width : float
        Face width B [m].
    mass : float
        Mass [kg].
    bore_radius : float
        Bore or hub radius r_int [m] used by the fillet-foundation compliance; below the root
        radius.
    bearing_stiffness_y, bearing_stiffness_z : float
        Equivalent support stiffness along the line of action (y) and axially (z) [N/m].
    youngs_modulus : float
        Young's modulus E [Pa].
    poisson_ratio : float
        Poisson's ratio ν [dimensionless], in (0, 0.5).
    addendum_coefficient, dedendum_coefficient : float
        h_a* and h_f* in units of m_n [dimensionless].
    profile_shift : float
        Profile shift coefficient x (units of m_n) [dimensionless].
    moment_of_inertia : float or None
        Polar moment of inertia about the axis [kg·m²]; ``None`` means a solid disc of the pitch
        radius (:data:`gearfault.assumptions.INERTIA_MODEL`).
    """

    teeth: int
    normal_module: float
    normal_pressure_angle: float
    helix_angle: float
    hand: Hand
    face_width: float
    mass: float
    bore_radius: float
    bearing_stiffness_y: float
    bearing_stiffness_z: float
    youngs_modulus: float = A.YOUNGS_MODULUS.value
    poisson_ratio: float = A.POISSON_RATIO.value
    addendum_coefficient: float = A.ADDENDUM_COEFFICIENT.value
    dedendum_coefficient: float = A.DEDENDUM_COEFFICIENT.value
    profile_shift: float = A.PROFILE_SHIFT.value
    moment_of_inertia: float | None = None

    def __post_init__(self) -> None:
        o = "Gear"
        _set(self, "teeth", check_int(o, "teeth", self.teeth, 6, 1000))
        _set(
            self,
            "normal_module",
            check_range(o, "normal_module", self.normal_module, 1e-5, 0.1, unit="m"),
        )
        _set(
            self,
            "normal_pressure_angle",
            check_range(
                o,
                "normal_pressure_angle",
                self.normal_pressure_angle,
                0.0,
                math.pi / 4,
                lo_open=True,
                unit="rad",
            ),
        )
        _set(
            self,
            "helix_angle",
            check_range(
                o, "helix_angle", self.helix_angle, 0.0, math.pi / 2, hi_open=True, unit="rad"
            ),
        )
        _set(self, "hand", check_choice(o, "hand", self.hand, ("right", "left")))
        _set(
            self,
            "face_width",
            check_range(o, "face_width", self.face_width, 0.0, 2.0, lo_open=True, unit="m"),
        )
        _set(self, "mass", check_range(o, "mass", self.mass, 0.0, None, lo_open=True, unit="kg"))
        _set(
            self,
            "bore_radius",
            check_range(o, "bore_radius", self.bore_radius, 0.0, None, lo_open=True, unit="m"),
        )
        for name in ("bearing_stiffness_y", "bearing_stiffness_z"):
            _set(
                self,
                name,
                check_range(o, name, getattr(self, name), 0.0, None, lo_open=True, unit="N/m"),
            )
        _set(
            self,
            "youngs_modulus",
            check_range(o, "youngs_modulus", self.youngs_modulus, 1e8, 1e13, unit="Pa"),
        )
        _set(
            self,
            "poisson_ratio",
            check_range(
                o, "poisson_ratio", self.poisson_ratio, 0.0, 0.5, lo_open=True, hi_open=True
            ),
        )
        _set(
            self,
            "addendum_coefficient",
            check_range(o, "addendum_coefficient", self.addendum_coefficient, 0.5, 1.5),
        )
        _set(
            self,
            "dedendum_coefficient",
            check_range(o, "dedendum_coefficient", self.dedendum_coefficient, 0.8, 2.0),
        )
        _set(self, "profile_shift", check_range(o, "profile_shift", self.profile_shift, -1.0, 1.0))
        if self.moment_of_inertia is not None:
            _set(
                self,
                "moment_of_inertia",
                check_range(
                    o,
                    "moment_of_inertia",
                    self.moment_of_inertia,
                    0.0,
                    None,
                    lo_open=True,
                    unit="kg·m²",
                ),
            )
        # geometric consistency: the root circle must lie above the bore
        m_t = self.normal_module / math.cos(self.helix_angle)
        r_pitch = self.teeth * m_t / 2.0
        r_root = r_pitch - (self.dedendum_coefficient - self.profile_shift) * self.normal_module
        if not self.bore_radius < r_root:
            raise ParameterError(
                "Gear",
                "bore_radius",
                f" = {self.bore_radius:g} m is out of range; it must be below the root radius "
                f"{r_root:g} m (allowed (0, {r_root:g}) m)",
            )

    @property
    def inertia(self) -> float:
        """Polar moment of inertia [kg·m²] (the given one, or a solid disc of pitch radius)."""
        if self.moment_of_inertia is not None:
            return self.moment_of_inertia
        r_pitch = self.teeth * self.normal_module / math.cos(self.helix_angle) / 2.0
        return 0.5 * self.mass * r_pitch**2

    @property
    def shear_modulus(self) -> float:
        """Shear modulus G = E / (2 (1 + ν)) [Pa]."""
        return self.youngs_modulus / (2.0 * (1.0 + self.poisson_ratio))


@dataclass(frozen=True)
class GearPair:
    """An external helical pair: the pinion (driving) and the gear (driven).

    The two gears must share normal module, normal pressure angle and helix angle, have
    opposite hands (unless spur), and the same face width is assumed for the mesh (the
    smaller of the two is the contact width).
    """

    pinion: Gear
    gear: Gear

    def __post_init__(self) -> None:
        p, g = self.pinion, self.gear
        if not isinstance(p, Gear) or not isinstance(g, Gear):
            raise ValueError("GearPair.pinion and GearPair.gear must be Gear objects")
        for name in ("normal_module", "normal_pressure_angle", "helix_angle"):
            a, b = getattr(p, name), getattr(g, name)
            if not math.isclose(a, b, rel_tol=1e-12, abs_tol=1e-15):
                raise ValueError(
                    f"GearPair: pinion.{name} = {a:g} and gear.{name} = {b:g} must be equal "
                    "for a pair that meshes"
                )
        if p.helix_angle > 0 and p.hand == g.hand:
            raise ValueError(
                f"GearPair: pinion.hand = {p.hand!r} and gear.hand = {g.hand!r}; an external "
                "helical pair needs opposite hands"
            )

    @property
    def face_width(self) -> float:
        """Contact face width [m]: the smaller of the two face widths."""
        return min(self.pinion.face_width, self.gear.face_width)

    @property
    def ratio(self) -> float:
        """Gear ratio z_gear / z_pinion."""
        return self.gear.teeth / self.pinion.teeth

    def member(self, which: GearName) -> Gear:
        """The pinion or the gear by name."""
        check_choice("GearPair", "member", which, ("pinion", "gear"))
        return self.pinion if which == "pinion" else self.gear


# --------------------------------------------------------------------------------------------
# crack
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Crack:
    """A straight tooth-root crack running through the whole face width.

    Parameters
    ----------
    depth : float
        Crack depth q [m], ≥ 0 (0 is the healthy tooth).  Its largest value depends on the
        tooth and the angle; :class:`Scenario` and the stiffness model check it against the
        gear (:func:`gearfault.simulator.mesh.geometry.max_crack_depth`).
    angle : float
        Crack angle ν [rad] between the crack and the tooth centre line, in (0, π/2): the crack
        tip lies q sin ν nearer the centre line than the crack start (h_c1 = h_r − q sin ν).
    gear : {"pinion", "gear"}
        Which gear carries the cracked tooth.
    tooth : int
        Index of the cracked tooth, 0 … z − 1 (tooth 0 is the one in mesh at angle 0).
    """

    depth: float
    angle: float = A.CRACK_ANGLE.value
    gear: GearName = "pinion"
    tooth: int = 0

    def __post_init__(self) -> None:
        o = "Crack"
        _set(self, "depth", check_range(o, "depth", self.depth, 0.0, 0.05, unit="m"))
        _set(
            self,
            "angle",
            check_range(
                o, "angle", self.angle, 0.0, math.pi / 2, lo_open=True, hi_open=True, unit="rad"
            ),
        )
        _set(self, "gear", check_choice(o, "gear", self.gear, ("pinion", "gear")))
        _set(self, "tooth", check_int(o, "tooth", self.tooth, 0, 999))


# --------------------------------------------------------------------------------------------
# operating point
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Operating:
    """An operating point of the pair.

    Parameters
    ----------
    speed : float
        Pinion speed Ω₁ [rad/s], > 0.
    input_torque : float
        Torque on the pinion T₁ [N·m], ≥ 0; the output torque is T₂ = T₁ · z₂/z₁ (steady state).
    backlash : float
        Half backlash b of Eq. (4) [m], ≥ 0 (the total clearance is 2b).
    mean_error : float
        Mean transmission error e₀ of Eq. (7) [m].
    error_amplitude : float
        First-harmonic transmission-error amplitude er₁ [m], ≥ 0.
    error_phase : float
        Its phase φ₁ [rad].
    mesh_damping_ratio : float
        ζ_m of Eq. (5) [dimensionless], in [0, 1).
    bearing_damping_ratio : float
        ζ_b [dimensionless]: each support damper is c = 2 ζ_b √(k m), in [0, 1).
    """

    speed: float = A.SPEED.value
    input_torque: float = A.INPUT_TORQUE.value
    backlash: float = A.BACKLASH.value
    mean_error: float = A.MEAN_ERROR.value
    error_amplitude: float = A.ERROR_AMPLITUDE.value
    error_phase: float = A.ERROR_PHASE.value
    mesh_damping_ratio: float = A.MESH_DAMPING_RATIO.value
    bearing_damping_ratio: float = A.BEARING_DAMPING_RATIO.value

    def __post_init__(self) -> None:
        o = "Operating"
        _set(
            self, "speed", check_range(o, "speed", self.speed, 0.0, 1e5, lo_open=True, unit="rad/s")
        )
        _set(
            self,
            "input_torque",
            check_range(o, "input_torque", self.input_torque, 0.0, 1e5, unit="N·m"),
        )
        _set(self, "backlash", check_range(o, "backlash", self.backlash, 0.0, 1e-2, unit="m"))
        _set(
            self, "mean_error", check_range(o, "mean_error", self.mean_error, -1e-2, 1e-2, unit="m")
        )
        _set(
            self,
            "error_amplitude",
            check_range(o, "error_amplitude", self.error_amplitude, 0.0, 1e-2, unit="m"),
        )
        _set(
            self,
            "error_phase",
            check_range(o, "error_phase", self.error_phase, -2 * math.pi, 2 * math.pi, unit="rad"),
        )
        _set(
            self,
            "mesh_damping_ratio",
            check_range(o, "mesh_damping_ratio", self.mesh_damping_ratio, 0.0, 1.0, hi_open=True),
        )
        _set(
            self,
            "bearing_damping_ratio",
            check_range(
                o, "bearing_damping_ratio", self.bearing_damping_ratio, 0.0, 1.0, hi_open=True
            ),
        )

    @property
    def speed_rpm(self) -> float:
        """Pinion speed [r/min] (for display only)."""
        return rad_per_s_to_rpm(self.speed)


# --------------------------------------------------------------------------------------------
# numerical options
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class MeshOptions:
    """Numerical options of the mesh-stiffness calculation.

    Parameters
    ----------
    slices : int
        Number of slices along the face width (1 … 2000).  One slice is the spur model.
    positions_per_mesh_period : int
        Angular positions of the stiffness table per mesh period (8 … 4096).
    quadrature_points : int
        Gauss–Legendre points per integral of the compliance (4 … 256).
    crack_weakens_root_segment : bool
        With r_b > r_f: whether the crack also weakens the straight segment between the root
        and base circles (physically it does, since the crack starts at the root; the paper's
        printed Eq. (10) treats the segment as healthy).
    """

    slices: int = A.SLICES.value
    positions_per_mesh_period: int = A.POSITIONS_PER_MESH_PERIOD.value
    quadrature_points: int = A.QUADRATURE_POINTS.value
    crack_weakens_root_segment: bool = A.CRACK_WEAKENS_ROOT_SEGMENT.value

    def __post_init__(self) -> None:
        o = "MeshOptions"
        _set(self, "slices", check_int(o, "slices", self.slices, 1, 2000))
        _set(
            self,
            "positions_per_mesh_period",
            check_int(o, "positions_per_mesh_period", self.positions_per_mesh_period, 8, 4096),
        )
        _set(
            self,
            "quadrature_points",
            check_int(o, "quadrature_points", self.quadrature_points, 4, 256),
        )
        if not isinstance(self.crack_weakens_root_segment, bool):
            raise ValueError(
                f"MeshOptions.crack_weakens_root_segment must be true or false, got "
                f"{self.crack_weakens_root_segment!r}"
            )


@dataclass(frozen=True)
class IntegrationOptions:
    """Numerical options of the time integration.

    Parameters
    ----------
    steps_per_mesh_period : int
        Fixed RK4 steps per mesh period (8 … 100000).
    transient_revolutions : int
        Pinion revolutions discarded before recording (0 … 100000).
    record_revolutions : int
        Pinion revolutions recorded after the transient (1 … 1000000).
    keep_every : int
        Keep every k-th integration step in the stored time series (1 … 1000000).
    steady_state_tolerance : float
        End the transient early once the revolution strobe repeats (period ≤
        :data:`~gearfault.assumptions.STEADY_STATE_MAX_PERIOD` revolutions) to this relative
        tolerance (max-norm against the state's norm), in [0, 1); 0 disables the early stop.
    store_series : bool
        Store the time series; ``False`` keeps only the strobe samples (bounded memory).
    """

    steps_per_mesh_period: int = A.STEPS_PER_MESH_PERIOD.value
    transient_revolutions: int = A.TRANSIENT_REVOLUTIONS.value
    record_revolutions: int = A.RECORD_REVOLUTIONS.value
    keep_every: int = 1
    steady_state_tolerance: float = 0.0
    store_series: bool = True

    def __post_init__(self) -> None:
        o = "IntegrationOptions"
        _set(
            self,
            "steady_state_tolerance",
            check_range(
                o, "steady_state_tolerance", self.steady_state_tolerance, 0.0, 1.0, hi_open=True
            ),
        )
        if not isinstance(self.store_series, bool):
            raise ValueError(
                f"IntegrationOptions.store_series must be true or false, got {self.store_series!r}"
            )
        _set(
            self,
            "steps_per_mesh_period",
            check_int(o, "steps_per_mesh_period", self.steps_per_mesh_period, 8, 100000),
        )
        _set(
            self,
            "transient_revolutions",
            check_int(o, "transient_revolutions", self.transient_revolutions, 0, 100000),
        )
        _set(
            self,
            "record_revolutions",
            check_int(o, "record_revolutions", self.record_revolutions, 1, 1000000),
        )
        _set(self, "keep_every", check_int(o, "keep_every", self.keep_every, 1, 1000000))


# --------------------------------------------------------------------------------------------
# a whole scenario: what a config file holds
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Scenario:
    """Everything a command needs: the pair, an optional crack, the operating point, options.

    The crack depth is checked against the cracked gear's tooth here, so an impossible crack
    is refused with the largest depth allowed at its angle.
    """

    pair: GearPair = field(default_factory=lambda: paper_pair())
    operating: Operating = field(default_factory=Operating)
    crack: Crack | None = None
    mesh: MeshOptions = field(default_factory=MeshOptions)
    integration: IntegrationOptions = field(default_factory=IntegrationOptions)

    def __post_init__(self) -> None:
        for name, kind in (
            ("pair", GearPair),
            ("operating", Operating),
            ("mesh", MeshOptions),
            ("integration", IntegrationOptions),
        ):
            if not isinstance(getattr(self, name), kind):
                raise ValueError(
                    f"Scenario.{name} must be {kind.__name__}, got "
                    f"{type(getattr(self, name)).__name__} {getattr(self, name)!r}"
                )
        if self.crack is not None and not isinstance(self.crack, Crack):
            raise ValueError(
                f"Scenario.crack must be Crack or None, got {type(self.crack).__name__}"
            )
        if self.crack is not None:
            from gearfault.simulator.mesh.geometry import check_crack

            check_crack(self.pair, self.crack)
            tooth_count = self.pair.member(self.crack.gear).teeth
            if self.crack.tooth >= tooth_count:
                raise ParameterError(
                    "Crack",
                    "tooth",
                    f" = {self.crack.tooth} is out of range; allowed [0, {tooth_count - 1}] for "
                    f"the {self.crack.gear} with {tooth_count} teeth",
                )

    def with_(self, **changes: Any) -> Scenario:
        """A copy with some top-level fields replaced (validated again)."""
        return replace(self, **changes)


# --------------------------------------------------------------------------------------------
# the paper's defaults
# --------------------------------------------------------------------------------------------
def paper_gear(which: GearName = "pinion") -> Gear:
    """The pinion or the gear of the seed paper's Table 1, plus documented assumptions."""
    check_choice("paper_gear", "which", which, ("pinion", "gear"))
    common: dict[str, Any] = dict(
        normal_module=1.6e-3,
        normal_pressure_angle=math.radians(19.0),
        helix_angle=math.radians(23.5),
        face_width=32e-3,
        youngs_modulus=206e9,
        poisson_ratio=0.3,
    )
    if which == "pinion":
        return Gear(
            teeth=21,
            hand="right",
            mass=0.92,
            bore_radius=A.PINION_BORE_RADIUS.value,
            bearing_stiffness_y=6.0e8,
            bearing_stiffness_z=6.0e8,
            **common,
        )
    return Gear(
        teeth=65,
        hand="left",
        mass=1.45,
        bore_radius=A.GEAR_BORE_RADIUS.value,
        bearing_stiffness_y=1.5e8,
        bearing_stiffness_z=1.5e8,
        **common,
    )


def paper_pair() -> GearPair:
    """The seed paper's pair (Table 1): z = 21/65, m_n = 1.6 mm, α_n = 19°, β = 23.5°."""
    return GearPair(pinion=paper_gear("pinion"), gear=paper_gear("gear"))


def paper_operating(**changes: Any) -> Operating:
    """The default operating point (10 000 r/min and the documented assumptions)."""
    return Operating(**changes)


def paper_scenario(**changes: Any) -> Scenario:
    """The paper's pair at the default operating point, healthy unless ``crack`` is given."""
    return Scenario(**changes)


def field_names(cls: type) -> tuple[str, ...]:
    """The dataclass field names of ``cls``, in order."""
    return tuple(f.name for f in fields(cls))
