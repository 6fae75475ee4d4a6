"""The dashboard's state: one ``traitlets`` model that the Zenoh client writes and the views observe.

Everything the supervisor sees is derived from these traits, so a view never asks another view
for anything and the robot's messages land in one place. Messages are kept as the protocol's
decoded ``TypedDict`` documents (``birs_core.protocol.messages``); the client validates them
before they get here. All writes happen on the kernel's event loop (the client posts them there),
so observers may touch widgets.
"""

from __future__ import annotations

import datetime as dt
import re
from typing import Any, cast

import numpy as np
import traitlets as t

from birs_core.protocol.messages import (
    BuildingReply,
    DeviationsReply,
    DeviationsRoom,
    Event,
    MapReply,
    PathMessage,
    PlanReply,
    Pose,
    RoomJson,
    Status,
    WeightsJson,
)
from birs_core.protocol.weights import config_from_tables
from birs_gui.words import event_line

__all__ = [
    "DISCONNECTED",
    "LEGS_DONE",
    "ROUND_ENDS",
    "DashboardState",
    "capitalised",
    "scanned_names",
    "without_plan_ids",
]

DISCONNECTED = "disconnected — the robot process is not running"
"""What the page says while the followed robot cannot be reached: its token gone, or silent."""


ROUND_ENDS = ("arrived", "stopped", "failed")
"""Event kinds that end a scan round; its last one says "round …: what was scanned"."""
LEGS_DONE = re.compile(r"(: )?arrived after \d+ legs?$")  # the executor's words at each leg's end


def capitalised(text: str) -> str:
    """``text`` with its first letter upper-case, as a sentence on the page.

    >>> capitalised("round done: 4 rooms scanned in 6 min 12 s")
    'Round done: 4 rooms scanned in 6 min 12 s'
    """
    return text[:1].upper() + text[1:]


_PLAN_ID = re.compile(r"\bplan [0-9a-z]+(?:-\d+)+\b")


def without_plan_ids(text: str) -> str:
    """A robot's message with its plan ids put in words: the supervisor knows routes, not ids.

    >>> without_plan_ids("plan b687e3-3-1 starts in SALLE 103: the new plan b687e3-4-1 goes on")
    'route starts in SALLE 103: the new route goes on'
    """
    return _PLAN_ID.sub("route", text)


def scanned_names(message: str, names: list[str]) -> list[str]:
    """Which of ``names`` a ``scanned`` event's message names.

    The robot writes ``scanned 2026-12-13: A, B (saved to site.json)``: the rooms sorted and
    joined by ", ". A name is looked for between separators, so that "SALLE 1" is not found in
    "SALLE 103" and a name with a comma of its own is still found whole.

    >>> scanned_names("scanned 2026-12-13: BUREAU 101, SALLE 103 (saved to site.json)",
    ...               ["SALLE 1", "SALLE 103", "ATELIER 107"])
    ['SALLE 103']
    """
    _, _, rest = message.partition(": ")
    listed = f", {rest.rsplit(' (', 1)[0]}, "
    return [name for name in names if f", {name}, " in listed]


def _counted(n: int, word: str) -> str:
    return f"{n} {word}" if n == 1 else f"{n} {word}s"


class DashboardState(t.HasTraits):
    """What the dashboard knows of its robots, the building and the mission."""

    robots = t.List(t.Unicode(), help="ids of the robots whose liveliness token is up, sorted")
    robot_id = t.Unicode(None, allow_none=True, help="the robot the dashboard follows")
    online = t.Bool(False, help="whether the followed robot's liveliness token is up")
    silent = t.Bool(False, help="the token is up but no status came for DashboardConfig.silence_s")
    heard_at = t.Float(0.0, help="when the followed robot last sent a status, on the client's clock [s]")
    building = t.Dict(default_value=None, allow_none=True, help="the robot's BuildingReply")
    storey = t.Unicode(None, allow_none=True, help="GlobalId of the storey shown")
    maps = t.Dict(help="storey GlobalId -> MapReply")
    weights = t.Dict(default_value=None, allow_none=True, help="the WeightsJson in force on the robot")
    destination = t.Unicode(None, allow_none=True, help="GlobalId of the destination room")
    selected_room = t.Unicode(None, allow_none=True, help="GlobalId of the room in the attribute panel")
    plan = t.Dict(default_value=None, allow_none=True, help="the PlanReply of the last Generate path")
    plan_error = t.Unicode("", help="why the last Generate path failed")
    plans = t.Int(0, help="plans received since the page opened (each redraws the summary)")
    warning_open = t.Bool(False, help="the hazard banner waits for go anyway / pick another")
    chosen = t.Int(0, help="the path of the plan Move Robot drives: 0 the planned route, i route i + 1")
    missions: t.List[dict[str, Any]] = t.List(help="the robot's last mission records (MissionsReply documents), oldest first")
    tour_preview = t.Dict(
        default_value=None, allow_none=True, help="the TourReply of the last Show order, until a new mission"
    )
    tour_note = t.Unicode("", help="beside the scan round's buttons: the robot is asked, or why no order")
    round_id = t.Unicode(None, allow_none=True, help="goal id of the last scan round the robot drove")
    round_rooms = t.List(t.Unicode(), help="its rooms in visiting order (display names, the path's tour_order)")
    round_scanned = t.List(t.Unicode(), help="its rooms its scanned events named (display names)")
    round_end = t.Dict(default_value=None, allow_none=True, help="its last Event: round done, stopped or failed")
    plan_stale = t.Unicode("", help="why the plan shown no longer holds (the robot moved, the site changed); '' while it does")
    plan_note = t.Unicode("", help="over the routes: the route chosen went out of date, choose again")
    plan_room = t.Unicode(None, allow_none=True, help="the robot's room when the plan shown was made")
    site_changes = t.Int(0, help="site and weights acknowledgements and scans since the page opened")
    plan_site_changes = t.Int(0, help="site_changes when the plan shown was made")
    mission_shown = t.Int(-1, help="index into missions of the record drawn on the map, -1 for none")
    path = t.Dict(
        default_value=None, allow_none=True, help="the robot's last PathMessage: its path and A* legs"
    )
    pose = t.Dict(default_value=None, allow_none=True, help="the robot's last Pose")
    pose_count = t.Int(0, help="poses drawn since the page opened")
    scan = t.Instance(np.ndarray, allow_none=True, help="(n, 2) lidar hits in the map frame [m]")
    status = t.Dict(default_value=None, allow_none=True, help="the robot's last Status")
    messages = t.List(t.Unicode(), help="robot messages and errors, newest first")
    messages_kept = t.Int(6, min=1)
    site_pending = t.Dict(help="command id -> room GlobalId of site commands not acknowledged yet")
    site_state = t.Unicode("", help="the site controls' feedback: saving..., saved, or the error")
    weights_state = t.Unicode("", help="the weight editor's feedback: saving..., saved, or the error")
    weights_pending = t.Unicode(None, allow_none=True, help="id of the weights command awaiting its ack")
    show_truth = t.Bool(False, help="draw the simulator's ground truth beside the AMCL estimate")
    expert = t.Bool(False, help="show what only a robotics engineer needs: A* legs, ground truth, file keys")
    today = t.Instance(dt.date, help="the reference date of scan ages")
    robot_storey = t.Unicode(None, allow_none=True, help="GlobalId of the storey the robot last said it is on")
    deviations = t.Dict(
        default_value=None, allow_none=True, help="the DeviationsReply of the last mission compared with the model"
    )
    show_deviations = t.Bool(False, help="draw what differs from the model on the map")

    @t.default("today")
    def _today(self) -> dt.date:
        return dt.date.today()

    # -- reading -----------------------------------------------------------------------------

    def rooms(self) -> list[RoomJson]:
        """Every room of the building, in the robot's order."""
        return [] if self.building is None else list(cast(BuildingReply, self.building)["rooms"])

    def room(self, global_id: str | None) -> RoomJson | None:
        """The room with this GlobalId, or None."""
        return next((r for r in self.rooms() if r["global_id"] == global_id), None)

    def rooms_on(self, storey: str | None) -> list[RoomJson]:
        """The rooms of one storey."""
        return [r for r in self.rooms() if r["storey"] == storey]

    def storey_name(self, global_id: str | None) -> str:
        """A storey's name, or ``""``."""
        if self.building is None:
            return ""
        storeys = cast(BuildingReply, self.building)["storeys"]
        return next((s["name"] for s in storeys if s["global_id"] == global_id), "")

    def current_room(self) -> str | None:
        """Display name of the room the robot is in: its last pose (20 Hz), else its status (1 Hz)."""
        if self.pose is not None and self.pose.get("room"):
            return cast(Pose, self.pose)["room"]
        if self.status is not None:
            return cast(Status, self.status)["current_room"]
        return None

    def connected(self) -> bool:
        """Whether the followed robot can be reached: its token is up and it is not silent.

        The token alone is not enough: a robot process suspended, hung or cut off by the network
        keeps its token until Zenoh's lease runs out (10 s), and commands sent meanwhile go nowhere.
        """
        return bool(self.online and not self.silent)

    def chosen_path(self) -> dict[str, Any] | None:
        """The path of the last plan that Move Robot drives (the one chosen in the summary)."""
        if self.plan is None:
            return None
        paths = [self.plan, *self.plan["alternatives"]]
        return cast(dict[str, Any], paths[min(max(self.chosen, 0), len(paths) - 1)])

    def round_outcome(self) -> str:
        """What the last round ended with, as a sentence ("Round done: 4 rooms scanned in …"); "" before."""
        return "" if self.round_end is None else capitalised(str(self.round_end["message"]))

    def round_left(self) -> list[str]:
        """The rooms of the last round not scanned (display names), once it was stopped or failed.

        Only a round that did not arrive is resumed: one that arrived has said which rooms it could
        not scan and why (too brief a stay, unreachable), and driving them again would not help.
        """
        if self.round_end is None or self.round_end["kind"] not in ("stopped", "failed"):
            return []
        return [name for name in self.round_rooms if name not in self.round_scanned]

    def round_left_ids(self) -> list[str]:
        """:meth:`round_left` as GlobalIds, a name on the robot's storey before one elsewhere."""
        ids = []
        for name in self.round_left():
            rooms = [r for r in self.rooms() if r["display_name"] == name]
            rooms.sort(key=lambda r: r["storey"] != self.robot_storey)
            if rooms:
                ids.append(rooms[0]["global_id"])
        return ids

    def deviations_room(self, global_id: str | None) -> DeviationsRoom | None:
        """What the last comparison found in the room with this GlobalId; None when it was not scanned."""
        reply = cast(DeviationsReply | None, self.deviations)
        if reply is None or global_id is None:
            return None
        return next((r for r in reply["rooms"] if r["global_id"] == global_id), None)

    def deviations_summary(self) -> str:
        """The last comparison in one sentence: what differs, counted, and in how many rooms.

        >>> state = DashboardState()
        >>> state.apply_deviations({"v": 1, "mission": "m1", "tolerance_m": 0.1, "rooms": [
        ...     {"room": "A", "global_id": "a", "storey": "RDC", "coverage": 0.5,
        ...      "unexpected": [{"center": [1, 2], "area_m2": 0.3, "size_m": [0.6, 0.5]}], "missing": []}]})
        >>> state.deviations_summary()
        'Mission m1: 1 unexpected object in the room scanned'
        """
        reply = cast(DeviationsReply | None, self.deviations)
        if reply is None:
            return ""
        rooms = reply["rooms"]
        unexpected = sum(len(r["unexpected"]) for r in rooms)
        missing = sum(len(r["missing"]) for r in rooms)
        said = [_counted(unexpected, "unexpected object")] if unexpected else []
        said += [_counted(missing, "missing wall")] if missing else []
        scanned = "the room scanned" if len(rooms) == 1 else f"the {len(rooms)} rooms scanned"
        what = " and ".join(said) if said else "nothing differs from the model"
        return f"Mission {reply['mission']}: {what} in {scanned}"

    def stale_days(self) -> float:
        """Scan age from which a room is stale [d]: the last scan threshold of the weights in force."""
        weights = cast(WeightsJson | None, self.weights) or {}
        return float(config_from_tables(weights).scan_thresholds_days[-1])

    # -- writing (from the client) -----------------------------------------------------------

    def apply_building(self, reply: BuildingReply) -> None:
        """A new building: storey, destination and plan restart from it, keeping what still exists."""
        with self.hold_trait_notifications():
            ids = {r["global_id"] for r in reply["rooms"]}
            storeys = [s["global_id"] for s in reply["storeys"]]
            self.building = cast(dict[str, Any], reply)
            if self.storey not in storeys:
                self.storey = storeys[0] if storeys else None
            if self.destination not in ids:
                self.destination = None
            if self.selected_room not in ids:
                self.selected_room = self.destination
            self.maps = {k: v for k, v in self.maps.items() if k in storeys}

    def apply_map(self, reply: MapReply) -> None:
        """One storey's grid arrived."""
        self.maps = {**self.maps, reply["storey"]: cast(dict[str, Any], reply)}

    def apply_plan(self, reply: PlanReply) -> None:
        """Generate path's answer: the paths, and the banner if path 1 warns."""
        with self.hold_trait_notifications():
            self.plan = cast(dict[str, Any], reply)
            self.plans += 1
            self.chosen = 0
            self.plan_error = ""
            self.warning_open = bool(reply["warning"]["active"])
            self.plan_room = self.current_room()
            self.plan_site_changes = self.site_changes
            self.plan_stale = ""

    def apply_deviations(self, reply: DeviationsReply) -> None:
        """The last mission's comparison with the model arrived (after its ``compared`` event)."""
        self.deviations = cast(dict[str, Any], reply)

    def clear_plan(self, error: str = "") -> None:
        """Forget the last Generate path (a new destination, a failed plan): no paths, no banner."""
        with self.hold_trait_notifications():
            self.set_trait("plan", None)
            self.warning_open = False
            self.plan_error = without_plan_ids(error)
            self.plan_stale = ""
            self.plan_note = ""

    def apply_pose(self, pose: Pose) -> None:
        """A pose drawn."""
        with self.hold_trait_notifications():
            self.pose = cast(dict[str, Any], pose)
            self.pose_count += 1
            self.follow_storey(pose.get("storey"))
            self._check_plan()

    def apply_status(self, status: Status) -> None:
        """The mission state changed (or its 1 Hz repeat); the map follows the robot's storey."""
        with self.hold_trait_notifications():
            self.status = cast(dict[str, Any], status)
            self.follow_storey(status.get("storey"))
            self._check_plan()

    def _check_plan(self) -> None:
        """Say the moment the plan shown stops holding: the robot plans from where it stands, with
        the site and weights in force, and refuses a plan made from elsewhere or before a change."""
        if self.plan is None or self.plan_stale:
            return
        room = self.current_room()
        if self.site_changes != self.plan_site_changes:
            self.plan_stale = "the site or the weights changed since it was planned"
        elif room is not None and self.plan_room is not None and room != self.plan_room:
            self.plan_stale = f"the robot is in {room} now, not in {self.plan_room}"

    def follow_storey(self, storey: str | None) -> None:
        """Show the robot's storey when it changes (a lift ride); a storey picked by hand stays otherwise."""
        if storey is None or storey == self.robot_storey:
            return
        self.robot_storey = storey
        if self.building is None or any(s["global_id"] == storey for s in self.building["storeys"]):
            self.storey = storey

    def heard(self, now: float) -> None:
        """The robot said something (a status, its token back) at ``now`` [s]: it is not silent."""
        with self.hold_trait_notifications():
            self.heard_at = now
            if self.silent:
                self.silent = False
                self.add_message(f"robot {self.robot_id} answers again")

    def check_silence(self, now: float, limit: float) -> None:
        """No status for more than ``limit`` [s] at ``now`` [s]: the robot is taken for gone.

        The robot publishes a status at least every second, so a few periods without one mean
        its process is stopped or cut off, well before Zenoh's lease drops its token.
        """
        if self.online and not self.silent and now - self.heard_at > limit:
            with self.hold_trait_notifications():
                self.silent = True
                self.add_message(f"robot {self.robot_id}: no status for {limit:g} s: {DISCONNECTED}")

    def apply_path(self, message: PathMessage) -> None:
        """The robot chose (or replanned) its path.

        The order Show order asked for is shown over the robot's round until the robot starts
        another mission (a path with another goal id): asked during a round, or after one, it
        would otherwise be hidden by that round's order, and the button would seem to do nothing.
        """
        with self.hold_trait_notifications():
            if self.path is None or self.path.get("goal_id") != message["goal_id"]:
                self.set_trait("tour_preview", None)
                self.tour_note = ""
            order = message.get("tour_order")
            if order and message["goal_id"] is not None:
                if message["goal_id"] != self.round_id:  # a new round: nothing scanned, no end yet
                    self.round_id = str(message["goal_id"])
                    self.round_scanned = []
                    self.set_trait("round_end", None)
                self.round_rooms = list(order)
            self.path = cast(dict[str, Any], message)

    def apply_event(self, event: Event) -> None:
        """An acknowledgement, an error, or something that happened on the mission."""
        kind, message, command, command_id = event["kind"], event["message"], event["command"], event["id"]
        key = None if command_id is None else str(command_id)
        with self.hold_trait_notifications():
            if command == "site" and key in self.site_pending:
                self.site_pending = {k: v for k, v in self.site_pending.items() if k != key}
                self.site_state = "saved" if kind == "ack" else f"not saved: {message}"
            if command == "weights" and key is not None and key == self.weights_pending:
                self.weights_pending = None
                self.weights_state = "saved" if kind == "ack" else f"not saved: {message}"
            if kind == "scanned" or (kind == "ack" and command in ("site", "weights")):
                self.site_changes += 1
                self._check_plan()
            message = without_plan_ids(message)
            ours = key is not None and key == self.round_id
            if ours and kind == "scanned":
                found = scanned_names(message, list(self.round_rooms))
                self.round_scanned = list(dict.fromkeys([*self.round_scanned, *found]))
            ends = ours and kind in ROUND_ENDS and message.startswith("round ")
            if ends:
                self.round_end = cast(dict[str, Any], event)
            if ends or message.startswith("round "):
                self.add_message(capitalised(message))  # the round's outcome is the sentence itself
            elif ours and kind == "arrived" and event["room"]:
                self.add_message(f"reached {event['room']}")  # not "arrived after 4 legs": the round goes on
            elif kind != "ack" or command not in ("site", "weights"):
                self.add_message(event_line(kind, message))

    def add_message(self, text: str) -> None:
        """Put a line at the top of the status line's messages."""
        self.messages = [text, *self.messages][: self.messages_kept]

    def set_robot_alive(self, robot_id: str, alive: bool) -> None:
        """A liveliness token appeared or vanished; the first robot up is followed."""
        with self.hold_trait_notifications():
            robots = set(self.robots)
            robots.add(robot_id) if alive else robots.discard(robot_id)
            self.robots = sorted(robots)
            if self.robot_id is None and alive:
                self.robot_id = robot_id
            self.online = self.robot_id in robots
            if not self.online:
                self.silent = False  # gone for good; silence counts again once its token is back
