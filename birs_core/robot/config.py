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
from dataclasses import dataclass, field
from pathlib import Path

from birs_core.navigation.simulation import SimulationConfig
from birs_core.protocol.keys import DEFAULT_ENDPOINT, check_robot_id
from birs_core.robot.errors import RobotConfigError

__all__ = ["DEFAULT_LISTEN", "RobotConfig"]

DEFAULT_LISTEN = (DEFAULT_ENDPOINT,)
"""Where a robot listens when neither ``--listen`` nor a Zenoh config file says otherwise."""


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

    def __post_init__(self) -> None:
        check_robot_id(self.robot_id)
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
