"""The tour controller reaches its waypoints; the maze tour keeps clear of the maze's walls."""
import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from omni_common.se2 import compose, exp_twist
from omni_common.waypoints import Waypoint, load_waypoints
from omni_slam.tour import TourController, TourParams

REPO = Path(__file__).resolve().parents[2]


def maze_boxes():
    """Wall footprints (cx, cy, half length, half width, yaw) from worlds/maze.world."""
    root = ET.parse(REPO / "worlds" / "maze.world").getroot()
    boxes = []
    for link in root.iter("link"):
        pose, size = link.find("pose"), link.find(".//collision/geometry/box/size")
        if pose is None or size is None:
            continue
        x, y, _, _, _, yaw = (float(v) for v in pose.text.split())
        sx, sy, _ = (float(v) for v in size.text.split())
        if sx > 50:  # the ground plane
            continue
        boxes.append((x, y, sx / 2, sy / 2, yaw))
    return boxes


def distance_to_box(px, py, box):
    cx, cy, hx, hy, yaw = box
    c, s = math.cos(yaw), math.sin(yaw)
    lx, ly = c * (px - cx) + s * (py - cy), -s * (px - cx) + c * (py - cy)
    dx, dy = np.maximum(np.abs(lx) - hx, 0), np.maximum(np.abs(ly) - hy, 0)
    return np.hypot(dx, dy)


def test_maze_tour_keeps_clear_of_every_wall():
    boxes = maze_boxes()
    assert len(boxes) == 15
    wps = load_waypoints(REPO / "worlds" / "maze.tour.yaml", frame_id="world", yaw_required=False)
    pts = [(0.0, 0.0)] + [(w.x, w.y) for w in wps]
    length = 0.0
    for (x0, y0), (x1, y1) in zip(pts[:-1], pts[1:], strict=True):
        t = np.linspace(0, 1, 200)
        px, py = x0 + t * (x1 - x0), y0 + t * (y1 - y0)
        clearance = min(distance_to_box(px, py, b).min() for b in boxes)
        assert clearance >= 0.3, ((x0, y0), (x1, y1), clearance)
        length += math.hypot(x1 - x0, y1 - y0)
    assert 60 < length < 120


def simulate(controller, start, dt=0.05, steps=4000):
    pose = np.array(start, float)
    for _ in range(steps):
        vx, vy, wz = controller.command(pose, dt)
        pose = compose(pose, exp_twist(vx, vy, wz, dt))
        if controller.done:
            break
    return pose


def test_controller_visits_waypoints_within_limits():
    wps = [Waypoint(1.0, 0.0), Waypoint(1.0, 1.0), Waypoint(0.0, 1.0, 90.0)]
    params = TourParams(max_speed=0.3, max_accel=0.6)
    ctl = TourController(wps, params)
    pose = np.array([0.0, 0.0, 0.3])
    seen = []
    for _ in range(3000):
        vx, vy, wz = ctl.command(pose, 0.05)
        assert math.hypot(vx, vy) <= 0.3 + 1e-9 and abs(wz) <= params.max_turn + 1e-9
        pose = compose(pose, exp_twist(vx, vy, wz, 0.05))
        seen.append(ctl.index)
        if ctl.done:
            break
    assert ctl.done
    assert np.hypot(pose[0] - 0.0, pose[1] - 1.0) < params.final_tolerance + 0.02
    assert abs(pose[2] - math.radians(90)) < 0.05
    assert sorted(set(seen)) == [0, 1, 2, 3] and seen == sorted(seen)


def test_bad_tour_file_is_reported(tmp_path):
    p = tmp_path / "t.yaml"
    p.write_text("waypoints: [{x: 1}]\n")
    with pytest.raises(ValueError, match="t.yaml"):
        load_waypoints(p, frame_id="world", yaw_required=False)
    with pytest.raises(ValueError, match="max_speed"):
        TourParams(max_speed=0.0).validate()
