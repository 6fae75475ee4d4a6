"""``birs ros2-sim``: the simulated Jackal as a ROS 2 robot (``/scan``, ``/odom``, ``/tf``, ``/clock``, ``/birs/truth``; ``/cmd_vel``).

``--lift-delay`` makes it ride lifts when BIRS asks on ``/birs/lift`` (``robot/ros2_sim.py``).
"""

from __future__ import annotations

import argparse
import signal
import sys
from types import FrameType

from birs_core.cli.arguments import SimulationDefaults, add_simulation_arguments
from birs_core.cli.common import add_model_argument
from birs_core.cli.mission_options import add_as_built_argument, as_built_from_args
from birs_core.cli.robot import add_ros_arguments, parse_speed, ros2_config_from_args
from birs_core.robot.config import require_ros2

__all__ = ["SIMULATION", "register", "run"]

SIMULATION = SimulationDefaults(
    seed=0,
    seed_help="noise seed (default: %(default)s)",
    seed_metavar="N",
    speed=1.0,
    parse_speed=parse_speed,
    speed_metavar="FACTOR",
    speed_help="simulated time over wall time (default: %(default)s)",
    lift_delay=None,
    lift_delay_help="play the people at the lift: when BIRS asks for a ride on /birs/lift, carry the robot to the "
    "lift exit on the other storey after this much simulated time (default: never)",
)
"""The simulated Jackal on ROS 2: real time by default, and rides only when BIRS asks for one."""


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``birs ros2-sim``."""
    parser = subparsers.add_parser(
        "ros2-sim",
        help="run the simulated Jackal as a ROS 2 robot (the test bed of birs robot --drive ros2)",
        description=(
            "Put the simulated Jackal (its dynamics, a lidar blind to glass, odometry noise) on ROS 2 as a "
            "robot's drivers would: publish /scan, /odom, /tf (odom → base_link), /clock and /birs/truth, obey "
            "/cmd_vel, until SIGINT or SIGTERM. ROS_DOMAIN_ID and RMW_IMPLEMENTATION are honoured, and "
            "--ros-args as by any ROS 2 node (docs/ros2.md)."
        ),
    )
    add_model_argument(parser)
    parser.add_argument("--start", metavar="ROOM", help="room the robot starts in (default: the first room)")
    add_simulation_arguments(parser, SIMULATION)
    parser.add_argument(
        "--laser-frame", default="base_laser", metavar="FRAME", help="frame of the scans (default: %(default)s)"
    )
    add_as_built_argument(parser)
    add_ros_arguments(parser, robot=False)
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Simulate until told to stop."""
    as_built = as_built_from_args(args)  # a bad file is refused before ROS 2 starts
    require_ros2("birs ros2-sim")
    from birs_core.robot.ros2_sim import Ros2Sim, Ros2SimConfig  # rclpy only for this command

    config = Ros2SimConfig(
        model=args.model,
        start_room=args.start,
        seed=args.seed,
        speed=args.speed,
        laser_frame=args.laser_frame,
        lift_delay=args.lift_delay,
        ros2=ros2_config_from_args(args, robot=False),
        as_built=as_built,
    )
    sim = Ros2Sim(config)

    def on_signal(signum: int, frame: FrameType | None) -> None:
        sim.stop()

    previous = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        print(
            f"birs ros2-sim: the simulated Jackal in {sim.start.display_name}, "
            f"publishing {config.ros2.topic(config.ros2.scan_topic)} and {config.ros2.topic(config.ros2.odom_topic)}",
            file=sys.stderr,
            flush=True,
        )
        sim.run()
    finally:
        sim.close()
        for s, handler in previous.items():
            signal.signal(s, handler)
    return 0
