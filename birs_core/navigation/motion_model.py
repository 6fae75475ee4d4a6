"""The odometry motion model of the particle filter, applied to every particle at once.

Thrun, Burgard & Fox, *Probabilistic Robotics* (2005), table 5.6 ``sample_motion_model_odometry``:
the odometry delta between two poses is split into a rotation, a translation and a second
rotation, each perturbed by Gaussian noise whose variance grows with the motion (alpha1: rotation
from rotation, alpha2: rotation from translation, alpha3: translation from translation, alpha4:
translation from rotation). As Nav2's ``DifferentialMotionModel``, the rotation noise is taken
from the smaller of the turn and the turn minus pi, so driving backwards is not mistaken for two
half turns, and the first rotation is dropped below 1 cm of travel.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

__all__ = ["angle_diff", "sample_odometry", "wrap_angle"]

_MIN_TRANSLATION = 0.01  # below this the heading of the translation is noise [m] (Nav2)


def wrap_angle(a: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """Angles [rad] wrapped to ``[-pi, pi)``, same shape.

    >>> wrap_angle([3 * np.pi / 2, -np.pi]).round(4).tolist()
    [-1.5708, -3.1416]
    """
    x = np.asarray(a, dtype=np.float64)
    wrapped: npt.NDArray[np.float64] = (x + np.pi) % (2.0 * np.pi) - np.pi
    return wrapped


def angle_diff(a: float, b: float) -> float:
    """``a - b`` [rad] wrapped to ``[-pi, pi)``.

    >>> round(angle_diff(0.1, 2 * np.pi), 4)
    0.1
    """
    return float((a - b + math.pi) % (2.0 * math.pi) - math.pi)


def sample_odometry(
    particles: npt.NDArray[np.float64],
    odom_old: npt.ArrayLike,
    odom_new: npt.ArrayLike,
    alphas: tuple[float, float, float, float],
    rng: np.random.Generator,
) -> npt.NDArray[np.float64]:
    """Particles ``(N, 3)`` moved by the odometry delta from ``odom_old`` to ``odom_new`` (both ``(3,)``).

    Poses are ``[x, y, yaw]`` ([m], [m], [rad]); returns a new ``(N, 3)`` array with yaw wrapped.
    Draws ``3 N`` normals from ``rng``.
    """
    o0 = np.asarray(odom_old, dtype=np.float64).reshape(3)
    o1 = np.asarray(odom_new, dtype=np.float64).reshape(3)
    a1, a2, a3, a4 = alphas
    dx, dy = o1[0] - o0[0], o1[1] - o0[1]
    trans = math.hypot(dx, dy)
    rot1 = angle_diff(math.atan2(dy, dx), o0[2]) if trans >= _MIN_TRANSLATION else 0.0
    rot2 = angle_diff(angle_diff(o1[2], o0[2]), rot1)
    rot1_n = min(abs(rot1), abs(angle_diff(rot1, math.pi)))
    rot2_n = min(abs(rot2), abs(angle_diff(rot2, math.pi)))
    sd = np.array(
        [
            math.sqrt(a1 * rot1_n**2 + a2 * trans**2),
            math.sqrt(a3 * trans**2 + a4 * rot1_n**2 + a4 * rot2_n**2),
            math.sqrt(a1 * rot2_n**2 + a2 * trans**2),
        ]
    )
    n = particles.shape[0]
    eps = rng.standard_normal((3, n)) * sd[:, None]
    rot1_hat = rot1 - eps[0]
    trans_hat = trans - eps[1]
    rot2_hat = rot2 - eps[2]
    heading = particles[:, 2] + rot1_hat
    out = np.empty_like(particles)
    out[:, 0] = particles[:, 0] + trans_hat * np.cos(heading)
    out[:, 1] = particles[:, 1] + trans_hat * np.sin(heading)
    out[:, 2] = wrap_angle(heading + rot2_hat)
    return out
