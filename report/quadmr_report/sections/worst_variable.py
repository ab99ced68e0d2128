"""Section "Worst variable" (paper Fig. 3)."""

import math
import re

import numpy as np

from ..common import STATES, UNITS, finite, natural_key, strategy_key, to_float
from ..loading import series_from
from ..markup import fmt, html_table, para
from ..plotting import marker_cycle, subplots


def part_mae(rep, sec):
    tbl = rep.results.table("worst-variable", "mae.csv")
    names = [c for c in tbl.columns if not tbl.is_numeric(c)]
    if names:  # long: one row per state
        state_col = "state" if "state" in names else names[0]
        value = "mae" if tbl.has("mae") else next(c for c in tbl.columns if tbl.is_numeric(c))
        states, maes = tbl.text(state_col), list(tbl.num(value))
    else:  # wide: one column per state
        states = [c for c in tbl.columns if c in STATES] or tbl.columns
        maes = [tbl.num(c)[0] for c in states]
    k = int(np.nanargmax(maes))
    rep.facts["worst"] = (states[k], maes[k])
    rows = [[s, fmt(v)] for s, v in zip(states, maes)]
    sec.add(html_table(["state", "MAE of min-max normalised state [-]"], rows,
                       row_classes=["hl" if i == k else None for i in range(len(rows))]))
    p = rep.paper["worst_variable"]
    sec.add(para("Worst state here: %s (MAE %s). Paper: %s (MAE %s, reported in %s although the "
                 "normalised MAE is dimensionless)." % (states[k], fmt(maes[k]), p["state"], fmt(p["mae"]), p["unit"])))


def configuration_label(rep):
    """The configuration worst-variable/meta.json says it ran, with its Table 2 case when
    table2.csv has that row (numbered as the paper numbers its cases)."""
    meta = rep.results.meta("worst-variable")
    cfg = (meta.get("settings") or {}).get("configuration") if isinstance(meta.get("settings"), dict) else None
    if not isinstance(cfg, dict):
        return "the configuration in worst-variable/meta.json"
    s = strategy_key(str(cfg.get("integrator", "")))
    text = "%s, H = %s s, m = %s, partition %s" % (s, fmt(cfg.get("H")), cfg.get("m"), cfg.get("partition", "?"))
    tbl = rep.results.optional(rep.results.table, "table2", "table2.csv")
    if tbl is not None and tbl.has("strategy", "H", "m"):
        rows = sorted(tbl.rows(), key=lambda r: (natural_key(strategy_key(r["strategy"])), -to_float(r["H"]),
                                                  to_float(r["m"])))
        for i, r in enumerate(rows):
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
    return ("The %s %s overshoots: its largest |%s| is %s %s at t = %s s, %.1f× the %s's %s %s." % (
        other[0], state, state, fmt(abs(oy[ko]), 3), unit, fmt(ot[ko], 3), ratio, base[0], fmt(abs(by[kb]), 3), unit))


def part_trajectory(rep, sec):
    tbl = rep.results.table("worst-variable", "trajectory.csv").require("worst-variable", "t")
    series, labels = series_from(tbl, "t")
    state = labels.get("state") or labels.get("variable") or rep.facts.get("worst", ("",))[0]
    fig, axs = subplots(2 if len(series) == 2 else 1, 1, w=7.5, h=2.8)
    ax = axs[0][0]
    for i, (name, (t, y)) in enumerate(series.items()):
        base = re.search(r"base|rk4|ref", name, re.I)
        ax.plot(t, y, "-" if base else "--", lw=1.6 if base else 1.3, marker=".", label=name,
                color=marker_cycle(i)["color"])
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
                       "samples is not drawn." % (state or "?", configuration_label(rep),
                                                   ", and their difference" if len(series) == 2 else "", fmt(dt, 3))))
    text = overshoot_sentence(series, state)
    if text:
        sec.add(para(text, "finding"))
