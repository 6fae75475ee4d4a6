"""Issue 22, item 4: a door in a glass partition is as drivable as one in an opaque wall.

The glass margin (``CostmapConfig.glass_margin``) keeps the robot 0.516 m from glass the lidar
cannot see; on a 1.0 m door set in glass it used to close the opening, so a meeting room whose
only door stands in an interior glass partition was unreachable.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from birs_core.bim.ifc_io import read_building
from birs_core.bim.model import Building
from birs_core.cli import main
from birs_core.mapping.costmap import INSCRIBED_INFLATED_OBSTACLE, inflate
from birs_core.mapping.drivable import drivable_building
from birs_core.mapping.rasterize import rasterize_building
from tests.mapping.synthetic_ifc import glass_door_model


@pytest.fixture(scope="module")
def model(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return glass_door_model(tmp_path_factory.mktemp("glass_door") / "glass_door.ifc")


@pytest.fixture(scope="module")
def extracted(model: Path) -> Building:
    return read_building(model)


def _free_width_across(building: Building, x0: float, x1: float, y: float) -> float:
    """How wide [m] the robot's centre may pass along the line ``y`` between ``x0`` and ``x1``."""
    grid = next(iter(rasterize_building(building).values()))
    cost = inflate(grid).cost
    (ix0, iy), (ix1, _) = grid.world_to_cell([(x0, y), (x1, y)])
    return float(np.count_nonzero(cost[iy, ix0:ix1] < INSCRIBED_INFLATED_OBSTACLE)) * grid.resolution


def test_the_partition_is_glass_and_the_office_wall_is_not(extracted: Building) -> None:
    glass = {w.name: w.is_glass for w in extracted.walls}
    assert glass["Glass partition"] is True
    assert glass["Office wall"] is False


def test_a_door_in_glass_leaves_the_robot_as_much_room_as_a_door_in_an_opaque_wall(
    extracted: Building,
) -> None:
    for y in (2.05, 2.3, 1.8, 2.6, 1.5):  # in the opening and on the approach on either side
        in_glass = _free_width_across(extracted, 2.0, 3.0, y)
        in_opaque = _free_width_across(extracted, 7.0, 8.0, y)
        assert in_glass == pytest.approx(in_opaque, abs=0.051)
        assert in_glass >= 0.5


def test_the_glass_beside_the_door_keeps_its_margin(extracted: Building) -> None:
    grid = next(iter(rasterize_building(extracted).values()))
    cost = inflate(grid).cost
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
