"""The result of one simulation: time series, strobe samples and the parameters behind them.

A :class:`Response` is a frozen record of SI arrays plus the parameters that produced it as a
JSON string, saved to and loaded from one ``.npz`` file (``allow_pickle=False``, written
atomically).  Sections, spectra and features are computed from it downstream.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from gearfault.fileio import reading, write_npz
from gearfault.simulator.dynamics.model import DOF_NAMES, N_DOF, N_STATE, STATE_NAMES

__all__ = ["RESPONSE_FORMAT_VERSION", "Response", "is_response_file"]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

RESPONSE_FORMAT_VERSION = 1
"""Version of the ``.npz`` layout written by :meth:`Response.save`."""

_ARRAY_FIELDS = (
    "time",
    "state",
    "mesh_deflection",
    "mesh_force",
    "contact_loss",
    "back_impact",
    "mesh_strobe_time",
    "mesh_strobe_state",
    "revolution_strobe_time",
    "revolution_strobe_state",
)


@dataclass(frozen=True, eq=False)
class Response:
    """One simulated run.

    Attributes
    ----------
    time : ndarray, shape (n,)
        Sample times [s] (every ``keep_every``-th integration step, covering
        [t_start, t_end) of the recorded span; empty when only strobes were kept).
    state : ndarray, shape (n, 10)
        Displacements y₁, z₁, y₂, z₂, x [m] then their velocities [m/s]
        (:data:`~gearfault.simulator.dynamics.model.STATE_NAMES`);
        x = r_b1 θ₁ − r_b2 θ₂ is the dynamic transmission error along the transverse line of
        action.
    mesh_deflection : ndarray, shape (n,)
        δ = p·q − e(t) along the tooth normal [m].
    mesh_force : ndarray, shape (n,)
        Mesh force along the normal F = k_n f(δ) + c_m δ̇ [N].
    contact_loss : ndarray of bool, shape (n,)
        True where |δ| ≤ b (teeth apart, inside the clearance).
    back_impact : ndarray of bool, shape (n,)
        True where δ < −b (back-side contact).
    mesh_strobe_time, mesh_strobe_state : ndarray, shapes (n_m,), (n_m, 10)
        States at every mesh-period instant t = j T_m of the recorded span [s; m, m/s].
    revolution_strobe_time, revolution_strobe_state : ndarray, shapes (n_r,), (n_r, 10)
        States at every pinion-revolution instant t = j 2π/Ω [s; m, m/s].
    parameters_json : str
        JSON of the pair, operating point, integration options, stiffness description,
        method and run facts (transient length run, steady state reached, …).
    """

    time: FloatArray
    state: FloatArray
    mesh_deflection: FloatArray
    mesh_force: FloatArray
    contact_loss: BoolArray
    back_impact: BoolArray
    mesh_strobe_time: FloatArray
    mesh_strobe_state: FloatArray
    revolution_strobe_time: FloatArray
    revolution_strobe_state: FloatArray
    parameters_json: str

    def __post_init__(self) -> None:
        n = np.asarray(self.time).shape[0]
        for name in _ARRAY_FIELDS:
            arr = np.asarray(getattr(self, name))
            if name in ("contact_loss", "back_impact"):
                arr = np.ascontiguousarray(arr, dtype=np.bool_)
            else:
                arr = np.ascontiguousarray(arr, dtype=np.float64)
            if name.endswith("state"):
                if arr.ndim != 2 or arr.shape[1] != N_STATE:
                    raise ValueError(
                        f"Response.{name} must have shape (n, {N_STATE}), got {arr.shape}"
                    )
            elif arr.ndim != 1:
                raise ValueError(f"Response.{name} must be 1-D, got shape {arr.shape}")
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
        for name in ("state", "mesh_deflection", "mesh_force", "contact_loss", "back_impact"):
            if getattr(self, name).shape[0] != n:
                raise ValueError(
                    f"Response.{name} has {getattr(self, name).shape[0]} rows; time has {n}"
                )
        if self.mesh_strobe_state.shape[0] != self.mesh_strobe_time.shape[0]:
            raise ValueError("Response.mesh_strobe_state and mesh_strobe_time differ in length")
        if self.revolution_strobe_state.shape[0] != self.revolution_strobe_time.shape[0]:
            raise ValueError(
                "Response.revolution_strobe_state and revolution_strobe_time differ in length"
            )
        if not isinstance(self.parameters_json, str):
            raise ValueError("Response.parameters_json must be a JSON string")
        json.loads(self.parameters_json)

    # ------------------------------------------------------------------ named access
    @property
    def parameters(self) -> dict[str, Any]:
        """The parameters as a dict (parsed from :attr:`parameters_json`)."""
        result: dict[str, Any] = json.loads(self.parameters_json)
        return result

    @staticmethod
    def dof_index(name: str) -> int:
        """Column of displacement ``name`` in :attr:`state` (one of ``y1 z1 y2 z2 x``)."""
        if name not in DOF_NAMES:
            raise ValueError(f"unknown degree of freedom {name!r}; choose one of {DOF_NAMES}")
        return DOF_NAMES.index(name)

    def displacement(self, name: str) -> FloatArray:
        """Displacement time series of DOF ``name`` [m]."""
        return self.state[:, self.dof_index(name)]

    def velocity(self, name: str) -> FloatArray:
        """Velocity time series of DOF ``name`` [m/s]."""
        return self.state[:, N_DOF + self.dof_index(name)]

    @property
    def state_names(self) -> tuple[str, ...]:
        """Names of the state columns."""
        return STATE_NAMES

    @property
    def y1(self) -> FloatArray:
        """Pinion displacement along the line of action [m]."""
        return self.displacement("y1")

    @property
    def z1(self) -> FloatArray:
        """Pinion axial displacement [m]."""
        return self.displacement("z1")

    @property
    def y2(self) -> FloatArray:
        """Gear displacement along the line of action [m]."""
        return self.displacement("y2")

    @property
    def z2(self) -> FloatArray:
        """Gear axial displacement [m]."""
        return self.displacement("z2")

    @property
    def transmission_error(self) -> FloatArray:
        """Dynamic transmission error x = r_b1 θ₁ − r_b2 θ₂ [m]."""
        return self.displacement("x")

    @property
    def sample_interval(self) -> float:
        """Time between stored samples [s] (NaN with fewer than two samples)."""
        if self.time.size < 2:
            return math.nan
        return float(self.time[1] - self.time[0])

    @property
    def sampling_rate(self) -> float:
        """Stored samples per second [Hz]."""
        return 1.0 / self.sample_interval

    @property
    def speed(self) -> float:
        """Pinion speed [rad/s]."""
        return float(self.parameters["operating"]["speed"])

    @property
    def pinion_teeth(self) -> int:
        """z₁."""
        return int(self.parameters["pair"]["pinion"]["teeth"])

    @property
    def rotation_frequency(self) -> float:
        """Pinion rotation frequency [Hz]."""
        return self.speed / (2.0 * math.pi)

    @property
    def mesh_frequency(self) -> float:
        """Mesh frequency z₁ Ω / 2π [Hz]."""
        return self.pinion_teeth * self.rotation_frequency

    def contact_loss_fraction(self) -> float:
        """Fraction of samples with the teeth apart (|δ| ≤ b)."""
        return float(np.mean(self.contact_loss)) if self.contact_loss.size else 0.0

    def back_impact_fraction(self) -> float:
        """Fraction of samples in back-side contact (δ < −b)."""
        return float(np.mean(self.back_impact)) if self.back_impact.size else 0.0

    # ------------------------------------------------------------------ files
    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write the response to ``path`` (``.npz``, no pickles), atomically; returns the path."""
        dest = Path(path)
        if dest.suffix != ".npz":
            raise ValueError(f"Response.save: path {str(dest)!r} must end in .npz")
        arrays: dict[str, Any] = {name: getattr(self, name) for name in _ARRAY_FIELDS}
        arrays["parameters_json"] = np.array(self.parameters_json)
        arrays["format_version"] = np.array(RESPONSE_FORMAT_VERSION)
        write_npz(dest, arrays)  # fixed member metadata: the same response, the same bytes
        return dest

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> Response:
        """Read a response written by :meth:`save`."""
        p = Path(path)
        if not p.is_file():
            raise ValueError(f"response file {str(p)!r} does not exist")
        with reading(p, "a response file"), np.load(p, allow_pickle=False) as data:
            missing = [n for n in (*_ARRAY_FIELDS, "parameters_json") if n not in data.files]
            if missing:
                raise ValueError(f"{str(p)!r} is not a gearfault response: missing {missing}")
            version = int(data["format_version"]) if "format_version" in data.files else 0
            if version > RESPONSE_FORMAT_VERSION:
                raise ValueError(
                    f"{str(p)!r} has response format {version}; this gearfault reads up to "
                    f"{RESPONSE_FORMAT_VERSION}"
                )
            kwargs: dict[str, Any] = {n: np.array(data[n]) for n in _ARRAY_FIELDS}
            kwargs["parameters_json"] = str(data["parameters_json"][()])
        return cls(**kwargs)

    def field_names(self) -> tuple[str, ...]:
        """Names of the dataclass fields."""
        return tuple(f.name for f in fields(self))


def is_response_file(path: str | os.PathLike[str]) -> bool:
    """Whether ``path`` is an ``.npz`` written by :meth:`Response.save` (it holds every array
    :meth:`Response.load` needs); False for anything else, readable or not."""
    import zipfile

    p = Path(path)
    if p.suffix.lower() != ".npz" or not p.is_file():
        return False
    try:
        with np.load(p, allow_pickle=False) as data:
            return {*_ARRAY_FIELDS, "parameters_json"} <= set(data.files)
    except (OSError, ValueError, zipfile.BadZipFile):
        return False
