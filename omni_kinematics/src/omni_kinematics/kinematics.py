"""n-wheel omni kinematics of the report's chapter 2, and the mapping to the URDF rim joints.

Body frame x_b forward, y_b left, z up (REP 103). Wheel i = 1..n sits at the position angle
g_i = (i - 1) theta + gamma about the robot centre, theta = 2 pi / n, at the contact radius R [m];
r [m] is the wheel radius. The report's inverse kinematics (its positive wheel spin drives the
contact point along (sin g_i, -cos g_i)) is

    w_i = (sin(g_i) vx - cos(g_i) vy - R wz) / r            [rad/s]

i.e. ``w = A @ (vx, vy, wz)`` with the Jacobian rows ``A_i = (sin g_i, -cos g_i, -R) / r``, and the
forward kinematics is the least-squares solution ``(vx, vy, wz) = pinv(A) @ w``.

The URDF rim joints spin the other way: a positive joint velocity drives the hub along
(-sin g, cos g), so ``w_joint = -w_i``. :class:`JointMapping` holds that sign and the joint order
(front_left, front_right, rear_left, rear_right) against the kinematic order (front_left at 45 deg,
rear_left 135, rear_right 225, front_right 315).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from omni_common.se2 import wrap_angle
from omni_description.geometry import load_geometry

# Order of the four wheels as ROS addresses them: joint names, controller topics, commands.
JOINT_ORDER = ('front_left', 'front_right', 'rear_left', 'rear_right')
# Sign from the report's wheel speed to the URDF rim joint velocity (see module docstring).
URDF_SIGN = -1.0


class OmniKinematics:
    """Inverse and forward kinematics of n omni wheels evenly spaced on a circle (report, ch. 2).

    Args:
        n: number of wheels (>= 3 for a holonomic base).
        gamma: position angle of wheel 1 from x_b [rad].
        R: distance from the robot centre to the wheel contact point [m].
        r: wheel radius [m].
    """

    def __init__(self, n: int, gamma: float, R: float, r: float):
        if int(n) != n or n < 3:
            raise ValueError(f'n must be an integer >= 3, got {n}')
        if not (np.isfinite(R) and R > 0.0):
            raise ValueError(f'R must be > 0 m, got {R}')
        if not (np.isfinite(r) and r > 0.0):
            raise ValueError(f'r must be > 0 m, got {r}')
        self.n = int(n)
        self.gamma = float(gamma)
        self.R = float(R)
        self.r = float(r)
        self.theta = 2.0 * np.pi / self.n
        self.wheel_angles = np.arange(self.n) * self.theta + self.gamma        # g_i [rad]
        self.jacobian = np.column_stack([np.sin(self.wheel_angles),
                                         -np.cos(self.wheel_angles),
                                         np.full(self.n, -self.R)]) / self.r   # A, (n, 3)
        self.jacobian.setflags(write=False)
        self.forward_matrix = np.linalg.pinv(self.jacobian)                   # A^+, (3, n)
        self.forward_matrix.setflags(write=False)

    def inverse(self, vx, vy, wz) -> np.ndarray:
        """Wheel speeds [rad/s] (report's sign) for a body twist (vx, vy [m/s], wz [rad/s]).

        Scalars give shape (n,); arrays broadcast and give shape (..., n).
        """
        twist = np.stack(np.broadcast_arrays(*(np.asarray(v, dtype=float)
                                               for v in (vx, vy, wz))), axis=-1)
        return self.inverse_twist(twist)

    def inverse_twist(self, twist) -> np.ndarray:
        """Wheel speeds [rad/s] for twists given as rows (..., 3) of (vx, vy, wz)."""
        return np.asarray(twist, dtype=float) @ self.jacobian.T

    def forward(self, w) -> np.ndarray:
        """Body twist (vx [m/s], vy [m/s], wz [rad/s]) from wheel speeds (..., n) [rad/s].

        The least-squares (pseudo-inverse) solution: exact when the wheels agree with a rigid
        motion, the best fit when they do not (slip, noise).
        """
        return np.asarray(w, dtype=float) @ self.forward_matrix.T

    @staticmethod
    def saturate(w, w_max: float) -> np.ndarray:
        """Scale all wheels of each row by ONE factor so that max |w_i| <= w_max [rad/s].

        The direction of the body twist (the ratio of vx : vy : wz) is kept; rows already within
        the limit are returned unchanged.
        """
        if not w_max > 0.0:
            raise ValueError(f'w_max must be > 0 rad/s, got {w_max}')
        w = np.asarray(w, dtype=float)
        peak = np.max(np.abs(w), axis=-1, keepdims=True)
        scale = np.minimum(1.0, w_max / np.maximum(peak, 1e-300))
        return w * scale


@dataclass(frozen=True)
class JointMapping:
    """Wheel speeds in kinematic order <-> URDF rim joint velocities in ``joint_names`` order.

    ``index[j]`` is the kinematic index of joint j, ``sign[j]`` the factor from the report's wheel
    speed to the joint velocity (-1 for the URDF of omni_car).
    """

    joint_names: tuple[str, ...]
    index: tuple[int, ...]
    sign: tuple[float, ...]

    @classmethod
    def for_wheels(cls, kinematic_names, joint_names=JOINT_ORDER, sign=URDF_SIGN):
        kinematic_names = list(kinematic_names)
        missing = [name for name in joint_names if name not in kinematic_names]
        if missing or len(joint_names) != len(kinematic_names):
            raise ValueError(f'wheel names {list(joint_names)} do not match the geometry '
                             f'{kinematic_names}')
        return cls(tuple(joint_names), tuple(kinematic_names.index(n) for n in joint_names),
                   tuple(float(sign) for _ in joint_names))

    @property
    def rim_joint_names(self) -> tuple[str, ...]:
        """URDF joint names, ``<wheel>_rim_joint``, in joint order."""
        return tuple(f'{name}_rim_joint' for name in self.joint_names)

    def to_joints(self, w_kinematic) -> np.ndarray:
        """Report-sign wheel speeds (..., n), kinematic order -> joint velocities, joint order."""
        w = np.asarray(w_kinematic, dtype=float)
        return w[..., list(self.index)] * np.asarray(self.sign)

    def from_joints(self, w_joint) -> np.ndarray:
        """Joint velocities (or position deltas) in joint order -> report-sign kinematic order."""
        w_joint = np.asarray(w_joint, dtype=float) * np.asarray(self.sign)
        out = np.empty_like(w_joint)
        out[..., list(self.index)] = w_joint
        return out


def from_geometry(geometry) -> tuple[OmniKinematics, JointMapping]:
    """Kinematics and joint mapping from the shared RobotGeometry (omni_description).

    ``geometry`` needs ``wheel_names`` and ``wheel_angles`` [rad] in kinematic order,
    ``contact_radius`` (R [m]) and ``wheel_radius`` (r [m]). The wheel angles must be evenly
    spaced counter-clockwise (the report's model); gamma is the first one.
    """
    angles = np.asarray(geometry.wheel_angles, dtype=float)
    n = len(angles)
    kin = OmniKinematics(n, float(angles[0]), geometry.contact_radius, geometry.wheel_radius)
    if np.max(np.abs(wrap_angle(angles - kin.wheel_angles))) > 1e-6:
        raise ValueError(f'wheel angles {np.degrees(angles).round(3).tolist()} deg are not evenly '
                         f'spaced by 360/{n} deg')
    return kin, JointMapping.for_wheels(geometry.wheel_names)


def default_drive() -> tuple[OmniKinematics, JointMapping]:
    """:func:`from_geometry` of the shared geometry of omni_car (omni_description)."""
    return from_geometry(load_geometry())
