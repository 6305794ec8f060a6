"""Odometry motion models of ROS amcl, one class per ``odom_model_type``.

Each model moves particles (an (N, 3) array of x [m], y [m], theta [rad] in the map frame) by the
odometry increment between two odometry poses (x, y, theta in the odom frame), with noise drawn
from the caller's ``np.random.Generator``. The alphas keep ROS's meanings:

- alpha1: rotation noise from rotation, alpha2: rotation noise from translation,
- alpha3: translation noise from translation, alpha4: translation noise from rotation,
- alpha5: strafe (sideways) noise from translation (omni models only).

``diff`` is Probabilistic Robotics' sample_motion_model_odometry (table 5.6) as ROS amcl has it:
the noise terms ``alpha * delta^2`` are used as *standard deviations*. ``diff-corrected`` uses
them as variances, as the book does (standard deviation = sqrt). ``omni`` and ``omni-corrected``
are ROS's holonomic model (translation along the bearing of the motion, strafe across it, rotation)
with the same difference between the two. The "corrected" models are the right ones; the others
exist so that the report's parameter files behave as they did.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from omni_common.se2 import transform_points, wrap_angle

_MIN_TRANS_FOR_BEARING = 0.01  # [m] below this the heading of the motion is not defined (ROS)


def _increment(old_odom, new_odom):
    """(old pose, dx [m], dy [m], wrapped dtheta [rad], translation [m]) in the odom frame."""
    old = np.asarray(old_odom, dtype=float)
    new = np.asarray(new_odom, dtype=float)
    dx, dy = new[0] - old[0], new[1] - old[1]
    return old, dx, dy, float(wrap_angle(new[2] - old[2])), float(np.hypot(dx, dy))


@dataclass(frozen=True)
class MotionModel:
    """Base of the odometry motion models; ``alphas`` = (alpha1, ..., alpha5)."""

    alphas: tuple[float, float, float, float, float] = (0.2, 0.2, 0.2, 0.2, 0.2)

    def sample(self, poses: np.ndarray, old_odom, new_odom,
               rng: np.random.Generator) -> np.ndarray:
        """Return new (N, 3) particle poses after the odometry moved from old_odom to new_odom."""
        raise NotImplementedError

    def _spread(self, variance: np.ndarray | float) -> np.ndarray | float:
        """The standard deviation from an ``alpha * delta^2`` noise term (ROS or corrected)."""
        raise NotImplementedError


class _DiffBase(MotionModel):
    """rot1 - trans - rot2 decomposition of sample_motion_model_odometry."""

    def sample(self, poses, old_odom, new_odom, rng):
        a1, a2, a3, a4, _ = self.alphas
        old, dx, dy, dth, trans = _increment(old_odom, new_odom)
        rot1 = 0.0 if trans < _MIN_TRANS_FOR_BEARING else wrap_angle(np.arctan2(dy, dx) - old[2])
        rot2 = wrap_angle(dth - rot1)
        # Driving backwards is not a half-turn: the noise uses the smaller of rot and rot - pi.
        rot1_n = min(abs(rot1), abs(wrap_angle(rot1 - np.pi)))
        rot2_n = min(abs(rot2), abs(wrap_angle(rot2 - np.pi)))
        n = len(poses)
        rot1_hat = rot1 - rng.normal(0.0, self._spread(a1 * rot1_n ** 2 + a2 * trans ** 2), n)
        trans_hat = trans - rng.normal(
            0.0, self._spread(a3 * trans ** 2 + a4 * rot1_n ** 2 + a4 * rot2_n ** 2), n)
        rot2_hat = rot2 - rng.normal(0.0, self._spread(a1 * rot2_n ** 2 + a2 * trans ** 2), n)
        out = np.empty_like(poses, dtype=float)
        heading = poses[:, 2] + rot1_hat
        out[:, 0] = poses[:, 0] + trans_hat * np.cos(heading)
        out[:, 1] = poses[:, 1] + trans_hat * np.sin(heading)
        out[:, 2] = wrap_angle(poses[:, 2] + rot1_hat + rot2_hat)
        return out


class _OmniBase(MotionModel):
    """Translation along the motion's bearing, strafe across it, and rotation, each noisy."""

    def sample(self, poses, old_odom, new_odom, rng):
        a1, a2, a3, a4, a5 = self.alphas
        old, dx, dy, rot, trans = _increment(old_odom, new_odom)
        n = len(poses)
        trans_hat = trans + rng.normal(0.0, self._spread(a3 * trans ** 2 + a1 * rot ** 2), n)
        rot_hat = rot + rng.normal(0.0, self._spread(a4 * rot ** 2 + a2 * trans ** 2), n)
        strafe_hat = rng.normal(0.0, self._spread(a1 * rot ** 2 + a5 * trans ** 2), n)
        # Bearing of the motion in the robot frame, carried over to each particle's heading.
        bearing = poses[:, 2] + (np.arctan2(dy, dx) - old[2])
        moving = np.stack([poses[:, 0], poses[:, 1], bearing], axis=1)
        out = np.empty_like(poses, dtype=float)
        out[:, :2] = transform_points(moving, np.stack([trans_hat, -strafe_hat], axis=1))
        out[:, 2] = wrap_angle(poses[:, 2] + rot_hat)
        return out


class _RosSpread:
    """ROS amcl's original models: the noise term is used directly as the standard deviation."""

    def _spread(self, variance):
        return variance


class _CorrectedSpread:
    """The corrected models: the noise term is a variance."""

    def _spread(self, variance):
        return np.sqrt(variance)


class DiffMotionModel(_RosSpread, _DiffBase):
    """``odom_model_type: diff`` (ROS's original differential model)."""


class DiffCorrectedMotionModel(_CorrectedSpread, _DiffBase):
    """``odom_model_type: diff-corrected`` (Probabilistic Robotics, table 5.6)."""


class OmniMotionModel(_RosSpread, _OmniBase):
    """``odom_model_type: omni`` (ROS's original holonomic model)."""


class OmniCorrectedMotionModel(_CorrectedSpread, _OmniBase):
    """``odom_model_type: omni-corrected``."""


MOTION_MODELS = {
    "diff": DiffMotionModel,
    "diff-corrected": DiffCorrectedMotionModel,
    "omni": OmniMotionModel,
    "omni-corrected": OmniCorrectedMotionModel,
}


def make_motion_model(odom_model_type: str, alphas) -> MotionModel:
    """The model class for an ``odom_model_type`` name, built with ``alphas`` (5 values)."""
    if odom_model_type not in MOTION_MODELS:
        raise ValueError(f"odom_model_type {odom_model_type!r} not one of {list(MOTION_MODELS)}")
    return MOTION_MODELS[odom_model_type](alphas=tuple(float(a) for a in alphas))
