// The Python module quadmr._core (SPEC 6.6): a thin layer over the C++ API the CLI
// uses.  Settings become the TOML table the CLI builds from --config and --set, and
// pass through the same parse and checks (simulation/config.h, studies/commands.h),
// so a bad one raises ValueError with the CLI's line.  Runs release the GIL; results
// cross as read-only NumPy views of the run's own storage.  quadmr/__init__.py adds
// the Python-side conveniences (keyword arguments, register_model's dicts).

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <fmt/format.h>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/errors.h"
#include "core/interrupt.h"
#include "methods/integrator_registry.h"
#include "control_binding.h"
#include "python_model.h"
#include "simulation/config.h"
#include "simulation/registry.h"
#include "studies/commands.h"
#include "studies/study.h"
// `quadmr advise` (issue 22) is bound where the build has it: this branch was written
// beside it, so the binding below compiles only once studies/advise.h is there.
#if __has_include("studies/advise.h")
#include "studies/advise.h"
#define QUADMR_PYTHON_ADVISE 1
#endif

namespace py = pybind11;

namespace quadmr::python {
namespace {

// --- The registry the module runs on --------------------------------------------------
// The built-in models plus those registered from Python.  A run takes a snapshot
// (shared_ptr to a registry nobody changes), so that registering a model while another
// thread runs is safe: registration builds a new registry and swaps the pointer, both
// with the GIL held.
struct ModuleRegistry {
  std::map<std::string, ModelInfo> python_models;
  std::shared_ptr<const Registry> current = std::make_shared<const Registry>(Registry::BuiltIn());
  std::vector<std::string> built_in = Registry::BuiltIn().model_names();
};

ModuleRegistry& Models() {
  static ModuleRegistry* r = new ModuleRegistry();  // cleared at exit (Python's atexit)
  return *r;
}

std::shared_ptr<const Registry> Snapshot() { return Models().current; }

void Rebuild() {
  auto registry = std::make_shared<Registry>(Registry::BuiltIn());
  for (const auto& [name, info] : Models().python_models) AddPythonModel(*registry, info);
  Models().current = std::move(registry);
}

// --- Settings: Python values -> the TOML table ----------------------------------------
void Assign(toml::table& table, const std::string& key, py::handle value, const std::string& field);

// A Python value as a TOML node (bool, int, float, str, list or tuple, dict; NumPy
// arrays and scalars through tolist()).
void Append(toml::array& array, py::handle value, const std::string& field) {
  if (py::hasattr(value, "tolist") && !py::isinstance<py::str>(value))
    return Append(array, value.attr("tolist")(), field);
  if (py::isinstance<py::bool_>(value)) array.push_back(value.cast<bool>());
  else if (py::isinstance<py::int_>(value)) {
    // An int past 64 bits is named by its field, not "Unable to cast" (issue 37).
    int overflow = 0;
    const long long v = PyLong_AsLongLongAndOverflow(value.ptr(), &overflow);
    if (overflow != 0) {
      const std::string digits = py::str(value);
      throw InputError(fmt::format("{}: must be a number in [-2^63, 2^63) (got {})", field,
                                   EchoValue(digits)));
    }
    array.push_back(static_cast<std::int64_t>(v));
  }
  else if (py::isinstance<py::float_>(value)) array.push_back(value.cast<double>());
  else if (py::isinstance<py::str>(value)) array.push_back(value.cast<std::string>());
  else if (py::isinstance<py::list>(value) || py::isinstance<py::tuple>(value)) {
    toml::array inner;
    for (auto item : value) Append(inner, item, field);
    array.push_back(std::move(inner));
  } else if (py::isinstance<py::dict>(value)) {
    toml::table inner;
    for (auto [k, v] : value.cast<py::dict>()) Assign(inner, py::str(k), v, field);
    array.push_back(std::move(inner));
  } else {
    throw InputError(fmt::format("{}: cannot be a TOML value (got a Python {})", field,
                                 std::string(py::str(value.get_type().attr("__name__")))));
  }
}

// table[key] = value; a dotted key is a path of tables, as in `--set a.b=v`, and a dict
// merges into a table already there.  None leaves the key out (its default).
void Assign(toml::table& table, const std::string& key, py::handle value, const std::string& field) {
  if (value.is_none()) return;
  toml::table* t = &table;
  std::string last = key;
  for (size_t dot; (dot = last.find('.')) != std::string::npos; last = last.substr(dot + 1)) {
    const std::string part = last.substr(0, dot);
    toml::node* n = t->get(part);
    if (!n || !n->is_table()) {
      t->insert_or_assign(part, toml::table{});
      n = t->get(part);
    }
    t = n->as_table();
  }
  const std::string path = field.empty() ? key : field + "." + key;
  if (py::isinstance<py::dict>(value)) {
    toml::node* n = t->get(last);
    if (!n || !n->is_table()) {
      t->insert_or_assign(last, toml::table{});
      n = t->get(last);
    }
    for (auto [k, v] : value.cast<py::dict>()) Assign(*n->as_table(), py::str(k), v, path);
    return;
  }
  toml::array one;
  Append(one, value, path);
  t->insert_or_assign(last, *one.get(0));
}

// The table of a call: the config file (as --config), the keyword settings, then the
// --set strings, in that order.
toml::table SettingsTable(const py::dict& settings, const std::optional<std::string>& config_file,
                          const std::vector<std::string>& sets) {
  toml::table table = LoadConfigTable(config_file, {});
  for (auto [k, v] : settings) Assign(table, py::str(k), v, "");
  for (const auto& s : sets) ApplySet(table, s);
  return table;
}

Config ParseSettings(const Registry& registry, const py::dict& settings,
                     const std::optional<std::string>& config_file,
                     const std::vector<std::string>& sets) {
  return ParseStudyConfig(registry, SettingsTable(settings, config_file, sets));
}

// --- simulate ---------------------------------------------------------------------------
struct Simulation {
  RunResult result;
  std::string model, partition;
  std::vector<std::string> state_names, fast_states;
};

py::array ReadOnlyView(std::vector<py::ssize_t> shape, std::vector<py::ssize_t> strides,
                       const double* data, py::handle owner) {
  py::array a(py::dtype::of<double>(), std::move(shape), std::move(strides), data, owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

py::dict StatsDict(const RunStats& s, int dim) {
  py::dict d;
  d["steps_slow"] = s.steps_slow;
  d["steps_fast"] = s.steps_fast;
  d["steps_slow_rejected"] = s.steps_slow_rejected;
  d["steps_fast_rejected"] = s.steps_fast_rejected;
  d["rhs_calls_full"] = s.rhs_calls_full;
  d["rhs_calls_slow"] = s.rhs_calls_slow;
  d["rhs_calls_fast"] = s.rhs_calls_fast;
  d["rhs_components_slow"] = s.rhs_components_slow;
  d["rhs_components_fast"] = s.rhs_components_fast;
  d["full_rhs_equivalents"] = s.full_rhs_equivalents(dim);
  d["jacobian_evals"] = s.jacobian_evals;
  d["linear_setups"] = s.linear_setups;
  d["linear_solves"] = s.linear_solves;
  d["error_test_failures"] = s.error_test_failures;
  d["convergence_failures"] = s.convergence_failures;
  d["wall_time_s"] = s.wall_time_s;
  return d;
}

// --- Ctrl-C during a run (issue 37) ---------------------------------------------------
// A run holds no GIL, so Python's own SIGINT handler only notes the signal, and the
// KeyboardInterrupt would come when the whole run has ended.  For the run's time a
// C-level handler replaces it that requests the stop (core/interrupt.h: an atomic
// store, async-signal-safe); the run stops at its next RHS evaluation, the study in
// progress writes meta.json "interrupted", and once Python's handler is back the
// interrupt is handed to it (PyErr_SetInterrupt), so KeyboardInterrupt is raised as for
// any Ctrl-C.  Python takes signals in its main thread only: from another thread (or
// with SIGINT ignored or at its default, as Python was told) the handler is left as it is.
class SigintStopsRun {
 public:
  SigintStopsRun() {  // with the GIL held
    const py::module_ threading = py::module_::import("threading");
    if (!threading.attr("current_thread")().is(threading.attr("main_thread")())) return;
    if (sigaction(SIGINT, nullptr, &previous_) != 0) return;
    if (previous_.sa_handler == SIG_IGN || previous_.sa_handler == SIG_DFL) return;
    struct sigaction stop {};
    stop.sa_handler = [](int) { RequestStop(); };
    sigemptyset(&stop.sa_mask);
    stop.sa_flags = SA_RESTART | SA_ONSTACK;
    ClearStopRequest();  // (only the main thread's run clears it: it alone raises it)
    installed_ = owner_ = sigaction(SIGINT, &stop, nullptr) == 0;
  }
  ~SigintStopsRun() { Restore(); }
  SigintStopsRun(const SigintStopsRun&) = delete;
  SigintStopsRun& operator=(const SigintStopsRun&) = delete;

  // Python's handler back; then, if Ctrl-C came during the run, KeyboardInterrupt (or
  // whatever Python's SIGINT handler raises) as error_already_set.
  // `stopped`: the run threw RunStopped (it has no result, whoever cleared the request).
  void RaiseIfInterrupted(bool stopped) {
    Restore();
    if (!StopRequested() && !stopped) return;
    if (owner_ && StopRequested()) {
      ClearStopRequest();
      PyErr_SetInterrupt();
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    }
    // Another thread's run, stopped by the main thread's Ctrl-C (the request is
    // process-wide), or a handler that raised nothing: the run has no result.
    PyErr_SetNone(PyExc_KeyboardInterrupt);
    throw py::error_already_set();
  }

 private:
  void Restore() {
    if (installed_) sigaction(SIGINT, &previous_, nullptr);
    installed_ = false;
  }
  struct sigaction previous_ {};
  bool installed_ = false, owner_ = false;
};

// Runs `work` with the GIL released and Ctrl-C stopping it (above).
template <class Work>
void RunInterruptibly(Work&& work) {
  SigintStopsRun sigint;
  bool stopped = false;
  try {
    py::gil_scoped_release released;
    work();
  } catch (const RunStopped&) {
    stopped = true;
  }
  sigint.RaiseIfInterrupted(stopped);
}

std::unique_ptr<Simulation> Simulate(const py::dict& settings,
                                     const std::optional<std::string>& config_file,
                                     const std::vector<std::string>& sets) {
  const std::shared_ptr<const Registry> registry = Snapshot();
  const Config config = ParseSettings(*registry, settings, config_file, sets);
  SimulationSetup setup = SetUpSimulation(*registry, config);
  auto sim = std::make_unique<Simulation>();
  RunInterruptibly([&] { sim->result = setup.run->Run(setup.grid, /*record=*/true); });
  sim->model = config.model;
  sim->partition = setup.partition.name;
  sim->state_names = setup.problem->state_names();
  sim->fast_states = FastStateNames(setup.partition, sim->state_names);
  return sim;  // (setup, holding a Python model's callbacks, dies with the GIL held)
}

// --- study ------------------------------------------------------------------------------
std::string Study(const std::string& name, const py::dict& settings,
                  const std::optional<std::string>& config_file,
                  const std::vector<std::string>& sets, const std::string& out, bool quick,
                  bool progress) {
  if (out.empty()) throw InputError("out: must name a results directory (got an empty path)");
  const std::shared_ptr<const Registry> registry = Snapshot();
  const std::vector<const StudyInfo*> todo = StudiesNamed(name);
  const Config config = ParseSettings(*registry, settings, config_file, sets);
  std::vector<std::string> failed;
  RunInterruptibly([&] {
    Progress bar(/*quiet=*/!progress);
    failed = RunStudies(*registry, config, todo, out, quick, bar);
  });
  const std::string dir = std::filesystem::absolute(out).string();
  if (!failed.empty()) {
    std::string list;
    for (const auto& f : failed) list += (list.empty() ? "" : ", ") + f;
    throw std::runtime_error(
        fmt::format("study failed: {} (each meta.json in {} says why)", list, dir));
  }
  return dir;
}

// --- advise -----------------------------------------------------------------------------
// quadmr.advise(...): AdviseOptions from the arguments (the model's settings as --set
// strings, quadmr/__init__.py flattens them), quadmr::Advise with the GIL released, the
// Advice as a dict.  Without studies/advise.h the module has no `advise`, and
// quadmr.advise raises NotImplementedError.
#ifdef QUADMR_PYTHON_ADVISE
py::dict CostDict(double value, double low, double high, bool has_interval) {
  return py::dict(py::arg("value") = value, py::arg("low") = low, py::arg("high") = high,
                  py::arg("has_interval") = has_interval);
}

py::dict AdviseCall(const std::string& model, double error, const std::string& metric,
                    double budget_s, const std::vector<std::string>& sets, const std::string& out,
                    bool progress) {
  AdviseOptions options;
  options.model = model;
  options.error = error;
  options.metric = metric;
  options.budget_s = budget_s;
  options.sets = sets;
  options.out_dir = out;  // empty: no files
  options.quiet = !progress;
  const std::shared_ptr<const Registry> registry = Snapshot();
  Advice advice;
  RunInterruptibly([&] { advice = Advise(*registry, options); });
  py::list lines;
  for (const AdviceLine& l : advice.lines) {
    const RankedLine& r = l.ranked;
    py::dict d;
    d["method"] = l.method;
    d["label"] = l.label;
    d["partition"] = l.partition;
    d["multirate"] = l.multirate;
    d["parameter_name"] = l.parameter_name;
    d["parameter"] = r.line.parameter;
    d["settings"] = l.settings;
    d["points"] = l.points;
    d["note"] = l.note;
    d["reached"] = r.line.reached;
    d["rank"] = r.rank;
    d["verdict"] = r.verdict;
    d["family"] = r.family;
    d["cost"] = CostDict(r.line.cost.value, r.line.cost.low, r.line.cost.high,
                         r.line.cost.has_interval);
    d["factor"] = CostDict(r.factor.value, r.factor.low, r.factor.high, r.factor.has_interval);
    // Why not reached; when even its loosest point is more accurate than the target, that
    // point (never its cost at the target) and, when it dominates, rank 1's cost / its cost.
    d["not_reached_kind"] = r.line.miss;
    d["loosest_parameter"] = r.line.loosest_parameter;
    d["loosest_error"] = r.line.loosest_error;
    d["loosest_cost"] = CostDict(r.line.loosest_cost.value, r.line.loosest_cost.low,
                                 r.line.loosest_cost.high, r.line.loosest_cost.has_interval);
    d["dominance"] = CostDict(r.dominance.value, r.dominance.low, r.dominance.high,
                              r.dominance.has_interval);
    // The same-code baseline esdirk's cost over this line's, in wall time (with interval)
    // and in full-RHS equivalents; the ranking in full-RHS equivalents (issue 32 item 2).
    const Factor wall = FactorOverSameCodeBaseline(advice, l);
    d["factor_over_esdirk"] = CostDict(wall.value, wall.low, wall.high, wall.has_interval);
    const RankedLine& rr = l.ranked_rhs;
    d["rhs_equivalents"] = rr.line.cost.value;
    d["rhs_parameter"] = rr.line.parameter;
    d["rhs_basis"] = rr.line.basis;
    d["rhs_rank"] = rr.rank;
    d["rhs_factor"] = rr.factor.value;
    d["rhs_verdict"] = rr.verdict;
    d["rhs_factor_over_esdirk"] = FactorOverSameCodeBaseline(advice, l, true).value;
    // Rank 1's setting runnable as printed, run once more (the CLI's advice.csv columns
    // of the same names); empty strings and nan on the other lines.
    const ConfirmedRun& c = l.confirmed;
    d["runnable_settings"] = c.settings;
    d["confirmed_parameter"] = c.parameter;
    d["confirmed_error"] = c.error;
    d["confirmed_cost"] = CostDict(c.cost.value, c.cost.low, c.cost.high, c.cost.has_interval);
    d["confirmed_runs"] = c.runs;
    d["confirmed_status"] = c.status;
    d["confirmed_note"] = c.note;
    d["confirmed_rhs_equivalents"] = c.rhs_equivalents;
    d["command"] = c.command;
    lines.append(d);
  }
  py::dict d;
  d["model"] = advice.model;
  d["metric"] = advice.metric;
  d["error"] = advice.error;
  d["answer"] = advice.answer;
  d["best"] = advice.best() ? py::object(py::str(advice.best()->label)) : py::object(py::none());
  d["best_in_rhs"] = advice.best_in_rhs() ? py::object(py::str(advice.best_in_rhs()->label))
                                           : py::object(py::none());
  // The recommendation's confirmation (also on its line): status and the command that runs it.
  d["confirmed_status"] = advice.best() ? advice.best()->confirmed.status : std::string();
  d["command"] = advice.best() ? py::object(py::str(advice.best()->confirmed.command))
                               : py::object(py::none());
  d["multirate_within_tie"] = advice.multirate_within_tie;
  d["lines"] = lines;
  d["left_out"] = advice.left_out;
  d["elapsed_s"] = advice.elapsed_s;
  d["timed_runs"] = advice.timed_runs;
  d["cut_by_budget"] = advice.cut_by_budget;
  d["out"] = out.empty() ? py::object(py::none())
                         : py::object(py::str(std::filesystem::absolute(out).string()));
  return d;
}

void BindAdvise(py::module_& m) {
  m.def("advise", &AdviseCall, py::arg("model"), py::arg("error"), py::arg("metric"),
        py::arg("budget"), py::arg("sets"), py::arg("out"), py::arg("progress"));
}
#else
void BindAdvise(py::module_& /*m*/) {}
#endif

// --- The registries, as `quadmr list` shows them ----------------------------------------
// The exact solution is the problem's capability itself (Problem::has_exact_solution):
// the model built at its defaults says whether it has one.
bool HasExactSolution(const Registry& registry, const std::string& model) {
  try {
    return BuildProblem(registry, ParseConfig(registry, LoadConfigTable(std::nullopt, {"model=" + model})))
        ->has_exact_solution();
  } catch (const std::exception&) {
    return false;
  }
}

py::dict ModelsDict() {
  const std::shared_ptr<const Registry> registry = Snapshot();
  py::dict out;
  const NamedValues& airframe = registry->airframe(registry->airframe_names().front());
  for (const auto& name : registry->model_names()) {
    const ModelInfo& m = registry->model(name);
    py::dict d;
    d["name"] = m.name;
    d["description"] = m.description;
    d["states"] = m.state_names;
    if (!m.block_state_names.empty()) d["block_states"] = m.block_state_names;
    py::dict params;
    py::list from_airframe;
    for (const auto& [k, v] : m.params) {
      const bool af = m.uses_airframe && std::any_of(airframe.begin(), airframe.end(),
                                                     [&](const auto& a) { return a.first == k; });
      if (af) from_airframe.append(k);
      else params[py::str(k)] = v;
    }
    for (const auto& [k, valid] : m.choice_params) params[py::str(k)] = valid.front();
    d["params"] = params;
    d["airframe_params"] = from_airframe;
    py::dict choices;
    for (const auto& [k, valid] : m.choice_params) choices[py::str(k)] = valid;
    d["choice_params"] = choices;
    py::dict controller;
    for (const auto& [k, v] : m.controller) controller[py::str(k)] = v;
    d["controller"] = controller;
    py::dict partitions;
    for (const auto& [p, fast] : m.partitions) partitions[py::str(p)] = fast;
    d["partitions"] = partitions;
    d["default_partition"] = m.default_partition;
    // Additive splits (partition "split:NAME"): name -> description.
    py::dict splits;
    for (const auto& [sname, description] : m.splits) splits[py::str(sname)] = description;
    d["splits"] = splits;
    py::dict scenarios;
    for (const auto& s : m.scenarios) {
      py::dict sd;
      sd["description"] = s.description;
      sd["t0"] = s.t0;
      sd["t_final"] = s.t_final;
      sd["output_dt"] = s.output_dt;
      scenarios[py::str(s.name)] = sd;
    }
    d["scenarios"] = scenarios;
    d["default_scenario"] = m.default_scenario;
    const ModelCapabilities& c = m.capabilities;
    d["capabilities"] = py::dict(py::arg("position") = c.position, py::arg("reference") = c.reference,
                                 py::arg("exact_solution") = HasExactSolution(*registry, name),
                                 py::arg("sparse_jacobian") = c.sparse_jacobian,
                                 py::arg("imex_split") = c.imex_split);
    d["python"] = Models().python_models.count(name) > 0;
    out[py::str(name)] = d;
  }
  return out;
}

py::dict IntegratorsDict() {
  py::dict out;
  for (const auto& i : IntegratorCatalog()) {
    const IntegratorTraits& t = i.traits;
    py::dict d;
    d["name"] = i.name;
    d["description"] = i.description;
    d["parameters"] = i.parameters;
    d["defaults"] = i.defaults;
    d["traits"] = py::dict(py::arg("order") = t.order, py::arg("fixed_step") = t.fixed_step,
                           py::arg("adaptive") = t.adaptive, py::arg("multirate") = t.multirate,
                           py::arg("implicit") = t.implicit, py::arg("hand_written") = t.hand_written);
    out[py::str(i.name)] = d;
  }
  return out;
}

py::dict PartitionsDict(const std::string& model) {
  const ModelInfo& m = Snapshot()->model(model);  // InputError listing the models
  py::dict out;
  for (const auto& [p, fast] : m.partitions) out[py::str(p)] = fast;
  return out;
}

py::dict AirframesDict() {
  const std::shared_ptr<const Registry> registry = Snapshot();
  py::dict out;
  for (const auto& name : registry->airframe_names()) {
    py::dict d;
    for (const auto& [k, v] : registry->airframe(name)) d[py::str(k)] = v;
    out[py::str(name)] = d;
  }
  return out;
}

py::dict StudiesDict() {
  py::dict out;
  for (const auto& s : StudyCatalog()) {
    py::dict d;
    d["name"] = s.name;
    d["description"] = s.description;
    d["settings"] = s.settings;
    out[py::str(s.name)] = d;
  }
  return out;
}

// --- register_model ---------------------------------------------------------------------
void RegisterModel(const std::string& name, const std::string& description,
                   const std::vector<std::string>& states, py::object rhs, py::object jacobian,
                   py::object exact,
                   const std::vector<std::pair<std::string, std::vector<std::string>>>& partitions,
                   const std::string& default_partition,
                   const std::vector<py::tuple>& scenarios, const std::string& default_scenario,
                   const std::vector<py::tuple>& splits) {
  auto& models = Models();
  if (std::find(models.built_in.begin(), models.built_in.end(), name) != models.built_in.end())
    throw InputError(fmt::format("register_model: '{}' is a built-in model (choose another name)",
                                 EscapeControl(name)));
  PythonModelSpec spec;
  spec.name = name;
  spec.description = description;
  spec.states = states;
  spec.callbacks = std::make_shared<PythonCallbacks>();
  spec.callbacks->rhs = std::move(rhs);
  spec.callbacks->jacobian = std::move(jacobian);
  spec.callbacks->exact = std::move(exact);
  spec.partitions = partitions;
  spec.default_partition = default_partition;
  for (const auto& s : scenarios) {  // (name, description, t0, t_final, output_dt, initial)
    PythonScenario sc;
    sc.name = s[0].cast<std::string>();
    sc.description = s[1].cast<std::string>();
    sc.t0 = s[2].cast<double>();
    sc.t_final = s[3].cast<double>();
    sc.output_dt = s[4].cast<double>();
    sc.initial = s[5].cast<std::vector<std::pair<std::string, double>>>();
    spec.scenarios.push_back(std::move(sc));
  }
  spec.default_scenario = default_scenario;
  for (const auto& s : splits) {  // (name, description, fS, fF, fSE, fSI, dfF_dy, dfSI_dy)
    PythonSplitCallbacks c;
    c.name = s[0].cast<std::string>();
    c.description = s[1].cast<std::string>();
    c.fs = s[2];
    c.ff = s[3];
    c.fse = s[4];
    c.fsi = s[5];
    c.dff_dy = s[6];
    c.dfsi_dy = s[7];
    spec.callbacks->splits.push_back(std::move(c));
  }
  ModelInfo info = PythonModelInfo(spec);
  // Validated against a copy first (partitions' state names), so a bad model leaves
  // the registry as it was.
  Registry check = Registry::BuiltIn();
  AddPythonModel(check, info);
  models.python_models[name] = std::move(info);
  Rebuild();
}

void UnregisterModel(const std::string& name) {
  auto& models = Models();
  if (std::find(models.built_in.begin(), models.built_in.end(), name) != models.built_in.end())
    throw InputError(fmt::format("unregister_model: '{}' is a built-in model (only models "
                                 "registered from Python can be removed)", EchoValue(name)));
  if (models.python_models.erase(name) == 0) {
    std::vector<std::string> valid;
    for (const auto& [n, info] : models.python_models) valid.push_back(n);
    ThrowUnknownChoice("unregister_model", name, valid);
  }
  Rebuild();
}

}  // namespace
}  // namespace quadmr::python

PYBIND11_MODULE(_core, m) {
  using namespace quadmr;
  using namespace quadmr::python;
  m.doc() = "quadmr's C++ core (use the quadmr package)";

  // Bad input: ValueError with the CLI's line (without its "quadmr: " prefix).
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      PyErr_SetString(PyExc_ValueError, EscapeControl(e.what()).c_str());
    }
  });

  py::class_<Simulation>(m, "Simulation", "the result of quadmr.simulate")
      .def_property_readonly(
          "t", [](py::object self) {
            const auto& r = self.cast<const Simulation&>().result;
            return ReadOnlyView({static_cast<py::ssize_t>(r.t.size())}, {sizeof(double)},
                                r.t.data(), self);
          }, "output times reached (1-d, read-only view of the run's storage)")
      .def_property_readonly(
          "y", [](py::object self) {
            const auto& y = self.cast<const Simulation&>().result.y;
            // Eigen's column-major rows x states: a Fortran-ordered view, no copy.
            return ReadOnlyView({y.rows(), y.cols()},
                                {sizeof(double), static_cast<py::ssize_t>(sizeof(double)) * y.rows()},
                                y.data(), self);
          }, "states, one row per output time (2-d, read-only view of the run's storage)")
      .def_property_readonly("state_names", [](const Simulation& s) { return s.state_names; })
      .def_property_readonly("model", [](const Simulation& s) { return s.model; })
      .def_property_readonly("integrator", [](const Simulation& s) { return s.result.integrator; })
      .def_property_readonly("partition", [](const Simulation& s) { return s.partition; })
      .def_property_readonly("fast_states", [](const Simulation& s) { return s.fast_states; })
      .def_property_readonly("ok", [](const Simulation& s) { return s.result.status.ok; })
      .def_property_readonly("status", [](const Simulation& s) {
        return s.result.status.ok ? "ok" : "failed";
      })
      .def_property_readonly("reason", [](const Simulation& s) { return s.result.status.reason; },
                             "why the run failed ('' when ok)")
      .def_property_readonly("t_fail", [](const Simulation& s) -> std::optional<double> {
        if (s.result.status.ok) return std::nullopt;
        return s.result.status.t_fail;
      }, "time of the failure (None when ok)")
      .def_property_readonly("y_fail", [](const Simulation& s) -> py::object {
        if (s.result.status.ok) return py::none();
        const auto& v = s.result.status.y_fail;
        return py::array_t<double>(v.size(), v.data());
      }, "state at the failure (a copy; None when ok)")
      .def_property_readonly("message", [](const Simulation& s) {
        return s.result.status.Describe(s.state_names);
      }, "the CLI's line: 'ok', or 'failed at t = ...: reason; state: ...'")
      .def_property_readonly("stats", [](const Simulation& s) {
        return StatsDict(s.result.stats, static_cast<int>(s.state_names.size()));
      }, "steps, RHS calls and component evaluations per group, Jacobians, wall time")
      .def("__repr__", [](const Simulation& s) {
        return fmt::format("<quadmr.Simulation {} on {} ({} partition): {} rows, {}>",
                           s.result.integrator, s.model, s.partition, s.result.t.size(),
                           s.result.status.ok ? "ok" : "failed at t = " + fmt::format("{}", s.result.status.t_fail));
      });

  m.def("_simulate", &Simulate, py::arg("settings"), py::arg("config") = std::nullopt,
        py::arg("sets") = std::vector<std::string>{});
  m.def("_study", &Study, py::arg("name"), py::arg("settings"), py::arg("config"),
        py::arg("sets"), py::arg("out"), py::arg("quick"), py::arg("progress"));
  m.def("models", &ModelsDict, "the models as `quadmr list` shows them, by name");
  m.def("integrators", &IntegratorsDict, "the integrators with parameters and traits, by name");
  m.def("partitions", &PartitionsDict, py::arg("model"), "the model's partitions: name -> fast states");
  m.def("airframes", &AirframesDict, "the airframes' parameters, by name");
  m.def("studies", &StudiesDict, "the studies in run order, with their settings keys");
  m.def("_register_model", &RegisterModel);
  m.def("unregister_model", &UnregisterModel, py::arg("name"), "removes a model registered from Python");
  m.def("_clear", [] {  // at interpreter exit: the Python callbacks, while Python is alive
    Models().python_models.clear();
    Rebuild();
  });
  BindAdvise(m);
  BindControl(m, [] { return Snapshot(); });
}
