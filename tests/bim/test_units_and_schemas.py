"""Any length unit and every supported schema give the same building in metres."""

from __future__ import annotations

from pathlib import Path

import pytest

from birs_core.bim.ifc_io import read_building
from tests.bim.tiny_ifc import tiny_model


@pytest.mark.parametrize(
    ("version", "unit"),
    [
        ("IFC4", None),
        ("IFC4", "MILLI"),
        ("IFC4", "CENTI"),
        ("IFC4", "foot"),
        ("IFC4X3", None),
        ("IFC4X3", "MILLI"),
    ],
)
def test_the_same_building_whatever_the_unit_and_schema(
    tmp_path: Path, version: str, unit: str | None
) -> None:
    path = tmp_path / "tiny.ifc"
    tiny_model(version, unit).write(str(path))
    building = read_building(path)
    assert building.schema.startswith(version)
    first = next(s for s in building.spaces if s.name == "S0")
    assert first.footprint.bounds == pytest.approx((0.0, 0.2, 3.0, 3.2), abs=1e-6)
    assert first.area_m2 == pytest.approx(9.0)
    assert first.center == pytest.approx((1.5, 1.7), abs=1e-3)
    (wall,) = building.walls
    assert wall.footprint.bounds == pytest.approx((0.0, 0.0, 4.0, 0.2), abs=1e-6)
    assert (wall.z_min, wall.z_max) == pytest.approx((0.0, 3.0))
    assert wall.global_id in first.walls  # the wall runs along the space's south edge
