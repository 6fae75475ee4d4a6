"""The dashboard's Zenoh client: it watches robots come and go and speaks only the BIRS protocol.

Robots are found by their liveliness tokens (``birs/*/alive``); the followed robot's pose,
status, path, scan and events are subscribed under ``birs/<id>/``, and its building, maps and
weights are queried again each time its token comes back, so a restarted robot reappears on
the page without a reload. The session is a Zenoh peer that connects to the robot's endpoint
with multicast scouting off and retries the connection while the robot is away.

A robot is online while its token is up **and** it keeps talking: a process suspended, hung or
cut off keeps its token until Zenoh's lease runs out, so a watch thread also takes a robot that
sent no status for ``silence_s`` (it sends one at least every second) for disconnected
(``state.silent``) until its next status.

Zenoh calls back on its own threads; every state change is posted to the kernel's event loop
(``post``), where the widgets live. Poses and scans are coalesced there: only the newest one is
drawn, at most ``pose_rate_hz`` / ``scan_rate_hz`` times a second.
"""

from __future__ import annotations

import asyncio
import itertools
import threading
import time
from collections.abc import Callable
from typing import Any, TypeVar

import zenoh

from birs_core.protocol import keys
from birs_core.protocol.errors import InvalidKeyError, MessageError
from birs_core.protocol.messages import (
    VERSION,
    BuildingReply,
    DeviationsQuery,
    DeviationsReply,
    ErrorReply,
    Event,
    GoalCommand,
    LiftDoneCommand,
    MapReply,
    MissionsQuery,
    MissionsReply,
    PathMessage,
    PlanQuery,
    PlanReply,
    Pose,
    Scan,
    SiteCommand,
    Status,
    StopCommand,
    TourCommand,
    TourQuery,
    TourReply,
    WeightsCommand,
    WeightsReply,
    decode,
    encode,
)
from birs_core.protocol.weights import WeightsConfig, weights_json
from birs_gui.config import DashboardConfig, session_zenoh_config
from birs_gui.errors import RobotUnreachable
from birs_gui.geometry import subsample
from birs_gui.guard import LOGGER, Post, guarded_post
from birs_gui.state import DISCONNECTED, DashboardState

__all__ = ["Post", "RobotClient", "event_loop_post", "zenoh_config"]

T = TypeVar("T")


def event_loop_post() -> Post:
    """Post to the running event loop (the kernel's), or call at once when there is none (tests)."""
    try:
        loop = asyncio.get_running_loop()
    except RuntimeError:
        return lambda fn: fn()

    def post(fn: Callable[[], None]) -> None:
        if not loop.is_closed():
            loop.call_soon_threadsafe(fn)

    return post


def zenoh_config(config: DashboardConfig) -> zenoh.Config:
    """The Zenoh configuration of the dashboard (:func:`birs_gui.config.session_zenoh_config`)."""
    return session_zenoh_config(config)


class RobotClient:
    """One Zenoh session serving one dashboard state; use as a context manager or :meth:`close`."""

    def __init__(
        self, session: zenoh.Session, state: DashboardState, config: DashboardConfig, post: Post
    ) -> None:
        self.session = session
        self.state = state
        self.config = config
        self._post = guarded_post(post, state.add_message)  # a failed update is a message, not a silence
        self._ids = itertools.count(1)
        self._prefix = f"gui-{id(self):x}-"
        self._subscribers: list[Any] = []
        self._lock = threading.Lock()
        self._latest: dict[str, Any] = {}  # "pose" / "scan" → newest message not drawn yet
        self._scheduled: set[str] = set()
        self._drawn_at: dict[str, float] = {}
        self._closed = False
        self._closing = threading.Event()
        state.observe(self._on_robot, names=["robot_id"])
        state.observe(self._on_storey, names=["storey"])
        self._liveliness = session.liveliness().declare_subscriber(
            keys.ALIVE_ANY, self._on_alive, history=True
        )
        if state.robot_id is not None:
            self._follow(state.robot_id)
        self._watch = threading.Thread(target=self._watch_silence, name="birs-gui-silence", daemon=True)
        self._watch.start()

    @classmethod
    def open(cls, state: DashboardState, config: DashboardConfig, post: Post | None = None) -> RobotClient:
        """Open the session (it keeps retrying the robot's endpoint until the robot is up)."""
        try:
            session = zenoh.open(zenoh_config(config))
        except zenoh.ZError as exc:
            raise RobotUnreachable(f"cannot open a Zenoh session towards {config.connect}: {exc}") from exc
        return cls(session, state, config, post or event_loop_post())

    def __enter__(self) -> RobotClient:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        """Undeclare everything and close the session."""
        if self._closed:
            return
        self._closed = True
        self._closing.set()
        self.state.unobserve(self._on_robot, names=["robot_id"])
        self.state.unobserve(self._on_storey, names=["storey"])
        self.session.close()  # type: ignore[no-untyped-call]

    # -- presence ----------------------------------------------------------------------------

    def _watch_silence(self) -> None:
        """Every quarter of ``silence_s`` (at most 0.5 s), check on the event loop that the robot talks."""
        period = min(0.5, self.config.silence_s / 4)
        while not self._closing.wait(period):
            self._post(lambda: self.state.check_silence(time.monotonic(), self.config.silence_s))

    def _apply_status(self, status: Status) -> None:
        self.state.heard(time.monotonic())
        self.state.apply_status(status)

    def _on_alive(self, sample: zenoh.Sample) -> None:
        try:
            robot = keys.robot_id_of(str(sample.key_expr))
        except InvalidKeyError:
            return
        alive = sample.kind == zenoh.SampleKind.PUT
        self._post(lambda: self._apply_alive(robot, alive))

    def _apply_alive(self, robot: str, alive: bool) -> None:
        state = self.state
        preferred = self.config.robot_id
        was_online = state.online
        if alive and preferred == robot and state.robot_id != robot:
            state.robot_id = robot
        state.set_robot_alive(robot, alive)
        if robot != state.robot_id:
            return
        if alive and not was_online:
            with state.hold_trait_notifications():
                state.heard(time.monotonic())  # its first status is due within a period from now
                state.set_trait("pose", None)  # a restarted robot is wherever it starts: wait for its pose
                state.set_trait("status", None)
                state.add_message(f"robot {robot} is up")
            self._query_robot(robot)
        elif not alive:
            state.set_trait("status", None)  # its mission state is unknown until it is back
            state.add_message(f"robot {robot} is offline")

    def _on_robot(self, change: dict[str, Any]) -> None:
        robot = change["new"]
        for subscriber in self._subscribers:
            subscriber.undeclare()
        self._subscribers = []
        if robot is not None:
            self._follow(robot)

    def _follow(self, robot: str) -> None:
        """Subscribe to the robot's publications and, if it is up, query what it serves."""
        declare = self.session.declare_subscriber
        self._subscribers = [
            declare(keys.pose(robot), self._coalesced("pose", robot, Pose)),
            declare(keys.scan(robot), self._coalesced("scan", robot, Scan)),
            declare(keys.status(robot), self._decoded(robot, Status, self._apply_status)),
            declare(keys.path(robot), self._decoded(robot, PathMessage, self.state.apply_path)),
            declare(keys.events(robot), self._decoded(robot, Event, self._apply_event)),
        ]
        with self.state.hold_trait_notifications():
            self.state.online = robot in self.state.robots
            self.state.silent = False
            self.state.heard(time.monotonic())
            for name in ("building", "weights", "plan", "path", "pose", "status", "scan", "deviations"):
                self.state.set_trait(name, None)
            self.state.maps = {}
        if self.state.online:
            self._query_robot(robot)

    def _apply_event(self, event: Event) -> None:
        self.state.apply_event(event)
        stale = event["kind"] == "error" and event["command"] == "goal" and event["field"] == "plan_id"
        if stale and self.state.destination is not None:  # the chosen path no longer holds: show the new one
            self.request_plan(self.state.destination)
        if event["kind"] == "recorded" and self.state.robot_id is not None:
            self.request_missions()  # a mission ended and its record is written
        if event["kind"] == "compared" and self.state.robot_id is not None:
            self.request_deviations()  # its scans are compared with the model
        if event["kind"] == "scanned" or (event["kind"] == "ack" and event["command"] in ("site", "weights")):
            self.refresh_building()  # the rooms' hazard, scan date and weights changed
            if event["command"] == "weights":
                robot = self.state.robot_id
                assert robot is not None
                self._query(keys.weights(robot), None, WeightsReply, self._apply_weights)

    def _apply_weights(self, reply: WeightsReply) -> None:
        self.state.weights = dict(reply["weights"])

    def _query_robot(self, robot: str) -> None:
        self._query(keys.building(robot), None, BuildingReply, self._apply_building)
        self._query(keys.weights(robot), None, WeightsReply, self._apply_weights)
        self.request_missions()
        self.request_deviations()

    def _apply_building(self, reply: BuildingReply) -> None:
        self.state.apply_building(reply)
        self._query_map(self.state.storey)

    def _on_storey(self, change: dict[str, Any]) -> None:
        if change["new"] not in self.state.maps:
            self._query_map(change["new"])

    def _query_map(self, storey: str | None) -> None:
        if storey is None or self.state.robot_id is None:
            return
        self._query(keys.map_(self.state.robot_id, storey), None, MapReply, self.state.apply_map)

    # -- subscriptions -----------------------------------------------------------------------

    def _decoded(
        self, robot: str, kind: type[T], apply: Callable[[T], None]
    ) -> Callable[[zenoh.Sample], None]:
        def callback(sample: zenoh.Sample) -> None:
            try:
                message = decode(sample.payload.to_bytes(), kind)
            except MessageError as exc:
                text = f"bad message on {sample.key_expr}: {exc}"
                self._post(lambda: self.state.add_message(text))
                return
            self._post(lambda: self._if_following(robot, lambda: apply(message)))

        return callback

    def _if_following(self, robot: str, fn: Callable[[], None]) -> None:
        if self.state.robot_id == robot:
            fn()

    def _coalesced(self, name: str, robot: str, kind: type[Any]) -> Callable[[zenoh.Sample], None]:
        """Keep only the newest message; draw it at most at the configured rate."""

        def callback(sample: zenoh.Sample) -> None:
            try:
                message = decode(sample.payload.to_bytes(), kind)
            except MessageError:
                return
            with self._lock:
                self._latest[name] = (robot, message)
                if name in self._scheduled:
                    return
                self._scheduled.add(name)
            self._post(lambda: self._draw(name))

        return callback

    def _draw(self, name: str) -> None:
        rate = self.config.pose_rate_hz if name == "pose" else self.config.scan_rate_hz
        wait = self._drawn_at.get(name, 0.0) + 1.0 / rate - time.monotonic()
        if wait > 0:
            try:
                asyncio.get_running_loop().call_later(wait, self._draw, name)
                return
            except RuntimeError:
                pass
        with self._lock:
            robot, message = self._latest.pop(name)
            self._scheduled.discard(name)
        self._drawn_at[name] = time.monotonic()
        if robot != self.state.robot_id:
            return
        if name == "pose":
            self.state.apply_pose(message)
        else:
            self.state.scan = subsample(message["points"], self.config.scan_max_points)

    # -- queries -----------------------------------------------------------------------------

    def _query(
        self,
        key: str,
        payload: dict[str, Any] | None,
        kind: type[T],
        apply: Callable[[T], None],
        fail: Callable[[str], None] | None = None,
    ) -> None:
        """Ask ``key``; ``apply`` the first good reply or ``fail`` with a message (no reply, refused)."""
        answered = threading.Event()
        asked = time.monotonic()

        def report(text: str) -> None:
            LOGGER.info("%s: %s after %.3f s", key, text, time.monotonic() - asked)
            if fail is not None:
                fail(text)
            else:
                self.state.add_message(text)

        def on_reply(reply: zenoh.Reply) -> None:
            if answered.is_set():
                return
            answered.set()
            if reply.ok is not None:
                try:
                    message = decode(reply.ok.payload.to_bytes(), kind)
                except MessageError as exc:
                    error = f"{key}: {exc}"
                    self._post(lambda: report(error))
                    return
                LOGGER.info("%s: answered in %.3f s", key, time.monotonic() - asked)
                self._post(lambda: apply(message))
            else:
                text = _error_text(reply.err.payload.to_bytes() if reply.err is not None else b"")
                self._post(lambda: report(text))

        def on_done() -> None:
            if not answered.is_set():
                self._post(lambda: report(f"no answer from {key} within {self.config.query_timeout_s:g} s"))

        kwargs: dict[str, Any] = {"timeout": self.config.query_timeout_s}
        if payload is not None:
            kwargs["payload"] = encode(payload)
        self.session.get(key, zenoh.handlers.Callback(on_reply, on_done), **kwargs)

    # -- what the supervisor does ------------------------------------------------------------

    def _next_id(self) -> str:
        return f"{self._prefix}{next(self._ids)}"

    def _robot(self) -> str | None:
        robot = self.state.robot_id
        if robot is None or not self.state.connected():
            self.state.add_message(f"not sent: {DISCONNECTED}")
            return None
        return robot

    def request_plan(self, to: str) -> None:
        """Generate path: from the robot's room to ``to`` (a GlobalId), with the weights in force."""
        robot = self._robot()
        if robot is None:
            return
        # no "from": the robot plans from where it stands (its room, else the nearest one it can
        # reach, e.g. stopped in a doorway), so the path drawn is the one it can drive
        query: PlanQuery = {"v": VERSION, "to": to, "alternatives": self.config.alternatives}

        self._query(keys.plan(robot), dict(query), PlanReply, self.state.apply_plan, self.state.clear_plan)

    def send_goal(self, to: str, plan_id: str | None = None) -> str | None:
        """Move Robot: go to ``to`` (a GlobalId) along the path ``plan_id`` chosen (else the robot's
        own plan from where it stands); the command id."""
        robot = self._robot()
        if robot is None:
            return None
        command: GoalCommand = {"v": VERSION, "id": self._next_id(), "to": to, "requested_by": "dashboard"}
        if plan_id is not None:
            command["plan_id"] = plan_id
        self.session.put(keys.cmd(robot, "goal"), encode(command))
        return str(command["id"])

    def lift_done(self) -> None:
        """Robot is on <storey>: the mission waiting at a lift drives on (``cmd/lift_done``)."""
        robot = self._robot()
        if robot is not None:
            command: LiftDoneCommand = {"v": VERSION, "id": self._next_id()}
            self.session.put(keys.cmd(robot, "lift_done"), encode(command))

    def send_tour(self, rooms: list[str] | None = None, stale_days: float | None = None) -> str | None:
        """A scan round through ``rooms`` (GlobalIds), else through the rooms ``stale_days`` old; the id."""
        robot = self._robot()
        if robot is None:
            return None
        command: TourCommand = {"v": VERSION, "id": self._next_id(), "requested_by": "dashboard"}
        if rooms:
            command["rooms"] = list(rooms)
        else:
            command["stale_days"] = float(stale_days if stale_days is not None else self.state.stale_days())
        self.session.put(keys.cmd(robot, "tour"), encode(command))
        return str(command["id"])

    def request_tour(self, rooms: list[str] | None = None, stale_days: float | None = None) -> None:
        """Show order: the round the robot would drive from where it stands (``state.tour_preview``).

        It always answers beside the buttons (``state.tour_note``): that the robot is asked, then
        the order, or why there is none (no robot, the robot's refusal, no answer).
        """
        robot = self._robot()
        if robot is None:
            self.state.tour_note = f"cannot ask the round's order: {DISCONNECTED}"
            return
        query: TourQuery = {"v": VERSION}
        if rooms:
            query["rooms"] = list(rooms)
        else:
            query["stale_days"] = float(stale_days if stale_days is not None else self.state.stale_days())
        self.state.tour_note = "asking the robot for the round's order…"

        def show(reply: TourReply) -> None:
            with self.state.hold_trait_notifications():
                self.state.tour_preview = dict(reply)
                self.state.tour_note = ""

        def refused(text: str) -> None:
            with self.state.hold_trait_notifications():
                self.state.set_trait("tour_preview", None)
                self.state.tour_note = f"no order: {text}"
                self.state.add_message(f"scan round: {text}")

        self._query(keys.tour(robot), dict(query), TourReply, show, refused)

    def request_missions(self) -> None:
        """Ask the robot for its last mission records (shown in the missions panel)."""
        robot = self._robot()
        if robot is None:
            return
        query: MissionsQuery = {"v": VERSION, "last": self.config.missions_shown}
        self._query(keys.missions(robot), dict(query), MissionsReply, self._apply_missions)

    def request_deviations(self) -> None:
        """Ask the robot what its last mission compared found, with the BCF file (the map's toggle, Export BCF)."""
        robot = self.state.robot_id
        if robot is None:
            return
        query: DeviationsQuery = {"v": VERSION, "bcf": True}

        def refused(text: str) -> None:
            # before the first comparison, or a robot that does not compare: nothing to say
            if "no mission has been compared" not in text and not text.startswith("no answer from"):
                self.state.add_message(f"what differs from the model: {text}")

        self._query(keys.deviations(robot), dict(query), DeviationsReply, self.state.apply_deviations, refused)

    def _apply_missions(self, reply: MissionsReply) -> None:
        with self.state.hold_trait_notifications():
            self.state.missions = list(reply["missions"])
            if self.state.mission_shown >= len(self.state.missions):
                self.state.mission_shown = -1

    def stop(self) -> None:
        """Stop: the robot halts within one control cycle.

        Sent while the robot's token is up even if it seems silent: it may only be slow to talk,
        and a stop must never be held back by the dashboard's guess.
        """
        robot = self.state.robot_id if self.state.online else self._robot()
        if robot is not None:
            command: StopCommand = {"v": VERSION, "id": self._next_id()}
            self.session.put(keys.cmd(robot, "stop"), encode(command))

    def save_weights(self, config: WeightsConfig) -> None:
        """Save: the robot puts these weights in force and writes its weights file; acked by event."""
        robot = self._robot()
        if robot is None:
            self.state.weights_state = f"not saved: {DISCONNECTED}"  # beside Save, where it was pressed
            return
        command: WeightsCommand = {"v": VERSION, "id": self._next_id(), "weights": weights_json(config)}
        with self.state.hold_trait_notifications():
            self.state.weights_pending = str(command["id"])
            self.state.weights_state = "saving…"
        self.session.put(keys.cmd(robot, "weights"), encode(command))

    def save_site(
        self, room: str, *, hazard: bool, description: str, last_scan_date: str | None, set_scan: bool
    ) -> None:
        """Save a room's hazard (and scan date when ``set_scan``); shown saved once acknowledged."""
        robot = self._robot()
        if robot is None:
            self.state.site_state = f"not saved: {DISCONNECTED}"  # beside Save, where it was pressed
            return
        command: SiteCommand = {
            "v": VERSION,
            "id": self._next_id(),
            "room": room,
            "hazard": hazard,
            "hazard_description": description,
        }
        if set_scan:
            command["last_scan_date"] = last_scan_date
        with self.state.hold_trait_notifications():
            self.state.site_pending = {**self.state.site_pending, str(command["id"]): room}
            self.state.site_state = "saving…"
        self.session.put(keys.cmd(robot, "site"), encode(command))

    def refresh_building(self) -> None:
        """Ask the building again (rooms' hazard, scan dates and weights change after a site save)."""
        robot = self.state.robot_id
        if robot is not None:
            self._query(keys.building(robot), None, BuildingReply, self._apply_building)


def _error_text(payload: bytes) -> str:
    """The message of an error reply, or the raw payload when it is not one."""
    try:
        reply = decode(payload, ErrorReply)
    except MessageError:
        return payload.decode("utf-8", "replace") or "the robot refused the query"
    return reply["error"]
