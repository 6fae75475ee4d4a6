"""Benchmark: Zenoh latencies through a real ``birs robot`` process, beside bare Zenoh in the same run.

Measured from a client session on loopback TCP:

- baseline ``bare get``: a query to a bare Zenoh queryable in another Python process that answers
  a fixed payload at once (the floor of any query round trip);
- baseline ``bare put/put``: a put to a bare subscriber in that process that puts it straight back;
- ``plan query``: ``birs/<id>/plan`` CORRIDOR OUEST → CORRIDOR EST, decoded (the robot resolves
  the rooms, runs the SBT with three alternatives and encodes ``birs plan --json``);
- ``goal → motion``: from ``session.put(cmd/goal)`` to the first ``birs/<id>/pose`` whose true
  pose differs from the robot's at rest (the command's trip, the planning, the cycle the command
  wakes, the first A* leg, the first motion step and the cycle that reads it). Between trials the
  robot is stopped and left to stand still; goals alternate between rooms. The robot runs in real
  time (``--speed 1``) with 20 ms control periods: the goal is < 10 ms p95 (issue 24).

    python bench/zenoh_latency.py [--trials 30] [--port 17490]
"""

from __future__ import annotations

import argparse
import importlib.metadata
import os
import sys
import tempfile
import threading
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import zenoh
from _latency import latency_table, percentile, process, zenoh_client

from birs_core.bim.sample import default_sample_path
from birs_core.protocol import keys
from birs_core.protocol import messages as msg

GOAL_MS = 10.0
"""Issue 24's goal: goal -> first moving pose under this at p95 [ms]."""

ECHO = """
import sys, threading, zenoh
conf = zenoh.Config()
conf.insert_json5("mode", '"peer"')
conf.insert_json5("listen/endpoints", '["tcp/127.0.0.1:%d"]')
conf.insert_json5("scouting/multicast/enabled", "false")
conf.insert_json5("scouting/gossip/enabled", "false")
with zenoh.open(conf) as s:
    s.declare_queryable("bench/echo", lambda q: q.reply(q.key_expr, b'{"v":1}'))
    pub = s.declare_publisher("bench/pong")
    s.declare_subscriber("bench/ping", lambda smp: pub.put(smp.payload))
    token = s.liveliness().declare_token("bench/echo/alive")
    threading.Event().wait()
"""


def wait_alive(session: zenoh.Session, key: str, timeout: float) -> None:
    """Block until a liveliness token matching ``key`` exists."""
    seen = threading.Event()
    with session.liveliness().declare_subscriber(key, lambda s: seen.set(), history=True):
        if not seen.wait(timeout):
            raise SystemExit(f"{key} did not appear within {timeout} s")


def timed(fn: Callable[[], None], trials: int) -> np.ndarray:
    """``trials`` wall-clock durations of ``fn`` [ms], after one warm-up call."""
    fn()
    out = np.empty(trials)
    for i in range(trials):
        t0 = time.perf_counter()
        fn()
        out[i] = (time.perf_counter() - t0) * 1e3
    return out


def goal_to_motion(session: zenoh.Session, robot_id: str, trials: int) -> np.ndarray:
    """Delays [ms] from a goal put to the first pose showing motion."""
    moved = threading.Event()
    state: dict[str, object] = {"rest": None, "t0": 0.0, "t1": 0.0}

    def on_pose(sample: zenoh.Sample) -> None:
        pose = msg.decode(sample.payload.to_bytes(), msg.Pose)
        truth = (pose["truth"]["x"], pose["truth"]["y"], pose["truth"]["yaw"])
        rest = state["rest"]
        if rest is None:
            state["last"] = truth
        elif not moved.is_set() and truth != rest:
            state["t1"] = time.perf_counter()
            moved.set()
        state["last"] = truth

    rooms = ["BUREAU 101", "SALLE 103", "LABORATOIRE 102", "BUREAU 104"]
    out = np.empty(trials)
    with session.declare_subscriber(keys.pose(robot_id), on_pose):
        for i in range(trials + 1):
            session.put(keys.cmd(robot_id, "stop"), msg.encode({"v": 1}))
            time.sleep(1.0)  # braking from at most 2 m/s at 4 m/s² takes 0.5 s
            state["rest"] = state.get("last")
            moved.clear()
            t0 = time.perf_counter()
            session.put(
                keys.cmd(robot_id, "goal"), msg.encode({"v": 1, "id": f"b{i}", "to": rooms[i % len(rooms)]})
            )
            if not moved.wait(5.0):
                raise SystemExit(f"no motion within 5 s of goal {i}")
            if i:  # the first goal is a warm-up
                out[i - 1] = (float(state["t1"]) - t0) * 1e3  # type: ignore[arg-type]
            time.sleep(0.3)
        session.put(keys.cmd(robot_id, "stop"), msg.encode({"v": 1}))
    return out


def main(trials: int, port: int) -> None:
    robot_id = "bench"
    echo_port = port + 1
    with tempfile.TemporaryDirectory() as tmp:
        site = Path(tmp) / "site.json"
        robot_args = [
            sys.executable,
            "-m",
            "birs_core",
            "robot",
            str(default_sample_path()),
            "--robot-id",
            robot_id,
        ]
        robot_args += [
            "--listen",
            f"tcp/127.0.0.1:{port}",
            "--site",
            str(site),
            "--speed",
            "1",
            "--start",
            "CORRIDOR CENTRAL",
        ]
        with (
            process([sys.executable, "-c", ECHO % echo_port]),
            process(robot_args),
            zenoh.open(zenoh_client(port, echo_port)) as session,
        ):
            wait_alive(session, "bench/echo/alive", 30.0)
            wait_alive(session, keys.alive(robot_id), 90.0)

            def bare_get() -> None:
                replies = list(session.get("bench/echo", timeout=5.0))
                assert replies and replies[0].ok is not None

            pong = threading.Event()
            sub = session.declare_subscriber("bench/pong", lambda s: pong.set())

            def bare_put() -> None:
                pong.clear()
                session.put("bench/ping", b'{"v":1}')
                assert pong.wait(5.0)

            plan_payload = msg.encode({"v": 1, "from": "CORRIDOR OUEST", "to": "CORRIDOR EST"})

            def plan_query() -> None:
                replies = list(session.get(keys.plan(robot_id), payload=plan_payload, timeout=10.0))
                assert replies and replies[0].ok is not None
                msg.decode(replies[0].ok.payload.to_bytes(), msg.PlanReply)

            get_ms = timed(bare_get, trials * 4)
            put_ms = timed(bare_put, trials * 4)
            plan_ms = timed(plan_query, trials * 2)
            motion_ms = goal_to_motion(session, robot_id, trials)
            sub.undeclare()  # type: ignore[no-untyped-call]
    baseline = percentile(get_ms, 50)
    version = importlib.metadata.version("eclipse-zenoh")
    print(
        f"eclipse-zenoh {version}, loopback TCP, {os.cpu_count()} cores; baseline: bare get p50 = {baseline:.2f} ms\n"
    )
    rows = [
        ("bare get (baseline)", get_ms, True),
        ("bare put → put back", put_ms, True),
        ("plan query", plan_ms, True),
        ("goal → first moving pose", motion_ms, True),
    ]
    print(latency_table(rows, baseline))
    p95 = percentile(motion_ms, 95)
    print(f"\ngoal → motion p95 {p95:.1f} ms: {'within' if p95 < GOAL_MS else 'OVER'} the {GOAL_MS:g} ms goal")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--trials", type=int, default=30)
    parser.add_argument("--port", type=int, default=17490)
    ns = parser.parse_args()
    main(ns.trials, ns.port)
