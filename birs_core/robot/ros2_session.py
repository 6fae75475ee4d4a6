"""One ROS 2 node with its own rclpy context and executor thread, opened and closed as a whole.

``ROS_DOMAIN_ID``, ``RMW_IMPLEMENTATION`` and ``ROS_AUTOMATIC_DISCOVERY_RANGE`` (or the older
``ROS_LOCALHOST_ONLY``) are read by rcl from the environment, as for any ROS 2 process, so
rmw_zenoh works where it is installed. rclpy's own signal handlers are not installed: the
``birs`` process keeps SIGINT and SIGTERM for its clean shutdown. Callbacks run on the executor's
thread, never on the caller's. ``ros_args`` are what follows ``--ros-args`` on a ROS 2 node's
command line (``-r from:=to``, ``-p use_sim_time:=true``, ``--params-file F``): with
``use_sim_time`` the node's clock follows ``/clock``, as every node's in a simulation should.
"""

from __future__ import annotations

import logging
import threading
from collections.abc import Sequence

import rclpy
from rclpy.context import Context
from rclpy.executors import Executor, ExternalShutdownException, MultiThreadedExecutor, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

from birs_core.robot.errors import RobotConfigError

__all__ = ["RosSession"]

LOG = logging.getLogger("birs.ros2")


class RosSession:
    """A node called ``name`` in ``namespace`` on its own context, spun on a background thread.

    :class:`~birs_core.robot.errors.RobotConfigError` in one line for what rcl refuses: a bad
    domain id, RMW, name or ``--ros-args``. ``threads`` > 1 spins a multi-threaded executor, for
    callbacks that block (an action's execute callback waits for its mission).
    """

    def __init__(self, name: str, namespace: str = "", ros_args: Sequence[str] = (), *, threads: int = 1) -> None:
        self.context = Context()
        # what follows --ros-args on a ROS 2 node's command line: remaps, parameters (use_sim_time)
        args = ["birs", "--ros-args", *ros_args] if ros_args else None
        try:
            rclpy.init(args=args, context=self.context, signal_handler_options=SignalHandlerOptions.NO)
            self.node = Node(name, namespace=namespace or "", context=self.context)
        except Exception as exc:  # rcl raises its own types for a bad domain id, RMW, name
            self.context.try_shutdown()
            raise RobotConfigError(f"ROS 2: cannot start node {name!r}: {exc}") from exc
        self._executor: Executor = (
            SingleThreadedExecutor(context=self.context)
            if threads <= 1
            else MultiThreadedExecutor(num_threads=threads, context=self.context)
        )
        self._executor.add_node(self.node)
        self._closed = False
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._spin, name=f"ros2-{name}", daemon=True)
        self._thread.start()

    def _spin(self) -> None:
        while not self._stop.is_set() and self.context.ok():
            try:
                self._executor.spin_once(timeout_sec=0.05)
            except (ExternalShutdownException, rclpy.executors.ShutdownException):
                return
            except Exception:  # one bad callback must not silence the node
                LOG.exception("ROS 2 callback failed")

    def close(self) -> None:
        """Stop the executor, destroy the node and shut the context down; safe to call twice."""
        if self._closed:
            return
        self._closed = True
        self._stop.set()
        self._thread.join(timeout=5.0)
        self._executor.shutdown(timeout_sec=1.0)
        self.node.destroy_node()
        self.context.try_shutdown()
