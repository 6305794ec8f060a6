"""Soak: the maze patrol for one hour of sim time, nothing lost on the way.

launch/navigation.launch (sim at ``--rtf``, AMCL, move_base, omni profile, maps/maze.yaml) and
navigation_sm on worlds/maze.waypoints.yaml with ``~loop`` true run on a master of their own; a
client (this script with --client) starts the patrol ("waypoint" on /state_control) and watches
until ``--sim-hours`` of sim time have passed. It prints one JSON line:
- waypoints reached and skipped (navigation_sm's counts), laps, the skip reasons;
- contacts: ground-truth episodes with the robot's real outline touching a wall (clearance
  <= 0), and the minimum clearance [m];
- localisation error of /amcl_pose against the ground truth at the pose's stamp (the map frame
  is the world frame in the maze), max and mean [m] and the max heading error [deg];
- each node's resident memory (VmRSS) [MB] at the start of the patrol, after a warm-up of
  ``--warmup`` sim seconds (first plans, numba's compiled kernels, tf caches filled) and at the
  end, and the growth from the warm-up to the end (what a leak would show);
- whether the nodes kept up at that real-time factor: the achieved factor (sim s / wall s), the
  /cmd_vel rate in sim time against move_base's controller_frequency (a loop that cannot keep
  up sends fewer commands per sim second), and the share of scans AMCL answered with a pose
  (it updates only after update_min_d / update_min_a of motion, so below 1 when it keeps up).
A progress line (sim time, rate, ETA, counts) goes to stderr every minute of wall time.

Usage (a ROS shell, holding the machine lock):
    flock /work/heavy.lock python bench/soak.py [--rtf 2] [--sim-hours 1]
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
from collections import deque
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
NODES = ("/omni_sim", "/omni_ik", "/omni_odometry", "/robot_state_publisher", "/map_server",
         "/amcl", "/move_base", "/navigation_sm")


def rss_mb(pid: int) -> float | None:
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    except OSError:
        return None
    return None


class Watch:
    """What the client accumulates from the topics (callbacks run on rospy's threads)."""

    def __init__(self, walls, outline):
        self.walls, self.outline = walls, outline
        self.truth = deque(maxlen=400)          # (t, x, y, yaw), 4 s at 100 Hz
        self.clearance_min = math.inf
        self.in_contact = False
        self.contacts = []                      # (t, x, y) where a contact began
        self.loc_err = []                       # [m]
        self.yaw_err_max = 0.0                  # [rad]
        self.progress = {}
        self.cmd_count = 0
        self.scan_count = 0
        self.pose_count = 0
        self._n = 0

    def on_truth(self, msg):
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        yaw = math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y ** 2 + q.z ** 2))
        t = msg.header.stamp.to_sec()
        self.truth.append((t, p.x, p.y, yaw))
        self._n += 1
        if self._n % 5:                         # clearance at 20 Hz
            return
        from omni_sim.sdf_world import outline_clearance
        clear = outline_clearance(self.walls, self.outline, (p.x, p.y, yaw))
        self.clearance_min = min(self.clearance_min, clear)
        if clear <= 0.0 and not self.in_contact:
            self.contacts.append((round(t, 1), round(p.x, 2), round(p.y, 2)))
        self.in_contact = clear <= 0.0

    def on_amcl(self, msg):
        from omni_common.se2 import wrap_angle
        self.pose_count += 1
        t = msg.header.stamp.to_sec()
        near = min(self.truth, key=lambda s: abs(s[0] - t), default=None)
        if near is None or abs(near[0] - t) > 0.02:
            return
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        yaw = math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y ** 2 + q.z ** 2))
        self.loc_err.append(math.hypot(p.x - near[1], p.y - near[2]))
        self.yaw_err_max = max(self.yaw_err_max, abs(float(wrap_angle(yaw - near[3]))))

    def on_progress(self, msg):
        self.progress = json.loads(msg.data)


def node_memory(master_uri: str) -> dict:
    import xmlrpc.client
    master = xmlrpc.client.ServerProxy(master_uri)
    out = {}
    for name in NODES:
        try:
            _, _, uri = master.lookupNode("/soak", name)
            _, _, pid = xmlrpc.client.ServerProxy(uri).getPid("/soak")
            out[name] = rss_mb(int(pid))
        except (OSError, xmlrpc.client.Fault, ValueError):
            out[name] = None
    return out


def client(sim_seconds: float, warmup: float) -> None:
    import rospy
    from geometry_msgs.msg import PoseWithCovarianceStamped, Twist
    from nav_msgs.msg import Odometry
    from sensor_msgs.msg import LaserScan
    from std_msgs.msg import String

    from omni_description.geometry import load_geometry
    from omni_sim.sdf_world import load_world, world_footprints

    rospy.init_node("soak_client")
    watch = Watch(world_footprints(load_world(REPO / "worlds" / "maze.world")),
                  load_geometry().outline(0.02))
    rospy.Subscriber("/ground_truth/odom", Odometry, watch.on_truth, queue_size=100)
    rospy.Subscriber("/amcl_pose", PoseWithCovarianceStamped, watch.on_amcl, queue_size=20)
    rospy.Subscriber("/navigation_sm/current_waypoint", String, watch.on_progress,
                     queue_size=50)

    def count_cmd(_msg):
        watch.cmd_count += 1

    def count_scan(_msg):
        watch.scan_count += 1

    rospy.Subscriber("/cmd_vel", Twist, count_cmd, queue_size=50)
    rospy.Subscriber("/scan", LaserScan, count_scan, queue_size=20)
    import actionlib
    from move_base_msgs.msg import MoveBaseAction
    ac = actionlib.SimpleActionClient("move_base", MoveBaseAction)
    if not ac.wait_for_server(rospy.Duration(120.0)):
        raise SystemExit("soak: no move_base")
    rospy.sleep(3.0)
    start = node_memory(os.environ["ROS_MASTER_URI"])
    start_pub = rospy.Publisher("/state_control", String, queue_size=1, latch=True)
    start_pub.publish(String("waypoint"))
    t0, w0 = rospy.get_time(), time.monotonic()
    cmd0, scan0, pose0 = watch.cmd_count, watch.scan_count, watch.pose_count
    last_log = w0
    warm = None
    while not rospy.is_shutdown():
        elapsed = rospy.get_time() - t0
        if elapsed >= sim_seconds:
            break
        if warm is None and elapsed >= min(warmup, sim_seconds / 2):
            warm = node_memory(os.environ["ROS_MASTER_URI"])
        if time.monotonic() - last_log >= 60.0:
            last_log = time.monotonic()
            rate = elapsed / (last_log - w0)
            eta = (sim_seconds - elapsed) / max(rate, 1e-6) / 60.0
            pr = watch.progress
            print(f"soak: sim {elapsed:.0f}/{sim_seconds:.0f} s, {rate:.2f}x real time, "
                  f"ETA {eta:.1f} min, reached {pr.get('reached', 0)}, skipped "
                  f"{pr.get('skipped', 0)}, contacts {len(watch.contacts)}", file=sys.stderr,
                  flush=True)
        time.sleep(0.5)
    sim_s, wall_s = rospy.get_time() - t0, time.monotonic() - w0
    end = node_memory(os.environ["ROS_MASTER_URI"])
    pr, err = watch.progress, watch.loc_err
    scans = max(1, watch.scan_count - scan0)
    print(json.dumps({
        "sim_s": round(sim_s, 1), "wall_s": round(wall_s, 1),
        "achieved_rtf": round(sim_s / wall_s, 2),
        "reached": pr.get("reached", 0), "skipped": pr.get("skipped", 0),
        "laps": pr.get("lap", 0),
        "skipped_by_index": pr.get("skipped_by_index"),
        "contacts": len(watch.contacts), "contacts_at": watch.contacts[:10],
        "min_clearance_m": round(watch.clearance_min, 3),
        "loc_err_max_m": round(max(err), 3) if err else None,
        "loc_err_mean_m": round(sum(err) / len(err), 4) if err else None,
        "yaw_err_max_deg": round(math.degrees(watch.yaw_err_max), 2),
        "cmd_vel_hz_sim": round((watch.cmd_count - cmd0) / sim_s, 2),
        "amcl_poses_per_scan": round((watch.pose_count - pose0) / scans, 3),
        "memory_mb": {n: {"start": _r(start[n]), "warm": _r((warm or {}).get(n)),
                          "end": _r(end[n]), "growth_after_warmup": _growth(warm, end, n)}
                      for n in NODES},
    }), flush=True)


def _r(v):
    return None if v is None else round(v, 1)


def _growth(warm, end, name):
    a, b = (warm or {}).get(name), end.get(name)
    return None if a is None or b is None else round(b - a, 1)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--client", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--rtf", type=float, default=2.0, help="real-time factor of the sim")
    ap.add_argument("--sim-hours", type=float, default=1.0, help="sim time of the patrol [h]")
    ap.add_argument("--warmup", type=float, default=300.0,
                    help="sim seconds before the memory baseline of the growth")
    args = ap.parse_args()
    sim_seconds = args.sim_hours * 3600.0
    if args.client:
        return client(sim_seconds, args.warmup)
    from omni_eval.procs import ProcessGroup, free_port, ros_env
    if str(REPO) not in os.environ.get("ROS_PACKAGE_PATH", ""):
        raise SystemExit("run it in a ROS shell: source scripts/env.sh")
    port = free_port()
    home = Path(tempfile.mkdtemp(prefix="soak_"))
    env = ros_env(port, str(home))
    log_path = home / "launch.log"
    with ProcessGroup() as group, log_path.open("w") as log:
        group.start(["roslaunch", "-p", str(port), str(REPO / "launch" / "navigation.launch"),
                     f"real_time_factor:={args.rtf}", "seed:=1"], env=env, stdout=log,
                    stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)
        from omni_eval.procs import wait_for_master
        wait_for_master(env["ROS_MASTER_URI"], 60.0)
        group.start(["rosrun", "omni_navigation", "navigation_sm",
                     f"_waypoints:={REPO / 'worlds' / 'maze.waypoints.yaml'}", "_loop:=true"],
                    env=env, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)
        timeout = 300.0 + 2.0 * sim_seconds / max(min(args.rtf, 1e3), 0.1) + sim_seconds
        client_proc = group.start([sys.executable, __file__, "--client", "--sim-hours",
                                   str(args.sim_hours), "--warmup", str(args.warmup)], env=env,
                                  stdout=subprocess.PIPE, text=True)
        try:
            stdout, _ = client_proc.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            raise SystemExit(f"soak: the client did not finish in {timeout:.0f} s") from None
    lines = [ln for ln in stdout.splitlines() if ln.startswith("{")]
    if not lines:
        raise SystemExit(f"soak: the client failed; launch log: {log_path}")
    out = json.loads(lines[-1])
    import yaml
    mb = yaml.safe_load((REPO / "omni_navigation" / "config" / "omni" /
                         "move_base_params.yaml").read_text())
    out["controller_frequency"] = mb.get("controller_frequency")
    out["requested_rtf"] = args.rtf
    print(json.dumps(out))


if __name__ == "__main__":
    main()
