"""Messages of omni_kinematics' nodes <-> plain numbers."""
from __future__ import annotations

import numpy as np


def twist_from_msg(msg) -> np.ndarray:
    """geometry_msgs/Twist -> array (vx [m/s], vy [m/s], wz [rad/s]) of the planar part."""
    return np.array([msg.linear.x, msg.linear.y, msg.angular.z], dtype=float)


def twist_to_msg(twist, msg_cls):
    """(vx, vy, wz) -> a new ``msg_cls`` (geometry_msgs/Twist)."""
    msg = msg_cls()
    msg.linear.x, msg.linear.y, msg.angular.z = (float(v) for v in twist)
    return msg
