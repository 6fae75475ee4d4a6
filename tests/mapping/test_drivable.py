"""Only doors and passages the robot can drive reach the planner (``mapping.drivable``).

The synthetic model (``synthetic_ifc.drivability_model``) has the two defects real exports
show: a footprint poking through a wall (a "passage" where there is none) and a room cut by a
partition with its centre in the piece its door does not reach.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import pytest
from shapely.geometry import Point

from birs_core.bim.ifc_io import read_building
from birs_core.bim.model import Building
from birs_core.cli import main
from birs_core.mapping.costmap import CostmapConfig
from birs_core.mapping.drivable import DrivabilityConfig, check_drivable, drivable_building
from birs_core.mapping.errors import MapConfigError
from birs_core.mapping.rasterize import rasterize_building, storey_doors
from tests.conftest import sample_building
from tests.mapping.buildings import GROUND
from tests.mapping.synthetic_ifc import drivability_model


@pytest.fixture(scope="module")
def model(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return drivability_model(tmp_path_factory.mktemp("drivable") / "drivable.ifc")


@pytest.fixture(scope="module")
def extracted(model: Path) -> Building:
    return read_building(model)


def space_id(building: Building, name: str) -> str:
    return next(s.global_id for s in building.spaces if s.name == name)


def test_the_extraction_sees_a_passage_through_the_wall_and_a_centre_in_the_closet(
    extracted: Building,
) -> None:
    """The defects as the building model has them, before the check."""
    b, c = space_id(extracted, "B"), space_id(extracted, "C")
    assert [p.spaces for p in extracted.passages] == [tuple(sorted((b, c)))]
    assert extracted.space(b).center[0] > 5.05  # in the piece the door does not reach


def test_a_passage_along_a_wall_is_removed_with_a_warning_naming_it(extracted: Building) -> None:
    checked = drivable_building(extracted)
    assert checked.building.passages == ()
    assert any(w.startswith("passage between ") and "B" in w and "C" in w for w in checked.warnings)
    assert set(checked.warnings) <= set(checked.building.warnings)


def test_a_split_room_keeps_its_node_on_the_floor_its_door_reaches(extracted: Building) -> None:
    checked = drivable_building(extracted).building
    b = space_id(checked, "B")
    x, y = checked.space(b).center
    assert 4.1 < x < 4.95 and 0.0 < y < 4.0
    assert checked.space(b).footprint.contains(Point(x, y))
    door = next(d for d in checked.doors if d.name == "D1")
    assert set(door.connects) == {space_id(checked, "A"), b}


def test_a_door_too_narrow_for_the_robot_leaves_the_topological_map(extracted: Building) -> None:
    grids = rasterize_building(extracted)
    jackal = DrivabilityConfig()
    one_metre_robot = DrivabilityConfig(
        costmap=CostmapConfig(footprint_length=1.0, footprint_width=1.0, inflation_radius=1.0)
    )
    assert len(check_drivable(extracted, grids, jackal).building.doors[0].connects) == 2
    narrow = check_drivable(extracted, grids, one_metre_robot)
    assert narrow.building.doors[0].connects == ()
    assert any(w.startswith("door D1 [") for w in narrow.warnings)


def test_every_opening_of_the_sample_building_is_drivable() -> None:
    building = sample_building()
    checked = drivable_building(building)
    assert checked.warnings == ()
    assert checked.building == building


@pytest.mark.parametrize(
    "field",
    [{"lethal_threshold": 0}, {"snap_radius": -1.0}, {"local_radius": float("nan")}, {"min_side_cells": 0}],
)
def test_drivability_config_rejects_nonsense(field: dict[str, float]) -> None:
    with pytest.raises(MapConfigError):
        DrivabilityConfig(**field)  # type: ignore[arg-type]


def test_birs_plan_refuses_the_route_through_the_wall_and_says_why(
    model: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["plan", str(model), "--from", "A", "--to", "C"]) == 2
    err = capsys.readouterr().err
    assert "birs: warning: passage between" in err
    assert "no path from A to C" in err


def test_birs_simulate_drives_the_route_birs_plan_returns_into_the_split_room(
    model: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["simulate", str(model), "--from", "A", "--to", "B", "--speed", "max", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["reached"] is True


def test_birs_map_draws_the_map_of_the_checked_building(
    model: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["map", str(model), "-o", str(tmp_path), "--resolution", "0.1"]) == 0
    assert "removed from the topological map" in capsys.readouterr().err
    assert (tmp_path / "Ground.yaml").is_file()


def test_a_door_filed_under_another_storey_is_cut_and_judged_on_the_storey_of_its_spaces(
    building: Building,
) -> None:
    """xbim House files a ground-floor door under the floor above; its spaces decide its map."""
    misfiled = dataclasses.replace(
        building,
        doors=tuple(
            dataclasses.replace(d, storey="storey-empty") if d.global_id == "D1" else d
            for d in building.doors
        ),
    )
    assert "D1" in {d.global_id for d in storey_doors(misfiled, misfiled.storey(GROUND))}
    checked = drivable_building(misfiled)
    assert checked.warnings == ()
    assert set(checked.building.doors[1].connects) == {"A", "B1"}
