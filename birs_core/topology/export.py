"""The map and the plans as networkx graphs and JSON documents, for users and the command line.

JSON documents are plain dicts typed by ``TypedDict`` schemas (``json.dumps`` them): those that
travel to the dashboard are the protocol's (``protocol.documents``, re-exported here), the whole
map's are below; ``birs plan --json`` prints a :class:`PlanJson`.
"""

from __future__ import annotations

from dataclasses import fields
from typing import TYPE_CHECKING, TypedDict

from birs_core.protocol.documents import (
    HyperEdgeJson,
    NodeJson,
    PathJson,
    PlanJson,
    StoreyChangeJson,
    WallJson,
    WarningJson,
)
from birs_core.topology.hypergraph import HyperEdge, Hypergraph
from birs_core.topology.planner import Plan, SemanticPath, StoreyChange
from birs_core.topology.weights import Weights

if TYPE_CHECKING:
    import networkx as nx

__all__ = [
    "HyperEdgeJson",
    "HypergraphJson",
    "NodeJson",
    "PathJson",
    "PlanJson",
    "StoreyChangeJson",
    "WallJson",
    "WarningJson",
    "hypergraph_to_json",
    "path_to_json",
    "plan_to_json",
    "storey_change_to_json",
    "to_networkx",
]


class ArcJson(TypedDict):
    """A hyperarc of the map, tails and heads as node GlobalIds."""

    kind: str
    global_id: str | None
    name: str
    tails: list[str]
    heads: list[str]
    center: list[float]
    push: bool | None
    passage_kind: str  # passages: "edge" or "opening"; "" for doors and verticals
    width: float | None  # doors and passages: the clear width [m]


class HypergraphJson(TypedDict):
    """The whole map."""

    nodes: list[NodeJson]
    hyperedges: list[ArcJson]


def _edge_json(edge: HyperEdge) -> HyperEdgeJson:
    return {
        "kind": str(edge.kind),
        "global_id": edge.global_id,
        "name": edge.name,
        "center": [float(edge.center[0]), float(edge.center[1])],
        "push": edge.push,
    }


def path_to_json(path: SemanticPath) -> PathJson:
    """The JSON document of one path; ``storey_changes`` only when it changes storey."""
    document: PathJson = {
        "rooms": [r.display_name for r in path.rooms],
        "room_ids": [r.global_id for r in path.rooms],
        "hyperedges": [_edge_json(e) for e in path.hyperedges],
        "waypoints": [[float(x), float(y)] for x, y in path.waypoints],
        "total_weight": path.total_weight,
        "breakdown": path.breakdown.as_dict(),
        "warning": {
            "active": path.warning.active,
            "message": path.warning.message,
            "rooms": list(path.warning.rooms),
        },
    }
    if path.storey_changes:
        document["storey_changes"] = [storey_change_to_json(c) for c in path.storey_changes]
    return document


def storey_change_to_json(change: StoreyChange) -> StoreyChangeJson:
    """The JSON document of one storey change of a path."""
    return {
        "step": change.step,
        "vertical_id": change.vertical_id,
        "vertical_name": change.vertical_name,
        "kind": change.kind,
        "from_storey": change.from_storey,
        "to_storey": change.to_storey,
        "from_storey_name": change.from_storey_name,
        "to_storey_name": change.to_storey_name,
        "enter": [float(change.enter[0]), float(change.enter[1])],
        "leave": [float(change.leave[0]), float(change.leave[1])],
        "message": change.message,
    }


def plan_to_json(plan: Plan) -> PlanJson:
    """The JSON document ``birs plan --json`` prints: path 1, and paths 2..k as ``alternatives``."""
    best = path_to_json(plan.best)
    return {**best, "alternatives": [path_to_json(p) for p in plan.alternatives]}


def hypergraph_to_json(graph: Hypergraph) -> HypergraphJson:
    """The JSON document of the map."""
    ids = [v.global_id for v in graph.nodes]
    return {
        "nodes": [
            {
                "global_id": v.global_id,
                "name": v.name,
                "long_name": v.long_name,
                "display_name": v.display_name,
                "storey": v.storey,
                "center": [float(v.center[0]), float(v.center[1])],
                "area_m2": float(v.area_m2),
                "walls": [
                    {
                        "global_id": w.global_id,
                        "name": w.name,
                        "ifc_class": w.ifc_class,
                        "materials": list(w.materials),
                        "is_glass": w.is_glass,
                    }
                    for w in v.walls
                ],
                "has_glass": v.has_glass,
                "last_scan_date": None if v.last_scan_date is None else v.last_scan_date.isoformat(),
                "hazard": v.hazard,
                "hazard_description": v.hazard_description,
            }
            for v in graph.nodes
        ],
        "hyperedges": [
            {
                "kind": str(e.kind),
                "global_id": e.global_id,
                "name": e.name,
                "tails": [ids[t] for t in e.tails],
                "heads": [ids[h] for h in e.heads],
                "center": [float(e.center[0]), float(e.center[1])],
                "push": e.push,
                "passage_kind": e.passage_kind,
                "width": None if e.width is None else round(float(e.width), 4),
            }
            for e in graph.edges
        ],
    }


def to_networkx(graph: Hypergraph, weights: Weights | None = None) -> nx.MultiDiGraph:
    """The map as a networkx multigraph keyed by node GlobalId.

    A hyperarc with one tail becomes one edge per head; a hyperarc with several tails becomes an
    extra node ``("hyperarc", e)`` with an edge from each tail and one to each head. Nodes carry
    the :class:`SpaceNode` fields, edges the :class:`HyperEdge` fields and ``arc`` (its index).
    With ``weights``, node attribute ``weight`` is W_V and edge attribute ``weight`` is
    W_E + W_V(head), so that a networkx shortest path length plus W_V(start) is the path's W.

    networkx is imported here, not with the module: it costs 0.3 s, and the JSON documents that
    ``birs plan --json`` and the robot print need none of it.
    """
    import networkx as nx

    out = nx.MultiDiGraph()
    for i, v in enumerate(graph.nodes):
        attrs: dict[str, object] = {f.name: getattr(v, f.name) for f in fields(v)}
        if weights is not None:
            attrs["weight"] = float(weights.node[i])
        out.add_node(v.global_id, **attrs)
    for e, edge in enumerate(graph.edges):
        attrs = {
            "kind": str(edge.kind),
            "global_id": edge.global_id,
            "name": edge.name,
            "center": edge.center,
            "push": edge.push,
            "passage_kind": edge.passage_kind,
            "width": edge.width,
            "arc": e,
        }
        heads = [graph.nodes[h].global_id for h in edge.heads]
        if len(edge.tails) == 1:
            tail = graph.nodes[edge.tails[0]].global_id
            for h, head in zip(edge.heads, heads, strict=True):
                w = {} if weights is None else {"weight": float(weights.edge[e] + weights.node[h])}
                out.add_edge(tail, head, **attrs, **w)
            continue
        hub = ("hyperarc", e)
        out.add_node(hub, kind="hyperarc", **({} if weights is None else {"weight": 0.0}))
        for t in edge.tails:
            out.add_edge(
                graph.nodes[t].global_id, hub, **attrs, **({} if weights is None else {"weight": 0.0})
            )
        for h, head in zip(edge.heads, heads, strict=True):
            w = {} if weights is None else {"weight": float(weights.edge[e] + weights.node[h])}
            out.add_edge(hub, head, **attrs, **w)
    return out
