#!/usr/bin/python3
"""The findings section's summaries of other sections' numbers."""

import unittest

from quadmr_report.sections import findings


class FindingsTest(unittest.TestCase):
    def test_consecutive_decades_with_one_winner_merge(self):
        record = [(0, "euler", "euler"), (-1, "rk4", "rk4"), (-2, "rk4", "rk4"), (-3, "cvode/BDF", "cvode/BDF")]
        self.assertEqual(findings.band_runs(record),
                         [[0, 0, "euler", "euler"], [-1, -2, "rk4", "rk4"], [-3, -3, "cvode/BDF", "cvode/BDF"]])


if __name__ == "__main__":
    unittest.main()
