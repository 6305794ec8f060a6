"""The recovery behaviours' ROS side: what move_base lends them (``recovery.RecoveryServices``),
on its two costmaps.

``clear(name, params)``: clear_costmap_recovery ``name`` on the costmaps its affected_maps names
(logged; a costmap without a layer of layer_names is warned about once); ``collides(yaws)``: the
footprint at the robot's position in the local costmap and any of those yaws (given in the
global costmap's frame) touches an obstacle (rotate_recovery's check; logged as ROS does).
"""
from __future__ import annotations

import numpy as np
import rospy


class CostmapServices:
    def __init__(self, global_costmap, local_costmap):
        self.global_costmap, self.local_costmap = global_costmap, local_costmap
        self.costmaps = {"global": [global_costmap], "local": [local_costmap],
                         "both": [global_costmap, local_costmap]}
        self.warned_layers = set()

    def clear(self, name, params):
        """clear_costmap_recovery ``name`` on the costmaps its affected_maps names."""
        for cm in self.costmaps[params.affected_maps]:
            done = cm.clear_layers(params.layer_names, params.reset_distance,
                                   params.invert_area_to_clear)
            if done:
                rospy.logwarn("move_base: %s: cleared %s of %s %s the %.2f m square", name,
                              ", ".join(done), cm.name,
                              "inside" if params.invert_area_to_clear else "outside",
                              params.reset_distance)
                if params.force_updating:
                    cm.update_now()
            elif (name, cm.name) not in self.warned_layers:
                self.warned_layers.add((name, cm.name))
                rospy.logwarn("move_base: %s: %s has no layer named %s (its layers: %s), so "
                              "nothing is cleared; set ~%s/layer_names", name, cm.name,
                              ", ".join(params.layer_names),
                              ", ".join(la.name for la in cm.layered.layers), name)

    def collides(self, yaws_global) -> bool:
        pose = self.local_costmap.get_robot_pose()
        gpose = self.global_costmap.get_robot_pose()
        if pose is None or gpose is None:
            return True
        yaws = pose[2] + (np.asarray(yaws_global) - gpose[2])
        if self.local_costmap.footprint_collides(pose[0], pose[1], yaws):
            rospy.logerr("move_base: rotate recovery can't rotate in place because there is a "
                         "potential collision")
            return True
        return False
