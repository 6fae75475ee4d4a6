"""The semantic topological map: a directed BF-hypergraph S = (V, E) of spaces and passages.

Gallo, Longo, Pallottino and Nguyen (1993), *Directed hypergraphs and applications*: a hyperarc
e = (T(e), H(e)) joins a set of tail nodes to a set of head nodes. A B-arc has one head and any
number of tails (it becomes usable once every tail is reached); an F-arc has one tail and any
number of heads (a lift that serves several storeys). Doors and passages give one of each, but the
structure stays general so that the planner works on any BF-hypergraph.

Records (:class:`SpaceNode`, :class:`HyperEdge`) carry what a supervisor reads; the incidence is
also kept as CSR arrays so that the compiled SBT (``topology.sbt``) never touches Python objects:

- ``tail_ptr`` (m + 1,) int64, ``tail_idx`` (Σ|T|,) int64: the tails of arc e are
  ``tail_idx[tail_ptr[e]:tail_ptr[e + 1]]``; ``head_ptr`` / ``head_idx`` likewise for heads;
- ``out_ptr`` (n + 1,) int64, ``out_arc`` (Σ|T|,) int64: the forward star, the arcs having
  node v among their tails, ``out_arc[out_ptr[v]:out_ptr[v + 1]]``;
- ``tail_count`` (m,) int64: |T(e)|.

The attributes the weights read are laid out once too (``area_m2``, ``has_glass``, ``hazard``,
``scan_day`` per node, ``crossing`` per hyperarc), so that re-weighting the map (a new reference
date, a slider in the dashboard) is a handful of vector operations.
"""

from __future__ import annotations

import datetime as dt
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from enum import IntEnum, StrEnum
from types import MappingProxyType
from typing import Any

import numpy as np
import numpy.typing as npt

from birs_core.bim.model import Point2
from birs_core.topology.errors import HypergraphError

__all__ = [
    "Barrier",
    "Crossing",
    "HyperEdge",
    "HyperEdgeKind",
    "Hypergraph",
    "SpaceNode",
    "WallInfo",
    "make_hypergraph",
]

IntArray = npt.NDArray[np.int64]
FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]


class HyperEdgeKind(StrEnum):
    """What a hyperedge stands for on site."""

    DOOR = "door"  # an IfcDoor: w_d is push, pull or neutral
    PASSAGE = "passage"  # an open edge shared by two spaces: no door to open
    VERTICAL = "vertical"  # a passable ramp or lift between storeys


class Crossing(IntEnum):
    """What crossing a hyperarc takes, which decides its w_d."""

    PUSH = 0  # a door whose leaf swings into the head
    PULL = 1  # a door whose leaf swings into the tail
    NEUTRAL = 2  # a door with no push/pull side: double-acting, sliding, unknown
    PASSAGE = 3  # an open edge
    VERTICAL = 4  # a ramp or lift


@dataclass(frozen=True, slots=True)
class WallInfo:
    """A bounding wall of a space, as far as the weights care: is the robot's lidar blind to it."""

    global_id: str
    name: str
    ifc_class: str
    materials: tuple[str, ...]
    is_glass: bool


@dataclass(frozen=True, slots=True)
class SpaceNode:
    """A node of the map: one IfcSpace with every attribute the weights and the supervisor use."""

    global_id: str
    name: str
    long_name: str | None
    display_name: str
    storey: str | None  # GlobalId of the storey
    center: Point2  # [m]
    area_m2: float  # [m²]
    walls: tuple[WallInfo, ...]  # the bounding walls with their materials
    has_glass: bool  # any bounding wall is glass (w_m)
    last_scan_date: dt.date | None  # None: never scanned
    hazard: bool  # an active construction activity (w_h)
    hazard_description: str = ""
    storey_name: str = ""  # the storey's name, for what a supervisor reads ("Erdgeschoss")


@dataclass(frozen=True, slots=True)
class HyperEdge:
    """A directed hyperarc: tails → heads, as node indices into :attr:`Hypergraph.nodes`."""

    kind: HyperEdgeKind
    global_id: str | None  # the door's, opening's or vertical's GlobalId; None for a shared edge
    name: str
    tails: tuple[int, ...]
    heads: tuple[int, ...]
    center: Point2  # the door's or passage's centre, a vertical's landing on the tail's side [m]
    push: bool | None  # doors: True push, False pull, None neutral (unknown or double-acting)
    landings: tuple[tuple[int, Point2], ...] = ()  # verticals: (node, where the robot waits there [m])
    vertical_kind: str = ""  # verticals: lift or ramp (``VerticalConnection.kind``)
    passage_kind: str = ""  # passages: "edge" (a shared open edge) or "opening" (``model.PassageKind``)
    width: float | None = None  # doors and passages: the clear width [m]

    def landing(self, node: int) -> Point2:
        """Where this hyperarc is entered or left on ``node``'s side [m]: a lift's door; else its centre."""
        return next((xy for i, xy in self.landings if i == node), self.center)

    @property
    def crossing(self) -> Crossing:
        """The w_d category of this hyperarc."""
        if self.kind is HyperEdgeKind.PASSAGE:
            return Crossing.PASSAGE
        if self.kind is HyperEdgeKind.VERTICAL:
            return Crossing.VERTICAL
        return Crossing.NEUTRAL if self.push is None else Crossing.PUSH if self.push else Crossing.PULL


@dataclass(frozen=True, slots=True)
class Barrier:
    """A vertical connection a wheeled robot cannot take (stairs), kept to explain a refusal."""

    global_id: str
    name: str
    kind: str  # stairs, escalator, void (``VerticalConnection.kind``)
    nodes: tuple[int, ...]  # the spaces it opens into, lowest storey first


@dataclass(frozen=True, slots=True, eq=False)
class Hypergraph:
    """The map; build it with :func:`make_hypergraph` (or ``topology.build``), which fills the arrays."""

    nodes: tuple[SpaceNode, ...]
    edges: tuple[HyperEdge, ...]
    index: Mapping[str, int]  # node GlobalId → node index
    tail_ptr: IntArray  # (m + 1,)
    tail_idx: IntArray  # (Σ|T|,)
    head_ptr: IntArray  # (m + 1,)
    head_idx: IntArray  # (Σ|H|,)
    out_ptr: IntArray  # (n + 1,)
    out_arc: IntArray  # (Σ|T|,)
    tail_count: IntArray  # (m,)
    area_m2: FloatArray  # (n,) [m²]
    has_glass: BoolArray  # (n,)
    hazard: BoolArray  # (n,)
    scan_day: FloatArray  # (n,) last scan as a proleptic Gregorian ordinal [d]; nan: never
    crossing: IntArray  # (m,) Crossing of each hyperarc
    barriers: tuple[Barrier, ...] = ()  # stairs and other ways between storeys closed to the robot
    shafts: Mapping[str, str] = field(
        default_factory=lambda: MappingProxyType({})
    )  # shaft GlobalId → what it is

    @property
    def n_nodes(self) -> int:
        """|V|."""
        return len(self.nodes)

    @property
    def n_edges(self) -> int:
        """|E|, counting each direction of a door as its own hyperarc."""
        return len(self.edges)


def _csr(groups: Sequence[tuple[int, ...]]) -> tuple[IntArray, IntArray]:
    """(ptr, idx) of a list of index tuples; ptr is (len(groups) + 1,)."""
    lengths = np.fromiter((len(g) for g in groups), dtype=np.int64, count=len(groups))
    ptr = np.zeros(len(groups) + 1, dtype=np.int64)
    np.cumsum(lengths, out=ptr[1:])
    idx = np.fromiter((i for g in groups for i in g), dtype=np.int64, count=int(ptr[-1]))
    return ptr, idx


def _frozen(array: npt.NDArray[Any]) -> npt.NDArray[Any]:
    array.flags.writeable = False
    return array


def make_hypergraph(
    nodes: Sequence[SpaceNode],
    edges: Sequence[HyperEdge],
    barriers: Sequence[Barrier] = (),
    shafts: Mapping[str, str] | None = None,
) -> Hypergraph:
    """Check the hyperarcs and lay the incidence out as CSR arrays.

    Raises :class:`HypergraphError` for an arc without tails or heads, a node repeated within
    the tails or the heads, a node both tail and head of one arc, an index out of range, or two
    nodes with one GlobalId.

    >>> a = SpaceNode("A", "A", None, "A", None, (0.0, 0.0), 10.0, (), False, None, False)
    >>> b = SpaceNode("B", "B", None, "B", None, (4.0, 0.0), 10.0, (), False, None, False)
    >>> d = HyperEdge(HyperEdgeKind.DOOR, "D", "D", (0,), (1,), (2.0, 0.0), True)
    >>> g = make_hypergraph([a, b], [d])
    >>> g.out_arc[g.out_ptr[0] : g.out_ptr[1]].tolist(), g.tail_count.tolist()
    ([0], [1])
    """
    n = len(nodes)
    index: dict[str, int] = {}
    for i, node in enumerate(nodes):
        if node.global_id in index:
            raise HypergraphError(f"two nodes share the GlobalId {node.global_id!r}")
        index[node.global_id] = i
    for e, edge in enumerate(edges):
        label = f"hyperarc {e} ({edge.name or edge.kind})"
        if not edge.tails or not edge.heads:
            raise HypergraphError(f"{label} needs at least one tail and one head")
        if len(set(edge.tails)) != len(edge.tails) or len(set(edge.heads)) != len(edge.heads):
            raise HypergraphError(f"{label} repeats a node among its tails or its heads")
        if set(edge.tails) & set(edge.heads):
            raise HypergraphError(f"{label} has a node that is both tail and head")
        if any(not 0 <= i < n for i in (*edge.tails, *edge.heads)):
            raise HypergraphError(f"{label} refers to a node outside 0..{n - 1}")
    for barrier in barriers:
        if any(not 0 <= i < n for i in barrier.nodes):
            raise HypergraphError(f"{barrier.kind} {barrier.name!r} refers to a node outside 0..{n - 1}")
    tail_ptr, tail_idx = _csr([edge.tails for edge in edges])
    head_ptr, head_idx = _csr([edge.heads for edge in edges])
    tail_count = np.diff(tail_ptr)
    arc_of_tail = np.repeat(np.arange(len(edges), dtype=np.int64), tail_count)
    order = np.argsort(tail_idx, kind="stable")
    out_arc = arc_of_tail[order]
    out_ptr = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(np.bincount(tail_idx, minlength=n), out=out_ptr[1:])
    return Hypergraph(
        nodes=tuple(nodes),
        edges=tuple(edges),
        index=MappingProxyType(index),
        tail_ptr=_frozen(tail_ptr),
        tail_idx=_frozen(tail_idx),
        head_ptr=_frozen(head_ptr),
        head_idx=_frozen(head_idx),
        out_ptr=_frozen(out_ptr),
        out_arc=_frozen(out_arc),
        tail_count=_frozen(tail_count),
        area_m2=_frozen(np.fromiter((v.area_m2 for v in nodes), dtype=np.float64, count=n)),
        has_glass=_frozen(np.fromiter((v.has_glass for v in nodes), dtype=np.bool_, count=n)),
        hazard=_frozen(np.fromiter((v.hazard for v in nodes), dtype=np.bool_, count=n)),
        scan_day=_frozen(
            np.fromiter(
                (np.nan if v.last_scan_date is None else v.last_scan_date.toordinal() for v in nodes),
                dtype=np.float64,
                count=n,
            )
        ),
        crossing=_frozen(np.fromiter((e.crossing for e in edges), dtype=np.int64, count=len(edges))),
        barriers=tuple(barriers),
        shafts=MappingProxyType(dict(shafts or {})),
    )
