"""quadmr.simulate against `quadmr simulate`: the same numbers for the same settings (to
the bit: the CLI's 17 significant digits round-trip a double), the same one-line
message for bad input, a numerical failure as a status with the rows kept."""

import numpy as np
import pytest

import quadmr
from conftest import cli_csv, fmt17, run_cli

# (CLI --set strings, the same settings as Python keyword arguments)
CASES = [
    (["t_final=1.0"], dict(t_final=1.0)),  # the default: quadrotor, bebop2, step, rk4 h = 0.001
    (["integrator.name=mr-euler-forward", "integrator.H=0.01", "integrator.m=2", "partition=paper",
      "t_final=2", "output_dt=0.05"],
     dict(integrator={"name": "mr-euler-forward", "H": 0.01, "m": 2}, partition="paper",
          t_final=2, output_dt=0.05)),
    (["model=quadrotor-rotors", "integrator.name=cvode", "integrator.rtol=1e-8", "integrator.atol=1e-10",
      "t_final=0.5", "output_dt=0.1", "scenario=circle"],
     {"model": "quadrotor-rotors", "integrator": "cvode", "integrator.rtol": 1e-8,
      "integrator.atol": 1e-10, "t_final": 0.5, "output_dt": 0.1, "scenario": "circle"}),
    (["model=kpr", "integrator.name=arkode-mri", "integrator.H=0.01", "integrator.m=5"],
     dict(model="kpr", integrator=dict(name="arkode-mri", H=0.01, m=5))),
    (["model=linear2", "partition=[z]", "integrator.name=mr-euler-interp", "integrator.H=0.02",
      "params.a=-5", "initial.x=2", "output_dt=0.04"],
     dict(model="linear2", partition=["z"], integrator={"name": "mr-euler-interp", "H": 0.02},
          params={"a": -5}, initial={"x": 2.0}, output_dt=0.04)),
]


@pytest.mark.parametrize("sets,kwargs", CASES, ids=[c[1].get("model", "quadrotor") + "-" + str(i)
                                                    for i, c in enumerate(CASES)])
def test_simulate_gives_the_clis_numbers_bit_for_bit(tmp_path, cli_available, sets, kwargs):
    code, err, header, rows = cli_csv(tmp_path, sets)
    assert code == 0, err
    run = quadmr.simulate(**kwargs)
    assert run.status == "ok" and run.ok and run.t_fail is None
    assert ["t"] + run.state_names == header
    assert run.y.shape == (len(rows), len(header) - 1)
    # The text the CLI printed, cell by cell, and the parsed doubles, bit for bit.
    py_rows = [[fmt17(t)] + [fmt17(v) for v in row] for t, row in zip(run.t, run.y)]
    assert py_rows == rows
    cli = np.array([[float(c) for c in r] for r in rows])
    assert np.array_equal(cli[:, 0], run.t) and np.array_equal(cli[:, 1:], run.y)
    # The CLI's closing line names the same statistics.
    s = run.stats
    assert (f"steps slow/fast {s['steps_slow']}/{s['steps_fast']}, rhs components slow/fast "
            f"{s['rhs_components_slow']}/{s['rhs_components_fast']}") in err


def test_result_arrays_are_read_only_views_of_the_runs_storage():
    run = quadmr.simulate(model="linear2", integrator="rk4", t_final=1.0, output_dt=0.1)
    y, t = run.y, run.t
    assert t.shape == (11,) and y.shape == (11, 2)
    assert not y.flags.writeable and not t.flags.writeable
    assert not y.flags.owndata and not t.flags.owndata
    # The same memory on every access: nothing is copied.
    assert y.__array_interface__["data"][0] == run.y.__array_interface__["data"][0]
    assert np.shares_memory(y[:, 0], run.y)
    with pytest.raises(ValueError):
        y[0, 0] = 1.0
    # The views keep the result alive after the last reference to it is gone.
    del run
    assert np.isfinite(y).all() and y[0, 0] == 1.0 and t[-1] == 1.0


def test_statistics_count_component_evaluations_per_group():
    # mr-euler-forward on linear2 (split: fast = {x}): one slow and m fast calls per macro step.
    run = quadmr.simulate(model="linear2", integrator=dict(name="mr-euler-forward", H=0.01, m=4),
                          t_final=1.0, output_dt=0.01)
    s = run.stats
    assert run.fast_states == ["x"] and run.partition == "split"
    assert s["steps_slow"] == 100 and s["steps_fast"] == 400
    assert s["rhs_components_slow"] == 100 and s["rhs_components_fast"] == 400
    assert s["full_rhs_equivalents"] == 250.0
    assert s["wall_time_s"] > 0


BAD = [
    (["integrator.name=rk5"], {"integrator": "rk5"}),
    (["integrator.h=-1"], {"integrator": {"h": -1}}),
    (["t_final=abc"], {"t_final": "abc"}),
    (["bogus=1"], {"bogus": 1}),
    (["partition=[vx,nope]"], {"partition": ["vx", "nope"]}),
    (["model=linear2", "params.zz=1"], {"model": "linear2", "params": {"zz": 1}}),
    (["integrator.name=mr-euler-forward", "integrator.H=0.03", "output_dt=0.01"],
     {"integrator.name": "mr-euler-forward", "integrator.H": 0.03, "output_dt": 0.01}),
    (["integrator.h=1e-12"], {"integrator.h": 1e-12}),  # past limits.max_steps
    (["stability.m=[0]"], {"stability": {"m": [0]}}),   # a study table is checked too
]


@pytest.mark.parametrize("sets,kwargs", BAD, ids=[s[0] for s, _ in BAD])
def test_bad_settings_raise_value_error_with_the_clis_line(tmp_path, cli_available, sets, kwargs):
    args = ["simulate", "--out", str(tmp_path / "x.csv")]
    for s in sets:
        args += ["--set", s]
    code, _, err = run_cli(*args)
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("quadmr: ")
    with pytest.raises(ValueError) as raised:
        quadmr.simulate(**kwargs)
    assert str(raised.value) == lines[0][len("quadmr: "):]
    # The CLI's --set strings given to Python mean the same.
    with pytest.raises(ValueError) as raised:
        quadmr.simulate(sets=sets)
    assert str(raised.value) == lines[0][len("quadmr: "):]


def test_a_config_file_then_keywords_then_sets(tmp_path):
    cfg = tmp_path / "c.toml"
    cfg.write_text('model = "linear2"\nt_final = 2.0\n[integrator]\nname = "rk4"\nh = 0.01\n')
    run = quadmr.simulate(config=cfg, t_final=1.0, sets=["output_dt=0.5"])
    assert run.model == "linear2" and list(run.t) == [0.0, 0.5, 1.0]


def test_an_unused_integrator_key_is_refused_as_the_cli_does():
    with pytest.raises(ValueError, match=r"integrator\.h: not used by mr-euler-forward "
                                         r"\(mr-euler-forward is multirate"):
        quadmr.simulate(model="linear2", integrator=dict(name="mr-euler-forward", H=0.01, h=0.001),
                        t_final=0.1)


def test_a_numerical_failure_is_a_failed_status_with_the_rows_kept(tmp_path, cli_available):
    # explicit Euler far past its stability bound on linear2 (a = -2000): a blow-up.
    sets = ["model=linear2", "params.a=-2000", "integrator.name=euler", "integrator.h=0.01",
            "output_dt=0.01"]
    code, err, _, rows = cli_csv(tmp_path, sets)
    assert code == 1
    run = quadmr.simulate(sets=sets)
    assert run.status == "failed" and not run.ok
    assert run.t_fail > 0 and "blow-up" in run.reason
    assert run.y.shape[0] == len(rows) >= 2 and run.t[-1] < run.t_fail
    assert np.array_equal(run.y, np.array([[float(c) for c in r[1:]] for r in rows]))
    assert f"quadmr simulate: {run.message} (rows up to the failure were written)" in err
    assert run.y_fail.shape == (2,)
