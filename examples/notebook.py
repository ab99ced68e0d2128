"""quadmr from Python, cell by cell (`# %%` cells: VS Code, Jupyter via jupytext, or
plain `python3 examples/notebook.py [OUT_DIR]`).

1. the paper's case: the quadrotor's step, multirate Euler forward on the paper's partition
2. its trajectory beside the reference
3. two integrators compared at equal accuracy (SPEC 3), not at equal step
4. a model of one's own, in Python, and the work-precision study on it

Figures go to OUT_DIR (the first argument, else $QUADMR_NOTEBOOK_OUT, else examples/out).
Run from the repository root after building:  PYTHONPATH=build/python /usr/bin/python3 examples/notebook.py
"""

# %% Set-up
import csv
import os
import pathlib
import sys

import matplotlib

if "ipykernel" not in sys.modules:
    matplotlib.use("Agg")  # headless outside a notebook
import matplotlib.pyplot as plt
import numpy as np

import quadmr

OUT = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 and not sys.argv[1].startswith("-")
                   else os.environ.get("QUADMR_NOTEBOOK_OUT",
                                       pathlib.Path(__file__).resolve().parent / "out"))
OUT.mkdir(parents=True, exist_ok=True)
print("figures in", OUT)
print("multirate integrators:",
      ", ".join(n for n, i in quadmr.integrators().items() if i["traits"]["multirate"]))

# %% 1. The paper's case: bebop2, step to (1, 1, 1), fast = {vx, vy, q, r}
case = dict(model="quadrotor", airframe="bebop2", scenario="step", partition="paper",
            t_final=5.0, output_dt=0.01)
reference = quadmr.simulate(**case, integrator={"name": "cvode", "rtol": 1e-12, "atol": 1e-12})
multirate = quadmr.simulate(**case, integrator={"name": "mr-euler-forward", "H": 0.01, "m": 2})
for run in (reference, multirate):
    print(run, "| RHS components slow/fast:",
          run.stats["rhs_components_slow"], "/", run.stats["rhs_components_fast"])


def e_pos(run, ref):
    """SPEC 3's max position relative error, on the output grid (both runs share it)."""
    s, r = run.y[:, :3], ref.y[: len(run.t), :3]
    return np.linalg.norm(s - r, axis=1).max() / np.linalg.norm(ref.y[:, :3], axis=1).max()


print(f"mr-euler-forward H = 0.01, m = 2: e_pos = {e_pos(multirate, reference):.3g}")

# %% 2. The trajectory
fig, axes = plt.subplots(1, 2, figsize=(10, 3.5))
names = reference.state_names
for state in ("x", "y", "z"):
    i = names.index(state)
    axes[0].plot(reference.t, reference.y[:, i], label=f"{state} (cvode 1e-12)")
    axes[0].plot(multirate.t, multirate.y[:, i], "--", label=f"{state} (mr-euler-forward)")
for state in ("phi", "theta", "psi"):
    i = names.index(state)
    axes[1].plot(reference.t, reference.y[:, i], label=state)
axes[0].set(xlabel="t [s]", ylabel="position [m]", title="step response")
axes[1].set(xlabel="t [s]", ylabel="angle [rad]", title="attitude (reference)")
for ax in axes:
    ax.legend(fontsize=7)
fig.tight_layout()
fig.savefig(OUT / "trajectory.png", dpi=120)
plt.close(fig)

# %% 3. Two integrators at equal accuracy: euler against mr-euler-forward (both first order)
# Each is swept over its step; the cost at a target error is interpolated log-log between
# two of its own points that bracket it (SPEC 3), never read off a more accurate point.
def sweep(integrator, key, steps, **extra):
    points = []
    for step in steps:
        run = quadmr.simulate(**case, integrator={"name": integrator, key: step, **extra})
        if run.ok:
            points.append((e_pos(run, reference), run.stats["full_rhs_equivalents"],
                           run.stats["wall_time_s"]))
    return sorted(points)


def cost_at(points, target):
    for (e0, c0, _), (e1, c1, _) in zip(points, points[1:]):
        if e0 <= target <= e1:
            w = np.log(target / e0) / np.log(e1 / e0)
            return float(np.exp((1 - w) * np.log(c0) + w * np.log(c1)))
    return None  # not reached: the sweep does not bracket the target


steps = [0.01 / 2 ** k for k in range(6)]
single = sweep("euler", "h", steps)
multi = sweep("mr-euler-forward", "H", steps, m=4)
target = 1e-3
c_single, c_multi = cost_at(single, target), cost_at(multi, target)
print(f"at e_pos = {target:g}: euler needs {c_single and round(c_single)} full RHS evaluations, "
      f"mr-euler-forward (m = 4) {c_multi and round(c_multi)}")
if c_single and c_multi:  # SPEC 3: a factor within 10 % is a tie
    factor = c_single / c_multi
    print(f"  euler / mr-euler-forward = {factor:.2f}: " +
          ("a tie" if abs(np.log(factor)) < np.log(1.1) else
           "multirate is cheaper" if factor > 1 else "single rate is cheaper") +
          " (RHS work; wall times on a loaded machine are noisy)")
fig, ax = plt.subplots(figsize=(5, 3.5))
for label, pts in (("euler", single), ("mr-euler-forward, m = 4", multi)):
    ax.loglog([p[1] for p in pts], [p[0] for p in pts], "o-", label=label)
ax.axhline(target, color="grey", lw=0.8, ls=":")
ax.set(xlabel="cost [full RHS evaluations]", ylabel="e_pos", title="paper's case, equal accuracy")
ax.legend(fontsize=8)
fig.tight_layout()
fig.savefig(OUT / "equal_accuracy.png", dpi=120)
plt.close(fig)

# %% 4. A model of one's own: a stiff oscillator (x, v) driving a slow lag w
k, c, tau = 400.0, 4.0, 2.0


def rhs(t, y, out):
    out[0] = y[1]
    out[1] = -k * y[0] - c * y[1]
    out[2] = (y[0] - y[2]) / tau


def jacobian(t, y, J):
    J[:, :] = [[0.0, 1.0, 0.0], [-k, -c, 0.0], [1.0 / tau, 0.0, -1.0 / tau]]


quadmr.register_model("driven-lag", ["x", "v", "w"], rhs, jacobian,
                      partitions={"oscillator": ["x", "v"], "none": []},
                      scenarios={"kick": {"t_final": 2.0, "output_dt": 0.05, "initial": {"x": 1.0}}},
                      description="stiff oscillator driving a slow lag")
own = quadmr.simulate(model="driven-lag", integrator={"name": "arkode-mri", "H": 0.01, "m": 8})
print(own, "| w(2) =", own.y[-1, 2])

# %% The work-precision study on it (quick sweeps), and its front
results = quadmr.study("work-precision", out=OUT / "results", quick=True, progress=False,
                       model="driven-lag", **{"work-precision.scenarios": ["kick"]})
with open(results / "work-precision" / "points.csv") as f:
    points = [r for r in csv.DictReader(f) if r["status"] == "ok"]
fig, ax = plt.subplots(figsize=(6, 4))
methods = sorted({r["method"] for r in points})
colors = plt.get_cmap("tab20")(np.linspace(0, 1, len(methods)))
unstable = [r for r in points if float(r["error"]) > 1.0]
for method, color in zip(methods, colors):
    pts = sorted((float(r["rhs_evals"]), float(r["error"])) for r in points
                 if r["method"] == method and float(r["error"]) <= 1.0)
    ax.loglog([p[0] for p in pts], [p[1] for p in pts], "o-", ms=3, color=color, label=method)
print(f"work-precision: {len(points)} points ok, {len(unstable)} of them with error > 1 "
      "(explicit steps past the oscillator's stability bound) left out of the figure")
ax.set(xlabel="RHS component evaluations", ylabel="global state error",
       title="work-precision on driven-lag (Python rhs)")
ax.legend(fontsize=6, ncol=2)
fig.tight_layout()
fig.savefig(OUT / "work_precision_own_model.png", dpi=120)
plt.close(fig)
print("wrote", ", ".join(sorted(p.name for p in OUT.glob("*.png"))))
