#!/usr/bin/env python3
"""Map a world by frontier exploration (launch/mapping.launch driver:=explore) and judge it on
the world's SDF; the same for the hand-written tour where the world has one (worlds/NAME.tour.yaml,
driven from the world's default spawn, which tours are written for).

Prints ONE JSON line: explored_pct (share of the reachable free area known free; target >= 95),
wall_err_m (mean distance of the occupied cells to the true walls; <= 0.03), time_s (sim seconds
from the first motion to "exploration complete"), path_m (ground truth), contacts (times the
robot's outline touched a wall; 0), min_clearance_m, unknown_speed_excess_mps (how much faster
than the UnknownSpeed critic allows the robot really drove towards space its local costmap had not
seen; <= 0), and more; "tour": {...} with the same figures, and "time_ratio" = explore time /
tour time (target <= 1.5); cpu_s: CPU seconds of each node over the run, sim_s its sim time.
Usage (from the repo root, after ``source scripts/env.sh``):
  .venv/bin/python bench/explore.py WORLD [--x X --y Y --yaw YAW] [--real-time-factor 2]
      [--timeout 1200] [--no-tour] [--png out/explore.png] [--save maps/NAME]
      [--only explore|tour] [--bag out/run.bag] [--logs DIR]
WORLD is a file or a name in worlds/ (maze, kitchen1; default maze). Progress goes to stderr
every 10 s.
--save writes the explored map with map_saver (with --only tour: the tour's map); --png draws
each run's map over the true walls with the path driven (PNG_explore.png, PNG_tour.png).
--bag records each run with rosbag (BAG_explore.bag, BAG_tour.bag: /scan /tf /tf_static /odom,
what slam_replay needs, /ground_truth/odom, and the drive: /cmd_vel, the wheel commands, the
joint states) to replay the SLAM offline and to compare the odometry with the truth.
--logs puts each run's ROS_HOME (roslaunch.out, the nodes' logs) in DIR/MODE (default: a
temporary folder).
"""
from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from omni_eval.procs import ProcessGroup, cpu_seconds, free_port, ros_env, wait_for_master

REPO = Path(__file__).resolve().parents[1]
PROGRESS_EVERY = 10.0  # [s] wall


def world_path(name: str) -> Path:
    p = Path(name)
    if p.exists():
        return p.resolve()
    p = REPO / "worlds" / f"{name}.world"
    if not p.exists():
        raise SystemExit(f"no such world: {name} (a file, or one of "
                         f"{', '.join(w.stem for w in (REPO / 'worlds').glob('*.world'))})")
    return p


def run_one(ns, make_probe=None) -> int:
    """One run (``--only explore|tour``), in its own process: prints its figures (JSON).
    ``make_probe(track)``, if given, makes an object watching the run beside ``watch`` (after
    rospy.init_node): its ``tick(progress)`` is called every loop instead of the progress line,
    its ``finish()`` when the run is done; what that returns goes in the figures as "window"."""
    world = world_path(ns.world)
    mode = ns.only
    spawn = (ns.x, ns.y, ns.yaw) if mode == "explore" else (0.0, 0.0, 0.0)
    args = [f"world:={world}", f"driver:={mode}", f"real_time_factor:={ns.real_time_factor}",
            f"x:={spawn[0]}", f"y:={spawn[1]}", f"yaw:={spawn[2]}"]
    if mode == "tour":
        args += [f"tour:={world.with_suffix('.tour.yaml')}", f"max_speed:={ns.tour_speed}"]
    port = free_port()
    home = Path(ns.logs) / mode if ns.logs else Path(tempfile.mkdtemp(prefix=f"explore_{mode}_"))
    home.mkdir(parents=True, exist_ok=True)
    env = ros_env(port, str(home))
    os.environ.update(env)
    log = Path(env["ROS_HOME"]) / "roslaunch.out"
    with ProcessGroup() as group, log.open("w") as out:
        launch = group.start(["roslaunch", "-p", str(port),
                              str(REPO / "launch" / "mapping.launch"), *args], env=env,
                             stdout=out, stderr=subprocess.STDOUT)
        try:
            wait_for_master(env["ROS_MASTER_URI"], 60.0, launch, param="/use_sim_time")
        except RuntimeError as err:
            print(json.dumps({"error": f"{err}; see {log}"}))
            return 1
        if ns.bag:
            bag = Path(ns.bag).with_name(f"{Path(ns.bag).stem}_{mode}.bag").resolve()
            bag.parent.mkdir(parents=True, exist_ok=True)
            group.start(["rosbag", "record", "-O", str(bag), "__name:=explore_bench_record",
                         "/scan", "/tf", "/tf_static", "/odom", "/ground_truth/odom",
                         "/omni_car/joint_states", "/cmd_vel", "-e",
                         "/omni_car/.*_joint_velocity_controller/command"],
                        env=env, stdout=out, stderr=subprocess.STDOUT)
        return watch(ns, mode, world, spawn, log, make_probe)


def watch(ns, mode, world, spawn, log, make_probe=None) -> int:
    import numpy as np
    import rospy
    from nav_msgs.srv import GetMap
    from std_msgs.msg import Bool, String

    from omni_common.conversions import grid_from_msg
    from omni_description.geometry import load_geometry
    from omni_eval.ground_truth_ros import GroundTruthTrack
    from omni_eval.world_truth import map_figures, reachable_region
    rospy.init_node(f"explore_bench_{mode}", disable_signals=True)
    track = GroundTruthTrack(world)
    state = {"done": None, "progress": {}}

    def on_progress(msg):
        state["progress"] = json.loads(msg.data)
        if state["progress"].get("state") == "complete" and state["done"] is None:
            state["done"] = rospy.get_time()

    def on_tour(msg):
        if msg.data and state["done"] is None:
            state["done"] = rospy.get_time()
    if mode == "explore":
        rospy.Subscriber("/explore/progress", String, on_progress, queue_size=5)
    else:
        rospy.Subscriber("/tour/done", Bool, on_tour, queue_size=1)
    approach = watch_unknown(track) if mode == "explore" else None
    probe = make_probe(track) if make_probe else None
    shapes = track.walls
    outline = load_geometry().outline()
    clearance = float(np.hypot(outline[:, 0], outline[:, 1]).max())  # any heading fits
    region = reachable_region(shapes, spawn[:2], clearance)
    t0, last = time.monotonic(), time.monotonic()
    while state["done"] is None:
        time.sleep(0.5)
        sim = rospy.get_time()
        if time.monotonic() - t0 > ns.timeout:
            print(json.dumps({"error": f"{mode} not done", "timeout_s": ns.timeout,
                              "sim_s": sim, **state["progress"]}))
            return 1
        if probe is not None:
            probe.tick(state["progress"])
        elif time.monotonic() - last >= PROGRESS_EVERY:
            last = time.monotonic()
            p = state["progress"]
            extra = (f", {p.get('explored_m2', 0):.1f} m^2 explored, {p.get('frontiers', 0)} "
                     f"frontiers left" if p else "")
            print(f"[{mode}] {time.monotonic() - t0:.0f} s wall, {sim:.0f} s sim, "
                  f"{track.length():.1f} m driven{extra}", file=sys.stderr, flush=True)
    window = probe.finish() if probe is not None else None
    rospy.sleep(3.0)  # the last map update
    msg = rospy.ServiceProxy("/dynamic_map", GetMap)().map
    data, res, origin = grid_from_msg(msg)
    poses = track.poses()
    moving = poses[poses[:, 4] > 0.02, 0]
    start = float(moving[0]) if len(moving) else state["done"]
    out = {**map_figures(data, res, origin[:2], spawn, shapes, spawn[:2], clearance, region),
           **track.figures(since=start), "time_s": state["done"] - start,
           "wall_s": time.monotonic() - t0}
    if mode == "explore":
        out.update({k: state["progress"].get(k) for k in ("goals", "not_cleared",
                                                          "open_approaches", "elapsed_s")})
        out.update(approach.figures())
    out["cpu_s"] = node_cpu(["/omni_sim", "/slam_gmapping", "/move_base", "/explore", "/tour",
                             "/omni_odometry", "/robot_state_publisher", "/omni_ik"])
    out["sim_s"] = rospy.get_time()
    if window is not None:
        out["window"] = window
    if ns.save:
        subprocess.run([sys.executable, str(REPO / "omni_slam" / "nodes" / "map_saver"), "-f",
                        str(ns.save)], check=True, timeout=60)
    if ns.png:
        draw(Path(ns.png).with_name(f"{Path(ns.png).stem}_{mode}.png"), data, res, origin,
             spawn, shapes, {"path (truth)": poses})
    print(json.dumps(out))
    return 0


def node_cpu(names) -> dict:
    """CPU seconds (user + system) each node's process has used so far (local nodes only)."""
    import xmlrpc.client

    import rosgraph
    import rosnode
    out = {}
    for name in names:
        try:
            uri = rosnode.get_api_uri(rosgraph.Master("/explore_bench"), name)
            pid = xmlrpc.client.ServerProxy(uri).getPid("/explore_bench")[2]
            out[name.strip("/")] = round(cpu_seconds(pid), 1)
        except Exception:  # noqa: BLE001 - node gone or not on this machine: no figure
            continue
    return out


def watch_unknown(track):
    """The robot's approach speed to unknown space in move_base's local costmap, against the
    UnknownSpeed critic's limit (built from move_base's DWAPlannerROS parameters)."""
    from omni_common.params import from_mapping
    from omni_eval.ground_truth_ros import approach_of_move_base
    from omni_navigation.dwa import ALIASES, DWAParams
    from omni_navigation.local_planner.critics import make_critics
    try:
        return approach_of_move_base(track, lambda d: make_critics(
            ["UnknownSpeed"], from_mapping(DWAParams, d, ALIASES))[0].limit)
    except RuntimeError as e:
        raise SystemExit(str(e)) from None


def draw(png: Path, data, res, origin, spawn, shapes, paths: dict, waypoints=()) -> None:
    """The map (OccupancyGrid order, its frame at ``spawn`` in the world) over the true walls,
    each path of ``paths`` (label: (n, >= 3) t, x, y, ... in the world) and the ``waypoints``
    ((x, y) in the world), numbered from 1."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    from matplotlib.transforms import Affine2D

    from omni_sim.sdf_world import Rect
    img = np.where(data == 100, 0.0, np.where(data == 0, 1.0, 0.7))
    h, w = data.shape
    fig, ax = plt.subplots(figsize=(9, 8))
    placed = Affine2D().rotate(spawn[2]).translate(spawn[0], spawn[1]) + ax.transData
    ax.imshow(img, cmap="gray", origin="lower", vmin=0, vmax=1, interpolation="nearest",
              extent=(origin[0], origin[0] + w * res, origin[1], origin[1] + h * res),
              transform=placed)
    lo = np.min([s.corners().min(axis=0) for s in shapes if isinstance(s, Rect)], axis=0)
    hi = np.max([s.corners().max(axis=0) for s in shapes if isinstance(s, Rect)], axis=0)
    for s in shapes:
        if isinstance(s, Rect):
            c = np.vstack([s.corners(), s.corners()[:1]])
            ax.plot(c[:, 0], c[:, 1], "r-", lw=0.6)
    for (label, poses), color in zip(paths.items(), ("tab:blue", "tab:orange", "tab:green"),
                                     strict=False):
        if len(poses):
            ax.plot(poses[:, 1], poses[:, 2], "-", color=color, lw=1.0, label=label)
    for i, (x, y) in enumerate(waypoints, 1):
        ax.plot(x, y, "o", color="tab:red")
        ax.annotate(str(i), (x, y), textcoords="offset points", xytext=(5, 5))
    if any(len(poses) for poses in paths.values()):
        ax.legend(loc="lower right")
    ax.set_xlim(lo[0] - 1.0, hi[0] + 1.0)
    ax.set_ylim(lo[1] - 1.0, hi[1] + 1.0)
    ax.set_aspect("equal")
    ax.set_title(f"{png.stem}: SLAM map (white free, black occupied), true walls (red)")
    png.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(png, dpi=110)


def child(ns, mode: str) -> dict:
    cmd = [sys.executable, __file__, ns.world, "--only", mode, "--x", str(ns.x), "--y",
           str(ns.y), "--yaw", str(ns.yaw), "--real-time-factor", str(ns.real_time_factor),
           "--timeout", str(ns.timeout), "--tour-speed", str(ns.tour_speed)]
    if ns.png:
        cmd += ["--png", str(ns.png)]
    if ns.save and mode == "explore":
        cmd += ["--save", str(ns.save)]
    if ns.bag:
        cmd += ["--bag", str(ns.bag)]
    if ns.logs:
        cmd += ["--logs", str(ns.logs)]
    return last_json(cmd, f"{mode} run")


def last_json(cmd, what: str) -> dict:
    """Run ``cmd`` (stderr passed through) and return the JSON of its last stdout line."""
    with ProcessGroup() as group:
        proc = group.start(cmd, stdout=subprocess.PIPE, text=True)
        stdout, _ = proc.communicate()
    lines = stdout.strip().splitlines()
    try:
        return json.loads(lines[-1]) if lines else {"error": f"{what} failed ({proc.returncode})"}
    except json.JSONDecodeError:
        return {"error": f"{what} failed ({proc.returncode}): {lines[-1][:200]}"}


def rounded(d: dict) -> dict:
    return {k: (round(v, 4) if isinstance(v, float) and math.isfinite(v) else v)
            for k, v in d.items()}


def arg_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("world", nargs="?", default="maze", help="default: maze (make bench)")
    ap.add_argument("--x", type=float, default=0.0)
    ap.add_argument("--y", type=float, default=0.0)
    ap.add_argument("--yaw", type=float, default=0.0)
    ap.add_argument("--real-time-factor", type=float, default=2.0)
    ap.add_argument("--timeout", type=float, default=1200.0, help="[s] wall, per run")
    ap.add_argument("--tour-speed", type=float, default=0.3, help="[m/s] as make demo's")
    ap.add_argument("--no-tour", action="store_true")
    ap.add_argument("--png", type=Path, help="write PNG_explore.png (and PNG_tour.png)")
    ap.add_argument("--save", type=Path, help="map_saver -f SAVE after exploring")
    ap.add_argument("--bag", type=Path, help="record BAG_explore.bag (and BAG_tour.bag)")
    ap.add_argument("--only", choices=["explore", "tour"],
                    help="one run in this process; prints its own figures")
    ap.add_argument("--logs", type=Path, help="ROS_HOME of each run: LOGS/explore, LOGS/tour")
    return ap


def main() -> int:
    ns = arg_parser().parse_args()
    if ns.only:
        return run_one(ns)
    out = rounded(child(ns, "explore"))
    out.update(world=world_path(ns.world).stem, spawn=[ns.x, ns.y, ns.yaw],
               real_time_factor=ns.real_time_factor)
    tour = world_path(ns.world).with_suffix(".tour.yaml")
    if tour.exists() and not ns.no_tour:
        out["tour"] = rounded(child(ns, "tour"))
        if "time_s" in out and "time_s" in out["tour"]:
            out["time_ratio"] = round(out["time_s"] / out["tour"]["time_s"], 3)
    print(json.dumps(out))
    return 0 if "error" not in out else 1


if __name__ == "__main__":
    sys.exit(main())
