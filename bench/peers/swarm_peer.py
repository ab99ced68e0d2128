"""An independent implementation of the swarm of SPEC 1.7 in numpy, written from the
spec (not from the C++): N closed loops of eq. (1) + the cascade controller of SPEC
1.2, ring-coupled through their references, integrated by classic RK4.  The test
(test_swarm_peer.py) compares it with `quadmr simulate --set model=swarm`.

The vehicles are evaluated together as arrays (structure of arrays): Y has shape
(N, 12), one row per vehicle, columns x y z vx vy vz phi theta psi p q r.

RotorSwarm is the same swarm with the vehicles of SPEC 1.6 (`params.vehicle =
"rotors"`, 16 states, w1..w4 after r): its vehicle equations are rotors_peer's
(RotorQuadrotor's controller, eq. (1) at the rotors' wrench, mixer and lags),
imported, not copied; only the formation reference is this file's.
"""

import math

import numpy as np

import rotors_peer

# SPEC 1.1, Table 1 (bebop2), and the controller defaults of SPEC 1.2.
M, IXX, IYY, IZZ, CD, G = 0.4875, 0.00223, 0.00299, 0.00480, 0.1, 9.81
KP_XY, KD_XY, KP_Z, KD_Z = 1.0, 1.8, 2.0, 2.5
K_ATT, K_YAW, K_RATE, ALPHA_MAX = 6.0, 3.0, 0.05, 0.349
# Scenario `step`: c(t) = (1, 1, 1), psi_r = 0.5, t in [0, 5].
STEP_REFERENCE = (1.0, 1.0, 1.0)
STEP_PSI = 0.5


class Swarm:
    """SPEC 1.7 with N vehicles, K ring neighbours, gain k_c, spacing d."""

    def __init__(self, n, k=2, k_c=0.2, d=2.0, reference=STEP_REFERENCE, psi_r=STEP_PSI):
        self.n, self.k, self.k_c, self.d = n, k, k_c, d
        self.reference = np.asarray(reference, dtype=float)
        self.psi_r = psi_r
        w = math.isqrt(n)
        if w * w < n:
            w += 1  # W = ceil(sqrt N)
        i = np.arange(n)
        self.offsets = d * np.stack([i % w, i // w, np.zeros(n)], axis=1).astype(float)
        # Ring neighbours j = i +- 1 .. i +- K/2 (mod N), without i and without repeats.
        self.neighbours = []
        for v in range(n):
            js = set()
            for step in range(1, k // 2 + 1):
                js.update({(v + step) % n, (v - step) % n})
            js.discard(v)
            self.neighbours.append(sorted(js))
        # Coupling as a matrix L: sum_j (e_j - e_i) over the neighbours.
        self.coupling = np.zeros((n, n))
        for v, js in enumerate(self.neighbours):
            for j in js:
                self.coupling[v, j] += 1.0
                self.coupling[v, v] -= 1.0

    def initial_state(self):
        i = np.arange(self.n, dtype=float)
        a, b, c = np.sin(1.3 * i + 0.7), np.cos(2.1 * i + 0.3), np.sin(0.37 * i + 1.1)
        y = np.zeros((self.n, 12))
        y[:, 0:3] = self.offsets + np.stack([0.5 * a, 0.5 * b, 0.2 * c], axis=1)
        y[:, 6], y[:, 7], y[:, 8] = 0.1 * b, -0.1 * a, 0.2 * c
        return y

    def references(self, y):
        """s_r,i = c + o_i + k_c sum_j ((s_j - o_j) - (s_i - o_i))."""
        rel = y[:, 0:3] - self.offsets
        return self.reference + self.offsets + self.k_c * (self.coupling @ rel)

    def rhs(self, y):
        x, yy, z, vx, vy, vz, phi, th, psi, p, q, r = y.T
        ref = self.references(y)
        ax = KP_XY * (ref[:, 0] - x) - KD_XY * vx
        ay = KP_XY * (ref[:, 1] - yy) - KD_XY * vy
        az = KP_Z * (ref[:, 2] - z) - KD_Z * vz
        sphi, cphi, sth, cth = np.sin(phi), np.cos(phi), np.sin(th), np.cos(th)
        spsi, cpsi = np.sin(psi), np.cos(psi)
        u1 = M * (G + az) / (cphi * cth)
        a = ALPHA_MAX
        theta_d = a * np.tanh(((ax * cpsi + ay * spsi) / G) / a)
        phi_d = a * np.tanh(((ax * spsi - ay * cpsi) / G) / a)
        u2 = K_RATE * (K_ATT * (phi_d - phi) - p)
        u3 = K_RATE * (K_ATT * (theta_d - th) - q)
        u4 = K_RATE * (K_YAW * (self.psi_r - psi) - r)
        f = np.empty_like(y)
        f[:, 0], f[:, 1], f[:, 2] = vx, vy, vz
        f[:, 3] = u1 * (spsi * sphi + cpsi * sth * cphi) / M - CD * vx
        f[:, 4] = u1 * (spsi * sth * cphi - cpsi * sphi) / M - CD * vy
        f[:, 5] = u1 * cth * cphi / M - G - CD * vz
        tth = sth / cth
        f[:, 6] = p + r * cphi * tth + q * sphi * tth
        f[:, 7] = q * cphi - r * sphi
        f[:, 8] = (r * cphi + q * sphi) / cth
        f[:, 9] = (u2 + q * r * (IYY - IZZ)) / IXX
        f[:, 10] = (u3 + p * r * (IZZ - IXX)) / IYY
        f[:, 11] = (u4 + p * q * (IXX - IYY)) / IZZ
        return f


class RotorSwarm(Swarm):
    """SPEC 1.7 with the 16-state vehicles of SPEC 1.6: Y has shape (N, 16)."""

    def __init__(self, n, k=2, k_c=0.2, d=2.0, reference=STEP_REFERENCE, psi_r=STEP_PSI):
        super().__init__(n, k, k_c, d, reference, psi_r)
        self.vehicle = rotors_peer.RotorQuadrotor(None)

    def initial_state(self):
        y = np.zeros((self.n, 16))
        y[:, :12] = super().initial_state()
        y[:, 12:] = self.vehicle.hover_speed()  # rotors at hover
        return y

    def rhs(self, y):
        ref = self.references(y)
        f = np.empty_like(y)
        for i in range(self.n):
            # rotors_peer's vehicle at this vehicle's reference s_r,i, psi_r.
            self.vehicle.ref = (ref[i, 0], ref[i, 1], ref[i, 2], self.psi_r)
            f[i] = self.vehicle(0.0, y[i])
        return f


def rk4(swarm, h, t_final, every):
    """Classic RK4 at step h to t_final; the flat state every `every` steps."""
    y = swarm.initial_state()
    steps = int(round(t_final / h))
    rows = [y.reshape(-1).copy()]
    for k in range(steps):
        k1 = swarm.rhs(y)
        k2 = swarm.rhs(y + 0.5 * h * k1)
        k3 = swarm.rhs(y + 0.5 * h * k2)
        k4 = swarm.rhs(y + h * k3)
        y = y + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        if (k + 1) % every == 0:
            rows.append(y.reshape(-1).copy())
    return np.array(rows)
