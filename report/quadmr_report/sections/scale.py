"""Section "Scale": the swarm of SPEC 1.7 from 1 to 10,000 vehicles (study `scale`)."""

import math
from collections import OrderedDict

import numpy as np

from ..common import to_float
from .. import equal
from . import advice
from ..markup import Raw, esc, fmt, html_table, para
from ..plotting import method_style, outside_legend, subplots

# The methods whose cost per vehicle-step issue 15 expects flat from N = 10 on.
FLAT_METHODS = ("rk4", "cvode/klu", "cvode/gmres")
FLAT_TOLERANCE = 0.10


def ok_rows(rows):
    return [r for r in rows if r.get("status") == "ok" and math.isfinite(to_float(r.get("ms_per_vehicle")))]


def cost_curves(rows):
    """method -> (N ascending, ms per vehicle), from the rows that ran."""
    curves = OrderedDict()
    for r in ok_rows(rows):
        curves.setdefault(r["method"], []).append((int(r["N"]), to_float(r["ms_per_vehicle"])))
    return OrderedDict((m, tuple(np.array(v) for v in zip(*sorted(pts)))) for m, pts in curves.items())


def cheapest_by_n(rows, methods=None):
    """N -> (method, ms per vehicle) of the cheapest run at that N (among `methods` if given)."""
    best = {}
    for r in ok_rows(rows):
        if methods is not None and r["method"] not in methods:
            continue
        n, cost = int(r["N"]), to_float(r["ms_per_vehicle"])
        if n not in best or cost < best[n][1]:
            best[n] = (r["method"], cost)
    return OrderedDict(sorted(best.items()))


def flatness(rows, method, n_min=10, column="us_per_vehicle_step"):
    """The cost per vehicle-step of `method` over N >= n_min: dict(growth = cost at the
    largest N / cost at the smallest, spread = max / min, ns) or None with fewer than two
    sizes.  Growth is what "grows" means (below 1 it shrinks); spread is how far from flat."""
    pts = sorted((int(r["N"]), to_float(r.get(column))) for r in ok_rows(rows)
                 if r["method"] == method and int(r["N"]) >= n_min)
    pts = [(n, c) for n, c in pts if math.isfinite(c) and c > 0]
    if len(pts) < 2:
        return None
    costs = [c for _, c in pts]
    return dict(growth=costs[-1] / costs[0], spread=max(costs) / min(costs), ns=[n for n, _ in pts],
                first=costs[0], last=costs[-1])


def dense_limit(rows):
    """(largest N dense ran at, [(N, status, reason)] of the dense rows that did not run)."""
    dense = [r for r in rows if r["method"] == "cvode/dense"]
    ran = [int(r["N"]) for r in ok_rows(dense)]
    stopped = sorted((int(r["N"]), r["status"], r.get("reason", "")) for r in dense if r["status"] != "ok")
    return (max(ran) if ran else None), stopped


def growth_words(g):
    """'grows 1.18×', 'shrinks to 0.97× (3 % less)', 'is unchanged' (to three digits)."""
    if fmt(g, 3) == "1":
        return "is unchanged (1×)"
    return "grows %s×" % fmt(g, 3) if g > 1 else "shrinks to %s× (%s %% less)" % (fmt(g, 3), fmt(100 * (1 - g), 2))


def flat_sentence(method, result, what="cost per vehicle-step"):
    if result is None:
        return "%s: fewer than two sizes from N = 10 ran." % method
    g, spread, ns = result["growth"], result["spread"], result["ns"]
    change = growth_words(g)
    verdict = ("flat within %d %% (max/min %s)" % (round(100 * FLAT_TOLERANCE), fmt(spread, 3))
               if spread <= 1 + FLAT_TOLERANCE else "not flat (max/min %s)" % fmt(spread, 3))
    return "%s: from N = %d to %d its %s %s (%s to %s µs); %s." % (
        method, ns[0], ns[-1], what, change, fmt(result["first"], 3), fmt(result["last"], 3), verdict)


def loglog_figure(curves, xlabel, ylabel):
    """One log-log line per method from {method: (xs, ys)}, the axes labelled."""
    fig, axs = subplots(w=6.4, h=4.2)
    ax = axs[0][0]
    for method, (xs, ys) in curves.items():
        ax.loglog(xs, ys, "-", label=method, lw=1.3, ms=4, **method_style(method))
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3, which="both")
    outside_legend(ax)  # beside the axes: the lines cross the whole plot
    return fig


def part_scale(rep, sec):
    tbl = rep.results.table("scale", "runs.csv").require("scale", "N", "method", "status", "ms_per_vehicle",
                                                         "us_per_vehicle_step")
    rows = list(tbl.rows())
    fig = loglog_figure(cost_curves(rows), "vehicles N", "wall time per vehicle [ms] (one run)")
    sec.add(rep.figure(fig, "scale_cost_per_vehicle",
                       "Cost per vehicle against N, log-log: a flat line is a cost per vehicle that does not "
                       "grow with the swarm; dense rises as its LU grows as N^3 until it stops."))
    limit, stopped = dense_limit(rows)
    sec.add(para("Dense runs up to N = %s; %s" % (limit if limit is not None else "–", "; ".join(
        "at N = %d it is %s (%s)" % (n, status, reason) for n, status, reason in stopped) or "it ran at every N.")))
    best = cheapest_by_n(rows)
    # No "cheapest method" per N here: these runs are at the study's fixed h, H and rtol, so their
    # errors differ by orders of magnitude; which method is cheapest is answered at equal accuracy
    # from precision.csv below (and in "Use this when").
    items = []
    for method in FLAT_METHODS:
        fl = flatness(rows, method)
        if fl is not None:
            rep.facts.setdefault("scale_growth", {})[method] = fl
        wall = flat_sentence(method, fl)
        cpu = flatness(rows, method, column="cpu_us_per_vehicle_step")
        if cpu is not None:
            wall += " In CPU time: %s×." % fmt(cpu["growth"], 3)
        items.append(wall)
    sec.add(Raw("<ul>%s</ul>" % "".join("<li>%s</li>" % esc(i) for i in items)))
    multirate = [m for m in ("mr-euler-forward", "arkode-mri", "mri-adaptive") if any(r["method"] == m for r in ok_rows(rows))]
    if multirate and best:
        n_max = max(best)
        at_max = [r for r in ok_rows(rows) if int(r["N"]) == n_max]
        costs = {r["method"]: to_float(r["ms_per_vehicle"]) for r in at_max}
        paths = {r["method"]: r.get("path", "") for r in at_max}
        # Like with like (issue 32): a method against rk4 on its own path (rk4 batched, rk4/scalar).
        def baseline(m):
            if paths.get(m) in ("scalar", "") and "rk4/scalar" in costs and paths.get("rk4") == "batched":
                return "rk4/scalar"
            return "rk4"
        said = ["%s costs %s× %s per vehicle" % (m, fmt(costs[m] / costs[baseline(m)], 3), baseline(m))
                for m in multirate if m in costs and baseline(m) in costs]
        if said:
            sec.add(para("At N = %d, at the study's fixed steps (not at equal accuracy), each against rk4 on its own "
                         "evaluation path: %s." % (n_max, "; ".join(said))))
    part_scale_paths(rep, sec, rows)
    sec.add(para(Raw("The cost is of one run at each N, not at equal accuracy: the methods run at the "
                     "study's fixed h, H and rtol. All rows, with set-up, CPU time, RHS evaluations per vehicle, "
                     "Jacobian non-zeros and peak memory: %s." % rep.raw_link("scale", "runs.csv")), "note"))


def path_pairs(rows):
    """[(method, N, batched CPU µs per vehicle-step, scalar one)] where runs.csv has both paths of a method
    (column `path`; the scalar row is labelled "<method>/scalar"), in method then N order."""
    cost = {}
    for r in ok_rows(rows):
        path = r.get("path", "")
        if path in ("batched", "scalar"):
            base = r["method"][:-len("/scalar")] if path == "scalar" and r["method"].endswith("/scalar") else r["method"]
            cost[(base, int(r["N"]), path)] = to_float(r.get("cpu_us_per_vehicle_step"))
    pairs = []
    for (method, n, path), c in sorted(cost.items()):
        other = cost.get((method, n, "scalar"))
        if path == "batched" and other is not None and c > 0 and math.isfinite(c) and math.isfinite(other):
            pairs.append((method, n, c, other))
    return pairs


def part_scale_paths(rep, sec, rows):
    """Both paths side by side where the data has both (issue 24's batched swarm)."""
    pairs = path_pairs(rows)
    if not pairs:
        return
    meta = rep.results.meta("scale")
    settings = meta.get("settings", {}) if isinstance(meta.get("settings"), dict) else {}
    which = settings.get("batched_path") or meta.get("batched_path") or "batched"
    body = [[m, fmt(n), fmt(b, 3), fmt(s, 3), fmt(s / b, 3)] for m, n, b, s in pairs]
    sec.add(para("Batched against scalar evaluation of the same integrator (CPU µs per vehicle-step, one run "
                 "each, this machine; the batched path ran as: %s). The batched path evaluates 8 vehicles per "
                 "vector block, so at N below 8 it pays for empty lanes." % which))
    sec.add(html_table(["method", "N", "batched", "scalar", "scalar / batched"], body))


# Accuracy targets (SPEC 3's global state error) at which the cheapest run is named.
PRECISION_TARGETS = (1e-3, 1e-6)


def precision_curves(rows):
    """method -> (ms per vehicle, global state error) from the points that ran, in sweep order (largest step
    or tolerance first): a line joins neighbouring parameters even where timing noise reorders the costs."""
    curves = OrderedDict()
    for r in rows:
        err, t_us, n = to_float(r.get("error")), to_float(r.get("time_us")), to_float(r.get("N"))
        if r.get("status") == "ok" and math.isfinite(err) and math.isfinite(t_us) and err > 0 and n > 0:
            curves.setdefault(r["method"], []).append((-to_float(r.get("parameter")), t_us / 1e3 / n, err))
    return OrderedDict((m, tuple(np.array(v) for v in list(zip(*sorted(pts)))[1:])) for m, pts in curves.items())


def precision_sentence(rep, n):
    """The swarm's rows of "Use this when" (the same rule, at equal accuracy) as one sentence per
    evaluation path: the rows compare lines of one path only (batched against batched, scalar
    against scalar), and every verdict names its path and metric."""
    base = "N = %s" % fmt(n)
    rows = [r for r in rep.facts.get("advice", []) if r["model"] == "swarm"
            and (r["context"] == base or r["context"].startswith(base + ","))]
    by_path = OrderedDict()
    for r in rows:
        by_path.setdefault(r["context"][len(base):].strip(", ") or "", []).append(r)
    sentences = []
    for path, rs in by_path.items():
        parts = []
        for r in rs:
            if r["verdict"] == equal.NOT_REACHED:
                continue
            who = r["method"] + ("" if r.get("partition") in ("", "none") else " on %s" % r["partition"])
            band = "%s ≤ %s" % (r.get("metric") or "error", fmt(r["error_target"], 1))
            if r.get("runner_up"):
                how = ("%s over %s" % (equal.factor_text(r["factor"], r.get("factor_ci95_low"),
                                                         r.get("factor_ci95_high")), r["runner_up"]))
                if r.get("near_threshold"):
                    how += " (near the threshold)"
                parts.append("%s: %s (%s), %s (in RHS equivalents: %s)" % (
                    band, who if r["verdict"] == "winner" else "tie, cheapest by median " + who, r.get("settings", ""),
                    how, advice.rhs_cell([r])))
            else:
                parts.append("%s: %s (%s), the only method of this path reaching it (in RHS equivalents: %s)" % (
                    band, who, r.get("settings", ""), advice.rhs_cell([r])))
        where = " on the %s" % path if path else ""
        if not parts:
            sentences.append("At N = %d%s no accuracy band is reached by any method's runs." % (n, where))
            continue
        sentences.append("At N = %d%s, the cheapest method at equal accuracy (median wall time to reach error ≤ the band "
                         "on each method's own runs; a winner only beyond the tie rule): %s." % (n, where, "; ".join(parts)))
    if not sentences:
        return "At N = %d no accuracy band is reached by any method's runs." % n
    if len(by_path) > 1:
        sentences.append("Each path is compared within itself: the batched path evaluates 8 vehicles per SIMD block, "
                         "so a batched method against a scalar one would measure the evaluation, not the method.")
    return " ".join(sentences)


def reference_check_sentence(meta):
    """The work-precision reference checked against an independent one (issue 32)."""
    c = meta.get("precision_reference_check")
    if not isinstance(c, dict):
        return ""
    err, epos = to_float(c.get("error_against_reference")), to_float(c.get("e_pos_against_reference"))
    if not (math.isfinite(err) and math.isfinite(epos)):
        return "The reference check (%s) did not run to the end: %s." % (c.get("method", "rk4"), c.get("status", ""))
    worst = max(err, epos)
    judged = ("at least 10× below every band judged (down to 1e-8): no verdict depends on which reference"
              if worst <= 1e-9 else "so a band within 10× of that difference may depend on which reference is used")
    return ("The reference (%s) checked against an independent one, %s at h = %s: they differ by %s in the global "
            "state error and %s in e_pos, %s." % (
                meta.get("precision_reference", "cvode at 1e-12"), c.get("method", "rk4"), fmt(to_float(c.get("h")), 3),
                fmt(err, 3), fmt(epos, 3), judged))


def part_scale_precision(rep, sec):
    tbl = rep.results.optional(rep.results.table, "scale", "precision.csv")
    if tbl is None:
        sec.add(para("The work-precision at N = 1000 is not in these results (scale/precision.csv is missing: "
                     "the study ran before it wrote one).", "note"))
        return
    tbl.require("scale", "N", "method", "status", "error", "time_us")
    rows = list(tbl.rows())
    n = int(to_float(rows[0]["N"]))
    fig = loglog_figure(precision_curves(rows), "wall time per vehicle [ms] (minimum of the timed runs)",
                        "global state error (scaled max norm) [-]")
    sec.add(rep.figure(fig, "scale_work_precision",
                       "Work-precision of the swarm at N = %d: each method's sweep of step or tolerance, error "
                       "against a tight cvode/klu reference, cost per vehicle; lower left is better." % n))
    sec.add(para(precision_sentence(rep, n), "finding"))
    part_scale_verdicts(rep, sec)
    check = reference_check_sentence(rep.results.meta("scale"))
    if check:
        sec.add(para(check, "note"))
    note = rep.results.meta("scale").get("precision_note")
    if note:
        sec.add(para("These results are from a quick run (%s)." % note, "note"))
    sec.add(para(Raw("All points, with RHS evaluations, steps and the CVODE counters: %s." %
                     rep.raw_link("scale", "precision.csv")), "note"))


# precision_verdicts.csv's cost measures: wall time (a factor with its interval) and RHS
# component evaluations (exact counts: no interval, a winner beyond 1.2).
VERDICT_MEASURES = (("time_us", "wall time"), ("rhs_evals", "RHS equivalents"))


def judged_verdict(r):
    """SPEC 3's verdict of a precision_verdicts.csv row, recomputed from its factor (single-rate
    cost / multirate cost) and, in wall time, its interval: 'multirate', 'single-rate', 'tie';
    one side alone reaching the band wins it (the study's verdict then names it)."""
    f = to_float(r.get("factor"))
    if not (math.isfinite(f) and f > 0):
        if not r.get("single_rate") and not r.get("multirate"):
            return equal.NOT_REACHED
        return "multirate" if not r.get("single_rate") else "single-rate"
    timed = r.get("cost_measure") == "time_us"
    lo, hi = to_float(r.get("factor_ci95_low")), to_float(r.get("factor_ci95_high"))
    lo, hi = (lo, hi) if timed and math.isfinite(lo) and math.isfinite(hi) else (None, None)
    if f >= 1:
        return "multirate" if equal.verdict(f, lo, hi) == "winner" else "tie"
    inv = equal.verdict(1 / f, 1 / hi if hi else None, 1 / lo if lo else None)
    return "single-rate" if inv == "winner" else "tie"


def verdict_cell(r):
    """'multirate: mr-euler-forward/m=4 1.33× [1.22, 1.44] over rk4 (coverage 50 %)' and the like."""
    if r is None:
        return "–"
    v = judged_verdict(r)
    mr, single = r.get("multirate", ""), r.get("single_rate", "")
    if v == equal.NOT_REACHED:
        return "not reached"
    f = to_float(r.get("factor"))
    if not math.isfinite(f):
        return "%s wins: %s alone reaches it" % (v, mr or single)
    timed = r.get("cost_measure") == "time_us"
    lo, hi = to_float(r.get("factor_ci95_low")), to_float(r.get("factor_ci95_high"))
    text = equal.factor_text(f, lo if timed else None, hi if timed else None).replace(" (no interval)", "")
    level = to_float(r.get("factor_ci_level"))
    if timed and math.isfinite(level):
        text += " (coverage %s %%)" % fmt(100 * level, 3)
    if to_float(r.get("near_threshold")) == 1:
        text += ", near the threshold"
    word = {"multirate": "multirate wins", "single-rate": "single-rate wins", "tie": "a tie"}[v]
    return "%s: %s / %s = %s" % (word, single, mr, text)


def part_scale_verdicts(rep, sec):
    """precision_verdicts.csv: per evaluation path, the cheapest multirate line against the
    cheapest single-rate line of the same path at equal accuracy, in wall time and RHS
    equivalents, in one metric (advise's: e_pos where the study wrote it)."""
    tbl = rep.results.optional(rep.results.table, "scale", "precision_verdicts.csv")
    if tbl is None or not tbl.has("N", "path", "metric", "cost_measure", "error_target", "verdict", "factor"):
        sec.add(para("No like-with-like verdicts: scale/precision_verdicts.csv is missing (a study older than the "
                     "per-path comparison).", "note"))
        return
    rows = [dict(r) for r in tbl.rows()]
    metrics = {r["metric"] for r in rows}
    metric = next((m for m in ("e_pos", "error") if m in metrics), None)
    if metric is None:
        return
    by = OrderedDict()
    for r in rows:
        if r["metric"] == metric:
            by.setdefault((r["N"], r["path"], to_float(r["error_target"])), {})[r["cost_measure"]] = r
    table = []
    for (n, path, target), cells in by.items():
        judged = [judged_verdict(cells[m]) if m in cells else equal.NOT_REACHED for m, _ in VERDICT_MEASURES]
        if all(v == equal.NOT_REACHED for v in judged):
            continue
        line = [fmt(to_float(n)), path, fmt(target, 1)] + [verdict_cell(cells.get(m)) for m, _ in VERDICT_MEASURES]
        last = table[-1] if table else None
        if last and last[:2] == line[:2] and last[3:] == line[3:]:  # consecutive bands alike: one row
            last[2] = "%s to %s" % (last[2].split(" to ")[0], line[2])
        else:
            table.append(line)
    if not table:
        return
    rep.facts["scale_verdicts"] = table
    sec.add(para(Raw(esc(
        "Like with like: per evaluation path (batched lines against batched, scalar against scalar), the cheapest "
        "multirate line against the cheapest single-rate line of that path at equal accuracy in %s (the cost to "
        "reach %s ≤ the band, SPEC 3), in wall time (factor single-rate / multirate with its interval and "
        "coverage) and in RHS equivalents (component evaluations, exact counts: a winner beyond 1.2), the verdict "
        "recomputed from the factor: " % (METRIC_WORDS.get(metric, metric), metric)) +
        rep.raw_link("scale", "precision_verdicts.csv") + ".")), html_table(
        ["N", "path", "%s ≤" % metric] + ["%s: verdict, single-rate / multirate = factor" % w for _, w in VERDICT_MEASURES],
        table))


METRIC_WORDS = {"e_pos": "e_pos", "error": "the global state error"}
