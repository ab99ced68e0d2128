"""Section "Control application" (paper Figs. 5 and 6, and the extra sweeps)."""

import csv
import math
import os
import re
from collections import OrderedDict

import numpy as np

from ..common import finite, natural_key, to_float
from ..loading import ResultProblem, series_from
from ..markup import details, esc, fmt, html_table, para, pct, Raw, signed, tag
from .. import stats
from ..plotting import boxplot, marker_cycle, method_style, outside_legend, subplots


MAIN_SETTING = re.compile(r"^(no-model|dt_m=[-+0-9.eE]+)$")


def setting_family(name):
    """Group control settings: the paper's sweep ('no-model', 'dt_m=<s>') is 'main'; any
    other name by its first token, e.g. 'latency=0.2/dt_m=0.15' -> ('latency', '0.2',
    'dt_m=0.15'), 'square/no-model' -> ('square', '', 'no-model')."""
    if MAIN_SETTING.match(name):
        return "main", "", name
    tokens = re.split(r"[/,;|]", name)
    head, rest = tokens[0], "/".join(tokens[1:])
    key, eq, val = head.partition("=")
    return (key, val, rest) if eq else (head, "", rest)


def dt_m_of(setting):
    m = re.match(r"dt_m=([-+0-9.eE]+)$", setting)
    return to_float(m.group(1)) if m else math.nan


class ControlRuns:
    """control/runs.csv by setting; runs whose status is not ok are counted, not averaged."""

    def __init__(self, rep):
        self.tbl = rep.results.table("control", "runs.csv").require("control", "setting", "rmse_x", "iae_x")
        status = self.tbl.text("status") if self.tbl.has("status") else ["ok"] * len(self.tbl)
        self.ok = np.array([s.lower() == "ok" for s in status])
        self.index = {k[0]: idx for k, idx in self.tbl.groups(["setting"])}
        self.settings = list(self.index)

    def values(self, setting, col):
        idx = self.index[setting]
        return finite(self.tbl.num(col)[idx[self.ok[idx]]])

    def values_on(self, setting, col, seeds):
        """The ok values of `setting` on the given seeds only (the test half)."""
        if not seeds or not self.tbl.has("seed"):
            return self.values(setting, col)
        idx = self.index[setting]
        keep = idx[self.ok[idx] & np.isin(self.tbl.num("seed")[idx], list(seeds))]
        return finite(self.tbl.num(col)[keep])

    def not_ok(self, setting):
        return int((~self.ok[self.index[setting]]).sum())

    def reference(self, setting):
        """The no-model run a setting is compared with: the same family and value
        ('latency=0.2/no-model' for 'latency=0.2/dt_m=0.15'), else the paper's no-model."""
        fam, val, _ = setting_family(setting)
        if fam != "main":
            same = [s for s in self.settings if s != setting and "no-model" in s
                    and setting_family(s)[:2] == (fam, val)]
            if same:
                return same[0]
        return "no-model" if "no-model" in self.index and setting != "no-model" else None


def settings_table(runs, settings, versus=None):
    """Per setting: runs, not-ok runs, mean ± std of every metric, and the reduction of
    rmse_x and iae_x against the setting's own no-model reference (the page's one
    convention: positive = lower error with the setting), over all its seeds; `versus`
    {setting: text} adds a column (the plateau's verdict against the best)."""
    # The two measures of SPEC 5; every other column is in runs.csv, linked beside the table.
    metrics = [c for c, _ in CONTROL_METRICS if runs.tbl.has(c)]
    rows = []
    for s in settings:
        cells = [s, len(runs.index[s]), runs.not_ok(s)]
        for c in metrics:
            v = runs.values(s, c)
            cells.append("%s ± %s" % (fmt(v.mean()), fmt(v.std(ddof=1), 2)) if len(v) > 1
                         else fmt(v.mean() if len(v) else None))
        ref = runs.reference(s)
        cells.append(ref or "")
        for c in ("rmse_x", "iae_x"):
            cells.append("%s %%" % signed(100 * (1 - runs.values(s, c).mean() / runs.values(ref, c).mean()))
                         if ref else "")
        if versus is not None:
            cells.append(versus.get(s, ""))
        rows.append(cells)
    return html_table(["setting", "runs", "not ok"] + ["%s mean ± std" % c for c in metrics]
                      + ["compared with", "reduction of rmse_x (all seeds)", "reduction of iae_x (all seeds)"]
                      + (["against the best (test seeds)"] if versus is not None else []), rows, cls="wide")


# The swept quantities with a unit (SPEC 5): pose latency in seconds, pose rate in Hz.
FAMILY_UNITS = {"latency": "s", "rate": "Hz", "dt_m": "s"}


def rest_label(rest):
    """'no-model' -> 'w/o model', 'dt_m=0.15' -> 'Δt_m = 0.15'; other names unchanged."""
    return "w/o model" if rest == "no-model" else rest.replace("dt_m=", "Δt_m = ")


# The two measures of SPEC 5 every control figure shows: column, axis label.
CONTROL_METRICS = (("rmse_x", "RMSE of e_x [m]"), ("iae_x", "IAE of e_x [m s]"))


def error_plot(rep, series, settings, name, caption, best=None, appendix=False):
    fig, ax = subplots(w=8.0, h=3.8)
    ax = ax[0][0]
    for i, s in enumerate(settings):
        t, e = series[s]
        lab = rest_label(s) + (" s" if s.startswith("dt_m=") else "")
        ax.plot(t, e, "-", lw=2.2 if s == best else 1.1, color="k" if s == "no-model" else marker_cycle(i)["color"],
                label=lab + (" (best)" if s == best else ""))
    ax.axhline(0, color="k", lw=0.6)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("e_x = x_r − x [m]")
    ax.grid(alpha=0.3)
    outside_legend(ax)
    return rep.figure(fig, name, caption, appendix=appendix)


def boxes(rep, runs, settings, name, caption, highlight=()):
    fig, axs = subplots(1, 2, w=max(4.0, 0.55 * len(settings) + 2), h=3.8)
    for ax, (col, label) in zip(axs[0], CONTROL_METRICS):
        boxplot(ax, [runs.values(s, col) for s in settings], settings, label, highlight)
    return rep.figure(fig, name, caption)


def part_control_main(rep, sec):
    runs = ControlRuns(rep)
    summary = rep.results.optional(rep.results.json, "control", "summary.json") or {}
    settings = sorted((s for s in runs.settings if MAIN_SETTING.match(s)), key=lambda s: (s != "no-model", dt_m_of(s)))
    if not settings:
        raise ResultProblem("control", "control/runs.csv has no `no-model` or `dt_m=...` settings")
    means = {s: runs.values(s, "rmse_x").mean() for s in settings if s != "no-model"}
    best = summary.get("best_setting") or (min(means, key=means.get) if means else None)
    rep.facts["control_best"] = best
    plateau = summary.get("plateau")
    if plateau_range(plateau):
        rep.facts["control_plateau"] = plateau_range(plateau)
    head = headline(summary)
    if head:
        rep.facts["control_headline"] = head
        sec.add(para("Answer: " + head, "finding"))
    sec.add(para(CONVENTION, "note"))
    part_control_answer(rep, sec, summary)
    sec.add(tag("h3", "The paper's Δt_m sweep"))
    terms = TermNotes(rep).note(["no-model", "Δt_m", "mr-euler-forward"])
    if terms is not None:
        sec.add(terms)
    versus = None
    if summary.get("plateau"):
        versus = {c["setting"]: c["verdict"] + " (%s)" % p_text(c.get("p_two_sided"))
                  for c in summary["plateau"].get("candidates", [])}
        versus[summary["plateau"].get("best_setting")] = "best (selection seeds)"
    n, sel, test = seed_counts(summary)
    if n:
        sec.add(para("The paper's sweep ran on %s." % seeds_text(summary), "note"))
    sec.add(settings_table(runs, settings, versus))
    text = plateau_text(summary.get("plateau"))
    if text:
        sec.add(para(text, "finding"))
    sec.add(boxes(rep, runs, settings, "control_fig6", "Fig. 6: RMSE and IAE of the x error per setting "
                  "(box: quartiles, green triangle: mean, dots: runs); orange: no-model and the best setting.",
                  highlight=("no-model", best)))
    err = rep.results.table("control", "error_x.csv").require("control", "t")
    series, _ = series_from(err, "t", prefer=("e_x",))
    rep.facts["control_series"] = series
    shown = [s for s in settings if s in series] or list(series)
    sec.add(error_plot(rep, series, shown, "control_fig5", "Fig. 5: x error of one seed per setting; "
                       "the paper found Δt_m = %s s best." % fmt(rep.paper["control"]["best_dt_m"]), best))


def ttest_row(label, c, again, paper):
    imp, lo, hi = reduction(c) if c else (math.nan,) * 3
    neg = lambda k: -to_float(c.get(k))  # without − with: positive = lower with the model
    return [label, fmt(c.get("without_mean")), fmt(c.get("with_mean")),
            "%s %%" % signed(imp) if not math.isnan(imp) else "–",
            "%s [%s, %s]" % (fmt(neg("diff_mean")), fmt(neg("ci95_high")), fmt(neg("ci95_low")))
            if "diff_mean" in c else "–",
            "%s %% .. %s %%" % (signed(lo), signed(hi)) if not math.isnan(lo) else "–",
            fmt(c.get("t")), fmt(c.get("dof")), p_text(c.get("p")) if "p" in c else "–",
            " / ".join([fmt(again[0]), fmt(again[1]), p_text(again[2])]) if again else "–",
            "%s %%" % fmt(paper["improvement_percent"]) if paper else "",
            "%s %%" % fmt(paper["confidence_percent"]) if paper else ""]




def ttest_rows(rep, summary, runs, best):
    """The best setting's test (and the paper's Δt_m = 0.15 s, and the wide sweep's
    best), each on the test seeds, recomputed from runs.csv beside the file's numbers."""
    test = summary.get("test_seeds")
    rows = []
    cases = [(best, "best", summary.get("comparison", {}), True)]
    if summary.get("paper_setting_comparison"):
        cases.append(("dt_m=0.15", "the paper's best", summary["paper_setting_comparison"].get("comparison", {}),
                      False))
    w = summary.get("wide_sweep", {})
    if w and w.get("best_setting") != best:
        cases.append((w.get("best_setting"), "best with the wider sweep", w.get("comparison", {}), False))
    for setting, role, comp, main in cases:
        for key, col, label in (("rmse", "rmse_x", "RMSE"), ("iae", "iae_x", "IAE")):
            c = comp.get(key, {})
            again = None
            if runs and "no-model" in runs.index and setting in runs.index:
                again = stats.welch_one_sided(runs.values_on("no-model", col, test), runs.values_on(setting, col, test))
            rows.append(ttest_row("%s (%s), %s" % (setting, role, label), c, again,
                                  rep.paper["control"][key] if main else None))
            if main:
                rep.facts["control_" + key] = (to_float(c.get("improvement_percent")), to_float(c.get("p")))
    return rows




def part_control_ttest(rep, sec):
    summary = rep.json_or_note(sec, "control", "summary.json")  # without it, runs.csv still gives the test
    try:
        runs = ControlRuns(rep)
    except ResultProblem:
        runs = None
    best = summary.get("best_setting") or rep.facts.get("control_best")
    rows = ttest_rows(rep, summary, runs, best)
    paper = summary.get("paper_setting_comparison", {}).get("comparison", {})
    if paper:  # the paper-comparable row (Δt_m = 0.15 s) for the "where we differ" table
        rep.facts["control_paper_setting"] = {k: (to_float(paper[k].get("improvement_percent")),
                                                  p_text(paper[k].get("p"))) for k in ("rmse", "iae") if k in paper}
    sec.add(tag("h3", "Welch's one-sided t-test: %s against no-model" % (best or "?")))
    terms = TermNotes(rep).note(["selection / test seeds", "interval"])
    if terms is not None:
        sec.add(terms)
    sec.add(html_table(["setting, measure", "without model (mean)", "with model (mean)", "reduction",
                        "without − with [95 % interval]", "reduction [95 % interval]", "t", "dof", "p",
                        "recomputed t / dof / p from runs.csv (test seeds)", "paper's reduction",
                        "paper confidence"], rows, cls="wide"))
    seeds = ""
    if summary.get("selection_seeds") is not None:
        seeds = " Best Δt_m chosen on seeds %s; tested on seeds %s (disjoint)." % (
            ", ".join(str(s) for s in summary["selection_seeds"]), ", ".join(str(s) for s in summary["test_seeds"]))
    edge = ""
    w = summary.get("wide_sweep", {})
    if summary.get("best_at_edge"):
        edge = (" The best Δt_m sits at the edge of the paper's sweep; over it and the wider sweep (sweep=wide) "
                "together the best is %s, %s." % (
                    w.get("best_setting", "?"), "again at the edge" if w.get("best_at_edge") else
                    "inside the sweep"))
    if w.get("plateau"):
        edge += " Over both sweeps: " + plateau_text(w["plateau"])
    sec.add(para("Paper: best Δt_m = %s s, %d runs per setting. H1: the error with the model is lower. The "
                 "recomputed column repeats the test from runs.csv with scipy (t < 0 when the model lowers the "
                 "error; the paper's improvement is a reduction in the same sense). A p below 1e-16 is printed as a bound: no finite sample gives 100 %% confidence.%s%s"
                 % (fmt(rep.paper["control"]["best_dt_m"]), rep.paper["control"]["runs_per_setting"], seeds, edge),
                 "note"))
    if summary:
        sec.add(para(Raw("All of it: %s." % rep.raw_link("control", "summary.json")), "note"))
def spread_pick(values, count=4):
    """At most `count` of `values`, first and last included, evenly spread."""
    if len(values) <= count:
        return list(values)
    return [values[round(i * (len(values) - 1) / (count - 1))] for i in range(count)]


# Figures that do not earn their place on the page (issue 22): the appendix shows them.
APPENDIX_FAMILIES = ("predictor", "eq4", "sweep")


def family_boxes(rep, runs, fam, by_value, name):
    """One row of panels per value of the family (RMSE left, IAE right), the settings of
    that value as boxes, so labels stay short however many settings the family has."""
    values = list(by_value)
    width = max(4.0, 0.5 * max(len(v) for v in by_value.values()) + 2)
    fig, axs = subplots(len(values), 2, w=width, h=2.9)
    for r, val in enumerate(values):
        members = by_value[val]
        for ax, (col, label) in zip(axs[r], CONTROL_METRICS):
            boxplot(ax, [runs.values(s, col) for s, _ in members], [rest_label(rst) for _, rst in members], label,
                    highlight=[rest_label("no-model")])
            ax.set_title("%s = %s" % (fam, val) if val else fam, fontsize="medium")
    has_ref = any(rst == "no-model" for members in by_value.values() for _, rst in members)
    return rep.figure(fig, name, "RMSE and IAE of e_x for the `%s` settings, one row per %s (box: quartiles, "
                      "green triangle: mean, dots: the seeds)%s." % (
                          fam, fam, "; orange: without the model" if has_ref else
                          "; this family has no run without the model, so nothing is highlighted"),
                      appendix=fam in APPENDIX_FAMILIES)


def family_errors(rep, series, fam, by_value, name):
    """x error of one seed, one panel per value of the family (at most four, spread)."""
    values = spread_pick([v for v in by_value if any(s in series for s, _ in by_value[v])])
    if not values:
        return None
    fig, axs = subplots(1, len(values), w=4.2, h=3.2, sharey=True)
    rests = sorted({rst for v in values for s, rst in by_value[v]}, key=lambda r: (r != "no-model", natural_key(r)))
    color = {rst: ("k" if rst == "no-model" else marker_cycle(i)["color"]) for i, rst in enumerate(rests)}
    # Ten colours repeat: past them (a widened sweep) the line is dashed, so no two look alike.
    dash = {rst: "--" if i >= 10 else "-" for i, rst in enumerate(rests)}
    for ax, val in zip(axs[0], values):
        for s, rst in by_value[val]:
            if s in series:
                t, e = series[s]
                ax.plot(t, e, dash[rst], lw=1.6 if rst == "no-model" else 1.0, color=color[rst],
                        label=rest_label(rst))
        ax.axhline(0, color="k", lw=0.6)
        ax.set_title("%s = %s" % (fam, val) if val else fam, fontsize="medium")
        ax.set_xlabel("t [s]")
        ax.grid(alpha=0.3)
    axs[0][0].set_ylabel("e_x = x_r − x [m]")
    outside_legend(axs[0][-1])
    shown = "" if len(values) == len(by_value) else " (%d of its %d values)" % (len(values), len(by_value))
    # One seed's trace: the boxes and tables carry the evidence, so these go to the appendix.
    return rep.figure(fig, name, "x error of one seed for the `%s` settings%s." % (fam, shown), appendix=True)


def part_control_extras(rep, sec):
    runs = ControlRuns(rep)
    summary = rep.results.optional(rep.results.json, "control", "summary.json") or {}
    families = OrderedDict()
    for s in runs.settings:
        fam, val, rest = setting_family(s)
        if fam != "main":
            families.setdefault(fam, []).append((s, val, rest))
    if not families:
        sec.add(para("runs.csv holds only the paper's sweep (no missions, latency or rate sweeps, predictors).", "note"))
        return
    series = rep.facts.get("control_series", {})
    for fam, members in families.items():
        if fam == "predictors" and part_predictors(rep, sec, summary):
            continue
        if fam == "scatter" and part_scatter(rep, sec, summary, runs, [m[0] for m in members]):
            continue
        members.sort(key=lambda m: (natural_key(m[1]), natural_key(m[2])))
        names = [s for s, _, _ in members]
        by_value = OrderedDict()
        for s, val, rest in members:
            by_value.setdefault(val, []).append((s, rest))
        sec.add(tag("h3", "Settings %s" % fam))
        for extra in (TermNotes(rep).note(FAMILY_TERMS.get(fam, [])), family_takeaway(summary, fam)):
            if extra is not None:
                sec.add(extra)
        vals = [to_float(v) for v in by_value]
        numeric = len(vals) > 2 and not any(math.isnan(v) for v in vals)
        if numeric:  # a sweep: the mean against the value says more than a box per setting
            fig, axs = subplots(1, 2, w=5.0, h=3.5)
            rests = sorted({r for _, _, r in members}, key=lambda r: (r != "no-model", natural_key(r)))
            for ax, (col, label) in zip(axs[0], CONTROL_METRICS):
                for i, var in enumerate(rests):
                    pts = [(to_float(v), runs.values(s, col)) for s, v, r in members if r == var]
                    pts = [(x, v) for x, v in pts if len(v)]
                    style = dict(color="k", marker="o") if var == "no-model" else marker_cycle(i)
                    ax.errorbar([x for x, _ in pts], [v.mean() for _, v in pts], yerr=[v.std() for _, v in pts],
                                capsize=3, label=rest_label(var) or fam, **style)
                ax.set_xlabel("%s [%s]" % (fam, FAMILY_UNITS[fam]) if fam in FAMILY_UNITS else fam)
                ax.set_ylabel(label + ", mean ± std over seeds")
                ax.grid(alpha=0.3)
            outside_legend(axs[0][1])
            sec.add(rep.figure(fig, "control_sweep_" + fam, "Mean RMSE (left) and IAE (right) of e_x against %s, "
                               "one line per predictor setting; bars: ± one standard deviation over the seeds."
                               % fam))
        else:
            sec.add(family_boxes(rep, runs, fam, by_value, "control_" + fam))
            if fam in APPENDIX_FAMILIES:
                sec.add(para(Raw("Its box plot is in the <a href=\"appendix.html\">appendix</a>; the numbers are "
                                 "below."), "note"))
        family_errors(rep, series, fam, by_value, "control_error_" + fam)  # to the appendix
        sec.add(details("the `%s` settings as numbers (%d; every column: control/runs.csv)" % (fam, len(names)),
                        settings_table(runs, names)))
    moved = len(rep.appendix_figures.get(sec.sid, []))
    if moved:
        sec.add(para(Raw("%d figures of this section (the x error of one seed per family, and the box plots of the "
                         "families %s) are in the <a href=\"appendix.html\">appendix</a>." % (
                             moved, ", ".join(APPENDIX_FAMILIES))), "note"))


# ------------------------------------------------------------ issue 13: what the model adds

# Every term the control section uses, defined where it first appears (term_note).
TERMS = OrderedDict([
    ("no-model", "the controller uses the latest pose measurement as it is (velocities from divided differences)"),
    ("Δt_m", "how far ahead, in seconds, a predictor integrates a new measurement before the controller uses it"),
    ("mr-euler-forward", "the paper's predictor: eq. (1) with eq. (4)'s inputs from the command history, integrated "
                         "with multirate forward Euler (H = 0.005 s, m = 2)"),
    ("rk4", "the same prediction (same model, inputs, Δt_m and step H) integrated with single-rate RK4"),
    ("euler", "the same prediction integrated with single-rate explicit Euler"),
    ("kinematic", "no model: the measured position moved on by the measured velocity times Δt_m"),
    ("replay", "a predictor that knows each measurement's time stamp and replays the commands sent since through a "
               "model of the vehicle with its onboard loops (PX4 EKF2's output predictor); no Δt_m to tune"),
    ("phase lead", "a gain at zero sensor latency: nothing is late, so the prediction cannot be compensating a "
                   "delay; it acts as a lead term that adds damping to the P loop"),
    ("selection / test seeds", "each best Δt_m is chosen on the first half of the seeds and every comparison is "
                               "made on the other half, so a gain is not the best of many noisy means"),
    ("interval", "the 95 % confidence interval (Welch) of the error's reduction; a verdict is `tie` when the "
                 "interval contains 0: the difference is inside the noise"),
    ("eq4=dt_m", "eq. (4)'s inputs held over the whole Δt_m instead of one control period (the literal reading)"),
    ("tilt / tilt-pd", "the real AR.Drone firmware interface (commands are tilt fractions), with the P loop "
                       "(tilt) or the PD loop (tilt-pd)"),
    ("pd / pd-filtered", "a PD outer loop on the raw / low-passed measured velocity"),
    ("derivative=filtered", "the P loop with low-passed measured velocities fed to the predictors"),
    ("mismatch=<airframe>", "the vehicle flies another airframe than the predictor's nominal one"),
    ("sweep=wide", "the paper's predictor at Δt_m beyond the paper's 0.05–0.30 s"),
    ("scatter", "besides the sensor noise, the seed draws the start, the step's size and sign and the vehicle's "
                "initial offset and velocity"),
])

# Which terms each family needs (defined once, at the first family that uses them).
FAMILY_TERMS = {"predictor": ["replay"], "eq4": ["eq4=dt_m"], "vehicle": ["tilt / tilt-pd"],
                "controller": ["pd / pd-filtered"], "derivative": ["derivative=filtered"],
                "mismatch": ["mismatch=<airframe>"], "sweep": ["sweep=wide"], "latency": ["phase lead"],
                "predictors": ["rk4", "euler", "kinematic", "replay", "phase lead"], "scatter": ["scatter"]}

PREDICTORS = ("mr-euler-forward", "rk4", "euler", "kinematic", "replay")
# The integrators as in every other figure (plotting.method_style); the two predictors
# without a model in colours and markers no integrator has.
PREDICTOR_STYLE = dict({p: method_style(p) for p in ("mr-euler-forward", "rk4", "euler")},
                       kinematic=dict(color="#c49c94", marker="D"), replay=dict(color="#7f7f7f", marker="8"))


def p_text(p):
    """SPEC 5: a p-value below 1e-16 is a bound, never "100 % confidence"."""
    v = to_float(p)
    if math.isnan(v):
        return "p = n/a"
    return "p < 1e-16" if v < 1e-16 else "p = %s" % fmt(v)


def reduction(c):
    """A comparison as (reduction %, low, high): the page's one convention (summary.json
    `convention`), positive = lower error with the predictor (the `with` side); the
    interval is diff_mean's over the no-model mean (reduction_ci95_* where the study
    wrote them)."""
    if "reduction_percent" in c:
        return tuple(to_float(c.get(k)) for k in ("reduction_percent", "reduction_ci95_low", "reduction_ci95_high"))
    w = to_float(c.get("without_mean"))
    imp = to_float(c.get("improvement_percent"))
    lo, hi = to_float(c.get("ci95_low")), to_float(c.get("ci95_high"))
    return imp, -100 * hi / w, -100 * lo / w


def reduction_text(c):
    imp, lo, hi = reduction(c)
    if math.isnan(imp):
        return "–"
    word = {"lower": "lower", "higher": "higher", "tie": "tie"}.get(c.get("verdict"), "?")
    return "%s %% [%s, %s] %s, %s" % (signed(imp), signed(lo), signed(hi), word, p_text(c.get("p")))


# ------------------------------------------------------------ issue 22: the answer, from the data

CONVENTION = ("Convention (every table, figure and sentence of this section): a change is the reduction of the "
              "error in percent of the no-model mean (or of the side named first), positive = lower error with "
              "the predictor (or the side named second), negative = higher; [a, b] is its 95 % interval (Welch) on "
              "the test seeds, and a difference whose interval contains 0 is a tie: inside the noise, no winner.")


def verdict_words(c, lower="lowers", higher="raises", tie="ties with"):
    return {"lower": lower, "higher": higher, "tie": tie}.get(c.get("verdict"), "compares with")


def interval_text(c):
    """'−0.3 % [−2.1, +1.5], p = 0.35 (two-sided)' in the page's convention."""
    r, lo, hi = reduction(c)
    p = to_float(c.get("p_two_sided"))
    return "%s %% [%s, %s]%s" % (signed(r), signed(lo), signed(hi), "" if math.isnan(p) else ", %s two-sided" % p_text(p))


def seed_counts(g):
    """(runs per setting, selection seeds, test seeds) of a group or of the summary."""
    sel, test = g.get("selection_seeds") or [], g.get("test_seeds") or []
    return g.get("runs_per_setting") or len(sel) + len(test), len(sel), len(test)


def seeds_text(g):
    n, sel, test = seed_counts(g)
    seeds = g.get("selection_seeds") or []
    tseeds = g.get("test_seeds") or []
    span = lambda v: ("%d–%d" % (v[0], v[-1]) if len(v) > 1 else str(v[0])) if v else "?"
    return "%d seeds per setting: the best Δt_m is chosen on %d (seeds %s) and tested on the other %d (seeds %s)" % (
        n, sel, span(seeds), test, span(tseeds))


def plateau_range(p):
    if not p:
        return None
    lo, hi = to_float(p.get("dt_m_low")), to_float(p.get("dt_m_high"))
    return (lo, hi) if not (math.isnan(lo) or math.isnan(hi)) else None


def plateau_text(p):
    """The Δt_m that the test seeds cannot tell from the best (summary.json `plateau`)."""
    rng = plateau_range(p)
    if rng is None:
        return ""
    ties = [c for c in p.get("candidates", []) if c.get("tie")]
    inside = [c for c in ties if rng[0] <= to_float(c.get("dt_m")) <= rng[1]]
    if rng[0] == rng[1]:
        text = ("No other Δt_m ties with the best %s s on the test seeds (every 95 %% interval of the RMSE "
                "difference excludes 0): the optimum is a point of this grid." % fmt(p.get("best_dt_m")))
    else:
        text = ("On the test seeds Δt_m = %s to %s s cannot be told from the best %s s (the 95 %% interval of the "
                "RMSE difference contains 0: %s): the optimum is a plateau, %s–%s s, not a point." % (
                    fmt(rng[0]), fmt(rng[1]), fmt(p.get("best_dt_m")),
                    ", ".join("%s s %s" % (fmt(c.get("dt_m")), p_text(c.get("p_two_sided"))) for c in inside),
                    fmt(rng[0]), fmt(rng[1])))
    if p.get("at_sweep_edge"):
        text += " It reaches the edge of the sweep, so it may extend beyond it."
    if not p.get("contiguous", True):
        text += (" Outside it, %s also tie(s) with the best, separated by a Δt_m that does not."
                 % ", ".join(fmt(c.get("dt_m")) + " s" for c in ties if c not in inside))
    return text


def headline(summary):
    """What the control study answers, each clause from summary.json (`comparison`,
    `plateau`, `attribution`); None without the attribution."""
    a = summary.get("attribution")
    comp = summary.get("comparison", {}).get("rmse")
    if not a or not comp:
        return None
    out = []
    rng = plateau_range(summary.get("plateau"))  # the paper's sweep, whose best `comparison` tests
    where = "the plateau %s–%s s" % (fmt(rng[0]), fmt(rng[1])) if rng and rng[0] != rng[1] else \
        "%s s" % fmt(summary.get("best_dt_m"))
    n, _, test = seed_counts(summary)
    out.append("On the paper's experiment the paper's predictor (best Δt_m: %s) %s the RMSE of e_x against no model: "
               "%s (%d test seeds of %d)." % (where, verdict_words(comp), interval_text(comp), test, n))
    ig = a.get("integrators", {})
    t = ig.get("vs_mr_euler_forward", {})
    integrators_tie = bool(t.get("comparisons")) and t.get("tie") == t.get("comparisons")
    if t.get("comparisons"):
        if integrators_tie:
            out.append("rk4 or euler in place of mr-euler-forward (same model, inputs and step) moves that reduction "
                       "by at most %s percentage points over %d cells (the predictors and scatter families), and "
                       "ties with mr-euler-forward in all %d "
                       "direct comparisons: none of the gain is the multirate integrator's."
                       % (fmt(to_float(ig.get("max_gap_points"))), ig.get("cells", 0), t["comparisons"]))
        else:
            out.append("rk4 or euler in place of mr-euler-forward moves the reduction by at most %s percentage "
                       "points over %d cells; against mr-euler-forward directly they tie in %d, are lower in %d "
                       "and higher in %d of %d comparisons." % (
                           fmt(to_float(ig.get("max_gap_points"))), ig.get("cells", 0), t.get("tie", 0), t.get("lower", 0),
                           t.get("higher", 0), t["comparisons"]))
    k = a.get("kinematic", {})
    kt = k.get("vs_mr_euler_forward", {})
    if k.get("cells_where_mr_euler_forward_lowers"):
        out.append("A kinematic extrapolation, which uses no model, keeps %s of the predictor's reduction "
                   "(median over the %d cells where the predictor lowers the RMSE; %s to %s) and ties "
                   "with the predictor in %d of %d cells." % (
                       pct(k.get("share_median")), k["cells_where_mr_euler_forward_lowers"],
                       pct(k.get("share_min")), pct(k.get("share_max")),
                       kt.get("tie", 0), kt.get("comparisons", 0)))
    pd = a.get("pd_without_model_vs_p_with_predictor", {})
    main = pd.get("paper_experiment")
    pd_tie = False
    if main:
        pd_tie = main.get("verdict") == "tie"
        out.append("A PD outer loop without any model %s the P loop with the predictor: RMSE %s m against %s m, "
                   "reduction by the PD loop %s%s." % (
                       verdict_words(main, "beats", "loses to", "ties with"), fmt(main.get("with_mean")),
                       fmt(main.get("without_mean")), interval_text(main),
                       "" if not pd.get("cells_tally", {}).get("comparisons") else
                       "; in the predictors family's cells PD without a model ties in %(tie)d, has the lower error "
                       "in %(lower)d and the higher in %(higher)d of %(comparisons)d" % pd["cells_tally"]))
    if integrators_tie and pd_tie and comp.get("verdict") == "lower":
        out.append("So the gain is lead (damping) that the P loop lacks, not prediction by the multirate model: a "
                   "derivative term gives the same.")
    return " ".join(out)


class TermNotes:
    """Defines each term once, where the page first uses it."""

    def __init__(self, rep):
        self.done = rep.facts.setdefault("control_terms_defined", set())

    def note(self, names):
        new = [n for n in names if n in TERMS and n not in self.done]
        self.done.update(new)
        return para("Terms: " + "; ".join("%s: %s" % (n, TERMS[n]) for n in new) + ".", "note") if new else None


def groups_of(summary, fam):
    return [g for g in summary.get("groups", []) if g.get("group", "").split("=", 1)[0] == fam]


def family_takeaway(summary, fam):
    """One sentence from summary.json's groups of a family: where the paper's predictor
    (its best Δt_m on the selection seeds) lowers, ties or raises the RMSE and IAE of e_x
    on the test seeds, the range of the change, and any best Δt_m at a sweep's edge."""
    gs = [g for g in groups_of(summary, fam) if "comparison" in g or "replay_comparison" in g]
    if not gs:
        return None
    key = "comparison" if all("comparison" in g for g in gs) else "replay_comparison"
    who = "the paper's predictor (best Δt_m per value)" if key == "comparison" else "the replay predictor"
    parts = []
    for metric in ("rmse", "iae"):
        verdicts = [g[key][metric].get("verdict") for g in gs]
        imps = [(reduction(g[key][metric])[0], g["group"].split("=", 1)[1]) for g in gs]
        lo, hi = min(imps), max(imps)
        rng = ("%s %% (%s)" % (signed(lo[0]), lo[1]) if lo == hi else
               "%s %% (%s) to %s %% (%s)" % (signed(lo[0]), lo[1], signed(hi[0]), hi[1]))
        parts.append("%s lower at %d, tie at %d, higher at %d of %d values, reduction %s" % (
            metric.upper(), verdicts.count("lower"), verdicts.count("tie"), verdicts.count("higher"), len(gs), rng))
    tail = ""
    for g in gs:
        value, dtm = g["group"].split("=", 1)[1], fmt(g.get("best_dt_m"))
        if g.get("best_edge") == "upper":
            tail += (" At %s the best Δt_m (%s s) is still the largest tried, after the sweep was widened: the "
                     "optimum may lie beyond it." % (value, dtm))
        elif g.get("best_edge") == "lower":
            below = "the paper's own sweep" if fam == "sweep" else "Δt_m → 0, which is no-model itself"
            tail += (" At %s the best Δt_m (%s s) is the smallest tried: less prediction is better there, and "
                     "the sweep continues downward in %s." % (value, dtm, below))
    return para("Takeaway (`%s`, %s against no-model on the test seeds): %s.%s" % (
        fam, who, "; ".join(parts), tail), "finding")


def cells(summary):
    """The predictors family: {(mission, loop): [(latency, group), ...]} by latency."""
    out = OrderedDict()
    for g in groups_of(summary, "predictors"):
        t = g.get("tags", {})
        out.setdefault((t.get("mission"), t.get("loop")), []).append((to_float(t.get("latency")), g))
    for v in out.values():
        v.sort(key=lambda x: x[0])
    return out


def gain_figure(rep, table):
    """RMSE (top) and IAE (bottom) reduction of each predictor against no-model, by latency,
    one column per mission and loop, with the 95 % intervals."""
    keys = list(table)
    fig, axs = subplots(2, len(keys), w=3.4, h=3.0)
    for j, key in enumerate(keys):
        for r, metric in enumerate(("rmse", "iae")):
            ax = axs[r][j]
            for k, p in enumerate(PREDICTORS):
                pts = [(lat + (k - 2) * 0.004, reduction(g["predictors"][p]["comparison"][metric]))
                       for lat, g in table[key] if p in g.get("predictors", {})]
                if not pts:
                    continue
                x = [a for a, _ in pts]
                y = np.array([c[0] for _, c in pts])
                err = np.array([[c[0] - c[1] for _, c in pts], [c[2] - c[0] for _, c in pts]])
                ax.errorbar(x, y, yerr=err, capsize=2, ms=4, lw=1, label=p, **PREDICTOR_STYLE[p])
            ax.axhline(0, color="k", lw=0.7)
            ax.axvspan(-0.01, 0.01, color="#fff0c0", zorder=0)
            ax.set_title("%s, %s loop" % key, fontsize="medium")
            ax.set_xlabel("sensor latency [s]")
            ax.grid(alpha=0.3)
    axs[0][0].set_ylabel("RMSE of e_x: reduction [%]\n(> 0: lower with the predictor)")
    axs[1][0].set_ylabel("IAE of e_x: reduction [%]\n(> 0: lower with the predictor)")
    outside_legend(axs[0][-1])
    return rep.figure(fig, "control_predictors_gain", "Reduction of the x error against no-model for each predictor "
                      "(its best Δt_m on the selection seeds, tested on the test seeds), by sensor latency; bars: "
                      "95 % intervals; shaded: zero latency, where a gain is phase lead. Read: the lines of "
                      "mr-euler-forward, rk4 and euler lie on top of each other.")


def gains_table(table):
    rows = []
    for (mission, loop), items in table.items():
        for lat, g in items:
            for p in PREDICTORS:
                e = g.get("predictors", {}).get(p)
                if not e:
                    continue
                dtm = e.get("best_dt_m")
                rng = plateau_range(g.get("plateau")) if p == "mr-euler-forward" else None
                rows.append(["%s / %s" % (mission, loop), fmt(lat), p,
                             "–" if dtm is None else fmt(dtm) + (" (edge)" if e.get("best_at_edge") else "")
                             + (" (ties: %s–%s)" % (fmt(rng[0]), fmt(rng[1])) if rng and rng[0] != rng[1] else ""),
                             reduction_text(e["comparison"]["rmse"]), reduction_text(e["comparison"]["iae"]),
                             fmt(e.get("prediction_error_mean"), 3)])
    return html_table(["mission / loop", "latency [s]", "predictor", "best Δt_m [s]",
                       "RMSE reduction [95 % interval]", "IAE reduction [95 % interval]", "prediction error [m]"],
                      rows, cls="wide")


def cost_rows(rep):
    """control/predictor_cost.csv as a list of dicts, or [] when the study did not write it."""
    path = rep.results.path("control", "predictor_cost.csv")
    if not path or not os.path.exists(path):
        return []
    with open(path, newline="") as f:
        return [dict(r, **{k: to_float(v) for k, v in r.items() if k not in ("predictor", "sweep", "setting")})
                for r in csv.DictReader(f)]


def cost_at(rows, predictor, latency=None, H=None, sweep=None):
    for r in rows:
        if r["predictor"] == predictor and (latency is None or (r["sweep"] == "latency" and r["latency"] == latency)) \
                and (H is None or (r["sweep"] == "H" and abs(r["H"] - H) < 1e-12)) \
                and (sweep is None or r["sweep"] == sweep):
            return r
    return None


def spread(values):
    v = sorted(values)
    return "%s to %s" % (signed(v[0]), signed(v[-1])) if v else "–"


def answer_integrators(table):
    """How much of mr-euler-forward's gain survives with rk4 and euler in its place."""
    gaps = []
    for items in table.values():
        for _, g in items:
            pr = g.get("predictors", {})
            if "mr-euler-forward" not in pr:
                continue
            base = reduction(pr["mr-euler-forward"]["comparison"]["rmse"])[0]
            for p in ("rk4", "euler"):
                if p in pr:
                    gaps.append(abs(reduction(pr[p]["comparison"]["rmse"])[0] - base))
    if not gaps:
        return None
    return ("With rk4 or euler in place of mr-euler-forward (same model, inputs and step) the RMSE reduction "
            "stays within %s percentage points of the paper's predictor in all %d cells." % (fmt(max(gaps)), len(gaps) // 2))


def answer_kinematic(table):
    """The share of the model's gain a model-free extrapolation already gives."""
    shares, n = [], 0
    for items in table.values():
        for _, g in items:
            pr = g.get("predictors", {})
            if "mr-euler-forward" in pr and "kinematic" in pr:
                c = pr["mr-euler-forward"]["comparison"]["rmse"]
                if c.get("verdict") == "lower":
                    n += 1
                    shares.append(reduction(pr["kinematic"]["comparison"]["rmse"])[0] / reduction(c)[0])
    if not shares:
        return "The paper's predictor lowers the RMSE in none of the cells, so there is no gain to share."
    return ("Where the paper's predictor lowers the RMSE (%d cells), the kinematic extrapolation, which uses no "
            "model, keeps %s of that gain (median; %s to %s)." % (
                n, pct(float(np.median(shares))), pct(min(shares)), pct(max(shares))))


def answer_phase_lead(table):
    out = []
    for (mission, loop), items in table.items():
        for lat, g in items:
            e = g.get("predictors", {}).get("mr-euler-forward")
            if lat == 0 and e:
                out.append("%s / %s: RMSE %s, IAE %s" % (mission, loop, reduction_text(e["comparison"]["rmse"]),
                                                         reduction_text(e["comparison"]["iae"])))
    return ("At zero latency (phase lead) the paper's predictor reduces the error by: %s." % "; ".join(out)) \
        if out else None


def answer_where(table):
    out = []
    for (mission, loop), items in table.items():
        v = [(lat, g["predictors"]["mr-euler-forward"]["comparison"]["rmse"]) for lat, g in items
             if "mr-euler-forward" in g.get("predictors", {})]
        def at(w):
            lats = [fmt(lat) for lat, c in v if c.get("verdict") == w]
            return "%s at %s s" % (w, ", ".join(lats)) if lats else None
        said = [x for x in (at("lower"), at("tie"), at("higher")) if x]
        out.append("%s / %s loop: %s (RMSE reduction %s %%)" % (mission, loop, "; ".join(said),
                                                            spread([reduction(c)[0] for _, c in v])))
    return "Where it helps or hurts: " + "; ".join(out) + "." if out else None


def answer_why(rows):
    none, mr = cost_at(rows, "none", latency=0.1), cost_at(rows, "mr-euler-forward", latency=0.1)
    sweep = cost_at(rows, "mr-euler-forward", H=mr["H"]) if mr else None
    if not (none and mr):
        return None
    text = ("Why: at 0.1 s latency the paper's predictor puts its estimate %s m from the true position (RMS over "
            "the ticks) against %s m for the raw measurement, so it does not know the state better; it moves the "
            "estimate ahead along the motion, which a P loop reads as damping (lead). The replay predictor, which "
            "models the onboard loops and uses the stamps, is at %s m." % (
                fmt(mr["prediction_error"], 3), fmt(none["prediction_error"], 3),
                fmt((cost_at(rows, "replay", latency=0.1) or {}).get("prediction_error"), 3)))
    if sweep and to_float(sweep.get("integration_error")) > 0:
        text += (" The integrator's own error (against rk4 at a tiny step) is %s m, %s times smaller than the "
                 "prediction error, which the model (eq. (4)'s inputs against a vehicle with its own loops) and "
                 "the sensor set." % (fmt(sweep["integration_error"], 2),
                                      fmt(mr["prediction_error"] / sweep["integration_error"])))
    return text


def answer_replay(rows, summary):
    """Why the replay predictor's prediction error exceeds the raw measurement's under the
    sensor's noise (issue 22): the noise-free cost runs and the low-passed velocities."""
    quiet = {p: cost_at(rows, p, sweep="noise-free") for p in ("none", "replay", "mr-euler-forward")}
    noisy = {p: cost_at(rows, p, latency=quiet["none"]["latency"]) if quiet["none"] else None
             for p in ("none", "replay")}
    if not (quiet["none"] and quiet["replay"] and noisy["none"] and noisy["replay"]):
        return None
    q = lambda p, k="prediction_error": fmt(quiet[p][k], 2) if quiet[p] else "–"
    text = ("The replay predictor's error (%s m at %s s latency, above the raw measurement's %s m) is not a bug: "
            "with the sensor's noise off it is at %s m against %s m for the raw measurement (the paper's predictor: "
            "%s m), so the replay itself follows the vehicle. Under noise it carries the measured velocity over the "
            "delay, and that velocity, a divided difference of two noisy positions one sample apart, is off by %s m/s "
            "(RMS, the raw measurement's velocity error): per axis its error is the position noise times "
            "√((1 + r)² + r²), r = delay / sample interval, while the raw measurement's is the noise alone plus the "
            "motion during the delay." % (
                fmt(noisy["replay"]["prediction_error"], 2), fmt(noisy["replay"]["latency"]),
                fmt(noisy["none"]["prediction_error"], 2), q("replay"), q("none"), q("mr-euler-forward"),
                fmt(noisy["none"]["prediction_error_v"], 2)))
    st = summary.get("settings", {})
    fr, fn = st.get("derivative=filtered/predictor=replay", {}), st.get("derivative=filtered/no-model", {})
    if fr.get("prediction_error_mean") is not None and fn.get("prediction_error_mean") is not None:
        text += (" With low-passed velocities (derivative=filtered) the replay predictor is at %s m against %s m."
                 % (fmt(fr["prediction_error_mean"], 2), fmt(fn["prediction_error_mean"], 2)))
    return text


def answer_cost(rep, rows, summary):
    mr, rk4 = cost_at(rows, "mr-euler-forward", latency=0.1), cost_at(rows, "rk4", latency=0.1)
    s = summary.get("predictor_cost", {}).get("rk4", {}).get("integration_error", {}).get("rhs_per_tick", {})
    if not (mr and rk4 and s):
        return None
    step, equal, kind = (to_float(s.get("equal_step_saving")), to_float(s.get("equal_error_saving")),
                         s.get("equal_error_kind"))
    rep.facts["control_predictor_saving"] = (step, equal, kind)
    why = {"at_most": ", a bound: rk4 is more accurate than mr-euler-forward at every step tried, even its "
                      "coarsest, so at equal error it could be cheaper still",
           "at_least": ", a bound: rk4 is less accurate at every step tried",
           "interpolated": ", interpolated on rk4's step sweep"}.get(kind, "")
    return ("Cost: the paper's predictor takes %s µs per control tick on average (%s of the 25 ms budget; "
            "median tick %s µs), rk4 %s µs (%s; median %s µs), measured on a shared machine (the least disturbed "
            "run). In RHS component evaluations per tick, which do not depend on the machine, mr-euler-forward "
            "saves %s against rk4 at equal step (the paper's kind of saving) and %s at equal integration "
            "error%s." % (
                fmt(mr["tick_us_mean"], 3), pct(mr["tick_share"], 3), fmt(mr["tick_us_median"], 3),
                fmt(rk4["tick_us_mean"], 3), pct(rk4["tick_share"], 3), fmt(rk4["tick_us_median"], 3),
                pct(step), pct(equal), why))


def part_control_answer(rep, sec, summary):
    """Does the multirate model help, and why: the answer first, generated from the numbers."""
    table = cells(summary)
    if not table:
        return
    rows = cost_rows(rep)
    # The integrators' and the kinematic share are in the answer above the section's first table.
    items = [answer_phase_lead(table), answer_where(table), answer_why(rows), answer_replay(rows, summary),
             answer_cost(rep, rows, summary)]
    sec.add(tag("h3", "Does the multirate model help, and why?"))
    terms = TermNotes(rep).note(["Δt_m", "mr-euler-forward", "rk4", "euler", "kinematic", "replay", "phase lead",
                                 "selection / test seeds", "interval"])
    if terms is not None:
        sec.add(terms)
    items = [i for i in items if i]
    rep.facts["control_answer"] = items  # for "What we found", should it quote them
    sec.add(Raw("<ul>%s</ul>" % "".join("<li>%s</li>" % esc(i) for i in items)))


def sweep_points(rows, predictor, col):
    return sorted((r["H"], r[col], r["rhs_per_tick"]) for r in rows
                  if r["sweep"] == "H" and r["predictor"] == predictor and r[col] > 0)


def cost_caption(rows):
    """What to read from the cost figure, from its numbers."""
    mr, rk4 = sweep_points(rows, "mr-euler-forward", "integration_error"), sweep_points(rows, "rk4", "integration_error")
    left = ""
    if mr and rk4:
        worst_rk4 = max(e for _, e, _ in rk4)
        best_mr = min(e for _, e, _ in mr)
        left = (" Left: rk4 at its coarsest step is %s than mr-euler-forward at its finest." %
                ("more accurate" if worst_rk4 < best_mr else "less accurate"))
    pe = [r["prediction_error"] for r in rows if r["sweep"] == "H"]
    right = ""
    if pe:
        right = (" Right: against the true state every step and integrator gives %s to %s m, beside the raw "
                 "measurement's (no-model, dashed) and the replay predictor's (dotted) at the same latency."
                 % (fmt(min(pe)), fmt(max(pe))))
    return ("The predictor's error against its work per control tick as its step H (labels, s) is swept at the cost "
            "runs' latency." + left + right)


def cost_figure(rep, rows):
    """Work-precision of the predictor: integration error (left, log-log) and prediction
    error against the true state (right, linear from 0) against RHS evaluations per tick."""
    fig, axs = subplots(1, 2, w=4.6, h=3.6)
    lat = next((r["latency"] for r in rows if r["sweep"] == "H"), None)
    for ax, col in zip(axs[0], ("integration_error", "prediction_error")):
        for p in ("mr-euler-forward", "rk4", "euler"):
            pts = sweep_points(rows, p, col)
            if not pts:
                continue
            ax.plot([c for _, _, c in pts], [e for _, e, _ in pts], "-", label=p, **PREDICTOR_STYLE[p])
            for H, e, c in pts if col == "integration_error" else ():  # the right panel's points overlap
                ax.annotate("%g" % H, (c, e), fontsize=6, xytext=(3, 2), textcoords="offset points")
        ax.set_xscale("log")
        ax.set_xlabel("RHS component evaluations per control tick")
        ax.grid(alpha=0.3, which="both")
    axs[0][0].set_yscale("log")
    axs[0][0].set_ylabel("integration error [m]\n(against rk4 at a tiny step)")
    for name, style in (("none", "--"), ("replay", ":")):
        r = cost_at(rows, name, latency=lat) if lat is not None else None
        if r:
            axs[0][1].axhline(r["prediction_error"], color="k", ls=style, lw=1,
                              label="no-model" if name == "none" else "replay")
    axs[0][1].set_ylim(bottom=0)
    axs[0][1].set_ylabel("prediction error [m]\n(against the true state)")
    outside_legend(axs[0][1])
    return rep.figure(fig, "control_predictor_cost", cost_caption(rows))


def cost_table(rows):
    body = [[r["predictor"], r["sweep"], fmt(r["latency"]), fmt(r["H"]), fmt(r["dt_m"]), fmt(r["tick_us_median"], 3),
             fmt(r["tick_us_mean"], 3), pct(r["tick_share"]), fmt(r["rhs_per_tick"]),
             fmt(r["prediction_error"]), fmt(r["integration_error"], 3), fmt(r["runs"])] for r in rows]
    return html_table(["predictor", "sweep", "latency [s]", "H [s]", "Δt_m [s]", "µs per tick (median)",
                       "µs per tick (mean)", "share of 25 ms", "RHS components per tick", "prediction error [m]",
                       "integration error [m]", "runs"], body, cls="wide")


def part_predictors(rep, sec, summary):
    """The predictors family (issue 13): gains by latency, mission and loop; the cost."""
    table = cells(summary)
    if not table:
        return False
    sec.add(tag("h3", "Settings predictors: every predictor against no-model"))
    terms = TermNotes(rep).note(FAMILY_TERMS["predictors"])
    if terms is not None:
        sec.add(terms)
    said = [x for x in (answer_integrators(table), answer_kinematic(table), answer_where(table)) if x]
    if said:
        sec.add(para("Takeaway (`predictors`): " + " ".join(said), "finding"))
    groups = [g for items in table.values() for _, g in items]
    counts = sorted({seed_counts(g) for g in groups})
    if counts:
        sec.add(para("Seeds: every setting of this family ran on %s%s; the paper's sweep and the other families "
                     "ran on %s seeds per setting." % (
                         seeds_text(groups[0]), "" if len(counts) == 1 else " (the cells differ: %s)" % ", ".join(
                             "%d = %d + %d" % c for c in counts), fmt(summary.get("runs_per_setting"))), "note"))
    sec.add(gain_figure(rep, table))
    sec.add(details("the predictors family as numbers (best Δt_m, reduction [95 % interval], p)", gains_table(table)))
    part_predictor_cost(rep, sec, summary)
    return True


def part_predictor_cost(rep, sec, summary):
    """What each predictor costs per control tick (control/predictor_cost.csv): the figure
    and the savings here, the per-setting table on the appendix page."""
    rows = cost_rows(rep)
    if rows:
        sec.add(tag("h3", "What each predictor costs per control tick"))
        sec.add(cost_figure(rep, rows))
        pc = summary.get("predictor_cost", {})
        lines = []
        for other in ("rk4", "euler"):
            for err in ("integration_error", "prediction_error"):
                s = pc.get(other, {}).get(err, {}).get("rhs_per_tick", {})
                if s:
                    lines.append("against %s at equal %s: %s (%s), at equal step: %s" % (
                        other, err.replace("_", " "), pct(s.get("equal_error_saving")),
                        s.get("equal_error_kind"), pct(s.get("equal_step_saving"))))
        if lines:
            sec.add(para("Saving of mr-euler-forward in RHS evaluations per tick (SPEC 3: interpolated on the other's "
                         "H sweep; at_most / at_least: no step brackets the error, a bound): " + "; ".join(lines) + ".",
                         "finding"))
        # The table itself (one row per predictor setting: 33 in --quick) goes
        # to the appendix page (the page budget: only its figure and savings stay here), as a
        # subsection of this section there; the page's appendix note names it.
        title = PREDICTOR_COST_TABLE % len(rows)
        rep.appendix_subsections.setdefault(sec.sid, []).append(
            (title, esc(tag("h3", title)) + esc(details("the %d rows" % len(rows), cost_table(rows)))))
        sec.add(para(Raw("The cost per predictor setting as a table (%d rows) is on the <a href=\"appendix.html#%s\">"
                         "appendix page</a>; every column: %s." % (len(rows), sec.sid,
                                                                  rep.raw_link("control", "predictor_cost.csv"))),
                     "note"))


# The title of the per-setting predictor cost table on the appendix page.
PREDICTOR_COST_TABLE = "control/predictor_cost.csv, one row per predictor setting (%d rows)"


def scatter_sentence(summary):
    """Every predictor in the scatter family, where the seed also moves the start and the step."""
    gs = groups_of(summary, "scatter")
    pr = gs[0].get("predictors", {}) if gs else {}
    if not pr:
        return None
    return para("With the start, the step and the initial state drawn from the seed as well, the RMSE reduction is: "
                + "; ".join("%s %s" % (p, reduction_text(pr[p]["comparison"]["rmse"])) for p in PREDICTORS if p in pr)
                + ". Paired by seed (each seed flies the same draws in every setting) the mr-euler-forward "
                "reduction is %s." % paired_text(pr.get("mr-euler-forward", {}).get("comparison", {}).get("rmse", {})),
                "finding")


def paired_text(c):
    """The paired-by-seed reduction of a comparison, in the page's convention."""
    w, pd_ = to_float(c.get("without_mean")), c.get("paired", {})
    vals = [-100 * to_float(pd_.get(k)) / w for k in ("diff_mean", "ci95_high", "ci95_low")]
    if any(math.isnan(v) for v in vals):
        return "–"
    return "%s %% [%s, %s]" % tuple(signed(v) for v in vals)


def scatter_figure(rep, pr):
    """Each predictor's RMSE and IAE reduction in the scatter family: Welch's interval
    (unpaired, SPEC 5) beside the paired one (the same seed flies the same draws)."""
    names = [p for p in PREDICTORS if p in pr]
    fig, axs = subplots(1, 2, w=4.4, h=3.2)
    for ax, metric in zip(axs[0], ("rmse", "iae")):
        for k, p in enumerate(names):
            c = pr[p]["comparison"][metric]
            imp, lo, hi = reduction(c)
            w = to_float(c.get("without_mean"))
            pd_ = c.get("paired", {})
            plo, phi = -100 * to_float(pd_.get("ci95_high")) / w, -100 * to_float(pd_.get("ci95_low")) / w
            style = PREDICTOR_STYLE[p]
            ax.errorbar([k - 0.12], [imp], yerr=[[imp - lo], [hi - imp]], capsize=3, color=style["color"],
                        marker=style["marker"], label="Welch" if k == 0 else None)
            pm = -100 * to_float(pd_.get("diff_mean")) / w
            ax.errorbar([k + 0.12], [pm], yerr=[[pm - plo], [phi - pm]], capsize=3, color=style["color"],
                        marker=style["marker"], mfc="white", label="paired by seed" if k == 0 else None)
        ax.axhline(0, color="k", lw=0.7)
        ax.set_xticks(range(len(names)), names, rotation=30, ha="right")
        ax.set_ylabel("%s of e_x: reduction [%%]\n(> 0: lower with the predictor)" % metric.upper())
        ax.grid(axis="y", alpha=0.3)
    outside_legend(axs[0][1])
    return rep.figure(fig, "control_scatter", "Start, step and initial state drawn from the seed: each predictor's "
                      "reduction of the x error against no-model (best Δt_m on the selection seeds), with Welch's 95 % "
                      "interval (filled) and the interval of the per-seed differences (open). Read: the step's size "
                      "varies by seed, which widens Welch's interval; paired by seed the comparison is sharp.")


def part_scatter(rep, sec, summary, runs, names):
    gs = groups_of(summary, "scatter")
    pr = gs[0].get("predictors", {}) if gs else {}
    if not pr:
        return False
    sec.add(tag("h3", "Settings scatter"))
    for extra in (TermNotes(rep).note(FAMILY_TERMS["scatter"]), family_takeaway(summary, "scatter"),
                  scatter_sentence(summary)):
        if extra is not None:
            sec.add(extra)
    sec.add(scatter_figure(rep, pr))
    sec.add(details("the `scatter` settings as numbers (%d)" % len(names), settings_table(runs, names)))
    return True
