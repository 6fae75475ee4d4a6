"""What a mission's lidar sensed, as plain arrays: the input of the as-built comparison.

A :class:`ScanLog` holds, per scan ``i`` of ``T``: its time ``t[i] [s]``, the pose estimate
``pose[i] = (x, y, yaw)`` in the map frame ``[m, m, rad]`` with its ``covariance[i] (3, 3)``, the
``ranges[i] (B,) [m]`` at the log's beam bearings ``angles (B,) [rad]`` (relative to the heading;
a miss reads ``>= range_max``, NaN or inf), and the storey and room (GlobalIds, indices into
``storeys`` / ``rooms``; -1: in no room). ``model`` is the fingerprint of the building model the
mission drove (:func:`model_fingerprint`), so that scans are never compared with another model.

Today a ScanLog comes from a simulated mission (:func:`simulate_scans`, which reuses
:class:`~birs_core.navigation.simulation.Recorder`) or from an ``.npz`` file (:func:`save_scans`,
:func:`load_scans`); the mission's ROS 2 bag reader is to produce the same record from its
``LaserScan`` and ``PoseWithCovarianceStamped`` messages (a fixed beam layout per log).
"""

from __future__ import annotations

import hashlib
import io
import math
import re
import zipfile
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt

from birs_core.bim.model import Building
from birs_core.inspection.errors import ScanLogError
from birs_core.mapping.grid import OccupancyGrid
from birs_core.navigation.lidar import beam_angles
from birs_core.navigation.mission import RoomMap
from birs_core.navigation.simulation import MissionReport, Recorder, SimulationConfig, run_mission
from birs_core.navigation.world import Obstacle, World, make_world

__all__ = [
    "MAX_SCAN_FILE_BYTES",
    "MAX_UNPACKED_BYTES",
    "ScanLog",
    "join_scans",
    "load_scans",
    "model_fingerprint",
    "save_scans",
    "simulate_scans",
]

MAX_SCAN_FILE_BYTES = 1_000_000_000
"""A scans file larger than this is refused before it is read (a 10-minute mission is ~10 MB)."""

MAX_UNPACKED_BYTES = 4_000_000_000
"""Nor is one whose arrays would unpack to more than this (a compressed file can be a zip bomb)."""

_MAX_BEAMS = 100_000  # beams per scan accepted from a file
_FORMAT = "birs-scans-1"  # the ``format`` entry of a scans file
_KEYS = ("format", "mission", "model", "t", "pose", "covariance", "angles", "ranges", "range_max",
         "storeys", "storey_index", "rooms", "room_index")  # fmt: skip


@dataclass(frozen=True, slots=True, eq=False)
class ScanLog:
    """The scans of one mission (see the module docstring for the arrays' meaning and units)."""

    mission: str  # the mission's id
    model: str  # model_fingerprint of the building the mission drove
    t: npt.NDArray[np.float64]  # (T,) [s]
    pose: npt.NDArray[np.float64]  # (T, 3) estimate [m, m, rad]
    covariance: npt.NDArray[np.float64]  # (T, 3, 3) of the estimate [m², m², rad²]
    angles: npt.NDArray[np.float64]  # (B,) beam bearings relative to the heading [rad]
    ranges: npt.NDArray[np.float32]  # (T, B) [m]; misses >= range_max, NaN or inf
    range_max: float  # [m]
    storeys: tuple[str, ...]  # storey GlobalIds
    storey_index: npt.NDArray[np.int32]  # (T,) into storeys
    rooms: tuple[str, ...]  # space GlobalIds
    room_index: npt.NDArray[np.int32]  # (T,) into rooms, -1 for none

    def __post_init__(self) -> None:
        _check(self)

    def __len__(self) -> int:
        return int(self.t.shape[0])

    def position_std(self) -> npt.NDArray[np.float64]:
        """``(T,) [m]``: the standard deviation along the pose's least certain horizontal direction."""
        largest = np.linalg.eigvalsh(self.covariance[:, :2, :2])[:, -1]
        std: npt.NDArray[np.float64] = np.sqrt(np.clip(largest, 0.0, None))
        return std

    def yaw_std(self) -> npt.NDArray[np.float64]:
        """``(T,) [rad]``: the heading's standard deviation."""
        std: npt.NDArray[np.float64] = np.sqrt(np.clip(self.covariance[:, 2, 2], 0.0, None))
        return std


def join_scans(logs: Sequence[ScanLog]) -> ScanLog:
    """One log of a mission driven in legs (one per storey, :func:`simulate_scans` each), in order.

    The legs must share the mission, the model and the beam layout; their storey and room tables
    are merged and the indices renumbered.
    """
    if not logs:
        raise ScanLogError("no scans to join")
    first = logs[0]
    for log in logs[1:]:
        if (log.mission, log.model, log.range_max) != (first.mission, first.model, first.range_max):
            raise ScanLogError("the legs to join differ in mission, model or range_max")
        if not np.array_equal(log.angles, first.angles):
            raise ScanLogError("the legs to join differ in their beam bearings")
    storeys = tuple(dict.fromkeys(s for log in logs for s in log.storeys))
    rooms = tuple(dict.fromkeys(r for log in logs for r in log.rooms))

    def renumber(
        table: tuple[str, ...], names: tuple[str, ...], index: npt.NDArray[np.int32]
    ) -> npt.NDArray[np.int32]:
        where = np.array([table.index(n) for n in names] + [-1], dtype=np.int32)
        return where[index]  # index -1 picks the appended -1

    return ScanLog(
        mission=first.mission,
        model=first.model,
        t=np.concatenate([log.t for log in logs]),
        pose=np.concatenate([log.pose for log in logs]),
        covariance=np.concatenate([log.covariance for log in logs]),
        angles=first.angles,
        ranges=np.concatenate([log.ranges for log in logs]),
        range_max=first.range_max,
        storeys=storeys,
        storey_index=np.concatenate([renumber(storeys, log.storeys, log.storey_index) for log in logs]),
        rooms=rooms,
        room_index=np.concatenate([renumber(rooms, log.rooms, log.room_index) for log in logs]),
    )


def model_fingerprint(building: Building) -> str:
    """A short hash of the model's storeys and spaces (GlobalIds): walls may change between revisions."""
    ids = [*sorted(s.global_id for s in building.storeys), "|", *sorted(s.global_id for s in building.spaces)]
    return hashlib.sha256("\n".join(ids).encode("utf-8")).hexdigest()[:16]


def _fail(message: str) -> None:
    raise ScanLogError(message)


_NAME = re.compile(r"[^\x00-\x1f\x7f]{1,128}")  # an id or GlobalId: printable, on one line


def _check(log: ScanLog) -> None:
    """Shapes, dtypes and finiteness, so that the comparison never meets a ragged or NaN pose,
    and names that print on one line."""
    for what, names in (("mission", (log.mission,)), ("model", (log.model,)), ("storeys", log.storeys),
                        ("rooms", log.rooms)):  # fmt: skip
        if not all(_NAME.fullmatch(name) for name in names):
            _fail(f"{what} must be names of 1 to 128 printable characters")
    n = log.t.shape[0] if log.t.ndim == 1 else -1
    if n < 0:
        _fail(f"t must be (T,), got shape {log.t.shape}")
    b = log.angles.shape[0] if log.angles.ndim == 1 else -1
    if b < 1 or b > _MAX_BEAMS:
        _fail(f"angles must be (B,) with 1 <= B <= {_MAX_BEAMS}, got shape {log.angles.shape}")
    shapes: dict[str, tuple[npt.NDArray[np.generic], tuple[int, ...]]] = {
        "pose": (log.pose, (n, 3)),
        "covariance": (log.covariance, (n, 3, 3)),
        "ranges": (log.ranges, (n, b)),
        "storey_index": (log.storey_index, (n,)),
        "room_index": (log.room_index, (n,)),
    }
    for name, (array, shape) in shapes.items():
        if array.shape != shape:
            _fail(f"{name} must have shape {shape}, got {array.shape}")
    for name, array in (
        ("t", log.t),
        ("pose", log.pose),
        ("covariance", log.covariance),
        ("angles", log.angles),
    ):
        if not np.isfinite(array).all():
            _fail(f"{name} holds NaN or infinite values")
    if not (math.isfinite(log.range_max) and log.range_max > 0.0):
        _fail(f"range_max must be a positive number of metres, got {log.range_max}")
    if (log.storey_index < 0).any() or (log.storey_index >= len(log.storeys)).any():
        _fail("storey_index points outside storeys")
    if (log.room_index < -1).any() or (log.room_index >= len(log.rooms)).any():
        _fail("room_index points outside rooms")
    if (np.diagonal(log.covariance, axis1=1, axis2=2) < 0.0).any():
        _fail("a covariance has a negative variance")


def save_scans(log: ScanLog, path: Path) -> None:
    """Write ``log`` to ``path`` as a compressed ``.npz`` (no pickles: plain arrays and strings)."""
    arrays: dict[str, npt.NDArray[np.generic]] = {
        "format": np.array(_FORMAT),
        "mission": np.array(log.mission),
        "model": np.array(log.model),
        "t": log.t,
        "pose": log.pose,
        "covariance": log.covariance,
        "angles": log.angles,
        "ranges": log.ranges,
        "range_max": np.array(log.range_max),
        "storeys": np.array(log.storeys, dtype=np.str_).reshape(-1),
        "storey_index": log.storey_index,
        "rooms": np.array(log.rooms, dtype=np.str_).reshape(-1),
        "room_index": log.room_index,
    }
    buffer = io.BytesIO()
    np.savez_compressed(buffer, **arrays)  # type: ignore[arg-type]
    try:
        path.write_bytes(buffer.getvalue())
    except OSError as exc:
        raise ScanLogError(f"{path}: cannot write the scans: {exc.strerror or exc}") from None


def _text(value: npt.NDArray[np.generic], name: str) -> str:
    if value.dtype.kind != "U" or value.ndim != 0:
        _fail(f"{name} must be a string")
    return str(value)


def _texts(value: npt.NDArray[np.generic], name: str) -> tuple[str, ...]:
    if value.ndim != 1 or (value.size and value.dtype.kind != "U"):
        _fail(f"{name} must be a list of strings")
    return tuple(str(v) for v in value)


def _kind(value: npt.NDArray[np.generic], name: str, kinds: str) -> None:
    if value.dtype.kind not in kinds:
        _fail(f"{name} must hold numbers, got {value.dtype}")


def _floats(value: npt.NDArray[np.generic], name: str) -> npt.NDArray[np.float64]:
    _kind(value, name, "fiu")
    return np.ascontiguousarray(value, dtype=np.float64)


def _ranges(value: npt.NDArray[np.generic], name: str) -> npt.NDArray[np.float32]:
    _kind(value, name, "fiu")
    return np.ascontiguousarray(value, dtype=np.float32)


def _indices(value: npt.NDArray[np.generic], name: str) -> npt.NDArray[np.int32]:
    _kind(value, name, "iu")
    if value.size and (value.max() > np.iinfo(np.int32).max or value.min() < -1):
        _fail(f"{name} holds indices out of range")
    return np.ascontiguousarray(value, dtype=np.int32)


def load_scans(path: Path) -> ScanLog:
    """Read a scans file written by :func:`save_scans`; anything else is one :class:`ScanLogError` line."""
    try:
        size = path.stat().st_size
    except OSError as exc:
        raise ScanLogError(f"{path}: cannot read the scans: {exc.strerror or exc}") from None
    if size > MAX_SCAN_FILE_BYTES:
        raise ScanLogError(f"{path}: {size} bytes is more than a scans file may hold ({MAX_SCAN_FILE_BYTES})")
    try:
        with path.open("rb") as stream:  # ours to close, whatever np.load makes of the bytes
            with zipfile.ZipFile(stream) as archive:
                unpacked = sum(info.file_size for info in archive.infolist())
            if unpacked > MAX_UNPACKED_BYTES:
                raise ScanLogError(
                    f"{path}: its arrays would unpack to {unpacked} bytes, more than a scans file may hold "
                    f"({MAX_UNPACKED_BYTES})"
                )
            stream.seek(0)
            data = np.load(stream, allow_pickle=False)
            if not isinstance(data, np.lib.npyio.NpzFile):
                raise ScanLogError(f"{path}: not a BIRS scans file (one array, not an .npz archive)")
            with data:
                missing = [k for k in _KEYS if k not in data.files]
                if missing:
                    raise ScanLogError(f"{path}: not a BIRS scans file (no {', '.join(missing)})")
                raw = {k: data[k] for k in _KEYS}
    except ScanLogError:
        raise
    except (OSError, ValueError, EOFError, zipfile.BadZipFile, KeyError) as exc:
        raise ScanLogError(f"{path}: damaged or not a scans file ({type(exc).__name__}: {exc})") from None
    try:
        if _text(raw["format"], "format") != _FORMAT:
            raise ScanLogError(f"format {str(raw['format'])!r} is not {_FORMAT!r}")
        range_max = raw["range_max"]
        if range_max.ndim != 0 or range_max.dtype.kind not in "fiu":
            raise ScanLogError("range_max must be a number")
        return ScanLog(
            mission=_text(raw["mission"], "mission"),
            model=_text(raw["model"], "model"),
            t=_floats(raw["t"], "t"),
            pose=_floats(raw["pose"], "pose"),
            covariance=_floats(raw["covariance"], "covariance"),
            angles=_floats(raw["angles"], "angles"),
            ranges=_ranges(raw["ranges"], "ranges"),
            range_max=float(range_max),
            storeys=_texts(raw["storeys"], "storeys"),
            storey_index=_indices(raw["storey_index"], "storey_index"),
            rooms=_texts(raw["rooms"], "rooms"),
            room_index=_indices(raw["room_index"], "room_index"),
        )
    except ScanLogError as exc:
        raise ScanLogError(f"{path}: {exc}") from None


def _particle_covariance(
    particles: npt.NDArray[np.float64], estimate: npt.NDArray[np.float64]
) -> npt.NDArray[np.float64]:
    """``(T, 3, 3)``: the spread of each frame's recorded particles ``(T, P, 3)`` around its estimate.

    The headings are unwrapped about the estimate's, so a cloud across ±π is not one of 2π. Frames
    without particles (NaN rows) get NaN, which :func:`simulate_scans` turns into a huge variance.
    """
    d = particles - estimate[:, None, :]
    d[..., 2] = (d[..., 2] + np.pi) % (2.0 * np.pi) - np.pi
    valid: npt.NDArray[np.bool_] = np.asarray(np.isfinite(d).all(axis=2))
    count = valid.sum(axis=1)
    d = np.where(valid[..., None], d, 0.0)
    cov = np.einsum("tpi,tpj->tij", d, d) / np.maximum(count, 1)[:, None, None]
    cov[count == 0] = np.nan
    return np.asarray(cov, dtype=np.float64)


def simulate_scans(
    building: Building,
    grid: OccupancyGrid,
    rooms: RoomMap,
    waypoints: npt.ArrayLike,
    rng: np.random.Generator,
    *,
    mission: str,
    obstacles: Sequence[Obstacle] = (),
    world_of: Callable[[OccupancyGrid, Sequence[Obstacle]], World] = make_world,
    config: SimulationConfig | None = None,
) -> tuple[ScanLog, MissionReport]:
    """Drive a simulated mission on ``grid``'s storey and keep its scans as a :class:`ScanLog`.

    The pose of each scan is the filter's estimate (what a real robot knows), its covariance the
    spread of the particles the :class:`~birs_core.navigation.simulation.Recorder` kept; the room
    is the one under the estimate in ``rooms``. ``world_of`` builds the ground truth (a building
    as built: a wall missing, a box the model lacks).
    """
    cfg = config or SimulationConfig()
    recorder = Recorder(beam_angles(cfg.lidar), cfg.record_particles)
    report = run_mission(
        grid,
        waypoints,
        rng,
        obstacles=obstacles,
        rooms=rooms,
        config=cfg,
        recorder=recorder,
        world_of=world_of,
    )
    frames: Mapping[str, npt.NDArray[np.generic]] = recorder.arrays()
    estimate = np.asarray(frames["estimate"], dtype=np.float64)
    covariance = _particle_covariance(np.asarray(frames["particles"], dtype=np.float64), estimate)
    covariance = np.where(np.isfinite(covariance), covariance, 1e6)
    cells = grid.world_to_cell(estimate[:, :2])
    inside = grid.contains(cells)
    label = np.full(estimate.shape[0], -1, dtype=np.int32)
    label[inside] = rooms.labels[cells[inside, 1], cells[inside, 0]]
    log = ScanLog(
        mission=mission,
        model=model_fingerprint(building),
        t=np.asarray(frames["t"], dtype=np.float64),
        pose=estimate,
        covariance=covariance,
        angles=np.asarray(frames["angles"], dtype=np.float64),
        ranges=np.asarray(frames["scans"], dtype=np.float32),
        range_max=cfg.lidar.range_max,
        storeys=(grid.storey,),
        storey_index=np.zeros(estimate.shape[0], dtype=np.int32),
        rooms=rooms.space_ids,
        room_index=label,
    )
    return log, report
