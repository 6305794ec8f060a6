"""The one reader of every node's frozen parameter dataclass.

``from_mapping(cls, values)`` builds the dataclass from a ``{name: value}`` dict (a YAML file, a
nested namespace of the parameter server): defaults come from the dataclass fields, each value is
checked against its field's type (int -> float allowed, an integral float -> int allowed, bool and
str strict; a field whose default is ``None`` takes the type of its annotation, ``float | None``
-> a number). It imports no rospy. ``read_params(cls)`` reads the ``~<field>`` parameters of the
node with it, calls ``validate()`` and turns a bad value into a fatal start-up error.
"""
from __future__ import annotations

import dataclasses
import math
import sys
import typing

_KINDS = {'bool': bool, 'int': int, 'float': float, 'str': str}


def read_params(cls):
    """Build ``cls`` (a frozen dataclass with ``validate()``) from ``~<field>`` parameters.

    A parameter not on the server takes the field's default; a field without a default is
    required. On a bad value it logs the error with rospy.logfatal and exits with status 1.
    """
    import rospy
    values = {f.name: rospy.get_param('~' + f.name) for f in dataclasses.fields(cls)
              if rospy.has_param('~' + f.name)}
    try:
        params = from_mapping(cls, values)
        params.validate()
    except ValueError as err:
        rospy.logfatal('%s: bad parameter: %s', rospy.get_name(), err)
        sys.exit(1)
    return params


def from_mapping(cls, values: dict, aliases: dict | None = None, **overrides):
    """An instance of dataclass ``cls`` from the keys of ``values`` that name its fields.

    Unknown keys are ignored. ``aliases`` maps a legacy name to the field it sets (used when the
    field itself is absent); ``overrides`` are set as given. A value of the wrong type or a
    missing required field raises ValueError naming the field. Does not call ``validate()``.
    """
    fields = {f.name: f for f in dataclasses.fields(cls)}
    given = {new: values[old] for old, new in (aliases or {}).items()
             if old in values and new not in values}
    given.update({k: v for k, v in values.items() if k in fields})
    kwargs = {name: _coerce(name, value, fields[name]) for name, value in given.items()}
    kwargs.update(overrides)
    missing = [f.name for f in fields.values() if f.name not in kwargs and f.init
               and f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING]
    if missing:
        raise ValueError(f'{missing[0]} is required (no default)')
    return cls(**kwargs)


def _kind(field: dataclasses.Field):
    """The type a field's value must have: its default's, else the non-None part of its
    annotation (``float | None``, ``Optional[float]`` -> float); None when not a scalar."""
    if field.default is not dataclasses.MISSING and field.default is not None:
        kind = type(field.default)
        return kind if kind in _KINDS.values() else None
    ann = field.type
    if isinstance(ann, str):
        names = ann.replace('Optional[', '').rstrip(']').split('|')
    else:
        names = [getattr(a, '__name__', '') for a in (typing.get_args(ann) or (ann,))]
    kinds = [_KINDS[n.strip()] for n in names if n.strip() in _KINDS]
    return kinds[0] if len(kinds) == 1 else None


_WRONG = {bool: 'true or false', int: 'an integer', float: 'a number', str: 'a string'}


def _coerce(name, value, field: dataclasses.Field):
    """``value`` checked against the type of ``field`` (None only where it is the default)."""
    kind = _kind(field)
    if kind is None or (value is None and field.default is None):
        return value
    if kind is int and isinstance(value, float) and math.isfinite(value) and value.is_integer():
        return int(value)
    ok = isinstance(value, kind) if kind is not float else isinstance(value, (int, float))
    if not ok or (isinstance(value, bool) and kind is not bool):
        raise ValueError(f'{name} must be {_WRONG[kind]}, got {value!r}')
    return float(value) if kind is float else value
