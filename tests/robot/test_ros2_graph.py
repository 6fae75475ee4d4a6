"""BIRS in the ROS 2 graph with the simulated drive (``--ros2-graph``): map, rooms, route and estimate over real DDS.

The mission service runs in this process and is stepped by hand; a peer node on the same random
domain (loopback only) subscribes as RViz would.
"""

from __future__ import annotations

import datetime as dt
import time
from collections.abc import Iterator

import numpy as np
import pytest

pytest.importorskip("rclpy", reason="the ros2 extra is not installed")

from geometry_msgs.msg import PoseWithCovarianceStamped
from nav_msgs.msg import OccupancyGrid as GridMsg
from nav_msgs.msg import Path as PathMsg
from visualization_msgs.msg import Marker, MarkerArray

from birs_core.protocol import messages as msg
from birs_core.robot import ros2_convert as conv
from birs_core.robot.config import RobotConfig, Ros2Config
from birs_core.robot.ros2_graph import LATCHED, RosGraph
from birs_core.robot.service import MissionService
from tests.robot.ros2_harness import Peer, in_domain, random_domain, until

pytestmark = pytest.mark.timeout(300)


@pytest.fixture(scope="module")
def graph(tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple[MissionService, Peer]]:
    site = tmp_path_factory.mktemp("graph") / "site.json"
    service = MissionService(
        RobotConfig(site=site, start_room="CORRIDOR CENTRAL", ros2=Ros2Config(graph=True)),
        today=lambda: dt.date(2026, 12, 15),
    )
    with in_domain(random_domain()):
        publisher = RosGraph(service, service.config.ros2)
        service.attach(publisher)
        peer = Peer("birs_test_rviz")
    try:
        yield service, peer
    finally:
        peer.close()
        service.close()
        publisher.close()


def _room_colour(markers: list[Marker], name: str) -> tuple[float, float, float]:
    labels = [m for m in markers if m.type == Marker.TEXT_VIEW_FACING]
    index = next(i for i, m in enumerate(labels) if m.text.startswith(name))
    outline = [m for m in markers if m.type == Marker.LINE_STRIP][index]
    return outline.color.r, outline.color.g, outline.color.b


def test_the_map_is_the_robots_storey_in_map_server_values(graph: tuple[MissionService, Peer]) -> None:
    service, peer = graph
    message = peer.listen(GridMsg, "/map", LATCHED).wait_for(lambda m: True, 30.0)
    grid = conv.grid_from_msg(message)
    assert message.header.frame_id == "map"
    assert np.array_equal(grid.cells, service.grid.cells)
    assert grid.origin == pytest.approx(service.grid.origin)


def test_a_hazard_set_on_site_turns_the_room_red_in_the_markers(graph: tuple[MissionService, Peer]) -> None:
    service, peer = graph
    rooms = peer.listen(MarkerArray, "/birs/rooms", LATCHED)
    first = rooms.wait_for(lambda m: True, 30.0).markers
    assert _room_colour(first, "BUREAU 104")[0] < 0.5
    service.set_site({"v": msg.VERSION, "room": "BUREAU 104", "hazard": True, "id": "h1"})
    red = rooms.wait_for(lambda m: any(k.text == "BUREAU 104 (hazard)" for k in m.markers), 30.0, 1).markers
    r, g, _ = _room_colour(red, "BUREAU 104")
    assert r > 0.8 and g < 0.2
    service.set_site({"v": msg.VERSION, "room": "BUREAU 104", "hazard": False, "id": "h2"})


def test_a_mission_publishes_its_route_and_the_estimate(graph: tuple[MissionService, Peer]) -> None:
    service, peer = graph
    paths = peer.listen(PathMsg, "/birs/path", LATCHED)
    poses = peer.listen(PoseWithCovarianceStamped, "/birs/pose")
    service.goal({"v": msg.VERSION, "to": "CORRIDOR EST", "id": "g1"})
    for _ in range(100):  # 2 s of simulated time
        service.cycle()
    route = conv.path_from_msg(paths.wait_for(lambda m: True, 30.0))
    east = service.building_reply()["rooms"]
    centre = next(r["center"] for r in east if r["display_name"] == "CORRIDOR EST")
    assert route.shape[0] > 2 and np.linalg.norm(route[-1] - np.asarray(centre)) < 0.3
    message = poses.wait_for(lambda m: True, 30.0)
    _, frame, pose, cov = conv.pose_cov_from_msg(message)
    assert frame == "map" and np.isfinite(pose).all() and cov[0, 0] > 0.0



def test_the_supervisors_initial_pose_goes_out_on_initialpose_for_the_robots_own_localisation(
    graph: tuple[MissionService, Peer],
) -> None:
    service, peer = graph
    initial = peer.listen(PoseWithCovarianceStamped, "/initialpose")
    grid = service.grid
    x, y = (float(c) for c in np.asarray(grid.origin) + np.asarray(grid.shape[::-1]) * grid.resolution / 2)
    command = {"v": msg.VERSION, "x": x, "y": y, "yaw": 0.5, "std": [0.2, 0.2, 0.1], "id": "p1"}

    def sent() -> bool:  # volatile, as RViz's: repeated until discovery has joined the two nodes
        service.initial_pose(command)  # type: ignore[arg-type]
        service.cycle()
        return len(initial) > 0

    until(sent, 30.0, "/initialpose received")
    _, frame, pose, cov = conv.pose_cov_from_msg(initial.snapshot()[-1][1])
    assert frame == "map" and np.allclose(pose, (x, y, 0.5))
    assert np.allclose(np.diag(cov), (0.04, 0.04, 0.01))


def test_the_path_is_the_dense_route_driven_and_the_waypoints_have_their_own_topic(
    graph: tuple[MissionService, Peer],
) -> None:
    service, peer = graph
    paths = peer.listen(PathMsg, "/birs/path", LATCHED)
    waypoints = peer.listen(PathMsg, "/birs/waypoints", LATCHED)
    service.goal({"v": msg.VERSION, "to": "SALLE 103", "id": "g-dense"})
    for _ in range(20):
        service.cycle()
    centre = np.asarray(next(r["center"] for r in service.building_reply()["rooms"] if r["display_name"] == "SALLE 103"))

    def ends_in_salle_103(m: PathMsg) -> bool:  # not the route of an earlier test, latched
        return len(m.poses) > 0 and bool(np.linalg.norm(conv.path_from_msg(m)[-1] - centre) < 0.3)

    route = conv.path_from_msg(paths.wait_for(ends_in_salle_103, 30.0))
    steps = np.hypot(*np.diff(route, axis=0).T)
    assert steps.max() <= 0.1 + 1e-9 and route.shape[0] >= 10 * float(steps.sum())  # 0.1 m apart at most
    points = conv.path_from_msg(waypoints.wait_for(ends_in_salle_103, 30.0))
    assert points.shape[0] >= 3 and np.linalg.norm(points[-1] - centre) < 1e-3  # the room centre itself, via doors
    assert float(np.hypot(*(points[0] - service._nav.executor.waypoints[0]))) < 1e-3  # where the robot started
    assert all(m.header.frame_id == "map" for m in (paths.snapshot()[-1][1], waypoints.snapshot()[-1][1]))


def test_the_path_and_the_waypoints_are_cleared_when_the_mission_ends(graph: tuple[MissionService, Peer]) -> None:
    service, peer = graph
    paths = peer.listen(PathMsg, "/birs/path", LATCHED)
    waypoints = peer.listen(PathMsg, "/birs/waypoints", LATCHED)
    service.goal({"v": msg.VERSION, "to": "LABORATOIRE 102", "id": "g-clear"})
    for _ in range(20):
        service.cycle()
    paths.wait_for(lambda m: len(m.poses) > 0, 30.0)
    since_paths, since_waypoints = len(paths), len(waypoints)
    service.stop({"v": msg.VERSION, "id": "s-clear"})
    for _ in range(5):
        service.cycle()
    paths.wait_for(lambda m: not m.poses, 30.0, since_paths)
    waypoints.wait_for(lambda m: not m.poses, 30.0, since_waypoints)
    for _ in range(50):
        service.cycle()  # a second of the stopped robot: the route stays cleared
    time.sleep(0.5)
    assert not paths.snapshot()[-1][1].poses and not waypoints.snapshot()[-1][1].poses
    with in_domain(peer.session.context.get_domain_id()):
        late = Peer("birs_test_late_rviz")  # a late RViz gets the latched, empty route
    try:
        assert not late.listen(PathMsg, "/birs/path", LATCHED).wait_for(lambda m: True, 30.0).poses
    finally:
        late.close()
