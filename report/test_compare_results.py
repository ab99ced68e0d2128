"""Tests of compare_results.py: timing columns and provenance are left out, computed
values are compared exactly, rows chosen by a time are dropped only where they are."""

import json
import os
import tempfile
import unittest

import compare_results as cr


def write(root, rel, text):
    path = os.path.join(root, rel)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        f.write(text)


class CompareResultsTest(unittest.TestCase):
    def folders(self, csv_a, csv_b, name="s/points.csv"):
        a, b = tempfile.mkdtemp(), tempfile.mkdtemp()
        write(a, name, csv_a)
        write(b, name, csv_b)
        return a, b

    def test_timing_columns_are_left_out_and_values_compared(self):
        a, b = self.folders("method,error,time_us,time_us_median,rhs_evals\nrk4,0.5,10,11,400\n",
                            "method,error,time_us,time_us_median,rhs_evals\nrk4,0.5,99,98,400\n")
        self.assertEqual(cr.compare_folders(a, b), [])
        a, b = self.folders("method,error,rhs_evals\nrk4,0.5,400\n",
                            "method,error,rhs_evals\nrk4,0.50000000001,400\n")
        diffs = cr.compare_folders(a, b)
        self.assertEqual(len(diffs), 1)
        self.assertIn("column error", diffs[0])
        self.assertEqual(cr.compare_folders(a, b, rtol=1e-9), [])

    def test_atol_admits_values_near_zero_that_rtol_alone_does_not(self):
        a, b = self.folders("t,x.0\n0,1e-17\n", "t,x.0\n0,3e-17\n", name="s/swarm.csv")
        self.assertEqual(len(cr.compare_folders(a, b, rtol=1e-12)), 1)
        self.assertEqual(cr.compare_folders(a, b, rtol=1e-12, atol=1e-15), [])
        a, b = self.folders("t,x.0\n0,1.0\n", "t,x.0\n0,1.001\n", name="s/swarm.csv")
        self.assertEqual(len(cr.compare_folders(a, b, rtol=1e-6, atol=1e-6)), 1)

    def test_rows_selected_by_time_are_dropped_only_in_pareto(self):
        head = "cost_measure,method,cost\n"
        a, b = self.folders(head + "time_us,rk4,10\nrhs_evals,rk4,400\n",
                            head + "time_us,euler,3\ntime_us,rk4,4\nrhs_evals,rk4,400\n",
                            name="w/pareto.csv")
        self.assertEqual(cr.compare_folders(a, b), [])
        a, b = self.folders(head + "rhs_evals,rk4,400\n", head + "rhs_evals,rk4,401\n",
                            name="w/pareto.csv")
        self.assertEqual(len(cr.compare_folders(a, b)), 1)

    def test_json_provenance_and_timing_keys_are_left_out(self):
        a, b = tempfile.mkdtemp(), tempfile.mkdtemp()
        write(a, "s/meta.json", json.dumps({"build": {"git_hash": "x"}, "wall_time_s": 1,
                                            "saving_percent": 70, "saving_percent_rhs": 87.5,
                                            "status": "ok"}))
        write(b, "s/meta.json", json.dumps({"build": {"git_hash": "y"}, "wall_time_s": 2,
                                            "saving_percent": 71, "saving_percent_rhs": 87.5,
                                            "status": "ok"}))
        self.assertEqual(cr.compare_folders(a, b), [])
        write(b, "s/meta.json", json.dumps({"saving_percent_rhs": 80, "status": "ok"}))
        self.assertEqual(len(cr.compare_folders(a, b)), 1)

    def test_crossover_rows_and_headline_chosen_by_time_are_left_out(self):
        head = "metric,cost_measure,verdict,factor\n"
        a, b = self.folders(head + "error,time_us,tie,1.1\nerror,rhs_evals,multirate,2\n",
                            head + "error,time_us,multirate,1.3\nerror,rhs_evals,multirate,2\n",
                            name="c/bands.csv")
        self.assertEqual(cr.compare_folders(a, b), [])
        a, b = tempfile.mkdtemp(), tempfile.mkdtemp()
        items = [{"cost_measure": "time_us", "factor": 1.1}, {"cost_measure": "rhs_evals", "factor": 2}]
        write(a, "c/summary.json", json.dumps({"headline": "tie", "crossovers": items}))
        items[0]["factor"] = 1.3
        write(b, "c/summary.json", json.dumps({"headline": "wins", "crossovers": items}))
        self.assertEqual(cr.compare_folders(a, b), [])
        items[1]["factor"] = 3
        write(b, "c/summary.json", json.dumps({"headline": "wins", "crossovers": items}))
        self.assertEqual(len(cr.compare_folders(a, b)), 1)

    def test_a_step_interpolated_on_the_time_envelope_is_left_out(self):
        # Mpi.Split.study-speedup: the two runs bracketing the error on the envelope by
        # time differed between the serial and the 2-rank run (0.07475 vs 0.07434).
        a, b = tempfile.mkdtemp(), tempfile.mkdtemp()
        write(a, "s/summary.json", json.dumps({"equal_accuracy_global": {
            "rk4_h_interpolated": 0.07475, "mr_error": 1e-3}}))
        write(b, "s/summary.json", json.dumps({"equal_accuracy_global": {
            "rk4_h_interpolated": 0.07434, "mr_error": 1e-3}}))
        self.assertEqual(cr.compare_folders(a, b), [])
        a, b = self.folders("seed,rk4_h_interpolated,rk4_h_interpolated_global,e_pos_exact\n1,0.1,0.07,2\n",
                            "seed,rk4_h_interpolated,rk4_h_interpolated_global,e_pos_exact\n1,0.09,0.08,2\n",
                            name="s/robustness.csv")
        self.assertEqual(cr.compare_folders(a, b), [])
        write(a, "s/summary.json", json.dumps({"equal_accuracy_global": {
            "rk4_h_interpolated": 0.07475, "mr_error": 1e-3}}))
        write(b, "s/summary.json", json.dumps({"equal_accuracy_global": {
            "rk4_h_interpolated": 0.07434, "mr_error": 2e-3}}))
        diffs = cr.compare_folders(a, b)
        self.assertEqual(len(diffs), 1)
        self.assertIn("mr_error", diffs[0])

    def test_process_measurements_are_left_out(self):
        a, b = self.folders("N,setup_s,ms_per_vehicle,peak_rss_mb,steps\n1,0.1,2,30,5\n",
                            "N,setup_s,ms_per_vehicle,peak_rss_mb,steps\n1,0.2,3,40,5\n")
        self.assertEqual(cr.compare_folders(a, b), [])

    def test_a_file_missing_on_one_side_is_a_difference(self):
        a, b = self.folders("x\n1\n", "x\n1\n")
        write(b, "s/extra.csv", "x\n1\n")
        self.assertEqual(cr.compare_folders(a, b), ["s/extra.csv: only in B"])


if __name__ == "__main__":
    unittest.main()
