#!/usr/bin/python3
"""The stability verdict: strict wins, ties and losses counted apart; cases where the
strategies coincide by construction left out."""

import unittest

from quadmr_report.sections import stability

NAMES = ["partition", "m"]


def groups(forward, others, partitions=("paper",), ms=("2",)):
    return {(p, m): {"forward": forward, "interp": others, "backward": others} for p in partitions for m in ms}


class ClaimTest(unittest.TestCase):
    def test_forward_strictly_largest_is_a_win(self):
        c = stability.claim_counts(groups(0.2, 0.1), NAMES, 0.01)
        self.assertEqual((len(c["win"]), len(c["tie"]), len(c["loss"])), (1, 0, 0))
        s = stability.claim_sentence(c, "hmax", NAMES, "(within 0.1 %)")
        self.assertIn("\"Forward has the largest stability region\" holds by hmax: forward is strictly largest in "
                      "1 of 1 cases", s)

    def test_equal_values_are_ties_and_the_claim_does_not_hold(self):
        c = stability.claim_counts(groups(0.1, 0.1004), NAMES, 0.01)
        self.assertEqual((len(c["win"]), len(c["tie"]), len(c["loss"])), (0, 1, 0))
        self.assertIn("does not hold by hmax: forward is strictly largest in 0 of 1 cases, ties (within 0.1 %) in 1",
                      stability.claim_sentence(c, "hmax", NAMES, "(within 0.1 %)"))

    def test_partition_none_is_left_out_by_construction(self):
        c = stability.claim_counts(groups(0.1, 0.1, partitions=("none", "linear2:none", "paper")), NAMES, 0.01)
        self.assertEqual(sorted(c["excluded"]), [("linear2:none", "2"), ("none", "2")])
        self.assertEqual(len(c["tie"]), 1)

    def test_a_partition_under_two_names_counts_once(self):
        # `suggested` with attitude's fast states: 2 partitions x 2 m are 2 cases, not 4.
        sets = {"attitude": frozenset("phi theta psi p q r".split()), "paper": frozenset("vx vy q r".split()),
                "suggested": frozenset("r q p psi theta phi".split())}
        alias = stability.same_partitions(["attitude", "paper", "suggested"], sets)
        self.assertEqual(alias, {"suggested": "attitude"})
        g = groups(0.2, 0.1, partitions=("attitude", "suggested"), ms=("2", "4"))
        c = stability.claim_counts(g, NAMES, 0.01, alias=alias)
        self.assertEqual(sorted(c["win"]), [("attitude", "2"), ("attitude", "4")])
        self.assertEqual(len(stability.claim_counts(g, NAMES, 0.01)["win"]), 4)  # without: counted twice
        # A different fast set is a case of its own.
        self.assertEqual(stability.same_partitions(["attitude", "paper"], sets), {})

    def test_at_m_1_interp_counts_as_backward(self):
        # interp larger than forward at m = 1 does not count: it is backward's formula there.
        g = {("paper", "1"): {"forward": 0.2, "interp": 0.3, "backward": 0.1}}
        c = stability.claim_counts(g, NAMES, 0.001)
        self.assertEqual(c["win"], [("paper", "1")])
        g = {("paper", "2"): {"forward": 0.2, "interp": 0.3, "backward": 0.1}}
        self.assertEqual(stability.claim_counts(g, NAMES, 0.001)["loss"], [("paper", "2")])

    def test_leaders_sentence_names_the_real_winner_per_partition(self):
        g = {("paper", "2"): {"forward": 0.15, "interp": 0.16, "backward": 0.13},
             ("paper", "4"): {"forward": 0.15, "interp": 0.19, "backward": 0.13}}
        c = stability.claim_counts(g, NAMES, 0.001)
        self.assertEqual(stability.leaders_sentence(g, c, NAMES),
                         "Largest hmax, case by case: paper: interp at m = 2 (0.16 s) and 4 (0.19 s).")


class FakeReport:
    def __init__(self):
        self.facts = {}


class FakeSection:
    def __init__(self):
        self.parts = []

    def add(self, *parts):
        self.parts.extend(parts)


class RegionVerdictTest(unittest.TestCase):
    def verdict(self, forward, strict_forward, cell):
        rep, sec = FakeReport(), FakeSection()
        areas = {("1",): {"forward": forward, "interp": 0.50, "backward": 0.50}}
        strict = {("1",): {"forward": strict_forward, "interp": 0.50, "backward": 0.50}}
        stability.region_verdict(rep, sec, areas, strict, cell, ["m"])
        return rep.facts["claim_region"]

    def test_a_margin_of_one_grid_cell_is_within_grid_resolution(self):
        counts, sentence = self.verdict(0.5025, 0.5025, 0.0025)
        self.assertEqual(len(counts["tie"]), 1)
        self.assertIn("within grid resolution, 0.25 percentage points", sentence)

    def test_a_margin_of_many_cells_is_a_strict_win(self):
        counts, _ = self.verdict(0.60, 0.60, 0.0025)
        self.assertEqual(len(counts["win"]), 1)

    def test_a_verdict_that_flips_between_le_and_lt_is_a_tie(self):
        # rho = 1 exactly on a grid row: forward's share drops by 2 % with rho < 1, the tolerance grows with it.
        counts, _ = self.verdict(0.51, 0.49, 0.0025)
        self.assertEqual(len(counts["tie"]), 1)


if __name__ == "__main__":
    unittest.main()
