"""Section "What we found": the answers, each generated from another section's numbers.

It opens with what a reader comes for: which integrator to use at which accuracy, at
equal accuracy, ties said as ties; then the partition finding that explains several
others; then the paper's own claims.  Each finding is stated here once; the sections
below hold the numbers behind it.
"""

import math

from . import accuracy
from .speedup import saving_words
from ..markup import Raw, esc, fmt, para, pct, tag


def primary(f):
    """The scenario and metric the recommendations use: the first scenario, e_pos when
    the study wrote it (Table 2's and Fig. 4's metric), else the global error."""
    wp = f.get("wp_verdicts") or {}
    for scen, by_metric in wp.items():
        for metric in ("e_pos", "error"):
            if by_metric.get(metric):
                return scen, metric, by_metric[metric]
    return None, None, []


def recommendation_items(f):
    scen, metric, verdicts = primary(f)
    if not verdicts:
        return []
    items = [accuracy.band_sentence(b, metric) for b in accuracy.bands(verdicts)]
    where = "scenario %s, " % scen if scen and scen != "all" else ""
    intro = ("Which integrator to use (%scheapest by wall time at equal accuracy in %s; two costs within "
             "max(20 %%, the measured spread) are a tie; the runner-up is the best method of another family):"
             % (where, accuracy.METRIC_NAMES[metric]))
    return [(intro, items)]


def hmax_range(f, partition):
    g = f.get("hmax_groups")
    if not g:
        return None
    groups, names = g
    if "partition" not in names:
        return None
    ip = names.index("partition")
    vals = [v for k, vs in groups.items() if k[ip] == partition for v in vs.values()]
    return (min(vals), max(vals)) if vals else None


def partition_item(rep):
    """`paper` leaves the fastest mode in the slow set (or not): what that explains, and
    which partition's multirate runs are cheapest at equal accuracy."""
    f, out = rep.facts, []
    fm = f.get("fastest_mode")
    fast = rep.paper["partition"]["fast"]
    if fm:
        inside = fm["state"] in fast
        s = ("The fastest closed-loop mode (Re λ = %s 1/s at t = %s s) lives mostly in %s, which the paper's "
             "partition puts in the %s group." % (fmt(fm["re"], 3), fmt(fm["t"]), fm["state"], "fast" if inside else "slow"))
        if not inside:
            limit = 2.0 / abs(fm["re"])
            hr = hmax_range(f, "paper")
            s += " An explicit Euler step on that mode is stable only for H ≤ 2/|λ| = %s s" % fmt(limit, 3)
            if hr:
                s += ("; the stability study's hmax on `paper` is %s s" % fmt(hr[0], 3) if fmt(hr[0], 3) == fmt(hr[1], 3)
                      else "; the stability study's hmax on `paper` lies between %s and %s s" % (fmt(hr[0], 3), fmt(hr[1], 3)))
            s += "."
            w = f.get("worst")
            if w:
                s += " The worst variable of Fig. 3 is %s%s." % (w[0], " (that state)" if w[0] == fm["state"] else "")
        out.append(s)
    out += first_step_items(rep, fm)
    scen, metric, _ = primary(f)
    pts = (f.get("wp_points") or {}).get((scen, metric))
    if pts:
        text = accuracy.partition_sentence(pts, metric, f.get("suggested_name"), range(accuracy.FIRST_DECADE, -4, -1))
        if text:
            out.append("Cheapest multirate partition at equal accuracy (any strategy and m): %s." % text)
        second = f.get("suggested_second")
        if second:
            out.append("The eigen study's second rule points to `%s`." % second)
    return out


def first_step_items(rep, fm):
    """Work-precision's runs whose global error is plain Euler's at the same step, whatever
    the strategy and m (issue 12, point 5: the 2.19 of work-precision).  One sentence per
    scenario, at the largest such H, with the other steps where it holds listed."""
    out, part = [], rep.paper["partition"].get("name", "paper")
    for scen, floors in sorted((rep.facts.get("wp_first_step") or {}).items()):
        mine = sorted((x for x in floors if x[0] == part), key=lambda x: -x[1])
        if not mine:
            continue
        _, H, err, n, lo, hi = mine[0]
        s = ("At H = %s s all %d multirate Euler runs on `%s`%s (every strategy and m) have exactly plain "
             "Euler's global error at h = %s s, %s (their e_pos: %s to %s): the error is made in the first slow "
             "Euler step, before any fast substep counts, so m does not change it" % (
                 fmt(H, 3), n, part, " (scenario %s)" % scen if scen and scen != "step" else "", fmt(H, 3),
                 fmt(err, 3), pct(lo, 3), pct(hi, 3)))
        if len(mine) > 1:
            s += " (the same at H = %s s)" % ", ".join(fmt(x[1], 3) for x in mine[1:])
        if fm and fm["state"] not in rep.paper["partition"]["fast"]:
            s += ("; points.csv does not say in which state, and the fastest mode's state, %s, is slow in `%s` "
                  "and starts from rest at its largest rate of change" % (fm["state"], part))
        out.append(s + ".")
    return out


def speedup_item(rep):
    f = rep.facts
    if "speedup" not in f:
        return []
    saving, e_pos = f["speedup"]
    s = ("Fig. 4's multirate run saves %s %% of RK4's time at equal step (paper's figure: %s %%), at e_pos %s "
         "against RK4's far smaller error." % (fmt(saving, 3), fmt(rep.paper["speedup"]["saving_percent"]),
                                               fmt(e_pos, 2) if e_pos is not None else "–"))
    if f.get("speedup_gap"):
        s += " " + f["speedup_gap"]
    texts = f.get("speedup_equal_texts")
    if texts:
        s += " " + " ".join(texts)
    elif f.get("speedup_equal"):
        eq = f["speedup_equal"]
        s += " At equal accuracy (%s = %s) the multirate run %s." % (eq[1], fmt(eq[2], 2), saving_words(eq[0]))
    else:
        s += " The saving at equal accuracy is not in speedup/summary.json (rerun the speedup study)."
    s += " (Numbers: section Speed-up.)"
    return [s]


def control_item(rep):
    f = rep.facts
    if f.get("control_headline"):  # the attribution, from control/summary.json (section Control)
        return ["Control: " + f["control_headline"]]
    if "control_rmse" not in f or not math.isfinite(f["control_rmse"][0]):
        return []
    pc = rep.paper["control"]
    # Without summary.json's attribution (an older study) nothing says whose gain it is.
    return ["Control: the paper's predictor at %s reduces the x error's RMSE by %s %% and its IAE by %s %% "
            "(the paper's: %s %% and %s %% at Δt_m = %s s); rerun the control study for what of it is the "
            "multirate integrator's." % (
                f.get("control_best"), fmt(f["control_rmse"][0], 3), fmt(f.get("control_iae", (None,))[0], 3),
                fmt(pc["rmse"]["improvement_percent"]), fmt(pc["iae"]["improvement_percent"]), fmt(pc["best_dt_m"]))]


def ul(items):
    return Raw("<ul>%s</ul>" % "".join("<li>%s</li>" % esc(i) for i in items))


def part_findings(rep, sec):
    """The answers a reader comes for; a study that did not run leaves its line out and says so."""
    f, absent = rep.facts, []
    recs = recommendation_items(f)
    for intro, items in recs:
        sec.add(tag("h3", "Which integrator, at which accuracy"), para(intro), ul(items))
    if not recs:
        absent.append("work-precision")
    part = partition_item(rep)
    if part:
        sec.add(tag("h3", "The partition"), ul(part))
    else:
        absent.append("eigen")
    claims = [f[k][1] for k in ("claim_hmax", "claim_region") if k in f]
    others = speedup_item(rep) + claims + control_item(rep)
    others += ["Benchmark: %s: %s (%s)." % (row[0], row[2], row[1]) for row in f.get("bench_ratios", [])[:3]]
    if others:
        sec.add(tag("h3", "The paper's claims, checked"), ul(others))
    for key, study in (("claim_hmax", "stability"), ("speedup", "speedup"), ("control_rmse", "control"),
                       ("bench_ratios", "bench")):
        if key not in f:
            absent.append(study)
    if absent:
        sec.add(para("Not summarised (no results): %s." % ", ".join(absent), "note"))
