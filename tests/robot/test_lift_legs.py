"""A path across storeys cut into one leg per storey (robot/lift.py), on the two-storey sample building."""

from __future__ import annotations

import datetime as dt
from pathlib import Path

import pytest

from birs_core.bim.rooms import resolve_space
from birs_core.robot.config import RobotConfig
from birs_core.robot.errors import CommandError
from birs_core.robot.lift import lift_message, storey_legs
from birs_core.robot.service import MissionService, plan_goal, weigh_site
from birs_core.topology.planner import SemanticPath
from birs_core.topology.weights import WeightsConfig
from tests.conftest import sample_building

DAY = dt.date(2026, 12, 15)


def _best(start: str, goal: str) -> SemanticPath:
    building = sample_building()
    site = weigh_site(building, {}, WeightsConfig(), DAY)
    return plan_goal(site, resolve_space(building, start), resolve_space(building, goal), DAY).best


def test_a_path_by_lift_is_cut_at_the_lift_into_a_ground_leg_and_a_first_storey_leg() -> None:
    path = _best("CORRIDOR OUEST", "COULOIR ETAGE")
    (change,) = path.storey_changes
    ground, upper = storey_legs(path)
    assert (ground.storey, upper.storey) == (change.from_storey, change.to_storey)
    assert ground.arrive_by is None and upper.arrive_by == change
    assert ground.waypoints[0] == path.waypoints[0] and ground.waypoints[-1] == change.enter
    assert upper.waypoints[0] == change.leave and upper.waypoints[-1] == path.rooms[-1].center
    assert len(ground.waypoints) + len(upper.waypoints) == len(path.waypoints) + 1  # leave added
    assert lift_message(change) == "take the robot to 1er étage by lift Ascenseur A" == change.message


def test_a_path_on_one_storey_is_one_leg_with_the_paths_waypoints() -> None:
    path = _best("CORRIDOR OUEST", "ATELIER 107")
    (leg,) = storey_legs(path)
    assert leg.waypoints == path.waypoints and leg.arrive_by is None
    assert leg.storey == path.rooms[0].storey


@pytest.mark.parametrize(("goal", "kind"), [("COULOIR ETAGE", "lift"), ("BUREAU 201", "ramp")])
def test_the_supervisor_is_asked_to_take_the_robot_up_by_lift_and_by_ramp(goal: str, kind: str) -> None:
    (change,) = _best("CORRIDOR EST", goal).storey_changes
    assert change.kind == kind
    assert lift_message(change).startswith(f"take the robot to 1er étage by {kind} ")


def test_a_goal_across_storeys_from_a_room_off_the_robots_storey_is_refused(tmp_path: Path) -> None:
    service = MissionService(RobotConfig(start_room="CORRIDOR EST", site=tmp_path / "site.json"))
    try:
        with pytest.raises(CommandError, match="COULOIR ETAGE is not on the robot's storey") as refused:
            service.goal({"v": 1, "to": "CORRIDOR OUEST", "from": "COULOIR ETAGE"})
        assert refused.value.field == "from"
        service.goal({"v": 1, "to": "COULOIR ETAGE"})  # from where it stands: accepted
    finally:
        service.close()
