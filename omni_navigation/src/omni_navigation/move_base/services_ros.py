"""move_base's services: ``~make_plan`` (nav_msgs/GetPlan) and ``~clear_costmaps``
(std_srvs/Empty).

``~make_plan``: a plan from the robot, or req.start, to req.goal on a copy of the global
costmap; with make_plan_clear_costmap the robot's square is free first; with req.tolerance a
plan to the reachable cell nearest the goal, ending at the goal itself with
make_plan_add_unreachable_goal; answered while a goal runs too. ``~clear_costmaps``: every layer
of both costmaps reset.
"""
from __future__ import annotations

import rospy
from geometry_msgs.msg import PoseStamped
from nav_msgs.srv import GetPlan, GetPlanResponse
from std_srvs.srv import Empty, EmptyResponse

from omni_common.conversions import path_msg, pose_msg

from ..costmap.costs import FREE_SPACE


class MoveBaseServices:
    """The services of ``node`` (a MoveBaseNode: its cfg, frame, costmaps, planner,
    goal_pose and wait_pose)."""

    def __init__(self, node):
        self.node = node
        self.services = [rospy.Service("~make_plan", GetPlan, self.make_plan),
                         rospy.Service("~clear_costmaps", Empty, self.clear_costmaps)]

    def make_plan(self, req):
        node = self.node
        resp = GetPlanResponse()
        resp.plan.header.frame_id = node.frame
        ends = self._ends(req)
        if ends is None:
            return resp
        start, goal = ends
        res = node.planner.make_plan(start, goal, costmap=self._costmap(), tolerance=max(
            req.tolerance, node.cfg.planner.default_tolerance))
        if not res.ok:
            rospy.logwarn("move_base: make_plan: %s", res.reason)
            return resp
        resp.plan = path_msg(res.poses, node.frame, rospy.Time.now())
        if not res.reached_goal and node.cfg.move_base.make_plan_add_unreachable_goal:
            resp.plan.poses.append(PoseStamped(header=resp.plan.header, pose=pose_msg(goal)))
        return resp

    def _ends(self, req):
        """(start, goal) of a request in the global frame, or None (warned)."""
        node = self.node
        goal, err = node.goal_pose(req.goal)
        if goal is None:
            rospy.logwarn("move_base: make_plan: %s", err)
            return None
        if req.start.header.frame_id:
            start, err = node.goal_pose(req.start)
        else:
            start = node.wait_pose()
        if start is None:
            rospy.logwarn("move_base: make_plan: no start pose")
            return None
        return start, goal

    def _costmap(self):
        """A copy of the global costmap, the robot's square free with make_plan_clear_costmap."""
        costmap = self.node.global_costmap
        cm = costmap.snapshot()
        if self.node.cfg.move_base.make_plan_clear_costmap:
            robot = costmap.get_robot_pose()
            if robot is not None:
                side = 2.0 * costmap.layered.circumscribed_radius
                cm.clear_square(robot[0], robot[1], side, invert=True, value=FREE_SPACE)
        return cm

    def clear_costmaps(self, _req):
        self.node.global_costmap.reset_layers()
        self.node.local_costmap.reset_layers()
        return EmptyResponse()
