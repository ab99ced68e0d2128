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



if __name__ == "__main__":
    unittest.main()
