"""Mean and Student-t confidence interval over repeated runs (e.g. road seeds).

For ``n`` independent values ``x_i`` (failed runs given as NaN and left out)::

    mean   = (1/n) sum x_i
    s      = ( (1/(n-1)) sum (x_i - mean)^2 )^(1/2)          sample standard deviation
    CI     = mean -+ t_{(1+level)/2, n-1} s / sqrt(n)         Student t, n - 1 d.o.f.

The interval covers the mean of the population the seeds sample (e.g. every
road of a class at a speed) with probability ``level`` if the values are
normal and independent; with 20 seeds it is robust to moderate skew.

References
----------
NIST/SEMATECH e-Handbook of Statistical Methods, section 7.2.2.1
(confidence limits for the mean), https://www.itl.nist.gov/div898/handbook/.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from airsusp.errors import ParameterError

__all__ = ["MeanInterval", "mean_confidence_interval"]


@dataclass(frozen=True)
class MeanInterval:
    """Mean and confidence interval along one axis (arrays over the other axes).

    Attributes
    ----------
    mean : ndarray
        Mean of the finite values [unit of the values].
    low, high : ndarray
        Confidence limits [unit of the values]; NaN with fewer than two values.
    count : ndarray
        Number of finite values [-].
    level : float
        Confidence level [-], e.g. 0.95.
    """

    mean: np.ndarray
    low: np.ndarray
    high: np.ndarray
    count: np.ndarray
    level: float


def mean_confidence_interval(values, axis: int = -1, level: float = 0.95) -> MeanInterval:
    """Mean and two-sided Student-t confidence interval of the finite values along an axis.

    Parameters
    ----------
    values : array
        Values [any unit]; NaN marks a missing value (a failed run).
    axis : int
        Axis of the repetitions (the seeds).
    level : float
        Confidence level [-], 0 < level < 1 (default 0.95).

    Returns
    -------
    MeanInterval
        ``mean -+ t_{(1+level)/2, n-1} s / sqrt(n)`` (module docstring);
        mean NaN with no value, limits NaN with fewer than two.
    """
    if isinstance(level, bool) or not isinstance(level, int | float) or not 0 < level < 1:
        raise ParameterError("level", level, "a confidence level 0 < level < 1 [-]")
    from scipy import stats

    data = np.moveaxis(np.asarray(values, dtype=float), axis, -1)
    finite = np.isfinite(data)
    count = finite.sum(axis=-1)
    filled = np.where(finite, data, 0.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = np.where(count > 0, filled.sum(axis=-1) / np.maximum(count, 1), np.nan)
        deviation = np.where(finite, data - mean[..., None], 0.0)
        variance = (deviation ** 2).sum(axis=-1) / np.maximum(count - 1, 1)
        half = stats.t.ppf(0.5 + 0.5 * level, np.maximum(count - 1, 1)) \
            * np.sqrt(variance / np.maximum(count, 1))
    half = np.where(count >= 2, half, np.nan)
    return MeanInterval(mean, mean - half, mean + half, count, float(level))
