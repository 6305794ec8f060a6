"""With the project's environment (scripts/env.sh) the ROS graph listens on loopback only.

The navigation launch (sim, robot_state_publisher, omni_ik, omni_odometry, map_server, amcl,
move_base) runs on a master of its own, started from a shell that sources scripts/env.sh with
ROS_HOSTNAME and ROS_IP unset, and slam_gmapping, tour and navigation_sm join it by rosrun. For
every process of the graph the listening TCP sockets are read from /proc: the master's, every
node's XML-RPC port and every node's TCPROS port must be bound to 127.0.0.1. The one known
exception is Debian's roscpp (rosout, robot_state_publisher): its XML-RPC server (xmlrpcpp)
listens on all interfaces whatever ROS_HOSTNAME or ROS_IP say (its TCPROS port is on
loopback; measured: the port of the node's URI is the one on 0.0.0.0). The test pins that down
to exactly those sockets, and checks that scripts/loopback_only, the way to confine it that
README.md (in brief) and docs/interfaces.md ("Network") give, runs the graph where only the
loopback interface exists.

Starts the simulator: hold the machine lock. About 30 s.
"""
from __future__ import annotations

import ipaddress
import os
import subprocess
import time
import xmlrpc.client
from pathlib import Path
from urllib.parse import urlparse

from omni_eval.procs import ProcessGroup, free_port

REPO = Path(__file__).resolve().parents[2]
EXPECTED_NODES = {"/omni_sim", "/robot_state_publisher", "/omni_ik", "/omni_odometry",
                  "/map_server", "/amcl", "/move_base", "/rosout", "/slam_gmapping", "/tour",
                  "/navigation_sm"}
ROSCPP = {"/rosout", "/robot_state_publisher"}


def listening_sockets(pid: int) -> list[tuple[str, int]]:
    """(address, port) of each TCP socket of process ``pid`` in state LISTEN."""
    inodes = set()
    for fd in Path(f"/proc/{pid}/fd").iterdir():
        try:
            target = os.readlink(fd)
        except OSError:
            continue
        if target.startswith("socket:["):
            inodes.add(target[8:-1])
    out = []
    for table in ("tcp", "tcp6"):
        lines = Path(f"/proc/{pid}/net/{table}").read_text().splitlines()[1:]
        for line in lines:
            cols = line.split()
            if cols[3] != "0A" or cols[9] not in inodes:   # 0A: LISTEN
                continue
            addr_hex, port_hex = cols[1].split(":")
            out.append((_address(addr_hex), int(port_hex, 16)))
    return out


def _address(hex_addr: str) -> str:
    """/proc/net/tcp{,6} address (little-endian 32-bit words) -> text."""
    raw = bytes.fromhex(hex_addr)
    words = b"".join(raw[i:i + 4][::-1] for i in range(0, len(raw), 4))
    return str(ipaddress.ip_address(words))


def is_loopback(addr: str) -> bool:
    return ipaddress.ip_address(addr).is_loopback


def graph_env(port: int, home: Path) -> dict:
    """The project's environment as a new shell gets it: ROS_HOSTNAME / ROS_IP unset."""
    env = {k: v for k, v in os.environ.items() if k not in ("ROS_HOSTNAME", "ROS_IP")}
    env.update(ROS_MASTER_URI=f"http://localhost:{port}", ROS_HOME=str(home))
    return env


def sourced(cmd: str) -> list[str]:
    return ["bash", "-c", f"source {REPO}/scripts/env.sh && exec {cmd}"]


def wait_for_nodes(master: xmlrpc.client.ServerProxy, names: set, proc, log: Path) -> None:
    deadline = time.monotonic() + 90.0
    while True:
        try:
            _, _, (pubs, subs, srvs) = master.getSystemState("/test")
            seen = {n for _, nodes in pubs + subs + srvs for n in nodes}
        except OSError:
            seen = set()
        if names <= seen:
            return
        assert proc.poll() is None, f"the launch ended:\n{log.read_text()[-3000:]}"
        assert time.monotonic() < deadline, f"missing {names - seen}:\n{log.read_text()[-3000:]}"
        time.sleep(0.5)


def node_pid_and_api(master, name: str) -> tuple[int, str]:
    _, _, uri = master.lookupNode("/test", name)
    _, _, pid = xmlrpc.client.ServerProxy(uri).getPid("/test")
    return int(pid), uri


def test_every_port_of_the_graph_listens_on_loopback(tmp_path):
    port = free_port()
    env = graph_env(port, tmp_path / "ros_home")
    log = tmp_path / "launch.log"
    extra = [
        "rosrun omni_slam slam_gmapping map:=/slam_map",
        f"rosrun omni_slam tour _tour:={REPO}/worlds/maze.tour.yaml _wait_for_map:=true",
        f"rosrun omni_navigation navigation_sm _waypoints:={REPO}/worlds/maze.waypoints.yaml",
    ]
    with ProcessGroup(grace=5.0) as group, log.open("w") as out:
        launch = group.start(sourced(f"roslaunch -p {port} {REPO}/launch/navigation.launch"),
                             env=env, stdout=out, stderr=subprocess.STDOUT,
                             stdin=subprocess.DEVNULL)
        master = xmlrpc.client.ServerProxy(env["ROS_MASTER_URI"])
        wait_for_nodes(master, {"/rosout"}, launch, log)
        for cmd in extra:
            group.start(sourced(cmd), env=env, stdout=out, stderr=subprocess.STDOUT,
                        stdin=subprocess.DEVNULL)
        wait_for_nodes(master, EXPECTED_NODES, launch, log)
        _, _, master_pid = master.getPid("/test")
        exposed, checked = [], 0
        for addr, lport in listening_sockets(int(master_pid)):
            checked += 1
            if not is_loopback(addr):
                exposed.append(f"master {addr}:{lport}")
        roscpp_wildcard = {}          # roscpp node -> its XML-RPC socket on all interfaces
        for name in sorted(EXPECTED_NODES):
            pid, api = node_pid_and_api(master, name)
            xmlrpc_port = urlparse(api).port
            assert urlparse(api).hostname == "localhost", f"{name} advertises {api}"
            sockets = listening_sockets(pid)
            assert any(p == xmlrpc_port for _, p in sockets), (name, api, sockets)
            for addr, lport in sockets:
                checked += 1
                if is_loopback(addr):
                    continue
                if name in ROSCPP and lport == xmlrpc_port:
                    roscpp_wildcard.setdefault(name, []).append(f"{addr}:{lport}")
                    continue
                kind = "XML-RPC" if lport == xmlrpc_port else "TCPROS"
                exposed.append(f"{name} {addr}:{lport} ({kind})")
    assert exposed == [], "listening beyond loopback: " + ", ".join(exposed)
    assert checked >= 2 * len(EXPECTED_NODES)            # XML-RPC + TCPROS of each node
    # Debian's roscpp: its XML-RPC server binds 0.0.0.0 (README.md's network warning and
    # docs/interfaces.md's "Network" say so and how to confine it); if this changes, both
    # must change with it.
    assert set(roscpp_wildcard) == ROSCPP, roscpp_wildcard


def test_loopback_only_runs_the_graph_without_other_interfaces(tmp_path):
    """scripts/loopback_only: a master and rosout inside see only ``lo``, and still work."""
    port = free_port()
    env = graph_env(port, tmp_path / "ros_home")
    script = (f"roscore -p {port} & sleep 0; "
              f"for i in $(seq 100); do rosnode list 2>/dev/null | grep -q rosout && break; "
              f"sleep 0.2; done; rosnode list; cat /proc/net/dev; kill -INT %1; wait")
    res = subprocess.run([str(REPO / "scripts" / "loopback_only"), "bash", "-c", script],
                         env=env, capture_output=True, text=True, timeout=90)
    assert res.returncode == 0, res.stdout + res.stderr
    assert "/rosout" in res.stdout, res.stdout + res.stderr
    interfaces = {line.split(":")[0].strip() for line in res.stdout.splitlines()
                  if ":" in line and line.split(":")[0].strip().isidentifier()}
    assert interfaces == {"lo"}, res.stdout
