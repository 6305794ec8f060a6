"""explore: autonomous mapping by frontier exploration on the live SLAM map (explore_lite-like).

At ``~planner_frequency`` the node finds the frontiers of the latest map, scores them by path
cost through move_base's global costmap and by information gain, and sends the best one's goal
to move_base (keeping the robot's heading: the omni base never turns on the spot to look); see
``omni_navigation.explore.explorer``. Only frontiers inside ``~boundary`` and within
``~max_distance`` of the start are explored; a goal whose path got no shorter for
``~progress_timeout`` is dropped with its frontier. When no reachable frontier worth visiting
is left (inside the boundary) it logs one line "exploration complete: ..." (explored area,
time, path length), cancels the goal and stops the robot. Progress (explored area, frontiers
left, rate, estimate) is logged every ``~progress_period``.

ROS API: docs/exploration.md#ros-api-explore, generated from ``API`` below. Each grid is
converted only where it changed: an update's window, the cells a whole grid of the same size and
origin changed (:class:`.conversions.LiveGrid`). A map or costmap that cannot be read (its size
and data disagree, a bad resolution) is dropped on arrival with a throttled warning ("grid
dropped"), the last good one kept; so is an update that does not fit its grid ("update
dropped").
"""
from __future__ import annotations

import math
import threading

import actionlib
import rospy
import tf2_ros
from actionlib.action_client import CommState
from actionlib_msgs.msg import GoalStatus
from geometry_msgs.msg import Twist
from move_base_msgs.msg import MoveBaseAction, MoveBaseGoal
from std_msgs.msg import String
from visualization_msgs.msg import MarkerArray

from omni_common.api import NodeApi, ParamSet, Tf, Topic
from omni_common.conversions import (
    OccupancyGridArray,
    OccupancyGridUpdateArray,
    pose2d_from_transform,
    pose_stamped,
)
from omni_common.node import run
from omni_common.tf_ros import tf_listener
from omni_common.timing_ros import published_timings

from ..costmap.costs import costs_from_published
from .conversions import LiveGrid, frontier_markers, progress_msg
from .explorer import NO_PATH_COSTMAP, Explorer
from .frontiers import classes_of
from .params import ExploreParams

API = NodeApi(
    name='explore', page='docs/exploration.md',
    summary='Autonomous mapping by frontier exploration on the live SLAM map (explore_lite-like).',
    params=(ParamSet(ExploreParams, doc="explore_lite's names where the meaning is the same"),),
    subscribes=(
        Topic('<~costmap_topic>', 'nav_msgs/OccupancyGrid',
              'the SLAM map, where frontiers are found', computed='~costmap_topic'),
        Topic('<~costmap_topic>_updates', 'map_msgs/OccupancyGridUpdate',
              "its updates (our slam_gmapping's map_updates)", computed='~costmap_topic'),
        Topic('<~path_costmap_topic>', 'nav_msgs/OccupancyGrid',
              'the costs of the path search (none when the parameter is empty)',
              computed='~path_costmap_topic'),
        Topic('<~path_costmap_topic>_updates', 'map_msgs/OccupancyGridUpdate',
              "its updates (costmap_2d sends the whole grid only when its size changes)",
              computed='~path_costmap_topic')),
    publishes=(
        Topic('~frontiers', 'visualization_msgs/MarkerArray',
              'frontiers, dropped ones with the reason, goals and ~boundary; when ~visualize'),
        Topic('~progress', 'std_msgs/String',
              'latched JSON: state (exploring or complete), elapsed_s, explored_m2, rate_m2_s, '
              'frontiers, frontier_gain_m2, eta_s, path_m, goals, not_cleared, '
              'open_approaches, goal'),
        Topic('cmd_vel', 'geometry_msgs/Twist', 'zero at the end'),
        Topic('~timing', 'std_msgs/String', 'latched JSON timing of step, one planning cycle',
              computed='omni_common.timing_ros.published_timings')),
    action_clients=(Topic('move_base', 'move_base_msgs/MoveBaseAction', 'the goals'),),
    tf_needs=(Tf("the map's frame", '~robot_base_frame', 'the robot pose'),))

POSE_RATE = 10.0  # [Hz] robot pose samples for the path length


def region_text(p: ExploreParams) -> str:
    """Where frontiers are explored, for the start line ("" everywhere)."""
    out = f" inside ~boundary ({len(p.boundary)} points)" if p.boundary else ""
    if p.max_distance > 0.0:
        out += f"{',' if out else ''} within {p.max_distance:g} m of the start"
    return out


class ExploreNode:
    def __init__(self, params: ExploreParams):
        self.p = params
        self.explorer = Explorer(params)
        self.lock = threading.Lock()
        self.grid_lock = threading.Lock()  # the grids and their updates
        self.grids = {"map": LiveGrid(classes_of), "path costmap": LiveGrid(costs_from_published)}
        self.tf, self.tf_listener = tf_listener(10.0)
        # one goal handle per goal: a new goal replaces the old one on move_base's side
        self.client = actionlib.ActionClient("move_base", MoveBaseAction)
        self.handle = None
        self.marker_pub = rospy.Publisher("~frontiers", MarkerArray, queue_size=1)
        self.progress_pub = rospy.Publisher("~progress", String, queue_size=1, latch=True)
        self.timings = published_timings()
        self.cmd_pub = rospy.Publisher("cmd_vel", Twist, queue_size=1)
        topics = {"map": params.costmap_topic, "path costmap": params.path_costmap_topic}
        self.subs = []
        for key, topic in topics.items():
            if topic:
                self.subs += [rospy.Subscriber(topic, OccupancyGridArray, self._on_grid, key,
                                               queue_size=1),
                              rospy.Subscriber(topic + "_updates", OccupancyGridUpdateArray,
                                               self._on_update, key, queue_size=10)]
        self.goal_id = 0
        self.last_log = -math.inf

    # --- inputs -----------------------------------------------------------------------------
    def _on_grid(self, msg, key: str):
        # checked on arrival: a bad grid is reported at once and the last good one kept
        with self.grid_lock:
            try:
                self.grids[key].full(msg)
            except ValueError as err:
                rospy.logwarn_throttle(5.0, "explore: grid dropped: %s (%s)", err, key)

    def _on_update(self, update, key: str):
        with self.grid_lock:
            if self.grids[key].grid is None:
                return  # the whole grid comes first (costmap_2d sends it to each subscriber)
            try:
                self.grids[key].update(update)
            except ValueError as err:
                rospy.logwarn_throttle(5.0, "explore: %s: update dropped (%s)", err, key)

    def robot_pose(self, frame: str):
        """(x, y, yaw) of the robot in ``frame``, or None when tf has none recent enough."""
        try:
            t = self.tf.lookup_transform(frame, self.p.robot_base_frame, rospy.Time(0))
        except tf2_ros.TransformException as err:
            rospy.logwarn_throttle(5.0, "explore: no robot pose in %s: %s", frame, err)
            return None
        age = (rospy.Time.now() - t.header.stamp).to_sec()
        if age > self.p.transform_tolerance:
            rospy.logwarn_throttle(5.0, "explore: robot pose is %.2f s old (transform_tolerance "
                                   "%.2f s)", age, self.p.transform_tolerance)
            return None
        return pose2d_from_transform(t)

    def _sample_pose(self, _event):
        with self.grid_lock:
            frame = self.grids["map"].frame
        if not frame:  # no map yet
            return
        pose = self.robot_pose(frame)
        if pose is not None:
            with self.lock:
                self.explorer.add_pose(pose)

    def _grids(self):
        """(frontier grid, path costmap, frame, map stamp) of the latest grids, or None."""
        with self.grid_lock:
            m, c = self.grids["map"], self.grids["path costmap"]
            grid, costmap = m.snapshot(), c.snapshot()
            frame, cost_frame, stamp = m.frame, c.frame, m.stamp
        if grid is None or (self.p.path_costmap_topic and costmap is None):
            return None
        if costmap is not None and (cost_frame or frame) != frame:
            rospy.logwarn_throttle(5.0, "explore: the path costmap is in %s, the map in %s: "
                                   "costmap dropped", cost_frame, frame)
            return None
        if costmap is None:  # the map's own obstacles, no inflation
            costmap = grid
        return grid, costmap, frame, stamp

    # --- the loop -------------------------------------------------------------------------
    def run(self):
        rospy.loginfo("explore: waiting for move_base")
        while not rospy.is_shutdown() and not self.client.wait_for_server(rospy.Duration(5.0)):
            rospy.loginfo("explore: still waiting for the move_base action server")
        self.pose_timer = rospy.Timer(rospy.Duration(1.0 / POSE_RATE), self._sample_pose)
        rate = rospy.Rate(self.p.planner_frequency)
        rospy.loginfo("explore: exploring (frontiers on %s, path costs on %s)%s",
                      self.p.costmap_topic, self.p.path_costmap_topic or self.p.costmap_topic,
                      region_text(self.p))
        while not rospy.is_shutdown():
            with self.timings.measure("step"):
                done = self.step()
            if done:
                break
            rate.sleep()
        rospy.spin()  # keep ~progress and ~frontiers up

    def step(self) -> bool:
        """One planning cycle; True once exploration is complete."""
        grids = self._grids()
        if grids is None:
            rospy.loginfo_throttle(10.0, "explore: waiting for the map and the costmap")
            return False
        grid, costmap, frame, stamp = grids
        pose = self.robot_pose(frame)
        if pose is None:
            return False
        now = rospy.get_time()
        with self.lock:
            decision = self.explorer.plan(grid, costmap, pose, now, stamp)
            figures = self.explorer.progress(now)
            events = self.explorer.drain_events()
        for text in events:
            rospy.loginfo("explore: %s", text)
        if decision.action == "goal":
            self._send(decision.goal, frame, decision.reason)
        elif decision.reason == NO_PATH_COSTMAP:
            rospy.loginfo_throttle(10.0, "explore: waiting: %s (%s)", decision.reason,
                                   self.p.path_costmap_topic or self.p.costmap_topic)
        self.progress_pub.publish(progress_msg(figures))
        if self.p.visualize:
            self.marker_pub.publish(frontier_markers(self.explorer.frontiers, self.explorer.grid,
                                                     figures["goal"], frame, rospy.Time.now(),
                                                     self.explorer.region.boundary))
        if decision.action == "complete":
            self._finish(figures)
            return True
        if now - self.last_log >= self.p.progress_period:
            self.last_log = now
            self._log(figures)
        return False

    def _send(self, goal, frame: str, why: str):
        self.goal_id += 1
        gid = self.goal_id
        target = MoveBaseGoal(target_pose=pose_stamped(goal, frame, rospy.Time.now()))
        self.handle = self.client.send_goal(target, transition_cb=lambda gh: self._on_transition(
            gid, gh))
        rospy.loginfo("explore: goal %d (%.2f, %.2f): %s", gid, goal[0], goal[1], why)

    def _on_transition(self, gid: int, gh):
        if gid != self.goal_id or gh.get_comm_state() != CommState.DONE:
            return  # a goal we replaced, or not over yet
        outcome = {GoalStatus.SUCCEEDED: "succeeded", GoalStatus.ABORTED: "aborted",
                   GoalStatus.REJECTED: "aborted"}.get(gh.get_goal_status())
        if outcome is None:
            return
        if outcome == "aborted":
            rospy.logwarn("explore: goal %d aborted by move_base: %s", gid,
                          gh.get_goal_status_text())
        with self.lock:
            self.explorer.goal_ended(outcome, rospy.get_time())

    def _log(self, f: dict):
        eta = "unknown" if not math.isfinite(f["eta_s"]) else f"about {f['eta_s']:.0f} s"
        rospy.loginfo("explore: %.1f m^2 explored, %d frontiers left (%.1f m^2 in view), "
                      "%.2f m^2/s, %s to go; %.0f s, %.1f m driven, %d goals",
                      f["explored_m2"], f["frontiers"], f["frontier_gain_m2"], f["rate_m2_s"],
                      eta, f["elapsed_s"], f["path_m"], f["goals"])

    def _finish(self, f: dict):
        self.goal_id += 1  # whatever move_base says about the last goal no longer counts
        self.client.cancel_all_goals()
        for _ in range(3):
            self.cmd_pub.publish(Twist())
            rospy.sleep(0.05)
        rospy.loginfo("explore: exploration complete: %.1f m^2 explored in %.1f s, path %.1f m "
                      "(%d goals, %d frontiers not cleared, %d approaches into open space)",
                      f["explored_m2"], f["elapsed_s"], f["path_m"], f["goals"],
                      f["not_cleared"], f["open_approaches"])


def main() -> int:
    return run("explore", ExploreParams, ExploreNode)
