"""smach_ros: smach's ROS side (the executive_smach smach_ros API).

Importing it points smach's logging at rospy (``smach.set_loggers(rospy.loginfo, rospy.logwarn,
rospy.logdebug, rospy.logerr)``) and its shutdown check at ``rospy.is_shutdown``, as smach_ros
does. States that talk to ROS: ``SimpleActionState`` (an actionlib goal), ``ServiceState`` (a
service call), ``MonitorState`` (a topic watched with a condition), ``ConditionState`` (a polled
condition). ``ActionServerWrapper`` runs a container as an action server;
``IntrospectionServer`` publishes a machine on the smach_msgs topics read by smach_viewer and by
``rosrun smach_ros smach_graph``.
"""
import rospy
import smach

smach.set_loggers(rospy.loginfo, rospy.logwarn, rospy.logdebug, rospy.logerr)
smach.set_shutdown_check(rospy.is_shutdown)

from smach_ros.action_server_wrapper import ActionServerWrapper  # noqa: E402
from smach_ros.condition_state import ConditionState  # noqa: E402
from smach_ros.introspection import IntrospectionClient, IntrospectionServer  # noqa: E402
from smach_ros.monitor_state import MonitorState  # noqa: E402
from smach_ros.service_state import ServiceState  # noqa: E402
from smach_ros.simple_action_state import SimpleActionState  # noqa: E402
from smach_ros.util import set_preempt_handler  # noqa: E402

__all__ = ['ActionServerWrapper', 'ConditionState', 'IntrospectionClient',
           'IntrospectionServer', 'MonitorState', 'ServiceState', 'SimpleActionState',
           'set_preempt_handler']
