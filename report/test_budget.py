#!/usr/bin/python3
"""The main page's budget: at most 150 KB of HTML and 2.5 MB of images it shows; the control
section on a page of its own, the per-benchmark table and the figures that do not earn their
place on the appendix page; no issue numbers, no template text, no dumps; every link inside
the output folder.

The synthetic page is checked always; a real results folder too when one is named:
    QUADMR_REPORT_RESULTS=build/ci-quick/results /usr/bin/python3 -m pytest -q report/test_budget.py
"""

import contextlib
import io
import os
import re
import shutil
import tempfile
import unittest

from quadmr_report import page
from reportcase import BuiltPageCase, images

PAGES = ("index.html", page.APPENDIX_PAGE) + tuple(page.OWN_PAGES.values())


def read(out, name):
    with open(os.path.join(out, name), encoding="utf-8") as f:
        return f.read()


class Budget:
    """The assertions, on a built output folder (self.out, self.page)."""

    def test_the_main_page_stays_under_150_kb_of_html_and_2_5_mb_of_images(self):
        self.assertLessEqual(len(self.page.encode()), page.MAIN_HTML_BUDGET)
        self.assertEqual(page.MAIN_HTML_BUDGET, 150 * 1024)
        shown = images(self.page, self.out)
        self.assertGreaterEqual(len(shown), 8)
        total = sum(os.path.getsize(p) for p in shown)
        self.assertLessEqual(total, page.MAIN_IMAGES_BUDGET)
        self.assertEqual(page.MAIN_IMAGES_BUDGET, 2.5 * 1024 * 1024)

    def test_control_has_its_own_page_the_bench_table_is_in_the_appendix(self):
        self.assertNotIn('<h2 id="control">', self.page)
        self.assertIn('<a href="control.html">', self.page)  # the contents and the findings link it
        own = read(self.out, "control.html")
        self.assertTrue('<h2 id="control">' in own and 'href="index.html"' in own)
        appendix = read(self.out, page.APPENDIX_PAGE)
        # (assertTrue: assertIn would print whole pages)
        self.assertFalse(re.search(r"<h3[^>]*>bench/bench\.json, one row per benchmark", self.page))
        self.assertTrue(re.search(r"<h3[^>]*>bench/bench\.json, one row per benchmark", appendix))
        for name in ("control_error_", "bench_runs"):
            self.assertTrue(name in appendix, name)
            self.assertFalse(name in self.page, name)

    def test_the_predictor_cost_table_is_on_the_appendix_page_not_the_control_page(self):
        own = read(self.out, "control.html")
        if "What each predictor costs per control tick" not in own:
            self.skipTest("these results have no control/predictor_cost.csv")
        appendix = read(self.out, page.APPENDIX_PAGE)
        self.assertFalse("µs per tick (median)" in own)  # the table's header
        self.assertFalse("µs per tick (median)" in self.page)
        self.assertTrue(re.search(r"<h3[^>]*>control/predictor_cost\.csv, one row per predictor setting", appendix))
        self.assertTrue("µs per tick (median)" in appendix)

    def test_no_issue_numbers_no_template_text_no_dumps(self):
        for name in PAGES:
            text = re.sub(r"<[^>]+>", " ", read(self.out, name))
            self.assertIsNone(re.search(r"issue", text, re.I), "%s: %s" % (
                name, re.search(r".{0,60}issue.{0,60}", text, re.I | re.S)))
            for bad in ("1 of 1 values", "TODO", "XXX"):
                self.assertNotIn(bad, text)
        # No table wider than 16 columns (the 30-column bench dump) on the main page.
        for table in re.findall(r"<table.*?</table>", self.page, re.S):
            head = re.search(r"<thead><tr>(.*?)</tr>", table, re.S)
            if head:
                self.assertLessEqual(head.group(1).count("<th"), 16)

    def test_every_link_stays_inside_the_output_folder(self):
        for name in PAGES:
            html = read(self.out, name)
            for h in re.findall(r'(?:href|src)="([^"#]+)', html):
                if h.startswith("http"):
                    continue
                self.assertFalse(h.startswith(("/", "..")), "%s: %s leaves the page's folder" % (name, h))
                self.assertTrue(os.path.exists(os.path.join(self.out, h)), "%s: broken link %s" % (name, h))


class SyntheticBudgetTest(Budget, BuiltPageCase):
    def test_links_to_data_still_work_when_the_output_folder_is_copied_elsewhere(self):
        moved = os.path.join(self.tmp, "elsewhere", "copy")
        shutil.copytree(self.out, moved)
        try:
            every = []
            for name in PAGES:
                links = [h for h in re.findall(r'(?:href|src)="([^"#]+)', read(moved, name)) if not h.startswith("http")]
                every += links
                for h in links:
                    self.assertTrue(os.path.exists(os.path.join(moved, h)), "%s: broken link %s" % (name, h))
            self.assertIn("data/control/summary.json", every)
            self.assertIn("data/advice.csv", every)
        finally:
            shutil.rmtree(os.path.dirname(moved))


@unittest.skipUnless(os.environ.get("QUADMR_REPORT_RESULTS"), "set QUADMR_REPORT_RESULTS to a results folder")
class StoredResultsBudgetTest(Budget, unittest.TestCase):
    """The page of a real results folder (the main job's), with real figures."""

    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="quadmr_budget_")
        cls.out = os.path.join(cls.tmp, "out")
        with contextlib.redirect_stderr(io.StringIO()):
            path, _ = page.build(os.environ["QUADMR_REPORT_RESULTS"], cls.out)
        cls.page = read(cls.out, os.path.basename(path))

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, True)


if __name__ == "__main__":
    unittest.main()
