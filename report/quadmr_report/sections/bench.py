"""Section "Benchmarks": Google Benchmark JSON and the peers'."""

import glob
import json
import math
import os
import re
from collections import OrderedDict

import numpy as np

from ..common import natural_key, to_float
from ..loading import ResultProblem
from ..markup import details, Raw, fmt, html_table, para, tag
from ..plotting import subplots


GB_KEYS = {"name", "family_index", "per_family_instance_index", "run_name", "run_type", "repetitions",
           "repetition_index", "threads", "iterations", "real_time", "cpu_time", "time_unit",
           "aggregate_name", "aggregate_unit", "error_occurred", "error_message", "label"}
TO_US = {"ns": 1e-3, "us": 1.0, "ms": 1e3, "s": 1e6}


def time_us(entry):
    """An entry's time in microseconds, from Google Benchmark fields or a peer's own keys."""
    if "real_time" in entry:
        return to_float(entry["real_time"]) * TO_US.get(entry.get("time_unit", "ns"), math.nan)
    for key, scale in (("time_us", 1.0), ("time_ns", 1e-3), ("time_ms", 1e3), ("time_s", 1e6), ("wall_time_s", 1e6)):
        if key in entry:
            return to_float(entry[key]) * scale
    return math.nan


def benchmark_table(entries):
    """Name, CPU time and iterations of each benchmark, folded: the counters (a column each,
    thirty of them) stay in the linked JSON, not pasted on the page."""
    rows, classes = [], []
    for e in entries:
        failed = e.get("error_occurred")
        rows.append([e.get("name", ""), "%s %s" % (fmt(e.get("cpu_time")), e.get("time_unit", "")) if not failed else "",
                     fmt(e.get("iterations")), e.get("error_message", "failed") if failed else ""])
        classes.append("failed" if failed else None)
    return details("every benchmark's CPU time (%d rows; counters in the JSON file)" % len(entries),
                   html_table(["benchmark", "CPU time", "iterations", "error"], rows, row_classes=classes))


def peer_entries(obj):
    """The list of result records in a peer's JSON, whatever it is called."""
    if isinstance(obj, list):
        return [e for e in obj if isinstance(e, dict)]
    if isinstance(obj, dict):
        if isinstance(obj.get("benchmarks"), list):
            return peer_entries(obj["benchmarks"])
        for v in obj.values():
            if isinstance(v, list) and v and all(isinstance(e, dict) for e in v):
                return v
    return []


def bench_rows(entries):
    """One row per benchmark: the `min` aggregate over repetitions when the run has
    aggregates (bench/README.md: on a shared machine the least disturbed repetition),
    else its first plain row.  Keyed by run name."""
    rows = OrderedDict()
    for e in entries:
        name = e.get("run_name", e.get("name", ""))
        if e.get("aggregate_name") == "min":
            rows[name] = e
    for e in entries:
        name = e.get("run_name", e.get("name", ""))
        if name not in rows and e.get("run_type", "iteration") == "iteration":
            rows[name] = e
    return rows


def cpu_us(entry):
    """CPU time in µs (the bench measures CPU time; wall time measures the neighbours)."""
    if "cpu_time" in entry:
        return to_float(entry["cpu_time"]) * TO_US.get(entry.get("time_unit", "ns"), math.nan)
    return time_us(entry)


def peer_cpu_us(entry):
    for key, scale in (("time_s_min", 1e6), ("time_s", 1e6), ("time_us", 1.0), ("time_ms", 1e3)):
        if key in entry:
            return to_float(entry[key]) * scale
    return time_us(entry)


def bench_ratio_rows(rows, peers):
    """The side-by-side ratios of bench/README.md, recomputed from this run's JSON."""
    out = []

    def ratio(label, num, den, what):
        a, b = rows.get(num), rows.get(den)
        if a and b and not a.get("error_occurred") and not b.get("error_occurred"):
            out.append([label, "%s / %s" % (num, den), fmt(cpu_us(a) / cpu_us(b), 3), what])

    def counter(label, name, key, what):
        e = rows.get(name)
        if e and key in e:
            out.append([label, "%s: %s" % (name, key), fmt(to_float(e[key]), 3), what])

    counter("RK4 against its RHS-evaluation limit", "BM_Run/rk4_h0.001", "overhead_ratio",
            "1.0 = nothing but RHS evaluations; the target was <= 1.05")
    mr = [(n, e) for n, e in rows.items() if n.startswith("BM_Run/mr-euler") and "overhead_ratio" in e]
    if mr:
        o = [to_float(e["overhead_ratio"]) for _, e in mr]
        sp = [to_float(e.get("split_ratio", math.nan)) for _, e in mr]
        out.append(["multirate Euler against its limit (%d runs)" % len(mr), "BM_Run/mr-euler-*: overhead_ratio",
                    "%s–%s" % (fmt(min(o), 3), fmt(max(o), 3)),
                    "the limit charges a fast call its share of components; a split call costs more "
                    "(the figure on the right)"])
        if np.isfinite(sp).any():
            out.append(["the same, each call charged what its plain group call costs", "split_ratio",
                        "%s–%s" % (fmt(np.nanmin(sp), 3), fmt(np.nanmax(sp), 3)),
                        "the integrator's own overhead for interp; below 1 for backward and forward, whose "
                        "calls with the slow states held (SPEC 1.5) cost less than the plain group calls"])
    ratio("our RK4 against boost::odeint's", "BM_Run/rk4_h0.001", "BM_Peer/odeint_rk4_h0.001",
          "same RHS call and step, so the same accuracy; > 1 means ours is slower")
    for run in ("arkode-erk_rk4_h0.001", "arkode-mri_MIS_KW3_H0.004_m4", "cvode_1e-8"):
        ratio("SUNDIALS wrapper against raw C API: %s" % run.split("_")[0], "BM_Run/" + run,
              "BM_RawSundials/" + run, "same counts and final state; the target was within 5 %")
    ratio("SUNDIALS' dopri5 against odeint's (1e-8)", "BM_Run/arkode-erk_DORMAND_PRINCE_7_4_5_1e-8",
          "BM_Peer/odeint_dopri5_1e-8", "the same tolerance 1e-8, not the same error: different step controllers take different steps")
    ratio("Fig. 4's multirate run against RK4 h = 0.001", "BM_Run/mr-euler-forward_H0.004_m4",
          "BM_Run/rk4_h0.001", "the speed-up study's question at equal step, not equal accuracy (see Speed-up), here as min CPU time")
    odeint = rows.get("BM_Peer/odeint_dopri5_1e-8")
    for fname, obj in peers:
        for e in peer_entries(obj):
            name = str(e.get("name", e.get("method", "?")))
            if odeint and "matched" in name:
                out.append(["scipy %s at odeint dopri5's accuracy" % e.get("method", name),
                            "%s: %s / BM_Peer/odeint_dopri5_1e-8" % (fname, name),
                            fmt(peer_cpu_us(e) / cpu_us(odeint), 3),
                            "CPU time; global error %s against %s" % (fmt(to_float(e.get("global_error"))),
                                                                      fmt(to_float(odeint.get("global_error"))))])
    return out


def overhead_figure(rep, sec, rows):
    """Every whole run against its RHS-evaluation limit, and the split RHS's cost per group."""
    runs = [(n, e) for n, e in rows.items() if re.match(r"BM_(Run|Peer|RawSundials)/", n)
            and "overhead_ratio" in e and not e.get("error_occurred")]
    runs.sort(key=lambda r: natural_key(r[0].split("/", 1)[1]))
    rhs = [(n, e) for n, e in rows.items() if re.match(r"BM_Rhs(Held)?/(slow|fast)/", n)
           and "component_fraction" in e and "cost_fraction" in e]
    if runs or rhs:
        fig, axs = subplots(1, 2, w=5.6, h=max(3.6, 0.2 * len(runs) + 1.2))
        ax = axs[0][0]
        if runs:
            y = np.arange(len(runs))
            ax.barh(y - 0.2, [to_float(e["overhead_ratio"]) for _, e in runs], 0.4, color="#1f77b4",
                    label="overhead_ratio (limit: components / 12)")
            ax.barh(y + 0.2, [to_float(e.get("split_ratio", math.nan)) for _, e in runs], 0.4,
                    color="#ff7f0e", label="split_ratio (each call at its group's cost)")
            ax.axvline(1.0, color="k", ls="--", lw=1)
            ax.set_yticks(y, [n.split("/", 1)[1] + (" (peer)" if n.startswith("BM_Peer") else
                                                    " (raw C)" if n.startswith("BM_Raw") else "")
                              for n, _ in runs], fontsize=7)
            ax.invert_yaxis()
            ax.set_xscale("log")
            ax.set_xlabel("run time / RHS-evaluation limit (1 = the limit)")
            ax.grid(axis="x", alpha=0.3)
            ax.legend(fontsize="small", loc="lower left", bbox_to_anchor=(0.0, 1.0), frameon=False)
        ax = axs[0][1]
        if rhs:
            colors = {"slow": "#2ca02c", "fast": "#d62728"}
            for n, e in rhs:
                kind, group, part = n.split("/")
                held = kind == "BM_RhsHeld"
                x, yv = to_float(e["component_fraction"]), to_float(e["cost_fraction"])
                ax.plot(x, yv, "s" if held else "o", color=colors.get(group, "k"), mfc="none" if held else None)
                ax.annotate("%s %s%s" % (part, group, " held" if held else ""), (x, yv), fontsize=7,
                            xytext=(4, 2), textcoords="offset points")
            ax.plot([0, 1], [0, 1], "k--", lw=1, label="cost in proportion to components")
            ax.set_xlim(-0.05, 1.15)
            ax.set_ylim(0, 1.15)
            ax.set_xlabel("share of the 12 components the group evaluates")
            ax.set_ylabel("cost of the group call / full RHS")
            ax.set_title("the split RHS (BM_Rhs[Held]/slow|fast/<partition>)", fontsize="medium")
            ax.grid(alpha=0.3)
            ax.legend(fontsize="small", loc="lower right")
        else:
            ax.axis("off")
        sec.add(rep.figure(fig, "bench_overhead", "Left: every whole run against the RHS-evaluation limit "
                           "(log scale; dashed: the limit). Right: what one call of a partition's slow or fast "
                           "group costs against the share of components it evaluates (open squares: the same call with the "
                           "slow states held, SPEC 1.5, as mr-euler backward and forward make it); a point above the "
                           "diagonal costs more than its share of the components (the table above splits what the "
                           "integrator and the coupling add)."))


def runs_figure(rep, sec, rows, peers):
    """Whole runs, ours and the peers', by CPU time."""
    whole = [(n, cpu_us(e), "ours") for n, e in rows.items() if re.match(r"BM_(Run|RawSundials)/", n)]
    whole += [(n, cpu_us(e), "peer") for n, e in rows.items() if n.startswith("BM_Peer/")]
    whole += [("%s: %s" % (f, e.get("name", e.get("method", "?"))), peer_cpu_us(e), "peer")
              for f, obj in peers for e in peer_entries(obj)]
    whole = [(n, v, k) for n, v, k in whole if np.isfinite(v) and v > 0]
    if whole:
        # By name, not by time: the runs are at different accuracies, so a time order would rank
        # a coarse run above an accurate one.
        whole.sort(key=lambda r: natural_key(r[0]))
        fig, ax = subplots(w=7.0, h=0.2 * len(whole) + 1.2)
        ax = ax[0][0]
        ax.barh(range(len(whole)), [v for _, v, _ in whole],
                color=["#ff7f0e" if k == "peer" else "#1f77b4" for _, _, k in whole])
        ax.set_yticks(range(len(whole)), [n for n, _, _ in whole], fontsize=7)
        ax.invert_yaxis()
        ax.set_xscale("log")
        ax.set_xlabel("CPU time per run, t = 0 to 5 s [µs] (log)")
        ax.grid(axis="x", alpha=0.3)
        sec.add(rep.figure(fig, "bench_runs", "Whole runs by name, not ranked: ours (blue) and peers (orange: "
                           "boost::odeint, scipy solve_ivp). They run at different accuracies, so only the ratios "
                           "above, each at matched accuracy or the same step, compare two of them."))


MR_RUN = re.compile(r"^BM_Run/mr-euler-(backward|forward|interp)_H([0-9.]+)_m([0-9]+)$")


def component_bound_rows(rows, span=5.0):
    """Issue 27's table (bench/component_bound.py, bench/README.md): each multirate Euler
    run on `paper` against bound = N (Hold + slow + m fast group costs of this run;
    held groups for backward and forward, plain for interp) and limit = rhs_evals x
    BM_Rhs/full; the tanh share is N m (BM_RhsPart/tanh / 2) over the run's time."""
    def ns(name):
        e = rows.get(name)
        return cpu_us(e) * 1e3 if e and not e.get("error_occurred") else math.nan
    full, tanh = ns("BM_Rhs/full"), ns("BM_RhsPart/tanh") / 2.0
    held_fast, held_slow = ns("BM_RhsHeld/fast/paper"), ns("BM_RhsHeld/slow/paper")
    hold = ns("BM_RhsHold/paper") - held_fast
    out = []
    for name in sorted(rows, key=natural_key):
        m = MR_RUN.match(name)
        if not m or "rhs_evals" not in rows[name]:
            continue
        coupling, H, factor = m.group(1), float(m.group(2)), int(m.group(3))
        steps = round(span / H)
        if coupling == "interp":
            per_step = ns("BM_Rhs/slow/paper") + factor * ns("BM_Rhs/fast/paper")
        else:
            per_step = hold + held_slow + factor * held_fast
        time, bound = ns(name), steps * per_step
        limit = to_float(rows[name]["rhs_evals"]) * full
        out.append([name[len("BM_Run/"):], fmt(time / 1e3, 3), fmt(bound / 1e3, 3), fmt(time / bound, 3),
                    fmt(limit / 1e3, 3), fmt(time / limit, 3), fmt(bound / limit, 3),
                    fmt(steps * factor * tanh / time, 2)])
    return out


def part_bench(rep, sec):
    data = rep.results.json("bench", "bench.json")
    entries = data.get("benchmarks", []) if isinstance(data, dict) else []
    if not entries:
        raise ResultProblem("bench", "bench/bench.json has no benchmarks")
    peers = []
    for path in sorted(glob.glob(os.path.join(rep.results.path("bench"), "peers*.json"))):
        try:
            with open(path) as f:
                peers.append((os.path.basename(path), json.load(f)))
        except (OSError, ValueError) as exc:
            sec.problem("%s cannot be read (%s): rerun bench/run_bench.sh." % (path, exc))
    rows = bench_rows(entries)
    ctx = data.get("context", {}) if isinstance(data.get("context"), dict) else {}
    sec.add(para("One run of the suite on %s (%s CPUs, %s build, load average at start %s); every number "
                 "is CPU time, the fastest of the repetitions (Google Benchmark's min rows when present). "
                 "Ratios are of two benchmarks from this one run, measured side by side."
                 % (ctx.get("cpu", ctx.get("host_name", "?")), ctx.get("num_cpus", "?"),
                    ctx.get("build_type", ctx.get("library_build_type", "?")),
                    ", ".join(fmt(x, 2) for x in ctx.get("load_avg", [])) or "?")))

    ratios = bench_ratio_rows(rows, peers)
    rep.facts["bench_ratios"] = ratios
    if ratios:
        sec.add(tag("h3", "Side-by-side ratios"),
                html_table(["question", "benchmarks", "ratio", "note"], ratios))

    bound = component_bound_rows(rows)
    if bound:
        sec.add(tag("h3", "Multirate runs against their component bound"),
                para("bound = N macro steps x (Hold + one slow + m fast calls at their groups' costs in "
                     "this run); limit = rhs_evals x BM_Rhs/full (each call at its share of the "
                     "components). time/bound is what the integrator adds; bound/limit what the "
                     "partition's coupling adds: on paper every fast call needs a tanh (q's tilt "
                     "command reads the fast vx, vy), whose share of the run is the last column."),
                html_table(["run", "time (µs)", "bound (µs)", "time/bound", "limit (µs)", "time/limit",
                            "bound/limit", "tanh/time"], bound))

    overhead_figure(rep, sec, rows)
    runs_figure(rep, sec, rows, peers)

    chosen = list(rows.values())
    sec.add(tag("h3", "bench/bench.json, one row per benchmark (%s)" % (
        "min over repetitions" if any(e.get("aggregate_name") == "min" for e in chosen) else "as run")),
        benchmark_table(chosen))
    # Every repetition, the context and the peers' own files are linked, not pasted.
    sec.add(para(Raw("Every row (%d, with mean, median, stddev, cv) and the machine context: %s." % (
        len(entries), rep.raw_link("bench", "bench.json"))), "note"))
    for name, obj in peers:
        sec.add(tag("h3", "Peers: bench/%s" % name))
        ent = peer_entries(obj)
        if ent and any("real_time" in e for e in ent):
            sec.add(benchmark_table(ent))
        sec.add(para(Raw("The file: %s." % rep.raw_link("bench", name)), "note"))
    if not peers:
        sec.add(para("No bench/peers*.json: the scipy peer was not run (bench/run_bench.sh runs it).", "note"))
