"""A pass of a few elements is meshed one by one, without an iterator: the meshes must not change."""

from __future__ import annotations

import ifcopenshell
import numpy as np
import pytest

from birs_core.bim import shapes
from birs_core.bim.ifc_io import VERTICAL_CLASSES, WALL_CLASSES
from tests.conftest import SHARED_MODELS, shared_model

CLASSES = ("IfcSpace", *WALL_CLASSES, "IfcCurtainWall", "IfcDoor", "IfcOpeningElement", *VERTICAL_CLASSES)


def _meshed(
    ifc: ifcopenshell.file,
    elements: list[ifcopenshell.entity_instance],
    kernel: shapes.Kernel,
    booleans: bool,
) -> dict[str, shapes.Mesh]:
    meshes: dict[str, shapes.Mesh] = {}
    shapes._drain(shapes._start(ifc, elements, 1, kernel, booleans), meshes, not booleans, lambda _: None)
    return meshes


@pytest.mark.parametrize("name", SHARED_MODELS)
@pytest.mark.parametrize(("kernel", "booleans"), [(shapes.FAST_KERNEL, True), (shapes.EXACT_KERNEL, False)])
def test_a_few_elements_meshed_one_by_one_are_the_meshes_an_iterator_makes(
    name: str, kernel: shapes.Kernel, booleans: bool, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The first bodies the sweeps leave to meshing (and one without a body) on every shared model."""
    ifc = ifcopenshell.open(str(shared_model(name)))
    elements = [e for cls in CLASSES for e in ifc.by_type(cls) if e.Representation is not None]
    swept = shapes.sweep_bodies(ifc, elements)
    few = [e for e in elements if e.GlobalId not in swept][: shapes.DIRECT_MAX - 1]
    few += ifc.by_type("IfcBuildingStorey")[:1]  # no body: skipped either way
    direct = _meshed(ifc, few, kernel, booleans)
    monkeypatch.setattr(shapes, "DIRECT_MAX", 0)  # an iterator, as for more elements
    iterated = _meshed(ifc, few, kernel, booleans)
    assert direct.keys() == iterated.keys()
    for gid, mesh in iterated.items():
        assert np.array_equal(direct[gid].verts, mesh.verts), gid
        assert np.array_equal(direct[gid].faces, mesh.faces), gid
        assert direct[gid].unclipped == mesh.unclipped


def test_only_a_small_pass_on_one_thread_skips_the_iterator() -> None:
    ifc = ifcopenshell.open(str(shared_model("smallhouse_revit2016.ifc")))
    elements = [e for cls in CLASSES for e in ifc.by_type(cls) if e.Representation is not None]
    assert len(elements) > shapes.DIRECT_MAX
    assert shapes._start(ifc, [], 1, shapes.FAST_KERNEL, True) is None
    for few, threads, way in (
        (elements[: shapes.DIRECT_MAX], 1, "_one_by_one"),
        (elements, 1, "_iterated"),
        (elements[:2], 2, "_iterated"),
    ):
        started = shapes._start(ifc, few, threads, shapes.FAST_KERNEL, True)
        assert started is not None and started.__name__ == way, (len(few), threads)
