#!/usr/bin/python3
"""The control section says what control/summary.json says (issue 22 item 4): the answer
from the attribution with SPEC 3's tie language, one sign convention, the Δt_m plateau,
the seed counts, and the single-seed figures in the appendix."""

import copy
import os
import re
import shutil
import unittest

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from quadmr_report.core import Report  # noqa: E402
from quadmr_report.loading import Results  # noqa: E402
from quadmr_report.sections import control  # noqa: E402
from reportcase import PageCase  # noqa: E402
from synthetic import write_json  # noqa: E402


def comparison(without, with_, lo, hi, p2, verdict):
    """A summary.json comparison in the study's keys (reduction in percent of `without`)."""
    return {"without_mean": without, "with_mean": with_, "diff_mean": with_ - without,
            "improvement_percent": 100 * (without - with_) / without,
            "reduction_percent": 100 * (without - with_) / without,
            "reduction_ci95_low": lo, "reduction_ci95_high": hi, "p_two_sided": p2, "p": p2 / 2,
            "verdict": verdict}


def summary(pd_verdict="tie", integrator_ties=26):
    return {
        "runs_per_setting": 30, "selection_seeds": list(range(15)), "test_seeds": list(range(15, 30)),
        "best_setting": "dt_m=0.30", "best_dt_m": 0.3,
        "comparison": {"rmse": comparison(0.2427, 0.2282, 5.1, 6.9, 1e-9, "lower")},
        "plateau": {"best_setting": "dt_m=0.30", "best_dt_m": 0.3, "dt_m_low": 0.25, "dt_m_high": 0.30,
                    "at_sweep_edge": True, "contiguous": True,
                    "candidates": [{"setting": "dt_m=0.25", "dt_m": 0.25, "tie": True, "verdict": "tie",
                                    "p_two_sided": 0.53},
                                   {"setting": "dt_m=0.20", "dt_m": 0.2, "tie": False,
                                    "verdict": "higher than the best", "p_two_sided": 0.01}]},
        "attribution": {
            "integrators": {"cells": 13, "max_gap_points": 0.12,
                            "vs_mr_euler_forward": {"lower": 0, "tie": integrator_ties, "higher": 26 - integrator_ties,
                                                    "comparisons": 26}},
            "kinematic": {"cells_where_mr_euler_forward_lowers": 9, "share_median": 1.0, "share_min": 0.86,
                          "share_max": 1.05, "vs_mr_euler_forward": {"lower": 0, "tie": 13, "higher": 0,
                                                                     "comparisons": 13}},
            "pd_without_model_vs_p_with_predictor": {
                "paper_experiment": dict(comparison(0.2282, 0.2289, -1.2, 0.6, 0.35, pd_verdict)),
                "cells_tally": {"lower": 3, "tie": 7, "higher": 0, "comparisons": 10}}}}


class Headline(unittest.TestCase):
    def test_says_tie_where_the_interval_holds_zero_and_quotes_the_numbers(self):
        text = control.headline(summary())
        self.assertIn("lowers the RMSE of e_x against no model: +5.97 % [+5.1, +6.9]", text)
        self.assertIn("best Δt_m: the plateau 0.25–0.3 s", text)
        self.assertIn("at most 0.12 percentage points over 13 cells", text)
        self.assertIn("and ties with mr-euler-forward in all 26 direct comparisons: none of the gain is the "
                      "multirate integrator's", text)
        self.assertIn("keeps 100 % of the predictor's reduction", text)
        self.assertIn("A PD outer loop without any model ties with the P loop with the predictor: RMSE 0.229 m "
                      "against 0.228 m, reduction by the PD loop -0.307 % [-1.2, +0.6], p = 0.35 two-sided", text)
        self.assertIn("a derivative term gives the same", text)
        self.assertIn("(15 test seeds of 30)", text)

    def test_a_difference_beyond_the_noise_is_not_called_a_tie(self):
        text = control.headline(summary(pd_verdict="higher", integrator_ties=20))
        self.assertIn("A PD outer loop without any model loses to the P loop", text)
        self.assertIn("they tie in 20, are lower in 0 and higher in 6 of 26 comparisons", text)
        self.assertNotIn("none of the gain", text)
        self.assertNotIn("a derivative term gives the same", text)  # the conclusion needs both ties

    def test_without_the_attribution_there_is_no_headline(self):
        s = summary()
        del s["attribution"]
        self.assertIsNone(control.headline(s))


class Plateau(unittest.TestCase):
    def test_reports_the_range_of_ties_and_the_edge(self):
        text = control.plateau_text(summary()["plateau"])
        self.assertIn("Δt_m = 0.25 to 0.3 s cannot be told from the best 0.3 s", text)
        self.assertIn("0.25 s p = 0.53", text)
        self.assertIn("a plateau, 0.25–0.3 s, not a point", text)
        self.assertIn("reaches the edge of the sweep", text)
        point = copy.deepcopy(summary()["plateau"])
        point.update(dt_m_low=0.3, at_sweep_edge=False)
        point["candidates"][0]["tie"] = False
        self.assertIn("No other Δt_m ties with the best 0.3 s", control.plateau_text(point))


class Convention(unittest.TestCase):
    def test_reduction_is_positive_when_the_error_is_lower(self):
        c = comparison(0.30, 0.27, 5.0, 15.0, 0.01, "lower")
        self.assertAlmostEqual(control.reduction(c)[0], 10.0)
        # Without the study's reduction keys, the same from diff_mean's interval.
        old = {"without_mean": 0.30, "improvement_percent": 10.0, "ci95_low": -0.045, "ci95_high": -0.015}
        self.assertEqual(tuple(round(v, 9) for v in control.reduction(old)), (10.0, 5.0, 15.0))


class ControlPage(PageCase):
    """The whole page on the synthetic results, with the new keys in summary.json."""

    def setUp(self):
        super().setUp()
        for study in os.listdir(self.results):  # only control: the page builds faster
            if study != "control" and os.path.isdir(os.path.join(self.results, study)):
                shutil.rmtree(os.path.join(self.results, study))

    def test_answer_convention_plateau_and_appendix_figures(self):
        path = os.path.join(self.results, "control", "summary.json")
        s = summary()
        s["plateau"]["best_setting"] = "dt_m=0.15"
        s.update(best_setting="dt_m=0.15", best_dt_m=0.15)
        write_json(path, s)
        page, _ = self.build()
        with open(os.path.join(self.out, "control.html"), encoding="utf-8") as f:  # its own page
            sec = re.search(r'<h2 id="control">(.*?)</section>', f.read(), re.S).group(1)
        self.assertNotInPage('<h2 id="control">', page)
        self.assertIn("Answer: On the paper&#x27;s experiment", sec)
        self.assertIn("positive = lower error with the predictor", sec)
        self.assertIn("reduction of rmse_x (all seeds)", sec)
        self.assertNotIn("Δ rmse_x", sec)
        self.assertIn("The paper&#x27;s sweep ran on 30 seeds per setting", sec)
        self.assertIn("a plateau, 0.25–0.3 s", sec)
        # Single-seed traces and the predictor boxes are appendix material: not in the
        # section, in the appendix.
        self.assertNotIn("control_error_latency.png", sec)
        self.assertNotIn('src="control_predictor.png"', sec)
        # The appendix page (appendix.html beside the page) holds them, under the section.
        with open(os.path.join(self.out, "appendix.html"), encoding="utf-8") as f:
            appendix = re.search(r'<h2 id="control">(.*?)</section>', f.read(), re.S).group(1)
        self.assertIn("control_error_latency.png", appendix)
        self.assertIn('src="control_predictor.png"', appendix)
        self.assertIn("appendix.html", sec)
        findings = re.search(r'<h2 id="findings">(.*?)</section>', page, re.S).group(1)
        self.assertIn("Control: On the paper", findings)
        self.assertIn('(<a href="control.html">the control page</a>)', findings)


class AppendixFigure(unittest.TestCase):
    def test_an_appendix_figure_is_saved_and_collected_not_returned(self):
        import shutil
        import tempfile
        out = tempfile.mkdtemp(prefix="quadmr_appendix_")
        self.addCleanup(shutil.rmtree, out, ignore_errors=True)
        rep = Report(Results(out), out, {}, False, True)

        def part(r, sec):
            fig, _ = plt.subplots()
            sec.add(r.figure(fig, "moved", "a caption", appendix=True))
            fig, _ = plt.subplots()
            sec.add(r.figure(fig, "kept", "another"))
        sec = rep.section("control", "Control", "", [part])
        body = "".join(sec.parts)
        self.assertNotIn("moved.png", body)
        self.assertIn("kept.png", body)
        self.assertTrue(os.path.exists(os.path.join(out, "moved.png")))
        self.assertEqual(list(rep.appendix_figures), ["control"])
        self.assertIn("moved.png", rep.appendix_figures["control"][0])


class PredictorCostTable(unittest.TestCase):
    """The per-setting predictor cost table (control/predictor_cost.csv, 33 rows in a quick
    run) goes to the appendix page: its figure and the link stay on the control page."""

    def test_the_predictor_cost_table_is_on_the_appendix_page_not_the_control_page(self):
        import csv
        import tempfile
        from quadmr_report import page
        from quadmr_report.markup import esc
        root = tempfile.mkdtemp(prefix="quadmr_predictor_cost_")
        self.addCleanup(shutil.rmtree, root, ignore_errors=True)
        results, out = os.path.join(root, "results"), os.path.join(root, "out")
        os.makedirs(os.path.join(results, "control"))
        os.makedirs(out)
        header = ["predictor", "sweep", "latency", "H", "dt_m", "tick_us_median", "tick_us_mean", "tick_share",
                  "rhs_per_tick", "prediction_error", "integration_error", "runs", "setting"]
        rows = [["none", "latency", 0.1, "nan", "nan", 0.02, 0.03, 1e-6, 0, 0.05, "nan", 2, "cost:none"]]
        for i, p in enumerate(("mr-euler-forward", "rk4", "euler")):
            for H in (0.005, 0.01):
                rows.append([p, "H", 0.1, H, 0.15, 0.5 + i, 0.6 + i, 3e-5, 100 * (i + 1) * 0.01 / H, 0.08,
                             1e-4 * H / 0.005 * (i + 1), 2, "cost:%s/H=%g" % (p, H)])
        with open(os.path.join(results, "control", "predictor_cost.csv"), "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(header)
            w.writerows(rows)
        rep = Report(Results(results), out, {}, False, True)
        sec = rep.section("control", "Control", "", [lambda r, s: control.part_predictor_cost(r, s, {})])
        body = "".join(esc(p) for p in sec.parts)
        self.assertIn("What each predictor costs per control tick", body)
        self.assertIn("control_predictor_cost.png", body)  # the figure stays
        self.assertNotIn("µs per tick (median)", body)  # the table does not
        self.assertIn('href="appendix.html#control"', body)
        self.assertIn("as a table (7 rows)", body)
        (title, chunk), = rep.appendix_subsections["control"]
        self.assertEqual(title, "control/predictor_cost.csv, one row per predictor setting (7 rows)")
        table = re.search(r"<tbody>(.*?)</tbody>", chunk, re.S).group(1)
        self.assertEqual(table.count("<tr"), 7)
        self.assertIn("µs per tick (median)", chunk)
        # On the appendix page under the control section, and named by the section's note.
        appendix = re.search(r'<h2 id="control">(.*?)</section>', page.render_appendix(rep), re.S).group(1)
        self.assertIn("one row per predictor setting (7 rows)", appendix)
        self.assertIn("µs per tick (median)", appendix)
        self.assertIn("one row per predictor setting (7 rows)", page.appendix_note(rep, "control"))


if __name__ == "__main__":
    unittest.main()
