"""Which method is cheapest at a given accuracy: the verdicts behind the work-precision
sentences and the recommendations of "What we found".

SPEC 3: comparisons are at equal accuracy; two costs within max(20 %, their measured
spread) are a tie; the runner-up is the best method of *another family* (mr-euler-forward
against mr-euler-interp says nothing about multirate against single-rate).  Decades start
at 1e-1: errors of 10 % to 200 % are not accuracies anyone integrates for.
"""

import math

import numpy as np

from .. import stats
from ..markup import fmt

FIRST_DECADE = -1  # 1e-1
METRIC_NAMES = {"e_pos": "e_pos (max position relative error, SPEC 3)",
                "error": "global state error (scaled max norm, SPEC 3)"}
METRIC_SHORT = {"e_pos": "e_pos", "error": "global error"}


def point_label(method, partition):
    """'rk4', 'mr-euler-forward/m=2 on paper': single-rate names need no partition."""
    if partition in ("", "none") and not method.startswith(("mr-euler", "arkode-mri")):
        return method
    return "%s on %s" % (method, partition)


def wp_points(sub, metric, cost_col):
    """The ok points of one scenario as dicts: label, method, family, err, cost, spread.
    spread is the run-to-run spread the study measured (median against min), 0 if none."""
    if not sub.has(metric):
        return []
    err, cost = sub.num(metric), sub.num(cost_col)
    status = sub.text("status")
    parts = sub.text("partition") if sub.has("partition") else [""] * len(sub)
    med = sub.num("time_us_median") if cost_col == "time_us" and sub.has("time_us_median") else None
    out = []
    for i, method in enumerate(sub.text("method")):
        if status[i].lower() != "ok" or not (np.isfinite(err[i]) and err[i] > 0 and np.isfinite(cost[i])):
            continue
        spread = abs(med[i] / cost[i] - 1.0) if med is not None and cost[i] > 0 and np.isfinite(med[i]) else 0.0
        out.append(dict(label=point_label(method, parts[i]), method=method, family=stats.family(method),
                        partition=parts[i],
                        err=float(err[i]), cost=float(cost[i]), spread=spread,
                        parameter=sub.text("parameter")[i] if sub.has("parameter") else ""))
    return out


def cheapest(points):
    return min(points, key=lambda p: p["cost"]) if points else None


def decade_verdict(points, k):
    """The verdict at error <= 10^k: the winner, the best of another family, tie or win,
    and the methods whose sweeps stop short of the decade although they are cheaper."""
    reach = [p for p in points if p["err"] <= 10.0 ** k]
    win = cheapest(reach)
    if win is None:
        return None
    runner = cheapest([p for p in reach if p["family"] != win["family"]])
    verdict = "alone"
    if runner is not None:
        verdict = "tie" if stats.cost_verdict(win["cost"], runner["cost"], win["spread"],
                                              runner["spread"]) == "tie" else "win"
    # A method of another family whose sweep ends above 10^k while its finest point is still
    # cheaper than the winner: a finer step might have won, so the verdict says it was not compared.
    short = []
    for method in sorted(set(p["method"] for p in points)):
        mine = [p for p in points if p["method"] == method]
        finest = min(mine, key=lambda p: p["err"])
        if finest["err"] > 10.0 ** k and finest["family"] != win["family"] and finest["cost"] < win["cost"]:
            short.append(dict(finest, reached=finest["err"]))
    return dict(k=k, win=win, runner=runner, verdict=verdict,
                ratio=runner["cost"] / win["cost"] if runner else math.nan,
                tol=stats.tie_tolerance(win["spread"], runner["spread"] if runner else 0.0),
                short=sorted(short, key=lambda p: p["cost"]))


def decade_verdicts(points, first=FIRST_DECADE):
    """One verdict per decade from 10^first down to the most accurate point."""
    if not points:
        return []
    lo = math.floor(math.log10(min(p["err"] for p in points)))
    return [v for v in (decade_verdict(points, k) for k in range(first, lo - 1, -1)) if v]


def verdict_sentence(v, metric, unit):
    """The decade's verdict as one sentence; the accuracy it is made at comes first."""
    w, r = v["win"], v["runner"]
    head = "%s ≤ 1e%d: " % (METRIC_SHORT.get(metric, metric), v["k"])
    if v["verdict"] == "tie":
        s = head + "tie between %s (%s %s) and %s (%s %s): %.2f× apart, within the tie rule's %d %%" % (
            w["label"], fmt(w["cost"], 3), unit, r["label"], fmt(r["cost"], 3), unit, v["ratio"],
            round(100 * v["tol"]))
    elif v["verdict"] == "win":
        s = head + "cheapest is %s (parameter %s) at %s %s; the best other family, %s, needs %s %s (%.1f× more)" % (
            w["label"], fmt(w["parameter"]), fmt(w["cost"], 3), unit, r["label"], fmt(r["cost"], 3), unit, v["ratio"])
    else:
        s = head + "only %s reaches it (%s %s); no other family does" % (w["label"], fmt(w["cost"], 3), unit)
    for p in v["short"][:2]:
        s += "; %s's sweep stops short (its best error %s, at %s %s), so it is not compared here" % (
            p["method"], fmt(p["reached"], 2), fmt(p["cost"], 3), unit)
    return s + "."


def outcome(v):
    """What a reader should use in that decade: ('win', winner family) or ('tie', families)."""
    if v["verdict"] == "tie":
        return ("tie", tuple(sorted((v["win"]["family"], v["runner"]["family"]))))
    return ("win", (v["win"]["family"],))


def bands(verdicts):
    """Consecutive decades with the same outcome merged: [(first k, last k, outcome, verdicts)]."""
    out = []
    for v in verdicts:
        o = outcome(v)
        if out and out[-1][2] == o:
            out[-1][1] = v["k"]
            out[-1][3].append(v)
        else:
            out.append([v["k"], v["k"], o, [v]])
    return out


def band_sentence(band, metric):
    """A plain recommendation for one accuracy band, at equal accuracy, ties said as ties."""
    first, last, (kind, fams), vs = band
    where = "%s ≤ 1e%d" % (METRIC_SHORT.get(metric, metric), first) if first == last else \
        "%s from 1e%d down to 1e%d" % (METRIC_SHORT.get(metric, metric), first, last)
    if kind == "tie":
        return "%s: %s and %s tie (costs within the tie rule at every decade of the band); either will do." % (
            where, fams[0], fams[1])
    ratios = [v["ratio"] for v in vs if math.isfinite(v["ratio"])]
    lead = (" (%.1f× to %.1f× cheaper than the best other family)" % (min(ratios), max(ratios))
            if len(ratios) > 1 and min(ratios) != max(ratios) else
            " (%.1f× cheaper than the best other family)" % ratios[0] if ratios else
            " (no other family reaches it)")
    best = vs[0]["win"]["label"]
    return "%s: use %s%s%s." % (where, fams[0], lead, "" if best == fams[0] else ", e.g. %s" % best)


def partition_ranking(points, k):
    """The multirate partitions by the cost of their cheapest run reaching error <= 10^k
    (any strategy and m): [(partition, point)], cheapest first."""
    best = {}
    for p in points:
        if p["family"] in ("mr-euler", "arkode-mri") and p["err"] <= 10.0 ** k and p["partition"] not in ("", "none"):
            if p["partition"] not in best or p["cost"] < best[p["partition"]]["cost"]:
                best[p["partition"]] = p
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
        text = "%s ≤ 1e%d: %s (%s, %s µs)" % (METRIC_SHORT.get(metric, metric), k, p1, b1["method"], fmt(b1["cost"], 3))
        if len(rank) > 1 and stats.cost_verdict(b1["cost"], rank[1][1]["cost"], b1["spread"], rank[1][1]["spread"]) == "tie":
            text += ", tied with %s (%s µs)" % (rank[1][0], fmt(rank[1][1]["cost"], 3))
        if suggested and any(p["partition"] == suggested for p in points):
            text += "; the suggested partition %s" % ("is it" if p1 == suggested else "ranks %s" % (
                "%d of %d" % ([r[0] for r in rank].index(suggested) + 1, len(rank)) if suggested in dict(rank)
                else "nowhere (no run reaches it)"))
        out.append(text)
    return "; ".join(out)
