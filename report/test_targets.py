#!/usr/bin/python3
"""Our targets' table (targets.py): the factor of the best multirate line over CVODE and over
esdirk at tau_m = 0.5 and 5 ms, e_pos 1e-2 ... 1e-5, in wall time and RHS equivalents, from a
synthetic crossover/points.csv whose costs at the bands are known by hand: the factor and its
interval, "not reached" and "not measured", targets.csv and the page's table."""

import csv
import math
import os
import shutil
import tempfile
import unittest

from quadmr_report import targets
from quadmr_report.loading import Results
from quadmr_report.sections import crossover
from reportcase import render_part
from synthetic import write_csv

HEADER = ["tau_m", "method", "partition", "parameter", "error", "e_pos", "time_us", "rhs_evals", "status",
          "multirate", "parameter_name", "time_us_median", "time_us_ci95_low", "time_us_ci95_high",
          "time_us_ci_level", "rhs_full_equivalents"]


def run(method, partition, mr, par, e_pos, t, lo, hi, rhs, tau=0.0005, status="ok"):
    return [tau, method, partition, par, e_pos, e_pos, lo, 16 * rhs, status, mr, "rtol", t, lo, hi, 0.984375, rhs]


def points():
    """At tau_m = 0.5 ms only (5 ms is not measured):
    - mri-adaptive/dirk (multirate): e_pos 2e-2 at 100 µs [90, 110], 5e-3 at 200 µs [180, 220];
      50 and 100 RHS equivalents.  At 1e-2 (w = 1/2): sqrt(100 * 200) = 141.42 µs
      [sqrt(90 * 180) = 127.28, sqrt(110 * 220) = 155.56], sqrt(50 * 100) = 70.71 RHS eq.
    - cvode: 3e-2 at 300 µs, 1e-2 at 400 µs [380, 420] (the band's own run), 1e-4 at 900 µs;
      30, 40, 90 RHS eq.
    - esdirk: one run at 1e-3, 120 µs [118, 122], 200 RHS eq. (already more accurate than 1e-2:
      its own cost is its cost to reach 1e-2).
    - rk4 cheaper than all, and a failed multirate run cheaper still: neither is a side.
    """
    return [run("mri-adaptive/dirk", "rotors", 1, 0.1, 2e-2, 100.0, 90.0, 110.0, 50.0),
            run("mri-adaptive/dirk", "rotors", 1, 0.01, 5e-3, 200.0, 180.0, 220.0, 100.0),
            run("mri-adaptive/dirk", "rotors", 1, 0.5, 1e-6, 1.0, 1.0, 1.0, 1.0, status="failed"),
            run("cvode", "none", 0, 0.1, 3e-2, 300.0, 290.0, 310.0, 30.0),
            run("cvode", "none", 0, 0.01, 1e-2, 400.0, 380.0, 420.0, 40.0),
            run("cvode", "none", 0, 1e-4, 1e-4, 900.0, 880.0, 920.0, 90.0),
            run("esdirk", "none", 0, 0.01, 1e-3, 120.0, 118.0, 122.0, 200.0),
            run("rk4", "none", 0, 0.001, 1e-6, 5.0, 4.0, 6.0, 4.0)]


class TargetTableTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="quadmr_targets_")
        self.results, self.out = os.path.join(self.tmp, "results"), os.path.join(self.tmp, "out")
        write_csv(os.path.join(self.results, "crossover", "points.csv"), HEADER, points())
        self.rows = targets.target_rows(Results(self.results).table("crossover", "points.csv"))

    def tearDown(self):
        shutil.rmtree(self.tmp)

    def row(self, tau, band, measure, baseline):
        r, = [r for r in self.rows if math.isclose(r["tau_m"], tau) and math.isclose(r["error_target"], band)
              and r["cost_measure"] == measure and r["baseline"] == baseline]
        return r

    def test_every_tau_band_measure_and_baseline_has_a_row(self):
        self.assertEqual(len(self.rows), 2 * 4 * 2 * 2)

    def test_the_factor_over_cvode_and_its_interval_in_wall_time(self):
        r = self.row(0.0005, 1e-2, "time_us", "cvode")
        self.assertEqual(r["multirate_line"], "mri-adaptive/dirk")  # the failed run and rk4 are no side
        self.assertAlmostEqual(r["multirate_cost"], math.sqrt(100 * 200), places=9)
        self.assertAlmostEqual(r["multirate_cost_ci95_low"], math.sqrt(90 * 180), places=9)
        self.assertAlmostEqual(r["multirate_cost_ci95_high"], math.sqrt(110 * 220), places=9)
        self.assertEqual(r["baseline_line"], "cvode")
        self.assertAlmostEqual(r["baseline_cost"], 400.0)
        self.assertAlmostEqual(r["factor"], 400 / math.sqrt(100 * 200), places=9)      # 2.828
        self.assertAlmostEqual(r["factor_ci95_low"], 380 / math.sqrt(110 * 220), places=9)   # 2.443
        self.assertAlmostEqual(r["factor_ci95_high"], 420 / math.sqrt(90 * 180), places=9)   # 3.300
        # Coverage by the union bound over three 98.4 % intervals (two runs interpolated, one own).
        self.assertAlmostEqual(r["factor_ci_level"], 1 - 3 * (1 - 0.984375), places=9)
        self.assertEqual(r["verdict"], "multirate")

    def test_a_baseline_already_more_accurate_is_priced_at_its_own_run_and_a_tie_is_a_tie(self):
        r = self.row(0.0005, 1e-2, "time_us", "esdirk")
        self.assertAlmostEqual(r["baseline_cost"], 120.0)
        self.assertAlmostEqual(r["factor"], 120 / math.sqrt(100 * 200), places=9)         # 0.849
        self.assertAlmostEqual(r["factor_ci95_low"], 118 / math.sqrt(110 * 220), places=9)
        self.assertAlmostEqual(r["factor_ci95_high"], 122 / math.sqrt(90 * 180), places=9)  # 0.959: 1/0.959 < 1.1
        self.assertEqual(r["verdict"], "tie")

    def test_rhs_equivalents_are_exact_counts_without_an_interval(self):
        c = self.row(0.0005, 1e-2, "rhs", "cvode")
        self.assertEqual(c["cost_column"], "rhs_full_equivalents")
        self.assertAlmostEqual(c["factor"], 40 / math.sqrt(50 * 100), places=9)            # 0.566: cvode wins
        self.assertIsNone(c["factor_ci95_low"])
        self.assertEqual(c["verdict"], "cvode")
        e = self.row(0.0005, 1e-2, "rhs", "esdirk")
        self.assertAlmostEqual(e["factor"], 200 / math.sqrt(50 * 100), places=9)           # 2.83: multirate wins
        self.assertEqual(e["verdict"], "multirate")

    def test_not_reached_and_not_measured(self):
        r = self.row(0.0005, 1e-4, "time_us", "cvode")  # cvode reaches 1e-4, multirate does not
        self.assertEqual(r["status"], "multirate not reached")
        self.assertEqual(r["verdict"], "cvode")
        self.assertFalse(math.isfinite(r.get("factor", math.nan)))
        r = self.row(0.0005, 1e-4, "time_us", "esdirk")
        self.assertEqual(r["status"], "neither side reached")
        self.assertEqual(r["verdict"], "not reached")
        r = self.row(0.0005, 1e-3, "time_us", "esdirk")  # esdirk at its own run, multirate not reached
        self.assertEqual(r["status"], "multirate not reached")
        for r in (x for x in self.rows if x["tau_m"] == 0.005):
            self.assertEqual(r["verdict"], targets.NOT_MEASURED)

    def test_the_section_writes_targets_csv_and_shows_the_table(self):
        _, html = render_part(self.results, self.out, crossover.part_target_table)
        self.assertIn("cvode: 2.83× [2.44, 3.3]", html)
        self.assertIn("esdirk: 0.849× [0.759, 0.959]", html)
        self.assertIn("a tie", html)
        self.assertIn("cvode: 0.566× (no interval), cvode wins", html)
        self.assertIn("multirate not reached", html)
        self.assertIn("not measured", html)
        for path in (os.path.join(self.results, "targets.csv"), os.path.join(self.out, "data", "targets.csv")):
            with open(path) as f:
                rows = list(csv.DictReader(f))
            self.assertEqual(len(rows), 32)
            first = rows[0]
            self.assertEqual((first["tau_m"], first["error_target"], first["cost_measure"], first["baseline"]),
                             ("0.0005", "0.01", "time_us", "cvode"))
            self.assertAlmostEqual(float(first["factor"]), 2.82843, places=4)
            self.assertAlmostEqual(float(first["factor_ci95_low"]), 2.44277, places=4)


if __name__ == "__main__":
    unittest.main()


@unittest.skipUnless(os.environ.get("QUADMR_REPORT_RESULTS"), "needs QUADMR_REPORT_RESULTS (a results folder)")
class AgreesWithTheStudyTest(unittest.TestCase):
    """On a real results folder: every factor of the target table, at every tau_m of the run,
    equals the crossover study's own (bands.csv factor_over_cvode, and factor_over_same_code
    where the same-code baseline is esdirk), computed independently in C++."""

    def test_every_factor_agrees_with_bands_csv(self):
        res = Results(os.environ["QUADMR_REPORT_RESULTS"])
        points = res.table("crossover", "points.csv")
        taus = sorted({float(t) for t in points.text("tau_m")})
        rows = targets.target_rows(points, taus=taus)
        bands = [r for r in res.table("crossover", "bands.csv").rows() if r["metric"] == targets.METRIC]
        compared = 0
        for r in rows:
            if r.get("factor") is None:
                continue
            measure = {"time_us": "time_us", "rhs": "rhs_evals"}[r["cost_measure"]]
            b, = [x for x in bands if x["cost_measure"] == measure and math.isclose(float(x["tau_m"]), r["tau_m"])
                  and math.isclose(float(x["error_target"]), r["error_target"])]
            who = "cvode" if r["baseline"] == "cvode" else "same_code"
            if who == "same_code" and b["same_code_baseline"] != "esdirk":
                continue
            self.assertAlmostEqual(float(b["factor_over_" + who]) / r["factor"], 1.0, places=9, msg=str(r))
            compared += 1
        self.assertGreater(compared, 0)
