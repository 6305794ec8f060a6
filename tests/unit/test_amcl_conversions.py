"""AMCL conversions: messages <-> core types (no ROS master needed)."""
import numpy as np
import pytest
from geometry_msgs.msg import PoseWithCovarianceStamped
from nav_msgs.msg import OccupancyGrid
from sensor_msgs.msg import LaserScan

from omni_common.se2 import yaw_from_quaternion
from omni_navigation.amcl import conversions as conv


def test_occupancy_grid_rows_and_origin():
    msg = OccupancyGrid()
    msg.info.width, msg.info.height, msg.info.resolution = 3, 2, 0.1
    msg.info.origin.position.x, msg.info.origin.position.y = -1.0, 2.0
    msg.data = [0, 100, -1, 0, 0, 100]
    m = conv.occupancy_map_from_msg(msg)
    assert m.data.tolist() == [[0, 100, -1], [0, 0, 100]]  # row 0 = lowest y
    assert m.world_to_cell(-0.85, 2.15) == (1, 1)
    assert m.occupied[0, 1] and m.free[1, 1] and not m.free[0, 2]
    msg.data = msg.data[:5]
    with pytest.raises(ValueError):
        conv.occupancy_map_from_msg(msg)


def test_scan_angles_and_rejects():
    msg = LaserScan()
    msg.angle_min, msg.angle_increment = -np.pi, np.pi / 180
    msg.angle_max = -np.pi + 359 * np.pi / 180
    msg.range_min, msg.range_max = 0.12, 5.0
    msg.ranges = [1.0] * 360
    scan = conv.scan_from_msg(msg, (-0.007, 0.0, 0.0))
    assert scan.angles[0] == -np.pi and scan.angles[90] == pytest.approx(-np.pi / 2)
    assert scan.laser_pose == (-0.007, 0.0, 0.0)
    msg.ranges = []
    with pytest.raises(ValueError, match="no beams"):
        conv.scan_from_msg(msg, (0, 0, 0))
    msg.ranges = [1.0] * 300                 # a scan cut short: its angles need 360
    with pytest.raises(ValueError, match="300 ranges.*need 360"):
        conv.scan_from_msg(msg, (0, 0, 0))
    msg.ranges, msg.range_max = [1.0], float("nan")
    with pytest.raises(ValueError, match="range limits"):
        conv.scan_from_msg(msg, (0, 0, 0))


@pytest.mark.parametrize("values, says", [
    ({"x": float("nan")}, "not finite"), ({"w": float("inf")}, "not finite"),
    ({"w": 0.0}, "zero quaternion"), ({"cxx": -0.5}, "not positive semi-definite"),
    ({"cxy": 0.9}, "not positive semi-definite"), ({"cov_inf": True}, "not finite"),
])
def test_bad_initial_poses_are_refused_naming_the_fault(values, says):
    msg = PoseWithCovarianceStamped()
    msg.pose.pose.position.x = values.get("x", 1.0)
    msg.pose.pose.orientation.w = values.get("w", 1.0)
    c = np.zeros(36)
    c[0], c[7], c[35] = values.get("cxx", 0.25), 0.25, 0.07
    c[1] = c[6] = values.get("cxy", 0.0)
    if values.get("cov_inf"):
        c[35] = float("inf")
    msg.pose.covariance = c.tolist()
    with pytest.raises(ValueError, match=says):
        conv.initial_pose_from_msg(msg)


def test_initial_pose_with_a_non_normalised_quaternion_keeps_its_heading():
    msg = PoseWithCovarianceStamped()
    msg.pose.pose.orientation.z = msg.pose.pose.orientation.w = 2.0     # 90 deg, length 2.83
    mean, _ = conv.initial_pose_from_msg(msg)
    assert mean[2] == pytest.approx(np.pi / 2)


def test_pose_with_covariance_round_trip():
    cov = np.array([[0.04, 0.01, 0.0], [0.01, 0.09, 0.0], [0.0, 0.0, 0.02]])
    msg = conv.pose_with_cov_msg(np.array([1.0, -2.0, 3.0]), cov, "map", None)
    assert msg.header.frame_id == "map"
    c = np.reshape(msg.pose.covariance, (6, 6))
    assert c[0, 0] == 0.04 and c[0, 1] == 0.01 and c[5, 5] == 0.02 and c[2, 2] == 0.0
    mean, back = conv.initial_pose_from_msg(msg)
    np.testing.assert_allclose(mean, [1.0, -2.0, 3.0])
    np.testing.assert_allclose(back, cov)
    bad = PoseWithCovarianceStamped()
    bad.pose.pose.orientation.w = 1.0
    bad.pose.pose.position.x = float("nan")
    with pytest.raises(ValueError):
        conv.initial_pose_from_msg(bad)


def test_particle_cloud_headings():
    poses = np.array([[0.0, 1.0, 0.5], [2.0, 3.0, -3.0]])
    msg = conv.particle_cloud_msg(poses, "map", None)
    assert len(msg.poses) == 2
    q = msg.poses[1].orientation
    assert yaw_from_quaternion(q.x, q.y, q.z, q.w) == pytest.approx(-3.0)
    assert msg.poses[1].position.y == 3.0
