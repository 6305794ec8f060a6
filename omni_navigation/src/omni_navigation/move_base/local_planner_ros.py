"""The local planners' ROS side under move_base (``~<Name>/``, Name = TrajectoryPlannerROS or
DWAPlannerROS): the local planner on the local costmap, with the global plan moved into its
frame.

Subscribes ``odom`` (nav_msgs/Odometry: the robot's velocity); publishes ``local_plan``,
``global_plan`` (nav_msgs/Path), ``cost_cloud`` (sensor_msgs/PointCloud2, with
publish_cost_grid_pc) and, for DWAPlannerROS, ``trajectory_cloud`` (with publish_traj_pc); serves
the plugin's dynamic_reconfigure definition (BaseLocalPlanner.cfg or DWAPlanner.cfg), a change
used from the next control cycle.
"""
from __future__ import annotations

import numpy as np
import rospy
from nav_msgs.msg import Odometry, Path
from sensor_msgs.msg import PointCloud2

from omni_common.conversions import path_msg
from omni_common.reconfigure_ros import ReconfigureServer
from omni_common.se2 import compose

from ..dwa.conversions import cost_grid_cloud, trajectory_cloud

ZERO = (0.0, 0.0, 0.0)


class LocalPlannerROS:
    """base_local_planner/TrajectoryPlannerROS (and the base of the other local planners):
    ``plugin`` is its registry entry (its class name, its reconfigure definition)."""

    def __init__(self, plugin, planner, local_costmap, global_frame: str):
        name = plugin.class_name
        self.name, self.planner = name, planner
        self.costmap, self.global_frame = local_costmap, global_frame
        self.cfg = planner.params
        self.global_plan = np.zeros((0, 3))
        self.vel = np.zeros(3)
        self.pose = None
        self.odom_sub = rospy.Subscriber("odom", Odometry, self._on_odom, queue_size=1)
        ns = f"~{name}/"
        self.local_pub = rospy.Publisher(ns + "local_plan", Path, queue_size=1)
        self.global_pub = rospy.Publisher(ns + "global_plan", Path, queue_size=1)
        self.cost_pub = rospy.Publisher(ns + "cost_cloud", PointCloud2, queue_size=1)
        self.traj_pub = self._trajectory_publisher(ns)
        self.pending = None  # parameters from dynamic_reconfigure, used from the next cycle
        self.reconfigure = ReconfigureServer(plugin.reconfigure, self.cfg, self._on_reconfigure,
                                             f"~{name}")

    def _trajectory_publisher(self, ns: str):
        return None

    def _on_reconfigure(self, cfg):
        self.pending = cfg

    def _apply_pending(self):
        cfg, self.pending = self.pending, None
        if cfg is not None:
            self.cfg = cfg
            self.planner.reconfigure(cfg)

    def close(self):
        """Replaced by another local planner (move_base's reconfigure)."""
        self.odom_sub.unregister()

    def _on_odom(self, msg: Odometry):
        t = msg.twist.twist
        v = np.array([t.linear.x, t.linear.y, t.angular.z])
        if np.all(np.isfinite(v)):
            self.vel = v

    def reset(self):
        self.planner.reset()

    def set_plan(self, plan_global: np.ndarray):
        self.global_plan = plan_global

    def _local_inputs(self):
        self._apply_pending()
        pose = self.costmap.get_robot_pose()
        if pose is None:
            return None
        tf_pose = self.costmap.lookup(self.global_frame)
        if tf_pose is None:
            return None
        self.pose = pose
        self.planner.set_plan(compose(tf_pose, self.global_plan))
        return pose

    def compute(self):
        pose = self._local_inputs()
        if pose is None:
            return False, ZERO, "no robot pose in the local costmap's frame"
        cm = self.costmap.snapshot()
        res = self.planner.compute_velocity(cm, self.costmap.layered.footprint,
                                            self.costmap.circumscribed_cost(), pose, self.vel)
        self._publish(res, self.costmap.params.global_frame)
        if not res.ok:
            rospy.logwarn_throttle(1.0, "move_base: %s: %s", self.name, res.reason)
        return res.ok, tuple(res.twist), res.reason

    def goal_reached(self) -> bool:
        if self._local_inputs() is None or len(self.global_plan) == 0:
            return False
        return self.planner.goal_reached(self.pose, self.vel)

    def _publish(self, res, frame):
        stamp = rospy.Time.now()
        self.local_pub.publish(path_msg(res.local_plan, frame, stamp))
        if res.context is not None:
            self.global_pub.publish(path_msg(res.context.plan, frame, stamp))
        if self.traj_pub is not None and self.cfg.publish_traj_pc and \
                res.trajectories is not None:
            self.traj_pub.publish(trajectory_cloud(res.trajectories.poses, res.costs, frame,
                                                   stamp))
        if self.cfg.publish_cost_grid_pc and res.context is not None and \
                self.cost_pub.get_num_connections() > 0:
            xy, columns = self.planner.cost_cloud(res.context)
            self.cost_pub.publish(cost_grid_cloud(xy, columns, frame, stamp))


class DWAPlannerROS(LocalPlannerROS):
    """dwa_local_planner/DWAPlannerROS: also the ``trajectory_cloud`` of the roll-outs."""

    def _trajectory_publisher(self, ns: str):
        return rospy.Publisher(ns + "trajectory_cloud", PointCloud2, queue_size=1)
