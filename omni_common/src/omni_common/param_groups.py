"""A node's parameters split by concern: one frozen dataclass of parameter groups, read flat.

A node whose parameters fall into concerns (its own, its filter's, its front end's) keeps one
parameter class (:class:`omni_common.params.Params`) per concern and a :class:`Groups` dataclass
holding one instance of each. The ROS names stay flat (``~sigma``, ``~frontend_window``), each
name in exactly one group, so the node reads them all from one namespace::

    @dataclass(frozen=True)
    class SlamParams(Groups):
        node: NodeParams = group(NodeParams)
        filter: FilterParams = group(FilterParams)

    p = SlamParams.flat(sigma=0.1)    # each name to the group that has it
    p.filter.sigma                    # 0.1
    p.replace(sigma=0.2).values()     # {'base_frame': ..., 'sigma': 0.2, ...}

:func:`classes_of`, :func:`fields_of`, :func:`from_flat`, :func:`value_of` and :func:`replace`
take a plain parameter class (or instance) too, as a group of its own, so that a reader
(:func:`omni_common.node.read_params`) or a dynamic_reconfigure definition
(:mod:`omni_common.reconfigure`) handles both alike. Pure Python.
"""
from __future__ import annotations

import dataclasses

from .params import Params, _bad, from_mapping


def group(cls):
    """A field of a :class:`Groups` class holding the parameter class ``cls`` (its defaults)."""
    return dataclasses.field(default_factory=cls, metadata={"group": cls})


class Groups(Params):
    """Mixin of a dataclass whose fields are parameter groups (see the module doc)."""

    @classmethod
    def flat(cls, **values):
        """An instance from flat names (not validated); a name no group has raises TypeError."""
        unknown = sorted(set(values) - set(fields_of(cls)))
        if unknown:
            raise TypeError(f"{cls.__name__} has no parameter {unknown[0]!r}")
        return from_flat(cls, values)

    def replace(self, **changes):
        """A copy with flat names changed (not validated)."""
        return replace(self, **changes)

    def values(self) -> dict:
        """Every parameter, name -> value, flat."""
        return {name: value_of(self, name) for name in fields_of(type(self))}

    def validate(self):
        """Each group's ``validate`` (naming the bad parameter), then this class's rules."""
        for name, _cls in _groups(type(self)):
            getattr(self, name).validate()
        for ok, name, accepted in self.rules():
            if not ok:
                raise ValueError(_bad(name, value_of(self, name), accepted))
        return self


def _groups(cls) -> tuple[tuple[str, type], ...]:
    """(attribute, parameter class) of each group of a Groups class; () for a plain class."""
    if not (isinstance(cls, type) and issubclass(cls, Groups)):
        return ()
    return tuple((f.name, f.metadata["group"]) for f in dataclasses.fields(cls)
                 if "group" in f.metadata)


def classes_of(cls) -> tuple[type, ...]:
    """The parameter classes of ``cls``: its groups', or ``(cls,)`` for a plain class."""
    return tuple(c for _n, c in _groups(cls)) or (cls,)


def _owners(cls) -> dict[str, tuple[str | None, dataclasses.Field]]:
    """Flat name -> (group attribute or None for a plain class, field)."""
    out: dict = {}
    for attr, sub in (_groups(cls) or ((None, cls),)):
        for f in dataclasses.fields(sub):
            if f.name in out:
                raise TypeError(f"{cls.__name__}: parameter {f.name!r} is in two groups")
            out[f.name] = (attr, f)
    return out


def fields_of(cls) -> dict[str, dataclasses.Field]:
    """Flat name -> dataclass field, over every group of ``cls`` (in group order)."""
    return {name: f for name, (_a, f) in _owners(cls).items()}


def from_flat(cls, values: dict, aliases: dict | None = None):
    """An instance of ``cls`` from a flat ``{name: value}`` dict (unknown keys ignored), each
    group by :func:`omni_common.params.from_mapping`; not validated."""
    groups = _groups(cls)
    if not groups:
        return from_mapping(cls, values, aliases)
    parts = {}
    for attr, sub in groups:
        names = {f.name for f in dataclasses.fields(sub)}
        mine = {old: new for old, new in (aliases or {}).items() if new in names}
        parts[attr] = from_mapping(sub, values, mine)
    return cls(**parts)


def value_of(params, name: str):
    """The value of flat parameter ``name`` of an instance."""
    attr, _f = _owners(type(params))[name]
    return getattr(params if attr is None else getattr(params, attr), name)


def replace(params, **changes):
    """``dataclasses.replace`` by flat names: each change goes to the group that has it."""
    owners = _owners(type(params))
    unknown = sorted(set(changes) - set(owners))
    if unknown:
        raise TypeError(f"{type(params).__name__} has no parameter {unknown[0]!r}")
    if not _groups(type(params)):
        return dataclasses.replace(params, **changes)
    by_group: dict = {}
    for name, value in changes.items():
        by_group.setdefault(owners[name][0], {})[name] = value
    return dataclasses.replace(params, **{attr: dataclasses.replace(getattr(params, attr), **kw)
                                          for attr, kw in by_group.items()})
