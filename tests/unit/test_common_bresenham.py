"""omni_common.bresenham: the closed form, the batch and the numba walk are one line."""
import numba
import numpy as np

from omni_common.bresenham import line_cells, line_start, line_step, minor_steps


def bresenham_reference(x0, y0, x1, y1):
    """Textbook integer Bresenham with costmap_2d's conventions (error starts at major // 2)."""
    dx, dy = x1 - x0, y1 - y0
    sx, sy = (1 if dx > 0 else -1), (1 if dy > 0 else -1)
    adx, ady = abs(dx), abs(dy)
    cells, x, y = [], x0, y0
    if adx >= ady:
        err = adx // 2
        for _ in range(adx):
            cells.append((x, y))
            x += sx
            err += ady
            if err >= adx:
                y += sy
                err -= adx
    else:
        err = ady // 2
        for _ in range(ady):
            cells.append((x, y))
            y += sy
            err += adx
            if err >= ady:
                x += sx
                err -= ady
    cells.append((x, y))
    return cells


def test_line_cells_match_the_loop():
    rng = np.random.default_rng(1)
    ends = rng.integers(-30, 31, size=(200, 2))
    xs, ys = line_cells(5, -3, ends[:, 0] + 5, ends[:, 1] - 3)
    got = set(zip(xs.tolist(), ys.tolist(), strict=False))
    want = set()
    for ex, ey in ends:
        want.update(bresenham_reference(5, -3, int(ex) + 5, int(ey) - 3))
    assert got == want


def test_line_cells_truncation():
    xs, ys = line_cells(0, 0, np.array([20]), np.array([0]), max_cells=5)
    assert list(xs) == [0, 1, 2, 3, 4, 5] and set(ys) == {0}



@numba.njit(cache=False)
def _walk(x0, y0, x1, y1):
    major, minor, sx, sy, x_major, err = line_start(x0, y0, x1, y1)
    out = np.empty((major + 1, 2), dtype=np.int64)
    cx, cy = x0, y0
    for k in range(major):
        out[k] = cx, cy
        cx, cy, err = line_step(cx, cy, err, major, minor, sx, sy, x_major)
    out[major] = cx, cy
    return out


def test_numba_walk_matches_the_loop_and_ends_on_the_end_cell():
    rng = np.random.default_rng(4)
    for x0, y0, x1, y1 in rng.integers(-40, 41, size=(300, 4)):
        cells = [tuple(c) for c in _walk(x0, y0, x1, y1).tolist()]
        assert cells == bresenham_reference(int(x0), int(y0), int(x1), int(y1))


def test_closed_form_counts_the_minor_steps_of_the_loop():
    for major in range(1, 25):
        for minor in range(0, major + 1):
            cells = bresenham_reference(0, 0, major, minor)
            k = np.arange(major + 1)
            np.testing.assert_array_equal(minor_steps(k, major, minor), [c[1] for c in cells])
