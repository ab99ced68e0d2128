"""Issue 37's reproducers in Python: registration validated as C++'s AddModel is, numbers
out of range or of the wrong type named by field, `sets` a list, a built-in model not
removable, and advise checked as simulate and study are (the same base-run check,
[limits], unused keys and its own table).  Each raises one clear ValueError or TypeError
before any work."""

import pytest

import quadmr


def rhs(t, y, out):
    out[:] = -y


def register(states=("a", "b"), fn=rhs, **kwargs):
    return lambda: quadmr.register_model("issue37-py", list(states), fn, **kwargs)


# (what, call, exception, text the message holds)
CASES = [
    ("rhs=None", register(fn=None), TypeError, "register_model: rhs must be callable"),
    ("a partition as a string", register(partitions={"p": "a"}), TypeError,
     "register_model: partitions.p must be a list of fast state names (got a str; write ['a'])"),
    ("a state twice in a partition", register(partitions={"p": ["a", "a"]}), ValueError,
     "partitions.p: state 'a' listed twice"),
    ("a partition named split:a", register(partitions={"split:a": ["a"]}), ValueError,
     "partitions.split:a: a partition name cannot contain ':'"),
    ("a state named t", register(states=("t", "b")), ValueError,
     "state 't' collides with the time column t"),
    ("a newline in a state name", register(states=("a\nb", "b")), ValueError,
     "state 'a\\nb': contains a control character"),
    ("output_dt > t_final", register(scenarios={"s": {"t_final": 1.0, "output_dt": 2.0}}), ValueError,
     "scenarios.s.output_dt: must be <= t_final - t0 = 1 (got 2)"),
    ("t_final=10**400 in a scenario", register(scenarios={"s": {"t_final": 10**400}}), ValueError,
     "scenarios.s: t_final must be a finite number (got an integer of 401 digits)"),
    ("t_final=10**400", lambda: quadmr.simulate(model="linear2", t_final=10**400), ValueError,
     "t_final: must be a number in [-2^63, 2^63)"),
    ("m=2**63", lambda: quadmr.simulate(integrator={"name": "mr-euler-forward", "m": 2**63}), ValueError,
     "integrator.m: must be a number in [-2^63, 2^63) (got 9223372036854775808)"),
    ("params.m=2**63", lambda: quadmr.simulate(params={"m": 2**63}), ValueError, "params.m: must be a number"),
    ("sets as a string", lambda: quadmr.simulate(sets="model=kpr"), TypeError,
     "simulate: sets must be a list of 'KEY=VALUE' strings (got a str 'model=kpr'; write ['model=kpr'])"),
    ("sets of a study as a string", lambda: quadmr.study("eigen", out="x", sets="model=kpr"), TypeError,
     "study: sets must be a list"),
    ("unregistering a built-in", lambda: quadmr.unregister_model("quadrotor"), ValueError,
     "unregister_model: 'quadrotor' is a built-in model"),
    ("study(out=None)", lambda: quadmr.study("eigen", out=None, quick=True), TypeError,
     "study: out must be a path (a str or pathlib.Path; got NoneType None)"),
    ("study(quick='no')", lambda: quadmr.study("eigen", out="x", quick="no"), TypeError,
     "study: quick must be True or False (got str 'no')"),
    ("advise(error='abc')", lambda: quadmr.advise("linear2", error="abc"), TypeError,
     "advise: error must be a number (got str 'abc')"),
    ("advise(error=None)", lambda: quadmr.advise("linear2", error=None), TypeError,
     "advise: error must be a number (got NoneType None)"),
    ("advise(metric=3)", lambda: quadmr.advise("linear2", 1e-3, metric=3), TypeError,
     "advise: metric must be 'e_pos', 'global' or None (got int 3)"),
    ("advise(budget='x')", lambda: quadmr.advise("linear2", 1e-3, budget="x"), TypeError,
     "advise: budget must be a number"),
    ("advise with another model in sets", lambda: quadmr.advise("linear2", 1e-3, sets=["model=kpr"]),
     ValueError, "advise runs the model of --model ('linear2'), not 'kpr'"),
    ("advise with an integrator", lambda: quadmr.advise("linear2", 1e-3, integrator="rk4"), ValueError,
     "integrator.name: not used by advise"),
    ("advise with an integrator key", lambda: quadmr.advise("linear2", 1e-3, **{"integrator.h": 5}),
     ValueError, "integrator.h: not used by advise"),
    ("advise past the row limit", lambda: quadmr.advise("linear2", 1e-3, t_final=1e12), ValueError,
     "rows > limits.max_output_rows = 1e+07"),
    ("advise with advise.budget=0", lambda: quadmr.advise("linear2", 1e-3, advise={"budget": 0}), ValueError,
     "advise.budget: must be seconds in [1, 86400] (got 0)"),
    # Issue 37, "Python models and keys": exact= checked at registration (it passed
    # wrong-shaped, NaN or raising), a key given nested and dotted refused.
    ("exact of the wrong shape", register(exact=lambda t, t0, y0: [0.0, 0.0, 0.0]), ValueError,
     "register_model: exact (scenario default): exact(t, t0, y0) returned shape (3,) at t = 0.0 "
     "(expected (2,), one value per state)"),
    ("exact returning NaN", register(exact=lambda t, t0, y0: y0 * float("nan")), ValueError,
     "register_model: exact (scenario default): exact(t, t0, y0) is not finite at t = 0.0 (state a)"),
    ("exact that raises", register(exact=lambda t, t0, y0: 1 / 0), ValueError,
     "register_model: exact (scenario default): exact(t, t0, y0) raised ZeroDivisionError"),
    ("exact not y0 at t0", register(exact=lambda t, t0, y0: y0 + 1.0), ValueError,
     "register_model: exact (scenario default): exact(t0, t0, y0) must be y0; state a is 1.0"),
    ("integrator given as a name and as integrator.name",
     lambda: quadmr.simulate(model="linear2", integrator="rk4", **{"integrator.name": "cvode"}), ValueError,
     "integrator.name: given twice, as integrator={'name': 'rk4'} and as integrator.name='cvode'; give it once"),
    # The README's example (issue 37: "scenario: unknown value step" without the field):
    # the study runs on kpr with kpr's scenario (the README test runs a quick study so), and
    # a scenario kpr does not have is named with its key.
    ("work-precision on kpr with the quadrotor's scenario",
     lambda: quadmr.study("work-precision", out="x", quick=True, model="kpr",
                          **{"work-precision.scenarios": ["step"]}), ValueError,
     "work-precision.scenarios: unknown value 'step'"),
    ("rtol=1e-300", lambda: quadmr.simulate(model="kpr", integrator={"name": "cvode", "rtol": 1e-300}),
     ValueError, "integrator.rtol: must be >= 1e-15 (got 1e-300"),
    ("advise with error=-1", lambda: quadmr.advise("linear2", -1.0), ValueError,
     "error: must be a number in (0, 10) (got -1)"),
]


@pytest.mark.parametrize("what,call,exception,text", CASES, ids=[c[0] for c in CASES])
def test_bad_input_is_one_clear_error_naming_the_field(what, call, exception, text, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # a study that wrongly ran would write here
    with pytest.raises(exception) as info:
        call()
    message = str(info.value)
    assert text in message, message
    assert "\n" not in message and "Unable to cast" not in message
    assert not list(tmp_path.iterdir()), "work started before the refusal"
    assert "issue37-py" not in quadmr.models()  # a refused model is not registered


def test_a_valid_registration_still_runs():
    quadmr.register_model("issue37-ok", ["a", "b"], rhs, partitions={"fast": ["b"], "none": []},
                          scenarios={"s": {"t_final": 1.0, "output_dt": 0.5, "initial": {"a": 1.0}}})
    try:
        run = quadmr.simulate(model="issue37-ok", integrator={"name": "rk4", "h": 0.01})
        assert run.status == "ok" and list(run.t) == [0.0, 0.5, 1.0]
        assert abs(run.y[-1, 0] - 0.36787944117144233) < 1e-9  # exp(-1)
    finally:
        quadmr.unregister_model("issue37-ok")


def test_mri_adaptive_uses_m_without_h_as_its_fixed_inner_steps():
    # Issue 37: "mri-adaptive takes m without H and ignores it".  m alone keeps the adaptive
    # slow step and takes m fixed inner steps per slow stage: the fast steps per slow step
    # grow with m (here 4.4 at m = 2, 13 at m = 8, 34 with the adaptive inner erk).
    per_slow = {}
    for m in (2, 8):
        s = quadmr.simulate(model="kpr", integrator={"name": "mri-adaptive", "m": m}).stats
        per_slow[m] = s["steps_fast"] / s["steps_slow"]
    assert per_slow[8] > 2.5 * per_slow[2], per_slow


@pytest.mark.parametrize("solver", ["klu", "gmres"])
def test_a_python_models_dense_jacobian_is_held_to_the_dense_limit_under_klu_and_gmres(solver):
    # Issue 37: a Python model has no sparse Jacobian, so klu and gmres evaluate it dense
    # too; at n = 40000 (12.8 GB > limits.max_dense_jacobian = 2 GiB) that ended in
    # MemoryError after 14 s.  Now one ValueError naming the solver and the limit.
    n = 40000
    quadmr.register_model("issue37-big", [f"s{i}" for i in range(n)], rhs)
    try:
        with pytest.raises(ValueError) as info:
            quadmr.simulate(model="issue37-big", integrator={"name": "cvode", "linear_solver": solver},
                            t_final=0.1)
        message = str(info.value)
        assert (f"integrator.linear_solver = {solver}: the model has no sparse Jacobian, so its "
                f"40000 x 40000 Jacobian is evaluated dense, 1.28e+10 bytes > "
                f"limits.max_dense_jacobian = 2.15e+09") in message, message
    finally:
        quadmr.unregister_model("issue37-big")
