"""One ROS 2 bag (MCAP) per mission: what the robot sensed, written off the control loop (issue 23).

The paper sends a robot to collect data; a mission record says where it went, the bag keeps what
it sensed there, so that the as-built data can be compared with the as-planned model room by
room. :class:`MissionBag` takes one sample a control cycle from the
:class:`~birs_core.navigation.drive.Readings` every drive produces (the simulated Jackal's and the
ROS 2 drive's alike) and the cycle's :class:`~birs_core.navigation.navigator.StepResult`, and a
writer thread turns them into ROS 2 messages written with ``rosbags``:

========================  ========================================  ===============================
topic                     type                                      what
========================  ========================================  ===============================
``/scan``                 ``sensor_msgs/msg/LaserScan``             each scan, in ``base_link`` [m]
``/birs/pose``            ``geometry_msgs/msg/PoseWithCovarianceStamped``  the estimate, ``map`` frame
``/odom``                 ``nav_msgs/msg/Odometry``                 the odometry, ``odom`` frame
``/birs/room``            ``std_msgs/msg/String``                   JSON ``{room, name, storey,
                                                                    storey_name}`` at each change
``/birs/truth``           ``geometry_msgs/msg/PoseStamped``         the simulator's true pose
========================  ========================================  ===============================

Times: every stamp is the mission's start (wall clock, UTC, the record's ``started``) plus the
mission clock since then, so that a stay ``entered`` at 12.5 s in the record is at
``BagRef.ns(12.5)`` in the bag, whatever clock the drive runs (a simulation four times faster
than the wall, a ROS clock).

The loop thread only builds a tuple and appends it to a bounded deque (a few microseconds, no
lock, no thread woken: the writer drains it every :attr:`BagConfig.poll`); when it is full the sample is dropped and counted (or, for a headless simulation whose clock
does not follow the wall, :attr:`BagConfig.wait` makes the loop wait). Nothing that goes wrong
with the bag stops the mission: a folder that cannot be made, a write that fails, a disk that
fills (the bag is closed while :attr:`BagConfig.reserve_mb` is still free, so its index fits),
each is one announcement and the mission goes on unrecorded. A bag is closed at
:attr:`BagConfig.max_mb`. Bags older than :attr:`BagConfig.keep_days` are removed when a mission
begins, and what was removed is said.
"""

from __future__ import annotations

import collections
import contextlib
import datetime as dt
import errno
import json
import math
import os
import secrets
import shutil
import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
import numpy.typing as npt

from birs_core.navigation.drive import Drive, Readings
from birs_core.navigation.mission import RoomVisit
from birs_core.navigation.navigator import StepResult
from birs_core.robot.errors import RobotConfigError
from birs_core.robot.mission_record import BagRef, BagRoom

__all__ = [
    "BagConfig",
    "MissionBag",
    "ReadingsTap",
    "bags_folder",
    "laser_scan_beams",
    "new_mission_id",
    "remove_old_bags",
]

FloatArray = npt.NDArray[np.float64]
Announce = Callable[[str, str], None]  # (kind, message): "error", "warning" or "recorded"

MB = 1_000_000  # [bytes]
_RECORD_OVERHEAD = 31 + 16  # an MCAP message record's header and its index entry [bytes]
_SUMMARY_MARGIN = 64 * 1024  # kept below the cap for the chunk indexes, schemas and metadata [bytes]
_EPOCH = dt.datetime(1970, 1, 1, tzinfo=dt.UTC)
_DISK_CHECK = 1 << 20  # the free space is checked after each MiB written [bytes]
_RESERVE = 1 << 20  # disk kept back per open bag, to close it when the disk fills [bytes]
_CHUNK = 1 << 18  # a chunk is closed at this size (rosbags closes at 1 MiB, holding the interpreter longer) [bytes]


@dataclass(frozen=True, slots=True)
class BagConfig:
    """How the robot records its missions' bags; every default in one place."""

    max_mb: float = 200.0  # a bag is closed when it would grow past this [MB]; 0: no bags
    keep_days: float | None = None  # bags older than this are removed when a mission begins; None: all kept
    queue: int = 4096  # samples waiting for the writer thread; beyond, they are dropped and counted
    reserve_mb: float = 16.0  # the bag is closed while the disk still has this much free [MB]
    wait: bool = False  # a full queue makes the loop wait instead (a simulated clock that does not follow the wall)
    close_timeout: float = 10.0  # how long a mission's end waits for its bag to be closed [s]
    poll: float = 0.05  # the writer takes what the loop handed over this often [s]
    range_max: float = 30.0  # the lidar's range written in each LaserScan [m]

    def __post_init__(self) -> None:
        if not (math.isfinite(self.max_mb) and self.max_mb >= 0.0):
            raise RobotConfigError(f"--bag-max-mb must be a number of MB >= 0, got {self.max_mb!r}")
        if self.keep_days is not None and not (math.isfinite(self.keep_days) and self.keep_days >= 0.0):
            raise RobotConfigError(f"--bag-keep-days must be a number of days >= 0, got {self.keep_days!r}")
        if self.queue < 1 or not (math.isfinite(self.reserve_mb) and self.reserve_mb >= 0.0):
            raise RobotConfigError("BagConfig.queue must be >= 1 and reserve_mb >= 0")
        if not (self.close_timeout > 0.0 and self.range_max > 0.0 and self.poll > 0.0):
            raise RobotConfigError("BagConfig.close_timeout, range_max and poll must be > 0")

    @property
    def enabled(self) -> bool:
        """Whether missions are recorded in bags at all."""
        return self.max_mb > 0.0


def new_mission_id(robot_id: str, started: dt.datetime) -> str:
    """A mission's id: sortable by its start, unique across robots and restarts; a folder name too.

    >>> new_mission_id("jackal", dt.datetime(2026, 12, 25, 4, 20, 42, tzinfo=dt.UTC))[:23]
    '20261225-042042-jackal-'
    """
    return f"{started.astimezone(dt.UTC):%Y%m%d-%H%M%S}-{robot_id}-{secrets.token_hex(3)}"


def bags_folder(missions_file: Path) -> Path:
    """The bags' folder beside the missions file: ``x.missions.jsonl`` → ``x.bags``.

    >>> bags_folder(Path("/site/tour-b.missions.jsonl")).as_posix()
    '/site/tour-b.bags'
    """
    name = missions_file.name
    stem = name.removesuffix(".missions.jsonl") if name.endswith(".missions.jsonl") else missions_file.stem
    return missions_file.with_name(f"{stem}.bags")


def remove_old_bags(folder: Path, keep_days: float, now: float) -> list[str]:
    """Remove the bags in ``folder`` last written more than ``keep_days`` before ``now`` (epoch [s]).

    Only folders that are bags (a ``metadata.yaml`` or an ``.mcap`` file inside) are touched;
    the names of those removed come back, oldest first. A bag that cannot be removed is left.
    """
    try:
        entries = list(folder.iterdir())
    except OSError:
        return []
    old: list[tuple[float, Path]] = []
    for entry in entries:
        try:
            if not entry.is_dir() or not ((entry / "metadata.yaml").exists() or any(entry.glob("*.mcap"))):
                continue
            written = entry.stat().st_mtime
        except OSError:
            continue
        if now - written > keep_days * 86400.0:
            old.append((written, entry))
    removed = []
    for _, entry in sorted(old):
        try:
            shutil.rmtree(entry)
        except OSError:
            continue
        removed.append(entry.name)
    return removed


def laser_scan_beams(ranges: FloatArray, angles: FloatArray) -> tuple[float, float, npt.NDArray[np.float32]]:
    """``(angle_min, angle_increment, ranges)`` of a LaserScan holding beams ``(B,)`` [m] at ``angles`` [rad].

    A LaserScan's bearings are evenly spaced; beams re-expressed from a laser mounted off the
    base centre are not quite, so they are put in the nearest of ``B`` even bins between the
    smallest and largest bearing, the nearest return winning a bin.

    >>> a0, inc, r = laser_scan_beams(np.array([1.0, 2.0, np.inf]), np.array([-0.1, 0.0, 0.1]))
    >>> round(a0, 3), round(inc, 3), r.tolist()
    (-0.1, 0.1, [1.0, 2.0, inf])
    """
    n = ranges.shape[0]
    if n < 2:
        return (float(angles[0]) if n else 0.0), 0.0, ranges.astype(np.float32)
    lo, hi = float(angles.min()), float(angles.max())
    inc = (hi - lo) / (n - 1)
    even = lo + inc * np.arange(n)
    if inc > 0.0 and float(np.max(np.abs(angles - even))) <= 1e-6:
        return lo, inc, ranges.astype(np.float32)
    out = np.full(n, np.inf, dtype=np.float64)
    if inc > 0.0:
        bins = np.clip(np.rint((angles - lo) / inc).astype(np.int64), 0, n - 1)
        np.minimum.at(out, bins, ranges)
    return lo, inc, out.astype(np.float32)


class ReadingsTap:
    """A drive that keeps its last :class:`Readings`: the navigator reads through it, the bag records them."""

    def __init__(self, drive: Drive) -> None:
        self.drive = drive
        self.last: Readings | None = None

    def read(self) -> Readings:
        """The drive's readings, kept."""
        self.last = self.drive.read()
        return self.last

    def command(self, v: float, w: float) -> None:
        """As the drive's."""
        self.drive.command(v, w)

    def stop(self) -> None:
        """As the drive's."""
        self.drive.stop()


class _Sample(NamedTuple):
    """One control cycle, as the loop hands it over (references to arrays nobody changes later)."""

    t: float  # mission clock [s]
    readings: Readings
    estimate: FloatArray  # (3,)
    covariance: FloatArray  # (3, 3)
    room: RoomVisit | None  # the stay under way (the record's), None before the first room
    storey: str  # GlobalId


@dataclass(slots=True)
class _Stats:
    messages: int = 0
    bytes: int = 0
    closed: str = "complete"  # complete | size cap | disk full | error | not written
    error: str = ""


class MissionBag:
    """The bag of one mission under way: :meth:`sample` on the loop thread, a writer thread behind it.

    ``folder`` is the bags' folder (:func:`bags_folder`), ``relative_to`` the folder the record's
    path is relative to (the missions file's); ``started`` and ``clock_start`` pin the bag's
    time to the record's. ``storeys`` names the storeys by GlobalId; ``announce(kind, message)``
    says what went wrong (``error``), what the bag lacks (``warning``: its cap reached, samples
    dropped) or what was done (``recorded``: old bags removed), from the writer thread.
    """

    def __init__(
        self,
        folder: Path,
        mission_id: str,
        *,
        started: dt.datetime,
        clock_start: float,
        config: BagConfig,
        announce: Announce,
        relative_to: Path,
        storeys: dict[str, str] | None = None,
    ) -> None:
        self.path = folder / mission_id
        self.mission_id = mission_id
        self.config = config
        self.relative = _relative(self.path, relative_to)
        self.start_us = (started.astimezone(dt.UTC) - _EPOCH) // dt.timedelta(microseconds=1)  # exact
        self.start_ns = self.start_us * 1000
        self.clock_start = clock_start
        self._announce = announce
        self._storeys = storeys or {}
        # a deque, not a queue.Queue: appending takes no lock and wakes no thread, so the loop never
        # hands the interpreter over to the writer; the writer drains it every ``poll`` seconds
        self._queue: collections.deque[_Sample] = collections.deque()
        self._done = threading.Event()
        self.dropped = 0
        self._stats = _Stats()
        self._rooms: list[BagRoom] = []
        self._room_key: tuple[str, float] | None = None
        self._closed = False
        self._last_t = self._end_t = clock_start
        self._then: Callable[[BagRef], None] | None = None
        self._after: threading.Thread | None = None
        self._thread = threading.Thread(target=self._write_all, name=f"birs-bag-{mission_id}", daemon=True)
        self._thread.start()

    # -- the loop thread ----------------------------------------------------------------------

    def sample(
        self, t: float, readings: Readings, result: StepResult, room: RoomVisit | None, storey: str
    ) -> None:
        """One control cycle at mission clock ``t`` [s]: handed to the writer, or dropped and counted."""
        if self._closed:
            return
        self._last_t = t
        item = _Sample(t, readings, result.estimate, result.covariance, room, storey)
        if len(self._queue) >= self.config.queue and self.config.wait:
            deadline = time.monotonic() + self.config.close_timeout
            while len(self._queue) >= self.config.queue and time.monotonic() < deadline and self._thread.is_alive():
                time.sleep(self.config.poll / 10)
        if len(self._queue) >= self.config.queue:
            self.dropped += 1
            if self.dropped == 1:
                self._announce("warning", "the bag's writer fell behind: samples are dropped and counted")
            return
        self._queue.append(item)
        key = None if room is None else (room.space_id, room.entered)
        if key != self._room_key and room is not None:
            self._room_key = key
            self._end_room(self._since(room.entered))
            self._rooms.append(BagRoom(room.space_id, room.name, storey, self._since(room.entered), None))

    def close(self, t: float | None = None) -> BagRef:
        """Close the bag at mission clock ``t`` [s] (default: the last sample's), waiting for the
        writer at most :attr:`BagConfig.close_timeout`, and say what it holds (a headless run)."""
        self._end(t)
        self._thread.join(self.config.close_timeout)
        return self._ref("still being written" if self._thread.is_alive() else self._stats.closed)

    def finish(
        self, then: Callable[[BagRef], None], t: float | None = None, after: threading.Thread | None = None
    ) -> threading.Thread:
        """Close the bag at mission clock ``t`` [s] without waiting: the writer thread, once the
        bag is closed (and ``after``, the bag before it, is done), calls ``then`` with what it
        holds. The loop thread's part: a few microseconds. The writer thread comes back."""
        self._then, self._after = then, after
        self._end(t)
        return self._thread

    def _end(self, t: float | None) -> None:
        if self._closed:
            return
        self._closed = True
        self._end_t = self._last_t if t is None else t
        self._end_room(self._since(self._end_t))
        self._done.set()  # after every field the writer reads at its end

    def _ref(self, closed: str) -> BagRef:
        stats = self._stats
        return BagRef(
            path=self.relative,
            start_us=self.start_us,
            end=self._since(self._end_t),
            messages=stats.messages,
            dropped=self.dropped,
            bytes=stats.bytes,
            closed=closed,
            rooms=tuple(self._rooms),
        )

    def _since(self, t: float) -> float:
        """Mission clock ``t`` as seconds since the mission began, to the nanosecond."""
        return round(t - self.clock_start, 9)

    def _ns(self, t: float) -> int:
        return self.start_ns + round((t - self.clock_start) * 1e9)

    def _end_room(self, since: float) -> None:
        if self._rooms and self._rooms[-1].left is None:
            last = self._rooms[-1]
            self._rooms[-1] = BagRoom(last.room, last.name, last.storey, last.entered, since)

    # -- the writer thread ----------------------------------------------------------------------

    def _write_all(self) -> None:
        """Open the bag, write every sample until the sentinel, close it valid; never raises."""
        cfg = self.config
        # The mission's first cycles go first: opening the bag (a folder scan, the MCAP header and
        # schemas, in Python) would hold the interpreter while the loop plans and starts the robot
        # (issue 24: goal -> first moving pose). The samples of this wait queue up meanwhile.
        self._done.wait(cfg.poll)
        if cfg.keep_days is not None:
            removed = remove_old_bags(self.path.parent, cfg.keep_days, time.time())
            if removed:
                self._announce("recorded", _removed_words(removed, cfg.keep_days))
        out: _Output | None = None
        try:
            out = _Output(self.path, self._storeys, cfg.range_max)
        except Exception as exc:  # a folder that cannot be made, a bag already there: one error
            self._stats.closed = "not written"
            self._fail(f"the mission is not recorded in a bag: {_why(exc)}")
        free_check = _DISK_CHECK
        while True:
            if not self._queue:
                if self._done.is_set():
                    break
                self._done.wait(self.config.poll)
                continue
            item = self._queue.popleft()
            time.sleep(0)  # between two samples, the loop thread takes the interpreter if it waits
            if out is None:
                continue
            try:
                scan, room = item.readings.scan, item.room
                size = out.write(
                    item, self._ns(item.t), 0 if scan is None else self._ns(scan.t),
                    0 if room is None else self._ns(room.entered),
                )  # fmt: skip
            except Exception as exc:  # a write refused: close what is written, record no more
                full = isinstance(exc, OSError) and exc.errno == errno.ENOSPC
                self._stats.closed = "disk full" if full else "error"
                self._fail(f"the bag stopped recording at {item.t - self.clock_start:.1f} s: {_why(exc)}")
                if not out.salvage():
                    self._stats.closed = "error"
                self._stats.messages, self._stats.bytes = out.messages, out.bytes
                out = None
                continue
            self._stats.messages = out.messages
            self._stats.bytes = out.bytes
            if out.bytes + size + _SUMMARY_MARGIN > cfg.max_mb * MB:
                self._stats.closed = "size cap"
                self._announce(
                    "warning",
                    f"the bag reached its {cfg.max_mb:g} MB cap at {item.t - self.clock_start:.1f} s: "
                    "the rest of the mission is not in it",
                )
                self._finish(out)
                out = None
            elif out.bytes >= free_check:
                free_check = out.bytes + _DISK_CHECK
                if _free_bytes(self.path) < cfg.reserve_mb * MB:
                    self._stats.closed = "disk full"
                    self._fail(
                        f"the disk is nearly full: the bag is closed at {item.t - self.clock_start:.1f} s "
                        "and the mission goes on unrecorded"
                    )
                    self._finish(out)
                    out = None
        if out is not None:
            self._finish(out)
        then, after = self._then, self._after
        if then is None:
            return
        if after is not None:
            after.join()  # the missions file keeps the missions in the order they ended
        try:
            then(self._ref(self._stats.closed))
        except Exception as exc:  # the record's own errors are its business; a bug here is said
            self._announce("error", f"the mission's record could not be kept: {_why(exc)}")

    def _finish(self, out: _Output) -> None:
        """Close the bag; a close the disk refuses salvages it (:meth:`_Output.salvage`), said once."""
        try:
            out.close()
        except Exception as exc:
            full = isinstance(exc, OSError) and exc.errno == errno.ENOSPC
            self._fail(f"the bag could not be closed at once: {_why(exc)}")
            self._stats.closed = ("disk full" if full else "error") if out.salvage() else "error"
        self._stats.messages = out.messages
        self._stats.bytes = out.bytes

    def _fail(self, message: str) -> None:
        if not self._stats.error:  # one error event per bag
            self._stats.error = message
            self._announce("error", message)


# indirection for the tests, which fill a disk without filling one
_free_bytes: Callable[[Path], int] = lambda path: shutil.disk_usage(path).free  # noqa: E731


def _relative(path: Path, base: Path) -> str:
    try:
        return path.relative_to(base).as_posix()
    except ValueError:
        return path.as_posix()


def _why(exc: BaseException) -> str:
    if isinstance(exc, OSError):
        return f"{exc.filename or ''}{': ' if exc.filename else ''}{exc.strerror or exc}"
    return str(exc) or type(exc).__name__


def _removed_words(removed: Sequence[str], days: float) -> str:
    shown = ", ".join(removed[:5]) + (f" and {len(removed) - 5} more" if len(removed) > 5 else "")
    return f"removed {len(removed)} bag{'s' if len(removed) > 1 else ''} older than {days:g} days: {shown}"


class _Output:
    """The open rosbags writer and its connections (writer thread only); rosbags imported here only."""

    def __init__(self, path: Path, storeys: dict[str, str], range_max: float) -> None:
        from rosbags.rosbag2 import StoragePlugin, Writer
        from rosbags.typesys import Stores, get_typestore

        self.typestore = ts = get_typestore(Stores.ROS2_JAZZY)
        self.t = ts.types
        path.parent.mkdir(parents=True, exist_ok=True)
        self.writer = Writer(path, version=9, storage_plugin=StoragePlugin.MCAP)
        self.writer.open()
        self._open = True
        self._reserve = path / ".reserve"  # room kept back to close the bag on a disk that fills
        _take_room(self._reserve, _RESERVE)
        self._good = self._position()  # where the last whole chunk ends in the MCAP file [bytes]
        add = self.writer.add_connection
        self.scan = add("/scan", "sensor_msgs/msg/LaserScan", typestore=ts)
        self.pose = add("/birs/pose", "geometry_msgs/msg/PoseWithCovarianceStamped", typestore=ts)
        self.odom = add("/odom", "nav_msgs/msg/Odometry", typestore=ts)
        self.room = add("/birs/room", "std_msgs/msg/String", typestore=ts)
        self.truth = add("/birs/truth", "geometry_msgs/msg/PoseStamped", typestore=ts)
        self.storeys = storeys
        self.range_max = range_max
        self.messages = 0
        self.bytes = 0
        self._chunk = 0  # bytes in the chunk under way
        self._room: tuple[str, float] | None = None
        self._last_odom: tuple[float, float] | None = None  # (t [s], yaw [rad]) for the turn rate

    def write(self, s: _Sample, ns: int, scan_ns: int, room_ns: int) -> int:
        """Write one sample's messages at ``ns`` (its scan at ``scan_ns``, a room entered at ``room_ns``);
        the size of the largest [bytes]."""
        t = self.t
        stamp = t["builtin_interfaces/msg/Time"](sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)
        largest = 0
        r = s.readings
        if s.room is not None and (s.room.space_id, s.room.entered) != self._room:
            self._room = (s.room.space_id, s.room.entered)
            text = json.dumps(
                {"room": s.room.space_id, "name": s.room.name, "storey": s.storey,
                 "storey_name": self.storeys.get(s.storey, "")},
                ensure_ascii=False,
            )  # fmt: skip
            largest = max(largest, self._put(self.room, room_ns, t["std_msgs/msg/String"](data=text)))
        header = t["std_msgs/msg/Header"]
        if r.scan is not None:
            a0, inc, ranges = laser_scan_beams(r.scan.ranges, r.scan.angles)
            sstamp = t["builtin_interfaces/msg/Time"](
                sec=scan_ns // 1_000_000_000, nanosec=scan_ns % 1_000_000_000
            )
            msg = t["sensor_msgs/msg/LaserScan"](
                header=header(stamp=sstamp, frame_id="base_link"),
                angle_min=a0, angle_max=a0 + inc * (ranges.shape[0] - 1), angle_increment=inc,
                time_increment=0.0, scan_time=0.0, range_min=0.0, range_max=self.range_max,
                ranges=ranges, intensities=np.zeros(0, dtype=np.float32),
            )  # fmt: skip
            largest = max(largest, self._put(self.scan, scan_ns, msg))
        cov = np.zeros(36, dtype=np.float64)
        c = s.covariance
        idx = np.array([0, 1, 5])
        cov.reshape(6, 6)[np.ix_(idx, idx)] = c
        pose = self._pose(s.estimate)
        msg = t["geometry_msgs/msg/PoseWithCovarianceStamped"](
            header=header(stamp=stamp, frame_id="map"),
            pose=t["geometry_msgs/msg/PoseWithCovariance"](pose=pose, covariance=cov),
        )
        largest = max(largest, self._put(self.pose, ns, msg))
        odom = np.asarray(r.odometry, dtype=np.float64)
        turn = 0.0
        if self._last_odom is not None and s.t > self._last_odom[0]:
            turn = math.remainder(float(odom[2]) - self._last_odom[1], math.tau) / (s.t - self._last_odom[0])
        self._last_odom = (s.t, float(odom[2]))
        vec = t["geometry_msgs/msg/Vector3"]
        msg = t["nav_msgs/msg/Odometry"](
            header=header(stamp=stamp, frame_id="odom"),
            child_frame_id="base_link",
            pose=t["geometry_msgs/msg/PoseWithCovariance"](pose=self._pose(odom), covariance=np.zeros(36)),
            twist=t["geometry_msgs/msg/TwistWithCovariance"](
                twist=t["geometry_msgs/msg/Twist"](linear=vec(x=float(r.speed), y=0.0, z=0.0),
                                                   angular=vec(x=0.0, y=0.0, z=turn)),
                covariance=np.zeros(36),
            ),
        )  # fmt: skip
        largest = max(largest, self._put(self.odom, ns, msg))
        if r.truth is not None:
            msg = t["geometry_msgs/msg/PoseStamped"](
                header=header(stamp=stamp, frame_id="map"), pose=self._pose(r.truth)
            )
            largest = max(largest, self._put(self.truth, ns, msg))
        return largest

    def _pose(self, xyt: FloatArray) -> Any:
        t = self.t
        yaw = float(xyt[2])
        return t["geometry_msgs/msg/Pose"](
            position=t["geometry_msgs/msg/Point"](x=float(xyt[0]), y=float(xyt[1]), z=0.0),
            orientation=t["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2)),
        )

    def _put(self, connection: Any, ns: int, message: Any) -> int:
        data = self.typestore.serialize_cdr(message, connection.msgtype)
        self.writer.write(connection, ns, data)
        self.messages += 1
        size = len(data) + _RECORD_OVERHEAD
        self.bytes += size
        self._chunk += size
        if self._chunk >= _CHUNK:  # shorter chunks: the loop thread never waits long for the interpreter
            self._close_chunk()
        return size

    def _close_chunk(self) -> None:
        """Write the chunk under way (rosbags keeps it in memory until then) and note where it ends."""
        self._chunk = 0
        storage = self.writer.storage  # rosbags' McapWriter: its pending chunk and how to write it
        chunk, close_chunk = getattr(storage, "chunk", None), getattr(storage, "close_chunk", None)
        if chunk is not None and close_chunk is not None and chunk.bio.tell():
            close_chunk()
            self._good = self._position()

    def _position(self) -> int:
        """The MCAP file's end as written so far (rosbags' storage keeps the file as ``bio``)."""
        bio = getattr(self.writer.storage, "bio", None)
        return int(bio.tell()) if bio is not None else 0

    def close(self) -> None:
        """Close the bag: the chunk under way, then the index and ``metadata.yaml``; the reserve goes."""
        if self._open:
            self._close_chunk()
            self.writer.close()
            self._open = False
            _give_back(self._reserve)

    def salvage(self) -> bool:
        """After a write the disk refused: give its reserve back, cut the MCAP file back to its last
        whole chunk, and close the bag (the chunk under way, which rosbags still holds, its index,
        ``metadata.yaml``). Whether the bag is valid."""
        _give_back(self._reserve)
        bio = getattr(self.writer.storage, "bio", None)
        if not self._open or bio is None:
            return False
        try:
            bio.seek(self._good)  # flushes what was buffered, now that there is room, then goes back
            bio.truncate()
            self.close()
        except Exception:
            self.abort()
            return False
        return True

    def abort(self) -> None:
        """Give up the bag (its index is not written)."""
        self._open = False
        _give_back(self._reserve)
        with contextlib.suppress(Exception):
            self.writer.abort()


def _take_room(path: Path, size: int) -> None:
    """Keep ``size`` bytes of the disk in a file at ``path`` (as much as there is)."""
    with contextlib.suppress(OSError):
        fd = os.open(path, os.O_WRONLY | os.O_CREAT, 0o644)
        try:
            os.posix_fallocate(fd, 0, size)
        except OSError:
            pass  # a disk already this full: no reserve, the proactive check closes the bag
        finally:
            os.close(fd)


def _give_back(path: Path) -> None:
    with contextlib.suppress(OSError):
        path.unlink()
