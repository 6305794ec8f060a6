#!/usr/bin/env python3
"""Map the maze with the tour (launch/mapping.launch) and score the map against the SDF walls.

Prints ONE JSON line: wall_err_m (mean distance occupied cell -> true wall; target <= 0.03),
wall_seen_pct (share of the true wall surface seen; >= 95), traj_rmse_m (SLAM pose vs ground
truth; <= 0.05), cpu_ms_per_scan (CPU of slam_gmapping per received scan; < 200 keeps up with
5 Hz on one core), scans, sim_s, wall_s, load_avg.
Usage (from the repo root, after ``source scripts/env.sh``):
  .venv/bin/python bench/slam_maze.py [--save maps/maze] [--png out/maze.png] [--speed 0.3]
  [--real-time-factor 1.0] [--profile omni|report] [--timeout 900]
  [--odom-mode encoders_imu|encoders|ground_truth]
--save writes PATH.pgm / PATH.yaml with map_saver; --png draws the map with the true walls.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from omni_eval.procs import ProcessGroup, free_port, ros_env, wait_for_master

REPO = Path(__file__).resolve().parents[1]


def draw(png: Path, data, resolution, origin, boxes) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    from matplotlib.patches import Rectangle
    img = np.full(data.shape, 0.6)
    img[data == 0], img[data == 100] = 1.0, 0.0
    h, w = data.shape
    fig, ax = plt.subplots(figsize=(8, 8))
    ax.imshow(img, cmap="gray", origin="lower", vmin=0, vmax=1,
              extent=(origin[0], origin[0] + w * resolution, origin[1], origin[1] + h * resolution))
    for b in boxes:
        c, s = np.cos(b.yaw), np.sin(b.yaw)
        corner = (b.x - c * b.hx + s * b.hy, b.y - s * b.hx - c * b.hy)
        ax.add_patch(Rectangle(corner, 2 * b.hx, 2 * b.hy, angle=np.degrees(b.yaw),
                               fill=False, edgecolor="red", linewidth=0.6))
    ax.set_xlim(-4.5, 6.5)
    ax.set_ylim(-1.5, 9.0)
    ax.set_title("SLAM map (grey) and the true walls of maze.world (red)")
    png.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(png, dpi=120)


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--save", type=Path)
    ap.add_argument("--png", type=Path)
    ap.add_argument("--speed", type=float, default=0.3)
    ap.add_argument("--real-time-factor", type=float, default=1.0)
    ap.add_argument("--profile", default="omni")
    ap.add_argument("--odom-mode", default="encoders_imu",
                    choices=("encoders_imu", "encoders", "ground_truth"))
    ap.add_argument("--timeout", type=float, default=900.0)
    ap.add_argument("--pairs", type=Path, help="save (truth x, y, SLAM x, y) samples (.npy)")
    ns = ap.parse_args()
    port = free_port()
    env = ros_env(port, tempfile.mkdtemp(prefix="slam_maze_"))
    os.environ.update(env)
    with ProcessGroup() as group:
        log = open(Path(env["ROS_HOME"]) / "launch.log", "w")
        launch = group.start(
            ["roslaunch", "-p", str(port), str(REPO / "launch" / "mapping.launch"),
             f"max_speed:={ns.speed}", f"real_time_factor:={ns.real_time_factor}",
             f"profile:={ns.profile}", f"odom_mode:={ns.odom_mode}"], env=env, stdout=log,
            stderr=subprocess.STDOUT)
        return run(ns, launch)


def run(ns, launch) -> int:
    import rospy
    from nav_msgs.srv import GetMap

    from omni_common.conversions import grid_from_msg
    from omni_eval.map_metrics import map_figures, wall_boxes
    from omni_eval.mapping_ros import MappingRecorder
    wait_for_master(os.environ["ROS_MASTER_URI"], 60.0, launch, param="/use_sim_time")
    rospy.init_node("slam_maze_bench", disable_signals=True)
    rec = MappingRecorder()
    t0, sim0 = time.monotonic(), None
    while sim0 is None or sim0 == 0.0:
        time.sleep(0.5)
        sim0 = rospy.get_time()
    if not rec.wait_done(ns.timeout):
        print(json.dumps({"error": "tour not done", "timeout_s": ns.timeout}))
        return 1
    rospy.sleep(3.0)  # the last map update
    msg = rospy.ServiceProxy("/dynamic_map", GetMap)().map
    data, res, origin = grid_from_msg(msg)
    boxes = wall_boxes(REPO / "worlds" / "maze.world")
    out = {**map_figures(data, res, origin, boxes), **rec.figures()}
    out.update(sim_s=round(rospy.get_time() - sim0, 1), wall_s=round(time.monotonic() - t0, 1),
               load_avg=round(os.getloadavg()[0], 2), profile=ns.profile, speed=ns.speed,
               odom_mode=ns.odom_mode)
    if ns.save:
        subprocess.run([sys.executable, str(REPO / "omni_slam" / "nodes" / "map_saver"), "-f",
                        str(ns.save)], check=True, timeout=60)
    if ns.png:
        draw(ns.png, data, res, origin, boxes)
    if ns.pairs:
        import numpy as np
        np.save(ns.pairs, np.array(rec.pairs))
    print(json.dumps({k: round(v, 4) if isinstance(v, float) else v for k, v in out.items()}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
