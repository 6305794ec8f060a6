"""The registries of the extension points, as ROS's pluginlib resolves plugins (pure Python).

A :class:`Registry` holds the plugins of one extension point (global planners, local planners,
critics, recovery behaviours, costmap layers), each a :class:`Plugin` entry: the pluginlib
lookup name(s) users write in YAML, the parameters class, how those parameters are read from
the plugin's namespace, the core factory, the ROS binding and the dynamic_reconfigure
description. The registries live beside what loads their plugins:

- ``costmap.layers.LAYERS`` (costmap layers, loaded by the costmap);
- ``move_base.planners.GLOBAL_PLANNERS`` and ``LOCAL_PLANNERS``, ``move_base.recovery.RECOVERIES``;
- ``local_planner.critics.CRITICS`` (DWAPlannerROS's critics).

``omni_navigation.plugins`` lists them all. The ROS binding is the dotted name
(``package.module:Class``) of a class in a ROS-side module, imported only by the nodes
(:meth:`Plugin.binding_class`), so that a registry, like every core module, imports no rospy.

Adding a plugin is one new module (its core class and parameters; a ROS-side ``*_ros`` module
too if it needs topics) and one entry in its registry.
"""
from __future__ import annotations

import importlib
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass

from omni_common.params import from_mapping, names_of


def class_name(lookup_name: str) -> str:
    """``navfn/NavfnROS`` -> ``NavfnROS``; ``costmap_2d::StaticLayer`` -> ``StaticLayer``."""
    return lookup_name.replace("::", "/").rsplit("/", 1)[-1]


@dataclass(frozen=True)
class Plugin:
    """One plugin of an extension point.

    ``names``: its pluginlib lookup names (the first is the one it is listed under); ``kind``:
    the workspace's implementation (two names may share one, e.g. the voxel and obstacle
    layers); ``params``: its parameters dataclass (None: it reads its owner's, e.g. a critic);
    ``factory``: builds the core object from the parameters (its arguments are the
    extension point's, see its registry); ``read``: the parameters from the plugin's namespace
    (a dict; default: ``from_mapping(params, ns, aliases).validate()``); ``aliases``, ``extra``:
    legacy names that set a field and other names the plugin accepts in its namespace;
    ``fields``: the fields it reads from its namespace (None: all; rotate_recovery reads its
    speed limits from the local planner's);
    ``binding``: ``module:Class`` of its ROS side (None: none needed); ``reconfigure``: its
    ``omni_common.reconfigure.ReconfigureSpec`` (None: not served); ``warning``: said once
    when a user loads it (what differs from ROS's plugin of that name).
    """

    names: tuple[str, ...]
    kind: str
    params: type | None
    factory: Callable
    read: Callable | None = None
    aliases: Mapping[str, str] | None = None
    extra: tuple[str, ...] = ()
    fields: tuple[str, ...] | None = None
    binding: str | None = None
    reconfigure: object | None = None
    warning: str = ""

    @property
    def name(self) -> str:
        return self.names[0]

    @property
    def class_name(self) -> str:
        """The plugin's class name: the namespace of a planner's parameters under move_base."""
        return class_name(self.name)

    def __call__(self, *args, **kwargs):
        """The core object: ``factory(*args, **kwargs)``."""
        return self.factory(*args, **kwargs)

    def read_params(self, ns: dict, *args, **kwargs):
        """Its validated parameters from its namespace ``ns``; ValueError naming a bad one."""
        if self.read is not None:
            return self.read(ns, *args, **kwargs)
        return from_mapping(self.params, ns, aliases=self.aliases, **kwargs).validate()

    def schema(self) -> dict:
        """The names it reads in its namespace (``omni_common.params.unknown_parameters``)."""
        if self.params is None:
            return {}
        if self.fields is None:
            return names_of(self.params, aliases=tuple(self.aliases or ()), extra=self.extra)
        return dict.fromkeys((*self.fields, *(self.aliases or ()), *self.extra))

    def binding_class(self):
        """The class of its ROS side (imported now: ROS-side modules import rospy)."""
        if self.binding is None:
            return None
        module, _, attr = self.binding.partition(":")
        return getattr(importlib.import_module(module), attr)


class Registry(Mapping):
    """The plugins of one extension point by lookup name (a read-only mapping name -> Plugin).

    ``category`` names the extension point in messages (``local planner``); ``unknown`` starts
    the message for a name it does not know (default ``unknown <category> plugin``).
    """

    def __init__(self, category: str, plugins, unknown: str = ""):
        self.category = category
        self.unknown = unknown or f"unknown {category} plugin"
        self._plugins = tuple(plugins)
        self._by_name: dict[str, Plugin] = {}
        for plugin in self._plugins:
            for name in plugin.names:
                if name in self._by_name:
                    raise ValueError(f"{category}: {name!r} registered twice")
                self._by_name[name] = plugin

    def __getitem__(self, name: str) -> Plugin:
        return self._by_name[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._by_name)

    def __len__(self) -> int:
        return len(self._by_name)

    @property
    def plugins(self) -> tuple[Plugin, ...]:
        """Each plugin once, in registration order."""
        return self._plugins

    def resolve(self, name: str, warn: Callable[[str], None] | None = None) -> str:
        """The full lookup name of plugin ``name``.

        A name without its package (``RotateRecovery``) resolves with a deprecation warning
        (``warn``), as move_base does for recovery behaviours; any other unknown name raises
        ValueError naming it and listing the known ones.
        """
        if name in self._by_name:
            return name
        matches = [full for full in self._by_name if class_name(full) == name]
        if len(matches) == 1:
            if warn is not None:
                warn(f"{self.category} plugin {name!r}: a name without its package is "
                     f"deprecated, use {matches[0]!r}")
            return matches[0]
        raise ValueError(f"{self.unknown} {name!r} (known: {', '.join(self._by_name)})")

    def plugin(self, name: str, warn: Callable[[str], None] | None = None) -> Plugin:
        """The entry of plugin ``name`` (see :meth:`resolve`)."""
        return self._by_name[self.resolve(name, warn)]

    def accepts(self, name: str) -> bool:
        try:
            self.resolve(name)
        except ValueError:
            return False
        return True
