"""Mean and Student-t confidence interval over seeds (airsusp.analysis.statistics)."""

import numpy as np
import pytest
from scipy import stats

from airsusp.analysis.statistics import mean_confidence_interval
from airsusp.errors import ParameterError


def test_interval_matches_scipy_t_interval():
    # Independent truth: scipy.stats.t.interval(level, n - 1, loc=mean, scale=sem).
    data = np.array([1.12, 0.98, 1.05, 1.31, 0.87, 1.02, 1.19])
    result = mean_confidence_interval(data)
    low, high = stats.t.interval(0.95, data.size - 1, loc=data.mean(), scale=stats.sem(data))
    assert float(result.mean) == pytest.approx(data.mean(), rel=1e-14)
    assert float(result.low) == pytest.approx(low, rel=1e-12)
    assert float(result.high) == pytest.approx(high, rel=1e-12)
    assert int(result.count) == data.size


def test_textbook_value_two_samples():
    # n = 2: t_{0.975, 1} = 12.7062 (any t table); values 1 and 3: mean 2, s = sqrt(2),
    # half width 12.7062 * sqrt(2) / sqrt(2) = 12.7062.
    result = mean_confidence_interval([1.0, 3.0])
    assert float(result.high) - 2.0 == pytest.approx(12.7062, abs=1e-4)


def test_failed_runs_are_left_out_along_the_seed_axis():
    values = np.array([[1.0, 2.0, np.nan, 3.0],
                       [np.nan, np.nan, np.nan, 5.0],
                       [np.nan] * 4])
    result = mean_confidence_interval(values, axis=-1, level=0.9)
    expected = stats.t.interval(0.9, 2, loc=2.0, scale=stats.sem([1.0, 2.0, 3.0]))
    np.testing.assert_allclose([result.low[0], result.high[0]], expected, rtol=1e-12)
    assert list(result.count) == [3, 1, 0]
    assert result.mean[1] == 5.0 and np.isnan(result.low[1]) and np.isnan(result.high[1])
    assert np.isnan(result.mean[2])


def test_axis_and_level_checks():
    values = np.arange(12.0).reshape(3, 4)
    first = mean_confidence_interval(values, axis=0)
    np.testing.assert_allclose(first.mean, values.mean(axis=0))
    for level in (0.0, 1.0, True):
        with pytest.raises(ParameterError, match="level"):
            mean_confidence_interval(values, level=level)
