"""Benchmark: the control loop with the ROS 2 drive, beside a bare rclpy round trip in the same run.

Three processes on one random ROS domain, discovering on loopback only: ``birs ros2-sim`` (the
simulated Jackal on ROS 2, real time), ``birs robot --drive ros2 --cmd-vel-stamped`` (BIRS's
loop: AMCL, the executor, the controller) and this one, a plain rclpy node that watches ``/scan``
and ``/cmd_vel``. A ``TwistStamped`` carries the stamp of the newest scan it was computed from,
so each scan is paired with the first command computed from it. Measured while the robot drives
the sample mission back and forth (Zenoh goals, CORRIDOR OUEST ↔ CORRIDOR EST):

- ``loop rate``: ``/cmd_vel`` messages per second while moving (one per control cycle);
- ``scan → cmd_vel``: arrival here of a command minus arrival here of the scan it was computed
  from (BIRS's work plus one DDS hop);
- baseline ``bare rclpy round trip``: a ``std_msgs/Header`` to an echo node in another process
  and back (two DDS hops, no work).

Goals: 20 Hz held; scan → cmd_vel p95 under 50 ms.

    python bench/ros2_loop.py [--seconds 40] [--pings 200]
"""

from __future__ import annotations

import argparse
import os
import random
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np
import rclpy
import zenoh
from _latency import latency_table, percentile, process, zenoh_client
from geometry_msgs.msg import TwistStamped
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data
from rclpy.signals import SignalHandlerOptions
from sensor_msgs.msg import LaserScan
from std_msgs.msg import Header

from birs_core.bim.sample import default_sample_path
from birs_core.protocol import keys
from birs_core.protocol import messages as msg

ECHO = """
import rclpy
from rclpy.node import Node
from std_msgs.msg import Header
rclpy.init()
node = Node("bench_echo")
pub = node.create_publisher(Header, "/bench/pong", 10)
node.create_subscription(Header, "/bench/ping", pub.publish, 10)
rclpy.spin(node)
"""


def ros_env(domain: int) -> dict[str, str]:
    return {
        **os.environ,
        "ROS_DOMAIN_ID": str(domain),
        "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST",
        "ROS_LOCALHOST_ONLY": "1",
    }


def stamp_key(header: Header) -> tuple[int, int]:
    return (int(header.stamp.sec), int(header.stamp.nanosec))


class Watcher:
    """The bench's own node: scan and command arrival times, and the ping-pong baseline."""

    def __init__(self) -> None:
        self.context = Context()
        rclpy.init(context=self.context, signal_handler_options=SignalHandlerOptions.NO)
        self.node = Node("bench_watcher", context=self.context)
        self.lock = threading.Lock()
        self.scans: dict[tuple[int, int], float] = {}
        self.cmds: list[tuple[float, tuple[int, int], float, float]] = []  # arrival, stamp, v, w
        self.pongs: dict[tuple[int, int], float] = {}
        self.node.create_subscription(LaserScan, "/scan", self._on_scan, qos_profile_sensor_data)
        self.node.create_subscription(TwistStamped, "/cmd_vel", self._on_cmd, 10)
        self.node.create_subscription(Header, "/bench/pong", self._on_pong, 10)
        self.ping = self.node.create_publisher(Header, "/bench/ping", 10)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self._stop = threading.Event()
        self.thread = threading.Thread(target=self._spin, daemon=True)
        self.thread.start()

    def _spin(self) -> None:
        while not self._stop.is_set():
            self.executor.spin_once(timeout_sec=0.05)

    def _on_scan(self, m: LaserScan) -> None:
        now = time.perf_counter()
        with self.lock:
            self.scans.setdefault(stamp_key(m.header), now)

    def _on_cmd(self, m: TwistStamped) -> None:
        now = time.perf_counter()
        with self.lock:
            self.cmds.append((now, stamp_key(m.header), m.twist.linear.x, m.twist.angular.z))

    def _on_pong(self, m: Header) -> None:
        now = time.perf_counter()
        with self.lock:
            self.pongs[stamp_key(m)] = now

    def round_trips(self, count: int) -> list[float]:
        """``count`` ping-pongs, one at a time [ms]."""
        deadline = time.monotonic() + 30.0
        while self.ping.get_subscription_count() < 1 and time.monotonic() < deadline:
            time.sleep(0.05)
        out = []
        for k in range(count + 5):
            h = Header(frame_id="ping")
            h.stamp.sec, h.stamp.nanosec = 1, k
            sent = time.perf_counter()
            self.ping.publish(h)
            until = time.monotonic() + 2.0
            while time.monotonic() < until:
                with self.lock:
                    got = self.pongs.get((1, k))
                if got is not None:
                    if k >= 5:  # warm-up
                        out.append(1000.0 * (got - sent))
                    break
                time.sleep(0.0002)
            time.sleep(0.01)
        return out

    def close(self) -> None:
        self._stop.set()
        self.thread.join(5.0)
        self.executor.shutdown()
        self.node.destroy_node()
        self.context.try_shutdown()


def main(seconds: float, pings: int, port: int) -> None:
    domain = random.SystemRandom().randint(1, 100)
    env = ros_env(domain)
    os.environ.update({k: env[k] for k in ("ROS_DOMAIN_ID", "ROS_AUTOMATIC_DISCOVERY_RANGE", "ROS_LOCALHOST_ONLY")})
    sample = str(default_sample_path())
    start = "CORRIDOR OUEST"
    birs = [sys.executable, "-m", "birs_core"]
    with tempfile.TemporaryDirectory() as tmp:
        sim = [*birs, "ros2-sim", sample, "--start", start, "--cmd-vel-stamped"]
        robot = [*birs, "robot", sample, "--drive", "ros2", "--cmd-vel-stamped", "--start", start,
                 "--listen", f"tcp/127.0.0.1:{port}", "--site", str(Path(tmp) / "site.json"), "--robot-id", "bench"]  # fmt: skip
        with (
            process([sys.executable, "-c", ECHO], env),
            process(sim, env),
            process(robot, env),
            zenoh.open(zenoh_client(port)) as session,
        ):
            watcher = Watcher()
            try:
                rtt = watcher.round_trips(pings)
                alive = threading.Event()
                session.liveliness().declare_subscriber(
                    keys.alive("bench"), lambda s: alive.set() if s.kind == zenoh.SampleKind.PUT else None, history=True
                )
                if not alive.wait(120.0):
                    raise SystemExit("the robot process did not come up")
                states: list[str] = []
                session.declare_subscriber(keys.status("bench"), lambda s: states.append(msg.decode(s.payload.to_bytes(), msg.Status)["state"]))
                time.sleep(2.0)
                t0 = time.monotonic()
                goals = ["CORRIDOR EST", "CORRIDOR OUEST"]
                k = 0
                while time.monotonic() - t0 < seconds:
                    states.clear()
                    session.put(keys.cmd("bench", "goal"), msg.encode({"v": msg.VERSION, "to": goals[k % 2], "id": f"b{k}"}))
                    k += 1
                    while time.monotonic() - t0 < seconds and not any(s in ("arrived", "failed") for s in states):
                        time.sleep(0.1)
                    time.sleep(0.5)
                with watcher.lock:
                    cmds = list(watcher.cmds)
                    scans = dict(watcher.scans)
            finally:
                watcher.close()
    moving = [c for c in cmds if (c[2], c[3]) != (0.0, 0.0)]
    gaps = np.diff([c[0] for c in moving]) if len(moving) > 1 else np.zeros(0)
    in_run = gaps[gaps < 0.5]  # between missions the robot stands still: not a cycle
    rate = 1.0 / float(np.mean(in_run)) if in_run.size else float("nan")
    first: dict[tuple[int, int], float] = {}
    for arrival, stamp, _, _ in cmds:
        first.setdefault(stamp, arrival)
    delays = np.array([1000.0 * (first[s] - scans[s]) for s in first if s in scans])
    rtt_a = np.array(rtt)
    base = percentile(rtt_a, 50)
    print(f"ROS 2 domain {domain}, loopback; {len(moving)} moving commands, {len(delays)} scans paired, {rtt_a.size} pings")
    rows = [
        ("bare rclpy round trip (baseline)", rtt_a, True),
        ("scan -> cmd_vel", delays, True),
        ("control period while moving", 1000.0 * in_run, False),
    ]
    print(latency_table(rows, base))
    print(f"loop rate while moving: {rate:.1f} Hz (goal: 20 Hz held); goal: scan -> cmd_vel p95 < 50 ms")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=40.0)
    parser.add_argument("--pings", type=int, default=200)
    parser.add_argument("--port", type=int, default=17495)
    a = parser.parse_args()
    main(a.seconds, a.pings, a.port)
