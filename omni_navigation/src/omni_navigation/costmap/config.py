"""costmap_2d's parameters (names and defaults) and the layer stack they describe.

Two styles are accepted, as costmap_2d does:
- plugin style: ``plugins: [{name: static_layer, type: "costmap_2d::StaticLayer"}, ...]`` with
  each layer's parameters under its name;
- pre-plugin (pre-Hydro) style: ``static_map: true`` adds a static layer, an obstacle layer reads
  ``obstacle_range``, ``raytrace_range`` and ``observation_sources`` from the costmap's own
  namespace, and an inflation layer reads ``inflation_radius`` and ``cost_scaling_factor`` there.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from omni_common.params import Params, frame, from_mapping, names_of, param

from .. import plugins
from .footprint import footprint_from_radius, pad_footprint, parse_footprint
from .inflation_layer import InflationLayer, InflationLayerParams
from .layered import LayeredCostmap
from .obstacle_layer import ObservationSource, ObstacleLayer, ObstacleLayerParams
from .static_layer import StaticLayer, StaticLayerParams


@dataclass(frozen=True)
class CostmapParams(Params):
    """The costmap's own parameters (costmap_2d's Costmap2DROS)."""

    global_frame: str = frame("map")
    robot_base_frame: str = frame("base_link")
    transform_tolerance: float = param(0.3, ge=0.0, unit="s")
    update_frequency: float = param(5.0, ge=0.0, unit="Hz")
    publish_frequency: float = param(0.0, ge=0.0, unit="Hz")  # 0 = never
    rolling_window: bool = False
    always_send_full_costmap: bool = False
    # (ignored when a static layer sizes a non-rolling map)
    width: float = param(10.0, gt=0.0, unit="m")
    height: float = param(10.0, gt=0.0, unit="m")
    resolution: float = param(0.05, gt=0.0, unit="m/cell")
    origin_x: float = param(0.0, unit="m")
    origin_y: float = param(0.0, unit="m")
    footprint: str = "[]"  # polygon [[x, y], ...] [m] in robot_base_frame; overrides robot_radius
    robot_radius: float = param(0.46, gt=0.0, unit="m")
    footprint_padding: float = param(0.01, unit="m")
    # the master's default is unknown, and the obstacle layers' default (costmap_2d)
    track_unknown_space: bool = False

    def validate(self) -> "CostmapParams":
        super().validate()
        self.footprint_polygon()
        return self

    def footprint_polygon(self):
        """The padded footprint polygon (n, 2) [m]: ``footprint`` if given, else a circle."""
        pts = parse_footprint(self.footprint)
        if len(pts) == 0:
            return footprint_from_radius(self.robot_radius + self.footprint_padding)
        return pad_footprint(pts, self.footprint_padding)


def _footprint_string(value) -> str:
    return value if isinstance(value, str) else repr([list(map(float, p)) for p in value])


def costmap_params(d: dict) -> CostmapParams:
    d = dict(d)
    if "footprint" in d:
        d["footprint"] = _footprint_string(d["footprint"])
    return from_mapping(CostmapParams, d).validate()


def observation_sources(d: dict, defaults: ObstacleLayerParams) -> tuple:
    names = d.get("observation_sources", "")
    if isinstance(names, (list, tuple)):
        names = " ".join(names)
    out = []
    for name in str(names).split():
        spec = dict(d.get(name, {}))
        spec.setdefault("topic", name)
        spec.setdefault("obstacle_range", defaults.obstacle_range)
        spec.setdefault("raytrace_range", defaults.raytrace_range)
        out.append(from_mapping(ObservationSource, spec, name=name).validate())
    return tuple(out)


def obstacle_params(d: dict) -> ObstacleLayerParams:
    base = from_mapping(ObstacleLayerParams, {k: v for k, v in d.items()
                                              if k != "observation_sources"})
    return dataclasses.replace(base, observation_sources=observation_sources(d, base)).validate()


def layer_specs(d: dict, warn=None) -> list[tuple[str, str, dict]]:
    """(name, kind, parameter dict) of each layer, in order, for either parameter style.

    Layer types are pluginlib names (``costmap_2d::ObstacleLayer``; a VoxelLayer acts as an
    obstacle layer on this 2-D robot); an unknown one is a ValueError naming it."""
    if "plugins" in d:
        specs = []
        for plugin in d["plugins"]:
            if not isinstance(plugin, dict) or not {"name", "type"} <= set(plugin):
                raise ValueError(f"plugins: each entry needs a name and a type, got {plugin!r}")
            try:
                kind = plugins.kind(plugins.LAYER, str(plugin["type"]), warn)
            except ValueError as err:
                raise ValueError(f"plugins: {err}") from None
            specs.append((plugin["name"], kind, dict(d.get(plugin["name"], {}))))
        return specs
    specs = []
    if d.get("static_map", False):
        specs.append(("static_layer", "static", dict(d)))
    specs.append(("obstacle_layer", "obstacle", dict(d)))
    specs.append(("inflation_layer", "inflation", dict(d)))
    return specs


def make_layer(kind: str, d: dict):
    if kind == "static":
        return StaticLayer(from_mapping(StaticLayerParams, d))
    if kind == "obstacle":
        return ObstacleLayer(obstacle_params(d))
    return InflationLayer(from_mapping(InflationLayerParams, d))


def build_costmap(d: dict, warn=None) -> tuple[CostmapParams, LayeredCostmap]:
    """The LayeredCostmap that a costmap namespace's parameters (a nested dict) describe."""
    params = costmap_params(d)
    specs = layer_specs(d, warn)
    track_unknown = any(kind == "static" and d_.get("track_unknown_space", True)
                        for _, kind, d_ in specs) or params.track_unknown_space
    size_x = int(round(params.width / params.resolution))
    size_y = int(round(params.height / params.resolution))
    layered = LayeredCostmap(params.resolution, size_x, size_y, params.origin_x, params.origin_y,
                             params.rolling_window, track_unknown)
    for name, kind, layer_params in specs:
        if kind == "obstacle":  # costmap_2d: an obstacle layer tracks unknown space as its map
            layer_params.setdefault("track_unknown_space", params.track_unknown_space)
        layered.add_layer(make_layer(kind, layer_params), name)
    layered.set_footprint(params.footprint_polygon())
    return params, layered


LAYER_PARAMS = {"static": StaticLayerParams, "obstacle": ObstacleLayerParams,
                "inflation": InflationLayerParams}


def _layer_schema(kind: str, d: dict) -> dict:
    """The names a layer reads: its parameters, and for an obstacle layer each source's."""
    schema = names_of(LAYER_PARAMS[kind])
    if kind == "obstacle":
        names = d.get("observation_sources", "")
        if isinstance(names, (list, tuple)):
            names = " ".join(names)
        schema.update({src: names_of(ObservationSource) for src in str(names).split()})
    return schema


def known_parameters(d: dict) -> dict:
    """The schema of a costmap namespace (``omni_common.params.unknown_parameters``): the names
    this costmap reads for its parameters ``d``, in either style."""
    schema = names_of(CostmapParams, extra=("plugins", "static_map"))
    for name, kind, layer_d in layer_specs(d):
        if "plugins" in d:
            schema[name] = _layer_schema(kind, layer_d)
        else:  # the layer's reconfigure server writes <layer name>/... (as ROS's conversion)
            schema.update(_layer_schema(kind, layer_d))
            schema.setdefault(name, names_of(LAYER_PARAMS[kind]))
    return schema
