"""The headless robot process: one simulated Jackal served over Eclipse Zenoh (``docs/protocol.md``).

:class:`RobotNode` has a lifecycle: built from a :class:`RobotConfig` (it reads the building, the
site status and the weights, rasterises the storeys and places the robot), :meth:`RobotNode.serve`
declares every queryable, subscriber and publisher on a session the caller opened and starts the
control loop in a background thread, and :meth:`RobotNode.close` stops the loop, writes the site
status and undeclares everything, the liveliness token first. :func:`main` is the ``birs robot``
process around it: it opens the session, serves until SIGINT or SIGTERM and closes.

Threads: the control loop owns the :class:`~birs_core.navigation.simulation.SimulatedRobot`; Zenoh callbacks
decode and check commands, plan goals and answer queries on Zenoh's threads, and hand anything
that touches the robot (goal, stop, initial pose) to the loop through a queue, which the loop
drains at the start of every control cycle, so a stop is obeyed within one cycle. The site
status, the weights and the map built from them are swapped whole under one lock.
"""

from __future__ import annotations

import base64
import dataclasses
import datetime as dt
import json
import math
import queue
import signal
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from types import FrameType
from typing import Any

import numpy as np
import numpy.typing as npt
import shapely
import zenoh

from birs_core.bim.errors import AmbiguousSpaceError, SiteStatusError, UnknownSpaceError
from birs_core.bim.json_view import door_json, passage_json, rings, vertical_json
from birs_core.bim.load import load_building
from birs_core.bim.model import Building, Space, SpaceStatus
from birs_core.bim.rooms import resolve_space
from birs_core.bim.site_file import default_site_path, load_site_status, save_site_status
from birs_core.bim.site_status import effective_status, parse_scan_date
from birs_core.errors import BirsError
from birs_core.mapping.grid import OccupancyGrid
from birs_core.mapping.preview import grid_png
from birs_core.mapping.rasterize import rasterize_building
from birs_core.navigation.mission import MissionState, RoomMap, label_rooms, scanned_status
from birs_core.navigation.simulation import SimulatedRobot, StepResult
from birs_core.protocol import keys
from birs_core.protocol import messages as msg
from birs_core.protocol.errors import MessageError
from birs_core.robot.config import DEFAULT_LISTEN, RobotConfig
from birs_core.robot.errors import CommandError, RobotConfigError, RobotError
from birs_core.topology.build import build_hypergraph
from birs_core.topology.errors import TopologyError
from birs_core.topology.export import hypergraph_to_json, plan_to_json
from birs_core.topology.hypergraph import Hypergraph
from birs_core.topology.planner import Plan, PlannerConfig, plan
from birs_core.topology.weights import Weights, WeightsConfig, compute_weights
from birs_core.topology.weights_file import load_weights

__all__ = ["RobotNode", "main", "zenoh_config"]


def zenoh_config(config: RobotConfig) -> zenoh.Config:
    """The Zenoh configuration of the robot: the file's, or a loopback peer; then the endpoints given."""
    try:
        if config.zenoh_config is not None:
            conf = zenoh.Config.from_file(str(config.zenoh_config))
            listen, connect = config.listen, config.connect
        else:
            conf = zenoh.Config()
            conf.insert_json5("mode", '"peer"')
            conf.insert_json5("scouting/multicast/enabled", "false")
            conf.insert_json5("scouting/gossip/enabled", "false")  # talk only to the peers named
            listen, connect = config.listen or DEFAULT_LISTEN, config.connect
        if listen is not None:
            conf.insert_json5("listen/endpoints", json.dumps(list(listen)))
        if connect is not None:
            conf.insert_json5("connect/endpoints", json.dumps(list(connect)))
    except zenoh.ZError as exc:
        raise RobotConfigError(f"Zenoh configuration refused: {exc}") from exc
    return conf


@dataclass(frozen=True, slots=True)
class _Site:
    """The site status, the weights and the map weighed with them: replaced whole, never mutated."""

    overrides: dict[str, SpaceStatus]  # what the site file holds
    status: dict[str, SpaceStatus]  # every space: IFC, then the file
    weights_config: WeightsConfig
    graph: Hypergraph
    weights: Weights


@dataclass(frozen=True, slots=True)
class _Goal:
    """A planned goal on its way to the control loop."""

    plan: Plan
    destination: str  # display name
    command_id: msg.CommandId | None


@dataclass(frozen=True, slots=True)
class _Stop:
    command_id: msg.CommandId | None


@dataclass(frozen=True, slots=True)
class _InitialPose:
    pose: tuple[float, float, float]  # [m, m, rad]
    std: tuple[float, float, float]  # [m, m, rad]
    command_id: msg.CommandId | None


class RobotNode:
    """One robot: the building, its maps, the simulated Jackal, and its Zenoh face. See the module docstring.

    ``clock`` and ``sleep`` pace the loop in wall-clock time; ``today`` dates the scan ages.
    """

    def __init__(
        self,
        config: RobotConfig,
        *,
        clock: Callable[[], float] = time.monotonic,
        today: Callable[[], dt.date] = dt.date.today,
    ) -> None:
        self.config = config
        self.robot_id = config.robot_id
        self._clock = clock
        self._today = today
        model = config.model
        if model is None:
            from birs_core.bim.sample import default_sample_path

            model = default_sample_path()
        self.model_path = Path(model)
        self.building: Building = load_building(self.model_path)
        self.site_path = config.site or default_site_path(self.model_path)
        overrides = load_site_status(self.site_path) if self.site_path.is_file() else {}
        weights_config = WeightsConfig() if config.weights is None else load_weights(config.weights)
        self._lock = threading.Lock()
        self._site = self._weigh(overrides, weights_config)
        self.grids: dict[str, OccupancyGrid] = rasterize_building(self.building)
        if not self.grids:
            raise RobotError(f"{self.model_path}: no storey has anything to map")
        start = self._start_space()
        assert start.storey is not None
        self.storey = start.storey
        grid = self.grids[self.storey]
        spaces = self.building.spaces_on(self.storey)
        self.rooms: RoomMap = label_rooms(
            grid,
            [s.global_id for s in spaces],
            [s.display_name for s in spaces],
            [s.footprint for s in spaces],
        )
        self._room_spaces: tuple[Space, ...] = spaces
        rng = np.random.default_rng(config.seed)
        self.driver = SimulatedRobot(
            grid, (*start.center, 0.0), rng, rooms=self.rooms, config=config.simulation
        )
        self._maps = {gid: self._map_reply(g) for gid, g in self.grids.items()}
        self._commands: queue.SimpleQueue[_Goal | _Stop | _InitialPose] = queue.SimpleQueue()
        self._wake = threading.Event()
        self._stopping = threading.Event()
        self._thread: threading.Thread | None = None
        self._declared: list[Any] = []
        self._token: zenoh.LivelinessToken | None = None
        self._pubs: dict[str, zenoh.Publisher] = {}
        self._estimate: tuple[float, float, float] = tuple(float(v) for v in self.driver.estimate)  # type: ignore[assignment]
        self._room = self.driver.room_at(self.driver.estimate[:2])
        self._goal: _Goal | None = None
        self._path_due = False
        self._await_motion: npt.NDArray[np.float64] | None = None  # truth when a goal started
        self._last_status: tuple[object, ...] = ()
        self._last_status_wall = -math.inf
        self._last_state = MissionState.IDLE
        self._replans = 0
        self._scans = 0

    # -- lifecycle --------------------------------------------------------------------------------

    def serve(self, session: zenoh.Session) -> None:
        """Declare every key of ``docs/protocol.md`` on ``session``, start the loop, then the token."""
        rid = self.robot_id
        for name, key in (
            ("pose", keys.pose(rid)),
            ("status", keys.status(rid)),
            ("path", keys.path(rid)),
            ("scan", keys.scan(rid)),
            ("events", keys.events(rid)),
        ):
            self._pubs[name] = session.declare_publisher(key)
        self._declared += [
            session.declare_queryable(keys.building(rid), self._guard(self._on_building)),
            session.declare_queryable(keys.map_any(rid), self._guard(self._on_map)),
            session.declare_queryable(keys.weights(rid), self._guard(self._on_weights)),
            session.declare_queryable(keys.plan(rid), self._guard(self._on_plan)),
            session.declare_subscriber(keys.cmd_any(rid), self._on_command),
        ]
        self._thread = threading.Thread(target=self._loop, name=f"birs-robot-{rid}", daemon=True)
        self._thread.start()
        self._token = session.liveliness().declare_token(keys.alive(rid))

    def close(self) -> None:
        """Stop the loop and the robot, write the site status, undeclare the token and every key."""
        if self._token is not None:
            self._token.undeclare()  # type: ignore[no-untyped-call]
            self._token = None
        self._stopping.set()
        self._wake.set()
        if self._thread is not None:
            self._thread.join(timeout=5.0)
            self._thread = None
        self.driver.stop()
        with self._lock:
            site = self._site
            try:
                save_site_status(self.site_path, site.overrides, self._names())
            except SiteStatusError as exc:
                print(f"birs robot: {exc}", file=sys.stderr)
        if self._pubs:
            self._publish_status(force=True)
        for entity in self._declared:
            entity.undeclare()
        for pub in self._pubs.values():
            pub.undeclare()  # type: ignore[no-untyped-call]
        self._declared = []
        self._pubs = {}

    # -- the control loop -------------------------------------------------------------------------

    def _loop(self) -> None:
        """Step the driver at the control rate, ``speed`` times faster than the wall clock."""
        period = self.config.dt / self.config.speed  # wall-clock time of one cycle [s]
        wall0, k0 = self._clock(), self.driver.k
        while not self._stopping.is_set():
            try:
                self._apply_commands()
                result = self.driver.step()
                self._publish_step(result)
            except Exception as exc:  # the process must outlive any bug in one cycle
                self.driver.stop()
                self._event("error", f"control loop: {type(exc).__name__}: {exc}")
            ahead = wall0 + (self.driver.k - k0) * period - self._clock()
            if ahead > 0.0:
                self._wake.wait(ahead)
                self._wake.clear()
            elif -ahead > self.config.max_lag:
                wall0, k0 = self._clock(), self.driver.k

    def _apply_commands(self) -> None:
        while True:
            try:
                command = self._commands.get_nowait()
            except queue.Empty:
                return
            if isinstance(command, _Stop):
                self.driver.stop()
                self._event("ack", "stopped", command_id=command.command_id, command="stop")
            elif isinstance(command, _InitialPose):
                self.driver.set_pose(command.pose, command.std)
                self._event("ack", "pose estimate set", command_id=command.command_id, command="initialpose")
            else:
                self._start_goal(command)

    def _start_goal(self, goal: _Goal) -> None:
        replaced = self._goal is not None and not self.driver.executor.done
        self.driver.start(goal.plan.best.waypoints)
        self._goal = goal
        self._path_due = True
        self._replans = 0
        self._await_motion = self.driver.robot.pose.copy()
        best = goal.plan.best
        via = " → ".join(r.display_name for r in best.rooms)
        self._event(
            "ack",
            f"going to {goal.destination} via {via}" + (" (replaces the previous goal)" if replaced else ""),
            command_id=goal.command_id,
            command="goal",
            room=goal.destination,
        )
        if best.warning.active:
            self._event("hazard_warning", best.warning.message, command_id=goal.command_id, command="goal")

    def _publish_step(self, result: StepResult) -> None:
        cfg = self.config
        k = self.driver.k
        self._estimate = (float(result.estimate[0]), float(result.estimate[1]), float(result.estimate[2]))
        self._room = self.driver.room_at(result.estimate[:2])
        state = self.driver.executor.state
        changed = state != self._last_state
        moved = self._await_motion is not None and bool(np.any(result.truth != self._await_motion))
        if moved:
            self._await_motion = None
        pose_every = max(int(cfg.simulation.jackal.control_rate * cfg.speed // cfg.pose_rate), 1)
        if changed or moved or k % pose_every == 0:
            self._publish_pose(result)
        if result.hits is not None:
            self._scans += 1
            scan_every = max(int(cfg.simulation.lidar_rate * cfg.speed // cfg.scan_rate), 1)
            if self._scans % scan_every == 0:
                self._publish_scan(result)
        if result.emergency_stop:
            self._event("emergency_stop", "the depth camera's stop zone is occupied", room=self._room_name())
        replans = self.driver.executor.counters.replans
        if replans > self._replans and self._goal is not None:
            self._replans = replans
            self._event("replanned", self.driver.executor.message, room=self._room_name())
            self._path_due = True
        if changed:
            self._on_state_change(self._last_state, state)
            self._last_state = state
        self._publish_status()
        if self._path_due and self._goal is not None:
            self._path_due = False
            self._publish_path(self._goal)

    def _on_state_change(self, before: MissionState, after: MissionState) -> None:
        goal_id = None if self._goal is None else self._goal.command_id
        message = self.driver.executor.message
        kinds = {
            MissionState.ARRIVED: "arrived",
            MissionState.FAILED: "failed",
            MissionState.STOPPED: "stopped",
            MissionState.BLOCKED: "blocked",
        }
        kind = kinds.get(after)
        if kind is not None and before != after:
            self._event(kind, message, command_id=goal_id, room=self._room_name())
        if after in {MissionState.ARRIVED, MissionState.FAILED, MissionState.STOPPED} and before != after:
            self._record_scans(goal_id)

    def _commit_site(self, overrides: dict[str, SpaceStatus]) -> None:
        """Save ``overrides`` to the site file, then plan with them; the caller holds ``_lock``.

        Saved first: what the robot acts on is never ahead of what survives a crash.
        """
        save_site_status(self.site_path, overrides, self._names())
        self._site = self._weigh(overrides, self._site.weights_config)

    def _record_scans(self, goal_id: msg.CommandId | None) -> None:
        """Date the rooms the mission stayed in as scanned today: saved first, then announced.

        The paper's missions collect data on the way, and stale rooms weigh less so that later
        missions pass through them (w_s); the dates are what keeps that loop going.
        """
        if not self.config.record_scans:
            return
        visits = self.driver.executor.visits
        with self._lock:
            site = self._site
            scanned = scanned_status(site.status, visits, self._today(), self.config.scan_min_stay)
            changed = {gid: s for gid, s in scanned.items() if s != site.status.get(gid)}
            if not changed:
                return
            self._commit_site({**site.overrides, **changed})
        names = sorted(self.building.space(gid).display_name for gid in changed)
        self._event(
            "scanned",
            f"scanned {self._today().isoformat()}: {', '.join(names)} (saved to {self.site_path.name})",
            command_id=goal_id,
            room=self._room_name(),
        )

    # -- publications -----------------------------------------------------------------------------

    def _room_name(self) -> str | None:
        return None if self._room < 0 else self.rooms.names[self._room]

    def _publish_pose(self, r: StepResult) -> None:
        message: msg.Pose = {
            "v": msg.VERSION,
            "t": round(r.t, 4),
            "estimate": {
                "x": float(r.estimate[0]),
                "y": float(r.estimate[1]),
                "yaw": float(r.estimate[2]),
                "cov": [[float(c) for c in row] for row in r.covariance],
            },
            "truth": {"x": float(r.truth[0]), "y": float(r.truth[1]), "yaw": float(r.truth[2])},
            "room": self._room_name(),
        }
        self._pubs["pose"].put(msg.encode(message))

    def _publish_scan(self, r: StepResult) -> None:
        assert r.hits is not None
        hits = r.hits[np.isfinite(r.hits).all(axis=1)]
        n = self.config.scan_points
        if hits.shape[0] > n:
            hits = hits[np.linspace(0, hits.shape[0] - 1, n).astype(np.int64)]
        message: msg.Scan = {"v": msg.VERSION, "t": round(r.t, 4), "points": np.round(hits, 3).tolist()}
        self._pubs["scan"].put(msg.encode(message))

    def _publish_status(self, *, force: bool = False) -> None:
        status = self.driver.status()
        goal = self._goal
        warning = goal.plan.best.warning.message if goal is not None and goal.plan.best.warning.active else ""
        key = (status.state, status.leg, status.legs, self._room, None if goal is None else id(goal), warning)
        now = self._clock()
        if (
            not force
            and key == self._last_status
            and now - self._last_status_wall < self.config.status_period
        ):
            return
        self._last_status = key
        self._last_status_wall = now
        message: msg.Status = {
            "v": msg.VERSION,
            "t": round(self.driver.time, 4),
            "state": status.state.value,
            "leg": status.leg,
            "legs": status.legs,
            "current_room": self._room_name(),
            "goal": None if goal is None else goal.destination,
            "goal_id": None if goal is None else goal.command_id,
            "warning": warning,
            "message": status.message,
        }
        self._pubs["status"].put(msg.encode(message))

    def _publish_path(self, goal: _Goal) -> None:
        executor = self.driver.executor
        legs = self.driver.leg_paths(executor.waypoints)
        current = executor.status().leg
        if executor.path is not None and 1 <= current <= len(legs):
            legs[current - 1] = executor.path
        message: msg.PathMessage = {
            "v": msg.VERSION,
            "t": round(self.driver.time, 4),
            "goal_id": goal.command_id,
            "plan": plan_to_json(goal.plan),
            "legs": [np.round(leg, 3).tolist() for leg in legs],
            "leg": current,
        }
        self._pubs["path"].put(msg.encode(message))

    def _event(
        self,
        kind: str,
        message: str,
        *,
        command_id: msg.CommandId | None = None,
        command: str | None = None,
        field: str = "",
        room: str | None = None,
    ) -> None:
        event: msg.Event = {
            "v": msg.VERSION,
            "t": round(self.driver.time, 4),
            "kind": kind,
            "message": message,
            "id": command_id,
            "command": command,
            "field": field,
            "room": room,
        }
        pub = self._pubs.get("events")
        if pub is not None:
            pub.put(msg.encode(event))

    # -- commands (Zenoh's threads) ---------------------------------------------------------------

    def _on_command(self, sample: zenoh.Sample) -> None:
        name = str(sample.key_expr).rsplit("/", 1)[-1]
        command_id: msg.CommandId | None = None
        try:
            handler = self._handlers().get(name)
            if handler is None:
                raise CommandError(f"unknown command {name!r} (commands: {', '.join(keys.COMMANDS)})")
            document = _raw(sample.payload.to_bytes())
            if isinstance(document, dict) and isinstance(document.get("id"), str | int):
                command_id = document["id"]
            handler(sample.payload.to_bytes())
        except (MessageError, CommandError) as exc:
            known = name if name in keys.COMMANDS else None
            self._event("error", str(exc), command_id=command_id, command=known, field=exc.field)
        except BirsError as exc:
            known = name if name in keys.COMMANDS else None
            self._event("error", str(exc), command_id=command_id, command=known)
        except Exception as exc:  # never let a command take the process down
            self._event("error", f"{name}: {type(exc).__name__}: {exc}", command_id=command_id)

    def _handlers(self) -> dict[str, Callable[[bytes], None]]:
        return {
            "goal": self._cmd_goal,
            "stop": self._cmd_stop,
            "weights": self._cmd_weights,
            "site": self._cmd_site,
            "initialpose": self._cmd_initialpose,
        }

    def _cmd_goal(self, payload: bytes) -> None:
        command = msg.decode(payload, msg.GoalCommand)
        goal = self._resolve(command["to"], "to")
        start = self._resolve(command["from"], "from") if "from" in command else self._current_space()
        site = self._site
        weights = site.weights
        if "weights" in command:
            weights = compute_weights(site.graph, msg.weights_config(command["weights"]), self._today())
        try:
            result = plan(site.graph, weights, start.global_id, goal.global_id, PlannerConfig())
        except TopologyError as exc:
            raise CommandError(str(exc), "to") from exc
        off = [r.display_name for r in result.best.rooms if r.storey != self.storey]
        if off:
            raise CommandError(
                f"the path leaves the robot's storey through {', '.join(off)}: the simulated robot drives one storey",
                "to",
            )
        self._commands.put(_Goal(result, goal.display_name, command.get("id")))
        self._wake.set()

    def _cmd_stop(self, payload: bytes) -> None:
        command = msg.decode(payload, msg.StopCommand)
        self._commands.put(_Stop(command.get("id")))
        self._wake.set()

    def _cmd_initialpose(self, payload: bytes) -> None:
        command = msg.decode(payload, msg.InitialPoseCommand)
        std = command.get("std", list(self.config.simulation.initial_std))
        self._commands.put(
            _InitialPose(
                (command["x"], command["y"], command["yaw"]), (std[0], std[1], std[2]), command.get("id")
            )
        )
        self._wake.set()

    def _cmd_weights(self, payload: bytes) -> None:
        command = msg.decode(payload, msg.WeightsCommand)
        config = msg.weights_config(command["weights"])
        with self._lock:
            self._site = self._weigh(self._site.overrides, config)
        self._event("ack", "weights replaced", command_id=command.get("id"), command="weights")

    def _cmd_site(self, payload: bytes) -> None:
        command = msg.decode(payload, msg.SiteCommand)
        space = self._resolve(command["room"], "room")
        with self._lock:
            site = self._site
            new = site.status[space.global_id]
            if "hazard" in command:
                description = (
                    command.get("hazard_description", new.hazard_description) if command["hazard"] else ""
                )
                new = dataclasses.replace(new, hazard=command["hazard"], hazard_description=description)
            elif "hazard_description" in command:
                new = dataclasses.replace(new, hazard_description=command["hazard_description"])
            if "last_scan_date" in command:
                day = command["last_scan_date"]
                try:
                    parsed = None if day is None else parse_scan_date(day, self._today())
                except SiteStatusError as exc:
                    raise CommandError(f"last_scan_date: {exc}", "last_scan_date") from None
                new = dataclasses.replace(new, last_scan_date=parsed)
            self._commit_site({**site.overrides, space.global_id: new})  # before the acknowledgement
        self._event(
            "ack",
            f"{space.display_name}: hazard {'on' if new.hazard else 'off'}, last scan "
            f"{new.last_scan_date.isoformat() if new.last_scan_date else 'never'} (saved to {self.site_path.name})",
            command_id=command.get("id"),
            command="site",
            room=space.display_name,
        )

    # -- queryables (Zenoh's threads) -------------------------------------------------------------

    def _guard(self, handler: Callable[[zenoh.Query], None]) -> Callable[[zenoh.Query], None]:
        """``handler`` answering every failure with an error reply naming it, never raising."""

        def answer(query: zenoh.Query) -> None:
            try:
                handler(query)
            except (MessageError, CommandError) as exc:
                _reply_err(query, str(exc), exc.field)
            except BirsError as exc:
                _reply_err(query, str(exc), "")
            except Exception as exc:
                _reply_err(query, f"{type(exc).__name__}: {exc}", "")

        return answer

    def _on_building(self, query: zenoh.Query) -> None:
        query.reply(query.key_expr, msg.encode(self.building_reply()))

    def _on_map(self, query: zenoh.Query) -> None:
        chunk = str(query.key_expr).rsplit("/", 1)[-1]
        reply = self._maps.get(keys.storey_id(chunk))
        if reply is None:
            known = ", ".join(keys.storey_key(g) for g in self._maps)
            raise CommandError(f"no map of storey {chunk!r} (maps: {known})", "storey")
        query.reply(query.key_expr, msg.encode(reply))

    def _on_weights(self, query: zenoh.Query) -> None:
        reply: msg.WeightsReply = {"v": msg.VERSION, "weights": msg.weights_json(self._site.weights_config)}
        query.reply(query.key_expr, msg.encode(reply))

    def _on_plan(self, query: zenoh.Query) -> None:
        if query.payload is None:
            raise MessageError("plan query: a payload {v, from, to, weights?, alternatives?} is needed")
        request = msg.decode(query.payload.to_bytes(), msg.PlanQuery)
        start = self._resolve(request["from"], "from")
        goal = self._resolve(request["to"], "to")
        site = self._site
        weights = site.weights
        if "weights" in request:
            weights = compute_weights(site.graph, msg.weights_config(request["weights"]), self._today())
        config = PlannerConfig(alternatives=request.get("alternatives", PlannerConfig().alternatives))
        try:
            result = plan(site.graph, weights, start.global_id, goal.global_id, config)
        except TopologyError as exc:
            raise CommandError(str(exc), "to") from exc
        reply: msg.PlanReply = {"v": msg.VERSION, **plan_to_json(result)}
        query.reply(query.key_expr, msg.encode(reply))

    # -- the building and its weights -------------------------------------------------------------

    def building_reply(self) -> msg.BuildingReply:
        """The building as ``birs/<id>/building`` answers it, with the site status and weights in force."""
        site = self._site
        nodes = hypergraph_to_json(site.graph)["nodes"]
        rooms: list[msg.RoomJson] = []
        for i, node in enumerate(nodes):
            space = self.building.space(node["global_id"])
            terms = site.weights.node_terms[i]
            rooms.append(
                {
                    **node,
                    "footprint": rings(space.footprint)[0][0],
                    "floor_z": round(space.floor_z, 4),
                    "weight": float(site.weights.node[i]),
                    "weight_terms": {
                        k: float(v) for k, v in zip(("w_m", "w_a", "w_s", "w_h"), terms, strict=True)
                    },
                }
            )
        b = self.building
        return {
            "v": msg.VERSION,
            "robot_id": self.robot_id,
            "name": b.name,
            "schema": b.schema,
            "storeys": [
                {
                    "global_id": s.global_id,
                    "name": s.name,
                    "elevation": s.elevation,
                    "map_key": keys.storey_key(s.global_id),
                }
                for s in b.storeys
            ],
            "rooms": rooms,
            "doors": [door_json(d) for d in b.doors],  # type: ignore[misc]
            "passages": [passage_json(p) for p in b.passages],  # type: ignore[misc]
            "vertical_connections": [vertical_json(v) for v in b.verticals],  # type: ignore[misc]
            "warnings": list(b.warnings),
        }

    def _weigh(self, overrides: dict[str, SpaceStatus], weights_config: WeightsConfig) -> _Site:
        status = effective_status(self.building, overrides)
        graph = build_hypergraph(self.building, status)
        return _Site(
            overrides, status, weights_config, graph, compute_weights(graph, weights_config, self._today())
        )

    def _names(self) -> dict[str, str]:
        return {s.global_id: s.display_name for s in self.building.spaces}

    def _resolve(self, name: str, field: str) -> Space:
        try:
            return resolve_space(self.building, name)
        except (UnknownSpaceError, AmbiguousSpaceError) as exc:
            raise CommandError(f"{field}: {exc}", field) from exc

    def _current_space(self) -> Space:
        """The room the estimate is in, else the nearest room of the storey."""
        if self._room >= 0:
            return self.building.space(self.rooms.space_ids[self._room])
        x, y, _ = self._estimate
        point = shapely.Point(x, y)
        return min(self._room_spaces, key=lambda s: s.footprint.distance(point))

    def _start_space(self) -> Space:
        if self.config.start_room is not None:
            try:
                space = resolve_space(self.building, self.config.start_room)
            except (UnknownSpaceError, AmbiguousSpaceError) as exc:
                raise RobotConfigError(f"--start: {exc}") from exc
            if space.storey not in self.grids:
                raise RobotConfigError(f"--start: {space.display_name} is on no mapped storey")
            return space
        for space in self.building.spaces:
            if space.storey in self.grids:
                return space
        raise RobotError(f"{self.model_path}: no room on a mapped storey to start in")

    def _map_reply(self, grid: OccupancyGrid) -> msg.MapReply:
        h, w = grid.shape
        return {
            "v": msg.VERSION,
            "storey": grid.storey,
            "storey_name": grid.storey_name,
            "resolution": grid.resolution,
            "origin": [float(grid.origin[0]), float(grid.origin[1])],
            "width": w,
            "height": h,
            "png": base64.b64encode(grid_png(grid)).decode("ascii"),
        }


def _raw(payload: bytes) -> object:
    """The JSON document of a payload, or None when it is none (to fish out a command's id)."""
    try:
        return json.loads(payload)
    except ValueError:  # not UTF-8 or not JSON: decode() names the problem
        return None


def _reply_err(query: zenoh.Query, error: str, field: str) -> None:
    reply: msg.ErrorReply = {"v": msg.VERSION, "error": error, "field": field}
    query.reply_err(msg.encode(reply))


def main(config: RobotConfig) -> int:
    """Run the robot until SIGINT or SIGTERM; exit code 0 after a clean shutdown."""
    node = RobotNode(config)
    done = threading.Event()

    def on_signal(signum: int, frame: FrameType | None) -> None:
        done.set()

    previous = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        with zenoh.open(zenoh_config(config)) as session:
            node.serve(session)
            print(
                f"birs robot {config.robot_id}: serving {keys.ROOT}/{config.robot_id}/ "
                f"({node.building.name or node.model_path.name}, {len(node.building.spaces)} rooms)",
                file=sys.stderr,
                flush=True,
            )
            try:
                while not done.wait(0.5):
                    pass
            finally:
                node.close()
    except zenoh.ZError as exc:
        raise RobotConfigError(f"Zenoh: {exc}") from exc
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
    return 0
