"""tour: drive the robot along the waypoints of a tour file by closed loop on ground truth.

Stands in for a person at the keyboard while mapping; the SLAM never sees the ground truth.
ROS API: docs/slam.md#ros-api-tour, generated from ``API`` below.
"""
from __future__ import annotations

import sys
from dataclasses import dataclass, field

from omni_common.api import NodeApi, ParamSet, Topic
from omni_common.node import read_params, run
from omni_common.params import Params, names_of, param
from omni_common.waypoints import load_waypoints
from omni_slam.tour import TourController, TourParams


@dataclass(frozen=True)
class TourNodeParams(Params):
    """The node's own ``~<name>`` parameters (the controller's are :class:`TourParams`)."""

    tour: str = field(metadata={"doc": "path of the tour YAML"})
    rate: float = param(20.0, gt=0.0, unit="Hz", doc='rate of the control loop')
    start_delay: float = param(1.0, ge=0.0, unit="s", doc='sim time before moving')
    wait_for_map: bool = param(False, doc='start only once a map message arrived (the SLAM runs)')

    def rules(self):
        yield bool(self.tour), "tour", "the path of a tour file"


API = NodeApi(
    name="tour", page="docs/slam.md",
    summary="Drives the robot along the waypoints of a tour file by closed loop on ground truth "
            "(a stand-in for a person at the keyboard while mapping).",
    params=(ParamSet(TourNodeParams, doc="the node's own, then the controller's (TourParams)"),
            ParamSet(TourParams)),
    subscribes=(Topic("ground_truth/odom", "nav_msgs/Odometry", "the pose, in the world frame"),
                Topic("map", "nav_msgs/OccupancyGrid", "only with ~wait_for_map")),
    publishes=(Topic("cmd_vel", "geometry_msgs/Twist", "the velocity command"),
               Topic("~done", "std_msgs/Bool", "latched: true at the end")))


class TourNode:
    def __init__(self, controller: TourController, rate: float, start_delay: float,
                 wait_for_map: bool = False):
        import rospy
        from geometry_msgs.msg import Twist
        from nav_msgs.msg import Odometry
        from std_msgs.msg import Bool
        self.controller = controller
        self.pose = None
        self.last_time = None
        self.start = None
        self.start_delay = start_delay
        self.cmd_pub = rospy.Publisher("cmd_vel", Twist, queue_size=1)
        self.done_pub = rospy.Publisher("~done", Bool, queue_size=1, latch=True)
        self.done_pub.publish(False)
        self.reported = False
        self.map_seen = not wait_for_map
        if wait_for_map:
            from omni_common.conversions import OccupancyGridArray
            self.map_sub = rospy.Subscriber("map", OccupancyGridArray, self.map_callback,
                                            queue_size=1)
        rospy.Subscriber("ground_truth/odom", Odometry, self.odom_callback, queue_size=1)
        self.timer = rospy.Timer(rospy.Duration(1.0 / rate), self.step, reset=True)

    def map_callback(self, _msg) -> None:
        self.map_seen = True

    def odom_callback(self, msg) -> None:
        from omni_common.conversions import pose2d_from_pose
        self.pose = pose2d_from_pose(msg.pose.pose)

    def step(self, event) -> None:
        import rospy
        from geometry_msgs.msg import Twist
        now = rospy.get_time()
        if self.pose is None or not self.map_seen:
            return
        if self.start is None:
            self.start = now
        if now - self.start < self.start_delay:
            return
        dt = 0.0 if self.last_time is None else now - self.last_time
        self.last_time = now
        vx, vy, wz = self.controller.command(self.pose, dt)
        cmd = Twist()
        cmd.linear.x, cmd.linear.y, cmd.angular.z = vx, vy, wz
        self.cmd_pub.publish(cmd)
        if self.controller.done and not self.reported:
            self.reported = True
            self.done_pub.publish(True)
            rospy.loginfo("tour: done, all %d waypoints passed", len(self.controller.waypoints))


def make_node(node: TourNodeParams) -> TourNode:
    """The controller (its own ``~`` parameters) on the tour file; ValueError if unreadable."""
    params = read_params(TourParams, known=False)  # run() checked the namespace
    waypoints = load_waypoints(node.tour, frame_id='world', yaw_required=False)
    return TourNode(TourController(waypoints, params), node.rate, node.start_delay,
                    node.wait_for_map)


def main() -> int:
    return run("tour", TourNodeParams, make_node, known=names_of(TourParams))


if __name__ == "__main__":
    sys.exit(main())
