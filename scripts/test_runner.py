#!/usr/bin/env python3
"""Run the workspace's test jobs side by side on the machine's cores.

Usage: test_runner.py [-j N] [unit|system|integration|lint|all] [rostest-file ...]

A job is the ruff lint, the unit tests, one file of tests/system, or one rostest suite. Each
runs in a session of its own (rostest brings its own master on a free port, the system tests
pick free ports), with its own ROS_HOME, and its output goes to a file that is printed as one
block when the job ends, so that jobs running side by side do not interleave.

Jobs are started largest first (expected wall seconds times cores: the SLAM tours, which run
beside light suites only, early), as long as the cores they are expected to keep busy together
(COSTS, times OVERSUBSCRIPTION) fit the machine's (`-j`, default the number of cores, or
$TEST_JOBS), and at most one job more than the cores runs at a time. `-j 1` runs one job at a
time, in the same order.

Every job's wall time and CPU seconds (its processes and all their descendants) are printed;
docs/tests_and_benches.md explains the table of expected figures below and how to refresh it.
Exit 0 only if every job passed: pytest's exit 5 (no tests collected) is a failure, and a
rostest passes only with exit 0 and "RESULT: SUCCESS" in its summary (with --text rostest
exits 0 even when a test fails, so it is not used).
"""
from __future__ import annotations

import argparse
import dataclasses
import glob
import math
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
MESSAGE_LIMIT = 1200  # characters of one failure message in the final list

# Expected wall seconds and the cores a job keeps busy on average (its CPU seconds over its wall
# seconds), from a `-j 2` run on the 2-core development machine (docs/tests_and_benches.md says
# how to refresh them). Suites not listed get DEFAULT_COST.
COSTS = {
    "lint": (1, 1.0),
    "unit": (96, 0.61),
    "system/test_direct_publisher.py": (32, 0.2),
    "system/test_sim_sleep.py": (15, 0.25),
    "system/test_launch_paths.py": (62, 0.45),
    "system/test_network_exposure.py": (20, 0.70),
    "system/test_shutdown.py": (326, 0.20),
    "system/test_user_scripts.py": (5, 0.56),
    "amcl.test": (22, 0.54),
    "amcl_contract.test": (9, 0.36),
    "amcl_global.test": (29, 0.62),
    "config_husky.test": (45, 0.59),
    "config_turtlebot3.test": (67, 0.75),
    "dwa_ros_defaults.test": (39, 0.62),
    # SLAM-driven like the tours (below): beside patrol.test (2 x 2x real time) it took 220 s
    # instead of 96, half its sim_limit; 1.7 keeps heavy suites away from it
    "explore.test": (96, 1.7),
    "explore_boundary.test": (18, 1.09),
    "explore_fake.test": (21, 0.30),
    "faults.test": (74, 0.62),
    # two robots' whole stacks (two amcl, two move_base) beside one simulator
    "fleet_crossing.test": (23, 0.93),
    "map_io.test": (17, 0.29),
    "navigation.test": (74, 0.92),
    "navigation_sm_fake.test": (45, 0.24),
    "odometry.test": (32, 0.52),
    "patrol.test": (153, 0.86),
    "real_stack.test": (76, 0.57),
    "reconfigure.test": (93, 0.59),
    "recoveries.test": (39, 0.42),
    "sim_drive.test": (20, 0.35),
    "slam_gmapping_room.test": (46, 0.40),
    # the SLAM tours' maps depend on slam_gmapping getting its CPU in time: their cores are
    # set above their measure (1.0 since 1fd6019) so that only light suites (up to about
    # 0.8 cores together) run beside each
    "slam_maze.test": (137, 1.7),
    "slam_maze_bad_odometry.test": (281, 1.7),
    "smach_ros.test": (51, 0.21),
    "trajectory_planner.test": (57, 0.79),
    "walker_crossing.test": (38, 0.48),
    "walker_headon.test": (38, 0.48),
}
# A job's demand is an average: start-up bursts and waits come and go, so the jobs' expected
# cores together may exceed the machine's by this factor.
OVERSUBSCRIPTION = 1.25
DEFAULT_COST = (60, 1.0)


@dataclasses.dataclass
class Job:
    name: str
    argv: list
    kind: str  # "ruff" | "pytest" | "rostest"
    expected_s: float
    cores: float
    home: Path = None
    log: Path = None
    proc: subprocess.Popen = None
    start: float = 0.0
    wall_s: float = 0.0
    cpu_s: float = 0.0
    rc: int = None
    passed: bool = False


def make_job(name: str, argv: list, kind: str, key: str) -> Job:
    expected, cores = COSTS.get(key, DEFAULT_COST)
    return Job(name=name, argv=argv, kind=kind, expected_s=expected, cores=cores)


def collect(what: str, suites: list) -> list:
    jobs = []
    if what in ("all", "lint"):
        jobs.append(make_job("ruff", ["ruff", "check", "."], "ruff", "lint"))
    if what in ("all", "unit"):
        jobs.append(make_job("unit tests", [sys.executable, "-m", "pytest", "tests/unit", "-q",
                                            "-p", "no:cacheprovider"], "pytest", "unit"))
    if what in ("all", "system"):
        for path in sorted(glob.glob("tests/system/test_*.py")):
            jobs.append(make_job(path, [sys.executable, "-m", "pytest", path, "-q",
                                        "-p", "no:cacheprovider"], "pytest",
                                 "system/" + os.path.basename(path)))
    if what in ("all", "integration"):
        for path in suites or sorted(glob.glob("tests/integration/*.test")):
            jobs.append(make_job(path, ["rostest", path], "rostest", os.path.basename(path)))
    return jobs


def start(job: Job) -> None:
    job.home = Path(tempfile.mkdtemp(prefix="omni_test_"))
    job.log = job.home / "output.txt"
    env = dict(os.environ, ROS_HOME=str(job.home))
    with open(job.log, "wb") as out:
        job.proc = subprocess.Popen(job.argv, cwd=ROOT, env=env, stdout=out,
                                    stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                    start_new_session=True)
    job.start = time.monotonic()
    print(f"== {job.name} started ({time.strftime('%H:%M:%S')})", flush=True)


def judge(job: Job, text: str) -> bool:
    if job.kind == "rostest":
        return job.rc == 0 and "RESULT: SUCCESS" in text
    return job.rc == 0  # pytest's 5 (nothing collected) fails here too


def result_files(job: Job) -> list:
    return sorted(job.home.glob("**/test_results/**/*.xml"))


def failure_messages(job: Job) -> list:
    lines = []
    for path in result_files(job):
        try:
            root = ET.parse(path).getroot()
        except (ET.ParseError, OSError) as err:
            lines.append(f"{job.name}: cannot read {path}: {err}")
            continue
        for case in root.iter("testcase"):
            for kind in ("failure", "error"):
                for el in case.findall(kind):
                    text = (el.get("message") or el.text or "").strip()
                    if len(text) > MESSAGE_LIMIT:
                        text = text[:MESSAGE_LIMIT] + " ..."
                    lines.append(f"{job.name}: {case.get('name')} {kind.upper()}: {text}")
    return lines


def report(job: Job, text: str) -> str:
    """What a failed job printed: the tail of its output, its result files, its nodes' logs."""
    parts = [f"==== {job.name} FAILED (rc={job.rc})"]
    lines = text.splitlines()
    parts += lines[-60:] if job.kind == "rostest" else lines
    for path in result_files(job):
        parts += [f"---- {path}", path.read_text(errors="replace")[:6000]]
    for path in sorted(job.home.glob("log/**/*.log"))[:20]:
        parts += [f"---- tail of {path}"]
        parts += path.read_text(errors="replace").splitlines()[-30:]
    return "\n".join(parts)


def summary_lines(job: Job, text: str) -> list:
    if job.kind == "rostest":
        keys = ("RESULT", "FAILURES", "ERRORS", "[FAILURE]", "[ERROR]")
        return [line for line in text.splitlines() if any(k in line for k in keys)]
    return text.splitlines()[-15:] if job.kind == "pytest" else text.splitlines()[-30:]


def finish(job: Job, rusage) -> tuple:
    job.wall_s = time.monotonic() - job.start
    job.cpu_s = rusage.ru_utime + rusage.ru_stime
    text = job.log.read_text(errors="replace")
    job.passed = judge(job, text)
    verdict = "passed" if job.passed else f"FAILED (rc={job.rc})"
    block = [f"== {job.name}"] + summary_lines(job, text)
    block.append(f"-- {job.name} {verdict} in {job.wall_s:.0f} s "
                 f"(CPU {job.cpu_s:.0f} s, {job.cpu_s / max(job.wall_s, 1e-9):.2f} cores)")
    failed_report = "" if job.passed else report(job, text)
    if failed_report:
        block.append(failed_report)
    print("\n".join(block), flush=True)
    messages = [] if job.passed else failure_messages(job)
    shutil.rmtree(job.home, ignore_errors=True)
    return failed_report, messages


def stop_all(running: list) -> None:
    for job in running:
        try:
            os.killpg(job.proc.pid, signal.SIGINT)
        except ProcessLookupError:
            pass
    deadline = time.monotonic() + 10.0
    for job in running:
        try:
            job.proc.wait(timeout=max(0.0, deadline - time.monotonic()))
        except subprocess.TimeoutExpired:
            pass
        try:
            os.killpg(job.proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        shutil.rmtree(job.home, ignore_errors=True)


def pick(pending: list, running: list, capacity: float) -> Job:
    """The first pending job (largest first) whose cores fit beside the running ones (any job
    on an idle machine; one at a time on one core). At most one job more than the cores runs
    at a time: each rostest starts a dozen processes at once, and their start-up bursts are
    not in a job's average."""
    if running and (capacity <= 1.0 or len(running) >= capacity + 1):
        return None
    busy = sum(job.cores for job in running)
    for job in pending:
        if not running or busy + job.cores <= OVERSUBSCRIPTION * capacity + 1e-9:
            return job
    return None


def wait_any(running: list) -> tuple:
    while True:
        try:
            pid, status, rusage = os.wait4(-1, 0)
        except ChildProcessError:
            raise RuntimeError("no child left while jobs were running") from None
        for job in running:
            if job.proc.pid == pid:
                job.proc.returncode = os.waitstatus_to_exitcode(status)
                job.rc = job.proc.returncode
                return job, rusage


def run(jobs: list, capacity: float) -> int:
    pending = sorted(jobs, key=lambda j: -j.expected_s * j.cores)
    running, failed, reports, messages = [], [], [], []
    t0 = time.monotonic()

    def interrupted(signum, _frame):
        stop_all(running)
        sys.exit(130)

    signal.signal(signal.SIGINT, interrupted)
    signal.signal(signal.SIGTERM, interrupted)
    print(f"== {len(jobs)} jobs on {capacity:g} cores", flush=True)
    while pending or running:
        job = pick(pending, running, capacity)
        if job is not None:
            pending.remove(job)
            start(job)
            running.append(job)
            continue
        done, rusage = wait_any(running)
        running.remove(done)
        failed_report, failed_messages = finish(done, rusage)
        if not done.passed:
            failed.append(done.name)
            reports.append(failed_report)
            messages += failed_messages
    print(f"== {len(jobs) - len(failed)} of {len(jobs)} jobs passed in "
          f"{time.monotonic() - t0:.0f} s")
    if failed:
        # A CI log is often read from its tail: what failed is repeated there, shortest last.
        print("== what the failed jobs printed (repeated)")
        print("\n".join(reports))
        if messages:
            print("== failed test cases")
            print("\n".join(messages))
        print("FAILED: " + " ".join(failed))
        return 1
    print("all tests passed")
    return 0


def machine_cores() -> int:
    """The cores this process may use: its CPU affinity, capped by a cgroup v2 CPU quota (a CI
    container may see more cores than it is given)."""
    cores = len(os.sched_getaffinity(0))
    try:
        quota, period = Path("/sys/fs/cgroup/cpu.max").read_text().split()[:2]
        if quota != "max":
            cores = min(cores, max(1, math.ceil(int(quota) / int(period))))
    except (OSError, ValueError):
        pass
    return cores


def main(argv: list) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-j", "--jobs", type=float,
                        default=float(os.environ.get("TEST_JOBS") or machine_cores()),
                        help="cores the jobs may keep busy together (default: the cores this "
                             "process may run on)")
    parser.add_argument("what", nargs="?", default="all",
                        choices=["all", "unit", "system", "integration", "lint"])
    parser.add_argument("suites", nargs="*", help="rostest files (default: every suite)")
    args = parser.parse_args(argv[1:])
    if args.jobs <= 0:
        parser.error(f"-j must be > 0 (got {args.jobs:g})")
    missing = [s for s in args.suites if not os.path.isfile(s)]
    if missing:
        print("no such suite: " + " ".join(missing))
        return 1
    jobs = collect(args.what, args.suites)
    if not jobs:
        print(f"no test job for '{args.what}'")
        return 1
    return run(jobs, args.jobs)


if __name__ == "__main__":
    sys.exit(main(sys.argv))
