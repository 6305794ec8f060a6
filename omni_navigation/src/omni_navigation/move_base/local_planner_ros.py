"""The local planners' ROS side under move_base (``~<Name>/``, Name = TrajectoryPlannerROS or
DWAPlannerROS): the local planner on the local costmap, with the global plan moved into its
frame.

Subscribes ``odom`` (nav_msgs/Odometry: the robot's velocity); publishes ``local_plan``,
``global_plan`` (nav_msgs/Path), ``cost_cloud`` (sensor_msgs/PointCloud2, with
publish_cost_grid_pc) and, for DWAPlannerROS, ``trajectory_cloud`` (with publish_traj_pc) and
``moving_obstacles`` (visualization_msgs/MarkerArray, with the MovingObstacle critic); serves
the plugin's dynamic_reconfigure definition (BaseLocalPlanner.cfg or DWAPlanner.cfg), a change
used from the next control cycle.
"""
from __future__ import annotations

import numpy as np
import rospy
from nav_msgs.msg import Odometry, Path
from sensor_msgs.msg import PointCloud2
from visualization_msgs.msg import MarkerArray

from omni_common.conversions import path_msg
from omni_common.reconfigure_ros import ReconfigureServer
from omni_common.se2 import compose, inverse

from ..costmap.obstacle_layer import ObstacleLayer
from ..costmap.static_layer import StaticLayer
from ..dwa.conversions import cost_grid_cloud, moving_obstacle_markers, trajectory_cloud
from ..local_planner.critics import MovingObstacleCritic
from ..local_planner.tracking import static_test

ZERO = (0.0, 0.0, 0.0)


class LocalPlannerROS:
    """base_local_planner/TrajectoryPlannerROS (and the base of the other local planners):
    ``plugin`` is its registry entry (its class name, its reconfigure definition)."""

    def __init__(self, plugin, planner, local_costmap, global_frame: str,
                 global_costmap=None):
        name = plugin.class_name
        self.global_costmap = global_costmap  # its static layer tells walls from bodies
        self.name, self.planner = name, planner
        self.costmap, self.global_frame = local_costmap, global_frame
        self.cfg = planner.params
        self.global_plan = np.zeros((0, 3))
        self.vel = np.zeros(3)
        self.pose = None
        self.tf_pose = None  # the global costmap's frame in the local one, this cycle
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
        self.pose, self.tf_pose = pose, tf_pose
        self.planner.set_plan(compose(tf_pose, self.global_plan))
        return pose

    def compute(self):
        pose = self._local_inputs()
        if pose is None:
            return False, ZERO, "no robot pose in the local costmap's frame"
        cm = self.costmap.snapshot()
        tracking = self._moving_critic() is not None  # else no sightings to gather
        res = self.planner.compute_velocity(cm, self.costmap.layered.footprint,
                                            self.costmap.circumscribed_cost(), pose, self.vel,
                                            self._observations() if tracking else (),
                                            rospy.get_time(),
                                            self._static_test() if tracking else None)
        self._publish(res, self.costmap.params.global_frame)
        if not res.ok:
            rospy.logwarn_throttle(1.0, "move_base: %s: %s", self.name, res.reason)
        return res.ok, tuple(res.twist), res.reason

    def _moving_critic(self):
        """The planner's MovingObstacle critic, or None (the critics change on reconfigure)."""
        return next((c for c in getattr(self.planner, "critics", ())
                     if isinstance(c, MovingObstacleCritic)), None)

    def _observations(self) -> list:
        """[(stamp, points)] of the local costmap's obstacle layers' marking observations."""
        with self.costmap.lock:
            return [m for layer in self.costmap.layered.layers
                    if isinstance(layer, ObstacleLayer) for m in layer.sightings()]

    def _static_test(self):
        """The test of points (local frame) on the global costmap's static map, or None."""
        layers = self.global_costmap.layered.layers if self.global_costmap is not None else ()
        layer = next((lr for lr in layers if isinstance(lr, StaticLayer) and lr.enabled and
                      lr.map is not None), None)
        if layer is None:
            return None
        to_global = layer.map_to_global if layer.layered.rolling_window else (0.0, 0.0, 0.0)
        local_in_map = compose(inverse(to_global), inverse(self.tf_pose))
        return static_test(layer.map, local_in_map)

    def goal_reached(self) -> bool:
        if self._local_inputs() is None or len(self.global_plan) == 0:
            return False
        return self.planner.goal_reached(self.pose, self.vel)

    def _publish(self, res, frame):
        stamp = rospy.Time.now()
        # the paths are built only for a subscriber (rviz): a plan of a few hundred poses is
        # a millisecond of the control cycle
        if self.local_pub.get_num_connections() > 0:
            self.local_pub.publish(path_msg(res.local_plan, frame, stamp))
        if res.context is not None and self.global_pub.get_num_connections() > 0:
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
        self.moving_pub = rospy.Publisher(ns + "moving_obstacles", MarkerArray, queue_size=1)
        return rospy.Publisher(ns + "trajectory_cloud", PointCloud2, queue_size=1)

    def _publish(self, res, frame):
        super()._publish(res, frame)
        critic = self._moving_critic()
        if critic is not None and self.moving_pub.get_num_connections() > 0:
            self.moving_pub.publish(moving_obstacle_markers(critic.bodies, frame,
                                                            rospy.Time.now()))
