"""move_base node: global costmap + planner, local costmap + local planner, recoveries, action.

ROS API: docs/navigation.md#ros-api-move_base, generated from ``API`` below. The planners are
  chosen by their pluginlib names and read their parameters in ``~<class name>/``; each
  parameter in the namespace that none of the parts reads is warned about once, naming it
  (``config.known_parameters``).
Goals: one off the global costmap is ABORTED at once with a text naming the reason (ROS plans
  to it until the patience and the recoveries run out); a goal in an obstacle, an unreachable
  goal, a controller that finds no command or an oscillating robot is ABORTED after
  planner_patience / controller_patience and the recovery behaviours, with a text saying
  which; cancel -> PREEMPTED with a zero /cmd_vel. While a sensor of the local costmap is out
  of date (expected_update_rate) the robot is held still, with ROS's warning.
dynamic_reconfigure (ROS's .cfg sets; a change is used from the next control cycle): move_base's
  own (MoveBase.cfg) at ``~`` (a new base_global_planner or base_local_planner is loaded with
  its namespace), the local planner's at ``~TrajectoryPlannerROS`` (BaseLocalPlanner.cfg) or
  ``~DWAPlannerROS`` (DWAPlanner.cfg), each costmap's at ``~<costmap>`` and each of its layers'
  at ``~<costmap>/<layer>`` (see ``costmap_ros``).
Faults: a goal with a NaN / inf position or an invalid quaternion (NaN, inf, zero) is ABORTED
  naming it (a non-normalised quaternion is used normalised), one in an unknown frame names the
  tf error; while the local costmap is not current (a sensor silent for longer than its
  ``expected_update_rate``) the robot is stopped, the goal kept, and it resumes when the data
  is back; when sim time jumps back the goal is planned again from the robot's pose (log line).
  When the node shuts down during a goal, the robot is stopped and the goal aborted as far as
  the closing topics allow (as ROS move_base aborts it), without a traceback.
"""
from __future__ import annotations

import contextlib

import numpy as np
import rospy
import tf2_ros
from geometry_msgs.msg import PoseStamped, Twist
from move_base_msgs.msg import MoveBaseAction, MoveBaseActionGoal, MoveBaseFeedback, RecoveryStatus

from omni_common.actionlib_ros import keep_status_across_time_jumps
from omni_common.api import NodeApi, ParamSet, Topic
from omni_common.conversions import (
    pose2d_from_pose,
    pose2d_from_transform,
    pose_stamped,
    quaternion_is_valid,
    twist_msg,
)
from omni_common.node import run, shutting_down, warn_unknown
from omni_common.publisher_ros import direct_publisher
from omni_common.reconfigure_ros import ReconfigureServer
from omni_common.se2 import compose
from omni_common.tf_ros import tf_listener
from omni_common.timing_ros import published_timings

from ..costmap.costmap_ros import Costmap2DROS
from ..costmap.ros_api import PLUGINS as COSTMAP_PLUGINS
from ..costmap.ros_api import costmap_api
from ..grid_search import geodesic_distance, gradient_path, search
from ..planner import PlanResult
from ..planner.global_planner import GlobalPlannerParams, traversal_costs
from .action_ros import SettledActionServer
from .config import NodeConfig, known_parameters, read_config, reconfigured
from .core import BackgroundPlanner, MoveBaseCore, Outcome
from .params import ClearCostmapRecoveryParams, MoveBaseParams, RotateRecoveryParams
from .planners import PLANNER_PARAMS, PLANNER_PLUGINS, PLANNER_PUBLISHES, PLANNER_SERVICES
from .planners_ros import load_planners
from .reconfigure import MOVE_BASE
from .recovery import make_recoveries
from .recovery_ros import CostmapServices
from .services_ros import MoveBaseServices

__all__ = ["MoveBaseNode", "known_parameters", "main", "make_node", "read_config"]
COSTMAPS = costmap_api("{global,local}_costmap")
API = NodeApi(
    name="move_base", page="docs/navigation.md",
    summary="Costmaps, planners, recoveries and the move_base action (drop-in for ROS 1's).",
    params=(
        ParamSet(MoveBaseParams, doc="move_base's own; MoveBase.cfg's set is reconfigurable at ~"),
        *COSTMAPS.params, *PLANNER_PARAMS,
        ParamSet(ClearCostmapRecoveryParams, "<clear_costmap_recovery>/",
                 doc="each clear_costmap_recovery of recovery_behaviors"),
        ParamSet(RotateRecoveryParams, "<rotate_recovery>/",
                 doc="each rotate_recovery: sim_granularity and frequency here, the others read "
                     "from ~TrajectoryPlannerROS/ under the names in parentheses")),
    other_params=(
        Topic("~recovery_behaviors", "list of {name, type}",
              "the recovery behaviours in order (ROS's default list when absent)"),
        Topic("~<costmap>/plugins", "list of {name, type}",
              "the costmap's layers (without it: the pre-Hydro layers)")),
    subscribes=(
        Topic("move_base_simple/goal", "geometry_msgs/PoseStamped", "a goal without the action"),
        Topic("odom", "nav_msgs/Odometry", "the robot's velocity for the local planner"),
        *COSTMAPS.subscribes),
    publishes=(
        Topic("cmd_vel", "geometry_msgs/Twist", "the velocity command"),
        Topic("~current_goal", "geometry_msgs/PoseStamped", "the goal, in the global frame"),
        Topic("~recovery_status", "move_base_msgs/RecoveryStatus", "each recovery's start"),
        Topic("move_base/goal", "move_base_msgs/MoveBaseActionGoal",
              "a move_base_simple/goal passed on to the action"),
        *COSTMAPS.publishes, *PLANNER_PUBLISHES,
        Topic("~timing", "std_msgs/String", "latched JSON timings of plan, one global plan, and "
              "<costmap>/map_update, a costmap updated from a new map",
              computed="omni_common.timing_ros.published_timings")),
    services=(
        Topic("~make_plan", "nav_msgs/GetPlan", "from the robot, or req.start, to req.goal; "
              "answered while a goal runs too"),
        Topic("~clear_costmaps", "std_srvs/Empty", "clear both costmaps"), *PLANNER_SERVICES),
    action_servers=(Topic("move_base", "move_base_msgs/MoveBaseAction",
                          "the goals; feedback base_position in the global costmap's frame"),),
    tf_needs=COSTMAPS.tf_needs, plugins=(*PLANNER_PLUGINS, *COSTMAP_PLUGINS))
ZERO = (0.0, 0.0, 0.0)


def warm_up_numba():
    """Compile (or load from numba's cache) the search kernels before the first goal."""
    g, _ = search(traversal_costs(np.zeros((4, 4), dtype=np.uint8), GlobalPlannerParams()),
                  (0, 0), (3, 3))
    gradient_path(g.reshape(4, 4), (0, 0), (3, 3))
    geodesic_distance(np.zeros((4, 4), dtype=bool), np.eye(4, dtype=bool))


class MoveBaseNode:
    def __init__(self, cfg: NodeConfig):
        self.cfg = cfg
        mb = cfg.move_base
        warm_up_numba()
        self.tf, self.tf_listener = tf_listener(10.0)
        self.timings = published_timings()
        self.global_costmap = Costmap2DROS("global_costmap", self.tf, self.timings)
        self.local_costmap = Costmap2DROS("local_costmap", self.tf, self.timings)
        self.planners = load_planners(cfg, self.global_costmap, self.local_costmap,
                                      self.goal_pose)
        self.recovery_services = CostmapServices(self.global_costmap, self.local_costmap)
        self.recoveries = self._make_recoveries(cfg)
        # the global planner in a thread of its own, as move_base's planner thread: a plan
        # (tens of ms on the maze, more on a large map) no longer stretches the control cycle
        self.background = BackgroundPlanner(self._plan, lambda reason: PlanResult(
            False, np.zeros((0, 3)), reason=reason))
        self.core = MoveBaseCore(mb, self.background, self.controller, self.recoveries)
        self.cmd_pub = direct_publisher("cmd_vel", Twist)
        self.goal_pub = rospy.Publisher("~current_goal", PoseStamped, queue_size=1)
        self.recovery_pub = rospy.Publisher("~recovery_status", RecoveryStatus, queue_size=1)
        self.action_goal_pub = rospy.Publisher("move_base/goal", MoveBaseActionGoal,
                                               queue_size=1)
        self.simple_sub = rospy.Subscriber("move_base_simple/goal", PoseStamped,
                                           self._on_simple_goal, queue_size=1)
        self.services = MoveBaseServices(self)
        self.rates = {}
        if mb.shutdown_costmaps:
            self._costmaps_active(False)
        self.server = SettledActionServer("move_base", MoveBaseAction, self._execute)
        self.pending = None  # move_base's parameters from dynamic_reconfigure (next cycle)
        self.reconfigure = ReconfigureServer(MOVE_BASE, cfg.move_base, self._on_reconfigure)
        self.server.start()
        keep_status_across_time_jumps(self.server)
        rospy.loginfo("move_base: ready (global planner %s, local planner %s, recoveries %s)",
                      mb.base_global_planner, mb.base_local_planner,
                      ", ".join(r.name for r in self.recoveries) or "none")

    @property
    def frame(self) -> str:
        return self.global_costmap.params.global_frame

    @property
    def planner(self):
        """The global planner's ROS side (``global_planner_ros``)."""
        return self.planners.global_planner

    @property
    def controller(self):
        """The local planner's ROS side (``local_planner_ros``)."""
        return self.planners.local_planner

    def _make_recoveries(self, cfg: NodeConfig):
        services = self.recovery_services
        return make_recoveries(cfg.recoveries, services.clear, services.collides)

    # --- dynamic_reconfigure ------------------------------------------------------------
    def _on_reconfigure(self, mb: MoveBaseParams):
        self.pending = mb

    def _apply_reconfigure(self) -> bool:
        """Use move_base's new parameters (if any) from this cycle on; True if there were. A new
        planner is loaded with its namespace; when a parameter is bad nothing changes (a
        warning), and the running planners stay."""
        mb, self.pending = self.pending, None
        if mb is None:
            return False
        try:
            cfg = reconfigured(self.cfg, mb, rospy.get_param("~", {}))
        except ValueError as err:
            rospy.logwarn("move_base: new parameters not used, %s", err)
            return False
        self.planners = load_planners(cfg, self.global_costmap, self.local_costmap,
                                      self.goal_pose, running=(self.cfg, self.planners))
        self.cfg = cfg
        self.recoveries = self._make_recoveries(cfg)
        self.core.params, self.core.controller = mb, self.controller
        self.core.recoveries = self.recoveries if mb.recovery_behavior_enabled else []
        return True

    # --- pieces given to the state machine --------------------------------------------------
    def _plan(self, pose, goal):
        with self.timings.measure("plan"):
            return self.planner.make_plan(pose, goal)

    def _check_goal(self, goal) -> str:
        x0, y0, x1, y1 = self.global_costmap.bounds()
        x, y = goal[0], goal[1]
        tol = self.cfg.planner.default_tolerance
        if not (x0 - tol <= x < x1 + tol and y0 - tol <= y < y1 + tol):
            return (f"goal off the map: ({x:.2f}, {y:.2f}) lies outside the global costmap "
                    f"[{x0:.2f}, {x1:.2f}] x [{y0:.2f}, {y1:.2f}] m")
        return ""

    def _costmaps_active(self, active: bool):
        for cm in (self.global_costmap, self.local_costmap):
            if active:
                cm.start()
            else:
                cm.stop()

    # --- action -----------------------------------------------------------------------------
    def goal_pose(self, target: PoseStamped):
        """Goal (x, y, yaw) in the global costmap's frame, or an error text."""
        p, q = target.pose.position, target.pose.orientation
        if not all(np.isfinite([p.x, p.y, p.z])):
            return None, f"goal position ({p.x}, {p.y}) is not finite"
        if not quaternion_is_valid(q):
            return None, (f"goal has an invalid quaternion ({q.x}, {q.y}, {q.z}, {q.w}): NaN, "
                          f"inf or zero")
        g = pose2d_from_pose(target.pose)
        src = target.header.frame_id.lstrip("/") or self.frame
        if src != self.frame:
            try:
                tf = self.tf.lookup_transform(self.frame, src, rospy.Time(0), rospy.Duration(0.5))
            except tf2_ros.TransformException as err:
                return None, f"cannot transform the goal from {src} to {self.frame}: {err}"
            g = compose(pose2d_from_transform(tf), g)
        return g, ""

    def _start_goal(self, target: PoseStamped):
        self._apply_reconfigure()
        goal, err = self.goal_pose(target)
        if goal is None:
            return err
        if self.cfg.move_base.shutdown_costmaps:
            self._costmaps_active(True)
        pose = self.wait_pose()
        if pose is None:
            return "no robot pose in the global frame (tf)"
        self.goal_pub.publish(pose_stamped(goal, self.frame, rospy.Time.now()))
        refused = self._check_goal(goal)
        if refused:
            return refused
        self.controller.reset()
        self.core.set_goal(goal, rospy.Time.now().to_sec(), pose)
        rospy.loginfo("move_base: new goal (%.2f, %.2f, %.2f)", *goal)
        return ""

    def wait_pose(self, timeout=2.0):
        end = rospy.Time.now() + rospy.Duration(timeout)
        while not rospy.is_shutdown():
            pose = self.global_costmap.get_robot_pose()
            if pose is not None or rospy.Time.now() > end:
                return pose
            try:
                rospy.sleep(0.05)
            except rospy.ROSTimeMovedBackwardsException:
                end = rospy.Time.now() + rospy.Duration(timeout)
        return None

    def _finish(self, outcome, text):
        self.cmd_pub.publish(twist_msg(ZERO))
        self.core.goal = None
        if self.cfg.move_base.shutdown_costmaps:
            self._costmaps_active(False)
        if outcome is Outcome.SUCCEEDED:
            self.server.set_succeeded(text=text)
        elif outcome is Outcome.ABORTED:
            rospy.logwarn("move_base: goal aborted: %s", text)
            self.server.set_aborted(text=text)
        else:
            self.server.set_preempted(text=text)

    def _sleep(self, hz):
        if hz not in self.rates:
            # reset=True: a jump back of sim time restarts the rate instead of raising
            self.rates[hz] = rospy.Rate(hz, reset=True)
        self.rates[hz].sleep()

    def _execute(self, goal_msg):
        """actionlib's execute callback. At shut-down its waits (rospy.sleep, Rate.sleep) raise
        ROSInterruptException and its publishers close (ROSException): the goal then ends with
        :meth:`_abort_at_shutdown`, not with actionlib's "Exception in your execute callback"."""
        try:
            self._control(goal_msg)
        except rospy.ROSException:
            if not shutting_down():
                raise
            self._abort_at_shutdown()

    def _abort_at_shutdown(self):
        """Stop the robot and abort the active goal, each as far as the closing topics allow."""
        with contextlib.suppress(rospy.ROSException):
            self.cmd_pub.publish(twist_msg(ZERO))
        with contextlib.suppress(rospy.ROSException):
            if self.server.is_active():
                self.server.set_aborted(text="move_base shut down")

    def _control(self, goal_msg):
        err = self._start_goal(goal_msg.target_pose)
        if err:
            return self._finish(Outcome.ABORTED, err)
        hz = self.cfg.move_base.controller_frequency
        while not rospy.is_shutdown():
            if self.server.is_preempt_requested() and self._preempted():
                return None
            if self._apply_reconfigure():
                hz = self.cfg.move_base.controller_frequency
            start = rospy.get_time()
            pose = self._pose_if_safe()
            if pose is None:
                self.cmd_pub.publish(twist_msg(ZERO))
                self._sleep(hz)
                continue
            res = self.core.step(rospy.Time.now().to_sec(), pose)
            self._report(res, pose)
            if res.outcome is not Outcome.ACTIVE:
                return self._finish(res.outcome, res.text)
            self.cmd_pub.publish(twist_msg(res.twist))
            self._keep_rate(start, res.rate or hz)
        return self._abort_at_shutdown()

    def _preempted(self) -> bool:
        """A cancel or a new goal: True when the goal ended (cancelled, or the new one refused)."""
        if not self.server.is_new_goal_available():
            self._finish(None, "goal cancelled: robot stopped")
            return True
        err = self._start_goal(self.server.accept_new_goal().target_pose)
        if err:
            self._finish(Outcome.ABORTED, err)
            return True
        return False

    def _pose_if_safe(self):
        """The robot pose, or None while there is none or the local costmap is out of date."""
        pose = self.global_costmap.get_robot_pose()
        current, stale = self.local_costmap.is_current()
        if not current:
            rospy.logwarn_throttle(1.0, "move_base: Sensor data is out of date, we're not going "
                                   "to allow commanding of the base for safety: sensor data "
                                   "out of date (%s silent), robot stopped until it is back",
                                   ", ".join(stale))
            return None
        return pose

    def _report(self, res, pose):
        """What a control step did: its notice, a new plan, a recovery started, the feedback."""
        if res.notice:
            rospy.logwarn("move_base: %s", res.notice)
        if res.new_plan is not None:
            self.planner.publish_plan(res.new_plan)
        if res.recovery_started is not None:
            self._publish_recovery(res.recovery_started, pose)
        feedback = MoveBaseFeedback()
        feedback.base_position = pose_stamped(pose, self.frame, rospy.Time.now())
        self.server.publish_feedback(feedback)

    def _keep_rate(self, start: float, hz: float):
        took = rospy.get_time() - start
        if took > 1.0 / hz:  # as move_base's, a second at most
            rospy.logwarn_throttle(1.0, "Control loop missed its desired rate of %.4fHz... the "
                                   "loop actually took %.4f seconds", hz, took)
        self._sleep(hz)

    def _publish_recovery(self, index: int, pose):
        msg = RecoveryStatus()
        msg.pose_stamped = pose_stamped(pose, self.frame, rospy.Time.now())
        msg.current_recovery_number = index
        msg.total_number_of_recoveries = len(self.recoveries)
        msg.recovery_behavior_name = self.recoveries[index].name
        self.recovery_pub.publish(msg)
        rospy.logwarn("move_base: recovery behaviour %d of %d: %s", index + 1,
                      len(self.recoveries), msg.recovery_behavior_name)

    def _on_simple_goal(self, msg: PoseStamped):
        action_goal = MoveBaseActionGoal()
        action_goal.header.stamp = rospy.Time.now()
        action_goal.goal.target_pose = msg
        self.action_goal_pub.publish(action_goal)


def make_node(_params=None) -> MoveBaseNode:
    """The node from its private namespace; ValueError naming a bad parameter."""
    private = rospy.get_param("~", {})
    try:
        cfg = read_config(private, warn=rospy.logwarn)
        warn_unknown(known_parameters(private), values=private)
    except ValueError as err:
        raise ValueError(f"bad parameter: {err}") from None
    return MoveBaseNode(cfg)


def main(argv=None) -> int:
    return run("move_base", None, make_node)
