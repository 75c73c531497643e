"""Poincaré sections and phase portraits from strobe samples of any state.

A *section* is the set of strobe samples of two chosen state coordinates (e.g. the pinion's y
displacement [m] and velocity [m/s]).  For the gear two strobes are standard:

* the **mesh strobe** — one point per mesh period; the tooth in mesh at strobe k is
  ``tooth_index = (first_strobe_index + k) mod z₁``, so the points of one tooth (e.g. the
  cracked one) can be picked out, and a steady cracked run shows up to z₁ distinct points;
* the **revolution strobe** — one point per pinion revolution (every z₁-th mesh strobe), always
  at the same tooth; a steady cracked run shows one point.

:class:`PoincareSection` holds flat arrays (points, strobe index, tooth index) that go straight
into a table (:meth:`PoincareSection.to_frame`) or into DBSCAN (``section.points``).  Sampling
a dense or measured time history at a strobe period is :func:`strobe_time_series`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from gearfault.simulator.flows import positive_float, positive_int

if TYPE_CHECKING:
    import pandas as pd
    from matplotlib.axes import Axes

__all__ = [
    "PhasePortrait",
    "PoincareSection",
    "phase_portrait",
    "plot_phase_portrait",
    "plot_section",
    "poincare_section",
    "revolution_section",
    "strobe_time_series",
]

StrobeKind = Literal["mesh", "revolution", "custom"]
Coordinate = int | str


def _readonly(arr: np.ndarray) -> np.ndarray:
    arr = np.ascontiguousarray(arr)
    arr.setflags(write=False)
    return arr


def _resolve(coordinate: Coordinate, names: Sequence[str] | None, n_state: int) -> int:
    if isinstance(coordinate, str):
        if names is None or coordinate not in names:
            raise ValueError(f"coordinate {coordinate!r} is not a state name; names are {names!r}")
        return list(names).index(coordinate)
    if isinstance(coordinate, bool) or not isinstance(coordinate, int | np.integer):
        raise ValueError(f"coordinate must be an index or a name, got {coordinate!r}")
    if not 0 <= coordinate < n_state:
        raise ValueError(f"coordinate = {coordinate} is out of range; allowed [0, {n_state - 1}]")
    return int(coordinate)


def _states_2d(name: str, states: Any) -> np.ndarray:
    arr = np.asarray(states, dtype=np.float64)
    if arr.ndim != 2 or arr.shape[0] < 1:
        raise ValueError(f"{name} must be an (n_samples, n_state) array, got shape {arr.shape}")
    return arr


@dataclass(frozen=True)
class PoincareSection:
    """Strobe points of two state coordinates (read-only arrays).

    Attributes
    ----------
    points : numpy.ndarray
        ``(n, 2)`` section points [``units``, SI].
    strobe_index : numpy.ndarray
        ``(n,)`` int64 index of each strobe since the start of recording (mesh periods for the
        mesh strobe, revolutions for the revolution strobe).
    tooth_index : numpy.ndarray or None
        ``(n,)`` int64 tooth of the driving gear in mesh at each strobe (``strobe_index mod
        teeth`` for the mesh strobe, constant for the revolution strobe); None without ``teeth``.
    names : tuple of str
        Names of the two coordinates.
    units : tuple of str
        Their units (SI).
    strobe : {"mesh", "revolution", "custom"}
        Which strobe made the points.
    period : float or None
        Strobe period [s].
    teeth : int or None
        Tooth count z₁ of the driving gear.
    """

    points: np.ndarray
    strobe_index: np.ndarray
    tooth_index: np.ndarray | None
    names: tuple[str, str]
    units: tuple[str, str]
    strobe: StrobeKind
    period: float | None
    teeth: int | None

    def __len__(self) -> int:
        return int(self.points.shape[0])

    def for_tooth(self, tooth: int) -> PoincareSection:
        """The points taken while ``tooth`` was in mesh (a revolution strobe at that tooth)."""
        return revolution_section(self, tooth)

    def to_frame(self) -> pd.DataFrame:
        """A pandas DataFrame: ``strobe_index``, ``tooth_index`` (if known), the two coordinates.

        Column units are in ``frame.attrs["units"]``; the strobe kind and period in
        ``frame.attrs``.
        """
        import pandas as pd

        data: dict[str, np.ndarray] = {"strobe_index": np.asarray(self.strobe_index)}
        if self.tooth_index is not None:
            data["tooth_index"] = np.asarray(self.tooth_index)
        data[self.names[0]] = np.asarray(self.points[:, 0])
        data[self.names[1]] = np.asarray(self.points[:, 1])
        frame = pd.DataFrame(data)
        frame.attrs["units"] = dict(zip(self.names, self.units, strict=True))
        frame.attrs["strobe"] = self.strobe
        frame.attrs["period_s"] = self.period
        frame.attrs["teeth"] = self.teeth
        return frame

    def as_arrays(self) -> dict[str, np.ndarray]:
        """Plain arrays (``points``, ``strobe_index`` and, if known, ``tooth_index``)."""
        out = {"points": np.array(self.points), "strobe_index": np.array(self.strobe_index)}
        if self.tooth_index is not None:
            out["tooth_index"] = np.array(self.tooth_index)
        return out


def poincare_section(
    strobe_states: Any,
    *,
    coordinates: tuple[Coordinate, Coordinate] = (0, 1),
    state_names: Sequence[str] | None = None,
    units: tuple[str, str] | None = None,
    strobe: StrobeKind = "mesh",
    teeth: int | None = None,
    first_strobe_index: int = 0,
    revolution_tooth: int = 0,
    period: float | None = None,
) -> PoincareSection:
    """Build a Poincaré section from strobe samples of the full state.

    Parameters
    ----------
    strobe_states : array_like
        ``(n_strobes, n_state)`` state at each strobe [SI units].
    coordinates : (int or str, int or str)
        The two coordinates, by index or by name (with ``state_names``), e.g.
        ``("y_pinion", "v_y_pinion")``.
    state_names : sequence of str, optional
        Names of the state coordinates; default the gear model's ``STATE_NAMES`` for its
        10-column state, else ``x0, x1, …``.
    units : (str, str), optional
        Units of the two coordinates (SI), for labels and tables.  Default: from the gear
        model's state names (``m`` for a displacement, ``m/s`` for a ``v_…`` velocity); any
        other state must give them.
    strobe : {"mesh", "revolution", "custom"}
        The strobe that made the samples.
    teeth : int, optional
        Tooth count z₁ of the driving gear (>= 1); enables ``tooth_index``.
    first_strobe_index : int
        Strobe index of the first sample (>= 0): mesh periods (mesh strobe) or revolutions
        since the start of recording.
    revolution_tooth : int
        For the revolution strobe, the tooth in mesh at every strobe (0 … teeth − 1).
    period : float, optional
        Strobe period [s].

    Returns
    -------
    PoincareSection
    """
    states = _states_2d("strobe_states", strobe_states)
    if strobe not in ("mesh", "revolution", "custom"):
        raise ValueError(
            f"strobe = {strobe!r} is not allowed; choose 'mesh', 'revolution' or 'custom'"
        )
    if state_names is not None and len(state_names) != states.shape[1]:
        raise ValueError(
            f"state_names = {tuple(state_names)!r} has {len(state_names)} names; allowed exactly "
            f"{states.shape[1]}, one per state coordinate"
        )
    state_names = _model_names(state_names, states.shape[1])
    i = _resolve(coordinates[0], state_names, states.shape[1])
    j = _resolve(coordinates[1], state_names, states.shape[1])
    first = positive_int("first_strobe_index", first_strobe_index, lo=0)
    z = None if teeth is None else positive_int("teeth", teeth)
    if period is not None:
        period = positive_float("period", period, "s")
    strobe_index = first + np.arange(states.shape[0], dtype=np.int64)
    tooth_index = None
    if z is not None:
        if strobe == "revolution":
            tooth = positive_int("revolution_tooth", revolution_tooth, lo=0)
            if tooth >= z:
                raise ValueError(
                    f"revolution_tooth = {tooth} is out of range; allowed [0, {z - 1}]"
                )
            tooth_index = np.full(states.shape[0], tooth, dtype=np.int64)
        else:
            tooth_index = strobe_index % z
    names, units = _names_and_units(state_names, states.shape[1], (i, j), units)
    return PoincareSection(
        points=_readonly(states[:, [i, j]]),
        strobe_index=_readonly(strobe_index),
        tooth_index=None if tooth_index is None else _readonly(tooth_index),
        names=names,
        units=units,
        strobe=strobe,
        period=period,
        teeth=z,
    )


def revolution_section(mesh_section: PoincareSection, tooth: int = 0) -> PoincareSection:
    """The revolution strobe at ``tooth``: the mesh-strobe points taken while it was in mesh.

    Parameters
    ----------
    mesh_section : PoincareSection
        A mesh-strobe section with ``teeth`` known.
    tooth : int
        Tooth index (0 … teeth − 1).

    Returns
    -------
    PoincareSection
        ``strobe = "revolution"``, strobe index counted in revolutions, period × teeth.
    """
    if (
        mesh_section.strobe != "mesh"
        or mesh_section.teeth is None
        or mesh_section.tooth_index is None
    ):
        raise ValueError("revolution_section needs a mesh-strobe section with teeth known")
    z = mesh_section.teeth
    tooth = positive_int("tooth", tooth, lo=0)
    if tooth >= z:
        raise ValueError(f"tooth = {tooth} is out of range; allowed [0, {z - 1}]")
    keep = np.asarray(mesh_section.tooth_index) == tooth
    return PoincareSection(
        points=_readonly(np.asarray(mesh_section.points)[keep]),
        strobe_index=_readonly(np.asarray(mesh_section.strobe_index)[keep] // z),
        tooth_index=_readonly(np.asarray(mesh_section.tooth_index)[keep]),
        names=mesh_section.names,
        units=mesh_section.units,
        strobe="revolution",
        period=None if mesh_section.period is None else mesh_section.period * z,
        teeth=z,
    )


def strobe_time_series(
    time: Any,
    states: Any,
    period: float,
    *,
    phase: float = 0.0,
    t_start: float | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Sample a time history at ``t_k = phase + k · period`` by cubic interpolation.

    For dense simulated output or a measured signal (the compiled simulators strobe exactly
    at their steps and do not need this).

    Parameters
    ----------
    time : array_like
        ``(n,)`` strictly increasing sample times [s].
    states : array_like
        ``(n,)`` or ``(n, n_state)`` samples [SI units].
    period : float
        Strobe period [s] (> 0).
    phase : float
        Strobe phase: a strobe instant [s].
    t_start : float, optional
        Earliest strobe instant [s] (e.g. the end of the transient); default ``time[0]``.

    Returns
    -------
    (strobe_times, strobe_states) : (numpy.ndarray, numpy.ndarray)
        ``(m,)`` instants [s] and ``(m, n_state)`` interpolated states.
    """
    from scipy.interpolate import CubicSpline

    t = np.asarray(time, dtype=np.float64).reshape(-1)
    x = np.asarray(states, dtype=np.float64)
    if x.ndim == 1:
        x = x[:, None]
    if t.size < 4 or x.shape[0] != t.size:
        raise ValueError(
            f"time ({t.size} samples) and states ({x.shape[0]} rows) must match, >= 4 samples"
        )
    if not np.all(np.diff(t) > 0.0):
        raise ValueError("time must be strictly increasing")
    period = positive_float("period", period, "s")
    start = t[0] if t_start is None else float(t_start)
    first = int(np.ceil((start - phase) / period - 1e-9))
    last = int(np.floor((t[-1] - phase) / period + 1e-9))
    k = np.arange(first, last + 1)
    instants = phase + k * period
    instants = instants[(instants >= t[0]) & (instants <= t[-1])]
    spline = CubicSpline(t, x, axis=0)
    return instants, np.asarray(spline(instants))


@dataclass(frozen=True)
class PhasePortrait:
    """Two coordinates of a trajectory against each other.

    Attributes
    ----------
    x, y : numpy.ndarray
        The coordinates [``units``].
    names : tuple of str
        Their names.
    units : tuple of str
        Their units (SI).
    """

    x: np.ndarray
    y: np.ndarray
    names: tuple[str, str]
    units: tuple[str, str]


def phase_portrait(
    states: Any,
    *,
    coordinates: tuple[Coordinate, Coordinate] = (0, 1),
    state_names: Sequence[str] | None = None,
    units: tuple[str, str] | None = None,
    time: Any = None,
    t_start: float | None = None,
) -> PhasePortrait:
    """Phase portrait of two state coordinates, optionally after ``t_start``.

    Parameters
    ----------
    states : array_like
        ``(n, n_state)`` trajectory [SI units].
    coordinates, state_names, units
        As in :func:`poincare_section`.
    time : array_like, optional
        ``(n,)`` sample times [s]; needed with ``t_start``.
    t_start : float, optional
        Keep samples at ``time >= t_start`` [s] (drop the transient).

    Returns
    -------
    PhasePortrait
    """
    x = _states_2d("states", states)
    state_names = _model_names(state_names, x.shape[1])
    i = _resolve(coordinates[0], state_names, x.shape[1])
    j = _resolve(coordinates[1], state_names, x.shape[1])
    names, units = _names_and_units(state_names, x.shape[1], (i, j), units)
    if t_start is not None:
        if time is None:
            raise ValueError("t_start needs time")
        t = np.asarray(time, dtype=np.float64).reshape(-1)
        if t.size != x.shape[0]:
            raise ValueError(f"time has {t.size} samples for {x.shape[0]} states")
        x = x[t >= t_start]
    return PhasePortrait(
        x=_readonly(x[:, i].copy()),
        y=_readonly(x[:, j].copy()),
        names=names,
        units=units,
    )


def _model_names(state_names: Sequence[str] | None, width: int) -> Sequence[str] | None:
    """The gear model's ``STATE_NAMES`` for its 10-column state when no names are given."""
    from gearfault.simulator.dynamics.model import STATE_NAMES

    if state_names is None and width == len(STATE_NAMES):
        return STATE_NAMES
    return state_names


def _names_and_units(
    state_names: Sequence[str] | None,
    width: int,
    chosen: tuple[int, int],
    units: tuple[str, str] | None,
) -> tuple[tuple[str, str], tuple[str, str]]:
    """Names and units [SI] of the two chosen coordinates.

    Units default to the gear model's: a displacement in m, a ``v_…`` velocity in m/s (until
    session 11 the default was ("m", "m/s") whatever was chosen, so y₁ against z₁ was
    labelled a velocity).
    """
    from gearfault.simulator.dynamics.model import STATE_NAMES

    names = tuple(str(state_names[k]) if state_names is not None else f"x{k}" for k in chosen)
    if units is not None:
        if len(units) != 2:
            raise ValueError(f"units = {units!r}: give two, one per coordinate")
        return (names[0], names[1]), (str(units[0]), str(units[1]))
    if not all(n in STATE_NAMES for n in names):
        raise ValueError(
            f"units: give the units of {names[0]!r} and {names[1]!r} (SI); they are known "
            f"only for the gear model's state ({', '.join(STATE_NAMES)})"
        )
    derived = tuple("m/s" if n.startswith("v_") else "m" for n in names)
    return (names[0], names[1]), (derived[0], derived[1])


def _label(name: str, unit: str) -> str:
    return f"{name} [{unit or '–'}]"  # no unit given: a dimensionless coordinate


def plot_section(
    section: PoincareSection,
    ax: Axes | None = None,
    *,
    by_tooth: bool = False,
    **scatter_kwargs: Any,
) -> Axes:
    """Scatter a section on ``ax`` (a new figure if None), axes labelled with units.

    Parameters
    ----------
    section : PoincareSection
        The points.
    ax : matplotlib.axes.Axes, optional
        Target axes.
    by_tooth : bool
        Colour the points by tooth index (needs ``section.tooth_index``).
    **scatter_kwargs
        Passed to ``Axes.scatter`` (default marker size 4).

    Returns
    -------
    matplotlib.axes.Axes
    """
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots()
    kwargs: dict[str, Any] = {"s": 4}
    kwargs.update(scatter_kwargs)
    if by_tooth:
        if section.tooth_index is None:
            raise ValueError("by_tooth needs a section with tooth_index (give teeth)")
        kwargs.setdefault("c", np.asarray(section.tooth_index))
        kwargs.setdefault("cmap", "viridis")
    ax.scatter(section.points[:, 0], section.points[:, 1], **kwargs)
    ax.set_xlabel(_label(section.names[0], section.units[0]))
    ax.set_ylabel(_label(section.names[1], section.units[1]))
    ax.set_title(f"Poincaré section ({section.strobe} strobe)")
    return ax


def plot_phase_portrait(
    portrait: PhasePortrait, ax: Axes | None = None, **plot_kwargs: Any
) -> Axes:
    """Draw a phase portrait on ``ax`` (a new figure if None), axes labelled with units."""
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots()
    kwargs: dict[str, Any] = {"lw": 0.5}
    kwargs.update(plot_kwargs)
    ax.plot(portrait.x, portrait.y, **kwargs)
    ax.set_xlabel(_label(portrait.names[0], portrait.units[0]))
    ax.set_ylabel(_label(portrait.names[1], portrait.units[1]))
    ax.set_title("Phase portrait")
    return ax
