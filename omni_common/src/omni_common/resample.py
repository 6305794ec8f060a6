"""The one resampler of the workspace's particle filters (AMCL and the SLAM RBPF), and the
effective sample size that decides when they resample.

Systematic resampling, also called low-variance resampling (Probabilistic Robotics, table 4.4):
one uniform draw u in [0, 1/n) and the n pointers u + k / n, k = 0..n-1, walked along the
cumulative weights. A particle of weight w is drawn floor(n w) or ceil(n w) times, so the set
loses less diversity than with n independent draws, at the cost of one random number.
"""
from __future__ import annotations

import numpy as np


def systematic_resample(weights: np.ndarray, n: int, rng: np.random.Generator) -> np.ndarray:
    """``n`` indices into ``weights`` (non-negative, any positive sum), in increasing order."""
    cdf = np.cumsum(np.asarray(weights, dtype=np.float64))
    cdf /= cdf[-1]
    cdf[-1] = 1.0
    pointers = (rng.random() + np.arange(n)) / n
    return np.minimum(np.searchsorted(cdf, pointers, side="right"), len(cdf) - 1)


def effective_sample_size(weights: np.ndarray) -> float:
    """Kish's effective number of particles 1 / sum(w^2) of ``weights`` normalised to sum 1:
    n for equal weights, 1 when one particle holds all the weight."""
    return float(1.0 / np.sum(np.asarray(weights) ** 2))
