#!/usr/bin/env python3
"""The maze patrol among moving objects (issue 25): (a) with the three walkers of
worlds/maze_walkers.world, against the same patrol in the static maze run in the same
invocation; (b) with ``--robots`` 2, 3 robots of launch/fleet.launch patrolling the waypoints in
opposite directions (bench/dynamic_fleet.py: per robot reached waypoints, lap times, rate misses;
the simulator's robot-robot contact steps; each robot's time against the static patrol).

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
        [--profile omni|report] [--local-planner dwa|trajectory] [--robots 2,3] [--no-walkers]
        [--bag] [--out out/dynamic] [--timeout 3600]
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from dynamic_fleet import fleet_child, run_on_own_master
from explore import last_json
from stage_probe import rounded
from whole_job import ready

from omni_eval.fleet_patrol import laps_done

REPO = Path(__file__).resolve().parents[1]
WORLDS = {"static": REPO / "worlds" / "maze.world",
          "walkers": REPO / "worlds" / "maze_walkers.world"}
WAYPOINTS = REPO / "worlds" / "maze.waypoints.yaml"
MAP = REPO / "maps" / "maze.yaml"
BAG_TOPICS = ("/odom", "/scan", "/ground_truth/odom", "/move_base/goal", "/move_base/result",
              "/move_base/status", "/move_base/recovery_status", "/rosout",
              "/omni_sim/actors", "/omni_sim/actor_contacts", "/navigation_sm/current_waypoint",
              "/move_base/DWAPlannerROS/moving_obstacles")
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
    return run_on_own_master(ns.out / f"ros_{ns.run}", lambda port: patrol_commands(ns, port),
                             lambda _pids: watch_patrol(ns))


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


def fleet(ns, static: dict | None) -> dict:
    """(b): a fleet patrol per size in ``--robots`` (bench/dynamic_fleet.py), each robot's time
    against the static single-robot patrol of this invocation."""
    out = {}
    for n in ns.robots:
        cmd = [sys.executable, __file__, "--fleet-run", str(n), "--laps", str(ns.laps),
               "--rtf", str(ns.rtf), "--profile", ns.profile, "--local-planner",
               ns.local_planner, "--out", str(ns.out), "--timeout", str(ns.timeout)]
        print(f"[dynamic] fleet of {n}: starting ({ns.laps} laps, logs in {ns.out})",
              file=sys.stderr, flush=True)
        run = last_json(cmd, f"fleet of {n}")
        if static and "error" not in static and "per_robot" in run:
            run["time_ratio"] = {k: round(r["sim_s"] / static["sim_s"], 3)
                                 for k, r in run["per_robot"].items()}
            run["time_ratio_max"] = max(run["time_ratio"].values())
        run["targets"] = fleet_targets(run)
        out[str(n)] = run
    return out


def fleet_targets(run: dict) -> dict:
    """(b)'s targets: no robot-robot contact, every robot reaching every waypoint every lap."""
    if "per_robot" not in run:
        return {"all": False}
    out = {"robot_contacts_0": not any(run["robot_contact_steps"].values()),
           "every_robot_every_waypoint_every_lap": all(
               all(n >= run["laps"] for n in r["reached_by_waypoint"].values())
               for r in run["per_robot"].values()),
           "wall_contacts_0": all(r["contacts"] == 0 for r in run["per_robot"].values())}
    out["all"] = all(out.values()) and "error" not in run
    return out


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
    ap.add_argument("--no-walkers", action="store_true",
                    help="no walkers patrol (a): the static baseline and the fleets only")
    ap.add_argument("--bag", action="store_true", help="record each patrol to OUT/<run>.bag")
    ap.add_argument("--out", type=Path, default=REPO / "out" / "dynamic")
    ap.add_argument("--timeout", type=float, default=3600.0, help="[s] wall, per patrol")
    ap.add_argument("--run", choices=sorted(WORLDS), help=argparse.SUPPRESS)
    ap.add_argument("--fleet-run", type=int, help=argparse.SUPPRESS)
    return ap


def main(argv=None) -> int:
    ns = arg_parser().parse_args(argv)
    if ns.quick:
        ns.laps = 1
    ns.out = ns.out.resolve()
    ns.out.mkdir(parents=True, exist_ok=True)
    if ns.run:
        return patrol_child(ns)
    if ns.fleet_run:
        return fleet_child(ns)
    static = None if ns.no_static else run_child("static", ns)
    walkers = None if ns.no_walkers else run_child("walkers", ns)
    out = {"profile": ns.profile, "local_planner": ns.local_planner, "rtf": ns.rtf,
           "laps": ns.laps, "static": static, "walkers": walkers}
    if static and walkers and "error" not in static and "error" not in walkers:
        out["time_ratio"] = round(walkers["sim_s"] / static["sim_s"], 3)
        out["targets"] = walker_targets(static, walkers)
    if ns.robots:
        out["fleet"] = fleet(ns, static)
    print(json.dumps(out))
    failed = [walkers] + list(out.get("fleet", {}).values())
    return 0 if not any(r and "error" in r for r in failed) else 1


if __name__ == "__main__":
    sys.exit(main())
