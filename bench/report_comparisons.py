"""Benchmark: the report's comparisons (chapters 4.3 and 5.3.6), measured in the simulated maze.

The report mapped the maze with two odometries, "automatic" (the simulator's ground truth) and
"test" (wheel kinematics), found the maps nearly the same, and found navigation failing with the
kinematic odometry (the robot spun at a goal, unable to localise); it configured both
TrajectoryPlannerROS and DWAPlannerROS. Here, for each odom_mode (``ground_truth`` = automatic,
``encoders`` = test, ``encoders_imu`` = the workspace's encoder + IMU filter):

- maps: one mapping tour (bench/slam_maze.py --odom-mode, omni SLAM profile): wall_err_m (mean
  distance of the occupied cells to the true walls), wall_seen_pct (share of the true wall
  surface mapped), traj_rmse_m (SLAM pose vs ground truth); the map is saved as
  OUT/map_<mode>.pgm/.yaml and drawn over the true walls in OUT/map_<mode>.png;
- navigation: for each local planner (dwa = DWAPlannerROS, trajectory = TrajectoryPlannerROS)
  and profile (report, omni), the goal sequence of bench/navigation.py on that mode's map with
  that odometry: success_pct, time_s, final_err_mean_m / final_err_max_m (ground truth at the
  end of each goal vs the goal), final_yaw_err_max_deg, turned_near_goal_deg (how far the
  robot turned near each goal), amcl_err_mean_m / amcl_err_max_m, min_clearance_m.

Runs one simulation after another (hold the machine lock: ``flock /work/heavy.lock python
bench/report_comparisons.py``); about an hour for everything, with a progress line (run i of n,
elapsed, ETA) on stderr after each run. Prints one JSON line {"maps": {mode: {...}},
"navigation": {mode: {planner: {profile: {...}}}}, "wall_s": ...}.
Usage: source scripts/env.sh && python bench/report_comparisons.py [--odom-modes ...]
       [--planners dwa trajectory] [--profiles report omni] [--goal-timeout S] [--out DIR]
"""
import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

from omni_eval.procs import ProcessGroup

REPO = Path(__file__).resolve().parents[1]
ODOM_MODES = ("ground_truth", "encoders", "encoders_imu")
MAP_KEYS = ("wall_err_m", "wall_seen_pct", "traj_rmse_m", "odom_rmse_m", "sim_s")
NAV_KEYS = ("success_pct", "time_s", "final_err_mean_m", "final_err_max_m", "final_yaw_err_max_deg",
            "turned_near_goal_deg", "amcl_err_mean_m",
            "amcl_err_max_m", "min_clearance_m", "failures")
GUESS_S = {"map": 360.0, "nav": 240.0}  # [s] wall time per run before any was measured


class Progress:
    """A line per finished run: how many, how long so far, and the time left estimated from
    the runs of each kind measured so far."""

    def __init__(self, runs: list[str]):
        self.left, self.t0, self.done = list(runs), time.time(), {"map": [], "nav": []}

    def start(self, kind: str):
        self.kind, self.t_run = kind, time.time()

    def finish(self, label: str):
        self.done[self.kind].append(time.time() - self.t_run)
        self.left.remove(self.kind)
        n = sum(len(v) for v in self.done.values())
        eta = sum(self.mean(k) for k in self.left)
        print(f"report_comparisons: {n}/{n + len(self.left)} {label}: "
              f"{self.done[self.kind][-1]:.0f} s; {time.time() - self.t0:.0f} s elapsed, "
              f"about {eta / 60:.0f} min left", file=sys.stderr, flush=True)

    def mean(self, kind: str) -> float:
        times = self.done[kind]
        return sum(times) / len(times) if times else GUESS_S[kind]


def run_bench(cmd: list[str], what: str, timeout: float) -> dict:
    """The last JSON line of a bench run in its own process group (ended with this one)."""
    with ProcessGroup() as group:
        proc = group.start([sys.executable, *cmd], stdout=subprocess.PIPE,
                           stderr=subprocess.PIPE, text=True)
        try:
            stdout, stderr = proc.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            return {"error": f"{what}: no result within {timeout:.0f} s"}
    lines = [ln for ln in stdout.splitlines() if ln.startswith("{")]
    if proc.returncode != 0 or not lines:
        return {"error": f"{what} failed (exit {proc.returncode}): {stderr[-600:]}"}
    return json.loads(lines[-1])


def map_run(mode: str, out: Path, timeout: float) -> dict:
    stem = out / f"map_{mode}"
    res = run_bench([str(REPO / "bench" / "slam_maze.py"), "--odom-mode", mode, "--save",
                     str(stem), "--png", str(stem.with_suffix(".png")), "--timeout",
                     str(timeout)], f"mapping with {mode}", timeout + 300)
    if "error" in res:
        return res
    return {k: res[k] for k in MAP_KEYS if k in res} | {"map": str(stem) + ".yaml"}


def nav_run(mode: str, planner: str, profile: str, map_yaml: str, goal_timeout: float) -> dict:
    res = run_bench([str(REPO / "bench" / "navigation.py"), "--profiles", profile,
                     "--local-planner", planner, "--odom-mode", mode, "--map", map_yaml,
                     "--goal-timeout", str(goal_timeout)], f"navigation {mode} {planner} "
                    f"{profile}", 60 + 4 * (3 * goal_timeout + 30) + 120)
    return res if "error" in res else {k: res[profile][k] for k in NAV_KEYS}


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--odom-modes", nargs="+", default=list(ODOM_MODES), choices=ODOM_MODES)
    ap.add_argument("--planners", nargs="+", default=["dwa", "trajectory"],
                    choices=("dwa", "trajectory"))
    ap.add_argument("--profiles", nargs="+", default=["report", "omni"],
                    choices=("report", "omni"))
    ap.add_argument("--goal-timeout", type=float, default=120.0)  # [s] sim time per goal
    ap.add_argument("--map-timeout", type=float, default=900.0)  # [s] sim time per tour
    ap.add_argument("--out", type=Path, default=REPO / "out" / "report_comparisons")
    args = ap.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    runs = [k for m in args.odom_modes for k in ["map"] + ["nav"] * (len(args.planners) *
                                                                      len(args.profiles))]
    progress = Progress(runs)
    result = {"maps": {}, "navigation": {}}
    for mode in args.odom_modes:
        progress.start("map")
        result["maps"][mode] = maps = map_run(mode, args.out, args.map_timeout)
        progress.finish(f"map with {mode}")
        nav = result["navigation"][mode] = {}
        for planner in args.planners:
            for profile in args.profiles:
                progress.start("nav")
                nav.setdefault(planner, {})[profile] = (
                    nav_run(mode, planner, profile, maps["map"], args.goal_timeout)
                    if "map" in maps else {"error": "no map"})
                progress.finish(f"navigation {mode} {planner} {profile}")
    result["wall_s"] = round(time.time() - progress.t0, 1)
    (args.out / "report_comparisons.json").write_text(json.dumps(result, indent=1))
    print(json.dumps(result))
    return 0


if __name__ == "__main__":
    sys.exit(main())
