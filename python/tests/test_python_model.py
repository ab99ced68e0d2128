"""A model defined in Python (quadmr.register_model): its analytic solution under every
kind of integrator, its Jacobian optional, an exception in its rhs as a failed status
(no crash, nothing kept alive), its registration checked by the C++ registry."""

import gc
import sys
import weakref

import numpy as np
import pytest
import scipy.linalg

import quadmr

# y' = A y: an oscillation (x, v) driving a fast decay w; exact y(t) = exp(A (t - t0)) y0.
A = np.array([[-1.0, 2.0, 0.0], [-2.0, -1.0, 0.0], [0.0, 1.0, -5.0]])


def rhs(t, y, out):
    out[:] = A @ y


def jacobian(t, y, J):
    J[:, :] = A


def exact(t, t0, y0):
    return scipy.linalg.expm(A * (t - t0)) @ y0


@pytest.fixture(scope="module")
def linear3():
    quadmr.register_model("linear3-py", ["x", "v", "w"], rhs, jacobian,
                          partitions={"decay": ["w"], "none": []},
                          scenarios={"free": {"t_final": 2.0, "output_dt": 0.1,
                                              "initial": {"x": 1.0, "w": 0.5}}},
                          exact=exact, description="y' = A y, three states")
    yield "linear3-py"
    quadmr.unregister_model("linear3-py")


def max_error(run):
    assert run.status == "ok", run.message
    ref = np.array([exact(t, 0.0, np.array([1.0, 0.0, 0.5])) for t in run.t])
    return np.abs(run.y - ref).max()


def test_registered_model_is_listed_like_a_built_in(linear3):
    m = quadmr.models()[linear3]
    assert m["states"] == ["x", "v", "w"] and m["python"]
    assert m["partitions"] == {"decay": ["w"], "none": []} and m["default_partition"] == "decay"
    assert m["scenarios"]["free"]["t_final"] == 2.0 and m["capabilities"]["exact_solution"]
    assert quadmr.partitions(linear3) == {"decay": ["w"], "none": []}


@pytest.mark.parametrize("integrator,step,order", [
    ("rk4", {"h": 0.02}, 4),
    ("mr-euler-forward", {"H": 0.01, "m": 4}, 1),
    ("arkode-mri", {"H": 0.02, "m": 4}, 3),  # MIS_KW3 with an explicit rk3 inner stepper
])
def test_fixed_step_integrators_converge_to_the_analytic_solution_at_their_order(
        linear3, integrator, step, order):
    coarse = max_error(quadmr.simulate(model=linear3, integrator={"name": integrator, **step}))
    fine_step = {k: (v / 2 if k in ("h", "H") else v) for k, v in step.items()}
    fine = max_error(quadmr.simulate(model=linear3, integrator={"name": integrator, **fine_step}))
    assert fine < coarse < {1: 3e-2, 3: 1e-5, 4: 1e-6}[order]
    assert 2 ** order * 0.6 < coarse / fine < 2 ** order * 1.5


def test_cvode_reaches_its_tolerance_with_the_python_jacobian_or_without(linear3):
    with_jac = quadmr.simulate(model=linear3, integrator={"name": "cvode", "rtol": 1e-10, "atol": 1e-12})
    assert max_error(with_jac) < 1e-8 and with_jac.stats["jacobian_evals"] > 0
    # Without a jacobian the implicit methods take central differences of rhs.
    quadmr.register_model("linear3-nojac", ["x", "v", "w"], rhs,
                          scenarios={"free": {"t_final": 2.0, "output_dt": 0.1,
                                              "initial": [1.0, 0.0, 0.5]}})
    try:
        fd = quadmr.simulate(model="linear3-nojac",
                             integrator={"name": "cvode", "rtol": 1e-10, "atol": 1e-12})
        assert max_error(fd) < 1e-8
    finally:
        quadmr.unregister_model("linear3-nojac")


def test_a_python_twin_of_linear2_gives_the_c_plus_plus_numbers_to_the_bit():
    a, b, c, d = -20.0, 1.0, 1.0, -1.0

    def twin(t, y, out):
        out[0] = a * y[0] + b * y[1]
        out[1] = c * y[0] + d * y[1]

    quadmr.register_model("linear2-py", ["x", "z"], twin, partitions={"split": ["x"]},
                          scenarios={"decay": {"t_final": 5.0, "output_dt": 0.01,
                                               "initial": [1.0, 1.0]}})
    try:
        for integrator in ({"name": "rk4", "h": 0.01}, {"name": "mr-euler-forward", "H": 0.01, "m": 3}):
            cpp = quadmr.simulate(model="linear2", integrator=integrator)
            py = quadmr.simulate(model="linear2-py", integrator=integrator)
            assert py.stats["rhs_components_fast"] == cpp.stats["rhs_components_fast"]
            # The same arithmetic in the same order, on the dynamic-size path: the same bits.
            assert np.array_equal(py.y, cpp.y)
    finally:
        quadmr.unregister_model("linear2-py")


class Boom(Exception):
    pass


class Payload:
    """Kept alive only by the exception that carries it."""


@pytest.mark.parametrize("integrator", [
    {"name": "rk4", "h": 0.01}, {"name": "mr-euler-forward", "H": 0.01, "m": 2},
    {"name": "arkode-mri", "H": 0.01}, {"name": "cvode"}, {"name": "arkode-erk"},
])
def test_an_exception_in_rhs_ends_the_run_failed_naming_it(integrator):
    refs = []

    def failing(t, y, out):
        if t > 0.5:
            p = Payload()
            refs.append(weakref.ref(p))
            raise Boom("rhs gave up", p)
        out[:] = -y

    quadmr.register_model("boom", ["u", "v"], failing, partitions={"v": ["v"]},
                          scenarios={"s": {"t_final": 1.0, "output_dt": 0.1, "initial": [1.0, 2.0]}})
    try:
        count = sys.getrefcount(failing)
        run = quadmr.simulate(model="boom", integrator=integrator)
        assert run.status == "failed"
        assert "Boom: ('rhs gave up', <" in run.reason and "rhs raised" in run.reason
        assert 0.4 <= run.t_fail <= 0.61
        # The rows before the failure are kept, and they are the solution e^-t.
        assert 5 <= len(run.t) <= 7 and run.t[-1] <= run.t_fail
        np.testing.assert_allclose(run.y[:, 0], np.exp(-run.t), rtol=5e-3)
        # Nothing the exception held outlives the run.
        del run
        gc.collect()
        assert refs and all(r() is None for r in refs)
        assert sys.getrefcount(failing) == count
        # And the model runs again (a later run does not inherit the failure).
        again = quadmr.simulate(model="boom", integrator=integrator, t_final=0.4)
        assert again.status == "ok"
    finally:
        quadmr.unregister_model("boom")


def test_an_entry_left_unwritten_fails_the_run_instead_of_being_taken():
    def forgetful(t, y, out):
        out[0] = -y[0]  # out[1] never written

    quadmr.register_model("forgetful", ["u", "v"], forgetful, scenarios={"s": {"initial": [1.0, 1.0]}})
    try:
        run = quadmr.simulate(model="forgetful", integrator="rk4")
        assert run.status == "failed" and "left out[1] non-finite" in run.reason
        assert run.t_fail == 0.0 and len(run.t) == 1
    finally:
        quadmr.unregister_model("forgetful")


def test_y_is_read_only_inside_rhs():
    def writes_y(t, y, out):
        y[0] = 5.0

    quadmr.register_model("writes-y", ["u"], writes_y)
    try:
        run = quadmr.simulate(model="writes-y", integrator="euler")
        assert run.status == "failed" and "ValueError: assignment destination is read-only" in run.reason
    finally:
        quadmr.unregister_model("writes-y")


def test_registration_is_checked_by_the_registry():
    with pytest.raises(ValueError, match="built-in model"):
        quadmr.register_model("linear2", ["x"], rhs)
    with pytest.raises(ValueError, match=r"partitions\.bad.*'q'.*valid: x, v"):
        quadmr.register_model("bad-partition", ["x", "v"], rhs, partitions={"bad": ["q"]})
    with pytest.raises(ValueError, match=r"scenarios\.s\.initial: unknown value 'q'"):
        quadmr.register_model("bad-initial", ["x", "v"], rhs, scenarios={"s": {"initial": {"q": 1}}})
    with pytest.raises(ValueError, match="listed twice"):
        quadmr.register_model("twice", ["x", "x"], rhs)
    with pytest.raises(TypeError, match="rhs must be callable"):
        quadmr.register_model("not-callable", ["x"], 3)
    assert not {"bad-partition", "bad-initial", "twice", "not-callable"} & set(quadmr.models())


def test_a_study_runs_on_a_python_model(linear3, tmp_path):
    out = quadmr.study("work-precision", out=tmp_path, quick=True, progress=False, model=linear3,
                       **{"work-precision.scenarios": ["free"]})
    assert out == tmp_path.resolve()
    points = (tmp_path / "work-precision" / "points.csv").read_text().splitlines()
    header = points[0].split(",")
    rows = [dict(zip(header, line.split(","))) for line in points[1:]]
    methods = {r["method"].split("/")[0] for r in rows}  # (cvode/BDF, arkode-mri/MIS_KW3, ...)
    assert {"rk4", "cvode", "mr-euler-forward", "arkode-mri"} <= methods
    ok = [r for r in rows if r["status"] == "ok"]
    assert len(ok) >= 10 and min(float(r["error"]) for r in ok) < 1e-6
    assert '"status": "ok"' in (tmp_path / "work-precision" / "meta.json").read_text()
