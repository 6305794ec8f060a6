"""AMCL particle filter: KLD sample counts, resampling, recovery and cluster statistics."""
import math

import numpy as np
import pytest
from scipy.stats import chi2, norm

from omni_navigation.amcl.pf import (
    BIN_SIZE,
    ParticleFilter,
    cluster_labels,
    cluster_stats,
    kld_limit,
    kld_limits,
)


def wilson_hilferty(k, err, z):
    """Fox (2003) eq. 8 written out: n = (k-1)/(2 err) {1 - 2/(9(k-1)) + sqrt(2/(9(k-1))) z}^3."""
    return math.ceil((k - 1) / (2 * err) * (1 - 2 / (9 * (k - 1))
                                            + math.sqrt(2 / (9 * (k - 1))) * z) ** 3)


@pytest.mark.parametrize("k", [2, 3, 10, 57, 400])
def test_kld_limit_is_the_wilson_hilferty_formula(k):
    assert kld_limit(k, 0.02, 0.99, 1, 10 ** 9) == wilson_hilferty(k, 0.02, 0.99)
    assert kld_limits(np.array([k]), 0.02, 0.99, 1, 10 ** 9)[0] == wilson_hilferty(k, 0.02, 0.99)


@pytest.mark.parametrize("k", [10, 50, 300])
def test_kld_limit_approximates_the_chi_square_quantile(k):
    """With z the standard-normal quantile of 1 - delta, n ~ chi2_{k-1, 1-delta} / (2 err)."""
    delta, err = 0.01, 0.05
    exact = chi2.ppf(1 - delta, k - 1) / (2 * err)
    assert kld_limit(k, err, norm.ppf(1 - delta), 1, 10 ** 9) == pytest.approx(exact, rel=0.01)


def test_kld_limit_clamps():
    assert kld_limit(1, 0.02, 0.99, 500, 3000) == 500  # one bin (ROS: max, see kld_limit)
    assert kld_limit(2, 0.02, 0.99, 500, 3000) == 500
    assert kld_limit(10_000, 0.02, 0.99, 500, 3000) == 3000


def ros_kld_loop(draws, err, z, n_min, n_max):
    """ROS pf_update_resample's loop: add samples one by one until count > limit(bins)."""
    bins = set()
    for i, pose in enumerate(draws):
        bins.add(tuple(np.floor(pose / np.asarray(BIN_SIZE)).astype(int)))
        if i + 1 > kld_limit(len(bins), err, z, n_min, n_max):
            return i + 1
    return len(draws)


@pytest.mark.parametrize("spread", [0.05, 0.6, 3.0])
def test_kld_sample_count_matches_the_sequential_loop(spread):
    rng = np.random.default_rng(20)
    pf = ParticleFilter(100, 4000, 0.02, 0.99, rng)
    draws = np.c_[rng.normal(0, spread, 4000), rng.normal(0, spread, 4000),
                  rng.uniform(-np.pi, np.pi * 0.999, 4000) * min(1.0, spread)]
    assert pf.kld_sample_count(draws) == ros_kld_loop(draws, 0.02, 0.99, 100, 4000)


def test_resampled_set_size_adapts_to_spread():
    rng = np.random.default_rng(21)
    pf = ParticleFilter(100, 5000, 0.05, 0.99, rng)
    pf.init_gaussian([0.25, 0.25, 0.08], np.diag([1e-4, 1e-4, 1e-4]))
    assert pf.resample() == 101  # one bin -> count > min_particles
    pf.init_gaussian([0, 0, 0], np.diag([1e-4, 1e-4, 1e-4]))
    assert pf.resample() == 1 + wilson_hilferty(8, 0.05, 0.99)  # 2 x 2 x 2 bins around 0
    pf.init_gaussian([0, 0, 0], np.diag([4.0, 4.0, 3.0]))
    assert pf.resample() > 2000


def test_update_weights_normalises_and_returns_average_raw_weight():
    rng = np.random.default_rng(23)
    pf = ParticleFilter(10, 200, 0.01, 0.99, rng)
    pf.init_gaussian([0, 0, 0], np.eye(3))
    factor = rng.uniform(1.0, 50.0, 200)
    w_avg = pf.update_weights(np.log(factor))
    assert pf.weights.sum() == pytest.approx(1.0)
    np.testing.assert_allclose(pf.weights, factor / factor.sum())
    assert w_avg == pytest.approx(np.mean(factor / 200))  # prior weights 1/200
    # huge log factors (the prob model) do not overflow
    pf.update_weights(np.full(200, 5000.0) + np.arange(200))
    assert np.isfinite(pf.weights).all() and pf.weights.sum() == pytest.approx(1.0)


def test_augmented_mcl_injects_random_particles_when_likelihood_drops():
    rng = np.random.default_rng(24)

    def far_away(n, g):
        return np.c_[np.full(n, 100.0), np.full(n, 100.0), np.zeros(n)]

    pf = ParticleFilter(1000, 1000, 0.5, 0.99, rng, random_pose=far_away,
                        alpha_slow=0.001, alpha_fast=0.1)
    pf.init_gaussian([0, 0, 0], np.diag([0.01, 0.01, 0.01]))
    pf.update_weights(np.log(np.full(1000, 10.0)))  # first: w_slow = w_fast = w_avg
    assert pf.random_fraction() == 0.0
    pf.update_weights(np.log(np.full(1000, 1.0)))  # likelihood drops ten-fold
    w_slow = 0.01 + 0.001 * (0.001 - 0.01)
    w_fast = 0.01 + 0.1 * (0.001 - 0.01)
    assert pf.random_fraction() == pytest.approx(1 - w_fast / w_slow)
    frac = pf.random_fraction()
    pf.resample()
    injected = np.mean(pf.poses[:, 0] > 50)
    assert injected == pytest.approx(frac, abs=0.04)
    assert pf.w_slow == 0.0 and pf.w_fast == 0.0


def test_cluster_stats_match_direct_computation():
    rng = np.random.default_rng(25)
    a = np.c_[rng.normal(2.0, 0.1, 300), rng.normal(1.0, 0.2, 300), rng.normal(0.5, 0.05, 300)]
    b = np.c_[rng.normal(-3.0, 0.1, 100), rng.normal(4.0, 0.1, 100), rng.normal(-2, 0.05, 100)]
    poses = np.vstack([a, b])
    w = rng.random(400)
    w /= w.sum()
    labels = cluster_labels(np.floor(poses / np.asarray(BIN_SIZE)).astype(int))
    assert len(set(labels[:300])) == 1 and len(set(labels[300:])) == 1
    assert labels[0] != labels[300]
    best = cluster_stats(poses, w, labels)[0]
    heavy = slice(0, 300) if w[:300].sum() > w[300:].sum() else slice(300, 400)
    ww = w[heavy] / w[heavy].sum()
    p = poses[heavy]
    mean_xy = ww @ p[:, :2]
    assert best.weight == pytest.approx(w[heavy].sum())
    np.testing.assert_allclose(best.mean[:2], mean_xy)
    np.testing.assert_allclose(best.cov[:2, :2], np.cov(p[:, :2].T, aweights=ww, bias=True),
                               atol=1e-12)
    resultant = np.abs(ww @ np.exp(1j * p[:, 2]))
    assert best.mean[2] == pytest.approx(np.angle(ww @ np.exp(1j * p[:, 2])))
    assert best.cov[2, 2] == pytest.approx(-2 * np.log(resultant))


def test_cluster_wraps_heading_at_pi():
    rng = np.random.default_rng(26)
    th = np.angle(np.exp(1j * rng.normal(np.pi, 0.05, 500)))  # both sides of +-pi
    poses = np.c_[rng.normal(0.25, 0.05, 500), rng.normal(0.25, 0.05, 500), th]
    pf = ParticleFilter(10, 500, 0.01, 0.99, rng)
    pf.poses, pf.weights = poses, np.full(500, 1 / 500)
    clusters = pf.clusters()
    assert len(clusters) == 1
    assert abs(np.angle(np.exp(1j * (clusters[0].mean[2] - np.pi)))) < 0.01
    assert clusters[0].cov[2, 2] == pytest.approx(0.05 ** 2, rel=0.2)
