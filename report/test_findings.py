#!/usr/bin/python3
""""What we found" is generated from the numbers: feed results where multirate (and
forward) win strictly and where they tie, and read the sentences."""

import os
import re
import shutil
import unittest

from reportcase import PageCase
from synthetic import write_hmax, write_wp_race


def findings(page):
    m = re.search(r'<h2 id="findings">(.*?)</section>', page, re.S)
    return re.sub(r"<[^>]+>", " ", m.group(1)) if m else ""


class FindingsTest(PageCase):
    def setUp(self):
        super().setUp()
        # Only what the findings read: the page builds faster, the rest becomes notes.
        for study in ("control", "bench", "worst-variable", "table2"):
            shutil.rmtree(os.path.join(self.results, study))
        for name in ("rho.csv", "region.csv"):
            os.remove(os.path.join(self.results, "stability", name))

    def found(self, forward_factor, forward_lead):
        write_wp_race(self.results, forward_factor)
        write_hmax(self.results, forward_lead)
        page, _ = self.build(strict=False)
        return " ".join(findings(page).split())

    def test_a_strict_multirate_win_is_recommended_with_its_factor(self):
        text = self.found(0.5, 0.3)
        self.assertIn("Which integrator, at which accuracy", text)
        # Every run of rk4 and mr-euler is already at error <= 1e-1: SPEC 3's cost to reach it is
        # each line's loosest run (the setting as run, "="), and mr-euler wins there by the same 2x.
        self.assertIn("e_pos ≤ 0.1: use mr-euler-forward/m=2 on rates (parameter = 0.1), cheaper than the best other "
                      "family, rk4, by 2× (no interval).", text)
        self.assertIn("e_pos from 0.01 to 0.0001: use mr-euler-forward/m=2 on rates (parameter ≈ 0.0707), cheaper than "
                      "the best other family, rk4, by 2× (no interval).", text)
        self.assertIn("forward is strictly largest in 6 of 6 cases, ties (within 0.1 %) in 0 and is beaten in 0", text)
        self.assertIn("3 cases left out", text)  # partition none at m = 1, 2, 4
        self.assertIn("Largest hmax, case by case: paper: forward at m = 1 (0.13 s), 2 (0.13 s) and 4 (0.13 s)", text)

    def test_a_tie_is_said_as_a_tie(self):
        text = self.found(0.9, 0.0)
        # from 0.1 on: each line reaches 1e-1 at its loosest run (SPEC 3's revised rule)
        self.assertIn("e_pos from 0.1 to 0.0001: mr-euler-forward/m=2 on rates and rk4 tie (1.11× (no interval)); "
                      "either will do.", text)
        self.assertNotIn("use mr-euler", text)
        self.assertIn("Largest hmax, case by case: paper: a tie at m = 1, 2 and 4", text)
        self.assertIn("does not hold by hmax: forward is strictly largest in 0 of 6 cases, ties (within 0.1 %) in 6",
                      text)

    def test_the_cheapest_partition_changes_with_the_data(self):
        text = self.found(0.5, 0.3)
        self.assertIn("Cheapest multirate partition at equal accuracy (any strategy and m): e_pos = 1e-1: rates "
                      "(mr-euler-forward/m=2, 50 µs); e_pos = 1e-2: rates", text)


if __name__ == "__main__":
    unittest.main()
