"""Benchmark: the same goal sequence in the simulated maze with each profile (omni, report).

For each profile, launch/navigation.launch runs on its own master (sim at real_time_factor 1,
AMCL, move_base with the profile's files) and a client (this script with --client) sends the
goals one after the other, from the spawn (2, 3): south-east corridor (5, 0), the north box
(3.2, 5.7), the west rooms (-2.5, 5.0) and (-2.5, 2.0), each with a timeout.
Map: maps/maze.yaml if it exists, else the SDF walls rasterised at 0.05 m (a temp dir).
Per profile: success_pct (goals SUCCEEDED), time_s (sim time of the whole sequence, failed goals
counted with their time), path_ratio (ground-truth distance driven / the shortest path a robot
of the real footprint could take, Dijkstra on the map with the centre kept 0.16 m from walls;
successful goals only) and min_clearance_m (ground truth, between the robot's real outline and
the walls, over the whole run).
Prints one JSON line: {"omni": {...}, "report": {...}, "omni_speedup": time ratio}.
Usage (a ROS shell): source scripts/env.sh && .venv/bin/python bench/navigation.py
       [--profiles omni report] [--goal-timeout S]
"""
import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from omni_common.procs import ProcessGroup, free_port, ros_env

REPO = Path(__file__).resolve().parents[1]
SPAWN = (2.0, 3.0)
GOALS = [(5.0, 0.0, 90.0), (3.2, 5.7, 180.0), (-2.5, 5.0, 90.0), (-2.5, 2.0, 0.0)]


def map_yaml(tmp: Path) -> Path:
    path = REPO / "maps" / "maze.yaml"
    if path.exists():
        return path
    from planner import maze_occupancy

    from omni_slam.map_io import save_map
    occ, ox, oy, res, _ = maze_occupancy()
    save_map(tmp / "maze_truth", occ, res, (ox, oy, 0.0))
    return tmp / "maze_truth.yaml"


def shortest_paths() -> list:
    """Shortest centre paths [m] spawn -> goal 1 -> ... for a robot of inscribed radius 0.16 m."""
    from planner import inflated, maze_occupancy

    from omni_navigation.planner import GlobalPlanner, GlobalPlannerParams
    occ, ox, oy, res, _ = maze_occupancy()
    master = inflated(occ, ox, oy, res, inflation_radius=0.2, cost_scaling_factor=10.0)
    planner = GlobalPlanner(GlobalPlannerParams(cost_factor=0.0, neutral_cost=1))
    out, start = [], SPAWN
    for g in GOALS:
        r = planner.make_plan(master, (*start, 0.0), (g[0], g[1], 0.0))
        out.append(float(np.sum(np.hypot(*np.diff(r.poses[:, :2], axis=0).T))))
        start = g[:2]
    return out


def run_profile(profile: str, yaml_path: Path, goal_timeout: float) -> dict:
    port = free_port()
    env = ros_env(port, tempfile.mkdtemp(prefix="nav_bench_"))
    with ProcessGroup() as group, open(Path(env["ROS_HOME"]) / "launch.log", "w") as log:
        group.start(["roslaunch", "-p", str(port), str(REPO / "launch" / "navigation.launch"),
                     f"map:={yaml_path}", f"profile:={profile}",
                     f"initial_pose_x:={SPAWN[0]}", f"initial_pose_y:={SPAWN[1]}", "seed:=1"],
                    env=env, stdout=log, stderr=subprocess.STDOUT)
        client = group.start([sys.executable, __file__, "--client", "--goal-timeout",
                              str(goal_timeout)], env=env, stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True)
        try:
            stdout, stderr = client.communicate(timeout=60 + len(GOALS) * (goal_timeout * 3 + 30))
        except subprocess.TimeoutExpired:
            raise RuntimeError(f"{profile}: the client did not finish in time") from None
        lines = [ln for ln in stdout.splitlines() if ln.startswith("{")]
        if not lines:
            raise RuntimeError(f"{profile}: client failed: {stderr[-2000:]}")
        return json.loads(lines[-1])


def client(goal_timeout: float):
    """Connects to the running master, drives the sequence, prints one JSON line."""
    import actionlib
    import rospy
    from actionlib_msgs.msg import GoalStatus
    from move_base_msgs.msg import MoveBaseAction, MoveBaseGoal
    from nav_msgs.msg import Odometry

    from omni_description.geometry import load_geometry
    from omni_sim.sdf_world import load_world, outline_clearance, world_footprints

    rospy.init_node("navigation_bench")
    walls = world_footprints(load_world(REPO / "worlds" / "maze.world"))
    outline = load_geometry().outline(0.02)
    state = {"pose": None, "dist": 0.0, "clear": math.inf, "at": None}

    def on_truth(msg):
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        yaw = 2.0 * math.atan2(q.z, q.w)
        if state["pose"] is not None:
            state["dist"] += math.hypot(p.x - state["pose"][0], p.y - state["pose"][1])
        state["pose"] = (p.x, p.y)
        clear = outline_clearance(walls, outline, (p.x, p.y, yaw))
        if clear < state["clear"]:
            state["clear"], state["at"] = clear, (round(p.x, 2), round(p.y, 2))

    rospy.Subscriber("/ground_truth/odom", Odometry, on_truth, queue_size=50)
    ac = actionlib.SimpleActionClient("move_base", MoveBaseAction)
    if not ac.wait_for_server(rospy.Duration(120.0)):
        raise SystemExit("no move_base")
    rospy.sleep(5.0)
    results = []
    for x, y, yaw in GOALS:
        goal = MoveBaseGoal()
        goal.target_pose.header.frame_id = "map"
        goal.target_pose.pose.position.x, goal.target_pose.pose.position.y = x, y
        goal.target_pose.pose.orientation.z = math.sin(math.radians(yaw) / 2)
        goal.target_pose.pose.orientation.w = math.cos(math.radians(yaw) / 2)
        d0, t0 = state["dist"], rospy.Time.now()
        ac.send_goal(goal)
        done = ac.wait_for_result(rospy.Duration(goal_timeout))
        if not done:
            ac.cancel_goal()
            ac.wait_for_result(rospy.Duration(5.0))
        results.append({"ok": ac.get_state() == GoalStatus.SUCCEEDED,
                        "time_s": (rospy.Time.now() - t0).to_sec(),
                        "driven_m": state["dist"] - d0, "text": ac.get_goal_status_text()})
    print(json.dumps({"goals": results, "min_clearance_m": state["clear"],
                      "min_clearance_at": state["at"]}))


def summary(raw: dict, shortest: list) -> dict:
    goals = raw["goals"]
    ok = [g["ok"] for g in goals]
    driven = sum(g["driven_m"] for g, k in zip(goals, ok, strict=True) if k)
    best = sum(s for s, k in zip(shortest, ok, strict=True) if k)
    return {"success_pct": round(100.0 * sum(ok) / len(ok), 1),
            "time_s": round(sum(g["time_s"] for g in goals), 1),
            "path_ratio": round(driven / best, 3) if best > 0 else None,
            "min_clearance_m": round(raw["min_clearance_m"], 3),
            "min_clearance_at": raw["min_clearance_at"],
            "failures": [g["text"] for g in goals if not g["ok"]]}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--client", action="store_true")
    ap.add_argument("--profiles", nargs="+", default=["omni", "report"])
    ap.add_argument("--goal-timeout", type=float, default=120.0)  # [s] sim time per goal
    args = ap.parse_args()
    if args.client:
        return client(args.goal_timeout)
    if "ROS_PACKAGE_PATH" not in os.environ or str(REPO) not in os.environ["ROS_PACKAGE_PATH"]:
        raise SystemExit("run it in a ROS shell: source scripts/env.sh")
    tmp = Path(tempfile.mkdtemp(prefix="nav_bench_map_"))
    yaml_path = map_yaml(tmp)
    shortest = shortest_paths()
    out, wall = {}, time.time()
    for profile in args.profiles:
        out[profile] = summary(run_profile(profile, yaml_path, args.goal_timeout), shortest)
    if "omni" in out and "report" in out and out["omni"]["time_s"] > 0:
        out["omni_speedup"] = round(out["report"]["time_s"] / out["omni"]["time_s"], 2)
    out["shortest_m"] = [round(s, 2) for s in shortest]
    out["wall_s"] = round(time.time() - wall, 1)
    print(json.dumps(out))


if __name__ == "__main__":
    main()
