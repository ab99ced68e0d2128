#!/usr/bin/python3
"""Section "Fleets" (study `fleet`, issue 34) and its "Use this when" rows, from a synthetic
fleet result at N = 10^4: mr-fleet 12x cheaper than rk4 at active 0.01 (target 10x: met),
2x at 0.1 (target 3x: not met), 0.9x at 1 (within 1.2x: met, the interval's low end 0.85
is above 1/1.2); batched euler at 30 ns per vehicle-step (target 35 ns: met) and 1.05x
from 10^4 to 10^5 (within 10 %: met), rk4 1.2x (not met)."""

import os
import unittest

from quadmr_report.sections import fleet
from reportcase import PageCase
from synthetic import write_csv, write_json

VERDICTS_HEADER = ["N", "active", "metric", "cost_measure", "error_target", "best_single_rate", "single_rate_cost",
                   "best_multirate", "multirate_cost", "factor", "factor_ci95_low", "factor_ci95_high", "tie_band",
                   "verdict"]
POINTS_HEADER = ["N", "active", "method", "partition", "parameter_name", "parameter", "status", "reason", "e_pos_max",
                 "e_pos_mean", "time_us", "time_us_median", "time_us_ci95_low", "time_us_ci95_high",
                 "time_us_ci_level", "rhs_evals", "rhs_evals_per_vehicle", "steps", "steps_rejected",
                 "vehicle_steps", "us_per_vehicle_step", "extended", "multirate"]
COSTS_HEADER = ["N", "active", "method", "parameter_name", "parameter", "status", "wall_s", "cpu_s", "runs", "steps",
                "vehicle_steps", "ns_per_vehicle_step", "cpu_ns_per_vehicle_step", "us_per_vehicle_simulated_s",
                "rhs_evals_per_vehicle", "peak_rss_mb", "class_histogram"]
# active -> (factor, low, high) of mr-fleet over rk4 at e_pos 1e-3
FACTORS = {0.01: (12.0, 11.0, 13.0), 0.1: (2.0, 1.8, 2.2), 1.0: (0.9, 0.85, 0.95)}


def verdict_rows(n=10000):
    rows = []
    for a, (f, lo, hi) in FACTORS.items():
        for metric in ("e_pos_max", "e_pos_mean"):
            for target in (1e-2, 1e-3):
                single = 1200.0
                rows.append([n, a, metric, "time_us", target, "rk4", single, "mr-fleet/bs32", single / f, f, lo, hi,
                             0.1, "multirate" if lo > 1.1 else ("single-rate" if hi < 1 / 1.1 else "tie")])
    return rows


def point_rows(n=10000):
    """rk4 (order 4 in h) and mr-fleet (error = rtol) whose costs at e_pos 1e-3 are in the ratio
    FACTORS[active] (rk4 reaches 1e-3 at its middle run, 1200 us; mr-fleet at rtol 1e-3)."""
    rows = []
    for a, (f, lo, hi) in FACTORS.items():
        for k, h in enumerate((0.02, 0.01, 0.005)):
            err, t = 1e-3 * (h / 0.01) ** 4, 1200.0 * 0.01 / h
            rows.append([n, a, "rk4", "none", "h", h, "ok", "", err, err / 3, t, t, 0.98 * t, 1.02 * t, 0.98,
                         4e6, 400, 100, 0, 1e6, 0.1, 0, 0])
        for tol in (1e-2, 1e-3, 1e-4):
            t = 1200.0 / f * (1e-3 / tol) ** (1 / 3)
            rows.append([n, a, "mr-fleet/bs32", "none", "rtol", tol, "ok", "", tol, tol / 3, t, t, 0.98 * t,
                         1.02 * t, 0.98, 1e6, 100, 50, 0, 6e5, 0.1, 0, 1])
    return rows


def cost_rows():
    rows = []
    for n, euler, rk4 in ((10000, 30.0, 100.0), (100000, 31.5, 120.0)):
        rows.append([n, 0.01, "euler", "h", 0.02, "ok", 1, 1, 3, 50, 50 * n, euler, euler, 1, 50, 100, ""])
        rows.append([n, 0.01, "rk4", "h", 0.02, "ok", 1, 1, 3, 50, 50 * n, rk4, rk4, 1, 200, 100, ""])
        rows.append([n, 0.01, "mr-fleet/bs32", "rtol", 1e-3, "ok", 1, 1, 3, 30, 31 * n, 400, 400, 1, 90, 100,
                     "%d 3 2 1" % (30 * n)])
    return rows


def write_fleet(root):
    d = os.path.join(root, "fleet")
    write_csv(os.path.join(d, "verdicts.csv"), VERDICTS_HEADER, verdict_rows())
    write_csv(os.path.join(d, "points.csv"), POINTS_HEADER, point_rows())
    write_csv(os.path.join(d, "costs.csv"), COSTS_HEADER, cost_rows())
    write_csv(os.path.join(d, "bands.csv"), ["N"], [[10000]])
    write_json(os.path.join(d, "meta.json"), {"configuration": {"quick": False}, "wall_time_s": 100.0,
                                              "status": "ok"})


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
        page, _ = self.build()
        self.assertInPage("Fleets: few vehicles manoeuvre", page)
        self.assertInPage("fleet", page)
        self.assertNotInPage("fleet (SPEC 1.8) (swarm)", page)


if __name__ == "__main__":
    unittest.main()
