"""bench/dynamic.py's fleet patrol (issue 25 (b)): ``--robots N`` robots of launch/fleet.launch
patrolling worlds/maze.waypoints.yaml in worlds/maze.world, in opposite directions.

One child process per N, on a master of its own: fleet.launch robots:=N (navigation_sm:=false,
the spawns and orders of :func:`omni_eval.fleet_patrol.fleet_plan`: robot1 at the single robot's
spawn, forward; robot2 on south_east, reversed; robot3 on north_east, forward), then one
navigation_sm per robot (``rosrun ... __ns:=/robotK``) on a waypoint file of its own written to
OUT/fleetN/robotK.waypoints.yaml. Once every robot's navigation_sm and move_base are up,
"waypoint" goes to every robotK/state_control at once; a robot that has done ``--laps`` laps
(reached + skipped) has its figures taken then and patrols on (standing, it would block a goal
of the others: robot1's last waypoint is robot2's) until the last robot is done. Figures:
- per robot: reached / skipped per waypoint name (navigation_sm's ~current_waypoint), sim_s from
  the start to its last lap done, lap_s (sim time of each lap), rate misses of its move_base
  (gaps of robotK/cmd_vel while a goal is active, bench/stage_probe.py's count), all up to its
  laps done; wall contacts, min clearance (the real outline against the SDF's walls on
  robotK/ground_truth/odom) and path_m over the whole window;
- robot_contact_steps per pair: physics steps of contact (/omni_sim/robot_contacts, pybullet's
  contact points, counted by the simulator) within the window, and contact episodes (counts
  growing more than 0.5 s sim apart);
- sim_s / wall_s / rtf of the window (start to the last robot done), CPU per sim s of the launch's
  process tree and the navigation_sm processes (by node name, summed over robots);
- stale_cells per robot and costmap (local, global): every second of sim time in the window, the
  lethal cells of robotK/move_base's costmaps with no wall and no other robot (its
  circumscribed circle at its ground truth) within 0.1 m of their centre
  (bench/dynamic_probe.py's StaleSampler, omni_eval.stale_cells): mean and max per sample, % of
  samples with any, the first one seen.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import yaml
from dynamic_probe import StaleSampler
from stage_probe import active_spans, cpu_used, launch_root, missed_cycles, rounded, tree_cpu
from whole_job import ready

from omni_common.waypoints import load_waypoints
from omni_eval.fleet_patrol import (
    contact_episodes,
    contact_steps,
    counts_by_waypoint,
    fleet_plan,
    laps_done,
    waypoint_doc,
)
from omni_eval.procs import ProcessGroup, free_port, ros_env, wait_for_master

REPO = Path(__file__).resolve().parents[1]
WORLD = REPO / "worlds" / "maze.world"
WAYPOINTS = REPO / "worlds" / "maze.waypoints.yaml"
MAP = REPO / "maps" / "maze.yaml"
FLEET = REPO / "launch" / "fleet.launch"
PROGRESS_EVERY = 10.0  # [s] wall


def write_waypoint_files(out: Path, waypoints, plans) -> dict[str, Path]:
    """Each robot's waypoint file (its order of the loop) in ``out``: {robot: path}."""
    out.mkdir(parents=True, exist_ok=True)
    files = {}
    for plan in plans:
        files[plan.name] = out / f"{plan.name}.waypoints.yaml"
        files[plan.name].write_text(yaml.safe_dump(waypoint_doc(waypoints, plan.order),
                                                   sort_keys=False))
    return files


def fleet_commands(ns, port: int, plans, files) -> list[list[str]]:
    """fleet.launch (first), then one navigation_sm per robot on its own file."""
    poses = [f"{p.name}_{k}:={v:.4f}" for p in plans for k, v in zip("xy", p.pose[:2],
                                                                      strict=True)]
    poses += [f"{p.name}_yaw:={p.pose[2]:.4f}" for p in plans]
    cmds = [["roslaunch", "-p", str(port), str(FLEET), f"robots:={len(plans)}",
             f"world:={WORLD}", f"map:={MAP}", f"local_planner:={ns.local_planner}",
             f"real_time_factor:={ns.rtf}", "seed:=1", "navigation_sm:=false", *poses]]
    cmds += [["rosrun", "omni_navigation", "navigation_sm", f"__ns:=/{p.name}",
              f"_waypoints:={files[p.name]}", "_loop:=true"] for p in plans]
    return cmds


def fleet_child(ns) -> int:
    """The fleet of ``ns.fleet_run`` robots in this process: launch, watch, print JSON."""
    n = ns.fleet_run
    if ns.profile != "omni":
        print(json.dumps({"error": "fleet.launch runs the omni profile only"}))
        return 1
    out = ns.out / f"fleet{n}"
    waypoints = load_waypoints(WAYPOINTS)
    plans = fleet_plan(waypoints, n)
    files = write_waypoint_files(out, waypoints, plans)
    return run_on_own_master(
        out / "ros", lambda port: fleet_commands(ns, port, plans, files),
        lambda pids: FleetWatch(ns, plans, [w.name for w in waypoints], files).run(pids))


def run_on_own_master(ros_home: Path, commands, watch) -> int:
    """On a master of its own (a free port; ROS_MASTER_URI and ROS_HOME set in os.environ for
    this process's rospy): ``commands(port)``'s first (a roslaunch on that port) started, its
    master waited for (60 s), the others started, then ``watch(pids of the others)``'s return;
    everything started ends after it. Their output goes to ros_home/roslaunch.out; a master that
    does not come up is a JSON {"error"} line on stdout and 1. (bench/dynamic.py's patrols.)"""
    port = free_port()
    env = ros_env(port, str(ros_home))
    ros_home.mkdir(parents=True, exist_ok=True)
    os.environ.update(env)
    launch, *others = commands(port)
    with ProcessGroup() as group, (ros_home / "roslaunch.out").open("w") as log:
        proc = group.start(launch, env=env, stdout=log, stderr=subprocess.STDOUT)
        try:
            wait_for_master(env["ROS_MASTER_URI"], 60.0, proc, param="/use_sim_time")
        except RuntimeError as err:
            print(json.dumps({"error": f"{err}; see {ros_home / 'roslaunch.out'}"}))
            return 1
        pids = [group.start(cmd, env=env, stdout=log, stderr=subprocess.STDOUT).pid
                for cmd in others]
        return watch(pids)


class RobotWatch:
    """One robot's progress, ground truth and move_base cycles (after rospy.init_node)."""

    def __init__(self, plan, world):
        import rospy
        from geometry_msgs.msg import Twist
        from move_base_msgs.msg import MoveBaseActionGoal, MoveBaseActionResult
        from std_msgs.msg import String

        from omni_eval.ground_truth_ros import GroundTruthTrack
        name = plan.name
        self.plan, self.progress, self.lap_at, self.done_at = plan, {}, [], None
        self.final: dict = {}    # the progress when its laps were done
        self.cmd, self.events = [], []
        self.track = GroundTruthTrack(world, topic=f"/{name}/ground_truth/odom")
        self.control = rospy.Publisher(f"/{name}/state_control", String, queue_size=1,
                                       latch=True)
        rospy.Subscriber(f"/{name}/navigation_sm/current_waypoint", String, self.on_progress,
                         queue_size=10)
        rospy.Subscriber(f"/{name}/cmd_vel", Twist,
                         lambda _m: self.cmd.append(rospy.get_time()), queue_size=50,
                         tcp_nodelay=True)
        rospy.Subscriber(f"/{name}/move_base/goal", MoveBaseActionGoal, lambda m: self.events
                         .append((rospy.get_time(), 1, m.goal_id.id)), queue_size=20)
        rospy.Subscriber(f"/{name}/move_base/result", MoveBaseActionResult, lambda m: self
                         .events.append((rospy.get_time(), -1, m.status.goal_id.id)),
                         queue_size=20)

    def on_progress(self, msg):
        import rospy
        data = json.loads(msg.data)
        if data.get("lap", 0) > self.progress.get("lap", 0):
            self.lap_at.append(rospy.get_time())
        self.progress = data

    def ready(self) -> bool:
        return bool(self.progress) and ready(f"/{self.plan.name}/move_base/make_plan")

    def check_done(self, laps: int) -> None:
        """Once its laps are done: the time and its progress then (it patrols on, so that it
        does not stand on a goal of the others while they finish)."""
        import rospy
        if self.done_at is None and laps_done(self.progress, laps):
            self.done_at, self.final = rospy.get_time(), dict(self.progress)

    def figures(self, t0: float, t1: float, names, hz: float) -> dict:
        p, end = self.final or self.progress, self.done_at or t1
        spans = [(max(a, t0), min(b, end)) for a, b in active_spans(self.events, end)]
        misses, cycles = missed_cycles(self.cmd, spans, hz)
        laps = [t0, *(t for t in self.lap_at if t0 <= t <= end)]
        return {"start": [round(v, 3) for v in self.plan.pose], "reverse": self.plan.reverse,
                "order": [names[i] for i in self.plan.order],
                "reached": p.get("reached", 0), "skipped": p.get("skipped", 0),
                "reached_by_waypoint": counts_by_waypoint(
                    self.plan, p.get("reached_by_index", [0] * len(names)), names),
                "skipped_by_waypoint": {k: v for k, v in counts_by_waypoint(
                    self.plan, p.get("skipped_by_index", [0] * len(names)), names).items() if v},
                "done": self.done_at is not None, "sim_s": end - t0,
                "lap_s": [round(b - a, 2) for a, b in zip(laps, laps[1:], strict=False)],
                **{k: v for k, v in self.track.figures(since=t0).items()
                   if k in ("contacts", "min_clearance_m", "path_m")},
                "rate_misses": misses, "rate_cycles": cycles}


class FleetWatch:
    """The fleet's window: every robot's watch, the simulator's robot-robot contacts, CPU."""

    def __init__(self, ns, plans, names, files):
        import rospy
        from std_msgs.msg import String
        rospy.init_node("dynamic_fleet_bench", disable_signals=True)
        import tf2_ros
        self.ns, self.names, self.files = ns, names, files
        self.robots = [RobotWatch(p, WORLD) for p in plans]
        self.tf = tf2_ros.Buffer(rospy.Duration(10.0))
        self.tf_listener = tf2_ros.TransformListener(self.tf)
        self.stale = {r.plan.name: StaleSampler(r.track, self.others_of(r), f"/{r.plan.name}",
                                                f"{r.plan.name}/base_footprint", self.tf)
                      for r in self.robots}
        self.contacts: dict = {}
        self.contact_events: list = []   # (sim t, pair) of each count that grew
        rospy.Subscriber("/omni_sim/robot_contacts", String, self.on_contacts, queue_size=20)

    def others_of(self, robot):
        """A function giving the circles (x, y, radius) of the robots but ``robot`` now."""
        import numpy as np

        def circles():
            rows = []
            for r in self.robots:
                poses = r.track.poses()
                if r is not robot and len(poses):
                    radius = float(np.linalg.norm(r.track.outline, axis=1).max())
                    rows.append([poses[-1, 1], poses[-1, 2], radius])
            return np.array(rows, dtype=float).reshape(-1, 3)
        return circles

    def on_contacts(self, msg):
        import rospy
        counts, t = json.loads(msg.data), rospy.get_time()
        self.contact_events += [(t, pair) for pair, v in counts.items()
                                if v > self.contacts.get(pair, 0)]
        self.contacts = counts

    def run(self, extra_pids) -> int:
        import rospy
        from std_msgs.msg import String
        wall0 = time.monotonic()
        while not all(r.ready() for r in self.robots):
            if time.monotonic() - wall0 > self.ns.timeout:
                print(json.dumps({"error": "the fleet did not come up"}))
                return 1
            time.sleep(0.5)
        rospy.sleep(3.0)  # AMCL settles on the initial poses
        roots = [launch_root(os.environ["ROS_MASTER_URI"]), *extra_pids]
        start = {"sim": rospy.get_time(), "wall": time.monotonic(), "cpu": tree_cpu(roots),
                 "contacts": dict(self.contacts)}
        for r in self.robots:
            r.control.publish(String(data="waypoint"))
        printed, timed_out = time.monotonic(), False
        while not all(r.done_at is not None for r in self.robots):
            if time.monotonic() - start["wall"] > self.ns.timeout:
                timed_out = True
                break
            for r in self.robots:
                r.check_done(self.ns.laps)
                self.stale[r.plan.name].tick()
            if time.monotonic() - printed > PROGRESS_EVERY:
                printed = time.monotonic()
                self.progress_line(start)
            time.sleep(0.1)
        print(json.dumps(rounded(self.figures(start, roots, timed_out))))
        return 1 if timed_out else 0

    def progress_line(self, start: dict) -> None:
        import rospy
        sim = rospy.get_time() - start["sim"]
        each = ", ".join(f"{r.plan.name} {r.progress.get('reached', 0)}+"
                         f"{r.progress.get('skipped', 0)}" for r in self.robots)
        print(f"[dynamic fleet{len(self.robots)}] {sim:.0f} s sim, "
              f"{sim / max(time.monotonic() - start['wall'], 1e-6):.2f}x, reached+skipped "
              f"{each}, robot contacts {contact_steps(start['contacts'], self.contacts)}",
              file=sys.stderr, flush=True)

    def figures(self, start: dict, roots, timed_out: bool) -> dict:
        import rospy
        t1, wall = rospy.get_time(), time.monotonic() - start["wall"]
        cpu = cpu_used(start["cpu"], tree_cpu(roots))
        sim = t1 - start["sim"]
        hz = float(rospy.get_param(f"/{self.robots[0].plan.name}/move_base/controller_frequency",
                                   20.0))
        out = {"robots": len(self.robots), "world": WORLD.name, "laps": self.ns.laps,
               "sim_s": sim, "wall_s": wall, "rtf": sim / wall if wall > 0 else None,
               "per_robot": {r.plan.name: {**r.figures(start["sim"], t1, self.names, hz),
                                           "stale_cells": self.stale[r.plan.name].figures(),
                                           "waypoints": str(self.files[r.plan.name])}
                             for r in self.robots},
               "robot_contact_steps": contact_steps(start["contacts"], self.contacts),
               "robot_contact_episodes": contact_episodes(
                   e for e in self.contact_events if e[0] >= start["sim"]),
               "controller_frequency": hz,
               "cpu_per_sim_s_total": sum(cpu.values()) / sim if sim > 0 else None,
               "cpu_per_sim_s": {k: v / sim for k, v in sorted(cpu.items())} if sim > 0 else {}}
        if timed_out:
            out["error"] = f"fleet patrol not done in {self.ns.timeout:.0f} s wall"
        return out
