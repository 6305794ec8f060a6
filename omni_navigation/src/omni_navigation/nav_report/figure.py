"""nav_report's figure: the path (goals, recoveries and aborts marked), the speed and the
distance to the nearest obstacle over time (recoveries and aborts as vertical lines)."""
from __future__ import annotations

import numpy as np

from omni_navigation.nav_report.analysis import Odometry, Report, Scans


def draw(png: str, report: Report, odom: Odometry, scans: Scans) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (ax_path, ax_speed, ax_near) = plt.subplots(
        1, 3, figsize=(15, 4.5), gridspec_kw={"width_ratios": [1.2, 1, 1]})
    ax_path.plot(odom.xy[:, 0], odom.xy[:, 1], lw=0.8, label="path (odometry frame)")
    targets = np.array([g.target for g in report.goals if g.target]).reshape(-1, 2)
    ax_path.plot(targets[:, 0], targets[:, 1], "g*", ms=9, label="goals")
    for a in report.aborts:
        if a.target:
            ax_path.plot(*a.target, "rx", ms=10, mew=2)
    for r in report.recoveries:
        k = int(np.searchsorted(odom.t, r.t).clip(0, max(len(odom.t) - 1, 0)))
        if len(odom.t):
            ax_path.plot(*odom.xy[k], "o", color="orange", ms=6)
    ax_path.set_aspect("equal")
    ax_path.set_xlabel("x [m]")
    ax_path.set_ylabel("y [m]")
    ax_path.legend(fontsize=7, loc="best")
    ax_path.set_title("path; x: aborted goal, o: recovery", fontsize=9)
    t0 = min([a.min() for a in (odom.t, scans.t) if len(a)], default=0.0)
    ax_speed.plot(odom.t - t0, report.speed, lw=0.7)
    ax_speed.set_xlabel("t [s]")
    ax_speed.set_ylabel("speed [m/s]")
    ax_near.plot(scans.t - t0, scans.min_range, lw=0.7)
    ax_near.set_xlabel("t [s]")
    ax_near.set_ylabel("nearest scan return [m]")
    for ax in (ax_speed, ax_near):
        for r in report.recoveries:
            ax.axvline(r.t - t0, color="orange", lw=0.8)
        for a in report.aborts:
            if a.ended is not None:
                ax.axvline(a.ended - t0, color="red", lw=1.0)
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    plt.close(fig)
