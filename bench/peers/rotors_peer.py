#!/usr/bin/python3
"""An independent implementation of SPEC 1.6 (`quadrotor-rotors`) in numpy + scipy.

Written from the specification's text (sections 1.1, 1.2, 1.3 and 1.6), not from the
C++ model, so that agreement between the two checks both:

  * the rigid body of eq. (1) (12 states, world-frame velocity, Euler angles, body rates)
    driven by the wrench the four rotor speeds make: T_i = kT w_i^2,
    u1 = sum T_i, u2 = l (T2 - T4), u3 = l (T3 - T1), u4 = kQ (w1^2 - w2^2 + w3^2 - w4^2);
  * the cascade controller of SPEC 1.2, whose (u1..u4) is now a *command*;
  * the `+` mixer, T1c = u1/4 - u3/(2l) + u4/(4c), T2c = u1/4 + u2/(2l) - u4/(4c),
    T3c = u1/4 + u3/(2l) + u4/(4c), T4c = u1/4 - u2/(2l) - u4/(4c), c = kQ/kT, and
    w_i,cmd = clamp(sqrt(max(T_ic, 0)/kT), 0, w_max);
  * the rotor lags w_i' = (w_i,cmd - w_i)/tau_m, rotors starting at hover sqrt(m g/(4 kT)).

Here the wrench and the mixer are written as matrix products (the C++ writes them out
term by term), and the Jacobian for the eigenvalues is by central differences of this
right-hand side, not analytic.

    /usr/bin/python3 bench/peers/rotors_peer.py simulate --tau-m 0.02 --out peer.csv
        [--scenario step] [--method DOP853] [--rtol 1e-12] [--atol 1e-12] [--output-dt 0.01]
    /usr/bin/python3 bench/peers/rotors_peer.py eigen --tau-m 0.0005 [--t 0]

`simulate` writes the CSV of `quadmr simulate` (header t + the 16 state names);
`eigen` prints the eigenvalues of the closed-loop Jacobian at the scenario's start as
JSON (t > 0: on the peer's own trajectory at that time).
"""

import argparse
import json
import math
import sys

import numpy as np
from scipy.integrate import solve_ivp

STATE_NAMES = ["x", "y", "z", "vx", "vy", "vz", "phi", "theta", "psi", "p", "q", "r",
               "w1", "w2", "w3", "w4"]

# SPEC 1.1 Table 1 and SPEC 1.6: airframe bebop2 with its rotor parameters.
BEBOP2 = {"m": 0.4875, "Ixx": 0.00223, "Iyy": 0.00299, "Izz": 0.00480, "cd": 0.1, "g": 9.81,
          "l": 0.12, "kT": 3.32e-6, "kQ": 5.3e-8, "w_max": 1000.0, "tau_m": 0.02}
# SPEC 1.2 defaults.
GAINS = {"kp_xy": 1.0, "kd_xy": 1.8, "kp_z": 2.0, "kd_z": 2.5, "k_att": 6.0, "k_yaw": 3.0,
         "k_rate": 0.05, "alpha_max": 0.349}
# SPEC 1.3: the constant-reference scenarios (x_r, y_r, z_r, psi_r), y0 = 0, t in [0, 5].
SCENARIOS = {"step": (1.0, 1.0, 1.0, 0.5), "aggressive": (4.0, -3.0, 2.0, 1.2)}
T_FINAL = 5.0


class RotorQuadrotor:
    """y' = f(t, y) of SPEC 1.6 for a constant reference."""

    def __init__(self, reference, params=None, gains=None):
        self.p = dict(BEBOP2, **(params or {}))
        self.k = dict(GAINS, **(gains or {}))
        self.ref = reference
        p = self.p
        c = p["kQ"] / p["kT"]
        # Wrench from thrusts: u = W T (u4 from w^2 = T/kT: u4 = (kQ/kT)(T1 - T2 + T3 - T4)).
        self.W = np.array([[1.0, 1.0, 1.0, 1.0],
                           [0.0, p["l"], 0.0, -p["l"]],
                           [-p["l"], 0.0, p["l"], 0.0],
                           [c, -c, c, -c]])
        # The mixer of SPEC 1.6: T_c = M u_cmd.
        a, b = 1.0 / (2.0 * p["l"]), 1.0 / (4.0 * c)
        self.M = np.array([[0.25, 0.0, -a, b],
                           [0.25, a, 0.0, -b],
                           [0.25, 0.0, a, b],
                           [0.25, -a, 0.0, -b]])

    def hover_speed(self):
        p = self.p
        return math.sqrt(p["m"] * p["g"] / (4.0 * p["kT"]))

    def initial_state(self):
        y0 = np.zeros(16)
        y0[12:] = self.hover_speed()
        return y0

    def command(self, s):
        """The SPEC 1.2 controller's (u1, u2, u3, u4) at the 12 body states s."""
        k, g, m = self.k, self.p["g"], self.p["m"]
        x, y, z, vx, vy, vz, phi, theta, psi, p, q, r = s
        xr, yr, zr, psir = self.ref
        ax = k["kp_xy"] * (xr - x) - k["kd_xy"] * vx
        ay = k["kp_xy"] * (yr - y) - k["kd_xy"] * vy
        az = k["kp_z"] * (zr - z) - k["kd_z"] * vz
        A = k["alpha_max"]
        theta_d = A * math.tanh(((ax * math.cos(psi) + ay * math.sin(psi)) / g) / A)
        phi_d = A * math.tanh(((ax * math.sin(psi) - ay * math.cos(psi)) / g) / A)
        pd = k["k_att"] * (phi_d - phi)
        qd = k["k_att"] * (theta_d - theta)
        rd = k["k_yaw"] * (psir - psi)
        return np.array([m * (g + az) / (math.cos(phi) * math.cos(theta)),
                         k["k_rate"] * (pd - p), k["k_rate"] * (qd - q), k["k_rate"] * (rd - r)])

    def body(self, s, u):
        """Eq. (1) at body states s and wrench u."""
        P = self.p
        x, y, z, vx, vy, vz, phi, theta, psi, p, q, r = s
        sf, cf, st, ct, sp, cp = (math.sin(phi), math.cos(phi), math.sin(theta),
                                  math.cos(theta), math.sin(psi), math.cos(psi))
        u1, u2, u3, u4 = u
        return np.array([
            vx, vy, vz,
            u1 * (sp * sf + cp * st * cf) / P["m"] - P["cd"] * vx,
            u1 * (sp * st * cf - cp * sf) / P["m"] - P["cd"] * vy,
            u1 * ct * cf / P["m"] - P["g"] - P["cd"] * vz,
            p + r * cf * math.tan(theta) + q * sf * math.tan(theta),
            q * cf - r * sf,
            (r * cf + q * sf) / ct,
            (u2 + q * r * (P["Iyy"] - P["Izz"])) / P["Ixx"],
            (u3 + p * r * (P["Izz"] - P["Ixx"])) / P["Iyy"],
            (u4 + p * q * (P["Ixx"] - P["Iyy"])) / P["Izz"]])

    def __call__(self, t, y):
        P = self.p
        s, w = y[:12], y[12:]
        wrench = self.W @ (P["kT"] * w * w)
        thrust_cmd = self.M @ self.command(s)
        w_cmd = np.clip(np.sqrt(np.maximum(thrust_cmd, 0.0) / P["kT"]), 0.0, P["w_max"])
        return np.concatenate([self.body(s, wrench), (w_cmd - w) / P["tau_m"]])

    def jacobian_fd(self, t, y):
        """df/dy by central differences (step 1e-6 max(1, |y_j|))."""
        n = len(y)
        jac = np.empty((n, n))
        for j in range(n):
            h = 1e-6 * max(1.0, abs(y[j]))
            yp, ym = y.copy(), y.copy()
            yp[j] += h
            ym[j] -= h
            jac[:, j] = (self(t, yp) - self(t, ym)) / (2.0 * h)
        return jac


def solve(model, t_eval, method="DOP853", rtol=1e-12, atol=1e-12):
    sol = solve_ivp(model, (0.0, t_eval[-1]), model.initial_state(), method=method,
                    t_eval=t_eval, rtol=rtol, atol=atol)
    if not sol.success:
        raise RuntimeError(f"solve_ivp {method}: {sol.message}")
    return sol.y.T


def output_grid(output_dt, t_final=T_FINAL):
    n = int(round(t_final / output_dt))
    return np.arange(n + 1) * output_dt


def eigenvalues(model, t=0.0):
    y = model.initial_state()
    if t > 0.0:
        y = solve(model, np.array([0.0, t]))[-1]
    lam = np.linalg.eigvals(model.jacobian_fd(t, y))
    return sorted(lam, key=lambda z: (z.real, z.imag))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = ap.add_subparsers(dest="command", required=True)
    for name in ("simulate", "eigen"):
        sp = sub.add_parser(name)
        sp.add_argument("--tau-m", type=float, default=BEBOP2["tau_m"])
        sp.add_argument("--scenario", choices=sorted(SCENARIOS), default="step")
    sim = sub.choices["simulate"]
    sim.add_argument("--method", default="DOP853", choices=["DOP853", "Radau", "LSODA", "BDF"])
    sim.add_argument("--rtol", type=float, default=1e-12)
    sim.add_argument("--atol", type=float, default=1e-12)
    sim.add_argument("--output-dt", type=float, default=0.01)
    sim.add_argument("--out", required=True)
    sub.choices["eigen"].add_argument("--t", type=float, default=0.0)
    args = ap.parse_args(argv)
    model = RotorQuadrotor(SCENARIOS[args.scenario], {"tau_m": args.tau_m})
    if args.command == "eigen":
        lam = eigenvalues(model, args.t)
        json.dump([[z.real, z.imag] for z in lam], sys.stdout)
        sys.stdout.write("\n")
        return 0
    t = output_grid(args.output_dt)
    y = solve(model, t, args.method, args.rtol, args.atol)
    with open(args.out, "w") as f:
        f.write(",".join(["t"] + STATE_NAMES) + "\n")
        for ti, yi in zip(t, y):
            f.write(",".join(f"{v:.17g}" for v in [ti, *yi]) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
