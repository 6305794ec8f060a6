"""What a log's own laser says about itself: beams, field of view, range, "no return" readings.

A replay has no ``sensor_msgs/LaserScan.range_max`` to tell it where the measured ranges end, so
the profile is derived from the readings, once per log (:func:`sensor_profile`), and printed in
stats.json:

- ``max_range``: the declared maximum range where the log has one (ROBOTLASER1's field, a
  LaserScan's range_max), else the largest finite reading of the log;
- "no return": a laser with nothing in range reports a code at the top of its scale (a SICK LMS
  8191 cm, or 8183, 5115, 3276 cm, depending on the unit and mode), often spread over a few
  centimetres. Readings within ``NO_RETURN_BAND`` (1 %) of ``max_range`` are that code: they
  become +inf, no endpoint: dropped, as slam_gmapping drops readings beyond maxRange, or free
  space up to the usable range with ``clear_no_return`` (the replay's default,
  :mod:`omni_slam.replay`);
- dead beams: a beam that reads the same value in at least ``DEAD_SHARE`` of the scans (a filler
  value, a beam blocked by the robot itself) measures nothing; it is dropped (NaN), since as a
  "hit" it would draw a phantom wall and as a "no return" it would clear real ones;
- ``match_skip`` (the filter's lskip at least): beams skipped between two used by the particles'
  scan matcher, so that it scores at most ``MATCH_BEAMS`` beams of a scan: a 0.25 degree
  360 degree scanner's 1440 beams cost eight times a 180-beam one's in every particle and
  place a pose no better than every eighth of them;
- ``usable_range`` (maxUrange): ``max_range`` below the no-return band, capped at
  ``usable_cap`` [m]: beyond a few tens of metres a 0.5 to 1 degree beam spacing puts endpoints
  decimetres apart and an angle error of 0.1 degree moves them by centimetres, so far beams add
  ray-tracing time but little position.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

NO_RETURN_BAND = 0.01   # [-] readings above (1 - band) x max_range are "no return"
DEAD_SHARE = 0.95       # [-] a beam constant in this share of the scans is dead
MIN_SCANS_FOR_DEAD = 20  # [-] fewer scans than this: no beam is called dead
MATCH_BEAMS = 200       # [-] beams of a scan the particles' matcher scores, at most


@dataclass(frozen=True)
class SensorProfile:
    beams: int                 # [-] per scan (of the first scan when the count varies)
    fov: float                 # [rad] first to last beam
    resolution: float          # [rad] between neighbouring beams
    max_range: float           # [m] declared or largest reading
    no_return_above: float     # [m] readings at or above are "no return" (+inf)
    usable_range: float        # [m] maxUrange: longer beams are cropped, not matched
    dead_beams: tuple = ()     # beam indices dropped as dead
    declared: bool = False     # max_range is the sensor's own (range_max), not the largest reading

    @property
    def match_skip(self) -> int:
        """Beams to skip between two matched ones (lskip) so that at most MATCH_BEAMS are used."""
        return max(int(np.ceil(self.beams / MATCH_BEAMS)) - 1, 0)

    @property
    def max_range_param(self) -> float:
        """maxRange as slam_gmapping sets it: range_max - 0.01, or the no-return threshold."""
        return self.max_range - 0.01 if self.declared else self.no_return_above

    def as_dict(self) -> dict:
        return {"beams": self.beams, "fov_deg": round(float(np.degrees(self.fov)), 3),
                "resolution_deg": round(float(np.degrees(self.resolution)), 4),
                "max_range": self.max_range, "no_return_above": self.no_return_above,
                "usable_range": self.usable_range, "dead_beams": list(self.dead_beams),
                "declared_range": self.declared, "match_skip": self.match_skip}

    def clean(self, ranges: np.ndarray) -> np.ndarray:
        """Ranges with the no-return code as +inf and dead beams as NaN (a copy; dead beams
        only in scans of the profile's beam count)."""
        r = np.array(ranges, dtype=np.float64)
        with np.errstate(invalid="ignore"):
            r[r >= self.no_return_above] = np.inf
        if len(r) == self.beams:
            r[list(self.dead_beams)] = np.nan
        return r


def sensor_profile(readings, usable_cap: float) -> SensorProfile:
    """The profile of a log's readings (objects with ``angles``, ``ranges``, ``range_max``)."""
    if not readings:
        raise ValueError("the log has no laser readings")
    declared = [r.range_max for r in readings if getattr(r, "range_max", None)]
    largest = max(float(np.max(r.ranges[np.isfinite(r.ranges)], initial=0.0)) for r in readings)
    if largest <= 0.0 and not declared:
        raise ValueError("the log has no finite positive range reading")
    max_range = float(max(declared)) if declared else largest
    # declared: readings above it are "no return" (as slam_gmapping reads range_max)
    no_return = (max_range * (1.0 - NO_RETURN_BAND) if not declared
                 else float(np.nextafter(max_range, np.inf)))
    angles = np.asarray(readings[0].angles, dtype=np.float64)
    n = len(angles)
    resolution = float(np.median(np.abs(np.diff(angles)))) if n > 1 else 0.0
    return SensorProfile(beams=n, fov=float(abs(angles[-1] - angles[0])), resolution=resolution,
                         max_range=max_range, no_return_above=float(no_return),
                         usable_range=float(min(no_return - 0.01, usable_cap)),
                         dead_beams=_dead_beams(readings, n), declared=bool(declared))


def _dead_beams(readings, n: int) -> tuple:
    same = [r.ranges for r in readings if len(r.ranges) == n]
    if len(same) < MIN_SCANS_FOR_DEAD:
        return ()
    table = np.array(same)
    first = np.round(table, 3)
    dead = []
    for i in range(n):
        values, counts = np.unique(first[:, i], return_counts=True)
        if counts.max() >= DEAD_SHARE * len(table) and np.isfinite(values[np.argmax(counts)]):
            dead.append(i)
    return tuple(dead)
