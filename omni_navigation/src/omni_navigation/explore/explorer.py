"""The exploration loop's decisions, without ROS: the explore node calls ``plan`` at
planner_frequency with the latest map, path costmap and robot pose, sends the goal it is given
to move_base, and reports how each goal ended (``goal_ended``).

Each cycle, on the known part of the map plus the sensor range around it: find the frontiers
inside the region (:mod:`.region`: ``boundary`` and ``max_distance`` from the robot's pose at
the first cycle; unknown space outside it is not worth exploring), less the places where they
could not be cleared; judge the approaches that ended (:mod:`.approaches`) on the first map
after their end; end the current approach if it made no progress for ``progress_timeout`` (its
path did not get shorter; its frontier is then dropped) or its frontier is gone; give each
frontier a goal (inside the region, reachable through the path costmap, its unknown cells
taken from the map where the map knows them) and a gain (:mod:`.selection`), and drop the open
ones (nothing beyond them within the sensor range) where approaches into open space are used
up or whose goal has no wall within the sensor range; the path costs and scores are worked out
for the frontiers that could score best (:func:`.selection.price`). Then keep the current frontier
unless another scores better by ``switch_margin`` (a new goal is sent when the current
frontier's goal moved more than ``goal_update_distance``), or go for the best one. With no
frontier worth visiting on two successive maps (and no approach waiting to be judged)
exploration is complete. Goals keep the robot's heading: the omni base drives sideways and the
lidar sees all around, so it never turns on the spot to look.

Frames: every pose and point is in the map's frame [m, rad]; times are [s].
"""
from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from ..costmap.costs import FREE_SPACE
from ..costmap.grid import Costmap2D
from ..planner.global_planner import GlobalPlannerParams
from .approaches import ENDED_GOAL, Approach, ApproachBook, is_open
from .frontiers import (
    Classes,
    Frontier,
    classify,
    crop,
    find_frontiers,
    known_window,
    window_over,
)
from .params import ExploreParams
from .region import Region
from .selection import (
    PathSearch,
    assign_gains,
    assign_goals,
    drop,
    fill_unknown_from_map,
    price,
)

PROGRESS_STEP = 0.1  # [m] a path to the goal this much shorter than ever before: progress
RATE_WINDOW = 30.0  # [s] over which the exploration rate is measured
# the reason of the wait while the path costmap does not cover the robot (the node logs it)
NO_PATH_COSTMAP = "the path costmap does not cover the robot yet"


@dataclass
class Decision:
    action: str  # "goal": send ``goal``; "keep": carry on; "wait"; "complete"
    goal: np.ndarray | None = None  # (x, y, yaw) [m, m, rad]
    reason: str = ""


class Explorer:
    def __init__(self, params: ExploreParams, planner: GlobalPlannerParams | None = None):
        self.p = params.validate()
        self.planner = (planner or GlobalPlannerParams()).validate()
        self.book = ApproachBook(params.max_failed_approaches, params.blacklist_radius,
                                 params.sensor_range)
        self.approach: Approach | None = None
        self.ended: list[Approach] = []  # waiting for a fresh map to be judged
        self.frontiers: list[Frontier] = []
        self.grid: Costmap2D | None = None  # the part of the map worked on, and its classes
        self.classes: Classes | None = None
        self.region = Region.of(params.boundary, params.max_distance)  # start set at cycle 1
        self.allowed: np.ndarray | None = None  # the region's cells of ``grid`` (None: all)
        self.started: float | None = None
        self.finished: float | None = None
        self.empty_maps: set = set()  # stamps of successive maps without a frontier
        self.areas: deque = deque()  # (time, explored area) for the rate
        self.events: list[str] = []  # what was judged, for the log (drain_events)
        self.path_length = 0.0
        self.last_xy: np.ndarray | None = None
        self.goals_sent = 0

    # --- inputs -------------------------------------------------------------------------
    def add_pose(self, pose) -> None:
        """The robot's pose (x, y, yaw) now: adds to the path length."""
        xy = np.asarray(pose[:2], dtype=float)
        if self.last_xy is not None and self.finished is None and self.started is not None:
            self.path_length += float(np.hypot(*(xy - self.last_xy)))
        self.last_xy = xy

    def goal_ended(self, outcome: str, now: float) -> None:
        """move_base's result for the current goal: "succeeded" or "aborted"."""
        if self.approach is not None:
            self._end(outcome, now)

    # --- the cycle ------------------------------------------------------------------------
    def plan(self, grid: Costmap2D, costmap: Costmap2D, pose, now: float,
             map_stamp: float) -> Decision:
        """The decision of this cycle (see the module doc). ``grid`` is the frontier map
        (:func:`.frontiers.map_grid`), ``costmap`` the path costmap, ``pose`` (x, y, yaw)."""
        if self.finished is not None:
            return Decision("complete", reason="exploration complete")
        p = self.p
        window = known_window(grid, int(np.ceil((p.sensor_range + 1.0) / grid.resolution)))
        if window[0].stop <= window[0].start:
            return Decision("wait", reason="nothing is known yet")
        if self.started is None:
            self._start_exploring(pose, now)
        work = crop(grid, window)  # the known cells and the sensor range around them
        classes = classify(work)
        self.allowed = self.region.mask(work)
        if self.allowed is not None:
            classes.unknown &= self.allowed  # outside, unknown space is not worth exploring
        self.grid, self.classes = work, classes
        labels, frontiers = self._frontiers()
        if self._judge(frontiers, now, map_stamp):
            labels, frontiers = self._frontiers()  # less the new failures
        path_map = crop(costmap, window_over(costmap, work))  # a copy
        fill_unknown_from_map(path_map, work, classes)
        paths = PathSearch(path_map, pose[:2], self.planner)
        if paths.start is None:
            # move_base's first global costmap, before its static layer has the map: nothing
            # can be judged unreachable on it (docs/exploration.md, "Waiting for the costmap")
            self._record_area(grid, now)
            return Decision("wait", reason=NO_PATH_COSTMAP)
        self._check_progress(paths, now)
        # goals and gains only where they count: a smaller frontier is dropped whatever they
        # are (the SLAM's noise leaves hundreds of 1-3 cell ones in a large map)
        assign_goals(frontiers, labels, work, classes, paths, p.goal_clearance, self.allowed,
                     min_size=p.min_frontier_size)
        assign_gains(frontiers, work, classes, p.sensor_range)
        drop(frontiers, p.min_frontier_size, p.min_gain)
        self._open_space(frontiers)
        self._hold_back(frontiers)
        self._price([f for f in frontiers if f.worth], paths)
        self.frontiers = frontiers
        self._record_area(grid, now)
        return self._decide(frontiers, pose, now, map_stamp)

    def _price(self, worth: list[Frontier], paths: PathSearch) -> None:
        """Path costs and scores of the frontiers worth visiting that the choice needs: the
        current approach's frontier and every one that could score best (:func:`.price`)."""
        current = self._current(worth)
        price(worth, paths, self.p.potential_scale, self.p.gain_scale,
              [] if current is None else [current])

    def _start_exploring(self, pose, now: float) -> None:
        self.started = now
        self.region = Region.of(self.p.boundary, self.p.max_distance, pose)
        if self.region.boundary is not None and not self.region.contains(pose[0], pose[1]):
            self.events.append(f"the robot starts at ({pose[0]:.2f}, {pose[1]:.2f}), outside "
                               f"~boundary: only frontiers inside it are explored")

    def _frontiers(self):
        keep = ~self.book.not_cleared_mask(self.grid)
        if self.allowed is not None:
            keep &= self.allowed
        return find_frontiers(self.grid, self.classes, keep, self.p.sensor_range / 2.0)

    def _open_space(self, frontiers) -> None:
        """Mark the open frontiers; drop those where approaches into open space are used up,
        and those whose goal has no wall within ``sensor_range``: from there the lidar sees
        nothing but empty space, and the SLAM nothing to hold its pose to (in the simulator, in
        a world open on one side, the robot drove on into empty space for 84 m and the SLAM
        ended up placing it 40 m beyond the room's closed west side)."""
        any_wall = None
        for f in frontiers:
            if f.worth:
                anchor = self._anchor(f)
                f.open = is_open(anchor, f.goal, self.grid, self.classes, self.p.sensor_range)
                if f.open and self.book.open_exhausted(anchor):
                    f.dropped = "open space"
                elif f.open:
                    if any_wall is None:
                        any_wall = bool(self.classes.occupied.any())
                    if self._wall_distance(f.goal, any_wall) > self.p.sensor_range:
                        f.dropped = "open space: no wall within the sensor range"

    def _wall_distance(self, xy, any_wall: bool) -> float:
        """Distance [m] from the cell under ``xy`` [m] to the nearest occupied cell of the
        worked-on grid if within ``sensor_range`` (inf off the grid, 0 while no cell is
        occupied: nothing to judge by yet); beyond it, some value larger than sensor_range:
        the distance transform runs on the square of cells within sensor_range + 1 cell of it
        only (a nearer wall lies inside)."""
        grid, occupied = self.grid, self.classes.occupied
        mx, my, inside = grid.world_to_map(xy[0], xy[1])
        if not inside:
            return np.inf
        if not any_wall:
            return 0.0
        r = int(np.ceil(self.p.sensor_range / grid.resolution)) + 1
        y0, x0 = max(0, int(my) - r), max(0, int(mx) - r)
        block = occupied[y0:int(my) + r + 1, x0:int(mx) + r + 1]
        if not block.any():
            return np.inf
        d = ndimage.distance_transform_edt(~block)
        return float(d[int(my) - y0, int(mx) - x0]) * grid.resolution

    def _decide(self, frontiers, pose, now, map_stamp) -> Decision:
        worth = [f for f in frontiers if f.worth]
        current = self._current(worth)
        if self.approach is not None and current is None:
            self._end("gone", now)
        if not worth:
            return self._nothing_left(map_stamp, now)
        self.empty_maps.clear()
        best = min(worth, key=lambda f: f.cost)
        if current is not None:
            if best is current or best.cost > current.cost - self.p.switch_margin:
                return self._follow(current, pose, now)
            self._end("switched", now)
        return self._start(best, pose, now)

    def _nothing_left(self, map_stamp, now) -> Decision:
        if self.ended or any(f.dropped == "judging" for f in self.frontiers):
            return Decision("wait", reason="waiting for a map to judge the last goal")
        self.empty_maps.add(map_stamp)
        if len(self.empty_maps) < 2:
            return Decision("wait", reason="no frontier left: confirming on the next map")
        self.finished = now
        return Decision("complete", reason="no reachable frontier worth visiting is left")

    def _start(self, f: Frontier, pose, now) -> Decision:
        self.approach = Approach(goal=f.goal.copy(), anchor=self._anchor(f), started=now,
                                 last_progress=now)
        if f.open:
            self.book.went_out(self.approach.anchor, f.goal)
        self.goals_sent += 1
        return Decision("goal", self._goal_pose(f.goal, pose),
                        f"frontier of {f.size:.1f} m, {f.gain:.1f} m^2 in view, path "
                        f"{f.path_cost:.1f} m")

    def _follow(self, f: Frontier, pose, now: float) -> Decision:
        a = self.approach
        if np.hypot(*(f.goal - a.goal)) > self.p.goal_update_distance:
            a.new_goal(f.goal, self._anchor(f), now)
            self.goals_sent += 1
            return Decision("goal", self._goal_pose(f.goal, pose), "the frontier moved")
        a.anchor = self._anchor(f)
        return Decision("keep")

    @staticmethod
    def _goal_pose(goal, pose) -> np.ndarray:
        return np.array([goal[0], goal[1], float(pose[2])])

    def _anchor(self, f: Frontier) -> np.ndarray:
        """The frontier cell nearest the frontier's goal [m]."""
        wx, wy = self.grid.map_to_world(f.cells[:, 0], f.cells[:, 1])
        i = int(np.argmin(np.hypot(wx - f.goal[0], wy - f.goal[1])))
        return np.array([wx[i], wy[i]])

    def _current(self, worth: list[Frontier]) -> Frontier | None:
        """The worth-visiting frontier of the current approach, or None: the one with a cell
        nearest its anchor, within ``sensor_range / 2`` (the longest piece of a frontier).
        Driving towards a frontier the lidar sees into it: its cells near the anchor go, or
        are left as fragments shorter than min_frontier_size, and what is left of it lies on
        beyond; the approach follows it there (the goal is updated) rather than starting
        afresh between frontiers of about the same score on either side (in the generated
        warehouses the robot then turned back and forth between them)."""
        if self.approach is None:
            return None
        best, best_d = None, self.p.sensor_range / 2.0
        for f in worth:
            d = self._distance_to(f, self.approach.anchor)
            if d <= best_d:
                best, best_d = f, d
        return best

    def _distance_to(self, f: Frontier, xy) -> float:
        wx, wy = self.grid.map_to_world(f.cells[:, 0], f.cells[:, 1])
        return float(np.min(np.hypot(wx - xy[0], wy - xy[1])))

    def _hold_back(self, frontiers) -> None:
        """Frontiers at the place of an ended goal are not chosen before it is judged."""
        pending = [a.anchor for a in self.ended if a.outcome in ENDED_GOAL]
        for f in frontiers:
            if f.worth and any(self._distance_to(f, xy) <= self.p.blacklist_radius
                               for xy in pending):
                f.dropped = "judging"

    # --- approaches -----------------------------------------------------------------------
    def _end(self, outcome: str, now: float) -> None:
        a = self.approach
        a.ended, a.outcome = now, outcome
        self.ended.append(a)
        self.approach = None

    def _check_progress(self, paths, now) -> None:
        """End the approach as "no progress" when its path to the goal (through the path
        costmap, from the robot) got no PROGRESS_STEP shorter for ``progress_timeout``: along
        the path, a detour round a wall is progress (explore_lite: the straight line to the
        frontier's nearest cell, any decrease)."""
        a = self.approach
        if a is None:
            return
        a.update_progress(paths.length_to(a.goal[0], a.goal[1]), now, PROGRESS_STEP)
        if now - a.last_progress > self.p.progress_timeout:
            self._end("no progress", now)

    def _judge(self, frontiers, now: float, map_stamp: float) -> bool:
        """Judge the ended approaches once a map newer than their end (or map_wait) came; a
        frontier is still there if one of at least min_frontier_size is near its anchor.
        True when a failure was recorded."""
        big = [f for f in frontiers if f.size >= self.p.min_frontier_size]
        waiting, failed = [], False
        for a in self.ended:
            if map_stamp < a.ended and now - a.ended < self.p.map_wait:
                waiting.append(a)
                continue
            there = any(self._distance_to(f, a.anchor) <= self.p.blacklist_radius for f in big)
            kind = self.book.judge(a, there)
            if kind:
                self.events.append(f"the goal ({a.goal[0]:.2f}, {a.goal[1]:.2f}) "
                                   f"({a.outcome}): {kind}")
            failed |= bool(kind)
        self.ended = waiting
        return failed

    def drain_events(self) -> list[str]:
        """What was judged since the last call (approaches that failed), oldest first."""
        out, self.events = self.events, []
        return out

    # --- progress -------------------------------------------------------------------------
    def _record_area(self, grid: Costmap2D, now: float) -> None:
        self.areas.append((now, self.explored_area(grid)))
        while len(self.areas) > 2 and now - self.areas[1][0] >= RATE_WINDOW:
            self.areas.popleft()

    @staticmethod
    def explored_area(grid: Costmap2D) -> float:
        """Known free area [m^2] of a map grid."""
        return float(np.count_nonzero(grid.data == FREE_SPACE)) * grid.resolution ** 2

    def progress(self, now: float) -> dict:
        """Figures for the progress log line and the ~progress topic."""
        worth = [f for f in self.frontiers if f.worth]
        area = self.areas[-1][1] if self.areas else 0.0
        rate = 0.0
        if len(self.areas) > 1 and self.areas[-1][0] > self.areas[0][0]:
            rate = (self.areas[-1][1] - self.areas[0][1]) / (self.areas[-1][0] -
                                                              self.areas[0][0])
        gain = float(sum(f.gain for f in worth))
        eta = gain / rate if rate > 1e-3 else math.inf
        end = self.finished if self.finished is not None else now
        return {"state": "complete" if self.finished is not None else "exploring",
                "elapsed_s": 0.0 if self.started is None else end - self.started,
                "explored_m2": area, "rate_m2_s": rate, "frontiers": len(worth),
                "frontier_gain_m2": gain, "eta_s": eta, "path_m": self.path_length,
                "goals": self.goals_sent, "not_cleared": len(self.book.failures),
                "open_approaches": len(self.book.outings),
                "goal": None if self.approach is None else self.approach.goal.tolist()}
