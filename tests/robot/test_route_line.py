"""Routes drawn on the floor of their rooms (robot/route_line.py): never across a neighbour or outside."""

from __future__ import annotations

import datetime as dt
import itertools
from pathlib import Path

import pytest
import shapely
from shapely.geometry import LineString, Point, Polygon

from birs_core.bim.model import Building
from birs_core.mapping.drivable import cached_drivable_building
from birs_core.protocol import messages as msg
from birs_core.robot.planning import GoalPlanner
from birs_core.robot.route_line import inside_route
from birs_core.robot.transit import DOOR_REACH
from birs_core.topology.site_plan import weigh_site
from birs_core.topology.weights import WeightsConfig
from tests.conftest import sample_building, sample_path, shared_building, shared_model

DAY = dt.date(2026, 12, 15)
L_ROOM = Polygon([(0, 0), (10, 0), (10, 2), (2, 2), (2, 10), (0, 10)])  # an L-shaped corridor


def test_a_line_that_would_cut_the_corner_of_an_l_shaped_room_turns_round_it() -> None:
    door, centre = (1.0, 10.2), (9.0, 1.0)  # a door in the north wall, the room's far end
    assert not L_ROOM.buffer(DOOR_REACH).covers(LineString([door, centre]))  # straight: across the outside
    points = inside_route(door, centre, L_ROOM)
    assert points[-1] == centre and len(points) >= 2
    drawn = LineString([door, *points])
    allowed = shapely.union_all([L_ROOM, Point(door).buffer(DOOR_REACH + 0.05)])
    assert allowed.covers(drawn)
    assert drawn.length < 1.2 * (abs(door[1] - 1.0) + abs(centre[0] - 1.0))  # round the corner, not far off


def test_a_line_inside_a_convex_room_stays_straight() -> None:
    assert inside_route((0.5, 0.5), (9.0, 1.5), Polygon([(0, 0), (10, 0), (10, 2), (0, 2)])) == [(9.0, 1.5)]
    assert inside_route((0.5, 0.5), (9.0, 1.5), None) == [(9.0, 1.5)]


def _drawn_inside(building: Building, reply: msg.PlanReply) -> list[str]:
    """The paths of ``reply`` whose drawn lines leave the floor of their rooms (and their doors)."""
    spaces = {s.global_id: s for s in building.spaces}
    bad = []
    for path in [reply, *reply["alternatives"]]:
        floor = shapely.union_all([spaces[g].footprint.buffer(DOOR_REACH + 0.06) for g in path["room_ids"]])
        points = [p for line in path["lines"] for p in line["points"]]
        outside = [ln for ln in path["lines"] if len(ln["points"]) > 1 and not floor.covers(LineString(ln["points"]))]
        bad += [" → ".join(path["rooms"])] * len(outside)
        assert points, path["rooms"]
    return bad


def _planner(building: Building) -> GoalPlanner:
    site = weigh_site(building, {}, WeightsConfig(), DAY)
    return GoalPlanner(lambda: site, lambda: DAY, {s.global_id: s.footprint for s in building.spaces})


def test_every_route_of_the_sample_building_is_drawn_on_its_rooms_floor() -> None:
    building = cached_drivable_building(sample_path(), sample_building()).building
    planner = _planner(building)
    rooms = [s for s in building.spaces if s.storey == building.spaces[0].storey]
    for a, b in itertools.combinations(rooms[:8], 2):
        reply = planner.reply(a, b, alternatives=3)
        msg.check(reply, msg.PlanReply)
        assert _drawn_inside(building, reply) == []


@pytest.mark.parametrize("name", ["AC20-Institute-Var-2.ifc", "Office_A_20110811.ifc"])
def test_routes_and_alternatives_of_a_real_building_stay_inside_it(name: str) -> None:
    """Issue 25 item 11: a dashed alternative ran outside the floor outline."""
    building = cached_drivable_building(shared_model(name), shared_building(name)).building
    planner = _planner(building)
    storey = max({s.storey for s in building.spaces}, key=lambda g: sum(s.storey == g for s in building.spaces))
    rooms = [s for s in building.spaces if s.storey == storey]
    pairs = [(rooms[i], rooms[-1 - i]) for i in range(min(6, len(rooms) // 2))]
    checked = 0
    for a, b in pairs:
        try:
            reply = planner.reply(a, b, alternatives=3)
        except Exception:
            continue
        checked += 1
        assert _drawn_inside(building, reply) == []
    assert checked >= 2


def _u_corridor(path: Path) -> Path:
    """Office A and meeting room C at the tips of a U-shaped corridor::

        y=16 +------+            +------+
             |  A   |            |  C   |
        y=12 +-D1---+            +---D2-+
             | U |                 | U |      the U: x 0..2 and x 10..12 up to y = 12,
        y=3  |   +-----------------+   |      joined by its base, x 0..12 by y 0..3
             |            U            |
        y=0  +-------------------------+
            x=0  2                 10  12

    The corridor's centre lies in its wide base, so the straight lines from it to the doors at
    the tips, and between the doors, cross the empty middle of the U.
    """
    from tests.mapping.synthetic_ifc import PlanModel, rectangle

    m, t = PlanModel("U corridor"), 0.2
    m.wall("U south", (-t, -t, 12 + t, 0))
    m.wall("U west", (-t, 0, 0, 12))
    m.wall("U east", (12, 0, 12 + t, 12))
    m.wall("U inner south", (2, 3, 10, 3 + t))
    m.wall("U inner west", (2, 3 + t, 2 + t, 12))
    m.wall("U inner east", (10 - t, 3 + t, 10, 12))
    walls = {}
    for name, x0 in (("A", -1.0), ("C", 9.0)):
        walls[name] = m.wall(f"{name} south", (x0 - t, 12, x0 + 4 + t, 12 + t))
        m.wall(f"{name} west", (x0 - t, 12 + t, x0, 16))
        m.wall(f"{name} east", (x0 + 4, 12 + t, x0 + 4 + t, 16))
        m.wall(f"{name} north", (x0 - t, 16, x0 + 4 + t, 16 + t))
        m.space(name, rectangle(x0, 12 + t, x0 + 4, 16))
    m.space("U", [(0, 0), (12, 0), (12, 12), (10 - t, 12), (10 - t, 3 + t), (2 + t, 3 + t), (2 + t, 12), (0, 12)])
    m.door(walls["A"], "D1", (1.0, 12 + t / 2), 0.9, t, along_x=True)
    m.door(walls["C"], "D2", (11.0, 12 + t / 2), 0.9, t, along_x=True)
    return m.write(path)


def test_a_route_through_a_u_shaped_corridor_is_drawn_round_its_corners(tmp_path: Path) -> None:
    """Issue 25 item 11: joined straight, the route's waypoints leave the corridor (here across the
    empty middle of a U); drawn on the floor, it turns inside the corridor."""
    from birs_core.bim.load import load_building

    model = _u_corridor(tmp_path / "u.ifc")
    building = cached_drivable_building(model, load_building(model)).building
    names = {s.display_name: s for s in building.spaces}
    reply = _planner(building).reply(names["A"], names["C"], alternatives=1)
    assert reply["rooms"] == ["A", "U", "C"]
    spaces = {s.global_id: s for s in building.spaces}
    floor = shapely.union_all([spaces[g].footprint.buffer(DOOR_REACH + 0.06) for g in reply["room_ids"]])
    assert not floor.covers(LineString(reply["waypoints"]))  # straight: outside the corridor
    assert _drawn_inside(building, reply) == []


class _Paths:
    """A sink keeping the path messages."""

    def __init__(self) -> None:
        self.paths: list[dict[str, object]] = []

    def publish(self, name: str, message: object) -> None:
        if name == "path":
            self.paths.append(dict(message))  # type: ignore[call-overload]


def test_a_missions_path_message_draws_its_plan_as_the_plan_reply_does_and_makes_it_once(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The best path's rooms driven door to door are those its start found: not found again, nor
    the alternatives' drawing made again when the path goes out again (a replan, a storey)."""
    from birs_core.robot import route_line
    from birs_core.robot.config import RobotConfig
    from birs_core.robot.service import MissionService

    service = MissionService(RobotConfig(start_room="CORRIDOR OUEST", site=tmp_path / "s.site.json"))
    sink = _Paths()
    service.attach(sink)
    try:
        spaces = {s.display_name: s for s in service.building.spaces}
        reply = service._planner.reply(spaces["CORRIDOR OUEST"], spaces["SALLE 103"])
        found: list[int] = []
        real = route_line.crossed_rooms
        monkeypatch.setattr(route_line, "crossed_rooms", lambda *a: found.append(1) or real(*a))
        service.goal({"v": msg.VERSION, "to": "SALLE 103", "id": "p1"})
        for _ in range(5):
            service.cycle()
        service._path_due = True  # as a replan asks
        for _ in range(3):
            service.cycle()
    finally:
        service.close()
    assert len(sink.paths) == 2
    first, again = (p["plan"] for p in sink.paths)
    assert first is again
    drawn = [first, *first["alternatives"]]  # type: ignore[index]
    assert [p["lines"] for p in drawn] == [p["lines"] for p in [reply, *reply["alternatives"]]]
    assert len(found) == len(drawn) - 1  # the alternatives' only
