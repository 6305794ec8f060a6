"""The cores' side of the fault scenarios (tests/integration/faults.test runs them end to end):
time going back (a simulator reset) in AMCL and move_base, a silent sensor in the costmap."""
import numpy as np
import pytest
from test_amcl_localizer import fine_map, omni_params, path, simulate_scan
from test_navigation_move_base import FakeController, FakePlanner

from omni_common.se2 import relative
from omni_navigation.amcl.localizer import Localizer
from omni_navigation.costmap.obstacle_layer import ObservationSource, stale_sources
from omni_navigation.move_base import MoveBaseCore, MoveBaseParams, Outcome


def test_amcl_keeps_map_to_odom_when_the_odometry_restarts():
    """A reset puts the robot back at its start and the odometry back at its origin: carried by
    the odometry's jump, the filter lands where map -> odom says (the start), and tracks on."""
    rng = np.random.default_rng(40)
    start = np.array([1.0, 0.45, 0.0])
    truth = path(start, [(0.06, 0.0, 0.0)] * 25 + [(0.0, 0.04, 0.02)] * 10)
    loc = Localizer(omni_params(initial_pose_x=1.0, initial_pose_y=0.45), fine_map(),
                    np.random.default_rng(41))
    est = None
    for pose in truth:                       # odometry exact: odom frame = the start pose
        est = loc.process_scan(relative(start, pose), simulate_scan(pose, rng)) or est
    assert np.hypot(*(est.pose[:2] - truth[-1][:2])) < 0.1   # localised before the reset
    map_to_odom = est.map_to_odom.copy()
    before = np.median(np.hypot(*(loc.pf.poses[:, :2] - truth[-1][:2]).T))
    loc.odometry_restarted(np.zeros(3))      # robot back at the start, odometry at 0
    after = np.median(np.hypot(*(loc.pf.poses[:, :2] - start[:2]).T))
    # the cloud moved 1.5 m back to the start, its spread about the same (headings rotate it)
    assert after < 1.5 * before + 0.05, (before, after)
    est = loc.process_scan(np.zeros(3), simulate_scan(start, rng))
    assert est is not None                   # the next scan updates, with no motion applied
    np.testing.assert_allclose(est.map_to_odom, map_to_odom, atol=0.05)
    assert np.hypot(*(est.pose[:2] - start[:2])) < 0.05
    for pose in truth[1:12]:
        est = loc.process_scan(relative(start, pose), simulate_scan(pose, rng)) or est
    assert np.hypot(*(est.pose[:2] - truth[11][:2])) < 0.1


def test_amcl_restart_before_any_update_changes_nothing():
    loc = Localizer(omni_params(), fine_map(), np.random.default_rng(42))
    before = loc.pf.poses.copy()
    loc.odometry_restarted(np.array([3.0, 1.0, 0.5]))
    np.testing.assert_array_equal(loc.pf.poses, before)


def test_move_base_plans_again_when_time_goes_back():
    planner = FakePlanner()
    core = MoveBaseCore(MoveBaseParams(controller_patience=2.0, planner_frequency=0.0),
                        planner, FakeController(), [])
    core.set_goal((1.0, 2.0, 0.0), 100.0, (0, 0, 0))
    for k in range(20):
        res = core.step(100.0 + 0.1 * k, (0.0, 0.0, 0.0))
        assert res.outcome is Outcome.ACTIVE and not res.notice
    assert len(planner.calls) == 1
    res = core.step(0.5, (0.3, 0.0, 0.0))                     # sim time back to 0.5 s
    assert res.outcome is Outcome.ACTIVE and "time went back by 101.4 s" in res.notice
    assert res.twist == (0.0, 0.0, 0.0)
    res = core.step(0.6, (0.3, 0.0, 0.0))
    assert len(planner.calls) == 2 and res.outcome is Outcome.ACTIVE and not res.notice
    # the patience timers restarted from the new time: no abort 2 s after the jump ...
    for k in range(15):
        assert core.step(0.7 + 0.1 * k, (0.3, 0.0, 0.0)).outcome is Outcome.ACTIVE


def source(name, rate):
    return ObservationSource(name=name, data_type="LaserScan", expected_update_rate=rate)


@pytest.mark.parametrize("seen, now, stale", [
    ({"scan": 10.0, "rear": 10.0}, 10.9, []),
    ({"scan": 10.0, "rear": 10.0}, 11.1, ["scan"]),        # rear has no expected rate
    ({"rear": 10.0}, 10.0, ["scan"]),                      # never heard from
    ({"scan": 50.0}, 0.2, []),                             # time went back: current
])
def test_stale_sources(seen, now, stale):
    assert stale_sources([source("scan", 1.0), source("rear", 0.0)], seen, now) == stale
