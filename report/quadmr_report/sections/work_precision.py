"""Section "Work-precision": error against cost for every integrator."""

import math
from collections import OrderedDict

import matplotlib.pyplot as plt
import numpy as np

from .. import stats
from ..common import label_of, natural_key, strategy_key, to_float
from ..loading import Table
from ..markup import Raw, details, esc, fmt, para, table_html, tag


def cheapest_sentences(tbl, ok, cost_col, unit, record=None):
    """One sentence per decade of error: the cheapest curve reaching it, and how much
    cheaper it is than the best curve of any other method.  `record`, a list, receives
    (decade exponent, winner's label, winner's method) per sentence."""
    err, cost = tbl.num("error"), tbl.num(cost_col)
    good = ok & np.isfinite(cost)
    if not good.any():
        return []
    parts = tbl.text("partition") if tbl.has("partition") else [""] * len(tbl)
    # "rk4", "mr-euler-forward/m=2 on paper": the method name already holds m.
    labels = [m if p in ("", "none") and not wp_base(m).startswith(("mr-euler", "arkode-mri"))
              else "%s on %s" % (m, p) for m, p in zip(tbl.text("method"), parts)]
    methods = tbl.text("method")
    lo, hi = math.floor(math.log10(err[good].min())), math.ceil(math.log10(err[good].max()))
    out = []
    for k in range(hi, lo - 1, -1):
        reach = np.nonzero(good & (err <= 10.0 ** k))[0]
        if not len(reach):
            continue
        win = reach[np.argmin(cost[reach])]
        if record is not None:
            record.append((k, labels[win], methods[win]))
        others = [i for i in reach if methods[i] != methods[win]]
        s = "Error ≤ 1e%d: cheapest is %s (parameter %s) at %s %s" % (
            k, labels[win], fmt(tbl.text("parameter")[win] if tbl.has("parameter") else ""),
            fmt(cost[win], 3), unit)
        if others:
            run = min(others, key=lambda i: cost[i])
            s += "; the best other method, %s, needs %s %s (%.1f× more)" % (
                labels[run], fmt(cost[run], 3), unit, cost[run] / cost[win])
        else:
            s += "; no other method reaches this accuracy"
        out.append(s + ".")
    return out


def wp_base(method):
    """'mr-euler-interp/m=2' -> 'mr-euler-interp'; 'arkode-mri/MIS_KW3' -> 'arkode-mri'."""
    return method.split("/")[0]


def wp_overview_key(method):
    """The overview panel's curve a point belongs to: multirate methods pooled over
    partition and m (mr-euler per strategy, arkode-mri per coupling); others as named."""
    base = wp_base(method)
    return base if base.startswith("mr-euler") else method


M_MARKERS = {1: "o", 2: "o", 4: "s", 8: "^", 16: "D", 32: "v"}
STRATEGY_COLORS = {"interp": "#1f77b4", "forward": "#ff7f0e", "backward": "#2ca02c"}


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

    def __init__(self, sub, ok, cost_col):
        self.sub, self.ok = sub, ok
        self.err, self.cost = sub.num("error"), sub.num(cost_col)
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


# Colours for the overview's non-mr-euler curves, avoiding the three strategy colours.
OTHER_COLORS = [plt.get_cmap("tab10").colors[k] for k in (3, 4, 5, 6, 7, 8, 9)] + ["k"]


def wp_overview(ax, d, idx):
    """Single-rate methods as curves; each multirate family as its lower envelope."""
    keys = sorted(set(wp_overview_key(d.methods[i]) for i in idx), key=natural_key)
    n_other = 0
    for key in keys:
        members = np.array([i for i in idx if wp_overview_key(d.methods[i]) == key], dtype=int)
        if key.startswith("mr-euler") or key.startswith("arkode-mri/"):
            pooled = members[d.ok[members] & np.isfinite(d.cost[members])]
            if not len(pooled):
                continue
            f = pooled[stats.pareto(d.cost[pooled], d.err[pooled])]
            if key.startswith("mr-euler"):
                color = STRATEGY_COLORS.get(strategy_key(key), "k")
            else:
                color, n_other = OTHER_COLORS[n_other % len(OTHER_COLORS)], n_other + 1
            ax.step(d.cost[f], d.err[f], "-", where="post", lw=1.6, color=color,
                    label="%s (lower envelope over partitions%s)"
                    % (key, ", m" if key.startswith("mr-euler") else ""))
        else:
            color, n_other = OTHER_COLORS[n_other % len(OTHER_COLORS)], n_other + 1
            wp_draw_curve(ax, d.cost, d.err, d.param, members, d.ok, key, lw=1.2, ms=3,
                          color=color, marker="s")
    return ax.get_legend_handles_labels()


def wp_mr_panel(ax, d, idx):
    """The method name "mr-euler-<strategy>/m=<m>" holds m: one curve per name."""
    for key, members in sorted(d.sub.subset(idx).groups(["method"]), key=lambda g: natural_key(g[0])):
        rows = idx[members]
        mval = to_float(d.ms[rows[0]])
        wp_draw_curve(ax, d.cost, d.err, d.param, rows, d.ok, None, lw=1.0, ms=3.5,
                      color=STRATEGY_COLORS.get(strategy_key(key[0]), "k"),
                      marker=M_MARKERS.get(int(mval) if math.isfinite(mval) else 1, "*"))


def wp_mri_panel(ax, d, idx):
    """arkode-mri: colour = partition, line and marker = coupling."""
    colors = plt.get_cmap("tab10").colors
    pnames = sorted(set(d.parts[i] for i in idx))
    couplings = sorted(set(d.methods[i] for i in idx))
    for i_c, coupling in enumerate(couplings):
        for i_p, pt in enumerate(pnames):
            rows = np.array([i for i in idx if d.methods[i] == coupling and d.parts[i] == pt], dtype=int)
            wp_draw_curve(ax, d.cost, d.err, d.param, rows, d.ok,
                          "%s on %s" % (coupling.split("/", 1)[-1], pt), lw=1.0, ms=3.5,
                          color=colors[i_p % 10], marker="os^vD"[i_c % 5], ls=["-", "--", ":"][i_c % 3])
    ax.legend(fontsize=6.5, loc="lower left", frameon=True, framealpha=0.85)


def wp_keys(key_ax, d, overview_handles):
    """The spare cell holds the keys, so no legend hides a curve."""
    from matplotlib.lines import Line2D
    first = key_ax.legend(*overview_handles, title="overview panel", loc="upper left",
                          fontsize=6.5, title_fontsize=7.5, frameon=False)
    key_ax.add_artist(first)
    mr_ms = sorted(set(int(to_float(d.ms[i])) for i in d.mr if math.isfinite(to_float(d.ms[i]))))
    proxies = [Line2D([], [], color=c, lw=1.5, label=st) for st, c in STRATEGY_COLORS.items()]
    proxies += [Line2D([], [], color="0.4", ls="", marker=M_MARKERS.get(m, "*"), label="m = %d" % m)
                for m in mr_ms]
    proxies += [Line2D([], [], color="0.82", ls="", marker=".", label="every point of the scenario"),
                Line2D([], [], color="r", ls="", marker="x", label="failed (blow-up or singular "
                       "attitude), on the top edge")]
    key_ax.legend(handles=proxies, title="mr-euler panels", loc="lower left", fontsize=6.5,
                  title_fontsize=7.5, frameon=False, ncol=2)


def wp_figure(sub, ok, cost_col, xlabel):
    """A grid of panels sharing both axes: an overview (single-rate methods as curves,
    each multirate family as the lower envelope of all its partitions and m), one panel
    per partition for the hand-written multirate Euler (colour = strategy, marker = m),
    one for arkode-mri (colour = partition, line = coupling).  Every panel shows all
    points in grey and the Pareto front of all points, so a panel reads against the rest."""
    d = WpData(sub, ok, cost_col)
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
        row[0].set_ylabel("global state error\n(scaled max norm)")
    for ax in axs[-1]:
        ax.set_xlabel(xlabel)
        ax.xaxis.set_tick_params(labelbottom=True)
    return fig


def part_work_precision(rep, sec):
    tbl = rep.results.table("work-precision", "points.csv").require(
        "work-precision", "method", "error", "time_us", "rhs_evals", "status")
    scenarios = tbl.groups(["scenario"]) if tbl.has("scenario") else [((""), np.arange(len(tbl)))]
    for scen, sidx in scenarios:
        sub = tbl.subset(sidx)
        scen = label_of(scen) if isinstance(scen, tuple) else scen
        err = sub.num("error")
        ok = np.array([s.lower() == "ok" for s in sub.text("status")]) & np.isfinite(err) & (err > 0)
        title = " on scenario %s" % scen if scen else ""
        if scen:
            sec.add(tag("h3", "Scenario %s" % scen))
        for cost_col, xlabel, what in (("time_us", "wall time per run [µs]", "wall time"),
                                       ("rhs_evals", "RHS component evaluations", "RHS evaluations")):
            fig = wp_figure(sub, ok, cost_col, xlabel)
            sec.add(rep.figure(fig, "work_precision_%s_%s" % (scen or "all", cost_col),
                               "Work-precision%s against %s, log-log. Overview first (every method at its "
                               "best: single-rate methods as curves over their step or tolerance, each "
                               "multirate family as the lower envelope over partitions and m), then one "
                               "panel per partition for mr-euler and one for arkode-mri; grey: all points; "
                               "dashed black: the Pareto front of all points." % (title, what)))
        record = rep.facts.setdefault("wp_cheapest", OrderedDict()).setdefault(scen or "all", [])
        sentences = cheapest_sentences(sub, ok, "time_us", "µs", record)
        by_rhs = cheapest_sentences(sub, ok, "rhs_evals", "RHS evaluations")
        if sentences:
            sec.add(tag("h4", "Cheapest method per accuracy (by wall time)"),
                    Raw("<ul>%s</ul>" % "".join("<li>%s</li>" % esc(s) for s in sentences)))
        if by_rhs:
            sec.add(details("the same by RHS evaluations", Raw("<ul>%s</ul>" % "".join(
                "<li>%s</li>" % esc(s) for s in by_rhs))))
        failed = sub.subset(np.nonzero(~ok)[0])
        if len(failed):
            cols = [c for c in ("scenario", "method", "partition", "m", "parameter", "error", "status", "reason")
                    if failed.has(c)]
            sec.add(tag("h4", "Failed points (%d of %d), listed, not dropped" % (len(failed), len(sub))),
                    table_html(Table(cols, OrderedDict((c, failed.text(c)) for c in cols), tbl.name),
                               row_classes=["failed"] * len(failed)))
        else:
            sec.add(para("No failed points (all %d have status ok)." % len(sub), "note"))


def part_pareto_file(rep, sec):
    tbl = rep.results.table("work-precision", "pareto.csv")
    sec.add(details("work-precision/pareto.csv as the study wrote it (%d rows)" % len(tbl), table_html(tbl)))
