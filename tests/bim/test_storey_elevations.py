"""Storey elevations read through BIRS's placement cache are ifcopenshell's, bit for bit."""

from __future__ import annotations

import ifcopenshell
import ifcopenshell.util.placement
import pytest

from birs_core.bim.units import length_scale
from tests.conftest import SHARED_MODELS, shared_building, shared_model


@pytest.mark.parametrize("name", SHARED_MODELS)
def test_every_storey_has_the_elevation_ifcopenshell_gives_it(name: str) -> None:
    ifc = ifcopenshell.open(str(shared_model(name)))
    scale = length_scale(ifc)
    expected = {
        str(s.GlobalId): float(ifcopenshell.util.placement.get_storey_elevation(s)) * scale
        for s in ifc.by_type("IfcBuildingStorey")
    }
    found = {s.global_id: s.elevation for s in shared_building(name).storeys}
    assert found == expected
