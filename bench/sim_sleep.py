"""What sleeping threads cost a node on simulated time: rospy's sleep against omni_common's.

One process, no master: a clock thread sets the simulated time as rospy's /clock callback does
(``rospy.impl.simtime._set_rostime``) at ``--clock-rate`` Hz, at real time, while N threads
run ``rospy.Rate(--loop-rate).sleep()`` loops (what every ``rospy.Timer`` does). For each N,
rospy's own sleep (every thread woken on every tick) and omni_common.sim_sleep_ros (woken at its
deadline) run one after the other for ``--seconds`` of wall time each. Prints, per run, the
process's CPU in cores (all threads, from ``time.process_time``), the loops' wakes per second
and how late each loop woke after its deadline in simulated time (mean and max, ms), then one
JSON line with the ratios.
    .venv/bin/python bench/sim_sleep.py [--seconds 10] [--sleepers 1 4 8]
"""
from __future__ import annotations

import argparse
import json
import threading
import time

import rospy
import rospy.impl.simtime
import rospy.rostime

from omni_common import sim_sleep_ros


def run_case(sleepers: int, seconds: float, clock_rate: float, loop_rate: float,
             ours: bool) -> dict:
    (sim_sleep_ros.install if ours else sim_sleep_ros.uninstall)()
    sim = 1000 * 10**9  # [ns], stepped in integers as /clock's stamps are
    rospy.impl.simtime._set_rostime(rospy.Time(nsecs=sim))
    stop = threading.Event()
    late, wakes = [], [0]
    lock = threading.Lock()

    def loop():
        rate = rospy.Rate(loop_rate)
        while not stop.is_set():
            due = rate.last_time + rate.sleep_dur
            rate.sleep()
            now = rospy.rostime.get_rostime()
            with lock:
                wakes[0] += 1
                late.append((now - due).to_sec())

    threads = [threading.Thread(target=loop, daemon=True) for _ in range(sleepers)]
    for t in threads:
        t.start()
    time.sleep(0.2)
    with lock:
        late.clear()
        wakes[0] = 0
    cpu0, wall0 = time.process_time(), time.monotonic()
    tick, tick_ns = 1.0 / clock_rate, round(1e9 / clock_rate)
    while time.monotonic() - wall0 < seconds:
        sim += tick_ns
        rospy.impl.simtime._set_rostime(rospy.Time(nsecs=sim))
        time.sleep(tick)
    cpu, wall = time.process_time() - cpu0, time.monotonic() - wall0
    stop.set()
    for _ in range(int(2 * clock_rate / loop_rate) + 2):  # let the loops see the stop
        sim += tick_ns
        rospy.impl.simtime._set_rostime(rospy.Time(nsecs=sim))
        time.sleep(tick / 4)
    for t in threads:
        t.join(2.0)
    with lock:
        lat = sorted(late)
    return {'sleep': 'omni_common' if ours else 'rospy', 'sleepers': sleepers,
            'cores': round(cpu / wall, 4),
            'loop_wakes_per_s': round(len(lat) / wall, 1),
            'late_ms_mean': round(1e3 * sum(lat) / max(len(lat), 1), 2),
            'late_ms_max': round(1e3 * (lat[-1] if lat else 0.0), 2)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--seconds', type=float, default=10.0, help='[s] wall, per run')
    ap.add_argument('--sleepers', type=int, nargs='+', default=[1, 4, 8])
    ap.add_argument('--clock-rate', type=float, default=50.0, help='[Hz] of /clock')
    ap.add_argument('--loop-rate', type=float, default=10.0, help='[Hz] of each loop')
    ns = ap.parse_args(argv)
    rospy.rostime.set_rostime_initialized(True)
    results, ratios = [], {}
    for n in ns.sleepers:
        pair = []
        for ours in (False, True):
            r = run_case(n, ns.seconds, ns.clock_rate, ns.loop_rate, ours)
            print(f"{r['sleep']:12s} {n:2d} sleepers: {r['cores']:.4f} cores, "
                  f"{r['loop_wakes_per_s']:.1f} loop wakes/s, late {r['late_ms_mean']:.2f} ms "
                  f"mean, {r['late_ms_max']:.2f} max", flush=True)
            pair.append(r)
        results += pair
        ratios[str(n)] = round(pair[1]['cores'] / max(pair[0]['cores'], 1e-9), 3)
    sim_sleep_ros.uninstall()
    print(json.dumps({'clock_rate_hz': ns.clock_rate, 'loop_rate_hz': ns.loop_rate,
                      'runs': results, 'cores_ratio_ours_to_rospy': ratios}))
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
