#!/usr/bin/python3
"""The statistics module: Welch's test through scipy.stats, Pareto fronts."""

import math
import unittest

import numpy as np

from quadmr_report import stats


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
    def test_within_20_percent_is_a_tie(self):
        self.assertEqual(stats.cost_verdict(100.0, 119.0), "tie")
        self.assertEqual(stats.cost_verdict(100.0, 121.0), "a")
        self.assertEqual(stats.cost_verdict(121.0, 100.0), "b")

    def test_a_larger_spread_widens_the_tie(self):
        self.assertEqual(stats.cost_verdict(100.0, 140.0, 0.05, 0.45), "tie")
        self.assertEqual(stats.cost_verdict(100.0, 150.0, 0.05, 0.45), "a")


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
