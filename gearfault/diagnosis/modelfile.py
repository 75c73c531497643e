"""Model files: parameters and arrays only (JSON + ``.npz``), with a model card and checksums.

A model ``NAME`` is two files side by side:

``NAME.json``
    ``format``, ``format_version``, ``package_version``, the estimator class, its
    hyper-parameters (``get_params``), the fitted scalars, the input description (which
    section / coordinates, or which window features and how to compute them), the **model
    card** (training-data checksum and size, hyper-parameters, fitted radii and rule,
    held-out scores, notes), the name and SHA-256 of the array file, and ``content_sha256`` —
    the SHA-256 of the canonical JSON of everything else.
``NAME.npz``
    The fitted arrays (reference-mode scalers, DBSCAN core samples, HDBSCAN reference points),
    plain float64 arrays, read back with ``allow_pickle=False``.

Loading refuses, with a message saying why: a file of another format or a newer/older
incompatible format version; a package version of another release series (same major and, for
0.x releases, the same minor version are required: the fitted quantities' meaning may change
between series); a JSON whose content hash does not match (edited or damaged); an array file
whose hash does not match the one recorded, or whose members are not the expected ones.  Both
files are written atomically (:func:`gearfault.fileio.atomic_path`): the arrays first, then the
JSON that names their hash, so a crash never leaves a JSON pointing at missing arrays.
"""

from __future__ import annotations

import hashlib
import io
import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from gearfault.diagnosis.estimators import DBSCANDiagnoser, HDBSCANDiagnoser
from gearfault.fileio import atomic_path

__all__ = [
    "FORMAT",
    "FORMAT_VERSION",
    "ModelFile",
    "ModelFileError",
    "array_digest",
    "check_section_input",
    "load_model",
    "model_paths",
    "read_document",
    "save_model",
    "versions_compatible",
]

FORMAT = "gearfault-diagnosis-model"
FORMAT_VERSION = 1
ESTIMATORS: dict[str, type] = {
    "DBSCANDiagnoser": DBSCANDiagnoser,
    "HDBSCANDiagnoser": HDBSCANDiagnoser,
}
_TUPLE_PARAMS = ("eps_factors",)
_LEGACY_PARAMS: dict[str, Any] = {
    "crack_arc": False,
    "relaxation_centre": False,
    "revolution_profile": False,
    "subperiod_significance": 1e-3,
    "torus_map": False,
}
"""Estimator options added after format version 1 was fixed, with the value that reproduces
what a file written without them did."""


class ModelFileError(ValueError):
    """A model file that cannot be used (tampered, damaged, incompatible); the message says why."""


class ModelFile:
    """A loaded model: the estimator, its input description and its card.

    Attributes
    ----------
    estimator : DBSCANDiagnoser or HDBSCANDiagnoser
        Fitted.
    input : dict
        How inputs are made (``kind`` "section" with ``section`` and ``coordinates``, or
        ``kind`` "features" with ``feature_columns`` and the window options).
    card : dict
        The model card.
    path : pathlib.Path
        The JSON file.
    """

    def __init__(
        self, estimator: Any, input_spec: dict[str, Any], card: dict[str, Any], path: Path
    ) -> None:
        self.estimator = estimator
        self.input = input_spec
        self.card = card
        self.path = path

    def check_sections(
        self, coordinates: Sequence[str], strobes_per_revolution: int, source: str
    ) -> None:
        """Refuse sections the model was not trained on (see :func:`check_section_input`)."""
        check_section_input(
            self.input,
            coordinates,
            strobes_per_revolution,
            source,
            f"model {self.path.name} was trained on",
        )


def check_section_input(
    input_spec: dict[str, Any],
    coordinates: Sequence[str],
    strobes_per_revolution: int,
    source: str,
    trained: str = "the model was trained on",
) -> None:
    """``ValueError`` unless sections of ``source`` are of the kind ``input_spec`` describes.

    A section model judges points in the phase plane of the coordinates it was trained on,
    grouped by its strobes per pinion revolution (z₁ for mesh sections): sections of other
    coordinates, or of a pinion with another tooth count, would be judged as if they were
    those, and the verdicts would mean nothing.

    Parameters
    ----------
    input_spec : dict
        The model's input description (``kind`` "section"; ``coordinates`` and
        ``strobes_per_revolution`` are compared when present: files written before they were
        recorded are not refused).
    coordinates : sequence of str
        The two state names of the sections to judge (e.g. ``("y1", "v_y1")``).
    strobes_per_revolution : int
        Their strobes per pinion revolution (z₁ for mesh sections, 1 for revolution ones).
    source : str
        Where they come from (named in the message).
    trained : str
        What the sections are compared with, as the message says it ("model M was trained
        on", "--data D has").
    """
    want = input_spec.get("coordinates")
    if want is not None and [str(c) for c in want] != [str(c) for c in coordinates]:
        raise ValueError(
            f"{source}: sections of coordinates ({', '.join(map(str, coordinates))}); {trained} "
            f"({', '.join(map(str, want))})"
        )
    teeth = input_spec.get("strobes_per_revolution")
    if teeth is not None and int(teeth) != int(strobes_per_revolution):
        raise ValueError(
            f"{source}: {int(strobes_per_revolution)} strobes per pinion revolution (its pinion's "
            f"tooth count for mesh sections); {trained} {int(teeth)}"
        )


def model_paths(path: str | Path) -> tuple[Path, Path]:
    """``(NAME.json, NAME.npz)`` for ``NAME``, ``NAME.json`` or ``NAME.npz``."""
    p = Path(path)
    if p.suffix.lower() in (".json", ".npz"):
        legacy = p.with_name(p.name + ".json")  # ``--out m.JSON`` wrote m.JSON.json before
        if p.suffix not in (".json", ".npz") and legacy.is_file():
            return legacy, p.with_name(p.name + ".npz")
        p = p.with_suffix("")
    return p.with_name(p.name + ".json"), p.with_name(p.name + ".npz")


def _plain(value: Any) -> Any:
    """JSON-able copy: tuples → lists, numpy scalars → Python, non-finite floats → strings."""
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return "nan" if math.isnan(value) else ("inf" if value > 0 else "-inf")
    return value


def _unplain(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _unplain(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_unplain(v) for v in value]
    if value in ("nan", "inf", "-inf"):
        return float(value)
    return value


def _canonical(document: dict[str, Any]) -> bytes:
    return json.dumps(document, sort_keys=True, separators=(",", ":"), ensure_ascii=True).encode()


def array_digest(data: bytes) -> str:
    """Hex SHA-256 of the array file's bytes."""
    return hashlib.sha256(data).hexdigest()


def versions_compatible(model_version: str, package_version: str) -> bool:
    """Same major version and, for 0.x releases, the same minor version."""

    def parts(v: str) -> tuple[int, int]:
        fields = v.split(".")
        try:
            return int(fields[0]), int(fields[1]) if len(fields) > 1 else 0
        except ValueError:
            return -1, -1

    a, b = parts(model_version), parts(package_version)
    if a[0] < 0 or b[0] < 0 or a[0] != b[0]:
        return False
    return a[0] != 0 or a[1] == b[1]


def _npz_bytes(arrays: dict[str, NDArray[np.float64]]) -> bytes:
    """The model's arrays as an ``.npz`` of stored float64 members (equal arrays, equal bytes:
    the model document records their checksum)."""
    from gearfault.fileio import npz_bytes

    return npz_bytes(
        {k: np.asarray(v, dtype=np.float64) for k, v in arrays.items()}, compress=False
    )


def save_model(
    path: str | Path,
    estimator: Any,
    *,
    input_spec: dict[str, Any],
    card: dict[str, Any],
) -> tuple[Path, Path]:
    """Write a fitted estimator as ``NAME.json`` + ``NAME.npz`` (atomically).

    Parameters
    ----------
    path : str or Path
        ``NAME`` (a ``.json``/``.npz`` suffix is stripped).
    estimator : DBSCANDiagnoser or HDBSCANDiagnoser
        Fitted.
    input_spec : dict
        Input description (JSON-able).
    card : dict
        Model card (JSON-able): training-data checksum, held-out scores, notes …

    Returns
    -------
    (Path, Path)
        The two files written.
    """
    from gearfault import __version__

    name = type(estimator).__name__
    if name not in ESTIMATORS:
        raise ValueError(f"estimator {name!r} cannot be saved; allowed {tuple(ESTIMATORS)}")
    scalars, arrays = estimator.fitted_state()
    json_path, npz_path = model_paths(path)
    data = _npz_bytes(arrays)
    document: dict[str, Any] = {
        "format": FORMAT,
        "format_version": FORMAT_VERSION,
        "package_version": __version__,
        "estimator": name,
        "params": _plain(estimator.get_params()),
        "fitted": _plain(scalars),
        "input": _plain(input_spec),
        "card": _plain(card),
        "arrays_file": npz_path.name,
        "arrays_sha256": array_digest(data),
        "arrays_members": sorted(arrays),
    }
    document["content_sha256"] = hashlib.sha256(_canonical(document)).hexdigest()
    with atomic_path(npz_path) as tmp:
        tmp.write_bytes(data)
    with atomic_path(json_path) as tmp:
        tmp.write_text(json.dumps(document, indent=2, sort_keys=True) + "\n", encoding="utf-8")
    return json_path, npz_path


def _refuse(path: Path, why: str) -> ModelFileError:
    return ModelFileError(f"model {path}: {why}")


def read_document(path: str | Path) -> tuple[dict[str, Any], Path]:
    """The verified JSON document of a model (format, version, content hash checked)."""
    from gearfault import __version__

    json_path, _ = model_paths(path)
    try:
        text = json_path.read_text(encoding="utf-8")
    except OSError as exc:
        raise _refuse(json_path, f"cannot be read ({exc.strerror or exc})") from exc
    except UnicodeDecodeError as exc:
        raise _refuse(json_path, "is not UTF-8 text: not a model file, or damaged") from exc
    try:
        document = json.loads(text)
    except json.JSONDecodeError as exc:
        raise _refuse(json_path, f"is not valid JSON (line {exc.lineno}): damaged?") from exc
    if not isinstance(document, dict) or document.get("format") != FORMAT:
        raise _refuse(json_path, f"is not a gearfault diagnosis model (format {FORMAT!r} expected)")
    version = document.get("format_version")
    if version != FORMAT_VERSION:
        raise _refuse(
            json_path,
            f"has model format version {version!r}; this gearfault reads version "
            f"{FORMAT_VERSION} (retrain the model with this version)",
        )
    recorded = document.get("content_sha256")
    body = {k: v for k, v in document.items() if k != "content_sha256"}
    actual = hashlib.sha256(_canonical(body)).hexdigest()
    if recorded != actual:
        raise _refuse(
            json_path,
            f"content hash mismatch (recorded {str(recorded)[:12]}…, actual {actual[:12]}…): "
            "the file was edited or damaged; refusing to use it",
        )
    for key, kind in _DOCUMENT_FIELDS.items():  # a consistent hash over a malformed body
        if not isinstance(document.get(key), kind):
            raise _refuse(
                json_path, f"field {key!r} is missing or not a {kind.__name__}: not a model file"
            )
    made_with = str(document.get("package_version"))
    if not versions_compatible(made_with, __version__):
        raise _refuse(
            json_path,
            f"was written by gearfault {made_with}, incompatible with this gearfault "
            f"{__version__} (same major and, for 0.x, minor version required); retrain it",
        )
    return document, json_path


_DOCUMENT_FIELDS: dict[str, type] = {
    "estimator": str,
    "params": dict,
    "fitted": dict,
    "input": dict,
    "card": dict,
    "arrays_file": str,
    "arrays_sha256": str,
    "arrays_members": list,
}
"""The fields every model document holds, with their JSON types."""


def load_model(path: str | Path) -> ModelFile:
    """Load and verify a model written by :func:`save_model`.

    Raises
    ------
    ModelFileError
        Naming the reason (see the module docstring).
    """
    document, json_path = read_document(path)
    npz_path = json_path.with_name(str(document["arrays_file"]))
    if npz_path.parent != json_path.parent or "/" in str(document["arrays_file"]):
        raise _refuse(json_path, "names an array file outside its own directory")
    try:
        data = npz_path.read_bytes()
    except OSError as exc:
        reason = "missing" if not npz_path.exists() else f"unreadable ({exc.strerror or exc})"
        raise _refuse(
            json_path,
            f"array file {npz_path} is {reason} (the model document names its array file; "
            "a renamed model needs both files renamed back, or saved again)",
        ) from exc
    if array_digest(data) != document["arrays_sha256"]:
        raise _refuse(
            json_path,
            f"array file {npz_path.name} does not match its recorded SHA-256: tampered or "
            "damaged; refusing to use it",
        )
    try:
        with np.load(io.BytesIO(data), allow_pickle=False) as npz:
            arrays = {k: np.asarray(npz[k]) for k in npz.files}
    except (ValueError, OSError) as exc:
        raise _refuse(json_path, f"array file {npz_path.name} is unreadable ({exc})") from exc
    if sorted(arrays) != sorted(document["arrays_members"]):
        raise _refuse(json_path, f"array file members {sorted(arrays)} are not the recorded ones")
    name = document["estimator"]
    if name not in ESTIMATORS:
        raise _refuse(json_path, f"unknown estimator {name!r}")
    params = _unplain(document["params"])
    # files written before an option existed behave as they did when they were written
    for key, before in _LEGACY_PARAMS.items():
        params.setdefault(key, before)
    for key in _TUPLE_PARAMS:
        if isinstance(params.get(key), list):
            params[key] = tuple(params[key])
    try:
        estimator = ESTIMATORS[name](**params)
        estimator.restore_state(_unplain(document["fitted"]), arrays)
    except (TypeError, KeyError, AttributeError, ValueError) as exc:
        raise _refuse(json_path, f"parameters do not fit {name} ({exc})") from exc
    return ModelFile(estimator, _unplain(document["input"]), _unplain(document["card"]), json_path)
