"""smach: task-level state machines (the executive_smach API), with no ROS inside.

A ROS-free library, as smach is: logging (``set_loggers``) and the shutdown check
(``set_shutdown_check``) are injected by a middleware adapter (``smach_ros`` injects rospy's).

    import smach

    class Foo(smach.State):
        def __init__(self):
            smach.State.__init__(self, outcomes=['outcome1', 'outcome2'])

        def execute(self, ud):
            return 'outcome1'

    sm = smach.StateMachine(outcomes=['done'])
    with sm:
        smach.StateMachine.add('FOO', Foo(), transitions={'outcome1': 'BAR', 'outcome2': 'done'})
        smach.StateMachine.add('BAR', Bar(), transitions={'outcome2': 'FOO'})
    outcome = sm.execute()
"""
from smach.concurrence import Concurrence
from smach.container import Container
from smach.exceptions import (
    InvalidConstructionError,
    InvalidStateError,
    InvalidTransitionError,
    InvalidUserCodeError,
    SmachError,
)
from smach.iterator import Iterator
from smach.log import logdebug, logerr, loginfo, logwarn, set_loggers
from smach.sequence import Sequence
from smach.state import CBState, State
from smach.state_machine import StateMachine
from smach.user_data import Const, Remapper, UserData, get_const
from smach.util import (
    CBInterface,
    cb_interface,
    has_smach_interface,
    is_shutdown,
    set_shutdown_check,
)

__all__ = [
    'CBInterface', 'CBState', 'Concurrence', 'Const', 'Container', 'InvalidConstructionError',
    'InvalidStateError', 'InvalidTransitionError', 'InvalidUserCodeError', 'Iterator',
    'Remapper', 'Sequence', 'SmachError', 'State', 'StateMachine', 'UserData', 'cb_interface',
    'get_const', 'has_smach_interface', 'is_shutdown', 'logdebug', 'logerr', 'loginfo',
    'logwarn', 'set_loggers', 'set_shutdown_check',
]
