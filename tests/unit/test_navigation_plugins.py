"""Plugin names resolve as ROS's pluginlib names do; an unknown one is an error listing the
known ones."""
import dataclasses

import numpy as np
import pytest

from omni_common.params import Params, from_mapping, names_of, param
from omni_navigation import plugins
from omni_navigation.costmap import LETHAL_OBSTACLE, build_costmap
from omni_navigation.costmap import config as costmap_config
from omni_navigation.costmap.layered import Layer
from omni_navigation.costmap.layers import LAYERS, LayerPlugin
from omni_navigation.dwa import DWAParams
from omni_navigation.local_planner.critics import CRITICS, TrajectoryCritic
from omni_navigation.move_base import MoveBaseParams, Recovery, recovery_specs
from omni_navigation.move_base.config import known_parameters
from omni_navigation.move_base.params import RotateRecoveryParams
from omni_navigation.move_base.planners import GLOBAL_PLANNERS, LOCAL_PLANNERS
from omni_navigation.move_base.recovery import RECOVERIES, RecoveryServices
from omni_navigation.pluginlib import Registry

ROS_NAMES = {
    plugins.GLOBAL_PLANNER: {"navfn/NavfnROS": "navfn",
                             "global_planner/GlobalPlanner": "global_planner"},
    plugins.LOCAL_PLANNER: {"dwa_local_planner/DWAPlannerROS": "dwa",
                            "base_local_planner/TrajectoryPlannerROS": "trajectory"},
    plugins.LAYER: {"costmap_2d::StaticLayer": "static", "costmap_2d::ObstacleLayer": "obstacle",
                    "costmap_2d::InflationLayer": "inflation",
                    "costmap_2d::VoxelLayer": "obstacle"},
    plugins.RECOVERY: {"clear_costmap_recovery/ClearCostmapRecovery": "clear_costmap",
                       "rotate_recovery/RotateRecovery": "rotate"},
}


@pytest.mark.parametrize("category", list(ROS_NAMES))
def test_every_ros_name_resolves(category):
    for name, kind in ROS_NAMES[category].items():
        assert plugins.kind(category, name) == kind
    assert set(plugins.PLUGINS[category]) == set(ROS_NAMES[category])


def test_class_names_are_the_parameter_namespaces():
    assert plugins.class_name("navfn/NavfnROS") == "NavfnROS"
    assert plugins.class_name("base_local_planner/TrajectoryPlannerROS") == \
        "TrajectoryPlannerROS"
    assert plugins.class_name("costmap_2d::InflationLayer") == "InflationLayer"
    assert MoveBaseParams(base_global_planner="global_planner/GlobalPlanner").planner_name == \
        "GlobalPlanner"


def test_short_names_warn_and_unknown_names_list_the_known():
    warnings = []
    assert plugins.resolve(plugins.RECOVERY, "RotateRecovery", warnings.append) == \
        "rotate_recovery/RotateRecovery"
    assert "deprecated" in warnings[0] and "'rotate_recovery/RotateRecovery'" in warnings[0]
    with pytest.raises(ValueError, match=r"unknown local planner plugin "
                                         r"'teb_local_planner/TebLocalPlannerROS' \(known: "
                                         r"base_local_planner/TrajectoryPlannerROS, "
                                         r"dwa_local_planner/DWAPlannerROS\)"):
        plugins.resolve(plugins.LOCAL_PLANNER, "teb_local_planner/TebLocalPlannerROS")
    with pytest.raises(ValueError, match=r"plugins: unknown costmap layer plugin "
                                         r"'costmap_2d::RangeSensorLayer' \(known: "
                                         r"costmap_2d::StaticLayer, "):
        build_costmap({"plugins": [{"name": "sonar", "type": "costmap_2d::RangeSensorLayer"}]})


# --- the registries: one entry per plugin, everything it needs in one place -----------------

def test_every_category_has_its_registry():
    assert plugins.REGISTRIES == {plugins.GLOBAL_PLANNER: GLOBAL_PLANNERS,
                                  plugins.LOCAL_PLANNER: LOCAL_PLANNERS,
                                  plugins.RECOVERY: RECOVERIES, plugins.LAYER: LAYERS,
                                  plugins.CRITIC: CRITICS}
    for category, registry in plugins.REGISTRIES.items():
        for plugin in registry.plugins:
            for name in plugin.names:
                assert registry.plugin(name) is plugin
                assert plugins.kind(category, name) == plugin.kind


def test_every_layer_entry_builds_its_layer_and_names_its_ros_side():
    for plugin in LAYERS.plugins:
        params = plugin.read_params({})
        layer = plugin.factory(params)
        assert isinstance(layer, Layer) and isinstance(params, plugin.params)
        assert plugin.reconfigure.params is plugin.params
        for key in plugin.handed_down + plugin.costmap_defaults:
            assert key in plugin.schema({}), (plugin.name, key)
    assert LAYERS["costmap_2d::InflationLayer"].binding is None
    for name, cls in (("costmap_2d::StaticLayer", "StaticLayerROS"),
                      ("costmap_2d::ObstacleLayer", "ObstacleLayerROS"),
                      ("costmap_2d::VoxelLayer", "ObstacleLayerROS")):
        binding = LAYERS[name].binding_class()
        assert binding.__name__ == cls and callable(binding.on_initialize)


def test_every_planner_entry_builds_its_planner_and_names_its_ros_side():
    for registry, binding in ((GLOBAL_PLANNERS, "plan"), (LOCAL_PLANNERS, "compute")):
        for plugin in registry.plugins:
            params = plugin.read_params({})
            core = plugin.factory(params)
            assert core.params == params and isinstance(params, plugin.params)
            assert hasattr(plugin.binding_class(), "make_plan" if binding == "plan" else
                           "compute")
            if plugin.reconfigure is not None:
                assert plugin.reconfigure.params is plugin.params
    assert GLOBAL_PLANNERS["navfn/NavfnROS"].read_params({"cost_factor": 3.0}).cost_factor == 0.8
    assert LOCAL_PLANNERS["dwa_local_planner/DWAPlannerROS"].read_params(
        {"max_rot_vel": 0.7}).max_vel_theta == 0.7  # a legacy name through the entry's aliases


def test_every_recovery_and_critic_entry_builds_its_core():
    services = RecoveryServices(lambda name, params: None, lambda yaws: False)
    for plugin in RECOVERIES.plugins:
        params = plugin.read_params({}, {})
        assert isinstance(plugin.factory("r", params, services), Recovery)
    for plugin in CRITICS.plugins:
        assert isinstance(plugin.factory(DWAParams()), TrajectoryCritic)
    assert set(CRITICS) == set(DWAParams().critics) | {"UnknownSpeed", "MovingObstacle"}


def test_schemas_come_from_the_parameters_classes():
    schema = known_parameters({})
    for registry in (GLOBAL_PLANNERS, LOCAL_PLANNERS):
        for plugin in registry.plugins:
            fields = names_of(plugin.params)
            assert fields.keys() <= schema[plugin.class_name].keys()
    own = {f.name for f in dataclasses.fields(RotateRecoveryParams)} - {
        "max_rotational_vel", "min_rotational_vel", "acc_lim_th", "tolerance"}
    assert set(schema["rotate_recovery"]) == own == {"sim_granularity", "frequency"}
    assert set(schema["conservative_reset"]) == set(names_of(
        RECOVERIES["clear_costmap_recovery/ClearCostmapRecovery"].params))


UNKNOWN = [  # (what reads the name, the whole message it raises today)
    (lambda: plugins.resolve(plugins.GLOBAL_PLANNER, "carrot_planner/CarrotPlanner"),
     "unknown global planner plugin 'carrot_planner/CarrotPlanner' (known: navfn/NavfnROS, "
     "global_planner/GlobalPlanner)"),
    (lambda: recovery_specs({"recovery_behaviors": [{"name": "s", "type": "Spin"}]},
                            MoveBaseParams(), 0.2),
     "unknown recovery behaviour plugin 'Spin' (known: clear_costmap_recovery/"
     "ClearCostmapRecovery, rotate_recovery/RotateRecovery)"),
    (lambda: CRITICS.resolve("Spin"), "unknown critic 'Spin' (known: Oscillation, "
     "ObstacleFootprint, PathDist, GoalDist, PathAlign, GoalAlign, Twirling, UnknownSpeed, "
     "MovingObstacle)"),
    (lambda: MoveBaseParams(base_global_planner="x/Y").validate(),
     "parameter ~base_global_planner = 'x/Y' is out of range: accepted a global planner "
     "plugin: navfn/NavfnROS, global_planner/GlobalPlanner"),
]


@pytest.mark.parametrize("read, message", UNKNOWN)
def test_unknown_names_give_todays_errors_in_every_extension_point(read, message):
    with pytest.raises(ValueError) as err:
        read()
    assert str(err.value) == message


def test_names_without_their_package_still_resolve_everywhere():
    for registry in (GLOBAL_PLANNERS, LOCAL_PLANNERS, RECOVERIES, LAYERS):
        for name in registry:
            warnings = []
            assert registry.resolve(plugins.class_name(name), warnings.append) == name
            assert "deprecated" in warnings[0]


@dataclasses.dataclass(frozen=True)
class KeepOutParams(Params):
    enabled: bool = True
    x0: float = param(0.0, unit="m")
    x1: float = param(0.0, unit="m")


class KeepOutLayer(Layer):
    """A layer a user might add: the cells between x0 and x1 [m] are lethal."""

    def __init__(self, params: KeepOutParams):
        super().__init__()
        self.params = params.validate()

    def update_bounds(self, robot_x, robot_y, robot_yaw, bounds):
        return (min(bounds[0], self.params.x0), -1e9, max(bounds[2], self.params.x1), 1e9)

    def update_costs(self, master, x0, y0, x1, y1):
        wx, _ = master.map_to_world(np.arange(master.size_x), 0)
        cols = (wx >= self.params.x0) & (wx <= self.params.x1)
        master.data[:, cols] = LETHAL_OBSTACLE


def test_a_new_layer_is_its_module_and_one_entry(monkeypatch):
    entry = LayerPlugin(("my_layers::KeepOutLayer",), "keep_out", KeepOutParams, KeepOutLayer,
                        read=lambda ns, above=(): from_mapping(KeepOutParams, ns))
    monkeypatch.setattr(costmap_config, "LAYERS", Registry(LAYERS.category,
                                                           (*LAYERS.plugins, entry)))
    ns = {"width": 1.0, "height": 0.2, "resolution": 0.1,
          "plugins": [{"name": "keep_out", "type": "my_layers::KeepOutLayer"}],
          "keep_out": {"x0": 0.3, "x1": 0.5}}
    _, layered = costmap_config.build_costmap(ns)
    layered.update_map(0.0, 0.0, 0.0)
    lethal = layered.master.data[0] == LETHAL_OBSTACLE
    assert lethal.tolist() == [False] * 3 + [True] * 2 + [False] * 5, layered.master.data
    assert set(costmap_config.known_parameters(ns)["keep_out"]) == {"enabled", "x0", "x1"}
