"""omni_sim: the pybullet simulator node standing in for Gazebo.

Every message is stamped with sim time; the node publishes /clock itself. The rims and the
turret share one joint-state message, the passive rollers have one of their own at
~roller_joint_rate. A wheel target is held until the next command. ~reset puts the robot back at
the spawn pose, at rest, wheel targets zero, while sim time goes on and the rim joint angles keep
their values (as Gazebo's reset_world); ~reset_simulation also starts sim time again from 0 (as
Gazebo's reset_simulation), so every node sees time jump back. With ``~robots`` the world holds
several robots, each with its topics under ``/<name>`` and its frames prefixed ``<name>/`` (as
Gazebo's robotNamespace and ROS multi-robot set-ups), one /clock; reset puts them all back.

ROS API: docs/simulation.md#ros-api-omni_sim, generated from ``API`` below.
"""
from __future__ import annotations

import dataclasses
import json
import os
import threading
import time

import numpy as np
import rospy
from geometry_msgs.msg import PoseArray
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import CameraInfo, Image, Imu, JointState, LaserScan
from std_msgs.msg import Float64, String
from std_srvs.srv import Empty, EmptyResponse, SetBool, SetBoolResponse

from omni_common.api import NodeApi, ParamSet, Topic
from omni_common.node import run
from omni_common.publisher_ros import direct_publisher
from omni_sim import conversions as conv
from omni_sim.fleet import robots_from_param
from omni_sim.params import SimParams
from omni_sim.robot_model import ROLLER_TAG
from omni_sim.sdf_world import SdfError, load_world
from omni_sim.sim_core import TURRET_JOINTS, OmniSim

WORLD_FRAME = 'world'
BEHIND_RESYNC = 0.25       # [s] wall time behind schedule after which the pacing re-anchors


_MADE = "a literal given to SensorPublisher's make_pub"
API = NodeApi(
    name='omni_sim', page='docs/simulation.md',
    summary='The pybullet simulator node standing in for Gazebo.',
    params=(ParamSet(SimParams),),
    other_params=(Topic('robot_description', 'str', 'the URDF, read from the parameter server'),
                  Topic('~robots', 'list', 'several robots in one world: [{name, x, y, yaw}] '
                        '(omni_sim.fleet); robot K\'s topics below under /<name>, its frames '
                        '<name>/...; [] (default): one robot at ~x, ~y, ~yaw, the names below')),
    subscribes=(
        Topic('/omni_car/<wheel>_joint_velocity_controller/command', 'std_msgs/Float64',
              'rim target [rad/s], held until the next command',
              computed='wheel in front_left, front_right, rear_left, rear_right'),
        Topic('/omni_car/joint_<1,2>_link_position_controller/command', 'std_msgs/Float64',
              'turret yaw (joint_1) and pitch (joint_2) [rad]', computed='TURRET_JOINTS')),
    publishes=(
        Topic('/clock', 'rosgraph_msgs/Clock', 'sim time, at ~clock_rate', computed=_MADE),
        Topic('/omni_car/joint_states', 'sensor_msgs/JointState',
              'every movable joint: position, velocity', computed=_MADE),
        Topic('/omni_car/imu/data', 'sensor_msgs/Imu', 'frame sensor_imu, at ~imu_rate',
              computed=_MADE),
        Topic('/scan', 'sensor_msgs/LaserScan',
              'frame sensor_lidar, at ~scan_rate; inf = no return within range_max',
              computed=_MADE),
        Topic('/ground_truth/odom', 'nav_msgs/Odometry',
              'world -> base_footprint, twist in base_footprint, at ~ground_truth_rate',
              computed=_MADE),
        Topic('~robot_contacts', 'std_msgs/String',
              'latched JSON {"robot1,robot2": physics steps in contact so far} per pair of '
              'robots, sent when a count grows (~robots only)', computed=_MADE),
        Topic('~actors', 'geometry_msgs/PoseArray',
              "the world's actors in frame world (their ground truth, as Gazebo's "
              "/gazebo/model_states), at ~actor_rate, in the order of the names the node sets "
              "in ~actor_names (worlds with actors only)", computed=_MADE),
        Topic('~actor_contacts', 'std_msgs/String',
              'comma-separated names of the actors touching the robot (pybullet contact '
              'points), at ~actor_rate while any does (worlds with actors only)',
              computed=_MADE),
        Topic('/omni_car/camera1/image_raw', 'sensor_msgs/Image', 'rgb8, frame sensor_cam '
              '(~camera only)', computed=_MADE),
        Topic('/omni_car/camera1/camera_info', 'sensor_msgs/CameraInfo', '(~camera only)',
              computed=_MADE)),
    services=(
        Topic('~reset', 'std_srvs/Empty', 'the robot back at the spawn pose; sim time goes on'),
        Topic('~reset_simulation', 'std_srvs/Empty', 'the same, and sim time starts from 0'),
        Topic('~set_lidar', 'std_srvs/SetBool', 'false: /scan goes silent (a lidar fault); '
              'true: back')))

class SensorPublisher:
    """Turns the core's state into messages on schedule. ``make_pub(topic, msg_class)`` gives an
    object with ``publish(msg)`` (``rospy.Publisher`` in the node, a serialising stub in the
    benchmark). One per robot (``robot``, one of ``sim.robots``; None: the first): a robot with a
    name publishes under ``/<name>`` with frames ``<name>/...``; the first robot's also publishes
    what the world has once (/clock, the actors, the robot-robot contacts)."""

    def __init__(self, params: SimParams, sim: OmniSim, make_pub, robot=None):
        self.prm = params
        self.sim = sim
        self.robot = robot or sim.robots[0]
        self.world = self.robot is sim.robots[0]
        ns = f'/{self.robot.name}' if self.robot.name else ''
        self.frames = {f: fleet_frame(self.robot.name, f) for f in
                       ('sensor_lidar', 'sensor_imu', 'sensor_cam', 'base_footprint')}
        if self.world:
            self.pub_clock = make_pub('/clock', Clock)
        self.pub_joints = make_pub(ns + '/omni_car/joint_states', JointState)
        self.pub_imu = make_pub(ns + '/omni_car/imu/data', Imu)
        self.pub_scan = make_pub(ns + '/scan', LaserScan)
        self.pub_gt = make_pub(ns + '/ground_truth/odom', Odometry)
        if params.camera:
            self.pub_image = make_pub(ns + '/omni_car/camera1/image_raw', Image)
            self.pub_info = make_pub(ns + '/omni_car/camera1/camera_info', CameraInfo)
        self._contacts = None            # the last robot-robot counts sent
        if self.world and sim.robot_contact_steps:
            self.pub_robot_contacts = make_pub('~robot_contacts', String)
        if self.world and sim.actors:
            self.pub_actors = make_pub('~actors', PoseArray)
            self.pub_contacts = make_pub('~actor_contacts', String)
        self._scan = conv.scan_template(self.frames['sensor_lidar'], params)
        self.lidar_on = True             # False: /scan silent (set_lidar)
        self._every = {name: params.steps_per(getattr(params, name + '_rate')) for name in
                       ('clock', 'joint_state', 'ground_truth', 'imu', 'scan', 'camera',
                        'actor')}
        self._every['roller'] = (params.steps_per(params.roller_joint_rate)
                                 if params.roller_joint_rate > 0 else 0)
        # (indices, names) of the joints of each joint-state message: the rims' and turret's,
        # the rollers'
        names = self.robot.movable_names
        roller = np.array([ROLLER_TAG in n for n in names], dtype=bool)
        self._joint_sets = {
            key: (idx, [names[i] for i in idx])
            for key, idx in (('joint_state', np.flatnonzero(~roller)),
                             ('roller', np.flatnonzero(roller)))}

    def publish_due(self, k: int) -> None:
        """Publish what is due after physics step number ``k`` (clock first). A topic nobody
        subscribes to is not computed (the ground truth, often)."""
        t = self.sim.time
        ev = self._every
        if self.world and k % ev['clock'] == 0:
            self.pub_clock.publish(conv.clock_msg(t))
            if self.sim.robot_contact_steps:
                self.publish_robot_contacts()
        states = None
        for key, (idx, names) in self._joint_sets.items():
            if ev[key] and k % ev[key] == 0 and len(idx) and _listened(self.pub_joints):
                if states is None:
                    _, pos, vel = states = self.robot.joint_states()
                self.pub_joints.publish(conv.joint_state_msg(t, names, pos[idx], vel[idx]))
        if k % ev['imu'] == 0 and _listened(self.pub_imu):
            self.pub_imu.publish(conv.imu_msg(t, self.robot.imu(), self.frames['sensor_imu'],
                                              self.prm))
        if k % ev['ground_truth'] == 0 and _listened(self.pub_gt):
            self.pub_gt.publish(conv.odometry_msg(t, self.robot.ground_truth(), WORLD_FRAME,
                                                  self.frames['base_footprint']))
        if k % ev['scan'] == 0 and self.lidar_on and _listened(self.pub_scan):
            self.pub_scan.publish(conv.scan_msg(self._scan, t, self.robot.scan()))
        if self.world and self.sim.actors and k % ev['actor'] == 0:
            self.publish_actors(t)
        if self.prm.camera and k % ev['camera'] == 0 and _listened(self.pub_image):
            cam = self.frames['sensor_cam']
            self.pub_image.publish(conv.image_msg(t, self.robot.camera_image(), cam))
            self.pub_info.publish(conv.camera_info_msg(
                t, self.robot.camera_matrix(), self.prm.camera_width, self.prm.camera_height,
                cam))

    def publish_robot_contacts(self) -> None:
        """The physics steps each pair of robots has touched for so far, when a count grew."""
        counts = {f'{a},{b}': n for (a, b), n in self.sim.robot_contact_steps.items()}
        if counts != self._contacts:
            self._contacts = counts
            self.pub_robot_contacts.publish(String(data=json.dumps(counts, sort_keys=True)))

    def publish_actors(self, t: float) -> None:
        """The actors' poses, and the names of those touching the robot if any do."""
        if _listened(self.pub_actors):
            _, pos, quat = self.sim.actors.poses()
            self.pub_actors.publish(conv.pose_array_msg(t, WORLD_FRAME, pos, quat))
        if _listened(self.pub_contacts):
            touching = self.sim.actor_contacts()
            if touching:
                self.pub_contacts.publish(String(data=','.join(touching)))


def fleet_frame(robot: str, frame: str) -> str:
    """A robot's frame: ``frame`` itself for the unnamed single robot, else ``<robot>/frame``
    (the prefix of ROS multi-robot set-ups: robot1/base_footprint)."""
    return f'{robot}/{frame}' if robot else frame


def _listened(pub) -> bool:
    """Whether ``pub`` has a subscriber (always true for a publisher that cannot tell)."""
    count = getattr(pub, 'get_num_connections', None)
    return count is None or count() > 0


def _ros_publisher(topic: str, msg_class):
    """The camera's publishers queue (an image is large); the rest send from the simulation
    loop at once, with a send timeout (omni_common.publisher_ros, docs/speed.md)."""
    if msg_class in (Image, CameraInfo):
        return rospy.Publisher(topic, msg_class, queue_size=2)
    return direct_publisher(topic, msg_class, latch=msg_class is String
                            and topic == '~robot_contacts')


class SimNode:
    def __init__(self, params: SimParams, sim: OmniSim):
        self.prm = params
        self.sim = sim
        self._lock = threading.Lock()
        self._wheel_cmd: dict[tuple[int, int], float] = {}      # (robot, wheel): [rad/s]
        self._turret_cmd: dict[tuple[int, str], float] = {}     # (robot, joint): [rad]
        self._reset_req = threading.Event()
        self._reset_done = threading.Event()
        self.sensors = SensorPublisher(params, sim, _ros_publisher)
        self.more_sensors = [SensorPublisher(params, sim, _ros_publisher, r)
                             for r in sim.robots[1:]]
        self._subs = []
        for r, robot in enumerate(sim.robots):
            car = f'/{robot.name}/omni_car' if robot.name else '/omni_car'
            self._subs += [rospy.Subscriber(f'{car}/{w}_joint_velocity_controller/command',
                                            Float64, self.on_wheel_command,
                                            callback_args=(r, i), queue_size=10)
                           for i, w in enumerate(robot.wheel_names())]
            self._subs += [rospy.Subscriber(f'{car}/{j}_position_controller/command', Float64,
                                            self.on_turret_command, callback_args=(r, j),
                                            queue_size=10)
                           for j in TURRET_JOINTS if j in robot.turret_targets]
        self._time_back = False
        if sim.actors:
            rospy.set_param('~actor_names', sim.actors.poses()[0])
        self._srvs = [rospy.Service('~reset', Empty, self.on_reset),
                      rospy.Service('~reset_simulation', Empty, self.on_reset_simulation),
                      rospy.Service('~set_lidar', SetBool, self.on_set_lidar)]

    # ------------------------------------------------------------------ callbacks (threads)
    def on_wheel_command(self, msg: Float64, index: tuple[int, int]) -> None:
        v = conv.command_value(msg)
        if v is None:
            rospy.logwarn_throttle(5.0, 'omni_sim: dropped a non-finite wheel command')
            return
        with self._lock:
            self._wheel_cmd[index] = v

    def on_turret_command(self, msg: Float64, joint: tuple[int, str]) -> None:
        v = conv.command_value(msg)
        if v is None:
            rospy.logwarn_throttle(5.0, f'omni_sim: dropped a non-finite {joint[1]} command')
            return
        with self._lock:
            self._turret_cmd[joint] = v

    def on_set_lidar(self, req) -> SetBoolResponse:
        for sensors in [self.sensors, *self.more_sensors]:
            sensors.lidar_on = bool(req.data)
        rospy.logwarn(f'omni_sim: lidar {"on" if req.data else "silent (set_lidar false)"}')
        return SetBoolResponse(success=True, message='')

    def on_reset_simulation(self, req) -> EmptyResponse:
        self._time_back = True
        rospy.logwarn('omni_sim: reset_simulation: robot back at the spawn pose, sim time '
                      'back to 0')
        return self.on_reset(req)

    def on_reset(self, _req) -> EmptyResponse:
        self._reset_done.clear()
        self._reset_req.set()
        if not self._reset_done.wait(timeout=10.0):
            rospy.logwarn('omni_sim: reset not carried out within 10 s (wall)')
        return EmptyResponse()

    # ------------------------------------------------------------------ main loop
    def apply_inputs(self) -> None:
        with self._lock:
            wheel, self._wheel_cmd = self._wheel_cmd, {}
            turret, self._turret_cmd = self._turret_cmd, {}
        if self._reset_req.is_set():
            self._reset_req.clear()
            self.sim.reset(time_back=self._time_back)
            self._time_back = False
            self._reset_done.set()
            return
        for r in sorted({r for r, _ in wheel}):
            robot = self.sim.robots[r]
            targets = robot.wheel_targets.copy()
            for (rw, i), v in wheel.items():
                if rw == r:
                    targets[i] = v
            robot.set_wheel_velocities(targets)
        for (r, j), v in turret.items():
            self.sim.robots[r].set_turret_position(j, v)

    def spin(self) -> None:
        """Step, publish and pace the simulation until shutdown."""
        rtf = self.prm.real_time_factor
        wall0, sim0 = time.monotonic(), self.sim.time
        k = 0
        while not rospy.is_shutdown():
            self.apply_inputs()
            if self.sim.time < sim0:                     # reset_simulation: time went back
                wall0, sim0 = time.monotonic(), self.sim.time
            self.sim.step()
            k += 1
            self.sensors.publish_due(k)
            for sensors in self.more_sensors:
                sensors.publish_due(k)
            if rtf > 0.0:
                delay = wall0 + (self.sim.time - sim0) / rtf - time.monotonic()
                if delay > 0.0:
                    time.sleep(delay)
                elif delay < -BEHIND_RESYNC:
                    wall0, sim0 = time.monotonic(), self.sim.time


    def run(self) -> None:
        try:
            self.spin()
        except rospy.ROSInterruptException:
            pass
        finally:
            self.sim.close()


def make_node(params: SimParams) -> SimNode:
    """The world, the robot and the node; ValueError naming what cannot be built."""
    try:
        world = load_world(params.world)
    except SdfError as e:
        raise ValueError(f'unsupported world: {e}') from None
    if not rospy.has_param('robot_description'):
        raise ValueError('no robot_description parameter (the URDF) on the server')
    if params.gui and not os.environ.get('DISPLAY'):
        rospy.logwarn('omni_sim: ~gui is true but there is no DISPLAY; running headless')
        params = dataclasses.replace(params, gui=False)
    robots = robots_from_param(rospy.get_param('~robots', []))
    try:
        sim = OmniSim(rospy.get_param('robot_description'), world, params,
                      np.random.default_rng(params.seed), robots)
    except (ValueError, KeyError, RuntimeError) as e:
        raise ValueError(f'cannot build the simulation: {e}') from None
    where = ', '.join(f'{r.name or "robot"} at ({r.spec.x}, {r.spec.y}, {r.spec.yaw})'
                      for r in sim.robots)
    rospy.loginfo(f'omni_sim: world {params.world} ({len(world.collisions)} shapes), {where}, '
                  f'real_time_factor {params.real_time_factor}')
    return SimNode(params, sim)


def main() -> int:
    return run('omni_sim', SimParams, make_node, known=('robots',))
