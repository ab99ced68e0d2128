#!/usr/bin/python3
"""The statistics module: Welch's test through scipy.stats, Pareto fronts."""

import math
import unittest

import numpy as np

from quadmr_report import equal, stats


class StatisticsTest(unittest.TestCase):
    def test_welch_on_a_hand_computed_case(self):
        # means 5 and 3, variances 2.5 and 2.5, n = 5: t = -2 / 1 = -2, dof = 8.
        t, dof, p = stats.welch_one_sided([3, 4, 5, 6, 7], [1, 2, 3, 4, 5])
        self.assertAlmostEqual(t, -2.0, places=12)
        self.assertAlmostEqual(dof, 8.0, places=12)
        self.assertAlmostEqual(p, 0.040258, places=5)  # P(T_8 <= -2)

    def test_welch_with_unequal_variances_uses_satterthwaite_dof(self):
        # var 2.5 / 5 = 0.5 and var 10 / 5 = 2: dof = 2.5^2 / (0.5^2/4 + 2^2/4) = 6.25 / 1.0625.
        t, dof, p = stats.welch_one_sided([3, 4, 5, 6, 7], [-1, 1, 3, 5, 7])
        self.assertAlmostEqual(t, -2.0 / math.sqrt(2.5), places=12)
        self.assertAlmostEqual(dof, 6.25 / 1.0625, places=12)
        self.assertLess(p, 0.5)

    def test_welch_higher_error_with_the_model_is_not_significant(self):
        t, _, p = stats.welch_one_sided([1, 2, 3, 4, 5], [3, 4, 5, 6, 7])
        self.assertGreater(t, 0)
        self.assertGreater(p, 0.5)

    def test_welch_needs_two_values_per_side(self):
        self.assertIsNone(stats.welch_one_sided([1.0], [1.0, 2.0]))

    def test_pareto_keeps_only_undominated_points(self):
        cost = np.array([1.0, 2.0, 3.0, 4.0])
        err = np.array([1e-1, 1e-1, 1e-3, 1e-2])
        self.assertEqual(list(stats.pareto(cost, err)), [0, 2])


class TieRuleTest(unittest.TestCase):
    """Table 2's mean times: the mean with its 95 % interval, judged by equal's rule."""

    def test_without_an_interval_within_20_percent_is_a_tie(self):
        self.assertEqual(equal.verdict_of(equal.mean_cost(100.0), equal.mean_cost(119.0)), "tie")
        self.assertEqual(equal.verdict_of(equal.mean_cost(100.0), equal.mean_cost(121.0)), "a")
        self.assertEqual(equal.verdict_of(equal.mean_cost(121.0), equal.mean_cost(100.0)), "b")

    def test_the_interval_of_the_means_decides(self):
        # 10 runs, std 5 %: half-width 1.96 * 5 / sqrt(10) = 3.1; 100 against 118: [1.11, 1.25] -> a win.
        self.assertEqual(equal.verdict_of(equal.mean_cost(100.0, 5.0, 10), equal.mean_cost(118.0, 5.9, 10)), "a")
        # std 20 %: the interval reaches below 1.1 -> a tie, though the factor is 1.3.
        self.assertEqual(equal.verdict_of(equal.mean_cost(100.0, 20.0, 10), equal.mean_cost(130.0, 26.0, 10)), "tie")


class EqualAccuracyTest(unittest.TestCase):
    def test_cost_is_interpolated_log_log_on_the_curve(self):
        # error = cost^-1 through (10, 0.1) and (1000, 0.001): error 0.01 costs 100.
        self.assertAlmostEqual(stats.cost_at_error([0.1, 0.001], [10.0, 1000.0], 0.01), 100.0, places=9)

    def test_outside_the_curve_is_none_not_an_extrapolation(self):
        self.assertIsNone(stats.cost_at_error([0.1, 0.001], [10.0, 1000.0], 1e-4))

    def test_families(self):
        self.assertEqual(stats.family("mr-euler-forward/m=4"), stats.family("mr-euler-interp/m=2"))
        self.assertNotEqual(stats.family("rk4"), stats.family("euler"))
        self.assertEqual(stats.family("arkode-mri/MIS_KW3"), "arkode-mri")


if __name__ == "__main__":
    unittest.main()
