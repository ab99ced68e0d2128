"""A synthetic results folder with SPEC 6.3's columns, for the report's tests.

SPEC 6.3's columns where SPEC gives them, plausible ones where it does not
(partitions.csv, mae.csv, trajectory.csv, region.csv, ...).  Each writer is one study's
folder, so a test can rewrite one study and keep the rest.
"""
import json
import math
import os
import csv

import numpy as np

from quadmr_report.common import RUN, STATES

STRATEGIES = ("interp", "forward", "backward")

def write_csv(path, header, rows):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        w.writerows(rows)


def write_json(path, obj):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        json.dump(obj, f)


def write_meta(root):
    """meta.json of every study but bench, with the keys the overview reads."""
    for study in RUN:
        if study != "bench":
            write_json(os.path.join(root, study, "meta.json"),
                       {"configuration": {"scenario": "step", "quick": True}, "git": "abc123",
                        "cpu": "Synthetic CPU", "date": "2024-01-01", "wall_time_s": 1.5})


def write_eigen(root):
    """A fixed 12-mode spectrum scaled slightly along t = 0..5, random participation."""
    rng = np.random.default_rng(2)
    spectrum = [(-14, 0), (-7, 3.6), (-7, -3.6), (-5.2, 2), (-5.2, -2), (-5.8, 0),
                (-1.9, 0), (-1.5, 0.5), (-1.5, -0.5), (-1.2, 0), (-1.0, 0), (-0.8, 0)]
    times = [0, 1, 2, 3, 4, 5]
    write_csv(os.path.join(root, "eigen", "eigenvalues.csv"), ["t", "index", "re", "im"],
              [[t, i, re * (1 + 0.02 * t), im] for t in times for i, (re, im) in enumerate(spectrum)])
    write_csv(os.path.join(root, "eigen", "participation.csv"), ["t", "mode", "state", "factor"],
              [[t, m, s, rng.random()] for t in times for m in range(12) for s in STATES])
    write_csv(os.path.join(root, "eigen", "partitions.csv"),
              ["partition", "fast", "coupling_sf", "coupling_fs", "gap", "saving_percent"],
              [["paper", "vx vy q r", 0.3, 0.2, 3.3, 55], ["rates", "p q r", 0.5, 0.4, 2.1, 60],
               ["suggested", "p q r vx vy", 0.2, 0.1, 3.5, 50]])
    write_json(os.path.join(root, "eigen", "suggested.json"),
               {"fast": ["vx", "vy", "q", "r"], "reasons": ["largest participation in the fast modes"]})


def write_table2(root):
    """Table 2 with e_pos = 2 H / m, so every error is known in closed form; the wide H set
    with failures above 0.19; single-rate rows at each case's e_pos."""
    rows, search, single, bracket = [], [], [], []
    for s, H in zip(STRATEGIES, (0.04, 0.1, 0.04)):
        for h, m in ((H, 2), (H, 4), (H / 2, 2), (H / 2, 4)):
            e = 2.0 * h / m
            # Full-RHS equivalents: one full RHS per slow step and m fast substeps of a third of the state.
            rows.append([s, h, m, e, e * 1.1, 300 * 0.04 / h, 5.0, 10, int(5 / h) * 8, int(5 / h) * 4 * m,
                         int(5 / h * (1 + m / 3))])
            case = len(rows)
            for method, hh, cost in (("euler", h / 20, 900 * h), ("rk4", h, 40 * 0.04 / h)):
                single.append([case, s, h, m, e, method, hh, e * 0.9, e * 0.9, cost, cost * 0.95, 3, 1000, "ok",
                               (1 if method == "euler" else 4) * 5 / hh])
            # euler's next larger grid step, above the case's e_pos (error 1.1 e at 0.8 of the cost):
            # interpolated at e, euler costs 900 h * 0.8^(log(1/0.9)/log(1.1/0.9)) ~ 0.89 x 900 h.
            bracket.append([case, "euler", h / 19, e * 1.1, 900 * h * 0.8, 900 * h * 0.78, 3, "ok"])
        for hset, hs in (("paper", (0.1, 0.05, 0.04, 0.02, 0.01)), ("wide", (0.5, 0.2, 0.19, 0.15, 0.11, 0.1, 0.05))):
            for h in hs:
                bad = h >= 0.2
                search.append([s, hset, h, 2, "inf" if bad else h, "inf" if bad else h * 1.1,
                               int(h == H and hset == "paper"), "failed" if bad else "ok",
                               "singular attitude" if bad else ""])
    write_csv(os.path.join(root, "table2", "table2.csv"),
              ["strategy", "H", "m", "e_pos_paper", "e_pos_exact", "time_us_mean", "time_us_std", "runs",
               "rhs_slow", "rhs_fast", "rhs_full_equivalents"], rows)
    write_csv(os.path.join(root, "table2", "search.csv"),
              ["strategy", "set", "H", "m", "e_pos_paper", "e_pos_exact", "chosen", "status", "reason"], search)
    write_csv(os.path.join(root, "table2", "single_rate.csv"),
              ["case", "strategy", "H", "m", "target_e_pos", "method", "h", "e_pos_paper", "e_pos_exact",
               "time_us_median", "time_us_min", "runs", "rhs_evals", "status", "rhs_full_equivalents"], single)
    write_csv(os.path.join(root, "table2", "single_rate_bracket.csv"),
              ["case", "method", "h", "e_pos_paper", "time_us_median", "time_us_min", "runs", "status"], bracket)


def write_worst_variable(root):
    """MAE growing with the state index (r worst) and r's trajectory."""
    t = np.linspace(0, 5, 101)
    write_csv(os.path.join(root, "worst-variable", "mae.csv"), ["state", "mae"],
              [[s, 0.001 * (i + 1)] for i, s in enumerate(STATES)])
    write_csv(os.path.join(root, "worst-variable", "trajectory.csv"), ["t", "state", "rk4", "mr-euler-forward"],
              [[ti, "r", math.exp(-ti) * math.sin(3 * ti), math.exp(-ti) * math.sin(3 * ti + 0.05)] for ti in t])


def write_speedup(root):
    """20 runs each of rk4 (~1000 us) and mr-euler-forward (~300 us)."""
    rng = np.random.default_rng(5)
    write_csv(os.path.join(root, "speedup", "runs.csv"), ["method", "run", "time_us"],
              [[m, r, base + rng.normal(0, base * 0.05)] for m, base in (("rk4", 1000), ("mr-euler-forward", 300))
               for r in range(20)])
    write_json(os.path.join(root, "speedup", "summary.json"), {
        "saving_percent": 70.0, "e_pos_paper": 7.4e-4, "e_pos_rk4_exact": 1.4e-11, "multirate": "mr-euler-forward",
        "configuration": {"h": 0.002, "H": 0.008, "m": 4, "partition": "paper"},
        "baseline": "rk4", "methods": {"rk4": {"mean_us": 1000.0, "rhs_components": 120000},
                                       "mr-euler-forward": {"mean_us": 300.0, "rhs_components_slow": 5000,
                                                            "rhs_components_fast": 10000}},
        "saving_percent_equal_accuracy": -140.0,
        "equal_accuracy": {"metric": "e_pos", "mr_error": 7.4e-4, "mr_time_us": 300.0, "rk4_h": 0.05,
                           "rk4_time_us": 125.0, "euler_h": 0.002, "euler_time_us": 450.0}})


WP_HEADER = ["method", "partition", "parameter", "error", "e_pos", "time_us", "rhs_evals", "status"]


def write_work_precision(root):
    """Curves of known order (e_pos a tenth of the global error) and one failed point."""
    pts = []
    for method, part, params, order in (("rk4", "none", (0.01, 0.005, 0.002), 4), ("euler", "none", (0.01, 0.001), 1),
                                        ("mr-euler-forward", "paper", (0.05, 0.02, 0.01), 1),
                                        ("cvode", "none", (1e-4, 1e-6, 1e-8), 1)):
        for p in params:
            err = (p ** order) * 10 if method != "cvode" else p * 10
            pts.append([method, part, p, err, err / 10, 1.0 / p, 4 / p, "ok"])
    pts.append(["mr-euler-forward", "paper", 0.5, "nan", "nan", 3.0, 20, "failed: blow-up at t = 1.2"])
    write_csv(os.path.join(root, "work-precision", "points.csv"), WP_HEADER, pts)
    write_csv(os.path.join(root, "work-precision", "pareto.csv"),
              ["error", "method", "partition", "parameter", "time_us"], [[1e-3, "rk4", "none", 0.01, 100]])


def write_wp_race(root, forward_factor):
    """rk4 and mr-euler-forward (on two partitions) with the same errors at every step; the
    multirate run costs forward_factor times rk4's on partition `rates` and twice that on
    `paper`.  0.5: multirate wins strictly at every decade; 0.9: a tie (within 20 %)."""
    pts = []
    for h in (0.1, 0.03, 0.01, 0.003):
        err = 2.0 * h ** 2
        pts.append(["rk4", "none", h, err, err, 10.0 / h, 48 / h, "ok"])
        pts.append(["mr-euler-forward/m=2", "rates", h, err, err, forward_factor * 10.0 / h, 20 / h, "ok"])
        pts.append(["mr-euler-forward/m=2", "paper", h, err, err, 2 * forward_factor * 10.0 / h, 20 / h, "ok"])
    write_csv(os.path.join(root, "work-precision", "points.csv"), WP_HEADER, pts)


def write_stability(root):
    """rho = (H / limit)^2 with forward's limit the largest, and a linear2 plane."""
    rho, hmax, region = [], [], []
    Hs = np.geomspace(0.001, 2, 30)
    limits = {"interp": 0.08, "forward": 0.2, "backward": 0.06}
    for s in STRATEGIES:
        for m in (1, 2, 4, 8):
            for part in ("paper", "rates"):
                lim = limits[s] * (1 + 0.1 * m)
                rho += [[s, part, m, H, ti, (H / lim) ** 2 * (1 + 0.01 * ti)] for H in Hs for ti in (0, 5)]
                hmax.append([s, part, m, min(lim, 2.0)])
            region += [[s, m, ha, hd, abs(1 + ha + 0.1 * m * hd / limits[s])]
                       for ha in np.linspace(-3, 0, 12) for hd in np.linspace(-3, 0, 10)]
    write_csv(os.path.join(root, "stability", "rho.csv"), ["strategy", "partition", "m", "H", "t", "rho"], rho)
    write_csv(os.path.join(root, "stability", "hmax.csv"), ["strategy", "partition", "m", "hmax"], hmax)
    write_csv(os.path.join(root, "stability", "region.csv"), ["strategy", "m", "ha", "hd", "rho"], region)


def write_control(root):
    """The paper's sweep plus latency and predictor families, dt_m=0.15 best."""
    rng = np.random.default_rng(8)
    settings = ["no-model", "dt_m=0.05", "dt_m=0.15", "latency=0/no-model", "latency=0/dt_m=0.15",
                "latency=0.2/no-model", "latency=0.2/dt_m=0.15", "predictor=replay"]
    runs = [[s, seed, 0.30 - 0.03 * ("0.15" in s) + rng.normal(0, 0.01), 1.5 - 0.2 * ("0.15" in s) + rng.normal(0, 0.05),
             0.01] for s in settings for seed in range(5)]
    write_csv(os.path.join(root, "control", "runs.csv"), ["setting", "seed", "rmse_x", "iae_x", "rmse_y"], runs)
    tc = np.linspace(0, 15, 61)
    write_csv(os.path.join(root, "control", "error_x.csv"), ["setting", "t", "e_x"],
              [[s, ti, (ti > 1) * math.exp(-(ti - 1) / (1.5 - 0.3 * ("0.15" in s)))] for s in settings for ti in tc])
    write_json(os.path.join(root, "control", "summary.json"), {
        "best_setting": "dt_m=0.15",
        "comparison": {k: {"without_mean": w, "with_mean": v, "improvement_percent": 100 * (1 - v / w),
                           "t": -4.0, "dof": 7.5, "p": 0.002} for k, w, v in (("rmse", 0.30, 0.27), ("iae", 1.5, 1.3))}})


def write_bench(root):
    """Google Benchmark JSON with an errored row, and a scipy peer."""
    write_json(os.path.join(root, "bench", "bench.json"), {
        "context": {"host_name": "synthetic", "num_cpus": 2, "library_build_type": "release"},
        "benchmarks": [
            {"name": "BM_Rhs/full", "run_type": "iteration", "iterations": 1000000, "real_time": 40.0,
             "cpu_time": 40.0, "time_unit": "ns"},
            {"name": "BM_Run/rk4_h0.001", "run_type": "iteration", "iterations": 1000, "real_time": 0.8,
             "cpu_time": 0.8, "time_unit": "ms", "rhs_evals": 20000, "ns_per_rhs": 40.0, "overhead_ratio": 1.02},
            {"name": "BM_Peer/odeint_rk4_h0.001", "run_type": "iteration", "iterations": 1000, "real_time": 900.0,
             "cpu_time": 900.0, "time_unit": "us", "rhs_evals": 20000, "overhead_ratio": 1.1},
            {"name": "BM_Rhs/slow/paper", "run_type": "iteration", "iterations": 1000000, "real_time": 38.0,
             "cpu_time": 38.0, "time_unit": "ns", "components": 8, "component_fraction": 0.667, "cost_fraction": 0.95},
            {"name": "BM_Rhs/fast/paper", "run_type": "iteration", "iterations": 1000000, "real_time": 32.0,
             "cpu_time": 32.0, "time_unit": "ns", "components": 4, "component_fraction": 0.333, "cost_fraction": 0.8},
            {"name": "BM_RhsHeld/slow/paper", "run_type": "iteration", "iterations": 1000000, "real_time": 20.0,
             "cpu_time": 20.0, "time_unit": "ns", "components": 8, "component_fraction": 0.667, "cost_fraction": 0.5},
            {"name": "BM_RhsHeld/fast/paper", "run_type": "iteration", "iterations": 1000000, "real_time": 10.0,
             "cpu_time": 10.0, "time_unit": "ns", "components": 4, "component_fraction": 0.333, "cost_fraction": 0.25},
            {"name": "BM_RhsHold/paper", "run_type": "iteration", "iterations": 1000000, "real_time": 30.0,
             "cpu_time": 30.0, "time_unit": "ns", "cost_fraction": 0.75},
            {"name": "BM_Run/broken", "run_type": "iteration", "error_occurred": True,
             "error_message": "singular attitude"}]})
    write_json(os.path.join(root, "bench", "peers_scipy.json"),
               {"results": [{"name": "scipy_RK45", "rtol": 1e-6, "time_s": 0.05, "nfev": 3000}]})


def write_crossover(root, win_from=0.002):
    """bands.csv and points.csv of study crossover: separation 1 / (100 tau_m); multirate
    costs half of single-rate at error 1e-2 for tau_m <= win_from, the same elsewhere (a
    tie); error 1e-4 only single-rate reaches.  win_from = 0: multirate never wins."""
    bands, points = [], []
    for tau in (0.05, 0.02, 0.002, 0.0005):
        sep = 1.0 / (100 * tau)
        for metric in ("error", "e_pos"):
            for measure in ("time_us", "rhs_evals"):
                factor = 2.0 if tau <= win_from else 1.0
                bands.append([tau, sep, metric, measure, 1e-2, "multirate" if factor > 1.2 else "tie",
                              "mr-euler-forward/m=16", "rotors", "rk4", "none", 1000.0, "interpolated",
                              "mr-euler-forward/m=16", "rotors", 1000.0 / factor, "interpolated", factor, 0.2])
                bands.append([tau, sep, metric, measure, 1e-4, "single-rate", "rk4", "none", "rk4", "none",
                              5000.0, "interpolated", "", "", "nan", "", "nan", 0.2])
        for method, part, mr in (("rk4", "none", 0), ("mr-euler-forward/m=16", "rotors", 1)):
            for h in (0.01, 0.005, 0.002):
                err = 10 * h ** (4 if not mr else 1)
                points.append([tau, method, part, h, err, err / 10, 1.0 / h, 16 / h, "ok", mr])
    write_csv(os.path.join(root, "crossover", "bands.csv"),
              ["tau_m", "separation", "metric", "cost_measure", "error_target", "verdict", "cheapest",
               "cheapest_partition", "best_single", "best_single_partition", "best_single_cost",
               "best_single_basis", "best_multirate", "best_multirate_partition", "best_multirate_cost",
               "best_multirate_basis", "factor", "tie_band"], bands)
    write_csv(os.path.join(root, "crossover", "points.csv"),
              ["tau_m", "method", "partition", "parameter", "error", "e_pos", "time_us", "rhs_evals", "status",
               "multirate"], points)
    write_json(os.path.join(root, "crossover", "summary.json"), {"headline": "synthetic"})


SCALE_HEADER = ["N", "method", "linear_solver", "status", "reason", "wall_s", "cpu_s", "setup_s", "steps",
                "us_per_vehicle_step", "ms_per_vehicle", "cpu_us_per_vehicle_step", "rhs_evals_per_vehicle",
                "jacobian_nnz", "nnz_per_vehicle", "peak_rss_mb"]


def scale_row(n, method, status, us_per_step, steps=1000, reason=""):
    ms = us_per_step * steps / 1e3 if status == "ok" else float("nan")
    return [n, method, method.split("/")[1] if "/" in method else "", status, reason,
            ms * n / 1e3, ms * n / 1e3, 0.01, steps, us_per_step if status == "ok" else float("nan"), ms,
            us_per_step if status == "ok" else float("nan"), 4 * steps, 100 * n, 100, 50.0]


def write_scale(root):
    """rk4 flat at 1 us per vehicle-step, klu flat, dense growing until refused at 10,000."""
    rows = []
    for n in (1, 10, 100, 1000, 10000):
        rows.append(scale_row(n, "rk4", "ok", 1.0 + 0.01 * math.log10(n)))
        rows.append(scale_row(n, "cvode/klu", "ok", 3.0, steps=200))
        rows.append(scale_row(n, "cvode/gmres", "ok", 2.5 + 0.5 * math.log10(n), steps=200))
        if n <= 100:
            rows.append(scale_row(n, "cvode/dense", "ok", 2.0 * n, steps=200))
        elif n < 10000:
            rows.append(scale_row(n, "cvode/dense", "skipped", 0, reason="dense LU costs N^3"))
        else:
            rows.append(scale_row(n, "cvode/dense", "refused", 0, reason="the 120000 x 120000 Jacobian needs 1.15e+11 bytes"))
    write_csv(os.path.join(root, "scale", "runs.csv"), SCALE_HEADER, rows)
    # The work-precision at N = 1000: rk4 fourth order over h, cvode/klu over rtol.
    points = []
    for h in (0.01, 0.005, 0.0025):
        points.append(scale_precision_row("rk4", "h", h, 8e-6 * (h / 0.01) ** 4, 7.7e3 * 0.01 / h))
    for tol in (1e-4, 1e-6, 1e-8):
        points.append(scale_precision_row("cvode/klu", "rtol", tol, 17.0 * tol, 6e3 * (1e-4 / tol) ** 0.25))
    write_csv(os.path.join(root, "scale", "precision.csv"), SCALE_PRECISION_HEADER, points)


SCALE_PRECISION_HEADER = ["N", "method", "partition", "m", "parameter_name", "parameter", "status", "reason",
                          "error", "e_pos", "time_us", "time_spread", "us_per_vehicle_step", "rhs_evals",
                          "rhs_evals_per_vehicle", "steps", "jacobian_evals", "linear_setups", "linear_solves"]


def scale_precision_row(method, parameter_name, parameter, error, time_us, n=1000):
    return [n, method, "none", 1, parameter_name, parameter, "ok", "", error, error / 100, time_us, 0.05,
            time_us / n / 100, 1000 * n, 1000, 100, 1, 10, 100]


# Study fleet (issue 34): mr-fleet against rk4 at N = 10^4 (report/test_fleet.py).
VERDICTS_HEADER = ["N", "active", "metric", "cost_measure", "error_target", "best_single_rate", "single_rate_cost",
                   "best_multirate", "multirate_cost", "factor", "factor_ci95_low", "factor_ci95_high", "tie_band",
                   "verdict"]
POINTS_HEADER = ["N", "active", "method", "partition", "parameter_name", "parameter", "status", "reason", "e_pos_max",
                 "e_pos_mean", "time_us", "time_us_median", "time_us_ci95_low", "time_us_ci95_high",
                 "time_us_ci_level", "rhs_evals", "rhs_evals_per_vehicle", "steps", "steps_rejected",
                 "vehicle_steps", "us_per_vehicle_step", "extended", "multirate"]
COSTS_HEADER = ["N", "active", "method", "parameter_name", "parameter", "status", "wall_s", "cpu_s", "runs", "steps",
                "vehicle_steps", "ns_per_vehicle_step", "cpu_ns_per_vehicle_step", "us_per_vehicle_simulated_s",
                "rhs_evals_per_vehicle", "peak_rss_mb", "class_histogram"]
# active -> (factor, low, high) of mr-fleet over rk4 at e_pos 1e-3
FACTORS = {0.01: (12.0, 11.0, 13.0), 0.1: (2.0, 1.8, 2.2), 1.0: (0.9, 0.85, 0.95)}


def verdict_rows(n=10000):
    rows = []
    for a, (f, lo, hi) in FACTORS.items():
        for metric in ("e_pos_max", "e_pos_mean"):
            for target in (1e-2, 1e-3):
                single = 1200.0
                rows.append([n, a, metric, "time_us", target, "rk4", single, "mr-fleet/bs32", single / f, f, lo, hi,
                             0.1, "multirate" if lo > 1.1 else ("single-rate" if hi < 1 / 1.1 else "tie")])
                # In RHS equivalents (component evaluations, exact): half the wall-time factor.
                g = f / 2
                rows.append([n, a, metric, "rhs_evals", target, "rk4", 4e6, "mr-fleet/bs32", 4e6 / g, g, g, g,
                             0.2, "multirate" if g > 1.2 else ("single-rate" if g < 1 / 1.2 else "tie")])
    return rows


def point_rows(n=10000):
    """rk4 (order 4 in h) and mr-fleet (error = rtol) whose costs at e_pos 1e-3 are in the ratio
    FACTORS[active] (rk4 reaches 1e-3 at its middle run, 1200 us; mr-fleet at rtol 1e-3)."""
    rows = []
    for a, (f, lo, hi) in FACTORS.items():
        for k, h in enumerate((0.02, 0.01, 0.005)):
            err, t = 1e-3 * (h / 0.01) ** 4, 1200.0 * 0.01 / h
            rows.append([n, a, "rk4", "none", "h", h, "ok", "", err, err / 3, t, t, 0.98 * t, 1.02 * t, 0.98,
                         4e6, 400, 100, 0, 1e6, 0.1, 0, 0])
        for tol in (1e-2, 1e-3, 1e-4):
            t = 1200.0 / f * (1e-3 / tol) ** (1 / 3)
            rows.append([n, a, "mr-fleet/bs32", "none", "rtol", tol, "ok", "", tol, tol / 3, t, t, 0.98 * t,
                         1.02 * t, 0.98, 1e6, 100, 50, 0, 6e5, 0.1, 0, 1])
    return rows


def cost_rows():
    rows = []
    for n, euler, rk4 in ((10000, 30.0, 100.0), (100000, 31.5, 120.0)):
        rows.append([n, 0.01, "euler", "h", 0.02, "ok", 1, 1, 3, 50, 50 * n, euler, euler, 1, 50, 100, ""])
        rows.append([n, 0.01, "rk4", "h", 0.02, "ok", 1, 1, 3, 50, 50 * n, rk4, rk4, 1, 200, 100, ""])
        rows.append([n, 0.01, "mr-fleet/bs32", "rtol", 1e-3, "ok", 1, 1, 3, 30, 31 * n, 400, 400, 1, 90, 100,
                     "%d 3 2 1" % (30 * n)])
    return rows


def write_fleet(root):
    d = os.path.join(root, "fleet")
    write_csv(os.path.join(d, "verdicts.csv"), VERDICTS_HEADER, verdict_rows())
    write_csv(os.path.join(d, "points.csv"), POINTS_HEADER, point_rows())
    write_csv(os.path.join(d, "costs.csv"), COSTS_HEADER, cost_rows())
    write_csv(os.path.join(d, "bands.csv"), ["N"], [[10000]])
    write_json(os.path.join(d, "meta.json"), {"configuration": {"quick": False}, "wall_time_s": 100.0,
                                              "status": "ok"})


# meta.json last, as a study writes it (SPEC 6.5): the report takes a file newer than it as stale.
WRITERS = (write_eigen, write_table2, write_worst_variable, write_speedup, write_work_precision, write_stability,
           write_crossover, write_control, write_scale, write_fleet, write_bench, write_meta)


def synthetic_results(root):
    """Every study's folder under root."""
    for write in WRITERS:
        write(root)


def write_hmax(root, forward_lead):
    """hmax.csv alone: interp and backward at 0.1 s, forward at 0.1 (1 + forward_lead) s on
    `paper` and `rates`, all three equal on `none` (one scheme by construction).  0.3:
    forward strictly largest; 0.0: a three-way tie."""
    rows = []
    for s in STRATEGIES:
        for m in (1, 2, 4):
            for part in ("paper", "rates", "none"):
                lead = forward_lead if s == "forward" and part != "none" else 0.0
                rows.append(["mr-euler-" + s, part, m, 0.1 * (1 + lead)])
    write_csv(os.path.join(root, "stability", "hmax.csv"), ["strategy", "partition", "m", "hmax"], rows)
