#!/usr/bin/python3
"""One colour and marker per line across every figure (plotting.method_style): distinct
lines of the stored results get distinct (colour, marker) pairs, a name gets the same
style wherever it is drawn, and the style depends on the name alone."""

import contextlib
import io
import shutil
import tempfile
import os
import unittest

import matplotlib.axes

from quadmr_report import page
from quadmr_report.plotting import method_style
from reportcase import placeholder_figures
from synthetic import synthetic_results

# The lines of the stored quick main job's results (work-precision and crossover points.csv:
# "method partition"; scale's runs and precision: the method), as the figures label them.
WORK_PRECISION = (
    ["arkode-erk/BOGACKI_SHAMPINE_4_2_3", "arkode-erk/DORMAND_PRINCE_7_4_5", "cvode/BDF", "erk-adaptive",
     "esdirk", "euler", "heun", "rk4"]
    + ["%s %s" % (m, p) for m in ("arkode-imex/ARK324L2SA", "arkode-mri/MIS_KW3", "arkode-mri/MRI_GARK_ERK45a",
                                  "mri-adaptive/ERK33a", "mri-adaptive/ERK33a/dirk", "mri-adaptive/ERK45a",
                                  "mri-adaptive/ERK45a/dirk")
       for p in ("attitude", "paper", "rates", "suggested")]
    + ["mr-euler-%s/m=%d %s" % (s, m, p) for s in ("interp", "forward", "backward") for m in (2, 4, 8)
       for p in ("none", "attitude", "paper", "rates", "suggested")])
CROSSOVER = (["arkode-erk", "cvode", "erk-adaptive", "esdirk", "euler", "rk4"]
             + ["%s %s" % (m, p) for m in ("arkode-imex", "arkode-mri/m=16", "arkode-mri/m=4/ARKODE_ESDIRK324L2SA_4_2_3",
                                           "mr-euler-backward/m=16", "mr-euler-forward/m=16",
                                           "mr-euler-forward/m=2/exponential", "mr-euler-interp/m=16",
                                           "mr-euler-interp/m=2", "mr-euler-interp/m=4", "mri-adaptive",
                                           "mri-adaptive/dirk", "mri-adaptive/ERK45a")
                for p in ("rotors", "rotors+rates")])
SCALE = ["arkode-erk", "arkode-imex/dense", "arkode-imex/gmres", "arkode-imex/klu", "arkode-mri", "cvode/dense",
         "cvode/gmres", "cvode/klu", "mr-euler-forward", "mr-euler-forward/scalar", "mri-adaptive", "rk4",
         "rk4/scalar", "mr-euler-forward/m=4 paper", "arkode-imex/gmres paper", "arkode-imex/klu paper",
         "mri-adaptive paper"]


def pair(name):
    s = method_style(name)
    return s["color"], s["marker"]


class StyleTableTest(unittest.TestCase):
    def test_distinct_lines_get_distinct_colour_and_marker(self):
        for names in (WORK_PRECISION, CROSSOVER, SCALE, WORK_PRECISION + CROSSOVER + SCALE):
            by_pair = {}
            for n in names:
                by_pair.setdefault(pair(n), set()).add(n)
            shared = {p: ns for p, ns in by_pair.items() if len(ns) > 1}
            self.assertEqual(shared, {})
        # The three cases the page used to draw alike.
        self.assertEqual(len({pair("mr-euler-interp/m=%d rotors" % m) for m in (2, 4, 16)}), 3)
        self.assertEqual(len({pair(n) for n in ("mri-adaptive rotors", "mri-adaptive/dirk rotors",
                                                "mri-adaptive/dirk rotors+rates")}), 3)
        self.assertNotEqual(pair("rk4"), pair("rk4/scalar"))

    def test_style_depends_on_the_name_alone(self):
        self.assertEqual(method_style("mri-adaptive/dirk on rotors"), method_style("mri-adaptive/dirk rotors"))
        self.assertEqual(method_style("a-new-method/x"), method_style("a-new-method/x"))
        # The strategies keep their colours (Table 2, stability): the plain name is unshaded.
        self.assertEqual(method_style("mr-euler-forward/m=2")["color"], "#ff7f0e")
        self.assertEqual(method_style("mr-euler-interp")["color"], "#1f77b4")


class StylesInFiguresTest(unittest.TestCase):
    """The synthetic page drawn with every Axes.plot call recorded: a label drawn in two
    figures has one style, two labels never share one."""

    def test_a_name_has_one_style_in_every_figure(self):
        tmp = tempfile.mkdtemp(prefix="quadmr_styles_")
        self.addCleanup(shutil.rmtree, tmp)
        synthetic_results(os.path.join(tmp, "results"))
        seen = {}  # label -> {(colour, marker)}
        figures = {}  # label -> {figure}
        real = matplotlib.axes.Axes.plot

        def plot(ax, *args, **kwargs):
            lines = real(ax, *args, **kwargs)
            for ln in lines:
                label = ln.get_label()
                if label and not label.startswith("_"):
                    seen.setdefault(label, set()).add((matplotlib.colors.to_hex(ln.get_color()), ln.get_marker()))
                    figures.setdefault(label, set()).add(id(ax.figure))
            return lines
        matplotlib.axes.Axes.plot = plot
        try:
            with contextlib.redirect_stderr(io.StringIO()), placeholder_figures():
                page.build(os.path.join(tmp, "results"), os.path.join(tmp, "out"), strict=True)
        finally:
            matplotlib.axes.Axes.plot = real
        styled = {label: s for label, s in seen.items() if pair(label) in s}  # lines drawn by method_style
        in_two = [label for label in styled if len(figures[label]) > 1]
        self.assertGreaterEqual(len(in_two), 3, sorted(styled))
        for label in in_two:
            self.assertEqual(len(seen[label]), 1, (label, seen[label]))
        pairs = [next(iter(s)) for label, s in styled.items() if len(s) == 1]
        self.assertEqual(len(pairs), len(set(pairs)), styled)


if __name__ == "__main__":
    unittest.main()
