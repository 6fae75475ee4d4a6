"""Where a leg's start is put down (navigation/free_floor.py): the point, or the nearest drivable floor."""

from __future__ import annotations

import math

import numpy as np
import pytest

from birs_core.mapping.grid import FREE, OCCUPIED, UNKNOWN, OccupancyGrid
from birs_core.navigation.free_floor import clearance_of, move_onto_floor, nearest_clear
from birs_core.navigation.jackal import JackalConfig

JACKAL = JackalConfig()
CLEAR = clearance_of(JACKAL, 0.05)


def room() -> OccupancyGrid:
    """A 4 m × 3 m room at 5 cm: walls along its border, UNKNOWN beyond the east wall's last column."""
    cells = np.full((60, 80), FREE, dtype=np.int8)
    cells[:2, :] = cells[-2:, :] = cells[:, :2] = cells[:, -3:] = OCCUPIED
    cells[:, -1] = UNKNOWN
    return OccupancyGrid("s", "Room", 0.05, (0.0, 0.0), cells, np.zeros_like(cells, dtype=np.bool_))


def test_a_point_clear_of_every_wall_stays_where_it_is() -> None:
    assert nearest_clear(room(), (2.0, 1.5), CLEAR, 1.0) == (2.0, 1.5)
    assert move_onto_floor(room(), (2.0, 1.5, 0.0), JACKAL, 1.0) == ((2.0, 1.5), None)


def test_a_point_by_a_wall_moves_just_clear_of_it_with_a_warning() -> None:
    (x, y), warning = move_onto_floor(room(), (0.2, 1.5, 0.0), JACKAL, 1.0)
    assert y == pytest.approx(1.5, abs=0.03) and 0.1 + CLEAR <= x <= 0.1 + CLEAR + 0.06
    assert warning is not None and warning.startswith("(0.20, 1.50) m on Room lies within the robot's radius")


@pytest.mark.parametrize(
    "xy",
    [(-5.0, -5.0), (50.0, 1.0), (math.nan, 1.0), (1.5, math.inf)],
    ids=["off-the-map", "far-east", "nan", "inf"],
)
def test_no_floor_within_reach_is_none_and_leaves_the_start_to_the_callers_check(xy: tuple[float, float]) -> None:
    assert nearest_clear(room(), xy, CLEAR, 1.0) is None
    point, warning = move_onto_floor(room(), (*xy, 0.0), JACKAL, 1.0)
    assert point == xy  # the same floats (a NaN too: the tuple compares them by identity first)
    assert warning is None


def test_a_corridor_narrower_than_the_robot_has_no_place_to_put_it() -> None:
    cells = np.full((60, 80), OCCUPIED, dtype=np.int8)
    cells[28:33, :] = FREE  # 25 cm wide
    grid = OccupancyGrid("s", "", 0.05, (0.0, 0.0), cells, np.zeros_like(cells, dtype=np.bool_))
    assert nearest_clear(grid, (2.0, 1.5), CLEAR, 1.0) is None
