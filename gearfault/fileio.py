"""Atomic file writing: nothing gearfault writes is ever half-written.

Every writer goes through :func:`atomic_path`: the data goes to a temporary file in the same
directory, is flushed and fsync'ed, then renamed over the destination (``os.replace`` is atomic
on POSIX and Windows).  A crash leaves either the old file or the new one, never a torso.
"""

from __future__ import annotations

import contextlib
import gzip
import hashlib
import os
import shutil
import tempfile
import zipfile
from collections.abc import Iterator
from pathlib import Path

__all__ = [
    "atomic_path",
    "atomic_paths",
    "atomic_write_bytes",
    "atomic_write_text",
    "reading",
    "sha256_file",
]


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
    tmp = Path(tmp_name)
    try:
        yield tmp
        with open(tmp, "rb+") as fh:
            fh.flush()
            os.fsync(fh.fileno())
        if special:
            with open(tmp, "rb") as finished, open(dest, "wb") as stream:
                shutil.copyfileobj(finished, stream)
            tmp.unlink()
        else:
            os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; give the usual file mode
            os.replace(tmp, dest)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()
        raise


@contextlib.contextmanager
def atomic_paths(*destinations: str | os.PathLike[str]) -> Iterator[list[Path]]:
    """Temporary paths for files that belong together (a table and its copy in another format).

    As :func:`atomic_path` for each; on success the old regular files among the destinations
    are removed first and the new ones renamed after, so a kill in between leaves some of the
    new files or none, never a new file beside an old one of another run.  On an exception
    every destination is untouched.
    """
    with contextlib.ExitStack() as stack:
        temps = [stack.enter_context(atomic_path(d)) for d in destinations]
        yield temps
        for dest in map(Path, destinations):
            if dest.is_file():
                dest.unlink()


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
