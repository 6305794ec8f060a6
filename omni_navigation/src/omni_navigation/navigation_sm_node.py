"""navigation_sm: the waypoint state machine of the report (IDLE <-> WAYPOINT_LOOP) as a node,
on smach and smach_ros (the machine: ``omni_navigation.navigation_sm``).

/state_control is read by smach_ros MonitorStates while IDLE or WAYPOINT_LOOP runs: "waypoint"
starts or resumes the patrol at the current waypoint; "idle" cancels the goal and waits (index
kept). Case and blanks are ignored; any other word is rejected with a warning naming the
accepted words; a latched publisher's repeat of the last command it sent is not a new command.
~current_waypoint (JSON, latched) goes out on every patrol event and state change, e.g.
``{"state": "WAYPOINT_LOOP", "index": 2, "waypoint": {"x": .., "y": .., "yaw_deg": .., "name":
..}, "attempt": 1, "reached": 2, "skipped": 0, "lap": 0, "total": 8, "goal_active": true,
"event": "sent", "reason": "", "reached_by_index": [...], "skipped_by_index": [...], "stamp":
<ROS time s>}``; events: start, sent, reached, retry, skipped, paused, finished,
preempted_externally, server_unavailable, transition. The machine's smach_ros
IntrospectionServer (root path ``/SM_ROOT``; userdata ``progress``) serves smach_viewer and
``rosrun smach_ros smach_graph /navigation_sm --out sm.png``.
ROS API: docs/smach.md#ros-api-navigation_sm, generated from ``API`` below.
A bad parameter or waypoint file is logged with rospy.logfatal and the node exits with code 1.
"""
from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import rospy
import smach_ros
from move_base_msgs.msg import MoveBaseAction, MoveBaseGoal
from std_msgs.msg import String

from omni_common.api import NodeApi, ParamSet, Topic
from omni_common.conversions import pose_stamped
from omni_common.node import run
from omni_common.params import Params, param
from omni_common.waypoints import load_waypoints
from omni_navigation.mission.commands import CommandFilter, Mode
from omni_navigation.mission.patrol import LoopParams, Patrol, Progress
from omni_navigation.navigation_sm import build_navigation_sm

DEFAULT_WAYPOINTS = str(Path(__file__).resolve().parents[3] / 'worlds' / 'maze.waypoints.yaml')


@dataclass(frozen=True)
class NavigationSmParams(Params):
    """Parameters of navigation_sm (read from ``~<name>``)."""

    waypoints: str = param(DEFAULT_WAYPOINTS, nonempty=True,
                           doc='YAML file of the waypoints (map frame)')
    loop: bool = param(True,
                       doc='patrol for ever (true) or stop in IDLE after the last waypoint (false)')
    # extra attempts of a failed waypoint before it is skipped
    max_retries: int = param(2, ge=0, le=100,
            doc='extra attempts of an ABORTED / REJECTED / LOST waypoint before it is skipped')
    autostart: bool = param(False, doc='start in WAYPOINT_LOOP without waiting for "waypoint"')
    action_name: str = param('move_base', nonempty=True,
                             doc='the move_base action server the goals go to')
    # wait for the action server before each goal
    server_timeout: float = param(10.0, ge=0.1, le=3600.0, unit='s',
            doc='wait this long for the action server before each goal, else go to IDLE')


_SMACH = 'smach_ros (MonitorState, IntrospectionServer at the node name)'
API = NodeApi(
    name='navigation_sm', page='docs/smach.md',
    summary="The report's waypoint state machine (IDLE <-> WAYPOINT_LOOP) on smach and smach_ros.",
    params=(ParamSet(NavigationSmParams),),
    subscribes=(
        Topic('state_control', 'std_msgs/String', '"waypoint" starts or resumes, "idle" '
              'cancels and waits', computed='a MonitorState of smach_ros'),
        Topic('~smach/container_init', 'smach_msgs/SmachContainerInitialStatusCmd',
              "the introspection client's initial state", computed=_SMACH)),
    publishes=(
        Topic('~current_waypoint', 'std_msgs/String', 'JSON progress (latched), on every event'),
        Topic('~smach/container_structure', 'smach_msgs/SmachContainerStructure',
              "the machine's structure", computed=_SMACH),
        Topic('~smach/container_status', 'smach_msgs/SmachContainerStatus',
              'active states and userdata (heartbeat 2 s)', computed=_SMACH)),
    action_clients=(Topic('~action_name', 'move_base_msgs/MoveBaseAction',
                          'one goal per waypoint, map frame',
                          computed='~action_name, a SimpleActionState of smach_ros'),))


class NavigationSmNode:
    """Wires the machine to /state_control, move_base, ~current_waypoint and introspection."""

    def __init__(self, params: NavigationSmParams, waypoints):
        self._params = params
        self._waypoints = waypoints
        self._progress_pub = rospy.Publisher('~current_waypoint', String, queue_size=50,
                                             latch=True)
        self._commands = CommandFilter()
        self._action_state = None
        self.patrol = Patrol(waypoints, LoopParams(params.loop, params.max_retries),
                             on_progress=self.publish_progress,
                             unavailable_reason=f"action server '{params.action_name}' not "
                                                f'available after {params.server_timeout:g} s')
        self.sm = build_navigation_sm(self.patrol, self._make_goal_state, self._make_monitor,
                                      autostart=params.autostart)
        self.sm.register_start_cb(self._on_root_change)
        self.sm.register_transition_cb(self._on_root_change)
        self._introspection = smach_ros.IntrospectionServer(rospy.get_name(), self.sm,
                                                            '/SM_ROOT')
        smach_ros.set_preempt_handler(self.sm)
        rospy.loginfo(f'navigation_sm: {len(waypoints)} waypoints from {params.waypoints}, '
                      f'loop {params.loop}, max_retries {params.max_retries}')

    # -- the ROS states of the machine
    def _make_goal_state(self) -> smach_ros.SimpleActionState:
        self._action_state = smach_ros.SimpleActionState(
            self._params.action_name, MoveBaseAction, goal_cb=self._goal_cb,
            result_cb=self._result_cb, server_wait_timeout=self._params.server_timeout)
        return self._action_state

    def _goal_cb(self, ud, goal) -> MoveBaseGoal:
        wp = self.patrol.goal_sent()
        pose = (wp.x, wp.y, wp.yaw)
        return MoveBaseGoal(target_pose=pose_stamped(pose, 'map', rospy.Time.now()))

    def _result_cb(self, ud, status, result) -> None:
        self.patrol.goal_done(status, self._action_state.get_goal_status_text())

    def _make_monitor(self, stop_on: Mode) -> smach_ros.MonitorState:
        """A MonitorState on /state_control that ends 'invalid' when ``stop_on`` arrives."""
        def still_waiting(ud, msg) -> bool:
            return self.command(msg) is not stop_on
        return smach_ros.MonitorState('state_control', String, still_waiting)

    def command(self, msg: String) -> Mode | None:
        """The command of a /state_control message (None: a repeat, or an unknown word)."""
        header = getattr(msg, '_connection_header', None) or {}
        try:
            mode = self._commands.command(msg.data, header.get('callerid', ''), header,
                                          header.get('latching') == '1')
        except ValueError as exc:
            rospy.logwarn(f'navigation_sm: {exc}')
            return None
        if mode is not None:
            rospy.loginfo(f"navigation_sm: /state_control '{mode.value}' received in "
                          f'{self.active_state()}')
        return mode

    # -- publishing
    def active_state(self) -> str | None:
        active = [s for s in self.sm.get_active_states() if s != 'None']
        return active[0] if active else None

    def publish_progress(self, progress: Progress, event: str | None = None) -> None:
        data = progress.as_dict()
        if event is not None:
            data['event'] = event
        data['state'] = self.active_state()
        data['waypoint'] = self._waypoints[progress.index].as_dict()
        data['stamp'] = rospy.get_time()
        self._progress_pub.publish(String(data=json.dumps(data)))

    def _on_root_change(self, ud, states) -> None:
        self.publish_progress(self.patrol.progress(), event='transition')

    def run(self) -> str | None:
        self._introspection.start()
        try:
            outcome = self.sm.execute()
        finally:
            self._introspection.stop()
        rospy.loginfo(f'navigation_sm: state machine ended with {outcome!r}')
        return outcome


def make_node(params: NavigationSmParams) -> NavigationSmNode:
    """The node on its waypoint file (WaypointFileError, a ValueError, if unreadable)."""
    return NavigationSmNode(params, load_waypoints(params.waypoints))


def main() -> int:
    return run('navigation_sm', NavigationSmParams, make_node)
