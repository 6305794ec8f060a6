"""costmap_2d's parameters (names and defaults) and the layer stack they describe.

Two styles are accepted, as costmap_2d's Costmap2DROS does:
- plugin style: ``plugins: [{name: static_layer, type: "costmap_2d::StaticLayer"}, ...]`` with
  each layer's parameters under its name. A few costmap-level parameters are copied into each
  layer of a type, over the layer's own (costmap_2d's copyParentParameters; ``HANDED_DOWN``).
- pre-plugin (pre-Hydro) style, no ``plugins``: the layers costmap_2d's loadOldParameters
  builds, each with the costmap-level parameters moved into it (``MOVED``): a static layer
  when ``static_map`` is true, an obstacle layer (``map_type`` voxel: a VoxelLayer in ROS, a
  2-D obstacle layer here, warned once) and an inflation layer.
An observation source's ``obstacle_range`` and ``raytrace_range`` are searched upwards as ROS's
searchParam does: the source's namespace, the layer's, the costmap's, then the namespaces above
it (``outer``, e.g. move_base's and the root). A source's other parameters are its own.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import NamedTuple

from omni_common.params import Params, frame, from_mapping, names_of, param

from .. import plugins
from .footprint import footprint_from_radius, pad_footprint, parse_footprint
from .inflation_layer import InflationLayer, InflationLayerParams
from .layered import LayeredCostmap
from .obstacle_layer import ObservationSource, ObstacleLayer, ObstacleLayerParams
from .static_layer import StaticLayer, StaticLayerParams

STATIC, OBSTACLE, VOXEL, INFLATION = ("costmap_2d::StaticLayer", "costmap_2d::ObstacleLayer",
                                      "costmap_2d::VoxelLayer", "costmap_2d::InflationLayer")
# a VoxelLayer's own parameters (VoxelPlugin.cfg, publish_voxel_map): accepted, not used here
VOXEL_ONLY = ("origin_z", "z_resolution", "z_voxels", "mark_threshold", "unknown_threshold",
              "publish_voxel_map")
# costmap-level parameters copied into each plugin layer of a type (copyParentParameters)
HANDED_DOWN = {
    STATIC: ("map_topic", "unknown_cost_value", "lethal_cost_threshold", "track_unknown_space"),
    OBSTACLE: ("max_obstacle_height", "raytrace_range", "obstacle_range", "track_unknown_space"),
    VOXEL: VOXEL_ONLY,
    INFLATION: ("cost_scaling_factor", "inflation_radius"),
}
# costmap-level parameters moved into the pre-Hydro layers (loadOldParameters; an obstacle
# layer also takes each observation source's namespace and observation_sources)
MOVED = {STATIC: HANDED_DOWN[STATIC], OBSTACLE: HANDED_DOWN[OBSTACLE],
         VOXEL: HANDED_DOWN[OBSTACLE] + VOXEL_ONLY, INFLATION: HANDED_DOWN[INFLATION]}
PRE_HYDRO = ("static_map", "map_type")  # ignored, with costmap_2d's warning, beside plugins
SEARCHED = ("obstacle_range", "raytrace_range")  # a source's searchParam names
KINDS = {STATIC: "static", OBSTACLE: "obstacle", VOXEL: "obstacle", INFLATION: "inflation"}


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


class LayerSpec(NamedTuple):
    name: str
    plugin: str  # the pluginlib type, e.g. costmap_2d::ObstacleLayer
    params: dict  # the layer's namespace, with what the costmap hands down to it

    @property
    def kind(self) -> str:
        return KINDS[self.plugin]


def _footprint_string(value) -> str:
    return value if isinstance(value, str) else repr([list(map(float, p)) for p in value])


def costmap_params(d: dict) -> CostmapParams:
    d = dict(d)
    if "footprint" in d:
        d["footprint"] = _footprint_string(d["footprint"])
    return from_mapping(CostmapParams, d).validate()


def search_param(namespaces, key: str, default=None):
    """ROS's searchParam then getParam: ``key``'s value in the first of ``namespaces``
    (dicts, innermost first) that has it, else ``default``."""
    for ns in namespaces:
        if isinstance(ns, dict) and key in ns:
            return ns[key]
    return default


def source_names(d: dict) -> list[str]:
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
    base = from_mapping(ObstacleLayerParams, {k: v for k, v in d.items()
                                              if k != "observation_sources"})
    return dataclasses.replace(base, observation_sources=observation_sources(d, above)
                               ).validate()


def _namespace(d: dict, name: str) -> dict:
    ns = d.get(name, {})
    return dict(ns) if isinstance(ns, dict) else {}


def _given(d: dict, keys) -> dict:
    return {k: d[k] for k in keys if k in d}


def _plugin_specs(d: dict, warn=None) -> list[LayerSpec]:
    specs = []
    for plugin in d["plugins"]:
        if not isinstance(plugin, dict) or not {"name", "type"} <= set(plugin):
            raise ValueError(f"plugins: each entry needs a name and a type, got {plugin!r}")
        try:
            lookup = plugins.resolve(plugins.LAYER, str(plugin["type"]), warn)
        except ValueError as err:
            raise ValueError(f"plugins: {err}") from None
        name = str(plugin["name"])
        ns = _namespace(d, name)
        ns.update(_given(d, HANDED_DOWN[lookup]))
        specs.append(LayerSpec(name, lookup, ns))
        if lookup == VOXEL and warn is not None:
            warn(f"layer {name}: {VOXEL} runs as a 2-D {OBSTACLE} (no voxel grid: "
                 f"{', '.join(VOXEL_ONLY)} are not used)")
    for key in PRE_HYDRO:
        if key in d and warn is not None:
            warn(f"pre-Hydro parameter {key} unused since plugins is provided (as costmap_2d)")
    return specs


def _pre_hydro_specs(d: dict, warn=None) -> list[LayerSpec]:
    """costmap_2d's loadOldParameters: the layers and the parameters moved into each."""
    specs = []
    if d.get("static_map", False) is True:
        specs.append(("static_layer", STATIC, MOVED[STATIC]))
    voxel = d.get("map_type") == "voxel"
    if voxel and warn is not None:
        warn(f"map_type voxel: obstacle_layer is a 2-D {OBSTACLE} here, not a {VOXEL} (no "
             f"voxel grid: {', '.join(VOXEL_ONLY)} are not used)")
    sources = tuple(source_names(d)) + ("observation_sources",)
    specs.append(("obstacle_layer", VOXEL if voxel else OBSTACLE,
                  MOVED[VOXEL if voxel else OBSTACLE] + sources))
    specs.append(("inflation_layer", INFLATION, MOVED[INFLATION]))
    out = []
    for name, lookup, keys in specs:
        ns = _namespace(d, name)
        ns.update(_given(d, keys))
        out.append(LayerSpec(name, lookup, ns))
    return out


def layer_specs(d: dict, warn=None) -> list[LayerSpec]:
    """The layers, in order, for either parameter style (see the module doc).

    Layer types are pluginlib names (``costmap_2d::ObstacleLayer``; a VoxelLayer acts as an
    obstacle layer on this 2-D robot, warned); an unknown one is a ValueError naming it."""
    return _plugin_specs(d, warn) if "plugins" in d else _pre_hydro_specs(d, warn)


def make_layer(spec: LayerSpec, above=()):
    if spec.kind == "static":
        return StaticLayer(from_mapping(StaticLayerParams, spec.params))
    if spec.kind == "obstacle":
        return ObstacleLayer(obstacle_params(spec.params, above))
    return InflationLayer(from_mapping(InflationLayerParams, spec.params))


def build_costmap(d: dict, warn=None, outer=()) -> tuple[CostmapParams, LayeredCostmap]:
    """The LayeredCostmap that a costmap namespace's parameters (a nested dict) describe.

    ``outer``: the namespaces above the costmap's, innermost first, where an observation
    source's search for its ranges goes on (move_base's, ..., the root's)."""
    params = costmap_params(d)
    specs = layer_specs(d, warn)
    track_unknown = any(s.kind == "static" and s.params.get("track_unknown_space", True)
                        for s in specs) or params.track_unknown_space
    size_x = int(round(params.width / params.resolution))
    size_y = int(round(params.height / params.resolution))
    layered = LayeredCostmap(params.resolution, size_x, size_y, params.origin_x, params.origin_y,
                             params.rolling_window, track_unknown)
    for spec in specs:
        if spec.kind == "obstacle":  # its default: the costmap's track_unknown_space
            spec.params.setdefault("track_unknown_space", params.track_unknown_space)
        layered.add_layer(make_layer(spec, [d, *outer]), spec.name)
    layered.set_footprint(params.footprint_polygon())
    return params, layered


LAYER_PARAMS = {"static": StaticLayerParams, "obstacle": ObstacleLayerParams,
                "inflation": InflationLayerParams}


def _layer_schema(spec: LayerSpec) -> dict:
    """The names a layer reads: its parameters, and for an obstacle layer each source's."""
    extra = VOXEL_ONLY if spec.plugin == VOXEL else ()
    schema = names_of(LAYER_PARAMS[spec.kind], extra=extra)
    if spec.kind == "obstacle":
        schema.update({src: names_of(ObservationSource) for src in source_names(spec.params)})
    return schema


def known_parameters(d: dict, sibling_layers=()) -> dict:
    """The schema of a costmap namespace (``omni_common.params.unknown_parameters``): the names
    this costmap reads for its parameters ``d``, in either style. The parameters costmap_2d
    hands down to a type of layer are known whatever layers there are (unused without one, as
    in ROS); so are the namespaces named ``sibling_layers`` (the other costmap's layers, from a
    file loaded into both costmaps)."""
    handed = {k for keys in MOVED.values() for k in keys}
    schema = names_of(CostmapParams, extra=("plugins", *PRE_HYDRO, *sorted(handed)))
    schema.update({name: None for name in sibling_layers})
    if "plugins" not in d:  # moved into the obstacle layer with its sources' namespaces
        schema["observation_sources"] = None
        schema.update({src: names_of(ObservationSource) for src in source_names(d)})
    for spec in layer_specs(d):
        schema[spec.name] = _layer_schema(spec)
    return schema
