"""``birs_interfaces/action/GoToRoom``: a ROS node asks BIRS for a room, as the dashboard does over Zenoh.

:class:`GoToRoomServer` serves the action on ``/birs/go_to_room`` (under ``--ros-namespace``)
wherever BIRS has a ROS 2 graph (``robot/ros2_graph.py``: ``--drive ros2``, ``nav2``, or ``sim
--ros2-graph``). Each goal becomes a :meth:`MissionService.goal` under the id
``ros2:/birs/go_to_room#n`` (``requested_by`` ``ros2 /birs/go_to_room``), so it is planned and
driven exactly as a Zenoh ``cmd/goal``: the same ``ack``, status, path, ``/birs/path`` and mission
record, and a later goal from anywhere replaces it. What became of it is read from the service's
publications (``robot/goto_room.py``) and sent back as feedback (leg of the whole mission, room,
route left [m], at :data:`FEEDBACK_RATE`) and a result: ``arrived`` (SUCCEEDED); ``failed``,
``stopped`` (by anyone else, or replaced) and ``refused`` (ABORTED); a cancel is a stop
(``cmd/stop``), ``stopped`` (CANCELED). A refusal (a room unknown or ambiguous, a ``plan_id``
unknown or stale, a mission the drive cannot start) carries the reason in the result's
``message``, never a traceback; a goal is accepted first so that it can say so (a rejected goal has
no result). Goals beyond :data:`MAX_RATE` in one second, or beyond :data:`MAX_ACTIVE` under
way at once, are rejected (logged): a flood costs a check each, not a plan.

The server has a node of its own (``<node_name>_goto``) spun by a multi-threaded executor: its
execute callback blocks until its mission ends, which on the graph's single-threaded executor
would hold up ``/goal_pose``; an ``async`` callback would not block, but rclpy polls a pending
coroutine at every turn of its executor, a core spent for nothing during a mission.
"""

from __future__ import annotations

import itertools
import logging
import threading
import time
from collections import deque
from collections.abc import Callable, Mapping
from typing import Any

from birs_interfaces.action import GoToRoom
from rclpy.action.server import ActionServer, CancelResponse, GoalResponse, ServerGoalHandle
from rclpy.callback_groups import ReentrantCallbackGroup

from birs_core.errors import BirsError
from birs_core.protocol import messages as msg
from birs_core.robot.config import Ros2Config
from birs_core.robot.errors import CommandError
from birs_core.robot.goto_room import ARRIVED, FAILED, REFUSED, STOPPED, GoalWatch
from birs_core.robot.ros2_session import RosSession
from birs_core.robot.service import MissionService

__all__ = ["ACTION_NAME", "FEEDBACK_RATE", "MAX_ACTIVE", "MAX_RATE", "GoToRoomServer"]

LOG = logging.getLogger("birs.ros2")

Handle = ServerGoalHandle[Any, Any, Any]  # GoToRoom's goal, result and feedback: rclpy's types are untyped

ACTION_NAME = "/birs/go_to_room"
FEEDBACK_RATE = 5.0  # feedback messages a second while a goal is under way [Hz]
MAX_RATE = 10  # goals accepted in any one second at most
MAX_ACTIVE = 3  # goals under way at once at most (a new goal replaces the one before within a cycle)


class GoToRoomServer:
    """The ``GoToRoom`` action server of ``service``; see the module docstring. A Sink of the service's
    publications through :meth:`publish` (the graph forwards them)."""

    def __init__(
        self, service: MissionService, config: Ros2Config, *, wall: Callable[[], float] = time.monotonic
    ) -> None:
        self._service = service
        self._wall = wall
        self._lock = threading.Lock()
        self._watches: dict[str, GoalWatch] = {}  # the goals under way, by command id
        self._count = itertools.count(1)
        self._accepted: deque[float] = deque()  # when the goals of the last second were accepted (wall clock) [s]
        self._closed = False
        self.rejected = 0  # goals rejected over MAX_RATE or MAX_ACTIVE
        self.name = config.topic(ACTION_NAME)
        self._session = RosSession(
            f"{config.node_name}_goto", config.namespace.strip("/"), config.ros_args, threads=MAX_ACTIVE + 2
        )
        self._server = ActionServer(
            self._session.node,
            GoToRoom,
            self.name,
            execute_callback=self._execute,
            goal_callback=self._on_goal,
            cancel_callback=self._on_cancel,
            callback_group=ReentrantCallbackGroup(),
        )

    # -- the service's publications (the loop's thread) -------------------------------------------

    def publish(self, name: str, message: Mapping[str, object]) -> None:
        """Pass one publication of the service to every goal under way."""
        with self._lock:
            watches = list(self._watches.values())
        for watch in watches:
            watch.see(name, message)

    # -- the action (the server node's executor threads) ------------------------------------------

    def _on_goal(self, request: Any) -> GoalResponse:
        now = self._wall()
        with self._lock:
            while self._accepted and now - self._accepted[0] >= 1.0:
                self._accepted.popleft()
            busy = len(self._watches) >= MAX_ACTIVE
            fast = len(self._accepted) >= MAX_RATE
            if self._closed or busy or fast:
                self.rejected += 1
                if self.rejected <= 3 or self.rejected % 100 == 0:
                    LOG.warning("%s: goal rejected (%d so far): %s", self.name, self.rejected,
                                "shutting down" if self._closed else f"{MAX_ACTIVE} goals under way" if busy
                                else f"more than {MAX_RATE:g} goals a second")  # fmt: skip
                return GoalResponse.REJECT
            self._accepted.append(now)
        return GoalResponse.ACCEPT

    def _on_cancel(self, handle: Handle) -> CancelResponse:
        return CancelResponse.ACCEPT

    def _execute(self, handle: Handle) -> Any:
        """Send the goal to the service and follow it to its end; never raises."""
        command_id = f"ros2:{self.name}#{next(self._count)}"
        watch = GoalWatch(command_id)
        with self._lock:
            self._watches[command_id] = watch
        try:
            self._send(handle.request, watch)
            self._follow(handle, watch)
        except Exception as exc:  # a bug must not leave the client without a result
            LOG.exception("%s: goal %s", self.name, command_id)
            watch.end(FAILED, f"GoToRoom: {type(exc).__name__}: {exc}")
        finally:
            with self._lock:
                self._watches.pop(command_id, None)
        return self._finish(handle, watch)

    def _send(self, request: Any, watch: GoalWatch) -> None:
        """The goal to the service as a ``cmd/goal``; a refusal at the door is its error event, and ends ``watch``."""
        command: msg.GoalCommand = {
            "v": msg.VERSION, "to": str(request.room), "id": watch.command_id, "requested_by": f"ros2 {self.name}",
        }  # fmt: skip
        if request.plan_id:
            command["plan_id"] = str(request.plan_id)
        try:
            self._service.goal(command)  # the room's name resolved here: unknown or ambiguous, said
        except CommandError as exc:
            self._service.event(
                "error", str(exc), command_id=watch.command_id, command="goal", field=exc.field
            )
            watch.end(REFUSED, str(exc))
        except BirsError as exc:
            self._service.event("error", str(exc), command_id=watch.command_id, command="goal")
            watch.end(REFUSED, str(exc))

    def _follow(self, handle: Handle, watch: GoalWatch) -> None:
        """Feedback until the goal ends; a cancel asks the service to stop, once."""
        asked = False
        sent = None
        while not watch.wait(1.0 / FEEDBACK_RATE):
            if self._closed:
                watch.end(STOPPED, "the robot shut down during the mission")
                return
            if handle.is_cancel_requested and not asked:
                asked = watch.cancelled = True
                self._service.stop({"v": msg.VERSION, "id": f"{watch.command_id}:cancel"})
            if watch.started:
                feedback = watch.feedback()
                if feedback != sent:
                    sent = feedback
                    handle.publish_feedback(GoToRoom.Feedback(
                        leg=min(feedback.leg, 65535), legs=min(feedback.legs, 65535),
                        current_room=feedback.current_room, distance_left=feedback.distance_left,
                    ))  # fmt: skip
        if handle.is_cancel_requested:
            watch.cancelled = True

    def _finish(self, handle: Handle, watch: GoalWatch) -> Any:
        """The goal's terminal state and result."""
        outcome = watch.outcome or FAILED
        result = GoToRoom.Result(outcome=outcome, message=watch.message[:1000], rooms=list(watch.rooms))
        try:
            if outcome == ARRIVED:
                handle.succeed()
            elif outcome == STOPPED and watch.cancelled and handle.is_cancel_requested:
                handle.canceled()
            else:
                handle.abort()
        except Exception as exc:  # the goal handle was destroyed under us (shutdown)
            LOG.warning("%s: goal %s ended %s, not reported: %s", self.name, watch.command_id, outcome, exc)
        LOG.info("%s: goal %s %s: %s", self.name, watch.command_id, outcome, result.message)
        return result

    def close(self) -> None:
        """End the goals under way (stopped), destroy the server and its node; safe to call twice."""
        with self._lock:
            if self._closed:
                return
            self._closed = True
            watches = list(self._watches.values())
        for watch in watches:
            watch.end(STOPPED, "the robot shut down during the mission")
        deadline = self._wall() + 2.0
        while self._watches and self._wall() < deadline:  # their results go out before the node goes
            time.sleep(0.02)
        self._server.destroy()
        self._session.close()
