"""The BIRS XML database: a building model as the XML the paper's planner reads.

Karimi et al. extract "the required data for robot navigation" from IFC into an XML database
once, so that planning never has to parse a large IFC again. This module writes and reads that
database for :class:`~birs_core.bim.model.Building`, exactly: ``import_building(export_building(b))
== b`` for every building, because numbers are written with ``repr()`` (shortest round-trip
form), polygons as their rings vertex by vertex in shapely's order, and ``None`` as an absent
attribute (an empty attribute is the empty string). The format is ``birs.xsd``, shipped beside
this module and documented in ``docs/xml-database.md``; every export is validated against it
before it leaves, and every import is validated before it is read, so an error names the line.

Only strings XML 1.0 can hold can be stored: a name with a control character (other than tab,
newline and carriage return) is refused on export rather than silently altered.
"""

from __future__ import annotations

import datetime as dt
import functools
import importlib.resources
import math
import re
from collections.abc import Callable, Sequence
from enum import StrEnum
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
import numpy.typing as npt
import shapely
from lxml import etree
from shapely.geometry import MultiPolygon, Polygon

from birs_core.atomic import write_atomically
from birs_core.bim.errors import XmlDatabaseError
from birs_core.bim.model import (
    BoundsMethod,
    Building,
    DirectionSource,
    Door,
    Passage,
    PassageKind,
    Space,
    SpaceStatus,
    Storey,
    VerticalConnection,
    Wall,
)

__all__ = [
    "XML_DB_VERSION",
    "export_building",
    "import_building",
    "read_building_xml",
    "schema",
    "write_building",
]

XML_DB_VERSION = 1
"""The ``version`` attribute this module writes and the only one it reads."""

_XML_INCOMPATIBLE = re.compile("[^\t\n\r\x20-\ud7ff\ue000-\ufffd\U00010000-\U0010ffff]")

Element = Any  # lxml.etree._Element: lxml ships no type stubs here


@functools.cache
def schema() -> etree.XMLSchema:
    """The XSD of the database, parsed once from the package's ``birs.xsd``."""
    xsd = importlib.resources.files("birs_core.bim").joinpath("birs.xsd").read_bytes()
    return etree.XMLSchema(etree.fromstring(xsd))


# ----------------------------------------------------------------------------------- export


def _num(value: float) -> str:
    """A float in the shortest form that reads back bit for bit, spelt as XSD wants non-finites.

    >>> [_num(v) for v in (0.1, -0.0, 1e-300, float("inf"), float("nan"))]
    ['0.1', '-0.0', '1e-300', 'INF', 'NaN']
    """
    x = float(value)  # numpy scalars repr as "np.float64(...)"
    if math.isfinite(x):
        return repr(x)
    if math.isnan(x):
        return "NaN"
    return "INF" if x > 0 else "-INF"


def _nums(values: npt.NDArray[np.float64]) -> str:
    """Flat coordinates ``(n,) float`` as one whitespace-separated list."""
    flat = values.ravel().tolist()
    if np.isfinite(values).all():
        return " ".join(map(repr, flat))
    return " ".join(map(_num, flat))


def _bool(value: bool) -> str:
    return "true" if value else "false"


def _text(value: str, what: str) -> str:
    if not isinstance(value, str):
        raise XmlDatabaseError(f"{what}: expected a string, got {type(value).__name__} {value!r}")
    bad = _XML_INCOMPATIBLE.search(value)
    if bad is not None:
        raise XmlDatabaseError(
            f"{what}: {value!r} holds the character U+{ord(bad.group()):04X}, which XML 1.0 cannot store"
        )
    return value


def _put_attrs(el: Element, what: str, **fields: str | float | bool | None) -> None:
    """Set attributes; ``what`` names the record in error messages, ``None`` leaves one out."""
    for key, value in fields.items():
        if value is None:
            continue  # None is an absent attribute
        if isinstance(value, bool):
            el.set(key, _bool(value))
        elif isinstance(value, str):
            el.set(key, _text(value, f"{what}.{key}"))
        else:
            el.set(key, _num(value))


def _put_point(parent: Element, tag: str, xy: Sequence[float]) -> None:
    x, y = xy
    etree.SubElement(parent, tag, x=_num(x), y=_num(y))


def _put_refs(parent: Element, tag: str, ids: Sequence[str], what: str) -> Element:
    el = etree.SubElement(parent, tag)
    for i in ids:
        etree.SubElement(el, "ref", id=_text(i, f"{what}.{tag}"))
    return el


def _put_footprint(parent: Element, geom: Polygon | MultiPolygon, what: str) -> None:
    if isinstance(geom, Polygon):
        kind, parts = "Polygon", ([] if geom.is_empty else [geom])
    elif isinstance(geom, MultiPolygon):
        kind, parts = "MultiPolygon", list(geom.geoms)
    else:
        raise XmlDatabaseError(f"{what}.footprint: a {geom.geom_type} is neither Polygon nor MultiPolygon")
    if shapely.has_m(geom):
        raise XmlDatabaseError(f"{what}.footprint: M coordinates cannot be stored")
    el = etree.SubElement(parent, "footprint", kind=kind)
    for part in parts:
        # per polygon: a MultiPolygon may mix 2-D parts with 3-D ones
        include_z = bool(part.has_z)
        poly = etree.SubElement(el, "polygon")
        if include_z:
            poly.set("dim", "3")
        ext = etree.SubElement(poly, "exterior")
        ext.text = _nums(shapely.get_coordinates(part.exterior, include_z=include_z))
        for ring in part.interiors:
            hole = etree.SubElement(poly, "interior")
            hole.text = _nums(shapely.get_coordinates(ring, include_z=include_z))


def _export_tree(b: Building) -> Element:
    root = etree.Element("building")
    _put_attrs(root, "building", version=str(XML_DB_VERSION), name=b.name, schema=b.schema, source=b.source)

    storeys = etree.SubElement(root, "storeys")
    for st in b.storeys:
        _put_attrs(etree.SubElement(storeys, "storey"), f"storey {st.global_id!r}", **_written(st, _STOREY))

    spaces = etree.SubElement(root, "spaces")
    for sp in b.spaces:
        what = f"space {sp.global_id!r}"
        el = etree.SubElement(spaces, "space")
        _put_attrs(el, what, **_written(sp, _SPACE))
        _put_point(el, "center", sp.center)
        _put_footprint(el, sp.footprint, what)
        _put_refs(el, "bounding_walls", sp.walls, what)

    walls = etree.SubElement(root, "walls")
    for wa in b.walls:
        what = f"wall {wa.global_id!r}"
        el = etree.SubElement(walls, "wall")
        _put_attrs(el, what, **_written(wa, _WALL))
        materials = etree.SubElement(el, "materials")
        for m in wa.materials:
            etree.SubElement(materials, "material", name=_text(m, f"{what}.materials"))
        _put_footprint(el, wa.footprint, what)

    doors = etree.SubElement(root, "doors")
    for d in b.doors:
        what = f"door {d.global_id!r}"
        el = etree.SubElement(doors, "door")
        _put_attrs(el, what, **_written(d, _DOOR))
        _put_point(el, "center", d.center)
        _put_point(el, "axis", d.axis)
        _put_point(el, "normal", d.normal)
        _put_refs(el, "connects", d.connects, what)

    passages = etree.SubElement(root, "passages")
    for i, p in enumerate(b.passages):
        what = f"passage #{i}"
        el = etree.SubElement(passages, "passage")
        _put_attrs(el, what, **_written(p, _PASSAGE))
        _put_point(el, "center", p.center)
        if p.axis is not None:
            _put_point(el, "axis", p.axis)
        _put_refs(el, "spaces", p.spaces, what)

    verticals = etree.SubElement(root, "verticals")
    for v in b.verticals:
        what = f"vertical {v.global_id!r}"
        el = etree.SubElement(verticals, "vertical")
        _put_attrs(el, what, **_written(v, _VERTICAL))
        _put_point(el, "center", v.center)
        _put_refs(el, "storeys", v.storeys, what)
        _put_refs(el, "spaces", v.spaces, what)
        _put_refs(el, "doors", v.doors, what)
        if v.cabins:
            _put_refs(el, "cabins", v.cabins, what)

    statuses = etree.SubElement(root, "site_status")
    for gid, status in b.site_status:
        what = f"site status of {gid!r}"
        _put_attrs(etree.SubElement(statuses, "status"), what, space=gid, **_written(status, _STATUS))

    warnings = etree.SubElement(root, "warnings")
    for i, text in enumerate(b.warnings):
        etree.SubElement(warnings, "warning").text = _text(text, f"warning #{i}")
    return root


def export_building(b: Building) -> bytes:
    """The XML database of ``b``: UTF-8 bytes, indented, valid against ``birs.xsd``.

    Raises :class:`XmlDatabaseError` for what the format cannot hold: a string with a control
    character, a footprint that is not a (Multi)Polygon, two records of one kind with the same
    GlobalId, a building whose fields have the wrong types.

    >>> b = Building("Maison", "IFC4", "maison.ifc", (Storey("S1", "RDC", 0.0),), (), (), (), (), ())
    >>> print(export_building(b).decode().splitlines()[1])
    <building version="1" name="Maison" schema="IFC4" source="maison.ifc">
    """
    try:
        root = _export_tree(b)
    except (TypeError, ValueError, AttributeError) as exc:
        raise XmlDatabaseError(f"cannot export {b.name!r}: {exc}") from exc
    xsd = schema()
    if not xsd.validate(root):
        raise XmlDatabaseError(f"cannot export {b.name!r}: {_first_error(xsd)}")
    data: bytes = etree.tostring(root, xml_declaration=True, encoding="UTF-8", pretty_print=True)
    return data


def write_building(b: Building, path: Path) -> None:
    """Write the XML database of ``b`` to ``path`` atomically: the old file survives any failure."""
    data = export_building(b)
    try:
        write_atomically(Path(path), data)
    except OSError as exc:
        raise XmlDatabaseError(f"{path}: cannot write the XML database: {exc.strerror or exc}") from exc


# ----------------------------------------------------------------------------------- import


def _first_error(xsd: etree.XMLSchema) -> str:
    err = xsd.error_log[0]
    where = f"line {err.line}" if err.line else (err.path or "document")
    return f"{where}: {err.message}"


def _at(el: Element) -> str:
    return f"line {el.sourceline} <{el.tag}>"


def _req(el: Element, key: str) -> str:
    value = el.get(key)
    if value is None:  # the schema requires it; kept for a tree that skipped validation
        raise XmlDatabaseError(f"{_at(el)}: missing attribute {key!r}")
    return str(value)


def _opt(el: Element, key: str) -> str | None:
    value = el.get(key)
    return None if value is None else str(value)


def _float(el: Element, key: str) -> float:
    return float(_req(el, key))


def _opt_float(el: Element, key: str) -> float | None:
    value = el.get(key)
    return None if value is None else float(value)


def _flag(el: Element, key: str) -> bool:
    return _req(el, key).strip() in {"true", "1"}


def _opt_day(el: Element, key: str) -> dt.date | None:
    text = _opt(el, key)
    try:
        return None if text is None else dt.date.fromisoformat(text)
    except ValueError as exc:
        raise XmlDatabaseError(f"{_at(el)}: {key} {text!r} is not a day: {exc}") from exc


# ------------------------------------------------------------------ each record's attributes
# One table per record, in the order the attributes are written: the writer and the reader
# both follow it, so a field cannot be written under one name and read under another.


class _Kind(NamedTuple):
    """How an attribute is read from its element, and what :func:`_put_attrs` is given to write it."""

    read: Callable[[Element, str], Any]
    write: Callable[[Any], str | float | bool | None]


def _as_is(value: Any) -> Any:
    return value


def _enum(kind: type[StrEnum]) -> _Kind:
    """A member of ``kind`` by its value (written as that value, checked on the way out too)."""

    def read(el: Element, key: str) -> StrEnum:
        return kind(_req(el, key))

    def write(value: Any) -> str:
        return str(kind(value).value)

    return _Kind(read, write)


_TEXT = _Kind(_req, _as_is)
_OPT_TEXT = _Kind(_opt, _as_is)
_NUM = _Kind(_float, _as_is)
_OPT_NUM = _Kind(_opt_float, _as_is)
_FLAG = _Kind(_flag, _as_is)
_OPT_DAY = _Kind(_opt_day, lambda day: None if day is None else day.isoformat())

_Fields = tuple[tuple[str, _Kind], ...]

_STOREY: _Fields = (("global_id", _TEXT), ("name", _TEXT), ("elevation", _NUM))
_SPACE: _Fields = (
    ("global_id", _TEXT),
    ("name", _TEXT),
    ("long_name", _OPT_TEXT),
    ("display_name", _TEXT),
    ("storey", _OPT_TEXT),
    ("area_m2", _NUM),
    ("stored_area_m2", _OPT_NUM),
    ("floor_z", _NUM),
    ("top_z", _OPT_NUM),
    ("bounds_method", _enum(BoundsMethod)),
    ("piece_of", _OPT_TEXT),
)
_WALL: _Fields = (
    ("global_id", _TEXT),
    ("ifc_class", _TEXT),
    ("name", _TEXT),
    ("storey", _OPT_TEXT),
    ("is_glass", _FLAG),
    ("z_min", _NUM),
    ("z_max", _NUM),
)
_DOOR: _Fields = (
    ("global_id", _TEXT),
    ("name", _TEXT),
    ("storey", _OPT_TEXT),
    ("width", _NUM),
    ("depth", _NUM),
    ("swings_into", _OPT_TEXT),
    ("operation_type", _TEXT),
    ("direction_source", _enum(DirectionSource)),
    ("floor_z", _OPT_NUM),
)
_PASSAGE: _Fields = (
    ("storey", _OPT_TEXT),
    ("width", _NUM),
    # absent in files written before openings were passages: a shared edge, no name, no depth
    ("kind", _Kind(lambda el, key: PassageKind(el.get(key, PassageKind.EDGE.value)), lambda v: str(v.value))),
    ("global_id", _OPT_TEXT),
    ("name", _Kind(lambda el, key: el.get(key, ""), lambda v: v or None)),
    ("depth", _Kind(lambda el, key: float(el.get(key, 0.0)), lambda v: v or None)),
)
_VERTICAL: _Fields = (
    ("global_id", _TEXT),
    ("ifc_class", _TEXT),
    ("name", _TEXT),
    ("passable", _FLAG),
    ("shaft", _OPT_TEXT),
)
_STATUS: _Fields = (("last_scan_date", _OPT_DAY), ("hazard", _FLAG), ("hazard_description", _TEXT))


def _written(record: object, fields: _Fields) -> dict[str, str | float | bool | None]:
    """``record``'s attributes as :func:`_put_attrs` takes them."""
    return {name: kind.write(getattr(record, name)) for name, kind in fields}


def _read(el: Element, fields: _Fields) -> dict[str, Any]:
    """The attributes of ``el`` as the record's constructor takes them."""
    return {name: kind.read(el, name) for name, kind in fields}


# ------------------------------------------------------------------------- records read


def _child(el: Element, tag: str) -> Element:
    child = el.find(tag)
    if child is None:
        raise XmlDatabaseError(f"{_at(el)}: missing element <{tag}>")
    return child


def _point(el: Element, tag: str) -> tuple[float, float]:
    p = _child(el, tag)
    return (_float(p, "x"), _float(p, "y"))


def _ref_ids(el: Element, tag: str) -> tuple[str, ...]:
    return tuple(_req(r, "id") for r in _child(el, tag).findall("ref"))


def _ring(el: Element, dim: int) -> npt.NDArray[np.float64]:
    """A ring's text as ``(n, dim) float``."""
    words = (el.text or "").split()
    if len(words) % dim:
        raise XmlDatabaseError(f"{_at(el)}: {len(words)} numbers are not whole {dim}-D vertices")
    return np.array(words, dtype=np.float64).reshape(-1, dim)


def _footprint(el: Element) -> Polygon | MultiPolygon:
    fp = _child(el, "footprint")
    kind = _req(fp, "kind")
    parts: list[Polygon] = []
    for poly in fp.findall("polygon"):
        dim = int(poly.get("dim", "2"))
        try:
            shell = _ring(_child(poly, "exterior"), dim)
            holes = [_ring(h, dim) for h in poly.findall("interior")]
            parts.append(Polygon(shell, holes) if len(shell) else Polygon())
        except (ValueError, shapely.errors.GEOSException) as exc:
            raise XmlDatabaseError(f"{_at(poly)}: not a polygon: {exc}") from exc
    if kind == "MultiPolygon":
        return MultiPolygon(parts)
    if len(parts) > 1:
        raise XmlDatabaseError(f"{_at(fp)}: a Polygon footprint with {len(parts)} polygons")
    return parts[0] if parts else Polygon()


def _storey(el: Element) -> Storey:
    return Storey(**_read(el, _STOREY))


def _space(el: Element) -> Space:
    return Space(
        **_read(el, _SPACE),
        footprint=_polygon_only(el),
        center=_point(el, "center"),
        walls=_ref_ids(el, "bounding_walls"),
    )


def _polygon_only(el: Element) -> Polygon:
    fp = _footprint(el)
    if not isinstance(fp, Polygon):
        raise XmlDatabaseError(f"{_at(el)}: a space footprint must be a Polygon, not a MultiPolygon")
    return fp


def _wall(el: Element) -> Wall:
    return Wall(
        **_read(el, _WALL),
        materials=tuple(_req(m, "name") for m in _child(el, "materials").findall("material")),
        footprint=_footprint(el),
    )


def _door(el: Element) -> Door:
    return Door(
        **_read(el, _DOOR),
        center=_point(el, "center"),
        axis=_point(el, "axis"),
        normal=_point(el, "normal"),
        connects=_ref_ids(el, "connects"),
    )


def _passage(el: Element) -> Passage:
    a, b = _ref_ids(el, "spaces")
    axis = _point(el, "axis") if el.find("axis") is not None else None
    return Passage(**_read(el, _PASSAGE), spaces=(a, b), center=_point(el, "center"), axis=axis)


def _vertical(el: Element) -> VerticalConnection:
    return VerticalConnection(
        **_read(el, _VERTICAL),
        storeys=_ref_ids(el, "storeys"),
        spaces=_ref_ids(el, "spaces"),
        center=_point(el, "center"),
        doors=_ref_ids(el, "doors") if el.find("doors") is not None else (),
        cabins=_ref_ids(el, "cabins") if el.find("cabins") is not None else (),
    )


def _status(el: Element) -> tuple[str, SpaceStatus]:
    return _req(el, "space"), SpaceStatus(**_read(el, _STATUS))


def _records(root: Element, group: str, tag: str) -> list[Element]:
    return list(_child(root, group).iterchildren(tag))


def import_building(data: bytes) -> Building:
    """The building in an XML database; :class:`XmlDatabaseError` naming the line if it is not one.

    The document is checked against ``birs.xsd`` first. DOCTYPEs (and so entities) and network
    access are refused, so a hostile file cannot make the reader fetch or read other files.
    """
    parser = etree.XMLParser(
        resolve_entities=False,
        no_network=True,
        load_dtd=False,
        remove_comments=True,
        remove_pis=True,
        huge_tree=True,
    )
    try:
        root = etree.fromstring(data, parser)
    except etree.XMLSyntaxError as exc:
        raise XmlDatabaseError(f"not well-formed XML: {exc}") from exc
    if root.getroottree().docinfo.doctype:
        raise XmlDatabaseError("a BIRS XML database has no DOCTYPE (DTDs and entities are refused)")
    if root.tag != "building":
        raise XmlDatabaseError(f"{_at(root)}: not a BIRS XML database (the root is not <building>)")
    version = root.get("version")
    if version != str(XML_DB_VERSION):
        raise XmlDatabaseError(
            f"{_at(root)}: XML database version {version!r} is not supported (this BIRS reads {XML_DB_VERSION})"
        )
    xsd = schema()
    try:
        valid = xsd.validate(root)
    except etree.XMLSchemaValidateError as exc:
        raise XmlDatabaseError(f"cannot be checked against birs.xsd: {exc}") from exc
    if not valid:
        raise XmlDatabaseError(f"does not match birs.xsd: {_first_error(xsd)}")
    try:
        return Building(
            name=_req(root, "name"),
            schema=_req(root, "schema"),
            source=_req(root, "source"),
            storeys=tuple(_storey(e) for e in _records(root, "storeys", "storey")),
            spaces=tuple(_space(e) for e in _records(root, "spaces", "space")),
            walls=tuple(_wall(e) for e in _records(root, "walls", "wall")),
            doors=tuple(_door(e) for e in _records(root, "doors", "door")),
            passages=tuple(_passage(e) for e in _records(root, "passages", "passage")),
            verticals=tuple(_vertical(e) for e in _records(root, "verticals", "vertical")),
            site_status=tuple(_status(e) for e in _records(root, "site_status", "status")),
            warnings=tuple(e.text or "" for e in _records(root, "warnings", "warning")),
        )
    except ValueError as exc:  # the schema admits it, the model does not: a bug to report
        raise XmlDatabaseError(f"unreadable value: {exc}") from exc


def read_building_xml(path: Path) -> Building:
    """The building in the XML database at ``path``; errors name the file and the line."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise XmlDatabaseError(f"{path}: cannot read the XML database: {exc.strerror or exc}") from exc
    try:
        return import_building(data)
    except XmlDatabaseError as exc:
        raise XmlDatabaseError(f"{path}: {exc}") from exc
