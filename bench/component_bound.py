#!/usr/bin/python3
"""The component-bound table of issue 27 (bench/README.md), from one bench.json.

For each multirate Euler run on `paper` (H, m; N = 5 / H macro steps):

  bound   = N x (Hold + one slow call + m fast calls), each at its group's cost in this
            run's bench (BM_RhsHeld/* and BM_RhsHold for backward and forward, which
            call through the held-slow evaluator; BM_Rhs/slow|fast/paper for interp)
  limit   = rhs_evals x BM_Rhs/full (the component count: 8/12 + m 4/12 of a full
            RHS per macro step)
  time / limit  the issue's ratio (overhead_ratio against the calibrated RHS)
  time / bound  what the integrator adds to its RHS calls
  bound / limit what the partition's coupling adds: groups that cost more than their
            share of the components (on `paper` every fast call needs theta_d's tanh,
            as q's tilt command reads the fast vx, vy)
  tanh          N x m x one tanh (BM_RhsPart/tanh / 2), as a share of the time

and the RK4 loops: ours and odeint's runge_kutta4 on the same RHS against 20,000 x
BM_Rhs/full, in the same run.  Every time is CPU time of the `min` aggregate (the least
disturbed repetition) where the run has repetitions.

    bench/component_bound.py results/bench/bench.json [--json OUT]
"""
import argparse
import json
import math
import re
import sys

SPAN = 5.0


def rows_by_name(doc):
    rows = {}
    for e in doc.get("benchmarks", []):
        if e.get("aggregate_name") == "min":
            rows[e.get("run_name", e["name"])] = e
    for e in doc.get("benchmarks", []):
        name = e.get("run_name", e["name"])
        if name not in rows and e.get("run_type", "iteration") == "iteration":
            rows[name] = e
    return rows


def ns(rows, name):
    e = rows.get(name)
    if e is None or e.get("error_occurred"):
        return math.nan
    scale = {"ns": 1.0, "us": 1e3, "ms": 1e6, "s": 1e9}[e.get("time_unit", "ns")]
    return float(e["cpu_time"]) * scale


def table(doc):
    rows = rows_by_name(doc)
    full = ns(rows, "BM_Rhs/full")
    harness = ns(rows, "BM_Rhs/harness_call")
    tanh = ns(rows, "BM_RhsPart/tanh") / 2.0
    held_fast = ns(rows, "BM_RhsHeld/fast/paper")
    held_slow = ns(rows, "BM_RhsHeld/slow/paper")
    hold = ns(rows, "BM_RhsHold/paper") - held_fast
    plain_fast = ns(rows, "BM_Rhs/fast/paper")
    plain_slow = ns(rows, "BM_Rhs/slow/paper")
    out = {"full_rhs_ns": full, "harness_call_ns": harness, "tanh_ns": tanh,
           "groups_ns": {"held_slow": held_slow, "held_fast": held_fast, "hold": hold,
                         "plain_slow": plain_slow, "plain_fast": plain_fast},
           "multirate": [], "rk4": []}
    pattern = re.compile(r"^BM_Run/(mr-euler-(backward|forward|interp))_H([0-9.]+)_m([0-9]+)$")
    for name in sorted(rows):
        m = pattern.match(name)
        if not m:
            continue
        strategy, coupling, H, factor = m.group(1), m.group(2), float(m.group(3)), int(m.group(4))
        steps = round(SPAN / H)
        held = coupling != "interp"
        slow, fast = (held_slow, held_fast) if held else (plain_slow, plain_fast)
        per_step = (hold if held else 0.0) + slow + factor * fast
        bound = steps * per_step
        time = ns(rows, name)
        limit = float(rows[name]["rhs_evals"]) * full
        out["multirate"].append({
            "run": name[len("BM_Run/"):], "strategy": strategy, "H": H, "m": factor,
            "steps": steps, "time_ns": time, "bound_ns": bound, "limit_ns": limit,
            "time_over_bound": time / bound, "bound_over_limit": bound / limit,
            "time_over_limit": time / limit,
            "tanh_share_of_time": steps * factor * tanh / time,
            "held": held})
    for name in ("BM_Run/rk4_h0.001", "BM_Peer/odeint_rk4_h0.001", "BM_Peer/odeint_rk4_array_h0.001"):
        if name in rows:
            t = ns(rows, name)
            out["rk4"].append({"run": name, "time_ns": t, "over_rhs_limit": t / (20000 * full)})
    ours = ns(rows, "BM_Run/rk4_h0.001")
    peer = ns(rows, "BM_Peer/odeint_rk4_h0.001")
    out["rk4_over_odeint"] = ours / peer
    return out


def fmt_time(t_ns):
    if not math.isfinite(t_ns):
        return "nan"
    if t_ns >= 1e6:
        return "%.3f ms" % (t_ns / 1e6)
    if t_ns >= 1e3:
        return "%.1f us" % (t_ns / 1e3)
    return "%.1f ns" % t_ns


def print_table(t, out=sys.stdout):
    g = t["groups_ns"]
    print("Component bound (issue 27; CPU time, min rows; BM_Rhs/full = %.1f ns, harness call %.1f ns,"
          " one tanh %.1f ns)" % (t["full_rhs_ns"], t["harness_call_ns"], t["tanh_ns"]), file=out)
    print("groups on paper: held slow %.1f, held fast %.1f, Hold %.1f; plain slow %.1f, plain fast %.1f ns"
          % (g["held_slow"], g["held_fast"], g["hold"], g["plain_slow"], g["plain_fast"]), file=out)
    head = ("run", "time", "bound", "time/bound", "limit", "time/limit", "bound/limit", "tanh/time")
    print("| %s |" % " | ".join(head), file=out)
    print("|---|" + "---:|" * (len(head) - 1), file=out)
    for r in t["multirate"]:
        print("| %s | %s | %s | %.2f | %s | %.2f | %.2f | %.2f |" % (
            r["run"], fmt_time(r["time_ns"]), fmt_time(r["bound_ns"]), r["time_over_bound"],
            fmt_time(r["limit_ns"]), r["time_over_limit"], r["bound_over_limit"],
            r["tanh_share_of_time"]), file=out)
    print("RK4 loops against 20,000 x BM_Rhs/full:", file=out)
    for r in t["rk4"]:
        print("  %-36s %s  %.3f" % (r["run"], fmt_time(r["time_ns"]), r["over_rhs_limit"]), file=out)
    print("  ours / odeint runge_kutta4: %.3f" % t["rk4_over_odeint"], file=out)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("bench_json")
    ap.add_argument("--json", help="also write the table as JSON here")
    args = ap.parse_args()
    with open(args.bench_json) as f:
        t = table(json.load(f))
    print_table(t)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(t, f, indent=1)


if __name__ == "__main__":
    main()
