"""Section "Speed-up" (paper Fig. 4)."""

import math

import numpy as np

from ..common import finite, to_float
from ..loading import find_key
from .. import equal
from ..markup import Raw, fmt, html_table, para, pct, published, published_pct, tag
from ..plotting import subplots
from . import cost_model
from .bench import bench_rows


def bench_rows_or_none(rep):
    """bench.json's rows (min over repetitions) for the cost model, or None without it."""
    try:
        data = rep.results.json("bench", "bench.json")
    except Exception:  # the speed-up section stands without the bench
        return None
    entries = data.get("benchmarks", []) if isinstance(data, dict) else []
    return bench_rows(entries) if entries else None


def part_speedup(rep, sec):
    tbl = rep.results.table("speedup", "runs.csv").require("speedup", "method", "time_us")
    summary = rep.json_or_note(sec, "speedup", "summary.json")
    stats = [(method, finite(tbl.num("time_us")[idx])) for (method,), idx in tbl.groups(["method"])]
    means = [v.mean() for _, v in stats]
    stds = [v.std(ddof=1) if len(v) > 1 else 0.0 for _, v in stats]
    saving, how = summary.get("saving_percent"), "summary.json"
    base = [mu for (m, _), mu in zip(stats, means) if "rk4" in m.lower()]
    mr = [mu for (m, _), mu in zip(stats, means) if "rk4" not in m.lower()]
    if saving is None and base and mr:
        saving, how = 100 * (1 - mr[0] / base[0]), "recomputed from runs.csv means"
    p = rep.paper["speedup"]
    rep.facts["speedup_method"] = summary.get("multirate", "mr-euler-forward")

    fig, ax = subplots(w=4.8, h=4.0)
    ax = ax[0][0]
    x = np.arange(len(stats))
    ax.bar(x, means, yerr=stds, capsize=8, color=["#999999" if "rk4" in m.lower() else "#1f77b4" for m, _ in stats])
    for xi, (_, v) in zip(x, stats):
        ax.plot(xi + np.linspace(-0.15, 0.15, len(v)), v, ".", color="k", alpha=0.5, ms=3)
    # Each bar says the accuracy it runs at: the comparison is at equal step, not equal accuracy.
    errs = {True: summary.get("e_pos_rk4_exact", summary.get("e_pos_rk4")),
            False: summary.get("e_pos_paper", summary.get("e_pos"))}
    ax.set_xticks(x, ["%s\ne_pos %s" % (m, fmt(errs["rk4" in m.lower()], 2)) if errs["rk4" in m.lower()] is not None
                      else m for m, _ in stats])
    ax.set_ylabel("execution time [µs]")
    ax.grid(axis="y", alpha=0.3)
    if saving is not None:
        ax.set_title("saving at equal step %s %% (paper: %s %%)" % (fmt(saving, 3), fmt(p["saving_percent"])), fontsize="medium")
    sec.add(rep.figure(fig, "speedup_fig4", "Fig. 4: mean execution time with ±1 std error bars "
                       "(dots: individual runs), each bar labelled with its e_pos: the two runs are at equal step, "
                       "not at equal accuracy."))
    sec.add(html_table(["method", "runs", "mean [µs]", "std [µs]", "min [µs]", "median [µs]"],
                       [[m, len(v), fmt(mu), fmt(sd), fmt(v.min()), fmt(np.median(v))]
                        for (m, v), mu, sd in zip(stats, means, stds)]))

    e_pos = summary.get("e_pos_paper", find_key(summary, ("e_pos", "e_pos_paper", "e_pos_multirate")))
    rows = [["saving in execution time at equal step", "%s %%" % published(p["saving_percent"]),
             "%s %%" % fmt(saving, 3) if saving is not None else "–", how],
            ["e_pos of the multirate run", "< %s" % published_pct(p["e_pos_below"]),
             pct(e_pos, 3) if e_pos is not None else "–", "summary.json"]]
    sec.add(html_table(["quantity", "paper", "ours", "source"], rows))
    equal_accuracy(rep, sec, summary, saving, e_pos)
    rep.facts["cost_model"] = cost_model.part_cost_model(rep, sec, summary, bench_rows_or_none(rep))
    if summary:
        sec.add(para(Raw("All of it: %s." % rep.raw_link("speedup", "summary.json")), "note"))
    rep.facts["speedup"] = (saving, e_pos)


def magnitude_gap(a, b):
    """How many orders of magnitude two errors are apart (None if either is not positive)."""
    a, b = to_float(a), to_float(b)
    return abs(math.log10(a / b)) if a > 0 and b > 0 and math.isfinite(a / b) else None


def pick(d, *keys):
    """The first of `keys` present in d (the study names its fields with or without a suffix)."""
    return next((d[k] for k in keys if d.get(k) is not None), None)


def saving_words(s, whom="RK4's"):
    """A saving in percent as words: a negative saving is a cost factor, not '-3000 %'."""
    return ("saves %s %% of %s time" % (fmt(s, 3), whom)) if s > 0 else ("takes %s× %s time" % (fmt(1 - s / 100.0), whom))


def equal_accuracy_rows(rep, eq):
    """The multirate run and RK4 / Euler read at its error on their work-precision curves."""
    metric = eq.get("metric", "e_pos")
    mr_time = to_float(pick(eq, "mr_time_us", "mr_time_us_median"))
    rows = [["%s, the multirate run" % rep.facts.get("speedup_method", "mr-euler-forward"), metric,
             fmt(eq.get("mr_error"), 3), fmt(mr_time)]]
    for name in ("rk4", "euler"):
        h = pick(eq, name + "_h", name + "_h_interpolated")
        tm = to_float(pick(eq, name + "_time_us", name + "_time_us_interpolated"))
        if h is not None:
            rows.append(["%s at h = %s s (interpolated on its curve)" % (name, fmt(h, 3)), metric,
                         fmt(eq.get("mr_error"), 3), fmt(tm)])
    return rows, metric, mr_time


def equal_accuracy_sentence(eq, s_eq, metric, mr_time):
    if not math.isfinite(to_float(s_eq)) or eq.get("verdict") == equal.NOT_REACHED:
        text = ("At equal accuracy (%s = %s) there is no comparison: no run of RK4's sweep is that accurate "
                "(not reached)." % (metric, fmt(eq.get("mr_error"), 3)))
    else:
        text = ("At equal accuracy (%s = %s) the multirate run %s (read on RK4's work-precision curve)" % (
            metric, fmt(eq.get("mr_error"), 3), saving_words(s_eq)) + (
            ", extrapolated beyond RK4's sweep" if eq.get("extrapolated") else ""))
        if math.isfinite(to_float(eq.get("factor"))):
            lo, hi = to_float(eq.get("factor_ci95_low")), to_float(eq.get("factor_ci95_high"))
            text += "; factor %s%s" % (equal.factor_text(to_float(eq["factor"]), lo if math.isfinite(lo) else None,
                                                         hi if math.isfinite(hi) else None),
                                       ", a tie" if eq.get("verdict") == "tie" else "")
        text += "."
    e_t = to_float(pick(eq, "euler_time_us", "euler_time_us_interpolated"))
    if math.isfinite(e_t) and math.isfinite(mr_time) and mr_time > 0:
        text += " Plain Euler reaches the same %s in %s µs, %s× the multirate run's time." % (
            metric, fmt(e_t, 3), fmt(e_t / mr_time))
    return text


def equal_accuracy(rep, sec, summary, saving, e_pos):
    """SPEC 3: beside the paper's equal-step saving, the saving at the multirate run's own
    accuracy, read on RK4's work-precision curve, in e_pos and in the global error."""
    rk4_err = summary.get("e_pos_rk4_exact", summary.get("e_pos_rk4"))
    gap = magnitude_gap(e_pos, rk4_err)
    cfg = summary.get("configuration") if isinstance(summary.get("configuration"), dict) else {}
    if gap is not None:
        rep.facts["speedup_gap"] = (
            "Fig. 4 compares runs at equal step, not at equal accuracy: the multirate run's e_pos is %s, RK4's "
            "at h = %s s is %s, %s orders of magnitude more accurate. Its saving says how much cheaper a less "
            "accurate run is, not which method to use." % (fmt(e_pos, 2), fmt(cfg.get("h", "?")), fmt(rk4_err, 2),
                                                           fmt(round(gap))))
    rows, texts = [], []
    for key, s_key in (("equal_accuracy", "saving_percent_equal_accuracy"),
                       ("equal_accuracy_global", "saving_percent_equal_accuracy_global")):
        eq, s_eq = summary.get(key), to_float(summary.get(s_key))
        if not isinstance(eq, dict) or math.isnan(s_eq):
            continue
        r, metric, mr_time = equal_accuracy_rows(rep, eq)
        rows += r
        texts.append(equal_accuracy_sentence(eq, s_eq, metric, mr_time))
        rep.facts.setdefault("speedup_equal", (s_eq, metric, to_float(eq.get("mr_error"))))
    if not rows:
        sec.add(para("speedup/summary.json has no saving_percent_equal_accuracy (results from an older version of the study): "
                     "the saving at equal accuracy is not shown; rerun `build/quadmr study speedup`.", "note"))
        return
    sec.add(tag("h3", "The same comparison at equal accuracy"),
            html_table(["run", "metric", "error", "time [µs]"], rows))
    rep.facts["speedup_equal_texts"] = texts
    sec.add(para(Raw('What these numbers say is stated once, in <a href="#findings">What we found</a> '
                     "(the paper's claims, checked)."), "note"))
