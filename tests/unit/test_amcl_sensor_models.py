"""AMCL laser models against brute-force loops: distance field, likelihood field, ray casting."""
import math

import numpy as np
import pytest

from omni_navigation.amcl.map_model import OccupancyMap
from omni_navigation.amcl.sensor_models import (
    BeamModel,
    LikelihoodFieldModel,
    LikelihoodFieldProbModel,
    Scan,
    prepare_scan,
    ray_cast,
)

ROOM = [
    "####################",
    "#..................#",
    "#..####.......?....#",
    "#.....#............#",
    "#.....#.....###....#",
    "#..........?###....#",
    "#...........###....#",
    "#..................#",
    "#.........#........#",
    "##########.#########",
]
RES = 0.1
OX, OY = -1.0, -0.5


def room_map():
    return OccupancyMap.from_ascii(ROOM, RES, OX, OY)


def brute_distance(occ_map, max_dist):
    occ = np.argwhere(occ_map.occupied)
    out = np.empty(occ_map.data.shape)
    for (i, j), _ in np.ndenumerate(occ_map.data):
        out[i, j] = min(max_dist, RES * np.min(np.hypot(occ[:, 0] - i, occ[:, 1] - j)))
    return out


def test_distance_field_matches_brute_force():
    m = room_map()
    model = LikelihoodFieldModel(m, max_dist=0.35)
    expected = brute_distance(m, 0.35)
    if not np.allclose(model.distance_field, expected, atol=1e-12):
        print("\n".join(ROOM))
        raise AssertionError(np.argwhere(~np.isclose(model.distance_field, expected)))


def _random_scan(rng, n_beams=24, range_max=1.5):
    angles = np.sort(rng.uniform(-np.pi, np.pi, n_beams))
    ranges = rng.uniform(0.05, range_max, n_beams)
    ranges[::5] = range_max  # no-return beams: skipped by the likelihood field
    return Scan(ranges, angles, 0.02, range_max, (0.07, -0.03, 0.2))


def brute_likelihood_field(m, dist, poses, scan, z_hit, z_rand, sigma, max_dist):
    out = []
    lx, ly, lth = scan.laser_pose
    for x, y, th in poses:
        p = 1.0
        for r, a in zip(scan.ranges, scan.angles, strict=True):
            if r >= scan.range_max:
                continue
            bx, by = lx + r * math.cos(lth + a), ly + r * math.sin(lth + a)
            wx = x + math.cos(th) * bx - math.sin(th) * by
            wy = y + math.sin(th) * bx + math.cos(th) * by
            j, i = math.floor((wx - m.origin_x) / RES), math.floor((wy - m.origin_y) / RES)
            inside = 0 <= i < m.height and 0 <= j < m.width
            d = dist[i, j] if inside else max_dist
            pz = z_hit * math.exp(-d * d / (2 * sigma * sigma)) + z_rand / scan.range_max
            p += pz ** 3
        out.append(p)
    return np.array(out)


def _poses(rng, n):
    # includes particles off the map, so that end points fall outside it
    return np.c_[rng.uniform(-1.5, 1.5, n), rng.uniform(-0.8, 0.8, n), rng.uniform(-4, 4, n)]


def test_likelihood_field_matches_brute_force():
    rng = np.random.default_rng(10)
    m = room_map()
    model = LikelihoodFieldModel(m, z_hit=0.6, z_rand=0.4, sigma_hit=0.15, max_dist=0.5)
    poses, scan = _poses(rng, 60), _random_scan(rng)
    expected = brute_likelihood_field(m, brute_distance(m, 0.5), poses, scan, 0.6, 0.4, 0.15,
                                      0.5)
    np.testing.assert_allclose(np.exp(model.log_likelihood(poses, scan)), expected, rtol=1e-5)


def test_likelihood_field_prob_is_product_of_beams():
    rng = np.random.default_rng(11)
    m = room_map()
    kw = dict(z_hit=0.7, z_rand=0.3, sigma_hit=0.2, max_dist=0.6)
    plain = LikelihoodFieldModel(m, **kw)
    prob = LikelihoodFieldProbModel(m, **kw)
    poses = _poses(rng, 5)
    scan = _random_scan(rng)
    hit = scan.ranges < scan.range_max
    total = np.zeros(len(poses))
    for r, a in zip(scan.ranges[hit], scan.angles[hit], strict=True):
        one = Scan(np.array([r]), np.array([a]), scan.range_min, scan.range_max, scan.laser_pose)
        p1 = np.exp(plain.log_likelihood(poses, one)) - 1.0  # = pz^3 of this beam
        total += np.log(np.cbrt(p1))
    np.testing.assert_allclose(prob.log_likelihood(poses, scan), total, rtol=1e-5)


def test_beam_skipping_drops_beams_most_particles_disagree_with():
    m = room_map()
    prob = LikelihoodFieldProbModel(m, z_hit=0.7, z_rand=0.3, max_dist=1.0, do_beamskip=True,
                                    beam_skip_distance=0.15, beam_skip_threshold=0.5,
                                    beam_skip_error_threshold=0.9)
    # robot at (0.05, 0.05) facing +x: beam 0 hits the wall east (x = 0.9), beam 1 ends in the
    # open; with every particle there, beam 1 is skipped and the result is beam 0's log pz.
    poses = np.tile([0.05, 0.05, 0.0], (4, 1))
    scan = Scan(np.array([0.85, 0.1]), np.array([0.0, np.pi / 2]), 0.0, 3.0)
    only0 = Scan(np.array([0.85]), np.array([0.0]), 0.0, 3.0)
    np.testing.assert_allclose(prob.log_likelihood(poses, scan),
                               LikelihoodFieldProbModel(m, z_hit=0.7, z_rand=0.3, max_dist=1.0)
                               .log_likelihood(poses, only0))


def ros_bresenham_range(blocked, x0, y0, x1, y1, max_range):
    """ROS amcl's map_calc_range walk, written out as a loop (blocked: padded grid)."""
    sx0, sy0 = x0, y0
    steep = abs(y1 - y0) > abs(x1 - x0)
    if steep:
        x0, y0, x1, y1 = y0, x0, y1, x1
    dx, dy = abs(x1 - x0), abs(y1 - y0)
    err = 0
    x, y = x0, y0
    xs = 1 if x0 < x1 else -1
    ys = 1 if y0 < y1 else -1
    h, w = blocked.shape

    def hit(cx, cy):
        if steep:
            cx, cy = cy, cx
        return not (0 <= cx < w and 0 <= cy < h) or blocked[cy, cx], cx, cy

    while True:
        b, cx, cy = hit(x, y)
        if b:
            return math.hypot(cx - sx0, cy - sy0) * RES
        if x == x1:
            return max_range
        x += xs
        err += dy
        if 2 * err >= dx:
            y += ys
            err -= dx


def test_ray_cast_matches_ros_bresenham_loop():
    rng = np.random.default_rng(12)
    m = room_map()
    blocked = np.pad(~m.free, 1, constant_values=True)
    n = 400
    gx, gy = rng.uniform(0, m.width + 2, n), rng.uniform(0, m.height + 2, n)
    theta = rng.uniform(-np.pi, np.pi, n)
    theta[:8] = np.arange(8) * np.pi / 4  # axis-aligned and diagonal rays
    got = ray_cast(blocked, RES, gx, gy, theta, 1.2)
    for k in range(n):
        x0, y0 = math.floor(gx[k]), math.floor(gy[k])
        x1 = math.floor(gx[k] + 1.2 / RES * math.cos(theta[k]))
        y1 = math.floor(gy[k] + 1.2 / RES * math.sin(theta[k]))
        want = ros_bresenham_range(blocked, x0, y0, x1, y1, 1.2)
        assert got[k] == pytest.approx(want, abs=1e-12), (k, gx[k], gy[k], theta[k])


def test_ray_cast_jumps_through_open_space_exactly():
    """A large open map, where rays skip many cells at once, against the step-by-step walk."""
    rng = np.random.default_rng(14)
    blocked = np.zeros((92, 122), dtype=bool)
    blocked[[0, -1], :] = blocked[:, [0, -1]] = True
    blocked[30, 20:90] = blocked[40:85, 70] = blocked[60:62, 10:40] = True
    blocked[rng.integers(1, 91, 40), rng.integers(1, 121, 40)] = True  # isolated cells
    n = 1500
    gx, gy = rng.uniform(1, 121, n), rng.uniform(1, 91, n)
    theta = rng.uniform(-np.pi, np.pi, n)
    got = ray_cast(blocked, RES, gx, gy, theta, 8.0)
    for k in range(n):
        x0, y0 = math.floor(gx[k]), math.floor(gy[k])
        x1 = math.floor(gx[k] + 8.0 / RES * math.cos(theta[k]))
        y1 = math.floor(gy[k] + 8.0 / RES * math.sin(theta[k]))
        assert got[k] == pytest.approx(ros_bresenham_range(blocked, x0, y0, x1, y1, 8.0),
                                       abs=1e-12), k


def test_beam_model_matches_loop():
    rng = np.random.default_rng(13)
    m = room_map()
    model = BeamModel(m, z_hit=0.5, z_short=0.2, z_max=0.1, z_rand=0.2, sigma_hit=0.1,
                      lambda_short=1.5)
    poses = np.c_[rng.uniform(-0.8, 0.8, 20), rng.uniform(-0.3, 0.3, 20), rng.uniform(-3, 3, 20)]
    scan = _random_scan(rng, n_beams=10, range_max=1.0)
    expected_r = model.expected_ranges(poses, scan)
    blocked = np.pad(~m.free, 1, constant_values=True)
    lx, ly, lth = scan.laser_pose
    for i, (x, y, th) in enumerate(poses):
        sx = x + math.cos(th) * lx - math.sin(th) * ly
        sy = y + math.sin(th) * lx + math.cos(th) * ly
        p = 1.0
        for b, (obs, a) in enumerate(zip(scan.ranges, scan.angles, strict=True)):
            gx, gy = (sx - OX) / RES + 1, (sy - OY) / RES + 1
            ang = th + lth + a
            want = ros_bresenham_range(blocked, math.floor(gx), math.floor(gy),
                                       math.floor(gx + 1.0 / RES * math.cos(ang)),
                                       math.floor(gy + 1.0 / RES * math.sin(ang)), 1.0)
            assert expected_r[i, b] == pytest.approx(want, abs=1e-9)
            z = obs - want
            pz = 0.5 * math.exp(-z * z / (2 * 0.01))
            if z < 0:
                pz += 0.2 * 1.5 * math.exp(-1.5 * obs)
            pz += 0.1 if obs >= 1.0 else 0.2 / 1.0
            p += pz ** 3
        assert model.log_likelihood(poses[i:i + 1], scan)[0] == pytest.approx(math.log(p))


def test_prepare_scan_selects_and_cleans_beams():
    n = 360
    ranges = np.full(n, 2.0)
    ranges[0], ranges[2], ranges[4], ranges[6] = np.inf, np.nan, 0.05, 9.0
    scan = Scan(ranges, np.linspace(-np.pi, np.pi, n, endpoint=False), 0.12, 5.0)
    out = prepare_scan(scan, 180)
    # ROS step (360 - 1) // (180 - 1) = 2: beams 0, 2, ..., 358; the NaN one (2) dropped
    assert len(out.ranges) == 179
    np.testing.assert_allclose(out.angles[:3], scan.angles[[0, 4, 6]])
    np.testing.assert_allclose(out.ranges[:4], [5.0, 5.0, 5.0, 2.0])
