"""Section "Control application" (paper Figs. 5 and 6, and the extra sweeps)."""

import math
import re
from collections import OrderedDict

import numpy as np

from ..common import finite, natural_key, to_float
from ..loading import ResultProblem, series_from
from ..markup import confidence, Raw, details, fmt, html_table, para, tag
from .. import stats
from ..plotting import boxplot, marker_cycle, outside_legend, subplots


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


def settings_table(runs, settings):
    """Per setting: runs, not-ok runs, mean ± std of every metric, and the change of
    rmse_x and iae_x against the setting's own no-model reference."""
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
            cells.append("%+.2f %%" % (100 * (runs.values(s, c).mean() / runs.values(ref, c).mean() - 1))
                         if ref else "")
        rows.append(cells)
    return html_table(["setting", "runs", "not ok"] + ["%s mean ± std" % c for c in metrics]
                      + ["compared with", "Δ rmse_x", "Δ iae_x"], rows, cls="wide")


# The swept quantities with a unit (SPEC 5): pose latency in seconds, pose rate in Hz.
FAMILY_UNITS = {"latency": "s", "rate": "Hz", "dt_m": "s"}


def rest_label(rest):
    """'no-model' -> 'w/o model', 'dt_m=0.15' -> 'Δt_m = 0.15'; other names unchanged."""
    return "w/o model" if rest == "no-model" else rest.replace("dt_m=", "Δt_m = ")


# The two measures of SPEC 5 every control figure shows: column, axis label.
CONTROL_METRICS = (("rmse_x", "RMSE of e_x [m]"), ("iae_x", "IAE of e_x [m s]"))


def error_plot(rep, series, settings, name, caption, best=None):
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
    return rep.figure(fig, name, caption)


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
    sec.add(tag("h3", "The paper's Δt_m sweep"), settings_table(runs, settings))
    sec.add(boxes(rep, runs, settings, "control_fig6", "Fig. 6: RMSE and IAE of the x error per setting "
                  "(box: quartiles, green triangle: mean, dots: runs); orange: no-model and the best setting.",
                  highlight=("no-model", best)))
    err = rep.results.table("control", "error_x.csv").require("control", "t")
    series, _ = series_from(err, "t", prefer=("e_x",))
    rep.facts["control_series"] = series
    shown = [s for s in settings if s in series] or list(series)
    sec.add(error_plot(rep, series, shown, "control_fig5", "Fig. 5: x error of one seed per setting; "
                       "the paper found Δt_m = %s s best." % fmt(rep.paper["control"]["best_dt_m"]), best))


def part_control_ttest(rep, sec):
    summary = rep.json_or_note(sec, "control", "summary.json")  # without it, runs.csv still gives the test
    try:
        runs = ControlRuns(rep)
    except ResultProblem:
        runs = None
    comp = summary.get("comparison", {})
    best = summary.get("best_setting") or rep.facts.get("control_best")
    rows = []
    for key, col, label in (("rmse", "rmse_x", "RMSE"), ("iae", "iae_x", "IAE")):
        c, p = comp.get(key, {}), rep.paper["control"][key]
        again = None
        if runs and "no-model" in runs.index and best in runs.index:
            again = stats.welch_one_sided(runs.values("no-model", col), runs.values(best, col))
        p_val = to_float(c.get("p"))
        rows.append([label, fmt(c.get("without_mean")), fmt(c.get("with_mean")),
                     "%s %%" % fmt(c.get("improvement_percent"), 4) if "improvement_percent" in c else "–",
                     fmt(c.get("t")), fmt(c.get("dof")), fmt(c.get("p")),
                     confidence(p_val),
                     " / ".join(fmt(v) for v in again) if again else "–",
                     "%s %%" % fmt(p["improvement_percent"]), "%s %%" % fmt(p["confidence_percent"])])
        rep.facts["control_" + key] = (to_float(c.get("improvement_percent")), p_val)
    sec.add(tag("h3", "Welch's one-sided t-test: %s against no-model" % (best or "?")),
            html_table(["measure", "without model (mean)", "with model (mean)", "improvement", "t", "dof", "p",
                        "confidence 1 − p", "recomputed t / dof / p from runs.csv",
                        "paper improvement", "paper confidence"], rows, cls="wide"))
    sec.add(para("Paper: best Δt_m = %s s, %d runs per setting. H1: the error with the model is lower. The "
                 "recomputed column repeats the test from runs.csv with this script's own Student's t "
                 "(t < 0 when the model lowers the error)." % (fmt(rep.paper["control"]["best_dt_m"]),
                                                               rep.paper["control"]["runs_per_setting"]), "note"))
    if summary:
        sec.add(para(Raw("All of it: %s." % rep.raw_link("control", "summary.json")), "note"))


def spread_pick(values, count=4):
    """At most `count` of `values`, first and last included, evenly spread."""
    if len(values) <= count:
        return list(values)
    return [values[round(i * (len(values) - 1) / (count - 1))] for i in range(count)]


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
                          "; this family has no run without the model, so nothing is highlighted"))


def family_errors(rep, series, fam, by_value, name):
    """x error of one seed, one panel per value of the family (at most four, spread)."""
    values = spread_pick([v for v in by_value if any(s in series for s, _ in by_value[v])])
    if not values:
        return None
    fig, axs = subplots(1, len(values), w=4.2, h=3.2, sharey=True)
    rests = sorted({rst for v in values for s, rst in by_value[v]}, key=lambda r: (r != "no-model", natural_key(r)))
    color = {rst: ("k" if rst == "no-model" else marker_cycle(i)["color"]) for i, rst in enumerate(rests)}
    for ax, val in zip(axs[0], values):
        for s, rst in by_value[val]:
            if s in series:
                t, e = series[s]
                ax.plot(t, e, "-", lw=1.6 if rst == "no-model" else 1.0, color=color[rst], label=rest_label(rst))
        ax.axhline(0, color="k", lw=0.6)
        ax.set_title("%s = %s" % (fam, val) if val else fam, fontsize="medium")
        ax.set_xlabel("t [s]")
        ax.grid(alpha=0.3)
    axs[0][0].set_ylabel("e_x = x_r − x [m]")
    outside_legend(axs[0][-1])
    shown = "" if len(values) == len(by_value) else " (%d of its %d values)" % (len(values), len(by_value))
    return rep.figure(fig, name, "x error of one seed for the `%s` settings%s." % (fam, shown))


def part_control_extras(rep, sec):
    runs = ControlRuns(rep)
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
        members.sort(key=lambda m: (natural_key(m[1]), natural_key(m[2])))
        names = [s for s, _, _ in members]
        by_value = OrderedDict()
        for s, val, rest in members:
            by_value.setdefault(val, []).append((s, rest))
        sec.add(tag("h3", "Settings %s" % fam))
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
        fig = family_errors(rep, series, fam, by_value, "control_error_" + fam)
        if fig is not None:
            sec.add(fig)
        sec.add(details("the `%s` settings as numbers (%d; every column: control/runs.csv)" % (fam, len(names)),
                        settings_table(runs, names)))
