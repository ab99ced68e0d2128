"""The statistics the page quotes: Welch's test (scipy.stats), Pareto fronts, method
families.  SPEC 3's tie rule is in `equal`."""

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


def cost_at_error(errors, costs, target):
    """The cost a work-precision curve needs for error `target`, interpolated log-log
    between its two points around the target (SPEC 3: a saving at equal accuracy is read
    on B's curve).  None when the target lies outside the curve's errors: the sweep does
    not reach it (or never needs it), and extrapolating a curve would invent a point."""
    e, c = np.asarray(errors, dtype=float), np.asarray(costs, dtype=float)
    keep = np.isfinite(e) & np.isfinite(c) & (e > 0) & (c > 0)
    e, c = e[keep], c[keep]
    if not len(e) or not (e.min() <= target <= e.max()):
        return None
    o = np.argsort(e)
    le, lc = np.log(e[o]), np.log(c[o])
    if len(le) == 1:
        return float(c[o][0])
    return float(np.exp(np.interp(math.log(target), le, lc)))


def family(method, partition=""):
    """The family a method belongs to, for 'the best other family' comparisons:
    mr-euler-forward/m=4 and mr-euler-interp/m=2 are one family (mr-euler), as are
    every arkode-mri coupling and every arkode-erk table.  Multirate Euler on `none`
    (no fast state) is explicit Euler by construction (SPEC 2) and counts as euler, so it
    never wins a band as multirate (the study's pareto.csv counts it the same way)."""
    base = method.split("/")[0]
    if base.startswith("mr-euler"):
        return "euler" if partition == "none" else "mr-euler"
    return base
