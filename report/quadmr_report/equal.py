"""SPEC 3's rule, in one place: costs at equal accuracy on both sides, factors with their
95 % intervals, and the verdict.  Every verdict of the page that compares two methods at
an accuracy comes from `verdict()` here.

- A *line* is one method with fixed settings on one partition, swept over one parameter
  (h, H or rtol).  Its cost at an error E is its cost to reach error <= E, the same on
  both sides (SPEC 3): its ok points are reduced to their lower envelope (a point is
  dropped when another is at least as accurate and no dearer, one of them strictly);
  sorted by cost the envelope's errors decrease; the first envelope point with error <= E
  is its cost when it is the cheapest of the envelope (a point more accurate than E: the
  line reaches E there), else the cost is interpolated log-log between it and the
  envelope point before it (error above E).  A line is "not reached" at E only when none
  of its points has error <= E.
- A timed point's cost is the median of its repetitions with a 95 % interval when the
  results carry one (`time_us_ci95_low/high`, issue 22's columns); older results have the
  minimum or the median alone, and such a cost is marked as lacking an interval.
- The factor between two lines is cost(dearer) / cost(cheaper) with the conservative
  interval [low(dearer) / high(cheaper), high(dearer) / low(cheaper)].
- A verdict names a winner only when the whole interval lies beyond 1.1; without an
  interval, when the factor lies beyond 1.2 (SPEC 3's 20 % band).  Otherwise "tie".
- Every interval states its coverage (SPEC 3's ci_level): a run's `time_us_ci_level`
  (the min-max of n runs covers 1 - 2 * 0.5^n of the median: 93.75 % at 5, 98.4 % at 7);
  an interpolated cost's or a factor's by the union bound over the intervals it is built
  from, 1 - sum(1 - level) (`combined_level`, the C++ CombinedLevel).  A verdict whose
  deciding bound lies within 5 % of its threshold is "near the threshold"
  (`near_threshold`).
- A line whose cost at E is a point more accurate than E (Cost.run_err < E) and that
  wins there *dominates*: more accurate and cheaper at once, a win with its factor.
"""

import math

import numpy as np

from .common import to_float

WIN_BEYOND = 1.1          # the factor interval's low end must exceed this
WIN_BEYOND_NO_CI = 1.2    # without an interval, the factor itself must exceed this
NEAR_THRESHOLD = 0.05     # a deciding bound within 5 % of its threshold is "near the threshold"
NOT_REACHED = "not reached"


class Cost:
    """A line's cost at one error: value (median), its interval (None without one), the
    interpolated parameter and the two swept parameters it lies between; run_err is the
    error of the point whose own cost it is (nan when interpolated)."""

    def __init__(self, value, low=None, high=None, parameter=math.nan, between=(math.nan, math.nan),
                 run_err=math.nan, level=None):
        self.value, self.low, self.high = value, low, high
        self.parameter, self.between, self.run_err = parameter, between, run_err
        self.level = level  # the interval's coverage (None: unknown or no interval)

    def more_accurate_than(self, target):
        """True when this cost is a point's own and that point is more accurate than target."""
        return math.isfinite(self.run_err) and self.run_err < target

    @property
    def has_interval(self):
        return self.low is not None and self.high is not None

    def __repr__(self):
        return "Cost(%g, %s, %s)" % (self.value, self.low, self.high)


def point(err, cost, low=None, high=None, parameter=math.nan, order=math.nan, level=None):
    """One ok swept point of a line; `order` is its place in the sweep (the parameter);
    `level` the coverage of [low, high] (None: unknown)."""
    return dict(err=float(err), cost=float(cost), low=low, high=high, parameter=float(parameter),
                order=float(order if math.isfinite(to_float(order)) else parameter), level=level)


def combined_level(*levels):
    """The coverage of an interval built from intervals of these coverages (a factor's, an
    interpolation's): it holds whenever they all do, so by the union bound it covers with
    probability at least 1 - sum(1 - level), whatever their dependence.  Two costs of 5
    runs each (0.9375): 0.875; of 7 (0.984375): 0.96875.  None when any is unknown."""
    lv = [to_float(x) for x in levels]
    if not lv or not all(math.isfinite(x) for x in lv):
        return None
    return max(0.0, 1.0 - sum(1.0 - x for x in lv))


def near_threshold(f, low=None):
    """True when the verdict's deciding bound (the interval's low end, or the factor itself
    without one) lies within 5 % of its threshold (1.1, or 1.2 without an interval):
    a low end of 1.12 is near 1.1, 1.3 is not."""
    lo = to_float(low) if low is not None else math.nan
    bound, threshold = (lo, WIN_BEYOND) if math.isfinite(lo) else (to_float(f), WIN_BEYOND_NO_CI)
    if f is None or not math.isfinite(bound):
        return False
    return abs(bound / threshold - 1) <= NEAR_THRESHOLD + 1e-12


def _usable(p):
    return math.isfinite(p["err"]) and p["err"] > 0 and math.isfinite(p["cost"]) and p["cost"] > 0


def _lerp_log(a, b, w):
    return math.exp((1 - w) * math.log(a) + w * math.log(b))


def envelope(points):
    """The lower envelope of a line's usable points, by increasing cost (errors then
    decrease strictly): a point is dropped when another is at least as accurate and no
    dearer, one of them strictly (equal costs: the more accurate, then the larger order)."""
    pts = sorted((p for p in points if _usable(p)), key=lambda p: (p["cost"], p["err"], -p["order"]))
    out = []
    for p in pts:
        if not out or p["err"] < out[-1]["err"]:
            out.append(p)
    return out


def cost_at(points, target):
    """The line's Cost to reach error <= `target` (SPEC 3, the module's rule), or None when
    no usable point is that accurate."""
    if not (math.isfinite(target) and target > 0):
        return None
    env = envelope(points)
    i = next((k for k, p in enumerate(env) if p["err"] <= target), None)
    if i is None:
        return None
    lo = env[i]
    if i == 0 or lo["err"] == target:
        return point_cost(lo)
    hi = env[i - 1]
    w = (math.log(target) - math.log(hi["err"])) / (math.log(lo["err"]) - math.log(hi["err"]))
    value = _lerp_log(hi["cost"], lo["cost"], w)
    low = high = level = None
    if all(p.get(k) is not None and to_float(p.get(k)) > 0 for p in (hi, lo) for k in ("low", "high")):
        low, high = _lerp_log(hi["low"], lo["low"], w), _lerp_log(hi["high"], lo["high"], w)
        level = combined_level(hi.get("level"), lo.get("level"))
    par = (_lerp_log(hi["parameter"], lo["parameter"], w)
           if hi["parameter"] > 0 and lo["parameter"] > 0 else math.nan)
    return Cost(value, low, high, par, (hi["parameter"], lo["parameter"]), level=level)


def point_cost(p):
    """A swept point's own cost (with its own interval), its error as run_err."""
    low, high = p.get("low"), p.get("high")
    level = p.get("level")
    if not (low is not None and high is not None and to_float(low) > 0 and to_float(high) > 0):
        low = high = level = None
    return Cost(p["cost"], low, high, p["parameter"], (p["parameter"], p["parameter"]), run_err=p["err"],
                level=level)


def dominance(cost, other, target):
    """(factor, low, high) = other's cost at E / `cost` (a Cost each), when `cost` is a
    point's own, more accurate than E, and wins by SPEC 3's rule (whole interval beyond
    1.1, or the factor beyond 1.2 without one): it dominates.  None otherwise."""
    if cost is None or other is None or not cost.more_accurate_than(target):
        return None
    if not (cost.value > 0 and math.isfinite(other.value)):
        return None
    f, lo, hi = factor(cost, other)
    return (f, lo, hi) if verdict(f, lo, hi) == "winner" else None


def factor(cheaper, dearer):
    """(factor, low, high): dearer / cheaper with the conservative interval, or low = high
    = None when either cost lacks an interval."""
    f = dearer.value / cheaper.value
    if cheaper.has_interval and dearer.has_interval and cheaper.high > 0 and cheaper.low > 0:
        return f, dearer.low / cheaper.high, dearer.high / cheaper.low
    return f, None, None


def factor_level(cheaper, dearer):
    """The coverage of `factor(cheaper, dearer)`'s interval (None without one)."""
    if not (cheaper.has_interval and dearer.has_interval):
        return None
    return combined_level(cheaper.level, dearer.level)


def verdict(f, low=None, high=None):
    """'winner' only when the whole interval lies beyond 1.1 (beyond 1.2 without one), else
    'tie'.  f is the dearer / cheaper factor (>= 1 by medians)."""
    if f is None or not math.isfinite(f):
        return NOT_REACHED
    if low is not None and math.isfinite(low):
        return "winner" if low > WIN_BEYOND else "tie"
    return "winner" if f > WIN_BEYOND_NO_CI else "tie"


def mean_cost(mean, std=None, n=None):
    """A cost given as mean, std over n runs (Table 2's times): the mean with its 95 % interval
    mean +- 1.96 std / sqrt(n) (normal approximation), or without an interval when std or n
    is missing."""
    mean, std, n = to_float(mean), to_float(std), to_float(n)
    if math.isfinite(std) and math.isfinite(n) and n >= 2 and std >= 0:
        half = 1.96 * std / math.sqrt(n)
        if mean - half > 0:
            return Cost(mean, mean - half, mean + half)
    return Cost(mean)


def verdict_of(a, b):
    """'a' (a is cheaper by the rule), 'b', or 'tie', for two Costs."""
    cheap, dear = (a, b) if a.value <= b.value else (b, a)
    if not cheap.value > 0:
        return "tie"
    v = verdict(*factor(cheap, dear))
    return "tie" if v != "winner" else ("a" if cheap is a else "b")


def factor_text(f, low=None, high=None, digits=3):
    """'2.31× [1.9, 2.8]' or '2.31× (no interval)'."""
    if f is None or not math.isfinite(f):
        return "–"
    s = "%.*g×" % (digits, f)
    if low is not None and high is not None and math.isfinite(low) and math.isfinite(high):
        return s + " [%.*g, %.*g]" % (digits, low, digits, high)
    return s + " (no interval)"


def rank(lines, target):
    """Lines at one target error: ([(key, Cost)] reached, cheapest first; [key] not reached).
    `lines` maps a key to its list of points."""
    reached, missed = [], []
    for key, pts in lines.items():
        c = cost_at(pts, target)
        (reached.append((key, c)) if c is not None else missed.append(key))
    reached.sort(key=lambda kc: kc[1].value)
    return reached, missed


def compare(reached, same_group=lambda a, b: False):
    """The cheapest line against the cheapest line of another group (another family):
    dict(best, runner, factor, low, high, verdict); runner None when no other group reaches
    the target (then the verdict is 'winner', alone).  None when nothing is reached."""
    if not reached:
        return None
    best = reached[0]
    runner = next((kc for kc in reached[1:] if not same_group(best[0], kc[0])), None)
    if runner is None:
        return dict(best=best, runner=None, factor=math.nan, low=None, high=None, verdict="alone")
    f, lo, hi = factor(best[1], runner[1])
    return dict(best=best, runner=runner, factor=f, low=lo, high=hi, verdict=verdict(f, lo, hi))


def decade_targets(errors, first=-1, last=-8):
    """Decades 10^first .. down to the decade of the most accurate error (not below 10^last)."""
    e = [x for x in errors if math.isfinite(x) and x > 0]
    if not e:
        return []
    lo = max(last, int(math.floor(math.log10(min(e)))))
    return [10.0 ** k for k in range(first, lo - 1, -1)]


def timed_cost_columns(tbl):
    """(value column, low column, high column) of a points table's wall time: the median with
    its interval when present, else the median alone, else the minimum (no interval)."""
    value = "time_us_median" if tbl.has("time_us_median") else "time_us"
    if value == "time_us_median" and tbl.has("time_us_ci95_low", "time_us_ci95_high"):
        return value, "time_us_ci95_low", "time_us_ci95_high"
    return value, None, None


def timed_level_column(tbl):
    """The points table's column with each timed interval's coverage, or None."""
    return "time_us_ci_level" if tbl.has("time_us_ci_level", "time_us_ci95_low") else None


def without_intervals(lines):
    """{key: [point]} with every point's interval dropped: an exact count (RHS equivalents)
    has none, so its factor wins only beyond 1.2 (SPEC 3), as the C++ studies judge counts."""
    return {k: [dict(p, low=None, high=None, level=None) for p in pts] for k, pts in lines.items()}


def rhs_column(tbl):
    """A points table's RHS-equivalent cost column: rhs_full_equivalents (full right-hand-side
    evaluations), else rhs_evals (component evaluations: the same ratios on one model), or None."""
    return next((c for c in ("rhs_full_equivalents", "rhs_evals") if tbl.has(c)), None)


def lines_from(tbl, key_cols, metrics, measure="time_us", per=None):
    """Points of a results table grouped into lines: {key: [point]} (or, with `per`,
    {value of per: {key: [point]}}).  With several metrics a point's error is the largest
    of them (a run is at error E only when it is there in every metric), and a point
    missing one of them is left out; "Use this when" passes one metric (advise's) since
    issue 32, and this per-point maximum is not SPEC 3's "both metrics, the dearer binds"
    (the larger of two lines' costs), which no verdict of the page claims now.
    measure 'time_us' uses the timed columns (with the interval when present); any other
    column is a deterministic count (low = high = the count)."""
    if measure == "time_us":
        vcol, lcol, hcol = timed_cost_columns(tbl)
        lvcol = timed_level_column(tbl) if lcol else None
    else:
        vcol, lcol, hcol = measure, measure, measure
        lvcol = None
    val = tbl.num(vcol)
    lev = tbl.num(lvcol) if lvcol else None
    low = tbl.num(lcol) if lcol else None
    high = tbl.num(hcol) if hcol else None
    par = tbl.num("parameter") if tbl.has("parameter") else np.full(len(tbl), math.nan)
    status = tbl.text("status") if tbl.has("status") else ["ok"] * len(tbl)
    cols = [tbl.text(c) if tbl.has(c) else [""] * len(tbl) for c in key_cols]
    groups = tbl.text(per) if per else [""] * len(tbl)
    errs = [tbl.num(m) for m in metrics]
    out = {}
    for i in range(len(tbl)):
        e = [x[i] for x in errs]
        if status[i].lower() != "ok" or not all(math.isfinite(x) and x > 0 for x in e):
            continue
        if not (math.isfinite(val[i]) and val[i] > 0):
            continue
        lo = float(low[i]) if low is not None and math.isfinite(low[i]) else None
        hi = float(high[i]) if high is not None and math.isfinite(high[i]) else None
        # A count is exact (coverage 1); a timed interval's coverage from its column.
        lv = 1.0 if measure != "time_us" else (float(lev[i]) if lev is not None and math.isfinite(lev[i])
                                               else None)
        key = tuple(c[i] for c in cols)
        out.setdefault(groups[i], {}).setdefault(key, []).append(point(max(e), val[i], lo, hi, par[i],
                                                                       level=lv))
    return out if per else out.get("", {})
