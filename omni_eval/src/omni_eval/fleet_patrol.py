"""The fleet patrol of bench/dynamic.py (issue 25 (b)), without ROS: where each robot of a fleet
starts on a waypoint loop, in which order and direction it patrols it, and the figures of the
simulator's robot-robot contact counts.

Starts (``FLEET_STARTS``), for a loop of n waypoints W[0..n-1] (indices in the file's order):
robot1 at the single robot's spawn (0, 0, 0), patrolling forward W[0], W[1], ... (the single
robot's patrol); robot2 on W[n-1], reversed (W[n-2], ..., W[0], W[n-1]); robot3 on W[n/2 - 1],
forward; robot4 on W[1], reversed. A robot starting on a waypoint ends its lap there, so a lap
is every waypoint once. The start yaw on a waypoint is the waypoint's own (``yaw_deg``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from omni_common.waypoints import Waypoint

SPAWN = (0.0, 0.0, 0.0)  # [m, m, rad] the single robot's spawn (worlds/maze.world)
EPISODE_GAP = 0.5        # [s] sim: contact counts growing further apart are two contacts


@dataclass(frozen=True)
class RobotPlan:
    """One robot's patrol: its name (namespace), spawn and the waypoint indices in visit order."""

    name: str
    pose: tuple[float, float, float]  # [m, m, rad] spawn in the map (= world) frame
    order: tuple[int, ...]
    reverse: bool


def patrol_order(n: int, start: int, reverse: bool) -> list[int]:
    """Indices of a loop of ``n`` waypoints visited from the one after ``start`` (before it when
    ``reverse``) round to ``start`` itself: every index once."""
    if n < 1 or not -n <= start < n:
        raise ValueError(f"start {start} outside the loop of {n} waypoints")
    step = -1 if reverse else 1
    return [(start + step * (k + 1)) % n for k in range(n)]


def fleet_starts(n: int) -> tuple[tuple[int | None, bool], ...]:
    """(start waypoint index or None for SPAWN, reverse) of robot1..robot4 on n waypoints."""
    return ((None, False), (n - 1, True), (max(n // 2 - 1, 0), False), (1 % n, True))


def fleet_plan(waypoints: list[Waypoint], robots: int) -> list[RobotPlan]:
    """The patrols of ``robots`` (1..4) robots on the loop ``waypoints``."""
    n = len(waypoints)
    if not 1 <= robots <= 4:
        raise ValueError(f"robots must be 1..4 (launch/fleet.launch), got {robots}")
    plans = []
    for k, (start, reverse) in enumerate(fleet_starts(n)[:robots]):
        if start is None:
            pose, start = SPAWN, n - 1
        else:
            w = waypoints[start]
            pose = (w.x, w.y, math.radians(w.yaw_deg or 0.0))
        plans.append(RobotPlan(f"robot{k + 1}", pose, tuple(patrol_order(n, start, reverse)),
                               reverse))
    return plans


def waypoint_doc(waypoints: list[Waypoint], order, frame_id: str = "map") -> dict:
    """A waypoint file's content (omni_common.waypoints' format) visiting ``order``."""
    return {"frame_id": frame_id, "waypoints": [waypoints[i].as_dict() for i in order]}


def counts_by_waypoint(plan: RobotPlan, counts, names) -> dict[str, int]:
    """{waypoint name: count} from navigation_sm's per-index counts of the robot's own file."""
    out = {name: 0 for name in names}
    for i, c in zip(plan.order, counts, strict=True):
        out[names[i]] += int(c)
    return out


def contact_steps(start: dict, end: dict) -> dict[str, int]:
    """Physics steps of contact per robot pair between two /omni_sim/robot_contacts counts
    (cumulative; a pair missing at the start counts from 0)."""
    return {pair: int(n) - int(start.get(pair, 0)) for pair, n in sorted(end.items())}


def contact_episodes(events) -> dict[str, int]:
    """Contact episodes per pair from (sim time [s], pair) of each count that grew: growths
    more than EPISODE_GAP apart start a new episode."""
    last: dict[str, float] = {}
    out: dict[str, int] = {}
    for t, pair in sorted(events):
        out[pair] = out.get(pair, 0) + int(t - last.get(pair, -math.inf) > EPISODE_GAP)
        last[pair] = t
    return out


def laps_done(progress: dict, laps: int) -> bool:
    """navigation_sm's progress (``~current_waypoint``) has ``laps`` laps of waypoints reached
    or skipped."""
    total = progress.get("total")
    done = progress.get("reached", 0) + progress.get("skipped", 0)
    return bool(total) and done >= laps * total
