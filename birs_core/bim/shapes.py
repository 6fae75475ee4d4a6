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
clippings pass 0 reads, pass 2 does not run at all.

ifcopenshell's own ``hybrid-cgal-simple-opencascade`` falls back per element but is slower, as it
sets up both kernels for every element. Pass 1 runs on one thread: its elements are so cheap that
the iterator's threads cost more than they save (Office_A: 0.16 s CPU on one thread, 0.7-1.0 s
on two); the Open CASCADE passes use ``threads``.
"""

from __future__ import annotations

import multiprocessing
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from typing import Literal

import ifcopenshell
import ifcopenshell.geom
import numpy as np
import numpy.typing as npt
from shapely.geometry import MultiPolygon, Polygon

from birs_core.bim.geometry import mesh_footprint
from birs_core.bim.sweeps import sweep_bodies

Kernel = Literal["cgal-simple", "opencascade"]
FAST_KERNEL: Kernel = "cgal-simple"
EXACT_KERNEL: Kernel = "opencascade"
FAST_THREADS = 1  # cgal-simple's elements take ~0.3 ms each: threads cost more than they save (profiled)
FLOOR_TOLERANCE = 0.05  # a storey floor this far above a body's base is a floor above it [m]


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
        """Lowest and highest point [m]."""
        return float(self.verts[:, 2].min()), float(self.verts[:, 2].max())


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
    chosen = [e for e in elements if getattr(e, "Representation", None) is not None]
    ids = [str(e.get_argument(0)) for e in chosen]  # GlobalId by position (IfcRoot): 4x faster than by name
    total = len(chosen)
    meshes: dict[str, Mesh] = {}
    threads = threads or multiprocessing.cpu_count()

    def report(done: int) -> None:
        if progress is not None:
            progress(done, total)

    for gid, sweep in (sweep_bodies(ifc, chosen) if sweeps else {}).items():
        meshes[gid] = Mesh(sweep.verts, NO_FACES, sweep.unclipped, sweep.footprint)
    if meshes:
        report(len(meshes))
    fast = [(e, gid) for e, gid in zip(chosen, ids, strict=True) if gid not in meshes]
    _mesh_into(meshes, ifc, [e for e, _ in fast], FAST_THREADS, FAST_KERNEL, True, report)
    rest = [e for e, gid in fast if gid not in meshes]
    _mesh_into(meshes, ifc, rest, threads, EXACT_KERNEL, False, report)
    floors = np.asarray(storey_elevations, dtype=np.float64)
    refine = [e for e, gid in zip(chosen, ids, strict=True) if _too_high(meshes.get(gid), floors)]
    exact: dict[str, Mesh] = {}
    _mesh_into(exact, ifc, refine, threads, EXACT_KERNEL, True, lambda _: None)
    meshes.update(exact)
    return meshes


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
    """Add the meshes of ``elements`` that ``kernel`` can build to ``meshes``.

    Nothing is set up for no elements: settings cost ~1 ms, an iterator ~7 ms.
    """
    if not elements:
        return
    settings = geometry_settings(booleans=booleans)
    unclipped = not booleans
    iterator = ifcopenshell.geom.iterator(settings, ifc, threads, include=elements, geometry_library=kernel)
    if not iterator.initialize():
        return
    while True:
        shape = iterator.get()
        geometry = shape.geometry
        verts = np.asarray(geometry.verts, dtype=np.float64).reshape(-1, 3)
        faces = np.asarray(geometry.faces, dtype=np.int64).reshape(-1, 3)
        if len(verts):
            meshes[shape.guid] = Mesh(verts, faces, unclipped)
        report(len(meshes))
        if not iterator.next():
            break
