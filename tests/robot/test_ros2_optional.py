"""ROS 2 stays optional: the library, the robot's Zenoh node and the dashboard import without rclpy.

Each check runs in a fresh interpreter in which rclpy and the message packages cannot be imported
(``sys.modules[name] = None`` makes ``import name`` fail), as on a machine without ROS 2.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap

import pytest

BLOCKED = (
    "rclpy",
    "builtin_interfaces",
    "std_msgs",
    "geometry_msgs",
    "nav_msgs",
    "sensor_msgs",
    "visualization_msgs",
    "rosgraph_msgs",
    "tf2_msgs",
    "nav2_msgs",
    "birs_interfaces",
    "action_msgs",
)

pytestmark = pytest.mark.timeout(300)


def _run(code: str) -> subprocess.CompletedProcess[str]:
    block = "import sys\n" + "".join(f"sys.modules[{name!r}] = None\n" for name in BLOCKED)
    return subprocess.run(
        [sys.executable, "-c", block + textwrap.dedent(code)], check=False, capture_output=True, text=True, timeout=240
    )


def test_the_robot_node_the_service_and_the_dashboard_import_without_rclpy() -> None:
    result = _run(
        """
        import birs_core.robot.node, birs_core.robot.service, birs_core.navigation.simulation
        import birs_core.robot.nav2_handoff
        import birs_core.cli
        import birs_gui.app, birs_gui.client
        birs_core.cli.build_parser()
        print("imported")
        """
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "imported"


def test_without_rclpy_the_ros2_commands_say_how_to_get_it_in_one_line() -> None:
    result = _run(
        """
        import sys
        from birs_core.cli import main
        sys.exit(main(["ros2-sim"]))
        """
    )
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in result.stderr
    assert "needs ROS 2" in lines[0] and "birs[ros2]" in lines[0]


def test_importing_the_node_with_ros2_installed_does_not_load_rclpy() -> None:
    pytest.importorskip("rclpy", reason="the ros2 extra is not installed")
    result = subprocess.run(
        [sys.executable, "-c", "import sys, birs_core.robot.node, birs_core.cli; birs_core.cli.build_parser(); "
         "print('rclpy' in sys.modules)"],
        check=False, capture_output=True, text=True, timeout=240,
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "False"
