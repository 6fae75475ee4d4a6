"""``birs ros2-sim --lift-delay``: the simulator carries its robot to another storey when BIRS asks on ``/birs/lift``.

The simulator runs in this process and is stepped by hand (one control period per step); a peer
node on a random domain (loopback only) publishes the requests as BIRS's graph does, hostile ones
included, and reads ``/birs/truth_storey``.
"""

from __future__ import annotations

import datetime as dt
import json
import math
from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest

pytest.importorskip("rclpy", reason="the ros2 extra is not installed")

from std_msgs.msg import String

from birs_core.bim.rooms import resolve_space
from birs_core.robot.errors import RobotConfigError
from birs_core.robot.ros2_graph import LATCHED
from birs_core.robot.ros2_sim import Ros2Sim, Ros2SimConfig
from birs_core.robot.service import plan_goal, weigh_site
from birs_core.topology.export import storey_change_to_json
from birs_core.topology.weights import WeightsConfig
from tests.conftest import sample_building
from tests.robot.ros2_harness import Peer, in_domain, random_domain, until

pytestmark = pytest.mark.timeout(300)

DELAY = 1.0  # [s] of simulated time


def _request() -> dict[str, object]:
    """The storey change BIRS waits for on the way from CORRIDOR EST to COULOIR ETAGE (the status's ``lift``)."""
    building = sample_building()
    day = dt.date(2026, 12, 15)
    site = weigh_site(building, {}, WeightsConfig(), day)
    start, goal = resolve_space(building, "CORRIDOR EST"), resolve_space(building, "COULOIR ETAGE")
    (change,) = plan_goal(site, start, goal, day).best.storey_changes
    return dict(storey_change_to_json(change))


@pytest.fixture
def sim_and_peer() -> Iterator[tuple[Ros2Sim, Peer]]:
    with in_domain(random_domain()):
        sim = Ros2Sim(Ros2SimConfig(start_room="CORRIDOR EST", lift_delay=DELAY))
        peer = Peer("birs_test_lift_asker")
    try:
        yield sim, peer
    finally:
        peer.close()
        sim.close()


def _ask(sim: Ros2Sim, pub: Any, text: str) -> None:
    """Publish ``text`` on /birs/lift and step until the simulator has read it."""
    pub.publish(String(data=text))
    until(lambda: sim.asked == text, 20.0, f"ros2-sim read {text[:40]!r}")
    sim.step()


def test_the_simulator_carries_the_robot_to_the_lift_exit_after_its_delay_and_odometry_does_not_see_it(
    sim_and_peer: tuple[Ros2Sim, Peer],
) -> None:
    sim, peer = sim_and_peer
    request = _request()
    ground, upper = request["from_storey"], request["to_storey"]
    storeys = peer.listen(String, "/birs/truth_storey", LATCHED)
    assert storeys.wait_for(lambda m: True, 20.0).data == ground == sim.storey
    pub = peer.publisher(String, "/birs/lift", LATCHED)
    peer.wait_matched("/birs/lift")
    # hostile or impossible requests are ignored: no ride
    for bad in ("{not json", json.dumps({**request, "leave": [1.0, "x"]}), json.dumps([1, 2]),
                json.dumps({**request, "from_storey": upper}), json.dumps({**request, "to_storey": "nowhere"})):  # fmt: skip
        _ask(sim, pub, bad)
        for _ in range(round(2 * DELAY / sim.config.simulation.jackal.dt)):
            sim.step()
        assert sim.rides == 0 and sim.storey == ground
    odom_before = sim.robot.odom.pose.copy()
    yaw = float(sim.robot.truth[2])
    _ask(sim, pub, json.dumps(request))
    asked_at = sim.robot.time
    while sim.rides == 0:
        assert sim.robot.time - asked_at <= DELAY + 0.1, "no ride within the delay"
        sim.step()
    assert sim.robot.time - asked_at >= DELAY - 1e-9  # not before the people could ride
    assert sim.storey == upper and sim.robot.grid.storey == upper
    x, y, heading = sim.robot.truth
    leave = request["leave"]
    assert math.hypot(x - leave[0], y - leave[1]) < 1e-9 and heading == pytest.approx(yaw, abs=1e-9)  # type: ignore[index]
    assert np.allclose(sim.robot.odom.pose, odom_before, atol=1e-9)  # standing still through the ride
    assert storeys.wait_for(lambda m: m.data == upper, 20.0).data == upper
    # the same request again (BIRS republishing it) is not a second ride; "" withdraws it
    _ask(sim, pub, "")
    _ask(sim, pub, json.dumps(request))  # now from the wrong storey: ignored
    for _ in range(round(2 * DELAY / sim.config.simulation.jackal.dt)):
        sim.step()
    assert sim.rides == 1 and sim.storey == upper


def test_a_negative_lift_delay_is_refused() -> None:
    with pytest.raises(RobotConfigError, match="lift_delay"):
        Ros2SimConfig(lift_delay=-1.0)
