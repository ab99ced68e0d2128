#!/usr/bin/python3
"""Our targets: one metric per verdict, named, wherever the page prints one, and every
verdict on the choice of integrator in wall time and in RHS equivalents side by side
(verdict_audit.py).  The audit is checked on small pages it must reject, then run on the
complete synthetic page, and on a page whose RHS-equivalent cells were emptied."""

import unittest
from unittest import mock

import verdict_audit
from quadmr_report.sections import advice, crossover
from reportcase import BuiltPageCase, PageCase, placeholder_figures, render_part

# Every section of the page must name the metric of each verdict it prints.
ALL = {"advice", "findings", "table2", "eigen", "worst-variable", "speedup", "work-precision", "stability",
       "crossover", "scale", "fleet", "bench", "differ", "overview", "appendix"}
# Every cost verdict gives both measures.
BOTH_MEASURES = ALL  # the stability claim (hmax, region) is exempt: no cost verdict


def section(body, sid="advice"):
    return '<section><h2 id="%s">x</h2>%s</section>' % (sid, body)


class AuditTest(unittest.TestCase):
    """The audit itself: it must fail the pages a verdict without its metric or RHS counterpart."""

    def test_a_verdict_without_its_metric_is_found(self):
        probs = verdict_audit.audit(section("<p>esdirk wins over cvode by 2× in wall time and 3× in RHS "
                                            "equivalents.</p>"), {"advice"})
        self.assertEqual([p[1] for p in probs], ["no metric"])

    def test_a_verdict_without_its_rhs_counterpart_is_found(self):
        probs = verdict_audit.audit(section("<p>At e_pos ≤ 0.01 esdirk wins over cvode by 2× in wall time.</p>"),
                                    {"advice"})
        self.assertEqual([p[1] for p in probs], ["no RHS counterpart"])
        self.assertEqual(verdict_audit.audit(section("<p>At e_pos ≤ 0.01 esdirk wins.</p>"), {"advice"},
                                             need_rhs=False), [])

    def test_a_table_row_takes_its_metric_from_the_header_and_needs_its_rhs_cell_filled(self):
        table = ("<table><thead><tr><th>e_pos ≤</th><th>wall time: verdict</th><th>RHS equivalents: verdict</th>"
                 "</tr></thead><tbody><tr><td>0.01</td><td>multirate wins</td><td>a tie</td></tr>"
                 "<tr><td>0.001</td><td>multirate wins</td><td>–</td></tr></tbody></table>")
        probs = verdict_audit.audit(section(table), {"advice"})
        self.assertEqual([(p[1], p[2].split(" | ")[0]) for p in probs], [("empty RHS counterpart", "0.001")])
        no_metric = table.replace("e_pos ≤", "band")
        self.assertEqual(len([p for p in verdict_audit.audit(section(no_metric), {"advice"})
                              if p[1] == "no metric"]), 2)

    def test_sections_not_asked_for_and_text_without_a_verdict_pass(self):
        page = section("<p>rk4 wins.</p>", "bench") + section("<p>The sweep has 12 runs.</p>")
        self.assertEqual(verdict_audit.audit(page, {"advice"}), [])


class Table2RhsTest(unittest.TestCase):
    def test_a_fixed_step_count_scales_with_the_interpolated_step(self):
        from quadmr_report.sections import table2
        case, run = {"rhs_full_equivalents": "100"}, {"rhs_full_equivalents": "400", "h": "0.01"}
        v = table2.rhs_verdict(case, run, 0.02)    # 400 x 0.01 / 0.02 = 200 against 100: multirate, 2x
        self.assertAlmostEqual(v["rhs_single"], 200.0)
        self.assertEqual(v["rhs_verdict"], "multirate")
        self.assertEqual(table2.rhs_verdict(case, run, 0.036)["rhs_verdict"], "tie")     # 111: 1.11x
        self.assertEqual(table2.rhs_verdict(case, run, 0.05)["rhs_verdict"], "single")   # 80: 1.25x
        self.assertEqual(table2.rhs_verdict({}, run, 0.02), {})


class SyntheticPageTest(BuiltPageCase):
    def test_every_verdict_on_the_page_names_its_metric(self):
        probs = verdict_audit.audit(self.page, ALL, need_rhs=False)
        self.assertEqual(probs, [], "\n".join("%s: %s: %s" % (s, p, t[:200]) for s, p, t in probs))

    def test_every_cost_verdict_has_its_rhs_equivalent_counterpart(self):
        probs = verdict_audit.audit(self.page, BOTH_MEASURES)
        self.assertEqual(probs, [], "\n".join("%s: %s: %s" % (s, p, t[:200]) for s, p, t in probs))

    def test_the_answer_sections_say_whether_a_multirate_win_survives_against_the_same_code_baseline(self):
        self.assertInPage("multirate&#x27;s win survives against the same-code baseline (esdirk / erk-adaptive)?",
                          self.page)
        self.assertInPage("no multirate win, in wall time nor in RHS equivalents", self.page)


class EmptiedCounterpartTest(PageCase):
    def test_a_page_without_its_rhs_cells_fails_the_audit(self):
        # The two sections alone (figures as placeholders), not the whole page: a second of CPU.
        with mock.patch.object(advice, "rhs_cell", lambda rs: "–"), \
                mock.patch.object(crossover, "rhs_band_cell", lambda r: "–"), placeholder_figures():
            page = render_part(self.results, self.out, advice.part_advice, "advice", "Use this when")[1] + \
                render_part(self.results, self.out, crossover.part_crossover)[1]
        probs = verdict_audit.audit(page, {"advice", "crossover"})
        kinds = {(s, p) for s, p, _ in probs}
        self.assertIn(("advice", "empty RHS counterpart"), kinds)
        self.assertIn(("crossover", "empty RHS counterpart"), kinds)


if __name__ == "__main__":
    unittest.main()
