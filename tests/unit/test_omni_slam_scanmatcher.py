"""Scan matcher: score/likelihood against a brute-force loop, optimiser recovers a known offset."""
import numpy as np
import pytest
from omni_slam_room import ray_cast

from omni_slam.filter.scanmatcher import ScanMatcher, usable_beams
from omni_slam.filter.tiles import TileMaps

ANGLES = np.radians(np.arange(-180, 180, 1.0))


def brute_force_score(counts, sums_x, sums_y, geometry, pose, beams, sigma, lsigma, kernel):
    """GMapping's likelihoodAndScore written as plain loops over dense arrays."""
    xmin, ymin, delta, nx, ny = geometry
    x, y, th = pose
    score = like = 0.0
    for cb, sb, r in zip(beams.cos, beams.sin, beams.ranges, strict=True):
        dx, dy = np.cos(th) * cb - np.sin(th) * sb, np.sin(th) * cb + np.cos(th) * sb
        hx, hy = x + r * dx, y + r * dy
        ix, iy = int(np.floor((hx - xmin) / delta)), int(np.floor((hy - ymin) / delta))
        fx = int(np.floor((hx - np.sqrt(2) * delta * dx - xmin) / delta)) - ix
        fy = int(np.floor((hy - np.sqrt(2) * delta * dy - ymin) / delta)) - iy
        best = None
        for ky in range(-kernel, kernel + 1):
            for kx in range(-kernel, kernel + 1):
                cx, cy = ix + kx, iy + ky
                def n(a, b):
                    return counts[b, a] if 0 <= a < nx and 0 <= b < ny else 0.0
                if n(cx, cy) <= 0 or n(cx + fx, cy + fy) > 0:
                    continue
                mx = xmin + (cx + 0.5) * delta + sums_x[cy, cx] / counts[cy, cx]
                my = ymin + (cy + 0.5) * delta + sums_y[cy, cx] / counts[cy, cx]
                d2 = (hx - mx) ** 2 + (hy - my) ** 2
                best = d2 if best is None else min(best, d2)
        if best is None:
            like += -0.5 / lsigma
        else:
            score += np.exp(-best / sigma)
            like += -best / lsigma
    return score, like


def dense(maps: TileMaps, p: int, field: int) -> np.ndarray:
    out = np.zeros((maps.ny, maps.nx))
    t = maps.tables[p]
    for ty, tx in zip(*np.nonzero(t >= 0), strict=True):
        block = maps.pool[t[ty, tx], :, :, field]
        ys, xs = slice(ty * 16, ty * 16 + 16), slice(tx * 16, tx * 16 + 16)
        out[ys, xs] = block[:out[ys, xs].shape[0], :out[ys, xs].shape[1]]
    return out


def room_map(pose=(0.0, 0.0, 0.0)):
    maps = TileMaps(1, -3.0, -3.0, 5.0, 3.0, 0.05)
    r = ray_cast(pose, ANGLES)
    b = usable_beams(ANGLES, r, 10.0, 8.0)
    maps.register(np.array([pose]), b.cos, b.sin, b.ranges)
    return maps


@pytest.mark.parametrize("kernel", [0, 1, 2])
def test_score_matches_brute_force(kernel):
    maps = room_map()
    rng = np.random.default_rng(0)
    m = ScanMatcher(sigma=0.05, lsigma=0.075, kernelSize=kernel)
    counts, sx, sy = (dense(maps, 0, f) for f in range(3))
    for _ in range(5):
        pose = np.array([0.2, -0.1, 0.05]) + rng.normal(0, [0.05, 0.05, 0.03])
        beams = usable_beams(ANGLES, ray_cast(pose, ANGLES), 10.0, 8.0, skip=1)
        s, ll = m.score(maps, 0, pose[None], beams)
        s_ref, l_ref = brute_force_score(counts, sx, sy, maps.geometry, pose, beams, 0.05,
                                         0.075, kernel)
        assert s[0] == pytest.approx(s_ref, rel=1e-9)
        assert ll[0] == pytest.approx(l_ref, rel=1e-9)


def test_score_is_highest_at_the_true_pose():
    maps = room_map()
    beams = usable_beams(ANGLES, ray_cast((0, 0, 0), ANGLES), 10.0, 8.0)
    m = ScanMatcher()
    offsets = np.array([[0, 0, 0], [0.05, 0, 0], [0, -0.05, 0], [0, 0, 0.05], [0.1, 0.1, -0.05]])
    s, ll = m.score(maps, 0, offsets, beams)
    assert np.argmax(s) == 0 and np.argmax(ll) == 0
    # nearly every beam matches a cell mean within a cell; corners fail the free-cell test
    assert 0.95 * len(beams.ranges) < s[0] <= len(beams.ranges)


@pytest.mark.parametrize("offset", [(0.08, -0.06, 0.04), (-0.1, 0.05, -0.06), (0.0, 0.12, 0.0)])
def test_optimizer_recovers_known_offset(offset):
    truth = np.array([0.5, 0.3, 0.2])
    maps = room_map()
    beams = usable_beams(ANGLES, ray_cast(truth, ANGLES), 10.0, 8.0)
    m = ScanMatcher(sigma=0.05, kernelSize=1, lstep=0.05, astep=0.05, iterations=5)
    start = truth + np.array(offset)
    pose, score, like = m.match(maps, start[None], beams)
    # seen from another viewpoint, endpoints sit up to half a cell along the wall from the
    # cell means: the optimum is within about a quarter cell and a degree of the truth
    np.testing.assert_allclose(pose[0, :2], truth[:2], atol=0.015)
    assert abs(pose[0, 2] - truth[2]) < 0.015
    s0, _ = m.score(maps, 0, start[None], beams)
    assert score[0] > s0[0]


def test_minimum_score_keeps_the_odometry_pose():
    maps = room_map()
    beams = usable_beams(ANGLES, ray_cast((0.5, 0.3, 0.2), ANGLES), 10.0, 8.0)
    start = np.array([[0.55, 0.3, 0.2]])
    m = ScanMatcher(minimumScore=1e9)
    pose, score, like = m.match(maps, start, beams)
    np.testing.assert_array_equal(pose, start)
    s, ll = m.score(maps, 0, start, beams)
    assert score[0] == pytest.approx(s[0]) and like[0] == pytest.approx(ll[0])


def test_usable_beams_filters_and_skips():
    angles = np.arange(8) * 0.1
    r = np.array([1.0, np.nan, np.inf, 0.0, 6.0, 4.9, 5.5, 2.0])
    b = usable_beams(angles, r, max_range=5.9, max_urange=5.0)
    np.testing.assert_allclose(b.ranges, [1.0, 4.9, 2.0])
    np.testing.assert_allclose(b.cos, np.cos([0.0, 0.5, 0.7]))
    b1 = usable_beams(angles, np.ones(8), 5.9, 5.0, skip=1)
    np.testing.assert_allclose(b1.cos, np.cos([0.1, 0.3, 0.5, 0.7]))


def test_odometry_reliability_holds_the_start_pose():
    truth = np.array([0.5, 0.3, 0.2])
    maps = room_map()
    beams = usable_beams(ANGLES, ray_cast(truth, ANGLES), 10.0, 8.0)
    start = truth + np.array([0.06, -0.04, 0.03])
    stiff = ScanMatcher(linearOdometryReliability=1e6, angularOdometryReliability=1e6)
    pose, _, _ = stiff.match(maps, start[None], beams)
    np.testing.assert_allclose(pose[0], start, atol=1e-3)  # any move costs more than it gains
    soft = ScanMatcher(linearOdometryReliability=1.0, angularOdometryReliability=1.0)
    pose, _, _ = soft.match(maps, start[None], beams)
    np.testing.assert_allclose(pose[0, :2], truth[:2], atol=0.015)
