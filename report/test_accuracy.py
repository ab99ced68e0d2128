#!/usr/bin/python3
"""Equal-accuracy verdicts: the tie rule, the other-family runner-up, sweeps that stop short."""

import unittest

from quadmr_report.sections import accuracy


def pt(method, err, cost, partition="none", spread=0.0):
    from quadmr_report import stats
    return dict(label=accuracy.point_label(method, partition), method=method, family=stats.family(method),
                partition=partition, err=err, cost=cost, spread=spread, parameter="")


class DecadeVerdictTest(unittest.TestCase):
    def test_a_strict_win_names_the_winner_and_the_factor(self):
        pts = [pt("rk4", 5e-3, 100.0), pt("mr-euler-forward/m=2", 5e-3, 40.0, "rates")]
        v = accuracy.decade_verdict(pts, -2)
        self.assertEqual(v["verdict"], "win")
        self.assertEqual(v["win"]["method"], "mr-euler-forward/m=2")
        s = accuracy.verdict_sentence(v, "e_pos", "µs")
        self.assertTrue(s.startswith("e_pos ≤ 1e-2: cheapest is mr-euler-forward/m=2 on rates"), s)
        self.assertIn("(2.5× more)", s)

    def test_costs_within_20_percent_are_a_tie_not_a_win(self):
        pts = [pt("rk4", 5e-3, 100.0), pt("mr-euler-forward/m=2", 5e-3, 90.0, "rates")]
        v = accuracy.decade_verdict(pts, -2)
        self.assertEqual(v["verdict"], "tie")
        self.assertIn("tie between mr-euler-forward/m=2 on rates", accuracy.verdict_sentence(v, "e_pos", "µs"))

    def test_a_measured_spread_above_20_percent_widens_the_tie(self):
        pts = [pt("rk4", 5e-3, 100.0, spread=0.5), pt("euler", 5e-3, 70.0)]
        self.assertEqual(accuracy.decade_verdict(pts, -2)["verdict"], "tie")
        pts = [pt("rk4", 5e-3, 100.0), pt("euler", 5e-3, 70.0)]
        self.assertEqual(accuracy.decade_verdict(pts, -2)["verdict"], "win")

    def test_the_runner_up_is_another_family(self):
        # mr-euler-interp is cheaper than rk4 but the same family as the winner: rk4 is the runner-up.
        pts = [pt("mr-euler-forward/m=2", 5e-3, 10.0, "rates"), pt("mr-euler-interp/m=2", 5e-3, 11.0, "rates"),
               pt("rk4", 5e-3, 50.0)]
        v = accuracy.decade_verdict(pts, -2)
        self.assertEqual(v["runner"]["method"], "rk4")
        self.assertEqual(v["verdict"], "win")

    def test_a_sweep_that_stops_short_is_named(self):
        # euler is far cheaper but its finest step only reaches 3e-2: it is not compared at 1e-2.
        pts = [pt("rk4", 5e-3, 100.0), pt("cvode/BDF", 5e-3, 300.0), pt("euler", 3e-2, 5.0)]
        s = accuracy.verdict_sentence(accuracy.decade_verdict(pts, -2), "e_pos", "µs")
        self.assertIn("euler's sweep stops short (its best error 0.03", s)

    def test_decades_start_at_1e_minus_1(self):
        pts = [pt("rk4", 2.0, 1.0), pt("rk4", 0.5, 2.0), pt("rk4", 5e-3, 100.0)]
        self.assertEqual([v["k"] for v in accuracy.decade_verdicts(pts)], [-1, -2])  # 2.0 and 0.5 are not accuracies

    def test_bands_merge_decades_with_one_outcome_and_say_ties_as_ties(self):
        pts = [pt("rk4", 5e-4, 100.0), pt("mr-euler-forward/m=2", 5e-4, 95.0, "rates")]
        bands = accuracy.bands(accuracy.decade_verdicts(pts))
        self.assertEqual(len(bands), 1)
        s = accuracy.band_sentence(bands[0], "e_pos")
        self.assertEqual(s, "e_pos from 1e-1 down to 1e-3: mr-euler and rk4 tie (costs within the tie rule at "
                            "every decade of the band); either will do.")


class PartitionTest(unittest.TestCase):
    def test_cheapest_partition_and_whether_the_rule_predicted_it(self):
        pts = [pt("mr-euler-forward/m=2", 5e-3, 10.0, "attitude"), pt("mr-euler-forward/m=4", 5e-3, 30.0, "suggested"),
               pt("mr-euler-forward/m=2", 5e-3, 1.0, "none")]
        s = accuracy.partition_sentence(pts, "e_pos", "suggested", [-2])
        self.assertEqual(s, "e_pos ≤ 1e-2: attitude (mr-euler-forward/m=2, 10 µs); the suggested partition ranks 2 of 2")
        s = accuracy.partition_sentence(pts, "e_pos", "attitude", [-2])
        self.assertTrue(s.endswith("the suggested partition is it"), s)


if __name__ == "__main__":
    unittest.main()
