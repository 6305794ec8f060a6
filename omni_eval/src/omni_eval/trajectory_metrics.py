"""A trajectory against the ground truth: the relative-motion metric of Kuemmerle et al. 2009
("On measuring the accuracy of SLAM"), and the RMSE of positions at the same times.

For each ground-truth relation (t1, t2, x, y, yaw): the estimate is pose(t1)^-1 * pose(t2) from the
trajectory; translational error |t_ref - t_est| [m], rotational |wrap(yaw_ref - yaw_est)| [deg];
mean and std over all relations. Trajectory poses are looked up by exact timestamp (within 1 ms).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from omni_common.se2 import relative, wrap_angle

STAMP_TOLERANCE = 1e-3  # [s]


def read_trajectory(path) -> tuple[np.ndarray, np.ndarray]:
    """``timestamp x y theta`` lines -> stamps (M,), poses (M, 3)."""
    a = _table(path, 4)
    return a[:, 0], a[:, 1:4]


def read_relations(path) -> np.ndarray:
    """``t1 t2 x y z roll pitch yaw`` lines -> (K, 8)."""
    return _table(path, 8)


def _table(path, columns: int) -> np.ndarray:
    path = Path(path)
    try:
        a = np.loadtxt(path, ndmin=2, usecols=range(columns), comments="#")
    except (OSError, ValueError) as e:
        raise ValueError(f"{path}: cannot read {columns} numeric columns: {e}") from e
    if a.shape[0] == 0:
        raise ValueError(f"{path}: no data lines")
    return a


def relation_errors(stamps: np.ndarray, poses: np.ndarray, relations: np.ndarray):
    """Translational [m] and rotational [deg] error of every relation: (K,), (K,)."""
    order = np.argsort(stamps)
    stamps, poses = stamps[order], poses[order]
    i1, i2 = _lookup(stamps, relations[:, 0]), _lookup(stamps, relations[:, 1])
    est = relative(poses[i1], poses[i2])
    trans = np.hypot(relations[:, 2] - est[:, 0], relations[:, 3] - est[:, 1])
    rot = np.degrees(np.abs(wrap_angle(relations[:, 7] - est[:, 2])))
    return trans, rot


def _lookup(stamps: np.ndarray, t: np.ndarray) -> np.ndarray:
    j = np.clip(np.searchsorted(stamps, t), 1, len(stamps) - 1)
    j = np.where(np.abs(stamps[j - 1] - t) < np.abs(stamps[j] - t), j - 1, j)
    bad = np.abs(stamps[j] - t) > STAMP_TOLERANCE
    if bad.any():
        raise ValueError(f"{int(bad.sum())} relation stamps have no trajectory pose, "
                         f"e.g. {t[bad][0]:.6f}")
    return j


def metric(stamps: np.ndarray, poses: np.ndarray, relations: np.ndarray) -> dict:
    trans, rot = relation_errors(stamps, poses, relations)
    return {"relations": int(len(trans)), "trans_mean": float(trans.mean()),
            "trans_std": float(trans.std()), "rot_mean": float(rot.mean()),
            "rot_std": float(rot.std())}


def trajectory_rmse(estimate: np.ndarray, truth: np.ndarray) -> float:
    """RMSE [m] of positions (K, 2+) against the truth at the same times."""
    e = np.asarray(estimate)[:, :2] - np.asarray(truth)[:, :2]
    return float(np.sqrt(np.mean(np.sum(e ** 2, axis=1))))
