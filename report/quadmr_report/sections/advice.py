"""Section "Use this when": the answer first (issue 22).  For the 12-state model
(work-precision), the rotor model by tau_m (crossover) and the swarm (scale), per decade
of accuracy: the recommended integrator with its settings, its factor (with interval) over
the best method of another family, and whether multirate pays.  The same rows go to
results/advice.csv.  Every verdict is SPEC 3's rule from `equal`.

Accuracy here is "error <= E in every metric the study wrote" (e_pos and the global state
error): a method at e_pos 1e-1 with a global error of 2 has not reached 1e-1 (issue 22,
point 3), so its cost at E is the dearer of its two equal-accuracy costs.
"""

import csv
import math
import os

from .. import equal, stats
from ..common import to_float
from ..core import replace_atomically
from ..markup import Raw, esc, fmt, html_table, para, tag

METRICS = ("e_pos", "error")
# tau_m classes of SPEC 4.8's list: slow rotors (RotorPy's Crazyflie 0.072 s, PX4 SIH 0.05 s),
# the middle of the range, fast ones (Flightmare's 1e-4 s).
TAU_CLASSES = ((0.02, "slow rotors (tau_m ≥ 20 ms)"), (0.001, "medium rotors (1 ms ≤ tau_m < 20 ms)"),
               (0.0, "fast rotors (tau_m < 1 ms)"))
CSV_COLUMNS = ["model", "context", "class", "metric", "error_target", "cost_measure", "method", "partition",
               "settings", "parameter_name", "parameter", "basis", "cost", "cost_ci95_low", "cost_ci95_high",
               "runner_up", "runner_up_partition", "runner_up_cost", "factor", "factor_ci95_low",
               "factor_ci95_high", "interval", "verdict", "multirate", "multirate_pays", "multirate_best",
               "multirate_factor", "multirate_factor_ci95_low", "multirate_factor_ci95_high", "not_reached", "note",
               # Appended: the recommended line when it reaches E at a run already more accurate than
               # E (SPEC 3: that run's cost is its cost to reach error <= E) and wins there: it
               # dominates; the factor = the runner-up's cost at E / that run's cost.
               "dominant", "dominant_partition", "dominant_settings", "dominant_error", "dominant_cost",
               "dominant_cost_ci95_low", "dominant_cost_ci95_high", "dominance_factor",
               "dominance_factor_ci95_low", "dominance_factor_ci95_high"]


def tau_class(tau):
    return next(label for bound, label in TAU_CLASSES if tau >= bound)


def is_multirate(method, partition, flag=None):
    if flag is not None and math.isfinite(flag):
        return bool(flag)
    base = method.split("/")[0]
    if base.startswith("mr-euler"):
        return partition not in ("", "none")
    return base.startswith(("arkode-mri", "mri-"))


def label(key):
    method, partition = key[0], key[1]
    if partition in ("", "none"):
        # Multirate Euler without a fast state is explicit Euler by construction (SPEC 2).
        return "%s on none (plain Euler)" % method if method.startswith("mr-euler") else method
    return "%s on %s" % (method, partition)


def settings(key, cost, pname):
    """'h ≈ 0.0123 s' from the interpolated parameter (the equal-accuracy setting), or
    'h = 0.1 s' when the cost is a run's own (the setting that was run)."""
    unit = " s" if pname in ("h", "H") else ""
    if not math.isfinite(cost.parameter):
        return ""
    return "%s %s %s%s" % (pname or "parameter", "=" if math.isfinite(cost.run_err) else "≈",
                           fmt(cost.parameter, 3), unit)


def cost_text(c):
    if c.has_interval:
        return "%s µs [%s, %s]" % (fmt(c.value, 3), fmt(c.low, 3), fmt(c.high, 3))
    return "%s µs (no interval)" % fmt(c.value, 3)


class Context:
    """One model setting whose lines are compared: the 12-state model on a scenario, the rotor
    model at one tau_m, the swarm at one N."""

    def __init__(self, model, context, klass, lines, pnames, mr_flags, metrics):
        self.model, self.context, self.klass = model, context, klass
        self.lines, self.pnames, self.mr_flags, self.metrics = lines, pnames, mr_flags, metrics

    def multirate(self, key):
        return is_multirate(key[0], key[1], self.mr_flags.get(key))

    def targets(self):
        errs = [p["err"] for pts in self.lines.values() for p in pts]
        return equal.decade_targets(errs)


def dominant(key, cost, target, other):
    """The line `key` when its Cost at target is a run more accurate than target that wins
    over the Cost `other` by SPEC 3's rule: (key, cost, (factor, low, high)), else None."""
    d = equal.dominance(cost, other, target)
    return (key, cost, d) if d else None


def dominant_fields(ctx, dom):
    k, c, (f, lo, hi) = dom
    pname = ctx.pnames.get(k, "")
    return dict(dominant=k[0], dominant_partition=k[1],
                dominant_settings=("%s = %s%s" % (pname or "parameter", fmt(c.parameter, 3),
                                                  " s" if pname in ("h", "H") else "")),
                dominant_error=c.run_err, dominant_cost=c.value, dominant_cost_ci95_low=c.low,
                dominant_cost_ci95_high=c.high, dominance_factor=f, dominance_factor_ci95_low=lo,
                dominance_factor_ci95_high=hi)


def dominant_words(r):
    """'it reaches this error at a run more accurate than it (rtol = 0.1: error 0.00027), more accurate and
    1.66× [1.58, 2.4] cheaper than the runner-up'."""
    return ("it reaches this error at a run more accurate than it (%s: error %s), more accurate and %s cheaper "
            "than the runner-up" % (r.get("dominant_settings", ""), fmt(r.get("dominant_error"), 3),
                                    short_factor(r.get("dominance_factor"), r.get("dominance_factor_ci95_low"),
                                                 r.get("dominance_factor_ci95_high"))))


def band_row(ctx, target):
    """The advice at error <= target: a dict with the CSV columns (numbers as floats)."""
    reached, missed = equal.rank(ctx.lines, target)
    fam = {k: stats.family(k[0], k[1]) for k in ctx.lines}
    cmp = equal.compare(reached, lambda a, b: fam[a] == fam[b])
    row = dict(model=ctx.model, context=ctx.context, **{"class": ctx.klass}, metric="+".join(ctx.metrics),
               error_target=target, cost_measure="time_us", not_reached=len(missed))
    if cmp is None:
        row.update(verdict=equal.NOT_REACHED, basis=equal.NOT_REACHED, multirate_pays=equal.NOT_REACHED)
        return row
    key, c = cmp["best"]
    row.update(method=key[0], partition=key[1], settings=settings(key, c, ctx.pnames.get(key, "")),
               parameter_name=ctx.pnames.get(key, ""), parameter=c.parameter,
               basis="run" if math.isfinite(c.run_err) else "interpolated",
               cost=c.value, cost_ci95_low=c.low, cost_ci95_high=c.high, multirate=int(ctx.multirate(key)),
               verdict="winner" if cmp["verdict"] == "alone" else cmp["verdict"],
               interval="yes" if cmp["low"] is not None else "no",
               note="no other family reaches it" if cmp["verdict"] == "alone" else "")
    if cmp["runner"] is not None:
        rk, rc = cmp["runner"]
        row.update(runner_up=rk[0], runner_up_partition=rk[1], runner_up_cost=rc.value, factor=cmp["factor"],
                   factor_ci95_low=cmp["low"], factor_ci95_high=cmp["high"])
        dom = dominant(key, c, target, rc)
        if dom is not None:
            row.update(dominant_fields(ctx, dom))
    row.update(pays(ctx, reached))
    return row


def pays(ctx, reached):
    """Whether multirate pays at this accuracy: the best multirate line against the best
    single-rate one, by the same rule (a line reaching E at a run more accurate than E is
    ranked by that run's cost, SPEC 3, so a dominating line wins with its factor)."""
    return pays_at_equal_accuracy(ctx, reached)


def pays_at_equal_accuracy(ctx, reached):
    mr = [kc for kc in reached if ctx.multirate(kc[0])]
    sr = [kc for kc in reached if not ctx.multirate(kc[0])]
    has_mr = any(ctx.multirate(k) for k in ctx.lines)
    if not has_mr:
        return dict(multirate_pays="no multirate method in the study")
    if not mr:
        return dict(multirate_pays="no: no multirate method reaches it")
    if not sr:
        return dict(multirate_pays="only multirate: no single-rate run is that accurate", multirate_best=label(mr[0][0]))
    (mk, mc), (sk, sc) = mr[0], sr[0]
    if mc.value <= sc.value:
        f, lo, hi = equal.factor(mc, sc)
        v = equal.verdict(f, lo, hi)
        text = ("yes: %s over %s" if v == "winner" else "tie: %s over %s, within the rule") % (
            equal.factor_text(f, lo, hi), label(sk))
    else:
        f, lo, hi = equal.factor(sc, mc)
        v = equal.verdict(f, lo, hi)
        text = ("no: %s is %s cheaper" if v == "winner" else "tie: %s is %s cheaper, within the rule") % (
            label(sk), equal.factor_text(f, lo, hi))
        f, lo, hi = 1 / f, (1 / hi if hi else None), (1 / lo if lo else None)
    return dict(multirate_pays=text, multirate_best=label(mk), multirate_factor=f,
                multirate_factor_ci95_low=lo, multirate_factor_ci95_high=hi)


def contexts_from(tbl, model, klass_of, per, metrics_wanted=METRICS):
    """Contexts from a points table: one per value of `per` (scenario, tau_m, N)."""
    metrics = [m for m in metrics_wanted if tbl.has(m)]
    if not metrics or not tbl.has("method", "status"):
        return []
    by = equal.lines_from(tbl, ["method", "partition"], metrics, per=per) if per else \
        {"": equal.lines_from(tbl, ["method", "partition"], metrics)}
    pn = tbl.text("parameter_name") if tbl.has("parameter_name") else [""] * len(tbl)
    mrf = tbl.num("multirate") if tbl.has("multirate") else None
    parts = tbl.text("partition") if tbl.has("partition") else [""] * len(tbl)
    pnames, flags = {}, {}
    for i, mth in enumerate(tbl.text("method")):
        pnames[(mth, parts[i])] = pn[i]
        if mrf is not None:
            flags[(mth, parts[i])] = float(mrf[i])
    out = []
    for value, lines in by.items():
        name, klass = klass_of(value)
        out.append(Context(model, name, klass, lines, pnames, flags, metrics))
    return out


def all_contexts(rep):
    res, out = rep.results, []
    wp = res.optional(res.table, "work-precision", "points.csv")
    if wp is not None and wp.has("method", "status"):
        # The primary scenario: `step` (Table 2's and Fig. 4's) when present, else the first.
        if wp.has("scenario"):
            scen = wp.text("scenario")
            first = "step" if "step" in scen else scen[0]
            wp = wp.subset([i for i, s in enumerate(scen) if s == first])
        else:
            first = ""
        out += contexts_from(wp, "quadrotor", lambda v: ("12 states%s" % (", scenario %s" % first if first else ""),
                                                           "12-state model"), None)
    cx = res.optional(res.table, "crossover", "points.csv")
    if cx is not None and cx.has("tau_m"):
        ctxs = contexts_from(cx, "quadrotor-rotors", lambda v: ("tau_m = %s s" % fmt(to_float(v), 3),
                                                                 tau_class(to_float(v))), "tau_m")
        out += sorted(ctxs, key=lambda c: -to_float(c.context.split("=")[1].split()[0]))
    sc = res.optional(res.table, "scale", "precision.csv")
    if sc is not None and sc.has("N"):
        ctxs = contexts_from(sc, "swarm", lambda v: ("N = %s" % fmt(to_float(v)), "swarm"), "N")
        out += sorted(ctxs, key=lambda c: to_float(c.context.split("=")[1]))
    from .fleet import fleet_contexts  # the fleet study's rows (issue 34), one per active fraction
    out += fleet_contexts(rep)
    return out


def advice_rows(rep):
    rows = []
    for ctx in all_contexts(rep):
        for target in ctx.targets():
            rows.append(band_row(ctx, target))
    return rows


def write_csv(path, rows):
    """advice.csv under a temporary name, renamed when complete (SPEC 6.5): a signal or a
    full disk leaves the old file or none."""
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)

    def write(tmp):
        with open(tmp, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(CSV_COLUMNS)
            for r in rows:
                w.writerow(["" if r.get(c) is None else ("%.6g" % r[c] if isinstance(r.get(c), float) else r[c])
                            for c in CSV_COLUMNS])
    replace_atomically(path, write)


def merged(rows):
    """Consecutive bands of one context with the same recommendation and verdict as one
    display row: (first row, last row, [rows])."""
    out = []
    for r in rows:
        key = (r["context"], r.get("method"), r.get("partition"), r["verdict"], r.get("runner_up"),
               (r.get("multirate_pays") or "").split(":")[0], r.get("dominant"))
        if out and out[-1][0] == key and r["verdict"] != equal.NOT_REACHED:
            out[-1][1].append(r)
        else:
            out.append((key, [r]))
    return [rs for _, rs in out]


def band_text(rs):
    a, b = rs[0]["error_target"], rs[-1]["error_target"]
    return "≤ %s" % fmt(a, 1) if a == b else "%s to %s" % (fmt(a, 1), fmt(b, 1))


def span(vals, digits=3, suffix=""):
    vals = [v for v in vals if v is not None and math.isfinite(v)]
    if not vals:
        return "–"
    lo, hi = min(vals), max(vals)
    return ("%s%s" % (fmt(lo, digits), suffix)) if fmt(lo, digits) == fmt(hi, digits) else \
        "%s–%s%s" % (fmt(lo, digits), fmt(hi, digits), suffix)


def display_row(rs):
    r = rs[0]
    if r["verdict"] == equal.NOT_REACHED:
        return [band_text(rs), Raw("<i>not reached by any method</i>"), "", "", ""]
    name = label((r["method"], r.get("partition", "")))
    sets = "; ".join(x.get("settings", "") for x in rs if x.get("settings")) if len(rs) == 1 else \
        "%s (loosest) to %s" % (rs[0].get("settings", ""), rs[-1].get("settings", "").split("≈ ")[-1])
    if r.get("runner_up"):
        fs = [short_factor(x.get("factor"), x.get("factor_ci95_low"), x.get("factor_ci95_high")) for x in rs]
        ftext = fs[0] if len(fs) == 1 else "%s … %s" % (fs[0], fs[-1])
        verdict = ("wins over %s: %s" if r["verdict"] == "winner" else "tie with %s: %s") % (
            label((r["runner_up"], r.get("runner_up_partition", ""))), ftext)
    else:
        verdict = "the only family reaching it"
    doms = [x for x in rs if x.get("dominant")]
    if doms:
        verdict += "; " + "; ".join("at ≤ %s %s" % (fmt(x["error_target"], 1), dominant_words(x)) if len(rs) > 1
                                    else dominant_words(x) for x in doms)
    texts = [x.get("multirate_pays", "") for x in rs]
    pays_text = texts[0] if len(set(texts)) == 1 else "%s, at every band of the row (per band: advice.csv)" % (
        texts[0].split(":")[0])
    return [band_text(rs), Raw("<b>%s</b>" % esc(name)), sets, verdict, pays_text.replace(" (no interval)", "†")]


def short_factor(f, lo, hi):
    """The table's factor: '2.2× [1.9, 2.6]', or '2.2×†' without an interval (footnote)."""
    text = equal.factor_text(f, lo, hi)
    return text.replace(" (no interval)", "†")


def part_advice(rep, sec):
    rows = advice_rows(rep)
    rep.facts["advice"] = rows
    shown = trim(rows)
    path = os.path.join(rep.results.root, "advice.csv")
    try:
        write_csv(path, rows)
    except OSError as exc:  # a read-only results folder: the page still has the table
        rep.unwritable(path, exc)
    write_csv(os.path.join(rep.out, "data", "advice.csv"), rows)
    if not rows:
        sec.problem("No study with accuracy data (work-precision, crossover, scale) is in these results: run "
                    "`build/quadmr study all`.")
        return
    body, ncols = [], 5
    for ctx_rows in group_by_context(shown):
        r0 = ctx_rows[0]
        head = "%s (%s): %s" % (r0["class"], r0["model"], r0["context"])
        body.append('<tr class="hl"><th colspan=%d>%s</th></tr>' % (ncols, esc(head)))
        for rs in merged(ctx_rows):
            body.append("<tr>%s</tr>" % "".join("<td>%s</td>" % esc(c) for c in display_row(rs)))
    heads = ["error ≤ (e_pos and global)", "use", "settings at that error", "factor over the best other family "
             "[95 % interval]", "does multirate pay?"]
    sec.add(Raw('<table class="advice"><thead><tr>%s</tr></thead><tbody>%s</tbody></table>' % (
        "".join("<th>%s</th>" % esc(h) for h in heads), "".join(body))))
    no_ci = any(r.get("interval") == "no" for r in shown if r.get("runner_up"))
    sec.add(para(Raw(
        "Cost: wall time at equal accuracy on both sides, the cost to reach error ≤ E: each method's median time "
        "on the lower envelope of its runs, interpolated log-log between the two runs that bracket the error, or "
        "the cheapest run's own time when that run is already as accurate (“=” in the settings), in both e_pos "
        "and the global state error (the dearer binds); a method none of whose runs is that accurate is not "
        "reached there. A winner is named only when the whole 95 %% interval of the factor lies beyond "
        "1.1%s; otherwise it is a tie. Errors against CVODE at 1e-12. Every band: %s." % (
            "; † marks a factor without an interval (results without repeated timings), which must lie beyond 1.2"
            if no_ci else "", data_link(rep, "advice.csv"))), "note"))


def trim(rows):
    """The table without each context's trailing bands that no method reaches (below its most
    accurate run there is nothing to say); advice.csv keeps them."""
    out = []
    for ctx_rows in group_by_context(rows):
        while len(ctx_rows) > 1 and ctx_rows[-1]["verdict"] == equal.NOT_REACHED:
            ctx_rows = ctx_rows[:-1]
        out += ctx_rows
    return out


def group_by_context(rows):
    out = []
    for r in rows:
        if out and out[-1][0]["context"] == r["context"] and out[-1][0]["model"] == r["model"]:
            out[-1].append(r)
        else:
            out.append([r])
    return out


def data_link(rep, name):
    return '<a href="data/%s"><code>%s</code></a>' % (esc(name), esc(name))
