"""quadmr from Python: models, integrators and studies, NumPy in and out (SPEC 6.6).

A thin layer over the C++ library the ``quadmr`` command uses.  Settings are the TOML
keys of the configuration (SPEC 6.2), given as keyword arguments or dicts, nested
(``integrator={"name": "cvode", "rtol": 1e-8}``) or dotted as the CLI's ``--set``
(``**{"integrator.rtol": 1e-8}``); they pass the same checks, and bad input raises
``ValueError`` with the CLI's one-line message.

    >>> import quadmr
    >>> run = quadmr.simulate(model="linear2", integrator="rk4", t_final=1.0)
    >>> run.status, run.y.shape
    ('ok', (101, 2))
"""

import atexit as _atexit
import collections.abc as _abc
import json as _json
import math as _math
import os as _os
import pathlib as _pathlib

from . import _core
from ._core import Simulation, airframes, integrators, models, partitions, predictors, studies, unregister_model

__all__ = ["Simulation", "advise", "airframes", "control", "integrators", "models", "partitions", "predictors",
           "register_model", "simulate", "studies", "study", "unregister_model"]


def _settings(settings, kwargs):
    """One dict of settings from a positional dict and keyword arguments (kwargs last);
    ``integrator="name"`` is short for ``integrator={"name": "name"}``."""
    merged = {}
    for source in (settings or {}), kwargs:
        if not isinstance(source, _abc.Mapping):
            raise TypeError(f"settings: expected a dict of TOML keys (got {type(source).__name__})")
        for key, value in source.items():
            if key == "integrator" and isinstance(value, str):
                value = {"name": value}
            if key in merged and isinstance(merged[key], dict) and isinstance(value, _abc.Mapping):
                merged[key] = {**merged[key], **value}
            else:
                merged[key] = value
    # A key given both nested and dotted (integrator="rk4" with "integrator.name": "cvode",
    # issue 37: cvode ran without a word): one value must win silently, so refused.
    for key, value in merged.items():
        if "." in key and not isinstance(value, _abc.Mapping):
            head, _, tail = key.partition(".")
            if isinstance(merged.get(head), _abc.Mapping) and tail in merged[head]:
                raise ValueError(f"{key}: given twice, as {head}={merged[head]!r:.200} and as "
                                 f"{key}={value!r:.200}; give it once")
    return merged


def _type_name(v):
    return type(v).__name__


def _sets(sets, what):
    """The --set strings of a call: a list or tuple of "KEY=VALUE" strings (a lone string
    would be iterated per character)."""
    if isinstance(sets, (str, bytes)) or not isinstance(sets, (list, tuple)):
        raise TypeError(f"{what}: sets must be a list of 'KEY=VALUE' strings (got a {_type_name(sets)}"
                        + (f" {sets!r:.200}; write [{sets!r:.200}])" if isinstance(sets, str) else ")"))
    for item in sets:
        if not isinstance(item, str):
            raise TypeError(f"{what}: sets must hold 'KEY=VALUE' strings (got a {_type_name(item)})")
    return list(sets)


def _path(value, what, field):
    """A path argument: a str or os.PathLike (None is not a folder named "None")."""
    if isinstance(value, bool) or not isinstance(value, (str, _os.PathLike)):
        raise TypeError(f"{what}: {field} must be a path (a str or pathlib.Path; got "
                        f"{_type_name(value)} {value!r:.200})")
    return _os.fspath(value)


def _flag(value, what, field):
    if not isinstance(value, bool):
        raise TypeError(f"{what}: {field} must be True or False (got {_type_name(value)} {value!r:.200})")
    return value


def _real(value, what, field):
    """A real number (int or float, NumPy scalars too; not a bool, str or None)."""
    if hasattr(value, "item") and not isinstance(value, (str, bytes)):
        value = value.item()
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise TypeError(f"{what}: {field} must be a number (got {_type_name(value)} {value!r:.200})")
    try:
        return float(value)
    except OverflowError:
        raise ValueError(f"{what}: {field} must be a finite number (got an integer of "
                         f"{len(str(abs(value)))} digits)") from None


def simulate(settings=None, /, *, config=None, sets=(), **kwargs):
    """Integrate one configuration, as ``quadmr simulate`` does.

    Keyword arguments are the TOML keys: ``model``, ``airframe``, ``scenario``,
    ``partition`` (a name or a list of fast states), ``t_final``, ``output_dt``,
    ``integrator`` (a name or a dict of ``name, h, H, m, rtol, atol, ...``), ``params``,
    ``controller``, ``initial``, ``reference``, ``limits``, a study's table, or dotted
    keys.  ``config`` is a TOML file read first, ``sets`` a list of ``KEY=VALUE`` strings
    applied last (the CLI's ``--config`` and ``--set``).

    Returns a ``Simulation``: ``t`` (1-d) and ``y`` (rows x states), read-only NumPy
    views of the run's storage; ``state_names``; ``stats`` (steps, RHS calls and
    component evaluations per group, wall time); ``status`` ("ok" or "failed"),
    ``t_fail``, ``y_fail``, ``reason``, ``message``.  A numerical failure (a blow-up, a
    singular attitude, an exception raised by a Python model) is a failed status with
    the rows up to it, not an exception.  The GIL is released during the run.
    """
    return _core._simulate(_settings(settings, kwargs),
                           None if config is None else _path(config, "simulate", "config"),
                           _sets(sets, "simulate"))


def study(name, out="results", quick=False, *, config=None, sets=(), progress=True,
          settings=None, **kwargs):
    """Run a study (or "all") as ``quadmr study NAME --out OUT [--quick]`` does and return
    the results directory (a ``pathlib.Path``; the study's files are in ``OUT/NAME/``).

    Settings as for ``simulate``, e.g. ``model="mine"`` or
    ``**{"work-precision.scenarios": ["decay"]}``.  Progress goes to stderr unless
    ``progress=False``.  A study that fails raises ``RuntimeError`` (its meta.json says
    why), bad input ``ValueError``.  The GIL is released while it runs.
    """
    if not isinstance(name, str):
        raise TypeError(f"study: name must be a study's name, a str (got {_type_name(name)})")
    return _pathlib.Path(_core._study(name, _settings(settings, kwargs),
                                      None if config is None else _path(config, "study", "config"),
                                      _sets(sets, "study"), _path(out, "study", "out"),
                                      _flag(quick, "study", "quick"),
                                      _flag(progress, "study", "progress")))


def _toml_value(v):
    """A Python value as TOML text (as --set parses it): the inverse of the CLI's parse."""
    if hasattr(v, "tolist") and not isinstance(v, str):
        v = v.tolist()
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return repr(v) if _math.isfinite(v) else ("nan" if v != v else ("inf" if v > 0 else "-inf"))
    if isinstance(v, str):
        return _json.dumps(v)  # JSON's escapes are TOML's basic string escapes
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, _abc.Mapping):
        return "{" + ", ".join(f"{_json.dumps(str(k))} = {_toml_value(x)}" for k, x in v.items()) + "}"
    raise ValueError(f"cannot be a TOML value (got a Python {type(v).__name__})")


def _set_strings(settings, prefix=""):
    """Settings as the CLI's --set strings ("integrator.rtol=1e-08")."""
    for key, value in settings.items():
        if value is None:
            continue
        if isinstance(value, _abc.Mapping):
            yield from _set_strings(value, f"{prefix}{key}.")
        else:
            yield f"{prefix}{key}={_toml_value(value)}"


def advise(model, error, metric=None, budget=60.0, out=None, *, progress=True, sets=(),
           settings=None, **kwargs):
    """``quadmr advise`` (SPEC 4.10): the cheapest integrator for a registered model at a
    target error, at equal accuracy.  ``metric`` "e_pos" or "global" (default: e_pos
    where the model has position states); ``budget`` seconds for the whole run; the
    model's settings as for ``simulate`` (e.g. ``params={"tau_m": 0.005}``); ``out`` a
    results directory for advise/advice.csv and meta.json (default: no files).

    Returns a dict: ``answer`` (the CLI's paragraph), ``best`` (the cheapest line's
    label or None), ``lines`` (ranked, each with its cost and interval, factor, verdict,
    settings and note, the same ranking in full-RHS equivalents ``rhs_*``, the factor of
    the same-code baseline esdirk over it in both measures ``factor_over_esdirk`` and
    ``rhs_factor_over_esdirk``, and on rank 1 its runnable setting run once more:
    ``runnable_settings``, ``confirmed_*``, ``command``), ``best_in_rhs``,
    ``confirmed_status`` and ``command`` (the recommendation's), ``left_out``,
    ``multirate_within_tie``, ``elapsed_s``.
    """
    if not hasattr(_core, "advise"):
        raise NotImplementedError("quadmr.advise: this build has no `quadmr advise` yet")
    if not isinstance(model, str):
        raise TypeError(f"advise: model must be a registered model's name, a str (got {_type_name(model)})")
    error = _real(error, "advise", "error")
    budget = _real(budget, "advise", "budget")
    if metric is not None and not isinstance(metric, str):
        raise TypeError(f"advise: metric must be 'e_pos', 'global' or None (got {_type_name(metric)} "
                        f"{metric!r:.200})")
    strings = list(_set_strings(_settings(settings, kwargs))) + _sets(sets, "advise")
    return _core.advise(model, error, metric or "", budget, strings,
                        "" if out is None else _path(out, "advise", "out"),
                        _flag(progress, "advise", "progress"))


def _scenario(name, spec, states):
    if not isinstance(spec, _abc.Mapping):
        raise TypeError(f"scenarios.{name}: expected a dict of t0, t_final, output_dt, initial, "
                        f"description (got {type(spec).__name__})")
    unknown = set(spec) - {"t0", "t_final", "output_dt", "initial", "description"}
    if unknown:
        raise ValueError(f"scenarios.{name}: unknown key '{sorted(unknown)[0]}' "
                         "(valid: t0, t_final, output_dt, initial, description)")
    f = f"register_model: scenarios.{name}"
    initial = spec.get("initial", {})
    if isinstance(initial, _abc.Mapping):
        initial = [(str(k), _real(v, f + ".initial", str(k))) for k, v in initial.items()]
    else:  # a full state vector, in state order
        values = [_real(v, f + ".initial", f"[{i}]") for i, v in enumerate(initial)]
        if len(values) != len(states):
            raise ValueError(f"scenarios.{name}.initial: {len(values)} values for "
                             f"{len(states)} states (give a dict to set some)")
        initial = list(zip(states, values))
    return (str(name), str(spec.get("description", "")), _real(spec.get("t0", 0.0), f, "t0"),
            _real(spec.get("t_final", 1.0), f, "t_final"),
            _real(spec.get("output_dt", 0.01), f, "output_dt"), initial)


def _check_exact(exact, states, scenario):
    """exact(t, t0, y0) on a scenario: one finite value per state at t0 (equal to y0 there)
    and at t_final (issue 37: a wrong-shaped, NaN or raising exact passed without a note)."""
    import numpy as np
    name, _, t0, t_final, _, initial = scenario
    y0 = np.zeros(len(states))
    index = {s: i for i, s in enumerate(states)}
    for state, value in initial:
        if state in index:  # (an unknown state is the registry's to name)
            y0[index[state]] = value
    where = f"register_model: exact (scenario {name})"
    for t in (t0, t_final):
        try:
            got = np.asarray(exact(t, t0, y0.copy()), dtype=float)
        except Exception as e:
            raise ValueError(f"{where}: exact(t, t0, y0) raised {type(e).__name__}: "
                             f"{str(e):.200} at t = {t!r}") from None
        if got.shape != (len(states),):
            raise ValueError(f"{where}: exact(t, t0, y0) returned shape {got.shape} at t = {t!r} "
                             f"(expected ({len(states)},), one value per state)")
        if not np.all(np.isfinite(got)):
            raise ValueError(f"{where}: exact(t, t0, y0) is not finite at t = {t!r} "
                             f"(state {states[int(np.argmin(np.isfinite(got)))]})")
        if t == t0 and not np.allclose(got, y0, rtol=1e-9, atol=1e-12):
            k = int(np.argmax(np.abs(got - y0)))
            raise ValueError(f"{where}: exact(t0, t0, y0) must be y0; state {states[k]} is "
                             f"{got[k]!r}, y0 has {y0[k]!r}")


_SPLIT_PARTS = ("fS", "fF", "fSE", "fSI")
_SPLIT_JACOBIANS = ("dfF_dy", "dfSI_dy")
_SPLIT_KEYS = _SPLIT_PARTS + _SPLIT_JACOBIANS + ("description",)


def _split(name, spec, states, scenario):
    """One entry of register_model's ``splits``: the tuple the module takes, (name,
    description, fS, fF, fSE, fSI, dfF_dy, dfSI_dy), None where not given.  Each part is
    called once at the first scenario's initial state, so a part that raises, writes a
    wrong-sized result or leaves an entry unwritten is refused here in one line naming
    it, not at the first run."""
    import numpy as np
    f = f"register_model: splits.{str(name):.200}"
    if not isinstance(name, str):
        raise TypeError(f"{f}: a split name must be a str (got {_type_name(name)})")
    if not isinstance(spec, _abc.Mapping):
        raise TypeError(f"{f} must be a dict of its parts {{'fS', 'fF', 'fSE', 'fSI', 'dfF_dy', "
                        f"'dfSI_dy', 'description'}} (got a {_type_name(spec)})")
    for key in spec:
        if key not in _SPLIT_KEYS:
            raise ValueError(f"{f}: unknown key {str(key)!r:.200} (valid: {', '.join(_SPLIT_KEYS)})")
    for key in _SPLIT_PARTS + _SPLIT_JACOBIANS:
        if spec.get(key) is not None and not callable(spec[key]):
            raise TypeError(f"{f}.{key} must be callable, {key}(t, y, out) (got {_type_name(spec[key])})")
    if spec.get("fF") is None:
        raise ValueError(f"{f}: fF (the fast part) is missing")
    three_way = spec.get("fSE") is not None or spec.get("fSI") is not None
    if three_way and spec.get("fS") is not None:
        raise ValueError(f"{f}: give fS (a two-way split) or fSE and fSI (three-way, fS = fSE + fSI), "
                         "not both")
    if three_way and (spec.get("fSE") is None or spec.get("fSI") is None):
        missing = "fSE (the explicit slow part)" if spec.get("fSE") is None else "fSI (the implicit slow part)"
        raise ValueError(f"{f}: a three-way split needs fSE, fSI and fF; {missing} is missing")
    if not three_way and spec.get("fS") is None:
        raise ValueError(f"{f}: fS (the slow part) is missing (or give fSE and fSI for a three-way split)")
    if spec.get("dfSI_dy") is not None and not three_way:
        raise ValueError(f"{f}: dfSI_dy is the Jacobian of fSI, which a two-way split has not")
    n = len(states)
    _, _, t0, _, _, initial = scenario
    y0 = np.zeros(n)
    index = {s: i for i, s in enumerate(states)}
    for state, value in initial:
        if state in index:
            y0[index[state]] = value
    for key in _SPLIT_PARTS + _SPLIT_JACOBIANS:
        fn = spec.get(key)
        if fn is None:
            continue
        shape = (n, n) if key in _SPLIT_JACOBIANS else (n,)
        call = f"{key}(t, y, {'J' if key in _SPLIT_JACOBIANS else 'out'})"
        out = np.full(shape, np.nan, order="F")
        y = y0.copy()
        y.flags.writeable = False
        try:
            fn(t0, y, out)
        except Exception as e:
            raise ValueError(f"{f}.{key}: {call} raised {type(e).__name__}: {str(e):.200} at "
                             f"t = {t0!r} (out has shape {shape}: {n} states)") from None
        if not np.all(np.isfinite(out)):
            k = np.unravel_index(int(np.argmin(np.isfinite(out))), shape)
            raise ValueError(f"{f}.{key}: {call} left its entry [{', '.join(map(str, k))}] unwritten or "
                             f"non-finite at t = {t0!r} (out has shape {shape}: write every entry)")
    return (name, str(spec.get("description", "")), spec.get("fS"), spec["fF"], spec.get("fSE"),
            spec.get("fSI"), spec.get("dfF_dy"), spec.get("dfSI_dy"))


def register_model(name, states, rhs, jacobian=None, partitions=None, scenarios=None, *,
                   exact=None, description="", default_partition=None, default_scenario=None,
                   splits=None):
    """Register a model defined in Python; it is then a model like the built-in ones,
    for ``simulate`` under every integrator and for the studies that apply.

    - ``states``: the state names, in order.
    - ``rhs(t, y, out)``: writes dy/dt into ``out`` (a NumPy array; ``y`` is read-only).
      Every entry must be written.  An exception raised there ends the run with status
      failed, naming it.
    - ``jacobian(t, y, J)``: writes df/dy into the n x n array ``J``; without it the
      implicit methods use central differences of ``rhs``.
    - ``partitions``: ``{name: [fast state names]}``, the first the default unless
      ``default_partition`` says otherwise (default ``{"none": []}``).
    - ``scenarios``: ``{name: {"t0", "t_final", "output_dt", "initial", "description"}}``;
      ``initial`` a dict of state values (others 0) or a full vector (default: one
      scenario "default" on [0, 1] from 0).
    - ``exact(t, t0, y0)``: the analytic solution, if known: checked at registration on
      every scenario (an array of one finite value per state, equal to ``y0`` at ``t0``
      and finite at ``t_final``; else ValueError naming ``exact``) and listed as the
      capability ``exact_solution``.  The studies' references are CVODE's at 1e-12: no
      study reads it (issue 37).
    - ``splits``: additive splits f = fS + fF over the whole state, as a SUNDIALS user
      writes a problem for MRIStep (partition ``"split:NAME"``; arkode-mri, arkode-imex,
      mri-adaptive take them): ``{name: {"fS": fS, "fF": fF, "dfF_dy": J, "description":
      text}}``, or three-way with ``"fSE"`` and ``"fSI"`` in place of ``"fS"`` (fS = fSE +
      fSI; IMEX MRI couplings run on it, Newton on ``"dfSI_dy"``).  Parts are
      ``f(t, y, out)``, Jacobians ``J(t, y, J)`` (n x n) as ``rhs`` and ``jacobian``;
      the Jacobians are optional (implicit couplings and DIRK inner tables need them).
      Each part is called once at the first scenario's initial state; a missing part,
      one that raises or leaves an entry unwritten (a wrong size) is a ValueError naming
      it.  ``models()[name]["splits"]`` lists them (name -> description).

    Registering a name again replaces the earlier model; a built-in name is refused.
    Returns the model's entry as ``models()`` shows it.
    """
    if not callable(rhs):  # (None too: every run would fail at t = 0)
        raise TypeError(f"register_model: rhs must be callable, rhs(t, y, out) (got {_type_name(rhs)})")
    for what, fn in (("jacobian", jacobian), ("exact", exact)):
        if fn is not None and not callable(fn):
            raise TypeError(f"register_model: {what} must be callable (got {type(fn).__name__})")
    if not isinstance(name, str):
        raise TypeError(f"register_model: name must be a str (got {_type_name(name)})")
    if isinstance(states, (str, bytes)) or not isinstance(states, _abc.Iterable):
        raise TypeError(f"register_model: states must be a list of names (got a {_type_name(states)})")
    states = list(states)
    for s in states:
        if not isinstance(s, str):
            raise TypeError(f"register_model: states must be names, str (got {_type_name(s)} {s!r:.200})")
    if partitions is None:
        partitions = {"none": []}
    if not isinstance(partitions, _abc.Mapping):
        raise TypeError("register_model: partitions must be a dict {name: [fast states]}")
    parts = []
    for k, v in partitions.items():
        if isinstance(v, (str, bytes)) or not isinstance(v, (list, tuple)):
            raise TypeError(f"register_model: partitions.{str(k):.200} must be a list of fast state "
                            f"names (got a {_type_name(v)}" + (f"; write [{v!r:.200}])" if isinstance(v, str) else ")"))
        parts.append((str(k), [str(s) for s in v]))
    if scenarios is None:
        scenarios = {"default": {}}
    if not isinstance(scenarios, _abc.Mapping):
        raise TypeError("register_model: scenarios must be a dict {name: {t0, t_final, ...}}")
    scens = [_scenario(k, v, states) for k, v in scenarios.items()]
    if exact is not None:
        for scen in scens:
            _check_exact(exact, states, scen)
    if splits is None:
        splits = {}
    if not isinstance(splits, _abc.Mapping):
        raise TypeError(f"register_model: splits must be a dict {{name: {{'fS', 'fF', ...}}}} (got a "
                        f"{_type_name(splits)})")
    split_list = [_split(k, v, states, scens[0]) for k, v in splits.items()] if scens else []
    _core._register_model(str(name), str(description), states, rhs,
                          None if jacobian is None else jacobian, exact, parts,
                          default_partition or "", scens, default_scenario or "", split_list)
    return models()[str(name)]


# The Python callbacks held by registered models are released while Python is alive.
_atexit.register(_core._clear)


def control(settings=None, /, *, out=None, config=None, sets=(), **kwargs):
    """``quadmr control`` (SPEC 5, control/application.h): one experiment of the control
    application over seeds.  Settings as the CLI's (``quadmr control --help``):
    ``model`` (the vehicle: "quadrotor" or "quadrotor-rotors"), ``predictor`` (a name of
    ``predictors()``; default "mr-euler-forward"), ``dt_m``, ``seeds``, and any key of
    the study's [control] table (``latency``, ``t_final``, ``mission`` ...); ``out`` a
    results directory for runs.csv, error_x.csv and summary.json (default: no files).

    Returns a dict: summary.json's content (``model``, ``predictor``, ``runs``,
    ``failed``, ``mean`` RMSE and IAE per axis, ``settings``), ``rows`` (one per seed:
    status, rmse_x ... iae_psi, prediction_error, rhs_per_tick ...) and ``t``, ``e_x``
    (e_x(t) of the first seed).  Bad settings raise ValueError with the CLI's line.
    """
    strings = list(_set_strings(_settings(settings, kwargs))) + _sets(sets, "control")
    text = _core._control(None if config is None else _path(config, "control", "config"), strings,
                          None if out is None else _path(out, "control", "out"))
    return _json.loads(text)
