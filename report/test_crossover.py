#!/usr/bin/python3
"""Section "Where multirate pays": the headline is generated from bands.csv (a win from a
separation on, or that multirate never pays), and the section draws its figures."""

import re
import unittest

from quadmr_report.sections import crossover
from reportcase import PageCase
from synthetic import write_crossover, write_csv


def row(tau, sep, target, verdict, factor, single="rk4"):
    return {"tau_m": tau, "separation": sep, "error_target": target, "verdict": verdict,
            "factor": factor, "best_single": single}


class HeadlineTest(unittest.TestCase):
    def test_a_win_names_the_first_separation_the_band_and_the_factors(self):
        rows = [row(0.02, 2.0, 1e-2, "tie", 1.1), row(0.002, 30.0, 1e-2, "multirate", 1.5),
                row(0.0005, 140.0, 1e-2, "multirate", 3.0), row(0.0005, 140.0, 1e-4, "single-rate", 0.5)]
        s = crossover.headline(rows)
        self.assertIn("Multirate pays", s)
        self.assertIn("at error 0.01 from separation 30 (tau_m = 0.002 s) on, by 1.5× there and up to 3×", s)
        self.assertNotIn("0.0001", s)

    def test_a_win_that_does_not_hold_at_larger_separations_is_not_a_crossover(self):
        rows = [row(0.02, 2.0, 1e-1, "multirate", 1.6), row(0.0005, 140.0, 1e-1, "single-rate", 0.3)]
        s = crossover.headline(rows)
        self.assertTrue(s.startswith("Multirate wins only in isolated cases"), s)
        self.assertIn("at error 0.1 only at separation 2 (tau_m = 0.02 s), by up to 1.6×, not at every "
                      "larger separation", s)

    def test_no_win_says_multirate_does_not_pay_with_its_best_factor(self):
        rows = [row(0.02, 2.0, 1e-2, "tie", 1.1), row(0.0005, 140.0, 1e-2, "single-rate", 0.25, "cvode")]
        s = crossover.headline(rows)
        self.assertIn("Multirate does not pay here", s)
        self.assertIn("best factor is 1.1×", s)
        self.assertIn("at the largest separation, 140 (tau_m = 0.0005 s), the best single-rate method "
                      "(cvode) is still 4× cheaper at error 0.01", s)

    def test_a_band_only_one_kind_reaches_is_no_comparison(self):
        s = crossover.headline([row(0.02, 2.0, 1e-2, "single-rate", float("nan"))])
        self.assertIn("no comparison at equal accuracy", s)


class CrossoverSectionTest(PageCase):
    def section(self, page):
        m = re.search(r'<h2 id="crossover">(.*?)</section>', page, re.S)
        self.assertIsNotNone(m, "no crossover section")
        return m.group(1)

    def test_section_has_the_headline_and_its_figures(self):
        page, _ = self.build()
        sec = self.section(page)
        self.assertIn("Multirate pays", sec)
        self.assertIn("separation 5 (tau_m = 0.002 s)", sec)
        self.assertEqual(len(re.findall(r"<img ", sec)), 2)
        self.assertImagesExist(page)

    def test_without_a_win_the_headline_says_so(self):
        write_crossover(self.results, win_from=0.0)
        sec = self.section(self.build()[0])
        self.assertIn("Multirate does not pay here", sec)

    def test_failed_points_are_tabled_by_reason_and_bound(self):
        import os
        write_csv(os.path.join(self.results, "crossover", "failure_groups.csv"),
                  ["reason", "bound", "points", "tau_m_values", "methods", "min_step_over_bound",
                   "max_step_over_bound"],
                  [["state blew up", "explicit fast substep H/m above the rotor lag's stability limit "
                    "2 tau_m (explicit Euler)", 7, "0.0005 0.0001", "mr-euler-forward/m=4 on rotors", 1.25, 25],
                   ["inner stepper failed (ARK_INNERSTEP_FAIL)", "none", 2, "0.0001", "arkode-mri", "nan", "nan"]])
        sec = self.section(self.build()[0])
        self.assertIn("9 swept points failed; 7 of them crossed a step bound", sec)
        self.assertIn("stability limit 2 tau_m", sec)
        self.assertIn("ARK_INNERSTEP_FAIL", sec)
        # Most points first.
        self.assertLess(sec.index("state blew up"), sec.index("inner stepper failed"))


if __name__ == "__main__":
    unittest.main()
