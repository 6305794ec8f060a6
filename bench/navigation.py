"""Benchmark: the same goal sequence in the simulated maze with each profile (omni, report).

For each profile, launch/navigation.launch runs on its own master (sim at real_time_factor 1,
AMCL, move_base with the profile's files) and a client (this script with --client) sends the
goals one after the other, from the spawn (2, 3): south-east corridor (5, 0), the north box
(3.2, 5.7), the west rooms (-2.5, 5.0) and (-2.5, 2.0), each with a timeout.
Map: maps/maze.yaml if it exists, else the SDF walls rasterised at 0.05 m (a temp dir).
Per profile: success_pct (goals SUCCEEDED), time_s (sim time of the whole sequence, failed goals
counted with their time), path_ratio (ground-truth distance driven / the shortest path a robot
of the real footprint could take, Dijkstra on the map with the centre kept 0.16 m from walls;
successful goals only), min_clearance_m (ground truth, between the robot's real outline and
the walls, over the whole run), final_err_mean_m / final_err_max_m (ground truth at the end
of each goal vs the goal) and amcl_err_mean_m / amcl_err_max_m (every /amcl_pose of the run
against the ground truth at its stamp, interpolated; targets on the maze with the omni profile:
mean <= 0.03 m, max <= 0.08 m); final_yaw_err_max_deg (the worst heading error at the end of a goal)
and turned_near_goal_deg (per goal, how far the robot turned, summed, while within 0.25 m of
the goal: a robot spinning at a goal shows here).
Prints one JSON line: {"omni": {...}, "report": {...}, "omni_speedup": time ratio}.
Usage (a ROS shell): source scripts/env.sh && .venv/bin/python bench/navigation.py
       [--profiles omni report] [--goal-timeout S] [--local-planner dwa|trajectory]
       [--odom-mode encoders_imu|encoders|ground_truth] [--map PATH.yaml]
"""
import argparse
import bisect
import json
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from omni_eval.procs import ProcessGroup, free_port, ros_env

REPO = Path(__file__).resolve().parents[1]
SPAWN = (2.0, 3.0)
GOALS = [(5.0, 0.0, 90.0), (3.2, 5.7, 180.0), (-2.5, 5.0, 90.0), (-2.5, 2.0, 0.0)]


def map_yaml(tmp: Path) -> Path:
    path = REPO / "maps" / "maze.yaml"
    if path.exists():
        return path
    from planner import maze_occupancy

    from omni_slam.io.map_files import save_map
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


NEAR_GOAL = 0.25  # [m] rotation within this distance of a goal counts as turning at the goal


def run_profile(profile: str, yaml_path: Path, goal_timeout: float, local_planner: str = "dwa",
                odom_mode: str = "encoders_imu") -> dict:
    """The goal sequence on a fresh master with ``profile``; the client's JSON (see client)."""
    port = free_port()
    env = ros_env(port, tempfile.mkdtemp(prefix="nav_bench_"))
    with ProcessGroup() as group, open(Path(env["ROS_HOME"]) / "launch.log", "w") as log:
        group.start(["roslaunch", "-p", str(port), str(REPO / "launch" / "navigation.launch"),
                     f"map:={yaml_path}", f"profile:={profile}",
                     f"local_planner:={local_planner}", f"odom_mode:={odom_mode}",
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
    from geometry_msgs.msg import PoseWithCovarianceStamped
    from move_base_msgs.msg import MoveBaseAction, MoveBaseGoal
    from nav_msgs.msg import Odometry

    from omni_common.se2 import wrap_angle
    from omni_description.geometry import load_geometry
    from omni_sim.sdf_world import load_world, outline_clearance, world_footprints

    rospy.init_node("navigation_bench")
    walls = world_footprints(load_world(REPO / "worlds" / "maze.world"))
    outline = load_geometry().outline(0.02)
    state = {"pose": None, "dist": 0.0, "clear": math.inf, "at": None, "goal": None,
             "turned_near": 0.0}
    truth_t, truth_xy, amcl_err, samples = [], [], [], []

    def on_truth(msg):
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        yaw = 2.0 * math.atan2(q.z, q.w)
        truth_t.append(msg.header.stamp.to_sec())
        truth_xy.append((p.x, p.y, yaw, msg.twist.twist.linear.x, msg.twist.twist.linear.y,
                         msg.twist.twist.angular.z))
        if state["pose"] is not None:
            state["dist"] += math.hypot(p.x - state["pose"][0], p.y - state["pose"][1])
            g = state["goal"]
            if g is not None and math.hypot(p.x - g[0], p.y - g[1]) < NEAR_GOAL:
                state["turned_near"] += abs(wrap_angle(yaw - state["pose"][2]))
        state["pose"] = (p.x, p.y, yaw)
        clear = outline_clearance(walls, outline, (p.x, p.y, yaw))
        if clear < state["clear"]:
            state["clear"], state["at"] = clear, (round(p.x, 2), round(p.y, 2))

    def on_amcl(msg):
        """AMCL's pose error: the ground truth interpolated at the estimate's stamp."""
        t = msg.header.stamp.to_sec()
        i = bisect.bisect_left(truth_t, t)
        if i == 0 or i >= len(truth_t):
            return
        (t0, t1), (a, b) = truth_t[i - 1:i + 1], truth_xy[i - 1:i + 1]
        w = (t - t0) / (t1 - t0) if t1 > t0 else 0.0
        x, y = a[0] + w * (b[0] - a[0]), a[1] + w * (b[1] - a[1])
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        amcl_err.append(math.hypot(p.x - x, p.y - y))
        # the error in the robot's frame, and the truth's twist: where a bias comes from
        c, s_ = math.cos(a[2]), math.sin(a[2])
        dyaw = (2.0 * math.atan2(q.z, q.w) - a[2] + math.pi) % (2 * math.pi) - math.pi
        samples.append((round(t, 3), round(c * (p.x - x) + s_ * (p.y - y), 4),
                        round(-s_ * (p.x - x) + c * (p.y - y), 4), round(dyaw, 4),
                        *(round(v, 3) for v in a[3:])))

    rospy.Subscriber("/ground_truth/odom", Odometry, on_truth, queue_size=50)
    rospy.Subscriber("/amcl_pose", PoseWithCovarianceStamped, on_amcl, queue_size=10)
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
        state["goal"], state["turned_near"] = (x, y), 0.0
        ac.send_goal(goal)
        done = ac.wait_for_result(rospy.Duration(goal_timeout))
        if not done:
            ac.cancel_goal()
            ac.wait_for_result(rospy.Duration(5.0))
        end = state["pose"] or (math.nan, math.nan, math.nan)
        state["goal"] = None
        results.append({"ok": ac.get_state() == GoalStatus.SUCCEEDED,
                        "time_s": (rospy.Time.now() - t0).to_sec(),
                        "driven_m": state["dist"] - d0, "text": ac.get_goal_status_text(),
                        "final_err_m": math.hypot(end[0] - x, end[1] - y),
                        "final_yaw_err_deg": abs(math.degrees(
                            wrap_angle(end[2] - math.radians(yaw)))),
                        "turned_near_goal_deg": math.degrees(state["turned_near"])})
    print(json.dumps({"goals": results, "min_clearance_m": state["clear"],
                      "min_clearance_at": state["at"], "amcl_err": amcl_err,
                      "amcl_samples": samples}))


def summary(raw: dict, shortest: list) -> dict:
    goals = raw["goals"]
    ok = [g["ok"] for g in goals]
    driven = sum(g["driven_m"] for g, k in zip(goals, ok, strict=True) if k)
    best = sum(s for s, k in zip(shortest, ok, strict=True) if k)
    final = [g["final_err_m"] for g in goals]
    amcl = raw["amcl_err"] or [math.nan]
    return {"success_pct": round(100.0 * sum(ok) / len(ok), 1),
            "time_s": round(sum(g["time_s"] for g in goals), 1),
            "path_ratio": round(driven / best, 3) if best > 0 else None,
            "min_clearance_m": round(raw["min_clearance_m"], 3),
            "min_clearance_at": raw["min_clearance_at"],
            "final_err_mean_m": round(float(np.mean(final)), 3),
            "final_err_max_m": round(float(np.max(final)), 3),
            "final_yaw_err_max_deg": round(max(g["final_yaw_err_deg"] for g in goals), 1),
            "turned_near_goal_deg": [round(g["turned_near_goal_deg"]) for g in goals],
            "amcl_err_mean_m": round(float(np.mean(amcl)), 4),
            "amcl_err_max_m": round(float(np.max(amcl)), 4),
            "amcl_updates": len(raw["amcl_err"]),
            "failures": [g["text"] for g in goals if not g["ok"]]}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--client", action="store_true")
    ap.add_argument("--profiles", nargs="+", default=["omni", "report"])
    ap.add_argument("--goal-timeout", type=float, default=120.0)  # [s] sim time per goal
    ap.add_argument("--local-planner", default="dwa", choices=("dwa", "trajectory"))
    ap.add_argument("--odom-mode", default="encoders_imu",
                    choices=("encoders_imu", "encoders", "ground_truth"))
    ap.add_argument("--map", type=Path, help="map yaml (default maps/maze.yaml)")
    ap.add_argument("--dump", type=Path, help="write each AMCL update (t, error along and "
                    "across the robot [m], yaw error [rad], truth vx, vy, wz) to PROFILE.json")
    args = ap.parse_args()
    if args.client:
        return client(args.goal_timeout)
    if "ROS_PACKAGE_PATH" not in os.environ or str(REPO) not in os.environ["ROS_PACKAGE_PATH"]:
        raise SystemExit("run it in a ROS shell: source scripts/env.sh")
    tmp = Path(tempfile.mkdtemp(prefix="nav_bench_map_"))
    yaml_path = args.map or map_yaml(tmp)
    shortest = shortest_paths()
    out, wall = {}, time.time()
    for profile in args.profiles:
        print(f"navigation: {profile} profile, {args.local_planner}, {args.odom_mode} "
              f"({time.time() - wall:.0f} s so far)", file=sys.stderr, flush=True)
        raw = run_profile(profile, yaml_path, args.goal_timeout, args.local_planner,
                          args.odom_mode)
        if args.dump:
            args.dump.mkdir(parents=True, exist_ok=True)
            (args.dump / f"{profile}.json").write_text(json.dumps(raw))
        out[profile] = summary(raw, shortest)
    if "omni" in out and "report" in out and out["omni"]["time_s"] > 0:
        out["omni_speedup"] = round(out["report"]["time_s"] / out["omni"]["time_s"], 2)
    out["local_planner"], out["odom_mode"], out["map"] = args.local_planner, args.odom_mode, \
        str(yaml_path)
    out["shortest_m"] = [round(s, 2) for s in shortest]
    out["wall_s"] = round(time.time() - wall, 1)
    print(json.dumps(out))


if __name__ == "__main__":
    main()
