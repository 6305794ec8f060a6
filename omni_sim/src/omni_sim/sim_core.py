"""The pybullet world that stands in for Gazebo (no rospy).

:class:`OmniSim` builds the SDF world's primitives and the robot from its URDF text, steps the
physics at ``time_step`` and produces the sensor data as plain numpy values.

Wheel contact model (``reference/pybullet_omni.md``): each rim's collision is one sphere of the
wheel radius r on the wheel's mid-plane, with ``anisotropicFriction`` (1, 1, 0) in the rim frame:
full friction in the rim's plane (rolling direction and the normal force), none along the axle,
which is what the free rollers give. The mid-plane is where the rollers touch the ground, so the
contact radius R = 0.156 m of the shared geometry is the R of the kinematics. The rollers are
lumped into the rims (see ``robot_model``); their joint angles are integrated from the slip speed
along the axle of the roller that touches the ground.

Friction is pybullet's pyramid model (``enableConeFriction=0``), not its default cone: with the
cone, an anisotropic contact's grip depends on the robot's heading in the world (measured; the
likely mechanism is friction directions fixed in the world, then projected on the rim's plane),
and at a heading of 45 degrees (the X's axles along the world's axes) the robot does not move at
all from rest; at 40 degrees it reaches a third of a diagonal command's speed in 0.2 s. With the
pyramid, 3 s motions from rest land within 0.66-0.88 % at every heading
(``bench/drive_accuracy.py --yaws``).

Frames: world (the SDF's), base_footprint (floor, under base_link), base_link and the sensor
frames of the URDF. Units SI (m, s, rad).
"""
from __future__ import annotations

import os
import tempfile
from dataclasses import dataclass

import numpy as np
import pybullet as p

from omni_common.se2 import quaternion_from_yaw, wrap_angle
from omni_sim.params import SimParams
from omni_sim.robot_model import ROLLER_TAG, parse_urdf, simulation_urdf
from omni_sim.sdf_world import World

GRAVITY = 9.81                       # [m/s^2]
RIM_SUFFIX = '_rim_joint'
TURRET_JOINTS = ('joint_1_link', 'joint_2_link')
ROLLER_RADIUS = 0.010                # [m] roller radius at its middle (URDF r_roller)


@dataclass(frozen=True)
class GroundTruth:
    """base_footprint in the world: position [m], quaternion (x, y, z, w), twist in the body."""

    position: np.ndarray
    quaternion: np.ndarray
    linear_body: np.ndarray          # [m/s] in base_footprint
    angular_body: np.ndarray         # [rad/s] in base_footprint


@dataclass(frozen=True)
class ImuSample:
    quaternion: np.ndarray           # sensor_imu in the world (x, y, z, w)
    angular_velocity: np.ndarray     # [rad/s] in sensor_imu
    linear_acceleration: np.ndarray  # specific force [m/s^2] in sensor_imu (+g up at rest)


def _rot(q) -> np.ndarray:
    return np.array(p.getMatrixFromQuaternion(q)).reshape(3, 3)


class OmniSim:
    """One simulated robot in one world. Not thread-safe: call from one thread."""

    def __init__(self, urdf_text: str, world: World, params: SimParams,
                 rng: np.random.Generator):
        self.params = params
        self.rng = rng
        self.time = 0.0                          # sim time [s]
        self._steps = 0                          # physics steps taken (state cache key)
        self._state_cache = None
        self.model = parse_urdf(urdf_text)
        self.cid = p.connect(p.GUI if params.gui else p.DIRECT)
        if self.cid < 0:
            raise RuntimeError('pybullet could not connect (GUI needs a display)')
        p.setGravity(0, 0, -GRAVITY, physicsClientId=self.cid)
        p.setPhysicsEngineParameter(fixedTimeStep=params.time_step,
                                    numSolverIterations=params.solver_iterations,
                                    enableConeFriction=int(params.cone_friction),
                                    physicsClientId=self.cid)
        self.world = world
        self.world_bodies = self._build_world(world)
        self._load_robot(urdf_text)
        self._prev_imu_velocity: np.ndarray | None = None
        self._prev_imu_time = 0.0
        n_rollers = len(self.rollers[0])
        if any(len(rs) != n_rollers for rs in self.rollers):
            raise ValueError('every wheel needs the same number of *_roller_* joints')
        self._roller_pos = np.zeros((len(self.wheels), n_rollers))
        self._roller_vel = np.zeros((len(self.wheels), n_rollers))
        self._roller_time = 0.0

    # ------------------------------------------------------------------------ building
    def _build_world(self, world: World) -> list[int]:
        bodies = []
        for c in world.collisions:
            pos = c.transform[:3, 3]
            quat = _quat_from_matrix(c.transform[:3, :3])
            if c.kind == 'box':
                kw = dict(shapeType=p.GEOM_BOX, halfExtents=[s / 2.0 for s in c.size])
            elif c.kind == 'cylinder':
                kw = dict(shapeType=p.GEOM_CYLINDER, radius=c.size[0], height=c.size[1])
            elif c.kind == 'sphere':
                kw = dict(shapeType=p.GEOM_SPHERE, radius=c.size[0])
            else:
                kw = dict(shapeType=p.GEOM_PLANE, planeNormal=list(c.size[:3]))
            col = p.createCollisionShape(physicsClientId=self.cid, **kw)
            vkw = dict(kw)
            if c.kind == 'cylinder':
                vkw['length'] = vkw.pop('height')
            elif c.kind == 'plane':         # pybullet has no plane visual: a thin tile instead
                vkw = dict(shapeType=p.GEOM_BOX, halfExtents=[c.size[3] / 2.0,
                                                              c.size[4] / 2.0, 0.0005],
                           visualFramePosition=[0.0, 0.0, -0.0005])
            vis = p.createVisualShape(physicsClientId=self.cid, rgbaColor=(
                [0.8, 0.8, 0.8, 1] if c.kind == 'plane' else [0.7, 0.7, 0.7, 1]), **vkw)
            b = p.createMultiBody(baseMass=0.0, baseCollisionShapeIndex=col,
                                  baseVisualShapeIndex=vis, basePosition=pos.tolist(),
                                  baseOrientation=quat, physicsClientId=self.cid)
            friction = self.params.ground_friction if c.kind == 'plane' else 0.5
            p.changeDynamics(b, -1, lateralFriction=friction, physicsClientId=self.cid)
            bodies.append(b)
        return bodies

    def _load_robot(self, urdf_text: str) -> None:
        prm = self.params
        m = self.model
        sim_text = simulation_urdf(urdf_text)
        base_name = parse_urdf(sim_text).root
        self.base_name = base_name
        self.footprint_to_base = m.fixed_transform(m.root, base_name)
        self._footprint_in_base = _invert_transform(self.footprint_to_base)
        fd, path = tempfile.mkstemp(suffix='.urdf', prefix='omni_sim_')
        try:
            with os.fdopen(fd, 'w') as f:
                f.write(sim_text)
            self.spawn_position, self.spawn_quaternion = self._spawn_pose()
            self.robot = p.loadURDF(path, self.spawn_position, self.spawn_quaternion,
                                    flags=p.URDF_USE_INERTIA_FROM_FILE,
                                    physicsClientId=self.cid)
        finally:
            os.unlink(path)
        self.joint_index = {}
        for i in range(p.getNumJoints(self.robot, physicsClientId=self.cid)):
            info = p.getJointInfo(self.robot, i, physicsClientId=self.cid)
            self.joint_index[info[1].decode()] = i
        self.wheels = [j for j in m.joints if j.name.endswith(RIM_SUFFIX)]
        if len(self.wheels) < 3:
            raise ValueError(f'robot_description has {len(self.wheels)} *{RIM_SUFFIX} joints')
        self.wheel_idx = [self.joint_index[j.name] for j in self.wheels]
        self.turret = [j for j in m.joints if j.name in TURRET_JOINTS]
        self.rollers = [[j for j in m.joints if j.parent == w.child and ROLLER_TAG in j.name]
                        for w in self.wheels]
        p.changeDynamics(self.robot, -1, linearDamping=0.0, angularDamping=0.0,
                         physicsClientId=self.cid)
        for i in self.joint_index.values():
            p.changeDynamics(self.robot, i, linearDamping=0.0, angularDamping=0.0,
                             jointDamping=0.0, physicsClientId=self.cid)
            p.setJointMotorControl2(self.robot, i, p.VELOCITY_CONTROL, targetVelocity=0.0,
                                    force=0.0, physicsClientId=self.cid)
        for i in self.wheel_idx:
            p.changeDynamics(self.robot, i, lateralFriction=prm.wheel_friction,
                             anisotropicFriction=[1.0, 1.0, 0.0], rollingFriction=0.0,
                             spinningFriction=0.0, physicsClientId=self.cid)
        self.wheel_targets = np.zeros(len(self.wheels))
        self.set_wheel_velocities(self.wheel_targets)
        self.turret_targets = {j.name: 0.0 for j in self.turret}
        for name in self.turret_targets:
            self.set_turret_position(name, 0.0)
        # Fixed frames and the wheel geometry in base_link.
        self.sensor_tf = {}
        for frame in ('sensor_lidar', 'sensor_imu', 'sensor_cam'):
            self.sensor_tf[frame] = m.fixed_transform(base_name, frame)
        self._wheel_pos_base = np.array([w.origin[:3, 3] for w in self.wheels])
        self._wheel_axle_base = np.array([w.origin[:3, :3] @ w.axis for w in self.wheels])
        # Direction of "down" (base -z) in each rim joint frame, for the roller in contact.
        down = np.array([w.origin[:3, :3].T @ [0.0, 0.0, -1.0] for w in self.wheels])
        self._down_angle = np.arctan2(down[:, 1], down[:, 0])
        self._roller_phi = np.array([[np.arctan2(r.origin[1, 3], r.origin[0, 3]) for r in rs]
                                     for rs in self.rollers]) if self.rollers[0] else None
        # joint_states layout: every movable URDF joint, from pybullet or the roller model
        roller_names = [r.name for rs in self.rollers for r in rs]
        self.movable_names = [j.name for j in m.movable_joints()
                              if j.name in self.joint_index or j.name in roller_names]
        slot = {n: i for i, n in enumerate(self.movable_names)}
        pb_names = [n for n in self.movable_names if n in self.joint_index]
        self._pb_movable = [self.joint_index[n] for n in pb_names]
        self._pb_slots = np.array([slot[n] for n in pb_names], dtype=int)
        self._rim_in_pb = np.array([pb_names.index(w.name) for w in self.wheels], dtype=int)
        self._roller_slots = np.array([slot[n] for n in roller_names], dtype=int)

    def _spawn_pose(self):
        prm = self.params
        q = quaternion_from_yaw(prm.yaw)
        fp = np.eye(4)
        fp[:3, :3] = _rot(q)
        fp[:3, 3] = (prm.x, prm.y, 0.0)
        base = fp @ self.footprint_to_base
        return base[:3, 3].tolist(), list(_quat_from_matrix(base[:3, :3]))

    # ------------------------------------------------------------------------ commands
    def set_wheel_velocities(self, rad_s) -> None:
        """Rim joint velocity targets [rad/s], in the order of ``self.wheels``."""
        self.wheel_targets = np.asarray(rad_s, dtype=float).copy()
        n = len(self.wheel_idx)
        p.setJointMotorControlArray(self.robot, self.wheel_idx, p.VELOCITY_CONTROL,
                                    targetVelocities=self.wheel_targets.tolist(),
                                    forces=[self.params.wheel_max_torque] * n,
                                    physicsClientId=self.cid)

    def wheel_names(self) -> list[str]:
        """Wheel prefixes ('front_left', ...) in the order of ``self.wheels``."""
        return [w.name[:-len(RIM_SUFFIX)] for w in self.wheels]

    def set_turret_position(self, joint: str, position: float) -> None:
        """Position target [rad] of a turret joint, clipped to its limits."""
        j = next(t for t in self.turret if t.name == joint)
        target = float(np.clip(position, j.lower, j.upper))
        self.turret_targets[joint] = target
        p.setJointMotorControl2(self.robot, self.joint_index[joint], p.POSITION_CONTROL,
                                targetPosition=target, force=self.params.turret_max_torque,
                                maxVelocity=min(j.velocity, 10.0), physicsClientId=self.cid)

    def reset(self, time_back: bool = False) -> None:
        """Put the robot back at the spawn pose at rest, all motors' targets zero.

        Sim time goes on unless ``time_back`` (then it starts again from 0, as Gazebo's
        reset_simulation); the rim joint angles keep their values, so encoders see no jump,
        only a robot that stopped and was carried back.
        """
        if time_back:
            self.time = 0.0
            self._prev_imu_time = 0.0
            self._roller_time = 0.0
        p.resetBasePositionAndOrientation(self.robot, self.spawn_position,
                                          self.spawn_quaternion, physicsClientId=self.cid)
        p.resetBaseVelocity(self.robot, [0, 0, 0], [0, 0, 0], physicsClientId=self.cid)
        self._state_cache = None
        for name, i in self.joint_index.items():
            pos = p.getJointState(self.robot, i, physicsClientId=self.cid)[0]
            if name in self.turret_targets:
                pos = 0.0
            p.resetJointState(self.robot, i, pos, 0.0, physicsClientId=self.cid)
        self.set_wheel_velocities(np.zeros(len(self.wheels)))
        for name in self.turret_targets:
            self.set_turret_position(name, 0.0)
        self._prev_imu_velocity = None
        self._roller_vel[:] = 0.0

    # ------------------------------------------------------------------------ stepping
    def step(self, n: int = 1) -> None:
        for _ in range(n):
            p.stepSimulation(physicsClientId=self.cid)
        self.time += n * self.params.time_step
        self._steps += n

    def close(self) -> None:
        if p.isConnected(self.cid):
            p.disconnect(self.cid)

    # ------------------------------------------------------------------------ state
    def base_state(self):
        """base_link position, quaternion, rotation matrix, linear and angular velocity (world);
        read once per physics step."""
        if self._state_cache is None or self._state_cache[0] != self._steps:
            pos, q = p.getBasePositionAndOrientation(self.robot, physicsClientId=self.cid)
            v, w = p.getBaseVelocity(self.robot, physicsClientId=self.cid)
            self._state_cache = (self._steps, (np.array(pos), np.array(q), _rot(q), np.array(v),
                                               np.array(w)))
        return self._state_cache[1]

    def ground_truth(self) -> GroundTruth:
        pos, _, rot, v, w = self.base_state()
        fp_in_base = self._footprint_in_base
        r_fp = rot @ fp_in_base[:3, :3]
        p_fp = pos + rot @ fp_in_base[:3, 3]
        v_fp = v + _cross(w, p_fp - pos)
        return GroundTruth(p_fp, _quat_from_matrix(r_fp), r_fp.T @ v_fp, r_fp.T @ w)

    def pose2d(self) -> np.ndarray:
        """(x, y, yaw) of base_footprint in the world."""
        gt = self.ground_truth()
        x, y, z, w = gt.quaternion
        return np.array([gt.position[0], gt.position[1],
                         np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))])

    def imu(self) -> ImuSample:
        """IMU at sensor_imu: noisy orientation, body rates and specific force (finite
        difference of the IMU point's velocity since the previous call)."""
        prm = self.params
        pos, _, rot, v, w = self.base_state()
        t_imu = self.sensor_tf['sensor_imu']
        r_imu = rot @ t_imu[:3, :3]
        v_imu = v + _cross(w, rot @ t_imu[:3, 3])
        dt = self.time - self._prev_imu_time
        if self._prev_imu_velocity is None or dt <= 0.0:
            acc = np.zeros(3)
        else:
            acc = (v_imu - self._prev_imu_velocity) / dt
        self._prev_imu_velocity, self._prev_imu_time = v_imu, self.time
        f_body = r_imu.T @ (acc + np.array([0.0, 0.0, GRAVITY]))
        w_body = r_imu.T @ w
        noise = self.rng.normal(size=9)
        r_noisy = r_imu @ _small_rotation(noise[:3] * prm.imu_orientation_noise)
        return ImuSample(_quat_from_matrix(r_noisy),
                         w_body + noise[3:6] * prm.imu_gyro_noise,
                         f_body + noise[6:9] * prm.imu_accel_noise)

    def joint_states(self):
        """Names, positions [rad] and velocities [rad/s] of every movable URDF joint (rim
        angles unwrapped, as encoders count; roller angles wrapped)."""
        js = p.getJointStates(self.robot, self._pb_movable, physicsClientId=self.cid)
        pb_pos = np.array([s[0] for s in js])
        pb_vel = np.array([s[1] for s in js])
        self._update_rollers(pb_pos[self._rim_in_pb])
        pos = np.empty(len(self.movable_names))
        vel = np.empty(len(self.movable_names))
        pos[self._pb_slots] = pb_pos
        vel[self._pb_slots] = pb_vel
        pos[self._roller_slots] = wrap_angle(self._roller_pos.ravel())
        vel[self._roller_slots] = self._roller_vel.ravel()
        return self.movable_names, pos, vel

    def _update_rollers(self, rim_angles) -> None:
        """Integrate the angle of the roller of each wheel that touches the ground: it spins
        at (slip speed along the axle) / roller radius; the others keep their angle."""
        dt = self.time - self._roller_time
        self._roller_time = self.time
        if self._roller_phi is None:
            return
        pos, _, rot, v, w = self.base_state()
        centres = self._wheel_pos_base @ rot.T
        v_wheel = v + _cross(w, centres)                      # (W, 3) world
        axial = np.einsum('wk,wk->w', v_wheel, self._wheel_axle_base @ rot.T)
        theta = rim_angles
        off = wrap_angle(theta[:, None] + self._roller_phi - self._down_angle[:, None])
        k = np.argmin(np.abs(off), axis=1)
        self._roller_vel[:] = 0.0
        self._roller_vel[np.arange(len(self.wheels)), k] = axial / ROLLER_RADIUS
        self._roller_pos += self._roller_vel * dt

    def scan(self) -> np.ndarray:
        """Ranges [m] of ``scan_beams`` beams from -pi (inclusive) at 2 pi / n steps, in
        sensor_lidar; ``inf`` where nothing is within [range_min, range_max]. Rays start at
        range_min from the lidar, and hits on the robot itself count as no hit."""
        prm = self.params
        pos, _, rot, _, _ = self.base_state()
        t = self.sensor_tf['sensor_lidar']
        origin = pos + rot @ t[:3, 3]
        r_l = rot @ t[:3, :3]
        ang = -np.pi + np.arange(prm.scan_beams) * (2.0 * np.pi / prm.scan_beams)
        dirs = np.stack([np.cos(ang), np.sin(ang), np.zeros_like(ang)], axis=1) @ r_l.T
        start = origin + prm.range_min * dirs
        end = origin + prm.range_max * dirs
        hits = p.rayTestBatch(start.tolist(), end.tolist(), physicsClientId=self.cid)
        frac = np.array([h[2] for h in hits])
        body = np.array([h[0] for h in hits])
        hit = (body >= 0) & (body != self.robot) & (frac < 1.0)
        ranges = np.full(prm.scan_beams, np.inf)
        r = prm.range_min + frac[hit] * (prm.range_max - prm.range_min)
        r = r + self.rng.normal(0.0, prm.range_noise, size=r.shape)
        ranges[hit] = np.clip(r, prm.range_min, prm.range_max)
        return ranges

    def camera_image(self) -> np.ndarray:
        """(H, W, 3) uint8 RGB from sensor_cam looking along its +x (TINY renderer)."""
        prm = self.params
        pos, _, rot, _, _ = self.base_state()
        t = self.sensor_tf['sensor_cam']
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

    def camera_matrix(self) -> np.ndarray:
        """3x3 pinhole intrinsics [px] matching :meth:`camera_image`."""
        prm = self.params
        fx = prm.camera_width / 2.0 / np.tan(prm.camera_hfov / 2.0)
        return np.array([[fx, 0.0, prm.camera_width / 2.0], [0.0, fx, prm.camera_height / 2.0],
                         [0.0, 0.0, 1.0]])


def _cross(a, b) -> np.ndarray:
    """a x b for (3,) or (N, 3) arrays (np.cross is slow for small arrays)."""
    a, b = np.asarray(a), np.asarray(b)
    ax, ay, az = a[..., 0], a[..., 1], a[..., 2]
    bx, by, bz = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx], axis=-1)


def _invert_transform(t) -> np.ndarray:
    """Inverse of a 4x4 rigid transform."""
    out = np.eye(4)
    out[:3, :3] = t[:3, :3].T
    out[:3, 3] = -t[:3, :3].T @ t[:3, 3]
    return out


def _quat_from_matrix(r) -> np.ndarray:
    """Quaternion (x, y, z, w) of a rotation matrix (Shepperd's method)."""
    r = np.asarray(r, dtype=float)
    tr = np.trace(r)
    if tr > 0.0:
        s = 2.0 * np.sqrt(tr + 1.0)
        q = [(r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s, s / 4]
    else:
        i = int(np.argmax(np.diag(r)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * np.sqrt(1.0 + r[i, i] - r[j, j] - r[k, k])
        q = [0.0, 0.0, 0.0, (r[k, j] - r[j, k]) / s]
        q[i] = s / 4
        q[j] = (r[j, i] + r[i, j]) / s
        q[k] = (r[k, i] + r[i, k]) / s
    q = np.array(q)
    return q / np.linalg.norm(q)


def _small_rotation(v) -> np.ndarray:
    """Rotation matrix of the rotation vector ``v`` [rad] (Rodrigues)."""
    th = float(np.linalg.norm(v))
    if th < 1e-12:
        return np.eye(3)
    k = np.asarray(v) / th
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(th) * kx + (1 - np.cos(th)) * kx @ kx
