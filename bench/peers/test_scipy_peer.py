"""Smoke test of the scipy peer (ctest bench_scipy_peer; QUADMR_CLI names the CLI).

The Python port of the closed-loop RHS must be the model the C++ suite runs: RK4 at
h = 0.001 on it matches `quadmr simulate` (rk4, h = 0.001) to 1e-9 on every state at
every 0.01 output, in scenario `step` and in `aggressive`, where the tilt saturates
(tanh far from linear).  Then one quick peer run writes its JSON with every row.
"""

import json
import os
import tempfile
import unittest

import numpy as np

import scipy_peer


class ScipyPeer(unittest.TestCase):
    def setUp(self):
        self.cli = scipy_peer.quadmr_cli()
        if not os.path.exists(self.cli):
            self.fail(f"quadmr CLI not found at {self.cli} (set QUADMR_CLI)")

    def assert_port_matches_cli(self, scenario):
        sets = [f"scenario={scenario}", "integrator.name=rk4", "integrator.h=0.001",
                "output_dt=0.01"]
        cpp = scipy_peer.simulate(self.cli, sets)
        rhs = scipy_peer.make_rhs(scipy_peer.SCENARIOS[scenario])
        py = scipy_peer.rk4(rhs, [0.0] * 12, 0.001, scipy_peer.T_FINAL, 10)
        self.assertEqual(py.shape, cpp[:, 1:].shape)
        np.testing.assert_allclose(cpp[:, 0], np.arange(py.shape[0]) * 0.01, atol=1e-12)
        diff = float(np.abs(py - cpp[:, 1:]).max())
        self.assertLessEqual(diff, 1e-9, f"{scenario}: max |python - quadmr| = {diff}")
        # Not a trivially quiet trajectory: every state moves.
        self.assertTrue((np.abs(cpp[:, 1:]).max(axis=0) > 1e-3).all())

    def test_rhs_port_matches_quadmr_simulate_on_step(self):
        self.assert_port_matches_cli("step")

    def test_rhs_port_matches_quadmr_simulate_on_aggressive(self):
        self.assert_port_matches_cli("aggressive")

    def test_quick_run_writes_every_row_at_the_target_accuracy(self):
        with tempfile.TemporaryDirectory() as tmp:
            out = os.path.join(tmp, "peers_scipy.json")
            scipy_peer.main(["--quadmr", self.cli, "--target-error", "1e-8", "--repeats", "1",
                             "--quick", "--out", out, "--bench-json", os.path.join(tmp, "none")])
            with open(out) as f:
                doc = json.load(f)
        names = {row["name"]: row for row in doc["runs"]}
        for name in ("scipy_RK45_matched", "scipy_RK45_1e-8", "scipy_DOP853_matched",
                     "scipy_DOP853_1e-8"):
            self.assertIn(name, names)
            row = names[name]
            self.assertEqual(row["status"], "ok", name)
            self.assertGreater(row["nfev"], 0, name)
            self.assertGreater(row["time_s_min"], 0.0, name)
        for name in ("scipy_RK45_matched", "scipy_DOP853_matched"):
            self.assertLessEqual(names[name]["global_error"], 1e-8, name)
        self.assertEqual(doc["target"]["global_error"], 1e-8)
        self.assertGreater(doc["rhs_us_per_call"], 0.0)


if __name__ == "__main__":
    unittest.main()
