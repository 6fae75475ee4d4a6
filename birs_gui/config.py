"""The dashboard's settings, with their defaults in one place and read from the environment.

The notebook Voila serves has no command line, so ``birs dashboard`` and ``birs demo`` hand the
robot's endpoint to it through environment variables (:data:`ENVIRONMENT`); the notebook calls
:meth:`DashboardConfig.from_env`.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, fields
from pathlib import Path

import zenoh

from birs_core.protocol.keys import DEFAULT_ENDPOINT
from birs_core.protocol.session import SessionConfigError, session_config
from birs_gui.errors import DashboardConfigError

__all__ = ["ENVIRONMENT", "DashboardConfig", "session_zenoh_config"]

ENVIRONMENT = {
    "connect": "BIRS_ZENOH_CONNECT",
    "zenoh_config": "BIRS_ZENOH_CONFIG",
    "robot_id": "BIRS_ROBOT_ID",
    "log": "BIRS_DASHBOARD_LOG",
    "ready_file": "BIRS_PAGE_READY_FILE",
}
"""Config field → the environment variable that sets it."""


@dataclass(frozen=True, slots=True)
class DashboardConfig:
    """How the dashboard reaches its robots and how often it redraws."""

    connect: str = DEFAULT_ENDPOINT  # Zenoh endpoint of the robot process (peer mode, no scouting)
    zenoh_config: Path | None = None  # a Zenoh JSON5 file (TLS...); its endpoints replace ``connect``
    robot_id: str | None = None  # the robot to select when several are up; None: the first one
    query_timeout_s: float = 5.0  # how long a query to the robot may take [s]
    reconnect_period_s: float = 0.5  # Zenoh's retry period while the robot is away [s]
    silence_s: float = 3.5  # no status for this long: the robot is gone (it sends one at least every 1 s) [s]
    pose_rate_hz: float = 20.0  # at most this many pose redraws a second [Hz]
    scan_rate_hz: float = 5.0  # at most this many lidar redraws a second [Hz]
    scan_max_points: int = 360  # lidar points drawn at most, evenly subsampled
    messages_kept: int = 6  # robot messages the status line keeps, newest first
    alternatives: int = 3  # paths asked of the planner, the optimal one first
    missions_shown: int = 8  # mission records the missions panel lists, the newest last
    log: Path | None = None  # a file the dashboard appends its failures and queries to (birs_gui.guard)
    ready_file: Path | None = None  # touched once the page holds the robot's building (birs demo waits for it)

    def __post_init__(self) -> None:
        for name in ("query_timeout_s", "reconnect_period_s", "silence_s", "pose_rate_hz", "scan_rate_hz"):
            value = getattr(self, name)
            if not isinstance(value, int | float) or not math.isfinite(value) or value <= 0:
                raise DashboardConfigError(f"DashboardConfig.{name} must be a number > 0, got {value!r}")
        for name in ("scan_max_points", "messages_kept", "alternatives", "missions_shown"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise DashboardConfigError(f"DashboardConfig.{name} must be an integer >= 1, got {value!r}")
        if not self.connect.strip():
            raise DashboardConfigError(
                "DashboardConfig.connect must be a Zenoh endpoint such as tcp/127.0.0.1:7447"
            )

    @classmethod
    def from_env(cls, environ: Mapping[str, str] | None = None) -> DashboardConfig:
        """The defaults, overridden by the :data:`ENVIRONMENT` variables that are set and not empty.

        >>> DashboardConfig.from_env({"BIRS_ROBOT_ID": "jackal-2"}).robot_id
        'jackal-2'
        >>> DashboardConfig.from_env({}).connect
        'tcp/127.0.0.1:7447'
        """
        env = os.environ if environ is None else environ
        values: dict[str, object] = {}
        known = {f.name for f in fields(cls)}
        for name, variable in ENVIRONMENT.items():
            assert name in known
            text = env.get(variable, "").strip()
            if text:
                values[name] = Path(text) if name in ("zenoh_config", "log", "ready_file") else text
        config = cls(**values)  # type: ignore[arg-type]
        if config.zenoh_config is not None and not config.zenoh_config.is_file():
            raise DashboardConfigError(f"{config.zenoh_config}: no such Zenoh configuration file")
        return config


def session_zenoh_config(config: DashboardConfig) -> zenoh.Config:
    """The dashboard's Zenoh configuration, built as the robot's is (``birs_core.protocol.session``).

    BIRS's safe defaults hold for what ``config.zenoh_config`` does not set: a peer that listens
    nowhere, without scouting, connecting to ``config.connect`` and retrying every
    ``reconnect_period_s`` while the robot is away.
    """
    try:
        return session_config(
            config.zenoh_config,
            default_connect=(config.connect,),
            retry_period_s=config.reconnect_period_s,
            insecure_flag=None,
        )
    except SessionConfigError as exc:
        raise DashboardConfigError(str(exc)) from exc
