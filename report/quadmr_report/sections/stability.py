"""Section "Stability": spectral radius, hmax, and the linear2 regions."""

from collections import OrderedDict

import matplotlib
import numpy as np

from ..common import HMAX_CEILING, finite, label_of, natural_key, strategy_key, to_float
from ..markup import fmt, html_table, para, pct, table_html, tag
from ..plotting import facet_axes, log_if_wide, marker_cycle, outside_legend, subplots


def part_rho(rep, sec):
    tbl = rep.results.table("stability", "rho.csv").require("stability", "strategy", "partition", "m", "H", "rho")
    extra = [c for c in tbl.columns if c not in ("strategy", "partition", "m", "H", "t", "rho")
             and not tbl.is_numeric(c)]
    rows_by = ["partition"] + extra
    # The quadrotor's partitions first, then the verification model's ("linear2:split").
    row_keys = sorted({k for k, _ in tbl.groups(rows_by)}, key=lambda k: (":" in k[0], natural_key(k)))
    col_keys = sorted(set(tbl.text("strategy")), key=natural_key)
    ms = sorted(set(tbl.text("m")), key=natural_key)
    fig, axes = facet_axes(row_keys, col_keys, h=2.9)
    H_all, rho_all = tbl.num("H"), tbl.num("rho")
    for key, idx in tbl.groups(rows_by + ["strategy", "m"]):
        ax = axes[(key[:-2], key[-2])]
        H = H_all[idx]
        rho = np.where(np.isnan(rho_all[idx]), np.inf, rho_all[idx])
        o = np.argsort(H, kind="stable")
        uh, start = np.unique(H[o], return_index=True)
        hi = np.maximum.reduceat(rho[o], start)  # worst over the linearisation times
        lo = np.minimum.reduceat(rho[o], start)
        c = marker_cycle(ms.index(key[-1]))["color"]
        ax.plot(uh, hi, "-", color=c, lw=1.4, label="m = %s" % key[-1])
        ax.fill_between(uh, lo, hi, color=c, alpha=0.15, lw=0)
    shown = finite(rho_all)  # one y range for all panels, so they compare at a glance
    ylim = (max(1e-3, shown.min() * 0.5), min(1e4, shown.max() * 2)) if len(shown) else (1e-3, 10)
    # Below H = 0.01 every curve sits at rho = 1 - O(H): the panels start there.
    H_shown = finite(H_all)
    xlim = (max(H_shown.min(), 1e-2), H_shown.max() * 1.05) if len(H_shown) else None
    for (r, c), ax in axes.items():
        ax.axhline(1.0, color="k", ls=":", lw=1)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_ylim(*ylim)
        if xlim:
            ax.set_xlim(*xlim)
        ax.set_title("%s, partition %s" % (c, " ".join(str(k) for k in r if str(k) != "")), fontsize="medium")
        ax.set_xlabel("macro step H [s]")
        ax.set_ylabel("spectral radius ρ")
        ax.grid(alpha=0.3)
    outside_legend(axes[(row_keys[0], col_keys[-1])])
    sec.add(rep.figure(fig, "stability_rho", "Spectral radius of the one-macro-step amplification matrix "
                       "against H: line = worst over the linearisation times, band = best to worst; "
                       "ρ ≤ 1 (dotted) is stable."))


def forward_claim(groups):
    """groups: {row key: {strategy: value}}.  Rows where forward is largest (ties count),
    and the rows where it is not."""
    holds, fails = [], []
    for key, vals in groups.items():
        if "forward" not in vals or len(vals) < 2:
            continue
        best = max(vals.values())
        (holds if vals["forward"] >= best * (1 - 1e-9) else fails).append(key)
    return holds, fails


def claim_sentence(holds, fails, what, names=()):
    """names: the columns of a row key, so a case reads "partition paper, m = 2"."""
    def case(key):
        return ", ".join(("m = %s" % v) if n == "m" else ("%s %s" % (n, v)) if n else str(v)
                         for n, v in zip(list(names) + [""] * len(key), key))
    total = len(holds) + len(fails)
    if not total:
        return "The claim cannot be checked from %s (no row with forward and another strategy)." % what
    verdict = "holds" if not fails else ("does not hold" if not holds else "holds only in part")
    s = "\"Forward has the largest stability region\" %s by %s: forward is largest (ties included) in %d of %d cases" % (
        verdict, what, len(holds), total)
    if fails:
        s += "; not in: %s" % "; ".join(case(k) for k in fails[:12]) + (" …" if len(fails) > 12 else "")
    return s + "."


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
    holds, fails = forward_claim(groups)
    sentence = claim_sentence(holds, fails, "hmax", by)
    sec.add(para(sentence, "finding"))
    rep.facts["claim_hmax"] = (holds, fails, sentence)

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
                ax.plot(m[o], h[o], "-", label=s[0], **marker_cycle(j))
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
        ax.set_ylabel(grid_cols[1])
        log_if_wide(ax, "y", ys)
    ax.set_xlabel(xc)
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
    row_by = ["m"] if "m" in cats else []
    col_by = [c for c in cats if c != "m"]
    row_keys = sorted({k for k, _ in tbl.groups(row_by)}, key=natural_key)
    col_keys = sorted({k for k, _ in tbl.groups(col_by)}, key=natural_key)
    fig, axes = facet_axes(row_keys, col_keys, w=4.0, h=3.4)
    areas = OrderedDict()
    for key, idx in tbl.groups(row_by + col_by):
        rk, ck = key[:len(row_by)], key[len(row_by):]
        ax = axes[(rk, ck)]
        areas.setdefault(rk, {})[strategy_key(label_of(ck))] = float(np.mean(stable[idx]))
        mesh = region_panel(ax, tbl, idx, value, grid_cols, stable)
        ax.set_title(" ".join((["m = %s" % rk[0]] if rk else []) + ([label_of(ck)] if ck else [])),
                     fontsize="medium")
    if len(grid_cols) == 2:
        fig.colorbar(mesh, ax=list(axes.values()), shrink=0.6,
                     label="log10 ρ (black line: ρ = 1)" if value != "stable" else "stable")
    sec.add(rep.figure(fig, "stability_region", "linear2 stability regions: blue is stable (ρ < 1), red "
                       "unstable; one panel per strategy and m."))
    strategies = sorted({s for a in areas.values() for s in a}, key=natural_key)
    sec.add(html_table((["m"] if row_by else []) + ["stable share of the grid, %s" % s for s in strategies],
                       [list(rk) + [pct(a.get(s)) if s in a else "–" for s in strategies] for rk, a in areas.items()]))
    holds, fails = forward_claim(areas)
    sentence = claim_sentence(holds, fails, "the linear2 region area", row_by)
    sec.add(para(sentence, "finding"))
    rep.facts["claim_region"] = (holds, fails, sentence)
