"""costmap_2d's ObstacleLayer: marks sensor hits as lethal and clears the cells rays cross.

Observations are given in the costmap's global frame: the sensor origin and the points of one
scan or cloud, 2-D or with heights (the adapter turns LaserScan, PointCloud and PointCloud2
messages into them with tf). Each source keeps a buffer, as costmap_2d's ObservationBuffer:
points outside the source's [min_obstacle_height, max_obstacle_height] are dropped on arrival;
the latest observation is kept (observation_persistence 0) or all of the last
observation_persistence seconds, and every update uses all that are kept. A source with an
expected_update_rate > 0 that has not delivered for that long is stale (``stale_sources``).
Each update ray-traces the clearing observations first, then marks points closer than
obstacle_range (3-D distance to the sensor) and no higher than the layer's
max_obstacle_height.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from omni_common.bresenham import line_cells
from omni_common.params import Params, from_mapping, names_of, param
from omni_common.se2 import transform_points

from .costs import FREE_SPACE, LETHAL_OBSTACLE, NO_INFORMATION
from .footprint import points_in_polygon
from .grid import Costmap2D
from .layered import Layer, expand_bounds

DATA_TYPES = ("LaserScan", "PointCloud", "PointCloud2")


@dataclass(frozen=True)
class ObservationSource(Params):
    """One entry of ``observation_sources`` (costmap_2d's names and defaults)."""

    name: str = field(metadata={"doc": "the source's name in observation_sources"})
    topic: str = param("", doc="the topic read ('': the source's name)")
    sensor_frame: str = param("", doc="the sensor's frame ('': the message's frame)")
    data_type: str = param("PointCloud", choices=DATA_TYPES, doc='the message type')
    marking: bool = param(True, doc='its hits mark obstacles')
    clearing: bool = param(False, doc='its rays clear the cells they cross')
    obstacle_range: float = param(2.5, ge=0.0, unit="m", doc='marking range')
    raytrace_range: float = param(3.0, ge=0.0, unit="m", doc='clearing range')
    inf_is_valid: bool = param(False, doc='inf ranges clear up to raytrace_range')
    min_obstacle_height: float = param(0.0, unit="m", doc='lower points are dropped')
    max_obstacle_height: float = param(2.0, unit="m", doc='higher points are dropped')
    observation_persistence: float = param(0.0, ge=0.0, unit="s",
            doc='observations kept this long (0: the latest only)')
    # move_base stops the robot while a source is out of date
    expected_update_rate: float = param(0.0, ge=0.0, unit="s",
            doc='a source silent for longer is out of date (0: never checked)')


def stale_sources(sources, last_seen: dict, now: float) -> list[str]:
    """Names of the sources with an ``expected_update_rate`` whose last message (``last_seen``:
    name -> time [s]) is older than it at ``now``, or that never sent one: costmap_2d's
    ``isCurrent`` is false while this is not empty. A message newer than ``now`` (time went
    back) counts as current."""
    return [s.name for s in sources if s.expected_update_rate > 0.0 and
            (s.name not in last_seen or now - last_seen[s.name] > s.expected_update_rate)]


@dataclass(frozen=True)
class ObstacleLayerParams(Params):
    enabled: bool = param(True, doc='the layer is used')
    track_unknown_space: bool = param(False, doc='cells no ray crossed stay unknown, not free')
    footprint_clearing_enabled: bool = param(True, doc="clear the robot's footprint")
    combination_method: int = param(1, choices=(0, 1),
                                    doc='into the master grid: 0 overwrite, 1 maximum')
    max_obstacle_height: float = param(2.0, unit="m", doc='higher points are not marked')
    obstacle_range: float = param(2.5, ge=0.0, unit="m", doc="every source's default")
    raytrace_range: float = param(3.0, ge=0.0, unit="m", doc="every source's default")
    observation_sources: tuple = param((), doc='names of the sources (a string or a list), '
                                       'each read from its namespace')  # of ObservationSource

    def validate(self) -> "ObstacleLayerParams":
        super().validate()
        for src in self.observation_sources:
            try:
                src.validate()
            except ValueError as err:
                raise ValueError(f"observation source {src.name}: {err}") from None
        return self


SEARCHED = ("obstacle_range", "raytrace_range")  # a source's searchParam names


def search_param(namespaces, key: str, default=None):
    """ROS's searchParam then getParam: ``key``'s value in the first of ``namespaces``
    (dicts, innermost first) that has it, else ``default``."""
    for ns in namespaces:
        if isinstance(ns, dict) and key in ns:
            return ns[key]
    return default


def source_names(d: dict) -> list[str]:
    """The names in an obstacle layer's ``observation_sources`` (a string or a list)."""
    names = d.get("observation_sources", "")
    if isinstance(names, (list, tuple)):
        names = " ".join(names)
    return str(names).split()


def observation_sources(d: dict, above=()) -> tuple:
    """The sources of an obstacle layer's namespace ``d``; ``above``: the namespaces above the
    layer's, innermost first (the costmap's, then move_base's, ...)."""
    out = []
    for name in source_names(d):
        spec = dict(d.get(name, {}))
        spec.setdefault("topic", name)
        for key in SEARCHED:
            value = search_param([spec, d, *above], key)
            if value is not None:
                spec[key] = value
        out.append(from_mapping(ObservationSource, spec, name=name).validate())
    return tuple(out)


def obstacle_params(d: dict, above=()) -> ObstacleLayerParams:
    """An obstacle layer's parameters from its namespace ``d`` (its sources' ranges searched
    upwards through ``above``, see ``observation_sources``)."""
    base = from_mapping(ObstacleLayerParams, {k: v for k, v in d.items()
                                              if k != "observation_sources"})
    return dataclasses.replace(base, observation_sources=observation_sources(d, above)
                               ).validate()


def source_schemas(d: dict) -> dict:
    """The namespaces of an obstacle layer's sources and the names each reads."""
    return {src: names_of(ObservationSource) for src in source_names(d)}


@dataclass
class Observation:
    """Sensor origin and points [m] in the costmap's global frame; ranges as the source's.

    Points and origin are (x, y) or (x, y, z); 2-D ones are at height 0 (never filtered).
    """

    origin: tuple
    points: np.ndarray  # (n, 2 or 3) obstacle points (finite hits)
    clear_points: np.ndarray | None = None  # (m, 2 or 3) ray ends for clearing; None = points
    obstacle_range: float = 2.5
    raytrace_range: float = 3.0
    marking: bool = True
    clearing: bool = False
    stamp: float = 0.0  # [s] when it was measured


def _xyz(points) -> np.ndarray:
    """(n, 3) points from (n, 2) or (n, 3) ones (z = 0 where none is given)."""
    pts = np.asarray(points, dtype=float)
    pts = pts.reshape(-1, pts.shape[-1] if pts.ndim > 1 else 2)
    return pts if pts.shape[1] == 3 else np.column_stack([pts, np.zeros(len(pts))])


def within_heights(points, lo: float, hi: float) -> np.ndarray:
    """The points (n, 3) whose z lies in [lo, hi]."""
    pts = _xyz(points)
    return pts[(pts[:, 2] >= lo) & (pts[:, 2] <= hi)]


class ObservationBuffer:
    """One source's recent observations (costmap_2d's ObservationBuffer)."""

    def __init__(self, source: ObservationSource | None = None):
        self.source = source
        self.observations: list[Observation] = []
        self.last_updated: float | None = None  # [s] when the last observation arrived

    def add(self, obs: Observation, now: float) -> None:
        src = self.source
        if src is not None:
            lo, hi = src.min_obstacle_height, src.max_obstacle_height
            obs = dataclasses.replace(
                obs, points=within_heights(obs.points, lo, hi),
                clear_points=None if obs.clear_points is None else
                within_heights(obs.clear_points, lo, hi))
        self.observations.append(obs)
        self.last_updated = now
        self.purge()

    def purge(self) -> None:
        keep = self.source.observation_persistence if self.source is not None else 0.0
        if keep <= 0.0:
            self.observations = self.observations[-1:]
        else:
            self.observations = [o for o in self.observations
                                 if self.last_updated - o.stamp <= keep]

    def reset_last_updated(self, now: float) -> None:
        self.last_updated = now

    def clear(self) -> None:
        self.observations = []


class ObstacleLayer(Layer):
    def __init__(self, params: ObstacleLayerParams | None = None):
        super().__init__()
        self.params = (params or ObstacleLayerParams()).validate()
        self.enabled = self.params.enabled
        self.grid: Costmap2D | None = None
        self.buffers: dict[str, ObservationBuffer] = {
            src.name: ObservationBuffer(src) for src in self.params.observation_sources}
        self._full_update = True  # the whole grid changed (start, reset, clear)

    def on_initialize(self):
        self.match_size()

    def _default(self) -> int:
        return NO_INFORMATION if self.params.track_unknown_space else FREE_SPACE

    def match_size(self):
        m = self.layered.master
        self.grid = Costmap2D(m.size_x, m.size_y, m.resolution, m.origin_x, m.origin_y,
                              self._default())

    def update_origin(self, origin_x, origin_y):
        self.grid.update_origin(origin_x, origin_y)

    def add_observation(self, source: str, obs: Observation, now: float | None = None) -> None:
        """An observation of ``source`` arrived at time ``now`` [s] (default: its stamp)."""
        if source not in self.buffers:
            self.buffers[source] = ObservationBuffer(None)
        self.buffers[source].add(obs, obs.stamp if now is None else now)

    @property
    def observations(self) -> list[Observation]:
        return [o for b in self.buffers.values() for o in b.observations]

    def stale_sources(self, now: float) -> list[str]:
        """Names of the sources silent for longer than their expected_update_rate
        (``stale_sources``; silence counts from ``activate``)."""
        buffers = [b for b in list(self.buffers.values()) if b.source is not None]
        seen = {b.source.name: b.last_updated for b in buffers if b.last_updated is not None}
        return stale_sources([b.source for b in buffers], seen, now)

    def activate(self, now: float) -> None:
        """(Re)started: every source's silence is counted from ``now``."""
        for buf in self.buffers.values():
            buf.reset_last_updated(now)

    def update_bounds(self, robot_x, robot_y, robot_yaw, bounds):
        if self._full_update:
            bounds = self._whole_grid(bounds)
            self._full_update = False
        observations = self.observations
        for obs in observations:
            if obs.clearing:
                bounds = self._raytrace_freespace(obs, bounds)
        for obs in observations:
            if obs.marking:
                bounds = self._mark(obs, bounds)
        if self.params.footprint_clearing_enabled and len(self.layered.footprint):
            bounds = self._clear_footprint(robot_x, robot_y, robot_yaw, bounds)
        return bounds

    def sightings(self) -> list[tuple[float, np.ndarray]]:
        """[(stamp, points)] of the marking observations held now: every hit within the
        sources' heights, at any range (what a tracker of moving bodies reads: the farther it
        sees, the sooner it knows)."""
        return [(o.stamp, _xyz(o.points)) for o in self.observations if o.marking]

    def _mark(self, obs: Observation, bounds):
        pts = _xyz(obs.points)
        origin = np.append(np.asarray(obs.origin, dtype=float), 0.0)[:3]
        d = np.linalg.norm(pts - origin, axis=1)
        pts = pts[(d < obs.obstacle_range) & (pts[:, 2] <= self.params.max_obstacle_height)]
        mx, my, inside = self.grid.world_to_map(pts[:, 0], pts[:, 1])
        if not inside.any():
            return bounds
        self.grid.data[my[inside], mx[inside]] = LETHAL_OBSTACLE
        p = pts[inside]
        return expand_bounds(bounds, p[:, 0].min(), p[:, 1].min(), p[:, 0].max(), p[:, 1].max())

    def _raytrace_freespace(self, obs: Observation, bounds):
        g = self.grid
        ox, oy = obs.origin[0], obs.origin[1]
        x0, y0, inside = g.world_to_map(ox, oy)
        if not inside:
            return bounds
        ends = obs.points if obs.clear_points is None else obs.clear_points
        ends = self._clip_to_grid(ox, oy, _xyz(ends)[:, :2])
        ex, ey, _ = g.world_to_map(ends[:, 0], ends[:, 1])
        ex = np.clip(ex, 0, g.size_x - 1)
        ey = np.clip(ey, 0, g.size_y - 1)
        max_cells = max(0.0, np.ceil(obs.raytrace_range / g.resolution))
        xs, ys = line_cells(int(x0), int(y0), ex, ey, max_cells)
        g.data[ys, xs] = FREE_SPACE
        r = obs.raytrace_range
        return expand_bounds(bounds, ox - r, oy - r, ox + r, oy + r)

    def _clip_to_grid(self, ox, oy, ends):
        """Shorten rays whose end lies off the grid to the grid's border (costmap_2d)."""
        g = self.grid
        lo_x, lo_y = g.origin_x, g.origin_y
        hi_x = lo_x + g.size_x * g.resolution - 1e-9
        hi_y = lo_y + g.size_y * g.resolution - 1e-9
        a = ends[:, 0] - ox
        b = ends[:, 1] - oy
        t = np.ones(len(ends))
        with np.errstate(divide="ignore", invalid="ignore"):
            for lim_lo, lim_hi, delta, o, e in ((lo_x, hi_x, a, ox, ends[:, 0]),
                                                (lo_y, hi_y, b, oy, ends[:, 1])):
                t = np.where(e < lim_lo, np.minimum(t, (lim_lo - o) / delta), t)
                t = np.where(e > lim_hi, np.minimum(t, (lim_hi - o) / delta), t)
        t = np.clip(np.nan_to_num(t, nan=0.0), 0.0, 1.0)
        return np.stack([ox + t * a, oy + t * b], axis=1)

    def _clear_footprint(self, rx, ry, ryaw, bounds):
        poly = transform_points((rx, ry, ryaw), self.layered.footprint)
        mx0, my0, _ = self.grid.world_to_map(poly[:, 0].min(), poly[:, 1].min())
        mx1, my1, _ = self.grid.world_to_map(poly[:, 0].max(), poly[:, 1].max())
        g = self.grid
        xs = np.arange(max(0, mx0), min(g.size_x, mx1 + 1))
        ys = np.arange(max(0, my0), min(g.size_y, my1 + 1))
        if xs.size == 0 or ys.size == 0:
            return bounds
        cx, cy = np.meshgrid(xs, ys)
        wx, wy = g.map_to_world(cx, cy)
        inside = points_in_polygon(wx, wy, poly)
        g.data[cy[inside], cx[inside]] = FREE_SPACE
        return expand_bounds(bounds, poly[:, 0].min(), poly[:, 1].min(), poly[:, 0].max(),
                             poly[:, 1].max())

    def update_costs(self, master, x0, y0, x1, y1):
        src = self.grid.data[y0:y1, x0:x1]
        dst = master.data[y0:y1, x0:x1]
        known = src != NO_INFORMATION
        if self.params.combination_method == 0:
            dst[known] = src[known]
        else:
            take = known & ((dst == NO_INFORMATION) | (dst < src))
            dst[take] = src[take]

    def clear_area(self, x: float, y: float, size: float, invert: bool = False) -> None:
        """Forget obstacles outside (``invert``: inside) the size x size [m] square centred on
        (x, y) (clear_costmap_recovery): those cells become unknown to this layer."""
        self.grid.clear_square(x, y, size, invert)
        self._full_update = True

    def _whole_grid(self, bounds):
        g = self.grid
        return expand_bounds(bounds, g.origin_x, g.origin_y, g.origin_x + g.size_x * g.resolution,
                             g.origin_y + g.size_y * g.resolution)

    def reset(self):
        self.grid.reset()
        for buf in self.buffers.values():
            buf.clear()
        self._full_update = True

