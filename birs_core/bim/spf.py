"""Open an IFC-SPF file (ISO 10303-21) only when it is whole and is what its header says.

ifcopenshell's parser is lenient: it opens a file cut anywhere and returns the entities read so
far, so a half-copied model would give a building without walls, and an IFC4 file whose header
declares IFC2X3 parses into entities of the wrong shape that fail later, deep in a property-set
reader. Every failure is therefore caught here, before the model is used, as one
:class:`~birs_core.bim.errors.IfcImportError`:

- the file must start with ``ISO-10303-21;`` (a UTF-8 byte-order mark before it is allowed and
  skipped: some Windows tools write one) and declare a supported schema;
- it must end with ``END-ISO-10303-21;`` (optionally followed by comments or signature
  sections): a file without it is truncated or incomplete;
- the parser must report no error (an entity its schema lacks, a reference to an entity the file
  does not define) and no entity with the wrong number of attributes for the declared schema;
- every attribute value must have the type the schema declares (:mod:`birs_core.bim.typecheck`);
  the text screen of that check runs in a thread while ifcopenshell parses
  (:mod:`birs_core.bim.early_screen`), and the thread has ended whenever :func:`open_spf` returns
  or raises.
"""

from __future__ import annotations

import json
import re
import shutil
import tempfile
from pathlib import Path

import ifcopenshell

from birs_core.bim.early_screen import EarlyScreen
from birs_core.bim.errors import IfcImportError
from birs_core.bim.typecheck import check_types
from birs_core.excerpt import shorten

__all__ = ["SUPPORTED_SCHEMAS", "open_spf"]

SUPPORTED_SCHEMAS = ("IFC2X3", "IFC4", "IFC4X3")
HEADER_BYTES = 4096  # the SPF header, where FILE_SCHEMA is declared
TRAILER_BYTES = 65536  # the end of the file searched for END-ISO-10303-21
UTF8_BOM = b"\xef\xbb\xbf"
MAGIC = b"ISO-10303-21"
TRAILER = b"END-ISO-10303-21;"
SHAPE_WARNING = "VAL016"  # ifcopenshell: "Expected N attribute values, found M for instance #id"
_AFTER_TRAILER = re.compile(rb"(?:\s|/\*.*?\*/)*(?:SIGNATURE\b.*)?", re.DOTALL)
_DECLARED = re.compile(rb"FILE_SCHEMA\s*\(\s*\(\s*'([^']*)'")
_UNKNOWN_ENTITY = re.compile(r"Entity with name '([^']*)' not found in schema '([^']*)'")


def open_spf(path: Path) -> ifcopenshell.file:
    """The parsed IFC file at ``path``, or :class:`IfcImportError` saying in one line what is wrong."""
    if not path.exists():
        raise IfcImportError(f"{path}: no such file")
    if not path.is_file():
        raise IfcImportError(f"{path}: not a file")
    try:
        with path.open("rb") as handle:
            head = handle.read(HEADER_BYTES)
            size = handle.seek(0, 2)
            handle.seek(max(0, size - TRAILER_BYTES))
            tail = handle.read()
    except OSError as exc:
        raise IfcImportError(f"{path}: cannot read the file: {exc.strerror or exc}") from exc
    bom = head.startswith(UTF8_BOM)
    if not head.removeprefix(UTF8_BOM).lstrip(b" \r\n\t").startswith(MAGIC):
        raise IfcImportError(f"{path}: not an IFC file (an IFC-SPF file starts with ISO-10303-21)")
    _check_declared_schema(path, head)
    _check_complete(path, tail, size)
    declared = _DECLARED.search(head)
    schema_name = None if declared is None else declared.group(1).decode("ascii", "replace")
    screen = EarlyScreen.start(path, schema_name, size)  # the type check's screen, beside the parse
    try:
        ifc = _parse(path, bom, screen)
    finally:
        if screen is not None:
            screen.close()
    schema = str(ifc.schema).upper()
    if not any(schema.startswith(s) for s in SUPPORTED_SCHEMAS):
        raise IfcImportError(
            f"{path}: IFC schema {ifc.schema} is not supported (supported: IFC2X3, IFC4, IFC4X3)"
        )
    return ifc


def _check_declared_schema(path: Path, head: bytes) -> None:
    declared = _DECLARED.search(head)
    if declared is None:
        return  # ifcopenshell decides, and the parsed schema is checked after
    name = declared.group(1).decode("ascii", "replace").upper()
    if not any(name.startswith(s) for s in SUPPORTED_SCHEMAS):
        raise IfcImportError(
            f"{path}: IFC schema {shorten(name)} is not supported (supported: IFC2X3, IFC4, IFC4X3)"
        )


def _check_complete(path: Path, tail: bytes, size: int) -> None:
    """Refuse a file whose last statement is not ``END-ISO-10303-21;``: it was cut short."""
    end = tail.rfind(TRAILER)
    if end < 0 or _AFTER_TRAILER.fullmatch(tail, end + len(TRAILER)) is None:
        raise IfcImportError(
            f"{path}: the IFC file is truncated or incomplete: its {size} bytes do not end with "
            "END-ISO-10303-21; (was the copy or the export interrupted?)"
        )


def _parse(path: Path, bom: bool, screen: EarlyScreen | None) -> ifcopenshell.file:
    """Parse with ifcopenshell and turn what its log reports into an error, then check the types.

    ``screen``: the type check's screen of the file's text, running beside the parse.
    """
    ifcopenshell.get_log()  # drop earlier messages: the log is one per process
    ifcopenshell.ifcopenshell_wrapper.set_log_format_json()
    if screen is not None:
        screen.go()
    try:
        if bom:  # ifcopenshell refuses the mark; parse a copy without it
            with tempfile.TemporaryDirectory(prefix="birs-ifc-") as tmp:
                copy = Path(tmp) / path.name
                with path.open("rb") as src, copy.open("wb") as dst:
                    src.seek(len(UTF8_BOM))
                    shutil.copyfileobj(src, dst)
                ifc = ifcopenshell.open(str(copy))
        else:
            ifc = ifcopenshell.open(str(path))
    except Exception as exc:  # ifcopenshell raises bare RuntimeError / its own Error for bad files
        raise IfcImportError(
            f"{path}: cannot parse the IFC file, it may be truncated or corrupt ({shorten(str(exc))})"
        ) from exc
    problems = _log_problems(ifcopenshell.get_log())
    if problems:
        raise IfcImportError(f"{path}: {_describe(problems, str(ifc.schema))}")
    # a value of the wrong type crashes ifcopenshell's geometry or BIRS's reader
    if screen is not None:
        check_types(ifc, path, early=screen)
    else:
        check_types(ifc, path, _bytes(path))
    return ifc


def _bytes(path: Path) -> bytes | None:
    """The file's bytes, for the type check's screen; ``None`` (check every value) if unreadable now."""
    try:
        return path.read_bytes()
    except OSError:
        return None


def _log_problems(log: str) -> list[str]:
    """The parser's error messages and its wrong-shape warnings, in the order it logged them."""
    problems = []
    for line in log.splitlines():
        try:
            record = json.loads(line)
        except ValueError:
            continue
        if not isinstance(record, dict):
            continue
        if record.get("level") == "error" or record.get("code") == SHAPE_WARNING:
            problems.append(str(record.get("message", "")))
    return problems


def _describe(problems: list[str], schema: str) -> str:
    """One line for what the parser found, the most telling problem first.

    >>> _describe(["Entity with name 'IFCINDEXEDPOLYCURVE' not found in schema 'IFC2X3' at offset 9"], "IFC2X3")
    "the file declares IFC2X3 but uses IFCINDEXEDPOLYCURVE, which IFC2X3 does not have: its header's FILE_SCHEMA does not match its content"
    """
    for message in problems:
        unknown = _UNKNOWN_ENTITY.search(message)
        if unknown is not None and _defined_elsewhere(unknown.group(1), schema):
            return (
                f"the file declares {schema} but uses {shorten(unknown.group(1))}, which {schema} does not "
                "have: its header's FILE_SCHEMA does not match its content"
            )
    more = f" (and {len(problems) - 1} more)" if len(problems) > 1 else ""
    return (
        f"the IFC file is corrupt or does not match its declared schema {schema}: "
        f"{shorten(problems[0])}{more}"
    )


def _defined_elsewhere(entity: str, schema: str) -> bool:
    """Whether ``entity`` is a type of a supported schema other than ``schema`` (not a typo)."""
    wrapper = ifcopenshell.ifcopenshell_wrapper
    for other in wrapper.schema_names():
        if other.upper() == schema.upper() or not other.upper().startswith(SUPPORTED_SCHEMAS):
            continue
        try:
            wrapper.schema_by_name(other).declaration_by_name(entity)
        except (RuntimeError, ValueError, TypeError):  # not there, or not text ifcopenshell takes
            continue
        return True
    return False
