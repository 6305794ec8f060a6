"""omni_eval.map_metrics: a map of the maze's walls, turned and shifted as a SLAM map whose frame
the odometry set askew, is placed back on the walls by ``aligned_map_figures``, which recovers
the motion and gives the figures of the map itself; in the world frame the same map fails."""
from pathlib import Path

import numpy as np
import pytest

from omni_common.se2 import inverse, transform_points
from omni_eval.map_metrics import aligned_map_figures, map_figures, wall_boxes, wall_surface

WORLD = Path(__file__).resolve().parents[2] / "worlds" / "maze.world"
RES = 0.05


def grid_of(points: np.ndarray) -> tuple:
    """An OccupancyGrid-ordered grid (data, resolution, origin) with ``points`` occupied."""
    lo = points.min(axis=0) - 0.5
    ij = np.floor((points - lo) / RES).astype(int)
    data = np.zeros(tuple(ij.max(axis=0)[::-1] + 1), dtype=np.int8)
    data[ij[:, 1], ij[:, 0]] = 100
    return data, RES, (lo[0], lo[1], 0.0)


@pytest.mark.parametrize("askew", [(0.0, 0.0, 0.0), (0.03, -0.02, np.radians(1.5)),
                                   (-0.05, 0.04, np.radians(-2.5))])
def test_a_turned_map_is_placed_back_on_the_walls(askew):
    boxes = wall_boxes(WORLD)
    # the walls as the map frame sees them when it is placed at ``askew`` in the world
    seen = transform_points(inverse(np.array(askew)), wall_surface(boxes))
    data, res, origin = grid_of(seen)
    fig, placed = aligned_map_figures(data, res, origin, boxes)
    assert placed == pytest.approx(askew, abs=0.01 if askew[2] == 0 else 0.015)
    assert abs(placed[2] - askew[2]) < np.radians(0.15)
    assert fig["wall_err_m"] < 0.02 and fig["wall_seen_pct"] > 95 and fig["wall_far_pct"] == 0
    world = map_figures(data, res, origin, boxes)
    if askew[2]:
        assert world["wall_far_pct"] > 1.0 or world["wall_err_m"] > 0.03, world


def test_an_empty_map_is_not_placed():
    fig, placed = aligned_map_figures(np.zeros((4, 4), dtype=np.int8), RES, (0, 0, 0),
                                      wall_boxes(WORLD))
    assert fig["occupied_cells"] == 0 and list(placed) == [0, 0, 0]
