"""A cost model per macro step (issue 12, point 9), checked against the speed-up study.

In units of one full RHS evaluation, from the benchmark's group costs (bench.json, the
`min` rows, one run):

    RK4, per step of h:                  4 c_full
    multirate Euler, per macro step H:   c_slow + m c_fast                  (plain calls)
                                         c_hold + c_slow' + m c_fast'       (slow states held)

c_slow, c_fast: BM_Rhs/slow|fast/<partition>; c_fast', c_slow': the same calls through the
model's held-slow evaluator (BM_RhsHeld/...), c_hold: one Hold (BM_RhsHold/<partition>,
which times a Hold and one fast call, less BM_RhsHeld/fast/<partition>).
Forward and backward hold once per macro step (SPEC 1.5); the component count charges a
group its share of the 12 components instead.  The model leaves out the integrator's own
work (vector updates, the admissibility check), so the measured time should sit a little
above it; how far is the check.
"""

import math

from ..common import to_float
from ..markup import fmt, html_table, para, tag


def cpu_ns(entry):
    scale = {"ns": 1.0, "us": 1e3, "ms": 1e6, "s": 1e9}.get(entry.get("time_unit", "ns"), math.nan)
    return to_float(entry.get("cpu_time")) * scale


def group_costs(rows, partition):
    """Each group's cost over the full RHS, from the bench rows (run name -> entry); None
    where a row is missing.  Keys: full_ns, slow, fast, slow_held, fast_held, hold."""
    full = rows.get("BM_Rhs/full")
    if not full or not math.isfinite(cpu_ns(full)) or cpu_ns(full) <= 0:
        return None
    full_ns = cpu_ns(full)
    names = {"slow": "BM_Rhs/slow/%s", "fast": "BM_Rhs/fast/%s", "slow_held": "BM_RhsHeld/slow/%s",
             "fast_held": "BM_RhsHeld/fast/%s", "hold": "BM_RhsHold/%s"}
    out = {"full_ns": full_ns}
    for key, pattern in names.items():
        e = rows.get(pattern % partition)
        out[key] = cpu_ns(e) / full_ns if e and not e.get("error_occurred") else None
    # BM_RhsHold times a Hold and one fast call (the call carries the chain).
    if out["hold"] is not None and out["fast_held"] is not None:
        out["hold"] -= out["fast_held"]
    return out


def per_macro_step(c, m, held):
    """Full-RHS equivalents one macro step costs, or None without the needed rows."""
    parts = (c["hold"], c["slow_held"], c["fast_held"]) if held else (0.0, c["slow"], c["fast"])
    if any(p is None for p in parts):
        return None
    return parts[0] + parts[1] + m * parts[2]


def component_share(n_slow, n_fast, m, dim=12):
    return (n_slow + m * n_fast) / float(dim)


def predictions(c, m, n_slow, n_fast, rk4_steps_per_macro):
    """(label, cost per macro step, predicted saving against RK4 in %) for each model line."""
    rk4 = 4.0 * rk4_steps_per_macro
    lines = [("component count (the limit)", component_share(n_slow, n_fast, m))]
    for label, held in (("plain group calls", False), ("slow states held (SPEC 1.5)", True)):
        v = per_macro_step(c, m, held)
        if v is not None:
            lines.append((label, v))
    return [(label, v, 100.0 * (1.0 - v / rk4)) for label, v in lines]


def part_cost_model(rep, sec, summary, bench_rows):
    """The table and one sentence: the model's savings beside the measured one."""
    cfg = summary.get("configuration") if isinstance(summary.get("configuration"), dict) else {}
    partition, m = cfg.get("partition", "paper"), int(to_float(cfg.get("m", 4)))
    h = to_float(cfg.get("h"))
    c = group_costs(bench_rows, partition) if bench_rows else None
    measured = to_float(summary.get("saving_percent"))
    methods = summary.get("methods") if isinstance(summary.get("methods"), dict) else {}
    mr = methods.get(summary.get("multirate", ""), {})
    n_slow, n_fast = to_float(mr.get("rhs_components_slow")), to_float(mr.get("rhs_components_fast"))
    if c is None or not (n_slow > 0 and n_fast > 0) or not m:
        sec.add(para("No cost model: it needs bench/bench.json's group costs (BM_Rhs/slow|fast/%s, "
                     "BM_RhsHeld/..., BM_RhsHold/...) and the speed-up study's component counts." % partition,
                     "note"))
        return None
    # Macro steps from RK4's count (4 full evaluations per step of h = H/m), components
    # per call from the multirate run's own counts.
    base = methods.get(summary.get("baseline", ""), {})
    rk4_steps = to_float(base.get("rhs_components")) / 48.0
    if not rk4_steps > 0:
        sec.add(para("No cost model: speedup/summary.json has no RK4 component count.", "note"))
        return None
    macro_steps = rk4_steps / m
    slow_per_call, fast_per_call = n_slow / macro_steps, n_fast / (macro_steps * m)
    lines = predictions(c, m, slow_per_call, fast_per_call, m)  # RK4 at h = H/m: m steps per macro step
    rows = [[label, fmt(v, 3), "%s %%" % fmt(s, 3)] for label, v, s in lines]
    rows.append(["measured (speed-up study, mean wall times)", "", "%s %%" % fmt(measured, 3)])
    bench_saving = bench_run_saving(bench_rows, h, m)
    if bench_saving is not None:
        rows.append(["measured (bench, min CPU time, the same run pair)", "", "%s %%" % fmt(bench_saving, 3)])
    sec.add(tag("h3", "Cost model per macro step"),
            para("Per macro step of H = %s s: one slow call and m = %d fast calls against RK4's %d steps of "
                 "h = %s s, 4 full evaluations each (%d in all). Group costs in full-RHS units from "
                 "bench/bench.json (one full RHS = %s ns): slow %s, fast %s; with the slow states held "
                 "hold %s, slow %s, fast %s." % (
                     fmt(h * m if math.isfinite(h) else None, 3), m, m, fmt(h, 3), 4 * m, fmt(c["full_ns"], 3),
                     fmt(c["slow"], 2), fmt(c["fast"], 2), fmt(c["hold"], 2), fmt(c["slow_held"], 2),
                     fmt(c["fast_held"], 2))),
            html_table(["model", "full RHS per macro step", "predicted saving against RK4"], rows))
    sec.add(html_table(["group of `%s`" % partition, "share of the components", "cost / full RHS, plain call",
                        "cost / full RHS, slow states held"],
                       [["slow", fmt(slow_per_call / 12.0, 3), fmt(c["slow"], 2), fmt(c["slow_held"], 2)],
                        ["fast", fmt(fast_per_call / 12.0, 3), fmt(c["fast"], 2), fmt(c["fast_held"], 2)],
                        ["one Hold (per macro step)", "", "", fmt(c["hold"], 2)]]))
    targets(sec, bench_rows, c, h, m, lines[0][1], fast_per_call / 12.0, partition)
    best = lines[-1]
    got = [(what, v) for what, v in (("the speed-up study", measured), ("the bench", bench_saving))
           if v is not None and math.isfinite(v)]
    if got:
        above = [v > best[2] for _, v in got]
        # Said as the numbers show it: why a measurement differs from the model is not measured.
        why = ("both below the model's saving" if not any(above) else "both above the model's saving"
               if all(above) else "the two measurements on either side of the model's saving")
        sec.add(para("The model with the group costs as measured (%s) predicts a saving of %s %% at equal step; "
                     "measured: %s (%s); the component count bounds it at %s %%." % (
                         best[0], fmt(best[2], 3),
                         ", ".join("%s %s %%" % (what, fmt(v, 3)) for what, v in got), why, fmt(lines[0][2], 3))))
    return lines


def bench_run_saving(rows, h, m):
    """1 - (multirate run / RK4 run) in %, from the bench's Fig. 4 pair, or None."""
    if not rows or not math.isfinite(h):
        return None
    mr = rows.get("BM_Run/mr-euler-forward_H%s_m%d" % (fmt(h * m, 3), m))
    rk4 = rows.get("BM_Run/rk4_h%s" % fmt(h, 3))
    if not mr or not rk4 or mr.get("error_occurred") or rk4.get("error_occurred"):
        return None
    return 100.0 * (1.0 - cpu_ns(mr) / cpu_ns(rk4))



def targets(sec, rows, c, h, m, limit_per_macro, fast_share, partition):
    """Issue 14's bench targets on the Fig. 4 pair: met, or by how much missed and why."""
    mr = rows.get("BM_Run/mr-euler-forward_H%s_m%d" % (fmt(h * m, 3), m)) if rows else None
    rk4 = rows.get("BM_Run/rk4_h%s" % fmt(h, 3)) if rows else None
    if not mr or not rk4 or not math.isfinite(h):
        return
    macro_steps = 5.0 / (h * m)  # scenario step, t = 0 to 5
    ratio = cpu_ns(mr) / (macro_steps * limit_per_macro * c["full_ns"])
    saving = 100.0 * (1.0 - cpu_ns(mr) / cpu_ns(rk4))
    parts = ["the Fig. 4 run costs %s× its component limit (target <= 1.3: %s)" % (
                 fmt(ratio, 3), "met" if ratio <= 1.3 else "missed by %s" % fmt(ratio - 1.3, 2)),
             "its saving against RK4 is %s %% (target >= 80 %%: %s)" % (
                 fmt(saving, 3), "met" if saving >= 80 else "missed by %s points" % fmt(80 - saving, 2))]
    text = "Our bench targets, from the same bench run: " + "; ".join(parts) + "."
    if ratio > 1.3 and c.get("fast_held") is not None:
        text += (" What keeps it above: a fast call still costs %s of a full RHS with the slow states held, "
                 "against its share %s: what is left in it depends on fast states%s." % (
                     fmt(c["fast_held"], 2), fmt(fast_share, 3),
                     " (q's tilt command reads vx and vy: a tanh per call)" if partition == "paper" else ""))
    sec.add(para(text))
