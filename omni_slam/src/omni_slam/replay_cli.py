"""Command-line tool ``slam_replay`` (no ROS master needed; ``slam_eval`` is omni_eval's).

``rosrun omni_slam slam_replay LOG --out DIR [--particles N] [--seed S] [--params YAML]
[--no-progress] [--wheel-odometry] [--scan-topic T] [--odom-topic T] [--odom-frame F] [--since T]
[--until T]``
    LOG is a CARMEN log (FLASER / ROBOTLASER1 / ODOM, plain or ``.gz``) or a rosbag (``.bag``);
    writes
    DIR/trajectory.txt, DIR/map.pgm, DIR/map.yaml, DIR/map.png, DIR/trajectory.png (the map with
    the trajectory drawn in red) and DIR/stats.json.
    --wheel-odometry: the filter works on the log's odometry, without the scan-matched odometry
    front end (:mod:`omni_slam.frontend.scan_odometry`). --params: the parameters of a
    slam_gmapping YAML
    file (e.g. ``omni_slam/config/gmapping_omni.yaml``) instead of slam_replay's defaults, taken
    as the live node takes them (lskip as given, maxRange / maxUrange from the scans' range_max,
    no beam dropped as dead), so a rosbag of a mapping run replays as the live node mapped it
    (same parameters, same --seed).
Exit status: 0 ok, 1 unreadable input or output (the message names the file and the cause), 2 bad
arguments. Other CARMEN message types are skipped and counted in stats.json; a cut-off last line
is skipped with a warning.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import yaml

from omni_slam.io.carmen import LogFormatError, read_carmen_log
from omni_slam.params import GMappingParams, from_mapping
from omni_slam.replay import REPLAY_PARAMS, replay, write_outputs


def read_log(path: Path, odom_frame: str = "odom", scan_topic: str | None = None,
             odom_topic: str | None = None) -> tuple[list, dict]:
    """(readings, what the reader noted: skipped message types, a truncated last line)."""
    if path.suffix == ".bag":
        from omni_slam.io.bagfile_ros import read_rosbag
        return read_rosbag(path, scan_topic, odom_topic, odom_frame=odom_frame), {}
    log = read_carmen_log(path)
    if not log.lasers:
        found = ", ".join(f"{k} x{v}" for k, v in log.skipped.most_common(5)) or "nothing"
        raise LogFormatError(f"{path}: no FLASER or ROBOTLASER1 line (found {found})")
    notes = {"skipped": dict(log.skipped)}
    if log.truncated:
        notes["truncated"] = log.truncated
    return log.lasers, notes


def stamped_between(readings: list, since: float | None, until: float | None,
                    log: Path) -> list:
    """The readings from the first one stamped at or after ``since`` [s] up to the first one
    after that stamped after ``until`` [s] (log order: a log's stamps may go back; None: no
    bound); none of them an error naming the log's first and last stamps."""
    out = readings
    if since is not None:
        start = next((k for k, r in enumerate(out) if r.stamp >= since), len(out))
        out = out[start:]
    if until is not None:
        stop = next((k for k, r in enumerate(out) if r.stamp > until), len(out))
        out = out[:stop]
    if readings and not out:
        bounds = " and ".join(b for b in (since is not None and f"at or after --since {since}",
                                          until is not None and f"at or before --until {until}")
                              if b)
        raise ValueError(f"{log}: no reading stamped {bounds} (the log's are stamped "
                         f"{readings[0].stamp} to {readings[-1].stamp})")
    return out


def replay_params(ns) -> GMappingParams:
    """slam_replay's defaults, or those of a --params file, with the command line's overrides."""
    base = REPLAY_PARAMS
    if ns.params is not None:
        values = yaml.safe_load(ns.params.read_text()) or {}
        if not isinstance(values, dict):
            raise ValueError(f"{ns.params}: not a mapping of parameter names to values")
        base = from_mapping(values)
    over = {k: v for k, v in (("particles", ns.particles), ("seed", ns.seed)) if v is not None}
    if ns.wheel_odometry:
        over["frontend"] = False
    return base.replace(**over).validate()


def replay_main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="slam_replay", description=__doc__.splitlines()[0])
    ap.add_argument("log", type=Path)
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--particles", type=int, help=f"default {REPLAY_PARAMS.filter.particles}")
    ap.add_argument("--seed", type=int, help=f"default {REPLAY_PARAMS.filter.seed}")
    ap.add_argument("--params", type=Path, help="a YAML file of slam_gmapping parameters (ROS "
                    "names): replay with those and slam_gmapping's defaults for the rest, as the "
                    "live node would, instead of slam_replay's defaults")
    ap.add_argument("--no-progress", action="store_true")
    ap.add_argument("--scan-topic", help="rosbag: the LaserScan topic (default: the first)")
    ap.add_argument("--odom-topic", help="rosbag: the nav_msgs/Odometry topic (default: /odom, "
                    "else the only one; none: the pose from tf)")
    ap.add_argument("--odom-frame", default="odom", help="rosbag: odometry frame of the tf path")
    ap.add_argument("--wheel-odometry", action="store_true",
                    help="no scan-matched odometry front end: the log's odometry as it is")
    ap.add_argument("--until", type=float, metavar="T", help="replay the readings stamped up "
                    "to T [s] only (e.g. a live map's header.stamp: the map the node had then)")
    ap.add_argument("--since", type=float, metavar="T", help="replay the readings from the "
                    "first one stamped at or after T [s] (e.g. the stamp of a live node's first "
                    "map: where it started)")
    ns = ap.parse_args(argv)
    try:
        params = replay_params(ns)
    except (ValueError, OSError, yaml.YAMLError) as e:
        ap.error(str(e))
    try:
        readings, notes = read_log(ns.log, ns.odom_frame, ns.scan_topic, ns.odom_topic)
        for note in notes.get("truncated", "").splitlines():
            print(f"slam_replay: warning: skipped the cut-off last line: {note}", file=sys.stderr)
        readings = stamped_between(readings, ns.since, ns.until, ns.log)
        result = replay(readings, params, progress=not ns.no_progress,
                        as_node=ns.params is not None)
        result.stats["log"] = {"path": str(ns.log), **notes}
        out = write_outputs(result, ns.out)
    except (ValueError, OSError) as e:  # LogFormatError is a ValueError
        print(f"slam_replay: {ns.log}: {e}" if str(ns.log) not in str(e)
              else f"slam_replay: {e}", file=sys.stderr)
        return 1
    s = result.stats
    print(f"slam_replay: {s['readings']} readings, {s['updates']} updates, "
          f"{s['wall_s']:.1f} s for {s['data_s']:.1f} s of data -> {out}")
    return 0
