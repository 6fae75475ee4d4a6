"""Building → topological map: one node per space, two directed hyperarcs per door or passage.

A passage is a shared open edge or an opening no door fills (an archway); its hyperarcs carry
its kind (``passage_kind``), the opening's GlobalId and name, and its width.

The direction of a door decides its weight: crossing from A into B is a push when the leaf
swings into B and a pull when it swings into A (Karimi et al., §III); a door whose swing side is
unknown gets the neutral weight. Exterior doors (one side ``OUTSIDE``) and doors tied to spaces
the model does not have give no hyperarc: the map has no outside node. A passable vertical
connection gives one F-arc per space it opens into, from that space to all the others; its
centre is the landing on the tail's side, where the robot waits and, after a ride, starts the
next leg: LANDING_STANDOFF in front of the shaft's door there, on the landing's side (the door's
centre lies within the robot's radius of the shaft, which the map occupies on every storey it
serves), else the vertical's centre.

Across floors only vertical connections lead: the shaft of a lift (``VerticalConnection.shaft``)
and the cabins of one modelled as a space per storey (``VerticalConnection.cabins``) are no node, a door or passage joins only spaces whose floors lie at its threshold (within
``bim.doors.FLOOR_TOLERANCE``), and stairs become :class:`Barrier` records that only explain a
refusal ("only stairs join Keller and Erdgeschoss").

A room the drivability check split into separate pieces of floor (``mapping.drivable``) arrives
as one space per piece that has an opening, the pieces after the first with ``piece_of`` set:
each is a node, with the room's site status and, as a shaft, no node at all.
"""

from __future__ import annotations

from collections.abc import Mapping

from shapely.geometry import Point
from shapely.geometry.base import BaseGeometry

from birs_core.bim.doors import FLOOR_TOLERANCE
from birs_core.bim.model import Building, Door, Point2, SpaceStatus, VerticalConnection
from birs_core.topology.hypergraph import (
    Barrier,
    HyperEdge,
    HyperEdgeKind,
    Hypergraph,
    SpaceNode,
    WallInfo,
    make_hypergraph,
)

__all__ = ["LANDING_STANDOFF", "build_hypergraph", "pushes"]

LANDING_STANDOFF = 0.5
"""How far in front of a lift door's wall face a robot waits for the lift and leaves it [m]: clear of
the wall for the Jackal's circumscribed radius (0.33 m), and far enough that its depth camera's stop
zone (0.4 m beyond the bumper) does not stop it short of the landing while it faces the door."""


def pushes(swings_into: str | None, tail: str, head: str) -> bool | None:
    """Whether crossing a door from ``tail`` into ``head`` pushes it (None: no push/pull side).

    >>> pushes("B", "A", "B"), pushes("B", "B", "A"), pushes(None, "A", "B"), pushes("C", "A", "B")
    (True, False, None, None)
    """
    if swings_into == head:
        return True
    if swings_into == tail:
        return False
    return None


def build_hypergraph(building: Building, status: Mapping[str, SpaceStatus] | None = None) -> Hypergraph:
    """The topological map of ``building``, with the site ``status`` of its spaces.

    ``status`` maps space GlobalIds to their last scan and hazard (``bim.site_status.
    effective_status``); it falls back to the IFC's own ``Building.site_status``, and a space
    missing from both has never been scanned and has no hazard.
    """
    known = dict(building.site_status) if status is None else dict(status)
    walls = {w.global_id: w for w in building.walls}
    storey_names = {s.global_id: s.name for s in building.storeys}
    shafts = {
        gid: f"the shaft of the {v.kind} {v.name}"
        for v in building.verticals
        for gid in (*((v.shaft,) if v.shaft is not None else ()), *v.cabins)
    }
    floors = {s.global_id: s.floor_z for s in building.spaces}
    nodes: list[SpaceNode] = []
    for space in building.spaces:
        ifc_id = space.piece_of or space.global_id  # a split room's pieces share its IFC record
        if ifc_id in shafts:
            continue  # a lift shaft or stairwell: a way between storeys, no room
        infos = tuple(
            WallInfo(w.global_id, w.name, w.ifc_class, w.materials, w.is_glass)
            for w in (walls.get(gid) for gid in space.walls)
            if w is not None
        )
        st = known.get(ifc_id, SpaceStatus())  # the site marks rooms as the IFC has them
        nodes.append(
            SpaceNode(
                global_id=space.global_id,
                name=space.name,
                long_name=space.long_name,
                display_name=space.display_name,
                storey=space.storey,
                center=space.center,
                area_m2=space.area_m2,
                walls=infos,
                has_glass=any(w.is_glass for w in infos),
                last_scan_date=st.last_scan_date,
                hazard=st.hazard,
                hazard_description=st.hazard_description,
                storey_name=storey_names.get(space.storey or "", ""),
            )
        )
    index = {node.global_id: i for i, node in enumerate(nodes)}
    edges: list[HyperEdge] = []
    for door in building.doors:
        sides = list(dict.fromkeys(s for s in door.connects if s in index and _at_threshold(door, floors[s])))
        for a in sides:
            for b in sides:
                if a == b:
                    continue
                edges.append(
                    HyperEdge(
                        HyperEdgeKind.DOOR,
                        door.global_id,
                        door.name or door.global_id,
                        (index[a],),
                        (index[b],),
                        door.center,
                        pushes(door.swings_into, a, b),
                        width=door.width,
                    )
                )
    for passage in building.passages:
        a, b = passage.spaces
        if a not in index or b not in index or a == b or abs(floors[a] - floors[b]) > FLOOR_TOLERANCE:
            continue
        for tail, head in ((a, b), (b, a)):
            name = passage.name or f"{nodes[index[tail]].display_name} – {nodes[index[head]].display_name}"
            edges.append(
                HyperEdge(
                    HyperEdgeKind.PASSAGE,
                    passage.global_id,
                    name,
                    (index[tail],),
                    (index[head],),
                    passage.center,
                    None,
                    passage_kind=str(passage.kind),
                    width=passage.width,
                )
            )
    doors = {d.global_id: d for d in building.doors}
    footprints = {s.global_id: s.footprint for s in building.spaces}
    barriers: list[Barrier] = []
    for vertical in building.verticals:
        served = list(dict.fromkeys(s for s in vertical.spaces if s in index))
        if len(served) < 2:
            continue
        if not vertical.passable:
            barriers.append(
                Barrier(
                    vertical.global_id,
                    vertical.name or vertical.global_id,
                    vertical.kind,
                    tuple(index[s] for s in served),
                )
            )
            continue
        landings = tuple((index[s], _landing(vertical, s, doors, footprints)) for s in served)
        for tail in served:
            heads = tuple(index[s] for s in served if s != tail)
            edges.append(
                HyperEdge(
                    HyperEdgeKind.VERTICAL,
                    vertical.global_id,
                    vertical.name or vertical.global_id,
                    (index[tail],),
                    heads,
                    _landing(vertical, tail, doors, footprints),
                    None,
                    landings,
                    vertical.kind,
                )
            )
    return make_hypergraph(nodes, edges, barriers, shafts)


def _at_threshold(door: Door, floor_z: float) -> bool:
    """Whether a space with its floor at ``floor_z`` [m] lies on the door's floor (True when unknown)."""
    return door.floor_z is None or abs(door.floor_z - floor_z) <= FLOOR_TOLERANCE


def _landing(
    vertical: VerticalConnection, space: str, doors: Mapping[str, Door], footprints: Mapping[str, BaseGeometry]
) -> Point2:
    """Where the robot meets ``vertical`` from ``space`` [m]: in front of the shaft's door into it, else its centre."""
    for gid in vertical.doors:
        door = doors.get(gid)
        if door is not None and space in door.connects:
            return _in_front(door, footprints.get(space))
    return vertical.center


def _in_front(door: Door, landing: BaseGeometry | None) -> Point2:
    """The point LANDING_STANDOFF beyond ``door``'s wall face on the side of ``landing``'s footprint [m].

    >>> from shapely.geometry import box
    >>> from birs_core.bim.model import DirectionSource
    >>> door = Door("d", "D", None, (1.0, 0.0), 0.9, 0.2, (0.0, 1.0), (1.0, 0.0), (), None, "", DirectionSource.UNKNOWN)
    >>> _in_front(door, box(-3.0, -1.0, 0.9, 1.0)), _in_front(door, None)
    ((0.4, 0.0), (1.0, 0.0))
    """
    if landing is None or landing.is_empty:
        return door.center
    reach = max(door.depth, 0.0) / 2 + LANDING_STANDOFF
    (x, y), (nx, ny) = door.center, door.normal
    sides = [(x + s * nx * reach, y + s * ny * reach) for s in (1.0, -1.0)]
    return min(sides, key=lambda p: float(landing.distance(Point(p))))
