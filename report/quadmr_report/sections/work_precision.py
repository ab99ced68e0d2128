"""Section "Work-precision": error against cost for every integrator."""

import math
from collections import OrderedDict

import matplotlib.pyplot as plt
import numpy as np

from .. import stats
from . import accuracy
from ..common import finite, label_of, natural_key, to_float
from ..loading import Table
from ..markup import Raw, esc, para, table_html, tag
from ..plotting import STRATEGY_COLORS, VARIANT_MARKERS, method_style


def wp_base(method):
    """'mr-euler-interp/m=2' -> 'mr-euler-interp'; 'arkode-mri/MIS_KW3' -> 'arkode-mri'."""
    return method.split("/")[0]


def wp_overview_key(method):
    """The overview panel's curve a point belongs to: multirate methods pooled over
    partition and m (mr-euler per strategy, arkode-mri per coupling); others as named."""
    base = wp_base(method)
    return base if base.startswith("mr-euler") else method


M_MARKERS = {m: VARIANT_MARKERS["m=%d" % m] for m in (1, 2, 4, 8, 16, 32)}  # as method_style


def wp_draw_curve(ax, cost, err, param, idx, ok, label, **style):
    """One method's points in parameter order; its failed points as red crosses on the
    top edge (they have no error to plot)."""
    good = idx[ok[idx] & np.isfinite(cost[idx])]
    if len(good):
        order = np.argsort(param[good] if np.isfinite(param[good]).all() else cost[good], kind="stable")
        ax.plot(cost[good][order], err[good][order], label=label, **style)
    bad = idx[~ok[idx] & np.isfinite(cost[idx]) & (cost[idx] > 0)]
    if len(bad):
        ax.plot(cost[bad], np.full(len(bad), 1.0), "rx", ms=6, mew=1.5,
                clip_on=False, transform=ax.get_xaxis_transform())


class WpData:
    """The columns of one scenario's points the work-precision panels draw from."""

    def __init__(self, sub, ok, cost_col, metric="error"):
        self.sub, self.ok = sub, ok
        self.err, self.cost = sub.num(metric), sub.num(cost_col)
        self.param = sub.num("parameter") if sub.has("parameter") else np.full(len(sub), np.nan)
        self.methods = sub.text("method")
        self.parts = sub.text("partition") if sub.has("partition") else [""] * len(sub)
        # SPEC 6.3's points.csv has no m column (the study adds one); the name holds it too.
        self.ms = sub.text("m") if sub.has("m") else [m.split("/m=")[1] if "/m=" in m else "1"
                                                      for m in self.methods]
        every = np.arange(len(sub))
        self.mr = [i for i in every if wp_base(self.methods[i]).startswith("mr-euler")]
        self.mri = [i for i in every if wp_base(self.methods[i]) == "arkode-mri"]
        self.okc = np.nonzero(ok & np.isfinite(self.cost))[0]
        self.front = self.okc[stats.pareto(self.cost[self.okc], self.err[self.okc])] if len(self.okc) else self.okc

    def panels(self):
        """[(title, kind, indices)]: the overview, one per mr-euler partition, arkode-mri."""
        mr_parts = sorted(set(self.parts[i] for i in self.mr), key=lambda v: (v == "none", v))
        out = [("overview: every method at its best", "overview", np.arange(len(self.sub)))]
        out += [("mr-euler on partition %s" % pt, "mr",
                 np.array([i for i in self.mr if self.parts[i] == pt], dtype=int)) for pt in mr_parts]
        if self.mri:
            out.append(("arkode-mri (SUNDIALS MRIStep)", "mri", np.array(self.mri, dtype=int)))
        return out


def wp_overview(ax, d, idx):
    """Single-rate methods as curves; each multirate family as its lower envelope."""
    keys = sorted(set(wp_overview_key(d.methods[i]) for i in idx), key=natural_key)
    for key in keys:
        members = np.array([i for i in idx if wp_overview_key(d.methods[i]) == key], dtype=int)
        # A method run on several partitions is one family here: its envelope, not a zigzag
        # through the partitions' runs.
        if key.startswith("mr-euler") or key.startswith("arkode-mri/") or len({d.parts[i] for i in members}) > 1:
            pooled = members[d.ok[members] & np.isfinite(d.cost[members])]
            if not len(pooled):
                continue
            f = pooled[stats.pareto(d.cost[pooled], d.err[pooled])]
            ax.step(d.cost[f], d.err[f], "-", where="post", lw=1.6, color=method_style(key)["color"],
                    label="%s (envelope)" % key)
        else:
            wp_draw_curve(ax, d.cost, d.err, d.param, members, d.ok, key, lw=1.2, ms=3, **method_style(key))
    return ax.get_legend_handles_labels()


def wp_mr_panel(ax, d, idx):
    """The method name "mr-euler-<strategy>/m=<m>" holds m: one curve per name."""
    for key, members in sorted(d.sub.subset(idx).groups(["method"]), key=lambda g: natural_key(g[0])):
        rows = idx[members]
        wp_draw_curve(ax, d.cost, d.err, d.param, rows, d.ok, None, lw=1.0, ms=3.5,
                      **method_style("%s %s" % (key[0], d.parts[rows[0]])))


def wp_mri_panel(ax, d, idx):
    """arkode-mri: each (coupling, partition) line in its style of every figure; line = coupling."""
    pnames = sorted(set(d.parts[i] for i in idx))
    couplings = sorted(set(d.methods[i] for i in idx))
    for i_c, coupling in enumerate(couplings):
        for i_p, pt in enumerate(pnames):
            rows = np.array([i for i in idx if d.methods[i] == coupling and d.parts[i] == pt], dtype=int)
            wp_draw_curve(ax, d.cost, d.err, d.param, rows, d.ok,
                          "%s on %s" % (coupling.split("/", 1)[-1], pt), lw=1.0, ms=3.5,
                          ls=["-", "--", ":"][i_c % 3], **method_style("%s %s" % (coupling, pt)))
    # Below the panel (always the last one, on the last row), so the key covers no point.
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.22), ncol=2, frameon=False)


def wp_keys(key_ax, d, overview_handles):
    """The spare cell holds the keys, so no legend hides a curve."""
    from matplotlib.lines import Line2D
    mr_ms = sorted(set(int(to_float(d.ms[i])) for i in d.mr if math.isfinite(to_float(d.ms[i]))))
    # Colour: the strategy, a shade per partition (the panel's title); as in every figure.
    proxies = [Line2D([], [], color=c, lw=1.5, label="%s (shaded by partition)" % st) for st, c in STRATEGY_COLORS.items()]
    proxies += [Line2D([], [], color="0.4", ls="", marker=M_MARKERS.get(m, "*"), label="m = %d" % m)
                for m in mr_ms]
    proxies += [Line2D([], [], color="0.82", ls="", marker=".", label="every point of the scenario"),
                Line2D([], [], color="r", ls="", marker="x", label="failed (blow-up or singular "
                       "attitude), on the top edge")]
    # One key, the overview's entries then the mr-euler panels' (a heading entry between):
    # two legends overlapped once the overview's list grew.
    handles, labels = overview_handles
    heading = Line2D([], [], ls="", label="mr-euler panels:")
    key_ax.legend(handles=list(handles) + [heading] + proxies, labels=list(labels) + [h.get_label() for h in [heading] + proxies],
                  title="overview panel", loc="upper center", fontsize=8, title_fontsize=8.5, frameon=False, ncol=2)


def slope_guides(ax, cost, err):
    """Dotted lines of order 1 and 4 (error ~ cost^-p) through the points' geometric
    centre, so a curve's slope reads as the method's order."""
    c, e = finite(cost), finite(err)
    c, e = c[c > 0], e[e > 0]
    if len(c) < 2 or len(e) < 2:
        return
    # One decade of cost from the points' geometric centre: short enough not to stretch the axes.
    c0, e0 = math.exp(np.mean(np.log(c))), math.exp(np.mean(np.log(e)))
    xs = np.array([c0, 10 * c0])
    for p in (1, 4):
        ys = e0 * (xs / c0) ** (-p)
        ax.plot(xs, ys, ":", color="0.35", lw=1.0, zorder=0.5)
        ax.annotate("order %d" % p, (xs[-1], ys[-1]), fontsize=7, color="0.35",
                    xytext=(-30, 4), textcoords="offset points", annotation_clip=True)


def wp_figure(sub, ok, cost_col, xlabel, metric="error"):
    """A grid of panels sharing both axes: an overview (single-rate methods as curves,
    each multirate family as the lower envelope of all its partitions and m), one panel
    per partition for the hand-written multirate Euler (colour = strategy, marker = m),
    one for arkode-mri (colour = partition, line = coupling).  Every panel shows all
    points in grey and the Pareto front of all points, so a panel reads against the rest."""
    d = WpData(sub, ok, cost_col, metric)
    panels = d.panels()
    ncols = min(4, len(panels) + 1)
    nrows = -(-(len(panels) + 1) // ncols)
    fig, axs = plt.subplots(nrows, ncols, figsize=(3.9 * ncols, 3.3 * nrows), squeeze=False,
                            sharex=True, sharey=True, layout="constrained")
    flat = [a for row in axs for a in row]
    overview_handles = []
    for ax, (title, kind, idx) in zip(flat, panels):
        ax.plot(d.cost[d.okc], d.err[d.okc], ".", color="0.82", ms=3, zorder=0)
        if len(d.front):
            ax.step(d.cost[d.front], d.err[d.front], "k--", where="post", lw=1.2, zorder=1,
                    label="Pareto front of all points" if kind == "overview" else None)
        if kind == "overview":
            overview_handles = wp_overview(ax, d, idx)
            slope_guides(ax, d.cost[d.okc], d.err[d.okc])
        elif kind == "mr":
            wp_mr_panel(ax, d, idx)
            if title.endswith(" none"):
                title += " (no fast states)"
        else:
            wp_mri_panel(ax, d, idx)
        ax.set_title(title, fontsize="medium")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.grid(alpha=0.3)
    for ax in flat[len(panels):]:
        ax.axis("off")
    if len(flat) > len(panels):
        wp_keys(flat[len(panels)], d, overview_handles)
    for row in axs:
        row[0].set_ylabel("global state error\n(scaled max norm) [-]" if metric == "error" else
                          "e_pos, max position\nrelative error [-]")
    for ax in axs[-1]:
        ax.set_xlabel(xlabel)
        ax.xaxis.set_tick_params(labelbottom=True)
    return fig


COSTS = (("time_us", "wall time per run [µs]", "wall time", "µs"),
         ("rhs_evals", "RHS component evaluations", "RHS evaluations", "RHS evaluations"))


def wp_metrics(tbl):
    """The error metrics points.csv holds: e_pos (Table 2's and Fig. 4's) first, then the global error."""
    return [m for m in ("e_pos", "error") if tbl.has(m)]


def wp_verdict_list(rep, sec, sub, scen, metric):
    """The per-decade verdicts in one metric, by wall time (and folded, by RHS evaluations)."""
    points = accuracy.wp_points(sub, metric, "time_us")
    rep.facts.setdefault("wp_points", {})[(scen or "all", metric)] = points
    verdicts = accuracy.decade_verdicts(points)
    rep.facts.setdefault("wp_verdicts", OrderedDict()).setdefault(scen or "all", OrderedDict())[metric] = verdicts
    if not verdicts:
        sec.add(para("No ok point reaches %s ≤ 1e%d." % (accuracy.METRIC_SHORT[metric], accuracy.FIRST_DECADE),
                     "note"))
        return
    # Each decade in wall time, then the same decade in RHS equivalents (component evaluations).
    by_rhs = {v["k"]: v for v in accuracy.decade_verdicts(accuracy.wp_points(sub, metric, "rhs_evals"))}
    items = []
    for v in verdicts:
        s = "Wall time, " + accuracy.verdict_sentence(v, metric, "µs")
        r = by_rhs.get(v["k"])
        s += (" In RHS equivalents: " + accuracy.verdict_sentence(r, metric, "RHS evaluations").split(": ", 1)[1]
              if r else " In RHS equivalents: no method's sweep reaches it.")
        items.append(s)
    sec.add(tag("h4", "Cheapest method per accuracy, in %s, by wall time and in RHS equivalents" %
                accuracy.METRIC_SHORT[metric]), Raw("<ul>%s</ul>" % "".join("<li>%s</li>" % esc(s) for s in items)))


def wp_failed(rep, sec, tbl, sub, ok, title=""):
    """The failed points: counted by method here, listed with their status and reason on the
    appendix page (the page budget: with every sweep extended to its limit a quick run has
    about 40 per scenario, some 16 KB of table each)."""
    failed = sub.subset(np.nonzero(~ok)[0])
    if len(failed):
        cols = [c for c in ("scenario", "method", "partition", "m", "parameter", "error", "status", "reason")
                if failed.has(c)]
        head = "Failed points%s (%d of %d), listed, not dropped" % (title, len(failed), len(sub))
        by_method = OrderedDict()
        for m in failed.text("method") if failed.has("method") else []:
            by_method[m] = by_method.get(m, 0) + 1
        chunk = esc(tag("h3", head)) + esc(table_html(Table(cols, OrderedDict((c, failed.text(c)) for c in cols),
                                                            tbl.name), row_classes=["failed"] * len(failed)))
        rep.appendix_subsections.setdefault(sec.sid, []).append((head, chunk))
        sec.add(tag("h4", head), para(Raw("By method: %s. Each with its status and reason on the "
                                          "<a href=\"appendix.html#%s\">appendix page</a>." % (
                                              esc(", ".join("%s %d" % kv for kv in by_method.items())), sec.sid)),
                                      "note"))
    else:
        sec.add(para("No failed points (all %d have status ok)." % len(sub), "note"))


def first_step_floors(sub):
    """Steps H at which every multirate Euler run on a partition (all strategies, all m) has
    exactly plain Euler's global error at h = H: an error made before any fast substep
    counts, in the first slow Euler step.  [(partition, H, error, runs, e_pos min, max)]."""
    if not (sub.has("partition") and sub.has("parameter")):
        return []
    methods, parts = sub.text("method"), sub.text("partition")
    par, err = sub.num("parameter"), sub.num("error")
    e_pos = sub.num("e_pos") if sub.has("e_pos") else np.full(len(err), np.nan)
    status = [x.lower() == "ok" for x in sub.text("status")]
    out = []
    for i in range(len(err)):
        if methods[i] != "euler" or not status[i] or not np.isfinite(err[i]):
            continue
        for part in sorted(set(parts)):
            if part == "none":
                continue
            idx = [j for j in range(len(err)) if methods[j].startswith("mr-euler") and parts[j] == part
                   and abs(par[j] - par[i]) <= 1e-12 * par[i]]
            ok = [j for j in idx if status[j] and np.isfinite(err[j])]
            if len(ok) >= 2 and len(ok) == len(idx) and all(abs(err[j] - err[i]) <= 1e-9 * err[i] for j in ok):
                ep = e_pos[ok]
                out.append((part, float(par[i]), float(err[i]), len(ok), float(np.nanmin(ep)) if np.isfinite(ep).any()
                            else math.nan, float(np.nanmax(ep)) if np.isfinite(ep).any() else math.nan))
    return out


def part_work_precision(rep, sec):
    tbl = rep.results.table("work-precision", "points.csv").require(
        "work-precision", "method", "error", "time_us", "rhs_evals", "status")
    metrics = wp_metrics(tbl)
    if "e_pos" not in metrics:
        sec.add(para("points.csv has no e_pos column (results from an older version of the study): work-precision is drawn "
                     "in the global state error only, a different metric from Table 2's and Fig. 4's.", "note"))
    scenarios = tbl.groups(["scenario"]) if tbl.has("scenario") else [((""), np.arange(len(tbl)))]
    for scen, sidx in scenarios:
        sub = tbl.subset(sidx)
        scen = label_of(scen) if isinstance(scen, tuple) else scen
        rep.facts.setdefault("wp_first_step", {})[scen] = first_step_floors(sub)
        status_ok = np.array([s.lower() == "ok" for s in sub.text("status")])
        title = " on scenario %s" % scen if scen else ""
        if scen:
            sec.add(tag("h3", "Scenario %s" % scen))
        for metric in metrics:
            err = sub.num(metric)
            ok = status_ok & np.isfinite(err) & (err > 0)
            for cost_col, xlabel, what, _ in COSTS:
                fig = wp_figure(sub, ok, cost_col, xlabel, metric)
                sec.add(rep.figure(fig, "work_precision_%s_%s_%s" % (scen or "all", metric, cost_col),
                                   "Work-precision%s: %s against %s, log-log; read the cheapest curve at the "
                                   "accuracy you need. Overview first (single-rate methods as curves, each "
                                   "multirate family as its lower envelope over partitions and m, dotted: "
                                   "order-1 and order-4 slopes), then one panel per partition for mr-euler "
                                   "and one for arkode-mri; grey: all points; dashed black: the Pareto front."
                                   % (title, accuracy.METRIC_NAMES[metric], what)))
            wp_verdict_list(rep, sec, sub, scen, metric)
        wp_failed(rep, sec, tbl, sub, status_ok & np.isfinite(sub.num("error")) & (sub.num("error") > 0), title)


def part_pareto_file(rep, sec):
    tbl = rep.results.table("work-precision", "pareto.csv")
    sec.add(para(Raw("The Pareto front as the study wrote it (%d rows): %s; every point: %s." % (
        len(tbl), rep.raw_link("work-precision", "pareto.csv"), rep.raw_link("work-precision", "points.csv"))), "note"))
