"""The statistics the page quotes: Welch's test (scipy.stats), Pareto fronts, and
SPEC 3's tie rule for comparing two costs."""

import math

import numpy as np
import scipy.stats

from .common import finite


def welch_one_sided(without, with_):
    """Welch's t-test, H1: mean(with) < mean(without).  Returns (t, dof, p) with t < 0
    when the model lowers the error, p = P(T_dof <= t); None with fewer than two finite
    values on a side.  An independent check of control/summary.json."""
    a, b = finite(without), finite(with_)
    if len(a) < 2 or len(b) < 2:
        return None
    va, vb = a.var(ddof=1) / len(a), b.var(ddof=1) / len(b)
    diff = b.mean() - a.mean()
    if va + vb == 0:  # scipy would divide by zero: the sign of the difference decides alone
        return (math.copysign(math.inf, diff), math.nan, 0.0 if diff < 0 else 1.0) if diff else None
    res = scipy.stats.ttest_ind(b, a, equal_var=False, alternative="less")
    # Welch-Satterthwaite; Debian's scipy 1.10 does not return the result's df yet.
    dof = (va + vb) ** 2 / (va ** 2 / (len(a) - 1) + vb ** 2 / (len(b) - 1))
    return float(res.statistic), float(dof), float(res.pvalue)


def pareto(cost, err):
    """Indices of the points no other point beats in both cost and error, by cost."""
    front, best = [], math.inf
    for i in np.argsort(cost, kind="stable"):
        if err[i] < best:
            front.append(i)
            best = err[i]
    return np.array(front, dtype=int)
