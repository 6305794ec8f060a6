"""The static layer's ROS side: the map and its updates.

Subscribes: the layer's ``map_topic`` (nav_msgs/OccupancyGrid, default ``map``; only the first
with ``first_map_only``) and, with ``subscribe_to_updates``, ``<map_topic>_updates``
(map_msgs/OccupancyGridUpdate: only its window is re-read, marked and re-inflated; a whole map
of the current geometry only where it differs, see ``static_layer``). In a rolling window whose
frame is not the map's, the map's pose in the costmap's frame is looked up (tf) each update.
"""
from __future__ import annotations

import rospy
from map_msgs.msg import OccupancyGridUpdate
from nav_msgs.msg import OccupancyGrid

from omni_common.conversions import OccupancyGridArray, OccupancyGridUpdateArray, grid_from_msg
from omni_common.timing import clock

from .conversions import update_from_msg
from .layer_ros import LayerROS

CHANGES = {"resized": "costmap resized", "whole": "every cell read",
           "window": "the changed cells read", "none": "unchanged"}


class StaticLayerROS(LayerROS):
    def __init__(self, layer, costmap):
        super().__init__(layer, costmap)
        self.map_frame = None  # the frame of the last map
        self.map_sub = None

    def on_initialize(self):
        p = self.layer.params
        self.map_sub = rospy.Subscriber(p.map_topic, OccupancyGridArray, self._on_map,
                                        queue_size=1)
        self.subs.append(self.map_sub)
        if p.subscribe_to_updates:
            self.subs.append(rospy.Subscriber(p.map_topic + "_updates", OccupancyGridUpdateArray,
                                              self._on_map_update, queue_size=10))

    def _on_map(self, msg: OccupancyGrid):
        cm, layer, start = self.costmap, self.layer, clock()
        try:
            data, res, (ox, oy, _) = grid_from_msg(msg)
        except ValueError as err:
            rospy.logwarn_throttle(5.0, "%s: map dropped: %s", cm.name, err)
            return
        with cm.lock:
            self.map_frame = msg.header.frame_id or cm.params.global_frame
            change = layer.set_map(data, res, ox, oy)
            cm.took_in_map(start)
        # a map of the current one's geometry changes only the window of the cells that differ
        log = rospy.loginfo if change in ("resized", "whole") else rospy.logdebug
        log("%s: map %dx%d at %.3f m received (%s)", cm.name, data.shape[1], data.shape[0],
            res, CHANGES[change])
        if layer.params.first_map_only:
            rospy.loginfo("%s: first_map_only: no more maps from %s", cm.name,
                          layer.params.map_topic)
            self.map_sub.unregister()

    def _on_map_update(self, msg: OccupancyGridUpdate):
        cm, layer = self.costmap, self.layer
        if layer.map is None:
            return  # the whole map comes first (costmap_2d subscribes to updates after it)
        start = clock()
        try:
            x, y, data = update_from_msg(msg)
            with cm.lock:
                layer.update_region(x, y, data)
                cm.took_in_map(start)
        except ValueError as err:
            rospy.logwarn_throttle(5.0, "%s: map update dropped: %s", cm.name, err)

    def before_update(self):
        cm = self.costmap
        if cm.layered.rolling_window and self.map_frame and \
                self.map_frame != cm.params.global_frame:
            pose = cm.lookup(self.map_frame)
            if pose is not None:
                self.layer.map_to_global = tuple(pose)
