"""The pybullet world that stands in for Gazebo (no rospy).

:class:`OmniSim` builds the SDF world's primitives (:mod:`omni_sim.pybullet_world`) and one robot
or several (:class:`omni_sim.sim_robot.SimRobot`, each from the URDF text at its spawn pose),
steps the physics at ``time_step`` and produces the sensor data (:mod:`omni_sim.sensors`) as
plain numpy values. Its robot methods (``scan``, ``ground_truth``, ``set_wheel_velocities``, ...)
are the first robot's; ``robots`` holds them all. Robot-robot contacts are counted after every
physics step, per pair of names (``robot_contact_steps``). The world's actors (moving people) are
kinematic bodies (:mod:`omni_sim.actor_bodies`) put at their pose before each physics step.

Wheel contact model (``reference/pybullet_omni.md``): each rim's collision is one sphere of the
wheel radius r on the wheel's mid-plane, with ``anisotropicFriction`` (1, 1, 0) in the rim frame:
full friction in the rim's plane (rolling direction and the normal force), none along the axle,
which is what the free rollers give. The mid-plane is where the rollers touch the ground, so the
contact radius R = 0.156 m of the shared geometry is the R of the kinematics. The rollers are
lumped into the rims (see ``robot_model``); their joint angles are integrated from the slip speed
along the axle of the roller that touches the ground (:mod:`omni_sim.rollers`).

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

import itertools

import numpy as np
import pybullet as p

from omni_sim.actor_bodies import ActorBodies
from omni_sim.fleet import RobotSpec
from omni_sim.lidar_hulls import LidarHulls
from omni_sim.params import SimParams
from omni_sim.pybullet_world import build_world
from omni_sim.robot_model import parse_urdf
from omni_sim.sdf_world import World
from omni_sim.sensors import GRAVITY
from omni_sim.sim_robot import RIM_SUFFIX, TURRET_JOINTS, GroundTruth, SimRobot

__all__ = ['RIM_SUFFIX', 'TURRET_JOINTS', 'GroundTruth', 'OmniSim', 'RobotSpec']


class OmniSim:
    """The world and its robots: one at the params' spawn pose unless ``robots`` names several
    (distinct names). Not thread-safe: call from one thread."""

    def __init__(self, urdf_text: str, world: World, params: SimParams,
                 rng: np.random.Generator, robots: tuple[RobotSpec, ...] = ()):
        self.params = params
        self.rng = rng
        self.time = 0.0                          # sim time [s]
        self._steps = 0                          # physics steps taken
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
        self.world_bodies = build_world(self.cid, world, params.ground_friction)
        specs = robots or (RobotSpec('', params.x, params.y, params.yaw),)
        if len({s.name for s in specs}) != len(specs):
            raise ValueError(f'robot names must differ: {[s.name for s in specs]}')
        self.robots = [SimRobot(self.cid, urdf_text, self.model, params, s, rng) for s in specs]
        self.robot_contact_steps = {(a.name, b.name): 0
                                    for a, b in itertools.combinations(self.robots, 2)}
        self.hulls = LidarHulls(self.cid, self.robots) if len(self.robots) > 1 else None
        for r in self.robots if self.hulls else ():
            r.lidar.own_bodies.append(self.hulls.body_of[r.robot])
        self.actors = ActorBodies(self.cid, world.actors) if world.actors else None

    # ------------------------------------------------------------------------ world
    def reset(self, time_back: bool = False) -> None:
        """Put every robot back at its spawn pose at rest, all motors' targets zero.

        Sim time goes on unless ``time_back`` (then it starts again from 0, as Gazebo's
        reset_simulation); the rim joint angles keep their values, so encoders see no jump,
        only a robot that stopped and was carried back.
        """
        if time_back:
            self.time = 0.0
        for r in self.robots:
            r.time = self.time
            r.reset(time_back)
        if self.actors:
            self.actors.update(self.time)

    def step(self, n: int = 1) -> None:
        for k in range(1, n + 1):
            if self.actors:                      # at their pose of the time this step ends at
                self.actors.update(self.time + k * self.params.time_step)
            p.stepSimulation(physicsClientId=self.cid)
            if self.robot_contact_steps:
                self._count_robot_contacts()
        self.time += n * self.params.time_step
        self._steps += n
        for r in self.robots:
            r.time, r.steps = self.time, self._steps
        if self.hulls:
            self.hulls.update()

    def _count_robot_contacts(self) -> None:
        by_name = {r.name: r.robot for r in self.robots}
        for a, b in self.robot_contact_steps:
            if p.getContactPoints(bodyA=by_name[a], bodyB=by_name[b], physicsClientId=self.cid):
                self.robot_contact_steps[a, b] += 1

    def actor_contacts(self) -> list[str]:
        """Names of the world's actors touching the (first) robot after the last step."""
        return self.actors.touching(self.robot) if self.actors else []

    def close(self) -> None:
        if p.isConnected(self.cid):
            p.disconnect(self.cid)

    # ------------------------------------------------------------------------ the first robot
    @property
    def robot(self) -> int:
        return self.robots[0].robot

    @property
    def sensor_tf(self) -> dict:
        return self.robots[0].sensor_tf

    @property
    def wheels(self) -> list:
        return self.robots[0].wheels

    @property
    def wheel_targets(self) -> np.ndarray:
        return self.robots[0].wheel_targets

    @property
    def turret_targets(self) -> dict:
        return self.robots[0].turret_targets

    @property
    def movable_names(self) -> list[str]:
        return self.robots[0].movable_names

    def set_wheel_velocities(self, rad_s) -> None:
        self.robots[0].set_wheel_velocities(rad_s)

    def wheel_names(self) -> list[str]:
        return self.robots[0].wheel_names()

    def set_turret_position(self, joint: str, position: float) -> None:
        self.robots[0].set_turret_position(joint, position)

    def base_state(self):
        return self.robots[0].base_state()

    def ground_truth(self) -> GroundTruth:
        return self.robots[0].ground_truth()

    def pose2d(self) -> np.ndarray:
        return self.robots[0].pose2d()

    def imu(self):
        return self.robots[0].imu()

    def joint_states(self):
        return self.robots[0].joint_states()

    def scan(self) -> np.ndarray:
        return self.robots[0].scan()

    def camera_image(self) -> np.ndarray:
        return self.robots[0].camera_image()

    def camera_matrix(self) -> np.ndarray:
        return self.robots[0].camera_matrix()
