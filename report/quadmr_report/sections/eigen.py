"""Section "Eigen-analysis and partitions" (paper Fig. 2)."""

from collections import OrderedDict

import matplotlib.pyplot as plt
import numpy as np

from ..common import STATES, finite, natural_key
from ..loading import Table
from ..markup import Raw, fmt, html_table, para, table_html, tag
from ..plotting import subplots


def pick_times(times, count=6):
    """About `count` times spread over the trajectory, snapped to the ones present."""
    times = np.unique(finite(times))
    if len(times) <= count:
        return list(times)
    targets = np.linspace(times[0], times[-1], count)
    return sorted(set(times[np.argmin(abs(times - t))] for t in targets))


def timescale_gap(re_parts):
    """The time-scale separation in one spectrum: the largest ratio between consecutive
    |Re λ| sorted ascending (conjugate pairs share a real part).  Returns
    (ratio, width in units of the real axis, slow edge, fast edge) or None."""
    a = np.unique(np.round(np.abs(finite(re_parts)), 9))
    a = a[a > 1e-9]
    if len(a) < 2:
        return None
    k = int(np.argmax(a[1:] / a[:-1]))
    return a[k + 1] / a[k], a[k + 1] - a[k], a[k], a[k + 1]


def part_eigenvalues(rep, sec):
    tbl = rep.results.table("eigen", "eigenvalues.csv").require("eigen", "t", "index", "re", "im")
    t, re_, im = tbl.num("t"), tbl.num("re"), tbl.num("im")
    shown = pick_times(t)
    fig, axs = subplots(1, 2, w=5.6)
    ax = axs[0][0]
    cmap = plt.get_cmap("viridis")
    for i, ti in enumerate(shown):
        sel = t == ti
        ax.plot(re_[sel], im[sel], "os^vDP*Xh"[i % 9], ls="none", mfc="none", ms=7,
                color=cmap(i / max(1, len(shown) - 1)), label="t = %s s" % fmt(ti))
    ax.axvline(0, color="k", lw=0.8)
    ax.set_xlabel("Re λ [1/s]")
    ax.set_ylabel("Im λ [1/s]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize="small")
    ax.set_title("closed-loop Jacobian eigenvalues")
    ax = axs[0][1]
    sc = ax.scatter(t, re_, c=np.abs(im), s=8, cmap="plasma")
    fig.colorbar(sc, ax=ax, label="|Im λ| [1/s]")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("Re λ [1/s]")
    ax.grid(alpha=0.3)
    ax.set_title("real parts along the trajectory (%d times)" % len(np.unique(t)))
    sec.add(rep.figure(fig, "eigen_fig2", "Fig. 2: eigenvalues of the closed-loop Jacobian on the scenario's "
                       "trajectory, at %d times (left) and all times (right)." % len(shown)))

    rows, widths = [], []
    for ti in np.unique(finite(t)):
        gap = timescale_gap(re_[t == ti])
        if gap:
            widths.append(gap[1])
            if ti in shown:
                rows.append([fmt(ti), "−%s" % fmt(gap[3], 3), "−%s" % fmt(gap[2], 3), fmt(gap[1], 3), fmt(gap[0], 3)])
    sec.add(html_table(["t [s]", "fast side Re λ", "slow side Re λ", "gap width [1/s]", "ratio"], rows))
    sec.add(para("Gap = the largest ratio between consecutive |Re λ| in the spectrum at one time; its width "
                 "is what the paper reads as \"a gap of approximately five units\".", "note"))
    if widths:
        rep.facts["eigen_gap"] = (min(widths), float(np.median(widths)), max(widths))


def mode_names(eig, ti, modes):
    """Modes as their eigenvalues at time ti, fastest (most negative real part) first."""
    names = {m: "mode %s" % m for m in modes}
    lam = {}
    if eig is not None and eig.has("t", "index", "re", "im"):
        at = eig.num("t") == ti
        lam = {eig.text("index")[j]: (eig.num("re")[j], eig.num("im")[j]) for j in np.nonzero(at)[0]}
        lam = {k: v for k, v in lam.items() if k in names}
        modes = sorted(modes, key=lambda m: lam.get(m, (0.0, 0.0))[0])
        # A conjugate pair shares one label, "-6.8±3.1i": half the characters of two.
        names.update({m: "%.1f" % v[0] if abs(v[1]) < 0.05 else "%.1f±%.1fi" % (v[0], abs(v[1]))
                      for m, v in lam.items()})
    return modes, names, lam


def participation_grid(tbl, eig, ti):
    sub = tbl.subset(np.nonzero(tbl.num("t") == ti)[0])
    states = sorted(set(sub.text("state")), key=lambda s: (STATES.index(s) if s in STATES else 99, s))
    modes, names, lam = mode_names(eig, ti, sorted(set(sub.text("mode")), key=natural_key))
    grid = np.full((len(states), len(modes)), np.nan)
    for s, m, f in zip(sub.text("state"), sub.text("mode"), sub.num("factor")):
        grid[states.index(s), modes.index(m)] = abs(f)
    return states, modes, names, lam, grid


def part_participation(rep, sec):
    tbl = rep.results.table("eigen", "participation.csv").require("eigen", "t", "mode", "state", "factor")
    eig = rep.results.optional(rep.results.table, "eigen", "eigenvalues.csv")
    shown = pick_times(tbl.num("t"), 3)
    vmax = float(np.nanmax(np.abs(tbl.num("factor")))) or 1.0  # one colour scale for every panel
    fig, axs = subplots(1, len(shown), w=5.0, h=4.6)
    for ax, ti in zip(axs[0], shown):
        states, modes, names, lam, grid = participation_grid(tbl, eig, ti)
        im = ax.imshow(grid, cmap="viridis", aspect="auto", vmin=0, vmax=vmax)
        ax.set_yticks(range(len(states)), states)
        ax.set_xticks(range(len(modes)), [names[m] for m in modes], rotation=60, ha="right", fontsize=8.5)
        ax.set_title("t = %s s" % fmt(ti))
        ax.set_xlabel("mode (eigenvalue λ [1/s])")
    fig.colorbar(im, ax=list(axs[0]), shrink=0.8, label="|participation factor| [-]")
    sec.add(rep.figure(fig, "eigen_participation", "Participation factors (state × mode), one colour scale for "
                       "all panels; modes ordered from the fastest (left) to the slowest. Read which states "
                       "carry the fast modes: those belong in the fast group."))
    fastest_mode_fact(rep, tbl, eig)


def fastest_mode_fact(rep, tbl, eig):
    """The fastest mode at t = first time and the state taking most part in it, so the
    page can say whether a partition leaves the fastest mode in the slow group."""
    if eig is None or not eig.has("t", "index", "re"):
        return
    t0 = float(np.nanmin(tbl.num("t")))
    states, modes, names, lam, grid = participation_grid(tbl, eig, t0)
    if not modes or modes[0] not in lam or not np.isfinite(grid[:, 0]).any():
        return
    state = states[int(np.nanargmax(grid[:, 0]))]
    rep.facts["fastest_mode"] = dict(re=float(lam[modes[0]][0]), state=state, t=t0)


# The columns the comparison needs (the file has ~30; the page links it whole instead of pasting it).
PARTITION_COLUMNS = ("fast_states", "fast", "n_fast", "coupling_sf_mean", "coupling_fs_mean", "gap_ratio_mean",
                     "gap", "saving_m_2", "saving_m_4", "saving_percent")
MAX_COLUMNS = 10


def part_partitions(rep, sec):
    tbl = rep.results.table("eigen", "partitions.csv")
    first = tbl.columns[0]
    classes = ["hl" if v in ("paper", "suggested") else None for v in tbl.text(first)]
    if len(tbl.columns) > MAX_COLUMNS:
        cols = [first] + [c for c in PARTITION_COLUMNS if tbl.has(c) and c != first]
        tbl = Table(cols, OrderedDict((c, tbl.text(c)) for c in cols), tbl.name)
    sec.add(tag("h3", "Partitions compared"), table_html(tbl, row_classes=classes),
            para(Raw("Every column (coupling, norms, gaps, savings): %s." % rep.raw_link("eigen", "partitions.csv")),
                 "note"))


def fast_list(obj):
    for k in ("fast", "fast_states", "states", "partition"):
        v = obj.get(k) if isinstance(obj, dict) else None
        if isinstance(v, list) and all(isinstance(s, str) for s in v):
            return v
    return None


def partition_named(rep, fast):
    """The registered partition (eigen/partitions.csv) whose fast set is `fast`, or None."""
    tbl = rep.results.optional(rep.results.table, "eigen", "partitions.csv")
    if tbl is None or fast is None or not tbl.has("fast_states"):
        return None
    for name, states in zip(tbl.text(tbl.columns[0]), tbl.text("fast_states")):
        if set(states.split()) == set(fast):
            return name
    return None


def part_suggested(rep, sec):
    sug = rep.results.json("eigen", "suggested.json")
    fast = fast_list(sug)
    sec.add(tag("h3", "Suggested partition"))
    if fast is not None:
        paper = rep.paper["partition"]["fast"]
        rep.facts["suggested"] = fast
        rep.facts["suggested_name"] = (sug.get("name") if isinstance(sug, dict) else None) or "suggested"
        text = "Suggested fast set: {%s}; the paper's: {%s}%s." % (
            ", ".join(fast), ", ".join(paper), " (the same)" if set(fast) == set(paper) else "")
        second = fast_list(sug.get("second_opinion")) if isinstance(sug, dict) else None
        if second is not None:
            named = partition_named(rep, second)
            rep.facts["suggested_second"] = named
            text += " The study's second rule gives {%s}%s%s." % (
                ", ".join(second), " (the registered partition %s)" % named if named else "",
                ": the two rules agree" if set(second) == set(fast) else ": the two rules disagree")
        sec.add(para(text))
        if isinstance(sug, dict) and sug.get("rule"):
            sec.add(para("Rule: %s." % sug["rule"], "note"))
    sec.add(para(Raw("All of it: %s." % rep.raw_link("eigen", "suggested.json")), "note"))
