"""navigation_sm: the waypoint state machine of the report (IDLE <-> WAYPOINT_LOOP) as a node.

ROS API
- Subscribed: ``/state_control`` (std_msgs/String): "waypoint" starts or resumes the patrol at
  the current waypoint; "idle" cancels the goal and waits (index kept). Case and blanks are
  ignored; any other word is rejected with a warning naming the accepted words.
- Published (latched, std_msgs/String holding JSON):
  - ``~current_waypoint``: on every loop event, e.g. ``{"state": "WAYPOINT_LOOP", "index": 2,
    "waypoint": {"x": .., "y": .., "yaw_deg": .., "name": ..}, "attempt": 1, "reached": 2,
    "skipped": 0, "lap": 0, "total": 8, "goal_active": true, "event": "sent", "reason": "",
    "reached_by_index": [...], "skipped_by_index": [...], "stamp": <ROS time s>}``; events:
    start, sent, reached, retry, skipped, paused, finished, preempted_externally,
    server_unavailable, transition.
  - ``~smach/container_status``: introspection, one message per start / transition /
    termination of the machine: ``{"kind", "path" ("SM_ROOT"), "active_state",
    "previous_state", "outcome", "target", "container_outcome", "userdata_keys", "states",
    "outcomes", "stamp"}``. Watch with ``rostopic echo /navigation_sm/smach/container_status``.
- Action client: ``~action_name`` (move_base_msgs/MoveBaseAction), goals in the map frame.
- Parameters (NavigationSmParams): ``~waypoints`` (str, default the repo's
  worlds/maze.waypoints.yaml), ``~loop`` (bool, true: patrol for ever as the report; false: stop
  in IDLE after the last waypoint), ``~max_retries`` (int, 2: an ABORTED / REJECTED / LOST goal is
  sent again this many times, then skipped with its reason logged), ``~autostart`` (bool, false:
  start in IDLE as the report), ``~action_name`` (str, move_base), ``~server_timeout`` (float,
  10 s: wait for the action server when sending; if absent the machine goes to IDLE),
  ``~idle_period`` / ``~loop_period`` (float, 0.1 s polling periods).
A bad parameter or waypoint file is logged with rospy.logfatal and the node exits with code 1.
"""
from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import rospy
from std_msgs.msg import String

from omni_common.node import run
from omni_common.params import Params, param
from omni_navigation.goal_action import GoalAction
from omni_navigation.navigation_sm import (
    LoopParams,
    Mode,
    ModeSwitch,
    Progress,
    Timing,
    WaypointLoop,
    build_navigation_sm,
    load_waypoints,
    parse_command,
)
from omni_navigation.state_machine import Loggers, StatusEvent

DEFAULT_WAYPOINTS = str(Path(__file__).resolve().parents[3] / 'worlds' / 'maze.waypoints.yaml')


@dataclass(frozen=True)
class NavigationSmParams(Params):
    """Parameters of navigation_sm (read from ``~<name>``)."""

    waypoints: str = param(DEFAULT_WAYPOINTS, nonempty=True)  # YAML file of waypoints (map)
    loop: bool = True  # patrol for ever (true) or stop in IDLE after the last (false)
    # extra attempts of a failed waypoint before it is skipped
    max_retries: int = param(2, ge=0, le=100)
    autostart: bool = False  # start in WAYPOINT_LOOP without waiting for "waypoint"
    action_name: str = param('move_base', nonempty=True)
    # wait for the action server when sending a goal
    server_timeout: float = param(10.0, ge=0.1, le=3600.0, unit='s')
    idle_period: float = param(0.1, ge=0.01, le=10.0, unit='s')  # IDLE polling period
    loop_period: float = param(0.1, ge=0.01, le=10.0, unit='s')  # WAYPOINT_LOOP polling period


def _sleep(seconds: float) -> None:
    """rospy.sleep that returns (instead of raising) on shutdown or a clock reset."""
    try:
        rospy.sleep(seconds)
    except (rospy.ROSInterruptException, rospy.ROSTimeMovedBackwardsException):
        pass


class NavigationSmNode:
    """Wires the state machine to /state_control, GoalAction and the two JSON topics."""

    def __init__(self, params: NavigationSmParams, waypoints):
        self._loggers = Loggers(rospy.logdebug, rospy.loginfo, rospy.logwarn, rospy.logerr)
        self._progress_pub = rospy.Publisher('~current_waypoint', String, queue_size=50,
                                             latch=True)
        self._status_pub = rospy.Publisher('~smach/container_status', String, queue_size=50,
                                           latch=True)
        self._waypoints = waypoints
        self._mode = ModeSwitch(Mode.WAYPOINT if params.autostart else Mode.IDLE)
        goals = GoalAction(params.action_name, 'map', server_timeout=params.server_timeout)
        self._loop = WaypointLoop(waypoints, goals, LoopParams(params.loop, params.max_retries),
                                  self._loggers, on_progress=self.publish_progress)
        timing = Timing(_sleep, params.idle_period, params.loop_period)
        self.sm = build_navigation_sm(self._loop, self._mode, timing, self._loggers,
                                      shutdown_check=rospy.is_shutdown)
        self.sm.register_transition_cb(self.publish_status)
        rospy.Subscriber('/state_control', String, self.on_state_control, queue_size=10)
        rospy.on_shutdown(self.sm.request_preempt)
        rospy.loginfo(f'navigation_sm: {len(waypoints)} waypoints from {params.waypoints}, '
                      f'loop {params.loop}, max_retries {params.max_retries}')

    def on_state_control(self, msg: String) -> None:
        try:
            mode = parse_command(msg.data)
        except ValueError as exc:
            rospy.logwarn(f'navigation_sm: {exc}')
            return
        if self._mode.request(mode):
            rospy.loginfo(f"navigation_sm: /state_control '{mode.value}' accepted")
        else:
            rospy.loginfo(f"navigation_sm: already in mode '{mode.value}'")

    def publish_progress(self, progress: Progress, event: str | None = None) -> None:
        data = progress.as_dict()
        if event is not None:
            data['event'] = event
        active = self.sm.get_active_states()
        data['state'] = active[0] if active else None
        data['waypoint'] = self._waypoints[progress.index].as_dict()
        data['stamp'] = rospy.get_time()
        self._progress_pub.publish(String(data=json.dumps(data)))

    def publish_status(self, event: StatusEvent) -> None:
        data = event.as_dict()
        data['stamp'] = rospy.get_time()
        self._status_pub.publish(String(data=json.dumps(data)))
        if event.kind != 'terminate':
            self.publish_progress(self._loop.progress(), event='transition')

    def run(self) -> str | None:
        outcome = self.sm.execute()
        rospy.loginfo(f'navigation_sm: state machine ended with {outcome!r}')
        return outcome


def make_node(params: NavigationSmParams) -> NavigationSmNode:
    """The node on its waypoint file (WaypointFileError, a ValueError, if unreadable)."""
    return NavigationSmNode(params, load_waypoints(params.waypoints))


def main() -> int:
    return run('navigation_sm', NavigationSmParams, make_node)
