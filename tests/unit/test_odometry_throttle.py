"""omni_odometry.odometry.PublishThrottle: which estimates /odom and tf carry."""
import numpy as np
import pytest

from omni_odometry.odometry import PublishThrottle
from omni_odometry.params import OdometryParams


def published(rate, stamps):
    throttle = PublishThrottle(rate)
    return [t for t in stamps if throttle.due(t)]


@pytest.mark.parametrize("rate, every", [(50.0, 2), (25.0, 4), (100.0, 1), (10.0, 10)])
def test_regular_samples_give_the_rate(rate, every):
    stamps = [round(0.01 * k, 2) + 1000.0 for k in range(1000)]  # 100 Hz, float rounding
    assert published(rate, stamps) == stamps[::every]


def test_rate_zero_publishes_every_sample():
    stamps = list(np.cumsum(np.random.default_rng(0).uniform(1e-4, 0.05, 200)))
    assert published(0.0, stamps) == stamps


def test_irregular_samples_keep_at_least_a_period_apart():
    stamps = np.cumsum(np.random.default_rng(1).uniform(0.001, 0.013, 2000))
    out = np.array(published(50.0, stamps))
    assert np.all(np.diff(out) >= 0.999 / 50.0)
    # and no gap longer than a period plus one sample spacing
    assert np.all(np.diff(out) <= 1.0 / 50.0 + 0.013)


def test_time_going_back_publishes_at_once():
    assert published(50.0, [5.00, 5.01, 5.02, 0.00, 0.01, 0.02]) == [5.00, 5.02, 0.00, 0.02]


def test_publish_rate_parameter():
    assert OdometryParams().publish_rate == 50.0
    with pytest.raises(ValueError, match="publish_rate"):
        OdometryParams(publish_rate=-1.0).validate()
