"""CARMEN laser logs (FLASER, ROBOTLASER1, ODOM) for offline replay.

A log is read into a list of :class:`LaserReading`: the time, the beam angles [rad] in the laser
frame, the ranges [m] and the laser's pose (x [m], y [m], theta [rad]) in the odometry frame at
that time. A malformed line raises :class:`LogFormatError` naming the file and line.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np


class LogFormatError(ValueError):
    """A log that cannot be read: the message names the file and, for text logs, the line."""


@dataclass(frozen=True)
class LaserReading:
    stamp: float            # [s]
    angles: np.ndarray      # [rad] (n,), shared between readings of one laser
    ranges: np.ndarray      # [m] (n,)
    odom: np.ndarray        # laser pose in the odom frame (3,)


@dataclass(frozen=True)
class OdomReading:
    stamp: float            # [s]
    pose: np.ndarray        # robot pose in the odom frame (3,)


def read_carmen(path) -> tuple[list[LaserReading], list[OdomReading]]:
    """Laser readings (FLASER, ROBOTLASER1) and odometry (ODOM) of a CARMEN log, in file order."""
    path = Path(path)
    lasers: list[LaserReading] = []
    odoms: list[OdomReading] = []
    angle_cache: dict = {}
    try:
        lines = path.open(encoding="ascii", errors="replace")
    except OSError as e:
        raise LogFormatError(f"{path}: cannot open: {e.strerror}") from e
    with lines:
        for lineno, line in enumerate(lines, 1):
            fields = line.split()
            if not fields or fields[0].startswith("#"):
                continue
            try:
                if fields[0] == "FLASER":
                    lasers.append(_flaser(fields, angle_cache))
                elif fields[0] == "ROBOTLASER1":
                    lasers.append(_robotlaser(fields, angle_cache))
                elif fields[0] == "ODOM":
                    odoms.append(OdomReading(float(fields[7]),
                                             np.array([float(v) for v in fields[1:4]])))
            except (ValueError, IndexError) as e:
                raise LogFormatError(f"{path}:{lineno}: malformed {fields[0]} line: {e}") from e
    return lasers, odoms


def _angles(cache: dict, start: float, step: float, n: int) -> np.ndarray:
    key = (start, step, n)
    if key not in cache:
        cache[key] = start + step * np.arange(n)
    return cache[key]


def _flaser(f: list[str], cache: dict) -> LaserReading:
    n = int(f[1])
    if n <= 0 or len(f) < n + 9:
        raise ValueError(f"{n} readings announced, {len(f)} fields")
    ranges = np.array(f[2:2 + n], dtype=np.float64)
    pose = np.array(f[2 + n:5 + n], dtype=np.float64)
    stamp = float(f[8 + n])
    return LaserReading(stamp, _angles(cache, -np.pi / 2, np.pi / n, n), ranges, pose)


def _robotlaser(f: list[str], cache: dict) -> LaserReading:
    start, res = float(f[2]), float(f[4])
    n = int(f[8])
    nrem = int(f[9 + n])
    k = 10 + n + nrem
    if n <= 0 or len(f) < k + 12:
        raise ValueError(f"{n} readings announced, {len(f)} fields")
    ranges = np.array(f[9:9 + n], dtype=np.float64)
    pose = np.array(f[k:k + 3], dtype=np.float64)
    stamp = float(f[k + 11])
    return LaserReading(stamp, _angles(cache, start, res, n), ranges, pose)
