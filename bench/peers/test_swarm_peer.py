"""The swarm of SPEC 1.7 in numpy (swarm_peer.py) against `quadmr simulate`
(ctest bench_swarm_peer; QUADMR_CLI names the CLI): RK4 at h = 0.001 on both, every
state of every vehicle at every 0.01 output over scenario `step`, at N = 3 (K = 2)
and N = 8 (K = 4), agree to 1e-9; the same with the rotor vehicles of SPEC 1.6
(`params.vehicle = "rotors"`, RotorSwarm), relative to each state's scale (the rotor
speeds are about 600 rad/s).
"""

import csv
import io
import os
import subprocess
import unittest

import numpy as np

import swarm_peer


def quadmr_cli():
    return os.environ.get("QUADMR_CLI", os.path.join(os.path.dirname(__file__), "..", "..",
                                                     "build", "quadmr"))


def simulate(cli, sets):
    args = [cli, "simulate", "--out", "-"]
    for s in sets:
        args += ["--set", s]
    out = subprocess.run(args, check=True, capture_output=True, text=True).stdout
    rows = list(csv.reader(io.StringIO(out)))
    return rows[0], np.array([[float(v) for v in row] for row in rows[1:]])


class SwarmPeer(unittest.TestCase):
    def setUp(self):
        self.cli = quadmr_cli()
        if not os.path.exists(self.cli):
            self.fail(f"quadmr CLI not found at {self.cli} (set QUADMR_CLI)")

    def assert_agrees(self, n, k, rotors=False):
        sets = ["model=swarm", f"params.N={n}", f"params.K={k}", "integrator.name=rk4",
                "integrator.h=0.001", "output_dt=0.01"]
        if rotors:
            sets += ["params.vehicle=rotors", "partition=none"]
        header, cpp = simulate(self.cli, sets)
        self.assertEqual(header[:3], ["t", "x.0", "y.0"])
        self.assertEqual(header[-1], f"w4.{n - 1}" if rotors else f"r.{n - 1}")
        peer = swarm_peer.RotorSwarm if rotors else swarm_peer.Swarm
        py = swarm_peer.rk4(peer(n, k), 0.001, 5.0, 10)
        self.assertEqual(py.shape, cpp[:, 1:].shape)
        # Per state, relative to max(1, max_t |y|): rotor speeds near 600 carry 1e-13 ulps.
        scale = np.maximum(1.0, np.abs(py).max(axis=0))
        diff = float((np.abs(py - cpp[:, 1:]) / scale).max())
        self.assertLessEqual(diff, 1e-9, f"N = {n}: max |python - quadmr| = {diff}")
        # The coupling matters: vehicles moved, and not as their uncoupled selves would.
        uncoupled = swarm_peer.rk4(peer(n, k, k_c=0.0), 0.001, 5.0, 10)
        self.assertGreater(float(np.abs(uncoupled - py).max()), 1e-3)

    def test_three_vehicles_agree_with_quadmr(self):
        self.assert_agrees(3, 2)

    def test_eight_vehicles_with_four_neighbours_agree_with_quadmr(self):
        self.assert_agrees(8, 4)

    def test_three_rotor_vehicles_agree_with_quadmr(self):
        self.assert_agrees(3, 2, rotors=True)

    def test_eight_rotor_vehicles_with_four_neighbours_agree_with_quadmr(self):
        self.assert_agrees(8, 4, rotors=True)


if __name__ == "__main__":
    unittest.main()
