"""quadmr.control(): the control application from Python (issue 35), short spans."""
import json
import math

import pytest

import quadmr


def test_predictors_are_the_registry():
    p = quadmr.predictors()
    assert sorted(p) == ["euler", "kinematic", "mr-euler-forward", "none", "replay", "rk4"]
    assert p["mr-euler-forward"]["multirate"] and not p["rk4"]["multirate"]
    assert not p["kinematic"]["model"]


def test_control_runs_another_model_and_predictor_and_writes_the_cli_files(tmp_path):
    r = quadmr.control(model="quadrotor-rotors", predictor="replay", t_final=3.0, seeds=2,
                       out=tmp_path / "run")
    assert r["model"] == "quadrotor-rotors" and r["predictor"] == "replay"
    assert r["runs"] == 2 and r["failed"] == 0
    assert [row["seed"] for row in r["rows"]] == [0, 1]
    assert all(row["status"] == "ok" for row in r["rows"])
    # The mean is the mean of the rows, and summary.json holds the same numbers.
    mean = sum(row["rmse_x"] for row in r["rows"]) / 2
    assert math.isclose(r["mean"]["rmse_x"], mean, rel_tol=1e-15)
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["mean"] == r["mean"]
    assert len(r["t"]) == len(r["e_x"]) == 301  # t = 0, 0.01, ..., 3
    # A 1 m step in x at t = 1 s: e_x starts at 0 (hover at the start), jumps to ~1, and
    # is tracked down afterwards.
    assert abs(r["e_x"][0]) < 0.05 and abs(r["e_x"][-1]) < 0.5
    lines = (tmp_path / "run" / "runs.csv").read_text().splitlines()
    assert len(lines) == 3 and lines[0].startswith("setting,seed,rmse_x")


def test_control_agrees_with_the_cli(tmp_path):
    import os
    import subprocess
    cli = os.environ.get("QUADMR_CLI")
    if not cli:
        pytest.skip("QUADMR_CLI not set (ctest sets it)")
    subprocess.run([cli, "control", "--set", "predictor=rk4", "--set", "t_final=2", "--set", "seeds=1",
                    "--out", str(tmp_path / "cli")], check=True, capture_output=True)
    r = quadmr.control(predictor="rk4", t_final=2.0, seeds=1)
    summary = json.loads((tmp_path / "cli" / "summary.json").read_text())
    assert summary["mean"] == r["mean"]  # the same code path, bit for bit


def test_bad_settings_raise_value_error_with_the_cli_line():
    with pytest.raises(ValueError, match=r"^predictor: unknown value 'kalman' \(valid: euler, "):
        quadmr.control(predictor="kalman", t_final=2.0)
    with pytest.raises(ValueError, match=r"^model: model 'kpr' has no position states"):
        quadmr.control(model="kpr", t_final=2.0)
