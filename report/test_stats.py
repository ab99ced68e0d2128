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


if __name__ == "__main__":
    unittest.main()
