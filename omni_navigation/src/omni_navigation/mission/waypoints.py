"""Waypoint files (the YAML files of ``worlds/``): goal poses in the map frame."""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import yaml


class WaypointFileError(ValueError):
    """A waypoint file cannot be read or is malformed (the message names file and entry)."""


@dataclass(frozen=True)
class Waypoint:
    """A goal pose in the map frame: x [m], y [m], yaw_deg [deg]; ``name`` only for logs."""

    x: float
    y: float
    yaw_deg: float
    name: str = ''

    def describe(self, index: int) -> str:
        label = f" '{self.name}'" if self.name else ''
        return f'waypoint {index}{label} ({self.x:.2f}, {self.y:.2f}, {self.yaw_deg:g} deg)'

    def as_dict(self) -> dict:
        return {'x': self.x, 'y': self.y, 'yaw_deg': self.yaw_deg, 'name': self.name}


def _waypoint_from_entry(entry, where: str) -> Waypoint:
    if not isinstance(entry, dict):
        raise WaypointFileError(f'{where}: expected a mapping with x, y, yaw_deg, got {entry!r}')
    values = []
    for key in ('x', 'y', 'yaw_deg'):
        value = entry.get(key)
        if isinstance(value, bool) or not isinstance(value, (int, float)) \
                or not math.isfinite(value):
            raise WaypointFileError(f"{where}: '{key}' must be a finite number, got {value!r}")
        values.append(float(value))
    unknown = set(entry) - {'x', 'y', 'yaw_deg', 'name'}
    if unknown:
        raise WaypointFileError(f'{where}: unknown keys {sorted(unknown)} (accepted: x, y, '
                                'yaw_deg, name)')
    return Waypoint(*values, name=str(entry.get('name', '')))


def load_waypoints(path: str | Path) -> list[Waypoint]:
    """Read a waypoint YAML file: ``frame_id: map`` (optional) and ``waypoints:`` a non-empty
    list of ``{x, y, yaw_deg, name?}``. Raises WaypointFileError naming the file and entry."""
    path = Path(path)
    try:
        doc = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise WaypointFileError(f'{path}: cannot read waypoints: {exc}') from exc
    if not isinstance(doc, dict) or not isinstance(doc.get('waypoints'), list) \
            or not doc['waypoints']:
        raise WaypointFileError(f"{path}: expected a mapping with a non-empty list 'waypoints'")
    frame = doc.get('frame_id', 'map')
    if frame != 'map':
        raise WaypointFileError(f"{path}: frame_id must be 'map' (goals are sent in the map "
                                f'frame), got {frame!r}')
    return [_waypoint_from_entry(e, f'{path}: waypoints[{i}]')
            for i, e in enumerate(doc['waypoints'])]
