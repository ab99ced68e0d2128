#!/usr/bin/python3
"""The crossover's answer against the same-code baselines (esdirk / erk-adaptive) and CVODE,
in wall time and in RHS equivalents, from bands.csv's `*_over_same_code` / `*_over_cvode`
columns: the sentence counts the multirate wins that survive, a tie or a loss against the
baseline is never counted as surviving (the target table: test_targets.py).  Built from a synthetic bands.csv,
without figures."""

import os
import shutil
import tempfile
import unittest

from quadmr_report.loading import Results
from quadmr_report.sections import crossover
from reportcase import render_part
from synthetic import write_csv

NAN = float("nan")
HEADER = ["tau_m", "separation", "metric", "cost_measure", "error_target", "verdict", "best_single",
          "best_single_partition", "best_single_cost", "best_single_basis", "best_multirate",
          "best_multirate_partition", "best_multirate_cost", "best_multirate_basis", "factor", "tie_band",
          "factor_ci95_low", "factor_ci95_high", "equal_accuracy_verdict"]
BASE = ["baseline", "baseline_partition", "baseline_cost", "baseline_cost_ci95_low", "baseline_cost_ci95_high"]
HEADER_BASELINES = HEADER + [
    c for who in ("same_code", "cvode") for c in
    ["%s_%s" % (who, b) for b in BASE] + ["factor_over_%s" % who, "factor_over_%s_ci95_low" % who,
                                           "factor_over_%s_ci95_high" % who, "verdict_over_%s" % who]]


def band(tau, metric, measure, target, mr_cost, single_cost, same_code, cvode):
    """One bands.csv row: multirate mri-adaptive/dirk at mr_cost, the best single-rate line at
    single_cost; same_code = (name, cost, low, high) or None (not reached), cvode alike."""
    timed = measure == "time_us"
    f = single_cost / mr_cost
    v = "multirate" if (f / 1.2 if timed else f) > (1.1 if timed else 1.2) else "tie"
    row = [tau, 1 / (100 * tau), metric, measure, target, v, "cvode", "none", single_cost, "interpolated",
           "mri-adaptive/dirk", "rotors", mr_cost, "interpolated", f, 0.1 if timed else 0.2,
           f / 1.2 if timed else NAN, f * 1.2 if timed else NAN, v]
    for b in (same_code, cvode):
        if b is None:
            row += ["", "", NAN, NAN, NAN, NAN, NAN, NAN, "multirate"]
            continue
        name, cost, low, high = b
        fb = cost / mr_cost
        lo, hi = (low / (mr_cost * 1.1), high / (mr_cost / 1.1)) if timed else (NAN, NAN)
        wins = (lo > 1.1) if timed else fb > 1.2
        row += [name, "none", cost, low, high, fb, lo, hi, "multirate" if wins else "tie"]
    return row


class SameCodeTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="quadmr_same_code_")
        self.results, self.out = os.path.join(self.tmp, "results"), os.path.join(self.tmp, "out")

    def tearDown(self):
        shutil.rmtree(self.tmp)

    def write(self, rows, header=HEADER_BASELINES):
        write_csv(os.path.join(self.results, "crossover", "bands.csv"), header, rows)
        return Results(self.results).table("crossover", "bands.csv")

    def synthetic(self):
        """At both tau_m and every e_pos band (and the global error): multirate 100 µs, CVODE 300 µs
        (a 3x win, interval [2.5, 3.6]); esdirk 110 µs at tau_m = 0.5 ms (a tie: 1.1x) and 250 µs at
        5 ms (a win); in RHS equivalents CVODE 1000 evaluations against multirate's 2000 (a
        loss) and esdirk 8000 (a 4x win); at 1e-5 no esdirk run is that accurate."""
        rows = []
        for tau in (0.0005, 0.005):
            for metric in ("error", "e_pos"):
                for target in (1e-2, 1e-3, 1e-4, 1e-5):
                    es = None if target == 1e-5 else ("esdirk", 110.0 if tau == 0.0005 else 250.0, 105.0, 115.0)
                    if es and tau == 0.005:
                        es = ("esdirk", 250.0, 240.0, 260.0)
                    rows.append(band(tau, metric, "time_us", target, 100.0, 300.0, es, ("cvode", 300.0, 290.0, 310.0)))
                    es_n = None if target == 1e-5 else ("esdirk", 8000.0, 8000.0, 8000.0)
                    rows.append(band(tau, metric, "rhs_evals", target, 2000.0, 1000.0, es_n,
                                     ("cvode", 1000.0, 1000.0, 1000.0)))
        return self.write(rows)

    def test_a_win_over_the_best_single_rate_line_survives_only_where_it_wins_over_the_baseline(self):
        bands = self.synthetic()
        s = crossover.same_code_sentence(bands, "e_pos")
        # Wall time: 8 wins (2 tau_m x 4 bands); at 0.5 ms a tie with esdirk (3 bands), at 5 ms
        # a win (3 bands), 1e-5 at both tau_m without an esdirk run that accurate (2).
        self.assertIn("in wall time multirate wins 8 bands over the best single-rate line and of these 3 over the "
                      "same-code baseline too, 3 a tie with it, 2 where no same-code run is that accurate", s)
        # RHS equivalents: CVODE is cheaper than multirate: no win to survive.
        self.assertIn("in RHS equivalents multirate wins no band over the best single-rate line", s)
        self.assertIn("e_pos", s)

    def test_the_section_shows_the_sentence_and_the_findings_repeat_it(self):
        bands = self.synthetic()
        rep, html = render_part(self.results, self.out, lambda r, s: crossover.part_same_code(r, s, bands))
        self.assertIn("Against the same-code baseline and CVODE, in wall time and in RHS equivalents", html)
        self.assertIn("No target table: crossover/points.csv is missing", html)  # test_targets.py has one
        self.assertIn("in wall time multirate wins 8 bands", rep.facts["crossover_same_code"])

    def test_what_we_found_repeats_whether_a_multirate_win_survives(self):
        from quadmr_report.sections import findings

        sentence = crossover.same_code_sentence(self.synthetic(), "error")

        class Rep:
            facts = {"crossover": "Multirate pays.", "crossover_same_code": sentence}
        line, = findings.crossover_item(Rep())
        self.assertTrue(line.startswith("Crossover (rotor model): Multirate pays. Against the same-code baselines"), line)
        self.assertIn("in wall time multirate wins 8 bands over the best single-rate line and of these 3 over the "
                      "same-code baseline too", line)
        self.assertIn("in RHS equivalents multirate wins no band", line)

    def test_results_without_the_columns_say_so_and_have_no_table(self):
        bands = self.write([band(0.0005, "e_pos", "time_us", 1e-2, 100.0, 300.0, None, None)[:len(HEADER)]],
                           header=HEADER)
        self.assertEqual(crossover.same_code_sentence(bands, "e_pos"), "")


if __name__ == "__main__":
    unittest.main()
