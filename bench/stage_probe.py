"""A stage's window, watched from a process of its own: the CPU of a launch's process tree and
move_base's control cycles (bench/whole_job.py's figures; bench/world_scale.py uses them too).

- CPU: utime + stime of /proc/PID/stat (every thread) of the roslaunch (rosmaster's parent) and
  every process below it, each named by its __name:= argument, else by its program (a script's
  name for python / bash); a process started within the window counts from 0.
- Control cycles: between a goal on /move_base/goal and its /move_base/result, a gap between two
  /cmd_vel messages (or /move_base/feedback stamps) longer than 1.5 periods of the controller
  frequency counts round(gap * hz) - 1 missed cycles.
- :class:`StageProbe` samples both (and sim and wall time) from the robot's first motion to the
  stage's end, with a progress line on stderr every 10 s.
"""
from __future__ import annotations

import math
import os
import sys
import time
from pathlib import Path

from omni_eval.procs import cpu_seconds, stat_fields

PROGRESS_EVERY = 10.0  # [s] wall
MOVING = 0.02          # [m/s] ground-truth speed that counts as the first motion
MISS_AFTER = 1.5       # [control periods] a longer /cmd_vel gap has missed cycles


def launch_root(master_uri: str) -> int:
    """The roslaunch that started the master at ``master_uri``: rosmaster's parent pid."""
    import xmlrpc.client
    pid = int(xmlrpc.client.ServerProxy(master_uri).getPid("/whole_job")[2])
    return int(stat_fields(pid)[1])


def process_name(pid: int) -> str:
    """A node's __name:= argument, else its program (a script's own name for an interpreter)."""
    argv = Path(f"/proc/{pid}/cmdline").read_bytes().decode(errors="replace").split("\0")
    argv = [a for a in argv if a]
    for a in argv:
        if a.startswith("__name:="):
            return a[len("__name:="):]
    if not argv:
        return str(pid)
    prog = Path(argv[0]).name
    if prog.startswith(("python", "bash", "sh")):
        scripts = [a for a in argv[1:] if not a.startswith("-")]
        return Path(scripts[0]).name if scripts else prog
    return prog


def tree_cpu(roots) -> dict[int, tuple[str, float]]:
    """{pid: (name, CPU seconds so far)} of ``roots`` and every process below them."""
    children: dict[int, list[int]] = {}
    for entry in os.scandir("/proc"):
        if entry.name.isdigit():
            try:
                children.setdefault(int(stat_fields(int(entry.name))[1]), []).append(
                    int(entry.name))
            except OSError:
                continue
    todo, out = list(roots), {}
    while todo:
        pid = todo.pop()
        try:
            out[pid] = (process_name(pid), cpu_seconds(pid))
        except OSError:
            continue
        todo.extend(children.get(pid, []))
    return out


def cpu_used(start: dict, end: dict) -> dict[str, float]:
    """CPU seconds by name between two ``tree_cpu`` samples (a new pid counts from 0)."""
    out: dict[str, float] = {}
    for pid, (name, cpu) in end.items():
        before = start.get(pid)
        out[name] = out.get(name, 0.0) + cpu - (before[1] if before else 0.0)
    return out


def active_spans(events, until: float) -> list[tuple[float, float]]:
    """Spans of sim time with a goal active, from (t, +1 | -1, goal id) events (a goal's
    result for a goal never seen is ignored; one still open ends at ``until``)."""
    spans, active, since = [], set(), None
    for t, kind, gid in sorted(events, key=lambda e: e[0]):
        if kind > 0:
            if not active:
                since = t
            active.add(gid)
        elif gid in active:
            active.discard(gid)
            if not active:
                spans.append((since, t))
    if active:
        spans.append((since, until))
    return spans


def missed_cycles(times, spans, hz: float) -> tuple[int, int]:
    """(misses, cycles) of a loop at ``hz`` whose outputs came at ``times`` [s]: gaps between
    two outputs in one span; a gap longer than MISS_AFTER periods missed round(gap hz) - 1."""
    misses = cycles = 0
    times = sorted(times)
    for a, b in zip(times, times[1:], strict=False):
        if not any(lo <= a and b <= hi for lo, hi in spans):
            continue
        n = max(1, round((b - a) * hz))
        cycles += n
        if b - a > MISS_AFTER / hz:
            misses += n - 1
    return misses, cycles


class StageProbe:
    """One stage's window, watched from this process (after rospy.init_node): sim and wall
    time, CPU of the launch's processes, move_base's cycles; a progress line every 10 s."""

    def __init__(self, stage: str, track, note, fraction=None, expect_sim=None, extra_roots=()):
        import rospy
        from geometry_msgs.msg import Twist
        from move_base_msgs.msg import (
            MoveBaseActionFeedback,
            MoveBaseActionGoal,
            MoveBaseActionResult,
        )
        self.stage, self.track, self.note, self.fraction = stage, track, note, fraction
        self.expect_sim = expect_sim
        self.roots = [launch_root(os.environ["ROS_MASTER_URI"]), *extra_roots]
        self.cmd, self.feedback, self.events = [], [], []
        self.start = None
        self.after = -math.inf  # [s] sim: motion before this is not the first motion
        self.wall0 = self.printed = time.monotonic()
        rospy.Subscriber("/cmd_vel", Twist, lambda _m: self.cmd.append(rospy.get_time()),
                         queue_size=50, tcp_nodelay=True)
        rospy.Subscriber("/move_base/feedback", MoveBaseActionFeedback, self._on_feedback,
                         queue_size=50)
        rospy.Subscriber("/move_base/goal", MoveBaseActionGoal, lambda m: self.events.append(
            (rospy.get_time(), 1, m.goal_id.id)), queue_size=20)
        rospy.Subscriber("/move_base/result", MoveBaseActionResult, lambda m: self.events.append(
            (rospy.get_time(), -1, m.status.goal_id.id)), queue_size=20)

    def _on_feedback(self, msg):
        import rospy
        t = msg.header.stamp.to_sec()
        self.feedback.append(t if t > 0.0 else rospy.get_time())

    def sample(self) -> dict:
        import rospy
        return {"sim": rospy.get_time(), "wall": time.monotonic(), "own": time.process_time(),
                "cpu": tree_cpu(self.roots)}

    def tick(self, progress: dict) -> None:
        poses = self.track.poses()
        if (self.start is None and len(poses) and poses[-1, 4] > MOVING
                and poses[-1, 0] >= self.after):
            self.start = self.sample()
        if time.monotonic() - self.printed >= PROGRESS_EVERY:
            self.printed = time.monotonic()
            print(f"[{self.stage}] {self.progress_line(progress)}", file=sys.stderr, flush=True)

    def progress_line(self, progress: dict) -> str:
        import rospy
        wall = time.monotonic()
        if self.start is None:
            return f"start-up, {wall - self.wall0:.0f} s wall, {rospy.get_time():.0f} s sim"
        sim = rospy.get_time() - self.start["sim"]
        rate = sim / max(wall - self.start["wall"], 1e-6)
        done = self.fraction(progress) if self.fraction else None
        total = self.expect_sim or (sim / done if done else None)
        eta = f", ETA {max(total - sim, 0.0) / rate:.0f} s wall" if total and rate > 0 else ""
        return (f"{sim:.0f} s sim, {wall - self.start['wall']:.0f} s wall, {rate:.2f}x{eta}, "
                f"{self.track.length():.1f} m driven, {self.note(progress)}")

    def finish(self) -> dict:
        import rospy
        end = self.sample()
        start = self.start or end
        sim, wall = end["sim"] - start["sim"], end["wall"] - start["wall"]
        cpu = cpu_used(start["cpu"], end["cpu"])
        hz = float(rospy.get_param("/move_base/controller_frequency", 20.0))  # move_base's
        spans = [(max(a, start["sim"]), min(b, end["sim"]))
                 for a, b in active_spans(self.events, end["sim"])]
        misses, cycles = missed_cycles(self.cmd, spans, hz)
        fb_misses, fb_cycles = missed_cycles(self.feedback, spans, hz)
        per = 1.0 / sim if sim > 0 else math.nan
        return {"sim_s": sim, "wall_s": wall, "rtf": sim / wall if wall > 0 else math.nan,
                "cpu_s": cpu, "cpu_per_sim_s": {k: v * per for k, v in cpu.items()},
                "cpu_per_sim_s_total": sum(cpu.values()) * per,
                "watcher_cpu_per_sim_s": (end["own"] - start["own"]) * per,
                "controller_frequency": hz, "goal_active_s": sum(b - a for a, b in spans),
                "rate_misses": misses, "rate_cycles": cycles,
                "rate_misses_feedback": fb_misses, "rate_cycles_feedback": fb_cycles,
                "moved": self.start is not None}


def pct(part: float, whole: float) -> float | None:
    return 100.0 * part / whole if whole else None


def rounded(v):
    if isinstance(v, dict):
        return {k: rounded(x) for k, x in v.items()}
    if isinstance(v, float):
        return round(v, 4) if math.isfinite(v) else None
    return v
