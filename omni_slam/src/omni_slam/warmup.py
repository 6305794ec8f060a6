"""Compile the SLAM's numba kernels into their caches before any node needs them.

    python -m omni_slam.warmup          # scripts/setup runs it

numba compiles a kernel at its first call and keeps the machine code in ``__pycache__``
(``cache=True``). On a new machine or a fresh clone the first slam_gmapping to run compiles them
while scans arrive: on a loaded machine it fell 50 s of sim time behind, lost the scans older
than its tf cache, and its map then differed from the one a replay of its bag made
(slam_maze_bad_odometry, docs/slam.md). This runs the pipeline with the omni profile
(config/gmapping_omni.yaml) over a simulated drive round a room with the lidar's 360 beams, so
the kernels compile with the types the node uses. 8.7-9.6 s on a cold cache (measured), about
2 s on a warm one.
"""
from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import yaml

from omni_slam.params import GMappingParams
from omni_slam.pipeline import SlamPipeline

PROFILE = Path(__file__).resolve().parents[2] / "config" / "gmapping_omni.yaml"
BEAMS = 360
RANGE_MAX = 5.0       # [m] the simulated lidar's
ROOM = (-3.0, -2.0, 3.0, 2.0)   # [m] walls of the room driven round


def room_ranges(pose, angles: np.ndarray, room=ROOM, range_max: float = RANGE_MAX):
    """Ranges [m] from ``pose`` (x, y, yaw) to the walls of an axis-aligned room (inf beyond
    ``range_max``)."""
    x, y, yaw = pose
    a = angles + yaw
    c, s = np.cos(a), np.sin(a)
    with np.errstate(divide="ignore"):
        tx = np.where(c > 0, (room[2] - x) / c, np.where(c < 0, (room[0] - x) / c, np.inf))
        ty = np.where(s > 0, (room[3] - y) / s, np.where(s < 0, (room[1] - y) / s, np.inf))
    r = np.minimum(tx, ty)
    return np.where(r <= range_max, r, np.inf)


def profile_params(path: Path = PROFILE) -> GMappingParams:
    """The node's parameters from the profile's file (names the class does not know are left
    out: the node warns about those, the warm-up does not need to)."""
    values = yaml.safe_load(path.read_text()) or {}
    known = {k: v for k, v in values.items() if k in GMappingParams.flat().values()}
    return GMappingParams.flat(**known).validate().resolve_ranges(RANGE_MAX)


def warm_up(scans: int = 120) -> dict:
    """Run the pipeline over ``scans`` scans of a loop round the room; figures of the run."""
    params = profile_params()
    angles = np.linspace(-np.pi, np.pi, BEAMS, endpoint=False)
    rng = np.random.default_rng(0)
    slam = SlamPipeline(params, angles, np.random.default_rng(params.filter.seed))
    t0, updates = time.perf_counter(), 0
    for k in range(scans):
        phase = 2.0 * np.pi * k / scans
        pose = (1.5 * np.cos(phase), 1.0 * np.sin(phase), phase + np.pi / 2)
        ranges = room_ranges(pose, angles) + rng.normal(0.0, 0.01, BEAMS)
        updates += int(slam.process(pose, ranges, 0.2 * k).updated)
    slam.map_data()
    return {"scans": scans, "updates": updates, "wall_s": round(time.perf_counter() - t0, 1)}


def main() -> int:
    figures = warm_up()
    print(f"omni_slam.warmup: the SLAM's kernels compiled and cached ({figures['scans']} scans, "
          f"{figures['updates']} filter updates, {figures['wall_s']} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
