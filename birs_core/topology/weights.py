"""The site weights of Karimi et al., §III: W_V = w_m + w_a + w_s + w_h per space, W_E = w_d per hyperarc.

A path's weight is W = Σ W_V over every space on it, start and end included, + Σ W_E over its
hyperarcs. The defaults are the paper's; every value and threshold is editable through the
weights file (``topology.weights_file``). Bands are half-open: a value equal to a threshold falls
in the band above it (an area of exactly 50 m² is "from 50 to 100").
"""

from __future__ import annotations

import datetime as dt
import itertools
import math
from dataclasses import dataclass, fields
from numbers import Real

import numpy as np
import numpy.typing as npt

from birs_core.topology.errors import WeightsError
from birs_core.topology.hypergraph import Crossing, Hypergraph

__all__ = ["NODE_TERMS", "TERMS", "Weights", "WeightsConfig", "compute_weights", "field_path"]

FloatArray = npt.NDArray[np.float64]

NODE_TERMS = ("w_m", "w_a", "w_s", "w_h")
"""The node terms, in the column order of :attr:`Weights.node_terms`."""
TERMS = (*NODE_TERMS, "w_d")
"""Every term of a path's breakdown."""


@dataclass(frozen=True, slots=True)
class WeightsConfig:
    """Every weight and threshold, named ``<table>_<key>`` after its place in the weights file."""

    material_glass: float = 12.0  # w_m when any bounding wall is glass: invisible to the lidar
    material_other: float = 4.0  # w_m otherwise
    area_thresholds_m2: tuple[float, ...] = (50.0, 100.0)  # band edges of the floor area [m²]
    area_weights: tuple[float, ...] = (2.0, 8.0, 12.0)  # w_a per band, one more than thresholds
    scan_thresholds_days: tuple[float, ...] = (7.0, 14.0)  # band edges of the scan age [d]
    scan_weights: tuple[float, ...] = (10.0, 6.0, 0.0)  # w_s per band: fresh rooms cost more
    scan_never: float = 0.0  # w_s of a space never scanned: as stale as can be
    hazard_active: float = 500.0  # w_h of a space with an active construction activity
    hyperedge_push: float = 2.0  # w_d to push a door: enter the side its leaf swings into
    hyperedge_pull: float = 6.0  # w_d to pull a door
    hyperedge_neutral: float = 4.0  # w_d of a door with no push/pull side (not in the paper)
    hyperedge_passage: float = 0.0  # w_d of an open passage: nothing to open
    hyperedge_vertical: float = 0.0  # w_d of a passable ramp or lift (not in the paper)
    warning_max_path_weight: float = 500.0  # a path heavier than this warns, as a hazard does

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            plural = isinstance(f.default, tuple)  # thresholds and band weights
            if plural != isinstance(value, tuple | list):
                raise WeightsError(
                    f"{field_path(f.name)}: expected {'a list of numbers' if plural else 'a number'}, got {value!r}",
                    field_path(f.name),
                )
            values = tuple(value) if plural else (value,)
            for v in values:
                if isinstance(v, bool | np.bool_) or not isinstance(v, Real) or not math.isfinite(v) or v < 0:
                    raise WeightsError(
                        f"{field_path(f.name)}: every value must be a finite number >= 0, got {v!r}",
                        field_path(f.name),
                    )
            # numpy scalars and ints become floats, so configs compare and print alike
            normal = tuple(float(v) for v in values) if plural else float(value)
            object.__setattr__(self, f.name, normal)
        for name in ("area", "scan"):
            thresholds_name = "area_thresholds_m2" if name == "area" else "scan_thresholds_days"
            thresholds: tuple[float, ...] = getattr(self, thresholds_name)
            weights: tuple[float, ...] = getattr(self, f"{name}_weights")
            if any(b <= a for a, b in itertools.pairwise(thresholds)):
                raise WeightsError(
                    f"{field_path(thresholds_name)}: thresholds must be strictly increasing, "
                    f"got {list(thresholds)}",
                    field_path(thresholds_name),
                )
            if len(weights) != len(thresholds) + 1:
                raise WeightsError(
                    f"{field_path(name + '_weights')}: needs {len(thresholds) + 1} values, one per band "
                    f"of {field_path(thresholds_name)}, got {len(weights)}",
                    field_path(name + "_weights"),
                )


def field_path(name: str) -> str:
    """The weights-file path of a :class:`WeightsConfig` field.

    >>> field_path("area_thresholds_m2")
    'area.thresholds_m2'
    """
    table, _, key = name.partition("_")
    return f"{table}.{key}"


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
