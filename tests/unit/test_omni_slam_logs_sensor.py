"""Hard logs: gzip, truncated last line, skipped message types, beam geometry, sensor profile,
and the suite's made odometry and relations."""
import gzip

import numpy as np
import pytest

from omni_common.se2 import compose, relative
from omni_eval.log_truth import (
    HARD,
    MILD,
    WheelNoise,
    corrupt_odometry,
    make_relations,
)
from omni_slam.io.carmen import LaserReading, LogFormatError, flaser_angles, read_carmen_log
from omni_slam.io.sensor import sensor_profile


def flaser(n, value, stamp, pose=(0.0, 0.0, 0.0)):
    ranges = " ".join(f"{value:.2f}" for _ in range(n))
    p = " ".join(str(v) for v in pose)
    return f"FLASER {n} {ranges} {p} {p} {stamp} host 0.0\n"


def test_gzip_log_with_unknown_types_and_a_truncated_last_line(tmp_path):
    body = ("PARAM robot_length 0.5\nNEFF 30\n" + flaser(4, 1.0, 1.0) + "NEFF 29\n"
            + flaser(4, 2.0, 2.0) + "RAWLASER1 0 1 2\n" + "FLASER 4 1.0 2.0 3")  # cut off
    path = tmp_path / "cut.log.gz"
    with gzip.open(path, "wt") as f:
        f.write(body)
    log = read_carmen_log(path)
    assert [r.stamp for r in log.lasers] == [1.0, 2.0]
    assert dict(log.skipped) == {"PARAM": 1, "NEFF": 2, "RAWLASER1": 1}
    assert "cut.log.gz:7: malformed FLASER" in log.truncated


def test_malformed_line_before_the_end_is_an_error(tmp_path):
    path = tmp_path / "bad.log"
    path.write_text(flaser(4, 1.0, 1.0) + "FLASER 4 1.0\n" + flaser(4, 1.0, 2.0))
    with pytest.raises(LogFormatError, match=r"bad\.log:2: malformed FLASER"):
        read_carmen_log(path)
    path.write_text(flaser(4, 1.0, 1.0) + "FLASER 4 1.0\n\n\n")  # blank lines after: cut off
    assert read_carmen_log(path).truncated


def test_not_a_gzip_file_is_an_error_naming_it(tmp_path):
    path = tmp_path / "plain.log.gz"
    path.write_text(flaser(4, 1.0, 1.0))
    with pytest.raises(LogFormatError, match="plain.log.gz"):
        read_carmen_log(path)


@pytest.mark.parametrize("n,step_deg", [(180, 1.0), (181, 1.0), (360, 0.5), (361, 0.5)])
def test_flaser_beams_span_180_degrees(n, step_deg):
    start, step = flaser_angles(n)
    assert start == pytest.approx(-np.pi / 2)
    assert np.degrees(step) == pytest.approx(step_deg)
    last = np.degrees(start + (n - 1) * step)
    assert last == pytest.approx(90.0 if n % 2 else 90.0 - step_deg)


def reading(ranges, angles=None, range_max=None):
    ranges = np.asarray(ranges, float)
    if angles is None:
        angles = np.linspace(-np.pi / 2, np.pi / 2, len(ranges))
    return LaserReading(0.0, angles, ranges, np.zeros(3), range_max)


def test_sensor_profile_no_return_code_and_dead_beam():
    rng = np.random.default_rng(0)
    readings = []
    for _ in range(40):
        r = rng.uniform(1.0, 20.0, 181)
        r[rng.random(181) < 0.1] = 81.91    # SICK's no-return code
        r[rng.random(181) < 0.05] = 81.87   # ... spread over a few centimetres
        r[180] = 50.0                        # a filler beam, the same in every scan
        readings.append(reading(r))
    prof = sensor_profile(readings, usable_cap=30.0)
    assert prof.max_range == pytest.approx(81.91) and prof.dead_beams == (180,)
    assert prof.beams == 181 and np.degrees(prof.fov) == pytest.approx(180.0)
    assert prof.usable_range == pytest.approx(30.0)
    clean = prof.clean(readings[0].ranges)
    raw = readings[0].ranges
    assert np.all(np.isposinf(clean[(raw > 81.0)]))
    assert np.isnan(clean[180])
    kept = (raw < 81.0) & (np.arange(181) != 180)
    np.testing.assert_array_equal(clean[kept], raw[kept])


def test_sensor_profile_uses_the_declared_range_and_caps_the_usable_one():
    readings = [reading(np.r_[np.linspace(0.5, 7.9, 98), 8.0, 8.1], range_max=8.0)
                for _ in range(3)]
    prof = sensor_profile(readings, usable_cap=30.0)
    assert prof.max_range == 8.0 and prof.declared and prof.max_range_param == 7.99
    assert prof.usable_range == pytest.approx(7.99) and prof.dead_beams == ()
    clean = prof.clean(readings[0].ranges)
    assert clean[-2] == 8.0 and np.isposinf(clean[-1])  # above range_max: no return
    with pytest.raises(ValueError, match="no laser readings"):
        sensor_profile([], 30.0)


def straight_then_turn(n=200):
    poses = [np.zeros(3)]
    for k in range(n - 1):
        poses.append(compose(poses[-1], [1.0, 0.0, 0.3 if k % 10 == 9 else 0.0]))
    return np.array(poses)


def test_corrupted_odometry_has_the_model_scale_and_drift():
    truth = straight_then_turn()
    rng = np.random.default_rng(1)
    model = WheelNoise(scale=0.03, turn_scale=-0.03, heading_bias=0.004)
    odom = corrupt_odometry(truth, model, rng)      # no noise: systematic errors only
    t_inc, o_inc = relative(truth[:-1], truth[1:]), relative(odom[:-1], odom[1:])
    np.testing.assert_allclose(o_inc[:, :2], 1.03 * t_inc[:, :2], atol=1e-12)
    np.testing.assert_allclose(o_inc[:, 2], -0.03 * t_inc[:, 2] + t_inc[:, 2] + 0.004,
                               atol=1e-12)
    np.testing.assert_array_equal(odom[0], truth[0])
    # noise: the increments' spread is the model's, per sqrt(m)
    noisy = WheelNoise(trans_noise=0.02, drift_noise=0.01)
    incs = np.array([relative(*corrupt_odometry(np.array([[0, 0, 0], [1.0, 0, 0]]), noisy,
                                                np.random.default_rng(s))) for s in range(4000)])
    np.testing.assert_allclose(incs.std(axis=0), [0.02, 0.02, 0.01], rtol=0.05)


def test_hard_odometry_is_far_worse_than_mild():
    truth = straight_then_turn()
    err = []
    for model in (MILD, HARD):
        odom = corrupt_odometry(truth, model, np.random.default_rng(2))
        err.append(np.hypot(*(odom[:, :2] - truth[:, :2]).T).mean())
    assert err[1] > 2.5 * err[0] and err[1] > 5.0   # metres off on average over 200 m


def test_relations_close_in_time_and_revisits():
    # out along x and back, 1 m steps: the way back sees the same places
    out = [np.array([k, 0.0, 0.0]) for k in range(30)]
    back = [np.array([29.0 - k, 0.2, np.pi]) for k in range(30)]
    truth = np.array(out + back)
    angles = np.radians(np.arange(-180.0, 180.0, 2.0))
    # a corridor 2 m wide: walls at y = -1 and y = 1, scan endpoints from the true pose
    ranges = []
    for p in truth:
        a = p[2] + angles
        with np.errstate(divide="ignore"):
            t = np.where(np.sin(a) > 0, (1.0 - p[1]) / np.sin(a), (-1.0 - p[1]) / np.sin(a))
        ranges.append(np.where(np.abs(np.sin(a)) > 1e-6, t, np.inf))
    stamps = np.arange(len(truth)) * 2.0
    rel = make_relations(stamps, truth, angles, ranges, np.random.default_rng(3))
    close, loops = rel[:len(truth) - 1], rel[len(truth) - 1:]
    np.testing.assert_allclose(close[:, 1] - close[:, 0], 2.0)
    assert 5 <= len(loops) <= len(close)
    i, j = (loops[:, 0] / 2).astype(int), (loops[:, 1] / 2).astype(int)
    assert np.all(np.abs(truth[i, 0] - truth[j, 0]) <= 2.0) and np.all(j - i >= 20)
    expected = relative(truth[i], truth[j])
    np.testing.assert_allclose(loops[:, [2, 3, 7]], expected, atol=1e-9)


def room_log(path, offset=(0.0, 0.0), n=30, beams=361, odom_lines=False, tail=""):
    """A CARMEN log of a drive through omni_slam_room's room, shifted by ``offset`` [m]."""
    from omni_slam_room import ray_cast
    start, step = flaser_angles(beams)
    angles = start + step * np.arange(beams)
    lines = []
    for k in range(n):
        pose = np.array([-1.0 + 0.1 * k, 0.3 * np.sin(0.2 * k), 0.05 * k])
        r = ray_cast(pose, angles, 0.0, None, max_range=4.0)
        r[~np.isfinite(r)] = 81.91
        shifted = pose + [offset[0], offset[1], 0.0]
        p = " ".join(f"{v:.6f}" for v in shifted)
        lines.append(f"FLASER {beams} " + " ".join(f"{v:.3f}" for v in r)
                     + f" {p} {p} {100.0 + k:.3f} host 0.0\n")
        if odom_lines:
            lines.append(f"ODOM {p} 0 0 0 {100.0 + k:.3f} host 0.0\n")
    path.write_text("".join(lines) + tail)
    return path


def run_replay(*args):
    from omni_slam.replay_cli import replay_main
    return replay_main([str(a) for a in args] + ["--particles", "3", "--no-progress"])


def test_replay_far_from_the_origin_without_odom_lines(tmp_path, capsys):
    # 361 beams, odometry only in the FLASER lines, 500 m from the map's initial extent
    log = room_log(tmp_path / "far.log", offset=(500.0, -320.0), tail="FLASER 361 1.0 2.")
    assert run_replay(log, "--out", tmp_path / "out") == 0
    err = capsys.readouterr().err
    assert "cut-off last line" in err
    import json

    import yaml
    stats = json.loads((tmp_path / "out" / "stats.json").read_text())
    assert stats["readings"] == 30 and stats["sensor"]["beams"] == 361
    assert stats["sensor"]["max_range"] == pytest.approx(81.91)
    assert "truncated" in stats["log"]
    meta = yaml.safe_load((tmp_path / "out" / "map.yaml").read_text())
    assert 490.0 < meta["origin"][0] < 500.0 and -330.0 < meta["origin"][1] < -320.0
    traj = np.loadtxt(tmp_path / "out" / "trajectory.txt")
    assert len(traj) == 30 and np.all(np.abs(traj[:, 1] - 500.0) < 3.0)


@pytest.mark.parametrize("content,message", [
    ("PARAM a 1\nNEFF 3\n", "no FLASER or ROBOTLASER1 line"),
    ("", "no FLASER or ROBOTLASER1 line"),
    (flaser(10, 0.0, 1.0) + flaser(10, 0.0, 2.0), "no finite positive range"),
])
def test_replay_errors_name_the_cause_and_exit_1(tmp_path, capsys, content, message):
    log = tmp_path / "bad.log"
    log.write_text(content)
    assert run_replay(log, "--out", tmp_path / "out") == 1
    err = capsys.readouterr().err
    assert message in err and "bad.log" in err and "Traceback" not in err


def test_replay_of_a_robot_that_never_moves_gives_the_first_scan_map(tmp_path):
    log = tmp_path / "still.log"
    log.write_text("".join(flaser(181, 3.0, 10.0 + k) for k in range(5)))
    assert run_replay(log, "--out", tmp_path / "out") == 0
    import json
    stats = json.loads((tmp_path / "out" / "stats.json").read_text())
    assert stats["updates"] == 1 and (tmp_path / "out" / "map.pgm").exists()


def test_dense_360_degree_scanner_is_matched_on_a_subset_of_beams():
    """A 0.25 degree, 360 degree scanner (1440 beams): the matcher scores every 8th beam, the
    map takes every beam, and the room comes out right."""
    from omni_slam_room import ray_cast, wall_distance

    from omni_slam.filter.grid import CountGrid
    from omni_slam.params import GMappingParams
    from omni_slam.replay import replay
    angles = np.radians(np.arange(-180.0, 180.0, 0.25))
    rng = np.random.default_rng(6)
    truth = np.array([[-1.0 + 0.08 * k, 0.3 * np.sin(0.2 * k), 0.04 * k] for k in range(40)])
    odom = truth + np.column_stack([0.01 * np.arange(40), np.zeros(40), 0.004 * np.arange(40)])
    readings = [LaserReading(float(k), angles, ray_cast(t, angles, 0.01, rng, 8.0), o, 8.0)
                for k, (t, o) in enumerate(zip(truth, odom, strict=True))]
    res = replay(readings, GMappingParams.flat(particles=3, sigma=0.002, linearUpdate=0.2,
                                               llsamplerange=0.0, lasamplerange=0.0))
    assert res.stats["sensor"]["match_skip"] == 7 and res.stats["params"]["lskip"] == 7
    err = np.hypot(*(res.poses[:, :2] - truth[:, :2]).T)
    assert err.max() < 0.05, err.max()
    grid = res.slam.best_map(CountGrid.from_extent(-3, -2, 5, 3, 0.05))
    iy, ix = np.nonzero(grid.to_ternary() == 100)
    d = wall_distance(grid.xmin + (ix + 0.5) * grid.delta, grid.ymin + (iy + 0.5) * grid.delta)
    assert np.mean(d) < 0.05 and len(d) > 200


def test_replay_as_node_takes_the_parameters_as_slam_gmapping_does():
    """``as_node`` (slam_replay --params): lskip as given, not raised to the profile's
    match_skip; maxRange / maxUrange from range_max as the node resolves them; a beam that
    reads one value throughout is kept, as the node keeps it. Without it the profile decides."""
    from omni_slam_room import ray_cast

    from omni_slam.params import GMappingParams
    from omni_slam.replay import replay
    angles = np.radians(np.arange(-180.0, 180.0, 0.5))  # 720 beams: match_skip 3
    rng = np.random.default_rng(7)
    truth = np.array([[-1.0 + 0.08 * k, 0.0, 0.02 * k] for k in range(25)])
    readings = []
    for k, t in enumerate(truth):
        r = ray_cast(t, angles, 0.01, rng, 8.0)
        r[5] = 0.3  # a beam blocked by the robot itself
        readings.append(LaserReading(float(k), angles, r, t, 8.0))
    params = GMappingParams.flat(particles=2, lskip=0, linearUpdate=0.2)
    node = replay(readings, params, as_node=True).stats
    assert node["params"]["lskip"] == 0
    assert node["params"]["maxRange"] == pytest.approx(7.99)
    assert node["params"]["maxUrange"] == pytest.approx(7.99)
    assert node["sensor"]["dead_beams"] == []
    profile = replay(readings, params).stats
    assert profile["params"]["lskip"] == 3
    assert profile["sensor"]["dead_beams"] == [5]
