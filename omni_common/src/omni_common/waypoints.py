"""Waypoint files: goal poses in the plane read from YAML (the patrols of navigation_sm, the
mapping tours of omni_slam).

A file is a mapping of ``frame_id`` (the frame of the poses; optional, the reader's frame when
missing) and ``waypoints``, a non-empty list of ``{x: [m], y: [m], yaw_deg: [deg], name: str}``.
The heading is written in degrees, as in the report's waypoint list and in every file of
``worlds/`` and ``tests/``; a :class:`Waypoint` keeps the degrees as written (logs and messages
show them so) and gives the heading in radians as :attr:`Waypoint.yaw`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import yaml

KEYS = ('x', 'y', 'yaw_deg', 'name')


class WaypointFileError(ValueError):
    """A waypoint file cannot be read or is malformed (the message names file and entry)."""


@dataclass(frozen=True)
class Waypoint:
    """A goal pose in the file's frame; ``name`` only for logs."""

    x: float  # [m]
    y: float  # [m]
    yaw_deg: float | None = None  # [deg] heading at the goal; None: the file gives none
    name: str = ''

    @property
    def yaw(self) -> float | None:
        """The heading [rad] at the goal, None when the waypoint gives none."""
        return None if self.yaw_deg is None else math.radians(self.yaw_deg)

    def describe(self, index: int) -> str:
        label = f" '{self.name}'" if self.name else ''
        heading = 'any heading' if self.yaw_deg is None else f'{self.yaw_deg:g} deg'
        return f'waypoint {index}{label} ({self.x:.2f}, {self.y:.2f}, {heading})'

    def as_dict(self) -> dict:
        return {'x': self.x, 'y': self.y, 'yaw_deg': self.yaw_deg, 'name': self.name}


def _number(entry: dict, key: str, where: str) -> float:
    value = entry.get(key)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise WaypointFileError(f"{where}: '{key}' must be a finite number, got {value!r}")
    return float(value)


def _waypoint_from_entry(entry, where: str, yaw_required: bool) -> Waypoint:
    if not isinstance(entry, dict):
        raise WaypointFileError(f'{where}: expected a mapping with x, y, yaw_deg, got {entry!r}')
    x, y = _number(entry, 'x', where), _number(entry, 'y', where)
    yaw_deg = _number(entry, 'yaw_deg', where) if yaw_required or 'yaw_deg' in entry else None
    unknown = set(entry) - set(KEYS)
    if unknown:
        raise WaypointFileError(f'{where}: unknown keys {sorted(unknown)} (accepted: x, y, '
                                'yaw_deg, name)')
    return Waypoint(x, y, yaw_deg, name=str(entry.get('name', '')))


def load_waypoints(path: str | Path, frame_id: str = 'map',
                   yaw_required: bool = True) -> list[Waypoint]:
    """The waypoints of a YAML file whose poses are in ``frame_id`` (a file naming another frame
    is refused); ``yaw_required``: every entry must give ``yaw_deg``, else it may leave it out.
    Raises WaypointFileError naming the file, and the entry and field when one is bad."""
    path = Path(path)
    try:
        doc = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise WaypointFileError(f'{path}: cannot read waypoints: {exc}') from exc
    if not isinstance(doc, dict) or not isinstance(doc.get('waypoints'), list) \
            or not doc['waypoints']:
        raise WaypointFileError(f"{path}: expected a mapping with a non-empty list 'waypoints'")
    frame = doc.get('frame_id', frame_id)
    if frame != frame_id:
        raise WaypointFileError(f'{path}: frame_id must be {frame_id!r} (goals are sent in the '
                                f'{frame_id} frame), got {frame!r}')
    return [_waypoint_from_entry(e, f'{path}: waypoints[{i}]', yaw_required)
            for i, e in enumerate(doc['waypoints'])]
