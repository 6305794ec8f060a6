"""Unknown parameters: each name in a node's namespace it does not read is found, by its full
name, with the closest known name as a hint (omni_common.params.unknown_parameters and
omni_common.node.warn_unknown); move_base's nested namespaces and both profiles."""
from __future__ import annotations

import pytest
import rospy
from test_navigation_profiles import private_namespace

from omni_common.node import read_params, warn_unknown
from omni_common.params import names_of, unknown_parameters
from omni_navigation.move_base.move_base_node import known_parameters
from omni_slam.map_server_node import MapServerParams


def test_flat_and_nested_with_hints():
    schema = {"rate": None, "frame_id": None, "inner": {"gain": None}, "footprint": None}
    values = {"rate": 1, "frame_idd": "map", "inner": {"gain": 2, "gian": 3, "xyz": 4},
              "footprint": [[0.1, 0.1]], "other": {"a": 1}}
    assert unknown_parameters(values, schema) == [
        ("frame_idd", "frame_id"), ("inner/gian", "inner/gain"), ("inner/xyz", ""),
        ("other", "")]


def test_names_of_fields_aliases_and_extras():
    assert names_of(MapServerParams, aliases=("frame",), extra=("restore_defaults",)) == \
        {"frame_id": None, "frame": None, "restore_defaults": None}


@pytest.mark.parametrize("profile", ["omni", "report"])
def test_both_profiles_have_no_unknown_parameter(profile):
    ns = private_namespace(profile)
    assert unknown_parameters(ns, known_parameters(ns)) == []


def test_move_base_typos_in_every_namespace():
    ns = private_namespace("omni")
    ns["DWAPlannerROS"]["max_vel_xx"] = 0.3
    ns["DWAPlannerROS"]["max_trans_vel"] = 0.4           # a legacy alias: known
    ns["NavfnROS"] = {"allow_unknwn": False}
    ns["local_costmap"]["inflation_layer"]["inflation_radus"] = 0.3
    ns["local_costmap"]["obstacle_layer"]["scan"]["obstacle_rang"] = 2.0
    ns["global_costmap"]["update_frequncy"] = 3.0
    ns["controller_frequenzy"] = 5.0
    found = dict(unknown_parameters(ns, known_parameters(ns)))
    assert found == {
        "DWAPlannerROS/max_vel_xx": "DWAPlannerROS/max_vel_x",
        "NavfnROS/allow_unknwn": "NavfnROS/allow_unknown",
        "controller_frequenzy": "controller_frequency",
        "global_costmap/update_frequncy": "global_costmap/update_frequency",
        "local_costmap/inflation_layer/inflation_radus": "local_costmap/inflation_layer/"
                                                         "inflation_radius",
        "local_costmap/obstacle_layer/scan/obstacle_rang": "local_costmap/obstacle_layer/scan/"
                                                           "obstacle_range"}


def test_pre_plugin_style_reads_layer_names_in_the_costmap_namespace():
    ns = private_namespace("report")          # obstacle_range, scan, ... at the top
    assert "obstacle_range" in ns["local_costmap"] and "scan" in ns["local_costmap"]
    ns["local_costmap"]["scan"] = {**ns["local_costmap"]["scan"], "markng": True}
    assert unknown_parameters(ns, known_parameters(ns)) == [
        ("local_costmap/scan/markng", "local_costmap/scan/marking")]


class Log:
    def __init__(self, monkeypatch, private: dict):
        self.warnings: list[str] = []
        monkeypatch.setattr(rospy, "get_param", lambda key, *d: private if key == "~" else
                            (private[key[1:]] if key[1:] in private else d[0]))
        monkeypatch.setattr(rospy, "has_param", lambda key: key[1:] in private)
        monkeypatch.setattr(rospy, "get_name", lambda: "/map_server")
        monkeypatch.setattr(rospy, "resolve_name", lambda name: "/map_server/")
        monkeypatch.setattr(rospy, "logwarn", lambda fmt, *a: self.warnings.append(fmt % a))
        monkeypatch.setattr(rospy, "logfatal", lambda fmt, *a: None)


def test_read_params_warns_once_per_unknown_name(monkeypatch):
    log = Log(monkeypatch, {"frame_id": "world", "frame_idd": "map", "extra": 1})
    assert read_params(MapServerParams).frame_id == "world"
    assert log.warnings == [
        "/map_server: unknown parameter /map_server/extra ignored: this node does not read it",
        "/map_server: unknown parameter /map_server/frame_idd ignored: this node does not read "
        "it (did you mean /map_server/frame_id?)"]


def test_known_extras_and_no_check(monkeypatch):
    log = Log(monkeypatch, {"restore_defaults": False, "other_reader": 2})
    read_params(MapServerParams, known=("restore_defaults", "other_reader"))
    read_params(MapServerParams, known=False)
    assert log.warnings == []
    assert warn_unknown({}, values={"a": 1}) == ["/map_server/a"]
