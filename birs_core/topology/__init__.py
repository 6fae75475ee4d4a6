"""The semantic topological map: a directed hypergraph of spaces, its weights and the SBT planner.

``build_hypergraph(building, status)`` makes the map, ``compute_weights(graph, config, now)``
weighs it (``load_weights`` reads a weights file) and ``plan(graph, weights, start, goal)``
returns the optimal path and its alternatives.
"""

from birs_core.topology.build import build_hypergraph
from birs_core.topology.errors import (
    HypergraphError,
    NoPathError,
    TopologyError,
    UnknownNodeError,
    WeightsError,
)
from birs_core.topology.hypergraph import (
    Barrier,
    Crossing,
    HyperEdge,
    HyperEdgeKind,
    Hypergraph,
    SpaceNode,
    WallInfo,
)
from birs_core.topology.planner import (
    Breakdown,
    PathWarning,
    Plan,
    PlannerConfig,
    SemanticPath,
    StoreyChange,
    plan,
)
from birs_core.topology.weights import Weights, WeightsConfig, compute_weights
from birs_core.topology.weights_file import default_weights_text, dump_weights, load_weights, parse_weights

__all__ = [
    "Barrier",
    "Breakdown",
    "Crossing",
    "HyperEdge",
    "HyperEdgeKind",
    "Hypergraph",
    "HypergraphError",
    "NoPathError",
    "PathWarning",
    "Plan",
    "PlannerConfig",
    "SemanticPath",
    "SpaceNode",
    "StoreyChange",
    "TopologyError",
    "UnknownNodeError",
    "WallInfo",
    "Weights",
    "WeightsConfig",
    "WeightsError",
    "build_hypergraph",
    "compute_weights",
    "default_weights_text",
    "dump_weights",
    "load_weights",
    "parse_weights",
    "plan",
]
