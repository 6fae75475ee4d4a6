"""Yen's spur searches along one path, all in one kernel call, as plain Python that numba compiles.

``topology.kpaths`` deviates from each accepted path at every one of its nodes (Yen 1971): the
spur search from node i runs with the path's first i nodes switched off and, besides the arcs the
map already drops, the arcs that earlier paths sharing the same root leave node i by. Run as one
SBT call each, a 200-room path cost 200 calls, each allocating and filling its buffers for the
whole map (10 000 rooms, 40 000 hyperarcs: about 1 MB) to settle a few hundred nodes near the
goal. :func:`spur_searches` runs them in a row in one call on one set of buffers, blanking only the
entries a search labelled, and switches each node and arc off and on again as it goes. Each
search is :func:`~birs_core.topology.sbt_kernel.settle` itself, the label setting of the SBT, with
the same masks, so every spur is the one a separate SBT call finds, tie for tie.

Like ``topology.sbt_kernel``, this module imports neither numba nor anything that does
(``birs_core.kernel_tier`` compiles or interprets it).
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from birs_core.topology.sbt_kernel import settle

__all__ = ["spur_searches"]

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]
BoolArray = npt.NDArray[np.bool_]


def spur_searches(
    path_nodes: IntArray,
    off_ptr: IntArray,
    off_arc: IntArray,
    goal: int,
    node_weight: FloatArray,
    arc_weight: FloatArray,
    tail_count: IntArray,
    out_ptr: IntArray,
    out_arc: IntArray,
    head_ptr: IntArray,
    head_idx: IntArray,
    tail_ptr: IntArray,
    tail_idx: IntArray,
    arc_ok: BoolArray,
    potential: FloatArray,
) -> tuple[IntArray, IntArray, IntArray, IntArray]:
    """The best spur from each of the first ``len(off_ptr) - 1`` nodes of a path to ``goal``.

    For single-tail maps only. The search from ``path_nodes[i]`` runs with ``path_nodes[:i]`` off,
    the arcs ``off_arc[off_ptr[i]:off_ptr[i + 1]]`` off besides those ``arc_ok`` (m,) drops (it is
    changed during the call and restored), and the A* order of ``potential`` (n,), stopping once
    the goal is settled. Returns ``(node_ptr, nodes, arc_ptr, arcs)``: spur i is the nodes
    ``nodes[node_ptr[i] : node_ptr[i + 1]]`` from ``path_nodes[i]`` to the goal and the arcs
    ``arcs[arc_ptr[i] : arc_ptr[i + 1]]`` that enter them; it is empty when the search does not
    reach the goal or the spur node is the goal.
    """
    n = node_weight.shape[0]
    m = arc_weight.shape[0]
    spurs = off_ptr.shape[0] - 1
    label = np.full(n, np.inf)
    key = np.full(n, np.inf)
    pred = np.full(n, -1, dtype=np.int64)
    pos = np.full(n, -1, dtype=np.int64)
    heap = np.empty(n, dtype=np.int64)
    seen = np.zeros(m, dtype=np.int64)  # never written: no arc has several tails
    tail_sum = np.zeros(m)
    labelled = np.empty(n, dtype=np.int64)
    node_ok = np.ones(n, dtype=np.bool_)
    was_ok = np.empty(off_arc.shape[0], dtype=np.bool_)
    node_ptr = np.zeros(spurs + 1, dtype=np.int64)
    arc_ptr = np.zeros(spurs + 1, dtype=np.int64)
    nodes = np.empty(4 * n + 16, dtype=np.int64)
    arcs = np.empty(4 * n + 16, dtype=np.int64)
    back_nodes = np.empty(n + 1, dtype=np.int64)  # the spur walked back: goal first
    back_arcs = np.empty(n, dtype=np.int64)
    back_nodes[0] = goal
    for i in range(spurs):
        if i > 0:
            node_ok[path_nodes[i - 1]] = False  # the root's nodes: paths stay loopless
        node_ptr[i + 1] = node_ptr[i]
        arc_ptr[i + 1] = arc_ptr[i]
        spur = path_nodes[i]
        if spur == goal:
            continue
        for j in range(off_ptr[i], off_ptr[i + 1]):
            was_ok[j] = arc_ok[off_arc[j]]
            arc_ok[off_arc[j]] = False
        count = settle(
            spur,
            node_weight[spur],
            goal,
            node_weight,
            arc_weight,
            tail_count,
            out_ptr,
            out_arc,
            head_ptr,
            head_idx,
            node_ok,
            arc_ok,
            potential,
            label,
            key,
            pred,
            pos,
            heap,
            seen,
            tail_sum,
            labelled,
        )
        for j in range(off_ptr[i + 1] - 1, off_ptr[i] - 1, -1):  # backwards: an arc listed twice
            arc_ok[off_arc[j]] = was_ok[j]
        if label[goal] < np.inf:  # walk back from the goal, then lay the spur out forwards
            length = 0
            v = goal
            while v != spur:
                e = pred[v]
                back_arcs[length] = e
                length += 1
                v = tail_idx[tail_ptr[e]]
                back_nodes[length] = v
            if node_ptr[i] + length + 1 > nodes.shape[0]:  # grow the output
                nodes = np.concatenate((nodes, np.empty(nodes.shape[0] + length + 1, dtype=np.int64)))
                arcs = np.concatenate((arcs, np.empty(arcs.shape[0] + length, dtype=np.int64)))
            for s in range(length + 1):
                nodes[node_ptr[i] + s] = back_nodes[length - s]
            for s in range(length):
                arcs[arc_ptr[i] + s] = back_arcs[length - 1 - s]
            node_ptr[i + 1] = node_ptr[i] + length + 1
            arc_ptr[i + 1] = arc_ptr[i] + length
        for j in range(count):
            v = labelled[j]
            label[v] = np.inf
            key[v] = np.inf
            pred[v] = -1
            pos[v] = -1
    return node_ptr, nodes[: node_ptr[spurs]], arc_ptr, arcs[: arc_ptr[spurs]]
