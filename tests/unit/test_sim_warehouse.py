"""omni_sim.warehouse: seeded warehouse worlds, checked on the SDF they write (parsed back by
omni_sim.sdf_world) against exact brute-force geometry: determinism, aisle and door widths,
every clear cell reachable from the spawn."""
import json

import numpy as np
import pytest

from omni_sim.sdf_world import (
    Circle,
    Rect,
    clearance_grid,
    distance_to_walls,
    parse_world,
    reachable,
    world_footprints,
)
from omni_sim.warehouse import WarehouseParams, generate
from omni_sim.warehouse_raster import is_connected
from omni_sim.warehouse_sdf import main, to_sdf

SIZES = (10, 30, 60, 100)
SEEDS = (0, 1, 2)


def shapes_of(size, seed):
    w = generate(size, np.random.default_rng(seed))
    return w, world_footprints(parse_world(to_sdf(w), f'warehouse_{size}_{seed}'))


def gap(a, others) -> float:
    """Exact distance [m] from footprint ``a`` to the nearest of ``others``: between convex
    shapes the nearest points are a corner of one and an edge of the other, or a circle's
    centre and the other shape (less its radius)."""
    rects = [o for o in others if isinstance(o, Rect)]
    circles = np.array([(o.cx, o.cy, o.radius) for o in others if isinstance(o, Circle)])
    if isinstance(a, Circle):
        return float(distance_to_walls(others, [(a.cx, a.cy)])[0]) - a.radius
    d = [np.inf]
    if rects:
        d += [distance_to_walls(rects, a.corners()).min(),
              distance_to_walls([a], np.vstack([r.corners() for r in rects])).min()]
    if len(circles):
        d.append((distance_to_walls([a], circles[:, :2]) - circles[:, 2]).min())
    return float(min(d))


def test_same_seed_same_world_other_seed_other_world():
    a = to_sdf(generate(30, np.random.default_rng(7)))
    assert a == to_sdf(generate(30, np.random.default_rng(7)))
    assert a != to_sdf(generate(30, np.random.default_rng(8)))


@pytest.mark.parametrize('size', SIZES)
def test_sdf_loads_with_every_obstacle(size):
    w, shapes = shapes_of(size, 0)
    rects = {s.name.split('/')[1]: s for s in shapes if isinstance(s, Rect)}
    circles = {s.name.split('/')[1]: s for s in shapes if isinstance(s, Circle)}
    assert len(rects) == len(w.boxes) and len(circles) == len(w.pillars)
    for b in w.boxes:
        r = rects[b.name]
        assert (r.cx, r.cy, r.length, r.width, r.yaw) == pytest.approx((b.cx, b.cy, b.sx, b.sy,
                                                                       0.0), abs=1e-4)
    half = size / 2.0
    corners = np.vstack([r.corners() for r in rects.values()])
    assert corners.min(axis=0) == pytest.approx([-half, -half], abs=1e-4)
    assert corners.max(axis=0) == pytest.approx([half, half], abs=1e-4)
    assert len(w.shelves) >= 2 and w.rooms >= 2 and len(w.doors) >= w.rooms


@pytest.mark.parametrize('size', SIZES)
@pytest.mark.parametrize('seed', SEEDS)
def test_aisles_and_doors_are_wide_enough(size, seed):
    w, shapes = shapes_of(size, seed)
    p = w.params
    kinds = {b.name: b.kind for b in w.boxes}
    walls = [s for s in shapes if kinds.get(s.name.split('/')[1]) == 'wall']
    narrowest = {'shelf': np.inf, 'door': np.inf}
    for i, a in enumerate(shapes):
        others = shapes[:i] + shapes[i + 1:]
        if a in walls:  # walls that do not touch (SDF numbers have 4 decimals): a door between
            d = [gap(a, [b]) for b in walls if b is not a]
            narrowest['door'] = min([narrowest['door'], *(v for v in d if v > 1e-3)])
        else:
            narrowest['shelf'] = min(narrowest['shelf'], gap(a, others))
    assert p.min_aisle - 1e-6 <= narrowest['shelf'] < 3.0, narrowest
    assert p.min_door - 1e-6 <= narrowest['door'] <= p.door_width[1] + 1e-3, narrowest
    assert all(np.hypot(x1 - x0, y1 - y0) >= p.min_door - 1e-6 for x0, y0, x1, y1 in w.doors)


@pytest.mark.parametrize('size, res', [(10, 0.05), (30, 0.1)])
@pytest.mark.parametrize('seed', SEEDS)
def test_every_clear_cell_and_door_reachable_from_spawn(size, res, seed):
    w, shapes = shapes_of(size, seed)
    clearance = w.params.robot_radius
    origin, n = (-size / 2.0, -size / 2.0), int(round(size / res))
    clear = clearance_grid(shapes, origin, res, n, n) >= clearance
    reach = reachable(shapes, origin, res, n, n, w.spawn[:2], clearance)
    assert reach.sum() > 0.5 * clear.sum()
    assert not np.any(clear & ~reach), f'{np.count_nonzero(clear & ~reach)} clear cells cut off'
    for x0, y0, x1, y1 in w.doors:
        col = int(((x0 + x1) / 2 - origin[0]) // res)
        row = int(((y0 + y1) / 2 - origin[1]) // res)
        assert reach[row - 1:row + 2, col - 1:col + 2].any(), (x0, y0, x1, y1)
    x, y, _ = w.spawn
    assert distance_to_walls(shapes, [(x, y)])[0] >= 1.0


def grid(art: str) -> np.ndarray:
    """'#' occupied, '.' free; the first line is the north (top) row."""
    return np.array([[c == '#' for c in line] for line in art.split()][::-1])


ROOM_CLOSED = """
##########
#....#...#
#....#...#
#....#...#
##########
"""
ROOM_OPEN = """
##########
#....#...#
#........#
#....#...#
##########
"""


def test_connectivity_check_on_drawn_grids():
    # 1 m cells, spawn in the west room; every free cell is 1 m from a wall cell's centre, so
    # all are clear at 0.9 m: the east room is cut off unless the 1-cell door is open
    for art, connected in ((ROOM_CLOSED, False), (ROOM_OPEN, True)):
        occ = grid(art)
        ok = is_connected(occ, np.zeros(2), 1.0, (2.5, 2.5), 0.9)
        assert ok is connected, art


def test_no_connected_layout_raises():
    # a robot 1.6 m across fits through no door: every layout leaves its rooms cut off
    with pytest.raises(RuntimeError, match='3 attempts'):
        generate(10, np.random.default_rng(0), WarehouseParams(robot_radius=0.8,
                                                               max_attempts=3))


def test_bad_params_named():
    with pytest.raises(ValueError, match='aisle'):
        generate(10, np.random.default_rng(0), WarehouseParams(aisle=(1.0, 2.0)))
    with pytest.raises(ValueError, match='size'):
        generate(5, np.random.default_rng(0))


def test_cli_writes_the_world_and_prints_the_spawn(tmp_path, capsys):
    out = tmp_path / 'w.world'
    assert main(['30', '--seed', '4', '-o', str(out)]) == 0
    info = json.loads(capsys.readouterr().out)
    w = generate(30, np.random.default_rng(4))
    assert (info['x'], info['y'], info['yaw']) == w.spawn
    assert out.read_text() == to_sdf(w, 'w', 4)
    assert info['shelves'] == len(w.shelves) and info['rooms'] == w.rooms
