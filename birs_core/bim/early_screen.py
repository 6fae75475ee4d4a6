"""Screen an IFC file's text in a thread while ifcopenshell parses the same file.

The type check's screen (:mod:`birs_core.bim.spf_screen`) needs the parsed file only to confirm
that the statements it read are the instances ifcopenshell parsed; everything else (tokenising
the DATA section, nesting depth, attribute indices, value kinds, the schema's rules) comes from
the bytes. ``ifcopenshell.open`` releases the GIL while it parses, so the two run on two cores
at once: on a 4 MB Revit export (Office_A) the parse takes 84 ms, the screen 112 ms, both
together 98 ms when a core is free.

:class:`EarlyScreen` starts the thread; :meth:`EarlyScreen.suspects` joins it once the file is
parsed and gives exactly what :func:`~birs_core.bim.spf_screen.suspects` gives on the parsed
file: the same ids, ``None`` in the same cases, and the same exception, re-raised, when the
screen raised one. :meth:`EarlyScreen.close` stops and joins the thread when the parse failed,
so no thread outlives :func:`~birs_core.bim.spf.open_spf`.
"""

from __future__ import annotations

import functools
import threading
from pathlib import Path

import ifcopenshell

from birs_core.bim.spf_screen import TextVerdict, confirmed, parsed_ids, screen_text, suspects

__all__ = ["MIN_BYTES", "THREAD_NAME", "EarlyScreen"]

THREAD_NAME = "birs-spf-screen"
MIN_BYTES = 64 * 1024
"""A smaller file is screened after its parse: both take a few milliseconds, and starting a
thread costs ~1 ms (several on a loaded machine), more than the overlap saves. (smallhouse's
110 kB, a 4 ms parse and a 5 ms screen, opens ~0.5 ms sooner beside it: docs/big-models.md.)"""


class EarlyScreen:
    """The screen of the file at ``path``, judged against ``schema`` in a thread of its own.

    ``schema`` is the one the header declares; if ifcopenshell parses the file as another, the
    text is screened again against that one after the parse.
    """

    def __init__(self, path: Path, schema: str) -> None:
        self.schema = schema
        self._path = path
        self._stop = threading.Event()
        self._go = threading.Event()  # set when the parse starts: until then the thread holds no GIL
        self._data: bytes | None = None  # None: unreadable now (then every value is checked)
        self._verdict: TextVerdict | None = None
        self._error: BaseException | None = None
        self._thread = threading.Thread(target=self._run, name=THREAD_NAME, daemon=True)
        self._thread.start()

    @classmethod
    def start(cls, path: Path, declared: str | None, size: int) -> EarlyScreen | None:
        """A started screen of ``path`` (``size`` bytes) for the ``declared`` schema.

        ``None`` (screen after the parse) if ifcopenshell lacks the schema or the file is under
        :data:`MIN_BYTES`. The schema is looked up here, in the calling thread, before any parse:
        the thread then only reads what is already built.
        """
        schema = _schemas().get((declared or "").upper())
        if schema is None or size < MIN_BYTES:
            return None
        ifcopenshell.ifcopenshell_wrapper.schema_by_name(schema)  # built now if it was not yet
        return cls(path, schema)

    def _run(self) -> None:
        try:
            try:
                self._data = self._path.read_bytes()
            except OSError:  # as when read after the parse: no screen, every value is checked
                return
            self._go.wait()
            self._verdict = screen_text(self._data, self.schema, self._stop)
        except BaseException as exc:  # re-raised where the screen's result is asked for
            self._error = exc

    def go(self) -> None:
        """Let the screen run: the parse starts now.

        Were it to run from its start, the thread would hold the GIL while the caller, back from
        ``Thread.start``, waits for it (~5 ms, Python's switch interval) to reach the parse.
        """
        self._go.set()

    def suspects(self, ifc: ifcopenshell.file) -> list[int] | None:
        """What ``spf_screen.suspects(ifc, the file's bytes)`` returns, or raises, for the parsed ``ifc``."""
        self._go.set()
        parsed = parsed_ids(ifc)  # while the screen may still run
        self._thread.join()
        schema = str(ifc.schema_identifier)
        if self._data is not None and schema != self.schema:
            return suspects(ifc, self._data)  # parsed as another schema: screen again for that one
        if self._error is not None:
            raise self._error
        return confirmed(self._verdict, schema, parsed)

    def close(self) -> None:
        """Stop the screen at its next stage and wait for the thread to end."""
        self._stop.set()
        self._go.set()
        self._thread.join()


@functools.cache
def _schemas() -> dict[str, str]:
    """The schemas ifcopenshell parses (not the header's own), by upper-case name."""
    names = ifcopenshell.ifcopenshell_wrapper.schema_names()
    return {name.upper(): name for name in names if name.upper() != "HEADER_SECTION_SCHEMA"}
