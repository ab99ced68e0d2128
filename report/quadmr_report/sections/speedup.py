"""Section "Speed-up" (paper Fig. 4)."""

import numpy as np

from ..common import finite
from ..loading import find_key
from ..markup import details, fmt, html_table, json_html, pct
from ..plotting import subplots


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

    fig, ax = subplots(w=4.8, h=4.0)
    ax = ax[0][0]
    x = np.arange(len(stats))
    ax.bar(x, means, yerr=stds, capsize=8, color=["#999999" if "rk4" in m.lower() else "#1f77b4" for m, _ in stats])
    for xi, (_, v) in zip(x, stats):
        ax.plot(xi + np.linspace(-0.15, 0.15, len(v)), v, ".", color="k", alpha=0.5, ms=3)
    ax.set_xticks(x, [m for m, _ in stats])
    ax.set_ylabel("execution time [µs]")
    ax.grid(axis="y", alpha=0.3)
    if saving is not None:
        ax.set_title("saving %s %% (paper: %s %%)" % (fmt(saving, 3), fmt(p["saving_percent"])), fontsize="medium")
    sec.add(rep.figure(fig, "speedup_fig4", "Fig. 4: mean execution time with ±1 std error bars "
                       "(dots: individual runs)."))
    sec.add(html_table(["method", "runs", "mean [µs]", "std [µs]", "min [µs]", "median [µs]"],
                       [[m, len(v), fmt(mu), fmt(sd), fmt(v.min()), fmt(np.median(v))]
                        for (m, v), mu, sd in zip(stats, means, stds)]))

    e_pos = find_key(summary, ("e_pos", "e_pos_paper", "e_pos_multirate"))
    rows = [["saving in execution time", "%s %%" % fmt(p["saving_percent"]),
             "%s %%" % fmt(saving, 3) if saving is not None else "–", how],
            ["e_pos of the multirate run", "< %s" % pct(p["e_pos_below"], 0),
             pct(e_pos) if e_pos is not None else "–", "summary.json"]]
    sec.add(html_table(["quantity", "paper", "ours", "source"], rows))
    if summary:
        sec.add(details("speedup/summary.json", json_html(summary)))
    rep.facts["speedup"] = (saving, e_pos)
