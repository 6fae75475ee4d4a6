"""Write a file all at once or not at all.

Site-status files, XML databases, written-back IFC files, maps and the sample building are
replaced atomically: a crash or a full disk mid-write leaves the old file, never half a new one.
"""

from __future__ import annotations

import contextlib
import os
import secrets
from collections.abc import Iterator
from pathlib import Path


@contextlib.contextmanager
def atomic_output(path: Path) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; on success it replaces ``path`` atomically.

    The temporary file sits in the same directory (so ``os.replace`` is a rename, atomic on
    POSIX and Windows) and keeps the suffix of ``path`` (ifcopenshell picks the format from
    it). After the body has written it, the file is fsynced, renamed over ``path``, and the
    directory fsynced so the rename itself survives a power cut. If the body or any step
    raises, the temporary file is removed and ``path`` is untouched.
    """
    directory = path.parent
    for _ in range(100):  # a clash of 64 random bits is a bug elsewhere, not bad luck
        tmp = directory / f".{path.name}.{secrets.token_hex(8)}.tmp{path.suffix}"
        try:
            # O_EXCL: never reuse a stranger's file; mode 0o666 lets the umask decide, like open().
            os.close(os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666))
            break
        except FileExistsError:
            continue
    else:
        raise FileExistsError(f"cannot create a temporary file beside {path}")
    try:
        yield tmp
        with tmp.open("rb+") as written:
            os.fsync(written.fileno())
        with contextlib.suppress(FileNotFoundError):
            os.chmod(tmp, path.stat().st_mode & 0o7777)  # keep the old file's permissions
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()
        raise
    _fsync_directory(directory)


def write_atomically(path: Path, data: bytes) -> None:
    """Replace the file at ``path`` with ``data``: all of it or, on any failure, none of it."""
    with atomic_output(path) as tmp, tmp.open("wb") as out:
        out.write(data)
        out.flush()  # atomic_output fsyncs the file before the rename


def _fsync_directory(directory: Path) -> None:
    """Make a rename in ``directory`` durable; a no-op where directories cannot be opened."""
    try:
        fd = os.open(directory, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)
