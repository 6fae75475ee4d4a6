"""``birs ros2-sim``: the simulated Jackal as a ROS 2 robot, the test bed of the ROS 2 drive.

The same :class:`~birs_core.navigation.simulation.SimulatedRobot` as ``birs robot`` drives (its
dynamics, its lidar blind to glass, its odometry noise), put on ROS 2 as a robot's driver stack
would put it: it publishes ``/scan`` (``sensor_msgs/LaserScan``, 10 Hz, no return = ``inf``),
``/odom`` (``nav_msgs/Odometry``, 50 Hz, frame ``odom``, child ``base_link``, with the covariance
of the simulated odometry's noise: the drift's variance accumulated so far, the speeds' from the
noise model, so robot_localization can weigh it) and the same pose on ``/tf`` (``odom`` →
``base_link``, as a base driver or its EKF broadcasts it), ``/clock``
(``rosgraph_msgs/Clock``: its simulated time, for ``use_sim_time``) and ``/birs/truth``
(``geometry_msgs/PoseStamped``: the true pose in frame ``map``), and obeys ``/cmd_vel``
(``Twist``, or ``TwistStamped`` with ``cmd_vel_stamped``). A command older than
``cmd_vel_timeout`` of simulated time is dropped and the robot brakes, as a base controller does.
Every stamp is simulated time; ``speed`` runs it faster than the wall clock. ``ros2.ros_args`` (``--ros-args``)
go to rclpy as a ROS 2 node's command line does (remaps, parameters). All publishers are
reliable (they match reliable and best-effort subscribers alike).

Lifts. Every storey's grid is loaded. With ``lift_delay`` the simulator plays the people who carry
the robot between storeys: when BIRS asks for a ride on ``/birs/lift`` (the storey change it waits
for, as JSON) and the robot is on the storey the ride leaves, it carries the robot after
``lift_delay`` seconds of simulated time to the lift's exit on the storey reached, facing as it
did (``robot.lift``: the same wait and exit pose as ``birs robot --drive sim --lift-delay``).
Odometry runs on through the ride without a jump, as a real robot's does when a lift moves it.
``/birs/truth_storey`` (``std_msgs/String``, latched) is the GlobalId of the storey the robot is
really on, ground truth like ``/birs/truth``. The supervisor still says ``cmd/lift_done`` to BIRS.
A request that cannot be met (another storey, bad JSON) is logged and ignored.
"""

from __future__ import annotations

import json
import logging
import math
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from geometry_msgs.msg import PoseStamped, Twist, TwistStamped
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import LaserScan
from std_msgs.msg import String

from birs_core.bim.load import load_building
from birs_core.mapping.rasterize import rasterize_building
from birs_core.navigation.as_built import AsBuilt, WorldMaker, world_maker
from birs_core.navigation.errors import NavigationError
from birs_core.navigation.free_floor import move_onto_floor
from birs_core.navigation.simulation import SimulatedRobot, SimulationConfig
from birs_core.navigation.world import make_world
from birs_core.robot import ros2_convert as conv
from birs_core.robot.config import Ros2Config
from birs_core.robot.drives import start_pose, start_space
from birs_core.robot.errors import RobotConfigError, RobotError
from birs_core.robot.lift import LiftWait, change_from_json, exit_pose
from birs_core.robot.ros2_graph import LATCHED
from birs_core.robot.ros2_session import RosSession
from birs_core.robot.ros2_tf import TfBroadcaster
from birs_core.topology.planner import StoreyChange

__all__ = ["Ros2Sim", "Ros2SimConfig"]

LOG = logging.getLogger("birs.ros2")

COVARIANCE_FLOOR = 1e-9  # the least variance reported: z, roll and pitch on a flat floor, a standing robot


@dataclass(frozen=True, slots=True)
class Ros2SimConfig:
    """What ``birs ros2-sim`` runs."""

    model: Path | None = None  # IFC or XML database; None: the sample building
    start_room: str | None = None  # where the robot starts; None: the first room of the first mapped storey
    seed: int = 0  # seeds the lidar and odometry noise
    speed: float = 1.0  # simulated time over wall time [-]
    laser_frame: str = "base_laser"  # the scans' frame (mounted at the base centre)
    cmd_vel_timeout: float = 0.5  # a command older than this is dropped [s of simulated time]
    max_lag: float = 0.5  # this far behind the wall clock, stop catching up [s]
    node_name: str = "birs_sim"
    lift_delay: float | None = None  # carry the robot this long after BIRS asks on /birs/lift [s]; None: never
    ros2: Ros2Config = field(default_factory=Ros2Config)  # namespace and topic names, as the robot's
    simulation: SimulationConfig = field(default_factory=SimulationConfig)
    as_built: AsBuilt | None = None  # the world as built, not as the model plans it (navigation/as_built.py)

    def __post_init__(self) -> None:
        for name in ("speed", "cmd_vel_timeout", "max_lag"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise RobotConfigError(f"Ros2SimConfig.{name} must be a finite number > 0, got {value!r}")
        delay = self.lift_delay
        if delay is not None and not (math.isfinite(delay) and delay >= 0.0):
            raise RobotConfigError(f"Ros2SimConfig.lift_delay must be a finite number >= 0, got {delay!r}")


class Ros2Sim:
    """The simulated Jackal on ROS 2; :meth:`run` steps it until :meth:`stop`. See the module docstring."""

    def __init__(self, config: Ros2SimConfig, *, clock: Callable[[], float] = time.monotonic) -> None:
        self.config = config
        self._clock = clock
        model = config.model
        if model is None:
            from birs_core.bim.sample_path import default_sample_path

            model = default_sample_path()
        building = load_building(Path(model))
        grids = rasterize_building(building)
        if not grids:
            raise RobotError(f"{model}: no storey has anything to map")
        space = start_space(building, grids, config.start_room, Path(model))
        assert space.storey is not None
        self.start = space
        self.grids = grids  # every storey's, for the lift
        self.storey: str = space.storey  # the storey the robot is really on
        world_of: WorldMaker = make_world
        if config.as_built is not None:
            try:
                world_of = world_maker(building, config.as_built)
            except NavigationError as exc:
                raise RobotConfigError(f"--as-built: {exc}") from None
        self.robot = SimulatedRobot(
            grids[space.storey], start_pose(space), np.random.default_rng(config.seed), config=config.simulation,
            world_of=world_of,
        )  # fmt: skip
        self._lock = threading.Lock()  # before any subscription: callbacks run on the executor's thread
        cfg = config.ros2
        self._session = RosSession(config.node_name, cfg.namespace.strip("/"), cfg.ros_args)
        node = self._session.node
        self._tf = TfBroadcaster(node, cfg.topic("/tf"), cfg.topic("/tf_static"))
        self._scan = node.create_publisher(LaserScan, cfg.topic(cfg.scan_topic), 5)
        self._odom = node.create_publisher(Odometry, cfg.topic(cfg.odom_topic), 10)
        self._clock_pub = node.create_publisher(Clock, cfg.topic("/clock"), 10)
        self._truth = node.create_publisher(PoseStamped, cfg.topic(cfg.truth_topic or "/birs/truth"), 10)
        self._truth_storey = node.create_publisher(String, cfg.topic("/birs/truth_storey"), LATCHED)
        kind = TwistStamped if cfg.cmd_vel_stamped else Twist
        node.create_subscription(kind, cfg.topic(cfg.cmd_vel_topic), self._on_cmd_vel, 10)
        self._asked = ""  # the last request read on /birs/lift, under _lock
        self._request: StoreyChange | None = None  # what it asks for, under _lock
        self._fresh = False  # a new request the run thread has not seen yet, under _lock
        self._ride: LiftWait | None = None  # the ride under way (the run thread's)
        self.rides = 0  # rides done
        if config.lift_delay is not None:
            node.create_subscription(String, cfg.topic("/birs/lift"), self._on_lift, LATCHED)
        self._truth_storey.publish(String(data=self.storey))
        self._cmd = (0.0, 0.0)
        self._cmd_t = -math.inf  # simulated time the command arrived [s]
        self._stop = threading.Event()
        lidar = config.simulation.lidar
        self._angle_min = float(self.robot.angles[0])
        self._angle_increment = float(self.robot.angles[1] - self.robot.angles[0]) if lidar.beams > 1 else 0.0

    def _on_cmd_vel(self, message: Twist | TwistStamped) -> None:
        v, w = conv.twist_from_msg(message)
        if not (math.isfinite(v) and math.isfinite(w)):
            return
        with self._lock:
            self._cmd = (v, w)
            self._cmd_t = self.robot.time

    @property
    def asked(self) -> str:
        """The last request read on ``/birs/lift`` (``""``: none)."""
        with self._lock:
            return self._asked

    def _on_lift(self, message: String) -> None:
        """BIRS's request for a ride (JSON), or ``""`` when it waits for none (the executor's thread)."""
        text = str(message.data)
        change: StoreyChange | None = None
        if text:
            try:
                change = change_from_json(json.loads(text))
            except (ValueError, RecursionError, RobotError) as exc:
                LOG.warning("/birs/lift: ignored, not a storey change: %s", str(exc)[:200])
        with self._lock:
            if text != self._asked:  # the same request again (a republication) is one ride
                self._asked, self._request, self._fresh = text, change, True

    def _carry(self) -> None:
        """Plan the ride asked for, and carry the robot when its delay is over (the run thread)."""
        robot = self.robot
        with self._lock:
            change, fresh, self._fresh = self._request, self._fresh, False
        if fresh:
            self._ride = None
            if change is not None and (change.from_storey != self.storey or change.to_storey not in self.grids):
                LOG.warning(
                    "/birs/lift: ignored, a ride from %s to %s while the robot is on %s",
                    change.from_storey, change.to_storey, self.storey,
                )  # fmt: skip
            elif change is not None:  # the people come: the ride starts now
                self._ride = LiftWait(change, robot.time, float(robot.truth[2]), float(robot.odom.pose[2]))
        ride = self._ride
        if ride is None or not ride.due(robot.time, self.config.lift_delay):
            return
        self._ride = None
        to = ride.change.to_storey
        assert to is not None
        x, y, yaw = exit_pose(ride, float(robot.odom.pose[2]))
        sim = self.config.simulation
        (x, y), moved = move_onto_floor(self.grids[to], (x, y, yaw), sim.jackal, sim.mission.snap_radius)
        if moved is not None:  # the landing door's centre, by the shaft walls: the landing's floor instead
            LOG.warning("/birs/lift: the lift exit %s", moved)
        try:
            robot.change_storey(self.grids[to], (x, y, yaw))
        except NavigationError as exc:
            LOG.warning("/birs/lift: the robot cannot be carried: %s", exc)
            return
        self.storey = to
        self.rides += 1
        self._truth_storey.publish(String(data=to))
        LOG.info("carried the robot to %s by %s %s", ride.change.to_storey_name, ride.change.kind, ride.change.vertical_name)

    def step(self) -> None:
        """One control period: publish what the robot senses, then move it with the newest command."""
        self._carry()
        robot = self.robot
        readings = robot.read()
        t = readings.t
        lidar = self.config.simulation.lidar
        if readings.scan is not None:
            ranges = np.where(readings.scan.ranges >= lidar.range_max, np.inf, readings.scan.ranges)
            self._scan.publish(
                conv.laserscan_msg(
                    t,
                    self.config.laser_frame,
                    ranges,
                    self._angle_min,
                    self._angle_increment,
                    lidar.range_min,
                    lidar.range_max,
                    scan_time=1.0 / self.config.simulation.lidar_rate,
                )
            )
        v, w = robot.robot.v, robot.robot.w
        odom = robot.odom
        base = self.config.ros2.base_frame
        self._odom.publish(
            conv.odometry_msg(
                t, readings.odometry, v, w, child=base, pose_variance=odom.variance,
                twist_variance=odom.twist_variance(v, w), floor=COVARIANCE_FLOOR,
            )
        )  # fmt: skip
        self._tf.send(t, "odom", base, readings.odometry)
        self._truth.publish(conv.pose_stamped_msg(t, robot.truth))
        self._clock_pub.publish(conv.clock_msg(t))
        with self._lock:
            fresh = t - self._cmd_t <= self.config.cmd_vel_timeout
            v, w = self._cmd if fresh else (0.0, 0.0)
        robot.command(v, w)

    def run(self) -> None:
        """Step at ``speed`` times real time until :meth:`stop`."""
        period = self.config.simulation.jackal.dt / self.config.speed
        wall0, k0 = self._clock(), self.robot.k
        while not self._stop.is_set():
            self.step()
            ahead = wall0 + (self.robot.k - k0) * period - self._clock()
            if ahead > 0.0:
                self._stop.wait(ahead)
            elif -ahead > self.config.max_lag:
                wall0, k0 = self._clock(), self.robot.k

    def stop(self) -> None:
        """Make :meth:`run` return after the current step (any thread, a signal handler)."""
        self._stop.set()

    def close(self) -> None:
        """Destroy the node (after :meth:`run` returned)."""
        self._stop.set()
        self._session.close()
