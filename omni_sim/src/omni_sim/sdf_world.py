"""SDF world files: parse the static geometry, and 2-D ground truth of the walls.

``load_world(path)`` reads a Gazebo SDF (1.4 .. 1.7) world with ``xml.etree``: every ``<model>``
(nested models too), its ``<link>``s and their ``<collision>``s with box, cylinder, sphere or plane
geometry, with world poses composed model * link * collision from the ``<pose>`` elements
(``x y z roll pitch yaw``, fixed-axis roll-pitch-yaw as SDF defines it). Anything the simulator
cannot build (an unreadable file, a mesh, a heightmap, an ``<include>``, a pose ``relative_to``
another frame) raises :class:`SdfError` naming the file and the element path. The world's
``<actor>``s (moving people) are read by :mod:`omni_sim.actors` into ``World.actors``.

For ground-truth checks (mapping, localisation, navigation tests) the walls are also available as
2-D footprints: :func:`world_footprints` gives oriented rectangles (boxes) and circles (upright
cylinders, spheres); :func:`distance_to_walls` and :func:`raycast_2d` are exact, vectorised
brute force over them. Units: metres and radians, all in the world frame. No rospy.
"""
from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from omni_common.grid import GridGeometry
from omni_common.se2 import inverse_transform_points, transform_points
from omni_sim.actors import Actor, ActorError, parse_actors

SUPPORTED_GEOMETRY = ('box', 'cylinder', 'sphere', 'plane')


class SdfError(ValueError):
    """A world file the simulator cannot load; the message names the file and the element."""


@dataclass(frozen=True)
class Collision:
    """One collision primitive at its world pose."""

    model: str              # top-level model name ('outer::inner' for nested models)
    link: str
    name: str
    kind: str               # 'box' | 'cylinder' | 'sphere' | 'plane'
    size: tuple             # box: (sx, sy, sz); cylinder: (radius, length); sphere: (radius,);
    #                         plane: (nx, ny, nz, size_x, size_y)
    transform: np.ndarray   # 4x4 world <- collision [m]
    static: bool
    friction: float | None  # <surface><friction><ode><mu>, when given

    @property
    def position(self) -> np.ndarray:
        return self.transform[:3, 3].copy()

    @property
    def yaw(self) -> float:
        """Heading [rad] of the collision's x axis in the world x-y plane."""
        return float(np.arctan2(self.transform[1, 0], self.transform[0, 0]))


@dataclass(frozen=True)
class World:
    name: str
    path: str
    collisions: tuple[Collision, ...]
    actors: tuple[Actor, ...] = ()   # <actor>s, played by omni_sim.actor_motion

    def models(self) -> list[str]:
        return sorted({c.model for c in self.collisions})

    def find(self, link: str) -> list[Collision]:
        return [c for c in self.collisions if c.link == link]


@dataclass(frozen=True)
class Rect:
    """An oriented rectangle in the plane: centre [m], length along ``yaw``, width across [m]."""

    cx: float
    cy: float
    length: float
    width: float
    yaw: float
    name: str = ''

    def corners(self) -> np.ndarray:
        """(4, 2) corners, counter-clockwise."""
        c, s = np.cos(self.yaw), np.sin(self.yaw)
        hl, hw = self.length / 2.0, self.width / 2.0
        local = np.array([[hl, hw], [-hl, hw], [-hl, -hw], [hl, -hw]])
        return local @ np.array([[c, s], [-s, c]]) + np.array([self.cx, self.cy])


@dataclass(frozen=True)
class Circle:
    """A disc in the plane: centre and radius [m]."""

    cx: float
    cy: float
    radius: float
    name: str = ''


# ----------------------------------------------------------------------------------- parsing

def pose_matrix(x, y, z, roll, pitch, yaw) -> np.ndarray:
    """4x4 transform of an SDF pose: R = Rz(yaw) Ry(pitch) Rx(roll), then the translation."""
    cr, sr, cp, sp, cy, sy = (np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch),
                              np.cos(yaw), np.sin(yaw))
    t = np.eye(4)
    t[:3, :3] = [[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                 [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                 [-sp, cp * sr, cp * cr]]
    t[:3, 3] = (x, y, z)
    return t


class _Parser:
    def __init__(self, path: str):
        self.path = path

    def error(self, where: str, what: str) -> SdfError:
        return SdfError(f'{self.path}: {where}: {what}')

    def floats(self, el, n: int, where: str) -> tuple:
        try:
            vals = tuple(float(v) for v in (el.text or '').split())
        except ValueError:
            raise self.error(where, f'<{el.tag}> is not numbers: {el.text!r}') from None
        if len(vals) != n or not np.all(np.isfinite(vals)):
            raise self.error(where, f'<{el.tag}> needs {n} finite numbers, got {el.text!r}')
        return vals

    def pose(self, el, where: str) -> np.ndarray:
        p = el.find('pose')
        if p is None:
            return np.eye(4)
        rel = p.get('relative_to') or p.get('frame')
        if rel:
            raise self.error(f'{where}/pose', f'pose relative_to/frame {rel!r} is not supported')
        vals = self.floats(p, 6, f'{where}/pose') if (p.text or '').strip() else (0.0,) * 6
        return pose_matrix(*vals)

    def geometry(self, col, where: str) -> tuple[str, tuple]:
        g = col.find('geometry')
        if g is None or len(g) == 0:
            raise self.error(where, 'collision without <geometry>')
        shape = g[0]
        w = f'{where}/geometry/{shape.tag}'
        if shape.tag not in SUPPORTED_GEOMETRY:
            uri = shape.findtext('uri')
            extra = f' (uri {uri})' if uri else ''
            raise self.error(w, f'unsupported geometry {shape.tag!r}{extra}; supported: '
                             f'{", ".join(SUPPORTED_GEOMETRY)}')

        def child(tag, n):
            c = shape.find(tag)
            if c is None:
                raise self.error(w, f'missing <{tag}>')
            return self.floats(c, n, f'{w}/{tag}')

        if shape.tag == 'box':
            size = child('size', 3)
        elif shape.tag == 'cylinder':
            size = child('radius', 1) + child('length', 1)
        elif shape.tag == 'sphere':
            size = child('radius', 1)
        else:
            normal = child('normal', 3) if shape.find('normal') is not None else (0.0, 0.0, 1.0)
            extent = child('size', 2) if shape.find('size') is not None else (100.0, 100.0)
            size = normal + extent
        if shape.tag != 'plane' and min(size) <= 0.0:
            raise self.error(w, f'sizes must be positive, got {size}')
        return shape.tag, size

    def model(self, el, parent_t: np.ndarray, prefix: str, static: bool, where: str):
        name = el.get('name', '')
        where = f'{where}/model[{name}]'
        full = f'{prefix}::{name}' if prefix else name
        static = static or (el.findtext('static', 'false').strip().lower() in ('true', '1'))
        t_model = parent_t @ self.pose(el, where)
        if el.find('include') is not None:
            raise self.error(f'{where}/include', '<include> is not supported (flatten the world)')
        out = []
        for link in el.findall('link'):
            lname = link.get('name', '')
            lw = f'{where}/link[{lname}]'
            t_link = t_model @ self.pose(link, lw)
            for col in link.findall('collision'):
                cname = col.get('name', '')
                cw = f'{lw}/collision[{cname}]'
                kind, size = self.geometry(col, cw)
                mu = col.findtext('surface/friction/ode/mu')
                out.append(Collision(full, lname, cname, kind, size, t_link @ self.pose(col, cw),
                                     static, float(mu) if mu is not None else None))
        for sub in el.findall('model'):
            out.extend(self.model(sub, t_model, full, static, where))
        return out


def parse_world(text: str, path: str = '<string>') -> World:
    """Parse SDF text (see the module docstring); ``path`` only names the source in errors."""
    parser = _Parser(path)
    try:
        root = ET.fromstring(text)
    except ET.ParseError as e:
        raise SdfError(f'{path}: not well-formed XML: {e}') from None
    if root.tag != 'sdf':
        raise parser.error(f'/{root.tag}', 'the root element must be <sdf>')
    world = root.find('world')
    if world is None:
        raise parser.error('/sdf', 'no <world> element')
    wname = world.get('name', '')
    where = f'/sdf/world[{wname}]'
    if world.find('include') is not None:
        raise parser.error(f'{where}/include', '<include> is not supported (flatten the world)')
    cols = []
    for m in world.findall('model'):
        cols.extend(parser.model(m, np.eye(4), '', False, where))
    try:
        actors = parse_actors(text, path) if '<actor' in text else ()   # a second parse
    except ActorError as e:
        raise SdfError(str(e)) from None
    return World(wname, path, tuple(cols), actors)


def load_world(path: str | Path) -> World:
    """Read and parse an SDF world file; :class:`SdfError` if unreadable or unsupported."""
    try:
        text = Path(path).read_text()
    except OSError as e:
        raise SdfError(f'{path}: cannot read the world file: {e.strerror or e}') from None
    return parse_world(text, str(path))


# ----------------------------------------------------------------------- 2-D ground truth

def world_footprints(world: World, z: float | None = None,
                     min_top: float = 0.01) -> list[Rect | Circle]:
    """The obstacles' outlines in the x-y plane (planes, i.e. the ground, excluded).

    Boxes become :class:`Rect` (their yaw; roll and pitch are taken as zero, as for walls),
    upright cylinders and spheres :class:`Circle`. With ``z`` [m], only shapes whose vertical
    extent contains that height (e.g. the lidar's) are kept; otherwise those whose top is above
    ``min_top`` [m].
    """
    out: list[Rect | Circle] = []
    for c in world.collisions:
        if c.kind == 'plane':
            continue
        cz = c.transform[2, 3]
        if c.kind == 'box':
            half_h = 0.5 * float(np.abs(c.transform[2, :3]) @ np.asarray(c.size))
        elif c.kind == 'cylinder':
            half_h = 0.5 * c.size[1]
        else:
            half_h = c.size[0]
        lo, hi = cz - half_h, cz + half_h
        if (z is not None and not lo <= z <= hi) or (z is None and hi < min_top):
            continue
        name = f'{c.model}/{c.link}'
        cx, cy = float(c.transform[0, 3]), float(c.transform[1, 3])
        if c.kind == 'box':
            out.append(Rect(cx, cy, float(c.size[0]), float(c.size[1]), c.yaw, name))
        else:
            out.append(Circle(cx, cy, float(c.size[0]), name))
    return out


def _segments(shapes) -> tuple[np.ndarray, np.ndarray]:
    """Edges of the rectangles as (M, 2) start points and (M, 2) end points."""
    rects = [s for s in shapes if isinstance(s, Rect)]
    if not rects:
        return np.zeros((0, 2)), np.zeros((0, 2))
    corners = np.stack([r.corners() for r in rects])          # (R, 4, 2)
    return corners.reshape(-1, 2), np.roll(corners, -1, axis=1).reshape(-1, 2)


def _circles(shapes) -> np.ndarray:
    cs = [(s.cx, s.cy, s.radius) for s in shapes if isinstance(s, Circle)]
    return np.array(cs, dtype=float).reshape(-1, 3)


def _inside_rects(shapes, pts: np.ndarray) -> np.ndarray:
    inside = np.zeros(len(pts), dtype=bool)
    for r in shapes:
        if isinstance(r, Rect):
            uv = inverse_transform_points((r.cx, r.cy, r.yaw), pts)
            inside |= (np.abs(uv[:, 0]) <= r.length / 2.0) & (np.abs(uv[:, 1]) <= r.width / 2.0)
    return inside


def distance_to_walls(shapes, points) -> np.ndarray:
    """Exact 2-D distance [m] from each point (N, 2) to the nearest footprint (0 inside one)."""
    pts = np.atleast_2d(np.asarray(points, dtype=float))
    best = np.full(len(pts), np.inf)
    a, b = _segments(shapes)
    if len(a):
        ab = b - a                                             # (M, 2)
        ap = pts[:, None, :] - a[None, :, :]                   # (N, M, 2)
        t = np.clip(np.einsum('nmk,mk->nm', ap, ab) / np.einsum('mk,mk->m', ab, ab), 0.0, 1.0)
        d = np.linalg.norm(ap - t[..., None] * ab[None], axis=-1)
        best = np.minimum(best, d.min(axis=1))
        best[_inside_rects(shapes, pts)] = 0.0
    circ = _circles(shapes)
    if len(circ):
        d = np.linalg.norm(pts[:, None, :] - circ[None, :, :2], axis=-1) - circ[None, :, 2]
        best = np.minimum(best, np.maximum(d, 0.0).min(axis=1))
    return best


def raycast_2d(shapes, origin, angles, max_range: float) -> np.ndarray:
    """Range [m] along each ray from ``origin`` (2,) at world ``angles`` [rad] to the first
    footprint edge; ``inf`` where nothing is hit within ``max_range``. Exact (brute force)."""
    o = np.asarray(origin, dtype=float)[:2]
    ang = np.atleast_1d(np.asarray(angles, dtype=float))
    d = np.stack([np.cos(ang), np.sin(ang)], axis=-1)          # (B, 2)
    best = np.full(len(ang), np.inf)
    a, b = _segments(shapes)
    if len(a):
        e = b - a                                              # (M, 2)
        denom = d[:, None, 0] * e[None, :, 1] - d[:, None, 1] * e[None, :, 0]   # (B, M)
        ao = a - o                                             # (M, 2)
        with np.errstate(divide='ignore', invalid='ignore'):
            t = (ao[None, :, 0] * e[None, :, 1] - ao[None, :, 1] * e[None, :, 0]) / denom
            u = (ao[None, :, 0] * d[:, None, 1] - ao[None, :, 1] * d[:, None, 0]) / denom
        ok = (np.abs(denom) > 1e-12) & (t >= 0.0) & (u >= 0.0) & (u <= 1.0)
        best = np.minimum(best, np.where(ok, t, np.inf).min(axis=1))
    circ = _circles(shapes)
    if len(circ):
        oc = o[None, :] - circ[:, :2]                          # (C, 2)
        bq = d @ oc.T                                          # (B, C)
        cq = np.einsum('ck,ck->c', oc, oc) - circ[:, 2] ** 2   # (C,)
        disc = bq ** 2 - cq[None, :]
        with np.errstate(invalid='ignore'):
            sq = np.sqrt(disc)
        t1, t2 = -bq - sq, -bq + sq
        t = np.where(t1 >= 0.0, t1, np.where(t2 >= 0.0, 0.0, np.inf))   # inside -> 0
        t = np.where(disc >= 0.0, t, np.inf)
        best = np.minimum(best, t.min(axis=1))
    best[best > max_range] = np.inf
    return best


def clearance_grid(shapes, origin, resolution: float, width: int, height: int,
                   chunk: int = 20000) -> np.ndarray:
    """Distance [m] from each cell centre of a grid ((height, width), row 0 at ``origin``
    (x, y) [m]) to the nearest footprint (0 inside one)."""
    ix, iy = np.meshgrid(np.arange(width), np.arange(height))
    grid = GridGeometry(origin[0], origin[1], resolution, width, height)
    centres = np.stack(grid.cell_to_world(ix.ravel(), iy.ravel()), axis=1)
    dist = np.empty(len(centres))
    for i in range(0, len(centres), chunk):
        dist[i:i + chunk] = distance_to_walls(shapes, centres[i:i + chunk])
    return dist.reshape(height, width)


def rasterize(shapes, origin, resolution: float, width: int, height: int,
              chunk: int = 20000) -> np.ndarray:
    """Ground-truth occupancy of a grid: (height, width) bool, row 0 at ``origin`` (x, y) [m]
    (map_server's cell order before the image flip). A cell is occupied when its centre is
    inside a footprint or within half a cell of one."""
    return clearance_grid(shapes, origin, resolution, width, height, chunk) <= resolution / 2.0


def reachable(shapes, origin, resolution: float, width: int, height: int, start,
              clearance: float) -> np.ndarray:
    """Where a robot's centre can go from ``start`` (x, y) [m]: the cells of a grid ((height,
    width) bool, row 0 at ``origin`` (x, y) [m]) whose centre keeps ``clearance`` [m] from
    every footprint, 4-connected to the start's cell (none if the start is not clear)."""
    from scipy import ndimage
    clear = clearance_grid(shapes, origin, resolution, width, height) >= clearance
    grid = GridGeometry(origin[0], origin[1], resolution, width, height)
    sx, sy = (int(i) for i in grid.world_to_cell(start[0], start[1]))
    if not grid.contains(sx, sy) or not clear[sy, sx]:
        return np.zeros((height, width), dtype=bool)
    labels, _ = ndimage.label(clear)
    return labels == labels[sy, sx]


def outline_clearance(shapes, outline: np.ndarray, pose) -> float:
    """Smallest distance [m] from the outline points (body frame; the robot's is
    ``omni_description.geometry.load_geometry().outline()``) placed at ``pose`` (x, y, yaw) to
    the footprints; 0 when the robot touches or overlaps one."""
    return float(np.min(distance_to_walls(shapes, transform_points(pose, outline))))

