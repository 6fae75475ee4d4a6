"""Simulated odometry with the standard odometry-noise model (Thrun et al., *Probabilistic Robotics*, §5.4).

Each true motion between two poses is split into a first rotation, a translation and a second
rotation; each part is corrupted by zero-mean Gaussian noise whose standard deviation grows with
the motion (Nav2 AMCL's ``DifferentialMotionModel`` form)::

    sd(rot1)  = sqrt(alpha1 * rot1² + alpha2 * trans²)
    sd(trans) = sqrt(alpha3 * trans² + alpha4 * (rot1² + rot2²))
    sd(rot2)  = sqrt(alpha1 * rot2² + alpha2 * trans²)

and the noisy increments are accumulated into the odometry frame. ``OdometryConfig()`` is wheel
odometry with Nav2's defaults (all alphas 0.2); ``OdometryConfig.fused()`` stands for the T265
tracking camera fused with the wheels, whose drift is far smaller.

The pose helpers (``compose``, ``inverse``, ``relative``) work on ``(3,)`` poses
``(x [m], y [m], theta [rad])``; AMCL's map→odom correction is ``compose(estimate, inverse(odom))``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

__all__ = ["Odometry", "OdometryConfig", "compose", "inverse", "relative", "wrap_angle"]


def wrap_angle(a: float) -> float:
    """``a [rad]`` wrapped into ``[-pi, pi)``.

    >>> from birs_core.navigation.odometry import wrap_angle
    >>> round(wrap_angle(3.5 * 3.141592653589793), 6)
    -1.570796
    """
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def compose(a: npt.NDArray[np.float64], b: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """The pose ``a ⊕ b``: ``b`` expressed in ``a``'s frame, taken to ``a``'s parent frame. ``(3,)``.

    >>> import numpy as np
    >>> from birs_core.navigation.odometry import compose
    >>> compose(np.array([1.0, 0.0, np.pi / 2]), np.array([1.0, 0.0, 0.0])).round(6).tolist()
    [1.0, 1.0, 1.570796]
    """
    c, s = math.cos(a[2]), math.sin(a[2])
    return np.array([a[0] + c * b[0] - s * b[1], a[1] + s * b[0] + c * b[1], wrap_angle(a[2] + b[2])])


def inverse(a: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """The pose ``⊖a`` with ``compose(a, inverse(a)) == 0``. ``(3,)``."""
    c, s = math.cos(a[2]), math.sin(a[2])
    return np.array([-c * a[0] - s * a[1], s * a[0] - c * a[1], wrap_angle(-a[2])])


def relative(a: npt.NDArray[np.float64], b: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """``b`` seen from ``a``: ``compose(inverse(a), b)``. ``(3,)``."""
    return compose(inverse(a), b)


@dataclass(frozen=True, slots=True)
class OdometryConfig:
    """Noise of the odometry source, Nav2 AMCL's names and defaults."""

    alpha1: float = 0.2  # rotation noise from rotation [-]
    alpha2: float = 0.2  # rotation noise from translation [rad²/m²]
    alpha3: float = 0.2  # translation noise from translation [-]
    alpha4: float = 0.2  # translation noise from rotation [m²/rad²]

    def __post_init__(self) -> None:
        for name in ("alpha1", "alpha2", "alpha3", "alpha4"):
            value = getattr(self, name)
            if not (value >= 0.0 and math.isfinite(value)):
                raise ValueError(f"OdometryConfig.{name} must be a finite number >= 0")

    @classmethod
    def fused(cls) -> OdometryConfig:
        """Wheel odometry fused with the T265 tracking camera: a tenth of the wheels' deviation."""
        return cls(alpha1=0.002, alpha2=0.002, alpha3=0.002, alpha4=0.002)


class Odometry:
    """Accumulates noisy odometry from successive true poses; the odometry frame starts at the first."""

    def __init__(self, true_pose: npt.ArrayLike, config: OdometryConfig | None = None) -> None:
        self.config = config or OdometryConfig()
        self._last_true = np.asarray(true_pose, dtype=np.float64).reshape(3).copy()
        self.pose = np.zeros(3)  # odometry pose in the odometry frame [m, m, rad]
        self.variance = np.zeros(3)  # (3,) the pose's accumulated error variance: x, y [m²], theta [rad²]

    def update(self, true_pose: npt.ArrayLike, rng: np.random.Generator) -> npt.NDArray[np.float64]:
        """Move with the robot to ``true_pose`` ``(3,)``; returns the new odometry pose ``(3,)``."""
        now = np.asarray(true_pose, dtype=np.float64).reshape(3)
        prev = self._last_true
        dx, dy = float(now[0] - prev[0]), float(now[1] - prev[1])
        trans = math.hypot(dx, dy)
        dtheta = wrap_angle(float(now[2] - prev[2]))
        if trans < 1e-9 and abs(dtheta) < 1e-12:
            return self.pose
        # a backward move is a translation with the heading it was driven in, not a half turn
        rot1 = wrap_angle(math.atan2(dy, dx) - float(prev[2])) if trans > 1e-6 else 0.0
        backwards = abs(rot1) > math.pi / 2.0
        if backwards:
            rot1 = wrap_angle(rot1 - math.pi)
            trans = -trans
        rot2 = wrap_angle(dtheta - rot1)
        c = self.config
        n = rng.standard_normal(3)
        sd_rot1 = math.sqrt(c.alpha1 * rot1 * rot1 + c.alpha2 * trans * trans)
        sd_trans = math.sqrt(c.alpha3 * trans * trans + c.alpha4 * (rot1 * rot1 + rot2 * rot2))
        sd_rot2 = math.sqrt(c.alpha1 * rot2 * rot2 + c.alpha2 * trans * trans)
        # first-order growth of the drift, for the covariance a driver reports: the heading's
        # variance adds up, and the position's takes the translation's plus the heading's swept sideways
        var_theta = float(self.variance[2]) + sd_rot1 * sd_rot1 + sd_rot2 * sd_rot2
        var_xy = float(self.variance[0]) + sd_trans * sd_trans + trans * trans * var_theta
        self.variance = np.array([var_xy, var_xy, var_theta])
        rot1_hat = rot1 + sd_rot1 * float(n[0])
        trans_hat = trans + sd_trans * float(n[1])
        rot2_hat = rot2 + sd_rot2 * float(n[2])
        th = float(self.pose[2])
        self.pose = np.array(
            [
                self.pose[0] + trans_hat * math.cos(th + rot1_hat),
                self.pose[1] + trans_hat * math.sin(th + rot1_hat),
                wrap_angle(th + rot1_hat + rot2_hat),
            ]
        )
        self._last_true = now.copy()
        return self.pose

    def twist_variance(self, v: float, w: float) -> npt.NDArray[np.float64]:
        """The variance of the measured speeds at ``v`` [m/s], ``w`` [rad/s]: ``(3,)`` over v [m²/s²],
        lateral speed (none: a differential drive) and w [rad²/s²].

        The model's deviations per step divided by the step: ``sd(v) = sqrt(alpha3 v² + alpha4 w²)``,
        ``sd(w) = sqrt(alpha1 w² + alpha2 v²)``, whatever the period.
        """
        c = self.config
        return np.array([c.alpha3 * v * v + c.alpha4 * w * w, 0.0, c.alpha1 * w * w + c.alpha2 * v * v])

    def reset_truth(self, true_pose: npt.ArrayLike) -> None:
        """Forget the last true pose (after a teleport: the wheels did not see that move)."""
        self._last_true = np.asarray(true_pose, dtype=np.float64).reshape(3).copy()
