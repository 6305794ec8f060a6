"""Third-party configuration families in our move_base: TurtleBot3's pre-plugin costmaps and
Husky's plugin costmaps with costmap-level ranges (fixtures in tests/integration/configs, our
own files with those families' parameter names and values).

- an observation source's obstacle_range / raytrace_range are found as ROS's searchParam finds
  them (the reference: rosmaster's own ParamDictionary.search_param on the same tree, after
  costmap_2d's copyParentParameters), from the source's namespace up to the root;
- map_type is accepted (costmap silently; voxel as a 2-D obstacle layer, warned once);
- the families' files raise no unknown-parameter warning but for two misspellings that ROS
  ignores too (named, with the name meant).
"""
from __future__ import annotations

import itertools
from pathlib import Path

import pytest
import yaml
from rosmaster.paramserver import ParamDictionary
from rosmaster.registrations import RegistrationManager

from omni_common.params import unknown_parameters
from omni_navigation.costmap import build_costmap
from omni_navigation.costmap.config import known_parameters as costmap_schema
from omni_navigation.move_base.config import known_parameters, read_config

CONFIGS = Path(__file__).resolve().parents[1] / "integration" / "configs"
LEVELS = ("source", "layer", "costmap", "move_base", "root")
SCAN = {"data_type": "LaserScan", "topic": "scan", "marking": True, "clearing": True}


def merge(dst: dict, src: dict) -> dict:
    """rosparam load into a namespace: dicts merged key by key, the rest replaced."""
    for key, value in src.items():
        if isinstance(value, dict) and isinstance(dst.get(key), dict):
            merge(dst[key], value)
        else:
            dst[key] = value
    return dst


def load(ns: dict, name: str, into: str | None = None) -> None:
    values = yaml.safe_load((CONFIGS / name).read_text())
    merge(ns.setdefault(into, {}) if into else ns, values)


def turtlebot3(model: str = "burger") -> dict:
    """/move_base after TurtleBot3's move_base.launch (its rosparam loads, in its order)."""
    ns = {"base_local_planner": "dwa_local_planner/DWAPlannerROS"}
    for costmap in ("global_costmap", "local_costmap"):
        load(ns, f"turtlebot3/costmap_common_params_{model}.yaml", costmap)
    for name in ("local_costmap_params", "global_costmap_params", "move_base_params",
                 "dwa_local_planner_params_burger", "base_local_planner_params"):
        load(ns, f"turtlebot3/{name}.yaml")
    return ns


def husky() -> dict:
    """/move_base after Husky's move_base.launch (static map, its default planners)."""
    ns = {"base_global_planner": "navfn/NavfnROS",
          "base_local_planner": "dwa_local_planner/DWAPlannerROS"}
    load(ns, "husky/planner.yaml")
    for costmap in ("global_costmap", "local_costmap"):
        load(ns, "husky/costmap_common.yaml", costmap)
    load(ns, "husky/costmap_local.yaml", "local_costmap")
    ns["local_costmap"].update(width=10.0, height=10.0)
    load(ns, "husky/costmap_global_static.yaml", "global_costmap")
    return ns


def ros_search(tree: dict, source_ns: str, key: str, default: float):
    """What costmap_2d's source gets: rosmaster's searchParam from the source's namespace,
    then getParam (the default when nothing is found)."""
    params = ParamDictionary(RegistrationManager(None))
    params.set_param("/", tree)
    found = params.search_param(source_ns, key)
    return default if found is None else params.get_param(found)


def source_of(tree: dict, costmap: str, layer: str):
    mb = tree["move_base"]
    _, lc = build_costmap(mb[costmap], outer=[mb, tree])
    return lc.layer(layer).params.observation_sources[0]


@pytest.mark.parametrize("plugin", ["costmap_2d::ObstacleLayer", "costmap_2d::VoxelLayer"])
def test_source_ranges_are_searched_upwards_as_ros_does(plugin):
    # every combination of the five levels holding obstacle_range (and a raytrace_range at the
    # next one up), each level its own value
    for n in range(len(LEVELS) + 1):
        for levels in itertools.combinations(range(len(LEVELS)), n):
            values = {i: 1.0 + i for i in levels}
            nss = [dict(SCAN), {"observation_sources": "laser"},
                   {"plugins": [{"name": "obst", "type": plugin}]}, {}, {}]
            for i, v in values.items():
                nss[i]["obstacle_range"] = v
                nss[(i + 1) % len(LEVELS)]["raytrace_range"] = 10.0 + i
            source, layer, costmap, move_base, root = nss
            layer["laser"] = source
            costmap["obst"] = layer
            move_base["local_costmap"] = costmap
            root["move_base"] = move_base
            got = source_of(root, "local_costmap", "obst")
            # the reference sees the tree as costmap_2d leaves it: an ObstacleLayer gets the
            # costmap's ranges copied over its own (copyParentParameters); a VoxelLayer not
            ref_tree = yaml.safe_load(yaml.safe_dump(root))
            if plugin == "costmap_2d::ObstacleLayer":
                c = ref_tree["move_base"]["local_costmap"]
                c["obst"].update({k: c[k] for k in ("obstacle_range", "raytrace_range")
                                  if k in c})
            ns = "/move_base/local_costmap/obst/laser"
            assert (got.obstacle_range, got.raytrace_range) == (
                ros_search(ref_tree, ns, "obstacle_range", 2.5),
                ros_search(ref_tree, ns, "raytrace_range", 3.0)), (plugin, levels)


def test_pre_plugin_ranges_and_sources_move_into_the_obstacle_layer():
    tb3 = turtlebot3()
    for costmap, layers in (("global_costmap", ["static_layer", "obstacle_layer",
                                                "inflation_layer"]),
                            ("local_costmap", ["obstacle_layer", "inflation_layer"])):
        warnings = []
        _, lc = build_costmap(tb3[costmap], warn=warnings.append)
        assert [layer.name for layer in lc.layers] == layers and warnings == []
        src = lc.layer("obstacle_layer").params.observation_sources[0]
        assert (src.name, src.topic, src.sensor_frame, src.data_type) == (
            "scan", "scan", "base_scan", "LaserScan")
        assert (src.obstacle_range, src.raytrace_range, src.marking, src.clearing) == (
            3.0, 3.5, True, True)
        infl = lc.layer("inflation_layer").params
        assert (infl.inflation_radius, infl.cost_scaling_factor) == (1.0, 3.0)
    # loadOldParameters moves only its list: a costmap-level combination_method stays unread
    _, lc = build_costmap(dict(tb3["local_costmap"], combination_method=0))
    assert lc.layer("obstacle_layer").params.combination_method == 1
    assert ("local_costmap/combination_method", "") in unknown_parameters(
        {"local_costmap": dict(tb3["local_costmap"], combination_method=0)},
        {"local_costmap": costmap_schema(tb3["local_costmap"])})


def test_husky_costmap_level_ranges_reach_the_laser():
    hk = husky()
    _, lc = build_costmap(hk["local_costmap"])
    assert [layer.name for layer in lc.layers] == ["obstacles_laser", "inflation"]
    src = lc.layer("obstacles_laser").params.observation_sources[0]
    assert (src.obstacle_range, src.raytrace_range, src.inf_is_valid, src.topic) == (
        5.5, 6.0, True, "front/scan")
    assert lc.layer("inflation").params.inflation_radius == 1.0
    assert lc.master.size_x == 200  # 10 m at 0.05 m
    _, gc = build_costmap(hk["global_costmap"])
    assert [layer.name for layer in gc.layers] == ["static", "inflation"]
    assert gc.layer("static").params.map_topic == "/map"
    assert gc.layer("static").params.subscribe_to_updates


def test_map_type_costmap_silent_voxel_a_2d_obstacle_layer_warned_once():
    base = turtlebot3()["local_costmap"]
    warnings = []
    build_costmap(base, warn=warnings.append)
    assert base["map_type"] == "costmap" and warnings == []
    voxel = dict(base, map_type="voxel", z_voxels=10, origin_z=0.0, publish_voxel_map=True)
    _, lc = build_costmap(voxel, warn=warnings.append)
    assert type(lc.layer("obstacle_layer")).__name__ == "ObstacleLayer"
    assert lc.layer("obstacle_layer").params.observation_sources[0].obstacle_range == 3.0
    assert len(warnings) == 1 and "map_type voxel" in warnings[0], warnings
    assert "z_voxels" in warnings[0] and "2-D costmap_2d::ObstacleLayer" in warnings[0]
    assert unknown_parameters(voxel, costmap_schema(voxel)) == []
    # beside plugins, static_map and map_type are unused, with costmap_2d's warning
    warnings.clear()
    plugin_style = dict(husky()["local_costmap"], map_type="costmap", static_map=False)
    build_costmap(plugin_style, warn=warnings.append)
    assert warnings == ["pre-Hydro parameter static_map unused since plugins is provided "
                        "(as costmap_2d)", "pre-Hydro parameter map_type unused since "
                        "plugins is provided (as costmap_2d)"]


@pytest.mark.parametrize("family", ["burger", "waffle", "husky"])
def test_families_warn_only_about_what_ros_ignores_too(family):
    ns = husky() if family == "husky" else turtlebot3(family)
    warnings = []
    read_config(ns, warn=warnings.append)
    for costmap in ("global_costmap", "local_costmap"):
        build_costmap(ns[costmap], warn=warnings.append)
    assert warnings == []
    unknown = unknown_parameters(ns, known_parameters(ns))
    if family == "husky":  # misspelt in Husky's planner.yaml; ROS reads neither
        assert unknown == [("DWAPlannerROS/acc_lim_th", "DWAPlannerROS/acc_lim_theta"),
                           ("recovery_behaviour_enabled", "recovery_behavior_enabled")]
    else:
        assert unknown == []


def test_searched_names_above_the_costmaps_and_layer_namespaces_in_one_costmap_only():
    ns = husky()
    ns["obstacle_range"] = 4.0  # found by the sources' search from move_base's namespace
    assert unknown_parameters(ns, known_parameters(ns))[0][0] == "DWAPlannerROS/acc_lim_th"
    # obstacles_laser is the local costmap's layer: accepted in the global one (a file loaded
    # into both); a namespace that is no costmap's layer is still reported
    ns["global_costmap"]["obstacle_laser"] = {"observation_sources": "laser"}
    assert ("global_costmap/obstacle_laser", "global_costmap/obstacles_laser") in \
        unknown_parameters(ns, known_parameters(ns))
