"""CARMEN laser logs (FLASER, ROBOTLASER1, ODOM) for offline replay, plain or gzipped.

A log is read into a list of :class:`LaserReading`: the time, the beam angles [rad] in the laser
frame, the ranges [m] and the laser's pose (x [m], y [m], theta [rad]) in the odometry frame at
that time. FLASER lines carry no angles: n beams are taken to span 180 degrees from -90, at
180 / (n - 1) degrees when n is odd (181 or 361 beams: both ends included, as a SICK LMS at 1 or
0.5 degrees reports them) and at 180 / n degrees when n is even (180 or 360). ROBOTLASER1 lines
carry their own start angle, resolution and maximum range.

The odometry is the one inside the laser lines, so a log without ODOM lines replays as well.
Other message types (PARAM, NEFF, RAWLASER, ...) are skipped and counted
(:attr:`CarmenLog.skipped`). A malformed line raises :class:`LogFormatError` naming the file and
line, except the last line of the file: a log cut off while it was being written ends in half a
line, which is skipped (:attr:`CarmenLog.truncated`).
"""
from __future__ import annotations

import gzip
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

USED = ("FLASER", "ROBOTLASER1", "ODOM")


class LogFormatError(ValueError):
    """A log that cannot be read: the message names the file and, for text logs, the line."""


@dataclass(frozen=True)
class LaserReading:
    stamp: float            # [s]
    angles: np.ndarray      # [rad] (n,), shared between readings of one laser
    ranges: np.ndarray      # [m] (n,)
    odom: np.ndarray        # laser pose in the odom frame (3,)
    range_max: float | None = None  # [m] the sensor's declared maximum range, if the log has it


@dataclass(frozen=True)
class OdomReading:
    stamp: float            # [s]
    pose: np.ndarray        # robot pose in the odom frame (3,)


@dataclass
class CarmenLog:
    lasers: list[LaserReading] = field(default_factory=list)
    odoms: list[OdomReading] = field(default_factory=list)
    skipped: Counter = field(default_factory=Counter)  # lines of other message types, by type
    truncated: str = ""     # the cut-off last line's reason, "" when the log ends cleanly


def read_carmen(path) -> tuple[list[LaserReading], list[OdomReading]]:
    """Laser readings (FLASER, ROBOTLASER1) and odometry (ODOM) of a CARMEN log, in file order."""
    log = read_carmen_log(path)
    return log.lasers, log.odoms


def read_carmen_log(path) -> CarmenLog:
    """The whole log: readings, odometry, skipped message types and a truncated last line."""
    path = Path(path)
    log = CarmenLog()
    angle_cache: dict = {}
    lines = _lines(path)
    bad = None  # (line number, message) of the last malformed line seen
    for lineno, line in enumerate(lines, 1):
        fields = line.split()
        if not fields:
            continue
        if bad is not None:  # a malformed line with more after it: not a cut-off end
            raise LogFormatError(bad[1])
        if fields[0].startswith("#"):
            continue
        kind = fields[0]
        if kind not in USED:
            log.skipped[kind] += 1
            continue
        try:
            if kind in ("FLASER", "ROBOTLASER1"):
                r = (_flaser if kind == "FLASER" else _robotlaser)(fields, angle_cache)
                if np.all(np.isfinite(r.odom)) and np.isfinite(r.stamp):
                    log.lasers.append(r)
                else:  # a pose of NaN cannot be placed anywhere
                    log.skipped[f"{kind} without a finite pose or time"] += 1
            else:
                log.odoms.append(OdomReading(float(fields[7]),
                                             np.array([float(v) for v in fields[1:4]])))
        except (ValueError, IndexError) as e:
            bad = (lineno, f"{path}:{lineno}: malformed {kind} line: {e}")
    if bad is not None:
        log.truncated = bad[1]
    return log


def _lines(path: Path):
    """The log's lines (a generator; gzip by the .gz suffix); an unreadable file names itself."""
    try:
        if path.suffix == ".gz":
            f = gzip.open(path, "rt", encoding="ascii", errors="replace")
        else:
            f = path.open(encoding="ascii", errors="replace")
    except OSError as e:
        raise LogFormatError(f"{path}: cannot open: {e.strerror or e}") from e
    return _read(f, path)


def _read(f, path: Path):
    with f:
        try:
            yield from f
        except (OSError, EOFError) as e:  # a corrupt or cut-off gzip stream
            raise LogFormatError(f"{path}: cannot read: {e}") from e


def _angles(cache: dict, start: float, step: float, n: int) -> np.ndarray:
    key = (start, step, n)
    if key not in cache:
        cache[key] = start + step * np.arange(n)
    return cache[key]


def flaser_angles(n: int) -> tuple[float, float]:
    """(start [rad], step [rad]) of n FLASER beams over 180 degrees (see the module doc)."""
    return -np.pi / 2, np.pi / (n - 1 if n % 2 and n > 1 else n)


def _flaser(f: list[str], cache: dict) -> LaserReading:
    n = int(f[1])
    if n <= 0 or len(f) < n + 9:
        raise ValueError(f"{n} readings announced, {len(f)} fields")
    ranges = np.array(f[2:2 + n], dtype=np.float64)
    pose = np.array(f[2 + n:5 + n], dtype=np.float64)
    stamp = float(f[8 + n])
    return LaserReading(stamp, _angles(cache, *flaser_angles(n), n), ranges, pose)


def _robotlaser(f: list[str], cache: dict) -> LaserReading:
    start, res, max_range = float(f[2]), float(f[4]), float(f[5])
    n = int(f[8])
    nrem = int(f[9 + n])
    k = 10 + n + nrem
    if n <= 0 or len(f) < k + 12:
        raise ValueError(f"{n} readings announced, {len(f)} fields")
    ranges = np.array(f[9:9 + n], dtype=np.float64)
    pose = np.array(f[k:k + 3], dtype=np.float64)
    stamp = float(f[k + 11])
    return LaserReading(stamp, _angles(cache, start, res, n), ranges, pose,
                        max_range if max_range > 0.0 else None)
