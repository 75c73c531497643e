"""Atomic file writing: nothing gearfault writes is ever half-written.

Every writer goes through :func:`atomic_path`: the data goes to a temporary file in the same
directory, is flushed and fsync'ed, then renamed over the destination (``os.replace`` is atomic
on POSIX and Windows).  A crash leaves either the old file or the new one, never a torso.
"""

from __future__ import annotations

import contextlib
import dataclasses
import gzip
import hashlib
import os
import shutil
import tempfile
import zipfile
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

__all__ = [
    "atomic_path",
    "atomic_paths",
    "atomic_write_bytes",
    "atomic_write_text",
    "npz_bytes",
    "reading",
    "sha256_file",
    "write_npz",
]


@dataclasses.dataclass(frozen=True)
class _Pending:
    """A finished temporary file and where it goes (``special``: copied into a device)."""

    tmp: Path
    dest: Path
    special: bool


def _temporary_for(destination: str | os.PathLike[str], suffix: str | None) -> _Pending:
    """A temporary file next to ``destination`` (in the system's temp dir for a device)."""
    dest = Path(destination)
    if dest.is_dir():
        raise IsADirectoryError(f"cannot write {str(dest)!r}: it is a directory")
    special = dest.exists() and not dest.is_file()
    sfx = dest.suffix if suffix is None else suffix
    try:
        if not special:
            dest.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp_name = tempfile.mkstemp(
            prefix=f".{dest.name}.",
            suffix=f".tmp{sfx}",
            dir=tempfile.gettempdir() if special else dest.parent,
        )
    except OSError as exc:  # name the file asked for, not the temporary one
        error = OSError(f"cannot write {str(dest)!r}: {exc.strerror or exc}")
        error.errno = exc.errno
        raise error from exc
    os.close(fd)
    return _Pending(Path(tmp_name), dest, special)


def _finish(pending: _Pending) -> None:
    """Flush the temporary file to disk; a device receives its copy now."""
    with open(pending.tmp, "rb+") as fh:
        fh.flush()
        os.fsync(fh.fileno())
    if pending.special:
        with open(pending.tmp, "rb") as finished, open(pending.dest, "wb") as stream:
            shutil.copyfileobj(finished, stream)
        pending.tmp.unlink()


def _rename(pending: _Pending) -> None:
    if not pending.special:
        os.chmod(pending.tmp, 0o666 & ~_umask())  # mkstemp makes 0600; give the usual mode
        os.replace(pending.tmp, pending.dest)


def _discard(pendings: Sequence[_Pending]) -> None:
    for pending in pendings:
        with contextlib.suppress(FileNotFoundError):
            pending.tmp.unlink()


@contextlib.contextmanager
def atomic_path(destination: str | os.PathLike[str], suffix: str | None = None) -> Iterator[Path]:
    """Yield a temporary path next to ``destination``; rename it over ``destination`` on success.

    The temporary file keeps ``destination``'s suffix (or ``suffix``), so libraries that choose
    a format from the extension (``numpy.savez``, ``matplotlib``) behave.  On an exception the
    temporary file is removed and ``destination`` is untouched.

    A destination that exists and is no regular file (``/dev/null``, a named pipe, a
    terminal) is not renamed over: the finished temporary file, kept in the system's
    temporary directory, is copied into it, so ``--out /dev/null`` discards the output and
    leaves the device a device.
    """
    pending = _temporary_for(destination, suffix)
    try:
        yield pending.tmp
        _finish(pending)
        _rename(pending)
    except BaseException as exc:
        _discard([pending])
        _name_destination(exc, destination)
        raise


@contextlib.contextmanager
def atomic_paths(*destinations: str | os.PathLike[str]) -> Iterator[list[Path]]:
    """Temporary paths for files that belong together (a table and its copy in another format).

    As :func:`atomic_path` for each.  On success every temporary file is first flushed to
    disk (and a device destination receives its copy); only then are the old regular files
    among the destinations removed and the new ones renamed in, so a kill in between leaves
    some of the new files or none, never a new file beside an old one of another run.  An
    exception before that point (in the writer, a full disk, a failing device) leaves every
    regular destination as it was.
    """
    pendings: list[_Pending] = []
    try:
        for destination in destinations:
            pendings.append(_temporary_for(destination, None))
        yield [p.tmp for p in pendings]
        for pending in pendings:
            _finish(pending)
        for pending in pendings:
            if not pending.special and pending.dest.is_file():
                pending.dest.unlink()
        for pending in pendings:
            _rename(pending)
    except BaseException as exc:
        _discard(pendings)
        _name_destination(exc, ", ".join(str(d) for d in destinations))
        raise


def _name_destination(exc: BaseException, destination: str | os.PathLike[str]) -> None:
    """Let an ``OSError`` that names no file (a full disk, a failing device) name the output
    being written, so that "[Errno 28] No space left on device" says where."""
    if isinstance(exc, OSError) and exc.filename is None:
        exc.filename = str(destination)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def atomic_write_bytes(destination: str | os.PathLike[str], data: bytes) -> None:
    """Write ``data`` to ``destination`` atomically."""
    with atomic_path(destination) as tmp:
        tmp.write_bytes(data)


def atomic_write_text(destination: str | os.PathLike[str], text: str) -> None:
    """Write UTF-8 ``text`` to ``destination`` atomically."""
    atomic_write_bytes(destination, text.encode("utf-8"))


def sha256_file(path: str | os.PathLike[str], chunk: int = 1 << 20) -> str:
    """Hex SHA-256 digest of a file's bytes."""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        while block := fh.read(chunk):
            h.update(block)
    return h.hexdigest()


@contextlib.contextmanager
def reading(path: str | os.PathLike[str], what: str) -> Iterator[None]:
    """Turn a reader's low-level failure on a damaged file into a ``ValueError`` naming the file.

    A truncated gzip or zip (``.csv.gz``, ``.npz``), an empty ``.npy``, a text file given as a
    binary one or a file that is not UTF-8 make NumPy, gzip and zipfile raise ``EOFError``,
    ``zipfile.BadZipFile``, ``UnicodeDecodeError`` or a ``ValueError`` about pickled data, none
    of which says which file.  ``what`` names the expected content ("a recording", "a response
    file").
    """
    try:
        yield
    except (EOFError, gzip.BadGzipFile, zipfile.BadZipFile, UnicodeDecodeError) as exc:
        reason = " ".join(str(exc).split()) or type(exc).__name__
        message = f"{path}: not readable as {what} (truncated or damaged: {reason})"
        raise ValueError(message) from exc
    except ValueError as exc:
        if "pickled" not in str(exc):
            raise
        raise ValueError(
            f"{path}: not readable as {what} (not a NumPy array file, or it holds Python objects, "
            "which are never loaded)"
        ) from exc


def npz_bytes(arrays: Mapping[str, Any], *, compress: bool = True) -> bytes:
    """An ``.npz`` of plain arrays with fixed member metadata: equal arrays, equal bytes.

    ``numpy.savez`` stamps each member with the current time, so two saves of the same arrays
    differ; here every member gets the same timestamp and mode, in sorted order.  Members are
    deflated (``compress``) or stored.  Readable by ``numpy.load`` with ``allow_pickle=False``;
    an object array (which would need a pickle) is refused.
    """
    import io

    buf = io.BytesIO()
    _write_npz_members(buf, arrays, compress)
    return buf.getvalue()


def write_npz(
    destination: str | os.PathLike[str], arrays: Mapping[str, Any], *, compress: bool = True
) -> None:
    """Write the bytes :func:`npz_bytes` gives to ``destination`` atomically, member by member
    (the archive is not held in memory)."""
    with atomic_path(destination) as tmp, open(tmp, "wb") as fh:
        _write_npz_members(fh, arrays, compress)


def _write_npz_members(fileobj: Any, arrays: Mapping[str, Any], compress: bool) -> None:
    import io

    import numpy as np

    with zipfile.ZipFile(fileobj, "w") as zf:
        for key in sorted(arrays):
            arr = np.asarray(arrays[key])  # (ascontiguousarray would make a 0-d array 1-d)
            if not arr.flags.c_contiguous:
                arr = np.ascontiguousarray(arr)
            if arr.dtype == object:
                raise ValueError(f"array {key!r} has dtype object; only plain dtypes are stored")
            info = zipfile.ZipInfo(f"{key}.npy", date_time=(1980, 1, 1, 0, 0, 0))
            info.external_attr = 0o644 << 16
            if compress:
                info.compress_type = zipfile.ZIP_DEFLATED
                with zf.open(info, "w", force_zip64=True) as fh:
                    np.lib.format.write_array(fh, arr, allow_pickle=False)
            else:
                member = io.BytesIO()
                np.lib.format.write_array(member, arr, allow_pickle=False)
                zf.writestr(info, member.getvalue())
