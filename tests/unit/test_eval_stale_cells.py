"""omni_eval.stale_cells: lethal cells with no wall and no moving object within 0.1 m of their
centre, against a brute-force loop over the cells; the grid's frame placed in the world."""
import math

import numpy as np

from omni_eval.stale_cells import lethal_centres, object_distance, stale_cells
from omni_sim.sdf_world import Rect

# 0.1 m cells, origin (0, 0); '#' lethal (100), '+' inscribed (99), '.' free.
# A wall stands under column 1 (x 0.1 .. 0.2); a walker (r 0.25) is centred at (0.5, 0.15).
GRID = """
.#......#.
.#..##....
.#..##..+.
.#........
"""
RES = 0.1
WALL = Rect(0.15, 0.2, 0.4, 0.1, math.pi / 2)   # x 0.1 .. 0.2, y 0 .. 0.4
WALKER = (0.5, 0.15, 0.25)


def grid(text: str) -> np.ndarray:
    rows = [r for r in text.strip().splitlines()][::-1]  # row 0 at the bottom (y = 0)
    table = {'#': 100, '+': 99, '.': 0}
    return np.array([[table[c] for c in r] for r in rows], dtype=np.int8)


def brute_force(data, frame, within=0.1):
    stale = 0
    for r in range(data.shape[0]):
        for c in range(data.shape[1]):
            if data[r, c] < 100:
                continue
            lx, ly = (c + 0.5) * RES, (r + 0.5) * RES
            x = frame[0] + math.cos(frame[2]) * lx - math.sin(frame[2]) * ly
            y = frame[1] + math.sin(frame[2]) * lx + math.cos(frame[2]) * ly
            wx = max(0.1 - x, 0.0, x - 0.2)
            wy = max(0.0 - y, 0.0, y - 0.4)
            d_wall = math.hypot(wx, wy)
            d_walker = max(math.hypot(x - WALKER[0], y - WALKER[1]) - WALKER[2], 0.0)
            stale += min(d_wall, d_walker) > within
    return stale


def test_the_centres_of_the_lethal_cells_in_the_grids_frame():
    data = grid(GRID)
    centres = lethal_centres(data, RES, (0.0, 0.0, 0.0))
    assert len(centres) == 9, data
    assert [0.15, 0.05] in centres.round(6).tolist()
    assert [0.85, 0.35] in centres.round(6).tolist()      # the top row's '#' at column 8


def test_wall_and_walker_cells_are_not_stale_the_lone_cell_is():
    data = grid(GRID)
    count = stale_cells(data, RES, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), [WALL], [WALKER])
    print(GRID)
    assert count.lethal == 9
    assert count.stale == brute_force(data, (0.0, 0.0, 0.0)) == 1, count
    assert count.worst == (0.85, 0.35)
    # without the walker, its four cells are stale too
    assert stale_cells(data, RES, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), [WALL], []).stale == 5


def test_a_frame_moved_in_the_world_against_the_brute_force_loop():
    data = grid(GRID)
    for frame in [(0.05, -0.02, 0.0), (0.3, 0.1, 0.4), (-0.2, 0.5, -1.2)]:
        count = stale_cells(data, RES, (0.0, 0.0, 0.0), frame, [WALL], [WALKER])
        assert count.stale == brute_force(data, frame), (frame, GRID)


def test_distance_to_a_circle_is_zero_inside_and_exact_outside():
    d = object_distance([[0.5, 0.15], [0.85, 0.15], [0.5, 0.9]], [], [WALKER])
    np.testing.assert_allclose(d, [0.0, 0.1, 0.5], atol=1e-12)


def test_an_empty_grid_has_no_stale_cells():
    count = stale_cells(np.zeros((3, 3), np.int8), RES, (0, 0, 0), (0, 0, 0), [WALL], [])
    assert (count.lethal, count.stale, count.worst) == (0, 0, None)


def test_wall_distances_remember_points_and_equal_the_exact_distances():
    """WallDistances gives distance_to_walls' values for new and already seen points, in any
    order and with repeats, and stale_cells counts the same with it as without."""
    from omni_eval.stale_cells import WallDistances
    from omni_sim.sdf_world import distance_to_walls
    rng = np.random.default_rng(3)
    cache = WallDistances([WALL])
    first = rng.uniform(-1.0, 1.0, (200, 2))
    np.testing.assert_array_equal(cache(first), distance_to_walls([WALL], first))
    mixed = np.vstack([first[::-3], rng.uniform(-1.0, 1.0, (50, 2)), first[:5]])
    np.testing.assert_array_equal(cache(mixed), distance_to_walls([WALL], mixed))
    assert len(cache.keys) == 250 and np.all(np.diff(cache.keys) > 0)
    data = grid(GRID)
    for frame in ((0.0, 0.0, 0.0), (0.03, -0.02, 0.1)):
        assert stale_cells(data, RES, (0, 0, 0), frame, [WALL], [WALKER],
                           wall_distance=cache) == stale_cells(data, RES, (0, 0, 0), frame,
                                                               [WALL], [WALKER])
    assert np.all(np.isinf(WallDistances([])(first)))
