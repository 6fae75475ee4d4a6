"""The SBT's label setting and its walk back to the start, as plain Python that numba compiles.

``topology.sbt`` runs these through :class:`~birs_core.kernel_tier.TieredKernel`:
compiled by numba in a process that plans often, interpreted in a one-shot process whose few
small queries would wait longer for numba to load than for the interpreter to answer. The module
therefore imports neither numba nor anything that does; whatever it calls must be numba's
nopython subset (NumPy arrays and scalars, no Python objects). The binary heap's two moves are
plain functions too, listed in :data:`HELPERS`: the compiled form inlines them
(``TieredKernel(..., helpers=HELPERS)``), the interpreted one calls them.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

__all__ = ["HELPERS", "label_setting", "walk_back"]

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]
BoolArray = npt.NDArray[np.bool_]


def sift_up(heap: IntArray, pos: IntArray, key: FloatArray, i: int) -> None:
    """Move heap[i] up while its key is smaller than its parent's (ties: smaller node first)."""
    v = heap[i]
    while i > 0:
        parent = (i - 1) >> 1
        u = heap[parent]
        if key[u] < key[v] or (key[u] == key[v] and u < v):
            break
        heap[i] = u
        pos[u] = i
        i = parent
    heap[i] = v
    pos[v] = i


def sift_down(heap: IntArray, pos: IntArray, key: FloatArray, size: int) -> None:
    """Move heap[0] down to its place among the first ``size`` entries."""
    v = heap[0]
    i = 0
    while True:
        child = 2 * i + 1
        if child >= size:
            break
        c = heap[child]
        if child + 1 < size:
            d = heap[child + 1]
            if key[d] < key[c] or (key[d] == key[c] and d < c):
                child += 1
                c = d
        if key[v] < key[c] or (key[v] == key[c] and v < c):
            break
        heap[i] = c
        pos[c] = i
        i = child
    heap[i] = v
    pos[v] = i


def settle(
    start: int,
    start_weight: float,
    goal: int,
    node_weight: FloatArray,
    arc_weight: FloatArray,
    tail_count: IntArray,
    out_ptr: IntArray,
    out_arc: IntArray,
    head_ptr: IntArray,
    head_idx: IntArray,
    node_ok: BoolArray,
    arc_ok: BoolArray,
    potential: FloatArray,
    label: FloatArray,
    key: FloatArray,
    pred: IntArray,
    pos: IntArray,
    heap: IntArray,
    seen: IntArray,
    tail_sum: FloatArray,
    labelled: IntArray,
) -> int:
    """Label setting over hyperarcs with an indexed binary heap (decrease-key, no stale entries),
    into buffers the caller owns; returns how many nodes it labelled.

    Nodes are settled by label + potential (ties: smaller node first); with a zero potential that
    is the SBT itself. The buffers must come in blank: ``label`` and ``key`` (n,) inf, ``pred``
    and ``pos`` (n,) -1, ``seen`` and ``tail_sum`` (m,) 0; ``heap`` (n,) is scratch. Every node
    given a label is listed in ``labelled`` (n,), in order, so that a caller running many searches
    (``kpaths_kernel.spur_searches``) blanks those entries again instead of the whole buffers;
    only hyperarcs of several tails write ``seen`` and ``tail_sum``.
    """
    label[start] = start_weight
    key[start] = start_weight + potential[start]
    heap[0] = start
    pos[start] = 0
    labelled[0] = start
    count = 1
    size = 1
    while size > 0:
        u = heap[0]
        size -= 1
        pos[u] = -2
        if size > 0:
            heap[0] = heap[size]
            sift_down(heap, pos, key, size)
        if u == goal:
            break
        du = label[u]
        for k in range(out_ptr[u], out_ptr[u + 1]):
            e = out_arc[k]
            if not arc_ok[e]:
                continue
            if tail_count[e] == 1:
                offer = du + arc_weight[e]
            else:
                seen[e] += 1
                tail_sum[e] += du
                if seen[e] < tail_count[e]:
                    continue
                offer = tail_sum[e] + arc_weight[e]
            for j in range(head_ptr[e], head_ptr[e + 1]):
                h = head_idx[j]
                if pos[h] == -2 or not node_ok[h] or potential[h] == np.inf:
                    continue
                cost = offer + node_weight[h]
                if cost < label[h]:
                    label[h] = cost
                    key[h] = cost + potential[h]
                    pred[h] = e
                    if pos[h] == -1:
                        heap[size] = h
                        pos[h] = size
                        size += 1
                        labelled[count] = h
                        count += 1
                    sift_up(heap, pos, key, pos[h])
    return count


HELPERS = (sift_up, sift_down, settle)
"""What :func:`label_setting` (and ``kpaths_kernel.spur_searches``) call, compiled with them."""


def label_setting(
    start: int,
    start_weight: float,
    goal: int,
    node_weight: FloatArray,
    arc_weight: FloatArray,
    tail_count: IntArray,
    out_ptr: IntArray,
    out_arc: IntArray,
    head_ptr: IntArray,
    head_idx: IntArray,
    node_ok: BoolArray,
    arc_ok: BoolArray,
    potential: FloatArray,
) -> tuple[FloatArray, IntArray]:
    """The SBT's label setting (:func:`settle`) in fresh buffers.

    Returns the label (n,) and the entering hyperarc (n,) of every node.
    """
    n = node_weight.shape[0]
    m = arc_weight.shape[0]
    label = np.full(n, np.inf)
    pred = np.full(n, -1, dtype=np.int64)
    settle(
        start,
        start_weight,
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
        np.full(n, np.inf),  # label + potential: the heap's order
        pred,
        np.full(n, -1, dtype=np.int64),  # place in the heap; -1 never queued, -2 settled
        np.empty(n, dtype=np.int64),
        np.zeros(m, dtype=np.int64),  # tails of each arc settled so far
        np.zeros(m),  # their labels' sum
        np.empty(n, dtype=np.int64),
    )
    return label, pred


def walk_back(
    pred: IntArray, tail_ptr: IntArray, tail_idx: IntArray, start: int, goal: int
) -> tuple[IntArray, IntArray, bool]:
    """Nodes and arcs from ``start`` to ``goal`` following single-tail predecessors.

    The flag is False when a hyperarc with several tails is met: the caller then unfolds.
    """
    n = pred.shape[0]
    nodes = np.empty(n, dtype=np.int64)
    arcs = np.empty(n, dtype=np.int64)
    k = 0
    v = goal
    nodes[0] = v
    while v != start:
        e = pred[v]
        if tail_ptr[e + 1] - tail_ptr[e] != 1 or k + 1 >= n:
            return nodes[:0], arcs[:0], False
        arcs[k] = e
        v = tail_idx[tail_ptr[e]]
        k += 1
        nodes[k] = v
    return nodes[: k + 1][::-1].copy(), arcs[:k][::-1].copy(), True
