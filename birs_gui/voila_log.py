"""What the dashboard's Voila server prints to the supervisor's terminal: two lines are left out.

``birs dashboard`` and ``birs demo`` put ``birs_gui/jupyter_config`` on ``JUPYTER_CONFIG_PATH``;
its ``voila.json`` hangs :class:`QuietVoila` on Voila's logger and on Tornado's. It drops:

- Voila's ``Voilà is running at: URL``. Voila says it as soon as it listens, before the robot is
  up; BIRS prints ``BIRS dashboard: URL`` once the page answers and the robot listens, and that
  is the one line to open.
- Tornado's ``The websocket_ping_timeout (90000) cannot be longer than the
  websocket_ping_interval (30000)``, said at a page's first connection. jupyter_server's
  ``WebSocketMixin`` keeps the kernel websockets alive itself (a ping every 30 s, closed after
  90 s without an answer) and hands those numbers, in milliseconds, to Tornado (6.5 and later),
  which reads seconds and would ping every 8 hours. No setting silences it and keeps the
  keep-alive: both read the same two numbers, and a timeout no longer than the interval makes
  jupyter_server close a page whose answer to a ping comes a millisecond late. Without the
  keep-alive, a page gone without closing (a laptop shut) would hold its kernel.

Every other line, every warning and error among them, goes through. (The third line that was
not for the supervisor, "Notebook dashboard.ipynb is not trusted", is answered at its cause:
``birs_core.cli.dashboard`` signs the notebook.) This module runs in the Voila server.
"""

from __future__ import annotations

import logging

__all__ = ["QuietVoila"]

_LEFT_OUT: dict[str, tuple[str, ...]] = {  # logger name -> beginnings of the messages left out
    "Voila": ("Voilà is running at:",),
    "tornado.general": ("The websocket_ping_timeout (",),
}


class QuietVoila(logging.Filter):
    """Drops the records of :data:`_LEFT_OUT`; lets every other one through.

    >>> quiet = QuietVoila()
    >>> def record(name: str, message: str) -> logging.LogRecord:
    ...     return logging.LogRecord(name, logging.INFO, "", 0, message, None, None)
    >>> quiet.filter(record("Voila", "Voilà is running at:\\nhttp://127.0.0.1:8866/"))
    False
    >>> quiet.filter(record("Voila", "Kernel started: 1d88"))
    True
    >>> quiet.filter(record("tornado.general", "Voilà is running at: the same words, another logger"))
    True
    """

    def filter(self, record: logging.LogRecord) -> bool:
        """Whether ``record`` is printed."""
        return not record.getMessage().startswith(_LEFT_OUT.get(record.name, ()))
