#!/usr/bin/env python3
"""The SLAM development suite: every log under ../shared/data/, slam_replay's defaults, scored.

Prints one JSON line per log (``name, level, trans_mean [m], trans_max [m], rot_mean [deg],
realtime_factor, updates`` and more: relations, loop relations, raw odometry's trans_mean,
ms_per_scan, wall_s, data_s) and a summary line (``"summary": true``) that checks the targets
of issue 11. Progress (log k of n, elapsed, ETA) goes to stderr. Runs every log with the same
defaults (``omni_slam.replay.REPLAY_PARAMS``); only what ``omni_slam.io.sensor`` derives from a
log's own laser differs between logs (printed in stats.json with ``--out``).

The logs:

- ``radish/intel.clf`` with its published relations ``intel.relations`` (level ``raw``: the
  log's own odometry);
- ``radish/fr-clinic.clf`` (raw, no relations: level ``raw``, scored by nothing but speed; its
  map is written with ``--out``);
- ``carmen-corrected/*.log.gz``: ten buildings whose laser poses are corrected (ground truth),
  each at two levels of odometry made from the true increments by
  :func:`omni_eval.log_truth.corrupt_odometry` (the noise model is documented there):
  ``mild`` (:data:`omni_eval.log_truth.MILD`, a calibrated base: 0.5 % scale errors, heading
  drift 0.05 deg/m, noise 1 cm per sqrt(m), 0.5 deg per sqrt(rad) and 0.1 deg per sqrt(m)) and
  ``hard`` (:data:`omni_eval.log_truth.HARD`, an uncalibrated base: 3 % scale errors, heading
  drift 0.25 deg/m, i.e. about 4.5 deg a minute at 0.3 m/s, noise 3 cm per sqrt(m), 2 deg per
  sqrt(rad) and 0.5 deg per sqrt(m); its raw-odometry score is metres). The seed of a log's
  odometry is crc32("<name>:<level>") + ``--seed``.
  Relations (:func:`omni_eval.log_truth.make_relations`, seeded by crc32(name) + ``--seed``):
  every reading with the next one, plus pairs far apart in time that see the same place (at
  least 20 m driven between them, at most 2 m apart, at least half of the later scan's
  endpoints within 0.2 m of the earlier one's, both at the true poses; one partner per later
  reading, at most as many such pairs as close ones).
  These logs keep only the scans the original mapping used (one every 1.6 to 4.9 s). Four
  (belgioioso, freiburg-campus, infinite-corridor, orebro) have unusable timestamps (constant,
  zero or wrapped: fewer than 95 % of them increase): they are replayed in line order with the
  reading's index as its time, and have no realtime factor; their speed is ``ms_per_scan``,
  judged against the shortest mean scan interval of the timed logs (10x real time there).

Targets (issue 11): Intel at most 0.0229 m (Cartographer's published figure); every corrected
log at most 0.05 m at ``mild`` and 0.10 m at ``hard``; no log's worst relation above 1 m; every
log at least 10x real time (30 particles).

Usage: ``python bench/slam_suite.py [--logs NAME,..] [--levels mild,hard] [--seed S]
[--particles N] [--out DIR] [--write-logs DIR]``. ``--out`` writes slam_replay's outputs per
log (map, trajectory.png, stats.json) to DIR/<name>-<level>/; ``--write-logs`` writes each
corrected log with its made odometry (CARMEN, for ``slam_replay``) and its relations (for
``slam_eval``) to DIR. Takes about 25 minutes on this 2-core machine; run it under
``flock /work/heavy.lock``.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
import zlib
from pathlib import Path

import numpy as np

from omni_eval.log_truth import LEVELS, corrupt_odometry, make_relations
from omni_eval.trajectory_metrics import read_relations, relation_errors
from omni_slam.io.carmen import read_carmen
from omni_slam.replay import REPLAY_PARAMS, replay, write_outputs

DATA = Path(__file__).resolve().parents[2] / "shared" / "data"
INTEL_TARGET = 0.0229     # [m] Cartographer on intel.relations (Hess et al. 2016)
TARGETS = {"mild": 0.05, "hard": 0.10}  # [m] mean translational error, corrected logs
WORST_TARGET = 1.0        # [m] no relation worse
REALTIME_TARGET = 10.0    # [-] data time / wall time
USABLE_STAMPS = 0.95      # [-] share of increasing timestamps for a log's time to count


@dataclasses.dataclass
class Case:
    name: str
    level: str
    readings: list
    relations: np.ndarray | None
    timed: bool              # the stamps are the log's own
    raw: np.ndarray | None = None   # the odometry given, for its own score


def corrected_case(path: Path, level: str, seed: int) -> Case:
    name = path.name.replace("-corrected.log.gz", "")
    lasers, _ = read_carmen(path)
    truth = np.array([r.odom for r in lasers])
    stamps = np.array([r.stamp for r in lasers])
    timed = bool(np.mean(np.diff(stamps) > 0) >= USABLE_STAMPS
                 and len(np.unique(stamps)) == len(stamps))
    if not timed:
        stamps = np.arange(len(lasers), dtype=np.float64)
    rng = np.random.default_rng(zlib.crc32(name.encode()) + seed)
    relations = make_relations(stamps, truth, lasers[0].angles, [r.ranges for r in lasers], rng)
    odom_rng = np.random.default_rng(zlib.crc32(f"{name}:{level}".encode()) + seed)
    odom = corrupt_odometry(truth, LEVELS[level], odom_rng)
    readings = [dataclasses.replace(r, stamp=float(t), odom=o)
                for r, t, o in zip(lasers, stamps, odom, strict=True)]
    return Case(name, level, readings, relations, timed, odom)


def radish_cases() -> list[Case]:
    cases = []
    intel = DATA / "radish" / "intel.clf"
    if intel.exists():
        lasers, _ = read_carmen(intel)
        cases.append(Case("intel-radish", "raw", lasers,
                          read_relations(DATA / "radish" / "intel.relations"), True,
                          np.array([r.odom for r in lasers])))
    clinic = DATA / "radish" / "fr-clinic.clf"
    if clinic.exists():
        cases.append(Case("fr-clinic", "raw", read_carmen(clinic)[0], None, True))
    return cases


def score(case: Case, params, out: Path | None) -> dict:
    result = replay(case.readings, params)
    s = result.stats
    row = {"name": case.name, "level": case.level, "scans": s["readings"],
           "updates": s["updates"], "wall_s": round(s["wall_s"], 1),
           "ms_per_scan": round(1000.0 * s["wall_s"] / s["readings"], 1),
           "data_s": round(s["data_s"], 1) if case.timed else None,
           "realtime_factor": (round(s["data_s"] / s["wall_s"], 1) if case.timed else None)}
    if case.relations is not None:
        trans, rot = relation_errors(result.stamps, result.poses, case.relations)
        row.update(trans_mean=round(float(trans.mean()), 4), trans_max=round(float(trans.max()), 3),
                   rot_mean=round(float(rot.mean()), 3), relations=len(trans))
        if case.raw is not None:
            raw, _ = relation_errors(result.stamps, case.raw, case.relations)
            row["raw_odometry_trans_mean"] = round(float(raw.mean()), 3)
    if out is not None:
        write_outputs(result, out / f"{case.name}-{case.level}")
    return row


def summary(rows: list[dict]) -> dict:
    timed = [r for r in rows if r["realtime_factor"] is not None and r["level"] != "raw"]
    interval = min((r["data_s"] / r["scans"] for r in timed), default=None)
    fails = []
    for r in rows:
        key = f"{r['name']}/{r['level']}"
        target = INTEL_TARGET if r["name"] == "intel-radish" else TARGETS.get(r["level"])
        if target is not None and r.get("trans_mean", 0.0) > target:
            fails.append(f"{key} trans_mean {r['trans_mean']} > {target}")
        if r.get("trans_max", 0.0) > WORST_TARGET:
            fails.append(f"{key} trans_max {r['trans_max']} > {WORST_TARGET}")
        if r["realtime_factor"] is not None and r["realtime_factor"] < REALTIME_TARGET:
            fails.append(f"{key} realtime_factor {r['realtime_factor']} < {REALTIME_TARGET}")
        if (r["realtime_factor"] is None and interval is not None
                and r["ms_per_scan"] > 1000.0 * interval / REALTIME_TARGET):
            fails.append(f"{key} ms_per_scan {r['ms_per_scan']} > "
                         f"{1000.0 * interval / REALTIME_TARGET:.0f}")
    def mean_of(level):
        v = [r["trans_mean"] for r in rows if r["level"] == level and "trans_mean" in r]
        return round(float(np.mean(v)), 4) if v else None
    return {"summary": True, "logs": len(rows), "pass": not fails, "failures": fails,
            "mild_trans_mean_avg": mean_of("mild"), "hard_trans_mean_avg": mean_of("hard"),
            "worst_relation": max((r.get("trans_max", 0.0) for r in rows), default=None),
            "slowest_realtime_factor": min((r["realtime_factor"] for r in rows
                                            if r["realtime_factor"] is not None), default=None),
            "shortest_scan_interval_s": round(interval, 2) if interval else None,
            "wall_s": round(sum(r["wall_s"] for r in rows), 1)}


def write_case(case: Case, out: Path) -> None:
    """The case as a CARMEN log (FLASER with the made odometry) and a relations file."""
    out.mkdir(parents=True, exist_ok=True)
    stem = f"{case.name}-{case.level}"
    with (out / f"{stem}.log").open("w") as f:
        for r in case.readings:
            pose = " ".join(f"{v:.6f}" for v in r.odom)
            ranges = " ".join(f"{v:.3f}" for v in r.ranges)
            f.write(f"FLASER {len(r.ranges)} {ranges} {pose} {pose} {r.stamp:.6f} suite "
                    f"{r.stamp:.6f}\n")
    np.savetxt(out / f"{stem}.relations", case.relations, fmt="%.6f")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--logs", help="comma-separated names (default: all)")
    ap.add_argument("--levels", default="mild,hard")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--particles", type=int, default=REPLAY_PARAMS.filter.particles)
    ap.add_argument("--out", type=Path)
    ap.add_argument("--write-logs", type=Path)
    ns = ap.parse_args()
    wanted = set(ns.logs.split(",")) if ns.logs else None
    params = REPLAY_PARAMS.replace(particles=ns.particles, seed=ns.seed)
    plan = [("radish", c) for c in radish_cases() if not wanted or c.name in wanted]
    for path in sorted((DATA / "carmen-corrected").glob("*-corrected.log.gz")):
        name = path.name.replace("-corrected.log.gz", "")
        if not wanted or name in wanted:
            plan += [(path, level) for level in ns.levels.split(",")]
    rows, t0 = [], time.monotonic()
    sizes = [len(p[1].readings) if p[0] == "radish" else None for p in plan]
    for k, (source, item) in enumerate(plan):
        case = item if source == "radish" else corrected_case(source, item, ns.seed)
        sizes[k] = len(case.readings)
        done = sum(len(c) for c in [range(s) for s in sizes[:k] if s])
        elapsed = time.monotonic() - t0
        left = sum(s or 1000 for s in sizes[k:])
        eta = f"{elapsed / done * left / 60:.0f} min" if done else "?"
        print(f"[{k + 1}/{len(plan)}] {case.name} {case.level}: {len(case.readings)} scans "
              f"(elapsed {elapsed / 60:.1f} min, ETA {eta})", file=sys.stderr, flush=True)
        if ns.write_logs and case.relations is not None and case.level != "raw":
            write_case(case, ns.write_logs)
        row = score(case, params, ns.out)
        rows.append(row)
        print(json.dumps(row), flush=True)
    result = summary(rows)
    print(json.dumps(result), flush=True)
    return 0 if result["pass"] else 1


if __name__ == "__main__":
    sys.exit(main())
