"""AMCL without ROS: convergence, tracking and global localization on a synthetic ASCII map.

The scans are simulated independently of the filter's ray caster: exact ray / square
intersections with the '#' squares of the drawing (0.2 m each), plus Gaussian noise.
"""
import numpy as np
import pytest
from scipy.ndimage import binary_erosion

from omni_common.se2 import compose, relative, wrap_angle
from omni_navigation.amcl.localizer import Localizer
from omni_navigation.amcl.map_model import OccupancyMap
from omni_navigation.amcl.params import AmclParams
from omni_navigation.amcl.sensor_models import Scan

CHAR = 0.2  # [m] per character
FINE = 4  # map cells per character (0.05 m)
WORLD = [
    "##############################",
    "#............#...............#",
    "#............#...............#",
    "#....##......#.......####....#",
    "#....##..............####....#",
    "#....................####....#",
    "#............................#",
    "#######.........##...........#",
    "#...............##.......#####",
    "#........#...................#",
    "#........#.......#...........#",
    "#........#.......#...........#",
    "###.....##.......#....###....#",
    "#................#...........#",
    "#................#...........#",
    "##############################",
]
LASER = (-0.007, 0.0, 0.0)  # laser in the base frame, as on the omni robot
RANGE_MAX = 5.0


def fine_map():
    """The drawing at 0.05 m, as a SLAM map has it: wall faces occupied, wall insides unknown."""
    coarse = OccupancyMap.from_ascii(WORLD, CHAR)
    data = np.kron(coarse.data, np.ones((FINE, FINE), dtype=np.int8))
    wall = data == 100
    face = wall & ~binary_erosion(wall, np.ones((3, 3), dtype=bool), border_value=1)
    data[wall & ~face] = -1
    return OccupancyMap(data, CHAR / FINE)


def boxes():
    rows = WORLD[::-1]
    return np.array([(j * CHAR, i * CHAR) for i, r in enumerate(rows)
                     for j, c in enumerate(r) if c == "#"])


def simulate_scan(pose, rng, n=360, sigma=0.01):
    """360 beams over the full circle; exact slab intersection with every wall square."""
    lo = boxes()
    hi = lo + CHAR
    lx, ly, lth = LASER
    c, s = np.cos(pose[2]), np.sin(pose[2])
    ox, oy = pose[0] + c * lx - s * ly, pose[1] + s * lx + c * ly
    angles = -np.pi + np.arange(n) * 2 * np.pi / n
    d = np.stack([np.cos(pose[2] + lth + angles), np.sin(pose[2] + lth + angles)], axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        t1 = (lo[None, :, :] - np.array([ox, oy])) / d[:, None, :]
        t2 = (hi[None, :, :] - np.array([ox, oy])) / d[:, None, :]
    t_near = np.nanmax(np.minimum(t1, t2), axis=2)
    t_far = np.nanmin(np.maximum(t1, t2), axis=2)
    t_near = np.where((t_far >= t_near) & (t_far > 0), np.maximum(t_near, 0), np.inf)
    r = t_near.min(axis=1) + rng.normal(0, sigma, n)
    r[r > RANGE_MAX] = np.inf
    return Scan(r, angles, 0.12, RANGE_MAX, LASER)


def omni_params(**kw):
    base = dict(min_particles=500, max_particles=3000, kld_err=0.02, update_min_d=0.1,
                update_min_a=0.1, resample_interval=1, laser_max_beams=180,
                laser_z_hit=0.9, laser_z_rand=0.1, laser_sigma_hit=0.05,
                laser_likelihood_max_dist=1.0, odom_model_type="omni-corrected",
                odom_alpha1=0.05, odom_alpha2=0.05, odom_alpha3=0.05, odom_alpha4=0.05,
                odom_alpha5=0.05)
    base.update(kw)
    return AmclParams(**base).validate()


def path(start, steps):
    """Ground-truth poses of a holonomic robot: body-frame steps (dx, dy, dtheta)."""
    poses = [np.asarray(start, dtype=float)]
    for st in steps:
        poses.append(compose(poses[-1], st))
    return poses


def run(loc, truth, rng, odom_noise=0.01):
    """Feed scans along a path; odometry drifts (noisy increments). Returns estimate errors."""
    odom = np.zeros(3)
    errors = []
    for k, pose in enumerate(truth):
        if k:
            step = relative(truth[k - 1], pose)
            odom = compose(odom, step + rng.normal(0, odom_noise, 3) * np.abs(step))
        est = loc.process_scan(odom, simulate_scan(pose, rng))
        if est is not None:
            errors.append((k, np.hypot(*(est.pose[:2] - pose[:2])),
                           abs(wrap_angle(est.pose[2] - pose[2]))))
    return errors


def test_converges_from_initial_pose_and_tracks():
    rng = np.random.default_rng(30)
    truth = path((1.0, 0.45, 0.0), [(0.06, 0.0, 0.0)] * 30 + [(0.0, 0.05, 0.0)] * 20
                 + [(-0.05, 0.03, 0.05)] * 18)
    p = omni_params(initial_pose_x=1.25, initial_pose_y=0.3, initial_pose_a=-0.1)
    loc = Localizer(p, fine_map(), np.random.default_rng(31))
    errors = run(loc, truth, rng)
    assert len(errors) > 20
    late = [e for e in errors if e[0] >= 30]  # after 15 filter updates
    worst_d = max(e[1] for e in late)
    worst_a = max(e[2] for e in late)
    assert worst_d < 0.05, errors
    assert np.rad2deg(worst_a) < 2.0, errors
    assert len(loc.pf) < 3000  # KLD shrank the set once converged


def test_global_localization_finds_the_robot():
    rng = np.random.default_rng(32)
    truth = path((1.0, 0.45, 0.0), [(0.06, 0.0, 0.0)] * 30 + [(0.0, 0.05, 0.0)] * 20)
    p = omni_params(min_particles=2000, max_particles=20000, kld_err=0.05)
    loc = Localizer(p, fine_map(), np.random.default_rng(33))
    loc.global_localization()
    assert len(loc.pf) == 20000
    errors = run(loc, truth, rng)
    k, d, a = errors[-1]
    assert d < 0.05 and np.rad2deg(a) < 2.0, errors


def test_nomotion_update_and_thresholds():
    rng = np.random.default_rng(34)
    loc = Localizer(omni_params(), fine_map(), np.random.default_rng(35))
    scan = simulate_scan((1.0, 1.0, 0.0), rng)
    assert loc.process_scan(np.zeros(3), scan) is not None  # first scan always updates
    assert loc.process_scan(np.array([0.05, 0.05, 0.05]), scan) is None  # under thresholds
    loc.request_nomotion_update()
    assert loc.process_scan(np.array([0.05, 0.05, 0.05]), scan) is not None
    assert loc.process_scan(np.array([0.05, 0.16, 0.05]), scan) is not None  # |dy| > 0.1


@pytest.mark.parametrize("model", ["beam", "likelihood_field_prob"])
def test_other_laser_models_converge(model):
    rng = np.random.default_rng(36)
    truth = path((1.0, 0.45, 0.0), [(0.06, 0.0, 0.0)] * 20)
    p = omni_params(initial_pose_x=1.15, initial_pose_y=0.35, initial_pose_a=0.05,
                    laser_model_type=model, max_particles=1000, laser_max_beams=30,
                    laser_max_range=4.0, laser_z_hit=0.8, laser_z_short=0.05, laser_z_max=0.05,
                    laser_z_rand=0.1, laser_sigma_hit=0.1)
    loc = Localizer(p, fine_map(), np.random.default_rng(37))
    errors = run(loc, truth, rng)
    k, d, a = errors[-1]
    assert d < 0.08 and np.rad2deg(a) < 4.0, errors
