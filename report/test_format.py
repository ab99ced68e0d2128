#!/usr/bin/python3
"""One number format for the page (markup.fmt and the helpers built on it): three
significant digits, integers whole, the paper's numbers as published."""

import math
import os
import re
import unittest

from quadmr_report import markup
from quadmr_report.markup import confidence, fmt, pct, published, published_pct, signed

HERE = os.path.dirname(os.path.abspath(__file__))


class FormatTest(unittest.TestCase):
    def test_three_significant_digits(self):
        self.assertEqual(markup.SIGNIFICANT, 3)
        self.assertEqual([fmt(x) for x in (0.123456, 12.3456, 2019.4, 1.5, 0.000123456, 1.23456e-7)],
                         ["0.123", "12.3", "2.02e+03", "1.5", "0.000123", "1.23e-07"])
        self.assertEqual(fmt(1e-2, 1), "0.01")  # an accuracy band keeps its one digit
        self.assertEqual([fmt(8290), fmt(8290.0), fmt(True), fmt(None), fmt(math.nan), fmt(math.inf)],
                         ["8290", "8290", "true", "–", "nan", "∞"])  # counts whole

    def test_percent_sign_and_published_numbers(self):
        self.assertEqual([pct(0.0947), pct(0.12274), pct(0.7), pct(None)], ["9.47 %", "12.3 %", "70 %", "–"])
        self.assertEqual([signed(5.9712), signed(-0.3149), signed(0)], ["+5.97", "-0.315", "0"])
        self.assertEqual([published(251.9), published(0.0108), published_pct(0.1227)], ["251.9", "0.0108", "12.27 %"])
        self.assertEqual(confidence(1e-4), "99.99 %")  # 1 - p: two decimals, never a rounded 100 %
        self.assertEqual(confidence(1e-20), "p < 1e-16")

    def test_the_sections_format_numbers_only_through_the_helpers(self):
        # No printf-style float formatting in the page's text: one helper, one rule.
        bad = []
        folder = os.path.join(HERE, "quadmr_report", "sections")
        for name in sorted(os.listdir(folder)):
            if not name.endswith(".py"):
                continue
            with open(os.path.join(folder, name), encoding="utf-8") as f:
                for i, line in enumerate(f, 1):
                    if re.search(r"%[+]?\.\d+[fg]", line) and "writerow" not in line and "names.update" not in line:
                        bad.append("%s:%d: %s" % (name, i, line.strip()))
                    if re.search(r"\bpct\([^()]*(\([^()]*\))*[^()]*, [0-2]\)", line):  # '7e+01 %'
                        bad.append("%s:%d: %s" % (name, i, line.strip()))
        self.assertEqual(bad, [])


if __name__ == "__main__":
    unittest.main()
