"""KLD-sampling particle filter with augmented-MCL recovery, as ROS amcl's ``pf`` library.

Particles are (N, 3) poses (x [m], y [m], theta [rad]) in the map frame with normalised weights.

- Sensor update (``update_weights``): weights *= exp(log factor), normalised; the average raw
  weight drives the slow / fast averages of augmented MCL (Probabilistic Robotics table 8.3).
- Resampling (``resample``): with probability max(0, 1 - w_fast / w_slow) a new particle is a
  random free-space pose, otherwise a draw from the old set. Draws are a systematic
  (low-variance, :mod:`omni_common.resample`) sample of max_particles in random order; the new
  set is the shortest prefix whose size exceeds the KLD bound for the number of histogram bins
  it occupies (Fox 2003; bins of 0.5 m x 0.5 m x 10 deg, ROS's). The set size thus adapts
  between min and max_particles.
- Clusters (``clusters``): occupied bins joined when they touch (26-neighbourhood, heading bins
  wrapping at +-pi); each cluster's weight, weighted mean (circular in theta) and covariance.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
from scipy.ndimage import label
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from omni_common.resample import effective_sample_size, systematic_resample
from omni_common.se2 import wrap_angle

BIN_SIZE = (0.5, 0.5, np.deg2rad(10.0))  # [m, m, rad] ROS amcl's kd-tree histogram cells
_N_THETA_BINS = 36


def kld_limit(k: int, kld_err: float, kld_z: float, min_particles: int,
              max_particles: int) -> int:
    """Particles needed for k occupied bins (Wilson-Hilferty form of the chi-square quantile).

    n = (k - 1) / (2 err) * (1 - 2 / (9 (k - 1)) + sqrt(2 / (9 (k - 1))) z)^3, rounded up and
    clamped to [min_particles, max_particles]. k <= 1 gives min_particles (the bound is 0 there);
    ROS returns max_particles, which makes a filter converged inside one bin jump to the maximum.
    """
    if k <= 1:
        return min_particles
    b = 2.0 / (9.0 * (k - 1))
    x = 1.0 - b + np.sqrt(b) * kld_z
    n = int(np.ceil((k - 1) / (2.0 * kld_err) * x ** 3))
    return int(min(max(n, min_particles), max_particles))


def kld_limits(k: np.ndarray, kld_err: float, kld_z: float, min_particles: int,
               max_particles: int) -> np.ndarray:
    """``kld_limit`` for an array of bin counts."""
    k = np.asarray(k, dtype=float)
    km1 = np.maximum(k - 1.0, 1.0)
    b = 2.0 / (9.0 * km1)
    n = np.ceil(km1 / (2.0 * kld_err) * (1.0 - b + np.sqrt(b) * kld_z) ** 3)
    n = np.clip(n, min_particles, max_particles)
    return np.where(k <= 1, min_particles, n).astype(np.int64)


def bin_keys(poses: np.ndarray) -> np.ndarray:
    """(N, 3) integer histogram keys of poses (ROS's floor(pose / bin size))."""
    keys = np.floor(poses / np.asarray(BIN_SIZE)).astype(np.int64)
    keys[:, 2] = np.clip(keys[:, 2], -_N_THETA_BINS // 2, _N_THETA_BINS // 2 - 1)
    return keys


def _key_codes(keys: np.ndarray) -> np.ndarray:
    """One int64 per key (for uniqueness): offsets keep every field non-negative."""
    k = keys - keys.min(axis=0)
    span = k.max(axis=0) + 1
    return (k[:, 0] * span[1] + k[:, 1]) * span[2] + k[:, 2]


@dataclass(frozen=True)
class Cluster:
    """A cluster of particles: total weight, mean (x, y, theta) and 3x3 covariance."""

    weight: float
    mean: np.ndarray
    cov: np.ndarray
    count: int


class ParticleFilter:
    """The sample set and its updates. ``random_pose`` draws n free-space poses: f(n, rng)."""

    def __init__(self, min_particles: int, max_particles: int, kld_err: float, kld_z: float,
                 rng: np.random.Generator, random_pose: Callable | None = None,
                 alpha_slow: float = 0.0, alpha_fast: float = 0.0):
        self.min_particles, self.max_particles = int(min_particles), int(max_particles)
        self.kld_err, self.kld_z = float(kld_err), float(kld_z)
        self.alpha_slow, self.alpha_fast = float(alpha_slow), float(alpha_fast)
        self.rng = rng
        self.random_pose = random_pose
        self.w_slow = 0.0
        self.w_fast = 0.0
        self.poses = np.zeros((self.max_particles, 3))
        self.weights = np.full(self.max_particles, 1.0 / self.max_particles)

    def __len__(self) -> int:
        return len(self.poses)

    # --- initialisation ---
    def init_gaussian(self, mean, cov) -> None:
        """max_particles poses from N(mean, cov) (cov 3x3 [m^2, rad^2]), equal weights."""
        mean = np.asarray(mean, dtype=float)
        poses = self.rng.multivariate_normal(mean, np.asarray(cov, dtype=float),
                                             self.max_particles, method="eigh")
        poses[:, 2] = wrap_angle(poses[:, 2])
        self._set(poses)

    def init_uniform(self) -> None:
        """max_particles poses spread over free space (global localization)."""
        if self.random_pose is None:
            raise ValueError("global localization needs a random_pose function (a map)")
        self._set(self.random_pose(self.max_particles, self.rng))

    def _set(self, poses: np.ndarray) -> None:
        self.poses = poses
        self.weights = np.full(len(poses), 1.0 / len(poses))
        self.w_slow = self.w_fast = 0.0

    # --- updates ---
    def predict(self, motion_model, old_odom, new_odom) -> None:
        self.poses = motion_model.sample(self.poses, old_odom, new_odom, self.rng)

    def update_weights(self, log_factor: np.ndarray) -> float:
        """Multiply weights by exp(log_factor) and normalise; return the average raw weight."""
        logw = np.log(np.maximum(self.weights, 1e-300)) + log_factor
        top = float(logw.max())
        w = np.exp(logw - top)
        total_scaled = float(w.sum())
        if not np.isfinite(top) or total_scaled <= 0.0:
            self.weights = np.full(len(self.poses), 1.0 / len(self.poses))
            return 0.0
        self.weights = w / total_scaled
        w_avg = float(np.exp(min(top, 700.0)) * total_scaled / len(self.poses))
        self._track_average(w_avg)
        return w_avg

    def _track_average(self, w_avg: float) -> None:
        self.w_slow = w_avg if self.w_slow == 0.0 else \
            self.w_slow + self.alpha_slow * (w_avg - self.w_slow)
        self.w_fast = w_avg if self.w_fast == 0.0 else \
            self.w_fast + self.alpha_fast * (w_avg - self.w_fast)

    def random_fraction(self) -> float:
        """Probability that a resampled particle is a random pose: max(0, 1 - w_fast/w_slow)."""
        if self.w_slow <= 0.0 or self.random_pose is None:
            return 0.0
        return max(0.0, 1.0 - self.w_fast / self.w_slow)

    def effective_sample_size(self) -> float:
        return effective_sample_size(self.weights)

    def resample(self) -> int:
        """KLD-adaptive low-variance resampling with random injection; returns the new size."""
        m = self.max_particles
        draws = self.poses[systematic_resample(self.weights, m, self.rng)]
        draws = draws[self.rng.permutation(m)]
        w_diff = self.random_fraction()
        if w_diff > 0.0:
            rand = self.rng.random(m) < w_diff
            if rand.any():
                draws[rand] = self.random_pose(int(rand.sum()), self.rng)
            self.w_slow = self.w_fast = 0.0
        n = self.kld_sample_count(draws)
        self.poses = draws[:n]
        self.weights = np.full(n, 1.0 / n)
        return n

    def kld_sample_count(self, draws: np.ndarray) -> int:
        """Size of the shortest prefix of ``draws`` whose size exceeds its KLD limit (else all)."""
        codes = _key_codes(bin_keys(draws))
        _, first = np.unique(codes, return_index=True)
        is_new = np.zeros(len(draws), dtype=np.int64)
        is_new[first] = 1
        k = np.cumsum(is_new)
        counts = np.arange(1, len(draws) + 1)
        limits = kld_limits(k, self.kld_err, self.kld_z, self.min_particles, self.max_particles)
        done = np.nonzero(counts > limits)[0]
        return int(done[0] + 1) if done.size else len(draws)

    # --- estimates ---
    def clusters(self) -> list[Cluster]:
        """Clusters of the current set, heaviest first."""
        labels = cluster_labels(bin_keys(self.poses))
        return cluster_stats(self.poses, self.weights, labels)

    def best_cluster(self) -> Cluster:
        return self.clusters()[0]


def cluster_labels(keys: np.ndarray) -> np.ndarray:
    """Cluster id (0..C-1) of each key: bins connected through their 26 neighbours."""
    lo = keys[:, :2].min(axis=0)
    ij = keys[:, :2] - lo
    t = keys[:, 2] + _N_THETA_BINS // 2  # 0..35
    shape = (int(ij[:, 0].max()) + 1, int(ij[:, 1].max()) + 1, _N_THETA_BINS + 2)
    grid = np.zeros(shape, dtype=bool)
    grid[ij[:, 0], ij[:, 1], t + 1] = True
    grid[..., 0] = grid[..., _N_THETA_BINS]  # copies make the heading axis wrap
    grid[..., -1] = grid[..., 1]
    lab, n_lab = label(grid, structure=np.ones((3, 3, 3), dtype=bool))
    # Join the labels of each copied slice with those of the slice it copies.
    pairs = [(lab[..., 0], lab[..., _N_THETA_BINS]), (lab[..., -1], lab[..., 1])]
    src = np.concatenate([a[a > 0] for a, _ in pairs])
    dst = np.concatenate([b[a > 0] for a, b in pairs])
    graph = coo_matrix((np.ones(src.size), (src, dst)), shape=(n_lab + 1, n_lab + 1))
    _, comp = connected_components(graph, directed=False)
    particle_lab = lab[ij[:, 0], ij[:, 1], t + 1]
    _, ids = np.unique(comp[particle_lab], return_inverse=True)
    return ids


def cluster_stats(poses: np.ndarray, weights: np.ndarray, labels: np.ndarray) -> list[Cluster]:
    """Weight, mean and covariance of each labelled group (ROS pf_cluster_stats), heaviest first.

    Covariance: weighted second moments in x, y; heading variance -2 ln(R) with R the mean
    resultant length of the weighted headings (no x-theta cross terms, as ROS).
    """
    n_c = int(labels.max()) + 1
    w = np.bincount(labels, weights, n_c)
    safe = np.where(w > 0, w, 1.0)

    def wsum(v):
        return np.bincount(labels, weights * v, n_c)

    x, y = poses[:, 0], poses[:, 1]
    mx, my = wsum(x) / safe, wsum(y) / safe
    mc, ms = wsum(np.cos(poses[:, 2])) / safe, wsum(np.sin(poses[:, 2])) / safe
    cxx = wsum(x * x) / safe - mx * mx
    cyy = wsum(y * y) / safe - my * my
    cxy = wsum(x * y) / safe - mx * my
    r = np.clip(np.hypot(mc, ms), 1e-12, 1.0)
    caa = -2.0 * np.log(r)
    counts = np.bincount(labels, minlength=n_c)
    out = []
    for c in np.argsort(-w):
        cov = np.array([[cxx[c], cxy[c], 0.0], [cxy[c], cyy[c], 0.0], [0.0, 0.0, caa[c]]])
        mean = np.array([mx[c], my[c], np.arctan2(ms[c], mc[c])])
        out.append(Cluster(float(w[c]), mean, cov, int(counts[c])))
    return out
