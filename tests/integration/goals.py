"""The move_base goal the integration tests send: a pose in the plane as a MoveBaseGoal."""
import math

import rospy
from move_base_msgs.msg import MoveBaseGoal

from omni_common.se2 import quaternion_from_yaw


def goal_msg(x, y, yaw_deg, frame='map', scale=1.0):
    """A goal at (x, y) [m] facing ``yaw_deg`` [deg] in ``frame``, stamped now; ``scale``
    multiplies the quaternion (the fault tests send a zero or a non-normalised one)."""
    g = MoveBaseGoal()
    g.target_pose.header.frame_id = frame
    g.target_pose.header.stamp = rospy.Time.now()
    g.target_pose.pose.position.x, g.target_pose.pose.position.y = x, y
    q = quaternion_from_yaw(math.radians(yaw_deg))
    o = g.target_pose.pose.orientation
    o.x, o.y, o.z, o.w = (scale * v for v in q)
    return g
