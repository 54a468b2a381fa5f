"""A campaign summary's statistics, from scipy: rates with Wilson score intervals, medians with
percentile-bootstrap intervals.

- `wilson_interval(k, n)`: `scipy.stats.binomtest(k, n).proportion_ci(method="wilson")`, the
  Wilson score interval of a binomial proportion (no continuity correction). scipy sets the
  bound at 0 for k = 0 and at 1 for k = n exactly, so the interval always holds k / n.
- `bootstrap_median_ci(values)`: `scipy.stats.bootstrap` of `np.median`, percentile method,
  `N_RESAMPLES` resamples drawn from `np.random.default_rng(seed)`: the same values give the
  same interval, so a summary is reproducible.
- `rate(flags)`, `median(values)`: the summary's dicts of those (`results.summarise`).

Confidence is 95 % unless given.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

CONFIDENCE = 0.95
N_RESAMPLES = 9999  # scipy's default: the interval's ends move < 0.5 % of its width by chance
SEED = 0


def wilson_interval(k: int, n: int, confidence: float = CONFIDENCE) -> tuple[float, float]:
    """Wilson score interval (low, high) of a binomial proportion k / n; (nan, nan) when n = 0
    (scipy refuses n = 0: there is no proportion)."""
    if n == 0:
        return (math.nan, math.nan)
    from scipy.stats import binomtest  # here: scipy costs 0.2-0.5 s to import

    ci = binomtest(k, n).proportion_ci(confidence_level=confidence, method="wilson")
    return (float(ci.low), float(ci.high))


def bootstrap_median_ci(
    values: Sequence[float],
    *,
    n_resamples: int = N_RESAMPLES,
    confidence: float = CONFIDENCE,
    seed: int = SEED,
) -> tuple[float, float, float]:
    """(median, low, high): the sample median and its percentile-bootstrap interval, resamples
    drawn from `np.random.default_rng(seed)`; nans when there are no values, the value itself
    when all values are equal (one value included: every resample's median is that value, and
    scipy needs two values to resample)."""
    x = np.asarray(values, dtype=float)
    if x.size == 0:
        return (math.nan, math.nan, math.nan)
    middle = float(np.median(x))
    if np.all(x == x[0]):
        return (middle, middle, middle)
    from scipy.stats import bootstrap

    # Percentile, not BCa: BCa's acceleration comes from the jackknife, which is inconsistent
    # for the median (a non-smooth statistic: Efron 1982) and, with tied values (times to goal
    # on a 0.05 s grid), often gives every leave-one-out median the same value: 0 / 0, and
    # scipy returns nan with a warning (2 of the 6 time-to-goal medians of docs/results/crowd
    # checked, and [1, 1, 1, 2]). The percentile interval always exists, stays inside the
    # values' [min, max], and is the one the design documents.
    res = bootstrap(
        (x,),
        np.median,
        n_resamples=n_resamples,
        confidence_level=confidence,
        method="percentile",
        rng=np.random.default_rng(seed),
    )
    return (middle, float(res.confidence_interval.low), float(res.confidence_interval.high))


def rate(flags: Sequence[bool]) -> dict[str, float]:
    """{k, n, rate, lo, hi}: how many flags are true, of how many, the fraction (nan when there
    are none) and its Wilson interval."""
    k, n = int(sum(flags)), len(flags)
    lo, hi = wilson_interval(k, n)
    return {"k": k, "n": n, "rate": k / n if n else math.nan, "lo": lo, "hi": hi}


def median(values: Sequence[float]) -> dict[str, float]:
    """{n, median, lo, hi}: how many values, their median and its bootstrap interval (in the
    values' unit: [s] for times, [m] for clearances)."""
    middle, lo, hi = bootstrap_median_ci(values)
    return {"n": len(values), "median": middle, "lo": lo, "hi": hi}
