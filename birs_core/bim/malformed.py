"""Turn a failure inside ifcopenshell, while BIRS reads a parsed model, into one clear error.

A model can pass the parser and the type checks of :mod:`birs_core.bim.spf` and still break a
rule of its schema that ifcopenshell's helpers assume without checking: a two-dimensional point
as the origin of a 3D placement makes ``ifcopenshell.util.placement`` fail with a numpy
broadcasting ``ValueError``. Such an exception says the file is malformed, so
:func:`ifcopenshell_failures` re-raises it as :class:`~birs_core.bim.errors.IfcImportError`. An
exception raised in BIRS's own code, with no ifcopenshell frame after BIRS's last one, is a bug in
BIRS and keeps its traceback.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator
from pathlib import Path
from types import TracebackType

import ifcopenshell

from birs_core.bim.errors import IfcImportError
from birs_core.excerpt import shorten

__all__ = ["ifcopenshell_failures", "raised_in_ifcopenshell"]

_IFCOPENSHELL = os.path.dirname(os.path.abspath(ifcopenshell.__file__)) + os.sep
_BIRS = os.path.dirname(os.path.dirname(os.path.abspath(__file__))) + os.sep


@contextlib.contextmanager
def ifcopenshell_failures(where: Path | str) -> Iterator[None]:
    """Re-raise what ifcopenshell raises in the body as :class:`IfcImportError` naming ``where``."""
    try:
        yield
    except (
        ArithmeticError,
        AttributeError,
        IndexError,
        KeyError,
        TypeError,
        ValueError,
        RuntimeError,
    ) as exc:
        if not raised_in_ifcopenshell(exc.__traceback__):
            raise
        raise IfcImportError(
            f"{where}: the model breaks a rule of its schema that ifcopenshell relies on "
            f"({type(exc).__name__}: {shorten(str(exc))})"
        ) from exc


def raised_in_ifcopenshell(trace: TracebackType | None) -> bool:
    """Whether a frame of ifcopenshell follows the last frame of BIRS in ``trace``."""
    inside = False
    while trace is not None:
        filename = os.path.abspath(trace.tb_frame.f_code.co_filename)
        if filename.startswith(_IFCOPENSHELL):
            inside = True
        elif filename.startswith(_BIRS):
            inside = False
        trace = trace.tb_next
    return inside
