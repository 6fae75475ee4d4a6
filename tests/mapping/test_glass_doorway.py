"""Issue 22, item 4: a door in a glass partition is as drivable as one in an opaque wall.

The glass margin (``CostmapConfig.glass_margin``) keeps the robot 0.516 m from glass the lidar
cannot see; on a 1.0 m door set in glass it used to close the opening, so a meeting room whose
only door stands in an interior glass partition was unreachable.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import numpy.typing as npt
import pytest

from birs_core.bim.ifc_io import read_building
from birs_core.bim.model import Building
from birs_core.cli import main
from birs_core.mapping.costmap import INSCRIBED_INFLATED_OBSTACLE, CostmapConfig, inflate
from birs_core.mapping.drivable import drivable_building
from birs_core.mapping.grid import OccupancyGrid
from birs_core.mapping.rasterize import rasterize_building
from tests.mapping.synthetic_ifc import glass_door_model

Cost = npt.NDArray[np.uint8]


@pytest.fixture(scope="module", params=["IfcWall", "IfcCurtainWall"])
def model(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("glass_door") / f"{request.param}.ifc"
    return glass_door_model(path, curtain=request.param == "IfcCurtainWall")


@pytest.fixture(scope="module")
def extracted(model: Path) -> Building:
    return read_building(model)


def _costs(building: Building, glass_margin: float = CostmapConfig().glass_margin) -> tuple[OccupancyGrid, Cost]:
    grid = next(iter(rasterize_building(building).values()))
    return grid, inflate(grid, CostmapConfig(glass_margin=glass_margin)).cost


def _doorway(grid: OccupancyGrid, reach: float) -> tuple[slice, slice]:
    """Rows and columns of D1's opening, ``reach`` [m] either side of the partition's mid-plane."""
    (ix0, iy0), (ix1, iy1) = grid.world_to_cell([(2.0, 2.05 - reach), (3.0, 2.05 + reach)])
    return slice(int(iy0), int(iy1) + 1), slice(int(ix0), int(ix1))


def test_the_doorway_costs_as_if_the_glass_were_opaque(extracted: Building) -> None:
    grid, cost = _costs(extracted)
    _, opaque = _costs(extracted, glass_margin=0.0)  # every wall as the lidar sees it
    rows, cols = _doorway(grid, 0.7)
    assert np.array_equal(cost[rows, cols], opaque[rows, cols])
    free = cost[grid.world_to_cell((2.5, 2.05))[1], cols] < INSCRIBED_INFLATED_OBSTACLE
    assert np.count_nonzero(free) * grid.resolution >= 0.5  # 1.0 m less the robot's 0.216 m twice


def test_a_door_in_glass_leaves_the_robot_as_much_room_as_a_door_in_an_opaque_wall(
    extracted: Building,
) -> None:
    grid, cost = _costs(extracted)
    rows, cols = _doorway(grid, 0.0)
    (ix0, _), (ix1, _) = grid.world_to_cell([(7.0, 2.05), (8.0, 2.05)])
    in_glass = np.count_nonzero(cost[rows, cols] < INSCRIBED_INFLATED_OBSTACLE)
    in_opaque = np.count_nonzero(cost[rows, int(ix0) : int(ix1)] < INSCRIBED_INFLATED_OBSTACLE)
    assert in_glass == in_opaque > 0


def test_the_glass_beside_the_door_keeps_its_margin(extracted: Building) -> None:
    grid, cost = _costs(extracted)
    ix, iy = grid.world_to_cell((1.0, 2.0 - 0.4))  # 0.4 m from the glass, away from the door
    assert cost[iy, ix] >= INSCRIBED_INFLATED_OBSTACLE
    ix, iy = grid.world_to_cell((9.0, 2.0 - 0.4))  # as far from the opaque wall: drivable
    assert cost[iy, ix] < INSCRIBED_INFLATED_OBSTACLE


def test_the_door_in_glass_stays_on_the_topological_map(extracted: Building) -> None:
    checked = drivable_building(extracted)
    door = next(d for d in checked.building.doors if d.name == "D1")
    assert len(door.connects) == 2
    assert not any("D1" in w for w in checked.warnings)


def test_birs_simulate_drives_into_the_meeting_room_through_the_glass_door(
    model: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["plan", str(model), "--from", "Corridor", "--to", "Meeting", "--json"]) == 0
    plan = json.loads(capsys.readouterr().out)
    assert plan["rooms"] == ["Corridor", "Meeting"]
    code = main(["simulate", str(model), "--from", "Corridor", "--to", "Meeting", "--speed", "max", "--json"])
    report = json.loads(capsys.readouterr().out)
    assert code == 0 and report["reached"] is True, report["message"]
