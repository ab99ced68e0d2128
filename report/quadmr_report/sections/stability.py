"""Section "Stability": spectral radius, hmax, and the linear2 regions."""

from collections import OrderedDict

import matplotlib
import numpy as np

from ..common import HMAX_CEILING, finite, label_of, natural_key, strategy_key, to_float
from ..markup import Raw, fmt, html_table, para, pct, table_html, tag
from ..plotting import STRATEGY_COLORS, facet_axes, is_method, log_if_wide, marker_cycle, method_style, subplots


M_STYLES = ["-", "--", "-.", ":", (0, (5, 1, 1, 1))]


def worst_over_t(H, rho):
    """rho(H) as the worst over the linearisation times (nan, a blow-up, counts as inf)."""
    rho = np.where(np.isnan(rho), np.inf, rho)
    o = np.argsort(H, kind="stable")
    uh, start = np.unique(H[o], return_index=True)
    return uh, np.maximum.reduceat(rho[o], start)


def part_rho(rep, sec):
    tbl = rep.results.table("stability", "rho.csv").require("stability", "strategy", "partition", "m", "H", "rho")
    # The quadrotor's partitions first, then the verification model's ("linear2:split").
    parts = sorted(set(tbl.text("partition")), key=lambda k: (":" in k, natural_key(k)))
    ms = sorted(set(tbl.text("m")), key=natural_key)
    ncols = min(4, len(parts))
    nrows = -(-len(parts) // ncols)
    fig, axs = subplots(nrows, ncols, w=3.7, h=2.9, sharex=True, sharey=True)
    flat = [a for row in axs for a in row]
    H_all, rho_all = tbl.num("H"), tbl.num("rho")
    for (partition, strategy, m), idx in tbl.groups(["partition", "strategy", "m"]):
        ax = flat[parts.index(partition)]
        uh, hi = worst_over_t(H_all[idx], rho_all[idx])
        ax.plot(uh, hi, color=STRATEGY_COLORS.get(strategy_key(strategy), "k"),
                ls=M_STYLES[ms.index(m) % len(M_STYLES)], lw=1.3)
    H_shown = finite(H_all)
    for ax, partition in zip(flat, parts):
        ax.axhline(1.0, color="k", lw=0.8)
        ax.set_xscale("log")
        if len(H_shown):  # below H = 0.01 every curve sits at rho = 1 - O(H): the panels start there
            ax.set_xlim(max(H_shown.min(), 1e-2), H_shown.max() * 1.05)
        ax.set_ylim(0.5, 2.0)  # stability is decided at rho = 1: the page zooms there
        ax.set_title("partition %s%s" % (partition, " (one scheme)" if by_construction((partition,), ["partition"])
                                         else ""), fontsize="medium")
        ax.grid(alpha=0.3)
    for ax in flat[len(parts):]:
        ax.axis("off")
    for row in axs:
        row[0].set_ylabel("spectral radius ρ [-]")
    for ax in axs[-1]:
        ax.set_xlabel("macro step H [s]")
        ax.xaxis.set_tick_params(labelbottom=True)
    from matplotlib.lines import Line2D
    handles = [Line2D([], [], color=c, label=s) for s, c in STRATEGY_COLORS.items()]
    handles += [Line2D([], [], color="0.3", ls=M_STYLES[i % len(M_STYLES)], label="m = %s" % m)
                for i, m in enumerate(ms)]
    if len(flat) > len(parts):  # the spare cell holds the key, so no legend hides a curve
        flat[len(parts)].legend(handles=handles, loc="center", fontsize="medium", frameon=False, ncol=2)
    else:
        flat[ncols - 1].legend(handles=handles, loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize="small",
                               frameon=False)
    sec.add(rep.figure(fig, "stability_rho", "Spectral radius of one macro step against H, worst over the "
                       "linearisation times, zoomed to ρ in [0.5, 2]: a curve crossing the black line ρ = 1 "
                       "turns unstable there. Colour = strategy, line style = m; where a colour is missing "
                       "its curve lies under another."))


# hmax comes from a bisection resolved far below 0.1 %: values within 0.1 % are the same limit,
# a larger difference is a real one (linear2:split at m = 1 differs by 0.5 %).
HMAX_TIE = 0.001


def by_construction(key, names):
    """Why the strategies of a case coincide by construction (SPEC 3), or ''."""
    for n, v in zip(names, key):
        if n == "partition" and (v == "none" or v.endswith(":none")):
            return "partition %s has no fast states: the three strategies are one scheme" % v
    return ""


def distinct(vals, m):
    """At m = 1 interp's yS(n) + (k/m)(yS(n+1) - yS(n)) at k = 0 is backward's yS(n): one
    formula, counted once (as backward)."""
    if to_float(m) == 1 and "interp" in vals and "backward" in vals:
        return {k: v for k, v in vals.items() if k != "interp"}
    return vals


def fast_sets(rep):
    """{partition: frozenset of its fast states} from eigen/partitions.csv and suggested.json."""
    out = {}
    tbl = rep.results.optional(rep.results.table, "eigen", "partitions.csv")
    if tbl is not None and tbl.has("partition", "fast_states"):
        for r in tbl.rows():
            out[r["partition"]] = frozenset(r["fast_states"].split())
    sug = rep.results.optional(rep.results.json, "eigen", "suggested.json")
    if isinstance(sug, dict) and isinstance(sug.get("fast_states"), list):
        out.setdefault("suggested", frozenset(str(s) for s in sug["fast_states"]))
    return out


def same_partitions(partitions, sets):
    """{partition: the earlier partition with the same fast states} among `partitions` (in
    order): one partition under two names is one case (the eigen-analysis' `suggested` can
    be a registered partition's fast set)."""
    first, alias = {}, {}
    for p in partitions:
        s = sets.get(p)
        if s is None:
            continue
        if s in first:
            alias[p] = first[s]
        else:
            first[s] = p
    return alias


def claim_counts(groups, names, tol, absolute=False, alias=None):
    """groups: {case key: {strategy: value}}.  Forward's strict wins, ties (within tol,
    relative, or absolute when asked) and losses, the cases left out by construction,
    and each case's leader; a case whose partition is another's under a second name
    (alias: {name: the other}) counts once, under the other."""
    out = dict(win=[], tie=[], loss=[], excluded=[], leader={})
    m_of = dict(zip(names, range(len(names)))).get("m")
    p_of = dict(zip(names, range(len(names)))).get("partition")
    for key, vals in groups.items():
        if alias and p_of is not None and key[p_of] in alias:
            twin = key[:p_of] + (alias[key[p_of]],) + key[p_of + 1:]
            if twin in groups:
                continue
        vals = distinct(vals, key[m_of] if m_of is not None else None)
        if "forward" not in vals or len(vals) < 2:
            continue
        if by_construction(key, names):
            out["excluded"].append(key)
            continue
        f, other = vals["forward"], max(v for s, v in vals.items() if s != "forward")
        lead = max(vals, key=vals.get)
        close = abs(f - other) <= (tol if absolute else tol * max(abs(f), abs(other)))
        out["tie" if close else "win" if f > other else "loss"].append(key)
        out["leader"][key] = "tie" if close else lead
    return out


def and_list(items):
    return items[0] if len(items) == 1 else "%s and %s" % (", ".join(items[:-1]), items[-1])


def leaders_sentence(groups, counts, names):
    """The real finding: which strategy has the largest hmax, case by case, per partition."""
    if "partition" not in names or "m" not in names:
        return ""
    ip, im = names.index("partition"), names.index("m")
    per = OrderedDict()
    for key, lead in counts["leader"].items():
        val = groups[key].get(lead) if lead != "tie" else None
        per.setdefault(key[ip], OrderedDict()).setdefault(lead, []).append(
            "%s%s" % (key[im], " (%s s)" % fmt(val, 3) if val is not None else ""))
    parts = []
    for partition, leads in per.items():
        parts.append("%s: %s" % (partition, ", ".join(
            "%s at m = %s" % ("a tie" if lead == "tie" else lead, and_list(ms)) for lead, ms in leads.items())))
    return "Largest hmax, case by case: %s." % "; ".join(parts) if parts else ""


def case_text(key, names):
    return ", ".join(("m = %s" % v) if n == "m" else ("%s %s" % (n, v)) if n else str(v)
                     for n, v in zip(list(names) + [""] * len(key), key))


def claim_sentence(counts, what, names, tol_text):
    """The paper's claim counted plainly: strict wins, ties and losses, exclusions named."""
    n = len(counts["win"]) + len(counts["tie"]) + len(counts["loss"])
    if not n:
        return "\"Forward has the largest stability region\" cannot be checked from %s (no case with forward " \
               "and another distinct strategy)." % what
    verdict = ("holds" if not counts["tie"] and not counts["loss"] else
               "does not hold" if not counts["win"] else "holds only in part")
    s = ("\"Forward has the largest stability region\" %s by %s: forward is strictly largest in %d of %d cases, "
         "ties %s in %d and is beaten in %d" % (verdict, what, len(counts["win"]), n, tol_text,
                                                len(counts["tie"]), len(counts["loss"])))
    if counts["win"]:
        s += "; strictly largest in: %s" % "; ".join(case_text(k, names) for k in counts["win"][:8])
    if counts["excluded"]:
        s += " (%d cases left out: the strategies coincide there by construction)" % len(counts["excluded"])
    return s + ". At m = 1 interp and backward are one formula and count once."


def part_hmax(rep, sec):
    tbl = rep.results.table("stability", "hmax.csv").require("stability", "strategy", "m", "hmax")
    by = [c for c in tbl.columns if c not in ("strategy", "hmax") and
          (not tbl.is_numeric(c) or c == "m")]
    strategies = sorted(set(tbl.text("strategy")), key=natural_key)
    groups = OrderedDict()
    for r in sorted(tbl.rows(), key=lambda r: natural_key(tuple(r[c] for c in by))):
        groups.setdefault(tuple(r[c] for c in by), {})[strategy_key(r["strategy"])] = to_float(r["hmax"])
    rows = []
    for key, vals in groups.items():
        best = max(vals.values())
        cells = list(key)
        for s in strategies:
            v = vals.get(strategy_key(s))
            text = "–" if v is None else ("≥ %s (no limit)" % fmt(HMAX_CEILING) if v >= HMAX_CEILING else fmt(v))
            cells.append(tag("b", text) if v is not None and v >= best * (1 - 1e-9) else text)
        rows.append(cells)
    sec.add(tag("h3", "Largest stable H (hmax)"),
            html_table(by + ["hmax [s] %s" % s for s in strategies], rows))
    sec.add(para("hmax is the supremum of H with ρ ≤ 1 on all of (0, H], searched over (0, %s] s; for the "
                 "quadrotor the minimum over the linearisation times. Bold: the largest in the row."
                 % fmt(HMAX_CEILING), "note"))
    alias = same_partitions([r["partition"] for r in tbl.rows()], fast_sets(rep)) if "partition" in by else {}
    alias = {a: b for a, b in alias.items() if a != b}
    counts = claim_counts(groups, by, HMAX_TIE, alias=alias)
    sentence = claim_sentence(counts, "hmax", by, "(within %s %%)" % fmt(100 * HMAX_TIE))
    if alias:
        sentence += " " + " ".join("Partition %s has %s's fast states: its cases are %s's and count once." % (
            a, b, b) for a, b in sorted(alias.items()))
    # The verdict and the real leaders are stated once, in What we found; here the evidence.
    sec.add(para(Raw('Verdict on the paper\'s claim by hmax, and which strategy really leads: '
                     '<a href="#findings">What we found</a>.'), "note"))
    leaders = leaders_sentence(groups, counts, by)
    rep.facts["claim_hmax"] = (counts, sentence + (" " + leaders if leaders else ""))
    rep.facts["hmax_groups"] = (groups, by)

    if "m" in by:  # hmax against m, a panel per remaining key (partition)
        rest = [c for c in by if c != "m"]
        panels = sorted({k for k, _ in tbl.groups(rest)}, key=lambda k: (":" in "".join(k), natural_key(k)))
        ncols = min(4, len(panels))
        nrows = -(-len(panels) // ncols)
        fig, axs = subplots(nrows, ncols, w=3.6, h=3.0)
        flat = [a for row in axs for a in row]
        for ax in flat[len(panels):]:
            ax.axis("off")
        for ax, pk in zip(flat, panels):
            sub = tbl.subset(i for i, k in enumerate(zip(*[tbl.text(c) for c in rest])) if k == pk)
            for j, (s, idx) in enumerate(sorted(sub.groups(["strategy"]), key=lambda g: natural_key(g[0]))):
                m, h = sub.num("m")[idx], sub.num("hmax")[idx]
                o = np.argsort(m)
                ax.plot(m[o], h[o], "-", label=s[0], **(method_style(s[0]) if is_method(s[0]) else marker_cycle(j)))
            ax.set_xscale("log", base=2)
            ticks = np.unique(finite(sub.num("m")))
            ax.set_xticks(ticks, [fmt(t) for t in ticks])
            ax.xaxis.set_minor_locator(matplotlib.ticker.NullLocator())
            ax.set_yscale("log")
            ax.set_xlabel("multirate factor m")
            ax.set_ylabel("hmax [s]")
            ax.set_title(label_of(pk) or "all", fontsize="medium")
            ax.grid(alpha=0.3)
        flat[0].legend(fontsize="small")
        sec.add(rep.figure(fig, "stability_hmax", "Largest stable macro step against m, per strategy, one "
                           "panel per partition (the quadrotor's, then linear2's); where a strategy's line "
                           "is hidden it coincides with another."))


# linear2's coefficients are rates (SPEC 1.4), H a time.
GRID_LABELS = {"H": "macro step H [s]", "a": "a [1/s]", "b": "b [1/s]", "c": "c [1/s]", "d": "d [1/s]"}


def region_panel(ax, tbl, idx, value, grid_cols, stable):
    """One strategy and m: rho along one axis, or log10 rho on the plane with rho = 1 drawn."""
    v, xc = tbl.num(value), grid_cols[0]
    x = tbl.num(xc)[idx]
    mesh = None
    if len(grid_cols) == 1:
        o = np.argsort(x)
        ax.plot(x[o], v[idx][o], "-")
        ax.axhline(1.0, color="k", ls=":")
        ax.set_ylabel(value)
        log_if_wide(ax, "y", v[idx])
    else:
        y = tbl.num(grid_cols[1])[idx]
        xs, ys = np.unique(x), np.unique(y)
        z = np.full((len(ys), len(xs)), np.nan)
        z[np.searchsorted(ys, y), np.searchsorted(xs, x)] = (
            np.log10(np.clip(v[idx], 1e-3, 1e3)) if value != "stable" else stable[idx].astype(float))
        mesh = ax.pcolormesh(xs, ys, z, shading="nearest", cmap="RdBu_r",
                             vmin=-2 if value != "stable" else 0, vmax=2 if value != "stable" else 1)
        if value != "stable" and len(xs) > 1 and len(ys) > 1 and np.isfinite(z).any():
            ax.contour(xs, ys, z, levels=[0.0], colors="k", linewidths=1.2)
        ax.set_ylabel(GRID_LABELS.get(grid_cols[1], grid_cols[1]))
        log_if_wide(ax, "y", ys)
    ax.set_xlabel(GRID_LABELS.get(xc, xc))
    log_if_wide(ax, "x", x)
    return mesh


def part_region(rep, sec):
    tbl = rep.results.table("stability", "region.csv")
    value = next((c for c in ("rho", "spectral_radius", "stable") if tbl.has(c)), None)
    sec.add(tag("h3", "Stability regions on linear2"))
    if value is None:
        sec.add(para("region.csv has no rho or stable column; shown as a table.", "note"), table_html(tbl, 100))
        return
    cats = [c for c in tbl.columns if c != value and (not tbl.is_numeric(c) or c == "m") and tbl.varies(c)]
    grid_cols = [c for c in tbl.columns if c not in cats and c != value and tbl.is_numeric(c) and tbl.varies(c)]
    if len(grid_cols) not in (1, 2):
        sec.add(para("region.csv varies along %d numeric columns (%s); it cannot be drawn as a plane, so it "
                     "is shown as a table." % (len(grid_cols), ", ".join(grid_cols)), "note"), table_html(tbl, 100))
        return
    v = tbl.num(value)
    stable = v > 0.5 if value == "stable" else v <= 1.0
    strict = v > 0.5 if value == "stable" else v < 1.0  # rho = 1 on a grid row can flip the verdict
    row_by = ["m"] if "m" in cats else []
    col_by = [c for c in cats if c != "m"]
    row_keys = sorted({k for k, _ in tbl.groups(row_by)}, key=natural_key)
    col_keys = sorted({k for k, _ in tbl.groups(col_by)}, key=natural_key)
    fig, axes = facet_axes(row_keys, col_keys, w=4.0, h=3.4)
    areas, strict_areas, cell = OrderedDict(), OrderedDict(), 0.0
    for key, idx in tbl.groups(row_by + col_by):
        rk, ck = key[:len(row_by)], key[len(row_by):]
        ax = axes[(rk, ck)]
        areas.setdefault(rk, {})[strategy_key(label_of(ck))] = float(np.mean(stable[idx]))
        strict_areas.setdefault(rk, {})[strategy_key(label_of(ck))] = float(np.mean(strict[idx]))
        cell = max(cell, 1.0 / len(idx))
        mesh = region_panel(ax, tbl, idx, value, grid_cols, stable)
        ax.set_title(" ".join((["m = %s" % rk[0]] if rk else []) + ([strategy_key(label_of(ck))] if ck else [])),
                     fontsize="medium")
    if len(grid_cols) == 2:
        fig.colorbar(mesh, ax=list(axes.values()), shrink=0.6,
                     label="log10 ρ (black line: ρ = 1)" if value != "stable" else "stable")
    fixed = ", ".join("%s = %s" % (c, fmt(tbl.num(c)[0])) for c in tbl.columns
                      if c not in cats and c not in grid_cols and c != value and tbl.is_numeric(c))
    if fixed:
        fig.suptitle("linear2 with %s" % fixed)
    sec.add(rep.figure(fig, "stability_region", "linear2 stability regions%s: blue is stable (ρ < 1), red "
                       "unstable, black line ρ = 1; one panel per strategy and m. Read how far each strategy's "
                       "stable area reaches along %s." % (" (fixed: %s)" % fixed if fixed else "", " and ".join(grid_cols))))
    strategies = sorted({s for a in areas.values() for s in a}, key=natural_key)
    sec.add(html_table((["m"] if row_by else []) + ["stable share of the grid, %s" % s for s in strategies],
                       [list(rk) + [pct(a.get(s)) if s in a else "–" for s in strategies] for rk, a in areas.items()]))
    region_verdict(rep, sec, areas, strict_areas, cell, row_by)


def region_verdict(rep, sec, areas, strict_areas, cell, row_by):
    """The area claim with a tolerance: one grid cell, or however much the shares move
    between rho <= 1 and rho < 1 (rho = 1 exactly on a grid row), whichever is larger."""
    flip = max([abs(a[s] - strict_areas[k][s]) for k, a in areas.items() for s in a] + [0.0])
    tol = max(cell, flip)
    counts = claim_counts(areas, row_by, tol, absolute=True)
    strict_counts = claim_counts(strict_areas, row_by, 0.0, absolute=True)
    sentence = claim_sentence(counts, "the linear2 region area", row_by,
                              "(within grid resolution, %s percentage points)" % fmt(100 * tol, 2))
    if strict_counts["win"] != counts["win"] and (counts["tie"] or strict_counts["win"]):
        sentence += (" Counting ρ < 1 instead of ρ ≤ 1 changes the strict wins: the verdict turns on grid "
                     "points with ρ = 1 exactly, within grid resolution.")
    sec.add(para(Raw('Verdict on the paper\'s claim by area: <a href="#findings">What we found</a>.'), "note"))
    rep.facts["claim_region"] = (counts, sentence)
