#!/usr/bin/python3
"""Tests of report/make_report.py on a synthetic results folder with SPEC 6.3's columns.

    /usr/bin/python3 -m unittest discover -s report -p 'test_*.py'
    /usr/bin/python3 report/test_report.py
"""

import contextlib
import csv
import io
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import unittest

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import make_report  # noqa: E402

STATES = make_report.STATES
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


def synthetic_results(root):
    """A small results folder: SPEC 6.3's columns where SPEC gives them, plausible ones
    where it does not (partitions.csv, mae.csv, trajectory.csv, region.csv, ...)."""
    rng = np.random.default_rng(1)
    for study in make_report.RUN:
        if study != "bench":
            write_json(os.path.join(root, study, "meta.json"),
                       {"configuration": {"scenario": "step", "quick": True}, "git": "abc123",
                        "cpu": "Synthetic CPU", "date": "2024-01-01", "wall_time_s": 1.5})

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

    rows, search = [], []
    for s, H in zip(STRATEGIES, (0.04, 0.1, 0.04)):
        for h, m in ((H, 2), (H, 4), (H / 2, 2), (H / 2, 4)):
            e = 2.0 * h / m
            rows.append([s, h, m, e, e * 1.1, 300 * 0.04 / h, 5.0, 10, int(5 / h) * 8, int(5 / h) * 4 * m])
        for h in (0.1, 0.05, 0.04, 0.02, 0.01):
            search.append([s, h, 2, h, h * 1.1, int(h == H)])
    write_csv(os.path.join(root, "table2", "table2.csv"),
              ["strategy", "H", "m", "e_pos_paper", "e_pos_exact", "time_us_mean", "time_us_std", "runs",
               "rhs_slow", "rhs_fast"], rows)
    write_csv(os.path.join(root, "table2", "search.csv"),
              ["strategy", "H", "m", "e_pos_paper", "e_pos_exact", "chosen"], search)

    t = np.linspace(0, 5, 101)
    write_csv(os.path.join(root, "worst-variable", "mae.csv"), ["state", "mae"],
              [[s, 0.001 * (i + 1)] for i, s in enumerate(STATES)])
    write_csv(os.path.join(root, "worst-variable", "trajectory.csv"), ["t", "state", "rk4", "mr-euler-forward"],
              [[ti, "r", math.exp(-ti) * math.sin(3 * ti), math.exp(-ti) * math.sin(3 * ti + 0.05)] for ti in t])

    write_csv(os.path.join(root, "speedup", "runs.csv"), ["method", "run", "time_us"],
              [[m, r, base + rng.normal(0, base * 0.05)] for m, base in (("rk4", 1000), ("mr-euler-forward", 300))
               for r in range(20)])
    write_json(os.path.join(root, "speedup", "summary.json"), {"saving_percent": 70.0, "e_pos": 0.02})

    pts = []
    for method, part, params, order in (("rk4", "none", (0.01, 0.005, 0.002), 4), ("euler", "none", (0.01, 0.001), 1),
                                        ("mr-euler-forward", "paper", (0.05, 0.02, 0.01), 1),
                                        ("cvode", "none", (1e-4, 1e-6, 1e-8), 1)):
        for p in params:
            err = (p ** order) * 10 if method != "cvode" else p * 10
            pts.append([method, part, p, err, 1.0 / p, 4 / p, "ok"])
    pts.append(["mr-euler-forward", "paper", 0.5, "nan", 3.0, 20, "failed: blow-up at t = 1.2"])
    write_csv(os.path.join(root, "work-precision", "points.csv"),
              ["method", "partition", "parameter", "error", "time_us", "rhs_evals", "status"], pts)
    write_csv(os.path.join(root, "work-precision", "pareto.csv"),
              ["error", "method", "partition", "parameter", "time_us"], [[1e-3, "rk4", "none", 0.01, 100]])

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

    write_json(os.path.join(root, "bench", "bench.json"), {
        "context": {"host_name": "synthetic", "num_cpus": 2, "library_build_type": "release"},
        "benchmarks": [
            {"name": "BM_Rhs/full", "run_type": "iteration", "iterations": 1000000, "real_time": 40.0,
             "cpu_time": 40.0, "time_unit": "ns"},
            {"name": "BM_Run/rk4_h0.001", "run_type": "iteration", "iterations": 1000, "real_time": 0.8,
             "cpu_time": 0.8, "time_unit": "ms", "rhs_evals": 20000, "ns_per_rhs": 40.0, "overhead_ratio": 1.02},
            {"name": "BM_Peer/odeint_rk4_h0.001", "run_type": "iteration", "iterations": 1000, "real_time": 900.0,
             "cpu_time": 900.0, "time_unit": "us", "rhs_evals": 20000, "overhead_ratio": 1.1},
            {"name": "BM_Run/broken", "run_type": "iteration", "error_occurred": True,
             "error_message": "singular attitude"}]})
    write_json(os.path.join(root, "bench", "peers_scipy.json"),
               {"results": [{"name": "scipy_RK45", "rtol": 1e-6, "time_s": 0.05, "nfev": 3000}]})


def images(page, out):
    return [os.path.join(out, src) for src in re.findall(r'<img src="([^"]+)"', page)]


class ReportTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="quadmr_report_")
        self.results = os.path.join(self.tmp, "results")
        self.out = os.path.join(self.tmp, "out")
        synthetic_results(self.results)

    def tearDown(self):
        shutil.rmtree(self.tmp)

    def build(self, strict=True):
        err = io.StringIO()
        with contextlib.redirect_stderr(err):
            path, _ = make_report.build(self.results, self.out, svg=False, strict=strict)
        with open(path, encoding="utf-8") as f:
            return f.read(), err.getvalue()

    def assertInPage(self, text, page):
        # assertIn would print the whole page on failure.
        self.assertTrue(text in page, "%r not in the page" % text)

    def assertNotInPage(self, text, page):
        self.assertFalse(text in page, "%r in the page" % text)

    def assertImagesExist(self, page):
        imgs = images(page, self.out)
        self.assertTrue(imgs, "no figure in the page")
        for img in imgs:
            self.assertTrue(os.path.isfile(img), img)
            self.assertGreater(os.path.getsize(img), 0, img)

    def test_complete_results_build_every_figure_without_messages(self):
        page, err = self.build()
        self.assertImagesExist(page)
        self.assertGreaterEqual(len(images(page, self.out)), 15)
        self.assertNotInPage('class="missing"', page)
        self.assertEqual(err, "")
        for text in ("Where we differ from the paper", "82 %", "12.27 %", "19.35 %", "Failed points",
                     "failed: blow-up", "Error ≤ 1e", "Forward has the largest stability region",
                     "Settings latency", "BM_Peer/odeint_rk4_h0.001", "scipy_RK45", "Synthetic CPU"):
            self.assertInPage(text, page)
        # Table 2 errors are fractions in the CSV and percent on the page.
        self.assertInPage("9.47 %", page)

    def test_missing_study_still_builds_and_names_the_command(self):
        shutil.rmtree(os.path.join(self.results, "control"))
        proc = subprocess.run([sys.executable, os.path.join(HERE, "make_report.py"), "--results", self.results,
                               "--out", self.out], capture_output=True, text=True)
        self.assertEqual(proc.returncode, 0, proc.stderr)
        self.assertNotIn("Traceback", proc.stderr)
        lines = [ln for ln in proc.stderr.splitlines() if "control" in ln]
        self.assertEqual(len(lines), 1, proc.stderr)
        with open(os.path.join(self.out, "index.html"), encoding="utf-8") as f:
            page = f.read()
        self.assertInPage("build/quadmr study control", page)
        self.assertInPage('class="missing"', page)
        self.assertImagesExist(page)
        self.assertInPage("table2.png", page)

    def test_empty_results_folder_builds_with_a_message_per_study(self):
        shutil.rmtree(self.results)
        page, err = self.build()
        for study, cmd in make_report.RUN.items():
            self.assertInPage(cmd, page)
            self.assertIn(study, err)
        self.assertEqual(images(page, self.out), [])

    def test_failed_study_is_reported_with_the_reason_its_meta_gives(self):
        shutil.rmtree(os.path.join(self.results, "eigen"))
        write_json(os.path.join(self.results, "eigen", "meta.json"),
                   {"study": "eigen", "status": "failed", "error": "study not implemented yet"})
        page, err = self.build()
        self.assertInPage("the study `eigen` did not finish (meta.json: status failed, study not implemented yet)", page)
        self.assertEqual(len([ln for ln in err.splitlines() if "eigen" in ln]), 1, err)
        self.assertImagesExist(page)

    def test_unreadable_file_is_a_message_not_a_traceback(self):
        with open(os.path.join(self.results, "work-precision", "points.csv"), "w") as f:
            f.write("method,error\nrk4\n")
        with open(os.path.join(self.results, "speedup", "summary.json"), "w") as f:
            f.write("{not json")
        page, err = self.build(strict=False)
        self.assertInPage("lacks the column(s)", page)
        self.assertInPage("summary.json cannot be read", page)
        self.assertInPage("speedup_fig4.png", page)  # runs.csv alone still draws Fig. 4
        self.assertImagesExist(page)
        self.assertNotIn("Traceback", err)

    def test_other_layouts_of_loosely_specified_files(self):
        # error_x.csv wide (one column per setting), mae.csv wide, region.csv along one axis.
        tc = np.linspace(0, 15, 31)
        write_csv(os.path.join(self.results, "control", "error_x.csv"), ["t", "no-model", "dt_m=0.15"],
                  [[t, math.exp(-t), math.exp(-2 * t)] for t in tc])
        write_csv(os.path.join(self.results, "worst-variable", "mae.csv"), STATES,
                  [[0.001 * i for i in range(12)]])
        write_csv(os.path.join(self.results, "stability", "region.csv"), ["strategy", "m", "hlambda", "rho"],
                  [[s, m, h, abs(1 + h)] for s in STRATEGIES for m in (1, 2) for h in np.linspace(-3, 0, 20)])
        page, err = self.build()
        self.assertNotInPage('class="missing"', page)
        self.assertImagesExist(page)
        self.assertInPage("Worst state here: r", page)


    def test_findings_summarise_the_sections_numbers(self):
        page, _ = self.build()
        self.assertInPage("What we found", page)
        self.assertInPage("Cheapest integrator by wall time (work-precision", page)
        self.assertInPage("Benchmark: RK4 against its RHS-evaluation limit: 1.02", page)


class BenchTest(unittest.TestCase):
    def test_min_aggregate_is_preferred_and_ratios_are_of_cpu_times(self):
        def run(name, cpu_ns, agg=None, **counters):
            e = {"name": name + ("_" + agg if agg else ""), "run_name": name, "cpu_time": cpu_ns,
                 "real_time": cpu_ns * 1.5, "time_unit": "ns",
                 "run_type": "aggregate" if agg else "iteration", **counters}
            if agg:
                e["aggregate_name"] = agg
            return e
        entries = [run("BM_Run/rk4_h0.001", 1600.0), run("BM_Run/rk4_h0.001", 1500.0, "min", overhead_ratio=1.01),
                   run("BM_Run/rk4_h0.001", 1700.0, "mean"),
                   run("BM_Peer/odeint_rk4_h0.001", 1250.0, "min"),
                   run("BM_Run/cvode_1e-8", 440.0, "min"), run("BM_RawSundials/cvode_1e-8", 400.0, "min")]
        rows = make_report.bench_rows(entries)
        self.assertEqual(rows["BM_Run/rk4_h0.001"]["cpu_time"], 1500.0)
        ratios = {r[0]: r[2] for r in make_report.bench_ratio_rows(rows, [])}
        self.assertEqual(ratios["our RK4 against boost::odeint's"], "1.2")  # 1500 / 1250, CPU not real time
        self.assertEqual(ratios["SUNDIALS wrapper against raw C API: cvode"], "1.1")
        self.assertEqual(ratios["RK4 against its RHS-evaluation limit"], "1.01")

    def test_consecutive_decades_with_one_winner_merge(self):
        record = [(0, "euler", "euler"), (-1, "rk4", "rk4"), (-2, "rk4", "rk4"), (-3, "cvode/BDF", "cvode/BDF")]
        self.assertEqual(make_report.band_runs(record),
                         [[0, 0, "euler", "euler"], [-1, -2, "rk4", "rk4"], [-3, -3, "cvode/BDF", "cvode/BDF"]])


class StatisticsTest(unittest.TestCase):
    def test_student_t_matches_tabulated_quantiles(self):
        # t_{0.975, 10} = 2.228 and t_{0.995, 4} = 4.604 from standard tables.
        self.assertAlmostEqual(make_report.student_t_cdf(-2.228, 10), 0.025, places=4)
        self.assertAlmostEqual(make_report.student_t_cdf(4.604, 4), 0.995, places=4)
        self.assertAlmostEqual(make_report.student_t_cdf(0.0, 7.3), 0.5, places=12)

    def test_welch_on_a_hand_computed_case(self):
        # means 5 and 3, variances 2.5 and 2.5, n = 5: t = -2 / 1 = -2, dof = 8.
        t, dof, p = make_report.welch_one_sided([3, 4, 5, 6, 7], [1, 2, 3, 4, 5])
        self.assertAlmostEqual(t, -2.0, places=12)
        self.assertAlmostEqual(dof, 8.0, places=12)
        self.assertAlmostEqual(p, 0.040258, places=5)  # P(T_8 <= -2)

    def test_pareto_keeps_only_undominated_points(self):
        cost = np.array([1.0, 2.0, 3.0, 4.0])
        err = np.array([1e-1, 1e-1, 1e-3, 1e-2])
        self.assertEqual(list(make_report.pareto(cost, err)), [0, 2])


if __name__ == "__main__":
    unittest.main()
