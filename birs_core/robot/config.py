"""The robot process's configuration: one frozen record with every default in one place.

Zenoh settings: the robot is a peer listening on ``tcp/127.0.0.1:7447`` only, with multicast
and gossip scouting off (nothing leaves the machine, and the robot meets only the peers that
connect to it or that it is told to connect to). A ``zenoh_config`` JSON5 file changes what it
sets and nothing else; ``listen``/``connect``, when given, replace the endpoints. A listener
beyond loopback without TLS mutual authentication is refused unless ``insecure``
(``birs_core.protocol.session``, docs/security.md).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path

from birs_core.navigation.as_built import AsBuilt
from birs_core.navigation.simulation import SimulationConfig
from birs_core.protocol.keys import DEFAULT_ENDPOINT, check_robot_id
from birs_core.robot.errors import RobotConfigError
from birs_core.robot.mission_bag import BagConfig

__all__ = ["BUILT_INTERFACES", "DEFAULT_LISTEN", "NAV2_ACTIONS", "RobotConfig", "Ros2Config", "check_ros_name", "interface_module", "require_ros2"]

DEFAULT_LISTEN = (DEFAULT_ENDPOINT,)
"""Where a robot listens when neither ``--listen`` nor a Zenoh config file says otherwise."""


BUILT_INTERFACES = ("tf2_msgs", "nav2_msgs", "birs_interfaces")
"""The ROS 2 interface packages BIRS imports that no wheel provides (ros2/PACKAGES builds them);
``birs_interfaces`` is BIRS's own (the ``GoToRoom`` action)."""


def interface_module(package: str) -> str:
    """The generated Python module of a built interface package to import: its messages, else its actions.

    >>> interface_module("tf2_msgs"), interface_module("birs_interfaces")
    ('tf2_msgs.msg', 'birs_interfaces.action')
    """
    return f"{package}.action" if package == "birs_interfaces" else f"{package}.msg"

NAV2_ACTIONS = ("navigate_through_poses", "follow_waypoints")
"""``--nav2-action``: Nav2's NavigateThroughPoses (bt_navigator) or FollowWaypoints (waypoint_follower)."""


def require_ros2(what: str) -> None:
    """Refuse ``what`` with a one-line how-to when rclpy or the message packages cannot be imported."""
    import importlib

    for module in ("rclpy", "sensor_msgs.msg", "nav_msgs.msg", "geometry_msgs.msg", "visualization_msgs.msg", "rosgraph_msgs.msg"):
        try:
            importlib.import_module(module)
        except ImportError as exc:
            raise RobotConfigError(
                f"{what} needs ROS 2 ({module} cannot be imported: {exc}): source a ROS 2 installation "
                "or install the ros2 extra (pip install 'birs[ros2]')"
            ) from None
    for module in BUILT_INTERFACES:  # no wheel: scripts/setup.sh builds them from ros2/
        try:
            importlib.import_module(interface_module(module))
        except ImportError as exc:
            raise RobotConfigError(
                f"{what} needs the ROS 2 interfaces {module} ({exc}): source a ROS 2 installation that has "
                "them, or build them into the virtual environment with bash scripts/setup.sh "
                "(scripts/build_interfaces.sh; cmake, gcc, g++ and python3-dev)"
            ) from None


_ROS_NAME = re.compile(r"^/?[A-Za-z_][A-Za-z0-9_]*(/[A-Za-z_][A-Za-z0-9_]*)*$")


def check_ros_name(what: str, name: str, *, empty: bool = False) -> None:
    """Refuse ``name`` unless it is a ROS 2 topic or namespace name (``/scan``, ``robot1/odom``).

    >>> check_ros_name("--scan-topic", "/scan")
    >>> check_ros_name("--scan-topic", "scan topic")
    Traceback (most recent call last):
    ...
    birs_core.robot.errors.RobotConfigError: --scan-topic: 'scan topic' is not a ROS 2 name (letters, digits, _ and /, not starting with a digit)
    """
    if empty and name == "":
        return
    if not _ROS_NAME.match(name):
        raise RobotConfigError(
            f"{what}: {name!r} is not a ROS 2 name (letters, digits, _ and /, not starting with a digit)"
        )


@dataclass(frozen=True, slots=True)
class Ros2Config:
    """The ROS 2 face of the robot: the drive's topics and safety limits, and BIRS's own publications.

    Topic names are relative to ``namespace`` unless they start with ``/`` after it is applied, as
    in ROS 2: ``--ros-namespace robot1`` turns ``scan`` into ``/robot1/scan``; a leading ``/``
    is kept relative here too, so ``/scan`` becomes ``/robot1/scan`` (``ros2 run ... --ros-args -r
    __ns:=/robot1`` does the same for a node's own topics).
    """

    namespace: str = ""  # prefix of every topic; "" none
    scan_topic: str = "/scan"  # sensor_msgs/LaserScan
    odom_topic: str = "/odom"  # nav_msgs/Odometry
    cmd_vel_topic: str = "/cmd_vel"  # geometry_msgs/Twist (TwistStamped with cmd_vel_stamped)
    amcl_pose_topic: str = "/amcl_pose"  # PoseWithCovarianceStamped, read with localisation external
    truth_topic: str = "/birs/truth"  # PoseStamped ground truth, read when a simulator publishes it
    cmd_vel_stamped: bool = False  # publish TwistStamped instead of Twist
    localisation: str = "amcl"  # "amcl": BIRS's AMCL on /scan; "external": the robot's /amcl_pose
    laser_frame: str = ""  # accept scans only in this frame ("" any); others are rejected, logged
    base_frame: str = "base_link"  # frame of the robot's base (TwistStamped, markers)
    laser_mount: tuple[float, float, float] = (0.0, 0.0, 0.0)  # the laser on the base: x [m], y [m], yaw [rad]
    control_rate: float = 20.0  # control cycles per second, as Nav2's controller_frequency [Hz]
    silence_timeout: float = 0.5  # /scan or /odom silent this long: stop, fail the mission [s]
    max_odom_jump: float = 1.0  # an odometry message this far from the last one is refused [m]
    cmd_vel_others: str = "stop"  # another publisher on the cmd_vel topic: "stop" the robot (and warn), or only "warn"
    progress_timeout: float = 30.0  # a mission whose route gets no shorter this long fails [s]; 0: never
    graph: bool = False  # publish /map, /birs/path, /birs/rooms, /birs/pose (always with the ros2 drive)
    node_name: str = "birs_robot"  # the ROS 2 node's name
    ros_args: tuple[str, ...] = ()  # after --ros-args, for rclpy: remaps, -p use_sim_time:=true ...
    transform_tolerance: float = 0.1  # map→odom is stamped this far after its scan, as Nav2's amcl does [s]
    pose_timeout: float = 1.0  # localisation external: no pose (TF or /amcl_pose) this long stops the robot [s]
    nav2_action: str = "navigate_through_poses"  # --drive nav2: the action each storey's leg is sent as
    nav2_server: str = ""  # its action server's name; "": Nav2's default, /navigate_through_poses or /follow_waypoints
    nav2_server_timeout: float = 5.0  # a goal waits this long for the action server before the mission fails [s]
    behavior_tree: str = ""  # NavigateThroughPoses' behavior_tree (a path or an ID); "": the navigator's default

    def __post_init__(self) -> None:
        check_ros_name("--ros-namespace", self.namespace.strip("/") if self.namespace else "", empty=True)
        for what, name in (
            ("--scan-topic", self.scan_topic),
            ("--odom-topic", self.odom_topic),
            ("--cmd-vel-topic", self.cmd_vel_topic),
            ("--amcl-pose-topic", self.amcl_pose_topic),
            ("--truth-topic", self.truth_topic),
        ):
            check_ros_name(what, name, empty=what == "--truth-topic")
        check_ros_name("--node-name", self.node_name)
        if self.nav2_action not in NAV2_ACTIONS:
            raise RobotConfigError(f"--nav2-action: one of {', '.join(NAV2_ACTIONS)}, got {self.nav2_action!r}")
        check_ros_name("--nav2-server", self.nav2_server, empty=True)
        if len(self.behavior_tree) > 4096 or not self.behavior_tree.isprintable():
            raise RobotConfigError("--behavior-tree: a path or a tree ID on one line, at most 4096 characters")
        if self.localisation not in ("amcl", "external"):
            raise RobotConfigError(f"--localisation: amcl or external, got {self.localisation!r}")
        if self.laser_frame:
            check_ros_name("--laser-frame", self.laser_frame)
        check_ros_name("--base-frame", self.base_frame)
        if not all(math.isfinite(v) for v in self.laser_mount):
            raise RobotConfigError(f"--laser-mount: three finite numbers x y yaw, got {self.laser_mount!r}")
        if self.cmd_vel_others not in ("stop", "warn"):
            raise RobotConfigError(f"--cmd-vel-others: stop or warn, got {self.cmd_vel_others!r}")
        if not (math.isfinite(self.progress_timeout) and self.progress_timeout >= 0.0):
            raise RobotConfigError(f"--progress-timeout: a finite number of seconds >= 0, got {self.progress_timeout!r}")
        if self.transform_tolerance < 0.0 or not math.isfinite(self.transform_tolerance):
            raise RobotConfigError(f"Ros2Config.transform_tolerance must be a finite number >= 0, got {self.transform_tolerance!r}")
        for name in ("control_rate", "silence_timeout", "max_odom_jump", "pose_timeout", "nav2_server_timeout"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise RobotConfigError(f"Ros2Config.{name} must be a finite number > 0, got {value!r}")

    def topic(self, name: str) -> str:
        """``name`` under the namespace.

        >>> Ros2Config(namespace="robot1").topic("/scan")
        '/robot1/scan'
        """
        ns = self.namespace.strip("/")
        bare = name.lstrip("/")
        return f"/{ns}/{bare}" if ns else f"/{bare}"


@dataclass(frozen=True, slots=True)
class RobotConfig:
    """What ``birs robot`` runs: the model, the robot, the network and the publication rates."""

    model: Path | None = None  # IFC file or XML database; None: the bundled sample building
    robot_id: str = "jackal"  # serves birs/<robot_id>/...
    site: Path | None = None  # site-status file; None: <model stem>.site.json beside the model
    weights: Path | None = None  # weights file (TOML); None: the paper's weights
    zenoh_config: Path | None = None  # Zenoh JSON5 configuration file
    listen: tuple[str, ...] | None = None  # Zenoh listen endpoints; None: DEFAULT_LISTEN or the file's
    connect: tuple[str, ...] | None = None  # Zenoh connect endpoints; None: none or the file's
    insecure: bool = False  # accept a listener beyond loopback without authentication
    speed: float = 1.0  # simulated time over wall time [-]
    start_room: str | None = None  # where the robot starts; None: the first room of the first storey
    seed: int = 0  # seeds the lidar, odometry and filter noise
    pose_rate: float = 25.0  # pose publications per wall-clock second (also every state change) [Hz]
    scan_rate: float = 10.0  # scan publications per wall-clock second, at most one per lidar scan [Hz]
    status_period: float = 1.0  # a status at least this often, in wall-clock time [s]
    scan_points: int = 120  # lidar hits kept in a scan message
    max_lag: float = 0.5  # a loop this far behind the wall clock stops catching up [s]
    query_timeout: float = 10.0  # how long queries from this process wait (benchmarks, tests) [s]
    record_scans: bool = True  # a mission dates the rooms it stayed in as scanned (data collection)
    scan_min_stay: float = 1.0  # simulated time in a room that counts as scanning it [s]
    simulation: SimulationConfig = field(default_factory=SimulationConfig)
    drive: str = "sim"  # "sim": the simulated Jackal; "ros2": a ROS 2 robot's topics; "nav2": legs handed to Nav2 (robot.drives.DRIVES)
    ros2: Ros2Config = field(default_factory=Ros2Config)
    lift_delay: float | None = None  # sim drive: waiting_lift ends by itself after this [s] drive clock; None: cmd/lift_done only
    bag: BagConfig = field(default_factory=BagConfig)  # each mission's ROS 2 bag (robot/mission_bag.py)
    as_built: AsBuilt | None = None  # sim drive: the world as built, not as the model plans it (--as-built)

    def __post_init__(self) -> None:
        check_robot_id(self.robot_id)
        if self.lift_delay is not None and not (math.isfinite(self.lift_delay) and self.lift_delay >= 0.0):
            raise RobotConfigError(f"RobotConfig.lift_delay must be a finite number >= 0, got {self.lift_delay!r}")
        if self.lift_delay is not None and self.drive != "sim":
            # a real robot is carried by people, who say so (cmd/lift_done); ros2-sim --lift-delay plays them
            raise RobotConfigError(
                "--lift-delay is the simulated drive's lift; with --drive ros2 people carry the robot and "
                "cmd/lift_done says it is there (birs ros2-sim --lift-delay plays them)"
            )
        if self.as_built is not None and self.drive != "sim":
            raise RobotConfigError(
                "--as-built changes the simulated world; a ROS 2 robot drives the real one "
                "(give --as-built to birs ros2-sim instead)"
            )
        for name in (
            "speed",
            "pose_rate",
            "scan_rate",
            "status_period",
            "max_lag",
            "query_timeout",
            "scan_min_stay",
        ):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise RobotConfigError(f"RobotConfig.{name} must be a finite number > 0, got {value!r}")
        if self.scan_points < 1:
            raise RobotConfigError(f"RobotConfig.scan_points must be >= 1, got {self.scan_points}")
        for name in ("listen", "connect"):
            endpoints = getattr(self, name)
            if endpoints is not None and any("/" not in e for e in endpoints):
                raise RobotConfigError(
                    f"RobotConfig.{name}: endpoints look like tcp/HOST:PORT, got {endpoints!r}"
                )

    @property
    def dt(self) -> float:
        """The control period [s] of simulated time."""
        return self.simulation.jackal.dt
