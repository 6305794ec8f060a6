"""Costmap2DROS-like adapter: a LayeredCostmap wired to ROS parameters, topics and tf.

Parameters: costmap_2d's names under ``~<name>/`` (see ``config.py``; both styles).
Subscribes: the static layer's ``map_topic`` (nav_msgs/OccupancyGrid, default ``map``); each
observation source's ``topic`` (sensor_msgs/LaserScan).
Publishes: ``~<name>/costmap`` (nav_msgs/OccupancyGrid, latched) at publish_frequency,
``~<name>/footprint`` (geometry_msgs/PolygonStamped).
dynamic_reconfigure: Costmap2D.cfg's parameters at ``~<name>``, each layer's (GenericPlugin.cfg,
ObstaclePlugin.cfg, InflationPlugin.cfg) at ``~<name>/<layer>``; a change is used at the next
map update, over the whole map. The map's size follows a static layer's map, as in costmap_2d.
``is_current()``: false while an observation source with an ``expected_update_rate`` has been
silent for longer (costmap_2d's isCurrent; move_base then stops the robot). The timers go on
when sim time jumps back.
tf: global_frame <- robot_base_frame (the robot pose), global_frame <- sensor frames.
"""
from __future__ import annotations

import copy
import functools
import threading

import numpy as np
import rospy
import tf2_ros
from geometry_msgs.msg import PolygonStamped
from nav_msgs.msg import OccupancyGrid
from sensor_msgs.msg import LaserScan

from omni_common.conversions import grid_from_msg, pose2d_from_transform, scan_problem
from omni_common.reconfigure_ros import ReconfigureServer
from omni_common.se2 import compose

from .config import build_costmap
from .conversions import footprint_msg, laser_points, occupancy_grid_msg
from .footprint import points_in_polygon, transform_points
from .inflation_layer import InflationLayer
from .obstacle_layer import Observation, ObstacleLayer, stale_sources
from .reconfigure import COSTMAP, layer_spec
from .static_layer import StaticLayer


class Costmap2DROS:
    def __init__(self, name: str, tf_buffer: tf2_ros.Buffer):
        self.name = name
        self.tf = tf_buffer
        self.params, self.layered = build_costmap(rospy.get_param("~" + name, {}))
        self.lock = threading.RLock()
        self.robot_pose = None
        self.map_frame = None
        p = self.params
        self.pub = rospy.Publisher(f"~{name}/costmap", OccupancyGrid, queue_size=1, latch=True)
        self.fp_pub = rospy.Publisher(f"~{name}/footprint", PolygonStamped, queue_size=1)
        self.subs = []
        self.sources = []         # observation sources, for is_current
        self.last_seen = {}       # source name -> ROS time [s] of its last scan
        self.started = rospy.get_time()
        for layer in self.layered.layers:
            if isinstance(layer, StaticLayer):
                self.subs.append(rospy.Subscriber(layer.params.map_topic, OccupancyGrid,
                                                  self._on_map, layer, queue_size=1))
            if isinstance(layer, ObstacleLayer):
                for src in layer.params.observation_sources:
                    if src.data_type != "LaserScan":
                        rospy.logwarn("%s: observation source %s: only LaserScan is supported, "
                                      "not %s", name, src.name, src.data_type)
                        continue
                    self.sources.append(src)
                    self.subs.append(rospy.Subscriber(src.topic, LaserScan, self._on_scan,
                                                      (layer, src), queue_size=1))
        self.timers = []
        self._start_timers()
        self.pending = {}  # what dynamic_reconfigure changed: None (the costmap) or a layer
        self.servers = [ReconfigureServer(COSTMAP, p, functools.partial(self._on_reconfigure,
                                                                        None), f"~{name}")]
        for layer in self.layered.layers:
            spec = layer_spec(layer.params)
            if spec is not None:
                self.servers.append(ReconfigureServer(
                    spec, layer.params, functools.partial(self._on_reconfigure, layer),
                    f"~{name}/{layer.name}"))

    def _start_timers(self):
        for timer in self.timers:
            timer.shutdown()
        p = self.params
        # reset=True: the timers go on when sim time jumps back (a simulator reset)
        self.timers = [rospy.Timer(rospy.Duration(1.0 / f), cb, reset=True) for f, cb in
                       ((p.update_frequency, self._update), (p.publish_frequency, self._publish))
                       if f > 0.0]

    # --- dynamic_reconfigure --------------------------------------------------------------
    def _on_reconfigure(self, layer, params):
        with self.lock:
            self.pending[layer] = params

    def _apply_reconfigure(self):
        """Use the parameters dynamic_reconfigure changed (called in the update, locked)."""
        pending, self.pending = self.pending, {}
        for layer, params in pending.items():
            if layer is not None:
                layer.reconfigure(params)
        if None in pending:
            self._reconfigure_costmap(pending[None])

    def _reconfigure_costmap(self, p):
        old, self.params = self.params, p
        if (p.update_frequency, p.publish_frequency) != (old.update_frequency,
                                                         old.publish_frequency):
            self._start_timers()
        geometry = ("width", "height", "resolution", "origin_x", "origin_y")
        sized_by_map = not self.layered.rolling_window and any(
            isinstance(layer, StaticLayer) for layer in self.layered.layers)
        if not sized_by_map and any(getattr(p, k) != getattr(old, k) for k in geometry):
            self.layered.resize_map(int(round(p.width / p.resolution)),
                                    int(round(p.height / p.resolution)), p.resolution,
                                    p.origin_x, p.origin_y)
        footprint = ("footprint", "robot_radius", "footprint_padding")
        if any(getattr(p, k) != getattr(old, k) for k in footprint):
            self.layered.set_footprint(p.footprint_polygon())
        self.layered.update_everywhere = True

    # --- inputs -------------------------------------------------------------------------
    def _on_map(self, msg: OccupancyGrid, layer: StaticLayer):
        try:
            data, res, (ox, oy, _) = grid_from_msg(msg)
        except ValueError as err:
            rospy.logwarn_throttle(5.0, "%s: map dropped: %s", self.name, err)
            return
        with self.lock:
            self.map_frame = msg.header.frame_id or self.params.global_frame
            layer.set_map(data, res, ox, oy)
        rospy.loginfo("%s: map %dx%d at %.3f m received", self.name, data.shape[1],
                      data.shape[0], res)

    def is_current(self) -> tuple[bool, list[str]]:
        """(costmap_2d's isCurrent, the sources out of date). Sources that never sent data
        are given expected_update_rate from the start of the node first."""
        now = rospy.get_time()
        seen = {s.name: self.started for s in self.sources}
        seen.update(self.last_seen)
        stale = stale_sources(self.sources, seen, now)
        return not stale, stale

    def _on_scan(self, msg: LaserScan, args):
        layer, src = args
        problem = scan_problem(msg)
        if problem:
            rospy.logwarn_throttle(5.0, "%s: scan dropped: %s", self.name, problem)
            return
        self.last_seen[src.name] = rospy.get_time()
        frame = src.sensor_frame or msg.header.frame_id
        sensor = self.lookup(frame, msg.header.stamp)
        if sensor is None:
            return
        hits, ends = laser_points(msg, src.inf_is_valid)
        if len(hits) == 0 and len(ends) == 0:
            rospy.logwarn_throttle(5.0, "%s: scan without valid ranges dropped", self.name)
            return
        pose = np.array(sensor)

        def to_global(pts):
            return compose(pose, np.column_stack([pts, np.zeros(len(pts))]))[:, :2]

        obs = Observation(origin=(pose[0], pose[1]), points=to_global(hits),
                          clear_points=to_global(ends), obstacle_range=src.obstacle_range,
                          raytrace_range=src.raytrace_range, marking=src.marking,
                          clearing=src.clearing)
        with self.lock:
            layer.add_observation(src.name, obs)

    def lookup(self, frame: str, stamp=None):
        """Pose (x, y, yaw) of ``frame`` in the global frame, or None (warned)."""
        stamp = stamp if stamp is not None else rospy.Time(0)
        try:
            tf = self.tf.lookup_transform(self.params.global_frame, frame, stamp,
                                          rospy.Duration(0.1))
        except (tf2_ros.LookupException, tf2_ros.ConnectivityException,
                tf2_ros.ExtrapolationException) as err:
            try:
                tf = self.tf.lookup_transform(self.params.global_frame, frame, rospy.Time(0))
            except tf2_ros.TransformException:
                rospy.logwarn_throttle(5.0, "%s: no transform %s <- %s: %s", self.name,
                                       self.params.global_frame, frame, err)
                return None
            if (stamp - tf.header.stamp).to_sec() > self.params.transform_tolerance:
                rospy.logwarn_throttle(5.0, "%s: transform %s <- %s too old", self.name,
                                       self.params.global_frame, frame)
                return None
        return pose2d_from_transform(tf)

    def get_robot_pose(self):
        """Latest robot pose (x, y, yaw) in the global frame, or None."""
        try:
            tf = self.tf.lookup_transform(self.params.global_frame, self.params.robot_base_frame,
                                          rospy.Time(0))
        except tf2_ros.TransformException as err:
            rospy.logwarn_throttle(5.0, "%s: no robot pose: %s", self.name, err)
            return None
        age = (rospy.Time.now() - tf.header.stamp).to_sec()
        if age > self.params.transform_tolerance:
            rospy.logwarn_throttle(5.0, "%s: robot pose is %.2f s old (transform_tolerance %.2f)",
                                   self.name, age, self.params.transform_tolerance)
            return None
        return pose2d_from_transform(tf)

    # --- cycle --------------------------------------------------------------------------
    def _update(self, _event=None):
        pose = self.get_robot_pose()
        if pose is None:
            return
        with self.lock:
            self._apply_reconfigure()
            for layer in self.layered.layers:
                if isinstance(layer, StaticLayer) and self.layered.rolling_window and \
                        self.map_frame and self.map_frame != self.params.global_frame:
                    mp = self.lookup(self.map_frame)
                    if mp is not None:
                        layer.map_to_global = tuple(mp)
            self.layered.update_map(*pose)
            self.robot_pose = pose

    def _publish(self, _event=None):
        with self.lock:
            msg = occupancy_grid_msg(self.layered.master, self.params.global_frame,
                                     rospy.Time.now())
            pose = self.robot_pose
        self.pub.publish(msg)
        if pose is not None:
            self.fp_pub.publish(footprint_msg(transform_points(self.layered.footprint, *pose),
                                              self.params.global_frame, rospy.Time.now()))

    # --- queries for planners and recoveries ---------------------------------------------
    def snapshot(self):
        """A copy of the master grid (safe to use without the lock)."""
        with self.lock:
            return copy.deepcopy(self.layered.master)

    def circumscribed_cost(self) -> int:
        for layer in self.layered.layers:
            if isinstance(layer, InflationLayer):
                return int(layer.cost_for_distance(self.layered.circumscribed_radius))
        return 0

    def footprint_collides(self, x: float, y: float, yaw: float) -> bool:
        """True when the footprint at (x, y, yaw) covers a lethal or unknown cell."""
        poly = transform_points(self.layered.footprint, x, y, yaw)
        with self.lock:
            m = self.layered.master
            x0, y0, _ = m.world_to_map(poly[:, 0].min(), poly[:, 1].min())
            x1, y1, _ = m.world_to_map(poly[:, 0].max(), poly[:, 1].max())
            cx, cy = np.meshgrid(np.arange(x0, x1 + 1), np.arange(y0, y1 + 1))
            wx, wy = m.map_to_world(cx, cy)
            inside = points_in_polygon(wx, wy, poly)
            costs = m.cost_at(wx[inside], wy[inside], outside=255)
        return bool(np.any(costs >= 254))

    def static_obstacle_near(self, x: float, y: float, radius: float) -> bool:
        """True when a static layer's map has an obstacle within ``radius`` [m] of (x, y)."""
        with self.lock:
            for layer in self.layered.layers:
                if isinstance(layer, StaticLayer) and layer.map is not None:
                    a = np.linspace(0.0, 2.0 * np.pi, 16, endpoint=False)
                    rr = np.concatenate([[0.0], np.full(16, radius), np.full(16, radius / 2)])
                    aa = np.concatenate([[0.0], a, a])
                    if layer.is_lethal_in_map_any(x + rr * np.cos(aa), y + rr * np.sin(aa)):
                        return True
        return False

    def bounds(self):
        m = self.layered.master
        return (m.origin_x, m.origin_y, m.origin_x + m.size_x * m.resolution,
                m.origin_y + m.size_y * m.resolution)

    def reset_layers(self):
        with self.lock:
            self.layered.reset()

    def clear_obstacles_outside(self, reset_distance: float):
        """clear_costmap_recovery: obstacle layers forget cells outside the square."""
        pose = self.get_robot_pose()
        if pose is None:
            return
        with self.lock:
            for layer in self.layered.layers:
                if isinstance(layer, ObstacleLayer):
                    layer.clear_outside(pose[0], pose[1], reset_distance)
