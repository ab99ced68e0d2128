#!/usr/bin/python3
"""scipy's solve_ivp on the same closed-loop quadrotor, at matched accuracy.

The peer a RotorPy user gets: RotorPy integrates its vehicle with
scipy.integrate.solve_ivp (RK45 by default).  This script times solve_ivp's RK45 and
DOP853 on a Python port of the closed-loop right-hand side of SPEC 1.1-1.2 (eq. (1)
of the paper closed by the reference cascade controller), scenario `step` with every
default, t in [0, 5].

Matched accuracy: the target is the global state error (SPEC 3: max over the 0.01
mesh of the max-norm of the state error scaled per component by max_t |y_ref,i| +
1e-3) that boost::odeint's dopri5 reaches at rtol = atol = 1e-8 in the C++ suite
(counter global_error of BM_Peer/odeint_dopri5_1e-8 in bench.json), against the
same reference, RK4 at h = 1e-4 written by `quadmr simulate`.  For each method the
tolerance (rtol = atol) is swept from 1e-4 down in steps of 10^(1/4); the first one
whose error is at or below the target is the matched run.  solve_ivp's steps do not
depend on t_eval (it interpolates), so the error is measured with t_eval on the mesh
and the timed runs are the same solve without t_eval.  The runs at the nominal
tolerance 1e-8 are reported too.

Timed (CPU time, as the C++ suite): solve_ivp from y0 to t = 5, best and median of
--repeats runs after a warm-up;
the Python RHS alone (us per call, cycling over states of the trajectory); and the
paper's baseline, RK4 at h = 0.001, as a plain Python loop.  Written to --out as JSON,
with the C++ suite's numbers from bench.json beside them when it is there.

    /usr/bin/python3 bench/peers/scipy_peer.py [--bench-json results/bench/bench.json]
        [--out results/bench/peers_scipy.json] [--repeats 5] [--quadmr build/quadmr]
"""

import argparse
import csv
import datetime
import json
import math
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np
import scipy
from scipy.integrate import solve_ivp

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
STATE_NAMES = ["x", "y", "z", "vx", "vy", "vz", "phi", "theta", "psi", "p", "q", "r"]

# SPEC 1.1, Table 1: airframe bebop2.
BEBOP2 = {"m": 0.4875, "Ixx": 0.00223, "Iyy": 0.00299, "Izz": 0.00480, "cd": 0.1, "g": 9.81}
# SPEC 1.2 defaults.
GAINS = {"kp_xy": 1.0, "kd_xy": 1.8, "kp_z": 2.0, "kd_z": 2.5, "k_att": 6.0, "k_yaw": 3.0,
         "k_rate": 0.05, "alpha_max": 0.349}
# SPEC 1.3: constant references (x_r, y_r, z_r, psi_r) of the scenarios used here.
SCENARIOS = {"step": (1.0, 1.0, 1.0, 0.5), "aggressive": (4.0, -3.0, 2.0, 1.2)}
T_FINAL = 5.0
MESH = 0.01
MATCH_SOURCE = "BM_Peer/odeint_dopri5_1e-8"


def make_rhs(reference, airframe=BEBOP2, gains=GAINS):
    """The closed loop y' = f(t, y) of SPEC 1.1-1.2 for a constant reference.

    Plain floats and the math module: for a 12-vector that is several times faster
    than numpy arithmetic, so the peer is measured at its best.
    """
    m, Ixx, Iyy, Izz = airframe["m"], airframe["Ixx"], airframe["Iyy"], airframe["Izz"]
    cd, g = airframe["cd"], airframe["g"]
    kp_xy, kd_xy, kp_z, kd_z = gains["kp_xy"], gains["kd_xy"], gains["kp_z"], gains["kd_z"]
    k_att, k_yaw, k_rate, A = gains["k_att"], gains["k_yaw"], gains["k_rate"], gains["alpha_max"]
    x_r, y_r, z_r, psi_r = reference
    sin, cos, tanh = math.sin, math.cos, math.tanh

    def rhs(t, state):
        x, y, z, vx, vy, vz, phi, theta, psi, p, q, r = (
            state.tolist() if hasattr(state, "tolist") else state)
        sphi, cphi = sin(phi), cos(phi)
        stheta, ctheta = sin(theta), cos(theta)
        spsi, cpsi = sin(psi), cos(psi)
        ttheta = stheta / ctheta
        # SPEC 1.2: the cascade controller.
        a_x = kp_xy * (x_r - x) - kd_xy * vx
        a_y = kp_xy * (y_r - y) - kd_xy * vy
        a_z = kp_z * (z_r - z) - kd_z * vz
        u1 = m * (g + a_z) / (cphi * ctheta)
        theta_d = A * tanh(((a_x * cpsi + a_y * spsi) / g) / A)
        phi_d = A * tanh(((a_x * spsi - a_y * cpsi) / g) / A)
        u2 = k_rate * (k_att * (phi_d - phi) - p)
        u3 = k_rate * (k_att * (theta_d - theta) - q)
        u4 = k_rate * (k_yaw * (psi_r - psi) - r)
        # SPEC 1.1: eq. (1).
        thrust_per_mass = u1 / m
        return [
            vx,
            vy,
            vz,
            thrust_per_mass * (spsi * sphi + cpsi * stheta * cphi) - cd * vx,
            thrust_per_mass * (spsi * stheta * cphi - cpsi * sphi) - cd * vy,
            thrust_per_mass * ctheta * cphi - g - cd * vz,
            p + r * cphi * ttheta + q * sphi * ttheta,
            q * cphi - r * sphi,
            (r * cphi + q * sphi) / ctheta,
            (u2 + q * r * (Iyy - Izz)) / Ixx,
            (u3 + p * r * (Izz - Ixx)) / Iyy,
            (u4 + p * q * (Ixx - Iyy)) / Izz,
        ]

    return rhs


def rk4(rhs, y0, h, t_final, every):
    """Classic RK4 (the paper's baseline), t_n = n h; rows at every `every` steps."""
    y = list(y0)
    steps = round(t_final / h)
    rows = [list(y)]
    half = 0.5 * h
    for n in range(steps):
        t = n * h
        k1 = rhs(t, y)
        k2 = rhs(t + half, [a + half * b for a, b in zip(y, k1)])
        k3 = rhs(t + half, [a + half * b for a, b in zip(y, k2)])
        k4 = rhs(t + h, [a + h * b for a, b in zip(y, k3)])
        y = [a + (h / 6.0) * (b1 + 2.0 * b2 + 2.0 * b3 + b4)
             for a, b1, b2, b3, b4 in zip(y, k1, k2, k3, k4)]
        if (n + 1) % every == 0:
            rows.append(list(y))
    return np.array(rows)


def quadmr_cli(path=None):
    return path or os.environ.get("QUADMR_CLI") or os.path.join(ROOT, "build", "quadmr")


def simulate(cli, sets):
    """`quadmr simulate --set ...` into a temporary CSV; rows (t, states)."""
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "run.csv")
        cmd = [cli, "simulate", "--out", out] + [a for s in sets for a in ("--set", s)]
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        with open(out, newline="") as f:
            reader = csv.reader(f)
            header = next(reader)
            assert header == ["t"] + STATE_NAMES, header
            return np.array([[float(v) for v in row] for row in reader])


def global_state_error(y, y_ref):
    """SPEC 3's global state error; rows are mesh points, columns states."""
    scale = np.abs(y_ref).max(axis=0) + 1e-3
    return float((np.abs(y - y_ref) / scale).max())


def solve(rhs, y0, method, tol, t_eval=None):
    return solve_ivp(rhs, (0.0, T_FINAL), y0, method=method, rtol=tol, atol=tol, t_eval=t_eval)


def time_runs(fn, repeats):
    """Process CPU time (as Google Benchmark's cpu_time, robust on a shared machine),
    best and median of `repeats` after a warm-up; wall time beside it."""
    fn()  # warm-up
    cpu, wall = [], []
    for _ in range(repeats):
        start_cpu, start_wall = time.process_time(), time.perf_counter()
        fn()
        cpu.append(time.process_time() - start_cpu)
        wall.append(time.perf_counter() - start_wall)
    return {"time_s_min": min(cpu), "time_s_median": statistics.median(cpu),
            "samples_s": cpu, "wall_s_min": min(wall)}


def rhs_cost_us(rhs, states, calls=20000):
    """Python RHS alone: us per call, cycling over trajectory states (best of 3)."""
    arrays = [np.array(s) for s in states]
    best = math.inf
    for _ in range(3):
        start = time.process_time()
        for i in range(calls):
            rhs(0.0, arrays[i % len(arrays)])
        best = min(best, time.process_time() - start)
    return 1e6 * best / calls


def read_bench(path):
    """The C++ suite's rows by benchmark name, or {} when absent: the `min` over the
    repetitions when the suite ran with repetitions (as this script takes the best of
    its repeats), else the one iteration row."""
    try:
        with open(path) as f:
            doc = json.load(f)
    except (OSError, ValueError):
        return {}
    rows = {}
    for b in doc.get("benchmarks", []):
        if b.get("run_type") == "iteration":
            rows.setdefault(b["name"], b)
    for b in doc.get("benchmarks", []):
        if b.get("run_type") == "aggregate" and b.get("aggregate_name") == "min":
            rows[b["run_name"]] = b
    return rows


def run_method(rhs, y0, method, tol, mesh, ref, repeats):
    sol = solve(rhs, y0, method, tol, t_eval=mesh)
    if not sol.success:
        return {"method": method, "rtol": tol, "atol": tol, "status": sol.message}
    row = {"method": method, "rtol": tol, "atol": tol, "status": "ok",
           "global_error": global_state_error(sol.y.T, ref), "nfev": int(sol.nfev),
           "steps": None}
    timed = solve(rhs, y0, method, tol)
    row["steps"] = int(len(timed.t) - 1)
    row.update(time_runs(lambda: solve(rhs, y0, method, tol), repeats))
    row["us_per_rhs"] = 1e6 * row["time_s_min"] / row["nfev"]
    return row


def match_tolerance(rhs, y0, method, target, mesh, ref, exponents):
    """First tolerance 10^(-k) of the sweep whose global error is <= target."""
    tried = []
    for k in exponents:
        tol = 10.0 ** (-k)
        sol = solve(rhs, y0, method, tol, t_eval=mesh)
        err = global_state_error(sol.y.T, ref) if sol.success else math.inf
        tried.append({"tol": tol, "global_error": err, "nfev": int(sol.nfev)})
        if err <= target:
            return tol, tried
    return None, tried


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--bench-json", default=os.path.join(ROOT, "results", "bench", "bench.json"),
                    help="the C++ suite's output (target error and numbers to compare)")
    ap.add_argument("--out", default=os.path.join(ROOT, "results", "bench", "peers_scipy.json"))
    ap.add_argument("--quadmr", default=None, help="the quadmr CLI (default build/quadmr)")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--target-error", type=float, default=None,
                    help=f"override the target (default: {MATCH_SOURCE} global_error)")
    ap.add_argument("--quick", action="store_true",
                    help="coarser tolerance sweep, no Python RK4 baseline (smoke test)")
    args = ap.parse_args(argv)

    cli = quadmr_cli(args.quadmr)
    bench = read_bench(args.bench_json)
    if args.target_error is not None:
        target, source = args.target_error, "--target-error"
    elif MATCH_SOURCE in bench and "global_error" in bench[MATCH_SOURCE]:
        target, source = float(bench[MATCH_SOURCE]["global_error"]), MATCH_SOURCE
    else:
        sys.exit(f"scipy_peer: no {MATCH_SOURCE} global_error in {args.bench_json}; run the C++ "
                 "suite first or give --target-error")

    rhs = make_rhs(SCENARIOS["step"])
    y0 = np.zeros(12)
    reference = simulate(cli, ["integrator.name=rk4", "integrator.h=1e-4", f"output_dt={MESH}"])
    mesh, ref = reference[:, 0], reference[:, 1:]
    trajectory_states = [ref[15 + 30 * k] for k in range(16)]  # as the C++ suite cycles

    step = 2 if args.quick else 1
    exponents = [k / 4 for k in range(16, 53, step)]  # 1e-4 ... 1e-13
    runs = []
    for method in ("RK45", "DOP853"):
        tol, tried = match_tolerance(rhs, y0, method, target, mesh, ref, exponents)
        if tol is not None:
            row = run_method(rhs, y0, method, tol, mesh, ref, args.repeats)
            row["name"] = f"scipy_{method}_matched"
            row["sweep"] = tried
            runs.append(row)
        else:
            runs.append({"name": f"scipy_{method}_matched", "method": method,
                         "status": "no tolerance in the sweep reached the target", "sweep": tried})
        row = run_method(rhs, y0, method, 1e-8, mesh, ref, args.repeats)
        row["name"] = f"scipy_{method}_1e-8"
        runs.append(row)

    rhs_us = rhs_cost_us(rhs, trajectory_states, calls=2000 if args.quick else 20000)
    for row in runs:
        if "time_s_min" in row:
            row["overhead_ratio"] = row["time_s_min"] / (row["nfev"] * 1e-6 * rhs_us)

    if not args.quick:
        h = 0.001
        every = round(MESH / h)
        y = rk4(rhs, y0, h, T_FINAL, every)
        row = {"name": "python_rk4_h0.001", "method": "hand-written RK4 loop", "h": h,
               "status": "ok", "global_error": global_state_error(y, ref),
               "nfev": 4 * round(T_FINAL / h), "steps": round(T_FINAL / h)}
        row.update(time_runs(lambda: rk4(rhs, y0, h, T_FINAL, every), max(1, args.repeats // 3)))
        row["us_per_rhs"] = 1e6 * row["time_s_min"] / row["nfev"]
        row["overhead_ratio"] = row["time_s_min"] / (row["nfev"] * 1e-6 * rhs_us)
        runs.append(row)

    # The C++ rows these compare with, as bench.json has them (cpu_time in ns).
    cpp = {}
    for name in (MATCH_SOURCE, "BM_Peer/odeint_rk4_h0.001", "BM_Run/rk4_h0.001",
                 "BM_Run/cvode_1e-8", "BM_Run/arkode-erk_DORMAND_PRINCE_7_4_5_1e-8", "BM_Rhs/full"):
        if name in bench:
            b = bench[name]
            cpp[name] = {k: b[k] for k in ("cpu_time", "real_time", "time_unit", "rhs_evals",
                                           "global_error", "time_per_rhs") if k in b}
    # Time ratios: the adaptive runs against odeint's dopri5 (the accuracy they are
    # matched to), the Python RK4 loop against our RK4 at the same step.
    comparison = {}
    partners = {"python_rk4_h0.001": ("BM_Run/rk4_h0.001", "cpp_rk4")}
    for row in runs:
        partner, label = partners.get(row["name"], (MATCH_SOURCE, "odeint_dopri5"))
        src = cpp.get(partner)
        if "time_s_min" in row and src and src.get("time_unit") == "ns":
            comparison[f"{row['name']}_over_{label}"] = row["time_s_min"] / (1e-9 * src["cpu_time"])
    if "BM_Rhs/full" in cpp and cpp["BM_Rhs/full"].get("time_unit") == "ns":
        comparison["python_rhs_over_cpp_rhs"] = rhs_us / (1e-3 * cpp["BM_Rhs/full"]["cpu_time"])

    doc = {
        "context": {
            "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
            "python": platform.python_version(), "numpy": np.__version__,
            "scipy": scipy.__version__, "machine": platform.machine(),
            "cpu": _cpu_name(), "problem": "quadrotor, scenario step, t in [0, 5], SPEC 1 defaults",
            "reference": "quadmr simulate, rk4 h = 1e-4, mesh 0.01",
            "timing": "time.process_time (CPU time) of solve_ivp(..., t_eval=None) after a "
                      "warm-up, wall time beside it; the C++ rows are Google Benchmark cpu_time",
            "repeats": args.repeats,
        },
        "target": {"source": source, "global_error": target},
        "rhs_us_per_call": rhs_us,
        "runs": runs,
        "cpp": cpp,
        "comparison": comparison,
    }
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    with open(args.out, "w") as f:
        json.dump(doc, f, indent=2)
    for row in runs:
        if "time_s_min" in row:
            tol = f"{row['rtol']:.3g}" if "rtol" in row else "-"
            print(f"{row['name']:<24} tol {tol:<9} error "
                  f"{row['global_error']:.3g} nfev {row['nfev']:>6} "
                  f"{1e3 * row['time_s_min']:9.2f} ms  {row['us_per_rhs']:.1f} us/rhs")
        else:
            print(f"{row['name']:<24} {row['status']}")
    print(f"python rhs {rhs_us:.2f} us/call; target error {target:.3g} from {source}; "
          f"wrote {args.out}")
    return doc


def _cpu_name():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


if __name__ == "__main__":
    main()
