"""A mission's storey legs alone (robot/lift_ride.py): begun, waited between, boarded, cancelled."""

from __future__ import annotations

import datetime as dt

from birs_core.bim.rooms import resolve_space
from birs_core.robot.lift import leg_numbering, storey_legs
from birs_core.robot.lift_ride import LiftRide
from birs_core.topology.site_plan import plan_goal, weigh_site
from birs_core.topology.weights import WeightsConfig
from tests.conftest import sample_building

DAY = dt.date(2026, 12, 15)


def _upstairs() -> LiftRide:
    building = sample_building()
    site = weigh_site(building, {}, WeightsConfig(), DAY)
    path = plan_goal(site, resolve_space(building, "CORRIDOR EST"), resolve_space(building, "COULOIR ETAGE"), DAY).best
    ride = LiftRide()
    first, before, after = ride.begin(path)
    legs = storey_legs(path)
    assert len(legs) == 2 and first == legs[0] and (before, after) == leg_numbering(legs, 0)
    return ride


def test_a_ride_waits_at_the_end_of_the_first_leg_then_boards_the_second() -> None:
    ride = _upstairs()
    assert ride.legs_left and ride.wait is None
    change = ride.wait_at(12.0, 0.5, 0.2)
    assert ride.wait is not None and ride.wait.change == change and ride.wait.since == 12.0
    leg = ride.next_leg()
    assert leg.arrive_by == change and not ride.legs_left
    assert ride.arrive() == 1 and ride.wait is None
    before, after = ride.numbering()
    assert before >= 1 and after == 0  # the leg boarded is the mission's last


def test_a_cancel_ends_the_wait_and_drops_the_legs_left() -> None:
    ride = _upstairs()
    assert ride.cancel() is None  # not waiting: nothing to end
    assert ride.legs_left
    ride.wait_at(3.0, 0.0, 0.0)
    assert ride.cancel() is not None
    assert ride.wait is None and not ride.legs_left
