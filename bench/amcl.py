"""Benchmark: one AMCL update (motion, laser model, KLD resampling) at 2000 particles x 60 beams.

Baseline, measured in the same run: a straightforward numpy implementation of the same model,
written here — the odometry motion model on ``(N, 3)`` arrays, the likelihood field evaluated as
``(N, K)`` arrays of beam endpoints with the Gaussian computed per endpoint, systematic
resampling by ``searchsorted`` and the KLD count over bins found with ``np.unique``. BIRS's
:class:`~birs_core.navigation.amcl.Amcl` precomputes each cell's nearest obstacle and a table of
the beam term and weighs all particles in one compiled pass. Both use the laser model the
simulation runs, Nav2's ``likelihood_field_prob`` (the product over beams) with the distance from
each endpoint to the nearest occupied cell's square. The map is a 40 m x 24 m floor at 0.05 m (the sample building's
size) with rooms; the particle count is held at 2000 (``min_particles = max_particles``).

    python bench/amcl.py [--repeat 200] [--seed 0]
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np
import numpy.typing as npt
from scipy import ndimage
from scipy.special import ndtri

from birs_core.navigation.amcl import Amcl, AmclConfig
from birs_core.navigation.lidar import LidarConfig, beam_angles, scan
from birs_core.navigation.likelihood_field import beam_subset

RES = 0.05  # [m]


def floor_map() -> npt.NDArray[np.bool_]:
    """``(480, 800) bool`` occupancy: outer walls, a corridor and rooms with doors."""
    occ = np.zeros((480, 800), bool)
    occ[:6] = occ[-6:] = True
    occ[:, :6] = occ[:, -6:] = True
    occ[200:203, :] = True  # corridor walls at y = 10 m and 13 m
    occ[260:263, :] = True
    for x in range(120, 800, 140):  # partitions every 7 m
        occ[:200, x : x + 3] = True
        occ[263:, x : x + 3] = True
    for x in range(40, 780, 140):  # doors
        occ[200:203, x : x + 18] = False
        occ[260:263, x + 60 : x + 78] = False
    return occ


class NumpyAmcl:
    """The same filter as :class:`Amcl`, written the straightforward way with numpy arrays."""

    def __init__(self, occ: npt.NDArray[np.bool_], config: AmclConfig, rng: np.random.Generator) -> None:
        self.c = config
        self.rng = rng
        self.nearest = ndimage.distance_transform_edt(~occ, return_distances=False, return_indices=True)
        self.free = np.flatnonzero(~occ)
        self.w_slow = self.w_fast = 0.0

    def likelihood(
        self, p: npt.NDArray[np.float64], r: npt.NDArray[np.float64], a: npt.NDArray[np.float64]
    ) -> npt.NDArray[np.float64]:
        """``(N,)`` product over beams of ``z_hit N(d) + z_rand / range_max``, relative to a perfect scan."""
        c = self.c
        theta = p[:, 2:3] + a[None, :]
        gx = (p[:, 0:1] + r * np.cos(theta)) / RES  # (N, K) endpoints [cells]
        gy = (p[:, 1:2] + r * np.sin(theta)) / RES
        h, w = self.nearest.shape[1:]
        inside = (gx >= 0) & (gy >= 0) & (gx < w) & (gy < h)
        ix, iy = np.clip(gx.astype(np.int64), 0, w - 1), np.clip(gy.astype(np.int64), 0, h - 1)
        dx = np.maximum(np.abs(gx - (self.nearest[1][iy, ix] + 0.5)) - 0.5, 0.0)
        dy = np.maximum(np.abs(gy - (self.nearest[0][iy, ix] + 0.5)) - 0.5, 0.0)
        z = np.where(
            inside,
            np.minimum(np.hypot(dx, dy) * RES, c.laser_likelihood_max_dist),
            c.laser_likelihood_max_dist,
        )
        z_rand = c.laser_z_rand / c.laser_max_range
        pz = c.laser_z_hit * np.exp(-(z**2) / (2 * c.laser_sigma_hit**2)) + z_rand
        return np.exp(np.sum(np.log(pz / (c.laser_z_hit + z_rand)), axis=1))

    def update(
        self,
        particles: npt.NDArray[np.float64],
        weights: npt.NDArray[np.float64],
        odom_old: npt.NDArray[np.float64],
        odom_new: npt.NDArray[np.float64],
        ranges: npt.NDArray[np.float64],
        angles: npt.NDArray[np.float64],
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        c = self.c
        # motion model (Thrun table 5.6)
        d = odom_new - odom_old
        trans = math.hypot(d[0], d[1])
        rot1 = math.atan2(d[1], d[0]) - odom_old[2] if trans >= 0.01 else 0.0
        rot1 = (rot1 + math.pi) % (2 * math.pi) - math.pi
        rot2 = (d[2] - rot1 + math.pi) % (2 * math.pi) - math.pi
        r1n = min(abs(rot1), abs((rot1 - math.pi + math.pi) % (2 * math.pi) - math.pi))
        r2n = min(abs(rot2), abs((rot2 - math.pi + math.pi) % (2 * math.pi) - math.pi))
        n = len(particles)
        rot1_hat = rot1 - self.rng.normal(0, math.sqrt(c.alpha1 * r1n**2 + c.alpha2 * trans**2), n)
        trans_hat = trans - self.rng.normal(
            0, math.sqrt(c.alpha3 * trans**2 + c.alpha4 * (r1n**2 + r2n**2)), n
        )
        rot2_hat = rot2 - self.rng.normal(0, math.sqrt(c.alpha1 * r2n**2 + c.alpha2 * trans**2), n)
        p = particles.copy()
        p[:, 0] += trans_hat * np.cos(p[:, 2] + rot1_hat)
        p[:, 1] += trans_hat * np.sin(p[:, 2] + rot1_hat)
        p[:, 2] = (p[:, 2] + rot1_hat + rot2_hat + math.pi) % (2 * math.pi) - math.pi
        r, a = beam_subset(ranges, angles, c.max_beams, c.laser_min_range, c.laser_max_range)
        likelihood = self.likelihood(p, r, a)
        w = self.nearest.shape[2]
        weighted = weights * likelihood
        total = weighted.sum()
        weights = weighted / total
        self.w_slow = (
            total if self.w_slow == 0 else self.w_slow + c.recovery_alpha_slow * (total - self.w_slow)
        )
        self.w_fast = (
            total if self.w_fast == 0 else self.w_fast + c.recovery_alpha_fast * (total - self.w_fast)
        )
        # systematic resampling of max_particles candidates, random injection, KLD count
        m = c.max_particles
        cum = np.cumsum(weights)
        idx = np.minimum(np.searchsorted(cum / cum[-1], (self.rng.random() + np.arange(m)) / m), n - 1)
        cand = p[idx[self.rng.permutation(m)]]
        w_diff = max(0.0, 1.0 - self.w_fast / self.w_slow)
        inject = self.rng.random(m) < w_diff
        if inject.any():
            cells = self.free[self.rng.integers(0, len(self.free), inject.sum())]
            cand[inject, 0] = (cells % w + 0.5) * RES
            cand[inject, 1] = (cells // w + 0.5) * RES
            cand[inject, 2] = self.rng.uniform(-math.pi, math.pi, inject.sum())
        bins = np.floor(cand / [c.bin_size_x, c.bin_size_y, c.bin_size_yaw]).astype(np.int64)
        _, first = np.unique(bins, axis=0, return_index=True)
        k = np.cumsum(np.isin(np.arange(m), first))
        km1 = np.maximum(k - 1, 1)
        b = 2 / (9 * km1)
        limit = np.where(k > 1, km1 / (2 * c.pf_err) * (1 - b + np.sqrt(b) * ndtri(c.pf_z)) ** 3, np.inf)
        over = np.arange(1, m + 1) > np.clip(limit, c.min_particles, c.max_particles)
        count = int(np.argmax(over)) + 1 if over.any() else m
        return cand[:count], np.full(count, 1.0 / count)


def main(repeat: int, seed: int) -> None:
    occ = floor_map()
    config = AmclConfig(min_particles=2000, max_particles=2000, laser_model_type="likelihood_field_prob")
    lidar = LidarConfig()
    angles = beam_angles(lidar)
    rng = np.random.default_rng(seed)
    truth = np.array([10.0, 11.5, 0.0])  # in the corridor
    # to and fro along the corridor, 0.3 m a step, so that every call passes update_min_d
    poses = [truth + np.array([0.3 * (k % 2), 0.0, 0.0]) for k in range(repeat + 2)]
    odoms = poses
    scans = [scan(occ, RES, (0.0, 0.0), p, lidar, rng) for p in poses]

    amcl = Amcl(occ, ~occ, RES, (0.0, 0.0), config, np.random.default_rng(seed))
    amcl.set_pose(truth, np.diag([0.2**2, 0.2**2, 0.1**2]))
    amcl.update(odoms[0], scans[0], angles)  # first scan; also compiles (or loads) the kernels
    ours = []
    for k in range(1, repeat + 1):
        t0 = time.perf_counter()
        amcl.update(odoms[k], scans[k], angles)
        ours.append(time.perf_counter() - t0)
    est, _ = amcl.estimate()
    err = math.hypot(est[0] - poses[repeat][0], est[1] - poses[repeat][1])

    base = NumpyAmcl(occ, config, np.random.default_rng(seed))
    particles = amcl.particles.copy()
    weights = np.full(len(particles), 1.0 / len(particles))
    theirs = []
    for k in range(1, repeat + 1):
        t0 = time.perf_counter()
        particles, weights = base.update(particles, weights, odoms[k - 1], odoms[k], scans[k], angles)
        theirs.append(time.perf_counter() - t0)

    # the same likelihood for the same particles and scan
    r, a = beam_subset(scans[1], angles, config.max_beams, config.laser_min_range, config.laser_max_range)
    ref = amcl.sensor.weigh(amcl.particles, r, a)
    gap = float(np.max(np.abs(ref - base.likelihood(np.asarray(amcl.particles), r, a)) / ref))

    t_base, t_ours = float(np.median(theirs)), float(np.median(ours))
    n, k = config.max_particles, config.max_beams
    print(f"AMCL update, {n} particles x {k} beams, {occ.shape[1]} x {occ.shape[0]} map, median of {repeat}")
    print(f"{'implementation':<26} {'time [ms]':>10} {'M particle-beams/s':>19} {'ratio':>7}")
    for label, t in (("numpy straightforward", t_base), ("birs Amcl.update", t_ours)):
        print(f"{label:<26} {t * 1e3:10.3f} {n * k / t / 1e6:19.1f} {t_base / t:7.2f}")
    print(f"ratio = baseline time / this time; goal < 2 ms. Likelihoods agree to {gap:.1e} (relative);")
    print(f"final position error of the tracked estimate {err:.3f} m")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=200)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    main(args.repeat, args.seed)
