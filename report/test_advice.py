#!/usr/bin/python3
"""The page opens with "Use this when" (issue 22): generated from the results, written to
results/advice.csv, every verdict by SPEC 3's rule; the page is small, links its data
relative to itself, and moves the figures that do not earn their place to the appendix."""

import csv
import os
import shutil
import tempfile
import unittest

from quadmr_report import equal
from quadmr_report.loading import Table
from quadmr_report.sections import advice
from reportcase import BuiltPageCase, PageCase
from synthetic import WP_HEADER, write_csv


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


class AdvicePageTest(BuiltPageCase):
    def test_the_page_opens_with_use_this_when_then_what_we_found_then_the_contents(self):
        page = self.page
        a, f, c = (page.index(s) for s in ('<h2 id="advice">Use this when', '<h2 id="findings">',
                                            "<nav><h2>Contents"))
        self.assertLess(a, f)
        self.assertLess(f, c)
        self.assertInPage("12-state model (quadrotor)", page)
        self.assertInPage("rotors (tau_m", page)
        self.assertInPage("swarm (swarm): N = 1000", page)

    def test_advice_csv_is_written_to_the_results_and_beside_the_page(self):
        rows = read_csv(os.path.join(self.results, "advice.csv"))
        self.assertEqual(rows, read_csv(os.path.join(self.out, "data", "advice.csv")))
        self.assertEqual({r["model"] for r in rows}, {"quadrotor", "quadrotor-rotors", "swarm"})
        for r in rows:
            self.assertIn(r["verdict"], ("winner", "tie", equal.NOT_REACHED))
            self.assertIn(r["basis"], ("interpolated", "run", equal.NOT_REACHED))
        # One metric per verdict, advise's: e_pos wherever the study wrote it.
        self.assertEqual({r["metric"] for r in rows if not r["context"].startswith("fleet")}, {"e_pos"})
        # the fleet's rows: e_pos max over vehicles, the first of its two metrics (advise_metric)
        self.assertEqual({r["metric"] for r in rows if r["context"].startswith("fleet")}, {"e_pos_max"})
        # synthetic scale: rk4 e_pos = 8e-8 (h / 0.01)^4 (a hundredth of its global error), cost 77 / h;
        # klu e_pos = 0.17 rtol. At e_pos 1e-8 rk4 is interpolated between h = 0.005 (5e-9) and 0.01
        # (8e-8): h = 0.01 (1/8)^(1/4) = 0.00595, 12.95 ms.
        r = next(r for r in rows if r["model"] == "swarm" and float(r["error_target"]) == 1e-8)
        self.assertEqual(r["method"], "rk4")
        self.assertAlmostEqual(float(r["parameter"]), 0.01 * 0.125 ** 0.25, places=4)
        self.assertAlmostEqual(float(r["cost"]), 77.0 / (0.01 * 0.125 ** 0.25), delta=1.0)
        self.assertEqual(r["interval"], "no")
        # Its confirmation (issue 32): the run at h = 0.005 that reaches e_pos 1e-8 (5e-9 at 77 / h).
        self.assertEqual(float(r["confirmed_parameter"]), 0.005)
        self.assertAlmostEqual(float(r["confirmed_error"]), 5e-9, places=14)
        self.assertAlmostEqual(float(r["confirmed_cost"]), 77.0 / 0.005, delta=1.0)
        self.assertEqual(r["runnable_settings"], "h = 0.005 s")
        self.assertIn("run: h = 0.005 s", self.page)

    def test_every_cost_is_the_cost_to_reach_error_at_most_e_recomputed_from_the_points(self):
        # SPEC 3: a cost in advice.csv is never dearer than the method's cheapest run with error
        # <= the target (in the row's metric); it is that run's own cost (basis "run") when no
        # cheaper, looser run brackets the target, else an interpolation strictly below it.
        rows = read_csv(os.path.join(self.results, "advice.csv"))
        pts = read_csv(os.path.join(self.results, "scale", "precision.csv"))
        checked = 0
        for r in rows:
            if r["model"] != "swarm" or r["context"].startswith("fleet") or r["verdict"] == equal.NOT_REACHED:
                continue
            mine = [(float(p[r["metric"]]), float(p["time_us"]))
                    for p in pts if p["method"] == r["method"]]
            target, cost = float(r["error_target"]), float(r["cost"])
            adequate = min(c for e, c in mine if e <= target)
            if r["basis"] == "run":
                self.assertAlmostEqual(cost, adequate, places=6, msg=r)
                self.assertFalse(any(e > target and c < adequate for e, c in mine), r)
            else:
                self.assertEqual(r["basis"], "interpolated")
                self.assertLess(cost, adequate, r)
                self.assertTrue(any(e > target and c < adequate for e, c in mine), r)
            checked += 1
        self.assertGreater(checked, 0)


class AdviceRowTest(unittest.TestCase):
    """band_row on a points table with issue 22's interval columns, without building a page."""

    def context(self, with_ci=True):
        cols = ["tau_m", "method", "partition", "parameter", "error", "e_pos", "time_us", "time_us_median",
                "time_us_ci95_low", "time_us_ci95_high", "status", "multirate", "parameter_name"]
        rows = []
        for h in (0.02, 0.002):  # rk4: e_pos = 1e2 h^2 (4e-2, 4e-4), median 1 / h, +-5 %
            rows.append([0.001, "rk4", "none", h, h * h, 100 * h * h, 0.9 / h, 1 / h, 0.95 / h, 1.05 / h, "ok", 0, "h"])
        for H in (0.02, 0.002):  # mr-euler: the same errors at a third of the cost, +-5 %
            rows.append([0.001, "mr-euler-forward/m=16", "rotors", H, H * H, 100 * H * H, 0.3 / H, 1 / (3 * H),
                         0.95 / (3 * H), 1.05 / (3 * H), "ok", 1, "H"])
        if not with_ci:
            cols, rows = cols[:8] + cols[10:], [r[:8] + r[10:] for r in rows]
        tbl = Table(cols, {c: [str(r[i]) for r in rows] for i, c in enumerate(cols)})
        (ctx,) = advice.contexts_from(tbl, "quadrotor-rotors", lambda v: ("tau_m = %s s" % v, "fast"), "tau_m")
        return ctx

    def test_the_recommendation_is_a_run_setting_with_its_measured_error_cost_and_command(self):
        # Issue 32, item 6: beside the interpolated H (between 0.02 and 0.002), the setting that was
        # run and reaches 1e-2 in e_pos (the metric, advise's): H = 0.002 (e_pos 4e-4, median 1 / (3 H) = 166.7 us,
        # [0.95, 1.05] of it), on the 0.1 s grid, with the command that runs it.
        cols = ["tau_m", "method", "partition", "parameter", "error", "e_pos", "time_us", "time_us_median",
                "time_us_ci95_low", "time_us_ci95_high", "status", "multirate", "parameter_name"]
        rows = []
        for H in (0.02, 0.002):
            rows.append([0.001, "mr-euler-forward/m=16", "rotors", H, 100 * H * H, 100 * H * H, 0.3 / H, 1 / (3 * H),
                         0.95 / (3 * H), 1.05 / (3 * H), "ok", 1, "H"])
        for rtol in (1e-2, 1e-5):  # cvode: err = rtol, 10x dearer; its label holds an option
            rows.append([0.001, "cvode/BDF", "none", rtol, rtol, rtol, 1e4, 1e4 / rtol ** 0.1, 0.9e4 / rtol ** 0.1, 1.1e4 / rtol ** 0.1, "ok", 0,
                         "rtol"])
        tbl = Table(cols, {c: [str(r[i]) for r in rows] for i, c in enumerate(cols)})
        (ctx,) = advice.contexts_from(tbl, "quadrotor-rotors", lambda v: ("tau_m = %s s" % v, "fast"), "tau_m",
                                      output_dt=0.1, sets_of=lambda v: ["params.tau_m=%s" % v])
        r = advice.band_row(ctx, 1e-2)
        self.assertEqual(r["method"], "mr-euler-forward/m=16")
        self.assertEqual(r["basis"], "interpolated")
        self.assertTrue(0.002 < r["parameter"] < 0.02)
        self.assertEqual(r["runnable_settings"], "H = 0.002 s")
        self.assertEqual(r["confirmed_parameter"], 0.002)
        self.assertAlmostEqual(r["confirmed_error"], 4e-4)
        self.assertAlmostEqual(r["confirmed_cost"], 1 / 0.006)
        self.assertAlmostEqual(r["confirmed_cost_ci95_low"], 0.95 / 0.006)
        self.assertGreater(r["confirmed_cost"], r["cost"])  # the run reaching E, dearer than interpolated
        self.assertEqual(r["confirmed_status"], "study run")
        n = 0.1 / r["confirmed_parameter"]
        self.assertAlmostEqual(n, round(n), delta=1e-9)
        self.assertEqual(r["command"], "quadmr simulate --set model=quadrotor-rotors --set params.tau_m=0.001 "
                         "--set output_dt=0.1 --set partition=rotors --set integrator.name=mr-euler-forward "
                         "--set integrator.H=0.002 --set integrator.m=16 --out advice_run.csv")
        # A line whose label holds an option the command cannot name gets no command, and says so.
        cvode = advice.confirmation(ctx, ("cvode/BDF", "none"), 1e-3)
        self.assertEqual(cvode["runnable_settings"], "rtol = atol = 1e-05")
        self.assertEqual(cvode["command"], "")
        self.assertIn("no command", cvode["confirmed_note"])
        # A band no run of the line reaches: no setting to run.
        self.assertEqual(advice.confirmation(ctx, ("cvode/BDF", "none"), 1e-7)["confirmed_status"], "failed")

    def test_the_factor_carries_the_conservative_interval_and_multirate_pays(self):
        r = advice.band_row(self.context(), 1e-2)
        self.assertEqual(r["method"], "mr-euler-forward/m=16")
        self.assertEqual(r["runner_up"], "rk4")
        self.assertAlmostEqual(r["factor"], 3.0)
        self.assertAlmostEqual(r["factor_ci95_low"], 3.0 * 0.95 / 1.05)
        self.assertAlmostEqual(r["factor_ci95_high"], 3.0 * 1.05 / 0.95)
        self.assertEqual((r["verdict"], r["interval"], r["multirate"]), ("winner", "yes", 1))
        self.assertTrue(r["multirate_pays"].startswith("yes: 3× [2.71, 3.32] over rk4"), r["multirate_pays"])
        self.assertAlmostEqual(r["parameter"], 0.01)  # the step at which both lines have error 1e-2
        self.assertEqual(r["settings"], "H ≈ 0.01 s")

    def test_without_the_interval_columns_the_median_alone_is_used_and_said_so(self):
        r = advice.band_row(self.context(with_ci=False), 1e-2)
        self.assertAlmostEqual(r["factor"], 3.0)
        self.assertIsNone(r.get("factor_ci95_low"))
        self.assertEqual((r["verdict"], r["interval"]), ("winner", "no"))
        self.assertIn("(no interval)", r["multirate_pays"])

    def test_a_multirate_line_more_accurate_and_cheaper_at_its_loosest_wins_with_its_factor(self):
        # rk4 as above (1e-2 at h = 0.01: 100 µs [95, 105]); mri-adaptive's loosest tolerance 1e-1 is
        # already at error 3e-4 and costs 40 µs [38, 42]; a tighter one 1e-5 at 80 µs.
        cols = ["tau_m", "method", "partition", "parameter", "error", "e_pos", "time_us", "time_us_median",
                "time_us_ci95_low", "time_us_ci95_high", "status", "multirate", "parameter_name"]
        rows = [[0.001, "rk4", "none", h, h * h, 100 * h * h, 0.9 / h, 1 / h, 0.95 / h, 1.05 / h, "ok", 0, "h"]
                for h in (0.02, 0.002)]
        rows += [[0.001, "mri-adaptive/dirk", "rotors", 1e-1, 1e-4, 3e-4, 38, 40, 38, 42, "ok", 1, "rtol"],
                 [0.001, "mri-adaptive/dirk", "rotors", 1e-5, 1e-6, 1e-5, 75, 80, 76, 84, "ok", 1, "rtol"]]
        tbl = Table(cols, {c: [str(r[i]) for r in rows] for i, c in enumerate(cols)})
        (ctx,) = advice.contexts_from(tbl, "quadrotor-rotors", lambda v: ("tau_m = %s s" % v, "fast"), "tau_m")
        r = advice.band_row(ctx, 1e-2)
        # Its cost to reach error <= 1e-2 is its loosest run's, 40 µs: it wins over rk4 by 2.5x.
        self.assertEqual((r["method"], r["verdict"], r["basis"]), ("mri-adaptive/dirk", "winner", "run"))
        self.assertAlmostEqual(r["cost"], 40.0)
        self.assertEqual(r["settings"], "rtol = 0.1")
        self.assertEqual(r["runner_up"], "rk4")
        self.assertAlmostEqual(r["factor"], 2.5)
        self.assertAlmostEqual(r["factor_ci95_low"], 95.0 / 42)
        self.assertEqual((r["dominant"], r["dominant_partition"], r["dominant_settings"]),
                         ("mri-adaptive/dirk", "rotors", "rtol = 0.1"))
        self.assertAlmostEqual(r["dominant_error"], 3e-4)
        self.assertAlmostEqual(r["dominance_factor"], 2.5)
        self.assertAlmostEqual(r["dominance_factor_ci95_low"], 95.0 / 42)
        self.assertEqual(r["multirate_pays"], "yes: 2.5× [2.26, 2.76] over rk4")
        cells = advice.display_row([r])
        self.assertIn("wins over rk4: 2.5× [2.26, 2.76]; it reaches this error at a run more accurate than it "
                      "(rtol = 0.1: error 0.0003), more accurate and 2.5× [2.26, 2.76] cheaper than the runner-up",
                      cells[3])
        # Its loosest run at 95 µs [90, 100] (the tighter one at 120): still rank 1 by the
        # median, but inside the tie (95 / 100 < 1.1): a tie, and nothing dominates.
        tbl.data["time_us_median"][2], tbl.data["time_us_ci95_low"][2], tbl.data["time_us_ci95_high"][2] = "95", "90", "100"
        tbl.data["time_us_median"][3], tbl.data["time_us_ci95_low"][3], tbl.data["time_us_ci95_high"][3] = "120", "115", "125"
        tbl._num.clear()
        (ctx,) = advice.contexts_from(tbl, "quadrotor-rotors", lambda v: ("tau_m = %s s" % v, "fast"), "tau_m")
        r = advice.band_row(ctx, 1e-2)
        self.assertEqual((r["method"], r["verdict"]), ("mri-adaptive/dirk", "tie"))
        self.assertIsNone(r.get("dominant"))
        self.assertTrue(r["multirate_pays"].startswith("tie: "), r["multirate_pays"])

    def test_a_band_beyond_both_sweeps_is_not_reached(self):
        r = advice.band_row(self.context(), 1e-6)
        self.assertEqual(r["verdict"], equal.NOT_REACHED)
        self.assertEqual(r["not_reached"], 2)


class AdviceAgreementTest(unittest.TestCase):
    """results/advice.csv and `quadmr advise` agree for the same inputs (issue 32): the report's
    band_row on tests/data/advice_points.csv gives the numbers equal_accuracy_test.cc's
    AdviceAgreement asserts for advise's ranking (RankAtTarget, WithVerdicts) of the same file."""

    def test_the_report_ranks_the_stored_points_as_advise_does(self):
        path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "data", "advice_points.csv")
        with open(path, newline="") as f:
            rows = list(csv.reader(f))
        cols, body = rows[0], rows[1:]
        tbl = Table(cols, {c: [r[i] for r in body] for i, c in enumerate(cols)})
        (ctx,) = advice.contexts_from(tbl, "quadrotor", lambda v: ("12 states", "12-state model"), None)
        self.assertEqual(ctx.metrics, ["e_pos"])  # advise's metric: the model has position states
        r = advice.band_row(ctx, 1e-3)
        q = 2 ** 0.25
        self.assertEqual((r["metric"], r["method"], r["runner_up"], r["verdict"]), ("e_pos", "rk4", "esdirk", "winner"))
        self.assertAlmostEqual(r["cost"], 10 * q, places=9)
        self.assertAlmostEqual(r["parameter"], 0.1 * 0.5 ** 0.25, places=12)
        self.assertAlmostEqual(r["runner_up_cost"], 30.0)
        self.assertAlmostEqual(r["factor"], 30 / (10 * q), places=9)
        self.assertAlmostEqual(r["factor_ci95_low"], 29 / (10.5 * q), places=9)
        self.assertAlmostEqual(r["factor_ci95_high"], 31 / (9.5 * q), places=9)
        self.assertEqual(r["cost_ci_level"], 0.96875)
        self.assertEqual(r["factor_ci_level"], 0.953125)
        self.assertEqual(r["near_threshold"], 0)


class CoverageTest(unittest.TestCase):
    """SPEC 3's ci_level in the report: the min-max of n runs covers 1 - 2 * 0.5^n, a factor
    the union bound; a verdict's bound within 5 % of 1.1 is near the threshold."""

    def test_levels_and_the_near_threshold_flag(self):
        self.assertEqual(1 - 2 * 0.5 ** 5, 0.9375)
        self.assertEqual(1 - 2 * 0.5 ** 7, 0.984375)
        self.assertEqual(equal.combined_level(0.9375, 0.9375), 0.875)
        self.assertEqual(equal.combined_level(0.984375, 0.984375), 0.96875)
        self.assertIsNone(equal.combined_level(0.9375, None))
        a = equal.Cost(10.0, 9.0, 11.0, level=0.984375)
        b = equal.Cost(30.0, 28.0, 32.0, level=0.984375)
        self.assertEqual(equal.factor_level(a, b), 0.96875)
        self.assertIsNone(equal.factor_level(a, equal.Cost(30.0)))
        self.assertTrue(equal.near_threshold(1.5, 1.12))
        self.assertFalse(equal.near_threshold(1.5, 1.3))
        self.assertTrue(equal.near_threshold(1.5, 1.06))
        self.assertFalse(equal.near_threshold(1.5, 1.04))
        self.assertTrue(equal.near_threshold(1.22))   # without an interval: against 1.2
        self.assertFalse(equal.near_threshold(1.3))
        self.assertFalse(equal.near_threshold(None))


class SweptPointTest(PageCase):
    def test_a_method_whose_sweep_is_more_accurate_than_the_band_reaches_it_at_its_loosest_run(self):
        # rk4's coarsest run is cheap and far more accurate than 1e-1; mr-euler brackets 1e-1.
        pts = [["rk4", "none", h, 1e-6 * h, 1e-5 * h, 1.0 / h, 4 / h, "ok"] for h in (0.01, 0.005)]
        pts += [["mr-euler-forward/m=2", "paper", H, 2 * H, 2 * H, 30.0 / H, 2 / H, "ok"] for H in (0.1, 0.02)]
        write_csv(os.path.join(self.results, "work-precision", "points.csv"), WP_HEADER, pts)
        page, _ = self.build()
        rows = [r for r in read_csv(os.path.join(self.results, "advice.csv")) if r["model"] == "quadrotor"]
        r = next(r for r in rows if float(r["error_target"]) == 0.1)
        # SPEC 3: rk4's cost to reach error <= 1e-1 is its loosest run's (100 µs at error 1e-7), 6x
        # below mr-euler's 600 µs (interpolated): rk4 wins with its factor, and dominates.
        self.assertEqual((r["method"], r["basis"], r["verdict"]), ("rk4", "run", "winner"))
        self.assertAlmostEqual(float(r["cost"]), 100.0, places=3)
        self.assertEqual(r["runner_up"], "mr-euler-forward/m=2")
        self.assertAlmostEqual(float(r["runner_up_cost"]), 30.0 / 0.05, places=3)
        self.assertAlmostEqual(float(r["factor"]), 6.0, places=4)
        self.assertEqual((r["dominant"], r["dominant_settings"]), ("rk4", "parameter = 0.01"))  # no parameter_name column
        self.assertAlmostEqual(float(r["dominance_factor"]), 6.0, places=4)
        self.assertInPage("it reaches this error at a run more accurate than it (parameter = 0.01: error 1e-07), more "
                          "accurate and 6×† cheaper than the runner-up", page)


class AdviceCsvFileTest(unittest.TestCase):
    def test_advice_csv_is_replaced_whole_or_not_at_all(self):
        # SPEC 6.5: written under a temporary name and renamed; a write that fails half-way
        # (here a cell that cannot be written) leaves the previous file as it was, no temporary.
        folder = tempfile.mkdtemp()
        self.addCleanup(shutil.rmtree, folder)
        path = os.path.join(folder, "advice.csv")
        advice.write_csv(path, [{"model": "quadrotor", "verdict": "winner"}])
        with open(path) as f:
            before = f.read()
        self.assertIn("quadrotor", before)

        class Unwritable:
            def __str__(self):
                raise OSError("No space left on device")

        with self.assertRaises(OSError):
            advice.write_csv(path, [{"model": "swarm"}, {"model": Unwritable()}])
        with open(path) as f:
            self.assertEqual(f.read(), before)
        self.assertEqual(os.listdir(folder), ["advice.csv"])


if __name__ == "__main__":
    unittest.main()


class BothMeasuresTest(unittest.TestCase):
    """Each band in RHS equivalents beside wall time, and whether a multirate win in wall time
    survives against the same-code baseline (the cheaper of esdirk / erk-adaptive), computed
    from the points (issue 32)."""

    COLS = ["tau_m", "method", "partition", "parameter_name", "parameter", "status", "e_pos", "time_us",
            "time_us_median", "time_us_ci95_low", "time_us_ci95_high", "rhs_full_equivalents", "multirate"]

    def context(self, esdirk_time, spread=(0.97, 1.03)):
        """At e_pos 1e-2 (each line's own run at exactly 1e-2): mri-adaptive/dirk 100 µs [95, 105], 400 RHS eq.;
        cvode 300 µs [290, 310], 100 RHS eq.; esdirk at esdirk_time [spread]x, 300 RHS eq."""
        body = [[0.0005, "mri-adaptive/dirk", "rotors", "rtol", 0.1, "ok", 1e-2, 100, 100, 95, 105, 400, 1],
                [0.0005, "cvode", "none", "rtol", 0.1, "ok", 1e-2, 300, 300, 290, 310, 100, 0],
                [0.0005, "esdirk", "none", "rtol", 0.1, "ok", 1e-2, esdirk_time, esdirk_time, spread[0] * esdirk_time,
                 spread[1] * esdirk_time, 300, 0]]
        tbl = Table(self.COLS, {c: [str(r[i]) for r in body] for i, c in enumerate(self.COLS)})
        ctx, = advice.contexts_from(tbl, "quadrotor-rotors", lambda v: ("tau_m = 0.0005 s", "fast"), "tau_m")
        return advice.band_row(ctx, 1e-2)

    def test_a_win_that_survives_and_one_that_is_a_tie(self):
        r = self.context(200.0)
        self.assertEqual((r["method"], r["multirate_pays"].split(":")[0]), ("mri-adaptive/dirk", "yes"))
        self.assertEqual(r["survives_same_code"], "yes")
        self.assertEqual(r["same_code_baseline"], "esdirk")
        self.assertAlmostEqual(r["same_code_factor"], 2.0)
        self.assertAlmostEqual(r["same_code_factor_ci95_low"], 0.97 * 200 / 105)
        self.assertAlmostEqual(r["same_code_factor_ci95_high"], 1.03 * 200 / 95)
        # esdirk dearer than cvode (the best single-rate line, beaten 3x) but with a wide interval:
        # 3.1x [0.95, 4.9] over it reaches below 1.1, a tie.
        r = self.context(310.0, (100 / 310, 500 / 310))
        self.assertEqual((r["multirate_pays"].split(":")[0], r["survives_same_code"]), ("yes", "tie"))
        # esdirk cheaper than multirate: esdirk is the recommendation, no multirate win to survive.
        self.assertEqual(self.context(50.0)["survives_same_code"], "no multirate win")

    def test_the_same_band_in_rhs_equivalents(self):
        r = self.context(200.0)
        self.assertEqual(r["rhs_measure"], "rhs_full_equivalents")
        # cvode 100 against esdirk 300 (another family) and multirate 400: cvode wins by 3x.
        self.assertEqual((r["rhs_method"], r["rhs_runner_up"], r["rhs_verdict"]), ("cvode", "esdirk", "winner"))
        self.assertAlmostEqual(r["rhs_factor"], 3.0)
        self.assertTrue(r["rhs_multirate_pays"].startswith("no: cvode is 4×"), r["rhs_multirate_pays"])
        self.assertEqual(r["rhs_survives_same_code"], "no multirate win")
        cell = advice.survival_cell([r])
        self.assertEqual(cell, "wall time: yes (esdirk: 2× [1.85, 2.17]); RHS equivalents: no multirate win")
        self.assertIn("cvode (100 RHS eq.), wins over esdirk: 3×", advice.rhs_cell([r]))
