#!/usr/bin/python3
"""Compare two results folders (`quadmr study ... --out A` and `--out B`) value by value,
leaving out what is measured time and not computed: timing columns and keys (time_us*,
wall_time*, *_seconds, tick_us*, ...), provenance (build, date, git hash, machine), and in
the files whose rows are chosen by a timing (a Pareto front by time, a cheapest-by-time
row) the rows whose cost measure is a time.

    /usr/bin/python3 report/compare_results.py A B [--rtol 0] [--atol 0]

Exit 0 when equal, 1 with one line per difference (file, row, column, both values),
2 on bad arguments.  Numbers are compared exactly by default (the studies are
deterministic); --rtol allows a relative tolerance and --atol an absolute one
(|a - b| <= atol + rtol max(|a|, |b|): states that pass near zero, as the distributed
swarm's adaptive runs against the serial ones).  Used to check that a refactor
writes the same files with the same values (issue 11) and, later, that a study split
over MPI ranks writes what the serial run writes (SPEC 6.4).
"""

import argparse
import csv
import json
import math
import os
import re
import sys

# Column or key names that hold a measured time (or something derived from one).
# A saving is a timing unless it is counted in RHS evaluations (saving_percent_rhs).
# Peak memory (rss) and a set-up time in seconds (setup_s, ms_per_vehicle) are measured
# on the process too: a study split over MPI ranks measures them on another process.
# A step interpolated at equal accuracy (speedup's rk4_h_interpolated) is chosen by one
# too: it lies between the two runs that bracket the error on the lower envelope by
# time (SPEC 3), and which runs make that envelope depends on the timings.
TIMING = re.compile(r"(^|_)(time|wall|seconds|tick|cpu|rss|ms)(_|$)|(^|_)us(_|$)|^setup_s$"
                    r"|^saving_percent(?!.*_rhs$)|_h_interpolated(_global)?$")
# Keys of meta.json that describe the build and the machine, not the results.
PROVENANCE = {"build", "date", "git_hash", "machine", "hostname", "threads_used", "mpi_ranks"}
# Files whose rows are selected by a measured time: rows with a time cost measure
# (work-precision's Pareto front, crossover's bands and crossovers, scale's precision
# bands and verdicts, advise's ranking, the report's target table).
TIME_COST = re.compile(r"time")
TIME_SELECTED = {name: ("cost_measure", TIME_COST)
                 for name in ("pareto.csv", "bands.csv", "crossover.csv", "precision_bands.csv",
                              "precision_verdicts.csv", "advice.csv", "targets.csv")}
# JSON keys whose value a measured time chose (crossover's headline is stated in wall
# time, table2's fastest case within the threshold); JSON list items with a time cost
# measure are left out as the CSV rows are.
TIME_SENTENCES = {"headline", "fastest_within_threshold"}


def is_timing(name):
    return bool(TIMING.search(name))


def same_number(a, b, rtol, atol=0.0):
    try:
        x, y = float(a), float(b)
    except ValueError:
        return a == b
    if math.isnan(x) or math.isnan(y):
        return math.isnan(x) and math.isnan(y)
    return x == y or abs(x - y) <= atol + rtol * max(abs(x), abs(y))


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return (rows[0], rows[1:]) if rows else ([], [])


def drop_time_selected(name, header, rows):
    rule = TIME_SELECTED.get(name)
    if not rule or rule[0] not in header:
        return rows
    col = header.index(rule[0])
    return [r for r in rows if not rule[1].search(r[col])]


def drop_time_items(items):
    return [x for x in items
            if not (isinstance(x, dict) and TIME_COST.search(str(x.get("cost_measure", ""))))]


def compare_csv(rel, path_a, path_b, rtol, atol=0.0):
    head_a, rows_a = read_csv(path_a)
    head_b, rows_b = read_csv(path_b)
    if head_a != head_b:
        return [f"{rel}: header differs: {head_a} vs {head_b}"]
    name = os.path.basename(rel)
    rows_a = drop_time_selected(name, head_a, rows_a)
    rows_b = drop_time_selected(name, head_b, rows_b)
    if len(rows_a) != len(rows_b):
        return [f"{rel}: {len(rows_a)} rows vs {len(rows_b)}"]
    out = []
    kept = [i for i, h in enumerate(head_a) if not is_timing(h)]
    for n, (ra, rb) in enumerate(zip(rows_a, rows_b), start=2):
        for i in kept:
            if not same_number(ra[i], rb[i], rtol, atol):
                out.append(f"{rel}: line {n}, column {head_a[i]}: {ra[i]} vs {rb[i]}")
    return out


def compare_json(rel, a, b, rtol, where=""):
    if isinstance(a, dict) and isinstance(b, dict):
        out = []
        for k in sorted(set(a) | set(b)):
            if k in PROVENANCE or is_timing(k) or k in TIME_SENTENCES:
                continue
            if k not in a or k not in b:
                out.append(f"{rel}: {where}/{k} only in {'B' if k not in a else 'A'}")
            else:
                out += compare_json(rel, a[k], b[k], rtol, f"{where}/{k}")
        return out
    if isinstance(a, list) and isinstance(b, list):
        a, b = drop_time_items(a), drop_time_items(b)
        if len(a) != len(b):
            return [f"{rel}: {where}: {len(a)} items vs {len(b)}"]
        return [d for i, (x, y) in enumerate(zip(a, b))
                for d in compare_json(rel, x, y, rtol, f"{where}[{i}]")]
    if isinstance(a, (int, float)) and isinstance(b, (int, float)) and not isinstance(a, bool):
        return [] if same_number(a, b, rtol) else [f"{rel}: {where}: {a} vs {b}"]
    return [] if a == b else [f"{rel}: {where}: {a!r} vs {b!r}"]


def result_files(root):
    found = set()
    for d, _, files in os.walk(root):
        for f in files:
            if f.endswith((".csv", ".json")):
                found.add(os.path.relpath(os.path.join(d, f), root))
    return found


def compare_folders(a, b, rtol=0.0, atol=0.0):
    files_a, files_b = result_files(a), result_files(b)
    out = [f"{f}: only in {'A' if f in files_a else 'B'}" for f in sorted(files_a ^ files_b)]
    for rel in sorted(files_a & files_b):
        pa, pb = os.path.join(a, rel), os.path.join(b, rel)
        if rel.endswith(".csv"):
            out += compare_csv(rel, pa, pb, rtol, atol)
        else:
            with open(pa) as fa, open(pb) as fb:
                out += compare_json(rel, json.load(fa), json.load(fb), rtol)
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("a")
    parser.add_argument("b")
    parser.add_argument("--rtol", type=float, default=0.0)
    parser.add_argument("--atol", type=float, default=0.0)
    args = parser.parse_args(argv)
    for d in (args.a, args.b):
        if not os.path.isdir(d):
            print(f"compare_results: not a results folder: {d}", file=sys.stderr)
            return 2
    diffs = compare_folders(args.a, args.b, args.rtol, args.atol)
    for d in diffs:
        print(d)
    n = len(result_files(args.a) | result_files(args.b))
    print(f"compare_results: {n} files, {len(diffs)} differences", file=sys.stderr)
    return 1 if diffs else 0


if __name__ == "__main__":
    sys.exit(main())
