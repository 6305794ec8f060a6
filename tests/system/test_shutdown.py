"""Every node of the workspace ends within 2 s of SIGINT or SIGTERM, also when its master is
gone, without a traceback; a bench interrupted by ``timeout`` leaves no process behind; amcl and
move_base end quietly also when the signal finds a callback waiting (for tf, for the robot's
pose), in their output and in their log files.

Each node runs on a master of its own (a free port); once the node has registered, the master is
killed (SIGKILL), the node is signalled and the time until it has exited is measured. Every
executable under ``*/nodes/`` and ``dropins/*/nodes/`` must be listed in NODES (how to start it)
or in NOT_ROS (why it has no master to lose), so a new node cannot skip the test.
"""
from __future__ import annotations

import os
import pty
import signal
import subprocess
import sys
import time
import uuid
import xmlrpc.client
from dataclasses import dataclass, field
from pathlib import Path

import pytest

from omni_eval import procs
from omni_eval.procs import ProcessGroup, free_port, ros_env

REPO = Path(__file__).resolve().parents[2]
EXIT_LIMIT = 2.0  # [s] from the signal to the end of the process


@dataclass(frozen=True)
class Spec:
    args: tuple = ()
    params: dict = field(default_factory=dict)  # set on the master before the node starts
    tty: bool = False  # stdin must be a terminal


def _urdf() -> str:
    from omni_description.description import robot_description
    return robot_description()


NODES = {
    "omni_kinematics/omni_ik": Spec(),
    "omni_kinematics/teleop_keyboard": Spec(tty=True),
    "omni_odometry/omni_odometry": Spec(),
    "omni_sim/omni_sim": Spec(params={"/use_sim_time": True, "/robot_description": _urdf}),
    "omni_slam/slam_gmapping": Spec(),
    "omni_slam/map_server": Spec(args=(str(REPO / "maps" / "maze.yaml"),)),
    "omni_slam/map_saver": Spec(args=("-f", "/tmp/omni_shutdown_test_map")),
    "omni_slam/tour": Spec(args=(f"_tour:={REPO / 'worlds' / 'maze.tour.yaml'}",)),
    "omni_navigation/amcl": Spec(),
    "omni_navigation/move_base": Spec(),
    "omni_navigation/navigation_sm": Spec(
        args=(f"_waypoints:={REPO / 'worlds' / 'maze.waypoints.yaml'}",)),
    "omni_navigation/set_goal_action": Spec(args=("1.0", "2.0", "0")),
    "omni_navigation/explore": Spec(),
}
# the packages under ROS's names (dropins/) run the same nodes: started the same way
NODES.update({f"dropins/{pkg}/{exe}": NODES[node] for pkg, exe, node in (
    ("map_server", "map_server", "omni_slam/map_server"),
    ("map_server", "map_saver", "omni_slam/map_saver"),
    ("gmapping", "slam_gmapping", "omni_slam/slam_gmapping"),
    ("amcl", "amcl", "omni_navigation/amcl"),
    ("move_base", "move_base", "omni_navigation/move_base"))})
NOT_ROS = {
    "omni_slam/slam_replay": "offline replay of a log file (no ROS master)",
    "omni_slam/slam_eval": "offline evaluation of a trajectory file (no ROS master)",
    "omni_eval/slam_eval": "offline evaluation of a trajectory file (no ROS master)",
    "omni_navigation/nav_report": "offline analysis of a bag file (no ROS master)",
}


def executables() -> set[str]:
    found = set()
    for d in [*REPO.glob("omni_*/nodes"), *REPO.glob("dropins/*/nodes")]:
        for f in d.iterdir():
            if f.is_file() and os.access(f, os.X_OK):
                found.add(f"{d.parent.relative_to(REPO)}/{f.name}")
    return found


def test_every_executable_is_covered():
    assert executables() == set(NODES) | set(NOT_ROS)


def registrations(master_uri: str) -> set[tuple]:
    """Every topic and service registered on the master: (kind, name, node)."""
    state = xmlrpc.client.ServerProxy(master_uri).getSystemState("/test")[2]
    return {(kind, name, n) for kind, entries in zip(("pub", "sub", "srv"), state, strict=True)
            for name, ns in entries for n in ns}


def node_names(master_uri: str) -> set[str]:
    return {n for _, _, n in registrations(master_uri)}


def wait_settled(master_uri: str, nodes: set[str], node, log: Path, quiet: float = 2.0,
                 timeout: float = 60.0) -> None:
    """Until ``nodes``' registrations have not changed for ``quiet`` [s] of wall time: the node
    is past its start-up (a node on a loaded machine may take seconds between registering and
    its last reconfigure server)."""
    def mine():
        return {r for r in registrations(master_uri) if r[2] in nodes}

    deadline = time.monotonic() + timeout
    last, since = mine(), time.monotonic()
    while time.monotonic() - since < quiet:
        assert node.poll() is None, f"ended at start: {log.read_text()[-2000:]}"
        assert time.monotonic() < deadline, f"never settled: {log.read_text()[-2000:]}"
        time.sleep(0.2)
        now = mine()
        if now != last:
            last, since = now, time.monotonic()


def start_master(group: ProcessGroup, env: dict, port: int):
    master = procs.start_master(group, port, env)
    proxy = xmlrpc.client.ServerProxy(env["ROS_MASTER_URI"])
    return master, proxy


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
@pytest.mark.parametrize("name", sorted(NODES))
def test_node_ends_within_2_s_of_a_signal_after_its_master_died(name, sig, tmp_path):
    spec = NODES[name]
    port = free_port()
    env = ros_env(port, str(tmp_path))
    with ProcessGroup(grace=3.0) as group:
        master, proxy = start_master(group, env, port)
        for key, value in spec.params.items():
            proxy.setParam("/test", key, value() if callable(value) else value)
        before = node_names(env["ROS_MASTER_URI"])
        stdin = None
        if spec.tty:
            stdin, slave = pty.openpty()
        log = tmp_path / "node.log"
        with log.open("w") as out:
            pkg, exe = name.rsplit("/", 1)
            node = group.start([str(REPO / pkg / "nodes" / exe), *spec.args], env=env,
                               stdout=out, stderr=subprocess.STDOUT,
                               stdin=slave if spec.tty else subprocess.DEVNULL)
        deadline = time.monotonic() + 60.0
        while len(node_names(env["ROS_MASTER_URI"]) - before) == 0:
            assert node.poll() is None, f"{name} ended at start: {log.read_text()[-2000:]}"
            assert time.monotonic() < deadline, f"{name} did not register: {log.read_text()}"
            time.sleep(0.2)
        wait_settled(env["ROS_MASTER_URI"], node_names(env["ROS_MASTER_URI"]) - before, node,
                     log)  # let it settle into its loop
        os.killpg(master.pid, signal.SIGKILL)
        master.wait(timeout=10)
        time.sleep(0.5)
        assert node.poll() is None, f"{name} ended when its master died"
        t0 = time.monotonic()
        os.kill(node.pid, sig)
        try:
            node.wait(timeout=10.0)
        except subprocess.TimeoutExpired:
            pass
        took = time.monotonic() - t0
        if stdin is not None:
            os.close(stdin)
            os.close(slave)
    text = log.read_text()
    assert took < EXIT_LIMIT, f"{name} took {took:.2f} s to end after {sig.name}:\n{text[-3000:]}"
    assert "Traceback" not in text, f"{name} printed a traceback:\n{text[-3000:]}"


def tagged_processes(tag: str) -> list[int]:
    """PIDs of the live processes whose environment holds OMNI_TEST_TAG=tag."""
    needle = f"OMNI_TEST_TAG={tag}".encode()
    out = []
    for proc in Path("/proc").iterdir():
        if not proc.name.isdigit():
            continue
        try:
            if needle in (proc / "environ").read_bytes():
                state = (proc / "stat").read_text().rsplit(")", 1)[1].split()[0]
                if state != "Z":
                    out.append(int(proc.name))
        except OSError:
            continue
    return out


@pytest.mark.parametrize("kill_signal", ["TERM", "KILL"])
def test_a_bench_under_timeout_leaves_no_process(kill_signal):
    tag = uuid.uuid4().hex
    env = dict(os.environ, OMNI_TEST_TAG=tag)
    bench = subprocess.Popen(["timeout", "-s", kill_signal, "30", sys.executable,
                              str(REPO / "bench" / "odometry_drift.py")], env=env,
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    most = 0
    while bench.poll() is None:  # the master, the simulator, the odometry nodes come up
        most = max(most, len(tagged_processes(tag)))
        time.sleep(0.5)
    # timeout exits 124 (TERM handled), 128+9 or is itself killed (-9: it signals its group)
    assert bench.returncode in (124, 137, 143, -9), bench.returncode
    assert most >= 8, f"only {most} processes of the bench were seen running"
    deadline = time.monotonic() + 15.0  # the group's grace, and the nodes' own 2 s
    while tagged_processes(tag) and time.monotonic() < deadline:
        time.sleep(0.5)
    left = tagged_processes(tag)
    names = [Path(f"/proc/{p}/cmdline").read_bytes().replace(b"\0", b" ")[:120] for p in left]
    assert left == [], f"left behind after timeout -s {kill_signal}: {names}"


# Signalled while a callback waits: sim time on and no /clock, so each wait in the callback
# (rospy.sleep, a tf lookup's timeout) lasts until the shut-down interrupts it with
# ROSInterruptException. rospy logs an exception that escapes a subscriber's callback as "bad
# callback" (once rospy.is_shutdown(), "during shutdown, bad callback", into the node's log
# file only), actionlib one from its execute callback as "Exception in your execute callback".
SCAN = ("{header: {frame_id: laser}, angle_min: -1.0, angle_max: 1.0, angle_increment: 0.5, "
        "range_min: 0.1, range_max: 5.0, ranges: [1.0, 1.0, 1.0, 1.0, 1.0]}")
GOAL = "{header: {frame_id: map}, pose: {position: {x: 1.0}, orientation: {w: 1.0}}}"
BUSY = {  # node: (line it prints once started, what to publish, log line once the callback runs)
    "omni_navigation/amcl": ("amcl: map ", ("/scan", "sensor_msgs/LaserScan", SCAN),
                             "topic[/scan] adding connection"),   # on_scan waits for base <- laser
    "omni_navigation/move_base": ("move_base: ready",
                                  ("/move_base_simple/goal", "geometry_msgs/PoseStamped", GOAL),
                                  "no robot pose"),                # the goal waits for the pose
}
NOT_QUIET = ("Traceback", "bad callback", "ROSInterruptException",
             "Exception in your execute callback")


def wait_for_text(read, text: str, proc, timeout: float, what: str) -> None:
    deadline = time.monotonic() + timeout
    while text not in read():
        assert proc.poll() is None, f"{what} ended: {read()[-2000:]}"
        assert time.monotonic() < deadline, f"{what}: no '{text}' after {timeout} s"
        time.sleep(0.2)


@pytest.mark.parametrize("name", sorted(BUSY))
def test_node_signalled_in_a_waiting_callback_ends_quietly(name, tmp_path):
    started, (topic, msg_type, value), busy = BUSY[name]
    port = free_port()
    env = ros_env(port, str(tmp_path))
    pkg, exe = name.rsplit("/", 1)
    out_path = tmp_path / "node.out"

    def node_log() -> str:
        return "".join(f.read_text() for f in (tmp_path / "log").glob(f"{exe}*.log"))

    with ProcessGroup(grace=3.0) as group:
        _, proxy = start_master(group, env, port)
        proxy.setParam("/test", "/use_sim_time", True)
        group.start([str(REPO / "omni_slam" / "nodes" / "map_server"),
                     str(REPO / "maps" / "maze.yaml")], env=env, stdout=subprocess.DEVNULL,
                    stderr=subprocess.DEVNULL)
        with out_path.open("w") as out:
            node = group.start([str(REPO / pkg / "nodes" / exe)], env=env, stdout=out,
                               stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)
        wait_for_text(out_path.read_text, started, node, 60.0, name)
        group.start(["rostopic", "pub", "-l", topic, msg_type, value], env=env,
                    stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        wait_for_text(node_log, busy, node, 30.0, name)
        time.sleep(1.0)  # into the wait
        assert node.poll() is None, f"{name} ended: {out_path.read_text()[-2000:]}"
        t0 = time.monotonic()
        os.kill(node.pid, signal.SIGINT)
        try:
            node.wait(timeout=10.0)
        except subprocess.TimeoutExpired:
            pass
        took = time.monotonic() - t0
    text = out_path.read_text() + node_log()
    assert took < EXIT_LIMIT, f"{name} took {took:.2f} s to end after SIGINT:\n{text[-3000:]}"
    for word in NOT_QUIET:
        assert word not in text, f"{name} logged '{word}' at shut-down:\n{text[-3000:]}"
