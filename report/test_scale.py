#!/usr/bin/python3
"""Section "Scale" (study `scale`): where dense stops, the cheapest solver at each N,
whether the cost per vehicle-step is flat, read from small inputs."""

import unittest

from quadmr_report.sections import scale
from synthetic import scale_row
from reportcase import PageCase

HEADER = ["N", "method", "linear_solver", "status", "reason", "wall_s", "cpu_s", "setup_s", "steps",
          "us_per_vehicle_step", "ms_per_vehicle", "cpu_us_per_vehicle_step", "rhs_evals_per_vehicle",
          "jacobian_nnz", "nnz_per_vehicle", "peak_rss_mb"]


def rows(*raw):
    return [dict(zip(HEADER, [str(v) for v in r])) for r in raw]


class ScaleTest(unittest.TestCase):
    def test_both_paths_are_paired_by_method_and_n_where_the_data_has_both(self):
        # Issue 24: runs.csv's column `path`; the scalar run of a batched method is "<method>/scalar".
        raw = [scale_row(1000, "rk4", "ok", 0.12) + ["batched"], scale_row(1000, "rk4/scalar", "ok", 0.36) + ["scalar"],
               scale_row(10, "rk4", "ok", 0.2) + ["batched"], scale_row(1000, "cvode/klu", "ok", 1.8) + [""],
               scale_row(1000, "mr-euler-forward", "ok", 0.02) + ["batched"]]
        rs = [dict(zip(HEADER + ["path"], [str(v) for v in r])) for r in raw]
        pairs = scale.path_pairs(rs)
        self.assertEqual(len(pairs), 1)  # rk4 at N = 10 and mr-euler-forward lack a scalar row
        method, n, batched, scalar = pairs[0]
        self.assertEqual((method, n), ("rk4", 1000))
        self.assertAlmostEqual(scalar / batched, 3.0)
        self.assertEqual(scale.path_pairs(rows(scale_row(10, "rk4", "ok", 1.0))), [])  # no column: nothing

    def test_growth_is_the_last_size_over_the_first_and_flatness_is_the_spread(self):
        rs = rows(scale_row(1, "rk4", "ok", 5.0), scale_row(10, "rk4", "ok", 1.0), scale_row(1000, "rk4", "ok", 1.08),
                  scale_row(10, "cvode/gmres", "ok", 1.0), scale_row(1000, "cvode/gmres", "ok", 1.5))
        fl = scale.flatness(rs, "rk4")
        self.assertAlmostEqual(fl["growth"], 1.08)  # N = 1 is left out: the sweep starts at 10
        self.assertEqual(fl["ns"], [10, 1000])
        self.assertIn("flat within 10 %", scale.flat_sentence("rk4", fl))
        self.assertIn("grows 1.5×", scale.flat_sentence("cvode/gmres", scale.flatness(rs, "cvode/gmres")))
        self.assertIn("not flat (max/min 1.5)", scale.flat_sentence("cvode/gmres", scale.flatness(rs, "cvode/gmres")))
        self.assertIsNone(scale.flatness(rs, "cvode/klu"))

    def test_a_cost_that_rises_then_falls_back_is_said_to_shrink_not_to_grow(self):
        # Issue 22: from N = 10 to 10^4 rk4 goes 1.0, 1.19, 1.05, 0.97: it shrinks to 0.97x,
        # although max / min is 1.23.
        rs = rows(*[scale_row(n, "rk4", "ok", c) for n, c in ((10, 1.0), (100, 1.19), (1000, 1.05), (10000, 0.97))])
        fl = scale.flatness(rs, "rk4")
        self.assertAlmostEqual(fl["growth"], 0.97)
        self.assertAlmostEqual(fl["spread"], 1.19 / 0.97)
        text = scale.flat_sentence("rk4", fl)
        self.assertIn("from N = 10 to 10000 its cost per vehicle-step shrinks to 0.97× (3 % less)", text)
        self.assertNotIn("grows", text)

    def test_where_dense_stops(self):
        rs = rows(scale_row(10, "cvode/dense", "ok", 1.0, steps=100), scale_row(10, "cvode/klu", "ok", 2.0, steps=100),
                  scale_row(100, "cvode/dense", "ok", 9.0, steps=100), scale_row(100, "cvode/klu", "ok", 2.0, steps=100),
                  scale_row(10000, "cvode/dense", "refused", 0, reason="needs 1.15e+11 bytes"))
        limit, stopped = scale.dense_limit(rs)
        self.assertEqual(limit, 100)
        self.assertEqual(stopped, [(10000, "refused", "needs 1.15e+11 bytes")])


class ScalePageTest(PageCase):
    def test_the_section_draws_its_figure_and_names_the_refusal(self):
        page, err = self.build()
        self.assertInPage("scale_cost_per_vehicle.png", page)
        self.assertInPage("Dense runs up to N = 100", page)
        self.assertInPage("at N = 10000 it is refused", page)
        self.assertInPage("rk4: from N = 10 to 10000 its cost per vehicle-step grows 1.03×", page)
        self.assertInPage("flat within 10 %", page)
        self.assertInPage("scale_work_precision.png", page)
        # At equal accuracy, interpolated on each method's own points (no "cheapest run" at fixed settings).
        self.assertInPage("At N = 1000, the cheapest method at equal accuracy", page)
        self.assertNotInPage("cheapest method</th>", page)


if __name__ == "__main__":
    unittest.main()
