"""A mission's scans read from its ROS 2 bag (``robot/mission_bag.py``): the comparison's :class:`ScanLog`.

The bag holds every ``/scan`` (``sensor_msgs/LaserScan``, in ``base_link``) and, every control
cycle, the estimate on ``/birs/pose`` (``PoseWithCovarianceStamped``); the mission record names
the bag and each stay's time range (``MissionRecord.bag``). Each scan takes the last estimate
stamped at or before it (the cycle that read the scan publishes both at one stamp), the x, y,
yaw block of its covariance, and the storey and room of the stay its stamp falls in. Scans with
another beam count than the first are left out (one layout per log). A bag that cannot be read
(damaged, cut short, missing) is one :class:`ScanLogError` line.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from birs_core.inspection.errors import MissionNotFound, NoScans, ScanLogError
from birs_core.inspection.scans import ScanLog
from birs_core.robot.mission_record import MissionRecord, MissionRecordError, read_missions

__all__ = ["mission_with_bag", "scans_from_bag"]

_XYYAW = np.array([0, 1, 5])  # x, y and yaw in a 6 x 6 ROS covariance


def mission_with_bag(missions: Path, mission_id: str | None) -> MissionRecord:
    """The record of ``mission_id`` in the missions file (None: the newest with a bag), bag and all."""
    try:
        records = [r for r in read_missions(missions).records if r.bag is not None and r.bag.messages > 0]
    except MissionRecordError as exc:
        raise MissionNotFound(str(exc)) from None
    if mission_id is None:
        if not records:
            raise MissionNotFound(f"no mission recorded with a bag in {missions}")
        return records[-1]
    for record in records:
        if record.mission_id == mission_id:
            return record
    listed = ", ".join(r.mission_id for r in records[-5:]) or "none"
    raise MissionNotFound(f"no mission {mission_id!r} with a bag in {missions} (missions: {listed})")


def scans_from_bag(record: MissionRecord, missions: Path, model: str) -> ScanLog:
    """The scans of ``record``'s bag (beside the ``missions`` file) as a log of model fingerprint ``model``."""
    bag = record.bag
    if bag is None:
        raise ScanLogError(f"mission {record.mission_id!r} has no bag")
    folder = missions.parent / bag.path
    try:
        from rosbags.rosbag2 import Reader
        from rosbags.typesys import Stores, get_typestore

        store = get_typestore(Stores.ROS2_JAZZY)
        scans: list[tuple[int, float, float, float, npt.NDArray[np.float32]]] = []
        poses: list[tuple[int, float, float, float, npt.NDArray[np.float64]]] = []
        with Reader(folder) as reader:
            wanted = [c for c in reader.connections if c.topic in ("/scan", "/birs/pose")]
            for connection, stamp, raw in reader.messages(connections=wanted):
                m: Any = store.deserialize_cdr(raw, connection.msgtype)  # a generated message class
                if connection.topic == "/scan":
                    ranges = np.asarray(m.ranges, dtype=np.float32)
                    scans.append((stamp, m.angle_min, m.angle_increment, m.range_max, ranges))
                else:
                    q = m.pose.pose.orientation
                    p = m.pose.pose.position
                    cov = np.asarray(m.pose.covariance, dtype=np.float64).reshape(6, 6)[np.ix_(_XYYAW, _XYYAW)]
                    poses.append((stamp, p.x, p.y, 2.0 * math.atan2(q.z, q.w), cov))
    except ScanLogError:
        raise
    except Exception as exc:  # rosbags' ReaderError, a cut file's struct error, a missing folder
        raise ScanLogError(f"{folder}: the mission's bag cannot be read: {exc}") from None
    if not scans or not poses or not bag.rooms:
        raise NoScans(f"{folder}: the mission's bag holds no scans with a pose in a room")
    beams = scans[0][4].shape[0]
    scans = [s for s in scans if s[4].shape[0] == beams]
    pose_t = np.array([p[0] for p in poses], dtype=np.int64)
    scan_t = np.array([s[0] for s in scans], dtype=np.int64)
    at = np.searchsorted(pose_t, scan_t, side="right") - 1  # the last estimate at or before each scan
    keep = at >= 0
    at, scan_t = at[keep], scan_t[keep]
    kept = [s for s, k in zip(scans, keep, strict=True) if k]
    if not kept:
        raise NoScans(f"{folder}: no scan of the bag has a pose before it")
    xyyaw = np.array([p[1:4] for p in poses], dtype=np.float64)[at]
    covariance = np.stack([p[4] for p in poses])[at]
    since = (scan_t - bag.ns(0.0)) / 1e9  # [s] since the mission began
    storeys = tuple(dict.fromkeys(r.storey for r in bag.rooms))
    rooms = tuple(dict.fromkeys(r.room for r in bag.rooms))
    starts = np.array([r.entered for r in bag.rooms], dtype=np.float64)
    stay = np.searchsorted(starts, since, side="right") - 1  # the stay each scan falls in
    ends = np.array([math.inf if r.left is None else r.left for r in bag.rooms], dtype=np.float64)
    inside = (stay >= 0) & (since <= ends[np.maximum(stay, 0)] + 1e-9)
    room_of = np.array([rooms.index(r.room) for r in bag.rooms] + [-1], dtype=np.int32)
    storey_of = np.array([storeys.index(r.storey) for r in bag.rooms] + [0], dtype=np.int32)
    pick = np.where(inside, stay, len(bag.rooms))  # the appended -1 / 0 for a scan in no stay
    a0, inc, range_max = kept[0][1], kept[0][2], kept[0][3]
    return ScanLog(
        mission=record.mission_id or "mission",
        model=model,
        t=since.astype(np.float64),
        pose=xyyaw,
        covariance=covariance,
        angles=a0 + inc * np.arange(beams, dtype=np.float64),
        ranges=np.stack([s[4] for s in kept]).astype(np.float32),
        range_max=float(range_max),
        storeys=storeys,
        storey_index=storey_of[pick],
        rooms=rooms,
        room_index=room_of[pick],
    )
