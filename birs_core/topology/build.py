"""Building → topological map: one node per space, two directed hyperarcs per door or passage.

A passage is a shared open edge or an opening no door fills (an archway); its hyperarcs carry
its kind (``passage_kind``), the opening's GlobalId and name, and its width.

The direction of a door decides its weight: crossing from A into B is a push when the leaf
swings into B and a pull when it swings into A (Karimi et al., §III); a door whose swing side is
unknown gets the neutral weight. Exterior doors (one side ``OUTSIDE``) and doors tied to spaces
the model does not have give no hyperarc: the map has no outside node. A passable vertical
connection gives one F-arc per space it opens into, from that space to all the others; its
centre is the landing on the tail's side (a lift's door there), where the robot waits.

Across floors only vertical connections lead: the shaft of a lift (``VerticalConnection.shaft``)
is no node, a door or passage joins only spaces whose floors lie at its threshold (within
``bim.doors.FLOOR_TOLERANCE``), and stairs become :class:`Barrier` records that only explain a
refusal ("only stairs join Keller and Erdgeschoss").
"""

from __future__ import annotations

from collections.abc import Mapping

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

__all__ = ["build_hypergraph", "pushes"]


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
        v.shaft: f"the shaft of the {v.kind} {v.name}" for v in building.verticals if v.shaft is not None
    }
    floors = {s.global_id: s.floor_z for s in building.spaces}
    nodes: list[SpaceNode] = []
    for space in building.spaces:
        if space.global_id in shafts:
            continue  # a lift shaft or stairwell: a way between storeys, no room
        infos = tuple(
            WallInfo(w.global_id, w.name, w.ifc_class, w.materials, w.is_glass)
            for w in (walls.get(gid) for gid in space.walls)
            if w is not None
        )
        st = known.get(space.global_id, SpaceStatus())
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
        landings = tuple((index[s], _landing(vertical, s, doors)) for s in served)
        for tail in served:
            heads = tuple(index[s] for s in served if s != tail)
            edges.append(
                HyperEdge(
                    HyperEdgeKind.VERTICAL,
                    vertical.global_id,
                    vertical.name or vertical.global_id,
                    (index[tail],),
                    heads,
                    _landing(vertical, tail, doors),
                    None,
                    landings,
                    vertical.kind,
                )
            )
    return make_hypergraph(nodes, edges, barriers, shafts)


def _at_threshold(door: Door, floor_z: float) -> bool:
    """Whether a space with its floor at ``floor_z`` [m] lies on the door's floor (True when unknown)."""
    return door.floor_z is None or abs(door.floor_z - floor_z) <= FLOOR_TOLERANCE


def _landing(vertical: VerticalConnection, space: str, doors: dict[str, Door]) -> Point2:
    """Where the robot meets ``vertical`` from ``space``: the shaft's door into it, else its centre [m]."""
    for gid in vertical.doors:
        door = doors.get(gid)
        if door is not None and space in door.connects:
            return door.center
    return vertical.center
