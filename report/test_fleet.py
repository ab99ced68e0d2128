#!/usr/bin/python3
"""Section "Fleets" (study `fleet`, issue 34) and its "Use this when" rows, from a synthetic
fleet result at N = 10^4: mr-fleet 12x cheaper than rk4 at active 0.01 (target 10x: met),
2x at 0.1 (target 3x: not met), 0.9x at 1 (within 1.2x: met, the interval's low end 0.85
is above 1/1.2); batched euler at 30 ns per vehicle-step (target 35 ns: met) and 1.05x
from 10^4 to 10^5 (within 10 %: met), rk4 1.2x (not met)."""

import os
import shutil
import unittest

from quadmr_report.sections import fleet
from reportcase import PageCase
from synthetic import (COSTS_HEADER, FACTORS, POINTS_HEADER, VERDICTS_HEADER, cost_rows, point_rows,  # noqa: F401
                       verdict_rows, write_fleet)

def as_dicts(header, rows):
    return [dict(zip(header, [str(v) for v in r])) for r in rows]


class FleetUnitTest(unittest.TestCase):
    def test_targets_are_met_by_the_factors_low_end(self):
        checks = fleet.target_checks(as_dicts(VERDICTS_HEADER, verdict_rows()))
        self.assertEqual([(a, met) for a, _, _, met in checks], [(0.01, True), (0.1, False), (1.0, True)])
        texts = [fleet.target_sentence(*c) for c in checks]
        self.assertIn("mr-fleet/bs32 over rk4 is 12× [11, 13]", texts[0])
        self.assertIn("at least 10× cheaper", texts[0])
        self.assertTrue(texts[1].endswith("not met."), texts[1])
        self.assertIn("within 1.2× of the best single-rate line: met", texts[2])

    def test_no_verdict_at_the_target_size_is_said_not_met_or_measured(self):
        checks = fleet.target_checks(as_dicts(VERDICTS_HEADER, verdict_rows(n=1000)))
        self.assertTrue(all(met is None for _, _, _, met in checks))
        self.assertIn("no verdict at N = 10000", fleet.target_sentence(*checks[0]))

    def test_cost_growth_from_ten_to_a_hundred_thousand(self):
        costs = as_dicts(COSTS_HEADER, cost_rows())
        self.assertAlmostEqual(fleet.cost_growth(costs, "euler"), 1.05)
        self.assertAlmostEqual(fleet.cost_growth(costs, "rk4"), 1.2)
        self.assertIsNone(fleet.cost_growth(costs, "heun"))


class FleetPageTest(PageCase):
    def test_the_section_and_a_use_this_when_row_per_active_fraction(self):
        write_fleet(self.results)
        page, _ = self.build()
        self.assertInPage("Fleets: few vehicles manoeuvre", page)
        self.assertInPage("active 0.01: mr-fleet/bs32 over rk4 is 12× [11, 13]", page)
        self.assertInPage("batched euler at N = 10000: 30 ns per vehicle-step", page)
        # The same bands in RHS equivalents (half the wall-time factor in the synthetic rows): 12x -> 6x.
        self.assertInPage("<td>multirate: 6× (rk4 / mr-fleet/bs32)</td>", page)
        self.assertInPage("In RHS equivalents: single-rate: 0.45× (rk4 / mr-fleet/bs32).", page)
        self.assertInPage("target ≤ 35 ns: met", page)
        self.assertInPage("euler: N = 100000 against N = 10000, 1.05× per vehicle-step (target within 10 %: met)", page)
        self.assertInPage("rk4: N = 100000 against N = 10000, 1.2× per vehicle-step (target within 10 %: not met)", page)
        for a in ("0.01", "0.1", "1"):
            self.assertInPage("fleet (SPEC 1.8) (swarm): fleet, N = 10000, active %s" % a, page)
        # At active 0.01 and e_pos <= 1e-3 mr-fleet (rtol 1e-3, 100 us) wins over rk4 (1200 us), 12x.
        with open(os.path.join(self.results, "advice.csv"), encoding="utf-8") as f:
            rows = [line for line in f if "active 0.01" in line and ",0.001," in line]
        self.assertEqual(len(rows), 1, rows)
        self.assertIn("mr-fleet/bs32", rows[0])
        self.assertIn("winner", rows[0])

    def test_without_fleet_results_the_section_says_what_to_run(self):
        shutil.rmtree(os.path.join(self.results, "fleet"))
        page, _ = self.build()
        self.assertInPage("Fleets: few vehicles manoeuvre", page)
        self.assertInPage("fleet", page)
        self.assertNotInPage("fleet (SPEC 1.8) (swarm)", page)


if __name__ == "__main__":
    unittest.main()
