#!/usr/bin/env python3
"""The per-call cost of a right-hand side written in Python against the same one in
C++, measured in the same process, interleaved (bench/README.md, "Python RHS").

The model is linear2 (x' = a x + b z, z' = c x + d z), built in and as a Python twin
through quadmr.register_model, run by rk4 at the same step; both give the same
numbers (checked).  A third model, whose rhs only fills `out`, is the floor of the
binding (the GIL, the copies, the call).  Each time is the run's own wall time
(RunStats, set-up excluded), the median of REPS interleaved repetitions, divided by
the RHS calls.

    PYTHONPATH=build/python /usr/bin/python3 bench/python_overhead.py [--reps 5] [--json FILE]
"""

import argparse
import json
import statistics
import sys

import numpy as np

import quadmr

A, B, C, D = -20.0, 1.0, 1.0, -1.0


def twin(t, y, out):
    out[0] = A * y[0] + B * y[1]
    out[1] = C * y[0] + D * y[1]


def floor(t, y, out):
    out[0] = 0.0
    out[1] = 0.0


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--reps", type=int, default=5)
    p.add_argument("--h", type=float, default=0.001, help="rk4 step over [0, 5] (default 0.001)")
    p.add_argument("--json", help="also write the numbers here")
    args = p.parse_args()

    scenario = {"decay": {"t_final": 5.0, "output_dt": 0.01, "initial": [1.0, 1.0]}}
    quadmr.register_model("linear2-python", ["x", "z"], twin, partitions={"split": ["x"]},
                          scenarios=scenario)
    quadmr.register_model("floor-python", ["x", "z"], floor, scenarios=scenario)
    settings = dict(integrator={"name": "rk4", "h": args.h}, output_dt=0.01)
    models = ["linear2", "linear2-python", "floor-python"]
    times = {m: [] for m in models}
    calls = {}
    runs = {}
    for _ in range(args.reps):  # interleaved: the machine's load hits all three alike
        for m in models:
            r = quadmr.simulate(model=m, **settings)
            assert r.ok, r.message
            times[m].append(r.stats["wall_time_s"])
            calls[m] = r.stats["rhs_calls_full"]
            runs[m] = r
    same = np.array_equal(runs["linear2"].y, runs["linear2-python"].y)
    per_call = {m: statistics.median(times[m]) / calls[m] for m in models}
    overhead = per_call["linear2-python"] - per_call["linear2"]
    print(f"rk4 at h = {args.h} on [0, 5]: {calls['linear2']} RHS calls per run, median of "
          f"{args.reps} interleaved runs")
    print(f"  C++ rhs (linear2):            {1e9 * per_call['linear2']:10.1f} ns per call "
          f"(whole step included)")
    print(f"  Python rhs (twin of linear2): {1e9 * per_call['linear2-python']:10.1f} ns per call, "
          f"{per_call['linear2-python'] / per_call['linear2']:.0f}x")
    print(f"  Python rhs filling out only:  {1e9 * per_call['floor-python']:10.1f} ns per call "
          f"(the binding's floor)")
    print(f"  overhead of the Python rhs:   {1e9 * overhead:10.1f} ns per call; "
          f"same numbers as C++: {'yes (bit for bit)' if same else 'no'}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"h": args.h, "reps": args.reps, "rhs_calls": calls["linear2"],
                       "seconds_per_call": per_call, "overhead_seconds_per_call": overhead,
                       "bitwise_equal": bool(same)}, f, indent=2)
    return 0 if same or np.allclose(runs["linear2"].y, runs["linear2-python"].y, rtol=1e-14) else 1


if __name__ == "__main__":
    sys.exit(main())
