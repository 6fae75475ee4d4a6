"""Stairs meshed on ifcopenshell's threads while the read goes on (``shapes.Triangulation``).

The meshes must be the ones :func:`triangulate` makes, and a read that fails while they are
being made must end cleanly: the same one-line error, the file still usable, nothing left running.
"""

from __future__ import annotations

import gc
import os
import weakref
from pathlib import Path
from typing import Any

import ifcopenshell
import ifcopenshell.api
import ifcopenshell.geom
import numpy as np
import pytest

from birs_core.bim import shapes
from birs_core.bim.errors import IfcImportError
from birs_core.bim.ifc_io import VERTICAL_CLASSES, read_building
from birs_core.bim.options import ExtractOptions
from birs_core.bim.shapes import Triangulation, faces_to_mesh, triangulate
from tests.bim.tiny_ifc import body_context, tiny_model
from tests.conftest import shared_model


def _threads() -> int:
    return len(os.listdir("/proc/self/task"))


@pytest.mark.parametrize("name", ["Duplex_A_20110907.ifc", "Office_A_20110811.ifc"])
def test_stairs_meshed_in_the_background_are_the_meshes_triangulate_makes(name: str) -> None:
    ifc = ifcopenshell.open(str(shared_model(name)))
    stairs = [e for cls in (*VERTICAL_CLASSES, "IfcRailing") for e in ifc.by_type(cls)]
    expected = triangulate(ifc, stairs, storey_elevations=(0.0, 3.0))
    found = Triangulation(ifc, stairs, 0, None, (0.0, 3.0), background=True).meshes()
    assert found.keys() == expected.keys() and len(found) > 5
    for gid, mesh in expected.items():
        assert np.array_equal(found[gid].verts, mesh.verts), gid
        assert np.array_equal(found[gid].faces, mesh.faces), gid
        assert found[gid].footprint.equals(mesh.footprint), gid


def test_closing_a_triangulation_keeps_what_it_meshed() -> None:
    ifc = ifcopenshell.open(str(shared_model("Duplex_A_20110907.ifc")))
    railings = ifc.by_type("IfcRailing")
    triangulation = Triangulation(ifc, railings, 2, None, (), background=True)
    triangulation.close()
    assert triangulation.meshes().keys() == triangulate(ifc, railings).keys()


def _stair_without_rooms(path: Path) -> None:
    """The tiny model with its rooms' bodies left out and a stair of triangles (meshed, not swept)."""
    ifc = tiny_model(space_bodies=(False, False))
    body = body_context(ifc)
    stair = ifcopenshell.api.run("root.create_entity", ifc, ifc_class="IfcStair", name="Stair")
    ifcopenshell.api.run("geometry.edit_object_placement", ifc, product=stair, matrix=np.eye(4))
    box = [(0, 0, 0), (1, 0, 0), (1, 2, 0), (0, 2, 0), (0, 0, 3), (1, 0, 3), (1, 2, 3), (0, 2, 3)]
    faces = [(0, 3, 2, 1), (4, 5, 6, 7), (0, 1, 5, 4), (1, 2, 6, 5), (2, 3, 7, 6), (3, 0, 4, 7)]
    rep = ifcopenshell.api.run(
        "geometry.add_mesh_representation", ifc, context=body, vertices=[box], faces=[faces]
    )
    ifcopenshell.api.run("geometry.assign_representation", ifc, product=stair, representation=rep)
    storey = ifc.by_type("IfcBuildingStorey")[0]
    ifcopenshell.api.run("spatial.assign_container", ifc, relating_structure=storey, products=[stair])
    ifc.write(str(path))


def test_a_read_that_fails_while_the_stairs_are_meshed_ends_cleanly(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(shapes, "BACKGROUND_MIN_FACES", 1)  # its six faces go to the background too
    path = tmp_path / "stair_without_rooms.ifc"
    _stair_without_rooms(path)
    read_building(shared_model("Duplex_A_20110907.ifc"))  # any pool a read keeps is there before
    before = _threads()
    for _ in range(3):
        with pytest.raises(IfcImportError, match="none of the 2 IfcSpace elements has usable geometry"):
            read_building(path)
    assert _threads() == before


def test_faces_to_mesh_counts_the_faces_of_face_sets_directly_and_through_a_mapped_item() -> None:
    ifc = tiny_model()
    body = body_context(ifc)
    box = [(0, 0, 0), (1, 0, 0), (1, 2, 0), (0, 2, 0), (0, 0, 3), (1, 0, 3), (1, 2, 3), (0, 2, 3)]
    quads = [(0, 3, 2, 1), (4, 5, 6, 7), (0, 1, 5, 4), (1, 2, 6, 5), (2, 3, 7, 6), (3, 0, 4, 7)]
    rep = ifcopenshell.api.run(
        "geometry.add_mesh_representation", ifc, context=body, vertices=[box], faces=[quads]
    )
    stair = ifcopenshell.api.run("root.create_entity", ifc, ifc_class="IfcStair", name="Stair")
    ifcopenshell.api.run("geometry.assign_representation", ifc, product=stair, representation=rep)
    origin = ifc.createIfcAxis2Placement3D(ifc.createIfcCartesianPoint((0.0, 0.0, 0.0)))
    mapped = ifc.createIfcMappedItem(
        ifc.createIfcRepresentationMap(origin, rep),
        ifc.createIfcCartesianTransformationOperator3D(
            None, None, ifc.createIfcCartesianPoint((0.0, 0.0, 0.0))
        ),
    )
    flight = ifcopenshell.api.run("root.create_entity", ifc, ifc_class="IfcStairFlight", name="Flight")
    flight.Representation = ifc.createIfcProductDefinitionShape(
        None, None, [ifc.createIfcShapeRepresentation(body, "Body", "MappedRepresentation", [mapped, mapped])]
    )
    walls = ifc.by_type("IfcWall")  # an extrusion: nothing to triangulate
    assert faces_to_mesh([stair]) == 6
    assert faces_to_mesh([flight]) == 12
    assert faces_to_mesh([stair, flight, *walls]) == 18
    assert faces_to_mesh(walls) == 0


class _Converters:
    """ifcopenshell's converters of a file in use at once, and the most there ever were."""

    def __init__(self) -> None:
        self.live = 0
        self.most = 0

    def start(self) -> None:
        self.live += 1
        self.most = max(self.most, self.live)

    def stop(self) -> None:
        self.live -= 1


def _count_converters(monkeypatch: pytest.MonkeyPatch) -> _Converters:
    """Count iterators from construction to their last shape, and ``create_shape`` calls while they run."""
    converters = _Converters()
    plain_iterator, plain_create_shape = ifcopenshell.geom.iterator, ifcopenshell.geom.create_shape

    class Iterator(plain_iterator):  # type: ignore[misc,valid-type]
        def __init__(self, *args: Any, **kwargs: Any) -> None:
            converters.start()
            self._running = True
            super().__init__(*args, **kwargs)

        def _done(self) -> None:
            if self._running:
                self._running = False
                converters.stop()

        def initialize(self) -> bool:
            ready = bool(super().initialize())
            if not ready:
                self._done()
            return ready

        def next(self) -> bool:
            more = bool(super().next())
            if not more:
                self._done()
            return more

    def create_shape(*args: Any, **kwargs: Any) -> Any:
        converters.start()
        try:
            return plain_create_shape(*args, **kwargs)
        finally:
            converters.stop()

    monkeypatch.setattr(ifcopenshell.geom, "iterator", Iterator)
    monkeypatch.setattr(ifcopenshell.geom, "create_shape", create_shape)
    return converters


@pytest.mark.parametrize("name", ["Duplex_A_20110907.ifc", "xbim_House_broken_door_geometry.ifc"])
def test_a_read_never_runs_two_converters_of_its_file_at_once(
    name: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The stairs meshed on ifcopenshell's threads overlap the read's Python, not its other meshing.

    Duplex_A's stairs go to the background (1 176 faces); xbim House's doors fail and are meshed
    again, through their openings, while they ran before.
    """
    converters = _count_converters(monkeypatch)
    building = read_building(shared_model(name), ExtractOptions(threads=2))
    assert building.walls and converters.live == 0
    assert converters.most == 1


def test_an_iterator_keeps_the_file_it_meshes_alive() -> None:
    """ifcopenshell 0.9's iterator holds no reference to its file: the shapes being drained do."""
    ifc = ifcopenshell.open(str(shared_model("Duplex_A_20110907.ifc")))
    railings = [e for e in ifc.by_type("IfcRailing") if isinstance(e, ifcopenshell.entity_instance)]
    shapes_ = shapes._start(ifc, railings, 2, shapes.FAST_KERNEL, True)
    alive = weakref.ref(ifc)
    del ifc, railings
    gc.collect()
    assert alive() is not None
    assert shapes_ is not None and sum(1 for _ in shapes_) > 0
    del shapes_
    gc.collect()
    assert alive() is None
