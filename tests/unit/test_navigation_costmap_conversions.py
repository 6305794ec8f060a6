"""Message conversions of the costmaps: scans and clouds to points, tf to rigid motions,
costmaps to OccupancyGrid and OccupancyGridUpdate; PointCloud2 marking with height filtering."""
import io
import math

import numpy as np
import pytest
import rospy
from geometry_msgs.msg import TransformStamped
from map_msgs.msg import OccupancyGridUpdate
from nav_msgs.msg import OccupancyGrid
from sensor_msgs.msg import LaserScan, PointCloud2, PointField

from omni_common.conversions import OccupancyGridArray
from omni_common.se2 import compose
from omni_navigation.costmap import LETHAL_OBSTACLE, Costmap2D, Observation, build_costmap
from omni_navigation.costmap.conversions import (
    cloud2_points,
    laser_points,
    occupancy_grid_msg,
    occupancy_update_msg,
    rigid_from_transform,
    update_from_msg,
)


def scan(ranges):
    msg = LaserScan()
    msg.angle_min, msg.angle_increment = -math.pi, 2 * math.pi / len(ranges)
    msg.range_min, msg.range_max = 0.12, 5.0
    msg.ranges = ranges
    return msg


def test_laser_points_drop_nan_and_clear_inf_only_when_valid():
    msg = scan([1.0, float("inf"), float("nan"), 0.05])  # angles -pi, -pi/2, 0, pi/2
    hits, ends = laser_points(msg, inf_is_valid=False)
    np.testing.assert_allclose(hits, [[-1.0, 0.0, 0.0]], atol=1e-12)  # in the laser's plane
    assert len(ends) == 1
    hits, ends = laser_points(msg, inf_is_valid=True)
    assert len(hits) == 1
    np.testing.assert_allclose(ends, [[-1.0, 0.0, 0.0], [0.0, -5.0, 0.0]], atol=1e-12)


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
    msg = occupancy_grid_msg(cm, "map", rospy.Time(12, 5))
    assert (msg.info.width, msg.info.height, msg.info.resolution) == (3, 2, 0.5)
    assert (msg.info.origin.position.x, msg.info.origin.position.y) == (-1.0, 2.0)
    assert msg.data.tolist() == [-1, 0, 0, 0, 0, 100]
    # an array on our side, the plain message on the wire: a list-based one serialises alike
    # and a subscriber of either class reads the same cells
    plain = OccupancyGrid(header=msg.header, info=msg.info, data=[-1, 0, 0, 0, 0, 100])
    ours, theirs = io.BytesIO(), io.BytesIO()
    msg.serialize(ours)
    plain.serialize(theirs)
    assert ours.getvalue() == theirs.getvalue()
    assert OccupancyGridArray().deserialize(theirs.getvalue()).data.tolist() == plain.data
    assert list(OccupancyGrid().deserialize(ours.getvalue()).data) == plain.data


def hand_made_cloud(points, big_endian=False):
    """A PointCloud2 of (x, y, z, intensity) float32 points, 20 bytes each (4 of padding),
    laid out by hand as a driver would."""
    order = ">" if big_endian else "<"
    dtype = np.dtype({"names": ["x", "y", "z", "intensity"],
                      "formats": [order + "f4"] * 4, "offsets": [0, 4, 8, 16],
                      "itemsize": 20})
    rows = np.zeros(len(points), dtype=dtype)
    for i, name in enumerate(("x", "y", "z")):
        rows[name] = [p[i] for p in points]
    rows["intensity"] = 7.0
    msg = PointCloud2()
    msg.height, msg.width = 1, len(points)
    msg.fields = [PointField("x", 0, PointField.FLOAT32, 1),
                  PointField("y", 4, PointField.FLOAT32, 1),
                  PointField("z", 8, PointField.FLOAT32, 1),
                  PointField("intensity", 16, PointField.FLOAT32, 1)]
    msg.is_bigendian, msg.point_step, msg.row_step = big_endian, 20, 20 * len(points)
    msg.data = rows.tobytes()
    return msg


def test_pointcloud2_parse_any_layout_and_drop_nan():
    pts = [(1.0, 2.0, 0.5), (float("nan"), 0.0, 0.0), (-3.0, 0.25, 1.5)]
    for big in (False, True):
        out = cloud2_points(hand_made_cloud(pts, big))
        np.testing.assert_allclose(out, [pts[0], pts[2]])
    bad = hand_made_cloud(pts)
    bad.fields = bad.fields[:2]
    with pytest.raises(ValueError, match="x, y, z"):
        cloud2_points(bad)


def test_rigid_transform_of_a_tilted_sensor():
    t = TransformStamped()
    t.transform.translation.x, t.transform.translation.z = 1.0, 0.3
    # 90 deg about z, then points move to the sensor's pose
    t.transform.rotation.z, t.transform.rotation.w = math.sin(math.pi / 4), math.cos(math.pi / 4)
    rot, origin = rigid_from_transform(t)
    np.testing.assert_allclose(np.array([[1.0, 0.0, 0.0]]) @ rot.T + origin,
                               [[1.0, 1.0, 0.3]], atol=1e-12)


def test_pointcloud2_marking_and_height_filtering():
    """A hand-made cloud from a sensor 0.3 m up at (0, 0): points whose height in the costmap's
    frame lies outside the source's [min_obstacle_height, max_obstacle_height] = [0.1, 1.0]
    mark nothing, nor those above the layer's max_obstacle_height 0.8, nor those beyond
    obstacle_range (3-D distance from the sensor); the rest mark their cells lethal."""
    _, lc = build_costmap({
        "width": 4.0, "height": 4.0, "resolution": 0.1, "origin_x": -2.0, "origin_y": -2.0,
        "robot_radius": 0.05, "footprint_padding": 0.0, "inflation_radius": 0.0,
        "plugins": [{"name": "obstacles", "type": "costmap_2d::ObstacleLayer"}],
        "obstacles": {"max_obstacle_height": 0.8, "observation_sources": "cloud",
                      "cloud": {"data_type": "PointCloud2", "marking": True,
                                "min_obstacle_height": 0.1, "max_obstacle_height": 1.0,
                                "obstacle_range": 1.5}}})
    layer = lc.layer("obstacles")
    assert layer.params.observation_sources[0].data_type == "PointCloud2"
    # (x, y, z) in the sensor frame; the sensor sits at height 0.3 in the costmap's frame
    sensor = [(1.05, 0.05, 0.0),     # z 0.3: marks (1.05, 0.05)
              (0.55, -0.55, -0.25),  # z 0.05 < 0.1: dropped by the source
              (-0.55, 0.55, 0.3),    # z 0.6: marks
              (0.05, 1.05, 0.6),     # z 0.9: within the source's 1.0, above the layer's 0.8
              (-1.05, -1.05, 1.0),   # z 1.3 > 1.0: dropped by the source
              (1.55, 0.05, 0.0)]     # 1.55 m from the sensor >= obstacle_range 1.5
    pts = cloud2_points(hand_made_cloud(sensor)) + np.array([0.0, 0.0, 0.3])
    layer.add_observation("cloud", Observation((0.0, 0.0, 0.3), pts, obstacle_range=1.5,
                                               marking=True, clearing=False, stamp=1.0), 1.0)
    lc.update_map(0.0, 0.0, 0.0)
    marked = {tuple(np.round(c, 2)) for c in zip(*lc.master.map_to_world(
        *np.nonzero(lc.master.data.T == LETHAL_OBSTACLE)), strict=True)}
    assert marked == {(1.05, 0.05), (-0.55, 0.55)}, marked


def test_costmap_update_message_round_trip():
    cm = Costmap2D(6, 5, 0.1)
    cm.data[2, 3] = 254
    cm.data[3, 4] = 255
    msg = occupancy_update_msg(cm, (2, 1, 5, 4), "map", None)
    assert (msg.x, msg.y, msg.width, msg.height) == (2, 1, 3, 3)
    x, y, data = update_from_msg(msg)
    assert (x, y) == (2, 1) and data[1, 1] == 100 and data[2, 2] == -1 and data.sum() == 99
    bad = OccupancyGridUpdate(x=0, y=0, width=2, height=2, data=[0])
    with pytest.raises(ValueError, match="2 x 2"):
        update_from_msg(bad)
