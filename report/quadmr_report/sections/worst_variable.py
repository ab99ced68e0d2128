"""Section "Worst variable" (paper Fig. 3)."""

import math
import re

import numpy as np

from ..common import STATES, UNITS, finite, strategy_key, to_float
from ..loading import series_from
from ..markup import fmt, html_table, para
from ..plotting import is_method, marker_cycle, method_style, subplots


def read_mae(tbl):
    """(states, maes) of a mae.csv, long (one row per state) or wide (one column per state)."""
    names = [c for c in tbl.columns if not tbl.is_numeric(c)]
    if names:  # long: one row per state
        state_col = "state" if "state" in names else names[0]
        value = "mae" if tbl.has("mae") else next(c for c in tbl.columns if tbl.is_numeric(c))
        states, maes = tbl.text(state_col), list(tbl.num(value))
    else:  # wide: one column per state
        states = [c for c in tbl.columns if c in STATES] or tbl.columns
        maes = [tbl.num(c)[0] for c in states]
    return states, maes


def paper_h(rep):
    """The H of the paper's Fig. 3 run in our results (meta "paper_H") when it differs from the rule's."""
    meta = rep.results.meta("worst-variable")
    st = meta.get("settings") if isinstance(meta.get("settings"), dict) else {}
    ph = st.get("paper_H") if isinstance(st.get("paper_H"), dict) else None
    return to_float(ph.get("H")) if ph else None


def part_mae(rep, sec):
    tbl = rep.results.table("worst-variable", "mae.csv")
    states, maes = read_mae(tbl)
    k = int(np.nanargmax(maes))
    rep.facts["worst"] = (states[k], maes[k])
    at_paper = rep.results.optional(rep.results.table, "worst-variable", "mae_paper_H.csv")
    H = paper_h(rep)
    heads = ["state", "MAE of min-max normalised state [-], %s" % configuration_label(rep)]
    rows = [[s, fmt(v)] for s, v in zip(states, maes)]
    kp = None
    if at_paper is not None and H:
        ps, pm = read_mae(at_paper)
        by = dict(zip(ps, pm))
        kp = int(np.nanargmax(pm))
        rep.facts["worst_paper_H"] = (ps[kp], pm[kp], H)
        heads.append("at the paper's H = %s s" % fmt(H))
        for r in rows:
            r.append(fmt(by.get(r[0], "")))
    sec.add(html_table(heads, rows, row_classes=["hl" if i == k else None for i in range(len(rows))]))
    p = rep.paper["worst_variable"]
    text = "Worst state here: %s (MAE %s)" % (states[k], fmt(maes[k]))
    if kp is not None:
        text += "; at the paper's H = %s s (its seventh test): %s (MAE %s)" % (fmt(H), ps[kp], fmt(pm[kp]))
    sec.add(para(text + ". Paper: %s (MAE %s, reported in %s although the normalised MAE is dimensionless), at %s." % (
        p["state"], fmt(p["mae"]), p["unit"], p.get("configuration", "its best configuration"))))


def configuration_label(rep, H=None):
    """The configuration worst-variable/meta.json says it ran (or the same at step H), with its
    case number in our Table 2 (the row of table2.csv, as single_rate.csv numbers it)."""
    meta = rep.results.meta("worst-variable")
    cfg = (meta.get("settings") or {}).get("configuration") if isinstance(meta.get("settings"), dict) else None
    if not isinstance(cfg, dict):
        return "the configuration in worst-variable/meta.json"
    if H is not None:
        cfg = dict(cfg, H=H)
    s = strategy_key(str(cfg.get("integrator", "")))
    text = "%s, H = %s s, m = %s, partition %s" % (s, fmt(cfg.get("H")), cfg.get("m"), cfg.get("partition", "?"))
    tbl = rep.results.optional(rep.results.table, "table2", "table2.csv")
    if tbl is not None and tbl.has("strategy", "H", "m"):
        for i, r in enumerate(tbl.rows()):
            if strategy_key(r["strategy"]) == s and abs(to_float(r["H"]) - to_float(cfg.get("H"))) < 1e-9 \
                    and abs(to_float(r["m"]) - to_float(cfg.get("m"))) < 1e-9:
                return "our Table 2 case %d (%s)" % (i + 1, text)
    return text


def overshoot_sentence(series, state):
    """Where the multirate curve's peak exceeds the baseline's, and by how much."""
    base = next(((n, c) for n, c in series.items() if re.search(r"base|rk4|ref", n, re.I)), None)
    other = next(((n, c) for n, c in series.items() if base is None or n != base[0]), None)
    if base is None or other is None:
        return ""
    bt, by = base[1]
    ot, oy = other[1]
    kb, ko = int(np.nanargmax(np.abs(by))), int(np.nanargmax(np.abs(oy)))
    ratio = abs(oy[ko]) / abs(by[kb]) if by[kb] else math.inf
    unit = UNITS.get(state, "")
    if ratio <= 1.05:
        return "The %s curve's largest |%s| (%s %s) does not exceed the %s's." % (other[0], state, fmt(abs(oy[ko]), 3), unit, base[0])
    return ("The %s %s overshoots: its largest |%s| is %s %s at t = %s s, %s× the %s's %s %s." % (
        other[0], state, state, fmt(abs(oy[ko]), 3), unit, fmt(ot[ko], 3), fmt(ratio), base[0], fmt(abs(by[kb]), 3), unit))


def part_trajectory(rep, sec):
    # Fig. 3 is compared with the paper's at the paper's H when the study ran it there.
    at_paper = rep.results.optional(rep.results.table, "worst-variable", "trajectory_paper_H.csv")
    H = paper_h(rep)
    tbl = (at_paper if at_paper is not None and H else rep.results.table("worst-variable", "trajectory.csv")).require(
        "worst-variable", "t")
    series, labels = series_from(tbl, "t")
    state = labels.get("state") or labels.get("variable") or rep.facts.get("worst", ("",))[0]
    fig, axs = subplots(2 if len(series) == 2 else 1, 1, w=7.5, h=2.8)
    ax = axs[0][0]
    for i, (name, (t, y)) in enumerate(series.items()):
        base = re.search(r"base|rk4|ref", name, re.I)
        style = method_style(name) if is_method(name) else dict(color=marker_cycle(i)["color"], marker=".")
        ax.plot(t, y, "-" if base else "--", lw=1.6 if base else 1.3, ms=3, label=name, **style)
    ax.set_ylabel("%s [%s]" % (state, UNITS.get(state, "-")) if state else "value")
    ax.grid(alpha=0.3)
    ax.legend(fontsize="small")
    if len(series) == 2:
        (n0, (t0, y0)), (n1, (t1, y1)) = series.items()
        axs[1][0].plot(t1, y1 - np.interp(t1, t0, y0), color="k", lw=1)
        axs[1][0].set_ylabel("%s − %s [%s]" % (n1, n0, UNITS.get(state, "-")))
        axs[1][0].grid(alpha=0.3)
    axs[-1][0].set_xlabel("t [s]")
    tt = finite(tbl.num("t"))
    dt = float(np.median(np.diff(np.unique(tt)))) if len(np.unique(tt)) > 1 else math.nan
    sec.add(rep.figure(fig, "worst_variable_fig3", "Fig. 3: the state with the largest MAE (%s) for %s, baseline "
                       "(solid) against multirate (dashed)%s; both sampled every %s s (dots), so a peak between "
                       "samples is not drawn." % (state or "?", configuration_label(rep, H if at_paper is not None else None),
                                                   ", and their difference" if len(series) == 2 else "", fmt(dt, 3))))
    text = overshoot_sentence(series, state)
    if text:
        sec.add(para(text, "finding"))
