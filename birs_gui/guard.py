"""A dashboard update that fails says so in plain words; its traceback goes to the log, never the page.

The client posts every state change from Zenoh's threads to the kernel's event loop
(:mod:`birs_gui.client`). An exception there would end in asyncio's handler, which prints it to
the kernel's output: lost in Voila, and the page would silently stop showing what the robot
says. :func:`guarded_post` runs each posted change under a guard that tells the supervisor in the
status line's messages and writes the traceback to the ``birs_gui`` logger, which
:func:`log_to_file` sends to the file ``BIRS_DASHBOARD_LOG`` names (``birs dashboard``'s tests
read it when a browser test fails). A button's or a box's handler that raises is caught by
ipywidgets, which hands it to IPython's ``showtraceback``: :func:`report_widget_errors` makes
that the same message and log line.
"""

from __future__ import annotations

import logging
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

__all__ = ["LOGGER", "guarded_post", "log_to_file", "report_widget_errors"]

LOGGER = logging.getLogger("birs_gui")
Post = Callable[[Callable[[], None]], None]


def guarded_post(post: Post, report: Callable[[str], None]) -> Post:
    """``post``, each function it runs guarded: an exception is logged and ``report``-ed in a line."""

    def guarded(fn: Callable[[], None]) -> None:
        def run() -> None:
            try:
                fn()
            except Exception as exc:  # the page goes on; the next update may well succeed
                _failed(exc, "show an update", report)

        post(run)

    return guarded


def report_widget_errors(shell: Any, report: Callable[[str], None]) -> None:
    """Route the tracebacks of widget handlers in IPython ``shell`` to the log and ``report``."""

    def showtraceback(*_: Any, **__: Any) -> None:
        exc = sys.exc_info()[1]
        _failed(exc if exc is not None else RuntimeError("unknown"), "do that", report)

    shell.showtraceback = showtraceback


def _failed(exc: BaseException, what: str, report: Callable[[str], None]) -> None:
    LOGGER.error("the dashboard could not %s", what, exc_info=exc)
    try:
        report(f"the dashboard could not {what} ({type(exc).__name__}); see its log")
    except Exception:
        LOGGER.exception("reporting the failure failed too")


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
