"""A terminal progress bar for long library calls that report ``progress(done, total)``.

tqdm is imported when a bar is first drawn: importing it costs 50 ms (its version lookup
imports ``importlib.metadata``), a tenth of what a ``birs plan`` that reads the model from the
cache takes, and that command never reports progress.
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from tqdm import tqdm


@contextmanager
def progress_bar(description: str) -> Iterator[Callable[[int, int], None]]:
    """A ``progress(done, total)`` callback drawing a bar on stderr (only when it is a terminal)."""
    bar: tqdm[None] | None = None

    def update(done: int, total: int) -> None:
        nonlocal bar
        if bar is None:
            from tqdm import tqdm

            bar = tqdm(total=total, desc=description, unit="el", file=sys.stderr, disable=None, leave=False)
        bar.n = done
        bar.refresh()

    try:
        yield update
    finally:
        if bar is not None:
            bar.close()
