"""The waypoint mission of the report (chapter 5.3.5) as a smach machine: IDLE <-> WAYPOINT_LOOP.

The report's ``navigation_sm.py`` drove the robot through eight waypoints with SMACH: IDLE waits
for "waypoint" on /state_control, WAYPOINT_LOOP sends the waypoints one after the other to
move_base and goes back to IDLE (goal cancelled, index kept) on "idle". This module keeps that
behaviour and adds what the report listed as future work: an ABORTED / REJECTED / LOST goal is
retried up to ``max_retries`` times and then skipped with its reason logged, and ``loop=False``
stops in IDLE after the last waypoint instead of patrolling for ever.

The machine (``build_navigation_sm``, on the ``smach`` package; userdata ``progress``)::

    SM_ROOT                                     outcomes: preempted
    |- IDLE (StateMachine)                      to_waypoint_loop -> WAYPOINT_LOOP, preempted
    |  '- WAIT_FOR_COMMAND (monitor)            invalid ("waypoint") -> to_waypoint_loop
    '- WAYPOINT_LOOP (Concurrence)              to_idle -> IDLE, preempted
       |- PATROL (StateMachine)                 finished | stopped | paused
       |  |- MOVE_BASE (action state)           succeeded -> REACHED, aborted -> FAILED,
       |  |                                     preempted -> PAUSED
       |  |- REACHED                            next -> MOVE_BASE, finished
       |  |- FAILED                             retry | next -> MOVE_BASE, finished, stopped
       |  '- PAUSED                             paused
       '- STATE_CONTROL (monitor)               invalid ("idle")

Whichever child of WAYPOINT_LOOP ends first preempts the other: "idle" preempts PATROL (the goal
is cancelled, PAUSED keeps the index); the end of the patrol (loop false), a goal cancelled by
another client or an unavailable server stop the monitor. The ROS states (MOVE_BASE: a
smach_ros SimpleActionState on move_base; the monitors: MonitorStates on /state_control) come
from factories, so the machine is built and tested here without ROS; ``navigation_sm_node``
gives the real ones.

Pieces: ``omni_common.waypoints`` (``Waypoint`` / ``load_waypoints``: the YAML files of
``worlds/``); in ``mission``, ``commands`` (``parse_command`` and ``CommandFilter``: the
/state_control words, each command acted on once), ``patrol`` (``Patrol``: which waypoint,
attempts, retries and skips; publishes ``Progress``), ``goal_status`` (actionlib's GoalStatus
values); here ``build_navigation_sm``.
"""
from __future__ import annotations

from collections.abc import Callable

import smach

from omni_common.waypoints import load_waypoints

from .mission.commands import Mode
from .mission.goal_status import IN_PROGRESS, GoalStatusCode, status_name
from .mission.patrol import Patrol

# the names other modules read from here (set_goal_action_node, the patrol test, the benches)
__all__ = ["IN_PROGRESS", "GoalStatusCode", "build_navigation_sm", "load_waypoints",
           "status_name"]

GoalStateFactory = Callable[[], smach.State]   # outcomes succeeded, aborted, preempted
MonitorFactory = Callable[[Mode], smach.State]  # outcomes valid, invalid (on that command),
#                                                  preempted


def _step(patrol: Patrol, decide: Callable[[], str]) -> Callable:
    """A CBState callback: the patrol's decision, with the progress copied into userdata."""
    def cb(ud):
        outcome = decide()
        ud.progress = patrol.progress().as_dict()
        return outcome
    return cb


def _idle(patrol: Patrol, make_monitor: MonitorFactory) -> smach.StateMachine:
    idle = smach.StateMachine(outcomes=['to_waypoint_loop', 'preempted'],
                              input_keys=['progress'])
    idle.register_start_cb(lambda ud, initial: smach.loginfo(
        "IDLE: waiting for 'waypoint' on /state_control (next waypoint "
        f'{patrol.progress().index})'))
    with idle:
        smach.StateMachine.add('WAIT_FOR_COMMAND', make_monitor(Mode.WAYPOINT),
                               transitions={'invalid': 'to_waypoint_loop',
                                            'valid': 'WAIT_FOR_COMMAND',
                                            'preempted': 'preempted'})
    return idle


def _patrol(patrol: Patrol, make_goal_state: GoalStateFactory) -> smach.StateMachine:
    sm = smach.StateMachine(outcomes=['finished', 'stopped', 'paused'], input_keys=['progress'],
                            output_keys=['progress'])
    sm.register_start_cb(lambda ud, initial: patrol.begin())
    with sm:
        smach.StateMachine.add('MOVE_BASE', make_goal_state(),
                               transitions={'succeeded': 'REACHED', 'aborted': 'FAILED',
                                            'preempted': 'PAUSED'})
        smach.StateMachine.add('REACHED', smach.CBState(
            _step(patrol, patrol.after_success), outcomes=['next', 'finished'],
            output_keys=['progress']), transitions={'next': 'MOVE_BASE'})
        smach.StateMachine.add('FAILED', smach.CBState(
            _step(patrol, patrol.after_failure), outcomes=['retry', 'next', 'finished', 'stopped'],
            output_keys=['progress']), transitions={'retry': 'MOVE_BASE', 'next': 'MOVE_BASE'})
        smach.StateMachine.add('PAUSED', smach.CBState(
            _step(patrol, patrol.pause), outcomes=['paused'], output_keys=['progress']))
    return sm


def _waypoint_loop(patrol: Patrol, make_goal_state: GoalStateFactory,
                   make_monitor: MonitorFactory) -> smach.Concurrence:
    loop = smach.Concurrence(outcomes=['to_idle', 'preempted'], default_outcome='to_idle',
                             input_keys=['progress'], output_keys=['progress'],
                             outcome_map={'preempted': {'PATROL': 'paused',
                                                        'STATE_CONTROL': 'preempted'}},
                             child_termination_cb=lambda outcomes: True)
    with loop:
        smach.Concurrence.add('PATROL', _patrol(patrol, make_goal_state))
        smach.Concurrence.add('STATE_CONTROL', make_monitor(Mode.IDLE))
    return loop


def build_navigation_sm(patrol: Patrol, make_goal_state: GoalStateFactory,
                        make_monitor: MonitorFactory,
                        autostart: bool = False) -> smach.StateMachine:
    """SM_ROOT (see the module docstring); starts in IDLE, or WAYPOINT_LOOP if autostart.

    Its only outcome, 'preempted', comes from a preempt (the node's shutdown). A preempt that
    reaches WAYPOINT_LOOP ends it 'preempted' once its children have serviced it (the
    Concurrence's rule, see smach.concurrence), and SM_ROOT ends with it; the node also stops on
    the shutdown check, between states and in the monitors."""
    root = smach.StateMachine(outcomes=['preempted'])
    root.userdata.progress = patrol.progress().as_dict()
    with root:
        smach.StateMachine.add('IDLE', _idle(patrol, make_monitor),
                               transitions={'to_waypoint_loop': 'WAYPOINT_LOOP'})
        smach.StateMachine.add('WAYPOINT_LOOP', _waypoint_loop(patrol, make_goal_state,
                                                               make_monitor),
                               transitions={'to_idle': 'IDLE'})
    if autostart:
        root.set_initial_state(['WAYPOINT_LOOP'])
    return root
