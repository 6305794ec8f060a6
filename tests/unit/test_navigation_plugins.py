"""Plugin names resolve as ROS's pluginlib names do; an unknown one is an error listing the
known ones."""
import pytest

from omni_navigation import plugins
from omni_navigation.costmap import build_costmap
from omni_navigation.move_base import MoveBaseParams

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
