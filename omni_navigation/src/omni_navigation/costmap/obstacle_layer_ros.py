"""The obstacle layer's ROS side: its observation sources.

Subscribes: each observation source's ``topic`` as its ``data_type`` (sensor_msgs/LaserScan,
PointCloud or PointCloud2; ROS's default PointCloud). Points are moved into the costmap's global
frame in 3-D with tf (the sensor's height counts for min/max_obstacle_height). A source with an
``expected_update_rate`` silent for longer is out of date, warned as costmap_2d does.
"""
from __future__ import annotations

import rospy
from sensor_msgs.msg import LaserScan, PointCloud, PointCloud2

from omni_common.conversions import scan_problem

from .conversions import cloud2_points, cloud_points, laser_points
from .layer_ros import LayerROS
from .obstacle_layer import Observation

MESSAGE_TYPES = {"LaserScan": LaserScan, "PointCloud": PointCloud, "PointCloud2": PointCloud2}


class ObstacleLayerROS(LayerROS):
    def on_initialize(self):
        self.layer.activate(rospy.get_time())
        for src in self.layer.params.observation_sources:
            self.subs.append(rospy.Subscriber(
                src.topic, MESSAGE_TYPES[src.data_type], self._on_observation, src,
                queue_size=1, buff_size=1 << 22))

    def activate(self, now):
        self.layer.reset()
        self.layer.activate(now)

    def _points(self, msg, src):
        """(hits, ray ends or None) of a message in its frame, or None (warned)."""
        name = self.costmap.name
        problem = scan_problem(msg) if src.data_type == "LaserScan" else None
        if problem:
            rospy.logwarn_throttle(5.0, "%s: scan dropped: %s", name, problem)
            return None
        try:
            if src.data_type == "LaserScan":
                hits, ends = laser_points(msg, src.inf_is_valid)
            else:
                hits = cloud_points(msg) if src.data_type == "PointCloud" else \
                    cloud2_points(msg)
                ends = None
        except ValueError as err:
            rospy.logwarn_throttle(5.0, "%s: %s from %s dropped: %s", name, src.data_type,
                                   src.topic, err)
            return None
        if len(hits) == 0 and (ends is None or len(ends) == 0) and \
                src.data_type == "LaserScan":
            rospy.logwarn_throttle(5.0, "%s: scan without valid ranges dropped", name)
            return None
        return hits, ends

    def _on_observation(self, msg, src):
        cm = self.costmap
        if not cm.active:
            return
        points = self._points(msg, src)
        if points is None:
            return
        sensor = cm.lookup_transform(src.sensor_frame or msg.header.frame_id, msg.header.stamp)
        if sensor is None:
            return
        rot, origin = sensor
        hits, ends = (None if pts is None else pts @ rot.T + origin for pts in points)
        obs = Observation(origin=tuple(origin), points=hits, clear_points=ends,
                          obstacle_range=src.obstacle_range, raytrace_range=src.raytrace_range,
                          marking=src.marking, clearing=src.clearing,
                          stamp=msg.header.stamp.to_sec())
        with cm.lock:
            self.layer.add_observation(src.name, obs, rospy.get_time())

    def stale_sources(self, now):
        layer = self.layer
        stale = layer.stale_sources(now)
        for name in stale:
            buf = layer.buffers[name]
            rospy.logwarn_throttle(1.0, "%s: the %s observation buffer has not been updated for "
                                   "%.2f seconds, and it should be updated every %.2f seconds.",
                                   self.costmap.name, buf.source.topic or name,
                                   now - buf.last_updated, buf.source.expected_update_rate)
        return stale
