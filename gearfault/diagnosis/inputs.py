"""Validated input of the diagnosis estimators: points, point labels and section ids.

The contract (``docs/contracts.md``): ``X`` is an array of section points ``(n_points,
n_coords)``; the rows of one section are consecutive and in strobe (time) order; ``groups``
(1-D, one id per row) says which section a row belongs to, absent meaning "all rows are one
section".  For measured signals a row is one window's feature vector and a group one
recording.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "POINT_LABELS",
    "SECTION_LABELS",
    "Sections",
    "check_labels",
    "section_labels_from_points",
    "split_sections",
]

POINT_LABELS: tuple[str, ...] = ("periodic", "fault", "chaotic")
"""Per-point labels, in the order used for confusion matrices."""

SECTION_LABELS: tuple[str, ...] = ("healthy", "faulty", "chaotic")
"""Per-section labels, in the order used for confusion matrices."""


@dataclass(frozen=True, eq=False)
class Sections:
    """Row ranges of the sections of ``X``.

    Attributes
    ----------
    ids : ndarray, shape (n_sections,)
        The section ids in order of first appearance (``0`` when ``groups`` was absent).
    starts, stops : ndarray of int, shape (n_sections,)
        Row range ``[start, stop)`` of every section.
    """

    ids: NDArray[np.generic]
    starts: NDArray[np.int64]
    stops: NDArray[np.int64]

    def __len__(self) -> int:
        return int(self.starts.size)

    def slices(self) -> list[slice]:
        """One ``slice`` of rows per section."""
        return [slice(int(a), int(b)) for a, b in zip(self.starts, self.stops, strict=True)]

    @property
    def sizes(self) -> NDArray[np.int64]:
        """Rows per section."""
        sizes: NDArray[np.int64] = self.stops - self.starts
        return sizes

    def expand(self, per_section: ArrayLike) -> NDArray[np.generic]:
        """Repeat one value per section onto the rows of that section."""
        values = np.asarray(per_section)
        if values.shape[0] != len(self):
            raise ValueError(f"per_section has {values.shape[0]} values for {len(self)} sections")
        out: NDArray[np.generic] = np.repeat(values, self.sizes, axis=0)
        return out


def _plain(value: Any) -> Any:
    """A numpy scalar as its Python value (``0``, not ``np.int64(0)``, in messages)."""
    return value.item() if isinstance(value, np.generic) else value


def split_sections(
    n_rows: int, groups: ArrayLike | None, *, min_rows: int = 1, why: str = ""
) -> Sections:
    """The sections of ``n_rows`` rows given per-row section ids.

    Parameters
    ----------
    n_rows : int
        Rows of ``X``.
    groups : array_like, shape (n_rows,), optional
        Section id per row (any hashable scalars: int, str); the rows of one section must be
        consecutive.  ``None``: all rows are one section.
    min_rows : int
        Smallest allowed section size (rows).
    why : str
        The reason for ``min_rows``, appended to the error message.

    Raises
    ------
    ValueError
        Wrong length, a section whose rows are not consecutive, or a section smaller than
        ``min_rows``.
    """
    if groups is None:
        ids = np.array([0])
        starts = np.array([0], dtype=np.int64)
        stops = np.array([n_rows], dtype=np.int64)
    else:
        g = np.asarray(groups)
        if g.ndim != 1 or g.shape[0] != n_rows:
            raise ValueError(
                f"groups must be 1-D with one id per row of X ({n_rows}), got shape {g.shape}"
            )
        if n_rows == 0:
            raise ValueError("X has 0 rows; at least one section is needed")
        change = np.flatnonzero(g[1:] != g[:-1]) + 1
        starts = np.concatenate(([0], change)).astype(np.int64)
        stops = np.concatenate((change, [n_rows])).astype(np.int64)
        ids = g[starts]
        try:
            uniq, counts = np.unique(ids, return_counts=True)
        except TypeError as exc:  # ids that cannot be ordered: e.g. ints and strs mixed
            kinds = sorted({type(_plain(v)).__name__ for v in ids})
            raise ValueError(
                f"groups mixes section ids of types {', '.join(kinds)}; give ids of one type "
                "(all int or all str)"
            ) from exc
        if np.any(counts > 1):
            bad = _plain(uniq[counts > 1][0])
            raise ValueError(
                f"the rows of section {bad!r} are not consecutive in X (it appears in "
                f"{int(counts[counts > 1][0])} separate blocks); sort the rows by section, "
                "keeping strobe order inside each section"
            )
    sizes = stops - starts
    if np.any(sizes < min_rows):
        i = int(np.argmin(sizes))
        n = int(sizes[i])
        raise ValueError(
            f"section {_plain(ids[i])!r} has {n} sample{'s' if n != 1 else ''} (n_samples = {n}); "
            f"at least {min_rows} points per section are needed{why}"
        )
    return Sections(ids=ids, starts=starts, stops=stops)


def check_labels(
    y: ArrayLike, n_rows: int, allowed: tuple[str, ...] = POINT_LABELS, name: str = "y"
) -> NDArray[np.str_]:
    """Validate labels: 1-D, one per row, every value one of ``allowed``.

    Raises
    ------
    ValueError
        Naming the wrong shape or the first values that are not allowed.
    """
    arr = np.asarray(y)
    if arr.ndim != 1 or arr.shape[0] != n_rows:
        raise ValueError(f"{name} must be 1-D with one label per row ({n_rows}), got {arr.shape}")
    text = arr.astype(str)
    bad = ~np.isin(text, np.array(allowed))
    if bad.any():
        examples = sorted(set(text[bad].tolist()))[:3]
        raise ValueError(
            f"{name} holds {int(bad.sum())} value(s) that are not labels, e.g. {examples}; "
            f"allowed {allowed}"
        )
    out: NDArray[np.str_] = text.astype("<U8")
    return out


def section_labels_from_points(
    labels: ArrayLike, sections: Sections, fault_share: float = 0.02
) -> NDArray[np.str_]:
    """Section labels implied by point labels (the dataset's run rule).

    ``"chaotic"`` when most points are chaotic; else ``"faulty"`` when at least
    ``fault_share`` of the points are fault points; else ``"healthy"``.
    """
    lab = np.asarray(labels).astype(str)
    out = np.empty(len(sections), dtype="<U8")
    for k, sl in enumerate(sections.slices()):
        part = lab[sl]
        if np.mean(part == "chaotic") > 0.5:
            out[k] = "chaotic"
        elif np.mean(part == "fault") >= fault_share:
            out[k] = "faulty"
        else:
            out[k] = "healthy"
    return out
