"""The core of nav_report (no rospy, no rosbag): message streams as arrays and small records in,
one :class:`Report` out.

- Path and speed from odometry samples (t, x, y in the odometry's frame, and the twist's
  vx, vy when the source gives it; otherwise speed is the finite difference of the positions).
- Distance to the nearest obstacle: the smallest valid range of each scan (range_min <= r <=
  range_max), which any stack's bag has, whatever its map and costmaps.
- Goals from move_base's action topics (goal sent, final status and text); recoveries from
  move_base's ``~recovery_status`` or, when a bag has none (a move_base older than navigation
  1.16), from its log lines on /rosout; aborts are the goals that ended ABORTED, each with
  move_base's reason.
Units SI (s, m, m/s); times are the messages' stamps.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

import numpy as np

STATUS_NAMES = ("PENDING", "ACTIVE", "PREEMPTED", "SUCCEEDED", "ABORTED", "REJECTED",
                "PREEMPTING", "RECALLING", "RECALLED", "LOST")  # actionlib_msgs/GoalStatus
# move_base's log lines that start a recovery (ROS's navigation and this workspace's move_base)
RECOVERY_LINES = (
    (re.compile(r"recovery behaviour \d+ of \d+: (\S+)"), None),           # omni move_base
    (re.compile(r"Clearing (both costmaps|costmap)"), "clear_costmap_recovery"),
    (re.compile(r"Rotate recovery behavior started"), "rotate_recovery"),
)


@dataclass(frozen=True)
class Odometry:
    t: np.ndarray                  # [s]
    xy: np.ndarray                 # (n, 2) [m] in the odometry's frame
    velocity: np.ndarray | None    # (n, 2) [m/s] twist (vx, vy), None: not in the source


@dataclass(frozen=True)
class Scans:
    t: np.ndarray                  # [s]
    min_range: np.ndarray          # [m] nearest valid return of each scan (nan: none)


@dataclass(frozen=True)
class Goal:
    goal_id: str
    sent: float | None             # [s] the goal's stamp (None: only seen in a status)
    target: tuple | None           # (x, y) [m] in the goal's frame
    ended: float | None = None     # [s] the result's stamp (None: still open at the end)
    status: str = "ACTIVE"
    text: str = ""


@dataclass(frozen=True)
class Recovery:
    t: float                       # [s]
    name: str
    source: str                    # 'recovery_status' | 'rosout'


@dataclass(frozen=True)
class Report:
    duration_s: float
    path_m: float
    mean_speed: float              # [m/s] over the samples
    max_speed: float
    min_obstacle_m: float          # nearest scan return over the run (nan: no scans)
    min_obstacle_t: float | None
    goals: list[Goal] = field(default_factory=list)
    recoveries: list[Recovery] = field(default_factory=list)
    speed: np.ndarray | None = None   # [m/s] at Odometry.t

    @property
    def aborts(self) -> list[Goal]:
        return [g for g in self.goals if g.status == "ABORTED"]


def min_valid_range(ranges, range_min: float, range_max: float) -> float:
    """The smallest range in [range_min, range_max] of one scan (nan: no valid return)."""
    r = np.asarray(ranges, dtype=float)
    ok = np.isfinite(r) & (r >= range_min) & (r <= range_max)
    return float(r[ok].min()) if ok.any() else math.nan


def speeds(odom: Odometry) -> np.ndarray:
    """Speed [m/s] at each sample: the twist's, else the positions' central difference."""
    if odom.velocity is not None:
        return np.hypot(odom.velocity[:, 0], odom.velocity[:, 1])
    if len(odom.t) < 2:
        return np.zeros(len(odom.t))
    vx = np.gradient(odom.xy[:, 0], odom.t)
    vy = np.gradient(odom.xy[:, 1], odom.t)
    return np.hypot(vx, vy)


def path_length(xy: np.ndarray) -> float:
    return float(np.linalg.norm(np.diff(xy, axis=0), axis=1).sum()) if len(xy) > 1 else 0.0


def goals_from_events(sent, results, statuses=()) -> list[Goal]:
    """Goals from (t, id, (x, y)) sent, (t, id, status, text) results and (t, id, status)
    status-array entries (goals seen there only, or still open at the end), in order sent."""
    goals: dict[str, dict] = {}
    for t, gid, target in sent:
        goals.setdefault(gid, {"goal_id": gid, "sent": t, "target": target})
    for _t, gid, status in statuses:
        g = goals.setdefault(gid, {"goal_id": gid, "sent": None, "target": None})
        if "ended" not in g:
            g["status"] = STATUS_NAMES[status]
    for t, gid, status, text in results:
        g = goals.setdefault(gid, {"goal_id": gid, "sent": None, "target": None})
        g.update(ended=t, status=STATUS_NAMES[status], text=text)
    return sorted((Goal(**g) for g in goals.values()),
                  key=lambda g: math.inf if g.sent is None else g.sent)


def recoveries_from_log(lines) -> list[Recovery]:
    """Recoveries from move_base's log lines (t, node name, text)."""
    out = []
    for t, node, text in lines:
        if "move_base" not in node:
            continue
        for pattern, name in RECOVERY_LINES:
            m = pattern.search(text)
            if m:
                out.append(Recovery(t, name or m.group(1), "rosout"))
                break
    return out


def analyse(odom: Odometry, scans: Scans, goals: list[Goal], recoveries: list[Recovery],
            log_recoveries: list[Recovery] = ()) -> Report:
    """The run's figures; log_recoveries count only when ``recoveries`` (from
    ~recovery_status) is empty, so one recovery is never counted twice."""
    v = speeds(odom)
    ts = [a for a in (odom.t, scans.t) if len(a)]
    duration = (max(a.max() for a in ts) - min(a.min() for a in ts)) if ts else 0.0
    valid = np.isfinite(scans.min_range)
    k = int(np.nanargmin(scans.min_range)) if valid.any() else None
    recs = sorted(recoveries or log_recoveries, key=lambda r: r.t)
    return Report(duration_s=float(duration), path_m=path_length(odom.xy),
                  mean_speed=float(v.mean()) if len(v) else 0.0,
                  max_speed=float(v.max()) if len(v) else 0.0,
                  min_obstacle_m=float(scans.min_range[k]) if k is not None else math.nan,
                  min_obstacle_t=float(scans.t[k]) if k is not None else None,
                  goals=list(goals), recoveries=recs, speed=v)


def format_report(r: Report) -> str:
    lines = [f"duration {r.duration_s:.1f} s, path {r.path_m:.2f} m, speed mean "
             f"{r.mean_speed:.3f} max {r.max_speed:.3f} m/s",
             f"nearest obstacle (scan) {r.min_obstacle_m:.3f} m"
             + (f" at t = {r.min_obstacle_t:.1f} s" if r.min_obstacle_t is not None else ""),
             f"goals: {len(r.goals)} ({sum(g.status == 'SUCCEEDED' for g in r.goals)} "
             f"succeeded, {len(r.aborts)} aborted); recoveries: {len(r.recoveries)}"]
    for g in r.goals:
        where = f" to ({g.target[0]:.2f}, {g.target[1]:.2f})" if g.target else ""
        span = (f" {g.sent:.1f}-" if g.sent is not None else " ?-") + (
            f"{g.ended:.1f} s" if g.ended is not None else "end")
        lines.append(f"  goal {g.goal_id}{where}:{span} {g.status}"
                     + (f": {g.text}" if g.text else ""))
    lines += [f"  recovery at {c.t:.1f} s: {c.name} ({c.source})" for c in r.recoveries]
    return "\n".join(lines)
