"""``ros2/birs.rviz``, the RViz 2 view of BIRS: every topic BIRS publishes for it, with a QoS that matches.

An RViz display whose durability does not match the publisher's shows nothing and says little
(a transient-local subscription never matches a volatile publisher), so the view's QoS is
checked against what BIRS publishes (docs/ros2.md, "Topics, frames, QoS").
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
import yaml

VIEW = Path(__file__).resolve().parents[2] / "ros2" / "birs.rviz"

SHOWN = {  # topic -> the durability BIRS publishes it with
    "/map": "Transient Local",
    "/birs/glass_map": "Transient Local",
    "/birs/rooms": "Transient Local",
    "/birs/path": "Transient Local",
    "/birs/waypoints": "Transient Local",
    "/birs/pose": "Volatile",
    "/birs/truth": "Volatile",
}


def _view() -> dict[str, Any]:
    document = yaml.safe_load(VIEW.read_text(encoding="utf-8"))
    assert isinstance(document, dict)
    return document


def test_the_view_shows_map_glass_rooms_route_waypoints_and_robot_in_the_map_frame() -> None:
    manager = _view()["Visualization Manager"]
    assert manager["Global Options"]["Fixed Frame"] == "map"
    topics = {d["Topic"]["Value"]: d for d in manager["Displays"] if "Topic" in d}
    assert set(SHOWN) <= set(topics)
    assert topics["/birs/path"]["Class"] == "rviz_default_plugins/Path"
    assert topics["/birs/waypoints"]["Class"] == "rviz_default_plugins/Path"
    assert topics["/birs/pose"]["Class"] == "rviz_default_plugins/PoseWithCovariance"
    assert topics["/birs/rooms"]["Class"] == "rviz_default_plugins/MarkerArray"
    assert any(d["Class"] == "rviz_default_plugins/TF" for d in manager["Displays"])  # map → odom → base_link


@pytest.mark.parametrize("topic", sorted(SHOWN))
def test_each_display_subscribes_with_a_durability_that_matches_birs_publisher(topic: str) -> None:
    display = next(d for d in _view()["Visualization Manager"]["Displays"] if d.get("Topic", {}).get("Value") == topic)
    assert display["Topic"]["Durability Policy"] == SHOWN[topic]


def test_the_pose_estimate_and_goal_tools_publish_where_birs_listens() -> None:
    tools = {t["Class"]: t for t in _view()["Visualization Manager"]["Tools"]}
    assert tools["rviz_default_plugins/SetInitialPose"]["Topic"]["Value"] == "/initialpose"
    assert tools["rviz_default_plugins/SetGoal"]["Topic"]["Value"] == "/goal_pose"
    for tool in ("rviz_default_plugins/SetInitialPose", "rviz_default_plugins/SetGoal"):
        assert tools[tool]["Topic"]["Reliability Policy"] == "Reliable"  # BIRS's inputs are reliable
