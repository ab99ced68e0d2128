"""Section "Table 2": the paper's cases beside ours (paired only at the same H and m),
single-rate methods at the same accuracy, and the H search with its failures."""

import math

import numpy as np

from .. import equal, stats
from ..common import E_POS_LIMIT, label_of, natural_key, strategy_key, to_float
from ..loading import ResultProblem
from ..markup import Raw, details, fmt, html_table, para, pct, published, published_pct, tag
from ..plotting import STRATEGY_COLORS, method_style, marker_cycle, outside_legend, subplots



def err_cell(e, as_published=False):
    text = published_pct(e) if as_published else pct(e)
    return tag("span", text, "bad") if to_float(e) >= E_POS_LIMIT else text


def same(a, b):
    return abs(to_float(a) - to_float(b)) < 1e-9


def table2_rows(paper, ours):
    """One row per paper case and per our row, paired only where strategy, H and m agree
    (a case at another H is not the same experiment).  Returns (cells, pairs)."""
    rows, pairs = [], []
    for s in sorted(set(paper) | set(ours), key=natural_key):
        left = list(ours.get(s, []))
        entries = []
        for p in paper.get(s, []):
            o = next((o for o in left if same(o["H"], p["H"]) and same(o["m"], p["m"])), None)
            if o is not None:
                left.remove(o)
            entries.append((p, o))
        entries += [(None, o) for o in left]
        entries.sort(key=lambda e: (-to_float((e[1] or e[0])["H"]), to_float((e[1] or e[0])["m"])))
        for p, o in entries:
            cells = [p["case"] if p else "", o.get("_case", "") if o else "", s]
            cells += [published(p["H"]), p["m"], err_cell(p["e_pos"], True), published(p["time_us"])] if p else [""] * 4
            if o:
                cells += [fmt(o["H"]), o["m"], err_cell(o["e_pos_paper"]), err_cell(o.get("e_pos_exact", "")),
                          "%s ± %s" % (fmt(o["time_us_mean"]), fmt(o.get("time_us_std", ""), 2)),
                          fmt(o.get("time_us_median", "")), fmt(o.get("rhs_slow", "")), fmt(o.get("rhs_fast", ""))]
            else:
                cells += [""] * 8
            rows.append(cells)
            pairs.append((s, p, o))
    return rows, pairs


def table2_figure(rep, ours, paper, single):
    """Table 2 as error against time: the paper's cases (hollow) and ours (filled), one
    colour per strategy, and the single-rate methods at matched e_pos (black)."""
    fig, axs = subplots(1, 1, w=7.0, h=4.4)
    ax = axs[0][0]
    # Marker = m (circle 2, square 4), colour = strategy; labels per point would overlap.
    for s, rows in sorted(ours.items(), key=lambda kv: natural_key(kv[0])):
        for m, marker in (("2", "o"), ("4", "s")):
            sel = [r for r in rows if same(r["m"], m)]
            ax.plot([to_float(r["time_us_mean"]) for r in sel], [100 * to_float(r["e_pos_paper"]) for r in sel],
                    marker, color=STRATEGY_COLORS.get(s, "k"), ms=7, ls="none",
                    label="ours: %s, m = %s" % (s, m))
    for s, rows in sorted(paper.items(), key=lambda kv: natural_key(kv[0])):
        for m, marker in ((2, "o"), (4, "s")):
            sel = [r for r in rows if r["m"] == m]
            ax.plot([r["time_us"] for r in sel], [100 * r["e_pos"] for r in sel], marker, mfc="none", ls="none",
                    color=STRATEGY_COLORS.get(s, "k"), ms=8, label="paper: %s, m = %d (their machine)" % (s, m))
    methods = sorted(set(r["method"] for r in single or []))
    for method in methods:  # one key entry per method: the steps are in the table above
        sel = [r for r in single if r["method"] == method]
        ax.plot([to_float(r["time_us_median"]) for r in sel], [100 * to_float(r["e_pos_paper"]) for r in sel],
                ms=6, ls="none", **method_style(method),
                label="ours, single-rate %s at each case's e_pos (median time)" % method)
    ax.axhline(100 * E_POS_LIMIT, color="r", ls="--", lw=1, label="10 % budget")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("execution time per run [µs] (ours: mean of the runs)")
    ax.set_ylabel("e_pos, max position relative error [%]")
    ax.grid(alpha=0.3)
    outside_legend(ax)
    return rep.figure(fig, "table2", "Table 2 as error against time, log-log: lower left is better. Filled: "
                      "ours (each strategy's H to the left of its H/2); hollow: the paper's (another machine, so read its times as ratios only)%s."
                      % ("; single-rate euler and rk4 (their own colours) at the largest step matching a case's e_pos"
                         if single else ""))


def by_strategy(rows, key="strategy"):
    out = {}
    for r in rows:
        out.setdefault(strategy_key(r[key]), []).append(r)
    for rs in out.values():  # the paper's case order: (H,2), (H,4), (H/2,2), (H/2,4)
        rs.sort(key=lambda r: (-to_float(r["H"]), to_float(r["m"])))
    return out


def part_table2(rep, sec):
    tbl = rep.results.table("table2", "table2.csv").require(
        "table2", "strategy", "H", "m", "e_pos_paper", "time_us_mean")
    flat_rows = list(tbl.rows())
    for i, r in enumerate(flat_rows):  # our case = the row of table2.csv, as single_rate.csv numbers it
        r["_case"] = i + 1
    ours = by_strategy(flat_rows)
    paper = by_strategy(rep.paper["table2"]["rows"])
    rows, pairs = table2_rows(paper, ours)
    sec.add(html_table(["paper case", "our case", "strategy", "paper H [s]", "paper m", "paper e_pos", "paper time [µs]",
                        "our H [s]", "our m", "our e_pos (RK4 ref.)", "our e_pos (CVODE ref.)",
                        "our time [µs] mean ± std", "our time [µs] median", "RHS slow", "RHS fast"],
                       rows, cls="wide"))
    sec.add(para("e_pos is the maximum position relative error; red marks e_pos ≥ 10 %%, the paper's "
                 "budget. A paper case and our row share a line only at the same strategy, H and m. The paper's "
                 "times were measured on %s; ours on this machine." % rep.paper["machine"]["cpu"], "note"))
    single = single_rate(rep, sec)
    if single:
        bracket = rep.results.optional(rep.results.table, "table2", "single_rate_bracket.csv")
        verdicts = equal_accuracy_verdicts(flat_rows, single, list(bracket.rows()) if bracket is not None else None)
        rep.facts["table2_equal"] = verdicts
        sec.add(para(equal_accuracy_sentence(verdicts, "euler"), "finding"))
        if any(v["method"] == "rk4" for v in verdicts):
            sec.add(para(equal_accuracy_sentence(verdicts, "rk4"), "note"))
    sec.add(table2_figure(rep, ours, paper, single))
    facts = table2_facts(rep, ours, pairs)
    sec.add(para(doubling_sentence(facts), "finding"))
    sec.add(para(best_sentence(facts), "finding"))


def fastest_within(rows, err_key, time_key):
    ok = [r for r in rows if to_float(r[err_key]) < E_POS_LIMIT]
    return min(ok, key=lambda r: to_float(r[time_key])) if ok else None


def doubling_ratios(rows, err_key, time_key):
    """time(H, m = 4) / time(H, m = 2) at each H: what doubling m costs, like with like."""
    out = []
    for r in rows:
        if same(r["m"], 2):
            r4 = next((q for q in rows if same(q["H"], r["H"]) and same(q["m"], 4)
                       and strategy_key(q["strategy"]) == strategy_key(r["strategy"])), None)
            if r4 is not None:
                out.append(to_float(r4[time_key]) / to_float(r[time_key]))
    return out


def table2_facts(rep, ours, pairs):
    flat = [r for rs in ours.values() for r in rs]
    paper_rows = rep.paper["table2"]["rows"]
    ratios = [to_float(o["time_us_mean"]) / p["time_us"] for _, p, o in pairs if p and o]
    f = dict(chosen={s: to_float(rs[0]["H"]) for s, rs in ours.items() if rs},
             best=fastest_within(flat, "e_pos_paper", "time_us_mean"),
             paper_best=fastest_within(paper_rows, "e_pos", "time_us"),
             paper_chosen=next((r for r in paper_rows if r["case"] == rep.paper["table2"].get("chosen_case")), None),
             doubling=doubling_ratios(flat, "e_pos_paper", "time_us_mean"),
             paper_doubling=doubling_ratios(paper_rows, "e_pos", "time_us"),
             time_ratio=float(np.median(ratios)) if ratios else None, paired=len(ratios))
    best = f["best"]
    if best is not None:  # the best of another strategy, to say whether the ranking is a tie
        others = [r for r in flat if strategy_key(r["strategy"]) != strategy_key(best["strategy"])]
        f["runner"] = fastest_within(others, "e_pos_paper", "time_us_mean")
    if flat and all(math.isfinite(to_float(r.get("rhs_full_equivalents"))) for r in flat):
        f["best_rhs"] = fastest_within(flat, "e_pos_paper", "rhs_full_equivalents")
    rep.facts["table2"] = f
    return f


def doubling_sentence(f):
    if not f["doubling"] or not f["paper_doubling"]:
        return "Doubling m at the same H cannot be compared (no (H, 2) and (H, 4) pair)."
    return ("Doubling m from 2 to 4 at the same H multiplies the time by %s to %s here; the paper's Table 2 gives "
            "%s to %s (ratios within one table, so the machines cancel)." % (
                fmt(min(f["doubling"]), 3), fmt(max(f["doubling"]), 3),
                fmt(min(f["paper_doubling"]), 3), fmt(max(f["paper_doubling"]), 3)))


def best_sentence(f):
    b, r, pb, pc = f["best"], f.get("runner"), f["paper_best"], f.get("paper_chosen")
    text = ""
    if pc:
        text = ("The paper chose its seventh test, case %s: %s, H = %s, m = %s (%s, %s µs), as the best trade-off "
                "between error and time. " % (pc["case"], pc["strategy"], published(pc["H"]), pc["m"],
                                              published_pct(pc["e_pos"]), published(pc["time_us"])))
    if pb and (not pc or pb["case"] != pc["case"]):
        text += "The strict rule (fastest case with e_pos < 10 %%) would pick its case %s: %s, H = %s, m = %s " \
                "(%s, %s µs). " % (pb["case"], pb["strategy"], published(pb["H"]), pb["m"], published_pct(pb["e_pos"]),
                                   published(pb["time_us"]))
    if b is None:
        return text + "None of our rows is within 10 %."
    text += "Ours by the strict rule: our case %s, %s, H = %s, m = %s (%s, %s µs)" % (
        b.get("_case", "?"), strategy_key(b["strategy"]), fmt(b["H"]), b["m"], pct(b["e_pos_paper"]),
        fmt(b["time_us_mean"]))
    if r is not None:
        v = equal.verdict_of(*[equal.mean_cost(x["time_us_mean"], x.get("time_us_std"), x.get("runs"))
                               for x in (b, r)])
        text += ("; the fastest other strategy, %s at H = %s, m = %s (%s, %s µs), is %s" % (
            strategy_key(r["strategy"]), fmt(r["H"]), r["m"], pct(r["e_pos_paper"]), fmt(r["time_us_mean"]),
            "a tie (the 95 % interval of the factor of the mean times reaches below 1.1), so the strategy ranking is not resolved by these times"
            if v == "tie" else "slower beyond the tie rule"))
    br = f.get("best_rhs")
    if br is not None:
        text += ("; in RHS equivalents (rhs_full_equivalents; the paper gives no counts) the cheapest of our rows within "
                 "10 %% is our case %s, %s, H = %s, m = %s (%s RHS)" % (
                     br.get("_case", "?"), strategy_key(br["strategy"]), fmt(br["H"]), br["m"],
                     fmt(to_float(br["rhs_full_equivalents"]), 3)))
    else:
        text += "; in RHS equivalents not ranked (these results have no rhs_full_equivalents column)"
    return text + "."


def single_rate(rep, sec):
    """table2/single_rate.csv: euler and rk4 at the largest step matching each case's e_pos."""
    tbl = rep.results.optional(rep.results.table, "table2", "single_rate.csv")
    if tbl is None or not tbl.has("case", "method", "h", "e_pos_paper", "time_us_median"):
        sec.add(para("No table2/single_rate.csv (results from an older version of the study): the single-rate methods at the "
                     "same e_pos are not shown.", "note"))
        return []
    rows = tbl.rows()
    cells = [[r["case"], r.get("strategy", ""), fmt(r.get("H", "")), r.get("m", ""), pct(r.get("target_e_pos", "")),
              r["method"], fmt(r["h"]), pct(r["e_pos_paper"]), fmt(r["time_us_median"]), fmt(r.get("rhs_evals", "")),
              r.get("status", "")] for r in rows]
    sec.add(tag("h3", "Single-rate methods at the same accuracy"),
            details("the %d single-rate runs, one per case and method" % len(cells), html_table(
                ["our case", "strategy", "H [s]", "m", "case's e_pos", "method", "h [s]", "e_pos", "time [µs] median",
                 "RHS evals", "status"], cells, cls="wide")))
    sec.add(para(Raw("Each case's e_pos matched by euler and rk4 at the largest step of a grid with e_pos no "
                     "larger, timed side by side (%s)." % rep.raw_link("table2", "single_rate.csv")), "note"))
    return [r for r in rows if r.get("status", "ok") == "ok"]


def equal_accuracy_verdicts(cases, single, bracket):
    """Each case against each single-rate method at the case's own e_pos (SPEC 3): the
    method's median time interpolated log-log between its grid step at or below the target
    (single_rate.csv) and the next larger step above it (single_rate_bracket.csv).  Without
    that bracket (no looser stable step misses the case's e_pos: the study's grid goes on
    above H to the method's stability limit) the matched run, at least as accurate as the
    case, gives its own cost (SPEC 3: the cost of a run at least as accurate); results
    without single_rate_bracket.csv at all are "not reached" (a bound, not a cost)."""
    above = {}
    for r in bracket or []:
        if r.get("status", "ok") == "ok":
            above[(str(r["case"]), r["method"])] = r
    out = []
    for r in single:
        case = next((c for c in cases if str(c.get("_case")) == str(r["case"])), None)
        if case is None:
            continue
        target = to_float(case["e_pos_paper"])
        mr_time = to_float(case.get("time_us_median", case["time_us_mean"]))
        v = dict(case=r["case"], method=r["method"], strategy=strategy_key(case["strategy"]), H=case["H"],
                 m=case["m"], e_pos=target, mr_time=mr_time, cost=None, verdict=equal.NOT_REACHED,
                 has_bracket=bracket is not None)
        b = above.get((str(r["case"]), r["method"]))
        if bracket is not None:
            pts = [equal.point(to_float(x["e_pos_paper"]), to_float(x["time_us_median"]), parameter=to_float(x["h"]))
                   for x in ((r, b) if b is not None else (r,))]
            c = equal.cost_at(pts, target)
            if c is not None and mr_time > 0:
                cheap, dear = sorted([c.value, mr_time])
                f = dear / cheap
                v.update(cost=c.value, h=c.parameter, factor=f,
                         verdict=("single" if c.value < mr_time else "multirate")
                         if equal.verdict(f) == "winner" else "tie")
                v.update(rhs_verdict(case, r, c.parameter))
        out.append(v)
    return out


def rhs_verdict(case, r, h):
    """The same case in full-RHS equivalents: the case's own count against the single-rate
    method's at the interpolated step h, its matched run's count x h_matched / h (a fixed
    step makes span / h steps of a fixed number of RHS calls).  {} without the columns."""
    mr, count, hm = (to_float(case.get("rhs_full_equivalents")), to_float(r.get("rhs_full_equivalents")),
                     to_float(r.get("h")))
    if not all(math.isfinite(x) and x > 0 for x in (mr, count, hm, h)):
        return {}
    single = count * hm / h
    cheap, dear = sorted([single, mr])
    f = dear / cheap
    return dict(rhs_single=single, rhs_mr=mr, rhs_verdict=("single" if single < mr else "multirate")
                if equal.verdict(f) == "winner" else "tie")


def equal_accuracy_sentence(verdicts, method):
    """Counts of `method` against the multirate cases at each case's own e_pos, by SPEC 3's rule."""
    vs = [v for v in verdicts if v["method"] == method]
    if not vs:
        return "No %s rows in table2/single_rate.csv." % method
    if not any(v["has_bracket"] for v in vs):
        return ("At each case's own e_pos %s is not compared: these results have only its grid step at or below "
                "each case's error (a bound, not a cost at equal accuracy); rerun `build/quadmr study table2` for "
                "the bracketing step (single_rate_bracket.csv)." % method)
    n = {k: sum(1 for v in vs if v["verdict"] == k) for k in ("single", "tie", "multirate", equal.NOT_REACHED)}
    text = ("At each case's own e_pos, plain %s at equal accuracy (its median time interpolated log-log between its two "
            "grid steps that bracket the case's e_pos, or its matched run's own time where no looser stable step misses "
            "it: the grid goes on above H to the stability limit) is faster than the multirate case in %d of %d cases, ties in %d "
            "(within the 20 %% band; these times carry no interval) and is slower in %d" % (
                method, n["single"], len(vs), n["tie"], n["multirate"]))
    if n[equal.NOT_REACHED]:
        text += "; %d case%s not compared (no usable timed run of %s at or below the case's e_pos)" % (
            n[equal.NOT_REACHED], "" if n[equal.NOT_REACHED] == 1 else "s", method)
    rhs = [v for v in vs if v.get("rhs_verdict")]
    if rhs:
        k = {x: sum(1 for v in rhs if v["rhs_verdict"] == x) for x in ("single", "tie", "multirate")}
        text += ("; in RHS equivalents (rhs_full_equivalents; %s's count at the interpolated step is its matched run's "
                 "× h_matched / h, a fixed step; exact counts, a winner beyond 1.2) it needs fewer than the multirate "
                 "case in %d of %d, ties in %d and needs more in %d" % (method, k["single"], len(rhs), k["tie"],
                                                                     k["multirate"]))
    elif any(v["cost"] is not None for v in vs):
        text += "; in RHS equivalents not compared (these results have no rhs_full_equivalents column)"
    comp = [v for v in vs if v["cost"] is not None]
    if comp:
        e = max(comp, key=lambda v: v["mr_time"] / v["cost"])
        text += ("; e.g. our case %s (%s, H = %s, m = %s, e_pos %s, %s µs): %s at h ≈ %s s needs %s µs" % (
            e["case"], e["strategy"], fmt(e["H"]), e["m"], pct(e["e_pos"]), fmt(e["mr_time"], 3), method,
            fmt(e["h"], 3), fmt(e["cost"], 3)))
    return text + "."


def search_error_column(tbl):
    err = next((c for c in ("e_pos_paper", "e_pos", "e_pos_exact") if tbl.has(c)),
               next((c for c in tbl.columns if c.startswith("e_pos") or "err" in c), None))
    if err is None:
        raise ResultProblem("table2", "table2/search.csv has no error column (e_pos...)")
    return err


def part_table2_search(rep, sec):
    tbl = rep.results.table("table2", "search.csv").require("table2", "strategy", "H")
    err = search_error_column(tbl)
    chosen_col = next((c for c in tbl.columns if c.lower() in ("chosen", "selected")), None)
    by = [c for c in tbl.columns if c not in ("H", err, chosen_col) and tbl.varies(c)
          and (not tbl.is_numeric(c) or c == "m") and c.lower() not in ("status", "reason")]
    status = tbl.text("status") if tbl.has("status") else ["ok"] * len(tbl)
    failed = np.array([s.lower() != "ok" for s in status]) | ~np.isfinite(tbl.num(err))
    fig, ax = subplots(w=6.5, h=4.0)
    ax = ax[0][0]
    sets = sorted(set(tbl.text("set"))) if tbl.has("set") else []
    for i, (key, idx) in enumerate(sorted(tbl.groups(by), key=lambda g: natural_key(g[0]))):
        good = idx[~failed[idx]]
        H, e = tbl.num("H")[good], tbl.num(err)[good]
        o = np.argsort(H)
        # Colour = strategy, line = H set, so the paper's set and the wide set read as one curve each.
        style = marker_cycle(i)
        strat = next((strategy_key(k) for k in key if strategy_key(k) in STRATEGY_COLORS), None)
        if strat:
            style = dict(color=STRATEGY_COLORS[strat], marker="o")
        hset = tbl.text("set")[idx[0]] if sets else ""
        if hset and sets.index(hset) > 0:
            style.update(marker="s", mfc="none", ls="--")
        ax.plot(H[o], 100 * e[o], label=label_of(key) or err, **dict(dict(ls="-"), **style))
        bad = idx[failed[idx]]
        if len(bad):  # a failed run has no error: a cross on the top edge at its H
            ax.plot(tbl.num("H")[bad], np.full(len(bad), 1.0), "x", color=style["color"], ms=8, mew=2,
                    clip_on=False, transform=ax.get_xaxis_transform())
        if chosen_col:
            pick = np.array([tbl.text(chosen_col)[j].lower() in ("1", "true", "yes", "chosen") for j in good])
            ax.plot(H[pick], 100 * e[pick], "o", mfc="none", mec="k", ms=11)
    ax.axhline(100 * E_POS_LIMIT, color="r", ls="--", lw=1, label="10 % budget")
    ax.plot([], [], "kx", mew=2, label="failed (no error), on the top edge")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("macro step H [s]")
    ax.set_ylabel("e_pos, max position relative error [%%] (%s)" % err)
    ax.grid(alpha=0.3)
    outside_legend(ax)
    sec.add(rep.figure(fig, "table2_search", "Every H the Table 2 rule tried, per strategy and H set: read where "
                       "the error leaves the 10 %% budget or the run fails (crosses)%s."
                       % ("; black rings mark the chosen H" if chosen_col else "")))
    search_note(rep, sec, tbl, err, failed)


def search_note(rep, sec, tbl, err, failed):
    """Say whether the budget ever binds and where the failures start, from the numbers."""
    e = tbl.num(err)[~failed]
    text = "The largest error of a run that finished is %s" % pct(np.max(e)) if len(e) else "No run finished"
    if len(e):
        text += " (the 10 %% budget %s)" % ("binds" if np.max(e) >= E_POS_LIMIT else "never binds")
    Hf = tbl.num("H")[failed]
    if len(Hf):
        text += "; the smallest H that fails is %s s" % fmt(np.min(Hf), 3)
    sec.add(para(Raw("%s. The whole search: %s." % (text, rep.raw_link("table2", "search.csv"))), "note"))

