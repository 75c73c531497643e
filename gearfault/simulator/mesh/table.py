"""The stiffness table: the contract between any mesh-stiffness model and the simulator.

A :class:`StiffnessTable` holds the mesh stiffness over **one full pinion revolution** against
the pinion rotation angle, on a uniform periodic grid.  Any source plugs in unchanged: the
potential-energy model (:func:`gearfault.simulator.mesh.stiffness.mesh_stiffness`), a constant
(:meth:`StiffnessTable.constant`, for tests and linear studies), or a user's measured table
(:meth:`StiffnessTable.from_csv`).

Direction convention
--------------------
``stiffness`` is the mesh stiffness **along the transverse line of action** (transverse force
per transverse mesh deflection, what the sliced spur-slice energy model yields).  The force of
Eq. (3) acts along the tooth normal in the base plane; the simulator converts with
k_normal = k_transverse / cos² β_b (:meth:`StiffnessTable.normal_stiffness`), so that the
torsional stiffness the model sees is exactly the table's value.
"""

from __future__ import annotations

import csv
import io
import math
import os
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from gearfault.fileio import atomic_write_text, reading

__all__ = ["ReadOnlyArrays", "StiffnessTable"]

FloatArray = NDArray[np.float64]


class ReadOnlyArrays(Mapping[str, FloatArray]):
    """A mapping of names to read-only arrays that cannot be changed after construction.

    What a frozen table holds in ``components``: a plain dict there could be given new or
    replaced entries that no validation saw.  It pickles (for worker processes), unlike
    :class:`types.MappingProxyType`.
    """

    __slots__ = ("_arrays",)
    _arrays: dict[str, FloatArray]

    def __init__(self, arrays: Mapping[str, FloatArray]) -> None:
        object.__setattr__(self, "_arrays", dict(arrays))

    def __setattr__(self, name: str, value: object) -> None:
        raise AttributeError(f"{type(self).__name__} is read-only")

    def __getitem__(self, key: str) -> FloatArray:
        return self._arrays[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self._arrays)

    def __len__(self) -> int:
        return len(self._arrays)

    def __repr__(self) -> str:
        return f"{type(self).__name__}(keys={list(self._arrays)!r})"

    def __reduce__(self) -> tuple[type, tuple[dict[str, FloatArray]]]:
        return (type(self), (self._arrays,))


@dataclass(frozen=True, eq=False)
class StiffnessTable:
    """Mesh stiffness over one pinion revolution.

    Parameters
    ----------
    angle : ndarray, shape (n,)
        Pinion rotation angle [rad], uniform, starting at 0, spacing 2π/n (the point 2π is
        not repeated: the table is periodic).
    stiffness : ndarray, shape (n,)
        Mesh stiffness along the transverse line of action [N/m], positive and finite.
    pinion_teeth : int
        z₁: the table holds z₁ mesh periods.
    base_helix_angle : float
        β_b [rad] of the pair, for the conversion to the normal direction.
    components : mapping of str to ndarray, optional
        Per-component breakdown on the same grid (e.g. ``"hertz"``, ``"bending"`` … in N/m,
        or ``"pairs_in_contact"``), for plots and tests; held as a read-only
        :class:`ReadOnlyArrays` of read-only arrays.
    description : str
        Where the table came from (model, crack, options).
    """

    angle: FloatArray
    stiffness: FloatArray
    pinion_teeth: int
    base_helix_angle: float = 0.0
    components: Mapping[str, FloatArray] = field(default_factory=dict)
    description: str = ""

    def __post_init__(self) -> None:
        angle = np.ascontiguousarray(self.angle, dtype=np.float64)
        stiffness = np.ascontiguousarray(self.stiffness, dtype=np.float64)
        if angle.ndim != 1 or stiffness.shape != angle.shape:
            raise ValueError(
                f"StiffnessTable: angle and stiffness must be 1-D of equal length, got shapes "
                f"{angle.shape} and {stiffness.shape}"
            )
        n = angle.size
        if n < 8:
            raise ValueError(f"StiffnessTable: needs at least 8 positions, got {n}")
        step = 2.0 * math.pi / n
        expected = np.arange(n) * step
        if not np.allclose(angle, expected, rtol=0.0, atol=1e-9 * step * n):
            raise ValueError(
                "StiffnessTable.angle must be the uniform periodic grid 0, 2π/n, …, 2π(n−1)/n [rad]"
            )
        if not np.all(np.isfinite(stiffness)) or np.any(stiffness <= 0):
            bad = int(np.argmax(~np.isfinite(stiffness) | (stiffness <= 0)))
            raise ValueError(
                f"StiffnessTable.stiffness must be positive and finite; position {bad} has "
                f"{float(stiffness[bad])!r} N/m"
            )
        if isinstance(self.pinion_teeth, bool) or not isinstance(
            self.pinion_teeth, int | np.integer
        ):
            raise ValueError(
                f"StiffnessTable.pinion_teeth must be a whole number, got {self.pinion_teeth!r}"
            )
        if not 1 <= int(self.pinion_teeth) <= 1000:
            raise ValueError(
                f"StiffnessTable.pinion_teeth = {self.pinion_teeth}; allowed [1, 1000]"
            )
        if not 0.0 <= self.base_helix_angle < math.pi / 2:
            raise ValueError(
                f"StiffnessTable.base_helix_angle = {self.base_helix_angle:g} rad; allowed [0, π/2)"
            )
        comps = {}
        for key, arr in self.components.items():
            a = np.ascontiguousarray(arr, dtype=np.float64)
            if a.shape != angle.shape:
                raise ValueError(
                    f"StiffnessTable.components[{key!r}] has shape {a.shape}, "
                    f"expected {angle.shape}"
                )
            a.setflags(write=False)
            comps[key] = a
        angle.setflags(write=False)
        stiffness.setflags(write=False)
        object.__setattr__(self, "angle", angle)
        object.__setattr__(self, "stiffness", stiffness)
        object.__setattr__(self, "pinion_teeth", int(self.pinion_teeth))
        object.__setattr__(self, "components", ReadOnlyArrays(comps))

    # ------------------------------------------------------------------ constructors
    @classmethod
    def constant(
        cls,
        value: float,
        pinion_teeth: int,
        positions_per_mesh_period: int = 64,
        base_helix_angle: float = 0.0,
    ) -> StiffnessTable:
        """A constant stiffness ``value`` [N/m] (transverse line of action).

        ``base_helix_angle`` is β_b [rad].
        """
        if not (math.isfinite(value) and value > 0):
            raise ValueError(f"StiffnessTable.constant: value = {value!r} N/m must be > 0")
        n = int(pinion_teeth) * int(positions_per_mesh_period)
        return cls(
            angle=np.arange(n, dtype=np.float64) * (2.0 * math.pi / n),
            stiffness=np.full(n, float(value)),
            pinion_teeth=int(pinion_teeth),
            base_helix_angle=base_helix_angle,
            description=f"constant {value:g} N/m",
        )

    @classmethod
    def from_samples(
        cls,
        stiffness: FloatArray,
        pinion_teeth: int,
        base_helix_angle: float = 0.0,
        description: str = "",
    ) -> StiffnessTable:
        """A table from stiffness samples [N/m] on the uniform grid over one revolution.

        ``base_helix_angle`` is β_b [rad].
        """
        k = np.asarray(stiffness, dtype=np.float64)
        n = k.size
        return cls(
            angle=np.arange(n, dtype=np.float64) * (2.0 * math.pi / max(n, 1)),
            stiffness=k,
            pinion_teeth=pinion_teeth,
            base_helix_angle=base_helix_angle,
            description=description,
        )

    # ------------------------------------------------------------------ derived values
    @property
    def size(self) -> int:
        """Number of angular positions."""
        return int(self.angle.size)

    @property
    def mean(self) -> float:
        """Mean stiffness over the revolution [N/m]."""
        return float(np.mean(self.stiffness))

    @property
    def ripple(self) -> float:
        """Peak-to-peak ripple relative to the mean, (max − min)/mean."""
        return float((self.stiffness.max() - self.stiffness.min()) / self.stiffness.mean())

    def normal_stiffness(self) -> FloatArray:
        """Stiffness along the tooth normal in the base plane, k / cos² β_b [N/m]."""
        return self.stiffness / math.cos(self.base_helix_angle) ** 2

    def at(self, angle: FloatArray | float) -> FloatArray:
        """Stiffness [N/m] at pinion angles ``angle`` [rad], periodic cubic interpolation."""
        from scipy.interpolate import CubicSpline

        x = np.append(self.angle, 2.0 * math.pi)
        y = np.append(self.stiffness, self.stiffness[0])
        spline = CubicSpline(x, y, bc_type="periodic")
        return np.asarray(spline(np.mod(np.asarray(angle, dtype=np.float64), 2.0 * math.pi)))

    # ------------------------------------------------------------------ files
    def to_csv(self, path: str | os.PathLike[str]) -> None:
        """Write ``angle_rad, stiffness_N_per_m`` (plus components) to CSV, atomically.

        A component's column is its name with its unit (``hertz_N_per_m``; the dimensionless
        ``pairs_in_contact`` as it is); :meth:`from_csv` reads the name back without it.
        """
        buf = io.StringIO()
        writer = csv.writer(buf, lineterminator="\n")
        keys = list(self.components)
        buf.write(
            f"# pinion_teeth={self.pinion_teeth} base_helix_angle_rad={self.base_helix_angle!r}\n"
        )
        if self.description:
            buf.write(f"# {self.description}\n")
        writer.writerow(["angle_rad", "stiffness_N_per_m", *(_component_column(k) for k in keys)])
        for i in range(self.size):
            writer.writerow(
                [repr(float(self.angle[i])), repr(float(self.stiffness[i]))]
                + [repr(float(self.components[k][i])) for k in keys]
            )
        atomic_write_text(path, buf.getvalue())

    @classmethod
    def from_csv(
        cls,
        path: str | os.PathLike[str],
        pinion_teeth: int | None = None,
        base_helix_angle: float | None = None,
    ) -> StiffnessTable:
        """Read a table written by :meth:`to_csv`, or a user's two-column CSV.

        A user's file needs columns ``angle_rad`` and ``stiffness_N_per_m`` (a header line)
        on the uniform grid; ``pinion_teeth`` and ``base_helix_angle`` [rad] must then be given
        unless the ``# pinion_teeth=…`` comment line is present.
        """
        p = Path(path)
        if not p.is_file():
            raise ValueError(f"stiffness table {str(p)!r} does not exist or is not a file")
        with reading(p, "a stiffness table (CSV)"):
            text = p.read_text(encoding="utf-8")
        meta: dict[str, str] = {}
        rows = []
        for line in text.splitlines():
            if line.startswith("#"):
                for token in line[1:].split():
                    if "=" in token:
                        k, v = token.split("=", 1)
                        meta[k] = v
                continue
            if line.strip():
                rows.append(line)
        reader = csv.reader(rows)
        header = next(reader, None)
        if header is None or header[:2] != ["angle_rad", "stiffness_N_per_m"]:
            raise ValueError(
                f"{str(p)!r}: the first row must be the header 'angle_rad,stiffness_N_per_m'"
            )
        values = []
        for number, r in enumerate(reader, start=2):
            if len(r) != len(header):
                raise ValueError(
                    f"{str(p)!r}: data row {number} has {len(r)} fields, the header {len(header)}"
                )
            try:
                values.append([float(v) for v in r])
            except ValueError as exc:
                raise ValueError(f"{str(p)!r}: data row {number} is not numeric: {exc}") from exc
        data = np.array(values, dtype=np.float64)
        if data.ndim != 2 or data.shape[0] == 0:
            raise ValueError(f"{str(p)!r}: no stiffness rows")
        teeth = pinion_teeth if pinion_teeth is not None else meta.get("pinion_teeth")
        if teeth is None:
            raise ValueError(f"{str(p)!r}: pinion_teeth is not in the file; pass pinion_teeth=")
        beta_b = (
            base_helix_angle
            if base_helix_angle is not None
            else float(meta.get("base_helix_angle_rad", 0.0))
        )
        comps = {_component_name(name): data[:, 2 + j] for j, name in enumerate(header[2:])}
        return cls(
            angle=data[:, 0],
            stiffness=data[:, 1],
            pinion_teeth=int(teeth),
            base_helix_angle=beta_b,
            components=comps,
            description=f"read from {p.name}",
        )


DIMENSIONLESS_COMPONENTS = ("pairs_in_contact",)
"""Components of a stiffness table that are not stiffnesses (the mean number of tooth pairs in
contact); every other component is in N/m."""

_STIFFNESS_SUFFIX = "_N_per_m"


def _component_column(name: str) -> str:
    """CSV column of a component: its name with its unit."""
    return name if name in DIMENSIONLESS_COMPONENTS else name + _STIFFNESS_SUFFIX


def _component_name(column: str) -> str:
    """Component name of a CSV column (files written before the unit was added have none)."""
    return column.removesuffix(_STIFFNESS_SUFFIX)
