"""ROS 2 messages to and from BIRS's arrays and records: the one place message types are known.

Every conversion is a pure function of a message or of arrays, tested by round trips
(``tests/robot/test_ros2_convert.py``): ``LaserScan`` ↔ ranges and bearings ``(B,)``,
``Odometry`` ↔ pose ``(3,)`` and twist, ``OccupancyGrid`` ↔ :class:`~birs_core.mapping.grid.OccupancyGrid`
(same row order: row 0 at the south, values 0/100/-1 as map_server publishes them),
``Twist``/``TwistStamped`` ↔ ``(v, w)``, ``TransformStamped`` ↔ planar pose ``(3,)`` (TF), ``PoseWithCovarianceStamped`` ↔ pose and ``(3, 3)``
covariance, ``Path`` ↔ ``(N, 2)`` points, room footprints → ``MarkerArray``. Times are seconds
as floats on the caller's clock; yaw is the rotation about z. Arrays cross as buffers, never as
Python loops over beams or cells.

This module and the ones that talk to ROS 2 (``ros2_drive``, ``ros2_graph``, ``ros2_sim``, ``ros2_tf``) are the
only ones that import the ROS 2 message packages; nothing else in BIRS needs them.
"""

from __future__ import annotations

import array
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from builtin_interfaces.msg import Time
from geometry_msgs.msg import (
    Point,
    PoseStamped,
    PoseWithCovarianceStamped,
    Quaternion,
    Transform,
    TransformStamped,
    Twist,
    TwistStamped,
    Vector3,
)
from nav_msgs.msg import OccupancyGrid as GridMsg
from nav_msgs.msg import Odometry, Path
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import LaserScan
from std_msgs.msg import ColorRGBA, Header
from tf2_msgs.msg import TFMessage
from visualization_msgs.msg import Marker, MarkerArray

from birs_core.mapping.grid import OccupancyGrid

FloatArray = npt.NDArray[np.float64]

__all__ = [
    "RoomShape",
    "ScanArrays",
    "clock_msg",
    "grid_from_msg",
    "grid_to_msg",
    "header",
    "laserscan_msg",
    "odometry_covariance",
    "odometry_from_msg",
    "odometry_msg",
    "path_from_msg",
    "path_msg",
    "planar_covariance",
    "pose_cov_from_msg",
    "pose_cov_msg",
    "pose_stamped_from_msg",
    "pose_stamped_msg",
    "quaternion_yaw",
    "room_markers",
    "scan_from_msg",
    "seconds",
    "stamp",
    "tf_message",
    "transform_from_msg",
    "transform_msg",
    "twist_from_msg",
    "twist_msg",
    "yaw_quaternion",
]


def stamp(t: float) -> Time:
    """``t`` [s] as a ROS ``builtin_interfaces/Time`` (negative times clamp to 0).

    >>> s = stamp(12.25); (s.sec, s.nanosec)
    (12, 250000000)
    """
    ns = max(round(t * 1e9), 0)
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def seconds(time: Time) -> float:
    """A ROS time in seconds."""
    return float(time.sec) + float(time.nanosec) * 1e-9


def header(t: float, frame: str) -> Header:
    """A header stamped ``t`` [s] in ``frame``."""
    return Header(stamp=stamp(t), frame_id=frame)


def yaw_quaternion(yaw: float) -> Quaternion:
    """The rotation ``yaw`` [rad] about z."""
    return Quaternion(x=0.0, y=0.0, z=math.sin(yaw / 2.0), w=math.cos(yaw / 2.0))


def quaternion_yaw(q: Quaternion) -> float:
    """The yaw [rad] of a quaternion (its rotation about z; roll and pitch are ignored)."""
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def _floats(values: npt.ArrayLike) -> array.array[float]:
    out = array.array("f")
    out.frombytes(np.ascontiguousarray(values, dtype="<f4").tobytes())
    return out


# -- LaserScan ------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True, eq=False)
class ScanArrays:
    """A ``LaserScan`` as arrays: what the message says, unchecked."""

    t: float  # header stamp [s]
    frame: str  # header frame_id
    ranges: FloatArray  # (B,) as sent [m]
    angles: FloatArray  # (B,) angle_min + i * angle_increment [rad]
    range_min: float  # [m]
    range_max: float  # [m]
    angle_min: float  # [rad]
    angle_max: float  # [rad]
    angle_increment: float  # [rad]


def scan_from_msg(message: LaserScan) -> ScanArrays:
    """The ranges and bearings of ``message``, as sent (filtering is the drive's job)."""
    ranges = np.frombuffer(message.ranges, dtype=np.float32).astype(np.float64) if len(message.ranges) else np.zeros(0)
    inc = float(message.angle_increment)
    angles = float(message.angle_min) + inc * np.arange(ranges.shape[0], dtype=np.float64)
    return ScanArrays(
        t=seconds(message.header.stamp),
        frame=str(message.header.frame_id),
        ranges=ranges,
        angles=angles,
        range_min=float(message.range_min),
        range_max=float(message.range_max),
        angle_min=float(message.angle_min),
        angle_max=float(message.angle_max),
        angle_increment=inc,
    )


def laserscan_msg(
    t: float,
    frame: str,
    ranges: npt.ArrayLike,
    angle_min: float,
    angle_increment: float,
    range_min: float,
    range_max: float,
    scan_time: float = 0.0,
) -> LaserScan:
    """A ``LaserScan`` of ``ranges`` ``(B,)`` [m]; ``angle_max`` is the last beam's bearing (REP 117: no return is ``inf``)."""
    r = np.asarray(ranges, dtype=np.float64).reshape(-1)
    return LaserScan(
        header=header(t, frame),
        angle_min=float(angle_min),
        angle_max=float(angle_min + angle_increment * max(r.shape[0] - 1, 0)),
        angle_increment=float(angle_increment),
        time_increment=0.0,
        scan_time=float(scan_time),
        range_min=float(range_min),
        range_max=float(range_max),
        ranges=_floats(r),
    )


# -- Odometry ---------------------------------------------------------------------------------------


PLANAR = np.array([0, 1, 5])
"""Where x, y and yaw sit in a ROS 6 × 6 covariance (x, y, z, roll, pitch, yaw)."""


def planar_covariance(variance: npt.ArrayLike, floor: float = 0.0) -> FloatArray:
    """The row-major 6 × 6 covariance ``(36,)`` of a diagonal ``variance`` ``(3,)`` over x, y, yaw;
    every diagonal entry at least ``floor`` (z, roll and pitch of a robot on a floor are known).

    >>> planar_covariance([0.5, 0.25, 0.125], floor=1e-9).reshape(6, 6).diagonal().tolist()
    [0.5, 0.25, 1e-09, 1e-09, 1e-09, 0.125]
    """
    diag = np.full(6, float(floor))
    diag[PLANAR] = np.maximum(np.asarray(variance, dtype=np.float64).reshape(3), floor)
    return np.diag(diag).reshape(-1)


def odometry_msg(
    t: float,
    pose: npt.ArrayLike,
    v: float,
    w: float,
    frame: str = "odom",
    child: str = "base_link",
    *,
    pose_variance: npt.ArrayLike = (0.0, 0.0, 0.0),
    twist_variance: npt.ArrayLike = (0.0, 0.0, 0.0),
    floor: float = 0.0,
) -> Odometry:
    """An ``Odometry`` at ``pose`` ``(3,)`` in ``frame``, moving at ``v`` [m/s] and ``w`` [rad/s] in ``child``,
    with diagonal covariances from the variances ``(3,)`` over x, y, yaw (:func:`planar_covariance`)."""
    x, y, yaw = (float(c) for c in np.asarray(pose, dtype=np.float64).reshape(3))
    message = Odometry(header=header(t, frame), child_frame_id=child)
    message.pose.pose.position = Point(x=x, y=y, z=0.0)
    message.pose.pose.orientation = yaw_quaternion(yaw)
    message.pose.covariance = planar_covariance(pose_variance, floor)
    message.twist.twist.linear.x = float(v)
    message.twist.twist.angular.z = float(w)
    message.twist.covariance = planar_covariance(twist_variance, floor)
    return message


def odometry_covariance(message: Odometry) -> tuple[FloatArray, FloatArray]:
    """The pose and twist covariances ``(3, 3)`` over x, y, yaw of an ``Odometry``."""
    pose = np.asarray(message.pose.covariance, dtype=np.float64).reshape(6, 6)
    twist = np.asarray(message.twist.covariance, dtype=np.float64).reshape(6, 6)
    return pose[np.ix_(PLANAR, PLANAR)].copy(), twist[np.ix_(PLANAR, PLANAR)].copy()


def odometry_from_msg(message: Odometry) -> tuple[float, FloatArray, float, float]:
    """``(t [s], pose (3,), v [m/s], w [rad/s])`` of an ``Odometry``."""
    p = message.pose.pose
    pose = np.array([p.position.x, p.position.y, quaternion_yaw(p.orientation)], dtype=np.float64)
    tw = message.twist.twist
    return seconds(message.header.stamp), pose, float(tw.linear.x), float(tw.angular.z)


# -- Twist ----------------------------------------------------------------------------------------


def twist_msg(v: float, w: float, *, stamped: bool = False, t: float = 0.0, frame: str = "base_link") -> Twist | TwistStamped:
    """``(v, w)`` as a ``Twist``, or a ``TwistStamped`` stamped ``t`` in ``frame``."""
    twist = Twist()
    twist.linear.x = float(v)
    twist.angular.z = float(w)
    if stamped:
        return TwistStamped(header=header(t, frame), twist=twist)
    return twist


def twist_from_msg(message: Twist | TwistStamped) -> tuple[float, float]:
    """``(v [m/s], w [rad/s])`` of a ``Twist`` or ``TwistStamped``."""
    twist = message.twist if isinstance(message, TwistStamped) else message
    return float(twist.linear.x), float(twist.angular.z)


# -- TF ---------------------------------------------------------------------------------------------


def transform_msg(t: float, parent: str, child: str, pose: npt.ArrayLike) -> TransformStamped:
    """The transform ``parent`` → ``child`` stamped ``t`` [s]: ``child``'s planar pose ``(3,)`` in ``parent``."""
    x, y, yaw = (float(c) for c in np.asarray(pose, dtype=np.float64).reshape(3))
    return TransformStamped(
        header=header(t, parent),
        child_frame_id=child,
        transform=Transform(translation=Vector3(x=x, y=y, z=0.0), rotation=yaw_quaternion(yaw)),
    )


def transform_from_msg(message: TransformStamped) -> tuple[float, str, str, FloatArray]:
    """``(t [s], parent, child, pose (3,))`` of a ``TransformStamped`` (z, roll and pitch ignored)."""
    tr = message.transform
    pose = np.array([tr.translation.x, tr.translation.y, quaternion_yaw(tr.rotation)], dtype=np.float64)
    return seconds(message.header.stamp), str(message.header.frame_id), str(message.child_frame_id), pose


def tf_message(*transforms: TransformStamped) -> TFMessage:
    """A ``tf2_msgs/TFMessage`` of ``transforms``, as ``/tf`` and ``/tf_static`` carry them."""
    return TFMessage(transforms=list(transforms))


# -- poses ----------------------------------------------------------------------------------------


def pose_cov_msg(t: float, pose: npt.ArrayLike, covariance: npt.ArrayLike, frame: str = "map") -> PoseWithCovarianceStamped:
    """A ``PoseWithCovarianceStamped``: ``pose`` ``(3,)``, ``covariance`` ``(3, 3)`` over x, y, yaw into the 6 × 6."""
    x, y, yaw = (float(c) for c in np.asarray(pose, dtype=np.float64).reshape(3))
    cov3 = np.asarray(covariance, dtype=np.float64).reshape(3, 3)
    cov6 = np.zeros((6, 6))
    cov6[np.ix_(PLANAR, PLANAR)] = cov3
    message = PoseWithCovarianceStamped(header=header(t, frame))
    message.pose.pose.position = Point(x=x, y=y, z=0.0)
    message.pose.pose.orientation = yaw_quaternion(yaw)
    message.pose.covariance = cov6.reshape(-1)
    return message


def pose_cov_from_msg(message: PoseWithCovarianceStamped) -> tuple[float, str, FloatArray, FloatArray]:
    """``(t [s], frame, pose (3,), covariance (3, 3))`` of a ``PoseWithCovarianceStamped``."""
    p = message.pose.pose
    pose = np.array([p.position.x, p.position.y, quaternion_yaw(p.orientation)], dtype=np.float64)
    cov6 = np.asarray(message.pose.covariance, dtype=np.float64).reshape(6, 6)
    return seconds(message.header.stamp), str(message.header.frame_id), pose, cov6[np.ix_(PLANAR, PLANAR)].copy()


def pose_stamped_msg(t: float, pose: npt.ArrayLike, frame: str = "map") -> PoseStamped:
    """A ``PoseStamped`` at ``pose`` ``(3,)`` [m, m, rad]."""
    x, y, yaw = (float(c) for c in np.asarray(pose, dtype=np.float64).reshape(3))
    message = PoseStamped(header=header(t, frame))
    message.pose.position = Point(x=x, y=y, z=0.0)
    message.pose.orientation = yaw_quaternion(yaw)
    return message


def pose_stamped_from_msg(message: PoseStamped) -> tuple[float, str, FloatArray]:
    """``(t [s], frame, pose (3,))`` of a ``PoseStamped``."""
    p = message.pose
    return (
        seconds(message.header.stamp),
        str(message.header.frame_id),
        np.array([p.position.x, p.position.y, quaternion_yaw(p.orientation)], dtype=np.float64),
    )


def clock_msg(t: float) -> Clock:
    """``/clock`` at ``t`` [s]."""
    return Clock(clock=stamp(t))


# -- maps and paths -------------------------------------------------------------------------------


def grid_to_msg(grid: OccupancyGrid, t: float = 0.0, frame: str = "map", *, glass: bool = False) -> GridMsg:
    """``grid`` as a ``nav_msgs/OccupancyGrid``: its cells (0/100/-1), or with ``glass`` 100 on glass, 0 elsewhere."""
    h, w = grid.shape
    message = GridMsg(header=header(t, frame))
    message.info.map_load_time = stamp(t)
    message.info.resolution = float(grid.resolution)
    message.info.width = int(w)
    message.info.height = int(h)
    message.info.origin.position = Point(x=float(grid.origin[0]), y=float(grid.origin[1]), z=0.0)
    message.info.origin.orientation = yaw_quaternion(0.0)
    cells = np.where(grid.glass, np.int8(100), np.int8(0)) if glass else grid.cells
    data = array.array("b")
    data.frombytes(np.ascontiguousarray(cells, dtype=np.int8).tobytes())
    message.data = data
    return message


def grid_from_msg(message: GridMsg, storey: str = "", storey_name: str = "") -> OccupancyGrid:
    """The :class:`OccupancyGrid` of a ``nav_msgs/OccupancyGrid`` (no glass layer: all False)."""
    info = message.info
    h, w = int(info.height), int(info.width)
    cells = np.frombuffer(message.data, dtype=np.int8).reshape(h, w).copy()
    return OccupancyGrid(
        storey,
        storey_name,
        float(info.resolution),
        (float(info.origin.position.x), float(info.origin.position.y)),
        cells,
        np.zeros((h, w), dtype=np.bool_),
    )


def path_msg(t: float, points: npt.ArrayLike, frame: str = "map") -> Path:
    """A ``nav_msgs/Path`` through ``points`` ``(N, 2)`` [m], each pose facing the next."""
    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    yaw = np.zeros(p.shape[0])
    if p.shape[0] > 1:
        d = np.diff(p, axis=0)
        yaw[:-1] = np.arctan2(d[:, 1], d[:, 0])
        yaw[-1] = yaw[-2]
    message = Path(header=header(t, frame))
    message.poses = [pose_stamped_msg(t, (x, y, a), frame) for (x, y), a in zip(p.tolist(), yaw.tolist(), strict=True)]
    return message


def path_from_msg(message: Path) -> FloatArray:
    """The ``(N, 2)`` points [m] of a ``nav_msgs/Path``."""
    return np.array([[s.pose.position.x, s.pose.position.y] for s in message.poses], dtype=np.float64).reshape(-1, 2)


@dataclass(frozen=True, slots=True)
class RoomShape:
    """A room to draw: its footprint ring and label."""

    name: str  # display name
    ring: Sequence[Sequence[float]]  # outer ring [[x, y], ...] [m]
    center: tuple[float, float]  # where the label goes [m]
    hazard: bool


ROOM_COLOUR = ColorRGBA(r=0.12, g=0.47, b=0.71, a=0.9)  # the dashboard's blue
HAZARD_COLOUR = ColorRGBA(r=0.86, g=0.08, b=0.08, a=1.0)  # red
LABEL_COLOUR = ColorRGBA(r=0.1, g=0.1, b=0.1, a=1.0)


def room_markers(rooms: Sequence[RoomShape], t: float = 0.0, frame: str = "map", z: float = 0.0) -> MarkerArray:
    """Footprints (``LINE_STRIP``, hazard rooms red) and labels (``TEXT_VIEW_FACING``) of ``rooms``.

    A ``DELETEALL`` marker comes first, so a republication replaces the whole set in RViz.
    """
    out = MarkerArray()
    clear = Marker(header=header(t, frame), ns="birs_rooms", id=0, action=Marker.DELETEALL)
    out.markers.append(clear)
    for i, room in enumerate(rooms):
        colour = HAZARD_COLOUR if room.hazard else ROOM_COLOUR
        outline = Marker(header=header(t, frame), ns="birs_rooms", id=2 * i + 1, type=Marker.LINE_STRIP)
        outline.action = Marker.ADD
        outline.scale.x = 0.08 if room.hazard else 0.04
        outline.color = colour
        outline.pose.orientation = yaw_quaternion(0.0)
        ring = [Point(x=float(x), y=float(y), z=z) for x, y, *_ in room.ring]
        if ring and (ring[0].x, ring[0].y) != (ring[-1].x, ring[-1].y):
            ring.append(ring[0])
        outline.points = ring
        label = Marker(header=header(t, frame), ns="birs_labels", id=2 * i + 2, type=Marker.TEXT_VIEW_FACING)
        label.action = Marker.ADD
        label.scale.z = 0.5
        label.color = HAZARD_COLOUR if room.hazard else LABEL_COLOUR
        label.pose.position = Point(x=float(room.center[0]), y=float(room.center[1]), z=z + 0.5)
        label.pose.orientation = yaw_quaternion(0.0)
        label.text = room.name + (" (hazard)" if room.hazard else "")
        out.markers += [outline, label]
    return out
