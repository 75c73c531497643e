"""MATLAB ``.mat`` recordings: the numeric variables of a file as channels.

Versions 4, 5 and 7 are read with :func:`scipy.io.loadmat`; version 7.3 (an HDF5 file) with
``h5py`` when it is installed (``pip install h5py``; the ``mat`` extra of gearfault).  Neither
runs code from the file: only numeric arrays are taken, MATLAB objects, cells, structs and
strings are skipped.

Which variables are what:

- **channels**: numeric vectors (one dimension longer than 1: ``N``, ``N × 1`` or ``1 × N``),
  named by their variable, in the file's order; or, when the file holds no vector but exactly
  one numeric matrix, that matrix's columns (``"0"``, ``"1"``, …), samples along its longer
  dimension (MATLAB users store ``samples × channels`` and ``channels × samples`` alike;
  v7.3 files also store matrices transposed);
- **sampling rate** [Hz]: a numeric scalar named ``fs``, ``Fs``, ``sampling_rate``,
  ``sample_rate``, ``samplerate`` or ``sampling_frequency`` (any case), else the step of a
  uniformly increasing vector named ``t``, ``time``, ``time_s``, ``seconds`` or ``timestamp``
  [s] (any case; it is then no channel);
- other scalars (e.g. the ``RPM`` of the Case Western Reserve bearing files) are skipped.

The channel vectors must be equally long.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from gearfault.features.checks import rate_from_times

__all__ = ["MatChannels", "read_mat_channels"]

_FS_NAMES = {"fs", "sampling_rate", "sample_rate", "samplerate", "sampling_frequency"}
_TIME_NAMES = {"t", "time", "time_s", "seconds", "timestamp"}

MatChannels = tuple[tuple[str, ...], NDArray[np.float64], float | None]
"""``(channel names, samples × channels array [unit of the file], sampling rate [Hz] or None)``."""


def _variables(path: Path) -> dict[str, NDArray[Any]]:
    """Every top-level numeric array of the file, by name, in file order."""
    from scipy.io import loadmat
    from scipy.io.matlab import MatReadError, matfile_version

    try:
        if matfile_version(path)[0] == 2:  # v7.3: an HDF5 file behind a MATLAB header
            return _hdf5_variables(path)
        raw = loadmat(path, squeeze_me=False, mat_dtype=False)
    except (MatReadError, ValueError, TypeError, OSError) as exc:
        raise ValueError(f"{path}: not a readable MATLAB file ({exc})") from None
    out: dict[str, NDArray[Any]] = {}
    for name, value in raw.items():
        if name.startswith("__") or not isinstance(value, np.ndarray):
            continue
        if value.dtype.kind in "iuf" and value.size > 0:  # not logical, complex or text
            out[name] = value
    return out


def _hdf5_variables(path: Path) -> dict[str, NDArray[Any]]:
    try:
        import h5py
    except ImportError:
        raise ValueError(
            f"{path}: a MATLAB v7.3 (HDF5) file needs h5py (pip install h5py), or save it "
            "from MATLAB with save(..., '-v7')"
        ) from None
    out: dict[str, NDArray[Any]] = {}
    with h5py.File(path, "r") as fh:
        for name, item in fh.items():
            if name.startswith("#") or not isinstance(item, h5py.Dataset):
                continue  # '#refs#' and groups (structs)
            if item.attrs.get("MATLAB_class", b"double") in (b"char", b"cell", b"logical"):
                continue
            if item.dtype.kind in "iuf" and item.size > 0:
                out[name] = np.asarray(item[()])
    return out


def _vector(value: NDArray[Any]) -> NDArray[Any] | None:
    """The array as 1-D when it has exactly one dimension longer than 1, else None."""
    long = [d for d in value.shape if d > 1]
    return value.reshape(-1) if len(long) == 1 else None


def read_mat_channels(path: str | os.PathLike[str]) -> MatChannels:
    """Read the channels of a MATLAB file (see the module docstring for the rules).

    Parameters
    ----------
    path : path-like
        The ``.mat`` file.

    Returns
    -------
    names : tuple of str
        Channel names.
    data : ndarray, shape (n_samples, n_channels)
        The samples [unit of the file], float64 (not yet checked for finiteness).
    sampling_rate : float or None
        [Hz], when the file states it (an ``fs``-like scalar or a time vector).

    Raises
    ------
    ValueError
        Not a MATLAB file, no numeric channel, channels of different lengths, a mix of
        vectors and matrices, more than one matrix, an ``fs`` that is not a positive number,
        a time vector that is not uniform.
    """
    p = Path(path)
    variables = _variables(p)
    fs: float | None = None
    time_name: str | None = None
    for name, value in variables.items():
        lower = name.lower()
        if lower in _FS_NAMES and value.size == 1:
            fs = float(value.reshape(-1)[0])
            if not (np.isfinite(fs) and fs > 0):
                raise ValueError(f"{p}: {name} = {fs:g} is not a sampling rate; expected > 0 Hz")
    vectors: dict[str, NDArray[Any]] = {}
    matrices: dict[str, NDArray[Any]] = {}
    for name, value in variables.items():
        if value.size == 1:
            continue  # fs, RPM and other scalars
        vec = _vector(value)
        if vec is not None:
            vectors[name] = vec
        elif value.ndim == 2:
            matrices[name] = value
    for name in list(vectors):
        if name.lower() in _TIME_NAMES:
            time_name = name
            break
    if time_name is not None:
        t = vectors.pop(time_name)
        if fs is None:
            fs = rate_from_times(t, f"{p}: time vector {time_name!r}")
    if vectors and matrices:
        raise ValueError(
            f"{p}: give either one matrix (samples × channels) or vectors, one per channel; "
            f"found matrices {sorted(matrices)} among vectors {sorted(vectors)}"
        )
    if len(matrices) > 1:
        raise ValueError(
            f"{p}: more than one matrix ({sorted(matrices)}); save one matrix of samples × "
            "channels, or one vector per channel"
        )
    if matrices:
        ((name, matrix),) = matrices.items()
        if matrix.shape[0] < matrix.shape[1]:
            matrix = matrix.T  # samples along the longer dimension
        names = tuple(str(i) for i in range(matrix.shape[1]))
        return names, np.asarray(matrix, dtype=np.float64), fs
    if not vectors:
        raise ValueError(
            f"{p}: no numeric vector or matrix to read as a channel (variables: "
            f"{sorted(variables) or 'none numeric'})"
        )
    lengths = {k: v.size for k, v in vectors.items()}
    if len(set(lengths.values())) != 1:
        raise ValueError(f"{p}: the channel vectors differ in length: {lengths}")
    data = np.column_stack([np.asarray(v, dtype=np.float64) for v in vectors.values()])
    return tuple(vectors), data, fs
