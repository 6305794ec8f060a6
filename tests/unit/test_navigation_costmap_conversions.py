"""Message conversions of the costmaps: laser scans to points, costmaps to OccupancyGrid."""
import math

import numpy as np
import pytest
from sensor_msgs.msg import LaserScan

from omni_common.se2 import compose
from omni_navigation.costmap import Costmap2D
from omni_navigation.costmap.conversions import laser_points, occupancy_grid_msg


def scan(ranges):
    msg = LaserScan()
    msg.angle_min, msg.angle_increment = -math.pi, 2 * math.pi / len(ranges)
    msg.range_min, msg.range_max = 0.12, 5.0
    msg.ranges = ranges
    return msg


def test_laser_points_drop_nan_and_clear_inf_only_when_valid():
    msg = scan([1.0, float("inf"), float("nan"), 0.05])  # angles -pi, -pi/2, 0, pi/2
    hits, ends = laser_points(msg, inf_is_valid=False)
    np.testing.assert_allclose(hits, [[-1.0, 0.0]], atol=1e-12)
    assert len(ends) == 1
    hits, ends = laser_points(msg, inf_is_valid=True)
    assert len(hits) == 1
    np.testing.assert_allclose(ends, [[-1.0, 0.0], [0.0, -5.0]], atol=1e-12)


def test_poses_into_another_frame_are_a_rigid_motion():
    tf = np.array([1.0, 2.0, math.pi / 2])
    out = compose(tf, np.array([[1.0, 0.0, 0.0], [0.0, 1.0, math.pi]]))
    np.testing.assert_allclose(out[:, :2], [[1.0, 3.0], [0.0, 2.0]], atol=1e-12)
    assert out[0, 2] == pytest.approx(math.pi / 2)
    assert abs(out[1, 2]) == pytest.approx(math.pi / 2)


def test_occupancy_grid_message_layout():
    cm = Costmap2D(3, 2, 0.5, -1.0, 2.0)
    cm.data[1, 2] = 254
    cm.data[0, 0] = 255
    msg = occupancy_grid_msg(cm, "map", None)
    assert (msg.info.width, msg.info.height, msg.info.resolution) == (3, 2, 0.5)
    assert (msg.info.origin.position.x, msg.info.origin.position.y) == (-1.0, 2.0)
    assert msg.data == [-1, 0, 0, 0, 0, 100]
