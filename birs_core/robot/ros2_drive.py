"""The ROS 2 drive: a real robot's ``/scan`` and ``/odom`` in, ``/cmd_vel`` out (a :class:`~birs_core.navigation.drive.Drive`).

The robot's driver stack publishes ``sensor_msgs/LaserScan`` and ``nav_msgs/Odometry`` and takes
``geometry_msgs/Twist`` (or ``TwistStamped``), as a Clearpath Jackal does. :class:`Ros2Drive`
subscribes to them with the sensor-data QoS (best effort: it matches reliable and best-effort
publishers), checks every message on the executor thread and keeps the newest good ones;
:meth:`Ros2Drive.read` hands them to the control loop.

What a real driver stack would do with bad data, it does here, each with a logged reason
(``birs.ros2`` logger, and :attr:`Ros2Drive.rejected` counts them by kind):

- a scan's ranges that are NaN, infinite, below ``range_min`` or above ``range_max`` are no
  returns (REP 117), kept as ``inf``; the scan itself is refused when its beam count disagrees
  with its angles or with the first scan's, when it is in another frame than ``laser_frame``,
  when it is older than the last one (out of order) or older than the newest odometry by more
  than the silence timeout (late);
- an odometry message older than the last one is refused, and so is one that jumps more than
  ``max_odom_jump`` metres from it; three jumps in a row mean the odometry was reset or belongs to
  another robot: it is taken as the new reference, and the mission under way fails;
- ``/scan`` or ``/odom`` silent for more than ``silence_timeout`` (0.5 s), or more than one
  publisher on either (two robots on one domain without namespaces), is a fault: the robot is
  stopped and the mission fails with a message naming the topic;
- ``/cmd_vel`` is guarded (``robot/ros2_cmd_vel.py``): another publisher on it is a warning and, by
  default, a fault; :meth:`Ros2Drive.refusal` refuses a mission nobody would obey (no subscriber,
  or one of the other type, ``Twist`` against ``TwistStamped``).

The drive's clock is the newest odometry stamp (the robot's clock, simulated time under
``birs ros2-sim``); silences are measured on the wall clock. Odometry is reported relative to the
first message received, so the navigator's map→odom correction starts at the start pose.
``/cmd_vel`` is published while a mission drives, then one zero twist when it stops; an idle
robot is left alone (a joystick can drive it). A ``TwistStamped`` carries the stamp of the
newest sensor reading it was computed from.
"""

from __future__ import annotations

import collections
import dataclasses
import logging
import math
import threading
import time
from collections.abc import Callable

import numpy as np
import numpy.typing as npt
from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped, Twist, TwistStamped
from nav_msgs.msg import Odometry
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
from sensor_msgs.msg import LaserScan
from tf2_msgs.msg import TFMessage

from birs_core.navigation.drive import ExternalPose, LaserReading, Readings, laser_to_base
from birs_core.navigation.navigator import NavigatorConfig, StepResult
from birs_core.navigation.odometry import compose, inverse
from birs_core.robot import ros2_convert as conv
from birs_core.robot.config import Ros2Config
from birs_core.robot.drive_site import DriveSite, OpenedDrive, Pace
from birs_core.robot.ros2_cmd_vel import CmdVelWatch, cmd_vel_refusal
from birs_core.robot.ros2_session import RosSession
from birs_core.robot.ros2_tf import MAP_FRAME, TF_QOS, TfBroadcaster

FloatArray = npt.NDArray[np.float64]

__all__ = ["Ros2Drive", "clean_ranges", "open_ros2_drive", "ros2_navigation"]

LOG = logging.getLogger("birs.ros2")

JUMPS_TO_RESET = 3  # this many odometry jumps in a row: a new reference, and the mission fails
GRAPH_CHECK_PERIOD = 0.5  # how often the publishers of /scan and /odom are counted [s]
TF_POSE_STD = (0.1, 0.1, 0.05)  # an estimate read from TF carries no covariance: this one [m, m, rad]


def clean_ranges(ranges: npt.ArrayLike, range_min: float, range_max: float) -> tuple[FloatArray, int]:
    """``ranges`` ``(B,)`` with every reading that is no return (REP 117) as ``inf``, and how many there were.

    >>> r, bad = clean_ranges([1.0, float("nan"), 0.01, 50.0, float("-inf")], 0.1, 30.0)
    >>> r.tolist(), bad
    ([1.0, inf, inf, inf, inf], 4)
    """
    r = np.asarray(ranges, dtype=np.float64).reshape(-1)
    ok = np.isfinite(r) & (r >= range_min) & (r <= range_max)
    return np.where(ok, r, np.inf), int(r.shape[0] - np.count_nonzero(ok))


class Ros2Drive:
    """A ROS 2 robot on ``session``'s node; see the module docstring. ``wake`` is called on every accepted scan."""

    def __init__(
        self,
        session: RosSession,
        config: Ros2Config,
        *,
        wake: Callable[[], None] = lambda: None,
        wall: Callable[[], float] = time.monotonic,
        announce: Callable[[str, str], None] = lambda kind, text: None,
        publish_commands: bool = True,
    ) -> None:
        self.config = config
        self._session = session
        node = session.node
        self._wake = wake
        self._wall = wall
        self._lock = threading.Lock()
        self.scan_topic = config.topic(config.scan_topic)
        self.odom_topic = config.topic(config.odom_topic)
        self.cmd_vel_topic = config.topic(config.cmd_vel_topic)
        self.rejected: collections.Counter[str] = collections.Counter()  # refused messages by kind
        self.filtered_beams = 0  # beams turned into no return
        self.published = 0  # twists published
        # the newest good data, under _lock
        self._odom_ref: FloatArray | None = None  # the first odometry pose: the reported frame's origin
        self._odom_raw: FloatArray | None = None  # the last accepted raw pose
        self._odom: FloatArray = np.zeros(3)  # the last accepted pose, relative to the reference
        self._odom_t = -math.inf  # its stamp [s]
        self._odom_wall = -math.inf  # when it arrived (wall clock) [s]
        self._speed = 0.0
        self._jumps = 0
        self._pending_fault = ""
        self._scan: LaserReading | None = None
        self._scan_t = -math.inf
        self._scan_wall = -math.inf
        self._beams: int | None = None
        self._pose: ExternalPose | None = None
        self._pose_t = -math.inf
        self._truth: FloatArray | None = None
        self._truth_wall = -math.inf
        self._started_wall = wall()
        self._publishers_fault = ""
        self._graph_checked = -math.inf
        self._last_stamp = 0.0
        self._moving = False  # the last twist published was not zero
        self._odom_frame = "odom"  # the odometry's frame, as its messages name it (under _lock)
        self._tf = TfBroadcaster(node, config.topic("/tf"), config.topic("/tf_static"))
        self._laser_sent = ""  # the laser frame whose mount went out on /tf_static
        self.pose_topic = config.topic(config.amcl_pose_topic)
        self.tf_topic = config.topic("/tf")
        self._pose_wall = -math.inf  # when the last good external estimate arrived (wall clock) [s]
        self._pose_cov: FloatArray = np.diag(np.square(TF_POSE_STD))  # the last /amcl_pose's covariance
        self._tf_t = -math.inf  # the stamp of the last estimate read from TF [s]
        if config.laser_frame:
            self._send_laser(config.laser_frame)
        sensor = qos_profile_sensor_data
        node.create_subscription(LaserScan, self.scan_topic, self._on_scan, sensor)
        node.create_subscription(Odometry, self.odom_topic, self._on_odom, sensor)
        if config.localisation == "external":
            # reliable and volatile: matches Nav2's amcl (reliable, transient local) and plain publishers
            reliable = QoSProfile(depth=5, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
            node.create_subscription(PoseWithCovarianceStamped, self.pose_topic, self._on_amcl_pose, reliable)
            node.create_subscription(TFMessage, self.tf_topic, self._on_tf, TF_QOS)
        if config.truth_topic:
            node.create_subscription(PoseStamped, config.topic(config.truth_topic), self._on_truth, sensor)
        kind = TwistStamped if config.cmd_vel_stamped else Twist
        # without commands (--drive nav2: Nav2's controller drives) BIRS is no second /cmd_vel publisher
        self._cmd = node.create_publisher(kind, self.cmd_vel_topic, 10) if publish_commands else None
        # and Nav2's controller is then the one /cmd_vel publisher, not another one to stop for
        self._cmd_watch = CmdVelWatch(node, self.cmd_vel_topic, config.cmd_vel_others, announce) if publish_commands else None

    # -- the subscriptions (the executor's thread) ------------------------------------------------

    def _reject(self, kind: str, why: str) -> None:
        self.rejected[kind] += 1
        count = self.rejected[kind]
        if count <= 3 or count % 100 == 0:  # a stream of bad messages is logged, not flooded
            LOG.warning("refused (%s, %d so far): %s", kind, count, why)

    def _on_scan(self, message: LaserScan) -> None:
        cfg = self.config
        s = conv.scan_from_msg(message)
        topic = self.scan_topic
        if cfg.laser_frame and s.frame != cfg.laser_frame:
            self._reject("scan frame", f"{topic}: frame {s.frame!r}, expected {cfg.laser_frame!r}")
            return
        n = s.ranges.shape[0]
        if not (math.isfinite(s.angle_increment) and s.angle_increment != 0.0 and n > 0):
            self._reject("scan angles", f"{topic}: {n} beams, angle_increment {s.angle_increment}")
            return
        expected = round((s.angle_max - s.angle_min) / s.angle_increment) + 1
        if abs(expected - n) > 1:  # drivers differ on whether angle_max is the last beam or one past it
            self._reject(
                "scan beams", f"{topic}: {n} ranges, but angle_min/max/increment give {expected} beams"
            )
            return
        if not (0.0 <= s.range_min < s.range_max) or not math.isfinite(s.range_max):
            self._reject("scan limits", f"{topic}: range_min {s.range_min}, range_max {s.range_max}")
            return
        with self._lock:
            if self._beams is not None and n != self._beams:
                self._reject("scan beams", f"{topic}: {n} beams, the first scan had {self._beams}")
                return
            if s.t <= self._scan_t:
                self._reject("scan order", f"{topic}: stamp {s.t:.3f} s is not after the last one {self._scan_t:.3f} s")
                return
            if self._odom_t > -math.inf and s.t < self._odom_t - cfg.silence_timeout:
                self._reject(
                    "scan late", f"{topic}: stamp {s.t:.3f} s is {self._odom_t - s.t:.2f} s behind the odometry"
                )
                return
            self._beams = n
            ranges, bad = clean_ranges(s.ranges, s.range_min, s.range_max)
            self.filtered_beams += bad
            ranges, angles = laser_to_base(ranges, s.angles, cfg.laser_mount)
            self._scan = LaserReading(s.t, ranges, angles)
            self._scan_t = s.t
            self._scan_wall = self._wall()
        if s.frame != self._laser_sent:
            self._send_laser(s.frame)
        self._wake()

    def _send_laser(self, frame: str) -> None:
        """The laser's mount as the static transform base_link → ``frame`` (the scans' frame)."""
        self._laser_sent = frame
        now = float(self._session.node.get_clock().now().nanoseconds) * 1e-9
        self._tf.send_static(now, self.config.base_frame, frame, self.config.laser_mount)

    def _on_odom(self, message: Odometry) -> None:
        t, raw, v, _ = conv.odometry_from_msg(message)
        topic = self.odom_topic
        if not (np.isfinite(raw).all() and math.isfinite(v) and math.isfinite(t)):
            self._reject("odom values", f"{topic}: non-finite pose or twist")
            return
        with self._lock:
            if t <= self._odom_t:
                self._reject("odom order", f"{topic}: stamp {t:.3f} s is not after the last one {self._odom_t:.3f} s")
                return
            if self._odom_raw is None or self._odom_ref is None:
                self._odom_ref = raw.copy()
            else:
                jump = math.hypot(raw[0] - self._odom_raw[0], raw[1] - self._odom_raw[1])
                if jump > self.config.max_odom_jump:
                    self._jumps += 1
                    self._reject("odom jump", f"{topic}: jumped {jump:.2f} m between two messages")
                    if self._jumps < JUMPS_TO_RESET:
                        return
                    # the odometry was reset (or is another robot's): carry on from here, but the
                    # mission under way cannot trust its estimate any more
                    self._odom_ref = compose(raw, inverse(self._odom))
                    self._pending_fault = f"{topic} jumped {jump:.1f} m: odometry cannot be trusted, robot stopped"
                    LOG.error("%s", self._pending_fault)
                self._jumps = 0
            self._odom_raw = raw.copy()
            self._odom_frame = str(message.header.frame_id) or "odom"
            self._odom = compose(inverse(self._odom_ref), raw)
            self._odom_t = t
            self._odom_wall = self._wall()
            self._speed = v

    def _wrong_frame(self, why: str) -> None:
        """An estimate BIRS cannot use: refused, and the mission under way fails (the robot stops)."""
        self._reject("pose frame", why)
        with self._lock:
            self._pending_fault = f"{why}: robot stopped"

    def _on_amcl_pose(self, message: PoseWithCovarianceStamped) -> None:
        t, frame, pose, cov = conv.pose_cov_from_msg(message)
        topic = self.pose_topic
        if frame != MAP_FRAME:
            self._wrong_frame(f"{topic}: a pose in frame {frame!r}, not the map frame {MAP_FRAME!r}")
            return
        if not (np.isfinite(pose).all() and np.isfinite(cov).all()):
            self._reject("pose values", f"{topic}: non-finite pose or covariance")
            return
        with self._lock:
            if t < self._pose_t:
                self._reject("pose order", f"{topic}: stamp {t:.3f} s is before the last one")
                return
            self._pose_t = t
            self._pose_cov = cov
            self._pose_wall = self._wall()
            self._pose = ExternalPose(t, pose, cov, self._odom.copy())

    def _on_tf(self, message: TFMessage) -> None:
        """The robot's own localisation on TF: map → odom (Nav2's amcl), or map → base_link."""
        base = self.config.base_frame
        for transform in message.transforms:
            t, parent, child, pose = conv.transform_from_msg(transform)
            with self._lock:
                odom_frame, raw = self._odom_frame, self._odom_raw
            if child not in (odom_frame, base) or (child == base and parent != MAP_FRAME):
                continue  # the rest of the tree (odom → base_link is the odometry's)
            if parent != MAP_FRAME:
                self._wrong_frame(f"{self.tf_topic}: {child} is placed in frame {parent!r}, not the map frame {MAP_FRAME!r}")
                continue
            if not np.isfinite(pose).all() or (child == odom_frame and raw is None):
                continue
            with self._lock:
                if t < self._tf_t:
                    continue
                self._tf_t = t
                in_map = compose(pose, raw) if child == odom_frame and raw is not None else pose
                self._pose_wall = self._wall()
                self._pose = ExternalPose(t, in_map, self._pose_cov.copy(), self._odom.copy())

    def _on_truth(self, message: PoseStamped) -> None:
        _, _, pose = conv.pose_stamped_from_msg(message)
        with self._lock:
            self._truth = pose
            self._truth_wall = self._wall()

    # -- the drive (the control loop's thread) -----------------------------------------------------

    def read(self) -> Readings:
        """The newest odometry, the scan and external pose since the last read, and any fault."""
        now = self._wall()
        self._check_publishers(now)
        with self._lock:
            scan, self._scan = self._scan, None
            pose, self._pose = self._pose, None
            fault, self._pending_fault = self._pending_fault, ""
            fault = fault or self._publishers_fault or self._silence(now) or self._pose_silence(now)
            truth = self._truth if now - self._truth_wall <= self.config.silence_timeout else None
            self._last_stamp = scan.t if scan is not None else max(self._odom_t, 0.0)
            return Readings(
                t=max(self._odom_t, 0.0),
                odometry=self._odom.copy(),
                speed=self._speed,
                scan=scan,
                pose=pose,
                truth=None if truth is None else truth.copy(),
                fault=fault,
            )

    def _silence(self, now: float) -> str:
        limit = self.config.silence_timeout
        for topic, last in ((self.odom_topic, self._odom_wall), (self.scan_topic, self._scan_wall)):
            if last == -math.inf:
                if now - self._started_wall > limit:
                    return f"no message on {topic} yet: robot stopped"
                return f"waiting for {topic}"
            if now - last > limit:
                return f"{topic} silent for {now - last:.2f} s (more than {limit:g} s): robot stopped"
        return ""

    def _pose_silence(self, now: float) -> str:
        """With ``localisation external``: a fault when no estimate came for ``pose_timeout``."""
        if self.config.localisation != "external":
            return ""
        limit = self.config.pose_timeout
        where = f"{self.pose_topic} or map → {self._odom_frame} on {self.tf_topic}"
        if self._pose_wall == -math.inf:
            if now - self._started_wall > limit:
                return f"no pose on {where} for {now - self._started_wall:.2f} s (more than {limit:g} s): robot stopped"
            return f"waiting for a pose on {where}"
        if now - self._pose_wall > limit:
            return f"no pose on {where} for {now - self._pose_wall:.2f} s (more than {limit:g} s): robot stopped"
        return ""

    def localised(self, result: StepResult) -> None:
        """After a cycle: BIRS's AMCL's map → odom on ``/tf`` for the scan it localised on.

        Nav2's amcl stamps it the scan's time plus ``transform_tolerance``, so that a listener
        can use it until the next scan; the ``odom`` frame is the odometry's own (its first
        message is the origin of the odometry the navigator sees). None with ``localisation
        external``: the robot's localisation broadcasts it.
        """
        scan = result.scan
        if scan is None or self.config.localisation != "amcl":
            return
        with self._lock:
            ref, frame = self._odom_ref, self._odom_frame
        if ref is None:
            return
        map_from_odom = compose(compose(scan.estimate, inverse(scan.odometry)), inverse(ref))
        self._tf.send(scan.t + self.config.transform_tolerance, MAP_FRAME, frame, map_from_odom)

    def _check_publishers(self, now: float) -> None:
        if now - self._graph_checked < GRAPH_CHECK_PERIOD:
            return
        self._graph_checked = now
        node = self._session.node
        for topic in (self.odom_topic, self.scan_topic):
            count = node.count_publishers(topic)
            if count > 1:
                self._publishers_fault = (
                    f"{count} publishers on {topic}: two robots on one ROS domain? "
                    "give each its own --ros-namespace or ROS_DOMAIN_ID; robot stopped"
                )
                return
        self._publishers_fault = "" if self._cmd_watch is None else self._cmd_watch.check()

    def refusal(self) -> str:
        """Why a mission cannot start now ("" when it can): nobody would obey its ``/cmd_vel``, or another
        node drives; nothing when BIRS publishes no commands (``--drive nav2``)."""
        if self._cmd_watch is None:
            return ""
        age = self._wall() - self._started_wall
        topic, stamped = self.cmd_vel_topic, self.config.cmd_vel_stamped
        return cmd_vel_refusal(self._session.node, topic, stamped=stamped, age=age) or self._cmd_watch.check()

    def command(self, v: float, w: float) -> None:
        """Publish ``(v, w)`` while moving, and one zero twist when the motion ends."""
        moving = v != 0.0 or w != 0.0
        if moving or self._moving:
            self._publish(v, w)
        self._moving = moving

    def stop(self) -> None:
        """Publish a zero twist now."""
        self._publish(0.0, 0.0)
        self._moving = False

    def close(self) -> None:
        """A last zero twist."""
        self.stop()

    def _publish(self, v: float, w: float) -> None:
        if self._cmd is None:
            return
        cfg = self.config
        self._cmd.publish(conv.twist_msg(v, w, stamped=cfg.cmd_vel_stamped, t=self._last_stamp, frame=cfg.base_frame))
        self.published += 1


def ros2_navigation(site: DriveSite) -> NavigatorConfig:
    """The navigation on a ROS 2 robot: the control rate's period, BIRS's AMCL or the robot's estimate."""
    cfg = site.config.ros2
    base = site.config.simulation.navigator
    return dataclasses.replace(
        base,
        control_period=1.0 / cfg.control_rate,
        localisation="external" if cfg.localisation == "external" else "amcl",
        range_max=math.inf,
        mission=dataclasses.replace(base.mission, max_no_progress_time=cfg.progress_timeout or None),
    )


def open_ros2_drive(site: DriveSite) -> OpenedDrive:
    """The ROS 2 drive for the mission service (``robot.drives.DRIVES["ros2"]``): its node, pace and navigation.

    The loop runs at ``control_rate`` (20 Hz) of wall-clock time and at once on every scan; no
    returns are ``inf``, so every finite range is a hit. A mission making no progress for
    ``progress_timeout`` fails: on a real robot, replanning on and on hides what holds it.
    """
    cfg = site.config.ros2
    session = RosSession(cfg.node_name, cfg.namespace.strip("/"), cfg.ros_args)
    drive = Ros2Drive(session, cfg, wake=site.wake, announce=site.announce)
    navigation = ros2_navigation(site)

    def close() -> None:
        drive.close()
        session.close()

    pace = Pace(1.0 / cfg.control_rate, catch_up=False)
    return OpenedDrive(drive, pace, navigation, np.zeros(3), close, stepped=drive.localised, refusal=drive.refusal)
