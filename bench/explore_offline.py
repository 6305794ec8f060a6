#!/usr/bin/env python3
"""The explore loop offline on generated warehouses (omni_sim.warehouse, seed --seed): the
explorer, a simulated lidar on the warehouse's raster and a robot driving the known map's
least-cost path at its speed (omni_navigation.explore.offline). No ROS, no simulator.

    python bench/explore_offline.py [--sizes 30,60] [--seed 0] [--max-sim 4000] [--png DIR]

A progress line per size (tqdm: simulated seconds, seen %, goals); one JSON line at the end:
per size ``completed``, ``sim_s``, ``seen_pct`` (known free cells of the cells the robot's
centre can reach, omni_sim's Warehouse.reachable), ``goals``, ``blacklisted`` (places where
max_failed_approaches failures are counted), ``alternations`` (offline.alternations: a goal
back within 1 m of one of the 6 before it, the one just before it more than 2 m away),
``seen_at`` (seen % every 300 s of simulated time), ``step_ms`` (mean and p95 wall time of
one explorer step), ``wall_s``; and a PNG per size of the explored map with the robot's path
and its goals.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np
from tqdm import tqdm

from omni_navigation.explore import ExploreParams
from omni_navigation.explore.offline import Loop, alternations
from omni_sim.warehouse import generate

SEEN_EVERY = 300.0  # [s] simulated, between the seen_at figures


def explore_size(size: float, seed: int, max_sim: float, params: ExploreParams):
    """(loop, reachable mask, wall seconds) of one warehouse explored offline."""
    w = generate(size, np.random.default_rng(seed))
    truth, origin, res = w.occupancy()
    reach, _, _ = w.reachable()
    loop = Loop(truth, res, origin, w.spawn, params)
    loop.seen_at = {}  # seen % every SEEN_EVERY s of simulated time
    t0 = time.perf_counter()
    with tqdm(total=max_sim, desc=f"{size:g} m", unit="sim s", mininterval=5.0,
              file=sys.stderr) as bar:
        while loop.run.t < max_sim and not loop.run.completed:
            loop.step()
            bar.update(loop.dt)
            if loop.run.t % SEEN_EVERY < loop.dt:
                loop.seen_at[round(loop.run.t)] = round(seen_pct(loop.run.known, reach), 1)
            if len(loop.run.step_s) % 20 == 0:
                bar.set_postfix(seen=f"{seen_pct(loop.run.known, reach):.1f}%",
                                goals=len(loop.run.goals))
    return loop, reach, time.perf_counter() - t0


def seen_pct(known: np.ndarray, reach: np.ndarray) -> float:
    return 100.0 * np.count_nonzero((known == 0) & reach) / max(1, np.count_nonzero(reach))


def figures(size: float, loop: Loop, reach: np.ndarray, wall: float) -> dict:
    run, book = loop.run, loop.run.explorer.book
    steps = np.array(run.step_s) * 1e3
    return {"size_m": size, "completed": run.completed, "sim_s": round(run.t, 1),
            "seen_pct": round(seen_pct(run.known, reach), 2), "goals": len(run.goals),
            "blacklisted": sum(c.count >= book.max_failed for c in book.failures),
            "alternations": alternations(run.goals), "seen_at": loop.seen_at,
            "path_m": round(run.explorer.path_length, 1),
            "step_ms": round(float(steps.mean()), 1),
            "step_ms_p95": round(float(np.percentile(steps, 95)), 1), "wall_s": round(wall, 1)}


def draw(path: Path, loop: Loop, reach: np.ndarray, title: str) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    run, res, origin = loop.run, loop.res, loop.origin
    img = np.full(run.known.shape + (3,), 0.55)
    img[reach & (run.known != 0)] = (1.0, 0.75, 0.75)  # reachable, not seen
    img[run.known == 0] = 1.0
    img[run.known == 100] = 0.0
    h, w = run.known.shape
    extent = (origin[0], origin[0] + w * res, origin[1], origin[1] + h * res)
    fig, ax = plt.subplots(figsize=(9, 9))
    ax.imshow(img, origin="lower", extent=extent, interpolation="nearest")
    trail = np.array(run.trail).reshape(-1, 2)
    ax.plot(trail[:, 0], trail[:, 1], "-", color="tab:blue", lw=0.8, label="path")
    goals = np.array([g[1:] for g in run.goals]).reshape(-1, 2)
    ax.plot(goals[:, 0], goals[:, 1], ".", color="tab:orange", ms=4, label="goals")
    for c in run.explorer.book.failures:
        ax.plot(c.x, c.y, "x", color="tab:red", ms=6)
    ax.set_title(title, fontsize=9)
    ax.legend(loc="upper right", fontsize=8)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sizes", default="30,60", help="side lengths [m], comma-separated")
    ap.add_argument("--seed", type=int, default=0, help="omni_sim.warehouse's seed")
    ap.add_argument("--max-sim", type=float, default=4000.0, help="[s] simulated, per size")
    ap.add_argument("--png", default="/tmp", help="folder of the PNGs")
    ns = ap.parse_args(argv)
    out = []
    for size in (float(s) for s in ns.sizes.split(",")):
        loop, reach, wall = explore_size(size, ns.seed, ns.max_sim, ExploreParams())
        fig = figures(size, loop, reach, wall)
        png = Path(ns.png) / f"explore_offline_{size:g}.png"
        draw(png, loop, reach, json.dumps(fig))
        fig["png"] = str(png)
        out.append(fig)
    print(json.dumps({"seed": ns.seed, "sizes": out}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
