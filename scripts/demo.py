#!/usr/bin/env python3
"""The main job of the workspace, headless: `make demo`.

1. map:    maps the maze by frontier exploration (launch/mapping.launch driver:=explore: sim,
           encoder+IMU odometry, slam_gmapping, move_base, explore), or with the hand-written
           tour (--mapper tour); saves maps/maze.pgm/.yaml with map_saver, writes
           out/demo/map_explore.png (or map_tour.png: the map over the true walls, the path
           driven) and prints the map's figures (bench/explore.py --only does this stage).
2. patrol: starts launch/navigation.launch on the saved map (AMCL, move_base, omni profile) and
           navigation_sm with worlds/maze.waypoints.yaml, publishes "waypoint" on
           /state_control, patrols every waypoint once, prints reached / skipped / time /
           minimum clearance (ground truth) and writes out/demo/patrol.png.
Every stage prints a progress line at least every 10 s.
`--stage drive` instead drives a short omni pattern in the maze and prints what the robot did.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from omni_eval.procs import ProcessGroup, free_port, wait_for_master

ROOT = Path(__file__).resolve().parents[1]
MAP = ROOT / 'maps' / 'maze'
WAYPOINTS = ROOT / 'worlds' / 'maze.waypoints.yaml'
WORLD = ROOT / 'worlds' / 'maze.world'


class Launch:
    """A roslaunch on its own master port (this process joins it); ``stop`` ends it and every
    process started with ``start``, as does SIGTERM or the end of this process."""

    def __init__(self, launch_file: Path, *args: str, log: Path):
        self.group = ProcessGroup().__enter__()
        self.port = free_port()
        os.environ['ROS_MASTER_URI'] = f'http://localhost:{self.port}'
        log.parent.mkdir(parents=True, exist_ok=True)
        proc = self.group.start(['roslaunch', '-p', str(self.port), str(launch_file), *args],
                                stdout=log.open('w'), stderr=subprocess.STDOUT)
        try:
            # this process joins on sim time: /use_sim_time must be set before init_node
            wait_for_master(os.environ['ROS_MASTER_URI'], 60.0, proc, param='/use_sim_time')
        except RuntimeError as err:
            self.stop()
            raise RuntimeError(f'roslaunch {launch_file.name} did not start ({err}); '
                               f'see {log}') from None

    def start(self, cmd, log: Path):
        return self.group.start(cmd, stdout=log.open('w'), stderr=subprocess.STDOUT)

    def stop(self):
        self.group.__exit__(None, None, None)


def stage_drive(out: Path) -> int:
    import rospy
    from geometry_msgs.msg import Twist

    from omni_common.se2 import wrap_angle
    from omni_eval.ground_truth_ros import GroundTruthTrack
    launch = Launch(ROOT / 'launch' / 'sim.launch', 'x:=2.0', 'y:=3.0', log=out / 'drive.log')
    try:
        rospy.init_node('demo_drive', anonymous=True, disable_signals=True)
        track = GroundTruthTrack(WORLD)
        pub = rospy.Publisher('/cmd_vel', Twist, queue_size=1)
        while not len(track.poses()):
            rospy.sleep(0.1)
        pattern = [('forward 0.3 m/s', 0.3, 0.0, 0.0), ('left 0.3 m/s', 0.0, 0.3, 0.0),
                   ('diagonal back-right', -0.212, -0.212, 0.0), ('rotate 1 rad/s', 0, 0, 1.0)]
        rate = rospy.Rate(20)
        for name, vx, vy, wz in pattern:
            rospy.sleep(0.5)
            x0, y0, th0 = track.poses()[-1, 1:4]
            t_end = rospy.Time.now() + rospy.Duration(2.0)
            cmd = Twist()
            cmd.linear.x, cmd.linear.y, cmd.angular.z = vx, vy, wz
            while rospy.Time.now() < t_end:
                pub.publish(cmd)
                rate.sleep()
            pub.publish(Twist())
            rospy.sleep(0.5)
            x1, y1, th1 = track.poses()[-1, 1:4]
            print(f'demo: {name:22s} for 2 s: moved dx {x1 - x0:+.3f} m, dy {y1 - y0:+.3f} m, '
                  f'turned {math.degrees(wrap_angle(th1 - th0)):+.1f} deg')
        return 0
    finally:
        launch.stop()


def stage_map(out: Path, rtf: float, mapper: str) -> int:
    how = "by frontier exploration" if mapper == "explore" else "with the tour"
    print(f'demo: mapping the maze {how} (slam_gmapping), then map_saver -> maps/maze',
          flush=True)
    cmd = [sys.executable, str(ROOT / 'bench' / 'explore.py'), 'maze', '--only', mapper,
           '--save', str(MAP), '--png', str(out / 'map.png'), '--real-time-factor', str(rtf)]
    # the bench prints a progress line to stderr every 10 s: passed through
    with ProcessGroup() as group:
        proc = group.start(cmd, stdout=subprocess.PIPE, text=True)
        stdout, _ = proc.communicate()
    line = stdout.strip().splitlines()[-1] if stdout.strip() else '{}'
    figures = json.loads(line)
    if proc.returncode != 0 or 'error' in figures:
        print(f'demo: mapping failed: {line}')
        return 1
    print(f'demo: map saved to {MAP}.pgm/.yaml, figure {out / f"map_{mapper}.png"}')
    print(f'demo: {mapper}: {figures["explored_pct"]:.1f} % of the reachable free area mapped, '
          f'mean wall error {figures["wall_err_m"]:.3f} m, {figures["time_s"]:.0f} s sim time, '
          f'{figures["path_m"]:.1f} m driven, {figures["contacts"]} contacts (minimum '
          f'clearance {figures["min_clearance_m"]:.3f} m)')
    return 0


def stage_patrol(out: Path, rtf: float, timeout: float) -> int:
    import rospy
    from std_msgs.msg import String

    from omni_eval.ground_truth_ros import GroundTruthTrack
    print(f'demo: navigation on {MAP}.yaml (omni profile), patrolling {WAYPOINTS.name} once')
    launch = Launch(ROOT / 'launch' / 'navigation.launch', f'map:={MAP}.yaml',
                    f'real_time_factor:={rtf}', log=out / 'navigation.log')
    try:
        rospy.init_node('demo_patrol', anonymous=True, disable_signals=True)
        track = GroundTruthTrack(WORLD)
        launch.start(['rosrun', 'omni_navigation', 'navigation_sm', f'_waypoints:={WAYPOINTS}',
                      '_loop:=false'], log=out / 'navigation_sm.log')
        progress = {}
        rospy.Subscriber('/navigation_sm/current_waypoint', String,
                         lambda m: progress.update(json.loads(m.data)), queue_size=10)
        control = rospy.Publisher('/state_control', String, queue_size=1, latch=True)
        rospy.wait_for_service('/move_base/make_plan', timeout=120.0)
        while not progress:
            time.sleep(0.2)
        rospy.sleep(3.0)  # AMCL settles on the initial pose
        t0, wall0 = rospy.get_time(), time.monotonic()
        control.publish(String(data='waypoint'))
        last, printed = None, time.monotonic()
        while not patrol_done(progress):
            if time.monotonic() - wall0 > timeout:
                print(f'demo: patrol timed out after {timeout:.0f} s: {progress}')
                return 1
            now = (progress.get('index'), progress.get('event'))
            wp = progress.get('waypoint') or {}
            where = (f'waypoint {progress.get("index", 0) + 1}/{progress.get("total")} '
                     f'({wp.get("x")}, {wp.get("y")})')
            if now != last:
                last, printed = now, time.monotonic()
                print(f'demo:   {where}: {progress.get("event")} '
                      f'{progress.get("reason", "")}'.rstrip(), flush=True)
            elif time.monotonic() - printed >= 10.0:
                printed = time.monotonic()
                print(f'demo:   {where}: under way, {rospy.get_time() - t0:.0f} s sim, '
                      f'{track.length():.1f} m driven', flush=True)
            time.sleep(0.2)
        sim_s = rospy.get_time() - t0
        print(f'demo: patrol done: reached {progress["reached"]}, skipped {progress["skipped"]} '
              f'of {progress["total"]}, {sim_s:.0f} s sim time ({time.monotonic() - wall0:.0f} s '
              f'wall), {track.length():.1f} m driven, minimum clearance to the walls '
              f'{track.min_clearance:.3f} m')
        draw_patrol(out / 'patrol.png', track)
        print(f'demo: figure {out / "patrol.png"}')
        return 0 if progress['skipped'] == 0 else 1
    finally:
        launch.stop()


def patrol_done(progress: dict) -> bool:
    """Every waypoint reached or skipped once, no goal active (navigation_sm back in IDLE)."""
    done = progress.get('reached', 0) + progress.get('skipped', 0)
    return done >= progress.get('total', 1) and not progress.get('goal_active', True)


def draw_patrol(png: Path, track) -> None:
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    import yaml

    from omni_slam.io.map_files import load_map
    grid = load_map(f'{MAP}.yaml')
    h, w = grid.data.shape
    img = np.where(grid.data == 100, 0.0, np.where(grid.data == 0, 1.0, 0.6))
    fig, ax = plt.subplots(figsize=(8, 8))
    ox, oy = grid.origin[0], grid.origin[1]
    ax.imshow(img, cmap='gray', origin='lower', vmin=0, vmax=1,
              extent=(ox, ox + w * grid.resolution, oy, oy + h * grid.resolution))
    path = track.poses()[:, 1:3]
    ax.plot(path[:, 0], path[:, 1], '-', color='tab:blue', lw=1.2, label='path driven (truth)')
    wps = yaml.safe_load(WAYPOINTS.read_text())['waypoints']
    for i, p in enumerate(wps):
        ax.plot(p['x'], p['y'], 'o', color='tab:red')
        ax.annotate(str(i + 1), (p['x'], p['y']), textcoords='offset points', xytext=(5, 5))
    ax.set_xlim(-4.5, 6.5)
    ax.set_ylim(-1.5, 9.0)
    ax.legend(loc='lower right')
    ax.set_title('Patrol of maze.waypoints.yaml on the SLAM map')
    fig.savefig(png, dpi=110)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--stage', choices=['all', 'map', 'patrol', 'drive'], default='all')
    parser.add_argument('--out', type=Path, default=ROOT / 'out' / 'demo',
                        help='folder for logs and figures (default out/demo)')
    parser.add_argument('--mapper', choices=['explore', 'tour'], default='explore',
                        help='how the map stage drives (default: frontier exploration)')
    parser.add_argument('--real-time-factor', type=float, default=2.0,
                        help='sim speed against the wall clock (default 2; 1: real time)')
    parser.add_argument('--patrol-timeout', type=float, default=1200.0, help='[s] wall time')
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    t0 = time.time()
    if args.stage == 'drive':
        rc = stage_drive(args.out)
    else:
        rc = 0
        if args.stage in ('all', 'map'):
            rc = stage_map(args.out, args.real_time_factor, args.mapper)
        if rc == 0 and args.stage in ('all', 'patrol'):
            rc = stage_patrol(args.out, args.real_time_factor, args.patrol_timeout)
    print(f'demo: {"done" if rc == 0 else "FAILED"} in {time.time() - t0:.0f} s '
          f'(logs in {args.out})')
    return rc


if __name__ == '__main__':
    sys.exit(main())
