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

Then, with the robot standing still between trials (a Zenoh stop after each), each against a
baseline of the same run:

- TF as this independent client sees it on ``/tf``: the rate of ``map → odom`` (BIRS's AMCL, one
  per scan localised) and ``odom → base_link`` (ros2-sim, one per odometry message), and their
  age on arrival: arrival minus stamp, on the simulator's clock (its offset from the wall clock
  here from the fastest ``/clock`` delivery, taken as no latency; ``speed`` 1); ``map → odom`` is stamped ``transform_tolerance`` (0.1 s) after its
  scan, as Nav2's amcl does, so its age is counted from the scan. Baselines: the ``/scan`` rate
  and the ``/scan`` age, measured the same way;
- ``/goal_pose → first /cmd_vel``: a ``PoseStamped`` at a room's centre published here until the
  first moving command arrives here, against ``Zenoh goal → first /cmd_vel`` (a ``cmd/goal`` to
  the same rooms, interleaved);
- ``Zenoh goal → Nav2 goal accepted``: ``birs robot --drive nav2`` on a fresh ros2-sim, with the
  tests' Nav2 stand-in (``tests/robot/nav2_server.py``) in this process: a ``cmd/goal`` put until
  its ``NavigateThroughPoses`` goal is accepted (BIRS's planning, the hand-off, one DDS round
  trip), against the same Zenoh goal → first /cmd_vel baseline.

Goals: 20 Hz held; scan → cmd_vel p95 under 50 ms; TF at 20 Hz or more; /goal_pose → first
/cmd_vel and goal → Nav2 goal accepted p95 at most 100 ms. Each goal is printed met or OVER (a
rate under its goal: UNDER).

    PYTHONPATH=. python bench/ros2_loop.py [--seconds 40] [--pings 200] [--trials 20]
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
from geometry_msgs.msg import PoseStamped, TwistStamped
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
from rclpy.signals import SignalHandlerOptions
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import LaserScan
from std_msgs.msg import Header
from tf2_msgs.msg import TFMessage

from birs_core.bim.sample import default_sample_path
from birs_core.protocol import keys
from birs_core.protocol import messages as msg
from birs_core.robot import ros2_convert as conv

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the tests' Nav2 stand-in
from tests.robot.nav2_server import FakeNav2

TF_QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
TOLERANCE = 0.1  # BIRS stamps map -> odom this long after its scan (Ros2Config.transform_tolerance) [s]
ROOMS = ("CORRIDOR EST", "SALLE 103")  # the latency trials' goals, in turn, from CORRIDOR OUEST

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


def seconds(header: Header) -> float:
    return int(header.stamp.sec) + 1e-9 * int(header.stamp.nanosec)


class TimedNav2(FakeNav2):
    """The tests' Nav2 stand-in, noting when each goal is accepted (perf_counter) [s]."""

    def __init__(self) -> None:
        self.accepted: list[float] = []
        super().__init__()

    def _on_goal(self, request: object) -> object:
        response = super()._on_goal(request)
        self.accepted.append(time.perf_counter())
        return response


def rate(samples: list[tuple[float, float]]) -> float:
    """Messages a second over the span of ``samples`` (arrival first) [Hz]."""
    if len(samples) < 2:
        return float("nan")
    return (len(samples) - 1) / (samples[-1][0] - samples[0][0])


def ages(samples: list[tuple[float, float]], offset: float, lead: float = 0.0) -> np.ndarray:
    """Arrival minus stamp (less ``lead``) on the simulator's clock [ms]; ``offset`` = wall - sim [s]."""
    return np.array([1000.0 * (a - offset - (st - lead)) for a, st in samples])


def verdict(ok: bool, miss: str = "OVER") -> str:
    return "met" if ok else miss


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
        self.tf: dict[tuple[str, str], list[tuple[float, float]]] = {}  # (parent, child): arrival, stamp [s]
        self.clock: list[tuple[float, float]] = []  # /clock: arrival, sim time [s]
        self.scan_stamps: list[tuple[float, float]] = []  # /scan: arrival, stamp [s]
        self.node.create_subscription(LaserScan, "/scan", self._on_scan, qos_profile_sensor_data)
        self.node.create_subscription(TFMessage, "/tf", self._on_tf, TF_QOS)
        self.node.create_subscription(Clock, "/clock", self._on_clock, 10)
        self.goal_pose = self.node.create_publisher(PoseStamped, "/goal_pose", 10)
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
            self.scan_stamps.append((now, seconds(m.header)))

    def _on_tf(self, m: TFMessage) -> None:
        now = time.perf_counter()
        with self.lock:
            for t in m.transforms:
                self.tf.setdefault((str(t.header.frame_id), str(t.child_frame_id)), []).append((now, seconds(t.header)))

    def _on_clock(self, m: Clock) -> None:
        now = time.perf_counter()
        with self.lock:
            self.clock.append((now, m.clock.sec + 1e-9 * m.clock.nanosec))

    def first_moving(self, since: float, timeout: float = 10.0) -> float:
        """The arrival of the first moving command after ``since`` (perf_counter) [s]; NaN if none came."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            with self.lock:
                hits = [c[0] for c in self.cmds if c[0] > since and (c[2], c[3]) != (0.0, 0.0)]
            if hits:
                return min(hits)
            time.sleep(0.001)
        return float("nan")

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


def room_centres(session: zenoh.Session) -> dict[str, tuple[float, float]]:
    """The rooms' centres from the robot's ``birs/<id>/building`` reply [m]."""
    reply = next(iter(session.get(keys.building("bench"), timeout=30.0)))
    building = msg.decode(reply.ok.payload.to_bytes(), msg.BuildingReply)  # type: ignore[union-attr]
    return {str(r["display_name"]): (float(r["center"][0]), float(r["center"][1])) for r in building["rooms"]}


def put(session: zenoh.Session, command: str, payload: dict[str, object]) -> None:
    session.put(keys.cmd("bench", command), msg.encode(payload))


def wait_alive(session: zenoh.Session) -> None:
    alive = threading.Event()
    session.liveliness().declare_subscriber(
        keys.alive("bench"), lambda s: alive.set() if s.kind == zenoh.SampleKind.PUT else None, history=True
    )
    if not alive.wait(120.0):
        raise SystemExit("the robot process did not come up")


def goal_trials(watcher: Watcher, session: zenoh.Session, trials: int) -> tuple[list[float], list[float]]:
    """Zenoh goal and /goal_pose, interleaved, each until the first moving /cmd_vel [ms]; a stop after each."""
    centres = room_centres(session)
    zenoh_ms: list[float] = []
    pose_ms: list[float] = []
    deadline = time.monotonic() + 30.0
    while watcher.goal_pose.get_subscription_count() < 1 and time.monotonic() < deadline:
        time.sleep(0.05)
    for k in range(2 * trials):
        room = ROOMS[(k // 2) % 2]
        sent = time.perf_counter()
        if k % 2 == 0:
            put(session, "goal", {"v": msg.VERSION, "to": room, "id": f"t{k}"})
        else:
            watcher.goal_pose.publish(conv.pose_stamped_msg(0.0, (*centres[room], 0.0)))
        first = watcher.first_moving(sent)
        (zenoh_ms if k % 2 == 0 else pose_ms).append(1000.0 * (first - sent))
        put(session, "stop", {"v": msg.VERSION, "id": f"s{k}"})
        time.sleep(0.8)  # stopped, and the next /goal_pose beyond the 10 a second it takes
    return zenoh_ms, pose_ms


def nav2_trials(birs: list[str], sample: str, start: str, port: int, tmp: str, trials: int) -> list[float]:
    """``--drive nav2`` on a fresh ros2-sim: Zenoh goal until the stand-in accepts its goal [ms]."""
    env = ros_env(int(os.environ["ROS_DOMAIN_ID"]))
    sim = [*birs, "ros2-sim", sample, "--start", start]
    robot = [*birs, "robot", sample, "--drive", "nav2", "--start", start, "--listen", f"tcp/127.0.0.1:{port}",
             "--site", str(Path(tmp) / "site-nav2.json"), "--robot-id", "bench"]  # fmt: skip
    out: list[float] = []
    nav2 = TimedNav2()
    try:
        with process(sim, env), process(robot, env), zenoh.open(zenoh_client(port)) as session:
            wait_alive(session)
            time.sleep(3.0)
            for k in range(trials):
                before = len(nav2.accepted)
                sent = time.perf_counter()
                put(session, "goal", {"v": msg.VERSION, "to": ROOMS[k % 2], "id": f"n{k}"})
                deadline = time.monotonic() + 10.0
                while len(nav2.accepted) == before and time.monotonic() < deadline:
                    time.sleep(0.001)
                out.append(1000.0 * (nav2.accepted[before] - sent) if len(nav2.accepted) > before else float("nan"))
                time.sleep(0.2)
                put(session, "stop", {"v": msg.VERSION, "id": f"ns{k}"})  # cancelled at the stand-in
                time.sleep(1.0)
    finally:
        nav2.close()
    return out


def main(seconds: float, pings: int, port: int, trials: int) -> None:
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
                wait_alive(session)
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
                    tf = {k2: list(v) for k2, v in watcher.tf.items()}
                    clock = list(watcher.clock)
                    scan_stamps = list(watcher.scan_stamps)
                zenoh_ms, pose_ms = goal_trials(watcher, session, trials)
            finally:
                watcher.close()
        accepted_ms = nav2_trials(birs, sample, start, port + 1, tmp, trials)
    moving = [c for c in cmds if (c[2], c[3]) != (0.0, 0.0)]
    gaps = np.diff([c[0] for c in moving]) if len(moving) > 1 else np.zeros(0)
    in_run = gaps[gaps < 0.5]  # between missions the robot stands still: not a cycle
    rate_hz = 1.0 / float(np.mean(in_run)) if in_run.size else float("nan")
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
    print(f"loop rate while moving: {rate_hz:.1f} Hz (goal: 20 Hz held); goal: scan -> cmd_vel p95 < 50 ms")

    # wall - sim [s], from the fastest /clock delivery (taken as no latency): ages are latencies above it
    offset = float(np.min([a - c for a, c in clock])) if clock else float("nan")
    map_odom, odom_base = tf.get(("map", "odom"), []), tf.get(("odom", "base_link"), [])
    scan_rate = rate(scan_stamps)
    print(f"\nTF on /tf as an independent client sees it ({len(map_odom)} map->odom, {len(odom_base)} odom->base_link)")
    print("| measurement                       |   rate Hz | rate/base |")
    print("|-----------------------------------|-----------|-----------|")
    for name, hz in (("/scan (baseline)", scan_rate), ("TF map -> odom (BIRS)", rate(map_odom)),
                     ("TF odom -> base_link (ros2-sim)", rate(odom_base))):  # fmt: skip
        print(f"| {name:<33} | {hz:>9.1f} | {hz / scan_rate:>9.2f} |")
    age_rows = [
        ("/scan age (baseline)", ages(scan_stamps, offset), True),
        ("TF map -> odom age (since its scan)", ages(map_odom, offset, TOLERANCE), True),
        ("TF odom -> base_link age", ages(odom_base, offset), True),
    ]
    print(latency_table(age_rows, percentile(age_rows[0][1], 50)))
    goal_rows = [
        ("Zenoh goal -> first /cmd_vel (baseline)", np.array(zenoh_ms), True),
        ("/goal_pose -> first /cmd_vel", np.array(pose_ms), True),
        ("Zenoh goal -> Nav2 goal accepted (nav2)", np.array(accepted_ms), True),
    ]
    print("\n" + latency_table(goal_rows, percentile(zenoh_ms, 50)))
    for name, hz in (("TF map -> odom", rate(map_odom)), ("TF odom -> base_link", rate(odom_base))):
        print(f"goal {name} >= 20 Hz: {hz:.1f} Hz, {verdict(hz >= 20.0, 'UNDER')}")
    for name, samples in (("/goal_pose -> first /cmd_vel", pose_ms), ("goal -> Nav2 goal accepted", accepted_ms)):
        p95 = percentile(samples, 95)
        print(f"goal {name} p95 <= 100 ms: {p95:.1f} ms, {verdict(p95 <= 100.0)}")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=40.0)
    parser.add_argument("--pings", type=int, default=200)
    parser.add_argument("--port", type=int, default=17495)
    parser.add_argument("--trials", type=int, default=20, help="goals per latency row")
    a = parser.parse_args()
    main(a.seconds, a.pings, a.port, a.trials)
