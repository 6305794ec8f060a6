"""move_base node: global costmap + planner, local costmap + DWA, recoveries, action server.

Action: ``move_base`` (move_base_msgs/MoveBaseAction; feedback base_position in the global
  costmap's frame). A goal in an obstacle of the static map or off the global costmap is
  ABORTED at once with a text naming the reason; an unreachable goal or a controller that finds
  no command is ABORTED after the patience and the recovery behaviours; cancel -> PREEMPTED with
  a zero /cmd_vel.
Subscribed: ``move_base_simple/goal`` (geometry_msgs/PoseStamped), ``odom``
  (nav_msgs/Odometry: the robot's velocity for the dynamic window), the costmaps' map and scan
  topics.
Published: ``cmd_vel`` (geometry_msgs/Twist), ``~<Planner>/plan`` (nav_msgs/Path, Planner =
  NavfnROS or GlobalPlanner), ``~current_goal`` (PoseStamped), ``~DWAPlannerROS/local_plan``,
  ``~DWAPlannerROS/global_plan`` (Path), ``~DWAPlannerROS/trajectory_cloud`` and
  ``~DWAPlannerROS/cost_cloud`` (sensor_msgs/PointCloud2, when publish_traj_pc /
  publish_cost_grid_pc), ``~global_costmap/costmap``, ``~local_costmap/costmap``
  (OccupancyGrid) and their ``footprint`` (PolygonStamped).
Services: ``~make_plan`` (nav_msgs/GetPlan), ``~clear_costmaps`` (std_srvs/Empty).
dynamic_reconfigure (ROS's .cfg sets; a change is used from the next control cycle): move_base's
  own (MoveBase.cfg) at ``~``, DWAPlannerROS's at ``~DWAPlannerROS``, each costmap's at
  ``~<costmap>`` and each of its layers' at ``~<costmap>/<layer>`` (see ``costmap_ros``).
Faults: a goal with a NaN / inf position or an invalid quaternion (NaN, inf, zero) is ABORTED
  naming it (a non-normalised quaternion is used normalised), one in an unknown frame names the
  tf error; while the local costmap is not current (a sensor silent for longer than its
  ``expected_update_rate``) the robot is stopped, the goal kept, and it resumes when the data
  is back; when sim time jumps back the goal is planned again from the robot's pose (log line).
Parameters: move_base's (``MoveBaseParams``) in ``~``; costmap_2d's in ``~global_costmap/`` and
  ``~local_costmap/``; DWAPlannerROS's in ``~DWAPlannerROS/`` (``DWAParams``; its
  controller_frequency defaults to move_base's); the planner's in ``~NavfnROS/`` or
  ``~GlobalPlanner/`` (``GlobalPlannerParams``; NavfnROS uses navfn's fixed neutral 50, factor
  0.8, lethal 253). Rotate recovery uses DWA's max/min_vel_theta and acc_lim_theta.
"""
from __future__ import annotations

import dataclasses
import threading

import actionlib
import numpy as np
import rospy
import tf2_ros
from geometry_msgs.msg import PoseStamped, Twist
from move_base_msgs.msg import MoveBaseAction, MoveBaseActionGoal, MoveBaseFeedback
from nav_msgs.msg import Odometry, Path
from nav_msgs.srv import GetPlan, GetPlanResponse
from sensor_msgs.msg import PointCloud2
from std_srvs.srv import Empty, EmptyResponse

from omni_common.actionlib_ros import keep_status_across_time_jumps
from omni_common.conversions import (
    path_msg,
    pose2d_from_pose,
    pose2d_from_transform,
    pose_stamped,
    quaternion_is_valid,
    twist_msg,
)
from omni_common.node import run, warn_unknown
from omni_common.params import from_mapping, names_of
from omni_common.reconfigure_ros import ReconfigureServer
from omni_common.se2 import compose
from omni_common.tf_ros import Buffer, TransformListener

from ..costmap.config import known_parameters as costmap_parameters
from ..costmap.costmap_ros import Costmap2DROS
from ..dwa import ALIASES, DWAParams, DWAPlanner
from ..dwa.conversions import cost_grid_cloud, trajectory_cloud
from ..dwa.reconfigure import DWA_PLANNER
from ..grid_search import geodesic_distance, search
from ..planner import NAVFN_FIXED, GlobalPlanner, GlobalPlannerParams
from .core import MoveBaseCore, Outcome
from .params import MoveBaseParams, RotateRecoveryParams
from .reconfigure import MOVE_BASE
from .recovery import ClearCostmapRecovery, RotateRecovery

ZERO = (0.0, 0.0, 0.0)


@dataclasses.dataclass(frozen=True)
class NodeConfig:
    move_base: MoveBaseParams
    dwa: DWAParams
    planner: GlobalPlannerParams
    rotate: RotateRecoveryParams


def read_config(private: dict) -> NodeConfig:
    """Every parameter of the node from its private namespace (a nested dict); raises
    ValueError naming a bad parameter."""
    mb = from_mapping(MoveBaseParams, private).validate()
    dwa_dict = dict(private.get("DWAPlannerROS", {}))
    dwa_dict.setdefault("controller_frequency", mb.controller_frequency)
    dwa = from_mapping(DWAParams, dwa_dict, aliases=ALIASES).validate()
    planner = planner_config(mb, private)
    rotate = RotateRecoveryParams(max_rotational_vel=dwa.max_vel_theta,
                                  min_rotational_vel=max(min(dwa.min_vel_theta,
                                                             dwa.max_vel_theta), 0.05),
                                  acc_lim_th=max(dwa.acc_lim_theta, 0.1)).validate()
    return NodeConfig(mb, dwa, planner, rotate)


def known_parameters(private: dict) -> dict:
    """The names move_base reads in its namespace (a schema of ``unknown_parameters``)."""
    schema = names_of(MoveBaseParams)
    schema["DWAPlannerROS"] = names_of(DWAParams, aliases=ALIASES)
    schema.update({ns: names_of(GlobalPlannerParams) for ns in ("NavfnROS", "GlobalPlanner")})
    for name in ("global_costmap", "local_costmap"):
        ns = private.get(name, {})
        schema[name] = costmap_parameters(ns if isinstance(ns, dict) else {})
    return schema


def planner_config(mb: MoveBaseParams, private: dict) -> GlobalPlannerParams:
    """The global planner's parameters from its namespace (NavfnROS or GlobalPlanner)."""
    pl_dict = dict(private.get(mb.planner_name, {}))
    if mb.planner_name == "NavfnROS":
        pl_dict.update(NAVFN_FIXED)
    return from_mapping(GlobalPlannerParams, pl_dict).validate()


class LocalController:
    """The DWA planner on the local costmap, with the global plan moved into its frame."""

    def __init__(self, node: "MoveBaseNode"):
        self.node = node
        self.cfg = node.cfg.dwa
        self.dwa = DWAPlanner(self.cfg)
        self.global_plan = np.zeros((0, 3))
        self.vel = np.zeros(3)
        self.pose = None
        self.odom_sub = rospy.Subscriber("odom", Odometry, self._on_odom, queue_size=1)
        ns = "~DWAPlannerROS/"
        self.local_pub = rospy.Publisher(ns + "local_plan", Path, queue_size=1)
        self.global_pub = rospy.Publisher(ns + "global_plan", Path, queue_size=1)
        self.traj_pub = rospy.Publisher(ns + "trajectory_cloud", PointCloud2, queue_size=1)
        self.cost_pub = rospy.Publisher(ns + "cost_cloud", PointCloud2, queue_size=1)
        self.pending = None  # parameters from dynamic_reconfigure, used from the next cycle
        self.reconfigure = ReconfigureServer(DWA_PLANNER, self.cfg, self._on_reconfigure,
                                             "~DWAPlannerROS")

    def _on_reconfigure(self, cfg: DWAParams):
        self.pending = cfg

    def _apply_pending(self):
        cfg, self.pending = self.pending, None
        if cfg is not None:
            self.cfg = cfg
            self.dwa.reconfigure(cfg)

    def _on_odom(self, msg: Odometry):
        t = msg.twist.twist
        v = np.array([t.linear.x, t.linear.y, t.angular.z])
        if np.all(np.isfinite(v)):
            self.vel = v

    def reset(self):
        self.dwa.reset()

    def set_plan(self, plan_global: np.ndarray):
        self.global_plan = plan_global

    def _local_inputs(self):
        self._apply_pending()
        local = self.node.local_costmap
        pose = local.get_robot_pose()
        if pose is None:
            return None
        gframe = self.node.global_costmap.params.global_frame
        tf_pose = local.lookup(gframe)
        if tf_pose is None:
            return None
        self.pose = pose
        self.dwa.set_plan(compose(tf_pose, self.global_plan))
        return pose

    def compute(self):
        pose = self._local_inputs()
        if pose is None:
            return False, ZERO, "no robot pose in the local costmap's frame"
        local = self.node.local_costmap
        cm = local.snapshot()
        res = self.dwa.compute_velocity(cm, local.layered.footprint, local.circumscribed_cost(),
                                        pose, self.vel)
        self._publish(res, cm, local.params.global_frame)
        if not res.ok:
            rospy.logwarn_throttle(1.0, "move_base: DWA: %s", res.reason)
        return res.ok, tuple(res.twist), res.reason

    def goal_reached(self) -> bool:
        if self._local_inputs() is None or len(self.global_plan) == 0:
            return False
        return self.dwa.goal_reached(self.pose, self.vel)

    def _publish(self, res, cm, frame):
        stamp = rospy.Time.now()
        self.local_pub.publish(path_msg(res.local_plan, frame, stamp))
        if res.context is not None:
            self.global_pub.publish(path_msg(res.context.plan, frame, stamp))
        if self.cfg.publish_traj_pc and res.trajectories is not None:
            self.traj_pub.publish(trajectory_cloud(res.trajectories.poses, res.costs, frame,
                                                   stamp))
        if self.cfg.publish_cost_grid_pc and res.context is not None and \
                self.cost_pub.get_num_connections() > 0:
            xy, columns = self.dwa.cost_cloud(res.context)
            self.cost_pub.publish(cost_grid_cloud(xy, columns, frame, stamp))


def warm_up_numba():
    """Compile (or load from numba's cache) the search kernels before the first goal."""
    search(np.ones((4, 4)), (0, 0), (3, 3))
    geodesic_distance(np.zeros((4, 4), dtype=bool), np.eye(4, dtype=bool))


class MoveBaseNode:
    def __init__(self, cfg: NodeConfig):
        self.cfg = cfg
        warm_up_numba()
        self.tf = Buffer(rospy.Duration(10.0))
        self.tf_listener = TransformListener(self.tf)
        self.global_costmap = Costmap2DROS("global_costmap", self.tf)
        self.local_costmap = Costmap2DROS("local_costmap", self.tf)
        self.planner = GlobalPlanner(cfg.planner)
        self.planner_lock = threading.Lock()
        self.controller = LocalController(self)
        self.core = MoveBaseCore(cfg.move_base, self._plan, self.controller,
                                 self._recoveries(), self._check_goal)
        self.cmd_pub = rospy.Publisher("cmd_vel", Twist, queue_size=1)
        self.plan_pub = rospy.Publisher(f"~{cfg.move_base.planner_name}/plan", Path,
                                        queue_size=1, latch=True)
        self.goal_pub = rospy.Publisher("~current_goal", PoseStamped, queue_size=1)
        self.action_goal_pub = rospy.Publisher("move_base/goal", MoveBaseActionGoal,
                                               queue_size=1)
        self.simple_sub = rospy.Subscriber("move_base_simple/goal", PoseStamped,
                                           self._on_simple_goal, queue_size=1)
        self.services = [rospy.Service("~make_plan", GetPlan, self._srv_make_plan),
                         rospy.Service("~clear_costmaps", Empty, self._srv_clear)]
        self.server = actionlib.SimpleActionServer("move_base", MoveBaseAction,
                                                   execute_cb=self._execute, auto_start=False)
        self.pending = None  # move_base's parameters from dynamic_reconfigure (next cycle)
        self.reconfigure = ReconfigureServer(MOVE_BASE, cfg.move_base, self._on_reconfigure)
        self.server.start()
        keep_status_across_time_jumps(self.server)
        rospy.loginfo("move_base: ready (planner %s, DWA %d x %d x %d samples)",
                      cfg.move_base.base_global_planner, cfg.dwa.vx_samples, cfg.dwa.vy_samples,
                      cfg.dwa.vth_samples)

    def _on_reconfigure(self, mb: MoveBaseParams):
        self.pending = mb

    def _apply_reconfigure(self) -> bool:
        """Use move_base's new parameters (if any) from this cycle on; True if there were."""
        mb, self.pending = self.pending, None
        if mb is None:
            return False
        planner = self.cfg.planner
        if mb.base_global_planner != self.cfg.move_base.base_global_planner:
            try:
                planner = planner_config(mb, rospy.get_param("~", {}))
            except ValueError as err:
                rospy.logwarn("move_base: %s not loaded, bad parameter: %s",
                              mb.base_global_planner, err)
                mb = dataclasses.replace(mb, base_global_planner=self.cfg.move_base
                                         .base_global_planner)
            else:
                with self.planner_lock:
                    self.planner = GlobalPlanner(planner)
                self.plan_pub = rospy.Publisher(f"~{mb.planner_name}/plan", Path, queue_size=1,
                                                latch=True)
        self.cfg = dataclasses.replace(self.cfg, move_base=mb, planner=planner)
        self.core.params = mb
        self.core.recoveries = self._recoveries() if mb.recovery_behavior_enabled else []
        return True

    # --- pieces given to the state machine --------------------------------------------------
    def _recoveries(self):
        mb = self.cfg.move_base
        aggressive = 4.0 * self.local_costmap.layered.circumscribed_radius
        out = [ClearCostmapRecovery("conservative_reset", mb.conservative_reset_dist,
                                    self._clear_outside)]
        rotate = RotateRecovery("rotate_recovery", self.cfg.rotate, self._rotation_collides)
        if mb.clearing_rotation_allowed:
            out.append(rotate)
        out.append(ClearCostmapRecovery("aggressive_reset", aggressive, self._clear_outside))
        if mb.clearing_rotation_allowed:
            out.append(RotateRecovery("rotate_recovery", self.cfg.rotate,
                                      self._rotation_collides))
        return out

    def _clear_outside(self, distance, _pose):
        rospy.logwarn("move_base: clearing obstacles farther than %.2f m (square)", distance / 2)
        for cm in (self.global_costmap, self.local_costmap):
            cm.clear_obstacles_outside(distance)

    def _rotation_collides(self, yaw_global):
        pose = self.local_costmap.get_robot_pose()
        gpose = self.global_costmap.get_robot_pose()
        if pose is None or gpose is None:
            return True
        return self.local_costmap.footprint_collides(pose[0], pose[1],
                                                     pose[2] + (yaw_global - gpose[2]))

    def _plan(self, pose, goal):
        cm = self.global_costmap.snapshot()
        with self.planner_lock:
            return self.planner.make_plan(cm, pose, goal)

    def _check_goal(self, goal) -> str:
        x0, y0, x1, y1 = self.global_costmap.bounds()
        x, y = goal[0], goal[1]
        tol = self.cfg.planner.default_tolerance
        if not (x0 - tol <= x < x1 + tol and y0 - tol <= y < y1 + tol):
            return (f"goal off the map: ({x:.2f}, {y:.2f}) lies outside the global costmap "
                    f"[{x0:.2f}, {x1:.2f}] x [{y0:.2f}, {y1:.2f}] m")
        r_in = self.global_costmap.layered.inscribed_radius
        if tol <= 0.0 and self.global_costmap.static_obstacle_near(x, y, r_in):
            return (f"goal in an obstacle: ({x:.2f}, {y:.2f}) is within the robot's inscribed "
                    f"radius {r_in:.2f} m of an obstacle of the static map")
        return ""

    # --- action -----------------------------------------------------------------------------
    def _goal_pose(self, target: PoseStamped):
        """Goal (x, y, yaw) in the global costmap's frame, or an error text."""
        p, q = target.pose.position, target.pose.orientation
        if not all(np.isfinite([p.x, p.y, p.z])):
            return None, f"goal position ({p.x}, {p.y}) is not finite"
        if not quaternion_is_valid(q):
            return None, (f"goal has an invalid quaternion ({q.x}, {q.y}, {q.z}, {q.w}): NaN, "
                          f"inf or zero")
        frame = self.global_costmap.params.global_frame
        g = pose2d_from_pose(target.pose)
        src = target.header.frame_id.lstrip("/") or frame
        if src != frame:
            try:
                tf = self.tf.lookup_transform(frame, src, rospy.Time(0), rospy.Duration(0.5))
            except tf2_ros.TransformException as err:
                return None, f"cannot transform the goal from {src} to {frame}: {err}"
            g = compose(pose2d_from_transform(tf), g)
        return g, ""

    def _start_goal(self, target: PoseStamped):
        self._apply_reconfigure()
        goal, err = self._goal_pose(target)
        if goal is None:
            return err
        pose = self._wait_pose()
        if pose is None:
            return "no robot pose in the global frame (tf)"
        self.controller.reset()
        refused = self.core.set_goal(goal, rospy.Time.now().to_sec(), pose)
        frame = self.global_costmap.params.global_frame
        self.goal_pub.publish(pose_stamped(goal, frame, rospy.Time.now()))
        if refused is not None:
            return refused.text
        rospy.loginfo("move_base: new goal (%.2f, %.2f, %.2f)", *goal)
        return ""

    def _wait_pose(self, timeout=2.0):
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
        if outcome is Outcome.SUCCEEDED:
            self.server.set_succeeded(text=text)
        elif outcome is Outcome.ABORTED:
            rospy.logwarn("move_base: goal aborted: %s", text)
            self.server.set_aborted(text=text)
        else:
            self.server.set_preempted(text=text)

    def _execute(self, goal_msg):
        err = self._start_goal(goal_msg.target_pose)
        if err:
            return self._finish(Outcome.ABORTED, err)
        # reset=True: a jump back of sim time restarts the rate instead of raising
        rate = rospy.Rate(self.cfg.move_base.controller_frequency, reset=True)
        frame = self.global_costmap.params.global_frame
        while not rospy.is_shutdown():
            if self.server.is_preempt_requested():
                if self.server.is_new_goal_available():
                    err = self._start_goal(self.server.accept_new_goal().target_pose)
                    if err:
                        return self._finish(Outcome.ABORTED, err)
                else:
                    self.core.goal = None
                    return self._finish(None, "goal cancelled: robot stopped")
            if self._apply_reconfigure():
                rate = rospy.Rate(self.cfg.move_base.controller_frequency, reset=True)
            pose = self.global_costmap.get_robot_pose()
            current, stale = self.local_costmap.is_current()
            if pose is None or not current:
                if not current:
                    rospy.logwarn_throttle(1.0, "move_base: sensor data out of date (%s "
                                           "silent): robot stopped until it is back",
                                           ", ".join(stale))
                self.cmd_pub.publish(twist_msg(ZERO))
                rate.sleep()
                continue
            res = self.core.step(rospy.Time.now().to_sec(), pose)
            if res.notice:
                rospy.logwarn("move_base: %s", res.notice)
            if res.new_plan is not None:
                self.plan_pub.publish(path_msg(res.new_plan, frame, rospy.Time.now()))
            feedback = MoveBaseFeedback()
            feedback.base_position = pose_stamped(pose, frame, rospy.Time.now())
            self.server.publish_feedback(feedback)
            if res.outcome is not Outcome.ACTIVE:
                return self._finish(res.outcome, res.text)
            self.cmd_pub.publish(twist_msg(res.twist))
            rate.sleep()
        self.cmd_pub.publish(twist_msg(ZERO))
        self.server.set_aborted(text="move_base shut down")

    def _on_simple_goal(self, msg: PoseStamped):
        action_goal = MoveBaseActionGoal()
        action_goal.header.stamp = rospy.Time.now()
        action_goal.goal.target_pose = msg
        self.action_goal_pub.publish(action_goal)

    # --- services -----------------------------------------------------------------------
    def _srv_make_plan(self, req):
        frame = self.global_costmap.params.global_frame
        goal, err = self._goal_pose(req.goal)
        resp = GetPlanResponse()
        resp.plan.header.frame_id = frame
        if goal is None:
            rospy.logwarn("move_base: make_plan: %s", err)
            return resp
        if req.start.header.frame_id:
            start, err = self._goal_pose(req.start)
        else:
            start = self._wait_pose()
        if start is None:
            rospy.logwarn("move_base: make_plan: no start pose")
            return resp
        with self.planner_lock:
            res = self.planner.make_plan(self.global_costmap.snapshot(), start, goal,
                                         tolerance=max(req.tolerance,
                                                       self.cfg.planner.default_tolerance))
        if not res.ok:
            rospy.logwarn("move_base: make_plan: %s", res.reason)
            return resp
        resp.plan = path_msg(res.poses, frame, rospy.Time.now())
        return resp

    def _srv_clear(self, _req):
        self.global_costmap.reset_layers()
        self.local_costmap.reset_layers()
        return EmptyResponse()


def make_node(_params=None) -> MoveBaseNode:
    """The node from its private namespace; ValueError naming a bad parameter."""
    private = rospy.get_param("~", {})
    try:
        cfg = read_config(private)
        warn_unknown(known_parameters(private), values=private)
    except ValueError as err:
        raise ValueError(f"bad parameter: {err}") from None
    return MoveBaseNode(cfg)


def main(argv=None) -> int:
    return run("move_base", None, make_node)
