"""The planning costmap: Nav2's inflation layer over the occupancy grid.

Costs follow Nav2 (``nav2_costmap_2d/cost_values.hpp``, ``inflation_layer.cpp``) for a cell at
distance ``d`` [m] from the nearest lethal cell centre::

    d == 0                      254  LETHAL_OBSTACLE
    0 < d <= inscribed_radius   253  INSCRIBED_INFLATED_OBSTACLE
    d <= inflation_radius       floor(252 * exp(-cost_scaling_factor * (d - inscribed_radius)))
    farther                     0    FREE_SPACE

and 255 (NO_INFORMATION) on UNKNOWN cells, which, as in Nav2 with ``inflate_unknown: false``,
only take an inflated cost of 253 or more. Glass, which the lidar does not see, is kept at a
larger distance: it costs as if it were ``glass_margin`` thicker, so inscribed and inflated
bands around it are ``glass_margin`` wider, except on the grid's ``doorway`` cells (a door's
opening and the approach in front of it): the margin keeps the robot off the glass, not out of a
door set in a glass partition, which there costs as a door in an opaque wall (without the
exception a 1.0 m door in glass keeps 0.516 m from each jamb and closes).

Distances come from an exact squared Euclidean distance transform (Felzenszwalb & Huttenlocher,
"Distance Transforms of Sampled Functions", Theory of Computing 8, 2012), compiled with numba and
capped at the inflation radius, then a lookup table maps squared cell distances to costs. The
kernel always runs compiled (a grid is never small enough to interpret), but numba is imported
on its first use only, so that a process reading a cached map does not pay for it
(``birs_core.kernel_tier``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TypeVar

import numpy as np
import numpy.typing as npt

from birs_core.kernel_tier import TieredKernel
from birs_core.mapping.errors import MapConfigError
from birs_core.mapping.grid import OCCUPIED, UNKNOWN, OccupancyGrid

__all__ = [
    "FREE_SPACE",
    "INSCRIBED_INFLATED_OBSTACLE",
    "LETHAL_OBSTACLE",
    "MAX_NON_OBSTACLE",
    "NO_INFORMATION",
    "Costmap",
    "CostmapConfig",
    "cost_table",
    "inflate",
    "squared_distance_cells",
]

FREE_SPACE = 0
MAX_NON_OBSTACLE = 252
INSCRIBED_INFLATED_OBSTACLE = 253
LETHAL_OBSTACLE = 254
NO_INFORMATION = 255

_Value = TypeVar("_Value", bound=np.generic)


@dataclass(frozen=True, slots=True)
class CostmapConfig:
    """Inflation parameters, Nav2 names; the robot is a Clearpath Jackal by default."""

    footprint_length: float = 0.508  # robot length [m]
    footprint_width: float = 0.432  # robot width [m]
    cost_scaling_factor: float = 10.0  # exponential decay of cost with distance [1/m] (Nav2 default)
    inflation_radius: float = 0.55  # distance beyond which obstacles add no cost [m] (Nav2 default)
    glass_margin: float = 0.3  # glass is kept this much farther than other obstacles [m]

    def __post_init__(self) -> None:
        for name in ("footprint_length", "footprint_width", "cost_scaling_factor"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise MapConfigError(f"{name} must be positive, got {value}")
        if not (math.isfinite(self.glass_margin) and self.glass_margin >= 0):
            raise MapConfigError(
                f"glass_margin must be a non-negative number of metres, got {self.glass_margin}"
            )
        if not (math.isfinite(self.inflation_radius) and self.inflation_radius >= self.inscribed_radius):
            raise MapConfigError(
                f"inflation_radius ({self.inflation_radius} m) must be at least the inscribed radius "
                f"({self.inscribed_radius:.3f} m)"
            )

    @property
    def inscribed_radius(self) -> float:
        """Radius of the largest circle inside the footprint [m]: 0.216 for the Jackal."""
        return min(self.footprint_length, self.footprint_width) / 2

    @property
    def circumscribed_radius(self) -> float:
        """Radius of the smallest circle around the footprint [m]: 0.334 for the Jackal."""
        return math.hypot(self.footprint_length, self.footprint_width) / 2


@dataclass(frozen=True, slots=True, eq=False)
class Costmap:
    """A storey's costmap: ``cost`` is ``(H, W) uint8`` on the cells of ``grid``."""

    grid: OccupancyGrid
    cost: npt.NDArray[np.uint8]
    config: CostmapConfig

    @property
    def resolution(self) -> float:
        """Cell size [m]."""
        return self.grid.resolution

    @property
    def origin(self) -> tuple[float, float]:
        """World position of the lower-left corner [m]."""
        return self.grid.origin

    @property
    def shape(self) -> tuple[int, int]:
        """``(H, W)`` in cells."""
        return self.grid.shape

    @property
    def lethal(self) -> npt.NDArray[np.bool_]:
        """``(H, W) bool``: cells where the robot's centre must never be (lethal or inscribed)."""
        lethal: npt.NDArray[np.bool_] = (self.cost >= INSCRIBED_INFLATED_OBSTACLE) & (
            self.cost != NO_INFORMATION
        )
        return lethal


def cost_table(
    resolution: float, inscribed_radius: float, inflation_radius: float, cost_scaling_factor: float
) -> npt.NDArray[np.uint8]:
    """``(C + 1,) uint8``: Nav2's cost at squared distance ``0 .. C`` [cells²]; ``C`` means "beyond".

    ``C = (ceil(inflation_radius / resolution) + 1)²``.

    >>> cost_table(0.05, 0.216, 0.55, 10.0)[[0, 1, 16, 25, 100, 121, 122]].tolist()
    [254, 253, 253, 179, 14, 8, 0]
    """
    cap = (math.ceil(inflation_radius / resolution) + 1) ** 2
    d = np.sqrt(np.arange(cap + 1, dtype=np.float64)) * resolution  # [m]
    factor = np.exp(-cost_scaling_factor * (d - inscribed_radius))
    cost = np.where(d <= inflation_radius, (INSCRIBED_INFLATED_OBSTACLE - 1) * factor, FREE_SPACE)
    cost = np.where(d <= inscribed_radius, INSCRIBED_INFLATED_OBSTACLE, cost)
    cost[0] = LETHAL_OBSTACLE
    cost[-1] = FREE_SPACE
    return np.floor(cost).astype(np.uint8)


def inflate(grid: OccupancyGrid, config: CostmapConfig | None = None) -> Costmap:
    """Nav2's inflation of ``grid``'s occupied cells, with the wider glass band; see the module docstring."""
    config = config or CostmapConfig()
    res = grid.resolution
    lethal = grid.cells == OCCUPIED
    glass = grid.glass & lethal
    table = cost_table(res, config.inscribed_radius, config.inflation_radius, config.cost_scaling_factor)
    cost = np.zeros(grid.shape, dtype=np.uint8)
    _raise_to_costs(lethal, table, cost)  # glass too: what it costs on a doorway
    rows, cols = np.flatnonzero(glass.any(axis=1)), np.flatnonzero(glass.any(axis=0))
    if len(rows) and config.glass_margin > 0:
        margin = config.glass_margin
        glass_table = cost_table(
            res,
            config.inscribed_radius + margin,
            config.inflation_radius + margin,
            config.cost_scaling_factor,
        )
        reach = math.isqrt(len(glass_table) - 1)  # [cells]
        r0, r1 = max(int(rows[0]) - reach, 0), int(rows[-1]) + reach + 1
        c0, c1 = max(int(cols[0]) - reach, 0), int(cols[-1]) + reach + 1
        wider = np.zeros(cost[r0:r1, c0:c1].shape, dtype=np.uint8)
        _raise_to_costs(glass[r0:r1, c0:c1], glass_table, wider)
        if grid.doorway is not None:
            wider[grid.doorway[r0:r1, c0:c1]] = FREE_SPACE
        np.maximum(cost[r0:r1, c0:c1], wider, out=cost[r0:r1, c0:c1])
    np.putmask(cost, (grid.cells == UNKNOWN) & (cost < INSCRIBED_INFLATED_OBSTACLE), NO_INFORMATION)
    return Costmap(grid=grid, cost=cost, config=config)


def squared_distance_cells(obstacle: npt.NDArray[np.bool_], cap: int) -> npt.NDArray[np.int32]:
    """``(H, W) int32``: squared Euclidean distance [cells²] from each cell centre to the nearest
    ``obstacle`` cell centre, exact up to ``cap`` and ``cap`` beyond it (or with no obstacle).

    >>> squared_distance_cells(np.array([[True, False, False, False]]), 4).tolist()
    [[0, 1, 4, 4]]
    """
    if cap < 1:
        raise MapConfigError(f"distance cap must be at least 1 cell², got {cap}")
    out = np.zeros(np.shape(obstacle), dtype=np.int32)
    _raise_to_costs(obstacle, np.arange(cap + 1, dtype=np.int32), out)
    return out


def _raise_to_costs(
    obstacle: npt.NDArray[np.bool_], table: npt.NDArray[_Value], out: npt.NDArray[_Value]
) -> None:
    """``out = max(out, table[min(d², len(table) - 1)])`` in place, ``d`` each cell's distance to ``obstacle``."""
    _DISTANCE_LOOKUP.compiled()(np.ascontiguousarray(obstacle, dtype=np.bool_), table, out)


def _distance_lookup(
    obstacle: npt.NDArray[np.bool_], table: npt.NDArray[_Value], out: npt.NDArray[_Value]
) -> None:
    """``out = max(out, table[min(d², cap)])`` per cell, ``cap = len(table) - 1``, ``d`` the exact
    Euclidean distance [cells] to the nearest obstacle, separably (Felzenszwalb & Huttenlocher): a
    1-D pass down the columns gives ``g``, then ``d²(x) = min_q g(q)² + (x - q)²`` along each row
    from the lower envelope of those parabolas, in linear time. Column distances are capped at
    ``far = ceil(sqrt(cap))`` cells, which keeps every squared distance below ``cap`` exact (a
    capped term is at least ``cap``) and lets the row pass skip rows with no obstacle within reach.
    (A brute minimum over the offsets ``|x - q| < far`` measured 40 % slower on 2000 x 2000.)
    """
    h, w = obstacle.shape
    cap = len(table) - 1
    far = np.int32(math.ceil(math.sqrt(cap)))
    col = np.empty((h, w), dtype=np.int32)
    for x in range(w):
        col[0, x] = 0 if obstacle[0, x] else far
    for y in range(1, h):
        for x in range(w):
            col[y, x] = 0 if obstacle[y, x] else min(col[y - 1, x] + 1, far)
    for y in range(h - 2, -1, -1):
        for x in range(w):
            col[y, x] = min(col[y, x], col[y + 1, x] + 1)
    f = np.empty(w, dtype=np.int64)
    v = np.empty(w, dtype=np.int64)  # abscissae of the parabolas in the lower envelope
    z = np.empty(w + 1, dtype=np.float64)  # where each parabola starts being the lowest
    for y in range(h):
        near = False
        for x in range(w):
            if col[y, x] < far:
                near = True
                break
        if not near:  # no obstacle within reach of this row: every cell is "beyond"
            for x in range(w):
                out[y, x] = max(out[y, x], table[cap])
            continue
        for x in range(w):
            f[x] = np.int64(col[y, x]) * col[y, x]
        k = 0
        v[0] = 0
        z[0] = -np.inf
        z[1] = np.inf
        for q in range(1, w):
            s = ((f[q] + q * q) - (f[v[k]] + v[k] * v[k])) / (2.0 * (q - v[k]))
            while s <= z[k]:
                k -= 1
                s = ((f[q] + q * q) - (f[v[k]] + v[k] * v[k])) / (2.0 * (q - v[k]))
            k += 1
            v[k] = q
            z[k] = s
            z[k + 1] = np.inf
        k = 0
        for q in range(w):
            while z[k + 1] < q:
                k += 1
            d = (q - v[k]) * (q - v[k]) + f[v[k]]
            out[y, q] = max(out[y, q], table[cap if d > cap else d])


_DISTANCE_LOOKUP = TieredKernel(_distance_lookup, cache=True, nogil=True)  # always run compiled
