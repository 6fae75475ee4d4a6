"""The dashboard's panels; each observes :class:`~birs_gui.state.DashboardState` and updates in place.

Views never talk to the robot: what the supervisor asks for goes through :class:`Actions`, which
:class:`~birs_gui.client.RobotClient` implements (and tests replace with a recorder).
"""

from __future__ import annotations

from typing import Protocol

from birs_core.protocol.weights import WeightsConfig

__all__ = ["Actions"]


class Actions(Protocol):
    """What the buttons ask of the robot."""

    def request_plan(self, to: str) -> None:
        """Generate path to the room ``to`` (GlobalId)."""

    def send_goal(self, to: str, plan_id: str | None = None) -> str | None:
        """Move the robot to the room ``to`` (GlobalId), along the path ``plan_id`` if given."""

    def send_tour(self, rooms: list[str] | None = None, stale_days: float | None = None) -> str | None:
        """A scan round through ``rooms`` (GlobalIds), or the rooms ``stale_days`` old."""

    def request_tour(self, rooms: list[str] | None = None, stale_days: float | None = None) -> None:
        """Ask the robot for the order of a scan round, not driven (shown on the map)."""

    def request_missions(self) -> None:
        """Ask the robot for its last mission records."""

    def stop(self) -> None:
        """Stop the robot."""

    def save_weights(self, config: WeightsConfig) -> None:
        """Put ``config`` in force on the robot."""

    def save_site(
        self, room: str, *, hazard: bool, description: str, last_scan_date: str | None, set_scan: bool
    ) -> None:
        """Set a room's hazard and scan date."""
