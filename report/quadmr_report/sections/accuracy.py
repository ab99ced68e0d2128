"""Which method is cheapest at a given accuracy: the verdicts behind the work-precision
sentences and the recommendations of "What we found".

SPEC 3: comparisons are at equal accuracy on both sides (each method's cost interpolated on
its own points, quadmr_report.equal); a winner only when the factor's interval lies beyond
1.1 (beyond 1.2 without one); the runner-up is the best method of *another family* (mr-euler-forward
against mr-euler-interp says nothing about multirate against single-rate).  Decades start
at 1e-1: errors of 10 % to 200 % are not accuracies anyone integrates for.
"""

import math

import numpy as np

from .. import equal, stats
from ..markup import fmt

FIRST_DECADE = -1  # 1e-1
METRIC_NAMES = {"e_pos": "e_pos (max position relative error)",
                "error": "global state error (scaled max norm)"}
METRIC_SHORT = {"e_pos": "e_pos", "error": "global error"}


def point_label(method, partition):
    """'rk4', 'mr-euler-forward/m=2 on paper': single-rate names need no partition."""
    if partition in ("", "none") and not method.startswith(("mr-euler", "arkode-mri", "mri-adaptive")):
        return method
    return "%s on %s" % (method, partition)


def wp_points(sub, metric, cost_col):
    """The ok points of one scenario as dicts: label, method, family, err, cost, spread.
    spread is the run-to-run spread the study measured (median against min), 0 if none."""
    if not sub.has(metric):
        return []
    err = sub.num(metric)
    # Timed costs are the median with its 95 % interval when the study wrote them (SPEC 3).
    vcol, lcol, hcol = equal.timed_cost_columns(sub) if cost_col == "time_us" else (cost_col, None, None)
    cost = sub.num(vcol)
    low, high = (sub.num(lcol), sub.num(hcol)) if lcol else (None, None)
    status = sub.text("status")
    parts = sub.text("partition") if sub.has("partition") else [""] * len(sub)
    par = sub.num("parameter") if sub.has("parameter") else np.full(len(sub), np.nan)
    out = []
    for i, method in enumerate(sub.text("method")):
        if status[i].lower() != "ok" or not (np.isfinite(err[i]) and err[i] > 0 and np.isfinite(cost[i])):
            continue
        lo = float(low[i]) if low is not None and np.isfinite(low[i]) else None
        hi = float(high[i]) if high is not None and np.isfinite(high[i]) else None
        if cost_col != "time_us":
            lo = hi = float(cost[i])  # a count is deterministic
        out.append(dict(label=point_label(method, parts[i]), method=method, family=stats.family(method, parts[i]),
                        partition=parts[i], err=float(err[i]), cost=float(cost[i]), low=lo, high=hi,
                        parameter=float(par[i])))
    return out


def lines_of(points):
    """{(method, partition): [equal.point]}: each method's own curve."""
    out = {}
    for p in points:
        out.setdefault((p["method"], p["partition"]), []).append(
            equal.point(p["err"], p["cost"], p.get("low"), p.get("high"), p["parameter"]))
    return out


def decade_verdict(points, k):
    """The verdict at error 10^k by SPEC 3's rule (equal): each method's cost to reach error
    <= 10^k on its own lower envelope (interpolated between the two runs that bracket it, or
    a cheaper run already that accurate), the cheapest against the cheapest of
    another family; the methods of another family that are not reached there and whose
    sweep stops short of it on the tight side while being cheaper are named."""
    target = 10.0 ** k
    by_key = {(p["method"], p["partition"]): p for p in points}
    lines = lines_of(points)
    reached, missed = equal.rank(lines, target)
    fam = {key: stats.family(*key) for key in lines}
    cmp = equal.compare(reached, lambda a, b: fam[a] == fam[b])
    if cmp is None:
        return None

    def entry(kc):
        key, c = kc
        return dict(by_key[key], cost=c.value, low=c.low, high=c.high, parameter=c.parameter)
    win = entry(cmp["best"])
    runner = entry(cmp["runner"]) if cmp["runner"] else None
    verdict = {"winner": "win", "tie": "tie", "alone": "alone"}[cmp["verdict"]]
    short = []
    for key in missed:
        pts = lines[key]
        finest = min(pts, key=lambda p: p["err"])
        if finest["err"] > target and fam[key] != win["family"] and finest["cost"] < win["cost"]:
            short.append(dict(by_key[key], reached=finest["err"], cost=finest["cost"]))
    return dict(k=k, win=win, runner=runner, verdict=verdict, ratio=cmp["factor"], low=cmp["low"],
                high=cmp["high"], short=sorted(short, key=lambda p: p["cost"]))


def decade_verdicts(points, first=FIRST_DECADE):
    """One verdict per decade from 10^first down to the most accurate point."""
    if not points:
        return []
    lo = math.floor(math.log10(min(p["err"] for p in points)))
    return [v for v in (decade_verdict(points, k) for k in range(first, lo - 1, -1)) if v]


def verdict_sentence(v, metric, unit):
    """The decade's verdict as one sentence; the accuracy it is made at comes first."""
    w, r = v["win"], v["runner"]
    head = "%s = 1e%d: " % (METRIC_SHORT.get(metric, metric), v["k"])
    ftext = equal.factor_text(v["ratio"], v.get("low"), v.get("high"))
    if v["verdict"] == "tie":
        s = head + "tie between %s (%s %s) and %s (%s %s): %s apart, within the tie rule" % (
            w["label"], fmt(w["cost"], 3), unit, r["label"], fmt(r["cost"], 3), unit, ftext)
    elif v["verdict"] == "win":
        s = head + "cheapest is %s (parameter ≈ %s) at %s %s; the best other family, %s, needs %s %s, factor %s" % (
            w["label"], fmt(w["parameter"], 3), fmt(w["cost"], 3), unit, r["label"], fmt(r["cost"], 3), unit, ftext)
    else:
        s = head + "only %s reaches it (%s %s); no other family's sweep brackets it" % (
            w["label"], fmt(w["cost"], 3), unit)
    for p in v["short"][:2]:
        s += "; %s's sweep stops short (its best error %s, at %s %s), so it is not compared here" % (
            p["method"], fmt(p["reached"], 2), fmt(p["cost"], 3), unit)
    return s + "."


def partition_ranking(points, k):
    """The multirate partitions by their cheapest line at error 10^k (any strategy and m),
    each line's cost interpolated on its own points (SPEC 3): [(partition, entry)], cheapest first."""
    mr = [p for p in points if p["family"] in ("mr-euler", "arkode-mri", "mri-adaptive") and p["partition"] not in ("", "none")]
    reached, _ = equal.rank(lines_of(mr), 10.0 ** k)
    best = {}
    for (method, part), c in reached:
        if part not in best or c.value < best[part]["cost"]:
            best[part] = dict(method=method, partition=part, cost=c.value, low=c.low, high=c.high)
    return sorted(best.items(), key=lambda kv: kv[1]["cost"])


def partition_sentence(points, metric, suggested, decades):
    """Which candidate partition's multirate runs are cheapest at equal accuracy, per decade,
    and whether the eigen study's suggested partition is that one."""
    out = []
    for k in decades:
        rank = partition_ranking(points, k)
        if not rank:
            continue
        (p1, b1) = rank[0]
        text = "%s = 1e%d: %s (%s, %s µs)" % (METRIC_SHORT.get(metric, metric), k, p1, b1["method"], fmt(b1["cost"], 3))
        if len(rank) > 1 and equal.verdict(*equal.factor(
                equal.Cost(b1["cost"], b1["low"], b1["high"]),
                equal.Cost(rank[1][1]["cost"], rank[1][1]["low"], rank[1][1]["high"]))) == "tie":
            text += ", tied with %s (%s µs)" % (rank[1][0], fmt(rank[1][1]["cost"], 3))
        if suggested and any(p["partition"] == suggested for p in points):
            text += "; the suggested partition %s" % ("is it" if p1 == suggested else "ranks %s" % (
                "%d of %d" % ([r[0] for r in rank].index(suggested) + 1, len(rank)) if suggested in dict(rank)
                else "nowhere (no run reaches it)"))
        out.append(text)
    return "; ".join(out)
