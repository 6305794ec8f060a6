"""dynamic_reconfigure definitions (omni_common.reconfigure): ROS's parameter sets and bounds,
the generated modules in step with them, a request applied as a new frozen instance."""
from __future__ import annotations

import importlib
import math
from dataclasses import dataclass

import pytest

from omni_common.param_groups import fields_of
from omni_common.params import Params, param
from omni_common.reconfigure import RESTORE, ReconfigureSpec, entries
from omni_navigation.amcl.params import AmclParams
from omni_navigation.reconfigure import AMCL, COSTMAP, DWA_PLANNER, MOVE_BASE, OBSTACLE_LAYER
from omni_navigation.reconfigure import SPECS as NAV_SPECS
from omni_slam.reconfigure import SPECS as SLAM_SPECS

SPECS = NAV_SPECS + SLAM_SPECS


@dataclass(frozen=True)
class Sample(Params):
    speed: float = param(0.5, ge=0.0, unit="m/s")
    samples: int = param(3, ge=0)
    mode: str = param("a", choices=("a", "b"))
    gain: float = param(1.0, gt=0.0, le=5.0)
    on: bool = True


SPEC = ReconfigureSpec("pkg", "Sample", Sample, entries(
    ("speed", 0, 20), ("samples", 1, None), "mode", ("gain", -1, 10), "on", RESTORE))


def by_name(spec):
    return {p["name"]: p for p in spec.parameters()}


def test_types_defaults_and_the_narrower_bounds():
    p = by_name(SPEC)
    assert (p["speed"]["type"], p["speed"]["default"], p["speed"]["min"], p["speed"]["max"]) \
        == ("double", 0.5, 0.0, 20.0)
    assert (p["samples"]["type"], p["samples"]["min"], p["samples"]["max"]) == ("int", 1, None)
    assert (p["gain"]["min"], p["gain"]["max"]) == (0.0, 5.0)   # the field's range is narrower
    assert p["mode"]["choices"] == ("a", "b") and p["on"]["type"] == "bool"
    assert p[RESTORE] == dict(name=RESTORE, type="bool", default=False, min=None, max=None,
                              description=p[RESTORE]["description"], choices=(), level=0)
    assert "[m/s]" in p["speed"]["description"]


def test_a_field_with_only_a_doc_is_described_as_one_without_param():
    @dataclass(frozen=True)
    class Documented(Params):
        on: bool = param(True, doc="switch it on")
        name: str = param("x", doc="its name")

    spec = ReconfigureSpec("pkg", "Documented", Documented, entries("on", "name"))
    assert [p["description"] for p in spec.parameters()] == ["on (true or false)", "name"]
    assert by_name(SPEC)["on"]["description"] == "on (true or false)"


def test_apply_gives_a_new_validated_frozen_instance():
    start = Sample()
    new = SPEC.apply(start, {"speed": 0.2, "samples": 4, "mode": "b", RESTORE: False})
    assert new == Sample(speed=0.2, samples=4, mode="b") and start == Sample()
    assert SPEC.apply(new, SPEC.values(new)) is new                      # nothing changed
    with pytest.raises(ValueError, match=r"~gain = 0.0 is out of range: accepted .* \(0, 5\]"):
        SPEC.apply(start, {"gain": 0.0})
    with pytest.raises(ValueError, match="~mode = 'c'"):
        SPEC.apply(start, {"mode": "c"})
    assert SPEC.apply(new, {**SPEC.values(new), RESTORE: True}, initial=start) is start
    assert SPEC.values(new)[RESTORE] is False


def test_a_spec_refuses_names_the_class_does_not_have():
    with pytest.raises(ValueError, match="Sample has no parameter 'sped'"):
        ReconfigureSpec("pkg", "Bad", Sample, entries("sped"))


def test_ros_parameter_sets():
    assert len(AMCL.names) == 39 and AMCL.names[:2] == ("min_particles", "max_particles")
    assert MOVE_BASE.names == (
        "base_global_planner", "base_local_planner", "planner_frequency",
        "controller_frequency", "planner_patience", "controller_patience",
        "max_planning_retries", "conservative_reset_dist", "recovery_behavior_enabled",
        "clearing_rotation_allowed", "shutdown_costmaps", "oscillation_timeout",
        "oscillation_distance", "make_plan_clear_costmap", "make_plan_add_unreachable_goal",
        RESTORE)
    assert len(DWA_PLANNER.names) == 35 and DWA_PLANNER.names[-1] == RESTORE
    assert OBSTACLE_LAYER.names == ("enabled", "footprint_clearing_enabled",
                                    "max_obstacle_height", "combination_method")
    p = by_name(AMCL)
    assert (p["min_particles"]["min"], p["min_particles"]["max"]) == (1, 1000)
    assert (p["update_min_a"]["min"], p["update_min_a"]["max"]) == (0.0, 2 * math.pi)
    assert p["odom_model_type"]["choices"] == ("diff", "omni", "diff-corrected",
                                               "omni-corrected")
    d = by_name(DWA_PLANNER)
    assert (d["acc_lim_x"]["min"], d["acc_lim_x"]["max"]) == (0.0, 20.0)
    assert (d["vx_samples"]["min"], d["max_vel_x"]["min"]) == (1, None)
    assert by_name(COSTMAP)["footprint"]["type"] == "str"


@pytest.mark.parametrize("spec", SPECS, ids=lambda s: s.module)
def test_generated_modules_match_the_specs(spec):
    """make setup's modules are in step with the parameter classes (else: run make setup)."""
    mod = importlib.import_module(spec.module)
    inf = float("inf")
    for p in spec.parameters():
        name = p["name"]
        assert mod.defaults[name] == p["default"], name
        assert mod.type[name] == p["type"], name
        lo = p["min"] if p["min"] is not None else {"double": -inf, "int": -2 ** 31}.get(
            p["type"], mod.min[name])
        hi = p["max"] if p["max"] is not None else {"double": inf, "int": 2 ** 31 - 1}.get(
            p["type"], mod.max[name])
        assert (mod.min[name], mod.max[name]) == (lo, hi), name
    assert set(mod.defaults) == set(spec.names)


@pytest.mark.parametrize("spec", SPECS, ids=lambda s: s.module)
def test_defaults_validate_and_round_trip(spec):
    start = spec.params() if spec.params is not AmclParams else AmclParams()
    assert spec.apply(start, spec.values(start)) is start
    field = fields_of(spec.params)[spec.names[0]]
    assert field.name in spec.values(start)
