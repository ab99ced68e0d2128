"""Section "Where multirate pays" (SPEC 4.8, study `crossover`): on quadrotor-rotors, the
speed-up of the best multirate method over the best single-rate one at equal accuracy
against the scale separation |lambda_fast| / |lambda_slow| of each tau_m, one curve per
accuracy band, with the per-tau_m work-precision panels and a headline generated from
the numbers."""

import math

import numpy as np

from ..common import natural_key, to_float
from ..markup import Raw, fmt, html_table, para
from ..plotting import marker_cycle, outside_legend, subplots

STUDY = "crossover"
# The headline's comparison: SPEC 3's global state error and wall time.
HEADLINE_METRIC, HEADLINE_MEASURE = "error", "time_us"


def band_rows(tbl, metric, measure):
    """bands.csv rows of one metric and cost measure as dicts with numbers parsed."""
    out = []
    for r in tbl.rows():
        if r["metric"] != metric or r["cost_measure"] != measure:
            continue
        d = dict(r)
        for k in ("tau_m", "separation", "error_target", "factor", "tie_band"):
            d[k] = to_float(r.get(k))
        out.append(d)
    return out


def headline(rows):
    """One sentence from the bands of one metric and measure: from which separation on
    and at which accuracies multirate wins and by how much, or that it does not."""
    if not rows:
        return "The crossover study has no bands to judge."
    taus = sorted({r["tau_m"] for r in rows}, reverse=True)  # least separated first
    sep = {r["tau_m"]: r["separation"] for r in rows}
    wins = []
    for target in sorted({r["error_target"] for r in rows}, reverse=True):
        by_tau = {r["tau_m"]: r for r in rows if r["error_target"] == target}
        won = [t for t in taus if t in by_tau and by_tau[t]["verdict"] == "multirate"
               and math.isfinite(by_tau[t]["factor"])]
        if won:
            first = won[0]
            best = max(by_tau[t]["factor"] for t in won)
            # "From a separation on" only when it keeps winning at every larger separation.
            holds = won == [t for t in taus if t <= first and t in by_tau]
            wins.append((target, first, by_tau[first]["factor"], best, holds, won))
    if not wins:
        compared = [r for r in rows if math.isfinite(r["factor"])]
        if not compared:
            return ("No accuracy band is reached by both a multirate and a single-rate method, so "
                    "there is no comparison at equal accuracy.")
        best = max(compared, key=lambda r: r["factor"])
        # Where it should pay most: the most separated tau_m, its closest band.
        most = max(compared, key=lambda r: (r["separation"], r["factor"]))
        return ("Multirate does not pay here: at no tau_m (separations %s to %s) does a multirate method "
                "beat the best single-rate one by more than a tie at equal accuracy; its best factor is "
                "%s× (error %s, tau_m = %s s), and at the largest separation, %s (tau_m = %s s), the best "
                "single-rate method (%s) is still %s× cheaper at error %s."
                % (fmt(min(sep.values()), 3), fmt(max(sep.values()), 3), fmt(best["factor"], 3),
                   fmt(best["error_target"], 1), fmt(best["tau_m"], 3), fmt(most["separation"], 3),
                   fmt(most["tau_m"], 3), most.get("best_single", "?"), fmt(1 / most["factor"], 3),
                   fmt(most["error_target"], 1)))
    parts = []
    for t, first, f, b, holds, won in wins:
        if holds:
            parts.append("at error %s from separation %s (tau_m = %s s) on, by %s× there and up to %s×"
                         % (fmt(t, 1), fmt(sep[first], 3), fmt(first, 3), fmt(f, 3), fmt(b, 3)))
        else:
            parts.append("at error %s only at separation %s (tau_m = %s s), by up to %s×, not at every "
                         "larger separation" % (fmt(t, 1), ", ".join(fmt(sep[w], 3) for w in won),
                                                ", ".join(fmt(w, 3) for w in won), fmt(b, 3)))
    lead = ("Multirate pays: it beats" if any(w[4] for w in wins) else
            "Multirate wins only in isolated cases, not from a separation on: it beats")
    return lead + " the best single-rate method by more than a tie " + "; ".join(parts) + \
        ". Elsewhere it ties or loses."


def speedup_figure(rep, rows, metric, measure):
    """Factor (best single-rate cost / best multirate cost) against separation, a curve per band."""
    fig, ax = subplots(w=6.0, h=4.0)
    ax = ax[0][0]
    targets = sorted({r["error_target"] for r in rows}, reverse=True)
    drawn = 0
    for i, target in enumerate(targets):
        pts = sorted((r["separation"], r["factor"]) for r in rows
                     if r["error_target"] == target and math.isfinite(r["factor"]) and r["separation"] > 0)
        if not pts:
            continue
        x, y = zip(*pts)
        ax.plot(x, y, label="error %s" % fmt(target, 1), **marker_cycle(i))
        drawn += 1
    ax.axhline(1.0, color="k", lw=0.8)
    ax.axhspan(1 / 1.2, 1.2, color="#bbbbbb", alpha=0.3, label="tie band (20 %)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("scale separation |λ_fast| / |λ_slow|")
    ax.set_ylabel("best single-rate cost / best multirate cost")
    ax.grid(alpha=0.3, which="both")
    outside_legend(ax)
    return rep.figure(fig, "crossover_speedup_%s_%s" % (metric, measure),
                      "Speed-up of the best multirate method over the best single-rate one at equal accuracy "
                      "(%s, cost in %s), one curve per accuracy band: above the grey band multirate wins, "
                      "below it single-rate wins. Bands that only one kind reaches are not drawn." % (metric, measure)), drawn


def panels_figure(rep, points, metric, measure):
    """Work-precision per tau_m: every method's curve (failed points left out)."""
    taus = sorted({to_float(v) for v in points.text("tau_m")}, reverse=True)
    ncols = min(3, len(taus))
    nrows = int(math.ceil(len(taus) / float(ncols)))
    fig, axs = subplots(nrows, ncols, w=4.4, h=3.4)
    tau, err, cost = points.num("tau_m"), points.num(metric), points.num(measure)
    ok = np.array([s == "ok" for s in points.text("status")]) & np.isfinite(err) & (err > 0) & np.isfinite(cost)
    multirate = points.num("multirate") if points.has("multirate") else np.zeros(len(points))
    labels = ["%s %s" % (m, p) if p != "none" else m
              for m, p in zip(points.text("method"), points.text("partition"))]
    keys = sorted(set(labels), key=natural_key)
    for k, t in enumerate(taus):
        ax = axs[k // ncols][k % ncols]
        for i, key in enumerate(keys):
            idx = [j for j in range(len(points)) if labels[j] == key and tau[j] == t and ok[j]]
            if not idx:
                continue
            idx.sort(key=lambda j: cost[j])
            style = marker_cycle(i)
            ax.plot(cost[idx], err[idx], ls="-" if multirate[idx[0]] else "--", ms=4,
                    label=key if k == 0 else None, **style)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_title("tau_m = %s s" % fmt(t, 3), fontsize="medium")
        ax.set_xlabel(measure)
        ax.set_ylabel(metric)
        ax.grid(alpha=0.3, which="both")
    for k in range(len(taus), nrows * ncols):
        axs[k // ncols][k % ncols].axis("off")
    # Below the panels (saved with bbox_inches="tight", so it is kept in the image).
    fig.legend(loc="upper center", bbox_to_anchor=(0.5, 0.0), ncol=3, fontsize="small", frameon=False)
    return rep.figure(fig, "crossover_panels_%s_%s" % (metric, measure),
                      "Work-precision per tau_m (%s against %s; solid: multirate, dashed: single-rate), "
                      "errors against CVODE at 1e-12 on the same tau_m." % (metric, measure))


def part_crossover(rep, sec):
    bands = rep.results.table(STUDY, "bands.csv").require(
        STUDY, "tau_m", "separation", "metric", "cost_measure", "error_target", "verdict", "factor")
    rows = band_rows(bands, HEADLINE_METRIC, HEADLINE_MEASURE)
    sentence = headline(rows)
    rep.facts["crossover"] = sentence
    sec.add(para(sentence, "finding"))
    fig, _ = speedup_figure(rep, rows, HEADLINE_METRIC, HEADLINE_MEASURE)
    sec.add(fig)
    for metric, measure in (("e_pos", "time_us"), ("error", "rhs_evals")):
        sec.add(para("In %s and %s: %s" % (metric, measure, headline(band_rows(bands, metric, measure)))))
    points = rep.results.optional(rep.results.table, STUDY, "points.csv")
    if points is not None and points.has("tau_m", "method", "partition", "status", "error", "time_us"):
        sec.add(panels_figure(rep, points, HEADLINE_METRIC, HEADLINE_MEASURE))
    table = [[fmt(r["tau_m"], 3), fmt(r["separation"], 3), fmt(r["error_target"], 1), r["verdict"],
              "%s %s" % (r.get("best_single", ""), fmt(to_float(r.get("best_single_cost")), 3)),
              "%s %s %s" % (r.get("best_multirate", ""), r.get("best_multirate_partition", ""),
                            fmt(to_float(r.get("best_multirate_cost")), 3)),
              fmt(r["factor"], 3)] for r in rows if r["verdict"] not in ("unreached", "not reached")]
    sec.add(html_table(["tau_m [s]", "separation", "error band", "verdict", "best single-rate (µs)",
                        "best multirate (µs)", "factor"], table))
    sec.add(para(Raw("Raw data: %s, %s, %s." % (rep.raw_link(STUDY, "bands.csv"), rep.raw_link(STUDY, "points.csv"),
                                                rep.raw_link(STUDY, "summary.json"))), "note"))
