"""Stopping a real robot in a doorway (its pose then in no room), for the robot's and the dashboard's tests."""

from __future__ import annotations

import math
import time
from typing import Any

import zenoh

from tests.robot.harness import Inbox, building_reply, put

DECELERATION = 4.0  # the simulated Jackal's braking [m/s²]
MAX_ASIDE = 0.4  # how far beside the door's centre a route may cross it, within the 0.9 m doorway [m]


def door_centre(session: zenoh.Session, robot_id: str, name: str) -> tuple[float, float]:
    """The centre of door ``name`` as the robot's building reply gives it [m]."""
    door = next(d for d in building_reply(session, robot_id)["doors"] if d["name"] == name)
    return float(door["center"][0]), float(door["center"][1])


def stop_once_at(
    session: zenoh.Session,
    robot_id: str,
    poses: Inbox,
    events: Inbox,
    centre: tuple[float, float],
    to: str,
    tag: str,
    early: float,
) -> dict[str, Any]:
    """Send a goal to ``to`` and stop it ``early`` times the braking distance before ``centre``; the
    pose once at rest."""
    e0, p0 = len(events), len(poses)
    put(session, robot_id, "goal", {"v": 1, "id": f"{tag}g", "to": to})
    events.wait_for(lambda e: e["id"] == f"{tag}g" and e["kind"] == "ack", 30.0, e0)
    cx, cy = centre

    deadline = time.monotonic() + 120.0
    k = p0 + 1
    while True:  # each pose against the one before it
        seen = poses.messages
        hit = False
        for j in range(k, len(seen)):
            a, b = seen[j - 1], seen[j]
            step = b["t"] - a["t"]
            if step <= 0:
                continue
            dx, dy = b["truth"]["x"] - a["truth"]["x"], b["truth"]["y"] - a["truth"]["y"]
            moved = math.hypot(dx, dy)
            v = moved / step
            reach = early * (v * v / (2 * DECELERATION) + v * step)  # braking, and the command's latency
            ex, ey = cx - b["truth"]["x"], cy - b["truth"]["y"]
            if moved < 1e-6:
                ahead, aside = math.hypot(ex, ey), 0.0
            else:  # the centre ahead along the motion, and beside it: the route may cross off-centre
                ahead, aside = (ex * dx + ey * dy) / moved, abs(ex * dy - ey * dx) / moved
            if aside <= MAX_ASIDE and -MAX_ASIDE <= ahead <= max(reach, 0.5 * v * step, 0.02):
                hit = True
                break
        if hit:
            break
        k = max(len(seen), k)
        assert time.monotonic() < deadline, f"the robot never neared the door at {centre}"
        poses.wait_for(lambda p: True, 10.0, k)
    put(session, robot_id, "stop", {"v": 1, "id": f"{tag}s"})
    events.wait_for(lambda e: e["id"] == f"{tag}g" and e["kind"] == "stopped", 30.0, e0)
    p1 = len(poses)
    return poses.wait_for(lambda p: True, 10.0, p1 + 10)


def stop_in_doorway(
    session: zenoh.Session,
    robot_id: str,
    poses: Inbox,
    events: Inbox,
    door: str,
    sides: tuple[str, str],
    tag: str,
) -> list[dict[str, Any]]:
    """Drive through ``door`` (between the rooms ``sides``, the robot in the second) until it rests in
    the doorway (its pose in no room): the stop is timed earlier after an overshoot and later after
    stopping short, a bisection over at most eight tries. The poses at rest, one per try."""
    centre = door_centre(session, robot_id, door)
    rests: list[dict[str, Any]] = []
    low, high, early = 0.0, 3.0, 1.0
    inside = sides[1]
    for i in range(8):
        to = sides[0] if inside == sides[1] else sides[1]
        rest = stop_once_at(session, robot_id, poses, events, centre, to, f"{tag}{i}", early)
        rests.append(rest)
        if rest["room"] is None:
            break
        if rest["room"] == to:  # overshot: stop earlier
            low = early
        else:  # stopped short: stop later
            high = early
        early = (low + high) / 2
        inside = rest["room"]
    return rests
