"""The equations of motion of the helical pair, written once.

Coordinates and sign conventions
--------------------------------
The paper's 6-DOF bending–torsional–axial model (Eq. 1) has the coordinates
``(y₁, z₁, y₂, z₂, θ₁, θ₂)``:

* ``y`` is the translation of a gear centre along the **transverse line of action**, positive
  in the direction of the force the pinion exerts on the gear;
* ``z`` is the axial translation; the axis ``+z`` is chosen so that the pinion's driving
  rotation θ₁ is right-handed about it;
* θ₁ is the pinion rotation in its driving sense and θ₂ the gear rotation in its driven sense,
  so that a positive rotation of either moves its contact point along ``+y`` by r_b θ.

The relative approach of the two flanks along the tooth normal (in the base plane, inclined by
β_b to the transverse line of action) is the projection of the displacements

    δ = cos β_b (y₁ − y₂ + r_b1 θ₁ − r_b2 θ₂) + s sin β_b (z₁ − z₂) − e(t),

with s = −1 for a right-hand pinion and s = +1 for a left-hand pinion (derivation: on the base
plane the contact line of a right-hand pinion's driving flank is u − z tan β_b = const, ``u``
the roll distance along ``+y``; its normal pointing out of the pinion is
(cos β_b, −sin β_b)).  The printed Eq. (2) carries −cos β on the torsional term, which makes
the torsional stiffness negative; here every generalised force is −F ∂δ/∂q from this one
projection, so the stiffness matrix is symmetric and, with constant stiffness and no damping,
the energy is conserved.

Reduction
---------
With the relative coordinate x = r_b1 θ₁ − r_b2 θ₂ and the equivalent mass
m_e = I₁ I₂ / (I₁ r_b2² + I₂ r_b1²), the torsional pair becomes

    m_e ẍ = T₁ / r_b1 − cos β_b F       (steady state, T₂ = T₁ r_b2 / r_b1),

and the remaining combination of θ₁, θ₂ is a free rigid-body rotation that carries no force.
The reduced model has the five coordinates ``q = (y₁, z₁, y₂, z₂, x)``, mass matrix
M = diag(m₁, m₁, m₂, m₂, m_e), projection p = (cos β_b, s sin β_b, −cos β_b, −s sin β_b,
cos β_b) and

    M q̈ + C_b q̇ + K_b q + p F = f_ext,      F = k_n(t) f(δ) + c_m(t) δ̇,   δ = p·q − e(t),

with the bearing matrices K_b = diag(k₁y, k₁z, k₂y, k₂z, 0), C_b likewise, the dead zone
f(δ) of Eq. (4) (b = half backlash) and f_ext = (0, 0, 0, 0, T₁/r_b1).

Stiffness and damping
---------------------
The :class:`~gearfault.simulator.mesh.table.StiffnessTable` holds the stiffness along the
transverse line of action; the force of Eq. (3) acts along the normal, so
k_n = k_table / cos² β_b and the torsional stiffness the model sees, k_n cos² β_b, is the
table's value.  The stiffness is read at the nominal pinion angle Ω t from a periodic cubic
spline of the table (a constant table stays exactly constant).

The mesh damping of Eq. (5) uses the current stiffness:
c_m(t) = 2 ζ_m √(k_n(t) m_e) / cos β_b, i.e. Eq. (5) written along the normal with the
equivalent mass seen along the normal, m_e / cos² β_b; the torsional mesh oscillator on rigid
supports then has the damping ratio ζ_m exactly
(:data:`gearfault.assumptions.MESH_DAMPING_DEFINITION`).  The damping acts along δ̇ (which
includes −ė) at all times, in and out of contact, as Eq. (3) is written.
Each support damper is c = 2 ζ_b √(k m).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from gearfault.params import GearPair, Operating
from gearfault.simulator.mesh.geometry import base_helix_angle, base_radius
from gearfault.simulator.mesh.table import StiffnessTable

__all__ = [
    "DOF_NAMES",
    "N_DOF",
    "N_STATE",
    "STATE_NAMES",
    "DynamicModel",
    "PeriodicSpline",
    "axial_sign",
    "build_model",
    "dead_zone",
    "dead_zone_potential",
    "equivalent_mass",
]

FloatArray = NDArray[np.float64]

DOF_NAMES: tuple[str, ...] = ("y1", "z1", "y2", "z2", "x")
"""Names of the five reduced coordinates (all in m)."""
STATE_NAMES: tuple[str, ...] = (*DOF_NAMES, *(f"v_{n}" for n in DOF_NAMES))
"""Names of the ten state components: displacements [m] then velocities [m/s]."""
N_DOF = len(DOF_NAMES)
N_STATE = len(STATE_NAMES)


def axial_sign(pair: GearPair) -> float:
    """The sign s of the axial term of δ: −1 for a right-hand pinion, +1 for a left-hand one.

    With the axis ``+z`` chosen so that the pinion's driving rotation is right-handed about
    it (module docstring).  For a spur pair (β = 0) the term vanishes and the sign is kept
    for definiteness.
    """
    return -1.0 if pair.pinion.hand == "right" else 1.0


def equivalent_mass(
    inertia_1: float, inertia_2: float, base_radius_1: float, base_radius_2: float
) -> float:
    """m_e = I₁ I₂ / (I₁ r_b2² + I₂ r_b1²) [kg] of the relative coordinate x.

    Parameters
    ----------
    inertia_1, inertia_2 : float
        Polar moments of inertia of the pinion and the gear [kg·m²].
    base_radius_1, base_radius_2 : float
        Base radii [m].
    """
    return inertia_1 * inertia_2 / (inertia_1 * base_radius_2**2 + inertia_2 * base_radius_1**2)


def dead_zone(delta: ArrayLike, half_backlash: float) -> FloatArray:
    """The backlash function f(δ) of Eq. (4) [m]: δ − b above b, δ + b below −b, else 0.

    Parameters
    ----------
    delta : array_like
        Mesh deflection δ along the tooth normal [m].
    half_backlash : float
        b [m], ≥ 0 (the total clearance is 2b).
    """
    d = np.asarray(delta, dtype=np.float64)
    b = float(half_backlash)
    return np.where(d > b, d - b, np.where(d < -b, d + b, 0.0))


def dead_zone_potential(delta: ArrayLike, half_backlash: float) -> FloatArray:
    """∫₀^δ f(s) ds = ½ f(δ)² [m²], the mesh potential energy per unit stiffness.

    Parameters
    ----------
    delta : array_like
        Mesh deflection δ [m].
    half_backlash : float
        b [m], ≥ 0.
    """
    f = dead_zone(delta, half_backlash)
    return 0.5 * f * f


class PeriodicSpline:
    """Periodic cubic spline through samples on the uniform grid 0, 2π/n, …, 2π(n−1)/n.

    The second derivatives solve the circulant system M_{i−1} + 4 M_i + M_{i+1} =
    6 (y_{i+1} − 2 y_i + y_{i−1}) / Δ², done exactly with the FFT; this is the same (unique)
    interpolant as ``scipy.interpolate.CubicSpline(..., bc_type="periodic")``, without its
    import cost.

    Parameters
    ----------
    samples : ndarray, shape (n,)
        Values at the grid points (n ≥ 3) [any unit; the spline has the same unit].
    """

    def __init__(self, samples: ArrayLike) -> None:
        y = np.array(samples, dtype=np.float64).reshape(-1)
        n = y.size
        if n < 3 or not np.all(np.isfinite(y)):
            raise ValueError(f"PeriodicSpline: need ≥ 3 finite samples, got {n}")
        self.step = 2.0 * math.pi / n
        rhs = 6.0 * (np.roll(y, -1) - 2.0 * y + np.roll(y, 1)) / self.step**2
        eig = 4.0 + 2.0 * np.cos(2.0 * math.pi * np.arange(n) / n)  # symbol of [1, 4, 1]
        self.second = np.fft.ifft(np.fft.fft(rhs) / eig).real
        self.values = y

    def __call__(self, angle: ArrayLike) -> FloatArray:
        """Interpolated values at ``angle`` [rad] (any real angle; periodic)."""
        a = np.mod(np.asarray(angle, dtype=np.float64), 2.0 * math.pi)
        n = self.values.size
        pos = a / self.step
        i = np.minimum(np.floor(pos).astype(np.int64), n - 1)
        t = pos - i  # in [0, 1]
        j = (i + 1) % n
        y0, y1 = self.values[i], self.values[j]
        m0, m1 = self.second[i], self.second[j]
        h2 = self.step**2 / 6.0
        u = 1.0 - t
        return u * y0 + t * y1 + h2 * ((u**3 - u) * m0 + (t**3 - t) * m1)


def _bearing_damping(ratio: float, stiffness: float, mass: float) -> float:
    return 2.0 * ratio * math.sqrt(stiffness * mass)


@dataclass(frozen=True, eq=False)
class DynamicModel:
    """The reduced 5-DOF model of one pair at one operating point (all SI).

    Build it with :func:`build_model`.  Positions are ordered as :data:`DOF_NAMES`, states as
    :data:`STATE_NAMES`.

    Attributes
    ----------
    pinion_teeth, gear_teeth : int
        z₁, z₂.
    mass_1, mass_2 : float
        Gear masses [kg].
    inertia_1, inertia_2 : float
        Polar moments of inertia [kg·m²].
    base_radius_1, base_radius_2 : float
        Base radii [m].
    base_helix_angle : float
        β_b [rad].
    axial_sign : float
        s in δ (−1 right-hand pinion, +1 left-hand) [dimensionless].
    bearing_stiffness : ndarray, shape (4,)
        k₁y, k₁z, k₂y, k₂z [N/m].
    bearing_damping : ndarray, shape (4,)
        c₁y, c₁z, c₂y, c₂z [N·s/m].
    input_torque : float
        T₁ [N·m]; the output torque is T₁ r_b2 / r_b1.
    speed : float
        Pinion speed Ω [rad/s].
    half_backlash : float
        b [m].
    mean_error, error_amplitude, error_phase : float
        e₀ [m], er₁ [m], φ₁ [rad] of Eq. (7).
    mesh_damping_ratio : float
        ζ_m [dimensionless].
    stiffness_table : StiffnessTable
        Transverse mesh stiffness over one pinion revolution.
    """

    pinion_teeth: int
    gear_teeth: int
    mass_1: float
    mass_2: float
    inertia_1: float
    inertia_2: float
    base_radius_1: float
    base_radius_2: float
    base_helix_angle: float
    axial_sign: float
    bearing_stiffness: FloatArray
    bearing_damping: FloatArray
    input_torque: float
    speed: float
    half_backlash: float
    mean_error: float
    error_amplitude: float
    error_phase: float
    mesh_damping_ratio: float
    stiffness_table: StiffnessTable
    _normal_samples: FloatArray = field(init=False, repr=False)
    _spline: PeriodicSpline | None = field(init=False, repr=False)
    _cache: dict[str, FloatArray] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        kb = np.array(self.bearing_stiffness, dtype=np.float64).reshape(4)
        cb = np.array(self.bearing_damping, dtype=np.float64).reshape(4)
        kb.setflags(write=False)
        cb.setflags(write=False)
        object.__setattr__(self, "bearing_stiffness", kb)
        object.__setattr__(self, "bearing_damping", cb)
        samples = np.array(self.stiffness_table.stiffness, dtype=np.float64) / (
            math.cos(self.base_helix_angle) ** 2
        )
        samples.setflags(write=False)
        object.__setattr__(self, "_normal_samples", samples)
        spline = PeriodicSpline(samples) if np.ptp(samples) > 0.0 else None
        object.__setattr__(self, "_spline", spline)
        object.__setattr__(
            self,
            "_cache",
            {
                "p": self.projection(),
                "m": np.diag(self.mass_matrix()).copy(),
                "kb": np.append(kb, 0.0),
                "cb": np.append(cb, 0.0),
                "f_ext": self.external_force(),
            },
        )

    # ------------------------------------------------------------------ scalar properties
    @property
    def cos_b(self) -> float:
        """cos β_b."""
        return math.cos(self.base_helix_angle)

    @property
    def axial_factor(self) -> float:
        """s sin β_b, the axial entries of the projection."""
        return self.axial_sign * math.sin(self.base_helix_angle)

    @property
    def equivalent_mass(self) -> float:
        """m_e = I₁ I₂ / (I₁ r_b2² + I₂ r_b1²) [kg]."""
        return equivalent_mass(
            self.inertia_1, self.inertia_2, self.base_radius_1, self.base_radius_2
        )

    @property
    def output_torque(self) -> float:
        """T₂ = T₁ r_b2 / r_b1 [N·m] (steady state)."""
        return self.input_torque * self.base_radius_2 / self.base_radius_1

    @property
    def static_force(self) -> float:
        """Force on the relative coordinate, T₁ / r_b1 [N]."""
        return self.input_torque / self.base_radius_1

    @property
    def static_mesh_force(self) -> float:
        """Steady mesh force along the tooth normal, T₁ / (r_b1 cos β_b) [N]."""
        return self.static_force / self.cos_b

    @property
    def mesh_angular_frequency(self) -> float:
        """ω_m = z₁ Ω [rad/s]."""
        return self.pinion_teeth * self.speed

    @property
    def mesh_frequency(self) -> float:
        """f_m = z₁ Ω / 2π [Hz]."""
        return self.mesh_angular_frequency / (2.0 * math.pi)

    @property
    def rotation_frequency(self) -> float:
        """Pinion rotation frequency Ω / 2π [Hz]."""
        return self.speed / (2.0 * math.pi)

    @property
    def mesh_period(self) -> float:
        """T_m = 2π / (z₁ Ω) [s]."""
        return 2.0 * math.pi / self.mesh_angular_frequency

    @property
    def revolution_period(self) -> float:
        """One pinion revolution 2π / Ω [s]."""
        return 2.0 * math.pi / self.speed

    # ------------------------------------------------------------------ matrices
    def projection(self) -> FloatArray:
        """p with δ = p·q − e(t): (cos β_b, s sin β_b, −cos β_b, −s sin β_b, cos β_b)."""
        c, s = self.cos_b, self.axial_factor
        return np.array([c, s, -c, -s, c])

    def mass_matrix(self) -> FloatArray:
        """M = diag(m₁, m₁, m₂, m₂, m_e) [kg]."""
        return np.diag([self.mass_1, self.mass_1, self.mass_2, self.mass_2, self.equivalent_mass])

    def bearing_stiffness_matrix(self) -> FloatArray:
        """K_b = diag(k₁y, k₁z, k₂y, k₂z, 0) [N/m]."""
        return np.diag(np.append(self.bearing_stiffness, 0.0))

    def bearing_damping_matrix(self) -> FloatArray:
        """C_b = diag(c₁y, c₁z, c₂y, c₂z, 0) [N·s/m]."""
        return np.diag(np.append(self.bearing_damping, 0.0))

    def stiffness_matrix(self, normal_stiffness: float | None = None) -> FloatArray:
        """Linear stiffness matrix K_b + k_n p pᵀ [N/m] for a constant normal stiffness.

        Parameters
        ----------
        normal_stiffness : float, optional
            k_n [N/m]; default the mean of the table converted to the normal direction.
        """
        k = self.mean_normal_stiffness if normal_stiffness is None else float(normal_stiffness)
        p = self.projection()
        return self.bearing_stiffness_matrix() + k * np.outer(p, p)

    def damping_matrix(self, normal_stiffness: float | None = None) -> FloatArray:
        """Linear damping matrix C_b + c_m p pᵀ [N·s/m] at a constant normal stiffness [N/m]."""
        k = self.mean_normal_stiffness if normal_stiffness is None else float(normal_stiffness)
        p = self.projection()
        return self.bearing_damping_matrix() + float(self.mesh_damping(k)) * np.outer(p, p)

    def external_force(self) -> FloatArray:
        """f_ext = (0, 0, 0, 0, T₁ / r_b1) [N]."""
        return np.array([0.0, 0.0, 0.0, 0.0, self.static_force])

    def natural_frequencies(self, normal_stiffness: float | None = None) -> FloatArray:
        """Undamped natural frequencies [Hz] of the linear model (ascending), constant k_n.

        ``normal_stiffness`` is k_n [N/m] (default: the mean over the revolution).
        """
        from scipy.linalg import eigh

        w2 = eigh(self.stiffness_matrix(normal_stiffness), self.mass_matrix(), eigvals_only=True)
        return np.sqrt(np.clip(w2, 0.0, None)) / (2.0 * math.pi)

    def largest_angular_frequency(self) -> float:
        """Largest undamped natural angular frequency [rad/s] at the table's largest stiffness."""
        return float(
            2.0 * math.pi * self.natural_frequencies(float(self._normal_samples.max()))[-1]
        )

    # ------------------------------------------------------------------ the full 6-DOF model
    def full_mass_matrix(self) -> FloatArray:
        """Mass matrix of the unreduced model (y₁, z₁, y₂, z₂, θ₁, θ₂) [kg, kg·m²]."""
        return np.diag(
            [self.mass_1, self.mass_1, self.mass_2, self.mass_2, self.inertia_1, self.inertia_2]
        )

    def full_projection(self) -> FloatArray:
        """∂δ/∂(y₁, z₁, y₂, z₂, θ₁, θ₂): (c, s sin β_b, −c, −s sin β_b, c r_b1, −c r_b2)."""
        c, s = self.cos_b, self.axial_factor
        return np.array([c, s, -c, -s, c * self.base_radius_1, -c * self.base_radius_2])

    def full_stiffness_matrix(self, normal_stiffness: float | None = None) -> FloatArray:
        """Stiffness matrix of the unreduced model for a constant normal stiffness [N/m]."""
        k = self.mean_normal_stiffness if normal_stiffness is None else float(normal_stiffness)
        p = self.full_projection()
        kb = np.diag(np.append(self.bearing_stiffness, [0.0, 0.0]))
        return kb + k * np.outer(p, p)

    # ------------------------------------------------------------------ time-varying terms
    @property
    def normal_stiffness_samples(self) -> FloatArray:
        """The table converted to the tooth normal, k / cos² β_b [N/m] (read-only)."""
        return self._normal_samples

    @property
    def mean_normal_stiffness(self) -> float:
        """Mean normal stiffness over the revolution [N/m]."""
        return float(np.mean(self._normal_samples))

    def normal_stiffness_at_angle(self, angle: ArrayLike) -> FloatArray:
        """k_n at pinion angles ``angle`` [rad] (periodic cubic spline of the table) [N/m]."""
        a = np.mod(np.asarray(angle, dtype=np.float64), 2.0 * math.pi)
        if self._spline is None:
            return np.full(a.shape, float(self._normal_samples[0]))
        return self._spline(a)

    def normal_stiffness(self, time: ArrayLike) -> FloatArray:
        """k_n(t) at the nominal pinion angle Ω t [N/m], at times ``time`` [s]."""
        return self.normal_stiffness_at_angle(self.speed * np.asarray(time, dtype=np.float64))

    def mesh_damping(self, normal_stiffness: ArrayLike) -> FloatArray:
        """c_m = 2 ζ_m √(k_n m_e) / cos β_b [N·s/m] for normal stiffness ``k_n`` [N/m]."""
        k = np.asarray(normal_stiffness, dtype=np.float64)
        return 2.0 * self.mesh_damping_ratio * np.sqrt(k * self.equivalent_mass) / self.cos_b

    def transmission_error(self, time: ArrayLike) -> FloatArray:
        """e(t) = e₀ + er₁ cos(ω_m t + φ₁) of Eq. (7) [m], at times ``time`` [s]."""
        t = np.asarray(time, dtype=np.float64)
        return self.mean_error + self.error_amplitude * np.cos(
            self.mesh_angular_frequency * t + self.error_phase
        )

    def transmission_error_rate(self, time: ArrayLike) -> FloatArray:
        """ė(t) [m/s], at times ``time`` [s]."""
        t = np.asarray(time, dtype=np.float64)
        w = self.mesh_angular_frequency
        return -self.error_amplitude * w * np.sin(w * t + self.error_phase)

    # ------------------------------------------------------------------ state functions
    def mesh_deflection(self, state: ArrayLike, time: ArrayLike) -> FloatArray:
        """δ = p·q − e(t) [m] for states [m, m/s] of shape (..., 10) at times ``time`` [s]."""
        u = np.asarray(state, dtype=np.float64)
        return u[..., :N_DOF] @ self.projection() - self.transmission_error(time)

    def mesh_deflection_rate(self, state: ArrayLike, time: ArrayLike) -> FloatArray:
        """δ̇ = p·q̇ − ė(t) [m/s] for states [m, m/s] at times ``time`` [s]."""
        u = np.asarray(state, dtype=np.float64)
        return u[..., N_DOF:] @ self.projection() - self.transmission_error_rate(time)

    def mesh_force(self, state: ArrayLike, time: ArrayLike) -> FloatArray:
        """F = k_n f(δ) + c_m δ̇ along the tooth normal [N] (Eq. 3).

        ``state`` [m, m/s] of shape (..., 10), ``time`` [s].
        """
        t = np.asarray(time, dtype=np.float64)
        k = self.normal_stiffness(t)
        return k * dead_zone(self.mesh_deflection(state, t), self.half_backlash) + (
            self.mesh_damping(k) * self.mesh_deflection_rate(state, t)
        )

    def rhs(self, time: float, state: FloatArray) -> FloatArray:
        """du/dt of the first-order system u = (q, q̇) [m/s, m/s²] (the reference path).

        M q̈ = f_ext − K_b q − C_b q̇ − p F with F = k_n(t) f(δ) + c_m(t) δ̇ (Eq. 3).
        ``time`` [s], ``state`` u [m, m/s].
        """
        q = state[:N_DOF]
        v = state[N_DOF:]
        p = self._cache["p"]
        k = float(self.normal_stiffness(time))
        w = self.mesh_angular_frequency * time + self.error_phase
        e = self.mean_error + self.error_amplitude * math.cos(w)
        e_rate = -self.error_amplitude * self.mesh_angular_frequency * math.sin(w)
        delta = float(p @ q) - e
        b = self.half_backlash
        f = delta - b if delta > b else (delta + b if delta < -b else 0.0)
        force = k * f + float(self.mesh_damping(k)) * (float(p @ v) - e_rate)
        acc = (
            self._cache["f_ext"] - self._cache["kb"] * q - self._cache["cb"] * v - p * force
        ) / self._cache["m"]
        return np.concatenate([v, acc])

    def energy(self, state: ArrayLike, normal_stiffness: float | None = None) -> FloatArray:
        """Kinetic + potential energy [J] of states (..., 10) [m, m/s] for a constant normal
        stiffness ``normal_stiffness`` [N/m] (default: the mean).

        The potential is ½ qᵀ K_b q + k_n ∫f(δ)dδ with δ = p·q − e₀; conserved when the
        damping, the error amplitude and the torque are zero and the stiffness is constant.
        """
        u = np.asarray(state, dtype=np.float64)
        k = self.mean_normal_stiffness if normal_stiffness is None else float(normal_stiffness)
        q, v = u[..., :N_DOF], u[..., N_DOF:]
        masses = np.diag(self.mass_matrix())
        kinetic = 0.5 * np.sum(masses * v * v, axis=-1)
        kb = np.append(self.bearing_stiffness, 0.0)
        bearing = 0.5 * np.sum(kb * q * q, axis=-1)
        delta = q @ self.projection() - self.mean_error
        return kinetic + bearing + k * dead_zone_potential(delta, self.half_backlash)

    def static_equilibrium(self, normal_stiffness: float | None = None) -> FloatArray:
        """The static state (q, 0) under T₁ with constant k_n and e = e₀ [m, m/s].

        ``normal_stiffness`` is k_n [N/m] (default: the mean over the revolution).

        The working-flank solution (δ > b) when T₁ > 0; with T₁ = 0 the bearings are unloaded
        and x centres δ in the clearance (δ = 0 when |e₀| ≤ b, else touching).
        """
        k = self.mean_normal_stiffness if normal_stiffness is None else float(normal_stiffness)
        p = self.projection()
        q = np.zeros(N_DOF)
        if self.input_torque > 0.0:
            force = self.static_mesh_force
            q[:4] = -p[:4] * force / self.bearing_stiffness
            delta = self.half_backlash + force / k
            q[4] = (delta + self.mean_error - p[:4] @ q[:4]) / p[4]
        else:
            q[4] = self.mean_error / p[4]
        return np.concatenate([q, np.zeros(N_DOF)])

    def characteristic_length(self) -> float:
        """A displacement scale [m]: b + |e₀| + er₁ + static deflection (≥ 1 nm)."""
        static = self.static_mesh_force / max(self.mean_normal_stiffness, 1.0)
        return max(self.half_backlash + abs(self.mean_error) + self.error_amplitude + static, 1e-9)

    # ------------------------------------------------------------------ kernel arrays
    def stage_table(self, steps_per_mesh_period: int) -> FloatArray:
        """k_n [N/m], c_m [N·s/m], e [m], ė [m/s] at every RK4 stage time over one revolution,
        shape (2 S + 1, 4).

        With the fixed step h = T_m / N (N = ``steps_per_mesh_period``) the stage times
        t, t + h/2, t + h of every step fall on the half-step grid j h / 2; over one pinion
        revolution (S = z₁ N steps) the stiffness, its damping coefficient and e(t) repeat, so
        the kernel indexes row 2·(step mod S) + {0, 1, 2}.  The last row repeats row 0.
        """
        n_half = 2 * self.pinion_teeth * int(steps_per_mesh_period)
        j = np.arange(n_half + 1)
        angle = 2.0 * math.pi * j / n_half  # nominal pinion angle Ω t_j
        k = self.normal_stiffness_at_angle(angle)
        k[-1] = k[0]
        out = np.empty((n_half + 1, 4))
        out[:, 0] = k
        out[:, 1] = self.mesh_damping(k)
        per_mesh = 2 * int(steps_per_mesh_period)
        mesh_phase = 2.0 * math.pi * (j % per_mesh) / per_mesh  # ω_m t_j, wrapped exactly
        out[:, 2] = self.mean_error + self.error_amplitude * np.cos(mesh_phase + self.error_phase)
        out[:, 3] = (
            -self.error_amplitude
            * self.mesh_angular_frequency
            * np.sin(mesh_phase + self.error_phase)
        )
        return out

    def kernel_parameters(self, steps_per_mesh_period: int) -> FloatArray:
        """The constant coefficients of the compiled right-hand side (see ``kernels.P_*``) [SI,
        per entry]."""
        from gearfault.simulator.dynamics import kernels as K

        p = self.projection()
        m = np.diag(self.mass_matrix())
        kb = np.append(self.bearing_stiffness, 0.0)
        cb = np.append(self.bearing_damping, 0.0)
        out = np.zeros(K.N_PARAMS)
        out[K.P_COS] = p[0]
        out[K.P_SIN] = p[1]
        out[K.P_BACKLASH] = self.half_backlash
        out[K.P_W : K.P_W + 4] = kb[:4] / m[:4]
        out[K.P_G : K.P_G + 4] = cb[:4] / m[:4]
        out[K.P_PM : K.P_PM + 5] = p / m
        out[K.P_A0] = self.static_force / m[4]
        out[K.P_H] = self.mesh_period / steps_per_mesh_period
        return out


def build_model(pair: GearPair, operating: Operating, stiffness: StiffnessTable) -> DynamicModel:
    """The reduced dynamic model of ``pair`` at ``operating`` with mesh ``stiffness``.

    Parameters
    ----------
    pair : GearPair
        The pair (masses, inertias :attr:`Gear.inertia`, bearing stiffnesses).
    operating : Operating
        Speed [rad/s], torque [N·m], half backlash [m], error [m, rad], damping ratios.
    stiffness : StiffnessTable
        Transverse mesh stiffness over one pinion revolution [N/m]; its ``pinion_teeth`` must
        be the pinion's, and a nonzero ``base_helix_angle`` must be the pair's.
    """
    if not isinstance(stiffness, StiffnessTable):
        raise ValueError(f"stiffness must be a StiffnessTable, got {type(stiffness).__name__}")
    p, g = pair.pinion, pair.gear
    if stiffness.pinion_teeth != p.teeth:
        raise ValueError(
            f"stiffness.pinion_teeth = {stiffness.pinion_teeth} does not match the pinion's "
            f"{p.teeth} teeth (allowed: {p.teeth})"
        )
    beta_b = base_helix_angle(p)
    if stiffness.base_helix_angle != 0.0 and not math.isclose(
        stiffness.base_helix_angle, beta_b, rel_tol=1e-9, abs_tol=1e-12
    ):
        raise ValueError(
            f"stiffness.base_helix_angle = {stiffness.base_helix_angle:.12g} rad does not match "
            f"the pair's base helix angle {beta_b:.12g} rad (allowed: that value, or 0 for "
            "'unspecified')"
        )
    kb = np.array(
        [p.bearing_stiffness_y, p.bearing_stiffness_z, g.bearing_stiffness_y, g.bearing_stiffness_z]
    )
    masses = np.array([p.mass, p.mass, g.mass, g.mass])
    cb = np.array(
        [
            _bearing_damping(operating.bearing_damping_ratio, k, m)
            for k, m in zip(kb, masses, strict=True)
        ]
    )
    return DynamicModel(
        pinion_teeth=p.teeth,
        gear_teeth=g.teeth,
        mass_1=p.mass,
        mass_2=g.mass,
        inertia_1=p.inertia,
        inertia_2=g.inertia,
        base_radius_1=base_radius(p),
        base_radius_2=base_radius(g),
        base_helix_angle=beta_b,
        axial_sign=axial_sign(pair),
        bearing_stiffness=kb,
        bearing_damping=cb,
        input_torque=operating.input_torque,
        speed=operating.speed,
        half_backlash=operating.backlash,
        mean_error=operating.mean_error,
        error_amplitude=operating.error_amplitude,
        error_phase=operating.error_phase,
        mesh_damping_ratio=operating.mesh_damping_ratio,
        stiffness_table=stiffness,
    )
