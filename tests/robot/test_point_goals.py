"""A goal given as a point (robot/point_goals.py): the room whose footprint holds it, or why none does."""

from __future__ import annotations

import math
from functools import cache

import pytest

from birs_core.mapping.rasterize import rasterize_building
from birs_core.robot.errors import CommandError
from birs_core.robot.point_goals import room_holding
from birs_core.robot.storey_map import StoreyMap, storey_map
from tests.conftest import sample_building


@cache
def _ground() -> StoreyMap:
    building = sample_building()
    storey = next(s.storey for s in building.spaces if s.display_name == "SALLE 103")
    assert storey is not None
    return storey_map(building, rasterize_building(building), storey)


def test_a_point_anywhere_inside_a_room_is_that_room() -> None:
    salle = next(s for s in _ground().spaces if s.display_name == "SALLE 103")
    x, y = float(salle.center[0]), float(salle.center[1])
    assert room_holding(_ground(), x, y).display_name == "SALLE 103"
    assert room_holding(_ground(), x + 1.5, y - 1.0).display_name == "SALLE 103"


@pytest.mark.parametrize(
    ("x", "y", "fragment", "field"),
    [
        (math.nan, 10.0, "x: nan is not a finite number", "x"),
        (10.0, math.inf, "y: inf is not a finite number", "y"),
        (500.0, 10.0, "x: 500.0 m is outside the building's map", "x"),
    ],
)
def test_a_point_not_finite_or_off_the_map_is_refused_naming_the_coordinate(
    x: float, y: float, fragment: str, field: str
) -> None:
    with pytest.raises(CommandError, match=fragment.replace("(", r"\(")) as refused:
        room_holding(_ground(), x, y)
    assert refused.value.field == field


def test_a_point_in_no_room_is_refused_naming_the_nearest_room() -> None:
    grid = _ground().grid
    x, y = float(grid.origin[0]) + 0.1, float(grid.origin[1]) + 0.1  # the map's margin, beyond the walls
    with pytest.raises(CommandError, match=r"is in no room of storey .* \(nearest: [A-Z].*, \d+\.\d\d m away\)"):
        room_holding(_ground(), x, y)
