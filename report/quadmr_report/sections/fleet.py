"""Section "Fleets" (study `fleet`, issue 34): the swarm where a fraction `active` of the
vehicles manoeuvre (SPEC 1.8).  At the largest N the study swept: per active fraction and
accuracy band the best single-rate and the best multirate line at equal accuracy (SPEC 3,
from the study's verdicts.csv), the issue's targets at N = 10^4 and e_pos 1e-3 (met or
not), and the batched kernels' cost per vehicle-step over N (costs.csv).  The "Use this
when" rows per active fraction come from fleet_contexts (called by advice.all_contexts).
"""

import math

from ..common import to_float
from .. import equal
from ..markup import Raw, esc, fmt, html_table, para

# Issue 34's targets at N = 10^4, e_pos (max over vehicles) 1e-3: the factor of mr-fleet
# over the best single-rate line at least 10 (active 0.01), 3 (0.1), and at active 1
# within 1.2x of the best (a factor of at least 1 / 1.2).
TARGET_N = 10000
TARGET_ERROR = 1e-3
TARGETS = ((0.01, 10.0), (0.1, 3.0), (1.0, 1 / 1.2))
# The batched euler kernel at N = 10^4 (float64, closed loop) beside crazyflow's published
# ~70 ns per vehicle-step (explicit Euler, float32, 10^5 worlds): the bound.
EULER_NS_TARGET = 35.0
FLAT_TOLERANCE = 0.10  # cost per vehicle-step at N = 10^5 within 10 % of N = 10^4
METRIC, MEASURE = "e_pos_max", "time_us"


def _num(r, k):
    return to_float(r.get(k, ""))


def largest_swept_n(rows):
    ns = [int(_num(r, "N")) for r in rows if math.isfinite(_num(r, "N"))]
    return max(ns) if ns else None


def verdict_rows(rows, n, metric=METRIC, measure=MEASURE):
    """{active: [row at each error target, loosest first]} at N = n."""
    out = {}
    for r in rows:
        if int(_num(r, "N")) == n and r.get("metric") == metric and r.get("cost_measure") == measure:
            out.setdefault(_num(r, "active"), []).append(r)
    return {a: sorted(v, key=lambda r: -_num(r, "error_target")) for a, v in sorted(out.items())}


def at_target(rows, n, active, target=TARGET_ERROR, metric=METRIC, measure=MEASURE):
    for r in verdict_rows(rows, n, metric, measure).get(active, []):
        if math.isclose(_num(r, "error_target"), target, rel_tol=1e-9):
            return r
    return None


def target_checks(rows):
    """[(active, goal, row or None, met: True/False/None)] at N = TARGET_N, e_pos 1e-3, wall
    time: factor = best single-rate cost / best multirate cost (> 1: multirate cheaper);
    met when the factor's lower end (or the factor without an interval) reaches the goal."""
    out = []
    for active, goal in TARGETS:
        r = at_target(rows, TARGET_N, active)
        if r is None or not math.isfinite(_num(r, "factor")):
            out.append((active, goal, r, None))
            continue
        low = _num(r, "factor_ci95_low")
        f = low if math.isfinite(low) else _num(r, "factor")
        out.append((active, goal, r, f >= goal))
    return out


def target_sentence(active, goal, r, met):
    want = ("at least %s× cheaper than the best single-rate line" % fmt(goal, 3) if goal >= 1 else
            "within %s× of the best single-rate line" % fmt(1 / goal, 3))
    if r is None:
        return "active %s: no verdict at N = %d, e_pos %s in these results (target: %s)." % (
            fmt(active, 3), TARGET_N, fmt(TARGET_ERROR, 1), want)
    if met is None:
        return "active %s: %s; target (%s) not measurable here." % (fmt(active, 3), r.get("verdict"), want)
    f = equal.factor_text(_num(r, "factor"), _num(r, "factor_ci95_low"), _num(r, "factor_ci95_high"))
    return "active %s: %s over %s is %s (single-rate cost / multirate cost at e_pos max ≤ %s m); target %s: %s." % (
        fmt(active, 3), r.get("best_multirate") or "–", r.get("best_single_rate") or "–", f, fmt(TARGET_ERROR, 1), want,
        "met" if met else "not met")


def cost_growth(costs, method, n_from=TARGET_N, n_to=10 * TARGET_N, column="ns_per_vehicle_step"):
    """The cost per vehicle-step of `method` at n_to over n_from (first active fraction's
    row), or None when either is missing."""
    def at(n):
        vals = [_num(r, column) for r in costs if r.get("method") == method and int(_num(r, "N")) == n
                and r.get("status") == "ok"]
        vals = [v for v in vals if math.isfinite(v) and v > 0]
        return vals[0] if vals else None
    a, b = at(n_from), at(n_to)
    return None if a is None or b is None else b / a


RHS_MEASURE = "rhs_evals"  # verdicts.csv's count measure (component evaluations)


def rhs_cell(r, any_rows):
    """A band's verdict in RHS equivalents: 'multirate: 3.1× (rk4 / mr-fleet/bs32)', 'not reached', or
    'not in these results' when verdicts.csv has no count rows at all."""
    if r is None:
        return "not reached" if any_rows else "no RHS-count rows in these results"
    f = _num(r, "factor")
    if not math.isfinite(f):
        return r.get("verdict") or equal.NOT_REACHED
    return "%s: %s× (%s / %s)" % (r.get("verdict", ""), fmt(f, 3), r.get("best_single_rate") or "–",
                                  r.get("best_multirate") or "–")


def part_fleet(rep, sec):
    vt = rep.results.table("fleet", "verdicts.csv")
    vt.require("fleet", "N", "active", "metric", "cost_measure", "error_target", "best_single_rate",
               "best_multirate", "factor", "verdict")
    vrows = vt.rows()
    n = largest_swept_n(vrows)
    body = []
    rhs_by = verdict_rows(vrows, n, METRIC, RHS_MEASURE)
    for active, rs in verdict_rows(vrows, n).items():
        mean = {round(_num(r, "error_target"), 12): r for r in verdict_rows(vrows, n, "e_pos_mean").get(active, [])}
        rhs = {round(_num(r, "error_target"), 12): r for r in rhs_by.get(active, [])}
        for r in rs:
            if r.get("verdict") == equal.NOT_REACHED:
                continue
            m = mean.get(round(_num(r, "error_target"), 12))
            body.append([fmt(active, 3), "≤ %s m" % fmt(_num(r, "error_target"), 1),
                         "%s (%s µs)" % (r.get("best_single_rate") or "–", fmt(_num(r, "single_rate_cost"), 3)),
                         "%s (%s µs)" % (r.get("best_multirate") or "–", fmt(_num(r, "multirate_cost"), 3)),
                         equal.factor_text(_num(r, "factor"), _num(r, "factor_ci95_low"), _num(r, "factor_ci95_high")),
                         r.get("verdict", ""), m.get("verdict", "") if m else "–",
                         rhs_cell(rhs.get(round(_num(r, "error_target"), 12)), bool(rhs_by))])
    sec.add(para("N = %s vehicles: per active fraction and error band, the cheapest single-rate and the cheapest "
                 "multirate line at equal accuracy in e_pos (max over vehicles, metres), wall time; the factor is "
                 "single-rate cost / multirate cost (above 1 multirate is cheaper), a winner only beyond SPEC 3's tie "
                 "rule; then the verdict in mean e_pos over vehicles, and the verdict in e_pos max in RHS equivalents "
                 "(component evaluations, exact counts: a winner beyond 1.2)." % (fmt(n) if n else "–")))
    sec.add(html_table(["active", "e_pos max ≤", "best single-rate", "best multirate",
                        "wall time: factor [95 % interval]", "wall time: verdict (e_pos max)",
                        "wall time: verdict (mean e_pos)", "RHS equivalents: verdict, factor (e_pos max)"], body))
    checks = target_checks(vrows)
    rep.facts["fleet_targets"] = [(a, g, met) for a, g, _, met in checks]
    sec.add(Raw("<p>Our targets (N = %d, e_pos %s m, wall time; the same band in RHS equivalents beside):</p>"
                "<ul>%s</ul>" % (TARGET_N, fmt(TARGET_ERROR, 1), "".join(
                    "<li>%s In RHS equivalents: %s.</li>" % (
                        esc(target_sentence(*c)),
                        esc(rhs_cell(at_target(vrows, TARGET_N, c[0], measure=RHS_MEASURE), True)))
                    for c in checks))))
    costs = rep.results.optional(rep.results.table, "fleet", "costs.csv")
    if costs is not None and costs.has("N", "method", "ns_per_vehicle_step"):
        crow = costs.rows()
        ns = sorted({int(_num(r, "N")) for r in crow})
        methods = []
        for r in crow:
            if r["method"] not in methods:
                methods.append(r["method"])
        first = {}
        for r in crow:
            first.setdefault((r["method"], int(_num(r, "N"))), r)
        table = [[m] + [fmt(_num(first[(m, k)], "ns_per_vehicle_step"), 3) if (m, k) in first else "–" for k in ns]
                 for m in methods]
        sec.add(para("Cost per vehicle-step [ns] of the batched lines at the study's cost setting (euler, heun and rk4 "
                     "at one fixed h, the adaptive lines at one rtol; one accepted step of one vehicle), median of the "
                     "timed runs, the first active fraction's row:"))
        sec.add(html_table(["method"] + ["N = %d" % k for k in ns], table))
        items = []
        for m in ("euler", "rk4"):
            g = cost_growth(crow, m)
            if g is not None:
                items.append("%s: N = %d against N = %d, %s× per vehicle-step (target within %d %%: %s)." % (
                    m, 10 * TARGET_N, TARGET_N, fmt(g, 3), round(100 * FLAT_TOLERANCE),
                    "met" if abs(g - 1) <= FLAT_TOLERANCE else "not met"))
        e = [r for r in crow if r["method"] == "euler" and int(_num(r, "N")) == TARGET_N]
        if e:
            c = _num(e[0], "ns_per_vehicle_step")
            items.append("batched euler at N = %d: %s ns per vehicle-step (float64, closed loop; target ≤ %s ns: %s; "
                         "crazyflow publishes about 70 ns on a CPU, float32)." % (
                             TARGET_N, fmt(c, 3), fmt(EULER_NS_TARGET, 3), "met" if c <= EULER_NS_TARGET else "not met"))
        if items:
            sec.add(Raw("<ul>%s</ul>" % "".join("<li>%s</li>" % esc(i) for i in items)))
    sec.add(para(Raw("Every line at every band, both metrics and both costs: %s; the points: %s; the costs, CPU time, "
                     "peak memory and mr-fleet's class histogram: %s." % (
                         rep.raw_link("fleet", "bands.csv"), rep.raw_link("fleet", "points.csv"),
                         rep.raw_link("fleet", "costs.csv"))), "note"))


def fleet_contexts(rep):
    """'Use this when' contexts, one per active fraction at the largest N of fleet/points.csv
    in one metric, advise's rule (advise_metric): e_pos max over vehicles, the mean only
    where the points have no max.  [] without it."""
    from .advice import contexts_from  # advice imports this module's function lazily too
    res = rep.results
    pts = res.optional(res.table, "fleet", "points.csv")
    if pts is None or not pts.has("N", "active", "method", "status", "e_pos_max", "e_pos_mean"):
        return []
    n = max(pts.num("N"))
    sub = pts.subset(i for i, v in enumerate(pts.num("N")) if v == n)
    ctxs = contexts_from(sub, "swarm", lambda v: ("fleet, N = %s, active %s" % (fmt(n), fmt(to_float(v), 3)),
                                                  "fleet (SPEC 1.8)"), "active", ("e_pos_max", "e_pos_mean"))
    return sorted(ctxs, key=lambda c: to_float(c.context.split("active ")[1]))
