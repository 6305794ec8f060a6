"""omni_common.param_groups: parameter classes by concern, read flat from one namespace."""
from __future__ import annotations

from dataclasses import dataclass

import pytest

from omni_common.param_groups import (
    Groups,
    classes_of,
    fields_of,
    from_flat,
    group,
    replace,
    value_of,
)
from omni_common.params import Params, param
from omni_common.reconfigure import ReconfigureSpec, entries


@dataclass(frozen=True)
class Wheels(Params):
    radius: float = param(0.05, gt=0.0, unit="m")
    count: int = param(4, ge=3, le=8)


@dataclass(frozen=True)
class Limits(Params):
    max_speed: float = param(1.0, gt=0.0, unit="m/s")
    min_speed: float = param(0.0, ge=0.0, unit="m/s")

    def rules(self):
        yield self.min_speed <= self.max_speed, "min_speed", f"<= max_speed ({self.max_speed})"


@dataclass(frozen=True)
class Robot(Groups):
    wheels: Wheels = group(Wheels)
    limits: Limits = group(Limits)


def test_flat_names_go_to_their_group():
    r = Robot.flat(radius=0.1, max_speed=2)
    assert r == Robot(Wheels(radius=0.1), Limits(max_speed=2.0))
    assert isinstance(r.limits.max_speed, float)     # coerced as from_mapping does
    assert r.values() == {"radius": 0.1, "count": 4, "max_speed": 2.0, "min_speed": 0.0}
    assert list(fields_of(Robot)) == ["radius", "count", "max_speed", "min_speed"]
    assert classes_of(Robot) == (Wheels, Limits) and classes_of(Wheels) == (Wheels,)
    with pytest.raises(TypeError, match="no parameter 'radus'"):
        Robot.flat(radus=0.1)


def test_replace_and_value_of_by_flat_name():
    r = Robot().replace(count=6, min_speed=0.5)
    assert (r.wheels.count, r.limits.min_speed, r.wheels.radius) == (6, 0.5, 0.05)
    assert value_of(r, "count") == 6 and value_of(Wheels(), "count") == 4
    assert replace(Wheels(), count=5) == Wheels(count=5)
    with pytest.raises(TypeError):
        Robot().replace(speed=1.0)


def test_validate_names_the_bad_parameter_of_any_group():
    with pytest.raises(ValueError, match=r"~count = 2 is out of range: accepted an integer in "
                                         r"\[3, 8\]"):
        Robot.flat(count=2).validate()
    with pytest.raises(ValueError, match=r"~min_speed = 3.0 is out of range: accepted <= "):
        Robot.flat(min_speed=3.0).validate()
    assert Robot().validate() == Robot()


def test_from_flat_ignores_unknown_keys_takes_aliases_and_checks_types():
    r = from_flat(Robot, {"radius": 0.2, "other": 1, "vmax": 3.0}, aliases={"vmax": "max_speed"})
    assert (r.wheels.radius, r.limits.max_speed) == (0.2, 3.0)
    assert from_flat(Wheels, {"count": 5}) == Wheels(count=5)
    with pytest.raises(ValueError, match="count must be an integer"):
        from_flat(Robot, {"count": 4.5})


def test_a_name_in_two_groups_is_refused():
    @dataclass(frozen=True)
    class Twice(Groups):
        a: Wheels = group(Wheels)
        b: Wheels = group(Wheels)

    with pytest.raises(TypeError, match="'radius' is in two groups"):
        fields_of(Twice)


def test_a_reconfigure_definition_over_groups_changes_the_right_group():
    spec = ReconfigureSpec("pkg", "Robot", Robot, entries("count", ("max_speed", 0.0, 5.0)))
    assert [(p["name"], p["min"], p["max"]) for p in spec.parameters()] == [
        ("count", 3, 8), ("max_speed", 0.0, 5.0)]
    start = Robot()
    assert spec.values(start) == {"count": 4, "max_speed": 1.0}
    new = spec.apply(start, {"count": 5, "max_speed": 1.0})
    assert new == Robot(Wheels(count=5), Limits())
    with pytest.raises(ValueError, match="~count = 9"):
        spec.apply(start, {"count": 9})
