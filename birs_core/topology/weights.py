"""The site weights of Karimi et al., §III: W_V = w_m + w_a + w_s + w_h per space, W_E = w_d per hyperarc.

A path's weight is W = Σ W_V over every space on it, start and end included, + Σ W_E over its
hyperarcs. The defaults are the paper's; every value and threshold is editable through the
weights file (``topology.weights_file``). :class:`WeightsConfig` itself is the protocol's
(``protocol.weights``, re-exported here), bounded so that no path sum overflows. Bands are
half-open: a value equal to a threshold falls in the band above it (an area of exactly 50 m² is
"from 50 to 100").
"""

from __future__ import annotations

import datetime as dt
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from birs_core.protocol.weights import MAX_WEIGHT, WeightsConfig, field_path
from birs_core.topology.hypergraph import Crossing, Hypergraph

__all__ = ["MAX_WEIGHT", "NODE_TERMS", "TERMS", "Weights", "WeightsConfig", "compute_weights", "field_path"]

FloatArray = npt.NDArray[np.float64]

NODE_TERMS = ("w_m", "w_a", "w_s", "w_h")
"""The node terms, in the column order of :attr:`Weights.node_terms`."""
TERMS = (*NODE_TERMS, "w_d")
"""Every term of a path's breakdown."""


@dataclass(frozen=True, slots=True, eq=False)
class Weights:
    """The weights of one map under one configuration and reference date."""

    config: WeightsConfig
    node_terms: FloatArray  # (n, 4) columns w_m, w_a, w_s, w_h
    node: FloatArray  # (n,) W_V, the row sums of node_terms
    edge: FloatArray  # (m,) W_E = w_d


def _band(values: FloatArray, thresholds: tuple[float, ...], weights: tuple[float, ...]) -> FloatArray:
    """The weight of the band each value falls in; (k,) → (k,)."""
    band = np.searchsorted(np.asarray(thresholds, dtype=np.float64), values, side="right")
    return np.asarray(weights, dtype=np.float64)[band]


def compute_weights(graph: Hypergraph, config: WeightsConfig, now: dt.date) -> Weights:
    """W_V of every node and W_E of every hyperarc; scan ages count whole days back from ``now``.

    A scan dated after ``now`` counts as made today.
    """
    never = np.isnan(graph.scan_day)
    age = np.where(never, 0.0, np.maximum(now.toordinal() - graph.scan_day, 0.0))  # [d]
    terms = np.empty((graph.n_nodes, len(NODE_TERMS)), dtype=np.float64)
    terms[:, 0] = np.where(graph.has_glass, config.material_glass, config.material_other)
    terms[:, 1] = _band(graph.area_m2, config.area_thresholds_m2, config.area_weights)
    terms[:, 2] = np.where(
        never, config.scan_never, _band(age, config.scan_thresholds_days, config.scan_weights)
    )
    terms[:, 3] = np.where(graph.hazard, config.hazard_active, 0.0)
    by_crossing = np.empty(len(Crossing), dtype=np.float64)
    by_crossing[Crossing.PUSH] = config.hyperedge_push
    by_crossing[Crossing.PULL] = config.hyperedge_pull
    by_crossing[Crossing.NEUTRAL] = config.hyperedge_neutral
    by_crossing[Crossing.PASSAGE] = config.hyperedge_passage
    by_crossing[Crossing.VERTICAL] = config.hyperedge_vertical
    edge = by_crossing[graph.crossing]
    node = terms.sum(axis=1)
    for array in (terms, node, edge):
        array.flags.writeable = False
    return Weights(config=config, node_terms=terms, node=node, edge=edge)
