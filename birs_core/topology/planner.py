"""The semantic path planner: the path best for the site, in room names a supervisor reads.

Karimi et al., §IV and Fig. 4: from the SBT (``topology.sbt``, Gallo et al. 1993) rooted at the
start, the optimal path to the destination as

- the semantic path: the ordered spaces and the hyperedges (doors, passages, ramps) between them;
- the x–y path: space centres and hyperedge centres interleaved, in order, as waypoints [m];
- the total weight W and its breakdown per term (w_m, w_a, w_s, w_h, w_d), which sums to W;
- a warning when the optimal path still crosses a hazard or is heavier than the weights file's
  ``warning.max_path_weight``, naming the rooms that cause it;

and up to k - 1 alternatives with distinct room sequences (``topology.kpaths``, Yen 1971), so
the supervisor sees "path 1" and "path 2" side by side. Names are resolved to GlobalIds before
(``bim.rooms.resolve_space``); the planner speaks GlobalIds only.

Across storeys the path goes through passable vertical connections only (lifts, ramps: the map
has no other hyperarc between floors), and each path lists its :class:`StoreyChange` steps, so
that a mission stops at the lift door and asks the supervisor. When the destination is cut off
and only stairs lead there, the refusal says so.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from birs_core.bim.model import Point2
from birs_core.topology.errors import NoPathError, TopologyError, UnknownNodeError
from birs_core.topology.hypergraph import HyperEdge, HyperEdgeKind, Hypergraph, SpaceNode
from birs_core.topology.kpaths import k_best_hyperpaths
from birs_core.topology.sbt import HyperPath, additive_weight, hyperpath, shortest_sum_b_tree
from birs_core.topology.weights import TERMS, Weights

__all__ = ["Breakdown", "PathWarning", "Plan", "PlannerConfig", "SemanticPath", "StoreyChange", "plan"]

IntArray = npt.NDArray[np.int64]


@dataclass(frozen=True, slots=True)
class PlannerConfig:
    """What the planner returns besides the optimal path."""

    alternatives: int = 3  # k: the number of paths returned, the optimal one first (>= 1)
    heaviest_rooms: int = 3  # rooms a weight-threshold warning names, heaviest first (>= 1)
    listed_names: int = 12  # names of a cut-off part an unreachable error lists (>= 1)

    def __post_init__(self) -> None:
        for name in ("alternatives", "heaviest_rooms", "listed_names"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise TopologyError(f"PlannerConfig.{name} must be an integer >= 1, got {value!r}")


@dataclass(frozen=True, slots=True)
class Breakdown:
    """W split into its terms, each summed over the path; they add up to the total weight."""

    w_m: float  # walls' material
    w_a: float  # floor area
    w_s: float  # scan age
    w_h: float  # hazard
    w_d: float  # doors, passages, verticals

    def as_dict(self) -> dict[str, float]:
        """The terms by name, in the paper's order."""
        return {name: float(getattr(self, name)) for name in TERMS}


@dataclass(frozen=True, slots=True)
class PathWarning:
    """What the supervisor must know before sending the robot; ``active`` False means nothing."""

    active: bool
    message: str
    rooms: tuple[str, ...]  # display names of the rooms that cause it


@dataclass(frozen=True, slots=True)
class StoreyChange:
    """Where a path changes storey: ``hyperedges[step]`` of its path, a lift or a ramp."""

    step: int  # index into SemanticPath.hyperedges; rooms[step] → rooms[step + 1]
    vertical_id: str  # GlobalId of the lift or ramp
    vertical_name: str
    kind: str  # lift | ramp
    from_storey: str | None  # storey GlobalIds
    to_storey: str | None
    from_storey_name: str
    to_storey_name: str
    enter: Point2  # where the robot stops to get on: in front of the lift door on the storey it leaves [m]
    leave: Point2  # where it gets off on the storey it reaches: in front of the lift door there [m]

    @property
    def message(self) -> str:
        """What the supervisor is asked: ``take the robot to Erdgeschoss by lift A``."""
        name = self.vertical_name
        via = (
            name if re.search(rf"\b{re.escape(self.kind)}\b", name, re.IGNORECASE) else f"{self.kind} {name}"
        )
        verb = "take the robot" if self.kind == "lift" else "the robot drives"
        return f"{verb} to {self.to_storey_name or self.to_storey} by {via}"


@dataclass(frozen=True, slots=True)
class SemanticPath:
    """One path: ``hyperedges[i]`` leads from ``rooms[i]``'s side into ``rooms[i + 1]``."""

    rooms: tuple[SpaceNode, ...]
    hyperedges: tuple[HyperEdge, ...]
    waypoints: tuple[Point2, ...]  # room, hyperedge, room, ... centres, 2·len(rooms) - 1 of them [m]
    total_weight: float  # W
    breakdown: Breakdown
    warning: PathWarning
    hyperpath: HyperPath  # the same path as node and hyperarc indices
    storey_changes: tuple[StoreyChange, ...] = ()  # the lifts and ramps taken, in order


@dataclass(frozen=True, slots=True)
class Plan:
    """The optimal path first, then the alternatives, lightest first, all with distinct rooms."""

    paths: tuple[SemanticPath, ...]

    @property
    def best(self) -> SemanticPath:
        """Path 1, the optimal one."""
        return self.paths[0]

    @property
    def alternatives(self) -> tuple[SemanticPath, ...]:
        """Paths 2..k."""
        return self.paths[1:]


def _node(graph: Hypergraph, global_id: str, role: str) -> int:
    try:
        return graph.index[global_id]
    except KeyError:
        shaft = graph.shafts.get(global_id)
        if shaft is not None:
            raise UnknownNodeError(
                f"the {role} {global_id!r} is {shaft}, not a room the robot can drive to; "
                "name a room beside it"
            ) from None
        raise UnknownNodeError(f"the {role} {global_id!r} is no space of the map") from None


def _unreached_part(graph: Hypergraph, reached: npt.NDArray[np.bool_], goal: int) -> IntArray:
    """The nodes the start does not reach that hang together with ``goal`` (arcs taken both ways)."""
    m = graph.n_edges
    arc_of_tail = np.repeat(np.arange(m), graph.tail_count)
    arc_of_head = np.repeat(np.arange(m), np.diff(graph.head_ptr))
    first_head = graph.head_idx[graph.head_ptr[:-1]] if m else np.zeros(0, dtype=np.int64)
    first_tail = graph.tail_idx[graph.tail_ptr[:-1]] if m else np.zeros(0, dtype=np.int64)
    a = np.concatenate([graph.tail_idx, first_tail[arc_of_head]])
    b = np.concatenate([first_head[arc_of_tail], graph.head_idx])
    inside = ~reached[a] & ~reached[b]
    n = graph.n_nodes
    # imported here: scipy.sparse costs 0.2 s to import, and only a refusal needs it
    from scipy.sparse import coo_array
    from scipy.sparse.csgraph import connected_components

    adjacency = coo_array((np.ones(int(inside.sum())), (a[inside], b[inside])), shape=(n, n))
    _, component = connected_components(adjacency, directed=False)
    return np.flatnonzero((component == component[goal]) & ~reached)


def _storey_label(node: SpaceNode) -> str:
    return node.storey_name or node.storey or "no storey"


def _barrier_reason(
    graph: Hypergraph, reached: npt.NDArray[np.bool_], part: IntArray, other_storey: bool
) -> str | None:
    """``only stairs join A and B; ...`` when impassable connections are all that lead from the
    start's side towards the goal, else None.

    A barrier from the reached part into the goal's part is named first; else, when the goal is
    on another storey, one from the reached part to any space it does not reach.
    """
    beyond = np.zeros(graph.n_nodes, dtype=np.bool_)
    beyond[part] = True
    for target in (beyond, ~reached) if other_storey else (beyond,):
        for barrier in graph.barriers:
            here = [i for i in barrier.nodes if reached[i]]
            there = [i for i in barrier.nodes if target[i]]
            if not here or not there:
                continue
            low, high = sorted((here[0], there[0]), key=barrier.nodes.index)
            storeys = f"{_storey_label(graph.nodes[low])} and {_storey_label(graph.nodes[high])}"
            if barrier.kind == "stairs":
                return f"only stairs join {storeys}; a wheeled robot cannot take them"
            return f"only the {barrier.kind} {barrier.name} joins {storeys}; a wheeled robot cannot take it"
    return None


def _no_path(
    graph: Hypergraph, reached: npt.NDArray[np.bool_], start: int, goal: int, listed: int
) -> NoPathError:
    part = _unreached_part(graph, reached, goal)
    names = tuple(graph.nodes[int(i)].display_name for i in part)
    shown = ", ".join(names[:listed]) + (f" and {len(names) - listed} more" if len(names) > listed else "")
    s, g = graph.nodes[start], graph.nodes[goal]
    reason = _barrier_reason(graph, reached, part, s.storey != g.storey)
    if reason is None and s.storey != g.storey:
        reason = (
            f"no lift or ramp joins {_storey_label(s)} to the part of {_storey_label(g)} "
            f"where {g.display_name} lies"
        )
    cut_off = (
        f"{g.display_name} lies in a part of the building that {s.display_name} does not reach "
        f"({len(names)} room{'' if len(names) == 1 else 's'}: {shown})"
    )
    return NoPathError(
        f"no path from {s.display_name} to {g.display_name}: "
        + (f"{reason}; {cut_off}" if reason else cut_off),
        s.global_id,
        g.global_id,
        names,
    )


def _storey_changes(
    rooms: tuple[SpaceNode, ...], edges: tuple[HyperEdge, ...], path: HyperPath
) -> tuple[StoreyChange, ...]:
    changes = []
    for step, edge in enumerate(edges):
        if edge.kind is not HyperEdgeKind.VERTICAL:
            continue
        here, there = rooms[step], rooms[step + 1]
        changes.append(
            StoreyChange(
                step=step,
                vertical_id=edge.global_id or "",
                vertical_name=edge.name,
                kind=edge.vertical_kind or "lift",
                from_storey=here.storey,
                to_storey=there.storey,
                from_storey_name=_storey_label(here),
                to_storey_name=_storey_label(there),
                enter=edge.landing(path.nodes[step]),
                leave=edge.landing(path.nodes[step + 1]),
            )
        )
    return tuple(changes)


def _warning(
    rooms: tuple[SpaceNode, ...], room_weights: list[float], total: float, weights: Weights, listed: int
) -> PathWarning:
    threshold = weights.config.warning_max_path_weight
    hazards = [r for r in rooms if r.hazard]
    messages: list[str] = []
    if hazards:
        described = [
            f"{r.display_name} ({r.hazard_description})" if r.hazard_description else r.display_name
            for r in hazards
        ]
        messages.append(
            f"the route crosses {len(hazards)} room{'' if len(hazards) == 1 else 's'} with construction "
            f"activity (hazard): {', '.join(described)}"
        )
    if total > threshold:
        messages.append(f"the route costs {total:g}, more than the warning limit {threshold:g}")
    if not messages:
        return PathWarning(active=False, message="", rooms=())
    if hazards:
        names = tuple(dict.fromkeys(r.display_name for r in hazards))
    else:
        order = sorted(range(len(rooms)), key=lambda i: -room_weights[i])[:listed]
        names = tuple(dict.fromkeys(rooms[i].display_name for i in order))
        messages[-1] += f"; heaviest rooms: {', '.join(names)}"
    return PathWarning(active=True, message="; ".join(messages), rooms=names)


def _describe(graph: Hypergraph, weights: Weights, path: HyperPath, listed: int) -> SemanticPath:
    rooms = tuple(graph.nodes[i] for i in path.nodes)
    edges = tuple(graph.edges[e] for e in path.arcs)
    waypoints: list[Point2] = [rooms[0].center]
    for edge, room in zip(edges, rooms[1:], strict=True):
        waypoints += [edge.center, room.center]
    arcs = np.asarray(path.arcs, dtype=np.int64)
    if np.all(graph.tail_count[arcs] == 1):  # a plain path: sum the rows it visits
        terms = np.append(weights.node_terms[list(path.nodes)].sum(axis=0), weights.edge[arcs].sum())
    else:  # B-arcs count their tails' sub-hyperpaths: the additive function, term by term
        node_values = np.hstack([weights.node_terms, np.zeros((graph.n_nodes, 1))])
        arc_values = np.zeros((graph.n_edges, len(TERMS)))
        arc_values[:, -1] = weights.edge
        terms = additive_weight(graph, path, node_values, arc_values)
    breakdown = Breakdown(*(float(t) for t in terms))
    total = float(terms.sum())
    room_weights = [float(weights.node[i]) for i in path.nodes]
    return SemanticPath(
        rooms=rooms,
        hyperedges=edges,
        waypoints=tuple(waypoints),
        total_weight=total,
        breakdown=breakdown,
        warning=_warning(rooms, room_weights, total, weights, listed),
        hyperpath=path,
        storey_changes=_storey_changes(rooms, edges, path),
    )


def plan(
    graph: Hypergraph,
    weights: Weights,
    start: str,
    goal: str,
    config: PlannerConfig | None = None,
) -> Plan:
    """The optimal path from space ``start`` to space ``goal`` (GlobalIds), and its alternatives.

    The SBT grows from the start and stops once the goal is settled (its hyperpath is then final);
    when the goal is never reached it has labelled everything the start reaches.

    Raises :class:`UnknownNodeError` for a GlobalId the map lacks and :class:`NoPathError`,
    naming the cut-off part, when the goal cannot be reached.
    """
    config = config or PlannerConfig()
    s, g = _node(graph, start, "start"), _node(graph, goal, "destination")
    tree = shortest_sum_b_tree(graph, weights.node, weights.edge, s, goal=g)
    if not tree.reached(g):
        raise _no_path(graph, np.isfinite(tree.label), s, g, config.listed_names)
    best = hyperpath(graph, tree, g)
    paths = [best]
    if config.alternatives > 1:
        paths = k_best_hyperpaths(graph, weights.node, weights.edge, best, config.alternatives)
    return Plan(paths=tuple(_describe(graph, weights, p, config.heaviest_rooms) for p in paths))
