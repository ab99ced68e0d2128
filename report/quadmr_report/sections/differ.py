"""Section "Where we differ from the paper": one published number per row beside ours."""

import math

from .. import equal
from ..common import RUN, STRATEGIES, strategy_key, to_float
from ..markup import fmt, html_table, pct, published, published_pct
from ..sections.control import dt_m_of
from ..sections.speedup import saving_words


class Rows(list):
    """The table's rows; a quantity a study did not produce reads "not available"."""

    def __call__(self, quantity, theirs, ours, comment, study):
        if ours is None:
            ours, comment = "–", "not available: run `%s`." % RUN[study]
        self.append([quantity, theirs, ours, comment])


def differ_table2(f, paper, row):
    t2 = f.get("table2")
    chosen_paper = {r["strategy"]: r["H"] for r in paper["table2"]["rows"] if r["case"] in (1, 5, 9)}
    for s in STRATEGIES:
        ours = t2["chosen"].get(s) if t2 else None
        same = ours is not None and abs(ours - chosen_paper[s]) < 1e-12
        row("Table 2: chosen H, %s" % s, "%s s" % published(chosen_paper[s]), None if ours is None else "%s s" % fmt(ours),
            "the same H." if same else "a different H: the paper's cascade controller gains are not published, "
            "we substitute a reference cascade controller, so the trajectory and the error budget differ.", "table2")
    pb, best = (t2["paper_best"], t2["best"]) if t2 else (None, None)
    row("Table 2: best configuration (fastest case with e_pos < 10 %, each table by its own rule)",
        "case %s: %s, H = %s, m = %s: %s, %s µs" % (pb["case"], pb["strategy"], published(pb["H"]), pb["m"],
                                                   published_pct(pb["e_pos"]), published(pb["time_us"])) if pb else "–",
        None if not t2 else ("%s, H = %s, m = %s: %s, %s µs" % (strategy_key(best["strategy"]), fmt(best["H"]), best["m"],
                                                                 pct(best["e_pos_paper"]), fmt(best["time_us_mean"]))
                             if best else "no row within 10 %"), best_comment(t2, pb), "table2")
    d = t2["doubling"] if t2 else None
    row("Table 2: time ratio for doubling m (m = 4 against m = 2 at the same H)",
        "%s–%s" % (fmt(min(t2["paper_doubling"]), 3), fmt(max(t2["paper_doubling"]), 3)) if t2 and t2["paper_doubling"] else "–",
        "%s–%s" % (fmt(min(d), 3), fmt(max(d), 3)) if d else None,
        "like with like: a ratio within one table, so the machines cancel.", "table2")
    ratio = t2["time_ratio"] if t2 else None
    row("Table 2 execution time, ours as a multiple of the paper's (median over the cases at the same H and m)",
        "their times, on %s" % paper["machine"]["cpu"],
        None if ratio is None else "%s× theirs (%d cases)" % (fmt(ratio), t2["paired"]),
        "times depend on the machine, the compiler and the controller inside the RHS; compare ratios within one table.",
        "table2")


def best_comment(t2, pb):
    """'the same strategy', or a ranking that differs only when it is outside the tie rule."""
    if not t2 or not t2["best"] or not pb:
        return ""
    best, runner = t2["best"], t2.get("runner")
    if strategy_key(best["strategy"]) == pb["strategy"]:
        return "the same strategy as the paper."
    if runner is not None and strategy_key(runner["strategy"]) == pb["strategy"]:
        if equal.verdict_of(*[equal.mean_cost(x["time_us_mean"], x.get("time_us_std"), x.get("runs"))
                              for x in (best, runner)]) == "tie":
            return ("a tie: our fastest %s row and the paper's strategy (%s) are within the tie rule (the "
                    "interval of the factor reaches below 1.1), "
                    "so the ranking is not resolved." % (strategy_key(best["strategy"]), pb["strategy"]))
    return "the strategy ranking differs beyond the tie rule; see the Table 2 section."


def differ_figures(f, paper, row):
    sp = f.get("speedup")
    saving = sp[0] if sp else None
    row("Fig. 4: saving of multirate against RK4 at equal step (accuracies differ)", "%s %%" % published(paper["speedup"]["saving_percent"]),
        None if saving is None else "%s %%" % fmt(saving, 3),
        "close to the paper." if saving is not None and abs(saving - paper["speedup"]["saving_percent"]) < 5 else
        "different: the saving is bounded by the RHS evaluations saved (4 fast + 8 slow/m components against "
        "4 full RK4 stages), so it reflects our RHS cost split and the paper's unknown implementation.", "speedup")
    eq = f.get("speedup_equal")
    if eq:
        row("Fig. 4 at equal accuracy (%s = %s)" % (eq[1], fmt(eq[2], 2)), "not reported",
            "the multirate run %s" % saving_words(eq[0]), "the answer to 'which is cheaper'; the paper's figure "
            "compares runs orders of magnitude apart in accuracy.", "speedup")
    if sp and sp[1] is not None:
        bound = paper["speedup"]["e_pos_below"]
        row("Fig. 4: e_pos of the multirate run", "< %s" % published_pct(bound), pct(sp[1]),
            "within the paper's bound." if to_float(sp[1]) < bound else "above the paper's bound.", "speedup")
    w = f.get("worst_paper_H") or f.get("worst")
    pw = paper["worst_variable"]
    row("Fig. 3: worst state (MAE)%s" % (" at H = %s s" % fmt(w[2]) if w and len(w) > 2 else ""),
        "%s (%s)" % (pw["state"], published(pw["mae"])), None if not w else "%s (%s)" % (w[0], fmt(w[1])),
        "the same state." if w and w[0] == pw["state"] else "another state: our controller shapes the "
        "trajectory differently, and a normalised MAE depends on each state's range.", "worst-variable")
    g = f.get("eigen_gap")
    row("Fig. 2: time-scale gap on the real axis", "≈ %s units" % published(paper["eigen"]["gap_real_axis"]),
        None if not g else "%s units (median; %s to %s along the trajectory)" % (fmt(g[1], 3), fmt(g[0], 3), fmt(g[2], 3)),
        "similar." if g and abs(g[1] - paper["eigen"]["gap_real_axis"]) < 2 else
        "a different gap: the spectrum is that of our reference controller's closed loop, not the paper's "
        "unpublished one.", "eigen")
    sug = f.get("suggested")
    row("Partition: fast states", "{%s} (heuristic)" % ", ".join(paper["partition"]["fast"]),
        None if sug is None else "{%s} (suggested by the eigen-analysis)" % ", ".join(sug),
        "the analysis agrees with the paper's heuristic." if sug is not None and set(sug) == set(paper["partition"]["fast"])
        else "the participation factors point elsewhere; see the eigen section.", "eigen")
    for key, what in (("claim_hmax", "hmax"), ("claim_region", "linear2 region")):
        c = f.get(key)
        row("Stability: forward largest (%s)" % what, "claimed", None if not c else
            "strict wins %d, ties %d, losses %d" % (len(c[0]["win"]), len(c[0]["tie"]), len(c[0]["loss"])),
            "the sentence in What we found." if c else "", "stability")


def differ_control(f, paper, row):
    pc = paper["control"]
    best = f.get("control_best")
    plateau = f.get("control_plateau")
    inside = plateau and plateau[0] - 1e-9 <= pc["best_dt_m"] <= plateau[1] + 1e-9
    row("Control: best Δt_m", "%s s" % published(pc["best_dt_m"]), None if not best else best + (
        " (ties with the best: %s–%s s)" % (fmt(plateau[0]), fmt(plateau[1])) if plateau and plateau[0] != plateau[1] else ""),
        "the same." if best and abs(dt_m_of(best) - pc["best_dt_m"]) < 1e-9 else
        "inside our plateau: a tie with our best." if inside else
        "different: our vehicle, sensor latency and noise are in-process stand-ins for Gazebo and ORB-SLAM2.", "control")
    paper_setting = f.get("control_paper_setting", {})
    for key in ("rmse", "iae"):
        c = f.get("control_" + key)
        if c is None or math.isnan(c[0]):
            row("Control: %s reduction" % key.upper(), "%s %%" % published(pc[key]["improvement_percent"]), None, "", "control")
        else:
            # The paper quotes 1 - p as a "confidence"; we give the p-value itself.
            p_value = ("p = %s" % fmt(c[1], 3)) if c[1] >= 1e-16 else "p < 1e-16"
            row("Control: %s reduction at our best Δt_m (positive = lower with the predictor)" % key.upper(),
                "%s %% (confidence %s %%)" % (published(pc[key]["improvement_percent"]),
                                              published(pc[key]["confidence_percent"])),
                "%s %% (%s)" % (fmt(c[0]), p_value if not math.isnan(c[1]) else "no p-value"),
                "larger than the paper's." if c[0] > pc[key]["improvement_percent"] else "smaller than the paper's.",
                "control")
        if key in paper_setting:  # like with like: the paper's own Δt_m
            ours, p_text = paper_setting[key]
            row("Control: %s reduction at the paper's Δt_m = %s s" % (key.upper(), published(pc["best_dt_m"])),
                "%s %%" % published(pc[key]["improvement_percent"]), "%s %% (%s)" % (fmt(ours), p_text),
                "the same setting as the paper's best, tested on the test seeds.", "control")


def part_differ(rep, sec):
    rows = Rows()
    for part in (differ_table2, differ_figures, differ_control):
        part(rep.facts, rep.paper, rows)
    sec.add(html_table(["quantity", "paper", "ours", "comment (generated from the numbers)"], rows, cls="wide"))
