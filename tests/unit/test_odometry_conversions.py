"""omni_odometry conversions: joints by name, IMU validity, ground-truth frame, ROS covariances."""
import math

import numpy as np
import pytest
import rospy
from nav_msgs.msg import Odometry
from sensor_msgs.msg import Imu, JointState

from omni_common.se2 import quaternion_from_yaw, yaw_from_quaternion
from omni_odometry.conversions import (
    Rejected,
    fill_odometry,
    ground_truth_from_msg,
    imu_from_msg,
    joints_from_msg,
)
from omni_odometry.odometry import OdomEstimate

RIMS = ['front_left_rim_joint', 'front_right_rim_joint', 'rear_left_rim_joint',
        'rear_right_rim_joint']


def joint_msg(names, pos, vel=()):
    msg = JointState(name=names, position=pos, velocity=list(vel))
    msg.header.stamp = rospy.Time(12, 500_000_000)
    return msg


def test_rim_joints_picked_by_name_among_all_joints():
    names = ['joint_1_link', 'rear_right_rim_joint', 'front_left_roller_0_joint',
             'front_left_rim_joint', 'rear_left_rim_joint', 'front_right_rim_joint']
    s = joints_from_msg(joint_msg(names, [9, 4, 8, 1, 3, 2], [0, 40, 0, 10, 30, 20]), RIMS)
    assert s.stamp == pytest.approx(12.5)
    np.testing.assert_array_equal(s.positions, [1, 2, 3, 4])
    np.testing.assert_array_equal(s.velocities, [10, 20, 30, 40])
    assert joints_from_msg(joint_msg(names, [9, 4, 8, 1, 3, 2]), RIMS).velocities is None


@pytest.mark.parametrize('names, pos, reason', [
    (RIMS[:3], [0, 0, 0], 'lacks rear_right_rim_joint'),
    (RIMS, [0, 0, 0], 'fewer positions'),
    (RIMS, [0, math.nan, 0, 0], 'NaN'),
    (RIMS, [0, 0, math.inf, 0], 'NaN/inf'),
])
def test_bad_joint_states_rejected(names, pos, reason):
    out = joints_from_msg(joint_msg(names, pos), RIMS)
    assert isinstance(out, Rejected) and reason in out.reason


def test_joint_states_of_another_publisher_are_not_ours():
    """The simulator publishes the rollers' joints in messages of their own (as a gripper's
    driver would on a real robot): no rim in it, so nothing to reject and nothing to use."""
    names = [f'front_left_roller_{i}_joint' for i in range(8)]
    assert joints_from_msg(joint_msg(names, list(range(8))), RIMS) is None
    msg = joint_msg(names[:2], [0, 0])
    msg.header.stamp = rospy.Time(0)
    assert joints_from_msg(msg, RIMS) is None
    assert isinstance(joints_from_msg(joint_msg(names + RIMS[:1], list(range(9))), RIMS),
                      Rejected)


def test_joint_states_with_a_zero_stamp_rejected():
    """A zero stamp (an unstamped message) would look like time going back: dropped."""
    msg = joint_msg(RIMS, [1, 2, 3, 4])
    msg.header.stamp = rospy.Time(0)
    out = joints_from_msg(msg, RIMS)
    assert isinstance(out, Rejected) and 'zero stamp' in out.reason


def imu_msg(yaw=0.7, rate=0.3, orientation_cov=0.0004, no_orientation=False):
    msg = Imu()
    msg.header.stamp = rospy.Time(3)
    q = quaternion_from_yaw(yaw)
    msg.orientation.x, msg.orientation.y, msg.orientation.z, msg.orientation.w = q
    msg.orientation_covariance = [-1.0 if no_orientation else orientation_cov] + [0.0] * 7 + \
        [orientation_cov]
    msg.angular_velocity.z = rate
    return msg


def test_imu_orientation_rate_and_covariance():
    s = imu_from_msg(imu_msg(yaw=-3.0))
    assert s.yaw == pytest.approx(-3.0) and s.yaw_rate == pytest.approx(0.3)
    assert s.yaw_variance == pytest.approx(0.0004)
    s = imu_from_msg(imu_msg(no_orientation=True))
    assert s.yaw is None and s.yaw_rate == pytest.approx(0.3)
    assert imu_from_msg(imu_msg(orientation_cov=0.0)).yaw_variance is None   # unknown
    assert isinstance(imu_from_msg(imu_msg(rate=math.nan, no_orientation=True)), Rejected)


@pytest.mark.parametrize('quat', [(0.0, 0.0, 0.0, 0.0), (math.nan, 0.0, 0.0, 1.0),
                                  (0.0, 0.0, math.inf, 1.0), (0.01, 0.0, 0.0, 0.01)])
def test_imu_with_an_unusable_quaternion_keeps_the_rate_and_says_why(quat):
    msg = imu_msg(rate=0.25)
    o = msg.orientation
    o.x, o.y, o.z, o.w = quat
    s = imu_from_msg(msg)
    assert s.yaw is None and s.yaw_variance is None and s.yaw_rate == pytest.approx(0.25)
    assert 'not a rotation' in s.note
    msg.angular_velocity.z = math.nan                        # nothing usable left: dropped
    out = imu_from_msg(msg)
    assert isinstance(out, Rejected) and 'not a rotation' in out.reason
    assert imu_from_msg(imu_msg()).note == ''


def test_imu_with_a_zero_stamp_rejected():
    msg = imu_msg()
    msg.header.stamp = rospy.Time(0)
    out = imu_from_msg(msg)
    assert isinstance(out, Rejected) and 'zero stamp' in out.reason


def gt_msg(frame='world'):
    msg = Odometry()
    msg.header.frame_id = frame
    msg.header.stamp = rospy.Time(5)
    msg.pose.pose.position.x, msg.pose.pose.position.y = 1.0, -2.0
    q = msg.pose.pose.orientation
    q.x, q.y, q.z, q.w = quaternion_from_yaw(2.5)
    msg.twist.twist.linear.x, msg.twist.twist.angular.z = 0.3, -0.1
    return msg


def test_ground_truth_pose_and_frame():
    stamp, pose, twist = ground_truth_from_msg(gt_msg(), 'world')
    assert stamp == 5.0
    np.testing.assert_allclose(pose, [1.0, -2.0, 2.5])
    np.testing.assert_allclose(twist, [0.3, 0.0, -0.1])
    out = ground_truth_from_msg(gt_msg('odom'), 'world')
    assert isinstance(out, Rejected) and 'frame' in out.reason


def test_fill_odometry_layout():
    cov = np.array([[0.1, 0.01, 0.02], [0.01, 0.2, 0.03], [0.02, 0.03, 0.3]])
    est = OdomEstimate(1.0, np.array([1.0, 2.0, -3.1]), np.array([0.1, 0.2, 0.3]), cov, cov * 2)
    msg = Odometry()
    fill_odometry(msg, est, 'odom', 'base_footprint', rospy.Time(1))
    assert (msg.header.frame_id, msg.child_frame_id) == ('odom', 'base_footprint')
    o = msg.pose.pose.orientation
    assert yaw_from_quaternion(o.x, o.y, o.z, o.w) == pytest.approx(-3.1)
    c = np.array(msg.pose.covariance).reshape(6, 6)
    assert c[0, 0] == 0.1 and c[1, 1] == 0.2 and c[5, 5] == 0.3
    assert c[0, 5] == 0.02 and c[5, 1] == 0.03 and c[0, 1] == 0.01
    assert c[2, 2] > 1e3                                     # z, roll, pitch not estimated
    assert msg.twist.twist.linear.y == 0.2 and np.array(msg.twist.covariance)[35] == 0.6


@pytest.mark.parametrize('secs, nsecs', [(12, 340_000_000), (0, 5_000_000), (99999, 995_000_000),
                                         (7, 999_999_999)])
def test_stamp_round_trip_is_exact(secs, nsecs):
    from omni_odometry.conversions import stamp_parts
    assert stamp_parts(rospy.Time(secs, nsecs).to_sec()) == (secs, nsecs)
