"""Seeded SDF warehouse worlds for scaling runs: outer walls, rooms with doors, rows of shelves.

``generate(size, rng)`` lays out a square of ``size`` x ``size`` m centred on the world origin
(x east, y north, metres, radians; no rospy):

- outer walls around the square (boxes ``wall_thickness`` thick, ``wall_height`` high);
- a strip of rooms along the north wall (``room_depth_frac`` of the size, 2.5 .. 10 m deep),
  split by partition walls into rooms at least ``min_room`` wide; each room has a door
  (``door_width`` m, >= ``min_door``) in its front wall, some partitions a door too;
- a main aisle (``main_aisle`` m) along the rooms' front, side aisles (``side_aisle``) along the
  other walls, and the floor between them cut into blocks (about ``block_size`` m, apart by
  ``block_aisle``); each block holds parallel rows of shelves (boxes ``shelf_depth`` deep, along
  x or y), ``aisle`` m apart, cut into segments with cross aisles between them;
- in worlds of 30 m and more, pillars (cylinders) where block aisles cross, only where they keep
  ``min_aisle`` from everything else;
- the spawn on the main aisle's centre line, heading 0.

Every gap between shelves, pillars and walls is at least ``min_aisle`` and every door at least
``min_door`` by construction; the layout is then checked on a raster (``raster`` m): every cell
where the robot's centre keeps ``robot_radius`` from the obstacles must be connected to the
spawn's (4-connected), else the next layout is drawn from the same generator (``max_attempts``).
The same generator state gives the same world, to the byte (the raster check is
:mod:`omni_sim.warehouse_raster`; the SDF file and the ``make_warehouse`` CLI are
:mod:`omni_sim.warehouse_sdf`).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from omni_common.params import Params, param
from omni_sim.warehouse_raster import is_connected, raster, reachable_cells


@dataclass(frozen=True)
class WarehouseParams(Params):
    wall_thickness: float = param(0.15, gt=0.0, unit='m')
    wall_height: float = param(2.5, gt=0.0, unit='m')
    shelf_height: float = param(2.0, gt=0.0, unit='m')
    shelf_depth: tuple = (0.8, 1.2)      # [m] range, drawn per block
    aisle: tuple = (1.6, 2.6)            # [m] range, between rows of a block, drawn per block
    cross_aisle: tuple = (1.6, 2.4)      # [m] range, between segments of a row
    segment: tuple = (8.0, 12.0)         # [m] range, longest shelf segment
    side_aisle: tuple = (1.6, 2.2)       # [m] range, along the outer walls
    main_aisle: tuple = (2.2, 3.0)       # [m] range, along the rooms' front
    block_aisle: tuple = (3.0, 4.0)      # [m] range, between blocks
    door_width: tuple = (1.2, 1.8)       # [m] range
    block_size: float = param(22.0, gt=0.0, unit='m')
    room_depth_frac: float = param(0.15, gt=0.0, lt=0.5, unit='-')
    min_room: float = param(3.0, gt=0.0, unit='m')
    partition_door_p: float = param(0.5, ge=0.0, le=1.0, unit='-')
    pillar_radius: float = param(0.2, gt=0.0, unit='m')
    min_aisle: float = param(1.5, gt=0.0, unit='m')
    min_door: float = param(1.2, gt=0.0, unit='m')
    robot_radius: float = param(0.2, gt=0.0, unit='m')
    raster: float = param(0.05, gt=0.0, unit='m')
    max_attempts: int = param(20, ge=1, unit='-')

    def rules(self):
        ranges = ('shelf_depth', 'aisle', 'cross_aisle', 'segment', 'side_aisle', 'main_aisle',
                  'block_aisle', 'door_width')
        for name in ranges:
            lo, hi = getattr(self, name)
            yield 0.0 < lo <= hi, name, 'a range (low, high) with 0 < low <= high [m]'
        for name in ('aisle', 'cross_aisle', 'side_aisle', 'main_aisle', 'block_aisle'):
            yield (getattr(self, name)[0] >= self.min_aisle, name,
                   f'a range whose low end is at least min_aisle ({self.min_aisle} m)')
        yield (self.door_width[0] >= self.min_door, 'door_width',
               f'a range whose low end is at least min_door ({self.min_door} m)')


@dataclass(frozen=True)
class Box:
    """An axis-aligned box's footprint: centre and sizes along x and y [m]."""

    name: str
    kind: str  # 'wall' | 'shelf'
    cx: float
    cy: float
    sx: float
    sy: float


@dataclass(frozen=True)
class Pillar:
    name: str
    cx: float
    cy: float
    radius: float


@dataclass(frozen=True)
class Warehouse:
    size: float                       # [m] side of the square
    boxes: tuple[Box, ...]
    pillars: tuple[Pillar, ...]
    doors: tuple[tuple[float, float, float, float], ...]  # gap (x0, y0, x1, y1) [m]
    rooms: int
    spawn: tuple[float, float, float]  # (x, y, yaw) [m, m, rad]
    attempts: int
    params: WarehouseParams = field(repr=False)

    @property
    def shelves(self) -> list[Box]:
        return [b for b in self.boxes if b.kind == 'shelf']

    def occupancy(self) -> tuple[np.ndarray, np.ndarray, float]:
        """(occupied (h, w) bool, origin (x, y) [m], resolution [m]) over the square; a cell is
        occupied when its centre is within half a cell of an obstacle."""
        return raster(self.boxes, self.pillars, self.size, self.params.raster)

    def reachable(self, clearance: float | None = None):
        """(mask (h, w), origin, resolution) of where the robot's centre keeps ``clearance``
        (default robot_radius) [m] from every obstacle, connected to the spawn: the format of
        :func:`omni_eval.world_truth.reachable_region`."""
        occ, origin, res = self.occupancy()
        mask = reachable_cells(occ, origin, res, self.spawn,
                               self.params.robot_radius if clearance is None else clearance)
        return mask, origin, res


# ------------------------------------------------------------------------------ layout

def _u(rng: np.random.Generator, lo_hi) -> float:
    return float(rng.uniform(*lo_hi))


def _wall(name, x0, y0, x1, y1) -> Box | None:
    """The box covering [x0, x1] x [y0, y1], or None when it is degenerate."""
    if x1 - x0 < 1e-6 or y1 - y0 < 1e-6:
        return None
    return Box(name, 'wall', (x0 + x1) / 2.0, (y0 + y1) / 2.0, x1 - x0, y1 - y0)


def _pieces(lo: float, hi: float, gaps) -> list[tuple[float, float]]:
    """[lo, hi] without the (sorted, disjoint) gaps."""
    out, at = [], lo
    for g0, g1 in gaps:
        out.append((at, g0))
        at = g1
    out.append((at, hi))
    return [(a, b) for a, b in out if b - a > 1e-6]


def outer_walls(size: float, t: float) -> list[Box]:
    h = size / 2.0
    return [Box('wall_north', 'wall', 0.0, h - t / 2, size, t),
            Box('wall_south', 'wall', 0.0, -h + t / 2, size, t),
            Box('wall_west', 'wall', -h + t / 2, 0.0, t, size - 2 * t),
            Box('wall_east', 'wall', h - t / 2, 0.0, t, size - 2 * t)]


def room_cuts(x0: float, x1: float, p: WarehouseParams, rng) -> list[float]:
    """Partition centres splitting [x0, x1] into rooms at least min_room wide (plus a wall)."""
    width = x1 - x0
    k = max(1, min(int(width // (p.min_room + p.wall_thickness)), int(round(width / 10.0)) + 1))
    w = rng.uniform(1.0, 1.5, size=k)
    spare = width - k * (p.min_room + p.wall_thickness)
    edges = x0 + np.cumsum(p.min_room + p.wall_thickness + spare * w / w.sum())
    return [float(e) for e in edges[:-1]]


def rooms(size: float, p: WarehouseParams, rng):
    """The room strip's walls, its doors and the front wall's south face y [m]."""
    t, h = p.wall_thickness, size / 2.0
    depth = float(np.clip(p.room_depth_frac * size, 2.5, 10.0))
    xl, xr, yt = -h + t, h - t, h - t
    yf = yt - depth                      # the rooms' floor starts here; front wall below it
    cuts = room_cuts(xl, xr, p, rng)
    bounds = [xl, *cuts, xr]
    walls, doors, gaps = [], [], []
    for i in range(len(bounds) - 1):
        a = bounds[i] + (t / 2 if i else 0.0) + 0.3
        b = bounds[i + 1] - (t / 2 if i < len(bounds) - 2 else 0.0) - 0.3
        dw = min(_u(rng, p.door_width), b - a)
        c = float(rng.uniform(a + dw / 2, b - dw / 2))
        gaps.append((c - dw / 2, c + dw / 2))
        doors.append((c - dw / 2, yf - t / 2, c + dw / 2, yf - t / 2))
    for j, (a, b) in enumerate(_pieces(xl, xr, gaps)):
        walls.append(_wall(f'room_front_{j}', a, yf - t, b, yf))
    for i, c in enumerate(cuts):
        pgaps = []
        if rng.random() < p.partition_door_p and depth - 0.6 >= p.door_width[0]:
            dw = min(_u(rng, p.door_width), depth - 0.6)
            g = float(rng.uniform(yf + 0.3, yt - 0.3 - dw))
            pgaps.append((g, g + dw))
            doors.append((c, g, c, g + dw))
        for j, (a, b) in enumerate(_pieces(yf, yt, pgaps)):
            walls.append(_wall(f'room_partition_{i}_{j}', c - t / 2, a, c + t / 2, b))
    return [w for w in walls if w is not None], doors, len(bounds) - 1, yf - t


def _spans(lo: float, hi: float, n: int, gap: float) -> list[tuple[float, float]]:
    """n equal spans of [lo, hi], ``gap`` apart."""
    length = (hi - lo - (n - 1) * gap) / n
    return [(lo + i * (length + gap), lo + i * (length + gap) + length) for i in range(n)]


def block_shelves(name: str, x0, y0, x1, y1, p: WarehouseParams, rng) -> list[Box]:
    """Rows of shelves filling the block [x0, x1] x [y0, y1], along x or y at random."""
    along_x = bool(rng.random() < 0.5)
    depth, aisle = _u(rng, p.shelf_depth), _u(rng, p.aisle)
    (a0, a1), (c0, c1) = ((x0, x1), (y0, y1)) if along_x else ((y0, y1), (x0, x1))
    n = int((c1 - c0 + aisle) // (depth + aisle))
    if n == 0:
        return []
    c0 += (c1 - c0 - (n * depth + (n - 1) * aisle)) / 2.0
    seg = _u(rng, p.segment)
    nseg = max(1, int(np.ceil((a1 - a0) / seg - 1e-9)))
    cross = _u(rng, p.cross_aisle)
    while nseg > 1 and (a1 - a0 - (nseg - 1) * cross) / nseg < 1.0:
        nseg -= 1
    out = []
    for r in range(n):
        lo = c0 + r * (depth + aisle)
        for s, (s0, s1) in enumerate(_spans(a0, a1, nseg, cross)):
            rect = (s0, lo, s1, lo + depth) if along_x else (lo, s0, lo + depth, s1)
            cx, cy = (rect[0] + rect[2]) / 2.0, (rect[1] + rect[3]) / 2.0
            out.append(Box(f'{name}_r{r}_s{s}', 'shelf', cx, cy, rect[2] - rect[0],
                           rect[3] - rect[1]))
    return out


def shelf_area(size: float, top: float, p: WarehouseParams, rng):
    """Shelves south of the main aisle, the block aisles' crossings (pillar places) and the
    main aisle's centre line y [m]."""
    t, h = p.wall_thickness, size / 2.0
    main = _u(rng, p.main_aisle)
    side = _u(rng, p.side_aisle)
    x0, x1, y0, y1 = -h + t + side, h - t - side, -h + t + side, top - main
    if x1 - x0 < 1.0 or y1 - y0 < 0.5:
        return [], [], top - main / 2.0
    gap = _u(rng, p.block_aisle)
    nbx = max(1, int(round((x1 - x0) / p.block_size)))
    nby = max(1, int(round((y1 - y0) / p.block_size)))
    xs, ys = _spans(x0, x1, nbx, gap), _spans(y0, y1, nby, gap)
    shelves = []
    for i, (bx0, bx1) in enumerate(xs):
        for j, (by0, by1) in enumerate(ys):
            shelves += block_shelves(f'shelf_b{i}_{j}', bx0, by0, bx1, by1, p, rng)
    crossings = [((xs[i][1] + xs[i + 1][0]) / 2.0, (ys[j][1] + ys[j + 1][0]) / 2.0)
                 for i in range(nbx - 1) for j in range(nby - 1)]
    return shelves, crossings, top - main / 2.0


def box_distance(b: Box, x: float, y: float) -> float:
    """Distance [m] from a point to a box's footprint (0 inside)."""
    dx = max(abs(x - b.cx) - b.sx / 2.0, 0.0)
    dy = max(abs(y - b.cy) - b.sy / 2.0, 0.0)
    return float(np.hypot(dx, dy))


def pillars(crossings, boxes, p: WarehouseParams) -> list[Pillar]:
    keep = p.min_aisle + p.pillar_radius
    return [Pillar(f'pillar_{i}', x, y, p.pillar_radius) for i, (x, y) in enumerate(crossings)
            if min(box_distance(b, x, y) for b in boxes) >= keep]


def layout(size: float, p: WarehouseParams, rng: np.random.Generator, attempt: int) -> Warehouse:
    walls = outer_walls(size, p.wall_thickness)
    room_walls, doors, n_rooms, front = rooms(size, p, rng)
    shelves, crossings, spawn_y = shelf_area(size, front, p, rng)
    boxes = (*walls, *room_walls, *shelves)
    posts = pillars(crossings, boxes, p) if size >= 30.0 else []
    inner = size / 2.0 - p.wall_thickness - 1.0
    spawn = (round(float(rng.uniform(-inner, inner) / 2.0), 3), round(spawn_y, 3), 0.0)
    return Warehouse(size, boxes, tuple(posts), tuple(doors), n_rooms, spawn, attempt, p)


def generate(size: float, rng: np.random.Generator,
             params: WarehouseParams | None = None) -> Warehouse:
    """A connected warehouse of ``size`` m (module doc); RuntimeError when max_attempts
    layouts in a row are not."""
    p = (params or WarehouseParams()).validate()
    if size < 8.0:
        raise ValueError(f'size: at least 8 m, got {size} m')
    for attempt in range(1, p.max_attempts + 1):
        w = layout(float(size), p, rng, attempt)
        occ, origin, res = w.occupancy()
        if is_connected(occ, origin, res, w.spawn, p.robot_radius):
            return w
    raise RuntimeError(f'no connected warehouse of {size} m in {p.max_attempts} attempts')
