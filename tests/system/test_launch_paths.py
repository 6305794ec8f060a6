"""The launch files as a new user meets them: relative paths and a map that cannot be loaded.

After ``rosrun omni_slam map_saver -f maps/mymap`` the natural next step is
``roslaunch launch/navigation.launch map:=maps/mymap.yaml``. roslaunch runs its nodes in
ROS_HOME, so a relative path must be resolved against the directory roslaunch was started from
(the launch files do it); a map that cannot be loaded must end the whole launch at once with
map_server's reason, not leave AMCL waiting for ``static_map`` and move_base aborting every goal.

Each test runs ``roslaunch`` (sim included: hold the machine lock) on a master of its own, from
a scratch directory standing for the user's. About 25 s in all.
"""
from __future__ import annotations

import os
import subprocess
import time
import xmlrpc.client
from pathlib import Path

import numpy as np

from omni_eval.procs import ProcessGroup, free_port, ros_env
from omni_slam.io.map_files import load_map, save_map

REPO = Path(__file__).resolve().parents[2]
NAVIGATION = REPO / "launch" / "navigation.launch"
MAPPING = REPO / "launch" / "mapping.launch"


def user_env(port: int, home: Path, cwd: Path) -> dict:
    env = ros_env(port, str(home))
    env["PWD"] = str(cwd)  # what a shell sets in the user's directory
    return env


def roslaunch(group: ProcessGroup, launch: Path, args: list[str], cwd: Path, home: Path,
              log: Path):
    port = free_port()
    with log.open("w") as out:
        proc = group.start(["roslaunch", "-p", str(port), "--screen", str(launch), *args],
                           cwd=cwd, env=user_env(port, home, cwd), stdout=out,
                           stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)
    return proc, f"http://localhost:{port}"


def publishers(uri: str, topic: str) -> list[str]:
    try:
        _, _, (pubs, _, _) = xmlrpc.client.ServerProxy(uri).getSystemState("/test")
    except OSError:
        return []
    return next((nodes for name, nodes in pubs if name == topic), [])


def test_relative_map_is_read_from_the_launch_directory(tmp_path):
    user = tmp_path / "user"
    (user / "maps").mkdir(parents=True)
    maze = load_map(REPO / "maps" / "maze.yaml")
    save_map(user / "maps" / "mymap", maze.data, maze.resolution, maze.origin)
    log = tmp_path / "launch.log"
    with ProcessGroup(grace=5.0) as group:
        proc, uri = roslaunch(group, NAVIGATION, ["map:=maps/mymap.yaml"], user,
                              tmp_path / "ros_home", log)
        deadline = time.monotonic() + 60.0
        while "/map_server" not in publishers(uri, "/map"):
            assert proc.poll() is None, f"the launch ended:\n{log.read_text()[-3000:]}"
            assert time.monotonic() < deadline, f"no /map from map_server:\n{log.read_text()}"
            time.sleep(0.5)
        time.sleep(2.0)
        assert proc.poll() is None, log.read_text()[-3000:]
        meta = subprocess.run(["rostopic", "echo", "-n", "1", "/map_metadata"],
                              env=ros_env(int(uri.rsplit(":", 1)[1])), capture_output=True,
                              text=True, timeout=30)
    text = log.read_text()
    assert f"from {user / 'maps' / 'mymap.yaml'}" in text, text[-3000:]
    assert f"width: {maze.width}" in meta.stdout and f"height: {maze.height}" in meta.stdout
    assert np.isclose(float(meta.stdout.split("resolution:")[1].split()[0]), maze.resolution)


def test_a_map_that_cannot_be_loaded_ends_the_launch_at_once_with_the_reason(tmp_path):
    user = tmp_path / "user"
    (user / "maps").mkdir(parents=True)
    (user / "maps" / "broken.yaml").write_text("image: broken.pgm\nresolution: 0.05\n")
    for name, says in (("missing.yaml", "cannot read map file: No such file or directory"),
                       ("broken.yaml", "origin must be a list [x, y, yaw], got None")):
        log = tmp_path / f"{name}.log"
        t0 = time.monotonic()
        with ProcessGroup(grace=5.0) as group:
            proc, _ = roslaunch(group, NAVIGATION, [f"map:=maps/{name}"], user,
                                tmp_path / "ros_home", log)
            try:
                proc.wait(timeout=60.0)
            except subprocess.TimeoutExpired:
                pass
            took = time.monotonic() - t0
            ended = proc.poll() is not None
        text = log.read_text()
        assert ended, f"the launch went on with an unloadable map:\n{text[-3000:]}"
        assert took < 30.0, f"the launch took {took:.1f} s to end"
        assert f"{user / 'maps' / name}: " in text and says in text, text[-3000:]
        assert "REQUIRED process [map_server" in text, text[-3000:]


def test_relative_world_and_tour_are_read_from_the_launch_directory(tmp_path):
    """A tour file named relative to the user's directory is found; a missing one ends the
    mapping launch at once (otherwise the robot would stand still for as long as it runs)."""
    user = tmp_path / "user"
    (user / "worlds").mkdir(parents=True)
    for f in ("maze.world", "maze.tour.yaml"):
        (user / "worlds" / f).write_bytes((REPO / "worlds" / f).read_bytes())
    log = tmp_path / "missing_tour.log"
    with ProcessGroup(grace=5.0) as group:
        proc, uri = roslaunch(group, MAPPING, ["world:=worlds/maze.world",
                                               "tour:=worlds/no_such.tour.yaml"],
                              user, tmp_path / "ros_home", log)
        try:
            proc.wait(timeout=90.0)
        except subprocess.TimeoutExpired:
            pass
        ended = proc.poll() is not None
    text = log.read_text()
    assert ended, f"mapping went on without its tour:\n{text[-3000:]}"
    assert str(user / "worlds" / "no_such.tour.yaml") in text, text[-3000:]
    assert "REQUIRED process [tour" in text, text[-3000:]
    log = tmp_path / "tour.log"
    with ProcessGroup(grace=5.0) as group:
        proc, uri = roslaunch(group, MAPPING, ["world:=worlds/maze.world",
                                               "tour:=worlds/maze.tour.yaml"],
                              user, tmp_path / "ros_home", log)
        deadline = time.monotonic() + 90.0
        while "/tour" not in publishers(uri, "/cmd_vel"):
            assert proc.poll() is None, f"the launch ended:\n{log.read_text()[-3000:]}"
            assert time.monotonic() < deadline, f"the tour did not start:\n{log.read_text()}"
            time.sleep(0.5)
        params = xmlrpc.client.ServerProxy(uri)
        world = params.getParam("/test", "/omni_sim/world")[2]
        tour = params.getParam("/test", "/tour/tour")[2]
        time.sleep(3.0)
        assert proc.poll() is None, log.read_text()[-3000:]
    assert world == str(user / "worlds" / "maze.world")
    assert tour == str(user / "worlds" / "maze.tour.yaml")
    assert os.path.isfile(tour)
