"""Child processes that end with the program that started them (benches, scripts, tests).

A :class:`ProcessGroup` starts each command in a process group of its own (so ``roslaunch`` and
every node and master it starts can be signalled together) and ends them all when the ``with``
block ends: normally, on an exception, on Ctrl-C (SIGINT) or on SIGTERM (``timeout``, a CI
runner), which it turns into ``SystemExit`` in the main thread. Each group gets SIGINT, then
SIGTERM, then SIGKILL, ``grace`` seconds apart. A child also gets SIGTERM from the kernel if the
program dies without a chance to clean up (SIGKILL): ``PR_SET_PDEATHSIG``. No rospy here.
"""
from __future__ import annotations

import contextlib
import ctypes
import os
import random
import signal
import socket
import subprocess
import threading
import time
from pathlib import Path

_PR_SET_PDEATHSIG = 1


def _die_with_parent(parent: int) -> None:
    """In the child, before exec: SIGTERM when the parent goes (Linux; ignored elsewhere). A
    parent that died between the fork and the prctl would never send it: then end at once."""
    with contextlib.suppress(OSError, AttributeError):
        ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGTERM, 0, 0, 0)
    if os.getppid() != parent:
        os._exit(1)


def _ephemeral_ports() -> tuple[int, int]:
    """The kernel's range of ports for outgoing connections (Linux; its default elsewhere)."""
    try:
        text = Path("/proc/sys/net/ipv4/ip_local_port_range").read_text()
        low, high = (int(v) for v in text.split())
        return low, high
    except (OSError, ValueError):
        return 32768, 60999


def free_port() -> int:
    """A TCP port on localhost that no socket holds now (for a ROS master of our own).

    Taken from 20000 up to the kernel's ephemeral range, not inside it: there every outgoing
    connection (each XML-RPC call of every node) takes a port, and a master started on one a
    moment later fails with "Address already in use". Checked by binding it, which also fails
    for a port held by a connection, not only by a listener.
    """
    low, high = _ephemeral_ports()
    lo, hi = (20000, low - 1) if low > 21000 else (max(high + 1, 1024), 65535)
    if lo > hi:  # the whole port space is ephemeral: the bind check alone has to do
        lo, hi = 20000, 40000
    for _ in range(100):
        port = random.randint(lo, hi)
        with socket.socket() as s:
            try:
                s.bind(("127.0.0.1", port))
            except OSError:
                continue
            return port
    raise RuntimeError(f"no free port found in {lo}..{hi}")


def stat_fields(pid: int) -> list[str]:
    """/proc/PID/stat from the state on (field 3 of proc(5) is [0]); the name may hold blanks.
    OSError when the process is gone."""
    return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()


def cpu_seconds(pid: int) -> float:
    """CPU seconds (user + system, every thread) process ``pid`` has used so far."""
    f = stat_fields(pid)
    return (int(f[11]) + int(f[12])) / os.sysconf("SC_CLK_TCK")


def ros_env(port: int, ros_home: str | None = None, base: dict | None = None) -> dict:
    """An environment whose ROS master is ``localhost:port`` (and ROS_HOME, if given), with
    Python's output unbuffered: callers read what the nodes print while they run (a node's
    stdout to a file is otherwise block-buffered, and its "ready" line stays unread)."""
    env = dict(os.environ if base is None else base)
    env["ROS_MASTER_URI"] = f"http://localhost:{port}"
    env["PYTHONUNBUFFERED"] = "1"
    if not env.get("ROS_IP"):
        env.setdefault("ROS_HOSTNAME", "localhost")
    if ros_home is not None:
        env["ROS_HOME"] = ros_home
    return env


def wait_for_master(uri: str, timeout: float, proc: subprocess.Popen | None = None,
                    param: str | None = None) -> None:
    """Return once the master at ``uri`` answers (and holds parameter ``param``, if given: a
    launch file's parameters are set after its master starts); RuntimeError after ``timeout``
    [s] or when ``proc`` (the launch that should start it) has ended."""
    import xmlrpc.client
    deadline = time.monotonic() + timeout
    while True:
        try:
            master = xmlrpc.client.ServerProxy(uri)
            master.getPid("/omni_procs")
            if param is None or master.hasParam("/omni_procs", param)[2]:
                return
        except OSError:
            pass
        if proc is not None and proc.poll() is not None:
            raise RuntimeError(f"the process that should start the master ended ({proc.args})")
        if time.monotonic() > deadline:
            raise RuntimeError(f"no ROS master at {uri} after {timeout:.0f} s")
        time.sleep(0.2)


class ProcessGroup:
    """``with ProcessGroup() as group: group.start([...])``: everything started ends with it."""

    def __init__(self, grace: float = 10.0):
        self.grace = grace
        self.procs: list[subprocess.Popen] = []
        self._old_term = None

    def __enter__(self) -> ProcessGroup:
        if threading.current_thread() is threading.main_thread():
            self._old_term = signal.signal(signal.SIGTERM, self._on_sigterm)
        return self

    def __exit__(self, *exc) -> None:
        self.stop()
        if self._old_term is not None:
            signal.signal(signal.SIGTERM, self._old_term)

    @staticmethod
    def _on_sigterm(signum, _frame):
        raise SystemExit(128 + signum)

    def start(self, cmd, **popen_kwargs) -> subprocess.Popen:
        """Popen ``cmd`` in a new session (its own process group), dying with this process."""
        parent = os.getpid()
        proc = subprocess.Popen(cmd, start_new_session=True,
                                preexec_fn=lambda: _die_with_parent(parent),
                                **popen_kwargs)
        self.procs.append(proc)
        return proc

    def stop(self) -> None:
        """End every group, newest first: SIGINT, SIGTERM, SIGKILL, ``grace`` s apart."""
        # A second SIGINT / SIGTERM while stopping must not cut the clean-up short.
        masked = threading.current_thread() is threading.main_thread()
        if masked:
            old = {s: signal.signal(s, signal.SIG_IGN) for s in (signal.SIGINT, signal.SIGTERM)}
        try:
            for proc in reversed(self.procs):
                self._end(proc)
        finally:
            if masked:
                for s, h in old.items():
                    signal.signal(s, h)

    def _end(self, proc: subprocess.Popen) -> None:
        for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGKILL):
            with contextlib.suppress(ProcessLookupError, PermissionError):
                os.killpg(proc.pid, sig)
            deadline = time.monotonic() + self.grace
            while time.monotonic() < deadline:
                if proc.poll() is not None and not _group_alive(proc.pid):
                    return
                time.sleep(0.1)


def start_master(group: ProcessGroup, port: int, env: dict,
                 timeout: float = 30.0) -> subprocess.Popen:
    """A ``rosmaster --core`` on ``port`` in ``group`` (``env`` from :func:`ros_env`), once
    it answers (RuntimeError after ``timeout`` [s] or when it ended)."""
    master = group.start(["rosmaster", "--core", "-p", str(port)], env=env,
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    wait_for_master(env["ROS_MASTER_URI"], timeout, master)
    return master


def _group_alive(pgid: int) -> bool:
    """Whether any process of process group ``pgid`` is still running."""
    try:
        os.killpg(pgid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True
