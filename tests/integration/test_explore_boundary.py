#!/usr/bin/env python3
"""rostest node of explore_boundary.test: exploring a world open on one side, inside ~boundary.

~world (str): the SDF world (the robot spawns at 0, 0, 0: the map frame is the world's);
~boundary ([[x, y], ...] [m], map frame): the explore node's; ~sim_limit [s]: sim time allowed
from the first motion to "exploration complete". Checked: complete within sim_limit, every goal
on /move_base/goal and every frontier cell on /explore/frontiers inside the boundary,
explored_pct (of the reachable free area inside the boundary) >= 98, no contact, the robot
stopped at the end. The run is watched by test_explore.ExploreRun.

Run: ``source scripts/env.sh && rostest --text tests/integration/explore_boundary.test``
"""
import json
import threading
import time
import unittest

import numpy as np
import rospy
import rostest
from move_base_msgs.msg import MoveBaseActionGoal
from scipy import ndimage
from test_explore import ExploreRun, robot_radius

from omni_eval.world_truth import reachable_region, to_frame
from omni_navigation.explore.region import inside_polygon

SPAWN = (0.0, 0.0, 0.0)
# [%] of the reachable free area inside the boundary: measured 99.97 (all but 3 cells at the
# wall ends beyond the open side, seen only at a grazing angle); 2 % (0.44 m^2) left for the
# SLAM map's misses
EXPLORED_PCT = 98.0


class TestExploreBoundary(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_explore_boundary")
        cls.world = rospy.get_param("~world")
        cls.boundary = np.array(rospy.get_param("~boundary"), dtype=float).reshape(-1, 2)
        cls.sim_limit = float(rospy.get_param("~sim_limit", 150.0))
        cls.watch = ExploreRun(cls.world)
        cls.lock = threading.Lock()
        cls.goals = []  # (x, y, frame) of every goal sent to move_base
        rospy.Subscriber("/move_base/goal", MoveBaseActionGoal, cls.on_goal, queue_size=20)

    @classmethod
    def on_goal(cls, msg):
        pose = msg.goal.target_pose
        with cls.lock:
            cls.goals.append((pose.pose.position.x, pose.pose.position.y, pose.header.frame_id))

    def region_inside(self):
        """The reachable free area (world_truth.reachable_region) inside the boundary that the
        robot reaches from the spawn without leaving it (a strip behind the west wall is
        reachable only round the room's outside: 0.64 m^2, never in view)."""
        mask, lo, res = reachable_region(self.watch.track.walls, SPAWN[:2], robot_radius())
        iy, ix = np.nonzero(mask)
        local = to_frame(np.stack([lo[0] + (ix + 0.5) * res, lo[1] + (iy + 0.5) * res], 1),
                         SPAWN)
        cut = np.zeros_like(mask)
        cut[iy, ix] = inside_polygon(local[:, 0], local[:, 1], self.boundary)
        labels, _ = ndimage.label(cut)
        spawn = labels[int((SPAWN[1] - lo[1]) / res), int((SPAWN[0] - lo[0]) / res)]
        return labels == spawn, lo, res

    def test_explore_inside_the_boundary(self):
        wall0 = time.monotonic()
        since = self.watch.wait(self.sim_limit, 200.0)
        fig = self.watch.figures(SPAWN, since, self.region_inside())
        with self.lock:
            goals = list(self.goals)
        with self.watch.lock:
            cells = np.concatenate(self.watch.frontier_points or [np.zeros((0, 2))])
        xy = np.array([g[:2] for g in goals]).reshape(-1, 2)
        fig.update(wall_s=time.monotonic() - wall0, goals=len(goals),
                   goals_outside=int(np.count_nonzero(~inside_polygon(*xy.T, self.boundary))),
                   frontier_cells=len(cells),
                   cells_outside=int(np.count_nonzero(~inside_polygon(*cells.T,
                                                                      self.boundary))),
                   goal_span=[xy.min(0).round(2).tolist(), xy.max(0).round(2).tolist()]
                   if len(xy) else None)
        print("EXPLORE_BOUNDARY", json.dumps(fig), flush=True)
        rospy.loginfo("explore_boundary figures: %s", fig)
        self.assertLessEqual(fig["time_s"], self.sim_limit, fig)
        self.assertGreater(len(goals), 0, fig)
        self.assertTrue(all(g[2] == "map" for g in goals), goals)
        self.assertEqual(fig["goals_outside"], 0, (fig, goals))
        self.assertGreater(fig["frontier_cells"], 0, fig)
        self.assertEqual(fig["cells_outside"], 0, fig)
        self.assertGreaterEqual(fig["explored_pct"], EXPLORED_PCT, fig)
        self.assertEqual(fig["contacts"], 0, fig)
        self.watch.assert_one_complete_line(self)
        self.watch.assert_stopped(self)


if __name__ == "__main__":
    rostest.rosrun("omni_tests", "explore_boundary", TestExploreBoundary)
