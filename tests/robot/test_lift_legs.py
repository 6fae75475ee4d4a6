"""A path across storeys cut into one leg per storey (robot/lift.py), on the two-storey sample building."""

from __future__ import annotations

import datetime as dt
import json
import math
from pathlib import Path

import pytest

from birs_core.bim.rooms import resolve_space
from birs_core.robot.config import RobotConfig
from birs_core.robot.errors import CommandError, RobotError
from birs_core.robot.lift import LiftWait, change_from_json, exit_pose, lift_message, storey_legs
from birs_core.robot.service import MissionService, plan_goal, weigh_site
from birs_core.topology.export import storey_change_to_json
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


def test_a_storey_change_survives_its_json_document_as_the_status_and_ros_carry_it() -> None:
    (change,) = _best("CORRIDOR EST", "COULOIR ETAGE").storey_changes
    assert change_from_json(json.loads(json.dumps(storey_change_to_json(change)))) == change


@pytest.mark.parametrize(
    ("edit", "field"),
    [
        ({"step": -1}, "step"),
        ({"step": True}, "step"),
        ({"kind": 3}, "kind"),
        ({"to_storey": ["x"]}, "to_storey"),
        ({"leave": [1.0]}, "leave"),
        ({"enter": [1.0, float("nan")]}, "enter"),
        ({"leave": [10**400, 0]}, "leave"),
        ({"leave": "38.6, 22.3"}, "leave"),
    ],
)
def test_a_bad_storey_change_document_is_refused_naming_its_field(edit: dict[str, object], field: str) -> None:
    (change,) = _best("CORRIDOR EST", "COULOIR ETAGE").storey_changes
    with pytest.raises(RobotError, match=f"storey change: {field} must be"):
        change_from_json({**storey_change_to_json(change), **edit})


def test_the_lift_exit_faces_as_the_robot_did_turned_by_what_its_odometry_saw_in_the_cabin() -> None:
    (change,) = _best("CORRIDOR EST", "COULOIR ETAGE").storey_changes
    wait = LiftWait(change, since=30.0, heading=1.0, odometry_yaw=-0.25)
    assert exit_pose(wait, -0.25) == (change.leave[0], change.leave[1], 1.0)  # not turned
    assert exit_pose(wait, -0.25 + math.pi / 2)[2] == pytest.approx(1.0 + math.pi / 2)
    assert not wait.due(31.9, 2.0) and wait.due(32.0, 2.0) and not wait.due(1e9, None)
