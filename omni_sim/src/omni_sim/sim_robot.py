"""One simulated omni robot in a pybullet world (no rospy).

:class:`SimRobot` loads the robot from its URDF text at a spawn pose into an existing pybullet
client, drives its rim and turret motors and reads its state and sensors: ground truth, IMU,
joint states (rollers animated by :mod:`omni_sim.rollers`), lidar, camera. The world, the physics
step and the other robots belong to :class:`omni_sim.sim_core.OmniSim`; a robot's lidar rays
skip its own body and hit every other body, the other robots' included. The wheel contact model
is described in :mod:`omni_sim.sim_core`.

Frames: world (the SDF's), base_footprint (floor, under base_link), base_link and the sensor
frames of the URDF, unprefixed (the node prefixes them with the robot's name). Units SI (m, s,
rad).
"""
from __future__ import annotations

import os
import tempfile
from dataclasses import dataclass

import numpy as np
import pybullet as p

from omni_common.se2 import quaternion_from_yaw, wrap_angle, yaw_from_quaternion
from omni_sim.fleet import RobotSpec
from omni_sim.params import SimParams
from omni_sim.rigid3d import cross, invert_transform, quaternion_from_matrix
from omni_sim.robot_model import ROLLER_TAG, UrdfModel, parse_urdf, simulation_urdf
from omni_sim.rollers import RollerModel
from omni_sim.sensors import Camera, Imu, ImuSample, Lidar

RIM_SUFFIX = '_rim_joint'
TURRET_JOINTS = ('joint_1_link', 'joint_2_link')


@dataclass(frozen=True)
class GroundTruth:
    """base_footprint in the world: position [m], quaternion (x, y, z, w), twist in the body."""

    position: np.ndarray
    quaternion: np.ndarray
    linear_body: np.ndarray          # [m/s] in base_footprint
    angular_body: np.ndarray         # [rad/s] in base_footprint


def _rot(q) -> np.ndarray:
    return np.array(p.getMatrixFromQuaternion(q)).reshape(3, 3)


class SimRobot:
    """One robot's body, motors and sensors in pybullet client ``cid``. Not thread-safe."""

    def __init__(self, cid: int, urdf_text: str, model: UrdfModel, params: SimParams,
                 spec: RobotSpec, rng: np.random.Generator):
        self.cid = cid
        self.params = params
        self.spec = spec
        self.name = spec.name
        self.rng = rng
        self.model = model
        self.time = 0.0                          # sim time [s], set by the world's step
        self.steps = 0                           # physics steps taken (state cache key)
        self._state_cache = None
        self._load_robot(urdf_text)
        self.roller_model = RollerModel(self.wheels, self.rollers)
        self.lidar = Lidar(self.sensor_tf['sensor_lidar'], params, cid, self.robot)
        self.imu_sensor = Imu(self.sensor_tf['sensor_imu'], params)
        self.camera = Camera(self.sensor_tf['sensor_cam'], params, cid)

    # ------------------------------------------------------------------------ building
    def _load_robot(self, urdf_text: str) -> None:
        m = self.model
        sim_text = simulation_urdf(urdf_text)
        base_name = parse_urdf(sim_text).root
        self.base_name = base_name
        self.footprint_to_base = m.fixed_transform(m.root, base_name)
        self._footprint_in_base = invert_transform(self.footprint_to_base)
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
        self._configure_motors()
        self.sensor_tf = {frame: m.fixed_transform(base_name, frame)
                          for frame in ('sensor_lidar', 'sensor_imu', 'sensor_cam')}
        self._joint_state_layout()

    def _configure_motors(self) -> None:
        """No damping anywhere; every joint's default motor off; the rims' anisotropic
        friction (module doc) and velocity motors; the turret's position motors at 0."""
        prm = self.params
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

    def _joint_state_layout(self) -> None:
        """joint_states' order: every movable URDF joint, from pybullet or the roller model."""
        roller_names = [r.name for rs in self.rollers for r in rs]
        self.movable_names = [j.name for j in self.model.movable_joints()
                              if j.name in self.joint_index or j.name in roller_names]
        slot = {n: i for i, n in enumerate(self.movable_names)}
        pb_names = [n for n in self.movable_names if n in self.joint_index]
        self._pb_movable = [self.joint_index[n] for n in pb_names]
        self._pb_slots = np.array([slot[n] for n in pb_names], dtype=int)
        self._rim_in_pb = np.array([pb_names.index(w.name) for w in self.wheels], dtype=int)
        self._roller_slots = np.array([slot[n] for n in roller_names], dtype=int)

    def _spawn_pose(self):
        spec = self.spec
        q = quaternion_from_yaw(spec.yaw)
        fp = np.eye(4)
        fp[:3, :3] = _rot(q)
        fp[:3, 3] = (spec.x, spec.y, 0.0)
        base = fp @ self.footprint_to_base
        return base[:3, 3].tolist(), list(quaternion_from_matrix(base[:3, :3]))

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

    def reset(self, time_back: bool) -> None:
        """Put the robot back at its spawn pose at rest, all motors' targets zero (the rim joint
        angles keep their values, so encoders see no jump)."""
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
        self.imu_sensor.reset(time_back)
        self.roller_model.reset(time_back)

    # ------------------------------------------------------------------------ state
    def base_state(self):
        """base_link position, quaternion, rotation matrix, linear and angular velocity (world);
        read once per physics step."""
        if self._state_cache is None or self._state_cache[0] != self.steps:
            pos, q = p.getBasePositionAndOrientation(self.robot, physicsClientId=self.cid)
            v, w = p.getBaseVelocity(self.robot, physicsClientId=self.cid)
            self._state_cache = (self.steps, (np.array(pos), np.array(q), _rot(q), np.array(v),
                                               np.array(w)))
        return self._state_cache[1]

    def ground_truth(self) -> GroundTruth:
        pos, _, rot, v, w = self.base_state()
        fp_in_base = self._footprint_in_base
        r_fp = rot @ fp_in_base[:3, :3]
        p_fp = pos + rot @ fp_in_base[:3, 3]
        v_fp = v + cross(w, p_fp - pos)
        return GroundTruth(p_fp, quaternion_from_matrix(r_fp), r_fp.T @ v_fp, r_fp.T @ w)

    def pose2d(self) -> np.ndarray:
        """(x, y, yaw) of base_footprint in the world."""
        gt = self.ground_truth()
        return np.array([gt.position[0], gt.position[1], yaw_from_quaternion(*gt.quaternion)])

    def imu(self) -> ImuSample:
        """IMU at sensor_imu: noisy orientation, body rates and specific force (finite
        difference of the IMU point's velocity since the previous call)."""
        pos, _, rot, v, w = self.base_state()
        return self.imu_sensor.sample(self.time, pos, rot, v, w, self.rng)

    def joint_states(self):
        """Names, positions [rad] and velocities [rad/s] of every movable URDF joint (rim
        angles unwrapped, as encoders count; roller angles wrapped)."""
        js = p.getJointStates(self.robot, self._pb_movable, physicsClientId=self.cid)
        pb_pos = np.array([s[0] for s in js])
        pb_vel = np.array([s[1] for s in js])
        _, _, rot, v, w = self.base_state()
        rollers = self.roller_model
        rollers.update(self.time, pb_pos[self._rim_in_pb], rot, v, w)
        pos = np.empty(len(self.movable_names))
        vel = np.empty(len(self.movable_names))
        pos[self._pb_slots] = pb_pos
        vel[self._pb_slots] = pb_vel
        pos[self._roller_slots] = wrap_angle(rollers.positions.ravel())
        vel[self._roller_slots] = rollers.velocities.ravel()
        return self.movable_names, pos, vel

    def scan(self) -> np.ndarray:
        """Ranges [m] of ``scan_beams`` beams from -pi (inclusive) at 2 pi / n steps, in
        sensor_lidar; ``inf`` where nothing is within [range_min, range_max]. Rays start at
        range_min from the lidar, and hits on the robot itself count as no hit."""
        pos, _, rot, _, _ = self.base_state()
        return self.lidar.scan(pos, rot, self.rng)

    def camera_image(self) -> np.ndarray:
        """(H, W, 3) uint8 RGB from sensor_cam looking along its +x (TINY renderer)."""
        pos, _, rot, _, _ = self.base_state()
        return self.camera.image(pos, rot)

    def camera_matrix(self) -> np.ndarray:
        """3x3 pinhole intrinsics [px] matching :meth:`camera_image`."""
        return self.camera.matrix()
