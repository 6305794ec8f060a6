"""dynamic_reconfigure definitions built from a node's parameter dataclass (pure Python).

A :class:`ReconfigureSpec` stands for one of ROS's ``.cfg`` files: the package and config name
(``dwa_local_planner`` / ``DWAPlanner``: module ``dwa_local_planner.cfg.DWAPlannerConfig``) and
the parameters of that file, in its order. Each entry takes its type and default from the field
of the same name of the node's ``Params`` dataclass, and its bounds from the field's declared
range, narrowed by ROS's ``.cfg`` bounds (``cfg_min`` / ``cfg_max``): what dynparam and
rqt_reconfigure clamp a request to is the narrower of the two. ROS's nodes accept values outside
their ``.cfg`` bounds from the parameter server at start (amcl's ``min_particles`` is capped at
1000 in AMCL.cfg, yet 2000 in a YAML file works), so those bounds are not the node's validation
range. ``restore_defaults`` is ROS's: setting it true brings back the configuration the node
started with.

``scripts/gen_reconfigure.py`` hands :meth:`ReconfigureSpec.parameters` to dynamic_reconfigure's
own generator, which writes the ``<Name>Config.py`` module as catkin would. At run time
:meth:`ReconfigureSpec.apply` turns a request into a new frozen, validated instance
(``omni_common.reconfigure_ros`` serves it).
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from .param_groups import fields_of, replace, value_of
from .params import Range, _kind

RESTORE = "restore_defaults"
_TYPES = {float: "double", int: "int", bool: "bool", str: "str"}


@dataclass(frozen=True)
class Entry:
    """One parameter of a .cfg file: a field of the Params class, with ROS's own bounds where
    they differ from the field's declared range, and a description (quotes not allowed)."""

    name: str
    description: str = ""
    cfg_min: float | None = None
    cfg_max: float | None = None
    level: int = 0


def entries(*items) -> tuple:
    """Entries from names or (name, cfg_min, cfg_max) / (name, cfg_min, cfg_max, description)."""
    out = []
    for item in items:
        if isinstance(item, Entry):
            out.append(item)
        elif isinstance(item, str):
            out.append(Entry(item))
        else:
            name, lo, hi, *rest = item
            out.append(Entry(name, rest[0] if rest else "", lo, hi))
    return tuple(out)


@dataclass(frozen=True)
class ReconfigureSpec:
    package: str      # ROS package whose cfg this is (the generated module's package)
    name: str         # config name: <name>Config
    params: type      # the node's Params dataclass (or Groups of them, read flat)
    items: tuple      # Entry per parameter, in ROS's order
    node: str = ""    # ROS's node name of the cfg (documentation only)

    def __post_init__(self):
        for e in self.items:
            if e.name != RESTORE:
                self._field(e.name)
            if '"' in e.description or "'" in e.description:
                raise ValueError(f"{self.name}: description of {e.name} has a quote")

    @property
    def module(self) -> str:
        """The generated module, ``<package>.cfg.<name>Config``."""
        return f"{self.package}.cfg.{self.name}Config"

    @property
    def names(self) -> tuple:
        return tuple(e.name for e in self.items)

    def _field(self, name: str) -> dataclasses.Field:
        f = fields_of(self.params).get(name)
        if f is None:
            raise ValueError(f"{self.name}: {self.params.__name__} has no parameter {name!r}")
        kind = _kind(f)
        if kind not in _TYPES or f.default is None or f.default is dataclasses.MISSING:
            raise ValueError(f"{self.name}: {self.params.__name__}.{name} is not a "
                             "scalar parameter with a default")
        return f

    def parameters(self) -> list[dict]:
        """Each parameter as dynamic_reconfigure's generator takes it: name, type ('double',
        'int', 'bool', 'str'), default, min, max (None: unbounded), description, choices."""
        out = []
        for e in self.items:
            if e.name == RESTORE and RESTORE not in fields_of(self.params):
                out.append(dict(name=RESTORE, type="bool", default=False, min=None, max=None,
                                description="Restore the configuration the node started with",
                                choices=(), level=e.level))
                continue
            f = self._field(e.name)
            kind = _kind(f)
            rng = f.metadata.get("range")
            lo = hi = None
            if rng is not None and kind in (int, float):
                lo = rng.ge if rng.ge is not None else rng.gt
                hi = rng.le if rng.le is not None else rng.lt
            lo = _tighter(lo, e.cfg_min, max)
            hi = _tighter(hi, e.cfg_max, min)
            choices = tuple(rng.choices) if rng is not None else ()
            text = e.description or _describe(e.name, kind, rng)
            out.append(dict(name=e.name, type=_TYPES[kind], default=f.default,
                            min=_typed(lo, kind), max=_typed(hi, kind), description=text,
                            choices=choices, level=e.level))
        return out

    def values(self, params) -> dict:
        """The configuration (name -> value) of a parameter instance."""
        own = fields_of(type(params))
        return {n: (False if n == RESTORE and RESTORE not in own else value_of(params, n))
                for n in self.names}

    def changes(self, params, config: dict) -> dict:
        """The fields a request ``config`` changes with respect to ``params``."""
        out = {}
        for name in self.names:
            if name == RESTORE or name not in config:
                continue
            value = _coerce(config[name], _kind(self._field(name)))
            if value != value_of(params, name):
                out[name] = value
        return out

    def apply(self, params, config: dict, initial=None):
        """The new validated instance for a request (ValueError naming a bad parameter);
        ``restore_defaults`` true gives ``initial`` (the start-up configuration)."""
        if config.get(RESTORE) and initial is not None:
            return initial
        changed = self.changes(params, config)
        if not changed:
            return params
        new = replace(params, **changed)
        return new.validate()


def _tighter(ours, ros, pick):
    """The narrower of the field's bound and ROS's .cfg bound (None: no bound)."""
    if ours is None or ros is None:
        return ros if ours is None else ours
    return pick(ours, ros)


def _typed(value, kind):
    if value is None:
        return None
    return int(value) if kind is int else float(value)


def _coerce(value, kind):
    if kind is float:
        return float(value)
    if kind is int:
        return int(value)
    if kind is bool:
        return bool(value)
    return str(value)


def _describe(name: str, kind, rng) -> str:
    words = name.replace("_", " ")
    if rng is None or rng == Range():  # no range declared (param() for its doc= only)
        text = f"{words} (true or false)" if kind is bool else words
    else:
        text = f"{words}: {rng.describe(kind)}"
    return text.replace('"', "").replace("'", "")
