#!/usr/bin/python3
"""SPEC 3's rule as the report applies it (quadmr_report.equal): the cost to reach error <= E
on both sides (the lower envelope, a cheaper adequate run's own cost), "not reached" only
when no run is that accurate, factor intervals, and the tie rule."""

import math
import unittest

from quadmr_report import equal
from quadmr_report.loading import Table
from quadmr_report.sections import crossover


def power_line(params, order, c_err=10.0, c_cost=1.0, spread=None):
    """err = c_err p^order, cost = c_cost / p: a fixed-step method of known order."""
    pts = []
    for p in params:
        cost = c_cost / p
        lo, hi = (cost * (1 - spread), cost * (1 + spread)) if spread is not None else (None, None)
        pts.append(equal.point(c_err * p ** order, cost, lo, hi, parameter=p))
    return pts


class CostAtTest(unittest.TestCase):
    def test_interpolation_is_exact_on_a_power_law(self):
        # err = 10 h^2, cost = 1 / h: at err = 1e-3, h = 1e-2 and the cost is 100.
        c = equal.cost_at(power_line((0.05, 0.02, 0.005), 2), 1e-3)
        self.assertAlmostEqual(c.value, 100.0, places=9)
        self.assertAlmostEqual(c.parameter, 0.01, places=12)
        self.assertEqual(c.between, (0.02, 0.005))
        self.assertFalse(c.has_interval)

    def test_a_sweep_more_accurate_than_the_target_reaches_it_at_its_cheapest_run(self):
        # Every point is far below 1e-1: its coarsest run (the cheapest, cost 100) is its cost
        # to reach error <= 1e-1 (SPEC 3), with that run's own interval and setting.
        pts = power_line((0.01, 0.005), 4, spread=0.1)
        self.assertLess(max(p["err"] for p in pts), 1e-1)
        c = equal.cost_at(pts, 1e-1)
        self.assertAlmostEqual(c.value, 100.0, places=9)
        self.assertAlmostEqual(c.low, 90.0, places=9)
        self.assertAlmostEqual(c.high, 110.0, places=9)
        self.assertEqual(c.parameter, 0.01)
        self.assertAlmostEqual(c.run_err, 1e-7, places=20)
        self.assertTrue(c.more_accurate_than(1e-1))
        # Not reached only on the tight side (no run that accurate).
        self.assertIsNone(equal.cost_at(pts, 1e-12))

    def test_a_non_monotone_line_is_reduced_to_its_lower_envelope(self):
        # (err, cost): B (8e-2, 20) is dominated by A (5e-2, 10), D (2e-3, 120) by C (1e-3, 100).
        pts = [equal.point(5e-2, 10, parameter=0.2), equal.point(8e-2, 20, parameter=0.1),
               equal.point(1e-3, 100, parameter=0.05), equal.point(2e-3, 120, parameter=0.04),
               equal.point(1e-4, 400, parameter=0.02)]
        self.assertEqual([p["cost"] for p in equal.envelope(pts)], [10, 100, 400])
        w = math.log(1e-2 / 5e-2) / math.log(1e-3 / 5e-2)
        c = equal.cost_at(pts, 1e-2)
        self.assertAlmostEqual(c.value, 10 * 10 ** w, places=9)  # 25.8, not the (B, C) pair's 43
        self.assertEqual(c.between, (0.2, 0.05))
        self.assertFalse(math.isfinite(c.run_err))
        # A run more accurate and cheaper than a looser one: its own cost (30), not 40.5.
        cheaper = equal.cost_at([equal.point(5e-2, 50, parameter=0.2), equal.point(1e-3, 30, parameter=0.1)], 1e-2)
        self.assertEqual(cheaper.value, 30)
        self.assertEqual(cheaper.parameter, 0.1)
        # The C++ rule's numbers (tests/equal_accuracy_test.cc) and the same at 1.5e-3.
        w2 = math.log(1.5e-3 / 5e-2) / math.log(1e-3 / 5e-2)
        self.assertAlmostEqual(equal.cost_at(pts, 1.5e-3).value, 10 * 10 ** w2, places=9)

    def test_a_dominating_run_wins_with_its_factor(self):
        run = equal.cost_at([equal.point(1e-4, 50, 45, 55, parameter=0.1)], 1e-2)
        other = equal.Cost(200, 190, 210)
        f, lo, hi = equal.dominance(run, other, 1e-2)
        self.assertAlmostEqual(f, 4.0)
        self.assertAlmostEqual(lo, 190 / 55)
        self.assertIsNone(equal.dominance(run, equal.Cost(58, 55, 60), 1e-2))  # a tie: no dominance
        self.assertIsNone(equal.dominance(run, other, 1e-4))  # not more accurate than 1e-4 (equal)
        interp = equal.cost_at(power_line((0.05, 0.02, 0.005), 2), 1e-3)
        self.assertIsNone(equal.dominance(interp, other, 1e-3))  # interpolated: at E, not beyond

    def test_the_interval_is_interpolated_with_the_same_weight(self):
        c = equal.cost_at(power_line((0.05, 0.02, 0.005), 2, spread=0.1), 1e-3)
        self.assertAlmostEqual(c.low, 90.0, places=9)
        self.assertAlmostEqual(c.high, 110.0, places=9)

    def test_a_point_exactly_at_the_target_is_its_own_cost(self):
        pts = power_line((0.01, 0.005), 2)  # errors 1e-3 and 2.5e-4: nothing above 1e-3
        c = equal.cost_at(pts, 1e-3)
        self.assertAlmostEqual(c.value, 100.0, places=9)
        self.assertFalse(c.more_accurate_than(1e-3 * (1 - 1e-12)))
        pts = power_line((0.02, 0.01, 0.005), 2)
        self.assertAlmostEqual(equal.cost_at(pts, 1e-3).value, 100.0, places=9)


class VerdictTest(unittest.TestCase):
    def test_a_winner_only_when_the_whole_interval_lies_beyond_1_1(self):
        self.assertEqual(equal.verdict(1.5, 1.15, 1.9), "winner")
        self.assertEqual(equal.verdict(1.5, 1.05, 1.9), "tie")
        self.assertEqual(equal.verdict(1.08, 1.0, 1.2), "tie")

    def test_without_an_interval_the_factor_must_exceed_1_2(self):
        self.assertEqual(equal.verdict(1.25), "winner")
        self.assertEqual(equal.verdict(1.15), "tie")
        self.assertEqual(equal.verdict(float("nan")), equal.NOT_REACHED)
        self.assertIn("no interval", equal.factor_text(1.25))

    def test_the_factor_interval_is_conservative(self):
        a, b = equal.Cost(100, 90, 110), equal.Cost(200, 180, 230)
        f, lo, hi = equal.factor(a, b)
        self.assertAlmostEqual(f, 2.0)
        self.assertAlmostEqual(lo, 180 / 110)
        self.assertAlmostEqual(hi, 230 / 90)
        self.assertEqual(equal.factor(a, equal.Cost(200)), (2.0, None, None))

    def test_compare_picks_the_best_of_another_group(self):
        reached = [(("a", ""), equal.Cost(10)), (("a2", ""), equal.Cost(11)), (("b", ""), equal.Cost(30))]
        cmp = equal.compare(reached, lambda x, y: x[0][0] == y[0][0])
        self.assertEqual(cmp["runner"][0], ("b", ""))
        self.assertAlmostEqual(cmp["factor"], 3.0)
        self.assertEqual(cmp["verdict"], "winner")


class LinesTest(unittest.TestCase):
    def table(self, rows, cols):
        return Table(cols, {c: [str(r[i]) for r in rows] for i, c in enumerate(cols)})

    def test_both_metrics_bind_a_small_e_pos_with_a_large_global_error_is_not_at_the_band(self):
        # euler at h = 0.1: e_pos 0.05 but global error 2.19 (issue 22, point 3).
        cols = ["method", "partition", "parameter", "error", "e_pos", "time_us", "status"]
        rows = [["euler", "none", 0.1, 2.19, 0.05, 10, "ok"], ["euler", "none", 0.01, 0.2, 0.005, 100, "ok"],
                ["euler", "none", 0.001, 0.02, 0.0005, 1000, "ok"]]
        lines = equal.lines_from(self.table(rows, cols), ["method", "partition"], ["e_pos", "error"])
        pts = lines[("euler", "none")]
        self.assertEqual([p["err"] for p in pts], [2.19, 0.2, 0.02])
        c = equal.cost_at(pts, 0.1)
        self.assertGreater(c.value, 100)  # between h = 0.01 and 0.001, not at h = 0.1's 10 us
        only_e_pos = equal.lines_from(self.table(rows, cols), ["method", "partition"], ["e_pos"])
        self.assertLess(equal.cost_at(only_e_pos[("euler", "none")], 0.01).value, 100)

    def test_timed_costs_use_the_median_and_its_interval_when_present(self):
        cols = ["method", "partition", "parameter", "error", "time_us", "time_us_median", "time_us_ci95_low",
                "time_us_ci95_high", "status"]
        rows = [["rk4", "none", 0.1, 1e-2, 5, 10, 9, 12, "ok"], ["rk4", "none", 0.01, 1e-4, 50, 100, 90, 120, "ok"],
                ["rk4", "none", 0.001, "nan", 1, 1, 1, 1, "failed"]]
        lines = equal.lines_from(self.table(rows, cols), ["method", "partition"], ["error"])
        c = equal.cost_at(lines[("rk4", "none")], 1e-3)
        self.assertAlmostEqual(c.value, math.sqrt(10 * 100))
        self.assertAlmostEqual(c.low, math.sqrt(9 * 90))
        self.assertEqual(len(lines[("rk4", "none")]), 2)  # the failed point is not a point of the line


def band(verdict="multirate", factor=2.0, basis=("interpolated", "interpolated"), lo=None, hi=None):
    d = {"tau_m": 0.002, "separation": 5.0, "error_target": 1e-2, "verdict": verdict, "factor": factor,
         "best_single": "rk4", "best_single_basis": basis[0], "best_multirate_basis": basis[1]}
    if lo is not None:
        d.update(factor_ci95_low=lo, factor_ci95_high=hi)
    return d


class CrossoverBandTest(unittest.TestCase):
    """bands.csv as the study writes it, judged again by the one rule."""

    def test_a_factor_with_a_swept_point_as_bound_is_no_verdict(self):
        for basis in (("swept point", "interpolated"), ("interpolated", "swept point")):
            d = crossover.judge(band(factor=2.02, basis=basis))
            self.assertEqual(d["verdict"], "not at equal accuracy")
            self.assertTrue(math.isnan(d["factor"]))
            side = "best_single_cost" if basis[0] == "swept point" else "best_multirate_cost"
            self.assertEqual(d[side], "swept point")
        # ... and the headline cannot quote it.
        rows = [crossover.judge(band(factor=3.34, basis=("swept point", "interpolated")))]
        self.assertNotIn("3.34", crossover.headline(rows))

    def test_the_interval_decides_between_a_win_and_a_tie(self):
        self.assertEqual(crossover.judge(band(factor=1.5, lo=1.2, hi=1.9))["verdict"], "multirate")
        self.assertEqual(crossover.judge(band(factor=1.5, lo=1.05, hi=1.9))["verdict"], "tie")
        self.assertEqual(crossover.judge(band(verdict="single-rate", factor=0.5, lo=0.4, hi=0.6))["verdict"],
                         "single-rate")
        self.assertEqual(crossover.judge(band(verdict="single-rate", factor=0.5, lo=0.4, hi=0.95))["verdict"],
                         "tie")
        # No interval (older results): the 20 % band.
        self.assertEqual(crossover.judge(band(factor=1.15))["verdict"], "tie")
        self.assertEqual(crossover.judge(band(factor=1.25))["verdict"], "multirate")
        self.assertEqual(crossover.judge(band(verdict="unreached", factor=float("nan")))["verdict"],
                         equal.NOT_REACHED)


if __name__ == "__main__":
    unittest.main()
