#include "python_model.h"

#include <pybind11/numpy.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fmt/format.h>
#include <limits>
#include <set>

#include "core/additive_split.h"
#include "core/errors.h"
#include "simulation/problem.h"

namespace py = pybind11;

namespace quadmr::python {
namespace {

// "ZeroDivisionError: division by zero", on one line (pybind11's what() appends the
// traceback).  Called with the GIL held.
std::string DescribePythonError(const py::error_already_set& e) {
  std::string type = "exception";
  std::string text;
  try {
    type = py::str(e.type().attr("__name__"));
    text = py::str(e.value());
  } catch (const py::error_already_set&) {  // a __str__ that raises: the type alone
  }
  return EscapeControl(text.empty() ? type : type + ": " + text);
}

// A new NumPy array (Fortran order: an n x n one is laid out as Eigen's matrix) and
// its data.  The GIL must be held.
py::object NewArray(std::vector<py::ssize_t> shape, bool writeable, double** data) {
  py::array_t<double, py::array::f_style> a(shape);
  *data = a.mutable_data();
  if (!writeable) py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;  // (as a py::object)
}

class PythonSystem final : public OdeSystem<kDynamic> {
 public:
  PythonSystem(int n, std::shared_ptr<PythonCallbacks> callbacks);
  ~PythonSystem() override;

  int dim() const override { return n_; }

  void Evaluate(double t, const State& y, const ComponentSet& which, State& dydt) const override {
    py::gil_scoped_acquire gil;
    const double* f = CallRhs(t, y.data(), "rhs");
    for (int i = 0; i < n_; ++i)
      if (which.has(i)) dydt[i] = f[i];
  }

  void EvaluateJacobian(double t, const State& y, Jacobian& jac) const override {
    py::gil_scoped_acquire gil;
    jac.resize(n_, n_);
    if (callbacks_->jacobian.is_none()) return CentralDifferences(t, y, jac);
    CallJacobian(callbacks_->jacobian, "jacobian", t, y, jac);
  }

  std::vector<const AdditiveSplit<kDynamic>*> additive_splits() const override;

  // fn(t, y, out) at y (one of the splits' functions; `what` names it in a failure),
  // out as rhs's: every entry must be written.  The GIL must be held.
  const double* CallFunction(const py::object& fn, const std::string& what, double t,
                             const double* y) const {
    Arrays();
    CopyIn(y);
    double* f = out_data_;
    std::fill(f, f + n_, std::numeric_limits<double>::quiet_NaN());
    Call(fn, what.c_str(), t, out_);
    for (int i = 0; i < n_; ++i)
      if (!std::isfinite(f[i]))
        throw ModelEvaluationError(fmt::format(
            "{}(t, y, out) left out[{}] non-finite at t = {} (write every entry of out)", what, i, t));
    return f;
  }
  // jac(t, y, J) at y into `jac` (n x n): every entry must be written.  The GIL must be held.
  void CallJacobian(const py::object& fn, const std::string& what, double t, const State& y,
                    Jacobian& jac) const {
    jac.resize(n_, n_);
    Arrays();
    if (!jac_) jac_ = NewArray({n_, n_}, /*writeable=*/true, &jac_data_);
    CopyIn(y.data());
    double* j = jac_data_;
    std::fill(j, j + static_cast<size_t>(n_) * static_cast<size_t>(n_),
              std::numeric_limits<double>::quiet_NaN());
    Call(fn, what.c_str(), t, jac_);
    // Column-major like Eigen's matrix: J[i, j] is entry (i, j).
    for (int k = 0; k < n_ * n_; ++k)
      if (!std::isfinite(j[k]))
        throw ModelEvaluationError(fmt::format(
            "{}(t, y, J) left J[{}, {}] non-finite at t = {} (write every entry)", what, k % n_,
            k / n_, t));
    std::memcpy(jac.data(), j, sizeof(double) * static_cast<size_t>(n_) * static_cast<size_t>(n_));
  }

 private:
  class PythonSplit;
  std::vector<std::unique_ptr<PythonSplit>> splits_;

  // The arrays handed to the callbacks, made at the first call, with the GIL held (a
  // problem may be built in a thread without it: a study's).
  void Arrays() const {
    if (y_) return;
    y_ = NewArray({n_}, /*writeable=*/false, &y_data_);
    out_ = NewArray({n_}, /*writeable=*/true, &out_data_);
  }
  void CopyIn(const double* y) const {
    // (y_ is read-only for the callback; this side writes its data.)
    std::memcpy(y_data_, y, sizeof(double) * static_cast<size_t>(n_));
  }
  void Call(const py::object& fn, const char* what, double t, const py::object& out) const {
    try {
      fn(t, y_, out);
    } catch (py::error_already_set& e) {
      throw ModelEvaluationError(
          fmt::format("{} raised {} at t = {}", what, DescribePythonError(e), t));
    }
  }
  // rhs(t, y, out) at y; returns out's data.  out starts as NaN, so an entry the
  // callback forgot to write is caught here, not taken as a derivative.
  const double* CallRhs(double t, const double* y, const char* what) const {
    return CallFunction(callbacks_->rhs, what, t, y);
  }
  // Without a jacobian callback: (f(y + h e_j) - f(y - h e_j)) / 2h per column, with
  // h = eps^(1/3) max(1, |y_j|), the step that balances truncation and round-off.
  void CentralDifferences(double t, const State& y, Jacobian& jac) const {
    State yp = y;
    Eigen::VectorXd fp(n_);
    for (int j = 0; j < n_; ++j) {
      const double h = std::cbrt(std::numeric_limits<double>::epsilon()) * std::max(1.0, std::abs(y[j]));
      yp[j] = y[j] + h;
      fp = Eigen::Map<const Eigen::VectorXd>(CallRhs(t, yp.data(), "rhs (for the Jacobian)"), n_);
      yp[j] = y[j] - h;
      const Eigen::Map<const Eigen::VectorXd> fm(CallRhs(t, yp.data(), "rhs (for the Jacobian)"), n_);
      jac.col(j) = (fp - fm) / (2 * h);
      yp[j] = y[j];
    }
  }

  int n_;
  std::shared_ptr<PythonCallbacks> callbacks_;
  // Null until the first call (creating them needs the GIL).
  mutable py::object y_, out_, jac_;
  mutable double* y_data_ = nullptr;
  mutable double* out_data_ = nullptr;
  mutable double* jac_data_ = nullptr;
};

// A split registered from Python (register_model's splits): its callables through the
// system's arrays and checks (every entry written, a raise named), under the GIL.
class PythonSystem::PythonSplit final : public AdditiveSplit<kDynamic> {
 public:
  PythonSplit(const PythonSystem& system, const PythonSplitCallbacks& c) : system_(system), c_(c) {}
  std::string name() const override { return c_.name; }
  std::string description() const override { return c_.description; }
  void Slow(double t, const State& y, State& fs) const override {
    if (!c_.fs.is_none()) return Into(c_.fs, "fS", t, y, fs);
    py::gil_scoped_acquire gil;
    Into(c_.fse, "fSE", t, y, fs);  // fS = fSE + fSI
    fs += Eigen::Map<const Eigen::VectorXd>(system_.CallFunction(c_.fsi, Label("fSI"), t, y.data()),
                                            system_.dim());
  }
  void Fast(double t, const State& y, State& ff) const override { Into(c_.ff, "fF", t, y, ff); }
  bool has_fast_jacobian() const override { return !c_.dff_dy.is_none(); }
  void FastJacobian(double t, const State& y, Matrix<kDynamic>& jac) const override {
    JacobianInto(c_.dff_dy, "dfF_dy", t, y, jac);
  }
  bool has_slow_parts() const override { return !c_.fse.is_none(); }
  void SlowExplicit(double t, const State& y, State& fse) const override { Into(c_.fse, "fSE", t, y, fse); }
  void SlowImplicit(double t, const State& y, State& fsi) const override { Into(c_.fsi, "fSI", t, y, fsi); }
  bool has_slow_implicit_jacobian() const override { return !c_.dfsi_dy.is_none(); }
  void SlowImplicitJacobian(double t, const State& y, Matrix<kDynamic>& jac) const override {
    JacobianInto(c_.dfsi_dy, "dfSI_dy", t, y, jac);
  }

 private:
  std::string Label(const char* part) const { return fmt::format("splits.{}.{}", c_.name, part); }
  // Each takes the GIL (nested acquisitions are fine).
  void Into(const py::object& fn, const char* part, double t, const State& y, State& out) const {
    py::gil_scoped_acquire gil;
    out = Eigen::Map<const Eigen::VectorXd>(system_.CallFunction(fn, Label(part), t, y.data()),
                                            system_.dim());
  }
  void JacobianInto(const py::object& fn, const char* part, double t, const State& y,
                    Matrix<kDynamic>& jac) const {
    py::gil_scoped_acquire gil;
    system_.CallJacobian(fn, Label(part), t, y, jac);
  }
  const PythonSystem& system_;
  const PythonSplitCallbacks& c_;  // owned by the callbacks the system holds
};

PythonSystem::PythonSystem(int n, std::shared_ptr<PythonCallbacks> callbacks)
    : n_(n), callbacks_(std::move(callbacks)) {
  for (const auto& c : callbacks_->splits) splits_.push_back(std::make_unique<PythonSplit>(*this, c));
}

std::vector<const AdditiveSplit<kDynamic>*> PythonSystem::additive_splits() const {
  std::vector<const AdditiveSplit<kDynamic>*> v;
  for (const auto& s : splits_) v.push_back(s.get());
  return v;
}

PythonSystem::~PythonSystem() {
  if (!Py_IsInitialized()) {  // the interpreter is gone (process exit): nothing to release
    for (auto* a : {&y_, &out_, &jac_}) a->release();
    return;
  }
  py::gil_scoped_acquire gil;
  for (auto* a : {&y_, &out_, &jac_}) *a = py::object();
}

// Names go into CSV headers, --set keys and one-line messages: no control character, no
// comma, quote or '=' (issue 37: a newline in a state name was accepted).
void RequireName(const std::string& field, const std::string& name) {
  for (const char c : name) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte < 0x20 || byte == 0x7f)
      throw InputError(field + ": contains a control character");
    if (c == ',' || c == '"' || c == '=')
      throw InputError(fmt::format("{}: contains '{}' (names go into CSV headers and KEY=VALUE "
                                   "settings)", field, c));
  }
}

void RequireFinite(const std::string& field, double v) {
  if (!std::isfinite(v)) throw InputError(fmt::format("{}: must be finite (got {})", field, v));
}

}  // namespace

PythonCallbacks::~PythonCallbacks() {
  if (!Py_IsInitialized()) {
    for (auto* o : {&rhs, &jacobian, &exact}) o->release();
    for (auto& sp : splits)
      for (auto* o : {&sp.fs, &sp.ff, &sp.fse, &sp.fsi, &sp.dff_dy, &sp.dfsi_dy}) o->release();
    return;
  }
  py::gil_scoped_acquire gil;
  rhs = py::object();
  jacobian = py::object();
  exact = py::object();
  splits.clear();
}

ModelInfo PythonModelInfo(const PythonModelSpec& spec) {
  const std::string field = "register_model";
  if (spec.name.empty()) throw InputError(field + ": name must not be empty");
  if (spec.states.empty()) throw InputError(field + " " + spec.name + ": states must not be empty");
  RequireName(field + " " + EchoValue(spec.name) + ": name", spec.name);
  std::set<std::string> seen;
  for (const auto& s : spec.states) {
    if (s.empty()) throw InputError(field + " " + spec.name + ": a state name is empty");
    RequireName(fmt::format("{} {}: state '{}'", field, spec.name, EchoValue(s)), s);
    // The CSV's first column and the config's time keys are t (issue 37).
    if (s == "t")
      throw InputError(fmt::format("{} {}: state 't' collides with the time column t (choose "
                                   "another name)", field, spec.name));
    if (!seen.insert(s).second)
      throw InputError(fmt::format("{} {}: state '{}' is listed twice", field, spec.name,
                                   EchoValue(s)));
  }
  for (const auto& [pname, fast] : spec.partitions) {
    const std::string f = fmt::format("{} {}: partitions.{}", field, spec.name, EchoValue(pname));
    RequireName(f, pname);
    // "split:NAME" names a model's additive split (SPEC 1.5), never a partition.
    if (pname.find(':') != std::string::npos)
      throw InputError(f + ": a partition name cannot contain ':' (split:NAME names an "
                           "additive split)");
    std::set<std::string> listed;
    for (const auto& s : fast)
      if (!listed.insert(s).second)
        throw InputError(fmt::format("{}: state '{}' listed twice", f, EchoValue(s)));
  }
  ModelInfo m;
  m.name = spec.name;
  m.description = spec.description.empty() ? "a model defined in Python" : spec.description;
  m.state_names = spec.states;
  m.partitions = spec.partitions;
  if (m.partitions.empty()) m.partitions = {{"none", {}}};
  m.default_partition = spec.default_partition.empty() ? m.partitions.front().first
                                                       : spec.default_partition;
  std::vector<std::string> partition_names;
  for (const auto& p : m.partitions) partition_names.push_back(p.first);
  // Additive splits (partition "split:NAME"): the parts were checked on the Python side
  // (quadmr/__init__.py); here the names, and that each split has fF and fS or fSE + fSI.
  std::set<std::string> split_names;
  for (const auto& c : spec.callbacks->splits) {
    const std::string f = fmt::format("{} {}: splits.{}", field, spec.name, EchoValue(c.name));
    if (c.name.empty()) throw InputError(field + " " + spec.name + ": a split name is empty");
    RequireName(f, c.name);
    if (c.name.find(':') != std::string::npos)
      throw InputError(f + ": a split name cannot contain ':'");
    if (!split_names.insert(c.name).second) throw InputError(f + ": listed twice");
    if (c.ff.is_none()) throw InputError(f + ": fF (the fast part) is missing");
    if (c.fs.is_none() && (c.fse.is_none() || c.fsi.is_none()))
      throw InputError(f + ": give fS (two-way) or both fSE and fSI (three-way)");
    m.splits.emplace_back(c.name, c.description);
    partition_names.push_back(std::string(kSplitPrefix) + c.name);
  }
  if (std::find(partition_names.begin(), partition_names.end(), m.default_partition) ==
      partition_names.end())
    ThrowUnknownChoice("default_partition", m.default_partition, partition_names);

  if (spec.scenarios.empty())
    throw InputError(field + " " + spec.name +
                     ": scenarios must name at least one (its time span and initial state)");
  std::vector<std::string> scenario_names;
  for (const auto& s : spec.scenarios) {
    const std::string f = "scenarios." + s.name;
    RequireFinite(f + ".t0", s.t0);
    RequireFinite(f + ".t_final", s.t_final);
    if (!(s.t_final > s.t0))
      throw InputError(fmt::format("{}.t_final: must be > t0 = {} (got {})", f, s.t0, s.t_final));
    if (!(s.output_dt > 0) || !std::isfinite(s.output_dt))
      throw InputError(fmt::format("{}.output_dt: must be finite and > 0 (got {})", f, s.output_dt));
    // (Else every default run of the model is refused: no row after t0.)
    if (s.output_dt > s.t_final - s.t0)
      throw InputError(fmt::format("{}.output_dt: must be <= t_final - t0 = {} (got {})", f,
                                   s.t_final - s.t0, s.output_dt));
    for (const auto& [state, value] : s.initial) {
      if (!seen.count(state)) ThrowUnknownChoice(f + ".initial", state, spec.states);
      RequireFinite(f + ".initial." + state, value);
    }
    ScenarioInfo info;
    info.name = s.name;
    info.description = s.description;
    info.t0 = s.t0;
    info.t_final = s.t_final;
    info.output_dt = s.output_dt;
    info.initial = NamedValues(s.initial.begin(), s.initial.end());
    m.scenarios.push_back(std::move(info));
    scenario_names.push_back(s.name);
  }
  m.default_scenario = spec.default_scenario.empty() ? scenario_names.front() : spec.default_scenario;
  if (std::find(scenario_names.begin(), scenario_names.end(), m.default_scenario) ==
      scenario_names.end())
    ThrowUnknownChoice("default_scenario", m.default_scenario, scenario_names);

  const int n = static_cast<int>(spec.states.size());
  m.build = [name = spec.name, states = spec.states, callbacks = spec.callbacks,
             n](const ProblemSpec& s) -> std::unique_ptr<Problem> {
    auto system = std::make_shared<PythonSystem>(n, callbacks);
    TypedProblem<kDynamic>::ExactFn exact;
    if (!callbacks->exact.is_none()) {
      exact = [callbacks, n, t0 = s.t0, y0 = Eigen::VectorXd(s.y0)](double t) {
        py::gil_scoped_acquire gil;
        try {
          const auto y0_array = py::array_t<double>(n, y0.data());
          const auto v = py::array_t<double, py::array::c_style | py::array::forcecast>(
              callbacks->exact(t, t0, y0_array));
          if (v.ndim() != 1 || v.shape(0) != n)
            throw ModelEvaluationError(fmt::format(
                "exact(t, t0, y0) returned an array of shape ({}) at t = {} (expected ({},))",
                v.ndim() == 1 ? fmt::format("{},", v.shape(0)) : "not 1-d", t, n));
          return Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(v.data(), n));
        } catch (py::error_already_set& e) {
          throw ModelEvaluationError(
              fmt::format("exact raised {} at t = {}", DescribePythonError(e), t));
        }
      };
    }
    return std::make_unique<TypedProblem<kDynamic>>(name, states, system, s.y0, s.t0, s.t_final,
                                                    s.output_dt, exact);
  };
  return m;
}

void AddPythonModel(Registry& registry, ModelInfo info) { registry.AddModel(std::move(info)); }

}  // namespace quadmr::python
