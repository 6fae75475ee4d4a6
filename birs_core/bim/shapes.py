"""Triangulate the IFC elements BIRS needs, in parallel, in world coordinates [m].

Only the listed elements are meshed, and without opening subtractions: a footprint does not
need the holes of windows and doors (door openings are cleared by the metric map from the
doors themselves), and the booleans are what makes a naive full iteration slow.
"""

from __future__ import annotations

import multiprocessing
from collections.abc import Callable, Iterable
from dataclasses import dataclass

import ifcopenshell
import ifcopenshell.geom
import numpy as np
import numpy.typing as npt


@dataclass(frozen=True, slots=True, eq=False)
class Mesh:
    """One element's triangulated body: ``verts (V, 3)`` [m] in the world frame, ``faces (F, 3)``."""

    verts: npt.NDArray[np.float64]
    faces: npt.NDArray[np.int64]

    @property
    def z_range(self) -> tuple[float, float]:
        """Lowest and highest point [m]."""
        return float(self.verts[:, 2].min()), float(self.verts[:, 2].max())


def geometry_settings() -> ifcopenshell.geom.settings:
    """World coordinates in metres, triangulated, no opening booleans, no vertex welding.

    Welding costs a third of the meshing time and footprints do not need it: they snap
    coordinates before their union (``geometry.mesh_footprint``).
    """
    settings = ifcopenshell.geom.settings()
    settings.set("use-world-coords", True)
    settings.set("disable-opening-subtractions", True)
    settings.set("weld-vertices", False)
    return settings


def triangulate(
    ifc: ifcopenshell.file,
    elements: Iterable[ifcopenshell.entity_instance],
    threads: int = 0,
    progress: Callable[[int, int], None] | None = None,
) -> dict[str, Mesh]:
    """Mesh ``elements``; returns GlobalId → Mesh for every element whose geometry succeeded.

    Elements without a body, or whose geometry ifcopenshell cannot build, are simply absent: the
    caller decides what a missing shape means for that class.
    """
    chosen = [e for e in elements if getattr(e, "Representation", None) is not None]
    total = len(chosen)
    meshes: dict[str, Mesh] = {}
    if not chosen:
        return meshes
    iterator = ifcopenshell.geom.iterator(
        geometry_settings(), ifc, threads or multiprocessing.cpu_count(), include=chosen
    )
    if not iterator.initialize():
        return meshes
    while True:
        shape = iterator.get()
        geometry = shape.geometry
        verts = np.asarray(geometry.verts, dtype=np.float64).reshape(-1, 3)
        faces = np.asarray(geometry.faces, dtype=np.int64).reshape(-1, 3)
        if len(verts):
            meshes[shape.guid] = Mesh(verts, faces)
        if progress is not None:
            progress(len(meshes), total)
        if not iterator.next():
            break
    return meshes
