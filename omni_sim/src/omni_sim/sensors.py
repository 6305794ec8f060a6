"""The simulated sensors on the robot: lidar, IMU and camera (pybullet queries, no rospy).

Each is built from its fixed frame in base_link (4x4, from the URDF) and the simulator's
parameters, and reads the base_link state the simulator passes in: position ``pos`` [m] and
rotation ``rot`` (3x3, world <- base_link), with the linear ``v`` [m/s] and angular ``w``
[rad/s] velocity in the world. Noise is drawn from the ``rng`` of the call, so one generator
shared in a fixed call order gives repeatable runs. Units SI (m, s, rad).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pybullet as p

from omni_sim.params import SimParams
from omni_sim.rigid3d import cross, quaternion_from_matrix, rotation_vector_matrix

GRAVITY = 9.81                       # [m/s^2]


@dataclass(frozen=True)
class ImuSample:
    quaternion: np.ndarray           # sensor_imu in the world (x, y, z, w)
    angular_velocity: np.ndarray     # [rad/s] in sensor_imu
    linear_acceleration: np.ndarray  # specific force [m/s^2] in sensor_imu (+g up at rest)


class Lidar:
    """A planar scanner at sensor_lidar casting ``scan_beams`` rays with pybullet."""

    def __init__(self, base_to_lidar: np.ndarray, params: SimParams, cid: int, robot: int):
        self.base_to_lidar = base_to_lidar
        self.params = params
        self.cid = cid
        self.robot = robot
        self.own_bodies = [robot]        # bodies the rays pass through (the robot's hull too)
        n = params.scan_beams
        ang = -np.pi + np.arange(n) * (2.0 * np.pi / n)
        self._dirs = np.stack([np.cos(ang), np.sin(ang), np.zeros_like(ang)], axis=1)

    def scan(self, pos, rot, rng: np.random.Generator) -> np.ndarray:
        """Ranges [m] of ``scan_beams`` beams from -pi (inclusive) at 2 pi / n steps, in
        sensor_lidar; ``inf`` where nothing is within [range_min, range_max]. Rays start at
        range_min from the lidar, and hits on the robot itself count as no hit."""
        prm = self.params
        t = self.base_to_lidar
        origin = pos + rot @ t[:3, 3]
        dirs = self._dirs @ (rot @ t[:3, :3]).T
        start = origin + prm.range_min * dirs
        end = origin + prm.range_max * dirs
        hits = p.rayTestBatch(start.tolist(), end.tolist(), physicsClientId=self.cid)
        frac = np.array([h[2] for h in hits])
        body = np.array([h[0] for h in hits])
        hit = (body >= 0) & ~np.isin(body, self.own_bodies) & (frac < 1.0)
        ranges = np.full(prm.scan_beams, np.inf)
        r = prm.range_min + frac[hit] * (prm.range_max - prm.range_min)
        r = r + rng.normal(0.0, prm.range_noise, size=r.shape)
        ranges[hit] = np.clip(r, prm.range_min, prm.range_max)
        return ranges


class Imu:
    """An IMU at sensor_imu: noisy orientation, body rates and specific force, the last from the
    finite difference of the IMU point's velocity since the previous sample."""

    def __init__(self, base_to_imu: np.ndarray, params: SimParams):
        self.base_to_imu = base_to_imu
        self.params = params
        self._prev_velocity: np.ndarray | None = None
        self._prev_time = 0.0                       # sim time [s] of the previous sample

    def reset(self, time_back: bool) -> None:
        """Forget the previous velocity (the next sample reads zero acceleration); with
        ``time_back``, sim time starts again from 0."""
        self._prev_velocity = None
        if time_back:
            self._prev_time = 0.0

    def sample(self, time: float, pos, rot, v, w, rng: np.random.Generator) -> ImuSample:
        prm = self.params
        t_imu = self.base_to_imu
        r_imu = rot @ t_imu[:3, :3]
        v_imu = v + cross(w, rot @ t_imu[:3, 3])
        dt = time - self._prev_time
        if self._prev_velocity is None or dt <= 0.0:
            acc = np.zeros(3)
        else:
            acc = (v_imu - self._prev_velocity) / dt
        self._prev_velocity, self._prev_time = v_imu, time
        f_body = r_imu.T @ (acc + np.array([0.0, 0.0, GRAVITY]))
        w_body = r_imu.T @ w
        noise = rng.normal(size=9)
        r_noisy = r_imu @ rotation_vector_matrix(noise[:3] * prm.imu_orientation_noise)
        return ImuSample(quaternion_from_matrix(r_noisy),
                         w_body + noise[3:6] * prm.imu_gyro_noise,
                         f_body + noise[6:9] * prm.imu_accel_noise)


class Camera:
    """A pinhole RGB camera at sensor_cam looking along its +x (pybullet's TINY renderer)."""

    def __init__(self, base_to_camera: np.ndarray, params: SimParams, cid: int):
        self.base_to_camera = base_to_camera
        self.params = params
        self.cid = cid

    def image(self, pos, rot) -> np.ndarray:
        """(H, W, 3) uint8 RGB."""
        prm = self.params
        t = self.base_to_camera
        eye = pos + rot @ t[:3, 3]
        r_c = rot @ t[:3, :3]
        target = eye + r_c[:, 0]
        aspect = prm.camera_width / prm.camera_height
        vfov = 2.0 * np.arctan(np.tan(prm.camera_hfov / 2.0) / aspect)
        view = p.computeViewMatrix(eye.tolist(), target.tolist(), r_c[:, 2].tolist())
        proj = p.computeProjectionMatrixFOV(np.degrees(vfov), aspect, 0.02, 30.0)
        _, _, rgba, _, _ = p.getCameraImage(prm.camera_width, prm.camera_height, view, proj,
                                            renderer=p.ER_TINY_RENDERER,
                                            physicsClientId=self.cid)
        img = np.asarray(rgba, dtype=np.uint8).reshape(prm.camera_height, prm.camera_width, 4)
        return img[:, :, :3]

    def matrix(self) -> np.ndarray:
        """3x3 pinhole intrinsics [px] matching :meth:`image`."""
        prm = self.params
        fx = prm.camera_width / 2.0 / np.tan(prm.camera_hfov / 2.0)
        return np.array([[fx, 0.0, prm.camera_width / 2.0], [0.0, fx, prm.camera_height / 2.0],
                         [0.0, 0.0, 1.0]])
