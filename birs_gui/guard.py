"""A dashboard update that fails says so in plain words; its traceback goes to the log, never the page.

The client posts every state change from Zenoh's threads to the kernel's event loop
(:mod:`birs_gui.client`). An exception there would end in asyncio's handler, which prints it to
the kernel's output: lost in Voila, and the page would silently stop showing what the robot
says. :func:`guarded_post` runs each posted change under a guard that tells the supervisor in the
status line's messages and writes the traceback to the ``birs_gui`` logger, which
:func:`log_to_file` sends to the file ``BIRS_DASHBOARD_LOG`` names (``birs dashboard``'s tests
read it when a browser test fails).
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from pathlib import Path

__all__ = ["LOGGER", "guarded_post", "log_to_file"]

LOGGER = logging.getLogger("birs_gui")
Post = Callable[[Callable[[], None]], None]


def guarded_post(post: Post, report: Callable[[str], None]) -> Post:
    """``post``, each function it runs guarded: an exception is logged and ``report``-ed in a line."""

    def guarded(fn: Callable[[], None]) -> None:
        def run() -> None:
            try:
                fn()
            except Exception as exc:  # the page goes on; the next update may well succeed
                LOGGER.exception("a dashboard update failed")
                try:
                    report(f"the dashboard could not show an update ({type(exc).__name__}); see its log")
                except Exception:
                    LOGGER.exception("reporting the failure failed too")

        post(run)

    return guarded


def log_to_file(path: Path) -> None:
    """Append the ``birs_gui`` logger's records (warnings and worse, tracebacks) to ``path``."""
    if any(
        isinstance(h, logging.FileHandler) and Path(h.baseFilename) == path.resolve() for h in LOGGER.handlers
    ):
        return
    handler = logging.FileHandler(path, encoding="utf-8")
    handler.setFormatter(logging.Formatter("%(asctime)s %(levelname)s %(name)s: %(message)s"))
    LOGGER.addHandler(handler)
    LOGGER.setLevel(logging.INFO)
