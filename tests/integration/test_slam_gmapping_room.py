#!/usr/bin/env python3
"""slam_gmapping maps a rectangle room from synthetic scans and exact odometry.

The test node is the robot: it drives /clock, tf odom -> base_footprint along a loop, the static
base_footprint -> sensor_lidar, and /scan ray-cast in the room (360 beams over the full circle,
range 0.12..5 m so that far beams are +inf, a few NaN beams, noise sigma 0.01 m). The node runs
with the report's gmapping_params.yaml unchanged. Checked: the published map's occupied cells lie
on the true walls, the walls are seen, the room inside is free, dynamic_map serves the same map,
and map -> odom stays near identity (odometry is exact).

Run: ``source scripts/env.sh && rostest --text tests/integration/slam_gmapping_room.test``
"""
import time
import unittest

import numpy as np
import rospy
import tf2_ros
from geometry_msgs.msg import TransformStamped
from nav_msgs.msg import OccupancyGrid
from nav_msgs.srv import GetMap
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import LaserScan

from omni_common.se2 import compose, quaternion_from_yaw, yaw_from_quaternion

ROOM = (-1.0, -1.0, 5.0, 3.0)            # xmin, ymin, xmax, ymax of the inner wall faces [m]
LASER = (-0.0071, 0.0, 0.0)              # base_footprint -> sensor_lidar (x, y, yaw)
WAYPOINTS = [(0, 0, 0), (3.5, 0, 0), (3.5, 0, 1.57), (3.5, 2, 1.57), (3.5, 2, 3.14),
             (0, 2, 3.14), (0, 2, -1.57), (0, 0, -1.57), (0, 0, 0), (2.0, 1.0, 0.7)]
SPEED, TURN = 0.3, 0.6                   # [m/s], [rad/s]
DT, SCAN_EVERY, CLOCK_RATE = 0.02, 10, 2.0  # sim step [s], steps per scan (5 Hz), sim/wall


def room_ranges(pose, angles, rng):
    """Distances from laser pose (x, y, yaw) to the room walls along ``angles`` [rad]."""
    x, y, th = pose
    a = th + angles
    c, s = np.cos(a), np.sin(a)
    with np.errstate(divide="ignore"):
        tx = np.where(c > 0, (ROOM[2] - x) / c, (ROOM[0] - x) / c)
        ty = np.where(s > 0, (ROOM[3] - y) / s, (ROOM[1] - y) / s)
    r = np.minimum(np.where(np.isfinite(tx) & (tx > 0), tx, np.inf),
                   np.where(np.isfinite(ty) & (ty > 0), ty, np.inf))
    r = r + rng.normal(0.0, 0.01, r.shape)
    r[r > 5.0] = np.inf
    r[::37] = np.nan
    return r


def path_poses():
    """Robot poses every DT along the waypoints: straight lines, then turns on the spot."""
    out = [np.array(WAYPOINTS[0], float)]
    for goal in WAYPOINTS[1:]:
        start = out[-1]
        dist = np.hypot(goal[0] - start[0], goal[1] - start[1])
        dth = (goal[2] - start[2] + np.pi) % (2 * np.pi) - np.pi
        steps = max(int(np.ceil(max(dist / SPEED, abs(dth) / TURN) / DT)), 1)
        for k in range(1, steps + 1):
            f = k / steps
            out.append(np.array([start[0] + f * (goal[0] - start[0]),
                                 start[1] + f * (goal[1] - start[1]), start[2] + f * dth]))
    return out


def wall_distance(x, y):
    """Distance [m] from points to the nearest wall line of the room (inside or outside)."""
    dx = np.minimum(np.abs(x - ROOM[0]), np.abs(x - ROOM[2]))
    dy = np.minimum(np.abs(y - ROOM[1]), np.abs(y - ROOM[3]))
    inside_x = (x > ROOM[0] - 0.2) & (x < ROOM[2] + 0.2)
    inside_y = (y > ROOM[1] - 0.2) & (y < ROOM[3] + 0.2)
    return np.minimum(np.where(inside_y, dx, np.inf), np.where(inside_x, dy, np.inf))


def to_transform(pose, parent, child, stamp):
    t = TransformStamped()
    t.header.frame_id, t.header.stamp, t.child_frame_id = parent, stamp, child
    t.transform.translation.x, t.transform.translation.y = pose[0], pose[1]
    (t.transform.rotation.x, t.transform.rotation.y, t.transform.rotation.z,
     t.transform.rotation.w) = quaternion_from_yaw(pose[2])
    return t


class SlamGmappingRoom(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_slam_gmapping_room")
        cls.clock = rospy.Publisher("/clock", Clock, queue_size=10)
        cls.scan_pub = rospy.Publisher("/scan", LaserScan, queue_size=10)
        cls.tfb = tf2_ros.TransformBroadcaster()
        cls.static = tf2_ros.StaticTransformBroadcaster()
        cls.buffer = tf2_ros.Buffer()
        cls.listener = tf2_ros.TransformListener(cls.buffer)
        cls.maps = []
        rospy.Subscriber("/map", OccupancyGrid, cls.maps.append)
        cls.drive()

    @classmethod
    def drive(cls):
        rng = np.random.default_rng(3)
        angles = -np.pi + 2 * np.pi / 360 * np.arange(360)
        t = 100.0
        cls.publish_clock(t)
        time.sleep(1.0)
        cls.static.sendTransform(to_transform(LASER, "base_footprint", "sensor_lidar",
                                              rospy.Time.from_sec(t)))
        poses = path_poses()
        moving = len(poses)
        poses += [poses[-1]] * int(3.0 / DT)  # stand still so the last update gets published
        for k, pose in enumerate(poses):
            t += DT
            if k == moving:
                cls.stop_time = rospy.Time.from_sec(t)
            stamp = rospy.Time.from_sec(t)
            cls.publish_clock(t)
            cls.tfb.sendTransform(to_transform(pose, "odom", "base_footprint", stamp))
            if k % SCAN_EVERY == 0:
                scan = LaserScan()
                scan.header.frame_id, scan.header.stamp = "sensor_lidar", stamp
                scan.angle_min, scan.angle_increment = -np.pi, 2 * np.pi / 360
                scan.angle_max = np.pi - scan.angle_increment
                scan.range_min, scan.range_max = 0.12, 5.0
                scan.ranges = room_ranges(compose(pose, LASER), angles, rng).tolist()
                cls.scan_pub.publish(scan)
            time.sleep(DT / CLOCK_RATE)
        cls.end_time = t

    @classmethod
    def publish_clock(cls, t):
        cls.clock.publish(Clock(clock=rospy.Time.from_sec(t)))

    def last_map(self):
        """The last /map, once one is stamped after the robot stopped: a node that is busy (a
        loaded machine) maps seconds behind the scans, and an earlier map lacks the last ones."""
        deadline = time.monotonic() + 120.0
        while ((not self.maps or self.maps[-1].header.stamp < self.stop_time)
               and time.monotonic() < deadline):
            time.sleep(0.5)
        self.assertTrue(self.maps, "no /map received")
        m = self.maps[-1]
        grid = np.array(m.data, dtype=np.int8).reshape(m.info.height, m.info.width)
        return m, grid

    def cell_centres(self, m, mask):
        iy, ix = np.nonzero(mask)
        r = m.info.resolution
        return (m.info.origin.position.x + (ix + 0.5) * r,
                m.info.origin.position.y + (iy + 0.5) * r)

    def test_map_walls(self):
        m, grid = self.last_map()
        self.assertEqual((m.info.width, m.info.height), (400, 400))  # xmin..xmax of the YAML
        self.assertAlmostEqual(m.info.resolution, 0.05, places=6)
        x, y = self.cell_centres(m, grid == 100)
        self.assertGreater(len(x), 200, "too few occupied cells")
        d = wall_distance(x, y)
        # The report's profile lets the pose drift along the room's long axis (see the map ->
        # odom bound below: 0.25 m), and walls drawn while it drifts lie that far off. Offline,
        # the same scans through the filter, seeds 1..6: mean 0.034 .. 0.054 m and p95 0.075 ..
        # 0.175 m without the front end, 0.025 .. 0.056 m and 0.025 .. 0.125 m with it (live:
        # p95 0.125 m with it). Bounds on that spread, tighter than the drift allowance:
        self.assertLess(float(np.mean(d)), 0.065, f"occupied cells off the walls: {np.mean(d)}")
        self.assertLess(float(np.percentile(d, 95)), 0.2)
        # share of the wall length with an occupied cell within 0.1 m
        s = np.arange(0.0, 1.0, 0.01)
        wx = np.concatenate([ROOM[0] + s * 6, ROOM[0] + s * 6, np.full_like(s, ROOM[0]),
                             np.full_like(s, ROOM[2])])
        wy = np.concatenate([np.full_like(s, ROOM[1]), np.full_like(s, ROOM[3]),
                             ROOM[1] + s * 4, ROOM[1] + s * 4])
        near = np.min(np.hypot(wx[:, None] - x[None], wy[:, None] - y[None]), axis=1) < 0.1
        self.assertGreater(near.mean(), 0.9, f"walls seen: {near.mean():.2f}")
        # the room's inside (0.3 m from the walls) is known and free
        fx, fy = self.cell_centres(m, grid >= 0)
        inner = ((fx > ROOM[0] + 0.3) & (fx < ROOM[2] - 0.3) & (fy > ROOM[1] + 0.3)
                 & (fy < ROOM[3] - 0.3))
        known_inner = int(inner.sum())
        self.assertGreater(known_inner, 0.9 * (5.4 * 3.4) / 0.05 ** 2)
        occupied_inner = grid[grid >= 0][inner] == 100
        self.assertLess(occupied_inner.mean(), 0.01)

    def test_dynamic_map_and_map_to_odom(self):
        m, _ = self.last_map()
        rospy.wait_for_service("/dynamic_map", timeout=10.0)
        srv = rospy.ServiceProxy("/dynamic_map", GetMap)().map
        self.assertEqual((srv.info.width, srv.info.height), (m.info.width, m.info.height))
        t = self.buffer.lookup_transform("map", "odom", rospy.Time(0), rospy.Duration(5.0))
        tr = t.transform
        # exact odometry, but the report's profile drifts: its maxUrange 3.0 m leaves the 6 m
        # room's long axis unobserved from the middle (a corridor for the matcher), and its
        # sigma 0.05 and motion noise make the score flat. Offline, the same scans through the
        # core: worst 0.28 m; with maxUrange 5 m 0.10 m; plus sigma 0.005: 0.06 m.
        self.assertLess(np.hypot(tr.translation.x, tr.translation.y), 0.25)
        q = tr.rotation
        self.assertLess(abs(yaw_from_quaternion(q.x, q.y, q.z, q.w)), 0.03)


if __name__ == "__main__":
    import rostest
    rostest.rosrun("omni_tests", "slam_gmapping_room", SlamGmappingRoom)
