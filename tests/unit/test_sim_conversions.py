"""omni_sim.conversions: the messages carry the core's numbers, frames and covariances."""
import math

import numpy as np
import pytest
from std_msgs.msg import Float64

from omni_sim import conversions as conv
from omni_sim.params import SimParams
from omni_sim.sensors import ImuSample
from omni_sim.sim_core import GroundTruth


def test_scan_template_covers_the_full_circle():
    prm = SimParams(scan_rate=7.0)
    m = conv.scan_msg(conv.scan_template('sensor_lidar', prm), 12.5, np.full(360, 2.0))
    assert m.header.frame_id == 'sensor_lidar' and m.header.stamp.to_sec() == 12.5
    assert m.angle_min == -math.pi
    assert m.angle_increment == pytest.approx(math.radians(1.0))
    assert m.angle_min + 360 * m.angle_increment == pytest.approx(math.pi)
    assert m.angle_max == pytest.approx(math.pi - math.radians(1.0))
    assert (m.range_min, m.range_max) == (0.12, 5.0)
    assert m.scan_time == pytest.approx(29 * 0.005)        # 7 Hz rounds to 29 steps of 5 ms
    assert len(m.ranges) == 360


def test_imu_message_and_covariances():
    prm = SimParams(imu_gyro_noise=0.02, imu_accel_noise=0.1, imu_orientation_noise=0.003)
    s = ImuSample(np.array([0.0, 0.0, math.sin(0.2), math.cos(0.2)]), np.array([0.1, 0.2, 0.3]),
                  np.array([0.0, 0.0, 9.81]))
    m = conv.imu_msg(3.0, s, 'sensor_imu', prm)
    assert m.header.frame_id == 'sensor_imu'
    assert (m.orientation.z, m.orientation.w) == (math.sin(0.2), math.cos(0.2))
    assert (m.angular_velocity.x, m.angular_velocity.z) == (0.1, 0.3)
    assert m.linear_acceleration.z == 9.81
    np.testing.assert_allclose(np.reshape(m.angular_velocity_covariance, (3, 3)),
                               np.eye(3) * 0.02 ** 2)
    np.testing.assert_allclose(np.reshape(m.linear_acceleration_covariance, (3, 3)),
                               np.eye(3) * 0.1 ** 2)
    np.testing.assert_allclose(np.reshape(m.orientation_covariance, (3, 3)),
                               np.eye(3) * 0.003 ** 2)


def test_odometry_message():
    gt = GroundTruth(np.array([1.0, 2.0, 0.0]), np.array([0.0, 0.0, 0.0, 1.0]),
                     np.array([0.3, -0.1, 0.0]), np.array([0.0, 0.0, 0.5]))
    m = conv.odometry_msg(4.0, gt, 'world', 'base_footprint')
    assert (m.header.frame_id, m.child_frame_id) == ('world', 'base_footprint')
    assert (m.pose.pose.position.x, m.pose.pose.position.y) == (1.0, 2.0)
    assert (m.twist.twist.linear.x, m.twist.twist.linear.y, m.twist.twist.angular.z) == \
        (0.3, -0.1, 0.5)


def test_command_value_drops_non_finite():
    assert conv.command_value(Float64(1.5)) == 1.5
    assert conv.command_value(Float64(float('nan'))) is None
    assert conv.command_value(Float64(float('inf'))) is None


def test_camera_messages():
    rgb = np.zeros((4, 6, 3), dtype=np.uint8)
    rgb[1, 2] = (10, 20, 30)
    img = conv.image_msg(1.0, rgb, 'sensor_cam')
    assert (img.height, img.width, img.step, img.encoding) == (4, 6, 18, 'rgb8')
    assert img.data[(1 * 6 + 2) * 3:(1 * 6 + 2) * 3 + 3] == bytes([10, 20, 30])
    k = np.array([[5.0, 0, 3], [0, 5.0, 2], [0, 0, 1]])
    info = conv.camera_info_msg(1.0, k, 6, 4, 'sensor_cam')
    assert list(info.K) == k.reshape(-1).tolist()
    assert list(info.P) == [5.0, 0, 3, 0, 0, 5.0, 2, 0, 0, 0, 1, 0]
