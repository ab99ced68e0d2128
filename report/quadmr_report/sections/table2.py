"""Section "Table 2": the paper's cases beside ours, and the H search."""

import math

import numpy as np

from ..common import E_POS_LIMIT, finite, label_of, natural_key, strategy_key, to_float
from ..loading import ResultProblem
from ..markup import details, fmt, html_table, para, pct, table_html, tag
from ..plotting import log_if_wide, marker_cycle, outside_legend, subplots


def err_cell(e):
    return tag("span", pct(e), "bad") if to_float(e) >= E_POS_LIMIT else pct(e)


def table2_rows(paper, ours):
    """The paper's case beside ours, in case order; returns (cells, [(strategy, paper row, our row)])."""
    rows, pairs = [], []
    for s in sorted(set(paper) | set(ours), key=natural_key):
        pr, orr = paper.get(s, []), ours.get(s, [])
        for i in range(max(len(pr), len(orr))):
            p = pr[i] if i < len(pr) else None
            o = orr[i] if i < len(orr) else None
            cells = [p["case"] if p else "", s]
            cells += [fmt(p["H"]), p["m"], err_cell(p["e_pos"]), fmt(p["time_us"])] if p else [""] * 4
            if o:
                cells += [fmt(o["H"]), o["m"], err_cell(o["e_pos_paper"]),
                          err_cell(o.get("e_pos_exact", "")),
                          "%s ± %s" % (fmt(o["time_us_mean"]), fmt(o.get("time_us_std", ""), 2)),
                          fmt(o.get("time_us_median", "")),
                          fmt(o.get("rhs_slow", "")), fmt(o.get("rhs_fast", ""))]
            else:
                cells += [""] * 8
            rows.append(cells)
            pairs.append((s, p, o))
    return rows, pairs


def table2_figure(rep, pairs):
    """Errors and times case by case, the paper's bars beside ours."""
    fig, axs = subplots(1, 2, w=6.2)
    a1, a2 = axs[0]
    x = np.arange(len(pairs))
    labels = ["%s\n%d" % (s[:4], i + 1) for i, (s, _, _) in enumerate(pairs)]
    for ax, pkey, okey, ylabel in ((a1, "e_pos", "e_pos_paper", "max position relative error [%]"),
                                   (a2, "time_us", "time_us_mean", "mean execution time [µs]")):
        scale = 100.0 if pkey == "e_pos" else 1.0
        pv = [scale * p[pkey] if p else math.nan for _, p, _ in pairs]
        ov = [scale * to_float(o[okey]) if o else math.nan for _, _, o in pairs]
        ax.bar(x - 0.2, pv, 0.4, label="paper", color="#999999")
        ax.bar(x + 0.2, ov, 0.4, label="ours", color="#1f77b4")
        ax.set_xticks(x, labels, fontsize="small")
        ax.set_ylabel(ylabel)
        ax.grid(axis="y", alpha=0.3)
        log_if_wide(ax, "y", pv + ov)
    a1.axhline(100 * E_POS_LIMIT, color="r", ls="--", lw=1, label="10 % budget")
    a1.legend(fontsize="small")
    a2.set_yscale("log")
    return rep.figure(fig, "table2", "Table 2 case by case: error (left) and mean execution time "
                       "(right, log axis), the paper's (grey) beside ours (blue). Case numbers as in the paper.")


def part_table2(rep, sec):
    tbl = rep.results.table("table2", "table2.csv").require(
        "table2", "strategy", "H", "m", "e_pos_paper", "time_us_mean")
    ours = {}
    for r in tbl.rows():
        ours.setdefault(strategy_key(r["strategy"]), []).append(r)
    for rs in ours.values():  # the paper's case order: (H,2), (H,4), (H/2,2), (H/2,4)
        rs.sort(key=lambda r: (-to_float(r["H"]), to_float(r["m"])))
    paper = {}
    for r in rep.paper["table2"]["rows"]:
        paper.setdefault(r["strategy"], []).append(r)

    rows, pairs = table2_rows(paper, ours)
    sec.add(html_table(["case", "strategy", "paper H [s]", "paper m", "paper e_pos", "paper time [µs]",
                        "our H [s]", "our m", "our e_pos (RK4 ref.)", "our e_pos (CVODE ref.)",
                        "our time [µs] mean ± std", "our time [µs] median", "RHS slow", "RHS fast"],
                       rows, cls="wide"))
    sec.add(para("e_pos is the maximum position relative error (SPEC 3); red marks e_pos ≥ 10 %%, "
                 "the paper's budget. The paper's times were measured on %s; ours on this machine. "
                 "The paper's rule uses the mean of the runs; the median beside it shows where one "
                 "disturbed run moved the mean." % rep.paper["machine"]["cpu"], "note"))

    sec.add(table2_figure(rep, pairs))

    chosen = {s: to_float(rs[0]["H"]) for s, rs in ours.items() if rs}
    within = [(to_float(r["time_us_mean"]), s, r) for s, rs in ours.items() for r in rs
              if to_float(r["e_pos_paper"]) < E_POS_LIMIT]
    ratios = [to_float(o["time_us_mean"]) / p["time_us"] for _, p, o in pairs if p and o]
    rep.facts["table2"] = dict(chosen=chosen, best=min(within, key=lambda w: w[0]) if within else None,
                               time_ratio=float(np.median(finite(ratios))) if len(finite(ratios)) else None)


def part_table2_search(rep, sec):
    tbl = rep.results.table("table2", "search.csv").require("table2", "strategy", "H")
    err = next((c for c in ("e_pos_paper", "e_pos", "e_pos_exact") if tbl.has(c)),
               next((c for c in tbl.columns if c.startswith("e_pos") or "err" in c), None))
    if err is None:
        raise ResultProblem("table2", "table2/search.csv has no error column (e_pos...)")
    chosen_col = next((c for c in tbl.columns if c.lower() in ("chosen", "selected")), None)
    by = [c for c in tbl.columns if c not in ("H", err, chosen_col) and tbl.varies(c)
          and (not tbl.is_numeric(c) or c == "m") and c.lower() not in ("status", "reason")]
    fig, ax = subplots(w=6.5, h=4.0)
    ax = ax[0][0]
    for i, (key, idx) in enumerate(sorted(tbl.groups(by), key=lambda g: natural_key(g[0]))):
        H, e = tbl.num("H")[idx], tbl.num(err)[idx]
        o = np.argsort(H)
        ax.plot(H[o], 100 * e[o], "-", label=label_of(key) or err, **marker_cycle(i))
        if chosen_col:
            pick = np.array([tbl.text(chosen_col)[j].lower() in ("1", "true", "yes", "chosen") for j in idx])
            ax.plot(H[pick], 100 * e[pick], "o", mfc="none", mec="k", ms=11)
    ax.axhline(100 * E_POS_LIMIT, color="r", ls="--", lw=1, label="10 % budget")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("macro step H [s]")
    ax.set_ylabel("max position relative error [%%] (%s)" % err)
    ax.grid(alpha=0.3)
    outside_legend(ax)
    sec.add(rep.figure(fig, "table2_search", "Every H the Table 2 rule tried; black rings mark the chosen H."
                       if chosen_col else "Every H the Table 2 rule tried."))
    sec.add(details("search.csv (%d rows)" % len(tbl), table_html(tbl)))
