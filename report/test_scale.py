#!/usr/bin/python3
"""Section "Scale" (study `scale`): where dense stops, the cheapest solver at each N,
whether the cost per vehicle-step is flat, read from small inputs."""

import unittest

from quadmr_report import equal
from quadmr_report.loading import Table
from quadmr_report.sections import advice, scale
from synthetic import scale_row
from reportcase import PageCase

HEADER = ["N", "method", "linear_solver", "status", "reason", "wall_s", "cpu_s", "setup_s", "steps",
          "us_per_vehicle_step", "ms_per_vehicle", "cpu_us_per_vehicle_step", "rhs_evals_per_vehicle",
          "jacobian_nnz", "nnz_per_vehicle", "peak_rss_mb"]


def rows(*raw):
    return [dict(zip(HEADER, [str(v) for v in r])) for r in raw]


class LikeWithLikeTest(unittest.TestCase):
    """Issue 32: the swarm's verdicts set batched against batched and scalar against scalar."""

    def test_the_swarm_is_compared_within_each_evaluation_path(self):
        cols = ["N", "method", "partition", "parameter_name", "parameter", "status", "error", "e_pos", "time_us",
                "time_us_median", "path"]
        body = []
        for h in (0.01, 0.005):  # rk4: e_pos 1e-4 (h / 0.01)^4; batched 1 ms / h, scalar 3 ms / h
            body.append([1000, "rk4", "none", "h", h, "ok", 1e-3 * (h / 0.01) ** 4, 1e-4 * (h / 0.01) ** 4, 1 / h,
                         1 / h, "batched"])
            body.append([1000, "rk4/scalar", "none", "h", h, "ok", 1e-3 * (h / 0.01) ** 4, 1e-4 * (h / 0.01) ** 4,
                         3 / h, 3 / h, "scalar"])
        for tol in (1e-3, 1e-5):  # arkode-erk: e_pos 0.1 rtol at 200 us (rtol 1e-3) and 400 us (1e-5)
            body.append([1000, "arkode-erk", "none", "rtol", tol, "ok", tol, 0.1 * tol, 200 if tol > 1e-4 else 400,
                         200 if tol > 1e-4 else 400, "scalar"])
        tbl = Table(cols, {c: [str(r[i]) for r in body] for i, c in enumerate(cols)})
        ctxs = advice.swarm_contexts(tbl)
        self.assertEqual([c.context for c in ctxs], ["N = 1000, batched path", "N = 1000, scalar path"])
        batched, scalar = (advice.band_row(c, 1e-4) for c in ctxs)
        # Batched: rk4 alone (no batched rival), never set against scalar SUNDIALS code.
        self.assertEqual((batched["method"], batched.get("runner_up"), batched["note"]),
                         ("rk4", None, "no other family reaches it"))
        # Scalar: arkode-erk at rtol 1e-3 (e_pos 1e-4, 200 us) against rk4/scalar at h = 0.01 (300 us);
        # batched rk4 (100 us) would have beaten both, unlike with unlike.
        self.assertEqual((scalar["method"], scalar["runner_up"]), ("arkode-erk", "rk4/scalar"))
        self.assertAlmostEqual(scalar["factor"], 1.5)
        self.assertNotEqual(scalar["verdict"], equal.NOT_REACHED)
        # Old results without the column: one context per N, as before.
        old = Table(cols[:-1], {c: [str(r[i]) for r in body] for i, c in enumerate(cols[:-1])})
        self.assertEqual([c.context for c in advice.swarm_contexts(old)], ["N = 1000"])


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


class PrecisionVerdictsTest(unittest.TestCase):
    """scale/precision_verdicts.csv on the page: per path, in e_pos, wall time and RHS equivalents side by
    side, the verdict recomputed from the factor (SPEC 3), consecutive alike bands as one row."""

    HEADER = ["N", "path", "metric", "cost_measure", "error_target", "single_rate", "single_rate_cost", "multirate",
              "multirate_cost", "factor", "factor_ci95_low", "factor_ci95_high", "factor_ci_level", "verdict",
              "dominates", "near_threshold"]

    def rows(self):
        nan = float("nan")
        out = []
        for path, single, mr in (("batched", "rk4", "mr-euler-forward/m=4"), ("scalar", "rk4/scalar", "mri-adaptive")):
            for metric in ("e_pos", "error"):
                # 1e-1: wall time 1.3x [1.05, 1.5] (the study wrote "multirate": the interval reaches below 1.1,
                # a tie); RHS 2x (a win).  1e-2 .. 1e-4: only single-rate reaches them.
                out.append([1000, path, metric, "time_us", 0.1, single, 130.0, mr, 100.0, 1.3, 1.05, 1.5, 0.97,
                            "multirate", "", 0])
                out.append([1000, path, metric, "rhs_evals", 0.1, single, 200.0, mr, 100.0, 2.0, 2.0, 2.0, nan,
                            "multirate", "", 0])
                for target in (1e-2, 1e-3, 1e-4):
                    for measure in ("time_us", "rhs_evals"):
                        out.append([1000, path, metric, measure, target, single, 300.0, "", nan, nan, nan, nan, nan,
                                    "single-rate", "", 0])
        return out

    def test_the_table_is_per_path_in_e_pos_with_both_measures_and_the_rule_recomputed(self):
        import os
        import shutil
        import tempfile
        from reportcase import render_part
        from synthetic import write_csv
        tmp = tempfile.mkdtemp(prefix="quadmr_scale_verdicts_")
        try:
            write_csv(os.path.join(tmp, "results", "scale", "precision_verdicts.csv"), self.HEADER, self.rows())
            rep, html = render_part(os.path.join(tmp, "results"), os.path.join(tmp, "out"), scale.part_scale_verdicts,
                                    "scale", "Scale")
        finally:
            shutil.rmtree(tmp)
        table = rep.facts["scale_verdicts"]
        self.assertEqual([r[:3] for r in table], [["1000", "batched", "0.1"], ["1000", "batched", "0.01 to 0.0001"],
                                                  ["1000", "scalar", "0.1"], ["1000", "scalar", "0.01 to 0.0001"]])
        self.assertEqual(table[0][3], "a tie: rk4 / mr-euler-forward/m=4 = 1.3× [1.05, 1.5] (coverage 97 %)")
        self.assertEqual(table[0][4], "multirate wins: rk4 / mr-euler-forward/m=4 = 2×")
        self.assertEqual(table[1][3], "single-rate wins: rk4 alone reaches it")
        self.assertIn("e_pos ≤", html)
        self.assertIn("RHS equivalents: verdict", html)
        self.assertNotIn("global state error (the cost", html)  # one metric: e_pos
