#pragma once
// A model defined in Python (quadmr.register_model, SPEC 6.6): the user's rhs(t, y, out)
// and optional jacobian(t, y, J), exact(t, t0, y0) behind the OdeSystem interface, at
// run-time size, so every integrator runs it on the kDynamic path.
//
// Each call takes the GIL (runs release it), copies y into a NumPy array that the
// model owns (read-only for the callback) and reads the derivative back from a
// second one: the arrays are Python's, so a callback that keeps a reference to them
// never holds freed memory.  A Python exception in a callback becomes a
// ModelEvaluationError naming it, which every integrator turns into a failed status
// (methods/integrator.h, methods/sundials/); nothing unwinds through SUNDIALS' C frames.

#include <pybind11/pybind11.h>

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "simulation/registry.h"

namespace quadmr::python {

// The user's callables.  Released with the GIL held, whichever thread drops the last
// reference (a problem may die in a run's thread).
// An additive split f = fS + fF (core/additive_split.h; partition "split:NAME"), or a
// three-way one fS = fSE + fSI: callables f(t, y, out) and jac(t, y, J) as rhs and
// jacobian; None where not given (fS is None for a three-way split, fSE and fSI for a
// two-way one, either Jacobian may be None).
struct PythonSplitCallbacks {
  std::string name;
  std::string description;
  pybind11::object fs, ff, fse, fsi;
  pybind11::object dff_dy, dfsi_dy;
};

struct PythonCallbacks {
  pybind11::object rhs;
  pybind11::object jacobian;  // None: central differences of rhs
  pybind11::object exact;     // None: no analytic solution
  std::vector<PythonSplitCallbacks> splits;
  ~PythonCallbacks();
};

struct PythonScenario {
  std::string name;
  std::string description;
  double t0 = 0.0, t_final = 1.0, output_dt = 0.01;
  std::vector<std::pair<std::string, double>> initial;  // states not listed start at 0
};

struct PythonModelSpec {
  std::string name;
  std::string description;
  std::vector<std::string> states;
  std::shared_ptr<PythonCallbacks> callbacks;
  std::vector<std::pair<std::string, std::vector<std::string>>> partitions;  // name -> fast
  std::string default_partition;
  std::vector<PythonScenario> scenarios;
  std::string default_scenario;
};

// The catalog entry of a Python model; InputError naming the field on a bad one
// (unknown state in a scenario, a default that is not listed, t_final <= t0, ...).
ModelInfo PythonModelInfo(const PythonModelSpec& spec);

// The one place where the module registers a model with the C++ registry.
void AddPythonModel(Registry& registry, ModelInfo info);

}  // namespace quadmr::python
