"""Section "Use this when": the answer first (issue 22).  For the 12-state model
(work-precision), the rotor model by tau_m (crossover) and the swarm (scale), per decade
of accuracy: the recommended integrator with its settings, its factor (with interval) over
the best method of another family, and whether multirate pays.  The same rows go to
results/advice.csv.  Every verdict is SPEC 3's rule from `equal`.

One metric per verdict, named (issue 32, SPEC 3 and 4.10): the same as `quadmr advise`'s,
e_pos where the study wrote it (every built-in model has position states), else the global
state error; the `metric` column and the table's heading say which.  The same stored
points give the same answer here and in advise (studies/advise.cc: RankAtTarget and
WithVerdicts in that metric; test_advice.py and equal_accuracy_test.cc check both on
tests/data/advice_points.csv).  The table used to require error <= E in e_pos and in the
global error at once (a point's larger error): not advise's rule, so the two disagreed
on the 12-state model at 1e-3.
"""

import math
import os

from .. import equal, stats
from ..common import to_float
from ..core import write_rows_csv
from ..markup import Raw, esc, fmt, html_table, para, tag

METRICS = ("e_pos", "error")  # in order of preference: the first the table has decides
METRIC_WORDS = {"e_pos": "e_pos", "error": "the global state error"}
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
               "dominance_factor_ci95_low", "dominance_factor_ci95_high",
               # Appended (issue 32): the recommendation as a setting that was run, the same columns
               # as `quadmr advise`'s advice.csv.  The report runs nothing: its confirmation is the
               # recommended line's cheapest study run with error <= E (in every metric), whose
               # step or tolerance is on the study's output grid (SPEC 6.2), so runnable as printed;
               # its measured error and cost stand beside the interpolated ones.
               "runnable_settings", "confirmed_parameter", "confirmed_error", "confirmed_cost",
               "confirmed_cost_ci95_low", "confirmed_cost_ci95_high", "confirmed_runs", "confirmed_status",
               "confirmed_note", "command",

               # Appended (issue 32): each interval's coverage (SPEC 3's ci_level; a factor's and
               # an interpolated cost's by the union bound) and whether the verdict's deciding
               # bound lies within 5 % of its threshold (1.1, or 1.2 without an interval).
               "cost_ci_level", "factor_ci_level", "multirate_factor_ci_level", "dominant_cost_ci_level",
               "dominance_factor_ci_level", "near_threshold",
               # Appended (issue 32 item 2): the same band in RHS equivalents (rhs_measure: the points'
               # column, rhs_full_equivalents or rhs_evals; exact counts, no interval, a winner beyond
               # 1.2): the cheapest line, its factor over the best other family and the verdict, and
               # whether multirate pays in it; then whether the best multirate line's win survives
               # against the same-code baseline (the cheaper of esdirk / erk-adaptive: mri-adaptive's
               # inner methods alone on the whole state) in wall time and in RHS equivalents.
               "rhs_measure", "rhs_method", "rhs_partition", "rhs_cost", "rhs_runner_up", "rhs_runner_up_partition",
               "rhs_factor", "rhs_verdict", "rhs_multirate_pays", "same_code_baseline", "same_code_cost",
               "same_code_factor", "same_code_factor_ci95_low", "same_code_factor_ci95_high",
               "survives_same_code", "rhs_same_code_baseline", "rhs_same_code_factor", "rhs_survives_same_code"]
# The same-code single-rate baselines (methods/esdirk.h, methods/erk_adaptive.h).
SAME_CODE = ("esdirk", "erk-adaptive")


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
        cov = " (%s %%)" % fmt(100 * c.level, 3) if c.level is not None else ""
        return "%s µs [%s, %s]%s" % (fmt(c.value, 3), fmt(c.low, 3), fmt(c.high, 3), cov)
    return "%s µs (no interval)" % fmt(c.value, 3)


class Context:
    """One model setting whose lines are compared: the 12-state model on a scenario, the rotor
    model at one tau_m, the swarm at one N."""

    def __init__(self, model, context, klass, lines, pnames, mr_flags, metrics, output_dt=math.nan, sets=(),
                 rhs_lines=None, rhs_measure=""):
        self.model, self.context, self.klass = model, context, klass
        # The same lines costed in RHS equivalents (exact counts: no interval), None without the column.
        self.rhs_lines, self.rhs_measure = rhs_lines, rhs_measure
        self.lines, self.pnames, self.mr_flags, self.metrics = lines, pnames, mr_flags, metrics
        # The study's output grid and the `--set`s that give `quadmr simulate` this context.
        self.output_dt, self.sets = output_dt, tuple(sets)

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
                dominance_factor_ci95_high=hi, dominant_cost_ci_level=c.level)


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
    row.update(cost_ci_level=c.level if c.has_interval else None)
    if cmp["runner"] is not None:
        rk, rc = cmp["runner"]
        row.update(runner_up=rk[0], runner_up_partition=rk[1], runner_up_cost=rc.value, factor=cmp["factor"],
                   factor_ci95_low=cmp["low"], factor_ci95_high=cmp["high"],
                   factor_ci_level=equal.factor_level(c, rc),
                   near_threshold=int(equal.near_threshold(cmp["factor"], cmp["low"])))
        dom = dominant(key, c, target, rc)
        if dom is not None:
            row.update(dominant_fields(ctx, dom))
            row.update(dominance_factor_ci_level=equal.factor_level(c, rc))
    row.update(pays(ctx, reached))
    row.update(confirmation(ctx, key, target))
    row.update(rhs_fields(ctx, target))
    row.update(same_code_fields(ctx, reached, row, ""))
    return row


def rhs_fields(ctx, target):
    """The band in RHS equivalents: the cheapest line there against the cheapest of another
    family, by the same rule (counts: a winner beyond 1.2), and whether multirate pays in it."""
    if ctx.rhs_lines is None:
        return dict(rhs_measure="", rhs_verdict="no RHS counts in these results")
    reached, _ = equal.rank(ctx.rhs_lines, target)
    cmp = equal.compare(reached, lambda a, b: stats.family(*a[:2]) == stats.family(*b[:2]))
    out = dict(rhs_measure=ctx.rhs_measure)
    if cmp is None:
        out.update(rhs_verdict=equal.NOT_REACHED, rhs_multirate_pays=equal.NOT_REACHED)
        return out
    key, c = cmp["best"]
    out.update(rhs_method=key[0], rhs_partition=key[1], rhs_cost=c.value,
               rhs_verdict="winner" if cmp["verdict"] == "alone" else cmp["verdict"])
    if cmp["runner"] is not None:
        out.update(rhs_runner_up=cmp["runner"][0][0], rhs_runner_up_partition=cmp["runner"][0][1],
                   rhs_factor=cmp["factor"])
    out["rhs_multirate_pays"] = pays(ctx, reached)["multirate_pays"]
    out.update(same_code_fields(ctx, reached, out, "rhs_"))
    return out


def same_code_fields(ctx, reached, row, prefix):
    """Whether the best multirate line's win (multirate pays: 'yes') survives against the
    same-code baseline, the cheaper of esdirk / erk-adaptive at the band: 'yes', 'tie', 'no',
    or why it is not judged ('no multirate win', 'baseline not reached', 'no same-code
    baseline in the study'); with the factor baseline / multirate."""
    col = prefix + "survives_same_code"
    mr = [kc for kc in reached if ctx.multirate(kc[0])]
    if not (row.get(prefix + "multirate_pays") or "").startswith("yes") or not mr:
        return {col: "no multirate win"}
    base = [kc for kc in reached if not ctx.multirate(kc[0]) and kc[0][0].split("/")[0] in SAME_CODE]
    if not base:
        has = any(k[0].split("/")[0] in SAME_CODE and not ctx.multirate(k) for k in ctx.lines)
        return {col: "baseline not reached" if has else "no same-code baseline in the study"}
    (bk, bc), (_, mc) = base[0], mr[0]
    f, lo, hi = equal.factor(mc, bc)
    if f >= 1:
        v = "yes" if equal.verdict(f, lo, hi) == "winner" else "tie"
    else:
        v = "no" if equal.verdict(1 / f, 1 / hi if hi else None, 1 / lo if lo else None) == "winner" else "tie"
    out = {col: v, prefix + "same_code_baseline": bk[0], prefix + "same_code_factor": f}
    if not prefix:
        out.update(same_code_cost=bc.value, same_code_factor_ci95_low=lo, same_code_factor_ci95_high=hi)
    return out


def toml_float(v):
    """The shortest text that reads back to v, always a TOML float."""
    t = repr(float(v))
    return t if any(ch in t for ch in ".eEni") else t + ".0"


def runnable_settings(pname, v):
    if pname == "rtol":
        return "rtol = atol = %s" % toml_float(v)
    return "%s = %s s" % (pname or "parameter", toml_float(v))


def simulate_command(ctx, key, pname, v):
    """`quadmr simulate --set ...` for the run, from the study's settings (meta.json): '' when the
    line's label holds options the command cannot name (e.g. cvode/BDF) or the study's output grid
    is unknown.  A --config file the study ran with is not repeated."""
    method, partition = key[0], key[1]
    parts = method.split("/")
    name, m = parts[0], None
    for extra in parts[1:]:
        if extra.startswith("m=") and extra[2:].isdigit():
            m = int(extra[2:])
        else:
            return ""
    if not math.isfinite(ctx.output_dt or math.nan) or not math.isfinite(v):
        return ""
    sets = ["model=%s" % ctx.model] + list(ctx.sets) + ["output_dt=%s" % toml_float(ctx.output_dt)]
    if partition:
        sets.append("partition=%s" % partition)
    sets.append("integrator.name=%s" % name)
    if pname == "rtol":
        sets += ["integrator.rtol=%s" % toml_float(v), "integrator.atol=%s" % toml_float(v)]
    elif pname in ("h", "H"):
        sets.append("integrator.%s=%s" % (pname, toml_float(v)))
        if m is not None:
            sets.append("integrator.m=%d" % m)
    else:
        return ""
    return "quadmr simulate " + " ".join("--set %s" % x for x in sets) + " --out advice_run.csv"


def confirmation(ctx, key, target):
    """The recommended line's cheapest run with error <= target (its error the largest over the
    study's metrics): a setting that was run, on the study's grid, with its measured error and
    cost.  With an interpolated cost it is the bracket's accurate end (dearer than the interpolated
    cost, never cheaper); with a run's own cost it is that run."""
    pts = [p for p in ctx.lines.get(key, []) if p["err"] <= target and math.isfinite(p["cost"])]
    if not pts:
        return dict(confirmed_status="failed", confirmed_note="no run of the line reaches it")
    p = min(pts, key=lambda q: (q["cost"], q["err"]))
    pname = ctx.pnames.get(key, "")
    grid = ctx.output_dt if ctx.output_dt and math.isfinite(ctx.output_dt) else math.nan
    on_grid = pname == "rtol" or not math.isfinite(grid) or (
        p["parameter"] > 0 and abs(grid / p["parameter"] - round(grid / p["parameter"])) <= 1e-9 * grid / p["parameter"])
    cmd = simulate_command(ctx, key, pname, p["parameter"])
    note = "the study's run at this setting (not run again by the report)"
    if not on_grid:
        note += "; output_dt %s is not a whole multiple of it" % fmt(grid, 3)
    if not cmd:
        note += "; no command: the line's label holds options `quadmr simulate` takes in other keys" \
            if "/" in key[0] and not key[0].split("/", 1)[1].startswith("m=") else "; no command: the study's output grid is unknown"
    return dict(runnable_settings=runnable_settings(pname, p["parameter"]), confirmed_parameter=p["parameter"],
                confirmed_error=p["err"], confirmed_cost=p["cost"], confirmed_cost_ci95_low=p["low"],
                confirmed_cost_ci95_high=p["high"], confirmed_status="study run" if on_grid else "off the grid",
                confirmed_note=note, command=cmd)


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
    level = equal.factor_level(mc, sc)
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
                multirate_factor_ci95_low=lo, multirate_factor_ci95_high=hi, multirate_factor_ci_level=level)


def advise_metric(tbl, metrics_wanted=METRICS):
    """The one metric of the comparison, by advise's rule: e_pos when the table has finite
    e_pos values (the model has position states), else the global state error; None when
    it has neither."""
    for m in metrics_wanted:
        if tbl.has(m) and any(math.isfinite(x) and x > 0 for x in tbl.num(m)):
            return m
    return None


def contexts_from(tbl, model, klass_of, per, metrics_wanted=METRICS, output_dt=math.nan, sets_of=lambda v: ()):
    """Contexts from a points table: one per value of `per` (scenario, tau_m, N), in one
    metric (advise_metric)."""
    metric = advise_metric(tbl, metrics_wanted)
    metrics = [metric] if metric else []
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
    rhs = equal.rhs_column(tbl)
    rhs_by = None
    if rhs:
        rhs_by = equal.lines_from(tbl, ["method", "partition"], metrics, measure=rhs, per=per) if per else \
            {"": equal.lines_from(tbl, ["method", "partition"], metrics, measure=rhs)}
    out = []
    for value, lines in by.items():
        name, klass = klass_of(value)
        rl = equal.without_intervals(rhs_by.get(value, {})) if rhs_by is not None else None
        out.append(Context(model, name, klass, lines, pnames, flags, metrics, output_dt, sets_of(value),
                           rhs_lines=rl, rhs_measure=rhs or ""))
    return out


def study_grid(rep, study, key="output_dt"):
    """A study's output grid and its resolved settings from meta.json (nan, {} when absent)."""
    meta = rep.results.meta(study)
    top = meta.get("settings") if isinstance(meta.get("settings"), dict) else {}
    resolved = top.get("settings") if isinstance(top.get("settings"), dict) else {}
    v = to_float(top.get(key, resolved.get(key, math.nan)))
    return (v if math.isfinite(v) and v > 0 else math.nan), resolved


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
        dt, _ = study_grid(rep, "work-precision")
        out += contexts_from(wp, "quadrotor", lambda v: ("12 states%s" % (", scenario %s" % first if first else ""),
                                                           "12-state model"), None, output_dt=dt,
                             sets_of=lambda v: ["scenario=%s" % first] if first else [])
    cx = res.optional(res.table, "crossover", "points.csv")
    if cx is not None and cx.has("tau_m"):
        dt, resolved = study_grid(rep, "crossover")
        scen = resolved.get("scenario")
        ctxs = contexts_from(cx, "quadrotor-rotors", lambda v: ("tau_m = %s s" % fmt(to_float(v), 3),
                                                                 tau_class(to_float(v))), "tau_m", output_dt=dt,
                             sets_of=lambda v: (["scenario=%s" % scen] if isinstance(scen, str) else []) +
                             ["params.tau_m=%s" % toml_float(to_float(v))])
        out += sorted(ctxs, key=lambda c: -to_float(c.context.split("=")[1].split()[0]))
    sc = res.optional(res.table, "scale", "precision.csv")
    if sc is not None and sc.has("N"):
        dt, resolved = study_grid(rep, "scale", "precision_output_dt")
        t_final = to_float(resolved.get("precision_t_final", math.nan))
        out += swarm_contexts(sc, output_dt=dt,
                              sets_of=lambda v: ["params.N=%d" % int(to_float(v))] +
                              (["t_final=%s" % toml_float(t_final)] if math.isfinite(t_final) else []))
    from .fleet import fleet_contexts  # the fleet study's rows (issue 34), one per active fraction
    out += fleet_contexts(rep)
    return out


def swarm_contexts(sc, output_dt=math.nan, sets_of=lambda v: ()):
    """The swarm's contexts, one per (N, path) when precision.csv says which path each line
    ran on (issue 32: batched against batched, scalar against scalar; never rk4 on the SIMD
    path against scalar SUNDIALS code), else one per N."""
    paths = sorted(set(sc.text("path"))) if sc.has("path") else [""]
    keyed = []
    for path in paths:
        sub = sc.subset([i for i, x in enumerate(sc.text("path")) if x == path]) if path else sc
        for c in contexts_from(sub, "swarm", lambda v, path=path: (
                ("N = %s, %s path" % (fmt(to_float(v)), path)) if path else "N = %s" % fmt(to_float(v)), "swarm"), "N",
                output_dt=output_dt, sets_of=sets_of):
            keyed.append(((to_float(c.context.split("=")[1].split(",")[0]), path), c))
    return [c for _, c in sorted(keyed, key=lambda kc: kc[0])]


def advice_rows(rep):
    rows = []
    for ctx in all_contexts(rep):
        for target in ctx.targets():
            rows.append(band_row(ctx, target))
    return rows


def write_csv(path, rows):
    """advice.csv under a temporary name, renamed when complete (SPEC 6.5): a signal or a
    full disk leaves the old file or none."""
    write_rows_csv(path, CSV_COLUMNS, rows)


def merged(rows):
    """Consecutive bands of one context with the same recommendation and verdict as one
    display row: (first row, last row, [rows])."""
    out = []
    for r in rows:
        key = (r["context"], r.get("method"), r.get("partition"), r["verdict"], r.get("runner_up"),
               (r.get("multirate_pays") or "").split(":")[0], r.get("dominant"), r.get("rhs_method"),
               r.get("rhs_verdict"), r.get("survives_same_code"), r.get("rhs_survives_same_code"))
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
        return [band_text(rs), Raw("<i>not reached by any method</i>"), "", "", "", rhs_cell(rs), survival_cell(rs)]
    name = label((r["method"], r.get("partition", "")))
    sets = "; ".join(x.get("settings", "") for x in rs if x.get("settings")) if len(rs) == 1 else \
        "%s (loosest) to %s" % (rs[0].get("settings", ""), rs[-1].get("settings", "").split("≈ ")[-1])
    if r.get("runner_up"):
        fs = [short_factor(x.get("factor"), x.get("factor_ci95_low"), x.get("factor_ci95_high")) for x in rs]
        ftext = fs[0] if len(fs) == 1 else "%s … %s" % (fs[0], fs[-1])
        verdict = ("wins over %s: %s" if r["verdict"] == "winner" else "tie with %s: %s") % (
            label((r["runner_up"], r.get("runner_up_partition", ""))), ftext)
        if any(x.get("near_threshold") for x in rs):
            verdict += " (near the threshold)"
    else:
        verdict = "the only family reaching it"
    doms = [x for x in rs if x.get("dominant")]
    if doms:
        verdict += "; " + "; ".join("at ≤ %s %s" % (fmt(x["error_target"], 1), dominant_words(x)) if len(rs) > 1
                                    else dominant_words(x) for x in doms)
    texts = [x.get("multirate_pays", "") for x in rs]
    pays_text = texts[0] if len(set(texts)) == 1 else "%s, at every band of the row (per band: advice.csv)" % (
        texts[0].split(":")[0])
    ran = rs[-1]
    if ran.get("runnable_settings"):
        # The setting that was run at the row's tightest band, with its measured error and cost.
        sets += "; run: %s → error %s, %s µs" % (ran["runnable_settings"], fmt(ran.get("confirmed_error"), 3),
                                                 fmt(ran.get("confirmed_cost"), 3))
    return [band_text(rs), Raw("<b>%s</b>" % esc(name)), sets, verdict, pays_text.replace(" (no interval)", "†"),
            rhs_cell(rs), survival_cell(rs)]


def rhs_cell(rs):
    """The band in RHS equivalents: 'esdirk (231), wins over cvode: 1.3×; multirate pays: no: ...'."""
    r = rs[0]
    if not r.get("rhs_measure"):
        return "no RHS counts in these results"
    if r.get("rhs_verdict") == equal.NOT_REACHED or not r.get("rhs_method"):
        return "not reached by any method"
    fs = [fmt(x.get("rhs_factor"), 3) + "×" for x in rs if math.isfinite(to_float(x.get("rhs_factor")))]
    name = label((r["rhs_method"], r.get("rhs_partition", "")))
    text = "%s (%s RHS eq.)" % (name, span([x.get("rhs_cost") for x in rs], 3))
    if r.get("rhs_runner_up"):
        text += ", %s %s: %s" % ("wins over" if r["rhs_verdict"] == "winner" else "tie with",
                                 label((r["rhs_runner_up"], r.get("rhs_runner_up_partition", ""))),
                                 fs[0] if len(fs) == 1 else "%s … %s" % (fs[0], fs[-1]))
    else:
        text += ", the only family reaching it"
    return text + "; multirate pays: %s" % (r.get("rhs_multirate_pays") or "–").replace(" (no interval)", "")


def rhs_words(rs):
    """' In RHS equivalents: <rhs_cell>.' for a sentence that gives a band's wall-time verdict."""
    return " In RHS equivalents: %s." % rhs_cell(rs)


def survival_cell(rs):
    """Does the wall-time (and the RHS-equivalent) multirate win survive against the same-code
    baseline: 'wall time: yes (esdirk 2.1× [1.8, 2.4]); RHS equivalents: no (esdirk 0.7×)'."""
    parts = []
    for prefix, what in (("", "wall time"), ("rhs_", "RHS equivalents")):
        vs = [x.get(prefix + "survives_same_code") or "–" for x in rs]
        v = vs[0] if len(set(vs)) == 1 else "%s … %s" % (vs[0], vs[-1])
        r = rs[0]
        f = to_float(r.get(prefix + "same_code_factor"))
        if math.isfinite(f):
            ftext = equal.factor_text(f, r.get("same_code_factor_ci95_low"), r.get("same_code_factor_ci95_high")) \
                if not prefix else "%s×" % fmt(f, 3)
            v += " (%s: %s)" % (r.get(prefix + "same_code_baseline"), ftext.replace(" (no interval)", "†"))
        parts.append("%s: %s" % (what, v))
    if all(p.endswith(": no multirate win") for p in parts):
        return "no multirate win, in wall time nor in RHS equivalents"
    return "; ".join(parts)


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
    body, ncols = [], 7
    for ctx_rows in group_by_context(shown):
        r0 = ctx_rows[0]
        head = "%s (%s): %s" % (r0["class"], r0["model"], r0["context"])
        body.append('<tr class="hl"><th colspan=%d>%s</th></tr>' % (ncols, esc(head)))
        for rs in merged(ctx_rows):
            body.append("<tr>%s</tr>" % "".join("<td>%s</td>" % esc(c) for c in display_row(rs)))
    used = sorted({r["metric"] for r in shown if r.get("metric")})
    heads = ["error ≤ (in %s)" % " or ".join(METRIC_WORDS.get(m, m) for m in used), "use", "settings at that error", "wall time: factor over the best other "
             "family [interval]", "wall time: does multirate pay?",
             "in RHS equivalents: cheapest (count), factor over the best other family, does multirate pay?",
             "multirate's win survives against the same-code baseline (esdirk / erk-adaptive)?"]
    sec.add(Raw('<table class="advice"><thead><tr>%s</tr></thead><tbody>%s</tbody></table>' % (
        "".join("<th>%s</th>" % esc(h) for h in heads), "".join(body))))
    no_ci = any(r.get("interval") == "no" for r in shown if r.get("runner_up"))
    sec.add(para(Raw(
        "Cost: wall time at equal accuracy on both sides, the cost to reach error ≤ E: each method's median time "
        "on the lower envelope of its runs, interpolated log-log between the two runs that bracket the error, or "
        "the cheapest run's own time when that run is already as accurate (“=” in the settings), in one "
        "metric, the same as <code>quadmr advise</code>'s: e_pos where the model has position states, else the "
        "global state error (the heading names it); a method none of whose runs is that accurate is not "
        "reached there. A winner is named only when the whole interval of the factor lies beyond "
        "1.1%s; otherwise it is a tie. %s In RHS equivalents: the same rule on the points' %s (full right-hand-side "
        "evaluations, exact counts: no interval, a winner only beyond 1.2). The last column: where multirate pays in "
        "that measure, the best multirate line against the cheaper same-code baseline, esdirk or erk-adaptive "
        "(mri-adaptive's inner methods alone on the whole state, so a win over them is the method's and not an "
        "implementation's): yes (a win by the same rule), tie or no. Errors against CVODE at 1e-12. Every band: %s." % (
            "; † marks a factor without an interval (results without repeated timings), which must lie beyond 1.2"
            if no_ci else "", coverage_words(shown),
            " or ".join(sorted({r["rhs_measure"] for r in shown if r.get("rhs_measure")})) or "RHS columns (none here)",
            data_link(rep, "advice.csv"))), "note"))


def coverage_words(rows):
    """What the intervals cover (SPEC 3's ci_level), and the verdicts near the threshold."""
    levels = [r["factor_ci_level"] for r in rows if r.get("runner_up") and r.get("factor_ci_level") is not None]
    near = sum(1 for r in rows if r.get("near_threshold"))
    out = ""
    if levels:
        out = ("A factor's interval covers at least %s of its true value (the union bound over the "
               "min-max intervals of the runs it is built from: the min-max of n runs covers 1 - 2·0.5^n of "
               "the median, 98.4 %% for 7).") % span([100 * x for x in levels], 3, " %")
    if near:
        out += (" %d band%s marked “near the threshold”: the deciding bound lies within 5 %% of 1.1, and a few "
                "percent of noise would flip the verdict." % (near, " is" if near == 1 else "s are"))
    return out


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
