"""The likelihood-field laser model of the particle filter.

Thrun, Burgard & Fox, *Probabilistic Robotics* (2005), table 6.3 ``likelihood_field_range_finder_model``:
a beam endpoint ``d`` metres from the nearest obstacle scores ``z_hit * N(d; 0, sigma_hit) +
z_rand / range_max``, with ``d`` capped at ``laser_likelihood_max_dist`` and off-map endpoints
counting as that far. Beams are combined as Nav2's ``LikelihoodFieldModel`` does,
``p = 1 + sum(pz ** 3)``, rather than the textbook product, which over 60 beams is so peaked that
the filter starves; max-range readings are skipped.

The per-cell score ``pz ** 3`` is precomputed once from ``scipy.ndimage.distance_transform_edt`` so
that weighting ``N`` particles by ``K`` beams is one compiled pass of ``N K`` table look-ups.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np
import numpy.typing as npt
from scipy import ndimage

__all__ = ["LikelihoodField", "beam_subset"]


@dataclass(frozen=True, slots=True, eq=False)
class LikelihoodField:
    """The precomputed per-cell beam score of one map.

    ``distance`` is ``(H, W) float64`` [m] to the nearest occupied cell centre, capped at
    ``max_dist``; ``score`` is ``(H, W) float32``, the cubed beam likelihood ``pz ** 3`` of an
    endpoint in that cell; ``outside`` the score of an endpoint off the map.
    """

    resolution: float  # cell size [m]
    origin: tuple[float, float]  # lower-left corner [m]
    distance: npt.NDArray[np.float64]
    score: npt.NDArray[np.float32]
    outside: float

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
    ) -> LikelihoodField:
        """Build the field of an ``(H, W) bool`` occupancy (True = obstacle the lidar sees).

        >>> occ = np.zeros((5, 5), bool)
        >>> occ[2, 2] = True
        >>> f = LikelihoodField.from_map(occ, 1.0, (0.0, 0.0), z_hit=0.5, z_rand=0.5,
        ...                              sigma_hit=0.2, max_dist=2.0, range_max=30.0)
        >>> f.distance[2].tolist()
        [2.0, 1.0, 0.0, 1.0, 2.0]
        """
        occ = np.asarray(occupied, dtype=np.bool_)
        d = ndimage.distance_transform_edt(~occ) * resolution if occ.any() else np.full(occ.shape, max_dist)
        distance = np.minimum(np.asarray(d, dtype=np.float64), max_dist)
        z_rand_mult = z_rand / range_max

        def cube(z: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
            pz = z_hit * np.exp(-(z * z) / (2.0 * sigma_hit**2)) + z_rand_mult
            cubed: npt.NDArray[np.float64] = pz**3
            return cubed

        score = cube(distance).astype(np.float32)
        outside = float(cube(np.array(max_dist)))
        return cls(float(resolution), (float(origin[0]), float(origin[1])), distance, score, outside)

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
            self.score,
            self.resolution,
            self.origin[0],
            self.origin[1],
            self.outside,
            out,
        )
        return out


@numba.njit(cache=True, nogil=True, fastmath=True)
def _weigh(
    particles: np.ndarray,
    bx: np.ndarray,
    by: np.ndarray,
    score: np.ndarray,
    resolution: float,
    ox: float,
    oy: float,
    outside: float,
    out: np.ndarray,
) -> None:  # pragma: no cover - compiled
    height, width = score.shape
    inv = 1.0 / resolution
    for i in range(particles.shape[0]):
        x = particles[i, 0]
        y = particles[i, 1]
        c = math.cos(particles[i, 2])
        s = math.sin(particles[i, 2])
        p = 1.0
        for k in range(bx.shape[0]):
            # endpoint of beam k in the sensor frame (bx, by), rotated and shifted into the map
            gx = (x + c * bx[k] - s * by[k] - ox) * inv
            gy = (y + s * bx[k] + c * by[k] - oy) * inv
            if gx >= 0.0 and gy >= 0.0 and gx < width and gy < height:
                p += score[int(gy), int(gx)]
            else:
                p += outside
        out[i] = p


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
