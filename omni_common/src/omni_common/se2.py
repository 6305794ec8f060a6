"""Planar rigid motions (SE(2)) shared by every package of the workspace.

The one place where angles are wrapped and 2-D poses are composed, inverted and integrated.
Angles are in radians; poses are ``(x [m], y [m], theta [rad])`` in the frame the caller names.
Functions accept scalars or numpy arrays (broadcast over leading axes) unless noted.
"""
from __future__ import annotations

import math

import numpy as np


def wrap_angle(a):
    """Wrap an angle (or array of angles) to [-pi, pi)."""
    wrapped = (np.asarray(a, dtype=float) + np.pi) % (2.0 * np.pi) - np.pi
    return wrapped if np.ndim(a) else float(wrapped)


def compose(a, b):
    """a (+) b for pose arrays of shape (..., 3): b expressed in a's frame, result in a's parent."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    c, s = np.cos(a[..., 2]), np.sin(a[..., 2])
    return np.stack([a[..., 0] + c * b[..., 0] - s * b[..., 1],
                     a[..., 1] + s * b[..., 0] + c * b[..., 1],
                     wrap_angle(a[..., 2] + b[..., 2])], axis=-1)


def inverse(a):
    """The inverse pose (-)a for arrays of shape (..., 3)."""
    a = np.asarray(a, dtype=float)
    c, s = np.cos(a[..., 2]), np.sin(a[..., 2])
    return np.stack([-c * a[..., 0] - s * a[..., 1],
                     s * a[..., 0] - c * a[..., 1],
                     wrap_angle(-a[..., 2])], axis=-1)


def relative(a, b):
    """(-)a (+) b: pose b expressed in the frame of pose a."""
    return compose(inverse(a), b)


def exp_twist(vx, vy, wz, dt):
    """Displacement (dx, dy, dtheta) in the body frame after moving with a constant body twist.

    The exact SE(2) exponential of (vx [m/s], vy [m/s], wz [rad/s]) over ``dt`` [s]: the robot
    follows a circular arc, not an Euler step. Stable as wz -> 0 (series expansion).
    """
    vx, vy, wz = (np.asarray(v, dtype=float) for v in (vx, vy, wz))
    th = wz * dt
    small = np.abs(th) < 1e-6
    th_safe = np.where(small, 1.0, th)
    sin_over = np.where(small, 1.0 - th ** 2 / 6.0, np.sin(th_safe) / th_safe)
    one_minus_cos_over = np.where(small, th / 2.0 - th ** 3 / 24.0,
                                  (1.0 - np.cos(th_safe)) / th_safe)
    dx = (sin_over * vx - one_minus_cos_over * vy) * dt
    dy = (one_minus_cos_over * vx + sin_over * vy) * dt
    out = np.stack([dx, dy, th], axis=-1)
    return out if out.ndim > 1 else out.astype(float)


def transform_points(pose, points):
    """Points (..., 2) [m] given in the frame placed at ``pose`` (x, y, yaw) -> its parent frame.

    ``pose`` (3,) or (..., 3) broadcasts against ``points``: one pose and N points, N poses and
    one point, or N of each.
    """
    pose = np.asarray(pose, dtype=float)
    points = np.asarray(points, dtype=float)
    c, s = np.cos(pose[..., 2]), np.sin(pose[..., 2])
    return np.stack([pose[..., 0] + c * points[..., 0] - s * points[..., 1],
                     pose[..., 1] + s * points[..., 0] + c * points[..., 1]], axis=-1)


def inverse_transform_points(pose, points):
    """Points (..., 2) [m] in the parent frame -> the frame placed at ``pose`` (x, y, yaw).

    The inverse of :func:`transform_points`, with the same broadcasting.
    """
    pose = np.asarray(pose, dtype=float)
    c, s = np.cos(pose[..., 2]), np.sin(pose[..., 2])
    dx = np.asarray(points, dtype=float)[..., 0] - pose[..., 0]
    dy = np.asarray(points, dtype=float)[..., 1] - pose[..., 1]
    return np.stack([c * dx + s * dy, -s * dx + c * dy], axis=-1)


def beam_endpoints(pose, angles, ranges):
    """End points (B, 2) [m] in the parent frame of beams (bearing ``angles`` [rad] in the frame
    of ``pose`` (x, y, yaw), ``ranges`` [m]) cast from the pose's position."""
    pose = np.asarray(pose, dtype=float)
    a = pose[2] + np.asarray(angles)
    return pose[:2] + np.asarray(ranges)[:, None] * np.stack([np.cos(a), np.sin(a)], axis=1)


def yaw_from_quaternion(x: float, y: float, z: float, w: float) -> float:
    """Heading [rad] of a quaternion (rotation about z; roll and pitch ignored).

    The quaternion need not be normalised: every non-zero multiple gives the same heading (the
    components are first scaled by the largest, so huge values do not overflow). A zero
    quaternion gives 0; NaN gives NaN (callers check with ``quaternion_is_valid``).
    """
    m = max(abs(x), abs(y), abs(z), abs(w))
    if 0.0 < m < math.inf:
        x, y, z, w = x / m, y / m, z / m, w / m
    return float(np.arctan2(2.0 * (w * z + x * y), w * w + x * x - y * y - z * z))


def quaternion_from_yaw(theta: float) -> tuple[float, float, float, float]:
    """Quaternion (x, y, z, w) of a rotation by ``theta`` [rad] about z."""
    return 0.0, 0.0, float(np.sin(theta / 2.0)), float(np.cos(theta / 2.0))
