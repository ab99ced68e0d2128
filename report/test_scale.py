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
    def test_flat_within_ten_percent_is_said_so_and_growth_is_not(self):
        rs = rows(scale_row(1, "rk4", "ok", 5.0), scale_row(10, "rk4", "ok", 1.0), scale_row(1000, "rk4", "ok", 1.08),
                  scale_row(10, "cvode/gmres", "ok", 1.0), scale_row(1000, "cvode/gmres", "ok", 1.5))
        ratio, ns = scale.flatness(rs, "rk4")
        self.assertAlmostEqual(ratio, 1.08)  # N = 1 is left out: the sweep starts at 10
        self.assertEqual(ns, [10, 1000])
        self.assertIn("flat within 10 %", scale.flat_sentence("rk4", (ratio, ns)))
        self.assertIn("not flat: it grows 1.5×", scale.flat_sentence("cvode/gmres", scale.flatness(rs, "cvode/gmres")))
        self.assertIsNone(scale.flatness(rs, "cvode/klu"))

    def test_cheapest_at_each_n_and_where_dense_stops(self):
        rs = rows(scale_row(10, "cvode/dense", "ok", 1.0, steps=100), scale_row(10, "cvode/klu", "ok", 2.0, steps=100),
                  scale_row(100, "cvode/dense", "ok", 9.0, steps=100), scale_row(100, "cvode/klu", "ok", 2.0, steps=100),
                  scale_row(10000, "cvode/dense", "refused", 0, reason="needs 1.15e+11 bytes"))
        best = scale.cheapest_by_n(rs)
        self.assertEqual(best[10][0], "cvode/dense")
        self.assertEqual(best[100][0], "cvode/klu")
        limit, stopped = scale.dense_limit(rs)
        self.assertEqual(limit, 100)
        self.assertEqual(stopped, [(10000, "refused", "needs 1.15e+11 bytes")])


class ScalePrecisionTest(unittest.TestCase):
    def test_cheapest_point_per_accuracy_target(self):
        hdr = ["N", "method", "parameter_name", "parameter", "status", "error", "time_us"]
        rs = [dict(zip(hdr, [str(v) for v in r])) for r in (
            (1000, "rk4", "h", 0.01, "ok", 8e-6, 8000), (1000, "rk4", "h", 0.005, "ok", 5e-7, 16000),
            (1000, "cvode/klu", "rtol", 1e-6, "ok", 2e-5, 10000), (1000, "cvode/klu", "rtol", 1e-8, "ok", 4e-7, 30000),
            (1000, "arkode-erk", "rtol", 1e-4, "failed", 1e-9, 100))]
        self.assertEqual(scale.cheapest_at(rs, 1e-3)[:3], ("rk4", "h", 0.01))
        self.assertAlmostEqual(scale.cheapest_at(rs, 1e-3)[3], 0.008)  # ms per vehicle
        self.assertEqual(scale.cheapest_at(rs, 1e-6)[0], "rk4")  # the failed point does not count
        self.assertIsNone(scale.cheapest_at(rs, 1e-10))
        self.assertIn("error ≤ 1e-06: rk4 at h = 0.005", scale.precision_sentence(rs, 1000))


class ScalePageTest(PageCase):
    def test_the_section_draws_its_figure_and_names_the_refusal(self):
        page, err = self.build()
        self.assertInPage("scale_cost_per_vehicle.png", page)
        self.assertInPage("Dense runs up to N = 100", page)
        self.assertInPage("at N = 10000 it is refused", page)
        self.assertInPage("rk4: cost per vehicle-step flat within 10 %", page)
        self.assertInPage("scale_work_precision.png", page)
        self.assertInPage("At N = 1000, the cheapest run per accuracy", page)


if __name__ == "__main__":
    unittest.main()
