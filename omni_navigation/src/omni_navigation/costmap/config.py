"""costmap_2d's parameters (names and defaults) and the layer stack they describe.

Two styles are accepted, as costmap_2d's Costmap2DROS does:
- plugin style: ``plugins: [{name: static_layer, type: "costmap_2d::StaticLayer"}, ...]`` with
  each layer's parameters under its name. A few costmap-level parameters are copied into each
  layer of a type, over the layer's own (costmap_2d's copyParentParameters; each entry's
  ``handed_down`` in ``layers``).
- pre-plugin (pre-Hydro) style, no ``plugins``: the layers costmap_2d's loadOldParameters
  builds, each with the costmap-level parameters moved into it (``MOVED``): a static layer
  when ``static_map`` is true, an obstacle layer (``map_type`` voxel: a VoxelLayer in ROS, a
  2-D obstacle layer here, warned once) and an inflation layer.
An observation source's ``obstacle_range`` and ``raytrace_range`` are searched upwards as ROS's
searchParam does: the source's namespace, the layer's, the costmap's, then the namespaces above
it (``outer``, e.g. move_base's and the root). A source's other parameters are its own.
"""
from __future__ import annotations

from typing import NamedTuple

from omni_common.params import from_mapping, names_of

from .layered import LayeredCostmap
from .layers import INFLATION, LAYERS, OBSTACLE, STATIC, VOXEL, VOXEL_ONLY
from .obstacle_layer import source_names
from .params import CostmapParams

# costmap-level parameters moved into the pre-Hydro layers (loadOldParameters; an obstacle
# layer also takes each observation source's namespace and observation_sources)
MOVED = {STATIC: LAYERS[STATIC].handed_down, OBSTACLE: LAYERS[OBSTACLE].handed_down,
         VOXEL: LAYERS[OBSTACLE].handed_down + VOXEL_ONLY,
         INFLATION: LAYERS[INFLATION].handed_down}
PRE_HYDRO = ("static_map", "map_type")  # ignored, with costmap_2d's warning, beside plugins


class LayerSpec(NamedTuple):
    name: str
    plugin: str  # the pluginlib type, e.g. costmap_2d::ObstacleLayer
    params: dict  # the layer's namespace, with what the costmap hands down to it

    @property
    def kind(self) -> str:
        return LAYERS[self.plugin].kind


def _footprint_string(value) -> str:
    return value if isinstance(value, str) else repr([list(map(float, p)) for p in value])


def costmap_params(d: dict) -> CostmapParams:
    d = dict(d)
    if "footprint" in d:
        d["footprint"] = _footprint_string(d["footprint"])
    return from_mapping(CostmapParams, d).validate()


def _namespace(d: dict, name: str) -> dict:
    ns = d.get(name, {})
    return dict(ns) if isinstance(ns, dict) else {}


def _given(d: dict, keys) -> dict:
    return {k: d[k] for k in keys if k in d}


def _plugin_spec(d: dict, plugin, warn=None) -> LayerSpec:
    if not isinstance(plugin, dict) or not {"name", "type"} <= set(plugin):
        raise ValueError(f"plugins: each entry needs a name and a type, got {plugin!r}")
    try:
        entry = LAYERS.plugin(str(plugin["type"]), warn)
    except ValueError as err:
        raise ValueError(f"plugins: {err}") from None
    name = str(plugin["name"])
    ns = _namespace(d, name)
    ns.update(_given(d, entry.handed_down))
    if entry.warning and warn is not None:
        warn(f"layer {name}: {entry.warning}")
    return LayerSpec(name, entry.name, ns)


def _plugin_specs(d: dict, warn=None) -> list[LayerSpec]:
    specs = [_plugin_spec(d, plugin, warn) for plugin in d["plugins"]]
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


def make_layer(spec: LayerSpec, above=(), costmap: CostmapParams | None = None):
    """The core layer of ``spec`` (its registry entry's factory); ``above``: the namespaces
    above the layer's, innermost first; ``costmap``: the costmap's parameters, the defaults of
    the entry's ``costmap_defaults``."""
    entry = LAYERS[spec.plugin]
    ns = dict(spec.params)
    for key in entry.costmap_defaults if costmap is not None else ():
        ns.setdefault(key, getattr(costmap, key))
    layer = entry.factory(entry.read_params(ns, above))
    layer.plugin = entry.name
    return layer


def build_costmap(d: dict, warn=None, outer=()) -> tuple[CostmapParams, LayeredCostmap]:
    """The LayeredCostmap that a costmap namespace's parameters (a nested dict) describe.

    ``outer``: the namespaces above the costmap's, innermost first, where an observation
    source's search for its ranges goes on (move_base's, ..., the root's)."""
    params = costmap_params(d)
    specs = layer_specs(d, warn)
    layers = [make_layer(spec, [d, *outer], params) for spec in specs]
    track_unknown = any(layer.keeps_unknown for layer in layers) or params.track_unknown_space
    size_x = int(round(params.width / params.resolution))
    size_y = int(round(params.height / params.resolution))
    layered = LayeredCostmap(params.resolution, size_x, size_y, params.origin_x, params.origin_y,
                             params.rolling_window, track_unknown)
    for spec, layer in zip(specs, layers, strict=True):
        layered.add_layer(layer, spec.name)
    layered.set_footprint(params.footprint_polygon())
    return params, layered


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
        schema.update(LAYERS[OBSTACLE].namespaces(d))
    for spec in layer_specs(d):
        schema[spec.name] = LAYERS[spec.plugin].schema(spec.params)
    return schema
