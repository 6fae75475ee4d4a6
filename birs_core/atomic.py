"""Write a file all at once or not at all.

Site-status files, weights files, XML databases, written-back IFC files, maps and the sample building are
replaced atomically: a crash or a full disk mid-write leaves the old file, never half a new one.

A process killed mid-write (``kill -9``, a power cut) leaves its temporary file behind.
:func:`remove_stale_temporaries` removes those of one target when its owner starts again: only
files named as :func:`atomic_output` names them, owned by this user, and only when no writer holds
them. A writer keeps an exclusive ``flock`` on its temporary file until the rename, and the kernel
drops the lock of a dead process, so a file that can be locked is an orphan.
"""

from __future__ import annotations

import contextlib
import os
import re
import secrets
import stat
import sys
from collections.abc import Iterator
from pathlib import Path

if sys.platform != "win32":
    import fcntl

TOKEN_HEX = 16  # hex digits of the random part of a temporary file's name


def temporary_name(path: Path, token: str) -> str:
    """The name of a temporary file for ``path``: hidden, random, with ``path``'s suffix.

    >>> temporary_name(Path("/site/tour.site.json"), "0123456789abcdef")
    '.tour.site.json.0123456789abcdef.tmp.json'
    """
    return f".{path.name}.{token}.tmp{path.suffix}"


def _lock(fd: int, blocking: bool) -> bool:
    """Take an exclusive lock on ``fd``; False when another process holds it (non-blocking)."""
    if sys.platform == "win32":
        return True
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | (0 if blocking else fcntl.LOCK_NB))
    except BlockingIOError:
        return False
    return True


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
        tmp = directory / temporary_name(path, secrets.token_hex(TOKEN_HEX // 2))
        try:
            # O_EXCL: never reuse a stranger's file; mode 0o666 lets the umask decide, like open().
            held = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
            break
        except FileExistsError:
            continue
    else:
        raise FileExistsError(f"cannot create a temporary file beside {path}")
    try:
        _lock(held, blocking=True)  # held until the rename: tells remove_stale_temporaries "in use"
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
    finally:
        os.close(held)
    _fsync_directory(directory)


def write_atomically(path: Path, data: bytes) -> None:
    """Replace the file at ``path`` with ``data``: all of it or, on any failure, none of it."""
    with atomic_output(path) as tmp, tmp.open("wb") as out:
        out.write(data)
        out.flush()  # atomic_output fsyncs the file before the rename


def remove_stale_temporaries(path: Path) -> list[Path]:
    """Remove the temporary files a killed writer of ``path`` left beside it; returns those removed.

    Only regular files named by :func:`temporary_name` for ``path``, owned by this user and locked
    by no writer are removed; anything else in the folder is left alone, and so is every file
    where locks do not exist (Windows). A folder that cannot be listed removes nothing.
    """
    if sys.platform == "win32":
        return []
    pattern = re.compile(
        re.escape(f".{path.name}.") + f"[0-9a-f]{{{TOKEN_HEX}}}" + re.escape(f".tmp{path.suffix}")
    )
    removed = []
    try:
        names = [name for name in os.listdir(path.parent or ".") if pattern.fullmatch(name)]
    except OSError:
        return []
    for name in names:
        candidate = path.parent / name
        try:
            fd = os.open(candidate, os.O_RDONLY | os.O_NOFOLLOW | os.O_NONBLOCK)
        except OSError:
            continue  # gone, a symbolic link, or not ours to read
        try:
            info = os.fstat(fd)
            if not stat.S_ISREG(info.st_mode) or info.st_uid != os.geteuid() or not _lock(fd, blocking=False):
                continue
            with contextlib.suppress(FileNotFoundError):
                candidate.unlink()
                removed.append(candidate)
        finally:
            os.close(fd)
    return removed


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
