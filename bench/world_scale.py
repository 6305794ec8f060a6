#!/usr/bin/env python3
"""How the mapping stack's costs grow with the world: frontier exploration of generated
warehouses of 10, 30, 60 and 100 m (omni_sim.warehouse, seed --seed).

Each size runs in a child process of its own, on a master of its own: the world is written to a
temporary folder, launch/mapping.launch driver:=explore runs on it at ``--rtf`` (the 100 m world
at 1x) from the world's spawn, with slam_gmapping's map extent (xmin .. ymax) set to the square
plus 1 m (the default +-20 m would not hold a 60 m world; gmapping's map grows to what it sees).
A run ends at "exploration complete", for the 100 m world after ``--limit-100`` s of sim time
from the first motion, or after ``--timeout`` s of wall time. Figures of a size:
- completed, sim_s: exploration complete, the sim time from the first motion to it (or to the
  end of the run); wall_s, rtf over the same window;
- cpu_per_sim_s (each process of the launch, by node name) and cpu_per_sim_s_total: CPU seconds
  (/proc/PID/stat) over the window from the first motion / its sim seconds (bench/stage_probe.py's
  StageProbe: start-up left out);
- rate_miss_pct: move_base's control cycles missed while a goal is active (a /cmd_vel gap
  longer than 1.5 periods misses round(gap hz) - 1; rate_misses, rate_cycles);
- map_update_ms (slam_gmapping: one map built and published), costmap_update_ms (move_base: the
  global costmap taking in a new map and its next update), plan_ms (move_base: one global plan),
  explore_step_ms (explore: one planning cycle): the mean wall time over the run, from the nodes'
  ``~timing`` topics (omni_common.timing_ros; "timing" holds every figure of them: n, mean, max,
  the mean of the last 20, the thread's CPU);
- explored_pct (share of the reachable free area the map knows free), wall_err_m (mean distance
  of the occupied cells to the true walls), path_m, contacts; the world's counts.
"growth": each figure of the largest size run / the smallest (null where the smallest is 0);
the same as a table on stderr. Progress goes to stderr every 10 s.

Prints ONE JSON line: {"sizes": [...], "growth": {...}, ...}.
Usage (a ROS shell, holding the machine lock):
    flock /work/heavy.lock nice python bench/world_scale.py [--sizes 10,30,60,100] [--rtf 1 | 60=2]
        [--seed 0] [--limit-100 900] [--timeout 7200]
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

from explore import last_json
from stage_probe import StageProbe, pct, rounded

from omni_eval.procs import ProcessGroup, free_port, ros_env, wait_for_master

REPO = Path(__file__).resolve().parents[1]
LIMITED = 100.0   # [m] worlds this large run for --limit-100 s of sim time, at 1x
MARGIN = 1.0      # [m] slam_gmapping's map beyond the square
TIMED = ("slam_gmapping", "move_base", "explore")
FIGURES = {  # figure: (node, timing name)
    "map_update_ms": ("slam_gmapping", "map_update"),
    "filter_update_ms": ("slam_gmapping", "filter_update"),
    "costmap_update_ms": ("move_base", "global_costmap/map_update"),
    "local_costmap_update_ms": ("move_base", "local_costmap/map_update"),
    "plan_ms": ("move_base", "plan"),
    "explore_step_ms": ("explore", "step"),
}
GROWTH = ("sim_s", "cpu_per_sim_s_total", "rate_miss_pct", *FIGURES)

LAUNCH = """<launch>
  <include file="{mapping}">
    <arg name="world" value="{world}"/>
    <arg name="driver" value="explore"/>
    <arg name="real_time_factor" value="{rtf}"/>
    <arg name="x" value="{x}"/>
    <arg name="y" value="{y}"/>
    <arg name="yaw" value="{yaw}"/>
  </include>
  <!-- after the include: these win over gmapping_omni.yaml's -->
{extent}
</launch>
"""


def slam_extent(size: float, spawn) -> dict:
    """xmin .. ymax [m] of the map frame (at the spawn, heading 0) covering the square."""
    half = size / 2.0 + MARGIN
    return {"xmin": -half - spawn[0], "xmax": half - spawn[0],
            "ymin": -half - spawn[1], "ymax": half - spawn[1]}


def write_launch(path: Path, world: dict, rtf: float) -> Path:
    spawn = (world["x"], world["y"], world["yaw"])
    extent = "\n".join(f'  <param name="/slam_gmapping/{k}" value="{v:.2f}"/>'
                       for k, v in slam_extent(world["size_m"], spawn).items())
    path.write_text(LAUNCH.format(mapping=REPO / "launch" / "mapping.launch",
                                  world=world["world"], rtf=rtf, x=spawn[0], y=spawn[1],
                                  yaw=spawn[2], extent=extent))
    return path


def run_size(ns) -> int:
    """One size (``--only-size``) in this process: prints its figures (JSON)."""
    from omni_sim.warehouse_sdf import write
    size = ns.only_size
    home = Path(tempfile.mkdtemp(prefix=f"world_scale_{size:g}_"))
    world = write(size, ns.seed, home / f"warehouse_{size:g}.world")
    rtf = 1.0 if size >= LIMITED else rtf_of(ns.rtf, size)
    launch = write_launch(home / "world_scale.launch", world, rtf)
    port = free_port()
    env = ros_env(port, str(home))
    os.environ.update(env)
    with ProcessGroup() as group, (home / "roslaunch.out").open("w") as log:
        proc = group.start(["roslaunch", "-p", str(port), str(launch)], env=env, stdout=log,
                           stderr=subprocess.STDOUT)
        try:
            wait_for_master(env["ROS_MASTER_URI"], 60.0, proc, param="/use_sim_time")
        except RuntimeError as err:
            print(json.dumps({"error": f"{err}; see {log.name}"}))
            return 1
        out = watch(ns, world, ns.limit_100 if size >= LIMITED else None)
    out.update(size_m=size, seed=ns.seed, rtf_requested=rtf, logs=str(home),
               world={k: world[k] for k in ("rooms", "doors", "shelves", "pillars", "x", "y")})
    print(json.dumps(rounded(out)))
    return 0


def watch(ns, world: dict, limit: float | None) -> dict:
    """Until exploration is complete, ``limit`` s of sim time after the first motion, or
    --timeout s of wall time: the run's figures."""
    import rospy
    from std_msgs.msg import String

    from omni_eval.ground_truth_ros import GroundTruthTrack
    rospy.init_node("world_scale", disable_signals=True)
    track = GroundTruthTrack(world["world"])
    state = {"progress": {}, "done": None, "timing": {}}

    def on_progress(msg):
        state["progress"] = json.loads(msg.data)
        if state["progress"].get("state") == "complete" and state["done"] is None:
            state["done"] = rospy.get_time()
    rospy.Subscriber("/explore/progress", String, on_progress, queue_size=5)
    for node in TIMED:
        rospy.Subscriber(f"/{node}/timing", String, lambda m, n=node: state["timing"].update(
            {n: json.loads(m.data)}), queue_size=5)
    probe = StageProbe(f"{world['size_m']:g} m", track, lambda p: (
        f"{p.get('explored_m2', 0):.1f} m^2 explored, {p.get('frontiers', 0)} frontiers left"),
        expect_sim=limit)
    wall0 = time.monotonic()
    while state["done"] is None and time.monotonic() - wall0 < ns.timeout:
        time.sleep(0.5)
        probe.tick(state["progress"])
        if limit and probe.start and rospy.get_time() - probe.start["sim"] >= limit:
            break
    window = probe.finish()
    timing = dict(state["timing"])  # as at the window's end
    start = probe.start["sim"] if probe.start else math.nan
    out = {"completed": state["done"] is not None,
           "sim_s": (state["done"] - start) if state["done"] is not None else window["sim_s"],
           "timed_out": state["done"] is None and not limit, "limit_sim_s": limit,
           **{k: window[k] for k in ("wall_s", "rtf", "cpu_per_sim_s", "cpu_per_sim_s_total",
                                     "rate_misses", "rate_cycles", "controller_frequency",
                                     "goal_active_s")},
           "rate_miss_pct": pct(window["rate_misses"], window["rate_cycles"]),
           **{k: timing.get(node, {}).get(name, {}).get("mean_ms")
              for k, (node, name) in FIGURES.items()},
           "timing": timing, "explore": state["progress"],
           **track.figures(since=start)}
    out.update(map_quality(world, track.walls))
    return out


def map_quality(world: dict, shapes) -> dict:
    """explored_pct (omni_eval.world_truth on the warehouse's own reachable raster) and the wall
    error of the map slam_gmapping serves now, in chunks (a 100 m map has ~10^5 wall cells)."""
    import numpy as np
    import rospy
    from nav_msgs.srv import GetMap

    from omni_common.conversions import grid_from_msg
    from omni_description.geometry import load_geometry
    from omni_eval.world_truth import map_figures, to_world
    from omni_sim.sdf_world import distance_to_walls
    from omni_sim.warehouse import generate
    rospy.sleep(3.0)  # the last map update
    data, res, origin = grid_from_msg(rospy.ServiceProxy("/dynamic_map", GetMap)().map)
    spawn = (world["x"], world["y"], world["yaw"])
    outline = load_geometry().outline()
    clearance = float(np.hypot(outline[:, 0], outline[:, 1]).max())
    region = generate(world["size_m"], np.random.default_rng(world["seed"])).reachable(clearance)
    free_only = np.where(data == 100, -1, data)  # the wall error below, in chunks
    out = map_figures(free_only, res, origin[:2], spawn, shapes, spawn[:2], clearance, region)
    oy, ox = np.nonzero(data == 100)
    cells = to_world(np.stack([origin[0] + (ox + 0.5) * res, origin[1] + (oy + 0.5) * res],
                              axis=1), spawn)
    err = np.concatenate([distance_to_walls(shapes, cells[i:i + 2000])
                          for i in range(0, len(cells), 2000)] or [np.full(1, np.inf)])
    return {"explored_pct": out["explored_pct"], "explored_m2": out["explored_m2"],
            "reachable_m2": out["reachable_m2"], "wall_err_m": float(err.mean()),
            "wall_err_p95_m": float(np.percentile(err, 95)), "occupied_cells": int(len(cells))}


def rtf_of(spec: str, size: float) -> float:
    """The real_time_factor of a size from --rtf: one factor ("2") or size=factor pairs
    ("10=1,60=2"; sizes not named run at 1)."""
    if "=" not in spec:
        return float(spec)
    pairs = dict(item.split("=") for item in spec.split(","))
    return float({float(k): v for k, v in pairs.items()}.get(size, 1.0))


def growth(sizes: list[dict]) -> dict:
    """Each figure of the largest size run / the smallest (None where not a number or 0)."""
    done = [s for s in sizes if "error" not in s]
    if len(done) < 2:
        return {}
    lo, hi = min(done, key=lambda s: s["size_m"]), max(done, key=lambda s: s["size_m"])
    out = {"from_m": lo["size_m"], "to_m": hi["size_m"]}
    for k in GROWTH:
        a, b = lo.get(k), hi.get(k)
        out[k] = round(b / a, 3) if isinstance(a, (int, float)) and isinstance(
            b, (int, float)) and a else None
    return out


def print_growth(sizes: list[dict], g: dict) -> None:
    done = sorted((s for s in sizes if "error" not in s), key=lambda s: s["size_m"])
    head = "figure".ljust(24) + "".join(f"{s['size_m']:>10g} m" for s in done) + "   growth"
    print(head, file=sys.stderr)
    for k in GROWTH:
        vals = "".join(f"{s.get(k):>12.4g}" if isinstance(s.get(k), (int, float)) else
                       f"{'-':>12}" for s in done)
        print(f"{k:<24}{vals}   {g.get(k) if g.get(k) is not None else '-'}", file=sys.stderr)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="10,30,60,100", help="side lengths [m], comma-separated")
    ap.add_argument("--rtf", default="1",
                    help="the simulator's real_time_factor: one for every size, or size=factor "
                         "pairs (10=1,60=2; others at 1); worlds of 100 m run at 1")
    ap.add_argument("--seed", type=int, default=0, help="omni_sim.warehouse's seed")
    ap.add_argument("--limit-100", type=float, default=900.0,
                    help="[s] sim time from the first motion for the 100 m world")
    ap.add_argument("--timeout", type=float, default=7200.0, help="[s] wall, per size")
    ap.add_argument("--only-size", type=float, help=argparse.SUPPRESS)
    ns = ap.parse_args(argv)
    if ns.only_size:
        return run_size(ns)
    sizes = []
    for size in (float(s) for s in ns.sizes.split(",")):
        print(f"[world_scale] {size:g} m: starting", file=sys.stderr, flush=True)
        wall0 = time.monotonic()
        fig = last_json([sys.executable, __file__, "--only-size", str(size), "--seed",
                         str(ns.seed), "--rtf", str(ns.rtf), "--limit-100", str(ns.limit_100),
                         "--timeout", str(ns.timeout)], f"{size:g} m run")
        fig.setdefault("size_m", size)
        print(f"[world_scale] {size:g} m: {'FAILED' if 'error' in fig else 'done'} in "
              f"{time.monotonic() - wall0:.0f} s wall", file=sys.stderr, flush=True)
        sizes.append(fig)
    g = growth(sizes)
    print_growth(sizes, g)
    print(json.dumps({"sizes": sizes, "growth": g, "seed": ns.seed, "rtf": ns.rtf}))
    return 0 if all("error" not in s for s in sizes) else 1


if __name__ == "__main__":
    sys.exit(main())
