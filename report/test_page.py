#!/usr/bin/python3
"""The whole page from a synthetic results folder: complete, partial, broken.

    /usr/bin/python3 -m unittest discover -s report -p 'test_*.py'
"""

import math
import os
import shutil
import subprocess
import sys
import unittest

import numpy as np

from quadmr_report.common import RUN, STATES
from reportcase import HERE, BuiltPageCase, PageCase, images
from synthetic import STRATEGIES, write_csv, write_json


class PageTest(PageCase):
    def test_missing_study_still_builds_and_names_the_command(self):
        shutil.rmtree(os.path.join(self.results, "control"))
        proc = subprocess.run([sys.executable, os.path.join(HERE, "make_report.py"), "--results", self.results,
                               "--out", self.out], capture_output=True, text=True)
        self.assertEqual(proc.returncode, 0, proc.stderr)
        self.assertNotIn("Traceback", proc.stderr)
        lines = [ln for ln in proc.stderr.splitlines() if "control" in ln]
        self.assertEqual(len(lines), 1, proc.stderr)
        with open(os.path.join(self.out, "index.html"), encoding="utf-8") as f:
            page = f.read()
        self.assertInPage("build/quadmr study control", page)
        self.assertInPage('<td>control</td><td><span class="bad">missing</span>', page)  # the overview's row
        # The control section is on its own page, which says what is missing there.
        with open(os.path.join(self.out, "control.html"), encoding="utf-8") as f:
            own = f.read()
        self.assertInPage('class="missing"', own)
        self.assertInPage("build/quadmr study control", own)
        self.assertImagesExist(page)
        self.assertInPage("table2.png", page)

    def test_empty_results_folder_builds_with_a_message_per_study(self):
        shutil.rmtree(self.results)
        page, err = self.build()
        for study, cmd in RUN.items():
            self.assertInPage(cmd, page)
            self.assertIn(study, err)
        self.assertEqual(images(page, self.out), [])

    def test_failed_study_is_reported_with_the_reason_its_meta_gives(self):
        shutil.rmtree(os.path.join(self.results, "eigen"))
        write_json(os.path.join(self.results, "eigen", "meta.json"),
                   {"study": "eigen", "status": "failed", "error": "study not implemented yet"})
        page, err = self.build()
        self.assertInPage("the study `eigen` did not finish (meta.json: status failed, study not implemented yet)", page)
        self.assertEqual(len([ln for ln in err.splitlines() if "eigen" in ln]), 1, err)
        self.assertImagesExist(page)

    def test_unreadable_file_is_a_message_not_a_traceback(self):
        with open(os.path.join(self.results, "work-precision", "points.csv"), "w") as f:
            f.write("method,error\nrk4,0.1\n")
        with open(os.path.join(self.results, "speedup", "summary.json"), "w") as f:
            f.write("{not json")
        page, err = self.build(strict=False)
        self.assertInPage("lacks the column(s)", page)
        self.assertInPage("summary.json cannot be read", page)
        self.assertInPage("speedup_fig4.png", page)  # runs.csv alone still draws Fig. 4
        self.assertImagesExist(page)
        self.assertNotIn("Traceback", err)

    def test_other_layouts_of_loosely_specified_files(self):
        # error_x.csv wide (one column per setting), mae.csv wide, region.csv along one axis.
        tc = np.linspace(0, 15, 31)
        write_csv(os.path.join(self.results, "control", "error_x.csv"), ["t", "no-model", "dt_m=0.15"],
                  [[t, math.exp(-t), math.exp(-2 * t)] for t in tc])
        write_csv(os.path.join(self.results, "worst-variable", "mae.csv"), STATES,
                  [[0.001 * i for i in range(12)]])
        write_csv(os.path.join(self.results, "stability", "region.csv"), ["strategy", "m", "hlambda", "rho"],
                  [[s, m, h, abs(1 + h)] for s in STRATEGIES for m in (1, 2) for h in np.linspace(-3, 0, 20)])
        page, err = self.build()
        self.assertNotInPage('class="missing"', page)
        self.assertImagesExist(page)
        self.assertInPage("Worst state here: r", page)


class CompletePageTest(BuiltPageCase):
    def test_complete_results_build_every_figure_without_messages(self):
        page, err = self.page, self.err
        self.assertImagesExist(page)
        self.assertGreaterEqual(len(images(page, self.out)), 15)
        self.assertNotInPage('class="missing"', page)
        self.assertEqual(err, "")
        for text in ("Where we differ from the paper", "82 %", "12.27 %", "19.35 %", "Failed points",
                     "e_pos = 1e-2", "global error = 1e-2", "Forward has the largest stability region",
                     "BM_Peer/odeint_rk4_h0.001", "bench/peers_scipy.json", "Synthetic CPU"):
            self.assertInPage(text, page)
        with open(os.path.join(self.out, "control.html"), encoding="utf-8") as f:
            self.assertInPage("Settings latency", f.read())  # the control section's own page
        # The failed work-precision points: counted by method on the page, listed with their
        # status and reason on the appendix page.
        self.assertInPage("By method: mr-euler-forward 1.", page)
        self.assertNotInPage("failed: blow-up", page)
        with open(os.path.join(self.out, "appendix.html"), encoding="utf-8") as f:
            self.assertInPage("failed: blow-up", f.read())
        # Table 2 errors are fractions in the CSV and percent on the page.
        self.assertInPage("9.47 %", page)

    def test_findings_summarise_the_sections_numbers(self):
        page = self.page
        self.assertInPage("What we found", page)
        self.assertInPage("Which integrator, at which accuracy", page)
        self.assertInPage("Benchmark: RK4 against its RHS-evaluation limit: 1.02", page)

    def test_table2_labels_the_papers_answer_by_its_own_rule_and_pairs_only_at_the_same_H(self):
        page = self.page
        # The paper chose its seventh test; by the strict rule its case 6 would be fastest under 10 %.
        self.assertInPage("The paper chose its seventh test, case 7: forward, H = 0.05, m = 2 (6.89 %, 251.9 µs)", page)
        self.assertInPage("The strict rule (fastest case with e_pos &lt; 10 %) would pick its case 6: forward, H = 0.1, "
                          "m = 4 (8.73 %, 215.5 µs)", page)
        # Case numbers: the paper's in one column, ours (the row of table2.csv) in another, the same in every table.
        self.assertInPage("<th>paper case</th><th>our case</th>", page)
        self.assertInPage("<th>our case</th><th>strategy</th><th>H [s]</th>", page)
        # Our interp rows are at H = 0.04 like the paper's; a shifted H would not share a line.
        self.assertInPage("Doubling m from 2 to 4 at the same H multiplies the time by 1 to 1 here; the paper&#x27;s "
                          "Table 2 gives 1.46 to 1.69", page)
        self.assertInPage("the smallest H that fails is 0.2 s", page)
        self.assertInPage("Single-rate methods at the same accuracy", page)
        # synthetic euler, interpolated between its two bracketing steps at the case's e_pos, costs
        # ~0.89 x 900 H us against the case's 12 / H us: faster in every case, beyond the tie rule.
        self.assertInPage("plain euler at equal accuracy (its median time interpolated log-log between its two grid "
                          "steps that bracket the case&#x27;s e_pos, or its matched run&#x27;s own time where no "
                          "looser stable step misses it: the grid goes on above H to the stability limit) is faster "
                          "than the multirate case in 12 of 12 cases, ties in 0", page)

    def test_speedup_states_both_accuracies_and_the_equal_accuracy_saving(self):
        page = self.page
        self.assertInPage("the multirate run&#x27;s e_pos is 0.00074, RK4&#x27;s at h = 0.002 s is 1.4e-11, 8 orders "
                          "of magnitude more accurate", page)
        self.assertInPage("At equal accuracy (e_pos = 0.00074) the multirate run takes 2.4× RK4&#x27;s time", page)
        self.assertInPage("Plain Euler reaches the same e_pos in 450 µs, 1.5× the multirate run&#x27;s time.", page)

    def test_the_page_is_small_and_links_raw_files(self):
        page = self.page
        self.assertLess(len(page.encode()), 200 * 1024)
        self.assertInPage('data/advice.csv', page)
        self.assertNotInPage('class="kv"', page)  # no JSON pasted as nested tables
        self.assertInPage('<nav><h2>Contents</h2>', page)
        self.assertInPage('<a href="#stability-1">', page)  # subsections in the contents


if __name__ == "__main__":
    unittest.main()
