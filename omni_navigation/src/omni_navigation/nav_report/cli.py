"""rosrun omni_navigation nav_report BAG [--png FILE] [--odom TOPIC] [--scan TOPIC]: what a
recorded navigation run did: path length and speed, the distance to the nearest obstacle over
time (the smallest valid scan range), every goal with its end (SUCCEEDED, ABORTED with
move_base's reason, ...) and every recovery.

Topics read (each optional): /odom (nav_msgs/Odometry), /scan (sensor_msgs/LaserScan),
/move_base/goal, /move_base/result, /move_base/status (the move_base action),
/move_base/recovery_status (move_base_msgs/RecoveryStatus) and /rosout (move_base's recovery
log lines, used when the bag has no recovery_status). Record them with
    rosbag record -O run.bag /odom /scan /move_base/goal /move_base/result /move_base/status
        /move_base/recovery_status /rosout
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from omni_navigation.nav_report.analysis import analyse, format_report


def arg_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="nav_report", description=__doc__.split("\n\n")[0],
                                 epilog="\n\n".join(__doc__.split("\n\n")[1:]),
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("bag")
    ap.add_argument("--png", help="the figure (default: BAG with .png)")
    ap.add_argument("--no-png", action="store_true", help="print only")
    ap.add_argument("--odom", default="/odom", help="nav_msgs/Odometry topic (default /odom)")
    ap.add_argument("--scan", default="/scan", help="sensor_msgs/LaserScan topic")
    ap.add_argument("--move-base", default="/move_base", help="move_base's namespace")
    return ap


def main(argv=None) -> int:
    ns = arg_parser().parse_args(argv)
    from omni_navigation.nav_report.bag_ros import read_bag
    mb = ns.move_base.rstrip("/")
    topics = {"odom": ns.odom, "scan": ns.scan, "goal": f"{mb}/goal",
              "result": f"{mb}/result", "status": f"{mb}/status",
              "recovery": f"{mb}/recovery_status"}
    try:
        odom, scans, goals, recs, log_recs = read_bag(ns.bag, topics)
    except Exception as err:  # noqa: BLE001 - rosbag's errors have no common base
        print(f"nav_report: cannot read {ns.bag}: {err}", file=sys.stderr)
        return 1
    report = analyse(odom, scans, goals, recs, log_recs)
    print(format_report(report))
    if not ns.no_png:
        from omni_navigation.nav_report.figure import draw
        png = ns.png or str(Path(ns.bag).with_suffix(".png"))
        draw(png, report, odom, scans)
        print(f"figure: {png}")
    return 0
