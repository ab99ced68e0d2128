#!/usr/bin/python3
"""Equal-accuracy verdicts of the work-precision section: each method's cost at a decade
interpolated on its own points (SPEC 3), the tie rule, the other-family runner-up, sweeps
that stop short."""

import unittest

from quadmr_report import stats
from quadmr_report.sections import accuracy


def line(method, cost, partition="none", spread=None, lo_err=5e-3, hi_err=2e-2):
    """Two points of one method bracketing 1e-2 whose log-log interpolation there is `cost`."""
    out = []
    for err, c in ((hi_err, cost / 2), (lo_err, cost * 2)):
        lo, hi = (c * (1 - spread), c * (1 + spread)) if spread is not None else (None, None)
        out.append(dict(label=accuracy.point_label(method, partition), method=method,
                        family=stats.family(method, partition), partition=partition, err=err, cost=c, low=lo,
                        high=hi, parameter=c))
    return out


class DecadeVerdictTest(unittest.TestCase):
    def test_a_strict_win_names_the_winner_and_the_factor(self):
        pts = line("rk4", 100.0) + line("mr-euler-forward/m=2", 40.0, "rates")
        v = accuracy.decade_verdict(pts, -2)
        self.assertEqual(v["verdict"], "win")
        self.assertEqual(v["win"]["method"], "mr-euler-forward/m=2")
        self.assertAlmostEqual(v["win"]["cost"], 40.0)
        s = accuracy.verdict_sentence(v, "e_pos", "µs")
        self.assertTrue(s.startswith("e_pos = 1e-2: cheapest is mr-euler-forward/m=2 on rates"), s)
        self.assertIn("needs 100 µs, factor 2.5× (no interval)", s)

    def test_costs_within_20_percent_without_an_interval_are_a_tie(self):
        pts = line("rk4", 100.0) + line("mr-euler-forward/m=2", 90.0, "rates")
        v = accuracy.decade_verdict(pts, -2)
        self.assertEqual(v["verdict"], "tie")
        self.assertIn("tie between mr-euler-forward/m=2 on rates", accuracy.verdict_sentence(v, "e_pos", "µs"))

    def test_the_interval_decides(self):
        # 100 / 70 = 1.43; with +-5 % the interval [1.29, 1.58] lies beyond 1.1: a win.
        pts = line("rk4", 100.0, spread=0.05) + line("euler", 70.0, spread=0.05)
        self.assertEqual(accuracy.decade_verdict(pts, -2)["verdict"], "win")
        # with +-25 % it reaches down to 0.86: a tie.
        pts = line("rk4", 100.0, spread=0.25) + line("euler", 70.0, spread=0.25)
        self.assertEqual(accuracy.decade_verdict(pts, -2)["verdict"], "tie")

    def test_the_runner_up_is_another_family(self):
        # mr-euler-interp is cheaper than rk4 but the same family as the winner: rk4 is the runner-up.
        pts = (line("mr-euler-forward/m=2", 10.0, "rates") + line("mr-euler-interp/m=2", 11.0, "rates")
               + line("rk4", 50.0))
        v = accuracy.decade_verdict(pts, -2)
        self.assertEqual(v["runner"]["method"], "rk4")
        self.assertEqual(v["verdict"], "win")

    def test_a_method_more_accurate_than_the_decade_reaches_it_at_its_cheapest_run(self):
        # SPEC 3's cost to reach error <= E: rk4's two runs are both far below 1e-2, so its
        # cost there is its cheapest run's (2.5 at e 1e-4), and it beats euler's 100.
        pts = line("rk4", 5.0, lo_err=1e-6, hi_err=1e-4) + line("euler", 100.0)
        v = accuracy.decade_verdict(pts, -2)
        self.assertEqual(v["win"]["method"], "rk4")
        self.assertAlmostEqual(v["win"]["cost"], 2.5)
        self.assertEqual(v["runner"]["method"], "euler")
        self.assertEqual(v["verdict"], "win")
        self.assertAlmostEqual(v["ratio"], 40.0)

    def test_a_sweep_that_stops_short_is_named(self):
        # euler is far cheaper but its finest step only reaches 3e-2: it is not compared at 1e-2.
        pts = line("rk4", 100.0) + line("cvode/BDF", 300.0) + line("euler", 5.0, lo_err=3e-2, hi_err=1e-1)
        s = accuracy.verdict_sentence(accuracy.decade_verdict(pts, -2), "e_pos", "µs")
        self.assertIn("euler's sweep stops short (its best error 0.03", s)

    def test_decades_start_at_1e_minus_1(self):
        pts = line("rk4", 100.0, lo_err=5e-3, hi_err=2.0)
        self.assertEqual([v["k"] for v in accuracy.decade_verdicts(pts)], [-1, -2])


class PartitionTest(unittest.TestCase):
    def test_cheapest_partition_and_whether_the_rule_predicted_it(self):
        pts = (line("mr-euler-forward/m=2", 10.0, "attitude") + line("mr-euler-forward/m=4", 30.0, "suggested")
               + line("mr-euler-forward/m=2", 1.0, "none"))
        s = accuracy.partition_sentence(pts, "e_pos", "suggested", [-2])
        self.assertEqual(s, "e_pos = 1e-2: attitude (mr-euler-forward/m=2, 10 µs); the suggested partition ranks 2 of 2")
        s = accuracy.partition_sentence(pts, "e_pos", "attitude", [-2])
        self.assertTrue(s.endswith("the suggested partition is it"), s)


if __name__ == "__main__":
    unittest.main()
