#!/usr/bin/python3
"""Section "Where multirate pays": the headline is generated from bands.csv (a win from a
separation on, or that multirate never pays), issue 21's targets are stated against the
measurement (met, a tie, missed by how much and why), the published vehicles get their
advice per band, and the section draws its figures.  The section is built alone from a
crossover-only results folder (a whole page per test would cost seconds each)."""

import csv
import os
import re
import shutil
import tempfile
import unittest

from quadmr_report.loading import Results
from quadmr_report.sections import crossover
from reportcase import render_part
from synthetic import write_crossover, write_csv, write_json

NAN = float("nan")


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
        # A tie there whose medians favour multirate is not "single-rate is 0.89x cheaper".
        s = crossover.headline([row(0.02, 2.0, 1e-2, "tie", 1.05), row(0.0005, 140.0, 1e-2, "tie", 1.13, "cvode")])
        self.assertIn("the best multirate method is 1.13× cheaper than the best single-rate one (cvode) by the "
                      "medians, a tie by the rule at error 0.01", s)
        self.assertNotIn("still", s)

    def test_a_band_only_one_kind_reaches_is_no_comparison(self):
        s = crossover.headline([row(0.02, 2.0, 1e-2, "single-rate", float("nan"))])
        self.assertIn("no comparison at equal accuracy", s)


def band(tau, target, verdict, factor, lo=NAN, hi=NAN, single="cvode", mr="mri-adaptive", sep=139.0,
         s_par=1e-3, m_par=1e-3):
    """One judged e_pos band row, as band_rows() returns it."""
    d = {"tau_m": tau, "separation": sep, "error_target": target, "verdict": verdict, "factor": factor,
         "factor_ci95_low": lo, "factor_ci95_high": hi, "best_single": single, "best_single_partition": "none",
         "best_single_cost": 300.0, "best_single_parameter": s_par, "best_multirate": mr,
         "best_multirate_partition": "rotors" if mr else "", "best_multirate_cost": 300.0 / factor if mr and factor
         else NAN, "best_multirate_parameter": m_par, "best_single_basis": "interpolated",
         "best_multirate_basis": "interpolated"}
    return crossover.judge(d)


class Rows:
    """A stand-in for a results table: rows() only."""

    def __init__(self, rows):
        self._rows = rows

    def rows(self):
        return self._rows


def point(tau, method, partition, parameter, time_us, slow, fast, multirate, name="rtol"):
    return {"tau_m": str(tau), "method": method, "partition": partition, "parameter": str(parameter),
            "parameter_name": name, "time_us_median": str(time_us), "steps_slow": str(slow),
            "steps_fast": str(fast), "status": "ok", "multirate": str(multirate)}


class TargetTest(unittest.TestCase):
    def status(self, row, lead=1.0):
        return crossover.target_status(row, lead)

    def test_a_win_by_the_rule_meets_the_target(self):
        st, text = self.status(band(5e-4, 1e-2, "multirate", 2.0, 1.5, 2.5))
        self.assertEqual(st, crossover.MET)
        self.assertEqual(text, "met: multirate wins by 2× [1.5, 2.5]")

    def test_a_tie_is_undecided_with_the_medians_said(self):
        st, text = self.status(band(5e-4, 1e-3, "single-rate", 0.5, 0.2, 1.3))
        self.assertEqual(st, crossover.TIE)  # judged again: the interval reaches above 1/1.1
        self.assertIn("undecided: a tie by SPEC 3's rule", text)
        self.assertIn("by the medians missed by 2×", text)
        self.assertNotIn("noisy", text)
        st, text = self.status(band(5e-4, 1e-3, "tie", 0.05, 0.03, 3.2))
        self.assertIn("its ends are 107× apart: the repeated timings were noisy", text)

    def test_a_loss_misses_the_target_by_the_factor(self):
        st, text = self.status(band(5e-4, 1e-5, "single-rate", 0.25, 0.2, 0.3))
        self.assertEqual(st, crossover.MISSED)
        self.assertEqual(text, "missed by 4×: the best single-rate method wins")

    def test_a_lead_is_missed_by_a_smaller_win_by_a_tie_and_by_a_loss(self):
        st, text = self.status(band(5e-3, 1e-3, "multirate", 1.3, 1.2, 1.4), 1.5)
        self.assertEqual((st, text), (crossover.MISSED, "missed by 1.15×: multirate wins, but by less than the "
                                                        "1.5× asked"))
        st, text = self.status(band(5e-3, 1e-3, "tie", 1.0, 0.8, 1.2), 1.5)
        self.assertEqual((st, text), (crossover.MISSED, "missed by 1.5× (medians): a tie is no 1.5× lead"))
        # Medians beyond the lead, interval inside the tie: undecided, never "missed by 0.59×".
        st, text = self.status(band(5e-3, 1e-3, "tie", 2.56, 0.78, 9.06), 1.5)
        self.assertEqual((st, text), (crossover.TIE, "undecided: the medians lead by 2.56× (1.5× asked), but the "
                                                     "interval 2.56× [0.78, 9.06] reaches below 1.1: a tie by "
                                                     "SPEC 3's rule"))
        st, text = self.status(band(5e-3, 1e-3, "single-rate", 0.5, 0.4, 0.6), 1.5)
        self.assertEqual((st, text), (crossover.MISSED, "missed by 3×: the best single-rate method wins"))
        st, _ = self.status(band(5e-3, 1e-3, "multirate", 1.6, 1.5, 1.7), 1.5)
        self.assertEqual(st, crossover.MET)

    def test_a_band_one_kind_alone_reaches_and_an_unswept_tau_m(self):
        self.assertEqual(self.status(band(5e-4, 1e-5, "single-rate", NAN, mr="")),
                         (crossover.MISSED, "missed: no multirate method reaches the band"))
        self.assertEqual(self.status(band(5e-4, 1e-5, "multirate", NAN, single=""))[0], crossover.MET)
        self.assertEqual(self.status(None)[0], crossover.UNMEASURED)

    def test_items_state_target_measured_verdict_and_the_reasons_in_the_data(self):
        rows = [band(5e-4, 1e-2, "multirate", 2.0, 1.5, 2.5, mr="mr-euler-forward/m=2/exponential"),
                band(5e-4, 1e-3, "tie", 1.0, 0.8, 1.2),
                band(5e-4, 1e-5, "single-rate", 0.1, 0.08, 0.12, s_par=1e-5, m_par=1e-5)]
        points = [point(5e-4, "cvode", "none", 1e-5, 1000, 200, 200, 0),
                  point(5e-4, "mri-adaptive", "rotors", 1e-1, 9000, 100, 6000, 1),
                  point(5e-4, "mri-adaptive", "rotors", 1e-3, 9500, 150, 6100, 1),
                  point(5e-4, "mri-adaptive", "rotors", 1e-5, 10000, 180, 6500, 1),
                  point(5e-4, "mr-euler-forward/m=2/exponential", "rotors", 0.02, 750, 250, 500, 1, "H")]
        failures = [{"tau_m": "0.0005", "bound": "explicit fast substep H/m above the rotor lag's stability "
                     "limit 2 tau_m (explicit Euler)"}] * 3
        items = crossover.target_items(rows, crossover.Evidence(Rows(points), Rows(failures)))
        self.assertEqual([s for s, _ in items], [crossover.MET, crossover.TIE, crossover.MISSED, crossover.UNMEASURED])
        met, tie, missed, unswept = [t for _, t in items]
        self.assertTrue(met.startswith("tau_m = 0.5 ms (separation 139), e_pos ≤ 0.01: target: the best multirate "
                                       "method costs no more than the best single-rate one, CVODE and arkode-imex "
                                       "included; measured: best multirate mr-euler-forward/m=2/exponential on rotors "
                                       "150 µs, best single-rate cvode 300 µs, factor single / multirate 2× [1.5, 2.5], "
                                       "SPEC 3's verdict: win; met"), met)
        self.assertNotIn("Why", met)
        self.assertIn("SPEC 3's verdict: tie; undecided", tie)
        self.assertIn("SPEC 3's verdict: loss; missed by 10×: the best single-rate method wins. Why: the best "
                      "single-rate line is an adaptive implicit method (cvode)", missed)
        self.assertIn("cvode takes 200 steps at 5 µs each (rtol = 1e-05) and mri-adaptive on rotors takes 180 slow "
                      "steps (6500 fast) at 55.6 µs per slow step", missed)
        self.assertIn("3 of the 4 multirate points at this tau_m failed past the stability bound of an explicit fast "
                      "substep (explicit fast substep H/m above the rotor lag's stability limit 2 tau_m", missed)
        self.assertIn("flat at its three loosest tolerances (6000 to 6500 fast steps): there the tolerance does not "
                      "set the fast step", missed)
        self.assertNotIn("held by", missed)  # the cause is not in the data
        self.assertIn("an exponential macro step (phi1 of the fast block, first order) costs 3 µs on rotors against "
                      "5 µs per step of cvode", missed)
        # A tie the medians give to multirate does not call the single-rate method the right tool.
        tie_mr = crossover.reasons(band(5e-4, 1e-3, "tie", 1.05, 0.8, 1.3), crossover.Evidence())
        self.assertFalse(any("adaptive implicit method" in x for x in tie_mr), tie_mr)
        euler = crossover.reasons(band(5e-3, 1e-3, "single-rate", 0.44, 0.4, 0.5, single="euler", s_par=0.005),
                                  crossover.Evidence())
        self.assertEqual(euler, ["the explicit single-rate step (euler, h ≈ 0.005 s, h / tau_m = 1) is inside its "
                                 "stability bound on the rotor lag (2 tau_m): the lag does not force a small step"])
        self.assertEqual(unswept, "tau_m = 5 ms, e_pos ≤ 0.001: target: the best multirate method leads the best "
                                  "single-rate one by 1.5×; not measured: this tau_m is not in these results.")


def dominated(verdict, d_factor, d_lo, d_hi, kind="multirate", factor=1.66, lo=1.58, hi=2.4, target=1e-2,
              equal_accuracy=None, mr="mri-adaptive/dirk", mr_cost=179.0):
    """The crossover's e_pos band at tau_m = 0.5 ms where mri-adaptive/dirk's loosest tolerance
    1e-1 is already at e_pos 2.7e-4 and costs 179 µs against cvode's 297 µs: SPEC 3's cost to
    reach error <= 0.01 is that run's, so the study writes a multirate win at 1.66x and the
    dominance columns (the winner at a run more accurate than the band)."""
    d = {"tau_m": 5e-4, "separation": 139.0, "metric": "e_pos", "error_target": target, "verdict": verdict,
         "equal_accuracy_verdict": equal_accuracy or verdict, "factor": factor, "factor_ci95_low": lo,
         "factor_ci95_high": hi, "best_single": "cvode", "best_single_partition": "none", "best_single_cost": 297.0,
         "best_single_parameter": 1e-2, "best_multirate": mr,
         "best_multirate_partition": "rotors", "best_multirate_cost": mr_cost, "best_multirate_parameter": 0.1,
         "best_single_basis": "interpolated", "best_multirate_basis": "run",
         "dominates": kind, "dominant": "mri-adaptive/dirk", "dominant_partition": "rotors",
         "dominant_parameter_name": "rtol", "dominant_parameter": 0.1, "dominant_error": 2.7e-4,
         "dominant_cost": 179.0, "dominant_cost_ci95_low": 177.0, "dominant_cost_ci95_high": 186.0,
         "dominance_factor": d_factor, "dominance_factor_ci95_low": d_lo, "dominance_factor_ci95_high": d_hi}
    return crossover.judge(d)


class DominanceTest(unittest.TestCase):
    """A line that reaches the band at a run already more accurate than it, cheaper than the
    other kind's cost to reach the band (SPEC 3's revised rule): a win with its factor, and
    said that it dominates; never a loss or a not-reached."""

    TEXT = ("mri-adaptive/dirk on rotors reaches the band at a run more accurate than it (rtol = 0.1: e_pos 0.00027 "
            "at 179 µs [177, 186]), 1.66× [1.58, 2.4] cheaper than the best single-rate cvode's cost to reach it")

    def test_a_dominating_line_wins_with_its_factor(self):
        r = dominated("multirate", 1.66, 1.58, 2.4)
        self.assertEqual(r["verdict"], "multirate")
        self.assertEqual(r["equal_accuracy_verdict"], "multirate")  # judged again from the factor
        self.assertEqual(r["dominant_kind"], "multirate")
        self.assertEqual(crossover.dominant_text(r), self.TEXT)
        self.assertEqual(crossover.target_status(r, 1.0), (crossover.MET, "met: multirate wins by 1.66× [1.58, 2.4]"))
        # A 2x lead asked: 1.66x misses it, as any win would.
        self.assertEqual(crossover.target_status(r, 2.0)[0], crossover.MISSED)
        self.assertFalse(any("adaptive implicit method" in x for x in crossover.reasons(r, crossover.Evidence())))
        # The headline counts the win, and says that it is at a more accurate run.
        s = crossover.headline([r])
        self.assertNotIn("Multirate does not pay here", s)
        self.assertIn(" Won at a run already more accurate than the band (counted above): at tau_m = 0.0005 s "
                      "(separation 139), error 0.01, " + self.TEXT + ".", s)
        key, words, factor = crossover.use_text(r)
        self.assertEqual(words, "use mri-adaptive/dirk on rotors (wins over cvode, single / multirate")
        self.assertEqual(factor, "1.66× [1.58, 2.4]")

    def test_inside_the_tie_or_without_the_columns_nothing_dominates(self):
        # The study's factor is judged again: an interval reaching below 1.1 is a tie, and a
        # tie has no dominating line.
        r = dominated("multirate", 1.2, 1.05, 1.4, factor=1.2, lo=1.05, hi=1.4)
        self.assertEqual(r["verdict"], "tie")
        self.assertEqual(r["dominant_kind"], "")
        self.assertEqual(crossover.dominance_sentence([r]), "")
        # Older results (no dominance columns): the verdict at equal accuracy alone.
        old = band(5e-4, 1e-2, "single-rate", 0.36, 0.07, 0.2)
        self.assertEqual((old["verdict"], old["dominant_kind"]), ("single-rate", ""))
        # Results of the old rule (a line more accurate at its loosest was "not reached"):
        # the verdict at equal accuracy they wrote, and no dominance claimed.
        prior = dominated("multirate not reached (more accurate and cheaper at its loosest)", 1.66, 1.58, 2.4,
                          factor=0.36, lo=0.07, hi=0.54, equal_accuracy="single-rate",
                          mr="mr-euler-forward/m=2/exponential", mr_cost=826.0)
        self.assertEqual((prior["verdict"], prior["dominant_kind"]), ("single-rate", ""))

    def test_a_multirate_win_at_an_interpolated_cost_does_not_dominate(self):
        r = dominated("multirate", 1.5, 1.3, 1.7, kind="", factor=1.5, lo=1.3, hi=1.7)
        self.assertEqual(r["verdict"], "multirate")
        self.assertEqual(crossover.target_status(r, 1.0), (crossover.MET, "met: multirate wins by 1.5× [1.3, 1.7]"))
        self.assertEqual(crossover.dominance_sentence([r]), "")

    def test_a_single_rate_line_that_dominates_is_a_single_rate_win(self):
        r = dominated("single-rate", 1.5, 1.3, 1.7, kind="single-rate", factor=1 / 1.5, lo=1 / 1.7, hi=1 / 1.3,
                      mr="mr-euler-forward/m=2/exponential", mr_cost=445.5)
        self.assertEqual(r["verdict"], "single-rate")
        self.assertEqual(r["dominant_kind"], "single-rate")
        st, text = crossover.target_status(r, 1.0)
        self.assertEqual(st, crossover.MISSED)
        self.assertIn("cheaper than the best multirate mr-euler-forward/m=2/exponential on rotors's cost to reach it",
                      crossover.dominant_text(r))


class VehicleTest(unittest.TestCase):
    def test_each_band_says_which_integrator_and_a_swept_out_vehicle_says_so(self):
        rows = [band(0.072, 1e-1, "multirate", 3.0, 2.0, 4.0, mr="mr-euler-forward/m=4", sep=1.9),
                band(0.072, 1e-2, "multirate", 2.0, 1.5, 2.5, mr="mr-euler-forward/m=4", sep=1.9),
                band(0.072, 1e-3, "tie", 0.95, 0.8, 1.2, single="rk4", sep=1.9),
                band(0.072, 1e-4, "single-rate", 0.5, 0.4, 0.6, sep=1.9),
                band(0.072, 1e-5, "not reached", NAN, sep=1.9),
                band(0.05, 1e-2, "single-rate", NAN, mr="", sep=2.5)]
        cf, sih, fm = crossover.vehicle_items(rows)
        self.assertEqual(cf, "For a vehicle like RotorPy's Crazyflie (tau_m = 0.072 s, separation 1.9): at e_pos from "
                             "0.1 to 0.01 use mr-euler-forward/m=4 on rotors (wins over cvode, single / multirate: "
                             "3× [2, 4] … 2× [1.5, 2.5]); at e_pos ≤ 0.001 use rk4 or mri-adaptive on rotors (a tie, "
                             "single / multirate: 0.95× [0.8, 1.2]); at e_pos ≤ 0.0001 use cvode (wins over "
                             "mri-adaptive on rotors, multirate / single: 2× [1.67, 2.5]).")
        self.assertEqual(sih, "For a vehicle like PX4 SIH (tau_m = 0.05 s, separation 2.5): at e_pos ≤ 0.01 use cvode "
                              "(the only kind reaching it).")
        self.assertEqual(fm, "For a vehicle like Flightmare (tau_m = 0.0001 s): not in these results (tau_m swept: "
                             "0.072, 0.05 s).")


class FindingsLineTest(unittest.TestCase):
    def test_what_we_found_counts_the_targets(self):
        from quadmr_report.sections import findings

        class Rep:
            facts = {"crossover": "Multirate does not pay here.",
                     "crossover_targets": [(crossover.MISSED, ""), (crossover.TIE, ""), (crossover.MISSED, "")]}
        line, = findings.crossover_item(Rep())
        self.assertEqual(line, "Crossover (rotor model): Multirate does not pay here. Our targets (tau_m = 0.5 "
                               "and 5 ms, e_pos, wall time): 2 missed, 1 undecided (a tie) of 3 (section “Where "
                               "multirate pays”).")


class CrossoverSectionTest(unittest.TestCase):
    """The section alone, from a results folder with the crossover's files only."""

    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="quadmr_crossover_")
        self.results, self.out = os.path.join(self.tmp, "results"), os.path.join(self.tmp, "out")
        write_crossover(self.results)

    def tearDown(self):
        shutil.rmtree(self.tmp)

    def section(self):
        self.rep, html = render_part(self.results, self.out, crossover.part_crossover)
        return html

    def test_section_has_the_headline_the_targets_and_its_figures(self):
        sec = self.section()
        self.assertIn("Multirate pays", sec)
        self.assertIn("separation 5 (tau_m = 0.002 s)", sec)
        self.assertEqual(len(re.findall(r"<img ", sec)), 2)
        for img in re.findall(r'<img src="([^"]+)"', sec):
            self.assertGreater(os.path.getsize(os.path.join(self.out, img)), 0)
        # The synthetic bands: e_pos 1e-2 at tau_m = 0.5 ms, multirate twice as cheap (no interval).
        self.assertIn("tau_m = 0.5 ms (separation 20), e_pos ≤ 0.01: target:", sec)
        self.assertIn("factor single / multirate 2× (no interval), SPEC 3&#x27;s verdict: win; met: multirate wins", sec)
        self.assertIn("e_pos ≤ 0.001: target: the best multirate method costs no more than the best single-rate one, "
                      "CVODE and arkode-imex included; not measured: the band is not in these results", sec)
        self.assertIn("Of 4 targets (e_pos, wall time; each item gives the band in RHS equivalents too): 1 met, 3 not measured.", sec)
        self.assertIn("For a vehicle like PX4 SIH (tau_m = 0.05 s, separation 0.2): at e_pos ≤ 0.01 use "
                      "mr-euler-forward/m=16 on rotors or rk4 (a tie", sec)
        self.assertNotIn("quick run", sec)
        self.assertEqual(len(self.rep.facts["crossover_targets"]), 4)

    def test_a_quick_run_says_so(self):
        write_json(os.path.join(self.results, "crossover", "meta.json"), {"status": "ok", "quick": True})
        self.assertIn("These results are from a quick run (--quick", self.section())

    def test_a_band_a_line_dominates_is_read_from_bands_csv_without_damage(self):
        path = os.path.join(self.results, "crossover", "bands.csv")
        with open(path, newline="") as f:
            rows = list(csv.reader(f))
        extra = ["equal_accuracy_verdict", "dominates", "dominant", "dominant_partition", "dominant_parameter",
                 "dominant_error", "dominant_cost", "dominant_cost_ci95_low", "dominant_cost_ci95_high",
                 "dominance_factor", "dominance_factor_ci95_low", "dominance_factor_ci95_high",
                 "more_accurate_at_loosest", "dominant_parameter_name"]
        head, body = rows[0] + extra, []
        for r in rows[1:]:
            d = dict(zip(rows[0], r))
            if d["tau_m"] == "0.0005" and d["metric"] == "e_pos" and d["error_target"] == "0.0001":
                # The multirate side reaches 1e-4 at its loosest run (e_pos 2.7e-5, 2000 µs),
                # 2.5x cheaper than rk4's cost to reach it: the study's win, dominating.
                r = list(r)
                r[rows[0].index("verdict")] = "multirate"
                r[rows[0].index("best_multirate")] = "mri-adaptive/dirk"
                r[rows[0].index("best_multirate_cost")] = "2000"
                r[rows[0].index("best_multirate_basis")] = "run"
                r[rows[0].index("best_multirate_partition")] = "rotors"
                self.assertEqual(float(r[rows[0].index("best_single_cost")]), 5000.0)
                r[rows[0].index("factor")] = "2.5"  # 5000 / 2000, without an interval in these files
                body.append(r + ["multirate", "multirate", "mri-adaptive/dirk",
                                 "rotors", "0.1", "2.7e-05", "2000", "1900", "2100", "2.5", "2.3", "2.7",
                                 "mri-adaptive/dirk on rotors (rtol = 0.1, e_pos 2.7e-05, cost 2000)", "rtol"])
            else:
                body.append(r + ["", "", "", "", "nan", "nan", "nan", "nan", "nan", "nan", "nan", "nan", "", ""])
        write_csv(path, head, body)
        self.assertEqual(Results(self.results).table("crossover", "bands.csv").damaged, [])
        sec = self.section()
        # e_pos, wall time: a win at 1e-4 with its factor, said to be at a more accurate run.
        self.assertIn("Won at a run already more accurate than the band (counted above): at tau_m = 0.0005 s "
                      "(separation 20), error 0.0001, mri-adaptive/dirk on rotors reaches the band at a run more "
                      "accurate than it (rtol = 0.1: e_pos 2.7e-05 at 2000 µs [1900, 2100]), 2.5× [2.3, 2.7] "
                      "cheaper than the best single-rate rk4&#x27;s cost to reach it.", sec)
        self.assertIn("at error 0.0001 from separation 20 (tau_m = 0.0005 s) on, by 2.5× there", sec)  # a win

    def test_without_a_win_the_headline_says_so(self):
        write_crossover(self.results, win_from=0.0)
        self.assertIn("Multirate does not pay here", self.section())

    def test_failed_points_are_tabled_by_reason_and_bound(self):
        write_csv(os.path.join(self.results, "crossover", "failure_groups.csv"),
                  ["reason", "bound", "points", "tau_m_values", "methods", "min_step_over_bound",
                   "max_step_over_bound"],
                  [["state blew up", "explicit fast substep H/m above the rotor lag's stability limit "
                    "2 tau_m (explicit Euler)", 7, "0.0005 0.0001", "mr-euler-forward/m=4 on rotors", 1.25, 25],
                   ["inner stepper failed (ARK_INNERSTEP_FAIL)", "none", 2, "0.0001", "arkode-mri", "nan", "nan"]])
        sec = self.section()
        self.assertIn("9 swept points failed; 7 of them crossed a step bound", sec)
        self.assertIn("stability limit 2 tau_m", sec)
        self.assertIn("ARK_INNERSTEP_FAIL", sec)
        # Most points first.
        self.assertLess(sec.index("state blew up"), sec.index("inner stepper failed"))


if __name__ == "__main__":
    unittest.main()
