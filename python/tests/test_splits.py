"""Additive splits registered from Python (register_model(..., splits=...), issue 36
item 4): a Python twin of SUNDIALS' ark_twowaycouple_mri split gives the C++ model's
arkode-mri numbers; a three-way split (fS = fSE + fSI) runs an IMEX MRI coupling and
equals the two-way split under an explicit one; models() lists the splits; a bad split
declaration is one line naming it."""

import numpy as np
import pytest

import quadmr

C = 100.0  # twowaycouple's c: u' = c v + w, v' = -c u, w' = u - w


def rhs(t, y, out):
    out[0] = C * y[1] + y[2]
    out[1] = -C * y[0]
    out[2] = y[0] - y[2]


def jacobian(t, y, J):
    J[:, :] = [[0.0, C, 1.0], [-C, 0.0, 0.0], [1.0, 0.0, -1.0]]


# ark_twowaycouple_mri.c's split: fF = (c v, -c u, u), fS = (w, 0, -w).
def ff(t, y, out):
    out[0] = C * y[1]
    out[1] = -C * y[0]
    out[2] = y[0]


def dff(t, y, J):
    J[:, :] = [[0.0, C, 0.0], [-C, 0.0, 0.0], [1.0, 0.0, 0.0]]


def fs(t, y, out):
    out[0] = y[2]
    out[1] = 0.0
    out[2] = -y[2]


# Three-way: fSE = (w, 0, 0), fSI = (0, 0, -w) (the decay of w implicit).
def fse(t, y, out):
    out[:] = 0.0
    out[0] = y[2]


def fsi(t, y, out):
    out[:] = 0.0
    out[2] = -y[2]


def dfsi(t, y, J):
    J[:, :] = 0.0
    J[2, 2] = -1.0


SCENARIO = {"example": {"t_final": 0.1, "output_dt": 0.05,
                        "initial": [9001.0 / 10001.0, -1.0e5 / 10001.0, 1000.0]}}


@pytest.fixture(scope="module")
def twowaycouple_py():
    quadmr.register_model(
        "twowaycouple-py", ["u", "v", "w"], rhs, jacobian, scenarios=SCENARIO,
        splits={"example": {"fS": fs, "fF": ff, "dfF_dy": dff, "description": "the example's split"},
                "imex": {"fSE": fse, "fSI": fsi, "fF": ff, "dfF_dy": dff, "dfSI_dy": dfsi}})
    yield "twowaycouple-py"
    quadmr.unregister_model("twowaycouple-py")


# As ark_twowaycouple_mri.c: MIS_KW3, inner ERK Knoth-Wolke 3, hs = 0.001, hf = 2e-5.
EXAMPLE = {"name": "arkode-mri", "coupling": "MIS_KW3", "inner_table": "ARKODE_KNOTH_WOLKE_3_3",
           "H": 0.001, "m": 50}


def test_models_lists_the_splits(twowaycouple_py):
    m = quadmr.models()[twowaycouple_py]
    assert m["splits"] == {"example": "the example's split", "imex": ""}
    # The built-in models list theirs too.
    assert list(quadmr.models()["twowaycouple"]["splits"]) == ["example"]


def test_python_split_gives_the_c_plus_plus_numbers(twowaycouple_py):
    py = quadmr.simulate(model=twowaycouple_py, partition="split:example", integrator=EXAMPLE)
    cpp = quadmr.simulate(model="twowaycouple", partition="split:example", integrator=EXAMPLE,
                          t_final=0.1, output_dt=0.05)
    assert py.status == "ok", py.message
    assert cpp.status == "ok", cpp.message
    assert py.y.shape == cpp.y.shape == (3, 3)
    assert np.abs(py.y - cpp.y).max() <= 1e-12 * np.abs(cpp.y).max()
    assert py.stats["steps_slow"] == 100 and py.stats["rhs_calls_slow"] == cpp.stats["rhs_calls_slow"]
    assert py.stats["rhs_calls_fast"] == cpp.stats["rhs_calls_fast"] > py.stats["rhs_calls_slow"]


def test_three_way_split_runs_an_imex_coupling_and_equals_the_two_way_one(twowaycouple_py):
    explicit = {"model": twowaycouple_py, "integrator": EXAMPLE}
    two = quadmr.simulate(partition="split:example", **explicit)
    three = quadmr.simulate(partition="split:imex", **explicit)
    assert three.status == "ok", three.message
    assert np.abs(three.y - two.y).max() <= 1e-12 * np.abs(two.y).max()
    # IMEX_MRI_GARK3b (fSE explicit, fSI by Newton on dfSI_dy) against CVODE at 1e-12.
    imex = quadmr.simulate(model=twowaycouple_py, partition="split:imex",
                           integrator={**EXAMPLE, "coupling": "IMEX_MRI_GARK3b", "inner_table": "rk3"})
    ref = quadmr.simulate(model=twowaycouple_py, partition="none",
                          integrator={"name": "cvode", "rtol": 1e-12, "atol": 1e-10})
    assert imex.status == "ok", imex.message
    assert imex.stats["jacobian_evals"] > 0 and imex.stats["linear_solves"] > 0
    error = np.abs(imex.y - ref.y).max()
    assert error < 1e-6 * np.abs(ref.y).max(), error
    # The same coupling on the two-way split is refused in one line.
    with pytest.raises(ValueError, match=r"IMEX_MRI_GARK3b is an IMEX coupling .*two-way additive split") as e:
        quadmr.simulate(model=twowaycouple_py, partition="split:example",
                        integrator={**EXAMPLE, "coupling": "IMEX_MRI_GARK3b", "inner_table": "rk3"})
    assert "\n" not in str(e.value)


@pytest.mark.parametrize("splits,message", [
    ({"s": {"fS": fs}}, r"splits\.s: fF \(the fast part\) is missing"),
    ({"s": {"fF": ff}}, r"splits\.s: fS \(the slow part\) is missing"),
    ({"s": {"fSE": fse, "fF": ff}}, r"splits\.s: a three-way split needs fSE, fSI and fF; fSI"),
    ({"s": {"fS": fs, "fSE": fse, "fSI": fsi, "fF": ff}}, r"splits\.s: give fS .* or fSE and fSI"),
    ({"s": {"fS": fs, "fF": ff, "dfF": dff}}, r"splits\.s: unknown key 'dfF' \(valid: fS, fF"),
    # A part written for two states (a wrong size): named, with the shape it must fill.
    ({"s": {"fS": lambda t, y, out: out.__setitem__(slice(None), y[:2]), "fF": ff}},
     r"splits\.s\.fS: fS\(t, y, out\) raised ValueError: .* \(out has shape \(3,\): 3 states\)"),
    ({"s": {"fS": fs, "fF": ff, "dfF_dy": lambda t, y, J: J.__setitem__((0, 0), 1.0)}},
     r"splits\.s\.dfF_dy: dfF_dy\(t, y, J\) left its entry \[0, 1\] unwritten"),
], ids=["no-fF", "no-fS", "no-fSI", "fS-and-parts", "unknown-key", "wrong-size", "jacobian-unwritten"])
def test_a_bad_split_declaration_is_one_line(splits, message):
    with pytest.raises(ValueError, match=message) as e:
        quadmr.register_model("bad-split", ["u", "v", "w"], rhs, scenarios=SCENARIO, splits=splits)
    assert "\n" not in str(e.value)
    assert "bad-split" not in quadmr.models()


def test_an_imex_coupling_on_a_three_way_split_without_its_jacobian_is_one_line():
    quadmr.register_model("nojac-split", ["u", "v", "w"], rhs, scenarios=SCENARIO,
                          splits={"imex": {"fSE": fse, "fSI": fsi, "fF": ff}})
    try:
        with pytest.raises(ValueError, match=r"integrator\.coupling: ARKODE_IMEX_MRI_GARK3b is an IMEX "
                                             r"coupling and needs the Jacobian dfSI/dy .* supplies no dfSI/dy") as e:
            quadmr.simulate(model="nojac-split", partition="split:imex",
                            integrator={**EXAMPLE, "coupling": "IMEX_MRI_GARK3b", "inner_table": "rk3"})
        assert "\n" not in str(e.value)
    finally:
        quadmr.unregister_model("nojac-split")
