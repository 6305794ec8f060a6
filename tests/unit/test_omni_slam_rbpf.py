"""The particle filter: weights, gating, and mapping a room from drifting odometry."""

import numpy as np
import pytest
from omni_slam_room import ray_cast, wall_distance

from omni_common.se2 import compose, relative
from omni_slam.filter.rbpf import (
    GridSlamProcessor,
    _proposal_offsets,
    normalized_weights,
)
from omni_slam.filter.scanmatcher import usable_beams
from omni_slam.params import GMappingParams

ANGLES = np.radians(np.arange(-180, 180, 1.0))


def test_normalized_weights_use_the_gain():
    log_w = np.array([-10.0, -13.0, -16.0])
    w = normalized_weights(log_w, ogain=1.0)
    expected = np.exp(np.array([0.0, -1.0, -2.0]))
    np.testing.assert_allclose(w, expected / expected.sum())
    assert w.sum() == pytest.approx(1.0)


def test_proposal_offsets_grid():
    off = _proposal_offsets(GMappingParams().filter)
    assert off.shape == (27, 3)
    np.testing.assert_allclose(np.unique(off[:, 0]), [-0.01, 0.0, 0.01])
    np.testing.assert_allclose(np.unique(off[:, 2]), [-0.005, 0.0, 0.005])
    none = _proposal_offsets(GMappingParams.flat(llsamplerange=0.0, lasamplerange=0.0).filter)
    np.testing.assert_array_equal(none, np.zeros((1, 3)))


def room_params(**kw) -> GMappingParams:
    base = GMappingParams.flat(particles=10, xmin=-5, ymin=-5, xmax=7, ymax=5, linearUpdate=0.2,
                               angularUpdate=0.2, maxRange=8.0, maxUrange=6.0, seed=3)
    return base.replace(**kw)


def loop_path(n=120):
    """A loop inside the room: positions on an ellipse, heading along it."""
    t = np.linspace(0, 2 * np.pi, n)
    x, y = 1.0 + 2.0 * np.cos(t) - 2.0, 0.5 + 1.2 * np.sin(t)
    return np.stack([x + 2.0, y, t + np.pi / 2], axis=1)


def drifting_odometry(truth, rng):
    """Odometry integrating increments with a 3 % scale error and heading drift."""
    odom = [truth[0].copy()]
    for a, b in zip(truth[:-1], truth[1:], strict=True):
        d = relative(a, b)
        d = d * [1.03, 1.0, 1.0] + [0.0, 0.0, 0.01] + rng.normal(0, [0.005, 0.005, 0.003])
        odom.append(compose(odom[-1], d))
    return np.array(odom)


def run_room(params, seed=0):
    rng = np.random.default_rng(seed)
    truth = loop_path()
    odom = drifting_odometry(truth, rng)
    gsp = GridSlamProcessor(params.filter, ANGLES, np.random.default_rng(params.filter.seed))
    for k, (t, o) in enumerate(zip(truth, odom, strict=True)):
        gsp.process(o, ray_cast(t, ANGLES, 0.01, rng), float(k))
    return gsp, truth, odom


def test_filter_maps_the_room_and_beats_odometry():
    gsp, truth, odom = run_room(room_params())
    idx, traj = gsp.best_trajectory()
    assert gsp.count == len(traj) and gsp.count > 20
    # the map frame is the first odometry pose = the first true pose
    final_err = np.hypot(*(gsp.poses[gsp.best_index(), :2] - truth[-1, :2]))
    odom_err = np.hypot(*(odom[-1, :2] - truth[-1, :2]))
    assert odom_err > 0.2
    assert final_err < 0.05, (final_err, odom_err)
    grid = gsp.best_map()
    iy, ix = np.nonzero(grid.to_ternary() == 100)
    d = wall_distance(grid.xmin + (ix + 0.5) * grid.delta, grid.ymin + (iy + 0.5) * grid.delta)
    assert np.mean(d) < 0.05 and np.percentile(d, 95) < 0.1


def test_filter_is_repeatable_with_a_seed():
    a, _, _ = run_room(room_params(particles=4))
    b, _, _ = run_room(room_params(particles=4))
    np.testing.assert_array_equal(a.poses, b.poses)
    np.testing.assert_array_equal(a.best_trajectory()[1], b.best_trajectory()[1])


def test_update_gating_counts_like_a_brute_force_loop():
    params = room_params(particles=2, linearUpdate=0.3, angularUpdate=0.25, temporalUpdate=4.0)
    gsp = GridSlamProcessor(params.filter, ANGLES, np.random.default_rng(0))
    rng = np.random.default_rng(1)
    steps = rng.normal([0.05, 0.0, 0.03], [0.05, 0.01, 0.05], size=(80, 3))
    odom = [np.array([0.0, 0.0, 0.0])]
    for s in steps:
        odom.append(compose(odom[-1], s))
    expected, lin, ang, last_t = 0, 0.0, 0.0, -np.inf
    prev = odom[0]
    for k, o in enumerate(odom):
        move = o - prev
        lin += np.hypot(move[0], move[1])
        ang += abs((move[2] + np.pi) % (2 * np.pi) - np.pi)
        prev = o
        t = 0.5 * k
        if expected == 0 or lin >= 0.3 or ang >= 0.25 or t - last_t > 4.0:
            expected, lin, ang, last_t = expected + 1, 0.0, 0.0, t
        updated = gsp.process(o, ray_cast(np.array([0.5, 0.2, 0.0]), ANGLES), t)
        assert gsp.count == expected, k
        assert updated == (gsp.count == expected and last_t == t)


def test_weights_normalised_and_entropy_bounds():
    gsp, _, _ = run_room(room_params(particles=6))
    w = normalized_weights(gsp.log_w, gsp.params.ogain)
    assert w.sum() == pytest.approx(1.0)
    assert 0.0 <= gsp.entropy() <= np.log(6) + 1e-9
    assert 1.0 <= gsp.neff <= 6.0 + 1e-9


@pytest.mark.parametrize("frontend", [False, True])
def test_replay_places_readings_between_updates_by_odometry(frontend):
    from omni_slam.io.carmen import LaserReading
    from omni_slam.replay import replay
    rng = np.random.default_rng(0)
    truth = loop_path(60)
    wheel = drifting_odometry(truth, rng)
    readings = [LaserReading(float(k), ANGLES, ray_cast(t, ANGLES, 0.01, rng), o)
                for k, (t, o) in enumerate(zip(truth, wheel, strict=True))]
    res = replay(readings, room_params(particles=3, linearUpdate=0.8, angularUpdate=3.0,
                                       frontend=frontend))
    odom = res.odometry  # the log's odometry, or the scan-matched one
    if frontend:
        assert np.abs(odom - wheel).max() > 1e-3
    else:
        np.testing.assert_array_equal(odom, wheel)
    idx, traj = res.slam.best_trajectory()  # the best particle's, smoothed
    assert len(res.poses) == 60 and 2 < len(traj) < 30
    updated = [0]
    for k in range(1, 60):  # the gate of the filter, replayed: which readings were updates
        if len(updated) < len(traj) and np.allclose(res.poses[k], traj[len(updated)]):
            updated.append(k)
    assert len(updated) == len(traj)
    for j, k in enumerate(updated):
        end = updated[j + 1] if j + 1 < len(updated) else 60
        for i in range(k, end):
            np.testing.assert_allclose(res.poses[i], compose(traj[j], relative(odom[k], odom[i])),
                                       atol=1e-9)


def test_pipeline_map_to_odom_is_against_the_raw_odometry():
    """map -> odom composed with the raw odometry pose puts the laser where the filter does,
    though the filter works on the front end's corrected odometry."""
    from omni_slam.pipeline import SlamPipeline
    rng = np.random.default_rng(2)
    truth = loop_path(40)
    wheel = drifting_odometry(truth, rng)
    params = room_params(particles=3, linearUpdate=0.3, angularUpdate=0.3)
    slam = SlamPipeline(params.resolve_ranges(8.0), ANGLES, np.random.default_rng(0))
    for k, (t, o) in enumerate(zip(truth, wheel, strict=True)):
        if slam.process(o, ray_cast(t, ANGLES, 0.01, rng), float(k)).updated:
            best, last = slam.filter.poses[slam.filter.best_index()], k
            np.testing.assert_allclose(compose(slam.map_to_odom, o), best, atol=1e-9)
    # the filter tracked the truth although the wheels drifted (map frame = first odometry pose)
    assert np.hypot(*(best[:2] - truth[last, :2])) < 0.05
    assert np.hypot(*(wheel[last, :2] - truth[last, :2])) > 0.2


def test_scan_match_holds_the_predicted_pose_along_a_weak_direction():
    # frontend_hold_degenerate: along the weak direction (given in the odom frame) the matched
    # pose is taken back to the predicted one, across it the match stays; each particle's
    # frame is turned from the odom frame by its heading minus the odometry's
    rng = np.random.default_rng(0)
    params = room_params(particles=3).filter
    gsp = GridSlamProcessor(params, ANGLES, np.random.default_rng(0))
    odom = np.array([2.0, 0.5, 0.3])
    gsp.process(odom, ray_cast(odom, ANGLES, 0.01, rng), 0.0)
    gsp.poses = np.array([[2.0, 0.5, 0.3], [2.0, 0.5, 0.3 + np.pi / 2], [2.1, 0.4, 0.3]])
    moved = gsp.poses + [[0.1, 0.05, 0.01], [0.1, 0.05, 0.01], [-0.02, 0.03, 0.0]]
    held, like = gsp.hold_along(moved, _beams(params), odom, np.array([1.0, 0.0]))
    np.testing.assert_allclose(held[0], gsp.poses[0] + [0.0, 0.05, 0.01], atol=2e-3)
    # the second particle's frame is turned by 90 degrees: its weak direction is y
    np.testing.assert_allclose(held[1], gsp.poses[1] + [0.1, 0.0, 0.01], atol=2e-3)
    np.testing.assert_allclose(held[2], gsp.poses[2] + [0.0, 0.03, 0.0], atol=2e-3)
    assert like.shape == (3,) and np.all(np.isfinite(like))


def _beams(params):
    ranges = ray_cast(np.array([2.0, 0.5, 0.3]), ANGLES)
    return usable_beams(ANGLES, ranges, params.maxRange, params.maxUrange, params.lskip)
