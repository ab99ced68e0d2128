"""`quadrotor-rotors` against its independent implementation (ctest rotors_peer, label python).

The done-when of issue 14: `quadmr simulate --set model=quadrotor-rotors` with rk4 at
h = 1e-4 agrees with rotors_peer.py's solve_ivp (DOP853, rtol = atol = 1e-12) to 1e-8 in
SPEC 3's global state error (per component scaled by max_t |y_ref,i| + 1e-3) on
scenario `step`.  And the eigen study's eigenvalues along the trajectory equal those of
the peer's finite-difference Jacobian on its own trajectory: at tau_m = 0.5 ms four
rotor modes near -2000 and the next near -14 (SPEC 1.6), at 20 ms no gap.  QUADMR_CLI
names the CLI.
"""

import csv
import os
import subprocess
import tempfile
import unittest

import numpy as np

import rotors_peer

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))


def quadmr_cli():
    return os.environ.get("QUADMR_CLI") or os.path.join(ROOT, "build", "quadmr")


def read_csv(path):
    with open(path, newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        return header, [row for row in reader]


def global_state_error(y, y_ref):
    scale = np.abs(y_ref).max(axis=0) + 1e-3
    return float((np.abs(y - y_ref) / scale).max())


class RotorsPeer(unittest.TestCase):
    def setUp(self):
        self.cli = quadmr_cli()
        if not os.path.exists(self.cli):
            self.fail(f"quadmr CLI not found at {self.cli} (set QUADMR_CLI)")

    def quadmr(self, *args):
        subprocess.run([self.cli, *args], check=True, stdout=subprocess.DEVNULL,
                       stderr=subprocess.PIPE)

    def simulate_rk4(self, tau_m, h):
        with tempfile.TemporaryDirectory() as tmp:
            out = os.path.join(tmp, "run.csv")
            self.quadmr("simulate", "--out", out, "--set", "model=quadrotor-rotors",
                        "--set", f"params.tau_m={tau_m}", "--set", "integrator.name=rk4",
                        "--set", f"integrator.h={h}", "--set", "output_dt=0.01")
            header, rows = read_csv(out)
        self.assertEqual(header, ["t"] + rotors_peer.STATE_NAMES)
        return np.array([[float(v) for v in row] for row in rows])

    def assert_agrees(self, tau_m, h, method, bound):
        cpp = self.simulate_rk4(tau_m, h)
        model = rotors_peer.RotorQuadrotor(rotors_peer.SCENARIOS["step"], {"tau_m": tau_m})
        t = rotors_peer.output_grid(0.01)
        np.testing.assert_allclose(cpp[:, 0], t, atol=1e-12)
        ref = rotors_peer.solve(model, t, method, 1e-12, 1e-12)
        err = global_state_error(cpp[:, 1:], ref)
        print(f"tau_m = {tau_m}: rk4 h = {h} against {method} 1e-12: global error {err:.3g}")
        self.assertLessEqual(err, bound)
        # Not a quiet trajectory: every state moves, the rotors leave hover.
        self.assertTrue((np.ptp(ref, axis=0) > 1e-3).all())

    def test_rk4_agrees_with_the_peer_to_1e_8_at_the_default_tau_m(self):
        self.assert_agrees(0.02, 1e-4, "DOP853", 1e-8)

    def test_rk4_agrees_with_the_peer_to_1e_8_at_the_smallest_tau_m(self):
        # Stiff for DOP853 (|lambda| = 2000), so the reference is Radau.  RK4 at
        # h = 1e-4 is 2.8e-7 off here, in the rotors' first transient (|lambda| h = 0.2):
        # its own error, falling 17x at h = 5e-5 (fourth order); at 2.5e-5 it is below 1e-8.
        self.assert_agrees(0.0005, 2.5e-5, "Radau", 1e-8)

    def eigen_study(self, tau_m, tmp):
        self.quadmr("study", "eigen", "--quick", "--out", tmp, "--set", "model=quadrotor-rotors",
                    "--set", f"params.tau_m={tau_m}")
        header, rows = read_csv(os.path.join(tmp, "eigen", "eigenvalues.csv"))
        self.assertEqual(header, ["t", "index", "re", "im"])
        by_t = {}
        for t, _, re, im in rows:
            by_t.setdefault(float(t), []).append(complex(float(re), float(im)))
        return by_t

    def assert_eigenvalues_match(self, tau_m):
        model = rotors_peer.RotorQuadrotor(rotors_peer.SCENARIOS["step"], {"tau_m": tau_m})
        with tempfile.TemporaryDirectory() as tmp:
            by_t = self.eigen_study(tau_m, tmp)
        rates = {}
        for t in (1.0, 3.0, 5.0):
            ours = sorted(by_t[t], key=lambda z: (z.real, z.imag))
            peer = rotors_peer.eigenvalues(model, t)
            self.assertEqual(len(ours), 16)
            # The eigen study linearises along RK4 at h = 1e-3, |lambda| h = 2 for the rotors
            # at tau_m = 0.5 ms (stable, but the start transient is damped by 0.33 per
            # step instead of exp(-2)): its states differ from the peer's by up to 1e-4
            # at t = 1, and so do the eigenvalues (3e-9 at tau_m = 20 ms).
            for a, b in zip(ours, peer):
                self.assertLess(abs(a - b), 1e-3 * max(1.0, abs(b)), f"t = {t}: {a} vs {b}")
            rates[t] = sorted((abs(z.real) for z in peer), reverse=True)
        return rates

    def test_eigenvalues_at_half_a_millisecond_show_the_gap_of_spec_1_6(self):
        for t, r in self.assert_eigenvalues_match(0.0005).items():
            self.assertTrue(all(abs(x - 2000.0) < 50.0 for x in r[:4]), (t, r[:5]))
            self.assertAlmostEqual(r[4], 14.0, delta=1.0)
            self.assertGreater(r[3] / r[4], 130.0)

    def test_eigenvalues_at_twenty_milliseconds_show_no_gap(self):
        for t, r in self.assert_eigenvalues_match(0.02).items():
            self.assertTrue(all(r[i] / r[i + 1] < 5.0 for i in range(5)), (t, r[:7]))


if __name__ == "__main__":
    unittest.main()
