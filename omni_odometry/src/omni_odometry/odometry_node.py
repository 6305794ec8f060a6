"""omni_odometry: /odom and tf odom -> base_footprint from the rim encoders, the IMU or the sim.

/odom carries the twist in the body frame, stamped with the source message's stamp; the estimate
itself takes every sample, whatever ~publish_rate.

The estimate resets to the origin (log line) when the stamps of a source go back in time
(simulator reset or a restarted bag). Bad messages are dropped with a throttled warning naming
the fault, the estimate untouched: joint states lacking a rim joint (joints are matched by name,
in any order), with fewer positions than names, NaN / inf positions or a zero stamp; IMU messages
without a finite yaw rate or orientation, or with a zero stamp (an unusable orientation, e.g. a
zero quaternion, is warned about and only the yaw rate is used).

ROS API: docs/odometry.md#ros-api-omni_odometry, generated from ``API`` below.
"""
from __future__ import annotations

import threading

import rospy
from geometry_msgs.msg import TransformStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import Imu, JointState

from omni_common.api import NodeApi, ParamSet, Tf, Topic
from omni_common.node import run
from omni_common.publisher_ros import TransformBroadcaster, direct_publisher
from omni_kinematics.kinematics import default_drive
from omni_odometry.conversions import (
    Rejected,
    fill_odometry,
    fill_transform,
    ground_truth_from_msg,
    imu_from_msg,
    joints_from_msg,
    stamp_parts,
)
from omni_odometry.ground_truth import ground_truth_estimate
from omni_odometry.odometry import PublishThrottle, StampMonitor, WheelOdometry
from omni_odometry.params import OdometryParams

API = NodeApi(
    name='omni_odometry', page='docs/odometry.md',
    summary='/odom and tf odom -> base_footprint from the rim encoders, the IMU or the sim.',
    params=(ParamSet(OdometryParams),),
    subscribes=(
        Topic('omni_car/joint_states', 'sensor_msgs/JointState',
              'the four <wheel>_rim_joint positions, picked by name (modes encoders, '
              'encoders_imu)'),
        Topic('omni_car/imu/data', 'sensor_msgs/Imu',
              'yaw rate and orientation yaw, axes parallel to base_link (mode encoders_imu)'),
        Topic('ground_truth/odom', 'nav_msgs/Odometry',
              "the simulator's pose in ~ground_truth_frame (mode ground_truth)")),
    publishes=(Topic('odom', 'nav_msgs/Odometry',
                     'frame ~odom_frame, child ~base_frame, twist in the body frame, at most '
                     '~publish_rate'),),
    tf_provides=(Tf('~odom_frame', '~base_frame', 'with each /odom, when ~publish_tf'),))


class OdometryNode:
    def __init__(self, params: OdometryParams):
        self.params = params
        self.lock = threading.Lock()
        # sent from the callback threads at once (omni_common.publisher_ros, docs/speed.md)
        self.pub = direct_publisher('odom', Odometry)
        self.tf = TransformBroadcaster() if params.publish_tf else None
        self.stamps = StampMonitor()
        self.throttle = PublishThrottle(params.publish_rate)
        self.source_stamps = {}         # float stamp of a waiting joint sample -> its rospy.Time
        if params.mode == 'ground_truth':
            self.odometry = None
            self.subs = [rospy.Subscriber('ground_truth/odom', Odometry, self.on_ground_truth,
                                          queue_size=50)]
        else:
            kinematics, mapping = default_drive()
            self.joint_names = mapping.rim_joint_names
            self.odometry = WheelOdometry(kinematics, mapping, params)
            self.subs = [rospy.Subscriber('omni_car/joint_states', JointState, self.on_joints,
                                          queue_size=50)]
            if params.mode == 'encoders_imu':
                self.subs.append(rospy.Subscriber('omni_car/imu/data', Imu, self.on_imu,
                                                  queue_size=50))
        rospy.loginfo('omni_odometry: mode %s, %s -> %s, slip %.3f, tf %s', params.mode,
                      params.odom_frame, params.base_frame, params.slip, params.publish_tf)

    def time_went_back(self, source: str, stamp: float) -> bool:
        """True (and everything reset) when ``source``'s stamp is older than its previous one."""
        last = self.stamps.went_back(source, stamp)
        if last is None:
            return False
        rospy.logwarn('omni_odometry: %s stamp went back from %.3f to %.3f s: resetting odometry',
                      source, last, stamp)
        if self.odometry is not None:
            self.odometry.reset()
        return True

    def on_joints(self, msg: JointState) -> None:
        sample = joints_from_msg(msg, self.joint_names)
        if sample is None:  # none of the rims: another source's joints (the rollers')
            return
        if isinstance(sample, Rejected):
            rospy.logwarn_throttle(5.0, 'omni_odometry: dropped joint_states: %s', sample.reason)
            return
        with self.lock:
            self.time_went_back('joint_states', sample.stamp)
            if len(self.source_stamps) > 1000:
                self.source_stamps.clear()
            self.source_stamps[sample.stamp] = msg.header.stamp
            estimates = self.odometry.add_joints(sample.stamp, sample.positions,
                                                 sample.velocities)
            self.publish(estimates)
            notices = self.odometry.take_notices()
        for notice in notices:
            rospy.logwarn_throttle(5.0, f'omni_odometry: {notice}')

    def on_imu(self, msg: Imu) -> None:
        sample = imu_from_msg(msg)
        if isinstance(sample, Rejected):
            rospy.logwarn_throttle(5.0, 'omni_odometry: dropped IMU message: %s', sample.reason)
            return
        if sample.note:
            rospy.logwarn_throttle(5.0, 'omni_odometry: IMU orientation not used: %s',
                                   sample.note)
        with self.lock:
            if self.time_went_back('imu', sample.stamp):
                return
            estimates = self.odometry.add_imu(sample.stamp, sample.yaw_rate, sample.yaw,
                                              sample.yaw_variance)
            self.publish(estimates)
            notices = self.odometry.take_notices()
        for notice in notices:
            rospy.logwarn_throttle(5.0, f'omni_odometry: {notice}')

    def on_ground_truth(self, msg: Odometry) -> None:
        data = ground_truth_from_msg(msg, self.params.ground_truth_frame)
        if isinstance(data, Rejected):
            rospy.logwarn_throttle(5.0, 'omni_odometry: dropped ground truth: %s', data.reason)
            return
        stamp, pose, twist = data
        with self.lock:
            self.time_went_back('ground_truth', stamp)
            self.source_stamps[stamp] = msg.header.stamp
            self.publish([ground_truth_estimate(stamp, pose, twist)])

    def publish(self, estimates) -> None:
        """/odom and tf for each estimate, in order, with its source stamp (caller holds lock)."""
        p = self.params
        if rospy.is_shutdown():  # a callback still running while the node shuts down
            return
        for estimate in estimates:
            stamp = self.source_stamps.pop(estimate.stamp, None)
            if not self.throttle.due(estimate.stamp):
                continue
            if stamp is None:
                stamp = rospy.Time(*stamp_parts(estimate.stamp))
            msg = Odometry()
            fill_odometry(msg, estimate, p.odom_frame, p.base_frame, stamp)
            try:
                self.pub.publish(msg)
                if self.tf is not None:
                    tf_msg = TransformStamped()
                    fill_transform(tf_msg, estimate, p.odom_frame, p.base_frame, stamp)
                    self.tf.sendTransform(tf_msg)
            except rospy.ROSException:
                if rospy.is_shutdown():  # the topic closed under us at shutdown: nothing lost
                    return
                raise


def main() -> int:
    return run('omni_odometry', OdometryParams, OdometryNode)
