"""Reading a node's frozen parameter dataclass from the private parameter namespace (rospy).

The one place a node turns ``~name`` parameters into its dataclass: the defaults come from the
dataclass fields, a wrong type or a failed ``validate()`` is a fatal start-up error.
"""
from __future__ import annotations

import dataclasses
import sys

import rospy


def read_params(cls):
    """Build ``cls`` (a frozen dataclass with ``validate()``) from ``~<field>`` parameters.

    On a bad value it logs the error with rospy.logfatal and exits the process with status 1.
    """
    values = {}
    try:
        for field in dataclasses.fields(cls):
            default = getattr(cls, field.name)
            value = rospy.get_param('~' + field.name, default)
            values[field.name] = _coerce(field.name, value, default)
        params = cls(**values)
        params.validate()
    except ValueError as err:
        rospy.logfatal('%s: bad parameter: %s', rospy.get_name(), err)
        sys.exit(1)
    return params


def _coerce(name, value, default):
    """``value`` converted to the type of ``default`` (int -> float allowed, bool strict)."""
    if isinstance(default, bool):
        if not isinstance(value, bool):
            raise ValueError(f'{name} must be true or false, got {value!r}')
        return value
    if isinstance(default, float):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ValueError(f'{name} must be a number, got {value!r}')
        return float(value)
    if isinstance(default, int):
        if isinstance(value, bool) or not isinstance(value, int):
            raise ValueError(f'{name} must be an integer, got {value!r}')
        return value
    if isinstance(default, str):
        if not isinstance(value, str):
            raise ValueError(f'{name} must be a string, got {value!r}')
        return value
    return value
