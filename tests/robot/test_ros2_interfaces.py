"""The ROS 2 interfaces BIRS builds itself (``ros2/``, ``scripts/build_interfaces.sh``) are the release's.

A definition that differs from the release by one field name gets another type hash, and a
subscriber of the real type never matches it: the hash rclpy reports in the graph is compared
with the one a ROS 2 Jazzy graph reports (``ros2 topic info -v /tf`` next to a
robot_state_publisher; unchanged since Iron, and the same in Kilted and Rolling).
"""

from __future__ import annotations

import importlib
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytest.importorskip("rclpy", reason="the ros2 extra is not installed")

from birs_core.robot.config import BUILT_INTERFACES
from tests.robot.ros2_harness import Peer, in_domain, random_domain

pytestmark = pytest.mark.timeout(120)

ROS2 = Path(__file__).resolve().parents[2] / "ros2"

JAZZY_HASHES = {
    "tf2_msgs/msg/TFMessage": "RIHS01_e369d0f05a23ae52508854b66f6aa0437f3449d652e8cbf22d5abe85d020f087",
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
        importlib.import_module(f"{package}.msg")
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
        deadline = time.monotonic() + 10.0
        infos = peer.node.get_publishers_info_by_topic("/birs_test_hash")
        while not infos and time.monotonic() < deadline:
            time.sleep(0.05)
            infos = peer.node.get_publishers_info_by_topic("/birs_test_hash")
        assert infos, "the publisher is in the graph"
        assert str(infos[0].topic_type_hash) == expected
        assert infos[0].topic_type == type_name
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
    (index / "tf2_msgs").touch()
    prefix = tmp_path / "prefix"
    prefix.mkdir()
    result = _build(prefix, AMENT_PREFIX_PATH=str(system))
    assert result.returncode == 0, result.stderr
    assert f"interfaces: tf2_msgs is provided by {system}: not built" in result.stderr
    assert not list(prefix.iterdir())  # nothing built, nothing stamped


def test_the_build_skips_a_package_something_else_installed_in_the_prefix(tmp_path: Path) -> None:
    (tmp_path / "share" / "tf2_msgs").mkdir(parents=True)
    (tmp_path / "share" / "tf2_msgs" / "package.xml").touch()  # a wheel's, say: no stamp of ours
    result = _build(tmp_path, AMENT_PREFIX_PATH="")
    assert result.returncode == 0, result.stderr
    assert "tf2_msgs is provided by" in result.stderr and "building" not in result.stderr
