"""A crash in compiled code leaves a record, and the next ``birs`` command says so in one line.

A segmentation fault inside ifcopenshell, GEOS or a numba kernel cannot be caught: the process
dies and the shell prints "Segmentation fault". Issue 22 saw one once in 12 cold reads of a real
export, never reproduced here (``docs/big-models.md``). So that the next one is not lost, every
``birs`` process arms Python's :mod:`faulthandler` on ``crash.log`` in the cache folder: at a fatal
signal it writes each thread's Python stack there (which BIRS line called into which library),
never on the screen, where no traceback is ever shown. The next command finds a non-empty
``crash.log``, moves it aside as ``crash-<time>.log`` and says where it is, in one line.
"""

from __future__ import annotations

import datetime as dt
import faulthandler
from pathlib import Path
from typing import IO

from birs_core.cache_folder import cache_folder

__all__ = ["CRASH_FILE", "arm"]

CRASH_FILE = "crash.log"

_armed: list[IO[str]] = []  # the open record: faulthandler writes to its descriptor, so it stays open


def arm(folder: Path | None = None) -> str | None:
    """Record this process's fatal crashes in ``folder/crash.log`` (default: the cache folder).

    Returns the line telling of a crash an earlier command recorded (its record moved aside), or
    None. A folder that cannot be written leaves crashes unrecorded, silently: recording them must
    never keep a command from running. A faulthandler already on (``PYTHONFAULTHANDLER``, ``-X
    faulthandler``: a developer asking for the stacks on the screen) is left as it is.
    """
    folder = cache_folder() if folder is None else folder
    record = folder / CRASH_FILE
    said = None
    try:
        folder.mkdir(parents=True, exist_ok=True)
        if record.is_file() and record.stat().st_size > 0:
            when = dt.datetime.fromtimestamp(record.stat().st_mtime)
            kept = record.with_name(f"crash-{when:%Y%m%d-%H%M%S}.log")
            record.replace(kept)
            said = (
                f"an earlier birs command crashed in compiled code at {when:%Y-%m-%d %H:%M:%S}; "
                f"what it was doing is in {kept} (please attach it to a bug report)"
            )
        if faulthandler.is_enabled():
            return said
        out = record.open("a", encoding="utf-8")
    except OSError:
        return said
    faulthandler.enable(file=out, all_threads=True)
    _armed[:] = [out]
    return said
