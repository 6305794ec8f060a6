"""omni_common.waypoints beyond the mission's files (test_navigation_waypoint_files.py): the
heading in radians, tour files without headings in the world frame, and every waypoint file of
the repository against a plain YAML reading of it."""
from __future__ import annotations

import math
from pathlib import Path

import pytest
import yaml

from omni_common.waypoints import Waypoint, WaypointFileError, load_waypoints

REPO = Path(__file__).resolve().parents[2]
FILES = sorted([*REPO.glob('worlds/*.yaml'), *REPO.glob('tests/**/*.yaml')])
WAYPOINT_FILES = [p for p in FILES if 'waypoints' in (yaml.safe_load(p.read_text()) or {})]


def test_the_repository_has_patrol_and_tour_files():
    names = {p.name for p in WAYPOINT_FILES}
    assert {'maze.waypoints.yaml', 'report.waypoints.yaml', 'maze.tour.yaml',
            'corridor.tour.yaml', 'fake.waypoints.yaml'} <= names


@pytest.mark.parametrize('path', WAYPOINT_FILES, ids=lambda p: p.name)
def test_every_file_reads_as_its_yaml_says(path):
    doc = yaml.safe_load(path.read_text())
    frame = doc.get('frame_id', 'map')
    wps = load_waypoints(path, frame_id=frame, yaw_required=frame == 'map')
    assert [(w.x, w.y, w.yaw_deg, w.name) for w in wps] == [
        (e['x'], e['y'], e.get('yaw_deg'), e.get('name', '')) for e in doc['waypoints']]
    for w, e in zip(wps, doc['waypoints'], strict=True):
        if 'yaw_deg' in e:
            assert w.yaw == pytest.approx(e['yaw_deg'] * math.pi / 180.0, abs=1e-15)
        else:
            assert w.yaw is None


def test_yaw_is_the_heading_in_radians_and_none_without_one():
    assert Waypoint(1.0, 2.0, 90.0).yaw == math.pi / 2
    assert Waypoint(1.0, 2.0, -180.0).yaw == -math.pi
    assert Waypoint(1.0, 2.0).yaw is None


def test_describe_names_the_heading_or_its_absence():
    assert Waypoint(1.0, 2.5, 150.0, 'door').describe(3) == \
        "waypoint 3 'door' (1.00, 2.50, 150 deg)"
    assert Waypoint(1.0, 2.5).describe(0) == 'waypoint 0 (1.00, 2.50, any heading)'


def test_a_tour_file_may_leave_the_heading_out_but_not_give_a_bad_one(tmp_path):
    path = tmp_path / 't.yaml'
    path.write_text('frame_id: world\nwaypoints: [{x: 1, y: 2}, {x: 3, y: 4, yaw_deg: 45}]\n')
    wps = load_waypoints(path, frame_id='world', yaw_required=False)
    assert wps == [Waypoint(1.0, 2.0), Waypoint(3.0, 4.0, 45.0)]
    with pytest.raises(WaypointFileError, match=r"t.yaml: waypoints\[0\]: 'yaw_deg' must be"):
        load_waypoints(path, frame_id='world')
    path.write_text('frame_id: world\nwaypoints: [{x: 1, y: 2, yaw_deg: .inf}]\n')
    with pytest.raises(WaypointFileError, match=r"waypoints\[0\]: 'yaw_deg' must be a finite"):
        load_waypoints(path, frame_id='world', yaw_required=False)


def test_the_frame_is_the_readers_unless_the_file_names_another(tmp_path):
    path = tmp_path / 't.yaml'
    path.write_text('waypoints: [{x: 1, y: 2}]\n')
    assert load_waypoints(path, frame_id='world', yaw_required=False) == [Waypoint(1.0, 2.0)]
    path.write_text('frame_id: map\nwaypoints: [{x: 1, y: 2}]\n')
    with pytest.raises(WaypointFileError,
                       match=r"frame_id must be 'world' \(goals are sent in the world frame\), "
                             r"got 'map'"):
        load_waypoints(path, frame_id='world', yaw_required=False)
