"""The ROS 2 interfaces BIRS builds itself (``ros2/``, ``scripts/build_interfaces.sh``) are the release's.

A definition that differs from the release by one field name gets another type hash, and a
subscriber of the real type never matches it: the hash rclpy reports in the graph is compared
with the one a ROS 2 Jazzy graph reports (``ros2 topic info -v /tf`` next to a
robot_state_publisher; unchanged since Iron, and the same in Kilted and Rolling).
"""

from __future__ import annotations

import importlib
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("rclpy", reason="the ros2 extra is not installed")

from birs_core.robot.config import BUILT_INTERFACES, interface_module
from tests.robot.ros2_harness import Peer, in_domain, random_domain, until

pytestmark = pytest.mark.timeout(120)

ROS2 = Path(__file__).resolve().parents[2] / "ros2"

JAZZY_HASHES = {
    "tf2_msgs/msg/TFMessage": "RIHS01_e369d0f05a23ae52508854b66f6aa0437f3449d652e8cbf22d5abe85d020f087",
}

# nav2_msgs 1.3.13 (Jazzy): no published list of its hashes was found (a Jazzy graph with Nav2 was not
# at hand), so these are the hashes rosidl computes here from ros2/nav2_msgs, pinned: a field that
# drifts from the release's changes them and fails this test. Each type's description includes the
# types it uses (PoseStamped, Duration, UUID ...), whose hashes are the same in Jazzy and Kilted.
NAV2_HASHES = {
    "nav2_msgs/action/NavigateThroughPoses": "RIHS01_4e680a34fd27772095da6ffdb32ae348adbc3d948248d38cf8d5ca3fc7a3a6c4",
    "nav2_msgs/action/NavigateThroughPoses_Goal": "RIHS01_156eb642033047f1737b2f01c87da02ab81e841a3c896bbfba9317db388d2d8e",
    "nav2_msgs/action/NavigateThroughPoses_Result": "RIHS01_e64524990d7d2778a414b35a00cc98e45acfda9aaa3cf810d07340fcde324d67",
    "nav2_msgs/action/NavigateThroughPoses_Feedback": "RIHS01_56e169557485ca861b100e2530069cdf208bdc47cbb5bd9e9e9b5f3719bddb61",
    "nav2_msgs/action/FollowWaypoints": "RIHS01_09e36a19e0374ab692e78b877e3345daa223ca4186b8af90f77939b78c6e6d7b",
    "nav2_msgs/action/FollowWaypoints_Goal": "RIHS01_ff501ac35193ef65c68aa766e1296b45ae003df94c85a9675679a09738317bd4",
    "nav2_msgs/action/FollowWaypoints_Result": "RIHS01_f1211e430ddef3a92fa98ab5f095fab8815fd5c696d1d14ad03067dd6082cba7",
    "nav2_msgs/msg/MissedWaypoint": "RIHS01_cc79d1e3a1b86cd6a80788b16c844c396932462560936293011f062c21b82ed1",
}
# birs_interfaces is BIRS's own: no release to match, so the hashes rclpy computes from ros2/birs_interfaces
# are pinned (and the feedback topic's as the graph reports it): a client built from another version of
# the definition does not match the server, and a change here must be deliberate (a new version).
BIRS_HASHES = {
    "birs_interfaces/action/GoToRoom": "RIHS01_b4fb0dc9312a7219c0bb0ab94e84518cf1e382cf182e5655b9208a06a70319d9",
    "birs_interfaces/action/GoToRoom_Goal": "RIHS01_c6dab699c6e1e7fab801f550ec82c09b1dd0b56744c7853b43369c885ac893fd",
    "birs_interfaces/action/GoToRoom_Result": "RIHS01_bda20765a327b6d57033081428cdef6eb742a63bcfa321e2fbf23f5f69e9f6b1",
    "birs_interfaces/action/GoToRoom_Feedback": "RIHS01_a8d5330fb1be1013329608fef439d2b45dda8da1581749036f8fe2482b5848b8",
}
BIRS_FEEDBACK_HASH = "RIHS01_e2a0bb126fc8fdefc5f6c0da4fe83c8fec259ee587b11cceaa06afc2f0e4ff60"
NAV2_FEEDBACK_HASHES = {  # the feedback topics' types, as an action server puts them in the graph
    "navigate_through_poses": "RIHS01_073962415ad2a226b3de7245b142aeb414268a4d35ef1321ff2a484e2130e2b1",
    "follow_waypoints": "RIHS01_467071c0ede294cafe6be7251e6e85716a6e19b8ed46db18952ac0c05597abcf",
}


def _listed() -> list[str]:
    lines = (ROS2 / "PACKAGES").read_text(encoding="utf-8").splitlines()
    return [line.strip() for line in lines if line.strip() and not line.startswith("#")]


def test_every_package_built_is_a_folder_with_its_definitions_and_build_files() -> None:
    for package in _listed():
        folder = ROS2 / package
        assert (folder / "package.xml").is_file() and (folder / "CMakeLists.txt").is_file(), package
        assert any(folder.glob("msg/*.msg")) or any(folder.glob("action/*.action")), package
    assert set(BUILT_INTERFACES) <= set(_listed())


@pytest.mark.parametrize("package", BUILT_INTERFACES)
def test_the_built_interfaces_import(package: str) -> None:
    try:
        importlib.import_module(interface_module(package))
    except ImportError as exc:
        pytest.fail(f"{package} is not built: run bash scripts/setup.sh ({exc})")


@pytest.mark.parametrize(("type_name", "expected"), sorted(JAZZY_HASHES.items()))
def test_the_type_hash_in_the_graph_is_the_jazzy_one(type_name: str, expected: str) -> None:
    package, _, name = type_name.split("/")
    kind = getattr(importlib.import_module(f"{package}.msg"), name)
    with in_domain(random_domain()):
        peer = Peer("birs_test_type_hash")
    try:
        peer.publisher(kind, "/birs_test_hash")
        infos = until(lambda: peer.node.get_publishers_info_by_topic("/birs_test_hash"), 10.0, "the publisher in the graph")
        assert str(infos[0].topic_type_hash) == expected
        assert infos[0].topic_type == type_name
    finally:
        peer.close()


def _type_hashes(package: str, kind: str, name: str) -> dict[str, str]:
    """The hashes rosidl computed for interface ``name`` of ``package`` and every type it uses."""
    module = importlib.import_module(package).__file__
    assert module is not None
    prefix = Path(module).parents[4]  # PREFIX/lib/pythonX.Y/site-packages/PACKAGE/__init__.py
    described = json.loads((prefix / "share" / package / kind / f"{name}.json").read_text("utf-8"))
    return {h["type_name"]: h["hash_string"] for h in described["type_hashes"]}


@pytest.mark.parametrize(("type_name", "expected"), sorted(NAV2_HASHES.items()))
def test_the_nav2_type_hashes_are_the_ones_pinned_from_the_jazzy_definitions(type_name: str, expected: str) -> None:
    package, kind, name = type_name.split("/")
    assert package in BUILT_INTERFACES and package in _listed()  # built by setup.sh, checked by require_ros2
    assert _type_hashes(package, kind, name.split("_")[0])[type_name] == expected


@pytest.mark.parametrize(("action", "expected"), sorted(NAV2_FEEDBACK_HASHES.items()))
def test_a_nav2_action_servers_feedback_topic_carries_the_pinned_hash_in_the_graph(action: str, expected: str) -> None:
    from nav2_msgs.action import FollowWaypoints, NavigateThroughPoses
    from rclpy.action.server import ActionServer

    kind = NavigateThroughPoses if action == "navigate_through_poses" else FollowWaypoints
    with in_domain(random_domain()):
        peer = Peer("birs_test_nav2_hash")
    try:
        server = ActionServer(peer.node, kind, f"/birs_test_{action}", execute_callback=lambda handle: kind.Result())
        topic = f"/birs_test_{action}/_action/feedback"
        infos = until(lambda: peer.node.get_publishers_info_by_topic(topic), 10.0, "the feedback publisher in the graph")
        assert str(infos[0].topic_type_hash) == expected
        assert infos[0].topic_type == f"nav2_msgs/action/{kind.__name__}_FeedbackMessage"
        server.destroy()
    finally:
        peer.close()


@pytest.mark.parametrize(("type_name", "expected"), sorted(BIRS_HASHES.items()))
def test_the_birs_type_hashes_are_the_ones_pinned(type_name: str, expected: str) -> None:
    package, kind, name = type_name.split("/")
    assert package in BUILT_INTERFACES and package in _listed()
    assert _type_hashes(package, kind, name.split("_")[0])[type_name] == expected


def test_the_go_to_room_servers_feedback_topic_carries_the_pinned_hash_in_the_graph() -> None:
    from birs_interfaces.action import GoToRoom
    from rclpy.action.server import ActionServer

    with in_domain(random_domain()):
        peer = Peer("birs_test_goto_hash")
    try:
        server = ActionServer(peer.node, GoToRoom, "/birs_test_goto", execute_callback=lambda handle: GoToRoom.Result())
        topic = "/birs_test_goto/_action/feedback"
        infos = until(lambda: peer.node.get_publishers_info_by_topic(topic), 10.0, "the feedback publisher in the graph")
        assert str(infos[0].topic_type_hash) == BIRS_FEEDBACK_HASH
        assert infos[0].topic_type == "birs_interfaces/action/GoToRoom_FeedbackMessage"
        server.destroy()
    finally:
        peer.close()


def _build(prefix: Path, **env: str) -> subprocess.CompletedProcess[str]:
    script = ROS2.parent / "scripts" / "build_interfaces.sh"
    environment = {**os.environ, "PYTHON": sys.executable, **env}
    return subprocess.run(
        ["bash", str(script), str(prefix)], check=False, capture_output=True, text=True, timeout=60, env=environment
    )


def test_the_build_skips_a_package_a_sourced_ros2_installation_has(tmp_path: Path) -> None:
    system = tmp_path / "opt-ros-jazzy"  # what sourcing /opt/ros/jazzy/setup.bash puts on AMENT_PREFIX_PATH
    index = system / "share" / "ament_index" / "resource_index" / "packages"
    index.mkdir(parents=True)
    for package in _listed():
        (index / package).touch()
    prefix = tmp_path / "prefix"
    prefix.mkdir()
    result = _build(prefix, AMENT_PREFIX_PATH=str(system))
    assert result.returncode == 0, result.stderr
    for package in _listed():
        assert f"interfaces: {package} is provided by {system}: not built" in result.stderr
    assert not list(prefix.iterdir())  # nothing built, nothing stamped


def test_the_build_skips_a_package_something_else_installed_in_the_prefix(tmp_path: Path) -> None:
    for package in _listed():
        (tmp_path / "share" / package).mkdir(parents=True)
        (tmp_path / "share" / package / "package.xml").touch()  # a wheel's, say: no stamp of ours
    result = _build(tmp_path, AMENT_PREFIX_PATH="")
    assert result.returncode == 0, result.stderr
    assert "tf2_msgs is provided by" in result.stderr and "building" not in result.stderr
