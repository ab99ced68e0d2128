#!/usr/bin/python3
"""The benchmark section's choice of rows and its side-by-side ratios."""

import unittest

from quadmr_report.sections import bench


class BenchTest(unittest.TestCase):
    def test_min_aggregate_is_preferred_and_ratios_are_of_cpu_times(self):
        def run(name, cpu_ns, agg=None, **counters):
            e = {"name": name + ("_" + agg if agg else ""), "run_name": name, "cpu_time": cpu_ns,
                 "real_time": cpu_ns * 1.5, "time_unit": "ns",
                 "run_type": "aggregate" if agg else "iteration", **counters}
            if agg:
                e["aggregate_name"] = agg
            return e
        entries = [run("BM_Run/rk4_h0.001", 1600.0), run("BM_Run/rk4_h0.001", 1500.0, "min", overhead_ratio=1.01),
                   run("BM_Run/rk4_h0.001", 1700.0, "mean"),
                   run("BM_Peer/odeint_rk4_h0.001", 1250.0, "min"),
                   run("BM_Run/cvode_1e-8", 440.0, "min"), run("BM_RawSundials/cvode_1e-8", 400.0, "min")]
        rows = bench.bench_rows(entries)
        self.assertEqual(rows["BM_Run/rk4_h0.001"]["cpu_time"], 1500.0)
        ratios = {r[0]: r[2] for r in bench.bench_ratio_rows(rows, [])}
        self.assertEqual(ratios["our RK4 against boost::odeint's"], "1.2")  # 1500 / 1250, CPU not real time
        self.assertEqual(ratios["SUNDIALS wrapper against raw C API: cvode"], "1.1")
        self.assertEqual(ratios["RK4 against its RHS-evaluation limit"], "1.01")


    def test_component_bound_is_the_documented_arithmetic(self):
        def row(name, cpu_ns, **counters):
            return {"name": name, "run_name": name, "cpu_time": cpu_ns, "time_unit": "ns",
                    "run_type": "iteration", **counters}
        rows = bench.bench_rows([
            row("BM_Rhs/full", 80.0), row("BM_RhsPart/tanh", 30.0),
            row("BM_RhsHeld/fast/paper", 50.0), row("BM_RhsHeld/slow/paper", 50.0),
            row("BM_RhsHold/paper", 80.0), row("BM_Rhs/slow/paper", 70.0), row("BM_Rhs/fast/paper", 60.0),
            # 1250 macro steps, 2500 full-RHS equivalents (m = 4 on paper)
            row("BM_Run/mr-euler-forward_H0.004_m4", 250000.0, rhs_evals=2500.0),
            row("BM_Run/mr-euler-interp_H0.04_m2", 20000.0, rhs_evals=2500.0 / 10 * 2 / 2)])
        table = {r[0]: r for r in bench.component_bound_rows(rows)}
        fwd = table["mr-euler-forward_H0.004_m4"]
        # bound = 1250 (30 Hold + 50 slow + 4 x 50 fast) = 350 us; limit = 2500 x 80 ns = 200 us
        self.assertEqual(fwd[1:7], ["250", "350", "0.714", "200", "1.25", "1.75"])
        self.assertEqual(fwd[7], "0.3")  # 1250 x 4 x 15 ns / 250 us
        # interp: plain groups, no Hold: 125 (70 + 2 x 60) = 23.75 us
        self.assertEqual(table["mr-euler-interp_H0.04_m2"][2], "23.8")


if __name__ == "__main__":
    unittest.main()
