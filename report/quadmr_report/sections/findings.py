"""Section "What we found": the answers, each generated from another section's numbers."""

from ..markup import Raw, esc, fmt, para, pct
from ..sections.work_precision import wp_base


def band_runs(record):
    """[(first exponent, last exponent, winner label, method)] merging consecutive decades
    with the same winner."""
    out = []
    for k, label, method in record:
        if out and out[-1][2] == label:
            out[-1][1] = k
        else:
            out.append([k, k, label, method])
    return out


def part_findings(rep, sec):
    """The answers a reader comes for, each generated from a number another section
    computed; a study that did not run leaves its line out and says so."""
    f, items, absent = rep.facts, [], []
    wp = f.get("wp_cheapest", {})
    for scen, record in wp.items():
        if not record:
            continue
        runs = band_runs(record)
        mr = sum(1 for _, _, m in record if wp_base(m).startswith(("mr-euler", "arkode-mri")))
        bands = "; ".join("error ≤ 1e%d%s: %s" % (a, "" if a == b else " to ≤ 1e%d" % b, label) for a, b, label, _ in runs)
        items.append("Cheapest integrator by wall time (work-precision, scenario %s): %s. A multirate "
                     "method is the cheapest in %d of %d accuracy decades." % (scen, bands, mr, len(record)))
    if not wp:
        absent.append("work-precision")
    if "suggested" in f:
        items.append("The eigen-analysis puts {%s} in the fast group (the paper: {%s})."
                     % (", ".join(f["suggested"]), ", ".join(rep.paper["partition"]["fast"])))
    else:
        absent.append("eigen")
    for key in ("claim_hmax", "claim_region"):
        if key in f:
            items.append(f[key][2])
    if "claim_hmax" not in f:
        absent.append("stability")
    if "speedup" in f:
        saving, e_pos = f["speedup"]
        items.append("Fig. 4's multirate run saves %s %% of RK4's time (paper: 82 %%) at e_pos %s."
                     % (fmt(saving, 3), pct(e_pos) if e_pos is not None else "–"))
    best = f.get("control_best")
    if "control_rmse" in f:
        items.append("Control: the multirate predictor at %s lowers the x error's RMSE by %s %% and its IAE by "
                     "%s %% (paper: 12.27 %% and 19.35 %% at Δt_m = 0.15 s)."
                     % (best, fmt(f["control_rmse"][0], 3), fmt(f.get("control_iae", (None,))[0], 3)))
    else:
        absent.append("control")
    for row in f.get("bench_ratios", [])[:3]:
        items.append("Benchmark: %s: %s (%s)." % (row[0], row[2], row[1]))
    if "bench_ratios" not in f:
        absent.append("bench")
    if items:
        sec.add(Raw("<ul>%s</ul>" % "".join("<li>%s</li>" % esc(i) for i in items)))
    if absent:
        sec.add(para("Not summarised (no results): %s." % ", ".join(absent), "note"))
