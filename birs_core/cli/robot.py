"""``birs robot``: the headless robot process, the simulated Jackal or a ROS 2 robot served over Zenoh (docs/protocol.md, docs/ros2.md)."""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from birs_core.cli.arguments import SimulationDefaults, add_simulation_arguments, parse_finite
from birs_core.cli.arguments import parse_speed_factor as parse_speed
from birs_core.cli.common import add_model_argument
from birs_core.cli.mission_options import (
    add_as_built_argument,
    add_bag_arguments,
    as_built_from_args,
    bag_config_from_args,
)
from birs_core.robot.config import DEFAULT_LISTEN, NAV2_ACTIONS, RobotConfig, Ros2Config

if TYPE_CHECKING:
    import zenoh

__all__ = [
    "add_ros_arguments",
    "config_from_args",
    "parse_speed",
    "register",
    "robot_simulation",
    "ros2_config_from_args",
    "run",
    "warn_if_exposed",
]


def add_ros_arguments(parser: argparse.ArgumentParser, *, robot: bool = True) -> None:
    """The ROS 2 topic names and namespace; with ``robot`` also the drive's own options."""
    d = Ros2Config()
    group = parser.add_argument_group("ROS 2 (docs/ros2.md)")
    group.add_argument("--ros-namespace", default=d.namespace, metavar="NS", help="prefix of every topic (default: none)")
    group.add_argument("--scan-topic", default=d.scan_topic, metavar="TOPIC", help="LaserScan (default: %(default)s)")
    group.add_argument("--odom-topic", default=d.odom_topic, metavar="TOPIC", help="Odometry (default: %(default)s)")
    group.add_argument("--cmd-vel-topic", default=d.cmd_vel_topic, metavar="TOPIC", help="Twist (default: %(default)s)")
    group.add_argument(
        "--cmd-vel-stamped", action="store_true", help="geometry_msgs/TwistStamped on the cmd_vel topic instead of Twist"
    )
    group.add_argument(
        "--ros-args",
        nargs=argparse.REMAINDER,
        default=[],
        metavar="ARG",
        help="last: the rest goes to ROS 2 as a node's --ros-args (-r FROM:=TO, -p use_sim_time:=true, --params-file F)",
    )
    if not robot:
        return
    group.add_argument(
        "--localisation",
        choices=("amcl", "external"),
        default=d.localisation,
        help="BIRS's AMCL on the scans, or the robot's own estimate on --amcl-pose-topic (default: %(default)s)",
    )
    group.add_argument(
        "--amcl-pose-topic",
        default=d.amcl_pose_topic,
        metavar="TOPIC",
        help="PoseWithCovarianceStamped of --localisation external (default: %(default)s)",
    )
    group.add_argument(
        "--laser-mount",
        nargs=3,
        type=parse_finite,
        default=list(d.laser_mount),
        metavar=("X", "Y", "YAW"),
        help="the laser's position on the base [m, m, rad] (default: 0 0 0)",
    )
    group.add_argument("--laser-frame", default=d.laser_frame, metavar="FRAME", help="accept scans in this frame only")
    group.add_argument(
        "--cmd-vel-others",
        choices=("stop", "warn"),
        default=d.cmd_vel_others,
        help="another node publishing on the cmd_vel topic: stop the robot and refuse missions, or only warn "
        "(default: %(default)s)",
    )
    group.add_argument(
        "--progress-timeout",
        type=parse_finite,
        default=d.progress_timeout,
        metavar="S",
        help="a mission whose route gets no shorter for this long fails, 0 never (default: %(default)g s)",
    )
    group.add_argument(
        "--nav2-action",
        choices=NAV2_ACTIONS,
        default=d.nav2_action,
        help="--drive nav2: the action each storey's waypoints are sent as (default: %(default)s)",
    )
    group.add_argument(
        "--nav2-server",
        default=d.nav2_server,
        metavar="NAME",
        help="--drive nav2: the action server (default: /navigate_through_poses or /follow_waypoints)",
    )
    group.add_argument(
        "--behavior-tree",
        default=d.behavior_tree,
        metavar="TREE",
        help="--drive nav2: NavigateThroughPoses' behavior tree, a path or an ID (default: the navigator's)",
    )
    group.add_argument(
        "--ros2-graph",
        action="store_true",
        help="with --drive sim, also publish /map, /birs/rooms, /birs/path and /birs/pose (always with ros2)",
    )


def ros2_config_from_args(args: argparse.Namespace, *, robot: bool = True) -> Ros2Config:
    """The ROS 2 configuration from the arguments :func:`add_ros_arguments` added."""
    topics = Ros2Config(
        namespace=args.ros_namespace,
        scan_topic=args.scan_topic,
        odom_topic=args.odom_topic,
        cmd_vel_topic=args.cmd_vel_topic,
        cmd_vel_stamped=args.cmd_vel_stamped,
        ros_args=tuple(args.ros_args),
    )
    if not robot:
        return topics
    return dataclasses.replace(
        topics,
        localisation=args.localisation,
        amcl_pose_topic=args.amcl_pose_topic,
        laser_mount=(args.laser_mount[0], args.laser_mount[1], args.laser_mount[2]),
        laser_frame=args.laser_frame,
        cmd_vel_others=args.cmd_vel_others,
        progress_timeout=args.progress_timeout,
        graph=args.ros2_graph,
        nav2_action=args.nav2_action,
        nav2_server=args.nav2_server,
        behavior_tree=args.behavior_tree,
    )


def robot_simulation(defaults: RobotConfig) -> SimulationDefaults:
    """The simulation options of ``birs robot``, which serves a supervisor: real time by default, and a
    ride waits for ``cmd/lift_done`` unless ``--lift-delay`` is given (``RobotConfig``'s defaults)."""
    return SimulationDefaults(
        seed=defaults.seed,
        seed_help="noise seed (default: %(default)s)",
        speed=defaults.speed,
        parse_speed=parse_speed,
        speed_metavar="FACTOR",
        speed_help="simulated time over wall time (default: %(default)s)",
        lift_delay=defaults.lift_delay,
        lift_delay_help="sim drive: carry the robot to the next storey by itself after this much simulated "
        "time at a lift or ramp (default: wait for cmd/lift_done)",
    )


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``birs robot``."""
    defaults = RobotConfig()
    parser = subparsers.add_parser(
        "robot",
        help="run the robot process (the simulated Jackal, or a ROS 2 robot) served over Zenoh",
        description=(
            "Load the building, its topological and metric maps, drive the simulated Jackal (--drive sim) or a "
            "ROS 2 robot (--drive ros2: /scan and /odom in, /cmd_vel out) with A*, AMCL and the mission executor, "
            "and serve it over Eclipse Zenoh under birs/<ID>/ (queries, commands and publications: "
            "docs/protocol.md) until SIGINT or SIGTERM. ROS_DOMAIN_ID and RMW_IMPLEMENTATION are honoured."
        ),
    )
    add_model_argument(parser)
    parser.add_argument("--robot-id", default=defaults.robot_id, metavar="ID", help="(default: %(default)s)")
    parser.add_argument(
        "--site",
        type=Path,
        metavar="FILE",
        help="site-status file (default: <model stem>.site.json beside it)",
    )
    parser.add_argument("--weights", type=Path, metavar="FILE", help="weights file (TOML; see birs weights)")
    parser.add_argument(
        "--zenoh-config",
        type=Path,
        metavar="FILE",
        help="Zenoh JSON5 configuration (router, TLS, access control; see birs secure init); "
        "BIRS's safe defaults hold for what it does not set",
    )
    parser.add_argument(
        "--insecure",
        action="store_true",
        help="allow listening beyond loopback without TLS mutual authentication (anyone on the network "
        "could command the robot; docs/security.md)",
    )
    parser.add_argument(
        "--listen",
        action="append",
        metavar="ENDPOINT",
        help=f"Zenoh endpoint to listen on, repeatable (default: {DEFAULT_LISTEN[0]}, or the config file's)",
    )
    parser.add_argument(
        "--connect", action="append", metavar="ENDPOINT", help="Zenoh endpoint to connect to, repeatable"
    )
    add_simulation_arguments(parser, robot_simulation(defaults))
    parser.add_argument("--start", metavar="ROOM", help="room the robot starts in (default: the first room)")
    parser.add_argument(
        "--drive",
        choices=("sim", "ros2", "nav2"),
        default=defaults.drive,
        help="sim: the simulated Jackal; ros2: a ROS 2 robot's /scan, /odom and /cmd_vel; nav2: the same robot "
        "driven by its Nav2, each storey's waypoints sent as one action goal (default: %(default)s)",
    )
    parser.add_argument(
        "--no-scan-dates",
        dest="record_scans",
        action="store_false",
        help="do not date the rooms a mission passes through as scanned (default: they are)",
    )
    add_bag_arguments(parser)
    add_as_built_argument(parser)
    add_ros_arguments(parser)
    parser.set_defaults(func=run)


def config_from_args(args: argparse.Namespace) -> RobotConfig:
    """The robot's configuration from the parsed arguments."""
    return RobotConfig(
        model=args.model,
        robot_id=args.robot_id,
        site=args.site,
        weights=args.weights,
        zenoh_config=args.zenoh_config,
        listen=None if args.listen is None else tuple(args.listen),
        connect=None if args.connect is None else tuple(args.connect),
        insecure=args.insecure,
        speed=args.speed,
        start_room=args.start,
        seed=args.seed,
        record_scans=args.record_scans,
        drive=args.drive,
        ros2=ros2_config_from_args(args),
        lift_delay=args.lift_delay,
        bag=bag_config_from_args(args),
        as_built=as_built_from_args(args),
    )


def run(args: argparse.Namespace) -> int:
    """Serve the robot until it is told to stop."""
    from birs_core.robot.node import main, zenoh_config

    config = config_from_args(args)
    conf = zenoh_config(config)  # an unsafe or broken Zenoh configuration is refused before the model loads
    if config.insecure:
        warn_if_exposed(conf)
    return main(config)


def warn_if_exposed(conf: zenoh.Config) -> None:
    """One ``birs: warning:`` line when ``--insecure`` let the robot be reached unauthenticated.

    Only when it does: ``--insecure`` with the default loopback listener exposes nothing, and
    the warning would teach people to ignore it.
    """
    from birs_core.protocol.session import exposure

    exposed = exposure(conf)
    if exposed is not None:
        print(f"birs: warning: --insecure: the robot {exposed} (docs/security.md)", file=sys.stderr, flush=True)
