"""The Zenoh face of the robot process: a thin adapter around the mission service (``docs/protocol.md``).

:class:`RobotNode` puts a :class:`~birs_core.robot.service.MissionService` on Zenoh:
:meth:`RobotNode.serve` declares every queryable, subscriber and publisher on a session the caller
opened, attaches itself to the service as a sink (publications become puts on their keys),
starts the service's control loop, then declares the liveliness token; :meth:`RobotNode.close`
undeclares the token first, closes the service and undeclares everything. Commands are decoded and
checked here, by one thread in the order they arrived, and handed to the service; queries are answered from the service's replies. The node
never touches the drive or the navigation: all it knows is the service's methods.

Caps, before anything is decoded: a command or query payload of more than :data:`MAX_PAYLOAD`
bytes is refused unread, a command ``id`` longer than :data:`MAX_ID` characters (or an integer id
beyond ±2⁵³) is refused, and an error quotes a client's value in an excerpt only
(:func:`~birs_core.robot.errors.excerpt`), so neither memory nor any event, status or reply grows
with what a client sends (docs/protocol.md, "Limits").

:func:`main` is the ``birs robot`` process around it: it opens the session (and, with the ROS 2
drive or ``--ros2-graph``, BIRS's publications in the ROS 2 graph), serves until SIGINT or
SIGTERM and closes.
"""

from __future__ import annotations

import datetime as dt
import functools
import json
import signal
import sys
import threading
import time
from collections import deque
from collections.abc import Callable, Mapping
from types import FrameType
from typing import Any, TypeVar

import zenoh

from birs_core.errors import BirsError
from birs_core.protocol import keys
from birs_core.protocol import messages as msg
from birs_core.protocol.errors import MessageError
from birs_core.protocol.session import session_config
from birs_core.robot.config import DEFAULT_LISTEN, RobotConfig, require_ros2
from birs_core.robot.errors import CommandError, RobotConfigError, clip, excerpt
from birs_core.robot.service import MAX_MESSAGE, MissionService

__all__ = ["MAX_ID", "MAX_PAYLOAD", "RobotNode", "main", "zenoh_config"]

MAX_PAYLOAD = 64 * 1024  # bytes of a command or query payload at most
MAX_ID = 128  # characters of a command id at most
MAX_INT_ID = 2**53  # an integer id's magnitude below this (exact in every JSON reader)
COMMAND_BACKLOG = 256  # commands received and not yet checked; Zenoh holds back the rest
MAX_PENDING = 2048  # commands taken from the channel and not yet checked; the oldest beyond are refused
MAX_PENDING_BYTES = 8 * 1024 * 1024  # and their payloads' bytes
MAX_RUN = 32  # site edits (or weights commands) checked together and saved once

R = TypeVar("R")
T = TypeVar("T")


def zenoh_config(config: RobotConfig) -> zenoh.Config:
    """The robot's Zenoh configuration: BIRS's safe defaults, the file's settings, the endpoints given."""
    return session_config(config.zenoh_config, default_listen=DEFAULT_LISTEN, listen=config.listen,
                          connect=config.connect, insecure=config.insecure)  # fmt: skip


class RobotNode:
    """One robot's mission service served over Zenoh. See the module docstring."""

    def __init__(
        self,
        config: RobotConfig,
        *,
        clock: Callable[[], float] = time.monotonic,
        today: Callable[[], dt.date] = dt.date.today,
        service: MissionService | None = None,
    ) -> None:
        self.config = config
        self.robot_id = config.robot_id
        self.service = service or MissionService(config, clock=clock, today=today)
        self._declared: list[Any] = []
        self._token: zenoh.LivelinessToken | None = None
        self._pubs: dict[str, zenoh.Publisher] = {}
        self._commands: zenoh.Subscriber[zenoh.Handler[zenoh.Sample]] | None = None
        self._command_thread: threading.Thread | None = None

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
            session.declare_queryable(keys.missions(rid), self._guard(self._on_missions)),
            session.declare_queryable(keys.tour(rid), self._guard(self._on_tour)),
            session.declare_queryable(keys.deviations(rid), self._guard(self._on_deviations)),
        ]
        # Commands go into one channel as they arrive, without Python (a callback would wait for
        # the GIL, and two clients' commands would enter in whichever order the GIL was won);
        # one thread takes them out in that order.
        self._commands = session.declare_subscriber(keys.cmd_any(rid), zenoh.handlers.FifoChannel(COMMAND_BACKLOG))
        self.service.attach(self)
        self.service.start()
        self._command_thread = threading.Thread(
            target=self._take_commands, args=(self._commands,), name=f"birs-commands-{rid}", daemon=True
        )
        self._command_thread.start()
        self._token = session.liveliness().declare_token(keys.alive(rid))

    def close(self) -> None:
        """Undeclare the token, close the service (loop, robot, site file), undeclare every key."""
        if self._token is not None:
            self._token.undeclare()  # type: ignore[no-untyped-call]
            self._token = None
        if self._commands is not None:
            self._commands.undeclare()  # type: ignore[no-untyped-call]  # ends the command thread's loop
            self._commands = None
        if self._command_thread is not None:
            self._command_thread.join(timeout=5.0)
            self._command_thread = None
        self.service.close()
        for entity in self._declared:
            entity.undeclare()
        for pub in self._pubs.values():
            pub.undeclare()  # type: ignore[no-untyped-call]
        self._declared = []
        self._pubs = {}

    def publish(self, name: str, message: Mapping[str, object]) -> None:
        """The service's publication ``name`` as a put on its key (a :class:`~birs_core.robot.service.Sink`)."""
        pub = self._pubs.get(name)
        if pub is not None:
            pub.put(msg.encode(message))

    def building_reply(self) -> msg.BuildingReply:
        """The building as ``birs/<id>/building`` answers it."""
        return self.service.building_reply()

    # -- commands (Zenoh's threads) ---------------------------------------------------------------

    def _take_commands(self, commands: zenoh.Subscriber[zenoh.Handler[zenoh.Sample]]) -> None:
        """Check and queue the commands in the order Zenoh received them (until undeclared).

        What has arrived is taken from the channel before each command (or run of site edits or
        weights) is checked, so a stop waits behind no flood, however long its backlog: it goes
        first (:meth:`_stops_first`). A backlog beyond :data:`MAX_PENDING` commands or
        :data:`MAX_PENDING_BYTES` (commands coming faster than they can be checked) is shed: the
        oldest are refused unread, each with an error event, rather than held (memory) or left in
        the link (where a stop would wait behind them).
        """
        pending = _Pending()
        arrived = functools.partial(self._take_arrived, commands, pending)
        for sample in commands:
            self._admit(sample, pending)
            while pending.items or pending.refused:
                arrived()
                if pending.refused:  # a few at a time: what arrives meanwhile is taken in between
                    self._refuse([pending.refused.popleft() for _ in range(min(MAX_RUN, len(pending.refused)))])
                elif pending.items:
                    self._on_run(pending.take_run(MAX_RUN), arrived)

    def _take_arrived(self, commands: zenoh.Subscriber[zenoh.Handler[zenoh.Sample]], pending: _Pending) -> None:
        """Move what has arrived into ``pending``; its stops first, then the backlog held to its caps."""
        try:
            while (more := commands.try_recv()) is not None:
                self._admit(more, pending)
        except zenoh.ZError:  # undeclared (the node closes): what was taken is still checked
            pass
        if pending.stops:
            self._stops_first(pending)
        if len(pending.items) > MAX_PENDING or pending.size > MAX_PENDING_BYTES:
            self._shed(pending)

    def _admit(self, sample: zenoh.Sample, pending: _Pending) -> None:
        """Into ``pending``, but a payload over :data:`MAX_PAYLOAD`: refused unread at once, its bytes not held."""
        if len(sample.payload) > MAX_PAYLOAD:
            self._on_command(sample)
        else:
            pending.add(sample)

    def _shed(self, pending: _Pending) -> None:
        """Set aside the oldest commands but the stops until the backlog is within its caps: each is
        refused unread (:meth:`_refuse`), once the stops and the commands arrived meanwhile are taken."""
        waiting = len(pending.items)
        over, over_bytes = waiting - MAX_PENDING, pending.size - MAX_PENDING_BYTES
        items = list(pending.items)
        pending.clear()  # the refused ones stay
        for name, sample in items:
            if name == "stop" or (over <= 0 and over_bytes <= 0):
                pending.add(sample, name)
            else:
                over, over_bytes = over - 1, over_bytes - len(sample.payload)
                pending.refused.append((name, sample, waiting))

    def _refuse(self, refused: list[tuple[str, zenoh.Sample, int]]) -> None:
        """The error events of commands shed unread (the backlog was over its caps)."""
        for name, sample, waiting in refused:
            payload = sample.payload.to_bytes() if len(sample.payload) <= MAX_PAYLOAD else b""
            self.service.event(
                "error",
                f"{excerpt(name)}: refused unread, {waiting} commands were waiting to be checked "
                f"(at most {MAX_PENDING}): send fewer",
                command_id=msg.command_id(payload),
                command=name if name in keys.COMMANDS else None,
            )

    def _stops_first(self, pending: _Pending) -> None:
        """Take the stops out of ``pending`` and queue them now: the goals and rounds received before
        the last valid one are acknowledged as replaced (as the loop would, applying them in order)
        and dropped, before the stop is queued, so the acknowledgements keep the order received."""
        items = list(pending.items)
        stops = [
            (i, stop)
            for i, (name, sample) in enumerate(items)
            if name == "stop"
            for stop in self._checked(sample, lambda p: msg.decode(p, msg.StopCommand))
        ]
        last = stops[-1][0] if stops else 0
        replaced = {i for i, (name, _) in enumerate(items[:last]) if name in ("goal", "tour")}
        for i in sorted(replaced):
            self._replaced_by_stop(*items[i])
        for _, stop in stops:
            self.service.stop(stop)
        pending.clear()
        for i, (name, sample) in enumerate(items):
            if name != "stop" and i not in replaced:
                pending.add(sample, name)

    def _on_run(self, run: list[tuple[str, zenoh.Sample]], between: Callable[[], None]) -> None:
        """One command, or a run of site edits saved once or of weights commands putting the last in
        force (``MissionService.set_site_many``, ``set_weights_many``), ``between`` called after each
        is checked (the stops that arrived meanwhile go first)."""
        name, batch = run[0][0], [sample for _, sample in run]
        if name == "site" and len(batch) > 1:
            self._on_many(batch, msg.SiteCommand, self.service.set_site_many, between)
        elif name == "weights" and len(batch) > 1:
            self._on_many(batch, msg.WeightsCommand, self.service.set_weights_many, between)
        else:
            self._on_command(batch[0])

    def _replaced_by_stop(self, name: str, sample: zenoh.Sample) -> None:
        """A goal or round a later stop of the same burst replaces: acknowledged, never checked or driven."""
        payload = sample.payload.to_bytes() if len(sample.payload) <= MAX_PAYLOAD else b""
        self.service.event(
            "ack", f"{name}: replaced by a later stop before it started", command_id=msg.command_id(payload), command=name
        )

    def _on_many(
        self, samples: list[zenoh.Sample], kind: type[T], apply: Callable[[list[T]], None], between: Callable[[], None]
    ) -> None:
        """Commands of one kind checked one by one (each refusal its error event), then applied together."""
        valid: list[T] = []
        for sample in samples:
            valid += self._checked(sample, lambda p: msg.decode(p, kind))
            between()
        if valid:
            self._checked(samples[-1], lambda _: apply(valid))

    def _on_command(self, sample: zenoh.Sample) -> bool:
        """Check and hand one command to the service; whether it was taken (else an error event says why)."""
        handler = self._handlers().get(keys.command_of(str(sample.key_expr)))
        return bool(self._checked(sample, handler))

    def _checked(self, sample: zenoh.Sample, handler: Callable[[bytes], R] | None) -> list[R]:
        """``[handler(payload)]``, or ``[]`` after the error event naming what was wrong."""
        name = keys.command_of(str(sample.key_expr))
        command_id: msg.CommandId | None = None
        event = self.service.event
        try:
            if handler is None:
                raise CommandError(_unknown(str(sample.key_expr), name))
            payload = _capped(sample.payload)
            command_id = _command_id(_raw(payload))
            return [handler(payload)]
        except (MessageError, CommandError) as exc:
            known = name if name in keys.COMMANDS else None
            event("error", str(exc), command_id=command_id, command=known, field=exc.field)
        except BirsError as exc:
            known = name if name in keys.COMMANDS else None
            event("error", str(exc), command_id=command_id, command=known)
        except Exception as exc:  # never let a command take the process down
            known = name if name in keys.COMMANDS else None
            event("error", f"{excerpt(name)}: {type(exc).__name__}: {exc}", command_id=command_id, command=known)
        return []

    def _handlers(self) -> dict[str, Callable[[bytes], None]]:
        s = self.service
        return {
            "goal": lambda p: s.goal(msg.decode(p, msg.GoalCommand)),
            "stop": lambda p: s.stop(msg.decode(p, msg.StopCommand)),
            "weights": lambda p: s.set_weights(msg.decode(p, msg.WeightsCommand)),
            "site": lambda p: s.set_site(msg.decode(p, msg.SiteCommand)),
            "initialpose": lambda p: s.initial_pose(msg.decode(p, msg.InitialPoseCommand)),
            # missions across storeys (robot/lift.py)
            "lift_done": lambda p: s.lift_done(msg.decode(p, msg.LiftDoneCommand)),
            "tour": lambda p: s.tour(msg.decode(p, msg.TourCommand)),
        }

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
        query.reply(query.key_expr, msg.encode(self.service.building_reply()))

    def _on_map(self, query: zenoh.Query) -> None:
        chunk = str(query.key_expr).rsplit("/", 1)[-1]
        query.reply(query.key_expr, msg.encode(self.service.map_reply(chunk)))

    def _on_weights(self, query: zenoh.Query) -> None:
        query.reply(query.key_expr, msg.encode(self.service.weights_reply()))

    def _on_plan(self, query: zenoh.Query) -> None:
        if query.payload is None:
            raise MessageError("plan query: a payload {v, from, to, weights?, alternatives?} is needed")
        request = msg.decode(_capped(query.payload), msg.PlanQuery)
        query.reply(query.key_expr, msg.encode(self.service.plan_reply(request)))

    def _on_tour(self, query: zenoh.Query) -> None:
        if query.payload is None:
            raise MessageError("tour query: a payload {v, rooms? | stale_days?} is needed")
        request = msg.decode(_capped(query.payload), msg.TourQuery)
        query.reply(query.key_expr, msg.encode(self.service.tour_reply(request)))

    def _on_missions(self, query: zenoh.Query) -> None:
        request = None if query.payload is None else msg.decode(_capped(query.payload), msg.MissionsQuery)
        query.reply(query.key_expr, msg.encode(self.service.missions_reply(request)))

    def _on_deviations(self, query: zenoh.Query) -> None:
        request = None if query.payload is None else msg.decode(_capped(query.payload), msg.DeviationsQuery)
        query.reply(query.key_expr, msg.encode(self.service.deviations_reply(request)))


def _unknown(key: str, name: str) -> str:
    """The error for a put on ``key`` under ``cmd`` naming no command (``name``: what follows ``cmd/``)."""
    what = f"unknown command {excerpt(name)}" if name else f"{excerpt(key)} names no command"
    return f"{what} (commands: {', '.join(keys.COMMANDS)})"


class _Pending:
    """Commands taken from the channel and not checked yet, in order, with their stops and bytes counted."""

    def __init__(self) -> None:
        self.items: deque[tuple[str, zenoh.Sample]] = deque()
        self.stops = 0
        self.size = 0  # payload bytes
        self.refused: deque[tuple[str, zenoh.Sample, int]] = deque()  # shed, to be answered: name, sample, backlog

    def add(self, sample: zenoh.Sample, name: str | None = None) -> None:
        name = keys.command_of(str(sample.key_expr)) if name is None else name
        self.items.append((name, sample))
        self.stops += name == "stop"
        self.size += len(sample.payload)

    def clear(self) -> None:
        """Empty the commands to check (not those refused, still to be answered)."""
        self.items.clear()
        self.stops = self.size = 0

    def take_run(self, most: int) -> list[tuple[str, zenoh.Sample]]:
        """The first command, with those of the same kind right behind it when it edits the site or weights."""
        first = self.items.popleft()
        run = [first]
        while first[0] in ("site", "weights") and self.items and self.items[0][0] == first[0] and len(run) < most:
            run.append(self.items.popleft())
        for _, sample in run:
            self.size -= len(sample.payload)
        return run


def _capped(payload: zenoh.ZBytes) -> bytes:
    """The bytes of ``payload``, refused unread beyond :data:`MAX_PAYLOAD`."""
    size = len(payload)
    if size > MAX_PAYLOAD:
        raise CommandError(f"a payload of {size} bytes is refused (at most {MAX_PAYLOAD})")
    return payload.to_bytes()


def _command_id(document: object) -> msg.CommandId | None:
    """The ``id`` of a command's document: None when it has none; CommandError when it is too long."""
    if not isinstance(document, dict):
        return None
    value = document.get("id")
    if isinstance(value, str) and len(value) > MAX_ID:
        raise CommandError(f"id: {excerpt(value)} is longer than {MAX_ID} characters", "id")
    if isinstance(value, int) and not isinstance(value, bool) and abs(value) >= MAX_INT_ID:
        raise CommandError(f"id: {excerpt(value)} is beyond ±2**53", "id")
    return value if isinstance(value, str | int) and not isinstance(value, bool) else None


def _raw(payload: bytes) -> object:
    """The JSON document of a payload, or None when it is none (to fish out a command's id).

    A payload nested too deep is not read (``json`` would recurse once per level, into a
    ``RecursionError``): the command's decode refuses it with the protocol's one-line error.
    """
    if msg.nested_too_deep(payload):
        return None
    try:
        return json.loads(payload)
    except ValueError:  # not UTF-8 or not JSON: decode() names the problem
        return None


def _reply_err(query: zenoh.Query, error: str, field: str) -> None:
    reply: msg.ErrorReply = {"v": msg.VERSION, "error": clip(error, MAX_MESSAGE), "field": clip(field, MAX_ID)}
    query.reply_err(msg.encode(reply))


def main(config: RobotConfig) -> int:
    """Run the robot until SIGINT or SIGTERM; exit code 0 after a clean shutdown."""
    on_ros2 = config.drive in ("ros2", "nav2")
    if on_ros2 or config.ros2.graph:
        require_ros2(f"--drive {config.drive}" if on_ros2 else "--ros2-graph")
    service = MissionService(config)
    service.warm_up()  # a first plan must not wait seconds for numba: the dashboard gives up after 5 s
    node = RobotNode(config, service=service)
    graph = None
    if on_ros2 or config.ros2.graph:
        from birs_core.robot.ros2_graph import RosGraph  # rclpy only when asked for

        graph = RosGraph(service, config.ros2)
        service.attach(graph)
    done = threading.Event()

    def on_signal(signum: int, frame: FrameType | None) -> None:
        done.set()

    previous = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        with zenoh.open(zenoh_config(config)) as session:
            node.serve(session)
            b = service.building
            print(
                f"birs robot {config.robot_id}: serving {keys.ROOT}/{config.robot_id}/ "
                f"({b.name or service.model_path.name}, {len(b.spaces)} rooms, drive {config.drive})",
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
        if graph is not None:
            graph.close()
        for s, handler in previous.items():
            signal.signal(s, handler)
    return 0
