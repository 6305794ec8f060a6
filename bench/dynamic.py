#!/usr/bin/env python3
"""The maze patrol among moving objects (issue 25): (a) with the three walkers of
worlds/maze_walkers.world, against the same patrol in the static maze run in the same
invocation; (b) with 2 and 3 robots patrolling the waypoints in opposite directions
(launch/fleet.launch; reported as not available while that launch file does not exist).

Each patrol runs in a child process of its own, on a master of its own: launch/navigation.launch
(on maps/maze.yaml, the profile and local planner asked for) and navigation_sm looping over
worlds/maze.waypoints.yaml for ``--laps`` laps, then "idle". The window runs from "waypoint" on
/state_control to the last waypoint of the last lap reached or skipped. Figures per patrol:
- reached / skipped per waypoint (navigation_sm's counts), sim_s and wall_s of the window;
- wall contacts and min clearance (the real outline against the SDF's walls, ground truth);
- walker_contacts: contact episodes from /omni_sim/actor_contacts (pybullet's contact points),
  min_walker_clearance_m: the real outline against the walkers' cylinders (/omni_sim/actors);
- stale_cells per costmap (local, global): every second of sim time, the lethal cells with no
  wall and no walker within 0.1 m of their centre (omni_eval.stale_cells; the costmap placed in
  the world by the ground truth): mean and max per sample, % of samples with any.
time_ratio = the walkers' sim_s / the static patrol's. Targets (a): no walker contact, every
waypoint reached on every lap, time_ratio <= 1.5.
``--bag`` records each patrol to OUT/<run>.bag (the topics `rosrun omni_navigation nav_report
--help` names, and the walkers' ground truth) for nav_report.

Prints ONE JSON line; progress on stderr. Usage (a ROS shell, holding the machine lock):
    flock /work/heavy.lock nice python bench/dynamic.py [--laps 5 | --quick] [--rtf 1]
        [--profile omni|report] [--local-planner dwa|trajectory] [--robots 2,3] [--bag]
        [--out out/dynamic] [--timeout 3600]
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

from explore import last_json
from stage_probe import rounded
from whole_job import ready

from omni_eval.procs import ProcessGroup, free_port, ros_env, wait_for_master

REPO = Path(__file__).resolve().parents[1]
WORLDS = {"static": REPO / "worlds" / "maze.world",
          "walkers": REPO / "worlds" / "maze_walkers.world"}
WAYPOINTS = REPO / "worlds" / "maze.waypoints.yaml"
MAP = REPO / "maps" / "maze.yaml"
FLEET = REPO / "launch" / "fleet.launch"
BAG_TOPICS = ("/odom", "/scan", "/ground_truth/odom", "/move_base/goal", "/move_base/result",
              "/move_base/status", "/move_base/recovery_status", "/rosout",
              "/omni_sim/actors", "/omni_sim/actor_contacts", "/navigation_sm/current_waypoint")
TIME_RATIO_MAX = 1.5


def patrol_commands(ns, port: int) -> list[list[str]]:
    """The launch (first), navigation_sm looping over the waypoints, the recorder (--bag)."""
    cmds = [["roslaunch", "-p", str(port), str(REPO / "launch" / "navigation.launch"),
             f"world:={WORLDS[ns.run]}", f"map:={MAP}", f"profile:={ns.profile}",
             f"local_planner:={ns.local_planner}", f"real_time_factor:={ns.rtf}", "seed:=1"],
            ["rosrun", "omni_navigation", "navigation_sm", f"_waypoints:={WAYPOINTS}",
             "_loop:=true"]]
    if ns.bag:
        cmds.append(["rosbag", "record", "-O", str(ns.out / f"{ns.run}.bag"), *BAG_TOPICS])
    return cmds


def patrol_child(ns) -> int:
    """One patrol (``--run static|walkers``) in this process: launch, watch, print JSON."""
    port = free_port()
    env = ros_env(port, str(ns.out / f"ros_{ns.run}"))
    home = Path(env["ROS_HOME"])
    home.mkdir(parents=True, exist_ok=True)
    os.environ.update(env)
    launch, *others = patrol_commands(ns, port)
    with ProcessGroup() as group, (home / "roslaunch.out").open("w") as log:
        proc = group.start(launch, env=env, stdout=log, stderr=subprocess.STDOUT)
        try:
            wait_for_master(env["ROS_MASTER_URI"], 60.0, proc)
        except RuntimeError as err:
            print(json.dumps({"error": f"{err}; see {home / 'roslaunch.out'}"}))
            return 1
        for cmd in others:
            group.start(cmd, env=env, stdout=log, stderr=subprocess.STDOUT)
        return watch_patrol(ns)


def watch_patrol(ns) -> int:
    import rospy
    from dynamic_probe import DynamicProbe
    from std_msgs.msg import String

    from omni_eval.ground_truth_ros import GroundTruthTrack
    rospy.init_node("dynamic_bench", disable_signals=True)
    track = GroundTruthTrack(WORLDS[ns.run])
    probe = DynamicProbe(track, WORLDS[ns.run])
    progress: dict = {}
    rospy.Subscriber("/navigation_sm/current_waypoint", String,
                     lambda m: progress.update(json.loads(m.data)), queue_size=10)
    control = rospy.Publisher("/state_control", String, queue_size=1, latch=True)
    wall0, started, printed = time.monotonic(), None, time.monotonic()
    while not laps_done(progress, ns.laps):
        if time.monotonic() - wall0 > ns.timeout:
            return report_timeout(ns, progress, probe)
        started = started or start_patrol(progress, control)
        if started is not None:
            probe.tick()
        if time.monotonic() - printed > 10.0:
            printed = time.monotonic()
            print(f"[dynamic {ns.run}] {rospy.get_time():.0f} s sim, lap "
                  f"{progress.get('lap', 0)}, reached {progress.get('reached', 0)}, skipped "
                  f"{progress.get('skipped', 0)}, walker contacts {probe.episodes}",
                  file=sys.stderr, flush=True)
        time.sleep(0.1)
    sim_s, wall_s = rospy.get_time() - started[0], time.monotonic() - started[1]
    control.publish(String(data="idle"))
    print(json.dumps(rounded({
        "world": WORLDS[ns.run].name, "laps": ns.laps, "sim_s": sim_s, "wall_s": wall_s,
        "rtf": sim_s / wall_s, "reached": progress["reached"], "skipped": progress["skipped"],
        "reached_by_index": progress["reached_by_index"],
        "skipped_by_index": progress["skipped_by_index"],
        **{k: v for k, v in track.figures(since=started[0]).items()
           if k in ("contacts", "min_clearance_m", "path_m")},
        **probe.figures(),
        "bag": str(ns.out / f"{ns.run}.bag") if ns.bag else None})))
    return 0


def start_patrol(progress: dict, control):
    """"waypoint" on /state_control once navigation_sm and move_base are up: the (sim, wall)
    time it was sent, or None while they are not."""
    import rospy
    from std_msgs.msg import String
    if not progress or not ready("/move_base/make_plan"):
        return None
    rospy.sleep(3.0)  # AMCL settles on the initial pose
    control.publish(String(data="waypoint"))
    return rospy.get_time(), time.monotonic()


def report_timeout(ns, progress: dict, probe) -> int:
    print(json.dumps({"error": f"patrol not done in {ns.timeout:.0f} s wall", **progress,
                      **probe.figures()}))
    return 1


def laps_done(progress: dict, laps: int) -> bool:
    total = progress.get("total")
    done = progress.get("reached", 0) + progress.get("skipped", 0)
    return bool(total) and done >= laps * total


def run_child(run: str, ns) -> dict:
    cmd = [sys.executable, __file__, "--run", run, "--laps", str(ns.laps), "--rtf", str(ns.rtf),
           "--profile", ns.profile, "--local-planner", ns.local_planner, "--out", str(ns.out),
           "--timeout", str(ns.timeout)] + (["--bag"] if ns.bag else [])
    print(f"[dynamic] {run}: starting ({ns.laps} laps, logs in {ns.out})", file=sys.stderr,
          flush=True)
    return last_json(cmd, f"{run} patrol")


def walker_targets(static: dict, walkers: dict) -> dict:
    """(a)'s targets, each true / false (null: not measured)."""
    if "error" in walkers or "error" in static:
        return {"all": False}
    ratio = walkers["sim_s"] / static["sim_s"]
    out = {"walker_contacts_0": walkers["walker_contacts"] == 0,
           "wall_contacts_0": walkers["contacts"] == 0,
           "every_waypoint_every_lap": all(n == walkers["laps"]
                                           for n in walkers["reached_by_index"]),
           f"time_ratio_le_{TIME_RATIO_MAX}": ratio <= TIME_RATIO_MAX}
    out["all"] = all(out.values())
    return out


def fleet(ns) -> dict:
    """(b): 2 and 3 robots in opposite directions, once launch/fleet.launch exists."""
    if not ns.robots:
        return {}
    reason = (f"not available: {FLEET.relative_to(REPO)} does not exist yet (issue 25's fleet)"
              if not FLEET.exists() else
              "not available: launch/fleet.launch exists, but this bench does not drive it "
              "yet (robotK/ patrols in opposite directions and the simulator's robot-robot "
              "contacts are still to be wired)")
    return {str(n): {"error": reason} for n in ns.robots}


def arg_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--laps", type=int, default=5, help="laps of the 8 waypoints (default 5)")
    ap.add_argument("--quick", action="store_true", help="one lap (a quick check)")
    ap.add_argument("--rtf", type=float, default=1.0, help="the simulator's real-time factor")
    ap.add_argument("--profile", choices=["omni", "report"], default="omni")
    ap.add_argument("--local-planner", choices=["dwa", "trajectory"], default="dwa")
    ap.add_argument("--robots", type=lambda s: [int(v) for v in s.split(",") if v],
                    default=[], help="fleet sizes for (b), e.g. 2,3")
    ap.add_argument("--no-static", action="store_true", help="no static baseline")
    ap.add_argument("--bag", action="store_true", help="record each patrol to OUT/<run>.bag")
    ap.add_argument("--out", type=Path, default=REPO / "out" / "dynamic")
    ap.add_argument("--timeout", type=float, default=3600.0, help="[s] wall, per patrol")
    ap.add_argument("--run", choices=sorted(WORLDS), help=argparse.SUPPRESS)
    return ap


def main(argv=None) -> int:
    ns = arg_parser().parse_args(argv)
    if ns.quick:
        ns.laps = 1
    ns.out = ns.out.resolve()
    ns.out.mkdir(parents=True, exist_ok=True)
    if ns.run:
        return patrol_child(ns)
    static = None if ns.no_static else run_child("static", ns)
    walkers = run_child("walkers", ns)
    out = {"profile": ns.profile, "local_planner": ns.local_planner, "rtf": ns.rtf,
           "laps": ns.laps, "static": static, "walkers": walkers}
    if static and "error" not in static and "error" not in walkers:
        out["time_ratio"] = round(walkers["sim_s"] / static["sim_s"], 3)
        out["targets"] = walker_targets(static, walkers)
    if ns.robots:
        out["fleet"] = fleet(ns)
    print(json.dumps(out))
    return 0 if "error" not in walkers else 1


if __name__ == "__main__":
    sys.exit(main())
