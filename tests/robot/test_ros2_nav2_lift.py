"""``birs robot --drive nav2 --nav2-action follow_waypoints`` across storeys: Nav2 drives each storey, BIRS the lift.

From CORRIDOR EST to COULOIR ETAGE on "1er étage": the first storey's waypoints go to the tests'
own FollowWaypoints server (``tests/robot/nav2_server.py``), which drives ``birs ros2-sim
--lift-delay 2`` to the lift; BIRS waits there (``waiting_lift``), the simulator carries the robot,
the test sends ``cmd/lift_done``; BIRS republishes ``/map``, publishes ``/initialpose`` at the exit,
and hands the upper storey's waypoints to Nav2 as a second goal, which arrives. Real rclpy over
Fast DDS on a random ROS domain, loopback only.
"""

from __future__ import annotations

import math
import time

import pytest

pytest.importorskip("rclpy", reason="the ros2 extra is not installed")
pytest.importorskip("nav2_msgs", reason="nav2_msgs is not built: bash scripts/setup.sh")

from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped
from rclpy.qos import qos_profile_sensor_data
from std_msgs.msg import String

from birs_core.protocol import messages as msg
from birs_core.robot import ros2_convert as conv
from birs_core.robot.ros2_graph import LATCHED
from tests.conftest import sample_building
from tests.gui.processes import free_port
from tests.robot.harness import put, room_centre
from tests.robot.nav2_server import FakeNav2
from tests.robot.ros2_harness import Peer, SimProcess, in_domain, random_domain, robot_on_sim

pytestmark = [pytest.mark.slow, pytest.mark.timeout(900)]

RID = "t-nav2-lift"
START, GOAL, UPPER = "CORRIDOR EST", "COULOIR ETAGE", "1er étage"


def test_follow_waypoints_drives_each_storey_and_birs_rides_the_lift_between(tmp_path_factory: pytest.TempPathFactory) -> None:
    folder = tmp_path_factory.mktemp("nav2lift")
    domain = random_domain()
    upper = next(s.global_id for s in sample_building().storeys if s.name == UPPER)
    sim = SimProcess(domain, START, folder / "sim.log", "--lift-delay", "2")
    with in_domain(domain):
        nav2 = FakeNav2()
        observer = Peer("birs_test_nav2_lift_observer")
        truth = observer.listen(PoseStamped, "/birs/truth", qos_profile_sensor_data)
        truth_storey = observer.listen(String, "/birs/truth_storey", LATCHED)
        initial = observer.listen(PoseWithCovarianceStamped, "/initialpose")
        extra = ("--drive", "nav2", "--nav2-action", "follow_waypoints")
        try:
            with robot_on_sim(sim, truth, free_port(), folder / "site.json", RID, START, *extra) as up:
                up.status.wait_for(lambda s: s["t"] > 0.0, 60.0)
                goal = room_centre(up.session, RID, GOAL)
                put(up.session, RID, "goal", {"v": msg.VERSION, "to": GOAL, "id": "up"})
                up.status.wait_for(lambda s: s["state"] == "waiting_lift", 300.0)
                assert [kind for kind, _ in nav2.goals] == ["follow_waypoints"]  # one goal for the storey
                truth_storey.wait_for(lambda m: m.data == upper, 60.0)
                put(up.session, RID, "lift_done", {"v": msg.VERSION, "id": "ride"})
                changed = up.events.wait_for(lambda e: e["kind"] == "storey_changed", 30.0)
                assert changed["id"] == "ride"
                exit_pose = initial.wait_for(lambda m: True, 30.0)
                end = up.status.wait_for(lambda s: s["state"] in ("arrived", "failed") and s["goal_id"] == "up", 300.0)
                assert end["state"] == "arrived", end["message"]
                time.sleep(0.5)
                x, y, _ = conv.pose_stamped_from_msg(truth.snapshot()[-1][1])[2]
        finally:
            observer.close()
            nav2.close()
    assert [kind for kind, _ in nav2.goals] == ["follow_waypoints", "follow_waypoints"]
    second = nav2.goals[1][1]
    assert math.dist(second[-1][1][:2], goal) < 0.3 and all(frame == "map" for frame, _ in second)
    _, frame, exit_xy, _ = conv.pose_cov_from_msg(exit_pose)
    assert frame == "map" and math.dist(second[0][1][:2], exit_xy[:2]) < 10.0  # the upper storey's leg, from the exit
    assert math.hypot(x - goal[0], y - goal[1]) < 0.5
