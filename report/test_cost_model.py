#!/usr/bin/python3
"""The cost model per macro step (issue 12, point 9) and the first-step error floor of
work-precision (point 5), on synthetic numbers."""

import unittest
from collections import OrderedDict

from quadmr_report.loading import Table
from quadmr_report.sections import cost_model, work_precision


def row(name, cpu_ns):
    return {"name": name, "run_name": name, "cpu_time": cpu_ns, "time_unit": "ns"}


class CostModelTest(unittest.TestCase):
    rows = {r["run_name"]: r for r in [
        row("BM_Rhs/full", 80.0), row("BM_Rhs/slow/paper", 76.0), row("BM_Rhs/fast/paper", 64.0),
        row("BM_RhsHeld/slow/paper", 40.0), row("BM_RhsHeld/fast/paper", 20.0), row("BM_RhsHold/paper", 60.0)]}

    def test_group_costs_are_over_the_full_rhs_and_hold_is_read_as_measured(self):
        c = cost_model.group_costs(self.rows, "paper")
        self.assertAlmostEqual(c["fast"], 0.8)
        self.assertAlmostEqual(c["fast_held"], 0.25)
        self.assertAlmostEqual(c["hold"], 0.5)  # BM_RhsHold less one held fast call
        self.assertIsNone(cost_model.group_costs(self.rows, "rates")["slow"])

    def test_macro_step_costs_and_savings_against_rk4(self):
        c = cost_model.group_costs(self.rows, "paper")
        lines = dict((label, (v, s)) for label, v, s in cost_model.predictions(c, 4, 8, 4, 4))
        # Component count: (8 + 4 x 4) / 12 = 2 against RK4's 4 steps x 4 = 16: 87.5 %.
        self.assertAlmostEqual(lines["component count (the limit)"][0], 2.0)
        self.assertAlmostEqual(lines["component count (the limit)"][1], 87.5)
        # Plain: 0.95 + 4 x 0.8 = 4.15.
        self.assertAlmostEqual(lines["plain group calls"][0], 4.15)
        # Held: hold 0.5 + slow 0.5 + 4 x 0.25 = 2.0.
        v, s = lines["slow states held (SPEC 1.5)"]
        self.assertAlmostEqual(v, 2.0)
        self.assertAlmostEqual(s, 100 * (1 - v / 16))


class TargetsTest(unittest.TestCase):
    def sentence(self, mr_ns):
        from quadmr_report.core import Section
        from quadmr_report.markup import esc
        rows = dict(CostModelTest.rows)
        rows["BM_Run/mr-euler-forward_H0.004_m4"] = row("BM_Run/mr-euler-forward_H0.004_m4", mr_ns)
        rows["BM_Run/rk4_h0.001"] = row("BM_Run/rk4_h0.001", 1.6e6)
        sec = Section("speedup", "Speed-up")
        c = cost_model.group_costs(rows, "paper")
        cost_model.targets(sec, rows, c, 0.001, 4, 2.0, 1 / 3.0, "paper")
        return "".join(esc(p) for p in sec.parts)

    def test_a_run_at_1_5x_its_limit_misses_by_0_2_and_says_why(self):
        # 1250 macro steps x 2 full RHS x 80 ns = 200 us is the limit.
        text = self.sentence(300e3)
        self.assertIn("1.5× its component limit (target &lt;= 1.3: missed by 0.2)", text)
        self.assertIn("81.2 % (target &gt;= 80 %: met)", text)
        self.assertIn("tanh per call", text)

    def test_a_run_within_1_3x_meets_both(self):
        text = self.sentence(240e3)
        self.assertIn("target &lt;= 1.3: met", text)
        self.assertNotIn("keeps it above", text)


class FirstStepFloorTest(unittest.TestCase):
    def table(self, mr_error):
        cols = ["method", "partition", "parameter", "error", "e_pos", "status"]
        rows = [["euler", "none", "0.1", "2.19", "0.027", "ok"],
                ["mr-euler-forward/m=2", "paper", "0.1", "2.19", "0.0198", "ok"],
                ["mr-euler-backward/m=4", "paper", "0.1", str(mr_error), "0.0265", "ok"],
                ["mr-euler-forward/m=2", "paper", "0.05", "0.5", "0.01", "ok"]]
        return Table(cols, OrderedDict((c, [r[i] for r in rows]) for i, c in enumerate(cols)))

    def test_every_run_at_euler_s_error_is_a_floor(self):
        floors = work_precision.first_step_floors(self.table(2.19))
        self.assertEqual(len(floors), 1)
        part, H, err, n, lo, hi = floors[0]
        self.assertEqual((part, H, err, n), ("paper", 0.1, 2.19, 2))
        self.assertAlmostEqual(lo, 0.0198)
        self.assertAlmostEqual(hi, 0.0265)

    def test_one_run_off_euler_s_error_is_no_floor(self):
        self.assertEqual(work_precision.first_step_floors(self.table(2.0)), [])


if __name__ == "__main__":
    unittest.main()
