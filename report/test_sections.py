#!/usr/bin/python3
"""Sentences of single sections, fed small inputs directly."""

import unittest
from collections import OrderedDict

import numpy as np

from quadmr_report.markup import confidence
from quadmr_report.sections import speedup, table2, worst_variable


class WorstVariableTest(unittest.TestCase):
    def series(self, peak):
        t = np.array([0.0, 0.1, 0.2, 0.3])
        return OrderedDict([("baseline", (t, np.array([0.0, -0.4, -0.2, 0.0]))),
                            ("multirate", (t, np.array([0.0, -peak, 0.3, 0.0])))])

    def test_an_overshoot_is_stated_with_its_factor_and_unit(self):
        s = worst_variable.overshoot_sentence(self.series(1.2), "p")
        self.assertEqual(s, "The multirate p overshoots: its largest |p| is 1.2 rad/s at t = 0.1 s, 3× the "
                            "baseline's 0.4 rad/s.")

    def test_no_overshoot_says_so(self):
        self.assertIn("does not exceed", worst_variable.overshoot_sentence(self.series(0.4), "p"))


class ConfidenceTest(unittest.TestCase):
    def test_a_tiny_p_is_never_100_percent(self):
        self.assertEqual(confidence(1e-20), "p < 1e-16")
        self.assertEqual(confidence(1e-9), "p = 1e-09")
        self.assertEqual(confidence(0.014), "98.60 %")


class Table2Test(unittest.TestCase):
    def test_rows_pair_with_the_paper_only_at_the_same_H_and_m(self):
        paper = {"forward": [{"case": 5, "strategy": "forward", "H": 0.1, "m": 2, "e_pos": 0.16, "time_us": 147.1}]}
        ours = {"forward": [{"strategy": "forward", "H": "0.05", "m": "2", "e_pos_paper": "0.01",
                             "time_us_mean": "20"}]}
        _, pairs = table2.table2_rows(paper, ours)
        self.assertEqual([(p is not None, o is not None) for _, p, o in pairs], [(True, False), (False, True)])
        ours["forward"][0]["H"] = "0.1"
        _, pairs = table2.table2_rows(paper, ours)
        self.assertEqual([(p is not None, o is not None) for _, p, o in pairs], [(True, True)])

    def test_doubling_ratio_is_m4_over_m2_at_the_same_H(self):
        rows = [{"strategy": "forward", "H": 0.1, "m": 2, "t": 10.0}, {"strategy": "forward", "H": 0.1, "m": 4, "t": 15.0},
                {"strategy": "forward", "H": 0.05, "m": 4, "t": 99.0}]
        self.assertEqual(table2.doubling_ratios(rows, "e", "t"), [1.5])


class SpeedupTest(unittest.TestCase):
    def test_the_gap_between_two_errors_in_orders_of_magnitude(self):
        self.assertAlmostEqual(speedup.magnitude_gap(7.4e-4, 1.4e-11), 7.72, places=2)
        self.assertIsNone(speedup.magnitude_gap(0.0, 1e-3))


if __name__ == "__main__":
    unittest.main()
