"""Resampling of the particle filter: low-variance selection and the KLD-adaptive sample count.

Low-variance (systematic) resampling: Thrun, Burgard & Fox, *Probabilistic Robotics* (2005),
table 4.4. KLD sampling: Fox (2003), "Adapting the Sample Size in Particle Filters Through
KLD-Sampling", IJRR 22(12): draw until the sample count exceeds the bound

    n(k) = (k - 1) / (2 eps) * (1 - 2 / (9 (k - 1)) + sqrt(2 / (9 (k - 1))) z) ** 3

for the ``k`` histogram bins the samples occupy so far, ``eps`` the allowed Kullback-Leibler error
(Nav2 ``pf_err``) and ``z`` the upper ``pf_z`` quantile of the standard normal. The sequential rule
is evaluated for every prefix of the candidate samples at once (``np.unique`` finds where each bin
first appears), so the count is exactly the one the sequential loop of Nav2's ``pf.c`` would stop at.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt
from scipy.special import ndtri

__all__ = ["bin_keys", "kld_count", "kld_limit", "low_variance_indices"]


def low_variance_indices(weights: npt.ArrayLike, m: int, rng: np.random.Generator) -> npt.NDArray[np.int64]:
    """``m`` indices ``(m,)`` drawn in proportion to ``weights (N,)`` with one uniform number.

    >>> low_variance_indices([0.0, 1.0, 0.0], 4, np.random.default_rng(0)).tolist()
    [1, 1, 1, 1]
    """
    w = np.asarray(weights, dtype=np.float64)
    cum = np.cumsum(w)
    cum /= cum[-1]
    u = (rng.random() + np.arange(m)) / m
    idx: npt.NDArray[np.int64] = np.minimum(np.searchsorted(cum, u, side="right"), w.shape[0] - 1)
    return idx.astype(np.int64)


def bin_keys(
    poses: npt.NDArray[np.float64], size_xy: tuple[float, float], size_yaw: float
) -> npt.NDArray[np.int64]:
    """One integer key ``(N,)`` per pose ``(N, 3)``: the histogram bin it falls in.

    >>> k = bin_keys(np.array([[0.1, 0.1, 0.0], [0.4, 0.2, 0.05], [0.6, 0.1, 0.0]]), (0.5, 0.5), 0.1)
    >>> bool(k[0] == k[1]), bool(k[0] == k[2])
    (True, False)
    """
    ix = np.floor(poses[:, 0] / size_xy[0]).astype(np.int64)
    iy = np.floor(poses[:, 1] / size_xy[1]).astype(np.int64)
    it = np.floor(poses[:, 2] / size_yaw).astype(np.int64)
    # 21 bits per axis, offset to be non-negative: unique for |index| < 2**20
    off = 1 << 20
    keys: npt.NDArray[np.int64] = ((ix + off) << 42) | ((iy + off) << 21) | (it + off)
    return keys - ((off << 42) | (off << 21) | off)


def kld_limit(k: npt.ArrayLike, pf_err: float, pf_z: float) -> npt.NDArray[np.float64]:
    """Fox's bound ``n(k)`` ``(same shape as k)`` on the samples needed for ``k`` occupied bins.

    ``pf_z`` is the probability that the error stays below ``pf_err``; ``k <= 1`` gives infinity.

    >>> kld_limit([1, 2, 11], 0.05, 0.99).round(1).tolist()
    [inf, 65.9, 232.4]
    """
    kk = np.asarray(k, dtype=np.float64)
    z = float(ndtri(pf_z))
    km1 = np.maximum(kk - 1.0, 1.0)
    b = 2.0 / (9.0 * km1)
    x = 1.0 - b + np.sqrt(b) * z
    n: npt.NDArray[np.float64] = np.where(kk > 1.0, km1 / (2.0 * pf_err) * x**3, math.inf)
    return n


def kld_count(keys: npt.NDArray[np.int64], min_n: int, max_n: int, pf_err: float, pf_z: float) -> int:
    """How many of the candidate samples, taken in order, KLD sampling keeps (``min_n``..``max_n``).

    ``keys`` ``(M,)`` are the candidates' bins; the count is the first ``n`` that exceeds the bound
    (clamped to ``[min_n, max_n]``) for the bins of the first ``n`` candidates, as in Nav2's loop.

    Two bins need 66 samples, counted from where the second bin first appears:

    >>> kld_count(np.tile([0, 1], 200), 5, 400, 0.05, 0.99)
    66
    >>> kld_count(np.repeat([0, 1], 200), 5, 400, 0.05, 0.99)
    201
    >>> kld_count(np.arange(50), 5, 40, 0.05, 0.99)
    40
    """
    m = min(int(keys.shape[0]), max_n)
    if m == 0:
        return 0
    _, first = np.unique(keys[:m], return_index=True)
    new_bin = np.zeros(m, np.int64)
    new_bin[first] = 1
    k = np.cumsum(new_bin)
    limit = np.clip(kld_limit(k, pf_err, pf_z), min_n, max_n)
    n = np.arange(1, m + 1)
    exceeded = n > limit
    return int(np.argmax(exceeded)) + 1 if exceeded.any() else m
