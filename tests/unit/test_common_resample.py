"""omni_common.resample: the one systematic resampler of AMCL and the SLAM RBPF."""
import numpy as np

from omni_common.resample import systematic_resample


def test_counts_are_floor_or_ceil_of_n_w():
    rng = np.random.default_rng(22)
    w = rng.random(50)
    w /= w.sum()
    n = 1000
    counts = np.bincount(systematic_resample(w, n, rng), minlength=50)
    assert counts.sum() == n
    assert np.all(counts >= np.floor(n * w) - 1e-9) and np.all(counts <= np.ceil(n * w) + 1e-9)


def test_keeps_proportions_and_never_draws_a_zero_weight():
    w = np.array([0.5, 0.25, 0.125, 0.125, 0.0])
    for seed in range(20):
        idx = systematic_resample(w, 5, np.random.default_rng(seed))
        counts = np.bincount(idx, minlength=5)
        assert np.all(np.abs(counts - 5 * w) < 1.0 + 1e-9)
        assert counts[4] == 0
        assert np.all(np.diff(idx) >= 0)


def test_unnormalised_weights_and_one_random_number():
    w = np.array([2.0, 6.0, 0.0, 2.0])
    a = systematic_resample(w, 10, np.random.default_rng(3))
    b = systematic_resample(w / 10.0, 10, np.random.default_rng(3))
    np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(np.bincount(a, minlength=4), [2, 6, 0, 2])
    rng = np.random.default_rng(9)
    systematic_resample(w, 10, rng)
    assert rng.random() == np.random.default_rng(9).random(2)[1]  # one draw consumed
