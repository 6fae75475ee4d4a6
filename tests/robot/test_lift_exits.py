"""Issue 22, class 5: after a lift ride the next leg starts on the landing's drivable floor.

The building (tests/bim/storeys_ifc.py, :func:`walled_shaft_model`) has its lift shaft as a space on
the ground storey only, its walls on both: on the upper storey the landing door's centre, where the
ride used to leave the robot, lies within the robot's radius of the shaft. Before the fix ``birs
simulate`` stopped there with "the start (6.10, 2.00) m is inside an obstacle". Now the robot waits
and leaves in front of the door, and a leg start where the footprint does not fit (a column there)
moves to the nearest drivable floor with a warning.
"""

from __future__ import annotations

import datetime as dt
import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import pytest

from birs_core.bim.ifc_io import read_building
from birs_core.bim.model import Building
from birs_core.cli import main
from birs_core.mapping.drivable import drivable_building
from birs_core.mapping.grid import OCCUPIED
from birs_core.mapping.rasterize import rasterize_storey
from birs_core.robot.config import RobotConfig
from birs_core.robot.service import MissionService
from birs_core.topology.build import LANDING_STANDOFF, build_hypergraph
from birs_core.topology.planner import PlannerConfig, plan
from birs_core.topology.weights import WeightsConfig, compute_weights
from tests.bim.storeys_ifc import stacked_lift_model, walled_shaft_model

pytestmark = pytest.mark.timeout(300)

SHAFT_INSIDE = (7.2, 2.0)  # [m]


@pytest.fixture(scope="module")
def model(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return walled_shaft_model().write(tmp_path_factory.mktemp("lift_exit") / "shaft.ifc")


@pytest.fixture(scope="module")
def building(model: Path) -> Building:
    return read_building(model)


def test_a_shaft_is_occupied_on_every_storey_it_serves(building: Building) -> None:
    (lift,) = building.verticals
    assert lift.kind == "lift" and len(lift.storeys) == 2
    for storey in lift.storeys:
        grid = rasterize_storey(building, storey)
        ix, iy = grid.world_to_cell(SHAFT_INSIDE)
        assert grid.cells[iy, ix] == OCCUPIED, grid.storey_name


def test_the_doors_into_a_shaft_are_not_judged_by_the_drivability_check(building: Building) -> None:
    checked = drivable_building(building)
    assert checked.warnings == ()
    assert {d.name: len(d.connects) for d in checked.building.doors} == {"D-EG": 2, "D-OG": 2}


def _simulate(model: Path, capsys: pytest.CaptureFixture[str]) -> tuple[dict[str, Any], list[str]]:
    code = main(["simulate", str(model), "--from", "Flur EG", "--to", "Flur OG", "--speed", "max", "--json"])
    captured = capsys.readouterr()
    report = json.loads(captured.out)
    assert code == 0 and report["reached"], report
    assert report["storeys"] == ["Erdgeschoss", "Obergeschoss"] and report["collisions"] == 0
    return report, [line for line in captured.err.splitlines() if line.startswith("birs: warning:")]


def test_the_robot_waits_for_the_lift_and_leaves_it_in_front_of_the_landing_door(building: Building) -> None:
    graph = build_hypergraph(building)
    weights = compute_weights(graph, WeightsConfig(), dt.date(2026, 12, 25))
    ids = {n.display_name: n.global_id for n in graph.nodes}
    (change,) = plan(graph, weights, ids["Flur EG"], ids["Flur OG"], PlannerConfig(alternatives=1)).best.storey_changes
    # the door's centre is (6.1, 2.0) in a 0.2 m wall; the corridors lie west of it
    assert change.enter == pytest.approx((6.1 - 0.1 - LANDING_STANDOFF, 2.0), abs=0.02)
    assert change.leave == pytest.approx(change.enter, abs=0.02)


def test_a_mission_by_lift_arrives_leaving_the_lift_on_the_landings_side(
    model: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    _, warnings = _simulate(model, capsys)
    assert warnings == []  # in front of the door the robot fits: nothing to move


def test_a_leg_start_where_the_robot_does_not_fit_moves_onto_the_floor_with_a_warning(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A column stands where the lift leaves the robot on Obergeschoss: the leg starts beside it."""
    model = walled_shaft_model(column=True).write(tmp_path / "column.ifc")
    _, warnings = _simulate(model, capsys)
    (warning,) = warnings
    assert warning.startswith("birs: warning: the start (5.50, 2.00) m on Obergeschoss lies within the robot's")
    assert "moved 0." in warning and "onto drivable floor at (" in warning


def test_a_mission_by_a_lift_modelled_as_one_space_per_storey_arrives(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Issue 22, class 6: stacked "Lift" spaces with landing doors, no IfcTransportElement."""
    model = stacked_lift_model().write(tmp_path / "stacked.ifc")
    _, warnings = _simulate(model, capsys)
    assert warnings == []


class _Events:
    """A publication sink keeping the events."""

    def __init__(self) -> None:
        self.events: list[Mapping[str, object]] = []

    def publish(self, name: str, message: Mapping[str, object]) -> None:
        if name == "events":
            self.events.append(message)


def test_the_robot_service_moves_the_lift_exit_onto_the_landings_floor_and_says_so(tmp_path: Path) -> None:
    """``birs robot``: the storey_changed event names the move; the mission arrives upstairs."""
    model = walled_shaft_model(column=True).write(tmp_path / "column.ifc")
    service = MissionService(RobotConfig(model=model, start_room="Flur EG", site=tmp_path / "site.json", lift_delay=1.0))
    sink = _Events()
    service.attach(sink)
    try:
        service.goal({"v": 1, "id": "up", "to": "Flur OG"})
        for _ in range(5000):  # 100 s of the drive's clock at most
            service.cycle()
            if any(e["kind"] in ("arrived", "failed") for e in sink.events):
                break
    finally:
        service.close()
    kinds = {str(e["kind"]): e for e in sink.events}
    assert "arrived" in kinds, [e["message"] for e in sink.events]
    message = str(kinds["storey_changed"]["message"])
    assert message.startswith("on Obergeschoss by lift Schacht (simulated lift); the lift exit (5.50, 2.00) m")
    assert "onto drivable floor" in message
