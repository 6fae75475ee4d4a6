"""Triangulate the IFC elements BIRS needs, in parallel, in world coordinates [m].

Only the listed elements are meshed, and without opening subtractions: a footprint does not
need the holes of windows and doors (door openings are cleared by the metric map from the
doors themselves), and the booleans are what makes a naive full iteration slow.

Meshing runs in up to three passes after a pass that meshes nothing, because a plan footprint
and a height range are all BIRS reads from a body (profiled on the shared models: Open CASCADE
spent 0.8 s of AC20-Institute's 1.5 s of meshing on ten walls clipped by the roof, and 4 s of
xbim House on doors it then fails):

0. a body that is a union of upright extrusions (``sweeps.sweep_bodies``: most walls, spaces,
   doors and openings of a Revit export) is read straight from the IFC: its footprint comes
   from its profile, its vertices are its prisms', and it has no faces; a DIFFERENCE boolean of
   such an extrusion (a wall clipped by a roof, a mullion cut at a corner) is read as its first
   operand and marked ``unclipped``, exactly what pass 2 would make of it;
1. CGAL's simple kernel (``cgal-simple``: extrusions and boundary representations, no solid
   booleans) meshes 95-100 % of the elements of a real export, four to eight times faster than
   Open CASCADE, with the same footprint and height range on every shared model;
2. what it cannot build (boolean results pass 0 did not read, composite curves with trimmed
   segments) goes to Open CASCADE with boolean results skipped (``disable-boolean-result``):
   clipping a wall by a roof plane leaves its footprint unchanged on every shared model, only
   its top is too high;
3. a body from pass 0 or 2 whose unclipped height crosses the floor of a storey with rooms above
   its base (where a too high top could make it block that storey's height band) is meshed exactly;
   gables reaching into a roof storey without rooms (xbim House: 19 walls, 4 s) are not.

A pass with nothing to mesh starts no iterator (≈7 ms each to set up): on a model whose
clippings pass 0 reads, pass 2 does not run at all; a pass of at most :data:`DIRECT_MAX`
elements on one thread meshes them one by one (``create_shape``, the same meshes), as an
iterator costs 3-4 ms to set up before its first shape.

ifcopenshell's own ``hybrid-cgal-simple-opencascade`` falls back per element but is slower, as it
sets up both kernels for every element. Pass 1 runs on one thread: its elements are so cheap that
the iterator's threads cost more than they save (Office_A: 0.16 s CPU on one thread, 0.7-1.0 s
on two); the Open CASCADE passes use ``threads``. The one exception is bodies needed last and
heavy enough (the stairs: :class:`Triangulation` with ``background``), whose pass 1 runs on
ifcopenshell's threads while the caller goes on.
"""

from __future__ import annotations

import multiprocessing
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass
from typing import Any, Literal

import ifcopenshell
import ifcopenshell.geom
import numpy as np
import numpy.typing as npt
from shapely.geometry import MultiPolygon, Polygon

from birs_core.bim.geometry import mesh_footprint, mesh_section, spans_bands
from birs_core.bim.sweeps import ATTRIBUTE_POSITIONS, sweep_bodies

Kernel = Literal["cgal-simple", "opencascade"]
FAST_KERNEL: Kernel = "cgal-simple"
EXACT_KERNEL: Kernel = "opencascade"
BACKGROUND_MIN_FACES = 500  # fewer faces mesh in less time than threads take to set up (profiled)
BACKGROUND_THREADS = 2  # pass 1 beside the caller's Python: ifcopenshell's threads mesh without the GIL
FAST_THREADS = 1  # cgal-simple's elements take ~0.3 ms each: threads cost more than they save (profiled)
DIRECT_MAX = 4  # so few elements are meshed one by one, without an iterator (see _start)
FLOOR_TOLERANCE = 0.05  # a storey floor this far above a body's base is a floor above it [m]
_AT_REPRESENTATION = ATTRIBUTE_POSITIONS[("IfcProduct", "Representation")]  # the same in every schema


NO_FACES = np.zeros((0, 3), dtype=np.int64)  # a sweep's faces: it was read, not triangulated
NO_FACES.flags.writeable = False


@dataclass(frozen=True, slots=True, eq=False)
class Mesh:
    """One element's body: ``verts (V, 3)`` [m] in the world frame, ``faces (F, 3)``, its plan footprint.

    A body read as a sweep (pass 0) has its prism's vertices, no faces and its footprint given;
    a triangulated one computes its footprint (``geometry.mesh_footprint``) when first asked.
    """

    verts: npt.NDArray[np.float64]
    faces: npt.NDArray[np.int64]
    unclipped: bool = False  # boolean results were skipped: the footprint is right, the top may be high
    plan: Polygon | MultiPolygon | None = None  # the footprint [m], once known
    heights: tuple[float, float] | None = None  # z_range, once known
    upright: bool = False  # vertical prisms (pass 0): the footprint is the section at every height

    def section(self, bands: Sequence[tuple[float, float]]) -> Polygon | MultiPolygon:
        """The plan of the body between the heights ``(low, high)`` [m] of the bands it crosses.

        What the robot meets of a wall whose openings are built into its body (a brick wall's
        storefronts under the lintel, no IfcOpeningElement): ``geometry.mesh_section``. The
        footprint where that cannot differ (vertical prisms, a body within one band) or cannot
        be known (a body crossing no band, a sweep that was not triangulated, an open surface).
        """
        low, high = self.z_range
        crossed = [(a, b) for a, b in bands if a < high and b > low]
        if self.upright or not crossed or len(self.faces) == 0:
            return self.footprint
        if any(a <= low and high <= b for a, b in crossed) or spans_bands(self.verts, self.faces, crossed):
            return self.footprint
        section = mesh_section(self.verts, self.faces, crossed)
        return self.footprint if section is None else section

    @property
    def footprint(self) -> Polygon | MultiPolygon:
        """The plan projection of the body [m], computed once."""
        plan = self.plan
        if plan is None:
            plan = mesh_footprint(self.verts, self.faces)
            object.__setattr__(self, "plan", plan)
        return plan

    @property
    def z_range(self) -> tuple[float, float]:
        """Lowest and highest point [m], computed once (a read asks for it two or three times)."""
        heights = self.heights
        if heights is None:
            z = self.verts[:, 2]
            heights = (float(z.min()), float(z.max()))
            object.__setattr__(self, "heights", heights)
        return heights


def geometry_settings(*, booleans: bool = True) -> ifcopenshell.geom.settings:
    """World coordinates in metres, triangulated, no opening booleans, no vertex welding.

    Welding costs a third of the meshing time and footprints do not need it: they snap
    coordinates before their union (``geometry.mesh_footprint``). Without ``booleans`` the
    first operand of every boolean result stands for the result.
    """
    settings = ifcopenshell.geom.settings()
    settings.set("use-world-coords", True)
    settings.set("disable-opening-subtractions", True)
    settings.set("weld-vertices", False)
    if not booleans:
        settings.set("disable-boolean-result", True)
    return settings


def triangulate(
    ifc: ifcopenshell.file,
    elements: Iterable[ifcopenshell.entity_instance],
    threads: int = 0,
    progress: Callable[[int, int], None] | None = None,
    storey_elevations: Sequence[float] = (),
    *,
    sweeps: bool = True,
) -> dict[str, Mesh]:
    """Mesh ``elements``; returns GlobalId → Mesh for every element whose geometry succeeded.

    Elements without a body, or whose geometry ifcopenshell cannot build, are simply absent: the
    caller decides what a missing shape means for that class. ``storey_elevations`` [m], the
    floors of the storeys with rooms, decide which bodies whose booleans were skipped are meshed
    exactly (pass 3 above). ``sweeps=False`` meshes every body, even those pass 0 would read
    (the tests compare the two).
    """
    return Triangulation(ifc, elements, threads, progress, storey_elevations, sweeps=sweeps).meshes()


class Triangulation:
    """:func:`triangulate` begun now and finished by :meth:`meshes`, the meshing running in between.

    Pass 0 (the sweeps, Python) runs in the constructor; with ``background`` pass 1 starts on
    ifcopenshell's own threads, which mesh without the GIL, so the caller's Python work goes on
    on the other core (the stairs' railings, ~70 ms of CGAL on Duplex_A, while the walls, rooms
    and doors are read). :meth:`meshes` waits for them and runs passes 2 and 3; :meth:`close`
    waits for them when the caller fails before.

    Setting those threads up costs ~10 ms of the caller's time (measured: an iterator on two
    threads takes 12-13 ms to initialise, on one 3-4 ms), more than a few small bodies take to
    mesh (AC22-CurtainWall's faceted room and door: 1 ms), so pass 1 goes to the background only
    when its bodies hold at least :data:`BACKGROUND_MIN_FACES` faces (:func:`faces_to_mesh`; the
    stairs of Duplex_A: 1 176 faces, 62 ms of CGAL; Office_A 2 404, 112 ms; FZK-Haus 2 236, 68 ms;
    AC20-Institute 2 984, 88 ms). The estimate is rough: xbim House's eleven flights map one
    shared body (1 356 faces, 6 ms) and lose ~5 ms. Otherwise, and with one thread (``threads=1``,
    a one-core machine), pass 1 is meshed as :func:`triangulate` meshes it, while :meth:`meshes`
    drains it.

    While pass 1 runs on those threads the caller may read the parsed file (ifcopenshell's reads
    are const) but must mesh nothing else of it: no other iterator and no ``create_shape``, whose
    converters would run beside this one's on the same file (the intermittent SIGSEGV of issue 22,
    docs/big-models.md). ``ifc_io.read_building`` starts it after its other meshing.
    """

    def __init__(
        self,
        ifc: ifcopenshell.file,
        elements: Iterable[ifcopenshell.entity_instance],
        threads: int = 0,
        progress: Callable[[int, int], None] | None = None,
        storey_elevations: Sequence[float] = (),
        *,
        sweeps: bool = True,
        background: bool = False,
    ) -> None:
        self._ifc = ifc
        self._chosen = [e for e in elements if _representation(e) is not None]
        # GlobalId by position (IfcRoot): 4x faster than by name
        self._ids = [str(e.get_argument(0)) for e in self._chosen]
        self._threads = threads or multiprocessing.cpu_count()
        self._progress = progress
        self._floors = np.asarray(storey_elevations, dtype=np.float64)
        self._meshes: dict[str, Mesh] = {}
        self._done = False
        for gid, sweep in (sweep_bodies(ifc, self._chosen) if sweeps else {}).items():
            self._meshes[gid] = Mesh(
                sweep.verts, NO_FACES, sweep.unclipped, sweep.footprint, upright=sweep.upright
            )
        if self._meshes:
            self._report(len(self._meshes))
        self._fast = [
            (e, gid) for e, gid in zip(self._chosen, self._ids, strict=True) if gid not in self._meshes
        ]
        fast = [e for e, _ in self._fast]
        worth = background and self._threads > 1 and faces_to_mesh(fast) >= BACKGROUND_MIN_FACES
        fast_threads = max(BACKGROUND_THREADS, self._threads) if worth else FAST_THREADS
        self._started = _start(ifc, fast, fast_threads, FAST_KERNEL, True)

    def _report(self, done: int) -> None:
        if self._progress is not None:
            self._progress(done, len(self._chosen))

    def close(self) -> None:
        """Wait for pass 1's threads, whether or not :meth:`meshes` is asked for (a read that failed)."""
        started, self._started = self._started, None
        _drain(started, self._meshes, False, lambda _: None)

    def meshes(self) -> dict[str, Mesh]:
        """GlobalId → Mesh of every element whose geometry succeeded, once every pass is done."""
        if self._done:
            return self._meshes
        meshes, ifc = self._meshes, self._ifc
        started, self._started = self._started, None
        _drain(started, meshes, False, self._report)
        rest = [e for e, gid in self._fast if gid not in meshes]
        _mesh_into(meshes, ifc, rest, self._threads, EXACT_KERNEL, False, self._report)
        chosen = zip(self._chosen, self._ids, strict=True)
        refine = [e for e, gid in chosen if _too_high(meshes.get(gid), self._floors)]
        exact: dict[str, Mesh] = {}
        _mesh_into(exact, ifc, refine, self._threads, EXACT_KERNEL, True, lambda _: None)
        meshes.update(exact)
        self._done = True
        return meshes


def _representation(element: ifcopenshell.entity_instance) -> Any:
    """The element's Representation: by position for a product (IfcProduct's 7th), 3x faster than by name."""
    if element.is_a("IfcProduct"):
        return element.get_argument(_AT_REPRESENTATION)
    return getattr(element, "Representation", None)


def faces_to_mesh(elements: Iterable[ifcopenshell.entity_instance]) -> int:
    """How many faces the face-set items of the elements' bodies hold: what CGAL will triangulate.

    Counts the faces of ``IfcFacetedBrep``, ``IfcFaceBasedSurfaceModel``, ``IfcShellBasedSurfaceModel``,
    ``IfcPolygonalFaceSet`` and ``IfcTriangulatedFaceSet`` items of a Body, directly or through
    one ``IfcMappedItem``; anything else counts nothing
    (a cheap estimate, not a bound). A value of an unexpected type counts nothing either.
    """
    count = 0
    for element in elements:
        try:
            for representation in element.Representation.Representations or ():
                if representation.RepresentationIdentifier == "Body":
                    count += sum(_faces(item, mapped=True) for item in representation.Items or ())
        except (AttributeError, TypeError, RuntimeError):
            continue
    return count


def _faces(item: ifcopenshell.entity_instance, mapped: bool) -> int:
    kind = item.is_a()
    if kind == "IfcMappedItem":
        if not mapped:
            return 0  # one level: a mapped item inside a mapped item is not counted
        return sum(_faces(inner, False) for inner in item.MappingSource.MappedRepresentation.Items or ())
    if item.is_a("IfcFacetedBrep"):
        shells = [item.Outer]
    elif kind == "IfcFaceBasedSurfaceModel":
        shells = list(item.FbsmFaces or ())
    elif kind == "IfcShellBasedSurfaceModel":
        shells = list(item.SbsmBoundary or ())
    elif kind == "IfcPolygonalFaceSet":
        return len(item.Faces or ())
    elif kind == "IfcTriangulatedFaceSet":
        return len(item.CoordIndex or ())
    else:
        return 0
    return sum(len(shell.CfsFaces or ()) for shell in shells if shell is not None)


def _too_high(mesh: Mesh | None, floors: npt.NDArray[np.float64]) -> bool:
    """Whether a body whose booleans were skipped (pass 0 or 2) is to be meshed exactly (pass 3)."""
    return mesh is not None and mesh.unclipped and crosses_storey(mesh.z_range, floors)


def crosses_storey(z_range: tuple[float, float], floors: npt.NDArray[np.float64]) -> bool:
    """Whether a body spanning ``z_range`` [m] reaches over a storey floor above its base.

    >>> crosses_storey((0.0, 4.0), np.array([0.0, 3.0])), crosses_storey((0.0, 2.9), np.array([0.0, 3.0]))
    (True, False)
    """
    low, high = z_range
    return bool(np.any((floors > low + FLOOR_TOLERANCE) & (floors < high)))


def _mesh_into(
    meshes: dict[str, Mesh],
    ifc: ifcopenshell.file,
    elements: list[ifcopenshell.entity_instance],
    threads: int,
    kernel: Kernel,
    booleans: bool,
    report: Callable[[int], None],
) -> None:
    """Add the meshes of ``elements`` that ``kernel`` can build to ``meshes``."""
    _drain(_start(ifc, elements, threads, kernel, booleans), meshes, not booleans, report)


def _start(
    ifc: ifcopenshell.file,
    elements: list[ifcopenshell.entity_instance],
    threads: int,
    kernel: Kernel,
    booleans: bool,
) -> Iterator[Any] | None:
    """The shapes of ``elements`` as they are built, or None for none.

    On two threads or more an initialised iterator is meshing already when this returns. Nothing
    is set up for no elements (settings cost ~1 ms, an iterator 3-7 ms), and at most
    :data:`DIRECT_MAX` of them on one thread are built one by one when drained: the same meshes
    (compared on every shared model, ``tests/bim/test_shapes.py``) without the iterator's set-up
    (AC22-CurtainWall's faceted room and door: 1.4 ms against 4.1 ms). Not beyond: a body that
    fails costs ``create_shape`` more than it costs an iterator (xbim House's 124 doors).
    """
    if not elements:
        return None
    settings = geometry_settings(booleans=booleans)
    if threads == 1 and len(elements) <= DIRECT_MAX:
        return _one_by_one(settings, elements, kernel)
    iterator = ifcopenshell.geom.iterator(settings, ifc, threads, include=elements, geometry_library=kernel)
    return _iterated(iterator, ifc) if iterator.initialize() else None


def _one_by_one(
    settings: ifcopenshell.geom.settings, elements: list[ifcopenshell.entity_instance], kernel: Kernel
) -> Iterator[Any]:
    """The shape of each element that ``kernel`` can build, skipping those it cannot (as the iterator does)."""
    for element in elements:
        try:
            yield ifcopenshell.geom.create_shape(settings, element, geometry_library=kernel)
        except RuntimeError:
            continue


def _iterated(iterator: ifcopenshell.geom.iterator, ifc: ifcopenshell.file) -> Iterator[Any]:
    """The shapes of an initialised iterator (it holds one at least), ``ifc`` alive until the last.

    ifcopenshell 0.9's ``geom.iterator`` keeps no reference to the file it meshes (its
    ``__init__`` stores the class ``file``, not the object), while its threads read the parsed
    file: were the caller's last reference dropped, the file would be freed under them. This
    generator's frame holds it as long as the iterator can still run.
    """
    while True:
        yield iterator.get()
        if not iterator.next():
            break
    del iterator, ifc  # the iterator's threads are done: now the file may go


def _drain(
    shapes: Iterator[Any] | None,
    meshes: dict[str, Mesh],
    unclipped: bool,
    report: Callable[[int], None],
) -> None:
    """Add every shape built to ``meshes``."""
    for shape in shapes or ():
        geometry = shape.geometry
        verts = np.asarray(geometry.verts, dtype=np.float64).reshape(-1, 3)
        faces = np.asarray(geometry.faces, dtype=np.int64).reshape(-1, 3)
        if len(verts):
            meshes[shape.guid] = Mesh(verts, faces, unclipped)
        report(len(meshes))
