"""The robots of a simulated fleet: names and spawn poses, read from the ``~robots`` parameter
(no rospy, no pybullet).

``~robots`` is a list with one entry per robot, ``{name: robot1, x: 1.0, y: 2.0, yaw: 0.0}``
(x, y [m] and yaw [rad] of base_footprint in the world; each defaults to 0). A name is the
robot's namespace and frame prefix: a ROS name token (a letter, then letters, digits and
underscores), every name distinct. An empty list is the single robot of today's names, spawned
at ``~x``, ``~y``, ``~yaw``.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass

MAX_ROBOTS = 16
_NAME = re.compile(r'[A-Za-z][A-Za-z0-9_]*\Z')
_FIELDS = ('name', 'x', 'y', 'yaw')


@dataclass(frozen=True)
class RobotSpec:
    """A robot of the world: its name ('' for the single robot of today's names, else the
    namespace and frame prefix, e.g. 'robot1') and its spawn pose of base_footprint."""

    name: str = ''
    x: float = 0.0                   # [m] world
    y: float = 0.0                   # [m] world
    yaw: float = 0.0                 # [rad] world


def _number(value, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ValueError(f'{where} = {value!r}: accepted a finite number')
    return float(value)


def robots_from_param(value) -> tuple[RobotSpec, ...]:
    """The robots of a ``~robots`` value (see the module doc); ValueError naming the entry and
    field that is wrong."""
    if value in (None, '', []):
        return ()
    if not isinstance(value, list):
        raise ValueError(f'~robots = {value!r}: accepted a list of {{name, x, y, yaw}}')
    if len(value) > MAX_ROBOTS:
        raise ValueError(f'~robots has {len(value)} entries: accepted at most {MAX_ROBOTS}')
    specs = []
    for i, entry in enumerate(value):
        where = f'~robots[{i}]'
        if not isinstance(entry, dict):
            raise ValueError(f'{where} = {entry!r}: accepted a {{name, x, y, yaw}} mapping')
        extra = sorted(set(entry) - set(_FIELDS))
        if extra:
            raise ValueError(f'{where}: unknown field {extra[0]!r} (accepted: name, x, y, yaw)')
        name = entry.get('name')
        if not isinstance(name, str) or not _NAME.match(name):
            raise ValueError(f'{where}.name = {name!r}: accepted a ROS name token such as '
                             'robot1 (a letter, then letters, digits, _)')
        specs.append(RobotSpec(name, *(_number(entry.get(k, 0.0), f'{where}.{k}')
                                       for k in ('x', 'y', 'yaw'))))
    names = [s.name for s in specs]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise ValueError(f'~robots: the name {twice[0]!r} is given twice')
    return tuple(specs)
