"""omni_ik: body twist commands to the four rim joint velocity controllers of omni_car.

A /cmd_vel with NaN/inf, or one that would need wheels 1000 times faster than ~max_wheel_speed,
is dropped with a throttled warning naming it (the last good command stays until
~cmd_timeout); a command over the limit is scaled down (throttled info). With
~max_wheel_acceleration the wheel commands move towards the command (or to zero at the timeout)
at most that fast, all wheels by one factor, as a motor driver's ramp.

ROS API: docs/kinematics.md#ros-api-omni_ik, generated from ``API`` below.
"""
from __future__ import annotations

import threading

import rospy
from geometry_msgs.msg import Twist
from std_msgs.msg import Float64

from omni_common.api import NodeApi, ParamSet, Topic
from omni_common.conversions import twist_from_msg
from omni_common.node import run
from omni_common.publisher_ros import direct_publisher
from omni_kinematics.ik import ChangeSender, IkParams, WheelCommander
from omni_kinematics.kinematics import default_drive

API = NodeApi(
    name='omni_ik', page='docs/kinematics.md',
    summary='Body twist commands to the four rim joint velocity controllers of omni_car.',
    params=(ParamSet(IkParams),),
    subscribes=(Topic('cmd_vel', 'geometry_msgs/Twist',
                      'body twist: linear.x/y [m/s], angular.z [rad/s]; other fields ignored'),),
    publishes=(Topic('omni_car/<wheel>_joint_velocity_controller/command', 'std_msgs/Float64',
                     'rim joint velocity [rad/s], URDF sign: each change (computed at ~rate), '
                     'an unchanged one again at ~keepalive_rate',
                     computed='command_topic(wheel), wheel in front_left, front_right, '
                     'rear_left, rear_right'),))


def command_topic(wheel: str) -> str:
    return f'omni_car/{wheel}_joint_velocity_controller/command'


class IkNode:
    def __init__(self, params: IkParams):
        kinematics, mapping = default_drive()
        self.commander = WheelCommander(kinematics, mapping, params)
        self.lock = threading.Lock()
        self.pubs = [direct_publisher(command_topic(w), Float64) for w in mapping.joint_names]
        self.sender = ChangeSender(params.keepalive_rate)
        self.sub = rospy.Subscriber('cmd_vel', Twist, self.on_cmd_vel, queue_size=1)
        # reset=True: the timer goes on when sim time jumps back (a simulator reset)
        self.timer = rospy.Timer(rospy.Duration(1.0 / params.rate), self.on_timer, reset=True)
        rospy.on_shutdown(self.stop)
        rospy.loginfo('omni_ik: R=%.4f m r=%.4f m, max_wheel_speed %.1f rad/s, timeout %.2f s',
                      kinematics.R, kinematics.r, params.max_wheel_speed, params.cmd_timeout)

    def on_cmd_vel(self, msg: Twist) -> None:
        now = rospy.get_time()
        with self.lock:
            rejected = self.commander.set_command(now, twist_from_msg(msg))
            scale = self.commander.saturation()
        if rejected:
            rospy.logwarn_throttle(5.0, f'omni_ik: dropped a /cmd_vel: {rejected}')
            return
        if scale < 1.0:
            rospy.loginfo_throttle(10.0, f'omni_ik: /cmd_vel over max_wheel_speed, scaled by '
                                         f'{scale:.3f}')
        self.publish_wheels(now)

    def on_timer(self, _event) -> None:
        self.publish_wheels(rospy.get_time())

    def publish_wheels(self, now: float) -> None:
        # sent under the lock: the /cmd_vel callback and the timer both publish, and a command
        # overtaken by a newer one would otherwise stay until the next change or keepalive
        with self.lock:
            wheels = self.commander.joint_velocities(now)
            if not self.sender.due(now, wheels):
                return
            for pub, w in zip(self.pubs, wheels, strict=True):
                pub.publish(Float64(float(w)))

    def stop(self) -> None:
        self.timer.shutdown()
        for pub in self.pubs:
            pub.publish(Float64(0.0))


def main() -> int:
    return run('omni_ik', IkParams, IkNode)
