"""Section "Worst variable" (paper Fig. 3)."""

import re

import numpy as np

from ..common import STATES, UNITS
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
    sec.add(html_table(["state", "MAE of min-max normalised state"], rows,
                       row_classes=["hl" if i == k else None for i in range(len(rows))]))
    p = rep.paper["worst_variable"]
    sec.add(para("Worst state here: %s (MAE %s). Paper: %s (MAE %s, reported in %s although the "
                 "normalised MAE is dimensionless)." % (states[k], fmt(maes[k]), p["state"], fmt(p["mae"]), p["unit"])))


def part_trajectory(rep, sec):
    tbl = rep.results.table("worst-variable", "trajectory.csv").require("worst-variable", "t")
    series, labels = series_from(tbl, "t")
    state = labels.get("state") or labels.get("variable") or rep.facts.get("worst", ("",))[0]
    fig, axs = subplots(2 if len(series) == 2 else 1, 1, w=7.5, h=2.8)
    ax = axs[0][0]
    for i, (name, (t, y)) in enumerate(series.items()):
        base = re.search(r"base|rk4|ref", name, re.I)
        ax.plot(t, y, "-" if base else "--", lw=1.6 if base else 1.3, label=name, color=marker_cycle(i)["color"])
    ax.set_ylabel("%s [%s]" % (state, UNITS.get(state, "")) if state else "value")
    ax.grid(alpha=0.3)
    ax.legend(fontsize="small")
    if len(series) == 2:
        (n0, (t0, y0)), (n1, (t1, y1)) = series.items()
        axs[1][0].plot(t1, y1 - np.interp(t1, t0, y0), color="k", lw=1)
        axs[1][0].set_ylabel("%s − %s" % (n1, n0))
        axs[1][0].grid(alpha=0.3)
    axs[-1][0].set_xlabel("t [s]")
    sec.add(rep.figure(fig, "worst_variable_fig3", "Fig. 3: the state with the largest MAE (%s), "
                       "baseline (solid) against multirate (dashed)%s." % (
                           state or "?", ", and their difference" if len(series) == 2 else "")))
