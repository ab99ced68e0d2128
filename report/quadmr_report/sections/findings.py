"""Section "What we found": the answers, each generated from another section's numbers.

It opens with what a reader comes for: which integrator to use at which accuracy, at
equal accuracy, ties said as ties; then the partition finding that explains several
others; then the paper's own claims.  Each finding is stated here once; the sections
below hold the numbers behind it.
"""

import math

from ..common import CONTROL_PAGE, to_float

from . import accuracy, advice, scale
from .. import equal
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
    """The 12-state model's rows of "Use this when" as sentences: SPEC 3's rule in the rows'
    one metric (advise's: e_pos), named in every sentence."""
    rows = [r for r in f.get("advice", []) if r["model"] == "quadrotor"]
    if not rows:
        return []
    items = []
    for rs in advice.merged(rows):
        r = rs[0]
        metric = r.get("metric") or "error"
        band = "%s ≤ %s" % (metric, fmt(r["error_target"], 1)) if len(rs) == 1 else "%s from %s to %s" % (
            metric, fmt(r["error_target"], 1), fmt(rs[-1]["error_target"], 1))
        if r["verdict"] == equal.NOT_REACHED:
            items.append("%s: no method's sweep reaches it%s." % (band, "" if not r.get("rhs_measure") else
                                                                    " (in wall time nor in RHS equivalents)"))
            continue
        who = advice.label((r["method"], r.get("partition", "")))
        fl = [equal.factor_text(x.get("factor"), x.get("factor_ci95_low"), x.get("factor_ci95_high"))
              for x in rs if x.get("runner_up")]
        fs = fl[0] if len(set(fl)) == 1 else "%s to %s" % (fl[0], fl[-1]) if fl else ""
        if not r.get("runner_up"):
            items.append("%s: use %s (%s); no other family reaches it." % (band, who, r.get("settings", "")) + advice.rhs_words(rs))
        elif r["verdict"] == "winner":
            items.append("%s: use %s (%s), cheaper than the best other family, %s, by %s." % (
                band, who, r.get("settings", ""), advice.label((r["runner_up"], r.get("runner_up_partition", ""))), fs) + advice.rhs_words(rs))
        else:
            items.append("%s: %s and %s tie (%s); either will do." % (
                band, who, advice.label((r["runner_up"], r.get("runner_up_partition", ""))), fs) + advice.rhs_words(rs))
    intro = ("Which integrator to use on the 12-state model (%s; cheapest by median wall time, then the same band in "
             "RHS equivalents, at equal accuracy in "
             "%s, as quadmr advise ranks; a winner only when the factor's whole interval lies "
             "beyond 1.1, beyond 1.2 without an interval; the runner-up is the best method of another family):"
             % (rows[0]["context"], advice.METRIC_WORDS.get(rows[0].get("metric"), rows[0].get("metric") or "error")))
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
             "Euler's global error at h = %s s, %s (their e_pos: %s to %s): neither the strategy nor m changes "
             "it" % (
                 fmt(H, 3), n, part, " (scenario %s)" % scen if scen and scen != "step" else "", fmt(H, 3),
                 fmt(err, 3), pct(lo, 3), pct(hi, 3)))
        if len(mine) > 1:
            s += " (the same at H = %s s)" % ", ".join(fmt(x[1], 3) for x in mine[1:])
        if fm and fm["state"] not in rep.paper["partition"]["fast"]:
            s += ("; points.csv does not say in which state; the fastest mode's state, %s, is slow in `%s`" % (
                fm["state"], part))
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


def predictor_means(settings, group):
    """{variant: mean rmse_x} of one predictors group of control/summary.json: 'mr-euler-forward'
    (its best dt_m), 'rk4', 'euler', 'kinematic' (each at its best dt_m), 'no-model', 'replay'."""
    out = {}
    for name, v in settings.items():
        if not name.startswith(group + "/") or not isinstance(v, dict):
            continue
        rest = name[len(group) + 1:]
        mean = to_float((v.get("rmse_x") or {}).get("mean"))
        if not math.isfinite(mean):
            continue
        head = rest.split("/")[0]
        key = ("no-model" if rest == "no-model" else "replay" if "replay" in rest else
               "mr-euler-forward" if head.startswith("dt_m=") else head)
        out[key] = min(out.get(key, math.inf), mean)
    return out


def control_item(rep):
    """One line on what the control gain is owed to, from control/summary.json: the control
    study's own headline when it writes one, else the predictors family's means."""
    if rep.facts.get("control_headline"):  # the attribution, from the Control section
        return ["Control: " + rep.facts["control_headline"]]
    summary = rep.results.optional(rep.results.json, "control", "summary.json")
    if not isinstance(summary, dict):
        return []
    for key in ("headline", "attribution_headline"):
        if isinstance(summary.get(key), str) and summary[key]:
            return ["Control: " + summary[key]]
    att = summary.get("attribution")
    if isinstance(att, dict) and isinstance(att.get("sentence"), str):
        return ["Control: " + att["sentence"]]
    settings = summary.get("settings") if isinstance(summary.get("settings"), dict) else {}
    groups = sorted({n.split("/")[0] for n in settings if n.startswith("predictors=") and ":p:" in n})
    # The paper's case first: the step mission, P loop, 0.1 s latency.
    group = next((g for g in groups if g.endswith(":0.1") and "step" in g),
                 next((g for g in groups if g.endswith(":0.1")), groups[0] if groups else None))
    if group is None:
        return []
    means = predictor_means(settings, group)
    base, mr = means.get("no-model"), means.get("mr-euler-forward")
    if not (base and mr):
        return []
    gain = lambda v: 100.0 * (1.0 - v / base)  # noqa: E731  (percent lower RMSE than no-model; + is better)
    g = gain(mr)
    s = ("Control, what the gain is owed to (%s, %s runs per setting): the paper's multirate predictor %s the x "
         "error's RMSE by %s %% against no model" % (group.split("=", 1)[1], summary.get("runs_per_setting", "?"),
                                                   "lowers" if g >= 0 else "raises", fmt(abs(g), 3)))
    alt = [(k, gain(means[k]) - gain(mr)) for k in ("rk4", "euler") if k in means]
    if alt:
        s += "; rk4 or euler in its place change that by at most %s points" % fmt(max(abs(d) for _, d in alt), 2)
    if "kinematic" in means and g > 0:
        s += "; kinematic extrapolation without any model keeps %s %% of the gain" % fmt(
            100 * gain(means["kinematic"]) / g, 3)
    pd_group = group.replace(":p:", ":pd:")
    pd = predictor_means(settings, pd_group).get("no-model")
    if pd:
        s += ("; a PD loop without a model reaches RMSE %s against the P loop with the predictor's %s" % (
            fmt(pd), fmt(mr)))
    kin = 100 * gain(means["kinematic"]) / g if "kinematic" in means and g > 0 else None
    owed = g > 0 and alt and max(abs(d) for _, d in alt) < 1.0 and kin is not None and kin >= 80
    return [s + (". So the gain comes from predicting ahead, not from the multirate integrator." if owed else ".")]


def ul(items):
    return Raw("<ul>%s</ul>" % "".join("<li>%s</li>" % esc(i) for i in items))


def table2_item(rep):
    t = rep.facts.get("table2")
    eq = [v for v in rep.facts.get("table2_equal", []) if v["method"] == "euler"]
    if not t and not eq:
        return []
    s = "Table 2: "
    pc = (t or {}).get("paper_chosen")
    if pc:
        s += "the paper chose its seventh test (%s, H = %s, m = %s); " % (pc["strategy"], fmt(pc["H"]), pc["m"])
    if eq and any(v["has_bracket"] for v in eq):
        n = {k: sum(1 for v in eq if v["verdict"] == k) for k in ("single", "tie", "multirate", equal.NOT_REACHED)}
        rhs = [v for v in eq if v.get("rhs_verdict")]
        k = {x: sum(1 for v in rhs if v["rhs_verdict"] == x) for x in ("single", "tie", "multirate")}
        s += ("at each case's own e_pos, plain Euler at equal accuracy is faster than the multirate case in %d of %d "
              "cases, ties in %d and is slower in %d%s; %s." % (
                  n["single"], len(eq), n["tie"], n["multirate"],
                  " (%d not compared: no coarser Euler step brackets the case)" % n[equal.NOT_REACHED]
                  if n[equal.NOT_REACHED] else "",
                  "in RHS equivalents it needs fewer in %d of %d, ties in %d and needs more in %d" % (
                      k["single"], len(rhs), k["tie"], k["multirate"]) if rhs else
                  "in RHS equivalents not compared (no rhs_full_equivalents column)"))
    elif eq:
        s += "plain Euler is not compared at equal accuracy (these results lack its bracketing step)."
    else:
        s = s.rstrip("; ") + "."
    return [s]


def wall_time_and_rhs(rows, wins):
    """' in wall time; in RHS equivalents it pays in 2 of 20; of the 5 wall-time wins 1 survives
    against the same-code baseline (esdirk / erk-adaptive), 2 tie, 2 do not' ('' without RHS counts)."""
    rhs = [r for r in rows if r.get("rhs_measure")]
    if not rhs:
        return ""
    kinds = [(r.get("rhs_multirate_pays") or "").split(":")[0] for r in rhs]
    s = " in wall time; in RHS equivalents it pays in %d of %d" % (kinds.count("yes"), len(rhs))
    if wins:
        sv = [r.get("survives_same_code") for r in rows if (r.get("multirate_pays") or "").startswith("yes")]
        s += ("; of the %d wall-time wins %d survive against the same-code baseline (esdirk / erk-adaptive), %d tie "
              "with it, %d do not%s" % (wins, sv.count("yes"), sv.count("tie"), sv.count("no"),
                                        ", %d without a baseline that accurate" % (len(sv) - sv.count("yes") - sv.count("tie") - sv.count("no"))
                                        if len(sv) - sv.count("yes") - sv.count("tie") - sv.count("no") else ""))
    return s


def crossover_item(rep):
    """Where multirate pays on the rotor model, from the rows of "Use this when" (in e_pos,
    every tau_m), then the crossover study's own headline (its bands, global error)."""
    rows = [r for r in rep.facts.get("advice", []) if r["model"] == "quadrotor-rotors"
            and r["verdict"] != equal.NOT_REACHED]
    head = rep.facts.get("crossover")
    if not rows and not head:
        return []
    s = "Crossover (rotor model): "
    if rows:
        kinds = [(r, (r.get("multirate_pays") or "").split(":")[0]) for r in rows]
        yes = [r for r, k in kinds if k == "yes"]
        only = sum(1 for _, k in kinds if k == "only multirate")
        s += ("in %s, multirate pays in %d of %d reached (tau_m, accuracy) bands, ties in %d and does not pay in %d" % (
            " and ".join(sorted({r.get("metric") or "error" for r in rows})), len(yes), len(rows), sum(1 for _, k in kinds if k == "tie"), sum(1 for _, k in kinds if k == "no")))
        if only:
            s += "; in %d only a multirate sweep reaches the band (no single-rate run is that accurate)" % only
        dom = sum(1 for r in yes if r.get("dominant") and r.get("dominant") == r.get("method"))
        if dom:
            s += ("; in %d of these the multirate method reaches the band at a run already more accurate than it "
                  "(SPEC 3: its cost to reach error <= the band), more accurate and cheaper at once" % dom)
        if yes:
            s += " (%s)" % "; ".join("%s, error ≤ %s: %s" % (r["context"], fmt(r["error_target"], 1), r["multirate_pays"])
                                     for r in yes[:3])
        s += wall_time_and_rhs(rows, len(yes))
        s += ". "
    s += head or ""
    # Does a multirate win in wall time survive against the same-code baseline (and in RHS
    # equivalents)?  The crossover section's sentence from bands.csv.
    same_code = rep.facts.get("crossover_same_code")
    if same_code:
        s += " " + same_code
    targets = rep.facts.get("crossover_targets")
    if targets:
        counts = {}
        for status, _ in targets:
            counts[status] = counts.get(status, 0) + 1
        s += " Our targets (tau_m = 0.5 and 5 ms, e_pos, wall time): %s of %d (section “Where multirate pays”)." % (
            ", ".join("%d %s" % (n, k) for k, n in counts.items()), len(targets))
    return [s]


def scale_item(rep):
    g = rep.facts.get("scale_growth") or {}
    if not g:
        return []
    parts = ["%s %s from N = %d to %d" % (m, scale.growth_words(x["growth"]), x["ns"][0], x["ns"][-1])
             for m, x in g.items()]
    s = "Scale (swarm), cost per vehicle-step at the study's fixed settings: " + ", ".join(parts)
    rows = [r for r in rep.facts.get("advice", []) if r["model"] == "swarm" and r["verdict"] != equal.NOT_REACHED]
    if rows:
        r = rows[0]
        s += ("; at equal accuracy (%s, %s ≤ %s) the cheapest is %s%s" % (
            r["context"], r.get("metric") or "error", fmt(r["error_target"], 1), advice.label((r["method"], r.get("partition", ""))),
            " by %s over %s" % (equal.factor_text(r["factor"], r.get("factor_ci95_low"), r.get("factor_ci95_high")),
                                r["runner_up"]) if r.get("runner_up") else " (no other method reaches it)"))
        if r["verdict"] == "tie":
            s += ", a tie"
        s += " in wall time (in RHS equivalents: %s)" % advice.rhs_cell([r])
    return [s + "."]


def stability_items(f):
    return [f[k][1] for k in ("claim_hmax", "claim_region") if k in f]


def part_findings(rep, sec):
    """The answers a reader comes for; a study that did not run leaves its line out and says so."""
    f, absent = rep.facts, []
    recs = recommendation_items(f)
    for intro, items in recs:
        sec.add(tag("h3", "Which integrator, at which accuracy"), para(intro), ul(items))
    if not recs:
        absent.append("work-precision")
    lines = (table2_item(rep) + speedup_item(rep) + stability_items(f) + crossover_item(rep) + scale_item(rep)
             + [Raw('%s (<a href="%s">the control page</a>)' % (esc(c), CONTROL_PAGE)) for c in control_item(rep)])
    if lines:
        sec.add(tag("h3", "What the studies say"), ul(lines))
    part = partition_item(rep)
    if part:
        sec.add(tag("h3", "The partition"), ul(part))
    else:
        absent.append("eigen")
    bench = ["Benchmark: %s: %s (%s)." % (row[0], row[2], row[1]) for row in f.get("bench_ratios", [])[:3]]
    if bench:
        sec.add(tag("h3", "Benchmarks"), ul(bench))
    for key, study in (("table2", "table2"), ("claim_hmax", "stability"), ("speedup", "speedup"),
                       ("crossover", "crossover"), ("scale_growth", "scale"), ("bench_ratios", "bench")):
        if key not in f:
            absent.append(study)
    if not control_item(rep):
        absent.append("control")
    if absent:
        sec.add(para("Not summarised (no results): %s." % ", ".join(absent), "note"))
