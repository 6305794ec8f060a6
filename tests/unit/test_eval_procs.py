"""omni_eval.procs: what a ProcessGroup starts ends with it, grandchildren included."""
import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

from omni_eval.procs import ProcessGroup, _ephemeral_ports, free_port

# A child that starts a grandchild in its own process group (as roslaunch starts nodes) and
# ignores SIGINT, so that only the escalation to SIGTERM ends it.
PARENT = textwrap.dedent("""
    import signal, subprocess, sys, time
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    child = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(600)"])
    print(child.pid, flush=True)
    time.sleep(600)
""")


def alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] != "Z"
    except FileNotFoundError:
        return False


def start_tree(group):
    proc = group.start([sys.executable, "-c", PARENT], stdout=subprocess.PIPE, text=True)
    grandchild = int(proc.stdout.readline())
    return proc, grandchild


def test_group_ends_children_and_grandchildren_escalating_past_an_ignored_sigint():
    with ProcessGroup(grace=0.5) as group:
        proc, grandchild = start_tree(group)
        assert alive(proc.pid) and alive(grandchild)
        assert os.getpgid(proc.pid) == proc.pid != os.getpgid(0)  # a group of its own
    assert proc.returncode == -signal.SIGTERM
    deadline = time.monotonic() + 5.0
    while alive(grandchild) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not alive(grandchild)


def test_group_ends_its_processes_when_the_block_raises():
    with pytest.raises(RuntimeError), ProcessGroup(grace=0.5) as group:
        proc, _ = start_tree(group)
        raise RuntimeError("bench failed")
    assert proc.poll() is not None


def test_sigterm_becomes_system_exit_inside_the_block():
    with pytest.raises(SystemExit) as exit_info, ProcessGroup(grace=0.5) as group:
        proc, _ = start_tree(group)
        os.kill(os.getpid(), signal.SIGTERM)
        time.sleep(5.0)
    assert exit_info.value.code == 128 + signal.SIGTERM
    assert proc.poll() is not None
    assert signal.getsignal(signal.SIGTERM) is signal.SIG_DFL  # restored


def test_child_dies_with_its_parent():
    code = textwrap.dedent("""
        import sys, time
        from omni_eval.procs import ProcessGroup
        group = ProcessGroup().__enter__()
        p = group.start([sys.executable, "-c", "import time; time.sleep(600)"])
        print(p.pid, flush=True)
        time.sleep(600)
    """)
    parent = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    child = int(parent.stdout.readline())
    parent.kill()  # no clean-up possible: the kernel's PDEATHSIG must end the child
    parent.wait()
    deadline = time.monotonic() + 5.0
    while alive(child) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not alive(child)


def test_free_port_is_free_and_outside_the_ephemeral_range():
    import socket
    port = free_port()
    low, high = _ephemeral_ports()
    if low > 21000 or high < 65535:  # the kernel leaves ports outside its ephemeral range
        assert not low <= port <= high
    with socket.socket() as s:
        s.bind(("127.0.0.1", port))


def test_cpu_seconds_of_a_process_follows_its_own_count():
    """/proc/PID/stat's utime + stime, as os.times() counts them for this process."""
    import os

    from omni_eval.procs import cpu_seconds
    t = os.times()
    sum(i * i for i in range(2_000_000))  # some CPU
    used, own = cpu_seconds(os.getpid()), os.times()
    assert used == pytest.approx(own.user + own.system, abs=0.05)
    assert used > t.user + t.system
