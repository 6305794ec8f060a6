"""Node parameters: one frozen dataclass per node, each field's accepted range declared once.

A parameter class lists its fields with their ROS names, defaults and units; ``param`` adds the
accepted range to a field, and the one generic :meth:`Params.validate` checks every field against
it, naming the first bad parameter and what it accepts::

    @dataclass(frozen=True)
    class DWAParams(Params):
        max_vel_x: float = param(0.55, unit="m/s")
        sim_time: float = param(1.7, gt=0.0, unit="s")
        vx_samples: int = param(3, ge=0, le=200)

        def rules(self):  # checks that involve several fields
            yield self.min_vel_x <= self.max_vel_x, "min_vel_x", f"<= max_vel_x ({self.max_vel_x})"

A float field must be finite unless it says ``finite=False``; a field whose default is None also
accepts None. ``from_mapping`` builds a dataclass from a ``{name: value}`` dict (a YAML file, a
namespace of the parameter server), checking each value's type; ``unknown_parameters`` finds the
names in a (nested) namespace that a node does not read (typos). Pure Python: the parameter server
is read by :func:`omni_common.node.read_params`.
"""
from __future__ import annotations

import dataclasses
import difflib
import math
import typing
from dataclasses import dataclass

_KINDS = {'bool': bool, 'int': int, 'float': float, 'str': str}
_WRONG = {bool: 'true or false', int: 'an integer', float: 'a number', str: 'a string'}


@dataclass(frozen=True)
class Range:
    """What a field accepts: bounds (any of ge, gt, le, lt), a set of choices, a non-empty name."""

    ge: float | None = None
    gt: float | None = None
    le: float | None = None
    lt: float | None = None
    choices: tuple = ()
    nonempty: bool = False     # a string that must not be empty (frame names: nor only '/')
    finite: bool = True        # a float must be finite
    unit: str = ''
    what: str = ''             # the accepted values in words, where the bounds do not say it

    def accepts(self, value) -> bool:
        if isinstance(value, str):
            if self.choices and value not in self.choices:
                return False
            return not self.nonempty or bool(value.strip('/').strip())
        if self.choices:
            return value in self.choices
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            return True  # types are from_mapping's concern
        if isinstance(value, float) and math.isnan(value):
            return False
        if self.finite and isinstance(value, float) and not math.isfinite(value):
            return False
        return ((self.ge is None or value >= self.ge) and (self.gt is None or value > self.gt)
                and (self.le is None or value <= self.le) and (self.lt is None or value < self.lt))

    def describe(self, kind) -> str:
        """The accepted values in words, e.g. 'an integer in [0, 200]', 'a number > 0 [m]'."""
        if self.what:
            return self.what
        if self.choices:
            return 'one of ' + ', '.join(str(c) for c in self.choices)
        if kind is str:
            return 'a non-empty string' if self.nonempty else 'a string'
        noun = 'an integer' if kind is int else ('a finite number' if self.finite else 'a number')
        lo = (f'[{_num(self.ge)}' if self.ge is not None else
              f'({_num(self.gt)}' if self.gt is not None else None)
        hi = (f'{_num(self.le)}]' if self.le is not None else
              f'{_num(self.lt)})' if self.lt is not None else None)
        if lo and hi:
            text = f'{noun} in {lo}, {hi}'
        elif lo:
            text = f'{noun} {">=" if lo[0] == "[" else ">"} {lo[1:]}'
        elif hi:
            text = f'{noun} {"<=" if hi[-1] == "]" else "<"} {hi[:-1]}'
        else:
            text = noun
        return f'{text} [{self.unit}]' if self.unit else text


def _num(v) -> str:
    return f'{v:g}' if isinstance(v, float) else str(v)


def param(default, *, ge=None, gt=None, le=None, lt=None, choices=(), nonempty: bool = False,
          finite: bool = True, unit: str = '', what: str = '', doc: str = ''):
    """A dataclass field with a default and the range of values it accepts (see module doc).

    ``doc`` is one short line saying what the parameter does (the nodes' generated ROS API
    blocks show it, :mod:`omni_common.api`); it is kept in the field's metadata.
    """
    rng = Range(ge, gt, le, lt, tuple(choices), nonempty, finite, unit, what)
    return dataclasses.field(default=default, metadata={'range': rng, 'doc': doc})


def frame(default: str, doc: str = ''):
    """A field holding a tf frame name (must not be empty); ``doc`` as for :func:`param`."""
    return param(default, nonempty=True, what='a non-empty frame name', doc=doc)


def field_doc(f: dataclasses.Field) -> str:
    """The one-line ``doc`` a parameter field was declared with ('' when none)."""
    return f.metadata.get('doc', '')


class Params:
    """Mixin of every parameter dataclass: the generic ``validate``."""

    def rules(self):
        """Checks between fields: yields (ok, field name, accepted values in words)."""
        return ()

    def validate(self):
        """Raise ValueError naming the first bad parameter and its accepted range; return self."""
        for f in dataclasses.fields(self):
            rng = f.metadata.get('range')
            value = getattr(self, f.name)
            if value is None and f.default is None:
                continue
            kind = _kind(f)
            if kind is not None and not _is_kind(value, kind):
                raise ValueError(f'parameter ~{f.name} = {value!r}: must be {_WRONG[kind]}')
            if kind is float and math.isnan(value):
                raise ValueError(_bad(f.name, value, (rng or Range()).describe(kind)))
            if rng is not None and not rng.accepts(value):
                accepted = rng.describe(kind)
                if f.default is None:
                    accepted = 'None or ' + accepted
                raise ValueError(_bad(f.name, value, accepted))
        for ok, name, accepted in self.rules():
            if not ok:
                raise ValueError(_bad(name, getattr(self, name), accepted))
        return self


def _is_kind(value, kind) -> bool:
    if kind is float:
        return isinstance(value, (int, float)) and not isinstance(value, bool)
    if kind is int:
        return isinstance(value, int) and not isinstance(value, bool)
    return isinstance(value, kind)


def _bad(name: str, value, accepted: str) -> str:
    return f'parameter ~{name} = {value!r} is out of range: accepted {accepted}'


def field_range(cls, name: str) -> Range | None:
    """The declared range of field ``name`` of parameter class ``cls`` (None: undeclared)."""
    for f in dataclasses.fields(cls):
        if f.name == name:
            return f.metadata.get('range')
    raise KeyError(f'{cls.__name__} has no parameter {name!r}')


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


def unknown_keys(cls, values: dict, aliases: dict | None = None, known=()) -> list[str]:
    """Keys of ``values`` that name no field of ``cls``, no alias and nothing in ``known``."""
    names = {f.name for f in dataclasses.fields(cls)} | set(aliases or ()) | set(known)
    return sorted(k for k in values if k not in names)


def names_of(*classes, aliases=(), extra=()) -> dict:
    """A namespace schema (see :func:`unknown_parameters`) of the fields of parameter classes,
    legacy names (``aliases``) and other accepted names (``extra``)."""
    out = {f.name: None for cls in classes for f in dataclasses.fields(cls)}
    out.update({name: None for name in (*aliases, *extra)})
    return out


def unknown_parameters(values: dict, schema: dict, prefix: str = "") -> list[tuple[str, str]]:
    """The parameters of a (nested) namespace that its schema does not know.

    ``values`` is a namespace as the parameter server returns it (a dict, sub-namespaces as
    dicts); ``schema`` maps each known name to None (a parameter: any value, lists and dicts
    included) or to the schema of a sub-namespace. Returns (name relative to the namespace,
    e.g. ``DWAPlannerROS/max_vel_xx``, the closest known name or "") in name order.
    """
    out = []
    for key in sorted(values):
        if key not in schema:
            close = difflib.get_close_matches(key, list(schema), n=1, cutoff=0.75)
            out.append((prefix + key, prefix + close[0] if close else ""))
        elif isinstance(schema[key], dict) and isinstance(values[key], dict):
            out.extend(unknown_parameters(values[key], schema[key], f"{prefix}{key}/"))
    return out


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
