#!/usr/bin/env python3
"""The demo's whole job (explore the maze, save the map, patrol its waypoints) at a real-time
factor, with what it costs: how fast it ran, the CPU per sim second, and whether move_base kept
its control rate.

Each stage runs in a child process of its own, on a master of its own (as scripts/demo.py):
- map:    bench/explore.py's run (launch/mapping.launch driver:=explore) until "exploration
          complete", the map saved with map_saver to OUT/RTF/maze.pgm/.yaml (never maps/maze);
- patrol: launch/navigation.launch on that map and navigation_sm on worlds/maze.waypoints.yaml
          (~loop false); "waypoint" on /state_control, until every waypoint is reached or skipped.
``--rtf R`` is the simulator's ~real_time_factor; ``--rtf max`` passes 0: omni_sim then steps as
fast as it can and never sleeps (the nodes may fall behind; nothing waits for them).

A stage's window runs from the robot's first motion (ground truth faster than 0.02 m/s) to the
stage's end (exploration complete / patrol done); start-up and shut-down are left out. Figures:
- rtf: sim seconds / wall seconds of the window, per stage; rtf_total = sum sim / sum wall;
- cpu_per_sim_s: CPU seconds (utime + stime of /proc/PID/stat, every thread) each process used
  in the window / the window's sim seconds, per stage and for the job (both stages' CPU over
  both stages' sim time). The processes: the roslaunch (found as rosmaster's parent) and every
  process below it (rosmaster, rosout, robot_state_publisher, every node), and navigation_sm,
  each named by its __name:= argument, else by its program (a script's name for python / bash).
  A process started within the window counts from 0; the CPU of one that ended within it (a
  respawned move_base) is lost. cpu_per_sim_s_total sums them; this script's own watcher is
  apart (watcher_cpu_per_sim_s);
- rate_misses: move_base's control cycles missed while a goal is active (between a goal on
  /move_base/goal and its /move_base/result): a gap between two /cmd_vel messages (sim time at
  their arrival here) longer than 1.5 periods of /move_base/controller_frequency counts
  round(gap * hz) - 1; rate_cycles = the cycles of those gaps (missed ones included),
  rate_miss_pct = 100 misses / cycles. The same from the stamps of /move_base/feedback (set in
  move_base, once a cycle): rate_misses_feedback, which this watcher's own delays cannot inflate;
- wall_err_m, seen_pct (explored_pct), as omni_eval.world_truth.map_figures gives them; reached,
  skipped, waypoints (navigation_sm's counts); contacts per stage (ground-truth track).
With a speed-up (rtf other than 1) a 1x baseline runs first (unless --no-baseline): "baseline"
holds its figures, cpu_ratio and rtf_ratio compare cpu_per_sim_s_total and rtf_total with it.
"targets" (booleans; null where not measured): at 3x or more (rtf_total >= 2.9: the sim paces
at the factor asked at most) wall_err_m <= 0.01, seen_pct >= 99, all 8 waypoints, 0 contacts;
cpu_per_sim_s_total <= 0.35 at 1x (this run or its baseline). The exit code is 0 unless a stage
failed.

Prints ONE JSON line; progress lines go to stderr every 10 s. OUT/RTF/ (default out/whole_job/
1x, 3x, max) gets the map, map_explore.png (the map, the true walls, the exploration path),
whole_job.png (the same with the patrol's path and the waypoints) and the logs (ros_map/,
ros_patrol/: each stage's ROS_HOME).
Usage (a ROS shell, holding the machine lock):
    flock /work/heavy.lock nice python bench/whole_job.py [--rtf 3|max] [--no-baseline]
        [--out out/whole_job] [--timeout 1800]
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

from explore import arg_parser as explore_arg_parser
from explore import draw, last_json, run_one
from stage_probe import StageProbe, pct, rounded

from omni_eval.procs import ProcessGroup, free_port, ros_env, wait_for_master

REPO = Path(__file__).resolve().parents[1]
WORLD = REPO / "worlds" / "maze.world"
WAYPOINTS = REPO / "worlds" / "maze.waypoints.yaml"
FAST_RTF = 2.9         # achieved rtf_total that counts as "3x" for the targets


def sim_rtf(rtf: str) -> float:
    """The simulator's ~real_time_factor for --rtf (max: 0, as fast as possible)."""
    return 0.0 if rtf == "max" else float(rtf)


def map_stage(ns) -> int:
    """bench/explore.py's exploration run with a StageProbe; saves the path for the figure."""
    import numpy as np
    probes = []

    def make_probe(track):
        probes.append(StageProbe("map", track, lambda p: (
            f"{p.get('explored_m2', 0):.1f} m^2 explored, {p.get('frontiers', 0)} frontiers "
            f"left"), expect_sim=ns.expect_sim))
        return probes[-1]
    run_ns = explore_arg_parser().parse_args([
        "maze", "--only", "explore", "--real-time-factor", str(sim_rtf(ns.rtf)),
        "--timeout", str(ns.timeout), "--save", str(ns.out / "maze"),
        "--png", str(ns.out / "map.png"), "--logs", str(ns.out / "ros_map")])
    rc = run_one(run_ns, make_probe)
    if probes:
        np.save(ns.out / "map_path.npy", probes[0].track.poses())
    return rc


def patrol_stage(ns) -> int:
    """navigation.launch on the map stage's map, navigation_sm, one patrol."""
    port = free_port()
    env = ros_env(port, str(ns.out / "ros_patrol"))
    Path(env["ROS_HOME"]).mkdir(parents=True, exist_ok=True)
    os.environ.update(env)
    log_path = Path(env["ROS_HOME"]) / "roslaunch.out"
    with ProcessGroup() as group, log_path.open("w") as log:
        launch = group.start(["roslaunch", "-p", str(port),
                              str(REPO / "launch" / "navigation.launch"),
                              f"map:={ns.out / 'maze.yaml'}",
                              f"real_time_factor:={sim_rtf(ns.rtf)}"],
                             env=env, stdout=log, stderr=subprocess.STDOUT)
        try:
            wait_for_master(env["ROS_MASTER_URI"], 60.0, launch, param="/use_sim_time")
        except RuntimeError as err:
            print(json.dumps({"error": f"{err}; see {log_path}"}))
            return 1
        sm = group.start(["rosrun", "omni_navigation", "navigation_sm",
                          f"_waypoints:={WAYPOINTS}", "_loop:=false"], env=env, stdout=log,
                         stderr=subprocess.STDOUT)
        return patrol(ns, sm.pid)


def patrol(ns, sm_pid: int) -> int:
    import rospy
    from std_msgs.msg import String

    from omni_eval.ground_truth_ros import GroundTruthTrack
    rospy.init_node("whole_job_patrol", disable_signals=True)
    track = GroundTruthTrack(WORLD)
    progress: dict = {}
    rospy.Subscriber("/navigation_sm/current_waypoint", String,
                     lambda m: progress.update(json.loads(m.data)), queue_size=10)
    probe = StageProbe("patrol", track, lambda p: (
        f"waypoint {p.get('index', 0) + 1}/{p.get('total')}: {p.get('event')}, reached "
        f"{p.get('reached', 0)}"), fraction=patrol_fraction, expect_sim=ns.expect_sim,
        extra_roots=[sm_pid])
    control = rospy.Publisher("/state_control", String, queue_size=1, latch=True)
    wall0 = time.monotonic()
    started = None
    while not patrol_over(progress):
        if time.monotonic() - wall0 > ns.timeout:
            print(json.dumps({"error": f"patrol not done in {ns.timeout:.0f} s wall",
                              **progress}))
            return 1
        if started is None and progress and ready("/move_base/make_plan"):
            rospy.sleep(3.0)  # AMCL settles on the initial pose
            control.publish(String(data="waypoint"))
            started = probe.after = rospy.get_time()
        probe.tick(progress)
        time.sleep(0.2)
    window = probe.finish()
    figures = {**track.figures(since=started), "reached": progress["reached"],
               "skipped": progress["skipped"], "waypoints": progress["total"],
               "skipped_by_index": progress.get("skipped_by_index"), "window": window}
    draw_job(ns.out / "whole_job.png", track)
    print(json.dumps(figures))
    return 0


def ready(service: str) -> bool:
    import rospy
    try:
        rospy.wait_for_service(service, timeout=0.5)
    except rospy.ROSException:
        return False
    return True


def patrol_fraction(progress: dict) -> float | None:
    done = progress.get("reached", 0) + progress.get("skipped", 0)
    return done / progress["total"] if done and progress.get("total") else None


def patrol_over(progress: dict) -> bool:
    """Every waypoint reached or skipped, no goal active (navigation_sm back in IDLE)."""
    frac = patrol_fraction(progress)
    return frac is not None and frac >= 1.0 and not progress.get("goal_active", True)


def draw_job(png: Path, track) -> None:
    """The saved map over the true walls, the exploration's and the patrol's paths, the
    waypoints (bench/explore.py's draw)."""
    import numpy as np

    from omni_navigation.navigation_sm import load_waypoints
    from omni_slam.io.map_files import load_map
    grid = load_map(png.parent / "maze.yaml")
    path = png.parent / "map_path.npy"
    paths = {"exploration (truth)": np.load(path) if path.exists() else np.zeros((0, 5)),
             "patrol (truth)": track.poses()}
    draw(png, grid.data, grid.resolution, grid.origin[:2], (0.0, 0.0, 0.0), track.walls, paths,
         [(w.x, w.y) for w in load_waypoints(WAYPOINTS)])


def run_stage(stage: str, rtf: str, out: Path, ns, expect_sim=None) -> dict:
    cmd = [sys.executable, __file__, "--stage", stage, "--rtf", rtf, "--out", str(out),
           "--timeout", str(ns.timeout)]
    if expect_sim:
        cmd += ["--expect-sim", str(expect_sim)]
    print(f"[whole_job] {stage} at rtf {rtf}: starting (logs in {out})", file=sys.stderr,
          flush=True)
    wall0 = time.monotonic()
    figures = last_json(cmd, f"{stage} stage")
    print(f"[whole_job] {stage} at rtf {rtf}: {'FAILED' if 'error' in figures else 'done'} in "
          f"{time.monotonic() - wall0:.0f} s wall", file=sys.stderr, flush=True)
    return figures


def run_job(rtf: str, ns, expect=None) -> dict:
    """Both stages at ``rtf``: the job's figures, or {"error": ...} naming the stage."""
    out = ns.out / ("max" if rtf == "max" else f"{float(rtf):g}x")
    out.mkdir(parents=True, exist_ok=True)
    expect = expect or {}
    stages = {}
    for stage in ("map", "patrol"):
        stages[stage] = run_stage(stage, rtf, out, ns, expect.get(stage))
        if "error" in stages[stage] or "window" not in stages[stage]:
            return {"error": f"{stage} stage: {stages[stage].get('error', 'no window')}",
                    "rtf_requested": rtf, "stages": stages}
    return job_figures(rtf, stages["map"], stages["patrol"], out)


def per_stage(windows: dict, key: str) -> dict:
    vals = {s: w[key] for s, w in windows.items()}
    return {**vals, "total": sum(vals.values())}


def job_figures(rtf: str, m: dict, p: dict, out: Path) -> dict:
    windows = {"map": m["window"], "patrol": p["window"]}
    sim = sum(w["sim_s"] for w in windows.values())
    wall = sum(w["wall_s"] for w in windows.values())
    names = sorted({n for w in windows.values() for n in w["cpu_s"]})
    job_cpu = {n: sum(w["cpu_s"].get(n, 0.0) for w in windows.values()) / sim for n in names}
    misses, cycles = per_stage(windows, "rate_misses"), per_stage(windows, "rate_cycles")
    fb_misses = per_stage(windows, "rate_misses_feedback")
    fb_cycles = per_stage(windows, "rate_cycles_feedback")
    return rounded({
        "rtf_requested": rtf, "rtf": {s: w["rtf"] for s, w in windows.items()},
        "rtf_total": sim / wall, "sim_s": per_stage(windows, "sim_s"),
        "wall_s": per_stage(windows, "wall_s"),
        "cpu_per_sim_s": {**{s: w["cpu_per_sim_s"] for s, w in windows.items()},
                          "job": job_cpu},
        "cpu_per_sim_s_total": sum(job_cpu.values()),
        "cpu_per_sim_s_total_by_stage": {s: w["cpu_per_sim_s_total"]
                                         for s, w in windows.items()},
        "watcher_cpu_per_sim_s": {s: w["watcher_cpu_per_sim_s"] for s, w in windows.items()},
        "wall_err_m": m["wall_err_m"], "wall_err_p95_m": m.get("wall_err_p95_m"),
        "seen_pct": m["explored_pct"], "reached": p["reached"], "skipped": p["skipped"],
        "waypoints": p["waypoints"], "skipped_by_index": p.get("skipped_by_index"),
        "contacts": {"map": m["contacts"], "patrol": p["contacts"],
                     "total": m["contacts"] + p["contacts"]},
        "min_clearance_m": {"map": m["min_clearance_m"], "patrol": p["min_clearance_m"]},
        "path_m": {"map": m["path_m"], "patrol": p["path_m"]},
        "controller_frequency": windows["patrol"]["controller_frequency"],
        "rate_misses": misses, "rate_cycles": cycles,
        "rate_miss_pct": {s: pct(misses[s], cycles[s]) for s in misses},
        "rate_misses_feedback": fb_misses,
        "rate_miss_pct_feedback": {s: pct(fb_misses[s], fb_cycles[s]) for s in fb_misses},
        "out": str(out), "png": str(out / "whole_job.png"),
    })


def targets(job: dict, at_1x: dict | None) -> dict:
    """The issue's targets, each true / false (null: not measured in this invocation)."""
    out = {"rtf_ge_3x": job["rtf_total"] >= FAST_RTF,
           "wall_err_m_le_0.01": job["wall_err_m"] <= 0.01,
           "seen_pct_ge_99": job["seen_pct"] >= 99.0,
           "waypoints_8_of_8": job["reached"] == job["waypoints"] == 8,
           "contacts_0": job["contacts"]["total"] == 0,
           "cpu_per_sim_s_total_le_0.35_at_1x":
               None if at_1x is None else at_1x["cpu_per_sim_s_total"] <= 0.35}
    out["all"] = all(v is True for v in out.values())
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rtf", default="3", help="real-time factor of the sim, or max (default 3)")
    ap.add_argument("--no-baseline", action="store_true", help="no 1x run first")
    ap.add_argument("--out", type=Path, default=REPO / "out" / "whole_job")
    ap.add_argument("--timeout", type=float, default=1800.0, help="[s] wall, per stage")
    ap.add_argument("--stage", choices=["map", "patrol"], help=argparse.SUPPRESS)
    ap.add_argument("--expect-sim", type=float, help=argparse.SUPPRESS)
    ns = ap.parse_args(argv)
    if ns.rtf != "max" and not float(ns.rtf) > 0.0:
        ap.error("--rtf takes a factor > 0 or max")
    ns.out = ns.out.resolve()
    if ns.stage:
        return {"map": map_stage, "patrol": patrol_stage}[ns.stage](ns)
    speedup = ns.rtf == "max" or float(ns.rtf) != 1.0
    base = run_job("1", ns) if speedup and not ns.no_baseline else None
    if base is not None and "error" in base:
        print(json.dumps({"error": "baseline failed", "baseline": base}))
        return 1
    expect = {s: base["sim_s"][s] for s in ("map", "patrol")} if base else None
    job = run_job(ns.rtf, ns, expect)
    if "error" in job:
        print(json.dumps({**job, "baseline": base}))
        return 1
    if base is not None:
        job.update(baseline=base, cpu_ratio=round(job["cpu_per_sim_s_total"] /
                                                  base["cpu_per_sim_s_total"], 3),
                   rtf_ratio=round(job["rtf_total"] / base["rtf_total"], 3))
    job["targets"] = targets(job, job if not speedup else base)
    print("[whole_job] targets: " + ", ".join(f"{k} {'yes' if v else 'no' if v is False else '-'}"
                                             for k, v in job["targets"].items()),
          file=sys.stderr, flush=True)
    print(json.dumps(job))
    return 0


if __name__ == "__main__":
    sys.exit(main())
