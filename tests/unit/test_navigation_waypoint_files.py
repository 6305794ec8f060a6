"""Unit tests of the waypoint files of the mission (worlds/*.waypoints.yaml and the integration
tests' ones, read by omni_common.waypoints.load_waypoints): their values, the errors of bad files,
and their waypoints checked against the walls of the SDF worlds. No ROS master."""
from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from scipy import ndimage

from omni_common.waypoints import Waypoint, WaypointFileError, load_waypoints

REPO = Path(__file__).resolve().parents[2]


# ---- waypoint files ----------

def test_load_waypoints_reads_the_repo_files():
    for name in ('maze', 'kitchen1', 'report'):
        wps = load_waypoints(REPO / 'worlds' / f'{name}.waypoints.yaml')
        assert len(wps) == 8 and all(isinstance(w, Waypoint) for w in wps)


def test_report_waypoints_are_verbatim():
    wps = load_waypoints(REPO / 'worlds' / 'report.waypoints.yaml')
    assert [(w.x, w.y, w.yaw_deg) for w in wps] == [
        (2, 3, 0), (5, 0, 90), (7, 3, -30), (5, 3, 150), (5, 3, 45), (7.5, -3, 90),
        (5.5, -2.5, -90), (0, -2.5, 90)]


@pytest.mark.parametrize('text, pattern', [
    ('waypoints: []', 'non-empty list'),
    ('[1, 2]', 'non-empty list'),
    ('frame_id: odom\nwaypoints: [{x: 1, y: 2, yaw_deg: 0}]', "frame_id must be 'map'"),
    ('waypoints: [{x: 1, y: 2}]', r"waypoints\[0\]: 'yaw_deg' must be a finite number"),
    ('waypoints: [{x: 1, y: .nan, yaw_deg: 0}]', "'y' must be a finite number"),
    ('waypoints: [{x: 1, y: 2, yaw_deg: 0}, {x: a, y: 2, yaw_deg: 0}]', r'waypoints\[1\]'),
    ('waypoints: [{x: 1, y: 2, yaw: 0}]', "'yaw_deg' must be"),
    ('waypoints: [{x: 1, y: 2, yaw_deg: 0, z: 1}]', r"unknown keys \['z'\]"),
    ('waypoints: [{x: 1', 'cannot read'),
])
def test_bad_waypoint_files_are_rejected_with_file_and_entry(tmp_path, text, pattern):
    path = tmp_path / 'bad.yaml'
    path.write_text(text)
    with pytest.raises(WaypointFileError, match=pattern):
        load_waypoints(path)
    with pytest.raises(WaypointFileError, match='cannot read'):
        load_waypoints(tmp_path / 'missing.yaml')


def wall_boxes(world: Path):
    """(cx, cy, yaw, length, thickness) of every box collision in a flattened SDF world,
    parsed here independently of omni_sim."""
    boxes = []
    for link in ET.parse(world).getroot().iter('link'):
        size = link.find('collision/geometry/box/size')
        if size is None:
            continue
        sx, sy, _ = (float(v) for v in size.text.split())
        pose = [float(v) for v in link.find('pose').text.split()]
        boxes.append((pose[0], pose[1], pose[5], sx, sy))
    return boxes


def clearance(points, boxes):
    """Exact 2-D distance [m] from each point to the nearest wall box."""
    pts = np.atleast_2d(np.asarray(points, dtype=float))
    best = np.full(len(pts), np.inf)
    for cx, cy, yaw, sx, sy in boxes:
        c, s = math.cos(yaw), math.sin(yaw)
        dx, dy = pts[:, 0] - cx, pts[:, 1] - cy
        ex = np.maximum(np.abs(c * dx + s * dy) - sx / 2, 0.0)
        ey = np.maximum(np.abs(-s * dx + c * dy) - sy / 2, 0.0)
        best = np.minimum(best, np.hypot(ex, ey))
    return best


def reachable_labels(boxes, points, radius, res=0.05):
    """4-connected component of each point (and of the spawn 0, 0) among the raster cells whose
    centre keeps at least ``radius`` from every wall."""
    axis = np.arange(-12.0, 12.0, res)
    gx, gy = np.meshgrid(axis, axis, indexing='ij')
    free = clearance(np.c_[gx.ravel(), gy.ravel()], boxes).reshape(gx.shape) >= radius
    labels, _ = ndimage.label(free)

    def cell(x, y):
        return labels[int(round((x + 12.0) / res)), int(round((y + 12.0) / res))]
    return cell(0.0, 0.0), [cell(x, y) for x, y in points]


@pytest.mark.parametrize('world, min_clearance, route_radius', [
    ('maze', 0.4, 0.6),       # every route between maze waypoints is >= 1.2 m wide
    ('kitchen1', 0.4, 0.5),   # ... and >= 1.0 m in kitchen1 (its 0.98 m corridor avoided)
])
def test_world_waypoints_have_clearance_and_are_reachable(world, min_clearance, route_radius):
    boxes = wall_boxes(REPO / 'worlds' / f'{world}.world')
    wps = load_waypoints(REPO / 'worlds' / f'{world}.waypoints.yaml')
    pts = [(w.x, w.y) for w in wps]
    cl = clearance(pts, boxes)
    assert cl.min() >= min_clearance, dict(zip([w.name for w in wps], cl.round(3), strict=True))
    spawn, labels = reachable_labels(boxes, pts, radius=0.2)  # 0.4 m-wide robot
    assert spawn != 0 and labels == [spawn] * len(pts)
    # wide routes: reachable while keeping route_radius (except the waypoints' own cells)
    spawn, labels = reachable_labels(boxes, pts, radius=min(route_radius, cl.min() - 0.01))
    assert labels == [spawn] * len(pts)


@pytest.mark.parametrize('world, reachable', [
    ('maze', [0, 1, 3, 4]),      # the report's 1, 2, 4, 5; 3, 6, 7, 8 are outside the walls
    ('kitchen1', [1, 6, 7]),     # the report's 2, 7, 8; the others hug a wall
])
def test_report_waypoints_reachability_matches_the_file_comment(world, reachable):
    boxes = wall_boxes(REPO / 'worlds' / f'{world}.world')
    wps = load_waypoints(REPO / 'worlds' / 'report.waypoints.yaml')
    pts = [(w.x, w.y) for w in wps]
    ok = clearance(pts, boxes) >= 0.3
    spawn, labels = reachable_labels(boxes, pts, radius=0.2)
    found = [i for i, (c, lab) in enumerate(zip(ok, labels, strict=True))
             if c and lab == spawn]
    assert found == reachable


def test_patrol_test_waypoints_are_the_maze_ones_plus_one_outside():
    maze = load_waypoints(REPO / 'worlds' / 'maze.waypoints.yaml')
    patrol = load_waypoints(REPO / 'tests' / 'integration' / 'patrol.waypoints.yaml')
    assert patrol[:3] + patrol[4:] == maze
    boxes = wall_boxes(REPO / 'worlds' / 'maze.world')
    spawn, labels = reachable_labels(boxes, [(patrol[3].x, patrol[3].y)], radius=0.2)
    assert labels[0] != spawn  # outside the maze: unreachable

