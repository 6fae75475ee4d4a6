"""The likelihood-field laser model of the particle filter.

Thrun, Burgard & Fox, *Probabilistic Robotics* (2005), table 6.3 ``likelihood_field_range_finder_model``:
a beam endpoint ``d`` metres from the nearest obstacle scores ``z_hit * N(d; 0, sigma_hit) +
z_rand / range_max``, with ``d`` capped at ``laser_likelihood_max_dist`` and off-map endpoints
counting as that far. Beams are combined either as Nav2's ``LikelihoodFieldModel`` does,
``p = 1 + sum(pz ** 3)`` (``likelihood_field``, AmclConfig's default), or as the textbook product
of Nav2's ``LikelihoodFieldModelProb`` (``likelihood_field_prob``), kept relative to a perfect
scan so that it neither overflows nor underflows. The sum is so flat along a corridor that the
estimate trails the robot; BIRS uses the product (see ``navigator.default_amcl``).
Max-range readings are skipped.

``d`` is the distance from the endpoint itself to the nearest occupied *cell square*, not from
the centre of the endpoint's cell to the nearest cell centre: the lidar measures to the face of
the first occupied cell, and the centre-to-centre distance scores an endpoint on a face facing
+x or +y (which rounds into the occupied cell) better than one on a face facing -x or -y (which
rounds into the free cell beside it). On the sample building that asymmetry pulled the estimate
4 cm off along the corridors. The nearest occupied cell of every cell is precomputed once with
``scipy.ndimage.distance_transform_edt``, so weighting ``N`` particles by ``K`` beams is one
compiled pass of ``N K`` look-ups.

With ``surface`` the distance is to the obstacles' surface, the faces the lidar can see, from
either side: an endpoint inside an obstacle is as far off as it is deep, where Thrun's field
(and Nav2's) scores it as a perfect hit. Where walls stand on both sides of the robot each bounds
the pose on its own side and the soft insides cost little (0.025 against 0.008 m on the sample
mission). Along a glass wall, with nothing behind it within the lidar's range, the opaque side
alone holds the pose across the corridor: a pose moved into that wall by up to its thickness put
every endpoint inside it and scored as well as the true one, and the estimate sat up to half the
wall's thickness (0.1 m) off (issue 22, item 8). A pose moved by the whole thickness puts the
endpoints on the far face and scores as a hit again: a second mode, behind a barrier of half the
thickness, that only a ray march per beam would remove. Cells inside an obstacle take the nearest
free cell as their nearest, so the kernel is unchanged.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np
import numpy.typing as npt
from scipy import ndimage

__all__ = ["TABLE_STEPS", "LikelihoodField", "beam_subset"]

TABLE_STEPS = 64  # table entries per cell of endpoint distance (0.8 mm at 0.05 m cells)


@dataclass(frozen=True, slots=True, eq=False)
class LikelihoodField:
    """The precomputed per-cell beam score of one map.

    ``distance`` is ``(H, W) float64`` [m] from each cell centre to the nearest occupied cell
    centre, capped at ``max_dist`` (for inspection); ``nearest`` is ``(2, H, W) int32``, the
    ``(iy, ix)`` of that nearest occupied cell, from which the beam model measures the exact
    distance of an endpoint to the cell's square; ``outside`` the score of an endpoint off the map.
    With ``surface``, inside an obstacle both are those of the nearest free cell (the depth).
    """

    resolution: float  # cell size [m]
    origin: tuple[float, float]  # lower-left corner [m]
    distance: npt.NDArray[np.float64]
    nearest: npt.NDArray[np.int32]
    table: npt.NDArray[np.float64]  # beam term by endpoint distance, TABLE_STEPS entries per cell
    outside: float
    product: bool = False  # combine beams as the textbook product (Nav2's likelihood_field_prob)
    surface: bool = False  # an endpoint inside an obstacle is scored by its depth (Nav2: as a hit)

    @classmethod
    def from_map(
        cls,
        occupied: npt.ArrayLike,
        resolution: float,
        origin: tuple[float, float],
        *,
        z_hit: float,
        z_rand: float,
        sigma_hit: float,
        max_dist: float,
        range_max: float,
        product: bool = False,
        surface: bool = False,
    ) -> LikelihoodField:
        """Build the field of an ``(H, W) bool`` occupancy (True = obstacle the lidar sees).

        ``surface``: measure an endpoint inside an obstacle to its surface (its depth), not 0.

        >>> occ = np.zeros((5, 5), bool)
        >>> occ[2, 2] = True
        >>> f = LikelihoodField.from_map(occ, 1.0, (0.0, 0.0), z_hit=0.5, z_rand=0.5,
        ...                              sigma_hit=0.2, max_dist=2.0, range_max=30.0)
        >>> f.distance[2].tolist()
        [2.0, 1.0, 0.0, 1.0, 2.0]
        >>> occ[1:4, 1:4] = True  # a 3 x 3 block: its centre is a cell deep
        >>> g = LikelihoodField.from_map(occ, 1.0, (0.0, 0.0), z_hit=0.5, z_rand=0.5,
        ...                              sigma_hit=0.2, max_dist=2.0, range_max=30.0, surface=True)
        >>> g.distance[2].tolist()
        [1.0, 1.0, 2.0, 1.0, 1.0]
        """
        occ = np.asarray(occupied, dtype=np.bool_)
        if occ.any():
            d, index = ndimage.distance_transform_edt(~occ, return_indices=True)
            nearest = np.asarray(index, dtype=np.int32)
            distance = np.minimum(np.asarray(d, dtype=np.float64) * resolution, max_dist)
            if surface and not occ.all():
                # inside an obstacle: the nearest free cell, whose square's face is the surface
                d_in, index_in = ndimage.distance_transform_edt(occ, return_indices=True)
                nearest = np.where(occ[None], np.asarray(index_in, dtype=np.int32), nearest)
                distance = np.where(occ, np.minimum(np.asarray(d_in) * resolution, max_dist), distance)
        else:  # no obstacle: every endpoint is max_dist away (a far, impossible cell)
            far = -(10 * max(occ.shape) + 10)
            nearest = np.full((2, *occ.shape), far, dtype=np.int32)
            distance = np.full(occ.shape, max_dist)
        z_rand_mult = z_rand / range_max
        # the beam term as a function of the endpoint's distance, tabulated to 1/TABLE_STEPS cell
        d = np.minimum(
            np.arange(math.ceil(max_dist / resolution * TABLE_STEPS) + 2) / TABLE_STEPS * resolution, max_dist
        )
        pz = z_hit * np.exp(-(d * d) / (2.0 * sigma_hit**2)) + z_rand_mult
        table = np.log(pz / (z_hit + z_rand_mult)) if product else pz**3
        return cls(
            float(resolution),
            (float(origin[0]), float(origin[1])),
            distance,
            nearest,
            np.ascontiguousarray(table, dtype=np.float64),
            float(table[-1]),
            product,
            surface,
        )

    def weigh(
        self,
        particles: npt.NDArray[np.float64],
        ranges: npt.NDArray[np.float64],
        angles: npt.NDArray[np.float64],
    ) -> npt.NDArray[np.float64]:
        """Beam likelihood ``(N,)`` of particles ``(N, 3)`` for valid beams ``ranges, angles (K,)``."""
        p = np.ascontiguousarray(particles, dtype=np.float64)
        out = np.empty(p.shape[0], np.float64)
        _weigh(
            p,
            np.ascontiguousarray(ranges * np.cos(angles)),
            np.ascontiguousarray(ranges * np.sin(angles)),
            self.nearest,
            self.table,
            self.resolution,
            self.origin[0],
            self.origin[1],
            self.outside,
            self.product,
            out,
        )
        return out


@numba.njit(cache=True, nogil=True, fastmath=True)
def _weigh(
    particles: np.ndarray,
    bx: np.ndarray,
    by: np.ndarray,
    nearest: np.ndarray,
    table: np.ndarray,
    resolution: float,
    ox: float,
    oy: float,
    outside: float,
    product: bool,
    out: np.ndarray,
) -> None:  # pragma: no cover - compiled
    height, width = nearest.shape[1], nearest.shape[2]
    inv = 1.0 / resolution
    last = table.shape[0] - 1
    for i in range(particles.shape[0]):
        x = particles[i, 0]
        y = particles[i, 1]
        c = math.cos(particles[i, 2])
        s = math.sin(particles[i, 2])
        p = 0.0 if product else 1.0
        for k in range(bx.shape[0]):
            # endpoint of beam k in the sensor frame (bx, by), rotated and shifted into the map
            gx = (x + c * bx[k] - s * by[k] - ox) * inv
            gy = (y + s * bx[k] + c * by[k] - oy) * inv
            if gx >= 0.0 and gy >= 0.0 and gx < width and gy < height:
                cy = int(gy)
                cx = int(gx)
                # distance [cells] from the endpoint to the nearest occupied cell's square
                dx = max(abs(gx - (nearest[1, cy, cx] + 0.5)) - 0.5, 0.0)
                dy = max(abs(gy - (nearest[0, cy, cx] + 0.5)) - 0.5, 0.0)
                t = min(math.sqrt(dx * dx + dy * dy) * TABLE_STEPS, last - 1.0)
                j = int(t)
                p += table[j] + (t - j) * (table[j + 1] - table[j])  # linear between entries
            else:
                p += outside
        out[i] = math.exp(p) if product else p


def beam_subset(
    ranges: npt.ArrayLike, angles: npt.ArrayLike, max_beams: int, range_min: float, range_max: float
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """The valid beams ``(K,), (K,)`` among every ``step``-th beam, as Nav2 picks them.

    ``step = (B - 1) // (max_beams - 1)``; readings that are not finite, below ``range_min`` or at
    or beyond ``range_max`` (misses) are dropped.

    >>> r, a = beam_subset(np.arange(10.0), np.zeros(10), 4, 0.5, 8.0)
    >>> r.tolist()
    [3.0, 6.0]
    """
    r = np.asarray(ranges, dtype=np.float64).reshape(-1)
    a = np.asarray(angles, dtype=np.float64).reshape(-1)
    if r.shape != a.shape:
        raise ValueError(f"ranges {r.shape} and angles {a.shape} differ")
    step = max(1, (r.shape[0] - 1) // max(1, max_beams - 1))
    r = r[::step]
    a = a[::step]
    keep = np.isfinite(r) & (r >= range_min) & (r < range_max)
    return r[keep], a[keep]
