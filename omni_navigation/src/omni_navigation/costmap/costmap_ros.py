"""Costmap2DROS-like adapter: a LayeredCostmap wired to ROS parameters, topics and tf.

Parameters: costmap_2d's names under ``~<name>/`` (see ``config.py``; both styles); an
  observation source's ``obstacle_range`` and ``raytrace_range`` are searched for upwards from
  its namespace to the root, as costmap_2d's searchParam.
Subscribes: what each layer reads, wired by the layer's ROS side (its entry in
  ``costmap.layers``): the static layer's map and map updates (``static_layer_ros``), each
  obstacle layer's observation sources (``obstacle_layer_ros``).
Publishes: ``~<name>/costmap`` (nav_msgs/OccupancyGrid) at publish_frequency when the grid's
  size or origin changed, with ``always_send_full_costmap``, and to every new subscriber;
  otherwise ``~<name>/costmap_updates`` (map_msgs/OccupancyGridUpdate) with the cells changed
  since the last publication; ``~<name>/footprint`` (geometry_msgs/PolygonStamped).
Timing: ``<name>/map_update`` in the ``timings`` given (move_base's ``~timing``): a new map (or
  map update) taken in by a static layer plus the next update cycle, which recomputes it.
dynamic_reconfigure: Costmap2D.cfg's parameters at ``~<name>``, each layer's (GenericPlugin.cfg,
ObstaclePlugin.cfg, InflationPlugin.cfg) at ``~<name>/<layer>``; a change is used at the next
map update, over the whole map. The map's size follows a static layer's map, as in costmap_2d.
``is_current()``: false, with costmap_2d's warning, while an observation source with an
``expected_update_rate`` has been silent for longer (costmap_2d's isCurrent; move_base then
stops the robot). The timers go on when sim time jumps back.
tf: global_frame <- robot_base_frame (the robot pose), global_frame <- sensor frames.
``stop()`` / ``start()``: move_base's shutdown_costmaps (no updates, sensor data dropped).
"""
from __future__ import annotations

import copy
import functools
import threading

import numpy as np
import rospy
import tf2_ros
from geometry_msgs.msg import PolygonStamped
from map_msgs.msg import OccupancyGridUpdate
from nav_msgs.msg import OccupancyGrid

from omni_common.conversions import pose2d_from_transform
from omni_common.reconfigure_ros import ReconfigureServer
from omni_common.se2 import transform_points
from omni_common.timing import Timings, clock, elapsed

from .config import build_costmap
from .conversions import (
    footprint_msg,
    occupancy_grid_msg,
    occupancy_update_msg,
    rigid_from_transform,
)
from .footprint import perimeter_points
from .layers import LAYERS
from .obstacle_layer import SEARCHED
from .reconfigure import COSTMAP


def _warn(name: str, message: str) -> None:
    rospy.logwarn("%s: %s", name, message)


def searched_above() -> dict:
    """What an observation source's search for its ranges finds above the costmap: from
    move_base's namespace up to the root (rospy.search_param starts at the node's)."""
    found = {}
    for key in SEARCHED:
        name = rospy.search_param(key)
        if name is not None:
            found[key] = rospy.get_param(name)
    return found


class _Publisher(rospy.SubscribeListener):
    """costmap_2d's Costmap2DPublisher: a full grid to each new subscriber, then updates."""

    def __init__(self, owner: "Costmap2DROS"):
        super().__init__()
        self.owner = owner

    def peer_subscribe(self, topic_name, topic_publish, peer_publish):
        peer_publish(self.owner.full_grid_msg())


class Costmap2DROS:
    def __init__(self, name: str, tf_buffer: tf2_ros.Buffer, timings: Timings | None = None):
        self.name = name
        self.tf = tf_buffer
        self.timings = timings if timings is not None else Timings()
        self.map_taken_in = None  # (wall, CPU) [s] of the last new map, until the next update
        self.params, self.layered = build_costmap(
            rospy.get_param("~" + name, {}), warn=functools.partial(_warn, name),
            outer=[searched_above()])
        self.lock = threading.RLock()
        self.robot_pose = None
        self.active = True
        self.dirty = None  # cell window changed since the last publication
        self.published_geometry = None
        p = self.params
        self.pub = rospy.Publisher(f"~{name}/costmap", OccupancyGrid, queue_size=1,
                                   subscriber_listener=_Publisher(self))
        self.update_pub = rospy.Publisher(f"~{name}/costmap_updates", OccupancyGridUpdate,
                                          queue_size=1)
        self.fp_pub = rospy.Publisher(f"~{name}/footprint", PolygonStamped, queue_size=1)
        # the layers' ROS sides (those that have one): their subscriptions are made here
        self.bindings = [b for b in map(self._bind, self.layered.layers) if b is not None]
        self.timers = []
        self._start_timers()
        self.pending = {}  # what dynamic_reconfigure changed: None (the costmap) or a layer
        self.servers = [ReconfigureServer(COSTMAP, p, functools.partial(self._on_reconfigure,
                                                                        None), f"~{name}")]
        for layer in self.layered.layers:
            spec = LAYERS[layer.plugin].reconfigure
            if spec is not None:
                self.servers.append(ReconfigureServer(
                    spec, layer.params, functools.partial(self._on_reconfigure, layer),
                    f"~{name}/{layer.name}"))

    def _bind(self, layer):
        """The layer's ROS side (its registry entry's binding), initialised; None if none."""
        cls = LAYERS[layer.plugin].binding_class()
        if cls is None:
            return None
        binding = cls(layer, self)
        binding.on_initialize()
        return binding

    def took_in_map(self, start) -> None:
        """A static layer took in a new map (or update) since ``start`` (``timing.clock``);
        timed with the next update cycle as ``<name>/map_update``. Called under the lock."""
        self.map_taken_in = elapsed(start)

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
            layer.sizes_master for layer in self.layered.layers)
        if not sized_by_map and any(getattr(p, k) != getattr(old, k) for k in geometry):
            self.layered.resize_map(int(round(p.width / p.resolution)),
                                    int(round(p.height / p.resolution)), p.resolution,
                                    p.origin_x, p.origin_y)
        footprint = ("footprint", "robot_radius", "footprint_padding")
        if any(getattr(p, k) != getattr(old, k) for k in footprint):
            self.layered.set_footprint(p.footprint_polygon())
        self.layered.update_everywhere = True

    # --- tf ---------------------------------------------------------------------------
    def _lookup(self, frame: str, stamp):
        """TransformStamped global_frame <- ``frame`` at ``stamp`` (or the latest within
        transform_tolerance), or None (warned)."""
        stamp = stamp if stamp is not None else rospy.Time(0)
        try:
            return self.tf.lookup_transform(self.params.global_frame, frame, stamp,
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
            return tf

    def lookup(self, frame: str, stamp=None):
        """Pose (x, y, yaw) of ``frame`` in the global frame, or None (warned)."""
        tf = self._lookup(frame, stamp)
        return None if tf is None else pose2d_from_transform(tf)

    def lookup_transform(self, frame: str, stamp=None):
        """(rotation (3, 3), translation (3,)) of ``frame`` in the global frame, or None."""
        tf = self._lookup(frame, stamp)
        return None if tf is None else rigid_from_transform(tf)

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
        if not self.active:
            return
        pose = self.get_robot_pose()
        if pose is None:
            return
        start = clock()
        with self.lock:
            new_map, self.map_taken_in = self.map_taken_in, None
            self._apply_reconfigure()
            for binding in self.bindings:
                binding.before_update()
            self.layered.update_map(*pose)
            self.robot_pose = pose
            x0, y0, x1, y1 = self.layered.last_bounds
            if x1 > x0 and y1 > y0:
                d = self.dirty
                self.dirty = (x0, y0, x1, y1) if d is None else \
                    (min(d[0], x0), min(d[1], y0), max(d[2], x1), max(d[3], y1))
        if new_map is not None:
            wall, cpu = elapsed(start)
            self.timings.record(f"{self.name}/map_update", wall + new_map[0], cpu + new_map[1])

    def update_now(self):
        """One update cycle at once (clear_costmap_recovery's force_updating)."""
        self._update()

    def geometry(self):
        m = self.layered.master
        return (m.size_x, m.size_y, m.resolution, m.origin_x, m.origin_y)

    def full_grid_msg(self) -> OccupancyGrid:
        with self.lock:
            return occupancy_grid_msg(self.layered.master, self.params.global_frame,
                                      rospy.Time.now())

    def _publish(self, _event=None):
        if not self.active:
            return
        stamp = rospy.Time.now()
        with self.lock:
            geometry = self.geometry()
            if self.params.always_send_full_costmap or geometry != self.published_geometry:
                msg = occupancy_grid_msg(self.layered.master, self.params.global_frame, stamp)
                pub, self.published_geometry = self.pub, geometry
            elif self.dirty is not None:
                msg = occupancy_update_msg(self.layered.master, self.dirty,
                                           self.params.global_frame, stamp)
                pub = self.update_pub
            else:
                msg = pub = None
            self.dirty = None
            pose = self.robot_pose
        if pub is not None:
            pub.publish(msg)
        if pose is not None:
            self.fp_pub.publish(footprint_msg(transform_points(pose, self.layered.footprint),
                                              self.params.global_frame, stamp))

    # --- life cycle (move_base's shutdown_costmaps) ---------------------------------------
    def stop(self):
        with self.lock:
            self.active = False

    def start(self):
        with self.lock:
            if self.active:
                return
            now = rospy.get_time()
            for binding in self.bindings:
                binding.activate(now)
            self.active = True

    def is_current(self) -> tuple[bool, list[str]]:
        """(costmap_2d's isCurrent, the sources out of date): false while a source with an
        expected_update_rate has been silent for longer (counted from the start, or from
        ``start()``, for one that never sent data); warns as costmap_2d."""
        now = rospy.get_time()
        # without the lock: the sources' times are single floats, and the control cycle asks
        # this every cycle (it waited for whole costmap updates, 15 % of its time while exploring)
        stale = [name for binding in self.bindings for name in binding.stale_sources(now)]
        return not stale, stale

    # --- queries for planners and recoveries ---------------------------------------------
    def snapshot(self):
        """A copy of the master grid (safe to use without the lock)."""
        with self.lock:
            return copy.deepcopy(self.layered.master)

    def circumscribed_cost(self) -> int:
        return self.layered.circumscribed_cost()

    def footprint_collides(self, x: float, y: float, yaws) -> bool:
        """True when the footprint's outline at (x, y) and any of the yaws [rad] crosses a
        lethal or unknown cell (base_local_planner's footprintCost)."""
        yaws = np.atleast_1d(np.asarray(yaws, dtype=float))
        with self.lock:
            m = self.layered.master
            outline = perimeter_points(self.layered.footprint, m.resolution)
            poses = np.stack([np.full_like(yaws, x), np.full_like(yaws, y), yaws], axis=1)
            w = transform_points(poses[:, None, :], outline[None])
            costs = m.cost_at(w[..., 0], w[..., 1], outside=255)
        return bool(np.any(costs >= 254))

    def bounds(self):
        m = self.layered.master
        return (m.origin_x, m.origin_y, m.origin_x + m.size_x * m.resolution,
                m.origin_y + m.size_y * m.resolution)

    def reset_layers(self):
        with self.lock:
            self.layered.reset()

    def clear_layers(self, names, reset_distance: float, invert: bool = False) -> list[str]:
        """clear_costmap_recovery: the layers whose name (after any '/') is in ``names`` forget
        their cells outside (``invert``: inside) the square of side ``reset_distance`` around
        the robot. Returns the names of the layers cleared."""
        pose = self.get_robot_pose()
        if pose is None:
            rospy.logerr("%s: cannot clear the costmap: no robot pose", self.name)
            return []
        done = []
        with self.lock:
            for layer in self.layered.layers:
                if layer.name.rsplit("/", 1)[-1] in names and hasattr(layer, "clear_area"):
                    layer.clear_area(pose[0], pose[1], reset_distance, invert)
                    done.append(layer.name)
        return done
