"""Our targets' table (the crossover on quadrotor-rotors): at tau_m = 0.5 ms and 5 ms and
e_pos 1e-2, 1e-3, 1e-4, 1e-5, the factor of the best multirate line over CVODE and over
esdirk (the same-code implicit baseline: mri-adaptive's DIRK inner method alone on the whole
state), with its interval, in wall time and in RHS equivalents.

Computed here from crossover/points.csv by SPEC 3's rule (`equal`): each line's cost to
reach e_pos <= the band (its lower envelope, interpolated log-log, or a cheaper run already
as accurate); the best multirate line is the cheapest multirate line at the band in that
cost measure; a baseline is the cheapest line of that method (every cvode/* variant is
CVODE, every esdirk/* variant esdirk).  factor = baseline's cost / multirate's cost, with
the conservative interval [low(baseline) / high(multirate), high(baseline) / low(multirate)]
(equal.factor) and its coverage by the union bound; RHS equivalents are exact counts, so
their factor has no interval and a winner needs more than 1.2.  A side none of whose runs
is that accurate is "not reached"; a tau_m the results do not hold is "not measured".

The rows are written to targets.csv (TARGET_COLUMNS) beside advice.csv: results/targets.csv
and out/data/targets.csv.
"""

import math

from . import equal
from .common import to_float
from .core import write_rows_csv
from .markup import fmt

TAUS = (0.0005, 0.005)
BANDS = (1e-2, 1e-3, 1e-4, 1e-5)
METRIC = "e_pos"
BASELINES = ("cvode", "esdirk")
# The cost measures: wall time (the median of the repetitions with its interval) and RHS
# equivalents (full right-hand-side evaluations; component evaluations where older points
# lack the column: the same ratios on one model).
MEASURE_WORDS = {"time_us": "wall time", "rhs": "RHS equivalents"}
NOT_MEASURED = "not measured"

TARGET_COLUMNS = ["tau_m", "metric", "error_target", "cost_measure", "cost_column", "baseline",
                  "multirate_line", "multirate_partition", "multirate_cost", "multirate_cost_ci95_low",
                  "multirate_cost_ci95_high", "baseline_line", "baseline_cost", "baseline_cost_ci95_low",
                  "baseline_cost_ci95_high", "factor", "factor_ci95_low", "factor_ci95_high",
                  "factor_ci_level", "verdict", "status"]


def base_of(method):
    return method.split("/")[0]


def cheapest(lines, target, keep):
    """(key, Cost) of the cheapest line whose key passes `keep` at error <= target, or None."""
    reached, _ = equal.rank({k: v for k, v in lines.items() if keep(k)}, target)
    return reached[0] if reached else None


def verdict_over(f, low, high, baseline):
    """'multirate', the baseline's name (it is cheaper) or 'tie', by SPEC 3's rule on the factor
    baseline / multirate (>= 1: multirate is cheaper by the medians)."""
    if f >= 1:
        return "multirate" if equal.verdict(f, low, high) == "winner" else "tie"
    inv = equal.verdict(1 / f, 1 / high if high else None, 1 / low if low else None)
    return baseline if inv == "winner" else "tie"


def row_at(lines, multirate, tau, target, measure, column, baseline):
    """One targets.csv row (a dict) from one tau_m's lines."""
    row = dict(tau_m=tau, metric=METRIC, error_target=target, cost_measure=measure, cost_column=column,
               baseline=baseline)
    mr = cheapest(lines, target, lambda k: multirate.get(k, False))
    base = cheapest(lines, target, lambda k: not multirate.get(k, False) and base_of(k[0]) == baseline)
    if mr is not None:
        (m, p), c = mr
        row.update(multirate_line=m, multirate_partition=p, multirate_cost=c.value, multirate_cost_ci95_low=c.low,
                   multirate_cost_ci95_high=c.high)
    if base is not None:
        (b, _), c = base
        row.update(baseline_line=b, baseline_cost=c.value, baseline_cost_ci95_low=c.low,
                   baseline_cost_ci95_high=c.high)
    if mr is None and base is None:
        row.update(verdict=equal.NOT_REACHED, status="neither side reached")
    elif mr is None:
        row.update(verdict=baseline, status="multirate not reached")
    elif base is None:
        has = any(base_of(k[0]) == baseline and not multirate.get(k, False) for k in lines)
        row.update(verdict="multirate", status="%s not reached" % baseline if has else "%s not in the study" % baseline)
    else:
        f, lo, hi = equal.factor(mr[1], base[1])
        level = equal.factor_level(mr[1], base[1])
        row.update(factor=f, factor_ci95_low=lo, factor_ci95_high=hi, factor_ci_level=level,
                   verdict=verdict_over(f, lo, hi, baseline), status="both reached")
    return row


def target_rows(points, taus=TAUS, bands=BANDS):
    """Every row of the target table from crossover/points.csv (a loading.Table): per tau_m,
    band, cost measure and baseline.  [] when the points lack e_pos or tau_m."""
    if points is None or not points.has("tau_m", "method", "status", METRIC):
        return []
    rhs = equal.rhs_column(points)
    measures = [("time_us", "time_us")] + ([("rhs", rhs)] if rhs else [])
    flags = points.num("multirate") if points.has("multirate") else None
    parts = points.text("partition") if points.has("partition") else [""] * len(points)
    multirate = {}
    for i, m in enumerate(points.text("method")):
        flag = flags[i] if flags is not None else math.nan
        multirate[(m, parts[i])] = bool(flag) if math.isfinite(flag) else base_of(m).startswith(("mr-", "mri-", "arkode-mri"))
    by_measure = {measure: equal.lines_from(points, ["method", "partition"], [METRIC], measure=column, per="tau_m")
                  for measure, column in measures}
    if rhs:
        by_measure["rhs"] = {tau: equal.without_intervals(lines) for tau, lines in by_measure["rhs"].items()}
    out = []
    for tau in taus:
        for target in bands:
            for measure, column in measures:
                per = by_measure[measure]
                key = next((k for k in per if math.isclose(to_float(k), tau, rel_tol=1e-6)), None)
                for baseline in BASELINES:
                    if key is None:
                        out.append(dict(tau_m=tau, metric=METRIC, error_target=target, cost_measure=measure,
                                        cost_column=column, baseline=baseline, verdict=NOT_MEASURED,
                                        status="tau_m not in these results"))
                        continue
                    out.append(row_at(per[key], multirate, tau, target, measure, column, baseline))
    return out


def write_csv(path, rows):
    """targets.csv under a temporary name, renamed when complete (SPEC 6.5)."""
    write_rows_csv(path, TARGET_COLUMNS, rows)


def factor_cell(r):
    """One cell of the page's table: 'cvode: 3.1× [2.5, 3.6] (coverage 87.5 %), multirate wins',
    'esdirk: not reached', 'not measured' ..."""
    b = r["baseline"]
    if r["verdict"] == NOT_MEASURED:
        return NOT_MEASURED
    if r["status"] == "both reached":
        lo, hi = r.get("factor_ci95_low"), r.get("factor_ci95_high")
        text = "%s: %s" % (r.get("baseline_line", b), equal.factor_text(r["factor"], lo, hi))
        if r.get("factor_ci_level") is not None and lo is not None:
            text += " (coverage %s %%)" % fmt(100 * r["factor_ci_level"], 3)
        v = r["verdict"]
        return text + ", " + ("multirate wins" if v == "multirate" else "a tie" if v == "tie" else "%s wins" % v)
    if r["status"] == "multirate not reached":
        return "%s: multirate not reached, %s reaches it (%s)" % (b, r.get("baseline_line", b),
                                                                  cost_words(r, "baseline"))
    if r["status"] == "neither side reached":
        return "%s: not reached by either" % b
    if r["status"].endswith("not in the study"):
        return "%s: not in the study" % b
    return "%s: not reached (multirate alone reaches it)" % b


def cost_words(r, side):
    v = to_float(r.get("%s_cost" % side))
    unit = " µs" if r["cost_measure"] == "time_us" else " RHS eq."
    return "%s%s" % (fmt(v, 3), unit) if math.isfinite(v) else "–"


def table(rows):
    """The page's table: one line per (tau_m, band), wall time then RHS equivalents, each with
    its best multirate line and the factor over CVODE and over esdirk."""
    by = {}
    for r in rows:
        by.setdefault((r["tau_m"], r["error_target"]), {})[(r["cost_measure"], r["baseline"])] = r
    out = []
    for (tau, band), cells in by.items():
        line = [fmt(1e3 * tau, 3), fmt(band, 1)]
        for measure in ("time_us", "rhs"):
            first = cells.get((measure, BASELINES[0])) or {}
            if not first:
                line += ["–"] * (1 + len(BASELINES))
                continue
            if first.get("verdict") == NOT_MEASURED:
                line += [NOT_MEASURED] + [NOT_MEASURED] * len(BASELINES)
                continue
            mr = first.get("multirate_line")
            part = first.get("multirate_partition", "")
            line.append("%s%s (%s)" % (mr, "" if part in ("", "none") else " on %s" % part, cost_words(first, "multirate"))
                        if mr else "not reached")
            line += [factor_cell(cells[(measure, b)]) for b in BASELINES if (measure, b) in cells]
        out.append(line)
    return out


TABLE_HEADER = ["tau_m [ms]", "e_pos band", "best multirate (wall time)", "over CVODE (wall time)",
                "over esdirk (wall time)", "best multirate (RHS equivalents)", "over CVODE (RHS equivalents)",
                "over esdirk (RHS equivalents)"]
